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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{FluidConfig, GeometryConfig, GradientModel, NumericsConfig, Rect};
    use crate::particles::Kind;

    fn config(model: GradientModel, gravity: [f64; 2]) -> Config {
        Config {
            fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: 10.0, gravity },
            numerics: NumericsConfig {
                particle_spacing: 0.01,
                influence_radius: 0.021,
                time_step: 2e-4,
                pressure_gradient: model,
            },
            geometry: GeometryConfig {
                tank: Rect { x: [0.0, 0.3], y: [0.0, 0.3] },
                water: vec![Rect { x: [0.0, 0.2], y: [0.0, 0.15] }],
            },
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
        let mut sim = Simulation::from_particles(&cfg, p).unwrap();
        sim.advance(1);
        assert!(sim.particles.p.iter().any(|&p| p > 100.0), "the blob should be under pressure");
        sim.advance(499);
        let end = momentum(&sim.particles);
        assert!((end.0 - start.0).abs() < 1e-12 * scale, "x momentum {} -> {}", start.0, end.0);
        assert!((end.1 - start.1).abs() < 1e-12 * scale, "y momentum {} -> {}", start.1, end.1);
    }

    fn run_on_threads(threads: usize, model: GradientModel) -> Particles {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(&config(model, [0.0, -9.81])).unwrap();
            sim.advance(300);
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
