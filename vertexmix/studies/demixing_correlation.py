"""Differential T1 barriers against demixing: Fig. 5c (shape) and Fig. S6c (area).

The paper plots, at ``s_av = 3.85`` (shape) and ``s0 = 3.85`` (area), the differential
barrier ``delta E_b`` of the 3:1 classes (:mod:`vertexmix.studies.t1_barriers`) beside the
demixing relative to the mixed state, ``DP_f - dp_random``, of the finite-temperature
mixtures (Fig. 5c: "a quite strong correlation"; Fig. S6c: "a correlation between demixing
and delta E_b, although the amplitude of both effects is quite small"). DP_f is read from
the table of the mixture study in the same output folder (``OUT/shape-mixtures/summary.csv``
or ``OUT/area-mixtures/summary.csv``: run it first with the same ``--out`` and scale) and
interpolated linearly to the barrier grid (Tables S1, S2 and S4 use different grids; a
barrier point outside the DP grid is left out).

Their Pearson correlation ``r`` is decided on Fisher's ``z = atanh r``, whose standard
error combines r's own sampling error ``1 / sqrt(n - 3)`` over the ``n`` points with the
spread of ``z`` over redraws of the points within their error bars: undefined, hence
undecided, for ``n <= 3`` (the paper's three Deltas and three alphas).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from ..plot.studies.barriers import barrier_vs_demixing
from .base import Context
from .verdicts import N_SE, Check, fmt, significance

MC_DRAWS = 2000


@dataclass(frozen=True)
class Panel:
    """One correlation figure: its file ``name`` and ``figure`` label, the disparity
    ``key`` of the barrier rows and its ``column`` in the mixture ``study``'s summary,
    the mixture parameter held fixed (``fixed``, its value ``at``) and an axis ``label``."""

    name: str
    figure: str
    key: str
    column: str
    study: str
    fixed: str
    at: float
    label: str

    @property
    def claim(self) -> str:
        sym = "Delta" if self.key == "delta" else "alpha"
        return (f"{self.figure}: delta E_b({sym}) and DP_f({sym}) - dp_random are "
                "positively correlated")


SHAPE = Panel("fig5c", "Fig. 5c", "delta", "Delta", "shape-mixtures", "s_av", 3.85,
              "shape disparity Delta (s_av = 3.85)")
AREA = Panel("figS6c", "Fig. S6c", "alpha", "alpha", "area-mixtures", "s0", 3.85,
             "area ratio alpha (s0 = 3.85)")


def dp_excess_table(ctx: Context, panel: Panel) -> list[dict] | None:
    """Rows (``panel.key``, ``dp_excess``, ``dp_excess_sem``) of the mixture study's
    summary in the same output folder, or None (with a note) when it has not been run."""
    path = ctx.root / panel.study / "summary.csv"
    if not path.exists():
        ctx.notes.append(f"{panel.figure} needs DP_f: run the study {panel.study} at scale "
                         f"{ctx.scale} into the same output folder first ({path} is missing)")
        return None
    with open(path, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r.get(panel.column) not in (None, "")]
    return sorted(({panel.key: float(r[panel.column]), "dp_excess": float(r["dp_excess"]),
                    "dp_excess_sem": float(r["dp_excess_sem"])} for r in rows),
                  key=lambda r: r[panel.key])


def interpolate(dp: list[dict], barriers: list[dict], key: str) -> list[dict]:
    """DP_f - dp_random of ``dp`` (sorted by ``key``) interpolated linearly to each barrier
    row inside its range (the errors combined with the same weights), beside the row's
    ``delta_eb`` and ``se``."""
    x = np.array([r[key] for r in dp])
    out = []
    for r in barriers:
        if not x[0] <= r[key] <= x[-1]:
            continue
        k = min(max(int(np.searchsorted(x, r[key])), 1), x.size - 1) if x.size > 1 else 0
        u = 0.0 if x.size == 1 else (r[key] - x[k - 1]) / (x[k] - x[k - 1])
        lo, hi = dp[max(k - 1, 0)], dp[k]
        out.append({key: r[key], "delta_eb": r["delta_eb"], "delta_eb_se": r["se"],
                    "dp_excess": float((1 - u) * lo["dp_excess"] + u * hi["dp_excess"]),
                    "dp_excess_sem": float(np.hypot((1 - u) * lo["dp_excess_sem"],
                                                    u * hi["dp_excess_sem"]))})
    return out


def demixing_correlation(ctx: Context, panel: Panel, barriers: list[dict]) -> dict | None:
    """The table, figure and correlation of ``panel`` from the study's barrier rows (None
    without the DP table)."""
    dp = dp_excess_table(ctx, panel)
    sel = sorted((r for r in barriers if abs(r[panel.fixed] - panel.at) < 1e-9),
                 key=lambda r: r[panel.key])
    if dp is None or not sel:
        return None
    rows = interpolate(dp, sel, panel.key)
    ctx.table(panel.name, rows)
    r, r_se = correlation([q["dp_excess"] for q in rows], [q["delta_eb"] for q in rows],
                          [q["dp_excess_sem"] for q in rows], [q["delta_eb_se"] for q in rows])
    title = (f"{panel.figure}: correlation r = {fmt(r)} (SE of atanh r: {fmt(r_se)}) over "
             f"{len(rows)} points")
    ctx.figure(barrier_vs_demixing(dp, rows, sel, key=panel.key, xlabel=panel.label,
                                   mixtures=panel.study, title=title), panel.name)
    return {"r": r, "z_se": r_se, "n": len(rows), "rows": rows}


def demixing_check(panel: Panel, corr: dict | None) -> Check:
    """The check of ``panel``'s correlation (undecided without the DP table)."""
    if corr is None:
        return Check(panel.claim, None, f"no DP_f table (run {panel.study} first)")
    sym = "Delta" if panel.key == "delta" else "alpha"
    listing = ", ".join(f"{q[panel.key]:g}: dE_b {fmt(q['delta_eb'], q['delta_eb_se'])}, "
                        f"DP {fmt(q['dp_excess'], q['dp_excess_sem'])}" for q in corr["rows"])
    return correlation_check(panel.claim, corr["r"], corr["z_se"], corr["n"], listing,
                             unit=f"{sym}s")


