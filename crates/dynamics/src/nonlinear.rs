//! The nonlinear planar equations (docs/dynamics.md §4): large pitch with its sin/cos, exact point-mass
//! kinematics of slosh and engine masses, aerodynamic angle of attack by atan2, actuator limits, gravity.
//! M(q) q̈ = f(q, q̇, t) is assembled and solved at every right-hand-side evaluation.

use crate::model::{CoupledModel, ModalPoint};
use nalgebra::{DMatrix, DVector};

/// The reference path: a point with the vehicle's axial acceleration a along its path and gravity,
/// flying a zero-lift gravity turn (a straight line when g = 0).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reference {
    pub x: f64,
    pub y: f64,
    pub speed: f64,
    pub path_angle: f64,
}

impl Reference {
    pub fn tangent(&self) -> [f64; 2] {
        [self.path_angle.cos(), self.path_angle.sin()]
    }
    pub fn normal(&self) -> [f64; 2] {
        [-self.path_angle.sin(), self.path_angle.cos()]
    }
}

/// State layout: q = (X, Y, ϑ, η, s), q̇, δ, x_f, reference (X_r, Y_r, V_r, γ_r).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NlLayout {
    pub n_modes: usize,
    pub n_slosh: usize,
    pub n_filter: usize,
}

impl NlLayout {
    pub fn of(cm: &CoupledModel) -> NlLayout {
        NlLayout {
            n_modes: cm.n_modes,
            n_slosh: cm.slosh.len(),
            n_filter: cm.control.n_filter_states(),
        }
    }
    pub fn n_q(&self) -> usize {
        3 + self.n_modes + self.n_slosh
    }
    pub fn n_y(&self) -> usize {
        2 * self.n_q() + 1 + self.n_filter + 4
    }
    pub fn slosh(&self, k: usize) -> usize {
        3 + self.n_modes + k
    }
    pub fn delta(&self) -> usize {
        2 * self.n_q()
    }
    pub fn filter(&self) -> usize {
        2 * self.n_q() + 1
    }
    pub fn reference(&self) -> usize {
        2 * self.n_q() + 1 + self.n_filter
    }
}

/// Time-dependent inputs: wind toward +n (m/s) and gimbal command (rad).
pub(crate) trait Inputs {
    fn wind(&self, t: f64) -> f64;
    fn command(&self, t: f64) -> f64;
}

/// Everything derived from one state vector that the equations and the outputs share.
pub(crate) struct Kinematics<'a> {
    pub y: &'a [f64],
    pub lay: NlLayout,
    pub e1: [f64; 2],
    pub e2: [f64; 2],
    pub reference: Reference,
}

/// Dot product with four independent partial sums (so the compiler vectorizes it).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for lane in 0..4 {
            acc[lane] += x[lane] * y[lane];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

