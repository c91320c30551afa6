//! Viscosity and gravity, the explicit part of `docs/model.md` eq. 2.

use super::{by_coupling, felt, Accelerations, FluidContext};
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::{Particles, NO_BODY};

/// Viscosity by the Laplacian model (`docs/model.md` eq. 10, [koshizuka1996]),
/// `ν ∇²u_i = ν 2d/(λ n0) Σ_j (u_j - u_i) w_ij`, the artificial viscosity along the lines of
/// centres (eq. 10b) when `zeta` = α c re is not zero, and gravity: the acceleration of each
/// particle that accelerates, which [`super::tentative_velocities_and_positions`] applies.
/// Walls take part in the viscosity with zero velocity; dummies do not; two particles of one
/// rigid body do not (a rigid body has no internal shear). A rigid particle feels the fluid's
/// dynamic viscosity ρ ν over its own density, so that the viscous pair forces are equal and
/// opposite.
pub fn viscosity_and_gravity(p: &Particles, ctx: &FluidContext, nu: f64, zeta: f64, g: [f64; 2], acc: &mut Accelerations) {
    let ops = ctx.ops;
    acc.fill(&p.kind, |i| {
        let scale = ops.laplacian_coefficient() * ctx.density / ctx.density_of(p, i);
        let coef = nu * scale;
        let no_other_solid = ctx.feels_no_other_solid(&p.kind, i);
        let (sx, sy) = by_coupling!(no_other_solid, velocity_differences(p, ctx.grid, ops, i));
        let (ax, ay) = (coef * sx + g[0], coef * sy + g[1]);
        if zeta == 0.0 {
            return (ax, ay);
        }
        let (cx, cy) = by_coupling!(no_other_solid, approach_along_centres(p, ctx.grid, ops, i));
        (ax + zeta * scale * cx, ay + zeta * scale * cy)
    });
}

/// `Σ_j ((u_j - u_i)·e_ij) e_ij w_ij` over the moving neighbours particle i feels (not of its
/// own body): the relative velocity along each line of centres, the part that compresses or
/// separates a pair. The artificial viscosity (`docs/model.md` eq. 10b, after [monaghan1992])
/// damps it: a central pair force, equal and opposite, so momentum and angular momentum are
/// kept, and it takes kinetic energy out of every pair's relative motion along its line and
/// nothing out of a rigid motion. Walls are left out: the wall's own no-slip is the Laplacian's.
#[inline(always)]
fn approach_along_centres<const NO_OTHER_SOLID: bool>(p: &Particles, grid: &CellGrid, ops: &Operators, i: usize) -> (f64, f64) {
    let (vx, vy, kind, body) = (&p.vx, &p.vy, &p.kind, &p.body);
    let (mut cx, mut cy) = (0.0, 0.0);
    grid.sum_over_neighbors(i, &p.x, &p.y, ops.re, |j, dx, dy, r| {
        let on = felt::<NO_OTHER_SOLID>(p, i, j) & kind[j].moves() & (body[i] == NO_BODY || body[j] != body[i]);
        let w = ops.w(r) * on as u8 as f64;
        let c = ((vx[j] - vx[i]) * dx + (vy[j] - vy[i]) * dy) * w / (r * r);
        cx += c * dx;
        cy += c * dy;
    });
    (cx, cy)
}

/// `Σ_j (u_j - u_i) w_ij` over the neighbours particle i feels viscously.
#[inline(always)]
fn velocity_differences<const NO_OTHER_SOLID: bool>(p: &Particles, grid: &CellGrid, ops: &Operators, i: usize) -> (f64, f64) {
    let (vx, vy, body) = (&p.vx, &p.vy, &p.body);
    let (mut sx, mut sy) = (0.0, 0.0);
    grid.sum_over_neighbors(i, &p.x, &p.y, ops.re, |j, _, _, r| {
        let on = felt::<NO_OTHER_SOLID>(p, i, j) & (body[i] == NO_BODY || body[j] != body[i]);
        let w = ops.w(r) * on as u8 as f64;
        sx += (vx[j] - vx[i]) * w;
        sy += (vy[j] - vy[i]) * w;
    });
    (sx, sy)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{lattice, water};
    use super::*;
    use crate::fluid::tentative_velocities_and_positions;
    use crate::kernel::Operators;

    #[test]
    fn laplacian_of_a_quadratic_velocity_field_is_exact_on_the_lattice() {
        // The MPS Laplacian 2d/(λ n0) Σ (u_j - u_i) w_ij is exact for u = x² + y² (∇²u = 4) on
        // a full lattice, because λ is defined from the same lattice sums.
        let (l0, re) = (0.01, 0.021);
        let ops = Operators::on_lattice(l0, re);
        let (mut p, grid) = lattice(9, l0, re);
        for k in 0..p.len() {
            p.vx[k] = p.x[k] * p.x[k] + p.y[k] * p.y[k];
        }
        let before = p.vx.clone();
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        viscosity_and_gravity(&p, &water(&grid, &ops, 1.0), 1.0, 0.0, [0.0, 0.0], &mut acc);
        tentative_velocities_and_positions(&mut p, &acc, 1.0, None);
        let centre = (0..p.len()).find(|&k| p.id[k] == 40).unwrap();
        assert!((acc.ax[centre] - 4.0).abs() < 1e-9, "∇²u = {}", acc.ax[centre]);
        assert!((p.vx[centre] - before[centre] - 4.0).abs() < 1e-9);
    }

    #[test]
    fn artificial_viscosity_keeps_momentum_dissipates_and_spares_a_rigid_motion() {
        // Central, equal and opposite pair forces (eq. 10b): the total force is zero, the power
        // Σ u_i·a_i is negative for any relative motion, and a rigid motion (translation plus
        // rotation, (u_j - u_i)·r_ij = 0) feels nothing. Rounding only (1e-9 relative).
        let (l0, re) = (0.01, 0.021);
        let ops = Operators::on_lattice(l0, re);
        let (mut p, grid) = lattice(9, l0, re);
        let mut acc = Accelerations::default();
        acc.resize(p.len());
        for k in 0..p.len() {
            let s = (p.id[k] as f64 * 0.7).sin();
            p.vx[k] = 0.3 * s;
            p.vy[k] = 0.2 * (p.id[k] as f64 * 1.3).cos();
        }
        viscosity_and_gravity(&p, &water(&grid, &ops, 1.0), 0.0, 1.0e-3, [0.0, 0.0], &mut acc);
        let (fx, fy): (f64, f64) = (acc.ax.iter().sum(), acc.ay.iter().sum());
        let scale = acc.ax.iter().chain(&acc.ay).map(|a| a.abs()).fold(0.0, f64::max);
        assert!(scale > 0.0 && fx.abs() < 1e-9 * scale && fy.abs() < 1e-9 * scale, "Σ a = ({fx}, {fy}) of {scale}");
        let power: f64 = (0..p.len()).map(|k| p.vx[k] * acc.ax[k] + p.vy[k] * acc.ay[k]).sum();
        assert!(power < 0.0, "power {power}");
        let omega = 2.0;
        for k in 0..p.len() {
            p.vx[k] = 0.5 - omega * p.y[k];
            p.vy[k] = -0.1 + omega * p.x[k];
        }
        viscosity_and_gravity(&p, &water(&grid, &ops, 1.0), 0.0, 1.0e-3, [0.0, 0.0], &mut acc);
        let largest = acc.ax.iter().chain(&acc.ay).map(|a| a.abs()).fold(0.0, f64::max);
        assert!(largest < 1e-9, "a rigid motion is damped by {largest} m/s²");
    }
}
