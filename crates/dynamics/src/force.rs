//! The scenario's force impulse (a rectangular lateral force at a body station) as an input of the
//! equations (docs/dynamics.md, "Force impulse"): its structure point, and its column of the linear
//! model's input matrix. The nonlinear equations add it as a body-frame force along e₂ at the point
//! (`nonlinear::rhs`), the linear model as a third input column beside wind and gimbal command, used by
//! the time responses only (the exported model keeps its two inputs).

use crate::error::DynamicsError;
use crate::model::{CoupledModel, ModalPoint};
use clusterflex_model::ForceImpulse;

/// The structure point where `impulse` acts: its modal shape and slope, core station and arm.
///
/// # Errors
/// [`DynamicsError::ScenarioOutOfRange`] when its body is not in the model.
pub(crate) fn force_point(
    cm: &CoupledModel,
    impulse: &ForceImpulse,
) -> Result<ModalPoint, DynamicsError> {
    let nose = cm
        .noses()
        .get(impulse.body)
        .ok_or_else(|| DynamicsError::ScenarioOutOfRange {
            quantity: "force_impulse.body",
            value: impulse.body as f64,
            allowed: format!("a body index of the model, 0 to {}", cm.noses().len() - 1),
        })?;
    let (shape, slope) = cm.mode_shape(impulse.body, impulse.station);
    let core_x = nose.core_x + impulse.station;
    Ok(ModalPoint {
        body: impulse.body,
        core_x,
        arm: cm.structure_cg_x() - core_x,
        shape,
        slope,
    })
}
