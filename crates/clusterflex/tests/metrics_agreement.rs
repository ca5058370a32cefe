//! The summary statistics of issue 13 (one pass per evaluation, recurrences instead of a sine and
//! an exponential per sample, a library FFT) against the implementation they replaced, kept in
//! `support/metrics_oracle.rs`, on every output of RV-1's linear and nonlinear responses; and the
//! summary's negligible-signal floor.

#[path = "support/metrics_oracle.rs"]
mod metrics_oracle;

use clusterflex::dynamics::{DynamicsOptions, NonlinearSettings};
use clusterflex::model::parse_vehicle;
use clusterflex::report::metrics::{signal_metrics, NEGLIGIBLE_FRACTION};
use clusterflex::simulate::{run_simulation, SimulateRequest, SimulationRun, Solver};

/// Largest relative difference of a dominant frequency allowed. The two implementations run the
/// same Levenberg–Marquardt iterations and differ only in rounding (sums in another order, the
/// oscillator by recurrence to ~3e-14); the fit stops at a relative step of 1e-13 in frequency, or
/// on an absolute cost decrease of 1e-30, which leaves up to 4e-8 on RV-1's linear outputs and
/// 2e-7 on its nonlinear ones (observed).
const FREQUENCY_AGREEMENT: f64 = 1e-6;

fn rv1_run(solver: Solver) -> SimulationRun {
    let text = include_str!("../../../examples/rv1.toml");
    let vehicle = parse_vehicle(text, "rv1.toml").expect("RV-1 is valid");
    let request = SimulateRequest {
        options: DynamicsOptions::for_vehicle(&vehicle),
        solver,
        duration: None,
    };
    run_simulation(&vehicle, &request).expect("RV-1 simulates")
}

#[track_caller]
fn check_agreement(run: &SimulationRun) {
    let t = &run.response.t;
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let mut n_compared = 0;
    for channel in &run.response.channels {
        let new = signal_metrics(t, &channel.values).expect("a valid signal");
        let old = metrics_oracle::dominant_frequency_oracle(dt, &channel.values);
        match (old, new.dominant_frequency_hz) {
            (Some(old), Some(new)) => {
                let difference = (new - old).abs() / old;
                assert!(
                    difference < FREQUENCY_AGREEMENT,
                    "{}: {new} Hz against {old} Hz before ({difference:.1e} relative)",
                    channel.name
                );
                n_compared += 1;
            }
            (None, None) => {}
            (old, new) => panic!("{}: {new:?} Hz against {old:?} Hz before", channel.name),
        }
    }
    // 33 of RV-1's 36 outputs have a frequency (the others hold under a cycle or none explains 10 %).
    assert!(n_compared >= 30, "{n_compared} compared");
}

#[test]
fn summary_statistics_agree_with_the_replaced_implementation() {
    check_agreement(&rv1_run(Solver::Linear));
    check_agreement(&rv1_run(Solver::Nonlinear(NonlinearSettings::default())));
}

#[test]
fn the_summary_gives_no_frequency_to_rounding_noise() {
    let run = rv1_run(Solver::Linear);
    let metrics = run.channel_metrics();
    assert_eq!(metrics.len(), run.response.channels.len());
    // Computed once: a second call returns the same storage.
    assert!(std::ptr::eq(metrics, run.channel_metrics()));
    let largest = |unit: &str| {
        metrics
            .iter()
            .filter(|(_, u, _)| u == unit)
            .fold(0.0, |m: f64, (_, _, s)| m.max(s.peak_to_peak))
    };
    let mut n_negligible = 0;
    for (name, unit, m) in metrics {
        let full = signal_metrics(&run.response.t, &run.response.channel(name).unwrap().values)
            .expect("a valid signal");
        if m.peak_to_peak < NEGLIGIBLE_FRACTION * largest(unit) {
            assert_eq!(m.dominant_frequency_hz, None, "{name}");
            n_negligible += 1;
        } else {
            assert_eq!(*m, full, "{name}");
        }
    }
    // RV-1 is symmetric: its antisymmetric modal coordinates stay at rounding level (≤ 2e-14).
    assert!(n_negligible >= 4, "{n_negligible} negligible channels");
}
