//! Exact discretization (zero- and first-order hold) and simulation.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use nalgebra::DMatrix;

use crate::{LtiError, StateSpace};

/// The exact sampled-data equivalents of a [`StateSpace`] at step `dt`.
///
/// With `Φ = e^{A dt}`, `P₀ = ∫₀^dt e^{Aσ} dσ B` and `P₁ = ∫₀^dt e^{A(dt−σ)} (σ/dt) dσ B`:
/// - zero-order hold (u constant over a step): `x_{k+1} = Φ x_k + Γ_zoh u_k` with `Γ_zoh = P₀`;
/// - first-order hold (u linear between samples):
///   `x_{k+1} = Φ x_k + Γ_current u_k + Γ_next u_{k+1}` with `Γ_current = P₀ − P₁`, `Γ_next = P₁`;
/// - in both, `y_k = C x_k + D u_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    /// The step (s).
    pub dt: f64,
    /// State transition `Φ = e^{A dt}`, `n_states × n_states`.
    pub phi: Mat<f64>,
    /// Zero-order-hold input matrix `P₀`, `n_states × n_inputs`.
    pub gamma_zoh: Mat<f64>,
    /// First-order-hold weight of `u_k`, `P₀ − P₁`, `n_states × n_inputs`.
    pub gamma_foh_current: Mat<f64>,
    /// First-order-hold weight of `u_{k+1}`, `P₁`, `n_states × n_inputs`.
    pub gamma_foh_next: Mat<f64>,
    /// Output matrix C, `n_outputs × n_states`.
    pub c: Mat<f64>,
    /// Feedthrough D, `n_outputs × n_inputs`.
    pub d: Mat<f64>,
}

/// Samples of a simulated response at `t_k = k·dt`, `k = 0 … n_samples − 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeResponse {
    /// Sample times (s), `n_samples`.
    pub t: Vec<f64>,
    /// States, `n_states × n_samples`: column k is `x(t_k)`.
    pub states: Mat<f64>,
    /// Outputs, `n_outputs × n_samples`: column k is `y(t_k)`.
    pub outputs: Mat<f64>,
}

/// Discretizes exactly with one matrix exponential of the augmented matrix
///
/// ```text
///        ⎡ A·dt  B·dt  0 ⎤          ⎡ Φ  P₀  P₁ ⎤
///  exp(  ⎢  0     0    I ⎥ )    =   ⎢ 0  I   I  ⎥
///        ⎣  0     0    0 ⎦          ⎣ 0  0   I  ⎦
/// ```
///
/// (size `n_states + 2 n_inputs`), computed by nalgebra's scaling-and-squaring Padé approximant
/// (Higham 2005, backward error near ε). `dt` in s, finite and > 0.
pub fn discretize(sys: &StateSpace, dt: f64) -> Result<Discrete, LtiError> {
    sys.validate()?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(LtiError::InvalidTimeStep { dt });
    }
    let (n, m) = (sys.n_states(), sys.n_inputs());
    let size = n + 2 * m;
    let mut augmented = DMatrix::<f64>::zeros(size, size);
    for row in 0..n {
        for col in 0..n {
            augmented[(row, col)] = sys.a[(row, col)] * dt;
        }
        for col in 0..m {
            augmented[(row, n + col)] = sys.b[(row, col)] * dt;
        }
    }
    for idx in 0..m {
        augmented[(n + idx, n + m + idx)] = 1.0;
    }
    let exponential = if size == 0 {
        augmented
    } else {
        augmented.exp()
    };
    if exponential.iter().any(|value| !value.is_finite()) {
        return Err(LtiError::Overflow {
            what: "transition matrix",
            step: 0,
            dt,
        });
    }
    let block = |row0: usize, col0: usize, rows: usize, cols: usize| {
        Mat::from_fn(rows, cols, |row, col| exponential[(row0 + row, col0 + col)])
    };
    let gamma_zoh = block(0, n, n, m);
    let gamma_foh_next = block(0, n + m, n, m);
    let gamma_foh_current = &gamma_zoh - &gamma_foh_next;
    Ok(Discrete {
        dt,
        phi: block(0, 0, n, n),
        gamma_zoh,
        gamma_foh_current,
        gamma_foh_next,
        c: sys.c.clone(),
        d: sys.d.clone(),
    })
}

