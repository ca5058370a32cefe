//! The equivalent mechanical model: slosh modes plus a fixed part (NASA SP-106 ch. 6; Dodge 2000 ch. 3).

use crate::bessel::j1_prime_roots;
use crate::damping::{damping_ratio, DampingModel};
use crate::error::{check, AllowedRange, FixedField, ModeField, Quantity, SloshError};
use crate::geometry::{liquid_depth, rigid_liquid, sphere_cap_volume, TankShape};
use crate::pitch::{cylinder_effective_pitch_inertia, LiquidInertia};
use crate::trefftz::sphere_effective_pitch_inertia;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest number of modes one call may ask for. Roots and formulas stay accurate far beyond this; the cap
/// only bounds the work a bad input can cause.
pub const MAX_MODES: usize = 1000;

/// Everything needed to build the slosh model of one tank. All SI; heights above the tank bottom.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SloshInput {
    /// Tank shape and radius.
    pub shape: TankShape,
    /// Tank height from bottom to top, m (> 0); for a sphere it must be 2 × radius.
    pub tank_height: f64,
    /// Liquid mass, kg, in (0, density × tank volume] (for a sphere the upper end is excluded).
    pub liquid_mass: f64,
    /// Liquid density, kg/m³, > 0.
    pub density: f64,
    /// Non-gravitational axial acceleration a, m/s², > 0. It points from the bottom toward the free surface
    /// in the vehicle (thrust), so the liquid settles on the bottom under the apparent gravity a.
    pub axial_acceleration: f64,
    /// Number of lateral slosh modes, in [1, `MAX_MODES`].
    pub n_modes: usize,
    /// How the damping ratio of each mode is obtained (a per-mode override wins).
    pub damping: DampingModel,
    /// User-given values that replace derived ones.
    pub overrides: SloshOverrides,
    /// The liquid's total pitch inertia the split preserves: potential flow (default) or frozen.
    #[serde(default)]
    pub liquid_inertia: LiquidInertia,
}

/// User-given (CFD or test) values that replace the derived ones.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SloshOverrides {
    /// Per-mode values, mode 1 first; at most `n_modes` entries (missing entries derive everything).
    pub modes: Vec<ModeOverride>,
    /// Fixed-part values. Given values are used as they are, so the preservation of liquid mass, CG and
    /// pitch inertia then holds only as far as the given values are consistent.
    pub fixed: FixedOverride,
}

/// Given values of one slosh mode; `None` derives the value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ModeOverride {
    /// Natural angular frequency ω_n, rad/s, > 0; must keep the modes in increasing frequency.
    pub angular_frequency: Option<f64>,
    /// Slosh mass m_n, kg, in (0, liquid mass).
    pub mass: Option<f64>,
    /// Slosh-mass (spring attachment) height above the tank bottom, m, in [0, tank height].
    pub height: Option<f64>,
    /// Damping ratio ζ_n, in [0, 1).
    pub damping_ratio: Option<f64>,
}

/// Given values of the fixed part; `None` derives the value by preservation of the liquid totals.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FixedOverride {
    /// Fixed mass m₀, kg, in (0, liquid mass].
    pub mass: Option<f64>,
    /// Fixed-mass CG height above the tank bottom, m, in [0, tank height].
    pub cg_height: Option<f64>,
    /// Fixed-mass pitch inertia about its own CG, kg m², in [0, ∞).
    pub pitch_inertia: Option<f64>,
}

/// Whether a parameter was derived by this crate or given by the user.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParameterSource {
    /// Computed from geometry, fill and acceleration.
    Derived,
    /// Taken from [`SloshOverrides`].
    Given,
}

/// Source of each primary parameter of a mode. Stiffness, pendulum length and hinge height follow from
/// frequency, mass, height and the acceleration; the damping coefficient from damping ratio, mass and
/// frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModeSources {
    /// Source of `angular_frequency`.
    pub angular_frequency: ParameterSource,
    /// Source of `mass`.
    pub mass: ParameterSource,
    /// Source of `height`.
    pub height: ParameterSource,
    /// Source of `damping_ratio`.
    pub damping_ratio: ParameterSource,
}

