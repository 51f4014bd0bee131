//! Geometric multigrid for the elasticity system on the paper's structured mesh (docs/model.md,
//! Multigrid): a preconditioner whose cost does not depend on how much the degradation
//! s² + η has changed, so that it stays good in a breaking step where s changes every
//! iteration.
//!
//! The n_x × n_y mesh of [`Mesh::rectangle`] with both counts even contains the
//! (n_x/2) × (n_y/2) mesh with the same diagonal exactly (each coarse triangle is four fine
//! ones), so P1 interpolation from the coarse to the fine mesh is exact: a fine node on a
//! coarse node copies it, a fine node at the midpoint of a coarse edge (horizontal, vertical
//! or diagonal) takes the mean of the edge's ends, for both components. The prolongation P
//! has that pattern; its midpoint weights follow the degradation ([`Multigrid::update`]),
//! and are the P1 halves wherever s is uniform. The coarse operators are the Galerkin
//! products Pᵀ A P, so they carry s² + η exactly; coarsening goes on while both counts are
//! even and the level has more than [`COARSEST_UNKNOWNS`] unknowns, and the coarsest level
//! is solved by a sparse Cholesky factorisation. The smoother is nodal (2 × 2 block)
//! symmetric Gauss–Seidel: a forward sweep before the coarse correction and a backward sweep
//! after it, so that one V-cycle is a symmetric positive definite operator that may
//! precondition conjugate gradients.
//!
//! [`Hierarchy`] is the part fixed by the mesh and the Dirichlet set (the prolongations'
//! patterns, the patterns of the Galerkin products, the coarsest symbolic factorisation): it
//! is built once and may be shared by every system on the same mesh. [`Multigrid`] holds the
//! numbers of one matrix ([`Multigrid::update`]: the prolongation weights, the level
//! matrices, the inverse nodal blocks, the coarsest numeric factor) and the work vectors of
//! the cycle, so that refilling it and cycling allocate nothing.

use crate::fem::dofs::DofMap;
use crate::linalg::{LinalgError, Precondition, SpdSystem};
use crate::mesh::{Diagonal, Mesh};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// Coarsening stops at a level with at most this many unknowns (about a 30 × 30 mesh), small
/// enough for its sparse Cholesky factor to cost little beside the finer levels' sweeps
/// (the 200 × 200 mesh coarsens to 25 × 25, the 1000 × 1000 one stops at 125 × 125, odd).
pub const COARSEST_UNKNOWNS: usize = 2000;

/// The counts and the diagonal of a mesh made by [`Mesh::rectangle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StructuredGrid {
    pub nx: usize,
    pub ny: usize,
    pub diagonal: Diagonal,
}

impl StructuredGrid {
    /// The grid of `mesh` when it is a structured rectangle: node (i, j) at index
    /// j·(n_x+1) + i on a uniform grid, and the triangles [`Mesh::rectangle`] makes with
    /// one of the diagonals, in its order; `None` for any other mesh.
    pub fn of(mesh: &Mesh) -> Option<StructuredGrid> {
        let nodes = mesh.nodes();
        let y0 = nodes.first()?[1];
        let nx = nodes
            .iter()
            .take_while(|x| x[1] == y0)
            .count()
            .checked_sub(1)?;
        if nx == 0 || !nodes.len().is_multiple_of(nx + 1) {
            return None;
        }
        let ny = nodes.len() / (nx + 1) - 1;
        if ny == 0 {
            return None;
        }
        let (x0, x1) = (nodes[0][0], nodes[nx][0]);
        let y1 = nodes[ny * (nx + 1)][1];
        // Coordinates to round-off of the rectangle's size.
        let tolerance = 1e-9 * (x1 - x0).abs().max((y1 - y0).abs());
        for j in 0..=ny {
            for i in 0..=nx {
                let x = nodes[j * (nx + 1) + i];
                let expected = [
                    x0 + (x1 - x0) * i as f64 / nx as f64,
                    y0 + (y1 - y0) * j as f64 / ny as f64,
                ];
                if (x[0] - expected[0]).abs() > tolerance || (x[1] - expected[1]).abs() > tolerance
                {
                    return None;
                }
            }
        }
        [Diagonal::Right, Diagonal::Left]
            .into_iter()
            .map(|diagonal| StructuredGrid { nx, ny, diagonal })
            .find(|grid| grid.triangles().eq(mesh.triangles().iter().copied()))
    }

    /// Whether the grid has a coarser one nested in it (both counts even).
    pub fn coarsens(&self) -> bool {
        self.nx.is_multiple_of(2) && self.ny.is_multiple_of(2)
    }

    /// The nested grid with half the squares each way.
    fn coarse(&self) -> StructuredGrid {
        StructuredGrid {
            nx: self.nx / 2,
            ny: self.ny / 2,
            diagonal: self.diagonal,
        }
    }

    fn node(&self, i: usize, j: usize) -> usize {
        j * (self.nx + 1) + i
    }

    fn node_count(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }

