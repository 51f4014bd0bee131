//! The native half of the `floecrack` Python package: the library's objects as classes
//! (`Polygon`, `Mesh`, `Material`, `Problem`, the protocols' runs and their `Solution`,
//! `fragments`), configurations from Python dicts, runs with the GIL released, and the
//! results as numpy arrays. The Python half (`python/floecrack/`) wraps these in documented
//! classes and adds conveniences (shapely and GeoJSON geometry, plots); everything numerical
//! is the floecrack crate's.

mod arrays;
mod choices;
mod detached;
mod geometry;
mod mesh;
mod problem;
mod protocols;

use floecrack::io::config::{Config, ConfigError, ConfigSource};
use floecrack::io::output::{self, Summary};
use floecrack::mesh::{Mesh, Patch};
use floecrack::post::{self, fragments};
use floecrack::solver::{Cancel, SolverError};
use floecrack::study::ensemble;
use floecrack::study::experiment::{Floe, FloeData, RunReport};
use floecrack::study::record;
use floecrack::study::resources;
use floecrack::study::split::{self as split_study, SplitFloe, SplitOptions};
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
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

pyo3::create_exception!(
    floecrack,
    MemoryLimitError,
    PyValueError,
    "A run refused before it starts: the memory its mesh needs (estimated from the node \
     count, and the number of floes run at a time) exceeds the memory available. Choose a \
     coarser mesh or fewer jobs, or pass force=True to try anyway."
);

/// The deepest nesting of dicts and lists a configuration dict may have.
const MAX_CONFIG_DEPTH: usize = 64;

/// A Python value as a TOML value; `path` is its dotted key, for the error message.
fn to_toml(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<toml::Value>> {
    if value.is_none() {
        return Ok(None);
    }
    // A configuration is a few levels deep; a dict or list that contains itself is infinitely
    // so, and would otherwise end the interpreter by overflowing the stack.
    let depth = path.matches(['.', '[']).count();
    if depth > MAX_CONFIG_DEPTH {
        return Err(PyValueError::new_err(format!(
            "`{}...`: nested more than {MAX_CONFIG_DEPTH} levels deep (a dict or list that contains itself?)",
            path.chars().take(80).collect::<String>()
        )));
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
/// (`key=value`, as `--set` takes them), as the command line does with a configuration file;
/// `data` (a mesh, nodal thickness) is checked where the files it replaces would be.
fn load_config(
    config: Option<&Bound<'_, PyDict>>,
    extra: &[String],
    data: &FloeData,
) -> PyResult<Config> {
    let mut overrides = match config {
        Some(d) => dict_overrides(d)?,
        None => Vec::new(),
    };
    overrides.extend(extra.iter().cloned());
    let source = ConfigSource {
        file: None,
        overrides,
    };
    Config::from_source_with(&source, data.supplied()).map_err(config_error)
}

/// A mesh given as arrays: its nodes, its triangles and its patches.
type MeshArrays<'py> = (
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, i64>,
    Bound<'py, PyDict>,
);

/// The rows of an (k, N) index array as node indices; `what` names it in errors.
fn index_rows<const N: usize>(
    array: &PyReadonlyArray2<'_, i64>,
    what: &str,
) -> PyResult<Vec<[usize; N]>> {
    let view = array.as_array();
    if view.ncols() != N {
        return Err(PyValueError::new_err(format!(
            "`{what}`: expected {N} columns, got {}",
            view.ncols()
        )));
    }
    view.rows()
        .into_iter()
        .enumerate()
        .map(|(k, row)| {
            let mut out = [0usize; N];
            for (o, &v) in out.iter_mut().zip(row.iter()) {
                *o = usize::try_from(v).map_err(|_| {
                    PyValueError::new_err(format!("`{what}`: row {k} holds the index {v}"))
                })?;
            }
            Ok(out)
        })
        .collect()
}

/// The mesh of arrays: nodes (n, 2) in m, triangles (m, 3) and patches {name: (k, 2)} as
/// 0-based node indices, checked as a Gmsh file's mesh is ([`Mesh::new`]).
pub(crate) fn mesh_from_arrays(
    nodes: &PyReadonlyArray2<'_, f64>,
    triangles: &PyReadonlyArray2<'_, i64>,
    patches: &Bound<'_, PyDict>,
) -> PyResult<Mesh> {
    let view = nodes.as_array();
    if view.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "`nodes`: expected 2 columns (x, y), got {}",
            view.ncols()
        )));
    }
    let nodes: Vec<[f64; 2]> = view.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    let triangles = index_rows::<3>(triangles, "triangles")?;
    let mut named = Vec::with_capacity(patches.len());
    for (name, edges) in patches.iter() {
        let name: String = name.extract()?;
        if name.contains(['"', '\n', '\r']) {
            return Err(PyValueError::new_err(format!(
                "`patches`: {name:?} is not a patch name (no double quotes or line breaks)"
            )));
        }
        let edges: PyReadonlyArray2<'_, i64> = edges.extract()?;
        let edges = index_rows::<2>(&edges, &format!("patches[{name:?}]"))?;
        named.push(Patch::new(name, edges));
    }
    Mesh::new(nodes, triangles, named).map_err(|e| PyValueError::new_err(format!("the mesh: {e}")))
}