/// One lateral slosh mode in spring–mass and pendulum form.
///
/// Spring–mass form: a point mass `mass` at `height` above the tank bottom, lateral displacement u_n
/// relative to the tank wall at that height, restrained by a spring `stiffness` and a dashpot
/// `damping_coefficient` attached to the tank at the same height. The model that uses it must also carry
/// the moment m_n a u_n of the slosh mass's axial load at its lateral offset (a Lagrangian model with the
/// slosh mass as a point in the accelerating vehicle does so by itself); see the crate docs.
///
/// Pendulum form: the same mass at `height`, hanging from a hinge at `pendulum_hinge_height` =
/// height + `pendulum_length`, with L_n = a/ω_n². Both forms give the same equations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SloshMode {
    /// Natural angular frequency ω_n, rad/s.
    pub angular_frequency: f64,
    /// Slosh mass m_n, kg.
    pub mass: f64,
    /// Spring constant k_n = m_n ω_n², N/m.
    pub stiffness: f64,
    /// Slosh-mass and spring-attachment height above the tank bottom, m: h/2 + ℓ_n for a cylinder.
    pub height: f64,
    /// Equivalent pendulum length L_n = a / ω_n², m.
    pub pendulum_length: f64,
    /// Pendulum hinge height above the tank bottom, height + L_n, m (may lie above the tank top).
    pub pendulum_hinge_height: f64,
    /// Damping ratio ζ_n.
    pub damping_ratio: f64,
    /// Damping coefficient c_n = 2 ζ_n m_n ω_n, N s/m.
    pub damping_coefficient: f64,
    /// Derived or given, per primary parameter.
    pub source: ModeSources,
}

/// The non-sloshing part of the liquid, rigid with the tank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixedMass {
    /// Fixed mass m₀, kg.
    pub mass: f64,
    /// CG height above the tank bottom, m (for shallow fills it can lie above the free surface).
    pub cg_height: f64,
    /// Pitch inertia about its own CG, kg m². Derived: the liquid's (potential-flow or frozen) inertia minus the parallel-axis terms
    /// of the fixed and slosh masses about the liquid CG.
    pub pitch_inertia: f64,
    /// Derived or given: mass.
    pub mass_source: ParameterSource,
    /// Derived or given: CG height.
    pub cg_height_source: ParameterSource,
    /// Derived or given: pitch inertia.
    pub pitch_inertia_source: ParameterSource,
}

/// The equivalent mechanical model of one tank's liquid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SloshModel {
    /// Liquid mass m_L, kg.
    pub liquid_mass: f64,
    /// Liquid depth h above the bottom, m.
    pub liquid_depth: f64,
    /// CG height of the (undisturbed) liquid above the bottom, m.
    pub liquid_cg_height: f64,
    /// Pitch inertia of the liquid frozen rigid, about its own CG, kg m² (cylinder m_L (3R² + h²)/12).
    /// Real liquid responds to pitching with less inertia ([`Self::effective_pitch_inertia`]).
    pub frozen_pitch_inertia: f64,
    /// The pitch inertia about the liquid CG that the split preserves (fixed part plus slosh masses as
    /// points), kg m²: the potential-flow (rigid-lid) inertia of the liquid by default (cylinder or
    /// sphere), else the frozen one (docs/slosh.md).
    pub effective_pitch_inertia: f64,
    /// The axial acceleration the model was built for, m/s².
    pub axial_acceleration: f64,
    /// Slosh modes in increasing frequency, mode 1 first.
    pub modes: Vec<SloshMode>,
    /// The fixed part.
    pub fixed: FixedMass,
}

/// Body station of a point `height` m above the tank bottom, when the body station increases aft and the
/// liquid settles aft on the bottom at `bottom_station`: station = bottom_station − height, m.
pub fn station_of_height(bottom_station: f64, height: f64) -> f64 {
    bottom_station - height
}

/// Published ω² R / a of a half-full sphere, modes 1–3 (Budiansky 1960).
const BUDIANSKY_HALF_FULL: [f64; 3] = [1.565, 5.34, 8.66];

/// The upright flat-bottom cylinder whose slosh formulas are evaluated: the tank itself, or for a sphere
/// the cylinder with the free-surface radius and the liquid volume (see docs/slosh.md).
#[derive(Debug, Clone, Copy)]
struct EquivalentCylinder {
    radius: f64,
    depth: f64,
    /// Height of its bottom above the tank bottom, m.
    bottom_height: f64,
}

fn equivalent_cylinder(shape: &TankShape, depth: f64) -> EquivalentCylinder {
    match *shape {
        TankShape::Cylinder { radius } => EquivalentCylinder {
            radius,
            depth,
            bottom_height: 0.0,
        },
        TankShape::Sphere { radius } => {
            let surface_radius_sq = depth * (2.0 * radius - depth);
            let equivalent_depth = sphere_cap_volume(radius, depth) / (PI * surface_radius_sq);
            EquivalentCylinder {
                radius: surface_radius_sq.sqrt(),
                depth: equivalent_depth,
                bottom_height: depth - equivalent_depth,
            }
        }
    }
}

