"""GeoJSON and shapely input: the polygon dict of a geometry argument, its rings as lists,
numpy values as plain ones."""

from typing import Any, List, Sequence

from ._types import JSONDict


def _geometry(geometry: Any, argument: str = "geometry") -> JSONDict:
    """The GeoJSON Polygon dict of ``geometry``: an object with ``__geo_interface__`` (a
    shapely Polygon) or a GeoJSON Polygon, Feature or FeatureCollection with one polygon."""
    if hasattr(geometry, "__geo_interface__"):
        geometry = geometry.__geo_interface__
    if not isinstance(geometry, dict):
        raise TypeError(
            f"`{argument}`: expected a GeoJSON dict or an object with __geo_interface__ "
            f"(a shapely Polygon), got {type(geometry).__name__}"
        )
    kind = geometry.get("type")
    if kind == "FeatureCollection":
        features = geometry.get("features") or []
        if len(features) != 1:
            raise ValueError(
                f"`{argument}`: a FeatureCollection must hold exactly one feature, "
                f"it holds {len(features)}"
            )
        return _geometry(features[0], argument)
    if kind == "Feature":
        return _geometry(geometry.get("geometry"), argument)
    if kind != "Polygon":
        raise ValueError(f"`{argument}`: expected a Polygon, got a {kind!r} geometry")
    return geometry


def _ring(points: Sequence[Sequence[float]]) -> List[List[float]]:
    """A GeoJSON ring as a list of [x, y] without the repeated closing vertex."""
    ring = [[float(p[0]), float(p[1])] for p in points]
    if len(ring) > 1 and ring[0] == ring[-1]:
        ring.pop()
    return ring


def _plain(value: Any) -> Any:
    """A GeoJSON-like value with tuples as lists and numpy numbers as floats."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return value.tolist()
    return value
