//! The nonlinear planar equations (docs/dynamics.md §4): large pitch with its sin/cos, exact point-mass
//! kinematics of slosh and engine masses, aerodynamic angle of attack by atan2, actuator limits, gravity.
//! M(q) q̈ = f(q, q̇, t) is assembled and solved at every right-hand-side evaluation.

use crate::layout::Planar;
use crate::model::{CoupledModel, ModalPoint};
pub(crate) use actuator::{actuator, sensed};
use aero::aero_terms;
pub(crate) use aero::{row_major, RhsTables};
use kernels::{cholesky_solve, mat_vec};
pub(crate) use kinematics::{dot, Kinematics, NlLayout};
use nalgebra::{DMatrix, DVector};
use points::add_mass_point;
pub(crate) use points::point_bodies;
pub(crate) use series::{angle_of, small_sin_cos};

mod actuator;
mod aero;
mod kernels;
mod kinematics;
mod points;
mod series;

/// Time-dependent inputs: wind toward +n (m/s) and gimbal command (rad); a lateral force (N, along e₂)
/// at a structure point, constant over the solver's segment (the force impulse), if any.
pub(crate) trait Inputs {
    fn wind(&self, t: f64) -> f64;
    fn command(&self, t: f64) -> f64;
    fn point_force(&self) -> Option<(&ModalPoint, f64)> {
        None
    }
}

/// Buffers of the right-hand side, reused from one evaluation to the next.
pub(crate) struct Workspace {
    /// M (upper triangle), n_q rows of `ld` row-major; then its Cholesky factor.
    m: Vec<f64>,
    /// Row stride of `m`: n_q rounded up to a multiple of 4.
    ld: usize,
    f: Vec<f64>,
    e: Vec<f64>,
    j1: Vec<f64>,
    j2: Vec<f64>,
    g_eta: Vec<f64>,
    conn_rate: Vec<f64>,
    /// Nodal values of w or θ from η and η̇, and the nodal normal forces.
    nodal: Vec<f64>,
    nodal_rate: Vec<f64>,
    nodal_force: Vec<f64>,
    /// When recording (for the load recovery, [`Workspace::recording`]): the body-frame normal force
    /// (F₁, F₂), N, and the deflection w, m, of every aerodynamic point at the last evaluation.
    pub aero_items: Option<Vec<[f64; 3]>>,
}

impl Workspace {
    pub fn new(cm: &CoupledModel, tables: &RhsTables) -> Workspace {
        let n_q = NlLayout::of(cm).n_q();
        let n = cm.n_modes();
        Workspace {
            m: vec![0.0; n_q * n_q.next_multiple_of(4)],
            ld: n_q.next_multiple_of(4),
            f: vec![0.0; n_q],
            e: vec![0.0; n_q],
            j1: vec![0.0; n_q],
            j2: vec![0.0; n_q],
            g_eta: vec![0.0; n],
            conn_rate: vec![0.0; n],
            nodal: vec![0.0; tables.n_slots],
            nodal_rate: vec![0.0; tables.n_slots],
            nodal_force: vec![0.0; tables.n_slots],
            aero_items: None,
        }
    }

    /// The same, recording every aerodynamic point's force in `aero_items`.
    pub fn recording(cm: &CoupledModel, tables: &RhsTables) -> Workspace {
        Workspace {
            aero_items: Some(vec![[0.0; 3]; cm.aero().len()]),
            ..Workspace::new(cm, tables)
        }
    }
}

/// Adds a body-frame force (F₁ along e₁, F₂ along e₂) at a structure point (arm d, deflection w, modal
/// shape φ) to the generalized forces.
fn add_force(f: &mut [f64], k: &Kinematics, force: [f64; 2], arm: f64, w: f64, shape: &[f64]) {
    let inertial = k.inertial(force[0], force[1]);
    f[Planar::X] += inertial[0];
    f[Planar::Y] += inertial[1];
    f[k.lay.pitch()] += force[1] * arm - force[0] * w;
    for (fi, phi) in f[k.lay.etas()].iter_mut().zip(shape) {
        *fi += force[1] * phi;
    }
}

