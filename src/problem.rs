//! A floe problem as data: the mesh, the thickness, the material, the model's options, the
//! Dirichlet conditions and the loads (docs/model.md). Nothing here knows the configuration file:
//! the paper's experiments build a [`Problem`] in `experiment`, and any program can build one
//! in code.
//!
//! ```
//! use floecrack::mesh::{Diagonal, Mesh};
//! use floecrack::problem::{Component, Dirichlet, Load, Problem};
//! use floecrack::physics::material::Material;
//! use floecrack::physics::thickness::Thickness;
//!
//! let mesh = Mesh::rectangle(100.0, 50.0, 10, 5, Diagonal::Right);
//! let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
//!     .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
//!     .load(Load::traction("left", [-1.0, 0.0]));
//! assert!(problem.validate().is_ok());
//! ```

use crate::mesh::Mesh;
use crate::physics::material::Material;
use crate::physics::thickness::Thickness;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The phase-field boundary condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PhaseBoundary {
    /// s = 1 on all of ∂Ω (eqs. 5b, 7b).
    Dirichlet,
    /// ∇s·n = 0.
    Natural,
}

/// The mass term of the phase-field equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PhaseMass {
    /// The consistent P1 mass, as FEniCS assembles it.
    Consistent,
    /// Both reaction terms and the right-hand side lumped (row sums on the diagonal).
    Lumped,
}

/// The options of the model that are not material constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    /// The phase-field boundary condition on the whole boundary.
    pub phase_boundary: PhaseBoundary,
    /// The mass term of the phase-field equation.
    pub phase_mass: PhaseMass,
}

impl Default for ModelOptions {
    /// The paper's: s = 1 on the boundary, consistent mass.
    fn default() -> Self {
        ModelOptions {
            phase_boundary: PhaseBoundary::Dirichlet,
            phase_mass: PhaseMass::Consistent,
        }
    }
}

/// Which displacement components a Dirichlet condition holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Component {
    /// u1 only.
    X,
    /// u2 only.
    Y,
    /// Both components.
    Both,
}

impl Component {
    /// The component indices (0 = x, 1 = y).
    pub fn indices(self) -> &'static [usize] {
        match self {
            Component::X => &[0],
            Component::Y => &[1],
            Component::Both => &[0, 1],
        }
    }
}

/// Where a condition or a load acts.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Every node of the named boundary patch.
    Patch(String),
    /// These nodes.
    Nodes(Vec<usize>),
}

/// A prescribed displacement: `component` of every node of `target` is held at `value`, m
/// (times the load factor when `scaled`). A dof already held by an earlier condition keeps
/// the earlier value.
#[derive(Debug, Clone, PartialEq)]
pub struct Dirichlet {
    /// Where the condition holds.
    pub target: Target,
    /// Which components it holds.
    pub component: Component,
    /// The prescribed displacement, m.
    pub value: f64,
    /// Whether the value is scaled by the load factor (it stays fixed otherwise).
    pub scaled: bool,
}

impl Dirichlet {
    /// `component` held at `value` (m) on the patch called `name`.
    pub fn patch(name: &str, component: Component, value: f64) -> Dirichlet {
        Dirichlet {
            target: Target::Patch(name.to_string()),
            component,
            value,
            scaled: false,
        }
    }

    /// `component` held at `value` (m) at `nodes`.
    pub fn nodes(nodes: Vec<usize>, component: Component, value: f64) -> Dirichlet {
        Dirichlet {
            target: Target::Nodes(nodes),
            component,
            value,
            scaled: false,
        }
    }

    /// The same condition with its value scaled by the load factor.
    pub fn scaled(mut self) -> Dirichlet {
        self.scaled = true;
        self
    }
}

/// A traction that varies along the boundary: N/m at a point (m).
pub type TractionFn = Arc<dyn Fn([f64; 2]) -> [f64; 2] + Send + Sync>;

/// The traction of a [`Load::Traction`].
#[derive(Clone)]
pub enum Traction {
    /// The same traction everywhere on the patch, N/m.
    Constant([f64; 2]),
    /// A traction depending on the position, N/m; integrated with a two-point Gauss rule per
    /// edge (exact for tractions linear along the edge).
    Function(TractionFn),
}

impl std::fmt::Debug for Traction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Traction::Constant(t) => write!(f, "Constant({t:?})"),
            Traction::Function(_) => write!(f, "Function(..)"),
        }
    }
}

