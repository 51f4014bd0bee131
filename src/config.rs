//! The run configuration: TOML tables with built-in defaults (the paper's section 3.3 setup),
//! `--set KEY=VALUE` overrides, and validation that names the key, the value and where it came
//! from (file and line, or the override).
//!
//! Every field has a default, so an empty file (or no file) is the paper's setup. After
//! [`Config::resolve`] every optional field holds the value the run will use, so writing the
//! resolved configuration back out reproduces the run exactly.

pub use crate::material::{FractureModel, Lame, PsiForm, Split, SplitMode, ToughnessScaling};
pub use crate::mesh::Diagonal;
pub use crate::problem::{PhaseBoundary, PhaseMass, Support};
pub use crate::protocols::{Breaking, Search, StartFrom};
pub use crate::solver::{
    Acceleration, ElasticitySolver, InnerTolerance, Irreversibility, PhaseSolver,
};
pub use crate::thickness::Sampling;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// What was wrong with the input, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The dotted key at fault (`mesh.nx`), when one key is to blame.
    pub key: Option<String>,
    /// Where the value came from: `config.toml line 4`, `--set mesh.nx=0`, or a default.
    pub location: Option<String>,
    /// What is wrong, with the value.
    pub message: String,
}

impl ConfigError {
    /// An error about one key.
    pub fn key(key: &str, message: impl Into<String>) -> Self {
        ConfigError {
            key: Some(key.to_string()),
            location: None,
            message: message.into(),
        }
    }

    /// An error not tied to a single key.
    pub fn general(message: impl Into<String>) -> Self {
        ConfigError {
            key: None,
            location: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(location) = &self.location {
            write!(f, "{location}: ")?;
        }
        if let Some(key) = &self.key {
            write!(f, "`{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ConfigError {}

/// The whole configuration of one floe run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub floe: FloeConfig,
    pub mesh: MeshConfig,
    pub material: MaterialConfig,
    pub thickness: ThicknessConfig,
    pub boundary: BoundaryConfig,
    pub loading: LoadingConfig,
    pub solver: SolverConfig,
    pub fracture: FractureConfig,
    /// `[[loads]]`: loads on any part of the boundary; when present they replace the paper's
    /// edge conditions (`boundary.right` and the left-edge loadings).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadConfig>,
}

/// The floe's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FloeShape {
    /// [0, width] × [0, height].
    Rectangle,
    /// An outline with optional holes, inline or from a GeoJSON file.
    Polygon,
}

/// A named group of a polygon floe's edges, a boundary patch of its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchConfig {
    pub name: String,
    /// Indices of outline edges (edge k joins vertex k and k + 1, in the order given).
    pub edges: Vec<usize>,
}

/// The floe: the paper's rectangle (lower-left corner at the origin, m) or a polygon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FloeConfig {
    pub shape: FloeShape,
    pub width: f64,
    pub height: f64,
    /// `polygon`: the outline's vertices [x, y] in m, in either orientation.
    pub outline: Vec<[f64; 2]>,
    /// `polygon`: the holes, each a ring of vertices.
    pub holes: Vec<Vec<[f64; 2]>>,
    /// `polygon`: a GeoJSON file with the polygon (read into `outline` and `holes` when the
    /// configuration is loaded, so the resolved configuration stands alone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// `polygon`: named groups of outline edges.
    pub patches: Vec<PatchConfig>,
}

impl Default for FloeConfig {
    fn default() -> Self {
        FloeConfig {
            shape: FloeShape::Rectangle,
            width: 1000.0,
            height: 1000.0,
            outline: Vec::new(),
            holes: Vec::new(),
            file: None,
            patches: Vec::new(),
        }
    }
}

/// How the floe is meshed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshKind {
    /// The paper's `nx` × `ny` squares of the rectangle, each split in two triangles.
    Structured,
    /// A constrained Delaunay triangulation of the floe, graded near thin ice and loads.
    Delaunay,
    /// A Gmsh MSH 4.1 file.
    Gmsh,
}

/// The mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshConfig {
    pub kind: MeshKind,
    pub nx: usize,
    pub ny: usize,
    pub diagonal: Diagonal,
    /// `delaunay`: the largest cell away from thin ice and loads, m.
    pub cell_size: f64,
    /// `delaunay`: the cell within the thin-ice bands and near loaded points, m (default
    /// d_m/2: four cells across a band's full-depth core of width 2 d_m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fine_cell_size: Option<f64>,
    /// `delaunay`: the smallest angle of a triangle, degrees.
    pub min_angle: f64,
    /// `gmsh`: the MSH file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            kind: MeshKind::Structured,
            nx: 200,
            ny: 200,
            diagonal: Diagonal::Right,
            cell_size: 20.0,
            fine_cell_size: None,
            min_angle: 25.0,
            file: None,
        }
    }
}

/// What a `[[loads]]` entry is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadKind {
    /// A traction (N/m) or pressure on a patch.
    Traction,
    /// A prescribed displacement (m) of a patch.
    Displacement,
    /// A force (N) at a boundary point, spread over `width`.
    Force,
    /// A discrete-element model's contact forces from a CSV file: rows
    /// `other_id, Fx, Fy, px, py, torque, overlap`, each a `force` (read into `force` entries
    /// when the configuration is loaded).
    Contacts,
}

/// One `[[loads]]` entry; which keys apply depends on `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadConfig {
    pub kind: LoadKind,
    /// `traction`, `displacement`: the patch's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patch: Option<String>,
    /// `traction`: [tx, ty], N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traction: Option<[f64; 2]>,
    /// `traction`: a pressure in N/m, positive into the floe (instead of `traction`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    /// `displacement`: m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ux: Option<f64>,
    /// `displacement`: m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uy: Option<f64>,
    /// `displacement`: scaled by the load factor (default: fixed).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub scaled: bool,
    /// `force`: the point [x, y], m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<[f64; 2]>,
    /// `force`: [fx, fy], N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<[f64; 2]>,
    /// `force`, `contacts`: the width of boundary the force is spread over, m (default two
    /// cells there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// `contacts`: the CSV file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// `force` read from a contacts file: the file and its line, the other floe's id, the
    /// torque and the overlap (recorded, not used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactRecord>,
}

/// Where a `force` load read from a contacts file came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactRecord {
    pub file: String,
    pub line: usize,
    pub other_id: f64,
    pub torque: f64,
    pub overlap: f64,
}

/// Elastic and fracture constants (docs/model.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialConfig {
    /// E in Pa.
    pub youngs_modulus: f64,
    /// ν, dimensionless.
    pub poisson_ratio: f64,
    /// G in J/m² (energy per metre of crack for the 1 m reference thickness).
    pub toughness: f64,
    /// ℓ in m.
    pub length_scale: f64,
    /// η, dimensionless residual stiffness.
    pub residual_stiffness: f64,
    pub lame: Lame,
    pub psi: PsiForm,
    /// The tension–compression split of Ψ (docs/model.md, Tension–compression split).
    pub split: Split,
    /// How the split enters the displacement half-step.
    pub split_mode: SplitMode,
    /// ρ in kg/m³ (free floes' rigid-body inertia, fragment masses).
    pub density: f64,
    /// The crack-surface energy: `at2` (the paper's) or `at1` (an elastic stage).
    pub model: FractureModel,
    /// `none` (G everywhere) or `thickness` (G·h/h_ref).
    pub toughness_scaling: ToughnessScaling,
    /// h_ref of `toughness_scaling = "thickness"`, m.
    pub reference_thickness: f64,
}

impl Default for MaterialConfig {
    fn default() -> Self {
        use crate::material::*;
        MaterialConfig {
            youngs_modulus: PAPER_YOUNGS_MODULUS,
            poisson_ratio: PAPER_POISSON_RATIO,
            toughness: PAPER_TOUGHNESS,
            length_scale: PAPER_LENGTH_SCALE,
            residual_stiffness: PAPER_RESIDUAL_STIFFNESS,
            lame: Lame::Paper,
            psi: PsiForm::Consistent,
            split: Split::None,
            split_mode: SplitMode::Full,
            density: ICE_DENSITY,
            model: FractureModel::At2,
            toughness_scaling: ToughnessScaling::None,
            reference_thickness: 1.0,
        }
    }
}

impl From<&MaterialConfig> for crate::material::Material {
    /// The material a `[material]` table describes.
    fn from(m: &MaterialConfig) -> Self {
        let mut material =
            crate::material::Material::new(m.youngs_modulus, m.poisson_ratio, m.lame);
        material.toughness = m.toughness;
        material.length_scale = m.length_scale;
        material.residual_stiffness = m.residual_stiffness;
        material.psi = m.psi;
        material.split = m.split;
        material.split_mode = m.split_mode;
        material.density = m.density;
        material.model = m.model;
        material.toughness_scaling = m.toughness_scaling;
        material.reference_thickness = m.reference_thickness;
        material
    }
}

/// Which thickness model (docs/model.md, Stochastic thickness).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThicknessKind {
    Uniform,
    Line,
    Dfn,
    Segments,
    /// Gridded values from a file (`thickness.file`), interpolated bilinearly.
    Grid,
    /// One value per mesh node (`thickness.file`, or given in memory by a library caller),
    /// interpolated linearly on each triangle.
    Nodal,
}

