"""Figures of the energy landscape: T1 barrier profiles and four-cell maps, line-tension
maps and histograms, sorted-to-mixed energy ratios (conventions in :mod:`vertexmix.plot`).

The functions draw what :mod:`vertexmix.landscape` computed; they compute nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from ..base.atomic import savefig
from ..engine.geometry import min_image_vectors
from ..engine.tissue import Tissue
from .tissue import TYPE_COLORS, new_axes, plot_tissue, save_axes

if TYPE_CHECKING:  # for the annotations only
    from ..landscape.barriers import BarrierProfile
    from ..landscape.tension import EdgeTensions

MIN_LINE_WIDTH = 0.01
"""Thinnest edge line drawn by :func:`plot_tension_map` (points)."""


def plot_profiles(profiles: Sequence[BarrierProfile], path=None, *, title: str = "",
                  ax=None) -> Axes:
    """``E(l) - E_0`` against ``l`` for one or more T1 barrier profiles
    (:class:`vertexmix.landscape.barriers.BarrierProfile`), on ``ax`` (a new figure if
    None), written as a PNG at ``path`` when given; returns the Axes."""
    made = ax is None
    if made:
        ax = new_axes((5, 3.6), for_file=path is not None)
    for p in profiles:
        ax.plot(p.lengths, p.energies - p.e0, "-", lw=1, alpha=0.8 if len(profiles) < 10 else 0.3,
                marker="o" if len(profiles) == 1 else None, ms=3)
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlabel("held edge length l")
    ax.set_ylabel("E(l) - E_0")
    ax.invert_xaxis()
    if title:
        ax.set_title(title, fontsize=9)
    return save_axes(ax, path, dpi=150, tight=made)


def plot_barrier_map(values, x, y, path=None, *, xlabel: str, ylabel: str, title: str = "",
                     ax=None) -> Axes:
    """Heat map of barriers ``values[len(y), len(x)]`` (four-cell maps,
    :mod:`vertexmix.landscape.four_cell`) on ``ax`` (a new figure if None), written as a
    PNG at ``path`` when given; returns the Axes."""
    made = ax is None
    if made:
        ax = new_axes((5, 4), for_file=path is not None)
    im = ax.pcolormesh(x, y, values, shading="nearest", cmap="coolwarm",
                       vmin=0.0, vmax=max(float(np.nanmax(values)), 1e-6))
    ax.figure.colorbar(im, ax=ax, label="barrier E(0) - E(l_H)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    return save_axes(ax, path, dpi=150, tight=made)


def plot_ratios(rows: list[dict], path=None, *, key: str, ax=None,
                no_ratio_below: float = 0.0) -> Axes:
    """``<E_s>/<E_m>`` (error bars: two standard errors) against ``key`` (``"delta"`` or
    ``"alpha"``), one curve per ``n_cells``, on ``ax`` (a new figure if None), written as
    a PNG at ``path`` when given; returns the Axes. ``rows`` as returned by
    :func:`vertexmix.landscape.sorted_mixed.ratio_vs_delta` and ``ratio_vs_alpha``. Points
    whose ``<E_m>`` (``e_mixed_mean``, read only when ``no_ratio_below > 0``) is below
    ``no_ratio_below`` per cell have no ratio (rounding noise, or a finite ``<E_s>`` over
    zero): they are not drawn, and a note names them."""
    made = ax is None
    if made:
        ax = new_axes((4.5, 3.5), for_file=path is not None)
    left = []
    for n in sorted({r["n_cells"] for r in rows}):
        sel = [r for r in rows if r["n_cells"] == n]
        drawn = [r for r in sel
                 if no_ratio_below <= 0 or abs(r["e_mixed_mean"]) >= no_ratio_below * n]
        gone = [f"{r[key]:g}" for r in sel if r not in drawn]
        if gone:
            left.append(f"N = {n}: {', '.join(gone)}")
        ax.errorbar([r[key] for r in drawn], [r["ratio_of_means"] for r in drawn],
                    yerr=[2 * r["ratio_of_means_se"] for r in drawn], marker="o", ms=4,
                    capsize=3, label=f"N = {n}")
    ax.axhline(1.0, color="0.5", lw=0.7, ls="--")
    ax.set_xlabel({"delta": "shape disparity Delta", "alpha": "area ratio alpha"}.get(key, key))
    ax.set_ylabel("<E_s> / <E_m>  (+- 2 SE)")
    ax.legend(fontsize=8)
    if left:
        xs = [r[key] for r in rows]
        pad = 0.05 * (max(xs) - min(xs) or 1.0)
        ax.set_xlim(min(xs) - pad, max(xs) + pad)
        ax.set_title(f"no ratio (<E_m> < {no_ratio_below:g} per cell) at {key}:\n"
                     + "; ".join(left), fontsize=7)
    return save_axes(ax, path, dpi=150, tight=made)


def _segments(tissue: Tissue, vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edge segments (M, 2, 2) unwrapped from their first vertex, plus the periodic image
    of each that enters the box; returns segments and the edge index of each."""
    pos, box = tissue.positions, tissue.box
    a = pos[vertices[:, 0]]
    b = a + min_image_vectors(pos[vertices[:, 1]] - a, box)
    segs, owner = [], []
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            s = np.array([sx, sy]) * box
            lo = np.minimum(a, b) + s
            hi = np.maximum(a, b) + s
            keep = np.all(hi >= 0, axis=1) & np.all(lo <= box, axis=1)
            segs.append(np.stack([a[keep] + s, b[keep] + s], axis=1))
            owner.append(np.flatnonzero(keep))
    return np.concatenate(segs), np.concatenate(owner)


