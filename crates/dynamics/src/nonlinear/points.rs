//! The Lagrangian point masses of the nonlinear equations: slosh masses and moving engine masses with
//! their exact kinematics, and their share of M(q) and f (docs/dynamics.md §4).

use super::kernels::madd;
use super::{dot, Kinematics, Workspace};
use crate::layout::Planar;
use crate::model::CoupledModel;

/// A mass point in body-frame coordinates (A along e₁, B along e₂, from the structure CG) with the
/// partial derivatives the Lagrangian needs.
pub(crate) struct PointBody<'m> {
    pub mass: f64,
    pub a: f64,
    pub b: f64,
    pub a_rate: f64,
    pub b_rate: f64,
    /// φ and φ′ of its structure point: ∂A/∂η = `grad_a` φ′, ∂B/∂η = φ + `grad_b` φ′.
    pub shape: &'m [f64],
    pub slope: &'m [f64],
    pub grad_a: f64,
    pub grad_b: f64,
    /// Its own coordinate (slosh masses): (index in q, ∂A/∂s, ∂B/∂s).
    pub own: Option<(usize, f64, f64)>,
    /// (∂A/∂δ, ∂B/∂δ).
    pub grad_delta: [f64; 2],
    /// Velocity-product parts of Ä and B̈.
    pub accel_velocity: [f64; 2],
    /// Own pitch inertia about its CG (engine masses), kg m²; its angle's gradient is ϑ: 1, η: −φ′.
    pub rotary: Option<f64>,
}

/// Every mass point (slosh masses, then moving engine masses) at this state.
pub(crate) fn point_bodies<'m>(
    cm: &'m CoupledModel,
    k: &'m Kinematics,
    delta_rate: f64,
) -> impl Iterator<Item = PointBody<'m>> + 'm {
    let lay = k.lay;
    let y = k.y;
    let n_q = lay.n_q();
    let slosh = cm.slosh().iter().enumerate().map(move |(idx, sp)| {
        let is = lay.slosh(idx);
        let (s, s_rate) = (y[is], y[n_q + is]);
        let [w, wp, w_rate, wp_rate] = k.deflection(&sp.point);
        PointBody {
            mass: sp.mass,
            a: sp.point.arm + s * wp,
            b: w + s,
            a_rate: s_rate * wp + s * wp_rate,
            b_rate: w_rate + s_rate,
            shape: &sp.point.shape,
            slope: &sp.point.slope,
            grad_a: s,
            grad_b: 0.0,
            own: Some((is, wp, 1.0)),
            grad_delta: [0.0, 0.0],
            accel_velocity: [2.0 * s_rate * wp_rate, 0.0],
            rotary: None,
        }
    });
    let delta = k.gimbal(cm);
    let engines = cm.engines().iter().filter_map(move |eng| {
        let mm = eng.moving_mass?;
        let [w, wp, w_rate, wp_rate] = k.deflection(&eng.point);
        let beta = delta - wp;
        let beta_rate = delta_rate - wp_rate;
        let (sb, cb) = beta.sin_cos();
        let l = mm.cg_offset;
        Some(PointBody {
            mass: mm.mass,
            a: eng.point.arm - l * cb,
            b: w - l * sb,
            a_rate: l * sb * beta_rate,
            b_rate: w_rate - l * cb * beta_rate,
            shape: &eng.point.shape,
            slope: &eng.point.slope,
            grad_a: -l * sb,
            grad_b: l * cb,
            own: None,
            grad_delta: [l * sb, -l * cb],
            accel_velocity: [
                l * cb * beta_rate * beta_rate,
                l * sb * beta_rate * beta_rate,
            ],
            rotary: Some(mm.inertia_about_cg),
        })
    });
    slosh.chain(engines)
}

