//! `[scenario]`'s pulses and force impulses, and `[scenario.study]`.

use super::{limits, AllowedRange, Checker};
use crate::spec::{ForceImpulseSpec, PulseSpec, StudyExcitationsSpec};
use crate::vehicle::Body;
use crate::{ForceImpulse, GimbalPulse, StudyExcitations};

/// A force impulse's amplitude, N: ten times the largest thrust the timeline allows (1e9 N).
const FORCE_IMPULSE_AMPLITUDE: AllowedRange = AllowedRange::symmetric(1.0e10);

/// A gimbal pulse at `path` (`scenario.gimbal_pulse`, …): start in [0, 1e4] s, duration in (0, 1e4] s,
/// amplitude within ±0.5 rad.
pub(super) fn check_pulse(ck: &mut Checker, path: &str, p: &PulseSpec) -> GimbalPulse {
    timing(ck, path, p.start, p.duration);
    ck.range(
        &format!("{path}.amplitude"),
        p.amplitude,
        limits::GIMBAL_PULSE_AMPLITUDE,
        "rad",
    );
    GimbalPulse {
        start: p.start,
        duration: p.duration,
        amplitude: p.amplitude,
    }
}

/// A force impulse at `path`: a body of the vehicle, a station on it, amplitude within ±1e10 N, start
/// and duration as a pulse's. `None` when the body is unknown (the problem is recorded).
pub(super) fn check_force_impulse(
    ck: &mut Checker,
    path: &str,
    f: &ForceImpulseSpec,
    bodies: &[Body],
) -> Option<ForceImpulse> {
    timing(ck, path, f.start, f.duration);
    ck.range(
        &format!("{path}.amplitude"),
        f.amplitude,
        FORCE_IMPULSE_AMPLITUDE,
        "N",
    );
    let Some(body) = bodies.iter().position(|b| b.name == f.body) else {
        let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        ck.fail(
            format!("{path}.body"),
            format!(
                "no body named `{}`; the bodies are {}",
                f.body,
                names.join(", ")
            ),
        );
        return None;
    };
    let b = &bodies[body];
    ck.station(&format!("{path}.station"), f.station, b.length, &b.name);
    Some(ForceImpulse {
        body,
        station: f.station,
        amplitude: f.amplitude,
        start: f.start,
        duration: f.duration,
    })
}

/// `[scenario.study]`.
pub(super) fn check_study(
    ck: &mut Checker,
    s: Option<&StudyExcitationsSpec>,
    bodies: &[Body],
) -> StudyExcitations {
    let Some(s) = s else {
        return StudyExcitations::default();
    };
    StudyExcitations {
        gimbal_pulse: s
            .gimbal_pulse
            .as_ref()
            .map(|p| check_pulse(ck, "scenario.study.gimbal_pulse", p)),
        force_impulse: s
            .force_impulse
            .as_ref()
            .and_then(|f| check_force_impulse(ck, "scenario.study.force_impulse", f, bodies)),
    }
}

fn timing(ck: &mut Checker, path: &str, start: f64, duration: f64) {
    ck.non_negative(&format!("{path}.start"), start, limits::DURATION, "s");
    ck.positive(&format!("{path}.duration"), duration, limits::DURATION, "s");
}
