//! Timing of the main operations on an 80-state system (40 lightly damped modes, made dense by
//! an orthogonal similarity). Run with `cargo run --release -p clusterflex-lti --example lti_timing`.

use std::time::Instant;

use clusterflex_lti::{
    adaptive_grid, discretize, margins, nyquist_closed_loop_unstable_count, poles,
    simulate_discrete, siso, SignalNames, StateSpace,
};
use faer::Mat;

fn dense_modal_system(n_modes: usize) -> StateSpace {
    let n = 2 * n_modes;
    let a_modal = Mat::from_fn(n, n, |row, col| {
        let mode = row / 2;
        let omega = 1.0 + 2.0 * mode as f64;
        let zeta = 0.005 + 0.001 * (mode % 4) as f64;
        match (row % 2, col as isize - 2 * mode as isize) {
            (0, 1) => 1.0,
            (1, 0) => -omega * omega,
            (1, 1) => -2.0 * zeta * omega,
            _ => 0.0,
        }
    });
    let w = Mat::from_fn(n, 1, |row, _| 1.0 + (row % 3) as f64);
    let w_norm2: f64 = (0..n).map(|row| w[(row, 0)] * w[(row, 0)]).sum();
    let t = Mat::<f64>::identity(n, n) - (2.0 / w_norm2) * (&w * w.transpose());
    let b = Mat::from_fn(n, 1, |row, _| if row % 2 == 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, col| if col % 2 == 0 { 0.1 } else { 0.0 });
    StateSpace::new(
        &t * &a_modal * &t,
        &t * &b,
        &c * &t,
        Mat::zeros(1, 1),
        SignalNames {
            states: (0..n).map(|idx| format!("x{idx}")).collect(),
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        },
    )
    .expect("valid system")
}

fn time<T>(label: &str, repeats: u32, mut work: impl FnMut() -> T) -> T {
    let mut result = work();
    let start = Instant::now();
    for _ in 0..repeats {
        result = work();
    }
    let per_call = start.elapsed().as_secs_f64() / repeats as f64;
    println!("{label:<48} {:>9.3} ms", per_call * 1e3);
    result
}

fn main() {
    let sys = dense_modal_system(40);
    println!("n_states = {}", sys.n_states());
    let found = time("poles (eigen with vectors)", 20, || poles(&sys).unwrap());
    let channel = time("siso (Hessenberg reduction)", 20, || {
        siso(&sys, 0, 0).unwrap()
    });
    let grid = time("adaptive_grid, 1000 points", 20, || {
        adaptive_grid(&found, 0.1, 1000.0, 1000).unwrap()
    });
    time("frequency response, 1000 points", 20, || {
        grid.iter()
            .map(|&omega| channel.response(omega).unwrap())
            .collect::<Vec<_>>()
    });
    let loop_margins = time("margins on the 1000-point grid", 10, || {
        margins(|omega| channel.response(omega), &grid).unwrap()
    });
    println!(
        "  ({} phase crossovers, {} gain crossovers)",
        loop_margins.gain_margins.len(),
        loop_margins.phase_margins.len()
    );
    let count = time("Nyquist count", 5, || {
        nyquist_closed_loop_unstable_count(|s| channel.transfer(s), &found, &grid).unwrap()
    });
    println!("  (closed-loop unstable: {})", count.closed_loop_unstable);
    let discrete = time("discretize, dt = 1 ms (ZOH + FOH)", 20, || {
        discretize(&sys, 1e-3).unwrap()
    });
    let inputs: Vec<Vec<f64>> = (0..10_000).map(|k| vec![(0.01 * k as f64).sin()]).collect();
    let x0 = vec![0.0; sys.n_states()];
    time("simulate 10 000 steps (10 s at 1 kHz)", 20, || {
        simulate_discrete(&discrete, &inputs, &x0).unwrap()
    });
}
