"""Triangle meshes of a floe: :class:`Mesh`, validated by the library, from arrays, the
paper's structured rectangle, the graded Delaunay mesher or a Gmsh file."""

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._arrays import _index_array
from ._types import FloatArray, IndexArray, PathLike
from .geometry import Polygon

#: A refinement zone of :meth:`Mesh.from_polygon`: a segment ``((x0, y0), (x1, y1),
#: half_width)`` or a disc ``((x, y), radius)``, in m.
Zone = Union[Tuple[Sequence[float], Sequence[float], float], Tuple[Sequence[float], float]]


def _pair(value: Sequence[float]) -> Tuple[float, float]:
    return (float(value[0]), float(value[1]))


class Mesh:
    """A validated P1 triangulation of a floe: nodes (m), counter-clockwise triangles, named
    boundary patches. Every mesh is checked when made: indices in range, no repeated nodes in
    a triangle, no zero-area or duplicate triangles, no unused nodes, at most two triangles
    per edge, patch edges on the boundary (``ValueError`` otherwise); clockwise triangles are
    turned (:attr:`reoriented` counts them).

    ``Mesh(nodes, triangles, patches)``: an (n, 2) array of coordinates, an (m, 3) array of
    0-based node indices and ``{name: (k, 2) array of boundary edges}``. Or
    :meth:`rectangle`, :meth:`from_polygon`, :meth:`from_gmsh`.
    """

    def __init__(self, nodes: Any, triangles: Any,
                 patches: Optional[Mapping[str, Any]] = None) -> None:
        try:
            points = np.ascontiguousarray(nodes, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError("`nodes`: expected an (n, 2) array of coordinates") from None
        if points.ndim != 2 or points.shape[1] != 2:
            raise ValueError(f"`nodes`: expected an (n, 2) array of coordinates, got the shape "
                             f"{points.shape}")
        cells = _index_array(triangles, 3, "triangles")
        edges = {str(name): _index_array(e, 2, f"patches[{name!r}]")
                 for name, e in (patches or {}).items()}
        self._native = _native.Mesh(points, cells, edges)

    @classmethod
    def _of(cls, native: _native.Mesh) -> "Mesh":
        mesh = cls.__new__(cls)
        mesh._native = native
        return mesh

    @classmethod
    def rectangle(cls, width: float, height: float, nx: int, ny: int, *,
                  diagonal: str = "right", max_nodes: Optional[int] = None) -> "Mesh":
        """The paper's structured mesh of [0, width] × [0, height] (m): ``nx`` × ``ny``
        squares, each split into two triangles by the ``diagonal`` ("right": lower-left to
        upper-right, the paper's; "left"). Node (i, j) is number j·(nx + 1) + i; the patches
        are the sides ``left``, ``right``, ``bottom`` and ``top``. At most ``max_nodes``
        nodes (by default five million, as :meth:`from_polygon`)."""
        return cls._of(_native.Mesh.rectangle(width, height, nx, ny, diagonal, max_nodes))

    @classmethod
    def from_polygon(cls, polygon: Any, cell_size: float,
                     fine_cell_size: Optional[float] = None, *,
                     refine_near: Sequence[Zone] = (),
                     patches: Optional[Mapping[str, Sequence[Union[int, str]]]] = None,
                     min_angle: Optional[float] = None, grading: Optional[float] = None,
                     max_nodes: Optional[int] = None) -> "Mesh":
        """A graded constrained Delaunay mesh of ``polygon`` (a :class:`Polygon`, or anything
        it takes: a shapely polygon, GeoJSON): cells (longest edges) of at most ``cell_size``
        m, and at most ``fine_cell_size`` m in the zones of ``refine_near`` (segments ``(a,
        b, half_width)`` and discs ``(centre, radius)``), growing away from them by
        ``grading`` m per m (0.3); angles of at least ``min_angle`` degrees (25). The same
        polygon and options give the same mesh on every machine.

        Patches: ``edge-k`` for the outline's edge k (joining vertex k and k + 1 as given),
        ``hole-h-edge-k`` for the holes', and the groups of ``patches``: ``{"left": [3]}``
        names outline edge 3 ``left`` (an entry may also be a patch name such as
        ``"hole-0-edge-1"``)."""
        if not isinstance(polygon, Polygon):
            polygon = Polygon(polygon)
        segments: List[Tuple[Tuple[float, float], Tuple[float, float], float]] = []
        discs: List[Tuple[Tuple[float, float], float]] = []
        for k, zone in enumerate(refine_near):
            if len(zone) == 3:
                segments.append((_pair(zone[0]), _pair(zone[1]), float(zone[2])))
            elif len(zone) == 2:
                discs.append((_pair(zone[0]), float(zone[1])))
            else:
                raise TypeError(f"`refine_near[{k}]`: a zone is (a, b, half_width) or "
                                f"(centre, radius)")
        groups: List[Tuple[str, List[str]]] = []
        for name, parts in (patches or {}).items():
            names = []
            for part in parts:
                if isinstance(part, bool) or not isinstance(part, (int, str)):
                    raise TypeError(f"`patches[{name!r}]`: expected outline edge numbers or "
                                    f"patch names, got {part!r}")
                names.append(part if isinstance(part, str) else f"edge-{part}")
            groups.append((str(name), names))
        native = _native.Mesh.from_polygon(polygon._native, cell_size, fine_cell_size,
                                           segments, discs, min_angle, grading, max_nodes,
                                           groups)
        return cls._of(native)

    @classmethod
    def from_gmsh(cls, path: PathLike) -> "Mesh":
        """The mesh of a Gmsh MSH 4.1 file (ASCII or binary): its 3-node triangles, and its
        1D physical groups as patches named by ``$PhysicalNames``."""
        return cls._of(_native.Mesh.from_gmsh(path))

    def write_gmsh(self, path: PathLike) -> None:
        """Writes the mesh as a Gmsh MSH 4.1 ASCII file, which :meth:`from_gmsh` reads back
        as the same mesh."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self._native.msh_text())

    @property
    def nodes(self) -> FloatArray:
        """The nodes, (n, 2) float64, m: a read-only view of the mesh's own array."""
        return self._native.nodes()

    @property
    def triangles(self) -> IndexArray:
        """The triangles, (m, 3) int64 node indices, counter-clockwise."""
        return self._native.triangles()

    @property
    def patch_names(self) -> List[str]:
        """The names of the boundary patches."""
        return self._native.patch_names

    def patch(self, name: str) -> IndexArray:
        """The boundary edges (k, 2) of the patch called ``name`` (``ValueError`` when there
        is none)."""
        return self._native.patch(name)

    def patch_nodes(self, name: str) -> IndexArray:
        """The nodes of the patch called ``name``, sorted, each once."""
        return self._native.patch_nodes(name)

    def patch_length(self, name: str) -> float:
        """The length of the patch called ``name``, m."""
        return self._native.patch_length(name)

    @property
    def boundary_nodes(self) -> IndexArray:
        """Every boundary node, sorted, each once."""
        return self._native.boundary_nodes()

    @property
    def node_count(self) -> int:
        """The number of nodes."""
        return self._native.node_count

    @property
    def triangle_count(self) -> int:
        """The number of triangles."""
        return self._native.triangle_count

    @property
    def cell_size(self) -> float:
        """The largest side of any triangle's bounding box (the structured mesh's squares),
        m."""
        return self._native.cell_size

    @property
    def reoriented(self) -> int:
        """How many triangles were given clockwise and turned."""
        return self._native.reoriented

    @property
    def quality(self) -> Dict[str, float]:
        """``smallest_cell`` and ``largest_cell`` (the shortest and longest triangle edges,
        m) and ``smallest_angle`` (degrees)."""
        smallest, largest, angle = self._native.quality()
        return {"smallest_cell": smallest, "largest_cell": largest, "smallest_angle": angle}

    def contains(self, point: Sequence[float]) -> bool:
        """Whether the point (x, y) lies inside the floe (holes are outside)."""
        return self._native.contains(_pair(point))

    def __repr__(self) -> str:
        return (f"floecrack.Mesh(nodes={self.node_count}, triangles={self.triangle_count}, "
                f"patches={self.patch_names!r})")
