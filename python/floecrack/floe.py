"""A floe as a configuration: :class:`Floe` (the sections and keys of ``floecrack run``'s
TOML file, validated when made) and :func:`split` (``floecrack split``)."""

import copy
import json
import math
import operator
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._arrays import _index_array
from ._geo import _geometry, _plain, _ring
from ._progress import _ramp_steps, _run_with_progress
from ._types import FloatArray, IndexArray, JSONDict, PathLike, StepProgress
from .result import Result

#: A mesh given as arrays: nodes (n, 2), triangles (m, 3), patches {name: (k, 2) edges}.
MeshArrays = Tuple[FloatArray, IndexArray, Dict[str, IndexArray]]

#: A ``thickness`` argument: a number (m), a ``[thickness]`` dict, a list of thin-ice
#: segments ``(a, b, height)`` or dicts, or nodal values (an array, m).
ThicknessLike = Union[float, Mapping[str, Any], Sequence[Any], FloatArray, None]


def _merge(base: JSONDict, extra: Mapping[str, Any]) -> JSONDict:
    """Merges the nested dict ``extra`` into ``base`` (in place) and returns ``base``."""
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = copy.deepcopy(value)
    return base


def _is_nodal(thickness: Any) -> bool:
    """Whether a ``thickness`` argument is an array of nodal values (not a list of segments)."""
    if hasattr(thickness, "shape") and hasattr(thickness, "tolist"):
        return len(thickness.shape) > 0  # a numpy scalar is a uniform thickness
    return (isinstance(thickness, (list, tuple)) and len(thickness) > 0
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in thickness))


def _nodal_values(values: Any, shape: Optional[Tuple[int, int]] = None) -> FloatArray:
    """Nodal thickness values (m) as a float64 (n,) array: from an (n,) array or list, or
    an array of the structured mesh's ``shape`` (ny + 1, nx + 1). The values themselves
    (one per node, finite, positive) are checked by the configuration."""
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("`thickness`: nodal values must be numbers") from None
    if array.ndim == 2 and shape is not None:
        if array.shape != shape:
            raise ValueError(f"`thickness`: a 2D array of nodal values must be {shape}, "
                             f"(ny + 1, nx + 1); got {array.shape}")
        array = array.reshape(-1)
    if array.ndim != 1:
        raise ValueError(f"`thickness`: nodal values must be an (n,) array, one per node; "
                         f"got the shape {array.shape}")
    return np.ascontiguousarray(array)


_NODAL_NEEDS_A_MESH = (
    "`thickness`: nodal values need a mesh whose nodes are known before the run, and the "
    "Delaunay mesh of a polygon is made by the run; give the mesh (Floe.from_mesh or "
    "Floe.from_gmsh with the same thickness array) or a gridded thickness "
    "({\"kind\": \"grid\", \"file\": ...}: x, y, h rows, interpolated anywhere)"
)


def _thickness(thickness: ThicknessLike) -> Optional[JSONDict]:
    """The ``[thickness]`` section of a ``thickness`` argument."""
    if thickness is None:
        return None
    if _is_nodal(thickness):
        raise ValueError(_NODAL_NEEDS_A_MESH)
    if isinstance(thickness, bool):
        raise TypeError("`thickness`: expected a number, a dict or a list of segments")
    if isinstance(thickness, (int, float, np.number)):
        return {"kind": "uniform", "value": float(thickness)}
    if isinstance(thickness, dict):
        return copy.deepcopy(thickness)
    if isinstance(thickness, (list, tuple)):
        segments: List[JSONDict] = []
        for k, s in enumerate(thickness):
            if isinstance(s, dict):
                segments.append(dict(s))
            elif isinstance(s, (list, tuple)) and len(s) == 3:
                segments.append({"a": list(s[0]), "b": list(s[1]), "height": s[2]})
            else:
                raise TypeError(
                    f"`thickness[{k}]`: a segment is a dict with a, b and height, "
                    f"or a tuple (a, b, height)"
                )
        return {"kind": "segments", "segments": segments}
    raise TypeError(
        f"`thickness`: expected a number, a dict or a list of segments, "
        f"got {type(thickness).__name__}"
    )


