//! The `simulate --loads` job: a simulation with structural load recovery (docs/loads.md), and its
//! products: load histories, envelopes, load diagrams, connection-force histories, extremes.

use crate::simulate::{
    scenario_of, simulation_files, simulation_json, JobError, SimulateRequest, SimulationRun,
    Solver,
};
use clusterflex_dynamics::{
    cell, coupled_model, load_model, simulate_linear_with_loads, simulate_nonlinear_with_loads,
    EnvelopeRow, Extremes, LoadHistory, LoadStations, SectionLoads, PLANES,
};
use clusterflex_model::Vehicle;
use clusterflex_report::figure::{figure_svg, Figure, Series, Style};
use clusterflex_report::table::csv_table;
use serde_json::{json, Value};
use std::sync::OnceLock;

/// A finished simulation with its loads.
#[derive(Debug, Clone)]
pub struct LoadsRun {
    /// The simulation.
    pub run: SimulationRun,
    /// Its loads.
    pub loads: LoadHistory,
    /// The envelope of `loads`, computed once for all the products that show it.
    envelope: OnceLock<Vec<EnvelopeRow>>,
}

impl LoadsRun {
    /// The envelope of the loads ([`LoadHistory::envelope`]), computed on first use.
    pub fn envelope(&self) -> &[EnvelopeRow] {
        self.envelope.get_or_init(|| self.loads.envelope())
    }
}

/// Build the coupled model and the load model, integrate, recover the loads at `stations`.
pub fn run_loads(
    vehicle: &Vehicle,
    request: &SimulateRequest,
    stations: &LoadStations,
) -> Result<LoadsRun, JobError> {
    crate::use_sequential_kernels();
    let scenario = scenario_of(vehicle, request.duration)?;
    let model = coupled_model(vehicle, &request.options)?;
    let lm = load_model(vehicle, &model, stations)?;
    let (response, loads) = match request.solver {
        Solver::Linear => simulate_linear_with_loads(&model, &lm, &scenario)?,
        Solver::Nonlinear(settings) => {
            simulate_nonlinear_with_loads(&model, &lm, &scenario, &settings)?
        }
    };
    Ok(LoadsRun {
        run: SimulationRun::new(model, scenario, response),
        loads,
        envelope: OnceLock::new(),
    })
}

/// `loads.csv`: time, then per station (body, station in m) the axial load, and per plane the shear and
/// moment by force summation and by mode displacement; then per connection its axial force, lateral
/// force by force summation and k Δ + c Δ̇, and moment. Mode-displacement columns of a body that does
/// not bend, and k Δ + c Δ̇ of a rigid connection, are left out.
pub fn loads_csv(h: &LoadHistory) -> String {
    let mut header = vec!["time_s".to_string()];
    let mut columns: Vec<&[f64]> = vec![&h.t];
    for s in &h.sections {
        let at = format!("{}_x{}m", cell(&s.body_name), s.x);
        header.push(format!("{at}_axial_N"));
        columns.push(&s.axial);
        for (plane, p) in PLANES.iter().zip(&s.planes) {
            header.push(format!("{at}_{plane}_shear_N"));
            columns.push(&p.shear);
            header.push(format!("{at}_{plane}_moment_N_m"));
            columns.push(&p.moment);
            if let (Some(v), Some(m)) = (&p.shear_modal, &p.moment_modal) {
                header.push(format!("{at}_{plane}_shear_modal_N"));
                columns.push(v);
                header.push(format!("{at}_{plane}_moment_modal_N_m"));
                columns.push(m);
            }
        }
    }
    for c in &h.connections {
        let name = format!("connection_{}", cell(&c.name));
        header.push(format!("{name}_axial_N"));
        columns.push(&c.axial);
        for (plane, p) in PLANES.iter().zip(&c.planes) {
            header.push(format!("{name}_{plane}_force_N"));
            columns.push(&p.force);
            if let Some(f) = &p.force_modal {
                header.push(format!("{name}_{plane}_force_modal_N"));
                columns.push(f);
            }
            header.push(format!("{name}_{plane}_moment_N_m"));
            columns.push(&p.moment);
        }
    }
    csv_table(&header, &columns).unwrap_or_default()
}

