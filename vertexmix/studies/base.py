"""What every study shares: scales, the sweep runs, figures, tables and the verdict.

A :class:`Study` is a paper result (a figure and its table of parameters) with three
**scales** of parameters: ``paper`` (the paper's tables S1-S4 as they are), ``quick``
(sizes, times and ensembles shrunk so that it finishes in under 15 minutes on 2 cores) and
``tiny`` (seconds, for the tests). Its ``compute(ctx)`` runs the numbers, draws the
figures through ``ctx`` and returns the checks of the paper's statements.

Layout of ``OUT`` (the ``--out`` folder)::

    OUT/<study>/                   one folder per study
        <figure>.png, <table>.csv  what the study drew and the numbers it plotted
        verdict.txt, verdict.json  the checks, what was shrunk, the files (written last)
    OUT/sweeps/<sweep>-<scale>/    the simulation sweeps (vertexmix.sweep), shared by
                                   studies that need the same runs (shape-mixtures and
                                   components), skipped when already done

Every file is written atomically. Time: the simulation unit is ``tau``; the paper quotes
times in ``tau_s^0 = 1000 tau``, the time a monodisperse s0 = 3.85 cell takes to move its
own length; axes and verdicts use ``t / tau_s^0``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..base.atomic import savefig, write_json, write_text
from ..base.errors import ConfigError
from ..sweep.results import SweepResults, read_sweep

if TYPE_CHECKING:
    from .verdicts import Check

SCALES = ("quick", "paper", "tiny")
STEPS_PER_CORE_SECOND = {64: 200_000, 100: 120_000, 400: 28_000, 1600: 6_500}
"""Measured Brownian steps per second on one core of the 2-core development machine
(``vertexmix benchmark``); about 42 ns per vertex step. Used for paper-scale costs."""


def steps_per_second(n_cells: int) -> float:
    """Interpolated speed (steps per core-second) at ``n_cells`` (~ 1 / N)."""
    ns = np.array(sorted(STEPS_PER_CORE_SECOND))
    rate = np.array([STEPS_PER_CORE_SECOND[n] * n for n in ns], dtype=float)
    return float(np.interp(n_cells, ns, rate) / n_cells)


def sim_core_hours(n_runs: int, n_cells: int, steps: int) -> float:
    """Core-hours of ``n_runs`` Brownian runs of ``steps`` steps at ``n_cells`` cells."""
    return n_runs * steps / steps_per_second(n_cells) / 3600.0


@dataclass(frozen=True)
class Study:
    """A paper result as a runnable study (module doc)."""

    name: str
    figures: str
    claim: str
    scales: Mapping[str, dict]
    compute: Callable[[Context], list[Check]]
    cost: Callable[[dict], float] | None = None
    """Core-hours of a scale's parameters (the paper scale is quoted in the verdict)."""

    def params(self, scale: str) -> dict:
        if scale not in self.scales:
            raise ConfigError(f"scale: expected one of {SCALES}, got {scale!r}")
        return dict(self.scales[scale])


@dataclass
class Context:
    """What ``compute`` gets: the parameters of the scale and the output helpers."""

    study: Study
    scale: str
    params: dict
    root: Path
    workers: int | None = None
    scheduler: str | None = None
    backend: str = "cpu"
    progress: bool = False
    """Progress bars of the study's long tasks (its sweeps, barrier samples) on stderr."""
    files: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def out(self) -> Path:
        return self.root / self.study.name

    @property
    def n_workers(self) -> int:
        """Local worker processes of the study's own tasks (the landscape ensembles):
        ``workers``, by default the number of cores, as for the sweeps."""
        return max(1, self.workers or os.cpu_count() or 1)

    @property
    def tasks(self) -> Path:
        """``<study>/tasks/``: the results of the study's landscape tasks, kept as they
        finish so that a killed or larger run reuses them (:mod:`vertexmix.base.tasks`)."""
        return self.out / "tasks"

    def figure(self, fig, name: str, dpi: int = 110) -> Path:
        """Save a matplotlib figure as ``<study>/<name>.png`` (one of
        :func:`vertexmix.plot.studies.plt_figure`:
        a bare figure, which nothing else holds, so nothing is left open)."""
        path = self.out / f"{name}.png"
        savefig(fig, path, dpi=dpi)
        self.files.append(path.name)
        return path

    def table(self, name: str, rows: list[dict]) -> Path:
        """Write ``rows`` (dicts; columns in first-seen order) as ``<study>/<name>.csv``."""
        path = self.out / f"{name}.csv"
        write_text(path, csv_text(rows))
        self.files.append(path.name)
        return path

    def sweep(self, name: str, base: dict, points: list[dict], replicas: int,
              analyses: Iterable[str] = ("demixing",), seed: int = 1) -> SweepResults:
        """Run (or finish) the sweep ``OUT/sweeps/<name>-<scale>`` and collect it."""
        from .. import sweep as sw

        spec = sw.parse({"base": base, "points": points,
                         "sweep": {"replicas": int(replicas), "seed": int(seed),
                                   "analyses": list(analyses)}})
        folder = self.root / "sweeps" / f"{name}-{self.scale}"
        manifest = sw.execute(spec, folder, workers=self.workers, scheduler=self.scheduler,
                              progress=self.progress, backend=self.backend)
        failed = [rid for rid, e in manifest["runs"].items() if e["status"] == "failed"]
        if failed:
            self.notes.append(f"sweep {folder.name}: {len(failed)} run(s) failed, e.g. "
                              f"{failed[0]}: {manifest['runs'][failed[0]].get('error')}")
        return read_sweep(folder, points)


