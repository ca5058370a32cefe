//! `clusterflex bench`: wall-clock timings of the commands against the targets of the issues. A
//! benchmark, never a test: it prints numbers and ratios to the target, and fails nothing.
//!
//! Every case runs the model variant its command runs without flags: the options come from parsing
//! the command line `clusterflex <command> VEHICLE` with the CLI's own parser, so the bench cannot
//! drift from the commands' defaults (multi-beam, the file's connection types, slosh on,
//! `DEFAULT_N_MODES` elastic modes, PD control).

use crate::{load_vehicle, Cli, Command};
use anyhow::{bail, Context, Result};
use clap::Parser;
use clusterflex::dynamics::{simulate_linear, simulate_nonlinear, DynamicsOptions};
use clusterflex::dynamics::{ConnectionKind, NonlinearSettings};
use clusterflex::frequency::{margins_with_closed_poles, poles_of, LoopCriteria};
use clusterflex::model::Vehicle;
use clusterflex::modes::{run_modes, ModesRequest};
use clusterflex::simulate::{
    run_simulation, simulation_json, simulation_table, SimulateRequest, Solver,
};
use clusterflex::structure::{shortest_element, BeamModelKind};
use clusterflex::study::{
    run_study, MODAL_ANALYSES, PAPER_FORMULATION_VARIANTS, STRUCTURAL_EXCITATIONS, VARIANTS,
};
use clusterflex::timeline::{run_timeline, slice_times, TimelineRequest};
use std::path::Path;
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
        "{what:<66} {:>9.2} ms  (target {:>6.1} ms, ratio {:.2})",
        time.as_secs_f64() * 1e3,
        target.as_secs_f64() * 1e3,
        time.as_secs_f64() / target.as_secs_f64()
    );
}

/// A time beside the time of the solver inside it.
fn report_ratio(what: &str, time: Duration, solver: Duration) {
    println!(
        "{what:<66} {:>9.2} ms  ({:.2} × the solver's {:.2} ms)",
        time.as_secs_f64() * 1e3,
        time.as_secs_f64() / solver.as_secs_f64(),
        solver.as_secs_f64() * 1e3
    );
}

/// The vehicle and dynamics options of `clusterflex <words> VEHICLE` with no other flags.
fn command_defaults(words: &[&str], path: &Path) -> Result<(Vehicle, DynamicsOptions)> {
    let mut line = vec!["clusterflex".into()];
    line.extend(words.iter().map(|w| w.into()));
    line.push(path.as_os_str().to_owned());
    match Cli::parse_from(line).command {
        Command::Simulate(args) => args.variant.load(path, args.control),
        Command::Timeline(args) => args.variant.load(path, args.control),
        _ => bail!("no model variant for `{}`", words.join(" ")),
    }
}

/// Says which variant `options` is.
fn variant_words(vehicle: &Vehicle, options: &DynamicsOptions) -> String {
    let connections = match options.connection {
        Some(ConnectionKind::Rigid) => "rigid connections".to_string(),
        Some(ConnectionKind::Elastic) => "elastic connections".to_string(),
        None => {
            let n_elastic = vehicle
                .connections
                .iter()
                .filter(|c| c.kind == ConnectionKind::Elastic)
                .count();
            format!(
                "the file's connections ({n_elastic} of {} elastic)",
                vehicle.connections.len()
            )
        }
    };
    let kind = match options.kind {
        BeamModelKind::Multi => "multi-beam",
        BeamModelKind::Single => "single-beam",
    };
    let slosh = if options.slosh {
        "slosh on"
    } else {
        "slosh off"
    };
    format!(
        "{kind}, {connections}, {slosh}, {} modes, {:?} control",
        options.n_modes, options.control
    )
}

