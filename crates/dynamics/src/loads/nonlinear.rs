//! Load items of the nonlinear equations (docs/dynamics.md §4): the exact body-frame accelerations of
//! every mass and the forces the right-hand side applies, at one state and its derivative.

use super::{Buckets, Item, LoadModel, MassMotion, PointRows, SampleLoads};
use crate::model::CoupledModel;
use crate::nonlinear::{actuator, dot, point_bodies, small_sin_cos, Kinematics};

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
    buckets: Buckets,
    pub loads: SampleLoads,
}

impl Scratch {
    pub fn new(lm: &LoadModel) -> Scratch {
        Scratch {
            buckets: Buckets::new(lm),
            loads: SampleLoads::new(lm),
        }
    }
}

/// The loads, into `scratch.loads`, at nonlinear state `y` with derivative `dy` and aerodynamic
/// forces `aero` ((F₁, F₂, w) of every aerodynamic point: the right-hand side's at the same state
/// and inputs, recorded by [`crate::nonlinear::Workspace::recording`]), gimbal command `command`
/// (rad), and the force impulse's point and lateral force (N) if the scenario has one (the force `dy`
/// was evaluated with).
pub(crate) fn sample_loads(
    cm: &CoupledModel,
    lm: &LoadModel,
    (y, dy): (&[f64], &[f64]),
    (aero, force): (&[[f64; 3]], Option<(&PointRows, f64)>),
    command: f64,
    scratch: &mut Scratch,
) {
    let k = Kinematics::new(cm, y);
    let lay = k.lay;
    let n_q = lay.n_q();
    let qdd = &dy[n_q..2 * n_q];
    let (eta, eta_rate, eta_accel) = (k.eta(), k.eta_rate(), &qdd[lay.etas()]);
    let g = cm.flight().gravity;
    let rigid = Rigid {
        accel: [
            qdd[0] * k.e1[0] + qdd[1] * k.e1[1],
            qdd[0] * k.e2[0] + qdd[1] * k.e2[1],
        ],
        rate: k.pitch_rate(),
        rate_accel: qdd[2],
        gravity: [-g * k.e1[1], -g * k.e2[1]],
    };
    let buckets = &mut scratch.buckets;
    buckets.reset();
    lm.moments.add_to(
        buckets,
        &MassMotion {
            specific: [
                rigid.gravity[0] - rigid.accel[0],
                rigid.gravity[1] - rigid.accel[1],
            ],
            rate: rigid.rate,
            rate_accel: rigid.rate_accel,
            eta: [eta, eta_rate, eta_accel],
            products: true,
        },
    );
    // Slosh and moving engine masses: Ä and B̈ from their coordinates' accelerations.
    let act = actuator(cm, &k, command);
    let delta_accel = if act.limited {
        0.0
    } else {
        let gyro = rigid.rate_accel - dot(&cm.rate_gyro().slope, eta_accel);
        (act.command_rate_known + act.command_rate_per_gyro_accel * gyro - act.rate)
            / cm.control().time_constant
    };
    let attached = lm.slosh.iter().chain(
        cm.engines()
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
    for (eng, p) in cm.engines().iter().zip(&lm.engines) {
        let (w, wp) = (dot(&p.w, eta), dot(&p.slope, eta));
        let angle = if eng.gimbaled { delta } else { 0.0 } - wp;
        let (sa, ca) = small_sin_cos(angle);
        buckets.add_at(p, [eng.thrust * ca, eng.thrust * sa], w, 0.0);
    }
    for (&[f1, f2, w], p) in aero.iter().zip(&lm.aero) {
        buckets.add_at(p, [f1, f2], w, 0.0);
    }
    // The force impulse, along e₂ at its deformed point (as the right-hand side applies it).
    if let Some((p, f)) = force {
        buckets.add_at(p, [0.0, f], dot(&p.w, eta), 0.0);
    }
    buckets.add_drag(lm, cm.flight().drag);
    lm.finish(buckets, eta, eta_rate, &mut scratch.loads);
}
