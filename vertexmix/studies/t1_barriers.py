"""Fig. 5, S6, S9: T1 energy barriers by topology, Table S4.

In relaxed random tissues of N = 80 cells with random 50:50 types, one edge at a time is
shrunk to zero length while the rest relaxes (FIRE), ``E_b = E(l = 0) - E_0``
(:mod:`vertexmix.landscape.barriers`). The 3:1 classes with the minority cell at an end (it
invades the cluster of the three others) give ``E_b`` against the signed disparity
``Delta_s = s0_minority - s0_cluster`` (> 0: a stiffer cluster), and
``delta E_b(Delta) = E_b(+Delta) - E_b(-Delta)``. Area mixtures: ``alpha_s =
A0_cluster / A0_minority`` (> 1: a cluster of large cells), ``delta E_b(alpha) =
E_b(alpha_s = alpha) - E_b(alpha_s = 1/alpha)`` (Fig. S6a, b). Fig. S9: mean barrier of all 9
classes.

Every tissue is annealed first (Brownian dynamics at T = 0.01 for
:data:`vertexmix.landscape.anneal.DEFAULT_TIME`, Table S4) and relaxed with FIRE (max |F| < 1e-13,
1e5 steps); profiles whose minimizations did not converge are counted and left out.

Fig. 5c and S6c: ``delta E_b`` at ``s_av = 3.85`` (shape) and ``s0 = 3.85`` (area) against
the demixing relative to the mixed state, ``DP_f - dp_random``, of the shape-mixtures and
area-mixtures studies (run them first with the same ``--out`` and scale), and their
correlation (:mod:`vertexmix.studies.demixing_correlation`).

Table S4's "Ensembles 250" is read as 250 edges per class and point (``edges``), taken
from as few random tissues as hold them (at paper scale every edge of the class in a
tissue, a few to about 20 per tissue of N = 80; ``per_tissue`` caps that). Were it 250
tissues, the paper's errors would rest on many more independent samples than ours. The
errors are cluster-robust over tissues (:class:`vertexmix.landscape.barriers.ClassSample`), so the
unit of every resolving scale is tissues, with ``tissues - 1`` degrees of freedom.

The paper: barriers grow with |Delta_s|; stiffer clusters are harder to invade
(``delta E_b > 0``), most at low s_av; large-cell clusters are harder to invade, with a
much smaller ``delta E_b`` than for shape disparity; delta E_b and DP_f are correlated.
"""

from __future__ import annotations

import numpy as np

from ..plot.studies.barriers import t1_barriers
from .base import Context, Study
from .demixing_correlation import AREA, SHAPE, demixing_check, demixing_correlation
from .sorted_vs_mixed import tol_applied
from .verdicts import Check, Scale, combined_se, every, fmt, significance, trend_check

PAPER = {"n_cells": 80, "edges": 250, "s_av": [3.79, 3.85, 3.88], "delta": [0.04, 0.08, 0.12],
         "s0_area": [3.82, 3.85, 3.88], "alpha": [1.5, 2.0, 2.5], "ka_delta": 100.0,
         "ka_alpha": 1.0, "classes_delta": 0.12, "classes_alpha": 2.5, "class_edges": 250,
         "per_tissue": None}
QUICK = {**PAPER, "edges": 6, "class_edges": 3, "per_tissue": 2}
TINY = {**PAPER, "n_cells": 36, "edges": 2, "per_tissue": 1, "s_av": [3.85], "delta": [0.12],
        "s0_area": [3.85], "alpha": [2.5], "class_edges": 1}
SECONDS_PER_EDGE = 0.7
"""Measured core-seconds per barrier profile at N = 80 with its share of the tissue's
annealing and relaxation: the paper-scale run (13,500 profiles, at most 2.6 core-hours,
docs/reproduction.md)."""
ROUNDING = 1e-12
"""A barrier's standard error below this (energy, Kp <A0>) is rounding, not a measurement
error: vanishing barriers come out at 1e-23 to 1e-22 with errors of the same size (the
quick-scale shape_barriers table)."""


