//! Load items of the linear model (docs/dynamics.md §5, first order about the trimmed flight), and the
//! load rows over the state and inputs (the load transformation matrix).
//!
//! In body axes the lateral acceleration of a point whose n-displacement is g·q is g·q̈ − a θ (the
//! body axis is turned by θ from the path); the axial one is a. Forces along e₁ keep their trim value
//! (the axial perturbation is dropped, as in the model), their moment arms B the first-order offsets.

use super::{Buckets, Item, LoadModel, LoadSeries, MassMotion, PointRows, SampleLoads};
use crate::linear::{actuator_rows, Layout};
use crate::model::CoupledModel;
use clusterflex_lti::StateSpace;
use clusterflex_structure::dot;
use nalgebra::{DMatrix, DVector};

/// One sample of the linear model: coordinates, rates, accelerations, gimbal and its acceleration,
/// wind (m/s), the force impulse's lateral force (N, 0 without one), and the modal coordinates η, their
/// rates and accelerations.
struct Motion<'a> {
    lay: Layout,
    q: &'a [f64],
    rate: &'a [f64],
    accel: &'a [f64],
    delta: f64,
    delta_accel: f64,
    wind: f64,
    force: f64,
    eta: &'a [f64],
    eta_rate: &'a [f64],
    eta_accel: &'a [f64],
}

impl Motion<'_> {
    /// z̈ + d θ̈ − a θ: the body-axis lateral acceleration of the rigid motion at arm d.
    fn rigid_lateral(&self, arm: f64, a: f64) -> f64 {
        self.accel[0] + arm * self.accel[1] - a * self.q[1]
    }
    /// (w, w′, ẅ, ẅ′) of a structure point.
    fn at(&self, p: &PointRows) -> [f64; 4] {
        [
            dot(&p.w, self.eta),
            dot(&p.slope, self.eta),
            dot(&p.w, self.eta_accel),
            dot(&p.slope, self.eta_accel),
        ]
    }
}

/// The items of every body (connections excluded), summed into buckets; `force_at` is the force
/// impulse's point, if the scenario has one.
fn items(cm: &CoupledModel, lm: &LoadModel, m: &Motion, force_at: Option<&PointRows>) -> Buckets {
    let a = cm.flight().axial_acceleration;
    let theta_accel = m.accel[1];
    let mut buckets = Buckets::new(lm);
    // The structure's masses: −m a along e₁, −m (z̈ + d θ̈ − a θ + ẅ) along e₂, at (d, w).
    lm.moments.add_to(
        &mut buckets,
        &MassMotion {
            specific: [-a, -m.rigid_lateral(0.0, a)],
            rate: 0.0,
            rate_accel: theta_accel,
            eta: [m.eta, m.eta_rate, m.eta_accel],
            products: false,
        },
    );
    for (k, (sp, p)) in cm.slosh().iter().zip(&lm.slosh).enumerate() {
        let is = m.lay.slosh(k);
        let [w, _, w_accel, _] = m.at(p);
        let lateral = m.rigid_lateral(p.arm, a) + w_accel + m.accel[is];
        buckets.add(
            p.bucket,
            &Item {
                f1: -sp.mass * a,
                f2: -sp.mass * lateral,
                a: p.arm,
                b: w + m.q[is],
                c: 0.0,
            },
        );
    }
    for (eng, p) in cm.engines().iter().zip(&lm.engines) {
        let [w, slope, w_accel, slope_accel] = m.at(p);
        let delta = if eng.gimbaled { m.delta } else { 0.0 };
        buckets.add(
            p.bucket,
            &Item {
                f1: eng.thrust,
                f2: eng.thrust * (delta - slope),
                a: p.arm,
                b: w,
                c: 0.0,
            },
        );
        if let Some(mm) = eng.moving_mass {
            let l = mm.cg_offset;
            let lateral =
                m.rigid_lateral(p.arm - l, a) + w_accel + l * slope_accel - l * m.delta_accel;
            buckets.add(
                p.bucket,
                &Item {
                    f1: -mm.mass * a,
                    f2: -mm.mass * lateral,
                    a: p.arm - l,
                    b: w + l * slope - l * m.delta,
                    c: -mm.inertia_about_cg * (theta_accel + m.delta_accel - slope_accel),
                },
            );
        }
    }
    lm.aero_moments
        .add_to(&mut buckets, cm.flight().velocity, m);
    // The force impulse: a lateral force F along the body normal, first order in itself.
    if let Some(p) = force_at {
        buckets.add_at(p, [0.0, m.force], dot(&p.w, m.eta), 0.0);
    }
    buckets.add_drag(lm, cm.flight().drag);
    buckets
}

