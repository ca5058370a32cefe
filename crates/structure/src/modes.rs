//! Free–free modes of a [`BeamModel`]: exact rigid-body modes and mass-normalized elastic modes.
//!
//! The rigid-body modes are built exactly (translation; rotation about the CG). The elastic modes come
//! from shift-invert Lanczos in the M-orthogonal complement of the rigid modes (see `lanczos.rs`); the
//! residual and M-orthonormality of every mode are checked by the tests.

use crate::assembly::{
    eval_row, first_eigenvalue_estimate, quadratic_form, BeamModel, BeamModelKind, StructureError,
    Triplets,
};
use crate::character::ModeCharacter;
use crate::lanczos::lowest_modes;
use clusterflex_model::{Placement, Vehicle};
use faer::Mat;

/// The rigid-body motion of the free vehicle in the pitch plane.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Total mass, kg (= tᵀ M t).
    pub mass: f64,
    /// CG, core station, m.
    pub cg_core_x: f64,
    /// Pitch inertia about the CG, kg m² (= rᵀ M r).
    pub pitch_inertia: f64,
    /// Translation vector t: w = 1 m everywhere, θ = 0 (length n_dof).
    pub translation: Vec<f64>,
    /// Rotation vector r: w = X − X_cg (m per rad, X the core station), θ = 1 (length n_dof).
    pub rotation: Vec<f64>,
}

/// One elastic free–free mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticMode {
    /// ω, rad/s.
    pub angular_frequency: f64,
    /// f = ω/2π, Hz.
    pub frequency_hz: f64,
    /// Mode shape over the global DOFs, mass-normalized: φᵀ M φ = 1 (units m/√kg and rad/√kg).
    pub shape: Vec<f64>,
    /// Generalized mass with the shape scaled to a largest lateral displacement of 1 m, kg.
    pub modal_mass: f64,
    /// Share of the modal kinetic energy in each body (`Vehicle::bodies` order), summing to 1.
    pub energy_share: Vec<f64>,
    /// Character; in words (`Display`) e.g. "core bending", "booster-local: booster1+booster2 out of phase", or
    /// "core and boosters equally: booster1+booster2 in phase" when the core and the boosters taking part
    /// hold equal shares of the kinetic energy (within 0.1 percentage point).
    pub character: ModeCharacter,
}

/// Rigid-body modes and the first elastic modes, in increasing frequency.
#[derive(Debug, Clone)]
pub struct ModalBasis {
    /// Rigid-body motion (exact, zero frequency).
    pub rigid: RigidBody,
    /// Elastic modes, increasing frequency, M-orthonormal and M-orthogonal to both rigid modes.
    pub modes: Vec<ElasticMode>,
}

/// Dense symmetric matrix from triplets.
pub fn dense(n: usize, a: &Triplets) -> Mat<f64> {
    let mut m = Mat::zeros(n, n);
    for &(i, j, v) in a {
        m[(i, j)] += v;
    }
    m
}

/// The exact rigid-body vectors and mass properties of the assembled structure.
pub fn rigid_body(vehicle: &Vehicle, model: &BeamModel) -> RigidBody {
    let n = model.n_dof;
    let mut translation = vec![0.0; n];
    let mut station = vec![0.0; n];
    let mut slope_one = vec![0.0; n];
    for mesh in model.bodies.iter().filter(|m| m.elastic) {
        let offset = match vehicle.bodies[mesh.body].placement {
            Placement::Core => 0.0,
            Placement::Booster { nose_at_core_x, .. } => nose_at_core_x,
        };
        for (x, [w, th]) in mesh.nodes.iter().zip(&mesh.dofs) {
            for &(d, _) in w {
                translation[d] = 1.0;
                station[d] = offset + x;
            }
            // A slope of its own (a chord slope is a combination of displacements and follows them).
            if let [(d, _)] = th[..] {
                if translation[d] == 0.0 {
                    slope_one[d] = 1.0;
                }
            }
        }
    }
    // The field w = X (core station) has slope 1: its θ entries are 1.
    let station_field: Vec<f64> = (0..n).map(|i| station[i] + slope_one[i]).collect();
    let mt = mat_vec(&model.mass, &translation);
    let mass = dot(&translation, &mt);
    let cg = dot(&station_field, &mt) / mass;
    let rotation: Vec<f64> = (0..n)
        .map(|i| {
            if translation[i] != 0.0 {
                station[i] - cg
            } else {
                slope_one[i]
            }
        })
        .collect();
    let pitch_inertia = quadratic_form(&model.mass, &rotation);
    RigidBody {
        mass,
        cg_core_x: cg,
        pitch_inertia,
        translation,
        rotation,
    }
}

