//! The parameters of a simulation, as the Python front validated them from the case file.
//!
//! One source of truth: the case file. Python validates it once and hands this structure down;
//! the core re-checks only what would make the physics meaningless (and returns an error, never
//! panics). All values are SI.

use serde::{Deserialize, Serialize};

/// Pressure-gradient model (`docs/model.md` eq. 13; [koshizuka1996], [oochi2010]).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GradientModel {
    /// Koshizuka & Oka (1996): `(d/n0) Σ (P_j - P̂_i) r_ij/|r_ij|² w_ij`, P̂_i the minimum
    /// pressure over i and its neighbours.
    Koshizuka,
    /// The symmetric form of the E-MPS papers ([oochi2010]):
    /// `(d/n0) Σ (P_i + P_j) r_ij/|r_ij|² w_ij`; pairwise antisymmetric, so it conserves momentum.
    Symmetric,
    /// The well-balanced form (`docs/model.md` eq. 13e): `ρ0 g + (d/n0) Σ (a_i + a_j - 2 ā_i)
    /// r_ij/|r_ij|² w_ij`, a = P - ρ0 g·r the departure from hydrostatics up to a constant, ā_i
    /// its mean over the water and blocks around i: the hydrostatic part exactly, the pairs
    /// on the departure from the local hydrostatic field and a background only, without the
    /// depth's pressure whose pairs make water at rest an elastic lattice.
    WellBalanced,
}

/// The least re / l0 of the well-balanced gradient (`docs/model.md` eq. 13e): with fewer
/// neighbours, and with the paper's weight, its pairs' background does not hold the water's
/// particles in place (water at rest stirs at 0.13 m/s with the paper's weight, and
/// leaks through the bed with Wendland's at re = 2.1 l0).
pub const WELL_BALANCED_RADIUS: f64 = 3.0 - 1e-9;

/// The weight function of the MPS operators (`docs/model.md` eq. 9).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum WeightModel {
    /// The paper's (Koshizuka & Oka 1996): `w = re/r - 1`, singular at r = 0.
    #[default]
    Paper,
    /// Wendland's C2 function in two dimensions ([wendland1995]): `w = (1 - q)^4 (1 + 4q)`,
    /// q = r/re, smooth and bounded.
    Wendland,
}

/// How a rigid particle gets its pressure (`docs/model.md` eq. 11c).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum RigidPressureModel {
    /// The paper's: by the equation of state from its own number density, as a fluid particle.
    #[default]
    NumberDensity,
    /// At least the pressure of the water around its block, fitted linearly: the water reaches
    /// every face of a block, the bottom of one resting on a bed included.
    SurroundingWater,
}

/// How a wall particle gets its pressure (`docs/model.md` eq. 12).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallPressureModel {
    /// The paper's: the pressure of the nearest moving particle (zero normal gradient).
    #[default]
    Nearest,
    /// Adami, Hu & Adams 2012: every wall layer the water reaches takes its neighbours'
    /// pressure continued hydrostatically into the wall.
    Hydrostatic,
}

/// Whether the water's particles are shifted (`docs/model.md` eq. 13f).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShiftingModel {
    /// The paper's: particles move with the water's velocity only.
    #[default]
    None,
    /// Fickian shifting below the surface layer ([lind2012], in MPS form), with the
    /// well-balanced gradient, whose pairs then keep a quarter of its background.
    Fickian,
}

/// How a rigid particle's pressure gradient is taken (`docs/model.md` eq. 13d).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum RigidGradientModel {
    /// The paper's: as the water's, over the pairs (eq. 13).
    #[default]
    Pairs,
    /// Well balanced: the hydrostatic part of the water's pressure exactly, the pairs on the
    /// departure from it only.
    WellBalanced,
}