/// One explicit thin-ice segment: endpoints in metres, thickness along it in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentConfig {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub height: f64,
}

/// The thickness field. Keys that belong to another `kind` are kept but not used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThicknessConfig {
    pub kind: ThicknessKind,
    /// Intact thickness h0 in m.
    pub value: f64,
    /// Floor h_min in m.
    pub floor: f64,
    /// d_m in m: the half-width of the band at the full thin-ice height.
    pub mollifier_width: f64,
    /// σ of exp(−ξ²/(2σ)) (as printed in the paper, not squared).
    pub mollifier_spread: f64,
    pub sampling: Sampling,
    /// `line`: thickness along the line, in m.
    pub height: f64,
    /// `line`: centre in m (default: the floe's centre).
    pub center: Option<[f64; 2]>,
    /// `line`: angle in degrees from the x axis (90 = vertical).
    pub angle: f64,
    /// `line`: length in m (default: the floe's height, so a vertical line spans the floe).
    pub length: Option<f64>,
    /// `dfn`: number of segments K.
    pub count: usize,
    /// `dfn`: the seed of the random stream.
    pub seed: u64,
    /// `dfn`: the member of an ensemble (the ChaCha stream); 0 for a single floe.
    pub sample: u64,
    /// `dfn`: range of segment lengths in m.
    pub length_range: [f64; 2],
    /// `dfn`: range of segment heights in m (default: [0, value]).
    pub height_range: Option<[f64; 2]>,
    /// `dfn`: range of angles in degrees.
    pub angle_range: [f64; 2],
    /// `segments`: the explicit list.
    pub segments: Vec<SegmentConfig>,
    /// `grid`: a CSV of x, y, h on a regular grid or an ESRI ASCII raster; `nodal`: one
    /// value per mesh node, a line each, in the mesh's node order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
}

impl Default for ThicknessConfig {
    fn default() -> Self {
        ThicknessConfig {
            kind: ThicknessKind::Uniform,
            value: 1.0,
            floor: crate::thickness::DEFAULT_FLOOR,
            mollifier_width: crate::thickness::PAPER_MOLLIFIER_WIDTH,
            mollifier_spread: crate::thickness::PAPER_MOLLIFIER_SPREAD,
            sampling: Sampling::Nodal,
            height: 0.2,
            center: None,
            angle: 90.0,
            length: None,
            count: 10,
            seed: 1,
            sample: 0,
            length_range: [500.0, 1500.0],
            height_range: None,
            angle_range: [0.0, 360.0],
            segments: Vec::new(),
            file: None,
        }
    }
}

/// Right-edge condition (docs/model.md, Boundary conditions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RightEdge {
    /// u = 0 (the paper).
    Clamped,
    /// u1 = 0 on the edge, u2 = 0 at its lowest node only.
    Roller,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoundaryConfig {
    pub right: RightEdge,
    /// `held` by the Dirichlet conditions (the paper's right edge, or displacement loads), or
    /// `free` (inertia relief; only with `[[loads]]` and no displacement load).
    pub support: Support,
}

impl Default for BoundaryConfig {
    fn default() -> Self {
        BoundaryConfig {
            right: RightEdge::Clamped,
            support: Support::Held,
        }
    }
}

/// The load on the left edge (docs/model.md, Boundary conditions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadingKind {
    /// u1 = −D (eq. 11, the edge moves away from the floe).
    Tension,
    /// u1 = +D.
    Compression,
    /// u2 = D̄ (eq. 12).
    Shear,
    /// A pulling traction L along −e1, raised in steps until fracture (eq. 13, section 3.3).
    TractionRamp,
}

