//! `floecrack._native.{Material, SolverOptions, Problem}`: the constants of the ice, the
//! solver's methods, and a floe problem as data ([`floecrack::problem::Problem`]: a mesh, a
//! thickness, a material, Dirichlet conditions and loads) built by methods.

use floecrack::physics::material::{
    FractureModel, Lame, Material, PAPER_POISSON_RATIO, PAPER_YOUNGS_MODULUS, PsiForm, Split,
    SplitMode, ToughnessScaling,
};
use floecrack::physics::thickness::Thickness;
use floecrack::problem::{Component, Dirichlet, Load, PhaseBoundary, PhaseMass, Problem, Support};
use floecrack::solver::{
    Acceleration, ElasticitySolver, Irreversibility, PhaseSolver, SolverOptions,
};
use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::choices::{choice, name_of};
use crate::mesh::PyMesh;

/// A thickness argument: a uniform value (m) or one value per node (m).
#[derive(FromPyObject)]
pub(crate) enum ThicknessArg<'py> {
    Uniform(f64),
    Nodal(PyReadonlyArray1<'py, f64>),
}

impl ThicknessArg<'_> {
    /// The thickness, its values checked against a mesh of `nodes` nodes.
    pub(crate) fn thickness(&self, nodes: usize) -> PyResult<Thickness> {
        match self {
            ThicknessArg::Uniform(h) => {
                if !(h.is_finite() && *h > 0.0) {
                    return Err(PyValueError::new_err(format!(
                        "`thickness`: must be a positive thickness in m, got {h}"
                    )));
                }
                Ok(Thickness::uniform(*h))
            }
            ThicknessArg::Nodal(values) => {
                let values = values.as_array().to_vec();
                if values.len() != nodes {
                    return Err(PyValueError::new_err(format!(
                        "`thickness`: {} nodal values for the {nodes} nodes of the mesh",
                        values.len()
                    )));
                }
                if let Some((node, h)) = values
                    .iter()
                    .enumerate()
                    .find(|(_, h)| !(h.is_finite() && **h > 0.0))
                {
                    return Err(PyValueError::new_err(format!(
                        "`thickness`: node {node} has thickness {h} m; it must be positive and finite"
                    )));
                }
                Ok(Thickness::Nodal(values))
            }
        }
    }
}

/// The elastic and fracture constants of the ice (MODEL.md, Unknowns and energy).
#[pyclass(module = "floecrack._native", name = "Material", frozen)]
#[derive(Clone)]
pub(crate) struct PyMaterial {
    pub(crate) material: Material,
    youngs_modulus: f64,
    poisson_ratio: f64,
    lame: Lame,
}

impl PyMaterial {
    /// The paper's ice ([`Material::default`]).
    fn paper() -> PyMaterial {
        PyMaterial {
            material: Material::default(),
            youngs_modulus: PAPER_YOUNGS_MODULUS,
            poisson_ratio: PAPER_POISSON_RATIO,
            lame: Lame::Paper,
        }
    }
}

/// `value` when it is positive and finite, else ValueError naming `what`.
fn positive(what: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "`{what}`: must be positive, got {value}"
        )))
    }
}