fn mat_vec(a: &Triplets, v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for &(i, j, x) in a {
        out[i] += x * v[j];
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The first `n_modes` elastic free–free modes and the exact rigid-body modes.
pub fn free_free_modes(
    vehicle: &Vehicle,
    model: &BeamModel,
    n_modes: usize,
) -> Result<ModalBasis, StructureError> {
    let n = model.n_dof;
    if n_modes + 2 > n {
        return Err(StructureError::TooFewDofs {
            requested: n_modes,
            available: n.saturating_sub(2),
        });
    }
    let rigid = rigid_body(vehicle, model);
    // ε λ_max: how far the rounding of K + sM moves an eigenvalue, at most (see `shortest_element`).
    let rounding = f64::EPSILON * lambda_max_estimate(model);
    let shift = shift_for(vehicle, rounding);
    let pairs = lowest_modes(
        n,
        &model.stiffness,
        &model.mass,
        &[&rigid.translation, &rigid.rotation],
        shift,
        n_modes,
    )?;
    // With the rigid modes deflated, a further λ ≈ 0 is a mechanism. The factorization's rounding puts a
    // true zero within ε λ_max of zero (measured: 5e-5 … 3e-3 of it on RV-1); the mesh is never so fine
    // that this reaches a tenth of λ₁ (`shortest_element`), so a real mode is not taken for a zero.
    let zero_tolerance = rounding;
    let n_extra_zero = pairs
        .iter()
        .take_while(|(lambda, _)| *lambda < zero_tolerance)
        .count();
    if n_extra_zero > 0 {
        return Err(StructureError::Mechanism {
            found: 2 + n_extra_zero,
        });
    }
    basis_from_pairs(vehicle, model, rigid, pairs)
}

/// The modal basis from eigenpairs (λ, φ) of `model`'s elastic modes, increasing: each φ freed of its
/// rigid-body parts, M-normalized, sign-fixed and characterized.
pub(crate) fn basis_from_pairs(
    vehicle: &Vehicle,
    model: &BeamModel,
    rigid: RigidBody,
    pairs: Vec<(f64, Vec<f64>)>,
) -> Result<ModalBasis, StructureError> {
    let rigid_images: Vec<(&[f64], Vec<f64>)> = [&rigid.translation, &rigid.rotation]
        .into_iter()
        .map(|r| (r.as_slice(), mat_vec(&model.mass, r)))
        .collect();
    let (lambdas, shapes): (Vec<f64>, Vec<Vec<f64>>) = pairs
        .into_iter()
        .map(|(lambda, phi)| (lambda, without_rigid_part(&rigid_images, phi)))
        .unzip();
    let energies = body_energies(model, &shapes);
    // The norm comes from the bodies' shares, which add up to φᵀMφ (`BeamModel::body_mass`).
    let total = |r: usize| -> f64 { energies.iter().map(|e| e[r]).sum() };
    if let Some(r) = (0..shapes.len()).find(|&r| !(total(r).is_finite() && total(r) > 0.0)) {
        return Err(StructureError::Eigen {
            cause: format!(
                "elastic mode {} has no kinetic energy in the bodies' mass matrices, which must add \
                 up to the mass matrix",
                r + 1
            ),
        });
    }
    let modes = shapes
        .into_iter()
        .zip(lambdas)
        .enumerate()
        .map(|(r, (phi, lambda))| {
            let per_body: Vec<f64> = energies.iter().map(|e| e[r]).collect();
            finish_mode(vehicle, model, phi, lambda, &per_body)
        })
        .collect();
    Ok(ModalBasis { rigid, modes })
}

/// `φᵀ M_b φ` of every body b for every vector φ (`result[b][r]` for `shapes[r]`), in one pass over
/// each body's mass triplets with the vectors interleaved row by row, so that each triplet serves every
/// vector in a few SIMD operations (30 separate passes over the triplets were 15 % of a modal analysis).
/// The rows are padded to whole 4-lane chunks: with rows of 30 the loop was not vectorized (6.3 M of
/// a 137 M-instruction 30-mode solve, callgrind); each vector's sum is taken in the same order either way.
fn body_energies(model: &BeamModel, shapes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    const LANES: usize = 4;
    let k = shapes.len();
    let width = k.div_ceil(LANES) * LANES;
    let mut interleaved = vec![0.0; model.n_dof * width];
    for (r, phi) in shapes.iter().enumerate() {
        for (i, value) in phi.iter().enumerate() {
            interleaved[i * width + r] = *value;
        }
    }
    let row = |i: usize| interleaved[i * width..(i + 1) * width].chunks_exact(LANES);
    model
        .body_mass
        .iter()
        .map(|mass| {
            let mut energy = vec![0.0; width];
            for &(i, j, x) in mass {
                for ((e, a), b) in energy.chunks_exact_mut(LANES).zip(row(i)).zip(row(j)) {
                    for lane in 0..LANES {
                        e[lane] += x * a[lane] * b[lane];
                    }
                }
            }
            energy.truncate(k);
            energy
        })
        .collect()
}

/// φ with its components along the rigid vectors removed (`rigid_images` holds each rigid r with M r).
fn without_rigid_part(rigid_images: &[(&[f64], Vec<f64>)], mut phi: Vec<f64>) -> Vec<f64> {
    for (r, mr) in rigid_images {
        // the vectorized dot: 120 serial sums over every DOF were 1.5 % of a 30-mode solve
        let coef = crate::kernels::dot(&phi, mr) / crate::kernels::dot(r, mr);
        phi.iter_mut()
            .zip(r.iter())
            .for_each(|(p, ri)| *p -= coef * ri);
    }
    phi
}

/// max K_ii / M_ii: the order of the largest eigenvalue of the mesh (Rayleigh quotients of unit vectors).
fn lambda_max_estimate(model: &BeamModel) -> f64 {
    let mut k_diag = vec![0.0; model.n_dof];
    let mut m_diag = vec![0.0; model.n_dof];
    for &(i, j, v) in &model.stiffness {
        if i == j {
            k_diag[i] += v;
        }
    }
    for &(i, j, v) in &model.mass {
        if i == j {
            m_diag[i] += v;
        }
    }
    k_diag
        .iter()
        .zip(&m_diag)
        .filter(|(_, &m)| m > 0.0)
        .map(|(k, m)| k / m)
        .fold(0.0, f64::max)
}

/// The shift s of K + sM: a tenth of the estimate of λ₁ (below the first elastic eigenvalue, so that
/// shift-invert separates the low modes), but at least the rounding level `rounding` = ε λ_max, below
/// which s M is lost in the rounding of K and the factorization fails (measured on RV-1 at 300 elements
/// per metre: s = 8e-4 ε λ_max failed, 0.03 ε λ_max at 100 per metre succeeded).
fn shift_for(vehicle: &Vehicle, rounding: f64) -> f64 {
    (0.1 * first_eigenvalue_estimate(vehicle)).max(rounding)
}

/// M-normalize, fix the sign, and characterize. `body_energy[b]` is `φᵀ M_b φ` before normalization;
/// M is the sum of the bodies' M_b, so their sum is φᵀ M φ.
fn finish_mode(
    vehicle: &Vehicle,
    model: &BeamModel,
    mut phi: Vec<f64>,
    lambda: f64,
    body_energy: &[f64],
) -> ElasticMode {
    let total: f64 = body_energy.iter().sum();
    let norm = total.sqrt();
    phi.iter_mut().for_each(|p| *p /= norm);
    let w_max = max_lateral(model, &phi);
    if w_max.1 < 0.0 {
        phi.iter_mut().for_each(|p| *p = -*p);
    }
    let energy_share: Vec<f64> = body_energy.iter().map(|e| e / total).collect();
    let omega = lambda.max(0.0).sqrt();
    ElasticMode {
        angular_frequency: omega,
        frequency_hz: omega / (2.0 * std::f64::consts::PI),
        modal_mass: 1.0 / (w_max.0 * w_max.0),
        character: characterize(vehicle, model, &phi, &energy_share),
        energy_share,
        shape: phi,
    }
}

/// (largest |w| over every node of every body, its signed value).
fn max_lateral(model: &BeamModel, phi: &[f64]) -> (f64, f64) {
    let mut best = (0.0, 0.0);
    for mesh in &model.bodies {
        for [w, _] in &mesh.dofs {
            let v = eval_row(w, phi);
            if v.abs() > best.0 {
                best = (v.abs(), v);
            }
        }
    }
    best
}

/// Name a mode by where its kinetic energy is and, for boosters, their relative phase.
fn characterize(vehicle: &Vehicle, model: &BeamModel, phi: &[f64], share: &[f64]) -> ModeCharacter {
    let with_core = |lone: usize| -> f64 {
        // One booster: its phase against the core, at the core stations it spans.
        let mesh = &model.bodies[lone];
        mesh.nodes
            .iter()
            .zip(&mesh.dofs)
            .map(|(&x, d)| {
                let core_x = vehicle.bodies[lone].core_station(x);
                eval_row(&d[0], phi) * eval_row(&model.point_rows(0, core_x).0, phi)
            })
            .sum()
    };
    let with_each_other = |a: usize, b: usize| -> f64 {
        let (ma, mb) = (&model.bodies[a], &model.bodies[b]);
        if ma.nodes == mb.nodes {
            ma.dofs
                .iter()
                .zip(&mb.dofs)
                .map(|(da, db)| eval_row(&da[0], phi) * eval_row(&db[0], phi))
                .sum()
        } else {
            ma.nodes
                .iter()
                .map(|&x| {
                    eval_row(&model.point_rows(a, x).0, phi)
                        * eval_row(&model.point_rows(b, x).0, phi)
                })
                .sum()
        }
    };
    ModeCharacter::from_shares(
        share,
        model.kind == BeamModelKind::Single,
        |b| vehicle.bodies[b].name.clone(),
        with_core,
        with_each_other,
    )
}

impl ModalBasis {
    /// (station m, w, slope) of elastic mode `mode_idx` (0-based) at every node of body `b`.
    pub fn shape_at_nodes(
        &self,
        model: &BeamModel,
        mode_idx: usize,
        b: usize,
    ) -> Vec<(f64, f64, f64)> {
        let phi = &self.modes[mode_idx].shape;
        let mesh = &model.bodies[b];
        mesh.nodes
            .iter()
            .zip(&mesh.dofs)
            .map(|(&x, [w, th])| (x, eval_row(w, phi), eval_row(th, phi)))
            .collect()
    }
}
