"""The studies' figures (vertexmix.plot.studies) draw their tables' rows, on given axes or
on a new bare figure, and return the Figure."""

import numpy as np
import pytest
from matplotlib.figure import Figure

import vertexmix as vm
from vertexmix.plot.studies import activity, barriers, deff, demixing, spv


def _gr():
    class G:  # the two fields the demixing figure reads of a g(r) result
        r = np.linspace(0.5, 5, 10)
        g = {(1, 1): 1 + np.exp(-r)}
    return G()


def _curve():
    t = np.linspace(10, 1000, 20)
    return {"time": t, "dp.mean": 0.1 * np.log(t), "cluster_radius_type1.mean": np.sqrt(t)}


def _calls():
    shape = [{"s_av": 3.85, "delta": d, "eb_plus": d, "eb_minus": d / 2, "se_plus": 0.01,
              "se_minus": 0.01, "delta_eb": d / 2, "se": 0.01} for d in (0.1, 0.2)]
    area = [{"s0": 3.85, "alpha": a, "eb_small_cluster": 0.01, "eb_large_cluster": 0.02}
            for a in (1.5, 2.5)]
    classes = [{"mixture": m, "class": c, "mean": 0.01, "se": 0.002}
               for m in ("shape", "area") for c in ("00|01", "11|01")]
    dp = [{"delta": d, "dp_excess": d / 4, "dp_excess_sem": 0.01} for d in (0.0, 0.1, 0.2)]
    grid = np.array([[1e-3, 1e-2], [1e-1, 1.0]])
    rows_map = [{"delta": 0.0, "s_av": 3.8, "d_eff": 1e-3, "kind": "solid-solid"}]
    mixtures = [{"delta": d, "dp_excess": 0.01 * d, "dp_excess_sem": 0.002, "dp_random": -0.01,
                 "xi_over_xi_hlt": 0.5, "xi_over_xi_hlt_sem": 0.1} for d in (0.1, 0.2)]
    comp = [{"delta": d, "d_eff_type1_low_s0": 0.01, "d_eff_type2_high_s0": 0.1, "d_eff": 0.05,
             "d_eff_type1_sem": 0.001, "d_eff_type2_sem": 0.01, "d_eff_sem": 0.005,
             "t_half_over_tau_s0": 1.0 + d, "t_half_sem": 0.1, "t_half_undefined": ""}
            for d in (0.1, 0.2)]
    t = np.linspace(0.01, 1, 10)
    tissue = vm.assign_types(vm.random_tissue(16, seed=1), "random", seed=2)
    return [
        ("t1_barriers", (2, 2), lambda ax: barriers.t1_barriers(shape, area, classes,
                                                                 title="t", axes=ax)),
        ("barrier_vs_demixing", (1, 1), lambda ax: barriers.barrier_vs_demixing(
            dp, dp[1:], shape, title="t", axes=ax)),
        ("four_cell", (2, 2), lambda ax: barriers.four_cell(
            [3.8, 3.9], [0.5, 2.0], grid, grid, {3.85: [0.0, 0.01]}, {3.85: [0.0, 0.01]},
            [-0.1, 0.1], s_star=3.813, axes=ax)),
        ("deff_map", (1, 1), lambda ax: deff.deff_map(grid, [3.8, 3.9], [0.0, 0.2], rows_map,
                                                      {0.0: (3.85, 0.01)}, cutoff=0.01,
                                                      s_star=3.81, title="t", axes=ax)),
        ("deff_vs_s0", (1, 1), lambda ax: deff.deff_vs_s0(
            {1.0: [{"s0": 3.8, "d_eff": 0.01, "d_eff_sem": 0.001},
                   {"s0": 3.9, "d_eff": 0.1, "d_eff_sem": 0.01}]}, {1.0: "Ka = 1"},
            cutoff=0.01, s_star=3.813, title="t", axes=ax)),
        ("demixing", (2, 2), lambda ax: demixing.demixing(
            mixtures, [("0.1", _curve(), _gr()), ("HLT", _curve(), _gr())], "delta", 1,
            "high-s0", t_eq=100.0, hlt=("HLT", "HLT title"), random="random", title="t",
            axes=ax)),
        ("snapshot", (1, 1), lambda ax: demixing.snapshot(tissue, "t", axes=ax)),
        ("components", (1, 2), lambda ax: demixing.components(comp, cutoff=0.01, title="t",
                                                              axes=ax)),
        ("dp_vs_temperature", (1, 2), lambda ax: demixing.dp_vs_temperature(
            [(0.01, t, t, 0.1 * t), (0.04, t, 8 * t, 0.05 * t)], t_eq=100.0, title="t",
            axes=ax)),
        ("dp_and_deff_vs_ratio", (1, 2), lambda ax: activity.dp_and_deff_vs_ratio(
            [{"ratio": r, "d_eff_slow": 0.01, "d_eff_fast": 0.02 * r, "d_eff_slow_sem": 0.001,
              "d_eff_fast_sem": 0.002} for r in (1, 2)], [("ratio 1", t, 0.1 * t)], title="t",
            axes=ax)),
        ("dp_vs_v0", (1, 2), lambda ax: activity.dp_vs_v0(
            [{"v0": v, "dp_excess": 0.01 - v, "dp_excess_sem": 0.002} for v in (0.0, 0.1)],
            [("v0 = 0", t, 0.1 * t), ("v0 = 0.1", t, 0.05 * t)], dr=1.0, title="t",
            axes=ax)),
        ("deff_q_vs_p0", (1, 2), lambda ax: spv.deff_q_vs_p0(
            [{"v0": v, "p0": p, "d_eff": 10 ** (p - 3.9), "d_eff_sem": 0.01, "q": max(p, 3.81),
              "q_sem": 0.01} for v in (0.05, 0.1) for p in (3.7, 3.8, 3.9)],
            {0.05: 3.8, 0.1: float("nan")}, threshold=1e-3, p0_star=3.81, q_star=3.81,
            title="t", axes=ax)),
        ("dp_vs_delta", (1, 2), lambda ax: spv.dp_vs_delta(
            [{"delta": d, "dp_excess": d / 4, "dp_excess_sem": 0.01} for d in (0.0, 0.2)],
            [{"delta": d, "time": x, "dp_excess": d * x} for d in (0.0, 0.2) for x in t],
            title="t", axes=ax)),
    ]


@pytest.mark.parametrize("name,shape,draw", _calls(), ids=[c[0] for c in _calls()])
def test_a_study_figure_draws_on_the_given_axes(name, shape, draw):
    fig = Figure()
    axes = fig.subplots(*shape, squeeze=False)
    got = draw(axes)
    assert got is fig, f"{name} returned {type(got).__name__}, not the figure of the axes"
    assert all(len(a.lines) + len(a.collections) + len(a.patches) > 0 for a in axes.flat), \
        f"{name} left a panel empty"


@pytest.mark.parametrize("name,shape,draw", _calls(), ids=[c[0] for c in _calls()])
def test_without_axes_a_study_figure_is_a_new_bare_figure(name, shape, draw):
    import matplotlib.pyplot as plt

    before = len(plt.get_fignums())
    fig = draw(None)
    assert isinstance(fig, Figure) and len(fig.axes) >= shape[0] * shape[1]
    assert len(plt.get_fignums()) == before  # nothing left open in pyplot
