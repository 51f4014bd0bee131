//! The native half of the `floecrack` Python package: configurations from Python dicts, runs
//! with the GIL released, and the results as numpy arrays. The Python half
//! (`python/floecrack/__init__.py`) builds the dicts (rectangles, polygons, loads) and wraps
//! these functions in documented classes; everything numerical is the floecrack crate's.

use floecrack::config::{Config, ConfigError, ConfigSource};
use floecrack::ensemble;
use floecrack::experiment::{self, Floe, RunReport};
use floecrack::output::{self, Summary};
use floecrack::post::{self, fragments};
use floecrack::record;
use floecrack::solver::SolverError;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

pyo3::create_exception!(
    floecrack,
    NumericalError,
    PyRuntimeError,
    "The solver failed on a valid input: a factorisation that failed, a NaN in the staggered \
     iteration. The message is the command line's."
);

/// A Python value as a TOML value; `path` is its dotted key, for the error message.
fn to_toml(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<toml::Value>> {
    if value.is_none() {
        return Ok(None);
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(value.extract()?)));
    }
    if value.is_instance_of::<PyInt>() {
        let v: i64 = value.extract().map_err(|_| {
            PyValueError::new_err(format!("`{path}`: the integer {value} is out of range"))
        })?;
        return Ok(Some(toml::Value::Integer(v)));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(Some(toml::Value::Float(value.extract()?)));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(Some(toml::Value::String(s.to_cow()?.into_owned())));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(Some(toml::Value::Table(to_table(d, path)?)));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (k, item) in value.try_iter()?.enumerate() {
            let item = item?;
            match to_toml(&item, &format!("{path}[{k}]"))? {
                Some(v) => items.push(v),
                None => {
                    return Err(PyTypeError::new_err(format!(
                        "`{path}[{k}]`: None is not a value"
                    )));
                }
            }
        }
        return Ok(Some(toml::Value::Array(items)));
    }
    // numpy arrays and scalars: their Python equivalents.
    if value.hasattr("tolist")? {
        let plain = value.call_method0("tolist")?;
        if !plain.hasattr("tolist")? {
            return to_toml(&plain, path);
        }
    }
    let type_name = value.get_type().name()?;
    Err(PyTypeError::new_err(format!(
        "`{path}`: a {type_name} is not a configuration value (numbers, strings, booleans, \
         lists and dicts are)"
    )))
}

/// A dict of configuration sections as a TOML table (None values are left out).
fn to_table(dict: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let place = if path.is_empty() { "config" } else { path };
        let key: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!("`{place}`: the key {key} is not a string"))
        })?;
        if !bare_key(&key) {
            return Err(PyValueError::new_err(format!(
                "`{place}`: {key:?} is not a configuration key"
            )));
        }
        let dotted = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if let Some(v) = to_toml(&value, &dotted)? {
            table.insert(key, v);
        }
    }
    Ok(table)
}

/// A configuration error as Python's `ValueError`, with the command line's message for the
/// same `--set` less its location (a dict has no lines and no `--set`; the message names the
/// key). A location in a file the configuration named (a contacts table) is kept.
fn config_error(mut e: ConfigError) -> PyErr {
    if e.location
        .as_deref()
        .is_some_and(|l| l.starts_with("--set ") || l == "built-in default")
    {
        e.location = None;
    }
    PyValueError::new_err(e.to_string())
}