/// Time every command on the vehicle file at `path`.
pub fn run(path: &Path) -> Result<()> {
    let vehicle = load_vehicle(path)?;
    println!(
        "clusterflex bench on {} (best of 3 or 5 runs; one thread unless noted)",
        vehicle.name
    );
    let (_, options) = command_defaults(&["simulate"], path)?;
    println!(
        "variant (every command's default): {}",
        variant_words(&vehicle, &options)
    );
    modes(&vehicle, &options)?;
    // Before the simulations: after them (their whole-command `--out` runs write hundreds of MB of files
    // and the in-process loads runs leave a large heap) the same in-process poles + margins timed
    // 13.8–14.7 ms instead of 9.6–10.3 ms, with the same instruction count; a user's `poles` or
    // `margins` is a fresh process.
    frequency_domain(path)?;
    simulations(path)?;
    study(&vehicle)?;
    timeline(path)
}

/// `modes --modes 30` (the file's connections) at the file's mesh and at 5 to 100 elements per
/// metre, with the exponent of time against degrees of freedom. A mesh finer than
/// `shortest_element` (the rounding limit of K + sM) is not built: such a point says so, and the
/// exponent is fitted over the points meshed as requested.
fn modes(vehicle: &Vehicle, options: &DynamicsOptions) -> Result<()> {
    let request = ModesRequest {
        kind: options.kind,
        connection: options.connection,
        kinematics: options.kinematics,
        n_modes: 30,
    };
    let finest_per_metre = 1.0 / shortest_element(vehicle);
    let mut points = Vec::new();
    for epm in [
        vehicle.mesh.elements_per_metre,
        5.0,
        10.0,
        20.0,
        40.0,
        100.0,
    ] {
        let mut v = vehicle.clone();
        v.mesh.elements_per_metre = epm;
        let n_dof = match run_modes(&v, request) {
            Ok(run) => run.model.n_dof,
            Err(e) => {
                println!("modes: 30 modes, {epm} elements/m: fails ({e})");
                continue;
            }
        };
        let t = best_of(5, || Ok(run_modes(&v, request)?))?;
        let capped = epm > finest_per_metre;
        let mesh = if capped {
            format!(
                "{epm} elements/m asked, meshed at the shortest element, {finest_per_metre:.1}/m"
            )
        } else {
            format!("{epm} elements/m")
        };
        report(
            &format!("modes: 30 modes, {mesh} ({n_dof} DOFs)"),
            t,
            Duration::from_millis(if epm == 20.0 { 8 } else { 20 }),
        );
        if epm != vehicle.mesh.elements_per_metre && !capped {
            points.push(((n_dof as f64).ln(), t.as_secs_f64().ln()));
        }
    }
    if let [first, .., last] = points[..] {
        println!(
            "modes: time ∝ N^{:.2} between {:.0} and {:.0} DOFs, the meshes built as asked (target ≤ 1.05; \
             no element is shorter than {:.1} mm, where ε λ_max of K + sM would pass a tenth of λ₁)",
            (last.1 - first.1) / (last.0 - first.0),
            first.0.exp(),
            last.0.exp(),
            1e3 / finest_per_metre
        );
    }
    Ok(())
}

/// `simulate --linear --json` and `simulate --nonlinear --json`: the integration alone, the whole
/// job in process (model, integration, summary), and the whole process.
fn simulations(path: &Path) -> Result<()> {
    for (name, solver, target) in [
        ("linear", Solver::Linear, Duration::from_millis(30)),
        (
            "nonlinear",
            Solver::Nonlinear(NonlinearSettings::default()),
            Duration::ZERO,
        ),
    ] {
        let (vehicle, options) = command_defaults(&["simulate", &format!("--{name}")], path)?;
        let request = SimulateRequest {
            options,
            solver,
            duration: None,
        };
        let run = run_simulation(&vehicle, &request)?;
        let (model, scenario) = (&run.model, &run.scenario);
        let t_integrate = best_of(3, || match solver {
            Solver::Linear => Ok(simulate_linear(model, scenario)?),
            Solver::Nonlinear(s) => Ok(simulate_nonlinear(model, scenario, &s)?),
        })?;
        let stats = &run.response.stats;
        println!(
            "simulate --{name}: {} s at {} s, {} states, {} RHS evaluations: integration {:.2} ms",
            scenario.duration,
            scenario.output_step,
            stats.n_states,
            stats.n_rhs_evaluations,
            t_integrate.as_secs_f64() * 1e3
        );
        let t_job = best_of(3, || {
            let run = run_simulation(&vehicle, &request)?;
            Ok((
                simulation_json(&vehicle, &run),
                simulation_table(&vehicle, &run),
            ))
        })?;
        report_ratio(
            &format!("simulate --{name} --json, in process (all cores)"),
            t_job,
            t_integrate,
        );
        let t_process = process_time(&[
            "simulate",
            &path.to_string_lossy(),
            &format!("--{name}"),
            "--json",
        ])?;
        report_ratio(
            &format!("simulate --{name} --json, whole process"),
            t_process,
            t_integrate,
        );
        if target > Duration::ZERO {
            report(
                &format!("simulate --{name} --json, whole process"),
                t_process,
                target,
            );
        } else {
            println!("  (target: the whole process within 1.3 × the integration)");
        }
        loads_overhead(
            &vehicle,
            &request.options,
            (model, scenario),
            solver,
            t_integrate,
        )?;
        loads_commands(path, name, t_process)?;
    }
    Ok(())
}

