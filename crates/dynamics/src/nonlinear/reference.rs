//! Test-only reference: the right-hand side of docs/dynamics.md §4 evaluated the straightforward way
//! (inertial-frame Jacobians of every mass point, dense rank-one updates of M, nalgebra's Cholesky or LU,
//! and the aerodynamic quadrature point by point from each point's own modal rows), against which the
//! optimized [`super::rhs`] is checked.

use super::{actuator, add_force, angle_of, dot, point_bodies, small_sin_cos, Inputs, Kinematics};
use crate::model::CoupledModel;
use nalgebra::{DMatrix, DVector};

/// dy/dt by the straightforward evaluation.
pub(crate) fn reference_rhs(
    cm: &CoupledModel,
    inputs: &dyn Inputs,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
) {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let (n_q, n) = (lay.n_q(), lay.n_modes);
    let fl = cm.flight();
    let g = fl.gravity;
    let th_rate = k.pitch_rate();
    let eta = DVector::from_column_slice(k.eta());
    let eta_rate = DVector::from_column_slice(k.eta_rate());
    let mut m = DMatrix::<f64>::zeros(n_q, n_q);
    let mut f = DVector::<f64>::zeros(n_q);
    let mut e = DVector::<f64>::zeros(n_q);
    // Structure.
    let g_eta = DMatrix::from_fn(n, n, |i, j| cm.deformation_inertia()[(i, j)]) * &eta;
    m[(0, 0)] = cm.structure_mass();
    m[(1, 1)] = cm.structure_mass();
    m[(2, 2)] = cm.structure_pitch_inertia() + eta.dot(&g_eta);
    f[2] -= 2.0 * th_rate * g_eta.dot(&eta_rate);
    let conn_rate = DMatrix::from_fn(n, n, |i, j| cm.connection_damping()[(i, j)]) * &eta_rate;
    for i in 0..n {
        let w = cm.angular_frequency()[i];
        m[(3 + i, 3 + i)] = 1.0;
        f[3 + i] += th_rate * th_rate * g_eta[i]
            - w * w * eta[i]
            - 2.0 * cm.damping_ratio()[i] * w * eta_rate[i]
            - conn_rate[i];
    }
    f[1] -= cm.structure_mass() * g;
    for (idx, sp) in cm.slosh().iter().enumerate() {
        let is = lay.slosh(idx);
        f[is] -= sp.stiffness * y[is] + sp.damping * y[n_q + is];
    }
    // Mass points, with their inertial-frame Jacobians.
    let act = actuator(cm, &k, inputs.command(t));
    let mut any_rotary = false;
    for p in point_bodies(cm, &k, act.rate) {
        let mut jx = DVector::<f64>::zeros(n_q);
        let mut jy = DVector::<f64>::zeros(n_q);
        jx[0] = 1.0;
        jy[1] = 1.0;
        let d_theta = k.inertial(-p.b, p.a);
        jx[2] = d_theta[0];
        jy[2] = d_theta[1];
        for i in 0..n {
            let v = k.inertial(p.grad_a * p.slope[i], p.shape[i] + p.grad_b * p.slope[i]);
            jx[3 + i] += v[0];
            jy[3 + i] += v[1];
        }
        if let Some((j, da, db)) = p.own {
            let v = k.inertial(da, db);
            jx[j] += v[0];
            jy[j] += v[1];
        }
        let a0 = k.inertial(
            p.accel_velocity[0] - 2.0 * th_rate * p.b_rate - th_rate * th_rate * p.a,
            p.accel_velocity[1] + 2.0 * th_rate * p.a_rate - th_rate * th_rate * p.b,
        );
        let gd = k.inertial(p.grad_delta[0], p.grad_delta[1]);
        m.ger(p.mass, &jx, &jx, 1.0);
        m.ger(p.mass, &jy, &jy, 1.0);
        f.axpy(-p.mass * a0[0], &jx, 1.0);
        f.axpy(-p.mass * (a0[1] + g), &jy, 1.0);
        e.axpy(p.mass * gd[0], &jx, 1.0);
        e.axpy(p.mass * gd[1], &jy, 1.0);
        if let Some(inertia) = p.rotary {
            any_rotary = true;
            let mut jr = DVector::<f64>::zeros(n_q);
            jr[2] = 1.0;
            for i in 0..n {
                jr[3 + i] = -p.slope[i];
            }
            m.ger(inertia, &jr, &jr, 1.0);
            e.axpy(inertia, &jr, 1.0);
        }
    }
    // Thrust along the local axis at each gimbal.
    let delta = k.gimbal(cm);
    for eng in cm.engines() {
        let [w, wp, _, _] = k.deflection(&eng.point);
        let angle = if eng.gimbaled { delta } else { 0.0 } - wp;
        let (sa, ca) = small_sin_cos(angle);
        let force = [eng.thrust * ca, eng.thrust * sa];
        add_force(
            f.as_mut_slice(),
            &k,
            force,
            eng.point.arm,
            w,
            &eng.point.shape,
        );
    }
    f[0] -= fl.drag * k.e1[0];
    f[1] -= fl.drag * k.e1[1];
    // Aerodynamic normal force, point by point.
    if !cm.aero().is_empty() {
        let r = k.reference;
        let (tr, nr) = (r.tangent(), r.normal());
        let wind = inputs.wind(t);
        let vc = k.cg_velocity();
        let air = [
            vc[0] + (fl.velocity - r.speed) * tr[0] - wind * nr[0],
            vc[1] + (fl.velocity - r.speed) * tr[1] - wind * nr[1],
        ];
        let air_b = [dot(&air, &k.e1), dot(&air, &k.e2)];
        for p in cm.aero() {
            let (shape, slope, arm) = (&p.point.shape, &p.point.slope, p.point.arm);
            let (w, wp, w_rate) = (
                dot(shape, eta.as_slice()),
                dot(slope, eta.as_slice()),
                dot(shape, eta_rate.as_slice()),
            );
            let v1 = air_b[0] - th_rate * w;
            let v2 = air_b[1] + w_rate + th_rate * arm;
            let alpha = angle_of(-v2, v1) - wp;
            let (s, c) = small_sin_cos(wp);
            let normal = p.normal_force_slope * alpha;
            add_force(
                f.as_mut_slice(),
                &k,
                [normal * s, normal * c],
                arm,
                w,
                shape,
            );
        }
    }
    // Actuator, and δ̈ = α + κ·q̈ for the moving engine masses.
    let tau = cm.control().time_constant;
    let mut kappa = DVector::<f64>::zeros(n_q);
    let mut alpha = 0.0;
    if !act.limited {
        alpha = (act.command_rate_known - act.rate) / tau;
        let c = act.command_rate_per_gyro_accel / tau;
        kappa[2] = c;
        for i in 0..n {
            kappa[3 + i] = -c * cm.rate_gyro().slope[i];
        }
    }
    let qdd = if any_rotary {
        m.ger(1.0, &e, &kappa, 1.0);
        f.axpy(-alpha, &e, 1.0);
        m.lu().solve(&f)
    } else {
        m.cholesky().map(|c| c.solve(&f))
    }
    .expect("regular mass matrix");
    dy[..n_q].copy_from_slice(&y[n_q..2 * n_q]);
    dy[n_q..2 * n_q].copy_from_slice(qdd.as_slice());
    dy[lay.delta()] = act.rate;
    dy[lay.filters()].copy_from_slice(&act.filter_rate);
    let r = k.reference;
    let ri = lay.reference();
    dy[ri] = r.speed * r.path_angle.cos();
    dy[ri + 1] = r.speed * r.path_angle.sin();
    dy[ri + 2] = fl.axial_acceleration - g * r.path_angle.sin();
    dy[ri + 3] = -g * r.path_angle.cos() / r.speed;
}
