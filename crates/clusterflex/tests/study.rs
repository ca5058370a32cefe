//! The whole study on RV-1 and on XV-2 (other names, lengths, connection types and tank shapes): it finishes,
//! every figure has data for every body, tank and connection it names, every table row is filled, metrics.json
//! validates against its schema, and the report renders in headless Chromium.

use clusterflex::model::parse_vehicle;
use clusterflex::model::Vehicle;
use clusterflex::report::document::Block;
use clusterflex::report::metrics::{signal_metrics, vibration_band_signal, SignalMetrics};
use clusterflex::report::schema::validate_metrics;
use clusterflex::report::write::write_tree;
use clusterflex::study::{
    excitation_figure_name, output_finding, run_study, study_files, study_report, Bodies, Outputs,
    Provenance, StudyRun, COMPARISONS, LIGHT_DAMPING, PAPER_FORMULATION_VARIANTS,
    SLOSH_PERIODS_AFTER_EXCITATION, STRUCTURAL_EXCITATIONS, STUDY_N_MODES, VARIANTS,
};
use clusterflex_test_support::browser::{non_white_fraction, screenshot_html, ScreenshotOptions};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterflex-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn rv1_study_produces_every_figure_table_and_valid_metrics_and_renders() {
    let study = check_study(include_str!("../../../examples/rv1.toml"), "rv1.toml");
    // RV-1: slowest slosh mode 0.389 Hz (upper LOX), gust over at 1.5 s: 1.5 + 5 / 0.389 = 14.4, so 15 s.
    assert_eq!(study.duration.duration, 15.0);
}

#[test]
fn xv2_study_takes_its_bodies_and_connections_from_the_vehicle_and_renders() {
    check_study(include_str!("../../../examples/xv2.toml"), "xv2.toml");
}

/// Metrics of `amplitude(t) sin(2π 1.3 t)` over 10 s at 1 ms.
fn oscillation(amplitude: impl Fn(f64) -> f64) -> SignalMetrics {
    let t: Vec<f64> = (0..=10_000).map(|i| i as f64 * 1e-3).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| amplitude(t) * (std::f64::consts::TAU * 1.3 * t).sin())
        .collect();
    signal_metrics(&t, &y).unwrap()
}

#[test]
fn a_finding_says_when_a_response_is_still_growing_at_the_end_of_the_record() {
    // Decaying by 3.8 % per period (e^(−0.05/1.3)) vs building up with a 4 s lag: at 10 s the envelope
    // 1 − e^(−t/4) = 0.92 still rises by about 2 % per period, over the flag's 1 % tolerance.
    let decaying = oscillation(|t| (-0.05 * t).exp());
    let building = oscillation(|t| 1.0 - (-t / 4.0).exp());
    assert_eq!(
        (decaying.envelope_growing, building.envelope_growing),
        (Some(false), Some(true))
    );
    let unfinished = "still growing when the 10 s record ends";
    let steady = output_finding("m", Some(&decaying), &decaying, 10.0);
    assert!(!steady.contains("growing"), "{steady}");
    let variant = output_finding("m", Some(&decaying), &building, 10.0);
    assert!(variant.starts_with("peak absolute value"), "{variant}");
    assert!(
        variant.contains(&format!("the variant is {unfinished}")),
        "{variant}"
    );
    let baseline = output_finding("m", Some(&building), &decaying, 10.0);
    assert!(
        baseline.contains(&format!("the baseline is {unfinished}")),
        "{baseline}"
    );
    let both = output_finding("m", Some(&building), &building, 10.0);
    assert!(both.starts_with("about the same"), "{both}");
    assert!(
        both.contains(&format!("baseline and variant are {unfinished}")),
        "{both}"
    );
    let pinned = output_finding("m", None, &building, 10.0);
    assert!(
        pinned.contains("rigid") && pinned.contains(&format!("the variant is {unfinished}")),
        "{pinned}"
    );
}

