"""floecrack: phase-field brittle fracture of sea-ice floes, from Python.

A thin layer over the floecrack Rust crate, in two ways that go through the same library:

- **The library**: a :class:`Mesh` (from arrays, the paper's rectangle, a :class:`Polygon`
  or a Gmsh file), a :class:`Problem` on it (thickness, :class:`Material`, Dirichlet
  conditions and loads added by methods), run by :func:`traction_ramp` or
  :func:`displacement_loading` into a :class:`Solution` (the state as numpy arrays, the
  steps, the critical load), and the :func:`fragments` of any phase field.
- **The configuration**: a :class:`Floe` is a configuration dict (the sections and keys of
  the TOML file of ``floecrack run``, see the main README's configuration reference);
  :meth:`Floe.run` returns a :class:`Result`. Also :func:`split` (``floecrack split``) and
  :func:`ensemble` (``floecrack ensemble``).

Runs release the GIL; their fields are numpy arrays, their pieces and cracks geometries
(``shapely.geometry.shape(piece)`` works).

Example::

    import floecrack
    mesh = floecrack.Mesh.rectangle(1000, 1000, 20, 20)
    problem = floecrack.Problem(mesh, thickness=1.0).clamp("right").traction("left", (-1, 0))
    solution = floecrack.traction_ramp(problem, start=5e3, step=5e3)
    print(solution.critical_load, "N/m,", len(solution.fragments().pieces), "pieces")

Bad input raises ``ValueError`` (or ``TypeError``) naming the argument or the key; a run
whose mesh would not fit in memory raises :class:`MemoryLimitError` (a ``ValueError``); a
failure of the solver raises :class:`NumericalError`.
"""

from . import _native
from ._native import Material, MemoryLimitError, NumericalError, RampOptions, SolverOptions
from .ensemble import EnsembleResult, ensemble
from .floe import Floe, split
from .geometry import Polygon
from .mesh import Mesh
from .post import Fragments, fragments
from .problem import Problem
from .protocols import Solution, displacement_loading, traction_ramp
from .result import Crack, Piece, Result

__version__: str = _native.__version__

__all__ = [
    "Crack",
    "EnsembleResult",
    "Floe",
    "Fragments",
    "Material",
    "MemoryLimitError",
    "Mesh",
    "NumericalError",
    "Piece",
    "Polygon",
    "Problem",
    "RampOptions",
    "Result",
    "Solution",
    "SolverOptions",
    "displacement_loading",
    "ensemble",
    "fragments",
    "split",
    "traction_ramp",
    "__version__",
]
