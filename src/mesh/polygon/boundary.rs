//! The boundary before triangulating: each polygon edge split to the size field, and the
//! guard points outside the ice that keep spade able to split slanted boundary edges.

use super::{MeshOptions, length, xy};
use crate::geometry::{Point, Polygon};
use spade::Point2;

/// The points at which the edge from `a` to `b` is split (excluding both ends), so that each
/// piece is at most the smallest h over it: equal pieces of at most `cell_size` where h is
/// `cell_size` all along the edge; else steps, each the h at the point's zone distance less
/// the point's own h (a lower bound of h within that reach, as d changes by at most 1 per
/// metre), with a short last piece merged by moving the last point half way to `b`.
pub(super) fn boundary_splits(a: Point, b: Point, options: &MeshOptions) -> Vec<Point> {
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
pub(super) fn guard_points(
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
