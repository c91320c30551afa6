//! A simulation that advances by steps; its arrays are readable between steps.

use std::time::Instant;

use crate::boundary::wall_pressure;
use crate::config::{Config, ConfigError};
use crate::fluid::{
    correct, equation_of_state, number_density, pressure_gradient, tentative_positions,
    viscosity_and_gravity, Accelerations,
};
use crate::geometry;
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
    grid: CellGrid,
    acc: Accelerations,
    time: f64,
    steps: u64,
    max_speed: f64,
    stage_seconds: StageSeconds,
}

impl Simulation {
    /// Builds the particles of `config` at rest.
    pub fn new(config: &Config) -> Result<Self, ConfigError> {
        config.check()?;
        let particles = geometry::build(config);
        Self::from_particles(config, particles)
    }

    /// A simulation of the given particles (their geometry need not come from `config`).
    pub fn from_particles(config: &Config, particles: Particles) -> Result<Self, ConfigError> {
        config.check()?;
        if particles.is_empty() {
            return Err(ConfigError { key: "geometry", message: "has no particles".into() });
        }
        let n = &config.numerics;
        let ops = Operators::on_lattice(n.particle_spacing, n.influence_radius);
        let grid = Self::grid_for(&particles, n.influence_radius);
        let mut acc = Accelerations::default();
        acc.resize(particles.len());
        let mut sim = Simulation {
            config: config.clone(),
            particles,
            ops,
            grid,
            acc,
            time: 0.0,
            steps: 0,
            max_speed: 0.0,
            stage_seconds: StageSeconds::default(),
        };
        sim.grid.sort(&mut sim.particles);
        Ok(sim)
    }

    /// A grid over the particles' bounding box, with room above for splashes (particles that
    /// leave it are still found, in its border cells).
    fn grid_for(p: &Particles, re: f64) -> CellGrid {
        let fold = |v: &[f64]| v.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (x0, x1) = fold(&p.x);
        let (y0, y1) = fold(&p.y);
        let margin = 2.0 * re;
        CellGrid::new([x0 - margin, y0 - margin], [x1 + margin, y1 + (y1 - y0) + margin], re)
    }

    /// One E-MPS step (`model.md` section 1).
    pub fn step(&mut self) {
        let dt = self.config.numerics.time_step;
        let f = &self.config.fluid;
        let p = &mut self.particles;
        let t = &mut self.stage_seconds;
        let mut lap = Lap(Instant::now());

        self.grid.sort(p);
        lap.to(&mut t.neighbors);

        viscosity_and_gravity(p, &self.grid, &self.ops, f.kinematic_viscosity, f.gravity, dt, &mut self.acc);
        let moved = tentative_positions(p, dt);
        lap.to(&mut t.viscosity);

        if !self.grid.covers(moved) {
            self.grid.sort(p);
            lap.to(&mut t.neighbors);
        }

        number_density(p, &self.grid, &self.ops);
        lap.to(&mut t.number_density);

        equation_of_state(p, &self.ops, f.sound_speed, f.density);
        wall_pressure(p, &self.grid);
        let model = self.config.numerics.pressure_gradient;
        pressure_gradient(p, &self.grid, &self.ops, model, f.density, &mut self.acc);
        lap.to(&mut t.pressure);

        let speed = correct(p, &self.acc, dt);
        self.max_speed = self.max_speed.max(speed);
        lap.to(&mut t.correction);

        self.steps += 1;
        self.time = self.steps as f64 * dt;
    }

    /// Advances by `n` steps.
    pub fn advance(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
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

    /// Bytes held by the particle arrays, the grid and the scratch arrays.
    pub fn memory_bytes(&self) -> usize {
        self.particles.memory_bytes()
            + self.grid.memory_bytes()
            + 8 * (self.acc.ax.capacity() + self.acc.ay.capacity())
    }
}
