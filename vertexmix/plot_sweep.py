"""Pictures of a collected sweep: a heat map over two parameters, curves over one.

Input: the per-point table of :func:`vertexmix.sweep.collect` (``points``: one dict per grid
point with its parameters ``section.key``, ``n_done`` and ``<quantity>.mean`` /
``<quantity>.sem`` over the replicas). The parameters that take more than one value
decide the picture:

* one: ``quantity`` against it, mean +- standard error over the replicas (error bars);
* two: a heat map of the mean over the grid (as the paper's Fig. 1b, D_eff over s_av and
  Delta), each cell labelled with its value; ``model.s0`` goes on the x axis when it is
  one of the two, otherwise the first in alphabetical order. Points missing from the
  grid stay blank. A positive quantity spanning more than a factor 10 gets a logarithmic
  colour scale (D_eff does);
* none or more than two: an error naming them (make a smaller sweep, or plot
  ``points.csv`` yourself).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .errors import ConfigError  # noqa: E402

LABELS = {"model.s0": "s_av (mean preferred shape index)", "model.delta": "Delta = s0_2 - s0_1",
          "model.a0_ratio": "alpha = A0_2 / A0_1", "dynamics.temperature": "temperature T",
          "model.ka": "Ka", "model.gamma": "gamma (heterotypic tension)"}
NOT_PARAMS = ("point", "n_done")


def varying_parameters(points: list[dict]) -> list[str]:
    """The parameters that take more than one value over the points (x axis first)."""
    keys = sorted({k for p in points for k in p
                   if k not in NOT_PARAMS and not k.endswith((".mean", ".sem"))})
    vary = [k for k in keys if len({p.get(k) for p in points}) > 1]
    if "model.s0" in vary:
        vary.remove("model.s0")
        vary.insert(0, "model.s0")
    return vary


def _values(points: list[dict], quantity: str) -> tuple[np.ndarray, np.ndarray]:
    names = sorted({k[:-5] for p in points for k in p if k.endswith(".mean")})
    if quantity not in names:
        raise ConfigError(f"--plot-quantity: {quantity!r} is not in the collected points "
                          f"(have: {', '.join(names) or 'none: no run is done'})")

    def num(v):
        return float(v) if v not in ("", None) else np.nan

    mean = np.array([num(p.get(f"{quantity}.mean")) for p in points])
    sem = np.array([num(p.get(f"{quantity}.sem")) for p in points])
    return mean, sem


def plot_sweep(points: list[dict], quantity: str = "d_eff", ax=None):
    """Draw ``quantity`` over the sweep (module doc) on ``ax``; returns the Axes."""
    if not points:
        raise ConfigError("sweep plot: no grid point has a finished run")
    vary = varying_parameters(points)
    if len(vary) not in (1, 2):
        raise ConfigError(f"sweep plot: {len(vary)} parameters vary "
                          f"({', '.join(vary) or 'none'}); a plot takes one or two")
    mean, sem = _values(points, quantity)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.2), constrained_layout=True)
    n_done = [int(p.get("n_done", 0)) for p in points]
    reps = f"{min(n_done)}-{max(n_done)}" if min(n_done) != max(n_done) else f"{n_done[0]}"
    if len(vary) == 1:
        _curve(ax, points, vary[0], mean, sem, quantity)
    else:
        _heatmap(ax, points, vary, mean, quantity)
    ax.set_title(f"{quantity}, mean over {reps} replica(s) per point", fontsize=9)
    return ax


def _curve(ax, points, key, mean, sem, quantity) -> None:
    x = np.array([float(p[key]) for p in points])
    order = np.argsort(x)
    ax.errorbar(x[order], mean[order], yerr=np.nan_to_num(sem[order]), marker="o", ms=4,
                capsize=3, color="k", lw=1)
    ax.set_xlabel(LABELS.get(key, key))
    ax.set_ylabel(f"{quantity} (mean +- SE)")


def _heatmap(ax, points, vary, mean, quantity) -> None:
    from matplotlib.colors import LogNorm

    xs = sorted({float(p[vary[0]]) for p in points})
    ys = sorted({float(p[vary[1]]) for p in points})
    grid = np.full((len(ys), len(xs)), np.nan)
    for p, m in zip(points, mean, strict=True):
        grid[ys.index(float(p[vary[1]])), xs.index(float(p[vary[0]]))] = m
    ok = grid[np.isfinite(grid)]
    norm = None
    if ok.size and ok.min() > 0 and ok.max() > 10 * ok.min():
        norm = LogNorm(vmin=ok.min(), vmax=ok.max())
    mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(grid), norm=norm,
                         cmap="viridis", shading="flat")
    ax.figure.colorbar(mesh, ax=ax, label=quantity)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            if np.isfinite(grid[i, j]):
                light = mesh.norm(grid[i, j]) < 0.6
                ax.text(x, y, f"{grid[i, j]:.2g}", ha="center", va="center", fontsize=7,
                        color="w" if light else "k")
    ax.set_xticks(xs)
    ax.set_yticks(ys)
    ax.set_xlabel(LABELS.get(vary[0], vary[0]))
    ax.set_ylabel(LABELS.get(vary[1], vary[1]))


def _edges(values: list[float]) -> np.ndarray:
    """Cell edges halfway between grid values (one unit wide for a single value)."""
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def save_sweep_plot(points: list[dict], path, quantity: str = "d_eff") -> None:
    """Write :func:`plot_sweep` of ``quantity`` as a PNG at ``path`` (atomically)."""
    from .atomic import savefig

    ax = plot_sweep(points, quantity)
    savefig(ax.figure, path, dpi=130)
    plt.close(ax.figure)
