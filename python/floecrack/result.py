"""The outcome of a configuration run: :class:`Result` (fields as numpy arrays, the summary,
the pieces and cracks, plots and the command line's files) and the GeoJSON features
:class:`Piece` and :class:`Crack`."""

import copy
import json
import os
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, TypeVar

from . import _native
from ._plot import _phase_plot
from ._types import FloatArray, IndexArray, JSONDict, PathLike

if TYPE_CHECKING:
    from matplotlib.axes import Axes

T = TypeVar("T")


class _Feature:
    """A GeoJSON feature of ``fragments.geojson``: its geometry through
    ``__geo_interface__`` and its properties as attributes."""

    def __init__(self, feature: JSONDict) -> None:
        self._feature = feature
        self.properties: JSONDict = dict(feature.get("properties") or {})

    @property
    def __geo_interface__(self) -> JSONDict:
        """The GeoJSON geometry (``shapely.geometry.shape(self)`` makes it a shapely one)."""
        geometry: JSONDict = copy.deepcopy(self._feature["geometry"])
        return geometry

    def __getattr__(self, name: str) -> Any:
        properties = self.__dict__.get("properties", {})
        if name in properties:
            return properties[name]
        raise AttributeError(f"{type(self).__name__} has no attribute {name!r}")

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v!r}" for k, v in self.properties.items()
                          if not isinstance(v, (list, dict)))
        return f"{type(self).__name__}({shown})"


class Piece(_Feature):
    """One fragment of the final state: a polygon (``__geo_interface__``) with the properties
    of ``fragments.geojson`` as attributes: ``area`` (m²), ``perimeter`` (m), ``centroid``
    ([x, y], m), the second moments ``ixx``, ``iyy``, ``ixy`` (m⁴), ``mean_thickness`` and
    ``min_thickness`` (m), ``mass`` (kg); ``properties`` holds them all as a dict."""


class Crack(_Feature):
    """One crack, the interface between two pieces: a line (``__geo_interface__``) with the
    properties of ``fragments.geojson`` as attributes: ``length`` (m), ``spans`` (whether it
    runs from boundary to boundary), ``orientation_deg``, ``fragments`` (the two pieces'
    indices); ``properties`` holds them all as a dict."""


class Result:
    """A finished run: the fields as numpy arrays, the summary, the pieces and cracks.

    Arrays: ``u`` (n, 2) displacements (m), ``s`` (n,) the phase field (1 intact, 0
    broken), ``h`` (n,) the thickness (m) and ``nodes`` (n, 2) float64 (m) are read-only
    views of the run's own arrays (no copy; ``.copy()`` one to change it); ``stress``
    (m, 3) the degraded membrane stress per triangle (xx, yy, xy; N/m) and ``triangles``
    (m, 3) int64 are computed once.
    """

    def __init__(self, run: _native.Run) -> None:
        self._run = run
        self._cache: Dict[str, Any] = {}

    def _get(self, name: str, make: Callable[[], T]) -> T:
        if name not in self._cache:
            self._cache[name] = make()
        value: T = self._cache[name]
        return value

    @property
    def u(self) -> FloatArray:
        """Displacements, (n, 2) float64, m."""
        return self._get("u", self._run.displacement)

    @property
    def s(self) -> FloatArray:
        """The phase field per node, (n,) float64: 1 intact ice, 0 fully broken."""
        return self._get("s", self._run.phase_field)

    @property
    def h(self) -> FloatArray:
        """The thickness per node, (n,) float64, m."""
        return self._get("h", self._run.thickness)

    @property
    def stress(self) -> FloatArray:
        """The degraded membrane stress per triangle, (m, 3) float64: xx, yy, xy, N/m."""
        return self._get("stress", self._run.stress)

    @property
    def nodes(self) -> FloatArray:
        """The mesh's nodes, (n, 2) float64, m."""
        return self._get("nodes", self._run.nodes)

    @property
    def triangles(self) -> IndexArray:
        """The mesh's triangles, (m, 3) int64 node indices, counter-clockwise."""
        return self._get("triangles", self._run.triangles)

    @property
    def summary(self) -> JSONDict:
        """The dict of ``summary.json``: the outcome, the load steps, warnings, the mesh,
        the thickness, timings and the fragments."""
        summary: JSONDict = self._get("summary", lambda: json.loads(self._run.summary_json()))
        return copy.deepcopy(summary)

    @property
    def config(self) -> JSONDict:
        """The resolved configuration of the run, as a dict (the run's ``config.toml``, less
        the files :meth:`write` adds for a mesh or nodal thickness given in memory)."""
        config: JSONDict = json.loads(self._run.config_json())
        return config

    @property
    def fractured(self) -> bool:
        """Whether the floe broke."""
        return bool(self.summary["fractured"])

    @property
    def critical_load(self) -> Optional[float]:
        """The first load at which the floe broke: the traction (N/m) of the paper's ramp or,
        with ``loads``, the load factor; None when it did not break on a ramp."""
        summary = self.summary
        value: Optional[float] = summary.get("critical_load_factor")
        if value is None:
            value = summary.get("critical_load")
        return value

    @property
    def warnings(self) -> List[str]:
        """The run's warnings (as the command line prints them), a list of strings."""
        return list(self.summary["warnings"])

    def _features(self) -> List[JSONDict]:
        def read() -> List[JSONDict]:
            features: List[JSONDict] = json.loads(self._run.fragments_json())["features"]
            return features

        return self._get("features", read)

    @property
    def pieces(self) -> List[Piece]:
        """The fragments of the final state, a list of :class:`Piece` (one when it held)."""
        return [Piece(f) for f in self._features()
                if f["geometry"]["type"] in ("Polygon", "MultiPolygon")]

    @property
    def cracks(self) -> List[Crack]:
        """The cracks of the final state, a list of :class:`Crack`."""
        return [Crack(f) for f in self._features()
                if f["geometry"]["type"] in ("LineString", "MultiLineString")]

    def plot(self, ax: Optional["Axes"] = None, *, cmap: str = "viridis",
             outline: str = "crimson") -> "Axes":
        """Draws the phase field s on the mesh (a ``tripcolor``, 0 broken to 1 intact) with
        the pieces outlined, on ``ax`` (the current axes when None); returns the axes.
        Needs matplotlib."""
        return _phase_plot(ax, self.nodes, self.triangles, self.s, self.pieces, cmap, outline,
                           "Result.plot")

    def write(self, directory: PathLike) -> None:
        """Writes the command line's files into ``directory`` (created when missing):
        ``config.toml``, ``fields.vtu``, ``thickness.png``, ``phase.png``, ``ramp.png`` for a
        ramp, ``fragments.geojson`` when it broke and, last, ``summary.json``. A mesh or
        nodal thickness given as arrays (:meth:`Floe.from_mesh`, ``thickness=`` an array) is
        written to ``mesh.msh`` (Gmsh MSH 4.1) and ``thickness.csv`` there, replacing files
        of those names, and ``config.toml`` names them, so that ``floecrack run
        DIR/config.toml`` runs the same floe."""
        self._run.write(os.fspath(directory))

    def __repr__(self) -> str:
        summary = self.summary
        return (f"floecrack.Result(fractured={summary['fractured']}, "
                f"critical_load={self.critical_load!r}, pieces={summary['fragments']['count']}, "
                f"nodes={summary['mesh']['nodes']})")
