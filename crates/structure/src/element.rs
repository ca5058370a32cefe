//! The Euler–Bernoulli cubic Hermite beam element with linearly varying mass per length and stiffness.
//!
//! Local DOFs: `[w₁, θ₁, w₂, θ₂]`, w lateral displacement (m), θ = dw/dx slope (rad), nodes at the
//! element's forward (x = 0) and aft (x = h) ends.

/// 4-point Gauss–Legendre rule on [0, 1]: (abscissa, weight). Exact for polynomials of degree ≤ 7, which
/// covers linear m(x) × cubic × cubic (degree 7) in the mass matrix and linear EI(x) × linear × linear
/// (degree 3) in the stiffness matrix, so both element matrices are integrated exactly.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// Hermite shape functions N(ξ) at ξ = x/h for an element of length `h`: w(x) = N · [w₁, θ₁, w₂, θ₂].
pub fn shape(xi: f64, h: f64) -> [f64; 4] {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ]
}

/// dN/dx at ξ = x/h, 1/m for the w-entries and dimensionless for the θ-entries.
pub fn shape_slope(xi: f64, h: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [
        (-6.0 * xi + 6.0 * x2) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ]
}

/// d²N/dx² at ξ = x/h, 1/m² for the w-entries and 1/m for the θ-entries.
pub fn shape_curvature(xi: f64, h: f64) -> [f64; 4] {
    [
        (-6.0 + 12.0 * xi) / (h * h),
        (-4.0 + 6.0 * xi) / h,
        (6.0 - 12.0 * xi) / (h * h),
        (6.0 * xi - 2.0) / h,
    ]
}

/// d³N/dx³ (constant over the element), 1/m³ for the w-entries and 1/m² for the θ-entries.
pub fn shape_curvature_slope(h: f64) -> [f64; 4] {
    [
        12.0 / h.powi(3),
        6.0 / (h * h),
        -12.0 / h.powi(3),
        6.0 / (h * h),
    ]
}

/// Consistent mass matrix (kg, kg m, kg m²) of an element of length `h` (m) whose mass per length varies
/// linearly from `m1` (kg/m, forward end) to `m2` (aft end). Symmetric 4×4.
pub fn mass_matrix(h: f64, m1: f64, m2: f64) -> [[f64; 4]; 4] {
    integrate(h, |xi| m1 + (m2 - m1) * xi, |xi| shape(xi, h))
}

/// Bending stiffness matrix (N/m, N, N m) of an element of length `h` whose EI varies linearly from
/// `ei1` (N m², forward end) to `ei2`. Symmetric 4×4.
pub fn stiffness_matrix(h: f64, ei1: f64, ei2: f64) -> [[f64; 4]; 4] {
    integrate(h, |xi| ei1 + (ei2 - ei1) * xi, |xi| shape_curvature(xi, h))
}

/// ∫₀ʰ c(x) B(x) B(x)ᵀ dx by [`GAUSS4`].
fn integrate(
    h: f64,
    coefficient: impl Fn(f64) -> f64,
    b: impl Fn(f64) -> [f64; 4],
) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for (xi, w) in GAUSS4 {
        let c = coefficient(xi) * w * h;
        let bv = b(xi);
        for i in 0..4 {
            for j in 0..4 {
                out[i][j] += c * bv[i] * bv[j];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uniform element against the textbook closed form (Przemieniecki): m h/420 [156 22h 54 −13h; …]
    /// and EI/h³ [12 6h −12 6h; …]. Tolerance: a few ulps of the largest entry.
    #[test]
    fn uniform_element_matches_closed_form() {
        let (h, m, ei) = (1.7, 3.0, 5.0);
        let mm = mass_matrix(h, m, m);
        let kk = stiffness_matrix(h, ei, ei);
        let c = m * h / 420.0;
        let m_ref = [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
        ];
        let k = ei / h.powi(3);
        let k_ref = [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ];
        for i in 0..4 {
            for j in 0..4 {
                assert!((mm[i][j] - c * m_ref[i][j]).abs() < 1e-13 * c * 156.0);
                assert!((kk[i][j] - k * k_ref[i][j]).abs() < 1e-13 * k * 12.0);
            }
        }
    }
}
