//! The paper's experiments from a configuration: the floe of `[floe]`, `[mesh]` and
//! `[thickness]` as a [`Problem`] with the right edge held and the left edge loaded (docs/model.md,
//! Boundary conditions), run by a protocol of [`crate::protocols`]: a displacement-loaded
//! run (eqs. 11, 12) or the traction ramp of section 3.3 (eq. 13).

use crate::config::{Config, FloeShape, LoadKind, LoadingKind, MeshKind, RightEdge, ThicknessKind};
use crate::fem::Elements;
use crate::fem::dofs::SystemCache;
use crate::material::{FractureModel, Material};
use crate::mesh::Mesh;
use crate::mesh::{MeshOptions, RefinementZone};
use crate::mesh::{MeshQuality, Patch, gmsh};
use crate::post;
use crate::post::fragments::{self, FragmentOptions, Fragments};
use crate::problem::ProblemError;
use crate::problem::{Component, Dirichlet, Load, ModelOptions, Problem};
use crate::protocols::{self, DisplacementFracture, RampOptions, SettleOptions, TractionFracture};

/// At most this many displacement steps settle a crack (each half a load step).
const SETTLE_MAX_STEPS: usize = 40;
/// A settled crack gives up past 1.5 times the critical load's displacement of the loaded dofs.
const SETTLE_MAX_OVERLOAD: f64 = 1.5;
use crate::solver::{SolverError, SolverOptions, Staggered, StopCriteria, Timings};
use crate::thickness::{Network, Segment, Thickness, ThicknessField};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

pub use crate::protocols::StepRecord;

/// The mesh of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    pub nodes: usize,
    pub triangles: usize,
    /// m (the largest side of a triangle's bounding box: the structured mesh's squares).
    pub cell_size: f64,
    /// The shortest and longest triangle edges (m) and the smallest angle (degrees).
    #[serde(flatten)]
    pub quality: MeshQuality,
    /// Triangles given clockwise and turned (a Gmsh file's).
    pub reoriented: usize,
}

/// The thickness field of a run, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessInfo {
    /// ∫h / |Ω|, m.
    pub mean: f64,
    /// Smallest nodal thickness, m.
    pub min: f64,
    pub floor_active: bool,
    /// α of eq. 14.
    pub alpha: f64,
    pub segments: Vec<SegmentInfo>,
}

/// One thin-ice segment, as reported (angles in degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentInfo {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub angle: f64,
    pub length: f64,
    pub height: f64,
}

impl From<&Segment> for SegmentInfo {
    fn from(s: &Segment) -> Self {
        SegmentInfo {
            a: s.a,
            b: s.b,
            angle: s.angle_deg(),
            length: s.length(),
            height: s.height,
        }
    }
}

/// The result of one floe run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    pub fractured: bool,
    /// The first traction at which the floe broke, N/m (the paper's traction ramp only).
    pub critical_load: Option<f64>,
    /// With `[[loads]]`: the first load factor at which the floe broke.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_load_factor: Option<f64>,
    /// The intact floe's reaction at the prescribed displacement, N (displacement loading).
    pub intact_reaction: Option<f64>,
    pub steps: Vec<StepRecord>,
    /// The settled crack's displacement steps (their `load` is the multiplier of the last
    /// held state's displacement of the loaded dofs); empty when not settled.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub settle: Vec<StepRecord>,
    pub warnings: Vec<String>,
    pub seconds: f64,
    pub mesh: MeshInfo,
    pub thickness: ThicknessInfo,
    /// Where the time went: the parts of the half-steps and counts of the linear solves.
    pub timings: Timings,
    /// The pieces of the final state (`fragments.geojson` has their outlines).
    pub fragments: FragmentSummary,
}

/// The fragments of a run's final state, as `summary.json` reports them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FragmentSummary {
    pub count: usize,
    /// m², by fragment.
    pub areas: Vec<f64>,
    pub cracks: Vec<CrackSummary>,
}

/// One crack (an interface between two fragments), as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackSummary {
    /// m.
    pub length: f64,
    /// Whether it runs from boundary to boundary.
    pub spans: bool,
}

impl FragmentSummary {
    /// The summary of `fragments`.
    pub fn of(fragments: &Fragments) -> FragmentSummary {
        FragmentSummary {
            count: fragments.pieces.len(),
            areas: fragments.pieces.iter().map(|p| p.area).collect(),
            cracks: fragments
                .cracks
                .iter()
                .map(|c| CrackSummary {
                    length: c.length,
                    spans: c.spans,
                })
                .collect(),
        }
    }
}

/// The floe a configuration describes, as a problem, and the weights of the force a run
/// reports as its `reaction` (the loaded edge, in the loaded direction).
pub struct PaperProblem {
    pub problem: Problem,
    pub probe: Vec<f64>,
    /// The thickness field (its segments are those of the summary).
    pub field: ThicknessField,
}

/// The thickness field of a configuration (after [`Config::resolve`]) on a floe whose
/// region `inside` tells (random centres are drawn there).
pub fn thickness_field_in(config: &Config, inside: impl Fn([f64; 2]) -> bool) -> ThicknessField {
    let t = &config.thickness;
    let segments = match t.kind {
        ThicknessKind::Uniform => Vec::new(),
        ThicknessKind::Line => vec![Segment::from_center(
            config.line_center(),
            t.angle,
            config.line_length(),
            t.height,
        )],
        ThicknessKind::Dfn => network(config).segments_in(t.seed, t.sample, inside),
        ThicknessKind::Segments => t
            .segments
            .iter()
            .map(|s| Segment {
                a: s.a,
                b: s.b,
                height: s.height,
            })
            .collect(),
        ThicknessKind::Grid | ThicknessKind::Nodal => Vec::new(),
    };
    // The configuration has read the file once already (and refused it if bad).
    let grid = match (&t.kind, &t.file) {
        (ThicknessKind::Grid, Some(file)) => {
            crate::config::read_grid(file).ok().map(std::sync::Arc::new)
        }
        _ => None,
    };
    ThicknessField {
        grid,
        intact: t.value,
        floor: t.floor,
        mollifier_width: t.mollifier_width,
        mollifier_spread: t.mollifier_spread,
        segments,
    }
}