#[pymethods]
impl PyMaterial {
    /// Ice of Young's modulus E (Pa) and Poisson ratio ν, λ from them as `lame` says
    /// ("paper": eq. 8's plane-strain λ; "plane-stress"), toughness G (J/m²), phase-field
    /// length ℓ (m), residual stiffness η, density (kg/m³), the crack-surface energy `model`
    /// ("at2", the paper's; "at1"), the driving energy `psi` ("consistent";
    /// "paper-literal"), the tension–compression `split` ("none"; "volumetric-deviatoric";
    /// "spectral") and its `split_mode` ("full"; "hybrid"), and how G follows the thickness
    /// (`toughness_scaling` "none" or "thickness", about `reference_thickness` m). Every
    /// argument left out is the paper's.
    #[new]
    #[pyo3(signature = (*, youngs_modulus=None, poisson_ratio=None, lame=None, toughness=None, length_scale=None, residual_stiffness=None, density=None, model=None, psi=None, split=None, split_mode=None, toughness_scaling=None, reference_thickness=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        youngs_modulus: Option<f64>,
        poisson_ratio: Option<f64>,
        lame: Option<&str>,
        toughness: Option<f64>,
        length_scale: Option<f64>,
        residual_stiffness: Option<f64>,
        density: Option<f64>,
        model: Option<&str>,
        psi: Option<&str>,
        split: Option<&str>,
        split_mode: Option<&str>,
        toughness_scaling: Option<&str>,
        reference_thickness: Option<f64>,
    ) -> PyResult<Self> {
        let e = positive(
            "youngs_modulus",
            youngs_modulus.unwrap_or(PAPER_YOUNGS_MODULUS),
        )?;
        let nu = poisson_ratio.unwrap_or(PAPER_POISSON_RATIO);
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(PyValueError::new_err(format!(
                "`poisson_ratio`: must lie in (-1, 0.5), got {nu}"
            )));
        }
        let lame: Lame = lame.map_or(Ok(Lame::Paper), |l| choice("lame", l))?;
        let mut m = Material::new(e, nu, lame);
        if let Some(g) = toughness {
            m.toughness = positive("toughness", g)?;
        }
        if let Some(l) = length_scale {
            m.length_scale = positive("length_scale", l)?;
        }
        if let Some(eta) = residual_stiffness {
            m.residual_stiffness = positive("residual_stiffness", eta)?;
            if eta >= 1.0 {
                return Err(PyValueError::new_err(format!(
                    "`residual_stiffness`: must be much smaller than 1, got {eta}"
                )));
            }
        }
        if let Some(rho) = density {
            m.density = positive("density", rho)?;
        }
        if let Some(h) = reference_thickness {
            m.reference_thickness = positive("reference_thickness", h)?;
        }
        if let Some(model) = model {
            m.model = choice::<FractureModel>("model", model)?;
        }
        if let Some(psi) = psi {
            m.psi = choice::<PsiForm>("psi", psi)?;
        }
        if let Some(split) = split {
            m.split = choice::<Split>("split", split)?;
        }
        if let Some(mode) = split_mode {
            m.split_mode = choice::<SplitMode>("split_mode", mode)?;
        }
        if let Some(scaling) = toughness_scaling {
            m.toughness_scaling = choice::<ToughnessScaling>("toughness_scaling", scaling)?;
        }
        if m.split != Split::None && m.psi == PsiForm::PaperLiteral {
            // With a split Ψ⁺ drives the phase field; the literal eq. 2 has no such part.
            return Err(PyValueError::new_err(format!(
                "`split`: \"{}\" needs psi = \"consistent\", got \"paper-literal\"",
                m.split.name()
            )));
        }
        Ok(PyMaterial {
            material: m,
            youngs_modulus: e,
            poisson_ratio: nu,
            lame,
        })
    }

    /// E, Pa.
    #[getter]
    fn youngs_modulus(&self) -> f64 {
        self.youngs_modulus
    }

    /// ν.
    #[getter]
    fn poisson_ratio(&self) -> f64 {
        self.poisson_ratio
    }

    /// How λ follows from E and ν: "paper" or "plane-stress".
    #[getter]
    fn lame(&self) -> String {
        name_of(&self.lame)
    }

    /// λ per metre of thickness, Pa.
    #[getter]
    fn lame_lambda(&self) -> f64 {
        self.material.lambda
    }

    /// μ per metre of thickness, Pa.
    #[getter]
    fn lame_mu(&self) -> f64 {
        self.material.mu
    }

    /// G, J/m².
    #[getter]
    fn toughness(&self) -> f64 {
        self.material.toughness
    }

    /// ℓ, m.
    #[getter]
    fn length_scale(&self) -> f64 {
        self.material.length_scale
    }

    /// η.
    #[getter]
    fn residual_stiffness(&self) -> f64 {
        self.material.residual_stiffness
    }

    /// ρ, kg/m³.
    #[getter]
    fn density(&self) -> f64 {
        self.material.density
    }

    /// "at2" or "at1".
    #[getter]
    fn model(&self) -> String {
        name_of(&self.material.model)
    }

    /// "consistent" or "paper-literal".
    #[getter]
    fn psi(&self) -> String {
        name_of(&self.material.psi)
    }

    /// "none", "volumetric-deviatoric" or "spectral".
    #[getter]
    fn split(&self) -> String {
        name_of(&self.material.split)
    }

    /// "full" or "hybrid".
    #[getter]
    fn split_mode(&self) -> String {
        name_of(&self.material.split_mode)
    }

    /// "none" or "thickness".
    #[getter]
    fn toughness_scaling(&self) -> String {
        name_of(&self.material.toughness_scaling)
    }

    /// h_ref of the toughness scaling, m.
    #[getter]
    fn reference_thickness(&self) -> f64 {
        self.material.reference_thickness
    }

    /// The uniaxial modulus E' = 4μ(λ+μ)/(λ+2μ) per metre of thickness, Pa (MODEL.md,
    /// Reference values).
    #[getter]
    fn uniaxial_modulus(&self) -> f64 {
        self.material.uniaxial_modulus()
    }

    /// The homogeneous critical stress (9/16)·sqrt(E'G/(6ℓ)) of 1 m of ice, N/m (MODEL.md,
    /// Reference values).
    #[getter]
    fn homogeneous_peak_stress(&self) -> f64 {
        self.material.homogeneous_peak_stress()
    }

    fn __repr__(&self) -> String {
        format!(
            "floecrack.Material(youngs_modulus={:?}, poisson_ratio={:?}, lame={:?}, toughness={:?}, length_scale={:?})",
            self.youngs_modulus,
            self.poisson_ratio,
            name_of(&self.lame),
            self.material.toughness,
            self.material.length_scale
        )
    }
}

