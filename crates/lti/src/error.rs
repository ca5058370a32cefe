//! The error type of every fallible function in this crate.

use thiserror::Error;

/// What went wrong, with the quantity, the offending value and the allowed range.
///
/// Messages start with "lti:" and do not end with a period.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum LtiError {
    /// A state-space matrix does not have the shape implied by the name lists
    /// (`n_states = state_names.len()`, `n_inputs = input_names.len()`, `n_outputs = output_names.len()`).
    #[error("lti: matrix {matrix} is {rows}×{cols}, expected {expected_rows}×{expected_cols} (from the state, input and output name counts)")]
    ShapeMismatch {
        /// "A", "B", "C" or "D".
        matrix: &'static str,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// A matrix entry is NaN or infinite.
    #[error("lti: matrix {matrix} entry ({row}, {col}) is {value}, expected a finite number")]
    NonFiniteEntry {
        /// "A", "B", "C" or "D".
        matrix: &'static str,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// The value found.
        value: f64,
    },
    /// A signal name cannot be used (it must be non-empty, without `,` `"` `#` or line breaks,
    /// and without leading or trailing blanks, so that it is one CSV cell).
    #[error("lti: {list} name {name:?} is invalid: {reason}")]
    InvalidName {
        /// "state", "input" or "output".
        list: &'static str,
        /// The name.
        name: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An input or output name appears twice in its list.
    #[error("lti: {list} name {name:?} appears more than once")]
    DuplicateName {
        /// "input" or "output".
        list: &'static str,
        /// The name.
        name: String,
    },
    /// No signal has this name.
    #[error("lti: no {list} is named {name:?}")]
    UnknownName {
        /// "input" or "output".
        list: &'static str,
        /// The name looked up.
        name: String,
    },
    /// An index is out of range.
    #[error("lti: {what} index {index} is out of range 0..{len}")]
    IndexOutOfRange {
        /// What is indexed ("input", "output").
        what: &'static str,
        /// The index given.
        index: usize,
        /// The number of items.
        len: usize,
    },
    /// The time step is not finite and positive.
    #[error("lti: time step dt = {dt} s, expected finite and > 0")]
    InvalidTimeStep {
        /// The time step given (s).
        dt: f64,
    },
    /// A vector argument has the wrong length.
    #[error("lti: {what} {index} has length {found}, expected {expected}")]
    LengthMismatch {
        /// "input sample" or "initial state".
        what: &'static str,
        /// Sample index (0 for the initial state).
        index: usize,
        /// Length found.
        found: usize,
        /// Length expected.
        expected: usize,
    },
    /// A vector argument holds NaN or infinity.
    #[error("lti: {what} {index}, entry {entry} is {value}, expected a finite number")]
    NonFiniteValue {
        /// "input sample" or "initial state".
        what: &'static str,
        /// Sample index (0 for the initial state).
        index: usize,
        /// Entry within the vector.
        entry: usize,
        /// The value found.
        value: f64,
    },
    /// A simulation was asked for no samples.
    #[error("lti: no input samples, expected at least one (the sample at t = 0)")]
    NoSamples,
    /// The matrix exponential or the simulated state overflowed (an unstable system over a long time).
    #[error(
        "lti: {what} is not finite at step {step} (dt = {dt} s): the system grows beyond f64 range"
    )]
    Overflow {
        /// "transition matrix" or "state".
        what: &'static str,
        /// Time step index (0 for the discretization).
        step: usize,
        /// The time step (s).
        dt: f64,
    },
    /// A frequency or Laplace variable is not finite, or a frequency is negative.
    #[error("lti: frequency {value} rad/s is invalid, expected finite and ≥ 0")]
    InvalidFrequency {
        /// The value given (rad/s); for a Laplace variable, its real or imaginary part.
        value: f64,
    },
    /// A frequency grid is not strictly increasing or has too few points.
    #[error("lti: frequency grid point {index} is {value} rad/s after {previous} rad/s, expected a strictly increasing grid of at least 2 finite positive frequencies")]
    InvalidGrid {
        /// Index of the offending point.
        index: usize,
        /// The offending value (rad/s).
        value: f64,
        /// The point before it (rad/s; NaN when there is none).
        previous: f64,
    },
    /// The response is infinite here: `s` is a pole of the system (`sI − A` is singular).
    #[error("lti: the response is infinite at s = {re} + {im}j rad/s (a pole of the system)")]
    FrequencyAtPole {
        /// Real part of s (1/s).
        re: f64,
        /// Imaginary part of s (rad/s).
        im: f64,
    },
    /// The nonsymmetric eigensolver did not converge.
    #[error(
        "lti: the eigenvalue iteration did not converge for the {n_states}×{n_states} matrix A"
    )]
    EigenNoConvergence {
        /// Size of A.
        n_states: usize,
    },
    /// The feedback interconnection has a singular algebraic loop `I + D_loop`.
    #[error("lti: the algebraic loop of the feedback interconnection is singular (condition estimate {condition:e}, allowed < 1e12)")]
    AlgebraicLoopSingular {
        /// Estimated condition number of `I + D_loop`.
        condition: f64,
    },
    /// A transfer function's coefficients are unusable.
    #[error("lti: transfer function {problem}")]
    InvalidTransferFunction {
        /// What is wrong.
        problem: &'static str,
    },
    /// The pole has no oscillation (`im ≤ 0`), so it has no resonance peak.
    #[error("lti: pole {re} + {im}j is not oscillatory (expected im > 0)")]
    PoleNotOscillatory {
        /// Real part (1/s).
        re: f64,
        /// Imaginary part (rad/s).
        im: f64,
    },
    /// The Nyquist contour passes through a zero of 1 + L (a closed-loop pole on the imaginary axis),
    /// or 1 + L vanishes at infinite frequency.
    #[error("lti: 1 + L(s) vanishes on the Nyquist contour at s = {re} + {im}j: the closed loop is marginally stable or ill-posed")]
    ClosedLoopPoleOnContour {
        /// Real part of s (1/s).
        re: f64,
        /// Imaginary part of s (rad/s).
        im: f64,
    },
    /// The Nyquist count contradicts itself (negative closed-loop count): the frequency grid misses
    /// a feature of L, or the open-loop pole list does not belong to L.
    #[error("lti: Nyquist count gives {closed_loop_unstable} unstable closed-loop poles from {open_loop_unstable} open-loop right-half-plane poles; the pole list does not match L or the grid misses a feature")]
    NyquistInconsistent {
        /// Open-loop right-half-plane poles.
        open_loop_unstable: usize,
        /// The (impossible) result.
        closed_loop_unstable: i32,
    },
    /// A JSON document is not a state space written by `to_json`.
    #[error("lti: JSON state space: {message}")]
    Json {
        /// The parser's message.
        message: String,
    },
}
