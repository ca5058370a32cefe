//! Free–free modes against analytic beams, matrix properties, connections, and RV-1.

use clusterflex_liquid::frozen_liquid;
use clusterflex_model::{parse_vehicle, ConnectionKind, Vehicle};
use clusterflex_structure::*;
mod common;
use common::{
    assert_fourth_order_from_above, assert_rigid_modes_strain_free, rv1, FLIGHT, FREE_FREE,
};

/// A uniform free–free beam of length `l`, mass per length `m`, stiffness `ei`, with an optional mesh table.
fn uniform_beam(l: f64, m: f64, ei: f64, mesh: &str) -> Vehicle {
    let text = format!(
        "name = \"beam\"\n{mesh}\n[[bodies]]\nname = \"core\"\nlength = {l}\n\
         stations = [{{ x = 0.0, m = {m}, EI = {ei} }}, {{ x = {l}, m = {m}, EI = {ei} }}]\n{FLIGHT}"
    );
    parse_vehicle(&text, "beam.toml").expect("valid beam")
}

fn modes_of(
    v: &Vehicle,
    kind: BeamModelKind,
    connection: Option<ConnectionKind>,
    n: usize,
) -> (BeamModel, ModalBasis) {
    let mut options = StructureOptions::with_liquid(kind, frozen_liquid(v));
    options.connection = connection;
    let model = build_structure(v, &options).expect("structure builds");
    let basis = free_free_modes(v, &model, n).expect("modes solve");
    (model, basis)
}

fn analytic_omega(beta_l: f64, l: f64, m: f64, ei: f64) -> f64 {
    beta_l * beta_l * (ei / (m * l.powi(4))).sqrt()
}

#[test]
fn uniform_free_free_beam_matches_analytic_frequencies_at_default_mesh() {
    let (l, m, ei) = (30.0, 400.0, 2.0e10);
    let v = uniform_beam(l, m, ei, "");
    let (_, basis) = modes_of(&v, BeamModelKind::Multi, None, 5);
    for (k, mode) in basis.modes.iter().enumerate() {
        let exact = analytic_omega(FREE_FREE[k], l, m, ei);
        let rel = (mode.angular_frequency - exact) / exact;
        // Issue 2's requirement: 1e-4 relative at the default mesh. Hermite elements converge from above.
        assert!(rel.abs() < 1e-4, "mode {}: relative error {rel:e}", k + 1);
        assert!(
            rel > -1e-10,
            "mode {} converges from above, error {rel:e}",
            k + 1
        );
    }
}

#[test]
fn frequency_error_converges_at_fourth_order() {
    let (l, m, ei) = (10.0, 100.0, 1.0e8);
    let error = |n_elements: usize| {
        let v = uniform_beam(
            l,
            m,
            ei,
            &format!(
                "[mesh]\nelements_per_metre = {}\nmin_elements_per_body = 1",
                n_elements as f64 / l
            ),
        );
        let (_, basis) = modes_of(&v, BeamModelKind::Multi, None, 3);
        let exact = analytic_omega(FREE_FREE[2], l, m, ei);
        (basis.modes[2].angular_frequency - exact) / exact
    };
    let (e1, e2) = (error(8), error(16));
    let order = (e1 / e2).log2();
    println!("mode 3 errors {e1:e} (8 elements), {e2:e} (16): observed order {order:.3}");
    // Strang & Fix: the eigenvalue error of cubic Hermite elements is O(h⁴); issue 2 asks for 3.5–4.5.
    assert!((3.5..=4.5).contains(&order), "observed order {order}");
}

