//! Today's (before issue 13) dominant-frequency estimate, kept as the oracle the fast one in
//! `clusterflex_report::metrics` is checked against: the same spectral peak and Levenberg–Marquardt
//! fit, with a textbook radix-2 FFT and every sine, cosine and exponential evaluated directly.
#![allow(dead_code)]

use std::f64::consts::PI;

/// Dominant frequency (Hz) of `y` sampled every `dt` seconds, as the library computed it before
/// issue 13; `None` for a constant or short signal or without a spectral peak.
pub fn dominant_frequency_oracle(dt: f64, y: &[f64]) -> Option<f64> {
    let max = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = y.iter().copied().fold(f64::INFINITY, f64::min);
    let scale = max.abs().max(min.abs());
    let is_constant = max - min <= 1e-12 * scale || scale == 0.0;
    if is_constant || y.len() < 8 {
        return None;
    }
    dominant_frequency(dt, y)
}

fn dominant_frequency(dt: f64, y: &[f64]) -> Option<f64> {
    let detrended = detrended(y);
    let scale = y.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    if detrended.iter().all(|v| v.abs() <= LINE_TOLERANCE * scale) {
        return None;
    }
    let spectral_hz = spectral_peak_hz(dt, &detrended)?;
    let record_s = dt * (y.len() - 1) as f64;
    let fit = fit_damped_sine(dt, y, spectral_hz)?;
    let bin_hz = 1.0 / (dt * y.len() as f64);
    let (frequency_hz, explained) =
        if (fit.hz - spectral_hz).abs() <= 1.5 * bin_hz && fit.hz < 0.5 / dt {
            (fit.hz, fit.explained)
        } else {
            (spectral_hz, fit.start_explained)
        };
    (frequency_hz * record_s >= MIN_CYCLES && explained >= MIN_EXPLAINED).then_some(frequency_hz)
}

/// A signal within this fraction of its largest magnitude from a straight line is not oscillating
/// (the rest is rounding).
const LINE_TOLERANCE: f64 = 1e-9;

/// Least share of the variance about the linear trend that the fitted oscillation must explain
/// for its frequency to be given; below it the "peak" is leakage of a trend (e.g. a parabola).
const MIN_EXPLAINED: f64 = 0.1;

/// Result of [`fit_damped_sine`].
struct SineFit {
    /// Fitted frequency (Hz).
    hz: f64,
    /// Share of the variance about the linear trend explained by the fitted damped sine.
    explained: f64,
    /// Share explained by an undamped sine at the start frequency.
    start_explained: f64,
}

/// Fewest cycles of the dominant oscillation the record must hold for its frequency to be given.
const MIN_CYCLES: f64 = 1.0;

/// Normalized time `u ∈ [−1, 1]` of sample `idx` of `n_samples`.
fn normalized_time(idx: usize, n_samples: usize) -> f64 {
    2.0 * idx as f64 / (n_samples - 1).max(1) as f64 - 1.0
}

/// `y` minus its least-squares line (mean and linear trend removed).
fn detrended(y: &[f64]) -> Vec<f64> {
    let n_samples = y.len();
    let mean = y.iter().sum::<f64>() / n_samples as f64;
    let (mut uy, mut uu) = (0.0, 0.0);
    for (idx, v) in y.iter().enumerate() {
        let u = normalized_time(idx, n_samples);
        uy += u * (v - mean);
        uu += u * u;
    }
    let slope = if uu > 0.0 { uy / uu } else { 0.0 };
    let line = |idx| mean + slope * normalized_time(idx, n_samples);
    y.iter().enumerate().map(|(idx, v)| v - line(idx)).collect()
}

/// Peak of the Hann-windowed spectrum of the detrended `y`, zero-padded to at least twice the
/// length, with log-parabolic interpolation between bins (Hz). `None` if no bin above zero
/// frequency is a local maximum.
fn spectral_peak_hz(dt: f64, detrended: &[f64]) -> Option<f64> {
    let y = detrended;
    let n_samples = y.len();
    let n_fft = (2 * n_samples).next_power_of_two();
    let mut re = vec![0.0; n_fft];
    let mut im = vec![0.0; n_fft];
    for (idx, v) in y.iter().enumerate() {
        let hann = 0.5 - 0.5 * (2.0 * PI * idx as f64 / (n_samples - 1) as f64).cos();
        re[idx] = hann * v;
    }
    fft_in_place(&mut re, &mut im);
    let magnitude: Vec<f64> = (0..=n_fft / 2).map(|k| re[k].hypot(im[k])).collect();
    let peak_idx = (1..n_fft / 2)
        .filter(|&k| magnitude[k] > magnitude[k - 1] && magnitude[k] >= magnitude[k + 1])
        .max_by(|&a, &b| magnitude[a].total_cmp(&magnitude[b]))?;
    let (left, centre, right) = (
        magnitude[peak_idx - 1].max(f64::MIN_POSITIVE).ln(),
        magnitude[peak_idx].max(f64::MIN_POSITIVE).ln(),
        magnitude[peak_idx + 1].max(f64::MIN_POSITIVE).ln(),
    );
    let curvature = left - 2.0 * centre + right;
    let offset = if curvature < 0.0 {
        (0.5 * (left - right) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some((peak_idx as f64 + offset) / (n_fft as f64 * dt))
}

/// Iterative radix-2 decimation-in-time FFT; `re.len() == im.len()` is a power of two.
fn fft_in_place(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n);
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (w_im, w_re) = (angle * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let t_re = re[b] * w_re - im[b] * w_im;
                let t_im = re[b] * w_im + im[b] * w_re;
                re[b] = re[a] - t_re;
                im[b] = im[a] - t_im;
                re[a] += t_re;
                im[a] += t_im;
            }
        }
        len <<= 1;
    }
}

