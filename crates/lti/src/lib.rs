//! Generic linear-time-invariant toolkit: a continuous-time [`StateSpace`] goes in; poles, exact
//! sampled-data equivalents, time responses, frequency responses, loop margins and Nyquist counts
//! come out.
//!
//! **Invariant:** this crate knows nothing about launch vehicles and does no file IO: text formats
//! are returned as strings ([`to_json`], [`to_csv_files`]) for the caller to write.
//!
//! Time is in s, frequency in rad/s (Hz only where a name says so), phase in degrees where a name
//! ends in `_deg`, gains in dB where a name ends in `_db`. Equations, conventions and file formats
//! are in `docs/linear-systems.md`.
//!
//! ```
//! use clusterflex_lti::{margins, poles, siso, StateSpace};
//! // L(s) = 2 / (s (s + 1) (s + 2)): phase crossover at √2 rad/s, gain margin 20 log10(6/2) dB
//! let open_loop = StateSpace::from_transfer_function(&[2.0], &[1.0, 3.0, 2.0, 0.0], "e", "y").unwrap();
//! let channel = siso(&open_loop, 0, 0).unwrap();
//! let grid: Vec<f64> = (0..200).map(|k| 0.01 * 1.05_f64.powi(k)).collect();
//! let loop_margins = margins(|omega| channel.response(omega), &grid).unwrap();
//! let gain_margin = loop_margins.gain_margins[0];
//! assert!((gain_margin.omega - 2.0_f64.sqrt()).abs() < 1e-9);
//! assert!((gain_margin.margin_db - 20.0 * 3.0_f64.log10()).abs() < 1e-9);
//! assert_eq!(poles(&open_loop).unwrap().len(), 3);
//! ```
#![deny(missing_docs)]

mod discrete;
mod error;
mod export;
mod frequency;
mod interconnect;
mod margins;
mod nyquist;
mod poles;
mod state_space;

pub use discrete::{
    discretize, simulate, simulate_discrete, simulate_outputs, Discrete, OutputResponse,
    TimeResponse, STATE_BLOCK,
};
pub use error::LtiError;
pub use export::{
    from_json, to_csv_files, to_csv_files_with_units, to_json, to_json_with_units, SignalUnits,
    JSON_FORMAT, JSON_VERSION,
};
pub use frequency::{
    adaptive_grid, frequency_response, resonance_peak, resonance_peak_within, siso, ModalValue,
    ResonancePeak, Siso, LIGHT_DAMPING_RATIO, MODAL_TOLERANCE, PEAK_TOLERANCE, POINTS_PER_POLE,
};
pub use interconnect::{feedback, series};
pub use margins::{
    margins, margins_sampled, GainMargin, GainMarginKind, LoopMargins, PhaseMargin,
    CROSSING_TOLERANCE,
};
pub use num_complex::Complex64;
pub use nyquist::{
    nyquist_closed_loop_unstable_count, nyquist_closed_loop_unstable_count_sampled, AxisSamples,
    NyquistCount, AXIS_TOLERANCE, ORIGIN_TOLERANCE,
};
pub use poles::{poles, Pole};
pub use state_space::{SignalNames, StateSpace};
