//! The rigid-lid (Stokes–Zhukovsky) pitch inertia of liquid in an axisymmetric container by a Ritz–Trefftz
//! method, derived in docs/slosh.md ("Spherical tank: potential-flow pitch inertia").
//!
//! The container pitches at unit rate about the transverse axis through the point of its axis at height
//! z_a (heights from the bottom, ρ the distance from the axis, x = ρ cos θ). The wall, the bottom and the lid
//! move with velocity (z − z_a, 0, −x); the liquid's velocity potential is Φ = cos θ F(ρ, z), harmonic, with
//! ∂Φ/∂n = cos θ g on the boundary, g = (z − z_a) n_ρ − ρ n_z. Its inertia about the axis is
//! I = ρ_L ∮ Φ ∂Φ/∂n dS (twice the kinetic energy per unit rate squared).
//!
//! Trial functions are harmonic by construction (Trefftz): the solid harmonics of azimuthal order 1,
//! r^l P_l¹(cos ϑ) cos θ about a point of the axis inside the liquid's extent (regular), and
//! r^−(l+1) P_l¹(cos ϑ) cos θ about a point of the axis above the lid, outside the liquid (singular), which
//! resolve the lid of a nearly full sphere. The Ritz equations of the minimum of ½∫|∇Φ|² − ∮ Φ ∂Φ/∂n are
//! A c = b, A_ij = ∮ u_i ∂u_j/∂n dS (Green's identity: the energy inner product of harmonic functions, a
//! boundary integral), b_i = ∮ u_i g dS, integrated by Gauss–Legendre quadrature on each piece of the
//! meridian; then I = ρ_L bᵀA⁻¹b. The Ritz value rises to the exact one as the basis grows (a lower bound for
//! every basis, and nondecreasing for nested bases).

use crate::error::SloshError;
use faer::{Col, Mat, Side};
use gauss_quad::legendre::GaussLegendre;
use std::f64::consts::PI;
use std::num::NonZeroUsize;

/// The liquid, axisymmetric about the tank axis; depths from the bottom, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LiquidRegion {
    /// A flat-bottom upright cylinder of `radius` filled to `depth` (> 0) and closed by a lid there.
    Cylinder {
        /// Radius, m, > 0.
        radius: f64,
        /// Liquid depth, m, > 0.
        depth: f64,
    },
    /// A sphere of `radius` filled to `depth` ∈ (0, 2R) above its lowest point and closed by a lid there.
    SphericalCap {
        /// Radius, m, > 0.
        radius: f64,
        /// Liquid depth, m, in (0, 2R).
        depth: f64,
    },
    /// A spheroid full of liquid, semi-axes `equatorial` (normal to the tank axis) and `polar` (along it),
    /// its lowest point at height 0 (no lid): its closed form (docs/slosh.md) is the solver's check.
    FullSpheroid {
        /// Equatorial semi-axis, m, > 0.
        equatorial: f64,
        /// Polar semi-axis, m, > 0.
        polar: f64,
    },
}

/// Sizes of the Trefftz basis: regular harmonics l = 1 … `regular` and singular ones l = 1 … `singular`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrefftzTerms {
    /// Regular solid harmonics about the middle of the liquid column, ≥ 1 (l = 1 is the translation).
    pub regular: usize,
    /// Singular solid harmonics about a point above the lid, ≥ 0.
    pub singular: usize,
}

/// The basis of [`sphere_effective_pitch_inertia`]: 60 regular and 40 singular harmonics (a few ms). The
/// tests (tests/sphere_pitch_inertia.rs) measure it against 120 + 80 terms: within 1e-6 of the frozen
/// inertia over fills h/2R = 0.02 … 0.98.
pub const SPHERE_TREFFTZ_TERMS: TrefftzTerms = TrefftzTerms {
    regular: 60,
    singular: 40,
};

/// Gauss–Legendre points per piece of the meridian beyond the basis size: the integrands are polynomials
/// (lid, cylinder) or trigonometric polynomials (spherical wall) of the basis' degree, so the points
/// exceed half that degree by a margin; the tests compare with twice the points.
const EXTRA_QUADRATURE_POINTS: usize = 60;

