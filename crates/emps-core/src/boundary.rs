//! Wall boundary condition (`model.md` section 3, "wall pressure").

use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// No particle faces this wall particle (none that moves within re).
pub const FACES_NONE: u32 = u32::MAX;

/// The particle a wall particle takes its pressure from: its nearest moving neighbour (fluid, or
/// rigid, computed as fluid), ties broken by the smaller id, so that the pressure gradient normal
/// to the wall is zero (the paper's wall condition); [`FACES_NONE`] with none within re, and the
/// wall particle has P = 0. Found at the tentative positions, in the number-density pass, and
/// used by [`crate::fluid::equation_of_state`]. Dummy particles keep P = 0: they count in the
/// number density only.
#[inline(always)]
pub fn facing_particle(p: &Particles, grid: &CellGrid, i: usize) -> u32 {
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
