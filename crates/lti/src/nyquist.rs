//! Closed-loop stability by the Nyquist criterion, with indentations around imaginary-axis poles.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use num_complex::Complex64;

use crate::frequency::{is_light, points_around};
use crate::margins::check_grid;
use crate::{LtiError, Pole, POINTS_PER_POLE};

/// The result of [`nyquist_closed_loop_unstable_count`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NyquistCount {
    /// Open-loop poles P inside the contour (right half plane, indentation discs excluded).
    pub open_loop_unstable: usize,
    /// Clockwise encirclements N of −1 by `L(s)` along the contour (negative: counter-clockwise).
    pub clockwise_encirclements: i32,
    /// Closed-loop right-half-plane poles `Z = P + N`.
    pub closed_loop_unstable: i32,
}

/// Poles within `ORIGIN_TOLERANCE·scale` of s = 0 are taken as poles at the origin (`scale` is the
/// largest of the pole moduli and the top of the grid); this covers the round-off splitting of a
/// Jordan block of size ≤ 3 (`ε^{1/3} ≈ 6e-6`).
pub const ORIGIN_TOLERANCE: f64 = 1e-5;

/// Poles with `|re| ≤ AXIS_TOLERANCE·scale` are taken as lying on the imaginary axis.
pub const AXIS_TOLERANCE: f64 = 1e-8;

/// Smallest indentation radius, relative to `scale`.
const MIN_INDENT: f64 = 1e-8;

/// Deepest bisection of one contour piece.
const MAX_DEPTH: u32 = 60;

/// Number of closed-loop right-half-plane poles of the negative-feedback loop `1 + L(s)`.
///
/// `open_loop(s)` evaluates the real-rational loop transfer L at complex s (e.g.
/// `|s| channel.transfer(s)` for a [`crate::Siso`]); `open_loop_poles` are its poles (from
/// [`crate::poles`] of the loop's realization); `omegas` (rad/s, strictly increasing, ≥ 0) is the
/// base sampling of the imaginary axis (the margins grid will do).
///
/// The contour runs up the imaginary axis and closes through the right half plane at infinity.
/// It passes poles on the axis to their right along semicircles, so they count as stable:
/// at the origin a disc of radius `r₀ = max(10·max|λ|, 1e-8·scale)` over the poles there, and around
/// each cluster of axis poles at jω_p a disc of radius `max(10·(spread + max|re|), 1e-8·scale)`.
/// A closed-loop pole inside such a disc is not counted. By conjugate symmetry only the upper half
/// is traversed, from the positive real axis (s = 0, or s = r₀ on the indentation) to `jω_end`
/// with `ω_end = 10⁶·scale`, where `1 + L ≈ 1 + D` is real; the unwrapped phase change Δ of `1 + L`
/// along it gives `N = −Δ/π` clockwise encirclements and `Z = P + N`.
///
/// The samples are the grid, 16 points around each lightly damped pole (as in
/// [`crate::adaptive_grid`]) and decades up to `ω_end`; each piece between samples is bisected until
/// the phase of `1 + L` moves by less than 45° and its modulus by less than a factor e.
pub fn nyquist_closed_loop_unstable_count(
    open_loop: impl Fn(Complex64) -> Result<Complex64, LtiError>,
    open_loop_poles: &[Pole],
    omegas: &[f64],
) -> Result<NyquistCount, LtiError> {
    nyquist_closed_loop_unstable_count_sampled(
        open_loop,
        open_loop_poles,
        omegas,
        AxisSamples {
            omegas: &[],
            values: &[],
        },
    )
}

/// Values of `L(jω)` the caller already has (e.g. the margins grid's response): `values[i]` at
/// `omegas[i]` (rad/s, strictly increasing), the same length.
#[derive(Clone, Copy, Debug)]
pub struct AxisSamples<'a> {
    /// Frequencies, rad/s, strictly increasing.
    pub omegas: &'a [f64],
    /// `L(jω)` at each.
    pub values: &'a [Complex64],
}

impl AxisSamples<'_> {
    /// The known `L(jω)` at exactly `omega`, if any.
    fn at(&self, omega: f64) -> Option<Complex64> {
        self.omegas
            .binary_search_by(|probe| probe.total_cmp(&omega))
            .ok()
            .map(|idx| self.values[idx])
    }
}

