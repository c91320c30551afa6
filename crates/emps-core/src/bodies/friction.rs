//! Bed friction of a block (`docs/model.md` eq. 7): static friction μ W while at rest, kinetic
//! μ' W while sliding, W the normal force of the case's model (eq. 7's submerged weight, or the
//! weight less the buoyancy of the wetted part, eq. 7b); and the bed's reaction moment on a block
//! at rest on a face (eq. 7d).

use crate::bodies::body::{dot, Body, Motion};
use crate::config::NormalForceModel;
use crate::geometry::surface::Bed;

/// How far the two corners of a face may differ in height over the bed, in spacings, for the
/// face to lie flat on it (eq. 7d): far below the bed lattice's roughness (a spacing), so that
/// a block the bed holds is flat to the model's resolution.
pub const FLAT: f64 = 0.01;

impl Body {
    /// The normal force of the friction law, N/m (≥ 0).
    pub fn normal_force(&self, gravity: [f64; 2], fluid_density: f64, bed: &Bed) -> f64 {
        match self.normal_force {
            NormalForceModel::SubmergedWeight => ((self.density - fluid_density) * self.area * -dot(gravity, bed.normal)).max(0.0),
            NormalForceModel::WettedBuoyancy => {
                ((self.density * self.area - fluid_density * self.wetted_area) * -dot(gravity, bed.normal)).max(0.0)
            }
        }
    }

    /// Bed friction along the tangent (eq. 7) for one step, given the tangential driving force
    /// `f_t`, that force low-passed over the slip filter's time `drive` (eq. 7c; `f_t` itself
    /// without the filter) and the velocity `v_t`; returns the friction force and the motion
    /// after the step. Static, `-f_t`, while at rest and `|drive| ≤ μ W`; kinetic `μ' W` against
    /// the sliding direction otherwise; a sliding body whose kinetic friction would reverse it
    /// within the step stops.
    pub fn bed_friction(&self, f_t: f64, drive: f64, v_t: f64, normal: f64, dt: f64) -> (f64, Motion) {
        let static_max = self.static_friction * normal;
        let kinetic = self.kinetic_friction * normal;
        if self.state == Motion::Stuck && drive.abs() <= static_max {
            return (-f_t, Motion::Stuck);
        }
        let v_free = v_t + dt * f_t / self.mass;
        let direction = if v_free != 0.0 { v_free.signum() } else { f_t.signum() };
        if self.state != Motion::Stuck && (dt * kinetic / self.mass) >= v_free.abs() {
            return (-self.mass * v_free / dt, Motion::Stuck);
        }
        (-kinetic * direction, Motion::Sliding)
    }

    /// The face the block lies flat on, on a surface along `tangent` (eq. 7d): (half its width
    /// b/2, the centroid's height over it h/2), if that face's two corners are within [`FLAT`]
    /// spacings `l0` of the same height over the surface (a block landing tilted is brought onto
    /// its face by the bed's forces, the wall pressure or the contacts' springs, first).
    pub fn flat_face(&self, tangent: [f64; 2], l0: f64) -> Option<[f64; 2]> {
        let quarter = std::f64::consts::FRAC_PI_2;
        let relative = self.angle - tangent[1].atan2(tangent[0]);
        let turns = (relative / quarter).round();
        let tilt = relative - turns * quarter;
        let half = if turns.rem_euclid(2.0) == 0.0 { self.half_extent } else { [self.half_extent[1], self.half_extent[0]] };
        (2.0 * half[0] * tilt.sin().abs() <= FLAT * l0).then_some(half)
    }

    /// Whether the bed holds a block at rest from turning (eq. 7d): the block lies flat on a face
    /// ([`Body::flat_face`]) and the load's moment about each of that face's corners stays within
    /// the restoring moment of the load into the bed, |N − F_t h/2| ≤ F_n b/2, with F_t the load
    /// `along` the bed, F_n the load `into` it, N the `torque` about the centroid, b the face's
    /// width and h/2 the centroid's height over it: the condition of a rigid block on a rigid
    /// base to start rocking about a corner [housner1963].
    pub fn face_holds(&self, along: f64, into: f64, torque: f64, bed: &Bed, l0: f64) -> bool {
        self.flat_face(bed.tangent, l0).is_some_and(|[half_b, half_h]| (torque - along * half_h).abs() <= into.max(0.0) * half_b)
    }
}

