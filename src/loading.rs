//! Boundary conditions of the paper's experiments (MODEL.md, Boundary conditions): which
//! displacement dofs and phase-field nodes are fixed, the nodal loads of a traction, and how
//! the reaction on the loaded edge is measured.

use crate::config::{Config, LoadingKind, PhaseBoundary, RightEdge};
use crate::mesh::{BoundaryTag, Mesh};

/// The boundary conditions of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryConditions {
    /// Fixed displacement dofs (2·node + component) and their values, m.
    pub fixed_dofs: Vec<(usize, f64)>,
    /// Fixed phase-field nodes and their values.
    pub fixed_nodes: Vec<(usize, f64)>,
    /// The loaded edge's prescribed dofs (displacement loading; empty under traction).
    pub loaded_dofs: Vec<usize>,
    /// Turns Σ(K u − f) over `loaded_dofs` into the force in the loaded direction.
    pub reaction_sign: f64,
}

/// The boundary conditions a configuration describes on `mesh`; displacement loading uses
/// D = `config.displacement()`.
pub fn boundary_conditions(config: &Config, mesh: &Mesh) -> BoundaryConditions {
    let mut fixed_dofs = Vec::new();
    let right = mesh.tagged_nodes(BoundaryTag::Right);
    match config.boundary.right {
        RightEdge::Clamped => {
            for &n in &right {
                fixed_dofs.push((2 * n, 0.0));
                fixed_dofs.push((2 * n + 1, 0.0));
            }
        }
        RightEdge::Roller => {
            for &n in &right {
                fixed_dofs.push((2 * n, 0.0));
            }
            if let Some(&lowest) = right
                .iter()
                .min_by(|&&a, &&b| mesh.nodes[a][1].total_cmp(&mesh.nodes[b][1]))
            {
                fixed_dofs.push((2 * lowest + 1, 0.0));
            }
        }
    }
    let d = config.displacement();
    let (component, value, reaction_sign) = match config.loading.kind {
        LoadingKind::Tension => (Some(0), -d, -1.0),
        LoadingKind::Compression => (Some(0), d, 1.0),
        LoadingKind::Shear => (Some(1), d, 1.0),
        LoadingKind::TractionRamp => (None, 0.0, -1.0),
    };
    let mut loaded_dofs = Vec::new();
    if let Some(c) = component {
        for n in mesh.tagged_nodes(BoundaryTag::Left) {
            let dof = 2 * n + c;
            // A node on both the left and the right edge (a one-cell-wide floe) stays clamped.
            if fixed_dofs.iter().all(|&(f, _)| f != dof) {
                fixed_dofs.push((dof, value));
                loaded_dofs.push(dof);
            }
        }
    }
    let fixed_nodes = match config.solver.phase_bc {
        PhaseBoundary::Dirichlet => mesh
            .boundary_nodes()
            .into_iter()
            .map(|n| (n, 1.0))
            .collect(),
        PhaseBoundary::Natural => Vec::new(),
    };
    BoundaryConditions {
        fixed_dofs,
        fixed_nodes,
        loaded_dofs,
        reaction_sign,
    }
}

/// Consistent nodal loads (N) of a uniform traction of `magnitude` N/m along the unit
/// vector `direction` on the edges tagged `tag`: each edge gives half its force to each node.
pub fn traction_loads(
    mesh: &Mesh,
    tag: BoundaryTag,
    magnitude: f64,
    direction: [f64; 2],
) -> Vec<f64> {
    let mut loads = vec![0.0; 2 * mesh.node_count()];
    for edge in mesh.boundary.iter().filter(|e| e.tag == tag) {
        let [p, q] = edge.nodes.map(|n| mesh.nodes[n]);
        let half = 0.5 * magnitude * (p[0] - q[0]).hypot(p[1] - q[1]);
        for n in edge.nodes {
            loads[2 * n] += half * direction[0];
            loads[2 * n + 1] += half * direction[1];
        }
    }
    loads
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Diagonal;

    #[test]
    fn traction_loads_sum_to_the_edge_force() {
        let mesh = Mesh::rectangle(10.0, 4.0, 5, 4, Diagonal::Right);
        let f = traction_loads(&mesh, BoundaryTag::Left, 3.0, [-1.0, 0.0]);
        let fx: f64 = f.iter().step_by(2).sum();
        assert!((fx + 12.0).abs() < 1e-12);
        // Interior nodes of the edge carry a full cell's force, corners half of it.
        assert!((f[2 * 6] + 3.0).abs() < 1e-12);
        assert!((f[0] + 1.5).abs() < 1e-12);
    }

    #[test]
    fn tension_and_shear_fix_one_left_component() {
        let mesh = Mesh::rectangle(10.0, 4.0, 5, 4, Diagonal::Right);
        let mut c = Config::default();
        c.loading.kind = LoadingKind::Tension;
        c.resolve();
        let bc = boundary_conditions(&c, &mesh);
        // 5 clamped right nodes × 2 + 5 left u1 values.
        assert_eq!(bc.fixed_dofs.len(), 15);
        assert!(bc.loaded_dofs.iter().all(|d| d % 2 == 0));
        assert!(bc.fixed_dofs.iter().any(|&(d, v)| d == 0 && v == -5e-3));
        let mut c = Config::default();
        c.loading.kind = LoadingKind::Shear;
        c.boundary.right = RightEdge::Roller;
        c.resolve();
        let bc = boundary_conditions(&c, &mesh);
        assert_eq!(bc.fixed_dofs.len(), 5 + 1 + 5);
        assert!(bc.loaded_dofs.iter().all(|d| d % 2 == 1));
        assert!(bc.fixed_dofs.iter().any(|&(d, v)| d == 1 && v == 5e-2));
    }
}