impl LoadingKind {
    /// Whether the left edge is displacement-controlled.
    pub fn is_displacement(self) -> bool {
        !matches!(self, LoadingKind::TractionRamp)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadingConfig {
    pub kind: LoadingKind,
    /// Prescribed displacement magnitude in m (default 5e-3, or 5e-2 for shear).
    pub displacement: Option<f64>,
    /// First traction of the ramp, N/m.
    pub start: f64,
    /// Traction increment, N/m.
    pub step: f64,
    /// Last traction tried, N/m.
    pub max: f64,
    /// How the critical load is searched for among the ramp's loads.
    pub search: Search,
    /// ϵ of the traction ramp's load steps (default: `solver.tolerance`).
    pub tolerance: Option<f64>,
    /// The traction ramp's steps also stop only when the contraction's error estimate
    /// change·ρ/(1 − ρ) is below ϵ (docs/model.md, Staggered minimisation).
    pub rate_aware: bool,
    /// How accurately the iterative linear solves of the traction ramp's steps solve.
    pub inner_tolerance: InnerTolerance,
    /// How a traction ramp's step iterates once the floe has started to break.
    pub breaking: Breaking,
}

impl Default for LoadingConfig {
    fn default() -> Self {
        let ramp = crate::protocols::RampOptions::default();
        LoadingConfig {
            kind: LoadingKind::TractionRamp,
            displacement: None,
            start: ramp.start,
            step: ramp.step,
            max: ramp.max,
            search: ramp.search,
            tolerance: None,
            rate_aware: ramp.criteria.rate_aware,
            inner_tolerance: ramp.criteria.inner,
            breaking: ramp.breaking,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverConfig {
    /// ϵ: stop when max|s − s_prev| < ϵ.
    pub tolerance: f64,
    /// N: the most staggered iterations per load step.
    pub max_iterations: usize,
    pub start: StartFrom,
    /// Under traction control, end a load step's iterations as soon as the fracture test holds.
    pub early_stop: bool,
    pub phase_bc: PhaseBoundary,
    pub phase_mass: PhaseMass,
    /// How the elasticity system of each iteration is solved.
    pub elasticity_solver: ElasticitySolver,
    /// How the phase-field system of each iteration is solved.
    pub phase_solver: PhaseSolver,
    /// Acceleration of the staggered fixed-point iteration.
    pub acceleration: Acceleration,
    /// Anderson acceleration: the number of past iterations it combines.
    pub anderson_depth: usize,
    /// `none` (the paper: s heals), `history` (max of the driving energy) or `bound`
    /// (s ≤ s of the last accepted step).
    pub irreversibility: Irreversibility,
}

impl Default for SolverConfig {
    fn default() -> Self {
        let ramp = crate::protocols::RampOptions::default();
        let model = crate::problem::ModelOptions::default();
        let solver = crate::solver::SolverOptions::default();
        SolverConfig {
            tolerance: ramp.criteria.tolerance,
            max_iterations: ramp.criteria.max_iterations,
            start: ramp.start_from,
            early_stop: ramp.early_stop,
            phase_bc: model.phase_boundary,
            phase_mass: model.phase_mass,
            elasticity_solver: solver.elasticity,
            phase_solver: solver.phase,
            acceleration: solver.acceleration,
            anderson_depth: solver.anderson_depth,
            irreversibility: solver.irreversibility,
        }
    }
}

/// The tests of complete fracture (docs/model.md, Critical stress).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FractureConfig {
    /// s*: fracture needs min s below this.
    pub min_phase: f64,
    /// Traction loading: fracture needs max |u| above this, in m.
    pub min_displacement: f64,
    /// Displacement loading: fracture needs the reaction below this fraction of the intact one.
    pub residual_fraction: f64,
    /// Traction ramp: once the critical load is found, settle the crack under displacement
    /// control of the loaded dofs (docs/model.md, Settled cracks), and report that state.
    pub settle: bool,
    /// A settle step that has separated the floe ends when the total potential falls by less
    /// than this fraction over ten iterations (0: iterate to convergence).
    pub settle_plateau: f64,
    /// A triangle is broken when its smallest nodal s is below this (fragments).
    pub phase_threshold: f64,
    /// Fragments smaller than this (m²) merge into a neighbour (default: (2·max(h, 2ℓ))²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_fragment_area: Option<f64>,
    /// The traction ramp's test of fracture: `paper` (min s and max |u|) or `fragments` (at
    /// least two fragments).
    pub test: FractureTest,
}

/// Which test says that a traction-loaded floe has broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FractureTest {
    /// min s < `min_phase` and max |u| > `min_displacement` (paper section 3.3).
    Paper,
    /// At least two fragments.
    Fragments,
}

impl Default for FractureConfig {
    fn default() -> Self {
        let traction = crate::protocols::RampOptions::default().fracture;
        let displacement = crate::protocols::DisplacementFracture::default();
        FractureConfig {
            min_phase: traction.min_phase,
            min_displacement: traction.min_displacement,
            residual_fraction: displacement.residual_fraction,
            settle: true,
            settle_plateau: 1e-3,
            phase_threshold: 0.5,
            min_fragment_area: None,
            test: FractureTest::Paper,
        }
    }
}

/// Where a configuration came from, so that errors can point at it.
#[derive(Debug, Clone, Default)]
pub struct ConfigSource {
    /// The file's name as the user gave it, and its text.
    pub file: Option<(String, String)>,
    /// The `--set` overrides, in order, as given.
    pub overrides: Vec<String>,
}

/// What a library caller gives in memory instead of a file the configuration would name
/// (the Python bindings' meshes and nodal thickness arrays): a mesh for `mesh.kind =
/// "gmsh"` without `file`, nodal values for `thickness.kind = "nodal"` without `file`.
/// They are checked as the files would be.
#[derive(Debug, Clone, Copy, Default)]
pub struct Supplied<'a> {
    pub mesh: Option<&'a crate::mesh::Mesh>,
    /// m, one value per node of the mesh, in its node order.
    pub nodal_thickness: Option<&'a [f64]>,
}

/// The most lines of a random thickness network (`thickness.count`): each line is a band
/// the mesh must resolve, so ten thousand already needs a mesh finer than any machine holds.
pub const MAX_NETWORK_LINES: usize = 10_000;

/// The largest magnitude of a length or coordinate, m (a million kilometres): beyond it,
/// squares of lengths overflow double precision in the geometry.
pub const COORDINATE_LIMIT: f64 = 1e9;

impl ConfigSource {
    /// The name and text of a configuration file (`None` for no file), or an error naming
    /// the file that cannot be read.
    pub fn read_file(path: Option<&Path>) -> Result<Option<(String, String)>, ConfigError> {
        let Some(p) = path else { return Ok(None) };
        let text =
            crate::input::read_text(p, crate::input::CONFIG_LIMIT).map_err(|e| ConfigError {
                key: None,
                location: Some(p.display().to_string()),
                message: format!("cannot read the configuration file: {e}"),
            })?;
        Ok(Some((p.display().to_string(), text)))
    }

    /// Points an error at the override or the file line that set its key.
    fn locate(&self, mut error: ConfigError) -> ConfigError {
        if error.location.is_some() {
            return error;
        }
        if let Some(key) = &error.key {
            let base = key.split('[').next().unwrap_or(key);
            if let Some(o) = self
                .overrides
                .iter()
                .rev()
                .find(|o| o.split('=').next().map(str::trim) == Some(base))
            {
                error.location = Some(format!("--set {o}"));
            } else if let Some((name, text)) = &self.file {
                error.location = Some(match find_key_line(text, key) {
                    Some(line) => format!("{name} line {line}"),
                    None => format!("{name} (default value)"),
                });
            } else {
                error.location = Some("built-in default".to_string());
            }
        }
        error
    }
}

impl Config {
    /// The paper's section 3.3 setup (every default).
    pub fn paper() -> Self {
        Config::default()
    }

    /// Reads a configuration file (or the defaults when `path` is `None`), applies the
    /// `--set` overrides, resolves the defaults that depend on other keys and validates it.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Config, ConfigError> {
        let source = ConfigSource {
            file: ConfigSource::read_file(path)?,
            overrides: overrides.to_vec(),
        };
        Config::from_source(&source)
    }

    /// Like [`Config::load`], from text already in memory.
    pub fn from_source(source: &ConfigSource) -> Result<Config, ConfigError> {
        Config::from_source_with(source, Supplied::default())
    }

    /// Like [`Config::from_source`], with a mesh or nodal thickness given in memory in
    /// place of the files (see [`Supplied`]); the run then needs the same data
    /// ([`crate::experiment::Floe::with_data`]).
    pub fn from_source_with(
        source: &ConfigSource,
        supplied: Supplied<'_>,
    ) -> Result<Config, ConfigError> {
        let mut table = toml::Table::new();
        if let Some((name, text)) = &source.file {
            // Deserialising the file alone first gives messages with its line numbers.
            toml::from_str::<Config>(text).map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: humanise(e.to_string().trim_end()),
            })?;
            table = text.parse::<toml::Table>().map_err(|e| ConfigError {
                key: None,
                location: Some(name.clone()),
                message: humanise(e.to_string().trim_end()),
            })?;
            // Some errors (an over-long array) carry no position: find the key to blame.
            if let Some((key, message)) = blame_key(&table) {
                return Err(source.locate(ConfigError::key(&key, message)));
            }
        }
        for o in &source.overrides {
            apply_override(&mut table, o)?;
            if let Err(e) = Config::deserialize(toml::Value::Table(table.clone())) {
                let (key, message) = blame_key(&table).unwrap_or_else(|| {
                    let key = o.split('=').next().unwrap_or_default().trim().to_string();
                    (key, humanise(e.message().trim_end()))
                });
                return Err(source.locate(ConfigError::key(&key, message)));
            }
        }
        let mut config =
            Config::deserialize(toml::Value::Table(table)).map_err(|e| ConfigError {
                key: None,
                location: None,
                message: humanise(e.message()),
            })?;
        let base = source
            .file
            .as_ref()
            .and_then(|(name, _)| Path::new(name).parent().map(Path::to_path_buf))
            .unwrap_or_default();
        config.resolve_files(&base).map_err(|e| source.locate(e))?;
        config.resolve();
        // The floe first: a bad polygon would otherwise show up as a strange default.
        config
            .validate_floe_with(supplied)
            .map_err(|e| source.locate(e))?;
        config.validate().map_err(|e| source.locate(e))?;
        Ok(config)
    }

    /// Fills every optional key with the value the run will use.
    pub fn resolve(&mut self) {
        let (center, length) = (self.line_center(), self.line_length());
        let t = &mut self.thickness;
        t.center.get_or_insert(center);
        t.length.get_or_insert(length);
        t.height_range.get_or_insert([0.0, t.value]);
        self.loading.displacement = Some(self.displacement());
        self.loading.tolerance.get_or_insert(self.solver.tolerance);
    }

    /// The prescribed displacement magnitude D in m: `loading.displacement`, or by default
    /// 5e-3 m (5e-2 m for shear), the paper's D and D̄.
    pub fn displacement(&self) -> f64 {
        self.loading
            .displacement
            .unwrap_or(match self.loading.kind {
                LoadingKind::Shear => 5e-2,
                _ => 5e-3,
            })
    }

    /// The centre of a `line` thickness: `thickness.center`, or the floe's centre.
    pub fn line_center(&self) -> [f64; 2] {
        let [lo, hi] = self.extent();
        self.thickness
            .center
            .unwrap_or([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])])
    }

    /// The length of a `line` thickness: `thickness.length`, or the floe's height (a
    /// vertical line then spans the floe).
    pub fn line_length(&self) -> f64 {
        let [lo, hi] = self.extent();
        self.thickness.length.unwrap_or(hi[1] - lo[1])
    }

    /// The floe's bounding box [lower-left, upper-right], m: the rectangle, or the box of a
    /// polygon's outline (a Gmsh floe's is known only from its mesh: the rectangle's keys
    /// stand in).
    pub fn extent(&self) -> [[f64; 2]; 2] {
        let f = &self.floe;
        if f.shape == FloeShape::Polygon && !f.outline.is_empty() {
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in &f.outline {
                for c in 0..2 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
            [lo, hi]
        } else {
            [[0.0, 0.0], [f.width, f.height]]
        }
    }

    /// Checks ranges; the error names the key and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        fn positive(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be a positive number, got {}", shown(v)),
                ))
            }
        }
        fn non_negative(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be zero or positive, got {}", shown(v)),
                ))
            }
        }
        fn finite(key: &str, v: f64) -> Result<(), ConfigError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!("must be a finite number, got {}", shown(v)),
                ))
            }
        }
        fn coordinate(key: &str, v: f64) -> Result<(), ConfigError> {
            if !(v.is_finite() && v.abs() <= COORDINATE_LIMIT) {
                return Err(ConfigError::key(
                    key,
                    format!(
                        "must be a length or coordinate within ±{COORDINATE_LIMIT:e} m, got {}",
                        shown(v)
                    ),
                ));
            }
            Ok(())
        }
        fn range(key: &str, r: [f64; 2], min: f64) -> Result<(), ConfigError> {
            if r[0].is_finite() && r[1].is_finite() && r[0] >= min && r[1] >= r[0] {
                Ok(())
            } else {
                Err(ConfigError::key(
                    key,
                    format!(
                        "must be [low, high] with {min} <= low <= high, got [{}, {}]",
                        r[0], r[1]
                    ),
                ))
            }
        }
        positive("floe.width", self.floe.width)?;
        positive("floe.height", self.floe.height)?;
        coordinate("floe.width", self.floe.width)?;
        coordinate("floe.height", self.floe.height)?;
        if self.mesh.nx == 0 {
            return Err(ConfigError::key("mesh.nx", "must be at least 1, got 0"));
        }
        if self.mesh.ny == 0 {
            return Err(ConfigError::key("mesh.ny", "must be at least 1, got 0"));
        }
        let nodes = (self.mesh.nx as u128 + 1) * (self.mesh.ny as u128 + 1);
        if nodes > u32::MAX as u128 / 4 {
            return Err(ConfigError::key(
                "mesh.nx",
                format!(
                    "mesh {} x {} is too large ({nodes} nodes)",
                    self.mesh.nx, self.mesh.ny
                ),
            ));
        }
        let m = &self.material;
        positive("material.youngs_modulus", m.youngs_modulus)?;
        let nu = m.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(ConfigError::key(
                "material.poisson_ratio",
                format!("must lie in (-1, 0.5), got {}", shown(nu)),
            ));
        }
        positive("material.toughness", m.toughness)?;
        positive("material.length_scale", m.length_scale)?;
        positive("material.reference_thickness", m.reference_thickness)?;
        positive("material.residual_stiffness", m.residual_stiffness)?;
        if m.residual_stiffness >= 1.0 {
            return Err(ConfigError::key(
                "material.residual_stiffness",
                format!("must be much smaller than 1, got {}", m.residual_stiffness),
            ));
        }
        if m.split != Split::None && m.psi == PsiForm::PaperLiteral {
            // With a split Ψ⁺ drives the phase field; the literal eq. 2 has no such part.
            return Err(ConfigError::key(
                "material.split",
                format!(
                    "`{}` needs material.psi = \"consistent\", got material.psi = \"paper-literal\"",
                    m.split.name()
                ),
            ));
        }
        let t = &self.thickness;
        positive("thickness.value", t.value)?;
        positive("thickness.floor", t.floor)?;
        if t.floor > t.value {
            return Err(ConfigError::key(
                "thickness.floor",
                format!(
                    "must not exceed the intact thickness thickness.value = {}, got {}",
                    shown(t.value),
                    shown(t.floor)
                ),
            ));
        }
        non_negative("thickness.mollifier_width", t.mollifier_width)?;
        positive("thickness.mollifier_spread", t.mollifier_spread)?;
        // Every key is checked whatever the kind, so that a later `--set thickness.kind=...`
        // never meets a value that was silently wrong.
        non_negative("thickness.height", t.height)?;
        finite("thickness.angle", t.angle)?;
        if let Some(l) = t.length {
            positive("thickness.length", l)?;
        }
        if t.count > MAX_NETWORK_LINES {
            return Err(ConfigError::key(
                "thickness.count",
                format!(
                    "must be at most {MAX_NETWORK_LINES} lines (the paper's networks have 10), got {}",
                    t.count
                ),
            ));
        }
        range("thickness.length_range", t.length_range, 0.0)?;
        if let Some(r) = t.height_range {
            range("thickness.height_range", r, 0.0)?;
        }
        range("thickness.angle_range", t.angle_range, f64::NEG_INFINITY)?;
        if let Some(c) = t.center {
            coordinate("thickness.center", c[0])?;
            coordinate("thickness.center", c[1])?;
        }
        if let Some(l) = t.length {
            coordinate("thickness.length", l)?;
        }
        coordinate("thickness.length_range", t.length_range[1])?;
        for (i, s) in t.segments.iter().enumerate() {
            let key = format!("thickness.segments[{i}]");
            for v in [s.a[0], s.a[1]] {
                coordinate(&format!("{key}.a"), v)?;
            }
            for v in [s.b[0], s.b[1]] {
                coordinate(&format!("{key}.b"), v)?;
            }
            non_negative(&format!("{key}.height"), s.height)?;
        }
        if t.kind == ThicknessKind::Segments && t.segments.is_empty() {
            return Err(ConfigError::key(
                "thickness.segments",
                "kind = \"segments\" needs at least one [[thickness.segments]] entry",
            ));
        }
        let l = &self.loading;
        if l.kind.is_displacement() {
            positive("loading.displacement", self.displacement())?;
        } else {
            non_negative("loading.start", l.start)?;
            positive("loading.step", l.step)?;
            finite("loading.max", l.max)?;
            if let Some(tolerance) = l.tolerance {
                positive("loading.tolerance", tolerance)?;
            }
            if l.max < l.start {
                return Err(ConfigError::key(
                    "loading.max",
                    format!(
                        "must be at least loading.start = {}, got {}",
                        shown(l.start),
                        shown(l.max)
                    ),
                ));
            }
            let steps = ((l.max - l.start) / l.step).floor() + 1.0;
            if steps > 1e6 {
                return Err(ConfigError::key(
                    "loading.step",
                    format!("gives {steps} load steps; at most 1e6 are allowed"),
                ));
            }
            if l.breaking == Breaking::Accelerated && !self.solver.early_stop {
                // Without early stopping a breaking step's final state is a result, and an
                // over-relaxed iteration need not reach the plain one's.
                return Err(ConfigError::key(
                    "loading.breaking",
                    "\"accelerated\" needs solver.early_stop = true (it changes how a breaking step runs, which only the early-stopped ramp leaves out of its results)",
                ));
            }
        }
        let s = &self.solver;
        positive("solver.tolerance", s.tolerance)?;
        if s.max_iterations == 0 {
            return Err(ConfigError::key(
                "solver.max_iterations",
                "must be at least 1, got 0",
            ));
        }
        if s.elasticity_solver == ElasticitySolver::Multigrid {
            // The hierarchy is the structured mesh's nested coarse meshes (docs/model.md,
            // Multigrid): no other mesh has one.
            if self.mesh.kind != MeshKind::Structured {
                let kind = match self.mesh.kind {
                    MeshKind::Structured => "structured",
                    MeshKind::Delaunay => "delaunay",
                    MeshKind::Gmsh => "gmsh",
                };
                return Err(ConfigError::key(
                    "solver.elasticity_solver",
                    format!(
                        "\"multigrid\" needs mesh.kind = \"structured\" (its coarse levels are the rectangle's nested coarser meshes), got mesh.kind = \"{kind}\""
                    ),
                ));
            }
            if m.split != Split::None && m.split_mode == SplitMode::Full {
                // Measured on a 40 × 40 spectral-split ramp: the Newton tangents' solves
                // missed 200 CG iterations in about half the cases and fell back to a
                // factorisation, 6x slower than the direct solver.
                return Err(ConfigError::key(
                    "solver.elasticity_solver",
                    format!(
                        "\"multigrid\" is for the linear elasticity step: with material.split = \"{}\" and material.split_mode = \"full\" the displacement step is a Newton solve whose tangents it does not precondition well; use \"direct\" or \"reuse\", or split_mode = \"hybrid\"",
                        m.split.name()
                    ),
                ));
            }
            if !(self.mesh.nx.is_multiple_of(2) && self.mesh.ny.is_multiple_of(2)) {
                return Err(ConfigError::key(
                    "solver.elasticity_solver",
                    format!(
                        "\"multigrid\" needs even mesh.nx and mesh.ny (only then does the mesh of half the squares nest in it), got {} x {}",
                        self.mesh.nx, self.mesh.ny
                    ),
                ));
            }
        }
        if !(1..=20).contains(&s.anderson_depth) {
            return Err(ConfigError::key(
                "solver.anderson_depth",
                format!("must lie in 1..=20, got {}", s.anderson_depth),
            ));
        }
        let f = &self.fracture;
        if !(f.min_phase > 0.0 && f.min_phase < 1.0) {
            return Err(ConfigError::key(
                "fracture.min_phase",
                format!("must lie in (0, 1), got {}", f.min_phase),
            ));
        }
        positive("fracture.min_displacement", f.min_displacement)?;
        if !(f.phase_threshold > 0.0 && f.phase_threshold < 1.0) {
            return Err(ConfigError::key(
                "fracture.phase_threshold",
                format!("must lie in (0, 1), got {}", f.phase_threshold),
            ));
        }
        if let Some(a) = f.min_fragment_area {
            non_negative("fracture.min_fragment_area", a)?;
        }
        if !(f.settle_plateau >= 0.0 && f.settle_plateau < 1.0) {
            return Err(ConfigError::key(
                "fracture.settle_plateau",
                format!("must lie in [0, 1), got {}", shown(f.settle_plateau)),
            ));
        }
        if !(f.residual_fraction > 0.0 && f.residual_fraction < 1.0) {
            return Err(ConfigError::key(
                "fracture.residual_fraction",
                format!("must lie in (0, 1), got {}", f.residual_fraction),
            ));
        }
        Ok(())
    }

    /// Reads the input files a configuration names, relative to `base` (the configuration
    /// file's folder; the working folder for `--set`), into the configuration itself: a
    /// GeoJSON floe into `floe.outline` and `floe.holes`, a contacts CSV into `force` loads
    /// (each with its file and line), so that the resolved configuration stands alone. Paths
    /// kept (the mesh file) are made absolute. Default force widths are filled in.
    pub fn resolve_files(&mut self, base: &Path) -> Result<(), ConfigError> {
        let absolute = |name: &str| -> String {
            let p = Path::new(name);
            let joined = if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            };
            std::path::absolute(&joined)
                .unwrap_or(joined)
                .display()
                .to_string()
        };
        if let Some(file) = self.floe.file.clone() {
            let path = absolute(&file);
            let text =
                crate::input::read_text(std::path::Path::new(&path), crate::input::DATA_LIMIT)
                    .map_err(|e| {
                        ConfigError::key("floe.file", format!("cannot read `{path}`: {e}"))
                    })?;
            let value: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| ConfigError::key("floe.file", format!("`{path}` is not JSON: {e}")))?;
            let polygon = crate::geometry::Polygon::from_geojson(&value)
                .map_err(|e| ConfigError::key("floe.file", format!("`{path}`: {e}")))?;
            self.floe.shape = FloeShape::Polygon;
            self.floe.outline = user_ring(&polygon, crate::geometry::Ring::Outline);
            self.floe.holes = (0..polygon.holes().len())
                .map(|h| user_ring(&polygon, crate::geometry::Ring::Hole(h)))
                .collect();
            self.floe.file = Some(path);
        }
        if let Some(file) = self.mesh.file.clone() {
            self.mesh.file = Some(absolute(&file));
        }
        if let Some(file) = self.thickness.file.clone() {
            let path = absolute(&file);
            if self.thickness.kind == ThicknessKind::Nodal {
                read_nodal(&path)?;
            } else {
                read_grid(&path)?;
            }
            self.thickness.file = Some(path);
        }
        let default_width = 2.0 * self.fine_cell_size();
        let mut loads = Vec::with_capacity(self.loads.len());
        for (k, load) in std::mem::take(&mut self.loads).into_iter().enumerate() {
            if load.kind != LoadKind::Contacts {
                let mut load = load;
                if load.kind == LoadKind::Force && load.width.is_none() {
                    load.width = Some(default_width);
                }
                loads.push(load);
                continue;
            }
            let key = format!("loads[{k}].file");
            let Some(file) = &load.file else {
                return Err(ConfigError::key(&key, "a `contacts` load needs `file`"));
            };
            let path = absolute(file);
            let text =
                crate::input::read_text(std::path::Path::new(&path), crate::input::DATA_LIMIT)
                    .map_err(|e| ConfigError::key(&key, format!("cannot read `{path}`: {e}")))?;
            let width = load.width.unwrap_or(default_width);
            for contact in parse_contacts(&path, &text).map_err(|m| ConfigError {
                key: Some(key.clone()),
                location: Some(path.clone()),
                message: m,
            })? {
                loads.push(LoadConfig {
                    kind: LoadKind::Force,
                    at: Some(contact.0),
                    force: Some(contact.1),
                    width: Some(width),
                    contact: Some(contact.2),
                    ..LoadConfig::empty(LoadKind::Force)
                });
            }
        }
        self.loads = loads;
        Ok(())
    }

    /// The fragment options of `[fracture]` for a mesh of `cell_size` (m) cells.
    pub fn fragment_options(&self, cell_size: f64) -> crate::post::fragments::FragmentOptions {
        // AT1's crack band is compact, |x| ≤ 2ℓ₀ = 4ℓ either side, twice the 4ℓ across that
        // the defaults assume for AT2's exp(−|x|/(2ℓ)) (docs/model.md, AT1): islands inside it are
        // measured against a band of 2ℓ's.
        let band_length = match self.material.model {
            FractureModel::At2 => self.material.length_scale,
            FractureModel::At1 => 2.0 * self.material.length_scale,
        };
        let mut o = crate::post::fragments::FragmentOptions::for_mesh(cell_size, band_length);
        o.phase_threshold = self.fracture.phase_threshold;
        // Crack interfaces follow mesh edges: a staircase on a slanted crack. Simplifying
        // within one cell of the crack region measures them as lines (shared chains are
        // simplified once, so the pieces still tile the floe).
        o.simplify_tolerance = Some(self.fine_cell_size());
        if let Some(a) = self.fracture.min_fragment_area {
            o.min_fragment_area = a;
        }
        o
    }

    /// The cell size near thin ice and loads: `mesh.fine_cell_size`, by default d_m/2 (four
    /// cells across a thin-ice band's full-depth core), for the structured mesh its cells.
    pub fn fine_cell_size(&self) -> f64 {
        match self.mesh.kind {
            MeshKind::Structured => (self.floe.width / self.mesh.nx.max(1) as f64)
                .max(self.floe.height / self.mesh.ny.max(1) as f64),
            _ => self
                .mesh
                .fine_cell_size
                .unwrap_or(0.5 * self.thickness.mollifier_width)
                .max(f64::MIN_POSITIVE),
        }
    }

    /// The floe's polygon: the outline and holes of a `polygon` floe, or the rectangle's
    /// four corners (edges bottom, right, top, left).
    pub fn floe_polygon(&self) -> Result<crate::geometry::Polygon, ConfigError> {
        let f = &self.floe;
        match f.shape {
            FloeShape::Rectangle => crate::geometry::Polygon::new(
                vec![
                    [0.0, 0.0],
                    [f.width, 0.0],
                    [f.width, f.height],
                    [0.0, f.height],
                ],
                Vec::new(),
            )
            .map_err(|e| ConfigError::key("floe.width", e.to_string())),
            FloeShape::Polygon => crate::geometry::Polygon::new(f.outline.clone(), f.holes.clone())
                .map_err(|e| {
                    use crate::geometry::{GeometryError as G, Ring};
                    let hole = match &e {
                        G::NonFinite { ring, .. }
                        | G::TooFewPoints { ring, .. }
                        | G::ZeroLengthEdge { ring, .. }
                        | G::ZeroArea { ring }
                        | G::SelfIntersection { ring, .. } => match ring {
                            Ring::Hole(h) => Some(*h),
                            Ring::Outline => None,
                        },
                        G::HoleCrossesOutline { hole, .. } | G::HoleOutside { hole, .. } => {
                            Some(*hole)
                        }
                        G::HolesCross { holes, .. } => Some(holes[1]),
                        G::HoleInHole { inner, .. } => Some(*inner),
                        G::GeoJson(_) => None,
                    };
                    let key = match hole {
                        Some(h) => format!("floe.holes[{h}]"),
                        None => "floe.outline".to_string(),
                    };
                    ConfigError::key(&key, e.to_string())
                }),
        }
    }

    /// The names of the floe's boundary patches that the configuration alone determines
    /// (`None` for a Gmsh mesh, whose names are in its file).
    pub fn patch_names(&self) -> Option<Vec<String>> {
        let f = &self.floe;
        match (self.mesh.kind, f.shape) {
            (MeshKind::Gmsh, _) => None,
            (_, FloeShape::Rectangle) => Some(
                [
                    "left", "right", "bottom", "top", "edge-0", "edge-1", "edge-2", "edge-3",
                ]
                .iter()
                .map(|s| s.to_string())
                .filter(|n| self.mesh.kind == MeshKind::Delaunay || !n.starts_with("edge-"))
                .collect(),
            ),
            (_, FloeShape::Polygon) => {
                let mut names: Vec<String> =
                    (0..f.outline.len()).map(|k| format!("edge-{k}")).collect();
                for (h, ring) in f.holes.iter().enumerate() {
                    names.extend((0..ring.len()).map(|k| format!("hole-{h}-edge-{k}")));
                }
                names.extend(f.patches.iter().map(|p| p.name.clone()));
                Some(names)
            }
        }
    }

    /// Checks the floe's shape, mesh and loads: the polygon, the patches the loads name, the
    /// points of forces, and the combinations of keys that cannot work.
    pub fn validate_floe(&self) -> Result<(), ConfigError> {
        self.validate_floe_with(Supplied::default())
    }

    /// Like [`Config::validate_floe`], with a mesh or nodal thickness given in memory (see
    /// [`Supplied`]) checked where the files would be.
    pub fn validate_floe_with(&self, supplied: Supplied<'_>) -> Result<(), ConfigError> {
        let f = &self.floe;
        let m = &self.mesh;
        if f.shape == FloeShape::Polygon && f.outline.is_empty() {
            return Err(ConfigError::key(
                "floe.outline",
                "shape = \"polygon\" needs `outline` (or `file`)",
            ));
        }
        if f.shape == FloeShape::Polygon && m.kind == MeshKind::Structured {
            return Err(ConfigError::key(
                "mesh.kind",
                "a polygon floe needs mesh.kind = \"delaunay\" (or \"gmsh\"); \"structured\" meshes the rectangle only",
            ));
        }
        let polygon = if m.kind == MeshKind::Gmsh {
            None
        } else {
            Some(self.floe_polygon()?)
        };
        if m.kind == MeshKind::Delaunay {
            if !(m.cell_size.is_finite() && m.cell_size > 0.0) {
                return Err(ConfigError::key(
                    "mesh.cell_size",
                    format!("must be a positive number, got {}", m.cell_size),
                ));
            }
            if let Some(fine) = m.fine_cell_size
                && !(fine.is_finite() && fine > 0.0 && fine <= m.cell_size)
            {
                return Err(ConfigError::key(
                    "mesh.fine_cell_size",
                    format!(
                        "must be positive and at most mesh.cell_size = {}, got {}",
                        shown(m.cell_size),
                        shown(fine)
                    ),
                ));
            }
            if !(m.min_angle.is_finite() && m.min_angle > 0.0 && m.min_angle <= 30.0) {
                return Err(ConfigError::key(
                    "mesh.min_angle",
                    format!("must lie in (0, 30] degrees, got {}", m.min_angle),
                ));
            }
        }
        if self.thickness.kind == ThicknessKind::Grid && self.thickness.file.is_none() {
            return Err(ConfigError::key(
                "thickness.file",
                "thickness.kind = \"grid\" needs `file` (a CSV of x, y, h or an ESRI ASCII raster)",
            ));
        }
        if supplied.mesh.is_some() && (m.kind != MeshKind::Gmsh || m.file.is_some()) {
            return Err(ConfigError::key(
                "mesh.kind",
                "a mesh given in memory takes mesh.kind = \"gmsh\" without `file`",
            ));
        }
        if m.kind == MeshKind::Gmsh && m.file.is_none() && supplied.mesh.is_none() {
            return Err(ConfigError::key(
                "mesh.file",
                "mesh.kind = \"gmsh\" needs `file`",
            ));
        }
        let gmsh_mesh = match (&m.kind, &m.file) {
            (MeshKind::Gmsh, Some(file)) => Some(
                crate::mesh::gmsh::read_msh(Path::new(file))
                    .map_err(|e| ConfigError::key("mesh.file", e.to_string()))?,
            ),
            _ => None,
        };
        let mesh_nodes = match m.kind {
            MeshKind::Structured => Some((m.nx as u128 + 1) * (m.ny as u128 + 1)),
            MeshKind::Gmsh => gmsh_mesh
                .as_ref()
                .or(supplied.mesh)
                .map(|mesh| mesh.node_count() as u128),
            MeshKind::Delaunay => None,
        };
        self.validate_nodal_thickness(supplied, mesh_nodes)?;
        let gmsh_names = gmsh_mesh.as_ref().or(supplied.mesh).map(|mesh| {
            mesh.patches()
                .iter()
                .map(|p| p.name.clone())
                .collect::<Vec<_>>()
        });
        let names = self.patch_names().or(gmsh_names).unwrap_or_default();
        for (i, p) in f.patches.iter().enumerate() {
            if p.edges.is_empty() || p.name.is_empty() {
                return Err(ConfigError::key(
                    &format!("floe.patches[{i}]"),
                    "needs a `name` and at least one edge in `edges`",
                ));
            }
            if let Some(&e) = p.edges.iter().find(|&&e| e >= f.outline.len()) {
                return Err(ConfigError::key(
                    &format!("floe.patches[{i}].edges"),
                    format!(
                        "edge {e} does not exist: the outline has {} edges",
                        f.outline.len()
                    ),
                ));
            }
        }
        if self.loads.is_empty() {
            if self.boundary.support == Support::Free {
                return Err(ConfigError::key(
                    "boundary.support",
                    "a free floe needs [[loads]] (the paper's loading clamps the right edge)",
                ));
            }
            for side in ["left", "right"] {
                if !names.iter().any(|n| n == side) {
                    return Err(ConfigError::key(
                        "loads",
                        format!(
                            "the paper's loading needs a patch called `{side}`: name one in [[floe.patches]] (or in the mesh file), or give [[loads]]"
                        ),
                    ));
                }
            }
            return Ok(());
        }
        if self.loading.kind != LoadingKind::TractionRamp {
            return Err(ConfigError::key(
                "loading.kind",
                "with [[loads]] the loading is the load factor's ramp: use loading.kind = \"traction-ramp\" (displacements are `displacement` loads)",
            ));
        }
        for (k, l) in self.loads.iter().enumerate() {
            let key = |name: &str| format!("loads[{k}].{name}");
            let allowed: &[&str] = match l.kind {
                LoadKind::Traction => &["patch", "traction", "pressure"],
                LoadKind::Displacement => &["patch", "ux", "uy", "scaled"],
                LoadKind::Force => &["at", "force", "width", "contact"],
                LoadKind::Contacts => &["file", "width"],
            };
            let present = [
                ("patch", l.patch.is_some()),
                ("traction", l.traction.is_some()),
                ("pressure", l.pressure.is_some()),
                ("ux", l.ux.is_some()),
                ("uy", l.uy.is_some()),
                ("scaled", l.scaled),
                ("at", l.at.is_some()),
                ("force", l.force.is_some()),
                ("width", l.width.is_some()),
                ("file", l.file.is_some()),
                ("contact", l.contact.is_some()),
            ];
            if let Some((name, _)) = present.iter().find(|(n, p)| *p && !allowed.contains(n)) {
                return Err(ConfigError::key(
                    &key(name),
                    format!(
                        "does not apply to a `{}` load (its keys: {})",
                        kind_name(l.kind),
                        allowed.join(", ")
                    ),
                ));
            }
            let finite2 = |name: &str, v: Option<[f64; 2]>| -> Result<(), ConfigError> {
                match v {
                    Some(v) if !(v[0].is_finite() && v[1].is_finite()) => Err(ConfigError::key(
                        &key(name),
                        format!("must be finite, got [{}, {}]", v[0], v[1]),
                    )),
                    _ => Ok(()),
                }
            };
            finite2("traction", l.traction)?;
            finite2("at", l.at)?;
            finite2("force", l.force)?;
            for (name, v) in [("pressure", l.pressure), ("ux", l.ux), ("uy", l.uy)] {
                if let Some(v) = v
                    && !v.is_finite()
                {
                    return Err(ConfigError::key(
                        &key(name),
                        format!("must be finite, got {}", shown(v)),
                    ));
                }
            }
            match l.kind {
                LoadKind::Traction | LoadKind::Displacement => {
                    let Some(patch) = &l.patch else {
                        return Err(ConfigError::key(&key("patch"), "is required"));
                    };
                    if !names.iter().any(|n| n == patch) {
                        return Err(ConfigError::key(
                            &key("patch"),
                            format!(
                                "no boundary patch is called `{patch}`; the floe's patches: {}",
                                names.join(", ")
                            ),
                        ));
                    }
                    if l.kind == LoadKind::Traction && l.traction.is_some() == l.pressure.is_some()
                    {
                        return Err(ConfigError::key(
                            &key("traction"),
                            "a `traction` load needs exactly one of `traction` = [tx, ty] and `pressure`",
                        ));
                    }
                    if l.kind == LoadKind::Displacement {
                        if l.ux.is_none() && l.uy.is_none() {
                            return Err(ConfigError::key(
                                &key("ux"),
                                "a `displacement` load needs `ux`, `uy` or both",
                            ));
                        }
                        if self.boundary.support == Support::Free {
                            return Err(ConfigError::key(
                                "boundary.support",
                                format!(
                                    "a free floe cannot have a displacement load (loads[{k}] holds it)"
                                ),
                            ));
                        }
                    }
                }
                LoadKind::Force => {
                    let (Some(at), Some(_)) = (l.at, l.force) else {
                        return Err(ConfigError::key(
                            &key("force"),
                            "a `force` load needs `at` and `force`",
                        ));
                    };
                    let width = l.width.unwrap_or(0.0);
                    if !(width.is_finite() && width > 0.0) {
                        return Err(ConfigError::key(
                            &key("width"),
                            format!("must be a positive number, got {width}"),
                        ));
                    }
                    if let Some(polygon) = &polygon {
                        let d = polygon.distance_to_boundary(at);
                        if d > width {
                            let origin = match &l.contact {
                                Some(c) => format!(" (contacts file {} line {})", c.file, c.line),
                                None => String::new(),
                            };
                            return Err(ConfigError::key(
                                &key("at"),
                                format!(
                                    "[{}, {}]{origin} is {d:.4} m from the floe's boundary, farther than the width {width} m",
                                    at[0], at[1]
                                ),
                            ));
                        }
                    }
                }
                LoadKind::Contacts => {}
            }
        }
        let holds = self.loads.iter().any(|l| l.kind == LoadKind::Displacement);
        if self.boundary.support == Support::Held && !holds {
            return Err(ConfigError::key(
                "boundary.support",
                "nothing holds the floe: give a `displacement` load or set boundary.support = \"free\"",
            ));
        }
        Ok(())
    }

    /// Checks `thickness.kind = "nodal"`: its values (the file's, or `supplied`) are finite
    /// and positive, one per node of a mesh of `mesh_nodes` nodes (`None`: a Delaunay mesh,
    /// whose nodes are not known before it is made, which is refused).
    fn validate_nodal_thickness(
        &self,
        supplied: Supplied<'_>,
        mesh_nodes: Option<u128>,
    ) -> Result<(), ConfigError> {
        let t = &self.thickness;
        if t.kind != ThicknessKind::Nodal {
            if supplied.nodal_thickness.is_some() {
                return Err(ConfigError::key(
                    "thickness.kind",
                    "nodal thickness values given in memory take thickness.kind = \"nodal\"",
                ));
            }
            return Ok(());
        }
        let Some(nodes) = mesh_nodes else {
            return Err(ConfigError::key(
                "thickness.kind",
                "thickness.kind = \"nodal\" needs a mesh whose nodes are known in advance (mesh.kind = \"structured\" or \"gmsh\"); the nodes of mesh.kind = \"delaunay\" are not: give a `grid` thickness instead",
            ));
        };
        match (&t.file, supplied.nodal_thickness) {
            (Some(_), Some(_)) => Err(ConfigError::key(
                "thickness.file",
                "nodal thickness values given in memory take thickness.kind = \"nodal\" without `file`",
            )),
            (None, None) => Err(ConfigError::key(
                "thickness.file",
                "thickness.kind = \"nodal\" needs `file` (one thickness value in m a line, per mesh node)",
            )),
            (Some(file), None) => {
                let values = read_nodal(file)?;
                if values.len() as u128 > nodes {
                    let (line, _) = values[nodes as usize];
                    return Err(ConfigError {
                        key: Some("thickness.file".to_string()),
                        location: Some(format!("{file} line {line}")),
                        message: format!(
                            "value {} is one too many: the mesh has {nodes} nodes (one value a line, in the mesh's node order)",
                            nodes + 1
                        ),
                    });
                }
                if (values.len() as u128) < nodes {
                    return Err(ConfigError {
                        key: Some("thickness.file".to_string()),
                        location: Some(file.clone()),
                        message: format!(
                            "{} nodal thickness values for the {nodes} nodes of the mesh (one value a line, in the mesh's node order)",
                            values.len()
                        ),
                    });
                }
                Ok(())
            }
            (None, Some(values)) => {
                if values.len() as u128 != nodes {
                    return Err(ConfigError {
                        key: Some("thickness".to_string()),
                        location: None,
                        message: format!(
                            "{} nodal values for the {nodes} nodes of the mesh (one per node, in the mesh's node order)",
                            values.len()
                        ),
                    });
                }
                if let Some((node, h)) = values
                    .iter()
                    .enumerate()
                    .find(|(_, h)| !(h.is_finite() && **h > 0.0))
                {
                    return Err(ConfigError::key(
                        "thickness",
                        format!("node {node} has thickness {h} m, not a positive finite number"),
                    ));
                }
                Ok(())
            }
        }
    }

    /// Settings that have no effect or are likely a mistake, each saying what will happen
    /// instead (stderr and `summary.json`'s warnings). A key is reported when its value
    /// differs from the default and the chosen kind does not read it.
    pub fn warnings(&self) -> Vec<String> {
        let t = &self.thickness;
        let d = ThicknessConfig::default();
        let kind = format!("{:?}", t.kind).to_lowercase();
        let mut out = Vec::new();
        let mut unused = |key: &str, used_by: &str| {
            out.push(format!(
                "`thickness.{key}` has no effect with thickness.kind = \"{kind}\" (only {used_by} reads it); the setting is ignored"
            ));
        };
        if !t.segments.is_empty() && t.kind != ThicknessKind::Segments {
            unused("segments", "kind = \"segments\"");
        }
        if t.kind != ThicknessKind::Line {
            if t.height != d.height {
                unused("height", "kind = \"line\"");
            }
            if t.angle != d.angle {
                unused("angle", "kind = \"line\"");
            }
        }
        if t.kind != ThicknessKind::Dfn {
            if t.count != d.count {
                unused("count", "kind = \"dfn\"");
            }
            if t.length_range != d.length_range {
                unused("length_range", "kind = \"dfn\"");
            }
            if t.angle_range != d.angle_range {
                unused("angle_range", "kind = \"dfn\"");
            }
        }
        if t.kind == ThicknessKind::Nodal {
            // Nodal values are the P1 thickness itself: nothing is sampled or floored.
            if t.sampling != d.sampling {
                unused("sampling", "a thickness field such as kind = \"grid\"");
            }
            if t.floor != d.floor {
                unused("floor", "a thickness field such as kind = \"grid\"");
            }
        }
        if t.kind == ThicknessKind::Dfn && t.count == 0 {
            out.push(
                "thickness.count = 0: the random network has no lines, so the floe is uniform"
                    .to_string(),
            );
        }
        // Thin-ice lines that miss the floe or are not thin.
        let mut lines: Vec<(String, [f64; 2], [f64; 2], f64)> = Vec::new();
        if t.kind == ThicknessKind::Line {
            let c = self.line_center();
            let (sin, cos) = t.angle.to_radians().sin_cos();
            let half = 0.5 * self.line_length();
            lines.push((
                "the thin-ice line".to_string(),
                [c[0] - half * cos, c[1] - half * sin],
                [c[0] + half * cos, c[1] + half * sin],
                t.height,
            ));
        }
        if t.kind == ThicknessKind::Segments {
            for (i, s) in t.segments.iter().enumerate() {
                lines.push((format!("thickness.segments[{i}]"), s.a, s.b, s.height));
            }
        }
        if let Ok(polygon) = self.floe_polygon() {
            let c = self.line_center();
            if t.kind == ThicknessKind::Line && !polygon.contains(c) {
                out.push(format!(
                    "thickness.center = [{}, {}] lies outside the floe: only the part of the line inside it thins the ice",
                    shown(c[0]),
                    shown(c[1])
                ));
            }
            for (name, a, b, height) in &lines {
                // Dense samples along the segment: a warning, so a miss of a sliver of the
                // floe narrower than 1/1000 of the segment is acceptable.
                let inside = (0..=1000).any(|k| {
                    let f = k as f64 / 1000.0;
                    polygon.contains([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])])
                });
                if !inside {
                    out.push(format!(
                        "{name} from [{}, {}] to [{}, {}] lies entirely outside the floe: it thins no ice",
                        shown(a[0]),
                        shown(a[1]),
                        shown(b[0]),
                        shown(b[1])
                    ));
                }
                if *height >= t.value {
                    out.push(format!(
                        "{name} has height {} m, not below the intact thickness thickness.value = {} m: it is not thin ice",
                        shown(*height),
                        shown(t.value)
                    ));
                }
            }
        }
        out
    }

    /// The configuration as TOML text (every key explicit after [`Config::resolve`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}

