//! Line figures rendered to standalone SVG.
//!
//! The SVG is written by hand, not with `plotters`: the browser lays out the text, so no font has
//! to be embedded or measured, the output is small, plain and deterministic, and the crate needs no
//! plotting dependency. Text widths are only estimated (for the legend layout), with 0.6 em per
//! character.
//!
//! Conventions: axes span "nice" numbers (1, 2 or 5 × 10ⁿ steps) enclosing all finite data; a
//! common power of ten is factored out of tick labels as `×10ⁿ` at the axis end when the largest
//! tick is ≥ 10⁴ or < 10⁻²; non-finite points are skipped and break the line; long series are
//! decimated per pixel column keeping first, minimum, maximum and last point (peaks survive).

use crate::markup::escape;
use std::fmt::Write;

/// How a series is drawn; colours follow the series order (Okabe–Ito palette).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Solid line.
    #[default]
    Solid,
    /// Dashed line.
    Dashed,
    /// Dotted line.
    Dotted,
    /// Circles at the points, no line.
    Markers,
    /// Solid line with circles at the points.
    SolidWithMarkers,
}

/// One named curve `y(x)`; `x` and `y` have the same length (extra samples of the longer are
/// ignored), in the units of the figure's axis labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Abscissae, in the unit of the figure's `x_label`.
    pub x: Vec<f64>,
    /// Ordinates, in the unit of the figure's `y_label`.
    pub y: Vec<f64>,
    /// Line or marker style.
    pub style: Style,
}

/// How the horizontal axis maps data to position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisScale {
    /// Linear, ticks at 1, 2 or 5 × 10ⁿ steps.
    #[default]
    Linear,
    /// Logarithmic over whole decades, ticks at the powers of ten and grid lines at 2 … 9 × 10ⁿ;
    /// points with x ≤ 0 are not drawn (they break the line like non-finite ones).
    Log10,
}

/// A single plot: title, axis labels (each with its unit, e.g. `"time (s)"`) and curves.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label with unit, e.g. `"time (s)"`.
    pub x_label: String,
    /// Vertical axis label with unit, e.g. `"displacement (m)"`.
    pub y_label: String,
    /// Curves, drawn in order.
    pub series: Vec<Series>,
    /// Scale of the horizontal axis.
    pub x_scale: AxisScale,
}

/// Several plots in a grid, filled row by row, under one title.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PanelFigure {
    /// Title above the grid.
    pub title: String,
    /// Panels per row (0 is taken as 1).
    pub n_columns: usize,
    /// The panels, each with its own title, labels, series and legend.
    pub panels: Vec<Figure>,
}

/// Width of a single figure (px).
const FIGURE_WIDTH: f64 = 760.0;
/// Plot-area height of a single figure (px).
const FIGURE_PLOT_HEIGHT: f64 = 360.0;
/// Width of one panel of a [`PanelFigure`] (px).
const PANEL_WIDTH: f64 = 420.0;
/// Plot-area height of one panel (px).
const PANEL_PLOT_HEIGHT: f64 = 240.0;
const MARGIN_LEFT: f64 = 78.0;
const MARGIN_RIGHT: f64 = 18.0;
const MARGIN_TOP: f64 = 34.0;
const LEGEND_TOP: f64 = 54.0;
const LEGEND_ROW: f64 = 18.0;
const FONT_SIZE: f64 = 12.0;
const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";
/// Series one figure tells apart by colour; more repeat the palette, so split them over figures.
pub const MAX_DISTINCT_SERIES: usize = PALETTE.len();
const PALETTE: [&str; 7] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
];

/// Renders `figure` as a standalone SVG document (UTF-8 text, 760 px wide).
pub fn figure_svg(figure: &Figure) -> String {
    let height = panel_height(figure, FIGURE_WIDTH, FIGURE_PLOT_HEIGHT);
    let mut svg = svg_open(FIGURE_WIDTH, height);
    draw_panel(
        &mut svg,
        figure,
        (0.0, 0.0),
        FIGURE_WIDTH,
        FIGURE_PLOT_HEIGHT,
    );
    svg.push_str("</svg>\n");
    svg
}