def cost(p: dict) -> float:
    n = 2 * p["edges"] * (len(p["s_av"]) * len(p["delta"]) + len(p["s0_area"]) * len(p["alpha"]))
    return (n + 18 * p["class_edges"]) * SECONDS_PER_EDGE / 3600.0


def compute(ctx: Context) -> list[Check]:
    from ..base.errors import ConfigError
    from ..engine.model import VertexModel
    from ..landscape import barriers as br
    from ..landscape.anneal import TABLE_ANNEAL
    from ..landscape.edges import CLASS_NAMES

    p = ctx.params
    kw = {"n_cells": p["n_cells"], "workers": ctx.n_workers,
          "per_tissue": p.get("per_tissue"), "progress": ctx.progress, "store": ctx.tasks,
          "scheduler": ctx.scheduler}
    shape = []
    for s in p["s_av"]:
        for d in p["delta"]:
            model = VertexModel.bidisperse(s, d, ka=p["ka_delta"])
            # Delta_s = s0[minority] - s0[majority] = +Delta for minority type 1 if delta > 0
            plus, minus = ("00|01", "11|01") if d >= 0 else ("11|01", "00|01")
            shape.append({"s_av": s, "delta": d, "role": "end",
                          **_asymmetry(model, plus, minus, ("plus", "minus"), p["edges"], kw),
                          **TABLE_ANNEAL.as_dict(model)})
    area = []
    for s in p["s0_area"]:
        for a in p["alpha"]:
            m = VertexModel.bidisperse(s, 0.0, a, ka=p["ka_alpha"])
            # 11|01: a small cell invades large ones; 00|01: a large cell invades small ones
            area.append({"s0": s, "alpha": a,
                         **_asymmetry(m, "11|01", "00|01", ("large_cluster", "small_cluster"),
                                      p["edges"], kw),
                         **TABLE_ANNEAL.as_dict(m)})
    classes = []
    for label, m in (("shape", VertexModel.bidisperse(3.85, p["classes_delta"],
                                                      ka=p["ka_delta"])),
                     ("area", VertexModel.bidisperse(3.85, 0.0, p["classes_alpha"],
                                                     ka=p["ka_alpha"]))):
        for name in CLASS_NAMES:
            try:
                c = br.sample_class(m, name, p["class_edges"], **kw)
            except ConfigError:  # a class absent from every tissue tried
                continue
            tol = tol_applied(br.BARRIER_FIRE, m, p["n_cells"])
            classes.append({"mixture": label, "class": name, "mean": c.mean, "se": c.se,
                            "n_edges": len(c.profiles), "n_converged": int(c.barriers.size),
                            "n_tissues": _tissues(c), "tol_applied": tol,
                            "n_failed": _failed(c),
                            "n_stalled": stalled(c, tol),
                            **TABLE_ANNEAL.as_dict(m), "anneal_dt_used": c.anneal_dt_used})
    ctx.table("shape_barriers", shape)
    ctx.table("area_barriers", area)
    ctx.table("class_barriers", classes)
    _plot(ctx, shape, area, classes)
    corr = {SHAPE.name: demixing_correlation(ctx, SHAPE, shape),
            AREA.name: demixing_correlation(ctx, AREA, area)}
    n_ok = sum(r["n_converged"] for r in shape + area + classes)
    n_all = sum(r.get("n_profiles", r.get("n_edges", 0)) for r in shape + area + classes)
    n_st = sum(r["n_stalled"] for r in shape + area + classes)
    n_fail = sum(r.get("n_failed", 0) for r in shape + area + classes)
    tols = sorted({fmt(r["tol_applied"]) for r in shape + area + classes})
    ctx.notes.append(f"{n_ok} of {n_all} barrier profiles converged "
                     f"({100 * n_ok / max(1, n_all):.1f}%; max |F| < tol_applied "
                     f"({', '.join(tols)}: 1e-13 or its rounding floor), or the energy stall "
                     f"criterion: {n_st} of them stalled at the barrier point, column "
                     f"n_stalled); the others are left out of the means, {n_fail} of them "
                     "(profiles, or tissues whose relaxation failed) numerical failures: two "
                     "vertices met or a cell inverted (column n_failed)")
    ctx.notes.append(f"Table S4's 'Ensembles 250' read as 250 edges per class and point "
                     f"(here {p['edges']}, at most {p.get('per_tissue') or 'all'} per tissue); "
                     "errors are over tissues (column n_tissues), so are the resolving scales")
    return _checks(shape, area, corr, p["n_cells"])


