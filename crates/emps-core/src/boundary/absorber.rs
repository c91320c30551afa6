//! Absorbing ends of a tank (`docs/model.md` section 3): sponge layers that take the energy of
//! the waves that reach them, so that a tank behaves as a stretch of open water.

use rayon::prelude::*;

use crate::config::Absorber;
use crate::particles::{Kind, Particles, STREAM_CHUNK};

/// Damps the water's velocities in each absorber (`docs/model.md` eq. 17, a sponge layer of
/// [israeli1981]): a water particle at x gets `u ← u exp(−γ s² Δt)`, s = (x − start) / (end −
/// start) clamped to [0, 1], so that the damping rate grows from 0 where the layer meets the
/// open water to γ at its far end; a wave entering it is damped by degrees, and reflects little
/// of its energy.
pub fn absorb(p: &mut Particles, absorbers: &[Absorber], dt: f64) {
    if absorbers.is_empty() {
        return;
    }
    let (kind, x) = (&p.kind, &p.x);
    p.vx.par_iter_mut().zip(p.vy.par_iter_mut()).enumerate().with_min_len(STREAM_CHUNK).for_each(|(i, (vx, vy))| {
        if kind[i] != Kind::Fluid {
            return;
        }
        let rate: f64 = absorbers
            .iter()
            .map(|a| {
                let s = ((x[i] - a.start) / (a.end - a.start)).clamp(0.0, 1.0);
                a.rate * s * s
            })
            .sum();
        let factor = (-rate * dt).exp();
        *vx *= factor;
        *vy *= factor;
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_damping_grows_across_the_layer_and_leaves_the_open_water_alone() {
        // A layer from x = 1 (open water) to x = 0 (the tank's end), γ = 10 /s, Δt = 0.01 s.
        let mut p = Particles::default();
        for &x in &[1.5, 1.0, 0.5, 0.0, -0.5] {
            p.push(x, 0.0, Kind::Fluid);
        }
        p.push(0.0, 0.0, Kind::Wall);
        p.vx = vec![1.0; 6];
        p.vy = vec![2.0; 6];
        absorb(&mut p, &[Absorber { start: 1.0, end: 0.0, rate: 10.0 }], 0.01);
        let expected = [1.0, 1.0, (-0.025f64).exp(), (-0.1f64).exp(), (-0.1f64).exp(), 1.0];
        for (k, e) in expected.iter().enumerate() {
            assert!((p.vx[k] - e).abs() < 1e-15 && (p.vy[k] - 2.0 * e).abs() < 1e-15, "{k}: {} against {e}", p.vx[k]);
        }
    }
}
