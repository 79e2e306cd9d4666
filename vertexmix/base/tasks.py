"""Deterministic tasks run in order over worker processes, each result kept on disk.

The landscape studies are many independent, seeded tasks (one annealed and minimized tiling,
one relaxed tissue and its edge barriers) whose results do not depend on where or when they
run. :func:`ordered_results` yields ``fn(task)`` for each task in order, with ``workers``
tasks in flight at a time (processes started with ``spawn``: numba threads do not survive
``fork``), or on the workers of a Dask cluster (``scheduler``, as many at a time as it has
threads); the consumer may stop early, and the tasks still in flight are then dropped.

With a ``store`` folder, every result is pickled to ``store/<digest>.pkl`` (atomically,
:mod:`vertexmix.base.atomic`) as soon as it arrives, and a task whose file is there is
not computed again. A computation killed in the middle resumes where it stopped, and a
larger one (more realizations, a larger scale) reuses what a smaller one did. The digest
is SHA-256 of

* the task function's module and name,
* the pickled task (its parameters and seeds), and
* the code of the layers below the studies (:data:`CODE_PACKAGES`): each module's syntax
  tree without its docstrings (``ast.dump``), so that an edit of the documentation or of a
  comment keeps the results, and a change of a parameter or of the code gives new files,
  never old results. This is conservative: any change of that code, also one that leaves
  the numbers as they are, starts the store afresh.

A file that cannot be read back (cut short by a copy, written by another Python) is
computed again. Results are pickles: keep a store to folders this user wrote.
"""

from __future__ import annotations

import ast
import hashlib
import pickle
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from functools import lru_cache
from pathlib import Path
from typing import Any

from .atomic import atomic_path
from .optional import require

CODE_PACKAGES = ("base", "engine", "voronoi", "analysis", "landscape")
"""The sub-packages of vertexmix whose source enters every digest (what a landscape task
computes with)."""
FORMAT = 1
"""Version of the store's file format (enters the digest)."""


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 of the code of :data:`CODE_PACKAGES` (module doc), in a fixed order."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for pkg in CODE_PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            h.update(str(path.relative_to(root)).encode())
            h.update(code_text(path.read_text()).encode())
    return h.hexdigest()


def code_text(source: str) -> str:
    """``source`` as its syntax tree without docstrings (every bare string statement:
    those of modules, classes, functions and attributes; comments are not in the tree)."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        for name in ("body", "orelse", "finalbody"):
            body = getattr(node, name, None)
            if isinstance(body, list) and body and isinstance(body[0], ast.stmt):
                kept = [s for s in body if not (isinstance(s, ast.Expr)
                                                and isinstance(s.value, ast.Constant)
                                                and isinstance(s.value.value, str))]
                setattr(node, name, kept or [ast.Pass()])
    return ast.dump(tree, include_attributes=False)


def task_digest(fn: Callable, task: Any) -> str:
    """The file name stem of ``fn(task)`` in a store (module doc)."""
    h = hashlib.sha256(f"{FORMAT} {fn.__module__}.{fn.__qualname__} {code_digest()}".encode())
    h.update(pickle.dumps(task, protocol=4))
    return h.hexdigest()


class TaskStore:
    """Results of tasks kept in ``folder`` (module doc); ``hits`` counts the results read
    back, ``computed`` those written."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.hits = 0
        self.computed = 0

    def path(self, fn: Callable, task: Any) -> Path:
        return self.folder / f"{task_digest(fn, task)}.pkl"

    def load(self, fn: Callable, task: Any) -> tuple[bool, Any]:
        """``(True, result)`` when the store holds ``fn(task)``, else ``(False, None)``."""
        try:
            with open(self.path(fn, task), "rb") as fh:
                value = pickle.load(fh)
        except FileNotFoundError:
            return False, None
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError,
                IndexError, TypeError, ValueError):
            return False, None  # unreadable: computed again and rewritten
        self.hits += 1
        return True, value

    def save(self, fn: Callable, task: Any, value: Any) -> None:
        """Write ``fn(task) = value`` atomically."""
        with atomic_path(self.path(fn, task)) as tmp:
            tmp.write_bytes(pickle.dumps(value, protocol=4))
        self.computed += 1


def ordered_results(fn: Callable, tasks: Iterable, *, workers: int = 1,
                    store: TaskStore | str | Path | None = None,
                    scheduler: str | None = None) -> Iterator:
    """``fn(task)`` for each of ``tasks``, in order (module doc). ``fn`` must be a
    module-level function (pickled to the workers); ``tasks`` may be a lazy iterable.
    ``scheduler``: the address of a Dask scheduler (``tcp://host:8786``, needs
    ``pip install "vertexmix[cluster]"``) whose workers compute the tasks, as many at a time
    as the cluster has threads (at least ``workers``); results are stored here."""
    if store is not None and not isinstance(store, TaskStore):
        store = TaskStore(store)
    tasks = iter(tasks)
    if scheduler is not None:
        distributed = require("distributed", extra="cluster")
        with distributed.Client(scheduler, timeout="30s") as client:
            window = max(int(workers), sum(client.nthreads().values()))
            yield from _pipeline(lambda t: client.submit(fn, t, pure=False), fn, tasks,
                                 window, store)
        return
    if workers <= 1:
        for task in tasks:
            yield _get(fn, task, store)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        yield from _pipeline(lambda t: pool.submit(fn, t), fn, tasks, workers, store)


def _pipeline(submit: Callable, fn: Callable, tasks: Iterator, window: int,
              store: TaskStore | None) -> Iterator:
    """Results in order, with ``window`` tasks in flight (``submit(task)`` gives a future);
    stored ones are read, not submitted. Futures still pending at the end are cancelled."""
    pending: deque = deque()  # (task, stored value or future, whether it is a future)
    try:
        while True:
            while sum(p[2] for p in pending) < window:
                task = next(tasks, _END)
                if task is _END:
                    break
                hit, value = (False, None) if store is None else store.load(fn, task)
                pending.append((task, value, False) if hit else (task, submit(task), True))
            if not pending:
                return
            task, value, computed = pending.popleft()
            if computed:
                value = value.result()
                if store is not None:
                    store.save(fn, task, value)
            yield value
    finally:
        for _, fut, computed in pending:
            if computed:
                fut.cancel()


_END = object()


def _get(fn: Callable, task: Any, store: TaskStore | None) -> Any:
    """``fn(task)`` from ``store`` or computed here (and saved)."""
    if store is not None:
        hit, value = store.load(fn, task)
        if hit:
            return value
    value = fn(task)
    if store is not None:
        store.save(fn, task, value)
    return value


__all__ = ["CODE_PACKAGES", "TaskStore", "code_digest", "ordered_results", "task_digest"]
