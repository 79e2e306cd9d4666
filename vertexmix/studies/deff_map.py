"""Fig. 1b: heat map of the effective diffusivity over (s_av, Delta), Table S1.

For shape-bidisperse 50:50 mixtures (``s0_{1,2} = s_av -+ Delta/2``, ``A0 = 1``, Ka = 100,
Kp = 1, T = 0.01) the MSD of the cell centres (drift removed, eq. 5) gives
``D_s = MSD/(4 t)`` (eq. 6) and ``D_eff = D_s / (mu T)`` (eq. 7); a tissue is fluid-like
for ``D_eff > 0.01``. The paper's boundary lies near ``s0* = 3.81`` for Delta = 0 and
solid-fluid mixtures (``s0_1 < 3.81 < s0_2``) above it are fluid: the fluid species
fluidizes the tissue.
"""

from __future__ import annotations

import numpy as np

from .base import Check, Context, Study, check, crossing, fmt, plt_figure, sim_core_hours, trend
from .base import time_base as _base

S_STAR = 3.81
D_CUT = 0.01
PAPER = {"n_cells": 400, "replicas": 50, "time_tau": 201_000.0, "dt": 0.001, "ka": 100.0,
         "temperature": 0.01, "frames": 2000,
         "s_av": [3.79, 3.81, 3.83, 3.85, 3.87, 3.89, 3.91],
         "delta": [0.0, 0.1, 0.2, 0.3, 0.4]}
QUICK = {**PAPER, "n_cells": 64, "replicas": 1, "time_tau": 3000.0, "frames": 300}
TINY = {**PAPER, "n_cells": 16, "replicas": 1, "time_tau": 60.0, "frames": 30,
        "s_av": [3.70, 3.95], "delta": [0.0]}


def cost(p: dict) -> float:
    runs = len(p["s_av"]) * len(p["delta"]) * p["replicas"]
    return sim_core_hours(runs, p["n_cells"], int(p["time_tau"] / p["dt"]))


def kind(s_av: float, delta: float) -> str:
    """``fluid-fluid``, ``solid-fluid`` or ``solid-solid`` by the components' s0 vs 3.81."""
    lo, hi = s_av - delta / 2, s_av + delta / 2
    return "fluid-fluid" if lo > S_STAR else ("solid-fluid" if hi > S_STAR else "solid-solid")


def compute(ctx: Context) -> list[Check]:
    p = ctx.params
    base = _base(p["n_cells"], p["dt"], p["temperature"], p["time_tau"], p["frames"],
                 ka=p["ka"])
    points = [{"model.s0": float(s), "model.delta": float(d)}
              for s in p["s_av"] for d in p["delta"]]
    data = ctx.sweep("deff-map", base, points, p["replicas"])
    rows = []
    for pt in points:
        m, se, n = data.mean_sem(pt, "d_eff")
        s, d = pt["model.s0"], pt["model.delta"]
        rows.append({"s_av": s, "delta": d, "s0_1": s - d / 2, "s0_2": s + d / 2,
                     "kind": kind(s, d), "d_eff": m, "d_eff_sem": se, "n_runs": n,
                     "fluid": bool(m > D_CUT) if np.isfinite(m) else ""})
    ctx.table("deff_map", rows)
    deltas, savs = sorted(set(p["delta"])), sorted(set(p["s_av"]))
    grid = np.array([[next(r["d_eff"] for r in rows if r["s_av"] == s and r["delta"] == d)
                      for d in deltas] for s in savs])
    bounds = {d: crossing(savs, np.log10(np.maximum(grid[:, j], 1e-12)), np.log10(D_CUT))
              for j, d in enumerate(deltas)}
    _plot(ctx, grid, savs, deltas, rows, bounds)
    return _checks(rows, savs, deltas, grid, bounds)


