//! A simulation that advances by steps; its arrays are readable between steps.

use std::time::Instant;

use crate::bodies::contact::Contacts;
use crate::bodies::correction::{remove_fallen_bodies, rigid_body_correction};
use crate::bodies::motion::Environment;
use crate::bodies::{self, Body};
use crate::boundary::{absorber::absorb, wall};
use crate::config::{
    Config, ConfigError, ContactModel, GeometryConfig, GradientModel, InitialStateModel, NormalForceModel, RigidGradientModel,
    RigidPressureModel, ShiftingModel, WallForceModel, WallPressureModel,
};
use crate::fluid::{
    collision, correct, damp_water, equation_of_state, hydrostatic_offsets, hydrostatic_references, number_density, particle_shifting,
    pressure_gradient, surface_extent, surrounding_water_pressure, tentative_velocities_and_positions, viscosity_and_gravity,
    wall_pressure, wall_reaction, wetted_areas, Accelerations, Balance, FluidContext, RigidCoupling, Settling,
};
use crate::geometry::{self, channel::Channel, surface::Bed};
use crate::health::{self, BlowUp, Domain};
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::Particles;

/// Wall-clock seconds spent in each stage since the simulation was built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeconds {
    pub neighbors: f64,
    pub viscosity: f64,
    pub number_density: f64,
    pub pressure: f64,
    pub correction: f64,
    pub rigid: f64,
    pub boundaries: f64,
}

/// Adds the time since the previous lap to a stage's counter.
struct Lap(Instant);

impl Lap {
    fn to(&mut self, counter: &mut f64) {
        let now = Instant::now();
        *counter += (now - self.0).as_secs_f64();
        self.0 = now;
    }
}

pub struct Simulation {
    config: Config,
    pub particles: Particles,
    pub ops: Operators,
    pub bodies: Vec<Body>,
    pub(crate) body_density: Vec<f64>,
    /// The channel's inflow and outflow, for a channel geometry.
    pub channel: Option<Channel>,
    /// The bed the friction acts along.
    pub bed: Bed,
    /// The contact model, the bed and wall surfaces the blocks touch, the contacts' springs.
    pub contacts: Contacts,
    pub(crate) grid: CellGrid,
    /// Where the water may be (blow-up detection).
    domain: Domain,
    acc: Accelerations,
    /// The particle each wall particle takes its pressure from (see [`crate::boundary::wall`]).
    wall_sources: Vec<u32>,
    /// Each particle's mean hydrostatic offset ā of the well-balanced gradient (`docs/model.md` eq. 13e).
    mean_offsets: Vec<f64>,
    /// The wall particles' surface normals, by id, when walls push blocks along them.
    wall_normals: Vec<[f64; 2]>,
    /// The walls' share of each rigid particle's pressure-gradient acceleration, m/s² (the
    /// paper's contacts: the bed's reaction, `fluid::wall_reaction`).
    wall_push: Vec<[f64; 2]>,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) max_speed: f64,
    /// The settling still to go before t = 0 (eq. 11d–e), if any: a channel's inflow and outflow wait.
    settling: Option<SettlePlan>,
    stage_seconds: StageSeconds,
}

/// The most steps the water's settling before t = 0 may take. It lasts 20 H / (π c Δt) steps
/// (eq. 11d), 64 H / l0 at an acoustic Courant number c Δt / l0 of 0.1: under 1e6 for water up
/// to 15,000 spacings deep. Ten times that means a sound speed far too low for the time step
/// (one of 1e-9 m/s would settle for some 1e12 steps).
pub const MAX_SETTLING_STEPS: u64 = 10_000_000;

/// The settling of the water before t = 0 (`docs/model.md` eqs. 11d–e): its stages, and the
/// steps of them done.
#[derive(Clone, Debug)]
struct SettlePlan {
    stages: Vec<Settling>,
    done: u64,
}

impl SettlePlan {
    fn total(&self) -> u64 {
        self.stages.iter().map(|s| s.steps).sum()
    }

    /// The stage of step `k` of the plan.
    fn stage(&self, k: u64) -> Settling {
        let mut start = 0;
        for s in &self.stages {
            if k < start + s.steps {
                return *s;
            }
            start += s.steps;
        }
        *self.stages.last().expect("a plan has a stage")
    }
}

