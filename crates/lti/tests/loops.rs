//! Loop margins against hand-computed values, and the Nyquist count against closed-loop poles.

mod common;

use clusterflex_lti::{
    adaptive_grid, feedback, margins, margins_sampled, nyquist_closed_loop_unstable_count,
    nyquist_closed_loop_unstable_count_sampled, poles, series, siso, AxisSamples, Complex64,
    GainMarginKind, LoopMargins, LtiError, Siso, StateSpace,
};
use common::{pd, polynomial, relative_error, rocket, Bending};

/// A deliberately coarse grid (10 points per decade): refinement, not the grid, sets the accuracy.
fn coarse_grid() -> Vec<f64> {
    (0..=50)
        .map(|k| 0.01 * 10f64.powf(k as f64 / 10.0))
        .collect()
}

/// Refined crossings: the Illinois bracket is ≤ 1e-12·ω wide, so crossing frequencies are good to
/// ~1e-12 relative and margins to |d margin/dω|·1e-12·ω; 1e-9 is the bound used below.
const CROSSING_TOLERANCE: f64 = 1e-9;

/// The margins of `numerator/denominator` on the coarse grid, by [`margins`] and by
/// [`margins_sampled`] from the caller's samples, which must be the same to the bit.
fn loop_margins(numerator: &[f64], denominator: &[f64]) -> LoopMargins {
    let open_loop = StateSpace::from_transfer_function(numerator, denominator, "e", "y").unwrap();
    let channel = siso(&open_loop, 0, 0).unwrap();
    let grid = coarse_grid();
    let result = margins(|omega| channel.response(omega), &grid).unwrap();
    let samples: Vec<_> = grid.iter().map(|&w| channel.response(w).unwrap()).collect();
    let sampled = margins_sampled(|omega| channel.response(omega), &grid, &samples).unwrap();
    assert_eq!(sampled, result);
    result
}

#[test]
fn margins_of_k_over_s_s_plus_1_s_plus_2() {
    for gain in [2.0, 4.0] {
        // L = K / (s³ + 3s² + 2s)
        let result = loop_margins(&[gain], &[1.0, 3.0, 2.0, 0.0]);
        // Im L = 0 where 2ω − ω³ = 0: ω = √2, where L = −K/6
        assert_eq!(result.gain_margins.len(), 1);
        let crossing = result.gain_margins[0];
        assert!(relative_error(crossing.omega, 2.0_f64.sqrt()) < CROSSING_TOLERANCE);
        assert!((crossing.margin_db - 20.0 * (6.0 / gain).log10()).abs() < CROSSING_TOLERANCE);
        assert_eq!(crossing.kind, GainMarginKind::High);
        // |L| = 1 where x(x + 1)(x + 4) = K² with x = ω²: Newton on the cubic
        let mut x: f64 = 1.0;
        for _ in 0..50 {
            x -= (x * (x + 1.0) * (x + 4.0) - gain * gain) / (3.0 * x * x + 10.0 * x + 4.0);
        }
        let crossover = x.sqrt();
        let phase_margin =
            90.0 - crossover.atan().to_degrees() - (crossover / 2.0).atan().to_degrees();
        assert_eq!(result.phase_margins.len(), 1);
        assert!(relative_error(result.phase_margins[0].omega, crossover) < CROSSING_TOLERANCE);
        assert!((result.phase_margins[0].margin_deg - phase_margin).abs() < CROSSING_TOLERANCE);
    }
}

#[test]
fn phase_margin_of_k_over_s_s_plus_1() {
    // |L| = 1 where ω²(ω² + 1) = 1: ω² = (√5 − 1)/2; phase margin 90° − atan ω
    let result = loop_margins(&[1.0], &[1.0, 1.0, 0.0]);
    let crossover = ((5.0_f64.sqrt() - 1.0) / 2.0).sqrt();
    assert_eq!(result.phase_margins.len(), 1);
    assert!(relative_error(result.phase_margins[0].omega, crossover) < CROSSING_TOLERANCE);
    let expected = 90.0 - crossover.atan().to_degrees();
    assert!((result.phase_margins[0].margin_deg - expected).abs() < CROSSING_TOLERANCE);
    assert!((expected - 51.827).abs() < 1e-3); // the textbook value
                                               // the phase tends to −180° only at infinite frequency: no phase crossover
    assert!(result.gain_margins.is_empty());
}

