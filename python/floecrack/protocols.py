"""Runs of a :class:`~floecrack.Problem` by the library's protocols: :func:`traction_ramp`
(the load factor raised until the floe breaks) and :func:`displacement_loading` (one
minimisation at the prescribed displacements), and their :class:`Solution`."""

import json
from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import RampOptions, SolverOptions
from ._plot import _phase_plot
from ._progress import _run_with_progress
from ._types import FloatArray, JSONDict, StepProgress
from .mesh import Mesh
from .post import Fragments
from .problem import Problem

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: The force a run reports as each step's ``reaction``: ``(patch, (dx, dy))``, the force
#: through the patch along the direction, or (2n,) weights of the displacement dofs (x and y
#: of node 0, then of node 1, ...).
Probe = Union[Tuple[str, Sequence[float]], FloatArray, Sequence[float]]


def _probe(probe: Optional[Probe]) -> Union[None, Tuple[str, Tuple[float, float]], FloatArray]:
    """The probe as the native runs take it."""
    if probe is None:
        return None
    if isinstance(probe, tuple) and len(probe) == 2 and isinstance(probe[0], str):
        direction = probe[1]
        return (probe[0], (float(direction[0]), float(direction[1])))
    try:
        weights = np.ascontiguousarray(probe, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("`probe`: expected (patch, (dx, dy)) or an array of dof "
                        "weights") from None
    if weights.ndim != 1:
        raise ValueError(f"`probe`: dof weights are a (2n,) array, got the shape "
                         f"{weights.shape}")
    return weights


def _checked(problem: Problem, solver: Optional[SolverOptions]) -> None:
    if not isinstance(problem, Problem):
        raise TypeError(f"`problem`: expected a floecrack.Problem, got {type(problem).__name__}")
    if solver is not None and not isinstance(solver, SolverOptions):
        raise TypeError(f"`solver`: expected a floecrack.SolverOptions, got "
                        f"{type(solver).__name__}")


class Solution:
    """A finished run of a :class:`~floecrack.Problem`: its final state and its load steps.

    Arrays: ``u`` (n, 2) displacements (m), ``s`` (n,) the phase field (1 intact, 0
    broken) and ``h`` (n,) the thickness (m) are read-only views of the solver's own arrays
    (no copy); ``stress`` (m, 3) is the degraded membrane stress per triangle (xx, yy, xy;
    N/m). ``steps``: one dict per load step, as in ``summary.json`` (``load``,
    ``iterations``, ``converged``, ``min_phase``, ``max_displacement``, ``reaction``, the
    energies, ``fractured``, ``seconds``). ``critical_load``: the first load factor at which
    the floe broke (a ramp's; None when it held), ``intact_reaction``: the intact floe's
    reaction (displacement loading).
    """

    def __init__(self, problem: Problem, native: _native.Solution) -> None:
        self._problem = problem
        self._native = native
        self._steps: List[JSONDict] = json.loads(native.steps_json())

    @property
    def problem(self) -> Problem:
        """The problem that was run."""
        return self._problem

    @property
    def mesh(self) -> Mesh:
        """The problem's mesh."""
        return self._problem.mesh

    @property
    def u(self) -> FloatArray:
        """Displacements, (n, 2) float64, m."""
        return self._native.displacement()

    @property
    def s(self) -> FloatArray:
        """The phase field per node, (n,) float64: 1 intact ice, 0 fully broken."""
        return self._native.phase_field()

    @property
    def h(self) -> FloatArray:
        """The thickness per node, (n,) float64, m."""
        return self._native.thickness()

    @property
    def stress(self) -> FloatArray:
        """The degraded membrane stress per triangle, (m, 3) float64: xx, yy, xy, N/m."""
        return self._native.stress()

    @property
    def steps(self) -> List[JSONDict]:
        """The load steps in the order they ran, one dict each (a copy)."""
        return [dict(step) for step in self._steps]

    @property
    def critical_load(self) -> Optional[float]:
        """The first load factor at which the floe broke (for a unit traction, N/m), or None
        (it held, or the run was displacement loading)."""
        return self._native.critical_load

    @property
    def intact_reaction(self) -> Optional[float]:
        """The intact floe's (s ≡ 1) reaction at the prescribed displacement, N
        (displacement loading; None for a ramp)."""
        return self._native.intact_reaction

    @property
    def fractured(self) -> bool:
        """Whether the floe broke (the last step's fracture test held)."""
        return self._native.fractured

    @property
    def elastic_energy(self) -> float:
        """The elastic energy of the final state, J."""
        return self._native.elastic_energy

    @property
    def surface_energy(self) -> float:
        """The crack-surface energy of the final state, J."""
        return self._native.surface_energy

    def fragments(self, *, phase_threshold: Optional[float] = None,
                  min_fragment_area: Optional[float] = None,
                  simplify_tolerance: Optional[float] = None) -> Fragments:
        """The fragments of the final state (see :func:`floecrack.fragments`), with the run's
        own thickness, density and ℓ."""
        return Fragments(self._native.fragments(phase_threshold, min_fragment_area,
                                                simplify_tolerance))

    def plot(self, ax: Optional["Axes"] = None, *, cmap: str = "viridis",
             outline: str = "crimson") -> "Axes":
        """Draws the phase field s on the mesh with the fragments outlined, on ``ax`` (the
        current axes when None); returns the axes. Needs matplotlib."""
        return _phase_plot(ax, self.mesh.nodes, self.mesh.triangles, self.s,
                           self.fragments().pieces, cmap, outline, "Solution.plot")

    def __repr__(self) -> str:
        return (f"floecrack.Solution(steps={len(self._steps)}, fractured={self.fractured}, "
                f"critical_load={self.critical_load!r})")


def traction_ramp(problem: Problem, options: Optional[RampOptions] = None, *,
                  probe: Optional[Probe] = None, solver: Optional[SolverOptions] = None,
                  progress: StepProgress = None, force: bool = False,
                  **ramp: Any) -> Solution:
    """Raises the load factor of ``problem``'s loads through a ramp until the floe breaks,
    each step minimised by the staggered iteration; returns the :class:`Solution`, whose
    :attr:`Solution.critical_load` is the first load factor at which it broke.

    The ramp is ``options`` (a :class:`~floecrack.RampOptions`) or the keywords of
    :class:`~floecrack.RampOptions` (``start=1e3, step=1e3, max=8e4, search="bisect"``,
    ...), by default the paper's 5, 10, … ≤ 100 kN/m with its fracture test (min s < 1e-3
    and max |u| > 1 m). For a load of unit traction the load factor is the traction, N/m.
    ``probe``: the force each step reports as its ``reaction`` (``(patch, (dx, dy))``, or
    (2n,) dof weights); by default the force through the loaded nodes along the net load.
    ``solver``: a :class:`~floecrack.SolverOptions` (the library's fast defaults).

    ``progress``, ``force``, Ctrl-C and the GIL are as in :meth:`Floe.run`: a mesh whose
    memory estimate exceeds what is available raises :class:`~floecrack.MemoryLimitError`
    unless ``force=True``; a failure of the solver raises :class:`NumericalError`.
    """
    _checked(problem, solver)
    if options is not None and ramp:
        raise TypeError("give the ramp as `options` or as keywords, not both")
    if options is None:
        options = RampOptions(**ramp)
    elif not isinstance(options, RampOptions):
        raise TypeError(f"`options`: expected a floecrack.RampOptions, got "
                        f"{type(options).__name__}")
    ramp_options = options
    native_probe = _probe(probe)
    steps = ramp_options.count if ramp_options.search == "ramp" else None
    return _run_with_progress(
        progress, lambda: steps,
        lambda callback: Solution(problem, _native.traction_ramp(
            problem._native, ramp_options, native_probe, solver, callback, force)))


def displacement_loading(problem: Problem, *, probe: Optional[Probe] = None,
                         tolerance: Optional[float] = None,
                         max_iterations: Optional[int] = None,
                         min_phase: Optional[float] = None,
                         residual_fraction: Optional[float] = None,
                         solver: Optional[SolverOptions] = None, progress: StepProgress = None,
                         force: bool = False) -> Solution:
    """Minimises ``problem`` at its prescribed displacements (loads at factor 1) from the
    intact state, to max|Δs| < ``tolerance`` (1e-6) or ``max_iterations`` (5000); the
    :class:`Solution` has one step and the :attr:`Solution.intact_reaction`, the force of
    ``probe`` (as in :func:`traction_ramp`) with s ≡ 1 before the phase field moved. The
    floe broke when min s < ``min_phase`` (1e-3) and the reaction fell below
    ``residual_fraction`` (0.1) of the intact one. ``solver``, ``progress`` and ``force``
    are as in :func:`traction_ramp`."""
    _checked(problem, solver)
    native_probe = _probe(probe)
    return _run_with_progress(
        progress, lambda: 1,
        lambda callback: Solution(problem, _native.displacement_loading(
            problem._native, native_probe, tolerance, max_iterations, min_phase,
            residual_fraction, solver, callback, force)))
