"""Sorted versus mixed zero-temperature energies (paper Fig. 4, Table S3).

For each realization a random periodic Voronoi tessellation of ``N`` cells is built once
and given sorted halves (cells whose centroid lies in the left half of the box are type 0)
and random 50:50 types; each is annealed (Brownian dynamics at T = 0.01, Table S3; the
sorted one only while it stays sorted, :mod:`vertexmix.landscape.anneal`) and minimized with FIRE.
Reported: the ratio of the ensemble means ``<E_s>/<E_m>`` and the paired difference
``<E_s - E_m>``, each with its standard error, over the realizations whose two
minimizations converged; the mean of the per-tiling ratios only as a secondary number (it
is dominated by near-zero denominators). The paper scans ``Delta`` at
``s_av = 3.85, Ka = 100`` and ``alpha`` at ``s0 = 3.85, Ka = 1``, N = 100, 400, 900,
250 realizations, at most 1e5 FIRE steps, ``l_c = 0.04``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..analysis.statistics import mean_sem
from ..base.errors import SimulationError
from ..base.tasks import TaskStore, ordered_results
from ..engine.fire import FIRE
from ..engine.model import VertexModel
from .anneal import TABLE_ANNEAL, Anneal, anneal

LANDSCAPE_FIRE = FIRE(tol=1e-13, max_steps=100_000)
"""Table S3: max |F| < 1e-13 (raised to the rounding floor where that is higher,
:func:`vertexmix.landscape.minimize.force_floor`), at most 1e5 steps."""


@dataclass
class SortedMixed:
    """Energies of ``n`` realizations (arrays): ``e_sorted``, ``e_mixed``, whether each
    minimization converged (``ok_sorted``, ``ok_mixed``; ``n_stalled`` of them by the energy
    stall criterion of :mod:`vertexmix.landscape.minimize`), the DP of the sorted state after
    annealing (``dp_sorted``) and the time it was annealed (``anneal_sorted``, tau; less
    than asked when it stopped staying sorted, :mod:`vertexmix.landscape.anneal`; the mixed state is
    annealed as long, with the same noise) and the annealing step used (``anneal_dt``,
    halved where a cell inverted)."""

    model: VertexModel
    n_cells: int
    e_sorted: np.ndarray
    e_mixed: np.ndarray
    ok_sorted: np.ndarray
    ok_mixed: np.ndarray
    dp_sorted: np.ndarray
    anneal_sorted: np.ndarray
    anneal_dt: np.ndarray
    anneal: Anneal = TABLE_ANNEAL
    n_stalled: int = 0
    n_failed: int = 0
    """Minimizations that failed numerically (a :class:`SimulationError`: two vertices met,
    a cell inverted; both of a realization whose annealing failed); they count as not
    converged, with NaN energies."""

    @property
    def used(self) -> np.ndarray:
        """Realizations whose two minimizations both converged (the others are left out)."""
        return self.ok_sorted & self.ok_mixed

    def summary(self) -> dict:
        """Ratio of the ensemble means ``<E_s>/<E_m>`` and the paired difference
        ``<E_s - E_m>`` with standard errors (the ratio's by the delta method over the
        pairs); the mean of the per-tiling ratios as a secondary number. Only realizations
        with both minimizations converged are used; the same numbers over every
        realization with two energies, the unconverged minima included (their energies
        creep by about 1e-7 per 5e4 steps, docs/landscape.md), carry the suffix ``_all``:
        a check that leaving them out does not bias the result."""
        u = self.used
        every = np.isfinite(self.e_sorted) & np.isfinite(self.e_mixed)
        out = {"n_cells": self.n_cells, "realizations": int(u.size), "n_used": int(u.sum()),
               "converged": int(self.ok_sorted.sum() + self.ok_mixed.sum()),
               "minimizations": 2 * int(u.size), "n_stalled": int(self.n_stalled),
               "n_failed": int(self.n_failed),
               "converged_fraction": float((self.ok_sorted.sum() + self.ok_mixed.sum())
                                           / max(1, 2 * u.size)),
               **self.anneal.as_dict(self.model),
               "anneal_sorted_mean": _nan_mean(self.anneal_sorted),
               "anneal_dt_used": float(np.nanmin(self.anneal_dt, initial=np.inf)),
               "dp_sorted_mean": _nan_mean(self.dp_sorted),
               **pair_statistics(self.e_sorted[u], self.e_mixed[u])}
        every_stats = pair_statistics(self.e_sorted[every], self.e_mixed[every])
        out["n_all"] = int(every.sum())
        for key in ("ratio_of_means", "ratio_of_means_se", "diff_mean", "diff_se"):
            out[f"{key}_all"] = every_stats[key]
        return out


def pair_statistics(es: np.ndarray, em: np.ndarray) -> dict:
    """``<E_s>/<E_m>`` (its error by the delta method over the pairs,
    ``var = (var_s - 2 R cov_sm + R^2 var_m) / (n <E_m>^2)``), ``<E_s - E_m>`` with its
    error, the means, and the mean of the per-pair ratios, over the pairs ``(es, em)``."""
    n = es.size
    nan = float("nan")
    if n == 0:
        return {"ratio_of_means": nan, "ratio_of_means_se": nan, "diff_mean": nan,
                "diff_se": nan, "e_sorted_mean": nan, "e_mixed_mean": nan,
                "ratio_mean": nan, "ratio_se": nan}
    ms, mm = float(es.mean()), float(em.mean())
    ratio = ms / mm
    ratio_se = nan
    if n > 1:
        c = np.cov(es, em, ddof=1)
        var = (c[0, 0] - 2 * ratio * c[0, 1] + ratio**2 * c[1, 1]) / (n * mm**2)
        ratio_se = float(np.sqrt(max(var, 0.0)))
    diff_mean, diff_se, _ = mean_sem(es - em)
    per_mean, per_se, _ = mean_sem(es / em)
    return {"ratio_of_means": ratio, "ratio_of_means_se": ratio_se, "diff_mean": diff_mean,
            "diff_se": diff_se, "e_sorted_mean": ms, "e_mixed_mean": mm,
            "ratio_mean": per_mean, "ratio_se": per_se}


def anneal_sorted_and_mixed(tissue, model, params: Anneal, *, types_seed: int,
                            noise_seed: int) -> tuple:
    """``tissue`` with sorted halves and with random 50:50 types (``types_seed``), each
    annealed (:mod:`vertexmix.landscape.anneal`): the sorted one while it stays sorted, the
    mixed one for as long, with the same noise (so that identical types give the same state
    exactly). Returns the two :class:`vertexmix.landscape.anneal.AnnealResult`."""
    from ..engine.build import assign_types

    a_s = anneal(assign_types(tissue, "sorted"), model, params, seed=noise_seed,
                 keep_sorted=True)
    a_m = anneal(assign_types(tissue, "random", seed=types_seed), model,
                 replace(params, time=a_s.time), seed=noise_seed)
    return a_s, a_m


def _nan_mean(x: np.ndarray) -> float:
    """Mean over the realizations whose annealing did not fail (NaN if none)."""
    ok = np.isfinite(x)
    return float(x[ok].mean()) if ok.any() else float("nan")


def _minimum(tissue, model: VertexModel, fire: FIRE) -> tuple[float, bool, bool, bool]:
    """``(energy, converged, stalled, failed)`` of the FIRE minimum of ``tissue``; a
    :class:`SimulationError` (two vertices met, a cell inverted) is a failed minimization
    (NaN energy, not converged), so that one numerical failure does not end an ensemble."""
    from .minimize import minimize

    try:
        r = minimize(tissue, model, fire)
    except SimulationError:
        return float("nan"), False, False, True
    return r.energy, r.converged, r.stalled, False


def _one(args) -> tuple:
    model, n_cells, seed, fire, params = args
    from ..engine.build import random_tissue

    s_tissue, s_types, s_noise = np.random.SeedSequence(seed).generate_state(3)
    t = random_tissue(n_cells, seed=int(s_tissue))
    try:
        a_s, a_m = anneal_sorted_and_mixed(t, model, params, types_seed=int(s_types),
                                           noise_seed=int(s_noise))
    except SimulationError:  # the annealing failed: both minimizations count as failed
        nan = float("nan")
        return nan, nan, False, False, nan, nan, nan, 0, 2
    es, oks, sts, fs = _minimum(a_s.tissue, model, fire)
    em, okm, stm, fm = _minimum(a_m.tissue, model, fire)
    return (es, em, oks, okm, a_s.dp_after, a_s.time, min(a_s.dt, a_m.dt),
            int(sts) + int(stm), int(fs) + int(fm))


def sorted_vs_mixed(model: VertexModel, n_cells: int = 400, n_realizations: int = 250, *,
                    seed: int = 0, fire: FIRE = LANDSCAPE_FIRE, anneal: Anneal = TABLE_ANNEAL,
                    workers: int = 1, store: TaskStore | str | Path | None = None,
                    scheduler: str | None = None) -> SortedMixed:
    """Anneal and minimize ``n_realizations`` tessellations sorted and mixed (module doc).

    Realization ``k`` uses seed ``(seed, k)``, so results do not depend on ``workers``
    (processes started with ``spawn``; numba threads do not survive ``fork``). With a
    ``store`` folder every realization is kept as it finishes and not computed again
    (:mod:`vertexmix.base.tasks`): a killed run resumes, a larger one extends it. With a
    Dask ``scheduler`` address its workers compute the realizations.
    """
    tasks = [(model, int(n_cells), [int(seed), k], fire, anneal)
             for k in range(int(n_realizations))]
    out = list(ordered_results(_one, tasks, workers=workers, store=store, scheduler=scheduler))
    es, em, oks, okm, dps, ts, dts, stalls, failed = (np.array(x)
                                                      for x in zip(*out, strict=True))
    return SortedMixed(model, int(n_cells), es, em, oks.astype(bool), okm.astype(bool), dps,
                       ts, dts, anneal, int(stalls.sum()), int(failed.sum()))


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