/// How the staggered solver solves its two systems and accelerates its iteration.
#[pyclass(module = "floecrack._native", name = "SolverOptions", frozen)]
#[derive(Clone)]
pub(crate) struct PySolverOptions {
    pub(crate) options: SolverOptions,
}

#[pymethods]
impl PySolverOptions {
    /// `elasticity` ("reuse", the lagged-factor CG; "direct"; "cg"; "multigrid"), `phase`
    /// ("cg"; "direct"), `acceleration` ("anderson"; "none") with `anderson_depth` (1 to 20),
    /// `irreversibility` ("none", the paper's; "history"; "bound"). Every argument left out
    /// is the library's fast default.
    #[new]
    #[pyo3(signature = (*, elasticity=None, phase=None, acceleration=None, anderson_depth=None, irreversibility=None))]
    fn new(
        elasticity: Option<&str>,
        phase: Option<&str>,
        acceleration: Option<&str>,
        anderson_depth: Option<usize>,
        irreversibility: Option<&str>,
    ) -> PyResult<Self> {
        let mut o = SolverOptions::default();
        if let Some(e) = elasticity {
            o.elasticity = choice::<ElasticitySolver>("elasticity", e)?;
        }
        if let Some(p) = phase {
            o.phase = choice::<PhaseSolver>("phase", p)?;
        }
        if let Some(a) = acceleration {
            o.acceleration = choice::<Acceleration>("acceleration", a)?;
        }
        if let Some(depth) = anderson_depth {
            if !(1..=20).contains(&depth) {
                return Err(PyValueError::new_err(format!(
                    "`anderson_depth`: must lie in 1..=20, got {depth}"
                )));
            }
            o.anderson_depth = depth;
        }
        if let Some(i) = irreversibility {
            o.irreversibility = choice::<Irreversibility>("irreversibility", i)?;
        }
        Ok(PySolverOptions { options: o })
    }

