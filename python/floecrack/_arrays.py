"""Array arguments checked and converted: node indices as int64 arrays."""

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from ._types import IndexArray


def _index_array(array: Any, columns: int, argument: str) -> IndexArray:
    """An integer array of ``columns`` columns (node indices) as an int64 (k, columns) array;
    floats are taken when they are whole numbers."""
    a: Optional[npt.NDArray[Any]]
    try:
        a = np.asarray(array)
    except (TypeError, ValueError):
        a = None
    if a is not None and a.size == 0:
        a = a.reshape(0, columns)
    if a is None or a.ndim != 2 or a.shape[1] != columns:
        shape = None if a is None else a.shape
        raise ValueError(f"`{argument}`: expected a (k, {columns}) array of node indices, "
                         f"got the shape {shape}")
    if a.dtype.kind == "b" or a.dtype.kind not in "iuf":
        raise TypeError(f"`{argument}`: expected node indices (integers), got {a.dtype}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a) & (a == np.round(a))):
        k = int(np.flatnonzero(~(np.isfinite(a) & (a == np.round(a))).all(axis=1))[0])
        raise TypeError(f"`{argument}`: row {k} holds {a[k].tolist()!r}, not node indices")
    if a.dtype.kind == "u" and a.size and a.max() > np.iinfo(np.int64).max:
        raise ValueError(f"`{argument}`: an index is beyond any mesh")
    return np.ascontiguousarray(a, dtype=np.int64)
