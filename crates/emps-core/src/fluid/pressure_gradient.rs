//! The pressure gradient (`docs/model.md` eq. 13), by the case's model.

use rayon::prelude::*;

use super::rigid_pressure::HydrostaticReference;
use super::{by_coupling, felt, less_hydrostatic, Accelerations, FluidContext, Split, CHUNK};
use crate::config::GradientModel;
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// Pressure gradient `∇P_i` by the chosen model (`docs/model.md` eq. 13: the E-MPS symmetric form,
/// [oochi2010]; Koshizuka & Oka's, [koshizuka1996]; the well-balanced form, eq. 13e, with the
/// context's [`Balance`]), over the fluid, rigid and wall
/// neighbours, turned into the acceleration `-∇P_i / ρ_i`, with ρ_i the fluid's density or, for a
/// rigid particle, its body's. With wall normals, a rigid particle feels each wall neighbour
/// along that wall's normal (eq. 13c); with hydrostatic references, a rigid particle under the
/// water around its block takes the hydrostatic part of the gradient exactly (eq. 13d).
pub fn pressure_gradient(p: &Particles, ctx: &FluidContext, model: GradientModel, acc: &mut Accelerations) {
    let ops = ctx.ops;
    let rigid_apart = !ctx.wall_normals.is_empty() || !ctx.references.is_empty();
    acc.fill(&p.kind, |i| {
        let rho = ctx.density_of(p, i);
        let coef = -ops.gradient_coefficient() / rho;
        if rigid_apart && p.kind[i] == Kind::Rigid {
            let (reference, split) = rigid_fields(p, ctx, model, i);
            let (sx, sy) =
                by_coupling!(ctx.feels_no_other_solid(&p.kind, i), rigid_pressure_sum(p, ctx, model, reference, split, i, false));
            let [gx, gy] = reference.map(|h| h.gradient).or(split.map(|s| s.gradient)).unwrap_or([0.0; 2]);
            return (coef * sx - gx / rho, coef * sy - gy / rho);
        }
        let split = ctx.balance.filter(|_| model == GradientModel::WellBalanced).map(|b| b.split(p, i));
        let (sx, sy) = by_coupling!(ctx.feels_no_other_solid(&p.kind, i), pressure_sum(p, ctx.grid, ops, model, split, i));
        let [gx, gy] = split.map_or([0.0; 2], |s| s.gradient);
        (coef * sx - gx / rho, coef * sy - gy / rho)
    });
}

/// The hydrostatic field rigid particle i takes exactly (eq. 13d: its body's reference, where the
/// particle lies under the water around it) and otherwise eq. 13e's split, as [`pressure_gradient`]
/// takes them.
fn rigid_fields(p: &Particles, ctx: &FluidContext, model: GradientModel, i: usize) -> (Option<HydrostaticReference>, Option<Split>) {
    let reference = ctx.references.get(p.body[i] as usize).copied().flatten().filter(|h| h.at(p.x[i], p.y[i]) > 0.0);
    let split = ctx.balance.filter(|_| model == GradientModel::WellBalanced && reference.is_none()).map(|b| b.split(p, i));
    (reference, split)
}

/// The walls' share of the acceleration [`pressure_gradient`] gives each rigid particle (zero for
/// the other particles): with the paper's contacts, in which the walls' pressure holds a block on
/// the bed, the bed's reaction on the block (`docs/model.md` eq. 7e).
pub fn wall_reaction(p: &Particles, ctx: &FluidContext, model: GradientModel, out: &mut Vec<[f64; 2]>) {
    out.clear();
    out.resize(p.len(), [0.0; 2]);
    out.par_iter_mut().enumerate().with_min_len(CHUNK).for_each(|(i, a)| {
        if p.kind[i] == Kind::Rigid {
            let coef = -ctx.ops.gradient_coefficient() / ctx.density_of(p, i);
            let (reference, split) = rigid_fields(p, ctx, model, i);
            let (sx, sy) = rigid_pressure_sum::<false>(p, ctx, model, reference, split, i, true);
            *a = [coef * sx, coef * sy];
        }
    });
}

