//! Runs of a `Problem` by the protocols of [`floecrack::protocols`] (the traction ramp and
//! displacement loading) with the GIL released, their `Solution` (the final state, the
//! steps, the critical load), and the fragments of a phase field
//! ([`floecrack::post::fragments`]).

use floecrack::fem::Elements;
use floecrack::mesh::Mesh;
use floecrack::physics::material::{ICE_DENSITY, PAPER_LENGTH_SCALE};
use floecrack::post::{self, fragments};
use floecrack::problem::Problem;
use floecrack::protocols::{
    self, Breaking, DisplacementFracture, RampOptions, Search, StartFrom, StepRecord,
};
use floecrack::solver::{Cancel, SolverOptions, Staggered, StopCriteria};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::choices::{choice, name_of};
use crate::detached::{Steps, detached};
use crate::mesh::PyMesh;
use crate::problem::{PyProblem, PySolverOptions, ThicknessArg};
use crate::{RunFailure, arrays, check_memory};

/// The most load steps a ramp may have (as the configuration allows).
const MAX_RAMP_STEPS: f64 = 1e6;

/// How a traction ramp raises the load factor and when it counts the floe as broken
/// ([`floecrack::protocols::RampOptions`]).
#[pyclass(module = "floecrack._native", name = "RampOptions", frozen)]
#[derive(Clone)]
pub(crate) struct PyRampOptions {
    options: RampOptions,
    /// Whether the floe has broken when its phase field makes two fragments (instead of
    /// the paper's test).
    fragment_test: bool,
}

/// `value` when it is finite (and positive when `positive`), else ValueError naming `what`.
fn checked(what: &str, value: f64, positive: bool) -> PyResult<f64> {
    if value.is_finite() && (!positive || value > 0.0) {
        Ok(value)
    } else {
        let kind = if positive { "positive" } else { "finite" };
        Err(PyValueError::new_err(format!(
            "`{what}`: must be {kind}, got {value}"
        )))
    }
}