/// As [`nyquist_closed_loop_unstable_count`], taking `L(jω)` from `known` wherever a contour sample
/// on the imaginary axis is one of its frequencies instead of evaluating it again; the count is the
/// same as when every sample is evaluated.
///
/// # Errors
/// As [`nyquist_closed_loop_unstable_count`]; [`LtiError::LengthMismatch`] when `known` has
/// not one value per frequency.
pub fn nyquist_closed_loop_unstable_count_sampled(
    open_loop: impl Fn(Complex64) -> Result<Complex64, LtiError>,
    open_loop_poles: &[Pole],
    omegas: &[f64],
    known: AxisSamples<'_>,
) -> Result<NyquistCount, LtiError> {
    check_grid(omegas, 0.0)?;
    if known.values.len() != known.omegas.len() {
        return Err(LtiError::LengthMismatch {
            what: "known axis values",
            index: 0,
            found: known.values.len(),
            expected: known.omegas.len(),
        });
    }
    let omega_top = omegas[omegas.len() - 1];
    let scale = open_loop_poles
        .iter()
        .map(|pole| pole.natural_frequency)
        .fold(omega_top, f64::max);
    let origin_radius = open_loop_poles
        .iter()
        .map(|pole| pole.natural_frequency)
        .filter(|&modulus| modulus <= ORIGIN_TOLERANCE * scale)
        .map(|modulus| (10.0 * modulus).max(MIN_INDENT * scale))
        .reduce(f64::max);
    let indents = axis_indents(open_loop_poles, scale);
    let inside_indent = |pole: &Pole| {
        origin_radius.is_some_and(|radius| pole.natural_frequency < radius)
            || indents.iter().any(|indent| {
                Complex64::new(pole.re, pole.im.abs() - indent.omega).norm() < indent.radius
            })
    };
    let open_loop_unstable = open_loop_poles
        .iter()
        .filter(|pole| pole.re > 0.0 && !inside_indent(pole))
        .count();
    let omega_end = 1e6 * scale;
    let start = origin_radius.unwrap_or(0.0);
    let mut samples: Vec<f64> = omegas.to_vec();
    for pole in open_loop_poles.iter().filter(|pole| is_light(pole)) {
        samples.extend(points_around(pole, POINTS_PER_POLE));
    }
    samples.extend((1..=12).map(|decade| omega_top * 10f64.powi(decade)));
    samples.push(omega_end);
    samples.retain(|&omega| {
        omega > start
            && omega <= omega_end
            && indents
                .iter()
                .all(|indent| (omega - indent.omega).abs() > indent.radius)
    });
    let pieces = contour(origin_radius, samples, &indents);
    let one_plus_loop = |s: Complex64| -> Result<Complex64, LtiError> {
        let value = 1.0 + open_loop(s)?;
        if value == Complex64::new(0.0, 0.0) {
            Err(LtiError::ClosedLoopPoleOnContour { re: s.re, im: s.im })
        } else {
            Ok(value)
        }
    };
    let mut phase_change = 0.0;
    let mut value_start = one_plus_loop(pieces[0].at(0.0))?;
    for piece in &pieces {
        let value_end = match piece.axis_end().and_then(|omega| known.at(omega)) {
            Some(value) => 1.0 + value,
            None => one_plus_loop(piece.at(1.0))?,
        };
        if value_end == Complex64::new(0.0, 0.0) {
            let end = piece.at(1.0);
            return Err(LtiError::ClosedLoopPoleOnContour {
                re: end.re,
                im: end.im,
            });
        }
        phase_change += piece_phase_change(
            &one_plus_loop,
            piece,
            (0.0, value_start),
            (1.0, value_end),
            0,
        )?;
        value_start = value_end;
    }
    if value_start.norm() < 1e-9 {
        return Err(LtiError::ClosedLoopPoleOnContour {
            re: 0.0,
            im: omega_end,
        });
    }
    let clockwise_encirclements = -(phase_change / std::f64::consts::PI).round() as i32;
    let closed_loop_unstable = open_loop_unstable as i32 + clockwise_encirclements;
    if closed_loop_unstable < 0 {
        return Err(LtiError::NyquistInconsistent {
            open_loop_unstable,
            closed_loop_unstable,
        });
    }
    Ok(NyquistCount {
        open_loop_unstable,
        clockwise_encirclements,
        closed_loop_unstable,
    })
}

/// A semicircular detour to the right of poles on the imaginary axis at `j·omega`.
struct Indent {
    omega: f64,
    radius: f64,
}

