//! The one description of the coupled model's coordinates and states, shared by the linear and the
//! nonlinear equations (docs/dynamics.md §4, §5). The generalized coordinates are the rigid body's, then
//! the elastic modes η₁…ηₙ and the slosh masses s₁…s_m; the state is (q, q̇, δ, x_f), and the nonlinear
//! state adds the reference path (X_r, Y_r, V_r, γ_r). The two paths differ only in the rigid body's
//! coordinates: the linear model's (z, θ) about the reference path ([`Lateral`]), the nonlinear
//! equations' (X, Y, ϑ) in the inertial frame ([`Planar`]).

use crate::model::CoupledModel;
use crate::signals::{Coordinate, SloshSignal};
use std::marker::PhantomData;
use std::ops::Range;

/// The rigid body's coordinates at the head of q, and the states after the filter's.
pub(crate) trait RigidCoordinates: Copy {
    /// Number of rigid coordinates.
    const N: usize;
    /// Index of the pitch angle in q.
    const PITCH: usize;
    /// Number of reference-path states after the filter states.
    const REFERENCE: usize;
}

/// The linear model's rigid coordinates: drift z (m, normal to the reference path) and pitch θ (rad).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lateral;

impl Lateral {
    /// Index of the drift z in q.
    pub const DRIFT: usize = 0;
}

impl RigidCoordinates for Lateral {
    const N: usize = 2;
    const PITCH: usize = 1;
    const REFERENCE: usize = 0;
}

/// The nonlinear equations' rigid coordinates: the structure CG's inertial X, Y (m) and the pitch ϑ
/// (rad), with the reference path's (X_r, Y_r, V_r, γ_r) integrated beside them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Planar;

impl Planar {
    /// Index of the structure CG's inertial X in q.
    pub const X: usize = 0;
    /// Index of the structure CG's inertial Y in q.
    pub const Y: usize = 1;
}

impl RigidCoordinates for Planar {
    const N: usize = 3;
    const PITCH: usize = 2;
    const REFERENCE: usize = 4;
}

/// Index layout of q = (rigid, η₁…ηₙ, s₁…s_m) and of the state (q, q̇, δ, x_f, reference).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StateLayout<R> {
    pub n_modes: usize,
    pub n_slosh: usize,
    pub n_filter: usize,
    rigid: PhantomData<R>,
}

/// The linear model's layout: q = (z, θ, η, s), x = (q, q̇, δ, x_f).
pub(crate) type Layout = StateLayout<Lateral>;

/// The nonlinear equations' layout: q = (X, Y, ϑ, η, s), y = (q, q̇, δ, x_f, X_r, Y_r, V_r, γ_r).
pub(crate) type NlLayout = StateLayout<Planar>;

impl<R: RigidCoordinates> StateLayout<R> {
    pub fn of(cm: &CoupledModel) -> StateLayout<R> {
        StateLayout {
            n_modes: cm.n_modes(),
            n_slosh: cm.slosh().len(),
            n_filter: cm.control().n_filter_states(),
            rigid: PhantomData,
        }
    }
    /// Number of generalized coordinates.
    pub fn n_q(&self) -> usize {
        R::N + self.n_modes + self.n_slosh
    }
    /// Number of states.
    pub fn n_x(&self) -> usize {
        self.reference() + R::REFERENCE
    }
    /// Index of the pitch angle in q.
    pub fn pitch(&self) -> usize {
        R::PITCH
    }
    /// Index of η_i (i from 0) in q.
    pub fn eta(&self, i: usize) -> usize {
        R::N + i
    }
    /// The elastic modes' indices η₁…ηₙ in q.
    pub fn etas(&self) -> Range<usize> {
        self.eta(0)..self.eta(self.n_modes)
    }
    /// The rigid and modal coordinates' indices in q: the rows a structure point's Jacobian fills.
    pub fn structure(&self) -> Range<usize> {
        0..self.eta(self.n_modes)
    }
    /// Index in the state of the rate of coordinate `q_idx` (an index in q).
    pub fn rate(&self, q_idx: usize) -> usize {
        self.n_q() + q_idx
    }
    /// The modal rates' indices η̇₁…η̇ₙ in the state.
    pub fn eta_rates(&self) -> Range<usize> {
        self.rate(self.eta(0))..self.rate(self.eta(self.n_modes))
    }
    /// Index of the k-th slosh mass (from 0) in q.
    pub fn slosh(&self, k: usize) -> usize {
        R::N + self.n_modes + k
    }
    /// Index of the gimbal angle δ in the state.
    pub fn delta(&self) -> usize {
        2 * self.n_q()
    }
    /// Index of the j-th filter state (from 0).
    pub fn filter(&self, j: usize) -> usize {
        2 * self.n_q() + 1 + j
    }
    /// The filter states' indices.
    pub fn filters(&self) -> Range<usize> {
        self.filter(0)..self.filter(self.n_filter)
    }
    /// Index of the first reference-path state (the state's length without one).
    pub fn reference(&self) -> usize {
        self.filter(self.n_filter)
    }
}

impl StateLayout<Lateral> {
    /// The linear model's coordinates q, in order: each index of q named by the layout's own index
    /// functions, so a coordinate added to the layout is one added here.
    pub fn coordinates(&self, cm: &CoupledModel) -> Vec<Coordinate> {
        (0..self.n_q())
            .map(|q_idx| self.coordinate(cm, q_idx))
            .collect()
    }

    /// The coordinate at index `q_idx < n_q` of q.
    fn coordinate(&self, cm: &CoupledModel, q_idx: usize) -> Coordinate {
        if q_idx == Lateral::DRIFT {
            Coordinate::Drift
        } else if q_idx == self.pitch() {
            Coordinate::Pitch
        } else if self.etas().contains(&q_idx) {
            Coordinate::Modal {
                mode: q_idx - self.eta(0) + 1,
            }
        } else {
            Coordinate::Slosh(SloshSignal::of_point(cm, q_idx - self.slosh(0)))
        }
    }
}
