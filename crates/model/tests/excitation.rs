//! `[scenario]`'s force impulse and `[scenario.study]`: parsed into the model, and every bad field
//! refused with its path and allowed range.

use clusterflex_model::{parse_vehicle, ForceImpulse, GimbalPulse};

const RV1_TOML: &str = include_str!("../../../examples/rv1.toml");
const GUST: &str =
    "gust = { shape = \"1-cosine\", peak_velocity = 10.0, start = 0.5, duration = 1.0 }";

/// RV-1 with `extra` after the scenario's gust line.
fn rv1_with(extra: &str) -> String {
    assert!(RV1_TOML.contains(GUST), "the gust line is in rv1.toml");
    RV1_TOML.replacen(GUST, &format!("{GUST}\n{extra}"), 1)
}

#[track_caller]
fn refused(extra: &str, expected: &[&str]) {
    let msg = parse_vehicle(&rv1_with(extra), "bad.toml")
        .expect_err("refused")
        .to_string();
    assert!(msg.starts_with("bad.toml: "), "{msg}");
    for e in expected {
        assert!(msg.contains(e), "message lacks `{e}`:\n{msg}");
    }
}

#[test]
fn a_force_impulse_and_the_study_excitations_are_read() {
    let text = rv1_with(
        "force_impulse = { body = \"booster2\", station = 10.0, amplitude = -2.0e4, start = 0.5, duration = 0.02 }\n\
         study = { gimbal_pulse = { start = 0.4, duration = 0.05, amplitude = 0.01 }, \
         force_impulse = { body = \"core\", station = 0.0, amplitude = 1.0e5, start = 0.5, duration = 0.01 } }",
    );
    let v = parse_vehicle(&text, "rv1.toml").expect("valid");
    let s = v.scenario.expect("scenario");
    let f = s.force_impulse.expect("force impulse");
    assert_eq!(
        f,
        ForceImpulse {
            body: 2,
            station: 10.0,
            amplitude: -2.0e4,
            start: 0.5,
            duration: 0.02
        }
    );
    assert_eq!(f.end(), 0.52);
    assert_eq!(f.force(0.51), -2.0e4);
    assert_eq!(f.force(0.52), 0.0, "right-continuous edge");
    assert_eq!(f.force(0.49), 0.0);
    assert!((f.impulse() + 400.0).abs() < 1e-9);
    assert_eq!(
        s.study.gimbal_pulse,
        Some(GimbalPulse {
            start: 0.4,
            duration: 0.05,
            amplitude: 0.01
        })
    );
    assert_eq!(s.study.force_impulse.map(|f| f.body), Some(0));
    // The paper's core-only model drops a force on a booster and keeps one on the core.
    let core_only = v_core_only(&text);
    assert_eq!(core_only.force_impulse, None);
    assert_eq!(
        core_only.study.force_impulse.map(|f| f.amplitude),
        Some(1.0e5)
    );
}

fn v_core_only(text: &str) -> clusterflex_model::Scenario {
    parse_vehicle(text, "rv1.toml")
        .expect("valid")
        .core_only()
        .scenario
        .expect("scenario")
}

#[test]
fn bad_force_impulses_name_the_field_and_the_allowed_range() {
    let with = |fields: &str| format!("force_impulse = {{ {fields} }}");
    refused(
        &with("body = \"core\", station = 0.0, amplitude = 1.0, start = 0.5, duration = 0.0"),
        &["scenario.force_impulse.duration", "(0, 10000] s"],
    );
    refused(
        &with("body = \"core\", station = 0.0, amplitude = 1.0, start = -1.0, duration = 0.1"),
        &["scenario.force_impulse.start", "[0, 10000] s"],
    );
    refused(
        &with("body = \"core\", station = 0.0, amplitude = 1.0e11, start = 0.5, duration = 0.1"),
        &["scenario.force_impulse.amplitude", "N"],
    );
    refused(
        &with("body = \"core\", station = 99.0, amplitude = 1.0, start = 0.5, duration = 0.1"),
        &["scenario.force_impulse.station", "outside body `core`"],
    );
    refused(
        &with("body = \"nose\", station = 0.0, amplitude = 1.0, start = 0.5, duration = 0.1"),
        &[
            "scenario.force_impulse.body",
            "no body named `nose`",
            "core, booster1, booster2",
        ],
    );
    refused(
        &with(
            "body = \"core\", station = 0.0, amplitude = 1.0, start = 0.5, duration = 0.1, x = 3.0",
        ),
        &["unknown field `x`"],
    );
    refused(
        &with("body = \"core\", amplitude = 1.0, start = 0.5, duration = 0.1"),
        &["missing field `station`"],
    );
    refused(
        "study = { gimbal_pulse = { start = 0.5, duration = 0.1, amplitude = 0.6 } }",
        &["scenario.study.gimbal_pulse.amplitude", "[-0.5, 0.5] rad"],
    );
    refused(
        "study = { force_impulse = { body = \"core\", station = -1.0, amplitude = 1.0, start = 0.5, duration = 0.1 } }",
        &["scenario.study.force_impulse.station"],
    );
    refused("study = { gust = 3 }", &["unknown field `gust`"]);
}
