//! Bad scenario and option combinations get clear errors (the model crate validates the file).

mod common;
use clusterflex_dynamics::*;
use clusterflex_model::{InitialConditions, InitialModal, InitialSlosh};
use common::*;

fn model(slosh: bool) -> CoupledModel {
    let vehicle = cluster_vehicle(&flight(30_000.0, 400.0, 12.0, 0.01), "");
    coupled_model(
        &vehicle,
        &DynamicsOptions {
            n_modes: 3,
            slosh,
            ..DynamicsOptions::default()
        },
    )
    .unwrap()
}

#[track_caller]
fn check(result: Result<TimeResponse, DynamicsError>, expected: &[&str]) {
    let message = result.expect_err("an error").to_string();
    for piece in expected {
        assert!(
            message.contains(piece),
            "`{message}` should mention `{piece}`"
        );
    }
}

#[test]
fn scenario_and_option_combinations_are_checked() {
    let cm = model(true);
    let ok = scenario(1.0, 0.01, None);
    check(
        simulate_linear(&cm, &scenario(-1.0, 0.01, None)),
        &["duration", "-1"],
    );
    check(
        simulate_linear(&cm, &scenario(1.0, 2.0, None)),
        &["output_step", "2", "at most the duration"],
    );
    let mut bad = ok.clone();
    bad.initial = InitialConditions {
        modal: vec![InitialModal {
            mode: 5,
            displacement: 1.0,
            velocity: 0.0,
        }],
        ..Default::default()
    };
    check(simulate_linear(&cm, &bad), &["mode 5", "1 to 3", "n_modes"]);
    check(
        simulate_nonlinear(&cm, &bad, &NonlinearSettings::default()),
        &["mode 5"],
    );
    let mut slosh = ok.clone();
    slosh.initial.slosh = vec![InitialSlosh {
        tank: "lox".to_string(),
        mode: 1,
        displacement: 0.1,
        velocity: 0.0,
    }];
    check(
        simulate_linear(&model(false), &slosh),
        &["lox", "slosh is off"],
    );
    slosh.initial.slosh = vec![InitialSlosh {
        tank: "lox".to_string(),
        mode: 3,
        displacement: 0.1,
        velocity: 0.0,
    }];
    check(
        simulate_linear(&cm, &slosh),
        &["lox", "mode 3", "no such slosh mode"],
    );
    check(
        simulate_nonlinear(&cm, &ok, &NonlinearSettings::with_tolerance(0.0)),
        &["relative_tolerance", "(0, 1)"],
    );
    // No gimballed thrust: no default gains, and the message says what to do in the file's and the
    // model's terms (the CLI adds its flag: crates/cli/tests/cli.rs).
    let vehicle = cluster_vehicle(&flight(30_000.0, 400.0, 12.0, 0.01), "");
    let no_thrust = DynamicsOptions {
        n_modes: 3,
        thrust: false,
        ..DynamicsOptions::default()
    };
    let err = coupled_model(&vehicle, &no_thrust)
        .expect_err("no authority")
        .to_string();
    assert!(
        err.contains("no gimballed thrust")
            && err.contains("control.attitude_gain")
            && err.contains("leave the attitude loop open")
            && !err.contains("--"),
        "{err}"
    );
    // Good input runs.
    assert_eq!(simulate_linear(&cm, &ok).unwrap().t.len(), 101);
}

/// A flight condition beyond what validation allows (a vehicle built in code) gives non-finite
/// matrices: the linear model returns an error naming the matrix entry, never a panic (RV-1 panicked
/// with `NonFiniteEntry { matrix: "A" … }` for `velocity = 1e-300`).
#[test]
fn a_non_finite_linear_model_is_an_error_not_a_panic() {
    let mut vehicle = cluster_vehicle(&flight(30_000.0, 400.0, 12.0, 0.01), "");
    vehicle.flight.velocity = 1e-320;
    let options = DynamicsOptions {
        n_modes: 3,
        ..DynamicsOptions::default()
    };
    let cm = coupled_model(&vehicle, &options).unwrap();
    let err = linear_model(&cm).expect_err("non-finite entries");
    assert!(matches!(err, DynamicsError::Lti(_)), "{err:?}");
    let scenario = scenario(1.0, 0.01, None);
    assert!(simulate_linear(&cm, &scenario).is_err());
}
