//! Gain and phase margins of a loop transfer function, with crossings refined on the exact response.

use num_complex::Complex64;

use crate::LtiError;

/// Which way the loop gain may move before the Nyquist curve reaches −1 at a phase crossover.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainMarginKind {
    /// `|L| > 1` at the crossover: the gain may be *lowered* by `|margin_db|` (the low-frequency gain
    /// margin of a conditionally stable loop, such as an aerodynamically unstable vehicle).
    Low,
    /// `|L| < 1` at the crossover: the gain may be *raised* by `margin_db` (the usual gain margin).
    High,
}

/// A phase crossover: `L(jω)` real and negative (phase −180° modulo 360°).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainMargin {
    /// Crossover frequency (rad/s); 0 for the DC value of a loop with `L(0) < 0`.
    pub omega: f64,
    /// `−20 log10 |L(jω)|` (dB): the gain change that puts the curve through −1 here;
    /// positive for [`GainMarginKind::High`], negative for [`GainMarginKind::Low`].
    pub margin_db: f64,
    /// Whether the gain may be lowered or raised.
    pub kind: GainMarginKind,
}

/// A gain crossover: `|L(jω)| = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseMargin {
    /// Crossover frequency (rad/s).
    pub omega: f64,
    /// `arg L(jω) + 180°`, wrapped into (−180°, 180°] (degrees): the phase lag that puts the curve
    /// through −1 here.
    pub margin_deg: f64,
}

/// Every phase and gain crossover of a loop found on a grid, each refined to the exact crossing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoopMargins {
    /// One per phase crossover, by increasing frequency.
    pub gain_margins: Vec<GainMargin>,
    /// One per gain crossover, by increasing frequency.
    pub phase_margins: Vec<PhaseMargin>,
}

/// Relative frequency tolerance of the refined crossings (bracket width / ω).
pub const CROSSING_TOLERANCE: f64 = 1e-12;

/// Margins of the loop `L(jω)` for negative feedback (closed loop `L/(1 + L)`).
///
/// `open_loop(ω)` evaluates L at ω (rad/s), e.g. `|omega| channel.response(omega)` for a [`crate::Siso`].
/// `omegas` (rad/s) is a strictly increasing grid of ≥ 2 finite values ≥ 0; L is also evaluated at
/// ω = 0 unless it has a pole there ([`LtiError::FrequencyAtPole`] from `open_loop`), so that the DC
/// phase crossover of a loop with `L(0) < 0` is reported at ω = 0.
///
/// A phase crossover is bracketed by a sign change of `Im L` between grid points and kept when
/// `Re L < 0` at the refined root; a gain crossover by a sign change of `ln |L|`. Each is refined by
/// the Illinois method on the normalized functions `Im L / |L|` and `ln |L|` until the bracket is
/// narrower than `CROSSING_TOLERANCE·ω`. Two crossings between neighbouring grid points are missed:
/// use a grid refined around lightly damped poles ([`crate::adaptive_grid`]).
pub fn margins(
    open_loop: impl Fn(f64) -> Result<Complex64, LtiError>,
    omegas: &[f64],
) -> Result<LoopMargins, LtiError> {
    check_grid(omegas, 0.0)?;
    let response = omegas
        .iter()
        .map(|&omega| open_loop(omega))
        .collect::<Result<Vec<_>, _>>()?;
    margins_sampled(open_loop, omegas, &response)
}

