//! The linear time-invariant model of the time slice: the first-order expansion of the nonlinear
//! equations (docs/dynamics.md §5) about the trimmed straight, accelerating flight, assembled term by term.

use crate::error::DynamicsError;
pub(crate) use crate::layout::Layout;
use crate::layout::{Lateral, RigidCoordinates};
use crate::model::{CoupledModel, ModalPoint};
use crate::outputs::Output;
use crate::signals::{OutputKind, StateKind};
use clusterflex_lti::{SignalNames, StateSpace};
use faer::{Col, Mat};

/// Input names of [`linear_model`]: lateral wind toward +n (m/s), gimbal command added to the
/// controller output (rad).
pub const INPUTS: [&str; 2] = ["wind", "gimbal_command"];

/// Second-order form M q̈ + C q̇ + K q + k_δ δ + e δ̈ = f_w w: M, C, K `n_q × n_q`, the rest `n_q`.
struct SecondOrder {
    m: Mat<f64>,
    c: Mat<f64>,
    k: Mat<f64>,
    k_delta: Col<f64>,
    e: Col<f64>,
    f_wind: Col<f64>,
}

/// `target += (scale u) vᵀ`, entry by entry in that order of operations.
fn add_outer(target: &mut Mat<f64>, scale: f64, u: &Col<f64>, v: &Col<f64>) {
    for j in 0..v.nrows() {
        for i in 0..u.nrows() {
            target[(i, j)] += scale * u[i] * v[j];
        }
    }
}

/// `target += scale v`.
fn add_scaled(target: &mut Col<f64>, scale: f64, v: &Col<f64>) {
    for i in 0..v.nrows() {
        target[i] += scale * v[i];
    }
}

/// `v / divisor`, entry by entry.
fn divided(v: &Col<f64>, divisor: f64) -> Col<f64> {
    Col::from_fn(v.nrows(), |i| v[i] / divisor)
}

/// `Mᵀ v` (`M` `n × m`, `v` `n`), each entry the sum over the rows of `M` in order.
fn transposed_product(m: &Mat<f64>, v: &Col<f64>) -> Col<f64> {
    Col::from_fn(m.ncols(), |j| {
        (1..m.nrows()).fold(m[(0, j)] * v[0], |sum, i| sum + v[i] * m[(i, j)])
    })
}

/// `M N` for a narrow `N` (`M` `n × k`, `N` `k × m`), each entry the sum over k in order.
fn product(m: &Mat<f64>, n: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), n.ncols(), |i, j| {
        (1..m.ncols()).fold(m[(i, 0)] * n[(0, j)], |sum, k| sum + n[(k, j)] * m[(i, k)])
    })
}

/// The lateral row of a structure point: n-displacement = z + d θ + φᵀη.
fn lateral_row(lay: &Layout, p: &ModalPoint) -> Col<f64> {
    let mut h = Col::zeros(lay.n_q());
    h[Lateral::DRIFT] = 1.0;
    h[Lateral::PITCH] = p.arm;
    for i in 0..lay.n_modes {
        h[lay.eta(i)] = p.shape[i];
    }
    h
}

/// The tilt row of a structure point: local section angle θ − w′.
fn tilt_row(lay: &Layout, p: &ModalPoint) -> Col<f64> {
    let mut h = Col::zeros(lay.n_q());
    h[Lateral::PITCH] = 1.0;
    for i in 0..lay.n_modes {
        h[lay.eta(i)] = -p.slope[i];
    }
    h
}

