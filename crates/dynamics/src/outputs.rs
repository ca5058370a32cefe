//! The one table of the coupled model's outputs (docs/dynamics.md §7), which the linear model's output
//! rows and the nonlinear response's channels both evaluate: each entry says which quantity of which
//! body, station, tank or mode it is, and gives its [`OutputKind`] (name and unit). The order is the
//! table's, so no path keeps a list of its own.

use crate::model::CoupledModel;
use crate::signals::{OutputKind, SloshSignal};

/// One output: the quantity and where in the model it is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Output {
    /// Elastic lateral displacement φᵀη at the nose (vertex) of body `body` (index in the model), m.
    Vertex { body: usize },
    /// Displacement of the slosh mass `index` (its coordinate's order), m.
    Slosh { index: usize },
    /// Relative elastic lateral displacement across connection `index`, m.
    Connection { index: usize },
    /// Rigid pitch, rad.
    Pitch,
    /// Rigid pitch rate, rad/s.
    PitchRate,
    /// The attitude sensor θ − w′(x_att), rad.
    AttitudeSensor,
    /// The rate gyro θ̇ − ẇ′(x_gyro), rad/s.
    RateGyro,
    /// Angle of attack of the total CG, rad.
    AngleOfAttack,
    /// Gimbal angle, rad.
    Gimbal,
    /// Lateral drift of the total CG normal to the reference path, m.
    Drift,
    /// Coordinate η of elastic mode `index` (from 0), √kg m.
    Modal { index: usize },
}

impl Output {
    /// The model's outputs in the order of docs/dynamics.md §7: vertices, slosh masses, connections,
    /// pitch and its rate, the two sensors, angle of attack, gimbal, drift, modal coordinates.
    pub fn table(cm: &CoupledModel) -> Vec<Output> {
        let mut table: Vec<Output> = (0..cm.noses().len())
            .map(|body| Output::Vertex { body })
            .collect();
        table.extend((0..cm.slosh().len()).map(|index| Output::Slosh { index }));
        table.extend((0..cm.connections().len()).map(|index| Output::Connection { index }));
        table.extend([
            Output::Pitch,
            Output::PitchRate,
            Output::AttitudeSensor,
            Output::RateGyro,
            Output::AngleOfAttack,
            Output::Gimbal,
            Output::Drift,
        ]);
        table.extend((0..cm.n_modes()).map(|index| Output::Modal { index }));
        table
    }

    /// Whether it is one of the control sensors, which the linear model outputs (the attitude loop is
    /// broken between them and the actuator) and the nonlinear response does not.
    pub fn is_sensor(self) -> bool {
        matches!(self, Output::AttitudeSensor | Output::RateGyro)
    }

    /// Its kind: the name and unit the products show.
    pub fn kind(self, cm: &CoupledModel) -> OutputKind {
        match self {
            Output::Vertex { body } => OutputKind::Vertex {
                body: cm.body_names()[body].clone(),
            },
            Output::Slosh { index } => OutputKind::Slosh(SloshSignal::of_point(cm, index)),
            Output::Connection { index } => OutputKind::Connection {
                name: cm.connections()[index].name.clone(),
            },
            Output::Pitch => OutputKind::Pitch,
            Output::PitchRate => OutputKind::PitchRate,
            Output::AttitudeSensor => OutputKind::AttitudeSensor,
            Output::RateGyro => OutputKind::RateGyro,
            Output::AngleOfAttack => OutputKind::AngleOfAttack,
            Output::Gimbal => OutputKind::Gimbal,
            Output::Drift => OutputKind::Drift,
            Output::Modal { index } => OutputKind::Modal { mode: index + 1 },
        }
    }
}
