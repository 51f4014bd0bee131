"""``floecrack ensemble`` from Python: many random floes of one configuration, in parallel."""

import json
import os
import tempfile
from typing import Any, List, Mapping, Optional, Union

import numpy as np

from . import _native
from ._progress import _ensemble_progress
from ._types import EventProgress, FloatArray, JSONDict, PathLike
from .floe import Floe


def ensemble(config: Union[Mapping[str, Any], Floe, None] = None, samples: int = 1,
             seed: int = 1, *, jobs: Optional[int] = None, directory: Optional[PathLike] = None,
             variant: Optional[str] = None, progress: EventProgress = None,
             force: bool = False) -> "EnsembleResult":
    """``floecrack ensemble``: ``samples`` random floes of one configuration, in parallel.

    ``config``: a configuration dict or a :class:`Floe` (its thickness is the paper's random
    network, ``thickness.kind = "dfn"``, unless it sets ``thickness.kind``); floe i draws its
    network from stream (``seed``, i), so the same seed gives the same floes whatever
    ``jobs`` (floes at a time; default one per core). ``directory``: the results folder
    (``floes/<i>.json``, ``results.csv``, ``segments.csv``), resumed when it holds an earlier
    run of the same ensemble; by default a temporary folder, removed afterwards.
    ``variant="most-vertical"`` also runs each floe with only its most vertical segment.
    ``progress``: a tqdm bar of the floes when tqdm is installed (None), nothing (False) or
    a callable given each event dict (``kind`` "started", "finished" or "failed").
    ``force=True`` skips the memory guard, as in :meth:`Floe.run`. A floe of
    :meth:`Floe.from_mesh` has its mesh written to ``mesh.msh`` in ``directory``, which the
    ensemble's ``config.toml`` names; nodal thickness values are refused (``ValueError``):
    every floe of an ensemble draws its own thickness.

    The GIL is released. Ctrl-C lets the floes being computed finish and be recorded, then
    raises ``KeyboardInterrupt``; the folder resumes where it stopped. Returns an
    :class:`EnsembleResult`.
    """
    mesh = None
    if isinstance(config, Floe):
        floe = config
        config = floe.config
        mesh, nodal = floe._data(floe.config)
        if nodal is not None:
            raise ValueError("`config`: an ensemble draws each floe's thickness at random; "
                             "a Floe with nodal thickness values would be the same floe "
                             "every time (run it with Floe.run)")
    if config is not None and not isinstance(config, dict):
        raise TypeError(f"`config`: expected a dict or a Floe, got {type(config).__name__}")
    for name, value in [("samples", samples), ("seed", seed)]:
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"`{name}`: expected an integer, got {value!r}")
        if value < 0:
            raise ValueError(f"`{name}`: must be at least 0, got {value}")
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"`jobs`: must be an integer of at least 1, got {jobs!r}")
    callback, close = _ensemble_progress(progress)
    temporary: Optional["tempfile.TemporaryDirectory[str]"] = None
    if directory is None:
        temporary = tempfile.TemporaryDirectory(prefix="floecrack-ensemble-")
        directory = temporary.name
    try:
        text = _native.run_ensemble(None if config is None else dict(config), samples, seed,
                                    os.fspath(directory), jobs, variant, callback, force, mesh)
    finally:
        close()
        if temporary is not None:
            temporary.cleanup()
    return EnsembleResult(json.loads(text), None if temporary else os.fspath(directory))


class EnsembleResult:
    """The outcome of :func:`ensemble`: ``results`` (one dict per recorded floe, by sample,
    as in ``floes/<i>.json``: ``critical_load`` in N/m or None, ``fractured``, ``fragments``,
    ``mean_thickness``, ``segments``, ...), ``critical_loads`` (a numpy array, NaN for floes
    that did not break), the counts ``members``, ``computed``, ``skipped``, ``fractured``,
    ``failures`` (dicts of ``sample`` and ``message``), ``seconds`` and ``directory`` (None
    for a temporary folder)."""

    def __init__(self, outcome: JSONDict, directory: Optional[str]) -> None:
        self.results: List[JSONDict] = outcome["results"]
        self.members: int = outcome["members"]
        self.computed: int = outcome["computed"]
        self.skipped: int = outcome["skipped"]
        self.fractured: int = outcome["fractured"]
        self.failures: List[JSONDict] = outcome["failures"]
        self.seconds: float = outcome["seconds"]
        self.directory = directory

    @property
    def critical_loads(self) -> FloatArray:
        """The critical loads by sample (N/m), a float64 array with NaN for unbroken floes."""
        return np.array([r["critical_load"] if r["critical_load"] is not None else np.nan
                         for r in self.results], dtype=np.float64)

    def __repr__(self) -> str:
        return (f"floecrack.EnsembleResult(members={self.members}, "
                f"fractured={self.fractured}, failures={len(self.failures)})")
