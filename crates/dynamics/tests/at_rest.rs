//! A nonlinear run whose right-hand side the integrator reproduces exactly (a free beam at rest in
//! vacuum: no aerodynamics, gravity, damping or control) ends at its stop time in a few steps. Two
//! successive zero error estimates once made diffsol's PI step control shrink every accepted step, so
//! such a run never ended (docs/dynamics.md, the nonlinear solver).

mod common;
use clusterflex_dynamics::*;
use common::*;

#[test]
fn a_free_beam_at_rest_in_vacuum_runs_to_its_end_in_few_steps() {
    let vehicle = beam_vehicle("", &flight(1.0e4, 300.0, 1.0, 0.0), "");
    for thrust in [true, false] {
        let options = DynamicsOptions {
            n_modes: 3,
            aero: false,
            thrust,
            gravity: false,
            damping: false,
            control: ControlKind::Off,
            ..DynamicsOptions::for_vehicle(&vehicle)
        };
        let cm = coupled_model(&vehicle, &options).unwrap();
        let sc = scenario(1.0, 1.0e-3, None);
        for method in [
            NonlinearMethod::Explicit,
            NonlinearMethod::ExplicitFifthOrder,
        ] {
            let settings = NonlinearSettings {
                method,
                ..NonlinearSettings::default()
            };
            let r = simulate_nonlinear(&cm, &sc, &settings).unwrap();
            assert_eq!(r.t.len(), 1001, "thrust {thrust}, {method:?}");
            assert!((r.t[1000] - 1.0).abs() < 1e-12);
            // 94 evaluations were seen; a step control shrinking to zero needs millions.
            let evaluations = r.stats.n_rhs_evaluations;
            assert!(
                evaluations < 1_000,
                "thrust {thrust}, {method:?}: {evaluations}"
            );
            // At rest it stays at rest: no elastic or pitch motion appears.
            for name in ["pitch", "modal_1", "modal_2", "modal_3"] {
                let worst = values(&r, name).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert!(worst < 1e-12, "{name}: {worst:e}");
            }
        }
    }
}
