use clusterflex::model::ConnectionKind;
use clusterflex::modes::{run_modes, ModesRequest};
use clusterflex::structure::BeamModelKind;
fn main() {
    let text = std::fs::read_to_string("examples/rv1.toml").unwrap();
    let mut v = clusterflex::model::parse_vehicle(&text, "rv1.toml").unwrap();
    v.mesh.elements_per_metre = 20.0;
    clusterflex::use_sequential_kernels();
    let request = ModesRequest {
        kind: BeamModelKind::Multi,
        connection: Some(ConnectionKind::Elastic),
        n_modes: 30,
    };
    let n: usize = std::env::args().nth(1).map_or(10, |a| a.parse().unwrap());
    let mut best = f64::MAX;
    for _ in 0..n {
        let t = std::time::Instant::now();
        run_modes(&v, request).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("best {:.2} ms", best * 1e3);
}
