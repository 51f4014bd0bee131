//! The [`Mesh`] of the ice faces of the triangulation: its nodes and triangles, one patch per
//! polygon edge, and the statistics of [`MeshReport`].

use super::{Cdt, MeshReport, PolygonMeshError, length, xy};
use crate::geometry::{Point, Polygon, Ring, distance_to_segment};
use crate::mesh::{Mesh, Patch};
use spade::Triangulation;
use spade::handles::FixedVertexHandle;

/// The mesh of the ice faces of `cdt`, with one patch per polygon edge, and its statistics.
pub(super) fn mesh_of(
    cdt: &Cdt,
    ice: &[bool],
    polygon: &Polygon,
) -> Result<(Mesh, MeshReport), PolygonMeshError> {
    // Nodes in spade's order (the split boundary rings first, then the inserted points),
    // less those on no ice triangle (spade may split a convex hull edge outside the outline).
    let mut used = vec![false; cdt.num_vertices()];
    for face in cdt.inner_faces().filter(|f| ice[f.fix().index()]) {
        for v in face.vertices() {
            used[v.fix().index()] = true;
        }
    }
    let mut number: Vec<Option<usize>> = vec![None; cdt.num_vertices()];
    let mut nodes = Vec::new();
    for v in cdt.vertices() {
        if used[v.fix().index()] {
            number[v.fix().index()] = Some(nodes.len());
            nodes.push(xy(v.position()));
        }
    }
    let node = |v: FixedVertexHandle| number[v.index()].expect("a vertex of an ice triangle");
    let mut triangles = Vec::new();
    let mut boundary: Vec<[usize; 2]> = Vec::new();
    for face in cdt.inner_faces().filter(|f| ice[f.fix().index()]) {
        triangles.push(face.vertices().map(|v| node(v.fix())));
        for edge in face.adjacent_edges() {
            let across = edge.rev().face();
            if across.as_inner().is_none_or(|f| !ice[f.fix().index()]) {
                boundary.push(edge.vertices().map(|v| node(v.fix())));
            }
        }
    }
    let patches = patches_of(&nodes, &boundary, polygon);
    let report = statistics(&nodes, &triangles);
    let mesh = Mesh::new(nodes, triangles, patches)?;
    Ok((mesh, report))
}

/// One patch per polygon edge, named and ordered as [`Mesh::from_polygon`] documents: each
/// boundary edge goes to the polygon edge nearest its midpoint (on which both its nodes lie).
fn patches_of(nodes: &[Point], boundary: &[[usize; 2]], polygon: &Polygon) -> Vec<Patch> {
    let mut edges: Vec<(Ring, usize, Point, Point)> = Vec::new();
    for (ring, pts) in polygon.rings() {
        for j in 0..pts.len() {
            edges.push((ring, j, pts[j], pts[(j + 1) % pts.len()]));
        }
    }
    // Each mesh edge with its ring, the caller's edge number and its position along the edge.
    let mut placed: Vec<(Ring, usize, f64, [usize; 2])> = Vec::with_capacity(boundary.len());
    for &[a, b] in boundary {
        let m = [
            0.5 * (nodes[a][0] + nodes[b][0]),
            0.5 * (nodes[a][1] + nodes[b][1]),
        ];
        let (ring, j, p, q) = edges
            .iter()
            .min_by(|x, y| {
                distance_to_segment(m, x.2, x.3).total_cmp(&distance_to_segment(m, y.2, y.3))
            })
            .copied()
            .expect("a polygon has edges");
        let t = (m[0] - p[0]) * (q[0] - p[0]) + (m[1] - p[1]) * (q[1] - p[1]);
        placed.push((ring, polygon.user_edge(ring, j), t, [a, b]));
    }
    placed.sort_by(|x, y| (x.0, x.1).cmp(&(y.0, y.1)).then(x.2.total_cmp(&y.2)));
    let mut patches: Vec<Patch> = Vec::new();
    for (k, &(ring, edge, _, e)) in placed.iter().enumerate() {
        if k == 0 || (placed[k - 1].0, placed[k - 1].1) != (ring, edge) {
            let name = match ring {
                Ring::Outline => format!("edge-{edge}"),
                Ring::Hole(h) => format!("hole-{h}-edge-{edge}"),
            };
            patches.push(Patch::new(name, Vec::new()));
        }
        patches.last_mut().expect("just pushed").edges.push(e);
    }
    patches
}

/// Cell sizes and the smallest angle of a triangulation.
fn statistics(nodes: &[Point], triangles: &[[usize; 3]]) -> MeshReport {
    let mut smallest_cell = f64::INFINITY;
    let mut largest_cell: f64 = 0.0;
    let mut smallest_angle = f64::INFINITY;
    for tri in triangles {
        let p = tri.map(|n| nodes[n]);
        let sides = [0, 1, 2].map(|k| length(p[(k + 1) % 3], p[(k + 2) % 3]));
        let longest = sides.iter().copied().fold(0.0, f64::max);
        smallest_cell = smallest_cell.min(longest);
        largest_cell = largest_cell.max(longest);
        for k in 0..3 {
            // The angle at corner k, opposite side k, by the law of cosines.
            let (a, b, c) = (sides[k], sides[(k + 1) % 3], sides[(k + 2) % 3]);
            let cos = ((b * b + c * c - a * a) / (2.0 * b * c)).clamp(-1.0, 1.0);
            smallest_angle = smallest_angle.min(cos.acos().to_degrees());
        }
    }
    MeshReport {
        nodes: nodes.len(),
        triangles: triangles.len(),
        smallest_cell,
        largest_cell,
        smallest_angle_deg: smallest_angle,
        passes: 0,
    }
}
