//! The study's comparisons (the paper's Figs. 5–12) in the paper's own formulation (Xu et al. 2020,
//! eqs. 1–21, 27–31): every multi-beam variant rebuilt with the chord kinematics on every booster
//! (eq. 20) and the component-mode basis (N core modes, M per booster; docs/structure.md, "Component
//! modes"), through the same coupled dynamics as clusterflex's own formulation (finite-element modes,
//! pinned boosters), under the file's scenario and each structural excitation. A single-beam model has
//! no booster kinematics and is its own core component, so its model is the same in both formulations
//! and its runs are shared.

use super::vibration::{excited_runs, StudyExcitation};
use super::{
    comparison_record, gust_words, variant_setup, RunSignals, StudyRun, Variant, VibrationBand,
    COMPARISONS, VARIANTS,
};
use crate::frequency::poles_of;
use crate::simulate::{
    run_simulation, simulation_csv, JobError, SimulateRequest, SimulationRun, Solver,
};
use clusterflex_dynamics::{BeamModelKind, DynamicsOptions};
use clusterflex_model::{BoosterKinematics, ComponentModeCounts, Formulation, Vehicle};
use clusterflex_report::document::{Block, Section};
use clusterflex_report::schema::{ComparisonRecord, ExcitationRecord, OutputRecord};
use rayon::prelude::*;

/// The component-mode counts of the paper-formulation runs: the formulation's defaults, N = 64, M = 32
/// (RV-1's closed-loop poles within 1e-5 of the finite-element chord model's, tests/formulation.rs).
pub const PAPER_COUNTS: ComponentModeCounts = ComponentModeCounts::DEFAULT;

/// How many of [`VARIANTS`] the paper's formulation rebuilds (the multi-beam ones).
pub const PAPER_FORMULATION_VARIANTS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < VARIANTS.len() {
        if matches!(VARIANTS[i].kind, BeamModelKind::Multi) {
            n += 1;
        }
        i += 1;
    }
    n
};

/// The words appended to a multi-beam variant's label in the paper's formulation.
const PAPER_LABEL: &str = "; the paper's formulation (chord kinematics, component modes)";

/// The study's runs in the paper's formulation: the multi-beam variants' own, in [`VARIANTS`] order of
/// the multi-beam ones; the single-beam variants' are clusterflex's ([`StudyRun::runs`],
/// [`StudyRun::excited`]), shared, not copied.
#[derive(Debug, Clone)]
pub struct PaperRuns {
    /// One run per multi-beam variant under the file's scenario.
    pub runs: Vec<SimulationRun>,
    /// Each structural excitation with one run per multi-beam variant.
    pub excited: Vec<(StudyExcitation, Vec<SimulationRun>)>,
    /// Each variant's vibration band, from its poles, in [`VARIANTS`] order (all of them).
    pub bands: Vec<VibrationBand>,
}

/// One multi-beam variant's runs in the paper's formulation: under the scenario, under each excitation,
/// and its vibration band.
pub(super) type PaperVariantRuns = (SimulationRun, Vec<SimulationRun>, VibrationBand);

/// The paper's formulation of variant `v`: its vehicle and options with every booster on the chord and
/// the component-mode basis.
fn paper_setup(vehicle: &Vehicle, v: &Variant) -> (Vehicle, DynamicsOptions) {
    let (mut variant_vehicle, mut options) = variant_setup(vehicle, v);
    variant_vehicle.formulation = Formulation::ComponentModes(PAPER_COUNTS);
    options.kinematics = Some(BoosterKinematics::Chord);
    (variant_vehicle, options)
}

