//! SVG figures: well-formed, labelled, NaN-free, peaks kept by decimation.
use clusterflex_report::figure::{
    decimate_min_max, figure_svg, panel_figure_svg, Figure, PanelFigure, Series, Style,
};

fn series(label: &str, x: Vec<f64>, y: Vec<f64>, style: Style) -> Series {
    Series {
        label: label.into(),
        x,
        y,
        style,
    }
}

fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").to_string())
        .collect()
}

/// Polyline vertices (px) of the `idx`-th polyline.
fn polyline(doc: &roxmltree::Document, idx: usize) -> Vec<(f64, f64)> {
    let node = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .nth(idx)
        .expect("polyline");
    node.attribute("points")
        .unwrap()
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

#[track_caller]
fn check_well_formed(svg: &str) -> roxmltree::Document<'_> {
    assert!(
        !svg.contains("NaN") && !svg.contains("inf"),
        "non-finite number in SVG"
    );
    roxmltree::Document::parse(svg).expect("well-formed XML")
}

#[test]
fn figure_has_title_labels_ticks_and_legend() {
    let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
    let figure = Figure {
        title: "Core vertex <displacement> & more".into(),
        x_label: "time (s)".into(),
        y_label: "displacement (m)".into(),
        series: vec![
            series(
                "single beam",
                t.clone(),
                t.iter().map(|t| t.sin()).collect(),
                Style::Solid,
            ),
            series(
                "multi-beam",
                t.clone(),
                t.iter().map(|t| 0.8 * t.cos()).collect(),
                Style::Dashed,
            ),
        ],
    };
    let svg = figure_svg(&figure);
    let doc = check_well_formed(&svg);
    let texts = texts(&doc);
    for expected in [
        "Core vertex <displacement> & more",
        "time (s)",
        "displacement (m)",
        "single beam",
        "multi-beam",
    ] {
        assert!(
            texts.iter().any(|t| t == expected),
            "missing text {expected:?} in {texts:?}"
        );
    }
    // Heckbert's nice numbers for 0..10 with ~7 ticks: steps of 2.
    for tick in ["0", "2", "4", "6", "8", "10"] {
        assert!(texts.iter().any(|t| t == tick), "missing x tick {tick}");
    }
    assert_eq!(svg, figure_svg(&figure), "output must be deterministic");
}

#[test]
fn non_finite_constant_single_point_and_empty_series_are_safe() {
    let figure = Figure {
        title: "edge cases".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        series: vec![
            series(
                "with gaps",
                vec![0.0, 1.0, 2.0, 3.0, 4.0],
                vec![1.0, f64::NAN, 2.0, f64::INFINITY, 3.0],
                Style::Solid,
            ),
            series("constant", vec![0.0, 4.0], vec![2.0, 2.0], Style::Dotted),
            series("one point", vec![2.0], vec![2.5], Style::Markers),
            series(
                "nothing",
                vec![f64::NAN],
                vec![1.0],
                Style::SolidWithMarkers,
            ),
        ],
    };
    let svg = figure_svg(&figure);
    let doc = check_well_formed(&svg);
    assert!(texts(&doc).iter().any(|t| t == "nothing (no finite data)"));
    let only_constant = Figure {
        series: vec![series("c", vec![1.0; 3], vec![-7.0; 3], Style::Solid)],
        ..figure.clone()
    };
    check_well_formed(&figure_svg(&only_constant));
    check_well_formed(&figure_svg(&Figure::default()));
}

#[test]
fn small_values_get_a_power_of_ten_factor() {
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|x| 3e-5 * (0.3 * x).sin()).collect();
    let figure = Figure {
        title: "small".into(),
        x_label: "t (s)".into(),
        y_label: "q (m)".into(),
        series: vec![series("q", x, y, Style::Solid)],
    };
    let svg = figure_svg(&figure);
    assert!(texts(&check_well_formed(&svg)).iter().any(|t| t == "×10⁻⁵"));
}

#[test]
fn decimation_keeps_the_global_maximum_and_minimum() {
    let n_points = 10_000;
    let x: Vec<f64> = (0..n_points).map(|i| i as f64 * 1e-3).collect();
    let mut y: Vec<f64> = x.iter().map(|t| (40.0 * t).sin() * 0.5).collect();
    y[4321] = 3.0; // one-sample spike up
    y[7777] = -2.0; // and down
    let points: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    let kept = decimate_min_max(&points, (0.0, 10.0), 600);
    assert!(kept.len() <= 4 * 600 && kept.len() < n_points);
    assert!(kept.contains(&(x[4321], 3.0)) && kept.contains(&(x[7777], -2.0)));
    // In the SVG: the decimated curve reaches the pixel rows of flat reference lines at the extremes.
    let figure = Figure {
        title: "spikes".into(),
        x_label: "t (s)".into(),
        y_label: "y (m)".into(),
        series: vec![
            series("signal", x.clone(), y, Style::Solid),
            series("max", vec![0.0, 10.0], vec![3.0, 3.0], Style::Dashed),
            series("min", vec![0.0, 10.0], vec![-2.0, -2.0], Style::Dashed),
        ],
    };
    let svg = figure_svg(&figure);
    let doc = check_well_formed(&svg);
    let signal = polyline(&doc, 0);
    assert!(signal.len() <= 4 * 700, "{} vertices", signal.len());
    let top = signal.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let bottom = signal.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    // Same value, same rounding to 0.1 px: equal.
    assert_eq!(top, polyline(&doc, 1)[0].1);
    assert_eq!(bottom, polyline(&doc, 2)[0].1);
}

#[test]
fn panel_figure_holds_every_panel() {
    let x: Vec<f64> = (0..=20).map(|i| i as f64).collect();
    let panels: Vec<Figure> = (1..=4)
        .map(|mode| Figure {
            title: format!("mode {mode}"),
            x_label: "station (m)".into(),
            y_label: "shape (1)".into(),
            series: vec![
                series(
                    "core",
                    x.clone(),
                    x.iter().map(|x| (mode as f64 * x / 7.0).sin()).collect(),
                    Style::SolidWithMarkers,
                ),
                series(
                    "booster",
                    x.clone(),
                    x.iter().map(|x| (mode as f64 * x / 6.0).cos()).collect(),
                    Style::Dashed,
                ),
            ],
        })
        .collect();
    let svg = panel_figure_svg(&PanelFigure {
        title: "Mode shapes".into(),
        n_columns: 2,
        panels,
    });
    let texts = texts(&check_well_formed(&svg));
    for expected in [
        "Mode shapes",
        "mode 1",
        "mode 2",
        "mode 3",
        "mode 4",
        "core",
        "booster",
        "station (m)",
    ] {
        assert!(texts.iter().any(|t| t == expected), "missing {expected}");
    }
}
