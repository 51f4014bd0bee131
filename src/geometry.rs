//! Floe outlines: a [`Polygon`] (an outline with holes, coordinates in m), validated once by
//! [`Polygon::new`] and read from GeoJSON by [`Polygon::from_geojson`].
//!
//! A valid polygon has an outline and holes that are simple rings (at least three distinct
//! points, no two edges meeting except neighbours at their shared vertex), finite coordinates,
//! non-zero area, holes strictly inside the outline and holes apart from each other (touching
//! counts as meeting: a mesh could not be manifold there). Rings may be given in either
//! orientation and with or without a repeated closing point; they are stored with the outline
//! counter-clockwise and the holes clockwise, so that the ice is on the left of every ring.
//!
//! Errors name the ring (`outline`, `hole 2`) and the vertex or edge in the caller's numbering:
//! vertex k is the k-th point given (after dropping a repeated closing point), and edge k joins
//! vertex k to vertex k + 1 (the last edge closes the ring). Reversing a ring keeps that
//! numbering reachable through [`Polygon::user_edge`].
//!
//! Intersection and point-in-ring tests use exact orientation predicates (the `robust`
//! crate), so a refusal does not depend on round-off.

use std::fmt;

use serde_json::{Map, Value};

/// A point in the plane, m.
pub type Point = [f64; 2];

/// One ring of a polygon, for naming it in errors and for addressing it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Ring {
    /// The outer boundary.
    Outline,
    /// The hole with this index, in the order the holes were given.
    Hole(usize),
}

impl fmt::Display for Ring {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Ring::Outline => write!(f, "outline"),
            Ring::Hole(k) => write!(f, "hole {k}"),
        }
    }
}

/// Why a polygon was refused. Vertex and edge indices are those of the ring as given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("{ring}: vertex {vertex} has a non-finite coordinate {coordinate:?}")]
    NonFinite {
        ring: Ring,
        vertex: usize,
        coordinate: Point,
    },
    #[error("{ring} has {distinct} distinct points; a ring needs at least 3")]
    TooFewPoints { ring: Ring, distinct: usize },
    #[error("{ring}: edge {edge} has zero length (vertex {edge} is repeated)")]
    ZeroLengthEdge { ring: Ring, edge: usize },
    #[error("{ring} has zero area (its points are collinear)")]
    ZeroArea { ring: Ring },
    #[error("{ring} intersects itself: edges {} and {} meet", edges[0], edges[1])]
    SelfIntersection { ring: Ring, edges: [usize; 2] },
    #[error(
        "hole {hole}: edge {hole_edge} meets outline edge {outline_edge} (a hole must lie \
         strictly inside the outline)"
    )]
    HoleCrossesOutline {
        hole: usize,
        hole_edge: usize,
        outline_edge: usize,
    },
    #[error("hole {hole} is not inside the outline (its vertex 0 is at {at:?})")]
    HoleOutside { hole: usize, at: Point },
    #[error("holes {} and {} overlap: edge {} of hole {} meets edge {} of hole {}",
        holes[0], holes[1], edges[0], holes[0], edges[1], holes[1])]
    HolesCross {
        holes: [usize; 2],
        edges: [usize; 2],
    },
    #[error("hole {inner} lies inside hole {outer}")]
    HoleInHole { inner: usize, outer: usize },
    #[error("GeoJSON: {0}")]
    GeoJson(String),
}

/// A validated floe outline with holes: the outline counter-clockwise, each hole clockwise,
/// no closing point repeated. Coordinates in m. Built only by [`Polygon::new`] (or
/// [`Polygon::from_geojson`]), so every `Polygon` is valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    outer: Vec<Point>,
    holes: Vec<Vec<Point>>,
    /// Per ring (outline first, then the holes): whether it was reversed to normalise it.
    reversed: Vec<bool>,
}

