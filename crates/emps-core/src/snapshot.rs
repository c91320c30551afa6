//! A simulation's whole state as bytes, and back: what a checkpoint holds. The bytes
//! are postcard's encoding of [`State`], every f64 by its bits, so that a restored simulation
//! steps on bit for bit as the one it was taken from. The core writes no file: the caller does.

use serde::{Deserialize, Serialize};

use crate::bodies::contact::Springs;
use crate::bodies::Body;
use crate::config::{Config, ConfigError};
use crate::geometry::channel::ChannelState;
use crate::particles::{Kind, Particles, NO_BODY};
use crate::simulation::Simulation;

/// Changes whenever [`State`] does, so that an old checkpoint is refused rather than misread.
const FORMAT: u32 = 5;

#[derive(Serialize, Deserialize)]
struct State {
    format: u32,
    particles: Particles,
    bodies: Vec<Body>,
    /// The springs of the blocks' contacts (DEM contacts only).
    springs: Springs,
    channel: Option<ChannelState>,
    time: f64,
    steps: u64,
    max_speed: f64,
    /// The positions of the neighbour search's last sort, unless its lists were out of date
    /// (the order of every sum over neighbours follows that sort).
    sorted_at: Option<(Vec<f64>, Vec<f64>)>,
}

fn refused(message: String) -> ConfigError {
    ConfigError { key: "checkpoint", message }
}

impl Simulation {
    /// The state, as bytes (particles, bodies with their friction states, the channel's inflow
    /// and counters, time, step, and the neighbour search's last sort).
    pub fn snapshot(&self) -> Vec<u8> {
        let state = State {
            format: FORMAT,
            particles: self.particles.clone(),
            bodies: self.bodies.clone(),
            springs: self.contacts.springs.clone(),
            channel: self.channel.as_ref().map(|c| c.state()),
            time: self.time,
            steps: self.steps,
            max_speed: self.max_speed,
            sorted_at: self.grid.sorted_at().map(|(x, y)| (x.to_vec(), y.to_vec())),
        };
        postcard::to_stdvec(&state).expect("a state always encodes")
    }

    /// The simulation of `config` in the state of `bytes` (from [`Simulation::snapshot`] of a
    /// simulation of the same configuration). The blocks' friction (μ, μ', the normal force's
    /// model) is `config`'s, a parameter rather than state: a state taken before the release, when
    /// no friction has acted, goes on as the case of other friction would have (the spin-up a
    /// study's cases share).
    pub fn restore(config: &Config, bytes: &[u8]) -> Result<Self, ConfigError> {
        let state: State = postcard::from_bytes(bytes).map_err(|e| refused(format!("is not a checkpoint of this version ({e})")))?;
        if state.format != FORMAT {
            return Err(refused(format!("has format {}, this version reads {FORMAT}", state.format)));
        }
        let p = &state.particles;
        let n = p.len();
        let lengths = [p.y.len(), p.vx.len(), p.vy.len(), p.p.len(), p.n.len(), p.kind.len(), p.id.len(), p.body.len()];
        let bodies_fit = || {
            p.kind
                .iter()
                .zip(&p.body)
                .all(|(&k, &b)| (k == Kind::Rigid) == (b != NO_BODY) && (b == NO_BODY || (b as usize) < state.bodies.len()))
        };
        if lengths.iter().any(|&l| l != n) || !bodies_fit() {
            return Err(refused(
                "is inconsistent (its particle arrays differ in length, or its rigid particles and blocks do not match)".into(),
            ));
        }
        let mut sim = Simulation::laid_out(config)?;
        if state.bodies.len() != sim.bodies.len() || state.channel.is_some() != sim.channel.is_some() {
            return Err(refused("is of another case (its blocks or its geometry differ)".into()));
        }
        sim.particles = state.particles;
        sim.body_density = state.bodies.iter().map(|b| b.density).collect();
        let built = std::mem::replace(&mut sim.bodies, state.bodies);
        for (body, of_config) in sim.bodies.iter_mut().zip(built) {
            body.take_friction_of(&of_config);
        }
        sim.contacts.springs = state.springs;
        if let (Some(c), Some(s)) = (&mut sim.channel, state.channel) {
            c.set_state(s);
        }
        (sim.time, sim.steps, sim.max_speed) = (state.time, state.steps, state.max_speed);
        sim.grid.invalidate();
        if let Some((x0, y0)) = state.sorted_at {
            if !sim.grid.sort_at(&mut sim.particles, x0, y0) {
                return Err(refused("is inconsistent (its particles are not in the order of its last sort)".into()));
            }
        }
        Ok(sim)
    }
}

#[cfg(test)]
mod tests {
    use crate::config::{Config, FluidConfig, GeometryConfig, NumericsConfig, Rect, TankConfig};
    use crate::simulation::Simulation;

    fn dambreak() -> Config {
        let l0 = 0.01;
        Config {
            fluid: FluidConfig { density: 1000.0, kinematic_viscosity: 1e-6, sound_speed: 15.0, gravity: [0.0, -9.81] },
            numerics: NumericsConfig::paper(l0, 1e-4),
            geometry: GeometryConfig::Tank(TankConfig {
                walls: Rect { x: [0.0, 0.5], y: [0.0, 0.4] },
                water: vec![Rect { x: [0.0, 0.1], y: [0.0, 0.2] }],
                absorbers: vec![],
            }),
            blocks: Vec::new(),
            contact: Default::default(),
            perturbation: None,
        }
    }

    #[test]
    fn a_restored_simulation_steps_on_bit_for_bit() {
        let config = dambreak();
        let mut a = Simulation::new(&config).unwrap();
        a.advance(137).unwrap();
        let bytes = a.snapshot();
        let mut b = Simulation::restore(&config, &bytes).unwrap();
        assert_eq!(b.snapshot(), bytes);
        a.advance(400).unwrap();
        b.advance(400).unwrap();
        assert_eq!(a.snapshot(), b.snapshot());
        assert_eq!(a.time().to_bits(), b.time().to_bits());
    }

    #[test]
    fn garbage_and_other_cases_are_refused() {
        let config = dambreak();
        let a = Simulation::new(&config).unwrap();
        assert!(Simulation::restore(&config, b"not a checkpoint").is_err());
        let mut bytes = a.snapshot();
        bytes.truncate(bytes.len() / 2);
        assert!(Simulation::restore(&config, &bytes).is_err());
    }
}
