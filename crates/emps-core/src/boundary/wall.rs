//! Wall boundary condition (`docs/model.md` eq. 12, "wall pressure"): how a wall particle gets
//! its pressure. Each model is a [`WallPressure`]; the fluid stages are generic over it, and the
//! step picks the case's model once ([`crate::config::WallPressureModel`]).

use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// No particle faces this wall particle (none that moves within re).
pub const FACES_NONE: u32 = u32::MAX;

/// A wall-pressure model: a wall particle finds, in the number-density pass, the particle it
/// takes its pressure from, and gets its pressure once the moving particles have theirs (`fluid::wall_pressure`).
pub trait WallPressure: Sync {
    /// The particle wall particle i takes its pressure from, at the tentative positions
    /// ([`FACES_NONE`] for none).
    fn source(&self, p: &Particles, grid: &CellGrid, i: usize) -> u32;

    /// The pressure of wall particle i, Pa, given its source (the moving particles' pressures
    /// are known).
    fn pressure(&self, p: &Particles, i: usize, source: u32) -> f64;
}

/// The paper's wall condition: a wall particle takes the pressure of its nearest moving
/// neighbour (fluid, or rigid, computed as fluid), ties broken by the smaller id, so that the
/// pressure gradient normal to the wall is zero; P = 0 with none within re. Dummy particles keep
/// P = 0: they count in the number density only.
pub struct Nearest;

impl WallPressure for Nearest {
    #[inline(always)]
    fn source(&self, p: &Particles, grid: &CellGrid, i: usize) -> u32 {
        debug_assert_eq!(p.kind[i], Kind::Wall);
        let (kind, id) = (&p.kind, &p.id);
        let mut best: Option<(f64, u32, usize)> = None;
        grid.for_each_neighbor(i, &p.x, &p.y, |j, _, _, r| {
            if kind[j].moves() {
                let closer = match best {
                    None => true,
                    Some((rb, idb, _)) => r < rb || (r == rb && id[j] < idb),
                };
                if closer {
                    best = Some((r, id[j], j));
                }
            }
        });
        best.map_or(FACES_NONE, |(_, _, j)| j as u32)
    }

    #[inline(always)]
    fn pressure(&self, p: &Particles, _i: usize, source: u32) -> f64 {
        match source {
            FACES_NONE => 0.0,
            j => p.p[j as usize],
        }
    }
}
