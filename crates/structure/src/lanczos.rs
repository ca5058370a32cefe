//! Shift-invert Lanczos for the lowest elastic modes of K φ = λ M φ, with the exact rigid-body modes
//! deflated.
//!
//! Written here rather than taken from faer's partial eigensolver because the iteration must run in the
//! M-inner product and stay M-orthogonal to the two exact rigid-body vectors: then the rigid modes are
//! never approximated (they are exact by construction) and only elastic modes are returned. The sparse
//! Cholesky factorization of A = K + s M (s > 0, so A is positive definite although K is singular) is
//! faer's.
//!
//! The operator A⁻¹M is self-adjoint in the M-inner product with eigenvalues θ = 1/(λ + s); Lanczos with
//! full reorthogonalization builds an M-orthonormal basis V with Vᵀ M A⁻¹ M V = T tridiagonal, whose
//! largest Ritz values converge to the lowest λ. A Ritz pair (θ, V y) has residual ‖A⁻¹Mφ − θφ‖_M =
//! |β_m y_m| exactly; it is accepted below [`RITZ_TOLERANCE`] θ.

use crate::assembly::{StructureError, Triplets};
use crate::kernels::dot;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

/// Relative residual of accepted Ritz pairs; the eigenvalue error is of order its square.
const RITZ_TOLERANCE: f64 = 1e-11;

/// Compressed sparse rows for fast products.
struct Csr {
    row_start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    fn new(n: usize, triplets: &Triplets) -> Csr {
        let mut sorted: Vec<(usize, usize, f64)> = triplets.clone();
        sorted.sort_by_key(|t| (t.0, t.1));
        let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(sorted.len());
        for (i, j, v) in sorted {
            match merged.last_mut() {
                Some(last) if (last.0, last.1) == (i, j) => last.2 += v,
                _ => merged.push((i, j, v)),
            }
        }
        let mut row_start = vec![0; n + 1];
        for &(i, _, _) in &merged {
            row_start[i + 1] += 1;
        }
        for i in 0..n {
            row_start[i + 1] += row_start[i];
        }
        Csr {
            row_start,
            col: merged.iter().map(|t| t.1).collect(),
            val: merged.iter().map(|t| t.2).collect(),
        }
    }

    fn apply(&self, v: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let range = self.row_start[i]..self.row_start[i + 1];
            *o = self.col[range.clone()]
                .iter()
                .zip(&self.val[range])
                .map(|(&j, &a)| a * v[j])
                .sum();
        }
    }
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(yi, xi)| *yi += alpha * xi);
}

