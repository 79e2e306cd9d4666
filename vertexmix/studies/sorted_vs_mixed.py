"""Fig. 4: energy of sorted over mixed FIRE minima, E_s / E_m, Table S3.

Each realization is one random periodic tiling minimized (FIRE, T = 0) twice: with sorted
halves (type 1 in the left half) and with random 50:50 types
(:func:`vertexmix.landscape.sorted_vs_mixed`). Shape disparity Delta at ``s_av = 3.85``,
Ka = 100; area ratio alpha at ``s0 = 3.85``, Ka = 1. The paper: ``E_s / E_m > 1`` and
growing with Delta and alpha, most clearly at the larger N: no energetic drive to demix.
"""

from __future__ import annotations

import numpy as np

from .base import Check, Context, Study, check, fmt, trend

PAPER = {"n_cells": [100, 400, 900], "realizations": {"100": 250, "400": 250, "900": 250},
         "delta": [0.0, 0.03, 0.06, 0.09, 0.12], "alpha": [1.0, 1.5, 2.0, 2.5],
         "s_av": 3.85, "ka_delta": 100.0, "ka_alpha": 1.0, "max_fire_steps": 100_000}
QUICK = {**PAPER, "n_cells": [100, 400], "realizations": {"100": 16, "400": 3}}
TINY = {**PAPER, "n_cells": [36], "realizations": {"36": 2}, "delta": [0.0, 0.12],
        "alpha": [1.0, 2.5]}
SECONDS_PER_PAIR = {100: 0.12, 400: 4.0, 900: 15.0}
"""Measured seconds per realization (two FIRE minimizations) at Ka = 100; 900 estimated."""


def cost(p: dict) -> float:
    pts = len(p["delta"]) + len(p["alpha"])
    return sum(pts * p["realizations"][str(n)] * SECONDS_PER_PAIR.get(n, 15.0)
               for n in p["n_cells"]) / 3600.0


def compute(ctx: Context) -> list[Check]:
    from .. import landscape
    from ..minimize import FIRE

    p = ctx.params
    fire = landscape.LANDSCAPE_FIRE.replace(max_steps=int(p["max_fire_steps"]))
    assert isinstance(fire, FIRE)
    workers = max(1, ctx.workers or 1)
    rows = {"delta": [], "alpha": []}
    for n in p["n_cells"]:
        k = p["realizations"][str(n)]
        rows["delta"] += landscape.ratio_vs_delta(p["delta"], s_av=p["s_av"], ka=p["ka_delta"],
                                                  n_cells=n, n_realizations=k, fire=fire,
                                                  workers=workers)
        rows["alpha"] += landscape.ratio_vs_alpha(p["alpha"], s0=p["s_av"], ka=p["ka_alpha"],
                                                  n_cells=n, n_realizations=k, fire=fire,
                                                  workers=workers)
    out = []
    for key, label in (("delta", "Delta"), ("alpha", "alpha")):
        ctx.table(f"ratio_vs_{key}", rows[key])
        path = ctx.out / f"ratio_vs_{key}.png"
        landscape.plot_ratios(rows[key], path, key=key)
        ctx.files.append(path.name)
        out += _checks(rows[key], key, label)
    return out


def _checks(rows: list[dict], key: str, label: str) -> list[Check]:
    n_max = max(r["n_cells"] for r in rows)
    sel = sorted((r for r in rows if r["n_cells"] == n_max), key=lambda r: r[key])
    x = [r[key] for r in sel]
    y = [r["ratio_mean"] for r in sel]
    last = sel[-1]
    slope = trend(x, y)
    conv = sum(r["converged"] for r in rows), sum(r["minimizations"] for r in rows)
    listing = ", ".join(f"{r[key]:g}: {fmt(r['ratio_mean'], r['ratio_se'])}" for r in sel)
    return [
        check(f"E_s / E_m > 1 at the largest {label} (N = {n_max})",
              last["ratio_mean"] - 2 * last["ratio_se"] > 1.0,
              f"E_s/E_m = {fmt(last['ratio_mean'], last['ratio_se'])} at {label} = "
              f"{last[key]:g} over {last['realizations']} realizations (holds if 2 SE above "
              f"1); {conv[0]} of {conv[1]} minimizations converged"),
        check(f"E_s / E_m grows with {label} (N = {n_max})",
              slope > 0 if np.isfinite(slope) else None,
              f"per {label}: {listing}; slope {fmt(slope)}"),
    ]


STUDY = Study("sorted-vs-mixed", "Fig. 4, Table S3",
              "sorted minima have higher energy than mixed ones: E_s/E_m > 1, growing with "
              "Delta and alpha", {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
