//! Particle number density (`docs/model.md` eq. 9).

use rayon::prelude::*;

use super::{FluidContext, CHUNK};
use crate::boundary::wall::{WallPressure, FACES_NONE};
use crate::particles::{Kind, Particles};

/// Particle number density at the tentative positions, `n_i = Σ_j w(|r_j - r_i|)` over all
/// particles, dummies included (`docs/model.md` eq. 9), computed for the moving particles. In
/// the same pass each wall particle finds the particle it takes its pressure from
/// ([`WallPressure::source`]), for [`super::equation_of_state`].
pub fn number_density<W: WallPressure>(p: &mut Particles, ctx: &FluidContext, wall: &W, sources: &mut Vec<u32>) {
    sources.resize(p.len(), FACES_NONE);
    let (grid, ops) = (ctx.grid, ctx.ops);
    let re = ops.re;
    let mut n = std::mem::take(&mut p.n);
    let q = &*p;
    let kind = &q.kind;
    n.par_iter_mut().zip(sources.par_iter_mut()).enumerate().with_min_len(CHUNK).for_each(|(i, (n, source))| {
        if kind[i].moves() {
            let mut sum = 0.0;
            grid.sum_over_neighbors(i, &q.x, &q.y, re, |_, _, _, r| sum += ops.w(r));
            *n = sum;
        } else if kind[i] == Kind::Wall {
            *source = wall.source(q, grid, i);
        }
    });
    p.n = n;
}

#[cfg(test)]
mod tests {
    use super::super::tests::{lattice, water};
    use super::*;
    use crate::boundary::wall::Nearest;
    use crate::kernel::Operators;

    #[test]
    fn number_density_of_an_interior_lattice_particle_is_n0() {
        let (l0, re) = (0.01, 0.021);
        let ops = Operators::on_lattice(l0, re);
        let (mut p, grid) = lattice(9, l0, re);
        number_density(&mut p, &water(&grid, &ops, 1000.0), &Nearest, &mut Vec::new());
        let centre = (0..p.len()).find(|&k| p.id[k] == 40).unwrap();
        assert!((p.n[centre] - ops.n0).abs() < 1e-12);
    }
}