    /// The paper's plain method: direct solves of both systems, no acceleration.
    #[staticmethod]
    fn plain() -> Self {
        PySolverOptions {
            options: SolverOptions::plain(),
        }
    }

    #[getter]
    fn elasticity(&self) -> String {
        name_of(&self.options.elasticity)
    }

    #[getter]
    fn phase(&self) -> String {
        name_of(&self.options.phase)
    }

    #[getter]
    fn acceleration(&self) -> String {
        name_of(&self.options.acceleration)
    }

    #[getter]
    fn anderson_depth(&self) -> usize {
        self.options.anderson_depth
    }

    #[getter]
    fn irreversibility(&self) -> String {
        name_of(&self.options.irreversibility)
    }

    fn __repr__(&self) -> String {
        format!(
            "floecrack.SolverOptions(elasticity={:?}, phase={:?}, acceleration={:?}, anderson_depth={}, irreversibility={:?})",
            self.elasticity(),
            self.phase(),
            self.acceleration(),
            self.options.anderson_depth,
            self.irreversibility()
        )
    }
}

/// A component name: "x", "y" or "both".
fn component(value: &str) -> PyResult<Component> {
    match value {
        "x" => Ok(Component::X),
        "y" => Ok(Component::Y),
        "both" => Ok(Component::Both),
        other => Err(PyValueError::new_err(format!(
            "`component`: expected \"x\", \"y\" or \"both\", got {other:?}"
        ))),
    }
}

/// A floe problem: a mesh, its thickness and material, Dirichlet conditions and loads (at
/// load factor 1: a protocol scales them), the support and the phase field's options.
#[pyclass(module = "floecrack._native", name = "Problem")]
pub(crate) struct PyProblem {
    pub(crate) problem: Problem,
    /// The material as given (E, ν and how λ follows from them).
    material: PyMaterial,
}

impl PyProblem {
    /// Applies `change` (which adds conditions or loads, or sets the support), then
    /// validates the problem; a change that makes it invalid is undone and its error raised
    /// as ValueError.
    fn changed(&mut self, change: impl FnOnce(&mut Problem)) -> PyResult<()> {
        let p = &mut self.problem;
        let before = (
            p.dirichlet.len(),
            p.loads.len(),
            p.phase_dirichlet.len(),
            p.support,
        );
        change(p);
        if let Err(e) = p.validate() {
            p.dirichlet.truncate(before.0);
            p.loads.truncate(before.1);
            p.phase_dirichlet.truncate(before.2);
            p.support = before.3;
            return Err(PyValueError::new_err(e.to_string()));
        }
        Ok(())
    }
}

#[pymethods]
impl PyProblem {
    /// The problem on `mesh` of `thickness` (a uniform value or one value per node, m) and
    /// `material` (the paper's ice by default), with no conditions and no loads, held by its
    /// Dirichlet conditions, s = 1 on the boundary and the consistent phase-field mass.
    #[new]
    #[pyo3(signature = (mesh, thickness, material=None))]
    fn new(
        mesh: PyRef<'_, PyMesh>,
        thickness: ThicknessArg<'_>,
        material: Option<PyRef<'_, PyMaterial>>,
    ) -> PyResult<Self> {
        let thickness = thickness.thickness(mesh.mesh.node_count())?;
        let material = match material {
            Some(m) => m.clone(),
            None => PyMaterial::paper(),
        };
        Ok(PyProblem {
            problem: Problem::new(mesh.mesh.clone(), thickness, material.material),
            material,
        })
    }

    /// Holds `component` ("x", "y" or "both") of every node of the patch called `patch` at
    /// `value` m (times the load factor when `scaled`). A dof held by an earlier condition
    /// keeps the earlier value.
    #[pyo3(signature = (patch, component="both", value=0.0, scaled=false))]
    fn dirichlet_patch(
        &mut self,
        patch: &str,
        component: &str,
        value: f64,
        scaled: bool,
    ) -> PyResult<()> {
        let mut condition = Dirichlet::patch(patch, self::component(component)?, value);
        condition.scaled = scaled;
        self.changed(|p| p.dirichlet.push(condition))
    }

