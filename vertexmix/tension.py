"""Line tension of every edge and cell pressures (Yang et al., PNAS 114, 12663 (2017)).

For the energy of eq. 2 the force on a vertex splits into edge tensions and cell
pressures. An edge between cells ``a`` and ``b`` carries the tension (energy per length)

    T_e = 2 Kp [(P_a - P0_a) + (P_b - P0_b)] + gamma * [type_a != type_b]

(one cell only on a free boundary, no gamma there), and a cell the pressure
``Pi_c = -dE/dA_c = -2 Ka (A_c - A0_c)``. Then, exactly,

    F_i = sum_{edges e = (i, k)} T_e u_{i->k}  +  sum_{cells c at i} Pi_c dA_c/dr_i,

with ``u_{i->k}`` the unit vector from ``i`` to ``k`` and ``dA/dr_k = (y_{k+1} - y_{k-1},
x_{k-1} - x_{k+1}) / 2`` for a counter-clockwise cell (:func:`forces_from_tensions`; the
tests check it against the force kernel). Positive tension pulls an edge shorter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import cell_areas_perimeters, edge_cells, min_image_vectors
from .tissue import Tissue

MIN_LINE_WIDTH = 0.01
"""Thinnest edge line drawn by :func:`plot_tension_map` (points)."""


@dataclass
class EdgeTensions:
    """Per unique edge: ``vertices`` (Ne, 2), ``cells`` (Ne, 2; -1 on a free boundary),
    ``tension`` T_e, ``heterotypic`` (both cells present and of different types) and
    ``kind``: 0 = homotypic type 0, 1 = homotypic type 1, 2 = heterotypic, -1 boundary."""

    vertices: np.ndarray
    cells: np.ndarray
    tension: np.ndarray
    heterotypic: np.ndarray
    kind: np.ndarray

    def summary(self) -> dict:
        """Means, standard deviations and counts of heterotypic and homotypic tensions."""
        out = {}
        groups = {"heterotypic": self.kind == 2, "homotypic": (self.kind == 0) | (self.kind == 1),
                  "homotypic_type0": self.kind == 0, "homotypic_type1": self.kind == 1}
        for name, sel in groups.items():
            t = self.tension[sel]
            out[f"n_{name}"] = int(t.size)
            out[f"mean_{name}"] = float(t.mean()) if t.size else float("nan")
            out[f"std_{name}"] = float(t.std()) if t.size else float("nan")
        return out


def edge_tensions(tissue: Tissue, model) -> EdgeTensions:
    """Tension ``T_e`` of every edge (module doc), in energy per length."""
    e, cells = edge_cells(tissue)
    _, perim = cell_areas_perimeters(tissue)
    dp = 2.0 * model.kp * (perim - model.cell_p0(tissue.cell_types))
    present = cells >= 0
    safe = np.maximum(cells, 0)
    tension = np.where(present, dp[safe], 0.0).sum(axis=1)
    types = tissue.cell_types[safe]
    both = present.all(axis=1)
    het = both & (types[:, 0] != types[:, 1])
    tension = tension + model.gamma * het
    kind = np.where(het, 2, np.where(both, types[:, 0], -1))
    return EdgeTensions(e, cells, tension, het, kind)


def cell_pressures(tissue: Tissue, model) -> np.ndarray:
    """``Pi_c = -2 Ka (A_c - A0_c)`` of every cell (energy per area)."""
    areas, _ = cell_areas_perimeters(tissue)
    return -2.0 * model.ka * (areas - model.cell_a0(tissue.cell_types))


def forces_from_tensions(tissue: Tissue, model) -> np.ndarray:
    """Vertex forces rebuilt from edge tensions and cell pressures, shape (Nv, 2)."""
    et = edge_tensions(tissue, model)
    pos, box = tissue.positions, tissue.box
    f = np.zeros_like(pos)
    d = min_image_vectors(pos[et.vertices[:, 1]] - pos[et.vertices[:, 0]], box)
    u = d / np.linalg.norm(d, axis=1)[:, None]
    np.add.at(f, et.vertices[:, 0], et.tension[:, None] * u)
    np.add.at(f, et.vertices[:, 1], -et.tension[:, None] * u)
    pi = cell_pressures(tissue, model)
    n = tissue.cell_nverts
    k = np.arange(tissue.cell_vertices.shape[1])
    valid = k[None, :] < n[:, None]
    cv = tissue.cell_vertices
    nxt = np.take_along_axis(cv, (k[None, :] + 1) % n[:, None], axis=1)
    prv = np.take_along_axis(cv, (k[None, :] - 1) % n[:, None], axis=1)
    v, vn, vp = cv[valid], nxt[valid], prv[valid]
    owner = np.repeat(np.arange(tissue.n_cells), n)
    # r_{k+1} - r_{k-1}
    span = min_image_vectors(pos[vn] - pos[v], box) + min_image_vectors(pos[v] - pos[vp], box)
    grad = 0.5 * np.stack([span[:, 1], -span[:, 0]], axis=1)
    np.add.at(f, v, pi[owner][:, None] * grad)
    return f


# ------------------------------------------------------------------------------- pictures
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


def plot_tension_map(tissue: Tissue, model, ax=None, *, max_width: float = 3.0,
                     title: str | None = None):
    """Edges drawn with width proportional to ``|T_e|`` (red positive, blue negative),
    heterotypic edges dash-dotted, over cells faintly coloured by type, on ``ax`` (a new
    figure if None). Returns the Axes (conventions in :mod:`vertexmix.plot`)."""
    from matplotlib.collections import LineCollection

    from .plot import new_axes, plot_tissue

    if ax is None:
        ax = new_axes((6, 6 * tissue.box[1] / tissue.box[0]))
    plot_tissue(tissue, ax, edgecolor="none", linewidth=0.0, legend=False)
    for coll in ax.collections:
        coll.set_alpha(0.35)
    et = edge_tensions(tissue, model)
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


def plot_tension_histogram(tissue: Tissue, model, ax=None, *, bins: int = 30,
                           title: str | None = None):
    """Histograms of heterotypic (black) and homotypic (by type colour) tensions, with
    vertical lines at their means, on ``ax`` (a new figure if None). Returns the Axes."""
    from .plot import TYPE_COLORS, new_axes

    if ax is None:
        ax = new_axes((5, 3.5))
    et = edge_tensions(tissue, model)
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


def save_tension_figure(tissues: dict, model, path, *, axes=None):
    """One row per tissue (``{label: tissue}``): tension map and histogram, on ``axes``
    (``len(tissues) x 2``; a new bare figure if None), PNG at ``path``; returns the array
    of Axes (conventions in :mod:`vertexmix.plot`)."""
    from .atomic import savefig

    made = axes is None
    if made:
        from matplotlib.figure import Figure

        n = len(tissues)
        axes = Figure(figsize=(10, 4.8 * n)).subplots(n, 2, squeeze=False,
                                                      gridspec_kw={"width_ratios": [1.1, 1]})
    axes = np.asarray(axes).reshape(len(tissues), 2)
    for row, (label, t) in zip(axes, tissues.items(), strict=True):
        plot_tension_map(t, model, row[0], title=f"{label}: line tension map")
        plot_tension_histogram(t, model, row[1], title=f"{label}: tension histograms")
    fig = axes[0, 0].figure
    if made:
        fig.tight_layout()
    savefig(fig, path, dpi=130)
    return axes
