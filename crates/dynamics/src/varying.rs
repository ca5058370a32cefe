//! A linear time-varying model between time slices: each slice's linear model (docs/dynamics.md §7)
//! with its elastic modes put in a common order and sign (the tracks of docs/timeline.md, "Mode
//! tracking"), interpolated linearly between the slices, and integrated by diffsol's adaptive methods.
//!
//! ẋ = A(t) x + B(t) u,  y = C(t) x + D(t) u,  with (A, B, C, D)(t) = (1 − s) Mₖ + s Mₖ₊₁ for
//! tₖ ≤ t ≤ tₖ₊₁, s = (t − tₖ)/(tₖ₊₁ − tₖ), each Mₖ the aligned model of slice k. The inputs are those
//! of [`crate::simulate_linear`]: the wind linear between output samples and the gimbal pulse's and the
//! force impulse's edges, the command and the force (a third input, as the frozen model has it: its
//! column of B from each slice's own mode shapes at the force's point) constant between them, so that with equal slices the result is the frozen-time
//! response to the solver's tolerance. Where this is valid: docs/timeline.md, "Time-varying simulation".

use crate::error::DynamicsError;
use crate::initial::initial_state;
use crate::layout::Lateral;
use crate::linear::{linear_system, CommandRate, Layout};
use crate::model::CoupledModel;
use crate::nonlinear::Inputs;
use crate::response::{
    check_tolerances, rk38_fsal, sample_times, with_force_input, Channel, NonlinearMethod,
    NonlinearSettings, ScenarioInputs, SolverMethod, SolverStats, TimeResponse,
};
use crate::signals::OutputKind;
use clusterflex_lti::StateSpace;
use clusterflex_model::{ForceImpulse, Scenario};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};
use nalgebra::{DMatrix, DVector};
use std::cell::Cell;

/// The order and sign of one slice's elastic modes in the common (track) coordinates: track k is the
/// slice's mode `mode[k]` (0-based) times `sign[k]` (±1).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeAlignment {
    /// Per track: the index of the slice's elastic mode.
    pub mode: Vec<usize>,
    /// Per track: +1 or −1.
    pub sign: Vec<f64>,
}

impl ModeAlignment {
    /// The modes as the model has them.
    pub fn identity(n_modes: usize) -> ModeAlignment {
        ModeAlignment {
            mode: (0..n_modes).collect(),
            sign: vec![1.0; n_modes],
        }
    }
}

/// One slice of a time-varying run: its flight time, its coupled model and the alignment of its modes.
#[derive(Debug, Clone, Copy)]
pub struct VaryingSlice<'a> {
    /// Flight time, s.
    pub time: f64,
    /// The coupled model at that time.
    pub model: &'a CoupledModel,
    /// Its modes in the track coordinates.
    pub alignment: &'a ModeAlignment,
}

/// The linear model of `cm` (as [`crate::linear_model`]) with its modal states and the modal outputs
/// in the order and sign of `alignment`: x' = P x, A' = P A Pᵀ, B' = P B, C' = Q C Pᵀ, D' = Q D, P the
/// signed permutation of the modal coordinates and their rates, Q that of the `modal_<k>` outputs.
/// The outputs' kinds are returned beside it.
///
/// # Errors
/// As [`crate::linear_model`]; [`DynamicsError::OptionOutOfRange`] when `alignment` is not a signed
/// permutation of the model's modes.
pub fn aligned_linear_model(
    cm: &CoupledModel,
    alignment: &ModeAlignment,
) -> Result<(StateSpace, Vec<OutputKind>), DynamicsError> {
    aligned_model_with_inputs(cm, alignment, None)
}