    /// The triangles of [`Mesh::rectangle`] for this grid, in its order.
    fn triangles(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        (0..self.ny).flat_map(move |j| {
            (0..self.nx).flat_map(move |i| {
                let (a, b, c, d) = (
                    self.node(i, j),
                    self.node(i + 1, j),
                    self.node(i + 1, j + 1),
                    self.node(i, j + 1),
                );
                match self.diagonal {
                    Diagonal::Right => [[a, b, c], [a, c, d]],
                    Diagonal::Left => [[a, b, d], [b, c, d]],
                }
            })
        })
    }

    /// The coarse nodes whose P1 interpolation gives the value at fine node `n` (this grid
    /// fine, [`StructuredGrid::coarse`] coarse), each with its weight.
    fn parents(&self, n: usize) -> ([usize; 2], [f64; 2]) {
        let coarse = self.coarse();
        let (i, j) = (n % (self.nx + 1), n / (self.nx + 1));
        let (ci, cj) = (i / 2, j / 2);
        match (i % 2, j % 2) {
            (0, 0) => ([coarse.node(ci, cj), usize::MAX], [1.0, 0.0]),
            (1, 0) => ([coarse.node(ci, cj), coarse.node(ci + 1, cj)], [0.5, 0.5]),
            (0, _) => ([coarse.node(ci, cj), coarse.node(ci, cj + 1)], [0.5, 0.5]),
            // The centre of a coarse square: the midpoint of its diagonal.
            _ => match self.diagonal {
                Diagonal::Right => (
                    [coarse.node(ci, cj), coarse.node(ci + 1, cj + 1)],
                    [0.5, 0.5],
                ),
                Diagonal::Left => (
                    [coarse.node(ci, cj + 1), coarse.node(ci + 1, cj)],
                    [0.5, 0.5],
                ),
            },
        }
    }
}

/// The multigrid preconditioner cannot be built for a system.
#[derive(Debug, thiserror::Error)]
pub enum MultigridError {
    #[error(
        "multigrid needs the structured rectangle mesh (mesh.kind = \"structured\") with even mesh.nx and mesh.ny"
    )]
    NoHierarchy,
    #[error(transparent)]
    Linalg(#[from] LinalgError),
}

/// A sparse matrix pattern in compressed rows (both triangles of a symmetric matrix).
#[derive(Debug, Clone)]
struct Pattern {
    ptr: Vec<usize>,
    col: Vec<u32>,
}

impl Pattern {
    fn rows(&self) -> usize {
        self.ptr.len() - 1
    }

    fn row(&self, r: usize) -> std::ops::Range<usize> {
        self.ptr[r]..self.ptr[r + 1]
    }
}

/// The prolongation from one level to the next finer one, and its transpose.
#[derive(Debug, Clone)]
struct Transfer {
    /// Per fine unknown: its (at most two) coarse unknowns and weights (weight 0: unused).
    rows: Vec<([u32; 2], [f64; 2])>,
    /// Pᵀ in compressed rows: per coarse unknown, the fine unknowns it feeds.
    transpose: Pattern,
    transpose_weight: Vec<f64>,
    /// Per entry of `transpose`, the prolongation entry it mirrors: 2·(fine unknown) + slot.
    transpose_source: Vec<u32>,
    /// Per fine unknown, its node.
    row_node: Vec<u32>,
}

/// What the operator-dependent weights of one prolongation need (see [`Multigrid::update`]):
/// per fine node and parent slot, the fine triangles along the fine edge from the node to
/// that parent (midpoint nodes only), and per fine triangle the coarse one that holds it.
#[derive(Debug, Clone)]
struct EdgeTriangles {
    /// Triangles of (node n, slot k) at `triangles[ptr[2n + k]..ptr[2n + k + 1]]`.
    ptr: Vec<usize>,
    triangles: Vec<u32>,
    parent_triangle: Vec<u32>,
}

