//! Structural loads (docs/loads.md §6): free ends, inertia relief in closed form, force summation
//! against mode displacement, connection forces in the rigid limit and in balance, axial load.

mod common;
use clusterflex_dynamics::*;
use clusterflex_model::{ConnectionKind, ForceImpulse, GimbalPulse, Vehicle};
use common::*;

/// The run and its loads at `stations`, by the linear model or the nonlinear equations.
fn loads_of(
    nonlinear: bool,
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    scenario: &clusterflex_model::Scenario,
    stations: &LoadStations,
) -> (TimeResponse, LoadHistory) {
    let cm = coupled_model(vehicle, options).unwrap();
    let lm = load_model(vehicle, &cm, stations).unwrap();
    if nonlinear {
        simulate_nonlinear_with_loads(&cm, &lm, scenario, &NonlinearSettings::default()).unwrap()
    } else {
        simulate_linear_with_loads(&cm, &lm, scenario).unwrap()
    }
}

fn linear_loads(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    scenario: &clusterflex_model::Scenario,
    stations: &LoadStations,
) -> (TimeResponse, LoadHistory) {
    loads_of(false, vehicle, options, scenario, stations)
}

/// Largest |value| over a body's stations and all samples.
fn body_peak(h: &LoadHistory, body: usize, f: impl Fn(&SectionLoads) -> &[f64]) -> f64 {
    h.body_sections(body)
        .map(|s| peak(f(s)))
        .fold(0.0, f64::max)
}

/// max over samples of |V| and |M| at every body's nose and tail relative to the body's peaks.
fn free_end_residual(h: &LoadHistory, n_bodies: usize) -> f64 {
    let mut worst = 0.0_f64;
    for b in 0..n_bodies {
        let sections: Vec<&SectionLoads> = h.body_sections(b).collect();
        let shear_peak = body_peak(h, b, |s| &s.planes[0].shear);
        let moment_peak = body_peak(h, b, |s| &s.planes[0].moment);
        let axial_peak = body_peak(h, b, |s| &s.axial);
        assert!(shear_peak > 0.0 && moment_peak > 0.0 && axial_peak > 0.0);
        for end in [sections[0], sections[sections.len() - 1]] {
            worst = worst
                .max(peak(&end.planes[0].shear) / shear_peak)
                .max(peak(&end.planes[0].moment) / moment_peak)
                .max(peak(&end.axial) / axial_peak);
        }
    }
    worst
}

#[test]
fn free_ends_carry_no_load_linear_and_nonlinear() {
    let vehicle = rv1();
    let mut sc = vehicle.scenario.clone().unwrap();
    sc.duration = 2.0;
    sc.output_step = 5e-3;
    for connection in [ConnectionKind::Elastic, ConnectionKind::Rigid] {
        let options = DynamicsOptions {
            n_modes: 12,
            connection: Some(connection),
            ..DynamicsOptions::for_vehicle(&vehicle)
        };
        let stations = LoadStations::default();
        let (_, lin) = linear_loads(&vehicle, &options, &sc, &stations);
        let (_, nl) = loads_of(true, &vehicle, &options, &sc, &stations);
        let (r_lin, r_nl) = (free_end_residual(&lin, 3), free_end_residual(&nl, 3));
        println!("{connection:?}: free-end residual linear {r_lin:.2e}, nonlinear {r_nl:.2e}");
        // Sums of ~10³ items whose moments about the CG reach 10⁶ × the residual's scale: round-off
        // (≈ 1e-16 × 10³ × the largest item) stays below 1e-10 of the peaks.
        assert!(r_lin < 1e-10, "{r_lin}");
        assert!(r_nl < 1e-10, "{r_nl}");
        // The two solvers' loads agree to the nonlinear effects of a 0.02 rad gust (docs/dynamics.md §10).
        let core_moment = |h: &LoadHistory| {
            h.body_sections(0)
                .map(|s| peak(&s.planes[0].moment))
                .fold(0.0, f64::max)
        };
        let (m_lin, m_nl) = (core_moment(&lin), core_moment(&nl));
        assert!((m_lin / m_nl - 1.0).abs() < 0.01, "{m_lin} {m_nl}");
    }
}