/// The thickness field of a configuration on its rectangle (see [`thickness_field_in`]).
pub fn thickness_field(config: &Config) -> ThicknessField {
    thickness_field_in(config, |_| true)
}

/// The random network of a configuration: centres uniform in the floe's bounding box (and
/// redrawn outside a polygon floe).
pub fn network(config: &Config) -> Network {
    let t = &config.thickness;
    let [lo, hi] = config.extent();
    Network {
        x_range: [lo[0], hi[0]],
        y_range: [lo[1], hi[1]],
        count: t.count,
        angle_range: t.angle_range,
        length_range: t.length_range,
        height_range: t.height_range.unwrap_or([0.0, t.value]),
    }
}

/// The polygon edges (from, to) a patch name covers on a `delaunay` floe.
fn patch_segments(config: &Config, name: &str) -> Vec<([f64; 2], [f64; 2])> {
    let f = &config.floe;
    let ring: Vec<[f64; 2]> = match f.shape {
        FloeShape::Rectangle => vec![
            [0.0, 0.0],
            [f.width, 0.0],
            [f.width, f.height],
            [0.0, f.height],
        ],
        FloeShape::Polygon => f.outline.clone(),
    };
    let edge = |k: usize| (ring[k % ring.len()], ring[(k + 1) % ring.len()]);
    let rectangle_side = match (f.shape, name) {
        (FloeShape::Rectangle, "bottom") => Some(0),
        (FloeShape::Rectangle, "right") => Some(1),
        (FloeShape::Rectangle, "top") => Some(2),
        (FloeShape::Rectangle, "left") => Some(3),
        _ => None,
    };
    if let Some(k) = rectangle_side {
        return vec![edge(k)];
    }
    if let Some(k) = name
        .strip_prefix("edge-")
        .and_then(|k| k.parse::<usize>().ok())
    {
        return vec![edge(k)];
    }
    f.patches
        .iter()
        .filter(|p| p.name == name)
        .flat_map(|p| p.edges.iter().map(|&k| edge(k)))
        .collect()
}

/// The floe's mesh: the structured rectangle, a graded Delaunay mesh of its polygon, or a
/// Gmsh file; `segments` are the thin-ice segments the Delaunay mesh resolves.
pub fn floe_mesh(config: &Config, segments: &[Segment]) -> Result<Mesh, ProblemError> {
    let m = &config.mesh;
    match m.kind {
        MeshKind::Structured => Ok(Mesh::rectangle(
            config.floe.width,
            config.floe.height,
            m.nx,
            m.ny,
            m.diagonal,
        )),
        MeshKind::Gmsh => {
            let file = m.file.clone().unwrap_or_default();
            gmsh::read_msh(Path::new(&file)).map_err(|e| ProblemError::Mesh(e.to_string()))
        }
        MeshKind::Delaunay => {
            let polygon = config
                .floe_polygon()
                .map_err(|e| ProblemError::Mesh(e.to_string()))?;
            let t = &config.thickness;
            let fine = config.fine_cell_size();
            // The band where the thickness differs from h0 by more than 1 %: d_m plus
            // three spreads of the Gaussian exp(−ξ²/(2σ)).
            let band = t.mollifier_width + 3.0 * t.mollifier_spread.sqrt();
            let mut zones: Vec<RefinementZone> = segments
                .iter()
                .map(|s| RefinementZone::segment(s.a, s.b, band))
                .collect();
            let mut loaded: Vec<String> = Vec::new();
            if config.loads.is_empty() {
                loaded.push("left".to_string());
            }
            for l in &config.loads {
                match (l.kind, &l.patch, l.at) {
                    (LoadKind::Force, _, Some(at)) => {
                        zones.push(RefinementZone::disc(at, l.width.unwrap_or(2.0 * fine)));
                    }
                    (_, Some(patch), _) => loaded.push(patch.clone()),
                    _ => {}
                }
            }
            for name in &loaded {
                for (a, b) in patch_segments(config, name) {
                    zones.push(RefinementZone::segment(a, b, fine));
                }
            }
            let options = MeshOptions {
                cell_size: m.cell_size,
                min_angle_deg: m.min_angle,
                fine_cell_size: Some(fine),
                refine_near: zones,
                ..MeshOptions::default()
            };
            let (mut mesh, _) = Mesh::from_polygon(&polygon, &options)
                .map_err(|e| ProblemError::Mesh(e.to_string()))?;
            let mut groups: Vec<(String, Vec<String>)> = match config.floe.shape {
                FloeShape::Rectangle => ["bottom", "right", "top", "left"]
                    .iter()
                    .enumerate()
                    .map(|(k, n)| (n.to_string(), vec![format!("edge-{k}")]))
                    .collect(),
                FloeShape::Polygon => Vec::new(),
            };
            groups.extend(config.floe.patches.iter().map(|p| {
                (
                    p.name.clone(),
                    p.edges.iter().map(|k| format!("edge-{k}")).collect(),
                )
            }));
            for (name, parts) in groups {
                let edges: Vec<[usize; 2]> = parts
                    .iter()
                    .filter_map(|part| mesh.patch(part))
                    .flat_map(|p| p.edges.clone())
                    .collect();
                mesh.add_patch(Patch::new(name, edges))
                    .map_err(|e| ProblemError::Mesh(e.to_string()))?;
            }
            Ok(mesh)
        }
    }
}

