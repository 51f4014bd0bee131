//! `floecrack._native.Mesh`: a validated triangulation with named boundary patches
//! ([`floecrack::mesh::Mesh`]), made from arrays, as the paper's structured rectangle, by the
//! graded Delaunay mesher from a polygon, or read from a Gmsh file.

use floecrack::io::config::COORDINATE_LIMIT;
use floecrack::mesh::{Diagonal, Mesh, MeshOptions, Patch, RefinementZone, gmsh};
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

use crate::choices::choice;
use crate::geometry::PyPolygon;
use crate::{arrays, mesh_from_arrays};

/// A validated P1 triangulation of a floe (m), its triangles counter-clockwise, with named
/// boundary patches.
#[pyclass(module = "floecrack._native", name = "Mesh", frozen)]
pub(crate) struct PyMesh {
    pub(crate) mesh: Mesh,
}

/// The smallest side ratio of the structured mesh's cells: thinner cells are degenerate to
/// round-off ([`Mesh::new`] refuses triangles of area below 1e-12 of their longest edge
/// squared).
const MIN_CELL_ASPECT: f64 = 1e-6;

impl PyMesh {
    /// The patch called `name`, or ValueError listing the patches.
    fn named(&self, name: &str) -> PyResult<&Patch> {
        self.mesh.patch(name).ok_or_else(|| {
            let names: Vec<&str> = self
                .mesh
                .patches()
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            PyValueError::new_err(format!(
                "no boundary patch is called `{name}`; the mesh has {}",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ))
        })
    }
}

#[pymethods]
impl PyMesh {
    /// The mesh of `nodes` ((n, 2), m), `triangles` ((m, 3) node indices, either orientation:
    /// clockwise ones are turned) and `patches` ({name: (k, 2) boundary edges}). Raises
    /// ValueError for indices out of range, degenerate or duplicate triangles, unused nodes,
    /// non-manifold edges and patch edges off the boundary.
    #[new]
    #[pyo3(signature = (nodes, triangles, patches=None))]
    fn new(
        py: Python<'_>,
        nodes: PyReadonlyArray2<'_, f64>,
        triangles: PyReadonlyArray2<'_, i64>,
        patches: Option<Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let patches = patches.unwrap_or_else(|| PyDict::new(py));
        Ok(PyMesh {
            mesh: mesh_from_arrays(&nodes, &triangles, &patches)?,
        })
    }

    /// The paper's structured mesh of [0, width] × [0, height] (m): nx × ny squares, each
    /// split into two triangles by the `diagonal` ("right": lower-left to upper-right, the
    /// paper's; "left"), node (i, j) numbered j·(nx + 1) + i, patches `left`, `right`,
    /// `bottom` and `top`. At most `max_nodes` nodes (default: the polygon mesher's).
    #[staticmethod]
    #[pyo3(signature = (width, height, nx, ny, diagonal="right", max_nodes=None))]
    fn rectangle(
        width: f64,
        height: f64,
        nx: usize,
        ny: usize,
        diagonal: &str,
        max_nodes: Option<usize>,
    ) -> PyResult<Self> {
        let diagonal: Diagonal = choice("diagonal", diagonal)?;
        for (name, side) in [("width", width), ("height", height)] {
            if !(side.is_finite() && side > 0.0 && side <= COORDINATE_LIMIT) {
                return Err(PyValueError::new_err(format!(
                    "`{name}`: must be a positive length of at most {COORDINATE_LIMIT:e} m, got {side}"
                )));
            }
        }
        for (name, n) in [("nx", nx), ("ny", ny)] {
            if n == 0 {
                return Err(PyValueError::new_err(format!(
                    "`{name}`: must be at least 1, got 0"
                )));
            }
        }
        let max_nodes = max_nodes.unwrap_or(MeshOptions::default().max_nodes);
        let nodes = (nx as u128 + 1) * (ny as u128 + 1);
        if nodes > max_nodes as u128 {
            return Err(PyValueError::new_err(format!(
                "a {nx} × {ny} mesh has {nodes} nodes, more than max_nodes = {max_nodes}"
            )));
        }
        let (a, b) = (width / nx as f64, height / ny as f64);
        if a.min(b) < MIN_CELL_ASPECT * a.max(b) {
            return Err(PyValueError::new_err(format!(
                "cells of {a} × {b} m are too thin (sides in a ratio below {MIN_CELL_ASPECT:e})"
            )));
        }
        Ok(PyMesh {
            mesh: Mesh::rectangle(width, height, nx, ny, diagonal),
        })
    }