#[test]
fn free_ends_carry_no_load_under_a_force_impulse_linear_and_nonlinear() {
    // 100 kN for 20 ms at mid-core and at mid-booster: the force is one of the applied forces the
    // summation must hold, so leaving it out would leave its size at the far free end.
    let vehicle = rv1();
    let options = DynamicsOptions {
        n_modes: 12,
        ..DynamicsOptions::for_vehicle(&vehicle)
    };
    for (body, station) in [(0, 20.0), (1, 10.0)] {
        let mut sc = vehicle.scenario.clone().unwrap();
        sc.duration = 0.6;
        sc.output_step = 2e-3;
        sc.force_impulse = Some(ForceImpulse {
            body,
            station,
            amplitude: 1.0e5,
            start: 0.2,
            duration: 0.02,
        });
        let stations = LoadStations::default();
        let (_, lin) = linear_loads(&vehicle, &options, &sc, &stations);
        let (_, nl) = loads_of(true, &vehicle, &options, &sc, &stations);
        let (r_lin, r_nl) = (free_end_residual(&lin, 3), free_end_residual(&nl, 3));
        println!(
            "impulse on body {body}: free-end residual linear {r_lin:.2e}, nonlinear {r_nl:.2e}"
        );
        // The round-off bound of `free_ends_carry_no_load_linear_and_nonlinear`.
        assert!(r_lin < 1e-10, "{r_lin}");
        assert!(r_nl < 1e-10, "{r_nl}");
        // The impulse shows in the loaded body's moment: its peak over the run exceeds the gust's alone.
        let mut gust_only = sc.clone();
        gust_only.force_impulse = None;
        let (_, plain) = linear_loads(&vehicle, &options, &gust_only, &stations);
        let moment = |h: &LoadHistory| body_peak(h, body, |s| &s.planes[0].moment);
        assert!(
            moment(&lin) > 1.05 * moment(&plain),
            "{} {}",
            moment(&lin),
            moment(&plain)
        );
    }
}

/// A uniform free–free beam with a gimballed engine at station `engine_x`, no aerodynamics, open
/// loop, the gimbal commanded to `delta` from t = 0 (the actuator lag makes the tip force grow).
fn tip_force_beam(engine_x: f64, thrust: f64, ei: f64, damping: f64) -> Vehicle {
    let body = format!(
        "engines = [{{ name = \"e\", x = {engine_x}, thrust = {thrust}, gimbaled = true }}]"
    );
    let mut v = beam_vehicle(&body, &flight(0.0, 500.0, thrust / (M * L), damping), "");
    for s in &mut v.bodies[0].stations {
        s.bending_stiffness = ei;
        s.radius = Some(2.0);
    }
    v
}

fn tip_scenario(duration: f64, step: f64, delta: f64) -> clusterflex_model::Scenario {
    let mut sc = scenario(duration, step, None);
    sc.gimbal_pulse = Some(GimbalPulse {
        start: 0.0,
        duration: 2.0 * duration,
        amplitude: delta,
    });
    sc
}

fn open_loop(n_modes: usize) -> DynamicsOptions {
    DynamicsOptions {
        n_modes,
        control: ControlKind::Off,
        aero: false,
        slosh: false,
        ..DynamicsOptions::default()
    }
}

/// Inertia relief of a uniform free–free beam (length L, mass M L) under a lateral force F at its
/// tail: a₂(s) = (F/(M L)) (6 s/L − 2), so V = F (3ξ² − 2ξ) and M = F L (ξ³ − ξ²), ξ = x/L; the
/// tail station's cut is aft of the force (V = 0 there).
fn inertia_relief(force: f64, x: f64) -> (f64, f64) {
    let xi = x / L;
    let shear = if x < L {
        force * (3.0 * xi * xi - 2.0 * xi)
    } else {
        0.0
    };
    (shear, force * L * (xi.powi(3) - xi * xi))
}

