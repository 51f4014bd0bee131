//! The floe a configuration describes, as a [`Problem`]: the mesh (structured, Delaunay or
//! Gmsh), the thickness field on it, the material, and the conditions: the paper's edges
//! (docs/model.md, Boundary conditions) or `[[loads]]` on any patch. Entry point:
//! [`paper_problem_with`].

use super::*;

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
        (ThicknessKind::Grid, Some(file)) => crate::io::config::read_grid(file)
            .ok()
            .map(std::sync::Arc::new),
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
pub(super) fn patch_segments(config: &Config, name: &str) -> Vec<([f64; 2], [f64; 2])> {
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
            crate::io::input::read_msh(Path::new(&file))
                .map_err(|e| ProblemError::Mesh(e.to_string()))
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
    pub fn supplied(&self) -> crate::io::config::Supplied<'_> {
        crate::io::config::Supplied {
            mesh: self.mesh.as_ref(),
            nodal_thickness: self.nodal_thickness.as_deref(),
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
pub(super) fn paper_problem_shared(
    config: &Config,
    data: FloeData,
    shared: Option<&SharedSetup>,
) -> Result<PaperProblem, ProblemError> {
    check_supplied(config, &data)?;
    let (problem, field) = floe_problem(config, data, shared)?;
    let (problem, probe) = if config.loads.is_empty() {
        paper_conditions(config, problem)?
    } else {
        any_loads(config, problem)?
    };
    Ok(PaperProblem {
        problem,
        probe,
        field,
    })
}

/// Checks that `data` holds a mesh or nodal thickness exactly when the configuration names
/// no file for them.
pub(super) fn check_supplied(config: &Config, data: &FloeData) -> Result<(), ProblemError> {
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
    Ok(())
}

/// The floe of `config` without its conditions: the mesh (from `data`, `shared` or built),
/// the thickness on it and the material, and the thickness field they came from.
pub(super) fn floe_problem(
    config: &Config,
    data: FloeData,
    shared: Option<&SharedSetup>,
) -> Result<(Problem, ThicknessField), ProblemError> {
    let nodal = config.thickness.kind == ThicknessKind::Nodal;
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
            crate::io::config::read_nodal(file)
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
    let problem =
        Problem::new(mesh, thickness, Material::from(&config.material)).model(ModelOptions {
            phase_boundary: config.solver.phase_bc,
            phase_mass: config.solver.phase_mass,
        });
    Ok((problem, field))
}

/// The loads of `[[loads]]` on `problem` at load factor 1, with the support of
/// `boundary.support`, and the weights of the force a run reports: along the first
/// displacement load, or else along the applied loads' resultant.
pub(super) fn any_loads(
    config: &Config,
    mut problem: Problem,
) -> Result<(Problem, Vec<f64>), ProblemError> {
    let node_count = problem.mesh.node_count();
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
    Ok((problem, probe))
}

/// The paper's conditions on `problem` (the `right` patch clamped or on rollers, the `left`
/// patch loaded by `[loading]`), and the weights of the force a run reports.
pub(super) fn paper_conditions(
    config: &Config,
    mut problem: Problem,
) -> Result<(Problem, Vec<f64>), ProblemError> {
    let node_count = problem.mesh.node_count();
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
    Ok((problem, probe))
}
