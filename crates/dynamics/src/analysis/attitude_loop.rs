//! The attitude loop broken at the actuator input: the plant P (gimbal command → attitude sensor and rate
//! gyro, the loop open), the controller −K and the loop L = −K P (docs/frequency-domain.md §2).

use super::participation::{characterize_poles, CharacterizedPole};
use crate::control::ControlLaw;
use crate::error::DynamicsError;
use crate::linear::{linear_model, linear_system, CommandRate};
use crate::model::CoupledModel;
use crate::signals::{InputKind, OutputKind, StateKind};
use clusterflex_lti::{series, SignalNames, StateSpace};
use clusterflex_model::ControlKind;
use faer::Mat;

/// Name of the attitude-sensor output of [`AttitudeLoop::plant`] (rad).
pub const ATTITUDE_SENSOR: &str = "attitude_sensor";
/// Name of the rate-gyro output of [`AttitudeLoop::plant`] (rad/s).
pub const RATE_GYRO: &str = "rate_gyro";
/// Name of the loop's break point: the actuator input δ_c (rad).
pub const GIMBAL_COMMAND: &str = "gimbal_command";

/// The attitude loop broken at the actuator input.
#[derive(Debug, Clone)]
pub struct AttitudeLoop {
    /// P: `gimbal_command` δ_c (rad) → `attitude_sensor` θ − Σ φ′ᵢ(x_s) ηᵢ (rad) and `rate_gyro`
    /// θ̇ − Σ φ′ᵢ(x_g) η̇ᵢ (rad/s), the vehicle with the loop open (φ′ = dφ/dX, X positive aft), with
    /// the engine-inertia reaction to the command rate ([`CommandRate::Fed`], docs/frequency-domain.md
    /// §2). States that neither move the outputs nor are moved (the drift) are left out.
    pub plant: StateSpace,
    /// −K: `attitude_sensor`, `rate_gyro` → `gimbal_command`, K = F(s)·[K_p, K_d] (F the bending filter,
    /// 1 without), negated so that the lti negative-feedback convention gives the vehicle's δ_c = K y.
    pub controller: StateSpace,
    /// L = −K P (`gimbal_command` → `gimbal_command`): the closed loop's characteristic equation is 1 + L = 0.
    pub open_loop: StateSpace,
    /// The kinds of `open_loop`'s states: the plant's, then the controller's filter states.
    pub states: Vec<StateKind>,
}

/// The same coupled model with the attitude loop open (`gimbal_command` then drives the actuator alone).
pub fn open_loop_model(cm: &CoupledModel) -> CoupledModel {
    cm.with_control(ControlLaw {
        kind: ControlKind::Off,
        ..cm.control().clone()
    })
}

/// Characterized poles of `cm` with the loop open, and closed when `cm` has PD control.
///
/// # Errors
/// As [`linear_model`] and [`characterize_poles`].
pub fn poles_of(
    cm: &CoupledModel,
) -> Result<(Vec<CharacterizedPole>, Option<Vec<CharacterizedPole>>), DynamicsError> {
    let open_model = open_loop_model(cm);
    let open = characterize_poles(
        &linear_model(&open_model)?,
        &StateKind::of_model(&open_model),
        cm,
    )?;
    let closed = if cm.control().closed() {
        Some(characterize_poles(
            &linear_model(cm)?,
            &StateKind::of_model(cm),
            cm,
        )?)
    } else {
        None
    };
    Ok((open, closed))
}

