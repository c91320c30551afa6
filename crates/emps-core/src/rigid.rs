//! Rigid blocks by the passively-moving-solid method (Koshizuka, Nobe & Oka 1998) with bed
//! friction (`model.md` section 2, eqs. 3–8).
//!
//! A body is a set of rigid particles on a square lattice of spacing l0. Its particles go
//! through the fluid step with the fluid; [`rigid_body_correction`] then turns their momentum
//! change into the force F and torque N on the body (eqs. 5, 6), adds the bed friction (eq. 7),
//! integrates the body (eqs. 3, 4) and puts the particles back on the rigid motion (eq. 8).

use serde::{Deserialize, Serialize};

use crate::contact::{contact_forces, BodyContact, ContactModel, Contacts, WET_SPACINGS};
use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// A rigid particle is in contact with the bed when its centre is within this many particle
/// spacings of a wall particle's centre. Resting directly on the bed the distance is one
/// spacing; a block that sinks onto the bed through water keeps a film of one particle layer
/// under it (it cannot drain at the resolution of the particles), which puts it at about 1.5
/// spacings: that too is resting on the bed, a film of two layers (2.5 spacings) is not.
pub const CONTACT_SPACINGS: f64 = 2.0;

/// What the friction law (eq. 7) takes as the normal force.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum NormalForceModel {
    /// The paper's: the submerged weight `W_w cos θ_b = (ρ_r - ρ_w) A (-g·n)`, n the bed normal.
    SubmergedWeight,
}

/// A rectangular block, as the case file gives it (SI units).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockConfig {
    /// Side along the block's own x axis (the channel's x at angle 0), m.
    pub length: f64,
    /// Side along the block's own y axis, m.
    pub height: f64,
    /// Centroid, m.
    pub centroid: [f64; 2],
    /// Initial angle, rad, counter-clockwise.
    pub angle: f64,
    /// ρ_r, kg/m³.
    pub density: f64,
    /// Static friction coefficient μ.
    pub static_friction: f64,
    /// Kinetic friction coefficient μ'.
    pub kinetic_friction: f64,
    /// The body is held fixed until this time, s.
    pub release_time: f64,
    pub normal_force: NormalForceModel,
}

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

/// The bed the friction acts along: unit tangent (downstream) and unit normal (out of the bed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bed {
    pub tangent: [f64; 2],
    pub normal: [f64; 2],
}

