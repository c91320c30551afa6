//! Stored checksums of two short runs: optimisations of the core must not change its results by
//! a single bit. A checksum changes only when the physics is changed deliberately; then
//! the new value is printed by the failing assertion and replaced here, with the reason in the
//! commit message.
//!
//! The checksum is FNV-1a over the bits of every particle's id, kind, position, velocity,
//! pressure and number density, in id order (so that it does not depend on the memory order),
//! and of every body's centroid, angle, velocity and angular velocity.

use emps_core::config::{
    BlockConfig, ChannelConfig, ChannelWater, Config, FluidConfig, GeometryConfig, NormalForceModel, NumericsConfig, Rect, TankConfig,
};

use emps_core::simulation::Simulation;

fn fnv(hash: &mut u64, bits: u64) {
    for byte in bits.to_le_bytes() {
        *hash ^= byte as u64;
        *hash = hash.wrapping_mul(0x100_0000_01b3);
    }
}

fn checksum(sim: &Simulation) -> u64 {
    let p = &sim.particles;
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&i| p.id[i]);
    let mut h = 0xcbf2_9ce4_8422_2325;
    for i in order {
        fnv(&mut h, p.id[i] as u64);
        fnv(&mut h, p.kind[i] as u64);
        for v in [p.x[i], p.y[i], p.vx[i], p.vy[i], p.p[i], p.n[i]] {
            fnv(&mut h, v.to_bits());
        }
    }
    for b in &sim.bodies {
        for v in [b.centroid[0], b.centroid[1], b.angle, b.velocity[0], b.velocity[1], b.omega] {
            fnv(&mut h, v.to_bits());
        }
    }
    h
}

fn numerics(l0: f64, dt: f64) -> NumericsConfig {
    NumericsConfig::paper(l0, dt)
}

fn fluid() -> FluidConfig {
    FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: 15.0, gravity: [0.0, -9.81] }
}

/// The `make bench` dam break, column 20 cells wide (1,580 particles), 400 steps.
fn dambreak() -> Simulation {
    let l0 = 0.146 / 20.0;
    let config = Config {
        fluid: fluid(),
        numerics: numerics(l0, 0.15 * l0 / 15.0),
        geometry: GeometryConfig::Tank(TankConfig {
            walls: Rect { x: [0.0, 0.73], y: [0.0, 0.584] },
            water: vec![Rect { x: [0.0, 0.146], y: [0.0, 0.292] }],
            absorbers: vec![],
        }),
        blocks: Vec::new(),
        contact: Default::default(),
        perturbation: None,
    };
    let mut sim = Simulation::new(&config).unwrap();
    sim.advance(400).unwrap();
    sim
}

/// A short channel with a pond, a block released at once, inflow and outflow: 1,500 steps.
fn channel() -> Simulation {
    let mut sim = Simulation::new(&channel_config()).unwrap();
    sim.advance(1500).unwrap();
    sim
}

fn channel_config() -> Config {
    let l0 = 0.01;
    Config {
        fluid: fluid(),
        numerics: numerics(l0, 2e-4),
        geometry: GeometryConfig::Channel(ChannelConfig {
            length: 0.6,
            slope: 0.01,
            discharge: 0.01,
            inflow_depth: 0.05,
            back_wall_height: 0.2,
            sink_depth: 0.1,
            water: vec![ChannelWater { x: [0.0, 0.3], y: [0.0, 0.06], level_surface: true, velocity: [0.0; 2] }],
            profile: vec![],
        }),
        blocks: vec![BlockConfig {
            length: 0.04,
            height: 0.03,
            centroid: [0.33, 0.015],
            angle: 0.0,
            density: 2300.0,
            static_friction: 0.4,
            kinetic_friction: 0.3,
            release_time: 0.0,
            normal_force: NormalForceModel::SubmergedWeight,
            slip_filter_time: 0.0,
        }],
        contact: Default::default(),
        perturbation: None,
    }
}

#[test]
fn the_dam_break_gives_its_stored_checksum() {
    let sim = dambreak();
    assert_eq!(checksum(&sim), 14061132164103352126, "dam break checksum changed ({} particles)", sim.particles.len());
}

#[test]
fn the_channel_with_a_block_gives_its_stored_checksum() {
    let sim = channel();
    assert!(sim.bodies[0].displacement(&sim.bed) != 0.0, "the block should have moved");
    assert_eq!(checksum(&sim), 11397170099289290667, "channel checksum changed ({} particles)", sim.particles.len());
}

#[test]
fn the_channel_checkpointed_and_restored_midway_gives_the_same_checksum() {
    let config = channel_config();
    let mut first = Simulation::new(&config).unwrap();
    first.advance(700).unwrap();
    let mut resumed = Simulation::restore(&config, &first.snapshot()).unwrap();
    drop(first);
    resumed.advance(800).unwrap();
    assert_eq!(checksum(&resumed), checksum(&channel()));
}

#[test]
fn a_spin_up_taken_before_the_release_goes_on_as_the_case_of_other_friction() {
    // Two cases that differ in the block's friction only share their spin-up bit for bit (the
    // held block feels no friction), so the state at the release of one, restored into the
    // other, goes on exactly as the other's own run: the friction is a parameter of the case,
    // not state of the checkpoint.
    let with_friction = |mu: f64, mu_k: f64| {
        let mut c = channel_config();
        c.blocks[0].release_time = 0.06;
        c.blocks[0].static_friction = mu;
        c.blocks[0].kinetic_friction = mu_k;
        c
    };
    let (donor, other) = (with_friction(0.6, 0.5), with_friction(0.2, 0.1));
    let mut spin_up = Simulation::new(&donor).unwrap();
    spin_up.advance(300).unwrap();
    assert!(spin_up.time() <= 0.06 + 1e-12);
    let mut forked = Simulation::restore(&other, &spin_up.snapshot()).unwrap();
    let mut own = Simulation::new(&other).unwrap();
    own.advance(300).unwrap();
    let mut donor_on = Simulation::restore(&donor, &spin_up.snapshot()).unwrap();
    for sim in [&mut forked, &mut own, &mut donor_on] {
        sim.advance(1200).unwrap();
    }
    assert_eq!(checksum(&forked), checksum(&own));
    assert_ne!(checksum(&forked), checksum(&donor_on), "the friction should change the run after the release");
    assert!(forked.bodies[0].displacement(&forked.bed) > donor_on.bodies[0].displacement(&donor_on.bed));
}
