//! The stages of an E-MPS step for the fluid (`model.md` section 1, eqs. 1–2), one function per
//! stage. Each stage is a loop over particles, in parallel, in which particle i reads its
//! neighbours and writes only its own entries: the result does not depend on the thread count.

use rayon::prelude::*;

use crate::boundary::{facing_particle, FACES_NONE};
use crate::config::GradientModel;
use crate::contact::ContactModel;
use crate::kernel::{weight_within, Operators};
use crate::neighbors::{displacement2, CellGrid};
use crate::particles::{Kind, Particles, NO_BODY, STREAM_CHUNK};

/// Minimum number of particles a rayon task takes in a pass over neighbours (keeps the tasks
/// larger than their overhead).
const CHUNK: usize = 512;

/// Per-particle accelerations, reused between steps.
#[derive(Clone, Debug, Default)]
pub struct Accelerations {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
}

impl Accelerations {
    pub fn resize(&mut self, n: usize) {
        self.ax.resize(n, 0.0);
        self.ay.resize(n, 0.0);
    }

    /// Sets `a_i = f(i)` for the particles that accelerate and 0 for the others.
    fn fill<F: Fn(usize) -> (f64, f64) + Sync>(&mut self, kind: &[Kind], f: F) {
        self.ax
            .par_iter_mut()
            .zip(self.ay.par_iter_mut())
            .enumerate()
            .with_min_len(CHUNK)
            .for_each(|(i, (ax, ay))| {
                (*ax, *ay) = if kind[i].accelerates() { f(i) } else { (0.0, 0.0) };
            });
    }
}

/// Density of particle i: the fluid's, or for a rigid particle its body's, kg/m³.
#[inline(always)]
fn density(kind: &[Kind], body: &[u32], i: usize, rho: f64, body_density: &[f64]) -> f64 {
    if kind[i] == Kind::Rigid {
        body_density[body[i] as usize]
    } else {
        rho
    }
}

/// Whether particle i feels only the water (fluid and inflow particles) in the fluid stages: a
/// rigid particle with the DEM contacts, whose block meets the bed, the walls and the other
/// blocks through [`crate::contact`] instead.
#[inline(always)]
fn feels_only_water(contact: ContactModel, kind: &[Kind], i: usize) -> bool {
    contact == ContactModel::Dem && kind[i] == Kind::Rigid
}

/// Whether a neighbour of this kind takes part in the fluid stages: any but a dummy, and with
/// `ONLY_WATER` (see [`feels_only_water`]) only the water. A const parameter, so that the
/// paper's model pays nothing for the test in its loops.
#[inline(always)]
fn felt<const ONLY_WATER: bool>(kind: Kind) -> bool {
    kind.interacts() & (!ONLY_WATER | matches!(kind, Kind::Fluid | Kind::Inflow))
}

/// Calls `f::<true>()` for a particle that feels only the water, `f::<false>()` otherwise.
macro_rules! by_coupling {
    ($only_water:expr, $f:ident($($arg:expr),*)) => {
        if $only_water { $f::<true>($($arg),*) } else { $f::<false>($($arg),*) }
    };
}

/// Viscosity (Laplacian model, `ν ∇²u_i = ν 2d/(λ n0) Σ_j (u_j - u_i) w_ij`, Koshizuka & Oka
/// 1996) and gravity, the explicit part of `model.md` eq. 2: the acceleration `ν ∇²u + g` of
/// each particle that accelerates, which [`tentative_velocities_and_positions`] applies.
/// Walls take part with zero velocity; dummies do not; two particles of one rigid body do not
/// (a rigid body has no internal shear). A rigid particle feels the fluid's dynamic viscosity
/// ρ ν over its own density, so that the viscous pair forces are equal and opposite; with the
/// DEM contacts, from the water only.
#[allow(clippy::too_many_arguments)]
pub fn viscosity_and_gravity(
    p: &Particles,
    grid: &CellGrid,
    ops: &Operators,
    nu: f64,
    g: [f64; 2],
    rho: f64,
    body_density: &[f64],
    contact: ContactModel,
    acc: &mut Accelerations,
) {
    acc.fill(&p.kind, |i| {
        let coef = nu * ops.laplacian_coefficient() * rho / density(&p.kind, &p.body, i, rho, body_density);
        let (sx, sy) = by_coupling!(feels_only_water(contact, &p.kind, i), velocity_differences(p, grid, ops.re, i));
        (coef * sx + g[0], coef * sy + g[1])
    });
}

