//! The `clusterflex` command: argument parsing, file IO and printing only; the work is in the library.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use clusterflex::dynamics::{ControlKind, DynamicsOptions, NonlinearMethod, NonlinearSettings};
use clusterflex::dynamics::{LoadStations, DEFAULT_STATIONS_PER_BODY};
use clusterflex::loads::{loads_files, loads_run_table, loads_summary_json, run_loads};
use clusterflex::model::{parse_vehicle, BoosterKinematics, ConnectionKind, Vehicle};
use clusterflex::modes::{modes_files, modes_json, modes_table, run_modes, ModesRequest};
use clusterflex::report::write::{check_output_dir, write_tree, WriteError};
use clusterflex::simulate::{
    run_simulation, simulation_files, simulation_json, simulation_table, SimulateRequest, Solver,
};
use clusterflex::simulate::{scenario_of, JobError, DURATION};
use clusterflex::structure::BeamModelKind;
use clusterflex::study::{run_study, run_summary, study_files, Provenance};
use clusterflex::tanks::{run_slosh, slosh_csv, slosh_json, slosh_table};
use formulation::FormulationArgs;
use std::io::Write;
use std::path::{Path, PathBuf};

mod allocator;
mod bench;
mod formulation;
mod frequency;
mod sweep;
mod timeline;

/// Structural dynamics of clustered launch vehicles: multi-beam modes, slosh, coupled flight dynamics.
#[derive(Parser)]
#[command(name = "clusterflex", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a vehicle file and print its mass properties.
    Check {
        /// Vehicle description (TOML, or JSON with the same fields).
        vehicle: PathBuf,
    },
    /// Free–free modes of the structure (liquid frozen).
    Modes(ModesArgs),
    /// Equivalent spring–mass slosh models of every tank at the flight condition.
    Slosh(SloshArgs),
    /// Coupled flight dynamics in time: vertex, slosh and connection displacements, attitude.
    Simulate(SimulateArgs),
    /// The linear model of the time slice (A, B, C, D with named signals) as JSON and CSV.
    Linearize(frequency::LinearizeArgs),
    /// Open- and closed-loop poles with frequency, damping and character.
    Poles(frequency::PolesArgs),
    /// Attitude-loop margins with flex and slosh: rigid margins, mode peaks, Bode and Nichols plots.
    Margins(frequency::MarginsArgs),
    /// Every comparison of Xu et al. (2020) on one vehicle, as a report.
    Study(StudyArgs),
    /// A whole flight: every slice of the file's [timeline], modes tracked from slice to slice.
    Timeline(timeline::TimelineArgs),
    /// A dispersion sweep: many cases with fields of the vehicle file drawn from distributions.
    Sweep(sweep::SweepArgs),
    /// Time every stage on RV-1 against its target (a benchmark, not a test).
    Bench {
        /// Vehicle description to time (default: examples/rv1.toml).
        #[arg(default_value = "examples/rv1.toml")]
        vehicle: PathBuf,
    },
}

/// Options shared by every command that builds the structure.
#[derive(Args, Clone)]
pub(crate) struct StructureArgs {
    /// Multi-beam (core and boosters elastic), single-beam (boosters rigid followers on the core line), or
    /// core-only (the paper's traditional model: the core alone, boosters and connections left out).
    #[arg(long = "model", value_enum, default_value_t = ModelArg::Multi)]
    model: ModelArg,
    /// Override every connection's type.
    #[arg(long, value_enum)]
    connection: Option<ConnectionArg>,
    /// Override every booster's kinematics: pin (slopes free) or chord (the paper's eq. 20; multi-beam).
    #[arg(long, value_enum)]
    kinematics: Option<KinematicsArg>,
    /// Finite elements per metre of body length (overrides the file's mesh setting).
    #[arg(long)]
    elements_per_metre: Option<f64>,
    #[command(flatten)]
    formulation: FormulationArgs,
    /// Flight time of the file's [timeline] to analyse, s (default: the file as written).
    #[arg(long)]
    time: Option<f64>,
}