def stalled_profile(profile, tol: float) -> bool:
    """A converged barrier profile whose barrier-point minimization ended with
    max |F| >= ``tol`` (the applied tolerance): it met the energy stall criterion instead
    (vertexmix.landscape.minimize). A stall in the tissue's relaxation is not recorded."""
    return bool(profile.converged and profile.max_force >= tol)


def stalled(sample, tol: float) -> int:
    """How many profiles of ``sample`` (a ClassSample) stalled (:func:`stalled_profile`)."""
    return sum(stalled_profile(p, tol) for p in sample.profiles)


def _failed(sample) -> int:
    """Numerical failures of ``sample`` (a ClassSample): failed profiles and tissues whose
    relaxation failed."""
    return sample.n_failed + len(sample.failed_tissues)


def _tissues(sample) -> int:
    """How many tissues gave converged barriers to ``sample`` (a ClassSample)."""
    return int(np.unique(sample.tissues).size)


def _asymmetry(model, hard: str, easy: str, keys: tuple[str, str], n_edges: int,
               kw: dict) -> dict:
    """``delta E_b = E_b(hard) - E_b(easy)`` of two 3:1 classes sampled with
    :func:`vertexmix.landscape.barriers.sample_class`, their means and errors under
    ``eb_<key>, se_<key>``, and ``n_tissues``, the fewer tissues of the two (the error of
    ``delta_eb`` gets ``n_tissues - 1`` degrees of freedom, a conservative choice)."""
    from ..landscape import barriers as br

    h = br.sample_class(model, hard, n_edges, **kw)
    e = br.sample_class(model, easy, n_edges, **kw)
    tol = tol_applied(br.BARRIER_FIRE, model, kw["n_cells"])
    return {"tol_applied": tol, "n_stalled": stalled(h, tol) + stalled(e, tol),
            f"eb_{keys[0]}": h.mean, f"se_{keys[0]}": h.se, f"eb_{keys[1]}": e.mean,
            f"se_{keys[1]}": e.se, "delta_eb": h.mean - e.mean,
            "se": float(np.hypot(h.se, e.se)), "n_tissues": min(_tissues(h), _tissues(e)),
            "n_converged": int(h.barriers.size + e.barriers.size),
            "n_profiles": len(h.profiles) + len(e.profiles), "n_failed": _failed(h) + _failed(e),
            "anneal_dt_used": min(h.anneal_dt_used, e.anneal_dt_used)}


def _plot(ctx, shape, area, classes) -> None:
    p = ctx.params
    title = (f"T1 barriers: N = {p['n_cells']}, {p['edges']} edges per class and point; "
             f"classes at Delta = {p['classes_delta']}, alpha = {p['classes_alpha']} "
             f"({p['class_edges']} edges)")
    ctx.figure(t1_barriers(shape, area, classes, title=title), "t1_barriers")


def _scale(n_cells: int, *rows: dict) -> Scale:
    """The scale of an error over the tissues of ``rows`` (the fewest of them)."""
    return Scale(n_cells, min(int(r["n_tissues"]) for r in rows), unit="tissues")