/// `Σ_j (u_j - u_i) w_ij` over the neighbours particle i feels viscously.
#[inline(always)]
fn velocity_differences<const ONLY_WATER: bool>(p: &Particles, grid: &CellGrid, re: f64, i: usize) -> (f64, f64) {
    let (vx, vy, kind, body) = (&p.vx, &p.vy, &p.kind, &p.body);
    let (mut sx, mut sy) = (0.0, 0.0);
    grid.sum_over_neighbors(i, &p.x, &p.y, re, |j, _, _, r| {
        let on = felt::<ONLY_WATER>(kind[j]) & (body[i] == NO_BODY || body[j] != body[i]);
        let w = weight_within(r, re) * on as u8 as f64;
        sx += (vx[j] - vx[i]) * w;
        sy += (vy[j] - vy[i]) * w;
    });
    (sx, sy)
}

/// The fastest of a set of velocities, found by |u|² and measured by `hypot` only at the end:
/// the same value as the largest `hypot`, at one `hypot` per reduction instead of one per
/// particle.
#[derive(Clone, Copy)]
struct Fastest {
    speed2: f64,
    u: (f64, f64),
}

impl Fastest {
    const NONE: Fastest = Fastest { speed2: 0.0, u: (0.0, 0.0) };

    fn of(ux: f64, uy: f64) -> Self {
        Fastest { speed2: ux * ux + uy * uy, u: (ux, uy) }
    }

    fn max(a: Self, b: Self) -> Self {
        match a.speed2.total_cmp(&b.speed2) {
            std::cmp::Ordering::Greater => a,
            std::cmp::Ordering::Less => b,
            std::cmp::Ordering::Equal if a.speed() >= b.speed() => a,
            std::cmp::Ordering::Equal => b,
        }
    }

    fn speed(self) -> f64 {
        self.u.0.hypot(self.u.1)
    }
}

/// Tentative velocities and positions of the explicit part of `model.md` eq. 2: `u* = u + Δt a`
/// with the acceleration of [`viscosity_and_gravity`] (zero for the particles that do not
/// accelerate), and `r* = r + Δt u*` for the moving particles. Returns the largest squared
/// displacement since the neighbour search's last sort at `sorted_at` (for
/// [`CellGrid::update_knowing`]), measured in the same pass.
pub fn tentative_velocities_and_positions(p: &mut Particles, acc: &Accelerations, dt: f64, sorted_at: Option<(&[f64], &[f64])>) -> Option<f64> {
    let kind = &p.kind;
    let since = sorted_at.filter(|(x0, _)| x0.len() == kind.len());
    let largest2 = p
        .x
        .par_iter_mut()
        .zip(p.y.par_iter_mut())
        .zip(p.vx.par_iter_mut().zip(p.vy.par_iter_mut()))
        .zip(acc.ax.par_iter().zip(acc.ay.par_iter()))
        .enumerate()
        .with_min_len(STREAM_CHUNK)
        .map(|(i, (((x, y), (vx, vy)), (ax, ay)))| {
            *vx += dt * ax;
            *vy += dt * ay;
            if kind[i].moves() {
                *x += dt * *vx;
                *y += dt * *vy;
            }
            since.map_or(0.0, |(x0, y0)| displacement2(*x - x0[i], *y - y0[i]))
        })
        .reduce(|| 0.0, f64::max);
    since.map(|_| largest2)
}

/// Particle number density at the tentative positions, `n_i = Σ_j w(|r_j - r_i|)` over all
/// particles, dummies included (`model.md` section 1), computed for the moving particles. In the
/// same pass each wall particle finds the particle facing it ([`facing_particle`]), whose
/// pressure it takes in [`equation_of_state`].
pub fn number_density(p: &mut Particles, grid: &CellGrid, ops: &Operators, facing: &mut Vec<u32>) {
    facing.resize(p.len(), FACES_NONE);
    let mut n = std::mem::take(&mut p.n);
    let q = &*p;
    let kind = &q.kind;
    n.par_iter_mut().zip(facing.par_iter_mut()).enumerate().with_min_len(CHUNK).for_each(|(i, (n, facing))| {
        if kind[i].moves() {
            let mut sum = 0.0;
            grid.sum_over_neighbors(i, &q.x, &q.y, ops.re, |_, _, _, r| sum += weight_within(r, ops.re));
            *n = sum;
        } else if kind[i] == Kind::Wall {
            *facing = facing_particle(q, grid, i);
        }
    });
    p.n = n;
}

