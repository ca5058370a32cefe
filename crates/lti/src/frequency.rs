//! Frequency response through a Hessenberg reduction, adaptive grids and resonance peaks.

use faer::Mat;
use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::{LtiError, Pole, StateSpace};

/// One input-to-output channel `G(s) = c (sI − A)⁻¹ b + d`, balanced by a diagonal of powers of two
/// (`Ã = D⁻¹AD`, `b̃ = D⁻¹b`, `c̃ = cD`, exact in floating point; see [`balance`]) and reduced once to
/// upper Hessenberg form `Ã = Q H Qᵀ` (Householder, nalgebra), so that each evaluation costs O(n_states²).
///
/// Evaluation is Gaussian elimination with partial pivoting of the Hessenberg matrix `sI − H`,
/// bordered by the row `cQ`: the Schur complement gives `cQ (sI − H)⁻¹ Qᵀb` without storing factors.
#[derive(Clone, Debug, PartialEq)]
pub struct Siso {
    n_states: usize,
    /// Hᵀ, `n_states × n_states`: column j holds row j of H, contiguous for the elimination's row
    /// reads; entries of H below the subdiagonal are not read.
    hessenberg_rows: Mat<f64>,
    /// `Qᵀ D⁻¹ b`, `n_states`.
    input: Vec<f64>,
    /// `c D Q`, `n_states`.
    output: Vec<f64>,
    feedthrough: f64,
    /// The same channel in modal form, when the balanced A has a full set of eigenvectors.
    modal: Option<ModalForm>,
}

/// `G(s) = d + Σ_k r_k / (s − λ_k)` from one eigendecomposition `Ã = V Λ W` of the balanced A
/// (W = V⁻¹ by LU): residues `r_k = (c̃V)_k (Wb̃)_k`, and the weights of the rounding estimate of
/// [`Siso::modal_transfer`] (M the bound on |W R| of [`residual_coupling`]).
#[derive(Clone, Debug, PartialEq)]
struct ModalForm {
    /// λ_k (1/s).
    eigenvalues: Vec<Complex64>,
    /// r_k (units of the channel, times 1/s).
    residues: Vec<Complex64>,
    /// `n ε |r_k| + δr_k + |(c̃V)_k| φ_k`: the summation's rounding, the residue's rounding and what
    /// using W for V⁻¹ adds; divided by |s − λ_k| in the estimate.
    term_errors: Vec<f64>,
    /// |(c̃V)_k|.
    output_moduli: Vec<f64>,
    /// |(Wb̃)_k|.
    input_moduli: Vec<f64>,
    /// Per row j of M: (‖w_j‖, Σ_k M_jk); per column k: (‖ρ_k‖ bound, max_j M_jk).
    row_weights: WeightPairs,
    column_weights: WeightPairs,
    /// The eigenvectors of A itself (not balanced): right `D v_k`, column k, and left `w_k D⁻¹`, row k.
    right_vectors: DMatrix<Complex64>,
    left_vectors: DMatrix<Complex64>,
}

/// Two weights per eigenvalue of the modal form (see [`ModalForm`]'s `row_weights`, `column_weights`).
type WeightPairs = Vec<(f64, f64)>;

/// Largest estimated relative rounding error of a modal evaluation that [`Siso::transfer`] accepts;
/// above it, the Hessenberg solve is used instead.
pub const MODAL_TOLERANCE: f64 = 1e-8;

/// The channel from input `input_idx` to output `output_idx` of `sys`, ready for evaluation.
pub fn siso(sys: &StateSpace, input_idx: usize, output_idx: usize) -> Result<Siso, LtiError> {
    check_index("input", input_idx, sys.n_inputs())?;
    check_index("output", output_idx, sys.n_outputs())?;
    let n = sys.n_states();
    let feedthrough = sys.d()[(output_idx, input_idx)];
    if n == 0 {
        return Ok(Siso {
            n_states: 0,
            hessenberg_rows: Mat::zeros(0, 0),
            input: Vec::new(),
            output: Vec::new(),
            feedthrough,
            modal: None,
        });
    }
    let mut a = DMatrix::from_fn(n, n, |row, col| sys.a()[(row, col)]);
    let scale = balance(&mut a);
    let b = DMatrix::from_fn(n, 1, |row, _| sys.b()[(row, input_idx)] / scale[row]);
    let c = DMatrix::from_fn(1, n, |_, col| sys.c()[(output_idx, col)] * scale[col]);
    let modal = modal_form(&a, &b, &c, &scale);
    let (q, h) = a.hessenberg().unpack();
    let input = (q.transpose() * b).iter().copied().collect();
    let output = (c * q).iter().copied().collect();
    let hessenberg_rows = Mat::from_fn(n, n, |i, j| h[(j, i)]);
    Ok(Siso {
        n_states: n,
        hessenberg_rows,
        input,
        output,
        feedthrough,
        modal,
    })
}

