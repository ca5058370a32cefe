//! `clusterflex._native`: the Rust library behind the Python package (`python/clusterflex/`).
//!
//! Every function takes the vehicle file as written (a JSON text of the document and the file's name,
//! for messages), validates it as the CLI does, runs the same facade job, releases the GIL while it
//! computes, and returns the CLI's own JSON (or CSV) text: the Python layer turns it into arrays, so its
//! numbers are the CLI's `--json` numbers by construction.

use clusterflex::dynamics::{ConnectionKind, ControlKind, DynamicsOptions};
use clusterflex::frequency::{
    linear_model_json, margins_json, poles_json, run_linearize, run_margins, run_poles,
    LoopCriteria,
};
use clusterflex::model::{
    parse_document, spec_from_document, validate, BoosterKinematics, ModelError, Vehicle,
};
use clusterflex::modes::{mode_shapes_csv, modes_json, run_modes, ModesRequest};
use clusterflex::report::write::write_tree;
use clusterflex::simulate::{
    run_simulation, simulation_csv, simulation_json, SimulateRequest, Solver,
};
use clusterflex::structure::BeamModelKind;
use clusterflex::study::{run_study, study_files, Provenance};
use clusterflex::sweep::statistics::summary_text_files;
use clusterflex::sweep::{parse_rows, plan_sweep, rows_csv, run_chunk, CaseRow, SweepPlan};
use clusterflex::tanks::{run_slosh, slosh_json};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use serde_json::Value;

pyo3::create_exception!(
    _native,
    InputError,
    PyException,
    "A refused input: (message, file, [(path, message)])."
);
pyo3::create_exception!(
    _native,
    AnalysisError,
    PyException,
    "An analysis that failed: (message,)."
);

fn input_error(e: ModelError) -> PyErr {
    let message = e.to_string();
    let problems: Vec<(String, String)> = e
        .problems
        .into_iter()
        .map(|p| (p.path, p.message))
        .collect();
    InputError::new_err((message, e.file, problems))
}

fn analysis_error(what: &str) -> impl Fn(String) -> PyErr + '_ {
    move |e| AnalysisError::new_err((format!("{what} failed: {e}"),))
}

/// `run` with the interpreter released; its error as the [`AnalysisError`] "`what` failed: …".
fn analysis<T: Send, E: Send + std::fmt::Display>(
    py: Python<'_>,
    what: &str,
    run: impl Send + FnOnce() -> Result<T, E>,
) -> PyResult<T> {
    py.detach(run)
        .map_err(|e| analysis_error(what)(e.to_string()))
}

fn document(json: &str, file: &str) -> PyResult<Value> {
    serde_json::from_str(json).map_err(|e| AnalysisError::new_err((format!("{file}: {e}"),)))
}

fn vehicle_of(json: &str, file: &str) -> PyResult<Vehicle> {
    let doc = document(json, file)?;
    spec_from_document(&doc, file)
        .and_then(|spec| validate(&spec, file))
        .map_err(input_error)
}

/// Parse a vehicle file's text (TOML, or JSON for a `.json` name), validate it, return the document as JSON.
#[pyfunction]
fn parse(py: Python<'_>, text: &str, file: &str) -> PyResult<String> {
    let doc = py
        .detach(|| parse_document(text, file))
        .map_err(input_error)?;
    let json = doc.to_string();
    vehicle_of(&json, file)?;
    Ok(json)
}

/// Validate a document; its mass properties and sensor stations as JSON.
#[pyfunction]
fn check(py: Python<'_>, doc: &str, file: &str) -> PyResult<String> {
    let vehicle = vehicle_of(doc, file)?;
    let mp = py.detach(|| clusterflex::model::mass_properties(&vehicle));
    Ok(serde_json::json!({
        "vehicle": vehicle.name, "bodies": vehicle.bodies.len(), "connections": vehicle.connections.len(),
        "tanks": vehicle.tanks().count(), "mass": mp.mass, "cg_core_x": mp.cg_core_x,
        "pitch_inertia": mp.pitch_inertia,
    })
    .to_string())
}

/// The value named `value` among `allowed` (name, value) pairs, else a `ValueError` naming the argument
/// and the allowed values (`None` among them when `optional`).
fn choice<T: Copy>(name: &str, value: &str, allowed: &[(&str, T)], optional: bool) -> PyResult<T> {
    if let Some(&(_, t)) = allowed.iter().find(|(text, _)| *text == value) {
        return Ok(t);
    }
    let mut names: Vec<String> = allowed
        .iter()
        .map(|(text, _)| format!("{text:?}"))
        .collect();
    if optional {
        names.push("None".into());
    }
    let last = names.pop().unwrap_or_default();
    Err(PyValueError::new_err(format!(
        "{name} = {value:?}: allowed {} or {last}",
        names.join(", ")
    )))
}

