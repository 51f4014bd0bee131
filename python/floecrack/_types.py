"""Type aliases of the package's signatures."""

import os
from typing import Any, Callable, Dict, Union

import numpy as np
import numpy.typing as npt

#: A path given as a string or an ``os.PathLike``.
PathLike = Union[str, "os.PathLike[str]"]

#: A float64 numpy array (coordinates in m, fields).
FloatArray = npt.NDArray[np.float64]

#: An int64 numpy array of node or triangle indices.
IndexArray = npt.NDArray[np.int64]

#: A JSON object as ``json.loads`` gives it (a step of ``summary.json``, a configuration).
JSONDict = Dict[str, Any]

#: The ``progress`` argument of a run: None or True (a tqdm bar when tqdm is installed),
#: False (nothing), or a callable given each load step's index and dict.
StepProgress = Union[None, bool, Callable[[int, JSONDict], object]]

#: The ``progress`` argument of an ensemble: as :data:`StepProgress`, the callable given each
#: event's dict.
EventProgress = Union[None, bool, Callable[[JSONDict], object]]
