//! Generic reporting layer: metrics of sampled signals, SVG figures, HTML and Markdown documents,
//! CSV tables, the `metrics.json` schema, atomic file output and a headless-browser check.
//!
//! It knows nothing about launch vehicles: callers hand it named signals, series and tables.
//! Only this crate and the CLI do IO (file output in [`mod@write`], the browser in [`browser`]).
#![deny(missing_docs)]

pub mod browser;
pub mod document;
pub mod figure;
mod markup;
pub mod metrics;
pub mod schema;
pub mod table;
pub mod write;
