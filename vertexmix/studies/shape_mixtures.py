"""Fig. 2: shape-bidisperse mixtures (DP(t), cluster radius R(t), g_22(r), xi/xi_HLT) and
the heterotypic-line-tension (HLT) comparison, Table S1.

50:50 mixtures with ``s0_{1,2} = 3.85 -+ Delta/2``, ``A0 = 1``, Ka = 100, T = 0.01, from
random types. Observables (docs/analysis.md): the demixing parameter
``DP = < 2 (N_s/N_t - 1/2) >`` (eq. 3) and its plateau ``DP_f`` (mean over the last quarter
of the run); the mean radius of gyration ``R`` of the clusters of the higher-s0 type (type
2, code type 1); ``g_22(r)`` (eq. 4) over the last quarter of the frames and the decay
length ``xi`` of its envelope ``|g - 1| ~ exp(-r/xi)``, compared with that of the HLT
mixture (``s0 = 3.97``, ``gamma = 0.1``, eq. 2). Lengths in ``sqrt(<A0>)``.

The paper: DP_f is small but non-zero and rises with Delta ("micro-demixing"); the HLT
mixture reaches DP close to 1 and one large cluster (R about 7.2); clusters of the mixtures
stay below R = 2.5 and grow with Delta; xi / xi_HLT is small.

:func:`mixture_study` is shared with the area-bidisperse study (Fig. 3).
"""

from __future__ import annotations

import numpy as np

from .base import (
    TAU_S0,
    TIME_LABEL,
    Check,
    Context,
    Study,
    SweepData,
    check,
    colors,
    fmt,
    mean_sem,
    pair_correlation_of,
    plt_figure,
    sim_core_hours,
    time_base,
    trend,
    trend_check,
)

PAPER = {"n_cells": 400, "replicas": 50, "time_tau": 201_000.0, "dt": 0.001, "ka": 100.0,
         "temperature": 0.01, "frames": 2000, "s_av": 3.85,
         "delta": [0.01, 0.1, 0.2, 0.3, 0.4], "hlt_s0": 3.97, "hlt_gamma": 0.1}
QUICK = {**PAPER, "n_cells": 100, "replicas": 2, "time_tau": 5000.0, "frames": 200}
TINY = {**PAPER, "n_cells": 36, "replicas": 1, "time_tau": 100.0, "frames": 20,
        "delta": [0.1, 0.4]}


def cost(p: dict) -> float:
    runs = (len(p["delta"]) + 1) * p["replicas"]
    return sim_core_hours(runs, p["n_cells"], int(p["time_tau"] / p["dt"]))


def shape_points(p: dict) -> tuple[list[dict], dict]:
    """The mixture points (one per Delta) and the HLT point of the shape sweep."""
    pts = [{"model.s0": float(p["s_av"]), "model.delta": float(d), "model.gamma": 0.0}
           for d in p["delta"]]
    return pts, {"model.s0": float(p["hlt_s0"]), "model.delta": 0.0,
                 "model.gamma": float(p["hlt_gamma"])}


def shape_sweep(ctx: Context) -> tuple[SweepData, list[dict], dict]:
    """Run the shape sweep (shared by shape-mixtures and components)."""
    p = ctx.params
    pts, hlt = shape_points(p)
    base = time_base(p["n_cells"], p["dt"], p["temperature"], p["time_tau"], p["frames"],
                     ka=p["ka"])
    return ctx.sweep("shape-mixtures", base, pts + [hlt], p["replicas"]), pts, hlt


def mixture_study(ctx: Context, data: SweepData, pts: list[dict], hlt: dict, *, key: str,
                  symbol: str, btype: int, bname: str, r_max_claim: float,
                  xi_max_claim: float, r_trend: int) -> list[Check]:
    """Tables, figure and checks of a bidisperse-mixture sweep (Fig. 2 and 3).

    ``key`` is the varied parameter (``model.delta``), ``symbol`` its name on axes,
    ``btype`` the analysed type (clusters, ``g_bb``), ``r_trend`` the paper's sign of
    dR/d(disparity) (+1 Fig. 2, -1 Fig. 3).
    """
    rows, curves = [], []
    gr_hlt = pair_correlation_of(data.trajectories(hlt))
    xi_hlt = _xi(gr_hlt, btype)
    for label, pt in [(f"{symbol} = {pt[key]:g}", pt) for pt in pts] + [("HLT", hlt)]:
        dpf = data.mean_sem(pt, "dp_final")
        r = _radius(data, pt, btype)
        gr = gr_hlt if pt is hlt else pair_correlation_of(data.trajectories(pt))
        xi = _xi(gr, btype)
        rows.append({"point": label, symbol: pt[key] if pt is not hlt else "",
                     "gamma": pt["model.gamma"], "s0": pt["model.s0"], "dp_final": dpf[0],
                     "dp_final_sem": dpf[1], "n_runs": dpf[2], "cluster_radius": r[0],
                     "cluster_radius_sem": r[1], "xi": xi, "xi_over_xi_hlt": xi / xi_hlt})
        curves.append((label, data.curve(pt), gr))
    ctx.table("summary", rows)
    _curve_table(ctx, curves, btype)
    _plot(ctx, rows[:-1], rows[-1], curves, symbol, btype, bname)
    return _checks(rows[:-1], rows[-1], symbol, r_max_claim, xi_max_claim, r_trend)


