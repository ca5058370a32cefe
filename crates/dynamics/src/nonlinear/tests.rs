//! The optimized right-hand side equals the straightforward reference evaluation.

use super::reference::reference_rhs;
use super::{rhs, Inputs, NlLayout, RhsTables, Workspace};
use crate::model::{coupled_model, CoupledModel, DynamicsOptions};
use clusterflex_model::{parse_vehicle, ConnectionKind, GimballedMass};

struct Fixed {
    wind: f64,
    command: f64,
}

impl Inputs for Fixed {
    fn wind(&self, _t: f64) -> f64 {
        self.wind
    }
    fn command(&self, _t: f64) -> f64 {
        self.command
    }
}

/// A deterministic state of the nonlinear model: every coordinate and rate off trim by a pseudo-random
/// amount of `scale` × its typical size (pitch in rad, η in √kg m, s in m, speeds in m/s).
fn state(cm: &CoupledModel, scale: f64) -> Vec<f64> {
    let lay = NlLayout::of(cm);
    let n_q = lay.n_q();
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut y: Vec<f64> = (0..lay.n_x()).map(|_| scale * next()).collect();
    let v = cm.flight().velocity;
    y[0] = 100.0 * next();
    y[1] = 100.0 * next();
    y[2] = cm.flight().flight_path_angle + scale * next();
    y[n_q] = v * (1.0 + 0.01 * next());
    y[n_q + 1] = v * 0.01 * next();
    let r = lay.reference();
    y[r..r + 4].copy_from_slice(&[10.0, 5.0, v, cm.flight().flight_path_angle]);
    y
}

fn rv1() -> clusterflex_model::Vehicle {
    parse_vehicle(include_str!("../../../../examples/rv1.toml"), "rv1.toml").expect("RV-1 is valid")
}

/// Largest |optimized − reference| over the state derivative, relative to the largest |reference| of
/// each block (q̇, q̈, the rest).
fn mismatch(cm: &CoupledModel, y: &[f64], inputs: &Fixed) -> f64 {
    let tables = RhsTables::of(cm);
    let mut ws = Workspace::new(cm, &tables);
    let (mut fast, mut slow) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    rhs(cm, &tables, &mut ws, inputs, 0.3, y, &mut fast);
    // Twice: reused buffers must not carry anything over.
    rhs(cm, &tables, &mut ws, inputs, 0.3, y, &mut fast);
    reference_rhs(cm, inputs, 0.3, y, &mut slow);
    let n_q = NlLayout::of(cm).n_q();
    let q_dd = n_q..2 * n_q;
    let scale = slow[q_dd.clone()]
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(scale > 0.0);
    let mut worst = 0.0_f64;
    for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
        assert!(a.is_finite(), "component {i}");
        // q̈ entries against the largest q̈ (they mix units; every one is checked at that scale).
        let d = if q_dd.contains(&i) {
            (a - b).abs() / scale
        } else {
            (a - b).abs() / b.abs().max(1e-300)
        };
        worst = worst.max(if a == b { 0.0 } else { d });
    }
    worst
}

#[test]
fn optimized_rhs_equals_the_reference_evaluation() {
    let vehicle = rv1();
    let options = DynamicsOptions {
        connection: Some(ConnectionKind::Elastic),
        ..DynamicsOptions::for_vehicle(&vehicle)
    };
    let cm = coupled_model(&vehicle, &options).unwrap();
    // Small motion (atan and sin/cos series), large motion (α up to ~0.1 rad: library atan) and
    // very large (elastic slopes past 1e-3 rad: library sin/cos).
    for (scale, wind) in [(1e-3, 2.0), (0.05, 40.0), (1.0, 40.0)] {
        let d = mismatch(
            &cm,
            &state(&cm, scale),
            &Fixed {
                wind,
                command: 1e-3,
            },
        );
        println!("RV-1, scale {scale}: {d:.2e}");
        // Same sums in another order: round-off of ~n_q·640 terms, far below 1e-11.
        assert!(d < 1e-11, "scale {scale}: {d:.2e}");
    }
}

#[test]
fn optimized_rhs_equals_the_reference_with_engine_mass_filter_and_single_beam() {
    let mut vehicle = rv1();
    vehicle.control.filter = Some((vec![400.0], vec![1.0, 28.0, 400.0]));
    vehicle.bodies[0].engines[0].gimballed_mass = Some(GimballedMass {
        mass: 2000.0,
        inertia_about_gimbal: 3000.0,
        cg_offset: 1.0,
    });
    // Multi- and single-beam, and a rigid vehicle (no modes).
    for (kind, n_modes) in [
        (clusterflex_structure::BeamModelKind::Multi, 8),
        (clusterflex_structure::BeamModelKind::Single, 8),
        (clusterflex_structure::BeamModelKind::Multi, 0),
    ] {
        let options = DynamicsOptions {
            kind,
            n_modes,
            gravity: true,
            ..DynamicsOptions::for_vehicle(&vehicle)
        };
        let cm = coupled_model(&vehicle, &options).unwrap();
        assert!(cm.engines()[0].moving_mass.is_some());
        let d = mismatch(
            &cm,
            &state(&cm, 0.02),
            &Fixed {
                wind: 5.0,
                command: 0.0,
            },
        );
        println!("{kind:?}, {n_modes} modes: {d:.2e}");
        // Round-off only, as above.
        assert!(d < 1e-11, "{kind:?}, {n_modes} modes: {d:.2e}");
    }
}
