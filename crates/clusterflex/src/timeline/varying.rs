//! The time-varying simulation (`simulate --from T0 --to T1`): the vehicle at slices across the span,
//! each slice's coupled model, its modes tracked and sign-aligned through the slices
//! ([`super::tracking`]), and the linear model interpolated between the slices, integrated by diffsol
//! ([`clusterflex_dynamics::simulate_linear_varying`]). Where this is valid: docs/timeline.md,
//! "Time-varying simulation".

use super::tracking::{track_modes, ModeSlice, MAC_THRESHOLD};
use crate::simulate::{scenario_of, JobError, SimulationRun};
use clusterflex_dynamics::{
    coupled_model, simulate_linear_varying, CoupledModel, DynamicsOptions, ModeAlignment,
    NonlinearSettings, VaryingSlice,
};
use clusterflex_model::{vehicle_at, Timeline, TimelineError, Vehicle};
use rayon::prelude::*;
use serde_json::{json, Value};

/// Default spacing of the slices, s: RV-1's slowest-changing parameters (propellant, q) change by
/// under 1 % a second; the interpolation error falls with the square of the spacing (tested).
pub const DEFAULT_SLICE_STEP: f64 = 1.0;

/// The smallest slice spacing, s.
pub const MIN_SLICE_STEP: f64 = 1e-3;

/// What to simulate across the span.
#[derive(Debug, Clone, PartialEq)]
pub struct VaryingRequest {
    /// Model variant of every slice.
    pub options: DynamicsOptions,
    /// The ODE solver's method and tolerances.
    pub settings: NonlinearSettings,
    /// Flight time of the start, s.
    pub from: f64,
    /// Flight time of the end, s.
    pub to: f64,
    /// Largest spacing of the slices, s.
    pub slice_step: f64,
}

/// Why the time-varying simulation cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VaryingError {
    /// The file has no timeline.
    #[error(
        "the vehicle file has no [timeline]: a run across flight times needs one (docs/timeline.md)"
    )]
    NoTimeline,
    /// The span is empty or reversed.
    #[error("the run's start time {from} s must be before its end time {to} s")]
    EmptySpan {
        /// Start, s.
        from: f64,
        /// End, s.
        to: f64,
    },
    /// An end of the span is off the timeline.
    #[error(transparent)]
    Outside(#[from] TimelineError),
    /// The span contains an event or a step of the flight table.
    #[error(
        "the span {from} to {to} s crosses the {event} at {time} s, where the model changes at once \
         (its states, or a step in its parameters): end the run before {time} s, or start it at {time} s"
    )]
    AcrossEvent {
        /// Start, s.
        from: f64,
        /// End, s.
        to: f64,
        /// What happens.
        event: String,
        /// When, s.
        time: f64,
    },
    /// The slice spacing is out of range.
    #[error("the slice spacing {value} s is outside the allowed range [{MIN_SLICE_STEP}, ∞) s")]
    SliceStep {
        /// The value given.
        value: f64,
    },
    /// A tracked mode lost its identity between two slices.
    #[error(
        "mode track {track} between the slices at {earlier} and {later} s has MAC {mac:.3}, below {MAC_THRESHOLD}: \
         the modal coordinates would change identity (modes crossing or veering faster than the slices, or \
         leaving the kept set); use a smaller slice spacing or another number of modes"
    )]
    ModeSwap {
        /// Track, from 1.
        track: usize,
        /// Earlier slice, s.
        earlier: f64,
        /// Later slice, s.
        later: f64,
        /// The match's MAC.
        mac: f64,
    },
    /// A slice's model failed.
    #[error("the slice at t = {time} s failed")]
    Slice {
        /// Flight time, s.
        time: f64,
        /// What failed.
        #[source]
        source: JobError,
    },
    /// The scenario or the solver failed.
    #[error(transparent)]
    Job(#[from] JobError),
}

