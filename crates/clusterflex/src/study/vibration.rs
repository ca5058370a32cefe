//! The study's findings in the vibration band (issue 16, section 4): each structural output's elastic
//! vibration as a metrics record, and the structural excitations (a gimbal pulse, a force impulse) the
//! study runs every comparison under besides the file's scenario.

use super::{
    comparison_panel, ComparisonSpec, VibrationBand, COMPARISONS, LIGHT_DAMPING, VARIANTS,
};
use crate::simulate::{simulation_csv, SimulationRun};
use clusterflex_dynamics::{simulate_linear, CoupledModel, DynamicsError};
use clusterflex_model::{ForceImpulse, GimbalPulse, InitialConditions, Scenario, Vehicle};
use clusterflex_report::document::{Block, Section};
use clusterflex_report::figure::{panel_figure_svg, PanelFigure};
use clusterflex_report::metrics::{vibration_band_signal, VibrationMetrics};
use clusterflex_report::schema::{ComparisonRecord, ExcitationRecord, VibrationRecord};
use rayon::prelude::*;

/// The study's gimbal pulse when `[scenario.study]` gives none: 0.01 rad (0.57°) for 50 ms from 0.5 s. Its
/// spectrum is flat within 10 % to 3 Hz and has its first zero at 20 Hz, so it excites the control mode
/// and the first bending modes alike.
pub const DEFAULT_GIMBAL_PULSE: GimbalPulse = GimbalPulse {
    start: 0.5,
    duration: 0.05,
    amplitude: 0.01,
};

/// The study's force impulse when `[scenario.study]` gives none: 100 kN for 20 ms (2 kN s) from 0.5 s at
/// the core's nose (station 0), where every bending mode of a free–free core has an antinode. Its spectrum
/// is flat within 10 % to 8 Hz and has its first zero at 50 Hz.
pub const DEFAULT_FORCE_IMPULSE: ForceImpulse = ForceImpulse {
    body: 0,
    station: 0.0,
    amplitude: 1.0e5,
    start: 0.5,
    duration: 0.02,
};

/// One structural excitation of the study, applied alone (no gust, no initial condition).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StudyExcitation {
    /// A rectangular gimbal command pulse.
    GimbalPulse(GimbalPulse),
    /// A rectangular lateral force at a station.
    ForceImpulse(ForceImpulse),
}

impl StudyExcitation {
    /// Short name, as in `metrics.json`.
    pub fn name(&self) -> &'static str {
        match self {
            StudyExcitation::GimbalPulse(_) => "gimbal_pulse",
            StudyExcitation::ForceImpulse(_) => "force_impulse",
        }
    }

    /// The excitation in words, with its numbers and units.
    pub fn description(&self, vehicle: &Vehicle) -> String {
        match *self {
            StudyExcitation::GimbalPulse(p) => format!(
                "a gimbal command pulse of {} rad from {} s lasting {} s",
                p.amplitude, p.start, p.duration
            ),
            StudyExcitation::ForceImpulse(f) => format!(
                "a lateral force of {} N at station {} m of {} from {} s lasting {} s (impulse {} N s)",
                f.amplitude,
                f.station,
                vehicle.bodies.get(f.body).map_or("?", |b| b.name.as_str()),
                f.start,
                f.duration,
                f.impulse()
            ),
        }
    }

    /// `base` (the study's scenario: its duration and output step) with this excitation alone. A force on a
    /// body `model` lacks (a booster, in the core-only model) is left out: there is nothing to push.
    fn scenario(&self, base: &Scenario, model: &CoupledModel) -> Scenario {
        let mut scenario = Scenario {
            gust: None,
            initial: InitialConditions::default(),
            gimbal_pulse: None,
            force_impulse: None,
            ..base.clone()
        };
        match *self {
            StudyExcitation::GimbalPulse(p) => scenario.gimbal_pulse = Some(p),
            StudyExcitation::ForceImpulse(f) => {
                scenario.force_impulse = (f.body < model.body_names().len()).then_some(f)
            }
        }
        scenario
    }
}

/// The structural excitations every study variant also runs under, beside the file's scenario.
pub const STRUCTURAL_EXCITATIONS: usize = 2;

