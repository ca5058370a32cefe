//! `clusterflex bench`: wall-clock timings of the main stages against the targets of the issues. A
//! benchmark, never a test: it prints numbers and ratios to the target, and fails nothing.

use anyhow::Result;
use clusterflex::dynamics::{DynamicsOptions, NonlinearSettings};
use clusterflex::frequency::{margins_of, poles_of, LoopCriteria};
use clusterflex::model::{ConnectionKind, Vehicle};
use clusterflex::modes::{run_modes, ModesRequest};
use clusterflex::simulate::{run_simulation, SimulateRequest, Solver};
use clusterflex::structure::BeamModelKind;
use clusterflex::study::run_study;
use std::time::{Duration, Instant};

/// Best of `n_runs` wall-clock times of `f`.
fn best_of<T>(n_runs: usize, mut f: impl FnMut() -> Result<T>) -> Result<Duration> {
    let mut best = Duration::MAX;
    for _ in 0..n_runs {
        let start = Instant::now();
        f()?;
        best = best.min(start.elapsed());
    }
    Ok(best)
}

fn report(what: &str, time: Duration, target: Duration) {
    println!(
        "{what:<60} {:>9.2} ms  (target {:>6.1} ms, ratio {:.2})",
        time.as_secs_f64() * 1e3,
        target.as_secs_f64() * 1e3,
        time.as_secs_f64() / target.as_secs_f64()
    );
}

/// Time every stage on `vehicle`.
pub fn run(vehicle: &Vehicle) -> Result<()> {
    println!(
        "clusterflex bench on {} (best of 3 or 5 runs, one thread unless noted)",
        vehicle.name
    );
    for epm in [vehicle.mesh.elements_per_metre, 20.0] {
        let mut v = vehicle.clone();
        v.mesh.elements_per_metre = epm;
        let request = ModesRequest {
            kind: BeamModelKind::Multi,
            connection: Some(ConnectionKind::Elastic),
            n_modes: 30,
        };
        let n_dof = run_modes(&v, request)?.model.n_dof;
        let t = best_of(5, || Ok(run_modes(&v, request)?))?;
        report(
            &format!("modes: 30 modes, {epm} elements/m ({n_dof} DOFs)"),
            t,
            Duration::from_millis(20),
        );
    }
    simulations(vehicle)?;
    frequency_domain(vehicle)?;
    let t = best_of(3, || Ok(run_study(vehicle, &|_, _| {})?))?;
    report(
        "study: 3 modal analyses + 6 simulations (all cores)",
        t,
        Duration::from_secs(2),
    );
    Ok(())
}

/// Issue 6's case: poles and margins (1000-point adaptive grid) of RV-1, 20 modes, slosh on.
fn frequency_domain(vehicle: &Vehicle) -> Result<()> {
    let options = DynamicsOptions {
        n_modes: 20,
        slosh: true,
        ..DynamicsOptions::for_vehicle(vehicle)
    };
    let model = clusterflex::dynamics::coupled_model(vehicle, &options)?;
    let t = best_of(5, || {
        poles_of(&model)?;
        Ok(margins_of(&model, &LoopCriteria::default())?)
    })?;
    report(
        "poles + margins: 20 modes, slosh, 1000-point grid",
        t,
        Duration::from_millis(50),
    );
    Ok(())
}

/// Issue 4's case: multi-beam, elastic connections, slosh on, 20 modes, 10 s at 1 kHz.
fn simulations(vehicle: &Vehicle) -> Result<()> {
    let mut v = vehicle.clone();
    if let Some(s) = v.scenario.as_mut() {
        s.duration = 10.0;
        s.output_step = 1e-3;
    }
    let options = DynamicsOptions {
        kind: BeamModelKind::Multi,
        connection: Some(ConnectionKind::Elastic),
        slosh: true,
        n_modes: 20,
        ..DynamicsOptions::for_vehicle(&v)
    };
    for (name, solver, target_ms) in [
        ("linear", Solver::Linear, 10),
        (
            "nonlinear",
            Solver::Nonlinear(NonlinearSettings::default()),
            200,
        ),
    ] {
        let request = SimulateRequest {
            options: options.clone(),
            solver,
            duration: None,
        };
        let run = run_simulation(&v, &request)?;
        let model = &run.model;
        // The coupled model's construction (structure, modes, slosh) is timed apart from the integration.
        let t_integrate = best_of(3, || {
            let scenario = &run.scenario;
            match solver {
                Solver::Linear => Ok(clusterflex::dynamics::simulate_linear(model, scenario)?),
                Solver::Nonlinear(s) => Ok(clusterflex::dynamics::simulate_nonlinear(
                    model, scenario, &s,
                )?),
            }
        })?;
        let stats = &run.response.stats;
        report(
            &format!(
                "simulate {name}: 10 s at 1 kHz, {} states, {} RHS evaluations",
                stats.n_states, stats.n_rhs_evaluations
            ),
            t_integrate,
            Duration::from_millis(target_ms),
        );
        loads_overhead(&v, model, &run.scenario, solver, t_integrate)?;
    }
    Ok(())
}

/// Issue 14's case: the same run with load recovery at 20 stations per body; the target is 1.5 times
/// the linear run and 1.2 times the nonlinear one.
fn loads_overhead(
    vehicle: &Vehicle,
    model: &clusterflex::dynamics::CoupledModel,
    scenario: &clusterflex::model::Scenario,
    solver: Solver,
    without: Duration,
) -> Result<()> {
    use clusterflex::dynamics::{load_model, LoadStations};
    let stations = LoadStations::Nodes(20);
    let lm = load_model(vehicle, model, &stations)?;
    let (name, factor) = match solver {
        Solver::Linear => ("linear", 1.5),
        Solver::Nonlinear(_) => ("nonlinear", 1.2),
    };
    let t = best_of(3, || match solver {
        Solver::Linear => Ok(clusterflex::dynamics::simulate_linear_with_loads(
            model, &lm, scenario,
        )?),
        Solver::Nonlinear(s) => Ok(clusterflex::dynamics::simulate_nonlinear_with_loads(
            model, &lm, scenario, &s,
        )?),
    })?;
    report(
        &format!(
            "simulate {name} with loads: {} stations, {:.0} % over the run alone",
            lm.n_stations(),
            (t.as_secs_f64() / without.as_secs_f64() - 1.0) * 100.0
        ),
        t,
        without.mul_f64(factor),
    );
    Ok(())
}