/// Eigenvalues of the Jacobi-scaled Ritz matrix below this fraction of the largest are dropped (the solve
/// is the Ritz solve on the rest of the basis): the scaled entries carry rounding of a few 1e-16 times the
/// number of quadrature points, so smaller eigenvalues are not resolved.
const EIGENVALUE_CUTOFF: f64 = 1e-13;

/// The potential-flow pitch inertia about the liquid CG (kg m²) of liquid of `density` (kg/m³) in a sphere
/// of `radius` (m) filled to `depth` ∈ (0, 2R) (m): the rigid-lid inertia, which is what the liquid has when
/// every slosh mass moves with the tank (docs/slosh.md).
///
/// # Errors
/// As [`rigid_lid_pitch_inertia`].
pub fn sphere_effective_pitch_inertia(
    radius: f64,
    depth: f64,
    density: f64,
) -> Result<f64, SloshError> {
    let cg_height = depth * (8.0 * radius - 3.0 * depth) / (4.0 * (3.0 * radius - depth));
    rigid_lid_pitch_inertia(
        &LiquidRegion::SphericalCap { radius, depth },
        density,
        cg_height,
        SPHERE_TREFFTZ_TERMS,
    )
}

/// The rigid-lid potential-flow pitch inertia (kg m²) of liquid of `density` (kg/m³) filling `region`, about
/// the transverse axis through the point of the tank axis at `axis_height` (m above the bottom), by the
/// Ritz–Trefftz method of the module docs with `terms` harmonics.
///
/// # Errors
/// [`SloshError::RitzNotFinite`] when the region's dimensions make the Ritz matrix non-finite;
/// [`SloshError::RitzNoConvergence`] when the eigensolver of the Ritz matrix does not converge.
///
/// # Panics
/// If `terms.regular` is 0 (the basis needs the translation).
pub fn rigid_lid_pitch_inertia(
    region: &LiquidRegion,
    density: f64,
    axis_height: f64,
    terms: TrefftzTerms,
) -> Result<f64, SloshError> {
    assert!(terms.regular >= 1, "the basis needs the translation");
    let points = boundary_points(
        region,
        terms.regular + terms.singular + EXTRA_QUADRATURE_POINTS,
    );
    let basis = Basis::of(region, terms, &points);
    let n = terms.regular + terms.singular;
    // Columns per quadrature point: weighted values w u_i, and normal derivatives ∂u_i/∂n.
    let mut weighted = Mat::<f64>::zeros(n, points.len());
    let mut normal = Mat::<f64>::zeros(n, points.len());
    let mut data = Col::<f64>::zeros(points.len());
    let mut values = vec![(0.0, 0.0, 0.0); n];
    for (k, p) in points.iter().enumerate() {
        basis.evaluate(p.rho, p.z, &mut values);
        for (i, &(u, d_rho, d_z)) in values.iter().enumerate() {
            weighted[(i, k)] = p.weight * u;
            normal[(i, k)] = d_rho * p.n_rho + d_z * p.n_z;
        }
        data[k] = (p.z - axis_height) * p.n_rho - p.rho * p.n_z;
    }
    let matrix = &weighted * normal.transpose();
    let rhs = &weighted * &data;
    ritz_value(&matrix, &rhs).map(|value| density * value)
}

/// bᵀA⁻¹b for the symmetric part of A, Jacobi-scaled, on the eigenvectors above [`EIGENVALUE_CUTOFF`].
fn ritz_value(matrix: &Mat<f64>, rhs: &Col<f64>) -> Result<f64, SloshError> {
    let n = rhs.nrows();
    let scale: Vec<f64> = (0..n).map(|i| 1.0 / matrix[(i, i)].abs().sqrt()).collect();
    let scaled = Mat::from_fn(n, n, |i, j| {
        0.5 * (matrix[(i, j)] + matrix[(j, i)]) * scale[i] * scale[j]
    });
    let rhs: Vec<f64> = (0..n).map(|i| rhs[i] * scale[i]).collect();
    if !(rhs.iter().all(|v| v.is_finite()) && scaled.is_all_finite()) {
        return Err(SloshError::RitzNotFinite { size: n });
    }
    let eigen = scaled
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| SloshError::RitzNoConvergence { size: n })?;
    let (values, vectors) = (eigen.S().column_vector(), eigen.U());
    let largest = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok((0..n)
        .filter(|&k| values[k] > EIGENVALUE_CUTOFF * largest)
        .map(|k| {
            let projection: f64 = (0..n).map(|i| vectors[(i, k)] * rhs[i]).sum();
            projection.powi(2) / values[k]
        })
        .sum())
}

