//! The `study` job: every comparison of Xu et al. (2020) on one vehicle — Table 1 and Figs. 4–12 — as
//! independent runs in parallel, with metrics, figures and a report.
//!
//! Each figure compares two model variants (a baseline and a variant) on some outputs. The variants differ in
//! the structural idealization (single- or multi-beam), the connections (rigid or elastic) and slosh (off:
//! liquid frozen; on: slosh masses). The excitation is the file's scenario. The linear model of the time
//! slice is integrated exactly, so the comparisons carry no integration error.

use crate::frequency::{check_gimbal, margins_section, poles_of, CharacterizedPole, PoleCharacter};
use crate::loads::{run_loads, study_loads_section};
use crate::modes::{mode_shapes_figure, run_modes, ModesRequest, ModesRun};
use crate::simulate::{
    scenario_of, simulation_csv, JobError, SimulateRequest, SimulationRun, Solver,
};
use crate::tanks::run_slosh;
use clusterflex_dynamics::{
    BeamModelKind, ConnectionKind, ControlKind, CoupledModel, DynamicsOptions, LoadHistory,
    LoadStations, OutputKind, SloshSignal, TimeResponse,
};
use clusterflex_model::{BoosterKinematics, Gust, Vehicle};
use clusterflex_report::document::{
    figure_files, report_html, report_markdown, Block, Report, Section,
};
use clusterflex_report::figure::{panel_figure_svg, Figure, PanelFigure, Series, Style};
use clusterflex_report::metrics::{compare, finding, SignalMetrics};
use clusterflex_report::schema::{
    output_record, ComparisonRecord, ExcitationRecord, MetricsDocument, ModeRecord, OutputRecord,
};
use rayon::prelude::*;
use std::borrow::Cow;

mod paper;
mod paper_runs;
mod signals;
mod vibration;

use signals::RunSignals;

pub use paper_runs::{PaperRuns, PAPER_COUNTS, PAPER_FORMULATION_VARIANTS};

pub use vibration::{
    excitation_figure_name, study_excitations, StudyExcitation, DEFAULT_FORCE_IMPULSE,
    DEFAULT_GIMBAL_PULSE, STRUCTURAL_EXCITATIONS,
};

/// One model variant of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Short key, used in file names.
    pub key: &'static str,
    /// Words for tables and legends.
    pub label: &'static str,
    /// Single- or multi-beam.
    pub kind: BeamModelKind,
    /// Rigid or elastic connections.
    pub connection: ConnectionKind,
    /// Slosh masses on.
    pub slosh: bool,
    /// The paper's traditional model: the core alone (`Vehicle::core_only`), boosters and connections
    /// left out; otherwise the boosters are in the model (a single-beam model carries their mass,
    /// aerodynamics and thrust on the core line).
    pub core_only: bool,
}

/// The variants the paper's figures need.
pub const VARIANTS: [Variant; 7] = [
    Variant {
        core_only: true,
        ..variant(
            "core_only",
            "core-only single-beam (the paper's traditional model), no slosh",
            BeamModelKind::Single,
            ConnectionKind::Rigid,
            false,
        )
    },
    variant(
        "single_rigid",
        "single-beam with the boosters on the core line, rigid, no slosh",
        BeamModelKind::Single,
        ConnectionKind::Rigid,
        false,
    ),
    variant(
        "multi_rigid",
        "multi-beam, rigid, no slosh",
        BeamModelKind::Multi,
        ConnectionKind::Rigid,
        false,
    ),
    variant(
        "single_rigid_slosh",
        "single-beam with the boosters on the core line, rigid, slosh",
        BeamModelKind::Single,
        ConnectionKind::Rigid,
        true,
    ),
    variant(
        "multi_rigid_slosh",
        "multi-beam, rigid, slosh",
        BeamModelKind::Multi,
        ConnectionKind::Rigid,
        true,
    ),
    variant(
        "multi_elastic",
        "multi-beam, elastic, no slosh",
        BeamModelKind::Multi,
        ConnectionKind::Elastic,
        false,
    ),
    variant(
        "multi_elastic_slosh",
        "multi-beam, elastic, slosh",
        BeamModelKind::Multi,
        ConnectionKind::Elastic,
        true,
    ),
];

const fn variant(
    key: &'static str,
    label: &'static str,
    kind: BeamModelKind,
    connection: ConnectionKind,
    slosh: bool,
) -> Variant {
    Variant {
        key,
        label,
        kind,
        connection,
        slosh,
        core_only: false,
    }
}

/// Which bodies a vertex comparison looks at, taken from the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bodies {
    /// The core only.
    Core,
    /// The core and every booster.
    All,
}

/// Which outputs a comparison looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outputs {
    /// `vertex_<body>` of the bodies.
    Vertex(Bodies),
    /// The first slosh mode of every tank.
    Slosh,
    /// Every connection deflection.
    Connections,
    /// The deflection of the connection that deflects most (largest peak absolute value) in the variant.
    MostDeflectedConnection,
}

/// One figure of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparisonSpec {
    /// Figure id, e.g. "fig5".
    pub figure: &'static str,
    /// What it shows.
    pub name: &'static str,
    /// Baseline variant key.
    pub baseline: &'static str,
    /// Variant key.
    pub variant: &'static str,
    /// The outputs compared.
    pub outputs: Outputs,
    /// The paper's finding, in its words.
    pub paper: &'static str,
}