/// [`aligned_linear_model`], with the force impulse's input as a third column of B and D when one is
/// given (`crate::response::with_force_input`, in the slice's own modes before they are aligned).
fn aligned_model_with_inputs(
    cm: &CoupledModel,
    alignment: &ModeAlignment,
    force: Option<&ForceImpulse>,
) -> Result<(StateSpace, Vec<OutputKind>), DynamicsError> {
    check_alignment(cm, alignment)?;
    let (mut sys, kinds) = linear_system(cm, CommandRate::Held)?;
    if let Some(impulse) = force {
        sys = with_force_input(cm, &sys, impulse)?;
    }
    let lay = Layout::of(cm);
    let n_q = lay.n_q();
    // state_map[new] = (old, sign).
    let mut state_map: Vec<(usize, f64)> = (0..lay.n_x()).map(|i| (i, 1.0)).collect();
    for (k, (&m, &sign)) in alignment.mode.iter().zip(&alignment.sign).enumerate() {
        state_map[lay.eta(k)] = (lay.eta(m), sign);
        state_map[n_q + lay.eta(k)] = (n_q + lay.eta(m), sign);
    }
    let modal_row = |mode: usize| {
        kinds
            .iter()
            .position(|kind| *kind == OutputKind::Modal { mode: mode + 1 })
    };
    let mut output_map: Vec<(usize, f64)> = (0..sys.n_outputs()).map(|i| (i, 1.0)).collect();
    for (k, (&m, &sign)) in alignment.mode.iter().zip(&alignment.sign).enumerate() {
        if let (Some(new), Some(old)) = (modal_row(k), modal_row(m)) {
            output_map[new] = (old, sign);
        }
    }
    let (n_x, n_y) = (lay.n_x(), sys.n_outputs());
    let (a, b, c, d, names) = sys.into_parts();
    let sys = StateSpace::new(
        faer::Mat::from_fn(n_x, n_x, |i, j| {
            let ((oi, si), (oj, sj)) = (state_map[i], state_map[j]);
            si * sj * a[(oi, oj)]
        }),
        faer::Mat::from_fn(n_x, b.ncols(), |i, j| {
            state_map[i].1 * b[(state_map[i].0, j)]
        }),
        faer::Mat::from_fn(n_y, n_x, |i, j| {
            let ((oi, si), (oj, sj)) = (output_map[i], state_map[j]);
            si * sj * c[(oi, oj)]
        }),
        faer::Mat::from_fn(n_y, d.ncols(), |i, j| {
            output_map[i].1 * d[(output_map[i].0, j)]
        }),
        names,
    )?;
    Ok((sys, kinds))
}

fn check_alignment(cm: &CoupledModel, alignment: &ModeAlignment) -> Result<(), DynamicsError> {
    let n = cm.n_modes();
    let mut seen = vec![false; n];
    let permutation = alignment.mode.len() == n
        && alignment.sign.len() == n
        && alignment
            .mode
            .iter()
            .all(|&m| m < n && !std::mem::replace(&mut seen[m], true))
        && alignment.sign.iter().all(|s| s.abs() == 1.0);
    if permutation {
        Ok(())
    } else {
        Err(DynamicsError::OptionOutOfRange {
            quantity: "mode alignment",
            value: alignment.mode.len() as f64,
            allowed: format!("a signed permutation of the model's {n} modes"),
        })
    }
}

/// The initial state of `scenario` in the states of `cm`'s linear model (docs/dynamics.md §7).
///
/// # Errors
/// As [`crate::simulate_linear`] for the initial conditions.
pub fn linear_initial(cm: &CoupledModel, scenario: &Scenario) -> Result<Vec<f64>, DynamicsError> {
    initial_state::<Lateral>(cm, scenario)
}

/// The aligned models of the slices as dense matrices, and the interpolation between them.
struct Interpolated {
    times: Vec<f64>,
    a: Vec<DMatrix<f64>>,
    b: Vec<DMatrix<f64>>,
    c: Vec<DMatrix<f64>>,
    d: Vec<DMatrix<f64>>,
}

fn dense(m: &faer::Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

impl Interpolated {
    /// The slice interval holding `t` and the weight s of its later slice (clamped to [0, 1]).
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.times.len();
        if n == 1 {
            return (0, 0.0);
        }
        let k = self.times.partition_point(|&tk| tk <= t).clamp(1, n - 1) - 1;
        let s = (t - self.times[k]) / (self.times[k + 1] - self.times[k]);
        (k, s.clamp(0.0, 1.0))
    }

    /// (1 − s) (Mₖ v + Nₖ u) + s (Mₖ₊₁ v + Nₖ₊₁ u), written into `out`.
    fn blend(
        &self,
        (m, n): (&[DMatrix<f64>], &[DMatrix<f64>]),
        t: f64,
        v: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) {
        let (k, s) = self.locate(t);
        let v = DVector::from_column_slice(v);
        let u = DVector::from_column_slice(u);
        let at = |j: usize| &m[j] * &v + &n[j] * &u;
        let value = if s == 0.0 || k + 1 == m.len() {
            at(k)
        } else {
            (1.0 - s) * at(k) + s * at(k + 1)
        };
        out.copy_from_slice(value.as_slice());
    }
}