/// The plant of the loop (see [`AttitudeLoop::plant`]): the open-loop model with the command's rate
/// fed, from its `gimbal_command` input to its sensor outputs, and the kinds of its states.
fn loop_plant(cm: &CoupledModel) -> Result<(StateSpace, Vec<StateKind>), DynamicsError> {
    let open = open_loop_model(cm);
    let (full, output_kinds) = linear_system(&open, CommandRate::Fed)?;
    let state_kinds = StateKind::of_model(&open);
    let n = full.n_states();
    let command = InputKind::GimbalCommand.index();
    let row_of = |kind: OutputKind| output_kinds.iter().position(|k| *k == kind);
    // The linear model outputs both sensors (docs/dynamics.md §7).
    let outputs = [OutputKind::AttitudeSensor, OutputKind::RateGyro]
        .map(|kind| row_of(kind).expect("the linear model outputs both sensors"));
    // Keep the states that move or are moved by something: a state with an all-zero column of A and C
    // (the drift: no force depends on z) cannot reach the outputs, so dropping it leaves P unchanged.
    let keep: Vec<usize> = (0..n)
        .filter(|&j| {
            (0..n).any(|i| full.a()[(i, j)] != 0.0)
                || outputs.iter().any(|&o| full.c()[(o, j)] != 0.0)
        })
        .collect();
    let m = keep.len();
    let plant = StateSpace::new(
        Mat::from_fn(m, m, |i, j| full.a()[(keep[i], keep[j])]),
        Mat::from_fn(m, 1, |i, _| full.b()[(keep[i], command)]),
        Mat::from_fn(2, m, |i, j| full.c()[(outputs[i], keep[j])]),
        Mat::from_fn(2, 1, |i, _| full.d()[(outputs[i], command)]),
        SignalNames {
            states: keep
                .iter()
                .map(|&j| full.state_names()[j].clone())
                .collect(),
            inputs: vec![GIMBAL_COMMAND.to_string()],
            outputs: vec![ATTITUDE_SENSOR.to_string(), RATE_GYRO.to_string()],
        },
    )?;
    Ok((
        plant,
        keep.iter().map(|&j| state_kinds[j].clone()).collect(),
    ))
}

/// −F(s)·[K_p, K_d] as a state space (see [`AttitudeLoop::controller`]).
fn loop_controller(law: &ControlLaw) -> Result<StateSpace, DynamicsError> {
    let gains = [law.attitude_gain, law.rate_gain];
    let (a, b, c, d) = match &law.filter {
        Some(f) => {
            let (ss, n) = (f.realization(), f.n_states());
            (
                ss.a().clone(),
                Mat::from_fn(n, 2, |i, j| ss.b()[(i, 0)] * gains[j]),
                Mat::from_fn(1, n, |_, j| -ss.c()[(0, j)]),
                Mat::from_fn(1, 2, |_, j| -f.feedthrough() * gains[j]),
            )
        }
        None => (
            Mat::zeros(0, 0),
            Mat::zeros(0, 2),
            Mat::zeros(1, 0),
            Mat::from_fn(1, 2, |_, j| -gains[j]),
        ),
    };
    let n = a.nrows();
    let controller = StateSpace::new(
        a,
        b,
        c,
        d,
        SignalNames {
            states: (1..=n)
                .map(|order| StateKind::Filter { order }.name())
                .collect(),
            inputs: vec![ATTITUDE_SENSOR.to_string(), RATE_GYRO.to_string()],
            outputs: vec![GIMBAL_COMMAND.to_string()],
        },
    )?;
    Ok(controller)
}

/// The loop of `cm`.
///
/// # Errors
/// [`DynamicsError::NoAttitudeLoop`] when `cm` has no PD control or no gimballed engine with thrust;
/// else as [`linear_model`].
pub fn attitude_loop(cm: &CoupledModel) -> Result<AttitudeLoop, DynamicsError> {
    if !cm.control().closed() {
        return Err(DynamicsError::NoAttitudeLoop {
            reason: "attitude control is off (the loop needs PD control)",
        });
    }
    if !cm.engines().iter().any(|e| e.gimbaled && e.thrust > 0.0) {
        return Err(DynamicsError::NoAttitudeLoop {
            reason: "no gimballed engine has thrust",
        });
    }
    let (plant, mut states) = loop_plant(cm)?;
    let controller = loop_controller(cm.control())?;
    let open_loop = series(&plant, &controller)?;
    // lti's series: the first system's states, then the second's.
    states.extend((1..=controller.n_states()).map(|order| StateKind::Filter { order }));
    Ok(AttitudeLoop {
        plant,
        controller,
        open_loop,
        states,
    })
}