impl EdgeTriangles {
    fn new(grid: &StructuredGrid) -> EdgeTriangles {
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
    fn mean(&self, node: usize, slot: usize, coefficients: &[f64]) -> f64 {
        let list = &self.triangles[self.ptr[2 * node + slot]..self.ptr[2 * node + slot + 1]];
        list.iter().map(|&t| coefficients[t as usize]).sum::<f64>() / list.len() as f64
    }
}

/// The part of one level that the mesh and the Dirichlet set fix.
#[derive(Debug, Clone)]
struct LevelPattern {
    matrix: Pattern,
    /// Unknowns [blocks[b], blocks[b + 1]) are the free components of one node.
    blocks: Vec<usize>,
}

/// The mesh part of the multigrid hierarchy (see the module doc): built once per mesh and
/// Dirichlet set, shared by the [`Multigrid`]s of every matrix on it.
pub struct Hierarchy {
    /// Level 0 is the fine system, the last level the coarsest.
    levels: Vec<LevelPattern>,
    /// `transfers[l]` prolongs from level l + 1 to level l.
    transfers: Vec<Transfer>,
    /// The grid of each level but the coarsest, and what its prolongation's weights need.
    grids: Vec<StructuredGrid>,
    edges: Vec<EdgeTriangles>,
    /// Per stored entry of the fine system's lower triangle, its two positions in level 0's
    /// full pattern (the same for a diagonal entry).
    fine_positions: Vec<[u32; 2]>,
    /// The coarsest matrix's lower triangle in compressed columns, and per entry its
    /// position in the coarsest level's full pattern.
    coarse_col_ptr: Vec<usize>,
    coarse_row_idx: Vec<usize>,
    coarse_positions: Vec<usize>,
    coarse_symbolic: SymbolicCholesky<usize>,
}

impl Hierarchy {
    /// The hierarchy of the elasticity system `system` (2 dofs per node, numbered by `dofs`)
    /// on `mesh`; [`MultigridError::NoHierarchy`] unless the mesh is a structured rectangle
    /// that coarsens at least once.
    pub fn new(
        mesh: &Mesh,
        dofs: &DofMap,
        system: &SpdSystem,
    ) -> Result<Hierarchy, MultigridError> {
        let grid = StructuredGrid::of(mesh).ok_or(MultigridError::NoHierarchy)?;
        if !grid.coarsens() {
            return Err(MultigridError::NoHierarchy);
        }
        let (col_ptr, row_idx) = system.lower_pattern();
        let (fine, fine_positions) = full_pattern(col_ptr, row_idx);
        let mut free: Vec<usize> = dofs.free_dofs().to_vec();
        let mut levels = vec![LevelPattern {
            blocks: node_blocks(&free),
            matrix: fine,
        }];
        let mut transfers = Vec::new();
        let mut grids = Vec::new();
        let mut grid = grid;
        while grid.coarsens() && (free.len() > COARSEST_UNKNOWNS || transfers.is_empty()) {
            // At least one coarsening, even on a mesh the size rule would not coarsen, so
            // that the option means what it says on any mesh that has a hierarchy.
            grids.push(grid);
            let (transfer, coarse_free) = prolongation(&grid, &free);
            let coarse = galerkin_pattern(&levels[levels.len() - 1].matrix, &transfer);
            levels.push(LevelPattern {
                blocks: node_blocks(&coarse_free),
                matrix: coarse,
            });
            transfers.push(transfer);
            free = coarse_free;
            grid = grid.coarse();
        }
        let coarsest = &levels[levels.len() - 1].matrix;
        let n = coarsest.rows();
        let mut coarse_col_ptr = Vec::with_capacity(n + 1);
        let mut coarse_row_idx = Vec::new();
        let mut coarse_positions = Vec::new();
        coarse_col_ptr.push(0);
        for c in 0..n {
            // The lower triangle's column c is the full row c from its diagonal on.
            for k in coarsest.row(c) {
                let r = coarsest.col[k] as usize;
                if r >= c {
                    coarse_row_idx.push(r);
                    coarse_positions.push(k);
                }
            }
            coarse_col_ptr.push(coarse_row_idx.len());
        }
        let pattern =
            SymbolicSparseColMatRef::new_checked(n, n, &coarse_col_ptr, None, &coarse_row_idx);
        let coarse_symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| LinalgError::Symbolic("coarsest multigrid", format!("{e:?}")))?;
        Ok(Hierarchy {
            levels,
            transfers,
            edges: grids.iter().map(EdgeTriangles::new).collect(),
            grids,
            fine_positions,
            coarse_col_ptr,
            coarse_row_idx,
            coarse_positions,
            coarse_symbolic,
        })
    }

    /// The finest level's grid.
    pub fn grid(&self) -> StructuredGrid {
        self.grids[0]
    }

    /// Unknowns per level, finest first.
    pub fn level_sizes(&self) -> Vec<usize> {
        self.levels.iter().map(|l| l.matrix.rows()).collect()
    }
}

