"""Fig. 5, S8 (and the barrier half of Fig. 5c): T1 energy barriers by topology, Table S4.

In relaxed random tissues of N = 80 cells with random 50:50 types, one edge at a time is
shrunk to zero length while the rest relaxes (FIRE), ``E_b = E(l = 0) - E_0``
(:mod:`vertexmix.barriers`). The 3:1 classes with the minority cell at an end (it
invades the cluster of the three others) give ``E_b`` against the signed disparity
``Delta_s = s0_minority - s0_cluster`` (> 0: a stiffer cluster), and
``delta E_b(Delta) = E_b(+Delta) - E_b(-Delta)``. Area mixtures: ``alpha_s =
A0_cluster / A0_minority`` (> 1: a cluster of large cells), ``delta E_b(alpha) =
E_b(alpha_s = alpha) - E_b(alpha_s = 1/alpha)``. Fig. S8: mean barrier of all 9 classes.

The paper: barriers grow with |Delta_s|; stiffer clusters are harder to invade
(``delta E_b > 0``), most at low s_av; large-cell clusters are harder to invade, with a
much smaller ``delta E_b`` than for shape disparity.
"""

from __future__ import annotations

import numpy as np

from .base import Check, Context, Study, check, fmt, plt_figure, trend

PAPER = {"n_cells": 80, "edges": 250, "s_av": [3.79, 3.85, 3.88], "delta": [0.04, 0.08, 0.12],
         "s0_area": [3.82, 3.85, 3.88], "alpha": [1.5, 2.0, 2.5], "ka_delta": 100.0,
         "ka_alpha": 1.0, "classes_delta": 0.12, "classes_alpha": 2.5, "class_edges": 250}
QUICK = {**PAPER, "edges": 12, "class_edges": 6}
TINY = {**PAPER, "n_cells": 36, "edges": 2, "s_av": [3.85], "delta": [0.12], "s0_area": [3.85],
        "alpha": [2.5], "class_edges": 1}
SECONDS_PER_EDGE = 0.4
"""Measured: one 20-step shrink at N = 80 with its share of tissue relaxations."""


def cost(p: dict) -> float:
    n = 2 * p["edges"] * (len(p["s_av"]) * len(p["delta"]) + len(p["s0_area"]) * len(p["alpha"]))
    return (n + 18 * p["class_edges"]) * SECONDS_PER_EDGE / 3600.0


def compute(ctx: Context) -> list[Check]:
    from .. import barriers as br
    from ..model import VertexModel

    p = ctx.params
    kw = {"n_cells": p["n_cells"], "workers": max(1, ctx.workers or 1)}
    shape = []
    for s in p["s_av"]:
        for d in p["delta"]:
            r = br.differential_barrier(s, d, n_edges=p["edges"], ka=p["ka_delta"], **kw)
            shape.append({"s_av": s, **r})
    area = []
    for s in p["s0_area"]:
        for a in p["alpha"]:
            m = VertexModel.bidisperse(s, 0.0, a, ka=p["ka_alpha"])
            big = br.sample_class(m, "00|01", p["edges"], **kw)  # large cell invades small
            small = br.sample_class(m, "11|01", p["edges"], **kw)  # small invades large
            area.append({"s0": s, "alpha": a, "eb_large_cluster": small.mean,
                         "se_large_cluster": small.se, "eb_small_cluster": big.mean,
                         "se_small_cluster": big.se, "delta_eb": small.mean - big.mean,
                         "se": float(np.hypot(small.se, big.se))})
    classes = []
    for label, m in (("shape", VertexModel.bidisperse(3.85, p["classes_delta"],
                                                      ka=p["ka_delta"])),
                     ("area", VertexModel.bidisperse(3.85, 0.0, p["classes_alpha"],
                                                     ka=p["ka_alpha"]))):
        for name in br.CLASS_NAMES:
            try:
                c = br.sample_class(m, name, p["class_edges"], **kw)
            except ValueError:  # a class absent from every tissue tried
                continue
            classes.append({"mixture": label, "class": name, "mean": c.mean, "se": c.se,
                            "n_edges": int(c.barriers.size)})
    ctx.table("shape_barriers", shape)
    ctx.table("area_barriers", area)
    ctx.table("class_barriers", classes)
    _plot(ctx, shape, area, classes)
    return _checks(shape, area)


