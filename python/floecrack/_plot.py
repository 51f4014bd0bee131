"""Drawing a phase field on its mesh (matplotlib, imported when a plot is asked for)."""

from typing import TYPE_CHECKING, Optional, Sequence

from ._types import FloatArray, IndexArray

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .result import Piece


def _phase_plot(ax: Optional["Axes"], nodes: FloatArray, triangles: IndexArray,
                s: FloatArray, pieces: Sequence["Piece"], cmap: str, outline: str,
                what: str) -> "Axes":
    """Draws ``s`` on the mesh (a ``tripcolor``, 0 broken to 1 intact) with the outlines of
    ``pieces``, on ``ax`` (the current axes when None); ``what`` names the caller in the
    error raised without matplotlib. Returns the axes."""
    try:
        import matplotlib.pyplot as plt
        from matplotlib.tri import Triangulation
    except ImportError:
        raise ImportError(f"{what} needs matplotlib: pip install matplotlib") from None
    if ax is None:
        ax = plt.gca()
    mesh = ax.tripcolor(Triangulation(nodes[:, 0], nodes[:, 1], triangles), s, cmap=cmap,
                        vmin=0.0, vmax=1.0, shading="gouraud")
    for piece in pieces:
        for ring in piece.__geo_interface__["coordinates"]:
            ax.plot([p[0] for p in ring], [p[1] for p in ring], color=outline, linewidth=1.0)
    ax.figure.colorbar(mesh, ax=ax, label="phase field s")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax
