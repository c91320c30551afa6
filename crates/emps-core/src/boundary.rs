//! Wall boundary condition (`model.md` section 3, "wall pressure").

use rayon::prelude::*;

use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// Each wall particle takes the pressure of the fluid particle facing it, its nearest fluid (or
/// rigid, computed as fluid) neighbour (ties broken by the smaller id), so that the pressure gradient normal to the wall
/// is zero (the paper's wall condition). A wall particle with no fluid within re has P = 0.
/// Dummy particles keep P = 0: they count in the number density only.
pub fn wall_pressure(p: &mut Particles, grid: &CellGrid) {
    let (x, y, kind, id) = (&p.x, &p.y, &p.kind, &p.id);
    let fluid_p = &p.p;
    let facing: Vec<(usize, f64)> = (0..p.len())
        .into_par_iter()
        .with_min_len(512)
        .filter(|&i| kind[i] == Kind::Wall)
        .map(|i| {
            let mut best: Option<(f64, u32, usize)> = None;
            grid.for_each_neighbor(i, x, y, |j, _, _, r| {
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
            (i, best.map_or(0.0, |(_, _, j)| fluid_p[j]))
        })
        .collect();
    for (i, pressure) in facing {
        p.p[i] = pressure;
    }
}
