//! The sparse patterns of the levels: compressed rows of both triangles ([`Pattern`]), the
//! nodal blocks of the smoother ([`LevelPattern`]), and the pattern of a Galerkin product.

use super::transfer::Transfer;

/// A sparse matrix pattern in compressed rows (both triangles of a symmetric matrix).
#[derive(Debug, Clone)]
pub(super) struct Pattern {
    pub(super) ptr: Vec<usize>,
    pub(super) col: Vec<u32>,
}

impl Pattern {
    pub(super) fn rows(&self) -> usize {
        self.ptr.len() - 1
    }

    pub(super) fn row(&self, r: usize) -> std::ops::Range<usize> {
        self.ptr[r]..self.ptr[r + 1]
    }
}

/// The part of one level that the mesh and the Dirichlet set fix.
#[derive(Debug, Clone)]
pub(super) struct LevelPattern {
    pub(super) matrix: Pattern,
    /// Unknowns `[blocks[b], blocks[b + 1])` are the free components of one node.
    pub(super) blocks: Vec<usize>,
}

/// The full (both triangles) compressed-row pattern of a symmetric matrix stored by its
/// lower triangle in compressed columns, and per stored entry its two positions in it.
pub(super) fn full_pattern(col_ptr: &[usize], row_idx: &[usize]) -> (Pattern, Vec<[u32; 2]>) {
    let n = col_ptr.len() - 1;
    let mut count = vec![0usize; n];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            count[r] += 1;
            if r != c {
                count[c] += 1;
            }
        }
    }
    let mut ptr = Vec::with_capacity(n + 1);
    ptr.push(0);
    for c in &count {
        ptr.push(ptr[ptr.len() - 1] + c);
    }
    // Filling column by column leaves every row's columns increasing: row x receives the
    // columns c < x first (from the columns before x), then its own column's rows ≥ x.
    let mut next = ptr[..n].to_vec();
    let mut col = vec![0u32; ptr[n]];
    let mut positions = Vec::with_capacity(row_idx.len());
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            let a = next[r];
            col[a] = c as u32;
            next[r] += 1;
            let b = if r != c {
                let b = next[c];
                col[b] = r as u32;
                next[c] += 1;
                b
            } else {
                a
            };
            positions.push([a as u32, b as u32]);
        }
    }
    (Pattern { ptr, col }, positions)
}

/// The nodal blocks of a level whose unknowns are the dofs `free` (2·node + component,
/// increasing): consecutive unknowns of one node form a block.
pub(super) fn node_blocks(free: &[usize]) -> Vec<usize> {
    let mut blocks = vec![0];
    for k in 1..free.len() {
        if free[k] / 2 != free[k - 1] / 2 {
            blocks.push(k);
        }
    }
    blocks.push(free.len());
    blocks
}

/// The pattern of Pᵀ A P for A of pattern `fine` (rows increasing in each row).
pub(super) fn galerkin_pattern(fine: &Pattern, transfer: &Transfer) -> Pattern {
    let nc = transfer.transpose.rows();
    let mut marker = vec![usize::MAX; nc];
    let mut ptr = Vec::with_capacity(nc + 1);
    let mut col: Vec<u32> = Vec::new();
    ptr.push(0);
    for row in 0..nc {
        let start = col.len();
        for k in transfer.transpose.row(row) {
            let i = transfer.transpose.col[k] as usize;
            for a in fine.row(i) {
                let (cols, weights) = &transfer.rows[fine.col[a] as usize];
                for (&c, &w) in cols.iter().zip(weights) {
                    if w > 0.0 && marker[c as usize] != row {
                        marker[c as usize] = row;
                        col.push(c);
                    }
                }
            }
        }
        col[start..].sort_unstable();
        ptr.push(col.len());
    }
    Pattern { ptr, col }
}
