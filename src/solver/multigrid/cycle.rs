//! The numbers of one matrix on a [`Hierarchy`] ([`Multigrid`]): the numeric setup
//! ([`Multigrid::update`]: the prolongations' weights, the Galerkin products, the smoother's
//! blocks, the coarsest factorisation) and the V-cycle.

use super::Hierarchy;
use super::pattern::Pattern;
use super::smoother::{gauss_seidel, invert_blocks, residual};
use super::transfer::Transfer;
use crate::linalg::{LinalgError, Precondition, SpdSystem, parallelism};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// The numbers of one level: the matrix values (in the level's pattern), the inverse nodal
/// blocks of the smoother and the vectors of the cycle.
pub(super) struct LevelValues {
    pub(super) values: Vec<f64>,
    /// Per nodal block, its inverse (row-major 2 × 2; a 1 × 1 block in entry 0).
    pub(super) inverse_blocks: Vec<[f64; 4]>,
    /// The right-hand side, the iterate and the residual of this level in the cycle.
    pub(super) b: Vec<f64>,
    pub(super) x: Vec<f64>,
    pub(super) r: Vec<f64>,
}

/// The multigrid V-cycle of one matrix on a [`Hierarchy`] (see the module doc).
pub struct Multigrid {
    pub(super) hierarchy: Arc<Hierarchy>,
    pub(super) levels: Vec<LevelValues>,
    /// Per level but the coarsest: the degradation coefficient of each triangle.
    pub(super) coefficients: Vec<Vec<f64>>,
    /// Per prolongation: the weights of each fine unknown's parents, and of Pᵀ's entries.
    pub(super) row_weights: Vec<Vec<[f64; 2]>>,
    pub(super) transpose_weights: Vec<Vec<f64>>,
    /// Per coarse unknown, its position in the row being formed (Galerkin products).
    pub(super) row_position: Vec<usize>,
    pub(super) coarse_values: Vec<f64>,
    pub(super) coarse_factor: Vec<f64>,
    pub(super) coarse_workspace: MemBuffer,
    /// Threads of the coarsest factorisation and solve ([`Multigrid::set_threads`]).
    pub(super) threads: usize,
}

/// The scratch memory of the coarsest factorisation and solve with `par`.
fn coarse_scratch(symbolic: &SymbolicCholesky<usize>, par: Par) -> StackReq {
    StackReq::any_of(&[
        symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(1, par),
    ])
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
            coarse_workspace: MemBuffer::new(coarse_scratch(symbolic, Par::Seq)),
            threads: 1,
            hierarchy,
        }
    }

    /// Runs the coarsest factorisation and solve on `threads` threads (1: sequential), its
    /// scratch memory sized for it here.
    pub fn set_threads(&mut self, threads: usize) {
        let threads = threads.max(1);
        if threads != self.threads {
            self.threads = threads;
            self.coarse_workspace = MemBuffer::new(coarse_scratch(
                &self.hierarchy.coarse_symbolic,
                parallelism(threads),
            ));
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
                parallelism(self.threads),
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
                parallelism(self.threads),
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
pub(super) fn galerkin_values(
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
