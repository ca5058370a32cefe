//! The study's "paper formulation" section: Table 1 and Fig. 4 the paper's way, the core's and the
//! boosters' component modes apart (as the paper's Fig. 4 shows them), beside the coupled system's modes
//! (Xu et al. 2020, eqs. 1–21; docs/component-modes.md).

use super::StudyRun;
use clusterflex_model::{ComponentModeTable, ComponentModes, ConnectionKind, Vehicle};
use clusterflex_report::document::{Block, Section};
use clusterflex_report::figure::{panel_figure_svg, Figure, PanelFigure, Series, Style};
use clusterflex_structure::{component_modes_of, system_from_component_modes, StructureError};

/// Component modes shown per component (the core's after its two rigid-body modes).
const SHOWN: usize = 4;
/// Component modes kept for the coupled system of the table: N core modes, M per booster (the
/// formulation's defaults, within 4e-6 of the finite-element chord model in modes 1–6 on RV-1).
const KEPT: (usize, usize) = (64, 32);

/// The section, from the study's multi-beam, rigid, chord-kinematics structure; a failure of the
/// component-mode analysis becomes the section's text.
pub(super) fn paper_formulation_section(vehicle: &Vehicle, study: &StudyRun) -> Section {
    let heading =
        "The paper's formulation: component modes (Table 1 and Fig. 4 the paper's way)".to_string();
    match paper_blocks(vehicle, study) {
        Ok(blocks) => Section { heading, blocks },
        Err(e) => Section {
            heading,
            blocks: vec![Block::Paragraph(format!(
                "The component-mode analysis failed: {e}"
            ))],
        },
    }
}

fn paper_blocks(vehicle: &Vehicle, study: &StudyRun) -> Result<Vec<Block>, StructureError> {
    let model = &study.modes_chord.model;
    let shown = component_modes_of(model, SHOWN + 2, SHOWN)?;
    let kept = component_modes_of(model, KEPT.0, KEPT.1)?;
    let system = system_from_component_modes(vehicle, Some(ConnectionKind::Rigid), &kept)?;
    let global: Vec<f64> = study
        .modes_chord
        .basis
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let mut header = vec!["mode".to_string(), "core alone, free–free Hz".to_string()];
    header.extend(
        shown
            .boosters
            .iter()
            .map(|b| format!("{}, clamped at B and H Hz", b.name)),
    );
    header.push(format!(
        "coupled, component modes (N = {}, M = {}) Hz",
        KEPT.0, KEPT.1
    ));
    header.push("coupled, finite-element chord model Hz".to_string());
    let cell = |x: Option<&f64>| x.map_or("–".to_string(), |f| format!("{f:.3}"));
    let rows = (0..SHOWN.max(global.len()))
        .map(|k| {
            let mut row = vec![
                (k + 1).to_string(),
                cell(shown.core.frequencies_hz.get(k + 2)),
            ];
            row.extend(
                shown
                    .boosters
                    .iter()
                    .map(|b| cell(b.modes.frequencies_hz.get(k))),
            );
            row.push(cell(system.get(k)));
            row.push(cell(global.get(k)));
            row
        })
        .collect();
    Ok(vec![
        Block::Paragraph(format!(
            "The paper writes the motion in core modes and booster modes (its eqs. 1–21): the core alone, free–free; \
             each booster clamped at its forward- and aft-most connections B and H (zero displacement and slope \
             there, eq. 20), moving with the chord of the core between them (eqs. 2–3). These are those components \
             of {}'s multi-beam model (rigid connections, chord kinematics), and the coupled system assembled from \
             them as data (docs/component-modes.md) beside the finite-element model with the same kinematics: \
             their difference is the truncation to N core and M booster modes. The component frequencies are not \
             the vehicle's: the paper's Table 1 lists system frequencies.",
            vehicle.name
        )),
        Block::Table { header, rows },
        Block::Figure {
            name: "fig4_component_modes".to_string(),
            svg: panel_figure_svg(&component_figure(vehicle, &shown)),
            caption: "Fig. 4 the paper's way: the core's first elastic modes alone, and each booster's first modes \
                      clamped at B and H, each normalized to its largest displacement."
                .to_string(),
        },
    ])
}

/// One panel per component: its first [`SHOWN`] elastic modes against its own stations.
fn component_figure(vehicle: &Vehicle, modes: &ComponentModes) -> PanelFigure {
    let panel = |name: &str, table: &ComponentModeTable, first: usize| Figure {
        title: name.to_string(),
        x_label: "body station (m)".to_string(),
        y_label: "normalized displacement (-)".to_string(),
        series: (first..table.frequencies_hz.len().min(first + SHOWN))
            .map(|k| {
                let peak = table.shapes[k]
                    .iter()
                    .map(|w| w.abs())
                    .fold(f64::MIN_POSITIVE, f64::max);
                Series {
                    label: format!("{:.3} Hz", table.frequencies_hz[k]),
                    x: table.stations.clone(),
                    y: table.shapes[k].iter().map(|w| w / peak).collect(),
                    style: if k == first {
                        Style::Solid
                    } else {
                        Style::Dashed
                    },
                }
            })
            .collect(),
        ..Default::default()
    };
    let mut panels = vec![panel(
        &format!("{} alone", vehicle.core().name),
        &modes.core,
        2,
    )];
    panels.extend(
        modes
            .boosters
            .iter()
            .map(|b| panel(&format!("{} clamped", b.name), &b.modes, 0)),
    );
    PanelFigure {
        title: format!("{}: component modes", vehicle.name),
        n_columns: 2,
        panels,
    }
}