/// How the water starts (`docs/model.md` eq. 11d).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum InitialStateModel {
    /// The paper's: on the square lattice, at P = 0; the water then compresses under its own
    /// weight, with an acoustic start-up.
    #[default]
    Lattice,
    /// Settled at rest under its own weight before t = 0 by dynamic relaxation (eq. 11d): the
    /// acoustic start-up damped out.
    Hydrostatic,
    /// Settled as [`InitialStateModel::Hydrostatic`], then its free surface levelled (eq. 11e):
    /// the gravity waves the compression leaves (a pool of uneven depth sinks unevenly) damped
    /// out too, for a pool that must start still.
    Level,
}

/// What the friction law (eq. 7) takes as the normal force.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum NormalForceModel {
    /// The paper's: the submerged weight `W_w cos θ_b = (ρ_r - ρ_w) A (-g·n)`, n the bed normal.
    SubmergedWeight,
    /// The weight less the buoyancy of the wetted part, `(ρ_r A - ρ_w A_wet) (-g·n)`: a block
    /// that sticks out of a shallow sheet is lifted only by the water around it.
    WettedBuoyancy,
}

/// How blocks touch the bed and each other.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// The paper's (`docs/model.md` eq. 7): the block meets the bed through the pressure and the
    /// particle collisions of its particles, with the bed friction of eq. 7 on the whole body.
    #[default]
    Paper,
    /// The spring–dashpot contacts of [`crate::bodies::contact`], block–bed and block–block.
    Dem,
}

/// In which direction the pressure of a wall particle pushes a block's particle. With the DEM
/// contacts a block feels the walls only along their normals (`Normal`: the uplift of the water
/// under it); with `Pairs` it feels no wall particle, the contacts alone.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallForceModel {
    /// The paper's: along each pair, as between two fluid particles (with the DEM: not at all).
    #[default]
    Pairs,
    /// Along the normal of the wall surface the wall particle lines (`docs/model.md` eq. 13c):
    /// a smooth wall, whose particle lattice gives a block no force along it.
    Normal,
}

/// A model chosen by name in the case file: its variants and their names (the case file's
/// schema takes the names from here).
pub trait ModelChoice: Copy + 'static {
    /// The case-file key that chooses it (the last part of the key).
    const KEY: &'static str;
    /// Every variant.
    const ALL: &'static [Self];
    /// A variant's name in the case file.
    fn name(self) -> &'static str;
}

impl ModelChoice for GradientModel {
    const KEY: &'static str = "pressure_gradient";
    const ALL: &'static [Self] = &[GradientModel::Koshizuka, GradientModel::Symmetric, GradientModel::WellBalanced];
    fn name(self) -> &'static str {
        match self {
            GradientModel::Koshizuka => "koshizuka",
            GradientModel::Symmetric => "symmetric",
            GradientModel::WellBalanced => "well_balanced",
        }
    }
}

impl ModelChoice for WeightModel {
    const KEY: &'static str = "weight";
    const ALL: &'static [Self] = &[WeightModel::Paper, WeightModel::Wendland];
    fn name(self) -> &'static str {
        match self {
            WeightModel::Paper => "paper",
            WeightModel::Wendland => "wendland",
        }
    }
}

impl ModelChoice for RigidPressureModel {
    const KEY: &'static str = "rigid_pressure";
    const ALL: &'static [Self] = &[RigidPressureModel::NumberDensity, RigidPressureModel::SurroundingWater];
    fn name(self) -> &'static str {
        match self {
            RigidPressureModel::NumberDensity => "number_density",
            RigidPressureModel::SurroundingWater => "surrounding_water",
        }
    }
}

impl ModelChoice for WallPressureModel {
    const KEY: &'static str = "wall_pressure";
    const ALL: &'static [Self] = &[WallPressureModel::Nearest, WallPressureModel::Hydrostatic];
    fn name(self) -> &'static str {
        match self {
            WallPressureModel::Nearest => "nearest",
            WallPressureModel::Hydrostatic => "hydrostatic",
        }
    }
}