#[cfg(test)]
mod tests {
    use crate::bodies::body::tests::{block, G};
    use crate::bodies::body::{Body, Motion};
    use crate::bodies::motion::{tests::at, FluidLoad};
    use crate::geometry::surface::Bed;

    const DT: f64 = crate::bodies::motion::tests::DT;

    fn resting_body() -> (Body, f64) {
        let mut b = Body::from_block(&block(0.0), 0.005, 0);
        b.integrate(FluidLoad { force: [0.0; 2], torque: 0.0, contact: true }, &at(0.0));
        assert_eq!(b.state, Motion::Stuck);
        let w = b.normal_force(G, 1000.0, &Bed::HORIZONTAL);
        (b, w)
    }

    #[test]
    fn the_wetted_buoyancy_lifts_a_block_by_the_water_around_its_wetted_part_only() {
        // Half the block under water: W = (ρ_r A − ρ_w A/2) g; all of it: the submerged weight;
        // dry: the weight.
        let mut b = Body::from_block(&block(0.0), 0.005, 0);
        b.normal_force = crate::config::NormalForceModel::WettedBuoyancy;
        for (wet, rho_under) in [(0.0, 0.0), (0.5, 500.0), (1.0, 1000.0)] {
            b.wetted_area = wet * b.area;
            let exact = (b.density - rho_under) * b.area * 9.81;
            let w = b.normal_force(G, 1000.0, &Bed::HORIZONTAL);
            assert!((w - exact).abs() < 1e-12 * exact, "A_wet = {wet} A: W = {w} (exact {exact})");
        }
    }

    #[test]
    fn static_friction_holds_a_body_up_to_mu_w() {
        let (mut b, w) = resting_body();
        for sign in [1.0, -1.0] {
            for _ in 0..1000 {
                b.integrate(FluidLoad { force: [sign * 0.999 * 0.6 * w, 0.0], torque: 0.0, contact: true }, &at(1.0));
            }
            assert_eq!(b.state, Motion::Stuck);
            assert_eq!(b.velocity, [0.0, 0.0]);
            assert_eq!(b.centroid, [1.0, 0.0175]);
            assert!((b.friction + sign * 0.999 * 0.6 * w).abs() < 1e-12);
        }
    }

    #[test]
    fn with_the_slip_filter_a_spike_shorter_than_its_time_holds_and_a_lasting_drive_starts_the_slide_when_its_average_reaches_mu_w() {
        // μ = 0.6, τ = 20 ms. A drive of 0.9 μ W with a spike to 2 μ W for 1 ms: the low-passed
        // drive rises to 0.9 + 1.1 (1 - (1 - Δt/τ)^10) = 0.954 μ W < μ W, the block holds (it
        // slides at once without the filter). A drive stepped from 0.9 to 1.2 μ W: the low-passed
        // drive 1.2 - 0.3 (1 - Δt/τ)^n reaches μ W after n = ln(2/3) / ln(1 - Δt/τ) = 81 steps; the
        // slide starts at that step (exact arithmetic of the filter; one step for rounding).
        use crate::bodies::motion::tests::at;
        let tau = 0.02;
        for filter in [false, true] {
            let (mut b, w) = resting_body();
            b.slip_filter_time = if filter { tau } else { 0.0 };
            let step = |b: &mut Body, f: f64| {
                b.integrate(FluidLoad { force: [f * 0.6 * w, 0.0], torque: 0.0, contact: true }, &at(1.0));
            };
            for _ in 0..1000 {
                step(&mut b, 0.9);
            }
            for _ in 0..10 {
                step(&mut b, 2.0);
            }
            step(&mut b, 0.9);
            assert_eq!(b.state == Motion::Stuck, filter, "filter {filter}: {:?} after the spike", b.state);
        }
        let (mut b, w) = resting_body();
        b.slip_filter_time = tau;
        for _ in 0..4000 {
            // 0.2 s = 10 τ: the low-passed drive at 0.9 μ W to 1e-9
            b.integrate(FluidLoad { force: [0.9 * 0.6 * w, 0.0], torque: 0.0, contact: true }, &at(1.0));
        }
        let expected = ((2.0f64 / 3.0).ln() / (1.0 - DT / tau).ln()).ceil() as i64;
        let mut n = 0;
        while b.state == Motion::Stuck {
            n += 1;
            b.integrate(FluidLoad { force: [1.2 * 0.6 * w, 0.0], torque: 0.0, contact: true }, &at(1.0));
            assert!(n < 10 * expected, "never slid");
        }
        assert!((n - expected).abs() <= 1, "slid after {n} steps, expected {expected}");
    }

