"""Fig. 4: energy of sorted over mixed FIRE minima, E_s / E_m, Table S3.

Each realization is one random periodic tiling given sorted halves (type 1 in the left
half) and random 50:50 types, each annealed at T = 0.01 (Table S3; the sorted one only
while it stays sorted) and minimized with FIRE (max |F| < 1e-13, 1e5 steps;
:func:`vertexmix.landscape.sorted_mixed.sorted_vs_mixed`). Shape disparity Delta at ``s_av = 3.85``,
Ka = 100; area ratio alpha at ``s0 = 3.85``, Ka = 1. Reported: the ratio of the ensemble
means ``<E_s>/<E_m>`` and the paired difference ``<E_s - E_m>`` with standard errors (the
mean of the per-tiling ratios as a secondary number). The paper: ``E_s / E_m > 1`` and
growing with Delta and alpha, most clearly at the larger N: no energetic drive to demix.

Points whose mean mixed energy ``<E_m>`` is below :data:`ROUNDING` per cell (at small Delta
the minima are nearly stress-free, ``<E_m>`` ~ 1e-22) have no ratio: rounding noise over
rounding noise, or a finite ``<E_s>`` over zero (a few sorted tilings that kept some
stress). They are left out of the "grows with" trend, and the verdict names them and says
which; so are points of identical types (Delta = 0, alpha = 1: E_s = E_m exactly, a ratio
of 1 with no error, which would set an unweighted fit). Every row records the force
tolerance FIRE applied (``tol_applied``). Beside the numbers over the tilings whose minima
both converged, the verdict gives the same over every tiling, the unconverged minima
included (``_all``), to show what leaving them out does.

``anneal_time`` (tau; :data:`vertexmix.landscape.anneal.DEFAULT_TIME`) is the Brownian
annealing at T = 0.01 before FIRE; ``--set anneal_time=0`` minimizes the raw tilings.
"""

from __future__ import annotations

from .base import Context, Study
from .verdicts import Check, Scale, every, fmt, significance, trend_check

PAPER = {"n_cells": [100, 400, 900], "realizations": {"100": 250, "400": 250, "900": 250},
         "delta": [0.0, 0.03, 0.06, 0.09, 0.12], "alpha": [1.0, 1.5, 2.0, 2.5],
         "s_av": 3.85, "ka_delta": 100.0, "ka_alpha": 1.0, "max_fire_steps": 100_000,
         "anneal_time": 100.0}
QUICK = {**PAPER, "n_cells": [100, 400], "realizations": {"100": 16, "400": 3}}
TINY = {**PAPER, "n_cells": [36], "realizations": {"36": 2}, "delta": [0.0, 0.12],
        "alpha": [1.0, 2.5]}
ROUNDING = 1e-12
"""Energy per cell (Kp <A0>) below which a mean minimum energy is rounding noise: the
energy error of a force resolved to the rounding floor is ~ F^2 / k ~ 1e-24 per vertex,
and stress-free minima sit at 1e-22 (docs/landscape.md)."""
SECONDS_PER_PAIR = {100: 1.3, 400: 5.0, 900: 12.2}
"""Measured core-seconds per realization (two annealings of 100 tau, two FIRE minimizations
of at most 1e5 steps), averaged over the nine points of the paper-scale run with 50 tilings
(docs/reproduction.md; Ka = 100 points cost about twice the Ka = 1 ones); 900 estimated
(about N^1.1)."""


def cost(p: dict) -> float:
    pts = len(p["delta"]) + len(p["alpha"])
    return sum(pts * p["realizations"][str(n)] * SECONDS_PER_PAIR.get(n, 15.0)
               for n in p["n_cells"]) / 3600.0


def tol_applied(fire, model, n_cells: int) -> float:
    """The force tolerance FIRE applies to a random tissue of ``n_cells`` cells (box side
    ``sqrt(N)``): the larger of ``fire.tol`` and
    :func:`vertexmix.landscape.minimize.force_floor`."""
    from ..engine.build import random_tissue
    from ..landscape.minimize import force_floor

    return max(fire.tol, force_floor(random_tissue(n_cells, seed=0, lloyd_steps=0), model))


def compute(ctx: Context) -> list[Check]:
    from dataclasses import replace

    from ..engine.model import VertexModel
    from ..landscape import sorted_mixed as landscape
    from ..landscape.anneal import TABLE_ANNEAL
    from ..plot.landscape import plot_ratios

    p = ctx.params
    fire = landscape.LANDSCAPE_FIRE.replace(max_steps=int(p["max_fire_steps"]))
    anneal = replace(TABLE_ANNEAL, time=float(p["anneal_time"]))
    workers = ctx.n_workers
    rows: dict[str, list] = {"delta": [], "alpha": []}
    for n in p["n_cells"]:
        k = p["realizations"][str(n)]
        rows["delta"] += landscape.ratio_vs_delta(p["delta"], s_av=p["s_av"], ka=p["ka_delta"],
                                                  n_cells=n, n_realizations=k, fire=fire,
                                                  workers=workers, store=ctx.tasks,
                                                  scheduler=ctx.scheduler, anneal=anneal)
        rows["alpha"] += landscape.ratio_vs_alpha(p["alpha"], s0=p["s_av"], ka=p["ka_alpha"],
                                                  n_cells=n, n_realizations=k, fire=fire,
                                                  workers=workers, store=ctx.tasks,
                                                  scheduler=ctx.scheduler, anneal=anneal)
    models = {"delta": lambda r: VertexModel.bidisperse(p["s_av"], r["delta"], ka=p["ka_delta"]),
              "alpha": lambda r: VertexModel.bidisperse(p["s_av"], 0.0, r["alpha"],
                                                        ka=p["ka_alpha"])}
    out = []
    for key, label in (("delta", "Delta"), ("alpha", "alpha")):
        for r in rows[key]:
            r["tol_applied"] = tol_applied(fire, models[key](r), r["n_cells"])
        ctx.table(f"ratio_vs_{key}", rows[key])
        path = ctx.out / f"ratio_vs_{key}.png"
        plot_ratios(rows[key], path, key=key, no_ratio_below=ROUNDING)
        ctx.files.append(path.name)
        out += _checks(rows[key], key, label)
    return out