/// The full (both triangles) compressed-row pattern of a symmetric matrix stored by its
/// lower triangle in compressed columns, and per stored entry its two positions in it.
fn full_pattern(col_ptr: &[usize], row_idx: &[usize]) -> (Pattern, Vec<[u32; 2]>) {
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
fn node_blocks(free: &[usize]) -> Vec<usize> {
    let mut blocks = vec![0];
    for k in 1..free.len() {
        if free[k] / 2 != free[k - 1] / 2 {
            blocks.push(k);
        }
    }
    blocks.push(free.len());
    blocks
}

/// The prolongation from the coarse grid of `grid` to the unknowns `free` (dofs of `grid`),
/// and the coarse level's unknowns: the coarse dofs that feed at least one free fine dof
/// (a coarse dof that feeds only fixed ones has a zero column and is dropped).
fn prolongation(grid: &StructuredGrid, free: &[usize]) -> (Transfer, Vec<usize>) {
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

/// The pattern of Pᵀ A P for A of pattern `fine` (rows increasing in each row).
fn galerkin_pattern(fine: &Pattern, transfer: &Transfer) -> Pattern {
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

/// The numbers of one level: the matrix values (in the level's pattern), the inverse nodal
/// blocks of the smoother and the vectors of the cycle.
struct LevelValues {
    values: Vec<f64>,
    /// Per nodal block, its inverse (row-major 2 × 2; a 1 × 1 block in entry 0).
    inverse_blocks: Vec<[f64; 4]>,
    /// The right-hand side, the iterate and the residual of this level in the cycle.
    b: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
}

/// The multigrid V-cycle of one matrix on a [`Hierarchy`] (see the module doc).
pub struct Multigrid {
    hierarchy: Arc<Hierarchy>,
    levels: Vec<LevelValues>,
    /// Per level but the coarsest: the degradation coefficient of each triangle.
    coefficients: Vec<Vec<f64>>,
    /// Per prolongation: the weights of each fine unknown's parents, and of Pᵀ's entries.
    row_weights: Vec<Vec<[f64; 2]>>,
    transpose_weights: Vec<Vec<f64>>,
    /// Per coarse unknown, its position in the row being formed (Galerkin products).
    row_position: Vec<usize>,
    coarse_values: Vec<f64>,
    coarse_factor: Vec<f64>,
    coarse_workspace: MemBuffer,
}

impl Multigrid {
    /// The buffers of a cycle on `hierarchy`, to fill with [`Multigrid::update`].
    pub fn new(hierarchy: Arc<Hierarchy>) -> Multigrid {
        let levels = hierarchy
            .levels
            .iter()
            .map(|l| {
                let n = l.matrix.rows();
                LevelValues {
                    values: vec![0.0; l.matrix.col.len()],
                    inverse_blocks: vec![[0.0; 4]; l.blocks.len() - 1],
                    b: vec![0.0; n],
                    x: vec![0.0; n],
                    r: vec![0.0; n],
                }
            })
            .collect();
        let widest = hierarchy
            .levels
            .iter()
            .map(|l| l.matrix.rows())
            .max()
            .unwrap_or(0);
        let symbolic = &hierarchy.coarse_symbolic;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        Multigrid {
            levels,
            coefficients: hierarchy
                .grids
                .iter()
                .map(|g| vec![0.0; 2 * g.nx * g.ny])
                .collect(),
            row_weights: hierarchy
                .transfers
                .iter()
                .map(|t| t.rows.iter().map(|r| r.1).collect())
                .collect(),
            transpose_weights: hierarchy
                .transfers
                .iter()
                .map(|t| t.transpose_weight.clone())
                .collect(),
            row_position: vec![0; widest],
            coarse_values: vec![0.0; hierarchy.coarse_row_idx.len()],
            coarse_factor: vec![0.0; symbolic.len_val()],
            coarse_workspace: MemBuffer::new(req),
            hierarchy,
        }
    }

    /// The hierarchy the cycle runs on.
    pub fn hierarchy(&self) -> &Arc<Hierarchy> {
        &self.hierarchy
    }

    /// The numeric setup for the values of `system` (the matrix of the hierarchy's
    /// pattern) with the nodal phase field `s` and residual stiffness `eta` it was
    /// assembled with: the prolongations' weights, the Galerkin products level by level,
    /// the inverse nodal blocks and the coarsest factorisation.
    ///
    /// The weights follow the degradation (operator-dependent interpolation, as black-box
    /// multigrid does for jumping coefficients): a fine node at the midpoint of a coarse
    /// edge takes its ends with weights proportional to the mean coefficient ∫(s²+η)/|t| of
    /// the fine triangles along its fine edge to each end, so that across a crack band it
    /// follows the side it is joined to; where the coefficient is the same on both sides
    /// (an intact floe) the weights are ½ and P is the P1 interpolation. A coarse
    /// triangle's coefficient is the harmonic mean of its four children's (a crack through
    /// any of them weakens it).
    pub fn update(&mut self, system: &SpdSystem, s: &[f64], eta: f64) -> Result<(), LinalgError> {
        let h = &*self.hierarchy;
        let fine = &mut self.levels[0].values;
        for (&v, &[a, b]) in system.values().iter().zip(&h.fine_positions) {
            fine[a as usize] = v;
            fine[b as usize] = v;
        }
        for (c, nodes) in self.coefficients[0].iter_mut().zip(h.grids[0].triangles()) {
            let [a, b, d] = nodes.map(|n| s[n]);
            *c = (a * a + b * b + d * d + a * b + a * d + b * d) / 6.0 + eta;
        }
        for l in 0..h.transfers.len() {
            let (transfer, edges) = (&h.transfers[l], &h.edges[l]);
            let coefficients = &self.coefficients[l];
            for (k, w) in self.row_weights[l].iter_mut().enumerate() {
                if transfer.rows[k].1[1] > 0.0 {
                    let node = transfer.row_node[k] as usize;
                    let (c0, c1) = (
                        edges.mean(node, 0, coefficients),
                        edges.mean(node, 1, coefficients),
                    );
                    *w = [c0 / (c0 + c1), c1 / (c0 + c1)];
                }
            }
            for (w, &source) in self.transpose_weights[l]
                .iter_mut()
                .zip(&transfer.transpose_source)
            {
                *w = self.row_weights[l][source as usize / 2][source as usize % 2];
            }
            if l + 1 < h.grids.len() {
                let (done, rest) = self.coefficients.split_at_mut(l + 1);
                let coarse = &mut rest[0];
                coarse.iter_mut().for_each(|c| *c = 0.0);
                for (&c, &parent) in done[l].iter().zip(&edges.parent_triangle) {
                    coarse[parent as usize] += 0.25 / c;
                }
                coarse.iter_mut().for_each(|c| *c = 1.0 / *c);
            }
            let (done, rest) = self.levels.split_at_mut(l + 1);
            galerkin_values(
                &h.levels[l].matrix,
                &done[l].values,
                transfer,
                &self.row_weights[l],
                &self.transpose_weights[l],
                &h.levels[l + 1].matrix,
                &mut rest[0].values,
                &mut self.row_position,
            );
        }
        for (pattern, level) in h.levels.iter().zip(&mut self.levels) {
            invert_blocks(pattern, level)?;
        }
        let coarsest = &self.levels[h.levels.len() - 1].values;
        for (v, &k) in self.coarse_values.iter_mut().zip(&h.coarse_positions) {
            *v = coarsest[k];
        }
        if !self.coarse_values.iter().all(|v| v.is_finite()) {
            return Err(LinalgError::NotFinite("coarsest multigrid"));
        }
        let n = h.coarse_col_ptr.len() - 1;
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &h.coarse_col_ptr, None, &h.coarse_row_idx),
            &self.coarse_values,
        );
        h.coarse_symbolic
            .factorize_numeric_llt(
                &mut self.coarse_factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.coarse_workspace),
                Default::default(),
            )
            .map_err(|_| LinalgError::NotPositiveDefinite("coarsest multigrid"))?;
        Ok(())
    }

    /// One V-cycle on level `l` for the right-hand side in `levels[l].b`, from x = 0, the
    /// result in `levels[l].x`.
    fn cycle(&mut self, l: usize) {
        let h = Arc::clone(&self.hierarchy);
        if l + 1 == h.levels.len() {
            let level = &mut self.levels[l];
            level.x.copy_from_slice(&level.b);
            let llt = LltRef::new(&h.coarse_symbolic, &self.coarse_factor);
            let n = level.x.len();
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut level.x, n, 1),
                Par::Seq,
                MemStack::new(&mut self.coarse_workspace),
            );
            return;
        }
        let pattern = &h.levels[l];
        let transfer = &h.transfers[l];
        {
            let level = &mut self.levels[l];
            level.x.iter_mut().for_each(|v| *v = 0.0);
            gauss_seidel(pattern, level, false);
            residual(&pattern.matrix, level);
        }
        let (fine, coarse) = self.levels.split_at_mut(l + 1);
        let (fine, coarse) = (&mut fine[l], &mut coarse[0]);
        let transpose_weights = &self.transpose_weights[l];
        for (c, b) in coarse.b.iter_mut().enumerate() {
            *b = transfer
                .transpose
                .row(c)
                .map(|k| transpose_weights[k] * fine.r[transfer.transpose.col[k] as usize])
                .sum();
        }
        self.cycle(l + 1);
        let (fine, coarse) = self.levels.split_at_mut(l + 1);
        let (fine, coarse) = (&mut fine[l], &coarse[0]);
        for ((x, (cols, _)), weights) in fine
            .x
            .iter_mut()
            .zip(&transfer.rows)
            .zip(&self.row_weights[l])
        {
            *x += weights[0] * coarse.x[cols[0] as usize] + weights[1] * coarse.x[cols[1] as usize];
        }
        gauss_seidel(pattern, fine, true);
    }
}