#[test]
fn rigid_free_free_beam_under_a_tip_force_carries_the_inertia_relief_moment() {
    let thrust = 2.0e5;
    let vehicle = tip_force_beam(L, thrust, 1.0e13, 0.0);
    let sc = tip_scenario(1.0, 0.01, 0.02);
    let stations = LoadStations::Given(vec![(0..=16).map(|k| k as f64 * L / 16.0).collect()]);
    for nonlinear in [false, true] {
        let (r, h) = loads_of(nonlinear, &vehicle, &open_loop(0), &sc, &stations);
        let gimbal = values(&r, "gimbal");
        // The tip force: T δ (linear), T sin δ (nonlinear, thrust along the turned nozzle).
        let force: Vec<f64> = gimbal
            .iter()
            .map(|&d| thrust * if nonlinear { d.sin() } else { d })
            .collect();
        let (f_peak, mut worst_v, mut worst_m) = (peak(&force), 0.0_f64, 0.0_f64);
        for s in &h.sections {
            for (k, &f) in force.iter().enumerate() {
                let (v, m) = inertia_relief(f, s.x);
                worst_v = worst_v.max((s.planes[0].shear[k] - v).abs() / f_peak);
                worst_m = worst_m.max((s.planes[0].moment[k] - m).abs() / (f_peak * L));
            }
        }
        println!("nonlinear {nonlinear}: inertia relief error V {worst_v:.2e}, M {worst_m:.2e} (of F, F L)");
        if !nonlinear {
            // Line load of the 2 m shell: N/(2πR) + |M|/(πR²) with N = M x a ahead of the engine.
            let a = thrust / (M * L);
            let mut worst_n = 0.0_f64;
            for s in &h.sections {
                let n_eq = s.line_load().expect("the beam has a radius");
                for (k, &f) in force.iter().enumerate() {
                    let axial = if s.x < L { M * s.x * a } else { 0.0 };
                    let m = inertia_relief(f, s.x).1;
                    let expected = axial / (2.0 * std::f64::consts::PI * 2.0)
                        + m.abs() / (std::f64::consts::PI * 4.0);
                    worst_n = worst_n.max((n_eq[k] - expected).abs() / (thrust / 2.0));
                }
            }
            assert!(worst_n < 1e-12, "{worst_n}");
        }
        // Exact Gauss quadrature of a quadratic load: round-off of sums of ~100 terms.
        assert!(worst_v < 1e-9 && worst_m < 1e-9, "{worst_v} {worst_m}");
        assert!(peak(&h.sections[8].planes[0].moment) > 0.1 * f_peak * L / 8.0);
    }
}

#[test]
fn axial_load_is_zero_at_the_nose_and_thrust_minus_mass_ahead_times_acceleration_at_the_engine() {
    let (thrust, engine_x) = (4.0e5, 30.0);
    let vehicle = tip_force_beam(engine_x, thrust, 1.0e10, 0.02);
    let sc = tip_scenario(0.5, 0.01, 0.01);
    let stations = LoadStations::Given(vec![vec![0.0, 10.0, engine_x, 35.0, L]]);
    let a = thrust / (M * L);
    for nonlinear in [false, true] {
        let (_, h) = loads_of(nonlinear, &vehicle, &open_loop(4), &sc, &stations);
        let n = |i: usize| &h.sections[i].axial;
        // The station's cut is just forward of it: the engine plane's holds the mass ahead, M x_e.
        let expected = [
            0.0,
            M * 10.0 * a,
            M * engine_x * a,
            M * 35.0 * a - thrust,
            0.0,
        ];
        let mut worst = 0.0_f64;
        for (i, e) in expected.iter().enumerate() {
            for v in n(i) {
                worst = worst.max((v - e).abs() / thrust);
            }
        }
        // and at the engine plane that is T − (mass aft) a
        assert!((expected[2] - (thrust - M * (L - engine_x) * a)).abs() < 1e-9 * thrust);
        println!("nonlinear {nonlinear}: axial load error {worst:.2e} of T");
        // Linear: exact (trim). Nonlinear: the thrust turns by δ − w′ ≤ 0.01 rad and the axial
        // acceleration follows T cos(δ − w′): cos − 1 ≤ 5e-5, plus the inertia of the rotation.
        let tol = if nonlinear { 1e-4 } else { 1e-12 };
        assert!(worst < tol, "{worst}");
        // Stations that leave out the nose and the tail cut the same way.
        let some = LoadStations::Given(vec![vec![35.0, 10.0]]);
        let (_, h2) = loads_of(nonlinear, &vehicle, &open_loop(4), &sc, &some);
        for (s, e) in h2.sections.iter().zip([expected[1], expected[3]]) {
            assert!((s.axial[0] - e).abs() < 1e-9 * thrust, "{} {e}", s.axial[0]);
        }
    }
}

