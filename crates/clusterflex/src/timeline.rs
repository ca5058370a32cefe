//! The `timeline` job: the vehicle at a set of flight times, each slice's mass properties, modes, slosh,
//! coupled poles and margins (in parallel), the modes tracked from slice to slice, and the products
//! (CSV, JSON, figures, report). docs/timeline.md.

pub mod shapes;
pub mod tracking;
pub mod varying;

use crate::frequency::{
    characterize_poles, check_gimbal, margins_with_closed_poles, CharacterizedPole, LoopCriteria,
    PoleCharacter,
};
use crate::simulate::JobError;
use crate::tanks::run_slosh;
use clusterflex_dynamics::{
    coupled_model, linear_model, ControlKind, CoupledModel, DynamicsOptions,
};
use clusterflex_liquid::TankSlosh;
use clusterflex_model::{
    mass_properties, vehicle_at, MassProperties, Timeline, TimelineError, Vehicle,
};
use clusterflex_report::document::{
    figure_files, report_html, report_markdown, Block, Report, Section,
};
use clusterflex_report::figure::{
    figure_svg, panel_figure_svg, Figure, PanelFigure, Series, Style,
};
use clusterflex_structure::ModeCharacter;
use clusterflex_structure::{BodyMesh, ModalBasis};
use rayon::prelude::*;
use serde_json::{json, Value};
use std::sync::atomic::{AtomicUsize, Ordering};
use tracking::{track_modes, ModeSlice, Tracking, MAC_THRESHOLD};

/// Most slices of one run: 1e5 slices of RV-1 already take minutes and hundreds of MB of output.
pub const MAX_SLICES: usize = 100_000;

/// Why the timeline job failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TimelineJobError {
    /// No flight time at all, or too many.
    #[error("{n} slices asked for; allowed: 1 to {MAX_SLICES}")]
    SliceCount {
        /// The number asked for.
        n: usize,
    },
    /// A time is not on the timeline (or the file has none).
    #[error(transparent)]
    Timeline(#[from] TimelineError),
    /// The analysis of one slice failed.
    #[error("the slice at t = {time} s failed")]
    Slice {
        /// Flight time of the slice, s.
        time: f64,
        /// What failed.
        #[source]
        source: JobError,
    },
}

/// What to compute at each slice.
#[derive(Debug, Clone)]
pub struct TimelineRequest {
    /// The model variant of every slice (its control kind decides whether margins are computed).
    pub options: DynamicsOptions,
    /// Criteria of the margins.
    pub criteria: LoopCriteria,
    /// Flight times, s, increasing.
    pub times: Vec<f64>,
}

/// `n` times evenly spaced from the timeline's first to its last time (both included; one slice is the
/// first time), with every event time added: the slices just before and from an event on.
pub fn slice_times(vehicle: &Vehicle, timeline: &Timeline, n: usize) -> Vec<f64> {
    let (start, end) = (timeline.start(), timeline.end());
    let mut times: Vec<f64> = (0..n)
        .map(|k| match n {
            1 => start,
            _ => start + (end - start) * k as f64 / (n - 1) as f64,
        })
        .chain(timeline.events(vehicle).into_iter().map(|(t, _)| t))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// The rigid-body margins of one slice, or why there are none.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceMargins {
    /// Low-frequency gain margin, dB (negative: the gain may fall by that much), if the loop has one.
    pub low_gain_margin_db: Option<f64>,
    /// High-frequency gain margin, dB.
    pub high_gain_margin_db: Option<f64>,
    /// Phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
    /// Every criterion met (rigid margins, each mode, closed-loop stability).
    pub pass: bool,
}

