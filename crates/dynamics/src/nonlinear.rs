//! The nonlinear planar equations (docs/dynamics.md §4): large pitch with its sin/cos, exact point-mass
//! kinematics of slosh and engine masses, aerodynamic angle of attack by atan2, actuator limits, gravity.
//! M(q) q̈ = f(q, q̇, t) is assembled and solved at every right-hand-side evaluation.

use crate::model::{CoupledModel, ModalPoint};
use clusterflex_structure::{element, eval_row};
use faer::Mat;
use kernels::{cholesky_solve, lanes, madd, mat_vec};
use nalgebra::{DMatrix, DVector};
pub(crate) use series::{angle_of, small_sin_cos};
use series::{atan_series, sin_cos_series, ATAN_SERIES_LIMIT, SIN_COS_SERIES_LIMIT};

mod kernels;
mod series;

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

/// Time-dependent inputs: wind toward +n (m/s) and gimbal command (rad); a lateral force (N, along e₂)
/// at a structure point, constant over the solver's segment (the force impulse), if any.
pub(crate) trait Inputs {
    fn wind(&self, t: f64) -> f64;
    fn command(&self, t: f64) -> f64;
    fn point_force(&self) -> Option<(&ModalPoint, f64)> {
        None
    }
}

/// Everything derived from one state vector that the equations and the outputs share.
pub(crate) struct Kinematics<'a> {
    pub y: &'a [f64],
    pub lay: NlLayout,
    pub e1: [f64; 2],
    pub e2: [f64; 2],
    pub reference: Reference,
}

