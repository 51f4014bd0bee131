//! The mesh part of the hierarchy ([`Hierarchy`]): the levels' patterns, the prolongations
//! and the coarsest symbolic factorisation, built once per mesh and Dirichlet set.

use super::pattern::{LevelPattern, full_pattern, galerkin_pattern, node_blocks};
use super::transfer::{EdgeTriangles, Transfer, prolongation};
use super::{MultigridError, StructuredGrid};
use crate::fem::dofs::DofMap;
use crate::linalg::{LinalgError, SpdSystem};
use crate::mesh::Mesh;
use faer::Side;
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};

/// Coarsening stops at a level with at most this many unknowns (about a 30 × 30 mesh), small
/// enough for its sparse Cholesky factor to cost little beside the finer levels' sweeps
/// (the 200 × 200 mesh coarsens to 25 × 25, the 1000 × 1000 one stops at 125 × 125, odd).
pub const COARSEST_UNKNOWNS: usize = 2000;

/// The mesh part of the multigrid hierarchy (see the module doc): built once per mesh and
/// Dirichlet set, shared by the [`Multigrid`]s of every matrix on it.
///
/// [`Multigrid`]: super::Multigrid
pub struct Hierarchy {
    /// Level 0 is the fine system, the last level the coarsest.
    pub(super) levels: Vec<LevelPattern>,
    /// `transfers[l]` prolongs from level l + 1 to level l.
    pub(super) transfers: Vec<Transfer>,
    /// The grid of each level but the coarsest, and what its prolongation's weights need.
    pub(super) grids: Vec<StructuredGrid>,
    pub(super) edges: Vec<EdgeTriangles>,
    /// Per stored entry of the fine system's lower triangle, its two positions in level 0's
    /// full pattern (the same for a diagonal entry).
    pub(super) fine_positions: Vec<[u32; 2]>,
    /// The coarsest matrix's lower triangle in compressed columns, and per entry its
    /// position in the coarsest level's full pattern.
    pub(super) coarse_col_ptr: Vec<usize>,
    pub(super) coarse_row_idx: Vec<usize>,
    pub(super) coarse_positions: Vec<usize>,
    pub(super) coarse_symbolic: SymbolicCholesky<usize>,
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
