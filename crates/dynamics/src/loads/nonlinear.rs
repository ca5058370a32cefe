//! Load items of the nonlinear equations (docs/dynamics.md §4): the exact body-frame accelerations of
//! every mass and the forces the right-hand side applies, at one state and its derivative.

use super::{Buckets, Item, LoadModel, SampleLoads};
use crate::model::CoupledModel;
use crate::nonlinear::{
    actuator, air_velocity, angle_of, dot, point_bodies, small_sin_cos, Kinematics,
};
use clusterflex_structure::DofRow;

/// (u, u̇, ü) of every global DOF, into `m`, from (η, η̇, η̈) of the kept modes.
fn dof_motion(cm: &CoupledModel, modal: [&[f64]; 3], m: &mut [[f64; 3]]) {
    m.fill([0.0; 3]);
    for (i, mode) in cm.basis.modes[..cm.n_modes].iter().enumerate() {
        let c = [modal[0][i], modal[1][i], modal[2][i]];
        for (m, &p) in m.iter_mut().zip(&mode.shape) {
            for k in 0..3 {
                m[k] += c[k] * p;
            }
        }
    }
}

/// A row over the global DOFs applied to (u, u̇, ü) at once.
#[inline]
fn row_motion(row: &DofRow, motion: &[[f64; 3]]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for &(d, c) in row {
        let m = &motion[d];
        for k in 0..3 {
            out[k] += c * m[k];
        }
    }
    out
}

/// The rigid motion at one sample: the structure CG's acceleration in body axes (R₁, R₂), pitch rate
/// and acceleration, and gravity per unit mass in body axes.
struct Rigid {
    accel: [f64; 2],
    rate: f64,
    rate_accel: f64,
    gravity: [f64; 2],
}

impl Rigid {
    /// Body-frame force m (g − r̈) on a mass at (A, B) moving with (Ȧ, Ḃ) and (Ä, B̈) relative to the
    /// body axes: r̈ = R + (Ä − 2ϑ̇Ḃ − ϑ̈B − ϑ̇²A) e₁ + (B̈ + 2ϑ̇Ȧ + ϑ̈A − ϑ̇²B) e₂.
    fn force(&self, mass: f64, pos: [f64; 2], vel: [f64; 2], acc: [f64; 2]) -> [f64; 2] {
        let (w, wd) = (self.rate, self.rate_accel);
        let a1 = self.accel[0] + acc[0] - 2.0 * w * vel[1] - wd * pos[1] - w * w * pos[0];
        let a2 = self.accel[1] + acc[1] + 2.0 * w * vel[0] + wd * pos[0] - w * w * pos[1];
        [mass * (self.gravity[0] - a1), mass * (self.gravity[1] - a2)]
    }
}

/// The buffers of [`sample_loads`], reused from sample to sample; `loads` holds the last sample's.
pub(crate) struct Scratch {
    motion: Vec<[f64; 3]>,
    u: Vec<f64>,
    u_rate: Vec<f64>,
    buckets: Buckets,
    pub loads: SampleLoads,
}

impl Scratch {
    pub fn new(cm: &CoupledModel, lm: &LoadModel) -> Scratch {
        Scratch {
            motion: vec![[0.0; 3]; cm.beam.n_dof],
            u: vec![0.0; cm.beam.n_dof],
            u_rate: vec![0.0; cm.beam.n_dof],
            buckets: Buckets::new(lm),
            loads: SampleLoads::new(lm),
        }
    }
}