    #[test]
    fn a_block_at_rest_on_a_face_turns_only_when_the_moment_about_a_corner_exceeds_the_restoring_one() {
        // The paper's block (b = 60 mm, h = 35 mm) at rest on a horizontal bed: a torque N with no
        // along-bed load is held while |N| ≤ W b / 2 and turns it beyond (Housner 1963); with an
        // along-bed load F_t = 0.5 μ W (held by friction) the limits shift by F_t h / 2.
        let (b_len, h) = (0.06, 0.035);
        for (f_t_share, torque_share, turns) in [(0.0, 0.99, false), (0.0, -0.99, false), (0.0, 1.01, true), (0.0, -1.01, true)]
            .into_iter()
            .chain([(0.5, -0.99, false), (0.5, 1.01, true)])
        {
            let (mut b, w) = resting_body();
            let f_t = f_t_share * 0.6 * w;
            let torque = torque_share * w * b_len / 2.0 + f_t * h / 2.0;
            for _ in 0..100 {
                b.integrate(FluidLoad { force: [f_t, 0.0], torque, contact: true }, &at(1.0));
            }
            assert_eq!(b.state, Motion::Stuck);
            assert_eq!(b.omega != 0.0, turns, "F_t = {f_t_share} μ W, N − F_t h/2 = {torque_share} W b/2: ω = {}", b.omega);
            assert_eq!(b.angle != 0.0, turns);
        }
    }

    #[test]
    fn a_block_at_rest_on_a_corner_is_not_held_from_turning() {
        // Tilted so that its lower face's corners differ in height by more than l0/100 (60 mm ×
        // sin 0.1° = 0.105 mm > 0.05 mm), the block lies on no face: a small torque turns it.
        let (mut b, w) = resting_body();
        b.angle = 0.1f64.to_radians();
        b.integrate(FluidLoad { force: [0.0; 2], torque: 0.01 * w * 0.03, contact: true }, &at(1.0));
        assert_eq!(b.state, Motion::Stuck);
        assert!(b.omega > 0.0);
        // Turned by a quarter (35 mm × sin 0.05° = 0.031 mm < 0.05 mm), it lies on its 35 mm face.
        b.angle = std::f64::consts::FRAC_PI_2 + 0.05f64.to_radians();
        b.omega = 0.0;
        b.integrate(FluidLoad { force: [0.0; 2], torque: 0.99 * w * 0.0175, contact: true }, &at(1.0));
        assert_eq!(b.omega, 0.0);
        b.integrate(FluidLoad { force: [0.0; 2], torque: 1.01 * w * 0.0175, contact: true }, &at(1.0));
        assert!(b.omega > 0.0);
    }

    #[test]
    fn kinetic_friction_accelerates_then_decelerates_and_stops_without_reversing() {
        let (mut b, w) = resting_body();
        let f = 1.5 * 0.6 * w;
        let steps = 2000;
        for _ in 0..steps {
            b.integrate(FluidLoad { force: [f, 0.0], torque: 0.0, contact: true }, &at(1.0));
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
            b.integrate(FluidLoad { force: [0.0, 0.0], torque: 0.0, contact: true }, &at(1.0));
            t += DT;
            assert!(b.velocity[0] >= 0.0 && b.velocity[0] <= last);
            last = b.velocity[0];
            assert!(t < 2.0 * t_stop, "never stopped");
        }
        assert_eq!(b.state, Motion::Stuck);
        assert!((t - t_stop).abs() <= DT, "stopped after {t} s (analytic {t_stop} s)");
        for _ in 0..100 {
            b.integrate(FluidLoad { force: [0.0, 0.0], torque: 0.0, contact: true }, &at(1.0));
            assert_eq!(b.velocity[0], 0.0);
        }
    }
}
