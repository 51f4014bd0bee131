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

use spade::handles::FixedVertexHandle;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, PositionInTriangulation,
    RefinementParameters, Triangulation,
};

use super::{Mesh, MeshError, Patch};
use crate::geometry::{Point, Polygon, Ring, distance_to_segment};

/// A region in which cells are at most [`MeshOptions::fine_cell_size`]: thin ice, a load
/// point, a notch. Cells grow away from it at [`MeshOptions::grading`].
#[derive(Debug, Clone, PartialEq)]
pub enum RefinementZone {
    /// Every point within `half_width` m of the segment from `from` to `to` (m).
    Segment {
        from: Point,
        to: Point,
        half_width: f64,
    },
    /// Every point within `radius` m of `centre` (m).
    Disc { centre: Point, radius: f64 },
}

impl RefinementZone {
    /// The band of half-width `half_width` m about the segment from `from` to `to`.
    pub fn segment(from: Point, to: Point, half_width: f64) -> RefinementZone {
        RefinementZone::Segment {
            from,
            to,
            half_width,
        }
    }

    /// The disc of `radius` m about `centre`.
    pub fn disc(centre: Point, radius: f64) -> RefinementZone {
        RefinementZone::Disc { centre, radius }
    }

    /// The distance from `p` to the zone, m (0 inside it).
    pub fn distance(&self, p: Point) -> f64 {
        match *self {
            RefinementZone::Segment {
                from,
                to,
                half_width,
            } => (distance_to_segment(p, from, to) - half_width).max(0.0),
            RefinementZone::Disc { centre, radius } => (length(p, centre) - radius).max(0.0),
        }
    }

    fn is_valid(&self) -> bool {
        let finite = |p: Point| p[0].is_finite() && p[1].is_finite();
        match *self {
            RefinementZone::Segment {
                from,
                to,
                half_width,
            } => finite(from) && finite(to) && half_width.is_finite() && half_width >= 0.0,
            RefinementZone::Disc { centre, radius } => {
                finite(centre) && radius.is_finite() && radius >= 0.0
            }
        }
    }
}

/// How to mesh a polygon. Sizes are longest triangle edges, m.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshOptions {
    /// The largest cell, used away from refinement zones, m.
    pub cell_size: f64,
    /// The smallest angle spade's refinement keeps, degrees (it may not go above about 34°).
    pub min_angle_deg: f64,
    /// The cell size inside the refinement zones, m (needed when there are zones).
    pub fine_cell_size: Option<f64>,
    /// Where cells are at most `fine_cell_size`.
    pub refine_near: Vec<RefinementZone>,
    /// How fast cells grow away from a zone: metres of cell size per metre of distance.
    pub grading: f64,
    /// The most nodes the mesh may have; meshing stops with an error beyond it.
    pub max_nodes: usize,
}

impl Default for MeshOptions {
    /// 5 m cells (the paper's 200 × 200 mesh of a 1 km floe), 25° angles, no refinement
    /// zones, grading 0.3, at most five million nodes.
    fn default() -> Self {
        MeshOptions {
            cell_size: 5.0,
            min_angle_deg: 25.0,
            fine_cell_size: None,
            refine_near: Vec::new(),
            grading: 0.3,
            max_nodes: 5_000_000,
        }
    }
}

impl MeshOptions {
    /// The target cell size at distance `d` m from the nearest zone (see the module doc).
    fn size_at_distance(&self, d: f64) -> f64 {
        match (self.fine_cell_size, self.refine_near.is_empty()) {
            (Some(fine), false) => self.cell_size.min(fine + self.grading * d),
            _ => self.cell_size,
        }
    }