/// A number as a user writes it: plain decimals for ordinary magnitudes, the shortest
/// exponent form otherwise (`1e308`, not 309 digits).
pub fn shown(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Serde's messages in the user's words: TOML types for Rust ones, and a "did you mean"
/// for a misspelt key or value.
fn humanise(message: &str) -> String {
    let mut text = message.to_string();
    for (rust, user) in [
        ("expected usize", "expected a whole number of at least 0"),
        ("expected u64", "expected a whole number of at least 0"),
        ("expected u32", "expected a whole number of at least 0"),
        ("expected i64", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected a table"),
        (
            "invalid length 3, expected fewer elements in array",
            "expected 2 numbers, got 3",
        ),
    ] {
        text = text.replace(rust, user);
    }
    // `expected struct MeshConfig` → `expected a table`.
    while let Some(i) = text.find("expected struct ") {
        let end = text[i + 16..]
            .find(|c: char| !c.is_alphanumeric())
            .map_or(text.len(), |e| i + 16 + e);
        text.replace_range(i..end, "expected a table");
    }
    if let Some(suggestion) = did_you_mean(&text) {
        text.push_str(&format!("; did you mean `{suggestion}`?"));
    }
    text
}

/// For "unknown field `nxx`, expected one of `kind`, `nx`, …" (or a variant), the closest
/// expected name, when one is within a third of the word's length in edits.
fn did_you_mean(message: &str) -> Option<String> {
    let rest = message
        .split_once("unknown field `")
        .or_else(|| message.split_once("unknown variant `"))?
        .1;
    let (word, rest) = rest.split_once('`')?;
    let candidates = rest.split_once("expected")?.1;
    candidates
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, _)| *d > 0 && *d <= (word.chars().count() / 3).max(1))
        .min()
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance between two words.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != *cb));
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The dotted keys of every value in `table` (arrays of tables as one key each:
/// `thickness.segments`).
fn leaf_keys(table: &toml::Table) -> Vec<String> {
    fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in table {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => walk(&key, t, out),
                _ => out.push(key),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// The first key of `table` that cannot be read on its own, with the message, when the
/// whole table cannot be read: each key alone in an otherwise empty configuration.
fn blame_key(table: &toml::Table) -> Option<(String, String)> {
    Config::deserialize(toml::Value::Table(table.clone())).err()?;
    for key in leaf_keys(table) {
        let mut alone = toml::Table::new();
        let mut from = table;
        let mut to = &mut alone;
        let parts: Vec<&str> = key.split('.').collect();
        for (i, part) in parts.iter().enumerate() {
            let value = from.get(*part)?;
            if i + 1 == parts.len() {
                to.insert(part.to_string(), value.clone());
            } else {
                from = value.as_table()?;
                to = to
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()?;
            }
        }
        if let Err(e) = Config::deserialize(toml::Value::Table(alone)) {
            return Some((key, humanise(e.message().trim_end())));
        }
    }
    None
}

/// Applies one `KEY=VALUE` override to a TOML table. The value is read as a TOML value
/// (`10`, `0.5`, `true`, `[1, 2]`, `"text"`); anything else is taken as a bare string.
fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let bad = |message: String| ConfigError {
        key: None,
        location: Some(format!("--set {assignment}")),
        message,
    };
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. --set mesh.nx=100".to_string()))?;
    let key = key.trim();
    let value = value.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!("`{key}` is not a dotted key such as mesh.nx")));
    }
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(bad(format!("`{part}` in `{key}` is not a table"))),
        };
    }
    current.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}

