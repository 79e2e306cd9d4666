"""Fig. 3: area-bidisperse mixtures (DP(t), R(t), g_ss(r), xi/xi_HLT), Table S2.

50:50 mixtures with ``alpha = A0_2 / A0_1`` (mean ``A0 = 1``), ``s0 = 3.85`` for both
types, Ka = 1, dt = 0.01, T = 0.01, compared with the HLT mixture (``s0 = 3.97``,
``A0 = 1``, ``gamma = 0.1``). Clusters and ``g_ss`` are those of the small cells (code
type 0). Observables as in :mod:`vertexmix.studies.shape_mixtures`.

The paper: DP is smaller than in shape mixtures; clusters stay below two cell diameters
and shrink as alpha grows; ``xi < 0.2 xi_HLT``.
"""

from __future__ import annotations

import numpy as np

from .base import Check, Context, Study, check, fmt, sim_core_hours, time_base
from .shape_mixtures import _snapshot, mixture_study

PAPER = {"n_cells": 400, "replicas": 50, "time_tau": 201_000.0, "dt": 0.01, "ka": 1.0,
         "temperature": 0.01, "frames": 2000, "s0": 3.85, "alpha": [1.0, 1.5, 2.0, 2.5],
         "hlt_s0": 3.97, "hlt_gamma": 0.1}
QUICK = {**PAPER, "n_cells": 100, "replicas": 4, "time_tau": 30_000.0, "frames": 300}
TINY = {**PAPER, "n_cells": 36, "replicas": 1, "time_tau": 200.0, "frames": 20,
        "alpha": [1.0, 2.5]}
DP_SMALL = 0.1


def cost(p: dict) -> float:
    runs = (len(p["alpha"]) + 1) * p["replicas"]
    return sim_core_hours(runs, p["n_cells"], int(p["time_tau"] / p["dt"]))


def compute(ctx: Context) -> list[Check]:
    p = ctx.params
    pts = [{"model.s0": float(p["s0"]), "model.a0_ratio": float(a), "model.gamma": 0.0}
           for a in p["alpha"]]
    hlt = {"model.s0": float(p["hlt_s0"]), "model.a0_ratio": 1.0,
           "model.gamma": float(p["hlt_gamma"])}
    base = time_base(p["n_cells"], p["dt"], p["temperature"], p["time_tau"], p["frames"],
                     ka=p["ka"])
    data = ctx.sweep("area-mixtures", base, pts + [hlt], p["replicas"])
    _snapshot(ctx, data, pts[-1])
    checks = mixture_study(ctx, data, pts, hlt, key="model.a0_ratio", symbol="alpha",
                           btype=0, bname="small", r_max_claim=2.0, xi_max_claim=0.2,
                           r_trend=-1)
    dpf = [data.mean_sem(pt, "dp_final")[0] for pt in pts]
    checks.append(check(f"area mixtures hardly demix: DP_f < {DP_SMALL:g} at every alpha",
                        np.nanmax(dpf) < DP_SMALL if np.isfinite(dpf).any() else None,
                        "DP_f: " + ", ".join(f"{a:g}: {fmt(v)}" for a, v in
                                             zip(p["alpha"], dpf, strict=True))))
    return checks


STUDY = Study("area-mixtures", "Fig. 3, Table S2",
              "area-bidisperse mixtures barely demix: small DP, clusters below two cell "
              "diameters shrinking with alpha, xi < 0.2 xi_HLT",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
