//! Tank geometry: capacity, liquid depth from mass or fill, CG and rigid pitch inertia of the liquid.

use crate::error::{check, AllowedRange, Quantity, SloshError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Tank shape. Heights are measured from the tank bottom (the end the liquid settles on) toward the free
/// surface, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TankShape {
    /// Upright circular cylinder with a flat bottom; inner radius, m.
    Cylinder {
        /// Inner radius, m, > 0.
        radius: f64,
    },
    /// Sphere; inner radius, m. The tank height must be 2 × radius.
    Sphere {
        /// Inner radius, m, > 0.
        radius: f64,
    },
}

impl TankShape {
    /// Inner radius, m.
    pub fn radius(&self) -> f64 {
        match *self {
            TankShape::Cylinder { radius } | TankShape::Sphere { radius } => radius,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            TankShape::Cylinder { .. } => "cylindrical",
            TankShape::Sphere { .. } => "spherical",
        }
    }
}

/// Relative tolerance on `tank_height == 2 radius` for a sphere: round-off of a height computed from
/// stations (a few ulps of the stations), far below any physical difference.
const SPHERE_HEIGHT_RTOL: f64 = 1e-9;

/// Validates radius and tank height and returns the tank volume, m³ (cylinder π R² H; sphere 4/3 π R³).
pub fn tank_volume(shape: &TankShape, tank_height: f64) -> Result<f64, SloshError> {
    let radius = check(Quantity::Radius, shape.radius(), AllowedRange::POSITIVE)?;
    check(Quantity::TankHeight, tank_height, AllowedRange::POSITIVE)?;
    match shape {
        TankShape::Cylinder { .. } => Ok(PI * radius * radius * tank_height),
        TankShape::Sphere { .. } => {
            let diameter = 2.0 * radius;
            let tol = SPHERE_HEIGHT_RTOL * diameter;
            check(
                Quantity::TankHeight,
                tank_height,
                AllowedRange::closed(diameter - tol, diameter + tol),
            )?;
            Ok(4.0 / 3.0 * PI * radius.powi(3))
        }
    }
}

/// Liquid mass, kg, of a tank filled to `fill_fraction` ∈ (0, 1] of its volume (for a sphere (0, 1)).
pub fn liquid_mass_from_fill(
    shape: &TankShape,
    tank_height: f64,
    density: f64,
    fill_fraction: f64,
) -> Result<f64, SloshError> {
    let volume = tank_volume(shape, tank_height)?;
    let density = check(Quantity::Density, density, AllowedRange::POSITIVE)?;
    let allowed = match shape {
        TankShape::Cylinder { .. } => AllowedRange::open_closed(0.0, 1.0),
        TankShape::Sphere { .. } => AllowedRange::open(0.0, 1.0),
    };
    let fill_fraction = check(Quantity::FillFraction, fill_fraction, allowed)?;
    Ok(fill_fraction * volume * density)
}

/// Liquid depth h above the tank bottom, m, for `liquid_mass` kg of liquid of `density` kg/m³ settled on
/// the bottom. Errors: bad radius, height or density; empty tank (mass ≤ 0); over-full tank (mass above
/// density × volume; for a sphere also exactly full, which leaves no free surface).
pub fn liquid_depth(
    shape: &TankShape,
    tank_height: f64,
    density: f64,
    liquid_mass: f64,
) -> Result<f64, SloshError> {
    let volume = tank_volume(shape, tank_height)?;
    let density = check(Quantity::Density, density, AllowedRange::POSITIVE)?;
    let capacity_mass = density * volume;
    let liquid_mass = check(
        Quantity::LiquidMass,
        liquid_mass,
        AllowedRange::open(f64::NEG_INFINITY, f64::INFINITY),
    )?;
    if liquid_mass <= 0.0 {
        return Err(SloshError::EmptyTank {
            liquid_mass,
            capacity_mass,
        });
    }
    let radius = shape.radius();
    match shape {
        TankShape::Cylinder { .. } if liquid_mass <= capacity_mass => {
            Ok((liquid_mass / (density * PI * radius * radius)).min(tank_height))
        }
        TankShape::Sphere { .. } if liquid_mass < capacity_mass => {
            Ok(sphere_depth(radius, liquid_mass / density))
        }
        _ => Err(SloshError::OverFullTank {
            liquid_mass,
            capacity_mass,
            close: if matches!(shape, TankShape::Cylinder { .. }) {
                ']'
            } else {
                ')'
            },
        }),
    }
}

/// Volume of a spherical cap of height h in a sphere of radius R: π h² (3R − h) / 3, m³.
pub(crate) fn sphere_cap_volume(radius: f64, depth: f64) -> f64 {
    PI * depth * depth * (3.0 * radius - depth) / 3.0
}

/// Depth of a cap of given volume (0 < V < 4/3 π R³): bisection on [0, 2R], where the cap volume is
/// monotone, until the bracket cannot shrink (round-off).
fn sphere_depth(radius: f64, volume: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 2.0 * radius);
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return mid;
        }
        if sphere_cap_volume(radius, mid) < volume {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// Mass properties of the frozen (rigid) liquid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidLiquid {
    /// CG height above the bottom, m.
    pub cg_height: f64,
    /// Pitch inertia about the CG (axis normal to the tank axis), kg m².
    pub pitch_inertia: f64,
}

/// CG and pitch inertia of the rigid liquid column of depth h.
/// Cylinder: h/2 and m (3R² + h²)/12. Sphere (cap of height h, section radius² r²(z) = 2Rz − z²):
/// z̄ = h (8R − 3h) / (4 (3R − h)) and I = ρ π ∫₀ʰ r² (r²/4 + (z − z̄)²) dz, a degree-4 polynomial
/// integrated exactly by 3-point Gauss–Legendre.
pub(crate) fn rigid_liquid(shape: &TankShape, depth: f64, liquid_mass: f64) -> RigidLiquid {
    let radius = shape.radius();
    match shape {
        TankShape::Cylinder { .. } => RigidLiquid {
            cg_height: depth / 2.0,
            pitch_inertia: liquid_mass * (3.0 * radius * radius + depth * depth) / 12.0,
        },
        TankShape::Sphere { .. } => {
            let cg_height = depth * (8.0 * radius - 3.0 * depth) / (4.0 * (3.0 * radius - depth));
            let density = liquid_mass / sphere_cap_volume(radius, depth);
            let integrand = |z: f64| {
                let r2 = 2.0 * radius * z - z * z;
                r2 * (r2 / 4.0 + (z - cg_height).powi(2))
            };
            let nodes = [-(0.6f64.sqrt()), 0.0, 0.6f64.sqrt()];
            let weights = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
            let half = depth / 2.0;
            let integral: f64 = nodes
                .iter()
                .zip(weights)
                .map(|(t, w)| w * integrand(half * (1.0 + t)))
                .sum::<f64>()
                * half;
            RigidLiquid {
                cg_height,
                pitch_inertia: density * PI * integral,
            }
        }
    }
}

/// The error for a feature that a shape does not support.
pub(crate) fn unsupported(feature: &'static str, shape: &TankShape) -> SloshError {
    SloshError::Unsupported {
        feature,
        shape: shape.name(),
    }
}
