//! Coupled flight dynamics of a clustered launch vehicle in the pitch plane, in hybrid coordinates
//! (Xu et al. 2020, eqs. 1–31): rigid body (CG position, large pitch), elastic free–free modes of the
//! assembled multi-beam, slosh masses, elastic connections, thrust, aerodynamics, gravity, attitude
//! control and actuator.
//!
//! Stages: [`coupled_model`] (vehicle → [`CoupledModel`]), then either [`linear_model`] (the LTI
//! state space of the time slice) and [`simulate_linear`], or [`simulate_nonlinear`]. Both solvers use
//! one set of equations: the linear model is their first-order expansion. No IO: results are typed
//! values ([`TimeResponse`]). Equations, frames, signs and assumptions: `docs/dynamics.md`.
#![deny(missing_docs)]

mod control;
mod error;
mod linear;
mod model;
mod nonlinear;
mod response;

pub use clusterflex_model::{ConnectionKind, ControlKind};
pub use clusterflex_structure::BeamModelKind;
pub use control::{
    default_gains, ControlLaw, Filter, GainSource, RigidBodyGains, DEFAULT_ACTUATOR_TIME_CONSTANT,
    DEFAULT_LOOP_DAMPING_RATIO, DEFAULT_LOOP_FREQUENCY_FACTOR, MIN_LOOP_FREQUENCY,
};
pub use error::DynamicsError;
pub use linear::{linear_model, INPUTS};
pub use model::{
    coupled_model, AeroPoint, ConnectionPoint, CoupledModel, DynamicsOptions, EngineMass,
    EnginePoint, FlightData, ModalPoint, SloshPoint, DEFAULT_N_MODES,
};
pub use response::{
    simulate_linear, simulate_nonlinear, Channel, NonlinearMethod, NonlinearSettings, SolverStats,
    TimeResponse,
};
