//! The points that split the triangles too large for the size field: which triangles
//! ([`Oversized`]), and where each gets its point.

use super::{Cdt, MeshOptions, length, xy};
use crate::geometry::{Point, Polygon};
use spade::handles::FixedVertexHandle;
use spade::{Point2, PositionInTriangulation, Triangulation};

/// A triangle too large for the size field.
pub(super) struct Oversized {
    pub(super) corners: [Point; 3],
    pub(super) circumcentre: Point,
    /// Where to split it when the circumcentre will not do: the midpoint of its longest edge
    /// when that edge is not on the boundary, else its centroid.
    pub(super) fallback: Point,
    /// The target size h for this triangle, m.
    pub(super) size: f64,
    /// How much too large: longest edge / h.
    pub(super) excess: f64,
    /// A vertex of the triangle, to start locating points from.
    pub(super) hint: FixedVertexHandle,
}

/// The ice triangles whose longest edge exceeds h, the most oversized first.
pub(super) fn oversized_triangles(
    cdt: &Cdt,
    ice: &[bool],
    options: &MeshOptions,
) -> Vec<Oversized> {
    let mut found = Vec::new();
    for face in cdt.inner_faces() {
        if !ice[face.fix().index()] {
            continue;
        }
        let corners = face.positions().map(xy);
        let size = options.size_of_triangle(corners);
        let edges = face.adjacent_edges();
        let (longest, edge) = edges
            .iter()
            .map(|e| (length(xy(e.from().position()), xy(e.to().position())), e))
            .fold((0.0, &edges[0]), |a, b| if b.0 > a.0 { b } else { a });
        // The tolerance keeps pieces of exactly h (to round-off) from counting as too long.
        if longest > size * (1.0 + 1e-9) {
            let fallback = if edge.as_undirected().is_constraint_edge() {
                let [a, b, c] = corners;
                [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
            } else {
                let (a, b) = (xy(edge.from().position()), xy(edge.to().position()));
                [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
            };
            found.push((
                face.fix().index(),
                Oversized {
                    corners,
                    circumcentre: xy(face.circumcenter()),
                    fallback,
                    size,
                    excess: longest / size,
                    hint: face.vertices()[0].fix(),
                },
            ));
        }
    }
    found.sort_by(|(i, a), (j, b)| b.excess.total_cmp(&a.excess).then(i.cmp(j)));
    found.into_iter().map(|(_, o)| o).collect()
}

/// Where to put a point that splits an oversized triangle: its circumcentre when that is in
/// the ice at least half the target size from the boundary (nearer, it would encroach on a
/// boundary edge, and a point a rounding error off a boundary edge would make slivers), else
/// the fallback point. Returns the point and its distance to the nearest vertex of the
/// triangle it falls in.
pub(super) fn steiner_point(cdt: &Cdt, polygon: &Polygon, t: &Oversized) -> (Point, f64) {
    let cc = t.circumcentre;
    let p = if polygon.contains(cc) && polygon.distance_to_boundary(cc) >= 0.5 * t.size {
        cc
    } else {
        t.fallback
    };
    let nearest = |q: &[Point2<f64>]| {
        q.iter()
            .map(|&q| length(p, xy(q)))
            .fold(f64::INFINITY, f64::min)
    };
    let near = match cdt.locate_with_hint(Point2::new(p[0], p[1]), t.hint) {
        PositionInTriangulation::OnFace(f) => nearest(&cdt.face(f).positions()),
        PositionInTriangulation::OnEdge(e) => nearest(&cdt.directed_edge(e).positions()),
        _ => 0.0,
    };
    (p, near)
}