/// The outputs each comparison must show on `vehicle`: channel names, in vehicle order.
fn expected_outputs(vehicle: &Vehicle, outputs: Outputs) -> Vec<String> {
    let cell = |name: &str| name.split_whitespace().collect::<Vec<_>>().join("_");
    match outputs {
        Outputs::Vertex(Bodies::Core) => vec![format!("vertex_{}", cell(&vehicle.core().name))],
        Outputs::Vertex(Bodies::All) => vehicle
            .bodies
            .iter()
            .map(|b| format!("vertex_{}", cell(&b.name)))
            .collect(),
        Outputs::Slosh => vehicle
            .bodies
            .iter()
            .flat_map(|b| {
                b.tanks
                    .iter()
                    .map(move |t| format!("slosh_{}_{}_1", cell(&b.name), cell(&t.name)))
            })
            .collect(),
        Outputs::Connections => vehicle
            .connections
            .iter()
            .filter(|c| c.lateral_stiffness.is_some())
            .map(|c| format!("connection_{}", cell(&c.name)))
            .collect(),
        Outputs::MostDeflectedConnection => Vec::new(),
    }
}

/// Every comparison names every body, tank or elastic connection of the vehicle, and its figure has a panel
/// for each; every table cell of the report is filled.
/// The paper-formulation section: the core's and each booster's component modes apart, and the coupled
/// system from them beside the finite-element chord model's, agreeing to the table's 3 decimals in the first
/// four modes (the truncation error at N = 64, M = 32 is below 4e-6 relative on RV-1, docs/component-modes.md)
/// and never below it (a Ritz basis).
fn check_paper_formulation(vehicle: &Vehicle, study: &StudyRun) {
    let report = study_report(vehicle, study, &provenance(vehicle));
    let section = report
        .sections
        .iter()
        .find(|s| s.heading.starts_with("The paper's formulation"))
        .expect("a paper-formulation section");
    let Some(Block::Table { header, rows }) = section
        .blocks
        .iter()
        .find(|b| matches!(b, Block::Table { .. }))
    else {
        panic!("{}: no table", section.heading);
    };
    assert_eq!(
        header.len(),
        2 + (vehicle.bodies.len() - 1) + 2,
        "{header:?}"
    );
    let hz = |cell: &str| cell.parse::<f64>().unwrap_or_else(|_| panic!("{cell}"));
    for row in rows.iter().take(4) {
        let (component, global) = (hz(&row[row.len() - 2]), hz(&row[row.len() - 1]));
        assert!(hz(&row[1]) > 0.0 && hz(&row[2]) > 0.0, "{row:?}");
        assert!(
            component >= global && component - global <= 1.5e-3,
            "{row:?}"
        );
    }
    assert!(section
        .blocks
        .iter()
        .any(|b| matches!(b, Block::Figure { name, .. } if name == "fig4_component_modes")));
}

fn check_names_and_tables(vehicle: &Vehicle, study: &StudyRun) {
    let report = study_report(vehicle, study, &provenance(vehicle));
    for (spec, c) in COMPARISONS.iter().zip(&study.metrics.comparisons) {
        let got: Vec<&str> = c.outputs.iter().map(|o| o.output.as_str()).collect();
        if spec.outputs == Outputs::MostDeflectedConnection {
            assert_eq!(got.len(), 1, "{}: one connection", c.figure);
            assert!(got[0].starts_with("connection_"), "{}: {got:?}", c.figure);
        } else {
            assert_eq!(got, expected_outputs(vehicle, spec.outputs), "{}", c.figure);
        }
        let section = report
            .sections
            .iter()
            .find(|s| s.heading.starts_with(&format!("{}:", c.figure)))
            .expect("a section per comparison");
        let svg = section
            .blocks
            .iter()
            .find_map(|b| match b {
                Block::Figure { svg, .. } => Some(svg),
                _ => None,
            })
            .expect("a figure per comparison");
        for name in &got {
            assert!(
                svg.contains(&format!(">{name}<")),
                "{}: no panel for {name}",
                c.figure
            );
        }
    }
    for section in &report.sections {
        for block in &section.blocks {
            if let Block::Table { header, rows } = block {
                assert!(!rows.is_empty(), "{}: empty table", section.heading);
                for row in rows {
                    assert_eq!(row.len(), header.len(), "{}: short row", section.heading);
                    assert!(
                        row.iter().all(|cell| !cell.trim().is_empty()),
                        "{}: empty cell in {row:?}",
                        section.heading
                    );
                }
            }
        }
    }
}

