//! An ensemble member's initial water (`docs/model.md` eq. 11f): each water particle of the
//! layout, and each particle of a channel's inflow zone (a channel that starts dry has no other
//! water), moved by a small seeded displacement, so that the members of one case differ below
//! the resolution and nowhere else.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::PerturbationConfig;
use crate::particles::{Kind, Particles};

/// Moves each water and inflow particle by `displacement` (u, v), u and v uniform in [−1, 1),
/// drawn in particle order from ChaCha8 seeded with `seed` (eq. 11f): a stream that is the same
/// on every machine and build, so a member is reproduced bit for bit from its seed.
pub fn perturb_water(particles: &mut Particles, p: &PerturbationConfig) {
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let mut uniform = move || 2.0 * unit(rng.next_u64()) - 1.0;
    for k in 0..particles.len() {
        if matches!(particles.kind[k], Kind::Fluid | Kind::Inflow) {
            particles.x[k] += p.displacement * uniform();
            particles.y[k] += p.displacement * uniform();
        }
    }
}

/// The 53 high bits of `bits` as a number in [0, 1).
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water(n: usize) -> Particles {
        let mut p = Particles::default();
        for k in 0..n {
            p.push(k as f64, 0.0, [Kind::Wall, Kind::Fluid, Kind::Inflow][k % 3]);
        }
        p
    }

    fn moved(seed: u64, displacement: f64) -> Particles {
        let mut p = water(300);
        perturb_water(&mut p, &PerturbationConfig { seed, displacement });
        p
    }

    #[test]
    fn the_same_seed_moves_the_same_particles_the_same_way() {
        let (a, b) = (moved(7, 1e-4), moved(7, 1e-4));
        assert_eq!(a.x, b.x);
        assert_eq!(a.y, b.y);
    }

    #[test]
    fn another_seed_moves_them_otherwise() {
        let (a, b) = (moved(7, 1e-4), moved(8, 1e-4));
        let differ = (0..a.len()).filter(|&k| a.x[k] != b.x[k] || a.y[k] != b.y[k]).count();
        assert_eq!(differ, 200, "every water and inflow particle, no wall particle");
    }

    #[test]
    fn water_moves_within_the_displacement_and_walls_stay() {
        let (start, p) = (water(300), moved(3, 1e-4));
        let (mut sum, mut square, mut n) = (0.0, 0.0, 0.0);
        for k in 0..p.len() {
            let (dx, dy) = (p.x[k] - start.x[k], p.y[k] - start.y[k]);
            if p.kind[k] == Kind::Wall {
                assert_eq!((dx, dy), (0.0, 0.0));
                continue;
            }
            assert!(dx.abs() <= 1e-4 && dy.abs() <= 1e-4);
            (sum, square, n) = (sum + dx + dy, square + dx * dx + dy * dy, n + 2.0);
        }
        // Uniform on [−d, d): mean 0, variance d²/3. Over 400 draws the mean's standard error is
        // d/√1200 = 0.029 d and the mean square's (4 d⁴/45 / 400)^½ = 0.015 d², 4.5 % of d²/3:
        // four standard errors bound each.
        assert!((sum / n).abs() < 4.0 * 0.029e-4, "mean {:e}", sum / n);
        assert!((square / n / (1e-8 / 3.0) - 1.0).abs() < 4.0 * 0.045, "variance {:e}", square / n);
    }
}