impl Simulation {
    /// Builds the particles of `config` at rest, the water settled first where the case asks
    /// ([`Simulation::unsettled`], then [`Simulation::settle`] to the end).
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        let mut sim = Self::unsettled(config)?;
        sim.settle(u64::MAX)?;
        Ok(sim)
    }

    /// Builds the particles of `config` at rest, with the settling the case asks for (eq. 11d–e)
    /// still to go: [`Simulation::settle`] runs it, [`Simulation::settling_steps`] says how far
    /// it is. A channel's water is that of its `[[geometry.water]]` blocks, settled as deep as
    /// the deepest of them; its inflow zone is held where it was laid out until t = 0. With
    /// `initial_state = "level"` the surface is then levelled (eq. 11e): the steps go on with
    /// the damping of the slowest gravity wave of the water as it lies.
    pub fn unsettled(config: &Config) -> Result<Self, ConfigError> {
        let mut sim = Self::laid_out(config)?;
        if config.numerics.initial_state == InitialStateModel::Lattice {
            return Ok(sim);
        }
        let depth = match &config.geometry {
            GeometryConfig::Tank(t) => t.water.iter().map(|w| w.y[1]).fold(t.walls.y[0], f64::max).min(t.walls.y[1]) - t.walls.y[0],
            GeometryConfig::Channel(c) => c.water.iter().map(|w| w.y[1] - w.y[0]).fold(0.0, f64::max),
        };
        let (dt, l0) = (config.numerics.time_step, config.numerics.particle_spacing);
        let mut stages = vec![Settling::for_depth(depth.max(l0), config.fluid.sound_speed, dt)];
        if config.numerics.initial_state == InitialStateModel::Level {
            let g = config.fluid.gravity;
            let (extent, mean_depth) = surface_extent(&sim.particles, g, l0);
            stages.push(Settling::for_surface(extent, mean_depth, g[0].hypot(g[1]), dt));
        }
        let plan = SettlePlan { stages, done: 0 };
        if plan.total() > MAX_SETTLING_STEPS {
            return Err(ConfigError {
                key: "fluid.sound_speed",
                message: format!(
                    "is too low for the time step to settle the water before t = 0 (docs/model.md eq. 11d): the settling would take \
                     {:.2e} steps, more than {MAX_SETTLING_STEPS:.0e} (c Δt / l0 = {:.2e}; it lasts 20 H / (π c Δt) steps)",
                    plan.total() as f64,
                    config.acoustic_courant()
                ),
            });
        }
        if let Some(c) = &sim.channel {
            c.set_zone_moving(&mut sim.particles, false);
        }
        sim.settling = Some(plan);
        Ok(sim)
    }

    /// The particles of `config` on their lattice, at rest and at P = 0.
    pub(crate) fn laid_out(config: &Config) -> Result<Self, ConfigError> {
        config.check()?;
        let geometry::Layout { mut particles, blocks, channel, surfaces } = geometry::lay_out(config);
        let bodies = bodies::place(&mut particles, &blocks, config.numerics.particle_spacing);
        if let Some(c) = &channel {
            c.add_inflow_zone(&mut particles);
        }
        if let Some(p) = &config.perturbation {
            geometry::perturbation::perturb_water(&mut particles, p);
        }
        let mut sim = Self::from_particles(config, particles, bodies)?;
        sim.contacts.segments = surfaces;
        if config.contact.wall_force == WallForceModel::Normal {
            sim.wall_normals = wall::wall_normals(&sim.particles, &sim.contacts.segments);
        }
        if let Some(c) = &channel {
            sim.bed = c.bed();
            let (lo, hi) = c.domain(config.numerics.influence_radius);
            sim.grid = CellGrid::new(lo, hi, config.numerics.influence_radius);
            sim.domain = Domain { lo, hi, outflow_past: Some(c.end_x()) };
            sim.grid.sort(&mut sim.particles);
        }
        sim.channel = channel;
        Ok(sim)
    }

    /// A simulation of the given particles and bodies (their geometry need not come from
    /// `config`; the rigid particles of body b have `body == b` and ids from its `first_id`).
    /// Its domain, for the blow-up checks, is the whole plane, as a tank's is: water may splash
    /// over a tank's walls and fall outside them (a channel's domain is its box).
    pub fn from_particles(config: &Config, mut particles: Particles, bodies: Vec<Body>) -> Result<Self, ConfigError> {
        config.check()?;
        particles.shrink_to_fit();
        if particles.is_empty() {
            return Err(ConfigError { key: "geometry", message: "has no particles".into() });
        }
        let n = &config.numerics;
        let ops = Operators::with_weight(n.particle_spacing, n.influence_radius, n.weight);
        let (lo, hi) = Self::box_for(&particles, n.influence_radius);
        let sites = (hi[0] - lo[0]) * (hi[1] - lo[1]) / (n.particle_spacing * n.particle_spacing);
        if sites.is_nan() || sites > 2.0 * crate::config::MAX_SITES {
            return Err(ConfigError {
                key: "geometry",
                message: "its particles span more than 1e8 particle sites (a block or water far away?)".into(),
            });
        }
        let grid = CellGrid::new(lo, hi, n.influence_radius);
        let mut acc = Accelerations::default();
        acc.resize(particles.len());
        let mut sim = Simulation {
            config: config.clone(),
            particles,
            ops,
            body_density: bodies.iter().map(|b| b.density).collect(),
            bodies,
            channel: None,
            bed: Bed::HORIZONTAL,
            contacts: Contacts { config: config.contact, ..Contacts::default() },
            grid,
            domain: Domain::EVERYWHERE,
            acc,
            wall_sources: Vec::new(),
            mean_offsets: Vec::new(),
            wall_normals: Vec::new(),
            wall_push: Vec::new(),
            time: 0.0,
            steps: 0,
            max_speed: 0.0,
            settling: None,
            stage_seconds: StageSeconds::default(),
        };
        sim.grid.sort(&mut sim.particles);
        Ok(sim)
    }

    /// The settling's steps done and its steps in all (both 0 when there is none, or it is over).
    pub fn settling_steps(&self) -> (u64, u64) {
        self.settling.as_ref().map_or((0, 0), |s| (s.done, s.total()))
    }

    /// Lets the water settle under its own weight before t = 0 (`docs/model.md` eq. 11d) by up
    /// to `n` more steps of its settling: the E-MPS steps with the water's velocities damped by
    /// [`Settling`], at negative times, so that the blocks are held, a channel's inflow creates
    /// nothing and its sink takes nothing. After the last step the water is stopped, a
    /// channel's inflow zone set moving and the clock set to 0.
    pub fn settle(&mut self, n: u64) -> Result<(), ConfigError> {
        let Some((done, total)) = self.settling.as_ref().map(|s| (s.done, s.total())) else { return Ok(()) };
        let (end, dt) = (done.saturating_add(n).min(total), self.config.numerics.time_step);
        for k in done..end {
            let factor = self.settling.as_ref().map_or(0.0, |s| s.stage(k).factor);
            self.time = -((total - k) as f64) * dt;
            self.step();
            damp_water(&mut self.particles, factor);
        }
        if let Some(blow_up) = self.check() {
            return Err(ConfigError { key: "numerics.initial_state", message: format!("the water blew up while settling: {blow_up}") });
        }
        if end < total {
            self.settling.as_mut().expect("settling").done = end;
            return Ok(());
        }
        damp_water(&mut self.particles, 0.0);
        if let Some(c) = &self.channel {
            c.set_zone_moving(&mut self.particles, true);
        }
        (self.time, self.steps, self.max_speed, self.settling) = (0.0, 0, 0.0, None);
        Ok(())
    }

    /// The box of the grid: the particles' bounding box, with room above for splashes as high
    /// again (particles that leave it are still found, in its border cells).
    fn box_for(p: &Particles, re: f64) -> ([f64; 2], [f64; 2]) {
        let fold = |v: &[f64]| v.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (x0, x1) = fold(&p.x);
        let (y0, y1) = fold(&p.y);
        let margin = 2.0 * re;
        ([x0 - margin, y0 - margin], [x1 + margin, y1 + (y1 - y0) + margin])
    }

    /// One E-MPS step (`docs/model.md` section 1): the explicit prediction by viscosity and
    /// gravity, the number density and the pressure at the tentative positions, the correction by
    /// the pressure gradient, the collisions, the rigid-body correction, and the channel's
    /// outflow and inflow.
    pub fn step(&mut self) {
        let (f, n) = (&self.config.fluid, &self.config.numerics);
        let dt = n.time_step;
        let p = &mut self.particles;
        let t = &mut self.stage_seconds;
        let mut lap = Lap(Instant::now());

        self.acc.resize(p.len());
        self.grid.update(p);
        lap.to(&mut t.neighbors);

        let coupling = match self.contacts.config.model {
            ContactModel::Paper => RigidCoupling::AllParticles,
            ContactModel::Dem => RigidCoupling::NoOtherSolid,
        };
        let (ops, body_density, density, wall_normals) = (&self.ops, &self.body_density[..], f.density, &self.wall_normals[..]);
        let ctx = FluidContext { grid: &self.grid, ops, density, body_density, coupling, wall_normals, references: &[], balance: None };
        let zeta = n.artificial_viscosity * f.sound_speed * n.influence_radius;
        viscosity_and_gravity(p, &ctx, f.kinematic_viscosity, zeta, f.gravity, &mut self.acc);
        let moved2 = tentative_velocities_and_positions(p, &self.acc, dt, self.grid.sorted_at());
        lap.to(&mut t.viscosity);

        self.grid.update_knowing(p, moved2);
        lap.to(&mut t.neighbors);

        let ctx = FluidContext { grid: &self.grid, ops, density, body_density, coupling, wall_normals, references: &[], balance: None };
        let wall = match n.wall_pressure {
            WallPressureModel::Nearest => wall::Condition::Nearest(wall::Nearest),
            WallPressureModel::Hydrostatic => wall::Condition::Hydrostatic(wall::Hydrostatic { ops, density, gravity: f.gravity }),
        };
        number_density(p, &ctx, &wall, &mut self.wall_sources);
        lap.to(&mut t.number_density);

        equation_of_state(p, &self.ops, f.sound_speed, f.density);
        if n.rigid_pressure == RigidPressureModel::SurroundingWater {
            surrounding_water_pressure(p, &self.grid, n.influence_radius, self.bodies.len());
        }
        wall_pressure(p, &self.grid, &wall, &self.wall_sources);
        let wetted = self.bodies.iter().any(|b| b.normal_force == NormalForceModel::WettedBuoyancy);
        let balanced = n.rigid_gradient == RigidGradientModel::WellBalanced;
        let references = if balanced || wetted {
            hydrostatic_references(p, &self.grid, n.influence_radius, self.bodies.len(), density, f.gravity)
        } else {
            Vec::new()
        };
        if wetted {
            for (body, area) in self.bodies.iter_mut().zip(wetted_areas(p, &references, n.particle_spacing)) {
                body.wetted_area = area;
            }
        }
        let gradient_references = if balanced { &references[..] } else { &[] };
        let gradient = [density * f.gravity[0], density * f.gravity[1]];
        if n.pressure_gradient == GradientModel::WellBalanced {
            hydrostatic_offsets(p, &ctx, gradient, &mut self.mean_offsets);
        }
        let shifted = n.particle_shifting == ShiftingModel::Fickian;
        let balance = (n.pressure_gradient == GradientModel::WellBalanced)
            .then(|| Balance::new(gradient, &self.mean_offsets, n.influence_radius, shifted));
        let gradient_ctx = FluidContext { references: gradient_references, balance, ..ctx };
        pressure_gradient(p, &gradient_ctx, n.pressure_gradient, &mut self.acc);
        if coupling == RigidCoupling::AllParticles && !self.bodies.is_empty() {
            wall_reaction(p, &gradient_ctx, n.pressure_gradient, &mut self.wall_push);
        }
        lap.to(&mut t.pressure);

        let speed = correct(p, &self.acc, dt);
        self.max_speed = self.max_speed.max(speed);
        collision(p, &ctx, n.collision_distance, n.collision_restitution, dt, &mut self.acc);
        if let Some(balance) = balance.as_ref().filter(|_| shifted) {
            particle_shifting(p, &ctx, balance, n.particle_spacing, &mut self.acc);
        }
        if let GeometryConfig::Tank(tank) = &self.config.geometry {
            absorb(p, &tank.absorbers, dt);
        }
        lap.to(&mut t.correction);

        let env = Environment {
            time: self.time,
            dt,
            gravity: f.gravity,
            fluid_density: f.density,
            particle_spacing: n.particle_spacing,
            bed: self.bed,
        };
        rigid_body_correction(p, &self.grid, &mut self.bodies, &mut self.contacts, &self.wall_push, &env);
        lap.to(&mut t.rigid);

        if let Some(channel) = self.channel.as_mut().filter(|_| self.settling.is_none()) {
            let before = channel.created + channel.removed;
            channel.outflow(p, n.influence_radius);
            let removed = remove_fallen_bodies(p, &mut self.bodies, |x, y| channel.has_fallen(x, y));
            channel.removed += removed as u64;
            channel.inflow(p, dt);
            if channel.created + channel.removed != before {
                self.grid.invalidate();
            }
            lap.to(&mut t.boundaries);
        }

        self.steps += 1;
        self.time = self.steps as f64 * dt;
    }

    /// Advances by `n` steps, checking the particles after each ([`health::check`]): stops after
    /// the first step that blew up and returns what it found (the state is that of after the
    /// step). The steps run on a thread of rayon's pool, so that each stage's parallel loop
    /// starts there without handing its work to another thread and waiting.
    pub fn advance(&mut self, n: u64) -> Result<(), BlowUp> {
        let mut steps = || {
            for _ in 0..n {
                self.step();
                if let Some(blow_up) = self.check() {
                    return Err(blow_up);
                }
            }
            Ok(())
        };
        if rayon::current_thread_index().is_some() {
            steps()
        } else {
            let mut result = Ok(());
            rayon::scope(|s| s.spawn(|_| result = steps()));
            result
        }
    }

    /// The blow-up the particles show now, if any.
    pub fn check(&self) -> Option<BlowUp> {
        health::check(&self.particles, self.ops.n0, self.config.fluid.sound_speed, &self.domain, self.steps, self.time)
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Simulated time, s (steps × Δt, so that it does not accumulate rounding).
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Largest fluid speed seen after any step so far, m/s.
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// Velocity Courant number `u_max Δt / l0` of the largest speed seen so far.
    pub fn velocity_courant(&self) -> f64 {
        self.max_speed * self.config.numerics.time_step / self.config.numerics.particle_spacing
    }

    pub fn stage_seconds(&self) -> StageSeconds {
        self.stage_seconds
    }

    /// Sorts of the neighbour search so far (each rebuilds the candidate lists): the rest of the
    /// time its two updates a step reuse the lists.
    pub fn neighbor_sorts(&self) -> u64 {
        self.grid.sorts()
    }

    /// Bytes held by the particle arrays, the grid and the scratch arrays.
    pub fn memory_bytes(&self) -> usize {
        self.particles.memory_bytes()
            + self.grid.memory_bytes()
            + 8 * (self.acc.ax.capacity() + self.acc.ay.capacity())
            + 4 * self.wall_sources.capacity()
            + 8 * self.mean_offsets.capacity()
            + 16 * self.wall_push.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{FluidConfig, GeometryConfig, GradientModel, NumericsConfig, Rect, TankConfig};
    use crate::particles::Kind;

    fn config(model: GradientModel, gravity: [f64; 2]) -> Config {
        Config {
            fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: 10.0, gravity },
            numerics: NumericsConfig {
                influence_radius: 0.021,
                pressure_gradient: model,
                collision_distance: 0.005,
                ..NumericsConfig::paper(0.01, 2e-4)
            },
            geometry: GeometryConfig::Tank(TankConfig {
                walls: Rect { x: [0.0, 0.3], y: [0.0, 0.3] },
                water: vec![Rect { x: [0.0, 0.2], y: [0.0, 0.15] }],
                absorbers: vec![],
            }),
            blocks: Vec::new(),
            contact: Default::default(),
            perturbation: None,
        }
    }

    #[test]
    fn symmetric_gradient_and_viscosity_conserve_momentum_of_a_free_blob() {
        // Gravity-free, no walls: a compressed blob (spacing 0.9 l0) with a swirl. Every pair
        // force of the symmetric gradient and of the Laplacian viscosity is antisymmetric, so
        // the total momentum stays at its initial value up to rounding (bound 1e-12 of Σ|m v|).
        let cfg = config(GradientModel::Symmetric, [0.0, 0.0]);
        let mut p = Particles::default();
        for j in 0..20 {
            for i in 0..20 {
                let (x, y) = (0.009 * i as f64, 0.009 * j as f64);
                p.push(x, y, Kind::Fluid);
                let k = p.len() - 1;
                p.vx[k] = 0.3 + (y - 0.09);
                p.vy[k] = -(x - 0.09);
            }
        }
        let momentum = |p: &Particles| (p.vx.iter().sum::<f64>(), p.vy.iter().sum::<f64>());
        let scale: f64 = p.vx.iter().zip(&p.vy).map(|(a, b)| a.hypot(*b)).sum();
        let start = momentum(&p);
        let mut sim = Simulation::from_particles(&cfg, p, Vec::new()).unwrap();
        sim.advance(1).unwrap();
        assert!(sim.particles.p.iter().any(|&p| p > 100.0), "the blob should be under pressure");
        sim.advance(499).unwrap();
        let end = momentum(&sim.particles);
        assert!((end.0 - start.0).abs() < 1e-12 * scale, "x momentum {} -> {}", start.0, end.0);
        assert!((end.1 - start.1).abs() < 1e-12 * scale, "y momentum {} -> {}", start.1, end.1);
    }

    #[test]
    fn a_levelled_pool_of_uneven_depth_does_not_slosh() {
        // Gravity tilted by tan θ = 0.25 over a tank 0.3 m long: the water, laid out in columns up
        // to its level surface, is 0.06 m deep at one end and 0.135 m at the other. Settled by
        // eq. 11d alone it sinks unevenly (g h² / 2c², 0.2 to 0.9 mm at c = 10 m/s) and sloshes
        // in its first seiche from t = 0 (ωg = 8.9 rad/s, a period of 0.71 s); levelled too
        // (eq. 11e), the swing of the water's mean velocity across gravity over the next 0.7 s
        // is at most a quarter of that: eq. 11e damps the seiche to under 1 %, and the bound
        // leaves room for the sloshing the lattice's columns start (measured: 4.3 and 0.77 mm/s).
        use crate::config::{InitialStateModel, WallPressureModel, WeightModel};
        let (l0, tan): (f64, f64) = (0.005, 0.25);
        let theta = tan.atan();
        let mut cfg = config(GradientModel::WellBalanced, [9.81 * theta.sin(), -9.81 * theta.cos()]);
        cfg.numerics.particle_shifting = crate::config::ShiftingModel::Fickian;
        cfg.numerics.weight = WeightModel::Wendland;
        (cfg.numerics.particle_spacing, cfg.numerics.influence_radius, cfg.numerics.collision_distance) = (l0, 3.1 * l0, 0.8 * l0);
        cfg.numerics.wall_pressure = WallPressureModel::Hydrostatic;
        cfg.geometry = GeometryConfig::Tank(TankConfig {
            walls: Rect { x: [0.0, 0.3], y: [0.0, 0.3] },
            water: (0..60)
                .map(|i| {
                    let x = (i as f64 + 0.5) * l0;
                    Rect { x: [i as f64 * l0, (i + 1) as f64 * l0], y: [0.0, l0 * ((0.0975 + (x - 0.15) * tan) / l0).round() + 1e-9] }
                })
                .collect(),
            absorbers: vec![],
        });
        let swing = |state: InitialStateModel| {
            let mut cfg = cfg.clone();
            cfg.numerics.initial_state = state;
            let mut sim = Simulation::new(&cfg).unwrap();
            let (mut lo, mut hi) = (f64::MAX, f64::MIN);
            for _ in 0..70 {
                sim.advance(50).unwrap();
                let p = &sim.particles;
                let water: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
                let across = water.iter().map(|&i| p.vx[i] * theta.cos() + p.vy[i] * theta.sin()).sum::<f64>() / water.len() as f64;
                (lo, hi) = (lo.min(across), hi.max(across));
            }
            hi - lo
        };
        let (settled, levelled) = (swing(InitialStateModel::Hydrostatic), swing(InitialStateModel::Level));
        assert!(levelled <= 0.25 * settled, "swing of the mean velocity: settled {settled:.2e} m/s, levelled {levelled:.2e} m/s");
    }

    /// A level pond 0.1 m deep on a bed of slope 0.1 behind a sill, to be settled (eq. 11d), with
    /// Wendland's weight and the hydrostatic walls.
    fn pond() -> Config {
        use crate::config::{ChannelConfig, ChannelWater, InitialStateModel, WallPressureModel, WeightModel};
        let mut cfg = config(GradientModel::Symmetric, [0.0, -9.81]);
        cfg.numerics.initial_state = InitialStateModel::Hydrostatic;
        cfg.numerics.weight = WeightModel::Wendland;
        cfg.numerics.influence_radius = 0.031;
        cfg.numerics.wall_pressure = WallPressureModel::Hydrostatic;
        cfg.geometry = GeometryConfig::Channel(ChannelConfig {
            length: 0.4,
            slope: 0.1,
            discharge: 0.001,
            inflow_depth: 0.02,
            back_wall_height: 0.15,
            sink_depth: 0.1,
            water: vec![ChannelWater { x: [0.0, 0.35], y: [0.0, 0.1], level_surface: true, velocity: [0.0; 2] }],
            profile: vec![[0.0, 0.0], [0.35, 0.0], [0.35, 0.1], [0.4, 0.1]],
        });
        cfg
    }

    #[test]
    fn a_sound_speed_too_low_to_settle_the_water_is_refused_before_a_step() {
        // The pond's settling lasts 20 H / (π c Δt) steps: c = 1e-9 m/s would be some 1e12.
        let mut cfg = pond();
        cfg.fluid.sound_speed = 1e-9;
        let err = Simulation::unsettled(&cfg).err().expect("refused");
        assert_eq!(err.key, "fluid.sound_speed");
        assert!(err.message.contains("steps"), "{}", err.message);
        cfg.fluid.sound_speed = 10.0;
        let (_, total) = Simulation::unsettled(&cfg).unwrap().settling_steps();
        assert!(total > 0 && total < MAX_SETTLING_STEPS);
    }

    #[test]
    fn settling_in_parts_ends_bit_for_bit_as_settling_at_once() {
        // Both stages, the settling (eq. 11d) and the levelling (11e), by 37 steps at a time.
        let mut cfg = pond();
        cfg.numerics.initial_state = crate::config::InitialStateModel::Level;
        let whole = Simulation::new(&cfg).unwrap();
        let mut parts = Simulation::unsettled(&cfg).unwrap();
        let (mut done, total) = parts.settling_steps();
        assert!(done == 0 && total > 100, "{total} steps to settle");
        while parts.settling_steps() != (0, 0) {
            parts.settle(37).unwrap();
            let now = parts.settling_steps();
            assert!(now == (0, 0) || (now.0 == done + 37 && now.1 == total), "{now:?} after {done}");
            done = now.0;
        }
        assert_eq!((parts.steps, parts.time), (0, 0.0));
        let (a, b) = (&whole.particles, &parts.particles);
        assert_eq!(a.id, b.id);
        for (u, v) in [(&a.x, &b.x), (&a.y, &b.y), (&a.vx, &b.vx), (&a.vy, &b.vy), (&a.p, &b.p)] {
            assert!(u.iter().zip(v).all(|(s, t)| s.to_bits() == t.to_bits()));
        }
    }

    #[test]
    fn a_channel_pond_settles_before_t0_with_its_inflow_and_sink_waiting() {
        // The pond of `pond()`, settled (eq. 11d): the inflow created nothing and the sink took
        // nothing while it settled, its zone is where it was laid out and moves at the inlet
        // velocity, the clock is at 0, the water at rest, and the pond's bottom row carries the
        // depth's pressure: within 5 % of ρ g h in the mean over the row's deepest half
        // (Wendland's weight and the hydrostatic walls, with which the settled tank's pressure
        // slope is 0.96–0.97 ρ g, docs/model.md under eq. 11d); from the lattice it starts at P = 0.
        let cfg = pond();
        let laid = Simulation::laid_out(&cfg).unwrap();
        let sim = Simulation::new(&cfg).unwrap();
        let c = sim.channel.as_ref().unwrap();
        assert_eq!((c.created, c.removed, sim.steps, sim.time), (0, 0, 0, 0.0));
        assert_eq!(sim.particles.len(), laid.particles.len());
        let p = &sim.particles;
        let water: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
        assert!(water.iter().all(|&i| p.vx[i] == 0.0 && p.vy[i] == 0.0));
        let zone = |p: &Particles| {
            let mut z: Vec<_> =
                (0..p.len()).filter(|&i| p.kind[i] == Kind::Inflow).map(|i| (p.id[i], p.x[i], p.y[i], p.vx[i], p.vy[i])).collect();
            z.sort_by_key(|r| r.0);
            z
        };
        assert_eq!(zone(p), zone(&laid.particles));
        let speed = c.inlet_speed;
        assert!(zone(p).iter().all(|r| (r.3.hypot(r.4) - speed).abs() < 1e-12 && r.3 > 0.0), "the zone moves at {speed} m/s");
        let (l0, g, rho) = (0.01, 9.81, 1000.0);
        let crest = c.to_world(0.35, 0.1)[1];
        let bottom: Vec<usize> = water
            .iter()
            .copied()
            .filter(|&i| {
                let s = c.along(p.x[i], p.y[i]);
                s > 0.175 && s < 0.35 && p.y[i] - c.to_world(s, 0.0)[1] < l0
            })
            .collect();
        let (mut got, mut want) = (0.0, 0.0);
        for &i in &bottom {
            got += p.p[i];
            want += rho * g * (crest - p.y[i]);
        }
        assert!(!bottom.is_empty() && (got / want - 1.0).abs() < 0.05, "{} particles: {got} Pa against {want}", bottom.len());
    }

    fn run_on_threads(threads: usize, model: GradientModel) -> Particles {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(&config(model, [0.0, -9.81])).unwrap();
            sim.advance(300).unwrap();
            sim.particles
        })
    }

    #[test]
    fn results_are_bitwise_identical_on_one_and_three_threads() {
        for model in [GradientModel::Koshizuka, GradientModel::Symmetric] {
            let (a, b) = (run_on_threads(1, model), run_on_threads(3, model));
            assert_eq!(a.id, b.id);
            for (u, v) in [(&a.x, &b.x), (&a.y, &b.y), (&a.vx, &b.vx), (&a.vy, &b.vy), (&a.p, &b.p)] {
                assert!(u.iter().zip(v).all(|(s, t)| s.to_bits() == t.to_bits()), "{model:?}");
            }
        }
    }
}