def _checks(shape, area, corr: dict | None, n_cells: int) -> list[Check]:
    d_max = max(r["delta"] for r in shape)
    top = [r for r in shape if r["delta"] == d_max]
    s_lo, s_hi = min(r["s_av"] for r in shape), max(r["s_av"] for r in shape)
    lo = next(r for r in top if r["s_av"] == s_lo)
    hi = next(r for r in top if r["s_av"] == s_hi)
    a_max = max(r["alpha"] for r in area)
    atop = [r for r in area if r["alpha"] == a_max]
    mid = min(top, key=lambda r: abs(r["s_av"] - 3.85))
    amid = min(atop, key=lambda r: abs(r["s0"] - 3.85))
    mean_eb = [0.5 * (r["eb_plus"] + r["eb_minus"]) for r in shape]
    mean_se = [0.5 * combined_se(r["se_plus"], r["se_minus"]) for r in shape]
    # a standard error below the rounding level of a barrier (a vanishing barrier, or
    # tissues that gave the same barrier) is no measurement error: such points would take
    # all the weight of the fit, so they are left out of it and named
    fit = [i for i, se in enumerate(mean_se) if se >= ROUNDING]
    left = [f"s_av {shape[i]['s_av']:g}, Delta {shape[i]['delta']:g}"
            for i in range(len(shape)) if i not in fit]
    grows_claim = "barriers grow with |Delta_s|"
    grows_detail = ("mean of E_b(+Delta) and E_b(-Delta) on Delta, every s_av"
                    + (f"; {len(left)} of {len(shape)} points left out, SE below {ROUNDING:g} "
                       f"(no measurement error): {'; '.join(left)}" if left else ""))
    out = [
        every(f"stiffer clusters are harder to invade: delta E_b > 0 at Delta = {d_max:g} for "
              "every s_av",
              [significance(f"s_av {r['s_av']:g}", r["delta_eb"], r["se"], "delta E_b",
                            scale=_scale(n_cells, r)) for r in top]),
        trend_check(grows_claim, [shape[i]["delta"] for i in fit],
                    [mean_eb[i] for i in fit], [mean_se[i] for i in fit], +1, grows_detail,
                    scale=_scale(n_cells, *(shape[i] for i in fit)))
        if len({shape[i]["delta"] for i in fit}) >= 2 else
        Check(grows_claim, None, grows_detail + "; fewer than 2 Deltas left"),
        significance("the asymmetry is largest at low s_av (near jamming)",
                     lo["delta_eb"] - hi["delta_eb"], combined_se(lo["se"], hi["se"]),
                     f"delta E_b(Delta = {d_max:g}): s_av {s_lo:g}: "
                     f"{fmt(lo['delta_eb'], lo['se'])}, s_av {s_hi:g}: "
                     f"{fmt(hi['delta_eb'], hi['se'])}", scale=_scale(n_cells, lo, hi))
        if s_lo != s_hi else Check("the asymmetry is largest at low s_av (near jamming)", None,
                                   "one s_av only"),
        every(f"large-cell clusters are harder to invade: delta E_b(alpha = {a_max:g}) > 0",
              [significance(f"s0 {r['s0']:g}", r["delta_eb"], r["se"], "delta E_b",
                            scale=_scale(n_cells, r)) for r in atop]),
        significance("area delta E_b is much smaller than shape delta E_b (s0 = 3.85)",
                     abs(mid["delta_eb"]) - abs(amid["delta_eb"]),
                     combined_se(mid["se"], amid["se"]),
                     f"|delta E_b| shape (Delta {d_max:g}) {fmt(abs(mid['delta_eb']), mid['se'])}"
                     f" vs area (alpha {a_max:g}) {fmt(abs(amid['delta_eb']), amid['se'])}",
                     scale=_scale(n_cells, mid, amid)),
    ]
    out += [demixing_check(panel, (corr or {}).get(panel.name)) for panel in (SHAPE, AREA)]
    return out


STUDY = Study("t1-barriers", "Fig. 5, S6, S9, Table S4",
              "T1 barriers grow with |Delta_s|; stiffer (and large-cell) clusters are harder "
              "to invade, delta E_b > 0, much smaller for area than for shape disparity",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