/// Data a library caller gives in memory instead of the files a configuration would name
/// (the Python bindings' arrays): the mesh of `mesh.kind = "gmsh"` without `file`, the
/// values of `thickness.kind = "nodal"` without `file`. The configuration is checked against
/// it by [`Config::from_source_with`] (with [`FloeData::supplied`]).
#[derive(Debug, Clone, Default)]
pub struct FloeData {
    pub mesh: Option<Mesh>,
    /// m, one value per node of the mesh, in its node order.
    pub nodal_thickness: Option<Vec<f64>>,
}

impl FloeData {
    /// The data as the configuration's checks take it.
    pub fn supplied(&self) -> crate::config::Supplied<'_> {
        crate::config::Supplied {
            mesh: self.mesh.as_ref(),
            nodal_thickness: self.nodal_thickness.as_deref(),
        }
    }
}

/// What the floes of an ensemble on one mesh share (README, Performance): the structured
/// mesh itself, and the patterns, symbolic factors and position tables of its two systems
/// (those depend on the mesh and the held dofs alone; the thickness, and with it every
/// matrix value, is each floe's own). Built by the first floe that needs each part and
/// shared read-only by the others and their threads; cloning shares it. A floe whose mesh
/// or held dofs differ builds its own parts (and leaves them for the next such floe).
#[derive(Clone, Default)]
pub struct SharedSetup {
    systems: SystemCache,
    mesh: Arc<Mutex<Option<(StructuredKey, Mesh)>>>,
    mesh_hits: Arc<AtomicUsize>,
}

/// The structured mesh's parameters: width and height (their bits), nx, ny, diagonal.
type StructuredKey = (u64, u64, usize, usize, crate::mesh::Diagonal);

impl SharedSetup {
    /// The parts of the linear systems kept for the next floe.
    pub fn systems(&self) -> &SystemCache {
        &self.systems
    }

    /// How many floes took the structured mesh from here instead of building it.
    pub fn mesh_hits(&self) -> usize {
        self.mesh_hits.load(AtomicOrdering::Relaxed)
    }

    /// The structured mesh of `config`: the one kept here when its parameters are the same,
    /// else a new one (then kept).
    fn structured_mesh(&self, config: &Config) -> Mesh {
        let m = &config.mesh;
        let key = (
            config.floe.width.to_bits(),
            config.floe.height.to_bits(),
            m.nx,
            m.ny,
            m.diagonal,
        );
        // The slot holds a finished mesh or nothing, consistent after any panic.
        let mut slot = self.mesh.lock().unwrap_or_else(PoisonError::into_inner);
        match slot.as_ref() {
            Some((k, mesh)) if *k == key => {
                self.mesh_hits.fetch_add(1, AtomicOrdering::Relaxed);
                mesh.clone()
            }
            _ => {
                let mesh = Mesh::rectangle(
                    config.floe.width,
                    config.floe.height,
                    m.nx,
                    m.ny,
                    m.diagonal,
                );
                *slot = Some((key, mesh.clone()));
                mesh
            }
        }
    }
}

/// The problem of a validated, resolved configuration (see [`paper_problem_with`]).
pub fn paper_problem(config: &Config) -> Result<PaperProblem, ProblemError> {
    paper_problem_with(config, FloeData::default())
}

/// The problem of a validated, resolved configuration, with `data` in place of the files it
/// would name (see [`FloeData`]). Without `[[loads]]`: the paper's
/// conditions, the `right` patch clamped (or on rollers) and the `left` patch loaded; a
/// traction ramp's load is the unit traction 1 N/m along −x, so the load factor is L in N/m.
/// With `[[loads]]`: those loads, at load factor 1, and the support of `boundary.support`.
pub fn paper_problem_with(config: &Config, data: FloeData) -> Result<PaperProblem, ProblemError> {
    paper_problem_shared(config, data, None)
}

