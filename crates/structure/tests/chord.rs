//! Chord kinematics (the paper's eqs. 2–3, 20, 28–29) against the pin: analytic clamped–clamped booster
//! modes, the Rayleigh-quotient ordering on RV-1, the constraint in the mode shapes, rigid modes, and
//! convergence under mesh refinement.

use clusterflex_liquid::frozen_liquid;
use clusterflex_model::{parse_vehicle, BoosterKinematics, ConnectionKind, Vehicle};
use clusterflex_structure::*;
mod common;
use common::{
    assert_fourth_order_from_above, assert_rigid_modes_strain_free, rv1, FLIGHT, FREE_FREE,
};
use std::f64::consts::PI;

/// βₙL of the clamped–clamped beam: the roots of cos βL cosh βL = 1, the same as the free–free beam's
/// (Thomson, *Theory of Vibration*, App. D).
const CLAMPED_CLAMPED: [f64; 5] = FREE_FREE;

fn modes_of(
    v: &Vehicle,
    connection: Option<ConnectionKind>,
    kinematics: BoosterKinematics,
    n: usize,
) -> (BeamModel, ModalBasis) {
    let mut options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(v));
    options.connection = connection;
    options.kinematics = Some(kinematics);
    let model = build_structure(v, &options).expect("structure builds");
    let basis = free_free_modes(v, &model, n).expect("modes solve");
    (model, basis)
}

fn frequencies(basis: &ModalBasis) -> Vec<f64> {
    basis.modes.iter().map(|m| m.frequency_hz).collect()
}

/// A uniform booster (length l, m kg/m, EI) connected rigidly at both its ends to a core 10⁵ times as
/// heavy per metre and 10⁴ times as stiff per unit mass: the core is a rigid, massive base.
fn booster_on_a_rigid_core(l: f64, m: f64, ei: f64) -> Vehicle {
    let core_length = 2.0 * l;
    let nose = 0.5 * l;
    let (mc, eic) = (1.0e5 * m, 1.0e9 * ei);
    let text = format!(
        "name = \"base\"\n\
         [[bodies]]\nname = \"core\"\nlength = {core_length}\n\
         stations = [{{ x = 0.0, m = {mc}, EI = {eic} }}, {{ x = {core_length}, m = {mc}, EI = {eic} }}]\n\
         [[bodies]]\nname = \"b\"\nside = 1\nnose_at_core_x = {nose}\nlength = {l}\nkinematics = \"chord\"\n\
         stations = [{{ x = 0.0, m = {m}, EI = {ei} }}, {{ x = {l}, m = {m}, EI = {ei} }}]\n\
         [[connections]]\nname = \"B\"\ncore_x = {nose}\nbooster = \"b\"\nbooster_x = 0.0\n\
         [[connections]]\nname = \"H\"\ncore_x = {}\nbooster = \"b\"\nbooster_x = {l}\n{FLIGHT}",
        nose + l
    );
    parse_vehicle(&text, "base.toml").expect("valid vehicle")
}

