//! The model's tables for the right-hand side and the aerodynamic quadrature over them (docs/dynamics.md
//! §4): nodal modal values, Gauss rules of four points, the normal forces gathered back onto the modes.

use super::kernels::{lanes, madd};
use super::series::{
    angle_of, atan_series, sin_cos_series, small_sin_cos, ATAN_SERIES_LIMIT, SIN_COS_SERIES_LIMIT,
};
use super::{dot, Kinematics, Workspace};
use crate::layout::Planar;
use crate::model::CoupledModel;
use clusterflex_structure::{element, eval_row};
use faer::Mat;

/// The model's data laid out for the right-hand side.
///
/// The aerodynamic quadrature is evaluated in nodal form: its points come in fours, one Gauss rule per
/// piece of a mesh element, and a point's w, w′ and ẇ are the Hermite interpolation of its element's
/// nodal DOFs (w and θ of both nodes), whose modal values are taken once per evaluation. The normal
/// forces are gathered back onto those nodal DOFs and projected onto the modes once. It is the same
/// quadrature as with each point's own modal rows (which are these interpolations), with 16 instead of
/// 4 n multiply-adds per point.
pub(crate) struct RhsTables {
    /// Modal values of the nodal DOFs the quadrature touches, mode-major: `[i * n_slots + k]`, m/√kg
    /// (w) or rad/√kg (θ); zero in the padding slots.
    nodal_modes: Vec<f64>,
    /// The same, slot-major with the modes padded to a multiple of 4: `[k * n4 + i]`.
    slot_modes: Vec<f64>,
    /// Number of slots, padded to a multiple of [`SLOT_BLOCK`].
    pub(super) n_slots: usize,
    /// The Gauss rules of four points.
    groups: Vec<AeroGroup>,
    /// G and the connection damping, n × n row-major.
    pub(super) deformation_inertia: Vec<f64>,
    pub(super) connection_damping: Vec<f64>,
    /// A moving engine mass makes the system matrix M + e κᵀ unsymmetric.
    pub(super) any_rotary: bool,
}

