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
//!
//! The entry points are [`Hierarchy::new`], once per mesh and Dirichlet set, then
//! [`Multigrid::new`] and [`Multigrid::update`] for each matrix; the V-cycle is its
//! [`Precondition`](crate::linalg::Precondition). The files: `grid.rs` (the structured grid
//! and its nesting), `pattern.rs` (the levels' sparse patterns), `transfer.rs` (the
//! prolongations), `hierarchy.rs`, `cycle.rs` (the numeric setup and the V-cycle) and
//! `smoother.rs` (the nodal Gauss–Seidel sweeps).
//!
//! [`Mesh::rectangle`]: crate::mesh::Mesh::rectangle

mod cycle;
mod grid;
mod hierarchy;
mod pattern;
mod smoother;
#[cfg(test)]
mod tests;
mod transfer;

pub use cycle::Multigrid;
pub use grid::StructuredGrid;
pub use hierarchy::{COARSEST_UNKNOWNS, Hierarchy};

use crate::linalg::LinalgError;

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
