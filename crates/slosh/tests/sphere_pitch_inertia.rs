//! The potential-flow (rigid-lid) pitch inertia of the liquid in a spherical tank by the Ritz–Trefftz
//! solver (docs/slosh.md, "Spherical tank: potential-flow pitch inertia"): the solver against the closed
//! form for a full spheroid and against the cylinder's series, its convergence under basis refinement, the
//! full-sphere and tiny-fill limits, Kelvin's theorem, the parallel-axis rule and the slosh split.

mod common;
use clusterflex_slosh::*;
use common::{sphere_frozen_about_cg, sphere_input, split_totals};
use std::f64::consts::PI;

/// Fills h/2R at which the sphere is checked.
const FILLS: [f64; 9] = [0.02, 0.1, 0.25, 0.4, 0.5, 0.6, 0.8, 0.9, 0.98];

fn cap(depth: f64) -> LiquidRegion {
    LiquidRegion::SphericalCap { radius: 1.0, depth }
}

fn cg_height(r: f64, h: f64) -> f64 {
    h * (8.0 * r - 3.0 * h) / (4.0 * (3.0 * r - h))
}

fn terms(regular: usize, singular: usize) -> TrefftzTerms {
    TrefftzTerms { regular, singular }
}

/// Unit sphere, unit density, about the CG.
fn sphere(h: f64, t: TrefftzTerms) -> f64 {
    rigid_lid_pitch_inertia(&cap(h), 1.0, cg_height(1.0, h), t).unwrap()
}

/// Liquid filling a spheroid with semi-axes a, c in the plane of rotation: Φ = k xz meets the wall's normal
/// velocity on x²/a² + z²/c² = 1 with k = (c² − a²)/(a² + c²), so the inertia is k² of the solid m(a² + c²)/5
/// (the factor Greenhill gives for the elliptic cylinder, "Hydromechanics", Encyclopaedia Britannica, 11th
/// ed., 1911). The flow is in the span of l ≤ 2, so the solver must be exact to rounding; a sphere (a = c)
/// has none: liquid in a full sphere does not rotate.
#[test]
fn a_full_spheroid_has_its_closed_form_inertia_and_a_full_sphere_none() {
    for (a, c) in [(1.0, 1.0), (1.0, 0.5), (0.7, 1.3), (2.0, 0.2)] {
        let region = LiquidRegion::FullSpheroid {
            equatorial: a,
            polar: c,
        };
        let inertia = rigid_lid_pitch_inertia(&region, 1.0, c, terms(6, 0)).unwrap();
        let mass = 4.0 / 3.0 * PI * a * a * c;
        let solid = mass * (a * a + c * c) / 5.0;
        let exact = ((a * a - c * c) / (a * a + c * c)).powi(2) * solid;
        println!("a {a}, c {c}: {inertia:.12e} vs {exact:.12e}");
        assert!((inertia - exact).abs() < 1e-12 * solid, "a {a} c {c}");
    }
}

/// The same solver on a lid-covered cylinder (three flat or straight pieces, two 90° corners) reproduces
/// the rigid-lid series of `pitch.rs` (docs/slosh.md, "Pitch inertia of the liquid"), about the CG and
/// about the bottom, from below (a Ritz value). 60 regular harmonics: observed 1e-8 … 8e-9 (the corners'
/// r² log r terms limit the convergence, N⁻⁴); 1e-7 leaves a margin.
#[test]
fn the_solver_reproduces_the_cylinder_series() {
    let roots = j1_prime_roots(LID_SERIES_TERMS);
    for hr in [0.3, 1.0, 2.0, 5.0] {
        let (r, rho) = (1.5, 800.0);
        let h = hr * r;
        let region = LiquidRegion::Cylinder {
            radius: r,
            depth: h,
        };
        let series = cylinder_effective_pitch_inertia(r, h, rho);
        let trefftz = rigid_lid_pitch_inertia(&region, rho, h / 2.0, terms(60, 0)).unwrap();
        let gap = (trefftz - series) / series;
        println!("h/R {hr}: series {series:.10e}, Trefftz {trefftz:.10e}, gap {gap:.2e}");
        assert!(gap < 0.0 && gap > -1e-7, "h/R {hr}: gap {gap:e}");
        let bottom_series = pitch_inertia_about_bottom(r, h, rho, TopCondition::RigidLid, &roots);
        let bottom = rigid_lid_pitch_inertia(&region, rho, 0.0, terms(60, 0)).unwrap();
        assert!(
            ((bottom - bottom_series) / bottom_series).abs() < 1e-7,
            "h/R {hr}: about the bottom {bottom} vs {bottom_series}"
        );
    }
}

