//! The prolongation from one level to the next finer one ([`Transfer`]: P1 interpolation on
//! the nested grids, and its transpose) and what its operator-dependent weights need
//! ([`EdgeTriangles`]).

use super::StructuredGrid;
use super::pattern::Pattern;
use crate::mesh::Diagonal;

/// The prolongation from one level to the next finer one, and its transpose.
#[derive(Debug, Clone)]
pub(super) struct Transfer {
    /// Per fine unknown: its (at most two) coarse unknowns and weights (weight 0: unused).
    pub(super) rows: Vec<([u32; 2], [f64; 2])>,
    /// Pᵀ in compressed rows: per coarse unknown, the fine unknowns it feeds.
    pub(super) transpose: Pattern,
    pub(super) transpose_weight: Vec<f64>,
    /// Per entry of `transpose`, the prolongation entry it mirrors: 2·(fine unknown) + slot.
    pub(super) transpose_source: Vec<u32>,
    /// Per fine unknown, its node.
    pub(super) row_node: Vec<u32>,
}

/// What the operator-dependent weights of one prolongation need (see [`Multigrid::update`]):
/// per fine node and parent slot, the fine triangles along the fine edge from the node to
/// that parent (midpoint nodes only), and per fine triangle the coarse one that holds it.
///
/// [`Multigrid::update`]: super::Multigrid::update
#[derive(Debug, Clone)]
pub(super) struct EdgeTriangles {
    /// Triangles of (node n, slot k) at `triangles[ptr[2n + k]..ptr[2n + k + 1]]`.
    pub(super) ptr: Vec<usize>,
    pub(super) triangles: Vec<u32>,
    pub(super) parent_triangle: Vec<u32>,
}

impl EdgeTriangles {
    pub(super) fn new(grid: &StructuredGrid) -> EdgeTriangles {
        let coarse = grid.coarse();
        let mut terms: Vec<(usize, u32)> = Vec::new();
        let mut parent_triangle = Vec::with_capacity(2 * grid.nx * grid.ny);
        for (t, nodes) in grid.triangles().enumerate() {
            for e in 0..3 {
                let (p, q) = (nodes[e], nodes[(e + 1) % 3]);
                for (m, other) in [(p, q), (q, p)] {
                    let (parents, weights) = grid.parents(m);
                    if weights[1] == 0.0 {
                        continue;
                    }
                    for (slot, &parent) in parents.iter().enumerate() {
                        let (ci, cj) = (parent % (coarse.nx + 1), parent / (coarse.nx + 1));
                        if grid.node(2 * ci, 2 * cj) == other {
                            terms.push((2 * m + slot, t as u32));
                        }
                    }
                }
            }
            // The coarse triangle holding this one holds its centroid.
            let centroid = nodes.iter().fold([0.0, 0.0], |c, &n| {
                let (i, j) = (n % (grid.nx + 1), n / (grid.nx + 1));
                [c[0] + i as f64 / 6.0, c[1] + j as f64 / 6.0]
            });
            let (ci, cj) = (centroid[0].floor(), centroid[1].floor());
            let (x, y) = (centroid[0] - ci, centroid[1] - cj);
            let upper = match grid.diagonal {
                Diagonal::Right => y > x,
                Diagonal::Left => x + y > 1.0,
            };
            let square = cj as usize * coarse.nx + ci as usize;
            parent_triangle.push((2 * square + usize::from(upper)) as u32);
        }
        terms.sort_unstable();
        let slots = 2 * grid.node_count();
        let mut ptr = vec![0; slots + 1];
        for &(k, _) in &terms {
            ptr[k + 1] += 1;
        }
        for k in 0..slots {
            ptr[k + 1] += ptr[k];
        }
        EdgeTriangles {
            ptr,
            triangles: terms.into_iter().map(|(_, t)| t).collect(),
            parent_triangle,
        }
    }

    /// The mean coefficient of the triangles along the edge from `node` to its parent
    /// `slot`.
    pub(super) fn mean(&self, node: usize, slot: usize, coefficients: &[f64]) -> f64 {
        let list = &self.triangles[self.ptr[2 * node + slot]..self.ptr[2 * node + slot + 1]];
        list.iter().map(|&t| coefficients[t as usize]).sum::<f64>() / list.len() as f64
    }
}

/// The prolongation from the coarse grid of `grid` to the unknowns `free` (dofs of `grid`),
/// and the coarse level's unknowns: the coarse dofs that feed at least one free fine dof
/// (a coarse dof that feeds only fixed ones has a zero column and is dropped).
pub(super) fn prolongation(grid: &StructuredGrid, free: &[usize]) -> (Transfer, Vec<usize>) {
    let coarse_dofs = 2 * grid.coarse().node_count();
    let mut used = vec![false; coarse_dofs];
    let parents: Vec<([usize; 2], [f64; 2])> = free
        .iter()
        .map(|&dof| {
            let (nodes, weights) = grid.parents(dof / 2);
            let component = dof % 2;
            let dofs = [
                2 * nodes[0] + component,
                if weights[1] > 0.0 {
                    2 * nodes[1] + component
                } else {
                    usize::MAX
                },
            ];
            for (&d, &w) in dofs.iter().zip(&weights) {
                if w > 0.0 {
                    used[d] = true;
                }
            }
            (dofs, weights)
        })
        .collect();
    let mut index = vec![u32::MAX; coarse_dofs];
    let mut coarse_free = Vec::new();
    for (d, &u) in used.iter().enumerate() {
        if u {
            index[d] = coarse_free.len() as u32;
            coarse_free.push(d);
        }
    }
    let rows: Vec<([u32; 2], [f64; 2])> = parents
        .iter()
        .map(|(dofs, weights)| {
            let second = if weights[1] > 0.0 { index[dofs[1]] } else { 0 };
            ([index[dofs[0]], second], *weights)
        })
        .collect();
    let nc = coarse_free.len();
    let mut count = vec![0usize; nc];
    for (cols, weights) in &rows {
        for (&c, &w) in cols.iter().zip(weights) {
            if w > 0.0 {
                count[c as usize] += 1;
            }
        }
    }
    let mut ptr = Vec::with_capacity(nc + 1);
    ptr.push(0);
    for c in &count {
        ptr.push(ptr[ptr.len() - 1] + c);
    }
    let mut next = ptr[..nc].to_vec();
    let mut col = vec![0u32; ptr[nc]];
    let mut transpose_weight = vec![0.0; ptr[nc]];
    let mut transpose_source = vec![0u32; ptr[nc]];
    for (f, (cols, weights)) in rows.iter().enumerate() {
        for (slot, (&c, &w)) in cols.iter().zip(weights).enumerate() {
            if w > 0.0 {
                let k = next[c as usize];
                col[k] = f as u32;
                transpose_weight[k] = w;
                transpose_source[k] = (2 * f + slot) as u32;
                next[c as usize] += 1;
            }
        }
    }
    (
        Transfer {
            rows,
            transpose: Pattern { ptr, col },
            transpose_weight,
            transpose_source,
            row_node: free.iter().map(|&d| (d / 2) as u32).collect(),
        },
        coarse_free,
    )
}