/// The inputs of [`crate::simulate_linear`] at scenario time τ: the wind linear between consecutive
/// points of `grid` (the output samples and the pulse edges), the command constant `command`.
fn wind_on_grid(inputs: &ScenarioInputs, grid: &[f64], tau: f64) -> f64 {
    let n = grid.len();
    let j = grid.partition_point(|&g| g <= tau).clamp(1, n - 1) - 1;
    let (g0, g1) = (grid[j], grid[j + 1]);
    let s = ((tau - g0) / (g1 - g0)).clamp(0.0, 1.0);
    let (w0, w1) = (inputs.wind(g0), inputs.wind(g1));
    w0 + s * (w1 - w0)
}

/// Integrate the linear model interpolated between `slices` (in time order, all of one layout: the same
/// modes kept, the same slosh masses and filter) over `scenario`, which starts at the first slice's
/// time; the response's times are flight times. The step is adaptive, held to
/// `settings.relative_tolerance` and to `settings.absolute_tolerance` in each state's SI unit (a modal
/// coordinate's in metres of its largest deflection, as for the nonlinear solver), with the method of
/// `settings.method`; the solver stops at every output sample and restarts at each edge of the gimbal
/// pulse and of the force impulse (whose force is a third input, as in [`crate::simulate_linear`]).
///
/// # Errors
/// [`DynamicsError::OptionOutOfRange`] when there is no slice, the slices' times do not increase,
/// their layouts differ, or the scenario runs past the last slice; [`DynamicsError::Solver`] or
/// [`DynamicsError::Diverged`] when the integration fails; as [`aligned_linear_model`] otherwise.
pub fn simulate_linear_varying(
    slices: &[VaryingSlice],
    scenario: &Scenario,
    settings: &NonlinearSettings,
) -> Result<TimeResponse, DynamicsError> {
    let first = slices.first().ok_or(DynamicsError::OptionOutOfRange {
        quantity: "number of slices",
        value: 0.0,
        allowed: "at least 1".into(),
    })?;
    let (models, kinds) = aligned_models(slices, scenario.force_impulse.as_ref())?;
    let t0 = first.time;
    let tau_out = sample_times(scenario)?;
    let t_last = slices[slices.len() - 1].time;
    let tau_end = *tau_out.last().expect("one sample at least");
    if t0 + tau_end > t_last + 1e-9 * (1.0 + t_last.abs()) {
        return Err(DynamicsError::OptionOutOfRange {
            quantity: "simulation end time",
            value: t0 + tau_end,
            allowed: format!("at most the last slice's time, {t_last} s"),
        });
    }
    check_tolerances(settings)?;
    let x0 = initial_state::<Lateral>(first.model, scenario)?;
    let atol = linear_tolerances(first, settings.absolute_tolerance);
    let inputs = ScenarioInputs::of(scenario);
    let edges: Vec<f64> = inputs
        .edges()
        .into_iter()
        .filter(|&e| e > 0.0 && e < tau_end)
        .collect();
    let mut grid: Vec<f64> = tau_out.iter().copied().chain(edges.clone()).collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * scenario.output_step);
    let march = March {
        models: &models,
        t0,
        inputs: &inputs,
        grid: &grid,
        settings,
        atol: &atol,
        evaluations: Cell::new(0),
    };
    let mut segments = edges;
    segments.push(tau_end);
    let (mut x, mut tau_start) = (x0, 0.0);
    let mut states: Vec<(f64, Vec<f64>)> = vec![(0.0, x.clone())];
    let mut n_steps = 0;
    for &stop in &segments {
        let middle = 0.5 * (tau_start + stop);
        let held = [inputs.command(middle), inputs.force(middle)];
        let run = march.segment(tau_start, stop, held, &x)?;
        n_steps += run.n_steps;
        x = run.states.last().map_or(x, |s| s.1.clone());
        states.extend(run.states);
        tau_start = stop;
    }
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * scenario.output_step;
    // The grid's states at the output samples (a sample on an edge: the state there, continuous).
    let mut out_states = Vec::with_capacity(tau_out.len());
    let mut j = 0;
    for &tau in &tau_out {
        while j + 1 < states.len() && !near(states[j].0, tau) {
            j += 1;
        }
        out_states.push(&states[j].1);
    }
    let n_y = kinds.len();
    let n_u = models.b[0].ncols();
    let mut rows = vec![vec![0.0; tau_out.len()]; n_y];
    let mut y = vec![0.0; n_y];
    for (k, (&tau, x)) in tau_out.iter().zip(out_states).enumerate() {
        let u = [
            wind_on_grid(&inputs, &grid, tau),
            inputs.command(tau),
            inputs.force(tau),
        ];
        models.blend((&models.c, &models.d), t0 + tau, x, &u[..n_u], &mut y);
        if y.iter().any(|v| !v.is_finite()) {
            return Err(DynamicsError::Diverged { t: t0 + tau });
        }
        for (row, v) in rows.iter_mut().zip(&y) {
            row[k] = *v;
        }
    }
    let channels = kinds
        .iter()
        .zip(rows)
        .map(|(kind, values)| Channel {
            name: kind.name(),
            unit: kind.unit().to_string(),
            values,
            kind: kind.clone(),
        })
        .collect();
    Ok(TimeResponse {
        t: tau_out.iter().map(|tau| t0 + tau).collect(),
        channels,
        stats: SolverStats {
            method: SolverMethod::InterpolatedLinear {
                method: settings.method,
                slices: slices.len(),
            },
            n_states: models.a[0].nrows(),
            n_rhs_evaluations: march.evaluations.get(),
            n_steps,
        },
    })
}