/// The paper's Figs. 5–12 as comparisons; Fig. 5 twice, against each single-beam model.
pub const COMPARISONS: [ComparisonSpec; 10] = [
    ComparisonSpec {
        figure: "fig5",
        name: "core vertex displacement, the paper's core-only single-beam model vs multi-beam",
        baseline: "core_only",
        variant: "multi_rigid",
        outputs: Outputs::Vertex(Bodies::Core),
        paper: "multi-beam displacement about 20 % larger than the traditional model",
    },
    ComparisonSpec {
        figure: "fig5b",
        name: "core vertex displacement, single-beam with the boosters on the core line vs multi-beam",
        baseline: "single_rigid",
        variant: "multi_rigid",
        outputs: Outputs::Vertex(Bodies::Core),
        paper: "multi-beam displacement about 20 % larger than the traditional model",
    },
    ComparisonSpec {
        figure: "fig6a",
        name: "slosh displacement, single-beam with the boosters on the core line vs multi-beam",
        baseline: "single_rigid_slosh",
        variant: "multi_rigid_slosh",
        outputs: Outputs::Slosh,
        paper: "slosh amplitude about 25 % larger in the multi-beam model, frequency higher",
    },
    ComparisonSpec {
        figure: "fig6b",
        name: "core vertex displacement without vs with slosh",
        baseline: "multi_rigid",
        variant: "multi_rigid_slosh",
        outputs: Outputs::Vertex(Bodies::Core),
        paper: "with slosh the vertex amplitude increases significantly and its frequency is lower",
    },
    ComparisonSpec {
        figure: "fig7",
        name: "connection deflections, rigid vs elastic connections",
        baseline: "multi_rigid",
        variant: "multi_elastic",
        outputs: Outputs::Connections,
        paper: "elastic connections deflect (B1, B2, H1, H2 shown); a rigid connection does not",
    },
    ComparisonSpec {
        figure: "fig8",
        name: "core and booster vertex displacement, rigid vs elastic connections",
        baseline: "multi_rigid",
        variant: "multi_elastic",
        outputs: Outputs::Vertex(Bodies::All),
        paper: "core amplitude about +15 %, frequency a little lower; booster1 displacement greatly increased",
    },
    ComparisonSpec {
        figure: "fig9",
        name: "deflection of the most deflected connection, without vs with slosh",
        baseline: "multi_elastic",
        variant: "multi_elastic_slosh",
        outputs: Outputs::MostDeflectedConnection,
        paper: "with slosh the B1 deflection changes greatly",
    },
    ComparisonSpec {
        figure: "fig10",
        name: "slosh displacement, rigid vs elastic connections",
        baseline: "multi_rigid_slosh",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Slosh,
        paper: "slosh frequency changes little, amplitude increases",
    },
    ComparisonSpec {
        figure: "fig11",
        name: "core and booster vertex displacement with slosh, rigid vs elastic connections",
        baseline: "multi_rigid_slosh",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Vertex(Bodies::All),
        paper: "core vertex changes little; booster1 amplitude greatly increased",
    },
    ComparisonSpec {
        figure: "fig12",
        name: "core and booster vertex displacement, rigid without slosh vs elastic with slosh",
        baseline: "multi_rigid",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Vertex(Bodies::All),
        paper: "core maximum +10 %, minimum −30 %; the boosters change much more than the core",
    },
];

/// The study's modal analyses, in [`StudyRun`] order: multi-beam rigid and elastic (pin kinematics, the
/// file's default), single-beam, and multi-beam rigid with the paper's chord kinematics (`None`: as in the
/// file).
pub const MODAL_ANALYSES: [(BeamModelKind, ConnectionKind, Option<BoosterKinematics>); 4] = [
    (BeamModelKind::Multi, ConnectionKind::Rigid, None),
    (BeamModelKind::Multi, ConnectionKind::Elastic, None),
    (BeamModelKind::Single, ConnectionKind::Rigid, None),
    (
        BeamModelKind::Multi,
        ConnectionKind::Rigid,
        Some(BoosterKinematics::Chord),
    ),
];

/// Number of elastic modes of the study's coupled models (the dynamics default).
pub const STUDY_N_MODES: usize = clusterflex_dynamics::DEFAULT_N_MODES;

/// Everything the study computed.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// How long the simulations ran, and why.
    pub duration: StudyDuration,
    /// Modes of the multi-beam model, rigid connections (Table 1, Fig. 4).
    pub modes_rigid: ModesRun,
    /// Modes of the multi-beam model, elastic connections.
    pub modes_elastic: ModesRun,
    /// Modes of the single-beam model.
    pub modes_single: ModesRun,
    /// Modes of the multi-beam model with the paper's chord kinematics, rigid connections.
    pub modes_chord: ModesRun,
    /// One simulation per entry of [`VARIANTS`], in that order.
    pub runs: Vec<SimulationRun>,
    /// Each structural excitation of [`study_excitations`] with one simulation per entry of [`VARIANTS`].
    pub excited: Vec<(StudyExcitation, Vec<SimulationRun>)>,
    /// Each variant's vibration band, from its poles, in [`VARIANTS`] order.
    pub bands: Vec<VibrationBand>,
    /// The metrics of every comparison.
    pub metrics: MetricsDocument,
    /// The attitude-loop margins of the full model (multi-beam, slosh), rigid and elastic connections.
    pub margins: Vec<Section>,
    /// The loads of every variant compared (docs/loads.md).
    pub loads: Section,
    /// The runs in the paper's formulation (chord kinematics, component modes), or why they could not be
    /// built (`study/paper_runs.rs`).
    pub paper: Result<PaperRuns, String>,
}

/// The vehicle the elastic variants use: every connection the file gives a `lateral_stiffness` is a spring
/// and damper; a connection without one stays a pin (the study runs what it can and says so).
pub fn elastic_variant_vehicle(vehicle: &Vehicle) -> Vehicle {
    let mut elastic = vehicle.clone();
    for c in &mut elastic.connections {
        if c.lateral_stiffness.is_some() {
            c.kind = ConnectionKind::Elastic;
        }
    }
    elastic
}