/// Simulates from `x(0) = x0` with inputs sampled at `t_k = k·dt` and linear in between
/// (first-order hold): exact, apart from round-off, for piecewise-linear inputs.
///
/// `inputs[k]` is `u(t_k)` (length `n_inputs`); the response has `inputs.len()` samples.
/// A step input applied at t = 0 is exact when `inputs[0]` already holds the step value.
pub fn simulate(
    sys: &StateSpace,
    dt: f64,
    inputs: &[Vec<f64>],
    x0: &[f64],
) -> Result<TimeResponse, LtiError> {
    simulate_discrete(&discretize(sys, dt)?, inputs, x0)
}

/// [`simulate`] with a discretization computed once by [`discretize`] (for repeated runs).
///
/// Cost per step: the products `Φ x`, `Γ u` and `C x` (register-blocked, vectorized for the CPU
/// found at run time), all on data in cache.
pub fn simulate_discrete(
    discrete: &Discrete,
    inputs: &[Vec<f64>],
    x0: &[f64],
) -> Result<TimeResponse, LtiError> {
    let (n, m) = (discrete.phi.nrows(), discrete.gamma_zoh.ncols());
    if inputs.is_empty() {
        return Err(LtiError::NoSamples);
    }
    check_vector("initial state", 0, x0, n)?;
    for (sample_idx, sample) in inputs.iter().enumerate() {
        check_vector("input sample", sample_idx, sample, m)?;
    }
    let n_samples = inputs.len();
    let u = Mat::from_fn(m, n_samples, |row, col| inputs[col][row]);
    let mut states = Mat::<f64>::zeros(n, n_samples);
    states
        .col_as_slice_mut(0)
        .iter_mut()
        .zip(x0)
        .for_each(|(entry, value)| *entry = *value);
    let mut outputs = Mat::<f64>::zeros(discrete.c.nrows(), n_samples);
    matmul(
        outputs.as_mut(),
        Accum::Replace,
        discrete.d.as_ref(),
        u.as_ref(),
        1.0,
        Par::Seq,
    );
    pulp::Arch::new().dispatch(Propagate {
        phi_columns: &column_major(&discrete.phi),
        current_columns: &column_major(&discrete.gamma_foh_current),
        next_columns: &column_major(&discrete.gamma_foh_next),
        c_rows: &column_major(&discrete.c.transpose().to_owned()),
        inputs: &u,
        states: &mut states,
        outputs: &mut outputs,
    });
    // a non-finite value never becomes finite again (inf·0 and inf − inf are NaN), so the last
    // state tells whether any step overflowed
    if states
        .col(n_samples - 1)
        .iter()
        .any(|value| !value.is_finite())
    {
        let step = (0..n_samples)
            .find(|&col| states.col(col).iter().any(|value| !value.is_finite()))
            .unwrap_or(n_samples - 1);
        return Err(LtiError::Overflow {
            what: "state",
            step,
            dt: discrete.dt,
        });
    }
    Ok(TimeResponse {
        t: (0..n_samples)
            .map(|step| step as f64 * discrete.dt)
            .collect(),
        states,
        outputs,
    })
}

/// The recursion `x_k = Φ x_{k−1} + Γ_current u_{k−1} + Γ_next u_k` over the columns of `states`
/// (column 0 holds x₀, the others zeros) and `y_k += C x_k` over the columns of `outputs` (which
/// hold `D u_k`), compiled for the SIMD instruction set found at run time.
struct Propagate<'a> {
    /// Φ, column-major.
    phi_columns: &'a [f64],
    /// Γ_current, column-major.
    current_columns: &'a [f64],
    /// Γ_next, column-major.
    next_columns: &'a [f64],
    /// The input samples, `n_inputs × n_samples`.
    inputs: &'a Mat<f64>,
    /// C, row-major.
    c_rows: &'a [f64],
    states: &'a mut Mat<f64>,
    outputs: &'a mut Mat<f64>,
}

