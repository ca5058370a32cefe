//! Scenarios → time responses, by the exact linear model or the nonlinear equations.

use crate::error::DynamicsError;
use crate::force::force_point;
use crate::initial::initial_state;
use crate::layout::{Lateral, Planar};
use crate::linear::{linear_system, point_force_column, CommandRate, Layout};
use crate::loads::{
    linear_loads, nonlinear_sample_loads, LoadHistory, LoadModel, LoadScratch, LoadSeries,
};
use crate::model::{CoupledModel, ModalPoint};
use crate::nonlinear::{
    actuator, angle_of, dot, point_bodies, rhs, row_major, sensed, Inputs, Kinematics, NlLayout,
    RhsTables, Workspace,
};
use crate::outputs::Output;
use crate::signals::{Invariant, OutputKind};
use clusterflex_model::{ForceImpulse, GimbalPulse, Gust, Scenario};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};
use std::cell::{Cell, RefCell};

/// Integral and proportional gains of the explicit methods' step-size controller (diffsol's exponents
/// kI/(order + 1) and kP/(order + 1) on its *squared* error norm, so these are kI = 0.3, kP = 0.4 in
/// the usual convention, Gustafsson's PI values; diffsol's defaults are 0.5 and 0). Measured on RV-1
/// (20 modes, the default gust, the 3/8 rule): 14 866 evaluations with (0.5, 0), 13 926 with
/// (0.2, 0), 12 994 with (0.15, 0.2), 14 458 with (0.15, 0.4).
const EXPLICIT_STEP_INTEGRAL_GAIN: f64 = 0.15;
const EXPLICIT_STEP_PROPORTIONAL_GAIN: f64 = 0.2;

/// Largest number of output samples, the model crate's limit (so `check` refuses what this refuses).
const MAX_SAMPLES: f64 = clusterflex_model::MAX_OUTPUT_SAMPLES as f64;

/// One named time history.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// What the channel is: stages select channels by kind, never by name.
    pub kind: OutputKind,
    /// Stable name (docs/dynamics.md §7), e.g. `vertex_core`: `kind`'s name.
    pub name: String,
    /// SI unit, e.g. `m`.
    pub unit: String,
    /// One value per sample time.
    pub values: Vec<f64>,
}

/// How a response was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverMethod {
    /// The linear model's exact solution: the matrix exponential with a first-order hold of the inputs.
    MatrixExponential,
    /// The nonlinear equations integrated by this ODE method.
    Ode(NonlinearMethod),
    /// A linear model interpolated between timeline slices, integrated by this ODE method.
    InterpolatedLinear {
        /// The ODE method.
        method: NonlinearMethod,
        /// How many slices the model is interpolated between.
        slices: usize,
    },
}

impl SolverMethod {
    /// The method in words, as the products show it, e.g. `BDF 1-5, adaptive (diffsol)`.
    pub fn name(self) -> &'static str {
        match self {
            SolverMethod::MatrixExponential => "matrix exponential (first-order hold)",
            SolverMethod::Ode(method) | SolverMethod::InterpolatedLinear { method, .. } => {
                ode_name(method)
            }
        }
    }
}

/// An ODE method in words.
fn ode_name(method: NonlinearMethod) -> &'static str {
    match method {
        NonlinearMethod::ExplicitFifthOrder => "Tsitouras 5(4), adaptive (diffsol)",
        NonlinearMethod::Explicit => "Runge–Kutta 3/8 rule 4(3) FSAL, adaptive (diffsol)",
        NonlinearMethod::Implicit => "BDF 1-5, adaptive (diffsol)",
        NonlinearMethod::ImplicitRungeKutta => "ESDIRK 3(4), adaptive (diffsol)",
    }
}

impl std::fmt::Display for SolverMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())?;
        match self {
            SolverMethod::InterpolatedLinear { slices, .. } => {
                write!(f, ", linear model interpolated between {slices} slices")
            }
            _ => Ok(()),
        }
    }
}

/// What the solver did.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverStats {
    /// The solution method.
    pub method: SolverMethod,
    /// Number of states integrated.
    pub n_states: usize,
    /// Right-hand-side evaluations (0 for the linear solver).
    pub n_rhs_evaluations: usize,
    /// Accepted internal steps (the output steps for the linear solver).
    pub n_steps: usize,
}

/// Sampled response at t_k = k · output_step, k = 0 … ⌊duration/output_step⌋.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeResponse {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Channels, in the order of docs/dynamics.md §7.
    pub channels: Vec<Channel>,
    /// Solver statistics.
    pub stats: SolverStats,
}

impl TimeResponse {
    /// The channel with this name.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// ODE method of the nonlinear solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonlinearMethod {
    /// Kutta's fourth-order 3/8 rule with a third-order embedded error estimate from its
    /// first-same-as-last fifth stage (diffsol's explicit Runge–Kutta with the tableau of
    /// `rk38_fsal`): of the explicit methods here, the largest stable step per evaluation for lightly
    /// damped modes, which hold the step of a flexible vehicle (docs/dynamics.md §9).
    Explicit,
    /// Tsitouras 5(4) explicit Runge–Kutta (diffsol `tsit45`): fewer steps at tight tolerances, but
    /// stable only to |λ| h ≈ 1.9 for a mode with 1 % damping (the fourth-order methods: 2.8).
    ExplicitFifthOrder,
    /// Variable-order BDF with a finite-difference Jacobian (diffsol `bdf`).
    Implicit,
    /// ESDIRK 3(4), L-stable, finite-difference Jacobian (diffsol `esdirk34`).
    ImplicitRungeKutta,
}

/// Settings of the nonlinear solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearSettings {
    /// Relative tolerance of the adaptive step (default 1e-6).
    pub relative_tolerance: f64,
    /// Absolute tolerance (default 1e-9) in each state's SI unit, except for the modal coordinates
    /// and their rates, which are held to the deflection they make: this many metres (m/s) at the
    /// mode's largest nodal deflection (docs/dynamics.md §9).
    pub absolute_tolerance: f64,
    /// Integration method (default explicit).
    pub method: NonlinearMethod,
    /// Add the conserved quantities as channels (`energy_*`, `momentum_x`, `momentum_y`,
    /// `angular_momentum`), for checks.
    pub invariant_channels: bool,
}

