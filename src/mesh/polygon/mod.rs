//! Unstructured meshes of any floe: [`Mesh::from_polygon`] triangulates a [`Polygon`] with
//! holes by constrained Delaunay refinement (the `spade` crate), with cells graded from a
//! fine size near [`RefinementZone`]s (thin ice, load points) to a coarse size away from them.
//!
//! # The size field
//! The target cell size (longest triangle edge) at a point x is
//! `h(x) = min(cell_size, fine_cell_size + grading · d(x))`, where d is the distance from x to
//! the nearest refinement zone (0 inside one); with no zones, `h = cell_size`. A triangle
//! meets the size field when its longest edge is at most h at the point of the triangle
//! nearest a zone, to a relative 1e-9 (so that boundary pieces of exactly h do not count as
//! too long by round-off). That point's distance is bounded below by the centroid's less the
//! distance from the centroid to the farthest corner, so a triangle that touches a zone must
//! meet the fine size.
//!
//! # The algorithm
//! spade refines to one global area bound, so the grading is ours:
//! 1. every polygon edge is split into pieces each at most the smallest h over it (equal
//!    pieces where h is `cell_size` all along), so that the boundary is as fine as the cells
//!    beside it;
//! 2. the points and the boundary constraint edges are bulk-loaded into a constrained
//!    Delaunay triangulation, with guard points outside the ice (see `guard_points`) that
//!    keep spade able to split slanted boundary edges;
//! 3. passes alternate: spade refines (the angle limit; an area bound of 0.8 times that of an
//!    equilateral triangle of side `cell_size`; faces outside the outline and in the holes
//!    excluded; spade may split boundary edges, keeping their pieces as constraints on the
//!    polygon edge), then every triangle too large for h gets a point, largest first: its
//!    circumcentre when that is in the ice and at least h/2 from the boundary, else the
//!    midpoint of its longest edge (its centroid when that edge is on the boundary), skipping
//!    points that would land near one inserted earlier in the pass. The passes end when a
//!    refinement leaves no triangle too large, so the last word on the angles is spade's.
//!
//! spade's refinement guarantees the angle limit except at small input angles (two polygon
//! edges meeting at less than about the limit), which it leaves alone; [`MeshReport`] gives
//! the smallest angle found. The same polygon and options give the same mesh (node for node)
//! on every machine: spade's predicates are exact, its refinement order is deterministic,
//! nothing here iterates over a hash map, and every length is a correctly rounded square root.
//! (The one libm call on the way is the sine that turns the angle limit into spade's ratio; a
//! last-bit difference there could only matter for a triangle exactly at the limit.) spade is
//! pinned to an exact version in Cargo.toml, since its documentation allows a patch release
//! to refine differently.
//!
//! The entry point is [`Mesh::from_polygon`] with [`MeshOptions`]. The files: `options.rs`
//! (the options, the size field, the report and the errors), `boundary.rs` (step 1 and the
//! guard points of step 2), `refine.rs` (the points that split triangles too large for the
//! size field, step 3) and `extract.rs` (the [`Mesh`] of the ice faces, its patches and
//! statistics).

mod boundary;
mod extract;
mod options;
mod refine;
#[cfg(test)]
mod tests;

pub use options::{MeshOptions, MeshReport, PolygonMeshError, RefinementZone};

use boundary::{boundary_splits, guard_points};
use extract::mesh_of;
use refine::{oversized_triangles, steiner_point};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

use super::Mesh;
use crate::geometry::{Point, Polygon};

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

fn length(p: Point, q: Point) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

fn xy(p: Point2<f64>) -> Point {
    [p.x, p.y]
}

/// The faces of `cdt` that are ice, per face index (spade's excluded faces are the others).
fn ice_faces(
    cdt: &Cdt,
    excluded: &[spade::handles::FixedFaceHandle<spade::handles::InnerTag>],
) -> Vec<bool> {
    let mut ice = vec![true; cdt.num_all_faces()];
    ice[0] = false; // the outer face
    for f in excluded {
        ice[f.index()] = false;
    }
    ice
}

