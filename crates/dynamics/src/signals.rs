//! The signals of the coupled model as typed kinds: the states, inputs and outputs of the linear model and
//! the channels of both time responses, each with its name (as files, tables and JSON show it) and its SI
//! unit. Stages pass kinds; this module alone turns them into names (docs/dynamics.md §7).

use crate::layout::Layout;
use crate::model::CoupledModel;

/// A name cell: blanks become `_` (channel names are single words).
pub fn cell(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join("_")
}

/// One slosh mass of the model: tank `tank` of body `body`, slosh mode `mode` (from 1). Tank names are
/// unique only within a body (RV-1's boosters both have `booster LOX`).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SloshSignal {
    /// Body holding the tank.
    pub body: String,
    /// Tank name.
    pub tank: String,
    /// Slosh mode, from 1.
    pub mode: usize,
}

impl SloshSignal {
    /// The model's slosh masses, in coordinate order.
    pub fn of_model(cm: &CoupledModel) -> Vec<SloshSignal> {
        (0..cm.slosh().len())
            .map(|k| SloshSignal::of_point(cm, k))
            .collect()
    }

    /// The model's slosh mass `k` (its coordinate's order, from 0).
    pub(crate) fn of_point(cm: &CoupledModel, k: usize) -> SloshSignal {
        let s = &cm.slosh()[k];
        SloshSignal {
            body: cm.body_names()[s.point.body].clone(),
            tank: s.tank.clone(),
            mode: s.mode,
        }
    }

    /// `<body>_<tank>_<mode>`, blanks as `_`.
    fn stem(&self) -> String {
        format!("{}_{}_{}", cell(&self.body), cell(&self.tank), self.mode)
    }
}

/// A generalized coordinate q of the linear model, q = (z, θ, η₁…ηₙ, s₁…s_m).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Coordinate {
    /// z: lateral displacement of the structure CG normal to the reference path, m.
    Drift,
    /// θ: rigid pitch, rad.
    Pitch,
    /// η: an elastic mode's coordinate, √kg m.
    Modal {
        /// Mode number, from 1.
        mode: usize,
    },
    /// s: a slosh mass's displacement along the local tank normal, m.
    Slosh(SloshSignal),
}

impl Coordinate {
    /// The coordinate's name: `drift`, `pitch`, `modal_<k>`, `slosh_<body>_<tank>_<mode>`.
    pub fn name(&self) -> String {
        match self {
            Coordinate::Drift => "drift".to_string(),
            Coordinate::Pitch => "pitch".to_string(),
            Coordinate::Modal { mode } => format!("modal_{mode}"),
            Coordinate::Slosh(s) => format!("slosh_{}", s.stem()),
        }
    }

    /// The name of its rate: `drift_rate`, `pitch_rate`, `modal_rate_<k>`, `slosh_rate_<body>_<tank>_<mode>`.
    pub fn rate_name(&self) -> String {
        match self {
            Coordinate::Drift => "drift_rate".to_string(),
            Coordinate::Pitch => "pitch_rate".to_string(),
            Coordinate::Modal { mode } => format!("modal_rate_{mode}"),
            Coordinate::Slosh(s) => format!("slosh_rate_{}", s.stem()),
        }
    }

    /// SI unit of the coordinate.
    pub fn unit(&self) -> &'static str {
        match self {
            Coordinate::Drift | Coordinate::Slosh(_) => "m",
            Coordinate::Pitch => "rad",
            Coordinate::Modal { .. } => "√kg m",
        }
    }

    /// SI unit of its rate.
    pub fn rate_unit(&self) -> &'static str {
        match self {
            Coordinate::Drift | Coordinate::Slosh(_) => "m/s",
            Coordinate::Pitch => "rad/s",
            Coordinate::Modal { .. } => "√kg m/s",
        }
    }

    /// The model's coordinates, in order.
    pub fn of_model(cm: &CoupledModel) -> Vec<Coordinate> {
        Layout::of(cm).coordinates(cm)
    }
}

/// A state of the linear model, x = (q, q̇, δ, x_f).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum StateKind {
    /// A generalized coordinate.
    Position(Coordinate),
    /// The rate of a generalized coordinate.
    Rate(Coordinate),
    /// δ: the gimbal angle, rad.
    Gimbal,
    /// x_k of the bending filter in controllable canonical form, rad s^k.
    Filter {
        /// k, from 1.
        order: usize,
    },
}

impl StateKind {
    /// The state's name (docs/dynamics.md §7).
    pub fn name(&self) -> String {
        match self {
            StateKind::Position(q) => q.name(),
            StateKind::Rate(q) => q.rate_name(),
            StateKind::Gimbal => "gimbal".to_string(),
            StateKind::Filter { order } => format!("filter_{order}"),
        }
    }

    /// The state's SI unit.
    pub fn unit(&self) -> String {
        match self {
            StateKind::Position(q) => q.unit().to_string(),
            StateKind::Rate(q) => q.rate_unit().to_string(),
            StateKind::Gimbal => "rad".to_string(),
            StateKind::Filter { order } => format!("rad s^{order}"),
        }
    }

    /// The states of [`crate::linear_model`] of `cm`, in order.
    pub fn of_model(cm: &CoupledModel) -> Vec<StateKind> {
        let q = Coordinate::of_model(cm);
        let mut x: Vec<StateKind> = q.iter().cloned().map(StateKind::Position).collect();
        x.extend(q.into_iter().map(StateKind::Rate));
        x.push(StateKind::Gimbal);
        x.extend((1..=cm.control().n_filter_states()).map(|order| StateKind::Filter { order }));
        x
    }
}