impl Bed {
    /// The horizontal bottom of a tank.
    pub const HORIZONTAL: Bed = Bed { tangent: [1.0, 0.0], normal: [0.0, 1.0] };
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// `R(φ) d` (`model.md` eq. 8).
fn rotate(phi: f64, d: [f64; 2]) -> [f64; 2] {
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
    pub static_friction: f64,
    pub kinetic_friction: f64,
    pub normal_force: NormalForceModel,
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
            offsets,
            density: block.density,
            particle_mass,
            inertia,
            static_friction: block.static_friction,
            kinetic_friction: block.kinetic_friction,
            normal_force: block.normal_force,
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

    /// The normal force of the friction law, N/m (≥ 0).
    pub fn normal_force(&self, gravity: [f64; 2], fluid_density: f64, bed: &Bed) -> f64 {
        match self.normal_force {
            NormalForceModel::SubmergedWeight => {
                ((self.density - fluid_density) * self.area * -dot(gravity, bed.normal)).max(0.0)
            }
        }
    }

    /// Displacement of the centroid along the bed since release, m (0 before).
    pub fn displacement(&self, bed: &Bed) -> f64 {
        self.release_position.map_or(0.0, |r0| {
            dot([self.centroid[0] - r0[0], self.centroid[1] - r0[1]], bed.tangent)
        })
    }

    /// Bed friction along the tangent (eq. 7) for one step, given the tangential driving force
    /// `f_t` and velocity `v_t`; returns the friction force and the motion after the step.
    /// Static while at rest and `|f_t| ≤ μ W`; kinetic `μ' W` against the sliding direction
    /// otherwise; a sliding body whose kinetic friction would reverse it within the step stops.
    pub fn bed_friction(&self, f_t: f64, v_t: f64, normal: f64, dt: f64) -> (f64, Motion) {
        let static_max = self.static_friction * normal;
        let kinetic = self.kinetic_friction * normal;
        if self.state == Motion::Stuck && f_t.abs() <= static_max {
            return (-f_t, Motion::Stuck);
        }
        let v_free = v_t + dt * f_t / self.mass;
        let direction = if v_free != 0.0 { v_free.signum() } else { f_t.signum() };
        if self.state != Motion::Stuck && (dt * kinetic / self.mass) >= v_free.abs() {
            return (-self.mass * v_free / dt, Motion::Stuck);
        }
        (-kinetic * direction, Motion::Sliding)
    }

    /// Translation and rotation over one step (eqs. 3, 4), with the bed friction when the body
    /// touches the bed, then the new pose (eq. 8 composed from the reference offsets, so that
    /// the relative positions of the particles do not drift).
    #[allow(clippy::too_many_arguments)]
    pub fn integrate(&mut self, force: [f64; 2], torque: f64, contact: bool, time: f64, dt: f64, gravity: [f64; 2], fluid_density: f64, bed: &Bed) {
        if self.record_or_hold(force, torque, contact, time) {
            return;
        }
        if self.release_position.is_none() {
            self.release_position = Some(self.centroid);
            self.state = if contact { Motion::Stuck } else { Motion::Free };
        }
        let (t, n) = (bed.tangent, bed.normal);
        let f_t = dot(force, t);
        let v_t = dot(self.velocity, t);
        let (friction, state) = if contact {
            if self.state == Motion::Free {
                self.state = Motion::Sliding;
            }
            self.bed_friction(f_t, v_t, self.normal_force(gravity, fluid_density, bed), dt)
        } else {
            (0.0, Motion::Free)
        };
        self.friction = friction;
        self.state = state;
        let v_t_new = if state == Motion::Stuck { 0.0 } else { v_t + dt * (f_t + friction) / self.mass };
        let v_n_new = dot(self.velocity, n) + dt * dot(force, n) / self.mass;
        self.velocity = [v_t_new * t[0] + v_n_new * n[0], v_t_new * t[1] + v_n_new * n[1]];
        self.turn_and_move(torque, dt);
    }

    /// Records the step's force, torque and contact; a body before its release is held fixed
    /// (returns true), with no motion and no friction.
    fn record_or_hold(&mut self, force: [f64; 2], torque: f64, contact: bool, time: f64) -> bool {
        self.force = force;
        self.torque = torque;
        self.contact = contact;
        if time < self.release_time {
            self.state = Motion::Held;
            self.velocity = [0.0; 2];
            self.omega = 0.0;
            self.friction = 0.0;
            return true;
        }
        false
    }

    /// The friction parameters of `other` (μ, μ', the normal force's model), the rest as it is.
    pub fn take_friction_of(&mut self, other: &Body) {
        self.static_friction = other.static_friction;
        self.kinetic_friction = other.kinetic_friction;
        self.normal_force = other.normal_force;
    }

    /// ω from the torque (eq. 4), then the pose from V and ω over the step.
    fn turn_and_move(&mut self, torque: f64, dt: f64) {
        self.omega += dt * torque / self.inertia;
        self.centroid = [self.centroid[0] + dt * self.velocity[0], self.centroid[1] + dt * self.velocity[1]];
        self.angle += dt * self.omega;
    }

    /// Translation and rotation over one step (eqs. 3, 4) under the fluid's force and torque and
    /// the contact forces of [`crate::contact`] (no bed friction of eq. 7: the contacts carry
    /// it). Stuck: touching with no contact sliding; sliding: some contact slides; free: no
    /// contact. `friction` is the contact force along the bed tangent.
    pub fn integrate_in_contact(&mut self, force: [f64; 2], torque: f64, contact: &BodyContact, time: f64, dt: f64, bed: &Bed) {
        if self.record_or_hold(force, torque, contact.touching, time) {
            return;
        }
        if self.release_position.is_none() {
            self.release_position = Some(self.centroid);
        }
        self.friction = dot(contact.force, bed.tangent);
        self.state = match (contact.touching, contact.sliding) {
            (false, _) => Motion::Free,
            (true, true) => Motion::Sliding,
            (true, false) => Motion::Stuck,
        };
        let f = [force[0] + contact.force[0], force[1] + contact.force[1]];
        self.velocity = [self.velocity[0] + dt * f[0] / self.mass, self.velocity[1] + dt * f[1] / self.mass];
        self.turn_and_move(torque + contact.torque, dt);
    }
}

/// Removes the particles of the bodies whose centroid has fallen below `level` (m) and marks
/// those bodies gone; returns how many particles were removed.
pub fn remove_fallen_bodies(p: &mut Particles, bodies: &mut [Body], level: f64) -> usize {
    let mut fallen = vec![false; bodies.len()];
    for (b, body) in bodies.iter_mut().enumerate() {
        if body.state != Motion::Gone && body.centroid[1] < level {
            body.state = Motion::Gone;
            fallen[b] = true;
        }
    }
    if !fallen.contains(&true) {
        return 0;
    }
    p.remove_where(|p, i| p.kind[i] == Kind::Rigid && fallen[p.body[i] as usize])
}

/// For each body and each of its particles, the fluid particles within `reach` (m), relative
/// to it.
fn water_near(p: &Particles, grid: &CellGrid, bodies: &[Body], reach: f64) -> Vec<Vec<Vec<[f64; 2]>>> {
    let mut water: Vec<Vec<Vec<[f64; 2]>>> = bodies.iter().map(|b| vec![Vec::new(); b.offsets.len()]).collect();
    for i in 0..p.len() {
        if p.kind[i] == Kind::Rigid {
            let b = p.body[i] as usize;
            let k = (p.id[i] - bodies[b].first_id) as usize;
            grid.for_each_neighbor(i, &p.x, &p.y, |j, dx, dy, r| {
                if p.kind[j] == Kind::Fluid && r <= reach {
                    water[b][k].push([dx, dy]);
                }
            });
        }
    }
    water
}

/// Rigid-body correction after the fluid step (`model.md` eqs. 5–8): per body, the force
/// `F = Σ m_i (v̂_i - v_i^k) / Δt` and torque `N = Σ (r_i^k - r_g^k) × m_i (v̂_i - v_i^k) / Δt`
/// from its particles' momentum change, the friction and the integration of the body, then the
/// particles put back on the rigid motion. With the DEM contacts, the contact forces of
/// [`crate::contact`] (from the poses of before the step) replace the bed friction. Sums run
/// in the particles' (deterministic) order.
#[allow(clippy::too_many_arguments)]
pub fn rigid_body_correction(p: &mut Particles, grid: &CellGrid, bodies: &mut [Body], contacts: &mut Contacts, time: f64, dt: f64, gravity: [f64; 2], fluid_density: f64, l0: f64, bed: &Bed) {
    if bodies.is_empty() {
        return;
    }
    let contact_r = CONTACT_SPACINGS * l0;
    let dem = (contacts.config.model == ContactModel::Dem).then(|| {
        let water = water_near(p, grid, bodies, WET_SPACINGS * l0);
        contact_forces(bodies, &contacts.segments, &mut contacts.springs, &contacts.config, l0, dt, &water)
    });
    let mut sums = vec![([0.0f64; 2], 0.0f64, false); bodies.len()];
    for i in 0..p.len() {
        if p.kind[i] != Kind::Rigid {
            continue;
        }
        let b = p.body[i] as usize;
        let body = &bodies[b];
        let k = (p.id[i] - body.first_id) as usize;
        let d = body.arm(k);
        let v = body.particle_velocity(k);
        let dm = [body.particle_mass * (p.vx[i] - v[0]) / dt, body.particle_mass * (p.vy[i] - v[1]) / dt];
        let s = &mut sums[b];
        s.0[0] += dm[0];
        s.0[1] += dm[1];
        s.1 += d[0] * dm[1] - d[1] * dm[0];
        if !s.2 && dem.is_none() {
            grid.for_each_neighbor(i, &p.x, &p.y, |j, _, _, r| s.2 |= p.kind[j] == Kind::Wall && r <= contact_r);
        }
    }
    for (b, (body, (force, torque, contact))) in bodies.iter_mut().zip(sums).enumerate() {
        if body.state != Motion::Gone {
            match &dem {
                None => body.integrate(force, torque, contact, time, dt, gravity, fluid_density, bed),
                Some(touch) => body.integrate_in_contact(force, torque, &touch[b], time, dt, bed),
            }
        }
    }
    for i in 0..p.len() {
        if p.kind[i] != Kind::Rigid {
            continue;
        }
        let body = &bodies[p.body[i] as usize];
        let k = (p.id[i] - body.first_id) as usize;
        let (r, v) = (body.particle_position(k), body.particle_velocity(k));
        p.x[i] = r[0];
        p.y[i] = r[1];
        p.vx[i] = v[0];
        p.vy[i] = v[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: [f64; 2] = [0.0, -9.81];
    const DT: f64 = 1e-4;

    fn block(release_time: f64) -> BlockConfig {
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
        }
    }

    fn resting_body() -> (Body, f64) {
        let mut b = Body::from_block(&block(0.0), 0.005, 0);
        b.integrate([0.0; 2], 0.0, true, 0.0, DT, G, 1000.0, &Bed::HORIZONTAL);
        assert_eq!(b.state, Motion::Stuck);
        let w = b.normal_force(G, 1000.0, &Bed::HORIZONTAL);
        (b, w)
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

    #[test]
    fn static_friction_holds_a_body_up_to_mu_w() {
        let (mut b, w) = resting_body();
        for sign in [1.0, -1.0] {
            for _ in 0..1000 {
                b.integrate([sign * 0.999 * 0.6 * w, 0.0], 0.0, true, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
            }
            assert_eq!(b.state, Motion::Stuck);
            assert_eq!(b.velocity, [0.0, 0.0]);
            assert_eq!(b.centroid, [1.0, 0.0175]);
            assert!((b.friction + sign * 0.999 * 0.6 * w).abs() < 1e-12);
        }
    }

    #[test]
    fn kinetic_friction_accelerates_then_decelerates_and_stops_without_reversing() {
        let (mut b, w) = resting_body();
        let f = 1.5 * 0.6 * w;
        let steps = 2000;
        for _ in 0..steps {
            b.integrate([f, 0.0], 0.0, true, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
            assert_eq!(b.state, Motion::Sliding);
        }
        // Acceleration (F - μ' W) / M, exact up to rounding over 2000 steps (1e-9 relative).
        let v = steps as f64 * DT * (f - 0.5 * w) / b.mass;
        assert!((b.velocity[0] - v).abs() < 1e-9 * v, "v = {} (analytic {v})", b.velocity[0]);
        // Force removed: deceleration μ' W / M until it stops, within one step of the analytic
        // stopping time, never reversing.
        let t_stop = v * b.mass / (0.5 * w);
        let mut t = 0.0;
        let mut last = b.velocity[0];
        while b.state == Motion::Sliding {
            b.integrate([0.0, 0.0], 0.0, true, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
            t += DT;
            assert!(b.velocity[0] >= 0.0 && b.velocity[0] <= last);
            last = b.velocity[0];
            assert!(t < 2.0 * t_stop, "never stopped");
        }
        assert_eq!(b.state, Motion::Stuck);
        assert!((t - t_stop).abs() <= DT, "stopped after {t} s (analytic {t_stop} s)");
        for _ in 0..100 {
            b.integrate([0.0, 0.0], 0.0, true, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
            assert_eq!(b.velocity[0], 0.0);
        }
    }

    #[test]
    fn prescribed_torque_gives_omega_n_t_over_i() {
        let mut b = Body::from_block(&block(0.0), 0.005, 0);
        let torque = 0.05;
        for _ in 0..5000 {
            b.integrate([0.0, 0.0], torque, false, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
        }
        let omega = torque * 5000.0 * DT / b.inertia;
        assert!((b.omega - omega).abs() < 1e-9 * omega, "ω = {} (analytic {omega})", b.omega);
        assert_eq!(b.state, Motion::Free);
    }

    #[test]
    fn a_held_body_does_not_move_and_records_its_force() {
        let mut b = Body::from_block(&block(1.0), 0.005, 0);
        b.integrate([5.0, -3.0], 0.2, true, 0.5, DT, G, 1000.0, &Bed::HORIZONTAL);
        assert_eq!((b.state, b.velocity, b.centroid), (Motion::Held, [0.0; 2], [1.0, 0.0175]));
        assert_eq!((b.force, b.torque), ([5.0, -3.0], 0.2));
        b.integrate([0.0, 0.0], 0.0, true, 1.0, DT, G, 1000.0, &Bed::HORIZONTAL);
        assert_eq!(b.state, Motion::Stuck);
        assert_eq!(b.release_position, Some([1.0, 0.0175]));
    }
}
