//! Damping ratio estimates of the slosh modes.

use crate::error::{check, AllowedRange, Quantity, SloshError};
use crate::geometry::{unsupported, TankShape};
use serde::{Deserialize, Serialize};

/// How the damping ratio of the slosh modes is obtained. The published estimates are for mode 1; this
/// crate applies the mode-1 value to every mode (a per-mode override wins).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum DampingModel {
    /// A given damping ratio ζ ∈ [0, 1) for every mode.
    Given(f64),
    /// Smooth-wall viscous estimate (Stephens et al., NASA TN D-1367, as quoted by Dodge 2000):
    /// ζ = 0.79 √(ν / √(a R³)) [1 + 0.318/sinh(1.84 h/R) · (1 + (1 − h/R)/cosh(1.84 h/R))].
    /// For a sphere R and h are those of the equivalent cylinder (docs/slosh.md).
    SmoothWall {
        /// Kinematic viscosity ν of the liquid, m²/s, > 0.
        kinematic_viscosity: f64,
    },
    /// One ring baffle in a cylindrical tank (Miles 1958, as quoted in SP-106 ch. 4 and Dodge 2000 §3):
    /// ζ = 2.83 exp(−4.6 d/R) α^{3/2} √(η/R), α = 1 − (1 − w/R)² the blocked fraction of the section.
    RingBaffles {
        /// Radial width w of the ring, m, in (0, R).
        width: f64,
        /// Depth d of the ring below the undisturbed free surface, m, in [0, h].
        depth_below_surface: f64,
        /// Slosh wave amplitude η at the wall for which the (amplitude-dependent) damping is wanted, m,
        /// in (0, R].
        wave_amplitude: f64,
    },
}

/// The damping ratio every mode gets from `model` (before overrides). `radius`, `depth` are those of the
/// (equivalent) cylinder, `liquid_depth` the real depth, used for the baffle position.
pub(crate) fn damping_ratio(
    model: &DampingModel,
    shape: &TankShape,
    radius: f64,
    depth: f64,
    liquid_depth: f64,
    axial_acceleration: f64,
) -> Result<f64, SloshError> {
    let zeta = match *model {
        DampingModel::Given(zeta) => check(
            Quantity::DampingRatio,
            zeta,
            AllowedRange::closed_open(0.0, 1.0),
        )?,
        DampingModel::SmoothWall {
            kinematic_viscosity,
        } => {
            let nu = check(
                Quantity::KinematicViscosity,
                kinematic_viscosity,
                AllowedRange::POSITIVE,
            )?;
            smooth_wall(nu, axial_acceleration, radius, depth)
        }
        DampingModel::RingBaffles {
            width,
            depth_below_surface,
            wave_amplitude,
        } => {
            if !matches!(shape, TankShape::Cylinder { .. }) {
                return Err(unsupported("ring-baffle damping", shape));
            }
            let width = check(
                Quantity::BaffleWidth,
                width,
                AllowedRange::open(0.0, radius),
            )?;
            let baffle_depth = check(
                Quantity::BaffleDepth,
                depth_below_surface,
                AllowedRange::closed(0.0, liquid_depth),
            )?;
            let amplitude = check(
                Quantity::WaveAmplitude,
                wave_amplitude,
                AllowedRange::open_closed(0.0, radius),
            )?;
            ring_baffle(width, baffle_depth, amplitude, radius)
        }
    };
    check(
        Quantity::EstimatedDampingRatio,
        zeta,
        AllowedRange::closed_open(0.0, 1.0),
    )
}

// 0.318 is the published coefficient as quoted by Dodge 2000 (≈ 1/π), kept as printed.
#[allow(clippy::approx_constant)]
fn smooth_wall(nu: f64, accel: f64, radius: f64, depth: f64) -> f64 {
    let depth_ratio = depth / radius;
    let x = 1.84 * depth_ratio;
    0.79 * (nu / (accel * radius.powi(3)).sqrt()).sqrt()
        * (1.0 + 0.318 / x.sinh() * (1.0 + (1.0 - depth_ratio) / x.cosh()))
}

fn ring_baffle(width: f64, baffle_depth: f64, amplitude: f64, radius: f64) -> f64 {
    let blocked_fraction = 1.0 - (1.0 - width / radius).powi(2);
    2.83 * (-4.6 * baffle_depth / radius).exp()
        * blocked_fraction.powf(1.5)
        * (amplitude / radius).sqrt()
}