/// Renders `panels` as one standalone SVG document (420 px per column, rows as tall as the
/// tallest panel).
pub fn panel_figure_svg(panels: &PanelFigure) -> String {
    let n_columns = panels.n_columns.max(1);
    let n_rows = panels.panels.len().div_ceil(n_columns).max(1);
    let row_height = panels
        .panels
        .iter()
        .map(|p| panel_height(p, PANEL_WIDTH, PANEL_PLOT_HEIGHT))
        .fold(0.0, f64::max);
    let title_height = 36.0;
    let width = PANEL_WIDTH * n_columns as f64;
    let height = title_height + row_height * n_rows as f64;
    let mut svg = svg_open(width, height);
    text(
        &mut svg,
        (width / 2.0, 24.0),
        "middle",
        fitted_font_size(&panels.title, width - 2.0 * MARGIN_RIGHT, 16.0),
        true,
        &panels.title,
    );
    for (panel_idx, panel) in panels.panels.iter().enumerate() {
        let origin = (
            PANEL_WIDTH * (panel_idx % n_columns) as f64,
            title_height + row_height * (panel_idx / n_columns) as f64,
        );
        draw_panel(&mut svg, panel, origin, PANEL_WIDTH, PANEL_PLOT_HEIGHT);
    }
    svg.push_str("</svg>\n");
    svg
}

fn svg_open(width: f64, height: f64) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" \
         viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"{FONT}\" font-size=\"{FONT_SIZE}\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n"
    )
}

/// Height (px) of a panel of the given width: title, plot area, tick labels, axis label, legend.
fn panel_height(figure: &Figure, width: f64, plot_height: f64) -> f64 {
    let n_lines = legend_layout(figure, width - MARGIN_LEFT - MARGIN_RIGHT).n_lines;
    MARGIN_TOP + plot_height + LEGEND_TOP + LEGEND_ROW * n_lines as f64 + 8.0
}

/// Width (px) of a legend entry's sample line and the gap before its label.
const LEGEND_KEY: f64 = 34.0;
/// Gap (px) between legend columns.
const LEGEND_GAP: f64 = 14.0;

/// A legend laid out under a plot: entries in a grid of equal columns (as many as fit), each label
/// wrapped at spaces into lines that fit its column, so no label runs past the figure's edge.
struct LegendLayout {
    entries: Vec<LegendEntry>,
    /// Text lines the legend spans, top to bottom.
    n_lines: usize,
}

struct LegendEntry {
    series_idx: usize,
    /// Offset (px) of the entry from the plot area's left edge.
    x: f64,
    /// The legend line the entry's first label line is on.
    line: usize,
    label: Vec<String>,
}

/// The legend of `figure` in `width` px (text widths estimated at 0.6 em per character).
fn legend_layout(figure: &Figure, width: f64) -> LegendLayout {
    let char_width = 0.6 * FONT_SIZE;
    let max_chars = (((width - LEGEND_KEY) / char_width).floor() as usize).max(1);
    let labels: Vec<Vec<String>> = figure
        .series
        .iter()
        .map(|series| wrap_words(&legend_label(series), max_chars))
        .collect();
    let longest = labels
        .iter()
        .flatten()
        .map(|line| line.chars().count())
        .max()
        .unwrap_or(0);
    let column = LEGEND_KEY + char_width * longest as f64;
    let n_columns = (((width + LEGEND_GAP) / (column + LEGEND_GAP)).floor() as usize).max(1);
    let mut entries = Vec::with_capacity(labels.len());
    let mut n_lines = 0;
    for (row_idx, row) in labels.chunks(n_columns).enumerate() {
        for (col_idx, label) in row.iter().enumerate() {
            entries.push(LegendEntry {
                series_idx: row_idx * n_columns + col_idx,
                x: col_idx as f64 * (column + LEGEND_GAP),
                line: n_lines,
                label: label.clone(),
            });
        }
        n_lines += row.iter().map(Vec::len).max().unwrap_or(0);
    }
    LegendLayout { entries, n_lines }
}

