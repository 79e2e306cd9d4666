"""Fig. 2: shape-bidisperse mixtures (DP(t), cluster radius R(t), g_22(r), xi/xi_HLT) and
the heterotypic-line-tension (HLT) comparison, Table S1.

50:50 mixtures with ``s0_{1,2} = 3.85 -+ Delta/2``, ``A0 = 1``, Ka = 100, T = 0.01, from
random types, equilibrated for ``t_eq`` (Table S1: 1000 tau) before anything is averaged.
Observables (docs/analysis.md): the demixing parameter ``DP = < 2 (N_s/N_t - 1/2) >``
(eq. 3), its plateau ``DP_f`` (mean over the last quarter of the equilibrated run) and its
excess over the random mixture of the same N, ``DP_f - dp_random`` (``dp_random = -1/(N-1)``
at 50:50); the cluster radius ``R`` (equivalent disc, ``sqrt(2) R_g``, clusters of >= 2
cells) of the higher-s0 type (type 2, code type 1); ``g_22(r)`` (eq. 4) over the last
quarter of the equilibrated frames and the decay length ``xi`` of its envelope
``|g - 1| ~ exp(-r/xi)``, compared with that of the HLT mixture (``s0 = 3.97``,
``gamma = 0.1``, eq. 2). Lengths in ``sqrt(<A0>)``.

The paper: DP_f is small but non-zero and rises with Delta ("micro-demixing"); the HLT
mixture's DP "rises very quickly to a value close to unity" as a droplet forms, of radius
7.2 +- 0.2 where a 200-cell disc has ~8; clusters of the mixtures have "an average radius
of less than 2.5 +- 0.2" and grow with Delta; xi / xi_HLT is "quite small".

:func:`mixture_study` is shared with the area-bidisperse study (Fig. 3).
"""

from __future__ import annotations

import numpy as np

from ..analysis.statistics import mean_sem
from ..engine.units import TAU_S0
from ..plot.studies.demixing import demixing, snapshot
from ..sweep.results import SweepResults
from .base import Context, Study, sim_core_hours, time_base
from .verdicts import (
    Check,
    against_paper,
    below,
    combined_se,
    every,
    fmt,
    run_scale,
    significance,
    trend_check,
)

PAPER = {"n_cells": 400, "replicas": 50, "time_tau": 201_000.0,
         "t_eq": 1000.0, "dt": 0.001, "ka": 100.0,
         "temperature": 0.01, "frames": 2000, "s_av": 3.85,
         "delta": [0.01, 0.1, 0.2, 0.3, 0.4], "hlt_s0": 3.97, "hlt_gamma": 0.1}