/// The `id` and `properties` of a GeoJSON feature (both empty for a bare geometry).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FeatureInfo {
    /// The feature's `id` (a string or a number), if it has one.
    pub id: Option<Value>,
    /// The feature's `properties` (empty when absent or `null`).
    pub properties: Map<String, Value>,
}

fn orient(a: Point, b: Point, c: Point) -> f64 {
    use robust::{Coord, orient2d};
    orient2d(
        Coord { x: a[0], y: a[1] },
        Coord { x: b[0], y: b[1] },
        Coord { x: c[0], y: c[1] },
    )
}

/// Twice the signed area of a ring (positive: counter-clockwise), computed relative to its
/// first point so that large (projected) coordinates keep their digits.
fn twice_signed_area(ring: &[Point]) -> f64 {
    let o = ring[0];
    let n = ring.len();
    (0..n)
        .map(|k| {
            let (p, q) = (ring[k], ring[(k + 1) % n]);
            (p[0] - o[0]) * (q[1] - o[1]) - (q[0] - o[0]) * (p[1] - o[1])
        })
        .sum()
}

fn distance(p: Point, q: Point) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
}

/// Distance from `p` to the segment from `a` to `b`, m.
pub fn distance_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance(p, [a[0] + t * d[0], a[1] + t * d[1]])
}

/// Whether `p`, known to be collinear with `a` and `b`, lies on the closed segment a–b.
fn on_segment(a: Point, b: Point, p: Point) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Whether the closed segments p1–p2 and p3–p4 have a point in common.
fn segments_meet(p1: Point, p2: Point, p3: Point, p4: Point) -> bool {
    let d1 = orient(p3, p4, p1);
    let d2 = orient(p3, p4, p2);
    let d3 = orient(p1, p2, p3);
    let d4 = orient(p1, p2, p4);
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on_segment(p3, p4, p1))
        || (d2 == 0.0 && on_segment(p3, p4, p2))
        || (d3 == 0.0 && on_segment(p1, p2, p3))
        || (d4 == 0.0 && on_segment(p1, p2, p4))
}

/// The winding number of `ring` around `p` (0 outside; ±1 inside a simple ring). Points on
/// the ring may count either way.
fn winding(ring: &[Point], p: Point) -> i32 {
    let n = ring.len();
    let mut w = 0;
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        if a[1] <= p[1] {
            if b[1] > p[1] && orient(a, b, p) > 0.0 {
                w += 1;
            }
        } else if b[1] <= p[1] && orient(a, b, p) < 0.0 {
            w -= 1;
        }
    }
    w
}

/// A ring as given, with a repeated closing point dropped and its points checked one by one.
fn clean_ring(ring: Ring, points: &[Point]) -> Result<Vec<Point>, GeometryError> {
    if let Some((vertex, &coordinate)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(GeometryError::NonFinite {
            ring,
            vertex,
            coordinate,
        });
    }
    let mut pts = points.to_vec();
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    let mut distinct = pts.clone();
    distinct.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    distinct.dedup();
    if distinct.len() < 3 {
        return Err(GeometryError::TooFewPoints {
            ring,
            distinct: distinct.len(),
        });
    }
    let n = pts.len();
    if let Some(edge) = (0..n).find(|&k| pts[k] == pts[(k + 1) % n]) {
        return Err(GeometryError::ZeroLengthEdge { ring, edge });
    }
    // Collinear: every point on the line through point 0 and the point farthest from it.
    let far = (1..n)
        .max_by(|&a, &b| distance(pts[0], pts[a]).total_cmp(&distance(pts[0], pts[b])))
        .unwrap_or(1);
    if (0..n).all(|k| orient(pts[0], pts[far], pts[k]) == 0.0) {
        return Err(GeometryError::ZeroArea { ring });
    }
    Ok(pts)
}

/// One edge of one ring, for the sweep that finds meeting edges.
struct SweepEdge {
    ring: usize,
    edge: usize,
    x: [f64; 2],
    y: [f64; 2],
}