impl<'a> Kinematics<'a> {
    pub fn new(cm: &CoupledModel, y: &'a [f64]) -> Kinematics<'a> {
        let lay = NlLayout::of(cm);
        let th = y[2];
        let r = lay.reference();
        Kinematics {
            y,
            lay,
            e1: [th.cos(), th.sin()],
            e2: [-th.sin(), th.cos()],
            reference: Reference {
                x: y[r],
                y: y[r + 1],
                speed: y[r + 2],
                path_angle: y[r + 3],
            },
        }
    }
    pub fn eta(&self) -> &[f64] {
        &self.y[3..3 + self.lay.n_modes]
    }
    pub fn eta_rate(&self) -> &[f64] {
        let n_q = self.lay.n_q();
        &self.y[n_q + 3..n_q + 3 + self.lay.n_modes]
    }
    pub fn pitch_rate(&self) -> f64 {
        self.y[self.lay.n_q() + 2]
    }
    pub fn cg_velocity(&self) -> [f64; 2] {
        let n_q = self.lay.n_q();
        [self.y[n_q], self.y[n_q + 1]]
    }
    /// (w, w′, ẇ, ẇ′) of a structure point.
    pub fn deflection(&self, p: &ModalPoint) -> [f64; 4] {
        let (eta, rate) = (self.eta(), self.eta_rate());
        [
            dot(&p.shape, eta),
            dot(&p.slope, eta),
            dot(&p.shape, rate),
            dot(&p.slope, rate),
        ]
    }
    pub fn inertial(&self, b1: f64, b2: f64) -> [f64; 2] {
        [
            b1 * self.e1[0] + b2 * self.e2[0],
            b1 * self.e1[1] + b2 * self.e2[1],
        ]
    }
    /// Gimbal angle δ used by the forces (clamped to the position limit).
    pub fn gimbal(&self, cm: &CoupledModel) -> f64 {
        let d = self.y[self.lay.delta()];
        cm.control.position_limit.map_or(d, |l| d.clamp(-l, l))
    }
}

/// A mass point in body-frame coordinates (A along e₁, B along e₂, from the structure CG) with the
/// partial derivatives the Lagrangian needs.
pub(crate) struct PointBody {
    pub mass: f64,
    pub a: f64,
    pub b: f64,
    pub a_rate: f64,
    pub b_rate: f64,
    /// (index in q, ∂A/∂q_j, ∂B/∂q_j) for the internal coordinates η, s.
    pub grad: Vec<(usize, f64, f64)>,
    /// (∂A/∂δ, ∂B/∂δ).
    pub grad_delta: [f64; 2],
    /// Velocity-product parts of Ä and B̈.
    pub accel_velocity: [f64; 2],
    /// Own pitch inertia about its CG (engine masses), kg m², and its angle's gradient (ϑ: 1, η: −φ′).
    pub rotary: Option<f64>,
    pub slope: Vec<f64>,
}

/// Every mass point (slosh masses, then moving engine masses) at this state.
pub(crate) fn point_bodies(cm: &CoupledModel, k: &Kinematics, delta_rate: f64) -> Vec<PointBody> {
    let lay = k.lay;
    let y = k.y;
    let n_q = lay.n_q();
    let mut out = Vec::with_capacity(cm.slosh.len() + cm.engines.len());
    for (idx, sp) in cm.slosh.iter().enumerate() {
        let is = lay.slosh(idx);
        let (s, s_rate) = (y[is], y[n_q + is]);
        let [w, wp, w_rate, wp_rate] = k.deflection(&sp.point);
        let mut grad: Vec<(usize, f64, f64)> = (0..lay.n_modes)
            .map(|i| (3 + i, s * sp.point.slope[i], sp.point.shape[i]))
            .collect();
        grad.push((is, wp, 1.0));
        out.push(PointBody {
            mass: sp.mass,
            a: sp.point.arm + s * wp,
            b: w + s,
            a_rate: s_rate * wp + s * wp_rate,
            b_rate: w_rate + s_rate,
            grad,
            grad_delta: [0.0, 0.0],
            accel_velocity: [2.0 * s_rate * wp_rate, 0.0],
            rotary: None,
            slope: Vec::new(),
        });
    }
    let delta = k.gimbal(cm);
    for eng in &cm.engines {
        let Some(mm) = eng.moving_mass else { continue };
        let [w, wp, w_rate, wp_rate] = k.deflection(&eng.point);
        let beta = delta - wp;
        let beta_rate = delta_rate - wp_rate;
        let (sb, cb) = beta.sin_cos();
        let l = mm.cg_offset;
        let grad = (0..lay.n_modes)
            .map(|i| {
                (
                    3 + i,
                    -eng.point.slope[i] * l * sb,
                    eng.point.shape[i] + eng.point.slope[i] * l * cb,
                )
            })
            .collect();
        out.push(PointBody {
            mass: mm.mass,
            a: eng.point.arm - l * cb,
            b: w - l * sb,
            a_rate: l * sb * beta_rate,
            b_rate: w_rate - l * cb * beta_rate,
            grad,
            grad_delta: [l * sb, -l * cb],
            accel_velocity: [
                l * cb * beta_rate * beta_rate,
                l * sb * beta_rate * beta_rate,
            ],
            rotary: Some(mm.inertia_about_cg),
            slope: eng.point.slope.clone(),
        });
    }
    out
}

impl PointBody {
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
        [k.y[0] + rel[0], k.y[1] + rel[1]]
    }
    /// Angular velocity of its own rotation (engine masses), rad/s.
    pub fn angular_rate(&self, k: &Kinematics, delta_rate: f64) -> f64 {
        k.pitch_rate() - dot(&self.slope, k.eta_rate()) + delta_rate
    }
}