/// A load, at load factor 1 (a protocol scales all loads by one factor).
#[derive(Debug, Clone)]
pub enum Load {
    /// A traction (force per metre of boundary, N/m) on the patch called `patch`.
    Traction {
        /// The patch's name.
        patch: String,
        /// N/m.
        traction: Traction,
    },
    /// A pressure (N/m, positive pushes into the floe) on the patch called `patch`: the
    /// traction −p n with n the outward normal of each edge.
    Pressure {
        /// The patch's name.
        patch: String,
        /// N/m.
        pressure: f64,
    },
    /// A force (N) at a boundary point, spread along the boundary over an arc of length
    /// `width` (m) centred at the boundary point nearest to `at` by the smooth kernel
    /// (1 + cos(2πσ/width))/width of the arc length σ, which integrates to 1: the consistent
    /// nodal loads sum to `force` exactly.
    Point {
        /// m.
        at: [f64; 2],
        /// N.
        force: [f64; 2],
        /// m.
        width: f64,
    },
    /// A force (N) at a node.
    Nodal {
        /// The node's index.
        node: usize,
        /// N.
        force: [f64; 2],
    },
}

impl Load {
    /// A constant traction `traction` (N/m) on the patch called `patch`.
    pub fn traction(patch: &str, traction: [f64; 2]) -> Load {
        Load::Traction {
            patch: patch.to_string(),
            traction: Traction::Constant(traction),
        }
    }
}

/// How the floe is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Support {
    /// By its Dirichlet conditions, which must remove the rigid motions.
    #[default]
    Held,
    /// By nothing (a floe in the pack): the net force and torque of the loads are balanced by
    /// the floe's rigid-body acceleration (inertia relief, docs/model.md), and three dofs are
    /// pinned to remove the rigid motions, whose reactions then vanish. No Dirichlet
    /// condition is allowed.
    Free,
}

/// Why a problem cannot be solved as given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error("no boundary patch is called `{0}`")]
    UnknownPatch(String),
    #[error("node {node} is out of range (the mesh has {nodes} nodes)")]
    NodeOutOfRange { node: usize, nodes: usize },
    #[error("the thickness has {got} nodal values for {nodes} nodes")]
    ThicknessLength { got: usize, nodes: usize },
    #[error("the thickness at node {node} is {value} m; it must be positive and finite")]
    BadThickness { node: usize, value: f64 },
    #[error("the mesh could not be made: {0}")]
    Mesh(String),
    #[error("the data given does not match the configuration: {0}")]
    Mismatch(String),
    #[error(
        "the thickness grid has no value at the floe's node {at:?} (outside the grid or next to NODATA)"
    )]
    ThicknessOutside { at: [f64; 2] },
    #[error("{what} is not finite")]
    NotFinite { what: String },
    #[error(
        "a free floe (support = free) cannot have Dirichlet conditions; condition {0} holds it"
    )]
    FreeWithDirichlet(usize),
    #[error(
        "load {load}: the point {at:?} is {distance} m from the boundary, farther than the width {width} m"
    )]
    PointOffBoundary {
        load: usize,
        at: [f64; 2],
        distance: f64,
        width: f64,
    },
    #[error("load {load}: the width {width} m must be positive and finite")]
    BadWidth { load: usize, width: f64 },
}

/// A floe problem: everything the solver needs, as data.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The floe's triangulation (m) with its named boundary patches.
    pub mesh: Mesh,
    /// The ice thickness h(x), m.
    pub thickness: Thickness,
    /// The elastic and fracture constants.
    pub material: Material,
    /// The phase-field boundary condition and mass.
    pub model: ModelOptions,
    /// Prescribed displacements, applied in order.
    pub dirichlet: Vec<Dirichlet>,
    /// Prescribed phase-field values at nodes (besides the boundary condition of
    /// `model.phase_boundary`), e.g. a pre-existing crack (s = 0).
    pub phase_dirichlet: Vec<(usize, f64)>,
    /// The loads at load factor 1.
    pub loads: Vec<Load>,
    /// How the floe is held.
    pub support: Support,
}

