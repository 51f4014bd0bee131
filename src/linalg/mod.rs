//! Sparse symmetric positive definite systems: the lower-triangular pattern, the
//! fill-reducing ordering and the symbolic Cholesky factor are built once; every solve
//! refills the values in place and refactorises into buffers owned here, so the staggered
//! loop allocates nothing.
//!
//! Entry point: [`SpdSystem`] (a pattern, its ordering and symbolic factor; then
//! `refactor` and `solve` as the values change).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::{Arc, OnceLock};

mod nested_dissection;
pub use nested_dissection::nested_dissection;

/// The fill-reducing ordering of a sparse Cholesky factorisation. The solvers use AMD: on
/// the paper's elasticity pattern [`nested_dissection`] factorises no faster, from 200 × 200
/// to 1000 × 1000 cells (`cargo run --release --example orderings`; docs/performance.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// Approximate minimum degree (faer's).
    #[default]
    Amd,
    /// [`nested_dissection`] of the matrix graph.
    NestedDissection,
}

/// A failure of the sparse factorisation.
#[derive(Debug, thiserror::Error)]
pub enum LinalgError {
    #[error(
        "the {0} matrix is not positive definite (a degenerate mesh, or a floe that is not held in place)"
    )]
    NotPositiveDefinite(&'static str),
    #[error(
        "the {0} matrix has entries that are not finite (an overflow: check the material constants and the mesh size)"
    )]
    NotFinite(&'static str),
    #[error("the symbolic factorisation of the {0} matrix failed: {1}")]
    Symbolic(&'static str, String),
}

/// The sparsity pattern of a system (lower triangle, compressed columns) with its
/// fill-reducing ordering and symbolic Cholesky factor, made the first time any system of
/// this pattern is factorised. It depends on the mesh and the held dofs only, so systems of
/// one pattern (the floes of an ensemble on one mesh) share it read-only across threads
/// ([`SpdSystem::sharing`]).
pub struct Pattern {
    name: &'static str,
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    ordering: Ordering,
    symbolic: OnceLock<Result<SymbolicCholesky<usize>, String>>,
}

impl Pattern {
    /// The ordering and symbolic factor, computed on the first call (by whichever thread
    /// gets there first; the others wait for it).
    fn symbolic(&self) -> Result<&SymbolicCholesky<usize>, LinalgError> {
        self.symbolic
            .get_or_init(|| {
                let pattern = SymbolicSparseColMatRef::new_checked(
                    self.n,
                    self.n,
                    &self.col_ptr,
                    None,
                    &self.row_idx,
                );
                let symbolic = |ordering| {
                    factorize_symbolic_cholesky(
                        pattern,
                        Side::Lower,
                        ordering,
                        CholeskySymbolicParams::default(),
                    )
                    .map_err(|e| format!("{e:?}"))
                };
                match self.ordering {
                    Ordering::Amd => symbolic(SymmetricOrdering::Amd),
                    Ordering::NestedDissection => {
                        let order = nested_dissection(self.n, &self.col_ptr, &self.row_idx);
                        let inverse = nested_dissection::inverse_order(&order);
                        let perm = faer::perm::PermRef::new_checked(&order, &inverse, self.n);
                        symbolic(SymmetricOrdering::Custom(perm))
                    }
                }
            })
            .as_ref()
            .map_err(|e| LinalgError::Symbolic(self.name, e.clone()))
    }

    /// Whether the symbolic factor has been computed.
    pub fn has_symbolic(&self) -> bool {
        self.symbolic.get().is_some_and(|r| r.is_ok())
    }
}

/// The numeric buffers of a system's Cholesky factorisation, reused from one numeric
/// factorisation to the next.
struct Cholesky {
    factor: Vec<f64>,
    workspace: MemBuffer,
    /// A single-precision copy of `factor` and a right-hand side for its solves
    /// ([`SpdSystem::set_single_precision_preconditioner`]); empty until the first such solve
    /// after a factorisation.
    single: Vec<f32>,
    single_rhs: Vec<f32>,
}

/// A symmetric matrix stored by its lower triangle in compressed columns, with a reusable
/// sparse Cholesky factorisation.
pub struct SpdSystem {
    pattern: Arc<Pattern>,
    values: Vec<f64>,
    /// The numeric buffers, made on the first factorisation (a system solved only
    /// iteratively never pays for them or for the symbolic factor).
    cholesky: Option<Cholesky>,
    /// Whether `factor` holds the factorisation of some earlier values (not necessarily the
    /// current ones: a lagged factor still makes a good preconditioner).
    has_factor: bool,
    /// Whether [`SpdSystem::precondition`] solves with a single-precision copy of the factor.
    single_precision: bool,
    /// Threads of the factorisations and triangular solves ([`SpdSystem::set_threads`]).
    threads: usize,
}

/// faer's parallelism for `threads` threads: sequential for one (or none), else split into
/// `threads` tasks of the current thread pool.
pub fn parallelism(threads: usize) -> Par {
    if threads <= 1 {
        Par::Seq
    } else {
        Par::rayon(threads)
    }
}

/// The scratch memory of a factorisation and of the solves in either precision with `par`.
fn scratch(symbolic: &SymbolicCholesky<usize>, par: Par) -> StackReq {
    StackReq::any_of(&[
        symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(1, par),
        symbolic.solve_in_place_scratch::<f32>(1, par),
    ])
}

impl SpdSystem {
    /// Builds the lower-triangular pattern of an n × n matrix from the unknowns that each
    /// element couples (`None` for a local dof that is not in the system), to be factorised
    /// in AMD order.
    pub fn from_elements<'a>(
        name: &'static str,
        n: usize,
        elements: impl Iterator<Item = &'a [Option<usize>]>,
    ) -> Result<SpdSystem, LinalgError> {
        SpdSystem::from_elements_ordered(name, n, elements, Ordering::Amd)
    }

    /// [`SpdSystem::from_elements`] with the fill-reducing `ordering` of its factorisations.
    pub fn from_elements_ordered<'a>(
        name: &'static str,
        n: usize,
        elements: impl Iterator<Item = &'a [Option<usize>]>,
        ordering: Ordering,
    ) -> Result<SpdSystem, LinalgError> {
        let mut columns: Vec<Vec<usize>> = vec![Vec::new(); n];
        for dofs in elements {
            for &p in dofs.iter().flatten() {
                for &q in dofs.iter().flatten() {
                    if q >= p {
                        columns[p].push(q);
                    }
                }
            }
        }
        // Every unknown carries its diagonal even if no element touches it.
        for (c, rows) in columns.iter_mut().enumerate() {
            rows.push(c);
            rows.sort_unstable();
            rows.dedup();
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        let nnz: usize = columns.iter().map(Vec::len).sum();
        let mut row_idx = Vec::with_capacity(nnz);
        for rows in &columns {
            row_idx.extend_from_slice(rows);
            col_ptr.push(row_idx.len());
        }
        drop(columns);
        Ok(SpdSystem::with_pattern(Arc::new(Pattern {
            name,
            n,
            col_ptr,
            row_idx,
            ordering,
            symbolic: OnceLock::new(),
        })))
    }

    /// A zero matrix of `pattern`.
    fn with_pattern(pattern: Arc<Pattern>) -> SpdSystem {
        SpdSystem {
            values: vec![0.0; pattern.row_idx.len()],
            pattern,
            cholesky: None,
            has_factor: false,
            single_precision: false,
            threads: 1,
        }
    }

    /// Runs the factorisations and triangular solves on `threads` threads of the current
    /// rayon pool (faer's supernodal kernels; 1, the default: sequential). The scratch
    /// memory is sized for it here, so the solves still allocate nothing of their own.
    pub fn set_threads(&mut self, threads: usize) {
        let threads = threads.max(1);
        if threads == self.threads {
            return;
        }
        self.threads = threads;
        if let (Some(cholesky), Some(Ok(symbolic))) =
            (self.cholesky.as_mut(), self.pattern.symbolic.get())
        {
            cholesky.workspace = MemBuffer::new(scratch(symbolic, parallelism(threads)));
        }
    }

    /// The threads of the factorisations and solves ([`SpdSystem::set_threads`]).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// A zero matrix of this system's pattern, sharing it and its symbolic factor (computed
    /// at most once for all of them); values and numeric factor are its own.
    pub fn sharing(&self) -> SpdSystem {
        SpdSystem::sharing_pattern(&self.pattern)
    }

    /// A zero matrix of `pattern`, sharing it and its symbolic factor.
    pub fn sharing_pattern(pattern: &Arc<Pattern>) -> SpdSystem {
        SpdSystem::with_pattern(Arc::clone(pattern))
    }

    /// The pattern, shared by the systems made with [`SpdSystem::sharing`].
    pub fn pattern(&self) -> &Arc<Pattern> {
        &self.pattern
    }

    /// Computes the fill-reducing ordering and the symbolic factor (unless this pattern's
    /// are known), and allocates the numeric buffers, unless done before.
    pub fn prepare_factorization(&mut self) -> Result<(), LinalgError> {
        if self.cholesky.is_some() {
            return Ok(());
        }
        let symbolic = self.pattern.symbolic()?;
        let factor = vec![0.0; symbolic.len_val()];
        self.cholesky = Some(Cholesky {
            factor,
            workspace: MemBuffer::new(scratch(symbolic, parallelism(self.threads))),
            single: Vec::new(),
            single_rhs: Vec::new(),
        });
        Ok(())
    }

    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.pattern.n
    }

    /// Stored entries of the lower triangle.
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx.len()
    }

    /// Entries of the Cholesky factor (0 before the first factorisation).
    pub fn factor_nnz(&self) -> usize {
        self.cholesky.as_ref().map_or(0, |c| c.factor.len())
    }

    /// The position of entry (row, col) in [`SpdSystem::values_mut`], for either triangle.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (r, c) = if row >= col { (row, col) } else { (col, row) };
        let start = self.pattern.col_ptr[c];
        let rows = &self.pattern.row_idx[start..self.pattern.col_ptr[c + 1]];
        rows.binary_search(&r).ok().map(|k| start + k)
    }

    /// The lower-triangular pattern in compressed columns: column pointers and row indices
    /// (each column's rows increasing, its diagonal first).
    pub fn lower_pattern(&self) -> (&[usize], &[usize]) {
        (&self.pattern.col_ptr, &self.pattern.row_idx)
    }

    /// The stored values (lower triangle), in the order of [`SpdSystem::lower_pattern`].
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The stored values (lower triangle), to refill before [`SpdSystem::factorize`].
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Computes the numeric Cholesky factor of the current values.
    pub fn factorize(&mut self) -> Result<(), LinalgError> {
        if !self.values.iter().all(|v| v.is_finite()) {
            return Err(LinalgError::NotFinite(self.pattern.name));
        }
        self.prepare_factorization()?;
        let Some(cholesky) = self.cholesky.as_mut() else {
            unreachable!("prepared above");
        };
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                self.pattern.n,
                self.pattern.n,
                &self.pattern.col_ptr,
                None,
                &self.pattern.row_idx,
            ),
            &self.values,
        );
        let stack = MemStack::new(&mut cholesky.workspace);
        self.pattern
            .symbolic()?
            .factorize_numeric_llt(
                &mut cholesky.factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                parallelism(self.threads),
                stack,
                Default::default(),
            )
            .map_err(|_| LinalgError::NotPositiveDefinite(self.pattern.name))?;
        // The single-precision copy, if asked for, is made by the first preconditioning
        // solve with this factor: many factorisations are followed by their direct solve only.
        cholesky.single.clear();
        self.has_factor = true;
        Ok(())
    }

    /// Makes the single-precision copy of the factor, unless there is no factor.
    fn copy_factor_to_single(&mut self) {
        if let (Some(cholesky), true) = (self.cholesky.as_mut(), self.has_factor) {
            let Cholesky {
                factor,
                single,
                single_rhs,
                ..
            } = cholesky;
            single.clear();
            single.extend(factor.iter().map(|&v| v as f32));
            single_rhs.resize(self.pattern.n, 0.0);
        }
    }

    /// With `on`, [`SpdSystem::precondition`] solves with a single-precision copy of the
    /// last factorisation: half the memory traffic of a triangular solve, for a
    /// preconditioner whose own error (about 1e-7 relative, times the scaled condition
    /// number) conjugate gradients corrects like any other. The copy is made by the first
    /// such solve after each factorisation (about 5 ms at 200 × 200), so a factorisation
    /// used only for its direct solve never pays for it.
    pub fn set_single_precision_preconditioner(&mut self, on: bool) {
        self.single_precision = on;
    }

    /// z ← (L Lᵀ)⁻¹ z with the last factorisation, in single precision when
    /// [`SpdSystem::set_single_precision_preconditioner`] asked for it (copying the factor
    /// on the first call after a factorisation), else as [`SpdSystem::solve_in_place`].
    pub fn precondition(&mut self, z: &mut [f64]) {
        if !(self.single_precision && self.has_factor) {
            self.solve_in_place(z);
            return;
        }
        if self.cholesky.as_ref().is_some_and(|c| c.single.is_empty()) {
            self.copy_factor_to_single();
        }
        let Some(cholesky) = self.cholesky.as_mut() else {
            unreachable!("a factor has buffers");
        };
        let Some(Ok(symbolic)) = self.pattern.symbolic.get() else {
            unreachable!("a factorisation made the symbolic factor");
        };
        for (s, &v) in cholesky.single_rhs.iter_mut().zip(z.iter()) {
            *s = v as f32;
        }
        factor_solve(
            symbolic,
            &cholesky.single,
            &mut cholesky.single_rhs,
            &mut cholesky.workspace,
            parallelism(self.threads),
        );
        for (v, &s) in z.iter_mut().zip(cholesky.single_rhs.iter()) {
            *v = f64::from(s);
        }
    }

    /// Whether a numeric factorisation has been computed (of the current or earlier values).
    pub fn has_factor(&self) -> bool {
        self.has_factor
    }

    /// Solves L Lᵀ x = b in place with the last factorisation (`rhs` holds b, then x). After
    /// [`SpdSystem::factorize`] of the current values this is the exact solve of A x = b.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let cholesky = match (&mut self.cholesky, self.has_factor) {
            (Some(c), true) => c,
            _ => panic!("solve before any factorisation"),
        };
        let Some(Ok(symbolic)) = self.pattern.symbolic.get() else {
            unreachable!("a factorisation made the symbolic factor");
        };
        factor_solve(
            symbolic,
            &cholesky.factor,
            rhs,
            &mut cholesky.workspace,
            parallelism(self.threads),
        );
    }

    /// The diagonal of A (the first stored entry of each column of the lower triangle).
    pub fn diagonal(&self, out: &mut [f64]) {
        for (c, d) in out.iter_mut().enumerate() {
            *d = self.values[self.pattern.col_ptr[c]];
        }
    }

    /// y = |A| x (every entry by its absolute value), from the stored lower triangle: with
    /// x > 0, max_i y_i / x_i bounds the largest eigenvalue of A (Gershgorin, scaled).
    pub fn multiply_abs(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.pattern.n {
            for k in self.pattern.col_ptr[c]..self.pattern.col_ptr[c + 1] {
                let r = self.pattern.row_idx[k];
                let v = self.values[k].abs();
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
    }

    /// y = A x, from the stored lower triangle.
    pub fn multiply(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.pattern.n {
            for k in self.pattern.col_ptr[c]..self.pattern.col_ptr[c + 1] {
                let r = self.pattern.row_idx[k];
                let v = self.values[k];
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
    }
}

/// rhs ← (L Lᵀ)⁻¹ rhs with the numeric factor `factor` (in either precision) of `symbolic`.
fn factor_solve<T: faer::traits::ComplexField>(
    symbolic: &SymbolicCholesky<usize>,
    factor: &[T],
    rhs: &mut [T],
    workspace: &mut MemBuffer,
    par: Par,
) {
    let n = rhs.len();
    LltRef::new(symbolic, factor).solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(rhs, n, 1),
        par,
        MemStack::new(workspace),
    );
}

/// Work vectors of the preconditioned conjugate gradient method, owned by the caller so
/// that repeated solves allocate nothing.
#[derive(Debug, Clone, Default)]
pub struct CgWorkspace {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CgWorkspace {
    /// Work vectors for systems of `n` unknowns.
    pub fn new(n: usize) -> CgWorkspace {
        CgWorkspace {
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
        }
    }
}

/// How a conjugate gradient solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgOutcome {
    pub iterations: usize,
    pub converged: bool,
}

/// A symmetric positive definite approximation M⁻¹ of A⁻¹, applied as z = M⁻¹ r (a fixed
/// linear operator, so that conjugate gradients may use it).
pub trait Precondition {
    /// z = M⁻¹ r.
    fn apply(&mut self, r: &[f64], z: &mut [f64]);
}

/// The preconditioner of [`conjugate_gradient`].
pub enum Preconditioner<'a> {
    /// z = D⁻¹ r with the given inverse diagonal.
    Jacobi(&'a [f64]),
    /// z = (L Lᵀ)⁻¹ r with the system's last (possibly lagged) Cholesky factor.
    LastFactor,
    /// An operator of the caller's (a multigrid cycle).
    Operator(&'a mut dyn Precondition),
}

/// Solves A x = b by preconditioned conjugate gradients from the initial guess in `x`,
/// until the preconditioned residual z = M⁻¹(b − A x), the correction the preconditioner
/// predicts, is at most `tolerance` at every entry, or `max_iterations`. The test is in the
/// max norm of the unknowns themselves, so it bounds the error per node rather than an
/// average over the mesh. Every iterate lowers the energy ½xᵀAx − bᵀx below that of the
/// initial guess, so a warm start never makes the staggered energy rise.
pub fn conjugate_gradient(
    system: &mut SpdSystem,
    b: &[f64],
    x: &mut [f64],
    mut preconditioner: Preconditioner<'_>,
    tolerance: f64,
    max_iterations: usize,
    work: &mut CgWorkspace,
) -> CgOutcome {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let max_abs = |a: &[f64]| a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let CgWorkspace { r, z, p, q } = work;
    system.multiply(x, r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let mut apply = |system: &mut SpdSystem, r: &[f64], z: &mut [f64]| match &mut preconditioner {
        Preconditioner::Jacobi(inv) => {
            for ((zi, ri), di) in z.iter_mut().zip(r).zip(inv.iter()) {
                *zi = ri * di;
            }
        }
        Preconditioner::LastFactor => {
            z.copy_from_slice(r);
            system.precondition(z);
        }
        Preconditioner::Operator(operator) => operator.apply(r, z),
    };
    let mut iterations = 0;
    apply(system, r, z);
    if max_abs(z) <= tolerance {
        return CgOutcome {
            iterations,
            converged: true,
        };
    }
    p.copy_from_slice(z);
    let mut rz = dot(r, z);
    while iterations < max_iterations {
        iterations += 1;
        system.multiply(p, q);
        let pq = dot(p, q);
        if pq <= 0.0 || !pq.is_finite() {
            break;
        }
        let alpha = rz / pq;
        for ((xi, pi), (ri, qi)) in x.iter_mut().zip(p.iter()).zip(r.iter_mut().zip(q.iter())) {
            *xi += alpha * pi;
            *ri -= alpha * qi;
        }
        apply(system, r, z);
        if max_abs(z) <= tolerance {
            return CgOutcome {
                iterations,
                converged: true,
            };
        }
        let rz_next = dot(r, z);
        let beta = rz_next / rz;
        rz = rz_next;
        for (pi, zi) in p.iter_mut().zip(z.iter()) {
            *pi = zi + beta * *pi;
        }
    }
    CgOutcome {
        iterations,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_laplacian() {
        // The 1D Laplacian with a unit diagonal shift, as "elements" of two unknowns.
        let n = 50;
        let elems: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
        let pattern: Vec<[Option<usize>; 2]> = elems.iter().map(|e| e.map(Some)).collect();
        let mut sys = SpdSystem::from_elements("test", n, pattern.iter().map(|e| &e[..])).unwrap();
        for e in &elems {
            for (p, q, v) in [(e[0], e[0], 1.0), (e[1], e[1], 1.0), (e[1], e[0], -1.0)] {
                let k = sys.position(p, q).unwrap();
                sys.values_mut()[k] += v;
            }
        }
        for i in 0..n {
            let k = sys.position(i, i).unwrap();
            sys.values_mut()[k] += 1.0;
        }
        sys.factorize().unwrap();
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut b = vec![0.0; n];
        sys.multiply(&x_true, &mut b);
        sys.solve_in_place(&mut b);
        // The matrix has condition number < 5, so round-off errors stay near 1e-15.
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-13);
        }
        assert!(sys.position(0, 5).is_none());
    }

    /// A 2D Laplacian plus a mass-like shift, assembled from "elements" of grid edges.
    fn grid_system(n: usize, shift: f64) -> SpdSystem {
        grid_system_ordered(n, shift, Ordering::Amd)
    }

    fn grid_system_ordered(n: usize, shift: f64, ordering: Ordering) -> SpdSystem {
        let id = |i: usize, j: usize| j * n + i;
        let mut edges = Vec::new();
        for j in 0..n {
            for i in 0..n {
                if i + 1 < n {
                    edges.push([id(i, j), id(i + 1, j)]);
                }
                if j + 1 < n {
                    edges.push([id(i, j), id(i, j + 1)]);
                }
            }
        }
        let pattern: Vec<[Option<usize>; 2]> = edges.iter().map(|e| e.map(Some)).collect();
        let mut sys = SpdSystem::from_elements_ordered(
            "grid",
            n * n,
            pattern.iter().map(|e| &e[..]),
            ordering,
        )
        .unwrap();
        for e in &edges {
            for (p, q, v) in [(e[0], e[0], 1.0), (e[1], e[1], 1.0), (e[1], e[0], -1.0)] {
                let k = sys.position(p, q).unwrap();
                sys.values_mut()[k] += v;
            }
        }
        for i in 0..n * n {
            let k = sys.position(i, i).unwrap();
            sys.values_mut()[k] += shift;
        }
        sys
    }

    #[test]
    fn both_orderings_solve_the_same_system() {
        // A grid Laplacian with a small shift (condition number about 1e4): the solution
        // in nested dissection order agrees with AMD's to round-off.
        let n = 40;
        let x_true: Vec<f64> = (0..n * n).map(|k| (k as f64 * 0.21).sin()).collect();
        let mut solutions = Vec::new();
        for ordering in [Ordering::Amd, Ordering::NestedDissection] {
            let mut sys = grid_system_ordered(n, 1e-3, ordering);
            let mut b = vec![0.0; n * n];
            sys.multiply(&x_true, &mut b);
            sys.factorize().unwrap();
            sys.solve_in_place(&mut b);
            let error = b
                .iter()
                .zip(&x_true)
                .map(|(x, t)| (x - t).abs())
                .fold(0.0, f64::max);
            assert!(error < 1e-10, "{ordering:?}: error {error}");
            solutions.push(b);
        }
        let gap = solutions[0]
            .iter()
            .zip(&solutions[1])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-10, "{gap}");
    }

    #[test]
    fn conjugate_gradients_meet_the_max_norm_tolerance() {
        let n = 30;
        let mut sys = grid_system(n, 0.5);
        let x_true: Vec<f64> = (0..n * n).map(|k| (k as f64 * 0.37).cos()).collect();
        let mut b = vec![0.0; n * n];
        sys.multiply(&x_true, &mut b);
        let mut inverse_diagonal = vec![0.0; n * n];
        sys.diagonal(&mut inverse_diagonal);
        inverse_diagonal.iter_mut().for_each(|d| *d = 1.0 / *d);
        let mut work = CgWorkspace::new(n * n);
        for tolerance in [1e-6, 1e-10] {
            let mut x = vec![0.0; n * n];
            let outcome = conjugate_gradient(
                &mut sys,
                &b,
                &mut x,
                Preconditioner::Jacobi(&inverse_diagonal),
                tolerance,
                1000,
                &mut work,
            );
            assert!(outcome.converged);
            // With a shift of 0.5 against a diagonal of at most 4.5, the Jacobi-scaled
            // operator has its spectrum in [0.1, 2), so the error is at most ten times the
            // last predicted correction.
            let error = x
                .iter()
                .zip(&x_true)
                .map(|(a, t)| (a - t).abs())
                .fold(0.0, f64::max);
            assert!(
                error < 10.0 * tolerance,
                "tolerance {tolerance}: error {error}"
            );
        }
        // With the exact factor as preconditioner one iteration suffices.
        sys.factorize().unwrap();
        let (_, outcome) = solve_by_last_factor(&mut sys, &b);
        assert!(outcome.converged && outcome.iterations <= 2, "{outcome:?}");
    }

    /// CG from zero to 1e-12 (at most 10 iterations) preconditioned by the system's factor.
    fn solve_by_last_factor(sys: &mut SpdSystem, b: &[f64]) -> (Vec<f64>, CgOutcome) {
        let mut work = CgWorkspace::new(b.len());
        let mut x = vec![0.0; b.len()];
        let outcome = conjugate_gradient(
            sys,
            b,
            &mut x,
            Preconditioner::LastFactor,
            1e-12,
            10,
            &mut work,
        );
        (x, outcome)
    }

    #[test]
    fn a_single_precision_factor_preconditions_to_double_precision_accuracy() {
        // A grid Laplacian with a small shift (condition number about 4e3).
        let n = 40;
        let mut sys = grid_system(n, 1e-3);
        let x_true: Vec<f64> = (0..n * n).map(|k| (k as f64 * 0.37).cos()).collect();
        let mut b = vec![0.0; n * n];
        sys.multiply(&x_true, &mut b);
        sys.factorize().unwrap();
        let mut exact = b.clone();
        sys.solve_in_place(&mut exact);
        let difference = |a: &[f64], c: &[f64]| {
            let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            a.iter()
                .zip(c)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / scale
        };
        // The copy of the factor made when switched on: its solve is a single-precision one,
        // off from the double-precision solve by round-off of order 1e-7 times the condition
        // number, not 1e-16.
        sys.set_single_precision_preconditioner(true);
        let mut single = b.clone();
        sys.precondition(&mut single);
        let d = difference(&single, &exact);
        assert!(d > 1e-10 && d < 1e-2, "{d}");
        // Conjugate gradients correct it to the double-precision tolerance in a few
        // iterations, also with the copy a refactorisation makes.
        sys.factorize().unwrap();
        let (x, outcome) = solve_by_last_factor(&mut sys, &b);
        assert!(outcome.converged && outcome.iterations <= 4, "{outcome:?}");
        assert!(difference(&x, &x_true) < 1e-10);
        // Switched off, the preconditioner is the double-precision solve again.
        sys.set_single_precision_preconditioner(false);
        let mut double = b.clone();
        sys.precondition(&mut double);
        assert_eq!(double, exact);
    }
}