/// A CSV field: quoted when it holds a comma, quote or line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn number(x: f64) -> String {
    if x.is_finite() {
        // x + 0 turns −0 into 0.
        format!("{}", x + 0.0)
    } else {
        String::new()
    }
}

/// `envelope.csv`: one row per body and station, the extremes of the (first-plane) shear and moment,
/// of the axial load and the largest equivalent line load (empty without a radius), then the time of
/// each extreme.
pub fn envelope_csv(h: &LoadHistory) -> String {
    envelope_rows_csv(&h.envelope())
}

/// [`envelope_csv`] of an envelope.
fn envelope_rows_csv(envelope: &[EnvelopeRow]) -> String {
    let mut out = String::from(
        "body,x_m,shear_min_N,shear_max_N,moment_min_N_m,moment_max_N_m,axial_min_N,axial_max_N,\
         line_load_max_N_per_m,shear_min_time_s,shear_max_time_s,moment_min_time_s,\
         moment_max_time_s,axial_min_time_s,axial_max_time_s,line_load_max_time_s\n",
    );
    for row in envelope {
        let (v, m, n) = (row.shear[0], row.moment[0], row.axial);
        let line = row.line_load.map_or([f64::NAN; 2], |e| [e.max, e.t_max]);
        let fields: Vec<String> = [
            row.x, v.min, v.max, m.min, m.max, n.min, n.max, line[0], v.t_min, v.t_max, m.t_min,
            m.t_max, n.t_min, n.t_max, line[1],
        ]
        .iter()
        .map(|&x| number(x))
        .collect();
        out += &format!("{},{}\n", csv_field(&row.body_name), fields.join(","));
    }
    out
}

/// The station and time of the largest and the smallest value of one quantity over a body.
fn body_extremes(
    rows: &[&EnvelopeRow],
    pick: impl Fn(&EnvelopeRow) -> Option<Extremes>,
) -> Option<Value> {
    let picked: Vec<(f64, Extremes)> = rows
        .iter()
        .filter_map(|r| pick(r).map(|e| (r.x, e)))
        .collect();
    let max = picked.iter().max_by(|a, b| a.1.max.total_cmp(&b.1.max))?;
    let min = picked.iter().min_by(|a, b| a.1.min.total_cmp(&b.1.min))?;
    Some(json!({
        "max": { "value": max.1.max, "station_m": max.0, "time_s": max.1.t_max },
        "min": { "value": min.1.min, "station_m": min.0, "time_s": min.1.t_min },
    }))
}

/// The largest |force summation − mode displacement| of a body's moments, relative to the largest
/// |moment| by force summation (`None` on a body that does not bend).
fn modal_difference(h: &LoadHistory, body: usize) -> Option<f64> {
    let mut diff = 0.0_f64;
    let mut scale = 0.0_f64;
    for s in h.body_sections(body) {
        let p = &s.planes[0];
        let modal = p.moment_modal.as_ref()?;
        for (a, b) in p.moment.iter().zip(modal) {
            diff = diff.max((a - b).abs());
            scale = scale.max(a.abs());
        }
    }
    (scale > 0.0).then_some(diff / scale)
}

/// The loads part of the JSON summary: per body the extremes of shear, moment, axial load and line
/// load with units, station and time, and the force summation's difference from the mode displacement;
/// per connection the extremes of its lateral and axial forces.
pub fn loads_json(h: &LoadHistory) -> Value {
    loads_json_of(h, &h.envelope())
}

