//! The vehicle description as written in the input file (TOML or JSON), before validation.
//!
//! Every struct rejects unknown fields. Units are SI: m, kg, N, s, rad. Stations `x` are measured along
//! each body's own axis from that body's nose, positive aft. Field names follow the file format, which is
//! documented field by field in `docs/vehicle-format.md`.

use serde::Deserialize;
use std::collections::BTreeMap;

mod excitation;
mod formulation;
mod timeline;
pub use excitation::*;
pub use formulation::*;
pub use timeline::*;

/// The whole input file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Vehicle name, used in reports.
    pub name: String,
    /// Free text, ignored.
    #[serde(default)]
    pub summary: Option<String>,
    /// Free text on units, ignored (everything is SI).
    #[serde(default)]
    pub units: Option<String>,
    /// Flight time of the slice this description stands for, s (informative).
    #[serde(default)]
    pub time_slice_s: Option<f64>,
    /// One core (the first body, or the one without `side`) and any number of boosters.
    pub bodies: Vec<BodySpec>,
    /// Core–booster connections.
    #[serde(default)]
    pub connections: Vec<ConnectionSpec>,
    /// Free text, ignored.
    #[serde(default)]
    pub connections_note: Option<String>,
    /// Flight condition of the time slice.
    pub flight: FlightSpec,
    /// Free text, ignored.
    #[serde(default)]
    pub liquid_note: Option<String>,
    /// Free-text notes per field, ignored.
    #[serde(default)]
    pub field_notes: Option<BTreeMap<String, String>>,
    /// Attitude sensor stations.
    #[serde(default)]
    pub sensors: Option<SensorSpec>,
    /// Default excitation for `simulate` and `study`.
    #[serde(default)]
    pub scenario: Option<ScenarioSpec>,
    /// Finite-element mesh density.
    #[serde(default)]
    pub mesh: Option<MeshSpec>,
    /// Attitude controller.
    #[serde(default)]
    pub control: Option<ControlSpec>,
    /// Thrust-vector-control actuator.
    #[serde(default)]
    pub actuator: Option<ActuatorSpec>,
    /// The whole flight as time slices (docs/timeline.md).
    #[serde(default)]
    pub timeline: Option<TimelineSpec>,
    /// The structural formulation (finite-element or the paper's component modes).
    #[serde(default)]
    pub model: Option<ModelSpec>,
}

/// One body: the core or a booster.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique body name.
    pub name: String,
    /// +1 or −1 for a booster: the side of the core it stands on in the pitch plane; absent for the core.
    #[serde(default)]
    pub side: Option<i64>,
    /// Copy every structural field of the named booster (only `name`, `side` and `nose_at_core_x` may be given too).
    #[serde(default)]
    pub same_as: Option<String>,
    /// Core station of the booster's nose, m.
    #[serde(default)]
    pub nose_at_core_x: Option<f64>,
    /// Body length, m.
    #[serde(default)]
    pub length: Option<f64>,
    /// Free text, ignored.
    #[serde(default)]
    pub stations_note: Option<String>,
    /// Dry-structure station table.
    #[serde(default)]
    pub stations: Option<Vec<StationSpec>>,
    /// Concentrated masses.
    #[serde(default)]
    pub point_masses: Option<Vec<PointMassSpec>>,
    /// Propellant tanks.
    #[serde(default)]
    pub tanks: Option<Vec<TankSpec>>,
    /// Engines.
    #[serde(default)]
    pub engines: Option<Vec<EngineSpec>>,
    /// Distributed normal-force slope, piecewise constant.
    #[serde(default)]
    pub aero_normal_force_slope: Option<Vec<AeroSegmentSpec>>,
    /// A booster's kinematics at its connections: `pin` (default) or `chord` (the paper's eq. 20).
    #[serde(default)]
    pub kinematics: Option<KinematicsSpec>,
}