/// The in-memory data of a run: the mesh arrays (see [`mesh_from_arrays`]) and the nodal
/// thickness (n,) in m.
fn floe_data(
    mesh: Option<MeshArrays<'_>>,
    thickness: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<FloeData> {
    let mesh = match mesh {
        None => None,
        Some((nodes, triangles, patches)) => Some(mesh_from_arrays(&nodes, &triangles, &patches)?),
    };
    let nodal_thickness = thickness.map(|t| t.as_array().to_vec());
    Ok(FloeData {
        mesh,
        nodal_thickness,
    })
}

/// About how many nodes the run of `config` with `data` has (see [`check_memory`]).
fn estimated_nodes(config: &Config, data: &FloeData) -> Option<u64> {
    match &data.mesh {
        Some(mesh) => Some(mesh.node_count() as u64),
        None => resources::estimated_nodes(config),
    }
}

/// Refuses, as the command line does, a mesh of about `nodes` nodes run `parallel` at a
/// time whose memory estimate exceeds the memory available (`what` names the function): an
/// allocation failure would abort the interpreter, a [`MemoryLimitError`] does not.
pub(crate) fn check_memory(nodes: Option<u64>, parallel: usize, what: &str) -> PyResult<()> {
    resources::check_memory(nodes, parallel).map_err(|e| {
        MemoryLimitError::new_err(format!("{what}: {e}, or pass force=True to try anyway"))
    })
}

/// Why a run failed, mapped as the command line maps it.
pub(crate) enum RunFailure {
    Setup(SolverError),
    Solve(SolverError),
    /// The thread pool of the run could not be started.
    Threads(String),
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
            RunFailure::Threads(e) => PyRuntimeError::new_err(e),
        }
    }
}

/// The payload of the unwinding that stops an ensemble from its progress callback (a Ctrl-C,
/// an exception in the callback). It is raised with `resume_unwind`, which runs no panic
/// hook: nothing is printed.
struct Interrupted;