/// Equation of state of E-MPS, `P_i = c² ρ0 (n_i - n0) / n0`, negative values clipped to 0
/// (`model.md` section 1); the free surface, where n < n0, comes out at P = 0. A wall particle
/// takes the pressure of the particle facing it (`model.md` section 3, the wall pressure), 0 if
/// none does; dummies keep 0.
pub fn equation_of_state(p: &mut Particles, ops: &Operators, c: f64, rho0: f64, facing: &[u32]) {
    let stiffness = c * c * rho0 / ops.n0;
    let eos = |n: f64| (stiffness * (n - ops.n0)).max(0.0);
    let (n, kind) = (&p.n, &p.kind);
    p.p.par_iter_mut().enumerate().with_min_len(STREAM_CHUNK).for_each(|(i, pi)| {
        if kind[i].moves() {
            *pi = eos(n[i]);
        } else if kind[i] == Kind::Wall {
            *pi = match facing[i] {
                FACES_NONE => 0.0,
                j => eos(n[j as usize]),
            };
        }
    });
}

/// Pressure gradient `∇P_i`, by the chosen model (Koshizuka & Oka 1996; E-MPS symmetric form),
/// over the fluid, rigid and wall neighbours, turned into the acceleration `-∇P_i / ρ_i`, with
/// ρ_i the fluid's density or, for a rigid particle, its body's (`body_density`, kg/m³). With
/// the DEM contacts a rigid particle feels the water's pressure only.
#[allow(clippy::too_many_arguments)]
pub fn pressure_gradient(
    p: &Particles,
    grid: &CellGrid,
    ops: &Operators,
    model: GradientModel,
    rho: f64,
    body_density: &[f64],
    contact: ContactModel,
    acc: &mut Accelerations,
) {
    acc.fill(&p.kind, |i| {
        let coef = -ops.gradient_coefficient() / density(&p.kind, &p.body, i, rho, body_density);
        let (sx, sy) = by_coupling!(feels_only_water(contact, &p.kind, i), pressure_sum(p, grid, ops.re, model, i));
        (coef * sx, coef * sy)
    });
}

/// `Σ_j (P_j + P_base) r_ij w_ij / |r_ij|²` over the neighbours particle i feels, P_base by the
/// gradient model (`-P̂_i`, or `P_i`).
#[inline(always)]
fn pressure_sum<const ONLY_WATER: bool>(p: &Particles, grid: &CellGrid, re: f64, model: GradientModel, i: usize) -> (f64, f64) {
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
    grid.sum_over_neighbors(i, x, y, re, |j, dx, dy, r| {
        let w = weight_within(r, re) * felt::<ONLY_WATER>(kind[j]) as u8 as f64;
        let s = (pr[j] + base) * w / (r * r);
        sx += s * dx;
        sy += s * dy;
    });
    (sx, sy)
}

/// Correction by the pressure gradient: `u' = Δt a`, `u = u* + u'`, `r = r* + Δt u'`.
/// Returns the largest speed of a moving particle after the step, m/s.
pub fn correct(p: &mut Particles, acc: &Accelerations, dt: f64) -> f64 {
    let kind = &p.kind;
    p.x.par_iter_mut()
        .zip(p.y.par_iter_mut())
        .zip(p.vx.par_iter_mut().zip(p.vy.par_iter_mut()))
        .zip(acc.ax.par_iter().zip(acc.ay.par_iter()))
        .enumerate()
        .with_min_len(STREAM_CHUNK)
        .map(|(i, (((x, y), (vx, vy)), (ax, ay)))| {
            if !kind[i].moves() {
                return Fastest::NONE;
            }
            let (ux, uy) = (dt * ax, dt * ay);
            *vx += ux;
            *vy += uy;
            *x += dt * ux;
            *y += dt * uy;
            Fastest::of(*vx, *vy)
        })
        .reduce(|| Fastest::NONE, Fastest::max)
        .speed()
}

