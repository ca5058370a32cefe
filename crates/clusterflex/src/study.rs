//! The `study` job: every comparison of Xu et al. (2020) on one vehicle — Table 1 and Figs. 4–12 — as
//! independent runs in parallel, with metrics, figures and a report.
//!
//! Each figure compares two model variants (a baseline and a variant) on some outputs. The variants differ in
//! the structural idealization (single- or multi-beam), the connections (rigid or elastic) and slosh (off:
//! liquid frozen; on: slosh masses). The excitation is the file's scenario. The linear model of the time
//! slice is integrated exactly, so the comparisons carry no integration error.

use crate::frequency::margins_section;
use crate::modes::{mode_shapes_figure, run_modes, ModesRequest, ModesRun};
use crate::simulate::{
    run_simulation, simulation_csv, JobError, SimulateRequest, SimulationRun, Solver,
};
use clusterflex_dynamics::{BeamModelKind, ConnectionKind, DynamicsOptions, TimeResponse};
use clusterflex_model::{Gust, Vehicle};
use clusterflex_report::document::{
    figure_files, report_html, report_markdown, Block, Report, Section,
};
use clusterflex_report::figure::{figure_svg, panel_figure_svg, Figure, Series, Style};
use clusterflex_report::metrics::{compare, signal_metrics};
use clusterflex_report::schema::{
    output_record, ComparisonRecord, MetricsDocument, ModeRecord, OutputRecord,
};
use rayon::prelude::*;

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
}

/// The six variants the paper's figures need.
pub const VARIANTS: [Variant; 6] = [
    variant(
        "single_rigid",
        "single-beam, rigid, no slosh",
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
        "single-beam, rigid, slosh",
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
    }
}

/// Which outputs a comparison looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outputs {
    /// `vertex_<body>` of the named bodies ("booster" matches every booster).
    Vertex(&'static [&'static str]),
    /// The first slosh mode of every tank.
    Slosh,
    /// Every connection deflection.
    Connections,
    /// One connection's deflection.
    Connection(&'static str),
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

/// The paper's Figs. 5–12 as comparisons.
pub const COMPARISONS: [ComparisonSpec; 9] = [
    ComparisonSpec {
        figure: "fig5",
        name: "core vertex displacement, single-beam vs multi-beam",
        baseline: "single_rigid",
        variant: "multi_rigid",
        outputs: Outputs::Vertex(&["core"]),
        paper: "multi-beam displacement about 20 % larger than the traditional model",
    },
    ComparisonSpec {
        figure: "fig6a",
        name: "slosh displacement, single-beam vs multi-beam",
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
        outputs: Outputs::Vertex(&["core"]),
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
        name: "core and booster1 vertex displacement, rigid vs elastic connections",
        baseline: "multi_rigid",
        variant: "multi_elastic",
        outputs: Outputs::Vertex(&["core", "booster1"]),
        paper: "core amplitude about +15 %, frequency a little lower; booster1 displacement greatly increased",
    },
    ComparisonSpec {
        figure: "fig9",
        name: "connection B1 deflection without vs with slosh",
        baseline: "multi_elastic",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Connection("B1"),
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
        name: "core and booster1 vertex displacement with slosh, rigid vs elastic connections",
        baseline: "multi_rigid_slosh",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Vertex(&["core", "booster1"]),
        paper: "core vertex changes little; booster1 amplitude greatly increased",
    },
    ComparisonSpec {
        figure: "fig12",
        name: "core and booster vertex displacement, rigid without slosh vs elastic with slosh",
        baseline: "multi_rigid",
        variant: "multi_elastic_slosh",
        outputs: Outputs::Vertex(&["core", "booster"]),
        paper: "core maximum +10 %, minimum −30 %; the boosters change much more than the core",
    },
];

/// Number of elastic modes of the study's coupled models (the dynamics default).
pub const STUDY_N_MODES: usize = clusterflex_dynamics::DEFAULT_N_MODES;

/// Everything the study computed.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// Modes of the multi-beam model, rigid connections (Table 1, Fig. 4).
    pub modes_rigid: ModesRun,
    /// Modes of the multi-beam model, elastic connections.
    pub modes_elastic: ModesRun,
    /// Modes of the single-beam model.
    pub modes_single: ModesRun,
    /// One simulation per entry of [`VARIANTS`], in that order.
    pub runs: Vec<SimulationRun>,
    /// The metrics of every comparison.
    pub metrics: MetricsDocument,
    /// The attitude-loop margins of the full model (multi-beam, slosh), rigid and elastic connections.
    pub margins: Vec<Section>,
}

fn options_of(vehicle: &Vehicle, v: &Variant) -> DynamicsOptions {
    DynamicsOptions {
        kind: v.kind,
        connection: Some(v.connection),
        slosh: v.slosh,
        n_modes: STUDY_N_MODES,
        ..DynamicsOptions::for_vehicle(vehicle)
    }
}

