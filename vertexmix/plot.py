"""Pictures of tissues: cells coloured by type, drawn whole across the periodic boundary.

Colours follow the paper's figures: type 0 (lower s0, solid-like; or the small cells)
yellow, type 1 (higher s0, fluid-like) blue.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from .geometry import unwrapped_polygons  # noqa: E402

TYPE_COLORS = ("#f2c12e", "#3b6fb6")
TYPE_LABELS = ("type 0", "type 1")


def periodic_polygons(tissue) -> tuple[list[np.ndarray], np.ndarray]:
    """Every cell polygon plus each periodic image of it that overlaps the box.

    Returns the polygons and, for each, the index of its cell. Clipping the drawing to the
    box then shows every cell whole, including those that cross the boundary.
    """
    lx, ly = tissue.box
    polys, owner = [], []
    for c, poly in enumerate(unwrapped_polygons(tissue)):
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        for sx in (-1, 0, 1):
            for sy in (-1, 0, 1):
                shift = np.array([sx * lx, sy * ly])
                if np.all(hi + shift > 0) and np.all(lo + shift < tissue.box):
                    polys.append(poly + shift)
                    owner.append(c)
    return polys, np.asarray(owner, dtype=np.int64)


def plot_tissue(tissue, ax=None, *, values=None, cmap="viridis", colors=TYPE_COLORS,
                edgecolor="0.15", linewidth=0.5, title: str | None = None, legend: bool = True):
    """Draw the tissue on ``ax`` (a new figure if None) and return the Axes.

    Cells are filled by type, or by ``values`` (one number per cell) through ``cmap``.
    """
    if ax is None:
        side = 6.0
        aspect = tissue.box[1] / tissue.box[0]
        _, ax = plt.subplots(figsize=(side, side * aspect))
    polys, owner = periodic_polygons(tissue)
    if values is None:
        face = np.asarray([matplotlib.colors.to_rgba(colors[t]) for t in tissue.cell_types])
        coll = PolyCollection(polys, facecolors=face[owner], edgecolors=edgecolor,
                              linewidths=linewidth)
    else:
        coll = PolyCollection(polys, array=np.asarray(values)[owner], cmap=cmap,
                              edgecolors=edgecolor, linewidths=linewidth)
    ax.add_collection(coll)
    ax.set_xlim(0, tissue.box[0])
    ax.set_ylim(0, tissue.box[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title:
        ax.set_title(title)
    if values is not None:
        ax.figure.colorbar(coll, ax=ax, shrink=0.8)
    elif legend:
        from matplotlib.patches import Patch

        handles = [Patch(facecolor=colors[t], edgecolor=edgecolor, label=TYPE_LABELS[t])
                   for t in (0, 1) if np.any(tissue.cell_types == t)]
        ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
    return ax


def save_snapshot(tissue, path, *, title: str | None = None, dpi: int = 150) -> None:
    """Write a PNG of the tissue coloured by type (atomically)."""
    from .atomic import savefig

    ax = plot_tissue(tissue, title=title)
    fig = ax.figure
    fig.tight_layout()
    savefig(fig, path, dpi=dpi)
    plt.close(fig)