/// [`loads_json`] of a history and its envelope.
fn loads_json_of(h: &LoadHistory, envelope: &[EnvelopeRow]) -> Value {
    let n_bodies = envelope.iter().map(|r| r.body + 1).max().unwrap_or(0);
    let bodies: Vec<Value> = (0..n_bodies)
        .map(|b| {
            let rows: Vec<&EnvelopeRow> = envelope.iter().filter(|r| r.body == b).collect();
            json!({
                "body": rows.first().map(|r| r.body_name.clone()),
                "plane": PLANES[0],
                "shear": { "unit": "N", "extremes": body_extremes(&rows, |r| Some(r.shear[0])) },
                "moment": { "unit": "N m", "extremes": body_extremes(&rows, |r| Some(r.moment[0])) },
                "axial": { "unit": "N", "sign": "compression positive", "extremes": body_extremes(&rows, |r| Some(r.axial)) },
                "line_load": { "unit": "N/m", "extremes": body_extremes(&rows, |r| r.line_load) },
                "moment_force_summation_minus_mode_displacement": modal_difference(h, b),
            })
        })
        .collect();
    let connections: Vec<Value> = h
        .connections
        .iter()
        .map(|c| {
            let lateral = Extremes::of(&h.t, &c.planes[0].force);
            let axial = Extremes::of(&h.t, &c.axial);
            json!({
                "connection": c.name,
                "kind": format!("{:?}", c.kind).to_lowercase(),
                "unit": "N",
                "lateral": { "max": lateral.max, "time_of_max_s": lateral.t_max, "min": lateral.min, "time_of_min_s": lateral.t_min },
                "axial": { "max": axial.max, "time_of_max_s": axial.t_max, "min": axial.min, "time_of_min_s": axial.t_min },
            })
        })
        .collect();
    json!({ "bodies": bodies, "connections": connections })
}

/// Solid and dashed lines in turn.
fn alternate(k: usize) -> Style {
    if k % 2 == 0 {
        Style::Solid
    } else {
        Style::Dashed
    }
}

/// The classic load diagrams, per body: moment and shear envelopes (max and min over the run) against
/// the station; and the connection-force histories. (file name, SVG).
pub fn load_figures(vehicle: &Vehicle, h: &LoadHistory) -> Vec<(String, String)> {
    load_figures_of(vehicle, h, &h.envelope())
}

/// [`load_figures`] of a history and its envelope.
fn load_figures_of(
    vehicle: &Vehicle,
    h: &LoadHistory,
    envelope: &[EnvelopeRow],
) -> Vec<(String, String)> {
    let mut figures = Vec::new();
    for (b, body) in vehicle.bodies.iter().enumerate() {
        let rows: Vec<&EnvelopeRow> = envelope.iter().filter(|r| r.body == b).collect();
        let x: Vec<f64> = rows.iter().map(|r| r.x).collect();
        for (stem, what, unit, pick) in [
            (
                "moment",
                "bending moment",
                "N m",
                (|r: &EnvelopeRow| r.moment[0]) as fn(&EnvelopeRow) -> Extremes,
            ),
            ("shear", "shear", "N", |r: &EnvelopeRow| r.shear[0]),
        ] {
            let series = vec![
                Series {
                    label: "max".into(),
                    x: x.clone(),
                    y: rows.iter().map(|r| pick(r).max).collect(),
                    style: Style::SolidWithMarkers,
                },
                Series {
                    label: "min".into(),
                    x: x.clone(),
                    y: rows.iter().map(|r| pick(r).min).collect(),
                    style: Style::Dashed,
                },
            ];
            let figure = Figure {
                title: format!(
                    "{}: {what} envelope along {} ({} plane)",
                    vehicle.name, body.name, PLANES[0]
                ),
                x_label: "station from the body's nose (m)".into(),
                y_label: format!("{what} ({unit})"),
                series,
                ..Default::default()
            };
            figures.push((
                format!("{stem}_{}.svg", cell(&body.name)),
                figure_svg(&figure),
            ));
        }
    }
    if !h.connections.is_empty() {
        let series = h
            .connections
            .iter()
            .enumerate()
            .map(|(k, c)| Series {
                label: c.name.clone(),
                x: h.t.clone(),
                y: c.planes[0].force.clone(),
                style: alternate(k),
            })
            .collect();
        let figure = Figure {
            title: format!(
                "{}: lateral connection forces (booster on core)",
                vehicle.name
            ),
            x_label: "time (s)".into(),
            y_label: "force (N)".into(),
            series,
            ..Default::default()
        };
        figures.push(("connection_forces.svg".into(), figure_svg(&figure)));
    }
    figures
}