/// Everything computed at one flight time.
#[derive(Debug, Clone)]
pub struct SliceRun {
    /// Flight time, s.
    pub time: f64,
    /// The vehicle at that time.
    pub vehicle: Vehicle,
    /// Frozen-liquid mass properties.
    pub mass: MassProperties,
    /// Each tank's slosh model.
    pub slosh: Vec<TankSlosh>,
    /// The options the slice's coupled model was built with.
    pub options: DynamicsOptions,
    /// The meshes of the coupled model's structure (`BeamModel::bodies`: nodes, DOF rows, mass per
    /// element, concentrated masses), as tracking and `shapes.csv` read them. The rest of the coupled
    /// model (stiffness and mass matrices, aerodynamic and slosh points; ~0.8 MB on RV-1) is dropped in
    /// the worker once the poles and margins are known: 1,000 slices would keep ~0.8 GB.
    pub bodies: Vec<BodyMesh>,
    /// The coupled model's modes (its kept elastic modes are the modes tracked).
    pub basis: ModalBasis,
    /// The poles of the variant: closed loop with PD control, open loop with control off (the margins
    /// have the open loop's own poles). Their eigenvectors are not kept (empty): the products read the
    /// eigenvalues, characters and shares only, and 1,000 slices would keep ~60 MB of them.
    pub poles: Vec<CharacterizedPole>,
    /// Margins, or why there are none (no control, no gimballed thrust).
    pub margins: Result<SliceMargins, String>,
}

impl SliceRun {
    /// "core and boosters" or "core alone".
    pub fn configuration(&self) -> &'static str {
        if self.vehicle.bodies.len() > 1 {
            "core and boosters"
        } else {
            "core alone"
        }
    }

    /// Damping ratio of elastic mode `mode_idx` (0-based) in the loop: the closed-loop pole (open loop
    /// without control) of that bending mode's character with the largest participation share.
    pub fn mode_damping(&self, mode_idx: usize) -> Option<f64> {
        self.poles
            .iter()
            .filter(|p| p.pole.im > 0.0)
            .filter(|p| matches!(p.character, PoleCharacter::Bending { mode, .. } if mode == mode_idx + 1))
            .max_by(|a, b| a.share.total_cmp(&b.share))
            .map(|p| p.pole.damping_ratio)
    }
}

/// All slices and the tracked modes.
#[derive(Debug, Clone)]
pub struct TimelineRun {
    /// The slices in time order.
    pub slices: Vec<SliceRun>,
    /// The elastic modes followed through the slices.
    pub tracking: Tracking,
    /// The timeline's events (time s, what).
    pub events: Vec<(f64, String)>,
    /// The criteria of the margins.
    pub criteria: LoopCriteria,
}

fn run_slice(
    vehicle: &Vehicle,
    time: f64,
    request: &TimelineRequest,
) -> Result<SliceRun, TimelineJobError> {
    let slice = vehicle_at(vehicle, time)?;
    let failed = |source: JobError| TimelineJobError::Slice { time, source };
    let slosh = run_slosh(&slice, None).map_err(|e| failed(JobError::Dynamics(e.into())))?;
    let model = coupled_model(&slice, &request.options).map_err(|e| failed(e.into()))?;
    let system = linear_model(&model).map_err(|e| failed(e.into()))?;
    let mut poles = characterize_poles(&system, &model).map_err(failed)?;
    let margins = slice_margins(&slice, &model, &poles, &request.criteria);
    for p in &mut poles {
        p.pole.eigenvector = Vec::new();
    }
    Ok(SliceRun {
        time,
        mass: mass_properties(&slice),
        vehicle: slice,
        slosh,
        options: model.options().clone(),
        bodies: model.beam().bodies.clone(),
        basis: model.basis().clone(),
        poles,
        margins,
    })
}

/// The slice's margins; `closed_loop` are the poles of `model`'s linear model (PD control), shared
/// with the margins' stability count.
fn slice_margins(
    vehicle: &Vehicle,
    model: &CoupledModel,
    closed_loop: &[CharacterizedPole],
    criteria: &LoopCriteria,
) -> Result<SliceMargins, String> {
    if model.options().control != ControlKind::Pd {
        return Err("control off".to_string());
    }
    check_gimbal(vehicle, model.options()).map_err(|e| e.to_string())?;
    let run = margins_with_closed_poles(model, criteria, closed_loop).map_err(|e| e.to_string())?;
    Ok(SliceMargins {
        low_gain_margin_db: run.rigid.low_gain_margin.map(|m| m.margin_db),
        high_gain_margin_db: run.rigid.high_gain_margin.map(|m| m.margin_db),
        phase_margin_deg: run.rigid.phase_margin.map(|m| m.margin_deg),
        pass: run.pass,
    })
}

