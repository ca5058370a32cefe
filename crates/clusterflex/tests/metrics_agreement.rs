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

/// Largest relative difference of a dominant frequency allowed. The oracle runs Gauss–Newton
/// Levenberg–Marquardt steps, which on a single damped sine fitted to a signal of several modes
/// converge only linearly along a flat valley and stop at 100 iterations on four of RV-1's linear
/// outputs (modal_7, 8, 12, 15) before reaching the minimum; the library takes Newton steps (the
/// exact Hessian) and converges there, to the same cost within 7 digits. The gap is the oracle's
/// unconverged remainder: observed up to 2.3e-6 (modal_15), 1.2e-7 on the others. 1e-5 of a
/// frequency near 0.15 Hz is 1.5e-6 Hz, far below the 0.1 Hz a 10 s record resolves, so the
/// summaries a user reads are the same.
const FREQUENCY_AGREEMENT: f64 = 1e-5;

/// Channels of RV-1 whose frequency the Gauss–Newton oracle leaves short of the minimum by more
/// than 1e-7 are at most these many (see [`FREQUENCY_AGREEMENT`]); every other channel agrees to
/// [`CONVERGED_AGREEMENT`].
const MAX_UNCONVERGED_IN_ORACLE: usize = 4;

/// Relative agreement where the oracle converged: both sit at the same minimum, and the fit's
/// sums carry a relative rounding of ~1e-13, which the flat valley amplifies to the 2.6e-8 observed
/// (angle_of_attack).
const CONVERGED_AGREEMENT: f64 = 1e-7;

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

/// Compares the summary's frequencies with the oracle's on every channel the summary does not call
/// rounding noise (RV-1's antisymmetric modal coordinates, ≤ 2e-14, whose "frequency" is a fit to
/// rounding and moves by up to 6 % between any two minimizers).
#[track_caller]
fn check_agreement(run: &SimulationRun) {
    let t = &run.response.t;
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let (mut n_compared, mut n_unconverged) = (0, 0);
    for (name, _, summary) in run.channel_metrics() {
        let values = &run
            .response
            .channel(name)
            .expect("a summarized channel")
            .values;
        let new = signal_metrics(t, values).expect("a valid signal");
        let negligible =
            summary.dominant_frequency_hz.is_none() && new.dominant_frequency_hz.is_some();
        if negligible {
            continue;
        }
        let old = metrics_oracle::dominant_frequency_oracle(dt, values);
        match (old, new.dominant_frequency_hz) {
            (Some(old), Some(new)) => {
                let difference = (new - old).abs() / old;
                assert!(
                    difference < FREQUENCY_AGREEMENT,
                    "{name}: {new} Hz against {old} Hz before ({difference:.1e} relative)"
                );
                n_unconverged += usize::from(difference >= CONVERGED_AGREEMENT);
                n_compared += 1;
            }
            (None, None) => {}
            (old, new) => panic!("{name}: {new:?} Hz against {old:?} Hz before"),
        }
    }
    assert!(
        n_unconverged <= MAX_UNCONVERGED_IN_ORACLE,
        "{n_unconverged} channels differ by more than {CONVERGED_AGREEMENT:e}"
    );
    // 33 of RV-1's 36 outputs have a frequency, 6 of them rounding noise.
    assert!(n_compared >= 25, "{n_compared} compared");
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