#[pymethods]
impl PyRampOptions {
    /// The load factors start + k·step ≤ max (for a unit traction, N/m), searched by `search`
    /// ("ramp": each in turn; "bisect"; "adaptive"), each step starting from the previous
    /// state (`start_from` "continue") or from s = 1 ("reset"), iterated to max|Δs| <
    /// `tolerance` or `max_iterations`, stopped early once broken (`early_stop`), broken
    /// when min s < `min_phase` and max|u| > `min_displacement` m (`fracture_test` "paper")
    /// or when the phase field makes two fragments ("fragments"); `breaking` ("plain";
    /// "accelerated") says how a breaking step iterates. Every argument left out is the
    /// paper's section 3.3 ramp: 5, 10, … ≤ 100 kN/m.
    #[new]
    #[pyo3(signature = (*, start=None, step=None, max=None, search=None, start_from=None, early_stop=None, tolerance=None, max_iterations=None, min_phase=None, min_displacement=None, fracture_test=None, breaking=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        start: Option<f64>,
        step: Option<f64>,
        max: Option<f64>,
        search: Option<&str>,
        start_from: Option<&str>,
        early_stop: Option<bool>,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
        min_phase: Option<f64>,
        min_displacement: Option<f64>,
        fracture_test: Option<&str>,
        breaking: Option<&str>,
    ) -> PyResult<Self> {
        let mut o = RampOptions::default();
        o.start = checked("start", start.unwrap_or(o.start), false)?;
        if o.start < 0.0 {
            return Err(PyValueError::new_err(format!(
                "`start`: must be at least 0, got {}",
                o.start
            )));
        }
        o.step = checked("step", step.unwrap_or(o.step), true)?;
        o.max = checked("max", max.unwrap_or(o.max), false)?;
        if o.max < o.start {
            return Err(PyValueError::new_err(format!(
                "`max`: must be at least start = {}, got {}",
                o.start, o.max
            )));
        }
        let steps = ((o.max - o.start) / o.step).floor() + 1.0;
        if steps > MAX_RAMP_STEPS {
            return Err(PyValueError::new_err(format!(
                "`step`: gives {steps} load steps; at most {MAX_RAMP_STEPS:e} are allowed"
            )));
        }
        if let Some(s) = search {
            o.search = choice::<Search>("search", s)?;
        }
        if let Some(s) = start_from {
            o.start_from = choice::<StartFrom>("start_from", s)?;
        }
        if let Some(e) = early_stop {
            o.early_stop = e;
        }
        if let Some(t) = tolerance {
            o.criteria.tolerance = checked("tolerance", t, true)?;
        }
        if let Some(n) = max_iterations {
            if n == 0 {
                return Err(PyValueError::new_err(
                    "`max_iterations`: must be at least 1, got 0",
                ));
            }
            o.criteria.max_iterations = n;
        }
        if let Some(s) = min_phase {
            o.fracture.min_phase = checked("min_phase", s, false)?;
        }
        if let Some(d) = min_displacement {
            o.fracture.min_displacement = checked("min_displacement", d, false)?;
        }
        let fragment_test = match fracture_test {
            None | Some("paper") => false,
            Some("fragments") => true,
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "`fracture_test`: expected \"paper\" or \"fragments\", got {other:?}"
                )));
            }
        };
        if let Some(b) = breaking {
            o.breaking = choice::<Breaking>("breaking", b)?;
        }
        if o.breaking == Breaking::Accelerated && !o.early_stop {
            return Err(PyValueError::new_err(
                "`breaking`: \"accelerated\" needs early_stop = True",
            ));
        }
        Ok(PyRampOptions {
            options: o,
            fragment_test,
        })
    }

    #[getter]
    fn start(&self) -> f64 {
        self.options.start
    }

    #[getter]
    fn step(&self) -> f64 {
        self.options.step
    }

    #[getter]
    fn max(&self) -> f64 {
        self.options.max
    }

    #[getter]
    fn search(&self) -> String {
        name_of(&self.options.search)
    }

    #[getter]
    fn start_from(&self) -> String {
        name_of(&self.options.start_from)
    }

    #[getter]
    fn early_stop(&self) -> bool {
        self.options.early_stop
    }

    #[getter]
    fn tolerance(&self) -> f64 {
        self.options.criteria.tolerance
    }

    #[getter]
    fn max_iterations(&self) -> usize {
        self.options.criteria.max_iterations
    }

    #[getter]
    fn min_phase(&self) -> f64 {
        self.options.fracture.min_phase
    }

    #[getter]
    fn min_displacement(&self) -> f64 {
        self.options.fracture.min_displacement
    }

    #[getter]
    fn fracture_test(&self) -> &'static str {
        if self.fragment_test {
            "fragments"
        } else {
            "paper"
        }
    }

    #[getter]
    fn breaking(&self) -> String {
        name_of(&self.options.breaking)
    }

    /// The number of load factors of the ramp.
    #[getter]
    fn count(&self) -> usize {
        let o = &self.options;
        ((o.max - o.start) / o.step + 1e-9).floor() as usize + 1
    }

    fn __repr__(&self) -> String {
        format!(
            "floecrack.RampOptions(start={:?}, step={:?}, max={:?}, search={:?})",
            self.options.start,
            self.options.step,
            self.options.max,
            self.search()
        )
    }
}

/// The force a run reports as each step's `reaction`: the force through a patch along a
/// direction, or any weights of the displacement dofs.
#[derive(FromPyObject)]
pub(crate) enum Probe<'py> {
    Patch(String, [f64; 2]),
    Weights(PyReadonlyArray1<'py, f64>),
}

