"""Into which pieces did a floe break: :func:`fragments` of any phase field on a mesh, and
:class:`Fragments` (the pieces and cracks as GeoJSON features, the fragment of each
triangle)."""

import json
from typing import List, Optional, Tuple, Union

import numpy as np

from . import _native
from ._types import FloatArray, IndexArray
from .mesh import Mesh
from .problem import Thickness, _nodal_thickness
from .result import Crack, Piece


class Fragments:
    """The fragments of a phase field: ``pieces`` (a list of :class:`Piece`, polygons with
    their area, perimeter, centroid, second moments, thickness and mass), ``cracks`` (a list
    of :class:`Crack`, the interfaces between pieces) and ``triangle_fragment`` (the piece
    of each triangle, an (m,) int64 array). A triangle is broken when its smallest nodal s
    is below the threshold; each broken one joins the nearest intact piece, so the pieces
    tile the floe."""

    def __init__(self, native: Tuple[str, IndexArray]) -> None:
        text, self.triangle_fragment = native
        features = json.loads(text)["features"]
        self.pieces: List[Piece] = [Piece(f) for f in features
                                    if f["geometry"]["type"] in ("Polygon", "MultiPolygon")]
        self.cracks: List[Crack] = [Crack(f) for f in features
                                    if f["geometry"]["type"] in ("LineString",
                                                                 "MultiLineString")]

    def __len__(self) -> int:
        return len(self.pieces)

    def __repr__(self) -> str:
        return f"floecrack.Fragments(pieces={len(self.pieces)}, cracks={len(self.cracks)})"


def fragments(mesh: Mesh, s: Union[FloatArray, List[float]], *, thickness: Thickness = 1.0,
              density: Optional[float] = None, length_scale: Optional[float] = None,
              phase_threshold: Optional[float] = None,
              min_fragment_area: Optional[float] = None,
              simplify_tolerance: Optional[float] = None) -> Fragments:
    """The fragments of the phase field ``s`` (one value per node) on ``mesh``, with the ice
    ``thickness`` (uniform, per node or ``h(x, y)``, m) and ``density`` (917 kg/m³).

    A triangle is broken when its smallest nodal s is below ``phase_threshold`` (0.5, the
    middle of the crack band); pieces smaller than ``min_fragment_area`` m² merge into a
    neighbour (by default (2·max(h, 2ℓ))² for the mesh's largest cell h and the phase-field
    length ``length_scale`` ℓ, 1 m); ``simplify_tolerance`` (m) simplifies the outlines and
    cracks (Douglas–Peucker, neighbours still fit). Raises ``ValueError`` when ``s`` or the
    thickness does not have one value per node."""
    if not isinstance(mesh, Mesh):
        raise TypeError(f"`mesh`: expected a floecrack.Mesh, got {type(mesh).__name__}")
    try:
        phase = np.ascontiguousarray(s, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("`s`: expected an (n,) array of phase-field values") from None
    if phase.ndim != 1:
        raise ValueError(f"`s`: expected an (n,) array, one value per node; got the shape "
                         f"{phase.shape}")
    return Fragments(_native.fragments(mesh._native, phase, _nodal_thickness(thickness, mesh),
                                       density, length_scale, phase_threshold,
                                       min_fragment_area, simplify_tolerance))