/// Max over the interior stations of |M − inertia relief| at the last sample, relative to F L.
fn moment_error(h: &LoadHistory, force: f64, modal: bool) -> f64 {
    let last = h.t.len() - 1;
    h.sections
        .iter()
        .filter(|s| s.x > 0.0 && s.x < L)
        .map(|s| {
            let p = &s.planes[0];
            let m = if modal {
                p.moment_modal.as_ref().unwrap()[last]
            } else {
                p.moment[last]
            };
            (m - inertia_relief(force, s.x).1).abs() / (force * L)
        })
        .fold(0.0, f64::max)
}

#[test]
fn force_summation_is_exact_with_few_modes_where_mode_displacement_converges() {
    // Quasi-static: the lowest mode (1.4e4 rad/s) is 1400 times the actuator's 10 rad/s, so the elastic
    // accelerations are (1/1400)² of the static deflection's; the axial load on that deflection
    // (P-delta) is T L²/EI = 3e-7 of F L. Both bound the force summation's departure from the closed
    // form; the mode-displacement form has in addition the static deflection of the dropped modes.
    let thrust = 2.0e5;
    let vehicle = tip_force_beam(L, thrust, 1.0e15, 0.05);
    let sc = tip_scenario(1.0, 0.01, 0.02);
    let stations = LoadStations::Given(vec![(0..=16).map(|k| k as f64 * L / 16.0).collect()]);
    let mut rows = Vec::new();
    for n_modes in [2, 4, 8, 16] {
        let (r, h) = linear_loads(&vehicle, &open_loop(n_modes), &sc, &stations);
        let force = thrust * values(&r, "gimbal").last().unwrap();
        let (fs, md) = (
            moment_error(&h, force, false),
            moment_error(&h, force, true),
        );
        println!("{n_modes:>2} modes: |M_fs − exact| {fs:.2e}, |M_md − exact| {md:.2e} of F L");
        rows.push((n_modes, fs, md));
    }
    for w in rows.windows(2) {
        let rate = (w[0].2 / w[1].2).log2();
        println!(
            "mode displacement converges like n^-{rate:.2} from {} to {} modes",
            w[0].0, w[1].0
        );
        assert!(w[1].2 < w[0].2, "mode displacement converges");
    }
    for &(_, fs, md) in &rows {
        assert!(fs < 1e-6, "{fs}");
        assert!(
            md > 10.0 * fs,
            "few modes: force summation is the more accurate ({fs} vs {md})"
        );
    }
    assert!(
        rows[0].2 > 1e-2,
        "two modes miss a percent of the moment: {}",
        rows[0].2
    );
}

/// Largest relative difference of the force-summation connection forces of two runs.
fn connection_gap(a: &LoadHistory, b: &LoadHistory) -> f64 {
    a.connections
        .iter()
        .zip(&b.connections)
        .map(|(x, y)| relative_difference(&x.planes[0].force, &y.planes[0].force))
        .fold(0.0, f64::max)
}