/// The modal form of the balanced channel `(ã, b̃, c̃)`, or None when the eigendecomposition fails or
/// V is singular (a defective A).
fn modal_form(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    scale: &[f64],
) -> Option<ModalForm> {
    let n = a.nrows();
    let eigen = faer::Mat::from_fn(n, n, |row, col| a[(row, col)])
        .eigen()
        .ok()?;
    let vectors = eigen.U();
    let v = DMatrix::from_fn(n, n, |row, col| vectors[(row, col)]);
    let w = v.clone().lu().try_inverse()?;
    let values = eigen.S().column_vector();
    let eigenvalues: Vec<Complex64> = (0..n).map(|k| values[k]).collect();
    let b = b.map(|x| Complex64::new(x, 0.0));
    let c = c.map(|x| Complex64::new(x, 0.0));
    let (cv, wb) = (&c * &v, &w * &b);
    let residues: Vec<Complex64> = (0..n).map(|k| cv[k] * wb[k]).collect();
    // γ bounds the relative rounding of a length-(n + 2) complex dot product (2(n + 2) u, u = ε/2,
    // covers the √2 of complex multiplication; Higham, *Accuracy and Stability of Numerical
    // Algorithms*, 2nd ed., §3.1 and §3.6).
    let gamma = (n + 2) as f64 * f64::EPSILON;
    let abs = |m: &DMatrix<Complex64>| m.map(|z| modulus(&z));
    let (v_abs, w_abs) = (abs(&v), abs(&w));
    let (b_abs, c_abs) = (abs(&b), abs(&c));
    let (cv_rounding, wb_rounding) = (&c_abs * &v_abs, &w_abs * &b_abs);
    // W as an inverse: WV = I + F, |F − fl(WV − I)| ≤ γ |W||V|; φ_k = Σ_j |F_kj| |(Wb̃)_j| bounds
    // the k-th entry of F W b̃, what using W for V⁻¹ adds to (Wb̃)_k.
    let mut identity_error = &w * &v;
    for k in 0..n {
        identity_error[(k, k)] -= Complex64::new(1.0, 0.0);
    }
    let inverse_error = abs(&identity_error) + (&w_abs * &v_abs) * gamma;
    let phi = &inverse_error * abs(&wb);
    let (row_weights, column_weights) = residual_coupling(a, &v, &w, &eigenvalues, gamma);
    let form = ModalForm {
        term_errors: (0..n)
            .map(|k| {
                n as f64 * f64::EPSILON * residues[k].norm()
                    + gamma * (cv_rounding[k] * wb[k].norm() + cv[k].norm() * wb_rounding[k])
                    + cv[k].norm() * phi[k]
            })
            .collect(),
        output_moduli: cv.iter().map(|z| z.norm()).collect(),
        input_moduli: wb.iter().map(|z| z.norm()).collect(),
        row_weights,
        column_weights,
        right_vectors: DMatrix::from_fn(n, n, |i, k| v[(i, k)] * scale[i]),
        left_vectors: DMatrix::from_fn(n, n, |k, i| w[(k, i)] / scale[i]),
        eigenvalues,
        residues,
    };
    let finite = |z: &Complex64| z.re.is_finite() && z.im.is_finite();
    let pairs = form.row_weights.iter().chain(&form.column_weights);
    let finite_pairs = pairs.flat_map(|&(x, y)| [x, y]).all(f64::is_finite);
    (form.residues.iter().all(finite)
        && form.term_errors.iter().all(|x| x.is_finite())
        && finite_pairs)
        .then_some(form)
}