/// Ritz values rise with nested bases (10 + 5, 20 + 10, 40 + 20, 80 + 40 harmonics); the increments fall
/// algebraically, limited by the rim where lid and sphere meet at the angle α = π − arccos(1 − h/R): the
/// corner's flow ~ r^(π/α) gives an energy error ~ N^(−2π/α) (4 at half full, 2.8 at h/2R = 0.8). The
/// default basis is within 1e-6 of the frozen inertia of 120 + 80 terms at every fill (observed ≤ 6e-7).
#[test]
fn the_sphere_inertia_converges_under_basis_refinement() {
    let sequence = [terms(10, 5), terms(20, 10), terms(40, 20), terms(80, 40)];
    for fill in FILLS {
        let h = 2.0 * fill;
        let frozen = sphere_frozen_about_cg(1.0, h);
        let values: Vec<f64> = sequence.iter().map(|&t| sphere(h, t)).collect();
        let increments: Vec<f64> = values.windows(2).map(|w| (w[1] - w[0]) / frozen).collect();
        let rates: Vec<f64> = increments
            .windows(2)
            .map(|d| (d[0] / d[1]).log2())
            .collect();
        let reference = sphere(h, terms(120, 80));
        let default_gap = (reference - sphere(h, SPHERE_TREFFTZ_TERMS)) / frozen;
        println!(
            "h/2R {fill}: I/I_frozen {:.10}, increments {:?}, rates {rates:.2?}, default basis {default_gap:.1e} below 120+80",
            reference / frozen,
            increments.iter().map(|d| format!("{d:.2e}")).collect::<Vec<_>>()
        );
        // Nondecreasing to the rounding of the solve (1e-12 of the frozen inertia).
        assert!(increments.iter().all(|&d| d > -1e-12), "h/2R {fill}");
        assert!(
            (-1e-12..1e-6).contains(&default_gap),
            "h/2R {fill}: {default_gap:e}"
        );
        // Up to h/2R = 0.8, where the increments are above rounding, the rate is at least 0.85 of the
        // corner's 2π/α (observed 2.63 against 2.84 at 0.8, above it below half full). Fuller, the lid is
        // small against the regular harmonics' scale and the increments fall more slowly (1.6e-6 and 3.4e-7
        // of the frozen inertia from 40 + 20 to 80 + 40 at 0.9 and 0.98): they are bounded instead.
        let corner = PI - (h - 1.0f64).acos();
        let predicted = 2.0 * PI / corner;
        for (d, rate) in increments.iter().zip(&rates) {
            if fill <= 0.8 {
                assert!(
                    *d < 1e-10 || *rate > 0.85 * predicted,
                    "h/2R {fill}: rates {rates:?}"
                );
            }
        }
        assert!(increments[2] < 2e-6, "h/2R {fill}: {increments:?}");
    }
}

/// Nearly full: the liquid under a small lid of radius a is a half-space under a disc, whose Neumann
/// solution Φ = (1/2π)∫ g/|x − x′| dA′ with g = −x gives I = (ρ/2π)∫∫ x x′/|x − x′| = 2πρ a⁵ ∫₀^∞ J₂(t)²/t² dt
/// = 4ρa⁵/15 (Weber–Schafheitlin); the sphere's curvature corrects it by O(a/R). The inertia vanishes with
/// the lid (a full sphere's liquid does not rotate).
#[test]
fn nearly_full_the_inertia_is_that_of_a_disc_on_a_half_space() {
    let mut previous = f64::INFINITY;
    for fill in [0.99f64, 0.999, 0.9999] {
        let h = 2.0 * fill;
        let a = (h * (2.0 - h)).sqrt();
        let value = sphere(h, terms(80, 60));
        let ratio = value / (4.0 * a.powi(5) / 15.0);
        println!(
            "h/2R {fill}: a/R {a:.4}, I/(4ρa⁵/15) {ratio:.5}, I/I_frozen {:.3e}",
            value / sphere_frozen_about_cg(1.0, h)
        );
        // Observed 1.040, 1.008, 1.002: a deviation below a/R and falling with a.
        let deviation = (ratio - 1.0).abs();
        assert!(
            deviation < a && deviation < previous,
            "h/2R {fill}: {ratio}"
        );
        previous = deviation;
    }
}