    /// A graded constrained Delaunay mesh of `polygon`: cells (longest edges) at most
    /// `cell_size` m, at most `fine_cell_size` m within the refinement zones `segments`
    /// ((a, b, half_width): every point within half_width m of the segment from a to b) and
    /// `discs` ((centre, radius)), growing away from them at `grading` m per m; angles at
    /// least `min_angle` degrees. Patches: `edge-k` for the outline's edge k (joining vertex
    /// k and k + 1 as given), `hole-h-edge-k` for the holes' edges, and the groups of
    /// `patches` ([(name, [patch names])]).
    #[staticmethod]
    #[pyo3(signature = (polygon, cell_size, fine_cell_size=None, segments=Vec::new(), discs=Vec::new(), min_angle=None, grading=None, max_nodes=None, patches=Vec::new()))]
    #[allow(clippy::too_many_arguments)]
    fn from_polygon(
        py: Python<'_>,
        polygon: PyRef<'_, PyPolygon>,
        cell_size: f64,
        fine_cell_size: Option<f64>,
        segments: Vec<([f64; 2], [f64; 2], f64)>,
        discs: Vec<([f64; 2], f64)>,
        min_angle: Option<f64>,
        grading: Option<f64>,
        max_nodes: Option<usize>,
        patches: Vec<(String, Vec<String>)>,
    ) -> PyResult<Self> {
        let defaults = MeshOptions::default();
        let mut refine_near: Vec<RefinementZone> = segments
            .into_iter()
            .map(|(a, b, half_width)| RefinementZone::segment(a, b, half_width))
            .collect();
        refine_near.extend(
            discs
                .into_iter()
                .map(|(centre, radius)| RefinementZone::disc(centre, radius)),
        );
        let options = MeshOptions {
            cell_size,
            min_angle_deg: min_angle.unwrap_or(defaults.min_angle_deg),
            fine_cell_size,
            refine_near,
            grading: grading.unwrap_or(defaults.grading),
            max_nodes: max_nodes.unwrap_or(defaults.max_nodes),
        };
        let polygon = polygon.polygon.clone();
        let (mut mesh, _) = py
            .detach(|| Mesh::from_polygon(&polygon, &options))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        for (name, parts) in patches {
            let mut edges = Vec::new();
            for part in &parts {
                let patch = mesh.patch(part).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "`patches[{name:?}]`: the mesh has no patch `{part}` (the outline's \
                         edges are edge-0 to edge-{})",
                        polygon.outer().len() - 1
                    ))
                })?;
                edges.extend_from_slice(&patch.edges);
            }
            mesh.add_patch(Patch::new(name, edges))
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        Ok(PyMesh { mesh })
    }

    /// The mesh of a Gmsh MSH 4.1 file (ASCII or binary): its 3-node triangles, and its 1D
    /// physical groups as patches named by `$PhysicalNames`.
    #[staticmethod]
    fn from_gmsh(path: PathBuf) -> PyResult<Self> {
        let mesh = floecrack::io::input::read_msh(&path)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyMesh { mesh })
    }

    /// The MSH 4.1 text of the mesh, which `from_gmsh` reads back as the same mesh.
    fn msh_text(&self) -> PyResult<String> {
        gmsh::msh_text(&self.mesh).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Node coordinates (n, 2), m: a read-only view of the mesh's own array.
    fn nodes<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let nodes = slf.get().mesh.nodes().as_flattened();
        // SAFETY: the frozen mesh object owns its mesh, which no method changes.
        unsafe { arrays::borrowed(slf, nodes, 2) }
    }

    /// Triangles (m, 3) as node indices, counter-clockwise.
    fn triangles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        arrays::index_matrix(py, self.mesh.triangles())
    }

    /// The names of the boundary patches, in the mesh's order.
    #[getter]
    fn patch_names(&self) -> Vec<String> {
        self.mesh.patches().iter().map(|p| p.name.clone()).collect()
    }

    /// The edges (k, 2) of the patch called `name`, in its order.
    fn patch<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray2<i64>>> {
        arrays::index_matrix(py, &self.named(name)?.edges)
    }

    /// The nodes of the patch called `name`, sorted, each once.
    fn patch_nodes<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<i64>>> {
        self.named(name)?;
        let nodes = self.mesh.patch_nodes(name).unwrap_or_default();
        Ok(arrays::index_vector(py, &nodes))
    }

    /// The length of the patch called `name`, m.
    fn patch_length(&self, name: &str) -> PyResult<f64> {
        self.named(name)?;
        Ok(self.mesh.patch_length(name))
    }

    /// Every boundary node, sorted, each once.
    fn boundary_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arrays::index_vector(py, &self.mesh.boundary_nodes())
    }

    /// The number of nodes.
    #[getter]
    fn node_count(&self) -> usize {
        self.mesh.node_count()
    }

    /// The number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.mesh.triangles().len()
    }

    /// The largest side of any triangle's bounding box (the structured mesh's squares), m.
    #[getter]
    fn cell_size(&self) -> f64 {
        self.mesh.cell_size()
    }

    /// How many triangles were given clockwise and turned.
    #[getter]
    fn reoriented(&self) -> usize {
        self.mesh.reoriented()
    }

    /// The shortest and longest triangle edges (m) and the smallest angle (degrees).
    fn quality(&self) -> (f64, f64, f64) {
        let q = self.mesh.quality();
        (q.smallest_cell, q.largest_cell, q.smallest_angle)
    }

    /// Whether the point (x, y) lies inside the floe (holes are outside).
    fn contains(&self, point: [f64; 2]) -> bool {
        self.mesh.contains(point)
    }
}
