//! A floe problem as data: the mesh, the thickness, the material, the model's options, the
//! Dirichlet conditions and the loads (MODEL.md). Nothing here knows the configuration file:
//! the paper's experiments build a [`Problem`] in `experiment`, and any program can build one
//! in code.
//!
//! ```
//! use floecrack::mesh::{Diagonal, Mesh};
//! use floecrack::problem::{Component, Dirichlet, Load, Problem};
//! use floecrack::material::Material;
//! use floecrack::thickness::Thickness;
//!
//! let mesh = Mesh::rectangle(100.0, 50.0, 10, 5, Diagonal::Right);
//! let problem = Problem::new(mesh, Thickness::uniform(1.0), Material::default())
//!     .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
//!     .load(Load::traction("left", [-1.0, 0.0]));
//! assert!(problem.validate().is_ok());
//! ```

use crate::material::Material;
use crate::mesh::Mesh;
use crate::thickness::Thickness;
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

/// A prescribed displacement: `component` of every node of `target` is held at `value`, m.
/// A dof already held by an earlier condition keeps the earlier value.
#[derive(Debug, Clone, PartialEq)]
pub struct Dirichlet {
    /// Where the condition holds.
    pub target: Target,
    /// Which components it holds.
    pub component: Component,
    /// The prescribed displacement, m.
    pub value: f64,
}

impl Dirichlet {
    /// `component` held at `value` (m) on the patch called `name`.
    pub fn patch(name: &str, component: Component, value: f64) -> Dirichlet {
        Dirichlet {
            target: Target::Patch(name.to_string()),
            component,
            value,
        }
    }

    /// `component` held at `value` (m) at `nodes`.
    pub fn nodes(nodes: Vec<usize>, component: Component, value: f64) -> Dirichlet {
        Dirichlet {
            target: Target::Nodes(nodes),
            component,
            value,
        }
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Support {
    /// By its Dirichlet conditions, which must remove the rigid motions.
    #[default]
    Held,
    /// By nothing (a floe in the pack). Not solvable yet: inertia relief comes with the
    /// any-floe work; [`Problem::validate`] refuses it until then.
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
    #[error("{what} is not finite")]
    NotFinite { what: String },
    #[error("free-floating floes (Support::Free) are not supported yet")]
    FreeNotSupported,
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
        if self.support == Support::Free {
            return Err(ProblemError::FreeNotSupported);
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
        for load in &self.loads {
            match load {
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

    /// The fixed displacement dofs (2·node + component) and their values, in the order of the
    /// conditions; a dof held by an earlier condition is not repeated.
    pub fn fixed_dofs(&self) -> Result<Vec<(usize, f64)>, ProblemError> {
        let mut held = vec![false; 2 * self.mesh.node_count()];
        let mut fixed = Vec::new();
        for d in &self.dirichlet {
            for n in self.target_nodes(&d.target)? {
                for &c in d.component.indices() {
                    let dof = 2 * n + c;
                    if !held[dof] {
                        held[dof] = true;
                        fixed.push((dof, d.value));
                    }
                }
            }
        }
        Ok(fixed)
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
                Load::Nodal { node, force } => {
                    f[2 * node] += force[0];
                    f[2 * node + 1] += force[1];
                }
            }
        }
        Ok(f)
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
    fn earlier_conditions_keep_their_dofs() {
        let p = small()
            .dirichlet(Dirichlet::patch("right", Component::Both, 0.0))
            .dirichlet(Dirichlet::patch("bottom", Component::X, 1.0));
        let fixed = p.fixed_dofs().expect("dofs");
        // 3 right nodes × 2, then the 4 bottom nodes not on the right edge.
        assert_eq!(fixed.len(), 6 + 4);
        assert_eq!(p.dirichlet_dofs(1).expect("dofs"), vec![0, 2, 4, 6]);
        assert!(fixed.contains(&(2 * 4, 0.0)));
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
            small().support(Support::Free).validate(),
            Err(ProblemError::FreeNotSupported)
        );
    }
}
