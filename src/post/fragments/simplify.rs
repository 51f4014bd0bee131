//! The simplified outlines: which nodes Douglas–Peucker keeps on each chain between
//! junctions, once per chain, so that neighbours still fit.

use super::{distance, neighbour};
use crate::mesh::Mesh;

/// Which nodes the simplified outlines keep. The outline edges (floe boundary and interfaces
/// between fragments) form a graph; its junctions (nodes not of degree two, where three or
/// more fragments or the outside meet) and the corners of the floe's boundary are kept, and
/// each chain between them is simplified once by Douglas–Peucker within `tolerance`, so both
/// fragments either side see the same simplified chain. A closed chain without a junction
/// keeps its lowest node and the node farthest from it.
pub(super) fn simplified_nodes(mesh: &Mesh, label: &[usize], tolerance: f64) -> Vec<bool> {
    let nodes = mesh.nodes();
    let topology = mesh.topology();
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes.len()];
    for (t, &f) in label.iter().enumerate() {
        for k in 0..3 {
            let m = neighbour(mesh, t, k);
            if m.is_none_or(|m| label[m] != f && t < m) {
                let e = topology.triangle_edges[t][k];
                let [a, b] = topology.edges[e];
                adjacency[a].push((b, e));
                adjacency[b].push((a, e));
            }
        }
    }
    for list in &mut adjacency {
        list.sort_unstable();
    }
    let mut kept: Vec<bool> = adjacency
        .iter()
        .map(|a| !a.is_empty() && a.len() != 2)
        .collect();
    for ring in &topology.boundary_loops {
        for i in 0..ring.len() {
            let p = nodes[ring[(i + ring.len() - 1) % ring.len()]];
            let q = nodes[ring[i]];
            let r = nodes[ring[(i + 1) % ring.len()]];
            let (u, v) = ([q[0] - p[0], q[1] - p[1]], [r[0] - q[0], r[1] - q[1]]);
            let cross = u[0] * v[1] - u[1] * v[0];
            // Relative to the edge lengths, so that round-off in collinear nodes is no corner.
            if cross.abs() > 1e-9 * u[0].hypot(u[1]) * v[0].hypot(v[1]) {
                kept[ring[i]] = true;
            }
        }
    }
    let mut used = vec![false; topology.edges.len()];
    for closed in [false, true] {
        for start in 0..nodes.len() {
            if !closed && !kept[start] {
                continue;
            }
            for i in 0..adjacency[start].len() {
                let (mut at, e) = adjacency[start][i];
                if used[e] {
                    continue;
                }
                used[e] = true;
                let mut chain = vec![start, at];
                while at != start && !kept[at] {
                    let Some(&(next, e)) = adjacency[at].iter().find(|&&(_, e)| !used[e]) else {
                        break;
                    };
                    used[e] = true;
                    chain.push(next);
                    at = next;
                }
                if at == start {
                    // A closed chain: split it at the node farthest from its start.
                    kept[start] = true;
                    let far = (1..chain.len() - 1)
                        .max_by(|&a, &b| {
                            distance(nodes[start], nodes[chain[a]])
                                .total_cmp(&distance(nodes[start], nodes[chain[b]]))
                        })
                        .unwrap_or(0);
                    kept[chain[far]] = true;
                    douglas_peucker(nodes, &chain[..=far], tolerance, &mut kept);
                    douglas_peucker(nodes, &chain[far..], tolerance, &mut kept);
                    // A ring needs a third node to enclose area: the one farthest off the
                    // line from the start to the far node.
                    if chain.iter().filter(|&&n| kept[n]).count() < 4 {
                        let (a, b) = (nodes[start], nodes[chain[far]]);
                        let off = |n: usize| {
                            let p = nodes[n];
                            ((p[0] - a[0]) * (b[1] - a[1]) - (p[1] - a[1]) * (b[0] - a[0])).abs()
                        };
                        if let Some(&third) = chain[1..chain.len() - 1]
                            .iter()
                            .max_by(|&&m, &&n| off(m).total_cmp(&off(n)))
                        {
                            kept[third] = true;
                        }
                    }
                } else {
                    douglas_peucker(nodes, &chain, tolerance, &mut kept);
                }
            }
        }
    }
    kept
}

/// Marks in `kept` the nodes of `chain` that Douglas–Peucker keeps within `tolerance` (m);
/// the chain's ends are kept.
fn douglas_peucker(nodes: &[[f64; 2]], chain: &[usize], tolerance: f64, kept: &mut [bool]) {
    let (first, last) = (chain[0], chain[chain.len() - 1]);
    kept[first] = true;
    kept[last] = true;
    let mut stack = vec![(0, chain.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (a, b) = (nodes[chain[i]], nodes[chain[j]]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let length = dx.hypot(dy);
        let off = |p: [f64; 2]| {
            if length == 0.0 {
                distance(a, p)
            } else {
                ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / length
            }
        };
        let (far, d) = (i + 1..j)
            .map(|k| (k, off(nodes[chain[k]])))
            .fold((i, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        if d > tolerance {
            kept[chain[far]] = true;
            stack.push((i, far));
            stack.push((far, j));
        }
    }
}
