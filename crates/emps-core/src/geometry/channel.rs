//! The open channel of `docs/model.md` section 3: an inclined bed in true coordinates, an inflow at a
//! prescribed discharge upstream, and a free overfall with a particle sink downstream.
//! The inflow and the outflow are in [`crate::boundary`].

use serde::{Deserialize, Serialize};

use crate::config::{BlockConfig, ChannelConfig, ChannelWater, WallPressureModel};
use crate::geometry::lattice::{in_block, wall_kind, wall_layers, water_clearance};
use crate::geometry::surface::{Bed, Segment};
use crate::particles::{Kind, Particles};

/// The channel's frame and its inflow and outflow state.
#[derive(Clone, Debug)]
pub struct Channel {
    pub config: ChannelConfig,
    pub(crate) l0: f64,
    /// cos θ_b, sin θ_b of the bed angle θ_b = atan(I).
    pub(crate) cos: f64,
    pub(crate) sin: f64,
    /// Columns of the inflow zone (its length is `zone_columns × l0`).
    pub zone_columns: usize,
    /// Rows of inflow particles, round(h_in / l0).
    pub rows: usize,
    /// Inlet velocity along the bed, q_in / (rows l0), m/s.
    pub inlet_speed: f64,
    /// s of the upstream-most column of inflow particles, m.
    pub(crate) front: f64,
    /// The bed's surface in the bed frame (s, n): the profile, its first segment continued
    /// upstream past the back wall.
    surface: Vec<[f64; 2]>,
    /// Particles created by the inflow, and removed at the sink (fluid, and the particles of a
    /// block that fell past it), since the start.
    pub created: u64,
    pub removed: u64,
}

/// What of a channel changes as it runs (the rest follows from its configuration).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelState {
    pub front: f64,
    pub created: u64,
    pub removed: u64,
}

impl Channel {
    pub fn state(&self) -> ChannelState {
        ChannelState { front: self.front, created: self.created, removed: self.removed }
    }

    pub fn set_state(&mut self, s: ChannelState) {
        (self.front, self.created, self.removed) = (s.front, s.created, s.removed);
    }

    pub fn new(config: &ChannelConfig, l0: f64, re: f64) -> Self {
        let theta = config.slope.atan();
        let zone_columns = (re / l0).ceil() as usize + 1;
        let rows = ((config.inflow_depth / l0).round() as usize).max(1);
        Channel {
            config: config.clone(),
            l0,
            cos: theta.cos(),
            sin: theta.sin(),
            zone_columns,
            rows,
            inlet_speed: config.discharge / (rows as f64 * l0),
            front: Self::first_column(zone_columns, l0),
            created: 0,
            removed: 0,
            surface: Self::surface_of(config, l0, re),
        }
    }

    /// The profile (or the straight bed), with a point far upstream of the back wall on the line
    /// of its first segment.
    fn surface_of(config: &ChannelConfig, l0: f64, re: f64) -> Vec<[f64; 2]> {
        let profile = if config.profile.is_empty() { vec![[0.0, 0.0], [config.length, 0.0]] } else { config.profile.clone() };
        let far = -(((re / l0).ceil() + 1.0) + 2.0 * wall_layers(l0, re) as f64 + 4.0) * l0;
        let (a, b) = (profile[0], profile[1]);
        let up = if b[0] > a[0] { [far, a[1] + (far - a[0]) * (b[1] - a[1]) / (b[0] - a[0])] } else { [far, a[1]] };
        std::iter::once(up).chain(profile).collect()
    }