fn second_order(cm: &CoupledModel, lay: &Layout) -> SecondOrder {
    let n_q = lay.n_q();
    let n = lay.n_modes;
    let mut so = SecondOrder {
        m: Mat::zeros(n_q, n_q),
        c: Mat::zeros(n_q, n_q),
        k: Mat::zeros(n_q, n_q),
        k_delta: Col::zeros(n_q),
        e: Col::zeros(n_q),
        f_wind: Col::zeros(n_q),
    };
    let a = cm.flight().axial_acceleration;
    let v = cm.flight().velocity;
    // The rigid coordinates' indices in q: drift z and pitch θ.
    const Z: usize = Lateral::DRIFT;
    const TH: usize = Lateral::PITCH;
    // Structure (mean axes): m_s z̈, I_s θ̈, η̈ + (2ζω + C_conn) η̇ + ω² η.
    so.m[(Z, Z)] = cm.structure_mass();
    so.m[(TH, TH)] = cm.structure_pitch_inertia();
    for i in 0..n {
        let ii = lay.eta(i);
        so.m[(ii, ii)] = 1.0;
        so.k[(ii, ii)] = cm.angular_frequency()[i].powi(2);
        so.c[(ii, ii)] = 2.0 * cm.damping_ratio()[i] * cm.angular_frequency()[i];
        for j in 0..n {
            so.c[(ii, lay.eta(j))] += cm.connection_damping()[(i, j)];
        }
    }
    // Slosh masses: point mass in the accelerating vehicle, moving along the local tank normal.
    for (k, sp) in cm.slosh().iter().enumerate() {
        let is = lay.slosh(k);
        let (m, d) = (sp.mass, sp.point.arm);
        let mut g = lateral_row(lay, &sp.point);
        g[is] = 1.0;
        add_outer(&mut so.m, m, &g, &g);
        // θ row: −m a (d θ + w + s); η_i row: m a (s φ′_i − φ_i θ); s row: m a (w′ − θ).
        let mut b_row = g.clone();
        b_row[Z] = 0.0;
        b_row[TH] = d;
        for j in 0..n_q {
            so.k[(TH, j)] -= m * a * b_row[j];
        }
        for i in 0..n {
            let ii = lay.eta(i);
            so.k[(ii, is)] += m * a * sp.point.slope[i];
            so.k[(ii, TH)] -= m * a * sp.point.shape[i];
            so.k[(is, ii)] += m * a * sp.point.slope[i];
        }
        so.k[(is, TH)] -= m * a;
        so.k[(is, is)] += sp.stiffness;
        so.c[(is, is)] += sp.damping;
    }
    // Engines: thrust along the local axis at the gimbal, plus the moving engine mass.
    for eng in cm.engines() {
        let p = &eng.point;
        let gimbal = if eng.gimbaled { 1.0 } else { 0.0 };
        let t = eng.thrust;
        let h = lateral_row(lay, p);
        // Generalized force T (δ − w′) h − T w e_θ + T θ e_z (the last from the tilted thrust line).
        let tilt = tilt_row(lay, p);
        for j in 0..n_q {
            // T(θ − w′) per lateral row, minus T θ on the rows where the thrust line's tilt θ cancels.
            let slope_part = tilt[j] - if j == TH { 1.0 } else { 0.0 };
            for r in 0..n_q {
                so.k[(r, j)] -= t * h[r] * slope_part;
            }
        }
        so.k[(Z, TH)] -= t;
        for i in 0..n {
            so.k[(TH, lay.eta(i))] += t * p.shape[i];
        }
        add_scaled(&mut so.k_delta, -(gimbal * t), &h);
        if let Some(mm) = eng.moving_mass {
            let (m, l) = (mm.mass, mm.cg_offset);
            let arm = p.arm - l;
            let mut g = Col::zeros(n_q);
            g[Z] = 1.0;
            g[TH] = arm;
            for i in 0..n {
                g[lay.eta(i)] = p.shape[i] + l * p.slope[i];
            }
            add_outer(&mut so.m, m, &g, &g);
            add_scaled(&mut so.e, -m * l, &g);
            // θ row: −m a (A₀ θ + B), B = gᵀη − l δ.
            let mut b_row = g.clone();
            b_row[Z] = 0.0;
            for j in 0..n_q {
                so.k[(TH, j)] -= m * a * b_row[j];
            }
            so.k_delta[TH] += m * a * l;
            // η_i rows: m a (−l φ′_i (δ − φ′ᵀη) − (φ_i + l φ′_i) θ).
            for i in 0..n {
                let ii = lay.eta(i);
                so.k_delta[ii] -= m * a * l * p.slope[i];
                so.k[(ii, TH)] -= m * a * (p.shape[i] + l * p.slope[i]);
                for j in 0..n {
                    so.k[(ii, lay.eta(j))] += m * a * l * p.slope[i] * p.slope[j];
                }
            }
            let rot = tilt_row(lay, p);
            add_outer(&mut so.m, mm.inertia_about_cg, &rot, &rot);
            add_scaled(&mut so.e, mm.inertia_about_cg, &rot);
        }
    }
    // Drag −D e₁ at the structure CG: lateral component −D θ.
    so.k[(Z, TH)] += cm.flight().drag;
    // Aerodynamics: F = c α h with α = θ − w′ − (ż + d θ̇ + ẇ)/V + w_g/V.
    for ap in cm.aero() {
        let c = ap.normal_force_slope;
        let h = lateral_row(lay, &ap.point);
        let tilt = tilt_row(lay, &ap.point);
        add_outer(&mut so.k, -c, &h, &tilt);
        add_outer(&mut so.c, c / v, &h, &h);
        add_scaled(&mut so.f_wind, c / v, &h);
    }
    so
}