impl ModelChoice for RigidGradientModel {
    const KEY: &'static str = "rigid_gradient";
    const ALL: &'static [Self] = &[RigidGradientModel::Pairs, RigidGradientModel::WellBalanced];
    fn name(self) -> &'static str {
        match self {
            RigidGradientModel::Pairs => "pairs",
            RigidGradientModel::WellBalanced => "well_balanced",
        }
    }
}

impl ModelChoice for ShiftingModel {
    const KEY: &'static str = "particle_shifting";
    const ALL: &'static [Self] = &[ShiftingModel::None, ShiftingModel::Fickian];
    fn name(self) -> &'static str {
        match self {
            ShiftingModel::None => "none",
            ShiftingModel::Fickian => "fickian",
        }
    }
}

impl ModelChoice for InitialStateModel {
    const KEY: &'static str = "initial_state";
    const ALL: &'static [Self] = &[InitialStateModel::Lattice, InitialStateModel::Hydrostatic, InitialStateModel::Level];
    fn name(self) -> &'static str {
        match self {
            InitialStateModel::Lattice => "lattice",
            InitialStateModel::Hydrostatic => "hydrostatic",
            InitialStateModel::Level => "level",
        }
    }
}

impl ModelChoice for NormalForceModel {
    const KEY: &'static str = "normal_force";
    const ALL: &'static [Self] = &[NormalForceModel::SubmergedWeight, NormalForceModel::WettedBuoyancy];
    fn name(self) -> &'static str {
        match self {
            NormalForceModel::SubmergedWeight => "submerged_weight",
            NormalForceModel::WettedBuoyancy => "wetted_buoyancy",
        }
    }
}

impl ModelChoice for ContactModel {
    const KEY: &'static str = "contact";
    const ALL: &'static [Self] = &[ContactModel::Paper, ContactModel::Dem];
    fn name(self) -> &'static str {
        match self {
            ContactModel::Paper => "paper",
            ContactModel::Dem => "dem",
        }
    }
}

impl ModelChoice for WallForceModel {
    const KEY: &'static str = "wall_force";
    const ALL: &'static [Self] = &[WallForceModel::Pairs, WallForceModel::Normal];
    fn name(self) -> &'static str {
        match self {
            WallForceModel::Pairs => "pairs",
            WallForceModel::Normal => "normal",
        }
    }
}

fn names<M: ModelChoice>() -> (&'static str, Vec<&'static str>) {
    (M::KEY, M::ALL.iter().map(|m| m.name()).collect())
}

/// Every model chosen by name, with its variants' names.
pub fn model_names() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        names::<GradientModel>(),
        names::<WeightModel>(),
        names::<WallPressureModel>(),
        names::<InitialStateModel>(),
        names::<RigidGradientModel>(),
        names::<ShiftingModel>(),
        names::<RigidPressureModel>(),
        names::<NormalForceModel>(),
        names::<ContactModel>(),
        names::<WallForceModel>(),
    ]
}

/// Fluid properties.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidConfig {
    /// Reference density ρ0, kg/m³.
    pub density: f64,
    /// Kinematic viscosity ν, m²/s.
    pub kinematic_viscosity: f64,
    /// Artificial sound speed c of the equation of state, m/s.
    pub sound_speed: f64,
    /// Gravity vector (x along the tank or channel, y up), m/s².
    pub gravity: [f64; 2],
}

/// Discretisation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsConfig {
    /// Initial particle spacing l0 (the paper's particle diameter d), m.
    pub particle_spacing: f64,
    /// Influence radius re, m.
    pub influence_radius: f64,
    /// The weight function of the operators.
    #[serde(default)]
    pub weight: WeightModel,
    /// Fixed time step Δt, s.
    pub time_step: f64,
    /// Pressure-gradient model.
    pub pressure_gradient: GradientModel,
    /// Particles closer than this collide (see `fluid::collision`), m.
    pub collision_distance: f64,
    /// Coefficient of restitution of a particle collision.
    pub collision_restitution: f64,
    /// How wall particles get their pressure.
    #[serde(default)]
    pub wall_pressure: WallPressureModel,
    /// How rigid particles get their pressure.
    #[serde(default)]
    pub rigid_pressure: RigidPressureModel,
    /// How the water starts.
    #[serde(default)]
    pub initial_state: InitialStateModel,
    /// How a rigid particle's pressure gradient is taken.
    #[serde(default)]
    pub rigid_gradient: RigidGradientModel,
    /// Whether the water's particles are shifted.
    #[serde(default)]
    pub particle_shifting: ShiftingModel,
    /// α of the artificial viscosity along the lines of centres (`docs/model.md` eq. 10b); 0
    /// turns it off (the paper's E-MPS).
    #[serde(default)]
    pub artificial_viscosity: f64,
}

