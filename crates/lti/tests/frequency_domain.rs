//! Frequency responses, grids and resonance peaks against closed forms and simulation.

mod common;

use clusterflex_lti::{
    adaptive_grid, frequency_response, poles, resonance_peak, simulate, siso, Complex64, Pole,
    Siso, StateSpace, MODAL_TOLERANCE, PEAK_TOLERANCE, POINTS_PER_POLE,
};
use common::{block_diagonal_a, numbered_names, oscillator, relative_error};
use faer::Mat;

fn log_grid(w_min: f64, w_max: f64, n_points: usize) -> Vec<f64> {
    (0..n_points)
        .map(|k| w_min * (w_max / w_min).powf(k as f64 / (n_points - 1) as f64))
        .collect()
}

fn second_order(omega: f64, zeta: f64, s: Complex64) -> Complex64 {
    omega * omega / (s * s + 2.0 * zeta * omega * s + omega * omega)
}

#[test]
fn second_order_and_first_order_lag_responses_match_their_formulas() {
    let grid = log_grid(0.01, 1000.0, 500);
    let (omega, zeta) = (5.0, 0.01);
    let canonical = StateSpace::from_transfer_function(
        &[omega * omega],
        &[1.0, 2.0 * zeta * omega, omega * omega],
        "u",
        "y",
    )
    .unwrap();
    let tau = 0.3;
    let lag = StateSpace::from_transfer_function(&[1.0], &[tau, 1.0], "u", "y").unwrap();
    let cases: [(&StateSpace, &dyn Fn(Complex64) -> Complex64); 3] = [
        (&canonical, &|s| second_order(omega, zeta, s)),
        (&oscillator(omega, zeta), &|s| second_order(omega, zeta, s)),
        (&lag, &|s| 1.0 / (tau * s + 1.0)),
    ];
    for (sys, formula) in cases {
        let response = frequency_response(sys, 0, 0, &grid).unwrap();
        for (&w, value) in grid.iter().zip(&response) {
            let expected = formula(Complex64::new(0.0, w));
            // backward-stable solve: relative error ≲ ε·κ(jωI − A) ≈ ε‖A‖/(2ζω²)·… ≤ 1e-13 here
            assert!(
                (value - expected).norm() <= 1e-11 * expected.norm(),
                "ω = {w}"
            );
        }
    }
}

#[test]
fn dense_80_state_response_matches_the_modal_sum() {
    // 40 modes, then a Householder similarity T = I − 2wwᵀ/wᵀw (T⁻¹ = T) makes A dense
    let modes: Vec<(f64, f64)> = (0..40)
        .map(|k| (0.7 * 1.13_f64.powi(k), 0.002 + 0.01 * (k % 5) as f64))
        .collect();
    let n = 2 * modes.len();
    let a_modal = block_diagonal_a(&modes);
    let b_modal = Mat::from_fn(n, 1, |row, _| ((row * 7 % 11) as f64 - 5.0) / 5.0);
    let c_modal = Mat::from_fn(1, n, |_, col| ((col * 5 % 13) as f64 - 6.0) / 6.0);
    let w = Mat::from_fn(n, 1, |row, _| 1.0 + (row % 3) as f64);
    let w_norm2: f64 = (0..n).map(|row| w[(row, 0)] * w[(row, 0)]).sum();
    let t = Mat::<f64>::identity(n, n) - (2.0 / w_norm2) * (&w * w.transpose());
    let sys = StateSpace::new(
        &t * &a_modal * &t,
        &t * &b_modal,
        &c_modal * &t,
        Mat::zeros(1, 1),
        numbered_names(n, 1, 1),
    )
    .unwrap();
    let grid = log_grid(0.1, 500.0, 300);
    let response = frequency_response(&sys, 0, 0, &grid).unwrap();
    for (&omega, value) in grid.iter().zip(&response) {
        let s = Complex64::new(0.0, omega);
        // (sI − A_k)⁻¹ = [[s + 2ζω, 1], [−ω², s]] / (s² + 2ζω s + ω²) for each block
        let expected: Complex64 = modes
            .iter()
            .enumerate()
            .map(|(k, &(w_k, z_k))| {
                let (b1, b2) = (b_modal[(2 * k, 0)], b_modal[(2 * k + 1, 0)]);
                let (c1, c2) = (c_modal[(0, 2 * k)], c_modal[(0, 2 * k + 1)]);
                let det = s * s + 2.0 * z_k * w_k * s + w_k * w_k;
                (c1 * ((s + 2.0 * z_k * w_k) * b1 + b2) + c2 * (-w_k * w_k * b1 + s * b2)) / det
            })
            .sum();
        // both sides carry round-off ≈ ε·‖A‖·|peak| ≈ 1e-16·2e3·1e2; compare to the largest modal term
        let scale: f64 = expected.norm().max(1.0);
        assert!(
            (value - expected).norm() < 1e-9 * scale,
            "ω = {omega}: {value} vs {expected}"
        );
    }
}