/// The loads, into `scratch.loads`, at nonlinear state `y` with derivative `dy` (from the
/// right-hand side at the same inputs), gimbal command `command` (rad) and wind `wind` (m/s).
pub(crate) fn sample_loads(
    cm: &CoupledModel,
    lm: &LoadModel,
    y: &[f64],
    dy: &[f64],
    (command, wind): (f64, f64),
    scratch: &mut Scratch,
) {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let (n_q, n) = (lay.n_q(), lay.n_modes);
    let qdd = &dy[n_q..2 * n_q];
    let (eta, eta_rate, eta_accel) = (k.eta(), k.eta_rate(), &qdd[3..3 + n]);
    let g = cm.flight.gravity;
    let rigid = Rigid {
        accel: [
            qdd[0] * k.e1[0] + qdd[1] * k.e1[1],
            qdd[0] * k.e2[0] + qdd[1] * k.e2[1],
        ],
        rate: k.pitch_rate(),
        rate_accel: qdd[2],
        gravity: [-g * k.e1[1], -g * k.e2[1]],
    };
    dof_motion(cm, [eta, eta_rate, eta_accel], &mut scratch.motion);
    let motion = &scratch.motion;
    let buckets = &mut scratch.buckets;
    buckets.reset();
    for item in &lm.masses {
        let p = &item.point;
        let [w, w_rate, w_accel] = row_motion(&p.w, motion);
        let [f1, f2] = rigid.force(item.mass, [p.arm, w], [0.0, w_rate], [0.0, w_accel]);
        let c = if item.inertia == 0.0 {
            0.0
        } else {
            -item.inertia * (rigid.rate_accel - row_motion(&p.slope, motion)[2])
        };
        buckets.add(
            p.bucket,
            &Item {
                f1,
                f2,
                a: p.arm,
                b: w,
                c,
            },
        );
    }
    // Slosh and moving engine masses: Ä and B̈ from their coordinates' accelerations.
    let act = actuator(cm, &k, command);
    let delta_accel = if act.limited {
        0.0
    } else {
        let gyro = rigid.rate_accel - dot(&cm.rate_gyro.slope, eta_accel);
        (act.command_rate_known + act.command_rate_per_gyro_accel * gyro - act.rate)
            / cm.control.time_constant
    };
    let attached = lm.slosh.iter().chain(
        cm.engines
            .iter()
            .zip(&lm.engines)
            .filter(|(e, _)| e.moving_mass.is_some())
            .map(|(_, p)| p),
    );
    for (p, at) in point_bodies(cm, &k, act.rate).zip(attached) {
        let slope_accel = dot(p.slope, eta_accel);
        let own = p
            .own
            .map_or([0.0; 2], |(is, da, db)| [da * qdd[is], db * qdd[is]]);
        let acc = [
            p.accel_velocity[0] + p.grad_a * slope_accel + own[0] + p.grad_delta[0] * delta_accel,
            p.accel_velocity[1]
                + dot(p.shape, eta_accel)
                + p.grad_b * slope_accel
                + own[1]
                + p.grad_delta[1] * delta_accel,
        ];
        let [f1, f2] = rigid.force(p.mass, [p.a, p.b], [p.a_rate, p.b_rate], acc);
        let c = p.rotary.map_or(0.0, |inertia| {
            -inertia * (rigid.rate_accel - slope_accel + delta_accel)
        });
        buckets.add(
            at.bucket,
            &Item {
                f1,
                f2,
                a: p.a,
                b: p.b,
                c,
            },
        );
    }
    let delta = k.gimbal(cm);
    for (eng, p) in cm.engines.iter().zip(&lm.engines) {
        let (w, wp) = (row_motion(&p.w, motion)[0], row_motion(&p.slope, motion)[0]);
        let angle = if eng.gimbaled { delta } else { 0.0 } - wp;
        let (sa, ca) = small_sin_cos(angle);
        buckets.add(
            p.bucket,
            &Item {
                f1: eng.thrust * ca,
                f2: eng.thrust * sa,
                a: p.arm,
                b: w,
                c: 0.0,
            },
        );
    }
    if !cm.aero.is_empty() {
        let air = air_velocity(cm, &k, wind);
        for (ap, p) in cm.aero.iter().zip(&lm.aero) {
            let [w, w_rate, _] = row_motion(&p.w, motion);
            let wp = row_motion(&p.slope, motion)[0];
            let v1 = air[0] - rigid.rate * w;
            let v2 = air[1] + w_rate + rigid.rate * p.arm;
            let normal = ap.normal_force_slope * (angle_of(-v2, v1) - wp);
            let (s, c) = small_sin_cos(wp);
            buckets.add(
                p.bucket,
                &Item {
                    f1: normal * s,
                    f2: normal * c,
                    a: p.arm,
                    b: w,
                    c: 0.0,
                },
            );
        }
    }
    buckets.add_drag(lm, cm.flight.drag);
    for ((u, u_rate), m) in scratch.u.iter_mut().zip(&mut scratch.u_rate).zip(motion) {
        (*u, *u_rate) = (m[0], m[1]);
    }
    lm.finish(buckets, &scratch.u, &scratch.u_rate, &mut scratch.loads);
}
