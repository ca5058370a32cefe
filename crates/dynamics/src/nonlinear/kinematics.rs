//! Layout and kinematics of the nonlinear state: the reference path and everything one state vector
//! gives the equations and the outputs (docs/dynamics.md §4).

pub(crate) use crate::layout::NlLayout;
use crate::layout::Planar;
use crate::model::{CoupledModel, ModalPoint};

/// The reference path: a point with the vehicle's axial acceleration a along its path and gravity,
/// flying a zero-lift gravity turn (a straight line when g = 0).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reference {
    pub x: f64,
    pub y: f64,
    pub speed: f64,
    pub path_angle: f64,
}

impl Reference {
    pub fn tangent(&self) -> [f64; 2] {
        [self.path_angle.cos(), self.path_angle.sin()]
    }
    pub fn normal(&self) -> [f64; 2] {
        [-self.path_angle.sin(), self.path_angle.cos()]
    }
}

/// Everything derived from one state vector that the equations and the outputs share.
pub(crate) struct Kinematics<'a> {
    pub y: &'a [f64],
    pub lay: NlLayout,
    pub e1: [f64; 2],
    pub e2: [f64; 2],
    pub reference: Reference,
}

pub(crate) use clusterflex_structure::dot;

impl<'a> Kinematics<'a> {
    pub fn new(cm: &CoupledModel, y: &'a [f64]) -> Kinematics<'a> {
        let lay = NlLayout::of(cm);
        let th = y[lay.pitch()];
        let r = lay.reference();
        Kinematics {
            y,
            lay,
            e1: [th.cos(), th.sin()],
            e2: [-th.sin(), th.cos()],
            reference: Reference {
                x: y[r],
                y: y[r + 1],
                speed: y[r + 2],
                path_angle: y[r + 3],
            },
        }
    }
    pub fn eta(&self) -> &[f64] {
        &self.y[self.lay.etas()]
    }
    pub fn eta_rate(&self) -> &[f64] {
        &self.y[self.lay.eta_rates()]
    }
    pub fn pitch_rate(&self) -> f64 {
        self.y[self.lay.rate(self.lay.pitch())]
    }
    pub fn cg_velocity(&self) -> [f64; 2] {
        let lay = self.lay;
        [self.y[lay.rate(Planar::X)], self.y[lay.rate(Planar::Y)]]
    }
    /// (w, w′, ẇ, ẇ′) of a structure point.
    pub fn deflection(&self, p: &ModalPoint) -> [f64; 4] {
        let (eta, rate) = (self.eta(), self.eta_rate());
        [
            dot(&p.shape, eta),
            dot(&p.slope, eta),
            dot(&p.shape, rate),
            dot(&p.slope, rate),
        ]
    }
    pub fn inertial(&self, b1: f64, b2: f64) -> [f64; 2] {
        [
            b1 * self.e1[0] + b2 * self.e2[0],
            b1 * self.e1[1] + b2 * self.e2[1],
        ]
    }
    /// Gimbal angle δ used by the forces (clamped to the position limit).
    pub fn gimbal(&self, cm: &CoupledModel) -> f64 {
        let d = self.y[self.lay.delta()];
        cm.control().position_limit.map_or(d, |l| d.clamp(-l, l))
    }
}
