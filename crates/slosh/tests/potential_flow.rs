//! THE KEY TEST: force and moment on a cylindrical tank in harmonic lateral translation x = X sin Ωt,
//! equivalent mechanical model against the exact linear potential-flow solution (Abramson SP-106 ch. 6,
//! Dodge 2000 ch. 3), written out here independently.
//!
//! Exact solution. Tank frame moving with the wall laterally, z up from the bottom, apparent gravity a
//! toward the bottom. Absolute velocity potential
//!   Φ = ẋ r cos θ + Σ_n A_n(t) J₁(ξ_n r/R) C_n(z) cos θ,   C_n(z) = cosh(ξ_n z/R) / cosh(ξ_n h/R),
//! satisfies ∂Φ/∂r = ẋ cos θ at the wall and ∂Φ/∂z = 0 at the bottom for any A_n (J₁′(ξ_n) = 0).
//! Linear free surface at z = h: Φ_tt + a Φ_z = 0. Expanding r = Σ b_n J₁(ξ_n r/R) on [0, R] (Dini series,
//! b_n = ∫₀ᴿ r² J₁ dr / ∫₀ᴿ r J₁² dr) gives Ä_n + ω_n² A_n = −x⃛ b_n with ω_n² = (a ξ_n/R) tanh(ξ_n h/R).
//! Pressure p = −ρ Φ_t − ρ a z (linearised Bernoulli in the axially accelerating frame; the ρ a z part has
//! no cos θ component and gives no lateral force or pitch moment; the layer between h and h + η is second
//! order). Force of the liquid on the tank along x and moment about the bottom centre (pitch, r × F):
//!   F = ∫∫ p(R, θ, z) cos θ R dθ dz,
//!   M = ∫∫ z p(R, θ, z) cos θ R dθ dz + ∫∫ r cos θ p(r, θ, 0) r dr dθ   (bottom pushed along −z).
//! The bottom term carries the weight shift of the tilted free surface ("axial load at offset").
//!
//! Truncation: the mode-n terms of F and M fall off like ξ_n⁻⁴ (b_n J₁ ~ ξ⁻², C integrals ~ ξ⁻¹, 1/ω_n²
//! ~ ξ⁻¹), so the tail after N terms falls like N⁻³. Measured here: 200 and 400 terms differ by 1e-8
//! (force) and 3e-8 (moment), so the 400-term tail is about 1/8 of that, ~4e-9: 400 terms are used.

mod common;
use clusterflex_slosh::{slosh_model, SloshModel};
use common::{bessel_j, cylinder_input, j1_prime_root};
use std::f64::consts::PI;

/// Tank and excitation of the test: R, h, a, ρ (= 1000, as in `cylinder_input`), amplitude X.
struct Case {
    radius: f64,
    depth: f64,
    accel: f64,
    amplitude: f64,
}

const DENSITY: f64 = 1000.0;

/// Exact (force, moment) amplitudes of the sin Ωt response, with `n_terms` terms of the series.
fn exact_response(case: &Case, omega: f64, roots: &[f64]) -> (f64, f64) {
    let Case {
        radius: r,
        depth: h,
        accel: a,
        amplitude: x,
    } = *case;
    let rho = DENSITY;
    let xddot = -x * omega * omega; // ẍ amplitude (sin Ωt)
                                    // Rigid part ẋ r cos θ: Φ_t = ẍ r cos θ.
    let mut force = -rho * xddot * PI * r * r * h;
    let mut moment = -rho * xddot * (PI * r * r * h * h / 2.0 + PI * r.powi(4) / 4.0);
    for &xi in roots {
        let k = xi / r;
        let j1 = bessel_j(1, xi);
        let j2 = bessel_j(2, xi);
        // ∫₀ᴿ r² J₁(kr) dr = R³ J₂(ξ)/ξ; ∫₀ᴿ r J₁²(kr) dr = (R²/2)(1 − 1/ξ²) J₁(ξ)² when J₁′(ξ) = 0.
        let r2_j1 = r.powi(3) * j2 / xi;
        let norm = r * r / 2.0 * (1.0 - 1.0 / (xi * xi)) * j1 * j1;
        let b = r2_j1 / norm;
        let omega_n_sq = a * k * (k * h).tanh();
        // x⃛ = −X Ω³ cos Ωt, so A_n = Â cos Ωt with (ω_n² − Ω²) Â = X Ω³ b, and Ȧ_n = −Ω Â sin Ωt.
        let a_hat = x * omega.powi(3) * b / (omega_n_sq - omega * omega);
        let adot = -omega * a_hat;
        let c_int = (k * h).tanh() / k; // ∫₀ʰ C dz
        let c_bottom = 1.0 / (k * h).cosh(); // C(0); → 0 without overflow trouble for large ξ h/R
                                             // ∫₀ʰ z C dz = [h sinh(kh)/k − (cosh(kh) − 1)/k²] / cosh(kh), written without cosh overflow.
        let zc_int = h * (k * h).tanh() / k - (1.0 - c_bottom) / (k * k);
        force += -rho * adot * j1 * PI * r * c_int;
        moment += -rho * adot * (j1 * PI * r * zc_int + PI * r2_j1 * c_bottom);
    }
    (force, moment)
}

/// Where the equivalent model applies each spring force to the tank, and whether it adds m_n a u_n.
#[derive(Clone, Copy)]
enum Convention {
    /// Spring at the slosh-mass height, plus the moment m_n a u_n (this crate's convention).
    HeightPlusAxialLoad,
    /// Spring force applied at height + L_n (the pendulum hinge), no m_n a u_n term.
    AtHinge,
    /// Spring at the slosh-mass height and no m_n a u_n term: wrong, must fail.
    HeightOnly,
}