/// `text` broken at spaces into lines of at most `max_chars` characters (a longer word keeps a
/// line of its own).
fn wrap_words(text: &str, max_chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= max_chars => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

fn legend_label(series: &Series) -> String {
    if finite_points(series).next().is_none() {
        format!("{} (no finite data)", series.label)
    } else {
        series.label.clone()
    }
}

fn finite_points(series: &Series) -> impl Iterator<Item = (f64, f64)> + '_ {
    series
        .x
        .iter()
        .zip(&series.y)
        .map(|(&x, &y)| (x, y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// Pixel rectangle of a plot area and the data ranges it shows.
struct Frame {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
    x_axis: Axis,
    y_axis: Axis,
}

impl Frame {
    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + (x - self.x_axis.lo) / (self.x_axis.hi - self.x_axis.lo) * self.width,
            self.top + self.height
                - (y - self.y_axis.lo) / (self.y_axis.hi - self.y_axis.lo) * self.height,
        )
    }
}

fn draw_panel(svg: &mut String, figure: &Figure, origin: (f64, f64), width: f64, plot_height: f64) {
    // A logarithmic figure is drawn as a linear one of log₁₀ x, with decade ticks.
    let logarithmic;
    let figure = match figure.x_scale {
        AxisScale::Linear => figure,
        AxisScale::Log10 => {
            logarithmic = log10_x(figure);
            &logarithmic
        }
    };
    let (x_range, y_range) = data_ranges(figure);
    let frame = Frame {
        left: origin.0 + MARGIN_LEFT,
        top: origin.1 + MARGIN_TOP,
        width: width - MARGIN_LEFT - MARGIN_RIGHT,
        height: plot_height,
        x_axis: match figure.x_scale {
            AxisScale::Linear => nice_axis(x_range, 7),
            AxisScale::Log10 => decade_axis(x_range),
        },
        y_axis: nice_axis(y_range, 6),
    };
    // Centred over the plot area only, so it clears the y factor label in the left margin.
    text(
        svg,
        (frame.left + frame.width / 2.0, origin.1 + 22.0),
        "middle",
        fitted_font_size(&figure.title, frame.width, 14.0),
        true,
        &figure.title,
    );
    draw_axes(svg, &frame, figure);
    for (series_idx, series) in figure.series.iter().enumerate() {
        draw_series(svg, &frame, series, PALETTE[series_idx % PALETTE.len()]);
    }
    draw_legend(svg, &frame, figure);
}

fn draw_axes(svg: &mut String, frame: &Frame, figure: &Figure) {
    let bottom = frame.top + frame.height;
    let right = frame.left + frame.width;
    svg.push_str("<g stroke=\"#dddddd\" stroke-width=\"1\">\n");
    // minor lines lighter than the ticks' (the group's colour)
    for (ticks, stroke) in [
        (&frame.x_axis.minor, " stroke=\"#eeeeee\""),
        (&frame.x_axis.ticks, ""),
    ] {
        for &tick in ticks {
            let (x, _) = frame.px(tick, frame.y_axis.lo);
            let _ = writeln!(
                svg,
                "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{bottom:.1}\"{stroke}/>",
                frame.top
            );
        }
    }
    for &tick in &frame.y_axis.ticks {
        let (_, y) = frame.px(frame.x_axis.lo, tick);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{right:.1}\" y2=\"{y:.1}\"/>",
            frame.left
        );
    }
    svg.push_str("</g>\n");
    if frame.y_axis.lo < 0.0 && frame.y_axis.hi > 0.0 {
        let (_, y) = frame.px(frame.x_axis.lo, 0.0);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{right:.1}\" y2=\"{y:.1}\" stroke=\"#999999\" stroke-width=\"1\"/>",
            frame.left
        );
    }
    let _ = writeln!(
        svg,
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>",
        frame.left, frame.top, frame.width, frame.height
    );
    for &tick in &frame.x_axis.ticks {
        let (x, _) = frame.px(tick, frame.y_axis.lo);
        let _ = writeln!(svg, "<line x1=\"{x:.1}\" y1=\"{bottom:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#333333\"/>", bottom + 4.0);
        text(
            svg,
            (x, bottom + 17.0),
            "middle",
            FONT_SIZE,
            false,
            &frame.x_axis.label(tick),
        );
    }
    for &tick in &frame.y_axis.ticks {
        let (_, y) = frame.px(frame.x_axis.lo, tick);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#333333\"/>",
            frame.left - 4.0,
            frame.left
        );
        text(
            svg,
            (frame.left - 7.0, y + 4.0),
            "end",
            FONT_SIZE,
            false,
            &frame.y_axis.label(tick),
        );
    }
    if let Some(factor) = frame.x_axis.factor_label() {
        text(
            svg,
            (right, bottom + 38.0),
            "end",
            FONT_SIZE,
            false,
            &factor,
        );
    }
    if let Some(factor) = frame.y_axis.factor_label() {
        text(
            svg,
            // In the left margin, above the tick labels, clear of a centred title.
            (frame.left - 7.0, frame.top - 6.0),
            "end",
            FONT_SIZE,
            false,
            &factor,
        );
    }
    text(
        svg,
        (frame.left + frame.width / 2.0, bottom + 38.0),
        "middle",
        13.0,
        false,
        &figure.x_label,
    );
    let (label_x, label_y) = (
        frame.left - MARGIN_LEFT + 16.0,
        frame.top + frame.height / 2.0,
    );
    let _ = writeln!(
        svg,
        "<text x=\"{label_x:.1}\" y=\"{label_y:.1}\" text-anchor=\"middle\" font-size=\"13\" \
         transform=\"rotate(-90 {label_x:.1} {label_y:.1})\">{}</text>",
        escape(&figure.y_label)
    );
}

