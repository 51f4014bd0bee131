//! Sparse symmetric positive definite systems: the lower-triangular pattern, the
//! fill-reducing ordering and the symbolic Cholesky factor are built once; every solve
//! refills the values in place and refactorises into buffers owned here, so the staggered
//! loop allocates nothing.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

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

/// A symmetric matrix stored by its lower triangle in compressed columns, with a reusable
/// sparse Cholesky factorisation.
pub struct SpdSystem {
    name: &'static str,
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    workspace: MemBuffer,
    factored: bool,
}

impl SpdSystem {
    /// Builds the lower-triangular pattern of an n × n matrix from the unknowns that each
    /// element couples (`usize::MAX` marks a local unknown that is not in the system), and
    /// computes the ordering and the symbolic factor.
    pub fn from_elements<'a>(
        name: &'static str,
        n: usize,
        elements: impl Iterator<Item = &'a [usize]>,
    ) -> Result<SpdSystem, LinalgError> {
        let mut columns: Vec<Vec<usize>> = vec![Vec::new(); n];
        for dofs in elements {
            for &p in dofs {
                if p == usize::MAX {
                    continue;
                }
                for &q in dofs {
                    if q != usize::MAX && q >= p {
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
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| LinalgError::Symbolic(name, format!("{e:?}")))?;
        let factor = vec![0.0; symbolic.len_val()];
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let workspace = MemBuffer::new(req);
        Ok(SpdSystem {
            name,
            n,
            values: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            symbolic,
            factor,
            workspace,
            factored: false,
        })
    }

    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Stored entries of the lower triangle.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.factor.len()
    }

    /// The position of entry (row, col) in [`SpdSystem::values_mut`], for either triangle.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (r, c) = if row >= col { (row, col) } else { (col, row) };
        let start = self.col_ptr[c];
        let rows = &self.row_idx[start..self.col_ptr[c + 1]];
        rows.binary_search(&r).ok().map(|k| start + k)
    }

    /// The stored values (lower triangle), to refill before [`SpdSystem::factorize`].
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    /// Computes the numeric Cholesky factor of the current values.
    pub fn factorize(&mut self) -> Result<(), LinalgError> {
        if !self.values.iter().all(|v| v.is_finite()) {
            return Err(LinalgError::NotFinite(self.name));
        }
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                self.n,
                self.n,
                &self.col_ptr,
                None,
                &self.row_idx,
            ),
            &self.values,
        );
        let stack = MemStack::new(&mut self.workspace);
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map_err(|_| LinalgError::NotPositiveDefinite(self.name))?;
        self.factored = true;
        Ok(())
    }

    /// Solves A x = b in place with the last factorisation (`rhs` holds b, then x).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        assert!(self.factored, "solve before factorize");
        let llt = LltRef::new(&self.symbolic, &self.factor);
        let stack = MemStack::new(&mut self.workspace);
        let n = rhs.len();
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            stack,
        );
    }

    /// y = A x, from the stored lower triangle.
    pub fn multiply(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                let v = self.values[k];
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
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
        let mut sys = SpdSystem::from_elements("test", n, elems.iter().map(|e| &e[..])).unwrap();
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
}
