//! Structural loads (docs/loads.md §6): free ends, inertia relief in closed form, force summation
//! against mode displacement, connection forces in the rigid limit and in balance, axial load.

mod common;
use clusterflex_dynamics::*;
use clusterflex_model::{ConnectionKind, Vehicle};
use common::*;

fn linear_loads(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    scenario: &clusterflex_model::Scenario,
    stations: &LoadStations,
) -> (TimeResponse, LoadHistory) {
    let cm = coupled_model(vehicle, options).unwrap();
    let lm = load_model(vehicle, &cm, stations).unwrap();
    simulate_linear_with_loads(&cm, &lm, scenario).unwrap()
}

fn nonlinear_loads(
    vehicle: &Vehicle,
    options: &DynamicsOptions,
    scenario: &clusterflex_model::Scenario,
    stations: &LoadStations,
) -> (TimeResponse, LoadHistory) {
    let cm = coupled_model(vehicle, options).unwrap();
    let lm = load_model(vehicle, &cm, stations).unwrap();
    simulate_nonlinear_with_loads(&cm, &lm, scenario, &NonlinearSettings::default()).unwrap()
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
        let (_, nl) = nonlinear_loads(&vehicle, &options, &sc, &stations);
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
