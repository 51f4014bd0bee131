"""floecrack: phase-field brittle fracture of sea-ice floes, from Python.

A thin layer over the floecrack Rust crate: a :class:`Floe` is a configuration (the same
sections and keys as the TOML file of ``floecrack run``, see the main README's configuration
reference), :meth:`Floe.run` solves it with the GIL released and returns a :class:`Result`
whose fields are numpy arrays and whose pieces and cracks are geometries
(``shapely.geometry.shape(piece)`` works).

Also :func:`split` (``floecrack split``) and :func:`ensemble` (``floecrack ensemble``).

Example::

    import floecrack
    floe = floecrack.Floe.rectangle(1000, 1000, 20, 20)
    result = floe.ramp(start=5e3, step=5e3)
    print(result.critical_load, "N/m", len(result.pieces), "pieces")

Bad input raises ``ValueError`` (or ``TypeError``) with the command line's message, naming
the key; a failure of the solver raises :class:`NumericalError`.
"""

from . import _native
from ._native import NumericalError
from .ensemble import EnsembleResult, ensemble
from .floe import Floe, split
from .result import Crack, Piece, Result

__version__: str = _native.__version__

__all__ = [
    "Crack",
    "EnsembleResult",
    "Floe",
    "NumericalError",
    "Piece",
    "Result",
    "ensemble",
    "split",
    "__version__",
]
