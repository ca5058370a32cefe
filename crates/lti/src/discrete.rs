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
/// Cost: one `n_states × n_states` matrix-vector product per step (faer, SIMD); input and output
/// terms for all steps are two matrix-matrix products.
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
    // input terms of every step at once: x_k ← Γ_current u_{k−1} + Γ_next u_k for k ≥ 1
    let (first, mut rest) = states.as_mut().split_at_col_mut(1);
    first
        .col_mut(0)
        .iter_mut()
        .zip(x0)
        .for_each(|(entry, value)| *entry = *value);
    if n_samples > 1 {
        let previous_inputs = u.as_ref().subcols(0, n_samples - 1);
        let current_inputs = u.as_ref().subcols(1, n_samples - 1);
        matmul(
            rest.as_mut(),
            Accum::Replace,
            discrete.gamma_foh_current.as_ref(),
            previous_inputs,
            1.0,
            Par::Seq,
        );
        matmul(
            rest.as_mut(),
            Accum::Add,
            discrete.gamma_foh_next.as_ref(),
            current_inputs,
            1.0,
            Par::Seq,
        );
    }
    for step in 1..n_samples {
        let (done, mut todo) = states.as_mut().split_at_col_mut(step);
        matmul(
            todo.as_mut().subcols_mut(0, 1),
            Accum::Add,
            discrete.phi.as_ref(),
            done.as_ref().subcols(step - 1, 1),
            1.0,
            Par::Seq,
        );
    }
    if let Some(step) =
        (0..n_samples).find(|&col| states.col(col).iter().any(|value| !value.is_finite()))
    {
        return Err(LtiError::Overflow {
            what: "state",
            step,
            dt: discrete.dt,
        });
    }
    let mut outputs = Mat::<f64>::zeros(discrete.c.nrows(), n_samples);
    matmul(
        outputs.as_mut(),
        Accum::Replace,
        discrete.c.as_ref(),
        states.as_ref(),
        1.0,
        Par::Seq,
    );
    matmul(
        outputs.as_mut(),
        Accum::Add,
        discrete.d.as_ref(),
        u.as_ref(),
        1.0,
        Par::Seq,
    );
    Ok(TimeResponse {
        t: (0..n_samples)
            .map(|step| step as f64 * discrete.dt)
            .collect(),
        states,
        outputs,
    })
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