/// Every slice of `request.times` in parallel (rayon), `progress(done, total)` after each, then the
/// modes tracked through them.
pub fn run_timeline(
    vehicle: &Vehicle,
    request: &TimelineRequest,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<TimelineRun, TimelineJobError> {
    crate::use_sequential_kernels();
    let n = request.times.len();
    if n == 0 || n > MAX_SLICES {
        return Err(TimelineJobError::SliceCount { n });
    }
    let timeline = vehicle.timeline.as_ref().ok_or(TimelineError::NoTimeline {
        time: request.times[0],
    })?;
    let done = AtomicUsize::new(0);
    let slices = request
        .times
        .par_iter()
        .map(|&t| {
            let slice = run_slice(vehicle, t, request);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
            slice
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mode_slices: Vec<ModeSlice> = slices
        .iter()
        .map(|s| ModeSlice {
            bodies: &s.bodies,
            basis: &s.basis,
        })
        .collect();
    let tracking = track_modes(&mode_slices);
    Ok(TimelineRun {
        slices,
        tracking,
        events: timeline.events(vehicle),
        criteria: request.criteria,
    })
}

/// The character class a line is coloured by: "core bending", "booster-local" or "core and boosters
/// equally".
fn character_class(character: &ModeCharacter) -> &'static str {
    match character {
        ModeCharacter::CoreBending | ModeCharacter::CoreBendingWith(_) => "core bending",
        ModeCharacter::BoosterLocal(_) => "booster-local",
        ModeCharacter::Equally(_) => "core and boosters equally",
    }
}

/// One tracked mode at one slice.
struct TrackPoint<'a> {
    time: f64,
    track: usize,
    frequency_hz: f64,
    damping_ratio: Option<f64>,
    mac_to_previous: Option<f64>,
    character: &'a ModeCharacter,
}

fn track_points(run: &TimelineRun) -> impl Iterator<Item = TrackPoint<'_>> + '_ {
    let tr = &run.tracking;
    run.slices.iter().enumerate().flat_map(move |(s, slice)| {
        (0..tr.n_tracks()).map(move |k| {
            let mode_idx = tr.mode[s][k];
            let mode = &slice.basis.modes[mode_idx];
            TrackPoint {
                time: slice.time,
                track: tr.track_number(s, k),
                frequency_hz: mode.frequency_hz,
                damping_ratio: slice.mode_damping(mode_idx),
                mac_to_previous: tr.reported_mac(s, k),
                character: &mode.character,
            }
        })
    })
}

fn cell(value: Option<f64>) -> String {
    value.map_or(String::new(), |v| v.to_string())
}

/// `modes.csv`: one row per slice and tracked mode.
pub fn modes_csv(run: &TimelineRun) -> String {
    let mut out =
        String::from("time_s,track,frequency_hz,damping_ratio,mac_to_previous,character\n");
    for p in track_points(run) {
        out += &format!(
            "{},{},{},{},{},\"{}\"\n",
            p.time,
            p.track,
            p.frequency_hz,
            cell(p.damping_ratio),
            cell(p.mac_to_previous),
            p.character
        );
    }
    out
}

/// `slices.csv`: one row per slice: configuration, flight condition, mass properties, margins.
pub fn slices_csv(run: &TimelineRun) -> String {
    let mut out = String::from(
        "time_s,configuration,dynamic_pressure_pa,velocity_m_per_s,mach,axial_acceleration_m_per_s2,mass_kg,\
         cg_core_x_m,pitch_inertia_kg_m2,low_gain_margin_db,high_gain_margin_db,phase_margin_deg,margins\n",
    );
    for s in &run.slices {
        let f = &s.vehicle.flight;
        let m = s.margins.as_ref().ok();
        let verdict = match &s.margins {
            Ok(m) if m.pass => "pass".to_string(),
            Ok(_) => "FAIL".to_string(),
            Err(why) => format!("none: {why}"),
        };
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},\"{verdict}\"\n",
            s.time,
            s.configuration(),
            f.dynamic_pressure,
            f.velocity,
            f.mach,
            f.axial_acceleration,
            s.mass.mass,
            s.mass.cg_core_x,
            s.mass.pitch_inertia,
            cell(m.and_then(|m| m.low_gain_margin_db)),
            cell(m.and_then(|m| m.high_gain_margin_db)),
            cell(m.and_then(|m| m.phase_margin_deg)),
        );
    }
    out
}

