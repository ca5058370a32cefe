//! Margins of the attitude loop: the frequency grid, the bending and slosh modes' bands and peaks, their
//! gain or phase stabilization, the rigid-body margins outside every band, and the Nyquist and
//! eigenvalue stability checks (docs/frequency-domain.md §3–4). Units: frequency in rad/s, gain in dB
//! (`_db`), phase in degrees (`_deg`).

use super::attitude_loop::{attitude_loop, AttitudeLoop};
use super::participation::{
    characterize_eigenpairs, characterize_poles, well_conditioned, CharacterizedPole,
};
use crate::error::DynamicsError;
use crate::linear::linear_model;
use crate::model::CoupledModel;
use clusterflex_lti::{
    adaptive_grid, margins_sampled, nyquist_closed_loop_unstable_count_sampled, poles,
    resonance_peak_within, siso, AxisSamples, Complex64, GainMargin, GainMarginKind, LoopMargins,
    NyquistCount, PhaseMargin, Pole, ResonancePeak, Siso, AXIS_TOLERANCE,
};

/// Pass/fail criteria of the attitude loop and the size of its frequency grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopCriteria {
    /// Smallest rigid-body gain margin, dB, both ways (low: the gain may fall by this much; high: rise);
    /// default 6 dB, allowed (0, 40].
    pub rigid_gain_margin_db: f64,
    /// Smallest rigid-body phase margin, degrees; default 30°, allowed (0, 90].
    pub rigid_phase_margin_deg: f64,
    /// Attenuation a bending or slosh peak needs to count as gain-stabilized, dB (peak ≤ −this);
    /// default 6 dB, allowed (0, 60].
    pub mode_attenuation_db: f64,
    /// Smallest distance of the loop phase from −180° wherever a phase-stabilized mode lifts the gain
    /// above −`mode_attenuation_db`, degrees; default 30°, allowed (0, 90].
    pub mode_phase_margin_deg: f64,
    /// Points of the adaptive frequency grid; default 1000, allowed [50, 100000].
    pub n_points: usize,
}

impl Default for LoopCriteria {
    /// 6 dB and 30° for the rigid body, 6 dB attenuation and 30° for the modes, 1000 points.
    fn default() -> Self {
        LoopCriteria {
            rigid_gain_margin_db: 6.0,
            rigid_phase_margin_deg: 30.0,
            mode_attenuation_db: 6.0,
            mode_phase_margin_deg: 30.0,
            n_points: 1000,
        }
    }
}

/// One criterion of [`LoopCriteria`], to name it in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopCriterion {
    /// [`LoopCriteria::rigid_gain_margin_db`].
    RigidGainMargin,
    /// [`LoopCriteria::rigid_phase_margin_deg`].
    RigidPhaseMargin,
    /// [`LoopCriteria::mode_attenuation_db`].
    ModeAttenuation,
    /// [`LoopCriteria::mode_phase_margin_deg`].
    ModePhaseMargin,
    /// [`LoopCriteria::n_points`].
    GridPoints,
}

impl LoopCriterion {
    /// The criterion in words, e.g. "rigid-body gain margin".
    pub fn name(self) -> &'static str {
        match self {
            LoopCriterion::RigidGainMargin => "rigid-body gain margin",
            LoopCriterion::RigidPhaseMargin => "rigid-body phase margin",
            LoopCriterion::ModeAttenuation => "mode attenuation",
            LoopCriterion::ModePhaseMargin => "mode phase margin",
            LoopCriterion::GridPoints => "frequency grid points",
        }
    }
}

