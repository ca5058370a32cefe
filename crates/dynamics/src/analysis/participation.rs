//! Pole participation: which group of states (rigid drift or pitch, an elastic mode, a slosh mode, the
//! actuator, the filter) carries each eigenvalue of a linear model (docs/frequency-domain.md §1).

use crate::error::DynamicsError;
use crate::model::CoupledModel;
use crate::signals::{Coordinate, StateKind};
use clusterflex_lti::{poles, Complex64, LtiError, Pole, StateSpace};
use clusterflex_structure::ModeCharacter;
use faer::Mat;

/// What a pole is, by the group of states that carries most of its participation.
#[derive(Debug, Clone, PartialEq)]
pub enum PoleCharacter {
    /// Rigid-body lateral drift of the CG (`drift`, `drift_rate`).
    Drift,
    /// Rigid-body pitch (`pitch`, `pitch_rate`): an aerodynamic divergence when real and positive.
    Pitch,
    /// A slosh mode (`slosh_…` states).
    Slosh {
        /// Body holding the tank.
        body: String,
        /// Tank name.
        tank: String,
        /// Slosh mode, from 1.
        mode: usize,
    },
    /// An elastic mode of the structure (`modal_k`, `modal_rate_k`).
    Bending {
        /// Mode number k, from 1.
        mode: usize,
        /// The structural mode's character, e.g. "core bending" or "booster-local: …" in words.
        structural: ModeCharacter,
    },
    /// The gimbal actuator (`gimbal`).
    Actuator,
    /// The bending filter (`filter_k`).
    Filter,
    /// A modal coordinate the modal basis does not hold (kept so that no state is lost).
    Other(String),
}

impl PoleCharacter {
    /// Plain words, e.g. "slosh core/core LOX mode 1" or "bending mode 2 (core bending)".
    pub fn describe(&self, pole: &Pole) -> String {
        match self {
            PoleCharacter::Drift => "rigid drift".to_string(),
            PoleCharacter::Pitch if pole.im == 0.0 && pole.re > 0.0 => {
                "rigid pitch (divergence)".to_string()
            }
            PoleCharacter::Pitch if pole.im == 0.0 => "rigid pitch (real)".to_string(),
            PoleCharacter::Pitch => "rigid pitch (oscillation)".to_string(),
            PoleCharacter::Slosh { body, tank, mode } => format!("slosh {body}/{tank} mode {mode}"),
            PoleCharacter::Bending { mode, structural } => {
                format!("bending mode {mode} ({structural})")
            }
            PoleCharacter::Actuator => "actuator".to_string(),
            PoleCharacter::Filter => "filter".to_string(),
            PoleCharacter::Other(name) => format!("state {name}"),
        }
    }

    /// Whether this is a bending or slosh mode (the modes the margins report one by one).
    pub fn is_mode(&self) -> bool {
        matches!(
            self,
            PoleCharacter::Slosh { .. } | PoleCharacter::Bending { .. }
        )
    }
}

/// A pole with its character.
#[derive(Debug, Clone, PartialEq)]
pub struct CharacterizedPole {
    /// The eigenvalue, frequency, damping ratio and right eigenvector.
    pub pole: Pole,
    /// The state group with the largest participation.
    pub character: PoleCharacter,
    /// That group's participation share, in (0, 1].
    pub share: f64,
    /// The runner-up group and its share, when it holds at least [`COUPLED_SHARE`].
    pub coupled_with: Option<(PoleCharacter, f64)>,
}

impl CharacterizedPole {
    /// The pole's name in tables: its character, or, for the same tank and mode on two boosters sharing the
    /// pole about equally (a symmetric or antisymmetric pair of identical boosters), both bodies:
    /// "slosh booster1+booster2/booster LOX mode 1".
    pub fn name(&self) -> String {
        if let (
            PoleCharacter::Slosh { body, tank, mode },
            Some((
                PoleCharacter::Slosh {
                    body: other,
                    tank: other_tank,
                    mode: other_mode,
                },
                other_share,
            )),
        ) = (&self.character, &self.coupled_with)
        {
            // "About equally": the runner-up holds at least half the leader's share.
            if tank == other_tank && mode == other_mode && *other_share >= 0.5 * self.share {
                let (first, second) = if body <= other {
                    (body, other)
                } else {
                    (other, body)
                };
                return format!("slosh {first}+{second}/{tank} mode {mode}");
            }
        }
        self.character.describe(&self.pole)
    }
}

