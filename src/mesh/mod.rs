//! Triangle meshes of a floe: node coordinates (m), counter-clockwise triangles, named boundary
//! patches and the topology that fragments and boundary conditions need.
//!
//! [`Mesh::new`] is the one door: every mesh, built here ([`Mesh::rectangle`], the paper's
//! structured mesh; [`Mesh::from_polygon`], a graded mesh of any floe outline), read from a
//! Gmsh file ([`crate::io::input::read_msh`]) or brought by a caller, is validated there. It refuses
//! indices out of range, repeated nodes in a triangle, zero-area and duplicate triangles, edges
//! shared by more than two triangles and patches that name interior edges; it **fixes**
//! clockwise triangles (swapping their last two nodes) and reports how many it fixed
//! ([`Mesh::reoriented`]), since an imported mesh's orientation is a convention, not an error.

pub mod gmsh;
mod polygon;
mod structured;

pub use polygon::{MeshOptions, MeshReport, PolygonMeshError, RefinementZone};
pub use structured::Diagonal;

use std::collections::HashMap;

/// Why a mesh was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("the mesh has no triangles")]
    Empty,
    #[error("node {node} has a non-finite coordinate {coordinate:?}")]
    NonFiniteNode { node: usize, coordinate: [f64; 2] },
    #[error("triangle {triangle} refers to node {node}, but the mesh has {nodes} nodes")]
    IndexOutOfRange {
        triangle: usize,
        node: usize,
        nodes: usize,
    },
    #[error("triangle {triangle} uses node {node} twice")]
    RepeatedNode { triangle: usize, node: usize },
    #[error("triangle {triangle} {nodes:?} has zero area (its nodes are collinear)")]
    Degenerate { triangle: usize, nodes: [usize; 3] },
    #[error("triangles {first} and {second} have the same nodes {nodes:?}")]
    Duplicate {
        first: usize,
        second: usize,
        nodes: [usize; 3],
    },
    #[error("node {0} belongs to no triangle")]
    UnusedNode(usize),
    #[error("the edge {edge:?} belongs to more than two triangles")]
    NonManifold { edge: [usize; 2] },
    #[error("patch `{patch}`: edge {edge:?} is not on the boundary of the mesh")]
    NotBoundary { patch: String, edge: [usize; 2] },
    #[error("two patches are named `{0}`")]
    DuplicatePatch(String),
    #[error("a patch has an empty name")]
    UnnamedPatch,
}

/// A named part of the boundary: a set of boundary edges, each given by its two nodes. The
/// order of the edges is kept (loads are summed over them in this order).
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub name: String,
    pub edges: Vec<[usize; 2]>,
}

impl Patch {
    /// A patch named `name` made of `edges`.
    pub fn new(name: impl Into<String>, edges: Vec<[usize; 2]>) -> Patch {
        Patch {
            name: name.into(),
            edges,
        }
    }
}

/// Edges, neighbours and boundary loops, computed once by [`Mesh::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Every edge once, its nodes in increasing order.
    pub edges: Vec<[usize; 2]>,
    /// Per triangle, the edge opposite each of its nodes (edge k joins nodes k+1 and k+2).
    pub triangle_edges: Vec<[usize; 3]>,
    /// Per triangle, the triangle across each of its edges (`None` on the boundary).
    pub neighbours: Vec<[Option<usize>; 3]>,
    /// The boundary's closed node loops, each in the order the boundary runs with the floe on
    /// its left (counter-clockwise for the outer loop, clockwise for holes).
    pub boundary_loops: Vec<Vec<usize>>,
}

/// A mesh's quality figures, as `summary.json` reports them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeshQuality {
    /// The shortest longest-edge of any triangle, m.
    pub smallest_cell: f64,
    /// The longest edge of any triangle, m.
    pub largest_cell: f64,
    /// The smallest angle of any triangle, degrees.
    pub smallest_angle: f64,
}

/// A validated P1 triangulation of a floe.
#[derive(Debug, Clone)]
pub struct Mesh {
    nodes: Vec<[f64; 2]>,
    triangles: Vec<[usize; 3]>,
    patches: Vec<Patch>,
    topology: Topology,
    reoriented: usize,
}