/// With B and H at the booster's ends and the core a rigid base, the chord is the base's motion, and the
/// booster's own motion has zero displacement and slope at both ends: clamped–clamped. The pin leaves the
/// slopes free: pinned–pinned (βL = kπ). The file's `kinematics = "chord"` is what the chord case uses.
#[test]
fn a_booster_on_a_rigid_massive_core_is_clamped_clamped_with_chord_and_pinned_with_pin() {
    let (l, m, ei) = (10.0, 1.0, 1.0e4);
    let v = booster_on_a_rigid_core(l, m, ei);
    assert_eq!(v.bodies[1].kinematics, BoosterKinematics::Chord);
    let omega = |beta_l: f64| beta_l * beta_l * (ei / (m * l.powi(4))).sqrt();
    let mut chord_options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v));
    chord_options.kinematics = None;
    let chord_model = build_structure(&v, &chord_options).unwrap();
    let chord = free_free_modes(&v, &chord_model, 5).unwrap();
    let (_, pin) = modes_of(&v, None, BoosterKinematics::Pin, 5);
    let pinned: Vec<f64> = (1..=5).map(|k| k as f64 * PI).collect();
    for (name, basis, roots) in [
        ("chord", &chord, &CLAMPED_CLAMPED[..]),
        ("pin", &pin, &pinned[..]),
    ] {
        for (k, (mode, &bl)) in basis.modes.iter().zip(roots).enumerate() {
            let rel = (mode.angular_frequency - omega(bl)) / omega(bl);
            println!("{name} mode {}: relative error {rel:e}", k + 1);
            // The Hermite discretization's 1e-4 at the default 40 elements (as for the free–free beam); the
            // base's finite mass moves the frequencies by about the mass ratio, 1e-5, and its rounding
            // (ε λ_max of the stiff core) by 4e-6.
            assert!(rel.abs() < 1e-4, "{name} mode {}: error {rel:e}", k + 1);
        }
    }
}

/// The chord's configuration space is the pin's with two more constraints per booster (its slopes at B
/// and H), on the same mesh; by the Courant–Fischer minimax, every eigenvalue rises or stays: chord ≥ pin,
/// mode by mode, with rigid and with elastic connections.
#[test]
fn rv1_with_chord_kinematics_is_stiffer_than_with_pins_mode_by_mode() {
    let v = rv1();
    for connection in [ConnectionKind::Rigid, ConnectionKind::Elastic] {
        let (_, pin) = modes_of(&v, Some(connection), BoosterKinematics::Pin, 10);
        let (_, chord) = modes_of(&v, Some(connection), BoosterKinematics::Chord, 10);
        let (pin, chord) = (frequencies(&pin), frequencies(&chord));
        println!("{connection:?}: pin {pin:.4?}\n{connection:?}: chord {chord:.4?}");
        for (k, (p, c)) in pin.iter().zip(&chord).enumerate() {
            // Ritz pairs are accepted at a relative residual of 1e-11: the frequencies to ~1e-11.
            assert!(
                *c >= p * (1.0 - 1e-9),
                "{connection:?} mode {}: chord {c} Hz < pin {p} Hz",
                k + 1
            );
        }
        // The constraint does something: the first booster-local mode rises by more than 1 %.
        assert!(
            pin.iter().zip(&chord).any(|(p, c)| c > &(1.01 * p)),
            "{connection:?}: no mode changed"
        );
    }
}

/// In every mode the booster's deflection from the chord through its B and H points has zero
/// displacement and zero slope at B and H (the paper's eq. 20), with rigid and elastic connections;
/// the rigid modes stay strain-free and the mass properties are the pin's.
#[test]
fn chord_modes_have_zero_deflection_and_slope_from_the_chord_at_b_and_h() {
    let v = rv1();
    for connection in [ConnectionKind::Rigid, ConnectionKind::Elastic] {
        let (model, basis) = modes_of(&v, Some(connection), BoosterKinematics::Chord, 8);
        let (pin_model, _) = modes_of(&v, Some(connection), BoosterKinematics::Pin, 1);
        let pin_rigid = rigid_body(&v, &pin_model);
        for (a, b) in [
            (basis.rigid.mass, pin_rigid.mass),
            (basis.rigid.cg_core_x, pin_rigid.cg_core_x),
            (basis.rigid.pitch_inertia, pin_rigid.pitch_inertia),
        ] {
            // The same mass matrix entries summed over other DOFs: rounding only.
            assert!((a - b).abs() < 1e-10 * b.abs(), "{a} vs {b}");
        }
        for (b, booster) in v.bodies.iter().enumerate().skip(1) {
            let stations: Vec<f64> = v
                .connections
                .iter()
                .filter(|c| c.booster == b)
                .map(|c| c.booster_x)
                .collect();
            let sb = stations.iter().copied().fold(f64::INFINITY, f64::min);
            let sh = stations.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (wb, tb) = model.point_rows(b, sb);
            let (wh, th) = model.point_rows(b, sh);
            for (k, mode) in basis.modes.iter().enumerate() {
                let chord_slope =
                    (eval_row(&wh, &mode.shape) - eval_row(&wb, &mode.shape)) / (sh - sb);
                let scale = mode.shape.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
                for slope in [&tb, &th] {
                    let gap = eval_row(slope, &mode.shape) - chord_slope;
                    assert!(
                        gap.abs() < 1e-12 * scale,
                        "{connection:?} {} mode {}: slope − chord slope = {gap:e}",
                        booster.name,
                        k + 1
                    );
                }
            }
        }
        assert_rigid_modes_strain_free(&model, &basis, &format!("chord, {connection:?}"));
    }
}

