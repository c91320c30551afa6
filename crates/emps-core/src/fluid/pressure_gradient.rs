//! The pressure gradient (`docs/model.md` eq. 13), by the case's model.

use super::{by_coupling, felt, Accelerations, FluidContext};
use crate::config::GradientModel;
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::Particles;

/// Pressure gradient `∇P_i` by the chosen model (`docs/model.md` eq. 13: the E-MPS symmetric form,
/// [oochi2010]; Koshizuka & Oka's, [koshizuka1996]), over the fluid, rigid and wall
/// neighbours, turned into the acceleration `-∇P_i / ρ_i`, with ρ_i the fluid's density or, for a
/// rigid particle, its body's.
pub fn pressure_gradient(p: &Particles, ctx: &FluidContext, model: GradientModel, acc: &mut Accelerations) {
    let ops = ctx.ops;
    acc.fill(&p.kind, |i| {
        let coef = -ops.gradient_coefficient() / ctx.density_of(p, i);
        let (sx, sy) = by_coupling!(ctx.feels_only_water(&p.kind, i), pressure_sum(p, ctx.grid, ops, model, i));
        (coef * sx, coef * sy)
    });
}

/// `Σ_j (P_j + P_base) r_ij w_ij / |r_ij|²` over the neighbours particle i feels, P_base by the
/// gradient model (`-P̂_i`, or `P_i`).
#[inline(always)]
fn pressure_sum<const ONLY_WATER: bool>(p: &Particles, grid: &CellGrid, ops: &Operators, model: GradientModel, i: usize) -> (f64, f64) {
    let (x, y, pr, kind) = (&p.x, &p.y, &p.p, &p.kind);
    let base = match model {
        GradientModel::Koshizuka => {
            let mut min = pr[i];
            grid.for_each_neighbor(i, x, y, |j, _, _, _| {
                if felt::<ONLY_WATER>(kind[j]) {
                    min = min.min(pr[j]);
                }
            });
            -min
        }
        GradientModel::Symmetric => pr[i],
    };
    let (mut sx, mut sy) = (0.0, 0.0);
    grid.sum_over_neighbors(i, x, y, ops.re, |j, dx, dy, r| {
        let w = ops.w(r) * felt::<ONLY_WATER>(kind[j]) as u8 as f64;
        let s = (pr[j] + base) * w / (r * r);
        sx += s * dx;
        sy += s * dy;
    });
    (sx, sy)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{lattice, water};
    use super::*;
    use crate::config::WeightModel;

    #[test]
    fn gradient_of_a_linear_pressure_field_is_exact_in_the_lattice_interior() {
        // On a full square lattice Σ_j e_ij e_ijᵀ w_ij = (n0/2) I for any radial weight, so both
        // models return the exact gradient of a linear field with either weight; only rounding
        // remains (tolerance 1e-9 relative).
        let l0 = 0.01;
        let weights = [(WeightModel::Paper, 0.021), (WeightModel::Wendland, 0.031)];
        for (model, (weight, re)) in [GradientModel::Koshizuka, GradientModel::Symmetric].into_iter().flat_map(|m| weights.map(|w| (m, w)))
        {
            let ops = Operators::with_weight(l0, re, weight);
            let (mut p, grid) = lattice(15, l0, re);
            let (gx, gy) = (3.0e3, -5.0e3);
            for k in 0..p.len() {
                p.p[k] = 1.0e4 + gx * p.x[k] + gy * p.y[k];
            }
            let mut acc = Accelerations::default();
            acc.resize(p.len());
            pressure_gradient(&p, &water(&grid, &ops, 1.0), model, &mut acc);
            let mut checked = 0;
            for k in 0..p.len() {
                let interior = [p.x[k], p.y[k]].iter().all(|&c| c >= 3.0 * l0 && c <= 11.0 * l0);
                if interior {
                    assert!((-acc.ax[k] - gx).abs() < 1e-9 * gx.abs(), "{model:?}: ∂P/∂x = {}", -acc.ax[k]);
                    assert!((-acc.ay[k] - gy).abs() < 1e-9 * gy.abs(), "{model:?}: ∂P/∂y = {}", -acc.ay[k]);
                    checked += 1;
                }
            }
            assert_eq!(checked, 81);
        }
    }
}