/// Whether `key` is a bare TOML key (what a configuration key looks like).
fn bare_key(key: &str) -> bool {
    !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// A configuration dict (the TOML file's sections) as the `--set` overrides that set the same
/// keys, one per key of each section (a list of tables, such as `loads`, is one inline value).
fn dict_overrides(dict: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    let mut overrides = Vec::new();
    for (key, value) in to_table(dict, "")? {
        match value {
            toml::Value::Table(section) => {
                for (k, v) in section {
                    overrides.push(format!("{key}.{k}={v}"));
                }
            }
            v => overrides.push(format!("{key}={v}")),
        }
    }
    Ok(overrides)
}

/// Reads, resolves and validates a configuration dict, then applies `extra` overrides
/// (`key=value`, as `--set` takes them), as the command line does with a configuration file.
fn load_config(config: Option<&Bound<'_, PyDict>>, extra: &[String]) -> PyResult<Config> {
    let mut overrides = match config {
        Some(d) => dict_overrides(d)?,
        None => Vec::new(),
    };
    overrides.extend(extra.iter().cloned());
    let source = ConfigSource {
        file: None,
        overrides,
    };
    Config::from_source(&source).map_err(config_error)
}

/// Refuses, as the command line does, a mesh of about `nodes` nodes run `parallel` at a
/// time whose memory estimate exceeds the memory available (`what` names the function): an
/// allocation failure would abort the interpreter, a ValueError does not.
fn check_memory(nodes: Option<u64>, parallel: usize, what: &str) -> PyResult<()> {
    let (Some(nodes), Some(available)) = (nodes, experiment::available_memory()) else {
        return Ok(());
    };
    let need = experiment::memory_estimate(nodes).saturating_mul(parallel.max(1) as u64);
    if need <= available {
        return Ok(());
    }
    let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
    let (jobs, fewer) = if parallel > 1 {
        (format!(" ({parallel} floes at a time)"), " or fewer jobs")
    } else {
        (String::new(), "")
    };
    Err(PyValueError::new_err(format!(
        "{what}: a mesh of about {nodes} nodes needs about {:.1} GiB{jobs}, more than the {:.1} GiB of memory available; choose a coarser mesh{fewer}",
        gib(need),
        gib(available),
    )))
}

/// Why a run failed, mapped as the command line maps it.
enum RunFailure {
    Setup(SolverError),
    Solve(SolverError),
}

impl From<RunFailure> for PyErr {
    fn from(f: RunFailure) -> PyErr {
        match f {
            // A problem the configuration could not see is bad input.
            RunFailure::Setup(SolverError::Problem(p)) => {
                PyValueError::new_err(format!("setting up the floe: {p}"))
            }
            RunFailure::Setup(e) => NumericalError::new_err(format!("setting up the floe: {e}")),
            RunFailure::Solve(e) => NumericalError::new_err(format!("numerical failure: {e}")),
        }
    }
}

/// The payload of the unwinding that stops a run from its step callback (a Ctrl-C, an
/// exception in the progress callback). It is raised with `resume_unwind`, which runs no
/// panic hook: nothing is printed, and the floe being run is dropped on the way out.
struct Interrupted;

/// Sets up and runs the floe of `config` with the GIL released. After every load step the
/// GIL is taken back briefly to run Python's signal handlers (Ctrl-C raises
/// `KeyboardInterrupt` there) and to call `progress(index, step_json)`; an exception from
/// either stops the run and is raised. Nothing has been written: a run writes no files.
fn run_config(
    py: Python<'_>,
    config: Config,
    parent: Option<serde_json::Value>,
    split: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let (floe, report) = py.detach(move || -> PyResult<(Floe, RunReport)> {
        let mut stopped: Option<PyErr> = None;
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(
            || -> Result<(Floe, RunReport), RunFailure> {
                let mut floe = Floe::new(&config).map_err(RunFailure::Setup)?;
                let mut index = 0usize;
                let report = floe
                    .run(|step, _| {
                        index += 1;
                        let checked = Python::attach(|py| -> PyResult<()> {
                            py.check_signals()?;
                            if let Some(callback) = &progress {
                                let text = serde_json::to_string(step)
                                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                                callback.call1(py, (index, text))?;
                            }
                            Ok(())
                        });
                        if let Err(e) = checked {
                            stopped = Some(e);
                            std::panic::resume_unwind(Box::new(Interrupted));
                        }
                    })
                    .map_err(RunFailure::Solve)?;
                Ok((floe, report))
            },
        ));
        match outcome {
            Ok(result) => result.map_err(PyErr::from),
            Err(payload) if payload.is::<Interrupted>() => Err(stopped
                .take()
                .unwrap_or_else(|| PyRuntimeError::new_err("the run was interrupted"))),
            Err(payload) => std::panic::resume_unwind(payload),
        }
    })?;
    Ok(Run {
        floe,
        report,
        parent,
        split,
    })
}