/// Every pair of edges that meet where they should not, as ((ring, edge), (ring, edge)) with
/// the smaller ring and edge first: non-neighbouring edges of one ring that touch, neighbours
/// that overlap beyond their shared vertex, and edges of different rings that touch.
/// A sweep along x: edges are compared only when their x ranges overlap.
fn meeting_edges(rings: &[Vec<Point>]) -> Vec<[(usize, usize); 2]> {
    let mut edges: Vec<SweepEdge> = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let n = ring.len();
        for k in 0..n {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            edges.push(SweepEdge {
                ring: r,
                edge: k,
                x: [a[0].min(b[0]), a[0].max(b[0])],
                y: [a[1].min(b[1]), a[1].max(b[1])],
            });
        }
    }
    edges.sort_by(|a, b| a.x[0].total_cmp(&b.x[0]));
    let ends = |r: usize, k: usize| {
        let ring = &rings[r];
        (ring[k], ring[(k + 1) % ring.len()])
    };
    let mut found = Vec::new();
    for i in 0..edges.len() {
        let e = &edges[i];
        for f in edges[i + 1..].iter().take_while(|f| f.x[0] <= e.x[1]) {
            if f.y[0] > e.y[1] || f.y[1] < e.y[0] {
                continue;
            }
            let (first, second) = if (e.ring, e.edge) < (f.ring, f.edge) {
                ((e.ring, e.edge), (f.ring, f.edge))
            } else {
                ((f.ring, f.edge), (e.ring, e.edge))
            };
            let (p1, p2) = ends(first.0, first.1);
            let (p3, p4) = ends(second.0, second.1);
            let meet = if first.0 == second.0 {
                let n = rings[first.0].len();
                let (j, k) = (first.1, second.1);
                if k == j + 1 {
                    // Neighbours share p2 == p3: they overlap when p4 turns back along p1–p2.
                    overlaps_back(p2, p1, p4)
                } else if j == 0 && k == n - 1 {
                    // The closing edge p3–p4 ends at p1.
                    overlaps_back(p1, p2, p3)
                } else {
                    segments_meet(p1, p2, p3, p4)
                }
            } else {
                segments_meet(p1, p2, p3, p4)
            };
            if meet {
                found.push([first, second]);
            }
        }
    }
    found.sort_unstable();
    found
}

/// Whether two edges from the shared vertex `s` to `a` and to `c` overlap (go the same way).
fn overlaps_back(s: Point, a: Point, c: Point) -> bool {
    orient(s, a, c) == 0.0 && (a[0] - s[0]) * (c[0] - s[0]) + (a[1] - s[1]) * (c[1] - s[1]) > 0.0
}