/// The vehicle and options of one variant: rigid variants pin every connection, elastic ones take
/// [`elastic_variant_vehicle`].
fn variant_setup(vehicle: &Vehicle, v: &Variant) -> (Vehicle, DynamicsOptions) {
    let (variant_vehicle, connection) = match v.connection {
        _ if v.core_only => (vehicle.core_only(), None),
        ConnectionKind::Rigid => (vehicle.clone(), Some(ConnectionKind::Rigid)),
        ConnectionKind::Elastic => (elastic_variant_vehicle(vehicle), None),
    };
    let options = DynamicsOptions {
        kind: v.kind,
        connection,
        slosh: v.slosh,
        n_modes: STUDY_N_MODES,
        ..DynamicsOptions::for_vehicle(vehicle)
    };
    (variant_vehicle, options)
}

/// Periods of the slowest slosh mode the study's record holds after the excitation ends: enough for a
/// slosh response to reach and pass its peak. On RV-1 (slowest mode 0.39 Hz: 12.9 s after the gust's end
/// at 1.5 s, so 15 s) every tank's largest slosh excursion within the record is at least 98 % of its
/// largest in a 60 s run (measured: five tanks peak before 2 s, the upper LH2 at 8.5 s, the booster LOX at
/// 13.5 s, the core LH2 at 18.4 s, 2 % above its peak by 10 s: the lightly damped slosh beats with the
/// control mode, so an envelope can still be growing at 15 s, and the findings say so); ten periods (28 s)
/// leave the findings as they are and make the dominant frequencies of the mixed vertex signals not
/// comparable.
pub const SLOSH_PERIODS_AFTER_EXCITATION: f64 = 5.0;

/// How long the study simulates, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyDuration {
    /// The simulated time, s: the longer of the file's scenario duration and the excitation's end plus
    /// [`SLOSH_PERIODS_AFTER_EXCITATION`] periods of the slowest slosh mode, rounded up to a whole second.
    pub duration: f64,
    /// The file's `scenario.duration`, s.
    pub file_duration: f64,
    /// When the gust and the gimbal pulse are over, s.
    pub excitation_end: f64,
    /// The lowest first-mode slosh frequency of the vehicle's tanks, Hz (`None` without tanks).
    pub slowest_slosh_hz: Option<f64>,
}

/// The study's duration for `vehicle` (see [`StudyDuration`]).
pub fn study_duration(vehicle: &Vehicle) -> Result<StudyDuration, JobError> {
    let scenario = scenario_of(vehicle, None)?;
    let gust_end = match &scenario.gust {
        Some(Gust::OneMinusCosine {
            start, duration, ..
        }) => start + duration,
        Some(Gust::Step { start, .. }) => *start,
        Some(Gust::Table(rows)) => rows.last().map_or(0.0, |r| r.0),
        None => 0.0,
    };
    let pulse_end = scenario.gimbal_pulse.map_or(0.0, |p| p.end());
    let excitation_end = gust_end.max(pulse_end);
    // A tank whose slosh model fails is reported by the simulations themselves.
    let slowest_slosh_hz = run_slosh(vehicle, None)
        .ok()
        .into_iter()
        .flatten()
        .filter_map(|t| {
            t.model
                .modes
                .first()
                .map(|m| m.angular_frequency / std::f64::consts::TAU)
        })
        .reduce(f64::min);
    let slosh_duration = slowest_slosh_hz.map_or(0.0, |f| {
        (excitation_end + SLOSH_PERIODS_AFTER_EXCITATION / f).ceil()
    });
    Ok(StudyDuration {
        duration: scenario.duration.max(slosh_duration).min(1.0e4),
        file_duration: scenario.duration,
        excitation_end,
        slowest_slosh_hz,
    })
}

fn duration_words(d: &StudyDuration) -> String {
    match d.slowest_slosh_hz {
        Some(f) => format!(
            "{} s: the longer of the file's {} s and the excitation's end ({} s) plus {} periods of the slowest slosh \
             mode ({f:.3} Hz), rounded up to a whole second",
            d.duration, d.file_duration, d.excitation_end, SLOSH_PERIODS_AFTER_EXCITATION
        ),
        None => format!("{} s, the file's scenario duration (the vehicle has no tanks)", d.duration),
    }
}