/// Model (force, moment) amplitudes: the fixed mass moves with the tank (force −m₀ ẍ at z₀); each slosh
/// mass obeys m_n (ẍ + ü_n) + k_n u_n = 0, so u_n = U sin Ωt with U = Ω² X / (ω_n² − Ω²), and pulls the
/// tank with k_n u_n.
fn model_response(
    model: &SloshModel,
    case: &Case,
    omega: f64,
    convention: Convention,
) -> (f64, f64) {
    let xddot = -case.amplitude * omega * omega;
    let fixed = &model.fixed;
    let mut force = -fixed.mass * xddot;
    let mut moment = -fixed.mass * xddot * fixed.cg_height;
    for mode in &model.modes {
        let u = omega * omega * case.amplitude / (mode.angular_frequency.powi(2) - omega * omega);
        let spring = mode.stiffness * u;
        force += spring;
        moment += match convention {
            Convention::HeightPlusAxialLoad => {
                spring * mode.height + mode.mass * model.axial_acceleration * u
            }
            Convention::AtHinge => spring * mode.pendulum_hinge_height,
            Convention::HeightOnly => spring * mode.height,
        };
    }
    (force, moment)
}

fn relative(actual: f64, expected: f64) -> f64 {
    (actual - expected).abs() / expected.abs()
}

/// Model modes: 200. The model's own truncation (the slosh masses and surface-tilt moment of modes > N sit
/// in the fixed part as if rigid) also falls like N⁻³: measured 1.5e-6 of the moment at N = 60 between
/// modes 1 and 2, so ~4e-8 at N = 200.
const MODEL_MODES: usize = 200;

#[test]
fn slosh_force_and_moment_about_the_bottom_equal_potential_flow() {
    let case = Case {
        radius: 1.3,
        depth: 1.7,
        accel: 13.1,
        amplitude: 0.01,
    };
    let roots: Vec<f64> = (1..=400).map(j1_prime_root).collect();
    let model = slosh_model(&cylinder_input(
        case.radius,
        case.depth,
        case.accel,
        MODEL_MODES,
    ))
    .unwrap();
    let omega_1 = model.modes[0].angular_frequency;
    let omega_2 = model.modes[1].angular_frequency;
    // Below the first mode, and between modes 1 and 2 (geometric mean): both far from resonance.
    for omega in [0.6 * omega_1, (omega_1 * omega_2).sqrt()] {
        let (force, moment) = exact_response(&case, omega, &roots);
        let (force_200, moment_200) = exact_response(&case, omega, &roots[..200]);
        // Series convergence: the 200-term tail, ~3e-8 measured, is below 1e-7.
        assert!(
            relative(force_200, force) < 1e-7 && relative(moment_200, moment) < 1e-7,
            "series: {:e} {:e}",
            relative(force_200, force),
            relative(moment_200, moment)
        );
        // The slosh part is a large share of the response, so the comparison can fail: frozen liquid would
        // give F = m_L Ω² X, M = m_L Ω² X h/2.
        let frozen = model.liquid_mass * omega * omega * case.amplitude;
        assert!(
            relative(frozen, force) > 0.05 && relative(frozen * case.depth / 2.0, moment) > 0.05
        );

        for convention in [Convention::HeightPlusAxialLoad, Convention::AtHinge] {
            let (model_force, model_moment) = model_response(&model, &case, omega, convention);
            // 1e-6: the model's 200-mode truncation (~4e-8) plus the series tail (~4e-9), with margin.
            assert!(
                relative(model_force, force) < 1e-6,
                "force {model_force} vs {force}"
            );
            assert!(
                relative(model_moment, moment) < 1e-6,
                "moment {model_moment} vs {moment}"
            );
        }
        // Dropping the axial-load term while keeping the spring at the slosh-mass height is wrong by
        // Σ m_n a U_n: 29 % and 300 % of the moment at the two frequencies here; asserted > 1 %.
        let (_, wrong) = model_response(&model, &case, omega, Convention::HeightOnly);
        assert!(
            relative(wrong, moment) > 1e-2,
            "wrong convention {wrong} vs {moment}"
        );
    }
}

#[test]
fn one_mode_model_is_accurate_to_its_truncation() {
    // With the customary 1–3 modes the model misses modes > N; below ω₁ that error is small and shrinks
    // with N (measured: 2.8e-3 at N = 1, 5.1e-4 at N = 2, 1.7e-4 at N = 3); asserted: below 1e-2 and at
    // least halving with each added mode.
    let case = Case {
        radius: 2.5,
        depth: 5.0,
        accel: 13.1,
        amplitude: 0.01,
    };
    let roots: Vec<f64> = (1..=400).map(j1_prime_root).collect();
    let mut previous_error = f64::INFINITY;
    for n_modes in [1, 2, 3] {
        let model = slosh_model(&cylinder_input(
            case.radius,
            case.depth,
            case.accel,
            n_modes,
        ))
        .unwrap();
        let omega = 0.6 * model.modes[0].angular_frequency;
        let (_, moment) = exact_response(&case, omega, &roots);
        let (_, model_moment) =
            model_response(&model, &case, omega, Convention::HeightPlusAxialLoad);
        let error = relative(model_moment, moment);
        assert!(
            error < previous_error / 2.0 && error < 1e-2,
            "{n_modes} modes: {error:e}"
        );
        previous_error = error;
    }
}
