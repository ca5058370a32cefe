//! Load items of the linear model (docs/dynamics.md §5, first order about the trimmed flight), and the
//! load rows over the state and inputs (the load transformation matrix).
//!
//! In body axes the lateral acceleration of a point whose n-displacement is g·q is g·q̈ − a θ (the
//! body axis is turned by θ from the path); the axial one is a. Forces along e₁ keep their trim value
//! (the axial perturbation is dropped, as in the model), their moment arms B the first-order offsets.

use super::{Item, LoadModel, SampleLoads};
use crate::linear::{actuator_rows, Layout};
use crate::model::CoupledModel;
use crate::nonlinear::dot;
use clusterflex_lti::StateSpace;
use nalgebra::{DMatrix, DVector};

/// One sample of the linear model: coordinates, rates, accelerations, gimbal and its acceleration,
/// wind (m/s).
struct Motion<'a> {
    lay: Layout,
    q: &'a [f64],
    rate: &'a [f64],
    accel: &'a [f64],
    delta: f64,
    delta_accel: f64,
    wind: f64,
}

impl Motion<'_> {
    fn eta<'b>(&self, v: &'b [f64]) -> &'b [f64] {
        &v[2..2 + self.lay.n_modes]
    }
    /// z̈ + d θ̈ − a θ: the body-axis lateral acceleration of the rigid motion at arm d.
    fn rigid_lateral(&self, arm: f64, a: f64) -> f64 {
        self.accel[0] + arm * self.accel[1] - a * self.q[1]
    }
}

/// The items of every body (connections excluded).
fn items(cm: &CoupledModel, lm: &LoadModel, m: &Motion) -> Vec<Vec<Item>> {
    let a = cm.flight.axial_acceleration;
    let (eta, eta_accel) = (m.eta(m.q), m.eta(m.accel));
    let theta_accel = m.accel[1];
    let mut items: Vec<Vec<Item>> = vec![Vec::new(); lm.masses.len()];
    for (b, masses) in lm.masses.iter().enumerate() {
        for p in masses {
            let w = dot(&p.shape, eta);
            let lateral = m.rigid_lateral(p.arm, a) + dot(&p.shape, eta_accel);
            items[b].push(Item {
                station: p.station,
                f1: -p.mass * a,
                f2: -p.mass * lateral,
                a: p.arm,
                b: w,
                c: -p.inertia * (theta_accel - dot(&p.slope, eta_accel)),
            });
        }
    }
    for (k, sp) in cm.slosh.iter().enumerate() {
        let p = &sp.point;
        let is = m.lay.slosh(k);
        let lateral = m.rigid_lateral(p.arm, a) + dot(&p.shape, eta_accel) + m.accel[is];
        items[p.body].push(Item {
            station: lm.body_station(p.body, p.core_x),
            f1: -sp.mass * a,
            f2: -sp.mass * lateral,
            a: p.arm,
            b: dot(&p.shape, eta) + m.q[is],
            c: 0.0,
        });
    }
    for eng in &cm.engines {
        let p = &eng.point;
        let station = lm.body_station(p.body, p.core_x);
        let (w, slope) = (dot(&p.shape, eta), dot(&p.slope, eta));
        let delta = if eng.gimbaled { m.delta } else { 0.0 };
        items[p.body].push(Item {
            station,
            f1: eng.thrust,
            f2: eng.thrust * (delta - slope),
            a: p.arm,
            b: w,
            c: 0.0,
        });
        if let Some(mm) = eng.moving_mass {
            let l = mm.cg_offset;
            let slope_accel = dot(&p.slope, eta_accel);
            let lateral =
                m.rigid_lateral(p.arm - l, a) + dot(&p.shape, eta_accel) + l * slope_accel
                    - l * m.delta_accel;
            items[p.body].push(Item {
                station,
                f1: -mm.mass * a,
                f2: -mm.mass * lateral,
                a: p.arm - l,
                b: w + l * slope - l * m.delta,
                c: -mm.inertia_about_cg * (theta_accel + m.delta_accel - slope_accel),
            });
        }
    }
    let v = cm.flight.velocity;
    let eta_rate = m.eta(m.rate);
    for ap in &cm.aero {
        let p = &ap.point;
        let w_rate = dot(&p.shape, eta_rate);
        let alpha =
            m.q[1] - dot(&p.slope, eta) - (m.rate[0] + p.arm * m.rate[1] + w_rate) / v + m.wind / v;
        items[p.body].push(Item {
            station: lm.body_station(p.body, p.core_x),
            f1: 0.0,
            f2: ap.normal_force_slope * alpha,
            a: p.arm,
            b: dot(&p.shape, eta),
            c: 0.0,
        });
    }
    items[0].push(Item {
        station: lm.drag_station,
        f1: -cm.flight.drag,
        ..Item::default()
    });
    items
}