    /// n of the bed's surface at s on its first, upstream segment (s ≤ 0), m.
    fn surface_height_at(&self, s: f64) -> f64 {
        let (a, b) = (self.surface[0], self.surface[1]);
        a[1] + (s - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
    }

    /// Lowest n of the bed's surface, m (0 for a straight bed).
    fn lowest(&self) -> f64 {
        self.surface.iter().fold(0.0_f64, |m, q| m.min(q[1]))
    }

    /// Whether the bed-frame point (s, n) lies in the bed: under its surface and upstream of its
    /// end (even–odd test on the polygon closed far below).
    fn in_bed(&self, s: f64, n: f64) -> bool {
        let (first, last) = (self.surface[0], self.surface[self.surface.len() - 1]);
        let bottom = self.lowest() - 1e3;
        let closing = [last, [last[0], bottom], [first[0], bottom], first];
        self.surface
            .windows(2)
            .chain(closing.windows(2))
            .filter(|w| {
                let (a, b) = (w[0], w[1]);
                (a[1] > n) != (b[1] > n) && s < a[0] + (n - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            })
            .count()
            % 2
            == 1
    }

    /// Layer of the bed's wall (0) and dummy (1, 2, ...) particles a lattice site in the bed
    /// belongs to, by its distance to the bed's surface (so that a corner of the bed, convex or
    /// concave, has every site within reach of the water); -1 for a site not in the bed.
    fn bed_layer(&self, s: f64, n: f64) -> i64 {
        let distance = self.distance_to_surface(s, n);
        if distance > 1e-9 * self.l0 && !self.in_bed(s, n) {
            return -1;
        }
        (distance / self.l0).floor() as i64
    }

    /// Whether a water particle may be at (s, n): above the bed's surface (a point on it, as a
    /// lattice site on a 1:1 slope is, belongs to the bed).
    fn above_bed(&self, s: f64, n: f64) -> bool {
        self.bed_layer(s, n) < 0
    }

    /// Distance from the bed-frame point (s, n) to the bed's surface, m.
    fn distance_to_surface(&self, s: f64, n: f64) -> f64 {
        self.surface.windows(2).fold(f64::INFINITY, |d, w| {
            let (a, b) = (w[0], w[1]);
            let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [s - a[0], n - a[1]]);
            let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
            d.min((ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1]))
        })
    }

    /// s of the upstream-most column of a fresh zone.
    pub(crate) fn first_column(zone_columns: usize, l0: f64) -> f64 {
        -(zone_columns as f64) * l0 + 0.5 * l0
    }

    /// The bed, for the friction law.
    pub fn bed(&self) -> Bed {
        Bed { tangent: [self.cos, -self.sin], normal: [self.sin, self.cos] }
    }

    /// The back wall (top to bottom) and the bed (from the back wall to the overfall), as the
    /// blocks' contacts see them.
    pub fn surfaces(&self) -> Vec<Segment> {
        let back = -(self.zone_columns as f64) * self.l0;
        let top = self.config.back_wall_height.max((self.rows as f64) * self.l0);
        let bed_at_back = self.surface_height_at(back);
        let mut segments = vec![Segment { a: self.to_world(back, top), b: self.to_world(back, bed_at_back) }];
        let mut from = [back, bed_at_back];
        for &q in self.surface.iter().filter(|q| q[0] > back) {
            segments.push(Segment { a: self.to_world(from[0], from[1]), b: self.to_world(q[0], q[1]) });
            from = q;
        }
        segments
    }

    /// True coordinates of bed-frame point (s, n), m.
    pub fn to_world(&self, s: f64, n: f64) -> [f64; 2] {
        [s * self.cos + n * self.sin, -s * self.sin + n * self.cos]
    }

    /// Distance along the bed of a true-coordinate point, m.
    pub fn along(&self, x: f64, y: f64) -> f64 {
        x * self.cos - y * self.sin
    }

    /// True y below which particles past the end of the bed are removed: `sink_depth` under
    /// the end of the bed, m.
    pub fn sink_level(&self) -> f64 {
        let end = self.surface[self.surface.len() - 1];
        self.to_world(end[0], end[1])[1] - self.config.sink_depth
    }

    /// Whether a point has fallen over the end of the bed into the sink: downstream of the end's
    /// true x and below the sink level. Water upstream of the end stays, however low: a pool
    /// behind a sill at the end of the profile lies below the sink level.
    pub fn has_fallen(&self, x: f64, y: f64) -> bool {
        y < self.sink_level() && x > self.end_x()
    }

    /// True x of the end of the bed (of its surface's last point), m: the sink lies downstream.
    pub fn end_x(&self) -> f64 {
        let end = self.surface[self.surface.len() - 1];
        self.to_world(end[0], end[1])[0]
    }