/// `slosh.csv`: one row per slice, tank and slosh mode.
pub fn slosh_csv(run: &TimelineRun) -> String {
    let mut out =
        String::from("time_s,body,tank,liquid_mass_kg,mode,frequency_hz,slosh_mass_kg,station_m\n");
    for s in &run.slices {
        for ts in &s.slosh {
            for (k, mode) in ts.model.modes.iter().enumerate() {
                out += &format!(
                    "{},\"{}\",\"{}\",{},{},{},{},{}\n",
                    s.time,
                    s.vehicle.bodies[ts.body].name,
                    ts.tank,
                    ts.model.liquid_mass,
                    k + 1,
                    mode.angular_frequency / std::f64::consts::TAU,
                    mode.mass,
                    ts.mode_station(k)
                );
            }
        }
    }
    out
}

/// `poles.csv`: every slice's closed-loop poles (open loop without control), one per oscillatory pair.
pub fn poles_csv(run: &TimelineRun) -> String {
    let mut out = String::from("time_s,loop,re,im,frequency_hz,damping_ratio,character\n");
    for s in &run.slices {
        let which = if s.options.control == ControlKind::Pd {
            "closed"
        } else {
            "open"
        };
        for p in s.poles.iter().filter(|p| p.pole.im >= 0.0) {
            out += &format!(
                "{},{which},{},{},{},{},\"{}\"\n",
                s.time,
                p.pole.re,
                p.pole.im,
                p.pole.frequency_hz,
                p.pole.damping_ratio,
                p.name()
            );
        }
    }
    out
}

/// The machine-readable result: slices, tracked modes with their MAC and flags, events.
pub fn timeline_json(vehicle: &Vehicle, run: &TimelineRun) -> Value {
    let slices: Vec<Value> = run
        .slices
        .iter()
        .map(|s| {
            let f = &s.vehicle.flight;
            json!({
                "time_s": s.time,
                "configuration": s.configuration(),
                "flight": {"dynamic_pressure": f.dynamic_pressure, "velocity": f.velocity, "mach": f.mach,
                           "axial_acceleration": f.axial_acceleration},
                "mass": {"mass": s.mass.mass, "cg_core_x": s.mass.cg_core_x, "pitch_inertia": s.mass.pitch_inertia},
                "margins": match &s.margins {
                    Ok(m) => json!({"low_gain_margin_db": m.low_gain_margin_db, "high_gain_margin_db": m.high_gain_margin_db,
                                    "phase_margin_deg": m.phase_margin_deg, "pass": m.pass}),
                    Err(why) => json!({"none": why}),
                },
            })
        })
        .collect();
    let modes: Vec<Value> = track_points(run)
        .map(|p| {
            json!({
                "time_s": p.time, "track": p.track, "frequency_hz": p.frequency_hz,
                "damping_ratio": p.damping_ratio, "mac_to_previous": p.mac_to_previous,
                "flagged": p.mac_to_previous.is_some_and(|m| m < MAC_THRESHOLD),
                "character": p.character.to_string(),
            })
        })
        .collect();
    json!({
        "vehicle": vehicle.name,
        "mac_threshold": MAC_THRESHOLD,
        "track_ends": track_ends(run).iter().map(|e| json!({
            "track": e.track, "last_time_s": e.last_time, "ended_at_s": e.ended_at, "replaced_by_track": e.replaced_by,
        })).collect::<Vec<_>>(),
        "events": run.events.iter().map(|(t, what)| json!({"time_s": t, "event": what})).collect::<Vec<_>>(),
        "slices": slices,
        "modes": modes,
    })
}

