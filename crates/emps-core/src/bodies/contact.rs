//! Contact of blocks with the bed, the walls and each other, by a spring–dashpot discrete
//! element model on the blocks' boundary particles (`docs/model.md` section 4; Cundall & Strack 1979,
//! [cundall1979]).
//!
//! Each particle of a block's outer ring is a disk of diameter l0 (reaching one particle layer
//! farther through a film of water: see [`FILM_LAYERS`]). It touches a bed or wall segment (the wall particles'
//! surface) or another block (the rectangle its particles fill) when its disk overlaps it by
//! δ > 0. The normal force is `k δ - c δ̇` (its dashpot pulls a little as a contact parts, as
//! the linear spring–dashpot's whose rebound is e exactly; held to be no less than zero, e = 0.3
//! would rebound at 0.40); the
//! tangential force is a spring on the tangential displacement while the contact sticks, at most
//! `μ F_n` (Coulomb), and `μ' F_n` against the sliding direction once it slides; it sticks again
//! when the spring's force falls below `μ' F_n`. The stiffness gives a face contact an oscillation
//! period of [`PERIOD_STEPS`] time steps; the dashpot is the fraction ζ of the critical damping of
//! the masses in contact, `c = 2 ζ √(m k / N_c)` for each of the N_c contacts of two bodies (so
//! that they sum to `2 ζ √(m K)` with K = N_c k), with m the reduced mass `M_a M_b / (M_a + M_b)`
//! (the block's M against the bed) and ζ from the coefficient of restitution e,
//! `ζ = -ln e / √(π² + ln² e)` (the linear spring–dashpot's).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::bodies::body::{Body, Motion};
use crate::config::ContactConfig;
use crate::geometry::surface::Segment;

/// Time steps in one oscillation period of a block's face resting on the bed.
pub const PERIOD_STEPS: f64 = 40.0;

/// Layers of water a contact reaches through: a block settling onto the bed, or onto another
/// block, under water keeps a film of one particle layer under it, which the particles cannot
/// drain (a real film drains); a ring particle with a fluid particle between it and a surface
/// touches that surface through the film, as the paper's model counts a film as contact
/// (`bodies::correction::CONTACT_SPACINGS`). Where no water lies between (a block laid on the bed, a dry
/// contact) the contact is the disks' own.
pub const FILM_LAYERS: f64 = 1.0;

/// The fluid particles within this many spacings of a ring particle are looked at for a film.
pub const WET_SPACINGS: f64 = 2.0;

/// Tangential over normal stiffness (Cundall & Strack's usual 2/7).
const TANGENTIAL_STIFFNESS: f64 = 2.0 / 7.0;

/// What a contact point touches: a segment, or a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Other {
    Segment(u32),
    Body(u32),
}

impl Other {
    fn is_segment(self) -> bool {
        matches!(self, Other::Segment(_))
    }
}

/// The tangential spring of a contact, kept from step to step while the contact lasts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    /// Tangential spring force, N/m (along the contact's tangent).
    pub force: f64,
    pub sliding: bool,
    /// The depth the normal spring counts from, m: zero for a contact of the disks' own; for a
    /// contact through a film, its depth when the film formed, and less as the gap opens (see
    /// [`contact_forces`]).
    pub rest_depth: f64,
}

/// The springs of the contacts of the last step, by (body, ring particle, what it touches).
pub type Springs = BTreeMap<(u32, u32, Other), Spring>;

/// The contact model of a simulation, its bed and wall segments, and its contacts' springs.
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    pub config: ContactConfig,
    pub segments: Vec<Segment>,
    pub springs: Springs,
}

/// The contact force and torque on one body in a step, and how its contacts behave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyContact {
    pub force: [f64; 2],
    pub torque: f64,
    /// Touches anything (the bed, a wall, a block).
    pub touching: bool,
    /// Some contact slides.
    pub sliding: bool,
    /// Touches another block.
    pub on_block: bool,
}