#[test]
fn rigid_connection_forces_are_the_stiff_limit_of_elastic_ones() {
    let vehicle = rv1();
    let mut sc = vehicle.scenario.clone().unwrap();
    sc.duration = 2.0;
    sc.output_step = 5e-3;
    let options = |connection| DynamicsOptions {
        n_modes: 12,
        connection: Some(connection),
        ..DynamicsOptions::for_vehicle(&vehicle)
    };
    let stations = LoadStations::Nodes(4);
    let (_, rigid) = linear_loads(&vehicle, &options(ConnectionKind::Rigid), &sc, &stations);
    let mut gaps = Vec::new();
    for scale in [1e2, 1e3, 1e4] {
        let mut v = vehicle.clone();
        for c in &mut v.connections {
            c.lateral_stiffness = c.lateral_stiffness.map(|k| k * scale);
        }
        let (_, elastic) = linear_loads(&v, &options(ConnectionKind::Elastic), &sc, &stations);
        let gap = connection_gap(&elastic, &rigid);
        println!("k × {scale:.0e}: connection forces differ from the rigid ones by {gap:.2e}");
        gaps.push(gap);
    }
    // Each tenfold stiffness takes the gap down tenfold (1/k), within 30 %.
    for w in gaps.windows(2) {
        let ratio = w[0] / w[1];
        assert!((ratio / 10.0 - 1.0).abs() < 0.3, "{ratio}");
    }
    assert!(gaps[2] < 1e-3, "{}", gaps[2]);
}

#[test]
fn connection_spring_forces_balance_each_booster_as_the_modes_grow() {
    // The mode-displacement forces k Δ + c Δ̇ of a booster's connections against the ones its balance
    // (its inertia and applied forces) requires, which the force summation uses: lateral force sum.
    let vehicle = rv1();
    let mut sc = vehicle.scenario.clone().unwrap();
    sc.duration = 2.0;
    sc.output_step = 5e-3;
    let mut mismatch = Vec::new();
    for n_modes in [6, 12, 24] {
        let options = DynamicsOptions {
            n_modes,
            connection: Some(ConnectionKind::Elastic),
            ..DynamicsOptions::for_vehicle(&vehicle)
        };
        let (_, h) = linear_loads(&vehicle, &options, &sc, &LoadStations::Nodes(4));
        let mut worst = 0.0_f64;
        for booster in 1..3 {
            let mine: Vec<&ConnectionLoads> = h
                .connections
                .iter()
                .filter(|c| c.booster == booster)
                .collect();
            let sum = |f: &dyn Fn(&ConnectionLoads) -> &[f64]| -> Vec<f64> {
                (0..h.t.len())
                    .map(|k| mine.iter().map(|c| f(c)[k]).sum())
                    .collect()
            };
            let balance = sum(&|c| &c.planes[0].force);
            let springs = sum(&|c| c.planes[0].force_modal.as_ref().unwrap());
            let scale = mine
                .iter()
                .map(|c| peak(&c.planes[0].force))
                .fold(0.0, f64::max);
            let diff = balance
                .iter()
                .zip(&springs)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            worst = worst.max(diff / scale);
        }
        println!(
            "{n_modes} modes: Σ (k Δ + c Δ̇) − booster balance = {worst:.2e} of the peak force"
        );
        mismatch.push(worst);
    }
    assert!(
        mismatch[1] < mismatch[0] && mismatch[2] < mismatch[1],
        "{mismatch:?}"
    );
    assert!(mismatch[2] < 0.05, "{mismatch:?}");
}