/// Frequency against flight time, one line per tracked mode, coloured by its character class (a line
/// changes colour where its mode changes character, and breaks at a match flagged below
/// [`MAC_THRESHOLD`]: the mode after it may be another one).
pub fn frequency_figure(vehicle: &Vehicle, run: &TimelineRun) -> Figure {
    let points: Vec<TrackPoint> = track_points(run).collect();
    let mut classes: Vec<&str> = Vec::new();
    for p in &points {
        let class = character_class(p.character);
        if !classes.contains(&class) {
            classes.push(class);
        }
    }
    let n_tracks = run.tracking.n_reported_tracks();
    let series = classes
        .iter()
        .map(|&class| {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for track in 1..=n_tracks {
                let mut previous: Option<&TrackPoint> = None;
                for p in points.iter().filter(|p| p.track == track) {
                    if p.mac_to_previous.is_some_and(|m| m < MAC_THRESHOLD) {
                        x.push(f64::NAN);
                        y.push(f64::NAN);
                        previous = None;
                    }
                    if character_class(p.character) == class {
                        // A segment starts from the previous point of the track, whatever its class.
                        if let Some(q) = previous.filter(|q| character_class(q.character) != class)
                        {
                            x.push(q.time);
                            y.push(q.frequency_hz);
                        }
                        x.push(p.time);
                        y.push(p.frequency_hz);
                    } else if previous.is_some_and(|q| character_class(q.character) == class) {
                        x.push(f64::NAN);
                        y.push(f64::NAN);
                    }
                    previous = Some(p);
                }
                x.push(f64::NAN);
                y.push(f64::NAN);
            }
            Series {
                label: class.to_string(),
                x,
                y,
                style: Style::SolidWithMarkers,
            }
        })
        .collect();
    Figure {
        title: format!(
            "{}: elastic mode frequencies against flight time (tracked by MAC)",
            vehicle.name
        ),
        x_label: "flight time (s)".to_string(),
        y_label: "frequency (Hz)".to_string(),
        series,
        ..Default::default()
    }
}

/// Slosh mode-1 frequency of every tank against flight time (a tank gone after separation ends its line).
pub fn slosh_figure(vehicle: &Vehicle, run: &TimelineRun) -> Figure {
    let series = vehicle
        .tanks()
        .map(|(body, tank)| {
            let name = &vehicle.bodies[body].name;
            let y = run
                .slices
                .iter()
                .map(|s| {
                    s.slosh
                        .iter()
                        .find(|ts| &s.vehicle.bodies[ts.body].name == name && ts.tank == tank.name)
                        .map_or(f64::NAN, |ts| {
                            ts.model.modes[0].angular_frequency / std::f64::consts::TAU
                        })
                })
                .collect();
            Series {
                label: format!("{name}/{}", tank.name),
                x: run.slices.iter().map(|s| s.time).collect(),
                y,
                style: Style::SolidWithMarkers,
            }
        })
        .collect();
    Figure {
        title: format!("{}: slosh mode 1 frequency of each tank", vehicle.name),
        x_label: "flight time (s)".to_string(),
        y_label: "frequency (Hz)".to_string(),
        series,
        ..Default::default()
    }
}