/// The study's structural excitations: `[scenario.study]`'s, each missing one its default
/// ([`DEFAULT_GIMBAL_PULSE`], [`DEFAULT_FORCE_IMPULSE`]).
pub fn study_excitations(scenario: &Scenario) -> [StudyExcitation; STRUCTURAL_EXCITATIONS] {
    let given = &scenario.study;
    [
        StudyExcitation::GimbalPulse(given.gimbal_pulse.unwrap_or(DEFAULT_GIMBAL_PULSE)),
        StudyExcitation::ForceImpulse(given.force_impulse.unwrap_or(DEFAULT_FORCE_IMPULSE)),
    ]
}

/// The responses of `run`'s model to each excitation, over `run`'s duration and step (the exact linear
/// solution, as the study's other runs).
pub(super) fn excited_runs(
    run: &SimulationRun,
    excitations: &[StudyExcitation],
) -> Result<Vec<SimulationRun>, DynamicsError> {
    excitations
        .iter()
        .map(|e| {
            let scenario = e.scenario(&run.scenario, &run.model);
            let response = simulate_linear(&run.model, &scenario)?;
            Ok(SimulationRun::new(run.model.clone(), scenario, response))
        })
        .collect()
}

/// The vibration band of one output: both signals high-passed above the lower of the two variants'
/// cut-offs (`baseline` and `variant` give each signal's band metrics above a cut-off, `None` where the
/// baseline has no such output or the signal is too short), peaks and dominant frequencies, and whether
/// the variant's first bending pole is lightly damped. `None` when a variant has no bending pole (no
/// cut-off) or the variant's signal has no band.
pub(super) fn vibration_record(
    bands: (&VibrationBand, &VibrationBand),
    baseline: &dyn Fn(f64) -> Option<VibrationMetrics>,
    variant: &dyn Fn(f64) -> Option<VibrationMetrics>,
) -> Option<VibrationRecord> {
    let cutoff = bands.0.cutoff_hz.min(bands.1.cutoff_hz);
    let variant = variant(cutoff)?;
    let baseline = baseline(cutoff);
    let baseline_peak = baseline.map(|b| b.peak_amplitude);
    Some(VibrationRecord {
        cutoff_hz: cutoff,
        baseline_peak,
        variant_peak: variant.peak_amplitude,
        peak_change_percent: baseline_peak
            .filter(|&b| b > 0.0)
            .map(|b| 100.0 * (variant.peak_amplitude - b) / b),
        baseline_dominant_frequency_hz: baseline.and_then(|b| b.dominant_frequency_hz),
        variant_dominant_frequency_hz: variant.dominant_frequency_hz,
        first_bending_damping: bands.1.first_bending_damping,
        lightly_damped: bands.1.first_bending_damping < LIGHT_DAMPING,
    })
}

/// The vibration-band clause of a finding (`unit` the output's): cut-off, peaks and dominant frequencies,
/// and the light-damping caveat.
pub(super) fn vibration_words(unit: &str, v: &VibrationRecord) -> String {
    let hz = |f: Option<f64>| f.map_or("–".into(), |f| format!("{f:.3}"));
    let cutoff = v.cutoff_hz;
    let mut words = match v.baseline_peak {
        Some(b) => format!(
            "; vibration band (above {cutoff:.2} Hz, from the poles): peak {:.3e} → {:.3e} {unit}, dominant {} → {} Hz",
            b,
            v.variant_peak,
            hz(v.baseline_dominant_frequency_hz),
            hz(v.variant_dominant_frequency_hz)
        ),
        None => format!(
            "; vibration band (above {cutoff:.2} Hz, from the poles): peak {:.3e} {unit}, dominant {} Hz",
            v.variant_peak,
            hz(v.variant_dominant_frequency_hz)
        ),
    };
    if v.lightly_damped {
        words += &format!(
            " (the closed loop leaves bending mode 1 lightly damped, ζ = {:.2} %: the vibration rings and its \
             amplitude depends on the record)",
            100.0 * v.first_bending_damping
        );
    }
    words
}

