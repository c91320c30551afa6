//! Rigid blocks by the passively-moving-solid method (Koshizuka, Nobe & Oka 1998,
//! [koshizuka1998]; `docs/model.md` section 2): a body is a set of rigid particles on a square
//! lattice of spacing l0, with its mass, inertia and pose.

use serde::{Deserialize, Serialize};

use crate::config::{BlockConfig, NormalForceModel};
use crate::geometry::surface::Bed;

/// How a body moves relative to the bed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Motion {
    /// Held fixed (before its release time).
    Held,
    /// In contact with the bed and at rest along it (static friction).
    Stuck,
    /// In contact with the bed and sliding (kinetic friction).
    Sliding,
    /// Not touching the bed: no friction.
    Free,
    /// Fallen below the channel's sink: its particles are removed.
    Gone,
}

impl Motion {
    pub fn name(self) -> &'static str {
        match self {
            Motion::Held => "held",
            Motion::Stuck => "stuck",
            Motion::Sliding => "sliding",
            Motion::Free => "free",
            Motion::Gone => "gone",
        }
    }
}

pub(crate) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// `R(φ) d` (`docs/model.md` eq. 8).
pub(crate) fn rotate(phi: f64, d: [f64; 2]) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [c * d[0] - s * d[1], s * d[0] + c * d[1]]
}

/// One rigid body.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Body {
    /// The ids of the body's particles are `first_id .. first_id + offsets.len()`.
    pub first_id: u32,
    /// Particle offsets from the centroid in the body's frame (angle 0), m.
    pub offsets: Vec<[f64; 2]>,
    pub density: f64,
    /// Mass of one particle, ρ_r l0² (per unit width), kg/m.
    pub particle_mass: f64,
    /// M, kg/m.
    pub mass: f64,
    /// I about the centroid, kg·m²/m: each particle a square of side l0 about its centre,
    /// `Σ m_i (|d_i|² + l0²/6)` (for a full rectangle, exactly M (L² + H²) / 12).
    pub inertia: f64,
    /// A = (number of particles) l0², m².
    pub area: f64,
    /// A_wet, the part of A under the water's level around the body (the particles where the
    /// hydrostatic reference of `fluid::hydrostatic_references` is positive), m²; set every
    /// step for the normal force `WettedBuoyancy`, before the body moves.
    #[serde(skip)]
    pub wetted_area: f64,
    pub static_friction: f64,
    pub kinetic_friction: f64,
    pub normal_force: NormalForceModel,
    /// τ of the slip filter (eq. 7c), s; 0 decides on each step's force.
    pub slip_filter_time: f64,
    pub release_time: f64,
    pub centroid: [f64; 2],
    pub angle: f64,
    pub velocity: [f64; 2],
    pub omega: f64,
    pub state: Motion,
    /// Centroid at release (None before), m.
    pub release_position: Option<[f64; 2]>,
    /// F of the last step (eq. 5), N/m.
    pub force: [f64; 2],
    /// N of the last step (eq. 6), N (per m of width: N·m/m).
    pub torque: f64,
    /// Friction along the bed tangent in the last step (eq. 7), N/m.
    pub friction: f64,
    /// The load of the water and gravity (F of eq. 5) along the bed and into it, N/m, and its
    /// torque about the centroid (N of eq. 6), N, low-passed over the slip filter's time (eq. 7c).
    pub drive: [f64; 3],
    /// Whether the body touched the bed in the last step.
    pub contact: bool,
    /// Half the sides of the rectangle its particles fill, (nx l0 / 2, ny l0 / 2), m.
    pub half_extent: [f64; 2],
    /// The particles of its outer ring (the ones that touch the bed or another block).
    pub ring: Vec<u32>,
}