/// [`choice`] for an override (`None`: as in the file).
fn override_choice<T: Copy>(
    name: &str,
    value: &Option<String>,
    allowed: &[(&str, T)],
) -> PyResult<Option<T>> {
    value
        .as_deref()
        .map(|v| choice(name, v, allowed, true))
        .transpose()
}

/// The structural variant, as the flags of every command that takes `--connection`: `--model`,
/// `--connection`, `--kinematics`, `--formulation`, `--core-modes`, `--booster-modes` (a tuple in that
/// order from the Python layer; `None` is "as in the file").
#[derive(FromPyObject)]
struct Structure(
    String,
    Option<String>,
    Option<String>,
    Option<String>,
    Option<i64>,
    Option<i64>,
);

/// The structural choices of a [`Structure`] that the analyses take besides the vehicle.
struct Variant {
    kind: BeamModelKind,
    connection: Option<ConnectionKind>,
    kinematics: Option<BoosterKinematics>,
}

impl Structure {
    /// The vehicle of the document with the structure's overrides, as the CLI applies them, and the
    /// analyses' choices. `"core-only"` is the single-beam model of the core alone (`Vehicle::core_only`).
    fn vehicle(&self, doc: &str, file: &str) -> PyResult<(Vehicle, Variant)> {
        let Structure(model, connection, kinematics, ..) = self;
        let (kind, core_only) = choice(
            "model",
            model,
            &[
                ("multi", (BeamModelKind::Multi, false)),
                ("single", (BeamModelKind::Single, false)),
                ("core-only", (BeamModelKind::Single, true)),
            ],
            false,
        )?;
        let connection = override_choice(
            "connection",
            connection,
            &[
                ("rigid", ConnectionKind::Rigid),
                ("elastic", ConnectionKind::Elastic),
            ],
        )?;
        let kinematics = override_choice(
            "kinematics",
            kinematics,
            &[
                ("pin", BoosterKinematics::Pin),
                ("chord", BoosterKinematics::Chord),
            ],
        )?;
        let mut document = document(doc, file)?;
        self.override_model_table(&mut document)?;
        let vehicle = vehicle_of(&document.to_string(), file)?;
        let vehicle = if core_only {
            vehicle.core_only()
        } else {
            vehicle
        };
        let variant = Variant {
            kind,
            connection,
            kinematics,
        };
        Ok((vehicle, variant))
    }

    /// The vehicle and the dynamics options of the analyses on a coupled model (linearize, poles,
    /// margins, simulate): [`Structure::vehicle`], then [`options`].
    fn dynamics(
        &self,
        doc: &str,
        file: &str,
        slosh: bool,
        n_modes: usize,
        control: &str,
    ) -> PyResult<(Vehicle, DynamicsOptions)> {
        let (vehicle, variant) = self.vehicle(doc, file)?;
        let options = options(&vehicle, variant, slosh, n_modes, control)?;
        Ok((vehicle, options))
    }

    /// The formulation and its counts over the document's `[model]` table, as `--formulation`,
    /// `--core-modes` and `--booster-modes` override it (finite-element drops the file's counts); the
    /// validation of the file then checks them (a count out of range is `model.core_modes`' problem).
    fn override_model_table(&self, document: &mut Value) -> PyResult<()> {
        let Structure(_, _, _, formulation, core_modes, booster_modes) = self;
        let formulation = override_choice(
            "formulation",
            formulation,
            &[("finite-element", false), ("component-modes", true)],
        )?;
        let Some(Value::Object(table)) = document
            .as_object_mut()
            .map(|d| d.entry("model").or_insert_with(|| serde_json::json!({})))
        else {
            return Ok(()); // not a table: the validation says so
        };
        if let Some(component) = formulation {
            let name = if component {
                "component-modes"
            } else {
                "finite-element"
            };
            table.insert("formulation".into(), name.into());
            if !component {
                table.remove("core_modes");
                table.remove("booster_modes");
            }
        }
        for (name, count) in [("core_modes", core_modes), ("booster_modes", booster_modes)] {
            if let Some(n) = count {
                table.insert(name.into(), (*n).into());
            }
        }
        Ok(())
    }
}