/// A quadrature point of the meridian: position, outward unit normal and weight π ρ ds (the ∫cos²θ dθ = π of
/// the azimuth included), m².
#[derive(Debug, Clone, Copy)]
struct BoundaryPoint {
    rho: f64,
    z: f64,
    n_rho: f64,
    n_z: f64,
    weight: f64,
}

/// Gauss–Legendre points with `n` nodes on every piece of the region's meridian (bottom, wall, lid).
fn boundary_points(region: &LiquidRegion, n: usize) -> Vec<BoundaryPoint> {
    let rule = GaussLegendre::new(NonZeroUsize::new(n).expect("n ≥ 1"));
    let on = |a: f64, b: f64| -> Vec<(f64, f64)> {
        let half = 0.5 * (b - a);
        rule.iter()
            .map(|(t, w)| (a + half * (1.0 + t), half * w))
            .collect()
    };
    let disc = |z: f64, radius: f64, n_z: f64| {
        on(0.0, radius)
            .into_iter()
            .map(move |(rho, w)| BoundaryPoint {
                rho,
                z,
                n_rho: 0.0,
                n_z,
                weight: PI * rho * w,
            })
    };
    match *region {
        LiquidRegion::Cylinder { radius, depth } => {
            let wall = on(0.0, depth).into_iter().map(|(z, w)| BoundaryPoint {
                rho: radius,
                z,
                n_rho: 1.0,
                n_z: 0.0,
                weight: PI * radius * w,
            });
            wall.chain(disc(0.0, radius, -1.0))
                .chain(disc(depth, radius, 1.0))
                .collect()
        }
        LiquidRegion::SphericalCap { radius, depth } => {
            // Polar angle ϑ from the upward axis about the centre (height R): wetted for ϑ ∈ [ϑ_lid, π].
            let lid_angle = ((depth - radius) / radius).clamp(-1.0, 1.0).acos();
            let wall = on(lid_angle, PI).into_iter().map(|(angle, w)| {
                let (s, c) = angle.sin_cos();
                BoundaryPoint {
                    rho: radius * s,
                    z: radius * (1.0 + c),
                    n_rho: s,
                    n_z: c,
                    weight: PI * radius * s * radius * w,
                }
            });
            wall.chain(disc(depth, lid_radius(radius, depth), 1.0))
                .collect()
        }
        LiquidRegion::FullSpheroid { equatorial, polar } => on(0.0, PI)
            .into_iter()
            .map(|(angle, w)| {
                // ρ = a sin ϑ, z = c (1 + cos ϑ); outward normal ∝ (c sin ϑ, a cos ϑ), ds = |(a cos ϑ, −c sin ϑ)| dϑ.
                let (s, c) = angle.sin_cos();
                let speed = (equatorial * c).hypot(polar * s);
                BoundaryPoint {
                    rho: equatorial * s,
                    z: polar * (1.0 + c),
                    n_rho: polar * s / speed,
                    n_z: equatorial * c / speed,
                    weight: PI * equatorial * s * speed * w,
                }
            })
            .collect(),
    }
}

/// Radius of the lid (the free surface) of a sphere of `radius` filled to `depth`: √(h(2R − h)), m.
fn lid_radius(radius: f64, depth: f64) -> f64 {
    (depth * (2.0 * radius - depth)).max(0.0).sqrt()
}

