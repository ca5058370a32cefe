//! The paper's component-mode formulation (core modes S_i, booster modes K_pi with zero displacement and
//! slope at B and H) converges to the global finite-element model with chord kinematics.

use clusterflex_liquid::frozen_liquid;
use clusterflex_model::{BoosterKinematics, ConnectionKind};
use clusterflex_structure::*;
mod common;
use common::rv1;

/// With N core modes and M modes per booster, the Ritz values of the component-mode basis lie above the
/// global chord model's (Courant–Fischer: the basis spans a subspace of the same DOFs) and fall toward
/// them as N and M grow; with every component mode kept the basis spans the whole space and they agree
/// to the eigensolvers' rounding.
#[test]
fn component_modes_converge_to_the_global_chord_model() {
    let v = rv1();
    let mut options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v));
    options.connection = Some(ConnectionKind::Rigid);
    options.kinematics = Some(BoosterKinematics::Chord);
    let model = build_structure(&v, &options).unwrap();
    let global = free_free_modes(&v, &model, 6).unwrap();
    let exact: Vec<f64> = global.modes.iter().map(|m| m.frequency_hz).collect();
    let mut previous = f64::INFINITY;
    for (n, m) in [
        (4, 2),
        (8, 4),
        (16, 8),
        (32, 16),
        (64, 32),
        (96, 32),
        (112, 32),
        (100_000, 100_000),
    ] {
        let system = component_mode_system(&model, n, m).unwrap();
        let error = exact
            .iter()
            .zip(&system.frequencies_hz)
            .map(|(e, s)| (s - e) / e)
            .fold(0.0, f64::max);
        println!(
            "N = {}, M = {}: largest relative error of modes 1–6 {error:e}",
            system.n_core_modes, system.n_booster_modes
        );
        for (k, (e, s)) in exact.iter().zip(&system.frequencies_hz).enumerate() {
            assert!(
                *s >= e * (1.0 - 1e-9),
                "N {n} M {m} mode {}: {s} < {e}",
                k + 1
            );
        }
        assert!(error <= previous, "N {n} M {m}: {error} after {previous}");
        previous = error;
        // Measured: 3.4e-1, 1.9e-3, 2.1e-4, 1.6e-6, 3.5e-8 for N = 4 … 64 (about 10× to 100× per doubling).
        if n >= 32 {
            assert!(error < 1e-4, "N {n} M {m}: {error}");
        }
    }
    // The complete basis spans every DOF: the eigensolvers' rounding only (observed 3e-11).
    assert!(previous < 1e-8, "complete basis: {previous}");
}

/// The booster component clamped at B and H relative to the chord, the core free–free: the core's first
/// two component frequencies are its rigid-body modes.
#[test]
fn component_modes_have_the_paper_boundary_conditions() {
    let v = rv1();
    let mut options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v));
    options.kinematics = Some(BoosterKinematics::Chord);
    options.connection = Some(ConnectionKind::Rigid);
    let model = build_structure(&v, &options).unwrap();
    let system = component_mode_system(&model, 10, 5).unwrap();
    println!(
        "core {:.4?}\nbooster {:.4?}",
        &system.core_frequencies_hz[..6],
        &system.booster_frequencies_hz[0][..4]
    );
    assert!(system.core_frequencies_hz[1] < 1e-3 * system.core_frequencies_hz[2]);
    assert!(system.booster_frequencies_hz[0][0] > 1.0);
    let pin = StructureOptions {
        kinematics: Some(BoosterKinematics::Pin),
        ..options
    };
    let error = component_mode_system(&build_structure(&v, &pin).unwrap(), 10, 5).unwrap_err();
    assert!(
        matches!(error, StructureError::ComponentModesNeedChord),
        "{error}"
    );
}