QUICK = {**PAPER, "n_cells": 100, "replicas": 2, "time_tau": 5000.0, "frames": 200}
TINY = {**PAPER, "n_cells": 36, "replicas": 1, "time_tau": 100.0, "t_eq": 10.0, "frames": 20,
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


def shape_sweep(ctx: Context, params: dict | None = None) -> tuple[SweepResults, list[dict], dict]:
    """Run the shape sweep (shared by shape-mixtures, components and area-mixtures) with
    ``params`` (default the context's: the shape study's parameters at its scale)."""
    p = ctx.params if params is None else params
    pts, hlt = shape_points(p)
    base = time_base(p["n_cells"], p["dt"], p["temperature"], p["time_tau"], p["frames"],
                     p["t_eq"], ka=p["ka"])
    return ctx.sweep("shape-mixtures", base, pts + [hlt], p["replicas"]), pts, hlt


R_HLT_PAPER = (7.2, 0.2)
"""The paper's steady HLT cluster radius at N = 400 ("7.2 +- 0.2")."""
R_DISC_PAPER = float(np.sqrt(200 / np.pi))
"""The paper's droplet "radius ~8" for its system: 200 cells as a disc, sqrt(200/pi)."""
XI_HLT_PAPER = (4.5, 1.2)
"""The paper's HLT decay length xi_HLT = 4.5 +- 1.2 (N = 400)."""
DROPLET_WRAPS = 0.5
"""An HLT run formed a droplet when a cluster of its dispersed type wraps the box in fewer
than half of the plateau frames; otherwise its domain is a stripe or a spanning network and
it gives no droplet radius."""


def point_row(data: SweepResults, pt: dict, btype: int | None) -> dict:
    """The numbers of one point: plateau DP, its baseline and excess, the cluster radius of
    type ``btype`` (None: the dispersed type of each run) and how often it wraps, g(r)."""
    from ..analysis import structure

    dpf, dpe, base = (data.mean_sem(pt, k) for k in ("dp_final", "dp_excess", "dp_random"))
    droplets = None
    if btype is None:  # the HLT: radii from the runs whose dispersed domain is a droplet
        wraps = data.mean_sem(pt, "cluster_wraps")
        radii = data.values(pt, "cluster_radius")
        rgs = data.values(pt, "cluster_radius_gyration")
        drop = data.values(pt, "cluster_wraps") < DROPLET_WRAPS
        droplets = int(drop.sum())
        r, rg = mean_sem(radii[drop]), mean_sem(rgs[drop])
    else:
        r = data.plateau(pt, "cluster_radius", btype)
        rg = data.plateau(pt, "cluster_radius_gyration", btype)
        wraps = data.plateau(pt, "cluster_wraps", btype)
    runs = data.analyses(pt)
    gr = structure.average([a.gr for a in runs]) if runs else None
    return {"dp_final": dpf[0], "dp_final_sem": dpf[1], "dp_random": base[0],
            "dp_excess": dpe[0], "dp_excess_sem": dpe[1], "n_runs": dpf[2],
            "cluster_radius": r[0], "cluster_radius_sem": r[1],
            "cluster_radius_gyration": rg[0], "cluster_radius_gyration_sem": rg[1],
            "cluster_wraps": wraps[0], "droplet_runs": "" if droplets is None else droplets,
            "_gr": gr}


def mixture_study(ctx: Context, data: SweepResults, pts: list[dict], hlt: dict, *, key: str,
                  symbol: str, btype: int, bname: str, r_bound: tuple[float, float],
                  xi_bound: float, r_trend: int, dp_trend: int | None) -> list[Check]:
    """Tables, figure and checks of a bidisperse-mixture sweep (Fig. 2 and 3).

    ``key`` is the varied parameter (``model.delta``), ``symbol`` its name on axes,
    ``btype`` the analysed type (clusters, ``g_bb``), ``r_bound`` the paper's bound on the
    mixtures' R (value, quoted error), ``xi_bound`` that on ``xi / xi_HLT``, ``r_trend``
    the paper's sign of dR/d(disparity) (+1 Fig. 2, -1 Fig. 3) and ``dp_trend`` that of
    dDP_f/d(disparity) (None where the paper states none).
    """
    rows, curves = [], []
    labelled = [(f"{symbol} = {pt[key]:g}", pt) for pt in pts] + [("HLT", hlt)]
    for label, pt in labelled:
        row = point_row(data, pt, None if pt is hlt else btype)
        gr = row.pop("_gr")
        xi, xi_se = _xi(gr, btype if pt is not hlt else _hlt_type(data, hlt))
        rows.append({"point": label, symbol: pt[key] if pt is not hlt else "",
                     "gamma": pt["model.gamma"], "s0": pt["model.s0"], **row,
                     "xi": xi, "xi_sem": xi_se})
        curves.append((label, data.curve(pt), gr))
    hrow = rows[-1]
    # xi_HLT is the decay length of a droplet's g(r); a wrapping HLT domain (a stripe) gives
    # only the liquid structure within half the box, so then the paper's xi_HLT is used
    ref, ref_se = ((hrow["xi"], hrow["xi_sem"]) if has_droplet(hrow) else XI_HLT_PAPER)
    for r in rows:
        r["xi_over_xi_hlt"] = r["xi"] / ref
        r["xi_over_xi_hlt_sem"] = abs(r["xi_over_xi_hlt"]) * combined_se(
            r["xi_sem"] / r["xi"], ref_se / ref)
        r["xi_hlt_reference"] = "HLT runs" if has_droplet(hrow) else "paper (no droplet)"
    ctx.table("summary", rows)
    _curve_table(ctx, curves, btype)
    _plot(ctx, rows[:-1], hrow, curves, symbol, btype, bname)
    return _checks(rows[:-1], hrow, symbol, r_bound, xi_bound, r_trend, dp_trend,
                   run_scale(ctx.params), ctx.params["n_cells"])


def has_droplet(hrow: dict) -> bool:
    """Whether some HLT runs formed a droplet with a measured radius."""
    return bool(hrow["droplet_runs"]) and bool(np.isfinite(hrow["cluster_radius"]))


def _hlt_type(data: SweepResults, hlt: dict) -> int:
    """The dispersed type of the HLT runs (the first run's)."""
    s = data.summaries(hlt)
    return int(s[0]["cluster_radius_type"]) if s else 1


def _xi(gr, btype: int) -> tuple[float, float]:
    from ..analysis.structure import fit_envelope

    if gr is None:
        return float("nan"), float("nan")
    fit = fit_envelope(gr.r, gr.g[(btype, btype)], sigma=gr.g_err[(btype, btype)])
    return float(fit.xi), float(fit.xi_se)


def _curve_table(ctx: Context, curves, btype: int) -> None:
    rows = []
    for label, c, _ in curves:
        if c is None:
            continue
        for i in range(c["time"].size):
            rows.append({"point": label, "t_over_tau_s0": c["time"][i] / TAU_S0,
                         "dp": c["dp.mean"][i], "dp_sem": c["dp.sem"][i],
                         "dp_excess": c["dp_excess.mean"][i],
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
    title = (f"{ctx.study.name}: N = {p['n_cells']}, {p['replicas']} run(s) per point, "
             f"t = {p['time_tau'] / TAU_S0:g} tau_s^0 (t_eq = {p['t_eq'] / TAU_S0:g}); "
             f"xi_HLT = {fmt(hrow['xi'], hrow['xi_sem'])}"
             + ("" if has_droplet(hrow) else " (no droplet: xi / xi_HLT uses the paper's 4.5)"))
    hlt = (f"HLT gamma = {hrow['gamma']:g}, s0 = {hrow['s0']:g}",
           f"HLT: DP_f - dp_random = {fmt(hrow['dp_excess'], hrow['dp_excess_sem'])}")
    random = f"random mixture {fmt(rows[0]['dp_random'], digits=2)}"
    ctx.figure(demixing(rows, curves, symbol, btype, bname, t_eq=p["t_eq"], hlt=hlt,
                        random=random, title=title), "demixing")


def _checks(rows, hrow, symbol, r_bound, xi_bound, r_trend, dp_trend, scale,
            n_cells) -> list[Check]:
    x = [r[symbol] for r in rows]
    dpe = [r["dp_excess"] for r in rows]
    dpe_se = [r["dp_excess_sem"] for r in rows]
    listing = ", ".join(f"{v:g}: {fmt(r['dp_excess'], r['dp_excess_sem'])}"
                        for v, r in zip(x, rows, strict=True))
    out = []
    if dp_trend is not None:
        out.append(trend_check(
            f"DP_f (excess over the random mixture) {'rises' if dp_trend > 0 else 'falls'} "
            f"with {symbol}", x, dpe, dpe_se, dp_trend,
            f"DP_f - dp_random per {symbol}: {listing}", scale=scale))
        last = rows[-1]
        out.append(significance(
            f"micro-demixing: DP_f lies above the random mixture at {symbol} = {x[-1]:g}",
            last["dp_excess"], last["dp_excess_sem"],
            f"DP_f = {fmt(last['dp_final'], last['dp_final_sem'])}, dp_random = "
            f"{fmt(last['dp_random'], digits=4)}", scale=scale))
    top = int(np.nanargmax(dpe)) if np.isfinite(dpe).any() else 0
    out.append(significance(
        "the HLT mixture demixes more than every mixture",
        hrow["dp_excess"] - dpe[top], combined_se(hrow["dp_excess_sem"], dpe_se[top]),
        f"DP_f - dp_random: HLT {fmt(hrow['dp_excess'], hrow['dp_excess_sem'])}, largest "
        f"mixture ({symbol} = {x[top]:g}) {fmt(dpe[top], dpe_se[top])}", scale=scale))
    bound, bound_se = r_bound
    out.append(every(
        f"mixtures stay micro-demixed: R < {fmt(bound, bound_se)} at every {symbol}",
        [below(f"{symbol} = {v:g}", r["cluster_radius"], r["cluster_radius_sem"], bound,
               bound_se, "R", scale=scale) for v, r in zip(x, rows, strict=True)]))
    droplet = has_droplet(hrow)
    shape = (f"the HLT domain wraps the box in {100 * hrow['cluster_wraps']:.0f}% of the "
             f"plateau frames; {hrow['droplet_runs']} of {hrow['n_runs']} HLT runs formed a "
             f"droplet (wrapping in < {100 * DROPLET_WRAPS:.0f}% of the frames) and give R_HLT"
             if np.isfinite(hrow["cluster_wraps"]) else "no HLT clusters measured")
    if droplet:
        big = int(np.nanargmax([r["cluster_radius"] for r in rows]))
        out.append(significance(
            "the mixtures' clusters are smaller than the HLT droplet",
            hrow["cluster_radius"] - rows[big]["cluster_radius"],
            combined_se(hrow["cluster_radius_sem"], rows[big]["cluster_radius_sem"]),
            f"R_HLT = {fmt(hrow['cluster_radius'], hrow['cluster_radius_sem'])}, largest "
            f"mixture R ({symbol} = {x[big]:g}) = {fmt(rows[big]['cluster_radius'])}; "
            f"{shape}", scale=scale))
        disc = float(np.sqrt(0.5 * n_cells / np.pi))
        paper = R_HLT_PAPER[0] / R_DISC_PAPER
        out.append(against_paper(
            "the HLT droplet's radius relative to the disc of half the cells: paper "
            f"7.2 +- 0.2 of sqrt(200/pi) = {R_DISC_PAPER:.2f}",
            hrow["cluster_radius"] / disc, hrow["cluster_radius_sem"] / disc, paper,
            R_HLT_PAPER[1] / R_DISC_PAPER,
            f"R_HLT / sqrt((N/2)/pi) at N = {n_cells} (disc {disc:.2f}); {shape}",
            scale=scale))
    else:
        out.append(Check("the HLT droplet compared with the mixtures and the paper's 7.2 +- 0.2",
                         None, f"no droplet: {shape} (a stripe or a spanning network, common "
                               "at 50:50 in a square box); the paper's droplet numbers do not "
                               f"apply; R_HLT = {fmt(hrow['cluster_radius'])}"))
    radii = [r["cluster_radius"] for r in rows]
    out.append(trend_check(
        f"the steady cluster radius {'grows' if r_trend > 0 else 'shrinks'} with {symbol}",
        x, radii, [r["cluster_radius_sem"] for r in rows], r_trend,
        "R: " + ", ".join(f"{v:g}: {fmt(r['cluster_radius'], r['cluster_radius_sem'])}"
                          for v, r in zip(x, rows, strict=True)), scale=scale))
    reference = (f"xi_HLT = {fmt(hrow['xi'], hrow['xi_sem'])} of the HLT runs" if droplet else
                 f"no HLT droplet here: the paper's xi_HLT = {fmt(*XI_HLT_PAPER)}; this run's "
                 f"wrapping HLT gives {fmt(hrow['xi'], hrow['xi_sem'])}")
    xi_claim = f"xi / xi_HLT < {xi_bound:g} at every {symbol}"
    floor = xi_floor(rows, hrow, symbol, scale) if droplet else None
    if floor is not None and floor.holds is not True:
        # a reference no longer than the liquid structure of a nearly random mixture is
        # no droplet length: the ratio then compares two liquid structures
        out.append(Check(xi_claim, None, f"{reference}, not resolved above the liquid "
                                         f"structure of the least disparate mixture: "
                                         f"{floor.detail}; the HLT g(r) gives no droplet "
                                         f"length at N = {n_cells} (the paper's droplets have "
                                         f"200 cells, N = 400)"))
    else:
        out.append(every(
            xi_claim,
            [below(f"{symbol} = {v:g}", r["xi_over_xi_hlt"], r["xi_over_xi_hlt_sem"],
                   xi_bound, 0.0, "xi/xi_HLT", scale=scale)
             for v, r in zip(x, rows, strict=True)],
            reference))
    if droplet:
        out.append(against_paper(
            "xi_HLT relative to R_HLT: paper 4.5 +- 1.2 against 7.2 +- 0.2",
            hrow["xi"] / hrow["cluster_radius"],
            abs(hrow["xi"] / hrow["cluster_radius"]) * combined_se(
                hrow["xi_sem"] / hrow["xi"],
                hrow["cluster_radius_sem"] / hrow["cluster_radius"]),
            XI_HLT_PAPER[0] / R_HLT_PAPER[0],
            XI_HLT_PAPER[0] / R_HLT_PAPER[0] * combined_se(XI_HLT_PAPER[1] / XI_HLT_PAPER[0],
                                                          R_HLT_PAPER[1] / R_HLT_PAPER[0]),
            "xi_HLT / R_HLT", scale=scale))
    return out


def xi_floor(rows: list[dict], hrow: dict, symbol: str, scale) -> Check:
    """Is the HLT droplet's ``xi`` longer than that of the least disparate mixture (the
    first row: alpha = 1 is a random mixture of identical cells, Delta = 0.01 nearly one)?
    Only then is xi_HLT a droplet length and ``xi / xi_HLT`` the paper's ratio."""
    first = rows[0]
    return significance(
        "xi_HLT exceeds the liquid structure", hrow["xi"] - first["xi"],
        combined_se(hrow["xi_sem"], first["xi_sem"]),
        f"xi_HLT {fmt(hrow['xi'], hrow['xi_sem'])} against xi = "
        f"{fmt(first['xi'], first['xi_sem'])} at {symbol} = {first[symbol]:g}", scale=scale)


def compute(ctx: Context) -> list[Check]:
    data, pts, hlt = shape_sweep(ctx)
    _snapshot(ctx, data, pts[-1])
    return mixture_study(ctx, data, pts, hlt, key="model.delta", symbol="Delta", btype=1,
                         bname="high-s0", r_bound=(2.5, 0.2), xi_bound=1.0, r_trend=+1,
                         dp_trend=+1)


def _snapshot(ctx: Context, data: SweepResults, pt: dict) -> None:
    """The last frame of the first run at ``pt`` (Fig. 2a / 3a)."""
    from ..files import Trajectory

    paths = data.trajectories(pt)
    if not paths:
        return
    with Trajectory(paths[0]) as traj:
        tissue, t = traj.tissue(-1), traj.times[-1]
    title = (", ".join(f"{k.split('.')[1]} = {v:g}" for k, v in pt.items())
             + f", t = {t / TAU_S0:g} tau_s^0")
    ctx.figure(snapshot(tissue, title), "snapshot")


STUDY = Study("shape-mixtures", "Fig. 2, Table S1",
              "shape-bidisperse mixtures micro-demix: DP_f small, rising with Delta, "
              "clusters R < 2.5; the HLT mixture sorts (DP near 1, one large cluster)",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