/// Share from which a second state group is reported as coupled into a pole.
pub const COUPLED_SHARE: f64 = 0.2;

/// The state group of every state: (groups, group index per state). A coordinate and its rate are one
/// group.
fn state_groups(states: &[StateKind], cm: &CoupledModel) -> (Vec<PoleCharacter>, Vec<usize>) {
    let mut groups: Vec<PoleCharacter> = Vec::new();
    let mut index_of = |character: PoleCharacter| match groups.iter().position(|g| *g == character)
    {
        Some(idx) => idx,
        None => {
            groups.push(character);
            groups.len() - 1
        }
    };
    let of_coordinate = |q: &Coordinate| match q {
        Coordinate::Drift => PoleCharacter::Drift,
        Coordinate::Pitch => PoleCharacter::Pitch,
        Coordinate::Modal { mode } => match cm.basis().modes.get(mode - 1) {
            Some(structural) => PoleCharacter::Bending {
                mode: *mode,
                structural: structural.character.clone(),
            },
            None => PoleCharacter::Other(q.name()),
        },
        Coordinate::Slosh(s) => PoleCharacter::Slosh {
            body: s.body.clone(),
            tank: s.tank.clone(),
            mode: s.mode,
        },
    };
    let group_of_state: Vec<usize> = states
        .iter()
        .map(|state| {
            index_of(match state {
                StateKind::Position(q) | StateKind::Rate(q) => of_coordinate(q),
                StateKind::Gimbal => PoleCharacter::Actuator,
                StateKind::Filter { .. } => PoleCharacter::Filter,
            })
        })
        .collect();
    (groups, group_of_state)
}