impl Polygon {
    /// Validates and normalises a polygon: `outer` is the outline and `holes` the holes, each a
    /// ring of points in m in either orientation, with or without a repeated closing point.
    /// Refuses (in this order, naming the ring and index): a non-finite coordinate, a ring with
    /// fewer than three distinct points, a zero-length edge, a ring of collinear points, edges
    /// of one ring that meet (other than neighbours at their shared vertex), a hole that meets
    /// or lies outside the outline, and holes that meet or lie one inside another.
    pub fn new(outer: Vec<Point>, holes: Vec<Vec<Point>>) -> Result<Polygon, GeometryError> {
        let mut rings = Vec::with_capacity(1 + holes.len());
        rings.push(clean_ring(Ring::Outline, &outer)?);
        for (h, hole) in holes.iter().enumerate() {
            rings.push(clean_ring(Ring::Hole(h), hole)?);
        }
        let ring_of = |r: usize| {
            if r == 0 {
                Ring::Outline
            } else {
                Ring::Hole(r - 1)
            }
        };
        let meeting = meeting_edges(&rings);
        // Report self-intersections first, then holes against the outline, then hole pairs.
        if let Some([(r, j), (_, k)]) = meeting.iter().find(|[a, b]| a.0 == b.0) {
            return Err(GeometryError::SelfIntersection {
                ring: ring_of(*r),
                edges: [*j, *k],
            });
        }
        if let Some([(_, j), (r, k)]) = meeting.iter().find(|[a, _]| a.0 == 0) {
            return Err(GeometryError::HoleCrossesOutline {
                hole: r - 1,
                hole_edge: *k,
                outline_edge: *j,
            });
        }
        if let Some([(r, j), (s, k)]) = meeting.first() {
            return Err(GeometryError::HolesCross {
                holes: [r - 1, s - 1],
                edges: [*j, *k],
            });
        }
        // No edges meet, so each hole lies wholly inside or wholly outside every other ring.
        for h in 1..rings.len() {
            let at = rings[h][0];
            if winding(&rings[0], at) == 0 {
                return Err(GeometryError::HoleOutside { hole: h - 1, at });
            }
        }
        for h in 1..rings.len() {
            for g in 1..rings.len() {
                if g != h && winding(&rings[g], rings[h][0]) != 0 {
                    return Err(GeometryError::HoleInHole {
                        inner: h - 1,
                        outer: g - 1,
                    });
                }
            }
        }
        let mut reversed = Vec::with_capacity(rings.len());
        for (r, ring) in rings.iter_mut().enumerate() {
            let ccw = twice_signed_area(ring) > 0.0;
            // The outline runs counter-clockwise, holes clockwise: the ice on the left.
            let flip = ccw != (r == 0);
            if flip {
                ring[1..].reverse();
            }
            reversed.push(flip);
        }
        let outer = rings.remove(0);
        Ok(Polygon {
            outer,
            holes: rings,
            reversed,
        })
    }

    /// The outline, counter-clockwise, m. Its vertex 0 is the caller's vertex 0.
    pub fn outer(&self) -> &[Point] {
        &self.outer
    }

    /// The holes, each clockwise, m. Each hole's vertex 0 is the caller's vertex 0.
    pub fn holes(&self) -> &[Vec<Point>] {
        &self.holes
    }

    /// The points of `ring` in stored (normalised) order.
    ///
    /// # Panics
    /// When `ring` names a hole that does not exist.
    pub fn ring(&self, ring: Ring) -> &[Point] {
        match ring {
            Ring::Outline => &self.outer,
            Ring::Hole(h) => &self.holes[h],
        }
    }

    /// Every ring, the outline first, with its name.
    pub fn rings(&self) -> impl Iterator<Item = (Ring, &[Point])> {
        std::iter::once((Ring::Outline, self.outer.as_slice())).chain(
            self.holes
                .iter()
                .enumerate()
                .map(|(h, ring)| (Ring::Hole(h), ring.as_slice())),
        )
    }

    /// Whether `ring` was reversed when it was normalised (given clockwise for the outline,
    /// counter-clockwise for a hole).
    pub fn was_reversed(&self, ring: Ring) -> bool {
        match ring {
            Ring::Outline => self.reversed[0],
            Ring::Hole(h) => self.reversed[1 + h],
        }
    }

    /// The caller's index of stored edge `edge` of `ring`. Stored edge j joins stored vertices
    /// j and j + 1. When the ring was kept as given the numbering is the caller's; when it was
    /// reversed (vertex 0 kept first, the others in reverse order), stored edge j is the
    /// caller's edge n − 1 − j of a ring of n vertices, walked backwards.
    pub fn user_edge(&self, ring: Ring, edge: usize) -> usize {
        let n = self.ring(ring).len();
        if self.was_reversed(ring) {
            n - 1 - edge
        } else {
            edge
        }
    }

    /// The area of the ice (the outline's less the holes'), m².
    pub fn area(&self) -> f64 {
        0.5 * self.rings().map(|(_, r)| twice_signed_area(r)).sum::<f64>()
    }

    /// The length of all boundaries, the outline's and the holes', m.
    pub fn perimeter(&self) -> f64 {
        self.rings()
            .map(|(_, r)| {
                (0..r.len())
                    .map(|k| distance(r[k], r[(k + 1) % r.len()]))
                    .sum::<f64>()
            })
            .sum()
    }

