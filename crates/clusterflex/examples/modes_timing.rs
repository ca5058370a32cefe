//! In-process time of `modes --modes 30` on RV-1 at a mesh of N elements per metre (default 20): the best
//! wall time of 40 runs, and the CPU time (user and system, from /proc/self/stat) they took together.
//! Run from the repository root: `cargo run --release -p clusterflex --example modes_timing [-- N]`.

use clusterflex::modes::{run_modes, ModesRequest};
use clusterflex::structure::BeamModelKind;

/// (user, system) CPU time of this process so far, s (Linux: clock ticks of 10 ms).
fn cpu_times() -> (f64, f64) {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the parenthesized command name; utime and stime are the 12th and 13th of them.
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |k: usize| {
        fields
            .get(k)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(0.0)
            / 100.0
    };
    (ticks(11), ticks(12))
}

fn main() {
    let epm: f64 = std::env::args()
        .nth(1)
        .map_or(20.0, |a| a.parse().expect("elements per metre"));
    let text = std::fs::read_to_string("examples/rv1.toml").expect("run from the repository root");
    let mut vehicle = clusterflex::model::parse_vehicle(&text, "rv1.toml").expect("RV-1 is valid");
    vehicle.mesh.elements_per_metre = epm;
    let request = ModesRequest {
        kind: BeamModelKind::Multi,
        connection: None,
        kinematics: None,
        n_modes: 30,
    };
    let n_dof = run_modes(&vehicle, request).expect("modes").model.n_dof;
    let runs = 40;
    let (u0, s0) = cpu_times();
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let start = std::time::Instant::now();
        run_modes(&vehicle, request).expect("modes");
        best = best.min(start.elapsed().as_secs_f64());
    }
    let (u1, s1) = cpu_times();
    println!(
        "modes: 30 modes, {epm} elements/m ({n_dof} DOFs): best {:.2} ms; CPU per run {:.2} ms user + {:.2} ms system",
        best * 1e3,
        (u1 - u0) / runs as f64 * 1e3,
        (s1 - s0) / runs as f64 * 1e3
    );
}