/// Run the study: the [`MODAL_ANALYSES`] and one simulation per entry of [`VARIANTS`], in parallel; `progress(done, total)` is called after
/// each finished task (from worker threads).
pub fn run_study(
    vehicle: &Vehicle,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<StudyRun, JobError> {
    crate::use_sequential_kernels();
    let duration = study_duration(vehicle)?;
    let excitations = study_excitations(&scenario_of(vehicle, None)?);
    // One simulation per variant, the modal analyses, two margin analyses.
    let total = VARIANTS.len() + MODAL_ANALYSES.len() + 2 + PAPER_FORMULATION_VARIANTS;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        progress(
            done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1,
            total,
        )
    };
    let modes = |kind, connection, kinematics| -> Result<ModesRun, JobError> {
        let v = variant("modes", "modes", kind, connection, false);
        let (variant_vehicle, options) = variant_setup(vehicle, &v);
        let run = run_modes(
            &variant_vehicle,
            ModesRequest {
                kind,
                connection: options.connection,
                kinematics,
                n_modes: 8,
            },
        )?;
        tick();
        Ok(run)
    };
    let simulations = || {
        VARIANTS
            .par_iter()
            .map(|v| {
                let (variant_vehicle, options) = variant_setup(vehicle, v);
                let request = SimulateRequest {
                    options,
                    solver: Solver::Linear,
                    duration: Some(duration.duration),
                };
                // One run serves the comparisons and the loads section; its model, the structural
                // excitations.
                let run = run_loads(&variant_vehicle, &request, &LoadStations::default())?;
                let excited = vibration::excited_runs(&run.run, &excitations)?;
                let band = simulated_band(&variant_vehicle, &request.options, &run.run.model)?;
                tick();
                Ok(((run, band), excited))
            })
            .collect::<Result<Vec<_>, JobError>>()
    };
    let modal_analyses = || {
        MODAL_ANALYSES
            .par_iter()
            .map(|&(kind, connection, kinematics)| modes(kind, connection, kinematics))
            .collect::<Result<Vec<_>, _>>()
    };
    let margin_analyses = || {
        ["multi_rigid_slosh", "multi_elastic_slosh"]
            .par_iter()
            .map(|key| {
                let v = VARIANTS
                    .iter()
                    .find(|v| v.key == *key)
                    .expect("a known variant");
                let (variant_vehicle, options) = variant_setup(vehicle, v);
                let mut section = margins_section(&variant_vehicle, &options)?;
                tick();
                section.heading = format!("Stability margins: {}", v.label);
                for block in &mut section.blocks {
                    if let Block::Figure { name, .. } = block {
                        *name = format!("{name}_{key}");
                    }
                }
                Ok(section)
            })
            .collect::<Result<Vec<_>, JobError>>()
    };
    // No barrier but the data's: the margins (the largest tasks, needed by no other) are pushed first, so
    // that an idle thread takes them at once, and run beside everything else; the loads section, the
    // metrics and the paper formulation's records start as soon as the simulations and modes they read
    // are done, while the margins may still run. A thread waiting at a join takes the next pending task
    // meanwhile. Errors are reported in the order simulations (with the bands), margins, modes: the outer
    // `Result` carries the simulations' error, the inner one the others'; what succeeds is the study
    // waiting for its margins.
    let (rest, margins) = rayon::join(
        || -> Result<Result<_, JobError>, JobError> {
            let paper =
                || paper_runs::paper_variant_runs(vehicle, duration.duration, &excitations, &tick);
            let (runs, (modes, paper)) =
                rayon::join(simulations, || rayon::join(modal_analyses, paper));
            let (load_runs, excited_by_variant): (Vec<_>, Vec<Vec<SimulationRun>>) =
                runs?.into_iter().unzip();
            let modes = match modes {
                Ok(modes) => modes,
                Err(e) => return Ok(Err(e)),
            };
            let ((runs, histories), bands): ((Vec<SimulationRun>, Vec<LoadHistory>), Vec<_>) =
                load_runs
                    .into_iter()
                    .map(|(r, band)| ((r.run, r.loads), band))
                    .unzip();
            let excited = by_excitation(&excitations, excited_by_variant);
            let [modes_rigid, modes_elastic, modes_single, modes_chord]: [ModesRun; 4] =
                modes.try_into().expect("four modal analyses");
            // The loads section beside the comparisons' metrics. The core-only model is another vehicle:
            // its loads are not the vehicle's.
            let (loads, (mut metrics, paper)) = rayon::join(
                || {
                    study_loads_section(
                        vehicle,
                        VARIANTS
                            .iter()
                            .zip(histories)
                            .filter(|(v, _)| !v.core_only)
                            .map(|(v, h)| (v.label, v.key, h)),
                    )
                },
                || {
                    rayon::join(
                        || metrics_document(vehicle, (&runs, &excited), &modes_rigid, &bands),
                        || {
                            paper.map_err(|e| e.to_string()).map(|p| {
                                let p = paper_runs::paper_runs(&excitations, &bands, p);
                                let records =
                                    paper_runs::paper_records(vehicle, &p, &runs, &excited);
                                (p, records)
                            })
                        },
                    )
                },
            );
            let paper = paper.map(|(p, records)| {
                metrics.paper_formulation = records;
                p
            });
            Ok(Ok(move |margins| StudyRun {
                duration,
                modes_rigid,
                modes_elastic,
                modes_single,
                modes_chord,
                runs,
                excited,
                bands,
                metrics,
                margins,
                loads,
                paper,
            }))
        },
        margin_analyses,
    );
    let rest = rest?;
    let margins = margins?;
    Ok(rest?(margins))
}

/// A variant's vibration band, from its closed-loop poles (open-loop without control).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VibrationBand {
    /// Cut-off, Hz: √(f_slow f_bending), f_bending the lowest bending pole's frequency and f_slow the
    /// highest of the other poles below it (rigid body, control, actuator, slosh); f_bending/2 without any.
    pub cutoff_hz: f64,
    /// Damping ratio of the lowest bending pole.
    pub first_bending_damping: f64,
}

/// Damping ratio below which a finding says that the vibration rings (its amplitude depends on the record):
/// 0.5 %, half the structural damping RV-1's file gives (1 %).
pub const LIGHT_DAMPING: f64 = 0.005;

/// A variant's vibration band from the poles of `model`, its simulated coupled model (what
/// `run_poles(vehicle, options)` would build again); with PD control the vehicle needs a gimballed engine
/// with thrust, as for `run_poles`.
fn simulated_band(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    model: &CoupledModel,
) -> Result<VibrationBand, JobError> {
    if options.control == ControlKind::Pd {
        check_gimbal(vehicle, options)?;
    }
    let (open_loop, closed_loop) = poles_of(model)?;
    Ok(VibrationBand::of_poles(&open_loop, closed_loop.as_deref()))
}

impl VibrationBand {
    /// The band from the closed-loop poles, or the open-loop ones when the loop is not closed.
    fn of_poles(
        open_loop: &[CharacterizedPole],
        closed_loop: Option<&[CharacterizedPole]>,
    ) -> VibrationBand {
        let poles = closed_loop.unwrap_or(open_loop);
        let bending = poles
            .iter()
            .filter(|p| matches!(p.character, PoleCharacter::Bending { .. }))
            .min_by(|a, b| a.pole.frequency_hz.total_cmp(&b.pole.frequency_hz));
        let Some(bending) = bending else {
            return VibrationBand {
                cutoff_hz: f64::NAN,
                first_bending_damping: f64::NAN,
            };
        };
        let f_bending = bending.pole.frequency_hz;
        let f_slow = poles
            .iter()
            .filter(|p| !matches!(p.character, PoleCharacter::Bending { .. }))
            .map(|p| p.pole.frequency_hz)
            .filter(|&f| f < f_bending)
            .fold(0.0, f64::max);
        VibrationBand {
            cutoff_hz: if f_slow > 0.0 {
                (f_slow * f_bending).sqrt()
            } else {
                f_bending / 2.0
            },
            first_bending_damping: bending.pole.damping_ratio,
        }
    }
}