/// Actuator state derivative and whether it is held by a limit.
pub(crate) struct ActuatorRate {
    pub rate: f64,
    pub limited: bool,
    /// ẋ_f.
    pub filter_rate: Vec<f64>,
    /// Parts of δ̇_c known without q̈, and the coefficient of (ϑ̈ − φ′_gyroᵀη̈) in δ̇_c.
    pub command_rate_known: f64,
    pub command_rate_per_gyro_accel: f64,
}

/// Sensor signals relative to the reference attitude γ_r: attitude θ_s (rad), rate-gyro θ̇_s (rad/s),
/// the attitude sensor's own rate (rad/s), and γ̈_r (rad/s²).
pub(crate) struct Sensed {
    pub attitude: f64,
    pub rate: f64,
    pub attitude_rate: f64,
    pub path_accel: f64,
}

pub(crate) fn sensed(cm: &CoupledModel, k: &Kinematics) -> Sensed {
    let r = k.reference;
    let g = cm.flight.gravity;
    let path_rate = -g * r.path_angle.cos() / r.speed;
    let speed_rate = cm.flight.axial_acceleration - g * r.path_angle.sin();
    Sensed {
        attitude: k.y[2] - dot(&cm.attitude_sensor.slope, k.eta()) - r.path_angle,
        rate: k.pitch_rate() - dot(&cm.rate_gyro.slope, k.eta_rate()) - path_rate,
        attitude_rate: k.pitch_rate() - dot(&cm.attitude_sensor.slope, k.eta_rate()) - path_rate,
        path_accel: g * r.path_angle.sin() * path_rate / r.speed
            + g * r.path_angle.cos() * speed_rate / (r.speed * r.speed),
    }
}

/// Controller and actuator at this state; `command_input` is the external gimbal command, rad.
pub(crate) fn actuator(cm: &CoupledModel, k: &Kinematics, command_input: f64) -> ActuatorRate {
    let law = &cm.control;
    let lay = k.lay;
    let tau = law.time_constant;
    let sensors = sensed(cm, k);
    let (mut command, mut known, mut per_gyro) = (command_input, 0.0, 0.0);
    let mut filter_rate = Vec::new();
    if law.closed() {
        let u = law.attitude_gain * sensors.attitude + law.rate_gain * sensors.rate;
        let u_rate_known =
            law.attitude_gain * sensors.attitude_rate - law.rate_gain * sensors.path_accel;
        match &law.filter {
            Some(f) => {
                let x = &k.y[lay.filter()..lay.filter() + lay.n_filter];
                let n = lay.n_filter;
                filter_rate = (0..n)
                    .map(|i| dot(&f.a[i * n..(i + 1) * n], x) + f.b[i] * u)
                    .collect();
                command += dot(&f.c, x) + f.d * u;
                known = dot(&f.c, &filter_rate) + f.d * u_rate_known;
                per_gyro = f.d * law.rate_gain;
            }
            None => {
                command += u;
                known = u_rate_known;
                per_gyro = law.rate_gain;
            }
        }
    }
    let delta = k.y[lay.delta()];
    let mut delta_rate = (command - delta) / tau;
    let mut limited = false;
    if let Some(limit) = law.rate_limit {
        if delta_rate.abs() > limit {
            delta_rate = delta_rate.clamp(-limit, limit);
            limited = true;
        }
    }
    if let Some(limit) = law.position_limit {
        if (delta >= limit && delta_rate > 0.0) || (delta <= -limit && delta_rate < 0.0) {
            delta_rate = 0.0;
            limited = true;
        }
    }
    ActuatorRate {
        rate: delta_rate,
        limited,
        filter_rate,
        command_rate_known: known,
        command_rate_per_gyro_accel: per_gyro,
    }
}

/// Data of the model laid out for the right-hand side: per aerodynamic point its arm, force slope and
/// modal rows (φ then φ′, contiguous), G and the connection damping.
pub(crate) struct AeroTable {
    pub rows: Vec<f64>,
    pub arm: Vec<f64>,
    pub force_slope: Vec<f64>,
    pub deformation_inertia: DMatrix<f64>,
    pub connection_damping: DMatrix<f64>,
}