/// Loads as linear functions of the state x and inputs u: rows over (x, u) of the shear and moment
/// at every station and of every connection's lateral force, moment and k Δ + c Δ̇ (in that order),
/// and the constant axial loads of the trimmed flight.
#[derive(Debug, Clone)]
pub(crate) struct LinearLoadRows {
    /// n_rows × n_x and n_rows × 2.
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// Axial load at every station and axial connection force, N (constant in the linear model).
    pub trim: SampleLoads,
}

impl LinearLoadRows {
    /// The loads of one sample from the values of the rows.
    pub fn sample(&self, values: &[f64]) -> SampleLoads {
        let (n_s, n_l) = (self.trim.axial.len(), self.trim.link_axial.len());
        let part = |first: usize, n: usize| values[first..first + n].to_vec();
        SampleLoads {
            axial: self.trim.axial.clone(),
            shear: part(0, n_s),
            moment: part(n_s, n_s),
            link_lateral: part(2 * n_s, n_l),
            link_moment: part(2 * n_s + n_l, n_l),
            link_lateral_modal: part(2 * n_s + 2 * n_l, n_l),
            link_axial: self.trim.link_axial.clone(),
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
/// the model's rows and δ̈ from the actuator law.
pub(crate) fn linear_load_rows(
    cm: &CoupledModel,
    lm: &LoadModel,
    sys: &StateSpace,
) -> LinearLoadRows {
    let lay = Layout::of(cm);
    let (n_q, n_x) = (lay.n_q(), lay.n_x());
    let act = actuator_rows(cm, &lay);
    let loads_of = |x: &DVector<f64>, u: &DVector<f64>| {
        let accel: Vec<f64> = (0..n_q)
            .map(|i| {
                (0..n_x).map(|j| sys.a[(n_q + i, j)] * x[j]).sum::<f64>()
                    + (0..2).map(|j| sys.b[(n_q + i, j)] * u[j]).sum::<f64>()
            })
            .collect();
        let delta_accel = act.accel_x.dot(x)
            + act.accel_u.dot(u)
            + act
                .accel_qdd
                .iter()
                .zip(&accel)
                .map(|(a, b)| a * b)
                .sum::<f64>();
        let motion = Motion {
            lay,
            q: &x.as_slice()[..n_q],
            rate: &x.as_slice()[n_q..2 * n_q],
            accel: &accel,
            delta: x[lay.delta()],
            delta_accel,
            wind: u[0],
        };
        let eta = motion.eta(motion.q).to_vec();
        let eta_rate = motion.eta(motion.rate).to_vec();
        lm.finish(items(cm, lm, &motion), &eta, &eta_rate)
    };
    let trim = loads_of(&DVector::zeros(n_x), &DVector::zeros(2));
    let unit = |n: usize, j: usize| DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 });
    let columns_x: Vec<Vec<f64>> = (0..n_x)
        .map(|j| flat(&loads_of(&unit(n_x, j), &DVector::zeros(2))))
        .collect();
    let columns_u: Vec<Vec<f64>> = (0..2)
        .map(|j| flat(&loads_of(&DVector::zeros(n_x), &unit(2, j))))
        .collect();
    let n_rows = columns_u[0].len();
    LinearLoadRows {
        c: DMatrix::from_fn(n_rows, n_x, |i, j| columns_x[j][i]),
        d: DMatrix::from_fn(n_rows, 2, |i, j| columns_u[j][i]),
        trim,
    }
}