/// The eigenpairs' residuals `R = ÃV − VΛ` seen through W: `M_jk ≥ |w_j ρ_k|` (ρ_k the k-th column of R,
/// computed in compensated arithmetic, plus its rounding bound), summarized for the estimate's O(n)
/// bounds: per row j (‖w_j‖, Σ_k M_jk), per column k (‖ρ_k‖ bound, max_j M_jk).
///
/// `G − G_modal = −c̃(sI − Ã)⁻¹ R (sI − Λ)⁻¹ W b̃` exactly (for W = V⁻¹), whose first-order part is
/// `−Σ_jk u_j (W R)_jk t_k` with `u_j = (c̃V)_j/(s − λ_j)`, `t_k = (Wb̃)_k/(s − λ_k)`: the diagonal is each
/// eigenvalue's error, the rest the eigenvectors'. A residual computed in working precision would be
/// all rounding (`γ|Ã||v_k|`, large where a slow pole's vector meets stiff rows); the compensated one
/// is accurate to `2u|ρ_k| + 2γ²(|Ã||v_k| + |λ_k||v_k|)` (Ogita, Rump and Oishi 2005, *Accurate sum
/// and dot product*, SIAM J. Sci. Comput. 26, Dot2).
fn residual_coupling(
    a: &DMatrix<f64>,
    v: &DMatrix<Complex64>,
    w: &DMatrix<Complex64>,
    eigenvalues: &[Complex64],
    gamma: f64,
) -> (WeightPairs, WeightPairs) {
    let n = a.nrows();
    let v_abs = v.map(|z| modulus(&z));
    let magnitude = a.abs() * &v_abs;
    let mut residual = DMatrix::from_element(n, n, Complex64::new(0.0, 0.0));
    let mut rounding = DMatrix::zeros(n, n);
    for k in 0..n {
        let lambda = eigenvalues[k];
        let (re, im) = compensated_residual(a, &v.as_slice()[k * n..(k + 1) * n], lambda);
        for i in 0..n {
            residual[(i, k)] = Complex64::new(re[i], im[i]);
            rounding[(i, k)] = f64::EPSILON * modulus(&residual[(i, k)])
                + 2.0 * gamma * gamma * (magnitude[(i, k)] + modulus(&lambda) * v_abs[(i, k)]);
        }
    }
    let w_abs = w.map(|z| modulus(&z));
    let residual_abs = residual.map(|z| modulus(&z));
    let coupling =
        (w * &residual).map(|z| modulus(&z)) + &w_abs * (residual_abs * gamma + &rounding);
    let rows = (0..n)
        .map(|j| (w.row(j).norm(), coupling.row(j).sum()))
        .collect();
    let columns = (0..n)
        .map(|k| {
            (
                residual.column(k).norm() + rounding.column(k).norm(),
                coupling.column(k).max(),
            )
        })
        .collect();
    (rows, columns)
}

/// `Ãv − λv` (real and imaginary parts) in twice the working precision, rounded once per entry: Dot2 of
/// Ogita, Rump and Oishi 2005 for each row, run over the columns of Ã so that the rows vectorize (each
/// product split exactly by a fused multiply-add, each sum by Knuth's TwoSum).
fn compensated_residual(
    a: &DMatrix<f64>,
    v: &[Complex64],
    lambda: Complex64,
) -> (Vec<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut sums = [vec![0.0; n], vec![0.0; n]];
    let mut corrections = [vec![0.0; n], vec![0.0; n]];
    let columns = a.as_slice().chunks_exact(n);
    // Column j of Ã times v_j, then the diagonal terms −λ v (re: −λ_re v_re + λ_im v_im; im: −λ_re v_im − λ_im v_re).
    let terms = columns.zip(v).map(|(column, z)| (column, [z.re, z.im]));
    for (column, weights) in terms {
        for part in 0..2 {
            accumulate(
                &mut sums[part],
                &mut corrections[part],
                column,
                weights[part],
            );
        }
    }
    let (v_re, v_im): (Vec<f64>, Vec<f64>) = v.iter().map(|z| (z.re, z.im)).unzip();
    let diagonal = [
        [(&v_re, -lambda.re), (&v_im, lambda.im)],
        [(&v_im, -lambda.re), (&v_re, -lambda.im)],
    ];
    for (part, pairs) in diagonal.into_iter().enumerate() {
        for (values, weight) in pairs {
            accumulate(&mut sums[part], &mut corrections[part], values, weight);
        }
    }
    let [re, im] = [0, 1].map(|part| {
        sums[part]
            .iter()
            .zip(&corrections[part])
            .map(|(sum, correction)| sum + correction)
            .collect()
    });
    (re, im)
}

/// One step of Dot2 on every row: `sums + corrections ← (sums + corrections) + values · weight`.
#[inline(always)]
fn accumulate(sums: &mut [f64], corrections: &mut [f64], values: &[f64], weight: f64) {
    for ((sum, correction), &x) in sums.iter_mut().zip(corrections.iter_mut()).zip(values) {
        let product = x * weight;
        let product_error = x.mul_add(weight, -product);
        let total = *sum + product;
        let virtual_sum = total - product;
        let sum_error = (*sum - virtual_sum) + (product - (total - virtual_sum));
        *sum = total;
        *correction += sum_error + product_error;
    }
}