/// The mean hydrostatic offset of the well-balanced gradient (`docs/model.md` eq. 13e) for every
/// particle k: `ā_k = Σ_j a_j w_kj / Σ_j w_kj`, a_j = P_j - ρ0 g·r_j, over the water and the
/// blocks' particles within re of k (walls left out: those beyond the water's reach carry no
/// pressure), k itself left out (the paper's weight is singular at 0); a_k where none is near.
/// `gradient` is ρ0 g. In water at rest a is the same everywhere, whatever the neighbourhood, so
/// that ā is exact at the free surface and along the walls as well.
pub fn hydrostatic_offsets(p: &Particles, ctx: &FluidContext, gradient: [f64; 2], offsets: &mut Vec<f64>) {
    offsets.resize(p.len(), 0.0);
    let (x, y, kind) = (&p.x, &p.y, &p.kind);
    offsets.par_iter_mut().enumerate().with_min_len(CHUNK).for_each(|(i, mean)| {
        let (mut sum, mut weights) = (0.0, 0.0);
        if kind[i].interacts() {
            ctx.grid.sum_over_neighbors(i, x, y, ctx.ops.re, |j, _, _, r| {
                if kind[j].interacts() && kind[j] != Kind::Wall {
                    let w = ctx.ops.w(r);
                    sum += w * less_hydrostatic(p, j, gradient);
                    weights += w;
                }
            });
        }
        *mean = if weights > 0.0 { sum / weights } else { less_hydrostatic(p, i, gradient) };
    });
}

/// The `P_base` of the gradient model for particle i: `-P̂_i`, `P_i`, or with eq. 13e's `split`
/// `P_i - β ρ0 g·r_i - 2 β (ā_i - P_b)`.
#[inline(always)]
fn base_pressure<const NO_OTHER_SOLID: bool>(p: &Particles, grid: &CellGrid, model: GradientModel, split: Option<Split>, i: usize) -> f64 {
    let (x, y, pr) = (&p.x, &p.y, &p.p);
    if let Some(s) = split {
        return s.pressure(p, i) - s.shift;
    }
    match model {
        GradientModel::Koshizuka => {
            let mut min = pr[i];
            grid.for_each_neighbor(i, x, y, |j, _, _, _| {
                if felt::<NO_OTHER_SOLID>(p, i, j) {
                    min = min.min(pr[j]);
                }
            });
            -min
        }
        // the well-balanced form without its offsets (a context that has none) is the symmetric form
        GradientModel::Symmetric | GradientModel::WellBalanced => pr[i],
    }
}

/// `Σ_j (P_j + P_base) r_ij w_ij / |r_ij|²` over the neighbours particle i feels, P_base by the
/// gradient model ([`base_pressure`]); with eq. 13e's `split`, P_j - β ρ0 g·r_j for P_j: with β = 1
/// the pair term is a_i + a_j - 2 ā_i + 2 P_b, a = P - ρ0 g·r.
#[inline(always)]
fn pressure_sum<const NO_OTHER_SOLID: bool>(
    p: &Particles,
    grid: &CellGrid,
    ops: &Operators,
    model: GradientModel,
    split: Option<Split>,
    i: usize,
) -> (f64, f64) {
    let (x, y) = (&p.x, &p.y);
    let base = base_pressure::<NO_OTHER_SOLID>(p, grid, model, split, i);
    let [gx, gy] = split.map_or([0.0; 2], |s| s.gradient);
    let (mut sx, mut sy) = (0.0, 0.0);
    grid.sum_over_neighbors(i, x, y, ops.re, |j, dx, dy, r| {
        let w = ops.w(r) * felt::<NO_OTHER_SOLID>(p, i, j) as u8 as f64;
        let s = (less_hydrostatic(p, j, [gx, gy]) + base) * w / (r * r);
        sx += s * dx;
        sy += s * dy;
    });
    (sx, sy)
}