/// Per excitation, its run of every variant (from one list of runs per variant, in excitation order).
fn by_excitation(
    excitations: &[StudyExcitation],
    by_variant: Vec<Vec<SimulationRun>>,
) -> Vec<(StudyExcitation, Vec<SimulationRun>)> {
    let mut per_excitation: Vec<Vec<SimulationRun>> =
        excitations.iter().map(|_| Vec::new()).collect();
    for runs in by_variant {
        for (k, run) in runs.into_iter().enumerate() {
            per_excitation[k].push(run);
        }
    }
    excitations.iter().copied().zip(per_excitation).collect()
}

fn band_of<'a>(bands: &'a [VibrationBand], key: &str) -> &'a VibrationBand {
    &bands[variant_index(key)]
}

fn variant_index(key: &str) -> usize {
    VARIANTS
        .iter()
        .position(|v| v.key == key)
        .expect("comparison names a known variant")
}

fn run_of<'a>(runs: &'a [SimulationRun], key: &str) -> &'a SimulationRun {
    &runs[variant_index(key)]
}

/// The channel names a comparison looks at, present in `response`: every body, tank or connection of the
/// vehicle that the variant's model has.
fn output_names(vehicle: &Vehicle, outputs: Outputs, response: &TimeResponse) -> Vec<String> {
    let names_of = |keep: &dyn Fn(&OutputKind) -> bool| {
        response
            .channels
            .iter()
            .filter(|c| keep(&c.kind))
            .map(|c| c.name.clone())
            .collect()
    };
    match outputs {
        Outputs::Vertex(bodies) => {
            let n_bodies = match bodies {
                Bodies::Core => 1,
                Bodies::All => vehicle.bodies.len(),
            };
            vehicle.bodies[..n_bodies]
                .iter()
                .filter_map(|b| {
                    let kind = OutputKind::Vertex {
                        body: b.name.clone(),
                    };
                    response.channels.iter().find(|c| c.kind == kind)
                })
                .map(|c| c.name.clone())
                .collect()
        }
        Outputs::Slosh => {
            names_of(&|kind| matches!(kind, OutputKind::Slosh(SloshSignal { mode: 1, .. })))
        }
        Outputs::Connections => names_of(&|kind| matches!(kind, OutputKind::Connection { .. })),
        Outputs::MostDeflectedConnection => {
            most_deflected_connection(response).into_iter().collect()
        }
    }
}

/// The connection channel with the largest peak absolute value; of connections equal within 1e-9 (the
/// mirror images of a symmetric vehicle), the first in vehicle order.
fn most_deflected_connection(response: &TimeResponse) -> Option<String> {
    let peaks: Vec<(&str, f64)> = response
        .channels
        .iter()
        .filter(|c| matches!(c.kind, OutputKind::Connection { .. }))
        .map(|c| {
            (
                c.name.as_str(),
                c.values.iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            )
        })
        .collect();
    let largest = peaks.iter().map(|p| p.1).fold(0.0, f64::max);
    peaks
        .iter()
        .find(|p| p.1 >= largest * (1.0 - 1e-9))
        .map(|p| p.0.to_string())
}

/// Why a comparison has no outputs on this vehicle, in words for the report.
fn no_outputs_reason(outputs: Outputs) -> &'static str {
    match outputs {
        Outputs::Vertex(_) => "the variant's model has no vertex output of these bodies",
        Outputs::Slosh => "the vehicle has no tanks, so there is no slosh to compare",
        Outputs::Connections | Outputs::MostDeflectedConnection => {
            "no connection of the vehicle has a lateral_stiffness, so every connection is a pin in every \
             variant and none deflects"
        }
    }
}

/// A channel of a run, or zeros where the variant has no such output (a rigid connection does not deflect).
fn channel_values<'a>(run: &'a SimulationRun, name: &str) -> (&'a str, Cow<'a, [f64]>) {
    match run.response.channel(name) {
        Some(c) => (&c.unit, Cow::Borrowed(&c.values)),
        None => ("m", Cow::Owned(vec![0.0; run.response.t.len()])),
    }
}

/// One comparison's record from `signals`, the runs of every variant (in [`VARIANTS`] order) with their
/// outputs' metrics, and the variants' vibration bands.
fn comparison_record(
    vehicle: &Vehicle,
    spec: &ComparisonSpec,
    signals: &RunSignals,
    bands: &[VibrationBand],
) -> ComparisonRecord {
    let (kb, kv) = (variant_index(spec.baseline), variant_index(spec.variant));
    let (base, var) = (&signals.runs()[kb], &signals.runs()[kv]);
    let label = |key: &str| {
        VARIANTS
            .iter()
            .find(|v| v.key == key)
            .map_or(key, |v| v.label)
            .to_string()
    };
    let outputs: Vec<OutputRecord> = output_names(vehicle, spec.outputs, &var.response)
        .iter()
        .filter_map(|name| {
            let base_channel = base.response.channel(name);
            let unit = channel_values(base, name).0;
            let mb = signals.metrics(kb, name)?;
            let mv = signals.metrics(kv, name)?;
            let mut record = output_record(name, unit, &compare(&mb, &mv));
            let baseline = base_channel.is_some().then_some(&mb);
            let record_length = var.response.t.last().copied().unwrap_or(0.0);
            record.finding = output_finding(unit, baseline, &mv, record_length);
            // Slosh displacements are not structural vibration: no vibration band for them.
            if spec.outputs != Outputs::Slosh {
                record.vibration = vibration::vibration_record(
                    (band_of(bands, spec.baseline), band_of(bands, spec.variant)),
                    &|cutoff| baseline.and_then(|_| signals.band(kb, name, cutoff)),
                    &|cutoff| signals.band(kv, name, cutoff),
                );
                if let Some(v) = &record.vibration {
                    record.finding += &vibration::vibration_words(unit, v);
                }
            }
            Some(record)
        })
        .collect();
    ComparisonRecord {
        figure: spec.figure.to_string(),
        name: spec.name.to_string(),
        baseline: label(spec.baseline),
        variant: label(spec.variant),
        outputs,
    }
}