/// One overlap found: body `a`'s ring particle `k` against `other`, at point `at`, with unit
/// normal `normal` (pointing into body a) and depth `depth`, through a film of water or not.
struct Overlap {
    a: usize,
    k: usize,
    other: Other,
    at: [f64; 2],
    normal: [f64; 2],
    depth: f64,
    film: bool,
    /// The depth its normal spring counts from ([`Spring::rest_depth`]).
    rest: f64,
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Velocity of the point `at` moving with body `b`, m/s.
fn point_velocity(b: &Body, at: [f64; 2]) -> [f64; 2] {
    let d = sub(at, b.centroid);
    [b.velocity[0] - b.omega * d[1], b.velocity[1] + b.omega * d[0]]
}

/// The disk of radius `radius` at `c` against a segment: the touching point and the normal
/// out of the segment (from its left side; from its end points, radially), if they overlap.
pub(crate) fn against_segment(c: [f64; 2], radius: f64, s: &Segment) -> Option<Touch> {
    let ab = sub(s.b, s.a);
    let len2 = dot(ab, ab);
    let t = (dot(sub(c, s.a), ab) / len2).clamp(0.0, 1.0);
    let q = [s.a[0] + t * ab[0], s.a[1] + t * ab[1]];
    let len = len2.sqrt();
    let left = [-ab[1] / len, ab[0] / len];
    let d = sub(c, q);
    if t > 0.0 && t < 1.0 {
        let h = dot(d, left); // signed height above the segment: a disk sunk below still comes up
        return (h < radius && h > -radius).then_some((q, left, radius - h));
    }
    let r = dot(d, d).sqrt();
    (r < radius && r > 0.0 && dot(d, left) > -radius).then(|| (q, [d[0] / r, d[1] / r], radius - r))
}

/// The disk of radius `radius` at `c` against the rectangle of body `b` (the square cells of
/// its particles): the touching point on its surface, the normal out of it, the depth.
fn against_body(c: [f64; 2], radius: f64, b: &Body) -> Option<Touch> {
    let (s, co) = b.angle.sin_cos();
    let d = sub(c, b.centroid);
    let (u, v) = (co * d[0] + s * d[1], -s * d[0] + co * d[1]);
    let (hx, hy) = (b.half_extent[0], b.half_extent[1]);
    let to_world = |nu: f64, nv: f64| [co * nu - s * nv, s * nu + co * nv];
    let (qu, qv) = (u.clamp(-hx, hx), v.clamp(-hy, hy));
    if qu != u || qv != v {
        let (du, dv) = (u - qu, v - qv);
        let r = (du * du + dv * dv).sqrt();
        if r >= radius {
            return None;
        }
        let q = to_world(qu, qv);
        let n = to_world(du / r, dv / r);
        return Some(([b.centroid[0] + q[0], b.centroid[1] + q[1]], n, radius - r));
    }
    // The centre is inside: out through the nearest face.
    let (gap_u, gap_v) = (hx - u.abs(), hy - v.abs());
    let (q, n, gap) = if gap_u < gap_v {
        ((u.signum() * hx, v), to_world(u.signum(), 0.0), gap_u)
    } else {
        ((u, v.signum() * hy), to_world(0.0, v.signum()), gap_v)
    };
    let q = to_world(q.0, q.1);
    Some(([b.centroid[0] + q[0], b.centroid[1] + q[1]], n, radius + gap))
}

/// ζ of the coefficient of restitution e of a linear spring–dashpot.
pub fn damping_ratio(restitution: f64) -> f64 {
    let l = restitution.ln();
    -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// Every overlap of the bodies' ring particles with the segments and the other bodies, in a
/// fixed order (body, ring particle, segments then bodies).
fn overlaps(bodies: &[Body], segments: &[Segment], l0: f64, water: &Water) -> Vec<Overlap> {
    let mut found = Vec::new();
    for (a, body) in bodies.iter().enumerate() {
        if !body.takes_part() {
            continue;
        }
        let reach = body.half_extent[0].hypot(body.half_extent[1]) + l0;
        for &k in &body.ring {
            let c = body.particle_position(k as usize);
            let near: &[[f64; 2]] = water.get(a).and_then(|w| w.get(k as usize)).map_or(&[], |v| v.as_slice());
            for (s, seg) in segments.iter().enumerate() {
                if let Some(((at, normal, depth), film)) = touching(l0, near, |r| against_segment(c, r, seg)) {
                    found.push(Overlap { a, k: k as usize, other: Other::Segment(s as u32), at, normal, depth, film, rest: 0.0 });
                }
            }
            for (b, other) in bodies.iter().enumerate() {
                let within = other.half_extent[0].hypot(other.half_extent[1]) + reach;
                if b == a
                    || !other.takes_part()
                    || dot(sub(other.centroid, body.centroid), sub(other.centroid, body.centroid)) > within * within
                {
                    continue;
                }
                if let Some(((at, normal, depth), film)) = touching(l0, near, |r| against_body(c, r, other)) {
                    found.push(Overlap { a, k: k as usize, other: Other::Body(b as u32), at, normal, depth, film, rest: 0.0 });
                }
            }
        }
    }
    found
}

/// Where a disk touches a surface: the point, the normal out of the surface, the depth (m).
pub(crate) type Touch = ([f64; 2], [f64; 2], f64);

/// For each body and each of its particles, where the fluid particles within [`WET_SPACINGS`]
/// spacings of it are, relative to it (m); empty where there are none (dry).
pub type Water = [Vec<Vec<[f64; 2]>>];

/// The contact of the disk at `c`, found by `test(radius)`: with radius l0 / 2, or, where a film
/// of water lies between the disk and what it nears (a fluid particle in the gap, within 0.75 l0
/// across the normal, and room for it: the disk's centre at least l0 from the surface), with
/// radius l0 / 2 + [`FILM_LAYERS`] l0 (then `true`, a film contact). A film contact thus starts
/// at no more than half a spacing deep, as a block settles onto it.
fn touching(l0: f64, near: &[[f64; 2]], test: impl Fn(f64) -> Option<Touch>) -> Option<(Touch, bool)> {
    if let Some(found) = test(0.5 * l0) {
        return Some((found, false));
    }
    if near.is_empty() {
        return None;
    }
    let (at, normal, depth) = test(0.5 * l0 + FILM_LAYERS * l0)?;
    let gap = 0.5 * l0 + FILM_LAYERS * l0 - depth; // from the disk's centre to the surface
    if gap < l0 {
        return None; // no room for a film: the disk is within half a spacing of the surface
    }
    let tangent = [-normal[1], normal[0]];
    let film = near.iter().any(|d| {
        let (down, across) = (-dot(*d, normal), dot(*d, tangent));
        down > 0.25 * l0 && down < gap + 0.25 * l0 && across.abs() < 0.75 * l0
    });
    film.then_some(((at, normal, depth), true))
}

/// The masses in contact: the reduced mass of two bodies, a body's own against the bed, kg/m.
fn reduced_mass(bodies: &[Body], a: usize, other: Other) -> f64 {
    match other {
        Other::Segment(_) => bodies[a].mass,
        Other::Body(b) => {
            let (ma, mb) = (bodies[a].mass, bodies[b as usize].mass);
            ma * mb / (ma + mb)
        }
    }
}

/// Static and kinetic friction coefficients of a contact: the block's against the bed, the
/// mean of the two blocks' between blocks.
fn friction(bodies: &[Body], a: usize, other: Other) -> (f64, f64) {
    let ba = &bodies[a];
    match other {
        Other::Segment(_) => (ba.static_friction, ba.kinetic_friction),
        Other::Body(b) => {
            let bb = &bodies[b as usize];
            (0.5 * (ba.static_friction + bb.static_friction), 0.5 * (ba.kinetic_friction + bb.kinetic_friction))
        }
    }
}

/// The pair of bodies a contact is between, in order (a segment as the pair (a, none)).
fn pair(a: usize, other: Other) -> (usize, Option<usize>) {
    match other {
        Other::Segment(_) => (a, None),
        Other::Body(b) => (a.min(b as usize), Some(a.max(b as usize))),
    }
}

/// A contact's normal force and trial tangential spring force for this step.
struct Trial {
    f_n: f64,
    spring: f64,
    damping: f64,
    v_t: f64,
}

/// The contact forces on every body for one step of `dt` (seconds), and the springs kept for
/// the next (those of contacts that last). Held bodies take part as fixed obstacles (their
/// forces are not used), gone ones not at all.
///
/// Stick or slip is decided for each pair of bodies in contact (a body and the bed count as a
/// pair) as a whole, as for a rigid block on the bed: the pair sticks while the sum of its
/// contacts' tangential spring forces is within μ (μ' once it slides) times the sum of their
/// normal forces; sliding, each contact carries μ' times its normal force against its own
/// tangential motion. (Deciding contact by contact, the lightly loaded ones slip first and a
/// block pushed at mid-height slides at 0.94 μ W instead of μ W.) With a slip filter (`docs/model.md`
/// eq. 7c) a block at rest flat on a face on the bed or a wall (`Body::flat_face`) starts to
/// slide when its along-bed load low-passed over the filter's time exceeds μ times its normal
/// load low-passed alike, from the step it came to rest (`Body::drive`): the springs, which
/// follow every pressure spike within their period of a few steps, no longer decide it; a block
/// landing, sliding or rocking on a corner is decided by its springs.
///
/// A contact through a film counts its depth from its depth when the film formed, and from less
/// as its gap opens (the least depth since): water that enters the gap under a block rising off
/// the bed, as soon as there is room for a particle, finds the block's disk already within the
/// film's reach and would otherwise kick it off with the spring's force of that depth (a block
/// released on the bed was thrown up and set rolling). A block settling onto a film forms it at
/// no depth and is held as before. Such a contact, at or above its rest depth, carries no force
/// and does not touch; it is kept for its rest depth.
pub fn contact_forces(
    bodies: &[Body],
    segments: &[Segment],
    springs: &mut Springs,
    config: &ContactConfig,
    l0: f64,
    dt: f64,
    water: &Water,
) -> Vec<BodyContact> {
    let mut found = overlaps(bodies, segments, l0, water);
    let mut next = Springs::new();
    found.retain_mut(|o| {
        let key = (o.a as u32, o.k as u32, o.other);
        o.rest = match springs.get(&key) {
            _ if !o.film => 0.0,
            Some(before) => before.rest_depth.min(o.depth),
            None => o.depth,
        };
        if o.depth <= o.rest {
            next.insert(key, Spring { rest_depth: o.rest, ..Spring::default() });
        }
        o.depth > o.rest
    });
    let mut count: BTreeMap<(usize, Option<usize>), usize> = BTreeMap::new();
    for o in &found {
        *count.entry(pair(o.a, o.other)).or_default() += 1;
    }
    let omega = 2.0 * std::f64::consts::PI / (PERIOD_STEPS * dt);
    let zeta = damping_ratio(config.restitution);
    let tangent = |n: [f64; 2]| [-n[1], n[0]];
    let trials: Vec<Trial> = found
        .iter()
        .map(|o| {
            let body = &bodies[o.a];
            let m = reduced_mass(bodies, o.a, o.other);
            let faces = match o.other {
                Other::Segment(_) => body.face_particles(),
                Other::Body(b) => body.face_particles().max(bodies[b as usize].face_particles()),
            };
            let k_n = m * omega * omega / faces as f64;
            let contacts = count[&pair(o.a, o.other)] as f64;
            let c_n = 2.0 * zeta * (m * k_n / contacts).sqrt();
            let k_t = TANGENTIAL_STIFFNESS * k_n;
            let v_other = match o.other {
                Other::Segment(_) => [0.0; 2],
                Other::Body(b) => point_velocity(&bodies[b as usize], o.at),
            };
            let v = sub(point_velocity(body, o.at), v_other);
            let v_t = dot(v, tangent(o.normal));
            let before = springs.get(&(o.a as u32, o.k as u32, o.other)).copied().unwrap_or_default();
            Trial {
                f_n: k_n * (o.depth - o.rest) - c_n * dot(v, o.normal),
                spring: before.force - k_t * v_t * dt,
                damping: 2.0 * zeta * (m * k_t / contacts).sqrt(),
                v_t,
            }
        })
        .collect();
    // Per pair: Σ spring, Σ pushing normal force, and whether it slid in the last step.
    let mut pairs: BTreeMap<(usize, Option<usize>), (f64, f64, bool)> = BTreeMap::new();
    for (o, t) in found.iter().zip(&trials) {
        let e = pairs.entry(pair(o.a, o.other)).or_default();
        e.0 += t.spring;
        e.1 += t.f_n.max(0.0);
        e.2 |= springs.get(&(o.a as u32, o.k as u32, o.other)).is_some_and(|s| s.sliding);
    }
    let mut out = vec![BodyContact::default(); bodies.len()];
    for (o, t) in found.iter().zip(&trials) {
        let body = &bodies[o.a];
        let (mu_s, mu_k) = friction(bodies, o.a, o.other);
        let (sum, pressing, slid) = pairs[&pair(o.a, o.other)];
        let at_rest = matches!(body.state, Motion::Stuck | Motion::Held)
            && match o.other {
                Other::Segment(s) => body.flat_face(segments[s as usize].tangent(), l0).is_some(),
                Other::Body(_) => false,
            };
        let sliding = if body.slip_filter_time > 0.0 && !slid && at_rest {
            let [along, normal, _] = body.drive;
            along.abs() > mu_s * normal.max(0.0)
        } else {
            sum.abs() > if slid { mu_k } else { mu_s } * pressing
        };
        let spring = if sliding {
            Spring { force: mu_k * t.f_n.max(0.0) * t.spring.signum(), sliding, rest_depth: o.rest }
        } else {
            Spring { force: t.spring, sliding, rest_depth: o.rest }
        };
        let f_t = if sliding { spring.force } else { spring.force - t.damping * t.v_t };
        next.insert((o.a as u32, o.k as u32, o.other), spring);
        let (n, tt) = (o.normal, tangent(o.normal));
        let f = [t.f_n * n[0] + f_t * tt[0], t.f_n * n[1] + f_t * tt[1]];
        let on_a = &mut out[o.a];
        on_a.force = [on_a.force[0] + f[0], on_a.force[1] + f[1]];
        on_a.torque += cross(sub(o.at, body.centroid), f);
        on_a.touching = true;
        on_a.sliding |= sliding;
        on_a.on_block |= !o.other.is_segment();
        if let Other::Body(b) = o.other {
            let on_b = &mut out[b as usize];
            on_b.force = [on_b.force[0] - f[0], on_b.force[1] - f[1]];
            on_b.torque -= cross(sub(o.at, bodies[b as usize].centroid), f);
            on_b.touching = true;
            on_b.sliding |= sliding;
            on_b.on_block = true;
        }
    }
    *springs = next;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bodies::body::Motion;
    use crate::bodies::motion::Environment;
    use crate::config::{BlockConfig, ContactModel, NormalForceModel};
    use crate::geometry::surface::Bed;

    const L0: f64 = 0.005;
    const DT: f64 = 1e-4;
    const G: f64 = -9.81;

    fn body(length: f64, height: f64, centroid: [f64; 2], mu: (f64, f64)) -> Body {
        let block = BlockConfig {
            length,
            height,
            centroid,
            angle: 0.0,
            density: 2300.0,
            static_friction: mu.0,
            kinetic_friction: mu.1,
            release_time: 0.0,
            normal_force: NormalForceModel::SubmergedWeight,
            slip_filter_time: 0.0,
        };
        Body::from_block(&block, L0, 0)
    }

    /// A flat bed along y = 0, far wider than the blocks.
    fn bed() -> Vec<Segment> {
        vec![Segment { a: [-1.0, 0.0], b: [1.0, 0.0] }]
    }

    /// Bodies in air on the bed under gravity and the loads `load(step, bodies)` (force at the
    /// centroid), stepped as the simulation steps them: contact forces from the poses of
    /// before the step, then the integration.
    struct Dry {
        bodies: Vec<Body>,
        contacts: Contacts,
        /// A torque on each body besides the loads', N.
        torques: Vec<f64>,
    }

    impl Dry {
        fn new(bodies: Vec<Body>, restitution: f64) -> Self {
            let config = ContactConfig { model: ContactModel::Dem, restitution, ..ContactConfig::default() };
            let torques = vec![0.0; bodies.len()];
            Dry { bodies, contacts: Contacts { config, segments: bed(), springs: Springs::new() }, torques }
        }

        fn step(&mut self, step: usize, load: impl Fn(usize, &[Body]) -> Vec<[f64; 2]>) -> Vec<BodyContact> {
            let c = &mut self.contacts;
            let touch = contact_forces(&self.bodies, &c.segments, &mut c.springs, &c.config, L0, DT, &[]);
            let loads = load(step, &self.bodies);
            for (b, body) in self.bodies.iter_mut().enumerate() {
                let f = [loads[b][0], body.mass * G + loads[b][1]];
                let env = Environment {
                    time: step as f64 * DT,
                    dt: DT,
                    gravity: [0.0, G],
                    fluid_density: 1000.0,
                    particle_spacing: L0,
                    bed: Bed::HORIZONTAL,
                };
                body.integrate_in_contact(f, self.torques[b], &touch[b], &env);
            }
            touch
        }
    }

    fn no_load(n: usize) -> impl Fn(usize, &[Body]) -> Vec<[f64; 2]> {
        move |_, _| vec![[0.0; 2]; n]
    }

    /// The rebound speed over the impact speed of a block dropped flat from 20 mm.
    fn bounce(restitution: f64) -> f64 {
        let mut dry = Dry::new(vec![body(0.04, 0.02, [0.0, 0.01 + 0.02], (0.6, 0.5))], restitution);
        let (mut impact, mut touched) = (None, false);
        for step in 0..20_000 {
            let v = dry.bodies[0].velocity[1];
            let touch = dry.step(step, no_load(1))[0].touching;
            if touch && impact.is_none() {
                impact = Some(-v);
            }
            touched |= touch;
            if touched && !touch {
                return dry.bodies[0].velocity[1] / impact.unwrap();
            }
        }
        panic!("the block did not bounce off");
    }

    #[test]
    fn a_block_dropped_on_the_bed_bounces_back_with_its_coefficient_of_restitution() {
        // Within 10 %: gravity acts during the contact's 2 ms (it takes from the rebound), and 40
        // time steps a period discretise the continuous oscillator whose rebound is exactly e
        // (measured: 0.281, 0.497, 0.795).
        for e in [0.3, 0.5, 0.8] {
            let got = bounce(e);
            assert!((got - e).abs() < 0.1 * e, "e = {e}: rebound ratio {got}");
        }
    }

    /// A block of 40 × 20 mm free above the bed, its bottom row's centres `height` over it,
    /// moving at `vy`, with a water particle under each of its bottom row (0.6 l0 below it):
    /// the contact force on it, and whether it touches.
    fn over_a_film(springs: &mut Springs, height: f64, vy: f64) -> BodyContact {
        let mut b = body(0.04, 0.02, [0.0, height + 0.01 - 0.5 * L0], (0.6, 0.5));
        b.state = Motion::Free;
        b.velocity = [0.0, vy];
        let water: Vec<Vec<[f64; 2]>> =
            (0..b.offsets.len()).map(|k| if b.offsets[k][1] < -0.01 + L0 { vec![[0.0, -0.6 * L0]] } else { Vec::new() }).collect();
        let config = ContactConfig { model: ContactModel::Dem, ..ContactConfig::default() };
        contact_forces(&[b], &bed(), springs, &config, L0, DT, &[water])[0]
    }

    #[test]
    fn water_entering_the_gap_under_a_rising_block_does_not_kick_it() {
        // The bottom row 1.25 l0 over the bed, rising: a water particle now fits under it, and
        // the film's reach (1.5 l0) takes a quarter spacing of depth at once. Measured with the
        // new contact counted from no depth: 5.55e3 N/m up, some 300 times the block's weight of
        // 18 N/m. From its depth at formation: nothing, and nothing as it goes on rising.
        let mut springs = Springs::new();
        for (step, height) in [1.25, 1.27, 1.3].into_iter().enumerate() {
            let c = over_a_film(&mut springs, height * L0, 0.1);
            assert!(!c.touching && c.force == [0.0; 2], "step {step}: {c:?}");
        }
    }

    #[test]
    fn a_block_settling_onto_a_film_is_held_by_it() {
        // Coming down, the film forms at the reach of 1.5 l0 at no depth; from there the spring
        // pushes up as the gap closes, by k (depth - its depth at formation).
        let mut springs = Springs::new();
        let c = over_a_film(&mut springs, 1.499 * L0, -0.01);
        let first = c.force[1];
        let c = over_a_film(&mut springs, 1.4 * L0, -0.01);
        assert!(c.touching && c.force[1] > 0.0, "{c:?}");
        let rest = springs.values().map(|s| s.rest_depth).fold(0.0, f64::max);
        assert!(rest < 0.002 * L0, "the film formed {rest} m deep");
        assert!(first.abs() < c.force[1] * 0.02, "at formation {first} N/m, then {}", c.force[1]);
    }

    #[test]
    fn a_stack_of_three_blocks_stays_at_rest() {
        // Each block rests on the one below (bottom on the bed), as laid out: the stack must
        // settle under its weight and not drift (bound 1 mm in 5 s: a fifth of a spacing, far below
        // the motion any flow would give it).
        let bodies = vec![
            body(0.06, 0.03, [0.0, 0.015], (0.6, 0.5)),
            body(0.04, 0.02, [0.005, 0.04], (0.6, 0.5)),
            body(0.02, 0.02, [-0.005, 0.06], (0.6, 0.5)),
        ];
        let start: Vec<[f64; 2]> = bodies.iter().map(|b| b.centroid).collect();
        let mut dry = Dry::new(bodies, 0.5);
        for step in 0..50_000 {
            dry.step(step, no_load(3));
        }
        for (b, s) in dry.bodies.iter().zip(&start) {
            let drift = (b.centroid[0] - s[0]).hypot(b.centroid[1] - s[1]);
            assert!(drift < 1e-3, "block moved {drift} m");
            assert!(b.angle.abs() < 1e-3, "block turned {} rad", b.angle);
            assert_eq!(b.state, Motion::Stuck);
        }
    }

    #[test]
    fn a_block_pushed_against_another_pushes_it() {
        // On a frictionless bed, a force F on block A, touching block B downstream: the two move
        // together at F / (M_A + M_B), and B feels F M_B / (M_A + M_B) (within 2 %: the contact
        // spring's oscillation, averaged over 0.5 s).
        let bodies = vec![body(0.04, 0.02, [0.0, 0.01], (0.0, 0.0)), body(0.06, 0.03, [0.05, 0.015], (0.0, 0.0))];
        let (ma, mb) = (bodies[0].mass, bodies[1].mass);
        let mut dry = Dry::new(bodies, 0.5);
        let f = 5.0;
        let steps = 5_000;
        for step in 0..steps {
            dry.step(step, |_, _| vec![[f, 0.0], [0.0, 0.0]]);
        }
        let t = steps as f64 * DT;
        let expected = f / (ma + mb);
        for b in &dry.bodies {
            let a = 2.0 * (b.centroid[0] - b.release_position.unwrap()[0]) / (t * t);
            assert!((a - expected).abs() < 0.02 * expected, "acceleration {a}, expected {expected}");
        }
        let gap = dry.bodies[1].centroid[0] - dry.bodies[0].centroid[0] - 0.05;
        assert!(gap.abs() < 0.05 * L0, "the blocks parted or overlapped by {gap} m");
    }

    #[test]
    fn with_the_slip_filter_a_block_holds_through_a_spike_shorter_than_its_time() {
        // μ = 0.6, a push ramped over 0.2 s to 0.9 μ W, then a spike to 1.5 μ W for 1 ms:
        // without the filter the pair's spring sum passes μ W and the block slides on (μ' = 0.5
        // < 0.9 μ); with τ = 20 ms the low-passed load stays under μ W and the block holds (moves
        // less than 0.1 mm, its springs' give); a push stepped to 1.2 μ W then starts the slide.
        let moved = |dry: &Dry| dry.bodies[0].centroid[0] - dry.bodies[0].release_position.unwrap()[0];
        for tau in [0.0, 0.02] {
            let mut dry = Dry::new(vec![body(0.04, 0.02, [0.0, 0.01], (0.6, 0.5))], 0.5);
            dry.bodies[0].slip_filter_time = tau;
            let w = -dry.bodies[0].mass * G;
            let push = |step: usize| 0.6 * w * if (5_000..5_010).contains(&step) { 1.5 } else { 0.9 * (step as f64 / 2_000.0).min(1.0) };
            for step in 0..5_000 {
                dry.step(step, |s, _| vec![[push(s), 0.0]]);
            }
            assert!(moved(&dry).abs() < 1e-4, "τ = {tau}: moved {} m before the spike", moved(&dry));
            for step in 5_000..10_000 {
                dry.step(step, |s, _| vec![[push(s), 0.0]]);
            }
            if tau > 0.0 {
                assert!(moved(&dry).abs() < 1e-4, "τ = {tau}: moved {} m", moved(&dry));
                for step in 10_000..12_000 {
                    dry.step(step, |_, _| vec![[1.2 * 0.6 * w, 0.0]]);
                }
                assert!(moved(&dry) > 1e-3, "τ = {tau}, pushed at 1.2 μ W: moved {} m", moved(&dry));
            } else {
                assert!(moved(&dry) > 1e-3, "without the filter: moved {} m", moved(&dry));
            }
        }
    }

    #[test]
    fn a_block_at_rest_on_a_face_turns_only_when_the_moment_about_a_corner_exceeds_the_restoring_one() {
        // Eq. 7d with the contacts: a block 40 × 20 mm settled on the bed, then a torque N
        // ramped to 0.99 W b / 2 is held (ω stays 0, the face on the bed), and one of 1.05 W b / 2
        // tips it (Housner 1963).
        for (share, turns) in [(0.99, false), (-0.99, false), (1.05, true), (-1.05, true)] {
            let mut dry = Dry::new(vec![body(0.04, 0.02, [0.0, 0.01], (0.6, 0.5))], 0.5);
            let w = -dry.bodies[0].mass * G;
            for step in 0..4_000 {
                dry.torques[0] = share * w * 0.02 * (step as f64 / 2_000.0).min(1.0);
                dry.step(step, no_load(1));
                if !turns {
                    assert_eq!(dry.bodies[0].omega, 0.0, "N = {share} W b/2, step {step}");
                }
            }
            assert_eq!(dry.bodies[0].angle.abs() > 0.01, turns, "N = {share} W b/2: angle {}", dry.bodies[0].angle);
        }
    }

    /// Pushes a block resting on the bed with a horizontal force at its centroid (mid-height),
    /// rising as W t / 2 s; returns whether it tipped (turned by 0.02 rad before sliding 1 mm),
    /// and the force over its weight at that moment.
    fn push(length: f64, height: f64, mu: (f64, f64)) -> (bool, f64) {
        let mut dry = Dry::new(vec![body(length, height, [0.0, 0.5 * height], mu)], 0.5);
        let w = -dry.bodies[0].mass * G;
        let load = |step: usize| w * step as f64 * DT / 2.0;
        for step in 0..40_000 {
            dry.step(step, |s, _| vec![[load(s), 0.0]]);
            let b = &dry.bodies[0];
            if b.angle.abs() > 0.02 {
                return (true, load(step) / w);
            }
            if b.centroid[0].abs() > 1e-3 && b.angle.abs() < 0.02 {
                return (false, load(step) / w);
            }
        }
        panic!("the block neither tipped nor slid");
    }

    #[test]
    fn a_pushed_block_tips_about_its_edge_when_its_width_over_height_is_below_mu_and_slides_otherwise() {
        // Statics of a block of width b and height h pushed at mid-height by F: it tips when
        // F h / 2 > W b / 2, it slides when F > μ W; tipping comes first when b / h < μ. The
        // discrete block pivots on the centre of its last particle, l0 / 2 in from its edge,
        // so it tips at F / W between (b - l0) / h and b / h.
        let (tipped, at) = push(0.02, 0.04, (0.8, 0.7)); // b / h = 0.5 < μ = 0.8
        assert!(tipped, "slid at F / W = {at}");
        assert!(at > (0.02 - L0) / 0.04 - 0.02 && at < 0.5 + 0.02, "tipped at F / W = {at}");
        let (tipped, at) = push(0.04, 0.02, (0.6, 0.5)); // b / h = 2 > μ = 0.6
        assert!(!tipped, "tipped at F / W = {at}");
        assert!((at - 0.6).abs() < 0.03, "slid at F / W = {at}, μ = 0.6"); // 5 %: the ramp's overshoot
    }
}