/// `poles` and `margins` (the default 1000-point grid): the analysis of the coupled model in
/// process, as the commands run it. Their model variant flags are `simulate`'s (one `VariantArgs`),
/// with PD control.
fn frequency_domain(path: &Path) -> Result<()> {
    let (vehicle, options) = command_defaults(&["simulate", "--control", "pd"], path)?;
    let model = clusterflex::dynamics::coupled_model(&vehicle, &options)?;
    let t = best_of(5, || {
        let (_, closed_loop) = poles_of(&model)?;
        let closed_loop = closed_loop.context("PD control has closed-loop poles")?;
        Ok(margins_with_closed_poles(
            &model,
            &LoopCriteria::default(),
            &closed_loop,
        )?)
    })?;
    report(
        "poles + margins: 1000-point grid, in process",
        t,
        Duration::from_millis(10),
    );
    Ok(())
}

/// A parallel job timed (best of `n_runs`) with one thread and with all cores, against `target`, and
/// its parallel efficiency against `efficiency_target` (per cent).
fn parallel_case(
    what: &str,
    n_runs: usize,
    target: Duration,
    efficiency_target: f64,
    job: impl Fn() -> Result<()> + Sync,
) -> Result<()> {
    let n_cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut times = Vec::new();
    for n_threads in [1, n_cores] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n_threads)
            .build()?;
        let t = best_of(n_runs, || pool.install(&job))?;
        report(&format!("{what} ({n_threads} threads)"), t, target);
        times.push(t.as_secs_f64());
    }
    let name = what.split(':').next().unwrap_or(what);
    println!(
        "{name}: parallel efficiency on {n_cores} cores {:.0} % (target ≥ {efficiency_target:.0} %)",
        100.0 * times[0] / (n_cores as f64 * times[1])
    );
    Ok(())
}

/// `study` in process with one thread and with all cores, and the parallel efficiency.
fn study(vehicle: &Vehicle) -> Result<()> {
    let what = format!(
        "study: {} modal analyses, {} simulations ({} variants and {} in the paper's formulation × the gust and {} \
         excitations), margins",
        MODAL_ANALYSES.len(),
        (VARIANTS.len() + PAPER_FORMULATION_VARIANTS) * (1 + STRUCTURAL_EXCITATIONS),
        VARIANTS.len(),
        PAPER_FORMULATION_VARIANTS,
        STRUCTURAL_EXCITATIONS
    );
    parallel_case(&what, 3, Duration::from_millis(500), 85.0, || {
        Ok(run_study(vehicle, &|_, _| {}).map(|_| ())?)
    })
}

/// Slices of issue 15's timeline case.
const TIMELINE_SLICES: usize = 1000;