    /// As `dirichlet_patch`, at the nodes `nodes`.
    #[pyo3(signature = (nodes, component="both", value=0.0, scaled=false))]
    fn dirichlet_nodes(
        &mut self,
        nodes: Vec<usize>,
        component: &str,
        value: f64,
        scaled: bool,
    ) -> PyResult<()> {
        let mut condition = Dirichlet::nodes(nodes, self::component(component)?, value);
        condition.scaled = scaled;
        self.changed(|p| p.dirichlet.push(condition))
    }

    /// A constant traction (tx, ty) in N/m on the patch called `patch`.
    fn traction(&mut self, patch: &str, traction: [f64; 2]) -> PyResult<()> {
        self.changed(|p| p.loads.push(Load::traction(patch, traction)))
    }

    /// A pressure in N/m (positive pushes into the floe) on the patch called `patch`.
    fn pressure(&mut self, patch: &str, pressure: f64) -> PyResult<()> {
        let patch = patch.to_string();
        self.changed(|p| p.loads.push(Load::Pressure { patch, pressure }))
    }

    /// A force (fx, fy) in N at the boundary point nearest `at` (x, y in m), spread along the
    /// boundary over `width` m by a smooth kernel that integrates to 1.
    fn point_force(&mut self, at: [f64; 2], force: [f64; 2], width: f64) -> PyResult<()> {
        self.changed(|p| p.loads.push(Load::Point { at, force, width }))
    }

    /// A force (fx, fy) in N at the node `node`.
    fn nodal_force(&mut self, node: usize, force: [f64; 2]) -> PyResult<()> {
        self.changed(|p| p.loads.push(Load::Nodal { node, force }))
    }

    /// Holds the phase field at `value` at the nodes `nodes` (0: a crack already there).
    fn fix_phase(&mut self, nodes: Vec<usize>, value: f64) -> PyResult<()> {
        self.changed(|p| p.phase_dirichlet.extend(nodes.iter().map(|&n| (n, value))))
    }

    /// How the floe is held: "held" (by its Dirichlet conditions) or "free" (by nothing:
    /// inertia relief balances the loads; no Dirichlet condition is allowed).
    #[getter]
    fn support(&self) -> String {
        name_of(&self.problem.support)
    }

    #[setter]
    fn set_support(&mut self, support: &str) -> PyResult<()> {
        let support: Support = choice("support", support)?;
        self.changed(|p| p.support = support)
    }

    /// The phase-field boundary condition: "dirichlet" (s = 1 on the boundary, the paper's)
    /// or "natural".
    #[getter]
    fn phase_boundary(&self) -> String {
        name_of(&self.problem.model.phase_boundary)
    }

    #[setter]
    fn set_phase_boundary(&mut self, value: &str) -> PyResult<()> {
        self.problem.model.phase_boundary = choice::<PhaseBoundary>("phase_boundary", value)?;
        Ok(())
    }

    /// The phase-field mass: "consistent" (the paper's) or "lumped".
    #[getter]
    fn phase_mass(&self) -> String {
        name_of(&self.problem.model.phase_mass)
    }

    #[setter]
    fn set_phase_mass(&mut self, value: &str) -> PyResult<()> {
        self.problem.model.phase_mass = choice::<PhaseMass>("phase_mass", value)?;
        Ok(())
    }

    /// The material.
    #[getter]
    fn material(&self) -> PyMaterial {
        self.material.clone()
    }

    /// The number of Dirichlet conditions.
    #[getter]
    fn dirichlet_count(&self) -> usize {
        self.problem.dirichlet.len()
    }

    /// The number of loads.
    #[getter]
    fn load_count(&self) -> usize {
        self.problem.loads.len()
    }

    /// The number of nodes of the mesh.
    #[getter]
    fn node_count(&self) -> usize {
        self.problem.mesh.node_count()
    }
}
