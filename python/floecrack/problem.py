"""A floe problem as data: :class:`Problem` (a :class:`~floecrack.Mesh`, its thickness and
:class:`~floecrack.Material`, Dirichlet conditions and loads added by methods), run by the
protocols of :mod:`floecrack.protocols`."""

from typing import Any, Callable, List, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import Material
from ._types import FloatArray
from .mesh import Mesh

#: A ``thickness`` argument of a problem: a uniform value (m), one value per node (an (n,)
#: array, m), or a function ``h(x, y)`` of the node coordinates' arrays.
Thickness = Union[float, FloatArray, Sequence[float], Callable[[FloatArray, FloatArray], Any]]

#: Where a Dirichlet condition holds: a patch's name, or node indices.
Target = Union[str, Sequence[int], Any]


def _nodal_thickness(thickness: Thickness, mesh: Mesh) -> Union[float, FloatArray]:
    """The thickness as the native problem takes it: a float, or float64 (n,) values."""
    if isinstance(thickness, bool):
        raise TypeError("`thickness`: expected a number, an (n,) array or a function h(x, y)")
    if isinstance(thickness, (int, float, np.number)):
        return float(thickness)
    if callable(thickness):
        nodes = mesh.nodes
        thickness = thickness(nodes[:, 0], nodes[:, 1])
    try:
        values = np.ascontiguousarray(thickness, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("`thickness`: expected a number, an (n,) array or a function "
                        "h(x, y)") from None
    if values.ndim == 0:
        return float(values)
    if values.ndim != 1:
        raise ValueError(f"`thickness`: nodal values must be an (n,) array, one per node; got "
                         f"the shape {values.shape}")
    return values


def _nodes(nodes: Any, argument: str) -> List[int]:
    """Node indices as a list of non-negative ints."""
    array = np.asarray(nodes)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1 or (array.size and array.dtype.kind not in "iu"):
        raise TypeError(f"`{argument}`: expected node indices (integers)")
    if array.size and array.min() < 0:
        raise ValueError(f"`{argument}`: node indices are at least 0, got {int(array.min())}")
    indices: List[int] = array.astype(np.int64).tolist()
    return indices


def _vector(value: Sequence[float], argument: str) -> List[float]:
    """A pair of numbers (a traction, a force, a point)."""
    try:
        pair = [float(v) for v in value]
    except (TypeError, ValueError):
        raise TypeError(f"`{argument}`: expected two numbers (x, y)") from None
    if len(pair) != 2:
        raise ValueError(f"`{argument}`: expected two numbers (x, y), got {len(pair)}")
    return pair


class Problem:
    """A floe problem: a mesh, its thickness and material, Dirichlet conditions and loads at
    load factor 1 (a protocol scales them), how the floe is held and the phase field's
    boundary condition and mass. It knows no configuration: any program builds one in code,
    and :func:`~floecrack.traction_ramp` or :func:`~floecrack.displacement_loading` runs it.

    ``thickness``: a uniform value (m), one value per node (an (n,) array in the mesh's node
    order, m, held in memory), or a function ``h(x, y)`` evaluated at the nodes (numpy
    arrays in, an array or a number out). ``material``: a :class:`~floecrack.Material`
    (the paper's ice by default).

    The methods add conditions and loads and return the problem, so that they chain::

        problem = (floecrack.Problem(mesh, thickness=1.0)
                   .clamp("right")
                   .traction("left", (-1.0, 0.0)))

    Each is checked when added (a patch that does not exist, a node out of range, a value
    that is not finite): ``ValueError``, the problem left as it was.
    """

    def __init__(self, mesh: Mesh, thickness: Thickness = 1.0,
                 material: Optional[Material] = None) -> None:
        if not isinstance(mesh, Mesh):
            raise TypeError(f"`mesh`: expected a floecrack.Mesh, got {type(mesh).__name__}")
        if material is not None and not isinstance(material, Material):
            raise TypeError(f"`material`: expected a floecrack.Material, got "
                            f"{type(material).__name__}")
        self._mesh = mesh
        self._native = _native.Problem(mesh._native, _nodal_thickness(thickness, mesh),
                                       material)

    @property
    def mesh(self) -> Mesh:
        """The mesh."""
        return self._mesh

    @property
    def material(self) -> Material:
        """The material."""
        return self._native.material

    def dirichlet(self, target: Target, component: str = "both", value: float = 0.0, *,
                  scaled: bool = False) -> "Problem":
        """Holds ``component`` ("x", "y" or "both") of every node of ``target`` (a patch's
        name, or node indices) at ``value`` m, times the load factor when ``scaled`` (a
        displacement-controlled ramp). A dof held by an earlier condition keeps the earlier
        value."""
        if isinstance(target, str):
            self._native.dirichlet_patch(target, component, float(value), bool(scaled))
        else:
            self._native.dirichlet_nodes(_nodes(target, "target"), component, float(value),
                                         bool(scaled))
        return self

    def clamp(self, target: Target) -> "Problem":
        """Holds both components of ``target`` (a patch's name, or node indices) at 0."""
        return self.dirichlet(target, "both", 0.0)

    def traction(self, patch: str, traction: Sequence[float]) -> "Problem":
        """A constant traction (tx, ty), N/m (force per metre of boundary), on the patch
        called ``patch``."""
        self._native.traction(patch, _vector(traction, "traction"))
        return self

    def pressure(self, patch: str, pressure: float) -> "Problem":
        """A pressure, N/m (positive pushes into the floe), on the patch called ``patch``."""
        self._native.pressure(patch, float(pressure))
        return self

    def point_force(self, at: Sequence[float], force: Sequence[float],
                    width: float) -> "Problem":
        """A force (fx, fy), N, at the boundary point nearest ``at`` (m), spread along the
        boundary over ``width`` m by a smooth kernel that integrates to 1 (the nodal loads
        sum to the force exactly); ``at`` must lie within ``width`` of the boundary."""
        self._native.point_force(_vector(at, "at"), _vector(force, "force"), float(width))
        return self

    def nodal_force(self, node: int, force: Sequence[float]) -> "Problem":
        """A force (fx, fy), N, at the node ``node``."""
        self._native.nodal_force(_nodes(node, "node")[0], _vector(force, "force"))
        return self

    def fix_phase(self, nodes: Any, value: float = 0.0) -> "Problem":
        """Holds the phase field at ``value`` at ``nodes`` (0: a crack already there)."""
        self._native.fix_phase(_nodes(nodes, "nodes"), float(value))
        return self

    @property
    def support(self) -> str:
        """How the floe is held: "held" (by its Dirichlet conditions, which must remove the
        rigid motions) or "free" (by nothing: the loads' net force and torque are balanced
        by the floe's rigid-body acceleration; no Dirichlet condition is allowed)."""
        return self._native.support

    @support.setter
    def support(self, value: str) -> None:
        self._native.support = value

    @property
    def phase_boundary(self) -> str:
        """The phase field's boundary condition: "dirichlet" (s = 1, the paper's) or
        "natural"."""
        return self._native.phase_boundary

    @phase_boundary.setter
    def phase_boundary(self, value: str) -> None:
        self._native.phase_boundary = value

    @property
    def phase_mass(self) -> str:
        """The phase field's mass term: "consistent" (the paper's) or "lumped"."""
        return self._native.phase_mass

    @phase_mass.setter
    def phase_mass(self, value: str) -> None:
        self._native.phase_mass = value

    def __repr__(self) -> str:
        n = self._native
        return (f"floecrack.Problem(nodes={n.node_count}, dirichlet={n.dirichlet_count}, "
                f"loads={n.load_count}, support={n.support!r})")
