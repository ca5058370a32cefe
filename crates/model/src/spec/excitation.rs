//! `[scenario]`'s structural excitations beside the gust and the gimbal pulse: a force impulse at a
//! station, and the excitations the study runs its comparisons under.

use super::PulseSpec;
use serde::Deserialize;

/// A rectangular lateral force at a body station (docs/vehicle-format.md, `[scenario]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceImpulseSpec {
    /// Body name.
    pub body: String,
    /// Body station, m from the body's nose.
    pub station: f64,
    /// Lateral force, N, along the body's +y axis (normal to its undeformed axis).
    pub amplitude: f64,
    /// Start, s.
    pub start: f64,
    /// Duration, s.
    pub duration: f64,
}

/// `[scenario.study]`: the structural excitations the study runs every comparison under, each alone,
/// besides the file's scenario; `simulate` ignores them.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyExcitationsSpec {
    /// A rectangular gimbal command pulse.
    #[serde(default)]
    pub gimbal_pulse: Option<PulseSpec>,
    /// A rectangular lateral force at a station.
    #[serde(default)]
    pub force_impulse: Option<ForceImpulseSpec>,
}