/// Resolves and validates a configuration dict; returns the resolved configuration as JSON
/// (every key with the value a run would use). Raises ValueError naming the bad key.
#[pyfunction]
#[pyo3(signature = (config=None))]
fn resolve(config: Option<&Bound<'_, PyDict>>) -> PyResult<String> {
    let config = load_config(config, &[])?;
    serde_json::to_string(&config).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Reads, resolves and validates a TOML configuration file as `floecrack run FILE` does;
/// returns the resolved configuration as JSON. Errors name the file's line and the key.
#[pyfunction]
fn resolve_file(path: PathBuf) -> PyResult<String> {
    let config = Config::load(Some(&path), &[]).map_err(config_error)?;
    serde_json::to_string(&config).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Runs the floe of a configuration dict (the TOML file's sections) with the GIL released;
/// `progress(index, step_json)` is called after every load step.
#[pyfunction]
#[pyo3(signature = (config=None, progress=None))]
fn run(
    py: Python<'_>,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let config = load_config(config, &[])?;
    check_memory(experiment::estimated_nodes(&config), 1, "run")?;
    run_config(py, config, None, false, progress)
}

/// `floecrack split`: the floe of a GeoJSON file under the contact forces of a CSV file,
/// everything else from the configuration dict.
#[pyfunction]
#[pyo3(signature = (floe, contacts, width=None, ramp=false, config=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn split(
    py: Python<'_>,
    floe: PathBuf,
    contacts: PathBuf,
    width: Option<f64>,
    ramp: bool,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let (overrides, parent) =
        experiment::split_overrides(&floe, &contacts, width, ramp).map_err(config_error)?;
    let mut config = load_config(config, &overrides)?;
    // The files were the caller's temporary copies: the resolved configuration holds the
    // outline and the contact forces inline and must not point at them.
    config.floe.file = None;
    for load in &mut config.loads {
        if let Some(c) = load.contact.as_mut() {
            c.file = "contacts".to_string();
        }
    }
    check_memory(experiment::estimated_nodes(&config), 1, "split")?;
    run_config(py, config, parent, true, progress)
}

/// The JSON of an ensemble's progress event, for the Python callback.
fn progress_json(p: &ensemble::Progress) -> serde_json::Value {
    use serde_json::json;
    match p {
        ensemble::Progress::Started {
            members,
            already_done,
            already_fractured,
            to_run,
        } => json!({"kind": "started", "members": members, "done": already_done,
                    "fractured": already_fractured, "to_run": to_run}),
        ensemble::Progress::Finished {
            result,
            done,
            fractured,
            members,
        } => json!({"kind": "finished", "members": members, "done": done,
                    "fractured": fractured, "result": result}),
        ensemble::Progress::Failed { sample, message } => {
            json!({"kind": "failed", "sample": sample, "message": message})
        }
    }
}

/// `floecrack ensemble`: `samples` random floes of one configuration dict (the random
/// network unless it sets `thickness.kind`), floe i on stream (seed, i), `jobs` at a time,
/// recorded into `directory` (resumable). Returns the outcome as JSON. The GIL is released;
/// every 50 ms it is taken back to run Python's signal handlers: Ctrl-C lets the floes being
/// computed finish and be recorded, then raises `KeyboardInterrupt` (the folder resumes).
#[pyfunction]
#[pyo3(signature = (config, samples, seed, directory, jobs=None, variant=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn run_ensemble(
    py: Python<'_>,
    config: Option<&Bound<'_, PyDict>>,
    samples: u64,
    seed: u64,
    directory: PathBuf,
    jobs: Option<usize>,
    variant: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let sets_kind = config
        .and_then(|d| d.get_item("thickness").ok().flatten())
        .and_then(|t| t.cast::<PyDict>().ok().map(|t| t.contains("kind")))
        .transpose()?
        .unwrap_or(false);
    let extra = if sets_kind {
        Vec::new()
    } else {
        vec!["thickness.kind=dfn".to_string()]
    };
    // The dict's own keys come after the network default, as a file's do on the command line.
    let mut overrides = extra;
    if let Some(d) = config {
        overrides.extend(dict_overrides(d)?);
    }
    let config = Config::from_source(&ConfigSource {
        file: None,
        overrides,
    })
    .map_err(config_error)?;
    let variant = match variant.as_deref() {
        None => None,
        Some("most-vertical") => Some(ensemble::Variant::MostVertical),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "`variant`: expected \"most-vertical\" or None, got {other:?}"
            )));
        }
    };
    let ensemble_error = |e: ensemble::EnsembleError| {
        if e.is_input() {
            PyValueError::new_err(e.to_string())
        } else {
            match e {
                ensemble::EnsembleError::Io { .. } => PyOSError::new_err(e.to_string()),
                e => NumericalError::new_err(e.to_string()),
            }
        }
    };
    let study =
        ensemble::Ensemble::new(config, seed, samples, variant, None).map_err(ensemble_error)?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    check_memory(experiment::estimated_nodes(&study.config), jobs, "ensemble")?;
    let cancel = AtomicBool::new(false);
    let stopped: Mutex<Option<PyErr>> = Mutex::new(None);
    let stop = |e: PyErr| {
        if let Ok(mut s) = stopped.lock() {
            s.get_or_insert(e);
        }
        cancel.store(true, Ordering::SeqCst);
    };
    let on_progress = |p: ensemble::Progress| {
        if cancel.load(Ordering::SeqCst) {
            std::panic::resume_unwind(Box::new(Interrupted));
        }
        if let Some(callback) = &progress {
            let text = progress_json(&p).to_string();
            if let Err(e) = Python::attach(|py| callback.call1(py, (text,)).map(|_| ())) {
                stop(e);
                std::panic::resume_unwind(Box::new(Interrupted));
            }
        }
    };
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    ensemble::run(&study, &directory, jobs, &on_progress)
                }))
            });
            while !worker.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if !cancel.load(Ordering::SeqCst)
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop(e);
                }
            }
            worker.join()
        })
    });
    let interrupted = stopped.lock().ok().and_then(|mut s| s.take());
    match outcome {
        Ok(Ok(result)) => {
            if let Some(e) = interrupted {
                return Err(e);
            }
            let outcome = result.map_err(ensemble_error)?;
            let failures: Vec<serde_json::Value> = outcome
                .failures
                .iter()
                .map(|(sample, message)| serde_json::json!({"sample": sample, "message": message}))
                .collect();
            Ok(serde_json::json!({
                "members": outcome.members,
                "skipped": outcome.skipped,
                "computed": outcome.computed,
                "fractured": outcome.fractured,
                "failures": failures,
                "seconds": outcome.seconds,
                "results": outcome.results,
            })
            .to_string())
        }
        Ok(Err(payload)) | Err(payload) if payload.is::<Interrupted>() => {
            Err(interrupted
                .unwrap_or_else(|| PyRuntimeError::new_err("the ensemble was interrupted")))
        }
        Ok(Err(payload)) | Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// A finished run: the floe in its final state and its report.
#[pyclass(module = "floecrack._native", frozen)]
struct Run {
    floe: Floe,
    report: RunReport,
    /// The id of a split floe's feature: each piece's `parent`.
    parent: Option<serde_json::Value>,
    /// Whether it is a split (`fragments.geojson` then always holds the pieces, whole floe
    /// included, as `floecrack split` writes it).
    split: bool,
}

/// A (rows, columns) array owning `values` (no copy).
fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    columns: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = values.len() / columns;
    PyArray1::from_vec(py, values).reshape([rows, columns])
}