/// How a booster moves at its connections (docs/structure.md).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum KinematicsSpec {
    /// Lateral displacement tied at each connection, slopes free.
    Pin,
    /// The paper's eqs. 2–3, 20: the booster follows the chord between its forward- and aft-most
    /// connection points, plus its own motion with zero displacement and slope there.
    Chord,
}

/// A station of the dry structure; values vary linearly to the next station, a repeated `x` is a step.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// Station, m from the body's nose.
    pub x: f64,
    /// Mass per length, kg/m.
    pub m: f64,
    /// Bending stiffness, N m².
    #[serde(rename = "EI")]
    pub ei: f64,
    /// Outer radius of the load-carrying shell, m (optional; given at every station of a body or at
    /// none). Used only for the equivalent axial line load.
    #[serde(default)]
    pub radius: Option<f64>,
}

/// A concentrated mass.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// Name, for reports.
    pub name: String,
    /// Station, m.
    pub x: f64,
    /// Mass, kg.
    pub m: f64,
    /// Pitch moment of inertia about its own centre, kg m².
    #[serde(rename = "J", default)]
    pub j: f64,
}

/// Tank shape.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum TankShapeSpec {
    /// Upright cylinder with flat bottom.
    #[default]
    Cylinder,
    /// Sphere of the given radius; `bottom − top` must equal the diameter.
    Sphere,
}

/// A propellant tank. Exactly one of `liquid_mass` and `fill_fraction` is given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Unique tank name.
    pub name: String,
    /// Shape (default cylinder).
    #[serde(default)]
    pub shape: TankShapeSpec,
    /// Station of the forward end, m.
    pub top: f64,
    /// Station of the aft end (where the liquid settles), m.
    pub bottom: f64,
    /// Inner radius, m.
    pub radius: f64,
    /// Liquid density, kg/m³.
    pub density: f64,
    /// Liquid mass, kg.
    #[serde(default)]
    pub liquid_mass: Option<f64>,
    /// Filled share of the tank volume, 0 < f ≤ 1.
    #[serde(default)]
    pub fill_fraction: Option<f64>,
    /// Slosh settings and overrides.
    #[serde(default)]
    pub slosh: Option<SloshSpec>,
}

/// Slosh settings of one tank; every value given here replaces the derived one.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SloshSpec {
    /// Number of lateral slosh modes (default 1).
    #[serde(default)]
    pub n_modes: Option<usize>,
    /// Damping ratio of every mode (default `flight.slosh_damping_ratio`).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Kinematic viscosity, m²/s: use the smooth-wall damping estimate.
    #[serde(default)]
    pub kinematic_viscosity: Option<f64>,
    /// Ring baffles: use the Miles (1958) estimate.
    #[serde(default)]
    pub ring_baffle: Option<RingBaffleSpec>,
    /// Per-mode overrides, mode 1 first.
    #[serde(default)]
    pub modes: Vec<SloshModeSpec>,
    /// The liquid's pitch inertia with slosh on: `potential-flow` (default) or `frozen`.
    #[serde(default)]
    pub liquid_inertia: Option<LiquidInertiaSpec>,
}

/// The liquid's pitch inertia with slosh on (docs/slosh.md).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LiquidInertiaSpec {
    /// Potential flow: the liquid does not turn with a pitching tank.
    PotentialFlow,
    /// The liquid frozen rigid.
    Frozen,
}

/// A ring baffle in a cylindrical tank.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RingBaffleSpec {
    /// Radial width of the ring, m.
    pub width: f64,
    /// Depth of the baffle below the free surface, m.
    pub depth_below_surface: f64,
    /// Slosh wave amplitude at the wall the damping is quoted for, m (Miles' estimate depends on it).
    pub wave_amplitude: f64,
}

/// Given values for one slosh mode.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SloshModeSpec {
    /// Natural frequency, Hz.
    #[serde(default)]
    pub frequency_hz: Option<f64>,
    /// Slosh mass, kg.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Body station of the slosh mass, m.
    #[serde(default)]
    pub station: Option<f64>,
    /// Damping ratio.
    #[serde(default)]
    pub damping_ratio: Option<f64>,
}