/// Every slice's aligned model (with the force impulse's input when `force` is given), checked to
/// share one layout, and the outputs' kinds.
fn aligned_models(
    slices: &[VaryingSlice],
    force: Option<&ForceImpulse>,
) -> Result<(Interpolated, Vec<OutputKind>), DynamicsError> {
    let mut models = Interpolated {
        times: Vec::new(),
        a: Vec::new(),
        b: Vec::new(),
        c: Vec::new(),
        d: Vec::new(),
    };
    let mut reference: Option<(Vec<String>, Vec<OutputKind>)> = None;
    for slice in slices {
        if models
            .times
            .last()
            .is_some_and(|&t| slice.time.partial_cmp(&t) != Some(std::cmp::Ordering::Greater))
        {
            return Err(DynamicsError::OptionOutOfRange {
                quantity: "slice time",
                value: slice.time,
                allowed: "increasing times".into(),
            });
        }
        let (sys, kinds) = aligned_model_with_inputs(slice.model, slice.alignment, force)?;
        match &reference {
            None => reference = Some((sys.state_names().to_vec(), kinds)),
            Some((states, kinds_0)) if *states != sys.state_names() || *kinds_0 != kinds => {
                return Err(DynamicsError::OptionOutOfRange {
                    quantity: "slice time",
                    value: slice.time,
                    allowed: format!(
                        "slices with the first slice's states and outputs ({} states)",
                        states.len()
                    ),
                })
            }
            Some(_) => {}
        }
        models.times.push(slice.time);
        models.a.push(dense(sys.a()));
        models.b.push(dense(sys.b()));
        models.c.push(dense(sys.c()));
        models.d.push(dense(sys.d()));
    }
    let kinds = reference.map(|r| r.1).unwrap_or_default();
    Ok((models, kinds))
}

/// Absolute tolerance of each linear state: `absolute_tolerance` in its SI unit, a modal coordinate
/// (track k) and its rate `absolute_tolerance · √(modal mass)` of the track's mode in the first slice.
fn linear_tolerances(first: &VaryingSlice, absolute_tolerance: f64) -> Vec<f64> {
    let cm = first.model;
    let lay = Layout::of(cm);
    let mut atol = vec![absolute_tolerance; lay.n_x()];
    for (k, &m) in first.alignment.mode.iter().enumerate() {
        let scaled = absolute_tolerance * cm.basis().modes[m].modal_mass.sqrt();
        atol[lay.eta(k)] = scaled;
        atol[lay.n_q() + lay.eta(k)] = scaled;
    }
    atol
}

/// What every segment shares.
struct March<'a> {
    models: &'a Interpolated,
    /// Flight time of scenario time 0, s.
    t0: f64,
    inputs: &'a ScenarioInputs<'a>,
    /// Output samples and pulse edges, scenario time, s.
    grid: &'a [f64],
    settings: &'a NonlinearSettings,
    atol: &'a [f64],
    evaluations: Cell<usize>,
}