impl AeroTable {
    pub fn of(cm: &CoupledModel) -> AeroTable {
        let n = cm.n_modes;
        AeroTable {
            rows: cm
                .aero
                .iter()
                .flat_map(|p| p.point.shape.iter().chain(&p.point.slope).copied())
                .collect(),
            arm: cm.aero.iter().map(|p| p.point.arm).collect(),
            force_slope: cm.aero.iter().map(|p| p.normal_force_slope).collect(),
            deformation_inertia: DMatrix::from_row_slice(n, n, &cm.deformation_inertia),
            connection_damping: DMatrix::from_row_slice(n, n, &cm.connection_damping),
        }
    }
}

/// atan2(y, x), by atan(y/x) when x > 0 (glibc's atan2 takes a slow multi-precision path for some of
/// the nearly-axial arguments met here).
/// For |y/x| < 0.05 (every angle of attack of a small gust) atan is its odd Taylor series to the x¹⁵
/// term, truncation error below 0.05¹⁷/17 ≈ 5e-24.
pub(crate) fn angle_of(y: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return y.atan2(x);
    }
    let r = y / x;
    if r.abs() >= 0.05 {
        return r.atan();
    }
    let r2 = r * r;
    let series = [
        1.0,
        -1.0 / 3.0,
        1.0 / 5.0,
        -1.0 / 7.0,
        1.0 / 9.0,
        -1.0 / 11.0,
        1.0 / 13.0,
        -1.0 / 15.0,
    ];
    r * series.iter().rev().fold(0.0, |acc, c| acc * r2 + c)
}

/// (sin x, cos x); for |x| < 1e-3 (elastic slopes) by their Taylor series, whose truncation error
/// x⁵/120 < 1e-17 is below round-off.
fn small_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 1e-3 {
        let x2 = x * x;
        (x * (1.0 - x2 / 6.0), 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0))
    } else {
        x.sin_cos()
    }
}

/// Adds a body-frame force (F₁ along e₁, F₂ along e₂) at a structure point (arm d, deflection w, modal
/// shape φ) to the generalized forces.
fn add_force(
    f: &mut DVector<f64>,
    k: &Kinematics,
    force: [f64; 2],
    arm: f64,
    w: f64,
    shape: &[f64],
) {
    let inertial = k.inertial(force[0], force[1]);
    f[0] += inertial[0];
    f[1] += inertial[1];
    f[2] += force[1] * arm - force[0] * w;
    for (i, phi) in shape.iter().enumerate() {
        f[3 + i] += force[1] * phi;
    }
}

