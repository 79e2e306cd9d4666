"""Sorted-vs-mixed energies and the minimize / barrier / tension commands."""

import json

import numpy as np
import pytest

from vertexmix.cli import main
from vertexmix.engine.model import VertexModel
from vertexmix.landscape.anneal import Anneal
from vertexmix.landscape.sorted_mixed import LANDSCAPE_FIRE, ratio_vs_delta, sorted_vs_mixed
from vertexmix.plot.landscape import plot_ratios


def test_sorted_vs_mixed_identical_types_give_ratio_one(tmp_path):
    quick = Anneal(time=20.0)
    s = sorted_vs_mixed(VertexModel.bidisperse(3.8, 0.0, ka=1.0), 36, 2, seed=1,
                        anneal=quick).summary()
    assert s["ratio_of_means"] == 1.0 and s["diff_mean"] == 0.0 and s["realizations"] == 2
    assert s["converged_fraction"] == 1.0 and s["anneal_time"] == 20.0
    assert s["anneal_dt"] == 0.01 and s["dp_sorted_mean"] > 0.4  # 36 cells: DP 0.5 sorted
    rows = ratio_vs_delta([0.0, 0.3], ka=1.0, n_cells=36, n_realizations=3, seed=1,
                          anneal=quick)
    assert rows[1]["delta"] == 0.3 and np.isfinite(rows[1]["ratio_of_means_se"])
    assert rows[1]["diff_mean"] == pytest.approx(rows[1]["e_sorted_mean"]
                                                 - rows[1]["e_mixed_mean"])
    plot_ratios(rows, tmp_path / "r.png", key="delta")
    assert (tmp_path / "r.png").stat().st_size > 1000
    capped = sorted_vs_mixed(VertexModel.bidisperse(3.8, 0.3, ka=1.0), 36, 2, seed=1,
                             anneal=quick, fire=LANDSCAPE_FIRE.replace(max_steps=20)).summary()
    assert capped["n_used"] == 0 and capped["converged"] == 0  # excluded, and counted
    assert np.isnan(capped["ratio_of_means"]) and capped["n_stalled"] == 0
    # ... but in the numbers over every tiling, with the energies where FIRE stopped
    assert capped["n_all"] == 2 and np.isfinite(capped["ratio_of_means_all"])
    loose = LANDSCAPE_FIRE.replace(max_steps=1000, stall_de=1.0, stall_force=1.0)
    stalled = sorted_vs_mixed(VertexModel.bidisperse(3.8, 0.3, ka=1.0), 36, 2, seed=1,
                              anneal=quick, fire=loose).summary()
    assert stalled["n_stalled"] == stalled["converged"] == 4  # every one stalled, counted


def _run(capsys, *argv):
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # a usage error from the argument parser
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def test_minimize_command(capsys, tmp_path):
    rc, out, _ = _run(capsys, "minimize", "--cells", "36", "--s0", "3.7", "--tol", "1e-12",
                      "--json", "--png", str(tmp_path / "m.png"))
    assert rc == 0
    d = json.loads(out)
    for key in ("energy", "energy_per_cell", "mean_shape_index", "max_force", "converged",
                "steps"):
        assert key in d
    assert d["converged"] is True and d["max_force"] < 1e-12
    assert d["stalled"] is False and d["tol_applied"] >= 1e-12
    assert d["energy_per_cell"] == pytest.approx(d["energy"] / 36)
    assert (tmp_path / "m.png").exists()


def test_minimize_from_frame(capsys, tmp_path):
    rc, _, _ = _run(capsys, "run", "--out", str(tmp_path / "r"), "--cells", "25",
                    "--steps", "20", "--write-every", "10", "--s0", "3.7", "--no-progress",
                    "--json")
    assert rc == 0
    rc, out, _ = _run(capsys, "minimize", "--frame", f"{tmp_path / 'r' / 'trajectory.h5'}:-1",
                      "--json", "--tol", "1e-11")
    assert rc == 0 and json.loads(out)["converged"] is True
    rc, _, err = _run(capsys, "minimize", "--frame", "nothing.h5:0", "--json")
    assert rc == 2 and "nothing.h5" in err


def test_barrier_commands(capsys, tmp_path):
    rc, out, _ = _run(capsys, "barrier", "four-cell", "--s0", "3.75", "--n-steps", "10",
                      "--json", "--png", str(tmp_path / "f.png"))
    d = json.loads(out)
    assert rc == 0 and d["barrier"] > 1e-3 and len(d["profile"]["length"]) == 11
    # Ka = 1000: the rounding floor (1.4e-11) is the applied tolerance
    assert d["tol_applied"] > 1e-11 and d["stalled"] is (d["max_force"] >= d["tol_applied"])
    rc, out, _ = _run(capsys, "barrier", "four-cell", "--s0-pair", "3.9", "--s0-other", "3.7",
                      "--a0-ratio", "1.5", "--n-steps", "8", "--json")
    assert rc == 0 and np.isfinite(json.loads(out)["barrier"])
    rc, out, _ = _run(capsys, "barrier", "tissue", "--cells", "30", "--ka", "10", "--s0",
                      "3.75", "--edge", "3", "--n-steps", "6", "--json")
    d = json.loads(out)
    assert rc == 0 and "barrier" in d and len(d["profile"]["energy_minus_e0"]) == 7
    assert d["tol_applied"] >= 1e-13 and d["stalled"] is (d["converged"] and
                                                          d["max_force"] >= d["tol_applied"])
    rc, out, _ = _run(capsys, "barrier", "tissue", "--cells", "30", "--ka", "10", "--s0",
                      "3.75", "--delta", "0.1", "--class", "01|01", "--samples", "2",
                      "--n-steps", "5", "--json")
    d = json.loads(out)
    assert rc == 0 and d["n_edges"] == 2 and d["class"] == "01|01"
    assert 0 <= d["n_stalled"] <= d["n_converged"] and d["tol_applied"] >= 1e-13