impl PointBody<'_> {
    /// Inertial velocity of the point.
    pub fn velocity(&self, k: &Kinematics) -> [f64; 2] {
        let v = k.cg_velocity();
        let th_rate = k.pitch_rate();
        let b1 = self.a_rate - th_rate * self.b;
        let b2 = self.b_rate + th_rate * self.a;
        let rel = k.inertial(b1, b2);
        [v[0] + rel[0], v[1] + rel[1]]
    }
    /// Inertial position of the point.
    pub fn position(&self, k: &Kinematics) -> [f64; 2] {
        let rel = k.inertial(self.a, self.b);
        [k.y[Planar::X] + rel[0], k.y[Planar::Y] + rel[1]]
    }
    /// Angular velocity of its own rotation (engine masses), rad/s.
    pub fn angular_rate(&self, k: &Kinematics, delta_rate: f64) -> f64 {
        k.pitch_rate() - dot(self.slope, k.eta_rate()) + delta_rate
    }
}

/// One mass point's M += m Jᵀ J + I_cg j_ψ j_ψᵀ (upper triangle), f −= m Jᵀ (a₀ + g Ŷ) and e, from its
/// Jacobian in body-frame components (J = R(ϑ) J_b, so Jᵀ J = J_bᵀ J_b): along e₁ the columns
/// (e₁ₓ, e₁ᵧ, −B, ∂A/∂η, ∂A/∂s), along e₂ (e₂ₓ, e₂ᵧ, A, ∂B/∂η, ∂B/∂s).
pub(super) fn add_mass_point(k: &Kinematics, gravity: f64, p: &PointBody, ws: &mut Workspace) {
    let lay = k.lay;
    let (pitch, n_r) = (lay.pitch(), lay.structure().end);
    let th_rate = k.pitch_rate();
    let Workspace {
        m,
        ld,
        f,
        e,
        j1,
        j2,
        ..
    } = ws;
    let ld = *ld;
    (j1[Planar::X], j1[Planar::Y], j1[pitch]) = (k.e1[0], k.e1[1], -p.b);
    (j2[Planar::X], j2[Planar::Y], j2[pitch]) = (k.e2[0], k.e2[1], p.a);
    for i in 0..lay.n_modes {
        j1[lay.eta(i)] = p.grad_a * p.slope[i];
        j2[lay.eta(i)] = p.shape[i] + p.grad_b * p.slope[i];
    }
    let a0 = [
        p.accel_velocity[0] - 2.0 * th_rate * p.b_rate - th_rate * th_rate * p.a,
        p.accel_velocity[1] + 2.0 * th_rate * p.a_rate - th_rate * th_rate * p.b,
    ];
    let g = gravity;
    let c1 = -p.mass * (a0[0] + g * k.e1[1]);
    let c2 = -p.mass * (a0[1] + g * k.e2[1]);
    let (d1, d2) = (p.mass * p.grad_delta[0], p.mass * p.grad_delta[1]);
    // Rows of the rigid and modal coordinates (and their column of the point's own coordinate), then
    // the own coordinate's diagonal.
    let own = p.own.map(|(is, da, db)| (is, p.mass * da, p.mass * db));
    for r in 0..n_r {
        let (a1, a2) = (p.mass * j1[r], p.mass * j2[r]);
        let row = &mut m[r * ld + r..r * ld + n_r];
        row.iter_mut()
            .zip(&j1[r..n_r])
            .zip(&j2[r..n_r])
            .for_each(|((x, u), v)| *x = madd(a2, *v, madd(a1, *u, *x)));
        if let Some((is, ma, mb)) = own {
            m[r * ld + is] += ma * j1[r] + mb * j2[r];
        }
        f[r] += c1 * j1[r] + c2 * j2[r];
        e[r] += d1 * j1[r] + d2 * j2[r];
    }
    if let Some((is, da, db)) = p.own {
        m[is * ld + is] += p.mass * (da * da + db * db);
        f[is] += c1 * da + c2 * db;
        e[is] += d1 * da + d2 * db;
    }
    if let Some(inertia) = p.rotary {
        // j_ψ = (0, 0, 1, −φ′, 0): zero on X and Y, which come before ϑ.
        (j1[Planar::X], j1[Planar::Y], j1[pitch]) = (0.0, 0.0, 1.0);
        for i in 0..lay.n_modes {
            j1[lay.eta(i)] = -p.slope[i];
        }
        for r in pitch..n_r {
            let a = inertia * j1[r];
            let row = &mut m[r * ld + r..r * ld + n_r];
            row.iter_mut()
                .zip(&j1[r..n_r])
                .for_each(|(x, u)| *x = madd(a, *u, *x));
            e[r] += a;
        }
    }
}
