//! Mode tracking across time slices: the mass-weighted modal assurance criterion between neighbouring
//! slices, a global one-to-one assignment (the Hungarian method), and shapes of consistent sign.
//!
//! Neighbouring slices have different meshes (the free surface is a mesh breakpoint) and, across a
//! booster separation, different bodies, so the shapes are compared as functions of station: with the
//! earlier slice's mass,
//!
//! ⟨u, v⟩ = Σ_bodies [ ∫ m(x) u(x) v(x) dx + Σ_c (m_c u(x_c) v(x_c) + J_c u′(x_c) v′(x_c)) ],
//!
//! m(x) the mass per length as the earlier slice's mass matrix has it (linear in each element), c its
//! concentrated masses, u and v each slice's own Hermite interpolation; a body missing from the later
//! slice contributes zero to ⟨u, v⟩ and ⟨v, v⟩. MAC(u, v) = ⟨u, v⟩² / (⟨u, u⟩ ⟨v, v⟩) ∈ [0, 1].
//! docs/timeline.md, "Mode tracking".

use clusterflex_structure::{eval_row, BodyMesh, DofRow, ModalBasis};
use pathfinding::kuhn_munkres::kuhn_munkres;
use pathfinding::matrix::Matrix;
use rayon::prelude::*;

/// A match below this MAC is flagged as a possible loss of identity. Allemang (2003), "The modal
/// assurance criterion — twenty years of use and abuse" (Sound and Vibration 37(8)): values above 0.9
/// are taken as consistent shapes, below about 0.8 as not the same mode; between slices of a smooth
/// flight the tracked modes stay above 0.9 (tested), so 0.8 flags only a real change.
pub const MAC_THRESHOLD: f64 = 0.8;

/// Gauss–Legendre points and weights on [0, 1], four points: exact for the degree-7 integrand
/// (linear mass × two cubic shapes).
const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// One slice's structure and modes, as tracking reads them.
#[derive(Debug, Clone, Copy)]
pub struct ModeSlice<'a> {
    /// The structure's meshes, `BeamModel::bodies` (nodes, DOF rows, mass per element, concentrated
    /// masses).
    pub bodies: &'a [BodyMesh],
    /// Its modes.
    pub basis: &'a ModalBasis,
}

/// The tracked modes of a sequence of slices.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// Per slice, per track: the index of the elastic mode (into that slice's `basis.modes`).
    pub mode: Vec<Vec<usize>>,
    /// Per slice, per track: the MAC to the track's mode in the previous slice (`None` in the first).
    pub mac_to_previous: Vec<Vec<Option<f64>>>,
    /// Per slice, per track: +1 or −1, the sign that makes the shape continue the previous slice's.
    pub sign: Vec<Vec<f64>>,
    /// Per track: the first slice it no longer reaches, when it ended there: a body it moved on left
    /// the vehicle (the booster separation) and its match fell below [`MAC_THRESHOLD`]. The mode the
    /// assignment put in its place from that slice on starts a track of its own
    /// ([`Tracking::track_number`]).
    pub ended: Vec<Option<usize>>,
}

impl Tracking {
    /// Number of tracks (the smallest number of elastic modes of any slice).
    pub fn n_tracks(&self) -> usize {
        self.mode.first().map_or(0, Vec::len)
    }

    /// Whether the match of `track` into slice `slice_idx` is below [`MAC_THRESHOLD`].
    pub fn flagged(&self, slice_idx: usize, track: usize) -> bool {
        self.mac_to_previous[slice_idx][track].is_some_and(|mac| mac < MAC_THRESHOLD)
    }

    /// Number of tracks reported: the [`Tracking::n_tracks`] assignment columns, and one more for each
    /// ended track (the mode that took its place).
    pub fn n_reported_tracks(&self) -> usize {
        self.n_tracks() + self.ended.iter().flatten().count()
    }

    /// The reported track (from 1) of assignment column `track` in slice `slice_idx`: `track + 1` until
    /// the column's track ends; after it, the new track numbered after all columns, in the order of
    /// the ended columns.
    pub fn track_number(&self, slice_idx: usize, track: usize) -> usize {
        match self.ended[track] {
            Some(end) if slice_idx >= end => {
                self.n_tracks() + 1 + self.ended[..track].iter().flatten().count()
            }
            _ => track + 1,
        }
    }

