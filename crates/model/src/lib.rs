//! Vehicle description: the input file (TOML, or JSON with the same fields) → a validated [`Vehicle`] in SI.
//!
//! This crate does no IO: the caller reads the file and hands over its text and name. Every problem in the
//! input is reported at once, each with the file, the field path and the allowed range
//! (see `docs/vehicle-format.md`).
#![deny(missing_docs)]

pub mod mass;
pub mod spec;
mod validate;
mod vehicle;

pub use mass::{liquid_section_inertia, mass_properties, MassProperties};
pub use spec::VehicleSpec;
pub use validate::{readable, validate, ModelError, Problem, MAX_NAME_CHARS};
pub use vehicle::*;

/// Input syntax.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML 1.0.
    Toml,
    /// JSON.
    Json,
}

impl Format {
    /// JSON for names ending in `.json`, TOML otherwise.
    pub fn from_file_name(file: &str) -> Format {
        if file.to_ascii_lowercase().ends_with(".json") {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

/// Parse and validate a vehicle description; `file` names the input in messages and picks the syntax.
pub fn parse_vehicle(text: &str, file: &str) -> Result<Vehicle, ModelError> {
    let spec = parse_spec(text, file, Format::from_file_name(file))?;
    validate(&spec, file)
}

/// Parse without validating. Syntax errors and unknown fields are reported with line and column.
pub fn parse_spec(text: &str, file: &str, format: Format) -> Result<VehicleSpec, ModelError> {
    let syntax_error = |line: usize, column: usize, message: String| ModelError {
        file: file.to_string(),
        problems: vec![Problem {
            path: format!("line {line}, column {column}"),
            message,
        }],
    };
    match format {
        Format::Toml => toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| line_column(text, s.start))
                .unwrap_or((1, 1));
            syntax_error(line, column, e.message().trim().to_string())
        }),
        Format::Json => serde_json::from_str(text)
            .map_err(|e| syntax_error(e.line(), e.column(), strip_json_position(&e.to_string()))),
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn strip_json_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(idx) => message[..idx].to_string(),
        None => message.to_string(),
    }
}