impl Default for NonlinearSettings {
    fn default() -> Self {
        NonlinearSettings {
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-9,
            method: NonlinearMethod::Explicit,
            invariant_channels: false,
        }
    }
}

impl NonlinearSettings {
    /// Defaults with this relative tolerance.
    pub fn with_tolerance(relative_tolerance: f64) -> NonlinearSettings {
        NonlinearSettings {
            relative_tolerance,
            ..NonlinearSettings::default()
        }
    }
}

pub(crate) fn out_of_range(quantity: &'static str, value: f64, allowed: &str) -> DynamicsError {
    DynamicsError::ScenarioOutOfRange {
        quantity,
        value,
        allowed: allowed.to_string(),
    }
}

/// Sample times of a scenario, after checking duration and step.
pub(crate) fn sample_times(scenario: &Scenario) -> Result<Vec<f64>, DynamicsError> {
    let (duration, step) = (scenario.duration, scenario.output_step);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(out_of_range("duration", duration, "(0, ∞) s"));
    }
    if !(step.is_finite() && step > 0.0 && step <= duration) {
        return Err(out_of_range(
            "output_step",
            step,
            &format!("(0, {duration}] s (at most the duration)"),
        ));
    }
    let n_samples = clusterflex_model::n_output_samples(duration, step);
    if n_samples > MAX_SAMPLES {
        return Err(out_of_range(
            "output_step",
            step,
            &format!("[duration / {}, duration] s: {n_samples:e} samples over {duration} s is more than {MAX_SAMPLES:e}", MAX_SAMPLES - 1.0),
        ));
    }
    let n = n_samples - 1.0;
    Ok((0..=n as usize).map(|k| k as f64 * step).collect())
}

/// Scenario inputs as functions of time.
pub(crate) struct ScenarioInputs<'a> {
    gust: Option<&'a Gust>,
    pulse: Option<GimbalPulse>,
    force: Option<ForceImpulse>,
}

impl Inputs for ScenarioInputs<'_> {
    fn wind(&self, t: f64) -> f64 {
        self.gust.map_or(0.0, |g| g.velocity(t))
    }
    fn command(&self, t: f64) -> f64 {
        match self.pulse {
            Some(p) if t >= p.start && t < p.end() => p.amplitude,
            _ => 0.0,
        }
    }
}

impl ScenarioInputs<'_> {
    pub(crate) fn of(scenario: &Scenario) -> ScenarioInputs<'_> {
        ScenarioInputs {
            gust: scenario.gust.as_ref(),
            pulse: scenario.gimbal_pulse,
            force: scenario.force_impulse,
        }
    }
    /// The force impulse's lateral force at `t`, N (0 without one).
    pub(crate) fn force(&self, t: f64) -> f64 {
        self.force.map_or(0.0, |f| f.force(t))
    }
    /// Where the piecewise-constant inputs (gimbal pulse, force impulse) jump, s, in time order.
    pub(crate) fn edges(&self) -> Vec<f64> {
        let pulse = self.pulse.map(|p| [p.start, p.end()]);
        let force = self.force.map(|f| [f.start, f.end()]);
        let mut t: Vec<f64> = pulse.into_iter().chain(force).flatten().collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }
    /// Times where an input jumps or kinks, for the nonlinear solver to stop at.
    fn breakpoints(&self) -> Vec<f64> {
        let mut t = Vec::new();
        match self.gust {
            Some(Gust::OneMinusCosine {
                start, duration, ..
            }) => t.extend([*start, start + duration]),
            Some(Gust::Step { start, .. }) => t.push(*start),
            Some(Gust::Table(rows)) => t.extend(rows.iter().map(|r| r.0)),
            None => {}
        }
        t.extend(self.edges());
        t
    }
}

/// Output histories (one per output of `sys`, at the sample times `t`): exact for a wind linear between samples and for the gimbal pulse
/// and the force impulse, whose edges split the run into segments of constant command and force (an edge
/// between samples gets its own short step), so no edge is smeared over an output step. `sys` has the
/// inputs (wind, command) or (wind, command, force).
fn linear_outputs(
    sys: &clusterflex_lti::StateSpace,
    scenario: &Scenario,
    inputs: &ScenarioInputs,
    t: &[f64],
    x0: Vec<f64>,
) -> Result<Vec<Vec<f64>>, DynamicsError> {
    // `t` is `sample_times`'s, which holds t₀ = 0 at least (it refuses a duration or step that would
    // leave the grid empty), so `last` always has a value.
    let t_end = *t.last().expect("sample_times gives at least t = 0");
    let mut edges: Vec<f64> = inputs
        .edges()
        .into_iter()
        .filter(|&e| e > 0.0 && e < t_end)
        .collect();
    edges.push(t_end);
    let with_force = sys.n_inputs() == 3;
    let step = scenario.output_step;
    // Samples within round-off of an edge count as on it.
    let on_grid = |x: f64| (x / step).round() * step;
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * step;
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); sys.n_outputs()];
    // The output step's discretization, made once for every segment that runs on the grid.
    let mut on_step: Option<clusterflex_lti::Discrete> = None;
    let (mut x, mut t_now) = (x0, 0.0);
    let mut next = 0;
    for &edge in &edges {
        let command = inputs.command(0.5 * (t_now + edge));
        let force = inputs.force(0.5 * (t_now + edge));
        let at = |tk: f64| {
            let mut u = vec![inputs.wind(tk), command];
            u.extend(with_force.then_some(force));
            u
        };
        // Reach the grid if the segment starts between samples.
        if next < t.len() && !near(t[next], t_now) && t[next] <= edge + 1e-9 * step {
            x = advance(sys, t[next] - t_now, [at(t_now), at(t[next])], &x)?;
            t_now = t[next];
        }
        let last = t
            .iter()
            .rposition(|&tk| tk <= edge + 1e-9 * step)
            .unwrap_or(0);
        if next <= last && near(t[next], t_now) {
            let samples: Vec<Vec<f64>> = t[next..=last].iter().map(|&tk| at(tk)).collect();
            let discrete = match on_step.take() {
                Some(discrete) => discrete,
                None => clusterflex_lti::discretize(sys, step)?,
            };
            let r = clusterflex_lti::simulate_outputs(&discrete, &samples, &x)?;
            on_step = Some(discrete);
            let n_new = samples.len();
            // The sample on the edge itself belongs to the next segment (the command is right-continuous).
            let keep = if near(t[last], edge) && edge < t_end {
                n_new - 1
            } else {
                n_new
            };
            for (values, mut history) in out.iter_mut().zip(r.histories) {
                history.truncate(keep);
                if values.is_empty() {
                    *values = history;
                } else {
                    values.extend_from_slice(&history);
                }
            }
            x = r.final_state;
            t_now = on_grid(t[last]);
            next += keep;
        }
        if !near(t_now, edge) && edge < t_end {
            x = advance(sys, edge - t_now, [at(t_now), at(edge)], &x)?;
            t_now = edge;
        }
    }
    Ok(out)
}