/// The finding of one output (`unit` its SI unit): the change of the peak absolute value first, then the
/// detail of [`finding`]; `baseline` is `None` where the baseline has no such output (a connection that is a
/// pin). A run whose envelope is still growing when the record (`record_length`, s) ends is named: its
/// amplitude is of an unfinished response.
pub fn output_finding(
    unit: &str,
    baseline: Option<&SignalMetrics>,
    variant: &SignalMetrics,
    record_length: f64,
) -> String {
    let lead = match baseline {
        Some(b) => peak_first(b, variant, &finding(&compare(b, variant).change_percent)),
        None => format!(
            "peak absolute value {:.3e} {unit} ({:.3e} {unit} peak-to-peak); the baseline's connection is \
             rigid and does not deflect",
            peak_absolute(variant),
            variant.peak_to_peak
        ),
    };
    let growing = |m: Option<&SignalMetrics>| m.and_then(|m| m.envelope_growing) == Some(true);
    let (runs, whose) = match (growing(baseline), growing(Some(variant))) {
        (true, true) => ("baseline and variant are", "their amplitudes are"),
        (true, false) => ("the baseline is", "its amplitude is"),
        (false, true) => ("the variant is", "its amplitude is"),
        (false, false) => return lead,
    };
    format!(
        "{lead}; {runs} still growing when the {record_length} s record ends: {whose} of an unfinished \
         response (the record is too short)"
    )
}

/// The largest absolute value of a signal, in its unit.
fn peak_absolute(m: &SignalMetrics) -> f64 {
    m.max.abs().max(m.min.abs())
}

/// A finding led by the metric that matters for a load or a clearance, the change of the peak absolute
/// value, then the detail of `finding` (maximum, minimum, amplitude, frequency).
fn peak_first(baseline: &SignalMetrics, variant: &SignalMetrics, finding: &str) -> String {
    let (b, v) = (peak_absolute(baseline), peak_absolute(variant));
    if b == 0.0 || finding.starts_with("about the same") || finding.starts_with("not comparable") {
        return finding.to_string();
    }
    let change = 100.0 * (v - b) / b;
    let decimals = if change.abs() >= 9.95 { 0 } else { 1 };
    let sign = if change < 0.0 { "−" } else { "+" };
    format!(
        "peak absolute value {sign}{:.*} %; {finding}",
        decimals,
        change.abs()
    )
}

/// The metrics of every comparison under the file's scenario (`runs.0`) and under each structural
/// excitation (`runs.1`).
fn metrics_document(
    vehicle: &Vehicle,
    runs: (&[SimulationRun], &[(StudyExcitation, Vec<SimulationRun>)]),
    modes: &ModesRun,
    bands: &[VibrationBand],
) -> MetricsDocument {
    let comparisons = |runs: &[SimulationRun]| {
        let signals = RunSignals::new(runs.iter().collect());
        COMPARISONS
            .par_iter()
            .map(|c| comparison_record(vehicle, c, &signals, bands))
            .collect()
    };
    MetricsDocument {
        vehicle: vehicle.name.clone(),
        comparisons: comparisons(runs.0),
        excitations: runs
            .1
            .iter()
            .map(|(e, e_runs)| ExcitationRecord {
                name: e.name().to_string(),
                description: e.description(vehicle),
                comparisons: comparisons(e_runs),
            })
            .collect(),
        modes: modes
            .basis
            .modes
            .iter()
            .enumerate()
            .map(|(k, m)| ModeRecord {
                mode: k + 1,
                frequency_hz: m.frequency_hz,
                description: m.character.to_string(),
            })
            .collect(),
        paper_formulation: Vec::new(),
    }
}

/// The figure of one comparison: one panel per output, baseline solid and variant dashed (only the variant
/// where the baseline has no such output, e.g. a connection that is a pin in the baseline).
fn comparison_figure(
    vehicle: &Vehicle,
    spec: &ComparisonSpec,
    record: &ComparisonRecord,
    runs: &[SimulationRun],
) -> PanelFigure {
    let whole = |_: &SimulationRun, y: Vec<f64>| Some(y);
    PanelFigure {
        title: format!("{} {}: {}", vehicle.name, spec.figure, spec.name),
        n_columns: 2,
        panels: record
            .outputs
            .iter()
            .map(|o| comparison_panel(spec, o, runs, o.output.clone(), &whole))
            .collect(),
    }
}

/// What a panel plots of a run's samples of an output: the samples themselves, or a signal derived from
/// them (`None`: nothing to plot).
type PanelSignal = dyn Fn(&SimulationRun, Vec<f64>) -> Option<Vec<f64>>;

