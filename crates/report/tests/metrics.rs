//! Metrics against hand-computed values on synthetic signals.
use clusterflex_report::metrics::{compare, finding, signal_metrics, ChangePercent, SignalMetrics};
use std::f64::consts::PI;

fn sampled(duration_s: f64, dt: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let n_samples = (duration_s / dt).round() as usize + 1;
    let t: Vec<f64> = (0..n_samples).map(|i| i as f64 * dt).collect();
    let y = t.iter().map(|&t| f(t)).collect();
    (t, y)
}

#[track_caller]
fn check_frequency(
    duration_s: f64,
    dt: f64,
    expected_hz: f64,
    tolerance_rel: f64,
    f: impl Fn(f64) -> f64,
) {
    let (t, y) = sampled(duration_s, dt, f);
    let m = signal_metrics(&t, &y).unwrap();
    let got = m.dominant_frequency_hz.unwrap();
    assert!(
        ((got - expected_hz) / expected_hz).abs() < tolerance_rel,
        "expected {expected_hz} Hz, got {got} Hz"
    );
}

#[test]
fn print_cases() {
    for (dur, f0) in [(10.0, 3.7), (1.0, 2.3), (1.0, 1.3), (2.0, 1.0), (1.0, 3.0)] {
        let (t, y) = sampled(dur, 1e-3, |t| 2.0 * (2.0 * PI * f0 * t + 0.4).sin());
        let m = signal_metrics(&t, &y).unwrap();
        println!("{dur} {f0} {:?}", m);
    }
    let (t, y) = sampled(4.0, 1e-3, |t| (-0.8 * t).exp() * (2.0 * PI * 1.5 * t).sin());
    println!("decay {:?}", signal_metrics(&t, &y).unwrap());
    let (t, y) = sampled(4.0, 1e-3, |t| {
        (2.0 * PI * 1.5 * t).sin() + 0.3 * (2.0 * PI * 7.0 * t).sin()
    });
    println!("two {:?}", signal_metrics(&t, &y).unwrap());
}
