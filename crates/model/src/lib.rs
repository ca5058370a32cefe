//! Vehicle description: the input file (TOML, or JSON with the same fields) → a validated [`Vehicle`] in SI.
//!
//! This crate does no IO: the caller reads the file and hands over its text and name. Every problem in the
//! input is reported at once, each with the file, the field path and the allowed range
//! (see `docs/vehicle-format.md`).
#![deny(missing_docs)]

pub mod component_modes;
mod excitation;
mod formulation;
pub mod mass;
pub mod spec;
mod timeline;
mod validate;
mod vehicle;

pub use component_modes::{
    component_modes_json, parse_component_modes, BoosterComponentModes, ComponentModeTable,
    ComponentModes,
};
pub use excitation::{ForceImpulse, StudyExcitations};
pub use formulation::{ComponentModeCounts, Formulation};
pub use mass::{liquid_section_inertia, mass_properties, MassProperties};
pub use spec::VehicleSpec;
pub use timeline::{
    vehicle_at, EngineFlow, EngineRef, FlightPoint, TankRef, TankTable, Timeline, TimelineError,
};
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

/// Parse without validating. Syntax errors and unknown or missing fields are reported with the field
/// path (as far as the parser got) and the line and column.
pub fn parse_spec(text: &str, file: &str, format: Format) -> Result<VehicleSpec, ModelError> {
    parse_as(text, file, format)
}

/// Parse any document type the way [`parse_spec`] parses a vehicle: syntax errors and unknown or
/// missing fields come back as one [`Problem`] with the field path, line and column (the sweep
/// description of the facade, and the file as a generic tree, `serde_json::Value`, use this).
pub fn parse_as<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
    format: Format,
) -> Result<T, ModelError> {
    let syntax_error = |path: String, (line, column): (usize, usize), message: String| ModelError {
        file: file.to_string(),
        problems: vec![Problem {
            path: located_path(&path, line, column),
            message,
        }],
    };
    let toml_position = |e: &toml::de::Error| {
        e.span()
            .map(|s| line_column(text, s.start))
            .unwrap_or((1, 1))
    };
    match format {
        Format::Toml => {
            let document = toml::Deserializer::parse(text).map_err(|e| {
                syntax_error(
                    String::new(),
                    toml_position(&e),
                    e.message().trim().to_string(),
                )
            })?;
            serde_path_to_error::deserialize(document).map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner();
                syntax_error(
                    path,
                    toml_position(&inner),
                    inner.message().trim().to_string(),
                )
            })
        }
        Format::Json => {
            let mut document = serde_json::Deserializer::from_str(text);
            serde_path_to_error::deserialize(&mut document).map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner();
                let position = (inner.line(), inner.column());
                syntax_error(path, position, strip_json_position(&inner.to_string()))
            })
        }
    }
}

/// `bodies[0].stations[5] (line 23, column 314)`, or only the position when the path is the root.
fn located_path(path: &str, line: usize, column: usize) -> String {
    if path.is_empty() || path == "." {
        format!("line {line}, column {column}")
    } else {
        format!("{path} (line {line}, column {column})")
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The vehicle file as written, as a generic tree (not validated): what a sweep edits by field path
/// and what the Python package hands back as a dict.
pub fn parse_document(text: &str, file: &str) -> Result<serde_json::Value, ModelError> {
    parse_as(text, file, Format::from_file_name(file))
}

/// A vehicle description from a generic tree (a [`parse_document`] result, edited or not, or a Python
/// dict): unknown, missing and mistyped fields come back with their field path.
pub fn spec_from_document(
    document: &serde_json::Value,
    file: &str,
) -> Result<VehicleSpec, ModelError> {
    serde_path_to_error::deserialize(document).map_err(|e| ModelError {
        file: file.to_string(),
        problems: vec![Problem {
            path: e.path().to_string(),
            message: e.into_inner().to_string(),
        }],
    })
}

fn strip_json_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(idx) => message[..idx].to_string(),
        None => message.to_string(),
    }
}