/// As [`paper_problem_with`], taking a structured mesh from `shared` when it holds it.
fn paper_problem_shared(
    config: &Config,
    data: FloeData,
    shared: Option<&SharedSetup>,
) -> Result<PaperProblem, ProblemError> {
    let in_memory_mesh = config.mesh.kind == MeshKind::Gmsh && config.mesh.file.is_none();
    if data.mesh.is_some() != in_memory_mesh {
        return Err(ProblemError::Mismatch(
            "a mesh is given in memory exactly when mesh.kind = \"gmsh\" has no `file`".to_string(),
        ));
    }
    let nodal = config.thickness.kind == ThicknessKind::Nodal;
    if data.nodal_thickness.is_some() != (nodal && config.thickness.file.is_none()) {
        return Err(ProblemError::Mismatch(
            "nodal thickness values are given in memory exactly when thickness.kind = \"nodal\" has no `file`"
                .to_string(),
        ));
    }
    // Thin-ice segments first: the Delaunay mesh refines around them. A polygon floe draws
    // its random centres inside the polygon.
    let field = match (config.floe.shape, config.mesh.kind) {
        (FloeShape::Polygon, _) => {
            let polygon = config
                .floe_polygon()
                .map_err(|e| ProblemError::Mesh(e.to_string()))?;
            thickness_field_in(config, |x| polygon.contains(x))
        }
        _ => thickness_field(config),
    };
    let mesh = match (data.mesh, shared) {
        (Some(mesh), _) => mesh,
        (None, Some(shared)) if config.mesh.kind == MeshKind::Structured => {
            shared.structured_mesh(config)
        }
        (None, _) => floe_mesh(config, &field.segments)?,
    };
    let field = if config.mesh.kind == MeshKind::Gmsh && config.thickness.kind == ThicknessKind::Dfn
    {
        thickness_field_in(config, |x| mesh.contains(x))
    } else {
        field
    };
    if field.grid.is_some() {
        if config.thickness.file.is_some() && field.grid.is_none() {
            return Err(ProblemError::Mesh(
                "the thickness grid cannot be read".to_string(),
            ));
        }
        if let Some(x) = mesh
            .nodes()
            .iter()
            .find(|&&x| !field.unfloored(x).is_finite())
        {
            return Err(ProblemError::ThicknessOutside { at: *x });
        }
    } else if config.thickness.kind == ThicknessKind::Grid {
        return Err(ProblemError::Mesh(
            "the thickness grid cannot be read".to_string(),
        ));
    }
    let thickness = match (data.nodal_thickness, &config.thickness.file) {
        (Some(values), _) => Thickness::Nodal(values),
        // The configuration has read the file once already (and refused it if bad).
        (None, Some(file)) if nodal => Thickness::Nodal(
            crate::config::read_nodal(file)
                .map_err(|e| ProblemError::Mismatch(e.to_string()))?
                .into_iter()
                .map(|(_, h)| h)
                .collect(),
        ),
        _ => Thickness::Field {
            field: field.clone(),
            sampling: config.thickness.sampling,
        },
    };
    let mut problem =
        Problem::new(mesh, thickness, Material::from(&config.material)).model(ModelOptions {
            phase_boundary: config.solver.phase_bc,
            phase_mass: config.solver.phase_mass,
        });
    let node_count = problem.mesh.node_count();
    if !config.loads.is_empty() {
        problem.support = config.boundary.support;
        let mut probe: Option<Vec<f64>> = None;
        for l in &config.loads {
            let patch = l.patch.clone().unwrap_or_default();
            match l.kind {
                LoadKind::Displacement => {
                    for (component, value) in [(Component::X, l.ux), (Component::Y, l.uy)] {
                        if let Some(value) = value {
                            let mut d = Dirichlet::patch(&patch, component, value);
                            d.scaled = l.scaled;
                            problem = problem.dirichlet(d);
                        }
                    }
                    if probe.is_none() {
                        let nodes = problem.mesh.patch_nodes(&patch).unwrap_or_default();
                        let (ux, uy) = (l.ux.unwrap_or(0.0), l.uy.unwrap_or(0.0));
                        let norm = ux.hypot(uy);
                        let dir = if norm > 0.0 {
                            [ux / norm, uy / norm]
                        } else {
                            [1.0, 0.0]
                        };
                        probe = Some(post::node_weights(node_count, &nodes, dir));
                    }
                }
                LoadKind::Traction => {
                    let load = match (l.traction, l.pressure) {
                        (Some(t), _) => Load::traction(&patch, t),
                        (None, p) => Load::Pressure {
                            patch: patch.clone(),
                            pressure: p.unwrap_or(0.0),
                        },
                    };
                    problem = problem.load(load);
                }
                LoadKind::Force | LoadKind::Contacts => {
                    if let (Some(at), Some(force)) = (l.at, l.force) {
                        problem = problem.load(Load::Point {
                            at,
                            force,
                            width: l.width.unwrap_or(2.0 * config.fine_cell_size()),
                        });
                    }
                }
            }
        }
        // Without a displacement load, the reaction reported is the applied loads' force
        // along their resultant: Σ ê·(K u) over the loaded dofs.
        let probe = match probe {
            Some(p) => p,
            None => {
                let f = problem.nodal_loads()?;
                let (fx, fy) = f
                    .chunks_exact(2)
                    .fold((0.0, 0.0), |(a, b), c| (a + c[0], b + c[1]));
                let norm = fx.hypot(fy);
                let dir = if norm > 0.0 {
                    [fx / norm, fy / norm]
                } else {
                    [1.0, 0.0]
                };
                let loaded: Vec<usize> = (0..node_count)
                    .filter(|&k| f[2 * k] != 0.0 || f[2 * k + 1] != 0.0)
                    .collect();
                post::node_weights(node_count, &loaded, dir)
            }
        };
        return Ok(PaperProblem {
            problem,
            probe,
            field,
        });
    }
    match config.boundary.right {
        RightEdge::Clamped => {
            problem = problem.dirichlet(Dirichlet::patch("right", Component::Both, 0.0));
        }
        RightEdge::Roller => {
            problem = problem.dirichlet(Dirichlet::patch("right", Component::X, 0.0));
            let right = problem.mesh.patch_nodes("right").unwrap_or_default();
            let nodes = problem.mesh.nodes();
            if let Some(&lowest) = right
                .iter()
                .min_by(|&&a, &&b| nodes[a][1].total_cmp(&nodes[b][1]))
            {
                problem = problem.dirichlet(Dirichlet::nodes(vec![lowest], Component::Y, 0.0));
            }
        }
    }
    let d = config.displacement();
    let loaded = match config.loading.kind {
        LoadingKind::Tension => Some((Component::X, -d, -1.0)),
        LoadingKind::Compression => Some((Component::X, d, 1.0)),
        LoadingKind::Shear => Some((Component::Y, d, 1.0)),
        LoadingKind::TractionRamp => None,
    };
    let probe = match loaded {
        Some((component, value, sign)) => {
            problem = problem.dirichlet(Dirichlet::patch("left", component, value));
            // The loaded condition's own dofs (a node also on the right edge stays clamped).
            let index = problem.dirichlet.len() - 1;
            let mut weights = vec![0.0; 2 * node_count];
            for dof in problem.dirichlet_dofs(index)? {
                weights[dof] = sign;
            }
            weights
        }
        None => {
            problem = problem.load(Load::traction("left", [-1.0, 0.0]));
            let left = problem
                .mesh
                .patch_nodes("left")
                .ok_or_else(|| ProblemError::UnknownPatch("left".to_string()))?;
            post::node_weights(node_count, &left, [-1.0, 0.0])
        }
    };
    Ok(PaperProblem {
        problem,
        probe,
        field,
    })
}