    fn zone_distance(&self, p: Point) -> f64 {
        self.refine_near
            .iter()
            .map(|z| z.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The target cell size (longest edge) at `p`, m.
    pub fn size_at(&self, p: Point) -> f64 {
        self.size_at_distance(self.zone_distance(p))
    }

    /// The target size for a triangle: h at a lower bound of its distance from the zones.
    fn size_of_triangle(&self, corners: [Point; 3]) -> f64 {
        if self.refine_near.is_empty() || self.fine_cell_size.is_none() {
            return self.cell_size;
        }
        let c = [
            (corners[0][0] + corners[1][0] + corners[2][0]) / 3.0,
            (corners[0][1] + corners[1][1] + corners[2][1]) / 3.0,
        ];
        let reach = corners.iter().map(|&p| length(c, p)).fold(0.0, f64::max);
        self.size_at_distance((self.zone_distance(c) - reach).max(0.0))
    }

    fn validate(&self) -> Result<(), PolygonMeshError> {
        let bad = |m: String| Err(PolygonMeshError::Options(m));
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return bad(format!(
                "cell_size must be positive, got {}",
                self.cell_size
            ));
        }
        if !(self.min_angle_deg > 0.0 && self.min_angle_deg <= 34.0) {
            return bad(format!(
                "min_angle_deg must be in (0, 34] (refinement may not end above that), got {}",
                self.min_angle_deg
            ));
        }
        if let Some(fine) = self.fine_cell_size
            && !(fine.is_finite() && fine > 0.0 && fine <= self.cell_size)
        {
            return bad(format!(
                "fine_cell_size must be positive and at most cell_size {}, got {fine}",
                self.cell_size
            ));
        }
        if !self.refine_near.is_empty() && self.fine_cell_size.is_none() {
            return bad("refinement zones need a fine_cell_size".to_string());
        }
        if let Some(k) = self.refine_near.iter().position(|z| !z.is_valid()) {
            return bad(format!(
                "refinement zone {k} needs finite points and a non-negative width"
            ));
        }
        if !(self.grading.is_finite() && self.grading > 0.0) {
            return bad(format!("grading must be positive, got {}", self.grading));
        }
        Ok(())
    }
}

/// What meshing made. Cell sizes are longest triangle edges, m.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshReport {
    /// Number of nodes.
    pub nodes: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// The shortest longest edge of any triangle, m.
    pub smallest_cell: f64,
    /// The longest edge of any triangle, m.
    pub largest_cell: f64,
    /// The smallest angle of any triangle, degrees.
    pub smallest_angle_deg: f64,
    /// How many refine-and-insert passes the grading took.
    pub passes: usize,
}

/// Why a polygon could not be meshed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonMeshError {
    #[error("mesh options: {0}")]
    Options(String),
    #[error("the mesh would need more than max_nodes = {max_nodes} nodes")]
    TooManyNodes { max_nodes: usize },
    #[error("the triangulation failed: {0}")]
    Triangulation(String),
    #[error("the size field was not met after {passes} passes")]
    NotConverged { passes: usize },
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

fn length(p: Point, q: Point) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

fn xy(p: Point2<f64>) -> Point {
    [p.x, p.y]
}

/// The points at which the edge from `a` to `b` is split (excluding both ends), so that each
/// piece is at most the smallest h over it: equal pieces of at most `cell_size` where h is
/// `cell_size` all along the edge; else steps, each the h at the point's zone distance less
/// the point's own h (a lower bound of h within that reach, as d changes by at most 1 per
/// metre), with a short last piece merged by moving the last point half way to `b`.
fn boundary_splits(a: Point, b: Point, options: &MeshOptions) -> Vec<Point> {
    let len = length(a, b);
    let at = |t: f64| {
        [
            a[0] + (b[0] - a[0]) * t / len,
            a[1] + (b[1] - a[1]) * t / len,
        ]
    };
    let safe_step = |t: f64| {
        let d = options.zone_distance(at(t));
        options.size_at_distance((d - options.size_at_distance(d)).max(0.0))
    };
    let mut ts: Vec<f64> = Vec::new();
    let mut t = 0.0;
    let mut uniform = true;
    loop {
        let step = safe_step(t);
        uniform &= step == options.cell_size;
        if t + step >= len {
            break;
        }
        t += step;
        ts.push(t);
    }
    if uniform {
        // The 1e-9 keeps an edge of exactly n cells (to round-off) at n pieces.
        let n = (len / options.cell_size - 1e-9).ceil().max(1.0) as usize;
        return (1..n).map(|i| at(len * i as f64 / n as f64)).collect();
    }
    if let Some(&last) = ts.last() {
        let before = if ts.len() > 1 { ts[ts.len() - 2] } else { 0.0 };
        if len - last < 0.5 * (last - before) {
            let n = ts.len();
            ts[n - 1] = 0.5 * (before + len);
        }
    }
    ts.into_iter().map(at).collect()
}