/// Reads a thickness grid file, with errors naming `thickness.file`, the file and the line.
pub fn read_grid(path: &str) -> Result<crate::grid::Grid, ConfigError> {
    let text = crate::input::read_text(std::path::Path::new(path), crate::input::DATA_LIMIT)
        .map_err(|e| ConfigError::key("thickness.file", format!("cannot read `{path}`: {e}")))?;
    crate::grid::Grid::parse(&text).map_err(|e| ConfigError {
        key: Some("thickness.file".to_string()),
        location: Some(path.to_string()),
        message: e.to_string(),
    })
}

/// Reads a file of nodal thickness values (`thickness.kind = "nodal"`), with errors naming
/// `thickness.file`, the file and the line; each value with its line.
pub fn read_nodal(path: &str) -> Result<Vec<(usize, f64)>, ConfigError> {
    let text = crate::input::read_text(std::path::Path::new(path), crate::input::DATA_LIMIT)
        .map_err(|e| ConfigError::key("thickness.file", format!("cannot read `{path}`: {e}")))?;
    crate::thickness::parse_nodal_values(&text).map_err(|e| ConfigError {
        key: Some("thickness.file".to_string()),
        location: Some(format!("{path} line {}", e.line)),
        message: e.message,
    })
}

/// A ring of `polygon` in the order its caller gave it (the polygon stores the outline
/// counter-clockwise and the holes clockwise, keeping vertex 0 first).
fn user_ring(polygon: &crate::geometry::Polygon, ring: crate::geometry::Ring) -> Vec<[f64; 2]> {
    let mut r = polygon.ring(ring).to_vec();
    if polygon.was_reversed(ring) {
        r[1..].reverse();
    }
    r
}

