"""Floe outlines: :class:`Polygon`, validated by the library (rings simple, holes inside the
outline and apart), from point arrays, shapely polygons or GeoJSON."""

import json
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from . import _native
from ._geo import _geometry, _plain
from ._types import FloatArray, JSONDict


def _points(points: Any, argument: str) -> FloatArray:
    """An (n, 2) float64 array of the points ``points`` (m)."""
    try:
        array = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"`{argument}`: expected an (n, 2) array of points (x, y)") from None
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"`{argument}`: expected an (n, 2) array of points (x, y), got the "
                         f"shape {array.shape}")
    return np.ascontiguousarray(array)


class Polygon:
    """A floe outline with holes, coordinates in m, valid by construction: each ring simple
    (at least three distinct points, no two edges meeting but neighbours at their shared
    vertex), holes strictly inside the outline and apart from each other. The outline is
    stored counter-clockwise and the holes clockwise (the ice on the left of every ring);
    vertex 0 of each ring stays the caller's vertex 0.

    ``Polygon(outline, holes)`` takes (n, 2) arrays of points, in either orientation, with
    or without a repeated closing point; ``Polygon(shapely_polygon)`` or
    ``Polygon(geojson_dict)`` take a geometry (anything with ``__geo_interface__``, or a
    GeoJSON Polygon, Feature or FeatureCollection of one polygon). An invalid polygon raises
    ``ValueError`` naming the ring and the vertex or edge. ``shapely.geometry.shape(polygon)``
    gives it back to shapely (``__geo_interface__``).
    """

    def __init__(self, outline: Any, holes: Sequence[Any] = ()) -> None:
        if hasattr(outline, "__geo_interface__") or isinstance(outline, dict):
            if len(holes):
                raise TypeError("`holes`: a geometry brings its own holes")
            text = json.dumps(_plain(_geometry(outline, "outline")))
            self._native = _native.Polygon.from_geojson(text)
        else:
            rings = [_points(h, f"holes[{k}]") for k, h in enumerate(holes)]
            self._native = _native.Polygon(_points(outline, "outline"), rings)

    @property
    def outline(self) -> FloatArray:
        """The outline, counter-clockwise, (n, 2) float64, m."""
        return self._native.outline()

    @property
    def holes(self) -> List[FloatArray]:
        """The holes, each clockwise, a list of (k, 2) float64 arrays, m."""
        return self._native.holes()

    @property
    def area(self) -> float:
        """The area of the ice (the outline's less the holes'), m²."""
        return self._native.area

    @property
    def perimeter(self) -> float:
        """The length of all boundaries, the outline's and the holes', m."""
        return self._native.perimeter

    @property
    def centroid(self) -> Tuple[float, float]:
        """The centroid of the ice (holes excluded), m."""
        return self._native.centroid

    @property
    def bounding_box(self) -> Tuple[Tuple[float, float], Tuple[float, float]]:
        """The outline's bounding box ((x_min, y_min), (x_max, y_max)), m."""
        return self._native.bounding_box

    def contains(self, point: Sequence[float]) -> bool:
        """Whether the point (x, y) lies in the ice (points on a boundary may count either
        way)."""
        return self._native.contains((float(point[0]), float(point[1])))

    def distance_to_boundary(self, point: Sequence[float]) -> float:
        """The distance from the point (x, y) to the nearest boundary, m."""
        return self._native.distance_to_boundary((float(point[0]), float(point[1])))

    @property
    def __geo_interface__(self) -> JSONDict:
        """The GeoJSON Polygon, its rings closed (``shapely.geometry.shape(self)``)."""

        def closed(ring: FloatArray) -> List[List[float]]:
            points: List[List[float]] = ring.tolist()
            return points + points[:1]

        geometry: Dict[str, Any] = {
            "type": "Polygon",
            "coordinates": [closed(self.outline)] + [closed(h) for h in self.holes],
        }
        return geometry

    def __repr__(self) -> str:
        return (f"floecrack.Polygon({len(self.outline)} vertices, {len(self.holes)} holes, "
                f"area={self.area!r})")
