//! The whole study on RV-1: it finishes, every figure and table is there and non-empty, metrics.json
//! validates against its schema, and the report renders in headless Chromium.

use clusterflex::model::parse_vehicle;
use clusterflex::report::browser::{non_white_fraction, screenshot_html, ScreenshotOptions};
use clusterflex::report::schema::validate_metrics;
use clusterflex::report::write::write_tree;
use clusterflex::study::{run_study, study_files, COMPARISONS, VARIANTS};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clusterflex-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn rv1_study_produces_every_figure_table_and_valid_metrics_and_renders() {
    let vehicle = parse_vehicle(include_str!("../../../examples/rv1.toml"), "rv1.toml").unwrap();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let study = run_study(&vehicle, &|_, _| {
        calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    })
    .expect("the study runs");
    assert_eq!(
        calls.into_inner(),
        VARIANTS.len() + 3 + 2,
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

    let json = serde_json::to_value(&study.metrics).unwrap();
    validate_metrics(&json).expect("metrics.json validates against its schema");

    let files = study_files(&vehicle, &study);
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
    // One inline SVG per comparison, the two mode-shape figures, Bode and Nichols charts of two loops,
    // and the loads section's core moment envelopes.
    assert_eq!(html.matches("<svg").count(), COMPARISONS.len() + 2 + 4 + 1);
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

    let dir = temp_dir("study");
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
}
