//! Attitude controller (PD on the sensed attitude and rate, optional bending filter) and the gimbal
//! actuator (first-order lag; rate and position limits in the nonlinear model).

use crate::error::DynamicsError;
use clusterflex_lti::StateSpace;
use clusterflex_model::{ControlKind, Vehicle};

/// Default rigid-body closed-loop damping ratio of the attitude loop.
pub const DEFAULT_LOOP_DAMPING_RATIO: f64 = 0.7;
/// Default closed-loop frequency as a multiple of √μ_α (when the vehicle is aerodynamically unstable).
pub const DEFAULT_LOOP_FREQUENCY_FACTOR: f64 = 1.0;
/// Smallest default closed-loop frequency, rad/s (used when μ_α is small or negative).
pub const MIN_LOOP_FREQUENCY: f64 = 1.0;
/// Default actuator time constant, s (a 10 rad/s first-order servo: at 0.05 s the rate gyro of RV-1
/// destabilizes the first bending mode, see docs/dynamics.md §6).
pub const DEFAULT_ACTUATOR_TIME_CONSTANT: f64 = 0.1;

/// Where the gains came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainSource {
    /// Given in the vehicle file.
    Given,
    /// Chosen by [`default_gains`].
    Default,
}

/// A proper SISO filter realized in controllable canonical form: ẋ = A x + B u, y = C x + D u.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    /// The realization: input `pd` (the PD output, rad), output `gimbal_command` (rad); A in 1/s,
    /// n_f × n_f.
    realization: StateSpace,
}

impl Filter {
    /// The filter of the transfer function `numerator(s) / denominator(s)` (coefficients highest power
    /// of s first), realized in controllable canonical form.
    fn of_transfer_function(
        numerator: &[f64],
        denominator: &[f64],
    ) -> Result<Filter, DynamicsError> {
        Ok(Filter {
            realization: StateSpace::from_transfer_function(
                numerator,
                denominator,
                "pd",
                "gimbal_command",
            )?,
        })
    }

    /// The realization: input `pd` (the PD output, rad), output `gimbal_command` (rad); A in 1/s,
    /// n_f × n_f.
    pub fn realization(&self) -> &StateSpace {
        &self.realization
    }

    /// Number of filter states.
    pub fn n_states(&self) -> usize {
        self.realization.n_states()
    }

    /// The feedthrough D.
    pub fn feedthrough(&self) -> f64 {
        self.realization.d()[(0, 0)]
    }
}

/// The attitude control law and actuator of a coupled model.
///
/// Sign convention (the classical one, docs/dynamics.md §8): δ > 0 turns the thrust toward +n, which pitches the nose toward −n.
/// So the stabilizing law is δ_c = F(s) [K_p θ_s + K_d θ̇_s] + δ_cmd with positive gains, θ_s the
/// sensed attitude (rigid pitch minus the local elastic slope at the attitude sensor, relative to the
/// reference attitude) and θ̇_s the rate-gyro signal (with its local slope rate).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlLaw {
    /// PD or open loop (then δ_c = δ_cmd).
    pub kind: ControlKind,
    /// K_p, rad of gimbal per rad of attitude.
    pub attitude_gain: f64,
    /// K_d, rad of gimbal per rad/s of rate (s).
    pub rate_gain: f64,
    /// Given or default gains.
    pub gain_source: GainSource,
    /// Bending filter in series with the PD output.
    pub filter: Option<Filter>,
    /// Actuator time constant τ, s: δ̇ = (δ_c − δ)/τ.
    pub time_constant: f64,
    /// Gimbal rate limit, rad/s (nonlinear model only).
    pub rate_limit: Option<f64>,
    /// Gimbal position limit, rad (nonlinear model only).
    pub position_limit: Option<f64>,
}

impl ControlLaw {
    /// Whether the PD loop is closed.
    pub fn closed(&self) -> bool {
        self.kind == ControlKind::Pd
    }

    /// Filter states (0 without filter or with the loop open).
    pub fn n_filter_states(&self) -> usize {
        if self.closed() {
            self.filter.as_ref().map_or(0, Filter::n_states)
        } else {
            0
        }
    }
}

