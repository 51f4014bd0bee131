//! Triangle meshes: nodes, counter-clockwise triangles and tagged boundary edges.
//!
//! The solver sees only this general type; [`Mesh::rectangle`] builds the paper's structured
//! mesh, and other floe shapes can be meshed into the same type later.

use crate::config::Diagonal;

/// A side of the floe that boundary conditions refer to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoundaryTag {
    Left,
    Right,
    Bottom,
    Top,
}

/// One edge of the boundary: its two nodes and its tag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryEdge {
    pub nodes: [usize; 2],
    pub tag: BoundaryTag,
}

/// A P1 triangulation of a floe.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Node coordinates in m.
    pub nodes: Vec<[f64; 2]>,
    /// Node indices of each triangle, counter-clockwise.
    pub triangles: Vec<[usize; 3]>,
    /// The boundary, edge by edge.
    pub boundary: Vec<BoundaryEdge>,
}

impl Mesh {
    /// The structured mesh of the rectangle [0, width] × [0, height]: `nx` × `ny` squares, each
    /// split into two triangles by the same `diagonal`. Node (i, j) has index j·(nx+1) + i.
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
        let mut boundary = Vec::with_capacity(2 * (nx + ny));
        for i in 0..nx {
            boundary.push(BoundaryEdge {
                nodes: [id(i, 0), id(i + 1, 0)],
                tag: BoundaryTag::Bottom,
            });
            boundary.push(BoundaryEdge {
                nodes: [id(i + 1, ny), id(i, ny)],
                tag: BoundaryTag::Top,
            });
        }
        for j in 0..ny {
            boundary.push(BoundaryEdge {
                nodes: [id(nx, j), id(nx, j + 1)],
                tag: BoundaryTag::Right,
            });
            boundary.push(BoundaryEdge {
                nodes: [id(0, j + 1), id(0, j)],
                tag: BoundaryTag::Left,
            });
        }
        Mesh {
            nodes,
            triangles,
            boundary,
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nodes on edges with this tag, sorted, each once.
    pub fn tagged_nodes(&self, tag: BoundaryTag) -> Vec<usize> {
        let mut nodes: Vec<usize> = self
            .boundary
            .iter()
            .filter(|e| e.tag == tag)
            .flat_map(|e| e.nodes)
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// All boundary nodes, sorted, each once.
    pub fn boundary_nodes(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self.boundary.iter().flat_map(|e| e.nodes).collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Signed area of a triangle (positive when counter-clockwise), m².
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t].map(|n| self.nodes[n]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
    }

    /// The longest edge of any triangle's bounding square side: for the structured mesh the
    /// side of its squares (the larger of width/nx and height/ny), in m.
    pub fn cell_size(&self) -> f64 {
        let mut h: f64 = 0.0;
        for t in &self.triangles {
            for k in 0..3 {
                let p = self.nodes[t[k]];
                let q = self.nodes[t[(k + 1) % 3]];
                h = h.max((p[0] - q[0]).abs()).max((p[1] - q[1]).abs());
            }
        }
        h
    }

    /// Total length of the edges with this tag, m.
    pub fn tagged_length(&self, tag: BoundaryTag) -> f64 {
        self.boundary
            .iter()
            .filter(|e| e.tag == tag)
            .map(|e| {
                let [p, q] = e.nodes.map(|n| self.nodes[n]);
                (p[0] - q[0]).hypot(p[1] - q[1])
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_counts_areas_and_tags() {
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let m = Mesh::rectangle(30.0, 20.0, 3, 2, diagonal);
            assert_eq!(m.node_count(), 12);
            assert_eq!(m.triangles.len(), 12);
            let area: f64 = (0..m.triangles.len()).map(|t| m.triangle_area(t)).sum();
            // Every triangle is counter-clockwise and they tile the rectangle exactly.
            assert!((0..m.triangles.len()).all(|t| m.triangle_area(t) > 0.0));
            assert!((area - 600.0).abs() < 1e-9);
            assert_eq!(m.tagged_nodes(BoundaryTag::Left), vec![0, 4, 8]);
            assert_eq!(m.tagged_nodes(BoundaryTag::Right), vec![3, 7, 11]);
            assert_eq!(m.tagged_nodes(BoundaryTag::Bottom), vec![0, 1, 2, 3]);
            assert_eq!(m.boundary_nodes().len(), 10);
            assert!((m.tagged_length(BoundaryTag::Left) - 20.0).abs() < 1e-12);
            assert_eq!(m.cell_size(), 10.0);
        }
    }

    #[test]
    fn right_diagonal_runs_lower_left_to_upper_right() {
        let m = Mesh::rectangle(1.0, 1.0, 1, 1, Diagonal::Right);
        // Both triangles share the edge between node 0 (0,0) and node 3 (1,1).
        assert!(m.triangles.iter().all(|t| t.contains(&0) && t.contains(&3)));
        let m = Mesh::rectangle(1.0, 1.0, 1, 1, Diagonal::Left);
        assert!(m.triangles.iter().all(|t| t.contains(&1) && t.contains(&2)));
    }
}