impl NumericsConfig {
    /// The paper's numerics at spacing `l0` and step `dt`, as a case file without the optional
    /// keys gives them: re = 2.1 l0, the symmetric gradient, collisions at 0.8 l0 with e = 0.2,
    /// the paper's weight, wall and rigid pressures, no artificial viscosity.
    pub fn paper(l0: f64, dt: f64) -> Self {
        NumericsConfig {
            particle_spacing: l0,
            influence_radius: 2.1 * l0,
            time_step: dt,
            pressure_gradient: GradientModel::Symmetric,
            collision_distance: 0.8 * l0,
            collision_restitution: 0.2,
            wall_pressure: WallPressureModel::Nearest,
            rigid_pressure: RigidPressureModel::NumberDensity,
            initial_state: InitialStateModel::Lattice,
            rigid_gradient: RigidGradientModel::Pairs,
            particle_shifting: ShiftingModel::None,
            weight: WeightModel::Paper,
            artificial_viscosity: 0.0,
        }
    }
}

/// An axis-aligned rectangle [x0, x1] × [y0, y1], m.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

/// A tank: walls on the left, right and bottom of its interior rectangle, open top, with the
/// water blocks inside it.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankConfig {
    pub walls: Rect,
    pub water: Vec<Rect>,
    /// Sponge layers at the tank's ends ([`crate::boundary::absorber`]).
    #[serde(default)]
    pub absorbers: Vec<Absorber>,
}

/// A sponge layer across the tank between x = `start` (where it meets the open water) and x =
/// `end` (the tank's end wall), of damping rate up to `rate`, 1/s.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Absorber {
    pub start: f64,
    pub end: f64,
    pub rate: f64,
}

/// Lattice sites (area / l0²) a domain, a water block or a block may span: some 12 GB of
/// particles at 250 bytes each (the case file's validation says so first, with the key).
pub const MAX_SITES: f64 = 5.0e7;

/// An open channel (`docs/model.md` section 3): a straight bed of slope I from the inlet section
/// (s = 0) to its end (s = length), an inflow zone upstream of the inlet section backed by a
/// vertical wall, and a free overfall at the end. Positions along it are in the bed frame
/// (s along the bed, n normal to it); the bed descends in true coordinates with gravity true.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelConfig {
    /// Bed length from the inlet section to the overfall, m.
    pub length: f64,
    /// Bed slope I = tan θ_b (positive: the bed descends downstream).
    pub slope: f64,
    /// Discharge per unit width q_in, m²/s.
    pub discharge: f64,
    /// Depth of the inflow zone h_in, m (rounded to whole particle rows).
    pub inflow_depth: f64,
    /// Height of the wall behind the inflow zone, m.
    pub back_wall_height: f64,
    /// Particles that have fallen this far below the end of the bed are removed, m.
    pub sink_depth: f64,
    /// Water in the channel at the start; none by default (a dry bed).
    #[serde(default)]
    pub water: Vec<ChannelWater>,
    /// The bed's surface as a polyline of bed-frame points (s, n), from (0, 0) at the inlet
    /// section to (length, n_end) at the overfall, s never decreasing (a vertical step has two
    /// points at one s); empty for the straight bed from (0, 0) to (length, 0).
    #[serde(default)]
    pub profile: Vec<[f64; 2]>,
}