/// The state `dt` after `x`, inputs linear between `inputs[0]` and `inputs[1]`.
fn advance(
    sys: &clusterflex_lti::StateSpace,
    dt: f64,
    inputs: [Vec<f64>; 2],
    x: &[f64],
) -> Result<Vec<f64>, DynamicsError> {
    let discrete = clusterflex_lti::discretize(sys, dt)?;
    Ok(clusterflex_lti::simulate_outputs(&discrete, &inputs, x)?.final_state)
}

/// Exact response of [`crate::linear_model`] (matrix exponential; wind linear between output samples, gimbal
/// pulse edges exact).
pub fn simulate_linear(
    cm: &CoupledModel,
    scenario: &Scenario,
) -> Result<TimeResponse, DynamicsError> {
    let (sys, kinds) = linear_system(cm, CommandRate::Held)?;
    let (t, outputs) = linear_run(cm, scenario, &sys)?;
    Ok(linear_response(cm, &sys, &kinds, t, outputs))
}

/// [`simulate_linear`] with the structural loads of `loads` (docs/loads.md): the load rows are outputs
/// of the same exact solution.
pub fn simulate_linear_with_loads(
    cm: &CoupledModel,
    loads: &LoadModel,
    scenario: &Scenario,
) -> Result<(TimeResponse, LoadHistory), DynamicsError> {
    let (sys, kinds) = linear_system(cm, CommandRate::Held)?;
    // With a force impulse its force is a third input, and a load item at its point.
    let (sys_u, force_at) = match &scenario.force_impulse {
        Some(impulse) => (
            with_force_input(cm, &sys, impulse)?,
            Some(loads.point_rows(cm, impulse.body, impulse.station)),
        ),
        None => (sys.clone(), None),
    };
    let rows = linear_loads(cm, loads, &sys_u, force_at.as_ref());
    let n_out = sys.n_outputs();
    let to_faer =
        |m: &nalgebra::DMatrix<f64>| faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)]);
    let (c, d) = (to_faer(&rows.c), to_faer(&rows.d));
    let (a_u, b_u, _, _, mut names) = sys_u.clone().into_parts();
    names
        .outputs
        .extend((0..c.nrows()).map(|k| format!("load_row_{k}")));
    let with_loads = clusterflex_lti::StateSpace::new(
        a_u,
        b_u,
        faer::Mat::from_fn(n_out + c.nrows(), sys.n_states(), |i, j| {
            if i < n_out {
                sys.c()[(i, j)]
            } else {
                c[(i - n_out, j)]
            }
        }),
        faer::Mat::from_fn(n_out + d.nrows(), sys_u.n_inputs(), |i, j| {
            if i < n_out {
                sys_u.d()[(i, j)]
            } else {
                d[(i - n_out, j)]
            }
        }),
        names,
    )?;
    let (t, mut outputs) = linear_run_with_inputs(cm, scenario, &with_loads)?;
    let load_rows = outputs.split_off(n_out);
    // Output row of each modal coordinate η_i (the linear model outputs every one).
    let modal_rows: Vec<usize> = kinds
        .iter()
        .enumerate()
        .filter(|(_, kind)| matches!(kind, OutputKind::Modal { .. }))
        .map(|(row, _)| row)
        .collect();
    debug_assert_eq!(modal_rows.len(), cm.n_modes());
    let eta = |i: usize, k: usize| outputs[modal_rows[i]][k];
    let history = loads.history(t.clone(), rows.series(loads, load_rows, eta));
    Ok((linear_response(cm, &sys, &kinds, t, outputs), history))
}

/// Sample times and output histories of the linear system `sys` of `cm` (inputs wind and command)
/// over the scenario, with the force impulse's input added when the scenario has one.
fn linear_run(
    cm: &CoupledModel,
    scenario: &Scenario,
    sys: &clusterflex_lti::StateSpace,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), DynamicsError> {
    match &scenario.force_impulse {
        Some(impulse) => linear_run_with_inputs(cm, scenario, &with_force_input(cm, sys, impulse)?),
        None => linear_run_with_inputs(cm, scenario, sys),
    }
}

/// [`linear_run`] of a `sys` that already has the scenario's inputs: (wind, command), and the force
/// when the scenario has a force impulse.
fn linear_run_with_inputs(
    cm: &CoupledModel,
    scenario: &Scenario,
    sys: &clusterflex_lti::StateSpace,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), DynamicsError> {
    let t = sample_times(scenario)?;
    let x0 = initial_state::<Lateral>(cm, scenario)?;
    let inputs = ScenarioInputs::of(scenario);
    let outputs = linear_outputs(sys, scenario, &inputs, &t, x0)?;
    Ok((t, outputs))
}

