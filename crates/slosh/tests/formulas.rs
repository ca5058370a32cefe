//! Each cylinder slosh formula of docs/slosh.md (NASA SP-106 ch. 6; Dodge 2000) against an independent evaluation, plus its limits.

mod common;
use clusterflex_slosh::{j1_prime_roots, slosh_model, DampingModel};
use common::{assert_rel, bessel_j, cylinder_input, j1_prime, j1_prime_root};

/// Published roots of J₁′(ξ) = 0 (10 decimals).
const PUBLISHED_ROOTS: [f64; 3] = [1.8411837813, 5.3314427735, 8.5363163663];

#[test]
fn roots_of_j1_prime_match_an_independent_bessel_evaluation() {
    let roots = j1_prime_roots(8);
    for (idx, &xi) in roots.iter().enumerate() {
        // Independent J₁′ from the integral representation vanishes at the root: |J₁′(ξ)| ≲ eps · |J₁″| ξ,
        // and J₁″(ξ) = −(1 − 1/ξ²) J₁(ξ) with |J₁(ξ)| ≤ 0.6, so 1e-14 leaves a margin of ~10.
        assert!(j1_prime(xi).abs() < 1e-14, "J1'({xi}) = {}", j1_prime(xi));
        // Root from an independent Newton iteration: both are converged to round-off (1e-15 relative).
        assert_rel("xi", xi, j1_prime_root(idx + 1), 1e-13);
    }
    for (xi, published) in roots.iter().zip(PUBLISHED_ROOTS) {
        // Published to 10 decimals: half a unit of the last place.
        assert!((xi - published).abs() < 0.6e-10, "{xi} vs {published}");
    }
    // J₀(ξ) = J₁(ξ)/ξ at a root of J₁′ (from J₁′ = J₀ − J₁/x), checked with the independent Bessel values.
    for &xi in &roots {
        assert!((bessel_j(0, xi) - bessel_j(1, xi) / xi).abs() < 1e-14);
    }
}

#[test]
fn many_roots_are_found_in_order_and_stay_accurate() {
    let roots = j1_prime_roots(200);
    assert_eq!(roots.len(), 200);
    for pair in roots.windows(2) {
        // Consecutive roots approach a spacing of π from above.
        assert!(
            pair[1] - pair[0] > 3.1 && pair[1] - pair[0] < 3.5,
            "{pair:?}"
        );
    }
    for s in [50, 120, 200] {
        // Independent Newton root; round-off of J near x ≈ 600 is a few ulps of the argument.
        assert_rel("high root", roots[s - 1], j1_prime_root(s), 1e-13);
    }
}

#[test]
fn modal_identities_of_formulas_md() {
    let roots = j1_prime_roots(1000);
    let quarter: f64 = roots
        .iter()
        .map(|xi| 2.0 / (xi * xi * (xi * xi - 1.0)))
        .sum();
    // Tail Σ_{n>1000} 2/ξ⁴ ≈ 2/(3π⁴ 1000³) ≈ 7e-12.
    assert!((quarter - 0.25).abs() < 1e-11, "{quarter}");
    let one: f64 = roots.iter().map(|xi| 2.0 / (xi * xi - 1.0)).sum();
    // Tail Σ_{n>N} 2/ξ_n² ≈ 2/(π² N) = 2.0e-4 for N = 1000; positive terms, so the partial sum is below 1.
    let tail = 2.0 / (std::f64::consts::PI.powi(2) * 1000.0);
    assert!(
        one < 1.0 && 1.0 - one < 1.1 * tail && 1.0 - one > 0.9 * tail,
        "{one}"
    );
}