def _contact_rows(contacts: Any, argument: str = "contacts") -> List[List[float]]:
    """The rows of an (n, 7) contacts array as lists of floats."""
    if hasattr(contacts, "tolist"):
        contacts = contacts.tolist()
    try:
        rows = [[float(v) for v in row] for row in contacts]
    except (TypeError, ValueError):
        raise TypeError(f"`{argument}`: expected an (n, 7) array of numbers") from None
    for k, row in enumerate(rows):
        if len(row) != 7:
            raise ValueError(
                f"`{argument}`: row {k} has {len(row)} columns, expected 7 "
                f"(other_id, Fx, Fy, px, py, torque, overlap)"
            )
        if not all(math.isfinite(v) for v in row):
            raise ValueError(f"`{argument}`: row {k} has a value that is not a finite number")
    if not rows:
        raise ValueError(f"`{argument}`: has no contact rows")
    return rows


def _contact_forces(name: str, rows: List[List[float]],
                    width: Optional[float]) -> List[Dict[str, Any]]:
    """Contact rows as the ``force`` loads a contacts file becomes (each with its record:
    ``name`` for the file, the row's 1-based index for the line), held in the configuration
    itself rather than in a file."""
    forces: List[Dict[str, Any]] = []
    for k, (other, fx, fy, px, py, torque, overlap) in enumerate(rows):
        force: Dict[str, Any] = {
            "kind": "force", "at": [px, py], "force": [fx, fy],
            "contact": {"file": name, "line": k + 1, "other_id": other, "torque": torque,
                        "overlap": overlap},
        }
        if width is not None:
            force["width"] = width
        forces.append(force)
    return forces


