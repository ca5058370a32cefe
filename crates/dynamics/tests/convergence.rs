//! RV-1's vertex displacement converges as elastic modes are added.

mod common;
use clusterflex_dynamics::*;
use common::*;

#[test]
fn rv1_vertex_displacement_converges_as_modes_are_added() {
    let vehicle = rv1();
    let sc = vehicle.scenario.clone().expect("RV-1 has a gust scenario");
    let peaks: Vec<(usize, f64, f64)> = [6, 12, 24, 48]
        .iter()
        .map(|&n| {
            let options = DynamicsOptions {
                n_modes: n,
                connection: Some(ConnectionKind::Elastic),
                ..DynamicsOptions::for_vehicle(&vehicle)
            };
            let r = simulate_linear(&coupled_model(&vehicle, &options).unwrap(), &sc).unwrap();
            (
                n,
                peak(values(&r, "vertex_core")),
                peak(values(&r, "vertex_booster1")),
            )
        })
        .collect();
    for w in peaks.windows(2) {
        println!(
            "N = {:2} → {:2}: core vertex peak {:.5e} → {:.5e} m (change {:.2e}), booster1 {:.5e} → {:.5e} m (change {:.2e})",
            w[0].0, w[1].0, w[0].1, w[1].1, (w[1].1 - w[0].1).abs() / w[1].1, w[0].2, w[1].2, (w[1].2 - w[0].2).abs() / w[1].2
        );
    }
    let change = |k: usize, idx: fn(&(usize, f64, f64)) -> f64| {
        (idx(&peaks[k + 1]) - idx(&peaks[k])).abs() / idx(&peaks[k + 1])
    };
    for k in 0..2 {
        // The change from N to 2N modes shrinks as N doubles, and is small at the end.
        assert!(
            change(k + 1, |p| p.1) < change(k, |p| p.1),
            "core vertex: {peaks:?}"
        );
    }
    assert!(
        change(2, |p| p.1) < 1e-2,
        "24 → 48 modes changes the core vertex peak by {:.2e}",
        change(2, |p| p.1)
    );
}