/// An input of the linear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InputKind {
    /// Lateral wind toward +n, m/s.
    Wind,
    /// Gimbal command added to the controller output, rad: the attitude loop's break point.
    GimbalCommand,
}

impl InputKind {
    /// The inputs of [`crate::linear_model`], in order.
    pub const ALL: [InputKind; 2] = [InputKind::Wind, InputKind::GimbalCommand];

    /// The input's name.
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Wind => "wind",
            InputKind::GimbalCommand => "gimbal_command",
        }
    }

    /// The input's SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            InputKind::Wind => "m/s",
            InputKind::GimbalCommand => "rad",
        }
    }

    /// Its column in the linear model's B and D.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A conserved or bookkept quantity of the nonlinear response (with `invariants` on).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Invariant {
    /// Kinetic energy, J.
    KineticEnergy,
    /// Modal strain energy less the connections' share, J.
    StrainEnergy,
    /// Strain energy of the elastic connections, J.
    ConnectionEnergy,
    /// Potential energy of the slosh springs, J.
    SloshEnergy,
    /// Linear momentum along inertial x, kg m/s.
    MomentumX,
    /// Linear momentum along inertial y, kg m/s.
    MomentumY,
    /// Angular momentum about the inertial origin, kg m²/s.
    AngularMomentum,
}

impl Invariant {
    /// Every invariant, in channel order.
    pub const ALL: [Invariant; 7] = [
        Invariant::KineticEnergy,
        Invariant::StrainEnergy,
        Invariant::ConnectionEnergy,
        Invariant::SloshEnergy,
        Invariant::MomentumX,
        Invariant::MomentumY,
        Invariant::AngularMomentum,
    ];

    fn name(self) -> &'static str {
        match self {
            Invariant::KineticEnergy => "energy_kinetic",
            Invariant::StrainEnergy => "energy_strain",
            Invariant::ConnectionEnergy => "energy_connection",
            Invariant::SloshEnergy => "energy_slosh",
            Invariant::MomentumX => "momentum_x",
            Invariant::MomentumY => "momentum_y",
            Invariant::AngularMomentum => "angular_momentum",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Invariant::KineticEnergy
            | Invariant::StrainEnergy
            | Invariant::ConnectionEnergy
            | Invariant::SloshEnergy => "J",
            Invariant::MomentumX | Invariant::MomentumY => "kg m/s",
            Invariant::AngularMomentum => "kg m²/s",
        }
    }
}

/// An output of the linear model or a channel of a time response.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum OutputKind {
    /// Elastic lateral displacement of a body's nose (vertex), m.
    Vertex {
        /// Body name.
        body: String,
    },
    /// A slosh mass's displacement, m.
    Slosh(SloshSignal),
    /// Relative elastic lateral displacement across a connection, m.
    Connection {
        /// Connection name.
        name: String,
    },
    /// Rigid pitch, rad.
    Pitch,
    /// Rigid pitch rate, rad/s.
    PitchRate,
    /// The attitude sensor: pitch minus the local elastic slope, rad.
    AttitudeSensor,
    /// The rate gyro: pitch rate minus the local elastic slope rate, rad/s.
    RateGyro,
    /// Angle of attack of the total CG, rad.
    AngleOfAttack,
    /// Gimbal angle, rad.
    Gimbal,
    /// Lateral drift of the total CG, m.
    Drift,
    /// An elastic mode's coordinate, √kg m.
    Modal {
        /// Mode number, from 1.
        mode: usize,
    },
    /// A conserved or bookkept quantity (nonlinear response only).
    Invariant(Invariant),
}

impl OutputKind {
    /// The output's name (docs/dynamics.md §7).
    pub fn name(&self) -> String {
        match self {
            OutputKind::Vertex { body } => format!("vertex_{}", cell(body)),
            OutputKind::Slosh(s) => Coordinate::Slosh(s.clone()).name(),
            OutputKind::Connection { name } => format!("connection_{}", cell(name)),
            OutputKind::Pitch => "pitch".to_string(),
            OutputKind::PitchRate => "pitch_rate".to_string(),
            OutputKind::AttitudeSensor => "attitude_sensor".to_string(),
            OutputKind::RateGyro => "rate_gyro".to_string(),
            OutputKind::AngleOfAttack => "angle_of_attack".to_string(),
            OutputKind::Gimbal => "gimbal".to_string(),
            OutputKind::Drift => "drift".to_string(),
            OutputKind::Modal { mode } => format!("modal_{mode}"),
            OutputKind::Invariant(i) => i.name().to_string(),
        }
    }

    /// The output's SI unit.
    pub fn unit(&self) -> &'static str {
        match self {
            OutputKind::Vertex { .. }
            | OutputKind::Slosh(_)
            | OutputKind::Connection { .. }
            | OutputKind::Drift => "m",
            OutputKind::Pitch
            | OutputKind::AttitudeSensor
            | OutputKind::AngleOfAttack
            | OutputKind::Gimbal => "rad",
            OutputKind::PitchRate | OutputKind::RateGyro => "rad/s",
            OutputKind::Modal { .. } => "√kg m",
            OutputKind::Invariant(i) => i.unit(),
        }
    }
}
