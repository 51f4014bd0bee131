//! The configuration's schema: one struct per TOML table, each field with its default (the
//! paper's section 3.3 setup) and its unit. Reading, resolving and checking them are in the
//! sibling modules.

use super::*;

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
        use crate::physics::material::*;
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

impl From<&MaterialConfig> for crate::physics::material::Material {
    /// The material a `[material]` table describes.
    fn from(m: &MaterialConfig) -> Self {
        let mut material =
            crate::physics::material::Material::new(m.youngs_modulus, m.poisson_ratio, m.lame);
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
            floor: crate::physics::thickness::DEFAULT_FLOOR,
            mollifier_width: crate::physics::thickness::PAPER_MOLLIFIER_WIDTH,
            mollifier_spread: crate::physics::thickness::PAPER_MOLLIFIER_SPREAD,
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
    /// `search = "geometric"` stops when (broken − held) / broken is at most this.
    pub bracket_tolerance: f64,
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
            bracket_tolerance: ramp.bracket_tolerance,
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
