//! A dam break for profilers (`perf record`, `valgrind --tool=callgrind`): the `make bench` case
//! of column width W cells (about 2 W² + 39 W particles) advanced by STEPS steps from rest, then
//! the time per stage; with WARMUP, timed after that many steps of collapse. Usage:
//! `cargo run --release --example profile_dambreak -- W STEPS [WARMUP]`.

use std::time::Instant;

use emps_core::config::{Config, FluidConfig, GeometryConfig, NumericsConfig, Rect, TankConfig};
use emps_core::simulation::Simulation;

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("W and STEPS are whole numbers")).collect();
    let (w, steps) = (args.first().copied().unwrap_or(100), args.get(1).copied().unwrap_or(200));
    let warmup = args.get(2).copied().unwrap_or(0);
    let l0 = 0.146 / w as f64;
    let c = 15.0;
    let config = Config {
        fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: c, gravity: [0.0, -9.81] },
        numerics: NumericsConfig::paper(l0, 0.15 * l0 / c),
        geometry: GeometryConfig::Tank(TankConfig {
            walls: Rect { x: [0.0, 5.0 * w as f64 * l0], y: [0.0, 4.0 * w as f64 * l0] },
            water: vec![Rect { x: [0.0, w as f64 * l0], y: [0.0, 2.0 * w as f64 * l0] }],
            absorbers: vec![],
        }),
        blocks: Vec::new(),
        contact: Default::default(),
        perturbation: None,
    };
    let mut sim = Simulation::new(&config).expect("a valid dam break");
    sim.advance(warmup as u64).expect("no blow-up");
    let before = sim.stage_seconds();
    let sorts = sim.neighbor_sorts();
    let t0 = Instant::now();
    sim.advance(steps as u64).expect("no blow-up");
    let wall = t0.elapsed().as_secs_f64();
    let n = sim.particles.len();
    println!("{n} particles, {steps} steps, {wall:.3} s, {:.3} M particle-steps/s", (n * steps) as f64 / wall / 1e6);
    let after = sim.stage_seconds();
    let ms = |a: f64, b: f64| (a - b) / steps as f64 * 1e3;
    println!(
        "ms per step: neighbors {:.3}, viscosity {:.3}, number density {:.3}, pressure {:.3}, correction {:.3}",
        ms(after.neighbors, before.neighbors),
        ms(after.viscosity, before.viscosity),
        ms(after.number_density, before.number_density),
        ms(after.pressure, before.pressure),
        ms(after.correction, before.correction)
    );
    println!("neighbour sorts: {} in {steps} steps", sim.neighbor_sorts() - sorts);
}
