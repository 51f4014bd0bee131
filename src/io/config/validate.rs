//! Checking a configuration: every value in its range, the combinations that make sense,
//! the floe's files and in-memory data as the run will read them ([`Config::validate`],
//! [`Config::validate_floe_with`]), and the warnings a run reports ([`Config::warnings`]).

use super::*;

impl Config {
    /// Checks ranges; the error names the key and the value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_floe_size()?;
        self.validate_material()?;
        self.validate_thickness()?;
        self.validate_loading()?;
        self.validate_solver()?;
        self.validate_fracture()?;
        Ok(())
    }

    /// Checks The floe's size and the structured mesh's counts.
    fn validate_floe_size(&self) -> Result<(), ConfigError> {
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
        Ok(())
    }

    /// Checks `[material]`.
    fn validate_material(&self) -> Result<(), ConfigError> {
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
        Ok(())
    }

    /// Checks `[thickness]`: every key whatever the kind.
    fn validate_thickness(&self) -> Result<(), ConfigError> {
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
        Ok(())
    }

    /// Checks `[loading]`.
    fn validate_loading(&self) -> Result<(), ConfigError> {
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
            if !(l.bracket_tolerance > 0.0 && l.bracket_tolerance < 1.0) {
                return Err(ConfigError::key(
                    "loading.bracket_tolerance",
                    format!(
                        "must be between 0 and 1 (exclusive), got {}",
                        shown(l.bracket_tolerance)
                    ),
                ));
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
        Ok(())
    }

    /// Checks `[solver]`, with the material and mesh it must suit.
    fn validate_solver(&self) -> Result<(), ConfigError> {
        let m = &self.material;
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
        Ok(())
    }

    /// Checks `[fracture]`.
    fn validate_fracture(&self) -> Result<(), ConfigError> {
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
            check_delaunay(m)?;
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
                crate::io::input::read_msh(Path::new(file))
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
        check_patches(f)?;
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
            check_load_keys(k, l)?;
            self.check_load_target(k, l, &names, polygon.as_ref())?;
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

    /// Checks what load `k` (`loads[k]`) acts on: its patch among `names`, or its point
    /// within its width of the `polygon`'s boundary.
    fn check_load_target(
        &self,
        k: usize,
        l: &LoadConfig,
        names: &[String],
        polygon: Option<&crate::geometry::Polygon>,
    ) -> Result<(), ConfigError> {
        let key = |name: &str| format!("loads[{k}].{name}");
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
                if l.kind == LoadKind::Traction && l.traction.is_some() == l.pressure.is_some() {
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
        Ok(())
    }

    /// Checks `thickness.kind = "nodal"`: its values (the file's, or `supplied`) are finite
    /// and positive, one per node of a mesh of `mesh_nodes` nodes (`None`: a Delaunay mesh,
    /// whose nodes are not known before it is made, which is refused).
    pub(crate) fn validate_nodal_thickness(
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
}

/// The name of a load kind, as in the file.
pub(crate) fn kind_name(kind: LoadKind) -> &'static str {
    match kind {
        LoadKind::Traction => "traction",
        LoadKind::Displacement => "displacement",
        LoadKind::Force => "force",
        LoadKind::Contacts => "contacts",
    }
}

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

/// Checks the keys of load `k` (`loads[k]`): only those of its kind, every number finite.
fn check_load_keys(k: usize, l: &LoadConfig) -> Result<(), ConfigError> {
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
    Ok(())
}

/// Checks the floe's `[[floe.patches]]`: each named, with edges of the outline.
fn check_patches(f: &FloeConfig) -> Result<(), ConfigError> {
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
    Ok(())
}

/// Checks the Delaunay mesher's sizes and angle.
fn check_delaunay(m: &MeshConfig) -> Result<(), ConfigError> {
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
    Ok(())
}
