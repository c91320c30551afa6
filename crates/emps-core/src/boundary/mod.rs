//! Boundary conditions (`docs/model.md` section 3): the walls' pressure, a tank's absorbing
//! ends, and an open channel's inflow and outflow.

pub mod absorber;
pub mod inflow;
pub mod outflow;
pub mod wall;