    /// The MAC of the match into slice `slice_idx` of the reported track there: `None` where a track
    /// starts (the first slice, and where a new track takes an ended one's place).
    pub fn reported_mac(&self, slice_idx: usize, track: usize) -> Option<f64> {
        match self.ended[track] {
            Some(end) if slice_idx == end => None,
            _ => self.mac_to_previous[slice_idx][track],
        }
    }

    /// The flight-time slice index where `track`'s reported line ends, if it does.
    pub fn end_of(&self, track: usize) -> Option<usize> {
        self.ended.get(track).copied().flatten()
    }
}

/// Whether a body of `earlier` is missing from `later` (the boosters after separation).
fn bodies_left(earlier: &[BodyMesh], later: &[BodyMesh]) -> bool {
    earlier
        .iter()
        .any(|b| !later.iter().any(|c| c.name == b.name))
}

/// Sampling of the earlier slice's mass: per body, the quadrature and concentrated points with weights.
struct MassSampling {
    /// (body index, station m, weight kg for displacement products, weight kg m² for slope products).
    points: Vec<(usize, f64, f64, f64)>,
}

fn mass_sampling(bodies: &[BodyMesh]) -> MassSampling {
    let mut points = Vec::new();
    for (b, mesh) in bodies.iter().enumerate() {
        for (e, pair) in mesh.nodes.windows(2).enumerate() {
            let h = pair[1] - pair[0];
            let [m0, m1] = mesh.mass_per_length[e];
            for (xi, w) in GAUSS {
                let m = m0 + xi * (m1 - m0);
                points.push((b, pair[0] + xi * h, m * w * h, 0.0));
            }
        }
        for c in &mesh.concentrated {
            points.push((b, c.station, c.mass, c.pitch_inertia));
        }
    }
    MassSampling { points }
}

/// The rows of displacement and slope of `bodies` at every sampling point of `sampling` (taken on the
/// body of the same name), `None` where `bodies` has no such body.
fn rows_at(
    sampling: &MassSampling,
    sampled: &[BodyMesh],
    bodies: &[BodyMesh],
) -> Vec<Option<(DofRow, DofRow)>> {
    let body_map: Vec<Option<usize>> = sampled
        .iter()
        .map(|m| bodies.iter().position(|n| n.name == m.name))
        .collect();
    sampling
        .points
        .iter()
        .map(|&(b, x, _, _)| body_map[b].map(|own| bodies[own].point_rows(x)))
        .collect()
}

/// Each mode's (displacement, slope) at the sampling points, zero where the body is missing.
fn sampled_shapes(
    rows: &[Option<(DofRow, DofRow)>],
    basis: &ModalBasis,
    n: usize,
) -> Vec<Vec<(f64, f64)>> {
    basis.modes[..n]
        .iter()
        .map(|mode| {
            rows.iter()
                .map(|r| {
                    r.as_ref().map_or((0.0, 0.0), |(w, th)| {
                        (eval_row(w, &mode.shape), eval_row(th, &mode.shape))
                    })
                })
                .collect()
        })
        .collect()
}

fn inner(sampling: &MassSampling, u: &[(f64, f64)], v: &[(f64, f64)]) -> f64 {
    sampling
        .points
        .iter()
        .zip(u.iter().zip(v))
        .map(|(&(_, _, m, j), (a, b))| m * a.0 * b.0 + j * a.1 * b.1)
        .sum()
}