/// `sys` with a third input, the force impulse's lateral force (N), whose B column is
/// [`point_force_column`] and whose D column is zero.
pub(crate) fn with_force_input(
    cm: &CoupledModel,
    sys: &clusterflex_lti::StateSpace,
    impulse: &ForceImpulse,
) -> Result<clusterflex_lti::StateSpace, DynamicsError> {
    let column = point_force_column(cm, &force_point(cm, impulse)?)?;
    let n_u = sys.n_inputs();
    let (a, _, c, _, mut names) = sys.clone().into_parts();
    names.inputs.push("force_impulse".into());
    let with_force = clusterflex_lti::StateSpace::new(
        a,
        faer::Mat::from_fn(sys.n_states(), n_u + 1, |i, j| {
            if j < n_u {
                sys.b()[(i, j)]
            } else {
                column[i]
            }
        }),
        c,
        faer::Mat::from_fn(sys.n_outputs(), n_u + 1, |i, j| {
            if j < n_u {
                sys.d()[(i, j)]
            } else {
                0.0
            }
        }),
        names,
    )?;
    Ok(with_force)
}

fn linear_response(
    cm: &CoupledModel,
    sys: &clusterflex_lti::StateSpace,
    kinds: &[OutputKind],
    t: Vec<f64>,
    mut outputs: Vec<Vec<f64>>,
) -> TimeResponse {
    let channels = kinds
        .iter()
        .enumerate()
        .map(|(row, kind)| Channel {
            name: kind.name(),
            unit: kind.unit().to_string(),
            values: std::mem::take(&mut outputs[row]),
            kind: kind.clone(),
        })
        .collect();
    debug_assert_eq!(Layout::of(cm).n_x(), sys.n_states());
    TimeResponse {
        channels,
        stats: SolverStats {
            method: SolverMethod::MatrixExponential,
            n_states: sys.n_states(),
            n_rhs_evaluations: 0,
            n_steps: t.len() - 1,
        },
        t,
    }
}

/// The nonlinear equations integrated by diffsol with the adaptive method of `settings` (default:
/// the 3/8 rule 4(3), [`NonlinearMethod::Explicit`]).
pub fn simulate_nonlinear(
    cm: &CoupledModel,
    scenario: &Scenario,
    settings: &NonlinearSettings,
) -> Result<TimeResponse, DynamicsError> {
    let run = nonlinear_run(cm, scenario, settings)?;
    let inputs = ScenarioInputs::of(scenario);
    Ok(nonlinear_response(cm, run, &inputs, settings))
}

/// [`simulate_nonlinear`] with the structural loads of `loads` (docs/loads.md), from every sample's
/// state and its derivative by the right-hand side.
pub fn simulate_nonlinear_with_loads(
    cm: &CoupledModel,
    loads: &LoadModel,
    scenario: &Scenario,
    settings: &NonlinearSettings,
) -> Result<(TimeResponse, LoadHistory), DynamicsError> {
    let run = nonlinear_run(cm, scenario, settings)?;
    let inputs = ScenarioInputs::of(scenario);
    let force_at = match &scenario.force_impulse {
        Some(impulse) => Some((
            force_point(cm, impulse)?,
            loads.point_rows(cm, impulse.body, impulse.station),
        )),
        None => None,
    };
    let tables = RhsTables::of(cm);
    let mut workspace = Workspace::recording(cm, &tables);
    let lay = NlLayout::of(cm);
    let mut dy = vec![0.0; lay.n_x()];
    let modal = loads.modal_series(run.t.len(), |i, k| run.samples[k][lay.eta(i)]);
    let mut series = LoadSeries::with_capacity(loads, run.t.len(), modal);
    let mut scratch = LoadScratch::new(loads);
    for (&tk, y) in run.t.iter().zip(&run.samples) {
        // The inputs at the sample, the force impulse's force included, so that the accelerations
        // and the load items see the same force.
        let force = inputs.force(tk);
        let sample = SegmentInputs {
            gust: inputs.gust,
            command: inputs.command(tk),
            force: force_at.as_ref().map(|(p, _)| (p, force)),
        };
        rhs(cm, &tables, &mut workspace, &sample, tk, y, &mut dy);
        let aero = workspace.aero_items.as_deref().unwrap_or_default();
        let force_item = force_at.as_ref().map(|(_, rows)| (rows, force));
        nonlinear_sample_loads(
            cm,
            loads,
            (y, &dy),
            (aero, force_item),
            sample.command,
            &mut scratch,
        );
        series.push(&scratch.loads);
    }
    let history = loads.history(run.t.clone(), series);
    Ok((nonlinear_response(cm, run, &inputs, settings), history))
}

/// Sample times, sampled states and solver statistics of a nonlinear run.
struct NonlinearRun {
    t: Vec<f64>,
    samples: Vec<Vec<f64>>,
    stats: SolverStats,
}

fn nonlinear_response(
    cm: &CoupledModel,
    run: NonlinearRun,
    inputs: &ScenarioInputs,
    settings: &NonlinearSettings,
) -> TimeResponse {
    let channels = nonlinear_channels(
        cm,
        &run.t,
        &run.samples,
        inputs,
        settings.invariant_channels,
    );
    TimeResponse {
        t: run.t,
        channels,
        stats: run.stats,
    }
}