impl Problem {
    /// A problem on `mesh` with the paper's model options, no conditions and no loads.
    pub fn new(mesh: Mesh, thickness: Thickness, material: Material) -> Problem {
        Problem {
            mesh,
            thickness,
            material,
            model: ModelOptions::default(),
            dirichlet: Vec::new(),
            phase_dirichlet: Vec::new(),
            loads: Vec::new(),
            support: Support::Held,
        }
    }

    /// Adds a Dirichlet condition.
    pub fn dirichlet(mut self, condition: Dirichlet) -> Problem {
        self.dirichlet.push(condition);
        self
    }

    /// Adds a load.
    pub fn load(mut self, load: Load) -> Problem {
        self.loads.push(load);
        self
    }

    /// Sets the model options.
    pub fn model(mut self, model: ModelOptions) -> Problem {
        self.model = model;
        self
    }

    /// Sets the support.
    pub fn support(mut self, support: Support) -> Problem {
        self.support = support;
        self
    }

    /// The nodes a target names.
    pub fn target_nodes(&self, target: &Target) -> Result<Vec<usize>, ProblemError> {
        match target {
            Target::Patch(name) => self
                .mesh
                .patch_nodes(name)
                .ok_or_else(|| ProblemError::UnknownPatch(name.clone())),
            Target::Nodes(nodes) => {
                for &node in nodes {
                    self.check_node(node)?;
                }
                Ok(nodes.clone())
            }
        }
    }

    fn check_node(&self, node: usize) -> Result<(), ProblemError> {
        let nodes = self.mesh.node_count();
        if node < nodes {
            Ok(())
        } else {
            Err(ProblemError::NodeOutOfRange { node, nodes })
        }
    }