def test_barrier_bad_input(capsys):
    rc, _, err = _run(capsys, "barrier", "tissue", "--cells", "30", "--edge", "100000")
    assert rc == 2 and "does not exist" in err
    rc, _, err = _run(capsys, "barrier", "tissue", "--cells", "30", "--class", "0|1")
    assert rc == 2 and "unknown edge class" in err
    rc, _, err = _run(capsys, "barrier", "four-cell", "--s0-pair", "3.8")
    assert rc == 2 and "--s0-other" in err


@pytest.mark.parametrize("argv, culprit", [
    (["barrier", "tissue", "--class", "00|01", "--fraction", "0.3"], "--fraction"),
    (["barrier", "tissue", "--class", "00|01", "--types", "sorted"], "--types"),
    (["barrier", "four-cell", "--map-s0", "3.7:3.9:3", "--s0", "3.8"], "--s0"),
    (["barrier", "four-cell", "--map-area", "1:2:3", "--s0-pair", "3.8"], "--s0-pair"),
    (["barrier", "four-cell", "--map-s0", "3.7:3.9:100000"], "100000"),
    (["barrier", "four-cell", "--map-s0", "3.7:3.9:3", "--map-area", "1:2:3"], "map-area"),
    (["barrier", "tissue", "--class", "00|01", "--samples", "inf"], "--samples"),
    (["barrier", "tissue", "--edge", "1", "--n-steps", "1e400"], "--n-steps"),
    (["barrier", "four-cell", "--s0", "3.8", "--n-steps", "nan"], "--n-steps"),
    (["barrier", "four-cell", "--s0", "3.8", "--n-steps", "100000000"], "--n-steps"),
    (["barrier", "tissue", "--class", "00|01", "--workers", "0"], "--workers"),
    (["minimize", "--max-steps", "inf"], "--max-steps"),
    (["minimize", "--cells", "1e400"], "cells"),
    (["tension", "--seed", "nan"], "seed"),
    (["minimize", "--anneal", "1e30", "--cells", "30"], "anneal"),
    (["minimize", "--anneal", "-1"], "anneal"),
])
def test_landscape_commands_refuse_bad_input_in_one_line(capsys, tmp_path, argv, culprit):
    png = tmp_path / "x.png"
    rc, out, err = _run(capsys, *argv, "--png", str(png))
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("vertexmix: error:") and culprit in err
    assert not png.exists()


@pytest.mark.parametrize("command", [["minimize"], ["barrier", "tissue", "--edge", "1"],
                                     ["tension"]])
def test_frame_past_the_end_names_the_frame_and_file(capsys, tmp_path, command):
    rc, _, _ = _run(capsys, "run", "--out", str(tmp_path / "r"), "--cells", "25",
                    "--steps", "20", "--write-every", "10", "--no-progress", "--json")
    traj = tmp_path / "r" / "trajectory.h5"
    rc, out, err = _run(capsys, *command, "--frame", f"{traj}:999")
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "999" in err and str(traj) in err and "3 frames" in err


def test_tension_command(capsys, tmp_path):
    rc, out, _ = _run(capsys, "tension", "--cells", "36", "--delta", "0.4", "--ka", "10",
                      "--both", "--json", "--png", str(tmp_path / "t.png"))
    d = json.loads(out)
    assert rc == 0 and set(d) == {"sorted", "mixed"}
    assert d["mixed"]["n_heterotypic"] > d["sorted"]["n_heterotypic"]
    assert (tmp_path / "t.png").stat().st_size > 1000


def test_ratio_plot_leaves_out_points_without_a_ratio():
    rows = [{"n_cells": 100, "delta": d, "ratio_of_means": q, "ratio_of_means_se": 0.1,
             "e_mixed_mean": em} for d, q, em in ((0.0, 6e15, 1e-21), (0.1, 1.2, 0.01),
                                                  (0.2, 1.3, 0.02))]
    ax = plot_ratios(rows, key="delta", no_ratio_below=1e-12)
    (line,) = ax.get_lines()[:1]
    assert list(line.get_xdata()) == [0.1, 0.2]
    assert "no ratio" in ax.get_title() and "N = 100: 0" in ax.get_title()
    assert ax.get_xlim()[0] < 0.0  # the axis still spans the point left out