/// Clusters the axis poles with `im > 0` (repeated modes of symmetric structures come in clusters).
fn axis_indents(poles: &[Pole], scale: f64) -> Vec<Indent> {
    let mut axis: Vec<&Pole> = poles
        .iter()
        .filter(|pole| {
            pole.im > 0.0
                && pole.re.abs() <= AXIS_TOLERANCE * scale
                && pole.natural_frequency > ORIGIN_TOLERANCE * scale
        })
        .collect();
    axis.sort_by(|first, second| first.im.total_cmp(&second.im));
    let mut indents: Vec<Indent> = Vec::new();
    let mut cluster: Vec<&Pole> = Vec::new();
    let close = |cluster: &[&Pole], indents: &mut Vec<Indent>| {
        if let (Some(first), Some(last)) = (cluster.first(), cluster.last()) {
            let half_spread = 0.5 * (last.im - first.im);
            let max_re = cluster.iter().map(|pole| pole.re.abs()).fold(0.0, f64::max);
            indents.push(Indent {
                omega: 0.5 * (first.im + last.im),
                radius: (10.0 * (half_spread + max_re)).max(MIN_INDENT * scale),
            });
        }
    };
    for pole in axis {
        if let Some(last) = cluster.last() {
            if pole.im - last.im > ORIGIN_TOLERANCE * scale {
                close(&cluster, &mut indents);
                cluster.clear();
            }
        }
        cluster.push(pole);
    }
    close(&cluster, &mut indents);
    indents
}

/// One piece of the upper half of the contour, parametrized by t ∈ [0, 1].
enum Piece {
    /// The imaginary axis from `j·low` to `j·high`, geometric in ω when `low > 0`.
    Axis { low: f64, high: f64 },
    /// `center + radius·e^{jθ}`, θ from `from_angle` to `to_angle` (rad).
    Arc {
        center: Complex64,
        radius: f64,
        from_angle: f64,
        to_angle: f64,
    },
}

impl Piece {
    /// The top frequency of an axis piece (rad/s), None for an arc.
    fn axis_end(&self) -> Option<f64> {
        match *self {
            Piece::Axis { high, .. } => Some(high),
            Piece::Arc { .. } => None,
        }
    }

    fn at(&self, t: f64) -> Complex64 {
        match *self {
            Piece::Axis { low, high } => {
                let omega = if low > 0.0 {
                    low * (high / low).powf(t)
                } else {
                    high * t
                };
                Complex64::new(0.0, omega)
            }
            Piece::Arc {
                center,
                radius,
                from_angle,
                to_angle,
            } => center + Complex64::from_polar(radius, from_angle + t * (to_angle - from_angle)),
        }
    }
}

/// The upper half contour: optional quarter circle at the origin, then axis pieces between the
/// sorted samples, with a semicircle for each indent.
fn contour(origin_radius: Option<f64>, mut samples: Vec<f64>, indents: &[Indent]) -> Vec<Piece> {
    enum Event<'a> {
        Sample(f64),
        Indent(&'a Indent),
    }
    samples.sort_by(f64::total_cmp);
    samples.dedup();
    let mut events: Vec<(f64, Event)> = samples
        .into_iter()
        .map(|omega| (omega, Event::Sample(omega)))
        .chain(
            indents
                .iter()
                .map(|indent| (indent.omega - indent.radius, Event::Indent(indent))),
        )
        .collect();
    events.sort_by(|first, second| first.0.total_cmp(&second.0));
    let mut pieces = Vec::new();
    if let Some(radius) = origin_radius {
        pieces.push(Piece::Arc {
            center: Complex64::new(0.0, 0.0),
            radius,
            from_angle: 0.0,
            to_angle: FRAC_PI_2,
        });
    }
    let mut position = origin_radius.unwrap_or(0.0);
    for (omega, event) in events {
        if omega > position {
            pieces.push(Piece::Axis {
                low: position,
                high: omega,
            });
        }
        position = match event {
            Event::Sample(omega) => omega,
            Event::Indent(indent) => {
                pieces.push(Piece::Arc {
                    center: Complex64::new(0.0, indent.omega),
                    radius: indent.radius,
                    from_angle: -FRAC_PI_2,
                    to_angle: FRAC_PI_2,
                });
                indent.omega + indent.radius
            }
        };
    }
    pieces
}

/// Phase change of `value(s)` along a piece between two parameters, bisecting until each step
/// turns by less than 45° and scales the modulus by less than e.
fn piece_phase_change(
    value: &impl Fn(Complex64) -> Result<Complex64, LtiError>,
    piece: &Piece,
    (t_start, value_start): (f64, Complex64),
    (t_end, value_end): (f64, Complex64),
    depth: u32,
) -> Result<f64, LtiError> {
    let ratio = value_end / value_start;
    let turn = ratio.arg();
    if depth >= MAX_DEPTH || (turn.abs() < FRAC_PI_4 && ratio.norm().ln().abs() < 1.0) {
        return Ok(turn);
    }
    let t_middle = 0.5 * (t_start + t_end);
    let value_middle = value(piece.at(t_middle))?;
    Ok(piece_phase_change(
        value,
        piece,
        (t_start, value_start),
        (t_middle, value_middle),
        depth + 1,
    )? + piece_phase_change(
        value,
        piece,
        (t_middle, value_middle),
        (t_end, value_end),
        depth + 1,
    )?)
}