/// The name of a load kind, as in the file.
fn kind_name(kind: LoadKind) -> &'static str {
    match kind {
        LoadKind::Traction => "traction",
        LoadKind::Displacement => "displacement",
        LoadKind::Force => "force",
        LoadKind::Contacts => "contacts",
    }
}

impl LoadConfig {
    /// An entry of `kind` with no other key.
    pub fn empty(kind: LoadKind) -> LoadConfig {
        LoadConfig {
            kind,
            patch: None,
            traction: None,
            pressure: None,
            ux: None,
            uy: None,
            scaled: false,
            at: None,
            force: None,
            width: None,
            file: None,
            contact: None,
        }
    }
}

/// A contact read from a CSV file: the point (m), the force (N) and its record.
pub type Contact = ([f64; 2], [f64; 2], ContactRecord);

/// The rows of a contacts CSV file: `other_id, Fx, Fy, px, py, torque, overlap` (N, m),
/// comma-separated; blank lines and lines starting with `#` are skipped, and a first line
/// that is not numbers is a header.
pub fn parse_contacts(name: &str, text: &str) -> Result<Vec<Contact>, String> {
    const COLUMNS: [&str; 7] = ["other_id", "Fx", "Fy", "px", "py", "torque", "overlap"];
    let mut rows = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        if first && numbers.iter().any(Option::is_none) {
            first = false;
            continue;
        }
        first = false;
        if fields.len() != COLUMNS.len() {
            return Err(format!(
                "line {line_no}: {} columns, expected 7 ({})",
                fields.len(),
                COLUMNS.join(", ")
            ));
        }
        let mut v = [0.0; 7];
        for (c, (field, number)) in fields.iter().zip(&numbers).enumerate() {
            match number {
                Some(x) if x.is_finite() => v[c] = *x,
                _ => {
                    return Err(format!(
                        "line {line_no}, column {} ({}): `{field}` is not a finite number",
                        c + 1,
                        COLUMNS[c]
                    ));
                }
            }
        }
        rows.push((
            [v[3], v[4]],
            [v[1], v[2]],
            ContactRecord {
                file: name.to_string(),
                line: line_no,
                other_id: v[0],
                torque: v[5],
                overlap: v[6],
            },
        ));
    }
    if rows.is_empty() {
        return Err("has no contact rows".to_string());
    }
    Ok(rows)
}