impl Precondition for Multigrid {
    /// z = one V-cycle applied to r.
    fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        self.levels[0].b.copy_from_slice(r);
        self.cycle(0);
        z.copy_from_slice(&self.levels[0].x);
    }
}

/// The values of Pᵀ A P in the pattern `coarse`, row by row (a sparse accumulator: the
/// position of each column of the row in `position`).
#[allow(clippy::too_many_arguments)]
fn galerkin_values(
    fine: &Pattern,
    fine_values: &[f64],
    transfer: &Transfer,
    row_weights: &[[f64; 2]],
    transpose_weights: &[f64],
    coarse: &Pattern,
    coarse_values: &mut [f64],
    position: &mut [usize],
) {
    for row in 0..coarse.rows() {
        for k in coarse.row(row) {
            position[coarse.col[k] as usize] = k;
            coarse_values[k] = 0.0;
        }
        for k in transfer.transpose.row(row) {
            let i = transfer.transpose.col[k] as usize;
            let wi = transpose_weights[k];
            for a in fine.row(i) {
                let j = fine.col[a] as usize;
                let (cols, weights) = (&transfer.rows[j].0, &row_weights[j]);
                let v = wi * fine_values[a];
                coarse_values[position[cols[0] as usize]] += v * weights[0];
                if weights[1] > 0.0 {
                    coarse_values[position[cols[1] as usize]] += v * weights[1];
                }
            }
        }
    }
}