/// The `n_wanted` lowest eigenpairs (λ ascending, φ M-normalized) of K φ = λ M φ in the M-orthogonal
/// complement of `deflate` (exact null vectors of K). `shift` > 0 is s in A = K + s M.
pub fn lowest_modes(
    n: usize,
    stiffness: &Triplets,
    mass: &Triplets,
    deflate: &[&[f64]],
    shift: f64,
    n_wanted: usize,
) -> Result<Vec<(f64, Vec<f64>)>, StructureError> {
    let m_op = Csr::new(n, mass);
    let entries: Vec<Triplet<usize, usize, f64>> = stiffness
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .chain(mass.iter().map(|&(i, j, v)| Triplet::new(i, j, shift * v)))
        .collect();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries).map_err(|e| {
        StructureError::Eigen {
            cause: format!("cannot assemble K + sM: {e:?}"),
        }
    })?;
    let llt = a
        .sp_cholesky(Side::Lower)
        .map_err(|e| StructureError::Eigen {
            cause: format!(
                "K + {shift:.3e} M is not positive definite ({e:?}): the mass matrix is singular"
            ),
        })?;
    let solve = |rhs: &[f64]| -> Vec<f64> {
        let mut x = Mat::from_fn(n, 1, |i, _| rhs[i]);
        llt.solve_in_place(x.as_mut());
        (0..n).map(|i| x[(i, 0)]).collect()
    };
    // M-orthonormal deflation vectors and their M-images.
    let mut basis: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for d in deflate {
        let mut md = vec![0.0; n];
        m_op.apply(d, &mut md);
        let norm = dot(d, &md).sqrt();
        basis.push((
            d.iter().map(|x| x / norm).collect(),
            md.iter().map(|x| x / norm).collect(),
        ));
    }
    let n_deflated = basis.len();
    let max_dim = n - n_deflated;
    // One pass of classical Gram–Schmidt in the M-inner product against every basis vector. In a Lanczos
    // step it follows the three-term recurrence, which has already removed w's large components along the
    // last two vectors, so one full pass keeps the basis M-orthonormal to round-off (Paige's analysis; the
    // tests check ΦᵀMΦ = I to 1e-9 and every residual).
    let orthogonalize = |w: &mut Vec<f64>, basis: &[(Vec<f64>, Vec<f64>)]| {
        for (v, mv) in basis {
            let c = dot(mv, w);
            axpy(-c, v, w);
        }
    };
    // A deterministic start vector rich in every mode.
    let mut w: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i as f64 + 1.0) * 0.618_033_988_75).fract())
        .collect();
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut mw = vec![0.0; n];
    // The start vector has large rigid components: two passes remove them to round-off.
    orthogonalize(&mut w, &basis);
    orthogonalize(&mut w, &basis);
    m_op.apply(&w, &mut mw);
    let norm = dot(&w, &mw).sqrt();
    let mut next: Option<(Vec<f64>, Vec<f64>)> = Some((
        w.iter().map(|x| x / norm).collect(),
        mw.iter().map(|x| x / norm).collect(),
    ));
    // Shift-invert separates the low modes strongly: k + 16 Lanczos vectors usually converge k of them.
    let mut target_dim = (n_wanted + 16).min(max_dim);
    loop {
        while basis.len() - n_deflated < target_dim {
            let Some((v, mv)) = next.take() else { break };
            let mut w = solve(&mv);
            let a_j = dot(&mv, &w);
            // The three-term recurrence, then the full pass.
            axpy(-a_j, &v, &mut w);
            if let (Some(b_prev), Some((v_prev, _))) =
                (beta.last(), basis.get(n_deflated..).and_then(|b| b.last()))
            {
                axpy(-b_prev, v_prev, &mut w);
            }
            basis.push((v, mv));
            alpha.push(a_j);
            orthogonalize(&mut w, &basis);
            m_op.apply(&w, &mut mw);
            let b_j = dot(&w, &mw).max(0.0).sqrt();
            // An invariant subspace: the Krylov space is exhausted and its Ritz pairs are exact.
            if b_j <= 1e-14 * a_j.abs() {
                break;
            }
            beta.push(b_j);
            next = Some((
                w.iter().map(|x| x / b_j).collect(),
                mw.iter().map(|x| x / b_j).collect(),
            ));
        }
        let m = alpha.len();
        let t = Mat::from_fn(m, m, |i, j| {
            if i == j {
                alpha[i]
            } else if i == j + 1 || j == i + 1 {
                beta[i.min(j)]
            } else {
                0.0
            }
        });
        let evd = t
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| StructureError::Eigen {
                cause: format!("tridiagonal eigensolver failed ({e:?})"),
            })?;
        let (s, y) = (evd.S(), evd.U());
        let beta_m = if next.is_some() { beta[m - 1] } else { 0.0 };
        let n_found = n_wanted.min(m);
        let converged = (0..n_found).all(|r| {
            let col = m - 1 - r;
            (beta_m * y[(m - 1, col)]).abs() <= RITZ_TOLERANCE * s[col]
        });
        if converged || next.is_none() || m >= max_dim {
            if n_found < n_wanted {
                return Err(StructureError::TooFewDofs {
                    requested: n_wanted,
                    available: n_found,
                });
            }
            return Ok((0..n_wanted)
                .map(|r| {
                    let col = m - 1 - r;
                    let mut phi = vec![0.0; n];
                    for (k, (v, _)) in basis[n_deflated..].iter().enumerate() {
                        axpy(y[(k, col)], v, &mut phi);
                    }
                    (1.0 / s[col] - shift, phi)
                })
                .collect());
        }
        target_dim = (m + n_wanted / 2 + 8).min(max_dim);
    }
}