/// Closed-loop damping ratio of each tracked mode against flight time.
pub fn damping_figure(vehicle: &Vehicle, run: &TimelineRun) -> Figure {
    let points: Vec<TrackPoint> = track_points(run).collect();
    let series = (1..=run.tracking.n_reported_tracks())
        .map(|track| {
            let mine: Vec<&TrackPoint> = points.iter().filter(|p| p.track == track).collect();
            Series {
                label: format!("track {track}"),
                x: mine.iter().map(|p| p.time).collect(),
                y: mine
                    .iter()
                    .map(|p| p.damping_ratio.unwrap_or(f64::NAN))
                    .collect(),
                style: Style::SolidWithMarkers,
            }
        })
        .collect();
    Figure {
        title: format!(
            "{}: closed-loop damping ratio of each tracked mode",
            vehicle.name
        ),
        x_label: "flight time (s)".to_string(),
        y_label: "damping ratio (-)".to_string(),
        series,
        ..Default::default()
    }
}

fn time_series(
    run: &TimelineRun,
    label: &str,
    style: Style,
    value: impl Fn(&SliceRun) -> Option<f64>,
) -> Series {
    Series {
        label: label.to_string(),
        x: run.slices.iter().map(|s| s.time).collect(),
        y: run
            .slices
            .iter()
            .map(|s| value(s).unwrap_or(f64::NAN))
            .collect(),
        style,
    }
}

fn margin(s: &SliceRun, pick: fn(&SliceMargins) -> Option<f64>) -> Option<f64> {
    s.margins.as_ref().ok().and_then(pick)
}

/// Rigid-body gain and phase margins against flight time, with the criteria as dashed lines.
pub fn margins_figure(vehicle: &Vehicle, run: &TimelineRun) -> PanelFigure {
    let c = &run.criteria;
    let gain = Figure {
        title: "rigid-body gain margins".to_string(),
        x_label: "flight time (s)".to_string(),
        y_label: "gain margin (dB)".to_string(),
        series: vec![
            time_series(run, "low-frequency", Style::SolidWithMarkers, |s| {
                margin(s, |m| m.low_gain_margin_db)
            }),
            time_series(run, "high-frequency", Style::SolidWithMarkers, |s| {
                margin(s, |m| m.high_gain_margin_db)
            }),
            time_series(run, "criterion +", Style::Dashed, |_| {
                Some(c.rigid_gain_margin_db)
            }),
            time_series(run, "criterion −", Style::Dashed, |_| {
                Some(-c.rigid_gain_margin_db)
            }),
        ],
        ..Default::default()
    };
    let phase = Figure {
        title: "rigid-body phase margin".to_string(),
        x_label: "flight time (s)".to_string(),
        y_label: "phase margin (°)".to_string(),
        series: vec![
            time_series(run, "phase margin", Style::SolidWithMarkers, |s| {
                margin(s, |m| m.phase_margin_deg)
            }),
            time_series(run, "criterion", Style::Dashed, |_| {
                Some(c.rigid_phase_margin_deg)
            }),
        ],
        ..Default::default()
    };
    PanelFigure {
        title: format!(
            "{}: attitude-loop margins against flight time",
            vehicle.name
        ),
        n_columns: 2,
        panels: vec![gain, phase],
    }
}

/// CG and pitch inertia against flight time.
pub fn mass_figure(vehicle: &Vehicle, run: &TimelineRun) -> PanelFigure {
    let panel = |title: &str, y_label: &str, value: fn(&SliceRun) -> f64| Figure {
        title: title.to_string(),
        x_label: "flight time (s)".to_string(),
        y_label: y_label.to_string(),
        series: vec![time_series(run, title, Style::SolidWithMarkers, |s| {
            Some(value(s))
        })],
        ..Default::default()
    };
    PanelFigure {
        title: format!(
            "{}: mass properties against flight time (liquid frozen)",
            vehicle.name
        ),
        n_columns: 2,
        panels: vec![
            panel("CG", "CG, core station (m)", |s| s.mass.cg_core_x),
            panel(
                "pitch inertia",
                "pitch inertia about the CG (kg m²)",
                |s| s.mass.pitch_inertia,
            ),
        ],
    }
}

fn figure_block(name: &str, svg: String, caption: String) -> Block {
    Block::Figure {
        name: name.to_string(),
        svg,
        caption,
    }
}

