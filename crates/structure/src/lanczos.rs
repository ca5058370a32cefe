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
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::linalg::LltError;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

/// Relative residual of accepted Ritz pairs; the eigenvalue error is of order its square.
const RITZ_TOLERANCE: f64 = 1e-11;

/// A second Gram–Schmidt pass is made when the first leaves less than this fraction of the vector's
/// M-norm (the Daniel–Gragg–Kaufman–Stewart criterion, 1/√2, as ARPACK uses it): only then can the
/// cancellation have left components along the basis above round-off.
const DGKS_RATIO: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A sparse symmetric matrix from (row, col, value) triplets, duplicates summed.
fn sparse(
    n: usize,
    entries: &[Triplet<usize, usize, f64>],
) -> Result<SparseColMat<usize, f64>, StructureError> {
    SparseColMat::try_new_from_triplets(n, n, entries).map_err(|e| StructureError::Eigen {
        cause: format!("cannot assemble a sparse matrix: {e:?}"),
    })
}

fn column(v: &[f64]) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(v, v.len(), 1)
}

fn column_mut(v: &mut [f64]) -> MatMut<'_, f64> {
    let n = v.len();
    MatMut::from_column_major_slice_mut(v, n, 1)
}

/// `out = M v` for a symmetric M: M's rows are its columns, so each entry of `out` is one dot product
/// over a column (a gather, in the column's stored order, as faer's transposed product sums it).
fn apply(matrix: &SparseColMat<usize, f64>, v: &[f64], out: &mut [f64]) {
    let m = matrix.as_ref();
    for (j, o) in out.iter_mut().enumerate() {
        *o = m
            .row_idx_of_col_raw(j)
            .iter()
            .zip(m.val_of_col(j))
            .fold(0.0, |acc, (&i, &x)| acc + v[i] * x);
    }
}

/// The sparse Cholesky factor of A = K + s M with the workspace of its solves, allocated once: each
/// Lanczos step solves with it and allocates nothing.
struct Factor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    par: Par,
    workspace: MemBuffer,
}

impl Factor {
    /// Factors `a` (lower triangle read), as `SparseColMat::sp_cholesky` does (AMD ordering, default
    /// parameters, the global parallelism).
    fn new(a: &SparseColMat<usize, f64>) -> Result<Factor, LltError> {
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )?;
        let par = faer::get_global_parallelism();
        let mut values = vec![0.0; symbolic.len_val()];
        symbolic.factorize_numeric_llt::<f64>(
            &mut values,
            a.as_ref(),
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut MemBuffer::try_new(
                symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
            )?),
            Default::default(),
        )?;
        let workspace = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(1, par))?;
        Ok(Factor {
            symbolic,
            values,
            par,
            workspace,
        })
    }

    /// `x ← A⁻¹ x`.
    fn solve_in_place(&mut self, x: &mut [f64]) {
        LltRef::<'_, usize, f64>::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            column_mut(x),
            self.par,
            MemStack::new(&mut self.workspace),
        );
    }
}

/// M-orthonormal vectors V and their images M V, each stored as the columns of one column-major block,
/// so that projecting a vector out of all of them is two matrix–vector products over contiguous memory.
struct Basis {
    n: usize,
    vectors: Vec<f64>,
    images: Vec<f64>,
    /// Room for the coefficients `(M V)ᵀ w` of [`Basis::project_out`].
    coefficients: Vec<f64>,
}

impl Basis {
    fn with_capacity(n: usize, columns: usize) -> Basis {
        Basis {
            n,
            vectors: Vec::with_capacity(n * columns),
            images: Vec::with_capacity(n * columns),
            coefficients: Vec::with_capacity(columns),
        }
    }

    fn len(&self) -> usize {
        self.vectors.len() / self.n
    }

    /// Appends `v` with its image `mv = M v`.
    fn push(&mut self, v: &[f64], mv: &[f64]) {
        self.vectors.extend_from_slice(v);
        self.images.extend_from_slice(mv);
    }

    fn vector(&self, k: usize) -> &[f64] {
        &self.vectors[k * self.n..(k + 1) * self.n]
    }