/// Points outside the ice that keep the triangulation of the outside fat next to the
/// boundary: one per boundary piece, at the apex of the equilateral triangle on its outer
/// side, where that is outside the ice and at least half the piece's length from every
/// boundary. Without them, three consecutive boundary points on a slanted edge (collinear
/// but for round-off) can make a sliver outside the ice, next to which spade will not split
/// the boundary piece (its split check finds the sliver's corner on the wrong side), leaving
/// a flat triangle inside. The guards are on no ice triangle, so they are not mesh nodes.
fn guard_points(
    points: &[Point2<f64>],
    constraints: &[[usize; 2]],
    polygon: &Polygon,
) -> Vec<Point> {
    let mut guards: Vec<Point> = Vec::new();
    for &[i, j] in constraints {
        let (p, q) = (xy(points[i]), xy(points[j]));
        let len = length(p, q);
        // The ice is on the left of every stored ring: outwards is to the right.
        let out = [(q[1] - p[1]) / len, -(q[0] - p[0]) / len];
        let reach = 0.5 * 3f64.sqrt() * len;
        let g = [
            0.5 * (p[0] + q[0]) + reach * out[0],
            0.5 * (p[1] + q[1]) + reach * out[1],
        ];
        if !polygon.contains(g) && polygon.distance_to_boundary(g) >= 0.5 * len {
            guards.push(g);
        }
    }
    guards.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    guards.dedup();
    guards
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

/// A triangle too large for the size field.
struct Oversized {
    corners: [Point; 3],
    circumcentre: Point,
    /// Where to split it when the circumcentre will not do: the midpoint of its longest edge
    /// when that edge is not on the boundary, else its centroid.
    fallback: Point,
    /// The target size h for this triangle, m.
    size: f64,
    /// How much too large: longest edge / h.
    excess: f64,
    /// A vertex of the triangle, to start locating points from.
    hint: FixedVertexHandle,
}

/// The ice triangles whose longest edge exceeds h, the most oversized first.
fn oversized_triangles(cdt: &Cdt, ice: &[bool], options: &MeshOptions) -> Vec<Oversized> {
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
fn steiner_point(cdt: &Cdt, polygon: &Polygon, t: &Oversized) -> (Point, f64) {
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

/// The mesh of the ice faces of `cdt`, with one patch per polygon edge, and its statistics.
fn mesh_of(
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn square(x0: f64, y0: f64, side: f64) -> Vec<Point> {
        vec![
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ]
    }

    fn mesh_area(mesh: &Mesh) -> f64 {
        (0..mesh.triangles().len())
            .map(|t| mesh.triangle_area(t))
            .sum()
    }

    fn longest_edge(mesh: &Mesh, t: usize) -> f64 {
        let p = mesh.triangles()[t].map(|n| mesh.nodes()[n]);
        (0..3)
            .map(|k| length(p[k], p[(k + 1) % 3]))
            .fold(0.0, f64::max)
    }

    /// Every boundary edge of the mesh lies in exactly one patch, and every patch edge is on
    /// the boundary (Mesh::new checks the latter too).
    fn assert_patches_cover_the_boundary(mesh: &Mesh) {
        let mut count: HashMap<[usize; 2], usize> = HashMap::new();
        for ring in &mesh.topology().boundary_loops {
            for k in 0..ring.len() {
                count.insert([ring[k], ring[(k + 1) % ring.len()]], 0);
            }
        }
        for patch in mesh.patches() {
            for e in &patch.edges {
                *count
                    .get_mut(e)
                    .expect("a patch edge runs along the boundary, ice on its left") += 1;
            }
        }
        assert!(count.values().all(|&c| c == 1), "{count:?}");
    }

    fn assert_patch_lengths(mesh: &Mesh, polygon: &Polygon, names: &[(Ring, &str)]) {
        for &(ring, prefix) in names {
            let pts = polygon.ring(ring);
            for j in 0..pts.len() {
                let k = polygon.user_edge(ring, j);
                let name = format!("{prefix}edge-{k}");
                let expected = length(pts[j], pts[(j + 1) % pts.len()]);
                // The pieces lie on the edge to round-off, so they add up to its length.
                assert!(
                    (mesh.patch_length(&name) - expected).abs() < 1e-12,
                    "{name}: {} vs {expected}",
                    mesh.patch_length(&name)
                );
            }
        }
    }

    #[test]
    fn unit_square_meshes_exactly_with_good_angles_and_one_patch_per_edge() {
        let polygon = Polygon::new(square(0.0, 0.0, 1.0), vec![]).expect("valid");
        let options = MeshOptions {
            cell_size: 0.1,
            ..MeshOptions::default()
        };
        let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        assert_eq!(
            mesh.reoriented(),
            0,
            "spade's triangles are counter-clockwise"
        );
        assert_eq!(mesh.nodes()[0], [0.0, 0.0]);
        // The triangles tile the square: their areas add up to 1 to round-off.
        assert!((mesh_area(&mesh) - 1.0).abs() < 1e-12);
        // The square's corners are 90°, so spade's angle guarantee holds everywhere.
        assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
        // The size field is met to a relative 1e-9 (equal boundary pieces of 0.1 round off).
        assert!(report.largest_cell <= 0.1 * (1.0 + 1e-9), "{report:?}");
        assert_eq!(report.nodes, mesh.node_count());
        assert_eq!(report.triangles, mesh.triangles().len());
        let names: Vec<&str> = mesh.patches().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["edge-0", "edge-1", "edge-2", "edge-3"]);
        assert_patches_cover_the_boundary(&mesh);
        assert_patch_lengths(&mesh, &polygon, &[(Ring::Outline, "")]);
        // Edge 0 runs along y = 0 from vertex 0 to vertex 1, its edges in that order.
        let bottom = &mesh.patch("edge-0").expect("named").edges;
        assert_eq!(mesh.nodes()[bottom[0][0]], [0.0, 0.0]);
        assert_eq!(mesh.nodes()[bottom[bottom.len() - 1][1]], [1.0, 0.0]);
        assert!(bottom.windows(2).all(|w| w[0][1] == w[1][0]));
        assert!(
            bottom
                .iter()
                .all(|e| e.iter().all(|&n| mesh.nodes()[n][1] == 0.0))
        );
    }

    #[test]
    fn square_with_a_hole_has_two_boundary_loops_and_hole_patches() {
        let polygon =
            Polygon::new(square(0.0, 0.0, 1.0), vec![square(0.25, 0.5, 0.25)]).expect("valid");
        let options = MeshOptions {
            cell_size: 0.05,
            ..MeshOptions::default()
        };
        let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        assert!((mesh_area(&mesh) - (1.0 - 0.0625)).abs() < 1e-12);
        assert_eq!(mesh.topology().boundary_loops.len(), 2);
        assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
        assert_eq!(mesh.patches().len(), 8);
        assert_eq!(mesh.patches()[4].name, "hole-0-edge-0");
        assert_patches_cover_the_boundary(&mesh);
        assert_patch_lengths(
            &mesh,
            &polygon,
            &[(Ring::Outline, ""), (Ring::Hole(0), "hole-0-")],
        );
        // No triangle in the hole.
        let hole = Polygon::new(square(0.25, 0.5, 0.25), vec![]).expect("valid");
        for tri in mesh.triangles() {
            let p = tri.map(|n| mesh.nodes()[n]);
            let c = [
                (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                (p[0][1] + p[1][1] + p[2][1]) / 3.0,
            ];
            assert!(!hole.contains(c));
        }
    }

    #[test]
    fn clockwise_input_gives_the_same_mesh_with_the_callers_edge_numbers() {
        let ccw = square(0.0, 0.0, 2.0);
        let cw: Vec<Point> = std::iter::once(ccw[0])
            .chain(ccw[1..].iter().rev().copied())
            .collect();
        let options = MeshOptions {
            cell_size: 0.3,
            ..MeshOptions::default()
        };
        let mesh_of = |ring: Vec<Point>| {
            let polygon = Polygon::new(ring, vec![]).expect("valid");
            Mesh::from_polygon(&polygon, &options).expect("meshed").0
        };
        let (a, b) = (mesh_of(ccw), mesh_of(cw));
        assert_eq!(a.nodes(), b.nodes());
        assert_eq!(a.triangles(), b.triangles());
        assert!((mesh_area(&b) - 4.0).abs() < 1e-12);
        // The caller's clockwise edge k (vertex k to k + 1) is counter-clockwise edge 3 − k.
        for k in 0..4 {
            let name = |j: usize| format!("edge-{j}");
            assert_eq!(
                b.patch(&name(k)).expect("named").edges,
                a.patch(&name(3 - k)).expect("named").edges
            );
            assert!((b.patch_length(&name(k)) - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_refinement_band_grades_the_mesh() {
        // A 1 km floe with a 10 m wide band of 2.5 m cells along a slanted line across it,
        // 20 m cells elsewhere.
        let polygon = Polygon::new(square(0.0, 0.0, 1000.0), vec![]).expect("valid");
        let (from, to) = ([0.0, 400.0], [1000.0, 600.0]);
        let options = MeshOptions {
            cell_size: 20.0,
            fine_cell_size: Some(2.5),
            refine_near: vec![RefinementZone::segment(from, to, 5.0)],
            ..MeshOptions::default()
        };
        let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        // The triangles tile the square to round-off (1e-12 relative).
        assert!((mesh_area(&mesh) - 1e6).abs() < 1e-6);
        assert!(report.smallest_angle_deg >= 25.0, "{report:?}");
        assert_patches_cover_the_boundary(&mesh);
        assert_patch_lengths(&mesh, &polygon, &[(Ring::Outline, "")]);
        let (mut near, mut far) = (0, Vec::new());
        for t in 0..mesh.triangles().len() {
            let d = mesh.triangles()[t]
                .iter()
                .map(|&n| distance_to_segment(mesh.nodes()[n], from, to))
                .fold(f64::INFINITY, f64::min);
            let h = longest_edge(&mesh, t);
            if d <= 5.0 {
                // Met by construction: a triangle touching the band has target size 2.5 m.
                assert!(h <= 2.5 * (1.0 + 1e-9), "{h} m at {d} m");
                near += 1;
            } else if d >= 200.0 {
                far.push(h);
            }
        }
        assert!(
            near > 1000 && far.len() > 1000,
            "{near} near, {} far",
            far.len()
        );
        // Far from the band the cells are coarse. Half the cell size is not a guarantee of
        // Delaunay refinement (a point can land near a corner), but it holds here: the
        // smallest of about 7400 is 10.01 m, the median 16 m.
        assert!(
            far.iter().all(|&h| h >= 10.0),
            "{:?}",
            far.iter().fold(f64::INFINITY, |a: f64, &b| a.min(b))
        );
        // A uniform mesh of 2.5 m equilateral triangles would have 1e6 / (√3/2 · 2.5²)
        // ≈ 185 000 nodes (this mesher makes 400 000 at a uniform 2.5 m; the graded mesh has
        // about 18 000).
        let uniform = 1e6 / (3f64.sqrt() / 2.0 * 2.5 * 2.5);
        assert!((mesh.node_count() as f64) < uniform / 5.0, "{report:?}");
    }

    #[test]
    fn the_same_input_gives_the_same_mesh() {
        let polygon = Polygon::new(
            vec![
                [0.0, 0.0],
                [30.0, 2.0],
                [26.0, 21.0],
                [12.0, 12.0],
                [3.0, 25.0],
            ],
            vec![vec![[8.0, 4.0], [12.0, 5.0], [9.0, 8.0]]],
        )
        .expect("valid");
        let options = MeshOptions {
            cell_size: 2.0,
            fine_cell_size: Some(0.3),
            refine_near: vec![RefinementZone::disc([12.0, 12.0], 1.0)],
            ..MeshOptions::default()
        };
        let (a, ra) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        let (b, rb) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        assert_eq!(a.nodes(), b.nodes());
        assert_eq!(a.triangles(), b.triangles());
        assert_eq!(a.patches(), b.patches());
        assert_eq!(ra, rb);
        assert!((mesh_area(&a) - polygon.area()).abs() < 1e-12 * polygon.area());
        assert_patches_cover_the_boundary(&a);
        // The reflex corner at (12, 12) is refined: cells touching the disc are at most 0.3 m.
        for t in 0..a.triangles().len() {
            let touches = a.triangles()[t]
                .iter()
                .any(|&n| length(a.nodes()[n], [12.0, 12.0]) <= 1.0);
            if touches {
                assert!(longest_edge(&a, t) <= 0.3 * (1.0 + 1e-9));
            }
        }
    }

    #[test]
    fn a_sharp_input_angle_is_kept_and_reported() {
        // A 10° wedge: spade cannot raise angles at its tip above the input angle.
        let tip = 10f64.to_radians();
        let polygon = Polygon::new(
            vec![
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0 * tip.cos(), 10.0 * tip.sin()],
            ],
            vec![],
        )
        .expect("valid");
        let options = MeshOptions {
            cell_size: 0.5,
            ..MeshOptions::default()
        };
        let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
        assert!((mesh_area(&mesh) - polygon.area()).abs() < 1e-12 * polygon.area());
        assert!(report.smallest_angle_deg <= 10.0 + 1e-9, "{report:?}");
        assert!(report.smallest_angle_deg > 1.0, "{report:?}");
    }

    #[test]
    fn slanted_edges_keep_the_angle_limit() {
        // A 600 × 400 m floe turned by 20°, 37° and 45°, with a band across it. Boundary
        // points on a slanted edge are collinear only to round-off; without the guard points
        // outside, spade left flat triangles on such edges (smallest angles 5° to 10° in these
        // cases), since it would not split a boundary piece beside an outside sliver.
        for degrees in [20.0f64, 37.0, 45.0] {
            let (sin, cos) = degrees.to_radians().sin_cos();
            let turn = |p: Point| {
                [
                    p[0] * cos - p[1] * sin + 500.0,
                    p[0] * sin + p[1] * cos - 300.0,
                ]
            };
            let outline = [[0.0, 0.0], [600.0, 0.0], [600.0, 400.0], [0.0, 400.0]].map(turn);
            let polygon = Polygon::new(outline.to_vec(), vec![]).expect("valid");
            for (cell, fine) in [(25.0, 3.0), (15.0, 1.0)] {
                let options = MeshOptions {
                    cell_size: cell,
                    fine_cell_size: Some(fine),
                    refine_near: vec![RefinementZone::segment(
                        turn([-100.0, 100.0]),
                        turn([700.0, 300.0]),
                        1.0,
                    )],
                    ..MeshOptions::default()
                };
                let (mesh, report) = Mesh::from_polygon(&polygon, &options).expect("meshed");
                assert!(report.smallest_angle_deg >= 25.0, "{degrees}°: {report:?}");
                // Triangle areas add up to the polygon's to round-off.
                assert!((mesh_area(&mesh) - polygon.area()).abs() < 1e-12 * polygon.area());
                assert_patches_cover_the_boundary(&mesh);
            }
        }
    }

    #[test]
    fn bad_options_and_budgets_are_refused() {
        let polygon = Polygon::new(square(0.0, 0.0, 1.0), vec![]).expect("valid");
        let refuse =
            |options: MeshOptions| Mesh::from_polygon(&polygon, &options).expect_err("refused");
        assert!(matches!(
            refuse(MeshOptions {
                cell_size: 0.0,
                ..MeshOptions::default()
            }),
            PolygonMeshError::Options(_)
        ));
        assert!(matches!(
            refuse(MeshOptions {
                refine_near: vec![RefinementZone::disc([0.5, 0.5], 0.1)],
                ..MeshOptions::default()
            }),
            PolygonMeshError::Options(_)
        ));
        assert!(matches!(
            refuse(MeshOptions {
                cell_size: 0.1,
                fine_cell_size: Some(0.2),
                refine_near: vec![RefinementZone::disc([0.5, 0.5], 0.1)],
                ..MeshOptions::default()
            }),
            PolygonMeshError::Options(_)
        ));
        assert_eq!(
            refuse(MeshOptions {
                cell_size: 0.01,
                max_nodes: 1000,
                ..MeshOptions::default()
            }),
            PolygonMeshError::TooManyNodes { max_nodes: 1000 }
        );
    }
}
