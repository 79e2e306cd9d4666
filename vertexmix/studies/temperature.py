"""Fig. S3: DP(t) at Delta = 0.2 for temperatures T = 0.005 .. 0.04, Table S1.

Shape mixture ``s_av = 3.85, Delta = 0.2``, Ka = 100, dt = 0.001, 280 runs per T in the
paper. The paper rescales time by ``tau_alpha ~ T^(-3/2)`` (Sussman 2018); the second
panel plots DP against ``t (T / 0.01)^(3/2) / tau_s^0``. The paper: micro-demixing fades
as T rises, DP -> 0 at the highest T (cells then cross the T1 barriers freely); the
lowest temperatures have not reached a steady state.
"""

from __future__ import annotations

import numpy as np

from .base import (
    TAU_S0,
    TIME_LABEL,
    Check,
    Context,
    Study,
    check,
    colors,
    fmt,
    plt_figure,
    sim_core_hours,
    time_base,
    trend_check,
)

PAPER = {"n_cells": 400, "replicas": 280, "time_tau": 201_000.0, "dt": 0.001, "ka": 100.0,
         "frames": 2000, "s_av": 3.85, "delta": 0.2,
         "temperature": [0.005, 0.01, 0.02, 0.03, 0.04]}
QUICK = {**PAPER, "n_cells": 100, "replicas": 2, "time_tau": 6000.0, "frames": 200,
         "temperature": [0.005, 0.01, 0.02, 0.04]}
TINY = {**PAPER, "n_cells": 36, "replicas": 1, "time_tau": 100.0, "frames": 20,
        "temperature": [0.005, 0.04]}
DP_ZERO = 0.03


def cost(p: dict) -> float:
    runs = len(p["temperature"]) * p["replicas"]
    return sim_core_hours(runs, p["n_cells"], int(p["time_tau"] / p["dt"]))


def compute(ctx: Context) -> list[Check]:
    p = ctx.params
    base = time_base(p["n_cells"], p["dt"], 0.01, p["time_tau"], p["frames"], ka=p["ka"],
                     s0=p["s_av"], delta=p["delta"])
    pts = [{"dynamics.temperature": float(t)} for t in p["temperature"]]
    data = ctx.sweep("temperature", base, pts, p["replicas"])
    rows, curve_rows = [], []
    fig, axes = plt_figure(2, 1, width=4.3, height=3.4)
    a, b = axes[0]
    for pt, col in zip(pts, colors(len(pts), "coolwarm"), strict=True):
        t_val = pt["dynamics.temperature"]
        m, se, n = data.mean_sem(pt, "dp_final")
        rows.append({"temperature": t_val, "dp_final": m, "dp_final_sem": se, "n_runs": n})
        cv = data.curve(pt)
        if cv is None:
            continue
        t = cv["time"] / TAU_S0
        scaled = t * (t_val / 0.01) ** 1.5
        a.plot(t, cv["dp.mean"], color=col, lw=1.2, label=f"T = {t_val:g}")
        b.plot(scaled, cv["dp.mean"], color=col, lw=1.2)
        curve_rows += [{"temperature": t_val, "t_over_tau_s0": ti, "t_scaled": si, "dp": d,
                        "dp_sem": s} for ti, si, d, s in zip(t, scaled, cv["dp.mean"],
                                                             cv["dp.sem"], strict=True)]
    ctx.table("dp_final_vs_temperature", rows)
    ctx.table("curves", curve_rows)
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_ylabel("demixing parameter DP")
        ax.axhline(0.0, color="0.6", lw=0.6)
    a.set_xlabel(TIME_LABEL)
    b.set_xlabel("t (T / 0.01)^(3/2) / tau_s^0   (tau_alpha ~ T^-3/2)")
    a.legend(fontsize=7)
    fig.suptitle(f"Delta = {p['delta']}, s_av = {p['s_av']}, N = {p['n_cells']}, "
                 f"{p['replicas']} run(s) per T", fontsize=9)
    fig.tight_layout()
    ctx.figure(fig, "dp_vs_temperature")
    temps = [r["temperature"] for r in rows]
    dpf = [r["dp_final"] for r in rows]
    listing = ", ".join(f"{r['temperature']:g}: {fmt(r['dp_final'], r['dp_final_sem'])}"
                        for r in rows)
    return [trend_check("DP falls as T rises", np.log(temps), dpf,
                        [r["dp_final_sem"] for r in rows], -1,
                        f"DP_f per T: {listing}; slope is dDP_f / d ln T"),
            check(f"at the highest T the mixture is fully mixed (|DP_f| < {DP_ZERO:g})",
                  abs(dpf[-1]) < DP_ZERO if np.isfinite(dpf[-1]) else None,
                  f"DP_f(T = {temps[-1]:g}) = {fmt(dpf[-1])}")]


STUDY = Study("temperature", "Fig. S3, Table S1",
              "raising T removes micro-demixing: DP falls with T and vanishes at T = 0.04",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