/// The right-hand side dy/dt.
pub(crate) fn rhs(
    cm: &CoupledModel,
    aero: &AeroTable,
    inputs: &dyn Inputs,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
) {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let (n_q, n) = (lay.n_q(), lay.n_modes);
    let fl = &cm.flight;
    let g = fl.gravity;
    let th_rate = k.pitch_rate();
    let eta = DVector::from_column_slice(k.eta());
    let eta_rate = DVector::from_column_slice(k.eta_rate());
    let mut m = DMatrix::<f64>::zeros(n_q, n_q);
    let mut f = DVector::<f64>::zeros(n_q);
    let mut e = DVector::<f64>::zeros(n_q);
    // Structure.
    let g_eta = &aero.deformation_inertia * &eta;
    m[(0, 0)] = cm.structure_mass;
    m[(1, 1)] = cm.structure_mass;
    m[(2, 2)] = cm.structure_pitch_inertia + eta.dot(&g_eta);
    f[2] -= 2.0 * th_rate * g_eta.dot(&eta_rate);
    let conn_rate = &aero.connection_damping * &eta_rate;
    for i in 0..n {
        let w = cm.angular_frequency[i];
        m[(3 + i, 3 + i)] = 1.0;
        f[3 + i] += th_rate * th_rate * g_eta[i]
            - w * w * eta[i]
            - 2.0 * cm.damping_ratio[i] * w * eta_rate[i]
            - conn_rate[i];
    }
    f[1] -= cm.structure_mass * g;
    // Slosh springs.
    for (idx, sp) in cm.slosh.iter().enumerate() {
        let is = lay.slosh(idx);
        f[is] -= sp.stiffness * y[is] + sp.damping * y[n_q + is];
    }
    // Mass points.
    let act = actuator(cm, &k, inputs.command(t));
    let points = point_bodies(cm, &k, act.rate);
    for p in &points {
        let mut jx = DVector::<f64>::zeros(n_q);
        let mut jy = DVector::<f64>::zeros(n_q);
        jx[0] = 1.0;
        jy[1] = 1.0;
        let d_theta = k.inertial(-p.b, p.a);
        jx[2] = d_theta[0];
        jy[2] = d_theta[1];
        for &(j, da, db) in &p.grad {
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
    for eng in &cm.engines {
        let [w, wp, _, _] = k.deflection(&eng.point);
        let angle = if eng.gimbaled { delta } else { 0.0 } - wp;
        let (sa, ca) = small_sin_cos(angle);
        add_force(
            &mut f,
            &k,
            [eng.thrust * ca, eng.thrust * sa],
            eng.point.arm,
            w,
            &eng.point.shape,
        );
    }
    // Axial drag through the structure CG.
    f[0] -= fl.drag * k.e1[0];
    f[1] -= fl.drag * k.e1[1];
    // Aerodynamic normal force.
    if !cm.aero.is_empty() {
        let r = k.reference;
        let (tr, nr) = (r.tangent(), r.normal());
        let wind = inputs.wind(t);
        let vc = k.cg_velocity();
        // Air-relative velocity of the CG with the along-path speed frozen at V.
        let air = [
            vc[0] + (fl.velocity - r.speed) * tr[0] - wind * nr[0],
            vc[1] + (fl.velocity - r.speed) * tr[1] - wind * nr[1],
        ];
        let air_b = [
            air[0] * k.e1[0] + air[1] * k.e1[1],
            air[0] * k.e2[0] + air[1] * k.e2[1],
        ];
        let (eta_s, rate_s) = (eta.as_slice(), eta_rate.as_slice());
        let mut modal = vec![0.0; n];
        for p in 0..aero.arm.len() {
            let (shape, slope) = aero.rows[2 * n * p..2 * n * (p + 1)].split_at(n);
            let arm = aero.arm[p];
            let (w, wp, w_rate) = (dot(shape, eta_s), dot(slope, eta_s), dot(shape, rate_s));
            let v1 = air_b[0] - th_rate * w;
            let v2 = air_b[1] + w_rate + th_rate * arm;
            let alpha = angle_of(-v2, v1) - wp;
            let (s, c) = small_sin_cos(wp);
            let normal = aero.force_slope[p] * alpha;
            let (fb1, fb2) = (normal * s, normal * c);
            let inertial = k.inertial(fb1, fb2);
            f[0] += inertial[0];
            f[1] += inertial[1];
            f[2] += fb2 * arm - fb1 * w;
            modal
                .iter_mut()
                .zip(shape)
                .for_each(|(m, phi)| *m += fb2 * phi);
        }
        for i in 0..n {
            f[3 + i] += modal[i];
        }
    }
    // Actuator, and δ̈ = α + κ·q̈ for the moving engine masses.
    let tau = cm.control.time_constant;
    let mut kappa = DVector::<f64>::zeros(n_q);
    let mut alpha = 0.0;
    if !act.limited {
        alpha = (act.command_rate_known - act.rate) / tau;
        let c = act.command_rate_per_gyro_accel / tau;
        kappa[2] = c;
        for i in 0..n {
            kappa[3 + i] = -c * cm.rate_gyro.slope[i];
        }
    }
    let qdd = if points.iter().any(|p| p.rotary.is_some()) {
        m.ger(1.0, &e, &kappa, 1.0);
        f.axpy(-alpha, &e, 1.0);
        m.lu().solve(&f)
    } else {
        // Without moving engine masses M is the symmetric positive definite Lagrangian mass matrix.
        m.cholesky().map(|c| c.solve(&f))
    }
    .unwrap_or_else(|| DVector::from_element(n_q, f64::NAN));
    dy[..n_q].copy_from_slice(&y[n_q..2 * n_q]);
    dy[n_q..2 * n_q].copy_from_slice(qdd.as_slice());
    dy[lay.delta()] = act.rate;
    dy[lay.filter()..lay.filter() + lay.n_filter].copy_from_slice(&act.filter_rate);
    let r = k.reference;
    let ri = lay.reference();
    dy[ri] = r.speed * r.path_angle.cos();
    dy[ri + 1] = r.speed * r.path_angle.sin();
    dy[ri + 2] = fl.axial_acceleration - g * r.path_angle.sin();
    dy[ri + 3] = -g * r.path_angle.cos() / r.speed;
}