fn nonlinear_run(
    cm: &CoupledModel,
    scenario: &Scenario,
    settings: &NonlinearSettings,
) -> Result<NonlinearRun, DynamicsError> {
    let t_out = sample_times(scenario)?;
    let y0 = initial_state::<Planar>(cm, scenario)?;
    check_tolerances(settings)?;
    let n_y = y0.len();
    let inputs = ScenarioInputs::of(scenario);
    let force_at = scenario
        .force_impulse
        .map(|f| force_point(cm, &f))
        .transpose()?;
    let tables = RhsTables::of(cm);
    let workspace = RefCell::new(Workspace::new(cm, &tables));
    let evaluations = Cell::new(0usize);
    // As in `linear_outputs`: `sample_times` holds t₀ = 0 at least.
    let t_end = *t_out.last().expect("sample_times gives at least t = 0");
    let mut stops: Vec<f64> = inputs
        .breakpoints()
        .into_iter()
        .filter(|&b| b > 0.0 && b < t_end)
        .collect();
    stops.push(t_end);
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    let (mut samples, mut n_steps) = (Vec::with_capacity(t_out.len()), 0);
    let (mut y_start, mut t_start) = (y0, 0.0);
    for &stop in &stops {
        // A fresh solver per segment: no step straddles an input jump, and no stage carries the old
        // input across it.
        let middle = 0.5 * (t_start + stop);
        let segment = SegmentInputs {
            gust: inputs.gust,
            command: inputs.command(middle),
            force: force_at.as_ref().map(|p| (p, inputs.force(middle))),
        };
        let first = t_out.partition_point(|&tk| tk <= t_start);
        let first = if t_start == 0.0 { 0 } else { first };
        let last = t_out.partition_point(|&tk| tk <= stop + 1e-12 * stop);
        let context = SolverContext {
            cm,
            tables: &tables,
            workspace: &workspace,
            settings,
            evaluations: &evaluations,
        };
        let run = integrate_segment(
            &context,
            &Segment {
                inputs: &segment,
                span: (t_start, stop),
                y_start: &y_start,
                t_out: &t_out[first..last],
            },
        )?;
        samples.extend(run.samples);
        n_steps += run.n_steps;
        y_start = run.end_state;
        t_start = stop;
    }
    while samples.len() < t_out.len() {
        samples.push(y_start.clone());
    }
    Ok(NonlinearRun {
        t: t_out,
        samples,
        stats: SolverStats {
            method: SolverMethod::Ode(settings.method),
            n_states: n_y,
            n_rhs_evaluations: evaluations.get(),
            n_steps,
        },
    })
}

/// The settings' tolerances, each in (0, 1).
pub(crate) fn check_tolerances(settings: &NonlinearSettings) -> Result<(), DynamicsError> {
    for (quantity, value) in [
        ("relative_tolerance", settings.relative_tolerance),
        ("absolute_tolerance", settings.absolute_tolerance),
    ] {
        if !(value.is_finite() && value > 0.0 && value < 1.0) {
            return Err(DynamicsError::OptionOutOfRange {
                quantity,
                value,
                allowed: "(0, 1)".into(),
            });
        }
    }
    Ok(())
}

/// Samples of one input segment and its end state.
struct SegmentRun {
    samples: Vec<Vec<f64>>,
    end_state: Vec<f64>,
    n_steps: usize,
}

/// Inputs of one segment: the gust as given, the gimbal command and the force impulse's force constant.
struct SegmentInputs<'a> {
    gust: Option<&'a Gust>,
    command: f64,
    force: Option<(&'a ModalPoint, f64)>,
}

impl Inputs for SegmentInputs<'_> {
    fn wind(&self, t: f64) -> f64 {
        self.gust.map_or(0.0, |g| g.velocity(t))
    }
    fn command(&self, _t: f64) -> f64 {
        self.command
    }
    fn point_force(&self) -> Option<(&ModalPoint, f64)> {
        self.force
    }
}

/// What every segment's solver shares.
struct SolverContext<'a> {
    cm: &'a CoupledModel,
    tables: &'a RhsTables,
    workspace: &'a RefCell<Workspace>,
    settings: &'a NonlinearSettings,
    /// RHS evaluations so far.
    evaluations: &'a Cell<usize>,
}

/// One input segment: its inputs, time span (s), start state and the sample times inside it.
struct Segment<'a> {
    inputs: &'a SegmentInputs<'a>,
    span: (f64, f64),
    y_start: &'a [f64],
    t_out: &'a [f64],
}

fn integrate_segment(
    context: &SolverContext,
    segment: &Segment,
) -> Result<SegmentRun, DynamicsError> {
    let SolverContext {
        cm,
        tables,
        workspace,
        settings,
        evaluations,
    } = *context;
    let Segment {
        inputs,
        span: (t_start, stop),
        y_start,
        t_out,
    } = *segment;
    let solver_error = |t: f64, e: diffsol::DiffsolError| DynamicsError::Solver {
        t,
        cause: e.to_string(),
    };
    let call = |y: &[f64], t: f64, dy: &mut [f64]| {
        evaluations.set(evaluations.get() + 1);
        rhs(cm, tables, &mut workspace.borrow_mut(), inputs, t, y, dy);
    };
    let base_point = RefCell::new((f64::NAN, Vec::<f64>::new(), Vec::<f64>::new()));
    // Jacobian-vector products by a forward difference with a step scaled to the state's size.
    let jacobian_times = |y: &[f64], t: f64, v: &[f64], jv: &mut [f64]| {
        let norm_v = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm_v == 0.0 {
            jv.iter_mut().for_each(|x| *x = 0.0);
            return;
        }
        let norm_y = y.iter().map(|x| x * x).sum::<f64>().sqrt();
        let eps = f64::EPSILON.sqrt() * (1.0 + norm_y) / norm_v;
        let shifted: Vec<f64> = y.iter().zip(v).map(|(a, b)| a + eps * b).collect();
        // f(y) is the same for the n_y products that build one Jacobian: keep it.
        let mut base = base_point.borrow_mut();
        if base.0 != t || base.1 != y {
            base.0 = t;
            base.1 = y.to_vec();
            base.2.resize(y.len(), 0.0);
            call(y, t, &mut base.2);
        }
        call(&shifted, t, jv);
        jv.iter_mut()
            .zip(&base.2)
            .for_each(|(j, f)| *j = (*j - f) / eps);
    };
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(settings.relative_tolerance)
        .atol(state_tolerances(cm, settings.absolute_tolerance))
        .t0(t_start)
        .h0(((stop - t_start) * 1e-3).min(1e-3))
        .rhs_implicit(
            |y: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| call(y, t, dy),
            |y: &[f64], _p: &[f64], t: f64, v: &[f64], jv: &mut [f64]| jacobian_times(y, t, v, jv),
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(y_start),
            y_start.len(),
        )
        .build()
        .map_err(|e| solver_error(t_start, e))?;
    problem.ode_options.max_number_timesteps = usize::MAX;
    if matches!(
        settings.method,
        NonlinearMethod::Explicit | NonlinearMethod::ExplicitFifthOrder
    ) {
        // The explicit step is held by the stability of the highest mode: a softer integral gain than
        // diffsol's 0.5, with some proportional action, overshoots that limit (and is rejected) less
        // often.
        problem.ode_options.pi_control_integral = EXPLICIT_STEP_INTEGRAL_GAIN;
        problem.ode_options.pi_control_proportional = EXPLICIT_STEP_PROPORTIONAL_GAIN;
    }
    let run = |method| match method {
        NonlinearMethod::ExplicitFifthOrder => {
            let solver = problem.tsit45().map_err(|e| solver_error(t_start, e))?;
            step_through(solver, stop, t_out)
        }
        NonlinearMethod::Explicit => {
            let tableau = rk38_fsal();
            let state = problem
                .rk_state(&tableau)
                .map_err(|e| solver_error(t_start, e))?;
            let solver = problem
                .explicit_rk_solver(state, tableau)
                .map_err(|e| solver_error(t_start, e))?;
            step_through(solver, stop, t_out)
        }
        NonlinearMethod::Implicit => {
            let solver = problem
                .bdf::<NalgebraLU<f64>>()
                .map_err(|e| solver_error(t_start, e))?;
            step_through(solver, stop, t_out)
        }
        NonlinearMethod::ImplicitRungeKutta => {
            let solver = problem
                .esdirk34::<NalgebraLU<f64>>()
                .map_err(|e| solver_error(t_start, e))?;
            step_through(solver, stop, t_out)
        }
    };
    let Stepped {
        samples,
        end_state,
        n_steps,
    } = run(settings.method)?;
    Ok(SegmentRun {
        samples,
        end_state,
        n_steps,
    })
}