impl std::fmt::Display for LoopCriterion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl LoopCriteria {
    /// Checks every criterion against its allowed range (see [`LoopCriteria`]).
    ///
    /// # Errors
    /// [`DynamicsError::CriterionOutOfRange`] for the first criterion outside its range.
    pub fn check(&self) -> Result<(), DynamicsError> {
        // (criterion, value, exclusive lower bound, inclusive upper bound, the range in words)
        let checks: [(LoopCriterion, f64, f64, f64, &'static str); 5] = [
            (
                LoopCriterion::RigidGainMargin,
                self.rigid_gain_margin_db,
                0.0,
                40.0,
                "(0, 40] dB",
            ),
            (
                LoopCriterion::RigidPhaseMargin,
                self.rigid_phase_margin_deg,
                0.0,
                90.0,
                "(0, 90] degrees",
            ),
            (
                LoopCriterion::ModeAttenuation,
                self.mode_attenuation_db,
                0.0,
                60.0,
                "(0, 60] dB",
            ),
            (
                LoopCriterion::ModePhaseMargin,
                self.mode_phase_margin_deg,
                0.0,
                90.0,
                "(0, 90] degrees",
            ),
            (
                LoopCriterion::GridPoints,
                self.n_points as f64,
                49.0,
                100_000.0,
                "[50, 100000]",
            ),
        ];
        for (criterion, value, low, high, allowed) in checks {
            if !(value.is_finite() && value > low && value <= high) {
                return Err(DynamicsError::CriterionOutOfRange {
                    criterion,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// Half-width of a mode's band, in half-bandwidths σ = max(|re|, 10⁻⁴ im): the reach of the
/// adaptive grid's points around the pole (capped by [`MAX_BAND_FRACTION`]). A crossing inside a band
/// belongs to that mode.
pub const MODE_BAND: f64 = 20.0;

/// Relative tolerance of a band's edge for the grid points: the adaptive grid's outermost points around
/// a pole lie at 20 half-bandwidths, on the edge of the band itself (to rounding), so a point within
/// this share of the half-width beyond it counts as inside and rounding of σ does not decide.
pub const BAND_EDGE_TOLERANCE: f64 = 1e-9;

/// How a bending or slosh mode is kept stable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stabilization {
    /// Its peak loop gain is at most −`mode_attenuation_db`.
    Gain,
    /// Its peak is higher: the loop phase must keep away from −180° where the gain is high.
    Phase,
}

/// One bending or slosh mode in the loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ModePeak {
    /// The open-loop pole of the mode (of L's realization), with its character.
    pub pole: CharacterizedPole,
    /// The peak of |L(jω)| near it.
    pub peak: ResonancePeak,
    /// Gain- or phase-stabilized.
    pub stabilization: Stabilization,
    /// For a phase-stabilized mode: the smallest |arg L + 180°| (degrees) over the peak and the grid
    /// points of the mode's band where |L| ≥ −`mode_attenuation_db`.
    pub phase_distance_deg: Option<f64>,
    /// Meets the criterion of its kind.
    pub pass: bool,
}

/// The rigid-body margins: the worst crossings outside every mode's band.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidMargins {
    /// The low-frequency gain margin (gain may fall by |margin_db|), the Low crossing nearest 0 dB.
    pub low_gain_margin: Option<GainMargin>,
    /// The high-frequency gain margin, the smallest High crossing.
    pub high_gain_margin: Option<GainMargin>,
    /// The phase margin, the smallest over the gain crossovers.
    pub phase_margin: Option<PhaseMargin>,
}

/// The margins of one variant's attitude loop.
#[derive(Debug, Clone)]
pub struct AttitudeMargins {
    /// The coupled model (PD control).
    pub model: CoupledModel,
    /// The criteria applied.
    pub criteria: LoopCriteria,
    /// The loop.
    pub attitude_loop: AttitudeLoop,
    /// Frequency grid, rad/s (adaptive around the open-loop poles).
    pub grid: Vec<f64>,
    /// L(jω) on the grid.
    pub response: Vec<Complex64>,
    /// Every phase and gain crossover.
    pub crossings: LoopMargins,
    /// Which crossings belong to a mode band: for each gain margin and phase margin, the index into
    /// `modes` or `None` (rigid).
    pub gain_margin_owner: Vec<Option<usize>>,
    /// As `gain_margin_owner`, for the phase margins.
    pub phase_margin_owner: Vec<Option<usize>>,
    /// Rigid-body margins.
    pub rigid: RigidMargins,
    /// Bending and slosh modes, by frequency.
    pub modes: Vec<ModePeak>,
    /// Open-loop poles of L (characterized).
    pub open_loop_poles: Vec<CharacterizedPole>,
    /// The Nyquist count of 1 + L.
    pub nyquist: NyquistCount,
    /// Right-half-plane poles of the closed loop (`linear_model` with PD control), counted directly.
    pub closed_loop_unstable: usize,
    /// Rigid margins, every mode and closed-loop stability all meet the criteria.
    pub pass: bool,
}

impl AttitudeMargins {
    /// The rigid-body criteria hold (absent crossings impose nothing).
    pub fn rigid_pass(&self) -> bool {
        let c = &self.criteria;
        self.rigid
            .low_gain_margin
            .is_none_or(|m| -m.margin_db >= c.rigid_gain_margin_db)
            && self
                .rigid
                .high_gain_margin
                .is_none_or(|m| m.margin_db >= c.rigid_gain_margin_db)
            && self
                .rigid
                .phase_margin
                .is_none_or(|m| m.margin_deg >= c.rigid_phase_margin_deg)
    }
}

/// Frequency grid of a loop: [`adaptive_grid`] from 0.01 rad/s to 3 × the highest lightly damped pole
/// (at least 10/τ and 100 rad/s), with `n_points` points.
fn loop_grid(
    open_poles: &[Pole],
    cm: &CoupledModel,
    n_points: usize,
) -> Result<Vec<f64>, DynamicsError> {
    let highest = open_poles
        .iter()
        .filter(|p| p.im > 0.0 && p.damping_ratio.abs() < 0.2)
        .map(|p| p.im)
        .fold(0.0, f64::max);
    let w_max = (3.0 * highest)
        .max(10.0 / cm.control().time_constant)
        .max(100.0);
    Ok(adaptive_grid(open_poles, 0.01, w_max, n_points)?)
}

/// A mode's band never reaches further than this share of its frequency from it: a well-damped
/// bending mode (RV-1's elastic connections damp some to ζ ≈ 0.05, so 20 σ ≈ ω) must not claim the
/// rigid-body crossings an order of magnitude below it.
pub const MAX_BAND_FRACTION: f64 = 0.3;

fn half_bandwidth(pole: &Pole) -> f64 {
    pole.re.abs().max(1e-4 * pole.im)
}

/// Half-width of a mode's band, rad/s: [`MODE_BAND`] half-bandwidths, at most [`MAX_BAND_FRACTION`] of ω.
fn band_half_width(pole: &Pole) -> f64 {
    (MODE_BAND * half_bandwidth(pole)).min(MAX_BAND_FRACTION * pole.im)
}

/// The mode whose band holds `omega`, the nearest in band widths when bands overlap.
fn owner(omega: f64, modes: &[ModePeak]) -> Option<usize> {
    modes
        .iter()
        .enumerate()
        .map(|(idx, m)| {
            (
                idx,
                (omega - m.pole.pole.im).abs() / band_half_width(&m.pole.pole),
            )
        })
        .filter(|&(_, distance)| distance <= 1.0)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(idx, _)| idx)
}

/// Angle wrapped into (−180°, 180°].
fn wrap_deg(angle: f64) -> f64 {
    let wrapped = angle - 360.0 * (angle / 360.0).round();
    if wrapped <= -180.0 {
        wrapped + 360.0
    } else {
        wrapped
    }
}

fn mode_peak(
    channel: &Siso,
    pole: CharacterizedPole,
    window: (f64, f64),
    grid: &[f64],
    response: &[Complex64],
    criteria: &LoopCriteria,
) -> Result<ModePeak, DynamicsError> {
    let peak = resonance_peak_within(|w| channel.response(w), &pole.pole, window.0, window.1)?;
    let threshold_db = -criteria.mode_attenuation_db;
    if peak.gain_db <= threshold_db {
        return Ok(ModePeak {
            pole,
            peak,
            stabilization: Stabilization::Gain,
            phase_distance_deg: None,
            pass: true,
        });
    }
    let band = band_half_width(&pole.pole);
    let threshold = 10f64.powf(threshold_db / 20.0);
    let distance = grid
        .iter()
        .zip(response)
        .filter(|(w, l)| {
            (**w - pole.pole.im).abs() <= band * (1.0 + BAND_EDGE_TOLERANCE)
                && l.norm() >= threshold
        })
        .map(|(_, l)| l.arg().to_degrees())
        .chain([peak.phase_deg])
        .map(|phase| wrap_deg(phase + 180.0).abs())
        .fold(f64::INFINITY, f64::min);
    Ok(ModePeak {
        pole,
        peak,
        stabilization: Stabilization::Phase,
        phase_distance_deg: Some(distance),
        pass: distance >= criteria.mode_phase_margin_deg,
    })
}

/// Margins of the attitude loop of `cm` (PD control) on an adaptive grid of `criteria.n_points`.
pub fn margins_of(
    cm: &CoupledModel,
    criteria: &LoopCriteria,
) -> Result<AttitudeMargins, DynamicsError> {
    margins_given(cm, criteria, None)
}

/// As [`margins_of`], with the closed loop's poles given: `poles(&linear_model(cm))` (every pole
/// of `cm`'s linear model with PD control, as the caller computed them for other uses), so they are
/// not computed again.
pub fn margins_with_closed_poles(
    cm: &CoupledModel,
    criteria: &LoopCriteria,
    closed_poles: &[Pole],
) -> Result<AttitudeMargins, DynamicsError> {
    margins_given(cm, criteria, Some(closed_poles))
}

/// [`margins_with_closed_poles`], computing the closed-loop poles when they are not given.
fn margins_given(
    cm: &CoupledModel,
    criteria: &LoopCriteria,
    closed_poles: Option<&[Pole]>,
) -> Result<AttitudeMargins, DynamicsError> {
    criteria.check()?;
    let attitude_loop = attitude_loop(cm)?;
    let open = &attitude_loop.open_loop;
    let channel = siso(open, 0, 0)?;
    // The channel's modal form already holds L's eigendecomposition (of the balanced realization);
    // a defective L is characterized as `characterize_poles` does it.
    let open_loop_poles = match channel.eigenpairs() {
        Some(pairs) if pairs.iter().all(|(p, w)| well_conditioned(p, w)) => {
            characterize_eigenpairs(pairs, &attitude_loop.states, cm)
        }
        _ => characterize_poles(open, &attitude_loop.states, cm)?,
    };
    let plain: Vec<Pole> = open_loop_poles.iter().map(|p| p.pole.clone()).collect();
    let grid = loop_grid(&plain, cm, criteria.n_points)?;
    let response = grid
        .iter()
        .map(|&w| channel.response(w))
        .collect::<Result<Vec<_>, _>>()?;
    let crossings = margins_sampled(|w| channel.response(w), &grid, &response)?;
    let mut mode_poles: Vec<&CharacterizedPole> = open_loop_poles
        .iter()
        .filter(|p| p.pole.im > 0.0 && p.character.is_mode())
        .collect();
    mode_poles.sort_by(|a, b| a.pole.im.total_cmp(&b.pole.im));
    let modes = (0..mode_poles.len())
        .map(|k| {
            // Each mode's peak is searched only up to halfway to its neighbours.
            let im = |j: usize| mode_poles[j].pole.im;
            let window = (
                if k > 0 {
                    0.5 * (im(k - 1) + im(k))
                } else {
                    0.0
                },
                if k + 1 < mode_poles.len() {
                    0.5 * (im(k) + im(k + 1))
                } else {
                    f64::INFINITY
                },
            );
            mode_peak(
                &channel,
                mode_poles[k].clone(),
                window,
                &grid,
                &response,
                criteria,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let gain_margin_owner: Vec<Option<usize>> = crossings
        .gain_margins
        .iter()
        .map(|m| owner(m.omega, &modes))
        .collect();
    let phase_margin_owner: Vec<Option<usize>> = crossings
        .phase_margins
        .iter()
        .map(|m| owner(m.omega, &modes))
        .collect();
    let rigid_gain = |kind: GainMarginKind| {
        crossings
            .gain_margins
            .iter()
            .zip(&gain_margin_owner)
            .filter(|(m, o)| o.is_none() && m.kind == kind)
            .map(|(m, _)| *m)
            .min_by(|a, b| a.margin_db.abs().total_cmp(&b.margin_db.abs()))
    };
    let rigid = RigidMargins {
        low_gain_margin: rigid_gain(GainMarginKind::Low),
        high_gain_margin: rigid_gain(GainMarginKind::High),
        phase_margin: crossings
            .phase_margins
            .iter()
            .zip(&phase_margin_owner)
            .filter(|(_, o)| o.is_none())
            .map(|(m, _)| *m)
            .min_by(|a, b| a.margin_deg.total_cmp(&b.margin_deg)),
    };
    // lti takes poles within ORIGIN_TOLERANCE·scale of 0 as origin poles (scale: the largest pole modulus or
    // the grid top) and indents around them; RV-1's slow open-loop drift divergence (0.027 1/s) must stay
    // outside that disc, so the Nyquist base grid stops at the largest pole modulus.
    let largest = plain
        .iter()
        .map(|p| p.natural_frequency)
        .fold(0.0, f64::max);
    let nyquist_grid: Vec<f64> = grid.iter().copied().filter(|&w| w <= largest).collect();
    let nyquist_grid = if nyquist_grid.len() >= 2 {
        nyquist_grid
    } else {
        grid.clone()
    };
    let known = AxisSamples {
        omegas: &grid,
        values: &response,
    };
    let nyquist = nyquist_closed_loop_unstable_count_sampled(
        |s| channel.transfer(s),
        &plain,
        &nyquist_grid,
        known,
    )?;
    let computed;
    let closed_poles = match closed_poles {
        Some(given) => given,
        None => {
            computed = poles(&linear_model(cm)?)?;
            &computed
        }
    };
    let scale = closed_poles
        .iter()
        .map(|p| p.natural_frequency)
        .fold(1.0, f64::max);
    let closed_loop_unstable = closed_poles
        .iter()
        .filter(|p| p.re > AXIS_TOLERANCE * scale)
        .count();
    let mut run = AttitudeMargins {
        model: cm.clone(),
        criteria: *criteria,
        attitude_loop,
        grid,
        response,
        crossings,
        gain_margin_owner,
        phase_margin_owner,
        rigid,
        modes,
        open_loop_poles,
        nyquist,
        closed_loop_unstable,
        pass: false,
    };
    run.pass = run.rigid_pass()
        && run.modes.iter().all(|m| m.pass)
        && run.nyquist.closed_loop_unstable == 0;
    Ok(run)
}
