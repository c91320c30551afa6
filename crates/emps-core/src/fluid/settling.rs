//! The water settled at rest before t = 0 (`docs/model.md` eq. 11d), by dynamic relaxation
//! (Otter 1966; Underwood 1983, [underwood1983]): the E-MPS steps run with the water's
//! velocities damped, so that the water compresses under its own weight to the discrete
//! equilibrium of eq. 11 with its walls, free surface and blocks, instead of starting on the
//! square lattice at P = 0 and ringing acoustically for seconds.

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
}
