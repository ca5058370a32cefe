//! The time-varying simulation (`simulate --from T0 --to T1`): against a reference that rebuilds the
//! model at every output step, against frozen-time runs where nothing changes, and its refusals.

use clusterflex::dynamics::{
    aligned_linear_model, linear_initial, simulate_linear, DynamicsOptions, NonlinearSettings,
    TimeResponse,
};
use clusterflex::model::{parse_vehicle, FlightPoint, Timeline, Vehicle};
use clusterflex::timeline::varying::{
    aligned_modes, run_varying, slice_models, VaryingError, VaryingRequest,
};

const RV1: &str = include_str!("../../../examples/rv1.toml");
const RV1_FLIGHT: &str = include_str!("../../../examples/rv1-flight.toml");

/// Relative tolerance of the ODE solver in these tests.
const RTOL: f64 = 1e-10;

fn flight_vehicle(output_step: f64) -> Vehicle {
    let mut vehicle = parse_vehicle(RV1_FLIGHT, "rv1-flight.toml").unwrap();
    vehicle.scenario.as_mut().unwrap().output_step = output_step;
    vehicle
}

fn request(vehicle: &Vehicle, from: f64, to: f64, slice_step: f64) -> VaryingRequest {
    VaryingRequest {
        options: DynamicsOptions {
            n_modes: 6,
            ..DynamicsOptions::for_vehicle(vehicle)
        },
        settings: NonlinearSettings {
            absolute_tolerance: 1e-12,
            ..NonlinearSettings::with_tolerance(RTOL)
        },
        from,
        to,
        slice_step,
    }
}