/// |z| as `√(re² + im²)`, without `hypot`'s guard against overflow: for the rounding estimate only,
/// where an overflow gives an infinite weight and so refuses the modal form.
fn modulus(z: &Complex64) -> f64 {
    z.norm_sqr().sqrt()
}

/// Balances `a` in place to `D⁻¹ a D` and returns the diagonal of D: powers of two chosen so that each
/// state's row and column (off the diagonal, 1-norms) are within a factor of 2 of each other
/// (Parlett and Reinsch 1969, *Balancing a matrix for calculation of eigenvalues and eigenvectors*,
/// Numer. Math. 13; the scaling step of LAPACK's `dgebal`, without its permutations).
///
/// Multiplying by a power of two is exact, so the balanced realization has the same transfer function
/// to the last bit; what changes is the rounding of what follows. A mechanical model with position and
/// velocity states has ‖A‖ ≈ ω_max² (the stiffness block); balancing scales each velocity state by
/// about 1/ω, so ‖D⁻¹AD‖ ≈ ω_max and the Hessenberg solve's backward error `ε‖A‖` shrinks by ω_max.
pub(crate) fn balance(a: &mut DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut scale = vec![1.0; n];
    let mut converged = false;
    while !converged {
        converged = true;
        for state in 0..n {
            let others = || (0..n).filter(move |&other| other != state);
            let column: f64 = others().map(|other| a[(other, state)].abs()).sum();
            let row: f64 = others().map(|other| a[(state, other)].abs()).sum();
            if column == 0.0 || row == 0.0 {
                continue;
            }
            let factor = power_of_two_balancing(column, row);
            // Scale only when it cuts the row and column sum by 5 % (dgebal's test), so it terminates.
            if (column * factor + row / factor) < 0.95 * (column + row) {
                converged = false;
                scale[state] *= factor;
                a.row_mut(state).iter_mut().for_each(|v| *v /= factor);
                a.column_mut(state).iter_mut().for_each(|v| *v *= factor);
            }
        }
    }
    scale
}

/// The power of two f with `row/2 ≤ column·f² < 2·row`: the column is multiplied by f, the row divided.
fn power_of_two_balancing(mut column: f64, row: f64) -> f64 {
    let mut factor = 1.0;
    while column < 0.5 * row {
        factor *= 2.0;
        column *= 4.0;
    }
    while column >= 2.0 * row {
        factor *= 0.5;
        column *= 0.25;
    }
    factor
}

/// `G(jω)` of one channel at each frequency (rad/s, finite, ≥ 0), in order: `C (jωI − A)⁻¹ B + D`
/// for column `input_idx` of B and D and row `output_idx` of C and D.
///
/// One Hessenberg reduction (O(n³)), then O(n²) per frequency.
pub fn frequency_response(
    sys: &StateSpace,
    input_idx: usize,
    output_idx: usize,
    omegas: &[f64],
) -> Result<Vec<Complex64>, LtiError> {
    let channel = siso(sys, input_idx, output_idx)?;
    omegas
        .iter()
        .map(|&omega| channel.response(omega))
        .collect()
}

impl Siso {
    /// Number of states of the channel's realization.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// The feedthrough `d = G(∞)`.
    pub fn feedthrough(&self) -> f64 {
        self.feedthrough
    }

    /// The poles of the realization from the modal form's eigendecomposition (of the balanced A), in
    /// the order of [`crate::poles`], each with its left eigenvector (row k of V⁻¹ in the states of A,
    /// so that `w_k v_k = 1` for the eigenvector before [`Pole::eigenvector`]'s normalization), or None
    /// without a modal form. They equal [`crate::poles`]'s to the eigensolver's rounding (that of the
    /// balanced A, which is the smaller).
    pub fn eigenpairs(&self) -> Option<Vec<(Pole, Vec<Complex64>)>> {
        let form = self.modal.as_ref()?;
        let mut pairs: Vec<(Pole, Vec<Complex64>)> = form
            .eigenvalues
            .iter()
            .enumerate()
            .map(|(k, &lambda)| {
                let right = form.right_vectors.column(k).iter().copied().collect();
                let left = form.left_vectors.row(k).iter().copied().collect();
                (crate::poles::pole_from(lambda, right), left)
            })
            .collect();
        pairs.sort_by(|first, second| crate::poles::order(&first.0, &second.0));
        Some(pairs)
    }

    /// `G(jω)` at ω (rad/s, finite, ≥ 0).
    pub fn response(&self, omega: f64) -> Result<Complex64, LtiError> {
        if !(omega.is_finite() && omega >= 0.0) {
            return Err(LtiError::InvalidFrequency { value: omega });
        }
        self.transfer(Complex64::new(0.0, omega))
    }

