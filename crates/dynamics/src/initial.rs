//! The scenario's initial conditions, checked against the model, and the one builder of the initial
//! state of both the linear model and the nonlinear equations.

use crate::error::DynamicsError;
use crate::layout::{Lateral, Planar, RigidCoordinates, StateLayout};
use crate::model::CoupledModel;
use crate::response::out_of_range;
use clusterflex_model::{InitialModal, Scenario};

/// Modal and slosh initial conditions checked against the model.
pub(crate) struct Initial {
    pitch: f64,
    pitch_rate: f64,
    modal: Vec<(usize, f64, f64)>,
    slosh: Vec<(usize, f64, f64)>,
}

fn initial(cm: &CoupledModel, scenario: &Scenario) -> Result<Initial, DynamicsError> {
    let ic = &scenario.initial;
    let modal = ic
        .modal
        .iter()
        .map(
            |&InitialModal {
                 mode,
                 displacement,
                 velocity,
             }| {
                if mode == 0 || mode > cm.n_modes() {
                    Err(DynamicsError::ModeNotKept {
                        mode,
                        n_modes: cm.n_modes(),
                    })
                } else {
                    Ok((mode - 1, displacement, velocity))
                }
            },
        )
        .collect::<Result<_, _>>()?;
    let slosh = ic
        .slosh
        .iter()
        .map(|s| {
            let fail = |reason| DynamicsError::SloshNotModelled {
                tank: s.tank.clone(),
                mode: s.mode,
                reason,
            };
            if !cm.options().slosh {
                return Err(fail("slosh is off"));
            }
            cm.slosh()
                .iter()
                .position(|point| point.tank == s.tank && point.mode == s.mode)
                .map(|k| (k, s.displacement, s.velocity))
                .ok_or_else(|| fail("the model has no such slosh mode"))
        })
        .collect::<Result<_, _>>()?;
    for (name, value) in [
        ("initial.pitch", ic.pitch),
        ("initial.pitch_rate", ic.pitch_rate),
    ] {
        if !value.is_finite() {
            return Err(out_of_range(name, value, "finite values"));
        }
    }
    Ok(Initial {
        pitch: ic.pitch,
        pitch_rate: ic.pitch_rate,
        modal,
        slosh,
    })
}

/// How the rigid body's initial conditions enter the state.
pub(crate) trait RigidStart: RigidCoordinates {
    /// Writes the rigid coordinates, their rates and the reference-path states of `x`.
    fn start(cm: &CoupledModel, ic: &Initial, lay: &StateLayout<Self>, x: &mut [f64]);
}

impl RigidStart for Lateral {
    /// Pitch and pitch rate about the reference path; the drift starts at rest.
    fn start(_cm: &CoupledModel, ic: &Initial, lay: &StateLayout<Lateral>, x: &mut [f64]) {
        x[lay.pitch()] = ic.pitch;
        x[lay.n_q() + lay.pitch()] = ic.pitch_rate;
    }
}

impl RigidStart for Planar {
    /// On the reference path, at the time slice's speed along it, turning with it.
    fn start(cm: &CoupledModel, ic: &Initial, lay: &StateLayout<Planar>, y: &mut [f64]) {
        let n_q = lay.n_q();
        let gamma = cm.flight().flight_path_angle;
        let v = cm.flight().velocity;
        y[lay.pitch()] = gamma + ic.pitch;
        y[lay.rate(Planar::X)] = v * gamma.cos();
        y[lay.rate(Planar::Y)] = v * gamma.sin();
        // The attitude starts turning with the reference path (γ̇ = −g cos γ / V; 0 without gravity).
        y[n_q + lay.pitch()] = ic.pitch_rate - cm.flight().gravity * gamma.cos() / v;
        let r = lay.reference();
        y[r + 2] = v;
        y[r + 3] = gamma;
    }
}

/// The scenario's initial state in the layout of `R` (pitch, modal and slosh conditions), checked
/// against the model: [`Lateral`] for the linear model's states, [`Planar`] for the nonlinear
/// equations'.
pub(crate) fn initial_state<R: RigidStart>(
    cm: &CoupledModel,
    scenario: &Scenario,
) -> Result<Vec<f64>, DynamicsError> {
    let ic = initial(cm, scenario)?;
    let lay = StateLayout::<R>::of(cm);
    let n_q = lay.n_q();
    let mut x = vec![0.0; lay.n_x()];
    R::start(cm, &ic, &lay, &mut x);
    for &(i, q, rate) in &ic.modal {
        x[lay.eta(i)] = q;
        x[n_q + lay.eta(i)] = rate;
    }
    for &(k, q, rate) in &ic.slosh {
        x[lay.slosh(k)] = q;
        x[n_q + lay.slosh(k)] = rate;
    }
    Ok(x)
}