/// A block of water in a channel at the start: `x` = [s0, s1] along the bed from the inlet
/// section, `y` = [n0, n1] above the bed, m. With `level_surface`, its top is the horizontal
/// plane (in true coordinates) through (s1, n1) instead of the line n = n1 parallel to the bed:
/// a pond at rest, shallower upstream where the bed is higher. `velocity` is the water's at the
/// start, m/s, (along the bed downstream, normal to it): (q / h, 0) starts the channel in its
/// steady flow.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelWater {
    pub x: [f64; 2],
    pub y: [f64; 2],
    #[serde(default)]
    pub level_surface: bool,
    #[serde(default)]
    pub velocity: [f64; 2],
}

/// The geometry of a case.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum GeometryConfig {
    Tank(TankConfig),
    Channel(ChannelConfig),
}

/// A rectangular block, as the case file gives it (SI units).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockConfig {
    /// Side along the block's own x axis (the channel's x at angle 0), m.
    pub length: f64,
    /// Side along the block's own y axis, m.
    pub height: f64,
    /// Centroid, m.
    pub centroid: [f64; 2],
    /// Initial angle, rad, counter-clockwise.
    pub angle: f64,
    /// ρ_r, kg/m³.
    pub density: f64,
    /// Static friction coefficient μ.
    pub static_friction: f64,
    /// Kinetic friction coefficient μ'.
    pub kinetic_friction: f64,
    /// The body is held fixed until this time, s.
    pub release_time: f64,
    pub normal_force: NormalForceModel,
    /// τ, s: stick or slip is decided on the along-bed drive low-passed over τ (`docs/model.md`
    /// eq. 7c); 0, the paper's, decides on the step's force.
    #[serde(default)]
    pub slip_filter_time: f64,
}

/// The contact settings of a case.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    pub model: ContactModel,
    /// Coefficient of restitution e of a block bouncing on the bed or on another (0 < e ≤ 1).
    pub restitution: f64,
    /// The direction of the wall particles' pressure on a block's particles.
    #[serde(default)]
    pub wall_force: WallForceModel,
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig { model: ContactModel::Paper, restitution: 0.5, wall_force: WallForceModel::Pairs }
    }
}

/// Everything the core needs to build and advance a simulation.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub fluid: FluidConfig,
    pub numerics: NumericsConfig,
    pub geometry: GeometryConfig,
    /// Rigid blocks (`docs/model.md` section 2), none by default.
    #[serde(default)]
    pub blocks: Vec<BlockConfig>,
    /// How the blocks touch the bed and each other (the paper's model by default).
    #[serde(default)]
    pub contact: ContactConfig,
    /// An ensemble member's displacement of the initial water (`docs/model.md` eq. 11f); none
    /// by default.
    #[serde(default)]
    pub perturbation: Option<PerturbationConfig>,
}

/// An ensemble member: its initial water particles moved by up to `displacement` along each
/// axis, drawn from the generator seeded with `seed` (`docs/model.md` eq. 11f).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerturbationConfig {
    /// The generator's seed: the member.
    pub seed: u64,
    /// The largest displacement along each axis, m.
    pub displacement: f64,
}

/// A configuration the core cannot run, with the key at fault.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub key: &'static str,
    pub message: String,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl std::error::Error for ConfigError {}

fn require(ok: bool, key: &'static str, message: impl Into<String>) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError { key, message: message.into() })
    }
}

