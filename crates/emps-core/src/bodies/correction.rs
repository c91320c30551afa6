//! The rigid-body correction after the fluid step (`docs/model.md` eqs. 5–8, the
//! passively-moving-solid method of Koshizuka, Nobe & Oka 1998, [koshizuka1998]): the body's
//! particles went through the fluid step with the fluid; their momentum change becomes the force
//! F and torque N on the body, the body moves, and its particles are put back on the rigid motion.

use crate::bodies::body::{Body, Motion};
use crate::bodies::contact::{against_segment, contact_forces, Contacts, WET_SPACINGS};
use crate::bodies::friction::FLAT;
use crate::bodies::motion::{Environment, FluidLoad};
use crate::config::ContactModel;
use crate::geometry::surface::Segment;
use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// A rigid particle is in contact with the bed when its centre is within this many particle
/// spacings of a wall particle's centre. Resting directly on the bed the distance is one
/// spacing; a block that sinks onto the bed through water keeps a film of one particle layer
/// under it (it cannot drain at the resolution of the particles), which puts it at about 1.5
/// spacings: that too is resting on the bed, a film of two layers (2.5 spacings) is not.
pub const CONTACT_SPACINGS: f64 = 2.0;

/// Removes the particles of the bodies whose centroid has fallen (`has_fallen(x, y)`, m) and marks
/// those bodies gone; returns how many particles were removed.
pub fn remove_fallen_bodies(p: &mut Particles, bodies: &mut [Body], has_fallen: impl Fn(f64, f64) -> bool) -> usize {
    let mut fallen = vec![false; bodies.len()];
    for (b, body) in bodies.iter_mut().enumerate() {
        if body.state != Motion::Gone && has_fallen(body.centroid[0], body.centroid[1]) {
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

/// The walls' share of the fluid step's force on one body with the paper's contacts, N/m, and
/// its torque about the centroid, N: the bed's reaction (`docs/model.md` eq. 7e).
#[derive(Clone, Copy, Debug, Default)]
struct Reaction {
    force: [f64; 2],
    torque: f64,
}

impl Reaction {
    /// The torque about the centroid of a body touching the walls when their force, pushing it
    /// off them, acts at the point where the body bears on them ([`bearing_point`], eq. 7e)
    /// instead of spread over its particles as the walls' pressure spreads it. A pull (the
    /// suction of a gap opening under a block that lifts off) is the water's, spread over the
    /// gap: it stays where it acts.
    fn at_the_bearing_point(&self, body: &Body, torque: f64, segments: &[Segment], l0: f64) -> f64 {
        match bearing_point(body, segments, l0) {
            Some(at) => {
                let d = [at[0] - body.centroid[0], at[1] - body.centroid[1]];
                let pushes = d[0] * self.force[0] + d[1] * self.force[1] < 0.0;
                if pushes {
                    torque - self.torque + d[0] * self.force[1] - d[1] * self.force[0]
                } else {
                    torque
                }
            }
            None => torque,
        }
    }
}

/// Where a body bears on the walls' surfaces (eq. 7e): the mean of the points of the surfaces
/// nearest its outer particles, each weighted by `1 - g / (FLAT l0)` for a particle g farther
/// from its surface than the body's nearest one (none beyond [`FLAT`] l0): on a face lying
/// flat (eq. 7d's tolerance) the face's middle, on a corner the corner. None when no outer
/// particle is within [`CONTACT_SPACINGS`] l0 of a surface.
fn bearing_point(body: &Body, segments: &[Segment], l0: f64) -> Option<[f64; 2]> {
    let reach = CONTACT_SPACINGS * l0;
    let mut near = Vec::new();
    for &k in &body.ring {
        let c = body.particle_position(k as usize);
        for seg in segments {
            if let Some((at, _, depth)) = against_segment(c, reach, seg) {
                near.push((reach - depth, at));
            }
        }
    }
    let lowest = near.iter().map(|n| n.0).fold(f64::INFINITY, f64::min);
    let (mut sum, mut weights) = ([0.0; 2], 0.0);
    for (gap, at) in near {
        let w = (1.0 - (gap - lowest) / (FLAT * l0)).max(0.0);
        sum = [sum[0] + w * at[0], sum[1] + w * at[1]];
        weights += w;
    }
    (weights > 0.0).then(|| [sum[0] / weights, sum[1] / weights])
}

/// Rigid-body correction after the fluid step (`docs/model.md` eqs. 5–8): per body, the force
/// `F = Σ m_i (v̂_i - v_i^k) / Δt` and torque `N = Σ (r_i^k - r_g^k) × m_i (v̂_i - v_i^k) / Δt`
/// from its particles' momentum change, the friction and the integration of the body, then the
/// particles put back on the rigid motion. With the paper's contacts the walls' share of the
/// pressure gradient, `wall_push` (m/s² per particle, [`crate::fluid::wall_reaction`]), is the
/// bed's reaction: on a body touching the walls it acts where the body bears on them (eq. 7e).
/// With the DEM contacts, the contact forces of [`crate::bodies::contact`] (from the poses of
/// before the step) replace the bed friction. Sums run in the particles' (deterministic) order.
pub fn rigid_body_correction(
    p: &mut Particles,
    grid: &CellGrid,
    bodies: &mut [Body],
    contacts: &mut Contacts,
    wall_push: &[[f64; 2]],
    env: &Environment,
) {
    if bodies.is_empty() {
        return;
    }
    let (dt, l0) = (env.dt, env.particle_spacing);
    let contact_r = CONTACT_SPACINGS * l0;
    let dem = (contacts.config.model == ContactModel::Dem).then(|| {
        let water = water_near(p, grid, bodies, WET_SPACINGS * l0);
        contact_forces(bodies, &contacts.segments, &mut contacts.springs, &contacts.config, l0, dt, &water)
    });
    let mut sums = vec![([0.0f64; 2], 0.0f64, false); bodies.len()];
    let mut reactions = vec![Reaction::default(); bodies.len()];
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
        if dem.is_none() {
            let reaction = &mut reactions[b];
            let push = wall_push.get(i).map_or([0.0; 2], |a| [body.particle_mass * a[0], body.particle_mass * a[1]]);
            reaction.force = [reaction.force[0] + push[0], reaction.force[1] + push[1]];
            reaction.torque += d[0] * push[1] - d[1] * push[0];
            if !s.2 {
                grid.for_each_neighbor(i, &p.x, &p.y, |j, _, _, r| s.2 |= p.kind[j] == Kind::Wall && r <= contact_r);
            }
        }
    }
    for (b, (body, (force, torque, contact))) in bodies.iter_mut().zip(sums).enumerate() {
        if body.state != Motion::Gone {
            match &dem {
                None => {
                    let torque = if contact { reactions[b].at_the_bearing_point(body, torque, &contacts.segments, l0) } else { torque };
                    body.integrate(FluidLoad { force, torque, contact }, env)
                }
                Some(touch) => body.integrate_in_contact(force, torque, &touch[b], env),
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
    use crate::bodies::body::tests::block;

    const L0: f64 = 0.005;

    /// The paper's block (60 × 35 mm) at `angle` with its lowest particle centre half a spacing
    /// over a bed along y = 0.
    fn on_the_bed(angle: f64) -> Body {
        let mut b = Body::from_block(&block(0.0), L0, 0);
        b.angle = angle;
        let lowest = (0..b.offsets.len()).map(|k| b.arm(k)[1]).fold(f64::INFINITY, f64::min);
        b.centroid = [1.0, 0.5 * L0 - lowest];
        b
    }

    fn bed() -> Vec<Segment> {
        vec![Segment { a: [0.0, 0.0], b: [2.0, 0.0] }]
    }

    #[test]
    fn a_block_bears_on_the_middle_of_a_flat_face_and_on_the_corner_it_is_tilted_onto() {
        // Flat: every particle of the bottom row is as near the bed, the point is under the
        // centroid (to rounding). Tilted by 5° (the face's corners 5.2 mm apart in height) the
        // lowest corner particle alone bears: the point under its centre.
        let flat = on_the_bed(0.0);
        let at = bearing_point(&flat, &bed(), L0).unwrap();
        assert!((at[0] - flat.centroid[0]).abs() < 1e-12 && at[1] == 0.0, "flat: {at:?}");
        let tilted = on_the_bed(5f64.to_radians());
        let corner =
            tilted
                .ring
                .iter()
                .map(|&k| tilted.particle_position(k as usize))
                .fold([0.0, f64::INFINITY], |a, c| if c[1] < a[1] { c } else { a });
        let at = bearing_point(&tilted, &bed(), L0).unwrap();
        assert!((at[0] - corner[0]).abs() < 1e-12 && at[1] == 0.0, "tilted: {at:?}, corner {corner:?}");
        // Tilted by less than the flatness tolerance (corners 0.5 FLAT l0 apart), the point lies
        // between the face's middle and the lower corner.
        let slight = on_the_bed((0.5 * FLAT * L0 / 0.055).asin());
        let at = bearing_point(&slight, &bed(), L0).unwrap();
        assert!(at[0] < slight.centroid[0] - 1e-3 && at[0] > corner[0] - 0.03, "slightly tilted: {at:?}");
    }

    #[test]
    fn the_walls_force_on_a_block_on_a_corner_turns_it_about_that_corner() {
        // The walls push a block tilted 5° up by W, spread so that they give no torque about its
        // centroid; at the corner it bears on they give (x_c - x_g) W, which turns it flat.
        let b = on_the_bed(5f64.to_radians());
        let w = 26.8;
        let reaction = Reaction { force: [0.0, w], torque: 0.0 };
        let at = bearing_point(&b, &bed(), L0).unwrap();
        let torque = reaction.at_the_bearing_point(&b, 0.001, &bed(), L0);
        assert!((torque - (0.001 + (at[0] - b.centroid[0]) * w)).abs() < 1e-12, "{torque}");
        assert!(torque < 0.0, "a block tilted anticlockwise onto its left corner turns back: {torque}");
        // Pulled down (suction), the walls' force stays spread as it acts.
        let suction = Reaction { force: [0.0, -w], torque: 0.002 };
        assert_eq!(suction.at_the_bearing_point(&b, 0.001, &bed(), L0), 0.001);
    }
}