/// One output's panel of a comparison figure: the baseline's signal solid (where it has the output and
/// `signal` gives one) and the variant's dashed, each run's samples of the output passed through `signal`
/// (the whole record, or its vibration band).
fn comparison_panel(
    spec: &ComparisonSpec,
    output: &OutputRecord,
    runs: &[SimulationRun],
    title: String,
    signal: &PanelSignal,
) -> Figure {
    let (base, var) = (run_of(runs, spec.baseline), run_of(runs, spec.variant));
    let series = |run: &SimulationRun, key: &str, style| {
        let y = signal(run, channel_values(run, &output.output).1.into_owned())?;
        Some(Series {
            label: label_of(key).to_string(),
            x: run.response.t.clone(),
            y,
            style,
        })
    };
    let baseline = base
        .response
        .channel(&output.output)
        .and_then(|_| series(base, spec.baseline, Style::Solid));
    Figure {
        title,
        x_label: "time (s)".to_string(),
        y_label: format!("displacement ({})", output.unit),
        series: baseline
            .into_iter()
            .chain(series(var, spec.variant, Style::Dashed))
            .collect(),
        ..Default::default()
    }
}

fn label_of(key: &str) -> &'static str {
    VARIANTS
        .iter()
        .find(|v| v.key == key)
        .map_or("?", |v| v.label)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |v| format!("{v:+.1} %"))
}

fn num(x: f64) -> String {
    format!("{x:.4e}")
}

fn freq(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |f| format!("{f:.3}"))
}

fn modes_section(vehicle: &Vehicle, study: &StudyRun) -> Section {
    let header = [
        "mode",
        "multi, rigid Hz",
        "character",
        "multi, elastic Hz",
        "character",
        "single-beam (boosters on the core line) Hz",
        "multi, rigid, chord kinematics (the paper's) Hz",
        "character",
    ];
    let rows = (0..study.modes_rigid.basis.modes.len())
        .map(|k| {
            let r = &study.modes_rigid.basis.modes[k];
            let e = study.modes_elastic.basis.modes.get(k);
            let s = study.modes_single.basis.modes.get(k);
            let c = study.modes_chord.basis.modes.get(k);
            vec![
                (k + 1).to_string(),
                format!("{:.3}", r.frequency_hz),
                r.character.to_string(),
                e.map_or("–".into(), |m| format!("{:.3}", m.frequency_hz)),
                e.map_or("–".into(), |m| m.character.to_string()),
                s.map_or("–".into(), |m| format!("{:.3}", m.frequency_hz)),
                c.map_or("–".into(), |m| format!("{:.3}", m.frequency_hz)),
                c.map_or("–".into(), |m| m.character.to_string()),
            ]
        })
        .collect();
    let figure = |run: &ModesRun, name: &str, caption: &str| Block::Figure {
        name: name.to_string(),
        svg: panel_figure_svg(&mode_shapes_figure(vehicle, run, 4)),
        caption: caption.to_string(),
    };
    Section {
        heading: "Table 1 and Fig. 4: free–free modes".to_string(),
        blocks: vec![
            Block::Paragraph(format!(
                "Elastic free–free modes with the liquid frozen ({} DOFs multi-beam). A mode is \"booster-local\" when the \
                 boosters hold more of its kinetic energy than the core. The multi-beam columns pin the boosters (slopes \
                 free); the last two use the paper's kinematics (its eq. 20: each booster's slope at its forward- and \
                 aft-most connections is the chord's; docs/structure.md). The paper's Table 1 (its own vehicle) lists \
                 3.268, 4.147, 6.518 and 7.231 Hz.",
                study.modes_rigid.model.n_dof
            )),
            Block::Table {
                header: header.iter().map(|h| h.to_string()).collect(),
                rows,
            },
            figure(&study.modes_rigid, "fig4_mode_shapes_rigid", "Fig. 4: first four mode shapes, rigid connections, normalized to the largest displacement."),
            figure(&study.modes_elastic, "fig4_mode_shapes_elastic", "First four mode shapes, elastic connections."),
        ],
    }
}

fn comparison_section(
    vehicle: &Vehicle,
    spec: &ComparisonSpec,
    record: &ComparisonRecord,
    runs: &[SimulationRun],
) -> Section {
    let header = [
        "output",
        "unit",
        "baseline max",
        "variant max",
        "baseline min",
        "variant min",
        "peak-to-peak change",
        "baseline frequency (Hz)",
        "variant frequency (Hz)",
        "finding",
    ];
    let rows = record
        .outputs
        .iter()
        .map(|o| {
            vec![
                o.output.clone(),
                o.unit.clone(),
                num(o.baseline.max),
                num(o.variant.max),
                num(o.baseline.min),
                num(o.variant.min),
                pct(o.change_percent.peak_to_peak),
                freq(o.baseline.dominant_frequency_hz),
                freq(o.variant.dominant_frequency_hz),
                o.finding.clone(),
            ]
        })
        .collect();
    let heading = match (spec.outputs, record.outputs.first()) {
        (Outputs::MostDeflectedConnection, Some(o)) => {
            format!("{}: {} ({})", spec.figure, spec.name, o.output)
        }
        _ => format!("{}: {}", spec.figure, spec.name),
    };
    let intro = Block::Paragraph(format!(
        "Baseline: {}. Variant: {}. The paper: {}.",
        record.baseline, record.variant, spec.paper
    ));
    if record.outputs.is_empty() {
        return Section {
            heading,
            blocks: vec![
                intro,
                Block::Paragraph(format!(
                    "This comparison cannot be made on {}: {}.",
                    vehicle.name,
                    no_outputs_reason(spec.outputs)
                )),
            ],
        };
    }
    Section {
        heading,
        blocks: vec![
            intro,
            Block::Table {
                header: header.iter().map(|h| h.to_string()).collect(),
                rows,
            },
            Block::Figure {
                name: spec.figure.to_string(),
                svg: panel_figure_svg(&comparison_figure(vehicle, spec, record, runs)),
                caption: format!("{}: baseline solid, variant dashed.", spec.name),
            },
        ],
    }
}

fn gust_words(gust: &Gust) -> String {
    match gust {
        Gust::OneMinusCosine {
            peak_velocity,
            start,
            duration,
        } => {
            format!("a 1-cosine lateral gust of {peak_velocity} m/s peak from {start} s lasting {duration} s")
        }
        Gust::Step {
            peak_velocity,
            start,
        } => format!("a step lateral gust of {peak_velocity} m/s at {start} s"),
        Gust::Table(rows) => format!("a tabulated lateral gust of {} points", rows.len()),
    }
}