def plot_tension_map(tissue: Tissue, et: EdgeTensions, ax=None, *, max_width: float = 3.0,
                     title: str | None = None) -> Axes:
    """Edges of ``tissue`` drawn with width proportional to ``|T_e|`` (``et``, from
    :func:`vertexmix.landscape.tension.edge_tensions`; red positive, blue negative),
    heterotypic edges dash-dotted, over cells faintly coloured by type, on ``ax`` (a new
    figure if None). Returns the Axes."""
    from matplotlib.collections import LineCollection

    if ax is None:
        ax = new_axes((6, 6 * tissue.box[1] / tissue.box[0]))
    plot_tissue(tissue, ax, edgecolor="none", linewidth=0.0, legend=False)
    for coll in ax.collections:
        coll.set_alpha(0.35)
    segs, owner = _segments(tissue, et.vertices)
    scale = max_width / max(float(np.abs(et.tension).max()), 1e-300)
    # lines far below a pixel, in length (the four-fold vertices of FIRE minima, l ~ 1e-12)
    # or in width (tensions ~ 1e-13 of fluid minima), are invisible, and Agg takes minutes
    # to stroke them: they are not drawn
    visible = ((np.hypot(*(segs[:, 1] - segs[:, 0]).T) > 1e-6 * float(np.max(tissue.box)))
               & (np.abs(et.tension[owner]) * scale > MIN_LINE_WIDTH))
    segs, owner = segs[visible], owner[visible]
    t = et.tension[owner]
    colors = np.where(t[:, None] > 0, np.array([[0.80, 0.10, 0.10, 1.0]]),
                      np.array([[0.10, 0.25, 0.85, 1.0]]))
    for het, style in ((False, "solid"), (True, "dashdot")):
        sel = et.heterotypic[owner] == het
        if sel.any():
            ax.add_collection(LineCollection(segs[sel], linewidths=np.abs(t[sel]) * scale,
                                             colors=colors[sel], linestyles=style,
                                             capstyle="round"))
    ax.set_xlim(0, tissue.box[0])
    ax.set_ylim(0, tissue.box[1])
    ax.set_title(title or "line tension (red > 0, blue < 0; dash-dot: heterotypic)", fontsize=9)
    return ax


def plot_tension_histogram(et: EdgeTensions, ax=None, *, bins: int = 30,
                           title: str | None = None) -> Axes:
    """Histograms of heterotypic (black) and homotypic (by type colour) tensions ``et``,
    with vertical lines at their means, on ``ax`` (a new figure if None). Returns the Axes."""
    if ax is None:
        ax = new_axes((5, 3.5))
    inner = et.kind >= 0
    edges = np.histogram_bin_edges(et.tension[inner], bins=bins)
    groups = ((0, TYPE_COLORS[0], "homotypic 0-0"), (1, TYPE_COLORS[1], "homotypic 1-1"),
              (2, "black", "heterotypic"))
    for kind, color, label in groups:
        t = et.tension[et.kind == kind]
        if t.size:
            ax.hist(t, bins=edges, histtype="step", color=color, lw=1.5, density=True,
                    label=f"{label} (n={t.size})")
            ax.axvline(t.mean(), color=color, lw=1.2, ls="--")
    ax.set_xlabel("edge tension T_e")
    ax.set_ylabel("density")
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def save_tension_figure(tissues: dict[str, tuple[Tissue, EdgeTensions]], path, *,
                        axes=None) -> np.ndarray:
    """One row per tissue (``{label: (tissue, its edge tensions)}``): tension map and
    histogram, on ``axes`` (``len(tissues) x 2``; a new bare figure if None), PNG at
    ``path``; returns the array of Axes."""
    made = axes is None
    if made:
        from matplotlib.figure import Figure

        n = len(tissues)
        axes = Figure(figsize=(10, 4.8 * n)).subplots(n, 2, squeeze=False,
                                                      gridspec_kw={"width_ratios": [1.1, 1]})
    axes = np.asarray(axes).reshape(len(tissues), 2)
    for row, (label, (t, et)) in zip(axes, tissues.items(), strict=True):
        plot_tension_map(t, et, row[0], title=f"{label}: line tension map")
        plot_tension_histogram(et, row[1], title=f"{label}: tension histograms")
    fig = axes[0, 0].figure
    if made:
        fig.tight_layout()
    savefig(fig, path, dpi=130)
    return axes
