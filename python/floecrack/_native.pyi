"""Type stubs of the compiled module ``floecrack._native`` (python/src/lib.rs): what each
function and class exports, with the types pyo3 accepts and returns. Use the ``floecrack``
package instead of this module."""

import os
from typing import Any, Callable, Dict, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Floats = npt.NDArray[np.float64]
_Indices = npt.NDArray[np.int64]
_Config = Dict[str, Any]
_MeshArrays = Tuple[_Floats, _Indices, Dict[str, _Indices]]
_StepCallback = Optional[Callable[[int, str], object]]

__version__: str

class NumericalError(RuntimeError):
    """The solver failed on a valid input."""

def resolve(config: Optional[_Config] = None, mesh: Optional[_MeshArrays] = None,
            thickness: Optional[_Floats] = None) -> str:
    """The resolved configuration of a configuration dict, as JSON."""

def resolve_file(path: _Path) -> str:
    """The resolved configuration of a TOML file, as JSON."""

def run(config: Optional[_Config] = None, progress: _StepCallback = None,
        mesh: Optional[_MeshArrays] = None, thickness: Optional[_Floats] = None,
        force: bool = False) -> Run:
    """Runs the floe of a configuration dict with the GIL released."""

def split(floe: _Path, contacts: _Path, width: Optional[float] = None, ramp: bool = False,
          config: Optional[_Config] = None, progress: _StepCallback = None,
          force: bool = False) -> Run:
    """``floecrack split`` of a GeoJSON file and a contacts table."""

def run_ensemble(config: Optional[_Config], samples: int, seed: int, directory: _Path,
                 jobs: Optional[int] = None, variant: Optional[str] = None,
                 progress: Optional[Callable[[str], object]] = None, force: bool = False,
                 mesh: Optional[_MeshArrays] = None) -> str:
    """``floecrack ensemble`` of a configuration dict; the outcome as JSON."""

class Run:
    """A finished run of a configuration: the floe in its final state and its report."""

    def displacement(self) -> _Floats: ...
    def phase_field(self) -> _Floats: ...
    def thickness(self) -> _Floats: ...
    def stress(self) -> _Floats: ...
    def nodes(self) -> _Floats: ...
    def triangles(self) -> _Indices: ...
    def summary_json(self) -> str: ...
    def fragments_json(self) -> str: ...
    def config_json(self) -> str: ...
    def write(self, dir: _Path) -> None: ...