/// A floe set up for a run: the configuration, its problem and the solver.
pub struct Floe {
    config: Config,
    /// Whether the mesh and the nodal thickness were given in memory ([`FloeData`]): the
    /// configuration names no file for them, so a record of the run writes them.
    mesh_in_memory: bool,
    thickness_in_memory: bool,
    thickness: ThicknessField,
    probe: Vec<f64>,
    solver: Staggered,
    setup_warnings: Vec<String>,
    /// The fragments of the state a finished run left, computed once for the summary, the
    /// pictures and `fragments.geojson`.
    final_fragments: Option<Fragments>,
}

impl Floe {
    /// Builds everything a run needs from a validated, resolved configuration.
    pub fn new(config: &Config) -> Result<Floe, SolverError> {
        Floe::with_data(config, FloeData::default())
    }

    /// Like [`Floe::new`], with a mesh or nodal thickness given in memory in place of the
    /// files the configuration would name (see [`FloeData`]; the configuration is checked
    /// against it by [`Config::from_source_with`]).
    pub fn with_data(config: &Config, data: FloeData) -> Result<Floe, SolverError> {
        Floe::with_shared(config, data, &SharedSetup::default())
    }

    /// Like [`Floe::with_data`], taking what depends on the mesh alone from `shared` when
    /// an earlier floe on the same mesh left it there (an ensemble's floes; see
    /// [`SharedSetup`]). The run is the same as without it, number for number.
    pub fn with_shared(
        config: &Config,
        data: FloeData,
        shared: &SharedSetup,
    ) -> Result<Floe, SolverError> {
        let mesh_in_memory = data.mesh.is_some();
        let thickness_in_memory = data.nodal_thickness.is_some();
        let PaperProblem {
            problem,
            probe,
            field: thickness,
        } = paper_problem_shared(config, data, Some(shared))?;
        let options = SolverOptions {
            elasticity: config.solver.elasticity_solver,
            phase: config.solver.phase_solver,
            acceleration: config.solver.acceleration,
            anderson_depth: config.solver.anderson_depth,
            irreversibility: config.solver.irreversibility,
        };
        let solver = Staggered::with_cache(problem, options, shared.systems())?;
        let mut setup_warnings = config.warnings();
        let material = solver.material();
        let l = material.length_scale;
        if config.mesh.kind == MeshKind::Structured {
            let h = solver.mesh().cell_size();
            if h > l {
                let cost = match material.model {
                    FractureModel::At2 => format!(
                        "about {:.2} G per metre instead of G",
                        discrete_crack_cost(h, l, config.solver.phase_mass)
                    ),
                    FractureModel::At1 => "more than G per metre (AT1; not quantified)".to_string(),
                };
                setup_warnings.push(format!(
                    "cell size {h} m exceeds the phase-field length scale {l} m: the crack band is \
                     under-resolved and a crack costs {cost} \
                     (MODEL.md); refine mesh.nx and mesh.ny for converged crack energies"
                ));
            }
        } else {
            // Where the crack can run: the thin-ice bands, or the whole floe without them.
            let h = band_cell_size(solver.mesh(), &thickness)
                .unwrap_or_else(|| solver.mesh().cell_size());
            if h > l {
                let cost = match material.model {
                    FractureModel::At2 => format!(
                        "about {:.2} G",
                        discrete_crack_cost(h, l, config.solver.phase_mass)
                    ),
                    FractureModel::At1 => "more than G (AT1; not quantified)".to_string(),
                };
                let hint = match config.mesh.kind {
                    MeshKind::Gmsh => "mesh the file finer where the crack runs".to_string(),
                    _ => format!(
                        "lower mesh.fine_cell_size (now {} m) towards ℓ",
                        config.fine_cell_size()
                    ),
                };
                setup_warnings.push(format!(
                    "cells of {h:.3} m where the crack can run exceed the phase-field length scale {l} m: \
                     the crack band is under-resolved and a crack costs {cost} per metre there \
                     instead of G (MODEL.md); {hint} for converged crack energies"
                ));
            }
        }
        setup_warnings.extend(resolution_warnings(solver.mesh(), &thickness, config));
        if solver.elements().floor_active {
            setup_warnings.push(format!(
                "the thickness floor thickness.floor = {} m was active: some thin-ice segment is \
                 thinner than the floor",
                thickness.floor
            ));
        }
        Ok(Floe {
            config: config.clone(),
            mesh_in_memory,
            thickness_in_memory,
            thickness,
            probe,
            solver,
            setup_warnings,
            final_fragments: None,
        })
    }

    /// The staggered solver and its state.
    pub fn solver(&self) -> &Staggered {
        &self.solver
    }

    /// The staggered solver, to drive half-steps directly (benchmarks, studies).
    pub fn solver_mut(&mut self) -> &mut Staggered {
        // The caller may change the state: the run's fragments no longer describe it.
        self.final_fragments = None;
        &mut self.solver
    }

    /// The thickness field.
    pub fn thickness(&self) -> &ThicknessField {
        &self.thickness
    }

    /// The configuration of the run.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Whether the mesh was given in memory ([`FloeData::mesh`]), so that no file holds it.
    pub fn mesh_in_memory(&self) -> bool {
        self.mesh_in_memory
    }

    /// Whether the nodal thickness was given in memory ([`FloeData::nodal_thickness`]), so
    /// that no file holds it.
    pub fn thickness_in_memory(&self) -> bool {
        self.thickness_in_memory
    }

    /// The fragment options of the run's mesh and `[fracture]`.
    pub fn fragment_options(&self) -> FragmentOptions {
        self.config
            .fragment_options(self.solver.mesh().quality().largest_cell)
    }

    /// The fragments of the current state.
    pub fn fragments(&self) -> Fragments {
        if let Some(f) = &self.final_fragments {
            return f.clone();
        }
        let s = &self.solver;
        fragments::fragments(
            s.mesh(),
            s.elements(),
            s.phase_field(),
            s.material().density,
            &self.fragment_options(),
        )
    }