/// The aerodynamic points' normal forces N_α α, α = θ − φ′·η − (ż + d θ̇ + φ·η̇)/V + w_g/V (the local
/// angle of attack, docs/dynamics.md §5), along e₂ at (d, w), summed per bucket (docs/loads.md §8):
/// with N_α, d, φ, φ′ each point's normal-force slope (N/rad), arm and rows, per bucket n₀ = Σ N_α,
/// n₁ = Σ N_α d, n₂ = Σ N_α d², and over the modes Σ N_α φ′, Σ N_α d φ′, Σ N_α φ, Σ N_α d φ. (F₁ = 0,
/// so the offset w does not enter the moment.)
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct AeroMoments {
    n_modes: usize,
    /// Per bucket: n₀, n₁, n₂.
    sums: [Vec<f64>; 3],
    /// Per bucket, n_modes each: Σ N_α φ′, Σ N_α d φ′, Σ N_α φ, Σ N_α d φ.
    rows: [Vec<f64>; 4],
}

impl AeroMoments {
    /// The moments of the aerodynamic points of `cm` (rows `points`) over `n_buckets` buckets.
    pub fn of(cm: &CoupledModel, points: &[PointRows], n_buckets: usize) -> AeroMoments {
        let n = cm.n_modes();
        let mut m = AeroMoments {
            n_modes: n,
            sums: std::array::from_fn(|_| vec![0.0; n_buckets]),
            rows: std::array::from_fn(|_| vec![0.0; n_buckets * n]),
        };
        for (ap, p) in cm.aero().iter().zip(points) {
            let (b, c, d) = (p.bucket, ap.normal_force_slope, p.arm);
            m.sums[0][b] += c;
            m.sums[1][b] += c * d;
            m.sums[2][b] += c * d * d;
            for (k, row) in [&p.slope, &p.slope, &p.w, &p.w].into_iter().enumerate() {
                let weight = if k % 2 == 0 { c } else { c * d };
                m.rows[k][b * n..(b + 1) * n]
                    .iter_mut()
                    .zip(row)
                    .for_each(|(r, &x)| *r += weight * x);
            }
        }
        m
    }

    /// Adds every bucket's normal force at motion `m` and flight speed `speed` (m/s).
    fn add_to(&self, buckets: &mut Buckets, speed: f64, m: &Motion) {
        let n = self.n_modes;
        // The parts of the angle of attack common to every point, and the one per unit arm.
        let angle = m.q[1] - m.rate[0] / speed + m.wind / speed;
        let per_arm = -m.rate[1] / speed;
        let [n0, n1, n2] = &self.sums;
        for (b, totals) in buckets.0.iter_mut().enumerate().take(n0.len()) {
            let block = b * n..(b + 1) * n;
            let [slope, arm_slope, shape, arm_shape] =
                self.rows.each_ref().map(|r| &r[block.clone()]);
            totals.f2 += angle * n0[b] + per_arm * n1[b]
                - dot(slope, m.eta)
                - dot(shape, m.eta_rate) / speed;
            totals.moment += angle * n1[b] + per_arm * n2[b]
                - dot(arm_slope, m.eta)
                - dot(arm_shape, m.eta_rate) / speed;
        }
    }
}

/// Loads as linear functions of the state x and inputs u: rows over (x, u) of, in order, the shear
/// and moment at every station and every connection's lateral force, moment and k Δ + c Δ̇; and the
/// constant axial loads of the trimmed flight.
#[derive(Debug, Clone)]
pub(crate) struct LinearLoadRows {
    /// n_rows × n_x and n_rows × n_u (the inputs of the model the rows were built from: wind and
    /// command, and the force impulse's force when the scenario has one).
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// Axial load at every station and axial connection force, N (constant in the linear model).
    pub trim: SampleLoads,
}

