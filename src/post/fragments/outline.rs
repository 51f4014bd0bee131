//! The outlines of the fragments as rings of nodes ([`Outline`]) and the interfaces between
//! fragments as polylines between junctions or boundary ends.

use super::labels::UNSET;
use super::simplify::simplified_nodes;
use super::{Crack, directed_edge, neighbour, polyline_length};
use crate::mesh::Mesh;
use std::collections::BTreeMap;

/// The outlines of the fragments as node rings, and which nodes the simplification keeps.
pub(super) struct Outline {
    /// Per fragment, its rings of node indices (outer first, then holes).
    pub(super) rings: Vec<Vec<Vec<usize>>>,
    /// Per node, whether the (simplified) outlines and cracks keep it.
    kept: Vec<bool>,
}

impl Outline {
    pub(super) fn new(mesh: &Mesh, label: &[usize], tolerance: Option<f64>) -> Outline {
        let nodes = mesh.nodes();
        let count = label.iter().max().map_or(0, |&l| l + 1);
        // The directed boundary edges of each fragment, its triangles on their left.
        let mut out: Vec<BTreeMap<usize, Vec<usize>>> = vec![BTreeMap::new(); count];
        for (t, &f) in label.iter().enumerate() {
            for k in 0..3 {
                if neighbour(mesh, t, k).is_none_or(|m| label[m] != f) {
                    let (a, b) = directed_edge(mesh, t, k);
                    out[f].entry(a).or_default().push(b);
                }
            }
        }
        let rings = out.into_iter().map(|o| rings_of(nodes, o)).collect();
        let kept = match tolerance {
            None => vec![true; nodes.len()],
            Some(tolerance) => simplified_nodes(mesh, label, tolerance),
        };
        let mut outline = Outline { rings, kept };
        for fragment in &mut outline.rings {
            for ring in fragment.iter_mut() {
                ring.retain(|&n| outline.kept[n]);
            }
        }
        outline
    }

    /// The interfaces between fragments as polylines between junctions or boundary ends.
    pub(super) fn cracks(&self, mesh: &Mesh, label: &[usize]) -> Vec<Crack> {
        let nodes = mesh.nodes();
        let topology = mesh.topology();
        let mut on_boundary = vec![false; nodes.len()];
        for n in mesh.boundary_nodes() {
            on_boundary[n] = true;
        }
        // Interface edges: (edge, the two fragments); adjacency per node.
        let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes.len()];
        let mut pair = vec![[UNSET; 2]; topology.edges.len()];
        for (t, &f) in label.iter().enumerate() {
            for k in 0..3 {
                if let Some(m) = neighbour(mesh, t, k)
                    && label[m] != f
                    && t < m
                {
                    let e = topology.triangle_edges[t][k];
                    let [a, b] = topology.edges[e];
                    pair[e] = [f.min(label[m]), f.max(label[m])];
                    adjacency[a].push((b, e));
                    adjacency[b].push((a, e));
                }
            }
        }
        for list in &mut adjacency {
            list.sort_unstable();
        }
        let is_end = |n: usize| adjacency[n].len() != 2 || on_boundary[n];
        let mut used = vec![false; topology.edges.len()];
        let mut cracks = Vec::new();
        // Open chains from the ends first, then the closed loops from their lowest node.
        for closed in [false, true] {
            for start in 0..nodes.len() {
                if !closed && !is_end(start) {
                    continue;
                }
                for i in 0..adjacency[start].len() {
                    let (mut at, e) = adjacency[start][i];
                    if used[e] {
                        continue;
                    }
                    used[e] = true;
                    let fragments = pair[e];
                    let mut chain = vec![start, at];
                    while at != start && !is_end(at) {
                        let Some(&(next, e)) = adjacency[at].iter().find(|&&(_, e)| !used[e])
                        else {
                            break;
                        };
                        used[e] = true;
                        chain.push(next);
                        at = next;
                    }
                    let last = chain.len() - 1;
                    let points: Vec<[f64; 2]> = chain
                        .iter()
                        .enumerate()
                        .filter(|&(i, &n)| i == 0 || i == last || self.kept[n])
                        .map(|(_, &n)| nodes[n])
                        .collect();
                    cracks.push(crack(
                        points,
                        on_boundary[start] && on_boundary[at],
                        fragments,
                    ));
                }
            }
        }
        cracks
    }
}

