//! The water settled at rest before t = 0 (`docs/model.md` eq. 11d), by dynamic relaxation
//! (Otter 1966; Underwood 1983, [underwood1983]): the E-MPS steps run with the water's
//! velocities damped, so that the water compresses under its own weight to the discrete
//! equilibrium of eq. 11 with its walls, free surface and blocks, instead of starting on the
//! square lattice at P = 0 and ringing acoustically for seconds; and, for a pool that must start
//! still, its free surface levelled after (eq. 11e), its slowest gravity wave damped.

use rayon::prelude::*;

use crate::particles::{Kind, Particles, STREAM_CHUNK};

/// How long and how hard the water is damped while it settles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settling {
    /// The velocity factor of each step, 1 − γ Δt.
    pub factor: f64,
    /// Steps before t = 0.
    pub steps: u64,
}

impl Settling {
    /// For water `depth` deep, of sound speed c, at step Δt: γ = 2 ω1, the critical damping of
    /// the slowest acoustic mode of the water column, ω1 = π c / (2 H) (a quarter wave between
    /// the bed and the free surface); every mode decays at least at the rate ω1, and the
    /// settling lasts 10 / ω1, by which they have fallen by e⁻¹⁰.
    pub fn for_depth(depth: f64, sound_speed: f64, dt: f64) -> Self {
        let omega1 = std::f64::consts::PI * sound_speed / (2.0 * depth);
        Settling { factor: (1.0 - 2.0 * omega1 * dt).max(0.0), steps: (10.0 / omega1 / dt).ceil() as u64 }
    }

    /// For a free surface `extent` long over water of mean depth `depth` (`docs/model.md` eq.
    /// 11e), under gravity `g`, at step Δt: γ = 2 ωg, the critical damping of the slowest gravity
    /// wave, the basin's first seiche, ωg² = g k tanh(k H), k = π / L; faster waves decay at
    /// ωg; it lasts 7 / ωg, by which a critically damped mode, (1 + ωg t) e^(−ωg t), is under 1 %.
    pub fn for_surface(extent: f64, depth: f64, g: f64, dt: f64) -> Self {
        let k = std::f64::consts::PI / extent;
        let omega = (g * k * (k * depth).tanh()).sqrt();
        Settling { factor: (1.0 - 2.0 * omega * dt).max(0.0), steps: (7.0 / omega / dt).ceil() as u64 }
    }
}

/// The extent of the water across gravity and its mean depth along it, m: the span of the water
/// particles' positions on the line normal to `gravity`, and their area (`l0`² each) over it.
pub fn surface_extent(p: &Particles, gravity: [f64; 2], l0: f64) -> (f64, f64) {
    let g = gravity[0].hypot(gravity[1]);
    let across = [-gravity[1] / g, gravity[0] / g];
    let (lo, hi, count) = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).fold((f64::MAX, f64::MIN, 0usize), |(lo, hi, n), i| {
        let s = p.x[i] * across[0] + p.y[i] * across[1];
        (lo.min(s), hi.max(s), n + 1)
    });
    let extent = (hi - lo + l0).max(l0);
    (extent, count as f64 * l0 * l0 / extent)
}

/// Multiplies the water's velocities by `factor` (the walls and the blocks are not water).
pub fn damp_water(p: &mut Particles, factor: f64) {
    let kind = &p.kind;
    p.vx.par_iter_mut().zip(p.vy.par_iter_mut()).enumerate().with_min_len(STREAM_CHUNK).for_each(|(i, (vx, vy))| {
        if kind[i] == Kind::Fluid {
            *vx *= factor;
            *vy *= factor;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_damps_the_slowest_mode_critically_for_ten_of_its_time_constants() {
        // H = 0.3 m, c = 10 m/s: ω1 = 52.4 rad/s, γ = 104.7 /s, 10 / ω1 = 0.191 s = 955 steps of 2e-4 s.
        let s = Settling::for_depth(0.3, 10.0, 2e-4);
        assert!((s.factor - (1.0 - 2.0 * 52.3599 * 2e-4)).abs() < 1e-6);
        assert_eq!(s.steps, 955);
        let mut p = Particles::default();
        p.push(0.0, 0.0, Kind::Fluid);
        p.push(1.0, 0.0, Kind::Wall);
        p.vx = vec![1.0, 1.0];
        damp_water(&mut p, 0.5);
        assert_eq!(p.vx, vec![0.5, 1.0]);
    }

    #[test]
    fn surface_settling_damps_the_first_seiche_critically_for_seven_of_its_time_constants() {
        // L = 0.4 m, H = 0.2 m: k = 7.854 /m, tanh(kH) = 0.91715, ωg = 8.4062 rad/s (a period
        // of 0.747 s), γ = 16.812 /s, 7 / ωg = 0.8327 s = 4164 steps of 2e-4 s.
        let s = Settling::for_surface(0.4, 0.2, 9.81, 2e-4);
        assert!((s.factor - (1.0 - 16.8124 * 2e-4)).abs() < 1e-7, "{}", s.factor);
        assert_eq!(s.steps, 4164);
    }

    #[test]
    fn the_surface_extent_is_taken_across_gravity() {
        // Two rows of four particles 0.01 m apart: 0.04 m across, 0.02 m deep; with gravity along
        // x, across is y: 0.02 m, 0.04 m deep. Walls do not count.
        let mut p = Particles::default();
        for j in 0..2 {
            for i in 0..4 {
                p.push(0.005 + 0.01 * i as f64, 0.005 + 0.01 * j as f64, Kind::Fluid);
            }
        }
        p.push(1.0, 1.0, Kind::Wall);
        let (extent, depth) = surface_extent(&p, [0.0, -9.81], 0.01);
        assert!((extent - 0.04).abs() < 1e-12 && (depth - 0.02).abs() < 1e-12, "{extent} {depth}");
        let (extent, depth) = surface_extent(&p, [9.81, 0.0], 0.01);
        assert!((extent - 0.02).abs() < 1e-12 && (depth - 0.04).abs() < 1e-12, "{extent} {depth}");
    }
}
