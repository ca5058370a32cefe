//! Roots of J₁′, the lateral-mode eigenvalues of a cylindrical tank.

/// Derivative of the Bessel function of the first kind of order 1: J₁′(x) = J₀(x) − J₁(x)/x, x > 0.
fn j1_prime(x: f64) -> f64 {
    libm::j0(x) - libm::j1(x) / x
}

/// McMahon's asymptotic estimate of the `s`-th root of J₁′ (Abramowitz & Stegun 9.5.13):
/// β − 7/(8β) with β = (s − 1/4)π; within 0.15 of the root for s = 1, closer above.
fn mcmahon_estimate(s: usize) -> f64 {
    let beta = (s as f64 - 0.25) * std::f64::consts::PI;
    beta - 7.0 / (8.0 * beta)
}

/// Half-width of the bracket about [`mcmahon_estimate`]: larger than the estimate's error (≤ 0.15)
/// and smaller than half the spacing of consecutive roots (> 3.1), so it holds exactly one root.
const BRACKET_HALF_WIDTH: f64 = 1.0;

/// The first `n_roots` positive roots ξ₁ < ξ₂ < … of J₁′(ξ) = 0 (1.8412, 5.3314, 8.5363, …).
///
/// Each root is bracketed about McMahon's asymptotic estimate and found by Newton's iteration kept
/// inside the bracket (a bisection step whenever Newton's would leave it), until the bracket or
/// the step reaches the spacing of adjacent floating-point numbers, with J₀ and J₁ from `libm`
/// (full double precision). Cost is a few Bessel evaluations per root.
pub fn j1_prime_roots(n_roots: usize) -> Vec<f64> {
    (1..=n_roots)
        .map(|s| {
            let estimate = mcmahon_estimate(s);
            safeguarded_newton(estimate - BRACKET_HALF_WIDTH, estimate + BRACKET_HALF_WIDTH)
        })
        .collect()
}

/// Root of J₁′ in [lo, hi] (a sign change): Newton steps from the midpoint, with
/// J₁″(x) = −J₁′(x)/x − (1 − 1/x²) J₁(x) from Bessel's equation, and a bisection step whenever
/// Newton's would leave the bracket; done when Newton's step is below 2 ulp of the root or the
/// bracket cannot shrink.
fn safeguarded_newton(mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = j1_prime(lo);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let j1 = libm::j1(x);
        let f = libm::j0(x) - j1 / x;
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == (f_lo < 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        let second = -f / x - (1.0 - 1.0 / (x * x)) * j1;
        let newton = x - f / second;
        if (newton - x).abs() <= 2.0 * f64::EPSILON * x.abs() {
            return newton;
        }
        x = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 2.0 * f64::EPSILON * x.abs() {
            return x;
        }
    }
    x
}
