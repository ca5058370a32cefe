use clusterflex_lti::*;
use std::time::Instant;
fn main() {
    let sys = StateSpace::from_transfer_function(&[1.0], &clusterflex_poly(), "u", "y").unwrap();
    let d = discretize(&sys, 1e-3).unwrap();
    let n = sys.n_states();
    let inputs: Vec<Vec<f64>> = (0..10_000).map(|k| vec![(0.01 * k as f64).sin()]).collect();
    for _ in 0..5 {
        let t = Instant::now();
        let r = simulate_discrete(&d, &inputs, &vec![0.0; n]).unwrap();
        println!(
            "n={n} sim {:.3} ms {}",
            t.elapsed().as_secs_f64() * 1e3,
            r.outputs[(0, 9999)]
        );
    }
    let no_states = StateSpace::from_transfer_function(&[1.0], &[1.0], "u", "y").unwrap();
    let d0 = discretize(&no_states, 1e-3).unwrap();
    let t = Instant::now();
    let _ = simulate_discrete(&d0, &inputs, &[]).unwrap();
    println!("n=0 sim {:.3} ms", t.elapsed().as_secs_f64() * 1e3);
}
fn clusterflex_poly() -> Vec<f64> {
    let mut c = vec![1.0];
    for k in 0..40 {
        let w = 1.0 + 2.0 * k as f64;
        let f = [1.0, 0.01 * w, w * w];
        let mut p = vec![0.0; c.len() + 2];
        for (i, a) in c.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                p[i + j] += a * b;
            }
        }
        c = p;
    }
    let s = c[0];
    c.iter().map(|x| x / s).collect()
}
