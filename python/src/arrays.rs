//! numpy arrays of the native objects' data: owned copies, and read-only views of memory a
//! frozen native object owns (no copy; the object is kept alive as the array's base).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::PyClass;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A (rows, columns) array owning `values` (no copy).
pub(crate) fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    columns: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = values.len() / columns;
    PyArray1::from_vec(py, values).reshape([rows, columns])
}

/// Node indices as an int64 (k, N) array.
pub(crate) fn index_matrix<'py, const N: usize>(
    py: Python<'py>,
    rows: &[[usize; N]],
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let flat = rows.iter().flatten().map(|&k| k as i64).collect();
    matrix(py, flat, N)
}

/// Node indices as an int64 (k,) array.
pub(crate) fn index_vector<'py>(py: Python<'py>, nodes: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, nodes.iter().map(|&k| k as i64).collect())
}

/// A read-only numpy array of `columns` columns (1: a vector) over `values`, without a copy,
/// with `owner` kept alive as the array's base.
///
/// # Safety
/// `values` must be memory that `owner` owns and never changes: a field of a frozen pyclass
/// that no method mutates. The array holds a reference to `owner`, so the memory outlives
/// it, and it is made read-only before Python sees it, so nothing writes through it.
pub(crate) unsafe fn borrowed<'py, T: PyClass>(
    owner: &Bound<'py, T>,
    values: &[f64],
    columns: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let view = numpy::ndarray::ArrayView1::from(values);
    // SAFETY: the caller guarantees that `owner` owns `values` unchanged for its lifetime.
    let array = unsafe { PyArray1::borrow_from_array(&view, owner.clone().into_any()) };
    let kwargs = PyDict::new(owner.py());
    kwargs.set_item("write", false)?;
    array.call_method("setflags", (), Some(&kwargs))?;
    if columns == 1 {
        Ok(array.into_any())
    } else {
        Ok(array.reshape([values.len() / columns, columns])?.into_any())
    }
}