impl Mesh {
    /// A graded constrained Delaunay mesh of `polygon` (see the module doc for the size field
    /// and the algorithm).
    ///
    /// Patches: `edge-k` for the outline's edge k and `hole-h-edge-k` for edge k of hole h,
    /// numbered as the caller gave the vertices (edge k joins vertex k to vertex k + 1, after
    /// dropping a repeated closing point), whichever orientation the rings were given in.
    /// Each patch holds the mesh's boundary edges on that polygon edge, each directed with the
    /// ice on its left and listed in the order the boundary runs that way (counter-clockwise
    /// round the outline, clockwise round the holes). For a ring given in that orientation,
    /// a patch runs from vertex k to vertex k + 1; for a ring given the other way, from vertex
    /// k + 1 back to vertex k.
    ///
    /// Nodes: first the polygon's vertices and the points that split its edges before
    /// triangulating, ring by ring (the outline first) from each ring's vertex 0 in stored
    /// order, so node 0 is the outline's vertex 0; then the points refinement inserted.
    pub fn from_polygon(
        polygon: &Polygon,
        options: &MeshOptions,
    ) -> Result<(Mesh, MeshReport), PolygonMeshError> {
        options.validate()?;
        let spade_error =
            |e: spade::InsertionError| PolygonMeshError::Triangulation(format!("{e:?}"));

        // 1. The boundary, split to the size field.
        let mut points: Vec<Point2<f64>> = Vec::new();
        let mut constraints: Vec<[usize; 2]> = Vec::new();
        for (_, ring) in polygon.rings() {
            let first = points.len();
            for k in 0..ring.len() {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                points.push(Point2::new(a[0], a[1]));
                for p in boundary_splits(a, b, options) {
                    points.push(Point2::new(p[0], p[1]));
                }
            }
            let n = points.len() - first;
            constraints.extend((0..n).map(|k| [first + k, first + (k + 1) % n]));
        }
        let guards = guard_points(&points, &constraints, polygon);
        if points.len() + guards.len() > options.max_nodes {
            return Err(PolygonMeshError::TooManyNodes {
                max_nodes: options.max_nodes,
            });
        }

        // 2. The constrained Delaunay triangulation of the boundary and the guards.
        let boundary_points = points.len();
        points.extend(guards.iter().map(|g| Point2::new(g[0], g[1])));
        let mut conflicts = Vec::new();
        let mut cdt = Cdt::try_bulk_load_cdt(points.clone(), constraints, |e| conflicts.push(e))
            .map_err(spade_error)?;
        if !conflicts.is_empty() || cdt.num_vertices() != points.len() {
            return Err(PolygonMeshError::Triangulation(format!(
                "the split boundary has {} crossing edges and {} repeated points (a hole \
                 or edge too close to another for the cell size?)",
                conflicts.len(),
                points.len() - cdt.num_vertices()
            )));
        }
        debug_assert!(
            cdt.vertices()
                .take(boundary_points)
                .zip(&points)
                .all(|(v, p)| v.position() == *p)
        );

        // 3. Refinement passes until the size field is met. spade's area bound lets it do the
        // coarse work in the first pass: 0.8 of the area of an equilateral triangle of side
        // cell_size leaves few triangles too long (measured on a 1 km square at 2.5 m: half
        // the passes and time of the full area, for 3 % more nodes).
        let area = 0.8 * 3f64.sqrt() / 4.0 * options.cell_size * options.cell_size;
        let params = RefinementParameters::<f64>::new()
            .with_angle_limit(AngleLimit::from_deg(options.min_angle_deg))
            .with_max_allowed_area(area)
            .exclude_outer_faces(true);
        const MAX_PASSES: usize = 200;
        let mut passes = 0;
        let ice = loop {
            passes += 1;
            let budget = options.max_nodes.saturating_sub(cdt.num_vertices());
            let result = cdt.refine(params.clone().with_max_additional_vertices(budget));
            if !result.refinement_complete {
                return Err(PolygonMeshError::TooManyNodes {
                    max_nodes: options.max_nodes,
                });
            }
            let ice = ice_faces(&cdt, &result.excluded_faces);
            let oversized = oversized_triangles(&cdt, &ice, options);
            if oversized.is_empty() {
                break ice;
            }
            if passes == MAX_PASSES {
                return Err(PolygonMeshError::NotConverged { passes });
            }
            // A point nearer a vertex than half the target size and than it is to its own
            // triangle's corners (so near one inserted earlier in this pass) waits for the
            // next pass, except the first, so that every pass inserts.
            for (k, candidate) in oversized.iter().enumerate() {
                let (p, near) = steiner_point(&cdt, polygon, candidate);
                let own = candidate
                    .corners
                    .iter()
                    .map(|&q| length(p, q))
                    .fold(f64::INFINITY, f64::min);
                if k > 0 && near < (0.5 * candidate.size).min(0.99 * own) {
                    continue;
                }
                if near == 0.0 {
                    return Err(PolygonMeshError::NotConverged { passes });
                }
                if cdt.num_vertices() >= options.max_nodes {
                    return Err(PolygonMeshError::TooManyNodes {
                        max_nodes: options.max_nodes,
                    });
                }
                cdt.insert_with_hint(Point2::new(p[0], p[1]), candidate.hint)
                    .map_err(spade_error)?;
            }
        };

        let (mesh, report) = mesh_of(&cdt, &ice, polygon)?;
        Ok((mesh, MeshReport { passes, ..report }))
    }
}