    /// Bounding box of everything the flow can reach before the sink, m: upstream, the back
    /// wall from its foot to its top (on a sloped bed the top leans downstream of the foot).
    pub fn domain(&self, re: f64) -> ([f64; 2], [f64; 2]) {
        let back = -((self.zone_columns + 4) as f64) * self.l0;
        let (foot, top) = (self.to_world(back, 0.0), self.to_world(back, self.config.back_wall_height));
        let last = self.surface[self.surface.len() - 1];
        let end = self.to_world(self.config.length, 0.0)[0].max(self.to_world(last[0], last[1])[0]);
        let layers = wall_layers(self.l0, re) as f64 * self.l0;
        let floor = self.surface.iter().fold(self.sink_level(), |y, q| y.min(self.to_world(q[0], q[1] - layers)[1]));
        ([foot[0].min(top[0]) - re, floor - 2.0 * re], [end + 2.0 * self.config.sink_depth + re, top[1] + re])
    }

    /// The bed (wall and dummy layers under it, by the wall condition: [`wall_kind`]; from the
    /// back wall to the end), the wall behind
    /// the inflow zone, and the lid over the zone (a plate of the same layers, wall particles on
    /// both faces, from the back wall to the inlet section, so that the water ponded upstream
    /// cannot fall into the zone: the inflow enters as through a submerged sluice opening), on
    /// the bed-frame lattice, layered as in a tank's corner.
    pub fn add_walls(&self, p: &mut Particles, re: f64, model: WallPressureModel) {
        let layers = wall_layers(self.l0, re);
        let zone = self.zone_columns as i64;
        let rows = self.rows as i64;
        let end = (self.config.length / self.l0).round() as i64;
        let top = ((self.config.back_wall_height / self.l0).round() as i64).max(rows + layers);
        let deepest = (self.lowest() / self.l0).floor() as i64 - layers;
        for j in deepest..top {
            for i in -zone - layers..end {
                let behind = if i < -zone { -zone - 1 - i } else { -1 };
                let lid = if i < 0 && (rows..rows + layers).contains(&j) { (j - rows).min(rows + layers - 1 - j) } else { -1 };
                let bed = self.bed_layer((i as f64 + 0.5) * self.l0, (j as f64 + 0.5) * self.l0);
                let layer = match behind.max(bed) {
                    -1 => lid,
                    wall => wall,
                };
                if layer < 0 || layer >= layers {
                    continue;
                }
                let r = self.to_world((i as f64 + 0.5) * self.l0, (j as f64 + 0.5) * self.l0);
                p.push(r[0], r[1], wall_kind(layer, model));
            }
        }
    }

