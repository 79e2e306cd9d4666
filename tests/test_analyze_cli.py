"""``vertexmix analyze``, the live analyser and the streamed trajectory analysis."""

import csv
import json

import numpy as np
import pytest

import vertexmix as vm
from vertexmix.analysis import demixing_parameter
from vertexmix.analysis.live import LiveAnalyzer
from vertexmix.analysis.trajectory import analyze_trajectory, summarize
from vertexmix.cli import main
from vertexmix.io import Trajectory, TrajectoryWriter

KEYS = ("dp_final", "dp_final_sem", "cluster_radius", "xi", "d_eff", "d_eff_by_type", "t_half")


def _run(path, seed, steps=3000):
    tissue = vm.assign_types(vm.random_tissue(64, seed=seed), "random", seed=seed)
    model = vm.VertexModel.bidisperse(3.85, 0.4)
    sim = vm.Simulation(tissue, model, vm.Brownian(dt=0.01, temperature=0.01), seed=seed)
    writer = TrajectoryWriter(path, 100, sim)
    live = LiveAnalyzer(writer, 50)
    sim.operations += [live, writer]
    sim.run(steps)
    writer.close()
    return sim


@pytest.fixture(scope="module")
def trajs(tmp_path_factory):
    d = tmp_path_factory.mktemp("traj")
    paths = [d / "a.h5", d / "b.h5"]
    for seed, p in enumerate(paths, start=1):
        _run(p, seed)
    return paths


def test_live_series_match_streamed_analysis(trajs):
    with Trajectory(trajs[0]) as tr:
        steps, dp = tr.series("dp")
        assert steps.tolist() == list(range(0, 3001, 50))
        _, radius = tr.series("cluster_radius")
        assert radius.shape == (61, 2)
        last = tr.tissue(-1)
        assert dp[-1] == pytest.approx(demixing_parameter(last.cell_types,
                                                          last.cell_neighbor_pairs()))
    res = analyze_trajectory(trajs[0])
    assert res.dp[-1] == pytest.approx(dp[-1])
    assert np.allclose(res.dp, dp[::2])
    assert res.times[-1] == pytest.approx(30.0)


def test_live_analyzer_in_memory():
    sim = vm.Simulation(vm.assign_types(vm.random_tissue(36, seed=4), "random", seed=4),
                        vm.VertexModel.bidisperse(3.85, 0.2), vm.Brownian(dt=0.01), seed=4)
    live = LiveAnalyzer(None, 10, store_centroids=True)
    sim.operations.append(live)
    sim.run(30)
    steps, dp = live.values("dp")
    assert steps.tolist() == [0, 10, 20, 30] and dp.shape == (4,)
    assert live.values("centroids")[1].shape == (4, 36, 2)
    with pytest.raises(vm.ConfigError, match="period"):
        LiveAnalyzer(None, 0)


def test_analyze_ensemble_outputs(trajs, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["analyze", *map(str, trajs), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in KEYS:
        assert key in summary
    assert summary["n_runs"] == 2 and summary["n_frames"] == 31
    assert isinstance(summary["dp_final"], float) and summary["dp_final_sem"] > 0
    assert set(summary["d_eff_by_type"]) == {"0", "1"}
    assert summary["cluster_radius_type"] in (0, 1)
    assert json.loads((out / "summary.json").read_text())["dp_final"] == summary["dp_final"]
    one = summarize([analyze_trajectory(p) for p in trajs])
    assert one["dp_final"] == pytest.approx(summary["dp_final"])
    with open(out / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 31 and float(rows[-1]["time"]) == pytest.approx(30.0)
    mean_last = np.mean([analyze_trajectory(p).dp[-1] for p in trajs])
    assert float(rows[-1]["dp"]) == pytest.approx(mean_last)
    assert float(rows[-1]["dp_sem"]) > 0
    with open(out / "gr.csv") as f:
        header = f.readline().strip().split(",")
    assert header[:3] == ["r", "g_00", "g_00_err"] and "g_all" in header
    for name in ("dp.png", "cluster_radius.png", "gr.png", "msd.png", "snapshot.png", "msd.csv"):
        assert (out / name).stat().st_size > 1000
    assert not list(out.glob(".*.tmp"))


def test_analyze_bad_input(trajs, tmp_path, capsys):
    empty = tmp_path / "empty.h5"
    sim = vm.Simulation(vm.random_tissue(16, seed=1), vm.VertexModel.bidisperse(3.85, 0.0),
                        seed=1)
    TrajectoryWriter(empty, 10, sim).close()
    assert main(["analyze", str(empty), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "empty.h5" in err and "no frames" in err
    assert main(["analyze", str(tmp_path / "missing.h5"), "--out", str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["analyze", str(trajs[0]), "--out", str(tmp_path / "o"),
                 "--plateau-fraction", "0"]) == 2
    assert "--plateau-fraction" in capsys.readouterr().err
    assert not (tmp_path / "o" / "summary.json").exists()