/// A read-only numpy array of `columns` columns (1: a vector) over `values`, which the run
/// `owner` holds: no copy, the run kept alive as the array's base.
fn borrowed<'py>(
    owner: &Bound<'py, Run>,
    values: &[f64],
    columns: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let view = numpy::ndarray::ArrayView1::from(values);
    // SAFETY: `values` is owned by the frozen `Run` (no method mutates it) that `owner` is,
    // and the array holds a reference to `owner` as its base, so the memory outlives the
    // array; the array is made read-only before Python sees it, so nothing writes to it.
    let array = unsafe { PyArray1::borrow_from_array(&view, owner.clone().into_any()) };
    let kwargs = PyDict::new(owner.py());
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    if columns == 1 {
        Ok(array.into_any())
    } else {
        Ok(array.reshape([values.len() / columns, columns])?.into_any())
    }
}

#[pymethods]
impl Run {
    /// Displacements (n, 2), m: a read-only view of the solver's own array.
    fn displacement<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        borrowed(slf, slf.get().floe.solver().displacement(), 2)
    }

    /// The phase field per node (n,): a read-only view of the solver's own array.
    fn phase_field<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        borrowed(slf, slf.get().floe.solver().phase_field(), 1)
    }

    /// The thickness per node (n,), m: a read-only view of the solver's own array.
    fn thickness<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        borrowed(slf, &slf.get().floe.solver().elements().nodal_thickness, 1)
    }

    /// The degraded membrane stress per triangle (m, 3): xx, yy, xy, N/m.
    fn stress<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.floe.solver();
        let fields = post::element_fields(s.discretisation(), s.state());
        matrix(py, fields.stress.into_iter().flatten().collect(), 3)
    }

    /// Node coordinates (n, 2), m: a read-only view of the mesh's own array.
    fn nodes<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        borrowed(
            slf,
            slf.get().floe.solver().mesh().nodes().as_flattened(),
            2,
        )
    }

    /// Triangles (m, 3) as node indices, counter-clockwise.
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let triangles = self.floe.solver().mesh().triangles();
        let flat = triangles.iter().flatten().map(|&k| k as i64).collect();
        matrix(py, flat, 3)
    }

    /// `summary.json`'s text.
    fn summary_json(&self) -> PyResult<String> {
        let summary = Summary {
            version: floecrack::VERSION,
            report: &self.report,
            config: "config.toml",
        };
        serde_json::to_string(&summary).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// `fragments.geojson`'s text: the pieces and the cracks of the final state.
    fn fragments_json(&self) -> PyResult<String> {
        let pieces = self.floe.fragments();
        serde_json::to_string(&fragments::geojson(&pieces, self.parent.as_ref()))
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The resolved configuration as JSON.
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(self.floe.config()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Writes the command line's files into `dir` (created when missing), the GIL released.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.detach(|| -> Result<(), String> {
            output::prepare_dir(&dir).map_err(|e| e.to_string())?;
            record::clear_run_files(&dir).map_err(|e| e.to_string())?;
            record::write_outputs(&self.floe, &self.report, &dir, true)
                .map_err(|e| e.to_string())?;
            if self.split {
                // As `floecrack split`: the pieces, whole floe included, each with its parent.
                let pieces = self.floe.fragments();
                let mut text = serde_json::to_string_pretty(&fragments::geojson(
                    &pieces,
                    self.parent.as_ref(),
                ))
                .map_err(|e| e.to_string())?;
                text.push('\n');
                output::write_atomic(&dir.join("fragments.geojson"), text.as_bytes())
                    .map_err(|e| e.to_string())?;
            }
            Ok(())
        })
        .map_err(PyOSError::new_err)
    }
}

/// The native module (`floecrack._native`); use the `floecrack` package instead.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", floecrack::VERSION)?;
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add_function(wrap_pyfunction!(resolve, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_file, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(split, m)?)?;
    m.add_function(wrap_pyfunction!(run_ensemble, m)?)?;
    m.add_class::<Run>()?;
    Ok(())
}