fn draw_series(svg: &mut String, frame: &Frame, series: &Series, color: &str) {
    let n_buckets = frame.width.round() as usize;
    let x_range = (frame.x_axis.lo, frame.x_axis.hi);
    let (draw_line, draw_markers) = match series.style {
        Style::Markers => (false, true),
        Style::SolidWithMarkers => (true, true),
        Style::Solid | Style::Dashed | Style::Dotted => (true, false),
    };
    for segment in finite_segments(series) {
        let points = decimate_min_max(&segment, x_range, n_buckets);
        let pixels: Vec<(f64, f64)> = points.iter().map(|&(x, y)| frame.px(x, y)).collect();
        if draw_line && pixels.len() > 1 {
            let coordinates: Vec<String> = pixels
                .iter()
                .map(|(x, y)| format!("{x:.1},{y:.1}"))
                .collect();
            let _ = writeln!(
                svg,
                "<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"1.6\" stroke-linejoin=\"round\"{} points=\"{}\"/>",
                dash_attribute(series.style),
                coordinates.join(" ")
            );
        }
        if draw_markers || pixels.len() == 1 {
            for (x, y) in &pixels {
                let _ = writeln!(
                    svg,
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2.8\" fill=\"{color}\"/>"
                );
            }
        }
    }
}

fn dash_attribute(style: Style) -> &'static str {
    match style {
        Style::Dashed => " stroke-dasharray=\"7 4\"",
        Style::Dotted => " stroke-dasharray=\"2 3\"",
        Style::Solid | Style::Markers | Style::SolidWithMarkers => "",
    }
}

/// Runs of consecutive finite points of a series.
fn finite_segments(series: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut segments = vec![Vec::new()];
    for (&x, &y) in series.x.iter().zip(&series.y) {
        if x.is_finite() && y.is_finite() {
            if let Some(segment) = segments.last_mut() {
                segment.push((x, y));
            }
        } else if segments.last().is_some_and(|s| !s.is_empty()) {
            segments.push(Vec::new());
        }
    }
    segments.retain(|s| !s.is_empty());
    segments
}

fn draw_legend(svg: &mut String, frame: &Frame, figure: &Figure) {
    let top = frame.top + frame.height + LEGEND_TOP;
    for entry in legend_layout(figure, frame.width).entries {
        let series = &figure.series[entry.series_idx];
        let color = PALETTE[entry.series_idx % PALETTE.len()];
        let x = frame.left + entry.x;
        let y = top + LEGEND_ROW * entry.line as f64;
        if series.style != Style::Markers {
            let _ = writeln!(
                svg,
                "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{color}\" stroke-width=\"2\"{}/>",
                y - 4.0,
                x + 26.0,
                y - 4.0,
                dash_attribute(series.style)
            );
        }
        if matches!(series.style, Style::Markers | Style::SolidWithMarkers) {
            let _ = writeln!(
                svg,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.8\" fill=\"{color}\"/>",
                x + 13.0,
                y - 4.0
            );
        }
        for (line_idx, line) in entry.label.iter().enumerate() {
            let line_y = y + LEGEND_ROW * line_idx as f64;
            text(
                svg,
                (x + LEGEND_KEY - 2.0, line_y),
                "start",
                FONT_SIZE,
                false,
                line,
            );
        }
    }
}

/// Estimated width of a bold character, in em: DejaVu Sans Bold averages about 0.65 em over
/// lower-case text and digits (the regular face 0.6 em, as the legend estimate takes).
const BOLD_EM_PER_CHAR: f64 = 0.65;