/// Mass-weighted inner products ⟨φ_i, ψ_j⟩ of the first `n` modes of `earlier` (rows i) and `later`
/// (columns j), with `earlier`'s mass, and the norms ⟨φ_i, φ_i⟩ and ⟨ψ_j, ψ_j⟩.
pub fn cross_products(
    earlier: ModeSlice,
    later: ModeSlice,
    n: usize,
) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let sampling = mass_sampling(earlier.bodies);
    let phi = sampled_shapes(
        &rows_at(&sampling, earlier.bodies, earlier.bodies),
        earlier.basis,
        n,
    );
    let psi = sampled_shapes(
        &rows_at(&sampling, earlier.bodies, later.bodies),
        later.basis,
        n,
    );
    let products = phi
        .iter()
        .map(|u| psi.iter().map(|v| inner(&sampling, u, v)).collect())
        .collect();
    let norm = |shapes: &[Vec<(f64, f64)>]| shapes.iter().map(|u| inner(&sampling, u, u)).collect();
    (products, norm(&phi), norm(&psi))
}

/// The MAC matrix between the first `n` modes of two slices (rows: `earlier`).
pub fn mac_matrix(earlier: ModeSlice, later: ModeSlice, n: usize) -> Vec<Vec<f64>> {
    let (products, norm_a, norm_b) = cross_products(earlier, later, n);
    products
        .iter()
        .zip(&norm_a)
        .map(|(row, na)| {
            row.iter()
                .zip(&norm_b)
                .map(|(p, nb)| mac(*p, *na, *nb))
                .collect()
        })
        .collect()
}

/// p² / (a b), 0 when either shape vanishes on the compared bodies.
fn mac(p: f64, a: f64, b: f64) -> f64 {
    if a > 0.0 && b > 0.0 {
        (p * p / (a * b)).min(1.0)
    } else {
        0.0
    }
}

/// The assignment of rows to columns maximizing the summed MAC (square matrix), by the Hungarian method
/// on MACs scaled to integers (1e-12 resolution, far below any MAC difference that matters).
fn assign(macs: &[Vec<f64>]) -> Vec<usize> {
    let n = macs.len();
    let weights = Matrix::from_fn(n, n, |(i, j)| (macs[i][j] * 1e12).round() as i64);
    kuhn_munkres(&weights).1
}

/// Follow the modes through `slices` (in time order): track k is mode k of the first slice; each later
/// slice's modes are assigned to the tracks one to one, maximizing the summed MAC to the tracks' modes
/// in the previous slice, and each shape gets the sign that continues the previous one.
pub fn track_modes(slices: &[ModeSlice]) -> Tracking {
    let n = slices
        .iter()
        .map(|s| s.basis.modes.len())
        .min()
        .unwrap_or(0);
    let mut tracking = Tracking {
        mode: vec![(0..n).collect()],
        mac_to_previous: vec![vec![None; n]],
        sign: vec![vec![1.0; n]],
        ended: vec![None; n],
    };
    // The mass-weighted products of neighbouring slices are independent: computed in parallel (rayon),
    // then assigned in time order.
    let all_products: Vec<_> = slices
        .par_windows(2)
        .map(|pair| cross_products(pair[0], pair[1], n))
        .collect();
    for ((later_idx, pair), (products, norm_a, norm_b)) in slices
        .windows(2)
        .enumerate()
        .map(|(i, p)| (i + 1, p))
        .zip(all_products)
    {
        let previous_mode = tracking.mode.last().expect("one slice at least").clone();
        let previous_sign = tracking.sign.last().expect("one slice at least").clone();
        // Rows: tracks (their mode in the earlier slice); columns: the later slice's modes.
        let macs: Vec<Vec<f64>> = previous_mode
            .iter()
            .map(|&i| {
                (0..n)
                    .map(|j| mac(products[i][j], norm_a[i], norm_b[j]))
                    .collect()
            })
            .collect();
        let assignment = assign(&macs);
        let sign = (0..n)
            .map(|k| {
                let p = products[previous_mode[k]][assignment[k]] * previous_sign[k];
                if p < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            })
            .collect();
        if bodies_left(pair[0].bodies, pair[1].bodies) {
            for k in 0..n {
                if tracking.ended[k].is_none() && macs[k][assignment[k]] < MAC_THRESHOLD {
                    tracking.ended[k] = Some(later_idx);
                }
            }
        }
        tracking
            .mac_to_previous
            .push((0..n).map(|k| Some(macs[k][assignment[k]])).collect());
        tracking.mode.push(assignment);
        tracking.sign.push(sign);
    }
    tracking
}