/// A thin lens (h ≪ R): both lid and bowl move normal to themselves like the tilting plane, so the liquid
/// moves almost rigidly; lubrication theory (docs/slosh.md) gives the deficit 1 − I/I_frozen → (8/7)(h/2R),
/// corrected at the next order in h/R.
#[test]
fn a_thin_lens_keeps_nearly_the_frozen_inertia() {
    let mut previous = f64::INFINITY;
    for fill in [4e-3, 2e-3, 1e-3] {
        let h = 2.0 * fill;
        let deficit = 1.0 - sphere(h, SPHERE_TREFFTZ_TERMS) / sphere_frozen_about_cg(1.0, h);
        let relative = deficit / (8.0 / 7.0 * fill) - 1.0;
        println!("h/2R {fill}: deficit {deficit:.6e}, against (8/7)(h/2R): {relative:.2e}");
        // Observed 0.25 h/2R: below h/2R and halving with h.
        assert!(
            relative.abs() < fill && relative.abs() < 0.6 * previous,
            "h/2R {fill}: {relative}"
        );
        previous = relative.abs();
    }
}

/// Kelvin's minimum-energy theorem: the potential flow has less kinetic energy than the rigid motion with
/// the same wall velocities, strictly, at every fill; and the inertia falls as the tank fills.
#[test]
fn the_sphere_inertia_lies_below_the_frozen_one_at_every_fill() {
    let mut previous_ratio = 1.0;
    for fill in FILLS {
        let h = 2.0 * fill;
        let ratio = sphere(h, SPHERE_TREFFTZ_TERMS) / sphere_frozen_about_cg(1.0, h);
        assert!(0.0 < ratio && ratio < 1.0, "h/2R {fill}: {ratio}");
        assert!(ratio < previous_ratio, "h/2R {fill}: {ratio}");
        previous_ratio = ratio;
    }
}

/// The basis holds the translation (l = 1 is Φ = x), so the inertia about any axis is that about the CG
/// plus m d²: about the bottom and about the sphere's centre.
#[test]
fn the_parallel_axis_rule_holds() {
    for fill in [0.1, 0.5, 0.8] {
        let h = 2.0 * fill;
        let z = cg_height(1.0, h);
        let mass = PI * h * h * (3.0 - h) / 3.0;
        let about_cg = sphere(h, SPHERE_TREFFTZ_TERMS);
        for axis in [0.0, 1.0] {
            let about = rigid_lid_pitch_inertia(&cap(h), 1.0, axis, SPHERE_TREFFTZ_TERMS).unwrap();
            let expected = about_cg + mass * (z - axis).powi(2);
            assert!(
                (about - expected).abs() < 1e-10 * expected,
                "h/2R {fill}, axis {axis}: {about} vs {expected}"
            );
        }
    }
}

/// A spherical tank's slosh model keeps the potential-flow inertia by default (fixed part plus slosh masses
/// about the liquid CG), the frozen one on request, with a fixed inertia I₀ ≥ 0 over the fills its slosh
/// modes are meant for (docs/slosh.md: 20–80 % of the diameter) with 1–3 modes.
#[test]
fn the_sphere_split_preserves_the_potential_flow_inertia() {
    for fill in [0.2, 0.35, 0.5, 0.65, 0.8] {
        for n_modes in 1..=3 {
            let mut input = sphere_input(1.7, fill, n_modes);
            let potential = slosh_model(&input).unwrap();
            input.liquid_inertia = LiquidInertia::Frozen;
            let frozen = slosh_model(&input).unwrap();
            let r = 1.7;
            let h = potential.liquid_depth;
            let expected = sphere_effective_pitch_inertia(r, h, input.density).unwrap();
            assert_eq!(potential.effective_pitch_inertia, expected);
            assert_eq!(frozen.effective_pitch_inertia, frozen.frozen_pitch_inertia);
            let (_, _, total) = split_totals(&potential);
            assert!(
                (total - expected).abs() < 1e-9 * frozen.frozen_pitch_inertia,
                "fill {fill}: {total} vs {expected}"
            );
            println!(
                "h/2R {fill}, {n_modes} modes: I_pf/I_frozen {:.4}, fixed I₀ {:.4e} (frozen split {:.4e})",
                expected / frozen.frozen_pitch_inertia,
                potential.fixed.pitch_inertia,
                frozen.fixed.pitch_inertia
            );
            assert!(potential.fixed.pitch_inertia >= 0.0, "h/2R {fill}");
            fixed_beam_layout(&potential).unwrap();
        }
    }
}

/// A non-finite Ritz matrix (from a NaN radius, which `slosh_model`'s validation never lets through) is a
/// typed error, not a silent 0 (the eigenvalue filter drops NaN eigenvalues).
#[test]
fn a_non_finite_ritz_matrix_is_a_typed_error() {
    let region = LiquidRegion::SphericalCap {
        radius: f64::NAN,
        depth: 1.0,
    };
    let result = rigid_lid_pitch_inertia(&region, 1.0, 0.5, terms(6, 2));
    assert_eq!(result, Err(SloshError::RitzNotFinite { size: 8 }));
}
