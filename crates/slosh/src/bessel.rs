//! Roots of J₁′, the lateral-mode eigenvalues of a cylindrical tank.

/// Derivative of the Bessel function of the first kind of order 1: J₁′(x) = J₀(x) − J₁(x)/x, x > 0.
fn j1_prime(x: f64) -> f64 {
    libm::j0(x) - libm::j1(x) / x
}

/// Grid step of the sign-change scan, 1. Consecutive roots of J₁′ are at least 3.4 apart (they approach π
/// from above), so a step of 0.25 never steps over two of them.
const SCAN_STEP: f64 = 0.25;

/// The first `n_roots` positive roots ξ₁ < ξ₂ < … of J₁′(ξ) = 0 (1.8412, 5.3314, 8.5363, …).
///
/// Found by scanning J₁′ on a grid for sign changes and bisecting each bracket to adjacent floating-point
/// numbers, with J₀ and J₁ from `libm` (full double precision). Cost is O(n_roots) Bessel evaluations.
pub fn j1_prime_roots(n_roots: usize) -> Vec<f64> {
    let mut roots = Vec::with_capacity(n_roots);
    let mut lo = 0.5; // J₁′ > 0 on (0, ξ₁) with ξ₁ ≈ 1.84
    let mut f_lo = j1_prime(lo);
    while roots.len() < n_roots {
        let hi = lo + SCAN_STEP;
        let f_hi = j1_prime(hi);
        if f_lo * f_hi <= 0.0 {
            roots.push(bisect(lo, hi, f_lo));
        }
        lo = hi;
        f_lo = f_hi;
    }
    roots
}

/// Root of J₁′ in [lo, hi] with a sign change, `f_lo` = J₁′(lo); halves until the bracket cannot shrink.
fn bisect(mut lo: f64, mut hi: f64, mut f_lo: f64) -> f64 {
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return mid;
        }
        let f_mid = j1_prime(mid);
        if f_mid == 0.0 {
            return mid;
        }
        if f_lo * f_mid < 0.0 {
            hi = mid;
        } else {
            lo = mid;
            f_lo = f_mid;
        }
    }
}
