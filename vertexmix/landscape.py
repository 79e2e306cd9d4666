"""Sorted versus mixed zero-temperature energies (paper Fig. 4, Table S3).

For each realization a random periodic Voronoi tessellation of ``N`` cells is built once
and minimized with FIRE twice: with sorted halves (cells whose centroid lies in the left
half of the box are type 0) and with random 50:50 types. The per-realization ratio
``E_s / E_m`` is reported with its mean, standard deviation (the spread) and standard
error, together with the ratio of the mean energies. The paper scans ``Delta`` at
``s_av = 3.85, Ka = 100`` and ``alpha`` at ``s0 = 3.85, Ka = 1``, N = 100, 400, 900,
250 realizations, at most 1e5 FIRE steps, ``l_c = 0.04``.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from .minimize import FIRE
from .model import VertexModel

LANDSCAPE_FIRE = FIRE(tol=1e-12, max_steps=100_000)
"""The paper stops at max |F| < 1e-13; at Ka = 100 and N >= 400 the force rounding floor is
close to that, so the default here is 1e-12 (energy change far below 1e-12)."""


@dataclass
class SortedMixed:
    """Energies of ``n`` realizations: ``e_sorted``, ``e_mixed`` (arrays), and how many of
    the minimizations converged (``converged``, out of ``2 n``)."""

    model: VertexModel
    n_cells: int
    e_sorted: np.ndarray
    e_mixed: np.ndarray
    converged: int

    @property
    def ratios(self) -> np.ndarray:
        return self.e_sorted / self.e_mixed

    def summary(self) -> dict:
        r = self.ratios
        n = r.size
        return {"n_cells": self.n_cells, "realizations": n,
                "ratio_mean": float(r.mean()), "ratio_std": float(r.std(ddof=1)) if n > 1 else 0.0,
                "ratio_se": float(r.std(ddof=1) / np.sqrt(n)) if n > 1 else 0.0,
                "ratio_of_means": float(self.e_sorted.mean() / self.e_mixed.mean()),
                "e_sorted_mean": float(self.e_sorted.mean()),
                "e_mixed_mean": float(self.e_mixed.mean()),
                "converged": self.converged, "minimizations": 2 * n}


def _one(args) -> tuple[float, float, int]:
    model, n_cells, seed, fire = args
    from .build import assign_types, random_tissue
    from .minimize import minimize

    s_tissue, s_types = np.random.SeedSequence(seed).generate_state(2)
    t = random_tissue(n_cells, seed=int(s_tissue))
    rs = minimize(assign_types(t, "sorted"), model, fire)
    rm = minimize(assign_types(t, "random", seed=int(s_types)), model, fire)
    return rs.energy, rm.energy, int(rs.converged) + int(rm.converged)


def sorted_vs_mixed(model: VertexModel, n_cells: int = 400, n_realizations: int = 250, *,
                    seed: int = 0, fire: FIRE = LANDSCAPE_FIRE, workers: int = 1) -> SortedMixed:
    """Minimize ``n_realizations`` tessellations sorted and mixed (module doc).

    Realization ``k`` uses seed ``(seed, k)``, so results do not depend on ``workers``
    (processes started with ``spawn``; numba threads do not survive ``fork``).
    """
    tasks = [(model, int(n_cells), [int(seed), k], fire) for k in range(int(n_realizations))]
    if workers > 1:
        import multiprocessing as mp

        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as ex:
            out = list(ex.map(_one, tasks))
    else:
        out = [_one(t) for t in tasks]
    es, em, ok = (np.array(x) for x in zip(*out, strict=True))
    return SortedMixed(model, int(n_cells), es, em, int(ok.sum()))


def ratio_vs_delta(deltas, *, s_av: float = 3.85, ka: float = 100.0, n_cells: int = 400,
                   n_realizations: int = 250, seed: int = 0, **kw) -> list[dict]:
    """``E_s/E_m`` against the shape disparity Delta (Fig. 4a)."""
    rows = []
    for d in deltas:
        m = VertexModel.bidisperse(s_av, float(d), ka=ka)
        rows.append({"delta": float(d), **sorted_vs_mixed(m, n_cells, n_realizations,
                                                          seed=seed, **kw).summary()})
    return rows


def ratio_vs_alpha(alphas, *, s0: float = 3.85, ka: float = 1.0, n_cells: int = 400,
                   n_realizations: int = 250, seed: int = 0, **kw) -> list[dict]:
    """``E_s/E_m`` against the preferred-area ratio alpha (Fig. 4b)."""
    rows = []
    for a in alphas:
        m = VertexModel.bidisperse(s0, 0.0, float(a), ka=ka)
        rows.append({"alpha": float(a), **sorted_vs_mixed(m, n_cells, n_realizations,
                                                          seed=seed, **kw).summary()})
    return rows


def plot_ratios(rows: list[dict], path, *, key: str) -> None:
    """PNG of ``E_s/E_m`` (mean, error bars: standard deviation) against ``key``
    (``"delta"`` or ``"alpha"``), one curve per ``n_cells``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .atomic import savefig

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    for n in sorted({r["n_cells"] for r in rows}):
        sel = [r for r in rows if r["n_cells"] == n]
        ax.errorbar([r[key] for r in sel], [r["ratio_mean"] for r in sel],
                    yerr=[r["ratio_std"] for r in sel], marker="o", ms=4, capsize=3,
                    label=f"N = {n}")
    ax.axhline(1.0, color="0.5", lw=0.7, ls="--")
    ax.set_xlabel({"delta": "shape disparity Delta", "alpha": "area ratio alpha"}.get(key, key))
    ax.set_ylabel("E_s / E_m")
    ax.legend(fontsize=8)
    fig.tight_layout()
    savefig(fig, path, dpi=150)
    plt.close(fig)
