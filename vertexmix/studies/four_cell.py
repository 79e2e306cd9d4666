"""Fig. S7, S8: T1 barriers of the symmetric four-cell cluster (shape and area).

Four unit-area hexagons around one edge
(:func:`vertexmix.landscape.four_cell.four_cell_barrier`): the pair ``U, D`` shares the
edge, the ends ``L, R`` gain it; Ka = 1000; the edge is held at ``l = l_H (1 - k/40)`` and
everything else minimized; ``E_b = E(0) - E(l_H)`` (energy
units Kp <A0>). Shape map: ``s0`` of the pair against ``s0`` of the ends; area map: area
ratio ``A0_pair / A0_ends`` against the common ``s0``. Cross-sections at fixed mean
``s0``: shape ``s0_pair = s - D/2, s0_ends = s + D/2``.

The paper: for one type the barrier vanishes above ``s0* = 3.813`` (regular pentagons);
the barrier vanishes only if the T1 pair is fluid-like; in strongly area-bidisperse
clusters it vanishes at an ``s0`` above ``s0*``; shape barriers are generically larger
than area barriers.
"""

from __future__ import annotations

import numpy as np

from ..plot.studies.barriers import four_cell
from .base import Context, Study
from .verdicts import Check, check, fmt

S_STAR = 3.813
ZERO = 1e-6
PAPER = {"s0": [round(3.70 + 0.01 * i, 3) for i in range(26)],
         "ratio": [0.4, 0.5, 0.67, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5],
         "cuts_s0": [3.79, 3.82, 3.85], "cut_disparity": [round(-0.2 + 0.04 * i, 2)
                                                          for i in range(11)]}
QUICK = {**PAPER, "s0": [round(3.70 + 0.02 * i, 3) for i in range(13)]}
TINY = {**PAPER, "s0": [3.75, 3.80, 3.83, 3.90], "ratio": [0.4, 1.0, 2.5],
        "cuts_s0": [3.85], "cut_disparity": [-0.1, 0.0, 0.1]}


def cost(p: dict) -> float:
    n = len(p["s0"]) ** 2 + len(p["s0"]) * len(p["ratio"]) + \
        len(p["cuts_s0"]) * len(p["cut_disparity"]) * 2
    return n * 0.4 / 3600.0  # measured: 346 barriers in 153 s (tol 1e-13, loaded machine)


def _onset(s0, barriers) -> float:
    """Smallest s0 from which every barrier is below ZERO (NaN if never)."""
    b = np.asarray(barriers)
    for i in range(b.size):
        if np.all(b[i:] < ZERO):
            return float(s0[i])
    return float("nan")


def tol_applied(a0_ratio: float) -> float:
    """The force tolerance FIRE applies to the four-cell cluster at area ratio ``a0_ratio``
    (``A0_pair / A0_ends``): the larger of ``FOUR_CELL_FIRE.tol`` (the paper's 1e-13) and
    :func:`~vertexmix.landscape.minimize.force_floor` (it grows with Ka max(A0); s0 does not
    enter)."""
    from ..engine.build import four_cell_cluster
    from ..landscape import four_cell as br
    from ..landscape.minimize import force_floor

    model = br.four_cell_model(3.85, 3.85, a0_ratio, ka=br.FOUR_CELL_KA)
    return max(br.FOUR_CELL_FIRE.tol, force_floor(four_cell_cluster(), model))


