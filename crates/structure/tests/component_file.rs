//! Component modes as data (docs/component-modes.md): the beam model's own components written to the
//! file format and read back give the same coupled system, which with every component mode kept is the
//! global finite-element chord model; bad files and data that do not fit the vehicle are refused.

use clusterflex_liquid::frozen_liquid;
use clusterflex_model::{
    component_modes_json, parse_component_modes, BoosterKinematics, ConnectionKind, Vehicle,
};
use clusterflex_structure::*;
mod common;
use common::rv1;

fn chord_model(v: &Vehicle, connection: ConnectionKind) -> BeamModel {
    let mut options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(v));
    options.connection = Some(connection);
    options.kinematics = Some(BoosterKinematics::Chord);
    build_structure(v, &options).unwrap()
}

/// Largest relative difference of the first `n` frequencies.
fn largest_difference(a: &[f64], b: &[f64], n: usize) -> f64 {
    a.iter()
        .zip(b)
        .take(n)
        .map(|(x, y)| (x - y).abs() / x)
        .fold(0.0, f64::max)
}

#[track_caller]
fn check_round_trip(connection: ConnectionKind) {
    let v = rv1();
    let model = chord_model(&v, connection);
    let global: Vec<f64> = free_free_modes(&v, &model, 6)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let all = component_modes_of(&model, usize::MAX, usize::MAX).unwrap();
    let text = component_modes_json(&all);
    let read = parse_component_modes(&text, "rv1-components.json").unwrap();
    let from_file = system_from_component_modes(&v, Some(connection), &read).unwrap();
    let in_memory = system_from_component_modes(&v, Some(connection), &all).unwrap();
    // The JSON decimals parse to within an ulp or so of the written numbers: round-off only, in the
    // first 20 modes (the highest mesh modes, near 3e5 Hz, are lost to the shifted inverse's ε/σ).
    let written = largest_difference(&in_memory, &from_file, 20);
    println!("{connection:?}, written and read back: {written:e}");
    assert!(written < 1e-12, "{written}");
    let error = largest_difference(&global, &from_file, 6);
    println!("{connection:?}, every component mode: {error:e}");
    // The complete set spans every DOF: the eigensolvers' rounding only, as in component_modes.rs (3e-11).
    assert!(error < 1e-8, "{connection:?}: {error}");
    // Truncated to the formulation's defaults (N = 64, M = 32): converged as the Ritz basis is (1e-4).
    let some = component_modes_of(&model, 64, 32).unwrap();
    let read = parse_component_modes(&component_modes_json(&some), "f.json").unwrap();
    let truncated = system_from_component_modes(&v, Some(connection), &read).unwrap();
    let error = largest_difference(&global, &truncated, 6);
    println!("{connection:?}, N = 64, M = 32: {error:e}");
    assert!(error < 1e-4, "{connection:?}: {error}");
}

#[test]
fn the_beam_models_own_component_modes_read_back_give_the_chord_model_rigid() {
    check_round_trip(ConnectionKind::Rigid);
}

/// With elastic connections the file route adds the connection deflections (paper eqs. 28–29) and the
/// vehicle's connection springs; the rotational springs act on the chord slope less the core's slope.
#[test]
fn the_beam_models_own_component_modes_read_back_give_the_chord_model_elastic() {
    check_round_trip(ConnectionKind::Elastic);
}

fn small_file() -> serde_json::Value {
    let v = rv1();
    let model = chord_model(&v, ConnectionKind::Rigid);
    let modes = component_modes_of(&model, 4, 2).unwrap();
    serde_json::from_str(&component_modes_json(&modes)).unwrap()
}

#[track_caller]
fn check_bad(edit: impl Fn(&mut serde_json::Value), path: &str, words: &str) {
    let mut doc = small_file();
    edit(&mut doc);
    let error = parse_component_modes(&doc.to_string(), "bad.json")
        .expect_err(path)
        .to_string();
    assert!(error.contains("bad.json"), "{error}");
    assert!(error.contains(path), "{path}: {error}");
    assert!(error.contains(words), "{words}: {error}");
}

#[test]
fn bad_component_mode_files_are_refused_with_the_field_path() {
    check_bad(|d| d["core"]["extra"] = 1.into(), "core", "unknown field");
    check_bad(
        |d| d["core"]["modal_masses"][1] = 0.0.into(),
        "core.modal_masses[1]",
        "outside the allowed range (0, ",
    );
    check_bad(
        |d| d["boosters"][0]["modal_masses"][0] = (-3.0).into(),
        "boosters[0].modal_masses[0]",
        "outside the allowed range",
    );
    check_bad(
        |d| {
            d["core"]["shapes"][2].as_array_mut().unwrap().pop();
        },
        "core.shapes[2]",
        "values but there are",
    );
    check_bad(
        |d| {
            d["boosters"][1]["frequencies_hz"]
                .as_array_mut()
                .unwrap()
                .pop();
        },
        "boosters[1].modal_masses",
        "entries but frequencies_hz has 1 modes",
    );
    check_bad(
        |d| d["core"]["stations"][3] = d["core"]["stations"][2].clone(),
        "core.stations[3]",
        "strictly increasing",
    );
    check_bad(
        |d| d["boosters"][0]["frequencies_hz"][0] = 0.0.into(),
        "boosters[0].frequencies_hz[0]",
        "outside the allowed range (0, ",
    );
    check_bad(
        |d| d["boosters"][0]["chord_mass"][0][1] = 1.0e9.into(),
        "boosters[0].chord_mass",
        "not symmetric",
    );
    check_bad(
        |d| d["boosters"][0]["chord_mass"] = serde_json::json!([[1.0, 2.0], [2.0, 1.0]]),
        "boosters[0].chord_mass",
        "not positive definite",
    );
    check_bad(
        |d| d["boosters"][1]["name"] = d["boosters"][0]["name"].clone(),
        "boosters[1].name",
        "duplicate",
    );
    check_bad(
        |d| d["core"]["frequencies_hz"] = "x".into(),
        "core.frequencies_hz",
        "",
    );
}

#[test]
fn component_modes_that_do_not_fit_the_vehicle_are_refused() {
    let v = rv1();
    let model = chord_model(&v, ConnectionKind::Rigid);
    let modes = component_modes_of(&model, 4, 2).unwrap();
    let mut renamed = modes.clone();
    renamed.boosters[0].name = "booster9".into();
    let error = system_from_component_modes(&v, None, &renamed).unwrap_err();
    assert!(error.to_string().contains("boosters[0].name"), "{error}");
    let mut moved = modes.clone();
    moved.core.stations.iter_mut().for_each(|x| *x += 0.01);
    let error = system_from_component_modes(&v, None, &moved).unwrap_err();
    assert!(
        error.to_string().contains("core.stations: no station at"),
        "{error}"
    );
    let mut pin = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v));
    pin.kinematics = Some(BoosterKinematics::Pin);
    let error = component_modes_of(&build_structure(&v, &pin).unwrap(), 4, 2).unwrap_err();
    assert!(
        matches!(error, StructureError::ComponentModesNeedChord),
        "{error}"
    );
}
