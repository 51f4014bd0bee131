"""A floe problem built in code with the library's classes, and the same floe through the
configuration.

    pip install ./python
    python examples/python/problem_in_code.py [OUT_DIR]

The paper's 1 km floe on a coarse 20 × 20 mesh, its right edge clamped and its left edge
pulled by a traction raised in steps of 5 kN/m, with a valley of thin ice along x = 500 m
(1 m, 0.5 m at its bottom) given as a function of the node coordinates. What you should
see: it breaks at 65 kN/m, below the uniform floe's 75 kN/m on this mesh, into two pieces
whose areas add up to the floe's 1 km²; the configuration's Floe with the same nodal values
breaks at the same load, bit for bit. OUT_DIR/pieces.geojson holds the pieces.
"""

import json
import pathlib
import sys
import tempfile

import numpy as np
from numpy.typing import NDArray

import floecrack

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="floecrack-"))
out.mkdir(parents=True, exist_ok=True)


def valley(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The thickness, m: 1 m, thinned to 0.5 m along x = 500 m."""
    h: NDArray[np.float64] = 1.0 - 0.5 * np.exp(-(((x - 500.0) / 60.0) ** 2))
    return h


mesh = floecrack.Mesh.rectangle(1000.0, 1000.0, 20, 20)
problem = (floecrack.Problem(mesh, thickness=valley)
           .clamp("right")
           .traction("left", (-1.0, 0.0)))  # the unit traction: the load factor is L in N/m
solution = floecrack.traction_ramp(problem, start=5e3, step=5e3, progress=False)
assert solution.critical_load is not None, "the floe held up to the ramp's last load"
print(f"built in code: critical load {solution.critical_load / 1e3:.0f} kN/m after "
      f"{len(solution.steps)} load steps")
pieces = solution.fragments()
for piece in pieces.pieces:
    print(f"  piece of {piece.area:.0f} m², centroid ({piece.centroid[0]:.0f}, "
          f"{piece.centroid[1]:.0f}) m, mean thickness {piece.mean_thickness:.2f} m")
assert len(pieces) == 2
assert abs(sum(p.area for p in pieces.pieces) - 1e6) < 1e-6

nodes = mesh.nodes
floe = floecrack.Floe.rectangle(1000.0, 1000.0, 20, 20,
                                thickness=valley(nodes[:, 0], nodes[:, 1]))
result = floe.ramp(start=5e3, step=5e3, progress=False)
print(f"the configuration: critical load {result.critical_load} N/m")
assert result.critical_load == solution.critical_load

features = [{"type": "Feature", "geometry": p.__geo_interface__, "properties": p.properties}
            for p in pieces.pieces]
(out / "pieces.geojson").write_text(json.dumps({"type": "FeatureCollection",
                                                "features": features}))
print(f"pieces in {out}")
