//! How the fixed part of the liquid is laid on a beam model.

use crate::error::SloshError;
use crate::model::SloshModel;
use serde::{Deserialize, Serialize};

/// Which representation [`fixed_beam_layout`] chose. Each one reproduces the fixed mass, CG and pitch
/// inertia exactly; they differ in how much of the mass is spread over the column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LayoutKind {
    /// All the fixed mass is on the linear line density; the point inertia is ≥ 0.
    Linear,
    /// The linear shape alone would carry more pitch inertia than the fixed part has (deep tanks): a share
    /// of the mass is lumped as a point mass at the fixed CG, the point inertia is 0.
    LinearPlusPoint,
    /// The fixed CG lies outside the middle third of the column (shallow tanks), where no non-negative
    /// linear density can put it: all the fixed mass is a point mass with the point inertia at the CG.
    Point,
}

/// The fixed part of a tank's liquid as beam loads: a linear line density over the liquid column (height
/// 0 at the bottom to `column_length` at the free surface), a point mass and a point pitch inertia at the
/// fixed CG. Line densities, point mass and point inertia are all ≥ 0, and together have exactly the fixed
/// mass, CG height and pitch inertia (about the CG) of [`crate::FixedMass`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixedBeamLayout {
    /// Length of the column, the liquid depth, m.
    pub column_length: f64,
    /// Line density at the tank bottom (height 0), kg/m, ≥ 0.
    pub line_density_bottom: f64,
    /// Line density at the free surface (height `column_length`), kg/m, ≥ 0.
    pub line_density_surface: f64,
    /// Point mass at `point_height`, kg, ≥ 0.
    pub point_mass: f64,
    /// Height of the point mass and point inertia above the bottom: the fixed CG, m.
    pub point_height: f64,
    /// Point pitch inertia at `point_height`, kg m², ≥ 0. The line density contributes the rest,
    /// ∫ q(s) (s − z₀)² ds, which a beam carries through its translational mass.
    pub point_pitch_inertia: f64,
    /// The representation used.
    pub kind: LayoutKind,
}

/// Lays the fixed part of `model` on a beam (see [`FixedBeamLayout`] and [`LayoutKind`]).
///
/// With z₀ = fixed CG, h = depth, c = z₀/h: a linear density with mass m₀ and CG z₀ is
/// q_bottom = (2m₀/h)(2 − 3c), q_surface = (2m₀/h)(3c − 1), non-negative only for c ∈ [1/3, 2/3].
/// Its pitch inertia about z₀ is I_line = ∫₀ʰ q (s − z₀)² ds. If I_line ≤ I₀ the point inertia is
/// I₀ − I_line; otherwise the line density is scaled by I₀/I_line and the rest of the mass is a point mass
/// at z₀. Outside the middle third, everything is a point mass with inertia I₀ at z₀.
///
/// Error: [`SloshError::NegativeFixedInertia`] if I₀ < 0 (only possible with overrides).
pub fn fixed_beam_layout(model: &SloshModel) -> Result<FixedBeamLayout, SloshError> {
    let fixed = &model.fixed;
    let depth = model.liquid_depth;
    if fixed.pitch_inertia < 0.0 {
        return Err(SloshError::NegativeFixedInertia {
            pitch_inertia: fixed.pitch_inertia,
        });
    }
    let point_only = FixedBeamLayout {
        column_length: depth,
        line_density_bottom: 0.0,
        line_density_surface: 0.0,
        point_mass: fixed.mass,
        point_height: fixed.cg_height,
        point_pitch_inertia: fixed.pitch_inertia,
        kind: LayoutKind::Point,
    };
    let cg_fraction = fixed.cg_height / depth;
    if !(1.0 / 3.0..=2.0 / 3.0).contains(&cg_fraction) {
        return Ok(point_only);
    }
    let scale = 2.0 * fixed.mass / depth;
    let q_bottom = (scale * (2.0 - 3.0 * cg_fraction)).max(0.0);
    let q_surface = (scale * (3.0 * cg_fraction - 1.0)).max(0.0);
    let line_inertia = linear_density_inertia(q_bottom, q_surface, depth, fixed.cg_height);
    if line_inertia <= fixed.pitch_inertia {
        return Ok(FixedBeamLayout {
            line_density_bottom: q_bottom,
            line_density_surface: q_surface,
            point_mass: 0.0,
            point_pitch_inertia: fixed.pitch_inertia - line_inertia,
            kind: LayoutKind::Linear,
            ..point_only
        });
    }
    let line_share = fixed.pitch_inertia / line_inertia;
    Ok(FixedBeamLayout {
        line_density_bottom: line_share * q_bottom,
        line_density_surface: line_share * q_surface,
        point_mass: (1.0 - line_share) * fixed.mass,
        point_pitch_inertia: 0.0,
        kind: LayoutKind::LinearPlusPoint,
        ..point_only
    })
}

/// ∫₀ʰ q(s) (s − z)² ds for q linear from `q_bottom` at 0 to `q_surface` at h (t = s − z, exact).
fn linear_density_inertia(q_bottom: f64, q_surface: f64, depth: f64, about: f64) -> f64 {
    let slope = (q_surface - q_bottom) / depth;
    let (t_lo, t_hi) = (-about, depth - about);
    // q = (q_bottom + slope·about) + slope·t on t ∈ [t_lo, t_hi].
    let q_at_about = q_bottom + slope * about;
    q_at_about * (t_hi.powi(3) - t_lo.powi(3)) / 3.0 + slope * (t_hi.powi(4) - t_lo.powi(4)) / 4.0
}