    /// The centroid of the ice (holes excluded), m.
    pub fn centroid(&self) -> Point {
        // Moments of each signed ring about the outline's vertex 0, for precision.
        let o = self.outer[0];
        let (mut a2, mut mx, mut my) = (0.0, 0.0, 0.0);
        for (_, ring) in self.rings() {
            let n = ring.len();
            for k in 0..n {
                let p = [ring[k][0] - o[0], ring[k][1] - o[1]];
                let q = [ring[(k + 1) % n][0] - o[0], ring[(k + 1) % n][1] - o[1]];
                let cross = p[0] * q[1] - q[0] * p[1];
                a2 += cross;
                mx += (p[0] + q[0]) * cross;
                my += (p[1] + q[1]) * cross;
            }
        }
        [o[0] + mx / (3.0 * a2), o[1] + my / (3.0 * a2)]
    }

    /// Whether `p` lies in the ice: inside the outline and outside every hole. Points on a
    /// boundary may count either way; use [`Polygon::distance_to_boundary`] to find them.
    pub fn contains(&self, p: Point) -> bool {
        winding(&self.outer, p) != 0 && self.holes.iter().all(|h| winding(h, p) == 0)
    }

    /// The distance from `p` to the nearest boundary (outline or hole), m.
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        self.rings()
            .flat_map(|(_, r)| (0..r.len()).map(move |k| (r[k], r[(k + 1) % r.len()])))
            .map(|(a, b)| distance_to_segment(p, a, b))
            .fold(f64::INFINITY, f64::min)
    }

    /// The bounding box of the outline, `[[x_min, y_min], [x_max, y_max]]`, m.
    pub fn bounding_box(&self) -> [Point; 2] {
        let mut lo = self.outer[0];
        let mut hi = self.outer[0];
        for p in &self.outer {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        [lo, hi]
    }

    /// A polygon from GeoJSON: a `Polygon` geometry, a `Feature` whose geometry is one, or a
    /// `FeatureCollection` with exactly one `Polygon` feature (features of other geometry
    /// types are ignored). The first ring is the outline, the others holes; positions are
    /// taken as (x, y) in m (a projected coordinate system, not longitude and latitude), and
    /// a third coordinate (altitude) is ignored.
    pub fn from_geojson(value: &Value) -> Result<Polygon, GeometryError> {
        Polygon::from_geojson_feature(value).map(|(polygon, _)| polygon)
    }

    /// [`Polygon::from_geojson`], also returning the feature's `id` and `properties`.
    pub fn from_geojson_feature(value: &Value) -> Result<(Polygon, FeatureInfo), GeometryError> {
        let (geometry, info) = polygon_geometry(value)?;
        let rings = geometry
            .get("coordinates")
            .ok_or_else(|| geojson("the Polygon has no \"coordinates\""))?
            .as_array()
            .ok_or_else(|| geojson("the Polygon's \"coordinates\" is not an array of rings"))?;
        let mut parsed = Vec::with_capacity(rings.len());
        for (r, ring) in rings.iter().enumerate() {
            let name = if r == 0 {
                Ring::Outline
            } else {
                Ring::Hole(r - 1)
            };
            let positions = ring.as_array().ok_or_else(|| {
                geojson(format!("ring {r} ({name}) is not an array of positions"))
            })?;
            let mut points = Vec::with_capacity(positions.len());
            for (k, position) in positions.iter().enumerate() {
                let xy = position.as_array().and_then(|c| {
                    (c.len() >= 2).then(|| Some([c[0].as_f64()?, c[1].as_f64()?]))?
                });
                points.push(xy.ok_or_else(|| {
                    geojson(format!(
                        "ring {r} ({name}), position {k}: expected [x, y] numbers, found {position}"
                    ))
                })?);
            }
            parsed.push(points);
        }
        if parsed.is_empty() {
            return Err(geojson("the Polygon has no rings"));
        }
        let outer = parsed.remove(0);
        Ok((Polygon::new(outer, parsed)?, info))
    }
}