/// A track that ended (its mode has no successor after a body left the vehicle).
pub struct TrackEnd {
    /// The track, from 1.
    pub track: usize,
    /// Flight time of its last slice, s.
    pub last_time: f64,
    /// Flight time of the first slice without it, s.
    pub ended_at: f64,
    /// The track that the mode in its place from then on starts.
    pub replaced_by: usize,
}

/// Every track that ended, in track order.
pub fn track_ends(run: &TimelineRun) -> Vec<TrackEnd> {
    let tr = &run.tracking;
    (0..tr.n_tracks())
        .filter_map(|k| {
            tr.end_of(k).map(|end| TrackEnd {
                track: k + 1,
                last_time: run.slices[end - 1].time,
                ended_at: run.slices[end].time,
                replaced_by: tr.track_number(end, k),
            })
        })
        .collect()
}

/// The ended tracks, in words.
fn ends_words(run: &TimelineRun) -> String {
    let ends: Vec<String> = track_ends(run)
        .iter()
        .map(|e| {
            format!(
                "track {} ends at {} s (no successor at {} s; its place is taken by track {})",
                e.track, e.last_time, e.ended_at, e.replaced_by
            )
        })
        .collect();
    if ends.is_empty() {
        String::new()
    } else {
        format!(
            " Tracks ended where a body left the vehicle (the booster separation): {}.",
            ends.join(", ")
        )
    }
}

/// The matches below [`MAC_THRESHOLD`], in words.
fn flagged_words(run: &TimelineRun) -> String {
    let flagged: Vec<String> = track_points(run)
        .filter(|p| p.mac_to_previous.is_some_and(|m| m < MAC_THRESHOLD))
        .map(|p| {
            format!(
                "track {} at {} s (MAC {:.3})",
                p.track,
                p.time,
                p.mac_to_previous.unwrap_or(0.0)
            )
        })
        .collect();
    let words = if flagged.is_empty() {
        format!("Every match has a MAC of at least {MAC_THRESHOLD}.")
    } else {
        format!(
            "Matches below the MAC threshold {MAC_THRESHOLD}, flagged: the mode may not be the same one (expected \
             at an event such as the booster separation): {}.",
            flagged.join(", ")
        )
    };
    words + &ends_words(run)
}