/// Twice the signed area of the triangle (a, b, c): positive when counter-clockwise.
fn twice_signed_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

fn sorted_edge(a: usize, b: usize) -> [usize; 2] {
    if a < b { [a, b] } else { [b, a] }
}

impl Mesh {
    /// Validates a triangulation: `nodes` in m, `triangles` as node indices in either
    /// orientation (clockwise ones are turned counter-clockwise), and named boundary `patches`.
    /// A triangle counts as degenerate when its area is below 1e-12 of the squared length of
    /// its longest edge (collinear nodes to round-off).
    pub fn new(
        nodes: Vec<[f64; 2]>,
        mut triangles: Vec<[usize; 3]>,
        patches: Vec<Patch>,
    ) -> Result<Mesh, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some((node, &coordinate)) = nodes
            .iter()
            .enumerate()
            .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(MeshError::NonFiniteNode { node, coordinate });
        }
        let mut reoriented = 0;
        for (t, tri) in triangles.iter_mut().enumerate() {
            for &node in tri.iter() {
                if node >= nodes.len() {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        node,
                        nodes: nodes.len(),
                    });
                }
            }
            for k in 0..3 {
                if tri[k] == tri[(k + 1) % 3] {
                    return Err(MeshError::RepeatedNode {
                        triangle: t,
                        node: tri[k],
                    });
                }
            }
            let [a, b, c] = tri.map(|n| nodes[n]);
            let area2 = twice_signed_area(a, b, c);
            let longest = [(a, b), (b, c), (c, a)]
                .iter()
                .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
                .fold(0.0, f64::max);
            if area2.abs() <= 2e-12 * longest {
                return Err(MeshError::Degenerate {
                    triangle: t,
                    nodes: *tri,
                });
            }
            if area2 < 0.0 {
                tri.swap(1, 2);
                reoriented += 1;
            }
        }
        let mut seen: HashMap<[usize; 3], usize> = HashMap::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let mut key = *tri;
            key.sort_unstable();
            if let Some(&first) = seen.get(&key) {
                return Err(MeshError::Duplicate {
                    first,
                    second: t,
                    nodes: *tri,
                });
            }
            seen.insert(key, t);
        }
        drop(seen);
        let mut used = vec![false; nodes.len()];
        for tri in &triangles {
            for &n in tri {
                used[n] = true;
            }
        }
        if let Some(node) = used.iter().position(|u| !u) {
            return Err(MeshError::UnusedNode(node));
        }
        let topology = Topology::of(&triangles)?;
        let mut names = std::collections::HashSet::new();
        let boundary: std::collections::HashSet<[usize; 2]> = topology
            .neighbours
            .iter()
            .zip(&topology.triangle_edges)
            .flat_map(|(nb, te)| (0..3).filter(|&k| nb[k].is_none()).map(|k| te[k]))
            .map(|e| topology.edges[e])
            .collect();
        for patch in &patches {
            if patch.name.is_empty() {
                return Err(MeshError::UnnamedPatch);
            }
            if !names.insert(patch.name.as_str()) {
                return Err(MeshError::DuplicatePatch(patch.name.clone()));
            }
            for &edge in &patch.edges {
                if !boundary.contains(&sorted_edge(edge[0], edge[1])) {
                    return Err(MeshError::NotBoundary {
                        patch: patch.name.clone(),
                        edge,
                    });
                }
            }
        }
        Ok(Mesh {
            nodes,
            triangles,
            patches,
            topology,
            reoriented,
        })
    }

    /// Adds a named patch of boundary edges (refused like the patches of [`Mesh::new`]).
    pub fn add_patch(&mut self, patch: Patch) -> Result<(), MeshError> {
        if patch.name.is_empty() {
            return Err(MeshError::UnnamedPatch);
        }
        if self.patch(&patch.name).is_some() {
            return Err(MeshError::DuplicatePatch(patch.name));
        }
        let boundary: std::collections::HashSet<[usize; 2]> = self
            .topology
            .boundary_loops
            .iter()
            .flat_map(|ring| {
                (0..ring.len()).map(|k| sorted_edge(ring[k], ring[(k + 1) % ring.len()]))
            })
            .collect();
        if let Some(&edge) = patch
            .edges
            .iter()
            .find(|e| !boundary.contains(&sorted_edge(e[0], e[1])))
        {
            return Err(MeshError::NotBoundary {
                patch: patch.name,
                edge,
            });
        }
        self.patches.push(patch);
        Ok(())
    }

    /// Whether the point `x` lies inside the floe (by the crossing number of its boundary
    /// loops, so holes are outside).
    pub fn contains(&self, x: [f64; 2]) -> bool {
        let mut inside = false;
        for ring in &self.topology.boundary_loops {
            for k in 0..ring.len() {
                let (p, q) = (self.nodes[ring[k]], self.nodes[ring[(k + 1) % ring.len()]]);
                if (p[1] > x[1]) != (q[1] > x[1]) {
                    let t = (x[1] - p[1]) / (q[1] - p[1]);
                    if x[0] < p[0] + t * (q[0] - p[0]) {
                        inside = !inside;
                    }
                }
            }
        }
        inside
    }

    /// The quality figures of the mesh: the shortest and longest triangle edges (m) and the
    /// smallest angle (degrees).
    pub fn quality(&self) -> MeshQuality {
        let mut q = MeshQuality {
            smallest_cell: f64::INFINITY,
            largest_cell: 0.0,
            smallest_angle: 180.0,
        };
        for t in &self.triangles {
            let p = t.map(|n| self.nodes[n]);
            let len = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
            let e = [len(p[1], p[2]), len(p[2], p[0]), len(p[0], p[1])];
            let longest = e[0].max(e[1]).max(e[2]);
            q.smallest_cell = q.smallest_cell.min(longest);
            q.largest_cell = q.largest_cell.max(longest);
            for k in 0..3 {
                let (a, b, c) = (e[k], e[(k + 1) % 3], e[(k + 2) % 3]);
                let cos = ((b * b + c * c - a * a) / (2.0 * b * c)).clamp(-1.0, 1.0);
                q.smallest_angle = q.smallest_angle.min(cos.acos().to_degrees());
            }
        }
        q
    }

    /// Node coordinates, m.
    pub fn nodes(&self) -> &[[f64; 2]] {
        &self.nodes
    }

    /// Node indices of each triangle, counter-clockwise.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// The named boundary patches.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// The patch called `name`.
    pub fn patch(&self, name: &str) -> Option<&Patch> {
        self.patches.iter().find(|p| p.name == name)
    }

    /// Edges, neighbours and boundary loops.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// How many triangles [`Mesh::new`] turned from clockwise to counter-clockwise.
    pub fn reoriented(&self) -> usize {
        self.reoriented
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nodes of the patch called `name`, sorted, each once; `None` when there is no such
    /// patch.
    pub fn patch_nodes(&self, name: &str) -> Option<Vec<usize>> {
        let patch = self.patch(name)?;
        let mut nodes: Vec<usize> = patch.edges.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        Some(nodes)
    }

    /// All boundary nodes, sorted, each once.
    pub fn boundary_nodes(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = self
            .topology
            .boundary_loops
            .iter()
            .flatten()
            .copied()
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Signed area of a triangle (positive: every triangle is counter-clockwise), m².
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t].map(|n| self.nodes[n]);
        0.5 * twice_signed_area(a, b, c)
    }

    /// The largest side of any triangle's bounding box: for the structured mesh the side of
    /// its squares (the larger of width/nx and height/ny), in m.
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

    /// The outward unit normals of the boundary edges `edges` (each between two nodes, in
    /// either order), in one pass over the boundary; `None` for a pair that is no boundary
    /// edge.
    pub fn outward_normals(&self, edges: &[[usize; 2]]) -> Vec<Option<[f64; 2]>> {
        // The loops run with the floe on their left: each directed edge, keyed by its nodes.
        let mut directed: HashMap<[usize; 2], (usize, usize)> = HashMap::new();
        for ring in &self.topology.boundary_loops {
            for k in 0..ring.len() {
                let (u, v) = (ring[k], ring[(k + 1) % ring.len()]);
                directed.insert(sorted_edge(u, v), (u, v));
            }
        }
        edges
            .iter()
            .map(|e| {
                let &(u, v) = directed.get(&sorted_edge(e[0], e[1]))?;
                let (p, q) = (self.nodes[u], self.nodes[v]);
                // The outside is on the right of the direction of travel.
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                let length = dx.hypot(dy);
                Some([dy / length, -dx / length])
            })
            .collect()
    }

    /// The point of the boundary nearest to `x`: (its boundary loop, the index k of the
    /// loop's edge from node k to node k + 1, the position along that edge in [0, 1], the
    /// distance in m).
    pub fn nearest_boundary_point(&self, x: [f64; 2]) -> Option<(usize, usize, f64, f64)> {
        let mut best: Option<(usize, usize, f64, f64)> = None;
        for (r, ring) in self.topology.boundary_loops.iter().enumerate() {
            for k in 0..ring.len() {
                let p = self.nodes[ring[k]];
                let q = self.nodes[ring[(k + 1) % ring.len()]];
                let d = [q[0] - p[0], q[1] - p[1]];
                let len2 = d[0] * d[0] + d[1] * d[1];
                let t = (((x[0] - p[0]) * d[0] + (x[1] - p[1]) * d[1]) / len2).clamp(0.0, 1.0);
                let dist = (x[0] - p[0] - t * d[0]).hypot(x[1] - p[1] - t * d[1]);
                if best.is_none_or(|b| dist < b.3) {
                    best = Some((r, k, t, dist));
                }
            }
        }
        best
    }

    /// Total length of the patch called `name`, m (0 for no such patch).
    pub fn patch_length(&self, name: &str) -> f64 {
        self.patch(name).map_or(0.0, |p| {
            p.edges
                .iter()
                .map(|e| {
                    let [p, q] = e.map(|n| self.nodes[n]);
                    (p[0] - q[0]).hypot(p[1] - q[1])
                })
                .sum()
        })
    }
}