/// The probe weights (2n) of `probe` on `problem`; without one, the loaded nodes along the
/// direction of the net load (as the configuration's `[[loads]]` runs report it).
fn probe_weights(problem: &Problem, probe: Option<Probe<'_>>) -> PyResult<Vec<f64>> {
    let n = problem.mesh.node_count();
    match probe {
        Some(Probe::Patch(name, direction)) => {
            let nodes = problem.mesh.patch_nodes(&name).ok_or_else(|| {
                PyValueError::new_err(format!("`probe`: no boundary patch is called `{name}`"))
            })?;
            Ok(post::node_weights(n, &nodes, direction))
        }
        Some(Probe::Weights(w)) => {
            let w = w.as_array().to_vec();
            if w.len() != 2 * n {
                return Err(PyValueError::new_err(format!(
                    "`probe`: {} weights for the {} displacement dofs (2 per node)",
                    w.len(),
                    2 * n
                )));
            }
            Ok(w)
        }
        None => {
            let f = problem
                .nodal_loads()
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let (fx, fy) = f
                .chunks_exact(2)
                .fold((0.0, 0.0), |(a, b), c| (a + c[0], b + c[1]));
            let norm = fx.hypot(fy);
            if norm == 0.0 {
                return Err(PyValueError::new_err(
                    "`probe`: the problem's loads have no net force to measure the reaction \
                     along; give probe=(patch, (dx, dy)) or dof weights",
                ));
            }
            let loaded: Vec<usize> = (0..n)
                .filter(|&k| f[2 * k] != 0.0 || f[2 * k + 1] != 0.0)
                .collect();
            Ok(post::node_weights(n, &loaded, [fx / norm, fy / norm]))
        }
    }
}

/// A finished run of a problem: its final state, its load steps and what they found.
#[pyclass(module = "floecrack._native", name = "Solution", frozen)]
pub(crate) struct Solution {
    solver: Staggered,
    steps: Vec<StepRecord>,
    critical_load: Option<f64>,
    intact_reaction: Option<f64>,
}

/// What a protocol found: its load steps, the critical load of a ramp, the intact reaction
/// of displacement loading.
struct Found {
    steps: Vec<StepRecord>,
    critical_load: Option<f64>,
    intact_reaction: Option<f64>,
}

/// Sets up the solver of `problem` and runs `protocol` on it with the GIL released and the
/// memory guard first (unless `force`), interruptible as `Floe.run` is; `what` names the
/// protocol in the memory guard's message.
fn solve(
    py: Python<'_>,
    problem: &PyProblem,
    solver: Option<PyRef<'_, PySolverOptions>>,
    progress: Option<Py<PyAny>>,
    force: bool,
    what: &str,
    protocol: impl FnOnce(&mut Staggered, &mut Steps) -> Result<Found, RunFailure> + Send,
) -> PyResult<Solution> {
    let problem = problem.problem.clone();
    if !force {
        check_memory(Some(problem.mesh.node_count() as u64), 1, what)?;
    }
    let options = solver.map_or_else(SolverOptions::default, |s| s.options);
    let cancel = Cancel::new();
    let outcome = detached(py, &cancel, progress, |steps| {
        let mut solver = Staggered::new(problem, options).map_err(RunFailure::Setup)?;
        solver.set_cancel(Some(cancel.clone()));
        let found = protocol(&mut solver, steps)?;
        Ok::<_, RunFailure>((solver, found))
    })?;
    let (solver, found) = outcome?;
    Ok(Solution {
        solver,
        steps: found.steps,
        critical_load: found.critical_load,
        intact_reaction: found.intact_reaction,
    })
}

/// Raises the load factor of `problem`'s loads through `options`' ramp until the floe breaks
/// ([`protocols::traction_ramp`]), reporting the force of `probe` as each step's reaction.
/// `progress(index, step_json)` is called after every load step; `force` skips the memory
/// guard.
#[pyfunction]
#[pyo3(signature = (problem, options=None, probe=None, solver=None, progress=None, force=false))]
pub(crate) fn traction_ramp(
    py: Python<'_>,
    problem: PyRef<'_, PyProblem>,
    options: Option<PyRef<'_, PyRampOptions>>,
    probe: Option<Probe<'_>>,
    solver: Option<PyRef<'_, PySolverOptions>>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<Solution> {
    let probe = probe_weights(&problem.problem, probe)?;
    let (mut ramp, fragment_test) = match options {
        Some(o) => (o.options, o.fragment_test),
        None => (RampOptions::default(), false),
    };
    if fragment_test {
        ramp.fracture.fragments = Some(fragments::FragmentOptions::for_mesh(
            problem.problem.mesh.quality().largest_cell,
            problem.problem.material.length_scale,
        ));
    }
    solve(
        py,
        &problem,
        solver,
        progress,
        force,
        "traction_ramp",
        move |solver, steps| {
            let outcome =
                protocols::traction_ramp(solver, &probe, &ramp, |step, _| steps.report(step))
                    .map_err(RunFailure::Solve)?;
            Ok(Found {
                steps: outcome.steps,
                critical_load: outcome.critical_load,
                intact_reaction: None,
            })
        },
    )
}

