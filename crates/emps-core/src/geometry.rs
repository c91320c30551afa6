//! Initial particle layouts on a square lattice of spacing l0 anchored at the tank's inner
//! corner: particle centres at `corner + (i + ½, j + ½) l0`, so that each particle stands for an
//! l0 × l0 square and a water block of width a holds a / l0 columns.

use crate::channel::Channel;
use crate::config::{Config, GeometryConfig, Rect};
use crate::contact::Segment;
use crate::rigid::{BlockConfig, Body};
use crate::particles::{Kind, Particles};

/// Number of wall + dummy layers that gives a fluid particle next to a wall a full
/// neighbourhood: the first fluid layer sits ½ l0 from the wall surface and sees re beyond it.
pub fn wall_layers(l0: f64, re: f64) -> i64 {
    (re / l0 - 1e-9).ceil() as i64
}

/// Lattice cells of the tank interior, `(nx, ny)`.
fn interior_cells(tank: &Rect, l0: f64) -> (i64, i64) {
    (((tank.x[1] - tank.x[0]) / l0).round() as i64, ((tank.y[1] - tank.y[0]) / l0).round() as i64)
}

/// The tank: wall particles in the first layer outside its interior (left, right, bottom, and
/// the corners), dummy particles in the layers behind, up to the tank's top.
pub fn add_tank(p: &mut Particles, tank: &Rect, l0: f64, re: f64) {
    let layers = wall_layers(l0, re);
    let (nx, ny) = interior_cells(tank, l0);
    for j in -layers..ny {
        for i in -layers..nx + layers {
            let outside_x = if i < 0 { -i - 1 } else { i - nx };
            let outside_y = -j - 1;
            let layer = outside_x.max(outside_y);
            if layer < 0 {
                continue;
            }
            let kind = if layer == 0 { Kind::Wall } else { Kind::Dummy };
            p.push(tank.x[0] + (i as f64 + 0.5) * l0, tank.y[0] + (j as f64 + 0.5) * l0, kind);
        }
    }
}

/// Fluid particles at the lattice points of the tank interior that lie in any of `blocks`
/// (a point covered by two blocks gets one particle).
pub fn add_water(p: &mut Particles, tank: &Rect, blocks: &[Rect], l0: f64) {
    let (nx, ny) = interior_cells(tank, l0);
    let inside = |b: &Rect, x: f64, y: f64| x > b.x[0] && x < b.x[1] && y > b.y[0] && y < b.y[1];
    for j in 0..ny {
        for i in 0..nx {
            let x = tank.x[0] + (i as f64 + 0.5) * l0;
            let y = tank.y[0] + (j as f64 + 0.5) * l0;
            if blocks.iter().any(|b| inside(b, x, y)) {
                p.push(x, y, Kind::Fluid);
            }
        }
    }
}

/// How far outside a block's rectangle the water is left out at the start, m: just under half a
/// spacing, so that a block on the water's lattice (its sides on the lattice lines) loses only
/// the sites it covers, and one off it by up to half a spacing has no water particle closer to
/// its particles than a spacing.
pub fn water_clearance(l0: f64) -> f64 {
    (0.5 - 1e-6) * l0
}

/// Whether a point lies inside a (possibly rotated) block grown by `margin` on every side.
pub fn in_block(b: &BlockConfig, x: f64, y: f64, margin: f64) -> bool {
    let (s, c) = b.angle.sin_cos();
    let (dx, dy) = (x - b.centroid[0], y - b.centroid[1]);
    let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
    u.abs() < 0.5 * b.length + margin && v.abs() < 0.5 * b.height + margin
}

/// All particles of a configuration and its bodies: the walls, the water (less what the
/// blocks occupy), then the blocks' rigid particles (body by body, ids consecutive within a
/// body), and for a channel its inflow zone. In a channel, block centroids and angles, and the
/// water blocks, are given in the bed frame (s from the inlet section, n from the bed; angle
/// from the bed).
pub fn build(config: &Config) -> (Particles, Vec<Body>, Option<Channel>) {
    let (l0, re) = (config.numerics.particle_spacing, config.numerics.influence_radius);
    let mut p = Particles::default();
    let (channel, blocks) = match &config.geometry {
        GeometryConfig::Tank(tank) => {
            add_tank(&mut p, &tank.walls, l0, re);
            let mut water = Particles::default();
            add_water(&mut water, &tank.walls, &tank.water, l0);
            for k in 0..water.len() {
                if !config.blocks.iter().any(|b| in_block(b, water.x[k], water.y[k], water_clearance(l0))) {
                    p.push(water.x[k], water.y[k], Kind::Fluid);
                }
            }
            (None, config.blocks.clone())
        }
        GeometryConfig::Channel(c) => {
            let channel = Channel::new(c, l0, re);
            channel.add_walls(&mut p, re);
            let theta = c.slope.atan();
            let blocks = config
                .blocks
                .iter()
                .map(|b| BlockConfig {
                    centroid: channel.to_world(b.centroid[0], b.centroid[1]),
                    angle: b.angle - theta,
                    ..b.clone()
                })
                .collect::<Vec<_>>();
            channel.add_water(&mut p, &blocks);
            (Some(channel), blocks)
        }
    };
    let mut bodies = Vec::with_capacity(blocks.len());
    for (index, block) in blocks.iter().enumerate() {
        let body = Body::from_block(block, l0, p.next_id);
        for k in 0..body.offsets.len() {
            let r = body.particle_position(k);
            p.push_in_body(r[0], r[1], Kind::Rigid, index as u32);
        }
        bodies.push(body);
    }
    if let Some(channel) = &channel {
        channel.add_inflow_zone(&mut p);
    }
    (p, bodies, channel)
}

/// The surfaces of the walls the blocks touch (the wall particles' inner faces), as segments
/// with the water on their left: a tank's left wall, bottom and right wall; a channel's back
/// wall and bed.
pub fn surfaces(config: &Config, channel: Option<&Channel>) -> Vec<Segment> {
    match (&config.geometry, channel) {
        (_, Some(c)) => c.surfaces(),
        (GeometryConfig::Tank(t), None) => {
            let (x, y) = (t.walls.x, t.walls.y);
            vec![
                Segment { a: [x[0], y[1]], b: [x[0], y[0]] },
                Segment { a: [x[0], y[0]], b: [x[1], y[0]] },
                Segment { a: [x[1], y[0]], b: [x[1], y[1]] },
            ]
        }
        (GeometryConfig::Channel(_), None) => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_layers_for_re_of_2_1_l0() {
        assert_eq!(wall_layers(1.0, 2.1), 3);
        assert_eq!(wall_layers(1.0, 3.0), 3);
        assert_eq!(wall_layers(0.005, 0.0105), 3);
    }

    #[test]
    fn tank_has_one_wall_layer_and_dummies_behind_it() {
        let tank = Rect { x: [0.0, 10.0], y: [0.0, 5.0] };
        let mut p = Particles::default();
        add_tank(&mut p, &tank, 1.0, 2.1);
        // Wall layer: bottom row of 10 + 2 corners, and 5 on each side.
        assert_eq!(p.count(Kind::Wall), 12 + 10);
        // Three layers in all: (10 + 6) × 3 at the bottom plus 5 × 3 on each side.
        assert_eq!(p.len(), 16 * 3 + 2 * 15);
        for k in 0..p.len() {
            let inside = p.x[k] > 0.0 && p.x[k] < 10.0 && p.y[k] > 0.0;
            assert!(!inside, "particle {k} inside the tank");
        }
    }
}
