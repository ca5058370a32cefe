//! Timing of the frequency-domain jobs on RV-1 (20 modes, slosh on): the characterized open- and
//! closed-loop poles and the margins on a 1000-point adaptive grid, from a built coupled model.
//! A benchmark, not a test: `cargo run --release -p clusterflex --example frequency_timing`.

use clusterflex::dynamics::{coupled_model, DynamicsOptions};
use clusterflex::frequency::{margins_of, margins_table, poles_of, LoopCriteria};
use clusterflex::model::parse_vehicle;
use std::time::{Duration, Instant};

fn best_of<T>(n_runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut last = None;
    for _ in 0..n_runs {
        let start = Instant::now();
        last = Some(f());
        best = best.min(start.elapsed());
    }
    (best, last.expect("at least one run"))
}

fn main() {
    let vehicle = parse_vehicle(include_str!("../../../examples/rv1.toml"), "rv1.toml")
        .expect("RV-1 is valid");
    let options = DynamicsOptions::for_vehicle(&vehicle);
    let (t_model, cm) = best_of(3, || {
        coupled_model(&vehicle, &options).expect("RV-1 builds")
    });
    let criteria = LoopCriteria::default();
    let (t_poles, _) = best_of(10, || poles_of(&cm).expect("poles"));
    let (t_margins, run) = best_of(10, || margins_of(&cm, &criteria).expect("margins"));
    print!("{}", margins_table(&vehicle, &run));
    println!(
        "\ncoupled model (structure, modes, slosh): {:8.2} ms (not part of the target)",
        t_model.as_secs_f64() * 1e3
    );
    println!(
        "poles, open and closed loop:             {:8.2} ms",
        t_poles.as_secs_f64() * 1e3
    );
    println!(
        "margins, {} points:                    {:8.2} ms",
        criteria.n_points,
        t_margins.as_secs_f64() * 1e3
    );
    println!(
        "poles + margins:                         {:8.2} ms (target 10 ms)",
        (t_poles + t_margins).as_secs_f64() * 1e3
    );
}