/// Run the study: 3 modal analyses and 6 simulations, in parallel; `progress(done, total)` is called after
/// each finished task (from worker threads).
pub fn run_study(
    vehicle: &Vehicle,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<StudyRun, JobError> {
    crate::use_sequential_kernels();
    // Six simulations, three modal analyses, two margin analyses.
    let total = VARIANTS.len() + 3 + 2;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        progress(
            done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1,
            total,
        )
    };
    let modes = |kind, connection| -> Result<ModesRun, JobError> {
        let run = run_modes(
            vehicle,
            ModesRequest {
                kind,
                connection: Some(connection),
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
                let request = SimulateRequest {
                    options: options_of(vehicle, v),
                    solver: Solver::Linear,
                    duration: None,
                };
                let run = run_simulation(vehicle, &request);
                tick();
                run
            })
            .collect::<Result<Vec<_>, _>>()
    };
    let modal_analyses = || {
        [
            (BeamModelKind::Multi, ConnectionKind::Rigid),
            (BeamModelKind::Multi, ConnectionKind::Elastic),
            (BeamModelKind::Single, ConnectionKind::Rigid),
        ]
        .par_iter()
        .map(|&(kind, connection)| modes(kind, connection))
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
                let mut section = margins_section(vehicle, &options_of(vehicle, v))?;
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
    // Every task at once: the pool takes the next of the eleven whenever a thread is free.
    let ((runs, modes), margins) =
        rayon::join(|| rayon::join(simulations, modal_analyses), margin_analyses);
    let (runs, margins) = (runs?, margins?);
    let [modes_rigid, modes_elastic, modes_single]: [ModesRun; 3] =
        modes?.try_into().expect("three modal analyses");
    let metrics = metrics_document(vehicle, &runs, &modes_rigid);
    Ok(StudyRun {
        modes_rigid,
        modes_elastic,
        modes_single,
        runs,
        metrics,
        margins,
    })
}

fn run_of<'a>(runs: &'a [SimulationRun], key: &str) -> &'a SimulationRun {
    let idx = VARIANTS
        .iter()
        .position(|v| v.key == key)
        .expect("comparison names a known variant");
    &runs[idx]
}

/// The channel names a comparison looks at, present in `response`.
fn output_names(outputs: Outputs, response: &TimeResponse) -> Vec<String> {
    let names = response.channels.iter().map(|c| c.name.as_str());
    match outputs {
        Outputs::Vertex(bodies) => names
            .filter(|n| {
                n.strip_prefix("vertex_").is_some_and(|b| {
                    bodies
                        .iter()
                        .any(|want| b == *want || (*want == "booster" && b.starts_with("booster")))
                })
            })
            .map(String::from)
            .collect(),
        Outputs::Slosh => names
            .filter(|n| n.starts_with("slosh_") && n.ends_with("_1"))
            .map(String::from)
            .collect(),
        Outputs::Connections => names
            .filter(|n| n.starts_with("connection_"))
            .map(String::from)
            .collect(),
        Outputs::Connection(c) => names
            .filter(|n| *n == format!("connection_{c}"))
            .map(String::from)
            .collect(),
    }
}

/// A channel of a run, or zeros where the variant has no such output (a rigid connection does not deflect).
fn channel_values(run: &SimulationRun, name: &str) -> (String, Vec<f64>) {
    match run.response.channel(name) {
        Some(c) => (c.unit.clone(), c.values.clone()),
        None => ("m".to_string(), vec![0.0; run.response.t.len()]),
    }
}