/// A finished time-varying simulation.
#[derive(Debug, Clone)]
pub struct VaryingRun {
    /// The simulation: the first slice's model, the scenario run (its duration the span) and the
    /// response, its times flight times.
    pub run: SimulationRun,
    /// Start and end, s.
    pub span: (f64, f64),
    /// The slices' times, s.
    pub slice_times: Vec<f64>,
    /// The smallest MAC of a tracked mode between neighbouring slices.
    pub min_mac: f64,
    /// The ODE solver's method and tolerances.
    pub settings: NonlinearSettings,
}

/// The slices of the span: every `step` from `from`, `to`, and the flight table's times inside the span
/// (where the parameters' rates change).
pub fn varying_slice_times(timeline: &Timeline, from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).ceil().max(1.0) as usize;
    let mut times: Vec<f64> = (0..n)
        .map(|k| from + k as f64 * step)
        .chain([to])
        .chain(
            timeline
                .points
                .iter()
                .map(|p| p.time)
                .filter(|&t| t > from && t < to),
        )
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * step);
    times
}

/// The first event or table step in (from, to]: (time, what).
fn first_jump(vehicle: &Vehicle, timeline: &Timeline, from: f64, to: f64) -> Option<(f64, String)> {
    let steps = timeline
        .points
        .windows(2)
        .filter(|p| p[0].time == p[1].time)
        .map(|p| (p[0].time, "step in the flight table".to_string()));
    timeline
        .events(vehicle)
        .into_iter()
        .chain(steps)
        .filter(|&(t, _)| t > from && t <= to)
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// Check the request against the vehicle's timeline.
fn check_span(vehicle: &Vehicle, request: &VaryingRequest) -> Result<(), VaryingError> {
    let timeline = vehicle.timeline.as_ref().ok_or(VaryingError::NoTimeline)?;
    let (from, to) = (request.from, request.to);
    if from.partial_cmp(&to) != Some(std::cmp::Ordering::Less) {
        return Err(VaryingError::EmptySpan { from, to });
    }
    for t in [from, to] {
        if !(t.is_finite() && t >= timeline.start() && t <= timeline.end()) {
            return Err(TimelineError::OutsideTimeline {
                time: t,
                start: timeline.start(),
                end: timeline.end(),
            }
            .into());
        }
    }
    if !(request.slice_step.is_finite() && request.slice_step >= MIN_SLICE_STEP) {
        return Err(VaryingError::SliceStep {
            value: request.slice_step,
        });
    }
    match first_jump(vehicle, timeline, from, to) {
        Some((time, event)) => Err(VaryingError::AcrossEvent {
            from,
            to,
            event,
            time,
        }),
        None => Ok(()),
    }
}

/// The coupled model at each time, in parallel.
pub fn slice_models(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    times: &[f64],
) -> Result<Vec<CoupledModel>, VaryingError> {
    times
        .par_iter()
        .map(|&time| {
            let failed = |source: JobError| VaryingError::Slice { time, source };
            let slice = vehicle_at(vehicle, time)?;
            coupled_model(&slice, options).map_err(|e| failed(e.into()))
        })
        .collect()
}

/// The modes of `models` (at `times`) tracked through them: each slice's alignment, and the smallest
/// MAC of a match.
///
/// # Errors
/// [`VaryingError::ModeSwap`] for a match below [`MAC_THRESHOLD`] or a track leaving the kept modes.
pub fn aligned_modes(
    models: &[CoupledModel],
    times: &[f64],
) -> Result<(Vec<ModeAlignment>, f64), VaryingError> {
    let mode_slices: Vec<ModeSlice> = models
        .iter()
        .map(|m| ModeSlice {
            bodies: &m.beam().bodies,
            basis: m.basis(),
        })
        .collect();
    let tracking = track_modes(&mode_slices);
    let n_modes = models[0].n_modes();
    let mut min_mac: f64 = 1.0;
    for s in 1..models.len() {
        for k in 0..n_modes {
            let mac = tracking.mac_to_previous[s].get(k).copied().flatten();
            let kept = tracking.mode[s].get(k).is_some_and(|&m| m < n_modes);
            if !kept || mac.is_none_or(|m| m < MAC_THRESHOLD) {
                return Err(VaryingError::ModeSwap {
                    track: k + 1,
                    earlier: times[s - 1],
                    later: times[s],
                    mac: mac.unwrap_or(0.0),
                });
            }
            min_mac = min_mac.min(mac.unwrap_or(1.0));
        }
    }
    let alignments = tracking
        .mode
        .iter()
        .zip(&tracking.sign)
        .map(|(mode, sign)| ModeAlignment {
            mode: mode[..n_modes].to_vec(),
            sign: sign[..n_modes].to_vec(),
        })
        .collect();
    Ok((alignments, min_mac))
}

/// Simulate from `request.from` to `request.to` with the model interpolated between slices.
pub fn run_varying(
    vehicle: &Vehicle,
    request: &VaryingRequest,
) -> Result<VaryingRun, VaryingError> {
    crate::use_sequential_kernels();
    check_span(vehicle, request)?;
    let timeline = vehicle.timeline.as_ref().ok_or(VaryingError::NoTimeline)?;
    let scenario = scenario_of(vehicle, Some(request.to - request.from))?;
    let times = varying_slice_times(timeline, request.from, request.to, request.slice_step);
    let models = slice_models(vehicle, &request.options, &times)?;
    let (alignments, min_mac) = aligned_modes(&models, &times)?;
    let slices: Vec<VaryingSlice> = times
        .iter()
        .zip(&models)
        .zip(&alignments)
        .map(|((&time, model), alignment)| VaryingSlice {
            time,
            model,
            alignment,
        })
        .collect();
    let response = simulate_linear_varying(&slices, &scenario, &request.settings)
        .map_err(|e| VaryingError::Job(e.into()))?;
    let model = models.into_iter().next().expect("one slice at least");
    Ok(VaryingRun {
        run: SimulationRun::new(model, scenario, response),
        span: (request.from, request.to),
        slice_times: times,
        min_mac,
        settings: request.settings,
    })
}

/// The `--json` summary: `simulate`'s, with the span, the slices and the solver's tolerances.
pub fn varying_json(vehicle: &Vehicle, run: &VaryingRun) -> Value {
    let mut summary = crate::simulate::simulation_json(vehicle, &run.run);
    summary["time"] = json!("flight time, s");
    summary["solver"]["relative_tolerance"] = json!(run.settings.relative_tolerance);
    summary["solver"]["absolute_tolerance"] = json!(run.settings.absolute_tolerance);
    summary["span_s"] = json!({"from": run.span.0, "to": run.span.1});
    summary["slices"] = json!({
        "times_s": run.slice_times,
        "interpolation": "linear in A, B, C, D between slices, modes tracked by MAC and sign-aligned",
        "min_mac": run.min_mac,
    });
    summary
}

/// Files written by `simulate --from T0 --to T1 --out DIR`: those of `simulate`, the summary with the
/// span and the slices.
pub fn varying_files(vehicle: &Vehicle, run: &VaryingRun) -> Vec<(String, Vec<u8>)> {
    let summary = serde_json::to_string_pretty(&varying_json(vehicle, run)).unwrap_or_default();
    crate::simulate::simulation_files(vehicle, &run.run)
        .into_iter()
        .map(|(name, bytes)| match name.as_str() {
            "summary.json" => (name, summary.clone().into_bytes()),
            _ => (name, bytes),
        })
        .collect()
}

/// The plain-text summary: `simulate`'s, after a line with the span and the slices.
pub fn varying_table(vehicle: &Vehicle, run: &VaryingRun) -> String {
    format!(
        "flight time {} to {} s, the linear model interpolated between {} slices (smallest MAC of a tracked \
         mode between slices {:.4}); relative tolerance {:e}\n{}",
        run.span.0,
        run.span.1,
        run.slice_times.len(),
        run.min_mac,
        run.settings.relative_tolerance,
        crate::simulate::simulation_table(vehicle, &run.run)
    )
}
