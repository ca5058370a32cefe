//! SVG figures: well-formed, labelled, NaN-free, peaks kept by decimation.
use clusterflex_report::figure::{
    decimate_min_max, figure_svg, panel_figure_svg, AxisScale, Figure, PanelFigure, Series, Style,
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
        ..Default::default()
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
        ..Default::default()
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
        ..Default::default()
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
        ..Default::default()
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
fn a_logarithmic_axis_spans_whole_decades_and_places_points_by_their_logarithm() {
    // 0.03 … 300 Hz, one point at 0 and one below 0 (not drawable on a log axis)
    let x = vec![-1.0, 0.0, 0.03, 0.3, 3.0, 30.0, 300.0];
    let y = vec![5.0, 5.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let figure = Figure {
        title: "Bode".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "gain (dB)".into(),
        series: vec![series("L", x, y, Style::Solid)],
        x_scale: AxisScale::Log10,
    };
    let svg = figure_svg(&figure);
    let doc = check_well_formed(&svg);
    let labels = texts(&doc);
    // the decades enclosing 0.03 … 300: 0.01 … 1000, labelled as plain numbers
    for tick in ["0.01", "0.1", "1", "10", "100", "1000"] {
        assert!(labels.iter().any(|t| t == tick), "missing decade {tick}");
    }
    assert!(!labels.iter().any(|t| t == "0.001" || t == "10000"));
    // the points at x ≤ 0 are dropped; the others are equally spaced (one decade apart)
    let line = polyline(&doc, 0);
    assert_eq!(line.len(), 5);
    let spacing: Vec<f64> = line.windows(2).map(|w| w[1].0 - w[0].0).collect();
    for gap in &spacing {
        // each coordinate is rounded to 0.1 px (±0.05), so a gap to ±0.1 and two gaps differ by ≤ 0.2
        assert!((gap - spacing[0]).abs() <= 0.2, "{spacing:?}");
    }
    // five decades across the plot: the first point sits log10(3) of a decade right of the left edge
    let plot = doc
        .descendants()
        .find(|n| n.has_tag_name("rect") && n.attribute("fill") == Some("none"))
        .expect("plot frame");
    let left: f64 = plot.attribute("x").unwrap().parse().unwrap();
    let decade = spacing[0];
    assert!((line[0].0 - left - 3f64.log10() * decade).abs() <= 0.15);
    // eight light grid lines per decade, at 2 … 9 × 10ⁿ
    let minor = doc
        .descendants()
        .filter(|n| n.has_tag_name("line") && n.attribute("stroke") == Some("#eeeeee"))
        .count();
    assert_eq!(minor, 5 * 8);
    // 1e-300 … 1e300, 600 decades: every 100th is labelled (7 ticks), without minor lines
    let wide = Figure {
        series: vec![series(
            "L",
            vec![1e-300, 1e300],
            vec![0.0, 1.0],
            Style::Solid,
        )],
        ..figure
    };
    let wide_svg = figure_svg(&wide);
    let wide_texts = texts(&check_well_formed(&wide_svg));
    for tick in ["10⁻³⁰⁰", "10⁻¹⁰⁰", "1", "10¹⁰⁰", "10³⁰⁰"] {
        assert!(
            wide_texts.iter().any(|t| t == tick),
            "missing decade {tick}"
        );
    }
    assert!(!wide_texts.iter().any(|t| t == "10" || t == "10⁵⁰"));
    assert!(!wide_svg.contains("#eeeeee"));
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
            ..Default::default()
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

/// The `(x, font-size)` of the text element showing `content`.
fn text_placement(doc: &roxmltree::Document, content: &str) -> (f64, f64) {
    let node = doc
        .descendants()
        .find(|n| n.has_tag_name("text") && n.text() == Some(content))
        .unwrap_or_else(|| panic!("no text {content:?}"));
    let attribute = |name: &str| node.attribute(name).unwrap().parse::<f64>().unwrap();
    (attribute("x"), attribute("font-size"))
}

#[test]
fn a_long_title_is_fitted_between_the_factor_label_and_the_right_edge() {
    let t: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
    let title = "RV-1 fig11: core and booster vertex displacement with slosh, rigid vs elastic connections, \
                 and a few more words to make it long";
    let figure = Figure {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: "displacement (m)".into(),
        // Values near 1e-3 get a ×10⁻³ factor label at the top of the left margin, beside the title.
        series: vec![series(
            "a",
            t.clone(),
            t.iter().map(|t| 1e-3 * t.sin()).collect(),
            Style::Solid,
        )],
        ..Default::default()
    };
    let svg = figure_svg(&figure);
    let doc = check_well_formed(&svg);
    let (centre, size) = text_placement(&doc, title);
    // 760 px wide, plot area from 78 px to 742 px; the title's estimated width (0.65 em per bold character,
    // the estimate the layout uses) must lie inside it, so it is neither clipped nor over the factor label.
    let half_width = 0.5 * 0.65 * size * title.chars().count() as f64;
    assert!(size < 14.0, "a long title is drawn smaller: {size}");
    assert!(centre - half_width >= 78.0 - 1e-9, "{centre} {half_width}");
    assert!(centre + half_width <= 742.0 + 1e-9, "{centre} {half_width}");
    let factor = doc
        .descendants()
        .find(|n| n.has_tag_name("text") && n.text().is_some_and(|s| s.starts_with("×10")))
        .expect("a factor label");
    let factor_end: f64 = factor.attribute("x").unwrap().parse().unwrap();
    assert_eq!(factor.attribute("text-anchor"), Some("end"));
    assert!(
        factor_end < centre - half_width,
        "the factor label ends before the title begins"
    );
    // A short title keeps the full size.
    let short = Figure {
        title: "short".into(),
        ..figure
    };
    let svg = figure_svg(&short);
    assert_eq!(text_placement(&check_well_formed(&svg), "short").1, 14.0);
}

#[test]
fn a_long_legend_label_is_wrapped_inside_its_panel_and_entries_line_up_in_columns() {
    let t: Vec<f64> = (0..=50).map(|i| i as f64 * 0.2).collect();
    let long = "single-beam with the boosters on the core line, rigid, slosh";
    let labels = [long, "multi-beam, rigid, slosh", "a", "b"];
    let panel = |title: &str| Figure {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: "displacement (m)".into(),
        series: labels
            .iter()
            .map(|label| series(label, t.clone(), t.clone(), Style::Solid))
            .collect(),
        ..Default::default()
    };
    let svg = panel_figure_svg(&PanelFigure {
        title: "two columns".into(),
        n_columns: 2,
        panels: vec![panel("left"), panel("right")],
    });
    let doc = check_well_formed(&svg);
    let width: f64 = doc
        .root_element()
        .attribute("width")
        .unwrap()
        .parse()
        .unwrap();
    let legend: Vec<(f64, f64, String)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("start"))
        .map(|n| {
            let at = |name: &str| n.attribute(name).unwrap().parse::<f64>().unwrap();
            (at("x"), at("y"), n.text().unwrap_or("").to_string())
        })
        .collect();
    // Every legend line, at the layout's estimate of 0.6 em per character (12 px font), ends inside
    // the figure: before the fix the right panel's long label ran 100 px past the edge.
    for (x, _, line) in &legend {
        let end = x + 0.6 * 12.0 * line.chars().count() as f64;
        assert!(end <= width + 1e-9, "{line:?} ends at {end} > {width}");
    }
    // The long label is split at spaces into lines whose words, rejoined, are the label.
    let right_panel_x = legend.iter().map(|(x, _, _)| *x).fold(f64::MIN, f64::max);
    let right: Vec<&(f64, f64, String)> = legend
        .iter()
        .filter(|(x, _, _)| *x == right_panel_x)
        .collect();
    let rejoined: Vec<&str> = right.iter().map(|(_, _, line)| line.as_str()).collect();
    assert!(
        rejoined.len() > labels.len(),
        "the long label wraps: {rejoined:?}"
    );
    assert_eq!(rejoined[..2].join(" "), long);
    // One column per panel here (the longest entry fills it), so the entries of each panel share
    // one x and follow each other one line apart.
    for pair in right.windows(2) {
        assert!((pair[1].1 - pair[0].1 - 18.0).abs() < 1e-9, "{pair:?}");
    }
}