impl pulp::WithSimd for Propagate<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let n = self.states.nrows();
        let mut previous = self.states.col_as_slice(0).to_vec();
        for step in 0..self.states.ncols() {
            if step > 0 {
                let column = self.states.col_as_slice_mut(step);
                add_product(self.phi_columns, &previous, column);
                add_product(
                    self.current_columns,
                    self.inputs.col_as_slice(step - 1),
                    column,
                );
                add_product(self.next_columns, self.inputs.col_as_slice(step), column);
                previous.copy_from_slice(column);
            }
            let output = self.outputs.col_as_slice_mut(step);
            for (output_idx, value) in output.iter_mut().enumerate() {
                *value += dot(
                    &self.c_rows[output_idx * n..(output_idx + 1) * n],
                    &previous,
                );
            }
        }
    }
}

/// Entries of a matrix in column-major order.
fn column_major(matrix: &Mat<f64>) -> Vec<f64> {
    (0..matrix.ncols())
        .flat_map(|col| (0..matrix.nrows()).map(move |row| matrix[(row, col)]))
        .collect()
}

/// `Σ a_i b_i` with eight partial sums, so that it vectorizes.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    const LANES: usize = 8;
    let (a_chunks, b_chunks) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = a_chunks
        .remainder()
        .iter()
        .zip(b_chunks.remainder())
        .map(|(x, y)| x * y)
        .sum();
    let mut sums = [0.0; LANES];
    for (x, y) in a_chunks.zip(b_chunks) {
        for lane in 0..LANES {
            sums[lane] = x[lane].mul_add(y[lane], sums[lane]);
        }
    }
    sums.iter().sum::<f64>() + tail
}

/// `out += M x` for a column-major `out.len() × x.len()` matrix `M`: register-blocked axpy columns,
/// written so that the compiler vectorizes it inside [`Propagate`] (AVX2/FMA when present).
#[inline(always)]
fn add_product(matrix: &[f64], x: &[f64], out: &mut [f64]) {
    let row0 = add_product_rows::<32>(matrix, x, out, 0);
    let row0 = add_product_rows::<16>(matrix, x, out, row0);
    let row0 = add_product_rows::<4>(matrix, x, out, row0);
    add_product_rows::<1>(matrix, x, out, row0);
}

/// [`add_product`] for rows `row0 ..` in blocks of `BLOCK` rows while whole blocks fit; returns the
/// first row not done.
#[inline(always)]
fn add_product_rows<const BLOCK: usize>(
    matrix: &[f64],
    x: &[f64],
    out: &mut [f64],
    mut row0: usize,
) -> usize {
    let n = out.len();
    while row0 + BLOCK <= n {
        // two sets of partial sums (even and odd columns) keep twice as many FMA chains in flight
        let mut even = [0.0; BLOCK];
        let mut odd = [0.0; BLOCK];
        let block_at = |col: usize| -> &[f64; BLOCK] {
            let start = col * n + row0;
            matrix[start..start + BLOCK]
                .try_into()
                .expect("slice of BLOCK entries")
        };
        let pairs = x.chunks_exact(2);
        let last = pairs
            .remainder()
            .first()
            .map(|&x_last| (x.len() - 1, x_last));
        for (pair_idx, pair) in pairs.enumerate() {
            let (first, second) = (block_at(2 * pair_idx), block_at(2 * pair_idx + 1));
            for (sum, entry) in even.iter_mut().zip(first) {
                *sum = entry.mul_add(pair[0], *sum);
            }
            for (sum, entry) in odd.iter_mut().zip(second) {
                *sum = entry.mul_add(pair[1], *sum);
            }
        }
        if let Some((col, x_col)) = last {
            for (sum, entry) in even.iter_mut().zip(block_at(col)) {
                *sum = entry.mul_add(x_col, *sum);
            }
        }
        for ((target, even), odd) in out[row0..row0 + BLOCK].iter_mut().zip(even).zip(odd) {
            *target += even + odd;
        }
        row0 += BLOCK;
    }
    row0
}

fn check_vector(
    what: &'static str,
    index: usize,
    values: &[f64],
    expected: usize,
) -> Result<(), LtiError> {
    if values.len() != expected {
        return Err(LtiError::LengthMismatch {
            what,
            index,
            found: values.len(),
            expected,
        });
    }
    match values.iter().position(|value| !value.is_finite()) {
        Some(entry) => Err(LtiError::NonFiniteValue {
            what,
            index,
            entry,
            value: values[entry],
        }),
        None => Ok(()),
    }
}