def _checks(rows: list[dict], key: str, label: str) -> list[Check]:
    n_max = max(r["n_cells"] for r in rows)
    sel = sorted((r for r in rows if r["n_cells"] == n_max), key=lambda r: r[key])
    last = sel[-1]
    # the errors are over the tilings whose two minima both converged (n_used), so their
    # degrees of freedom are n_used - 1; a trend takes the fewest of its points
    scale = Scale(n_max, last["n_used"], unit="tilings")
    conv = sum(r["converged"] for r in rows), sum(r["minimizations"] for r in rows)
    same = [f"{r[key]:g}" for r in sel if identical(r) and not rounding(r)]
    trend = [r for r in sel if not rounding(r) and not identical(r)]
    trend_scale = Scale(n_max, min((r["n_used"] for r in trend), default=last["n_used"]),
                        unit="tilings")
    listing = ", ".join(f"{r[key]:g}: {fmt(r['ratio_of_means'], r['ratio_of_means_se'])}"
                        for r in trend)
    left = [f"{r[key]:g}" + ("" if both_rounding(r) else
                             f" (<E_s> = {fmt(r['e_sorted_mean'], r['diff_se'])})")
            for r in sel if rounding(r)]
    dropped = (f"; {len(left)} of {len(sel)} points left out, <E_m> below {ROUNDING:g} per "
               f"cell (no ratio; both at rounding level unless <E_s> is given): {label} = "
               f"{', '.join(left)}" if left else "")
    if same:
        dropped += (f"; left out as identical types (E_s = E_m in every tiling, the same "
                    f"state exactly): {label} = {', '.join(same)}")
    tols = sorted({fmt(r["tol_applied"]) for r in rows if "tol_applied" in r})
    stalls = sum(int(r.get("n_stalled", 0)) for r in rows)
    failed = sum(int(r.get("n_failed", 0)) for r in rows)
    common = (f"{conv[0]} of {conv[1]} minimizations converged (max |F| < tol_applied "
              f"{', '.join(tols) or '?'}, or the energy stall criterion: {stalls} of them), "
              f"{failed} failed numerically (two vertices met or a cell inverted) and are "
              f"left out; sorted DP after annealing {fmt(last['dp_sorted_mean'])}")
    return [
        every(f"E_s > E_m at the largest {label} (N = {n_max})", [
            significance("<E_s>/<E_m> - 1", last["ratio_of_means"] - 1.0,
                         last["ratio_of_means_se"],
                         f"<E_s>/<E_m> = {fmt(last['ratio_of_means'], last['ratio_of_means_se'])}"
                         f" at {label} = {last[key]:g} over {last['n_used']} tilings",
                         scale=scale),
            significance("<E_s - E_m>", last["diff_mean"], last["diff_se"],
                         f"paired difference {fmt(last['diff_mean'], last['diff_se'])}; "
                         f"mean of per-tiling ratios {fmt(last['ratio_mean'], last['ratio_se'])}"
                         f"; {common}{_with_unconverged(last)}", scale=scale)]),
        trend_check(f"E_s / E_m grows with {label} (N = {n_max})", [r[key] for r in trend],
                    [r["ratio_of_means"] for r in trend],
                    [r["ratio_of_means_se"] for r in trend], +1,
                    f"<E_s>/<E_m> per {label}: {listing}{dropped}", scale=trend_scale)
        if len(trend) >= 2 else
        Check(f"E_s / E_m grows with {label} (N = {n_max})", None,
              f"fewer than 2 points above rounding level{dropped}"),
    ]


def rounding(row: dict) -> bool:
    """``<E_m>`` of ``row`` below :data:`ROUNDING` per cell: the ratio is undefined."""
    return bool(abs(row["e_mixed_mean"]) < ROUNDING * row["n_cells"])


def identical(row: dict) -> bool:
    """``row`` has E_s = E_m in every tiling (identical types anneal and minimize to the same
    state exactly): its ratio is 1 by construction, with no error, and is no measurement."""
    return bool(row["diff_mean"] == 0.0 and row["diff_se"] == 0.0)


def both_rounding(row: dict) -> bool:
    """Both mean minimum energies of ``row`` below :data:`ROUNDING` per cell."""
    return rounding(row) and bool(abs(row["e_sorted_mean"]) < ROUNDING * row["n_cells"])


def _with_unconverged(row: dict) -> str:
    """The ratio and difference over every tiling, the unconverged minima included."""
    if "n_all" not in row or row["n_all"] == row["n_used"]:
        return ""
    return (f"; with the unconverged minima ({row['n_all']} tilings): <E_s>/<E_m> = "
            f"{fmt(row['ratio_of_means_all'], row['ratio_of_means_se_all'])}, difference "
            f"{fmt(row['diff_mean_all'], row['diff_se_all'])}")


STUDY = Study("sorted-vs-mixed", "Fig. 4, Table S3",
              "sorted minima have higher energy than mixed ones: E_s/E_m > 1, growing with "
              "Delta and alpha", {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
