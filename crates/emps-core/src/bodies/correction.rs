//! The rigid-body correction after the fluid step (`docs/model.md` eqs. 5–8, the
//! passively-moving-solid method of Koshizuka, Nobe & Oka 1998, [koshizuka1998]): the body's
//! particles went through the fluid step with the fluid; their momentum change becomes the force
//! F and torque N on the body, the body moves, and its particles are put back on the rigid motion.

use crate::bodies::body::{Body, Motion};
use crate::bodies::contact::{contact_forces, Contacts, WET_SPACINGS};
use crate::bodies::motion::{Environment, FluidLoad};
use crate::config::ContactModel;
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

/// Rigid-body correction after the fluid step (`docs/model.md` eqs. 5–8): per body, the force
/// `F = Σ m_i (v̂_i - v_i^k) / Δt` and torque `N = Σ (r_i^k - r_g^k) × m_i (v̂_i - v_i^k) / Δt`
/// from its particles' momentum change, the friction and the integration of the body, then the
/// particles put back on the rigid motion. With the DEM contacts, the contact forces of
/// [`crate::bodies::contact`] (from the poses of before the step) replace the bed friction. Sums run
/// in the particles' (deterministic) order.
pub fn rigid_body_correction(p: &mut Particles, grid: &CellGrid, bodies: &mut [Body], contacts: &mut Contacts, env: &Environment) {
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
                None => body.integrate(FluidLoad { force, torque, contact }, env),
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