/// Frequency correction factor on ω² for mode `mode_idx` (from 0): 1 for a cylinder; for a sphere the
/// ratio of Budiansky's half-full value to the equivalent cylinder's at half full (depth 2R/3, radius R),
/// for modes 1–3, and 1 beyond.
fn frequency_factor(shape: &TankShape, mode_idx: usize, xi: f64) -> f64 {
    match (shape, BUDIANSKY_HALF_FULL.get(mode_idx)) {
        (TankShape::Sphere { .. }, Some(published)) => published / (xi * (xi * 2.0 / 3.0).tanh()),
        _ => 1.0,
    }
}

/// Derived (ω², m_n / m_L, height above the equivalent bottom) of the cylinder mode with root ξ:
/// ω² = (a ξ/R) tanh(ξh/R), m_n/m_L = 2 tanh(ξh/R) / (ξ (ξ² − 1) h/R),
/// height = h/2 + ℓ_n = h − (2R/ξ) tanh(ξh/(2R)).
fn cylinder_mode(
    cylinder: &EquivalentCylinder,
    xi: f64,
    axial_acceleration: f64,
) -> (f64, f64, f64) {
    let (radius, depth) = (cylinder.radius, cylinder.depth);
    let depth_ratio = depth / radius;
    let t = (xi * depth_ratio).tanh();
    let omega_sq = axial_acceleration * xi / radius * t;
    let mass_fraction = 2.0 * t / (xi * (xi * xi - 1.0) * depth_ratio);
    let height = depth - 2.0 * radius / xi * (xi * depth_ratio / 2.0).tanh();
    (omega_sq, mass_fraction, height)
}

/// Builds the equivalent mechanical model of one tank (see the crate docs and docs/slosh.md).
///
/// Errors name the quantity, value and allowed range: bad radius, tank height, density, liquid mass
/// (empty, over-full), acceleration, `n_modes`, damping inputs, overrides, or slosh masses that leave no
/// positive fixed mass.
pub fn slosh_model(input: &SloshInput) -> Result<SloshModel, SloshError> {
    let depth = liquid_depth(
        &input.shape,
        input.tank_height,
        input.density,
        input.liquid_mass,
    )?;
    let accel = check(
        Quantity::AxialAcceleration,
        input.axial_acceleration,
        AllowedRange::POSITIVE,
    )?;
    let n_modes = input.n_modes;
    if !(1..=MAX_MODES).contains(&n_modes) {
        return Err(SloshError::OutOfRange {
            quantity: Quantity::NModes,
            value: n_modes as f64,
            allowed: AllowedRange::closed(1.0, MAX_MODES as f64),
        });
    }
    if input.overrides.modes.len() > n_modes {
        return Err(SloshError::OutOfRange {
            quantity: Quantity::ModeOverrideCount,
            value: input.overrides.modes.len() as f64,
            allowed: AllowedRange::closed(0.0, n_modes as f64),
        });
    }
    let liquid_mass = input.liquid_mass;
    let rigid = rigid_liquid(&input.shape, depth, liquid_mass);
    let cylinder = equivalent_cylinder(&input.shape, depth);
    let derived_damping = damping_ratio(
        &input.damping,
        &input.shape,
        cylinder.radius,
        cylinder.depth,
        depth,
        accel,
    )?;

    let mut modes: Vec<SloshMode> = Vec::with_capacity(n_modes);
    for (mode_idx, xi) in j1_prime_roots(n_modes).into_iter().enumerate() {
        let given = input
            .overrides
            .modes
            .get(mode_idx)
            .copied()
            .unwrap_or_default();
        let (omega_sq, mass_fraction, height) = cylinder_mode(&cylinder, xi, accel);
        let derived_omega = (omega_sq * frequency_factor(&input.shape, mode_idx, xi)).sqrt();
        let field = |field| Quantity::ModeOverride { mode_idx, field };
        let (angular_frequency, frequency_source) = pick(
            given.angular_frequency,
            derived_omega,
            field(ModeField::AngularFrequency),
            AllowedRange::POSITIVE,
        )?;
        let (mass, mass_source) = pick(
            given.mass,
            mass_fraction * liquid_mass,
            field(ModeField::Mass),
            AllowedRange::open(0.0, liquid_mass),
        )?;
        let (height, height_source) = pick(
            given.height,
            cylinder.bottom_height + height,
            field(ModeField::Height),
            AllowedRange::closed(0.0, input.tank_height),
        )?;
        let (damping_ratio, damping_source) = pick(
            given.damping_ratio,
            derived_damping,
            field(ModeField::DampingRatio),
            AllowedRange::closed_open(0.0, 1.0),
        )?;
        if let Some(previous) = modes.last() {
            if angular_frequency <= previous.angular_frequency {
                return Err(SloshError::OutOfRange {
                    quantity: field(ModeField::AngularFrequency),
                    value: angular_frequency,
                    allowed: AllowedRange::open(previous.angular_frequency, f64::INFINITY),
                });
            }
        }
        let pendulum_length = accel / (angular_frequency * angular_frequency);
        modes.push(SloshMode {
            angular_frequency,
            mass,
            stiffness: mass * angular_frequency * angular_frequency,
            height,
            pendulum_length,
            pendulum_hinge_height: height + pendulum_length,
            damping_ratio,
            damping_coefficient: 2.0 * damping_ratio * mass * angular_frequency,
            source: ModeSources {
                angular_frequency: frequency_source,
                mass: mass_source,
                height: height_source,
                damping_ratio: damping_source,
            },
        });
    }
    let effective_pitch_inertia = match (input.liquid_inertia, input.shape) {
        (LiquidInertia::PotentialFlow, TankShape::Cylinder { radius }) => {
            cylinder_effective_pitch_inertia(radius, depth, input.density)
        }
        (LiquidInertia::PotentialFlow, TankShape::Sphere { radius }) => {
            sphere_effective_pitch_inertia(radius, depth, input.density)?
        }
        (LiquidInertia::Frozen, _) => rigid.pitch_inertia,
    };
    let fixed = fixed_mass(
        &modes,
        liquid_mass,
        rigid.cg_height,
        effective_pitch_inertia,
        &input.overrides.fixed,
        input.tank_height,
    )?;
    Ok(SloshModel {
        liquid_mass,
        liquid_depth: depth,
        liquid_cg_height: rigid.cg_height,
        frozen_pitch_inertia: rigid.pitch_inertia,
        effective_pitch_inertia,
        axial_acceleration: accel,
        modes,
        fixed,
    })
}