/// Where and how results go.
#[derive(Args, Clone)]
pub(crate) struct OutputArgs {
    /// Write the result files here (the command's help lists them).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty --out directory.
    #[arg(long)]
    pub force: bool,
    /// Print the result as JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

impl OutputArgs {
    /// Refuse an unusable --out before any computing (see [`check_out`]).
    pub fn check(&self) -> Result<()> {
        self.out
            .as_deref()
            .map_or(Ok(()), |dir| check_out(dir, self.force))
    }

    /// Print `json` or `table`, then write `files` if --out was given.
    pub fn emit(
        &self,
        json: &serde_json::Value,
        table: &str,
        files: impl FnOnce() -> Vec<(String, Vec<u8>)>,
    ) -> Result<()> {
        if self.json {
            print_out(&format!("{}\n", serde_json::to_string_pretty(json)?))?;
        } else {
            print_out(table)?;
        }
        if let Some(dir) = &self.out {
            write_out(dir, &files(), self.force)?;
        }
        Ok(())
    }
}

#[derive(Args)]
struct ModesArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    structure: StructureArgs,
    /// Number of elastic modes.
    #[arg(long = "modes", default_value_t = 10)]
    n_modes: usize,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(Args)]
struct SloshArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    /// Number of slosh modes per tank (default: each tank's `slosh.n_modes`, else 1).
    #[arg(long = "modes")]
    n_modes: Option<usize>,
    /// Flight time of the file's [timeline], s (default: the file as written).
    #[arg(long)]
    time: Option<f64>,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(Args)]
struct SimulateArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    #[command(flatten)]
    variant: VariantArgs,
    /// Attitude control: PD, or open loop.
    #[arg(long, value_enum, default_value_t = ControlArg::Pd)]
    control: ControlArg,
    /// Integrate the linear model of the time slice exactly (default).
    #[arg(long, conflicts_with = "nonlinear")]
    linear: bool,
    /// Integrate the nonlinear planar equations (adaptive).
    #[arg(long)]
    nonlinear: bool,
    /// Relative tolerance of the nonlinear solver, in [1e-12, 1e-2] (default 1e-6; the absolute
    /// tolerance stays 1e-9 in each state's SI unit, a modal coordinate's in metres of its largest
    /// deflection). Applies to --nonlinear and --from/--to only.
    #[arg(long)]
    tolerance: Option<f64>,
    /// ODE method of the nonlinear solver (default rk4). Applies to --nonlinear and --from/--to only.
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Simulated time, s (default: the file's scenario).
    #[arg(long)]
    duration: Option<f64>,
    /// Gravity (the file's `flight.gravity`) on every mass, with the attitude reference turning along
    /// the gravity-turn path (docs/dynamics.md §5). Applies to --nonlinear only.
    #[arg(long)]
    gravity: bool,
    /// Recover the structural loads (docs/loads.md): the summary gains their extremes; with --out,
    /// loads.csv, envelope.csv, load diagrams and connection-force histories.
    #[arg(long)]
    loads: bool,
    /// Load stations per body with --loads: mesh nodes, evenly thinned, nose and tail included
    /// (at least 2; default 20).
    #[arg(long, requires = "loads")]
    load_stations: Option<usize>,
    #[command(flatten)]
    span: timeline::SpanArgs,
    #[command(flatten)]
    output: OutputArgs,
}

/// The model-variant flags shared with `simulate`: structure, slosh, elastic modes.
#[derive(Args)]
pub(crate) struct VariantArgs {
    #[command(flatten)]
    structure: StructureArgs,
    /// Slosh masses on, or liquid frozen.
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    slosh: OnOff,
    /// Elastic modes kept.
    #[arg(long = "modes", default_value_t = clusterflex::dynamics::DEFAULT_N_MODES)]
    n_modes: usize,
}

impl VariantArgs {
    /// Load the vehicle, apply the mesh override and build the dynamics options.
    pub(crate) fn load(
        &self,
        path: &Path,
        control: ControlArg,
    ) -> Result<(Vehicle, DynamicsOptions)> {
        let mut vehicle = load_vehicle(path)?;
        self.structure.apply(&mut vehicle, path)?;
        let options = DynamicsOptions {
            kind: self.structure.kind(),
            connection: self.structure.connection(),
            kinematics: self.structure.kinematics(),
            slosh: matches!(self.slosh, OnOff::On),
            control: control_kind(control),
            n_modes: self.n_modes,
            ..DynamicsOptions::for_vehicle(&vehicle)
        };
        Ok((vehicle, options))
    }
}