impl LinearLoadRows {
    /// The series of a run from the histories of the rows (`rows`, one per row of `c`) and of the
    /// modal coordinates (`eta[k]`: η at sample k).
    pub fn series(
        &self,
        lm: &LoadModel,
        mut rows: Vec<Vec<f64>>,
        eta: impl Fn(usize, usize) -> f64,
    ) -> LoadSeries {
        let n_samples = rows.first().map_or(0, |r| r.len());
        let (n_s, n_l) = (lm.stations.len(), lm.links.len());
        let mut take = |n: usize| rows.drain(..n).collect::<Vec<_>>();
        let (shear, moment) = (take(n_s), take(n_s));
        let (link_lateral, link_moment, link_lateral_modal) = (take(n_l), take(n_l), take(n_l));
        let constant = |values: &[f64]| values.iter().map(|&v| vec![v; n_samples]).collect();
        let (shear_modal, moment_modal) = lm.modal_series(n_samples, eta);
        LoadSeries {
            axial: constant(&self.trim.axial),
            shear,
            moment,
            shear_modal,
            moment_modal,
            link_lateral,
            link_moment,
            link_axial: constant(&self.trim.link_axial),
            link_lateral_modal,
        }
    }
}

fn flat(s: &SampleLoads) -> Vec<f64> {
    [
        &s.shear,
        &s.moment,
        &s.link_lateral,
        &s.link_moment,
        &s.link_lateral_modal,
    ]
    .into_iter()
    .flatten()
    .copied()
    .collect()
}

/// The load rows of the linear model `sys` of `cm`: the loads are linear and homogeneous in (x, u)
/// (their trim values are zero), so each column is the loads of a unit state or input, with q̈ from
/// the model's rows and δ̈ from the actuator law. `sys` has the inputs (wind, command), or (wind,
/// command, force) with `force_at` the force impulse's point.
pub(crate) fn linear_loads(
    cm: &CoupledModel,
    lm: &LoadModel,
    sys: &StateSpace,
    force_at: Option<&PointRows>,
) -> LinearLoadRows {
    let lay = Layout::of(cm);
    let (n_q, n_x, n) = (lay.n_q(), lay.n_x(), lay.n_modes);
    let n_u = sys.n_inputs();
    let act = actuator_rows(cm, &lay);
    let loads_of = |x: &DVector<f64>, u: &DVector<f64>| {
        let accel: Vec<f64> = (0..n_q)
            .map(|i| {
                (0..n_x).map(|j| sys.a()[(n_q + i, j)] * x[j]).sum::<f64>()
                    + (0..n_u).map(|j| sys.b()[(n_q + i, j)] * u[j]).sum::<f64>()
            })
            .collect();
        // x and u are unit or zero vectors here, so these sums are exact in any order.
        let delta_accel = (0..n_x).fold(0.0, |sum, j| sum + act.accel_x[j] * x[j])
            + (0..2).fold(0.0, |sum, j| sum + act.accel_u[j] * u[j])
            + act
                .accel_qdd
                .iter()
                .zip(&accel)
                .map(|(a, b)| a * b)
                .sum::<f64>();
        let (q, rate) = (&x.as_slice()[..n_q], &x.as_slice()[n_q..2 * n_q]);
        let motion = Motion {
            lay,
            q,
            rate,
            accel: &accel,
            delta: x[lay.delta()],
            delta_accel,
            wind: u[0],
            force: if n_u > 2 { u[2] } else { 0.0 },
            eta: &q[2..2 + n],
            eta_rate: &rate[2..2 + n],
            eta_accel: &accel[2..2 + n],
        };
        let mut out = SampleLoads::new(lm);
        lm.finish(
            &mut items(cm, lm, &motion, force_at),
            motion.eta,
            motion.eta_rate,
            &mut out,
        );
        out
    };
    let trim = loads_of(&DVector::zeros(n_x), &DVector::zeros(n_u));
    let unit = |n: usize, j: usize| DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 });
    let columns_x: Vec<Vec<f64>> = (0..n_x)
        .map(|j| flat(&loads_of(&unit(n_x, j), &DVector::zeros(n_u))))
        .collect();
    let columns_u: Vec<Vec<f64>> = (0..n_u)
        .map(|j| flat(&loads_of(&DVector::zeros(n_x), &unit(n_u, j))))
        .collect();
    let n_rows = columns_u[0].len();
    let c = DMatrix::from_fn(n_rows, n_x, |i, j| columns_x[j][i]);
    let d = DMatrix::from_fn(n_rows, n_u, |i, j| columns_u[j][i]);
    LinearLoadRows { c, d, trim }
}
