//! The paper's structured mesh of a rectangle (docs/model.md, Discretisation).

use super::{Mesh, Patch};
use serde::{Deserialize, Serialize};

/// Which diagonal splits every square of the structured mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Diagonal {
    /// From each square's lower-left to its upper-right corner (FEniCS "right", the paper's mesh).
    Right,
    /// From each square's upper-left to its lower-right corner: the mirror image of `Right`.
    Left,
}

impl Mesh {
    /// The structured mesh of the rectangle [0, width] × [0, height] (m): `nx` × `ny` squares,
    /// each split into two triangles by the same `diagonal`. Node (i, j) has index
    /// j·(nx+1) + i. Its patches are the sides `left`, `right`, `bottom` and `top`, each with
    /// its edges in the order the boundary runs counter-clockwise.
    ///
    /// # Panics
    /// When `nx` or `ny` is 0 or a side is not a positive finite length (the configuration
    /// refuses those first).
    pub fn rectangle(width: f64, height: f64, nx: usize, ny: usize, diagonal: Diagonal) -> Mesh {
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([width * i as f64 / nx as f64, height * j as f64 / ny as f64]);
            }
        }
        let mut triangles = Vec::with_capacity(2 * nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                match diagonal {
                    Diagonal::Right => {
                        triangles.push([a, b, c]);
                        triangles.push([a, c, d]);
                    }
                    Diagonal::Left => {
                        triangles.push([a, b, d]);
                        triangles.push([b, c, d]);
                    }
                }
            }
        }
        let patches = vec![
            Patch::new("left", (0..ny).map(|j| [id(0, j + 1), id(0, j)]).collect()),
            Patch::new(
                "right",
                (0..ny).map(|j| [id(nx, j), id(nx, j + 1)]).collect(),
            ),
            Patch::new(
                "bottom",
                (0..nx).map(|i| [id(i, 0), id(i + 1, 0)]).collect(),
            ),
            Patch::new("top", (0..nx).map(|i| [id(i + 1, ny), id(i, ny)]).collect()),
        ];
        match Mesh::new(nodes, triangles, patches) {
            Ok(mesh) => mesh,
            Err(e) => panic!("the structured {nx} × {ny} mesh of {width} × {height} m: {e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_counts_areas_and_patches() {
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let m = Mesh::rectangle(30.0, 20.0, 3, 2, diagonal);
            assert_eq!(m.node_count(), 12);
            assert_eq!(m.triangles().len(), 12);
            assert_eq!(m.reoriented(), 0);
            let area: f64 = (0..m.triangles().len()).map(|t| m.triangle_area(t)).sum();
            // Every triangle is counter-clockwise and they tile the rectangle exactly.
            assert!((0..m.triangles().len()).all(|t| m.triangle_area(t) > 0.0));
            assert!((area - 600.0).abs() < 1e-9);
            assert_eq!(m.patch_nodes("left"), Some(vec![0, 4, 8]));
            assert_eq!(m.patch_nodes("right"), Some(vec![3, 7, 11]));
            assert_eq!(m.patch_nodes("bottom"), Some(vec![0, 1, 2, 3]));
            assert_eq!(m.patch_nodes("middle"), None);
            assert_eq!(m.boundary_nodes().len(), 10);
            assert!((m.patch_length("left") - 20.0).abs() < 1e-12);
            assert_eq!(m.cell_size(), 10.0);
            assert_eq!(m.topology().boundary_loops.len(), 1);
            assert_eq!(m.topology().boundary_loops[0].len(), 10);
        }
    }

    #[test]
    fn right_diagonal_runs_lower_left_to_upper_right() {
        let m = Mesh::rectangle(1.0, 1.0, 1, 1, Diagonal::Right);
        // Both triangles share the edge between node 0 (0,0) and node 3 (1,1).
        assert!(
            m.triangles()
                .iter()
                .all(|t| t.contains(&0) && t.contains(&3))
        );
        let m = Mesh::rectangle(1.0, 1.0, 1, 1, Diagonal::Left);
        assert!(
            m.triangles()
                .iter()
                .all(|t| t.contains(&1) && t.contains(&2))
        );
    }
}