/// The record is long enough for the slowest slosh mode, and every finding leads with the peak absolute value.
fn check_duration_and_findings(study: &StudyRun) {
    let d = &study.duration;
    let f = d.slowest_slosh_hz.expect("both vehicles have tanks");
    assert!(d.duration >= d.file_duration);
    assert!(d.duration >= d.excitation_end + SLOSH_PERIODS_AFTER_EXCITATION / f);
    assert!(
        d.duration < d.excitation_end + SLOSH_PERIODS_AFTER_EXCITATION / f + 1.0
            || d.duration == d.file_duration
    );
    for run in &study.runs {
        assert_eq!(run.scenario.duration, d.duration);
        let t_end = *run.response.t.last().unwrap();
        assert!((t_end - d.duration).abs() < 1e-9, "{t_end}");
    }
    for c in &study.metrics.comparisons {
        for o in &c.outputs {
            assert!(
                ["peak absolute value", "about the same", "not comparable"]
                    .iter()
                    .any(|lead| o.finding.starts_with(lead)),
                "{} {}: {}",
                c.figure,
                o.output,
                o.finding
            );
            // Every structural output also reports its vibration band, with the cut-off from the poles;
            // slosh displacements do not.
            let is_slosh = o.output.starts_with("slosh_");
            assert_eq!(
                o.finding.contains("vibration band (above "),
                !is_slosh,
                "{} {}: {}",
                c.figure,
                o.output,
                o.finding
            );
        }
    }
    // Each variant's cut-off lies between its slow poles and its first bending pole (RV-1: 2.1–2.2 Hz).
    for band in &study.bands {
        assert!(
            band.cutoff_hz > 0.0 && band.first_bending_damping > 0.0,
            "{band:?}"
        );
    }
}

/// Every comparison again under each structural excitation; every structural output has its vibration
/// band as fields (cut-off from the poles, peaks, dominant frequencies, the light-damping flag), slosh none;
/// and the fields respond to the excitation: an impulse makes the vertex response vibration, a gust mostly not.
fn check_vibration_metrics(study: &StudyRun) {
    let names: Vec<&str> = study
        .metrics
        .excitations
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(names, ["gimbal_pulse", "force_impulse"]);
    assert!(study.metrics.excitations[0].description.contains(" rad "));
    assert!(study.metrics.excitations[1].description.contains(" N s)"));
    let sets = std::iter::once(&study.metrics.comparisons)
        .chain(study.metrics.excitations.iter().map(|e| &e.comparisons));
    for comparisons in sets {
        assert_eq!(comparisons.len(), COMPARISONS.len());
        for (c, o) in comparisons
            .iter()
            .flat_map(|c| c.outputs.iter().map(move |o| (c, o)))
        {
            let is_slosh = o.output.starts_with("slosh_");
            assert_eq!(
                o.vibration.is_some(),
                !is_slosh,
                "{} {}",
                c.figure,
                o.output
            );
            let Some(v) = &o.vibration else { continue };
            assert_eq!(o.unit, "m", "{} {}", c.figure, o.output);
            assert!(v.cutoff_hz > 0.0 && v.variant_peak > 0.0, "{v:?}");
            assert_eq!(v.lightly_damped, v.first_bending_damping < LIGHT_DAMPING);
            if let Some(f) = v.variant_dominant_frequency_hz {
                assert!(f > v.cutoff_hz, "{} {}: {f} Hz", c.figure, o.output);
            }
        }
    }
    // fig5b's variant (multi-beam, rigid, no slosh) core vertex: the share of the record that is vibration.
    let share = |comparisons: &[clusterflex::report::schema::ComparisonRecord]| {
        let o = &comparisons
            .iter()
            .find(|c| c.figure == "fig5b")
            .expect("fig5b")
            .outputs[0];
        let whole = o.variant.max.abs().max(o.variant.min.abs());
        o.vibration.as_ref().expect("vibration").variant_peak / whole
    };
    let gust = share(&study.metrics.comparisons);
    let impulse = share(&study.metrics.excitations[1].comparisons);
    // RV-1: 0.04 under the gust, 0.96 under the force impulse.
    assert!(impulse > 0.5 && impulse > 5.0 * gust, "{gust} {impulse}");
}