/// The entries of `m` row by row: the storage of the right-hand side's row kernels ([`mat_vec`], [`dot`]).
pub(crate) fn row_major(m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// Slots per block of the product of the nodal modal values with η and η̇ (the block's partial sums
/// stay in registers over the modes).
const SLOT_BLOCK: usize = 16;

/// One Gauss rule of four aerodynamic points on one mesh element.
struct AeroGroup {
    /// The slots of its element (w, θ of the first node, then the second).
    slots: [usize; 4],
    /// Hermite coefficients of w (1, m) and of w′ (1/m, 1), `[slot][point]`.
    shape: [[f64; 4]; 4],
    slope: [[f64; 4]; 4],
    /// `shape` transposed, `[point][slot]`.
    shape_t: [[f64; 4]; 4],
    /// Per point: arm d, m, and normal force per rad, N/rad.
    arm: [f64; 4],
    force_slope: [f64; 4],
}

impl RhsTables {
    pub fn of(cm: &CoupledModel) -> RhsTables {
        let n = cm.n_modes();
        let modes = &cm.basis().modes[..n];
        let mut slot_of = std::collections::HashMap::new();
        let mut slot_rows: Vec<Vec<f64>> = Vec::new();
        let mut groups = Vec::new();
        for (g, group) in cm.aero().chunks(4).enumerate() {
            assert_eq!(
                group.len(),
                4,
                "aerodynamic points come in Gauss rules of four"
            );
            let mut ag = AeroGroup {
                slots: [0; 4],
                shape: [[0.0; 4]; 4],
                slope: [[0.0; 4]; 4],
                shape_t: [[0.0; 4]; 4],
                arm: [0.0; 4],
                force_slope: [0.0; 4],
            };
            for (j, p) in group.iter().enumerate() {
                let b = p.point.body;
                let mesh = &cm.beam().bodies[b];
                // Body station of the point (the nose is at body station 0).
                let x = p.point.core_x - cm.noses()[b].core_x;
                let nn = mesh.nodes.len();
                let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, nn - 1) - 1;
                let h = mesh.nodes[e + 1] - mesh.nodes[e];
                let xi = (x - mesh.nodes[e]) / h;
                let (shape, slope) = (element::shape(xi, h), element::shape_slope(xi, h));
                for (l, (node, dof)) in [(e, 0), (e, 1), (e + 1, 0), (e + 1, 1)]
                    .into_iter()
                    .enumerate()
                {
                    let slot = *slot_of.entry((b, node, dof)).or_insert_with(|| {
                        let row = &mesh.dofs[node][dof];
                        slot_rows.push(modes.iter().map(|m| eval_row(row, &m.shape)).collect());
                        slot_rows.len() - 1
                    });
                    assert!(j == 0 || ag.slots[l] == slot, "group {g} spans one element");
                    ag.slots[l] = slot;
                    ag.shape[l][j] = shape[l];
                    ag.shape_t[j][l] = shape[l];
                    ag.slope[l][j] = slope[l];
                }
                ag.arm[j] = p.point.arm;
                ag.force_slope[j] = p.normal_force_slope;
            }
            groups.push(ag);
        }
        let n_slots = slot_rows.len().div_ceil(SLOT_BLOCK) * SLOT_BLOCK;
        let slot_rows = &slot_rows;
        let nodal_modes = (0..n)
            .flat_map(|i| (0..n_slots).map(move |s| slot_rows.get(s).map_or(0.0, |r| r[i])))
            .collect();
        let n4 = n.next_multiple_of(4);
        let slot_modes = (0..n_slots)
            .flat_map(|s| {
                (0..n4).map(move |i| {
                    slot_rows
                        .get(s)
                        .and_then(|r| r.get(i))
                        .copied()
                        .unwrap_or(0.0)
                })
            })
            .collect();
        RhsTables {
            nodal_modes,
            slot_modes,
            n_slots,
            groups,
            deformation_inertia: row_major(cm.deformation_inertia()),
            connection_damping: row_major(cm.connection_damping()),
            any_rotary: cm.engines().iter().any(|e| e.moving_mass.is_some()),
        }
    }
}

/// Air-relative velocity of the structure CG in body axes (m/s), the along-path speed frozen at V.
pub(crate) fn air_velocity(cm: &CoupledModel, k: &Kinematics, wind: f64) -> [f64; 2] {
    let fl = cm.flight();
    let r = k.reference;
    let (tr, nr) = (r.tangent(), r.normal());
    let vc = k.cg_velocity();
    let air = [
        vc[0] + (fl.velocity - r.speed) * tr[0] - wind * nr[0],
        vc[1] + (fl.velocity - r.speed) * tr[1] - wind * nr[1],
    ];
    [dot(&air, &k.e1), dot(&air, &k.e2)]
}

/// The aerodynamic normal force of docs/dynamics.md §4 at every quadrature point, added to f.
pub(super) fn aero_terms(
    cm: &CoupledModel,
    tables: &RhsTables,
    k: &Kinematics,
    wind: f64,
    ws: &mut Workspace,
) {
    let th_rate = k.pitch_rate();
    let air_b = air_velocity(cm, k, wind);
    let Workspace {
        f,
        nodal,
        nodal_rate,
        nodal_force,
        aero_items,
        ..
    } = ws;
    nodal_values(tables, k.eta(), k.eta_rate(), nodal, nodal_rate);
    let flow = Flow { air_b, th_rate };
    let mut nodal = Nodal {
        values: nodal,
        rates: nodal_rate,
        forces: nodal_force,
        items: aero_items.as_deref_mut(),
    };
    // The general path (`SERIES` false) returns `Some` always: its result is
    // `(!SERIES || in_range).then(..)`, so only the series path can decline.
    let [force1, force2, moment] = aero_points::<true>(tables, &flow, &mut nodal)
        .or_else(|| aero_points::<false>(tables, &flow, &mut nodal))
        .expect("aero_points::<false> is always Some");
    let inertial = k.inertial(force1, force2);
    f[Planar::X] += inertial[0];
    f[Planar::Y] += inertial[1];
    f[k.lay.pitch()] += moment;
    modal_forces(tables, nodal_force, &mut f[k.lay.etas()]);
}