/// Linear functionals of (x, u) that the controller and actuator produce.
pub(crate) struct ActuatorRows {
    /// δ̇ = delta_rate_x · x + delta_rate_u · u.
    delta_rate_x: Col<f64>,
    delta_rate_u: Col<f64>,
    /// δ̈ = accel_x · x + accel_u · u + accel_qdd · q̈.
    pub accel_x: Col<f64>,
    pub accel_u: Col<f64>,
    pub accel_qdd: Col<f64>,
    /// Filter state rows: ẋ_f = filter_x · x (n_f × n_x).
    filter_x: Mat<f64>,
}

pub(crate) fn actuator_rows(cm: &CoupledModel, lay: &Layout) -> ActuatorRows {
    let (n_q, n_x, n_f) = (lay.n_q(), lay.n_x(), lay.n_filter);
    let law = cm.control();
    let tau = law.time_constant;
    // PD: u_pd = p_q · q + p_v · q̇; its rate u̇_pd = p_q · q̇ + p_v · q̈.
    let mut p_q = Col::zeros(n_q);
    let mut p_v = Col::zeros(n_q);
    if law.closed() {
        p_q[Lateral::PITCH] = law.attitude_gain;
        p_v[Lateral::PITCH] = law.rate_gain;
        for i in 0..lay.n_modes {
            p_q[lay.eta(i)] = -law.attitude_gain * cm.attitude_sensor().slope[i];
            p_v[lay.eta(i)] = -law.rate_gain * cm.rate_gyro().slope[i];
        }
    }
    let on_x = |pq: &Col<f64>, pv: &Col<f64>| {
        Col::from_fn(n_x, |i| match i {
            i if i < n_q => pq[i],
            i if i < 2 * n_q => pv[i - n_q],
            _ => 0.0,
        })
    };
    let u_pd = on_x(&p_q, &p_v);
    let u_pd_rate = on_x(&Col::zeros(n_q), &p_q);
    let (mut command_x, mut command_rate_x) = (Col::zeros(n_x), Col::zeros(n_x));
    let mut filter_x = Mat::zeros(n_f, n_x);
    let mut d_f = 1.0;
    match law.filter.as_ref().filter(|_| law.closed()) {
        Some(f) => {
            let ss = f.realization();
            d_f = f.feedthrough();
            for i in 0..n_f {
                let mut row = Col::from_fn(n_x, |k| ss.b()[(i, 0)] * u_pd[k]);
                for j in 0..n_f {
                    row[lay.filter(j)] += ss.a()[(i, j)];
                }
                for k in 0..n_x {
                    filter_x[(i, k)] = row[k];
                }
                command_x[lay.filter(i)] = ss.c()[(0, i)];
                add_scaled(&mut command_rate_x, ss.c()[(0, i)], &row);
            }
            add_scaled(&mut command_x, d_f, &u_pd);
            add_scaled(&mut command_rate_x, d_f, &u_pd_rate);
        }
        None => {
            command_x += &u_pd;
            command_rate_x += &u_pd_rate;
        }
    }
    let command_u = Col::from_fn(2, |i| if i == 1 { 1.0 } else { 0.0 });
    let mut delta_rate_x = divided(&command_x, tau);
    delta_rate_x[lay.delta()] -= 1.0 / tau;
    let delta_rate_u = divided(&command_u, tau);
    ActuatorRows {
        accel_x: divided(&(command_rate_x - &delta_rate_x), tau),
        accel_u: divided(&-&delta_rate_u, tau),
        accel_qdd: Col::from_fn(n_q, |i| d_f * p_v[i] / tau),
        delta_rate_x,
        delta_rate_u,
        filter_x,
    }
}