/// The `--control` flag as the dynamics stage's kind.
pub(crate) fn control_kind(control: ControlArg) -> ControlKind {
    match control {
        ControlArg::Pd => ControlKind::Pd,
        ControlArg::Off => ControlKind::Off,
    }
}

#[derive(Args)]
struct StudyArgs {
    /// Vehicle description (TOML, or JSON with the same fields).
    vehicle: PathBuf,
    /// Output directory: report.html, report.md, figures/, data/, metrics.json.
    #[arg(long)]
    out: PathBuf,
    /// Parallel runs (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Write into an existing non-empty directory.
    #[arg(long)]
    force: bool,
    /// Flight time of the file's [timeline], s (default: the file as written).
    #[arg(long)]
    time: Option<f64>,
}

#[derive(Clone, Copy, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControlArg {
    Pd,
    Off,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Kutta's 3/8 rule, fourth order, embedded third-order estimate: the largest stable step per
    /// evaluation for lightly damped modes.
    Rk4,
    /// Tsitouras 5(4): fewer steps at tight tolerances.
    Tsit5,
    /// Variable-order BDF, finite-difference Jacobian.
    Bdf,
    /// ESDIRK 3(4), L-stable, finite-difference Jacobian.
    Esdirk34,
}

impl From<MethodArg> for NonlinearMethod {
    fn from(method: MethodArg) -> NonlinearMethod {
        match method {
            MethodArg::Rk4 => NonlinearMethod::Explicit,
            MethodArg::Tsit5 => NonlinearMethod::ExplicitFifthOrder,
            MethodArg::Bdf => NonlinearMethod::Implicit,
            MethodArg::Esdirk34 => NonlinearMethod::ImplicitRungeKutta,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    Multi,
    Single,
    CoreOnly,
}

#[derive(Clone, Copy, ValueEnum)]
enum ConnectionArg {
    Rigid,
    Elastic,
}

#[derive(Clone, Copy, ValueEnum)]
enum KinematicsArg {
    Pin,
    Chord,
}

impl StructureArgs {
    fn kinematics(&self) -> Option<BoosterKinematics> {
        self.kinematics.map(|k| match k {
            KinematicsArg::Pin => BoosterKinematics::Pin,
            KinematicsArg::Chord => BoosterKinematics::Chord,
        })
    }

    fn kind(&self) -> BeamModelKind {
        match self.model {
            ModelArg::Multi => BeamModelKind::Multi,
            ModelArg::Single | ModelArg::CoreOnly => BeamModelKind::Single,
        }
    }

    fn connection(&self) -> Option<ConnectionKind> {
        self.connection.map(|c| match c {
            ConnectionArg::Rigid => ConnectionKind::Rigid,
            ConnectionArg::Elastic => ConnectionKind::Elastic,
        })
    }

    /// Apply the flight time, the core-only model and the mesh override to a loaded vehicle.
    fn apply(&self, vehicle: &mut Vehicle, path: &Path) -> Result<()> {
        if self.time.is_some() {
            *vehicle = at_time(vehicle.clone(), self.time, path)?;
        }
        if matches!(self.model, ModelArg::CoreOnly) {
            *vehicle = vehicle.core_only();
        }
        self.formulation.apply(vehicle)?;
        if let Some(e) = self.elements_per_metre {
            if !(e.is_finite() && e > 0.0 && e <= 1000.0) {
                bail!("--elements-per-metre {e} is outside the allowed range (0, 1000] 1/m");
            }
            vehicle.mesh.elements_per_metre = e;
            let shortest = clusterflex::structure::shortest_element(vehicle);
            if e * shortest > 1.0 {
                eprintln!(
                    "note: --elements-per-metre {e}: no element is shorter than {shortest:.4} m ({:.0} per \
                     metre), below which the eigensolver's rounding exceeds the discretization error \
                     (docs/structure.md)",
                    1.0 / shortest
                );
            }
        }
        Ok(())
    }
}

/// The vehicle of the file at `path` at flight time `time` of its timeline (`--time`), or as written.
pub(crate) fn at_time(vehicle: Vehicle, time: Option<f64>, path: &Path) -> Result<Vehicle> {
    match time {
        Some(t) => Ok(clusterflex::model::vehicle_at(&vehicle, t)
            .with_context(|| format!("{}: --time {t}", path.display()))?),
        None => Ok(vehicle),
    }
}

/// What a failed analysis of `vehicle` says first: the file that caused it.
pub(crate) fn failed(vehicle: &Path, analysis: &str) -> String {
    format!("{}: {analysis} failed", vehicle.display())
}

/// Read and validate a vehicle file.
pub(crate) fn load_vehicle(path: &Path) -> Result<Vehicle> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read vehicle file {}", path.display()))?;
    let vehicle = parse_vehicle(&text, &path.display().to_string())?;
    Ok(vehicle)
}

/// Refuse an --out path that is a file, or a non-empty directory without --force, before any computing.
pub(crate) fn check_out(dir: &Path, force: bool) -> Result<()> {
    match check_output_dir(dir, force) {
        // The library names the option; the user gives it as --force.
        Err(WriteError::DirectoryNotEmpty { path }) => bail!(
            "--out {}: output directory {} exists and is not empty; allowed: a new or empty directory, or --force to replace its contents",
            dir.display(),
            path.display()
        ),
        other => other.with_context(|| format!("--out {}", dir.display()))?,
    };
    Ok(())
}

/// Write `text` to standard output; a closed pipe comes back as an error that `main` ends on quietly.
pub(crate) fn print_out(text: &str) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(())
}