impl Body {
    /// A rectangular block filled with `round(L/l0) × round(H/l0)` particles.
    pub fn from_block(block: &BlockConfig, l0: f64, first_id: u32) -> Body {
        let nx = (block.length / l0).round().max(1.0) as usize;
        let ny = (block.height / l0).round().max(1.0) as usize;
        let mut offsets = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                offsets.push([(i as f64 + 0.5 - nx as f64 / 2.0) * l0, (j as f64 + 0.5 - ny as f64 / 2.0) * l0]);
            }
        }
        let ring = (0..nx * ny).filter(|k| k % nx == 0 || k % nx == nx - 1 || k / nx == 0 || k / nx == ny - 1).map(|k| k as u32).collect();
        let particle_mass = block.density * l0 * l0;
        let inertia = offsets.iter().map(|d| particle_mass * (dot(*d, *d) + l0 * l0 / 6.0)).sum();
        Body {
            first_id,
            mass: particle_mass * offsets.len() as f64,
            area: l0 * l0 * offsets.len() as f64,
            wetted_area: 0.0,
            offsets,
            density: block.density,
            particle_mass,
            inertia,
            static_friction: block.static_friction,
            kinetic_friction: block.kinetic_friction,
            normal_force: block.normal_force,
            slip_filter_time: block.slip_filter_time,
            release_time: block.release_time,
            centroid: block.centroid,
            angle: block.angle,
            velocity: [0.0; 2],
            omega: 0.0,
            state: if block.release_time > 0.0 { Motion::Held } else { Motion::Free },
            release_position: None,
            force: [0.0; 2],
            torque: 0.0,
            friction: 0.0,
            drive: [0.0; 3],
            contact: false,
            half_extent: [0.5 * nx as f64 * l0, 0.5 * ny as f64 * l0],
            ring,
        }
    }

    /// Particles along its longer side: the contacts of that face on a flat surface.
    pub fn face_particles(&self) -> usize {
        let l0 = (self.area / self.offsets.len() as f64).sqrt();
        ((2.0 * self.half_extent[0].max(self.half_extent[1]) / l0).round() as usize).max(1)
    }

    /// Whether it takes part in contacts (a body gone into the sink does not).
    pub fn takes_part(&self) -> bool {
        self.state != Motion::Gone
    }

    /// `r_i - r_g` of particle k at the current angle, m.
    pub fn arm(&self, k: usize) -> [f64; 2] {
        rotate(self.angle, self.offsets[k])
    }

    /// Position of particle k on the rigid motion, m.
    pub fn particle_position(&self, k: usize) -> [f64; 2] {
        let d = self.arm(k);
        [self.centroid[0] + d[0], self.centroid[1] + d[1]]
    }

    /// `v_i = V + ω × (r_i - r_g)` of particle k, m/s.
    pub fn particle_velocity(&self, k: usize) -> [f64; 2] {
        let d = self.arm(k);
        [self.velocity[0] - self.omega * d[1], self.velocity[1] + self.omega * d[0]]
    }

    /// Displacement of the centroid along the bed since release, m (0 before).
    pub fn displacement(&self, bed: &Bed) -> f64 {
        self.release_position.map_or(0.0, |r0| dot([self.centroid[0] - r0[0], self.centroid[1] - r0[1]], bed.tangent))
    }

    /// The friction parameters of `other` (μ, μ', the normal force's model, the slip filter's
    /// time), the rest as it is.
    pub fn take_friction_of(&mut self, other: &Body) {
        self.static_friction = other.static_friction;
        self.kinetic_friction = other.kinetic_friction;
        self.normal_force = other.normal_force;
        self.slip_filter_time = other.slip_filter_time;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub const G: [f64; 2] = [0.0, -9.81];

    /// The paper's block (60 × 35 mm, 2300 kg/m³, μ = 0.6, μ' = 0.5) on a bed at y = 0.
    pub fn block(release_time: f64) -> BlockConfig {
        BlockConfig {
            length: 0.06,
            height: 0.035,
            centroid: [1.0, 0.0175],
            angle: 0.0,
            density: 2300.0,
            static_friction: 0.6,
            kinetic_friction: 0.5,
            release_time,
            normal_force: NormalForceModel::SubmergedWeight,
            slip_filter_time: 0.0,
        }
    }

    #[test]
    fn mass_inertia_and_submerged_weight_of_the_papers_block() {
        let b = Body::from_block(&block(0.0), 0.005, 0);
        assert_eq!(b.offsets.len(), 12 * 7);
        // M = ρ L H; I = M (L² + H²) / 12 for squares of side l0 about their centres (exact).
        let m = 2300.0 * 0.06 * 0.035;
        assert!((b.mass - m).abs() < 1e-12 * m);
        let i = m * (0.06f64.powi(2) + 0.035f64.powi(2)) / 12.0;
        assert!((b.inertia - i).abs() < 1e-12 * i, "I = {} (exact {i})", b.inertia);
        let w = 1300.0 * 9.81 * 0.06 * 0.035;
        assert!((b.normal_force(G, 1000.0, &Bed::HORIZONTAL) - w).abs() < 1e-12 * w);
    }
}