/// The report's section of one structural excitation: every comparison's structural outputs in the
/// vibration band, the whole-record finding, and a figure per comparison from `runs` (the excitation's run
/// of every variant, in [`VARIANTS`] order).
pub(super) fn excitation_section(
    vehicle: &Vehicle,
    record: &ExcitationRecord,
    runs: &[SimulationRun],
) -> Section {
    let header = [
        "figure",
        "output",
        "cut-off (Hz)",
        "vibration peak, baseline → variant",
        "change",
        "dominant (Hz), baseline → variant",
        "finding (whole record; vibration band)",
    ];
    let sci = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.3e}"));
    let hz = |f: Option<f64>| f.map_or("–".to_string(), |f| format!("{f:.3}"));
    let rows = record
        .comparisons
        .iter()
        .flat_map(|c| c.outputs.iter().map(move |o| (c, o)))
        .filter_map(|(c, o)| {
            let v = o.vibration.as_ref()?;
            Some(vec![
                c.figure.clone(),
                o.output.clone(),
                format!("{:.2}", v.cutoff_hz),
                format!(
                    "{} → {} {}",
                    sci(v.baseline_peak),
                    sci(Some(v.variant_peak)),
                    o.unit
                ),
                v.peak_change_percent
                    .map_or("–".to_string(), |p| format!("{p:+.1} %")),
                format!(
                    "{} → {}",
                    hz(v.baseline_dominant_frequency_hz),
                    hz(v.variant_dominant_frequency_hz)
                ),
                o.finding.clone(),
            ])
        })
        .collect();
    Section {
        heading: format!("The comparisons under {}", record.name.replace('_', " ")),
        blocks: vec![
            Block::Paragraph(format!(
                "Every comparison again, with {} alone (no gust) on {}, over the same record; the structural outputs \
                 in the vibration band (slosh outputs have none). The paper's findings speak of vibration amplitude \
                 and frequency: this is where they are tested (docs/paper-comparison.md).",
                record.description, vehicle.name
            )),
            Block::Table {
                header: header.iter().map(|h| h.to_string()).collect(),
                rows,
            },
        ]
        .into_iter()
        .chain(
            COMPARISONS
                .iter()
                .zip(&record.comparisons)
                .filter(|(_, c)| !c.outputs.is_empty())
                .map(|(spec, c)| Block::Figure {
                    name: excitation_figure_name(record, spec),
                    svg: panel_figure_svg(&excitation_figure(vehicle, record, spec, c, runs)),
                    caption: format!(
                        "{} under {}: each output's whole record (left) and its vibration band (right, the \
                         high-passed signal whose peak the table gives); baseline solid, variant dashed. Data: \
                         data/{}_<variant>.csv.",
                        spec.name,
                        record.description,
                        record.name
                    ),
                }),
        )
        .collect(),
    }
}

/// The name of a comparison's figure under a structural excitation, `<excitation>_<figure>` (so
/// `figures/gimbal_pulse_fig5.svg`).
pub fn excitation_figure_name(record: &ExcitationRecord, spec: &ComparisonSpec) -> String {
    format!("{}_{}", record.name, spec.figure)
}

/// One comparison's figure under a structural excitation: per output, the whole record and, where the
/// output has a vibration record, its vibration band (the signal [`vibration_band`] measures).
fn excitation_figure(
    vehicle: &Vehicle,
    record: &ExcitationRecord,
    spec: &ComparisonSpec,
    comparison: &ComparisonRecord,
    runs: &[SimulationRun],
) -> PanelFigure {
    let whole = |_: &SimulationRun, y: Vec<f64>| Some(y);
    let panels = comparison
        .outputs
        .iter()
        .flat_map(|o| {
            let band = o.vibration.as_ref().map(|v| {
                let cutoff = v.cutoff_hz;
                let band = move |run: &SimulationRun, y: Vec<f64>| {
                    vibration_band_signal(&run.response.t, &y, cutoff).ok()
                };
                let title = format!("{}, vibration band (above {cutoff:.2} Hz)", o.output);
                comparison_panel(spec, o, runs, title, &band)
            });
            let title = format!("{}, whole record", o.output);
            std::iter::once(comparison_panel(spec, o, runs, title, &whole)).chain(band)
        })
        .collect();
    PanelFigure {
        title: format!(
            "{} {} under {}: {}",
            vehicle.name,
            spec.figure,
            record.name.replace('_', " "),
            spec.name
        ),
        n_columns: 2,
        panels,
    }
}

/// The time histories of every structural excitation's runs, `data/<excitation>_<variant key>.csv` (the
/// columns of the file's scenario's `data/<variant key>.csv`).
pub(super) fn excitation_data(
    excited: &[(StudyExcitation, Vec<SimulationRun>)],
) -> Vec<(String, Vec<u8>)> {
    let runs: Vec<(String, &SimulationRun)> = excited
        .iter()
        .flat_map(|(e, runs)| {
            VARIANTS
                .iter()
                .zip(runs)
                .map(move |(v, run)| (format!("data/{}_{}.csv", e.name(), v.key), run))
        })
        .collect();
    runs.into_par_iter()
        .map(|(name, run)| (name, simulation_csv(&run.response).into_bytes()))
        .collect()
}