/// The Trefftz basis: expansion points on the axis and their length scales.
struct Basis {
    terms: TrefftzTerms,
    /// Height of the regular harmonics' origin (the middle of the liquid column), m.
    regular_origin: f64,
    /// The largest distance from it to the boundary, m: the regular harmonics are O(1) on the liquid.
    regular_scale: f64,
    /// Height of the singular harmonics' origin, above the lid by half the lid radius, m.
    singular_origin: f64,
    /// Their length scale, the lid radius, m.
    singular_scale: f64,
}

impl Basis {
    fn of(region: &LiquidRegion, terms: TrefftzTerms, points: &[BoundaryPoint]) -> Basis {
        let (depth, lid) = match *region {
            LiquidRegion::Cylinder { radius, depth } => (depth, radius),
            LiquidRegion::SphericalCap { radius, depth } => (depth, lid_radius(radius, depth)),
            LiquidRegion::FullSpheroid { equatorial, polar } => (2.0 * polar, equatorial),
        };
        let regular_origin = depth / 2.0;
        let regular_scale = points
            .iter()
            .map(|p| p.rho.hypot(p.z - regular_origin))
            .fold(0.0, f64::max);
        Basis {
            terms,
            regular_origin,
            regular_scale,
            singular_origin: depth + lid / 2.0,
            singular_scale: lid,
        }
    }

    /// (u, ∂u/∂ρ, ∂u/∂z) of every basis function at (ρ, z), regular first.
    fn evaluate(&self, rho: f64, z: f64, out: &mut [(f64, f64, f64)]) {
        let (regular, singular) = out.split_at_mut(self.terms.regular);
        solid_harmonics(rho, z - self.regular_origin, self.regular_scale, regular);
        solid_harmonics(rho, z - self.singular_origin, self.singular_scale, singular);
        let (x, y) = (
            rho / self.singular_scale,
            (z - self.singular_origin) / self.singular_scale,
        );
        let r2 = x * x + y * y;
        for (index, value) in singular.iter_mut().enumerate() {
            *value = kelvin_transformed(*value, index + 1, x, y, r2, self.singular_scale);
        }
    }
}

/// The regular solid harmonics S_l = r^l P_l¹(cos ϑ) of order 1 (without the Condon–Shortley sign), l = 1 …
/// out.len(), in the scaled coordinates (ρ/L, z/L), and their derivatives in ρ and z (per m): S_1 = x and
/// l S_{l+1} = (2l + 1) y S_l − (l + 1) r² S_{l−1} (the Legendre recurrence times r^{l+1}).
fn solid_harmonics(rho: f64, z: f64, scale: f64, out: &mut [(f64, f64, f64)]) {
    let (x, y) = (rho / scale, z / scale);
    let r2 = x * x + y * y;
    let (mut previous, mut current) = ((0.0, 0.0, 0.0), (x, 1.0, 0.0));
    for (index, value) in out.iter_mut().enumerate() {
        *value = (current.0, current.1 / scale, current.2 / scale);
        let l = (index + 1) as f64;
        let (s, sx, sy) = current;
        let (p, px, py) = previous;
        let next = (
            ((2.0 * l + 1.0) * y * s - (l + 1.0) * r2 * p) / l,
            ((2.0 * l + 1.0) * y * sx - (l + 1.0) * (2.0 * x * p + r2 * px)) / l,
            ((2.0 * l + 1.0) * (s + y * sy) - (l + 1.0) * (2.0 * y * p + r2 * py)) / l,
        );
        previous = current;
        current = next;
    }
}

/// The singular harmonic T_l = S_l / r^{2l+1} (Kelvin's transform of S_l) and its derivatives per m, from S_l
/// and its derivatives per m at the scaled point (x, y), r² = x² + y².
fn kelvin_transformed(
    (s, s_rho, s_z): (f64, f64, f64),
    l: usize,
    x: f64,
    y: f64,
    r2: f64,
    scale: f64,
) -> (f64, f64, f64) {
    let power = -(2.0 * l as f64 + 1.0) / 2.0;
    let factor = r2.powf(power);
    let d_factor = power * factor / r2 * 2.0 / scale;
    (
        s * factor,
        s_rho * factor + s * d_factor * x,
        s_z * factor + s * d_factor * y,
    )
}