    /// `G(s)` at a complex s (finite real and imaginary parts, 1/s): the modal form's value where its
    /// estimated relative rounding error is at most [`MODAL_TOLERANCE`], else the Hessenberg solve's.
    ///
    /// Errors with [`LtiError::FrequencyAtPole`] when `sI − A` is exactly singular or the value
    /// overflows.
    pub fn transfer(&self, s: Complex64) -> Result<Complex64, LtiError> {
        check_finite(s)?;
        if let Some(value) = self.modal_transfer(s) {
            if value.estimated_error <= MODAL_TOLERANCE * value.value.norm() {
                return Ok(value.value);
            }
        }
        self.hessenberg_transfer(s)
    }

    /// `G(s)` by the Hessenberg solve alone (O(n²), backward stable), for any finite s.
    ///
    /// Errors with [`LtiError::FrequencyAtPole`] when `sI − A` is exactly singular or the value
    /// overflows.
    pub fn hessenberg_transfer(&self, s: Complex64) -> Result<Complex64, LtiError> {
        check_finite(s)?;
        let value = if self.n_states == 0 {
            Some(Complex64::new(self.feedthrough, 0.0))
        } else {
            pulp::Arch::new().dispatch(Eliminate { channel: self, s })
        };
        match value {
            Some(value) if value.re.is_finite() && value.im.is_finite() => Ok(value),
            _ => Err(LtiError::FrequencyAtPole { re: s.re, im: s.im }),
        }
    }

    /// `G(s)` from the modal form (O(n)) with its estimated rounding error, or None when there is no
    /// modal form or the value is not finite. The estimate is a first-order bound in ε, a posteriori
    /// from the computed eigendecomposition (g_k = |s − λ_k|, u_j = |(c̃V)_j|/g_j, t_k = |(Wb̃)_k|/g_k):
    /// `Σ_k (n ε |r_k| + δr_k + |(c̃V)_k| φ_k)/g_k` (the summation's and the residues' rounding, and
    /// what using the computed W for V⁻¹ adds, φ from WV − I) plus `Σ_jk u_j M_jk t_k`, the eigenpairs'
    /// residuals (see `residual_coupling`), bounded in O(n) by the least of
    /// `(Σ_j u_j ‖w_j‖)(Σ_k t_k ‖ρ_k‖)`, `(Σ_j u_j)(Σ_k t_k max_j M_jk)` and `(max_k t_k)(Σ_j u_j Σ_k M_jk)`.
    /// It is large where terms cancel (slow poles seen far from them) and close to ill-conditioned
    /// poles; [`Siso::transfer`] then falls back to the Hessenberg solve.
    pub fn modal_transfer(&self, s: Complex64) -> Option<ModalValue> {
        let form = self.modal.as_ref()?;
        let mut value = Complex64::new(self.feedthrough, 0.0);
        let mut terms = 0.0;
        let (mut u_norms, mut t_norms, mut u_sum, mut t_maxes, mut u_rows, mut t_max) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0_f64);
        for k in 0..form.eigenvalues.len() {
            let distance = s - form.eigenvalues[k];
            let inverse_gap = distance.norm_sqr().sqrt().recip();
            value += form.residues[k] / distance;
            terms += form.term_errors[k] * inverse_gap;
            let (u, t) = (
                form.output_moduli[k] * inverse_gap,
                form.input_moduli[k] * inverse_gap,
            );
            let ((w_norm, row_sum), (rho_norm, column_max)) =
                (form.row_weights[k], form.column_weights[k]);
            u_norms += u * w_norm;
            t_norms += t * rho_norm;
            u_sum += u;
            t_maxes += t * column_max;
            u_rows += u * row_sum;
            t_max = t_max.max(t);
        }
        let coupling = (u_norms * t_norms).min(u_sum * t_maxes).min(t_max * u_rows);
        let estimated_error = terms + coupling;
        (value.re.is_finite() && value.im.is_finite() && estimated_error.is_finite()).then_some(
            ModalValue {
                value,
                estimated_error,
            },
        )
    }

    /// `G(s)` by bordered elimination, or None at an exactly singular pivot. Rows are kept as
    /// separate real and imaginary parts so that the row updates vectorize; the three rows share one
    /// allocation.
    #[inline(always)]
    fn eliminate(&self, s: Complex64) -> Option<Complex64> {
        let n = self.n_states;
        let mut scratch = vec![0.0; 6 * n];
        let (pivot_re, rest) = scratch.split_at_mut(n);
        let (pivot_im, rest) = rest.split_at_mut(n);
        let (next_re, rest) = rest.split_at_mut(n);
        let (next_im, rest) = rest.split_at_mut(n);
        let (border_re, border_im) = rest.split_at_mut(n);
        border_re.copy_from_slice(&self.output);
        let mut pivot = SplitRow::new(pivot_re, pivot_im);
        let mut next = SplitRow::new(next_re, next_im);
        let mut border = SplitRow::new(border_re, border_im);
        self.fill_row(0, s, &mut pivot);
        for k in 0..n {
            if k + 1 < n {
                self.fill_row(k + 1, s, &mut next);
                if next.entry(k).l1_norm() > pivot.entry(k).l1_norm() {
                    std::mem::swap(&mut pivot, &mut next);
                }
                let pivot_value = pivot.entry(k);
                if pivot_value == Complex64::new(0.0, 0.0) {
                    return None;
                }
                next.subtract(next.entry(k) / pivot_value, &pivot, k + 1);
                border.subtract(border.entry(k) / pivot_value, &pivot, k + 1);
                std::mem::swap(&mut pivot, &mut next);
            } else {
                let pivot_value = pivot.entry(k);
                if pivot_value == Complex64::new(0.0, 0.0) {
                    return None;
                }
                border.rhs -= border.entry(k) / pivot_value * pivot.rhs;
            }
        }
        Some(Complex64::new(self.feedthrough, 0.0) - border.rhs)
    }

    /// Row `row_idx` of `sI − H` with right-hand side `(Qᵀb)_row`; only columns ≥ `row_idx − 1`
    /// are written (the others are never read).
    #[inline(always)]
    fn fill_row(&self, row_idx: usize, s: Complex64, row: &mut SplitRow<'_>) {
        let first = row_idx.saturating_sub(1);
        let h_row = &self.hessenberg_rows.col_as_slice(row_idx)[first..];
        for ((re, im), h) in row.re[first..]
            .iter_mut()
            .zip(&mut row.im[first..])
            .zip(h_row)
        {
            *re = -h;
            *im = 0.0;
        }
        row.re[row_idx] += s.re;
        row.im[row_idx] += s.im;
        row.rhs = Complex64::new(self.input[row_idx], 0.0);
    }
}