    /// Fluid particles at the bed-frame lattice points (s, n) = ((i + ½) l0, (j + ½) l0) over the
    /// bed (0 < s < length) that lie in any of the channel's water blocks and in none of
    /// `blocks` (given in true coordinates), each with the velocity of the first water block it
    /// lies in.
    pub fn add_water(&self, p: &mut Particles, blocks: &[BlockConfig]) {
        let end = (self.config.length / self.l0).round() as i64;
        let top = self.config.water.iter().fold(0.0_f64, |h, w| h.max(w.y[1]));
        let rows = (top / self.l0).ceil() as i64;
        let deepest = (self.lowest() / self.l0).floor() as i64;
        let inside = |w: &ChannelWater, s: f64, n: f64| {
            let below_top = if w.level_surface { self.to_world(s, n)[1] < self.to_world(w.x[1], w.y[1])[1] } else { n < w.y[1] };
            s > w.x[0] && s < w.x[1] && n > w.y[0] && below_top
        };
        for j in deepest..rows {
            for i in 0..end {
                let (s, n) = ((i as f64 + 0.5) * self.l0, (j as f64 + 0.5) * self.l0);
                let Some(w) = self.config.water.iter().find(|w| inside(w, s, n)).filter(|_| self.above_bed(s, n)) else {
                    continue;
                };
                let r = self.to_world(s, n);
                if !blocks.iter().any(|b| in_block(b, r[0], r[1], water_clearance(self.l0))) {
                    p.push(r[0], r[1], Kind::Fluid);
                    let [vx, vy] = self.to_world(w.velocity[0], w.velocity[1]);
                    let k = p.len() - 1;
                    (p.vx[k], p.vy[k]) = (vx, vy);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel() -> Channel {
        let cfg = ChannelConfig {
            length: 0.5,
            slope: 0.01,
            discharge: 0.02,
            inflow_depth: 0.04,
            back_wall_height: 0.1,
            sink_depth: 0.1,
            water: vec![],
            profile: vec![],
        };
        Channel::new(&cfg, 0.005, 0.0105)
    }

    /// A bed of slope 0.4, 0.6 m long, ending in a sill 0.22 m high (the pool behind it reaches
    /// some 0.2 m below the sill's crest), behind a back wall 0.25 m high.
    fn sill() -> Channel {
        let cfg = ChannelConfig {
            length: 0.6,
            slope: 0.4,
            discharge: 1e-5,
            inflow_depth: 0.005,
            back_wall_height: 0.25,
            sink_depth: 0.1,
            water: vec![],
            profile: vec![[0.0, 0.0], [0.55, 0.0], [0.55, 0.22], [0.6, 0.22]],
        };
        Channel::new(&cfg, 0.005, 0.0155)
    }

    #[test]
    fn water_in_a_pool_behind_a_sill_stays_and_water_over_the_end_falls_into_the_sink() {
        let c = sill();
        let pool = c.to_world(0.5, 0.01);
        let crest = c.to_world(0.6, 0.22);
        assert!(pool[1] < c.sink_level(), "the pool is below the sink level: the case tests nothing");
        assert!(!c.has_fallen(pool[0], pool[1]));
        assert!(c.has_fallen(crest[0] + 0.01, c.sink_level() - 0.01));
        assert!(!c.has_fallen(crest[0] + 0.01, c.sink_level() + 0.01));
    }

    #[test]
    fn the_domain_holds_the_back_wall_from_its_foot_to_its_top_and_the_sill() {
        // On a slope the back wall's top leans downstream of its foot: water against the foot
        // was outside a domain taken from the top (0.093 m downstream here) and was removed.
        let c = sill();
        let (lo, hi) = c.domain(0.0155);
        let back = -((c.zone_columns + 4) as f64) * c.l0;
        for (s, n) in [(back, 0.0), (back, 0.25), (0.0, 0.0), (0.55, 0.0), (0.6, 0.22)] {
            let r = c.to_world(s, n);
            assert!(r[0] > lo[0] && r[0] < hi[0] && r[1] > lo[1] && r[1] < hi[1], "({s}, {n}) at {r:?} outside {lo:?}–{hi:?}");
        }
    }

    #[test]
    fn inlet_speed_gives_the_discharge_exactly() {
        let c = channel();
        assert_eq!(c.rows, 8);
        assert!((c.inlet_speed * c.rows as f64 * 0.005 - 0.02).abs() < 1e-15);
        assert!(c.zone_columns as f64 * 0.005 >= 0.0105);
    }

    #[test]
    fn frame_transform_round_trips_and_the_bed_descends() {
        let c = channel();
        let r = c.to_world(0.3, 0.02);
        assert!((c.along(r[0], r[1]) - 0.3).abs() < 1e-15);
        assert!(c.to_world(1.0, 0.0)[1] < 0.0);
        let bed = c.bed();
        assert!((bed.tangent[0] * bed.normal[0] + bed.tangent[1] * bed.normal[1]).abs() < 1e-15);
    }

    #[test]
    fn the_zone_creates_columns_on_the_lattice_spacing_at_the_prescribed_rate() {
        let mut c = channel();
        let mut p = Particles::default();
        c.add_inflow_zone(&mut p);
        let dt = 2e-4;
        let steps = 5000;
        for _ in 0..steps {
            for i in 0..p.len() {
                p.x[i] += dt * p.vx[i];
                p.y[i] += dt * p.vy[i];
            }
            c.inflow(&mut p, dt);
        }
        // Created particles per second = q_in / l0², within one column over the run.
        let expected = 0.02 / (0.005 * 0.005) * steps as f64 * dt;
        assert!((c.created as f64 - expected).abs() <= c.rows as f64, "{} vs {expected}", c.created);
        // The inflow particles keep the lattice spacing along the bed.
        let mut s: Vec<f64> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Inflow).map(|i| c.along(p.x[i], p.y[i])).collect();
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        for w in s.windows(2) {
            assert!((w[1] - w[0] - 0.005).abs() < 1e-9, "column gap {}", w[1] - w[0]);
        }
        assert_eq!(p.count(Kind::Fluid) as u64 + p.count(Kind::Inflow) as u64, c.created + (c.zone_columns * c.rows) as u64);
    }

    #[test]
    fn water_started_moving_flows_along_the_bed_at_its_block_speed() {
        // Two blocks, one moving at 0.3 m/s along the bed (slope 0.01), one at rest downstream:
        // each particle takes its own block's velocity, turned into true coordinates.
        let mut c = channel();
        c.config.water = vec![
            ChannelWater { x: [0.0, 0.2], y: [0.0, 0.03], level_surface: false, velocity: [0.3, 0.0] },
            ChannelWater { x: [0.2, 0.4], y: [0.0, 0.03], level_surface: false, velocity: [0.0; 2] },
        ];
        let mut p = Particles::default();
        c.add_water(&mut p, &[]);
        let (cos, sin) = (1.0 / 1.0001_f64.sqrt(), 0.01 / 1.0001_f64.sqrt());
        let (mut moving, mut still) = (0, 0);
        for k in 0..p.len() {
            let s = c.along(p.x[k], p.y[k]);
            let (ux, uy) = if s < 0.2 { (0.3 * cos, -0.3 * sin) } else { (0.0, 0.0) };
            assert!((p.vx[k] - ux).abs() < 1e-12 && (p.vy[k] - uy).abs() < 1e-12, "particle at s = {s}: ({}, {})", p.vx[k], p.vy[k]);
            if s < 0.2 {
                moving += 1;
            } else {
                still += 1;
            }
        }
        assert_eq!((moving, still), (40 * 6, 40 * 6));
    }

    #[test]
    fn a_level_pond_has_a_horizontal_top_and_none_of_it_lies_in_a_block() {
        let mut c = channel();
        c.config.water = vec![ChannelWater { x: [0.0, 0.3], y: [0.0, 0.05], level_surface: true, velocity: [0.0; 2] }];
        let block = BlockConfig {
            length: 0.03,
            height: 0.02,
            centroid: c.to_world(0.2, 0.01),
            angle: -c.config.slope.atan(),
            density: 2300.0,
            static_friction: 0.6,
            kinetic_friction: 0.5,
            release_time: 0.0,
            normal_force: crate::config::NormalForceModel::SubmergedWeight,
            slip_filter_time: 0.0,
        };
        let mut p = Particles::default();
        c.add_water(&mut p, std::slice::from_ref(&block));
        let plane = c.to_world(0.3, 0.05)[1];
        let (mut top_up, mut top_down) = (f64::MIN, f64::MIN);
        for k in 0..p.len() {
            assert!(p.y[k] < plane, "particle {k} above the level surface");
            assert!(!in_block(&block, p.x[k], p.y[k], 0.0), "particle {k} inside the block");
            let n = p.x[k] * c.sin + p.y[k] * c.cos;
            let s = c.along(p.x[k], p.y[k]);
            if s < 0.01 {
                top_up = top_up.max(n)
            }
            if s > 0.29 {
                top_down = top_down.max(n)
            }
        }
        // Depth grows downstream by the bed's drop over 0.29 m (2.9 mm, within a particle row).
        assert!((top_down - top_up - 0.29 * 0.01).abs() <= 0.005, "{top_up} {top_down}");
        // 60 columns; the block takes 6 × 4 lattice points.
        let rows_down = (top_down / 0.005 + 0.5).round() as usize;
        assert!(p.len() > 60 * (rows_down - 1) - 24 && p.len() < 60 * rows_down, "{}", p.len());
    }

    #[test]
    fn the_lid_closes_the_inflow_zone_one_spacing_above_its_top_row() {
        let c = channel();
        let mut p = Particles::default();
        c.add_walls(&mut p, 0.0105, WallPressureModel::Nearest);
        let lid_row = (c.rows as f64 + 0.5) * 0.005;
        for col in 0..c.zone_columns {
            let s = -(col as f64 + 0.5) * 0.005;
            let r = c.to_world(s, lid_row);
            let found = (0..p.len()).find(|&k| (p.x[k] - r[0]).abs() < 1e-9 && (p.y[k] - r[1]).abs() < 1e-9);
            assert_eq!(found.map(|k| p.kind[k]), Some(Kind::Wall), "no lid wall particle over column {col}");
        }
        // No two particles at one place (the lid meets the back wall).
        let mut keys: Vec<(i64, i64)> = (0..p.len()).map(|k| ((p.x[k] * 1e7).round() as i64, (p.y[k] * 1e7).round() as i64)).collect();
        keys.sort();
        let n = keys.len();
        keys.dedup();
        assert_eq!(keys.len(), n);
    }

    /// A drop structure's bed: a flat crest, a vertical drop, an apron, a 1:1 slope down and a
    /// lower bed, with water over all of it at the start.
    fn drop_structure() -> crate::config::Config {
        use crate::config::{Config, FluidConfig, GeometryConfig, NumericsConfig};
        let l0 = 0.005;
        Config {
            fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: 10.0, gravity: [0.0, -9.81] },
            numerics: NumericsConfig::paper(l0, 2e-4),
            geometry: GeometryConfig::Channel(ChannelConfig {
                length: 0.7,
                slope: 0.0,
                discharge: 0.005,
                inflow_depth: 0.02,
                back_wall_height: 0.1,
                sink_depth: 0.1,
                water: vec![ChannelWater { x: [0.0, 0.7], y: [-0.1, 0.05], level_surface: false, velocity: [0.0; 2] }],
                profile: vec![[0.0, 0.0], [0.2, 0.0], [0.2, -0.05], [0.5, -0.05], [0.55, -0.1], [0.7, -0.1]],
            }),
            blocks: Vec::new(),
            contact: Default::default(),
            perturbation: None,
        }
    }

    #[test]
    fn a_fluid_particle_at_each_corner_of_a_bed_profile_has_the_number_density_n0() {
        // No gap and no doubled particle where the bed turns: the water next to the convex and
        // concave corners of a vertical drop and of a 1:1 slope sees n within 3 % of n0 (less than
        // half the share of one diagonal neighbour, 7.4 % of n0 at re = 2.1 l0: no neighbour within
        // √2 l0 is missing), and no two particles sit at one place.
        let mut sim = crate::simulation::Simulation::new(&drop_structure()).unwrap();
        let ctx = crate::fluid::FluidContext {
            grid: &sim.grid,
            ops: &sim.ops,
            density: 1000.0,
            body_density: &[],
            coupling: crate::fluid::RigidCoupling::AllParticles,
            wall_normals: &[],
            references: &[],
            balance: None,
        };
        crate::fluid::number_density(&mut sim.particles, &ctx, &crate::boundary::wall::Nearest, &mut Vec::new());
        let p = &sim.particles;
        for corner in [[0.2, 0.0], [0.2, -0.05], [0.5, -0.05], [0.55, -0.1]] {
            let near: Vec<usize> = (0..p.len())
                .filter(|&k| p.kind[k] == Kind::Fluid && (p.x[k] - corner[0]).hypot(p.y[k] - corner[1]) < 1.6 * 0.005)
                .collect();
            assert!(!near.is_empty(), "no water at the corner {corner:?}");
            for k in near {
                let ratio = p.n[k] / sim.ops.n0;
                assert!((ratio - 1.0).abs() < 0.03, "n / n0 = {ratio} at ({}, {}) by the corner {corner:?}", p.x[k], p.y[k]);
            }
        }
        let mut keys: Vec<(i64, i64)> = (0..p.len()).map(|k| ((p.x[k] * 1e7).round() as i64, (p.y[k] * 1e7).round() as i64)).collect();
        keys.sort();
        let n = keys.len();
        keys.dedup();
        assert_eq!(keys.len(), n, "doubled particles");
    }

    #[test]
    fn a_profile_bed_has_wall_particles_along_every_segment_and_nothing_above_it() {
        let c = Channel::new(
            match &drop_structure().geometry {
                crate::config::GeometryConfig::Channel(c) => c,
                _ => unreachable!(),
            },
            0.005,
            0.0105,
        );
        let mut p = Particles::default();
        c.add_walls(&mut p, 0.0105, WallPressureModel::Nearest);
        // Walls exactly one spacing's band under the surface: at the apron, the crest, the
        // lower bed, under the vertical face and along the slope.
        for (s, n) in [(0.1, -0.0025), (0.3, -0.0525), (0.6, -0.1025), (0.1975, -0.02), (0.5225, -0.0725)] {
            let found = (0..p.len()).find(|&k| (p.x[k] - s).abs() < 3e-3 && (p.y[k] - n).abs() < 3e-3 && p.kind[k] == Kind::Wall);
            assert!(found.is_some(), "no wall particle near ({s}, {n})");
        }
        assert!((0..p.len()).all(|k| p.y[k] < 0.0 || p.x[k] < 0.0), "a wall particle above the bed");
    }
}