    /// Checks that every name and index refers to something and every value is finite.
    pub fn validate(&self) -> Result<(), ProblemError> {
        if self.support == Support::Free && !self.dirichlet.is_empty() {
            return Err(ProblemError::FreeWithDirichlet(0));
        }
        if let Thickness::Nodal(values) = &self.thickness {
            if values.len() != self.mesh.node_count() {
                return Err(ProblemError::ThicknessLength {
                    got: values.len(),
                    nodes: self.mesh.node_count(),
                });
            }
            if let Some((node, &value)) = values
                .iter()
                .enumerate()
                .find(|(_, h)| !(h.is_finite() && **h > 0.0))
            {
                return Err(ProblemError::BadThickness { node, value });
            }
        }
        for (k, d) in self.dirichlet.iter().enumerate() {
            self.target_nodes(&d.target)?;
            if !d.value.is_finite() {
                return Err(ProblemError::NotFinite {
                    what: format!("the value of Dirichlet condition {k}"),
                });
            }
        }
        for &(node, value) in &self.phase_dirichlet {
            self.check_node(node)?;
            if !value.is_finite() {
                return Err(ProblemError::NotFinite {
                    what: format!("the phase-field value at node {node}"),
                });
            }
        }
        for (k, load) in self.loads.iter().enumerate() {
            match load {
                Load::Pressure { patch, pressure } => {
                    if self.mesh.patch(patch).is_none() {
                        return Err(ProblemError::UnknownPatch(patch.clone()));
                    }
                    if !pressure.is_finite() {
                        return Err(ProblemError::NotFinite {
                            what: format!("the pressure on `{patch}`"),
                        });
                    }
                }
                Load::Point { at, force, width } => {
                    if !(force[0].is_finite()
                        && force[1].is_finite()
                        && at[0].is_finite()
                        && at[1].is_finite())
                    {
                        return Err(ProblemError::NotFinite {
                            what: format!("the point force of load {k}"),
                        });
                    }
                    if !(width.is_finite() && *width > 0.0) {
                        return Err(ProblemError::BadWidth {
                            load: k,
                            width: *width,
                        });
                    }
                    let distance = self
                        .mesh
                        .nearest_boundary_point(*at)
                        .map_or(f64::INFINITY, |b| b.3);
                    if distance > *width {
                        return Err(ProblemError::PointOffBoundary {
                            load: k,
                            at: *at,
                            distance,
                            width: *width,
                        });
                    }
                }
                Load::Traction { patch, traction } => {
                    if self.mesh.patch(patch).is_none() {
                        return Err(ProblemError::UnknownPatch(patch.clone()));
                    }
                    if let Traction::Constant(t) = traction
                        && !(t[0].is_finite() && t[1].is_finite())
                    {
                        return Err(ProblemError::NotFinite {
                            what: format!("the traction on `{patch}`"),
                        });
                    }
                }
                Load::Nodal { node, force } => {
                    self.check_node(*node)?;
                    if !(force[0].is_finite() && force[1].is_finite()) {
                        return Err(ProblemError::NotFinite {
                            what: format!("the force at node {node}"),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The held displacement dofs in the order of the conditions; a dof held by an earlier
    /// condition is not repeated.
    pub fn fixed_dofs(&self) -> Result<Vec<HeldDof>, ProblemError> {
        let mut held = vec![false; 2 * self.mesh.node_count()];
        let mut fixed = Vec::new();
        for d in &self.dirichlet {
            for n in self.target_nodes(&d.target)? {
                for &c in d.component.indices() {
                    let dof = 2 * n + c;
                    if !held[dof] {
                        held[dof] = true;
                        fixed.push(HeldDof {
                            dof,
                            value: d.value,
                            scaled: d.scaled,
                        });
                    }
                }
            }
        }
        Ok(fixed)
    }

    /// For a free floe: the dofs pinned to remove the rigid motions. Both components of the
    /// node nearest the centroid of the nodes, and the y component of the node farthest
    /// from it in x (a rotation about the first moves it in y). With self-equilibrated
    /// loads their reactions vanish (to round-off), so the pins do not load the floe.
    pub fn rigid_pins(&self) -> Vec<usize> {
        let nodes = self.mesh.nodes();
        let n = nodes.len() as f64;
        let c = nodes
            .iter()
            .fold([0.0, 0.0], |a, x| [a[0] + x[0] / n, a[1] + x[1] / n]);
        let d2 = |x: [f64; 2]| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2);
        let first = (0..nodes.len())
            .min_by(|&a, &b| d2(nodes[a]).total_cmp(&d2(nodes[b])))
            .unwrap_or(0);
        let second = (0..nodes.len())
            .max_by(|&a, &b| {
                let da = (nodes[a][0] - nodes[first][0]).abs();
                let db = (nodes[b][0] - nodes[first][0]).abs();
                da.total_cmp(&db)
            })
            .unwrap_or(0);
        vec![2 * first, 2 * first + 1, 2 * second + 1]
    }

    /// The dofs that condition `index` holds and no earlier condition took.
    pub fn dirichlet_dofs(&self, index: usize) -> Result<Vec<usize>, ProblemError> {
        let mut held = vec![false; 2 * self.mesh.node_count()];
        for d in &self.dirichlet[..index] {
            for n in self.target_nodes(&d.target)? {
                for &c in d.component.indices() {
                    held[2 * n + c] = true;
                }
            }
        }
        let d = &self.dirichlet[index];
        let mut dofs = Vec::new();
        for n in self.target_nodes(&d.target)? {
            for &c in d.component.indices() {
                if !held[2 * n + c] {
                    held[2 * n + c] = true;
                    dofs.push(2 * n + c);
                }
            }
        }
        Ok(dofs)
    }

    /// The fixed phase-field nodes and their values: the boundary (s = 1) under
    /// [`PhaseBoundary::Dirichlet`], then `phase_dirichlet`.
    pub fn fixed_phase(&self) -> Vec<(usize, f64)> {
        let mut fixed: Vec<(usize, f64)> = match self.model.phase_boundary {
            PhaseBoundary::Dirichlet => self
                .mesh
                .boundary_nodes()
                .into_iter()
                .map(|n| (n, 1.0))
                .collect(),
            PhaseBoundary::Natural => Vec::new(),
        };
        fixed.extend_from_slice(&self.phase_dirichlet);
        fixed
    }

    /// The consistent nodal forces (N per displacement dof) of the loads at factor 1.
    pub fn nodal_loads(&self) -> Result<Vec<f64>, ProblemError> {
        let mesh = &self.mesh;
        let mut f = vec![0.0; 2 * mesh.node_count()];
        for load in &self.loads {
            match load {
                Load::Traction { patch, traction } => {
                    let p = mesh
                        .patch(patch)
                        .ok_or_else(|| ProblemError::UnknownPatch(patch.clone()))?;
                    for edge in &p.edges {
                        let [a, b] = edge.map(|n| mesh.nodes()[n]);
                        let length = (a[0] - b[0]).hypot(a[1] - b[1]);
                        match traction {
                            Traction::Constant(t) => {
                                // Each node carries half the edge's force.
                                let half = 0.5 * length;
                                for n in *edge {
                                    f[2 * n] += half * t[0];
                                    f[2 * n + 1] += half * t[1];
                                }
                            }
                            Traction::Function(t) => {
                                // Two-point Gauss on the edge: exact for linear t·N.
                                let g = 0.5 / 3f64.sqrt();
                                for (xi, wa) in [(0.5 - g, 0.5 + g), (0.5 + g, 0.5 - g)] {
                                    let x = [a[0] + xi * (b[0] - a[0]), a[1] + xi * (b[1] - a[1])];
                                    let tx = t(x);
                                    let w = 0.5 * length;
                                    for (n, phi) in [(edge[0], wa), (edge[1], 1.0 - wa)] {
                                        f[2 * n] += w * phi * tx[0];
                                        f[2 * n + 1] += w * phi * tx[1];
                                    }
                                }
                            }
                        }
                    }
                }
                Load::Pressure { patch, pressure } => {
                    let p = mesh
                        .patch(patch)
                        .ok_or_else(|| ProblemError::UnknownPatch(patch.clone()))?;
                    let normals = mesh.outward_normals(&p.edges);
                    for (edge, normal) in p.edges.iter().zip(normals) {
                        let [a, b] = edge.map(|n| mesh.nodes()[n]);
                        let half = 0.5 * (a[0] - b[0]).hypot(a[1] - b[1]);
                        let n = normal.ok_or_else(|| ProblemError::UnknownPatch(patch.clone()))?;
                        for node in *edge {
                            f[2 * node] -= half * pressure * n[0];
                            f[2 * node + 1] -= half * pressure * n[1];
                        }
                    }
                }
                Load::Point { at, force, width } => {
                    spread_point_force(mesh, *at, *force, *width, &mut f);
                }
                Load::Nodal { node, force } => {
                    f[2 * node] += force[0];
                    f[2 * node + 1] += force[1];
                }
            }
        }
        Ok(f)
    }
}

/// A held displacement dof: its index (2·node + component), its value (m, at load factor 1
/// when `scaled`) and whether the load factor scales it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldDof {
    pub dof: usize,
    pub value: f64,
    pub scaled: bool,
}

/// Adds the consistent nodal loads of a point force spread along the boundary (see
/// [`Load::Point`]) to `f`: the kernel is integrated against each node's hat function with a
/// 4-point Gauss rule per edge and the result rescaled so that the nodal loads sum to the
/// force exactly.
fn spread_point_force(mesh: &Mesh, at: [f64; 2], force: [f64; 2], width: f64, f: &mut [f64]) {
    let Some((r, k0, t0, _)) = mesh.nearest_boundary_point(at) else {
        return;
    };
    let ring = &mesh.topology().boundary_loops[r];
    let nodes = mesh.nodes();
    let len = |k: usize| {
        let (p, q) = (
            nodes[ring[k % ring.len()]],
            nodes[ring[(k + 1) % ring.len()]],
        );
        (q[0] - p[0]).hypot(q[1] - p[1])
    };
    let perimeter: f64 = (0..ring.len()).map(len).sum();
    let half = 0.5 * width.min(perimeter);
    let kernel = |sigma: f64| {
        if sigma.abs() < half {
            (1.0 + (std::f64::consts::PI * sigma / half).cos()) / (2.0 * half)
        } else {
            0.0
        }
    };
    // Arc length of the start of edge k0 + j (j may be negative) relative to the point.
    let mut weights: Vec<(usize, f64)> = Vec::new();
    let gauss = [
        (0.069_431_844_202_973_7, 0.173_927_422_568_726_9),
        (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
        (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
        (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
    ];
    let n = ring.len();
    let mut visit = |k: usize, start: f64| {
        let l = len(k);
        for (xi, w) in gauss {
            let sigma = start + xi * l;
            let kv = kernel(sigma) * w * l;
            if kv != 0.0 {
                weights.push((ring[k % n], kv * (1.0 - xi)));
                weights.push((ring[(k + 1) % n], kv * xi));
            }
        }
    };
    // Forwards from the point's edge, then backwards, until the arc leaves the kernel.
    let mut start = -t0 * len(k0);
    let mut k = k0;
    let mut steps = 0;
    while start < half && steps < n {
        visit(k, start);
        start += len(k);
        k = (k + 1) % n;
        steps += 1;
    }
    let mut end = -t0 * len(k0);
    let mut k = (k0 + n - 1) % n;
    while end > -half && steps < n {
        let l = len(k);
        visit(k, end - l);
        end -= l;
        k = (k + n - 1) % n;
        steps += 1;
    }
    if weights.is_empty() {
        // An arc narrower than the quadrature sees no kernel: the force acts at the nearest
        // boundary point itself, shared by its edge's two nodes, which gives the same force
        // and moment.
        weights = vec![(ring[k0 % n], 1.0 - t0), (ring[(k0 + 1) % n], t0)];
    }
    let total: f64 = weights.iter().map(|w| w.1).sum();
    for (node, w) in weights {
        f[2 * node] += force[0] * w / total;
        f[2 * node + 1] += force[1] * w / total;
    }
}

/// The unknowns of a floe: displacement (m, interleaved u1, u2 per node) and phase field.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Displacements, m: u1 of node k at 2k, u2 at 2k + 1.
    pub u: Vec<f64>,
    /// The phase field per node (1 intact, 0 broken).
    pub s: Vec<f64>,
}

impl State {
    /// The intact floe at rest: u = 0, s = 1, on `nodes` nodes.
    pub fn intact(nodes: usize) -> State {
        State {
            u: vec![0.0; 2 * nodes],
            s: vec![1.0; nodes],
        }
    }

    /// min s, max s.
    pub fn phase_range(&self) -> (f64, f64) {
        self.s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// max over nodes of the displacement's vector norm, m.
    pub fn max_displacement(&self) -> f64 {
        self.u
            .chunks_exact(2)
            .map(|c| c[0].hypot(c[1]))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Diagonal;

    fn small() -> Problem {
        let mesh = Mesh::rectangle(4.0, 2.0, 4, 2, Diagonal::Right);
        Problem::new(mesh, Thickness::uniform(1.0), Material::default())
    }

    #[test]
    fn traction_loads_sum_to_the_patch_force() {
        let p = small().load(Load::traction("left", [-3.0, 1.0]));
        let f = p.nodal_loads().expect("loads");
        let fx: f64 = f.iter().step_by(2).sum();
        let fy: f64 = f.iter().skip(1).step_by(2).sum();
        assert!((fx + 6.0).abs() < 1e-12 && (fy - 2.0).abs() < 1e-12);
        // Interior nodes of the edge carry a full cell's force, corners half of it.
        assert!((f[2 * 5] + 3.0).abs() < 1e-12);
        assert!((f[0] + 1.5).abs() < 1e-12);
    }

    #[test]
    fn a_linear_traction_function_is_integrated_exactly() {
        // t = (x + 2y, 0) on the left edge (x = 0): ∫ t N_n ds by hand, edge by edge.
        let p = small().load(Load::Traction {
            patch: "left".into(),
            traction: Traction::Function(Arc::new(|x| [x[0] + 2.0 * x[1], 0.0])),
        });
        let f = p.nodal_loads().expect("loads");
        // Nodes (0,0), (0,1), (0,2): each edge of length 1 with t linear from 2y_a to 2y_b
        // gives its ends (2t_a + t_b)/6 and (t_a + 2t_b)/6.
        let (n0, n1, n2) = (0, 5, 10);
        assert!((f[2 * n0] - 2.0 / 6.0).abs() < 1e-14);
        assert!((f[2 * n1] - (4.0 / 6.0 + (2.0 * 2.0 + 4.0) / 6.0)).abs() < 1e-14);
        assert!((f[2 * n2] - (2.0 + 8.0) / 6.0).abs() < 1e-14);
    }

    #[test]
    fn pressure_pushes_into_the_floe_along_the_outward_normal() {
        // p = 2 N/m on the left edge (outward normal −x) pushes in +x: 2 N/m × 2 m.
        let p = small().load(Load::Pressure {
            patch: "left".into(),
            pressure: 2.0,
        });
        let f = p.nodal_loads().expect("loads");
        let fx: f64 = f.iter().step_by(2).sum();
        let fy: f64 = f.iter().skip(1).step_by(2).sum();
        assert!((fx - 4.0).abs() < 1e-12 && fy.abs() < 1e-12);
    }

    #[test]
    fn a_point_force_is_spread_symmetrically_and_sums_to_the_force() {
        // The bottom edge's midpoint (2, 0) of the 4 × 2 rectangle, width 2 m: the kernel
        // covers (1, 0)–(3, 0) and is symmetric about node (2, 0).
        let p = small().load(Load::Point {
            at: [2.0, -0.1],
            force: [0.0, 10.0],
            width: 2.0,
        });
        assert!(p.validate().is_ok());
        let f = p.nodal_loads().expect("loads");
        let fy: f64 = f.iter().skip(1).step_by(2).sum();
        assert!((fy - 10.0).abs() < 1e-12);
        // Nodes 1, 2, 3 of the bottom row carry it, 1 and 3 equally; node 2 the most.
        let fy_at = |n: usize| f[2 * n + 1];
        assert!((fy_at(1) - fy_at(3)).abs() < 1e-12);
        assert!(fy_at(2) > fy_at(1) && fy_at(1) > 0.0);
        assert_eq!(fy_at(0), 0.0);
        assert_eq!(fy_at(4), 0.0);
        // Its moment about the point vanishes: the load is centred there.
        let moment: f64 = (0..15)
            .map(|n| (p.mesh.nodes()[n][0] - 2.0) * f[2 * n + 1])
            .sum();
        assert!(moment.abs() < 1e-12);
    }

    #[test]
    fn a_point_force_narrower_than_the_cells_keeps_its_force_and_moment() {
        // Width 1e-9 m on 1 m edges: no quadrature point lies under the kernel. The force
        // acts at the nearest boundary point (2.3, 0) of the bottom edge, shared linearly by
        // nodes 2 and 3: the nodal loads sum to the force and their moment about the origin
        // is that of the force at (2.3, 0).
        for width in [1e-9, 1e-3] {
            let p = small().load(Load::Point {
                at: [2.3, -1e-10],
                force: [3.0, 10.0],
                width,
            });
            let f = p.nodal_loads().expect("loads");
            let fx: f64 = f.iter().step_by(2).sum();
            let fy: f64 = f.iter().skip(1).step_by(2).sum();
            assert!(
                (fx - 3.0).abs() < 1e-12 && (fy - 10.0).abs() < 1e-12,
                "{width}"
            );
            let moment: f64 = (0..15)
                .map(|n| {
                    let x = p.mesh.nodes()[n];
                    x[0] * f[2 * n + 1] - x[1] * f[2 * n]
                })
                .sum();
            assert!((moment - 2.3 * 10.0).abs() < 1e-9, "{width}: {moment}");
        }
    }

    #[test]
    fn earlier_conditions_keep_their_dofs() {
        let p = small()
            .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
            .dirichlet(Dirichlet::patch("bottom", Component::X, 1.0));
        let fixed = p.fixed_dofs().expect("dofs");
        // 3 right nodes × 2, then the 4 bottom nodes not on the right edge.
        assert_eq!(fixed.len(), 6 + 4);
        assert_eq!(p.dirichlet_dofs(1).expect("dofs"), vec![0, 2, 4, 6]);
        assert!(fixed.iter().any(|h| h.dof == 2 * 4 && h.value == 0.0));
    }

    #[test]
    fn bad_references_are_refused() {
        let p = small().load(Load::traction("north", [1.0, 0.0]));
        assert_eq!(
            p.validate(),
            Err(ProblemError::UnknownPatch("north".into()))
        );
        let p = small().dirichlet(Dirichlet::nodes(vec![99], Component::X, 0.0));
        assert_eq!(
            p.validate(),
            Err(ProblemError::NodeOutOfRange {
                node: 99,
                nodes: 15
            })
        );
        let mut p = small();
        p.thickness = Thickness::Nodal(vec![1.0; 3]);
        assert!(matches!(
            p.validate(),
            Err(ProblemError::ThicknessLength { .. })
        ));
        assert_eq!(
            small()
                .dirichlet(Dirichlet::patch("left", Component::X, 0.0))
                .support(Support::Free)
                .validate(),
            Err(ProblemError::FreeWithDirichlet(0))
        );
        let far = small().load(Load::Point {
            at: [2.0, 5.0],
            force: [1.0, 0.0],
            width: 1.0,
        });
        assert!(matches!(
            far.validate(),
            Err(ProblemError::PointOffBoundary { load: 0, .. })
        ));
    }
}