/// Issue 15's case: `timeline --slices 1000` on the file's timeline (else `rv1-flight.toml` beside
/// it): mass properties, modes, slosh, poles and margins per slice, and the tracking; target 10 s and
/// a parallel efficiency of 90 %. One run each: it is long.
fn timeline(path: &Path) -> Result<()> {
    let file = match load_vehicle(path)?.timeline {
        Some(_) => path.to_path_buf(),
        None => path.with_file_name("rv1-flight.toml"),
    };
    let (vehicle, options) = command_defaults(&["timeline", "--out", "unused"], &file)?;
    let Some(flight) = vehicle.timeline.as_ref() else {
        println!("timeline: {} has no [timeline], skipped", file.display());
        return Ok(());
    };
    let request = TimelineRequest {
        options,
        criteria: LoopCriteria::default(),
        times: slice_times(&vehicle, flight, TIMELINE_SLICES),
    };
    parallel_case(
        &format!(
            "timeline: {} slices of {}",
            request.times.len(),
            file.display()
        ),
        1,
        Duration::from_secs(10),
        90.0,
        || Ok(run_timeline(&vehicle, &request, &|_, _| {}).map(|_| ())?),
    )
}

/// Best of 3 wall-clock times of the whole process `clusterflex ARGS` (its standard output and
/// its notes on standard error, such as `--out`'s "wrote N files", discarded).
fn process_time(args: &[&str]) -> Result<Duration> {
    best_of(3, || {
        let status = std::process::Command::new(std::env::current_exe()?)
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()?;
        if !status.success() {
            bail!("clusterflex {} failed", args.join(" "));
        }
        Ok(())
    })
}

/// Load stations per body in issue 14's case.
const LOAD_STATIONS_PER_BODY: usize = 20;

/// Issue 14's overhead as a user meets it: the whole process `simulate --NAME --loads --json` against `simulate --NAME --json` (`without`), and both with `--out` (every
/// file written: with loads, `loads.csv` holds every station's histories).
fn loads_commands(path: &Path, name: &str, without: Duration) -> Result<()> {
    let vehicle = path.to_string_lossy();
    let solver = format!("--{name}");
    let per_body = LOAD_STATIONS_PER_BODY.to_string();
    let loads = ["--loads", "--load-stations", &per_body];
    let with = process_time(&[&["simulate", &vehicle, &solver, "--json"], &loads[..]].concat())?;
    // The row of the whole process with `--loads` and `flag` against the same without `--loads`.
    let report_overhead = |flag: &str, with: Duration, without: Duration| {
        println!(
            "{:<66} {:>9.2} ms  ({:+.0} % over simulate {solver} {flag}, {:.2} ms)",
            format!("simulate {solver} --loads {flag}, whole process"),
            with.as_secs_f64() * 1e3,
            (with.as_secs_f64() / without.as_secs_f64() - 1.0) * 100.0,
            without.as_secs_f64() * 1e3
        );
    };
    report_overhead("--json", with, without);
    let dir = std::env::temp_dir().join(format!("clusterflex-bench-{}", std::process::id()));
    let out = dir.to_string_lossy();
    let files = |with_loads: bool| {
        let mut args = vec!["simulate", &vehicle, &solver, "--out", &out, "--force"];
        if with_loads {
            args.extend(loads);
        }
        process_time(&args)
    };
    let (plain, with) = (files(false), files(true));
    std::fs::remove_dir_all(&dir).ok();
    report_overhead("--out", with?, plain?);
    Ok(())
}

/// Issue 14's case: the same run (the same model variant, `options`) with load recovery at 20
/// stations per body, every station's history kept (as `simulate --loads` writes them); the target is
/// 1.5 times the linear run and 1.2 times the nonlinear one.
fn loads_overhead(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    (model, scenario): (
        &clusterflex::dynamics::CoupledModel,
        &clusterflex::model::Scenario,
    ),
    solver: Solver,
    without: Duration,
) -> Result<()> {
    use clusterflex::dynamics::{load_model, LoadStations};
    let stations = LoadStations::Nodes(LOAD_STATIONS_PER_BODY);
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
    println!(
        "  loads: {LOAD_STATIONS_PER_BODY} stations per body ({} in all, {} connections), {}",
        lm.n_stations(),
        lm.n_connections(),
        variant_words(vehicle, options)
    );
    report(
        &format!(
            "simulate {name} with loads, in process: {:+.0} % over the run alone (target {:+.0} %)",
            (t.as_secs_f64() / without.as_secs_f64() - 1.0) * 100.0,
            (factor - 1.0) * 100.0
        ),
        t,
        without.mul_f64(factor),
    );
    Ok(())
}