/// Most samples used by the least-squares fit (strided, keeping at least 20 per cycle).
const MAX_FIT_SAMPLES: usize = 2000;

/// Parameters `[c, d, a, b, s, w]` of the fitted model.
type Params = [f64; 6];

/// Levenberg–Marquardt fit of `c + d u + exp(−s u) (a cos wu + b sin wu)` in the normalized time
/// `u = (t − t_mid) / h ∈ [−1, 1]`, started at `start_hz` with `s = 0`; the frequency is
/// `w / (2π h)` (Hz).
fn fit_damped_sine(dt: f64, y: &[f64], start_hz: f64) -> Option<SineFit> {
    let samples_per_cycle = 1.0 / (start_hz * dt);
    let stride = (y.len() / MAX_FIT_SAMPLES)
        .min((samples_per_cycle / 20.0) as usize)
        .max(1);
    let fit_y: Vec<f64> = y.iter().step_by(stride).copied().collect();
    let half_span = 0.5 * dt * stride as f64 * (fit_y.len() - 1) as f64;
    let u: Vec<f64> = (0..fit_y.len())
        .map(|idx| normalized_time(idx, fit_y.len()))
        .collect();
    let w0 = 2.0 * PI * start_hz * half_span;
    let line = least_squares(&u, &fit_y, |ui| [1.0, ui])?;
    let variance_sum = fit_cost(&u, &fit_y, &[line[0], line[1], 0.0, 0.0, 0.0, w0]);
    let linear = least_squares(&u, &fit_y, |ui| [1.0, ui, (w0 * ui).cos(), (w0 * ui).sin()])?;
    let mut params = [linear[0], linear[1], linear[2], linear[3], 0.0, w0];
    let mut cost = fit_cost(&u, &fit_y, &params);
    let start_cost = cost;
    let mut lambda = 1e-3;
    for _ in 0..100 {
        let (normal, gradient) = fit_normal_equations(&u, &fit_y, &params);
        let mut damped = normal;
        for (i, row) in damped.iter_mut().enumerate() {
            row[i] += lambda * normal[i][i].max(f64::MIN_POSITIVE);
        }
        let Some(step) = solve(damped, gradient) else {
            lambda *= 10.0;
            continue;
        };
        let trial: Params = std::array::from_fn(|i| params[i] + step[i]);
        let trial_cost = fit_cost(&u, &fit_y, &trial);
        if trial_cost.is_finite() && trial_cost <= cost && trial[4].abs() < 50.0 {
            let converged = (step[5].abs() <= 1e-13 * trial[5].abs()) || cost - trial_cost <= 1e-30;
            params = trial;
            cost = trial_cost;
            lambda = (lambda / 3.0).max(1e-12);
            if converged {
                break;
            }
        } else {
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    let hz = params[5].abs() / (2.0 * PI * half_span);
    (hz.is_finite() && variance_sum > 0.0).then(|| SineFit {
        hz,
        explained: 1.0 - cost / variance_sum,
        start_explained: 1.0 - start_cost / variance_sum,
    })
}

/// Model value and its derivatives with respect to `[c, d, a, b, s, w]` at `u`.
fn model_and_jacobian(ui: f64, p: &Params) -> (f64, Params) {
    let envelope = (-p[4] * ui).exp();
    let (sin, cos) = (p[5] * ui).sin_cos();
    let oscillation = p[2] * cos + p[3] * sin;
    let value = p[0] + p[1] * ui + envelope * oscillation;
    let jacobian = [
        1.0,
        ui,
        envelope * cos,
        envelope * sin,
        -ui * envelope * oscillation,
        ui * envelope * (p[3] * cos - p[2] * sin),
    ];
    (value, jacobian)
}

fn fit_cost(u: &[f64], y: &[f64], p: &Params) -> f64 {
    u.iter()
        .zip(y)
        .map(|(&ui, &yi)| (yi - model_and_jacobian(ui, p).0).powi(2))
        .sum()
}

/// `JᵀJ` (6 × 6) and `Jᵀr` of the residual `r = y − model`.
fn fit_normal_equations(u: &[f64], y: &[f64], p: &Params) -> ([Params; 6], Params) {
    let mut normal = [[0.0; 6]; 6];
    let mut gradient = [0.0; 6];
    for (&ui, &yi) in u.iter().zip(y) {
        let (value, jac) = model_and_jacobian(ui, p);
        for i in 0..6 {
            gradient[i] += jac[i] * (yi - value);
            for j in 0..6 {
                normal[i][j] += jac[i] * jac[j];
            }
        }
    }
    (normal, gradient)
}

/// Linear least squares `y ≈ Σ x_k basis_k(u)` for `N` basis functions.
fn least_squares<const N: usize>(
    u: &[f64],
    y: &[f64],
    basis: impl Fn(f64) -> [f64; N],
) -> Option<[f64; N]> {
    let mut normal = [[0.0; N]; N];
    let mut rhs = [0.0; N];
    for (&ui, &yi) in u.iter().zip(y) {
        let phi = basis(ui);
        for i in 0..N {
            rhs[i] += phi[i] * yi;
            for j in 0..N {
                normal[i][j] += phi[i] * phi[j];
            }
        }
    }
    solve(normal, rhs)
}

/// Gaussian elimination with partial pivoting; `None` if singular.
fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col] == 0.0 || a[pivot][col].is_nan() {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..N {
            let factor = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (entry, pivot_entry) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *entry -= factor * pivot_entry;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let tail: f64 = (row + 1..N).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - tail) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
