"""A sweep file: a base run configuration, a grid (or list) of parameter points, replicas.

::

    [base]                      # a run configuration (sections of vertexmix.config)
    tissue = { cells = 100 }
    model = { ka = 100.0, s0 = 3.85 }
    dynamics = { dt = 0.001 }
    run = { steps = 100000, write_every = 1000 }

    [grid]                      # cartesian product of these values ("section.key")
    "model.delta" = [0.0, 0.2, 0.4]

    # or, instead of (or as well as) a grid, explicit points:
    # [[points]]
    # "model.delta" = 0.1
    # "model.gamma" = 0.1

    [sweep]
    replicas = 4                # runs per point
    seed = 1                    # replica k of every point uses the same derived seed
    analyses = ["demixing"]     # after each run: "demixing" (DP, clusters, g(r), MSD)

Replica ``k`` gets the seed ``SeedSequence(seed, spawn_key=(k,))`` at every point (common
random numbers: all points of one replica start from the same tiling and noise stream,
which makes differences between points less noisy). Every run is validated before anything
runs; an unknown parameter, an empty grid or a bad replica count is a ``ConfigError``.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import config as cfgmod
from ..errors import ConfigError

ANALYSES = ("demixing",)
SWEEP_KEYS = {"replicas", "seed", "analyses"}


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its id (folder name), parameter point, replica and config."""

    run_id: str
    point: dict
    replica: int
    config: dict
    analyses: tuple[str, ...]


@dataclass(frozen=True)
class Sweep:
    base: dict
    points: list[dict]
    replicas: int
    seed: int
    analyses: tuple[str, ...]
    source: dict

    def runs(self) -> list[RunSpec]:
        out = []
        for point in self.points:
            for k in range(self.replicas):
                cfg = copy.deepcopy(self.base)
                for key, value in point.items():
                    section, name = key.split(".")
                    cfg.setdefault(section, {})[name] = value
                cfg.setdefault("run", {})["seed"] = replica_seed(self.seed, k)
                cfg = cfgmod.validate(cfg)
                out.append(RunSpec(run_id(point, k), dict(point), k, cfg, self.analyses))
        return out


def replica_seed(seed: int, replica: int) -> int:
    """The run seed of replica ``replica`` (a 31-bit integer derived from ``seed``)."""
    state = np.random.SeedSequence(int(seed), spawn_key=(int(replica),)).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


def run_id(point: dict, replica: int) -> str:
    """A readable, unique folder name: ``delta=0.2,s0=3.85/r003`` flattened with '__'."""
    parts = [f"{k.split('.')[1]}={point[k]:g}" if isinstance(point[k], float)
             else f"{k.split('.')[1]}={point[k]}" for k in sorted(point)]
    label = ",".join(parts) or "base"
    digest = hashlib.sha1(json.dumps(point, sort_keys=True).encode()).hexdigest()[:6]
    return f"{label}__{digest}__r{replica:03d}"


def _check_key(key: str, where: str) -> None:
    section, _, name = key.partition(".")
    if section not in cfgmod.DEFAULTS or name not in cfgmod.DEFAULTS[section]:
        raise ConfigError(f"{where}unknown parameter {key!r} (use section.key, e.g. model.delta)")
    if key == "run.seed":
        raise ConfigError(f"{where}run.seed is set per replica; use [sweep] seed")


def parse(raw: dict, where: str = "") -> Sweep:
    """Validate a sweep table (as read from TOML) and expand its points."""
    unknown = set(raw) - {"base", "grid", "points", "sweep"}
    if unknown:
        raise ConfigError(f"{where}unknown section(s) {sorted(unknown)} "
                          "(known: base, grid, points, sweep)")
    base = raw.get("base", {})
    cfgmod.validate(base, where=f"{where}[base] ")
    sweep = raw.get("sweep", {})
    bad = set(sweep) - SWEEP_KEYS
    if bad:
        raise ConfigError(f"{where}unknown key(s) in [sweep]: {sorted(bad)}")
    replicas = sweep.get("replicas", 1)
    if isinstance(replicas, bool) or not isinstance(replicas, int) or replicas < 1:
        raise ConfigError(f"{where}sweep.replicas: expected a whole number >= 1, got {replicas!r}")
    seed = sweep.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{where}sweep.seed: expected a whole number >= 0, got {seed!r}")
    analyses = sweep.get("analyses", [])
    if not isinstance(analyses, list) or any(a not in ANALYSES for a in analyses):
        raise ConfigError(f"{where}sweep.analyses: expected a list from {ANALYSES}, "
                          f"got {analyses!r}")
    grid = raw.get("grid", {})
    points_raw = raw.get("points", [])
    if not grid and not points_raw:
        raise ConfigError(f"{where}the sweep has no [grid] and no [[points]]: nothing to run")
    points: list[dict] = []
    if grid:
        for key, values in grid.items():
            _check_key(key, where)
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{where}grid {key!r}: expected a non-empty list of values")
        keys = list(grid)
        points += [dict(zip(keys, combo, strict=True))
                   for combo in itertools.product(*(grid[k] for k in keys))]
    for i, point in enumerate(points_raw):
        if not isinstance(point, dict) or not point:
            raise ConfigError(f"{where}points[{i}]: expected a table of section.key = value")
        for key in point:
            _check_key(key, where)
        points.append(dict(point))
    sweep_obj = Sweep(base, points, replicas, seed, tuple(analyses), raw)
    sweep_obj.runs()  # validates every run configuration before anything runs
    return sweep_obj


def load(path: str | Path) -> Sweep:
    """Read and validate a sweep file."""
    return parse(cfgmod.read_toml(path, "sweep file"), where=f"{path}: ")
