//! The motion of a block over one step (`docs/model.md` eqs. 3, 4, 8): translation and rotation
//! under the fluid's force and torque, with the bed friction or the contacts' forces.

use crate::bodies::body::{dot, Body, Motion};
use crate::bodies::contact::BodyContact;
use crate::geometry::surface::Bed;

/// What the fluid did to a body in a step: the force F (eq. 5, weight included, N/m), the torque
/// N (eq. 6, N), and whether the body touches the bed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidLoad {
    pub force: [f64; 2],
    pub torque: f64,
    pub contact: bool,
}

/// What a body's step needs to know of the rest of the simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// Simulated time at the start of the step, s.
    pub time: f64,
    /// Δt, s.
    pub dt: f64,
    /// m/s².
    pub gravity: [f64; 2],
    /// ρ0 of the water, kg/m³.
    pub fluid_density: f64,
    /// l0, m.
    pub particle_spacing: f64,
    /// The bed the friction acts along.
    pub bed: Bed,
}

/// The share of the step's value a low-pass filter of time τ takes in a step of `dt`: Δt/τ, at
/// most 1 (τ = 0: no filter).
pub fn filter_share(dt: f64, tau: f64) -> f64 {
    if tau > dt {
        dt / tau
    } else {
        1.0
    }
}

impl Body {
    /// Translation and rotation over one step (eqs. 3, 4), with the bed friction when the body
    /// touches the bed, then the new pose (eq. 8 composed from the reference offsets, so that
    /// the relative positions of the particles do not drift).
    pub fn integrate(&mut self, load: FluidLoad, env: &Environment) {
        let FluidLoad { force, torque, contact } = load;
        let (dt, bed) = (env.dt, &env.bed);
        if self.record_or_hold(load, env.time) {
            return;
        }
        let (t, n) = (bed.tangent, bed.normal);
        let f_t = dot(force, t);
        let v_t = dot(self.velocity, t);
        let released = self.release_position.is_none();
        if released {
            self.release_position = Some(self.centroid);
            self.state = if contact { Motion::Stuck } else { Motion::Free };
        }
        self.low_pass_drive(force, torque, released, env);
        let normal = self.normal_force(env.gravity, env.fluid_density, bed);
        let (friction, state) = if contact {
            if self.state == Motion::Free {
                self.state = Motion::Sliding;
            }
            self.bed_friction(f_t, self.drive[0], v_t, normal, dt)
        } else {
            (0.0, Motion::Free)
        };
        self.friction = friction;
        self.state = state;
        let v_t_new = if state == Motion::Stuck { 0.0 } else { v_t + dt * (f_t + friction) / self.mass };
        let v_n_new = dot(self.velocity, n) + dt * dot(force, n) / self.mass;
        self.velocity = [v_t_new * t[0] + v_n_new * n[0], v_t_new * t[1] + v_n_new * n[1]];
        let face_holds = state == Motion::Stuck && self.face_holds(self.drive[0], normal, self.drive[2], bed, env.particle_spacing);
        self.turn_and_move(torque, face_holds, dt);
    }

    /// Records the step's force, torque and contact; a body before its release is held fixed
    /// (returns true), with no motion and no friction.
    fn record_or_hold(&mut self, load: FluidLoad, time: f64) -> bool {
        self.force = load.force;
        self.torque = load.torque;
        self.contact = load.contact;
        if time < self.release_time {
            self.state = Motion::Held;
            self.velocity = [0.0; 2];
            self.omega = 0.0;
            self.friction = 0.0;
            return true;
        }
        false
    }

    /// Low-passes the load `force` (F of eq. 5) along the bed and into it, and its `torque` (N
    /// of eq. 6), over the slip filter's time (eq. 7c), from their values in the step the filter
    /// `starts` (the release, and with the DEM's contacts each time the block comes to rest).
    fn low_pass_drive(&mut self, force: [f64; 2], torque: f64, starts: bool, env: &Environment) {
        let now = [dot(force, env.bed.tangent), -dot(force, env.bed.normal), torque];
        let share = if starts { 1.0 } else { filter_share(env.dt, self.slip_filter_time) };
        for (d, n) in self.drive.iter_mut().zip(now) {
            *d += share * (n - *d);
        }
    }