fn geojson(message: impl Into<String>) -> GeometryError {
    GeometryError::GeoJson(message.into())
}

fn type_of(value: &Value) -> Option<&str> {
    value.get("type").and_then(Value::as_str)
}

/// What a JSON value is, in words, for errors.
fn describe(value: &Value) -> String {
    match value {
        Value::Object(_) => match type_of(value) {
            Some("Feature") => match value.get("geometry") {
                Some(g) if g.is_object() => {
                    format!("a Feature whose geometry is {}", describe(g))
                }
                _ => "a Feature without a geometry".to_string(),
            },
            Some(t) => format!("a {t}"),
            None => "an object without a \"type\"".to_string(),
        },
        Value::Array(_) => "a JSON array".to_string(),
        Value::String(_) => "a JSON string".to_string(),
        Value::Number(_) => "a JSON number".to_string(),
        Value::Bool(_) => "a JSON boolean".to_string(),
        Value::Null => "null".to_string(),
    }
}

fn is_polygon_feature(value: &Value) -> bool {
    type_of(value) == Some("Feature") && value.get("geometry").and_then(type_of) == Some("Polygon")
}

/// The Polygon geometry in `value` and its feature's id and properties.
fn polygon_geometry(value: &Value) -> Result<(&Value, FeatureInfo), GeometryError> {
    let expected = "expected a Polygon geometry, a Feature holding one or a FeatureCollection \
                    with exactly one Polygon feature";
    let feature = match type_of(value) {
        Some("Polygon") => return Ok((value, FeatureInfo::default())),
        Some("Feature") if is_polygon_feature(value) => value,
        Some("FeatureCollection") => {
            let features = value
                .get("features")
                .and_then(Value::as_array)
                .ok_or_else(|| geojson("the FeatureCollection has no \"features\" array"))?;
            let polygons: Vec<&Value> = features.iter().filter(|f| is_polygon_feature(f)).collect();
            match polygons.as_slice() {
                [one] => *one,
                _ => {
                    let found: Vec<String> = features.iter().map(describe).collect();
                    return Err(geojson(format!(
                        "{expected}; found a FeatureCollection with {} Polygon features among \
                         {} ({})",
                        polygons.len(),
                        features.len(),
                        if found.is_empty() {
                            "none".to_string()
                        } else {
                            found.join(", ")
                        }
                    )));
                }
            }
        }
        _ => return Err(geojson(format!("{expected}; found {}", describe(value)))),
    };
    let info = FeatureInfo {
        id: feature.get("id").cloned(),
        properties: feature
            .get("properties")
            .and_then(Value::as_object)
            .cloned()
            .unwrap_or_default(),
    };
    Ok((&feature["geometry"], info))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn square(x0: f64, y0: f64, side: f64) -> Vec<Point> {
        vec![
            [x0, y0],
            [x0 + side, y0],
            [x0 + side, y0 + side],
            [x0, y0 + side],
        ]
    }

    fn refuse(outer: Vec<Point>, holes: Vec<Vec<Point>>) -> GeometryError {
        Polygon::new(outer, holes).expect_err("refused")
    }

    #[test]
    fn rings_are_normalised_and_numbered_as_given() {
        // The outline given clockwise with a closing point, the hole counter-clockwise.
        let mut cw: Vec<Point> = square(0.0, 0.0, 4.0).into_iter().rev().collect();
        cw.push(cw[0]);
        let p = Polygon::new(cw.clone(), vec![square(1.0, 1.0, 1.0)]).expect("valid");
        assert_eq!(p.outer().len(), 4);
        assert!(twice_signed_area(p.outer()) > 0.0);
        assert!(twice_signed_area(&p.holes()[0]) < 0.0);
        assert!(p.was_reversed(Ring::Outline) && p.was_reversed(Ring::Hole(0)));
        assert_eq!(p.outer()[0], cw[0]);
        // Stored edge j of the reversed outline is the caller's edge 3 − j, walked backwards.
        for j in 0..4 {
            let k = p.user_edge(Ring::Outline, j);
            assert_eq!(k, 3 - j);
            let (a, b) = (p.outer()[j], p.outer()[(j + 1) % 4]);
            assert_eq!((b, a), (cw[k], cw[(k + 1) % 4]));
        }
        // Given already normalised, nothing moves.
        let q = Polygon::new(square(0.0, 0.0, 4.0), vec![]).expect("valid");
        assert_eq!(q.outer(), square(0.0, 0.0, 4.0).as_slice());
        assert!(!q.was_reversed(Ring::Outline));
        assert_eq!(q.user_edge(Ring::Outline, 2), 2);
    }

    #[test]
    fn measures_of_a_square_with_a_hole() {
        let p = Polygon::new(square(0.0, 0.0, 4.0), vec![square(1.0, 1.0, 1.0)]).expect("valid");
        // Area and perimeter are exact in binary; the centroid is (2·16 − 1.5·1)/15 per axis,
        // to round-off.
        assert_eq!(p.area(), 15.0);
        assert_eq!(p.perimeter(), 20.0);
        let c = p.centroid();
        assert!((c[0] - 30.5 / 15.0).abs() < 1e-14, "{c:?}");
        assert!((c[0] - c[1]).abs() < 1e-15);
        assert!(p.contains([0.5, 0.5]));
        assert!(!p.contains([1.5, 1.5]), "inside the hole");
        assert!(!p.contains([5.0, 0.5]));
        assert_eq!(p.distance_to_boundary([1.5, 1.25]), 0.25);
        assert_eq!(p.distance_to_boundary([-3.0, 8.0]), 5.0);
        assert_eq!(p.bounding_box(), [[0.0, 0.0], [4.0, 4.0]]);
    }

    #[test]
    fn bad_rings_are_refused_naming_ring_and_index() {
        let mut nan = square(0.0, 0.0, 1.0);
        nan[2][0] = f64::INFINITY;
        assert!(matches!(
            refuse(nan, vec![]),
            GeometryError::NonFinite {
                ring: Ring::Outline,
                vertex: 2,
                ..
            }
        ));
        assert_eq!(
            refuse(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]], vec![]),
            GeometryError::TooFewPoints {
                ring: Ring::Outline,
                distinct: 2
            }
        );
        assert_eq!(
            refuse(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]], vec![]),
            GeometryError::ZeroLengthEdge {
                ring: Ring::Outline,
                edge: 1
            }
        );
        assert_eq!(
            refuse(vec![[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]], vec![]),
            GeometryError::ZeroArea {
                ring: Ring::Outline
            }
        );
        // A bow tie: edges 0 (0,0)–(2,2) and 2 (2,0)–(0,2) cross.
        let bow = vec![[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert_eq!(
            refuse(bow.clone(), vec![]),
            GeometryError::SelfIntersection {
                ring: Ring::Outline,
                edges: [0, 2]
            }
        );
        let e = refuse(square(0.0, 0.0, 10.0), vec![square(1.0, 1.0, 1.0), bow]);
        assert_eq!(
            e,
            GeometryError::SelfIntersection {
                ring: Ring::Hole(1),
                edges: [0, 2]
            }
        );
        assert_eq!(
            e.to_string(),
            "hole 1 intersects itself: edges 0 and 2 meet"
        );
        // A spike that runs back along its own edge: neighbours 0 and 1 overlap.
        let spike = vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(matches!(
            refuse(spike, vec![]),
            GeometryError::SelfIntersection { edges: [0, 1], .. }
        ));
        // A ring that visits a vertex twice touches itself there.
        let pinch = vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [1.0, 1.0],
        ];
        assert!(matches!(
            refuse(pinch, vec![]),
            GeometryError::SelfIntersection { .. }
        ));
    }

    #[test]
    fn bad_holes_are_refused() {
        let outline = square(0.0, 0.0, 10.0);
        // Crossing the outline: the hole's edge 0 runs from (8, 2) to (11, 2) and crosses
        // outline edge 1 (x = 10).
        assert_eq!(
            refuse(outline.clone(), vec![square(8.0, 2.0, 3.0)]),
            GeometryError::HoleCrossesOutline {
                hole: 0,
                hole_edge: 0,
                outline_edge: 1
            }
        );
        // Touching the outline from inside counts as meeting it.
        assert!(matches!(
            refuse(outline.clone(), vec![square(0.0, 2.0, 1.0)]),
            GeometryError::HoleCrossesOutline { hole: 0, .. }
        ));
        assert_eq!(
            refuse(outline.clone(), vec![square(20.0, 20.0, 1.0)]),
            GeometryError::HoleOutside {
                hole: 0,
                at: [20.0, 20.0]
            }
        );
        assert_eq!(
            refuse(
                outline.clone(),
                vec![
                    square(1.0, 1.0, 1.0),
                    square(4.0, 4.0, 2.0),
                    square(5.0, 5.0, 2.0)
                ]
            ),
            GeometryError::HolesCross {
                holes: [1, 2],
                edges: [1, 0]
            }
        );
        assert_eq!(
            refuse(outline, vec![square(2.0, 2.0, 5.0), square(3.0, 3.0, 1.0)]),
            GeometryError::HoleInHole { inner: 1, outer: 0 }
        );
    }

    #[test]
    fn geojson_polygon_feature_and_collection() {
        let coordinates = json!([
            [[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0], [0.0, 0.0]],
            [
                [1.0, 1.0, 7.0],
                [2.0, 1.0, 7.0],
                [2.0, 2.0, 7.0],
                [1.0, 2.0, 7.0]
            ]
        ]);
        let geometry = json!({"type": "Polygon", "coordinates": coordinates});
        let p = Polygon::from_geojson(&geometry).expect("a polygon");
        assert_eq!(p.area(), 15.0);
        assert!(p.was_reversed(Ring::Outline));
        let feature = json!({"type": "Feature", "id": "floe-7", "geometry": geometry,
                             "properties": {"thickness_m": 1.5}});
        let (q, info) = Polygon::from_geojson_feature(&feature).expect("a feature");
        assert_eq!(q, p);
        assert_eq!(info.id, Some(json!("floe-7")));
        assert_eq!(info.properties["thickness_m"], json!(1.5));
        let point =
            json!({"type": "Feature", "geometry": {"type": "Point", "coordinates": [1, 2]}});
        let collection = json!({"type": "FeatureCollection", "features": [point, feature]});
        assert_eq!(Polygon::from_geojson(&collection).expect("one polygon"), p);
    }

    #[test]
    fn geojson_other_shapes_are_refused_naming_what_was_found() {
        let message = |v: Value| Polygon::from_geojson(&v).expect_err("refused").to_string();
        let multi = json!({"type": "MultiPolygon", "coordinates": []});
        assert!(message(multi.clone()).ends_with("found a MultiPolygon"));
        let feature = json!({"type": "Feature", "geometry": multi, "properties": null});
        assert!(
            message(feature.clone()).ends_with("found a Feature whose geometry is a MultiPolygon")
        );
        let square = json!({"type": "Feature", "geometry": {"type": "Polygon",
            "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}});
        let two = json!({"type": "FeatureCollection", "features": [square, square, feature]});
        let m = message(two);
        assert!(m.contains("with 2 Polygon features among 3"), "{m}");
        assert!(message(json!([1, 2])).ends_with("found a JSON array"));
        let bad = json!({"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1]]]});
        assert!(message(bad).contains("ring 0 (outline), position 1"));
        // Geometric refusals come through unchanged.
        let line = json!({"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [2, 2]]]});
        assert_eq!(
            Polygon::from_geojson(&line),
            Err(GeometryError::ZeroArea {
                ring: Ring::Outline
            })
        );
    }
}