/// Whether `error` comes from a closed output pipe (`clusterflex … | head`).
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

pub(crate) fn write_out(dir: &Path, files: &[(String, Vec<u8>)], force: bool) -> Result<()> {
    write_tree(dir, files, force)
        .with_context(|| format!("cannot write results to {}", dir.display()))?;
    eprintln!("wrote {} files to {}", files.len(), dir.display());
    Ok(())
}

fn modes(args: &ModesArgs) -> Result<()> {
    args.output.check()?;
    let mut vehicle = load_vehicle(&args.vehicle)?;
    args.structure.apply(&mut vehicle, &args.vehicle)?;
    if args.n_modes == 0 {
        bail!("--modes 0: ask for at least one elastic mode");
    }
    let request = ModesRequest {
        kind: args.structure.kind(),
        connection: args.structure.connection(),
        kinematics: args.structure.kinematics(),
        n_modes: args.n_modes,
    };
    if request.kind == BeamModelKind::Multi {
        if let Some(data) = formulation::load_component_modes(&args.vehicle, &vehicle)? {
            return formulation::modes_from_data(args, &vehicle, &request, data);
        }
    }
    let run =
        run_modes(&vehicle, request).with_context(|| failed(&args.vehicle, "modal analysis"))?;
    args.output.emit(
        &modes_json(&vehicle, &run),
        &modes_table(&vehicle, &run),
        || modes_files(&vehicle, &run),
    )
}

fn slosh(args: &SloshArgs) -> Result<()> {
    args.output.check()?;
    let vehicle = at_time(load_vehicle(&args.vehicle)?, args.time, &args.vehicle)?;
    if let Some(n) = args.n_modes {
        if !(1..=10).contains(&n) {
            bail!("--modes {n} is outside the allowed range [1, 10]");
        }
    }
    let tanks =
        run_slosh(&vehicle, args.n_modes).with_context(|| failed(&args.vehicle, "slosh model"))?;
    let json = slosh_json(&vehicle, &tanks);
    args.output.emit(&json, &slosh_table(&vehicle, &tanks), || {
        vec![
            (
                "slosh.csv".to_string(),
                slosh_csv(&vehicle, &tanks).into_bytes(),
            ),
            (
                "slosh.json".to_string(),
                serde_json::to_string_pretty(&json)
                    .unwrap_or_default()
                    .into_bytes(),
            ),
        ]
    })
}