/// metrics.json carries the vibration band as fields with their units in the names.
/// The structural excitations' data and figures: `data/<excitation>_<variant>.csv` for every variant, whose
/// columns parse and hold the run's samples, so that each comparison output's column has the whole-record
/// maximum and minimum metrics.json gives, and its vibration band the peak it gives; `figures/<excitation>_
/// <figure>.svg` for every comparison with outputs, each inlined in report.html with a caption naming the
/// data. Returns the number of such figures.
fn check_excitation_files(study: &StudyRun, files: &[(String, Vec<u8>)], html: &str) -> usize {
    let file = |name: &str| {
        files
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("missing {name}"))
    };
    let mut n_figures = 0;
    for (record, (_, runs)) in study.metrics.excitations.iter().zip(&study.excited) {
        let columns: Vec<Vec<Vec<f64>>> = VARIANTS
            .iter()
            .zip(runs)
            .map(|(v, run)| {
                let name = format!("data/{}_{}.csv", record.name, v.key);
                let mut reader = csv::Reader::from_reader(file(&name).1.as_slice());
                let header = reader.headers().unwrap().clone();
                assert_eq!(header.len(), 1 + run.response.channels.len(), "{name}");
                let rows: Vec<Vec<f64>> = reader
                    .records()
                    .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
                    .collect();
                assert_eq!(rows.len(), run.response.t.len(), "{name}");
                (0..header.len())
                    .map(|j| rows.iter().map(|r| r[j]).collect())
                    .collect()
            })
            .collect();
        for (spec, c) in COMPARISONS.iter().zip(&record.comparisons) {
            if c.outputs.is_empty() {
                continue;
            }
            let figure = excitation_figure_name(record, spec);
            let path = format!("figures/{figure}.svg");
            let svg = std::str::from_utf8(&file(&path).1).unwrap();
            // report.html inlines it without the namespace attribute; report.md links the file.
            let inline = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
            assert!(html.contains(inline.trim()), "{figure} inline");
            let markdown = std::str::from_utf8(&file("report.md").1).unwrap();
            assert!(
                markdown.contains(&format!("({path})")),
                "{figure} in report.md"
            );
            n_figures += 1;
            let variant = VARIANTS.iter().position(|v| v.key == spec.variant).unwrap();
            let run = &runs[variant];
            for o in &c.outputs {
                let k = run
                    .response
                    .channels
                    .iter()
                    .position(|ch| ch.name == o.output)
                    .unwrap_or_else(|| panic!("{figure}: {}", o.output));
                let y = &columns[variant][1 + k];
                let max = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let min = y.iter().copied().fold(f64::INFINITY, f64::min);
                // The CSV writes each sample exactly ({:?} round-trips), so the extremes are equal.
                assert_eq!(
                    (max, min),
                    (o.variant.max, o.variant.min),
                    "{figure} {}",
                    o.output
                );
                if let Some(v) = &o.vibration {
                    let band = vibration_band_signal(&columns[variant][0], y, v.cutoff_hz).unwrap();
                    let peak = band.iter().fold(0.0f64, |p, x| p.max(x.abs()));
                    assert_eq!(peak, v.variant_peak, "{figure} {}", o.output);
                }
            }
        }
        assert!(html.contains(&format!("data/{}_&lt;variant&gt;.csv", record.name)));
    }
    n_figures
}

fn check_vibration_json(json: &serde_json::Value) {
    let output = &json["excitations"][1]["comparisons"][0]["outputs"][0];
    assert_eq!(output["unit"], "m");
    for field in [
        "cutoff_hz",
        "variant_peak",
        "variant_dominant_frequency_hz",
        "lightly_damped",
    ] {
        assert!(!output["vibration"][field].is_null(), "{field}: {output}");
    }
}

