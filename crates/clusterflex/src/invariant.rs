//! The robustness invariant the fuzzer checks (`fuzz/`) and `cargo test` replays over the seed corpus:
//! for any input file, no panic, no non-finite number in any output, and every refusal a typed error
//! with a message that names the file.
//!
//! [`check_input`] runs the stages a user runs: the parser and validation ([`Depth::Parse`]), and on an
//! accepted vehicle the whole pipeline ([`Depth::Pipeline`]): modes, slosh, the linear model, poles,
//! margins and a short linear simulation, each with small sizes so that one input takes well under a
//! second. Every number of every CSV output file must be finite (`NaN`, `inf` are how Rust writes the
//! others), every pole finite, and every JSON output valid JSON. (serde_json writes a non-finite
//! number as `null`, which JSON cannot tell from an absent optional value: the CSV files carry the same
//! numbers and are the check.)

use crate::frequency::{
    linear_model_files, margins_files, run_linearize, run_margins, run_poles, LoopCriteria,
};
use crate::modes::{modes_files, run_modes, ModesRequest};
use crate::simulate::{run_simulation, simulation_files, SimulateRequest, Solver};
use crate::tanks::{run_slosh, slosh_csv};
use clusterflex_dynamics::DynamicsOptions;
use clusterflex_model::{parse_vehicle, Vehicle};
use clusterflex_structure::BeamModelKind;

/// How far [`check_input`] goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// Parse and validate only.
    Parse,
    /// On an accepted file, every analysis too.
    Pipeline,
}

/// What the program did with an input that kept the invariant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Refused by the parser or validation, with this message.
    Refused(String),
    /// Accepted; `refusals` lists each analysis that refused it with a typed error (its message).
    Accepted {
        /// `analysis: message` of each analysis that returned an error.
        refusals: Vec<String>,
    },
}

/// Elastic modes kept in the pipeline: enough for every coupling, few enough to stay fast.
const N_MODES: usize = 4;
/// Frequency points of the margins grid in the pipeline (the command's default is 1000).
const N_MARGIN_POINTS: usize = 100;
/// Simulated time of the pipeline's simulation, s (at least one output step).
const SIMULATED_TIME: f64 = 0.05;

/// Checks the invariant on `bytes` read as the file `file` (its name picks TOML or JSON). `Err` names
/// the violation: an empty message, a message without the file name, or a non-finite output value.
/// A panic is a violation too: the caller (the fuzzer, a test) sees it as one.
pub fn check_input(bytes: &[u8], file: &str, depth: Depth) -> Result<Outcome, String> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Ok(Outcome::Refused("not UTF-8".into()));
    };
    let vehicle = match parse_vehicle(text, file) {
        Ok(v) => v,
        Err(e) => {
            let message = e.to_string();
            if e.problems.is_empty() || !message.starts_with(file) {
                return Err(format!(
                    "refusal without a message naming the file: {message:?}"
                ));
            }
            return Ok(Outcome::Refused(message));
        }
    };
    let mut refusals = Vec::new();
    if depth == Depth::Pipeline {
        pipeline(&vehicle, &mut refusals)?;
    }
    Ok(Outcome::Accepted { refusals })
}