/// An engine.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Name.
    pub name: String,
    /// Gimbal (thrust application) station, m.
    pub x: f64,
    /// Thrust, N.
    pub thrust: f64,
    /// Whether the engine takes the thrust-vector-control command.
    #[serde(default)]
    pub gimbaled: bool,
    /// Mass of the gimballed part, kg, when modelled separately (tail-wags-dog); not also in `point_masses`.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Pitch inertia of the gimballed part about the gimbal, kg m².
    #[serde(default)]
    pub inertia: Option<f64>,
    /// Distance of the gimballed part's CG aft of the gimbal, m.
    #[serde(default)]
    pub cg_offset: Option<f64>,
}

/// Constant normal-force slope on [x0, x1].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSegmentSpec {
    /// Start station, m.
    pub x0: f64,
    /// End station, m.
    pub x1: f64,
    /// dC_Nα/dx, 1/(rad m), referenced to `flight.reference_area`.
    #[serde(rename = "dCNa_dx")]
    pub dcna_dx: f64,
}

/// Connection type.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum ConnectionTypeSpec {
    /// Shared lateral displacement, independent rotations (a pin).
    #[default]
    Rigid,
    /// Lateral spring and damper.
    Elastic,
}

/// A core–booster connection.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    /// Unique name (B1, H1 …).
    pub name: String,
    /// Core station, m.
    pub core_x: f64,
    /// Booster name.
    pub booster: String,
    /// Booster station, m.
    pub booster_x: f64,
    /// `rigid` (default) or `elastic`.
    #[serde(rename = "type", default)]
    pub kind: ConnectionTypeSpec,
    /// Lateral stiffness, N/m (needed for `elastic`).
    #[serde(default)]
    pub lateral_stiffness: Option<f64>,
    /// Lateral damping, N s/m.
    #[serde(default)]
    pub lateral_damping: Option<f64>,
    /// Rotational spring between the two bodies' slopes, N m/rad.
    #[serde(default)]
    pub rotational_stiffness: Option<f64>,
}

/// Flight condition of the time slice.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightSpec {
    /// Dynamic pressure, Pa.
    pub dynamic_pressure: f64,
    /// Airspeed, m/s.
    pub velocity: f64,
    /// Mach number.
    pub mach: f64,
    /// Aerodynamic reference area, m².
    pub reference_area: f64,
    /// Non-gravitational axial acceleration (thrust minus drag over mass), m/s².
    pub axial_acceleration: f64,
    /// Free text, ignored.
    #[serde(default)]
    pub axial_acceleration_note: Option<String>,
    /// Modal damping ratio of the bending modes.
    pub structural_damping_ratio: f64,
    /// Default slosh damping ratio.
    pub slosh_damping_ratio: f64,
    /// Flight-path angle from the local horizontal, rad (default π/2 − 0.6, used only by gravity in the nonlinear form).
    #[serde(default)]
    pub flight_path_angle: Option<f64>,
    /// Gravitational acceleration, m/s² (default 9.80665).
    #[serde(default)]
    pub gravity: Option<f64>,
}

/// Sensor stations on the core.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Core station of the attitude sensor (inertial measurement unit), m.
    pub imu_core_x: f64,
    /// Core station of the rate gyro, m (default: `imu_core_x`).
    #[serde(default)]
    pub rate_gyro_core_x: Option<f64>,
}

/// The excitation of `simulate` and `study`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Simulated time, s.
    pub duration: f64,
    /// Output step, s.
    pub output_step: f64,
    /// Wind gust.
    #[serde(default)]
    pub gust: Option<GustSpec>,
    /// Initial conditions.
    #[serde(default)]
    pub initial: Option<InitialSpec>,
    /// A rectangular gimbal command pulse.
    #[serde(default)]
    pub gimbal_pulse: Option<PulseSpec>,
    /// A rectangular lateral force at a station.
    #[serde(default)]
    pub force_impulse: Option<ForceImpulseSpec>,
    /// The structural excitations of the study (`simulate` ignores them).
    #[serde(default)]
    pub study: Option<StudyExcitationsSpec>,
}