#[test]
fn conditionally_stable_loop_has_a_low_and_a_high_gain_margin() {
    // L = K (s + 1)² / (s³ (s/10 + 1)²): phase −270° + 2 atan ω − 2 atan(ω/10) = −180° where
    // tan(atan ω − atan(ω/10)) = 1, i.e. ω² − 9ω + 10 = 0: ω = (9 ∓ √41)/2
    let gain = 2.0;
    let denominator = [0.01, 0.2, 1.0, 0.0, 0.0, 0.0];
    let result = loop_margins(&[gain, 2.0 * gain, gain], &denominator);
    let magnitude = |w: f64| gain * (1.0 + w * w) / (w.powi(3) * (1.0 + w * w / 100.0));
    let roots = [(9.0 - 41.0_f64.sqrt()) / 2.0, (9.0 + 41.0_f64.sqrt()) / 2.0];
    assert_eq!(result.gain_margins.len(), 2);
    for (crossing, (root, kind)) in result.gain_margins.iter().zip(
        roots
            .into_iter()
            .zip([GainMarginKind::Low, GainMarginKind::High]),
    ) {
        assert!(relative_error(crossing.omega, root) < CROSSING_TOLERANCE);
        assert!((crossing.margin_db + 20.0 * magnitude(root).log10()).abs() < CROSSING_TOLERANCE);
        assert_eq!(crossing.kind, kind);
    }
    assert!(result.gain_margins[0].margin_db < -6.0 && result.gain_margins[1].margin_db > 6.0);
}

#[test]
fn unstable_vehicle_with_actuator_lag_has_its_low_gain_margin_at_dc() {
    // L = (kp + kd s) / ((s² − μ)(τ s + 1)²): L(0) = −kp/μ; the phase
    // −180° + atan(kd ω/kp) − 2 atan(τω) returns to −180° where ω² = (1 − 2τ kp/kd)/τ²
    let (mu, kp, kd, tau): (f64, f64, f64, f64) = (1.0, 2.0, 1.0, 0.1);
    let denominator: Vec<f64> = polynomial(&[-1.0 / tau, -1.0 / tau, mu.sqrt(), -mu.sqrt()], &[])
        .iter()
        .map(|coefficient| coefficient * tau * tau)
        .collect();
    let result = loop_margins(&[kd, kp], &denominator);
    assert_eq!(result.gain_margins.len(), 2);
    let dc = result.gain_margins[0];
    assert_eq!(dc.omega, 0.0);
    assert!((dc.margin_db + 20.0 * (kp / mu).log10()).abs() < 1e-12); // exact arithmetic at s = 0
    assert_eq!(dc.kind, GainMarginKind::Low);
    let high = result.gain_margins[1];
    let omega = ((1.0 - 2.0 * tau * kp / kd) / (tau * tau)).sqrt();
    let magnitude = (kp * kp + kd * kd * omega * omega).sqrt()
        / ((omega * omega + mu) * (1.0 + (tau * omega).powi(2)));
    assert!(relative_error(high.omega, omega) < CROSSING_TOLERANCE);
    assert!((high.margin_db + 20.0 * magnitude.log10()).abs() < CROSSING_TOLERANCE);
    assert_eq!(high.kind, GainMarginKind::High);
}

/// The loop transfer from the gimbal command back to itself, "delta" to "delta".
fn delta_loop(open_loop: &StateSpace) -> Siso {
    siso(
        open_loop,
        open_loop.input_index("delta").unwrap(),
        open_loop.output_index("delta").unwrap(),
    )
    .unwrap()
}

/// Nyquist count of `L = series(plant, controller)` and the count of right-half-plane poles of
/// `feedback(plant, controller)`.
fn nyquist_and_poles(plant: &StateSpace, controller: &StateSpace, grid: &[f64]) -> (i32, i32) {
    let open_loop = series(plant, controller).unwrap();
    let channel = delta_loop(&open_loop);
    let open_loop_poles = poles(&open_loop).unwrap();
    let count = nyquist_closed_loop_unstable_count(|s| channel.transfer(s), &open_loop_poles, grid)
        .unwrap();
    let closed_loop_poles = poles(&feedback(plant, controller).unwrap()).unwrap();
    // the comparison is meaningful only away from marginal stability
    assert!(closed_loop_poles.iter().all(|pole| pole.re.abs() > 1e-6));
    let unstable = closed_loop_poles
        .iter()
        .filter(|pole| pole.re > 0.0)
        .count() as i32;
    (count.closed_loop_unstable, unstable)
}

#[test]
fn nyquist_count_matches_poles_for_an_unstable_rigid_vehicle_under_pd() {
    let mu = 4.0;
    let plant = rocket(mu, None);
    // characteristic polynomial s² + kd s + (kp − μ): RHP roots 0, 1, 2 for these gains
    for (kp, kd, expected) in [(8.0, 2.0, 0), (2.0, 2.0, 1), (8.0, -1.0, 2), (6.0, 0.5, 0)] {
        let (nyquist, from_poles) = nyquist_and_poles(&plant, &pd(kp, kd), &coarse_grid());
        assert_eq!(
            (nyquist, from_poles),
            (expected, expected),
            "kp {kp}, kd {kd}"
        );
        let closed = poles(&feedback(&plant, &pd(kp, kd)).unwrap()).unwrap();
        let product = closed[0].re * closed[1].re - closed[0].im * closed[1].im;
        let sum = closed[0].re + closed[1].re;
        // roots of s² + kd s + (kp − μ): sum −kd, product kp − μ (round-off on O(10) numbers)
        assert!((sum + kd).abs() < 1e-12 && (product - (kp - mu)).abs() < 1e-12);
    }
}