def _radius(data: SweepData, pt: dict, btype: int) -> tuple[float, float, int]:
    """Plateau (last quarter) of R(t) of type ``btype`` per run, mean +- SE over runs."""
    vals = []
    for path in data.trajectories(pt):
        f = path.parent / "curves.npz"
        if f.exists():
            r = np.load(f)["cluster_radius"][:, btype]
            tail = r[r.size - max(1, r.size // 4):]
            vals.append(np.nanmean(tail) if np.isfinite(tail).any() else np.nan)
    return mean_sem(vals)


def _xi(gr, btype: int) -> float:
    from ..analysis.structure import decay_length

    if gr is None:
        return float("nan")
    return float(decay_length(gr.r, gr.g[(btype, btype)], sigma=gr.g_err[(btype, btype)]))


def _curve_table(ctx: Context, curves, btype: int) -> None:
    rows = []
    for label, c, _ in curves:
        if c is None:
            continue
        for i in range(c["time"].size):
            rows.append({"point": label, "t_over_tau_s0": c["time"][i] / TAU_S0,
                         "dp": c["dp.mean"][i], "dp_sem": c["dp.sem"][i],
                         "cluster_radius": c[f"cluster_radius_type{btype}.mean"][i]})
    ctx.table("curves", rows)
    grows = []
    for label, _, gr in curves:
        if gr is not None:
            grows += [{"point": label, "r": r, "g": g}
                      for r, g in zip(gr.r, gr.g[(btype, btype)], strict=True)]
    ctx.table("pair_correlation", grows)


def _plot(ctx, rows, hrow, curves, symbol, btype, bname) -> None:
    p = ctx.params
    fig, axes = plt_figure(2, 2, width=4.4, height=3.4)
    cols = colors(len(curves) - 1) + ["k"]
    (a, b), (c, d) = axes
    for (label, cv, gr), col in zip(curves, cols, strict=True):
        ls = "--" if label == "HLT" else "-"
        name = f"HLT gamma = {hrow['gamma']:g}, s0 = {hrow['s0']:g}" if label == "HLT" else label
        if cv is not None:
            t = cv["time"] / TAU_S0
            a.plot(t, cv["dp.mean"], ls, color=col, lw=1.2, label=name)
            c.plot(t, cv[f"cluster_radius_type{btype}.mean"], ls, color=col, lw=1.2)
        if gr is not None:
            d.plot(gr.r, gr.g[(btype, btype)], ls, color=col, lw=1.0)
    a.set_xscale("log")
    a.set_xlabel(TIME_LABEL)
    a.set_ylabel("demixing parameter DP")
    a.legend(fontsize=6)
    x = [r[symbol] for r in rows]
    b.errorbar(x, [r["dp_final"] for r in rows], yerr=np.nan_to_num([r["dp_final_sem"]
                                                                      for r in rows]),
               marker="o", color="k", capsize=3, label="mixtures")
    b.axhline(hrow["dp_final"], color="k", ls="--", label=f"HLT: {fmt(hrow['dp_final'])}")
    b.set_xlabel(symbol)
    b.set_ylabel("DP_f (plateau, last quarter)")
    b.legend(fontsize=7)
    c.set_xlabel(TIME_LABEL)
    c.set_ylabel(f"cluster radius R of {bname} cells")
    d.set_xlabel("r / sqrt(<A0>)")
    d.set_ylabel(f"g(r) of {bname} cells")
    d.axhline(1.0, color="0.6", lw=0.6)
    ins = d.inset_axes([0.55, 0.55, 0.4, 0.38])
    ins.plot(x, [r["xi_over_xi_hlt"] for r in rows], "o-", color="maroon", ms=3)
    ins.set_xlabel(symbol, fontsize=6)
    ins.set_ylabel("xi / xi_HLT", fontsize=6)
    ins.tick_params(labelsize=6)
    fig.suptitle(f"{ctx.study.name}: N = {p['n_cells']}, {p['replicas']} run(s) per point, "
                 f"t = {p['time_tau'] / TAU_S0:g} tau_s^0; xi_HLT = {fmt(hrow['xi'])}",
                 fontsize=9)
    fig.tight_layout()
    ctx.figure(fig, "demixing")


def _checks(rows, hrow, symbol, r_max, xi_max, r_trend) -> list[Check]:
    x = [r[symbol] for r in rows]
    dpf = [r["dp_final"] for r in rows]
    radii = [r["cluster_radius"] for r in rows]
    xis = [r["xi_over_xi_hlt"] for r in rows]
    listing = ", ".join(f"{v:g}: {fmt(r['dp_final'], r['dp_final_sem'])}"
                        for v, r in zip(x, rows, strict=True))
    out = [
        trend_check(f"DP_f rises with {symbol}", x, dpf, [r["dp_final_sem"] for r in rows], +1,
                    f"DP_f per {symbol}: {listing}"),
        check("the HLT mixture reaches DP close to 1 (> 0.7), above every mixture",
              (hrow["dp_final"] > 0.7 and hrow["dp_final"] > np.nanmax(dpf))
              if np.isfinite(hrow["dp_final"]) else None,
              f"DP_f(HLT) = {fmt(hrow['dp_final'], hrow['dp_final_sem'])}"),
        check(f"mixtures stay micro-demixed: R < {r_max:g} for every {symbol}, below R_HLT",
              (np.nanmax(radii) < r_max and (not np.isfinite(hrow["cluster_radius"])
                                             or np.nanmax(radii) < hrow["cluster_radius"]))
              if np.isfinite(radii).any() else None,
              "R: " + ", ".join(f"{v:g}: {fmt(r)}" for v, r in zip(x, radii, strict=True))
              + f"; R_HLT = {fmt(hrow['cluster_radius'])} (nan: the HLT cluster wraps the "
                "box, i.e. a stripe or percolating domain)"),
        check(f"the steady cluster radius {'grows' if r_trend > 0 else 'shrinks'} with "
              f"{symbol}", (trend(x, radii) * r_trend > 0)
              if np.isfinite(trend(x, radii)) else None, f"slope dR/d{symbol} = "
              f"{fmt(trend(x, radii))}"),
        check(f"xi / xi_HLT is small (< {xi_max:g}) for every {symbol}",
              np.nanmax(xis) < xi_max if np.isfinite(xis).any() else None,
              "xi/xi_HLT: " + ", ".join(f"{v:g}: {fmt(r)}" for v, r in zip(x, xis, strict=True))
              + f"; xi_HLT = {fmt(hrow['xi'])} (nan: no decaying envelope)"),
    ]
    return out


def compute(ctx: Context) -> list[Check]:
    data, pts, hlt = shape_sweep(ctx)
    _snapshot(ctx, data, pts[-1])
    return mixture_study(ctx, data, pts, hlt, key="model.delta", symbol="Delta", btype=1,
                         bname="high-s0", r_max_claim=2.7, xi_max_claim=0.5, r_trend=+1)


def _snapshot(ctx: Context, data: SweepData, pt: dict) -> None:
    """The last frame of the first run at ``pt`` (Fig. 2a / 3a)."""
    from ..io import Trajectory
    from ..plot import plot_tissue

    paths = data.trajectories(pt)
    if not paths:
        return
    with Trajectory(paths[0]) as traj:
        tissue, t = traj.tissue(-1), traj.times[-1]
    fig, axes = plt_figure(width=4.0, height=4.0)
    plot_tissue(tissue, axes[0, 0])
    axes[0, 0].set_title(", ".join(f"{k.split('.')[1]} = {v:g}" for k, v in pt.items())
                         + f", t = {t / TAU_S0:g} tau_s^0", fontsize=8)
    fig.tight_layout()
    ctx.figure(fig, "snapshot")


STUDY = Study("shape-mixtures", "Fig. 2, Table S1",
              "shape-bidisperse mixtures micro-demix: DP_f small, rising with Delta, "
              "clusters R < 2.5; the HLT mixture sorts (DP near 1, one large cluster)",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
