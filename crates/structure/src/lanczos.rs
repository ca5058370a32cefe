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
use crate::pencil::Pencil;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::{LltError, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};

/// Relative residual of accepted Ritz pairs; the eigenvalue error is of order its square.
const RITZ_TOLERANCE: f64 = 1e-11;

/// A second Gram–Schmidt pass is made when the first leaves less than this fraction of the vector's
/// M-norm (the Daniel–Gragg–Kaufman–Stewart criterion, 1/√2, as ARPACK uses it): only then can the
/// cancellation have left components along the basis above round-off.
const DGKS_RATIO: f64 = std::f64::consts::FRAC_1_SQRT_2;

fn column(v: &[f64]) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(v, v.len(), 1)
}

fn column_mut(v: &mut [f64]) -> MatMut<'_, f64> {
    let n = v.len();
    MatMut::from_column_major_slice_mut(v, n, 1)
}

/// The sparse Cholesky factor L Lᵀ = P A Pᵀ of A = K + s M (faer's AMD ordering and simplicial
/// factorization), with the workspace of its solves allocated once: each Lanczos step solves with it
/// and allocates nothing.
///
/// The solves are written here rather than called through faer's `LltRef::solve_in_place_with_conj`:
/// on RV-1 at 20 elements per metre L has 4.1 entries per column, and faer's general triangular solves
/// (several right-hand sides, conjugation, a copy for the permutation) took 750 k instructions per
/// solve, 41 M of a 157 M-instruction 30-mode solve (callgrind); the two loops below do the same
/// arithmetic in the same order (the diagonal's reciprocals, the transposed sums from the last entry),
/// so the solution is faer's bit for bit.
///
/// The forward solve runs over L's rows (each y_i summed in a register from the entries to its left, in
/// increasing column, the order in which the column-oriented loop subtracts them, so the same bits):
/// the column-oriented loop's store per entry made it 2 instructions per entry longer (callgrind).
struct Factor {
    /// L below its diagonal, column after column: (row, value) pairs, `counts[j]` of them for column j.
    below: Vec<(usize, f64)>,
    counts: Vec<usize>,
    /// The same entries row after row, columns increasing: (column, value), `row_counts[i]` for row i.
    by_row: Vec<(usize, f64)>,
    row_counts: Vec<usize>,
    /// 1 / L_jj.
    inverse_diagonal: Vec<f64>,
    /// Row i of P x is x[perm[i]].
    perm: Vec<usize>,
    /// P x during a solve.
    permuted: Vec<f64>,
}

impl Factor {
    /// Factors the pencil's A = K + sM (lower triangle read).
    fn new(pencil: &Pencil) -> Result<Factor, LltError> {
        let n = pencil.n();
        let (col_ptr, row_idx) = pencil.pattern();
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx),
            pencil.shifted(),
        );
        // Simplicial always: a beam's factor has a few entries per column, where supernodes do not pay.
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)?;
        let par = Par::Seq;
        let mut values = vec![0.0; symbolic.len_val()];
        symbolic.factorize_numeric_llt::<f64>(
            &mut values,
            a,
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut MemBuffer::try_new(
                symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
            )?),
            Default::default(),
        )?;
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            unreachable!("the factorization is forced simplicial")
        };
        let factor = simplicial.factor();
        let (l_ptr, l_row) = (factor.col_ptr(), factor.row_idx());
        let mut below = Vec::with_capacity(values.len() - n);
        for range in l_ptr.windows(2) {
            below.extend(
                l_row[range[0] + 1..range[1]]
                    .iter()
                    .copied()
                    .zip(values[range[0] + 1..range[1]].iter().copied()),
            );
        }
        let counts: Vec<usize> = l_ptr.windows(2).map(|r| r[1] - r[0] - 1).collect();
        let (by_row, row_counts) = rows_of(n, &below, &counts);
        let perm = match symbolic.perm() {
            Some(perm) => perm.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Ok(Factor {
            below,
            counts,
            by_row,
            row_counts,
            inverse_diagonal: l_ptr[..n].iter().map(|&p| 1.0 / values[p]).collect(),
            perm,
            permuted: vec![0.0; n],
        })
    }

    /// `x = A⁻¹ b`: y = P b, L z = y, Lᵀ u = z, x = Pᵀ u. Not inlined: inside the Lanczos loop its
    /// loops ran out of registers (23 instructions per entry of both loops against 19 on its own,
    /// callgrind).
    #[inline(never)]
    fn solve(&mut self, b: &[f64], x: &mut [f64]) {
        let y = &mut self.permuted;
        // Each row's or column's entries split off the front (forward) or the back (transposed) of the
        // rest: one bounds check per row or column rather than a slice's three.
        let mut rest = &self.by_row[..];
        for (i, ((&count, inv), &p)) in self
            .row_counts
            .iter()
            .zip(&self.inverse_diagonal)
            .zip(&self.perm)
            .enumerate()
        {
            let (row, tail) = rest.split_at(count);
            rest = tail;
            // (P b)_i less the entries to its left, in increasing column
            let sum = row.iter().fold(b[p], |acc, &(j, l)| acc - l * y[j]);
            y[i] = sum * inv;
        }
        let mut rest = &self.below[..];
        for (j, ((&count, inv), &p)) in self
            .counts
            .iter()
            .zip(&self.inverse_diagonal)
            .zip(&self.perm)
            .enumerate()
            .rev()
        {
            let (head, column) = rest.split_at(rest.len() - count);
            rest = head;
            // summed from the last entry, then taken from y_j, as faer's transposed solve does
            let sum = column.iter().rev().fold(0.0, |acc, &(i, l)| acc + l * y[i]);
            y[j] = (y[j] - sum) * inv;
            x[p] = y[j];
        }
    }
}