def csv_text(rows: list[dict]) -> str:
    """CSV text of ``rows`` (columns in first-seen order, floats to 6 significant digits)."""
    from ..base.atomic import csv_text as text

    return text(list(dict.fromkeys(k for r in rows for k in r)), rows, float_format=".6g",
                line_end="\r\n")


def shrunk(params: dict, paper: dict) -> list[str]:
    """What a scale changed relative to the paper's: ``"key: paper -> this"`` lines."""
    return [f"{k}: {paper[k]} -> {params[k]}" for k in paper
            if k in params and params[k] != paper[k] and not k.startswith("_")]


def run_study(study: Study, scale: str = "quick", out: str | Path = "reproduce", *,
              workers: int | None = None, scheduler: str | None = None,
              backend: str = "cpu", progress: bool = False,
              params: Mapping | None = None) -> dict:
    """Run ``study`` at ``scale`` into ``out`` (module doc); returns the verdict dict.
    ``backend="gpu"``: its sweeps run in GPU batches (vertexmix.gpu); ``progress``: bars of
    its sweeps and barrier samples on stderr (:mod:`vertexmix.base.progress`). ``params``
    replaces parameters of the scale (e.g. the paper scale with 50 realizations:
    ``{"realizations": {"100": 50, "400": 50}, "n_cells": [100, 400]}``); the verdict lists
    every difference from the paper's parameters."""
    params = with_params(study, scale, params)
    ctx = Context(study, scale, params, Path(out), workers, scheduler, backend, progress)
    ctx.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    checks = study.compute(ctx)
    seconds = time.perf_counter() - t0
    paper = dict(study.scales["paper"])
    changes = shrunk(params, paper)
    verdict = {
        "study": study.name, "figures": study.figures, "claim": study.claim, "scale": scale,
        "parameters": params, "shrunk": changes, "seconds": round(seconds, 1),
        "paper_core_hours": None if study.cost is None else round(study.cost(paper), 2),
        "checks": [c.as_dict() for c in checks],
        "agree": sum(c.holds is True for c in checks),
        "disagree": sum(c.holds is False for c in checks),
        "undecided": sum(c.holds is None for c in checks),
        "notes": list(ctx.notes), "files": list(ctx.files) + ["verdict.txt", "verdict.json"],
        "time_unit": "tau_s^0 = 1000 tau (monodisperse s0 = 3.85)",
    }
    write_text(ctx.out / "verdict.txt", verdict_text(verdict))
    write_json(ctx.out / "verdict.json", verdict)
    return verdict


def with_params(study: Study, scale: str, changes: Mapping | None) -> dict:
    """The parameters of ``study`` at ``scale`` with ``changes`` in place; a name the scale
    does not have, or a value of another kind than the scale's, is a ConfigError."""
    params = study.params(scale)
    for key, value in (changes or {}).items():
        if key not in params:
            raise ConfigError(f"params: {study.name} has no parameter {key!r} (it has "
                              f"{', '.join(sorted(params))})")
        old = params[key]
        if old is not None and not _same_kind(old, value):
            raise ConfigError(f"params: {key} is {type(old).__name__} at scale {scale} "
                              f"({old!r}), got {value!r}")
        params[key] = value
    return params


def _same_kind(old, new) -> bool:
    if isinstance(old, bool) or isinstance(new, bool):
        return isinstance(old, bool) and isinstance(new, bool)
    if isinstance(old, (int, float)):
        return isinstance(new, (int, float))
    if isinstance(old, (list, tuple)):
        return isinstance(new, (list, tuple))
    return isinstance(new, type(old))


def verdict_text(v: dict) -> str:
    mark = {True: "AGREES   ", False: "DISAGREES", None: "UNDECIDED"}
    lines = [f"{v['study']} ({v['figures']}) at scale {v['scale']}: {v['seconds']} s",
             f"paper: {v['claim']}", ""]
    for c in v["checks"]:
        lines.append(f"[{mark[c['holds']]}] {c['claim']}")
        lines.append(f"            {c['detail']}")
    lines.append("")
    if v["shrunk"]:
        lines.append("shrunk from the paper's parameters:")
        lines += [f"  {s}" for s in v["shrunk"]]
    else:
        lines.append("the paper's parameters, unchanged")
    if v["paper_core_hours"] is not None:
        lines.append(f"paper scale costs about {v['paper_core_hours']} core-hours "
                     "(measured speed of this machine)")
    lines += [f"note: {n}" for n in v["notes"]]
    lines.append(f"times in {v['time_unit']}")
    return "\n".join(lines) + "\n"


def time_base(n_cells: int, dt: float, temperature: float, time_tau: float, frames: int,
              t_eq: float = 0.0, **model) -> dict:
    """The ``[base]`` table of a Brownian sweep running ``time_tau`` (tau, equilibration
    included: the tables' "total time 2 x 10^5 + t_eq") in ``frames`` trajectory frames;
    the first ``t_eq`` (tau) is recorded as ``run.t_eq`` and left out of the plateaus and
    fits by the analysis."""
    steps = int(round(time_tau / dt))
    every = max(1, steps // int(frames))
    return {"tissue": {"cells": int(n_cells)},
            "model": {k: float(v) for k, v in model.items()},
            "dynamics": {"dt": float(dt), "temperature": float(temperature)},
            "run": {"steps": steps, "write_every": every,
                    "checkpoint_every": max(every, steps // 4), "t_eq": float(t_eq)}}