/// Absolute tolerance of every nonlinear state: `absolute_tolerance` in the state's SI unit, except
/// that a modal coordinate η_i (√kg m) and its rate are held to the deflection they make,
/// `absolute_tolerance / max|φ_i| = absolute_tolerance · √(modal mass)` with max|φ_i| the mode's
/// largest nodal deflection per unit η_i. A single tolerance in √kg m held RV-1's modes (modal
/// masses 2e3–9e4 kg) to 3e-12–2e-11 m of deflection, and that invisible accuracy set the step.
pub(crate) fn state_tolerances(cm: &CoupledModel, absolute_tolerance: f64) -> Vec<f64> {
    let lay = NlLayout::of(cm);
    let mut atol = vec![absolute_tolerance; lay.n_x()];
    for (i, mode) in cm.basis().modes[..cm.n_modes()].iter().enumerate() {
        let scaled = absolute_tolerance * mode.modal_mass.sqrt();
        atol[lay.eta(i)] = scaled;
        atol[lay.n_q() + lay.eta(i)] = scaled;
    }
    atol
}

/// Kutta's fourth-order "3/8 rule" (c = 0, ⅓, ⅔, 1; b = ⅛, ⅜, ⅜, ⅛) with a fifth stage f(y_{n+1})
/// that is the next step's first (first same as last: four evaluations per step) and gives the
/// embedded third-order solution ŷ = y_n + h (k₁/12 + k₂/2 + k₃/4 + k₅/6). Every four-stage
/// fourth-order method has the stability polynomial of the classical one (stable to |λ| h ≈ 2.83
/// on the imaginary axis); the 3/8 rule is chosen over the classical one for its error estimate,
/// `h (k₁ − 3k₂ + 3k₃ + 3k₄ − 4k₅)/24`, which weighs every stage: the classical tableau's only
/// third-order estimate is `h (k₄ − k₅)/6`, blind to a kink (an actuator reaching its limit)
/// between its earlier stages. diffsol interpolates the output samples by cubic Hermite.
/// The unit test `rk38_fsal_meets_its_order_conditions` checks the tableau.
pub(crate) fn rk38_fsal() -> diffsol::Tableau<f64> {
    use diffsol::{TableauMat, TableauVec};
    let c = TableauVec::from_slice(&[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0]);
    let b = TableauVec::from_slice(&[0.125, 0.375, 0.375, 0.125, 0.0]);
    let d = TableauVec::from_slice(&[1.0 / 24.0, -0.125, 0.125, 0.125, -1.0 / 6.0]);
    let mut a = TableauMat::zeros(5, 5);
    a[(1, 0)] = 1.0 / 3.0;
    a[(2, 0)] = -1.0 / 3.0;
    a[(2, 1)] = 1.0;
    a[(3, 0)] = 1.0;
    a[(3, 1)] = -1.0;
    a[(3, 2)] = 1.0;
    for j in 0..4 {
        a[(4, j)] = b[j];
    }
    diffsol::Tableau::new(a, b, c, d, 3, None)
}

/// Steps `solver` to `stop`, sampling the state at `t_out`; returns (samples, state at `stop`, steps).
/// Lets the next step reach `stop` when diffsol's step control has shrunk it below 1e-6 of the
/// segment's first step on an accepted step. Its PI controller multiplies by the previous error
/// estimate to a power, so two successive estimates of exactly zero (a right-hand side the method
/// integrates exactly, e.g. a free body at rest in vacuum) give 0 · ∞ = NaN, which it treats as a
/// shrink by the smallest factor: h decays geometrically to 0 on accepted steps, and the run would
/// never reach its stop time. A step that small after an accepted one is this collapse, not the error
/// control, so the next step is offered the rest of the segment; its own error test then accepts it or
/// shrinks it as usual (a rejected step resets the controller and keeps diffsol's minimum-step check).
/// A normal run never comes near the threshold, so its steps are unchanged.
fn restore_collapsed_step<'a, Eqn, S>(solver: &mut S, h_start: f64, stop: f64)
where
    Eqn: diffsol::OdeEquations<T = f64, V = diffsol::NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    const COLLAPSED: f64 = 1e-6;
    if solver.state().h.abs() < COLLAPSED * h_start.abs() {
        let rest = stop - solver.state().t;
        *solver.state_mut().h = rest;
    }
}

