"""Stored task results: in order, computed once, resumed after a kill, never stale."""

import math

import numpy as np
import pytest

from vertexmix.base import tasks as T
from vertexmix.engine.model import VertexModel
from vertexmix.landscape import barriers as B
from vertexmix.landscape.anneal import Anneal
from vertexmix.landscape.sorted_mixed import sorted_vs_mixed

CALLS = []


def square(x):
    CALLS.append(x)
    return x * x


def test_results_come_in_order_and_are_computed_once(tmp_path):
    CALLS.clear()
    assert list(T.ordered_results(square, range(5), store=tmp_path)) == [0, 1, 4, 9, 16]
    assert CALLS == [0, 1, 2, 3, 4] and len(list(tmp_path.glob("*.pkl"))) == 5
    store = T.TaskStore(tmp_path)
    assert list(T.ordered_results(square, range(7), store=store)) == [0, 1, 4, 9, 16, 25, 36]
    assert CALLS == [0, 1, 2, 3, 4, 5, 6]  # only the two new tasks ran
    assert (store.hits, store.computed) == (5, 2)


def test_a_consumer_that_stops_early_leaves_the_rest_uncomputed(tmp_path):
    CALLS.clear()
    results = T.ordered_results(square, iter(range(100)), store=tmp_path)
    assert [next(results) for _ in range(3)] == [0, 1, 4]
    results.close()
    assert CALLS == [0, 1, 2]


def test_worker_processes_give_the_same_results_in_order(tmp_path):
    tasks = [3, 1, 4, 1, 5, 9, 2, 6]
    got = list(T.ordered_results(math.factorial, tasks, workers=2, store=tmp_path))
    assert got == [math.factorial(n) for n in tasks]
    store = T.TaskStore(tmp_path)
    assert list(T.ordered_results(math.factorial, tasks, workers=2, store=store)) == got
    assert store.computed == 0 and store.hits == len(tasks)


def test_an_unreadable_result_is_computed_again(tmp_path):
    store = T.TaskStore(tmp_path)
    list(T.ordered_results(square, [3], store=store))
    store.path(square, 3).write_bytes(b"\x80\x04cut sh")  # a file cut short
    CALLS.clear()
    assert list(T.ordered_results(square, [3], store=store)) == [9]
    assert CALLS == [3]
    assert list(T.ordered_results(square, [3], store=store)) == [9] and CALLS == [3]


def test_the_digest_names_the_function_the_task_and_the_code():
    assert T.task_digest(square, 3) == T.task_digest(square, 3)
    assert T.task_digest(square, 3) != T.task_digest(square, 4)
    assert T.task_digest(square, 3) != T.task_digest(math.factorial, 3)
    assert len(T.code_digest()) == 64
    T.code_digest.cache_clear()
    before = T.code_digest()
    T.code_digest.cache_clear()
    assert T.code_digest() == before  # a fixed order of the source files


def test_a_stored_class_sample_equals_one_computed_afresh(tmp_path):
    model = VertexModel.bidisperse(3.85, 0.2, ka=100.0)
    kw = {"n_cells": 40, "seed": 5, "n_steps": 4, "anneal": Anneal(time=2.0)}
    fresh = B.sample_class(model, "00|01", 4, per_tissue=1, **kw)
    part = B.sample_class(model, "00|01", 2, per_tissue=1, store=tmp_path, **kw)
    store = T.TaskStore(tmp_path)
    more = B.sample_class(model, "00|01", 4, per_tissue=1, store=store, **kw)
    assert (store.hits, store.computed) == (2, 2)  # the smaller sample's tissues read back
    assert np.array_equal(part.barriers, fresh.barriers[:2])
    assert np.array_equal(more.barriers, fresh.barriers)
    assert np.array_equal(more.tissues, fresh.tissues)


def test_sorted_vs_mixed_extends_a_stored_ensemble(tmp_path):
    model = VertexModel.bidisperse(3.85, 0.12, ka=100.0)
    kw = {"anneal": Anneal(time=1.0)}
    three = sorted_vs_mixed(model, 16, 3, **kw)
    sorted_vs_mixed(model, 16, 2, store=tmp_path, **kw)
    store = T.TaskStore(tmp_path)
    extended = sorted_vs_mixed(model, 16, 3, store=store, **kw)
    assert (store.hits, store.computed) == (2, 1)
    assert np.array_equal(extended.e_sorted, three.e_sorted)
    assert np.array_equal(extended.e_mixed, three.e_mixed)