/// The inverses of the nodal diagonal blocks of a level's matrix.
fn invert_blocks(pattern: &LevelPattern, level: &mut LevelValues) -> Result<(), LinalgError> {
    let m = &pattern.matrix;
    let entry = |r: usize, c: usize| {
        m.row(r)
            .find(|&k| m.col[k] as usize == c)
            .map_or(0.0, |k| level.values[k])
    };
    for (b, inverse) in level.inverse_blocks.iter_mut().enumerate() {
        let (start, end) = (pattern.blocks[b], pattern.blocks[b + 1]);
        *inverse = if end - start == 1 {
            let d = entry(start, start);
            if d.is_nan() || d <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite("multigrid level"));
            }
            [1.0 / d, 0.0, 0.0, 0.0]
        } else {
            let (a, c, d) = (
                entry(start, start),
                entry(start, start + 1),
                entry(start + 1, start + 1),
            );
            let det = a * d - c * c;
            if a.is_nan() || det.is_nan() || a <= 0.0 || det <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite("multigrid level"));
            }
            [d / det, -c / det, -c / det, a / det]
        };
    }
    Ok(())
}

/// One nodal block Gauss–Seidel sweep on A x = b (forward, or `backward`): each block's
/// unknowns are replaced by the solution of its rows with the other unknowns held.
fn gauss_seidel(pattern: &LevelPattern, level: &mut LevelValues, backward: bool) {
    let m = &pattern.matrix;
    let blocks = level.inverse_blocks.len();
    for step in 0..blocks {
        let b = if backward { blocks - 1 - step } else { step };
        let (start, end) = (pattern.blocks[b], pattern.blocks[b + 1]);
        let mut res = [0.0; 2];
        for (p, r) in (start..end).enumerate() {
            let mut sum = level.b[r];
            for k in m.row(r) {
                sum -= level.values[k] * level.x[m.col[k] as usize];
            }
            res[p] = sum;
        }
        let inv = &level.inverse_blocks[b];
        if end - start == 1 {
            level.x[start] += inv[0] * res[0];
        } else {
            level.x[start] += inv[0] * res[0] + inv[1] * res[1];
            level.x[start + 1] += inv[2] * res[0] + inv[3] * res[1];
        }
    }
}