fn step_through<'a, Eqn, S>(
    mut solver: S,
    stop: f64,
    t_out: &[f64],
) -> Result<Stepped, DynamicsError>
where
    Eqn: diffsol::OdeEquations<T = f64, V = diffsol::NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let solver_error = |t: f64, e: diffsol::DiffsolError| DynamicsError::Solver {
        t,
        cause: e.to_string(),
    };
    let mut samples: Vec<Vec<f64>> = Vec::with_capacity(t_out.len());
    let (mut n_steps, mut next) = (0, 0);
    let h_start = solver.state().h;
    if t_out.first() == Some(&solver.state().t) {
        samples.push(solver.state().y.clone_as_vec());
        next = 1;
    }
    solver
        .set_stop_time(stop)
        .map_err(|e| solver_error(solver.state().t, e))?;
    loop {
        let reason = solver
            .step()
            .map_err(|e| solver_error(solver.state().t, e))?;
        n_steps += 1;
        let t_now = solver.state().t;
        while next < t_out.len() && t_out[next] <= t_now {
            let y = if t_out[next] == t_now {
                solver.state().y.clone_as_vec()
            } else {
                solver
                    .interpolate(t_out[next])
                    .map_err(|e| solver_error(t_now, e))?
                    .clone_as_vec()
            };
            if y.iter().any(|v| !v.is_finite()) {
                return Err(DynamicsError::Diverged { t: t_out[next] });
            }
            samples.push(y);
            next += 1;
        }
        if matches!(reason, OdeSolverStopReason::TstopReached) {
            break;
        }
        restore_collapsed_step(&mut solver, h_start, stop);
    }
    let end_state = solver.state().y.clone_as_vec();
    if end_state.iter().any(|v| !v.is_finite()) {
        return Err(DynamicsError::Diverged { t: stop });
    }
    // Samples within round-off after the stop time.
    while samples.len() < t_out.len() {
        samples.push(end_state.clone());
    }
    Ok(Stepped {
        samples,
        end_state,
        n_steps,
    })
}

/// The samples of a run, the state at its stop time and the steps taken.
struct Stepped {
    samples: Vec<Vec<f64>>,
    end_state: Vec<f64>,
    n_steps: usize,
}

