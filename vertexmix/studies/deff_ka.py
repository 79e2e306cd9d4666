"""Fig. S1a: effective diffusivity of monodisperse tissues against s0 for Ka = 1 .. 100.

``D_eff = D_s / (mu T)`` from the MSD (eq. 5-7) of one-type tissues (``Delta = 0``,
``A0 = 1``, Kp = 1, T = 0.01). The paper: Ka barely changes D_eff, and the onset of a
finite D_eff (the D_eff = 0.01 crossing) stays near s0 = 3.81 for every Ka. Time steps:
dt = 0.01 at Ka = 1 (Table S2), 0.001 at Ka = 100 (Table S1); the paper gives none for
Ka = 10, 0.002 is used (explicit Euler is stable below about 2 / (Ka * stiffness)).
"""

from __future__ import annotations

import numpy as np

from .base import (
    Check,
    Context,
    Study,
    check,
    colors,
    crossing,
    fmt,
    plt_figure,
    sim_core_hours,
    time_base,
)

S_STAR = 3.813
D_CUT = 0.01
PAPER = {"n_cells": 400, "replicas": 50, "time_tau": 201_000.0, "temperature": 0.01,
         "frames": 2000, "ka": [1.0, 10.0, 100.0], "dt": {"1": 0.01, "10": 0.002, "100": 0.001},
         "s0": [3.70, 3.74, 3.78, 3.80, 3.82, 3.84, 3.86, 3.90, 3.94]}
QUICK = {**PAPER, "n_cells": 64, "replicas": 1, "time_tau": 4000.0, "frames": 400}
TINY = {**PAPER, "n_cells": 16, "replicas": 1, "time_tau": 100.0, "frames": 40,
        "ka": [1.0, 100.0], "s0": [3.70, 3.95]}


def _dt(p: dict, ka: float) -> float:
    return float(p["dt"][f"{ka:g}"])


def cost(p: dict) -> float:
    return sum(sim_core_hours(len(p["s0"]) * p["replicas"], p["n_cells"],
                              int(p["time_tau"] / _dt(p, ka))) for ka in p["ka"])


def compute(ctx: Context) -> list[Check]:
    p = ctx.params
    points = []
    for ka in p["ka"]:
        b = time_base(p["n_cells"], _dt(p, ka), p["temperature"], p["time_tau"], p["frames"])
        for s in p["s0"]:
            points.append({"model.s0": float(s), "model.ka": float(ka),
                           "dynamics.dt": _dt(p, ka), "run.steps": b["run"]["steps"],
                           "run.write_every": b["run"]["write_every"],
                           "run.checkpoint_every": b["run"]["checkpoint_every"]})
    base = time_base(p["n_cells"], 0.01, p["temperature"], p["time_tau"], p["frames"])
    data = ctx.sweep("deff-ka", base, points, p["replicas"])
    rows = []
    for pt in points:
        m, se, n = data.mean_sem(pt, "d_eff")
        rows.append({"ka": pt["model.ka"], "s0": pt["model.s0"], "dt": pt["dynamics.dt"],
                     "d_eff": m, "d_eff_sem": se, "n_runs": n})
    ctx.table("deff_vs_s0", rows)
    curves = {ka: ([r["s0"] for r in rows if r["ka"] == ka], [r["d_eff"] for r in rows
                                                               if r["ka"] == ka])
              for ka in p["ka"]}
    with np.errstate(divide="ignore", invalid="ignore"):
        onsets = {ka: crossing(s, np.log10(d), np.log10(D_CUT)) for ka, (s, d) in curves.items()}
    fig, axes = plt_figure(width=5.0, height=3.8)
    ax = axes[0, 0]
    for c, (ka, (s, d)) in zip(colors(len(curves), "viridis"), curves.items(), strict=True):
        se = [r["d_eff_sem"] for r in rows if r["ka"] == ka]
        ax.errorbar(s, d, yerr=np.nan_to_num(se), marker="o", ms=4, capsize=2, color=c,
                    label=f"Ka = {ka:g} (D_eff = 0.01 at s0 = {fmt(onsets[ka], digits=4)})")
    ax.axhline(D_CUT, color="k", lw=1, label="cutoff 0.01")
    ax.axvline(S_STAR, color="0.4", ls="--", lw=1, label="s0* = 3.813")
    ax.set_yscale("log")
    ax.set_xlabel("preferred shape index s0 (monodisperse)")
    ax.set_ylabel("D_eff = D_s / (mu T)")
    ax.set_title(f"N = {p['n_cells']}, t = {p['time_tau'] / 1000:g} tau_s^0, "
                 f"{p['replicas']} run(s) per point", fontsize=8)
    ax.legend(fontsize=6)
    fig.tight_layout()
    ctx.figure(fig, "deff_vs_s0")
    return _checks(curves, onsets)


def _checks(curves, onsets) -> list[Check]:
    found = [v for v in onsets.values() if np.isfinite(v)]
    near = [abs(v - S_STAR) <= 0.03 for v in found]
    out = [check("the onset of fluidity (D_eff = 0.01) lies near s0 = 3.81 for every Ka",
                 all(near) if len(found) == len(onsets) else None,
                 "crossings: " + ", ".join(f"Ka = {k:g}: s0 = {fmt(v, digits=4)}"
                                           for k, v in onsets.items())
                 + " (tolerance 0.03; nan: no crossing inside the s0 range)")]
    kas = sorted(curves)
    lo, hi = np.asarray(curves[kas[0]][1], float), np.asarray(curves[kas[-1]][1], float)
    fluid = np.asarray(curves[kas[0]][0]) > 3.84
    ok = fluid & np.isfinite(lo) & np.isfinite(hi) & (lo > 0) & (hi > 0)
    ratio = float(np.max(np.abs(np.log10(hi[ok] / lo[ok])))) if ok.any() else float("nan")
    out.append(check(f"Ka barely affects D_eff: fluid tissues (s0 > 3.84) at Ka = {kas[-1]:g} "
                     f"and Ka = {kas[0]:g} within a factor 2",
                     ratio <= np.log10(2.0) if np.isfinite(ratio) else None,
                     f"largest |log10 D_eff(Ka={kas[-1]:g}) / D_eff(Ka={kas[0]:g})| = "
                     f"{fmt(ratio)} (factor {fmt(10 ** ratio) if np.isfinite(ratio) else 'nan'})"))
    return out


STUDY = Study("deff-ka", "Fig. S1a",
              "Ka from 1 to 100 barely affects D_eff; the onset of fluidity stays near "
              "s0 = 3.81", {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