/// A modal evaluation of `G(s)` with its estimated rounding error (see [`Siso::modal_transfer`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalValue {
    /// `G(s)`.
    pub value: Complex64,
    /// Estimated absolute rounding error of `value`.
    pub estimated_error: f64,
}

/// [`Siso::eliminate`] compiled for the SIMD instruction set found at run time.
struct Eliminate<'a> {
    channel: &'a Siso,
    s: Complex64,
}

impl pulp::WithSimd for Eliminate<'_> {
    type Output = Option<Complex64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Option<Complex64> {
        self.channel.eliminate(self.s)
    }
}

/// A complex row with its right-hand side, real and imaginary parts stored apart (borrowed from the
/// elimination's scratch).
struct SplitRow<'a> {
    re: &'a mut [f64],
    im: &'a mut [f64],
    rhs: Complex64,
}

impl<'a> SplitRow<'a> {
    fn new(re: &'a mut [f64], im: &'a mut [f64]) -> SplitRow<'a> {
        SplitRow {
            re,
            im,
            rhs: Complex64::new(0.0, 0.0),
        }
    }

    #[inline(always)]
    fn entry(&self, col: usize) -> Complex64 {
        Complex64::new(self.re[col], self.im[col])
    }

    /// `self −= factor·other` over columns `from ..` and on the right-hand side.
    #[inline(always)]
    fn subtract(&mut self, factor: Complex64, other: &SplitRow<'_>, from: usize) {
        let (f_re, f_im) = (factor.re, factor.im);
        for (((re, im), o_re), o_im) in self.re[from..]
            .iter_mut()
            .zip(&mut self.im[from..])
            .zip(&other.re[from..])
            .zip(&other.im[from..])
        {
            *re = f_im.mul_add(*o_im, (-f_re).mul_add(*o_re, *re));
            *im = (-f_im).mul_add(*o_re, (-f_re).mul_add(*o_im, *im));
        }
        self.rhs -= factor * other.rhs;
    }
}

/// Damping ratio below which a pole counts as lightly damped and gets grid points around it.
pub const LIGHT_DAMPING_RATIO: f64 = 0.2;

/// Points placed around each lightly damped pole by [`adaptive_grid`].
pub const POINTS_PER_POLE: usize = 16;