/// Every analysis on `vehicle`; a typed error is recorded in `refusals`, a non-finite output is `Err`.
fn pipeline(vehicle: &Vehicle, refusals: &mut Vec<String>) -> Result<(), String> {
    let names = names_of(vehicle);
    let mut refused = |analysis: &str, message: String| -> Result<(), String> {
        if message.trim().is_empty() {
            return Err(format!("{analysis}: an error without a message"));
        }
        refusals.push(format!("{analysis}: {message}"));
        Ok(())
    };
    let request = ModesRequest {
        kind: BeamModelKind::Multi,
        connection: None,
        kinematics: None,
        n_modes: N_MODES,
    };
    match run_modes(vehicle, request) {
        Ok(run) => finite_files("modes", &modes_files(vehicle, &run), &names)?,
        Err(e) => refused("modes", e.to_string())?,
    }
    match run_slosh(vehicle, None) {
        Ok(tanks) => finite_csv("slosh.csv", &slosh_csv(vehicle, &tanks), &names)?,
        Err(e) => refused("slosh", e.to_string())?,
    }
    let options = DynamicsOptions {
        n_modes: N_MODES,
        ..DynamicsOptions::for_vehicle(vehicle)
    };
    match run_linearize(vehicle, &options) {
        Ok(run) => match linear_model_files(&run) {
            Ok(files) => finite_files("linearize", &files, &names)?,
            Err(e) => refused("linearize files", e.to_string())?,
        },
        Err(e) => refused("linearize", e.to_string())?,
    }
    match run_poles(vehicle, &options) {
        Ok(run) => {
            let all = run.open_loop.iter().chain(run.closed_loop.iter().flatten());
            let all_finite = all
                .clone()
                .all(|p| p.pole.re.is_finite() && p.pole.im.is_finite());
            if !all_finite {
                return Err("poles: a non-finite pole".into());
            }
        }
        Err(e) => refused("poles", e.to_string())?,
    }
    let criteria = LoopCriteria {
        n_points: N_MARGIN_POINTS,
        ..LoopCriteria::default()
    };
    match run_margins(vehicle, &options, &criteria) {
        Ok(run) => match margins_files(vehicle, &run) {
            Ok(files) => finite_files("margins", &files, &names)?,
            Err(e) => refused("margins files", e.to_string())?,
        },
        Err(e) => refused("margins", e.to_string())?,
    }
    if let Some(scenario) = &vehicle.scenario {
        let request = SimulateRequest {
            options,
            solver: Solver::Linear,
            duration: Some(SIMULATED_TIME.max(scenario.output_step)),
        };
        match run_simulation(vehicle, &request) {
            Ok(run) => finite_files("simulate", &simulation_files(vehicle, &run), &names)?,
            Err(e) => refused("simulate", e.to_string())?,
        }
    }
    Ok(())
}

/// Every CSV file of an output set has finite numbers only, every JSON file is valid JSON.
fn finite_files(analysis: &str, files: &[(String, Vec<u8>)], names: &[&str]) -> Result<(), String> {
    for (name, bytes) in files {
        let text = String::from_utf8_lossy(bytes);
        if name.ends_with(".csv") {
            finite_csv(name, &text, names).map_err(|e| format!("{analysis}: {e}"))?;
        } else if name.ends_with(".json") {
            serde_json::from_str::<serde_json::Value>(&text)
                .map_err(|e| format!("{analysis}: {name} is not valid JSON: {e}"))?;
        }
    }
    Ok(())
}

/// No cell after the header row is written the way Rust writes a non-finite number (`NaN`, `inf`,
/// `-inf`), unless it is one of the vehicle's names (a tank may be called `inf`).
fn finite_csv(name: &str, text: &str, names: &[&str]) -> Result<(), String> {
    for (row_idx, row) in text.lines().enumerate().skip(1) {
        if let Some(cell) = row.split(',').find(|cell| {
            matches!(cell.trim(), "NaN" | "inf" | "-inf") && !names.contains(&cell.trim())
        }) {
            return Err(format!("{name} row {row_idx}: non-finite value `{cell}`"));
        }
    }
    Ok(())
}

/// Every name in the vehicle.
fn names_of(vehicle: &Vehicle) -> Vec<&str> {
    let mut names = vec![vehicle.name.as_str()];
    names.extend(vehicle.connections.iter().map(|c| c.name.as_str()));
    for b in &vehicle.bodies {
        names.push(&b.name);
        names.extend(b.tanks.iter().map(|t| t.name.as_str()));
        names.extend(b.point_masses.iter().map(|p| p.name.as_str()));
        names.extend(b.engines.iter().map(|e| e.name.as_str()));
    }
    names
}
