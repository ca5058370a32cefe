//! Structural excitations of a scenario beside the gust: a force impulse at a body station, and the
//! excitations the study runs its comparisons under.

use crate::GimbalPulse;

/// A rectangular lateral force at a body station: `amplitude` from `start` for `duration`, along the
/// body's +y axis (normal to the undeformed axis, turning with the vehicle's pitch), applied at the
/// deformed station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceImpulse {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body station, m from the body's nose.
    pub station: f64,
    /// Lateral force, N.
    pub amplitude: f64,
    /// Start, s.
    pub start: f64,
    /// Duration, s.
    pub duration: f64,
}

impl ForceImpulse {
    /// When the force ends, s.
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }

    /// The force at time `t`, N (right-continuous edges, as the gimbal pulse).
    pub fn force(&self, t: f64) -> f64 {
        if t >= self.start && t < self.end() {
            self.amplitude
        } else {
            0.0
        }
    }

    /// The impulse it imparts, N s.
    pub fn impulse(&self) -> f64 {
        self.amplitude * self.duration
    }
}

/// The structural excitations the study runs every comparison under, each alone (no gust), beside the
/// file's scenario. `simulate` ignores them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StudyExcitations {
    /// A gimbal command pulse.
    pub gimbal_pulse: Option<GimbalPulse>,
    /// A force impulse at a station.
    pub force_impulse: Option<ForceImpulse>,
}