/// Left eigenvectors w (wᵀA = λwᵀ) of the poles' A, one per pole in order: the rows of V⁻¹ for the
/// matrix V of their right eigenvectors (so `w_k v_j = δ_kj`), or, when V is numerically singular (a
/// defective A: some pole is not [`well_conditioned`]), from a second eigendecomposition, of Aᵀ,
/// matched to each pole by the nearest eigenvalue.
fn left_eigenvectors(a: &Mat<f64>, right: &[Pole]) -> Result<Vec<Vec<Complex64>>, DynamicsError> {
    let n = right.len();
    let v = nalgebra::DMatrix::from_fn(n, n, |i, k| right[k].eigenvector[i]);
    let rows = v.lu().try_inverse().map(|w| {
        (0..n)
            .map(|k| w.row(k).iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    });
    match rows {
        Some(left) if right.iter().zip(&left).all(|(p, w)| well_conditioned(p, w)) => Ok(left),
        _ => transposed_eigenvectors(a, right),
    }
}

/// Whether a pole is simple to working precision: its condition number `‖w‖‖v‖/|w v|` is at most
/// 1/√ε. A defective eigenvalue (a Jordan block, e.g. a free vehicle's rigid body at rest) splits
/// under rounding into eigenvalues of condition about 1/√ε or worse, whose eigenvectors are nearly
/// parallel; the rows of V⁻¹ are then large, nearly opposite, and say nothing about participation.
pub(crate) fn well_conditioned(pole: &Pole, left: &[Complex64]) -> bool {
    let norm = |x: &[Complex64]| x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let product: Complex64 = left.iter().zip(&pole.eigenvector).map(|(w, v)| w * v).sum();
    let condition = norm(left) * norm(&pole.eigenvector) / product.norm();
    condition <= f64::EPSILON.sqrt().recip()
}

/// Left eigenvectors of `a` from the eigendecomposition of Aᵀ, each matched to the nearest pole.
fn transposed_eigenvectors(
    a: &Mat<f64>,
    right: &[Pole],
) -> Result<Vec<Vec<Complex64>>, DynamicsError> {
    let n = a.nrows();
    let eigen = a
        .transpose()
        .to_owned()
        .eigen()
        .map_err(|_| LtiError::EigenNoConvergence { n_states: n })?;
    let (vectors, values) = (eigen.U(), eigen.S().column_vector());
    let mut left: Vec<(Complex64, Vec<Complex64>)> = (0..n)
        .map(|k| (values[k], (0..n).map(|i| vectors[(i, k)]).collect()))
        .collect();
    right
        .iter()
        .map(|pole| {
            let lambda = Complex64::new(pole.re, pole.im);
            let nearest = (0..left.len())
                .min_by(|&i, &j| {
                    (left[i].0 - lambda)
                        .norm()
                        .total_cmp(&(left[j].0 - lambda).norm())
                })
                .ok_or(LtiError::EigenNoConvergence { n_states: 0 })?;
            Ok(left.swap_remove(nearest).1)
        })
        .collect()
}

/// Poles of `system` characterized by participation factors.
///
/// The participation of state i in pole k is `p_ik = |w_ik v_ik| / Σ_j |w_jk v_jk|` (Pérez-Arriaga,
/// Verghese and Schweppe 1982), v the right and w the left eigenvector (the k-th row of V⁻¹, from the
/// one eigendecomposition; see `left_eigenvectors`). It is dimensionless and independent of the states' units, sums to 1 over the states,
/// and is the sensitivity of λ_k to the diagonal entry A_ii. A state's coordinate and its rate are one
/// group; the pole gets the character of the group with the largest sum.
///
/// `states` are the kinds of `system`'s states, in order; `cm` gives the elastic modes' structural
/// characters.
///
/// # Panics
/// When `states` and `system` have different numbers of states (a caller's bug).
///
/// # Errors
/// [`DynamicsError::Lti`] when an eigendecomposition does not converge.
pub fn characterize_poles(
    system: &StateSpace,
    states: &[StateKind],
    cm: &CoupledModel,
) -> Result<Vec<CharacterizedPole>, DynamicsError> {
    assert_eq!(states.len(), system.n_states(), "one kind per state");
    let right = poles(system)?;
    let left = left_eigenvectors(system.a(), &right)?;
    Ok(characterize_eigenpairs(
        right.into_iter().zip(left).collect(),
        states,
        cm,
    ))
}

/// As [`characterize_poles`], from the eigenpairs already computed: each pole (with its right
/// eigenvector) and its left eigenvector, over the states `states` (e.g. [`clusterflex_lti::Siso::eigenpairs`]).
///
/// # Panics
/// When a vector's length differs from the number of states (a caller's bug).
pub(crate) fn characterize_eigenpairs(
    pairs: Vec<(Pole, Vec<Complex64>)>,
    states: &[StateKind],
    cm: &CoupledModel,
) -> Vec<CharacterizedPole> {
    let (groups, group_of_state) = state_groups(states, cm);
    pairs
        .into_iter()
        .map(|(pole, w)| {
            assert_eq!(w.len(), states.len(), "one kind per state");
            let products: Vec<f64> = w
                .iter()
                .zip(&pole.eigenvector)
                .map(|(wi, vi)| (wi * vi).norm())
                .collect();
            let total: f64 = products.iter().sum::<f64>().max(f64::MIN_POSITIVE);
            let mut shares = vec![0.0; groups.len()];
            for (state, p) in products.iter().enumerate() {
                shares[group_of_state[state]] += p / total;
            }
            let mut order: Vec<usize> = (0..groups.len()).collect();
            order.sort_by(|&i, &j| shares[j].total_cmp(&shares[i]));
            let coupled_with = order
                .get(1)
                .filter(|&&g| shares[g] >= COUPLED_SHARE)
                .map(|&g| (groups[g].clone(), shares[g]));
            CharacterizedPole {
                character: groups[order[0]].clone(),
                share: shares[order[0]],
                coupled_with,
                pole,
            }
        })
        .collect()
}