/// The given value (checked against `allowed`) or the derived one, with its source.
fn pick(
    given: Option<f64>,
    derived: f64,
    quantity: Quantity,
    allowed: AllowedRange,
) -> Result<(f64, ParameterSource), SloshError> {
    match given {
        Some(value) => Ok((check(quantity, value, allowed)?, ParameterSource::Given)),
        None => Ok((derived, ParameterSource::Derived)),
    }
}

/// The fixed part: m₀ = m_L − Σ m_n, CG from Σ m z = m_L z̄, inertia from
/// I₀ = I_liquid − m₀ (z₀ − z̄)² − Σ m_n (z_n − z̄)² (slosh masses are points), I_liquid the effective
/// (potential-flow) or frozen inertia about the liquid CG; given values win.
fn fixed_mass(
    modes: &[SloshMode],
    liquid_mass: f64,
    liquid_cg: f64,
    liquid_inertia: f64,
    given: &FixedOverride,
    tank_height: f64,
) -> Result<FixedMass, SloshError> {
    let slosh_mass: f64 = modes.iter().map(|mode| mode.mass).sum();
    let field = Quantity::FixedOverride;
    let (mass, mass_source) = match given.mass {
        Some(value) => pick(
            Some(value),
            0.0,
            field(FixedField::Mass),
            AllowedRange::open_closed(0.0, liquid_mass),
        )?,
        None if slosh_mass < liquid_mass => (liquid_mass - slosh_mass, ParameterSource::Derived),
        None => {
            return Err(SloshError::SloshMassExceedsLiquid {
                slosh_mass,
                liquid_mass,
            })
        }
    };
    let slosh_moment: f64 = modes.iter().map(|mode| mode.mass * mode.height).sum();
    let (cg_height, cg_height_source) = pick(
        given.cg_height,
        (liquid_mass * liquid_cg - slosh_moment) / mass,
        field(FixedField::CgHeight),
        AllowedRange::closed(0.0, tank_height),
    )?;
    let slosh_inertia: f64 = modes
        .iter()
        .map(|mode| mode.mass * (mode.height - liquid_cg).powi(2))
        .sum();
    let (pitch_inertia, pitch_inertia_source) = pick(
        given.pitch_inertia,
        liquid_inertia - mass * (cg_height - liquid_cg).powi(2) - slosh_inertia,
        field(FixedField::PitchInertia),
        AllowedRange::closed_open(0.0, f64::INFINITY),
    )?;
    Ok(FixedMass {
        mass,
        cg_height,
        pitch_inertia,
        mass_source,
        cg_height_source,
        pitch_inertia_source,
    })
}