pub(super) fn crack(points: Vec<[f64; 2]>, spans: bool, fragments: [usize; 2]) -> Crack {
    let (mut c, mut s) = (0.0, 0.0);
    for w in points.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let length = dx.hypot(dy);
        let angle = dy.atan2(dx);
        c += length * (2.0 * angle).cos();
        s += length * (2.0 * angle).sin();
    }
    let orientation_deg = (0.5 * s.atan2(c).to_degrees()).rem_euclid(180.0);
    Crack {
        length: polyline_length(&points, false),
        ends: [points[0], points[points.len() - 1]],
        spans,
        orientation_deg: if orientation_deg >= 180.0 {
            0.0
        } else {
            orientation_deg
        },
        fragments,
        points,
    }
}

/// Twice the signed area of a node ring (positive: counter-clockwise), m².
fn twice_ring_area(nodes: &[[f64; 2]], ring: &[usize]) -> f64 {
    (0..ring.len())
        .map(|i| {
            let (p, q) = (nodes[ring[i]], nodes[ring[(i + 1) % ring.len()]]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

/// Chains a fragment's directed boundary edges (`out[a]` lists the b of each edge a → b) into
/// rings. Where the fragment touches itself at a node, the walk takes the outgoing edge first
/// clockwise from the way it came in: the one bounding the same wedge of the fragment, so
/// every ring is simple (rings may touch) and holes come out as separate clockwise rings.
fn rings_of(nodes: &[[f64; 2]], mut out: BTreeMap<usize, Vec<usize>>) -> Vec<Vec<usize>> {
    let mut rings = Vec::new();
    while let Some((&start, _)) = out.iter().find(|(_, v)| !v.is_empty()) {
        let first = out
            .get_mut(&start)
            .and_then(Vec::pop)
            .expect("a remaining edge");
        let mut ring = vec![start];
        let (mut from, mut at) = (start, first);
        loop {
            let back = {
                let (p, q) = (nodes[at], nodes[from]);
                (q[1] - p[1]).atan2(q[0] - p[0])
            };
            let clockwise_from_back = |b: usize| {
                let q = nodes[b];
                let angle = (q[1] - nodes[at][1]).atan2(q[0] - nodes[at][0]);
                let turn = (back - angle).rem_euclid(std::f64::consts::TAU);
                if turn == 0.0 {
                    std::f64::consts::TAU
                } else {
                    turn
                }
            };
            let candidates = out.get(&at).map_or(&[][..], Vec::as_slice);
            let best = candidates
                .iter()
                .enumerate()
                .min_by(|a, b| clockwise_from_back(*a.1).total_cmp(&clockwise_from_back(*b.1)))
                .map(|(i, &b)| (i, b));
            let closes = at == start
                && best.is_none_or(|(_, b)| clockwise_from_back(first) <= clockwise_from_back(b));
            if closes {
                break;
            }
            let Some((i, next)) = best else { break };
            out.get_mut(&at).expect("edges at the node").swap_remove(i);
            ring.push(at);
            from = at;
            at = next;
        }
        rings.push(ring);
    }
    // Outer (counter-clockwise) rings by decreasing area, then the holes.
    let mut keyed: Vec<(f64, Vec<usize>)> = rings
        .into_iter()
        .map(|r| (twice_ring_area(nodes, &r), r))
        .collect();
    keyed.sort_by(|a, b| {
        (b.0 > 0.0)
            .cmp(&(a.0 > 0.0))
            .then(b.0.abs().total_cmp(&a.0.abs()))
    });
    keyed.into_iter().map(|(_, r)| r).collect()
}
