//! The equation of state of E-MPS (`docs/model.md` eq. 11).

use rayon::prelude::*;

use crate::boundary::wall::WallPressure;
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles, STREAM_CHUNK};

/// Equation of state of E-MPS, `P_i = c² ρ0 (n_i - n0) / n0`, negative values clipped to 0
/// (`docs/model.md` eq. 11, [oochi2010]), for the moving particles; the free surface, where
/// n < n0, comes out at P = 0.
pub fn equation_of_state(p: &mut Particles, ops: &Operators, c: f64, rho0: f64) {
    let stiffness = c * c * rho0 / ops.n0;
    let mut pressure = std::mem::take(&mut p.p);
    let (n, kind) = (&p.n, &p.kind);
    pressure.par_iter_mut().enumerate().with_min_len(STREAM_CHUNK).for_each(|(i, pi)| {
        if kind[i].moves() {
            *pi = (stiffness * (n[i] - ops.n0)).max(0.0);
        }
    });
    p.p = pressure;
}

/// Wall pressure (eq. 12): each wall particle gets its pressure by the wall model (from the
/// source it found in the number-density pass, or its neighbours), once the moving particles
/// have theirs; dummies keep 0.
pub fn wall_pressure<W: WallPressure>(p: &mut Particles, grid: &CellGrid, wall: &W, sources: &[u32]) {
    let q = &*p;
    let pressure = (0..q.len())
        .into_par_iter()
        .with_min_len(STREAM_CHUNK)
        .map(|i| if q.kind[i] == Kind::Wall { wall.pressure(q, grid, i, sources[i]) } else { q.p[i] })
        .collect();
    p.p = pressure;
}