/// The report document.
pub fn timeline_report(vehicle: &Vehicle, run: &TimelineRun) -> Report {
    let events: Vec<String> = run
        .events
        .iter()
        .map(|(t, what)| format!("{what} at {t} s"))
        .collect();
    let first = &run.slices[0];
    let intro = Section {
        heading: "The timeline".to_string(),
        blocks: vec![
            Block::Paragraph(format!(
                "{} slices of {} from {} s to {} s. Each slice is the vehicle at its flight time (flight condition, \
                 propellant and thrust interpolated linearly in the file's timeline; docs/timeline.md), analysed as a \
                 frozen time slice: mass properties, {} elastic modes of the structure ({}), the slosh models, the \
                 coupled poles and the attitude-loop margins. Events: {}.",
                run.slices.len(),
                vehicle.name,
                first.time,
                run.slices[run.slices.len() - 1].time,
                first.basis.modes.len(),
                if first.options.slosh { "carrying the liquid's fixed part, slosh masses separate" } else { "liquid frozen" },
                if events.is_empty() { "none".to_string() } else { events.join(", ") }
            )),
            Block::Table {
                header: ["time (s)", "configuration", "q (Pa)", "a (m/s²)", "mass (kg)", "CG (m)", "margins"]
                    .map(String::from)
                    .to_vec(),
                rows: run
                    .slices
                    .iter()
                    .map(|s| {
                        vec![
                            format!("{}", s.time),
                            s.configuration().to_string(),
                            format!("{:.0}", s.vehicle.flight.dynamic_pressure),
                            format!("{:.2}", s.vehicle.flight.axial_acceleration),
                            format!("{:.0}", s.mass.mass),
                            format!("{:.3}", s.mass.cg_core_x),
                            match &s.margins {
                                Ok(m) if m.pass => "pass".to_string(),
                                Ok(_) => "FAIL".to_string(),
                                Err(why) => format!("none ({why})"),
                            },
                        ]
                    })
                    .collect(),
            },
        ],
    };
    let section = |heading: &str, blocks: Vec<Block>| Section {
        heading: heading.to_string(),
        blocks,
    };
    let sections = vec![
        intro,
        section(
            "Modes against flight time",
            vec![
                figure_block(
                    "frequencies",
                    figure_svg(&frequency_figure(vehicle, run)),
                    "Each line is one tracked mode: neighbouring slices are matched one to one by the mass-weighted \
                     modal assurance criterion (the Hungarian method), so crossing modes keep their identity."
                        .to_string(),
                ),
                Block::Paragraph(flagged_words(run)),
            ],
        ),
        section(
            "Slosh against flight time",
            vec![figure_block(
                "slosh",
                figure_svg(&slosh_figure(vehicle, run)),
                "Mode 1 of each tank at the slice's axial acceleration and fill level.".to_string(),
            )],
        ),
        section(
            "Closed-loop damping",
            vec![figure_block(
                "damping",
                figure_svg(&damping_figure(vehicle, run)),
                "Damping ratio of the closed-loop pole of each tracked mode (open loop with control off).".to_string(),
            )],
        ),
        section(
            "Margins against flight time",
            vec![figure_block(
                "margins",
                panel_figure_svg(&margins_figure(vehicle, run)),
                "Rigid-body margins of the attitude loop; dashed: the criteria.".to_string(),
            )],
        ),
        section(
            "Mass properties",
            vec![figure_block(
                "mass",
                panel_figure_svg(&mass_figure(vehicle, run)),
                "Centre of gravity and pitch inertia with the liquid frozen.".to_string(),
            )],
        ),
    ];
    Report {
        title: format!("clusterflex timeline: {}", vehicle.name),
        sections,
    }
}

/// Every file of `timeline --out DIR`.
pub fn timeline_files(vehicle: &Vehicle, run: &TimelineRun) -> Vec<(String, Vec<u8>)> {
    let report = timeline_report(vehicle, run);
    let json = serde_json::to_string_pretty(&timeline_json(vehicle, run)).unwrap_or_default();
    let mut files = vec![
        ("report.html".to_string(), report_html(&report).into_bytes()),
        (
            "report.md".to_string(),
            report_markdown(&report).into_bytes(),
        ),
        ("timeline.json".to_string(), json.into_bytes()),
        ("modes.csv".to_string(), modes_csv(run).into_bytes()),
        ("slices.csv".to_string(), slices_csv(run).into_bytes()),
        ("slosh.csv".to_string(), slosh_csv(run).into_bytes()),
        ("poles.csv".to_string(), poles_csv(run).into_bytes()),
        (
            "shapes.csv".to_string(),
            shapes::shapes_csv(run).into_bytes(),
        ),
    ];
    files.extend(figure_files(&report));
    files
}

/// A plain-text summary: one line per slice.
pub fn timeline_table(vehicle: &Vehicle, run: &TimelineRun) -> String {
    let mut out = format!(
        "{}: {} slices, {} tracked modes\n{:>9}  {:<18} {:>12} {:>9}  modes (Hz)\n",
        vehicle.name,
        run.slices.len(),
        run.tracking.n_tracks(),
        "time s",
        "configuration",
        "mass kg",
        "CG m"
    );
    for (s, slice) in run.slices.iter().enumerate() {
        let freqs: Vec<String> = run.tracking.mode[s]
            .iter()
            .map(|&m| format!("{:.3}", slice.basis.modes[m].frequency_hz))
            .collect();
        out += &format!(
            "{:>9.3}  {:<18} {:>12.1} {:>9.4}  {}\n",
            slice.time,
            slice.configuration(),
            slice.mass.mass,
            slice.mass.cg_core_x,
            freqs.join(" ")
        );
    }
    out + &flagged_words(run) + "\n"
}