/// Modes: the `modes --json` document and the `mode_shapes.csv` text.
#[pyfunction]
fn modes(
    py: Python<'_>,
    doc: &str,
    file: &str,
    structure: Structure,
    n: usize,
) -> PyResult<(String, String)> {
    let (vehicle, variant) = structure.vehicle(doc, file)?;
    if n == 0 {
        return Err(PyValueError::new_err(
            "n = 0: ask for at least one elastic mode",
        ));
    }
    let request = ModesRequest {
        kind: variant.kind,
        connection: variant.connection,
        kinematics: variant.kinematics,
        n_modes: n,
    };
    let run = analysis(py, "modal analysis", || run_modes(&vehicle, request))?;
    Ok((
        modes_json(&vehicle, &run).to_string(),
        mode_shapes_csv(&run),
    ))
}

/// Slosh: the `slosh --json` document.
#[pyfunction]
#[pyo3(signature = (doc, file, n=None))]
fn slosh(py: Python<'_>, doc: &str, file: &str, n: Option<usize>) -> PyResult<String> {
    let vehicle = vehicle_of(doc, file)?;
    let tanks = analysis(py, "slosh model", || run_slosh(&vehicle, n))?;
    Ok(slosh_json(&vehicle, &tanks).to_string())
}

/// Dynamics options as the commands' variant flags make them.
fn options(
    vehicle: &Vehicle,
    variant: Variant,
    slosh: bool,
    n_modes: usize,
    control: &str,
) -> PyResult<DynamicsOptions> {
    let control = choice(
        "control",
        control,
        &[("pd", ControlKind::Pd), ("off", ControlKind::Off)],
        false,
    )?;
    Ok(DynamicsOptions {
        kind: variant.kind,
        connection: variant.connection,
        kinematics: variant.kinematics,
        slosh,
        control,
        n_modes,
        ..DynamicsOptions::for_vehicle(vehicle)
    })
}

/// The linear model: `linear_model.json` of `linearize --out` (A, B, C, D, names, units).
#[pyfunction]
#[pyo3(signature = (doc, file, structure, slosh, n_modes, control))]
#[allow(clippy::too_many_arguments)]
fn linearize(
    py: Python<'_>,
    doc: &str,
    file: &str,
    structure: Structure,
    slosh: bool,
    n_modes: usize,
    control: &str,
) -> PyResult<String> {
    let (vehicle, options) = structure.dynamics(doc, file, slosh, n_modes, control)?;
    analysis(py, "linear model", || {
        run_linearize(&vehicle, &options).and_then(|run| linear_model_json(&run))
    })
}

/// Poles: the `poles --json` document.
#[pyfunction]
#[pyo3(signature = (doc, file, structure, slosh, n_modes, control))]
#[allow(clippy::too_many_arguments)]
fn poles(
    py: Python<'_>,
    doc: &str,
    file: &str,
    structure: Structure,
    slosh: bool,
    n_modes: usize,
    control: &str,
) -> PyResult<String> {
    let (vehicle, options) = structure.dynamics(doc, file, slosh, n_modes, control)?;
    let run = analysis(py, "pole analysis", || run_poles(&vehicle, &options))?;
    Ok(poles_json(&vehicle, &run).to_string())
}

/// Margins: the `margins --json` document (default criteria but the grid's points).
#[pyfunction]
#[pyo3(signature = (doc, file, structure, slosh, n_modes, points))]
#[allow(clippy::too_many_arguments)]
fn margins(
    py: Python<'_>,
    doc: &str,
    file: &str,
    structure: Structure,
    slosh: bool,
    n_modes: usize,
    points: usize,
) -> PyResult<String> {
    let (vehicle, options) = structure.dynamics(doc, file, slosh, n_modes, "pd")?;
    let criteria = LoopCriteria {
        n_points: points,
        ..LoopCriteria::default()
    };
    let run = analysis(py, "margin analysis", || {
        run_margins(&vehicle, &options, &criteria)
    })?;
    Ok(margins_json(&vehicle, &run).to_string())
}

/// A linear simulation of the file's scenario: (`simulate --json` summary, `simulate.csv` text).
#[pyfunction]
#[pyo3(signature = (doc, file, structure, slosh, n_modes, control, duration=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    doc: &str,
    file: &str,
    structure: Structure,
    slosh: bool,
    n_modes: usize,
    control: &str,
    duration: Option<f64>,
) -> PyResult<(String, String)> {
    let (vehicle, options) = structure.dynamics(doc, file, slosh, n_modes, control)?;
    let request = SimulateRequest {
        options,
        solver: Solver::Linear,
        duration,
    };
    let run = analysis(py, "simulation", || run_simulation(&vehicle, &request))?;
    Ok((
        simulation_json(&vehicle, &run).to_string(),
        simulation_csv(&run.response),
    ))
}