def compute(ctx: Context) -> list[Check]:
    from ..landscape import four_cell as br
    from ..landscape.barriers import converged_barrier

    p = ctx.params
    s0, ratio = np.asarray(p["s0"]), np.asarray(p["ratio"])
    shape = br.four_cell_map(s0, s0)  # [other, pair]
    area = br.four_cell_area_map(ratio, s0)  # [s0, ratio]
    cut_shape = {s: [converged_barrier(br.four_cell_barrier(s - d / 2, s + d / 2))
                     for d in p["cut_disparity"]] for s in p["cuts_s0"]}
    cut_area = {s: [converged_barrier(br.four_cell_barrier(s, s, r)) for r in ratio]
                for s in p["cuts_s0"]}
    values = np.concatenate([shape.ravel(), area.ravel()]
                            + [np.asarray(v) for v in (*cut_shape.values(), *cut_area.values())])
    tols = [tol_applied(r) for r in ratio]
    f = br.FOUR_CELL_FIRE
    ctx.notes.append(
        f"{int(np.isfinite(values).sum())} of {values.size} four-cell barriers converged: "
        f"every minimization of the profile reached max |F| < max({f.tol:g}, rounding floor) "
        f"(applied: {fmt(tol_applied(1.0))} at equal areas, {fmt(min(tols))} to "
        f"{fmt(max(tols))} over the area ratios; column tol_applied) or met the energy stall "
        f"criterion (energy change < {f.stall_de:g} over the second half of {f.max_steps:,} "
        f"steps, every force < {f.stall_force:g}; vertexmix.landscape.minimize), which a profile "
        "does not record, so stalls are not counted separately; the others are NaN and left "
        "out of the checks")
    t1 = tol_applied(1.0)
    ctx.table("shape_map", [{"s0_pair": sp, "s0_ends": so, "barrier": shape[j, i],
                             "tol_applied": t1}
                            for j, so in enumerate(s0) for i, sp in enumerate(s0)])
    ctx.table("area_map", [{"a0_pair_over_ends": r, "s0": s, "barrier": area[j, i],
                            "tol_applied": t}
                           for j, s in enumerate(s0)
                           for i, (r, t) in enumerate(zip(ratio, tols, strict=True))])
    ctx.table("cross_sections", [{"kind": "shape", "s0_mean": s, "disparity": d, "barrier": b,
                                  "tol_applied": t1}
                                 for s, v in cut_shape.items()
                                 for d, b in zip(p["cut_disparity"], v, strict=True)]
              + [{"kind": "area", "s0_mean": s, "disparity": r, "barrier": b,
                  "tol_applied": t}
                 for s, v in cut_area.items() for r, b, t in zip(ratio, v, tols, strict=True)])
    _plot(ctx, s0, ratio, shape, area, cut_shape, cut_area)
    return _checks(s0, ratio, shape, area, cut_shape, cut_area,
                   max(abs(x) for x in p["cut_disparity"]))


def _plot(ctx, s0, ratio, shape, area, cut_shape, cut_area) -> None:
    ctx.figure(four_cell(s0, ratio, shape, area, cut_shape, cut_area,
                         ctx.params["cut_disparity"], s_star=S_STAR), "four_cell")


def _checks(s0, ratio, shape, area, cut_shape, cut_area, dmax: float) -> list[Check]:
    diag = np.diag(shape)
    onset = _onset(s0, diag)
    fluid_pair = s0 >= S_STAR
    solid_pair_min = float(np.nanmin(shape[:, ~fluid_pair])) if (~fluid_pair).any() else np.nan
    i1 = int(np.argmin(np.abs(ratio - 1.0)))
    on_mono = _onset(s0, area[:, i1])
    on_bi = [_onset(s0, area[:, i]) for i in (0, ratio.size - 1)]
    s_ref = max(cut_shape)
    shape_max, area_max = float(np.nanmax(cut_shape[s_ref])), float(np.nanmax(cut_area[s_ref]))
    return [
        check("one cell type: the barrier vanishes from s0 ~ 3.813 on (within one grid step)",
              abs(onset - S_STAR) <= max(np.diff(s0).max(), 0.01) if np.isfinite(onset)
              else None, f"diagonal barrier first vanishes (< {ZERO:g}) at s0 = "
              f"{fmt(onset, digits=4)}; E_b(s0 = {s0[0]:g}) = {fmt(diag[0])}"),
        check("a vanishing barrier needs a fluid-like T1 pair: E_b > 0 whenever s0_pair < "
              "3.813, whatever the ends", solid_pair_min > ZERO if np.isfinite(solid_pair_min)
              else None, f"smallest barrier with s0_pair < 3.813: {fmt(solid_pair_min)}"),
        check("area bidispersity moves the vanishing point above s0* (ratios "
              f"{ratio[0]:g} and {ratio[-1]:g} vs 1)",
              all(np.isfinite(v) and v > on_mono for v in on_bi) if np.isfinite(on_mono)
              else None, f"barrier vanishes from s0 = {fmt(on_mono, digits=4)} at ratio 1, "
              f"{fmt(on_bi[0], digits=4)} at {ratio[0]:g}, {fmt(on_bi[1], digits=4)} at "
              f"{ratio[-1]:g} (nan: not within the s0 range)"),
        check(f"shape barriers exceed area barriers (cross-sections at s0 = {s_ref:g})",
              shape_max > area_max, f"largest shape barrier {fmt(shape_max)} (|s0_ends - "
              f"s0_pair| <= {dmax:g}) vs largest area barrier {fmt(area_max)} (ratios "
              f"{ratio[0]:g}..{ratio[-1]:g})"),
    ]


STUDY = Study("four-cell", "Fig. S7, S8",
              "four-cell T1 barriers vanish above s0* = 3.813 only for a fluid-like T1 pair; "
              "area disparity shifts the vanishing point up; shape barriers exceed area ones",
              {"paper": PAPER, "quick": QUICK, "tiny": TINY}, compute, cost)