    /// Vectors `first ..` as an `n × (len − first)` matrix.
    fn vectors_from(&self, first: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.vectors[first * self.n..], self.n, self.len() - first)
    }

    /// One classical Gram–Schmidt pass in the M-inner product, `w ← w − V (M V)ᵀ w`; returns the squared
    /// M-norm of the part removed, `‖(M V)ᵀ w‖²` (V is M-orthonormal).
    fn project_out(&mut self, w: &mut [f64]) -> f64 {
        let k = self.len();
        self.coefficients.resize(k, 0.0);
        let images = MatRef::from_column_major_slice(&self.images, self.n, k);
        let vectors = MatRef::from_column_major_slice(&self.vectors, self.n, k);
        matmul(
            column_mut(&mut self.coefficients),
            Accum::Replace,
            images.transpose(),
            column(w),
            1.0,
            Par::Seq,
        );
        matmul(
            column_mut(w),
            Accum::Add,
            vectors,
            column(&self.coefficients),
            -1.0,
            Par::Seq,
        );
        self.coefficients.iter().map(|c| c * c).sum()
    }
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
    let mass_entries: Vec<Triplet<usize, usize, f64>> = mass
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .collect();
    let m_op = sparse(n, &mass_entries)?;
    let a_entries: Vec<Triplet<usize, usize, f64>> = stiffness
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .chain(mass.iter().map(|&(i, j, v)| Triplet::new(i, j, shift * v)))
        .collect();
    let mut factor = Factor::new(&sparse(n, &a_entries)?).map_err(|e| StructureError::Eigen {
        cause: format!(
            "K + {shift:.3e} M is not positive definite ({e:?}): the mass matrix is singular, or s M is lost in the rounding of K"
        ),
    })?;
    // Shift-invert separates the low modes strongly: k + 16 Lanczos vectors usually converge k of them.
    let mut target_dim = (n_wanted + 16).min(n - deflate.len());
    // M-orthonormal deflation vectors first; room for the first round and a few checks after it.
    let mut basis = Basis::with_capacity(n, deflate.len() + target_dim + 16);
    // The step's vectors, allocated once: v with M v, and the next direction w with M w.
    let (mut v, mut mv) = (vec![0.0; n], vec![0.0; n]);
    let mut mw = vec![0.0; n];
    for d in deflate {
        apply(&m_op, d, &mut mw);
        let norm = dot(d, &mw).sqrt();
        scaled(d, norm, &mut v);
        scaled(&mw, norm, &mut mv);
        basis.push(&v, &mv);
    }
    let n_deflated = basis.len();
    let max_dim = n - n_deflated;
    // A deterministic start vector rich in every mode. It has large rigid components: two passes remove
    // them to round-off.
    let mut w: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i as f64 + 1.0) * 0.618_033_988_75).fract())
        .collect();
    basis.project_out(&mut w);
    basis.project_out(&mut w);
    apply(&m_op, &w, &mut mw);
    let norm = dot(&w, &mw).sqrt();
    scaled(&w, norm, &mut v);
    scaled(&mw, norm, &mut mv);
    // Whether (v, M v) holds a next Lanczos vector (not when the Krylov space is exhausted).
    let mut has_next = true;
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    loop {
        while has_next && basis.len() - n_deflated < target_dim {
            w.copy_from_slice(&mv);
            factor.solve_in_place(&mut w);
            let a_j = dot(&mv, &w);
            // The three-term recurrence, then a full pass against every basis vector. The recurrence has
            // already removed w's large components along the last two vectors, so one classical pass
            // keeps the basis M-orthonormal to round-off (Paige's analysis), and the DGKS test adds a
            // second where cancellation was severe (the tests check ΦᵀMΦ = I to 1e-9 and every
            // residual).
            axpy(-a_j, &v, &mut w);
            if let Some(&b_prev) = beta.last() {
                let v_prev = basis.vector(basis.len() - 1);
                axpy(-b_prev, v_prev, &mut w);
            }
            basis.push(&v, &mv);
            alpha.push(a_j);
            let b_j = reorthogonalized_norm(&mut basis, &m_op, &mut w, &mut mw)?;
            // An invariant subspace: the Krylov space is exhausted and its Ritz pairs are exact.
            if b_j <= 1e-14 * a_j.abs() {
                has_next = false;
                break;
            }
            beta.push(b_j);
            scaled(&w, b_j, &mut v);
            scaled(&mw, b_j, &mut mv);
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
        let beta_m = if has_next { beta[m - 1] } else { 0.0 };
        let n_found = n_wanted.min(m);
        let converged = (0..n_found).all(|r| {
            let col = m - 1 - r;
            (beta_m * y[(m - 1, col)]).abs() <= RITZ_TOLERANCE * s[col]
        });
        if converged || !has_next || m >= max_dim {
            if n_found < n_wanted {
                return Err(StructureError::TooFewDofs {
                    requested: n_wanted,
                    available: n_found,
                });
            }
            // Ritz vectors V y for the largest θ (lowest λ), as one matrix product.
            let wanted = Mat::from_fn(m, n_wanted, |k, r| y[(k, m - 1 - r)]);
            let mut phi = Mat::<f64>::zeros(n, n_wanted);
            matmul(
                phi.as_mut(),
                Accum::Replace,
                basis.vectors_from(n_deflated),
                wanted.as_ref(),
                1.0,
                Par::Seq,
            );
            return Ok((0..n_wanted)
                .map(|r| (1.0 / s[m - 1 - r] - shift, phi.col_as_slice(r).to_vec()))
                .collect());
        }
        // Converged pairs come a few per step from here on: check again soon rather than overshoot.
        target_dim = (m + (n_wanted / 8).max(4)).min(max_dim);
    }
}