/// A frequency grid (rad/s, strictly increasing, within `[w_min, w_max]`, at most `n_points`):
/// log-spaced points plus, around each pole with `im > 0` and `|ζ| < LIGHT_DAMPING_RATIO`,
/// `POINTS_PER_POLE` points `ω = im + σ·sinh(u)` with u evenly spaced in `±asinh(20)` and
/// `σ = max(|re|, 10⁻⁴ im)`: half the half-power bandwidth `2ζω_n`, so points lie within 20
/// half-bandwidths, densest (spacing ≈ σ/2) at the peak, and never exactly on an undamped pole.
///
/// When poles would take more than half of the budget, each gets fewer (even) points.
pub fn adaptive_grid(
    poles: &[Pole],
    w_min: f64,
    w_max: f64,
    n_points: usize,
) -> Result<Vec<f64>, LtiError> {
    if !(w_min.is_finite() && w_min > 0.0) {
        return Err(LtiError::InvalidFrequency { value: w_min });
    }
    if !(w_max.is_finite() && w_max > w_min) || n_points < 2 {
        return Err(LtiError::InvalidGrid {
            index: 1,
            value: w_max,
            previous: w_min,
        });
    }
    let light: Vec<&Pole> = poles.iter().filter(|pole| is_light(pole)).collect();
    let per_pole = if light.is_empty() {
        0
    } else {
        (POINTS_PER_POLE.min(n_points / 2 / light.len())) & !1
    };
    let n_base = n_points - per_pole * light.len();
    let ratio = (w_max / w_min).ln();
    let mut grid: Vec<f64> = (0..n_base)
        .map(|idx| w_min * (ratio * idx as f64 / (n_base - 1) as f64).exp())
        .collect();
    grid[n_base - 1] = w_max;
    for pole in light {
        grid.extend(points_around(pole, per_pole));
    }
    grid.retain(|&omega| (w_min..=w_max).contains(&omega));
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    Ok(grid)
}

/// Whether a pole is oscillatory and lightly damped (see [`LIGHT_DAMPING_RATIO`]).
pub(crate) fn is_light(pole: &Pole) -> bool {
    pole.im > 0.0 && pole.damping_ratio.abs() < LIGHT_DAMPING_RATIO
}

/// `n` points `im + σ sinh(u)` around a pole (see [`adaptive_grid`]); n even keeps them off `im`.
pub(crate) fn points_around(pole: &Pole, n: usize) -> impl Iterator<Item = f64> + '_ {
    let sigma = pole.re.abs().max(1e-4 * pole.im);
    let reach = 20.0_f64.asinh();
    (0..n).map(move |idx| {
        let u = -reach + 2.0 * reach * idx as f64 / (n - 1) as f64;
        pole.im + sigma * u.sinh()
    })
}

/// The largest gain of a response near one oscillatory pole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResonancePeak {
    /// Frequency of the peak (rad/s).
    pub omega: f64,
    /// The response there (units of the channel).
    pub response: Complex64,
    /// `20 log10 |response|` (dB).
    pub gain_db: f64,
    /// `arg response` in degrees, in (−180, 180].
    pub phase_deg: f64,
}

/// Finds the peak of `|G(jω)|` within 5 half-bandwidths `σ = max(|re|, 10⁻⁴ im)` of `pole.im`:
/// 41 samples, then Brent's search (parabolic steps safeguarded by golden sections) between the
/// neighbours of the best sample until that bracket is at most [`PEAK_TOLERANCE`]` · im` wide.
///
/// For a loop transfer function this is the bending- or slosh-mode peak: a mode is gain-stabilized
/// when `gain_db` is below the required attenuation (e.g. −6 dB), otherwise phase-stabilized, and
/// then its distance from −180° (`phase_deg + 180` wrapped) is what keeps it stable.
pub fn resonance_peak(
    response: impl Fn(f64) -> Result<Complex64, LtiError>,
    pole: &Pole,
) -> Result<ResonancePeak, LtiError> {
    resonance_peak_within(response, pole, 0.0, f64::INFINITY)
}