#[test]
fn steady_sinusoid_of_a_simulation_matches_the_frequency_response() {
    let (omega, zeta, drive) = (4.0, 0.2, 3.0);
    let sys = oscillator(omega, zeta);
    let dt = 1e-3;
    // transients decay as e^{−ζωt}: after 30 s, e^{−24} ≈ 4e-11
    let n_steps = 40_000;
    let inputs: Vec<Vec<f64>> = (0..n_steps)
        .map(|k| vec![(drive * k as f64 * dt).sin()])
        .collect();
    let response = simulate(&sys, dt, &inputs, &[0.0, 0.0]).unwrap();
    let gain = frequency_response(&sys, 0, 0, &[drive]).unwrap()[0];
    for step in 30_000..n_steps {
        let t = response.t[step];
        let expected = gain.norm() * (drive * t + gain.arg()).sin();
        // piecewise-linear interpolation of sin has error ≤ (drive·dt)²/8 ≈ 1.1e-6 of the amplitude
        assert!((response.outputs[(0, step)] - expected).abs() < 2e-6 * gain.norm());
    }
}

#[test]
fn adaptive_grid_resolves_every_lightly_damped_peak() {
    let modes = [(2.0, 0.001), (13.0, 0.003), (47.0, 0.0005), (90.0, 0.3)];
    let n = 2 * modes.len();
    let sys = StateSpace::new(
        block_diagonal_a(&modes),
        Mat::from_fn(n, 1, |row, _| if row % 2 == 1 { 1.0 } else { 0.0 }),
        Mat::from_fn(1, n, |_, col| if col % 2 == 0 { 1.0 } else { 0.0 }),
        Mat::zeros(1, 1),
        numbered_names(n, 1, 1),
    )
    .unwrap();
    let found = poles(&sys).unwrap();
    let n_points = 400;
    let grid = adaptive_grid(&found, 0.1, 1000.0, n_points).unwrap();
    assert!(grid.len() <= n_points && grid.len() > n_points - 4);
    assert!(grid.windows(2).all(|pair| pair[0] < pair[1]));
    assert!(grid[0] >= 0.1 && *grid.last().unwrap() <= 1000.0);
    let channel = siso(&sys, 0, 0).unwrap();
    let plain = log_grid(0.1, 1000.0, n_points);
    let mut plain_misses = 0;
    for &(omega, zeta) in modes.iter().filter(|mode| mode.1 < 0.2) {
        let pole = found
            .iter()
            .find(|pole| pole.im > 0.0 && relative_error(pole.natural_frequency, omega) < 1e-9)
            .unwrap();
        let sigma = zeta * omega;
        let in_band = grid
            .iter()
            .filter(|&&w| (w - pole.im).abs() <= sigma)
            .count();
        // sinh spacing of 16 points over ±20σ puts 4 of them within one half-bandwidth
        assert!(in_band >= 4, "{in_band} points within ±σ of {omega}");
        let peak = resonance_peak(|w| channel.response(w), pole).unwrap();
        let band_max = |points: &[f64]| {
            points
                .iter()
                .filter(|&&w| (w - omega).abs() < 20.0 * sigma)
                .map(|&w| channel.response(w).unwrap().norm())
                .fold(0.0, f64::max)
        };
        let peak_gain = peak.response.norm();
        // innermost points at ±0.25σ: a resonance drops by ≈ 0.25²/2 = 3 % there
        assert!(band_max(&grid) > 0.95 * peak_gain);
        if band_max(&plain) < 0.5 * peak_gain {
            plain_misses += 1;
        }
    }
    // the same number of log-spaced points misses at least one of these peaks by more than 6 dB
    assert!(plain_misses >= 1);
    assert_eq!(POINTS_PER_POLE % 2, 0);
}