#[test]
fn nyquist_count_matches_poles_with_an_integrator_and_a_triple_integrator() {
    let loops: [(&[f64], &[f64]); 2] = [
        (&[1.0], &[1.0, 3.0, 2.0, 0.0]),
        (&[1.0, 2.0, 1.0], &[0.01, 0.2, 1.0, 0.0, 0.0, 0.0]),
    ];
    let mut seen = [false, false];
    for (numerator, denominator) in loops {
        for gain in [0.3, 2.0, 3.0, 10.0, 30.0] {
            let scaled: Vec<f64> = numerator.iter().map(|value| gain * value).collect();
            let controller =
                StateSpace::from_transfer_function(&scaled, denominator, "y", "delta").unwrap();
            let plant = StateSpace::from_transfer_function(&[1.0], &[1.0], "delta", "y").unwrap();
            let open_loop = series(&plant, &controller).unwrap();
            let channel = siso(&open_loop, 0, 0).unwrap();
            let open_loop_poles = poles(&open_loop).unwrap();
            let count = nyquist_closed_loop_unstable_count(
                |s| channel.transfer(s),
                &open_loop_poles,
                &coarse_grid(),
            )
            .unwrap();
            let closed = poles(&feedback(&plant, &controller).unwrap()).unwrap();
            let unstable = closed.iter().filter(|pole| pole.re > 0.0).count() as i32;
            assert_eq!(
                count.closed_loop_unstable, unstable,
                "gain {gain}, {denominator:?}"
            );
            assert_eq!(count.open_loop_unstable, 0);
            seen[usize::from(unstable > 0)] = true;
        }
    }
    assert_eq!(
        seen,
        [true, true],
        "both stable and unstable loops were exercised"
    );
}

#[test]
fn nyquist_count_matches_poles_with_a_lightly_damped_or_undamped_bending_mode() {
    let mut outcomes = Vec::new();
    for zeta in [0.005, 0.0] {
        for (slope, kp, kd) in [
            (0.2, 8.0, 2.0),
            (-0.8, 8.0, 2.0),
            (1.5, 8.0, 2.0),
            (-1.5, 8.0, 3.0),
            (0.6, 8.0, 1.0),
        ] {
            let plant = rocket(
                4.0,
                Some(Bending {
                    omega: 12.0,
                    zeta,
                    gain: 3.0,
                    slope,
                }),
            );
            let open_loop_poles = poles(&series(&plant, &pd(kp, kd)).unwrap()).unwrap();
            let grid = adaptive_grid(&open_loop_poles, 0.01, 1000.0, 300).unwrap();
            let (nyquist, from_poles) = nyquist_and_poles(&plant, &pd(kp, kd), &grid);
            assert_eq!(nyquist, from_poles, "ζ {zeta}, σ {slope}, kp {kp}, kd {kd}");
            outcomes.push(from_poles);
        }
    }
    assert!(outcomes.contains(&0) && outcomes.iter().any(|&count| count > 0));
}

#[test]
fn nyquist_count_from_known_axis_samples_equals_the_evaluated_count() {
    let plant = rocket(4.0, None);
    let grid = coarse_grid();
    for (kp, kd) in [(8.0, 2.0), (2.0, 2.0), (8.0, -1.0), (6.0, 0.5)] {
        let open_loop = series(&plant, &pd(kp, kd)).unwrap();
        let channel = delta_loop(&open_loop);
        let open_loop_poles = poles(&open_loop).unwrap();
        let calls = std::cell::Cell::new(0_usize);
        let counted = |s: Complex64| {
            calls.set(calls.get() + 1);
            channel.transfer(s)
        };
        let evaluated =
            nyquist_closed_loop_unstable_count(counted, &open_loop_poles, &grid).unwrap();
        let calls_evaluated = calls.replace(0);
        let values: Vec<Complex64> = grid.iter().map(|&w| channel.response(w).unwrap()).collect();
        let known = AxisSamples {
            omegas: &grid,
            values: &values,
        };
        let sampled =
            nyquist_closed_loop_unstable_count_sampled(counted, &open_loop_poles, &grid, known)
                .unwrap();
        assert_eq!(sampled, evaluated, "kp {kp}, kd {kd}");
        // every grid point above the start of the contour is a sample taken from `known`
        assert!(
            calls.get() + grid.len() - 1 <= calls_evaluated,
            "kp {kp}, kd {kd}: {} calls with the samples, {calls_evaluated} without",
            calls.get()
        );
        let short = AxisSamples {
            omegas: &grid,
            values: &values[1..],
        };
        assert!(matches!(
            nyquist_closed_loop_unstable_count_sampled(counted, &open_loop_poles, &grid, short),
            Err(LtiError::LengthMismatch { .. })
        ));
    }
}