#[test]
fn mode_shapes_match_the_analytic_free_free_shape() {
    let (l, m, ei) = (20.0, 250.0, 5.0e9);
    let v = uniform_beam(l, m, ei, "");
    let (model, basis) = modes_of(&v, BeamModelKind::Multi, None, 3);
    for (k, &bl) in FREE_FREE.iter().enumerate().take(3) {
        let beta = bl / l;
        let sigma = (bl.cosh() - bl.cos()) / (bl.sinh() - bl.sin());
        // φ with ∫φ² dx = L (FORMULAS §1), so φ/√(mL) is mass-normalized like the FE mode.
        let phi = |x: f64| {
            ((beta * x).cosh() + (beta * x).cos() - sigma * ((beta * x).sinh() + (beta * x).sin()))
                / (m * l).sqrt()
        };
        let nodes = basis.shape_at_nodes(&model, k, 0);
        let sign = (nodes[0].1 * phi(0.0)).signum();
        let peak = 2.0 / (m * l).sqrt();
        let worst = nodes
            .iter()
            .map(|&(x, w, _)| (sign * w - phi(x)).abs() / peak)
            .fold(0.0, f64::max);
        // Displacement error of the Hermite interpolant is O(h⁴) too; at the default 40 elements the
        // observed error is ~1e-7 of the peak, so 1e-5 leaves margin and still catches a wrong shape.
        assert!(
            worst < 1e-5,
            "mode {}: shape error {worst:e} of the peak",
            k + 1
        );
    }
}