/// The ODE solver's settings from `--tolerance` and `--method`.
fn ode_settings(args: &SimulateArgs) -> Result<NonlinearSettings> {
    let settings = match args.tolerance {
        Some(t) if !(1e-12..=1e-2).contains(&t) => {
            bail!("--tolerance {t:e} is outside the allowed range [1e-12, 1e-2]")
        }
        Some(t) => NonlinearSettings::with_tolerance(t),
        None => NonlinearSettings::default(),
    };
    Ok(NonlinearSettings {
        method: args.method.map_or(settings.method, NonlinearMethod::from),
        ..settings
    })
}

fn simulate(args: &SimulateArgs) -> Result<()> {
    args.output.check()?;
    if args.span.given() {
        return timeline::simulate_span(args);
    }
    let (vehicle, mut options) = args.variant.load(&args.vehicle, args.control)?;
    options.gravity = args.gravity;
    let solver = if args.nonlinear {
        Solver::Nonlinear(ode_settings(args)?)
    } else {
        const EXACT: &str = "the linear model is integrated exactly";
        for (flag, given, why) in [
            ("--tolerance", args.tolerance.is_some(), EXACT),
            ("--method", args.method.is_some(), EXACT),
            (
                "--gravity",
                args.gravity,
                "the time-slice linear model has no gravity (docs/dynamics.md §5)",
            ),
        ] {
            if given {
                bail!("{flag} applies to --nonlinear only: {why}")
            }
        }
        Solver::Linear
    };
    duration_flag(scenario_of(&vehicle, args.duration))
        .with_context(|| failed(&args.vehicle, "simulation"))?;
    let request = SimulateRequest {
        options,
        solver,
        duration: args.duration,
    };
    if args.loads {
        let stations = LoadStations::Nodes(args.load_stations.unwrap_or(DEFAULT_STATIONS_PER_BODY));
        let run = run_loads(&vehicle, &request, &stations)
            .with_context(|| failed(&args.vehicle, "simulation with loads"))?;
        let table = simulation_table(&vehicle, &run.run) + &loads_run_table(&run);
        return args
            .output
            .emit(&loads_summary_json(&vehicle, &run), &table, || {
                loads_files(&vehicle, &run)
            });
    }
    let run =
        run_simulation(&vehicle, &request).with_context(|| failed(&args.vehicle, "simulation"))?;
    args.output.emit(
        &simulation_json(&vehicle, &run),
        &simulation_table(&vehicle, &run),
        || simulation_files(&vehicle, &run),
    )
}

/// The library names the request's duration by its quantity ([`DURATION`]); the user set it with `--duration`.
fn duration_flag<T>(result: Result<T, JobError>) -> Result<T> {
    match result {
        Err(JobError::OutOfRange {
            what: DURATION,
            value,
            allowed,
        }) => bail!("--duration = {value} is outside the allowed range {allowed}"),
        other => Ok(other?),
    }
}

fn study(args: &StudyArgs) -> Result<()> {
    check_out(&args.out, args.force)?;
    let vehicle = at_time(load_vehicle(&args.vehicle)?, args.time, &args.vehicle)?;
    let provenance = provenance(&args.vehicle)?;
    set_jobs(args.jobs)?;
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs {elapsed}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("study {}", vehicle.name));
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let run = run_study(&vehicle, &progress).with_context(|| failed(&args.vehicle, "study"))?;
    bar.finish();
    write_out(
        &args.out,
        &study_files(&vehicle, &run, &provenance),
        args.force,
    )?;
    print_out(&format!(
        "{}\nopen {}\n",
        run_summary(&run),
        args.out.join("report.html").display()
    ))?;
    Ok(())
}