/// A stand-in for the provenance the CLI records (its own test checks the real one).
/// The comparisons in the paper's formulation: every comparison under the scenario and each structural
/// excitation; the single-beam runs shared with clusterflex's formulation (Fig. 5's core-only baseline
/// bit-equal); the multi-beam ones the chord kinematics' (the study's multi-rigid run within 1e-4 of the
/// vertex peaks of the finite-element chord model's run, the component-mode truncation at N = 64, M = 32,
/// tests/formulation.rs; more than 1e-2 from the pinned run, so the test could fail), with their data files.
fn check_paper_runs(vehicle: &Vehicle, study: &StudyRun) {
    let paper = study.paper.as_ref().expect("the paper's formulation runs");
    let records = &study.metrics.paper_formulation;
    let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["scenario", "gimbal_pulse", "force_impulse"]);
    assert_eq!(records.len(), 1 + STRUCTURAL_EXCITATIONS);
    for r in records {
        assert_eq!(r.comparisons.len(), COMPARISONS.len(), "{}", r.name);
    }
    let fig5 = |c: &[clusterflex::report::schema::ComparisonRecord]| c[0].outputs[0].clone();
    let (ours, theirs) = (
        fig5(&study.metrics.comparisons),
        fig5(&records[0].comparisons),
    );
    assert_eq!(
        ours.baseline, theirs.baseline,
        "the core-only run is shared"
    );
    assert!(theirs.variant.ne(&ours.variant));
    assert!(records[0].comparisons[0]
        .variant
        .contains("the paper's formulation"));
    let k = VARIANTS
        .iter()
        .position(|v| v.key == "multi_rigid")
        .unwrap();
    // The paper's own runs are the multi-beam variants', in VARIANTS order.
    let k_paper = VARIANTS[..k]
        .iter()
        .filter(|v| v.kind == clusterflex::dynamics::BeamModelKind::Multi)
        .count();
    let chord_fe = clusterflex::simulate::run_simulation(
        vehicle,
        &clusterflex::simulate::SimulateRequest {
            options: clusterflex::dynamics::DynamicsOptions {
                connection: Some(clusterflex::dynamics::ConnectionKind::Rigid),
                kinematics: Some(clusterflex::model::BoosterKinematics::Chord),
                slosh: false,
                n_modes: STUDY_N_MODES,
                ..clusterflex::dynamics::DynamicsOptions::for_vehicle(vehicle)
            },
            solver: clusterflex::simulate::Solver::Linear,
            duration: Some(study.duration.duration),
        },
    )
    .unwrap();
    let difference = |a: &clusterflex::dynamics::TimeResponse| {
        vehicle
            .bodies
            .iter()
            .map(|b| {
                let name = format!(
                    "vertex_{}",
                    b.name.split_whitespace().collect::<Vec<_>>().join("_")
                );
                let (x, y) = (
                    chord_fe.response.channel(&name).unwrap(),
                    a.channel(&name).unwrap(),
                );
                let peak = x.values.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
                let diff = x
                    .values
                    .iter()
                    .zip(&y.values)
                    .fold(0.0, |m: f64, (p, q)| m.max((p - q).abs()));
                diff / peak
            })
            .fold(0.0, f64::max)
    };
    let (to_paper, to_pinned) = (
        difference(&paper.runs[k_paper].response),
        difference(&study.runs[k].response),
    );
    println!("{}: multi-rigid vertex vs the FE chord model: paper run {to_paper:e}, pinned run {to_pinned:e}", vehicle.name);
    assert!(to_paper < 1e-4, "{to_paper}");
    assert!(to_pinned > 1e-2, "{to_pinned}");
    let files = study_files(vehicle, study, &provenance(vehicle));
    for v in VARIANTS
        .iter()
        .filter(|v| v.kind == clusterflex::dynamics::BeamModelKind::Multi)
    {
        let name = format!("data/paper_{}.csv", v.key);
        assert!(files.iter().any(|f| f.0 == name), "missing {name}");
    }
}