    /// The elastic check of the floe ([`protocols::check_elastic`]): the intact floe at
    /// load factor 1 and its AT1 onset ratio, without a staggered solve.
    pub fn check_elastic(&mut self) -> Result<post::OnsetCheck, SolverError> {
        self.final_fragments = None;
        protocols::check_elastic(&mut self.solver)
    }

    /// Sets the flag that stops a run ([`Floe::run`]) within one staggered iteration once
    /// another thread raises it: the run then returns [`SolverError::Cancelled`]. `None`
    /// (the default): nothing stops it.
    pub fn set_cancel(&mut self, cancel: Option<crate::solver::Cancel>) {
        self.solver.set_cancel(cancel);
    }

    /// The weights of the force reported as each step's `reaction`.
    pub fn probe(&self) -> &[f64] {
        &self.probe
    }

    /// Runs the configured experiment; `on_step` sees every load step as it finishes, with
    /// the solver's state at the end of that step (to print progress or write fields).
    pub fn run(
        &mut self,
        mut on_step: impl FnMut(&StepRecord, &Staggered),
    ) -> Result<RunReport, SolverError> {
        let started = Instant::now();
        self.final_fragments = None;
        let c = &self.config;
        let criteria = StopCriteria::plain(c.solver.tolerance, c.solver.max_iterations);
        let mut warnings = self.setup_warnings.clone();
        let mut settle_steps = Vec::new();
        let mut ramp_timings = None;
        let (steps, critical_load, intact_reaction, fractured) = if c.loading.kind.is_displacement()
        {
            let test = DisplacementFracture {
                min_phase: c.fracture.min_phase,
                residual_fraction: c.fracture.residual_fraction,
            };
            let run =
                protocols::displacement_loading(&mut self.solver, &self.probe, criteria, test)?;
            on_step(&run.step, &self.solver);
            let fractured = run.step.fractured;
            (vec![run.step], None, Some(run.intact_reaction), fractured)
        } else {
            let l = &c.loading;
            let ramp_criteria = StopCriteria {
                tolerance: l.tolerance.unwrap_or(c.solver.tolerance),
                rate_aware: l.rate_aware,
                inner: l.inner_tolerance,
                ..criteria
            };
            let options = RampOptions {
                start: l.start,
                step: l.step,
                max: l.max,
                search: l.search,
                breaking: l.breaking,
                start_from: c.solver.start,
                early_stop: c.solver.early_stop,
                criteria: ramp_criteria,
                fracture: TractionFracture {
                    min_phase: c.fracture.min_phase,
                    min_displacement: c.fracture.min_displacement,
                    fragments: (c.fracture.test == crate::config::FractureTest::Fragments)
                        .then(|| self.fragment_options()),
                },
                ..RampOptions::default()
            };
            let ramp =
                protocols::traction_ramp(&mut self.solver, &self.probe, &options, &mut on_step)?;
            if let (Some(critical), true) = (ramp.critical_load, c.fracture.settle) {
                let settle_options = SettleOptions {
                    criteria: StopCriteria {
                        inner: l.inner_tolerance,
                        ..criteria
                    },
                    max_steps: SETTLE_MAX_STEPS,
                    test: DisplacementFracture {
                        min_phase: c.fracture.min_phase,
                        residual_fraction: c.fracture.residual_fraction,
                    },
                    plateau: c.fracture.settle_plateau,
                    pieces: Some(self.fragment_options()),
                    max_overload: SETTLE_MAX_OVERLOAD,
                };
                let (solver, outcome) = protocols::settle(
                    self.solver.problem(),
                    *self.solver.options(),
                    ramp.held.as_ref(),
                    critical,
                    &self.probe,
                    &settle_options,
                    self.solver.cancel(),
                )?;
                if !outcome.separated {
                    warnings.push(format!(
                        "the settled crack did not separate the floe within {SETTLE_MAX_STEPS} displacement steps or 1.5 times the critical load's displacement of the loaded dofs (crushing rather than a split?); the fields are those of the last step"
                    ));
                }
                settle_steps = outcome.steps;
                ramp_timings = Some(self.solver.timings());
                self.solver = solver;
            }
            if ramp.critical_load.is_none() {
                // With `[[loads]]` the ramp raises a load factor, not a traction.
                warnings.push(if c.loads.is_empty() {
                    format!(
                        "the traction ramp reached loading.max = {} N/m without complete fracture",
                        l.max
                    )
                } else {
                    format!(
                        "the load factor reached loading.max = {} without complete fracture",
                        l.max
                    )
                });
            }
            let fractured = ramp.critical_load.is_some();
            (ramp.steps, ramp.critical_load, None, fractured)
        };
        for (i, s) in steps.iter().enumerate() {
            if !s.converged && !s.fractured {
                warnings.push(format!(
                    "load step {} did not converge in {} iterations (last max |Δs| = {:.3e})",
                    i + 1,
                    s.iterations,
                    s.max_phase_change
                ));
            }
        }
        let factor_run = !c.loads.is_empty();
        Ok(RunReport {
            fractured,
            critical_load: if factor_run { None } else { critical_load },
            critical_load_factor: if factor_run { critical_load } else { None },
            intact_reaction,
            steps,
            settle: settle_steps,
            warnings,
            seconds: started.elapsed().as_secs_f64(),
            mesh: self.mesh_info(),
            thickness: self.thickness_info(),
            fragments: {
                let pieces = self.fragments();
                let summary = FragmentSummary::of(&pieces);
                self.final_fragments = Some(pieces);
                summary
            },
            timings: match ramp_timings {
                Some(t) => t.plus(&self.solver.timings()),
                None => self.solver.timings(),
            },
        })
    }

    /// The mesh's size figures.
    pub fn mesh_info(&self) -> MeshInfo {
        let mesh = self.solver.mesh();
        MeshInfo {
            nodes: mesh.node_count(),
            triangles: mesh.triangles().len(),
            cell_size: mesh.cell_size(),
            quality: mesh.quality(),
            reoriented: mesh.reoriented(),
        }
    }