/// The font size (px, at most `largest`, at least 8) at which `title` fits in `width` px, so that a long
/// title is drawn smaller instead of clipped at the figure's edge.
pub fn fitted_font_size(title: &str, width: f64, largest: f64) -> f64 {
    let n_chars = title.chars().count().max(1) as f64;
    let size = (width / (BOLD_EM_PER_CHAR * n_chars)).min(largest).max(8.0);
    (size * 10.0).floor() / 10.0
}

fn text(svg: &mut String, (x, y): (f64, f64), anchor: &str, size: f64, bold: bool, content: &str) {
    if content.is_empty() {
        return;
    }
    let weight = if bold { " font-weight=\"bold\"" } else { "" };
    let _ = writeln!(
        svg,
        "<text x=\"{x:.1}\" y=\"{y:.1}\" text-anchor=\"{anchor}\" font-size=\"{size}\"{weight}>{}</text>",
        escape(content)
    );
}

/// A closed interval `(lo, hi)`.
type Range = (f64, f64);

/// Smallest and largest finite x and y over all series; `None` without finite points.
fn data_ranges(figure: &Figure) -> (Option<Range>, Option<Range>) {
    let grow = |range: Option<(f64, f64)>, v: f64| {
        Some(range.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
    };
    figure
        .series
        .iter()
        .flat_map(finite_points)
        .fold((None, None), |(xr, yr), (x, y)| (grow(xr, x), grow(yr, y)))
}

/// Reduces a run of finite points for drawing `n_buckets` pixel columns wide over `x_range`:
/// each maximal run of consecutive points in one column is replaced by its first, minimum,
/// maximum and last point, in their original order. The global minimum and maximum of `y`
/// are always kept. Runs of at most `4 n_buckets` points are returned unchanged.
pub fn decimate_min_max(
    points: &[(f64, f64)],
    x_range: (f64, f64),
    n_buckets: usize,
) -> Vec<(f64, f64)> {
    let span = x_range.1 - x_range.0;
    if points.len() <= 4 * n_buckets || span.is_nan() || span <= 0.0 {
        return points.to_vec();
    }
    let bucket =
        |x: f64| (((x - x_range.0) / span * n_buckets as f64).floor() as usize).min(n_buckets - 1);
    let mut kept = Vec::with_capacity(4 * n_buckets);
    let mut start = 0;
    while start < points.len() {
        let column = bucket(points[start].0);
        let end = (start..points.len())
            .find(|&idx| bucket(points[idx].0) != column)
            .unwrap_or(points.len());
        let run = start..end;
        let min_idx = run
            .clone()
            .min_by(|&a, &b| points[a].1.total_cmp(&points[b].1))
            .unwrap_or(start);
        let max_idx = run
            .clone()
            .max_by(|&a, &b| points[a].1.total_cmp(&points[b].1))
            .unwrap_or(start);
        let mut chosen = [start, min_idx, max_idx, end - 1];
        chosen.sort_unstable();
        let mut previous = None;
        for idx in chosen {
            if previous != Some(idx) {
                kept.push(points[idx]);
                previous = Some(idx);
            }
        }
        start = end;
    }
    kept
}

/// An axis from `lo` to `hi` with ticks every `step`, labels scaled by `10^exponent`; on a decade
/// axis the values are log₁₀ of the data, the ticks whole decades labelled with the power of ten,
/// and `minor` the grid lines between them.
struct Axis {
    lo: f64,
    hi: f64,
    step: f64,
    ticks: Vec<f64>,
    exponent: i32,
    decades: bool,
    minor: Vec<f64>,
}

impl Axis {
    fn label(&self, value: f64) -> String {
        if self.decades {
            return decade_label(value.round() as i32);
        }
        let scale = 10f64.powi(self.exponent);
        let decimals = (-(self.step / scale).log10().floor()).max(0.0) as usize;
        let text = format!("{:.*}", decimals, value / scale);
        match text.strip_prefix('-') {
            Some(rest) if rest.chars().any(|c| c.is_ascii_digit() && c != '0') => {
                format!("−{rest}")
            }
            Some(rest) => rest.to_string(),
            None => text,
        }
    }

    fn factor_label(&self) -> Option<String> {
        (self.exponent != 0).then(|| format!("×10{}", superscript(self.exponent)))
    }
}

fn superscript(value: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let sign = if value < 0 { "⁻" } else { "" };
    let digits: String = value
        .unsigned_abs()
        .to_string()
        .chars()
        .filter_map(|c| c.to_digit(10).map(|d| DIGITS[d as usize]))
        .collect();
    format!("{sign}{digits}")
}

/// Heckbert's "nice numbers": the axis covering `range` with about `n_ticks` ticks at 1, 2 or
/// 5 × 10ⁿ. An empty or zero-width range is widened (±10 %, or ±1 around zero).
fn nice_axis(range: Option<(f64, f64)>, n_ticks: usize) -> Axis {
    let (lo, hi) = match range {
        Some((lo, hi)) if hi > lo && (hi - lo).is_finite() => (lo, hi),
        Some((lo, hi)) if hi > lo => (lo.max(-f64::MAX / 4.0), hi.min(f64::MAX / 4.0)),
        Some((v, _)) if v != 0.0 => (v - 0.1 * v.abs(), v + 0.1 * v.abs()),
        _ => (-1.0, 1.0),
    };
    let span = nice_number(hi - lo, false);
    let step = nice_number(span / (n_ticks - 1) as f64, true);
    let (lo, hi) = ((lo / step).floor() * step, (hi / step).ceil() * step);
    let n_steps = ((hi - lo) / step).round() as usize;
    let ticks = (0..=n_steps)
        .map(|i| lo + i as f64 * step)
        .map(|v| if v.abs() < 1e-9 * step { 0.0 } else { v })
        .collect();
    let largest = lo.abs().max(hi.abs());
    let exponent = if !(1e-2..1e4).contains(&largest) {
        largest.log10().floor() as i32
    } else {
        0
    };
    Axis {
        lo,
        hi,
        step,
        ticks,
        exponent,
        decades: false,
        minor: Vec::new(),
    }
}

/// The figure with every x replaced by log₁₀ x (NaN where x ≤ 0, so that the point is skipped).
fn log10_x(figure: &Figure) -> Figure {
    Figure {
        series: figure
            .series
            .iter()
            .map(|series| Series {
                x: series
                    .x
                    .iter()
                    .map(|&x| if x > 0.0 { x.log10() } else { f64::NAN })
                    .collect(),
                ..series.clone()
            })
            .collect(),
        ..figure.clone()
    }
}

/// Most decade ticks on an axis; wider ranges tick every second, fifth, tenth … decade, and drop the
/// 2 … 9 × 10ⁿ grid lines.
const MAX_DECADE_TICKS: usize = 12;

/// The whole decades enclosing `range` (of log₁₀ x), at least one; no data gives 1 … 10.
fn decade_axis(range: Option<(f64, f64)>) -> Axis {
    let (lo, hi) = range.map_or((0.0, 1.0), |(lo, hi)| (lo.floor(), hi.ceil()));
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let n_decades = (hi - lo) as usize;
    let every = [1, 2, 5, 10, 20, 50, 100]
        .into_iter()
        .find(|&k| n_decades / k < MAX_DECADE_TICKS)
        .unwrap_or(200);
    let ticks: Vec<f64> = (0..=n_decades)
        .step_by(every)
        .map(|k| lo + k as f64)
        .collect();
    let minor = if every == 1 {
        ticks[..n_decades]
            .iter()
            .flat_map(|&decade| (2..10).map(move |m| decade + f64::from(m).log10()))
            .collect()
    } else {
        Vec::new()
    };
    Axis {
        lo,
        hi,
        step: every as f64,
        ticks,
        exponent: 0,
        decades: true,
        minor,
    }
}

/// 10ⁿ as a plain number from 0.001 to 10 000, else as `10ⁿ`.
fn decade_label(n: i32) -> String {
    match n {
        -3..=0 => format!("{:.*}", n.unsigned_abs() as usize, 10f64.powi(n)),
        1..=4 => format!("{}", 10u32.pow(n.unsigned_abs())),
        _ => format!("10{}", superscript(n)),
    }
}

fn nice_number(x: f64, round: bool) -> f64 {
    let exponent = x.log10().floor();
    let fraction = x / 10f64.powf(exponent);
    let nice = match (round, fraction) {
        (true, f) if f < 1.5 => 1.0,
        (true, f) if f < 3.0 => 2.0,
        (true, f) if f < 7.0 => 5.0,
        (false, f) if f <= 1.0 => 1.0,
        (false, f) if f <= 2.0 => 2.0,
        (false, f) if f <= 5.0 => 5.0,
        _ => 10.0,
    };
    nice * 10f64.powf(exponent)
}