pub(crate) use clusterflex_structure::dot;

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
    let slosh = cm.slosh.iter().enumerate().map(move |(idx, sp)| {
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
    let engines = cm.engines.iter().filter_map(move |eng| {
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
        [k.y[0] + rel[0], k.y[1] + rel[1]]
    }
    /// Angular velocity of its own rotation (engine masses), rad/s.
    pub fn angular_rate(&self, k: &Kinematics, delta_rate: f64) -> f64 {
        k.pitch_rate() - dot(self.slope, k.eta_rate()) + delta_rate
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
                let (ss, d) = (&f.realization, f.feedthrough());
                let c = row_major(&ss.c);
                filter_rate = row_major(&ss.a)
                    .chunks_exact(x.len().max(1))
                    .enumerate()
                    .map(|(i, row)| dot(row, x) + ss.b[(i, 0)] * u)
                    .collect();
                command += dot(&c, x) + d * u;
                known = dot(&c, &filter_rate) + d * u_rate_known;
                per_gyro = d * law.rate_gain;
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

/// The model's data laid out for the right-hand side.
///
/// The aerodynamic quadrature is evaluated in nodal form: its points come in fours, one Gauss rule per
/// piece of a mesh element, and a point's w, w′ and ẇ are the Hermite interpolation of its element's
/// nodal DOFs (w and θ of both nodes), whose modal values are taken once per evaluation. The normal
/// forces are gathered back onto those nodal DOFs and projected onto the modes once. It is the same
/// quadrature as with each point's own modal rows (which are these interpolations), with 16 instead of
/// 4 n multiply-adds per point.
pub(crate) struct RhsTables {
    /// Modal values of the nodal DOFs the quadrature touches, mode-major: `[i * n_slots + k]`, m/√kg
    /// (w) or rad/√kg (θ); zero in the padding slots.
    nodal_modes: Vec<f64>,
    /// The same, slot-major with the modes padded to a multiple of 4: `[k * n4 + i]`.
    slot_modes: Vec<f64>,
    /// Number of slots, padded to a multiple of [`SLOT_BLOCK`].
    n_slots: usize,
    /// The Gauss rules of four points.
    groups: Vec<AeroGroup>,
    /// G and the connection damping, n × n row-major.
    deformation_inertia: Vec<f64>,
    connection_damping: Vec<f64>,
    /// A moving engine mass makes the system matrix M + e κᵀ unsymmetric.
    any_rotary: bool,
}

/// The entries of `m` row by row: the storage of the right-hand side's row kernels ([`mat_vec`], [`dot`]).
pub(crate) fn row_major(m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// Slots per block of the product of the nodal modal values with η and η̇ (the block's partial sums
/// stay in registers over the modes).
const SLOT_BLOCK: usize = 16;

/// One Gauss rule of four aerodynamic points on one mesh element.
struct AeroGroup {
    /// The slots of its element (w, θ of the first node, then the second).
    slots: [usize; 4],
    /// Hermite coefficients of w (1, m) and of w′ (1/m, 1), `[slot][point]`.
    shape: [[f64; 4]; 4],
    slope: [[f64; 4]; 4],
    /// `shape` transposed, `[point][slot]`.
    shape_t: [[f64; 4]; 4],
    /// Per point: arm d, m, and normal force per rad, N/rad.
    arm: [f64; 4],
    force_slope: [f64; 4],
}

impl RhsTables {
    pub fn of(cm: &CoupledModel) -> RhsTables {
        let n = cm.n_modes;
        let modes = &cm.basis.modes[..n];
        let mut slot_of = std::collections::HashMap::new();
        let mut slot_rows: Vec<Vec<f64>> = Vec::new();
        let mut groups = Vec::new();
        for (g, group) in cm.aero.chunks(4).enumerate() {
            assert_eq!(
                group.len(),
                4,
                "aerodynamic points come in Gauss rules of four"
            );
            let mut ag = AeroGroup {
                slots: [0; 4],
                shape: [[0.0; 4]; 4],
                slope: [[0.0; 4]; 4],
                shape_t: [[0.0; 4]; 4],
                arm: [0.0; 4],
                force_slope: [0.0; 4],
            };
            for (j, p) in group.iter().enumerate() {
                let b = p.point.body;
                let mesh = &cm.beam.bodies[b];
                // Body station of the point (the nose is at body station 0).
                let x = p.point.core_x - cm.noses[b].core_x;
                let nn = mesh.nodes.len();
                let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, nn - 1) - 1;
                let h = mesh.nodes[e + 1] - mesh.nodes[e];
                let xi = (x - mesh.nodes[e]) / h;
                let (shape, slope) = (element::shape(xi, h), element::shape_slope(xi, h));
                for (l, (node, dof)) in [(e, 0), (e, 1), (e + 1, 0), (e + 1, 1)]
                    .into_iter()
                    .enumerate()
                {
                    let slot = *slot_of.entry((b, node, dof)).or_insert_with(|| {
                        let row = &mesh.dofs[node][dof];
                        slot_rows.push(modes.iter().map(|m| eval_row(row, &m.shape)).collect());
                        slot_rows.len() - 1
                    });
                    assert!(j == 0 || ag.slots[l] == slot, "group {g} spans one element");
                    ag.slots[l] = slot;
                    ag.shape[l][j] = shape[l];
                    ag.shape_t[j][l] = shape[l];
                    ag.slope[l][j] = slope[l];
                }
                ag.arm[j] = p.point.arm;
                ag.force_slope[j] = p.normal_force_slope;
            }
            groups.push(ag);
        }
        let n_slots = slot_rows.len().div_ceil(SLOT_BLOCK) * SLOT_BLOCK;
        let slot_rows = &slot_rows;
        let nodal_modes = (0..n)
            .flat_map(|i| (0..n_slots).map(move |s| slot_rows.get(s).map_or(0.0, |r| r[i])))
            .collect();
        let n4 = n.next_multiple_of(4);
        let slot_modes = (0..n_slots)
            .flat_map(|s| {
                (0..n4).map(move |i| {
                    slot_rows
                        .get(s)
                        .and_then(|r| r.get(i))
                        .copied()
                        .unwrap_or(0.0)
                })
            })
            .collect();
        RhsTables {
            nodal_modes,
            slot_modes,
            n_slots,
            groups,
            deformation_inertia: row_major(&cm.deformation_inertia),
            connection_damping: row_major(&cm.connection_damping),
            any_rotary: cm.engines.iter().any(|e| e.moving_mass.is_some()),
        }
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
        let n = cm.n_modes;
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
            aero_items: Some(vec![[0.0; 3]; cm.aero.len()]),
            ..Workspace::new(cm, tables)
        }
    }
}

/// Adds a body-frame force (F₁ along e₁, F₂ along e₂) at a structure point (arm d, deflection w, modal
/// shape φ) to the generalized forces.
fn add_force(f: &mut [f64], k: &Kinematics, force: [f64; 2], arm: f64, w: f64, shape: &[f64]) {
    let inertial = k.inertial(force[0], force[1]);
    f[0] += inertial[0];
    f[1] += inertial[1];
    f[2] += force[1] * arm - force[0] * w;
    for (fi, phi) in f[3..].iter_mut().zip(shape) {
        *fi += force[1] * phi;
    }
}

/// Structure: its mass and inertia, the deformation inertia G, modal stiffness and damping, connection
/// dampers, gravity; slosh springs and dashpots.
fn structure_terms(cm: &CoupledModel, tables: &RhsTables, k: &Kinematics, ws: &mut Workspace) {
    let lay = k.lay;
    let (n_q, n) = (lay.n_q(), lay.n_modes);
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
    m[0] = cm.structure_mass;
    m[ld + 1] = cm.structure_mass;
    m[2 * ld + 2] = cm.structure_pitch_inertia + dot(eta, g_eta);
    f[2] -= 2.0 * th_rate * dot(g_eta, eta_rate);
    for i in 0..n {
        let w = cm.angular_frequency[i];
        m[(3 + i) * (ld + 1)] = 1.0;
        f[3 + i] += th_rate * th_rate * g_eta[i]
            - w * w * eta[i]
            - 2.0 * cm.damping_ratio[i] * w * eta_rate[i]
            - conn_rate[i];
    }
    f[1] -= cm.structure_mass * cm.flight.gravity;
    for (idx, sp) in cm.slosh.iter().enumerate() {
        let is = lay.slosh(idx);
        f[is] -= sp.stiffness * k.y[is] + sp.damping * k.y[n_q + is];
    }
}

/// One mass point's M += m Jᵀ J + I_cg j_ψ j_ψᵀ (upper triangle), f −= m Jᵀ (a₀ + g Ŷ) and e, from its
/// Jacobian in body-frame components (J = R(ϑ) J_b, so Jᵀ J = J_bᵀ J_b): along e₁ the columns
/// (e₁ₓ, e₁ᵧ, −B, ∂A/∂η, ∂A/∂s), along e₂ (e₂ₓ, e₂ᵧ, A, ∂B/∂η, ∂B/∂s).
fn add_mass_point(k: &Kinematics, gravity: f64, p: &PointBody, ws: &mut Workspace) {
    let n_r = 3 + k.lay.n_modes;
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
    j1[..3].copy_from_slice(&[k.e1[0], k.e1[1], -p.b]);
    j2[..3].copy_from_slice(&[k.e2[0], k.e2[1], p.a]);
    for i in 0..n_r - 3 {
        j1[3 + i] = p.grad_a * p.slope[i];
        j2[3 + i] = p.shape[i] + p.grad_b * p.slope[i];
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
        // j_ψ = (0, 0, 1, −φ′, 0).
        j1[..3].copy_from_slice(&[0.0, 0.0, 1.0]);
        for i in 0..n_r - 3 {
            j1[3 + i] = -p.slope[i];
        }
        for r in 2..n_r {
            let a = inertia * j1[r];
            let row = &mut m[r * ld + r..r * ld + n_r];
            row.iter_mut()
                .zip(&j1[r..n_r])
                .for_each(|(x, u)| *x = madd(a, *u, *x));
            e[r] += a;
        }
    }
}

/// Air-relative velocity of the structure CG in body axes (m/s), the along-path speed frozen at V.
pub(crate) fn air_velocity(cm: &CoupledModel, k: &Kinematics, wind: f64) -> [f64; 2] {
    let fl = &cm.flight;
    let r = k.reference;
    let (tr, nr) = (r.tangent(), r.normal());
    let vc = k.cg_velocity();
    let air = [
        vc[0] + (fl.velocity - r.speed) * tr[0] - wind * nr[0],
        vc[1] + (fl.velocity - r.speed) * tr[1] - wind * nr[1],
    ];
    [dot(&air, &k.e1), dot(&air, &k.e2)]
}

/// The aerodynamic normal force of docs/dynamics.md §4 at every quadrature point, added to f.
fn aero_terms(
    cm: &CoupledModel,
    tables: &RhsTables,
    k: &Kinematics,
    wind: f64,
    ws: &mut Workspace,
) {
    let th_rate = k.pitch_rate();
    let air_b = air_velocity(cm, k, wind);
    let Workspace {
        f,
        nodal,
        nodal_rate,
        nodal_force,
        aero_items,
        ..
    } = ws;
    nodal_values(tables, k.eta(), k.eta_rate(), nodal, nodal_rate);
    let flow = Flow { air_b, th_rate };
    let mut nodal = Nodal {
        values: nodal,
        rates: nodal_rate,
        forces: nodal_force,
        items: aero_items.as_deref_mut(),
    };
    let [force1, force2, moment] = aero_points::<true>(tables, &flow, &mut nodal)
        .or_else(|| aero_points::<false>(tables, &flow, &mut nodal))
        .expect("the general path always succeeds");
    let inertial = k.inertial(force1, force2);
    f[0] += inertial[0];
    f[1] += inertial[1];
    f[2] += moment;
    modal_forces(tables, nodal_force, &mut f[3..3 + k.lay.n_modes]);
}

/// f += Σ F φ, the modal forces of the nodal forces F, slot by slot, for blocks of 16 modes and then
/// of 4 (their partial sums stay in registers; the modes padded to a multiple of 4 in the table).
fn modal_forces(tables: &RhsTables, nodal_force: &[f64], f: &mut [f64]) {
    let n4 = f.len().next_multiple_of(4);
    let mut first = 0;
    while first < n4 {
        first += if n4 - first >= 16 {
            modal_block::<16>(tables, nodal_force, first, f)
        } else {
            modal_block::<4>(tables, nodal_force, first, f)
        };
    }
}

/// f_i += Σ_k F_k φ_i(k) for the W modes from `first` (those of them that exist); returns W.
fn modal_block<const W: usize>(
    tables: &RhsTables,
    nodal_force: &[f64],
    first: usize,
    f: &mut [f64],
) -> usize {
    let n4 = f.len().next_multiple_of(4);
    let mut acc = [0.0; W];
    for (row, &force) in tables.slot_modes.chunks_exact(n4).zip(nodal_force) {
        let row: &[f64; W] = row[first..first + W].try_into().expect("W modes");
        for (x, &c) in acc.iter_mut().zip(row) {
            *x = madd(c, force, *x);
        }
    }
    for (fi, x) in f[first..].iter_mut().zip(acc) {
        *fi += x;
    }
    W
}

/// Nodal values of w or θ from η and from η̇, a block of [`SLOT_BLOCK`] slots at a time.
fn nodal_values(
    tables: &RhsTables,
    eta: &[f64],
    eta_rate: &[f64],
    nodal: &mut [f64],
    nodal_rate: &mut [f64],
) {
    let n_slots = tables.n_slots;
    for (b, (nw, nr)) in nodal
        .chunks_exact_mut(SLOT_BLOCK)
        .zip(nodal_rate.chunks_exact_mut(SLOT_BLOCK))
        .enumerate()
    {
        let (mut a, mut c) = ([0.0; SLOT_BLOCK], [0.0; SLOT_BLOCK]);
        for ((phi, &x), &v) in tables
            .nodal_modes
            .chunks_exact(n_slots)
            .zip(eta)
            .zip(eta_rate)
        {
            let phi = &phi[b * SLOT_BLOCK..(b + 1) * SLOT_BLOCK];
            for l in 0..SLOT_BLOCK {
                a[l] = madd(x, phi[l], a[l]);
                c[l] = madd(v, phi[l], c[l]);
            }
        }
        nw.copy_from_slice(&a);
        nr.copy_from_slice(&c);
    }
}

/// Air-relative velocity of the CG in body axes (m/s) and the pitch rate (rad/s).
struct Flow {
    air_b: [f64; 2],
    th_rate: f64,
}

/// The aerodynamic quadrature's nodal values of w or θ and their rates, its nodal normal forces, and
/// where to record each point's force (F₁, F₂, w).
struct Nodal<'w> {
    values: &'w [f64],
    rates: &'w [f64],
    forces: &'w mut [f64],
    items: Option<&'w mut [[f64; 3]]>,
}

/// Σ F₁, Σ F₂ (N) and the moment Σ (F₂ d − F₁ w) (N m) of the normal forces at every aerodynamic point,
/// with F₂ gathered onto the nodal DOFs in `nodal.forces` (and every point's (F₁, F₂, w) recorded in
/// `nodal.items` if given). α_local = atan2(−v·e₂, v·e₁) − w′ with
/// v₁ = V₁ − ϑ̇ w, v₂ = V₂ + ẇ + ϑ̇ d; the normal force q S dC_Nα/dx α_local along (sin w′, cos w′).
/// `SERIES`: branch-free (so it vectorizes) by the series of `angle_of` and `small_sin_cos`, None
/// unless every point is in their ranges, as in any small-angle flight.
fn aero_points<const SERIES: bool>(
    tables: &RhsTables,
    flow: &Flow,
    nodal: &mut Nodal,
) -> Option<[f64; 3]> {
    let [air1, air2] = flow.air_b;
    let th_rate = flow.th_rate;
    // Partial sums per point of the group (the lanes of a 4-wide vector).
    let (mut f1, mut f2, mut m2, mut m1) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
    // Largest |v₂/v₁| and |w′|, smallest v₁ (a NaN point makes the result NaN on either path).
    let (mut r_max, mut wp_max, mut v1_min) = ([0.0_f64; 4], [0.0_f64; 4], [f64::INFINITY; 4]);
    nodal.forces.iter_mut().for_each(|x| *x = 0.0);
    for (gi, g) in tables.groups.iter().enumerate() {
        let (mut w, mut wp, mut w_rate) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for l in 0..4 {
            let (u, ur) = (nodal.values[g.slots[l]], nodal.rates[g.slots[l]]);
            for j in 0..4 {
                w[j] = madd(g.shape[l][j], u, w[j]);
                wp[j] = madd(g.slope[l][j], u, wp[j]);
                w_rate[j] = madd(g.shape[l][j], ur, w_rate[j]);
            }
        }
        let (mut fb1, mut fb2) = ([0.0; 4], [0.0; 4]);
        for j in 0..4 {
            let v1 = air1 - th_rate * w[j];
            let v2 = air2 + w_rate[j] + th_rate * g.arm[j];
            let (alpha, (s, c)) = if SERIES {
                let r = -v2 / v1;
                r_max[j] = if r.abs() <= r_max[j] {
                    r_max[j]
                } else {
                    r.abs()
                };
                wp_max[j] = if wp[j].abs() <= wp_max[j] {
                    wp_max[j]
                } else {
                    wp[j].abs()
                };
                v1_min[j] = if v1 >= v1_min[j] { v1_min[j] } else { v1 };
                (atan_series(r), sin_cos_series(wp[j]))
            } else {
                (angle_of(-v2, v1), small_sin_cos(wp[j]))
            };
            let n = g.force_slope[j] * (alpha - wp[j]);
            let (e1, e2) = (n * s, n * c);
            f1[j] += e1;
            f2[j] += e2;
            m2[j] += e2 * g.arm[j];
            m1[j] += e1 * w[j];
            (fb1[j], fb2[j]) = (e1, e2);
        }
        if let Some(items) = nodal.items.as_deref_mut() {
            for j in 0..4 {
                items[4 * gi + j] = [fb1[j], fb2[j], w[j]];
            }
        }
        // The slots' shares Σ_j N_l(x_j) F₂ⱼ as one 4-wide vector.
        let mut share = [0.0; 4];
        for (coef, &force) in g.shape_t.iter().zip(&fb2) {
            for (x, &c) in share.iter_mut().zip(coef) {
                *x = madd(c, force, *x);
            }
        }
        for (&slot, x) in g.slots.iter().zip(share) {
            nodal.forces[slot] += x;
        }
    }
    let in_range = (0..4).all(|j| {
        v1_min[j] > 0.0 && r_max[j] < ATAN_SERIES_LIMIT && wp_max[j] < SIN_COS_SERIES_LIMIT
    });
    (!SERIES || in_range).then(|| [lanes(f1), lanes(f2), lanes(m2) - lanes(m1)])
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
    let fl = &cm.flight;
    structure_terms(cm, tables, &k, ws);
    ws.e.iter_mut().for_each(|x| *x = 0.0);
    let act = actuator(cm, &k, inputs.command(t));
    for p in point_bodies(cm, &k, act.rate) {
        add_mass_point(&k, fl.gravity, &p, ws);
    }
    // Thrust along the local axis at each gimbal.
    let delta = k.gimbal(cm);
    for eng in &cm.engines {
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
    ws.f[0] -= fl.drag * k.e1[0];
    ws.f[1] -= fl.drag * k.e1[1];
    if !cm.aero.is_empty() {
        aero_terms(cm, tables, &k, inputs.wind(t), ws);
    }
    let qdd = &mut dy[n_q..2 * n_q];
    qdd.copy_from_slice(&ws.f);
    let solved = if tables.any_rotary {
        // Actuator: δ̈ = α + κ·q̈ for the moving engine masses, (M + e κᵀ) q̈ = f − e α.
        let tau = cm.control.time_constant;
        let mut kappa = vec![0.0; n_q];
        let mut alpha = 0.0;
        if !act.limited {
            alpha = (act.command_rate_known - act.rate) / tau;
            let c = act.command_rate_per_gyro_accel / tau;
            kappa[2] = c;
            for i in 0..n {
                kappa[3 + i] = -c * cm.rate_gyro.slope[i];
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
    dy[lay.filter()..lay.filter() + lay.n_filter].copy_from_slice(&act.filter_rate);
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