/// As [`margins`], with `L` on the grid already evaluated: `response[k] = open_loop(omegas[k])`
/// (the caller's own samples, so that the grid is not evaluated twice).
///
/// # Panics
/// When `response` and `omegas` differ in length (a caller's bug).
pub fn margins_sampled(
    open_loop: impl Fn(f64) -> Result<Complex64, LtiError>,
    omegas: &[f64],
    response: &[Complex64],
) -> Result<LoopMargins, LtiError> {
    check_grid(omegas, 0.0)?;
    assert_eq!(omegas.len(), response.len(), "one response per frequency");
    let mut grid = Vec::with_capacity(omegas.len() + 1);
    if omegas[0] > 0.0 {
        match open_loop(0.0) {
            Ok(value) => grid.push((0.0, value)),
            Err(LtiError::FrequencyAtPole { .. }) => {}
            Err(error) => return Err(error),
        }
    }
    grid.extend(omegas.iter().copied().zip(response.iter().copied()));
    let phase_function = |omega: f64| open_loop(omega).map(sine_of_phase);
    let gain_function = |omega: f64| open_loop(omega).map(log_gain);
    let mut result = LoopMargins::default();
    for root in crossings(&grid, sine_of_phase, &phase_function)? {
        let value = open_loop(root)?;
        if value.re < 0.0 {
            let margin_db = -20.0 * value.norm().log10();
            let kind = if margin_db < 0.0 {
                GainMarginKind::Low
            } else {
                GainMarginKind::High
            };
            result.gain_margins.push(GainMargin {
                omega: root,
                margin_db,
                kind,
            });
        }
    }
    for root in crossings(&grid, log_gain, &gain_function)? {
        let value = open_loop(root)?;
        result.phase_margins.push(PhaseMargin {
            omega: root,
            margin_deg: wrap_degrees(value.arg().to_degrees() + 180.0),
        });
    }
    Ok(result)
}

/// Checks a grid: ≥ 2 points, strictly increasing, finite, each ≥ `lowest`.
pub(crate) fn check_grid(omegas: &[f64], lowest: f64) -> Result<(), LtiError> {
    if omegas.len() < 2 {
        return Err(LtiError::InvalidGrid {
            index: omegas.len(),
            value: f64::NAN,
            previous: omegas.last().copied().unwrap_or(f64::NAN),
        });
    }
    for (index, &value) in omegas.iter().enumerate() {
        let previous = if index == 0 {
            f64::NAN
        } else {
            omegas[index - 1]
        };
        let increasing = index == 0 || value > previous;
        if !(value.is_finite() && value >= lowest && increasing) {
            return Err(LtiError::InvalidGrid {
                index,
                value,
                previous,
            });
        }
    }
    Ok(())
}

/// `Im L / |L|`, the sine of the phase (0 for L = 0).
fn sine_of_phase(value: Complex64) -> f64 {
    value.im / value.norm().max(f64::MIN_POSITIVE)
}

/// `ln |L|`, bounded below for L = 0.
fn log_gain(value: Complex64) -> f64 {
    value.norm().max(f64::MIN_POSITIVE).ln()
}

/// Angle in degrees wrapped into (−180, 180].
pub(crate) fn wrap_degrees(angle: f64) -> f64 {
    let wrapped = angle - 360.0 * (angle / 360.0).round();
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
}

/// Roots of `function` located by sign changes of `on_grid(L)` over the sampled grid and refined.
fn crossings(
    grid: &[(f64, Complex64)],
    on_grid: impl Fn(Complex64) -> f64,
    function: &impl Fn(f64) -> Result<f64, LtiError>,
) -> Result<Vec<f64>, LtiError> {
    let samples: Vec<(f64, f64)> = grid
        .iter()
        .map(|&(omega, value)| (omega, on_grid(value)))
        .collect();
    let mut roots = Vec::new();
    if samples[0].1 == 0.0 {
        roots.push(samples[0].0);
    }
    for pair in samples.windows(2) {
        let ((left, f_left), (right, f_right)) = (pair[0], pair[1]);
        if f_right == 0.0 && f_left != 0.0 {
            roots.push(right);
        } else if f_left * f_right < 0.0 {
            roots.push(refine_root(function, (left, f_left), (right, f_right))?);
        }
    }
    Ok(roots)
}

/// Illinois (modified regula falsi) root of `function` in a bracket with a sign change.
fn refine_root(
    function: &impl Fn(f64) -> Result<f64, LtiError>,
    (mut a, mut f_a): (f64, f64),
    (mut b, mut f_b): (f64, f64),
) -> Result<f64, LtiError> {
    const MAX_ITERATIONS: usize = 200;
    for _ in 0..MAX_ITERATIONS {
        if (b - a).abs() <= CROSSING_TOLERANCE * a.abs().max(b.abs()) {
            break;
        }
        let mut c = b - f_b * (b - a) / (f_b - f_a);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let f_c = function(c)?;
        if f_c == 0.0 {
            return Ok(c);
        }
        if f_c * f_b < 0.0 {
            (a, f_a) = (b, f_b);
        } else {
            f_a *= 0.5;
        }
        (b, f_b) = (c, f_c);
    }
    Ok(if f_a.abs() < f_b.abs() { a } else { b })
}
