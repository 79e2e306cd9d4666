"""Figures of the T1 barrier studies: Fig. 5a, b, S6b and S9
(:mod:`vertexmix.studies.t1_barriers`), Fig. 5c and S6c (their correlation with DP_f,
:mod:`vertexmix.studies.demixing_correlation`) and the four-cell maps of Fig. S7, S8
(:mod:`vertexmix.studies.four_cell`). Each draws the rows of the study's CSV tables."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from . import panels


def t1_barriers(shape: list[dict], area: list[dict], classes: list[dict], *,
                title: str, axes=None) -> Figure:
    """Fig. 5a, b, S6b, S9: the barrier of a minority cell invading against the signed shape
    disparity (``shape`` rows: ``s_av``, ``delta``, ``eb_plus``, ``eb_minus``, ``se_plus``,
    ``se_minus``, ``delta_eb``, ``se``), the differential barrier against Delta, the
    barrier against the area ratio (``area``: ``s0``, ``alpha``, ``eb_small_cluster``,
    ``eb_large_cluster``) and the mean barrier per edge class (``classes``: ``mixture``,
    ``class``, ``mean``, ``se``)."""
    fig, axes, made = panels(axes, 2, 2, 4.4, 3.4)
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
    fig.suptitle(title, fontsize=8)
    if made:
        fig.tight_layout()
    return fig


def barrier_vs_demixing(dp: list[dict], rows: list[dict], sel: list[dict], *, title: str,
                        key: str = "delta", xlabel: str = "shape disparity Delta (s_av = 3.85)",
                        mixtures: str = "shape-mixtures", axes=None) -> Figure:
    """Fig. 5c (``key="delta"``) and S6c (``key="alpha"``): ``DP_f - dp_random`` of the
    mixtures against the disparity (``dp``: rows with ``key``, ``dp_excess``,
    ``dp_excess_sem``), interpolated to the barrier grid (``rows``), and the differential
    barrier ``delta E_b`` (``sel``: ``key``, ``delta_eb``, ``se``) on a twin axis."""
    fig, axes, made = panels(axes, 1, 1, 5.2, 3.8)
    ax = axes[0, 0]
    ax.errorbar([q[key] for q in dp], [q["dp_excess"] for q in dp],
                yerr=[q["dp_excess_sem"] for q in dp], color="k", marker="o", ms=5,
                capsize=3, label=f"DP_f - dp_random ({mixtures})")
    ax.errorbar([q[key] for q in rows], [q["dp_excess"] for q in rows],
                yerr=[q["dp_excess_sem"] for q in rows], color="0.5", marker="o", ms=3,
                ls="none", capsize=2, label="interpolated to the barrier grid")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("DP_f - dp_random")
    ax.axhline(0.0, color="0.6", lw=0.5)
    tw = ax.twinx()
    tw.errorbar([q[key] for q in sel], [q["delta_eb"] for q in sel],
                yerr=np.nan_to_num([q["se"] for q in sel]), color="maroon", marker="^", ms=5,
                capsize=3, label="delta E_b")
    sym = "Delta" if key == "delta" else "alpha"
    tw.set_ylabel(f"delta E_b({sym})", color="maroon")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = tw.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=6, loc="upper left")
    ax.set_title(title, fontsize=9)
    if made:
        fig.tight_layout()
    return fig


def four_cell(s0, ratio, shape: np.ndarray, area: np.ndarray, cut_shape: dict,
              cut_area: dict, disparity, *, s_star: float, axes=None) -> Figure:
    """Fig. S7, S8: four-cell barriers over (s0 of the pair, s0 of the ends) (``shape``)
    and over (area ratio, s0) (``area``), with cross-sections at fixed mean s0 against the
    disparity ``disparity`` (``cut_shape``: ``{s0: barriers}``) and the ratio
    (``cut_area``)."""
    fig, axes, made = panels(axes, 2, 2, 4.4, 3.6)
    vmax = max(float(np.nanmax(shape)), float(np.nanmax(area)), 1e-6)
    for ax, vals, x, xl, yl, title in (
            (axes[0, 0], shape, s0, "s0 of the T1 pair", "s0 of the ends", "shape (Fig. S7)"),
            (axes[1, 0], area, ratio, "A0_pair / A0_ends", "s0 (all four cells)",
             "area (Fig. S8)")):
        im = ax.pcolormesh(x, s0, vals, shading="nearest", cmap="coolwarm", vmin=0, vmax=vmax)
        fig.colorbar(im, ax=ax, label="E_b = E(0) - E(l_H)")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(title, fontsize=9)
        if vals is area:
            _ratio_axis(ax, ratio)
        ax.axhline(s_star, color="k", ls="--", lw=0.8)
    axes[0, 0].plot(s0, s0, "k:", lw=0.8, label="monodisperse")
    axes[0, 0].axvline(s_star, color="k", ls="--", lw=0.8, label=f"s0* = {s_star:g}")
    axes[0, 0].legend(fontsize=6)
    d = disparity
    for s, v in cut_shape.items():
        axes[0, 1].plot(d, v, "o-", ms=3, label=f"mean s0 = {s:g}")
    axes[0, 1].set_xlabel("s0_ends - s0_pair (> 0: stiff pair)")
    for s, v in cut_area.items():
        axes[1, 1].plot(ratio, v, "o-", ms=3, label=f"s0 = {s:g}")
    _ratio_axis(axes[1, 1], ratio)
    axes[1, 1].set_xlabel("A0_pair / A0_ends")
    for ax in axes[:, 1]:
        ax.set_ylabel("E_b")
        ax.legend(fontsize=7)
    if made:
        fig.tight_layout()
    return fig


def _ratio_axis(ax, ratio) -> None:
    ax.set_xscale("log")
    ax.set_xticks(list(ratio), [f"{r:g}" for r in ratio], fontsize=7)
    ax.minorticks_off()