def _plot(ctx, shape, area, classes) -> None:
    fig, axes = plt_figure(2, 2, width=4.4, height=3.4)
    a, b = axes[0]
    c, d = axes[1]
    for s in sorted({r["s_av"] for r in shape}):
        sel = [r for r in shape if r["s_av"] == s]
        x = [-r["delta"] for r in sel][::-1] + [r["delta"] for r in sel]
        y = [r["eb_minus"] for r in sel][::-1] + [r["eb_plus"] for r in sel]
        e = [r["se_minus"] for r in sel][::-1] + [r["se_plus"] for r in sel]
        a.errorbar(x, y, yerr=np.nan_to_num(e), marker="o", ms=3, capsize=2,
                   label=f"s_av = {s:g}")
        b.errorbar([r["delta"] for r in sel], [r["delta_eb"] for r in sel],
                   yerr=np.nan_to_num([r["se"] for r in sel]), marker="^", ms=4, capsize=2,
                   label=f"s_av = {s:g}")
    a.set_xlabel("signed disparity Delta_s (> 0: stiffer cluster)")
    a.set_ylabel("E_b, minority cell invading")
    b.set_xlabel("shape disparity Delta")
    b.set_ylabel("delta E_b = E_b(+Delta) - E_b(-Delta)")
    for s in sorted({r["s0"] for r in area}):
        sel = [r for r in area if r["s0"] == s]
        x = [1 / r["alpha"] for r in sel][::-1] + [r["alpha"] for r in sel]
        y = [r["eb_small_cluster"] for r in sel][::-1] + [r["eb_large_cluster"] for r in sel]
        c.plot(x, y, "o-", ms=3, label=f"s0 = {s:g}")
    c.set_xscale("log")
    ticks = [0.4, 0.5, 0.67, 1.0, 1.5, 2.0, 2.5]
    c.set_xticks(ticks, [f"{t:g}" for t in ticks])
    c.minorticks_off()
    c.set_xlabel("alpha_s = A0_cluster / A0_minority (> 1: large-cell cluster)")
    c.set_ylabel("E_b")
    for i, mix in enumerate(("shape", "area")):
        sel = [r for r in classes if r["mixture"] == mix]
        d.bar(np.arange(len(sel)) + 0.4 * i, [r["mean"] for r in sel], width=0.4,
              yerr=np.nan_to_num([r["se"] for r in sel]), label=mix,
              tick_label=[r["class"] for r in sel] if i == 0 else None)
    d.tick_params(axis="x", labelrotation=60, labelsize=6)
    d.set_ylabel("mean E_b per class (pair|ends)")
    for ax in (a, b, c, d):
        ax.legend(fontsize=6)
        ax.axhline(0.0, color="0.6", lw=0.5)
    p = ctx.params
    fig.suptitle(f"T1 barriers: N = {p['n_cells']}, {p['edges']} edges per class and point; "
                 f"classes at Delta = {p['classes_delta']}, alpha = {p['classes_alpha']} "
                 f"({p['class_edges']} edges)", fontsize=8)
    fig.tight_layout()
    ctx.figure(fig, "t1_barriers")


def _checks(shape, area) -> list[Check]:
    d_max = max(r["delta"] for r in shape)
    top = [r for r in shape if r["delta"] == d_max]
    mean_eb = [(r["delta"], 0.5 * (r["eb_plus"] + r["eb_minus"])) for r in shape]
    s_lo, s_hi = min(r["s_av"] for r in shape), max(r["s_av"] for r in shape)
    lo = next(r for r in top if r["s_av"] == s_lo)
    hi = next(r for r in top if r["s_av"] == s_hi)
    a_max = max(r["alpha"] for r in area)
    atop = [r for r in area if r["alpha"] == a_max]
    mid = min(top, key=lambda r: abs(r["s_av"] - 3.85))
    amid = min(atop, key=lambda r: abs(r["s0"] - 3.85))
    out = [
        check(f"stiffer clusters are harder to invade: delta E_b > 0 at Delta = {d_max:g} for "
              "every s_av", all(r["delta_eb"] > 0 for r in top),
              "delta E_b: " + ", ".join(f"s_av {r['s_av']:g}: {fmt(r['delta_eb'], r['se'])}"
                                        for r in top)),
        check("barriers grow with |Delta_s|", trend(*zip(*mean_eb, strict=True)) > 0
              if len({d for d, _ in mean_eb}) > 1 else None,
              f"slope of the mean of E_b(+-Delta) on Delta: "
              f"{fmt(trend(*zip(*mean_eb, strict=True)))}"),
        check("the asymmetry is largest at low s_av (near jamming)",
              lo["delta_eb"] > hi["delta_eb"] if s_lo != s_hi else None,
              f"delta E_b(Delta = {d_max:g}): s_av {s_lo:g}: {fmt(lo['delta_eb'])}, "
              f"s_av {s_hi:g}: {fmt(hi['delta_eb'])}"),
        check(f"large-cell clusters are harder to invade: delta E_b(alpha = {a_max:g}) > 0",
              all(r["delta_eb"] > 0 for r in atop),
              "delta E_b: " + ", ".join(f"s0 {r['s0']:g}: {fmt(r['delta_eb'], r['se'])}"
                                        for r in atop)),
        check("area delta E_b is much smaller than shape delta E_b (s0 = 3.85)",
              abs(amid["delta_eb"]) < abs(mid["delta_eb"]),
              f"|delta E_b| area (alpha {a_max:g}) {fmt(abs(amid['delta_eb']))} vs shape "
              f"(Delta {d_max:g}) {fmt(abs(mid['delta_eb']))}"),
    ]
    return out


STUDY = Study("t1-barriers", "Fig. 5, S8, Table S4",
              "T1 barriers grow with |Delta_s|; stiffer (and large-cell) clusters are harder "
              "to invade, delta E_b > 0, much smaller for area than for shape disparity",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