@pytest.mark.parametrize("changes, message", [
    ({"foo": 1}, "has no parameter 'foo'"),
    ({"n_cells": 3}, "n_cells is list"),
])
def test_study_parameters_are_replaced_only_by_their_own_kind(changes, message):
    from vertexmix import studies
    from vertexmix.base.errors import ConfigError
    from vertexmix.studies.base import with_params

    study = studies.get("sorted-vs-mixed")
    assert with_params(study, "tiny", {"n_cells": [16]})["n_cells"] == [16]
    with pytest.raises(ConfigError, match=message):
        with_params(study, "tiny", changes)


@pytest.mark.parametrize("item, message", [
    ("bad", "--set: expected KEY=VALUE, got 'bad'"),
    ('realizations={"36": 1', "--set: realizations is dict"),
])
def test_reproduce_set_errors_are_one_line(item, message, tmp_path, capsys):
    from vertexmix import cli

    code = cli.main(["reproduce", "sorted-vs-mixed", "--scale", "tiny", "--out",
                     str(tmp_path), "--set", item])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0 and message in err


def test_documentation_does_not_enter_the_code_digest():
    code = 'A = 1\n"""Doc of A."""\ndef f(x):\n    """Doc."""\n    return x  # note\n'
    assert T.code_text(code) == T.code_text('A = 1\ndef f(x):\n    """Other."""\n    return x\n')
    assert T.code_text(code) != T.code_text('def f(x):\n    return x + 1\n')


def test_a_numerical_failure_is_counted_not_fatal_in_an_ensemble(monkeypatch):
    from vertexmix.base.errors import SimulationError
    from vertexmix.landscape import minimize as M

    real = M.minimize
    calls = []

    def flaky(tissue, model, fire=None, **kw):
        calls.append(1)
        if len(calls) in fail:  # two vertices meet
            raise SimulationError("minimize: two vertices met")
        return real(tissue, model, fire, **kw)

    monkeypatch.setattr(M, "minimize", flaky)
    model = VertexModel.bidisperse(3.85, 0.12, ka=100.0)
    # calls per realization: the two annealings' pre-relaxations, then the two minimizations
    fail = {3}  # the first sorted minimum
    s = sorted_vs_mixed(model, 16, 2, anneal=Anneal(time=1.0)).summary()
    assert s["n_failed"] == 1 and s["n_used"] == 1 and s["converged"] == 3
    assert np.isfinite(s["e_sorted_mean"])
    calls.clear()
    fail = {1}  # the first annealing: its realization is lost, the other one stays
    s = sorted_vs_mixed(model, 16, 2, anneal=Anneal(time=1.0)).summary()
    assert s["n_failed"] == 2 and s["n_used"] == 1 and np.isfinite(s["dp_sorted_mean"])


def test_a_failed_barrier_profile_is_kept_and_counted(monkeypatch):
    from vertexmix.base.errors import SimulationError

    real = B.shrink_edge
    calls = []

    def flaky(*a, **kw):
        calls.append(1)
        if len(calls) == 2:
            raise SimulationError("minimize: two vertices met")
        return real(*a, **kw)

    monkeypatch.setattr(B, "shrink_edge", flaky)
    model = VertexModel.bidisperse(3.85, 0.2, ka=100.0)
    s = B.sample_class(model, "00|01", 3, n_cells=40, seed=5, n_steps=4,
                       anneal=Anneal(time=1.0))
    assert len(s.profiles) == 3 and s.n_failed == 1 and s.barriers.size == 2
    bad = s.profiles[1]
    assert not bad.converged and np.isnan(bad.barrier) and "two vertices met" in bad.failed
    assert s.as_dict()["n_failed"] == 1


def test_tasks_on_a_dask_cluster_equal_local_ones(tmp_path):
    distributed = pytest.importorskip("distributed")
    tasks = [3, 1, 4, 1, 5, 9]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        got = list(T.ordered_results(math.factorial, tasks, store=tmp_path,
                                     scheduler=cluster.scheduler_address))
        model = VertexModel.bidisperse(3.85, 0.12, ka=100.0)
        remote = sorted_vs_mixed(model, 16, 2, anneal=Anneal(time=1.0),
                                 scheduler=cluster.scheduler_address)
    assert got == [math.factorial(n) for n in tasks]
    assert len(list(tmp_path.glob("*.pkl"))) == 5  # the repeated task once
    local = sorted_vs_mixed(model, 16, 2, anneal=Anneal(time=1.0))
    assert np.array_equal(remote.e_sorted, local.e_sorted)
    assert np.array_equal(remote.e_mixed, local.e_mixed)