/// The channel of the oscillator ω, ζ and its upper pole.
fn oscillator_channel(omega: f64, zeta: f64) -> (Siso, Pole) {
    let sys = oscillator(omega, zeta);
    let pole = poles(&sys)
        .unwrap()
        .into_iter()
        .find(|pole| pole.im > 0.0)
        .unwrap();
    (siso(&sys, 0, 0).unwrap(), pole)
}

#[test]
fn resonance_peak_of_a_second_order_mode_matches_the_closed_form() {
    let (omega, zeta) = (30.0, 0.01);
    let (channel, pole) = oscillator_channel(omega, zeta);
    let peak = resonance_peak(|w| channel.response(w), &pole).unwrap();
    let peak_omega = omega * (1.0 - 2.0 * zeta * zeta).sqrt();
    let peak_gain = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    let peak_phase = -(1.0 - 2.0 * zeta * zeta).sqrt().atan2(zeta).to_degrees();
    // a maximum is located to ≈ √ε relative (the gain is flat there): 1e-6
    assert!(relative_error(peak.omega, peak_omega) < 1e-6);
    // the gain is second order in the location error: 1e-10
    assert!(relative_error(peak.response.norm(), peak_gain) < 1e-10);
    assert!((peak.gain_db - 20.0 * peak_gain.log10()).abs() < 1e-9);
    // phase slope at the peak ≈ 1/(ζω) rad per rad/s: 1e-6·ω/(ζω) rad ≈ 6e-3°
    assert!((peak.phase_deg - peak_phase).abs() < 1e-2);
}

#[test]
fn resonance_peak_converges_superlinearly_to_the_closed_form() {
    for zeta in [0.002, 0.01, 0.05] {
        let omega = 30.0;
        let (channel, pole) = oscillator_channel(omega, zeta);
        let evaluations = std::cell::Cell::new(0);
        let peak = resonance_peak(
            |w| {
                evaluations.set(evaluations.get() + 1);
                channel.response(w)
            },
            &pole,
        )
        .unwrap();
        let peak_omega = omega * (1.0 - 2.0 * zeta * zeta).sqrt();
        let peak_gain = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        // the search stops at a bracket of PEAK_TOLERANCE·im around the best point; the gain of this
        // 2-state system is exact to a few ε, so the maximum is resolved to ≈ √(2·4ε)·σ ≈ 4e-8σ, which is
        // below PEAK_TOLERANCE·im for these ζ: the location is within the tolerance
        assert!(
            (peak.omega - peak_omega).abs() <= PEAK_TOLERANCE * pole.im,
            "ζ = {zeta}: {} against {peak_omega}",
            peak.omega
        );
        assert!(relative_error(peak.response.norm(), peak_gain) < 1e-12);
        // 41 samples, then at most 20 steps (golden sections alone would take 33 from the bracket of
        // 2·(10σ/40) to 1e-10·ω); a search without the parabolic steps fails this
        assert!(
            evaluations.get() <= 41 + 20,
            "ζ = {zeta}: {} evaluations",
            evaluations.get()
        );
    }
}