/// The JSON summary of a simulation with its loads.
pub fn loads_summary_json(vehicle: &Vehicle, run: &LoadsRun) -> Value {
    let mut summary = simulation_json(vehicle, &run.run);
    summary["loads"] = loads_json_of(&run.loads, run.envelope());
    summary
}

/// A plain-text table of the envelope: per station the extremes of shear, moment and axial load.
pub fn loads_table(h: &LoadHistory) -> String {
    envelope_table(&h.envelope())
}

/// [`loads_table`] of a run, from its envelope.
pub fn loads_run_table(run: &LoadsRun) -> String {
    envelope_table(run.envelope())
}

fn envelope_table(envelope: &[EnvelopeRow]) -> String {
    let mut out = format!(
        "\nloads (force summation, {} plane): envelope\n{:<12} {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
        PLANES[0], "body", "x (m)", "V min (N)", "V max (N)", "M min (N m)", "M max (N m)", "N min (N)", "N max (N)"
    );
    for r in envelope {
        out += &format!(
            "{:<12} {:>8.3} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}\n",
            r.body_name,
            r.x,
            r.shear[0].min,
            r.shear[0].max,
            r.moment[0].min,
            r.moment[0].max,
            r.axial.min,
            r.axial.max
        );
    }
    out
}

/// Files written by `simulate --loads --out DIR`: the simulation's, with the loads in
/// `summary.json`, plus `loads.csv`, `envelope.csv` and the load figures.
pub fn loads_files(vehicle: &Vehicle, run: &LoadsRun) -> Vec<(String, Vec<u8>)> {
    let mut files = simulation_files(vehicle, &run.run);
    for (name, bytes) in &mut files {
        if name == "summary.json" {
            *bytes = serde_json::to_string_pretty(&loads_summary_json(vehicle, run))
                .unwrap_or_default()
                .into_bytes();
        }
    }
    files.push(("loads.csv".into(), loads_csv(&run.loads).into_bytes()));
    files.push((
        "envelope.csv".into(),
        envelope_rows_csv(run.envelope()).into_bytes(),
    ));
    files.extend(
        load_figures_of(vehicle, &run.loads, run.envelope())
            .into_iter()
            .map(|(n, s)| (n, s.into_bytes())),
    );
    files
}

/// Peak |value| over a set of sections and samples: (value, station m, time s).
fn peak_of<'a>(
    t: &[f64],
    sections: impl Iterator<Item = &'a SectionLoads>,
    pick: impl Fn(&SectionLoads) -> &[f64],
) -> (f64, f64, f64) {
    let mut best = (0.0, f64::NAN, f64::NAN);
    for s in sections {
        for (&tk, v) in t.iter().zip(pick(s)) {
            if v.abs() > best.0 {
                best = (v.abs(), s.x, tk);
            }
        }
    }
    best
}

/// One variant's loads in the study: label and history.
struct VariantLoads<'a> {
    label: &'a str,
    key: &'a str,
    loads: LoadHistory,
}