/// Paper eqs. (1)–(21), (27)–(31): every multi-beam variant of [`VARIANTS`] in the paper's formulation,
/// simulated over `duration` s under the scenario and each of `excitations` (in [`VARIANTS`] order of
/// the multi-beam ones); `tick` after each variant.
pub(super) fn paper_variant_runs(
    vehicle: &Vehicle,
    duration: f64,
    excitations: &[StudyExcitation],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<PaperVariantRuns>, JobError> {
    VARIANTS
        .par_iter()
        .filter(|v| v.kind == BeamModelKind::Multi)
        .map(|v| {
            let (variant_vehicle, options) = paper_setup(vehicle, v);
            let request = SimulateRequest {
                options,
                solver: Solver::Linear,
                duration: Some(duration),
            };
            let run = run_simulation(&variant_vehicle, &request)?;
            // The band from the simulated model's own poles (no second model build).
            let (open_loop, closed_loop) = poles_of(&run.model)?;
            let band = VibrationBand::of_poles(&open_loop, closed_loop.as_deref());
            let excited = excited_runs(&run, excitations)?;
            tick();
            Ok((run, excited, band))
        })
        .collect()
}

/// The paper-formulation runs of `paper` (as [`paper_variant_runs`] returns them), with every variant's
/// band: the multi-beam ones from `paper`, the single-beam ones clusterflex's (`bands`).
pub(super) fn paper_runs(
    excitations: &[StudyExcitation],
    bands: &[VibrationBand],
    paper: Vec<PaperVariantRuns>,
) -> PaperRuns {
    let mut out = PaperRuns {
        runs: Vec::new(),
        excited: excitations.iter().map(|e| (*e, Vec::new())).collect(),
        bands: bands.to_vec(),
    };
    let multi = VARIANTS
        .iter()
        .enumerate()
        .filter(|(_, v)| v.kind == BeamModelKind::Multi);
    for ((k, _), (run, runs_excited, band)) in multi.zip(paper) {
        out.runs.push(run);
        for ((_, list), r) in out.excited.iter_mut().zip(runs_excited) {
            list.push(r);
        }
        out.bands[k] = band;
    }
    out
}

/// One run per variant in [`VARIANTS`] order in the paper's formulation: the multi-beam ones from
/// `paper` (one per multi-beam variant), the single-beam ones from `ours` (one per variant).
fn in_variant_order<'a>(
    ours: &'a [SimulationRun],
    paper: &'a [SimulationRun],
) -> Vec<&'a SimulationRun> {
    let mut paper = paper.iter();
    VARIANTS
        .iter()
        .zip(ours)
        .map(|(v, run)| match v.kind {
            BeamModelKind::Multi => paper.next().expect("one paper run per multi-beam variant"),
            BeamModelKind::Single => run,
        })
        .collect()
}

/// `metrics.json`'s `paper_formulation`: every comparison in the paper's formulation, under the file's
/// scenario (named `scenario`) and then each structural excitation; `runs` and `excited` are
/// clusterflex's runs ([`StudyRun::runs`], [`StudyRun::excited`]), whose single-beam ones the paper's
/// formulation shares.
pub(super) fn paper_records(
    vehicle: &Vehicle,
    paper: &PaperRuns,
    runs: &[SimulationRun],
    excited: &[(StudyExcitation, Vec<SimulationRun>)],
) -> Vec<ExcitationRecord> {
    let comparisons = |ours: &[SimulationRun], theirs: &[SimulationRun]| -> Vec<ComparisonRecord> {
        let signals = RunSignals::new(in_variant_order(ours, theirs));
        COMPARISONS
            .par_iter()
            .map(|c| {
                let mut record = comparison_record(vehicle, c, &signals, &paper.bands);
                for (label, key) in [
                    (&mut record.baseline, c.baseline),
                    (&mut record.variant, c.variant),
                ] {
                    if is_multi(key) {
                        *label += PAPER_LABEL;
                    }
                }
                record
            })
            .collect()
    };
    let scenario = &paper.runs[0].scenario;
    let mut records = vec![ExcitationRecord {
        name: "scenario".to_string(),
        description: format!(
            "the file's scenario: {}",
            scenario
                .gust
                .as_ref()
                .map_or("no gust".to_string(), gust_words)
        ),
        comparisons: comparisons(runs, &paper.runs),
    }];
    records.extend(
        paper
            .excited
            .iter()
            .zip(excited)
            .map(|((e, theirs), (_, ours))| ExcitationRecord {
                name: e.name().to_string(),
                description: e.description(vehicle),
                comparisons: comparisons(ours, theirs),
            }),
    );
    records
}

fn is_multi(key: &str) -> bool {
    VARIANTS
        .iter()
        .any(|v| v.key == key && v.kind == BeamModelKind::Multi)
}

/// `data/paper_<variant>.csv`: the multi-beam variants' responses to the file's scenario in the paper's
/// formulation (the single-beam ones are `data/<variant>.csv`).
pub(super) fn paper_data_files(study: &StudyRun) -> Vec<(String, Vec<u8>)> {
    let Ok(paper) = &study.paper else {
        return Vec::new();
    };
    let multi: Vec<&Variant> = VARIANTS
        .iter()
        .filter(|v| v.kind == BeamModelKind::Multi)
        .collect();
    multi
        .par_iter()
        .zip(&paper.runs)
        .map(|(v, run)| {
            (
                format!("data/paper_{}.csv", v.key),
                simulation_csv(&run.response).into_bytes(),
            )
        })
        .collect()
}

