//! Analysis of the linear model in the frequency domain: pole participation ([`characterize_poles`]),
//! the attitude loop broken at the actuator input ([`attitude_loop`]) and its margins ([`margins_of`]).
//! Equations, signs and criteria: `docs/frequency-domain.md`. The facade renders these values; it
//! computes nothing of them.

mod attitude_loop;
mod margins;
mod participation;

pub use attitude_loop::{
    attitude_loop, open_loop_model, poles_of, AttitudeLoop, ATTITUDE_SENSOR, GIMBAL_COMMAND,
    RATE_GYRO,
};
pub use margins::{
    margins_of, margins_with_closed_poles, AttitudeMargins, LoopCriteria, LoopCriterion, ModePeak,
    RigidMargins, Stabilization, MAX_BAND_FRACTION, MODE_BAND,
};
pub use participation::{characterize_poles, CharacterizedPole, PoleCharacter, COUPLED_SHARE};