#[test]
fn modal_and_hessenberg_responses_of_a_stiff_realization_match_the_modal_sum() {
    // Positions and velocities, as a structural model has them: q̈ + Cq̇ + Kq = Φu δ, y = (Φv)ᵀq with
    // K = Φ Ω² Φ and C = Φ 2ZΩ Φ dense (Φ = I − 2wwᵀ/wᵀw, symmetric and orthogonal), so
    // G(s) = Σ u_k v_k / (s² + 2ζ_k ω_k s + ω_k²). With ω up to 1500 rad/s, ‖A‖ ≈ ω_max² ≈ 2e6.
    let modes: Vec<(f64, f64)> = (0..24)
        .map(|k| (0.5 * 1.4_f64.powi(k), 0.003 + 0.004 * (k % 4) as f64))
        .collect();
    let m = modes.len();
    let u: Vec<f64> = (0..m).map(|k| 1.0 + (k % 3) as f64).collect();
    let v: Vec<f64> = (0..m).map(|k| 0.5 + (k % 5) as f64 / 4.0).collect();
    let w: Vec<f64> = (0..m).map(|k| 1.0 + (k % 4) as f64).collect();
    let w_norm2: f64 = w.iter().map(|x| x * x).sum();
    let phi = |i: usize, j: usize| f64::from(u8::from(i == j)) - 2.0 * w[i] * w[j] / w_norm2;
    let congruence = |diagonal: &dyn Fn(usize) -> f64, i: usize, j: usize| -> f64 {
        (0..m).map(|k| phi(i, k) * diagonal(k) * phi(k, j)).sum()
    };
    let stiffness = |k: usize| modes[k].0 * modes[k].0;
    let damping = |k: usize| 2.0 * modes[k].1 * modes[k].0;
    let n = 2 * m;
    let a = Mat::from_fn(n, n, |row, col| match (row < m, col < m) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(col - m == row)),
        (false, true) => -congruence(&stiffness, row - m, col),
        (false, false) => -congruence(&damping, row - m, col - m),
    });
    let project = |x: &[f64], i: usize| -> f64 { (0..m).map(|k| phi(i, k) * x[k]).sum() };
    let b = Mat::from_fn(
        n,
        1,
        |row, _| if row < m { 0.0 } else { project(&u, row - m) },
    );
    let c = Mat::from_fn(1, n, |_, col| if col < m { project(&v, col) } else { 0.0 });
    let sys = StateSpace::new(a, b, c, Mat::zeros(1, 1), numbered_names(n, 1, 1)).unwrap();
    let mut grid = log_grid(0.05, 5000.0, 400);
    grid.extend(
        modes
            .iter()
            .map(|&(omega, zeta)| omega * (1.0 - 2.0 * zeta * zeta).sqrt()),
    );
    let channel = siso(&sys, 0, 0).unwrap();
    let mut n_modal = 0;
    for &omega in &grid {
        let s = Complex64::new(0.0, omega);
        let expected: Complex64 = modes
            .iter()
            .zip(u.iter().zip(&v))
            .map(|(&(w_k, z_k), (u_k, v_k))| u_k * v_k / (s * s + 2.0 * z_k * w_k * s + w_k * w_k))
            .sum();
        let error = |value: Complex64| (value - expected).norm();
        let modal = channel.modal_transfer(s).unwrap();
        // The estimate is first order and pessimistic: here the error is at most 0.6 % of it.
        assert!(
            error(modal.value) <= modal.estimated_error,
            "ω = {omega}: modal error {:e} above its estimate {:e}",
            error(modal.value),
            modal.estimated_error
        );
        if modal.estimated_error <= MODAL_TOLERANCE * modal.value.norm() {
            n_modal += 1;
        }
        // Where the modal form is refused, the Hessenberg solve's ε‖D⁻¹AD‖κ: at most 6.1e-9 here, at the
        // lowest (0.5 rad/s, ζ = 0.003) peaks, whose half-bandwidth is 1.5e-3 against ‖D⁻¹AD‖ ≈ 1e3.
        let value = channel.transfer(s).unwrap();
        assert!(
            error(value) <= 2e-8 * expected.norm(),
            "ω = {omega}: {value} vs {expected}"
        );
    }
    // The fast path serves 237 of the 424 points; the rest are near the slow modes, whose terms
    // cancel between the peaks, and there the estimate asks for the solve.
    assert!(
        n_modal * 20 >= grid.len() * 9,
        "modal form accepted at only {n_modal} of {} points",
        grid.len()
    );
}