impl VariantLoads<'_> {
    fn core_moment(&self) -> (f64, f64, f64) {
        peak_of(&self.loads.t, self.loads.body_sections(0), |s| {
            &s.planes[0].moment
        })
    }
    fn booster_moment(&self) -> (f64, f64, f64) {
        peak_of(
            &self.loads.t,
            self.loads.sections.iter().filter(|s| s.body > 0),
            |s| &s.planes[0].moment,
        )
    }
    fn core_shear(&self) -> (f64, f64, f64) {
        peak_of(&self.loads.t, self.loads.body_sections(0), |s| {
            &s.planes[0].shear
        })
    }
    /// Largest |lateral force| over the connections: (value N, connection name).
    fn connection_force(&self) -> (f64, String) {
        self.loads
            .connections
            .iter()
            .map(|c| {
                let p = c.planes[0]
                    .force
                    .iter()
                    .fold(0.0_f64, |m, v| m.max(v.abs()));
                (p, c.name.clone())
            })
            .fold((0.0, String::new()), |a, b| if b.0 > a.0 { b } else { a })
    }
}

/// The envelope over the variants: per body the largest |M| and |V|, per connection the largest
/// |lateral force|, with the variant that gives it (table rows).
fn variant_envelope(vehicle: &Vehicle, runs: &[VariantLoads]) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let largest = |f: &dyn Fn(&VariantLoads) -> (f64, String)| {
        runs.iter()
            .map(|r| (f(r), r.label))
            .fold(((0.0, String::new()), ""), |a, b| {
                if b.0 .0 > a.0 .0 {
                    b
                } else {
                    a
                }
            })
    };
    for (b, body) in vehicle.bodies.iter().enumerate() {
        for (what, unit, pick) in [
            (
                "|M|",
                "N m",
                (|s: &SectionLoads| s.planes[0].moment.as_slice()) as fn(&SectionLoads) -> &[f64],
            ),
            ("|V|", "N", |s: &SectionLoads| s.planes[0].shear.as_slice()),
        ] {
            let ((value, at), label) = largest(&|r| {
                let (v, x, t) = peak_of(&r.loads.t, r.loads.body_sections(b), pick);
                (v, format!("at {x:.2} m, {t:.3} s"))
            });
            rows.push(vec![
                body.name.clone(),
                format!("{what} ({unit})"),
                format!("{value:.4e} {at}"),
                label.to_string(),
            ]);
        }
    }
    let names: Vec<String> = runs
        .first()
        .map(|r| r.loads.connections.iter().map(|c| c.name.clone()).collect())
        .unwrap_or_default();
    for (j, name) in names.iter().enumerate() {
        let ((value, _), label) = largest(&|r| {
            let c = &r.loads.connections[j];
            (
                c.planes[0]
                    .force
                    .iter()
                    .fold(0.0_f64, |m, v| m.max(v.abs())),
                String::new(),
            )
        });
        rows.push(vec![
            format!("connection {name}"),
            "|lateral force| (N)".to_string(),
            format!("{value:.4e}"),
            label.to_string(),
        ]);
    }
    rows
}

/// The comparisons of the study's loads section: (question, baseline key, variant key).
const LOAD_QUESTIONS: [(&str, &str, &str); 4] = [
    (
        "multi-beam instead of single-beam",
        "single_rigid",
        "multi_rigid",
    ),
    ("slosh on", "multi_rigid", "multi_rigid_slosh"),
    ("elastic connections", "multi_rigid", "multi_elastic"),
    (
        "elastic connections, with slosh",
        "multi_rigid_slosh",
        "multi_elastic_slosh",
    ),
];