/// r = b − A x on a level.
fn residual(m: &Pattern, level: &mut LevelValues) {
    for (row, r) in level.r.iter_mut().enumerate() {
        let mut sum = level.b[row];
        for k in m.row(row) {
            sum -= level.values[k] * level.x[m.col[k] as usize];
        }
        *r = sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::dofs::ElementScatter;
    use crate::fem::{Elements, elasticity_dofs, kernels};
    use crate::linalg::{CgWorkspace, Preconditioner, conjugate_gradient};
    use crate::physics::material::Material;
    use crate::physics::thickness::Thickness;

    /// The 1 km floe of the paper on n × n squares.
    fn floe(n: usize, diagonal: Diagonal) -> Mesh {
        Mesh::rectangle(1000.0, 1000.0, n, n, diagonal)
    }

    /// The elasticity system of `mesh` with unit thickness, the default ice, the nodal
    /// phase field `s` and the dofs `fixed` held at 0, and the right-hand side of a
    /// traction (−1, 0.3) kN/m on the left side.
    fn elasticity(mesh: &Mesh, fixed: &[usize], s: &[f64]) -> (DofMap, SpdSystem, Vec<f64>) {
        let dofs = DofMap::new(2 * mesh.node_count(), fixed.iter().copied());
        let local = mesh.triangles().iter().map(elasticity_dofs).collect();
        let (mut system, scatter) =
            ElementScatter::<6, 21>::new("test", &dofs, local).expect("pattern");
        let elements = Elements::new(mesh, &Thickness::uniform(1.0));
        let material = Material::default();
        let zero = vec![0.0; 2 * mesh.node_count()];
        let mut lifted = vec![0.0; dofs.unknowns()];
        for (t, nodes) in mesh.triangles().iter().enumerate() {
            let k = kernels::elasticity_matrix(&elements, t, nodes.map(|n| s[n]), &material);
            scatter.add(t, &k, &dofs, &zero, system.values_mut(), &mut lifted);
        }
        let mut loads = vec![0.0; 2 * mesh.node_count()];
        let left = mesh.patch_nodes("left").expect("left side");
        let share = mesh.patch_length("left") / (left.len() - 1) as f64;
        for n in left {
            loads[2 * n] = -1e3 * share;
            loads[2 * n + 1] = 0.3e3 * share;
        }
        let mut rhs = vec![0.0; dofs.unknowns()];
        dofs.gather(&loads, &mut rhs);
        (dofs, system, rhs)
    }

    /// Both components of every node of the right side: the paper's clamped edge.
    fn clamped_right(mesh: &Mesh) -> Vec<usize> {
        let nodes = mesh.patch_nodes("right").expect("right side");
        nodes.iter().flat_map(|&n| [2 * n, 2 * n + 1]).collect()
    }

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Solves the system by the direct factorisation and by multigrid-preconditioned CG from
    /// zero until the predicted correction is 1e-12 of max|u|; returns the CG iterations,
    /// the largest difference of the two solutions relative to max|u|, and the relative
    /// residual ‖b − A x‖₂/‖b‖₂ of the CG solution.
    fn solve_both(mesh: &Mesh, fixed: &[usize], s: &[f64]) -> (usize, f64, f64) {
        let (dofs, mut system, rhs) = elasticity(mesh, fixed, s);
        let hierarchy = Arc::new(Hierarchy::new(mesh, &dofs, &system).expect("hierarchy"));
        let mut mg = Multigrid::new(hierarchy);
        mg.update(&system, s, Material::default().residual_stiffness)
            .expect("numeric setup");
        system.factorize().expect("SPD");
        let mut direct = rhs.clone();
        system.solve_in_place(&mut direct);
        let scale = max_abs(&direct);
        let mut x = vec![0.0; rhs.len()];
        let mut work = CgWorkspace::new(rhs.len());
        let outcome = conjugate_gradient(
            &mut system,
            &rhs,
            &mut x,
            Preconditioner::Operator(&mut mg),
            1e-12 * scale,
            500,
            &mut work,
        );
        assert!(outcome.converged, "{outcome:?}");
        let difference = x
            .iter()
            .zip(&direct)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let mut ax = vec![0.0; rhs.len()];
        system.multiply(&x, &mut ax);
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let r: Vec<f64> = rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
        (
            outcome.iterations,
            difference / scale,
            norm(&r) / norm(&rhs),
        )
    }

    #[test]
    fn the_grid_of_a_structured_mesh_is_recognised() {
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let mesh = Mesh::rectangle(30.0, 20.0, 6, 4, diagonal);
            let grid = StructuredGrid::of(&mesh).expect("a structured mesh");
            assert_eq!((grid.nx, grid.ny, grid.diagonal), (6, 4, diagonal));
            assert!(grid.coarsens());
        }
        assert!(
            !StructuredGrid::of(&Mesh::rectangle(3.0, 2.0, 3, 2, Diagonal::Left))
                .expect("structured")
                .coarsens()
        );
        // The same nodes with the triangles of the other diagonal swapped in one square.
        let mesh = floe(4, Diagonal::Right);
        let mut triangles = mesh.triangles().to_vec();
        triangles[0] = [0, 1, 5];
        triangles[1] = [1, 6, 5];
        let other = Mesh::new(mesh.nodes().to_vec(), triangles, Vec::new()).expect("valid");
        assert_eq!(StructuredGrid::of(&other), None);
    }

    #[test]
    fn prolongation_reproduces_affine_fields() {
        // P1 interpolation is exact for affine fields, and the coarse space nests in the
        // fine one: the prolonged field is the affine field at every fine node, to
        // round-off of its size (~1e3).
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let fine = Mesh::rectangle(300.0, 200.0, 6, 4, diagonal);
            let coarse = Mesh::rectangle(300.0, 200.0, 3, 2, diagonal);
            let grid = StructuredGrid::of(&fine).expect("structured");
            let free: Vec<usize> = (0..2 * fine.node_count()).collect();
            let (transfer, coarse_free) = prolongation(&grid, &free);
            assert_eq!(coarse_free.len(), 2 * coarse.node_count());
            let field = |x: [f64; 2]| [1.0 + 2.0 * x[0] - 3.0 * x[1], -4.0 + 0.5 * x[0] + x[1]];
            let uc: Vec<f64> = coarse.nodes().iter().flat_map(|&x| field(x)).collect();
            for (k, (cols, weights)) in transfer.rows.iter().enumerate() {
                let value = weights[0] * uc[cols[0] as usize] + weights[1] * uc[cols[1] as usize];
                let exact = field(fine.nodes()[k / 2])[k % 2];
                assert!((value - exact).abs() < 1e-12 * 1e3, "{diagonal:?} dof {k}");
            }
        }
    }

    #[test]
    fn galerkin_products_are_the_coarse_mesh_matrices() {
        // For a constant s the fine space holds the coarse one, so Pᵀ A P is the coarse
        // mesh's own stiffness matrix; entries are sums of a few dozen terms of size ~1e9
        // (E h), so they agree to ~1e-14 of the largest.
        for diagonal in [Diagonal::Right, Diagonal::Left] {
            let fine = floe(8, diagonal);
            let coarse = floe(4, diagonal);
            let s = 0.7;
            let (dofs, system, _) = elasticity(&fine, &[], &vec![s; fine.node_count()]);
            let (_, direct, _) = elasticity(&coarse, &[], &vec![s; coarse.node_count()]);
            let (col_ptr, row_idx) = system.lower_pattern();
            let (pattern, positions) = full_pattern(col_ptr, row_idx);
            let mut values = vec![0.0; pattern.col.len()];
            for (&v, &[a, b]) in system.values().iter().zip(&positions) {
                values[a as usize] = v;
                values[b as usize] = v;
            }
            let grid = StructuredGrid::of(&fine).expect("structured");
            let (transfer, _) = prolongation(&grid, dofs.free_dofs());
            let product = galerkin_pattern(&pattern, &transfer);
            let mut product_values = vec![0.0; product.col.len()];
            let mut position = vec![0; product.rows()];
            let geometric: Vec<[f64; 2]> = transfer.rows.iter().map(|r| r.1).collect();
            galerkin_values(
                &pattern,
                &values,
                &transfer,
                &geometric,
                &transfer.transpose_weight,
                &product,
                &mut product_values,
                &mut position,
            );
            // The operator-dependent weights of a constant s are exactly the P1 ones (both
            // sides of every midpoint see the same mean coefficient).
            let fixed = clamped_right(&fine);
            let (dofs, held, _) = elasticity(&fine, &fixed, &vec![s; fine.node_count()]);
            let mut mg = Multigrid::new(Arc::new(
                Hierarchy::new(&fine, &dofs, &held).expect("hierarchy"),
            ));
            mg.update(&held, &vec![s; fine.node_count()], 1e-6)
                .expect("numeric setup");
            for (w, t) in mg.row_weights.iter().zip(&mg.hierarchy.transfers) {
                assert!(w.iter().zip(&t.rows).all(|(a, b)| *a == b.1));
            }
            let largest = max_abs(direct.values());
            let mut compared = 0;
            for r in 0..product.rows() {
                for k in product.row(r) {
                    let c = product.col[k] as usize;
                    let expected = direct.position(r, c).map_or(0.0, |p| direct.values()[p]);
                    assert!(
                        (product_values[k] - expected).abs() < 1e-13 * largest,
                        "{diagonal:?} ({r}, {c}): {} against {expected}",
                        product_values[k]
                    );
                    compared += 1;
                }
            }
            // Every stored coarse entry has its place in the product's pattern.
            assert!(compared >= 2 * direct.nnz() - direct.size());
        }
    }

    #[test]
    fn intact_floe_iterations_do_not_grow_with_the_mesh() {
        // A V-cycle's contraction factor on a nested hierarchy is bounded independently of
        // h (standard multigrid theory), so CG needs about as many iterations on every
        // mesh; measured 14, 17, 17, 18 for 32² to 256².
        let mut counts = Vec::new();
        for n in [32, 64, 128, 256] {
            let mesh = floe(n, Diagonal::Right);
            let s = vec![1.0; mesh.node_count()];
            let (iterations, difference, residual) = solve_both(&mesh, &clamped_right(&mesh), &s);
            // The stopping test bounds the error near 1e-12 of max|u| (the preconditioned
            // operator is well conditioned; measured 0.5e-12 to 1.5e-12), and the direct
            // solve's own round-off is below that. The relative residual (measured 4e-11 to
            // 2.4e-10) carries the high-frequency part of that error times ‖A‖, and sits
            // near the floor that the loads on one side only, small against the internal
            // forces, leave.
            assert!(difference < 1e-10, "{n}²: difference {difference}");
            assert!(residual < 1e-9, "{n}²: residual {residual}");
            counts.push(iterations);
        }
        let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
        assert!(hi <= &(lo + 5), "{counts:?}");
    }

    #[test]
    fn cracked_floe_converges_in_a_bounded_number_of_iterations() {
        // s = 0 on a band of nodes two wide (so that the elements between them carry only
        // η = 1e-6: a crack), across 7/8 of the floe: a vertical band on columns n/2 + 1
        // and n/2 + 2 (one off every coarse grid line), and a diagonal band against the
        // mesh's diagonal. The piece left of the crack hangs on a thin ligament and the
        // crack's faces are free. With P1 weights (continuous across the crack) the coarse
        // spaces miss the opening modes and CG needed 33 and 22 iterations; the weights
        // that follow the degradation let coarse functions jump across the band.
        let n = 64;
        let mesh = floe(n, Diagonal::Right);
        let band = |inside: &dyn Fn(usize, usize) -> bool| -> Vec<f64> {
            (0..mesh.node_count())
                .map(|p| {
                    let (i, j) = (p % (n + 1), p / (n + 1));
                    if inside(i, j) && j >= n / 8 { 0.0 } else { 1.0 }
                })
                .collect()
        };
        let vertical = band(&|i, _| i == n / 2 + 1 || i == n / 2 + 2);
        let diagonal = band(&|i, j| i + j == n || i + j == n + 1);
        for (name, s) in [("vertical", vertical), ("diagonal", diagonal)] {
            let (iterations, difference, residual) = solve_both(&mesh, &clamped_right(&mesh), &s);
            // Measured: 19 iterations for both, differences of 1.2e-11 and 1.2e-12 of
            // max|u|, relative residuals of 3.7e-9 and 1.3e-10 (the crack's weak modes carry
            // error at a residual η times smaller). Bounds: twice the iterations, and the
            // measured figures times 100 (the direct solve's round-off grows with the
            // conditioning too).
            assert!(difference < 2e-9, "{name}: difference {difference}");
            assert!(residual < 5e-7, "{name}: residual {residual}");
            assert!(iterations <= 38, "{name}: {iterations} iterations");
        }
    }
}