/// f += Σ F φ, the modal forces of the nodal forces F, slot by slot, for blocks of 16 modes and then
/// of 4 (their partial sums stay in registers; the modes padded to a multiple of 4 in the table).
fn modal_forces(tables: &RhsTables, nodal_force: &[f64], f: &mut [f64]) {
    let n4 = f.len().next_multiple_of(4);
    let mut first = 0;
    while first < n4 {
        first += if n4 - first >= 16 {
            modal_block::<16>(tables, nodal_force, first, f)
        } else {
            modal_block::<4>(tables, nodal_force, first, f)
        };
    }
}

/// f_i += Σ_k F_k φ_i(k) for the W modes from `first` (those of them that exist); returns W.
fn modal_block<const W: usize>(
    tables: &RhsTables,
    nodal_force: &[f64],
    first: usize,
    f: &mut [f64],
) -> usize {
    let n4 = f.len().next_multiple_of(4);
    let mut acc = [0.0; W];
    for (row, &force) in tables.slot_modes.chunks_exact(n4).zip(nodal_force) {
        // A slice of exactly W entries (the table's rows hold n4 ≥ first + W modes) converts always.
        let row: &[f64; W] = row[first..first + W]
            .try_into()
            .expect("a slice of W entries");
        for (x, &c) in acc.iter_mut().zip(row) {
            *x = madd(c, force, *x);
        }
    }
    for (fi, x) in f[first..].iter_mut().zip(acc) {
        *fi += x;
    }
    W
}

/// Nodal values of w or θ from η and from η̇, a block of [`SLOT_BLOCK`] slots at a time.
fn nodal_values(
    tables: &RhsTables,
    eta: &[f64],
    eta_rate: &[f64],
    nodal: &mut [f64],
    nodal_rate: &mut [f64],
) {
    let n_slots = tables.n_slots;
    for (b, (nw, nr)) in nodal
        .chunks_exact_mut(SLOT_BLOCK)
        .zip(nodal_rate.chunks_exact_mut(SLOT_BLOCK))
        .enumerate()
    {
        let (mut a, mut c) = ([0.0; SLOT_BLOCK], [0.0; SLOT_BLOCK]);
        for ((phi, &x), &v) in tables
            .nodal_modes
            .chunks_exact(n_slots)
            .zip(eta)
            .zip(eta_rate)
        {
            let phi = &phi[b * SLOT_BLOCK..(b + 1) * SLOT_BLOCK];
            for l in 0..SLOT_BLOCK {
                a[l] = madd(x, phi[l], a[l]);
                c[l] = madd(v, phi[l], c[l]);
            }
        }
        nw.copy_from_slice(&a);
        nr.copy_from_slice(&c);
    }
}

/// Air-relative velocity of the CG in body axes (m/s) and the pitch rate (rad/s).
struct Flow {
    air_b: [f64; 2],
    th_rate: f64,
}

/// The aerodynamic quadrature's nodal values of w or θ and their rates, its nodal normal forces, and
/// where to record each point's force (F₁, F₂, w).
struct Nodal<'w> {
    values: &'w [f64],
    rates: &'w [f64],
    forces: &'w mut [f64],
    items: Option<&'w mut [[f64; 3]]>,
}

