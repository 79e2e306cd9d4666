"""Fig. S2: component-wise D_eff and the half-time t_1/2 of DP against Delta, Table S1.

From the runs of the shape sweep (:mod:`vertexmix.studies.shape_mixtures`, the same
folder ``OUT/sweeps/shape-mixtures-<scale>``): the effective diffusivity
``D_eff = D_s / (mu T)`` of all cells and of each type (MSD fitted over the same window),
and ``t_1/2``, the first time the ensemble-mean DP(t) reaches half its plateau ``DP_f``.
The paper: the fluid (higher-s0) component diffuses more and carries the solid one (the
mean stays fluid-like, D_eff > 0.01, up to high Delta); ``t_1/2`` grows exponentially with
Delta (log-log fit ``y = 3 x + 3``).
"""

from __future__ import annotations

import numpy as np

from ..analysis.transport import half_time, plateau
from .base import TAU_S0, Check, Context, Study, check, fmt, plt_figure, trend
from .shape_mixtures import PAPER, QUICK, TINY, cost, shape_sweep

D_CUT = 0.01


def compute(ctx: Context) -> list[Check]:
    data, pts, _ = shape_sweep(ctx)
    rows = []
    for pt in pts:
        d = {k: data.mean_sem(pt, k) for k in ("d_eff", "d_eff_by_type.0", "d_eff_by_type.1")}
        cv = data.curve(pt)
        th = float("nan")
        if cv is not None:
            th = half_time(cv["time"], cv["dp.mean"], plateau(cv["dp.mean"], 0.25)[0]) / TAU_S0
        rows.append({"delta": pt["model.delta"], "d_eff": d["d_eff"][0],
                     "d_eff_sem": d["d_eff"][1], "d_eff_type1_low_s0": d["d_eff_by_type.0"][0],
                     "d_eff_type1_sem": d["d_eff_by_type.0"][1],
                     "d_eff_type2_high_s0": d["d_eff_by_type.1"][0],
                     "d_eff_type2_sem": d["d_eff_by_type.1"][1], "t_half_over_tau_s0": th,
                     "n_runs": d["d_eff"][2]})
    ctx.table("components", rows)
    _plot(ctx, rows)
    return _checks(rows)


def _plot(ctx: Context, rows) -> None:
    x = [r["delta"] for r in rows]
    fig, axes = plt_figure(2, 1, width=4.3, height=3.4)
    a, b = axes[0]
    for key, m, lab in (("d_eff_type1_low_s0", "o-", "type 1 (lower s0)"),
                        ("d_eff_type2_high_s0", "^-", "type 2 (higher s0)"),
                        ("d_eff", "k--", "all cells")):
        a.plot(x, [r[key] for r in rows], m, label=lab, ms=5)
    a.axhline(D_CUT, color="0.5", lw=0.8, label="cutoff 0.01")
    a.set_yscale("log")
    a.set_xlabel("shape disparity Delta")
    a.set_ylabel("D_eff")
    a.legend(fontsize=7)
    b.plot(x, [r["t_half_over_tau_s0"] for r in rows], "o-", color="maroon")
    b.set_xlabel("shape disparity Delta")
    b.set_ylabel("t_1/2 / tau_s^0   (tau_s^0 = 1000 tau)")
    b.set_yscale("log")
    p = ctx.params
    fig.suptitle(f"components: s_av = {p['s_av']}, N = {p['n_cells']}, {p['replicas']} "
                 f"run(s) per Delta, t = {p['time_tau'] / TAU_S0:g} tau_s^0", fontsize=9)
    fig.tight_layout()
    ctx.figure(fig, "components")


def _checks(rows) -> list[Check]:
    x = np.array([r["delta"] for r in rows])
    lo = np.array([r["d_eff_type1_low_s0"] for r in rows])
    hi = np.array([r["d_eff_type2_high_s0"] for r in rows])
    big = x >= 0.1
    ok = big & np.isfinite(lo) & np.isfinite(hi)
    th = np.array([r["t_half_over_tau_s0"] for r in rows])
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = trend(x, np.log(th))
    mean = np.array([r["d_eff"] for r in rows])
    return [
        check("the fluid (higher-s0) component diffuses more than the solid one "
              "(Delta >= 0.1)", bool(np.all(hi[ok] > lo[ok])) if ok.any() else None,
              "D_eff type 2 / type 1: " + ", ".join(
                  f"{d:g}: {fmt(h)}/{fmt(v)}" for d, h, v in zip(x, hi, lo, strict=True))),
        check("the mixture stays fluid-like on average (D_eff > 0.01) up to high Delta",
              bool(np.all(mean[np.isfinite(mean)] > D_CUT)) if np.isfinite(mean).any()
              else None, "D_eff: " + ", ".join(f"{d:g}: {fmt(m)}"
                                               for d, m in zip(x, mean, strict=True))),
        check("t_1/2 grows with Delta", slope > 0 if np.isfinite(slope) else None,
              "t_1/2 / tau_s^0: " + ", ".join(f"{d:g}: {fmt(t)}" for d, t in
                                              zip(x, th, strict=True))
              + f"; slope d ln(t_1/2)/d Delta = {fmt(slope)} (nan: DP_f <= 0 or never "
                "reached half)"),
    ]


STUDY = Study("components", "Fig. S2, Table S1",
              "the fluid component carries the solid one (mean D_eff stays > 0.01); t_1/2 "
              "grows exponentially with Delta",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