/// The 1-based line on which a dotted key (`mesh.nx`, `thickness.segments[1].height`) is
/// set in a TOML text, found by following `[table]` headers and `key =` lines.
pub fn find_key_line(text: &str, dotted: &str) -> Option<usize> {
    // Split `thickness.segments[1].height` into the table path and the array index.
    let (path, index, leaf) = match dotted.find('[') {
        Some(open) => {
            let close = dotted.find(']')?;
            let index: usize = dotted[open + 1..close].parse().ok()?;
            let leaf = dotted[close + 1..].trim_start_matches('.');
            (&dotted[..open], Some(index), leaf)
        }
        None => {
            let (table, leaf) = dotted.rsplit_once('.').unwrap_or(("", dotted));
            (table, None, leaf)
        }
    };
    let mut table = String::new();
    let mut array_count: usize = 0;
    let mut in_wanted = path.is_empty() && index.is_none();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            table = name.trim().to_string();
            if Some(table.as_str()) == Some(path) && index.is_some() {
                in_wanted = index == Some(array_count);
                array_count += 1;
            } else {
                in_wanted = false;
            }
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = name.trim().to_string();
            in_wanted = index.is_none() && table == path;
            continue;
        }
        if let Some((k, _)) = line.split_once('=') {
            let k = k.trim().trim_matches('"');
            if leaf.is_empty() && in_wanted {
                return Some(n + 1);
            }
            if in_wanted && k == leaf {
                return Some(n + 1);
            }
            // Dotted keys written in a parent table: `mesh.nx = 10` at the top level.
            if index.is_none() {
                let full = if table.is_empty() {
                    k.to_string()
                } else {
                    format!("{table}.{k}")
                };
                if full == dotted {
                    return Some(n + 1);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_text(text: &str, overrides: &[&str]) -> Result<Config, ConfigError> {
        Config::from_source(&ConfigSource {
            file: Some(("test.toml".to_string(), text.to_string())),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
        })
    }

    #[test]
    fn empty_file_is_the_paper_setup() {
        let c = from_text("", &[]).expect("defaults are valid");
        assert_eq!(c.mesh.nx, 200);
        assert_eq!(c.loading.kind, LoadingKind::TractionRamp);
        assert_eq!(c.thickness.center, Some([500.0, 500.0]));
        assert_eq!(c.loading.displacement, Some(5e-3));
    }

    #[test]
    fn overrides_replace_file_values_and_resolve_defaults() {
        let c = from_text("[mesh]\nnx = 10\n", &["mesh.nx=20", "loading.kind=shear"]).unwrap();
        assert_eq!(c.mesh.nx, 20);
        assert_eq!(c.loading.kind, LoadingKind::Shear);
        assert_eq!(c.loading.displacement, Some(5e-2));
    }

    #[test]
    fn errors_name_the_key_and_line() {
        let e = from_text("[mesh]\nnx = 0\n", &[]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("mesh.nx"));
        assert_eq!(e.location.as_deref(), Some("test.toml line 2"));
        let e = from_text("", &["material.poisson_ratio=0.5"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("material.poisson_ratio"));
        assert!(e.to_string().contains("--set material.poisson_ratio=0.5"));
        let e = from_text("[mesh]\nnxx = 3\n", &[]).unwrap_err();
        assert!(e.to_string().contains("nxx"), "{e}");
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = from_text("", &["mesh.nx=abc"]).unwrap_err();
        assert!(e.to_string().contains("mesh.nx"), "{e}");
    }

    #[test]
    fn the_accelerated_breaking_step_needs_early_stopping() {
        let c = from_text("", &["loading.breaking=accelerated"]).unwrap();
        assert_eq!(c.loading.breaking, Breaking::Accelerated);
        assert_eq!(
            from_text("", &[]).unwrap().loading.breaking,
            Breaking::Plain
        );
        let e = from_text(
            "[loading]\nbreaking = \"accelerated\"\n[solver]\nearly_stop = false\n",
            &[],
        )
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("loading.breaking"));
        assert!(e.to_string().contains("early_stop"), "{e}");
        let e = from_text("", &["loading.breaking=fast"]).unwrap_err();
        assert!(e.to_string().contains("loading.breaking"), "{e}");
        // Displacement loading has no breaking step: the key is ignored there.
        assert!(
            from_text(
                "",
                &[
                    "loading.kind=tension",
                    "loading.breaking=accelerated",
                    "solver.early_stop=false"
                ]
            )
            .is_ok()
        );
    }

    #[test]
    fn multigrid_needs_the_structured_mesh_with_even_counts() {
        let c = from_text("", &["solver.elasticity_solver=multigrid"]).unwrap();
        assert_eq!(c.solver.elasticity_solver, ElasticitySolver::Multigrid);
        assert_eq!(
            from_text("", &[]).unwrap().solver.elasticity_solver,
            ElasticitySolver::Reuse
        );
        let e = from_text("", &["solver.elasticity_solver=multigrid", "mesh.nx=41"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("even"), "{e}");
        let e = from_text(
            "[solver]\nelasticity_solver = \"multigrid\"\n[mesh]\nkind = \"delaunay\"\n",
            &[],
        )
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("structured"), "{e}");
        assert_eq!(e.location.as_deref(), Some("test.toml line 2"));
        let multigrid = "solver.elasticity_solver=multigrid";
        let e = from_text("", &[multigrid, "material.split=spectral"]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("solver.elasticity_solver"));
        assert!(e.to_string().contains("Newton"), "{e}");
        assert!(
            from_text(
                "",
                &[
                    multigrid,
                    "material.split=spectral",
                    "material.split_mode=hybrid"
                ]
            )
            .is_ok()
        );
    }

    #[test]
    fn resolved_config_round_trips() {
        let c = from_text("", &["thickness.kind=dfn", "thickness.seed=7"]).unwrap();
        let again = from_text(&c.to_toml(), &[]).unwrap();
        assert_eq!(c, again);
    }

    #[test]
    fn key_lines_follow_tables_and_arrays() {
        let text = "a = 1\n[mesh]\nnx = 3\n[[thickness.segments]]\nheight = 1\n[[thickness.segments]]\nheight = 2\n";
        assert_eq!(find_key_line(text, "mesh.nx"), Some(3));
        assert_eq!(find_key_line(text, "thickness.segments[1].height"), Some(7));
        assert_eq!(find_key_line(text, "mesh.ny"), None);
    }
}