#[test]
fn a_radius_is_given_at_every_station_of_a_body_or_at_none() {
    let text = format!(
        "name = \"beam\"\n[[bodies]]\nname = \"core\"\nlength = {L}\n\
         stations = [{{ x = 0.0, m = {M}, EI = 1.0e13, radius = 1.5 }}, {{ x = {L}, m = {M}, EI = 1.0e13 }}]\n\
         [flight]\n{}",
        flight(0.0, 500.0, 1.0, 0.0)
    );
    let err = clusterflex_model::parse_vehicle(&text, "beam.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("bodies[0].stations[1].radius"), "{err}");
    let good = text.replace("EI = 1.0e13 }]", "EI = 1.0e13, radius = 2.5 }]");
    let v = clusterflex_model::parse_vehicle(&good, "beam.toml").unwrap();
    // linear between the stations
    assert!((v.bodies[0].radius_at(L / 2.0).unwrap() - 2.0).abs() < 1e-12);
}

#[test]
fn free_ends_carry_no_load_with_a_moving_engine_gravity_a_filter_and_rotational_springs() {
    // Every item the simpler runs leave out: the moving engine mass (its δ̈ and rotation), gravity
    // (nonlinear model), a bending filter in the loop, a gimbal pulse, and rotational connection
    // springs, whose moments are unknowns of the booster balance.
    let mut vehicle = rv1_filtered_with_engine_mass();
    for c in &mut vehicle.connections {
        c.rotational_stiffness = 5.0e8;
    }
    let options = DynamicsOptions {
        n_modes: 8,
        gravity: true,
        connection: Some(ConnectionKind::Elastic),
        ..DynamicsOptions::for_vehicle(&vehicle)
    };
    let mut sc = scenario(2.0, 0.005, gust(5.0, 0.2, 1.0));
    sc.gimbal_pulse = Some(GimbalPulse {
        start: 1.0,
        duration: 0.2,
        amplitude: 1e-3,
    });
    for nonlinear in [false, true] {
        let (_, h) = loads_of(nonlinear, &vehicle, &options, &sc, &LoadStations::Nodes(8));
        let r = free_end_residual(&h, 3);
        println!("nonlinear {nonlinear}: free-end residual {r:.2e}");
        // As in the plain runs: round-off of the item sums.
        assert!(r < 1e-10, "{r}");
        let moment = h
            .connections
            .iter()
            .map(|c| peak(&c.planes[0].moment))
            .fold(0.0, f64::max);
        assert!(moment > 0.0, "the rotational springs carry moment");
    }
}

/// The extremes the envelope shows, by the plain running comparison (the first sample of a tie,
/// NaN passed over): the vectorized `Extremes::of` must pick the same values and times, ties
/// (±0 included), NaNs, infinities, lengths that are not whole lanes and empty inputs included.
#[test]
fn extremes_are_the_first_sample_of_each_extreme() {
    let running = |t: &[f64], v: &[f64]| {
        let mut e = (f64::INFINITY, f64::NAN, f64::NEG_INFINITY, f64::NAN);
        for (&tk, &x) in t.iter().zip(v) {
            if x < e.0 {
                (e.0, e.1) = (x, tk);
            }
            if x > e.2 {
                (e.2, e.3) = (x, tk);
            }
        }
        e
    };
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    let cases: Vec<Vec<f64>> = vec![
        vec![],
        vec![f64::NAN; 6],
        vec![0.0, -0.0, 1.0, -0.0, 0.0, 1.0, 1.0],
        vec![-0.0, 0.0, -1.0, -1.0, 3.0, f64::NAN, 3.0],
        vec![f64::INFINITY, 2.0, f64::NEG_INFINITY, 2.0, f64::INFINITY],
        vec![f64::INFINITY, f64::INFINITY],
        vec![f64::NEG_INFINITY, f64::NAN, f64::NEG_INFINITY],
        (0..1001).map(|k| ((k * 37) % 101) as f64 - 50.0).collect(),
        (0..10).map(|k| (k as f64 * 0.7).sin()).collect(),
    ];
    for v in &cases {
        for n_t in [v.len(), v.len().saturating_sub(3)] {
            let t: Vec<f64> = (0..n_t).map(|k| 0.001 * k as f64).collect();
            let e = Extremes::of(&t, v);
            let r = running(&t, v);
            assert!(
                same(e.min, r.0) && same(e.t_min, r.1) && same(e.max, r.2) && same(e.t_max, r.3),
                "{v:?} over {n_t} times: {e:?} against {r:?}"
            );
        }
    }
}
