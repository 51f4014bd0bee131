//! `floecrack._native.Polygon`: a floe outline with holes, validated by
//! [`floecrack::geometry::Polygon::new`].

use floecrack::geometry::{Point, Polygon};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays;

/// A ring of an (n, 2) array of points, m; `what` names it in errors.
fn ring(points: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<Vec<Point>> {
    let view = points.as_array();
    if view.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "`{what}`: expected an (n, 2) array of points (x, y), got {} columns",
            view.ncols()
        )));
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// A validated floe outline with holes, coordinates in m: the outline counter-clockwise,
/// each hole clockwise, no closing point repeated.
#[pyclass(module = "floecrack._native", name = "Polygon", frozen)]
pub(crate) struct PyPolygon {
    pub(crate) polygon: Polygon,
}

#[pymethods]
impl PyPolygon {
    /// The polygon of `outline` (an (n, 2) array of points, m) and `holes` (a list of such
    /// arrays), in either orientation, with or without a repeated closing point. Raises
    /// ValueError naming the ring and the vertex or edge when it is not a valid polygon.
    #[new]
    #[pyo3(signature = (outline, holes=Vec::new()))]
    fn new(
        outline: PyReadonlyArray2<'_, f64>,
        holes: Vec<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let outer = ring(&outline, "outline")?;
        let holes = holes
            .iter()
            .enumerate()
            .map(|(h, points)| ring(points, &format!("holes[{h}]")))
            .collect::<PyResult<Vec<_>>>()?;
        let polygon =
            Polygon::new(outer, holes).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyPolygon { polygon })
    }

    /// The polygon of a GeoJSON text: a Polygon geometry, a Feature whose geometry is one,
    /// or a FeatureCollection with exactly one Polygon feature (x, y in m).
    #[staticmethod]
    fn from_geojson(text: &str) -> PyResult<Self> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("the GeoJSON is not JSON: {e}")))?;
        let polygon =
            Polygon::from_geojson(&value).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyPolygon { polygon })
    }

    /// The outline, counter-clockwise, (n, 2), m.
    fn outline<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        arrays::matrix(py, self.polygon.outer().as_flattened().to_vec(), 2)
    }

    /// The holes, each clockwise, a list of (k, 2) arrays, m.
    fn holes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        self.polygon
            .holes()
            .iter()
            .map(|h| arrays::matrix(py, h.as_flattened().to_vec(), 2))
            .collect()
    }

    /// The area of the ice (the outline's less the holes'), m².
    #[getter]
    fn area(&self) -> f64 {
        self.polygon.area()
    }

    /// The length of all boundaries, m.
    #[getter]
    fn perimeter(&self) -> f64 {
        self.polygon.perimeter()
    }

    /// The centroid of the ice (holes excluded), m.
    #[getter]
    fn centroid(&self) -> (f64, f64) {
        let c = self.polygon.centroid();
        (c[0], c[1])
    }

    /// The bounding box of the outline, ((x_min, y_min), (x_max, y_max)), m.
    #[getter]
    fn bounding_box(&self) -> ((f64, f64), (f64, f64)) {
        let [lo, hi] = self.polygon.bounding_box();
        ((lo[0], lo[1]), (hi[0], hi[1]))
    }

    /// Whether the point (x, y) lies in the ice (inside the outline, outside every hole).
    fn contains(&self, point: [f64; 2]) -> bool {
        self.polygon.contains(point)
    }

    /// The distance from the point (x, y) to the nearest boundary, m.
    fn distance_to_boundary(&self, point: [f64; 2]) -> f64 {
        self.polygon.distance_to_boundary(point)
    }
}