/// RV-1 with chord kinematics converges from above at the Hermite element's fourth order on coarse
/// meshes, and the default mesh is within 0.1 % of a doubled one.
#[test]
fn rv1_chord_frequencies_converge_under_mesh_refinement() {
    let at = |density: f64, min_per_body: usize| {
        let mut v = rv1();
        v.mesh.elements_per_metre = density;
        v.mesh.min_elements_per_body = min_per_body;
        frequencies(&modes_of(&v, None, BoosterKinematics::Chord, 4).1)
    };
    let (coarse, mid, fine) = (at(0.25, 1), at(0.5, 1), at(1.0, 1));
    assert_fourth_order_from_above(&coarse, &mid, &fine);
    let v = rv1();
    let default = at(v.mesh.elements_per_metre, v.mesh.min_elements_per_body);
    let doubled = at(
        2.0 * v.mesh.elements_per_metre,
        2 * v.mesh.min_elements_per_body,
    );
    for (k, (a, b)) in default.iter().zip(&doubled).enumerate() {
        assert!((a - b).abs() < 1e-3 * b, "mode {}: {a} vs {b} Hz", k + 1);
    }
}

/// Elastic connections with chord kinematics tend to rigid ones with chord kinematics as the springs
/// stiffen: the gap shrinks like 1/k.
#[test]
fn stiff_elastic_chord_connections_approach_rigid_chord_ones() {
    let v = rv1();
    let (_, rigid) = modes_of(&v, Some(ConnectionKind::Rigid), BoosterKinematics::Chord, 4);
    let mut previous = f64::INFINITY;
    for k in [1e9, 1e10, 1e11] {
        let mut stiff = v.clone();
        stiff
            .connections
            .iter_mut()
            .for_each(|c| c.lateral_stiffness = Some(k));
        let (_, elastic) = modes_of(
            &stiff,
            Some(ConnectionKind::Elastic),
            BoosterKinematics::Chord,
            4,
        );
        let gap = elastic
            .modes
            .iter()
            .zip(&rigid.modes)
            .map(|(e, r)| (r.frequency_hz - e.frequency_hz) / r.frequency_hz)
            .fold(0.0, f64::max);
        println!("chord, k = {k:e} N/m: largest gap to rigid {gap:e}");
        assert!(
            gap > 0.0 && gap < previous / 5.0,
            "gap {gap} after {previous}"
        );
        previous = gap;
    }
}

/// A booster with one connection cannot carry a chord: a typed error, not a panic.
#[test]
fn chord_kinematics_without_two_connection_stations_is_a_typed_error() {
    let mut v = booster_on_a_rigid_core(10.0, 1.0, 1.0e4);
    v.connections.truncate(1);
    v.connections[0].rotational_stiffness = 1.0e6;
    let mut options = StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v));
    options.kinematics = Some(BoosterKinematics::Chord);
    let error = build_structure(&v, &options).unwrap_err();
    assert!(
        matches!(error, StructureError::ChordNeedsTwoPoints { ref booster } if booster == "b"),
        "{error}"
    );
}
