"""Every `vertexmix reproduce` study at the tiny scale: its files, its verdict, and the
direction of its main claim where a tiny run can show it (issue 5)."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from vertexmix import studies
from vertexmix.analysis import statistics
from vertexmix.cli import main
from vertexmix.studies import base, verdicts


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return tmp_path_factory.mktemp("reproduce")


_DONE: dict[str, dict] = {}


def run(name: str, root) -> dict:
    if name not in _DONE:
        _DONE[name] = studies.run_study(studies.get(name), "tiny", root, workers=1)
    return _DONE[name]


def rows(root, name: str, table: str) -> list[dict]:
    with open(root / name / f"{table}.csv") as fh:
        return list(csv.DictReader(fh))


def holds(verdict: dict, start: str) -> bool | None:
    (c,) = [c for c in verdict["checks"] if c["claim"].startswith(start)]
    return c["holds"]


@pytest.mark.parametrize("name", studies.names())
def test_study_writes_figures_tables_and_verdict(name, root):
    v = run(name, root)
    folder = root / name
    assert v["study"] == name and v["scale"] == "tiny"
    for f in v["files"]:
        assert (folder / f).stat().st_size > 0, f
    assert any(f.endswith(".png") for f in v["files"])
    assert any(f.endswith(".csv") for f in v["files"])
    on_disk = json.loads((folder / "verdict.json").read_text())
    assert on_disk["checks"] == v["checks"] and v["checks"]
    assert all(c["holds"] in (True, False, None) and c["detail"] for c in v["checks"])
    assert v["agree"] + v["disagree"] + v["undecided"] == len(v["checks"])
    text = (folder / "verdict.txt").read_text()
    assert "shrunk from the paper's parameters" in text and "tau_s^0 = 1000 tau" in text
    assert v["shrunk"], "tiny must say what it shrank"
    assert v["paper_core_hours"] is not None and v["paper_core_hours"] > 0


def test_deff_map_fluidity_grows_with_shape_index(root):
    run("deff-map", root)
    d = {float(r["s_av"]): float(r["d_eff"]) for r in rows(root, "deff-map", "deff_map")}
    assert d[3.95] > 2 * d[3.70]


def test_deff_ka_fluid_tissue_diffuses_more_at_every_ka(root):
    run("deff-ka", root)
    table = rows(root, "deff-ka", "deff_vs_s0")
    for ka in {r["ka"] for r in table}:
        d = {float(r["s0"]): float(r["d_eff"]) for r in table if r["ka"] == ka}
        assert d[3.95] > d[3.70], ka


def test_shape_mixtures_hlt_demixes_more_than_the_mixtures(root):
    v = run("shape-mixtures", root)
    table = rows(root, "shape-mixtures", "summary")
    hlt = next(r for r in table if r["point"] == "HLT")
    mixtures = [float(r["dp_final"]) for r in table if r["point"] != "HLT"]
    assert float(hlt["dp_final"]) > max(mixtures)
    assert v["parameters"]["n_cells"] == 36


def test_components_reuses_the_shape_sweep(root):
    run("shape-mixtures", root)
    v = run("components", root)
    assert sorted(p.name for p in (root / "sweeps").iterdir() if p.name.startswith("shape")) \
        == ["shape-mixtures-tiny"]
    assert v["seconds"] < 30  # nothing simulated again
    table = rows(root, "components", "components")
    assert all(float(r["d_eff"]) > 0 for r in table)


def test_four_cell_barrier_vanishes_above_pentagon_shape_index(root):
    v = run("four-cell", root)
    assert holds(v, "one cell type: the barrier vanishes") is True
    assert holds(v, "a vanishing barrier needs a fluid-like T1 pair") is True
    assert holds(v, "area bidispersity moves the vanishing point") is True
    diag = {float(r["s0_pair"]): float(r["barrier"]) for r in rows(root, "four-cell", "shape_map")
            if r["s0_pair"] == r["s0_ends"]}
    assert diag[3.75] > 1e-3 and abs(diag[3.90]) < 1e-6


def test_tension_maps_no_emergent_line_tension(root):
    v = run("tension-maps", root)
    # every check carries its error (or says that its minimum did not converge); the
    # annealed states are recorded
    assert len(v["checks"]) == 4
    assert all(("+-" in c["detail"] and "SE" in c["detail"]) or c["holds"] is None
               for c in v["checks"])
    table = rows(root, "tension-maps", "tension_summary")
    assert len(table) == 4 and all(float(r["anneal_time"]) == 100.0 for r in table)
    assert any("FIRE minima converged" in n for n in v["notes"])


def test_t1_barriers_tables_record_tissues_stalls_and_annealing(root):
    v = run("t1-barriers", root)
    assert any("barrier profiles converged" in n and "stalled" in n for n in v["notes"])
    (r,) = rows(root, "t1-barriers", "shape_barriers")
    assert float(r["anneal_time"]) == 100.0 and int(r["n_converged"]) >= 1
    assert int(r["n_tissues"]) >= 1 and 0 <= int(r["n_stalled"]) <= int(r["n_converged"])
    assert float(r["tol_applied"]) >= 1e-13


def _t1_row(s_av, delta, d_eb, se, n_tissues=10):
    return {"s_av": s_av, "delta": delta, "delta_eb": d_eb, "se": se, "eb_plus": 0.02 + d_eb,
            "eb_minus": 0.02, "se_plus": se, "se_minus": se, "n_tissues": n_tissues}


def _t1_area(s0, alpha, d_eb, se, n_tissues=10):
    return {"s0": s0, "alpha": alpha, "delta_eb": d_eb, "se": se, "n_tissues": n_tissues}


def test_t1_barriers_stiffer_cluster_is_harder_to_invade():
    from vertexmix.studies.t1_barriers import _checks

    claim = "stiffer clusters are harder to invade"
    area = [_t1_area(3.85, 2.5, 0.001, 0.0001)]

    def verdict(d_eb, se, n_tissues=10):
        shape = [_t1_row(s, 0.12, d_eb, se, n_tissues) for s in (3.79, 3.88)]
        return next(c.holds for c in _checks(shape, area, None, 80) if claim in c.claim)

    # 10 tissues (9 dof: threshold 2.32 SE)
    assert verdict(0.01, 0.002) is True and verdict(-0.01, 0.002) is False
    assert verdict(0.004, 0.002) is None
    # 3 tissues (2 dof: 4.53 SE): the same 5 SE effect holds, 4 SE is undecided
    assert verdict(0.01, 0.002, 3) is True and verdict(0.008, 0.002, 3) is None


def test_sorted_vs_mixed_tables_give_ratio_one_at_alpha_one_and_their_bookkeeping(root):
    run("sorted-vs-mixed", root)
    table = rows(root, "sorted-vs-mixed", "ratio_vs_alpha")
    ratio = {float(r["alpha"]): float(r["ratio_of_means"]) for r in table}
    assert ratio[1.0] == pytest.approx(1.0) and np.isfinite(ratio[2.5])
    for r in table:  # the paired difference, the converged fraction, the annealing
        es, em = float(r["e_sorted_mean"]), float(r["e_mixed_mean"])
        assert float(r["diff_mean"]) == pytest.approx(es - em, abs=1e-5 * max(es, em, 1e-9))
        assert float(r["converged_fraction"]) == 1.0 and float(r["anneal_time"]) == 100.0
        assert float(r["tol_applied"]) >= 1e-13


def _svm_row(x, es, em, n=100, k=20, se=0.01):
    return {"n_cells": n, "delta": x, "realizations": k, "n_used": k, "converged": 2 * k,
            "minimizations": 2 * k, "ratio_of_means": es / em, "ratio_of_means_se": se,
            "diff_mean": es - em, "diff_se": se, "ratio_mean": es / em, "ratio_se": se,
            "e_sorted_mean": es, "e_mixed_mean": em, "dp_sorted_mean": 0.95,
            "tol_applied": 1.4e-12}


def test_sorted_vs_mixed_trend_leaves_out_rounding_level_points():
    from vertexmix.studies.sorted_vs_mixed import _checks

    # two points at rounding level (1e-22 per tiling) with a huge noisy "ratio" that would
    # make the trend fall; the three real points rise by 10 SE
    rows = [_svm_row(0.0, 3e-22, 1e-22), _svm_row(0.03, 1e-21, 2e-22),
            _svm_row(0.06, 1.0, 1.0), _svm_row(0.09, 1.1, 1.0), _svm_row(0.12, 1.2, 1.0)]
    grows = next(c for c in _checks(rows, "delta", "Delta") if "grows" in c.claim)
    assert grows.holds is True
    assert "2 of 5 points left out" in grows.detail and "Delta = 0, 0.03" in grows.detail
    rows[0]["e_sorted_mean"] = rows[0]["e_mixed_mean"] = 1.0  # a real point now: no drop
    grows = next(c for c in _checks(rows, "delta", "Delta") if "grows" in c.claim)
    assert "1 of 5 points left out" in grows.detail
    # a sorted energy over a mixed one at rounding level: no ratio either (5.9e15 +- 6e15
    # at paper scale), left out and named with its <E_s>
    rows[1]["e_sorted_mean"], rows[1]["ratio_of_means"] = 1.3e-5, 5.9e15
    grows = next(c for c in _checks(rows, "delta", "Delta") if "grows" in c.claim)
    assert "1 of 5 points left out" in grows.detail and "0.03 (<E_s> = 1.3e-05" in grows.detail
    rows[-1].update(n_used=15, n_all=20, ratio_of_means_all=1.1, ratio_of_means_se_all=0.05,
                    diff_mean_all=0.1, diff_se_all=0.05)
    # identical types (E_s = E_m exactly, ratio 1 +- 0) would force an unweighted fit
    same = dict(_svm_row(0.0, 1.0, 1.0), ratio_of_means_se=0.0, diff_se=0.0)
    grows = next(c for c in _checks([same] + rows[2:], "delta", "Delta") if "grows" in c.claim)
    assert "identical types" in grows.detail and "Delta = 0" in grows.detail
    assert "0: 1 +- 0" not in grows.detail and grows.holds is True
    larger = next(c for c in _checks(rows, "delta", "Delta") if "E_s > E_m" in c.claim)
    assert "with the unconverged minima (20 tilings): <E_s>/<E_m> = 1.1 +- 0.05" in larger.detail


def test_temperature_and_area_studies_report_every_point(root):
    run("temperature", root)
    run("area-mixtures", root)
    temps = [float(r["temperature"]) for r in rows(root, "temperature", "dp_final_vs_temperature")]
    assert temps == [0.005, 0.04]
    area = rows(root, "area-mixtures", "summary")
    assert [r["point"] for r in area] == ["alpha = 1", "alpha = 2.5", "HLT"]


def test_rerun_skips_finished_runs(root):
    run("area-mixtures", root)
    v = studies.run_study(studies.get("area-mixtures"), "tiny", root, workers=1)
    assert v["checks"] == _DONE["area-mixtures"]["checks"]


# ---------------------------------------------------------------- helpers and command line
def test_crossing_and_checks():
    assert statistics.crossing([1, 2, 3], [0.0, 1.0, 2.0], 1.5) == pytest.approx(2.5)
    assert math.isnan(statistics.crossing([1, 2], [2.0, 3.0], 1.0))  # starts above
    assert math.isnan(statistics.crossing([1, 2], [0.0, 0.5], 1.0))  # never reaches
    assert verdicts.check("x", float("nan"), "d").holds is None
    assert verdicts.check("x", 1 > 0, "d").holds is True
    assert base.shrunk({"n": 10, "t": 5}, {"n": 400, "t": 5}) == ["n: 400 -> 10"]


def test_paper_scale_is_the_papers_tables():
    p = studies.get("shape-mixtures").scales["paper"]
    assert (p["n_cells"], p["replicas"], p["dt"], p["ka"], p["time_tau"]) == \
        (400, 50, 0.001, 100.0, 201_000.0)
    a = studies.get("area-mixtures").scales["paper"]
    assert (a["dt"], a["ka"], a["alpha"]) == (0.01, 1.0, [1.0, 1.5, 2.0, 2.5])
    assert studies.get("temperature").scales["paper"]["replicas"] == 280
    assert studies.get("sorted-vs-mixed").scales["paper"]["n_cells"] == [100, 400, 900]
    assert studies.get("t1-barriers").scales["paper"]["n_cells"] == 80


def test_cli_list_and_errors(capsys, tmp_path):
    assert main(["reproduce", "list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in listed] == studies.names()
    assert sum(not r["beyond_the_paper"] for r in listed) == 10  # the paper's ten results
    assert main(["reproduce", "no-such-study", "--out", str(tmp_path)]) == 2
    assert "unknown study 'no-such-study'" in capsys.readouterr().err
    assert main(["reproduce", "four-cell"]) == 2
    assert "--out DIR is required" in capsys.readouterr().err


def test_cli_runs_a_study(capsys, tmp_path):
    assert main(["reproduce", "tension-maps", "--scale", "tiny", "--out", str(tmp_path),
                 "--json"]) == 0
    v = json.loads(capsys.readouterr().out)
    assert v["study"] == "tension-maps" and (tmp_path / "tension-maps" / "verdict.txt").exists()


def test_trend_checks_need_two_standard_errors():
    x = [0.0, 1.0, 2.0, 3.0]
    assert verdicts.trend_check("up", x, [0.0, 0.1, 0.2, 0.3], [0.01] * 4, +1, "d").holds is True
    assert verdicts.trend_check("up", x, [0.3, 0.2, 0.1, 0.0], [0.01] * 4, +1, "d").holds is False
    noisy = verdicts.trend_check("up", x, [0.0, 0.02, -0.01, 0.03], [0.05] * 4, +1, "d")
    assert noisy.holds is None and "undecided" in noisy.detail
    slope, se = statistics.slope_with_error(x, [1.0, 3.0, 5.0, 7.0])
    assert slope == pytest.approx(2.0) and se == pytest.approx(0.0, abs=1e-12)


def test_significance_holds_fails_or_is_undecided_by_two_standard_errors():
    table = [(3.0, 1.0, True), (-3.0, 1.0, False), (1.0, 1.0, None), (-1.0, 1.0, None),
             (3.0, float("nan"), None), (float("nan"), 1.0, None)]
    for effect, se, expected in table:
        c = verdicts.significance("c", effect, se, "d")
        assert c.holds is expected, (effect, se)
        assert ("undecided" in c.detail) is (expected is None)
    scale = verdicts.Scale(n_cells=100, samples=4, time_tau=5000.0)
    c = verdicts.significance("c", 0.01, 0.01, "d", size=0.01, scale=scale)
    # 3 dof: threshold 3.31 SE; with n runs the SE is 0.01 sqrt(4/n) and the threshold
    # t(n - 1): 19 runs (2.15 * 0.00459 = 0.0099) resolve it, 18 (2.16 * 0.00471) do not
    assert c.holds is None and "19 runs, N = 100, t = 5 tau_s^0" in c.detail
    assert "3.31 SE (Student t, 3 dof)" in c.detail
    one = verdicts.significance("c", 0.01, float("nan"), "d", scale=verdicts.Scale(100, 1, 5000.0))
    assert "needs at least 2 runs" in one.detail


def test_verdicts_use_student_t_for_the_degrees_of_freedom_of_the_error():
    # (effect, se, dof) -> verdict; thresholds t_0.97725(dof): 14.0 (1), 4.53 (2),
    # 3.31 (3), 2.32 (9), 2.0 (None: the normal limit)
    table = [(3.0, 1.0, None, True), (-3.0, 1.0, None, False), (1.9, 1.0, None, None),
             (3.0, 1.0, 1, None), (13.9, 1.0, 1, None), (14.1, 1.0, 1, True),
             (-14.1, 1.0, 1, False), (4.4, 1.0, 2, None), (4.6, 1.0, 2, True),
             (-4.6, 1.0, 2, False), (3.2, 1.0, 3, None), (3.4, 1.0, 3, True),
             (2.3, 1.0, 9, None), (2.4, 1.0, 9, True), (100.0, 1.0, 0, None)]
    for effect, se, dof, expected in table:
        assert verdicts.decide(effect, se, dof=dof) is expected, (effect, se, dof)
        c = verdicts.significance("c", effect, se, "d", dof=dof)
        assert c.holds is expected, (effect, se, dof)
    # the dof default to those of the scale (samples - 1): 3 tissues -> 2 dof
    tissues = verdicts.Scale(100, 3, unit="tissues")
    c = verdicts.significance("c", 3.0, 1.0, "d", scale=tissues)
    assert c.holds is None and "4.53 SE (Student t, 2 dof)" in c.detail
    assert "tissues" in c.detail.split("resolving")[1]
    assert verdicts.significance("c", 5.0, 1.0, "d", scale=tissues).holds is True
    assert verdicts.trend_check("up", [0, 1, 2], [0.0, 1.0, 2.0], [0.2] * 3, +1, "d",
                            scale=verdicts.Scale(100, 2)).holds is None
    two = verdicts.Scale(100, 2)
    assert verdicts.against_paper("c", 5.0, 0.1, 7.2, 0.2, "d", scale=two).holds is None
    assert verdicts.against_paper("c", 2.0, 0.1, 7.2, 0.2, "d", scale=two).holds is False


def test_against_paper_never_agrees():
    assert verdicts.against_paper("c", 7.1, 0.1, 7.2, 0.2, "d").holds is None
    far = verdicts.against_paper("c", 5.0, 0.1, 7.2, 0.2, "d")
    assert far.holds is False and "disagrees" in far.detail
    assert verdicts.against_paper("c", float("nan"), 0.1, 7.2, 0.2, "d").holds is None
    assert verdicts.combined_se(3.0, 4.0) == pytest.approx(5.0)


# ---------------------------------------------------------------- repaired checks can fail
def test_temperature_vanishing_check_fails_on_a_demixed_run():
    from vertexmix.studies import temperature

    rows = [{"temperature": t, "dp_excess": e, "dp_excess_sem": 0.003}
            for t, e in ((0.005, 0.05), (0.01, 0.04), (0.04, 0.0))]
    falls, vanished = temperature.checks(rows)
    assert falls.holds is True and vanished.holds is None  # zero: consistent, not proven
    t01 = dict(rows[1], temperature=0.04)  # a T = 0.01 excess placed at the highest T
    assert temperature.checks(rows[:2] + [t01])[1].holds is False


def test_area_check_fails_when_area_mixtures_demix_like_shape_ones():
    from vertexmix.studies.area_mixtures import smaller_than_shape

    shape = (0.03, 0.003, 4)
    assert smaller_than_shape([(0.0, 0.003, 4), (0.005, 0.003, 4)], [1, 2.5], shape,
                              0.4).holds is True
    assert smaller_than_shape([(0.0, 0.003, 4), shape], [1, 2.5], shape, 0.4).holds is None
    assert smaller_than_shape([(0.05, 0.003, 4)], [2.5], shape, 0.4).holds is False


def test_deff_map_checks_can_fail():
    from vertexmix.studies import deff_map

    def row(s, d, k, solid):
        return {"s_av": s, "delta": d, "kind": k, "s0_1": s - d / 2, "d_eff": 0.03,
                "d_eff_sem": 0.002, "d_eff_solid_type": solid, "d_eff_solid_type_sem": 0.0002}

    rows = [row(3.85, 0.3, "solid-fluid", 0.002)]  # fluid mixture, solid cells stuck
    same = {0.0: (3.836, 0.002), 0.3: (3.838, 0.002)}
    c0, c3, fluidized = deff_map.checks(rows, same, 0.02)
    assert c0.holds is False  # 3.836 +- 0.002 is not 3.81
    assert c3.holds is False and "match" in c3.detail
    assert fluidized.holds is False
    apart = {0.0: (3.81, 0.002), 0.3: (3.86, 0.002)}
    c0, c3, fluidized = deff_map.checks([row(3.85, 0.3, "solid-fluid", 0.03)], apart, 0.02)
    assert c0.holds is None and c3.holds is True and fluidized.holds is True


def test_deff_ka_barely_check_fails_when_ka_matters():
    from vertexmix.studies import deff_ka

    def col(scale):
        return [{"s0": s, "d_eff": scale * d, "d_eff_sem": 0.02 * scale * d}
                for s, d in ((3.7, 0.002), (3.95, 0.05))]

    onsets = {1.0: (3.81, 0.005), 100.0: (3.90, 0.005)}
    near, barely = deff_ka.checks({1.0: col(1.0), 100.0: col(1.0)}, onsets)
    assert near.holds is False and barely.holds is True
    assert deff_ka.checks({1.0: col(1.0), 100.0: col(1e3)}, onsets)[1].holds is False


def _mixture_row(x, dpe, r, wraps=0.0, xi=1.0):
    return {"Delta": x, "dp_final": dpe - 0.01, "dp_final_sem": 0.002, "dp_random": -0.01,
            "dp_excess": dpe, "dp_excess_sem": 0.002, "cluster_radius": r,
            "cluster_radius_sem": 0.05, "cluster_wraps": wraps, "n_runs": 4,
            "droplet_runs": 0 if wraps >= 0.5 else 4, "xi": xi, "xi_sem": 0.05,
            "xi_over_xi_hlt": xi / 4.0, "xi_over_xi_hlt_sem": 0.02}


def test_mixture_checks_hlt_radius_needs_a_droplet_and_bounds_can_fail():
    from vertexmix.studies.shape_mixtures import _checks

    rows = [_mixture_row(0.1, 0.01, 1.2), _mixture_row(0.4, 0.03, 1.6)]
    stripe = _mixture_row("", 0.8, float("nan"), wraps=1.0, xi=4.0)
    out = {c.claim.split(":")[0]: c for c in
           _checks(rows, stripe, "Delta", (2.5, 0.2), 1.0, +1, +1, None, 400)}
    hlt = next(c for k, c in out.items() if "HLT droplet" in k)
    assert hlt.holds is None and "no droplet" in hlt.detail  # NaN R_HLT never passes
    droplet = _mixture_row("", 0.8, 7.2, wraps=0.0, xi=4.5)
    big = [_mixture_row(0.1, 0.01, 3.4), _mixture_row(0.4, 0.03, 3.6)]
    checks = _checks(big, droplet, "Delta", (2.5, 0.2), 1.0, +1, +1, None, 400)
    by = {c.claim: c.holds for c in checks}
    assert by["mixtures stay micro-demixed: R < 2.5 +- 0.2 at every Delta"] is False
    assert next(h for k, h in by.items() if k.startswith("the HLT droplet's radius")) is None
    small = _mixture_row("", 0.8, 5.0, wraps=0.0, xi=4.5)  # 5.0 is far from 0.9 x 7.98
    by = {c.claim: c.holds for c in _checks(rows, small, "Delta", (2.5, 0.2), 1.0, +1, +1,
                                            None, 400)}
    assert next(h for k, h in by.items() if k.startswith("the HLT droplet's radius")) is False


def test_xi_ratio_is_undecided_when_the_hlt_droplet_gives_only_liquid_structure():
    from vertexmix.studies.shape_mixtures import _checks

    claim = "xi / xi_HLT < 0.2 at every Delta"
    rows = [_mixture_row(0.1, 0.01, 1.2, xi=1.1), _mixture_row(0.4, 0.03, 1.6, xi=1.2)]
    liquid = _mixture_row("", 0.8, 4.0, wraps=0.0, xi=1.15)  # a droplet, but xi ~ liquid's
    for r in rows:
        r["xi_over_xi_hlt"] = r["xi"] / liquid["xi"]
    c = next(c for c in _checks(rows, liquid, "Delta", (2.5, 0.2), 0.2, +1, +1, None, 100)
             if c.claim == claim)
    assert c.holds is None and "not resolved above the liquid structure" in c.detail
    droplet = _mixture_row("", 0.8, 7.2, wraps=0.0, xi=4.5)
    for r in rows:
        r["xi_over_xi_hlt"] = r["xi"] / droplet["xi"]
    c = next(c for c in _checks(rows, droplet, "Delta", (2.5, 0.2), 0.2, +1, +1, None, 400)
             if c.claim == claim)
    assert c.holds is False  # 0.24 and 0.27 +- 0.02 against the bound 0.2: it can fail


def test_components_t_half_never_drops_a_point_silently():
    from vertexmix.studies import components

    def row(d, th, why=""):
        return {"delta": d, "log10_ratio_type2_type1": 0.3, "log10_ratio_sem": 0.05,
                "d_eff": 0.03, "d_eff_sem": 0.002, "t_half_over_tau_s0": th,
                "t_half_sem": 0.05 * th if th == th else th, "t_half_undefined": why}

    nan = float("nan")
    rows = [row(0.1, 1.0), row(0.2, 2.0), row(0.3, 4.0), row(0.4, nan, "plateau <= 0")]
    fluid, stays, grows = components.checks(rows)
    assert fluid.holds is True and stays.holds is True and grows.holds is True
    assert "Delta = 0.4: plateau <= 0" in grows.detail
    cv = {"time": np.arange(5.0), "dp_excess.mean": np.array([0.02, 0.02, 0.02, 0.02, 0.02]),
          "dp_excess.sem": np.full(5, 0.001)}
    th, se, why = components.half_time_with_error(cv)
    assert np.isnan(th) and "first frame" in why  # log(0) is not taken, it is named
    cv["dp_excess.mean"] = np.array([0.0, 0.01, 0.02, 0.02, 0.02])
    th, se, why = components.half_time_with_error(cv)
    assert th == pytest.approx(1.0) and se > 0 and why == ""


# ---------------------------------------------------------------- beyond the paper
def test_reproduce_list_marks_the_studies_beyond_the_paper(capsys):
    assert main(["reproduce", "--list", "--json"]) == 0
    listed = {r["name"]: r["beyond_the_paper"] for r in json.loads(capsys.readouterr().out)}
    assert listed["spv-jamming"] is True and listed["deff-map"] is False
    assert {n for n, b in listed.items() if b} == set(studies.BEYOND)
    assert main(["reproduce", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert any(line.split()[:2] == ["spv-jamming", "beyond"] for line in lines)
    assert any(line.split()[:2] == ["four-cell", "paper"] for line in lines)
    assert main(["reproduce"]) == 2
    assert "name a study or give --list" in capsys.readouterr().err


def test_spv_jamming_tiny_run_measures_diffusion_and_shape(root):
    v = run("spv-jamming", root)
    table = rows(root, "spv-jamming", "deff_q_vs_p0")
    assert len(table) == 4 and {r["n_tissues"] for r in table} == {"2"}
    fluid = [float(r["d_eff"]) for r in table if r["p0"] == "3.9"]
    solid = [float(r["d_eff"]) for r in table if r["p0"] == "3.6"]
    assert min(fluid) > 10 * max(solid)  # p0 = 3.9 is fluid, 3.6 is not, at both v0
    q = {(r["v0"], r["p0"]): float(r["q"]) for r in table}
    assert abs(q["0.1", "3.9"] - 3.9) < 0.02 and q["0.1", "3.6"] > 3.7  # q = p0 only above
    assert len(v["checks"]) == 4


def test_spv_jamming_crossing_and_checks_can_fail():
    from vertexmix.studies import spv_jamming as sj

    p0 = [3.6, 3.7, 3.8, 3.9]
    ps, qs = sj.crossing(p0, [-1e-5, 1e-4, 1e-2, 0.1], [3.8, 3.81, 3.83, 3.9])
    assert ps == pytest.approx(3.75) and qs == pytest.approx(3.82)  # halfway in log10
    assert np.isnan(sj.crossing(p0, [1e-2] * 4, p0)[0])  # fluid everywhere: no crossing
    assert sj.grid_error(p0, 3.75) == pytest.approx(0.1 / np.sqrt(12))
    assert sj.grid_error(p0, 3.75, [3.8, 3.81, 3.83, 3.9]) == pytest.approx(0.02 / np.sqrt(12))
    assert np.isnan(sj.grid_error(p0, 3.95))
    params = {"n_cells": 100, "tissues": 6, "v0": [0.05, 0.2], "p0": p0}

    def crossings(star_lo, star_hi, q):
        rng = np.random.default_rng(0)
        return [{"v0": v0, "tissue": r, "p0_star": s + 0.002 * rng.normal(),
                 "q_star": q + 0.002 * rng.normal()}
                for v0, s in ((0.05, star_lo), (0.2, star_hi)) for r in range(6)]

    table = [{"v0": v0, "p0": x, "q": max(3.81, x + 0.05 * (x == 3.9)), "q_sem": 0.001,
              "d_eff": 0.1, "d_eff_sem": 0.01} for v0 in (0.05, 0.2) for x in p0]
    far, q_ok, falls, fluid = sj.checks(table, crossings(3.62, 3.55, 3.81), params)
    assert far.holds is False and "3.81" in far.detail  # 0.19 from 3.81, grid error 0.029
    assert q_ok.holds is None and falls.holds is True and fluid.holds is False
    near, q_off, rises, _ = sj.checks(table, crossings(3.80, 3.85, 3.70), params)
    assert near.holds is None and q_off.holds is False and rises.holds is False


def test_spv_shape_mixture_tiny_run_reports_every_delta(root):
    v = run("spv-shape-mixture", root)
    table = rows(root, "spv-shape-mixture", "dp_final_vs_delta")
    assert [float(r["delta"]) for r in table] == [0.0, 0.4]
    assert all(r["n_runs"] == "2" and float(r["d_eff"]) > 0 for r in table)
    # 12:13 of N = 25 at random: 2 (12 * 11 + 13 * 12) / (25 * 24) - 1 = -0.04
    assert all(float(r["dp_random"]) == pytest.approx(-0.04) for r in table)
    assert len(rows(root, "spv-shape-mixture", "curves")) == 2 * 12
    assert [c["claim"].split(" ")[0] for c in v["checks"]] == ["the", "micro-demixing", "DP_f"]
    assert "Delta = 0.4" in v["checks"][1]["claim"]  # the non-zero disparity nearest 0.2


def test_spv_shape_mixture_checks_hold_fail_or_stay_undecided():
    from vertexmix.studies import spv_shape_mixture as sm

    p = {"n_cells": 100, "replicas": 10}

    def row(d, ex, de=0.05):
        return {"delta": d, "dp_excess": ex, "dp_excess_sem": 0.005, "dp_random": -0.0101,
                "d_eff": de, "d_eff_sem": 0.002}

    fluid, micro, rises = sm.checks([row(0.0, 0.0), row(0.2, 0.04), row(0.4, 0.08)],
                                    [0.08 + 0.01 * k for k in range(-5, 5)], p)
    assert (fluid.holds, micro.holds, rises.holds) == (True, True, True)
    assert "Delta = 0.2" in micro.claim
    fluid, micro, rises = sm.checks([row(0.0, 0.0, 0.004), row(0.2, -0.03)],
                                    [-0.03 + 0.01 * k for k in range(-5, 5)], p)
    assert (fluid.holds, micro.holds, rises.holds) == (False, False, False)
    _, micro, rises = sm.checks([row(0.0, 0.0), row(0.2, 0.005)], [0.0, 0.01, -0.01], p)
    assert micro.holds is None and rises.holds is None


def _tension_row(mixture, state, k, het, hom, converged=True):
    return {"mixture": mixture, "state": state, "realization": k, "converged": converged,
            "n_heterotypic": 100, "mean_heterotypic": het, "mean_homotypic": hom,
            "mean_homotypic_type0": hom + 0.01, "mean_homotypic_type1": hom - 0.01}


def test_tension_maps_verdict_takes_the_error_over_tilings():
    from vertexmix.studies import tension_maps as tm

    # hom - het per tiling: shape/sorted 0.020 +- 0.0004 (holds beyond the 3.31 SE of
    # 3 dof), shape/mixed -0.020 (fails), area/sorted +0.01, -0.01, +0.03, 0.0 (mean 0.0075
    # +- 0.0085 over tilings: undecided), area/mixed one converged tiling (no error)
    rows = [_tension_row("shape", "sorted", k, 0.10, 0.12 + 0.0004 * (-1) ** k) for k in range(4)]
    rows += [_tension_row("shape", "mixed", k, 0.12 + 0.0004 * (-1) ** k, 0.10) for k in range(4)]
    rows += [_tension_row("area", "sorted", k, 0.10, 0.10 + d)
             for k, d in enumerate([0.01, -0.01, 0.03, 0.0])]
    rows += [_tension_row("area", "mixed", 0, 0.10, 0.5),
             _tension_row("area", "mixed", 1, 5.0, 0.1, converged=False)]
    s_sorted, s_mixed, a_sorted, a_mixed = tm.checks(rows, 400)
    assert (s_sorted.holds, s_mixed.holds, a_sorted.holds, a_mixed.holds) == \
        (True, False, None, None)
    assert "3.31" not in s_sorted.detail  # decided: no threshold text
    assert "3.31 SE (Student t, 3 dof)" in a_sorted.detail and "tilings, N = 400" in a_sorted.detail
    assert "0.0075 +- 0.0085" in a_sorted.detail
    # the unconverged tiling (het 5.0) is left out and counted; one tiling gives no error
    assert "1 converged minima of 2" in a_mixed.detail
    assert "needs at least 2 tilings" in a_mixed.detail
    none = tm.checks([_tension_row("shape", "sorted", 0, 0.1, 0.2, converged=False)], 400)
    assert none[0].holds is None and "no converged minimum (of 1)" in none[0].detail
    assert all(c.detail == "no converged minimum (of 0)" for c in none[1:])


def test_tension_maps_tiny_run_judges_over_its_tilings(tmp_path):
    import dataclasses

    from vertexmix.studies import tension_maps as tm

    assert tm.QUICK["realizations"] >= 3 and tm.PAPER["realizations"] >= 3
    two = dataclasses.replace(tm.STUDY, scales={**tm.STUDY.scales,
                                                "tiny": {**tm.TINY, "realizations": 2}})
    v = studies.run_study(two, "tiny", tmp_path, workers=1)
    table = rows(tmp_path, "tension-maps", "tension_summary")
    assert len(table) == 8 and {r["realization"] for r in table} == {"0", "1"}
    mixed = [c for c in v["checks"] if c["claim"].startswith("shape, mixed")][0]
    # both mixed minima converge at N = 36: an error over 2 tilings, 1 degree of freedom
    assert "2 converged minima of 2" in mixed["detail"]
    assert "over tilings" in mixed["detail"] and "(Student t, 1 dof)" in mixed["detail"]


def test_active_studies_tiny_runs_use_per_type_v0(root):
    run("differential-motility", root)
    table = rows(root, "differential-motility", "dp_and_deff_vs_ratio")
    assert [(float(r["v0_slow"]), float(r["v0_fast"])) for r in table] == [(0.05, 0.05),
                                                                           (0.05, 0.2)]
    assert all(float(r["d_eff_slow"]) > 0 and float(r["d_eff_fast"]) > 0 for r in table)
    v = run("activity-demixing", root)
    table = rows(root, "activity-demixing", "dp_final_vs_v0")
    assert [float(r["active_temperature"]) for r in table] == [0.0, pytest.approx(0.02)]
    assert "T_a = v0^2 / (2 D_r mu)" in v["notes"][-1]


def test_active_study_checks_hold_fail_or_stay_undecided():
    from vertexmix.studies import activity_demixing as ad
    from vertexmix.studies import differential_motility as dm

    def mot(r, ex, lr):
        return {"ratio": r, "dp_excess": ex, "dp_excess_sem": 0.005, "d_eff_fast": 0.1,
                "d_eff_fast_sem": 0.01, "d_eff_slow": 0.05, "d_eff_slow_sem": 0.01,
                "log10_fast_over_slow": lr, "log10_fast_over_slow_sem": 0.02}

    scale = verdicts.Scale(100, 10)
    faster, demixes, control = dm.checks([mot(1, 0.0, 0.0), mot(2, 0.05, 0.1),
                                          mot(4, 0.1, 0.3)], scale)
    assert (faster.holds, demixes.holds, control.holds) == (True, True, None)
    faster, demixes, control = dm.checks([mot(1, 0.05, 0.0), mot(4, -0.05, -0.3)], scale)
    assert (faster.holds, demixes.holds, control.holds) == (False, False, False)

    def act(v, ex):
        return {"v0": v, "dp_excess": ex, "dp_excess_sem": 0.005}

    falls, vanished = ad.checks([act(0.0, 0.08), act(0.1, 0.04), act(0.2, 0.001)], scale)
    assert falls.holds is True and vanished.holds is None  # vanished: never "holds"
    falls, vanished = ad.checks([act(0.0, 0.02), act(0.2, 0.08)], scale)
    assert falls.holds is False and vanished.holds is False
    assert ad.active_temperature(0.1, 1.0) == pytest.approx(0.005)


def test_tension_maps_counts_a_failed_minimization_and_leaves_it_out(tmp_path, monkeypatch):
    from vertexmix.base.errors import SimulationError
    from vertexmix.landscape import minimize as fire

    real, calls = fire.minimize, []

    def failing_first(tissue, model, settings=None, **kw):
        if settings is None:  # the annealing's own pre-minimization
            return real(tissue, model, **kw)
        calls.append(1)
        if len(calls) == 1:  # the shape mixture's sorted state
            raise SimulationError("minimize: two vertices met")
        if len(calls) == 4:  # the area mixture's mixed state
            raise SimulationError("minimize: cell 3 inverted")
        return real(tissue, model, settings)

    monkeypatch.setattr(fire, "minimize", failing_first)
    v = studies.run_study(studies.get("tension-maps"), "tiny", tmp_path, workers=1)
    table = rows(tmp_path, "tension-maps", "tension_summary")
    assert [r["failed"].split(":")[0] for r in table] == \
        ["SimulationError", "", "", "SimulationError"]
    by_claim = {c["claim"].split(":")[0]: c for c in v["checks"]}
    assert by_claim["shape, sorted"]["detail"] == "no converged minimum (of 1)"
    assert by_claim["area, mixed"]["detail"] == "no converged minimum (of 1)"
    note = [n for n in v["notes"] if "FIRE minima converged" in n][0]
    assert "2 failed numerically" in note and "shape sorted tiling 0: SimulationError" in note
    assert (tmp_path / "tension-maps" / "tension_shape.png").stat().st_size > 0


def test_area_against_shape_takes_the_degrees_of_freedom_of_both_errors():
    from vertexmix.studies.area_mixtures import smaller_than_shape, welch_dof

    assert welch_dof(0.01, 4, 0.01, 4) == pytest.approx(6.0)  # equal errors: n1 + n2 - 2
    assert welch_dof(0.001, 50, 0.03, 2) == pytest.approx(1.0, abs=0.01)  # the 2 runs rule
    assert math.isnan(welch_dof(0.01, 4, float("nan"), 2))
    # 4 area runs with a small error, 2 shape runs with a large one: 0.1 / 0.0202 = 5 SE,
    # beyond the 3.31 of the area runs' 3 dof, but the combined error has about 1 dof
    c = smaller_than_shape([(0.0, 0.003, 4)], [2.5], (0.1, 0.02, 2), 0.4,
                           verdicts.Scale(100, 4))
    assert c.holds is None and "(Student t, 1.0" in c.detail and "(2 runs)" in c.detail
    c = smaller_than_shape([(0.0, 0.003, 4)], [2.5], (0.1, 0.003, 20), 0.4,
                           verdicts.Scale(100, 4))
    assert c.holds is True


def test_sorted_vs_mixed_degrees_of_freedom_are_those_of_the_tilings_used():
    from vertexmix.studies.sorted_vs_mixed import _checks

    # 3 tilings, of which 2 kept both minima: an error over 2 tilings has 1 dof (14.0 SE),
    # not the 2 dof (4.53 SE) of the 3 tilings run; the ratio lies 6 SE below 1
    rows = [_svm_row(x, 0.9 - x, 1.0, n=400, k=3, se=0.1) for x in (0.03, 0.06, 0.09, 0.12)]
    for r in rows:
        r["ratio_of_means"], r["diff_mean"] = 0.4, -0.6
    larger, grows = _checks(rows, "delta", "Delta")
    assert larger.holds is False  # 6 SE, beyond 4.53 (2 dof)
    rows[-1]["n_used"] = 2
    larger, grows = _checks(rows, "delta", "Delta")
    assert larger.holds is None and "14 SE (Student t, 1 dof)" in larger.detail
    assert "over 2 tilings" in larger.detail and "(Student t, 1 dof)" in grows.detail


def test_t1_barrier_growth_leaves_out_points_whose_error_is_rounding():
    from vertexmix.studies.t1_barriers import _checks

    area = [_t1_area(3.85, 2.5, 0.001, 0.0001)]
    # s_av 3.79: barriers 0.01, 0.02, 0.03 (+- 0.001, 10 tissues) rise clearly; at 3.88 the
    # barriers vanish (1e-23 +- 1e-23), falling with Delta: with weights 1/SE^2 they alone
    # would decide the slope
    shape = [dict(_t1_row(3.79, d, 0.0, 0.001), eb_plus=e, eb_minus=e)
             for d, e in ((0.04, 0.01), (0.08, 0.02), (0.12, 0.03))]
    shape += [dict(_t1_row(3.88, d, 0.0, 1e-23), eb_plus=e, eb_minus=e)
              for d, e in ((0.04, 3e-23), (0.08, 2e-23), (0.12, 1e-23))]
    grows = next(c for c in _checks(shape, area, None, 80) if c.claim.startswith("barriers"))
    assert grows.holds is True
    assert "3 of 6 points left out" in grows.detail and "s_av 3.88, Delta 0.04" in grows.detail
    falling = [dict(r, eb_plus=0.04 - r["eb_plus"], eb_minus=0.04 - r["eb_minus"])
               for r in shape[:3]] + shape[3:]
    grows = next(c for c in _checks(falling, area, None, 80) if c.claim.startswith("barriers"))
    assert grows.holds is False
    grows = next(c for c in _checks(shape[3:], area, None, 80) if c.claim.startswith("barriers"))
    assert grows.holds is None and "fewer than 2 Deltas left" in grows.detail