fn provenance(vehicle: &Vehicle) -> Provenance {
    Provenance {
        file_name: format!("{}.toml", vehicle.name),
        sha256: "0".repeat(64),
        program: "clusterflex test".to_string(),
        command_line: "cargo test".to_string(),
    }
}

fn check_study(text: &str, file: &str) -> StudyRun {
    let vehicle = parse_vehicle(text, file).unwrap();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let study = run_study(&vehicle, &|_, _| {
        calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    })
    .expect("the study runs");
    assert_eq!(
        calls.into_inner(),
        VARIANTS.len() + 4 + 2 + PAPER_FORMULATION_VARIANTS,
        "progress is reported once per run"
    );

    // Every comparison has outputs with non-degenerate variant signals.
    assert_eq!(study.metrics.comparisons.len(), COMPARISONS.len());
    for c in &study.metrics.comparisons {
        assert!(!c.outputs.is_empty(), "{}: no outputs", c.figure);
        for o in &c.outputs {
            assert!(
                o.variant.peak_to_peak > 0.0,
                "{} {}: flat variant signal",
                c.figure,
                o.output
            );
            assert!(!o.finding.is_empty());
        }
    }
    assert!(
        study.metrics.modes.len() >= 4,
        "Table 1 has at least four modes"
    );
    check_names_and_tables(&vehicle, &study);
    check_paper_formulation(&vehicle, &study);
    check_duration_and_findings(&study);
    check_vibration_metrics(&study);
    check_paper_runs(&vehicle, &study);

    let json = serde_json::to_value(&study.metrics).unwrap();
    check_vibration_json(&json);
    validate_metrics(&json).expect("metrics.json validates against its schema");

    let files = study_files(&vehicle, &study, &provenance(&vehicle));
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    for required in ["report.html", "report.md", "metrics.json", "data/modes.csv"] {
        assert!(names.contains(&required), "missing {required}");
    }
    for spec in COMPARISONS {
        let svg = format!("figures/{}.svg", spec.figure);
        assert!(names.contains(&svg.as_str()), "missing {svg}");
    }
    for v in VARIANTS {
        assert!(
            names.contains(&format!("data/{}.csv", v.key).as_str()),
            "missing data for {}",
            v.key
        );
    }
    for (name, bytes) in &files {
        assert!(bytes.len() > 100, "{name} is (nearly) empty");
        let text = String::from_utf8_lossy(bytes);
        assert!(!text.contains("NaN"), "{name} contains NaN");
    }
    let html = String::from_utf8(
        files
            .iter()
            .find(|f| f.0 == "report.html")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    // One inline SVG per comparison, the two mode-shape figures, the component modes (the paper's
    // formulation), Bode and Nichols charts of two loops, the loads section's core moment envelopes, and
    // one per comparison under each structural excitation.
    let excitation_figures = check_excitation_files(&study, &files, &html);
    assert_eq!(
        html.matches("<svg").count(),
        COMPARISONS.len() + 2 + 1 + 4 + 1 + excitation_figures
    );
    assert!(names.contains(&"figures/loads_core_moment.svg"));
    assert_eq!(study.margins.len(), 2);
    for name in [
        "margins_bode_multi_rigid_slosh",
        "margins_nichols_multi_elastic_slosh",
    ] {
        assert!(
            names.contains(&format!("figures/{name}.svg").as_str()),
            "missing {name}"
        );
    }
    assert!(html.matches("<table").count() > COMPARISONS.len());

    let dir = temp_dir(&format!("study-{file}"));
    write_tree(&dir, &files, false).unwrap();
    let png = dir.join("screenshot.png");
    let options = ScreenshotOptions {
        height_px: 4000,
        ..ScreenshotOptions::default()
    };
    screenshot_html(&dir.join("report.html"), &png, &options)
        .expect("headless Chromium renders the report");
    let ink = non_white_fraction(&png).unwrap();
    // A blank page measures below 1e-4 (the report crate's test); text, tables and plots cover a few per cent.
    assert!(ink > 0.01, "screenshot is nearly blank: {ink}");
    let _ = std::fs::remove_dir_all(&dir);
    study
}