/// The linear model: states, inputs [`INPUTS`] and outputs as listed in docs/dynamics.md §7.
///
/// States, in order: `drift` (z, m: lateral displacement of the structure CG normal to the reference
/// path), `pitch` (θ, rad), `modal_1…` (η, √kg m), `slosh_<tank>_<mode>` (m), then their rates
/// (`drift_rate`, `pitch_rate`, `modal_rate_<k>`, `slosh_rate_<tank>_<mode>`), `gimbal` (δ, rad) and
/// `filter_<k>`.
///
/// # Errors
/// [`DynamicsError::SingularMass`] when the generalized mass matrix cannot be solved, and
/// [`DynamicsError::Lti`] when an entry of A, B, C or D is not finite (a flight condition at the edge of
/// the allowed ranges, say): a numerical failure, never a panic.
pub fn linear_model(cm: &CoupledModel) -> Result<StateSpace, DynamicsError> {
    linear_model_with(cm, CommandRate::Held)
}

/// How the rate δ̇_cmd of the external `gimbal_command` input enters the actuator's δ̈ = (δ̇_c − δ̇)/τ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CommandRate {
    /// Held at zero: the model of [`linear_model`], whose inputs may step (a step's rate is an impulse
    /// that the time responses leave out).
    #[default]
    Held,
    /// Kept: a moving engine mass reacts to the command's rate (the term −e δ̇_cmd/τ of the mass
    /// equation). With ẋ = A x + B u + B₁ u̇ the states are x̃ = x − B₁ u and the model is
    /// (A, B + A B₁, C, D + C B₁): proper, with feedthrough from the command into the rate outputs
    /// (docs/frequency-domain.md §2). B₁ is non-zero only in the rate rows of the command's column, and
    /// zero without tail-wags-dog; the states carry the names of x.
    Fed,
}

/// [`linear_model`] with the command's rate treated as `command_rate` says.
///
/// # Errors
/// As [`linear_model`].
pub fn linear_model_with(
    cm: &CoupledModel,
    command_rate: CommandRate,
) -> Result<StateSpace, DynamicsError> {
    Ok(linear_system(cm, command_rate)?.0)
}

/// [`linear_model_with`] and the kind of each output row (the states' kinds are
/// [`crate::StateKind::of_model`], the inputs' [`crate::InputKind::ALL`]).
///
/// # Errors
/// As [`linear_model`].
pub fn linear_system(
    cm: &CoupledModel,
    command_rate: CommandRate,
) -> Result<(StateSpace, Vec<OutputKind>), DynamicsError> {
    let lay = Layout::of(cm);
    let (n_q, n_x) = (lay.n_q(), lay.n_x());
    let so = second_order(cm, &lay);
    let act = actuator_rows(cm, &lay);
    // (M + e κᵀ) q̈ = −K q − C q̇ − k_δ δ − e (α_x x + α_u u) + f_w w.
    let mass = MassSolve::factor(&m_tilde(&so, &act));
    let rhs_x = Mat::from_fn(n_q, n_x, |i, j| {
        let own = match j {
            j if j < n_q => -so.k[(i, j)],
            j if j < 2 * n_q => -so.c[(i, j - n_q)],
            j if j == lay.delta() => -so.k_delta[i],
            _ => 0.0,
        };
        own - so.e[i] * act.accel_x[j]
    });
    let rhs_u = Mat::from_fn(n_q, 2, |i, j| {
        let own = if j == 0 { so.f_wind[i] } else { 0.0 };
        own - so.e[i] * act.accel_u[j]
    });
    let qdd_x = mass.solve(&rhs_x)?;
    let qdd_u = mass.solve(&rhs_u)?;
    let mut a = Mat::zeros(n_x, n_x);
    let mut b = Mat::zeros(n_x, 2);
    for i in 0..n_q {
        a[(i, n_q + i)] = 1.0;
        for j in 0..n_x {
            a[(n_q + i, j)] = qdd_x[(i, j)];
        }
        for j in 0..2 {
            b[(n_q + i, j)] = qdd_u[(i, j)];
        }
    }
    for j in 0..n_x {
        a[(lay.delta(), j)] = act.delta_rate_x[j];
        for f in 0..lay.n_filter {
            a[(lay.filter(f), j)] = act.filter_x[(f, j)];
        }
    }
    for j in 0..2 {
        b[(lay.delta(), j)] = act.delta_rate_u[j];
    }
    let (c, mut d, outputs) = output_rows(cm, &lay, &a, &b);
    if command_rate == CommandRate::Fed {
        // B₁: the command's rate enters δ̈ with 1/τ, so q̈ gains M̃⁻¹(−e/τ) δ̇_cmd. No output reads q̈
        // (the angle of attack reads positions' rates only), so y = C x̃ + (D + C B₁) u.
        let tau = cm.control().time_constant;
        let qdd_rate = mass.solve(&Mat::from_fn(n_q, 1, |i, _| -so.e[i] / tau))?;
        let b1 = Mat::from_fn(n_x, 2, |i, j| {
            if j == 1 && (n_q..2 * n_q).contains(&i) {
                qdd_rate[(i - n_q, 0)]
            } else {
                0.0
            }
        });
        b += product(&a, &b1);
        d += product(&c, &b1);
    }
    let system = StateSpace::new(
        a,
        b,
        c,
        d,
        SignalNames {
            states: StateKind::of_model(cm)
                .iter()
                .map(StateKind::name)
                .collect(),
            inputs: INPUTS.iter().map(|s| s.to_string()).collect(),
            outputs: outputs.iter().map(OutputKind::name).collect(),
        },
    )?;
    Ok((system, outputs))
}