/// Structure: its mass and inertia, the deformation inertia G, modal stiffness and damping, connection
/// dampers, gravity; slosh springs and dashpots.
fn structure_terms(cm: &CoupledModel, tables: &RhsTables, k: &Kinematics, ws: &mut Workspace) {
    let lay = k.lay;
    let n = lay.n_modes;
    let (eta, eta_rate, th_rate) = (k.eta(), k.eta_rate(), k.pitch_rate());
    let Workspace {
        m,
        ld,
        f,
        g_eta,
        conn_rate,
        ..
    } = ws;
    let ld = *ld;
    m.iter_mut().for_each(|x| *x = 0.0);
    f.iter_mut().for_each(|x| *x = 0.0);
    mat_vec(g_eta, &tables.deformation_inertia, eta);
    mat_vec(conn_rate, &tables.connection_damping, eta_rate);
    // M is row-major with leading dimension ld: the diagonal entry of coordinate j is m[j (ld + 1)].
    let pitch = lay.pitch();
    m[Planar::X * (ld + 1)] = cm.structure_mass();
    m[Planar::Y * (ld + 1)] = cm.structure_mass();
    m[pitch * (ld + 1)] = cm.structure_pitch_inertia() + dot(eta, g_eta);
    f[pitch] -= 2.0 * th_rate * dot(g_eta, eta_rate);
    for i in 0..n {
        let w = cm.angular_frequency()[i];
        let ie = lay.eta(i);
        m[ie * (ld + 1)] = 1.0;
        f[ie] += th_rate * th_rate * g_eta[i]
            - w * w * eta[i]
            - 2.0 * cm.damping_ratio()[i] * w * eta_rate[i]
            - conn_rate[i];
    }
    f[Planar::Y] -= cm.structure_mass() * cm.flight().gravity;
    for (idx, sp) in cm.slosh().iter().enumerate() {
        let is = lay.slosh(idx);
        f[is] -= sp.stiffness * k.y[is] + sp.damping * k.y[lay.rate(is)];
    }
}

/// The right-hand side dy/dt (docs/dynamics.md §4).
pub(crate) fn rhs(
    cm: &CoupledModel,
    tables: &RhsTables,
    ws: &mut Workspace,
    inputs: &dyn Inputs,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
) {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let (n_q, n) = (lay.n_q(), lay.n_modes);
    let fl = cm.flight();
    structure_terms(cm, tables, &k, ws);
    ws.e.iter_mut().for_each(|x| *x = 0.0);
    let act = actuator(cm, &k, inputs.command(t));
    for p in point_bodies(cm, &k, act.rate) {
        add_mass_point(&k, fl.gravity, &p, ws);
    }
    // Thrust along the local axis at each gimbal.
    let delta = k.gimbal(cm);
    for eng in cm.engines() {
        let [w, wp, _, _] = k.deflection(&eng.point);
        let angle = if eng.gimbaled { delta } else { 0.0 } - wp;
        let (sa, ca) = small_sin_cos(angle);
        let force = [eng.thrust * ca, eng.thrust * sa];
        add_force(&mut ws.f, &k, force, eng.point.arm, w, &eng.point.shape);
    }
    // The force impulse, along e₂ at its (deformed) point.
    if let Some((p, force)) = inputs.point_force() {
        let [w, _, _, _] = k.deflection(p);
        add_force(&mut ws.f, &k, [0.0, force], p.arm, w, &p.shape);
    }
    // Axial drag through the structure CG.
    ws.f[Planar::X] -= fl.drag * k.e1[0];
    ws.f[Planar::Y] -= fl.drag * k.e1[1];
    if !cm.aero().is_empty() {
        aero_terms(cm, tables, &k, inputs.wind(t), ws);
    }
    let qdd = &mut dy[n_q..2 * n_q];
    qdd.copy_from_slice(&ws.f);
    let solved = if tables.any_rotary {
        // Actuator: δ̈ = α + κ·q̈ for the moving engine masses, (M + e κᵀ) q̈ = f − e α.
        let tau = cm.control().time_constant;
        let mut kappa = vec![0.0; n_q];
        let mut alpha = 0.0;
        if !act.limited {
            alpha = (act.command_rate_known - act.rate) / tau;
            let c = act.command_rate_per_gyro_accel / tau;
            kappa[lay.pitch()] = c;
            for i in 0..n {
                kappa[lay.eta(i)] = -c * cm.rate_gyro().slope[i];
            }
        }
        // nalgebra's LU, not faer's: with faer's partial-pivot LU the round-off of q̈ changes the adaptive
        // steps (RV-1 with a 3 t gimballed mass: 56 more right-hand sides in 17,800, output extremes of
        // 1e-13 moved by 50 %, dominant frequencies by 6e-7 relative), more than round-off in the results.
        let full = DMatrix::from_fn(n_q, n_q, |r, c| {
            ws.m[r.min(c) * ws.ld + r.max(c)] + ws.e[r] * kappa[c]
        });
        let rhs = DVector::from_fn(n_q, |r, _| ws.f[r] - alpha * ws.e[r]);
        full.lu()
            .solve(&rhs)
            .map(|x| qdd.copy_from_slice(x.as_slice()))
            .is_some()
    } else {
        // Without moving engine masses M is the symmetric positive definite Lagrangian mass matrix.
        cholesky_solve(&mut ws.m, ws.ld, qdd)
    };
    if !solved {
        qdd.iter_mut().for_each(|x| *x = f64::NAN);
    }
    dy[..n_q].copy_from_slice(&y[n_q..2 * n_q]);
    dy[lay.delta()] = act.rate;
    dy[lay.filters()].copy_from_slice(&act.filter_rate);
    let r = k.reference;
    let ri = lay.reference();
    let g = fl.gravity;
    dy[ri] = r.speed * r.path_angle.cos();
    dy[ri + 1] = r.speed * r.path_angle.sin();
    dy[ri + 2] = fl.axial_acceleration - g * r.path_angle.sin();
    dy[ri + 3] = -g * r.path_angle.cos() / r.speed;
}

#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