    /// ω from the torque (eq. 4), or none while the bed holds the body on a face (eq. 7d), then
    /// the pose from V and ω over the step.
    fn turn_and_move(&mut self, torque: f64, face_holds: bool, dt: f64) {
        self.omega = if face_holds { 0.0 } else { self.omega + dt * torque / self.inertia };
        self.centroid = [self.centroid[0] + dt * self.velocity[0], self.centroid[1] + dt * self.velocity[1]];
        self.angle += dt * self.omega;
    }

    /// Translation and rotation over one step (eqs. 3, 4) under the fluid's force and torque and
    /// the contact forces of [`crate::contact`] (no bed friction of eq. 7: the contacts carry
    /// it). Stuck: touching with no contact sliding; sliding: some contact slides; free: no
    /// contact. `friction` is the contact force along the bed tangent.
    pub fn integrate_in_contact(&mut self, force: [f64; 2], torque: f64, contact: &BodyContact, env: &Environment) {
        let (dt, bed) = (env.dt, &env.bed);
        if self.record_or_hold(FluidLoad { force, torque, contact: contact.touching }, env.time) {
            return;
        }
        let released = self.release_position.is_none();
        if released {
            self.release_position = Some(self.centroid);
        }
        self.friction = dot(contact.force, bed.tangent);
        let state = match (contact.touching, contact.sliding) {
            (false, _) => Motion::Free,
            (true, true) => Motion::Sliding,
            (true, false) => Motion::Stuck,
        };
        let comes_to_rest = state == Motion::Stuck && !matches!(self.state, Motion::Stuck | Motion::Held);
        self.low_pass_drive(force, torque, released || comes_to_rest, env);
        self.state = state;
        let f = [force[0] + contact.force[0], force[1] + contact.force[1]];
        self.velocity = [self.velocity[0] + dt * f[0] / self.mass, self.velocity[1] + dt * f[1] / self.mass];
        let [along, into, moment] = self.drive;
        let face_holds = state == Motion::Stuck && !contact.on_block && self.face_holds(along, into, moment, bed, env.particle_spacing);
        self.turn_and_move(torque + contact.torque, face_holds, dt);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::bodies::body::tests::{block, G};

    pub const DT: f64 = 1e-4;

    /// The environment of a step at `time` on a horizontal bed under water (l0 = 5 mm).
    pub fn at(time: f64) -> Environment {
        Environment { time, dt: DT, gravity: G, fluid_density: 1000.0, particle_spacing: 0.005, bed: Bed::HORIZONTAL }
    }

    #[test]
    fn prescribed_torque_gives_omega_n_t_over_i() {
        let mut b = Body::from_block(&block(0.0), 0.005, 0);
        let torque = 0.05;
        for _ in 0..5000 {
            b.integrate(FluidLoad { force: [0.0, 0.0], torque, contact: false }, &at(1.0));
        }
        let omega = torque * 5000.0 * DT / b.inertia;
        assert!((b.omega - omega).abs() < 1e-9 * omega, "ω = {} (analytic {omega})", b.omega);
        assert_eq!(b.state, Motion::Free);
    }

    #[test]
    fn a_held_body_does_not_move_and_records_its_force() {
        let mut b = Body::from_block(&block(1.0), 0.005, 0);
        b.integrate(FluidLoad { force: [5.0, -3.0], torque: 0.2, contact: true }, &at(0.5));
        assert_eq!((b.state, b.velocity, b.centroid), (Motion::Held, [0.0; 2], [1.0, 0.0175]));
        assert_eq!((b.force, b.torque), ([5.0, -3.0], 0.2));
        b.integrate(FluidLoad { force: [0.0, 0.0], torque: 0.0, contact: true }, &at(1.0));
        assert_eq!(b.state, Motion::Stuck);
        assert_eq!(b.release_position, Some([1.0, 0.0175]));
    }
}