class Floe:
    """A floe, its thickness, its loads and supports: one configuration of floecrack.

    A ``Floe`` holds a configuration dict with the sections and keys of the TOML file of
    ``floecrack run`` (``floe``, ``mesh``, ``material``, ``thickness``, ``boundary``,
    ``loading``, ``solver``, ``fracture``, ``loads``); every key has the command line's
    default. The configuration is validated when the floe is made: a bad key raises
    ``ValueError`` with the command line's message.

    Make one with :meth:`rectangle`, :meth:`from_polygon`, :meth:`from_mesh`,
    :meth:`from_gmsh`, :meth:`from_toml` or ``Floe(config_dict)``; solve it with :meth:`run` or :meth:`ramp`
    (or many random ones with :func:`floecrack.ensemble`).
    """

    def __init__(self, config: Optional[Mapping[str, Any]] = None, **sections: Any) -> None:
        """A floe of a configuration dict (the TOML file's sections), updated by the
        ``sections`` given as keywords (``Floe(config, mesh={"nx": 50})``)."""
        if config is not None and not isinstance(config, dict):
            raise TypeError(
                f"`config`: expected a dict of configuration sections, got {type(config).__name__}"
            )
        self._setup(config, sections)

    def _setup(self, config: Optional[Mapping[str, Any]], sections: Dict[str, Any],
               mesh: Optional[MeshArrays] = None,
               nodal: Optional[FloatArray] = None) -> None:
        """Holds ``config`` updated by ``sections``, the in-memory mesh (nodes, triangles,
        patches arrays) and nodal thickness if any; validates them all."""
        if isinstance(sections.get("loading"), str):
            sections["loading"] = {"kind": sections["loading"]}
        self._config = _merge(copy.deepcopy(dict(config or {})), sections)
        self._mesh = mesh
        self._nodal = nodal
        _native.resolve(self._config, *self._data(self._config))

    def _data(self, config: JSONDict) -> Tuple[Optional[MeshArrays], Optional[FloatArray]]:
        """The in-memory mesh and nodal thickness that ``config`` (the floe's, updated for a
        run) uses: the mesh while ``mesh.kind`` is "gmsh" without a file, the values while
        ``thickness.kind`` is "nodal" without a file."""
        mesh_section = config.get("mesh") or {}
        thickness_section = config.get("thickness") or {}
        mesh = self._mesh if (mesh_section.get("kind") == "gmsh"
                              and mesh_section.get("file") is None) else None
        nodal = self._nodal if (thickness_section.get("kind") == "nodal"
                                and thickness_section.get("file") is None) else None
        return mesh, nodal

    @classmethod
    def rectangle(cls, width: float = 1000.0, height: float = 1000.0, nx: int = 200,
                  ny: int = 200, *, thickness: ThicknessLike = None,
                  loads: Optional[Sequence[Mapping[str, Any]]] = None, contacts: Any = None,
                  contact_width: Optional[float] = None, support: Optional[str] = None,
                  **sections: Any) -> "Floe":
        """The paper's rectangle [0, width] × [0, height] (m) on the structured mesh of
        ``nx`` × ``ny`` squares, each split in two triangles.

        ``thickness``: a number (uniform ice, m), a ``[thickness]`` dict (``{"kind": "dfn",
        "count": 10, "seed": 3}`` for the random network), a list of thin-ice segments
        ``(a, b, height)``, or a numpy array of nodal values (m): (n,) in the order of
        :attr:`Result.nodes` (row by row from the lower-left corner, x fastest) or
        (ny + 1, nx + 1), interpolated linearly on each triangle (``thickness.kind =
        "nodal"``, held in memory; :meth:`Result.write` writes it to ``thickness.csv``).
        ``loads``: a list of ``[[loads]]`` dicts (``{"kind": "traction",
        "patch": "left", "traction": [-1.0, 0.0]}``); without them the paper's conditions
        apply (right edge clamped, left edge loaded). ``contacts``: an (n, 7) array of a
        discrete-element model's rows ``other_id, Fx, Fy, px, py, torque, overlap``, each a
        force (N) at (px, py) spread over ``contact_width`` m of boundary (a ``contacts``
        load; a ``loads`` entry may also hold a ``contacts`` array). ``support="free"``:
        nothing holds the floe (inertia relief). Other sections as keywords
        (``material={"toughness": 20}``).
        """
        config: JSONDict = {"floe": {"shape": "rectangle", "width": width, "height": height},
                            "mesh": {"kind": "structured", "nx": nx, "ny": ny}}
        shape: Optional[Tuple[int, int]]
        try:
            shape = (operator.index(ny) + 1, operator.index(nx) + 1)
        except TypeError:
            shape = None  # the configuration refuses such nx, ny
        return cls._made(config, thickness, loads, support, sections, contacts, contact_width,
                         shape=shape)

    @classmethod
    def from_polygon(cls, geometry: Any, cell_size: Optional[float] = None,
                     fine_cell_size: Optional[float] = None, *,
                     patches: Optional[Mapping[str, Sequence[int]]] = None,
                     thickness: ThicknessLike = None,
                     loads: Optional[Sequence[Mapping[str, Any]]] = None, contacts: Any = None,
                     contact_width: Optional[float] = None, support: Optional[str] = None,
                     **sections: Any) -> "Floe":
        """A polygon floe, meshed by the graded constrained Delaunay mesher.

        ``geometry``: a shapely Polygon (anything with ``__geo_interface__``) or a GeoJSON
        Polygon, Feature or FeatureCollection dict, coordinates in m, holes allowed.
        ``cell_size``: the largest cell (m) away from thin ice and loads; ``fine_cell_size``:
        the largest cell along thin ice and loaded patches. ``patches``: named groups of
        outline edges, ``{"left": [3], "right": [1]}`` (edge k joins vertex k and k + 1; the
        boundary also has ``edge-k`` patches). Without ``loads`` the paper's conditions apply
        on the patches ``left`` and ``right``, which the polygon must then name. The other
        arguments are those of :meth:`rectangle`, but ``thickness`` cannot be nodal values
        (``ValueError``): the mesh is made by the run, so its nodes are not known; mesh the
        polygon yourself and use :meth:`from_mesh`, or give a ``grid`` thickness.
        """
        if _is_nodal(thickness):
            raise ValueError(_NODAL_NEEDS_A_MESH)
        polygon = _geometry(geometry)
        rings = polygon.get("coordinates") or []
        if not rings:
            raise ValueError("`geometry`: the polygon has no outline")
        floe: JSONDict = {"shape": "polygon", "outline": _ring(rings[0]),
                "holes": [_ring(r) for r in rings[1:]]}
        if patches:
            floe["patches"] = [{"name": str(name), "edges": [int(e) for e in edges]}
                               for name, edges in patches.items()]
        mesh = {"kind": "delaunay", "cell_size": cell_size, "fine_cell_size": fine_cell_size}
        return cls._made({"floe": floe, "mesh": mesh}, thickness, loads, support, sections,
                         contacts, contact_width)

    @classmethod
    def from_toml(cls, path: PathLike, **sections: Any) -> "Floe":
        """The floe of a TOML configuration file, as ``floecrack run FILE`` reads it (files
        it names are found relative to it; errors name its line and the key), updated by the
        ``sections`` given as keywords. The floe holds the resolved configuration."""
        resolved = json.loads(_native.resolve_file(os.fspath(path)))
        return cls(resolved, **sections)

    @classmethod
    def from_gmsh(cls, path: PathLike, *, thickness: ThicknessLike = None,
                  loads: Optional[Sequence[Mapping[str, Any]]] = None, contacts: Any = None,
                  contact_width: Optional[float] = None, support: Optional[str] = None,
                  **sections: Any) -> "Floe":
        """A floe of a Gmsh MSH 4.1 file (ASCII or binary): its 3-node triangles, and its 1D
        physical groups as boundary patches named by ``$PhysicalNames``. Without ``loads``
        the paper's conditions apply on the patches ``left`` and ``right``. ``thickness``
        may be an (n,) array of nodal values in the order floecrack numbers the file's nodes
        (the order of ``$Nodes``, less nodes of no triangle; :attr:`Result.nodes`). The
        other arguments are those of :meth:`rectangle`."""
        config: JSONDict = {"mesh": {"kind": "gmsh", "file": os.path.abspath(os.fspath(path))}}
        return cls._made(config, thickness, loads, support, sections, contacts, contact_width)

    @classmethod
    def from_mesh(cls, nodes: Any, triangles: Any, patches: Optional[Mapping[str, Any]] = None,
                  *, thickness: ThicknessLike = None,
                  loads: Optional[Sequence[Mapping[str, Any]]] = None, contacts: Any = None,
                  contact_width: Optional[float] = None, support: Optional[str] = None,
                  **sections: Any) -> "Floe":
        """A floe of any triangulation: ``nodes`` an (n, 2) array (m), ``triangles`` an
        (m, 3) array of 0-based node indices (either orientation), ``patches`` a dict
        ``{name: (k, 2) array of boundary edges}`` (node index pairs) naming parts of the
        boundary. The mesh is checked as the command line checks a Gmsh file (indices in
        range, no degenerate or duplicate triangles, patch edges on the boundary).
        ``thickness`` may be an (n,) array of nodal values, one per node in the order of
        ``nodes``. The mesh and the values are held in memory (``mesh.kind = "gmsh"`` and
        ``thickness.kind = "nodal"`` without files); :meth:`Result.write` writes them to
        ``mesh.msh`` and ``thickness.csv`` beside ``config.toml``. The other arguments are
        those of :meth:`rectangle`."""
        try:
            points = np.asarray(nodes, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError("`nodes`: expected an (n, 2) array of coordinates") from None
        if points.ndim != 2 or points.shape[1] != 2:
            raise TypeError(f"`nodes`: expected an (n, 2) array of coordinates, got the "
                            f"shape {points.shape}")
        if len(points) == 0:
            raise ValueError("`nodes`: the mesh has no nodes")
        if not np.all(np.isfinite(points)):
            raise ValueError("`nodes`: a coordinate is not a finite number")
        cells = _index_array(triangles, 3, "triangles")
        edges = {str(name): _index_array(e, 2, f"patches[{name!r}]")
                 for name, e in (patches or {}).items()}
        for name in edges:
            if not name or any(c in name for c in '"\n\r'):
                raise ValueError(f"`patches`: {name!r} is not a patch name")
        for argument, rows in [("triangles", cells)] + [
                (f"patches[{n!r}]", e) for n, e in edges.items()]:
            bad = np.flatnonzero(((rows < 0) | (rows >= len(points))).any(axis=1))
            if len(bad):
                raise ValueError(f"`{argument}`: row {int(bad[0])} refers to a node beyond "
                                 f"the {len(points)} nodes")
        mesh: MeshArrays = (np.ascontiguousarray(points), cells, edges)
        return cls._made({"mesh": {"kind": "gmsh"}}, thickness, loads, support, sections,
                         contacts, contact_width, mesh=mesh)

    @classmethod
    def _made(cls, config: JSONDict, thickness: ThicknessLike,
              loads: Optional[Sequence[Mapping[str, Any]]], support: Optional[str],
              sections: Dict[str, Any], contacts: Any = None, width: Optional[float] = None,
              mesh: Optional[MeshArrays] = None,
              shape: Optional[Tuple[int, int]] = None) -> "Floe":
        """A floe of ``config`` with the common arguments of the constructors: ``mesh`` the
        in-memory mesh arrays, if any; ``thickness`` nodal values (an array, of ``shape``
        on the structured mesh) are kept in memory too. ``contacts`` (an (n, 7) array)
        becomes a ``contacts`` load, as does every entry of ``loads`` that holds a
        ``contacts`` array instead of a ``file``; their tables are written into a folder the
        floe keeps for its lifetime."""
        nodal: Optional[FloatArray] = None
        if _is_nodal(thickness):
            nodal = _nodal_values(thickness, shape)
            config["thickness"] = {"kind": "nodal"}
        elif thickness is not None:
            config["thickness"] = _thickness(thickness)
        entries = [dict(load) for load in (loads or [])]
        if contacts is not None:
            entries.append({"kind": "contacts", "contacts": contacts, "width": width})
        forces: List[Dict[str, Any]] = []
        for k, load in enumerate(entries):
            if "contacts" not in load:
                forces.append(load)
                continue
            name = f"loads[{k}].contacts"
            rows = _contact_rows(load.pop("contacts"), name)
            forces.extend(_contact_forces(name, rows, load.get("width")))
        entries = forces
        if loads is not None or contacts is not None:
            config["loads"] = entries
        if support is not None:
            config["boundary"] = {"support": support}
        floe = cls.__new__(cls)
        floe._setup(config, sections, mesh, nodal)
        return floe

    @property
    def config(self) -> JSONDict:
        """The configuration dict as given (a copy; keys left out take their defaults)."""
        return copy.deepcopy(self._config)

    def resolved(self) -> JSONDict:
        """The resolved configuration: every key with the value a run will use (as the
        run's ``config.toml``), as a dict."""
        resolved: JSONDict = json.loads(_native.resolve(self._config,
                                                        *self._data(self._config)))
        return resolved

    def run(self, loading: Union[str, Mapping[str, Any], None] = None, *,
            progress: StepProgress = None, force: bool = False, **sections: Any) -> Result:
        """Solves the floe and returns its :class:`Result`.

        ``loading``: the ``[loading]`` section (``{"kind": "tension"}``, ``{"kind":
        "traction-ramp", "step": 1e3}``) or just its kind as a string; other sections as
        keywords update the floe's for this run only. ``progress``: by default a tqdm bar of
        the load steps when tqdm is installed (nothing is printed otherwise), ``False`` for
        none, or a callable ``progress(index, step)`` called after every load step with the
        step's dict of ``summary.json``. ``force=True`` skips the memory guard (the command
        line's ``--force``): by default a mesh whose estimated memory exceeds what is
        available is refused with ``ValueError`` before anything is allocated.

        The GIL is released while it computes, so other Python threads run. Ctrl-C stops the
        run within one staggered iteration (well under a second on meshes of a few hundred
        cells a side), even in the middle of a load step, and raises ``KeyboardInterrupt``
        (a run writes no files, so nothing is left half-written); so does an exception
        raised by ``progress``. Raises ``ValueError`` for bad input and
        :class:`NumericalError` when the solver fails.
        """
        if isinstance(loading, str):
            loading = {"kind": loading}
        extra: JSONDict = dict(sections)
        if loading is not None:
            extra["loading"] = loading
        config = _merge(copy.deepcopy(self._config), extra)
        mesh, nodal = self._data(config)
        return _run_with_progress(
            progress, lambda: _ramp_steps(json.loads(_native.resolve(config, mesh, nodal))),
            lambda callback: Result(_native.run(config, callback, mesh, nodal, force)))

    def ramp(self, start: Optional[float] = None, step: Optional[float] = None,
             max: Optional[float] = None, search: Optional[str] = None, *,
             progress: StepProgress = None, force: bool = False, **sections: Any) -> Result:
        """Raises the load until the floe breaks (``loading.kind = "traction-ramp"``): from
        ``start`` by ``step`` up to ``max`` (N/m, or load factors with ``loads``),
        ``search="bisect"`` to bisect over the ramp's loads. Returns the :class:`Result`,
        whose :attr:`Result.critical_load` is the first load at which the floe broke.
        ``progress``, ``force`` and the other keywords are those of :meth:`run`."""
        loading = {"kind": "traction-ramp", "start": start, "step": step, "max": max,
                   "search": search}
        return self.run(loading={k: v for k, v in loading.items() if v is not None},
                        progress=progress, force=force, **sections)

    def __repr__(self) -> str:
        return f"floecrack.Floe({self._config!r})"


def split(polygon: Any, contacts: Any, *, width: Optional[float] = None, ramp: bool = False,
          thickness: ThicknessLike = None, config: Optional[Mapping[str, Any]] = None,
          progress: StepProgress = None, force: bool = False) -> Result:
    """``floecrack split``: does this floe break under these contact forces, and into which
    pieces?

    ``polygon``: the floe (a shapely Polygon, a GeoJSON Polygon, Feature or FeatureCollection;
    a Feature's ``thickness`` property sets the intact thickness and its ``id`` becomes each
    piece's ``parent``). ``contacts``: an (n, 7) array of the discrete-element model's rows
    ``other_id, Fx, Fy, px, py, torque, overlap``. ``width``: the boundary length (m) each
    force is spread over (default two fine cells). ``ramp=True`` raises the load factor past
    1 until the floe breaks. ``config``: a configuration dict for everything else (mesh
    sizes, material). The floe is free (inertia relief) and meshed by the Delaunay mesher.
    Returns the :class:`Result`; its ``pieces`` are the fragments, the whole floe when it held.
    ``thickness`` is as in :meth:`Floe.from_polygon` (not nodal values: the mesh is made by
    the run). ``progress``, ``force``, Ctrl-C and the GIL are as in :meth:`Floe.run`.
    """
    if hasattr(polygon, "__geo_interface__"):
        polygon = polygon.__geo_interface__
    if not isinstance(polygon, dict):
        raise TypeError(
            f"`polygon`: expected a GeoJSON dict or an object with __geo_interface__, "
            f"got {type(polygon).__name__}"
        )
    polygon = _plain(polygon)
    rows = _contact_rows(contacts)
    config = copy.deepcopy(dict(config or {}))
    if thickness is not None:
        _merge(config, {"thickness": _thickness(thickness)})
    # The split's own loading, then the caller's: the configuration comes after the
    # command's settings, as on the command line.
    total: JSONDict = {"loading": {"kind": "traction-ramp", "start": 0.1, "step": 0.1,
                                   "max": 100.0 if ramp else 1.0}}
    if isinstance(config.get("loading"), dict):
        _merge(total, {"loading": config["loading"]})
    text = json.dumps(polygon)
    table = np.asarray(rows, dtype=float).reshape(-1, 7)
    return _run_with_progress(
        progress, lambda: _ramp_steps(json.loads(_native.resolve(total))),
        lambda callback: Result(_native.split_data(text, table, width, ramp,
                                                   config, callback, force)))