    /// The thickness figures of the run.
    pub fn thickness_info(&self) -> ThicknessInfo {
        thickness_info(self.solver.elements(), &self.thickness)
    }
}

/// A triangle's centroid and cell size (the larger side of its bounding box, the measure
/// [`Mesh::cell_size`] uses), m.
fn centroid_and_size(mesh: &Mesh, t: &[usize; 3]) -> ([f64; 2], f64) {
    let p = t.map(|n| mesh.nodes()[n]);
    let c = [
        (p[0][0] + p[1][0] + p[2][0]) / 3.0,
        (p[0][1] + p[1][1] + p[2][1]) / 3.0,
    ];
    let size = (0..3).fold(0.0f64, |h, i| {
        let (a, b) = (p[i], p[(i + 1) % 3]);
        h.max((a[0] - b[0]).abs()).max((a[1] - b[1]).abs())
    });
    (c, size)
}

/// The largest cell (side of a triangle's bounding box, m) within the thin-ice bands (|d| ≤
/// d_m of a segment), or `None` without segments.
pub fn band_cell_size(mesh: &Mesh, field: &ThicknessField) -> Option<f64> {
    if field.segments.is_empty() {
        return None;
    }
    let mut cell: f64 = 0.0;
    for t in mesh.triangles() {
        let (c, size) = centroid_and_size(mesh, t);
        if field
            .segments
            .iter()
            .any(|s| s.distance(c) <= field.mollifier_width)
        {
            cell = cell.max(size);
        }
    }
    (cell > 0.0).then_some(cell)
}

/// The discrete AT2 cost of a straight crack per metre, in units of G, on P1 elements of size
/// `h` (docs/model.md, Reference values; AT1's profile differs and is not covered): away from the crack d = 1 − s solves the three-point
/// recurrence a(d_{k−1} + d_{k+1}) + b d_k = 0 of the 1D energy, so d_k = r^k and the cost is
/// b + 2ar; 1.233 at 5 m cells with ℓ = 1 m and the consistent mass, 1.601 lumped.
pub fn discrete_crack_cost(h: f64, l: f64, mass: crate::problem::PhaseMass) -> f64 {
    let (a, b) = match mass {
        crate::problem::PhaseMass::Consistent => {
            (-l / h + h / (24.0 * l), 2.0 * l / h + h / (6.0 * l))
        }
        crate::problem::PhaseMass::Lumped => (-l / h, 2.0 * l / h + h / (4.0 * l)),
    };
    let q = -b / a;
    let r = if q > 0.0 {
        (q - (q * q - 4.0).sqrt()) / 2.0
    } else {
        (q + (q * q - 4.0).sqrt()) / 2.0
    };
    b + 2.0 * a * r
}

/// The resolution guard: a warning for every thin-ice segment whose band is not resolved by
/// at least two cells across its full-depth core (width 2 d_m) on `mesh`, with the numbers
/// and what to set. The cell size there is the largest side of the bounding box of a
/// triangle whose centroid lies in the core.
pub fn resolution_warnings(mesh: &Mesh, field: &ThicknessField, config: &Config) -> Vec<String> {
    let dm = field.mollifier_width;
    let mut warnings = Vec::new();
    for (k, seg) in field.segments.iter().enumerate() {
        let mut cell: f64 = 0.0;
        let mut touched = false;
        for t in mesh.triangles() {
            let (c, size) = centroid_and_size(mesh, t);
            if seg.distance(c) <= dm.max(0.5 * size) {
                touched = true;
                cell = cell.max(size);
            }
        }
        if touched && cell > dm {
            let hint = match config.mesh.kind {
                MeshKind::Structured => format!(
                    "set mesh.kind = \"delaunay\" (cells of mesh.fine_cell_size = {} m there by default) or refine mesh.nx and mesh.ny to cells of at most {dm} m",
                    0.5 * dm
                ),
                MeshKind::Gmsh => {
                    format!("mesh the file with cells of at most {dm} m along the thin ice")
                }
                MeshKind::Delaunay => format!("set mesh.fine_cell_size to at most {dm} m"),
            };
            warnings.push(format!(
                "thin-ice segment {k} is under-resolved: its full-depth band is {} m wide but the cells there are {cell} m, fewer than two across, so the thin ice may be invisible to the critical load; {hint}",
                2.0 * dm
            ));
        }
    }
    warnings
}

/// The thickness figures of a run with these elements and field.
pub fn thickness_info(el: &Elements, field: &ThicknessField) -> ThicknessInfo {
    let area: f64 = el.area.iter().sum();
    ThicknessInfo {
        mean: el.thickness_integral.iter().sum::<f64>() / area,
        min: el
            .nodal_thickness
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
        floor_active: el.floor_active,
        alpha: field.alpha(),
        segments: field.segments.iter().map(SegmentInfo::from).collect(),
    }
}