impl Topology {
    /// The topology of counter-clockwise triangles; refuses an edge shared by three or more.
    fn of(triangles: &[[usize; 3]]) -> Result<Topology, MeshError> {
        let mut index: HashMap<[usize; 2], usize> = HashMap::with_capacity(3 * triangles.len());
        let mut edges = Vec::new();
        // Per edge: the triangles on either side.
        let mut sides: Vec<[Option<usize>; 2]> = Vec::new();
        let mut triangle_edges = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let mut te = [0; 3];
            for k in 0..3 {
                let key = sorted_edge(tri[(k + 1) % 3], tri[(k + 2) % 3]);
                let e = *index.entry(key).or_insert_with(|| {
                    edges.push(key);
                    sides.push([None, None]);
                    edges.len() - 1
                });
                match sides[e] {
                    [None, _] => sides[e][0] = Some(t),
                    [Some(_), None] => sides[e][1] = Some(t),
                    _ => return Err(MeshError::NonManifold { edge: key }),
                }
                te[k] = e;
            }
            triangle_edges.push(te);
        }
        let neighbours = triangle_edges
            .iter()
            .enumerate()
            .map(|(t, te)| {
                te.map(|e| match sides[e] {
                    [Some(a), Some(b)] => Some(if a == t { b } else { a }),
                    _ => None,
                })
            })
            .collect();
        // Boundary edges, directed as in their triangle (the floe on the left).
        let mut next: HashMap<usize, Vec<usize>> = HashMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                if sides[triangle_edges[t][k]][1].is_none() {
                    let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                    next.entry(a).or_default().push(b);
                }
            }
        }
        let mut starts: Vec<usize> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut boundary_loops = Vec::new();
        for start in starts {
            while next.get(&start).is_some_and(|v| !v.is_empty()) {
                let mut ring = vec![start];
                let mut at = start;
                while let Some(b) = next.get_mut(&at).and_then(Vec::pop) {
                    if b == start {
                        break;
                    }
                    ring.push(b);
                    at = b;
                }
                boundary_loops.push(ring);
            }
        }
        Ok(Topology {
            edges,
            triangle_edges,
            neighbours,
            boundary_loops,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
        (
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn clockwise_triangles_are_turned_and_counted() {
        let (nodes, _) = square();
        let mesh = Mesh::new(nodes, vec![[0, 2, 1], [0, 2, 3]], vec![]).expect("valid");
        assert_eq!(mesh.reoriented(), 1);
        assert!((0..2).all(|t| mesh.triangle_area(t) > 0.0));
        assert!((mesh.triangle_area(0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn bad_meshes_are_refused_naming_the_item() {
        let (nodes, tris) = square();
        let refuse = |nodes: Vec<[f64; 2]>, tris: Vec<[usize; 3]>, patches: Vec<Patch>| {
            Mesh::new(nodes, tris, patches).expect_err("refused")
        };
        assert_eq!(
            refuse(nodes.clone(), vec![[0, 1, 7]], vec![]),
            MeshError::IndexOutOfRange {
                triangle: 0,
                node: 7,
                nodes: 4
            }
        );
        let mut line = nodes.clone();
        line.push([0.5, 0.0]);
        assert_eq!(
            refuse(line.clone(), tris.clone(), vec![]),
            MeshError::UnusedNode(4)
        );
        assert_eq!(
            refuse(line, vec![[0, 4, 1], [0, 1, 2]], vec![]),
            MeshError::Degenerate {
                triangle: 0,
                nodes: [0, 4, 1]
            }
        );
        assert_eq!(
            refuse(nodes.clone(), vec![[0, 1, 2], [1, 2, 0]], vec![]),
            MeshError::Duplicate {
                first: 0,
                second: 1,
                nodes: [1, 2, 0]
            }
        );
        assert_eq!(
            refuse(nodes.clone(), vec![[0, 0, 2]], vec![]),
            MeshError::RepeatedNode {
                triangle: 0,
                node: 0
            }
        );
        assert!(matches!(
            refuse(
                nodes.clone(),
                tris.clone(),
                vec![Patch::new("diagonal", vec![[0, 2]])]
            ),
            MeshError::NotBoundary { .. }
        ));
        let mut nan = nodes.clone();
        nan[2][1] = f64::NAN;
        assert!(matches!(
            refuse(nan, tris.clone(), vec![]),
            MeshError::NonFiniteNode { node: 2, .. }
        ));
        assert_eq!(refuse(nodes, vec![], vec![]), MeshError::Empty);
    }

    #[test]
    fn topology_of_a_square_with_a_hole() {
        // A 3 × 3 grid of unit squares with the middle one removed: one outer loop of 12
        // boundary edges, one hole of 4.
        let id = |i: usize, j: usize| 4 * j + i;
        let nodes: Vec<[f64; 2]> = (0..16).map(|k| [(k % 4) as f64, (k / 4) as f64]).collect();
        let mut tris = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                if (i, j) != (1, 1) {
                    tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                    tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
        }
        let mesh = Mesh::new(nodes, tris, vec![]).expect("valid");
        let topo = mesh.topology();
        let mut sizes: Vec<usize> = topo.boundary_loops.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, vec![4, 12]);
        // Euler: V − E + F = 1 − holes for a planar mesh with one hole.
        assert_eq!(16 - topo.edges.len() as i64 + 16, 0);
        // Neighbours are symmetric.
        for (t, nb) in topo.neighbours.iter().enumerate() {
            for n in nb.iter().flatten() {
                assert!(topo.neighbours[*n].contains(&Some(t)));
            }
        }
        // The outer loop runs counter-clockwise (positive shoelace area), the hole clockwise.
        for ring in &topo.boundary_loops {
            let area: f64 = (0..ring.len())
                .map(|k| {
                    let (p, q) = (
                        mesh.nodes()[ring[k]],
                        mesh.nodes()[ring[(k + 1) % ring.len()]],
                    );
                    p[0] * q[1] - q[0] * p[1]
                })
                .sum::<f64>()
                / 2.0;
            assert_eq!(area, if ring.len() == 12 { 9.0 } else { -1.0 });
        }
    }
}