#[test]
fn modes_are_mass_orthonormal_stiffness_orthogonal_and_rigid_modes_strain_free() {
    let v = rv1();
    for kind in [BeamModelKind::Multi, BeamModelKind::Single] {
        for connection in [ConnectionKind::Rigid, ConnectionKind::Elastic] {
            let (model, basis) = modes_of(&v, kind, Some(connection), 12);
            let n = model.n_dof;
            let k = dense(n, &model.stiffness);
            let m = dense(n, &model.mass);
            let mv = |a: &faer::Mat<f64>, x: &[f64]| -> Vec<f64> {
                (0..n)
                    .map(|i| (0..n).map(|j| a[(i, j)] * x[j]).sum())
                    .collect()
            };
            let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
            let omega_max = basis.modes.last().unwrap().angular_frequency;
            for (i, mi) in basis.modes.iter().enumerate() {
                let m_phi = mv(&m, &mi.shape);
                let k_phi = mv(&k, &mi.shape);
                for (j, mj) in basis.modes.iter().enumerate() {
                    let mass_ij = dot(&mj.shape, &m_phi);
                    let expected = if i == j { 1.0 } else { 0.0 };
                    // Dense symmetric eigensolver: orthogonality to ~1e-12; issue 2 asks for 1e-9.
                    assert!(
                        (mass_ij - expected).abs() < 1e-9,
                        "{kind:?} {connection:?} φ{j}ᵀMφ{i} = {mass_ij}"
                    );
                    let stiff_ij = dot(&mj.shape, &k_phi) / omega_max.powi(2);
                    let expected = if i == j {
                        (mi.angular_frequency / omega_max).powi(2)
                    } else {
                        0.0
                    };
                    assert!(
                        (stiff_ij - expected).abs() < 1e-9,
                        "{kind:?} {connection:?} φ{j}ᵀKφ{i}/ω²max = {stiff_ij}"
                    );
                }
                // Eigen-residual relative to the size of Kφ.
                let res: f64 = (0..n)
                    .map(|r| (k_phi[r] - mi.angular_frequency.powi(2) * m_phi[r]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let scale: f64 = k_phi.iter().map(|x| x * x).sum::<f64>().sqrt();
                assert!(
                    res < 1e-8 * scale,
                    "{kind:?} {connection:?} mode {i} residual {res:e} of {scale:e}"
                );
                for r in [&basis.rigid.translation, &basis.rigid.rotation] {
                    assert!(
                        dot(r, &m_phi).abs() < 1e-9 * dot(r, &mv(&m, r)).sqrt(),
                        "elastic mode not M-orthogonal to a rigid mode"
                    );
                }
            }
            assert_rigid_modes_strain_free(&model, &basis, &format!("{kind:?} {connection:?}"));
        }
    }
}

/// A core and an identical booster beside it, pinned together at both ends. Symmetric modes are those of
/// one beam of doubled m and EI (same frequencies); antisymmetric ones have w = 0 at both ends, so they are
/// the pinned–pinned modes of one beam (βL = kπ).
#[test]
fn two_identical_beams_pinned_at_their_ends_move_as_one_beam() {
    let (l, m, ei) = (20.0, 300.0, 4.0e9);
    let table = format!("[{{ x = 0.0, m = {m}, EI = {ei} }}, {{ x = {l}, m = {m}, EI = {ei} }}]");
    let text = format!(
        "name = \"twin\"\n\
         [[bodies]]\nname = \"core\"\nlength = {l}\nstations = {table}\n\
         [[bodies]]\nname = \"b\"\nside = 1\nnose_at_core_x = 0.0\nlength = {l}\nstations = {table}\n\
         [[connections]]\nname = \"B\"\ncore_x = 0.0\nbooster = \"b\"\nbooster_x = 0.0\n\
         [[connections]]\nname = \"H\"\ncore_x = {l}\nbooster = \"b\"\nbooster_x = {l}\n{FLIGHT}"
    );
    let v = parse_vehicle(&text, "twin.toml").unwrap();
    let (_, basis) = modes_of(&v, BeamModelKind::Multi, None, 6);
    let mut expected: Vec<f64> = FREE_FREE
        .iter()
        .copied()
        .chain((1..=5).map(|k| k as f64 * std::f64::consts::PI))
        .map(|bl| analytic_omega(bl, l, m, ei))
        .collect();
    expected.sort_by(f64::total_cmp);
    for (mode, exact) in basis.modes.iter().zip(&expected) {
        let rel = (mode.angular_frequency - exact) / exact;
        // Same discretization error bound as the single free–free beam.
        assert!(
            rel.abs() < 1e-4,
            "{} Hz against {} Hz",
            mode.frequency_hz,
            exact / std::f64::consts::TAU
        );
    }
    // The symmetric ones carry half the energy in each beam; the antisymmetric ones too, out of phase.
    assert!(basis
        .modes
        .iter()
        .all(|md| (md.energy_share[0] - 0.5).abs() < 1e-6));
    // βL = π (pinned–pinned, the beams against each other) comes before 4.730 (free–free, together).
    assert!(
        basis.modes[0]
            .character
            .to_string()
            .ends_with("b against the core"),
        "{}",
        basis.modes[0].character
    );
    assert!(
        basis.modes[1]
            .character
            .to_string()
            .ends_with("b with the core"),
        "{}",
        basis.modes[1].character
    );
}

#[test]
fn stiff_elastic_connections_approach_rigid_ones() {
    let v = rv1();
    let (_, rigid) = modes_of(&v, BeamModelKind::Multi, Some(ConnectionKind::Rigid), 4);
    let mut previous = f64::INFINITY;
    for k in [1e9, 1e10, 1e11] {
        let mut stiff = v.clone();
        stiff
            .connections
            .iter_mut()
            .for_each(|c| c.lateral_stiffness = Some(k));
        let (_, elastic) = modes_of(
            &stiff,
            BeamModelKind::Multi,
            Some(ConnectionKind::Elastic),
            4,
        );
        let gap = elastic
            .modes
            .iter()
            .zip(&rigid.modes)
            .map(|(e, r)| (r.frequency_hz - e.frequency_hz) / r.frequency_hz)
            .fold(0.0, f64::max);
        println!("k = {k:e} N/m: largest frequency gap to rigid {gap:e}");
        // Springs in series with the structure lower every frequency, and the gap shrinks like 1/k.
        assert!(
            gap > 0.0 && gap < previous / 5.0,
            "gap {gap} after {previous}"
        );
        previous = gap;
    }
}

/// Mass properties by hand: trapezoid moments of each linear segment, uniform liquid columns, point masses.
fn rv1_by_hand(v: &Vehicle) -> (f64, f64, f64) {
    let mut items: Vec<(f64, f64, f64)> = Vec::new(); // (mass, centroid, own inertia)
    for body in &v.bodies {
        let x0 = body.core_station(0.0);
        for w in body.stations.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = b.x - a.x;
            if len == 0.0 {
                continue;
            }
            let (ma, mb) = (a.mass_per_length, b.mass_per_length);
            let mass = 0.5 * (ma + mb) * len;
            // Centroid of a trapezoid density from a: len (ma + 2 mb) / (3 (ma + mb)).
            let c = len * (ma + 2.0 * mb) / (3.0 * (ma + mb));
            // Second moment about a: len³ (ma + 3 mb)/12; shift to the centroid.
            let j = len.powi(3) * (ma + 3.0 * mb) / 12.0 - mass * c * c;
            items.push((mass, x0 + a.x + c, j));
        }
        for p in &body.point_masses {
            items.push((p.mass, x0 + p.x, p.pitch_inertia));
        }
        for t in &body.tanks {
            let h = t.liquid_mass / (t.density * std::f64::consts::PI * t.radius.powi(2));
            // A rigid liquid cylinder: m (3R² + h²)/12 about its centre.
            let own = t.liquid_mass * (3.0 * t.radius.powi(2) + h * h) / 12.0;
            items.push((t.liquid_mass, x0 + t.bottom - h / 2.0, own));
        }
    }
    let mass: f64 = items.iter().map(|i| i.0).sum();
    let cg = items.iter().map(|i| i.0 * i.1).sum::<f64>() / mass;
    let inertia = items.iter().map(|i| i.2 + i.0 * (i.1 - cg).powi(2)).sum();
    (mass, cg, inertia)
}

#[test]
fn rv1_mass_properties_equal_a_hand_computation_in_model_and_structure() {
    let v = rv1();
    let (mass, cg, inertia) = rv1_by_hand(&v);
    println!("RV-1 by hand: {mass:.3} kg, CG {cg:.6} m, I {inertia:.6e} kg m²");
    let mp = clusterflex_model::mass_properties(&v);
    for kind in [BeamModelKind::Multi, BeamModelKind::Single] {
        let (_, basis) = modes_of(&v, kind, None, 1);
        let r = &basis.rigid;
        // Exact integrations on both sides: agreement to round-off (1e-10 relative).
        for (got, want, what) in [
            (mp.mass, mass, "model mass"),
            (mp.cg_core_x, cg, "model CG"),
            (mp.pitch_inertia, inertia, "model inertia"),
            (r.mass, mass, "FE mass"),
            (r.cg_core_x, cg, "FE CG"),
            (r.pitch_inertia, inertia, "FE inertia"),
        ] {
            assert!(
                (got - want).abs() < 1e-10 * want.abs(),
                "{kind:?} {what}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn rv1_frequencies_change_less_than_a_tenth_of_a_percent_when_the_mesh_is_doubled() {
    let v = rv1();
    let mut fine = v.clone();
    fine.mesh.elements_per_metre *= 2.0;
    fine.mesh.min_elements_per_body *= 2;
    for connection in [ConnectionKind::Rigid, ConnectionKind::Elastic] {
        let (_, a) = modes_of(&v, BeamModelKind::Multi, Some(connection), 10);
        let (_, b) = modes_of(&fine, BeamModelKind::Multi, Some(connection), 10);
        for (ma, mb) in a.modes.iter().zip(&b.modes) {
            let rel = (ma.frequency_hz - mb.frequency_hz) / mb.frequency_hz;
            // Issue 2's requirement; Hermite elements converge from above, so the coarse one is higher.
            assert!(
                (0.0..1e-3).contains(&(rel + 1e-12)),
                "{connection:?}: {} vs {} Hz",
                ma.frequency_hz,
                mb.frequency_hz
            );
        }
    }
}

/// The benchmark's fine mesh (20 elements per metre, 4518 DOFs) solves, and agrees with the default mesh.
#[test]
fn rv1_solves_on_a_fine_mesh() {
    let v = rv1();
    let mut fine = v.clone();
    fine.mesh.elements_per_metre = 20.0;
    for connection in [ConnectionKind::Rigid, ConnectionKind::Elastic] {
        let (model, basis) = modes_of(&fine, BeamModelKind::Multi, Some(connection), 30);
        assert!(model.n_dof > 4000);
        // M-orthonormal on the fine mesh too (the single-pass reorthogonalization of the eigensolver).
        let images: Vec<Vec<f64>> = basis
            .modes
            .iter()
            .map(|m| {
                let mut out = vec![0.0; model.n_dof];
                for &(i, j, v) in &model.mass {
                    out[i] += v * m.shape[j];
                }
                out
            })
            .collect();
        for (i, mi) in basis.modes.iter().enumerate() {
            for (j, mj) in images.iter().enumerate() {
                let g: f64 = mi.shape.iter().zip(mj).map(|(a, b)| a * b).sum();
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((g - expected).abs() < 1e-9, "φ{i}ᵀMφ{j} = {g}");
            }
        }
        let (_, coarse) = modes_of(&v, BeamModelKind::Multi, Some(connection), 10);
        for (f, c) in basis.modes.iter().zip(&coarse.modes) {
            // The default mesh is within 0.1 % of a twice finer one (tested above), so within 0.2 % of this.
            assert!((c.frequency_hz - f.frequency_hz).abs() < 2e-3 * f.frequency_hz);
        }
    }
}

#[test]
fn rv1_single_and_multi_beam_differ_and_boosters_have_local_modes() {
    let v = rv1();
    let (_, multi) = modes_of(&v, BeamModelKind::Multi, None, 4);
    let (_, single) = modes_of(&v, BeamModelKind::Single, None, 4);
    for (k, (m, s)) in multi.modes.iter().zip(&single.modes).enumerate() {
        println!(
            "mode {}: multi {:.4} Hz ({}), single {:.4} Hz",
            k + 1,
            m.frequency_hz,
            m.character,
            s.frequency_hz
        );
    }
    // The second multi-beam mode is the boosters bending against each other with the core still: no
    // single-beam mode can represent it, so the two sets differ by far more than discretization (1e-4).
    let out_of_phase = &multi.modes[1];
    assert!(
        out_of_phase.character.to_string().contains("out of phase"),
        "{}",
        out_of_phase.character
    );
    assert!(out_of_phase.energy_share[0] < 1e-6);
    let rel = (multi.modes[1].frequency_hz - single.modes[1].frequency_hz).abs()
        / single.modes[1].frequency_hz;
    assert!(rel > 0.1);
}

/// A booster held by springs of almost no stiffness is a mechanism (a third zero-frequency mode); one held
/// by soft but real springs has a low elastic mode, which must not be mistaken for one.
#[test]
fn a_mechanism_is_told_from_a_soft_connection() {
    let (l, m, ei) = (20.0, 300.0, 4.0e9);
    let twin = |k: f64| {
        let table =
            format!("[{{ x = 0.0, m = {m}, EI = {ei} }}, {{ x = {l}, m = {m}, EI = {ei} }}]");
        let connection = |name: &str, x: f64| {
            format!(
                "[[connections]]\nname = \"{name}\"\ncore_x = {x}\nbooster = \"b\"\nbooster_x = {x}\n\
                 type = \"elastic\"\nlateral_stiffness = {k:e}\n"
            )
        };
        let text = format!(
            "name = \"twin\"\n[[bodies]]\nname = \"core\"\nlength = {l}\nstations = {table}\n\
             [[bodies]]\nname = \"b\"\nside = 1\nnose_at_core_x = 0.0\nlength = {l}\nstations = {table}\n{}{}{FLIGHT}",
            connection("B", 0.0),
            connection("H", l)
        );
        let v = parse_vehicle(&text, "twin.toml").unwrap();
        let model = build_structure(
            &v,
            &StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v)),
        )
        .unwrap();
        free_free_modes(&v, &model, 3)
    };
    assert!(
        matches!(twin(1e-9), Err(StructureError::Mechanism { found: 4 })),
        "{:?}",
        twin(1e-9).err()
    );
    // The beams translating against each other on two springs of 1e3 N/m, reduced mass m l / 2:
    // ω² = 2k / (m l / 2) = 0.67 s⁻² (0.13 Hz), far below the threshold of an earlier version (1 % of a
    // tenth of the first bending λ ≈ 21 s⁻²).
    let soft = twin(1e3).expect("a soft connection is not a mechanism");
    let expected = (4.0 * 1e3 / (m * l)).sqrt();
    let got = soft.modes[0].angular_frequency;
    // The bending modes (≈ 200 rad/s) stiffen it by O((ω/ω_bending)²) ≈ 2e-5.
    assert!(
        (got - expected).abs() < 1e-4 * expected,
        "{got} vs {expected} rad/s"
    );
}

/// RV-1 with `from` replaced by `to` (the first occurrence).
fn rv1_with(from: &str, to: &str) -> Vehicle {
    let text = include_str!("../../../examples/rv1.toml");
    assert!(text.contains(from), "{from}");
    parse_vehicle(&text.replacen(from, to, 1), "rv1.toml").expect("still valid")
}

fn first_frequencies(v: &Vehicle, n: usize) -> Vec<f64> {
    let (_, basis) = modes_of(v, BeamModelKind::Multi, None, n);
    basis.modes.iter().map(|m| m.frequency_hz).collect()
}

/// Every documented mesh density solves (50 per metre used to report "3 zero-frequency modes", 300 "K + sM
/// is not positive definite"), and refining never raises a frequency beyond the rounding the mesh floor
/// allows: ε λ_max ≤ λ₁/10 moves λ by at most 3e-3 of that (measured), 3e-4 λ₁, so 1.5e-4 of f₁ — and a
/// higher mode, with its larger λ, by less.
#[test]
fn rv1_modes_solve_from_1_to_1000_elements_per_metre_and_do_not_rise_when_refined() {
    let v = rv1();
    let default = first_frequencies(&v, 10);
    let mut previous: Option<Vec<f64>> = None;
    for density in [1.0, 20.0, 50.0, 100.0, 300.0, 1000.0] {
        let mut fine = v.clone();
        fine.mesh.elements_per_metre = density;
        let f = first_frequencies(&fine, 10);
        if let Some(p) = &previous {
            for (k, (a, b)) in f.iter().zip(p).enumerate() {
                assert!(
                    *a <= b + 1.5e-4 * default[0],
                    "{density}/m mode {}: {a} Hz after {b} Hz",
                    k + 1
                );
            }
        }
        for (k, (a, d)) in f.iter().zip(&default).enumerate() {
            assert!(
                (a - d).abs() < 1e-3 * d,
                "{density}/m mode {}: {a} vs {d} Hz",
                k + 1
            );
        }
        previous = Some(f);
    }
}

/// On meshes coarse enough for the discretization error to dominate, RV-1's frequencies converge from
/// above at the Hermite element's fourth order: halving every element divides the change by about 16.
#[test]
fn rv1_frequencies_converge_from_above_at_fourth_order() {
    let at = |density: f64| {
        let mut v = rv1();
        v.mesh.elements_per_metre = density;
        v.mesh.min_elements_per_body = 1;
        first_frequencies(&v, 4)
    };
    let (coarse, mid, fine) = (at(0.25), at(0.5), at(1.0));
    assert_fourth_order_from_above(&coarse, &mid, &fine);
}

/// Valid vehicles with breakpoints close together (short elements) solve: each of these was once refused
/// as a mechanism or a singular mass matrix. Each agrees with itself on a 20 times finer mesh to 0.1 %
/// (the default mesh's accuracy), and those that change RV-1 by grams agree with RV-1 too.
#[test]
fn near_coincident_breakpoints_do_not_break_the_eigensolver() {
    let reference = first_frequencies(&rv1(), 6);
    let stations: String = (0..=10_000)
        .map(|i| {
            let x = 57.0 * i as f64 / 10_000.0;
            format!("{{ x = {x}, m = 500.0, EI = 3.0e10 }},\n")
        })
        .collect();
    let text = include_str!("../../../examples/rv1.toml");
    let start = text
        .find("  { x = 0.0, m = 100.0, EI = 1000000000.0 },")
        .unwrap();
    let end = text.find("]\npoint_masses").unwrap();
    let even = format!("{}{stations}{}", &text[..start], &text[end..]);
    let cases = [
        ("RP-1 tank with 10 kg", rv1_with("liquid_mass = 24700.0", "liquid_mass = 10.0"), false),
        (
            "1 kg point mass at 0.0104 m",
            rv1_with("point_masses = [\n", "point_masses = [\n  { name = \"probe\", x = 0.0104, m = 1.0 },\n"),
            true,
        ),
        (
            "aero split at 0.00017 m",
            rv1_with(
                "{ x0 = 0.0, x1 = 5.0, dCNa_dx = 0.4 },",
                "{ x0 = 0.0, x1 = 0.00017, dCNa_dx = 0.4 },\n  { x0 = 0.00017, x1 = 5.0, dCNa_dx = 0.4 },",
            ),
            true,
        ),
        ("10 001 even stations", parse_vehicle(&even, "even.toml").expect("valid"), false),
    ];
    for (what, v, like_rv1) in cases {
        let f = first_frequencies(&v, 6);
        let mut fine = v.clone();
        fine.mesh.elements_per_metre = 20.0;
        let converged = first_frequencies(&fine, 6);
        for (k, (a, b)) in f.iter().zip(&converged).enumerate() {
            assert!(
                a.is_finite() && (a - b).abs() < 1e-3 * b,
                "{what}, mode {}: {a} vs {b} Hz",
                k + 1
            );
        }
        if like_rv1 {
            for (a, b) in f.iter().zip(&reference) {
                assert!((a - b).abs() < 1e-3 * b, "{what}: {a} vs {b} Hz");
            }
        }
    }
}

/// A spherical tank's frozen liquid in the structure converges to the exact mass properties of the model
/// crate (which integrates the sphere exactly): the profile has one piece per element, so the CG and the
/// pitch inertia errors fall at second order. At 8 fixed pieces they stayed at 1e-5 whatever the mesh.
#[test]
fn a_spherical_tank_frozen_in_the_structure_converges_to_the_exact_mass_properties() {
    let text = |density: f64| {
        format!(
            "name = \"ball\"\n[mesh]\nelements_per_metre = {density}\nmin_elements_per_body = 1\n\
             [[bodies]]\nname = \"core\"\nlength = 20.0\n\
             stations = [{{ x = 0.0, m = 300.0, EI = 4.0e9 }}, {{ x = 20.0, m = 300.0, EI = 4.0e9 }}]\n\
             tanks = [{{ name = \"ball\", shape = \"sphere\", top = 4.0, bottom = 8.0, radius = 2.0, \
             density = 1141.0, fill_fraction = 0.6 }}]\n{FLIGHT}"
        )
    };
    let errors = |density: f64| {
        let v = parse_vehicle(&text(density), "ball.toml").unwrap();
        let exact = clusterflex_model::mass_properties(&v);
        let model = build_structure(
            &v,
            &StructureOptions::with_liquid(BeamModelKind::Multi, frozen_liquid(&v)),
        )
        .unwrap();
        let rigid = rigid_body(&v, &model);
        // The total mass is rescaled to the exact one: equal to round-off.
        assert!((rigid.mass - exact.mass).abs() < 1e-9 * exact.mass);
        (
            (rigid.cg_core_x - exact.cg_core_x).abs() / 20.0,
            (rigid.pitch_inertia - exact.pitch_inertia).abs() / exact.pitch_inertia,
        )
    };
    // The liquid is 2.26 m deep: 11 profile rows at 4 elements per metre, 38 at 16.
    let (coarse, fine) = (errors(4.0), errors(16.0));
    println!("coarse {coarse:?} fine {fine:?}");
    // 3.7 times shorter pieces: errors about 14 times smaller at second order; at least 10.
    assert!(
        fine.0 < coarse.0 / 10.0 && fine.1 < coarse.1 / 10.0,
        "{coarse:?} {fine:?}"
    );
}
