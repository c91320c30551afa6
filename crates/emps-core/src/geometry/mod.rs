//! Initial particle layouts on a square lattice of spacing l0 anchored at the tank's inner
//! corner (or, in a channel, at the inlet section on the bed): particle centres at
//! `corner + (i + ½, j + ½) l0`, so that each particle stands for an l0 × l0 square and a water
//! block of width a holds a / l0 columns.

pub mod channel;
pub mod lattice;
pub mod perturbation;
pub mod surface;
pub mod tank;

use crate::config::{BlockConfig, Config, GeometryConfig};
use crate::particles::{Kind, Particles};
use channel::Channel;
use lattice::{in_block, water_clearance};
use surface::Segment;

/// The walls and the water of a case, with its blocks in true coordinates (their particles are
/// placed by [`crate::bodies::place`]).
pub struct Layout {
    /// The wall and dummy particles, then the water (less what the blocks occupy).
    pub particles: Particles,
    /// The blocks, centroids and angles in true coordinates.
    pub blocks: Vec<BlockConfig>,
    /// The channel's frame, for a channel geometry.
    pub channel: Option<Channel>,
    /// The surfaces of the walls the blocks touch, with the water on their left: a tank's left
    /// wall, bottom and right wall; a channel's back wall and bed.
    pub surfaces: Vec<Segment>,
}

/// The walls and the water of `config`. In a channel, block centroids and angles, and the water
/// blocks, are given in the bed frame (s from the inlet section, n from the bed; angle from the
/// bed).
pub fn lay_out(config: &Config) -> Layout {
    let (l0, re) = (config.numerics.particle_spacing, config.numerics.influence_radius);
    let mut p = Particles::default();
    match &config.geometry {
        GeometryConfig::Tank(t) => {
            tank::add_tank(&mut p, &t.walls, l0, re, config.numerics.wall_pressure);
            let mut water = Particles::default();
            tank::add_water(&mut water, &t.walls, &t.water, l0);
            for k in 0..water.len() {
                if !config.blocks.iter().any(|b| in_block(b, water.x[k], water.y[k], water_clearance(l0))) {
                    p.push(water.x[k], water.y[k], Kind::Fluid);
                }
            }
            Layout { particles: p, blocks: config.blocks.clone(), channel: None, surfaces: tank::surfaces(&t.walls) }
        }
        GeometryConfig::Channel(c) => {
            let channel = Channel::new(c, l0, re);
            channel.add_walls(&mut p, re, config.numerics.wall_pressure);
            let theta = c.slope.atan();
            let blocks = config
                .blocks
                .iter()
                .map(|b| BlockConfig { centroid: channel.to_world(b.centroid[0], b.centroid[1]), angle: b.angle - theta, ..b.clone() })
                .collect::<Vec<_>>();
            channel.add_water(&mut p, &blocks);
            let surfaces = channel.surfaces();
            Layout { particles: p, blocks, channel: Some(channel), surfaces }
        }
    }
}
