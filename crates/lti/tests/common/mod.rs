//! Systems shared by the integration tests, each built from its textbook equations.
#![allow(dead_code)] // each test binary uses a subset

use clusterflex_lti::{SignalNames, StateSpace};
use faer::Mat;

/// Names `x0…`, `u0…`, `y0…` for a system of `n` states, `m` inputs and `p` outputs.
pub fn numbered_names(n: usize, m: usize, p: usize) -> SignalNames {
    let names =
        |prefix: &str, count: usize| (0..count).map(|idx| format!("{prefix}{idx}")).collect();
    SignalNames {
        states: names("x", n),
        inputs: names("u", m),
        outputs: names("y", p),
    }
}

/// Unit-mass oscillator `ẍ + 2ζω ẋ + ω² x = ω² u`, states (x, ẋ), output x:
/// transfer function `ω² / (s² + 2ζω s + ω²)`.
pub fn oscillator(omega: f64, zeta: f64) -> StateSpace {
    StateSpace::new(
        faer::mat![[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]],
        faer::mat![[0.0], [omega * omega]],
        faer::mat![[1.0, 0.0]],
        faer::mat![[0.0]],
        SignalNames::new(&["x", "v"], &["u"], &["x"]),
    )
    .unwrap()
}

/// Block-diagonal A of the 2×2 oscillator blocks `[[0, 1], [−ω², −2ζω]]`, with B = C = 0 columns.
pub fn block_diagonal_a(modes: &[(f64, f64)]) -> Mat<f64> {
    let n = 2 * modes.len();
    Mat::from_fn(n, n, |row, col| {
        let (block, r, c) = (row / 2, row % 2, col % 2);
        if col / 2 != block {
            return 0.0;
        }
        let (omega, zeta) = modes[block];
        match (r, c) {
            (0, 1) => 1.0,
            (1, 0) => -omega * omega,
            (1, 1) => -2.0 * zeta * omega,
            _ => 0.0,
        }
    })
}

/// Rigid pitch plane of an aerodynamically unstable vehicle with one bending mode seen by the
/// sensors: `θ̈ = μ θ + δ`, `η̈ = −ω_b² η − 2ζ_b ω_b η̇ + g_b δ`; outputs `theta = θ + σ η`,
/// `rate = θ̇ + σ η̇`; input `delta`. With `bending = None` only the rigid states (θ, θ̇).
pub fn rocket(mu: f64, bending: Option<Bending>) -> StateSpace {
    let n = if bending.is_some() { 4 } else { 2 };
    let mut a = Mat::zeros(n, n);
    let mut b = Mat::zeros(n, 1);
    let mut c = Mat::zeros(2, n);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = mu;
    b[(1, 0)] = 1.0;
    c[(0, 0)] = 1.0;
    c[(1, 1)] = 1.0;
    let mut states = vec!["theta", "theta_rate"];
    if let Some(mode) = bending {
        a[(2, 3)] = 1.0;
        a[(3, 2)] = -mode.omega * mode.omega;
        a[(3, 3)] = -2.0 * mode.zeta * mode.omega;
        b[(3, 0)] = mode.gain;
        c[(0, 2)] = mode.slope;
        c[(1, 3)] = mode.slope;
        states.extend(["eta", "eta_rate"]);
    }
    StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(2, 1),
        SignalNames::new(&states, &["delta"], &["theta", "rate"]),
    )
    .unwrap()
}

/// A bending mode for [`rocket`].
#[derive(Clone, Copy)]
pub struct Bending {
    /// Frequency (rad/s).
    pub omega: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Modal force per unit gimbal command.
    pub gain: f64,
    /// Sensor slope σ per unit modal coordinate.
    pub slope: f64,
}

/// Static PD attitude controller `delta = kp·theta + kd·rate` (no states).
pub fn pd(kp: f64, kd: f64) -> StateSpace {
    StateSpace::new(
        Mat::zeros(0, 0),
        Mat::zeros(0, 2),
        Mat::zeros(1, 0),
        faer::mat![[kp, kd]],
        SignalNames::new(&[], &["theta", "rate"], &["delta"]),
    )
    .unwrap()
}

/// Coefficients (descending powers) of `∏ (s − r)` over real roots and complex pairs `re ± j im`.
pub fn polynomial(real_roots: &[f64], complex_pairs: &[(f64, f64)]) -> Vec<f64> {
    let mut coefficients = vec![1.0];
    let mut multiply = |factor: &[f64]| {
        let mut product = vec![0.0; coefficients.len() + factor.len() - 1];
        for (i, p) in coefficients.iter().enumerate() {
            for (j, q) in factor.iter().enumerate() {
                product[i + j] += p * q;
            }
        }
        coefficients = product;
    };
    for &root in real_roots {
        multiply(&[1.0, -root]);
    }
    for &(re, im) in complex_pairs {
        multiply(&[1.0, -2.0 * re, re * re + im * im]);
    }
    coefficients
}

/// Relative difference `|got − expected| / |expected|`.
pub fn relative_error(got: f64, expected: f64) -> f64 {
    (got - expected).abs() / expected.abs()
}