/// As [`resonance_peak`], with the search window also kept inside `[low_limit, high_limit]` (rad/s):
/// the caller passes the midpoints to the neighbouring modes' frequencies, so that a mode a few per cent
/// from a stronger one does not report that neighbour's peak. When the mode itself is not seen by the
/// loop the result is the largest gain in its window, an upper bound of its contribution.
pub fn resonance_peak_within(
    response: impl Fn(f64) -> Result<Complex64, LtiError>,
    pole: &Pole,
    low_limit: f64,
    high_limit: f64,
) -> Result<ResonancePeak, LtiError> {
    if !(pole.im > 0.0 && pole.im.is_finite()) {
        return Err(LtiError::PoleNotOscillatory {
            re: pole.re,
            im: pole.im,
        });
    }
    let sigma = pole.re.abs().max(1e-4 * pole.im);
    let low = (pole.im - 5.0 * sigma)
        .max(0.5 * pole.im)
        .max(low_limit.min(pole.im));
    let high = (pole.im + 5.0 * sigma).min(high_limit.max(pole.im));
    const N_SAMPLES: usize = 41;
    let sample = |idx: usize| low + (high - low) * idx as f64 / (N_SAMPLES - 1) as f64;
    let mut best_idx = 0;
    let mut best_value = Complex64::new(f64::NEG_INFINITY, 0.0);
    let mut best_gain = f64::NEG_INFINITY;
    for idx in 0..N_SAMPLES {
        let value = response(sample(idx))?;
        if value.norm() > best_gain {
            best_gain = value.norm();
            best_value = value;
            best_idx = idx;
        }
    }
    let left = sample(best_idx.saturating_sub(1));
    let right = sample((best_idx + 1).min(N_SAMPLES - 1));
    let (omega, value) = brent_maximum(
        &response,
        (left, right),
        (sample(best_idx), best_value),
        0.25 * PEAK_TOLERANCE * pole.im,
    )?;
    Ok(ResonancePeak {
        omega,
        response: value,
        gain_db: 20.0 * value.norm().log10(),
        phase_deg: value.arg().to_degrees(),
    })
}

/// Width of the bracket at which [`resonance_peak`] stops, relative to the pole's frequency.
pub const PEAK_TOLERANCE: f64 = 1e-10;

/// The maximum of `|response|` on `[low, high]` by Brent's method (R. P. Brent, *Algorithms for
/// Minimization without Derivatives*, 1973, ch. 5, procedure `localmin`), from the point `start`
/// inside with its value: it stops when the bracket around the best point is at most `4 · tol` wide
/// (tol rad/s) and returns that point with its response.
fn brent_maximum(
    response: &impl Fn(f64) -> Result<Complex64, LtiError>,
    (mut low, mut high): (f64, f64),
    (start, start_value): (f64, Complex64),
    tol: f64,
) -> Result<(f64, Complex64), LtiError> {
    let golden = 0.5 * (3.0 - 5.0_f64.sqrt());
    // Brent minimizes; f = −|G|. x is the best point, w the second best, v the previous w.
    let (mut x, mut x_value) = (start, start_value);
    let (mut f_x, mut f_w, mut f_v) = (
        -start_value.norm(),
        -start_value.norm(),
        -start_value.norm(),
    );
    let (mut w, mut v) = (start, start);
    let (mut step, mut previous_step) = (0.0_f64, 0.0_f64);
    loop {
        let middle = 0.5 * (low + high);
        if (x - middle).abs() <= 2.0 * tol - 0.5 * (high - low) {
            return Ok((x, x_value));
        }
        let toward_far_end = if x < middle { high - x } else { low - x };
        let mut golden_step = true;
        if previous_step.abs() > tol {
            let r = (x - w) * (f_x - f_v);
            let q = (x - v) * (f_x - f_w);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let older_step = previous_step;
            previous_step = step;
            if p.abs() < (0.5 * q * older_step).abs() && p > q * (low - x) && p < q * (high - x) {
                step = p / q;
                let u = x + step;
                if u - low < 2.0 * tol || high - u < 2.0 * tol {
                    step = tol.copysign(middle - x);
                }
                golden_step = false;
            }
        }
        if golden_step {
            previous_step = toward_far_end;
            step = golden * previous_step;
        }
        let u = if step.abs() >= tol {
            x + step
        } else {
            x + tol.copysign(step)
        };
        let u_value = response(u)?;
        let f_u = -u_value.norm();
        if f_u <= f_x {
            if u < x {
                high = x;
            } else {
                low = x;
            }
            (v, f_v) = (w, f_w);
            (w, f_w) = (x, f_x);
            (x, f_x, x_value) = (u, f_u, u_value);
        } else {
            if u < x {
                low = u;
            } else {
                high = u;
            }
            if f_u <= f_w || w == x {
                (v, f_v) = (w, f_w);
                (w, f_w) = (u, f_u);
            } else if f_u <= f_v || v == x || v == w {
                (v, f_v) = (u, f_u);
            }
        }
    }
}

fn check_finite(s: Complex64) -> Result<(), LtiError> {
    match [s.re, s.im].into_iter().find(|part| !part.is_finite()) {
        Some(part) => Err(LtiError::InvalidFrequency { value: part }),
        None => Ok(()),
    }
}

fn check_index(what: &'static str, index: usize, len: usize) -> Result<(), LtiError> {
    if index < len {
        Ok(())
    } else {
        Err(LtiError::IndexOutOfRange { what, index, len })
    }
}