/// The channels of the nonlinear response: the outputs of [`Output::table`] without the two sensors,
/// then the invariants when asked for.
fn nonlinear_channels(
    cm: &CoupledModel,
    t: &[f64],
    samples: &[Vec<f64>],
    inputs: &ScenarioInputs,
    invariants: bool,
) -> Vec<Channel> {
    let table: Vec<Output> = Output::table(cm)
        .into_iter()
        .filter(|output| !output.is_sensor())
        .collect();
    let rows: Vec<Vec<f64>> = t
        .iter()
        .zip(samples)
        .map(|(&tk, y)| sample_outputs(cm, &table, y, inputs, tk, invariants))
        .collect();
    let mut kinds: Vec<OutputKind> = table.iter().map(|output| output.kind(cm)).collect();
    if invariants {
        kinds.extend(Invariant::ALL.map(OutputKind::Invariant));
    }
    kinds
        .into_iter()
        .enumerate()
        .map(|(j, kind)| Channel {
            name: kind.name(),
            unit: kind.unit().to_string(),
            values: rows.iter().map(|r| r[j]).collect(),
            kind,
        })
        .collect()
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The values of the outputs `table` at one nonlinear state, then the invariants (in the order of
/// [`Invariant::ALL`]) when asked for.
fn sample_outputs(
    cm: &CoupledModel,
    table: &[Output],
    y: &[f64],
    inputs: &ScenarioInputs,
    t: f64,
    invariants: bool,
) -> Vec<f64> {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let eta = k.eta();
    let r = k.reference;
    let g = cm.flight().gravity;
    let act = actuator(cm, &k, inputs.command(t));
    let points: Vec<_> = point_bodies(cm, &k, act.rate).collect();
    let total = cm.total_mass();
    let vc = k.cg_velocity();
    let mut momentum = [cm.structure_mass() * vc[0], cm.structure_mass() * vc[1]];
    let mut moment = [
        cm.structure_mass() * y[Planar::X],
        cm.structure_mass() * y[Planar::Y],
    ];
    for p in &points {
        let (v, x) = (p.velocity(&k), p.position(&k));
        momentum = [momentum[0] + p.mass * v[0], momentum[1] + p.mass * v[1]];
        moment = [moment[0] + p.mass * x[0], moment[1] + p.mass * x[1]];
    }
    let (tr, nr) = (r.tangent(), r.normal());
    let wind = inputs.wind(t);
    let air = [
        momentum[0] / total + (cm.flight().velocity - r.speed) * tr[0] - wind * nr[0],
        momentum[1] / total + (cm.flight().velocity - r.speed) * tr[1] - wind * nr[1],
    ];
    let air_b = [dot(&air, &k.e1), dot(&air, &k.e2)];
    // Pitch and its rate, and the sensors, relative to the reference path's attitude γ_r.
    let value = |output: Output| match output {
        Output::Vertex { body } => dot(&cm.noses()[body].shape, eta),
        Output::Slosh { index } => y[lay.slosh(index)],
        Output::Connection { index } => dot(&cm.connections()[index].relative_shape, eta),
        Output::Pitch => y[lay.pitch()] - r.path_angle,
        Output::PitchRate => k.pitch_rate() + g * r.path_angle.cos() / r.speed,
        Output::AttitudeSensor => sensed(cm, &k).attitude,
        Output::RateGyro => sensed(cm, &k).rate,
        Output::AngleOfAttack => angle_of(-air_b[1], air_b[0]),
        Output::Gimbal => k.gimbal(cm),
        Output::Drift => (moment[0] / total - r.x) * nr[0] + (moment[1] / total - r.y) * nr[1],
        Output::Modal { index } => eta[index],
    };
    let mut out: Vec<f64> = table.iter().map(|&output| value(output)).collect();
    if invariants {
        let eta_rate = k.eta_rate();
        let n = lay.n_modes;
        let g_eta: Vec<f64> = row_major(cm.deformation_inertia())
            .chunks_exact(n.max(1))
            .map(|row| dot(row, eta))
            .collect();
        let inertia = cm.structure_pitch_inertia() + dot(eta, &g_eta);
        let th_rate = k.pitch_rate();
        let mut kinetic = 0.5 * cm.structure_mass() * dot(&vc, &vc)
            + 0.5 * inertia * th_rate * th_rate
            + 0.5 * dot(eta_rate, eta_rate);
        let mut angular =
            cm.structure_mass() * cross([y[Planar::X], y[Planar::Y]], vc) + inertia * th_rate;
        for p in &points {
            let (v, x) = (p.velocity(&k), p.position(&k));
            kinetic += 0.5 * p.mass * dot(&v, &v);
            angular += p.mass * cross(x, v);
            if let Some(j) = p.rotary {
                let w = p.angular_rate(&k, act.rate);
                kinetic += 0.5 * j * w * w;
                angular += j * w;
            }
        }
        let modal: f64 = (0..n)
            .map(|i| 0.5 * (cm.angular_frequency()[i] * eta[i]).powi(2))
            .sum();
        let connection: f64 = cm
            .connections()
            .iter()
            .map(|c| 0.5 * c.stiffness * dot(&c.relative_shape, eta).powi(2))
            .sum();
        let slosh: f64 = cm
            .slosh()
            .iter()
            .enumerate()
            .map(|(i, s)| 0.5 * s.stiffness * y[lay.slosh(i)].powi(2))
            .sum();
        out.extend([
            kinetic,
            modal - connection,
            connection,
            slosh,
            momentum[0],
            momentum[1],
            angular,
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::rk38_fsal;
    use clusterflex_lti::Complex64;

    /// Σ_i w_i g_i for the stage vectors of the tableau.
    fn weighted(w: &[f64], g: &[f64]) -> f64 {
        w.iter().zip(g).map(|(a, b)| a * b).sum()
    }

    #[test]
    fn rk38_fsal_meets_its_order_conditions() {
        let tableau = rk38_fsal();
        let s = tableau.s();
        let c: Vec<f64> = (0..s).map(|i| tableau.c()[i]).collect();
        let b: Vec<f64> = (0..s).map(|i| tableau.b()[i]).collect();
        let b_hat: Vec<f64> = (0..s).map(|i| b[i] - tableau.d()[i]).collect();
        let a = |i: usize, j: usize| tableau.a(i, j);
        let times_a = |g: &[f64]| -> Vec<f64> {
            (0..s)
                .map(|i| (0..s).map(|j| a(i, j) * g[j]).sum())
                .collect()
        };
        // explicit, consistent rows, first same as last
        for (i, c_i) in c.iter().enumerate() {
            let row: f64 = (0..s).map(|j| a(i, j)).sum();
            assert!((row - c_i).abs() < 1e-15);
            assert!((i..s).all(|j| a(i, j) == 0.0));
        }
        assert!((0..s).all(|j| a(s - 1, j) == b[j]) && c[s - 1] == 1.0);
        let ones = vec![1.0; s];
        let c2: Vec<f64> = c.iter().map(|x| x * x).collect();
        let c3: Vec<f64> = c.iter().map(|x| x * x * x).collect();
        let ac = times_a(&c);
        let cac: Vec<f64> = c.iter().zip(&ac).map(|(x, y)| x * y).collect();
        let ac2 = times_a(&c2);
        let aac = times_a(&ac);
        // the eight conditions of order 4 (Butcher trees up to four nodes), with their exact values
        let conditions: [(&[f64], f64); 8] = [
            (&ones, 1.0),
            (&c, 0.5),
            (&c2, 1.0 / 3.0),
            (&ac, 1.0 / 6.0),
            (&c3, 0.25),
            (&cac, 0.125),
            (&ac2, 1.0 / 12.0),
            (&aac, 1.0 / 24.0),
        ];
        // sums of a handful of exact binary fractions and thirds: round-off ≈ 1e-16
        for (g, exact) in conditions {
            assert!((weighted(&b, g) - exact).abs() < 1e-15);
        }
        for (g, exact) in &conditions[..4] {
            assert!((weighted(&b_hat, g) - exact).abs() < 1e-15);
        }
        // the embedded solution is of order 3 exactly: it misses a fourth-order condition
        let missed = conditions[4..]
            .iter()
            .map(|(g, exact)| (weighted(&b_hat, g) - exact).abs())
            .fold(0.0, f64::max);
        assert!(missed > 1e-3, "{missed}");
        // the stability function of the step, R(z) = 1 + z bᵀ(I − zA)⁻¹1 (forward substitution, A is
        // strictly lower triangular), is that of every four-stage fourth-order method: on the imaginary
        // axis |R(iy)| ≤ 1 up to y = 2√2 and not beyond
        let stability = |z: Complex64| {
            let mut stages: Vec<Complex64> = Vec::with_capacity(s);
            for i in 0..s {
                let sum: Complex64 = (0..i).map(|j| stages[j] * a(i, j)).sum();
                stages.push(Complex64::new(1.0, 0.0) + z * sum);
            }
            let weighted: Complex64 = (0..s).map(|i| stages[i] * b[i]).sum();
            Complex64::new(1.0, 0.0) + z * weighted
        };
        let limit = 2.0 * 2.0_f64.sqrt();
        assert!(stability(Complex64::new(0.0, 0.999 * limit)).norm() <= 1.0);
        assert!(stability(Complex64::new(0.0, 1.001 * limit)).norm() > 1.0);
        // and its error estimate weighs every stage (no blind spot between stages)
        assert!((0..s).all(|i| tableau.d()[i] != 0.0));
    }
}