/// Projects `w` out of the basis (one pass, a second by the DGKS test, as ARPACK) and returns its
/// M-norm, with `mw = M w` updated. When even the second pass removes more than half of what is left,
/// w lies in the basis's span to round-off: the norm is 0 (an invariant subspace).
fn reorthogonalized_norm(
    basis: &mut Basis,
    m_op: &SparseColMat<usize, f64>,
    w: &mut [f64],
    mw: &mut [f64],
) -> Result<f64, StructureError> {
    for _ in 0..2 {
        let removed = basis.project_out(w);
        apply(m_op, w, mw);
        let squared = dot(w, mw);
        if !(squared.is_finite() && removed.is_finite()) {
            return Err(StructureError::Eigen {
                cause: "a Lanczos vector is not finite (the factorization of K + sM overflowed)"
                    .into(),
            });
        }
        let norm = squared.max(0.0).sqrt();
        // the M-norm before the pass is √(norm² + removed) (Pythagoras in the M-inner product)
        if norm >= DGKS_RATIO * (norm * norm + removed).sqrt() {
            return Ok(norm);
        }
    }
    Ok(0.0)
}

/// `out = x / divisor`.
fn scaled(x: &[f64], divisor: f64, out: &mut [f64]) {
    out.iter_mut().zip(x).for_each(|(o, xi)| *o = xi / divisor);
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(yi, xi)| *yi += alpha * xi);
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::sparse::linalg::matmul::sparse_dense_matmul;

    /// A symmetric positive definite sparse matrix with duplicate entries, as an assembly makes it:
    /// overlapping 4 × 4 element blocks along a chain, plus a few long-range couplings.
    fn assembled(n: usize) -> Vec<Triplet<usize, usize, f64>> {
        let value = |k: usize| ((k as f64 + 1.0) * 0.618_033_988_75).fract() - 0.5;
        let mut entries = Vec::new();
        for e in 0..(n - 2) / 2 {
            let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            for (a, &i) in dofs.iter().enumerate() {
                for (b, &j) in dofs.iter().enumerate() {
                    let v = if a == b {
                        4.0
                    } else {
                        value(e * 16 + a.min(b) * 4 + a.max(b))
                    };
                    entries.push(Triplet::new(i, j, v));
                }
            }
        }
        for (i, j) in [(0, n - 1), (3, n / 2), (n / 3, n - 2)] {
            entries.push(Triplet::new(i, j, 0.1));
            entries.push(Triplet::new(j, i, 0.1));
            entries.push(Triplet::new(i, i, 0.2));
            entries.push(Triplet::new(j, j, 0.2));
        }
        entries
    }

    /// The gather and the allocation-free factor must give faer's own results bit for bit (the modes of
    /// before are kept exactly, not to a tolerance).
    #[test]
    fn gather_and_factor_equal_faers_products_bit_for_bit() {
        let n = 202;
        let a = sparse(n, &assembled(n)).expect("valid triplets");
        let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut ours = vec![0.0; n];
        apply(&a, &v, &mut ours);
        let mut faers = vec![0.0; n];
        sparse_dense_matmul(
            column_mut(&mut faers),
            Accum::Replace,
            a.as_ref().transpose(),
            column(&v),
            1.0,
            Par::Seq,
        );
        assert!(ours
            .iter()
            .zip(&faers)
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        let mut factor = Factor::new(&a).expect("positive definite");
        let llt = a.sp_cholesky(Side::Lower).expect("positive definite");
        for _ in 0..2 {
            let mut x = v.clone();
            factor.solve_in_place(&mut x);
            let mut y = v.clone();
            llt.solve_in_place(column_mut(&mut y));
            assert!(x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()));
            // and it solves: A x = v to round-off (‖A‖ ≈ 6, cond(A) small)
            apply(&a, &x, &mut ours);
            let residual = ours
                .iter()
                .zip(&v)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(residual < 1e-12, "residual {residual:e}");
        }
    }
}
