//! The paper's component-mode formulation as a selectable formulation (`[model] formulation`): the
//! coupled dynamics built on its modes converge to the finite-element model's, with rigid and elastic
//! connections; the file's `[model]` table is validated with field paths and ranges.

use clusterflex::dynamics::{ConnectionKind, DynamicsOptions};
use clusterflex::frequency::run_poles;
use clusterflex::model::{
    parse_vehicle, BoosterKinematics, ComponentModeCounts, Formulation, Vehicle,
};

const RV1: &str = include_str!("../../../examples/rv1.toml");

fn rv1() -> Vehicle {
    parse_vehicle(RV1, "rv1.toml").expect("RV-1 is valid")
}

/// (frequency Hz, damping ratio) of the closed-loop oscillatory poles up to `max_hz`, upper half-plane.
fn closed_loop_poles(
    vehicle: &Vehicle,
    connection: ConnectionKind,
    max_hz: f64,
) -> Vec<(f64, f64)> {
    let options = DynamicsOptions {
        connection: Some(connection),
        kinematics: Some(BoosterKinematics::Chord),
        ..DynamicsOptions::for_vehicle(vehicle)
    };
    let run = run_poles(vehicle, &options).expect("poles");
    run.closed_loop
        .expect("PD loop")
        .iter()
        .filter(|p| p.pole.im > 0.0 && p.pole.frequency_hz <= max_hz)
        .map(|p| (p.pole.frequency_hz, p.pole.damping_ratio))
        .collect()
}

/// With N = 64, M = 32 the component-mode structure is within 1e-7 of the finite-element chord model in
/// modes 1–6 (crates/structure/tests/component_modes.rs), so every closed-loop pole up to 25 Hz (slosh,
/// control, bending 1–6) lands within 1e-5 in frequency and damping ratio of the finite-element model's;
/// with N = 12, M = 6 (about the fewest that keep 20 modes) the poles miss that bound (the test could
/// fail). Measured: 1.7e-9 (rigid) and 3.1e-8 (elastic) at N = 64, M = 32.
#[track_caller]
fn check_poles(connection: ConnectionKind) {
    let fe = rv1();
    let mut cm = rv1();
    cm.formulation = Formulation::ComponentModes(ComponentModeCounts::DEFAULT);
    let (a, b) = (
        closed_loop_poles(&fe, connection, 25.0),
        closed_loop_poles(&cm, connection, 25.0),
    );
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    let mut largest = 0.0_f64;
    for ((fa, za), (fb, zb)) in a.iter().zip(&b) {
        largest = largest.max((fa - fb).abs() / fa).max((za - zb).abs());
    }
    println!(
        "{connection:?}: {} poles, largest difference {largest:e}",
        a.len()
    );
    assert!(largest < 1e-5, "{connection:?}: {largest}");
    let mut coarse = rv1();
    coarse.formulation = Formulation::ComponentModes(ComponentModeCounts {
        core_modes: 12,
        booster_modes: 6,
    });
    let c = closed_loop_poles(&coarse, connection, 25.0);
    let coarse_largest = a
        .iter()
        .zip(&c)
        .map(|((fa, _), (fc, _))| (fa - fc).abs() / fa)
        .fold(0.0, f64::max);
    println!("{connection:?}: N = 12, M = 6: largest frequency difference {coarse_largest:e}");
    // Measured 1.7e-5 (rigid) and 3.1e-4 (elastic): outside the bound the fine basis meets.
    assert!(coarse_largest > 1e-5, "{coarse_largest}");
}

#[test]
fn coupled_poles_on_component_modes_match_the_finite_element_model_rigid_connections() {
    check_poles(ConnectionKind::Rigid);
}

#[test]
fn coupled_poles_on_component_modes_match_the_finite_element_model_elastic_connections() {
    check_poles(ConnectionKind::Elastic);
}

#[track_caller]
fn check_problem(model_table: &str, path: &str, words: &str) {
    let text = format!("{RV1}\n[model]\n{model_table}\n");
    let error = parse_vehicle(&text, "bad.toml")
        .expect_err(model_table)
        .to_string();
    assert!(error.contains("bad.toml"), "{error}");
    assert!(error.contains(path), "{path}: {error}");
    assert!(error.contains(words), "{words}: {error}");
}

#[test]
fn the_model_table_is_validated() {
    let text = format!(
        "{RV1}\n[model]\nformulation = \"component-modes\"\ncore_modes = 20\nbooster_modes = 0\n"
    );
    let v = parse_vehicle(&text, "ok.toml").unwrap();
    assert_eq!(
        v.formulation,
        Formulation::ComponentModes(ComponentModeCounts {
            core_modes: 20,
            booster_modes: 0
        })
    );
    let defaults = parse_vehicle(
        &format!("{RV1}\n[model]\nformulation = \"component-modes\"\n"),
        "d.toml",
    )
    .unwrap();
    assert_eq!(
        defaults.formulation,
        Formulation::ComponentModes(ComponentModeCounts::DEFAULT)
    );
    assert_eq!(rv1().formulation, Formulation::FiniteElement);
    check_problem(
        "formulation = \"component-modes\"\ncore_modes = 1",
        "model.core_modes",
        "outside the allowed range [2, 100000]",
    );
    check_problem(
        "formulation = \"component-modes\"\nbooster_modes = -1",
        "model.booster_modes",
        "outside the allowed range [0, 100000]",
    );
    check_problem(
        "formulation = \"finite-element\"\ncore_modes = 10",
        "model.core_modes",
        "only with formulation = \"component-modes\"",
    );
    check_problem("booster_modes = 3", "model.booster_modes", "only with");
    check_problem("formulation = \"modal\"", "model", "unknown variant");
    check_problem(
        "formulation = \"component-modes\"\nmodes = 3",
        "model",
        "unknown field",
    );
}
