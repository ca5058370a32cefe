//! Component modes from a file (docs/component-modes.md): per component its modal masses, frequencies,
//! and mode shapes and slopes at stations, so that core and booster models from different
//! finite-element teams can be coupled by the paper's formulation (Xu et al. 2020, eqs. 1–21, 27–31).
//!
//! Like the vehicle file, the text is handed over by the caller ([`parse_component_modes`] does no IO);
//! every problem is reported with the file, the field path and the allowed range.

use crate::{parse_as, validate, Format, ModelError};
use serde::Deserialize;
use serde_json::json;

/// The file as written (JSON); every table rejects unknown fields.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentModesSpec {
    /// The core's free–free modes, alone (no boosters), the two rigid-body modes included.
    pub core: CoreComponentSpec,
    /// Each booster's modes clamped at B and H (zero displacement and slope there).
    pub boosters: Vec<BoosterComponentSpec>,
}

/// The core's modes as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoreComponentSpec {
    /// Core stations, m, increasing.
    pub stations: Vec<f64>,
    /// Per mode, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Per mode, the generalized mass φᵀMφ of the shape as given, kg.
    pub modal_masses: Vec<f64>,
    /// Per mode, the lateral displacement at each station, m.
    pub shapes: Vec<Vec<f64>>,
    /// Per mode, the slope at each station, rad.
    pub slopes: Vec<Vec<f64>>,
}

/// A booster's modes as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoosterComponentSpec {
    /// The booster's name in the vehicle file.
    pub name: String,
    /// Booster stations, m, increasing.
    pub stations: Vec<f64>,
    /// Per mode, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Per mode, the generalized mass φᵀMφ of the shape as given, kg.
    pub modal_masses: Vec<f64>,
    /// Per mode, the lateral displacement at each station, m.
    pub shapes: Vec<Vec<f64>>,
    /// Per mode, the slope at each station, rad.
    pub slopes: Vec<Vec<f64>>,
    /// The booster's mass matrix in its chord coordinates (w at B, w at H): Nₐᵀ M N_b with N_B = 1 − t,
    /// N_H = t, t = (s − s_B)/(s_H − s_B), kg; symmetric positive definite.
    pub chord_mass: [[f64; 2]; 2],
    /// Per mode k, [N_Bᵀ M Φ_k, N_Hᵀ M Φ_k], kg (per unit modal coordinate of the shape as given).
    pub chord_coupling: Vec<[f64; 2]>,
}

/// One component's modes, validated (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentModeTable {
    /// Stations, m, strictly increasing (body stations from the body's nose).
    pub stations: Vec<f64>,
    /// Per mode, Hz, ≥ 0.
    pub frequencies_hz: Vec<f64>,
    /// Per mode, generalized mass of the shape as given, kg, > 0.
    pub modal_masses: Vec<f64>,
    /// shapes[k][i]: mode k's lateral displacement at stations[i], m.
    pub shapes: Vec<Vec<f64>>,
    /// slopes[k][i]: mode k's slope at stations[i], rad.
    pub slopes: Vec<Vec<f64>>,
}

/// A booster's clamped modes and its chord inertia, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct BoosterComponentModes {
    /// Booster name, as in the vehicle file.
    pub name: String,
    /// Its modes (zero displacement and slope at B and H).
    pub modes: ComponentModeTable,
    /// Chord mass matrix over (w_B, w_H), kg, symmetric positive definite.
    pub chord_mass: [[f64; 2]; 2],
    /// Per mode, its inertial coupling with the chord's two shape functions, kg.
    pub chord_coupling: Vec<[f64; 2]>,
}

/// Component modes, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentModes {
    /// The core alone, free–free (its two rigid-body modes among them).
    pub core: ComponentModeTable,
    /// The boosters, clamped at B and H.
    pub boosters: Vec<BoosterComponentModes>,
}

/// Parse and validate a component-modes file (JSON). `file` is used only in messages.
pub fn parse_component_modes(text: &str, file: &str) -> Result<ComponentModes, ModelError> {
    let spec: ComponentModesSpec = parse_as(text, file, Format::Json)?;
    validate::component_modes::check_component_modes(&spec, file)
}

/// `modes` as the file's JSON text (the format [`parse_component_modes`] reads).
pub fn component_modes_json(modes: &ComponentModes) -> String {
    let table = |t: &ComponentModeTable| {
        json!({
            "stations": t.stations,
            "frequencies_hz": t.frequencies_hz,
            "modal_masses": t.modal_masses,
            "shapes": t.shapes,
            "slopes": t.slopes,
        })
    };
    let boosters: Vec<serde_json::Value> = modes
        .boosters
        .iter()
        .map(|b| {
            let mut v = table(&b.modes);
            v["name"] = json!(b.name);
            v["chord_mass"] = json!(b.chord_mass);
            v["chord_coupling"] = json!(b.chord_coupling);
            v
        })
        .collect();
    let doc = json!({"core": table(&modes.core), "boosters": boosters});
    format!(
        "{}\n",
        serde_json::to_string_pretty(&doc).expect("numbers and strings serialize")
    )
}