/// The configuration overrides of a split (`floecrack split`, and for a Rust caller with
/// [`Config::load`]): the GeoJSON floe at `floe` as a polygon meshed by Delaunay, free, loaded
/// by the contacts at `contacts` (each spread over `width` m of boundary, by default two fine
/// cells) with the load factor raised from 0.1 in steps of 0.1 to 1
/// (or, with `ramp`, on to 100 until it breaks), broken when it makes two fragments, its crack
/// settled. A `thickness` property of the feature sets `thickness.value`. Returns the
/// overrides (the caller's own come after them) and the feature's `id`, each piece's parent.
pub fn split_overrides(
    floe: &Path,
    contacts: &Path,
    width: Option<f64>,
    ramp: bool,
) -> Result<(Vec<String>, Option<serde_json::Value>), crate::config::ConfigError> {
    use crate::config::ConfigError;
    let name = floe.display().to_string();
    let text = crate::input::read_text(floe, crate::input::DATA_LIMIT)
        .map_err(|e| ConfigError::general(format!("cannot read the floe `{name}`: {e}")))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ConfigError::general(format!("the floe `{name}` is not JSON: {e}")))?;
    let (_, info) = crate::geometry::Polygon::from_geojson_feature(&value)
        .map_err(|e| ConfigError::general(format!("the floe `{name}`: {e}")))?;
    let absolute = |p: &Path| {
        std::path::absolute(p)
            .unwrap_or_else(|_| p.to_path_buf())
            .display()
            .to_string()
    };
    let mut overrides = vec![
        "floe.shape=\"polygon\"".to_string(),
        format!("floe.file={:?}", absolute(floe)),
        "mesh.kind=\"delaunay\"".to_string(),
        "boundary.support=\"free\"".to_string(),
        match width {
            Some(w) => format!(
                "loads=[{{kind=\"contacts\",file={:?},width={w:?}}}]",
                absolute(contacts)
            ),
            None => format!(
                "loads=[{{kind=\"contacts\",file={:?}}}]",
                absolute(contacts)
            ),
        },
        "loading.kind=\"traction-ramp\"".to_string(),
        "loading.start=0.1".to_string(),
        "loading.step=0.1".to_string(),
        format!("loading.max={}", if ramp { 100.0 } else { 1.0 }),
        "fracture.test=\"fragments\"".to_string(),
        "fracture.settle=true".to_string(),
    ];
    if let Some(h) = info.properties.get("thickness") {
        let h = h
            .as_f64()
            .filter(|h| h.is_finite() && *h > 0.0)
            .ok_or_else(|| {
                ConfigError::general(format!(
                    "the floe `{name}`: its `thickness` property must be a positive number, got {h}"
                ))
            })?;
        overrides.push(format!("thickness.value={h}"));
    }
    Ok((overrides, info.id))
}

/// Describes a step in one line for progress output.
pub fn describe_step(index: usize, config: &Config, s: &StepRecord) -> String {
    let load = match s.load {
        Some(l) if !config.loads.is_empty() => format!("load factor {l}"),
        Some(l) => format!("L = {:.1} kN/m", l / 1e3),
        None => format!("{:?}", config.loading.kind).to_lowercase(),
    };
    format!(
        "step {index}: {load}, {} iterations{}, min s = {:.3e}, max |u| = {:.3e} m, reaction = {:.4e} N{} ({:.2} s)",
        s.iterations,
        if s.converged { "" } else { " (not converged)" },
        s.min_phase,
        s.max_displacement,
        s.reaction,
        if s.fractured { ", FRACTURED" } else { "" },
        s.seconds
    )
}

/// The memory available to a new run, bytes (`MemAvailable` of `/proc/meminfo`; `None`
/// where it cannot be read). Compared with [`memory_estimate`] before a run starts.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The memory a run on a mesh of `nodes` nodes needs, bytes: 20 MiB plus 350·log₂(n) bytes
/// per node, which bounds what was measured (maximum resident set of one traction step:
/// 58 MB at 100 × 100 cells, 175 MB at 200 × 200, 658 MB at 400 × 400; the Cholesky factor
/// of the elasticity system, which grows as n log n, is most of it) by 10 to 45 %; with the
/// single-precision copy of that factor that `loading.inner_tolerance = "adaptive"` keeps
/// (half the factor again: 65 MB at 100 × 100, 208 MB at 200 × 200 on a random floe's fast
/// ramp, 803 MB at 400 × 400), by 5 to 25 %.
pub fn memory_estimate(nodes: u64) -> u64 {
    let n = nodes.max(2) as f64;
    ((20u64 << 20) as f64 + 350.0 * n * n.log2()).min(u64::MAX as f64) as u64
}

/// About how many nodes the configuration's mesh has, before it is built: exact for the
/// structured mesh, from the floe's area and the cell sizes for a Delaunay mesh (a lower
/// bound: the refinement around a random network's lines and at loads is not counted),
/// `None` for a Gmsh file (its size is the file's).
pub fn estimated_nodes(config: &Config) -> Option<u64> {
    let m = &config.mesh;
    match m.kind {
        MeshKind::Structured => {
            let nodes = (m.nx as u128 + 1) * (m.ny as u128 + 1);
            Some(nodes.min(u64::MAX as u128) as u64)
        }
        MeshKind::Gmsh => None,
        MeshKind::Delaunay => {
            // An equilateral triangle of side c has area (√3/4)c², and a triangulation has
            // about twice as many triangles as nodes.
            let per_node = |c: f64| 2.0 * (3f64.sqrt() / 4.0) * c * c;
            let area = config.floe_polygon().ok()?.area();
            let t = &config.thickness;
            let band = t.mollifier_width + 3.0 * t.mollifier_spread.sqrt();
            let fine = config.fine_cell_size();
            let lines: f64 = t
                .segments
                .iter()
                .map(|s| (s.b[0] - s.a[0]).hypot(s.b[1] - s.a[1]) * 2.0 * band)
                .sum();
            let nodes = area / per_node(m.cell_size) + lines / per_node(fine);
            Some(if nodes.is_finite() {
                nodes.min(u64::MAX as f64) as u64
            } else {
                u64::MAX
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::PhaseMass;

    #[test]
    fn discrete_crack_costs_are_the_model_values() {
        // docs/model.md: 1.233 G, 1.063 G, 1.010 G at 5, 2.5, 1 m cells (consistent), 1.601 G at
        // 5 m lumped; quoted to four digits.
        for (h, cost) in [(5.0, 1.233), (2.5, 1.063), (1.0, 1.010)] {
            assert!((discrete_crack_cost(h, 1.0, PhaseMass::Consistent) - cost).abs() < 5e-4);
        }
        assert!((discrete_crack_cost(5.0, 1.0, PhaseMass::Lumped) - 1.601).abs() < 5e-4);
    }
}