def _plot(ctx, grid, savs, deltas, rows, bounds) -> None:
    fig, axes = plt_figure(width=5.2, height=4.2)
    ax = axes[0, 0]
    with np.errstate(divide="ignore"):
        logd = np.log10(np.where(grid > 0, grid, np.nan))
    im = ax.pcolormesh(deltas, savs, logd, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label="log10 D_eff")
    marker = {"fluid-fluid": "o", "solid-fluid": "s", "solid-solid": "*"}
    for r in rows:
        solid = np.isfinite(r["d_eff"]) and r["d_eff"] < D_CUT
        ax.plot(r["delta"], r["s_av"], marker[r["kind"]], ms=7, mec="k",
                mfc="k" if solid else "w")
    bd = [(d, b) for d, b in bounds.items() if np.isfinite(b)]
    if bd:
        ax.plot(*zip(*bd, strict=True), "k-", lw=2, label="D_eff = 0.01")
    ax.axhline(S_STAR, color="w", ls=":", lw=1, label="s0* = 3.81", zorder=1)
    for k, m in marker.items():
        ax.plot([], [], m, color="0.6", mec="k", label=k)
    ax.plot([], [], "o", mfc="k", mec="k", label="D_eff < 0.01 (filled)")
    ax.set_xlabel("shape disparity Delta = s0_2 - s0_1")
    ax.set_ylabel("mean shape index s_av")
    ax.set_title(f"D_eff, N = {ctx.params['n_cells']}, t = "
                 f"{ctx.params['time_tau'] / 1000:g} tau_s^0, {ctx.params['replicas']} run(s)"
                 " per point", fontsize=8)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(0, -0.15), ncol=3)
    fig.tight_layout()
    ctx.figure(fig, "deff_map")


def _checks(rows, savs, deltas, grid, bounds) -> list[Check]:
    with np.errstate(divide="ignore"):
        logd = np.log10(np.where(grid > 0, grid, np.nan))
    slopes = [trend(savs, logd[:, j]) for j in range(len(deltas))]
    decided = [s for s in slopes if np.isfinite(s)]
    out = [check("D_eff grows with s_av (more fluid at larger s_av), at every Delta",
                 all(s > 0 for s in decided) if decided else None,
                 "slope d log10(D_eff) / d s_av per Delta: "
                 + ", ".join(f"{d:g}: {fmt(s)}" for d, s in zip(deltas, slopes, strict=True))
                 + f"; D_eff from {fmt(np.nanmin(grid))} to {fmt(np.nanmax(grid))}")]
    b0 = bounds.get(0.0, float("nan"))
    out.append(check("the D_eff = 0.01 boundary of the monodisperse tissue (Delta = 0) lies "
                     "near s0 = 3.81", abs(b0 - S_STAR) <= 0.02 if np.isfinite(b0) else None,
                     f"boundary at s_av = {fmt(b0, digits=4)} (tolerance 0.02; NaN: no "
                     f"crossing inside s_av = {savs[0]}..{savs[-1]})"))
    sf = [r for r in rows if r["kind"] == "solid-fluid" and np.isfinite(r["d_eff"])]
    fluid_sf = [r for r in sf if r["d_eff"] > D_CUT]
    out.append(check("some solid-fluid mixtures (s0_1 < 3.81 < s0_2) are fluid-like: the fluid "
                     "species fluidizes the tissue", bool(fluid_sf) if sf else None,
                     f"{len(fluid_sf)} of {len(sf)} solid-fluid points have D_eff > 0.01"
                     + (f", e.g. s_av = {fluid_sf[0]['s_av']}, Delta = {fluid_sf[0]['delta']}: "
                        f"D_eff = {fmt(fluid_sf[0]['d_eff'])}" if fluid_sf else "")))
    b3 = bounds.get(0.3, float("nan"))
    if 0.3 in bounds:
        out.append(check("at Delta = 0.3 the boundary does not match the monodisperse 3.81",
                         abs(b3 - S_STAR) > 0.02 if np.isfinite(b3) else None,
                         f"boundary at s_av = {fmt(b3, digits=4)} for Delta = 0.3"))
    return out


STUDY = Study("deff-map", "Fig. 1b, Table S1",
              "a boundary D_eff = 0.01 separates fluid from solid mixtures; it lies near "
              "s0* = 3.81 for Delta = 0, and solid-fluid mixtures above it are fluid",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