#[test]
fn first_mode_matches_the_sp106_table_form() {
    // SP-106 Table 6.1 with d = 2R: m₁ = m_L d/(4.4h) tanh(3.68 h/d), ω₁² = (2a · 1.84/d) tanh(3.68 h/d),
    // and ℓ₁ = h/2 − (d/1.84) tanh(1.84 h/d).
    // The table rounds ξ₁(ξ₁² − 1) = 4.4002 to 4.4 (5e-5) and 2ξ₁ = 3.6824 to 3.68 (6.4e-4 relative);
    // the tanh argument error gives at most 6.4e-4 relative at h → 0 (tanh x ≈ x), less for deeper tanks.
    // So m₁: 5e-5 + 6.4e-4 < 1e-3; ω₁² (1.84 also in the prefactor): 2 × 6.4e-4 < 1.5e-3; ℓ₁: 1e-3 · h
    // (|d/dξ (2R/ξ) tanh(ξh/2R)| · Δξ ≤ 6.4e-4 h).
    let (radius, accel) = (1.7, 13.1);
    for depth_ratio in [0.1, 0.3, 0.7, 1.0, 2.0, 5.0] {
        let depth = depth_ratio * radius;
        let model = slosh_model(&cylinder_input(radius, depth, accel, 1)).unwrap();
        let mode = &model.modes[0];
        let d = 2.0 * radius;
        let m_l = model.liquid_mass;
        assert_rel(
            "m1",
            mode.mass,
            m_l * d / (4.4 * depth) * (3.68 * depth / d).tanh(),
            1e-3,
        );
        let omega_sq = 2.0 * accel * 1.84 / d * (3.68 * depth / d).tanh();
        assert_rel("omega1^2", mode.angular_frequency.powi(2), omega_sq, 1.5e-3);
        let ell = depth / 2.0 - d / 1.84 * (1.84 * depth / d).tanh();
        let ell_model = mode.height - model.liquid_cg_height;
        assert!(
            (ell_model - ell).abs() < 1e-3 * depth,
            "l1 {ell_model} vs {ell}"
        );
    }
}

#[test]
fn spring_pendulum_and_damping_follow_from_frequency_and_mass() {
    let (radius, depth, accel) = (2.5, 3.0, 13.1);
    let model = slosh_model(&cylinder_input(radius, depth, accel, 3)).unwrap();
    let roots = j1_prime_roots(3);
    for (mode, xi) in model.modes.iter().zip(roots) {
        // L_n = (R/ξ) coth(ξh/R), the second form in NASA SP-106 ch. 6; same quantity by another route: round-off.
        let coth = 1.0 / (xi * depth / radius).tanh();
        assert_rel("L_n", mode.pendulum_length, radius / xi * coth, 1e-13);
        // k_n = m_n ω_n²: a mass on that spring oscillates at ω_n (round-off).
        assert_rel(
            "k_n",
            (mode.stiffness / mode.mass).sqrt(),
            mode.angular_frequency,
            1e-14,
        );
        // Pendulum ω = √(a / L) (round-off).
        assert_rel(
            "pendulum",
            (accel / mode.pendulum_length).sqrt(),
            mode.angular_frequency,
            1e-14,
        );
        assert_rel(
            "hinge",
            mode.pendulum_hinge_height,
            mode.height + mode.pendulum_length,
            1e-14,
        );
        // c_n = 2 ζ m ω: the damping ratio recovered from c / (2√(k m)) (round-off).
        assert_rel(
            "zeta",
            mode.damping_coefficient / (2.0 * (mode.stiffness * mode.mass).sqrt()),
            0.005,
            1e-13,
        );
    }
    // Σ m_n L_n = m_L R²/(4h) (the static moment of the tilted free surface, ρπR⁴/4); the first three modes
    // carry Σ_{n≤3} 2/(ξ²(ξ²−1)) / (1/4) of it, the tail beyond 3 modes being below 0.2 %.
    let moment: f64 = model.modes.iter().map(|m| m.mass * m.pendulum_length).sum();
    let full = model.liquid_mass * radius * radius / (4.0 * depth);
    assert!(moment < full && moment > 0.998 * full, "{moment} vs {full}");
}

#[test]
fn deep_tank_frequency_tends_to_the_deep_water_value() {
    let (radius, accel) = (2.0, 13.1);
    let xi1 = PUBLISHED_ROOTS[0];
    // h/R = 20: tanh(36.8) = 1 − 2e-32, so the published root's 1e-10 rounding dominates.
    let model = slosh_model(&cylinder_input(radius, 20.0 * radius, accel, 1)).unwrap();
    assert_rel(
        "deep omega^2",
        model.modes[0].angular_frequency.powi(2),
        accel * xi1 / radius,
        1e-10,
    );
    // Deep tank: slosh mass fraction → 2R/(ξ(ξ²−1)h) → 0 like R/h.
    assert!(model.modes[0].mass / model.liquid_mass < 0.03);
}

#[test]
fn shallow_tank_sloshes_nearly_all_its_liquid() {
    // A statement often quoted says m₁/m_L → 1; what the formula gives is m₁/m_L → 2/(ξ₁² − 1) = 0.8369 and
    // Σ_n m_n/m_L → Σ 2/(ξ_n² − 1) = 1 (the fixed mass vanishes). Tested as it is (docs/slosh.md).
    let radius = 3.0;
    let model = slosh_model(&cylinder_input(radius, 1e-4 * radius, 13.1, 200)).unwrap();
    let xi1 = PUBLISHED_ROOTS[0];
    // tanh(x)/x = 1 − x²/3 with x = ξ₁ · 1e-4: 1.1e-8.
    assert_rel(
        "m1/mL",
        model.modes[0].mass / model.liquid_mass,
        2.0 / (xi1 * xi1 - 1.0),
        1e-7,
    );
    // 200 modes: tail of Σ 2/(ξ²−1) is 2/(π² 200) = 1e-3, plus tanh(ξ_n h/R)/(ξ_n h/R) < 1 for the
    // highest modes (ξ₂₀₀ h/R = 0.06: 1.3e-3 at most).
    let fixed_fraction = model.fixed.mass / model.liquid_mass;
    assert!(
        fixed_fraction > 0.0 && fixed_fraction < 2.5e-3,
        "{fixed_fraction}"
    );
}