fn comparison_record(spec: &ComparisonSpec, runs: &[SimulationRun]) -> ComparisonRecord {
    let (base, var) = (run_of(runs, spec.baseline), run_of(runs, spec.variant));
    let label = |key: &str| {
        VARIANTS
            .iter()
            .find(|v| v.key == key)
            .map_or(key, |v| v.label)
            .to_string()
    };
    let outputs: Vec<OutputRecord> = output_names(spec.outputs, &var.response)
        .iter()
        .filter_map(|name| {
            let (unit, yb) = channel_values(base, name);
            let (_, yv) = channel_values(var, name);
            let mb = signal_metrics(&base.response.t, &yb).ok()?;
            let mv = signal_metrics(&var.response.t, &yv).ok()?;
            let mut record = output_record(name, &unit, &compare(&mb, &mv));
            if base.response.channel(name).is_none() {
                record.finding = format!(
                    "{:.3e} {unit} peak-to-peak; the baseline's connection is rigid and does not deflect",
                    mv.peak_to_peak
                );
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

fn metrics_document(
    vehicle: &Vehicle,
    runs: &[SimulationRun],
    modes: &ModesRun,
) -> MetricsDocument {
    MetricsDocument {
        vehicle: vehicle.name.clone(),
        comparisons: COMPARISONS
            .par_iter()
            .map(|c| comparison_record(c, runs))
            .collect(),
        modes: modes
            .basis
            .modes
            .iter()
            .enumerate()
            .map(|(k, m)| ModeRecord {
                mode: k + 1,
                frequency_hz: m.frequency_hz,
                description: m.character.clone(),
            })
            .collect(),
    }
}

/// The figure of one comparison: baseline solid, variant dashed, for each output.
fn comparison_figure(vehicle: &Vehicle, spec: &ComparisonSpec, runs: &[SimulationRun]) -> Figure {
    let (base, var) = (run_of(runs, spec.baseline), run_of(runs, spec.variant));
    let names = output_names(spec.outputs, &var.response);
    let mut series = Vec::new();
    for name in &names {
        // A connection's deflection is identically zero in the rigid baseline: plot only the variant.
        if !matches!(spec.outputs, Outputs::Connections) {
            series.push(Series {
                label: format!("{name}: {}", label_of(spec.baseline)),
                x: base.response.t.clone(),
                y: channel_values(base, name).1,
                style: Style::Solid,
            });
        }
        series.push(Series {
            label: format!("{name}: {}", label_of(spec.variant)),
            x: var.response.t.clone(),
            y: channel_values(var, name).1,
            style: Style::Dashed,
        });
    }
    let unit = names
        .first()
        .map_or("m".to_string(), |n| channel_values(var, n).0);
    Figure {
        title: format!("{} {}: {}", vehicle.name, spec.figure, spec.name),
        x_label: "time (s)".to_string(),
        y_label: format!("displacement ({unit})"),
        series,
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
        "single-beam Hz",
    ];
    let rows = (0..study.modes_rigid.basis.modes.len())
        .map(|k| {
            let r = &study.modes_rigid.basis.modes[k];
            let e = study.modes_elastic.basis.modes.get(k);
            let s = study.modes_single.basis.modes.get(k);
            vec![
                (k + 1).to_string(),
                format!("{:.3}", r.frequency_hz),
                r.character.clone(),
                e.map_or("–".into(), |m| format!("{:.3}", m.frequency_hz)),
                e.map_or("–".into(), |m| m.character.clone()),
                s.map_or("–".into(), |m| format!("{:.3}", m.frequency_hz)),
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
                 boosters hold more of its kinetic energy than the core. The paper's Table 1 (its own vehicle) lists \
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
        "baseline max",
        "variant max",
        "baseline min",
        "variant min",
        "peak-to-peak change",
        "baseline Hz",
        "variant Hz",
        "finding",
    ];
    let rows = record
        .outputs
        .iter()
        .map(|o| {
            vec![
                o.output.clone(),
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
    Section {
        heading: format!("{}: {}", spec.figure, spec.name),
        blocks: vec![
            Block::Paragraph(format!(
                "Baseline: {}. Variant: {}. The paper: {}.",
                record.baseline, record.variant, spec.paper
            )),
            Block::Table {
                header: header.iter().map(|h| h.to_string()).collect(),
                rows,
            },
            Block::Figure {
                name: spec.figure.to_string(),
                svg: figure_svg(&comparison_figure(vehicle, spec, runs)),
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

/// The report document.
pub fn study_report(vehicle: &Vehicle, study: &StudyRun) -> Report {
    let scenario = &study.runs[0].scenario;
    let intro = Section {
        heading: "The study".to_string(),
        blocks: vec![Block::Paragraph(format!(
            "Every comparison of Xu et al. (2020) on {}: six model variants (single- or multi-beam, rigid or elastic \
             connections, slosh off or on), each the linear model of the time slice with {} elastic modes and PD attitude \
             control, integrated exactly over {} s at a {} s step under the file's scenario ({}). Metrics: maximum, \
             minimum, peak-to-peak and dominant frequency of each output, and their per-cent changes from the baseline \
             (docs/report.md). Vertex displacement is the elastic lateral displacement of a body's nose relative to the \
             rigid-body motion.",
            vehicle.name,
            STUDY_N_MODES,
            scenario.duration,
            scenario.output_step,
            scenario.gust.as_ref().map_or("no gust".to_string(), gust_words)
        ))],
    };
    let mut sections = vec![intro, modes_section(vehicle, study)];
    for (spec, record) in COMPARISONS.iter().zip(&study.metrics.comparisons) {
        sections.push(comparison_section(vehicle, spec, record, &study.runs));
    }
    sections.extend(study.margins.iter().cloned());
    Report {
        title: format!("clusterflex study: {}", vehicle.name),
        sections,
    }
}

/// Every file of the study's output directory.
pub fn study_files(vehicle: &Vehicle, study: &StudyRun) -> Vec<(String, Vec<u8>)> {
    let report = study_report(vehicle, study);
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