/// The study's loads section from every variant's (label, key, loads), the loads recovered from the
/// study's own simulation of the variant at the default stations: a table of the peak loads, the
/// changes the paper's modelling choices make to the peak bending moments and connection forces, and
/// the moment envelope of the core per variant.
pub fn study_loads_section<'a>(
    vehicle: &Vehicle,
    variants: impl IntoIterator<Item = (&'a str, &'a str, LoadHistory)>,
) -> clusterflex_report::document::Section {
    use clusterflex_report::document::{Block, Section};
    let runs: Vec<VariantLoads> = variants
        .into_iter()
        .map(|(label, key, loads)| VariantLoads { label, key, loads })
        .collect();
    let at = |(v, x, t): (f64, f64, f64)| format!("{v:.4e} at {x:.2} m, {t:.3} s");
    let rows = runs
        .iter()
        .map(|r| {
            let (force, name) = r.connection_force();
            vec![
                r.label.to_string(),
                at(r.core_moment()),
                at(r.booster_moment()),
                at(r.core_shear()),
                format!("{force:.4e} ({name})"),
            ]
        })
        .collect();
    let find = |key: &str| runs.iter().find(|r| r.key == key);
    let change = |a: f64, b: f64| {
        if a > 0.0 {
            format!("{:+.1} %", (b / a - 1.0) * 100.0)
        } else {
            "–".into()
        }
    };
    let changes = LOAD_QUESTIONS
        .iter()
        .filter_map(|&(question, base, variant)| {
            let (b, v) = (find(base)?, find(variant)?);
            Some(vec![
                question.to_string(),
                b.label.to_string(),
                v.label.to_string(),
                change(b.core_moment().0, v.core_moment().0),
                change(b.booster_moment().0, v.booster_moment().0),
                change(b.connection_force().0, v.connection_force().0),
            ])
        })
        .collect();
    let series = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let env = r.loads.envelope();
            let core: Vec<&EnvelopeRow> = env.iter().filter(|e| e.body == 0).collect();
            Series {
                label: r.label.to_string(),
                x: core.iter().map(|e| e.x).collect(),
                y: core
                    .iter()
                    .map(|e| e.moment[0].max.abs().max(e.moment[0].min.abs()))
                    .collect(),
                style: alternate(k),
            }
        })
        .collect();
    let envelope_rows = variant_envelope(vehicle, &runs);
    let figure = Figure {
        title: format!(
            "{}: peak |bending moment| along the core per variant",
            vehicle.name
        ),
        x_label: "core station (m)".into(),
        y_label: "peak |M| (N m)".into(),
        series,
        ..Default::default()
    };
    Section {
        heading: "Loads: bending moment, shear and connection forces".to_string(),
        blocks: vec![
            Block::Paragraph(
                "The paper's question in loads terms: how much do the multi-beam model, slosh and elastic connections \
                 change the peak bending moment and the connection forces? Every variant is the linear model with the \
                 study's modes and scenario, its loads recovered by force summation at 20 stations per body \
                 (docs/loads.md): the pitch-plane bending moment and shear the aft part exerts on the part forward of \
                 a station, and the lateral force each booster exerts on the core through each connection, from the \
                 booster's balance."
                    .to_string(),
            ),
            Block::Table {
                header: [
                    "variant",
                    "peak |M| core (N m)",
                    "peak |M| boosters (N m)",
                    "peak |V| core (N)",
                    "peak |connection force| (N)",
                ]
                .iter()
                .map(|h| h.to_string())
                .collect(),
                rows,
            },
            Block::Table {
                header: [
                    "modelling choice",
                    "baseline",
                    "variant",
                    "core moment change",
                    "booster moment change",
                    "connection force change",
                ]
                .iter()
                .map(|h| h.to_string())
                .collect(),
                rows: changes,
            },
            Block::Paragraph(
                "The envelope over the variants: the largest load of each kind on each body (or in each \
                 connection) over every variant, where and when, and the variant that gives it."
                    .to_string(),
            ),
            Block::Table {
                header: ["body or connection", "load", "envelope", "driven by"]
                    .iter()
                    .map(|h| h.to_string())
                    .collect(),
                rows: envelope_rows,
            },
            Block::Figure {
                name: "loads_core_moment".to_string(),
                svg: figure_svg(&figure),
                caption: "Peak |bending moment| over the run at every load station of the core, per variant."
                    .to_string(),
            },
        ],
    }
}