/// The study's output set, written to `out` (replaced whole with `force`); returns the run summary.
#[pyfunction]
fn study(
    py: Python<'_>,
    doc: &str,
    file: &str,
    out: std::path::PathBuf,
    force: bool,
) -> PyResult<String> {
    let vehicle = vehicle_of(doc, file)?;
    py.detach(|| {
        let run =
            run_study(&vehicle, &|_, _| {}).map_err(|e| analysis_error("study")(e.to_string()))?;
        let provenance = Provenance {
            file_name: file.to_string(),
            sha256: String::new(),
            program: format!("clusterflex {} (Python)", env!("CARGO_PKG_VERSION")),
            command_line: format!(
                "clusterflex.Vehicle.study(out={:?})",
                out.display().to_string()
            ),
        };
        write_tree(&out, &study_files(&vehicle, &run, &provenance), force)
            .map_err(|e| analysis_error("writing the study")(e.to_string()))?;
        Ok(clusterflex::study::run_summary(&run))
    })
}

fn sweep_plan(
    doc: &str,
    file: &str,
    sweep_text: &str,
    sweep_file: &str,
) -> PyResult<(Value, SweepPlan)> {
    vehicle_of(doc, file)?;
    let base = document(doc, file)?;
    let plan = plan_sweep(sweep_text, sweep_file, &base).map_err(input_error)?;
    Ok((base, plan))
}

/// The number of chunks of a sweep (validating both files).
#[pyfunction]
fn sweep_chunks(doc: &str, file: &str, sweep_text: &str, sweep_file: &str) -> PyResult<usize> {
    Ok(sweep_plan(doc, file, sweep_text, sweep_file)?.1.n_chunks())
}

/// The rows of the given chunks as one CSV text (the chunks run in parallel here).
#[pyfunction]
fn sweep_run(
    py: Python<'_>,
    doc: &str,
    file: &str,
    sweep_text: &str,
    sweep_file: &str,
    chunks: Vec<usize>,
) -> PyResult<String> {
    let (base, plan) = sweep_plan(doc, file, sweep_text, sweep_file)?;
    if let Some(&bad) = chunks.iter().find(|&&c| c >= plan.n_chunks()) {
        return Err(AnalysisError::new_err((format!(
            "chunk {bad} is beyond the sweep's {} chunks",
            plan.n_chunks()
        ),)));
    }
    let rows: Vec<CaseRow> = py.detach(|| {
        clusterflex::use_sequential_kernels();
        chunks
            .par_iter()
            .flat_map_iter(|&c| run_chunk(&plan, &base, file, c))
            .collect()
    });
    Ok(rows_csv(&plan, &rows))
}

/// The table of every case from chunk CSV texts (any order), and the summary files' texts.
#[pyfunction]
fn sweep_gather(
    doc: &str,
    file: &str,
    sweep_text: &str,
    sweep_file: &str,
    parts: Vec<String>,
) -> PyResult<Vec<(String, String)>> {
    let (_, plan) = sweep_plan(doc, file, sweep_text, sweep_file)?;
    let mut rows = Vec::with_capacity(plan.cases);
    for (k, part) in parts.iter().enumerate() {
        rows.extend(
            parse_rows(&plan, part, &format!("part {k}"))
                .map_err(|e| AnalysisError::new_err((e.to_string(),)))?,
        );
    }
    rows.sort_by_key(|r| r.case);
    let complete = rows.iter().enumerate().all(|(i, r)| r.case == i) && rows.len() == plan.cases;
    if !complete {
        return Err(AnalysisError::new_err((format!(
            "the parts hold {} rows, not each of the {} cases once",
            rows.len(),
            plan.cases
        ),)));
    }
    // The text files (the table is `cases.csv`; `cases.parquet` is for readers of files).
    Ok(summary_text_files(&plan, &rows))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("AnalysisError", m.py().get_type::<AnalysisError>())?;
    for f in [
        wrap_pyfunction!(parse, m)?,
        wrap_pyfunction!(check, m)?,
        wrap_pyfunction!(modes, m)?,
        wrap_pyfunction!(slosh, m)?,
        wrap_pyfunction!(linearize, m)?,
        wrap_pyfunction!(poles, m)?,
        wrap_pyfunction!(margins, m)?,
        wrap_pyfunction!(simulate, m)?,
        wrap_pyfunction!(study, m)?,
        wrap_pyfunction!(sweep_chunks, m)?,
        wrap_pyfunction!(sweep_run, m)?,
        wrap_pyfunction!(sweep_gather, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