/// The change of the peak absolute value, %, of one output (`None`: a zero baseline, e.g. a rigid
/// connection's).
fn peak_change(o: &OutputRecord) -> Option<f64> {
    let peak = |max: f64, min: f64| max.abs().max(min.abs());
    let (b, v) = (
        peak(o.baseline.max, o.baseline.min),
        peak(o.variant.max, o.variant.min),
    );
    (b > 0.0).then(|| 100.0 * (v - b) / b)
}

/// The change a finding's direction is read from: the vibration band's peak where the output has one,
/// else the whole record's peak.
fn finding_change(o: &OutputRecord) -> Option<f64> {
    o.vibration
        .as_ref()
        .map_or_else(|| peak_change(o), |v| v.peak_change_percent)
}

/// "same", "opposite", or "–" (no change to compare) between the two formulations' changes.
fn direction_words(ours: Option<f64>, paper: Option<f64>) -> &'static str {
    match (ours, paper) {
        (Some(a), Some(b)) if a.signum() == b.signum() => "same",
        (Some(_), Some(_)) => "opposite",
        _ => "–",
    }
}

/// The report's section: per excitation, every comparison's output in both formulations, the whole
/// record's peak change, the vibration band's peak change and dominant frequencies, and whether the two
/// formulations agree on the direction.
pub(super) fn paper_comparisons_section(vehicle: &Vehicle, study: &StudyRun) -> Section {
    let heading =
        "Figs. 5–12 in the paper's formulation (chord kinematics, component modes)".to_string();
    let records = match &study.paper {
        Ok(_) => &study.metrics.paper_formulation,
        Err(e) => {
            return Section {
                heading,
                blocks: vec![Block::Paragraph(format!(
                    "The paper's formulation could not be built on {}: {e}",
                    vehicle.name
                ))],
            }
        }
    };
    let ours = std::iter::once(&study.metrics.comparisons)
        .chain(study.metrics.excitations.iter().map(|e| &e.comparisons));
    let mut blocks = vec![Block::Paragraph(format!(
        "Every comparison again with each multi-beam variant in the paper's formulation: each booster's motion the \
         chord of the core between its forward- and aft-most connections B and H plus its own modes with zero \
         displacement and slope there (eqs. 2–3, 20, 28–29), the modes those of the component-mode system with \
         N = {} core modes and M = {} per booster, run through the same coupled dynamics (slosh, aerodynamics, \
         control) as clusterflex's own formulation, which pins the boosters (slopes free) and takes the \
         finite-element modes. The single-beam models are the same in both. With these N and M the component-mode \
         system is within 1e-5 of the finite-element model with chord kinematics in every closed-loop pole below \
         25 Hz, so a difference between the columns is the kinematics (pin or chord), not the component-mode \
         method. Direction: the sign of the vibration band's peak change (the whole record's for slosh).",
        PAPER_COUNTS.core_modes, PAPER_COUNTS.booster_modes
    ))];
    let pct = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:+.1} %"));
    let hz = |o: &OutputRecord| {
        o.vibration.as_ref().map_or("–".to_string(), |v| {
            let f = |f: Option<f64>| f.map_or("–".to_string(), |f| format!("{f:.3}"));
            format!(
                "{} → {}",
                f(v.baseline_dominant_frequency_hz),
                f(v.variant_dominant_frequency_hz)
            )
        })
    };
    let header = [
        "figure",
        "output",
        "peak change: clusterflex's",
        "peak change: the paper's",
        "vibration peak change: clusterflex's",
        "vibration peak change: the paper's",
        "vibration dominant (Hz): clusterflex's",
        "vibration dominant (Hz): the paper's",
        "direction",
    ];
    for (record, ours) in records.iter().zip(ours) {
        let rows = record
            .comparisons
            .iter()
            .zip(ours)
            .flat_map(|(p, c)| {
                // Fig. 9's most deflected connection may differ between the formulations: then
                // clusterflex's columns are empty.
                p.outputs.iter().map(move |po| {
                    let co = c.outputs.iter().find(|o| o.output == po.output);
                    vec![
                        p.figure.clone(),
                        po.output.clone(),
                        pct(co.and_then(peak_change)),
                        pct(peak_change(po)),
                        pct(co.and_then(|o| o.vibration?.peak_change_percent)),
                        pct(po.vibration.and_then(|v| v.peak_change_percent)),
                        co.map_or("–".to_string(), hz),
                        hz(po),
                        direction_words(co.and_then(finding_change), finding_change(po))
                            .to_string(),
                    ]
                })
            })
            .collect();
        blocks.push(Block::Paragraph(format!("Under {}:", record.description)));
        blocks.push(Block::Table {
            header: header.iter().map(|h| h.to_string()).collect(),
            rows,
        });
    }
    Section { heading, blocks }
}