/// Gust shape.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
pub enum GustShapeSpec {
    /// w = w₀ (1 − cos(2π (t − start)/duration)) / 2 on [start, start + duration].
    #[serde(rename = "1-cosine")]
    OneMinusCosine,
    /// w = w₀ from `start` on.
    #[serde(rename = "step")]
    Step,
    /// Linear interpolation in `table`.
    #[serde(rename = "table")]
    Table,
}

/// A lateral wind gust, positive toward +y.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// Shape.
    pub shape: GustShapeSpec,
    /// Peak velocity, m/s (1-cosine, step).
    #[serde(default)]
    pub peak_velocity: Option<f64>,
    /// Start time, s.
    #[serde(default)]
    pub start: Option<f64>,
    /// Duration, s (1-cosine).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Rows of [time s, velocity m/s], time increasing (table).
    #[serde(default)]
    pub table: Option<Vec<[f64; 2]>>,
}

/// Initial conditions; all default to zero.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Pitch angle, rad.
    #[serde(default)]
    pub pitch: Option<f64>,
    /// Pitch rate, rad/s.
    #[serde(default)]
    pub pitch_rate: Option<f64>,
    /// Elastic modal coordinates.
    #[serde(default)]
    pub modal: Vec<ModalInitialSpec>,
    /// Slosh coordinates.
    #[serde(default)]
    pub slosh: Vec<SloshInitialSpec>,
}

/// Initial value of one elastic modal coordinate (mass-normalized, √kg m).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalInitialSpec {
    /// Elastic mode number, from 1.
    pub mode: usize,
    /// Coordinate, √kg m.
    #[serde(default)]
    pub displacement: f64,
    /// Coordinate rate, √kg m/s.
    #[serde(default)]
    pub velocity: f64,
}

/// Initial displacement of one slosh mass relative to its tank.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SloshInitialSpec {
    /// Tank name.
    pub tank: String,
    /// Slosh mode number, from 1.
    #[serde(default = "one")]
    pub mode: usize,
    /// Lateral displacement, m.
    #[serde(default)]
    pub displacement: f64,
    /// Lateral velocity, m/s.
    #[serde(default)]
    pub velocity: f64,
}

fn one() -> usize {
    1
}

/// A rectangular pulse.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulseSpec {
    /// Start, s.
    pub start: f64,
    /// Duration, s.
    pub duration: f64,
    /// Amplitude, rad.
    pub amplitude: f64,
}

/// Mesh density.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Elements per metre of body length.
    #[serde(default)]
    pub elements_per_metre: Option<f64>,
    /// Smallest number of elements per body.
    #[serde(default)]
    pub min_elements_per_body: Option<usize>,
}

/// Controller kind.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ControlKindSpec {
    /// Proportional–derivative on attitude and rate.
    Pd,
    /// Open loop.
    Off,
}

/// Attitude controller.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Kind (default pd).
    #[serde(default)]
    pub kind: Option<ControlKindSpec>,
    /// Gimbal angle per attitude error, rad/rad.
    #[serde(default)]
    pub attitude_gain: Option<f64>,
    /// Gimbal angle per rate error, rad/(rad/s) = s.
    #[serde(default)]
    pub rate_gain: Option<f64>,
    /// Bending filter on the controller output: polynomial coefficients in s, highest power first.
    #[serde(default)]
    pub filter: Option<FilterSpec>,
}

/// A rational transfer function num(s)/den(s).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// Numerator coefficients, highest power first.
    pub numerator: Vec<f64>,
    /// Denominator coefficients, highest power first.
    pub denominator: Vec<f64>,
}

/// Gimbal actuator.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// First-order lag time constant, s.
    #[serde(default)]
    pub time_constant: Option<f64>,
    /// Rate limit, rad/s (nonlinear simulation only).
    #[serde(default)]
    pub rate_limit: Option<f64>,
    /// Position limit, rad (nonlinear simulation only).
    #[serde(default)]
    pub position_limit: Option<f64>,
}