/// The sum of [`pressure_sum`] for a rigid particle, with each wall neighbour's term
/// `(P_j + P_base) (r_ij·n_j) n_j w_ij / |r_ij|²` along its wall's normal n_j when `normals` are
/// given (`docs/model.md` eq. 13c): a wall pushes a block off it, never along it, as a smooth
/// surface does; the lattice of its particles has no grip on a block (no lattice potential).
/// With `NO_OTHER_SOLID` (the DEM's coupling) the particle feels the water, its own block and,
/// along their normals, the walls, not the other blocks: the walls carry the pressure of the
/// water that seeps under a block on a real bed (its uplift), the contacts the solid's push.
/// With a `reference` P_h, every pressure is taken less P_h at its particle (eq. 13d): the sum is
/// then that of the departure from hydrostatics, whose gradient the caller adds exactly, and it
/// is the symmetric form's whatever the water's: the departure carries no background pressure,
/// and on a face, where a block's particle has water on one side only, 13b's one-sided
/// difference P_j - P̂_i would give the face half the push of the water's pressure excess (its
/// added mass and drag halved). The DEM's coupling leaves out the pairs of two of the block's
/// particles both under the water's level: their terms, P̆_i + P̆_j each way, cancel in the
/// block's force and torque, and would only load its particles with internal stresses, which the
/// collisions (eq. 15) then turned into a spurious support on the film under a block resting on
/// the bed (`validation/resting_block`); a pair across the level is felt both ways. With
/// `walls_only`, the sum of the wall neighbours' terms alone.
fn rigid_pressure_sum<const NO_OTHER_SOLID: bool>(
    p: &Particles,
    ctx: &FluidContext,
    model: GradientModel,
    reference: Option<HydrostaticReference>,
    split: Option<Split>,
    i: usize,
    walls_only: bool,
) -> (f64, f64) {
    let (x, y, pr, kind, id) = (&p.x, &p.y, &p.p, &p.kind, &p.id);
    let (grid, ops, normals) = (ctx.grid, ctx.ops, ctx.wall_normals);
    let shifted = |k: usize| match (reference, split) {
        (Some(h), _) => pr[k] - h.at(x[k], y[k]),
        (None, Some(s)) => s.pressure(p, k),
        (None, None) => pr[k],
    };
    let both_under = |j: usize| NO_OTHER_SOLID && kind[j] == Kind::Rigid && reference.is_some_and(|h| h.at(x[j], y[j]) > 0.0);
    let feels = |j: usize| (kind[j] == Kind::Wall && !normals.is_empty()) || (felt::<NO_OTHER_SOLID>(p, i, j) && !both_under(j));
    let base = match model {
        _ if split.is_some() => base_pressure::<NO_OTHER_SOLID>(p, grid, model, split, i),
        GradientModel::Koshizuka if reference.is_none() => {
            let mut min = shifted(i);
            grid.for_each_neighbor(i, x, y, |j, _, _, _| {
                if feels(j) {
                    min = min.min(shifted(j));
                }
            });
            -min
        }
        _ => shifted(i),
    };
    let (mut sx, mut sy) = (0.0, 0.0);
    grid.for_each_neighbor(i, x, y, |j, dx, dy, r| {
        if !feels(j) || (walls_only && kind[j] != Kind::Wall) {
            return;
        }
        let (ex, ey) = if kind[j] == Kind::Wall && !normals.is_empty() {
            let n = normals[id[j] as usize];
            let along = dx * n[0] + dy * n[1];
            (along * n[0], along * n[1])
        } else {
            (dx, dy)
        };
        let s = (shifted(j) + base) * ops.w(r) / (r * r);
        sx += s * ex;
        sy += s * ey;
    });
    (sx, sy)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{hydrostatic_water, lattice, water};
    use super::*;
    use crate::config::WeightModel;
    use crate::fluid::{Balance, SHIFTED_BACKGROUND_SHARE};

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

    /// A square lattice of `side` × `side` water particles, spacing l0, the block 0 taking the
    /// columns and rows in `block`; sorted into a grid of cells `re` wide.
    fn block_in_water(l0: f64, side: usize, block: std::ops::Range<usize>, re: f64) -> (Particles, CellGrid) {
        let mut p = Particles::default();
        for j in 0..side {
            for i in 0..side {
                let (x, y) = (i as f64 * l0, j as f64 * l0);
                if block.contains(&i) && block.contains(&j) {
                    p.push_in_body(x, y, Kind::Rigid, 0);
                } else {
                    p.push(x, y, Kind::Fluid);
                }
            }
        }
        let mut grid = CellGrid::new([-l0, -l0], [(side + 1) as f64 * l0, (side + 1) as f64 * l0], re);
        grid.sort(&mut p);
        (p, grid)
    }

    #[test]
    fn with_the_dems_coupling_a_block_under_uniform_pressure_feels_no_force_on_its_faces() {
        // Water and a 4 × 4 block of one lattice, all at one pressure: the symmetric form's pair
        // sum over a full neighbourhood, water and the block's own particles, is zero for every
        // rigid particle (rounding: 1e-9 of the term of one neighbour). Over the water alone a
        // face particle weighs its own pressure one-sidedly and is pushed into the block.
        use crate::fluid::RigidCoupling;
        use crate::particles::Kind;
        let (l0, pressure) = (0.01, 1.0e3);
        let ops = Operators::with_weight(l0, 3.1 * l0, WeightModel::Wendland);
        let (mut p, grid) = block_in_water(l0, 15, 6..10, ops.re);
        p.p.iter_mut().for_each(|v| *v = pressure);
        let scale = ops.gradient_coefficient() * pressure / l0;
        let body_density = [1000.0];
        let dem = FluidContext { body_density: &body_density, coupling: RigidCoupling::NoOtherSolid, ..water(&grid, &ops, 1000.0) };
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        pressure_gradient(&p, &dem, GradientModel::Symmetric, &mut acc);
        let rigid: Vec<usize> = (0..p.len()).filter(|&k| p.kind[k] == Kind::Rigid).collect();
        assert_eq!(rigid.len(), 16);
        for &k in &rigid {
            let a = acc.ax[k].hypot(acc.ay[k]) * 1000.0;
            assert!(a < 1e-9 * scale, "rigid particle at ({}, {}): |∇P| = {a} Pa/m", p.x[k], p.y[k]);
        }
        // The water alone: the corner particle at (6, 6) l0 is pushed up and right, into the block.
        let corner = rigid.iter().copied().find(|&k| (p.x[k] - 0.06).abs() < 1e-12 && (p.y[k] - 0.06).abs() < 1e-12).unwrap();
        let (mut sx, mut sy) = (0.0, 0.0);
        grid.sum_over_neighbors(corner, &p.x, &p.y, ops.re, |j, dx, dy, r| {
            if p.kind[j] == Kind::Fluid {
                let s = 2.0 * pressure * ops.w(r) / (r * r);
                sx += s * dx;
                sy += s * dy;
            }
        });
        assert!(sx < -0.1 * pressure / l0 && sy < -0.1 * pressure / l0, "the water alone: sum ({sx}, {sy})");
    }

    #[test]
    fn with_the_dems_coupling_a_block_wholly_under_the_level_feels_no_stress_of_its_own() {
        // A 10 × 10 block in hydrostatic water, wholly under the level, its particles loaded with
        // uneven pressures (internal stresses): with eq. 13d's reference the pairs of two of its
        // particles are left out, so that a particle farther than re from the water feels the
        // exact buoyancy ρ_w g / ρ_r and nothing else (rounding: 1e-9 g); felt, the uneven
        // pressures would push it about.
        use crate::fluid::RigidCoupling;
        let (l0, rho, rho_r, g, depth) = (0.01, 1000.0, 2000.0, 9.81, 0.3);
        let ops = Operators::with_weight(l0, 3.1 * l0, WeightModel::Wendland);
        let (mut p, grid) = block_in_water(l0, 24, 7..17, ops.re);
        for k in 0..p.len() {
            p.p[k] = match p.kind[k] {
                Kind::Rigid => 1.0e3 * (p.id[k] % 7) as f64,
                _ => rho * g * (depth - p.y[k]),
            };
        }
        let reference = [Some(HydrostaticReference { origin: [0.0, 0.0], level: rho * g * depth, gradient: [0.0, -rho * g] })];
        let body_density = [rho_r];
        let ctx = FluidContext {
            references: &reference,
            body_density: &body_density,
            coupling: RigidCoupling::NoOtherSolid,
            ..water(&grid, &ops, rho)
        };
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        pressure_gradient(&p, &ctx, GradientModel::Symmetric, &mut acc);
        let inner: Vec<usize> = (0..p.len())
            .filter(|&k| {
                p.kind[k] == Kind::Rigid
                    && (0..p.len()).all(|j| p.kind[j] != Kind::Fluid || (p.x[j] - p.x[k]).hypot(p.y[j] - p.y[k]) >= ops.re)
            })
            .collect();
        assert_eq!(inner.len(), 16, "the block's particles beyond re of the water");
        for &k in &inner {
            assert!(acc.ax[k].abs() < 1e-9 * g, "sideways: {}", acc.ax[k]);
            assert!((acc.ay[k] - rho * g / rho_r).abs() < 1e-9 * g, "up: {} (exact {})", acc.ay[k], rho * g / rho_r);
        }
    }

    #[test]
    fn water_at_rest_over_a_hydrostatic_wall_feels_no_net_force_in_the_first_rows() {
        // Water with P = ρ g (H - y) over four wall layers with the hydrostatic condition
        // (Adami et al. 2012): each wall particle within re of the water gets the continued
        // field ρ g (H - y_w) exactly,
        // so every fluid particle, the rows next to the wall included, has a full neighbourhood
        // with a linear field, and the symmetric gradient returns ρ g exactly: -∇P/ρ + g = 0 to
        // rounding (1e-9 relative).
        use crate::boundary::wall::Hydrostatic;
        use crate::fluid::equation_of_state::wall_pressure;
        use crate::particles::Kind;
        let (l0, rho, g) = (0.01, 1000.0, 9.81);
        let ops = Operators::with_weight(l0, 3.1 * l0, WeightModel::Wendland);
        let (cols, rows, layers, depth) = (21, 12, 4, 0.12);
        let mut p = Particles::default();
        for j in -layers..rows {
            for i in 0..cols {
                p.push((i as f64 + 0.5) * l0, (j as f64 + 0.5) * l0, if j < 0 { Kind::Wall } else { Kind::Fluid });
            }
        }
        let mut grid = CellGrid::new([-l0, -(layers as f64 + 1.0) * l0], [(cols + 1) as f64 * l0, (rows + 1) as f64 * l0], ops.re);
        grid.sort(&mut p);
        for k in 0..p.len() {
            p.p[k] = if p.kind[k] == Kind::Fluid { rho * g * (depth - p.y[k]) } else { -1.0 };
        }
        let wall = Hydrostatic { ops: &ops, density: rho, gravity: [0.0, -g] };
        let sources = vec![0; p.len()];
        wall_pressure(&mut p, &grid, &wall, &sources);
        let reached = |k: usize| p.y[k] > 0.5 * l0 - ops.re;
        for k in (0..p.len()).filter(|&k| p.kind[k] == Kind::Wall && reached(k)) {
            let exact = rho * g * (depth - p.y[k]);
            assert!((p.p[k] - exact).abs() < 1e-9 * exact, "wall at y = {}: P = {} (exact {exact})", p.y[k], p.p[k]);
        }
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        pressure_gradient(&p, &water(&grid, &ops, rho), GradientModel::Symmetric, &mut acc);
        let mut checked = 0;
        for k in 0..p.len() {
            let away_from_sides = p.x[k] > 4.0 * l0 && p.x[k] < (cols - 4) as f64 * l0;
            if p.kind[k] == Kind::Fluid && away_from_sides && p.y[k] < 4.0 * l0 {
                assert!(acc.ax[k].abs() < 1e-9 * g, "x acceleration {} at y = {}", acc.ax[k], p.y[k]);
                assert!((acc.ay[k] - g).abs() < 1e-9 * g, "-∂P/∂y / ρ = {} at y = {} (exact {g})", acc.ay[k], p.y[k]);
                checked += 1;
            }
        }
        assert_eq!(checked, 4 * 13);
    }

    /// The accelerations of the well-balanced gradient (eq. 13e) on `p`, water of 1000 kg/m³
    /// under g = 9.81 m/s².
    fn well_balanced(p: &Particles, grid: &CellGrid, ops: &Operators, shifted: bool) -> Accelerations {
        let gradient = [0.0, -1000.0 * 9.81];
        let ctx = water(grid, ops, 1000.0);
        let mut offsets = Vec::new();
        hydrostatic_offsets(p, &ctx, gradient, &mut offsets);
        let balance = Balance::new(gradient, &offsets, ops.re, shifted);
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        pressure_gradient(p, &FluidContext { balance: Some(balance), ..ctx }, GradientModel::WellBalanced, &mut acc);
        acc
    }

    #[test]
    fn well_balanced_water_at_rest_feels_no_net_force_below_the_surface_layer_the_rows_on_the_bed_included() {
        // In water at rest a = P - ρ0 g·r is one constant, so ā is exact whatever the
        // neighbourhood, the pairs of eq. 13e all carry 2 P_b, whose sum over a full lattice
        // neighbourhood is 0, and β ρ0 g plus (1 - β) of 13a's exact lattice sum is ρ0 g: every
        // particle deeper than re (where β > 0 and the neighbourhood is full, walls included)
        // gets -∇P/ρ = g exactly, to rounding (1e-9 relative).
        let (l0, g) = (0.01, 9.81);
        let ops = Operators::with_weight(l0, 3.1 * l0, WeightModel::Wendland);
        let (p, grid, depth) = hydrostatic_water(&ops, l0, 16, None);
        let acc = well_balanced(&p, &grid, &ops, false);
        let mut checked = 0;
        for k in 0..p.len() {
            let away_from_sides = p.x[k] > 4.0 * l0 && p.x[k] < 17.0 * l0;
            if p.kind[k] == crate::particles::Kind::Fluid && away_from_sides && depth - p.y[k] > ops.re {
                assert!(acc.ax[k].abs() < 1e-9 * g, "x acceleration {} at y = {}", acc.ax[k], p.y[k]);
                assert!((acc.ay[k] - g).abs() < 1e-9 * g, "-∂P/∂y / ρ = {} at y = {} (exact {g})", acc.ay[k], p.y[k]);
                checked += 1;
            }
        }
        assert_eq!(checked, 13 * 13);
    }

    #[test]
    fn the_well_balanced_lattice_is_only_as_stiff_as_the_water_one_influence_radius_under_the_surface() {
        // A particle 0.19 m deep moved a fifth of a spacing sideways, every pressure hydrostatic:
        // 13a pushes it back with a stiffness of its absolute pressure (the pairs' 2 P, 1.9 kPa:
        // the elastic lattice under eq. 9 of docs/model.md); eq. 13e's pairs carry 2 P_b, P_b =
        // ρ0 |g| re (0.30 kPa), exactly as 13a would in water of uniform pressure P_b (to 1e-9
        // relative): six times softer here, and no stiffer at any depth.
        use crate::particles::Kind;
        let l0 = 0.01;
        let ops = Operators::with_weight(l0, 3.1 * l0, WeightModel::Wendland);
        let moved = Some(((10, 1), [0.2 * l0, 0.0]));
        let (p, grid, _) = hydrostatic_water(&ops, l0, 20, moved);
        let k = (0..p.len()).find(|&k| p.kind[k] == Kind::Fluid && (p.x[k] - 10.7 * l0).abs() < 1e-9).unwrap();
        let balanced = well_balanced(&p, &grid, &ops, false).ax[k];
        let mut symmetric = Accelerations::default();
        symmetric.resize(p.len());
        pressure_gradient(&p, &water(&grid, &ops, 1000.0), GradientModel::Symmetric, &mut symmetric);
        let mut uniform = p.clone();
        uniform.p.iter_mut().for_each(|pr| *pr = 1000.0 * 9.81 * ops.re);
        let mut background = Accelerations::default();
        background.resize(p.len());
        pressure_gradient(&uniform, &water(&grid, &ops, 1000.0), GradientModel::Symmetric, &mut background);
        assert!(balanced < 0.0 && symmetric.ax[k] < 0.0, "both push it back: {balanced}, {}", symmetric.ax[k]);
        assert!((balanced - background.ax[k]).abs() < 1e-9 * background.ax[k].abs(), "{balanced} against {}", background.ax[k]);
        assert!(symmetric.ax[k] / balanced > 5.0, "13a {} against 13e {balanced}", symmetric.ax[k]);
        // With the particle shifting of eq. 13f the pairs keep P_b = P_s / 4: a quarter of that.
        let shifted = well_balanced(&p, &grid, &ops, true).ax[k];
        assert!((shifted - SHIFTED_BACKGROUND_SHARE * balanced).abs() < 1e-9 * balanced.abs(), "{shifted} against {balanced}");
    }

    #[test]
    fn a_smooth_wall_pushes_a_rigid_particle_off_it_and_never_along_it() {
        // A rigid particle a quarter spacing off the lattice of a bed of uniform pressure: along
        // each pair the bed's particles push it along the bed; along their normal (eq. 13c) the
        // force along the bed is exactly 0 and the push off the bed remains.
        use crate::particles::Kind;
        let (l0, re) = (0.01, 0.031);
        let ops = Operators::with_weight(l0, re, WeightModel::Wendland);
        let mut p = Particles::default();
        for j in 0..4 {
            for i in 0..12 {
                p.push((i as f64 + 0.5) * l0, -(j as f64 + 0.5) * l0, Kind::Wall);
            }
        }
        p.push_in_body(6.25 * l0, 0.5 * l0, Kind::Rigid, 0);
        let mut grid = CellGrid::new([-l0, -5.0 * l0], [13.0 * l0, 2.0 * l0], re);
        grid.sort(&mut p);
        p.p.iter_mut().for_each(|pr| *pr = 1.0e3);
        let rigid = (0..p.len()).find(|&k| p.kind[k] == Kind::Rigid).unwrap();
        let normals = vec![[0.0, 1.0]; p.next_id as usize];
        let mut along = Vec::new();
        for wall_normals in [&[][..], &normals[..]] {
            let ctx = FluidContext { wall_normals, body_density: &[2000.0], ..water(&grid, &ops, 1000.0) };
            let mut acc = Accelerations::default();
            acc.resize(p.len());
            pressure_gradient(&p, &ctx, GradientModel::Symmetric, &mut acc);
            assert!(acc.ay[rigid] > 0.0, "the bed pushes the particle off it");
            along.push(acc.ax[rigid]);
        }
        assert!(along[0].abs() > 1e-3 * 1.0e3 / (2000.0 * l0), "along each pair: {}", along[0]);
        assert_eq!(along[1], 0.0, "along the normal");
    }

    #[test]
    fn a_well_balanced_rigid_particle_gets_the_hydrostatic_gradient_whatever_its_neighbours_spacing() {
        // A rigid particle on the bed with water beside it at a gap 8 % wider on its left than on
        // its right, in the hydrostatic field P = ρ g (H − y) (the walls carrying it too): over
        // the pairs (13a) the uneven spacing leaves a sideways force of the absolute pressure's
        // order; well balanced (13d) the particle gets −∇P/ρ_r = ρ g / ρ_r up and nothing
        // sideways, to rounding (1e-9 relative).
        use super::super::rigid_pressure::HydrostaticReference;
        use crate::particles::Kind;
        let (l0, re, rho, rho_r, g, depth) = (0.01, 0.031, 1000.0, 2000.0, 9.81, 0.2);
        let ops = Operators::with_weight(l0, re, WeightModel::Wendland);
        let mut p = Particles::default();
        for j in -4..8 {
            for i in -6..7 {
                let (x, y) = (i as f64 * l0, (j as f64 + 0.5) * l0);
                match (i, j) {
                    (0, 0) => p.push_in_body(x, y, Kind::Rigid, 0),
                    (_, j) if j < 0 => p.push(x, y, Kind::Wall),
                    (i, _) if i < 0 => p.push(x - 0.08 * l0, y, Kind::Fluid),
                    _ => p.push(x, y, Kind::Fluid),
                }
            }
        }
        let mut grid = CellGrid::new([-8.0 * l0, -5.0 * l0], [8.0 * l0, 9.0 * l0], re);
        grid.sort(&mut p);
        for k in 0..p.len() {
            p.p[k] = rho * g * (depth - p.y[k]);
        }
        let rigid = (0..p.len()).find(|&k| p.kind[k] == Kind::Rigid).unwrap();
        let reference = [Some(HydrostaticReference { origin: [0.0, 0.0], level: rho * g * depth, gradient: [0.0, -rho * g] })];
        let mut sideways = Vec::new();
        for references in [&[][..], &reference[..]] {
            let normals = vec![[0.0, 1.0]; p.next_id as usize];
            let ctx = FluidContext { wall_normals: &normals, references, body_density: &[rho_r], ..water(&grid, &ops, rho) };
            let mut acc = Accelerations::default();
            acc.resize(p.len());
            pressure_gradient(&p, &ctx, GradientModel::Symmetric, &mut acc);
            sideways.push(acc.ax[rigid]);
            if !references.is_empty() {
                assert!((acc.ay[rigid] - rho * g / rho_r).abs() < 1e-9 * g, "up: {} (exact {})", acc.ay[rigid], rho * g / rho_r);
            }
        }
        assert!(sideways[0].abs() > 1e-2 * rho * g / rho_r, "over the pairs: {}", sideways[0]);
        assert!(sideways[1].abs() < 1e-9 * g, "well balanced: {}", sideways[1]);
    }
}