/// Σ F₁, Σ F₂ (N) and the moment Σ (F₂ d − F₁ w) (N m) of the normal forces at every aerodynamic point,
/// with F₂ gathered onto the nodal DOFs in `nodal.forces` (and every point's (F₁, F₂, w) recorded in
/// `nodal.items` if given). α_local = atan2(−v·e₂, v·e₁) − w′ with
/// v₁ = V₁ − ϑ̇ w, v₂ = V₂ + ẇ + ϑ̇ d; the normal force q S dC_Nα/dx α_local along (sin w′, cos w′).
/// `SERIES`: branch-free (so it vectorizes) by the series of `angle_of` and `small_sin_cos`, None
/// unless every point is in their ranges, as in any small-angle flight.
fn aero_points<const SERIES: bool>(
    tables: &RhsTables,
    flow: &Flow,
    nodal: &mut Nodal,
) -> Option<[f64; 3]> {
    let [air1, air2] = flow.air_b;
    let th_rate = flow.th_rate;
    // Partial sums per point of the group (the lanes of a 4-wide vector).
    let (mut f1, mut f2, mut m2, mut m1) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
    // Largest |v₂/v₁| and |w′|, smallest v₁ (a NaN point makes the result NaN on either path).
    let (mut r_max, mut wp_max, mut v1_min) = ([0.0_f64; 4], [0.0_f64; 4], [f64::INFINITY; 4]);
    nodal.forces.iter_mut().for_each(|x| *x = 0.0);
    for (gi, g) in tables.groups.iter().enumerate() {
        let (mut w, mut wp, mut w_rate) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for l in 0..4 {
            let (u, ur) = (nodal.values[g.slots[l]], nodal.rates[g.slots[l]]);
            for j in 0..4 {
                w[j] = madd(g.shape[l][j], u, w[j]);
                wp[j] = madd(g.slope[l][j], u, wp[j]);
                w_rate[j] = madd(g.shape[l][j], ur, w_rate[j]);
            }
        }
        let (mut fb1, mut fb2) = ([0.0; 4], [0.0; 4]);
        for j in 0..4 {
            let v1 = air1 - th_rate * w[j];
            let v2 = air2 + w_rate[j] + th_rate * g.arm[j];
            let (alpha, (s, c)) = if SERIES {
                let r = -v2 / v1;
                r_max[j] = if r.abs() <= r_max[j] {
                    r_max[j]
                } else {
                    r.abs()
                };
                wp_max[j] = if wp[j].abs() <= wp_max[j] {
                    wp_max[j]
                } else {
                    wp[j].abs()
                };
                v1_min[j] = if v1 >= v1_min[j] { v1_min[j] } else { v1 };
                (atan_series(r), sin_cos_series(wp[j]))
            } else {
                (angle_of(-v2, v1), small_sin_cos(wp[j]))
            };
            let n = g.force_slope[j] * (alpha - wp[j]);
            let (e1, e2) = (n * s, n * c);
            f1[j] += e1;
            f2[j] += e2;
            m2[j] += e2 * g.arm[j];
            m1[j] += e1 * w[j];
            (fb1[j], fb2[j]) = (e1, e2);
        }
        if let Some(items) = nodal.items.as_deref_mut() {
            for j in 0..4 {
                items[4 * gi + j] = [fb1[j], fb2[j], w[j]];
            }
        }
        // The slots' shares Σ_j N_l(x_j) F₂ⱼ as one 4-wide vector.
        let mut share = [0.0; 4];
        for (coef, &force) in g.shape_t.iter().zip(&fb2) {
            for (x, &c) in share.iter_mut().zip(coef) {
                *x = madd(c, force, *x);
            }
        }
        for (&slot, x) in g.slots.iter().zip(share) {
            nodal.forces[slot] += x;
        }
    }
    let in_range = (0..4).all(|j| {
        v1_min[j] > 0.0 && r_max[j] < ATAN_SERIES_LIMIT && wp_max[j] < SIN_COS_SERIES_LIMIT
    });
    (!SERIES || in_range).then(|| [lanes(f1), lanes(f2), lanes(m2) - lanes(m1)])
}