/// Where a study came from, recorded in its report: the CLI fills it (only the CLI reads files).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Provenance {
    /// The vehicle file as given on the command line.
    pub file_name: String,
    /// SHA-256 of the file's bytes, 64 lower-case hex digits.
    pub sha256: String,
    /// Program name and version, e.g. `clusterflex 0.1.0`.
    pub program: String,
    /// The command line, arguments separated by blanks.
    pub command_line: String,
}

fn provenance_table(provenance: &Provenance) -> Block {
    let row = |what: &str, value: &str| vec![what.to_string(), value.to_string()];
    Block::Table {
        header: vec!["input".to_string(), "value".to_string()],
        rows: vec![
            row("vehicle file", &provenance.file_name),
            row("SHA-256 of the file", &provenance.sha256),
            row("program", &provenance.program),
            row("command line", &provenance.command_line),
        ],
    }
}

/// Which connection model each variant used, and why, in words.
fn connection_models_words(vehicle: &Vehicle) -> String {
    let names = |elastic: bool| {
        let names: Vec<&str> = vehicle
            .connections
            .iter()
            .filter(|c| c.lateral_stiffness.is_some() == elastic)
            .map(|c| c.name.as_str())
            .collect();
        names.join(", ")
    };
    let (springs, pins) = (names(true), names(false));
    let mut words = "Connections: in the rigid variants every connection is a pin (shared lateral displacement). "
        .to_string();
    words += &match (springs.is_empty(), pins.is_empty()) {
        (false, true) => format!(
            "In the elastic variants every connection ({springs}) is a lateral spring and damper with the \
             lateral_stiffness and lateral_damping of the file."
        ),
        (false, false) => format!(
            "In the elastic variants {springs} are lateral springs and dampers with the lateral_stiffness and \
             lateral_damping of the file; {pins} stay pins, because the file gives them no lateral_stiffness."
        ),
        (true, _) => "No connection has a lateral_stiffness in the file, so the elastic variants are the rigid \
             ones and the rigid-vs-elastic comparisons show no change."
            .to_string(),
    };
    words
}

/// The report document.
pub fn study_report(vehicle: &Vehicle, study: &StudyRun, provenance: &Provenance) -> Report {
    let scenario = &study.runs[0].scenario;
    let intro = Section {
        heading: "The study".to_string(),
        blocks: vec![Block::Paragraph(format!(
            "Every comparison of Xu et al. (2020) on {}: {} model variants (the paper's core-only single-beam model; \
             single-beam with the boosters' mass, aerodynamics and thrust on the core line, or multi-beam; rigid or \
             elastic connections; slosh off or on), each the linear model of the time slice with {} elastic modes and PD attitude \
             control, integrated exactly over {} at a {} s step under the file's scenario ({}). Metrics: maximum, \
             minimum, peak-to-peak and dominant frequency of each output, and their per-cent changes from the baseline \
             (docs/report.md). Vertex displacement is the elastic lateral displacement of a body's nose relative to the \
             rigid-body motion.",
            vehicle.name,
            VARIANTS.len(),
            STUDY_N_MODES,
            duration_words(&study.duration),
            scenario.output_step,
            scenario.gust.as_ref().map_or("no gust".to_string(), gust_words)
        )), Block::Paragraph(connection_models_words(vehicle)), provenance_table(provenance)],
    };
    let mut sections = vec![intro, modes_section(vehicle, study)];
    sections.push(paper::paper_formulation_section(vehicle, study));
    for (spec, record) in COMPARISONS.iter().zip(&study.metrics.comparisons) {
        sections.push(comparison_section(vehicle, spec, record, &study.runs));
    }
    for (record, (_, runs)) in study.metrics.excitations.iter().zip(&study.excited) {
        sections.push(vibration::excitation_section(vehicle, record, runs));
    }
    sections.push(paper_runs::paper_comparisons_section(vehicle, study));
    sections.extend(study.margins.iter().cloned());
    sections.push(study.loads.clone());
    Report {
        title: format!("clusterflex study: {}", vehicle.name),
        sections,
    }
}

/// Every file of the study's output directory.
pub fn study_files(
    vehicle: &Vehicle,
    study: &StudyRun,
    provenance: &Provenance,
) -> Vec<(String, Vec<u8>)> {
    let report = study_report(vehicle, study, provenance);
    let mut files = vec![
        ("report.html".to_string(), report_html(&report).into_bytes()),
        (
            "report.md".to_string(),
            report_markdown(&report).into_bytes(),
        ),
        (
            "metrics.json".to_string(),
            serde_json::to_string_pretty(&study.metrics)
                .unwrap_or_default()
                .into_bytes(),
        ),
    ];
    files.extend(figure_files(&report));
    let data: Vec<(String, Vec<u8>)> = VARIANTS
        .par_iter()
        .zip(&study.runs)
        .map(|(v, run)| {
            (
                format!("data/{}.csv", v.key),
                simulation_csv(&run.response).into_bytes(),
            )
        })
        .collect();
    files.extend(data);
    files.extend(vibration::excitation_data(&study.excited));
    files.extend(paper_runs::paper_data_files(study));
    files.push((
        "data/modes.csv".to_string(),
        crate::modes::modes_csv(vehicle, &study.modes_rigid).into_bytes(),
    ));
    files
}

/// One line per comparison output: figure, output, finding.
pub fn run_summary(study: &StudyRun) -> String {
    let mut out = String::new();
    for c in &study.metrics.comparisons {
        for o in &c.outputs {
            out += &format!("{:<6} {:<40} {}\n", c.figure, o.output, o.finding);
        }
    }
    out
}