/// Minimises `problem` at its prescribed displacements (and its loads at factor 1) from the
/// intact state ([`protocols::displacement_loading`]), reporting the force of `probe`
/// before (the intact reaction) and after; broken when min s < `min_phase` and the reaction
/// is below `residual_fraction` of the intact one.
#[pyfunction]
#[pyo3(signature = (problem, probe=None, tolerance=None, max_iterations=None, min_phase=None, residual_fraction=None, solver=None, progress=None, force=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn displacement_loading(
    py: Python<'_>,
    problem: PyRef<'_, PyProblem>,
    probe: Option<Probe<'_>>,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
    min_phase: Option<f64>,
    residual_fraction: Option<f64>,
    solver: Option<PyRef<'_, PySolverOptions>>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<Solution> {
    let probe = probe_weights(&problem.problem, probe)?;
    let ramp = RampOptions::default();
    let mut test = DisplacementFracture::default();
    let criteria = StopCriteria::plain(
        checked(
            "tolerance",
            tolerance.unwrap_or(ramp.criteria.tolerance),
            true,
        )?,
        max_iterations.unwrap_or(ramp.criteria.max_iterations),
    );
    if criteria.max_iterations == 0 {
        return Err(PyValueError::new_err(
            "`max_iterations`: must be at least 1, got 0",
        ));
    }
    if let Some(s) = min_phase {
        test.min_phase = checked("min_phase", s, false)?;
    }
    if let Some(r) = residual_fraction {
        test.residual_fraction = checked("residual_fraction", r, false)?;
    }
    solve(
        py,
        &problem,
        solver,
        progress,
        force,
        "displacement_loading",
        move |solver, steps| {
            solver.set_load_factor(1.0);
            let run = protocols::displacement_loading(solver, &probe, criteria, test)
                .map_err(RunFailure::Solve)?;
            steps.report(&run.step);
            Ok(Found {
                steps: vec![run.step],
                critical_load: None,
                intact_reaction: Some(run.intact_reaction),
            })
        },
    )
}

/// The fragment options of the arguments: `min_fragment_area` None is
/// [`fragments::FragmentOptions::for_mesh`]'s for the mesh's largest cell and ℓ.
fn fragment_options(
    mesh: &Mesh,
    length_scale: f64,
    phase_threshold: Option<f64>,
    min_fragment_area: Option<f64>,
    simplify_tolerance: Option<f64>,
) -> PyResult<fragments::FragmentOptions> {
    let length_scale = checked("length_scale", length_scale, true)?;
    let mut o = fragments::FragmentOptions::for_mesh(mesh.quality().largest_cell, length_scale);
    if let Some(t) = phase_threshold {
        o.phase_threshold = checked("phase_threshold", t, false)?;
    }
    if let Some(a) = min_fragment_area {
        o.min_fragment_area = checked("min_fragment_area", a, false)?;
    }
    if let Some(t) = simplify_tolerance {
        o.simplify_tolerance = Some(checked("simplify_tolerance", t, true)?);
    }
    Ok(o)
}

/// The GeoJSON text of the fragments and the fragment of each triangle.
type FragmentsOut<'py> = (String, Bound<'py, PyArray1<i64>>);

fn fragments_out<'py>(
    py: Python<'py>,
    pieces: &fragments::Fragments,
) -> PyResult<FragmentsOut<'py>> {
    let text = serde_json::to_string(&fragments::geojson(pieces, None))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((text, arrays::index_vector(py, &pieces.triangle_fragment)))
}