/// M̃ = M + e κᵀ, the generalized mass with the moving engine masses' reaction to q̈ (κ = `accel_qdd`).
fn m_tilde(so: &SecondOrder, act: &ActuatorRows) -> Mat<f64> {
    Mat::from_fn(so.m.nrows(), so.m.ncols(), |i, j| {
        so.m[(i, j)] + so.e[i] * act.accel_qdd[j]
    })
}

/// M̃ factored once, for q̈ = M̃⁻¹ (right-hand side).
///
/// nalgebra's LU, not faer's, the one place nalgebra stays in the linear model: faer's partial-pivot LU
/// changes A by round-off (1e-11 absolute on entries that are round-off themselves), and that moves
/// RV-1's poles by up to 7e-8 relative and swaps the booster1/booster2 labels of the symmetric
/// boosters' slosh poles, whose participations tie. The assembly around it is faer's.
struct MassSolve {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl MassSolve {
    fn factor(m_tilde: &Mat<f64>) -> MassSolve {
        let dense =
            nalgebra::DMatrix::from_fn(m_tilde.nrows(), m_tilde.ncols(), |i, j| m_tilde[(i, j)]);
        MassSolve { lu: dense.lu() }
    }

    /// M̃⁻¹ `rhs` (`n_q × m`), or [`DynamicsError::SingularMass`].
    fn solve(&self, rhs: &Mat<f64>) -> Result<Mat<f64>, DynamicsError> {
        let dense = nalgebra::DMatrix::from_fn(rhs.nrows(), rhs.ncols(), |i, j| rhs[(i, j)]);
        let solved = self.lu.solve(&dense).ok_or(DynamicsError::SingularMass {
            n_coordinates: rhs.nrows(),
        })?;
        Ok(Mat::from_fn(solved.nrows(), solved.ncols(), |i, j| {
            solved[(i, j)]
        }))
    }
}

/// Output rows of the table [`Output::table`] (docs/dynamics.md §7): C and D and each row's kind. The
/// total-CG drift adds each mass point's lateral offset.
fn output_rows(
    cm: &CoupledModel,
    lay: &Layout,
    a: &Mat<f64>,
    b: &Mat<f64>,
) -> (Mat<f64>, Mat<f64>, Vec<OutputKind>) {
    let table = Output::table(cm);
    let drift = drift_row(cm, lay);
    let rows: Vec<(Col<f64>, [f64; 2])> = table
        .iter()
        .map(|&output| output_row(cm, lay, (a, b), &drift, output))
        .collect();
    let c = Mat::from_fn(rows.len(), lay.n_x(), |i, j| rows[i].0[j]);
    let d = Mat::from_fn(rows.len(), 2, |i, j| rows[i].1[j]);
    (c, d, table.into_iter().map(|o| o.kind(cm)).collect())
}

/// The drift of the total CG as a row over x: z + Σ m_p (A₀ θ + B_p) / m_total.
fn drift_row(cm: &CoupledModel, lay: &Layout) -> Col<f64> {
    let n = lay.n_modes;
    let total = cm.total_mass();
    let mut drift = unit_row(lay, Lateral::DRIFT);
    for (k, sp) in cm.slosh().iter().enumerate() {
        let mut g = modal_row(lay, &sp.point.shape);
        g[Lateral::PITCH] = sp.point.arm;
        g[lay.slosh(k)] = 1.0;
        add_scaled(&mut drift, sp.mass / total, &g);
    }
    for eng in cm.engines() {
        if let Some(mm) = eng.moving_mass {
            let p = &eng.point;
            let mut g = Col::zeros(lay.n_x());
            g[Lateral::PITCH] = p.arm - mm.cg_offset;
            for i in 0..n {
                g[lay.eta(i)] = p.shape[i] + mm.cg_offset * p.slope[i];
            }
            g[lay.delta()] = -mm.cg_offset;
            add_scaled(&mut drift, mm.mass / total, &g);
        }
    }
    drift
}

/// The row over x with a one at `index`.
fn unit_row(lay: &Layout, index: usize) -> Col<f64> {
    let mut r = Col::zeros(lay.n_x());
    r[index] = 1.0;
    r
}

/// The row over x of φᵀη for the modal values φ.
fn modal_row(lay: &Layout, shape: &[f64]) -> Col<f64> {
    let mut r = Col::zeros(lay.n_x());
    for i in 0..lay.n_modes {
        r[lay.eta(i)] = shape[i];
    }
    r
}

/// One output's row of C and of D, from the system's (A, B) and the total-CG drift row.
fn output_row(
    cm: &CoupledModel,
    lay: &Layout,
    (a, b): (&Mat<f64>, &Mat<f64>),
    drift: &Col<f64>,
    output: Output,
) -> (Col<f64>, [f64; 2]) {
    let row = match output {
        Output::Vertex { body } => modal_row(lay, &cm.noses()[body].shape),
        Output::Slosh { index } => unit_row(lay, lay.slosh(index)),
        Output::Connection { index } => modal_row(lay, &cm.connections()[index].relative_shape),
        Output::Pitch => unit_row(lay, lay.pitch()),
        Output::PitchRate => unit_row(lay, lay.rate(lay.pitch())),
        // The sensors see the local elastic slope (docs/dynamics.md §6): θ_s = θ − w′(x_att),
        // θ̇_s = θ̇ − ẇ′(x_gyro).
        Output::AttitudeSensor => {
            let mut r = unit_row(lay, lay.pitch());
            for i in 0..lay.n_modes {
                r[lay.eta(i)] = -cm.attitude_sensor().slope[i];
            }
            r
        }
        Output::RateGyro => {
            let mut r = unit_row(lay, lay.rate(lay.pitch()));
            for i in 0..lay.n_modes {
                r[lay.rate(lay.eta(i))] = -cm.rate_gyro().slope[i];
            }
            r
        }
        // α = θ − ḋrift/V + w/V, with ḋrift = drift · (A x + B u).
        Output::AngleOfAttack => {
            let v = cm.flight().velocity;
            let alpha_d = divided(&transposed_product(b, drift), -v);
            let drift_rate = divided(&transposed_product(a, drift), v);
            return (
                unit_row(lay, lay.pitch()) - drift_rate,
                [alpha_d[0] + 1.0 / v, alpha_d[1]],
            );
        }
        Output::Gimbal => unit_row(lay, lay.delta()),
        Output::Drift => drift.clone(),
        Output::Modal { index } => unit_row(lay, lay.eta(index)),
    };
    (row, [0.0; 2])
}

/// The state-derivative column of a unit lateral force (N, along the body's lateral axis) at `p`: the
/// generalized force is the point's lateral row h (z, d θ, φ), so the column is M̃⁻¹ h in the q̈ rows and
/// zero elsewhere; no output reads it directly (the angle of attack reads the drift's rate only).
///
/// # Errors
/// [`DynamicsError::SingularMass`] as [`linear_model`].
pub(crate) fn point_force_column(
    cm: &CoupledModel,
    p: &ModalPoint,
) -> Result<Col<f64>, DynamicsError> {
    let lay = Layout::of(cm);
    let so = second_order(cm, &lay);
    let act = actuator_rows(cm, &lay);
    let h = lateral_row(&lay, p);
    let n_q = lay.n_q();
    let qdd = MassSolve::factor(&m_tilde(&so, &act)).solve(&Mat::from_fn(n_q, 1, |i, _| h[i]))?;
    Ok(Col::from_fn(lay.n_x(), |i| {
        if (n_q..2 * n_q).contains(&i) {
            qdd[(i - n_q, 0)]
        } else {
            0.0
        }
    }))
}
