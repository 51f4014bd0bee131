"""Progress displays of runs and ensembles: a tqdm bar when tqdm is installed, nothing, or the
caller's callable."""

import json
import math
from typing import Callable, Optional, Tuple, TypeVar

from ._types import EventProgress, JSONDict, StepProgress

T = TypeVar("T")

#: The native step callback, given each load step's index and JSON text.
StepCallback = Optional[Callable[[int, str], object]]

#: The native event callback of an ensemble, given each event's JSON text.
EventCallback = Optional[Callable[[str], object]]


def _nothing() -> None:
    """Ends a display that shows nothing."""


def _ramp_steps(config: JSONDict) -> Optional[int]:
    """The number of load steps a resolved configuration runs, when known in advance."""
    loading = config.get("loading", {})
    kind = loading.get("kind")
    if kind != "traction-ramp":
        return 1
    if loading.get("search") != "ramp":
        return None
    start, step, top = loading.get("start"), loading.get("step"), loading.get("max")
    try:
        return int(math.floor((top - start) / step + 1e-9)) + 1
    except (TypeError, ZeroDivisionError, ValueError):
        return None


def _progress(progress: StepProgress,
              total: Callable[[], Optional[int]]) -> Tuple[StepCallback, Callable[[], None]]:
    """The native step callback for ``progress`` and a function that ends the display;
    ``total()`` gives the number of load steps, when known (for the bar).

    ``None`` or ``True``: a tqdm bar when tqdm is installed (nothing otherwise); ``False``:
    nothing; a callable: called as ``progress(index, step)`` after every load step, with
    ``step`` the dict of that step in ``summary.json``."""
    if progress is False:
        return None, _nothing
    if callable(progress):
        call = progress
        return (lambda index, text: call(index, json.loads(text))), _nothing
    if progress is not None and progress is not True:
        raise TypeError("`progress`: expected None, True, False or a callable")
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, _nothing
    bar = tqdm(total=total(), unit="step", desc="floecrack", leave=False)

    def update(index: int, text: str) -> None:
        step = json.loads(text)
        if step.get("load") is not None:
            bar.set_postfix(load=f"{step['load']:.4g}", refresh=False)
        bar.update(1)

    return update, bar.close


def _run_with_progress(progress: StepProgress, total: Callable[[], Optional[int]],
                       start: Callable[[StepCallback], T]) -> T:
    """Calls ``start(callback)`` with the step callback of ``progress`` (see
    :func:`_progress`), closing the display however the run ends."""
    callback, close = _progress(progress, total)
    try:
        return start(callback)
    finally:
        close()


def _ensemble_progress(progress: EventProgress) -> Tuple[EventCallback, Callable[[], None]]:
    """The native event callback of an ensemble's ``progress`` and the function that ends
    the display (see :func:`floecrack.ensemble`)."""
    if progress is False:
        return None, _nothing
    if callable(progress):
        call = progress
        return (lambda text: call(json.loads(text))), _nothing
    if progress is not None and progress is not True:
        raise TypeError("`progress`: expected None, True, False or a callable")
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, _nothing
    bar = tqdm(unit="floe", desc="floecrack ensemble", leave=False)

    def update(text: str) -> None:
        event = json.loads(text)
        if event["kind"] in ("started", "finished"):
            bar.total = event["members"]
            bar.n = event["done"]
            bar.set_postfix(broken=event["fractured"], refresh=False)
            bar.refresh()

    return update, bar.close