/// The fragments of the phase field `phase_field` (one value per node) on `mesh`, with the
/// thickness `thickness` (m, uniform or per node) and the ice `density` (kg/m³); see
/// [`fragment_options`] for the options. Returns `fragments.geojson`'s text and the fragment
/// of each triangle.
#[pyfunction(name = "fragments")]
#[pyo3(signature = (mesh, phase_field, thickness, density=None, length_scale=None, phase_threshold=None, min_fragment_area=None, simplify_tolerance=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn phase_fragments<'py>(
    py: Python<'py>,
    mesh: PyRef<'_, PyMesh>,
    phase_field: PyReadonlyArray1<'_, f64>,
    thickness: ThicknessArg<'_>,
    density: Option<f64>,
    length_scale: Option<f64>,
    phase_threshold: Option<f64>,
    min_fragment_area: Option<f64>,
    simplify_tolerance: Option<f64>,
) -> PyResult<FragmentsOut<'py>> {
    let mesh = &mesh.mesh;
    let s = phase_field.as_array().to_vec();
    if s.len() != mesh.node_count() {
        return Err(PyValueError::new_err(format!(
            "`s`: {} phase-field values for the {} nodes of the mesh",
            s.len(),
            mesh.node_count()
        )));
    }
    let thickness = thickness.thickness(mesh.node_count())?;
    let density = checked("density", density.unwrap_or(ICE_DENSITY), true)?;
    let options = fragment_options(
        mesh,
        length_scale.unwrap_or(PAPER_LENGTH_SCALE),
        phase_threshold,
        min_fragment_area,
        simplify_tolerance,
    )?;
    let elements = Elements::new(mesh, &thickness);
    let pieces = fragments::fragments(mesh, &elements, &s, density, &options);
    fragments_out(py, &pieces)
}

#[pymethods]
impl Solution {
    /// Displacements (n, 2), m: a read-only view of the solver's own array.
    fn displacement<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: the frozen solution owns its solver, which no method changes.
        unsafe { arrays::borrowed(slf, slf.get().solver.displacement(), 2) }
    }

    /// The phase field per node (n,): a read-only view of the solver's own array.
    fn phase_field<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: as for `displacement`.
        unsafe { arrays::borrowed(slf, slf.get().solver.phase_field(), 1) }
    }

    /// The thickness per node (n,), m: a read-only view of the solver's own array.
    fn thickness<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        // SAFETY: as for `displacement`.
        unsafe { arrays::borrowed(slf, &slf.get().solver.elements().nodal_thickness, 1) }
    }

    /// The degraded membrane stress per triangle (m, 3): xx, yy, xy, N/m.
    fn stress<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = &self.solver;
        let fields = post::element_fields(s.discretisation(), s.state());
        arrays::matrix(py, fields.stress.into_iter().flatten().collect(), 3)
    }

    /// The load steps as JSON (a list of `summary.json`'s step dicts).
    fn steps_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.steps).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The first load factor at which the floe broke (a ramp's), or None.
    #[getter]
    fn critical_load(&self) -> Option<f64> {
        self.critical_load
    }

    /// The intact floe's (s ≡ 1) reaction at the prescribed displacement, N (displacement
    /// loading), or None.
    #[getter]
    fn intact_reaction(&self) -> Option<f64> {
        self.intact_reaction
    }

    /// Whether the floe broke: its last step's fracture test held.
    #[getter]
    fn fractured(&self) -> bool {
        self.steps.last().is_some_and(|s| s.fractured)
    }

    /// The elastic energy of the final state, J.
    #[getter]
    fn elastic_energy(&self) -> f64 {
        self.solver.elastic_energy()
    }

    /// The crack-surface energy of the final state, J.
    #[getter]
    fn surface_energy(&self) -> f64 {
        self.solver.surface_energy()
    }

    /// The fragments of the final state (see the module function `fragments`), with the
    /// run's own thickness integrals, density and ℓ.
    #[pyo3(signature = (phase_threshold=None, min_fragment_area=None, simplify_tolerance=None))]
    fn fragments<'py>(
        &self,
        py: Python<'py>,
        phase_threshold: Option<f64>,
        min_fragment_area: Option<f64>,
        simplify_tolerance: Option<f64>,
    ) -> PyResult<FragmentsOut<'py>> {
        let s = &self.solver;
        let material = s.material();
        let options = fragment_options(
            s.mesh(),
            material.length_scale,
            phase_threshold,
            min_fragment_area,
            simplify_tolerance,
        )?;
        let pieces = fragments::fragments(
            s.mesh(),
            s.elements(),
            s.phase_field(),
            material.density,
            &options,
        );
        fragments_out(py, &pieces)
    }
}