/// L's strict lower part by rows from `below` by columns (`counts[j]` entries of column j): (column,
/// value) pairs, columns increasing within each row, and each row's count.
fn rows_of(n: usize, below: &[(usize, f64)], counts: &[usize]) -> (Vec<(usize, f64)>, Vec<usize>) {
    let mut row_counts = vec![0usize; n];
    for &(i, _) in below {
        row_counts[i] += 1;
    }
    let mut next = Vec::with_capacity(n);
    let mut start = 0;
    for &c in &row_counts {
        next.push(start);
        start += c;
    }
    let mut by_row = vec![(0, 0.0); below.len()];
    let mut rest = below;
    for (j, &count) in counts.iter().enumerate() {
        let (column, tail) = rest.split_at(count);
        rest = tail;
        for &(i, l) in column {
            by_row[next[i]] = (j, l);
            next[i] += 1;
        }
    }
    (by_row, row_counts)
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

    /// Appends `v / divisor` with its image `mv / divisor` (`mv = M v`), written straight into the
    /// blocks (a copy of each new vector was 4.1 M of 137 M instructions of a 30-mode solve).
    fn push_scaled(&mut self, v: &[f64], mv: &[f64], divisor: f64) {
        self.vectors.extend(v.iter().map(|x| x / divisor));
        self.images.extend(mv.iter().map(|x| x / divisor));
    }

    fn vector(&self, k: usize) -> &[f64] {
        &self.vectors[k * self.n..(k + 1) * self.n]
    }

    fn image(&self, k: usize) -> &[f64] {
        &self.images[k * self.n..(k + 1) * self.n]
    }

    /// Vectors `first .. first + count` as an `n × count` matrix.
    fn vectors_range(&self, first: usize, count: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(
            &self.vectors[first * self.n..(first + count) * self.n],
            self.n,
            count,
        )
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
    let pencil = Pencil::new(n, stiffness, mass, shift);
    let mut factor = Factor::new(&pencil).map_err(|e| StructureError::Eigen {
        cause: format!(
            "K + {shift:.3e} M is not positive definite ({e:?}): the mass matrix is singular, or s M is lost in the rounding of K"
        ),
    })?;
    // Shift-invert separates the low modes strongly: k + 16 Lanczos vectors usually converge k of them.
    let mut target_dim = (n_wanted + 16).min(n - deflate.len());
    // M-orthonormal deflation vectors first; room for the first round and a few checks after it.
    let mut basis = Basis::with_capacity(n, deflate.len() + target_dim + 16);
    // The step's vectors, allocated once: the next direction w with M w. The Lanczos vector v_j of a
    // step and M v_j are the basis's last column, written there when w is normalized.
    let mut mw = vec![0.0; n];
    for d in deflate {
        pencil.mass_times(d, &mut mw);
        let norm = dot(d, &mw).sqrt();
        basis.push_scaled(d, &mw, norm);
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
    pencil.mass_times(&w, &mut mw);
    let norm = dot(&w, &mw).sqrt();
    basis.push_scaled(&w, &mw, norm);
    // Whether the basis's last column holds a next Lanczos vector (not when the Krylov space is
    // exhausted); the basis holds n_deflated + alpha.len() vectors, and that one more.
    let mut has_next = true;
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    loop {
        while has_next && alpha.len() < target_dim {
            let j = basis.len() - 1;
            factor.solve(basis.image(j), &mut w);
            let a_j = dot(basis.image(j), &w);
            // The three-term recurrence, then a full pass against every basis vector. The recurrence has
            // already removed w's large components along the last two vectors, so one classical pass
            // keeps the basis M-orthonormal to round-off (Paige's analysis), and the DGKS test adds a
            // second where cancellation was severe (the tests check ΦᵀMΦ = I to 1e-9 and every
            // residual).
            axpy(-a_j, basis.vector(j), &mut w);
            if let Some(&b_prev) = beta.last() {
                axpy(-b_prev, basis.vector(j - 1), &mut w);
            }
            alpha.push(a_j);
            let b_j = reorthogonalized_norm(&mut basis, &pencil, &mut w, &mut mw)?;
            // An invariant subspace: the Krylov space is exhausted and its Ritz pairs are exact.
            if b_j <= 1e-14 * a_j.abs() {
                has_next = false;
                break;
            }
            beta.push(b_j);
            basis.push_scaled(&w, &mw, b_j);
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
                basis.vectors_range(n_deflated, m),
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
    pencil: &Pencil,
    w: &mut [f64],
    mw: &mut [f64],
) -> Result<f64, StructureError> {
    for _ in 0..2 {
        let removed = basis.project_out(w);
        pencil.mass_times(w, mw);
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

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(yi, xi)| *yi += alpha * xi);
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};

    /// A symmetric positive definite stiffness with duplicate entries, as an assembly makes it:
    /// overlapping 4 × 4 element blocks along a chain (diagonal 4, couplings within ±0.5, so diagonally
    /// dominant), plus a few long-range couplings that make the fill-reducing order not the identity.
    fn assembled(n: usize) -> Triplets {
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
                    entries.push((i, j, v));
                }
            }
        }
        for (i, j) in [(0, n - 1), (3, n / 2), (n / 3, n - 2)] {
            entries.extend([(i, j, 0.1), (j, i, 0.1), (i, i, 0.2), (j, j, 0.2)]);
        }
        entries
    }

    /// The hand-written permuted solves invert K + sM: the residual of A x = b is round-off (‖A‖ ≈ 10,
    /// A diagonally dominant, so cond(A) is small and 1e-12 is far above ε ‖A‖ ‖x‖), twice over the same
    /// workspace, with a fill-reducing permutation that is not the identity.
    #[test]
    fn the_factor_solves_k_plus_s_m_through_its_permutation() {
        let n = 202;
        let stiffness = assembled(n);
        let mass: Triplets = (0..n).map(|i| (i, i, 1.0 + 0.01 * i as f64)).collect();
        let shift = 0.5;
        let pencil = Pencil::new(n, &stiffness, &mass, shift);
        let mut factor = Factor::new(&pencil).expect("positive definite");
        assert!(factor.perm.iter().enumerate().any(|(i, &p)| i != p));
        for phase in [0.37, 1.1] {
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * phase).sin()).collect();
            let mut x = vec![0.0; n];
            factor.solve(&b, &mut x);
            let mut residual = b.clone();
            for &(i, j, v) in &stiffness {
                residual[i] -= v * x[j];
            }
            for &(i, j, v) in &mass {
                residual[i] -= shift * v * x[j];
            }
            let largest = residual.iter().fold(0.0_f64, |r, e| r.max(e.abs()));
            assert!(largest < 1e-12, "residual {largest:e}");
            // and it is faer's own factorization and solve of faer's K + sM, bit for bit
            let entries: Vec<Triplet<usize, usize, f64>> = stiffness
                .iter()
                .map(|&(i, j, v)| Triplet::new(i, j, v))
                .chain(mass.iter().map(|&(i, j, v)| Triplet::new(i, j, shift * v)))
                .collect();
            let faers = SparseColMat::try_new_from_triplets(n, n, &entries).expect("valid");
            assert_eq!(faers.val(), pencil.shifted());
            let mut y = b.clone();
            faers
                .sp_cholesky(Side::Lower)
                .expect("positive definite")
                .solve_in_place(column_mut(&mut y));
            assert!(x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
    }
}