#[cfg(test)]
mod rigid_tests {
    use super::*;
    use crate::config::{BlockConfig, NormalForceModel};
    use crate::config::{FluidConfig, GeometryConfig, GradientModel, NumericsConfig, Rect, TankConfig};
    use crate::particles::Kind;

    fn config() -> Config {
        Config {
            fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-3, sound_speed: 10.0, gravity: [0.0, 0.0] },
            numerics: NumericsConfig {
                influence_radius: 0.021,
                pressure_gradient: GradientModel::Symmetric,
                collision_distance: 0.005,
                ..NumericsConfig::paper(0.01, 2e-4)
            },
            geometry: GeometryConfig::Tank(TankConfig { walls: Rect { x: [0.0, 0.3], y: [0.0, 0.3] }, water: vec![], absorbers: vec![] }),
            blocks: vec![],
            contact: Default::default(),
            perturbation: None,
        }
    }

    fn block(centroid: [f64; 2]) -> BlockConfig {
        BlockConfig {
            length: 0.08,
            height: 0.05,
            centroid,
            angle: 0.3,
            density: 2300.0,
            static_friction: 0.6,
            kinetic_friction: 0.5,
            release_time: 0.0,
            normal_force: NormalForceModel::SubmergedWeight,
            slip_filter_time: 0.0,
        }
    }

    /// Adds a body's particles, moving with its rigid motion.
    fn add_body(p: &mut Particles, body: &Body, index: u32) {
        for k in 0..body.offsets.len() {
            let (r, v) = (body.particle_position(k), body.particle_velocity(k));
            p.push_in_body(r[0], r[1], Kind::Rigid, index);
            let i = p.len() - 1;
            (p.vx[i], p.vy[i]) = (v[0], v[1]);
        }
    }

    fn distances(sim: &Simulation) -> Vec<f64> {
        let p = &sim.particles;
        let mut by_id: Vec<(u32, f64, f64)> =
            (0..p.len()).filter(|&i| p.kind[i] == Kind::Rigid).map(|i| (p.id[i], p.x[i], p.y[i])).collect();
        by_id.sort_by_key(|t| t.0);
        let mut d = Vec::new();
        for a in &by_id {
            for b in &by_id {
                d.push((a.1 - b.1).hypot(a.2 - b.2));
            }
        }
        d
    }

    #[test]
    fn a_spinning_body_alone_turns_at_a_constant_rate_and_keeps_its_shape() {
        let cfg = config();
        let mut body = Body::from_block(&block([0.15, 0.15]), 0.01, 0);
        body.omega = 2.0;
        let mut p = Particles::default();
        add_body(&mut p, &body, 0);
        let mut sim = Simulation::from_particles(&cfg, p, vec![body]).unwrap();
        let before = distances(&sim);
        let steps = 5000;
        sim.advance(steps).unwrap();
        let b = &sim.bodies[0];
        // No external force: ω stays 2 rad/s and the angle grows as ω t (internal pressure forces
        // cancel pairwise; 1e-9 relative allows the rounding of their sums).
        assert!((b.omega - 2.0).abs() < 1e-9, "ω = {}", b.omega);
        let angle = 0.3 + 2.0 * steps as f64 * 2e-4;
        assert!((b.angle - angle).abs() < 1e-9, "angle {} (analytic {angle})", b.angle);
        assert!((b.centroid[0] - 0.15).abs() < 1e-12 && (b.centroid[1] - 0.15).abs() < 1e-12);
        let after = distances(&sim);
        let drift = before.iter().zip(&after).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-14, "distances between the body's particles drifted by {drift} m");
    }

    #[test]
    fn fluid_and_body_together_conserve_momentum() {
        // Gravity-free and without walls (a wall would take momentum): a compressed blob of water
        // (spacing 0.95 l0) with a dense body moving through it. Pair forces are equal and
        // opposite and the rigid correction keeps the momentum its particles received, so the
        // total M V + Σ m v stays at its initial value up to rounding (1e-11 of Σ|m v|).
        let cfg = config();
        let body = {
            let mut b = Body::from_block(&block([0.1, 0.1]), 0.01, 0);
            b.velocity = [0.4, -0.1];
            b
        };
        let mut p = Particles::default();
        add_body(&mut p, &body, 0);
        for j in 0..22 {
            for i in 0..22 {
                let (x, y) = (0.0095 * i as f64, 0.0095 * j as f64);
                let inside = crate::geometry::lattice::in_block(&block([0.1, 0.1]), x, y, 0.006);
                if !inside {
                    p.push(x, y, Kind::Fluid);
                }
            }
        }
        let total = |sim: &Simulation| {
            let p = &sim.particles;
            let m = 1000.0 * 0.01 * 0.01;
            let b = &sim.bodies[0];
            let mut s = [b.mass * b.velocity[0], b.mass * b.velocity[1]];
            for i in 0..p.len() {
                if p.kind[i] == Kind::Fluid {
                    s[0] += m * p.vx[i];
                    s[1] += m * p.vy[i];
                }
            }
            s
        };
        let mut sim = Simulation::from_particles(&cfg, p, vec![body]).unwrap();
        let start = total(&sim);
        let scale = sim.bodies[0].mass * 0.5;
        sim.advance(1).unwrap();
        assert!(sim.particles.p.iter().any(|&p| p > 100.0), "the blob should be under pressure");
        sim.advance(1999).unwrap();
        let end = total(&sim);
        assert!(sim.bodies[0].force[0].abs() > 0.0);
        for c in 0..2 {
            assert!((end[c] - start[c]).abs() < 1e-11 * scale, "momentum {start:?} -> {end:?}");
        }
    }
}
