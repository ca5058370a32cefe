//! The liquid the structure carries with slosh off: every tank's liquid frozen rigid.

use clusterflex_model::{liquid_section_inertia, TankShape, Vehicle};
use clusterflex_structure::{
    element_target, profile_centroid, profile_mass, profile_span, shortest_element, LiquidLoad,
    LiquidPoint,
};

/// Every tank's liquid frozen: settled aft, uniformly spread over its column (cylinder), or following the
/// sphere's section π(R² − z²) in 8 linear pieces rescaled to the exact liquid mass; plus the
/// cross-sections' own pitch inertia (m_L R²/4 for a cylinder) at the column's centroid, so the frozen
/// liquid has the rigid-liquid inertia that the slosh split preserves.
pub fn frozen_liquid(vehicle: &Vehicle) -> Vec<LiquidLoad> {
    let shortest = shortest_element(vehicle);
    vehicle
        .tanks()
        .map(|(body, t)| {
            let top = t.liquid_surface_station();
            let profile = match t.shape {
                TankShape::Cylinder if t.bottom <= top => vec![(t.bottom, 0.0), (t.bottom, 0.0)],
                TankShape::Cylinder => {
                    let d = t.liquid_mass / (t.bottom - top);
                    vec![(top, d), (t.bottom, d)]
                }
                TankShape::Sphere => {
                    // One piece per element of the mesh (at least 8), so that the frozen sphere's CG and
                    // inertia converge to the exact ones of `mass_properties` as the mesh is refined
                    // (second order: a linear interpolant of the quadratic section); no piece shorter
                    // than two of the shortest elements, so that the pieces' ends stay nodes.
                    let piece = element_target(vehicle, body).max(2.0 * shortest);
                    let n_pieces = (((t.bottom - top) / piece).ceil() as usize).max(8);
                    sphere_profile(t.radius, t.density, top, t.bottom, t.liquid_mass, n_pieces)
                }
            };
            let centroid = profile_centroid(&profile);
            // A column too short for its ends to differ is carried as a point mass.
            let point_mass = if profile_span(&profile) > 0.0 {
                0.0
            } else {
                t.liquid_mass
            };
            LiquidLoad {
                body,
                tank: t.name.clone(),
                profile,
                point: Some(LiquidPoint {
                    station: centroid,
                    mass: point_mass,
                    pitch_inertia: liquid_section_inertia(t),
                }),
            }
        })
        .collect()
}

/// A sphere's liquid column from `top` to `bottom` as `n_pieces` linear pieces of its section
/// ρ π (R² − (x − x_c)²), rescaled to `mass`.
fn sphere_profile(
    radius: f64,
    density: f64,
    top: f64,
    bottom: f64,
    mass: f64,
    n_pieces: usize,
) -> Vec<(f64, f64)> {
    let centre = bottom - radius;
    let mut rows: Vec<(f64, f64)> = (0..=n_pieces)
        .map(|i| {
            let x = top + (bottom - top) * i as f64 / n_pieces as f64;
            let d =
                density * std::f64::consts::PI * (radius * radius - (x - centre).powi(2)).max(0.0);
            (x, d)
        })
        .collect();
    let approx = profile_mass(&rows);
    if approx > 0.0 {
        rows.iter_mut().for_each(|r| r.1 *= mass / approx);
    }
    rows
}
