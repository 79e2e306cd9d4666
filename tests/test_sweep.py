"""Sweeps: validation, local and Dask execution, interruption and rerun, aggregation."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vertexmix import sweep
from vertexmix.cli import main
from vertexmix.errors import ConfigError

SWEEP = """
[base]
tissue = {{ cells = 36 }}
model = {{ s0 = 3.85 }}
dynamics = {{ dt = 0.005 }}
run = {{ steps = {steps}, write_every = 100, checkpoint_every = 200 }}
[grid]
"model.delta" = [0.0, 0.3]
"model.ka" = [5.0, 10.0]
[sweep]
replicas = 2
seed = 3
analyses = {analyses}
"""


def sweep_file(tmp_path, steps=400, analyses='["demixing"]'):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP.format(steps=steps, analyses=analyses))
    return path


def physics(out):
    """Every run's result without what depends on the machine (timings, paths)."""
    results = {}
    for path in sorted(Path(out, "runs").glob("*/result.json")):
        r = json.loads(path.read_text())
        r["summary"].pop("steps_per_second")
        r.get("analysis", {}).pop("files", None)
        results[r["run_id"]] = r
    return results


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ref")
    spec = sweep.load(sweep_file(tmp))
    manifest = sweep.execute(spec, tmp / "out", workers=2)
    assert sweep.status_counts(manifest) == {"done": 8}
    return physics(tmp / "out")


def test_a_local_sweep_runs_every_point_and_skips_them_on_rerun(tmp_path, reference, capsys):
    assert len(reference) == 8
    seeds = {(r["replica"], r["seed"]) for r in reference.values()}
    assert len(seeds) == 2  # replica k has the same seed at every point
    out = tmp_path / "out"
    spec = sweep_file(tmp_path)
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ran"] == 8
    assert physics(out) == reference
    assert main(["sweep", str(spec), "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ran"] == 0
    assert main(["sweep", "collect", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["points"] == 4
    lines = (out / "collected" / "runs.csv").read_text().splitlines()
    assert len(lines) == 9 and "model.delta" in lines[0] and "dp_final" in lines[0]
    assert len(list((out / "collected" / "curves").glob("*.csv"))) == 4
    assert main(["sweep", "status", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["done"] == 8


def test_a_killed_sweep_rerun_gives_the_same_results(tmp_path, reference):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vertexmix.cli", "sweep", str(sweep_file(tmp_path)),
           "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while len(list(out.glob("runs/*/result.json"))) < 2 and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(list(out.glob("runs/*/result.json")))
    assert 2 <= done_before < 8
    manifest = sweep.execute(sweep.load(sweep_file(tmp_path)), out, workers=2)
    assert len(manifest["todo"]) == 8 - done_before
    assert physics(out) == reference


def test_a_sweep_through_a_dask_cluster_survives_a_killed_worker(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        out = tmp_path / "out"
        spec = sweep.load(sweep_file(tmp_path, steps=2000))
        import threading

        def kill_one_worker():
            deadline = time.time() + 120
            while not list(out.glob("runs/*/trajectory.h5")) and time.time() < deadline:
                time.sleep(0.02)
            os.kill(pids[0], signal.SIGKILL)

        killer = threading.Thread(target=kill_one_worker)
        killer.start()
        sweep.execute(spec, out, scheduler=cluster.scheduler_address)
        killer.join()
        sweep.execute(spec, out, scheduler=cluster.scheduler_address)
    results = physics(out)
    assert len(results) == 8
    assert sweep.status_counts(sweep.load_manifest(out)) == {"done": 8}
    # same runs as a local sweep of the same file
    local = tmp_path / "local"
    sweep.execute(spec, local, workers=2)
    assert results == physics(local)


@pytest.mark.parametrize("text,field", [
    ('[base]\n[grid]\n"model.kk" = [1.0]\n', "model.kk"),
    ('[base]\n[grid]\n"model.ka" = []\n', "model.ka"),
    ('[base]\n', "nothing to run"),
    ('[grid]\n"model.ka" = [1.0]\n[sweep]\nreplicas = -2\n', "replicas"),
    ('[grid]\n"model.ka" = [-1.0]\n', "model.ka"),
])
def test_bad_sweep_files_are_refused_before_anything_runs(tmp_path, capsys, text, field):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert field in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    with pytest.raises(ConfigError):
        sweep.load(path)


def test_failed_runs_are_recorded_and_retried_on_request(tmp_path, capsys):
    path = tmp_path / "unstable.toml"
    path.write_text('[base]\ntissue = { cells = 36 }\nmodel = { ka = 100.0, delta = 0.4 }\n'
                    'dynamics = { dt = 0.05 }\nrun = { steps = 3000 }\n'
                    '[grid]\n"model.s0" = [3.85]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--json"]) == 1
    capsys.readouterr()
    assert main(["sweep", "status", str(out), "--json"]) == 0
    status = json.loads(capsys.readouterr().out)
    assert status["failed"] == 1 and "SimulationError" in list(status["failed_runs"].values())[0]
    assert main(["sweep", str(path), "--out", str(out), "--dry-run", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n"] == 0
    assert main(["sweep", str(path), "--out", str(out), "--retry-failed", "--dry-run",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n"] == 1