/// Rigid-body gain figures of a coupled model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyGains {
    /// μ_α = N_α l_α / I, 1/s² (N_α total normal-force slope, l_α centre of pressure forward of the
    /// total CG, I total pitch inertia); > 0 is aerodynamically unstable.
    pub mu_alpha: f64,
    /// μ_c = T_c l_c / I, 1/s² (T_c gimballed thrust, l_c its thrust-weighted arm aft of the total CG).
    pub mu_c: f64,
    /// Chosen closed-loop frequency ω_c, rad/s.
    pub loop_frequency: f64,
    /// Chosen closed-loop damping ratio ζ_c.
    pub loop_damping_ratio: f64,
    /// K_p = (ω_c² + μ_α)/μ_c.
    pub attitude_gain: f64,
    /// K_d = 2 ζ_c ω_c / μ_c, s.
    pub rate_gain: f64,
}

/// The rigid-body figures the default gains are chosen from (see [`rigid_body_gains`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidBodyPlant {
    /// Total pitch inertia I, kg m².
    pub pitch_inertia: f64,
    /// Σ N_α,i (x_cg − x_i): the normal-force slopes' moment arm sum about the total CG, N m/rad.
    pub normal_force_moment: f64,
    /// T_c: the gimballed thrust, N.
    pub gimballed_thrust: f64,
    /// Σ T_i (x_i − x_cg) over the gimballed engines, N m.
    pub gimballed_thrust_moment: f64,
}

/// The default PD gains: the rigid attitude loop θ̈ = μ_α θ − μ_c δ with δ = K_p θ + K_d θ̇ gets the
/// characteristic polynomial s² + μ_c K_d s + (μ_c K_p − μ_α), placed at ω_c = max(√μ_α, 1 rad/s)
/// and ζ_c = 0.7. Drift, pitch damping, actuator lag, slosh and bending are left to the analysis.
pub(crate) fn rigid_body_gains(plant: &RigidBodyPlant) -> Result<RigidBodyGains, DynamicsError> {
    let inertia = plant.pitch_inertia;
    let mu_alpha = plant.normal_force_moment / inertia;
    let (t_c, t_c_arm) = (plant.gimballed_thrust, plant.gimballed_thrust_moment);
    if t_c <= 0.0 {
        return Err(DynamicsError::NoControlAuthority {
            reason: "no gimballed thrust",
        });
    }
    if t_c_arm <= 0.0 {
        return Err(DynamicsError::NoControlAuthority {
            reason: "the gimballed thrust does not act aft of the CG",
        });
    }
    let mu_c = t_c_arm / inertia;
    let loop_frequency =
        (DEFAULT_LOOP_FREQUENCY_FACTOR * mu_alpha.max(0.0).sqrt()).max(MIN_LOOP_FREQUENCY);
    let zeta = DEFAULT_LOOP_DAMPING_RATIO;
    Ok(RigidBodyGains {
        mu_alpha,
        mu_c,
        loop_frequency,
        loop_damping_ratio: zeta,
        attitude_gain: (loop_frequency * loop_frequency + mu_alpha) / mu_c,
        rate_gain: 2.0 * zeta * loop_frequency / mu_c,
    })
}

/// The control law of `vehicle`: the file's gains or the defaults of `plant` ([`rigid_body_gains`]),
/// the file's filter, the actuator. With `kind` off the gains are 0 and there is no filter.
pub(crate) fn control_law(
    vehicle: &Vehicle,
    plant: &RigidBodyPlant,
    kind: ControlKind,
) -> Result<ControlLaw, DynamicsError> {
    let settings = &vehicle.control;
    let actuator = &vehicle.actuator;
    let closed = kind == ControlKind::Pd;
    let (attitude_gain, rate_gain, gain_source) = match (settings.attitude_gain, settings.rate_gain)
    {
        _ if !closed => (0.0, 0.0, GainSource::Default),
        (Some(kp), Some(kd)) => (kp, kd, GainSource::Given),
        (kp, kd) => {
            let gains = rigid_body_gains(plant)?;
            (
                kp.unwrap_or(gains.attitude_gain),
                kd.unwrap_or(gains.rate_gain),
                GainSource::Default,
            )
        }
    };
    let filter = match &settings.filter {
        Some((num, den)) if closed => Some(Filter::of_transfer_function(num, den)?),
        _ => None,
    };
    Ok(ControlLaw {
        kind,
        attitude_gain,
        rate_gain,
        gain_source,
        filter,
        time_constant: actuator
            .time_constant
            .unwrap_or(DEFAULT_ACTUATOR_TIME_CONSTANT),
        rate_limit: actuator.rate_limit,
        position_limit: actuator.position_limit,
    })
}
