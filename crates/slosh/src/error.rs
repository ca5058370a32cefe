//! Typed errors that name the quantity, its value and the allowed range.

use std::fmt;

/// Which input quantity an error is about. `Display` gives the field path inside [`crate::SloshInput`]
/// (e.g. `overrides.modes[0].mass`), so a caller can prefix its own path (file, tank).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Quantity {
    /// Tank radius, m.
    Radius,
    /// Tank height, m.
    TankHeight,
    /// Liquid density, kg/m³.
    Density,
    /// Liquid mass, kg.
    LiquidMass,
    /// Fill fraction by volume, 1.
    FillFraction,
    /// Axial acceleration, m/s².
    AxialAcceleration,
    /// Number of slosh modes.
    NModes,
    /// Given damping ratio of `DampingModel::Given`.
    DampingRatio,
    /// Kinematic viscosity of `DampingModel::SmoothWall`, m²/s.
    KinematicViscosity,
    /// Ring-baffle width, m.
    BaffleWidth,
    /// Ring-baffle depth below the free surface, m.
    BaffleDepth,
    /// Slosh wave amplitude at the wall used by the ring-baffle estimate, m.
    WaveAmplitude,
    /// A damping ratio produced by a damping estimate (outside the range where it means anything).
    EstimatedDampingRatio,
    /// Number of per-mode overrides.
    ModeOverrideCount,
    /// One field of a per-mode override; `mode_idx` counts from 0 (mode 1 is index 0).
    ModeOverride {
        /// Index of the mode, from 0.
        mode_idx: usize,
        /// Which field.
        field: ModeField,
    },
    /// One field of the fixed-mass override.
    FixedOverride(FixedField),
}

/// A per-mode overridable parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeField {
    /// Natural angular frequency, rad/s.
    AngularFrequency,
    /// Slosh mass, kg.
    Mass,
    /// Spring attachment / slosh-mass height above the tank bottom, m.
    Height,
    /// Damping ratio.
    DampingRatio,
}

/// A fixed-mass overridable parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixedField {
    /// Fixed mass, kg.
    Mass,
    /// Fixed-mass CG height above the tank bottom, m.
    CgHeight,
    /// Fixed-mass pitch inertia about its own CG, kg m².
    PitchInertia,
}

impl fmt::Display for ModeField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ModeField::AngularFrequency => "angular_frequency",
            ModeField::Mass => "mass",
            ModeField::Height => "height",
            ModeField::DampingRatio => "damping_ratio",
        })
    }
}

impl fmt::Display for FixedField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FixedField::Mass => "mass",
            FixedField::CgHeight => "cg_height",
            FixedField::PitchInertia => "pitch_inertia",
        })
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Quantity::Radius => f.write_str("shape.radius"),
            Quantity::TankHeight => f.write_str("tank_height"),
            Quantity::Density => f.write_str("density"),
            Quantity::LiquidMass => f.write_str("liquid_mass"),
            Quantity::FillFraction => f.write_str("fill_fraction"),
            Quantity::AxialAcceleration => f.write_str("axial_acceleration"),
            Quantity::NModes => f.write_str("n_modes"),
            Quantity::DampingRatio => f.write_str("damping.given"),
            Quantity::KinematicViscosity => f.write_str("damping.kinematic_viscosity"),
            Quantity::BaffleWidth => f.write_str("damping.width"),
            Quantity::BaffleDepth => f.write_str("damping.depth_below_surface"),
            Quantity::WaveAmplitude => f.write_str("damping.wave_amplitude"),
            Quantity::EstimatedDampingRatio => f.write_str("estimated damping ratio"),
            Quantity::ModeOverrideCount => f.write_str("overrides.modes.len()"),
            Quantity::ModeOverride { mode_idx, field } => {
                write!(f, "overrides.modes[{mode_idx}].{field}")
            }
            Quantity::FixedOverride(field) => write!(f, "overrides.fixed.{field}"),
        }
    }
}

/// The allowed range of a quantity, the one range type of the workspace (its `Display` writes the
/// ends as Rust prints an `f64`: `(0, inf)`, `[0, 1)`).
pub use clusterflex_range::AllowedRange;

/// Everything that can go wrong when building a slosh model or laying its fixed part on a beam.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SloshError {
    /// A quantity is outside its allowed range (includes NaN and infinities).
    #[error("{quantity} = {value} is outside the allowed range {allowed}")]
    OutOfRange {
        /// Which quantity.
        quantity: Quantity,
        /// The offending value (SI).
        value: f64,
        /// The allowed range (SI).
        allowed: AllowedRange,
    },
    /// The tank holds no liquid (liquid mass ≤ 0).
    #[error("empty tank: liquid_mass = {liquid_mass} kg, allowed (0, {capacity_mass}] kg")]
    EmptyTank {
        /// The given liquid mass, kg.
        liquid_mass: f64,
        /// Density × tank volume, kg.
        capacity_mass: f64,
    },
    /// The liquid does not fit in the tank (for a sphere: fills it completely, leaving no free surface).
    #[error("over-full tank: liquid_mass = {liquid_mass} kg, allowed (0, {capacity_mass}{close} kg (density × tank volume)")]
    OverFullTank {
        /// The given liquid mass, kg.
        liquid_mass: f64,
        /// Density × tank volume, kg.
        capacity_mass: f64,
        /// `]` when a completely full tank is allowed (cylinder), `)` when not (sphere).
        close: char,
    },
    /// The slosh masses (given or derived) leave no positive fixed mass.
    #[error("slosh masses sum to {slosh_mass} kg, allowed (0, {liquid_mass}) kg so that the fixed mass stays positive")]
    SloshMassExceedsLiquid {
        /// Sum of the slosh masses, kg.
        slosh_mass: f64,
        /// Liquid mass, kg.
        liquid_mass: f64,
    },
    /// A feature is not available for the tank shape.
    #[error("{feature} is not available for a {shape} tank")]
    Unsupported {
        /// What was asked for.
        feature: &'static str,
        /// Tank shape name.
        shape: &'static str,
    },
    /// The fixed part has a negative pitch inertia about its CG (possible only with overrides), so it cannot
    /// be laid on a beam with non-negative line density and point inertia.
    #[error("fixed pitch inertia = {pitch_inertia} kg m^2 about its CG, allowed [0, inf): check the mode height overrides")]
    NegativeFixedInertia {
        /// The fixed pitch inertia, kg m².
        pitch_inertia: f64,
    },
    /// The potential-flow pitch inertia's Ritz matrix has a non-finite entry (a region with non-finite
    /// dimensions).
    #[error("the potential-flow pitch inertia's {size} x {size} Ritz matrix has a non-finite entry (the liquid region's dimensions must be finite)")]
    RitzNotFinite {
        /// Size of the Ritz matrix (the number of trial functions).
        size: usize,
    },
    /// The symmetric eigensolver of the potential-flow pitch inertia's Ritz matrix did not converge.
    #[error("the potential-flow pitch inertia's {size} x {size} Ritz eigenproblem did not converge (the eigensolver reached its iteration limit)")]
    RitzNoConvergence {
        /// Size of the Ritz matrix (the number of trial functions).
        size: usize,
    },
}

/// `Ok(value)` if `allowed` contains it, else the [`SloshError::OutOfRange`] naming it.
pub(crate) fn check(
    quantity: Quantity,
    value: f64,
    allowed: AllowedRange,
) -> Result<f64, SloshError> {
    if allowed.contains(value) {
        Ok(value)
    } else {
        Err(SloshError::OutOfRange {
            quantity,
            value,
            allowed,
        })
    }
}