impl Config {
    /// The invariants without which the discretisation is meaningless: guards for a configuration
    /// that reaches the core without the case schema. The schema owns every rule that joins keys,
    /// with its message; a case it validated never fails these (`tests/test_guards.py`).
    pub fn check(&self) -> Result<(), ConfigError> {
        let n = &self.numerics;
        let f = &self.fluid;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        require(positive(n.particle_spacing), "numerics.particle_spacing", "must be > 0")?;
        require(positive(n.time_step), "numerics.time_step", "must be > 0")?;
        require(
            n.influence_radius.is_finite() && n.influence_radius > n.particle_spacing && n.influence_radius <= 5.0 * n.particle_spacing,
            "numerics.influence_radius",
            "must be larger than numerics.particle_spacing and at most 5 times it (the walls have re / l0 layers)",
        )?;
        require(
            n.collision_distance >= 0.0 && n.collision_distance < n.particle_spacing,
            "numerics.collision_distance",
            "must be in [0, particle_spacing)",
        )?;
        require((0.0..=1.0).contains(&n.collision_restitution), "numerics.collision_restitution", "must be in [0, 1]")?;
        require(
            n.pressure_gradient != GradientModel::WellBalanced
                || (n.weight == WeightModel::Wendland && n.influence_radius >= WELL_BALANCED_RADIUS * n.particle_spacing),
            "numerics.pressure_gradient",
            "'well_balanced' needs numerics.weight = \"wendland\" and an influence_radius of at least 3 particle spacings",
        )?;
        require(
            n.particle_shifting == ShiftingModel::None || n.pressure_gradient == GradientModel::WellBalanced,
            "numerics.particle_shifting",
            "'fickian' needs numerics.pressure_gradient = \"well_balanced\"",
        )?;
        require(n.artificial_viscosity.is_finite() && n.artificial_viscosity >= 0.0, "numerics.artificial_viscosity", "must be >= 0")?;
        if let Some(p) = &self.perturbation {
            require(
                p.displacement.is_finite() && p.displacement > 0.0 && p.displacement <= 0.1 * n.particle_spacing,
                "perturbation.amplitude",
                "must be > 0 and at most 0.1 (of a particle spacing)",
            )?;
        }
        require(positive(f.density), "fluid.density", "must be > 0")?;
        require(positive(f.sound_speed), "fluid.sound_speed", "must be > 0")?;
        require(f.kinematic_viscosity.is_finite() && f.kinematic_viscosity >= 0.0, "fluid.kinematic_viscosity", "must be >= 0")?;
        require(f.gravity.iter().all(|g| g.is_finite()), "fluid.gravity", "must be finite")?;
        let l0 = n.particle_spacing;
        let fits = |area: f64| area / (l0 * l0) <= MAX_SITES;
        let rect = |r: &Rect| r.x.iter().chain(&r.y).all(|v| v.is_finite()) && r.x[0] <= r.x[1] && r.y[0] <= r.y[1];
        match &self.geometry {
            GeometryConfig::Tank(tank) => {
                let t = &tank.walls;
                require(rect(t), "geometry.tank", "must be a finite box with low <= high")?;
                require(
                    t.x[1] - t.x[0] >= l0 && t.y[1] - t.y[0] >= l0,
                    "geometry.tank",
                    "must be at least one particle spacing wide and high",
                )?;
                require(fits((t.x[1] - t.x[0]) * 2.0 * (t.y[1] - t.y[0])), "geometry.tank", "spans more than 5e7 particle sites")?;
                for w in &tank.water {
                    require(
                        rect(w) && fits((w.x[1] - w.x[0]) * (w.y[1] - w.y[0])),
                        "geometry.water",
                        "must be a finite box of at most 5e7 sites",
                    )?;
                }
                for a in &tank.absorbers {
                    require(
                        a.start.is_finite() && a.end.is_finite() && a.start != a.end && a.rate.is_finite() && a.rate >= 0.0,
                        "geometry.absorbers",
                        "must span a finite, non-empty stretch, with a finite rate >= 0",
                    )?;
                }
            }
            GeometryConfig::Channel(c) => {
                require(
                    [c.length, c.sink_depth, c.back_wall_height].iter().all(|v| v.is_finite())
                        && fits((c.length + 2.0 * c.sink_depth) * (c.back_wall_height + c.slope.abs() * c.length + c.sink_depth)),
                    "geometry.channel",
                    "must span at most 5e7 particle sites",
                )?;
                for w in &c.water {
                    let r = Rect { x: w.x, y: w.y };
                    require(
                        rect(&r) && fits((w.x[1] - w.x[0]) * (w.y[1] - w.y[0])),
                        "geometry.water",
                        "must be a finite box of at most 5e7 sites",
                    )?;
                }
                require(c.length >= n.particle_spacing, "geometry.channel.length", "must be at least one spacing")?;
                if !c.profile.is_empty() {
                    let p = &c.profile;
                    require(
                        p.len() >= 2
                            && p.iter().flatten().all(|v| v.is_finite())
                            && p[0] == [0.0, 0.0]
                            && (p[p.len() - 1][0] - c.length).abs() <= 1e-9 * c.length.max(1.0)
                            && p.windows(2).all(|w| w[1][0] >= w[0][0] && w[1] != w[0])
                            && p.iter().all(|q| q[1].abs() <= c.back_wall_height + c.length + c.sink_depth),
                        "geometry.channel.profile",
                        "must run from (0, 0) to (length, n) with s never decreasing and no repeated point, within the channel's box",
                    )?;
                }
                require(c.slope.is_finite(), "geometry.channel.slope", "must be finite")?;
                require(positive(c.discharge), "geometry.channel.discharge", "must be > 0")?;
                require(c.inflow_depth >= n.particle_spacing, "geometry.channel.inflow_depth", "must be at least one spacing")?;
                require(positive(c.sink_depth), "geometry.channel.sink_depth", "must be > 0")?;
                require(c.back_wall_height >= c.inflow_depth, "geometry.channel.back_wall_height", "must be at least inflow_depth")?;
                require(
                    c.discharge / c.inflow_depth * n.time_step <= n.particle_spacing,
                    "geometry.channel.discharge",
                    "makes an inflow faster than a particle spacing a step",
                )?;
            }
        }
        for b in &self.blocks {
            require(
                [b.length, b.height, b.centroid[0], b.centroid[1], b.angle].iter().all(|v| v.is_finite()) && fits(b.length * b.height),
                "blocks",
                "a block's size, centroid and angle must be finite, its area at most 5e7 sites",
            )?;
            require(
                b.length >= n.particle_spacing && b.height >= n.particle_spacing,
                "blocks.length",
                "a block must be at least one particle spacing long and high",
            )?;
            require(positive(b.density), "blocks.density", "must be > 0")?;
            require(
                b.kinetic_friction >= 0.0 && b.static_friction >= b.kinetic_friction,
                "blocks.static_friction",
                "must be >= kinetic_friction >= 0",
            )?;
            require(b.release_time.is_finite(), "blocks.release_time", "must be finite")?;
            require(b.slip_filter_time.is_finite() && b.slip_filter_time >= 0.0, "blocks.slip_filter_time", "must be finite and >= 0")?;
        }
        let e = self.contact.restitution;
        require(e > 0.0 && e <= 1.0, "contact.restitution", "must be in (0, 1]")?;
        Ok(())
    }

    /// Acoustic Courant number c Δt / l0.
    pub fn acoustic_courant(&self) -> f64 {
        self.fluid.sound_speed * self.numerics.time_step / self.numerics.particle_spacing
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::value::{Error, StrDeserializer};

    fn round_trips<M: ModelChoice + PartialEq + std::fmt::Debug + for<'de> Deserialize<'de>>() {
        for &m in M::ALL {
            let read = M::deserialize(StrDeserializer::<Error>::new(m.name()));
            assert_eq!(read, Ok(m), "{}: the name {:?} reads as another variant", M::KEY, m.name());
        }
    }

    #[test]
    fn every_model_name_reads_as_its_variant() {
        round_trips::<GradientModel>();
        round_trips::<WeightModel>();
        round_trips::<WallPressureModel>();
        round_trips::<InitialStateModel>();
        round_trips::<RigidGradientModel>();
        round_trips::<ShiftingModel>();
        round_trips::<RigidPressureModel>();
        round_trips::<NormalForceModel>();
        round_trips::<ContactModel>();
        round_trips::<WallForceModel>();
    }
}