/// `--jobs N`: the worker threads of the process (all cores without it).
pub(crate) fn set_jobs(jobs: Option<usize>) -> Result<()> {
    if let Some(n) = jobs {
        if n == 0 {
            bail!("--jobs 0: give at least one");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("cannot start the worker threads")?;
    }
    Ok(())
}

/// The study's provenance: the file's name and SHA-256, this program's version, the command line.
fn provenance(path: &Path) -> Result<Provenance> {
    use sha2::Digest;
    let bytes = std::fs::read(path)
        .with_context(|| format!("cannot read vehicle file {}", path.display()))?;
    let sha256 = sha2::Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok(Provenance {
        file_name: path.display().to_string(),
        sha256,
        program: format!("clusterflex {}", env!("CARGO_PKG_VERSION")),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
    })
}

fn check(path: &Path) -> Result<()> {
    let vehicle = load_vehicle(path)?;
    if let Some((file, data)) = formulation::load_component_modes(path, &vehicle)? {
        print_out(&format!(
            "component modes {}: valid. {} core modes, {} boosters\n",
            file.display(),
            data.core.frequencies_hz.len(),
            data.boosters.len()
        ))?;
    }
    let mp = clusterflex::model::mass_properties(&vehicle);
    print_out(&format!(
        "{}: valid. {} bodies, {} connections, {} tanks; mass {:.1} kg, CG at core station {:.4} m, pitch inertia {:.6e} kg m²\n",
        vehicle.name,
        vehicle.bodies.len(),
        vehicle.connections.len(),
        vehicle.tanks().count(),
        mp.mass,
        mp.cg_core_x,
        mp.pitch_inertia
    ))?;
    print_out(&format!(
        "attitude sensor at core station {} m, rate gyro at {} m\n",
        vehicle.sensors.attitude_core_x, vehicle.sensors.rate_gyro_core_x
    ))
}

fn main() {
    allocator::keep_freed_memory();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check { vehicle } => check(vehicle),
        Command::Modes(args) => modes(args),
        Command::Slosh(args) => slosh(args),
        Command::Simulate(args) => simulate(args),
        Command::Study(args) => study(args),
        Command::Linearize(args) => frequency::linearize(args),
        Command::Poles(args) => frequency::poles(args),
        Command::Margins(args) => frequency::margins(args),
        Command::Timeline(args) => timeline::timeline(args),
        Command::Bench { vehicle } => bench::run(vehicle),
        Command::Sweep(args) => sweep::sweep(args),
    };
    if let Err(e) = result {
        if is_broken_pipe(&e) {
            // The reader has what it wanted (`| head`): end quietly, as ripgrep does.
            std::process::exit(0);
        }
        eprintln!("error: {e:#}{}", flag_hint(&e));
        std::process::exit(1);
    }
}

/// The command-line flag that does what a library error asks for, if one does: the library speaks
/// of quantities and the file, the CLI of its flags.
fn flag_hint(error: &anyhow::Error) -> &'static str {
    use clusterflex::dynamics::DynamicsError;
    use clusterflex::simulate::JobError;
    let no_authority = error.chain().any(|cause| {
        let dynamics = cause.downcast_ref::<DynamicsError>().or_else(|| {
            cause.downcast_ref::<JobError>().and_then(|job| match job {
                JobError::Dynamics(inner) => Some(inner),
                _ => None,
            })
        });
        matches!(dynamics, Some(DynamicsError::NoControlAuthority { .. }))
    });
    use clusterflex::structure::StructureError;
    let needs_chord = error.chain().any(|cause| {
        let structure = cause.downcast_ref::<StructureError>().or_else(|| {
            cause.downcast_ref::<JobError>().and_then(|job| match job {
                JobError::Structure(inner) => Some(inner),
                _ => None,
            })
        });
        matches!(structure, Some(StructureError::ComponentModesNeedChord))
    });
    if no_authority {
        " (--control off)"
    } else if needs_chord {
        " (--kinematics chord)"
    } else {
        varying_flags(error)
    }
}

/// The flags of `simulate --from/--to` that a time-varying run's refusal is about.
fn varying_flags(error: &anyhow::Error) -> &'static str {
    use clusterflex::timeline::varying::VaryingError;
    match error
        .chain()
        .find_map(|cause| cause.downcast_ref::<VaryingError>())
    {
        Some(VaryingError::NoTimeline) => " (--from/--to)",
        Some(VaryingError::EmptySpan { .. }) => " (--from, --to)",
        Some(VaryingError::SliceStep { .. }) => " (--slice-step)",
        Some(VaryingError::ModeSwap { .. }) => " (--slice-step, --modes)",
        _ => "",
    }
}