#[test]
fn frequency_scales_with_the_square_root_of_acceleration() {
    let base = slosh_model(&cylinder_input(1.5, 2.0, 4.0, 3)).unwrap();
    let quadruple = slosh_model(&cylinder_input(1.5, 2.0, 16.0, 3)).unwrap();
    for (a, b) in base.modes.iter().zip(&quadruple.modes) {
        // ω ∝ √a exactly; mass and height do not depend on a (round-off).
        assert_rel(
            "omega",
            b.angular_frequency,
            2.0 * a.angular_frequency,
            1e-14,
        );
        assert_rel("mass", b.mass, a.mass, 1e-14);
        assert_rel("height", b.height, a.height, 1e-14);
        // L = a/ω² is independent of a too.
        assert_rel("L", b.pendulum_length, a.pendulum_length, 1e-14);
    }
}

#[test]
#[allow(clippy::approx_constant)] // 0.318 as published, not 1/π
fn smooth_wall_damping_matches_its_galilei_number_form() {
    // ζ₁ = 0.79 Ga^{-1/2} [1 + 0.318/sinh(1.84 h/R) (1 + (1 − h/R)/cosh(1.84 h/R))], Ga = √(a R³)/ν.
    let (radius, accel, nu) = (2.5, 13.1, 1.7e-7); // LOX-like ν
    for depth_ratio in [0.5, 1.0, 3.0] {
        let mut input = cylinder_input(radius, depth_ratio * radius, accel, 2);
        input.damping = DampingModel::SmoothWall {
            kinematic_viscosity: nu,
        };
        let model = slosh_model(&input).unwrap();
        let galilei = (accel * radius.powi(3)).sqrt() / nu;
        let x = 1.84 * depth_ratio;
        let expected = 0.79 / galilei.sqrt()
            * (1.0 + 0.318 / x.sinh() * (1.0 + (1.0 - depth_ratio) / x.cosh()));
        // Same formula rearranged: round-off.
        assert_rel("smooth wall", model.modes[0].damping_ratio, expected, 1e-13);
        // Mode 2 takes the mode-1 value (documented).
        assert_eq!(model.modes[1].damping_ratio, model.modes[0].damping_ratio);
        // Dodge (2000): smooth walls give 1e-4…1e-3; a 2.5 m LOX tank sits at the low end.
        assert!(expected > 5e-5 && expected < 1e-3, "{expected}");
    }
}

#[test]
fn ring_baffle_damping_follows_miles() {
    let (radius, depth) = (2.0, 4.0);
    let (width, baffle_depth, amplitude) = (0.2, 1.0, 0.2);
    let mut input = cylinder_input(radius, depth, 13.1, 1);
    input.damping = DampingModel::RingBaffles {
        width,
        depth_below_surface: baffle_depth,
        wave_amplitude: amplitude,
    };
    let zeta = slosh_model(&input).unwrap().modes[0].damping_ratio;
    // Blocked fraction from areas: (πR² − π(R − w)²)/(πR²) = 0.19.
    let blocked = (radius.powi(2) - (radius - width).powi(2)) / radius.powi(2);
    let expected = 2.83
        * (-4.6 * baffle_depth / radius).exp()
        * blocked.powf(1.5)
        * (amplitude / radius).sqrt();
    // Same formula, areas computed differently: round-off.
    assert_rel("Miles", zeta, expected, 1e-13);
    // Miles (1958), NASA SP-8031: ring baffles give 1–5 %; this moderately deep, narrow ring gives ~0.8 %.
    assert!(zeta > 0.005 && zeta < 0.05, "{zeta}");
    // √amplitude law: four times the amplitude doubles ζ.
    input.damping = DampingModel::RingBaffles {
        width,
        depth_below_surface: baffle_depth,
        wave_amplitude: 4.0 * amplitude,
    };
    assert_rel(
        "sqrt amplitude",
        slosh_model(&input).unwrap().modes[0].damping_ratio,
        2.0 * zeta,
        1e-13,
    );
}