/// Particle collision (Koshizuka, Nobe & Oka 1998; the usual stabiliser of MPS codes): a moving
/// particle i closer than `distance` to a neighbour j it approaches loses the approaching part of
/// the relative velocity, `Δu_i = -(1 + e) m_j / (m_i + m_j) ((u_i - u_j)·e_ij) e_ij` (a fixed
/// wall particle counts as infinitely heavy), and moves by `Δt Δu_i`. Without it, two particles
/// at the free surface (where P = 0 and nothing repels them) can come so close that the weight
/// `re/r - 1` diverges. Each particle reads its neighbours' velocities of before the stage. With
/// the DEM contacts a rigid particle collides with water particles only.
#[allow(clippy::too_many_arguments)]
pub fn collision(p: &mut Particles, grid: &CellGrid, distance: f64, restitution: f64, dt: f64, rho: f64, body_density: &[f64], contact: ContactModel, acc: &mut Accelerations) {
    let (x, y, vx, vy, kind, body) = (&p.x, &p.y, &p.vx, &p.vy, &p.kind, &p.body);
    acc.fill(kind, |i| {
        let mi = density(kind, body, i, rho, body_density);
        let only_water = feels_only_water(contact, kind, i);
        let (mut dux, mut duy) = (0.0, 0.0);
        grid.for_each_closer_than(i, x, y, distance, |j, dx, dy, r| {
            let on = if only_water { felt::<true>(kind[j]) } else { felt::<false>(kind[j]) };
            if !on || (body[i] != NO_BODY && body[i] == body[j]) {
                return;
            }
            let (ex, ey) = (dx / r, dy / r);
            let approach = (vx[i] - vx[j]) * ex + (vy[i] - vy[j]) * ey;
            if approach <= 0.0 {
                return;
            }
            let share = if kind[j].moves() {
                let mj = density(kind, body, j, rho, body_density);
                mj / (mi + mj)
            } else {
                1.0
            };
            let k = (1.0 + restitution) * share * approach;
            dux -= k * ex;
            duy -= k * ey;
        });
        (dux, duy)
    });
    p.x.par_iter_mut()
        .zip(p.y.par_iter_mut())
        .zip(p.vx.par_iter_mut().zip(p.vy.par_iter_mut()))
        .zip(acc.ax.par_iter().zip(acc.ay.par_iter()))
        .with_min_len(STREAM_CHUNK)
        .for_each(|(((x, y), (vx, vy)), (dux, duy))| {
            *vx += dux;
            *vy += duy;
            *x += dt * dux;
            *y += dt * duy;
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square lattice of fluid particles, sorted into a grid.
    fn lattice(n: usize, l0: f64, re: f64) -> (Particles, CellGrid) {
        let mut p = Particles::default();
        for j in 0..n {
            for i in 0..n {
                p.push(i as f64 * l0, j as f64 * l0, Kind::Fluid);
            }
        }
        let extent = n as f64 * l0;
        let mut grid = CellGrid::new([-l0, -l0], [extent, extent], re);
        grid.sort(&mut p);
        (p, grid)
    }

    #[test]
    fn gradient_of_a_linear_pressure_field_is_exact_in_the_lattice_interior() {
        // On a full square lattice Σ_j e_ij e_ijᵀ w_ij = (n0/2) I, so both models return the
        // exact gradient of a linear field; only rounding remains (tolerance 1e-9 relative).
        let (l0, re) = (0.01, 0.021);
        let ops = Operators::on_lattice(l0, re);
        for model in [GradientModel::Koshizuka, GradientModel::Symmetric] {
            let (mut p, grid) = lattice(15, l0, re);
            let (gx, gy) = (3.0e3, -5.0e3);
            for k in 0..p.len() {
                p.p[k] = 1.0e4 + gx * p.x[k] + gy * p.y[k];
            }
            let mut acc = Accelerations::default();
            acc.resize(p.len());
            pressure_gradient(&p, &grid, &ops, model, 1.0, &[], ContactModel::Paper, &mut acc);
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

    #[test]
    fn number_density_of_an_interior_lattice_particle_is_n0() {
        let (l0, re) = (0.01, 0.021);
        let ops = Operators::on_lattice(l0, re);
        let (mut p, grid) = lattice(9, l0, re);
        number_density(&mut p, &grid, &ops, &mut Vec::new());
        let centre = (0..p.len()).find(|&k| p.id[k] == 40).unwrap();
        assert!((p.n[centre] - ops.n0).abs() < 1e-12);
    }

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
        viscosity_and_gravity(&p, &grid, &ops, 1.0, [0.0, 0.0], 1.0, &[], ContactModel::Paper, &mut acc);
        tentative_velocities_and_positions(&mut p, &acc, 1.0, None);
        let centre = (0..p.len()).find(|&k| p.id[k] == 40).unwrap();
        assert!((acc.ax[centre] - 4.0).abs() < 1e-9, "∇²u = {}", acc.ax[centre]);
        assert!((p.vx[centre] - before[centre] - 4.0).abs() < 1e-9);
    }
}