/// Sets up and runs the floe of `config` (with `data` in place of files) with the GIL
/// released, interruptible by Ctrl-C and by an exception of `progress` (see
/// [`detached::detached`]), which is called as `progress(index, step_json)` after every load
/// step. Nothing has been written: a run writes no files.
fn run_config(
    py: Python<'_>,
    config: Config,
    data: FloeData,
    parent: Option<serde_json::Value>,
    split: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Run> {
    let cancel = Cancel::new();
    let outcome = detached::detached(py, &cancel, progress, |steps| {
        let mut floe = Floe::with_data(&config, data).map_err(RunFailure::Setup)?;
        floe.set_cancel(Some(cancel.clone()));
        // A single run's threads (the numbers do not depend on them).
        let threads = resources::SINGLE_RUN_THREADS;
        floe.set_threads(threads);
        let report = resources::with_threads(threads, || floe.run(|step, _| steps.report(step)))
            .map_err(RunFailure::Threads)?
            .map_err(RunFailure::Solve)?;
        Ok::<_, RunFailure>((floe, report))
    })?;
    let (floe, report) = outcome?;
    Ok(Run {
        config,
        floe,
        report,
        parent,
        split,
    })
}

/// Resolves and validates a configuration dict; returns the resolved configuration as JSON
/// (every key with the value a run would use). Raises ValueError naming the bad key.
/// `mesh` (nodes, triangles, patches) and `thickness` (nodal values) are arrays given in
/// place of the files of `mesh.kind = "gmsh"` and `thickness.kind = "nodal"`.
#[pyfunction]
#[pyo3(signature = (config=None, mesh=None, thickness=None))]
fn resolve(
    config: Option<&Bound<'_, PyDict>>,
    mesh: Option<MeshArrays<'_>>,
    thickness: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<String> {
    let data = floe_data(mesh, thickness)?;
    let config = load_config(config, &[], &data)?;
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
/// `progress(index, step_json)` is called after every load step. `mesh` and `thickness` are
/// as in [`resolve`]; `force` skips the memory guard (the command line's `--force`).
#[pyfunction]
#[pyo3(signature = (config=None, progress=None, mesh=None, thickness=None, force=false))]
fn run(
    py: Python<'_>,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
    mesh: Option<MeshArrays<'_>>,
    thickness: Option<PyReadonlyArray1<'_, f64>>,
    force: bool,
) -> PyResult<Run> {
    let data = floe_data(mesh, thickness)?;
    let config = load_config(config, &[], &data)?;
    if !force {
        check_memory(estimated_nodes(&config, &data), 1, "run")?;
    }
    run_config(py, config, data, None, false, progress)
}

/// `floecrack split`: the floe of a GeoJSON file under the contact forces of a CSV file,
/// everything else from the configuration dict (which comes after the split's own settings).
/// Its floe is meshed by the Delaunay mesher, so it takes no mesh and no nodal thickness;
/// `force` skips the memory guard.
#[pyfunction]
#[pyo3(signature = (floe, contacts, width=None, ramp=false, config=None, progress=None, force=false))]
#[allow(clippy::too_many_arguments)]
fn split(
    py: Python<'_>,
    floe: PathBuf,
    contacts: PathBuf,
    width: Option<f64>,
    ramp: bool,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<Run> {
    let floe = SplitFloe::read(&floe).map_err(config_error)?;
    let contacts = split_study::read_contacts(&contacts).map_err(config_error)?;
    let options = SplitOptions { width, ramp };
    run_split(py, floe, contacts, options, config, progress, force)
}

/// `floecrack split` on data in memory: the floe as GeoJSON text (a Polygon, a Feature or a
/// FeatureCollection with one polygon) and the contacts as an (n, 7) array of rows
/// `other_id, Fx, Fy, px, py, torque, overlap`; no file is read or written.
#[pyfunction]
#[pyo3(signature = (floe, contacts, width=None, ramp=false, config=None, progress=None, force=false))]
#[allow(clippy::too_many_arguments)]
fn split_data(
    py: Python<'_>,
    floe: &str,
    contacts: PyReadonlyArray2<'_, f64>,
    width: Option<f64>,
    ramp: bool,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<Run> {
    let value: serde_json::Value = serde_json::from_str(floe)
        .map_err(|e| PyValueError::new_err(format!("`floe` is not GeoJSON text: {e}")))?;
    let floe = SplitFloe::from_geojson(&value, "floe").map_err(config_error)?;
    let view = contacts.as_array();
    if view.ncols() != 7 {
        return Err(PyValueError::new_err(format!(
            "`contacts`: expected 7 columns (other_id, Fx, Fy, px, py, torque, overlap), got {}",
            view.ncols()
        )));
    }
    let rows: Vec<[f64; 7]> = view
        .rows()
        .into_iter()
        .map(|r| std::array::from_fn(|c| r[c]))
        .collect();
    let contacts = split_study::contacts_from_rows("contacts", &rows).map_err(config_error)?;
    let options = SplitOptions { width, ramp };
    run_split(py, floe, contacts, options, config, progress, force)
}

/// Runs the split of `floe` under `contacts`, the configuration dict over its own settings.
fn run_split(
    py: Python<'_>,
    floe: SplitFloe,
    contacts: Vec<floecrack::io::config::Contact>,
    options: SplitOptions,
    config: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<Run> {
    let user = ConfigSource {
        file: None,
        overrides: match config {
            Some(d) => dict_overrides(d)?,
            None => Vec::new(),
        },
    };
    let config =
        split_study::split_config(&floe, &contacts, &options, &user).map_err(config_error)?;
    if !force {
        check_memory(resources::estimated_nodes(&config), 1, "split")?;
    }
    run_config(py, config, FloeData::default(), floe.id, true, progress)
}

/// Writes an ensemble's in-memory mesh into its folder as `mesh.msh`, which its
/// configuration then names, and returns the file's absolute path. A folder whose `mesh.msh`
/// holds another mesh is refused: its recorded floes were run on that one.
fn ensemble_mesh_file(directory: &std::path::Path, mesh: &Mesh) -> PyResult<PathBuf> {
    let text =
        floecrack::mesh::gmsh::msh_text(mesh).map_err(|e| PyValueError::new_err(e.to_string()))?;
    std::fs::create_dir_all(directory)
        .map_err(|e| PyOSError::new_err(format!("cannot create {}: {e}", directory.display())))?;
    let path = directory.join(record::MESH_FILE);
    let path = std::path::absolute(&path).unwrap_or(path);
    match std::fs::read(&path) {
        Ok(existing) if existing != text.as_bytes() => Err(PyValueError::new_err(format!(
            "`directory`: {} holds another mesh, so the folder is another ensemble's; choose another directory",
            path.display()
        ))),
        Ok(_) => Ok(path),
        Err(_) => {
            output::write_atomic(&path, text.as_bytes())
                .map_err(|e| PyOSError::new_err(e.to_string()))?;
            Ok(path)
        }
    }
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
/// `force` skips the memory guard.
#[pyfunction]
#[pyo3(signature = (config, samples, seed, directory, jobs=None, variant=None, progress=None, force=false, mesh=None))]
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
    force: bool,
    mesh: Option<MeshArrays<'_>>,
) -> PyResult<String> {
    // The ensemble's defaults (the random network, no settled cracks) for the keys the dict
    // does not set, as the command line puts them before a configuration file.
    let sets = |section: &str, key: &str| -> bool {
        config
            .and_then(|d| d.get_item(section).ok().flatten())
            .and_then(|t| t.cast::<PyDict>().ok().map(|t| t.contains(key)))
            .and_then(Result::ok)
            .unwrap_or(false)
    };
    let extra = ensemble::ensemble_defaults(sets);
    // The dict's own keys come after the network default, as a file's do on the command line.
    let mut overrides = extra;
    if let Some(d) = config {
        overrides.extend(dict_overrides(d)?);
    }
    if let Some(mesh) = floe_data(mesh, None)?.mesh {
        let path = ensemble_mesh_file(&directory, &mesh)?;
        overrides.push(format!("mesh.file={:?}", path.display().to_string()));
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
    if !force {
        check_memory(resources::estimated_nodes(&study.config), jobs, "ensemble")?;
    }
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
    /// The resolved configuration the floe was set up from (what `config.toml` records).
    config: Config,
    floe: Floe,
    report: RunReport,
    /// The id of a split floe's feature: each piece's `parent`.
    parent: Option<serde_json::Value>,
    /// Whether it is a split (`fragments.geojson` then always holds the pieces, whole floe
    /// included, as `floecrack split` writes it).
    split: bool,
}

#[pymethods]
impl Run {
    /// Displacements (n, 2), m: a read-only view of the solver's own array.
    fn displacement<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: the frozen run owns its solver, which no method changes.
        unsafe { arrays::borrowed(slf, slf.get().floe.solver().displacement(), 2) }
    }

    /// The phase field per node (n,): a read-only view of the solver's own array.
    fn phase_field<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: the frozen run owns its solver, which no method changes.
        unsafe { arrays::borrowed(slf, slf.get().floe.solver().phase_field(), 1) }
    }

    /// The thickness per node (n,), m: a read-only view of the solver's own array.
    fn thickness<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: the frozen run owns its solver, which no method changes.
        unsafe { arrays::borrowed(slf, &slf.get().floe.solver().elements().nodal_thickness, 1) }
    }

    /// The degraded membrane stress per triangle (m, 3): xx, yy, xy, N/m.
    fn stress<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.floe.solver();
        let fields = post::element_fields(s.discretisation(), s.state());
        arrays::matrix(py, fields.stress.into_iter().flatten().collect(), 3)
    }

    /// Node coordinates (n, 2), m: a read-only view of the mesh's own array.
    fn nodes<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let nodes = slf.get().floe.solver().mesh().nodes().as_flattened();
        // SAFETY: the frozen run owns its solver and its mesh, which no method changes.
        unsafe { arrays::borrowed(slf, nodes, 2) }
    }

    /// Triangles (m, 3) as node indices, counter-clockwise.
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        arrays::index_matrix(py, self.floe.solver().mesh().triangles())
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
        serde_json::to_string(&self.config).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Writes the command line's files into `dir` (created when missing), the GIL released; a
    /// mesh and nodal thickness given in memory go into `mesh.msh` and `thickness.csv`
    /// there, which `config.toml` names, so that `floecrack run dir/config.toml` repeats it.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.detach(|| -> Result<(), String> {
            output::prepare_dir(&dir).map_err(|e| e.to_string())?;
            record::clear_run_files(&dir).map_err(|e| e.to_string())?;
            record::write_outputs(&self.config, &self.floe, &self.report, &dir, true)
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
    m.add_function(wrap_pyfunction!(split_data, m)?)?;
    m.add_function(wrap_pyfunction!(run_ensemble, m)?)?;
    m.add_class::<Run>()?;
    m.add("MemoryLimitError", m.py().get_type::<MemoryLimitError>())?;
    m.add_class::<geometry::PyPolygon>()?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<problem::PyMaterial>()?;
    m.add_class::<problem::PySolverOptions>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_class::<protocols::PyRampOptions>()?;
    m.add_class::<protocols::Solution>()?;
    m.add_function(wrap_pyfunction!(protocols::traction_ramp, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::displacement_loading, m)?)?;
    m.add_function(wrap_pyfunction!(protocols::phase_fragments, m)?)?;
    Ok(())
}
