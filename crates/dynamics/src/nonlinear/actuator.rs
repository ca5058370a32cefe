//! The attitude sensors, the controller with its bending filter, and the gimbal actuator with its
//! limits, as the nonlinear equations see them (docs/dynamics.md §4, §6).

use super::{dot, row_major, Kinematics};
use crate::model::CoupledModel;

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
    let g = cm.flight().gravity;
    let path_rate = -g * r.path_angle.cos() / r.speed;
    let speed_rate = cm.flight().axial_acceleration - g * r.path_angle.sin();
    Sensed {
        attitude: k.y[k.lay.pitch()] - dot(&cm.attitude_sensor().slope, k.eta()) - r.path_angle,
        rate: k.pitch_rate() - dot(&cm.rate_gyro().slope, k.eta_rate()) - path_rate,
        attitude_rate: k.pitch_rate() - dot(&cm.attitude_sensor().slope, k.eta_rate()) - path_rate,
        path_accel: g * r.path_angle.sin() * path_rate / r.speed
            + g * r.path_angle.cos() * speed_rate / (r.speed * r.speed),
    }
}

/// Controller and actuator at this state; `command_input` is the external gimbal command, rad.
pub(crate) fn actuator(cm: &CoupledModel, k: &Kinematics, command_input: f64) -> ActuatorRate {
    let law = cm.control();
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
                let x = &k.y[lay.filters()];
                let (ss, d) = (f.realization(), f.feedthrough());
                let c = row_major(ss.c());
                filter_rate = row_major(ss.a())
                    .chunks_exact(x.len().max(1))
                    .enumerate()
                    .map(|(i, row)| dot(row, x) + ss.b()[(i, 0)] * u)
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