/// Largest difference of any channel, relative to the reference channel's peak-to-peak; channels
/// whose peak-to-peak is below 1e-9 of the largest of their unit (rounding noise) are left out.
fn relative_difference(response: &TimeResponse, reference: &TimeResponse) -> f64 {
    assert_eq!(response.t.len(), reference.t.len());
    let range = |v: &[f64]| {
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let largest = |unit: &str| {
        reference
            .channels
            .iter()
            .filter(|c| c.unit == unit)
            .map(|c| range(&c.values))
            .fold(0.0, f64::max)
    };
    reference
        .channels
        .iter()
        .filter(|c| range(&c.values) > 1e-9 * largest(&c.unit))
        .map(|c| {
            let other = response.channel(&c.name).expect("same channels");
            let diff = c
                .values
                .iter()
                .zip(&other.values)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            diff / range(&c.values)
        })
        .fold(0.0, f64::max)
}

/// The reference: the model rebuilt from `vehicle_at` at every output step's midpoint (its modes
/// tracked and sign-aligned through every half step), frozen over the step and advanced exactly
/// (matrix exponential, the wind linear over the step as in `simulate --linear`); the outputs from
/// the model rebuilt at each sample time.
fn rebuilt_every_step(vehicle: &Vehicle, request: &VaryingRequest) -> TimeResponse {
    let scenario = {
        let mut s = vehicle.scenario.clone().unwrap();
        s.duration = request.to - request.from;
        s
    };
    let dt = scenario.output_step;
    let n_steps = ((request.to - request.from) / dt).round() as usize;
    let times: Vec<f64> = (0..=2 * n_steps)
        .map(|k| request.from + 0.5 * dt * k as f64)
        .collect();
    let models = slice_models(vehicle, &request.options, &times).unwrap();
    let (alignments, min_mac) = aligned_modes(&models, &times).unwrap();
    assert!(min_mac > 0.99, "{min_mac}");
    let systems: Vec<_> = models
        .iter()
        .zip(&alignments)
        .map(|(m, a)| aligned_linear_model(m, a).unwrap())
        .collect();
    let wind = |k: usize| {
        scenario
            .gust
            .as_ref()
            .map_or(0.0, |g| g.velocity(k as f64 * dt))
    };
    let mut x = linear_initial(&models[0], &scenario).unwrap();
    let kinds = &systems[0].1;
    let mut values = vec![Vec::with_capacity(n_steps + 1); kinds.len()];
    for k in 0..=n_steps {
        let (sys, _) = &systems[2 * k];
        let u = [wind(k), 0.0];
        for (row, series) in values.iter_mut().enumerate() {
            let y: f64 = (0..x.len()).map(|j| sys.c()[(row, j)] * x[j]).sum::<f64>()
                + sys.d()[(row, 0)] * u[0]
                + sys.d()[(row, 1)] * u[1];
            series.push(y);
        }
        if k < n_steps {
            let (mid, _) = &systems[2 * k + 1];
            let discrete = clusterflex::lti::discretize(mid, dt).unwrap();
            let inputs = [vec![wind(k), 0.0], vec![wind(k + 1), 0.0]];
            x = clusterflex::lti::simulate_outputs(&discrete, &inputs, &x)
                .unwrap()
                .final_state;
        }
    }
    TimeResponse {
        t: (0..=n_steps)
            .map(|k| request.from + k as f64 * dt)
            .collect(),
        channels: kinds
            .iter()
            .zip(values)
            .map(|(kind, values)| clusterflex::dynamics::Channel {
                name: kind.name(),
                unit: kind.unit().to_string(),
                values,
                kind: kind.clone(),
            })
            .collect(),
        stats: clusterflex::dynamics::SolverStats {
            method: clusterflex::dynamics::SolverMethod::MatrixExponential,
            n_states: 0,
            n_rhs_evaluations: 0,
            n_steps,
        },
    }
}

#[test]
fn the_interpolated_model_converges_to_the_model_rebuilt_at_every_step() {
    // 100 to 108 s of RV-1's flight: q falls from 18 to 14.8 kPa, a rises, 4.5 t of propellant drains.
    let vehicle = flight_vehicle(0.02);
    let base = request(&vehicle, 100.0, 108.0, 8.0);
    let reference = rebuilt_every_step(&vehicle, &base);
    let errors: Vec<f64> = [8.0, 4.0, 2.0, 1.0, 0.5, 0.25]
        .iter()
        .map(|&step| {
            let run = run_varying(
                &vehicle,
                &VaryingRequest {
                    slice_step: step,
                    ..base.clone()
                },
            )
            .unwrap();
            assert_eq!(run.slice_times.len(), (8.0 / step) as usize + 1);
            assert!(run.min_mac > 0.99, "{}", run.min_mac);
            relative_difference(&run.run.response, &reference)
        })
        .collect();
    eprintln!("relative differences for slice steps 8, 4, 2, 1, 0.5, 0.25 s: {errors:?}");
    // Measured: 3.0e-3, 1.3e-3, 4.5e-4, 8.0e-5, 3.4e-5, 1.2e-5: every halving of the spacing divides
    // the difference by 2.2 to 5.7, 241 over five halvings (an order of 1.6; pure linear interpolation of
    // smooth matrices would give 2). Asked: more than 1.8 per halving, 100 overall, below 3e-5 at 0.25 s.
    for pair in errors.windows(2) {
        assert!(pair[0] / pair[1] > 1.8, "{errors:?}");
    }
    assert!(errors[0] / errors[5] > 100.0, "{errors:?}");
    assert!(errors[5] < 3e-5, "{errors:?}");
}

/// A timeline whose every point is the file's `[flight]` (no engine flows, no tables, no events).
fn constant_timeline(vehicle: &mut Vehicle, end: f64) {
    let f = &vehicle.flight;
    let point = |time| FlightPoint {
        time,
        dynamic_pressure: f.dynamic_pressure,
        velocity: f.velocity,
        mach: f.mach,
        axial_acceleration: f.axial_acceleration,
        thrust: vec![],
    };
    vehicle.timeline = Some(Timeline {
        points: vec![point(0.0), point(end)],
        thrust_engines: vec![],
        tank_tables: vec![],
        engine_flows: vec![],
        booster_separation: None,
        cutoffs: vec![],
    });
}

#[test]
fn with_constant_tables_the_run_is_the_frozen_time_run() {
    let mut vehicle = parse_vehicle(RV1, "rv1.toml").unwrap();
    vehicle.scenario.as_mut().unwrap().output_step = 0.005;
    constant_timeline(&mut vehicle, 10.0);
    let request = request(&vehicle, 1.0, 4.0, 1.0);
    let run = run_varying(&vehicle, &request).unwrap();
    assert_eq!(run.slice_times, [1.0, 2.0, 3.0, 4.0]);
    assert_eq!(run.min_mac, 1.0);
    let mut frozen_vehicle = vehicle.clone();
    frozen_vehicle.timeline = None;
    frozen_vehicle.scenario.as_mut().unwrap().duration = 3.0;
    let model = clusterflex::dynamics::coupled_model(&frozen_vehicle, &request.options).unwrap();
    let frozen = simulate_linear(&model, frozen_vehicle.scenario.as_ref().unwrap()).unwrap();
    let shifted: Vec<f64> = frozen.t.iter().map(|t| t + 1.0).collect();
    for (a, b) in run.run.response.t.iter().zip(&shifted) {
        assert!((a - b).abs() < 1e-12);
    }
    let difference = relative_difference(&run.run.response, &frozen);
    eprintln!("constant tables: relative difference to the frozen run {difference:e}");
    // The ODE's relative tolerance 1e-10 on each step, accumulated over ~1e3 steps.
    assert!(difference < 1e-7, "{difference:e}");
}

#[test]
fn with_constant_tables_a_force_impulse_run_is_the_frozen_time_run() {
    // 100 kN for 20 ms at mid-core, 0.5 s into the run, with the gust: the interpolated model applies the
    // impulse as the frozen one does (a third input, constant between its edges), so with constant
    // tables the two agree to the ODE's tolerance, as without the impulse (1e-7 above).
    let mut vehicle = parse_vehicle(RV1, "rv1.toml").unwrap();
    let scenario = vehicle.scenario.as_mut().unwrap();
    scenario.output_step = 0.005;
    scenario.force_impulse = Some(clusterflex::model::ForceImpulse {
        body: 0,
        station: 0.5 * vehicle.bodies[0].length,
        amplitude: 1e5,
        start: 0.5,
        duration: 0.02,
    });
    constant_timeline(&mut vehicle, 10.0);
    let request = request(&vehicle, 1.0, 3.0, 1.0);
    let run = run_varying(&vehicle, &request).unwrap();
    let mut frozen_vehicle = vehicle.clone();
    frozen_vehicle.timeline = None;
    frozen_vehicle.scenario.as_mut().unwrap().duration = 2.0;
    let model = clusterflex::dynamics::coupled_model(&frozen_vehicle, &request.options).unwrap();
    let frozen = simulate_linear(&model, frozen_vehicle.scenario.as_ref().unwrap()).unwrap();
    let difference = relative_difference(&run.run.response, &frozen);
    eprintln!(
        "constant tables, force impulse: relative difference to the frozen run {difference:e}"
    );
    assert!(difference < 1e-7, "{difference:e}");
    // The impulse matters: the frozen run without it is far from the run with it.
    frozen_vehicle.scenario.as_mut().unwrap().force_impulse = None;
    let unforced = simulate_linear(&model, frozen_vehicle.scenario.as_ref().unwrap()).unwrap();
    let effect = relative_difference(&unforced, &frozen);
    eprintln!("the impulse's effect: {effect:e}");
    assert!(effect > 1e-2, "{effect:e}");
}

#[test]
fn a_short_span_is_the_frozen_time_run_at_its_middle() {
    // 0.1 s at max q, the gust starting at once: the parameters change by ~1e-3 relative over the span.
    let mut vehicle = flight_vehicle(0.001);
    vehicle.scenario.as_mut().unwrap().gust = Some(clusterflex::model::Gust::OneMinusCosine {
        peak_velocity: 10.0,
        start: 0.0,
        duration: 0.1,
    });
    let request = request(&vehicle, 64.95, 65.05, 1.0);
    let run = run_varying(&vehicle, &request).unwrap();
    let mut frozen_vehicle = clusterflex::model::vehicle_at(&vehicle, 65.0).unwrap();
    frozen_vehicle.scenario.as_mut().unwrap().duration = 0.1;
    let model = clusterflex::dynamics::coupled_model(&frozen_vehicle, &request.options).unwrap();
    let frozen = simulate_linear(&model, frozen_vehicle.scenario.as_ref().unwrap()).unwrap();
    let difference = relative_difference(&run.run.response, &frozen);
    eprintln!("0.1 s span: relative difference to the frozen run at its middle {difference:e}");
    assert!(difference < 1e-3, "{difference:e}");
}

fn refusal(vehicle: &Vehicle, from: f64, to: f64) -> VaryingError {
    run_varying(vehicle, &request(vehicle, from, to, 1.0)).unwrap_err()
}

#[test]
fn bad_spans_are_refused_with_the_reason() {
    let vehicle = flight_vehicle(0.01);
    let e = refusal(&vehicle, 62.0, 60.0);
    assert!(matches!(e, VaryingError::EmptySpan { .. }), "{e}");
    assert!(e.to_string().contains("must be before its end time"), "{e}");
    assert!(matches!(
        refusal(&vehicle, 60.0, 60.0),
        VaryingError::EmptySpan { .. }
    ));
    assert!(matches!(
        refusal(&vehicle, f64::NAN, 60.0),
        VaryingError::EmptySpan { .. }
    ));
    let e = refusal(&vehicle, 245.0, 255.0);
    assert!(e.to_string().contains("outside the timeline"), "{e}");
    let e = refusal(&vehicle, 170.0, 175.0);
    assert!(
        matches!(&e, VaryingError::AcrossEvent { time, .. } if *time == 171.5),
        "{e}"
    );
    assert!(e.to_string().contains("171.5 s"), "{e}");
    let e = refusal(&vehicle, 171.8, 175.0);
    assert!(
        matches!(&e, VaryingError::AcrossEvent { time, event, .. } if *time == 172.0 && event == "booster separation"),
        "{e}"
    );
    let e = run_varying(
        &vehicle,
        &VaryingRequest {
            slice_step: 0.0,
            ..request(&vehicle, 60.0, 61.0, 1.0)
        },
    )
    .unwrap_err();
    assert!(matches!(e, VaryingError::SliceStep { .. }), "{e}");
    let no_timeline = parse_vehicle(RV1, "rv1.toml").unwrap();
    let e = refusal(&no_timeline, 0.0, 1.0);
    assert!(matches!(e, VaryingError::NoTimeline), "{e}");
    // Starting at an event is allowed: from it on the new configuration holds.
    run_varying(&vehicle, &request(&vehicle, 172.0, 172.5, 1.0)).unwrap();
}