/// The states at the grid points of one segment (after its start), and the solver's work.
struct MarchRun {
    states: Vec<(f64, Vec<f64>)>,
    n_steps: usize,
}

impl March<'_> {
    /// From `x_start` at `start` to `stop` (scenario times) with the command and the force constant
    /// (`held`), stopping at every grid point in between.
    fn segment(
        &self,
        start: f64,
        stop: f64,
        [command, force]: [f64; 2],
        x_start: &[f64],
    ) -> Result<MarchRun, DynamicsError> {
        let solver_error = |t: f64, e: diffsol::DiffsolError| DynamicsError::Solver {
            t: self.t0 + t,
            cause: e.to_string(),
        };
        let models = self.models;
        let n_u = models.b[0].ncols();
        let rhs = |x: &[f64], tau: f64, dx: &mut [f64]| {
            self.evaluations.set(self.evaluations.get() + 1);
            let u = [wind_on_grid(self.inputs, self.grid, tau), command, force];
            models.blend((&models.a, &models.b), self.t0 + tau, x, &u[..n_u], dx);
        };
        // The Jacobian is A(t) itself.
        let jacobian_times = |_x: &[f64], tau: f64, v: &[f64], jv: &mut [f64]| {
            models.blend(
                (&models.a, &models.b),
                self.t0 + tau,
                v,
                &[0.0; 3][..n_u],
                jv,
            );
        };
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .rtol(self.settings.relative_tolerance)
            .atol(self.atol.to_vec())
            .t0(start)
            .h0(((stop - start) * 1e-3).min(1e-3))
            .rhs_implicit(
                |x: &[f64], _p: &[f64], t: f64, dx: &mut [f64]| rhs(x, t, dx),
                |x: &[f64], _p: &[f64], t: f64, v: &[f64], jv: &mut [f64]| {
                    jacobian_times(x, t, v, jv)
                },
            )
            .init(
                |_p: &[f64], _t: f64, x: &mut [f64]| x.copy_from_slice(x_start),
                x_start.len(),
            )
            .build()
            .map_err(|e| solver_error(start, e))?;
        problem.ode_options.max_number_timesteps = usize::MAX;
        let stops: Vec<f64> = self
            .grid
            .iter()
            .copied()
            .filter(|&g| g > start && g < stop)
            .chain([stop])
            .collect();
        let fail = |e| solver_error(start, e);
        match self.settings.method {
            NonlinearMethod::Explicit => {
                let tableau = rk38_fsal();
                let state = problem.rk_state(&tableau).map_err(fail)?;
                let solver = problem.explicit_rk_solver(state, tableau).map_err(fail)?;
                stop_at(solver, &stops, self.t0)
            }
            NonlinearMethod::ExplicitFifthOrder => {
                let solver = problem.tsit45().map_err(fail)?;
                stop_at(solver, &stops, self.t0)
            }
            NonlinearMethod::Implicit => {
                let solver = problem.bdf::<NalgebraLU<f64>>().map_err(fail)?;
                stop_at(solver, &stops, self.t0)
            }
            NonlinearMethod::ImplicitRungeKutta => {
                let solver = problem.esdirk34::<NalgebraLU<f64>>().map_err(fail)?;
                stop_at(solver, &stops, self.t0)
            }
        }
    }
}

/// Steps `solver` to each of `stops` in turn (the solver lands on each), recording the state there.
fn stop_at<'a, Eqn, S>(mut solver: S, stops: &[f64], t0: f64) -> Result<MarchRun, DynamicsError>
where
    Eqn: diffsol::OdeEquations<T = f64, V = diffsol::NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let solver_error = |t: f64, e: diffsol::DiffsolError| DynamicsError::Solver {
        t: t0 + t,
        cause: e.to_string(),
    };
    let mut states = Vec::with_capacity(stops.len());
    let mut n_steps = 0;
    for &stop in stops {
        solver
            .set_stop_time(stop)
            .map_err(|e| solver_error(solver.state().t, e))?;
        loop {
            let reason = solver
                .step()
                .map_err(|e| solver_error(solver.state().t, e))?;
            n_steps += 1;
            if matches!(reason, OdeSolverStopReason::TstopReached) {
                break;
            }
        }
        let x = solver.state().y.clone_as_vec();
        if x.iter().any(|v| !v.is_finite()) {
            return Err(DynamicsError::Diverged { t: t0 + stop });
        }
        states.push((stop, x));
    }
    Ok(MarchRun { states, n_steps })
}