R_MAX = 1.0 - 1e-12
"""|r| is clipped to this before ``atanh`` (a perfect correlation gives a large, finite z)."""


def correlation(x, y, x_se, y_se, *, draws: int = MC_DRAWS, seed: int = 0
                ) -> tuple[float, float]:
    """Pearson ``r`` of the ``n`` points ``(x, y)`` and the standard error of Fisher's
    ``z = atanh r``: ``sqrt(1 / (n - 3) + var z)``, r's sampling error for ``n`` points
    (normal in z) combined with the variance of z over ``draws`` redraws of every point
    within its Gaussian errors. ``r`` is NaN below 3 points, the error NaN below 4
    (``1 / (n - 3)`` undefined: undecided)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return float("nan"), float("nan")
    r = float(np.corrcoef(x, y)[0, 1])
    if x.size <= 3:
        return r, float("nan")
    rng = np.random.default_rng(seed)
    xs = x + rng.standard_normal((draws, x.size)) * np.nan_to_num(np.asarray(x_se, float))
    ys = y + rng.standard_normal((draws, y.size)) * np.nan_to_num(np.asarray(y_se, float))
    xc = xs - xs.mean(axis=1, keepdims=True)
    yc = ys - ys.mean(axis=1, keepdims=True)
    rs = (xc * yc).sum(axis=1) / np.sqrt((xc**2).sum(axis=1) * (yc**2).sum(axis=1))
    z_draws = np.arctanh(np.clip(rs, -R_MAX, R_MAX))
    return r, float(np.sqrt(1.0 / (x.size - 3) + np.nanvar(z_draws, ddof=1)))



def correlation_check(claim: str, r: float, z_se: float, n: int, listing: str, *,
                      unit: str = "Deltas") -> Check:
    """:func:`significance` of Fisher's ``z = atanh r`` with its error from
    :func:`correlation` (normal in z, no further degrees of freedom); undecided below 4
    points (``unit``), and then it names how many points would resolve the present ``r``."""
    z = float(np.arctanh(np.clip(r, -R_MAX, R_MAX))) if np.isfinite(r) else float("nan")
    c = significance(claim, z, z_se, f"Pearson r = {fmt(r)} over {n} {unit}, Fisher z = "
                     f"atanh r (SE sqrt(1/(n - 3) + redraw variance)) ({listing})")
    if c.holds is not None:
        return c
    if not (np.isfinite(z) and np.isfinite(z_se)):
        return Check(claim, None, c.detail + f"; r's own error needs at least 4 {unit} "
                     f"(now {n})")
    v = z_se**2 - 1.0 / (n - 3)  # the redraw part, which more points do not shrink
    need = (z / N_SE) ** 2 - v
    more = (f"about {int(np.ceil(3 + 1 / need))} {unit} (now {n})" if need > 0 else
            "smaller error bars on the points first (their redraw spread alone is too large)")
    return Check(claim, None, c.detail + f"; resolving r = {fmt(r)} needs {more}")


__all__ = ["AREA", "SHAPE", "Panel", "correlation", "correlation_check",
           "demixing_check", "demixing_correlation", "dp_excess_table", "interpolate"]
