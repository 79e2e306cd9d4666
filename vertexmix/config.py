"""Validated run configuration, from a TOML file and/or command-line flags.

A configuration has four sections (every key optional; defaults below)::

    [tissue]
    cells = 400          # number of cells N (box side sqrt(N), mean preferred area 1)
    types = "random"     # random | sorted
    fraction = 0.5       # number fraction of type 1
    lloyd_steps = 2      # Lloyd relaxation of the initial Voronoi tiling (at most 1000:
                         # it has converged long before)

    [model]
    s0 = 3.85            # mean preferred shape index s_av
    delta = 0.0          # shape disparity Delta = s0_2 - s0_1
    a0_ratio = 1.0       # area ratio alpha = A0_2 / A0_1 (mean A0 kept at 1)
    ka = 1.0
    kp = 1.0
    gamma = 0.0          # heterotypic line tension

    [dynamics]
    dt = 0.01
    temperature = 0.01
    mu = 1.0
    l_c = 0.04

    [run]
    steps = 10000
    seed = 1             # fixes tissue, types and noise (three independent streams)
    write_every = 1000   # trajectory frame period (steps)
    checkpoint_every = 10000
    analyze_every = 0    # live DP / cluster analysis period (0 = off)
    t_eq = 0.0           # equilibration time (tau) that `analyze` leaves out of the plateau
                         # and D_eff fits; Tables S1-S2 use 1000

An unknown section or key, or a value of the wrong kind, raises :class:`ConfigError`
naming it (``model.ka``) and the file.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .validate import INT64_MAX, real_number, whole_number

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

DEFAULTS: dict[str, dict] = {
    "tissue": {"cells": 400, "types": "random", "fraction": 0.5, "lloyd_steps": 2},
    "model": {"s0": 3.85, "delta": 0.0, "a0_ratio": 1.0, "ka": 1.0, "kp": 1.0, "gamma": 0.0},
    "dynamics": {"dt": 0.01, "temperature": 0.01, "mu": 1.0, "l_c": 0.04},
    "run": {"steps": 10000, "seed": 1, "write_every": 1000, "checkpoint_every": 10000,
            "analyze_every": 0, "t_eq": 0.0},
}

_INTEGER_KEYS = {"tissue.cells", "tissue.lloyd_steps", "run.steps", "run.seed",
                 "run.write_every", "run.checkpoint_every", "run.analyze_every"}
_CHOICES = {"tissue.types": ("random", "sorted")}
_RANGES = {
    "tissue.cells": (3, 2**30), "tissue.lloyd_steps": (0, 1000), "tissue.fraction": (0, 1),
    "model.s0": (0, None, "open"), "model.a0_ratio": (0, None, "open"), "model.ka": (0, None),
    "model.kp": (0, None), "dynamics.dt": (0, None, "open"), "dynamics.temperature": (0, None),
    "dynamics.mu": (0, None, "open"), "dynamics.l_c": (0, None), "run.steps": (0, None),
    "run.seed": (0, None), "run.write_every": (1, None), "run.checkpoint_every": (1, None),
    "run.analyze_every": (0, None), "run.t_eq": (0, None),
}


def _check_value(key: str, value, where: str):
    default = DEFAULTS[key.split(".")[0]][key.split(".")[1]]
    if isinstance(default, str):
        if not isinstance(value, str) or value not in _CHOICES[key]:
            raise ConfigError(f"{where}{key}: expected one of {_CHOICES[key]}, got {value!r}")
        return value
    if isinstance(value, str):  # numbers only: TOML strings such as "10" are refused
        raise ConfigError(f"{where}{key}: expected a number, got {value!r}")
    lo, hi, *kind = _RANGES.get(key, (None, None))
    try:
        if key in _INTEGER_KEYS:
            return whole_number(key, value, lo=lo, hi=INT64_MAX if hi is None else hi)
        return real_number(key, value, lo=lo, hi=hi, open_lo=bool(kind))
    except ConfigError as exc:
        raise ConfigError(f"{where}{exc}") from None


def validate(raw: dict, where: str = "") -> dict:
    """Merge ``raw`` (nested sections) over the defaults, checking every key and value."""
    cfg = copy.deepcopy(DEFAULTS)
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}configuration must be a table of sections")
    for section, table in raw.items():
        if section not in DEFAULTS:
            raise ConfigError(f"{where}unknown section [{section}] "
                              f"(known: {', '.join(DEFAULTS)})")
        if not isinstance(table, dict):
            raise ConfigError(f"{where}[{section}] must be a table")
        for key, value in table.items():
            if key not in DEFAULTS[section]:
                raise ConfigError(f"{where}unknown key {section}.{key} "
                                  f"(known: {', '.join(DEFAULTS[section])})")
            cfg[section][key] = _check_value(f"{section}.{key}", value, where)
    return cfg


def read_toml(path: str | Path, what: str = "configuration file") -> dict:
    """The tables of a TOML file; a missing or unparsable file is a ``ConfigError``."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a folder, not a {what}")
    if not p.is_file():
        raise ConfigError(f"{p}: no such {what}")
    try:
        return tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: not valid TOML: {exc}") from None


def load(path: str | Path) -> dict:
    """Read and validate a TOML configuration file."""
    return validate(read_toml(path), where=f"{path}: ")


def dumps(cfg: dict) -> str:
    """The configuration as TOML text (all values are numbers or strings)."""
    lines = []
    for section, table in cfg.items():
        lines.append(f"[{section}]")
        for key, value in table.items():
            lines.append(f"{key} = {value!r}" if not isinstance(value, str) else
                         f'{key} = "{value}"')
        lines.append("")
    return "\n".join(lines)


def seeds(seed: int) -> tuple[int, int, int]:
    """Independent seeds for the tissue points, the type assignment and the noise."""
    children = np.random.SeedSequence(int(seed)).generate_state(3)
    return int(children[0]), int(children[1]), int(children[2])


def build(cfg: dict):
    """Build ``(tissue, model, integrator, noise_seed)`` from a validated configuration."""
    from .build import assign_types, random_tissue
    from .dynamics import Brownian
    from .model import VertexModel

    t, m, d = cfg["tissue"], cfg["model"], cfg["dynamics"]
    s_tissue, s_types, s_noise = seeds(cfg["run"]["seed"])
    model = VertexModel.bidisperse(m["s0"], m["delta"], m["a0_ratio"], fraction=t["fraction"],
                                   ka=m["ka"], kp=m["kp"], gamma=m["gamma"])
    tissue = random_tissue(t["cells"], seed=s_tissue, lloyd_steps=t["lloyd_steps"])
    tissue = assign_types(tissue, t["types"], fraction=t["fraction"], seed=s_types)
    integrator = Brownian(dt=d["dt"], temperature=d["temperature"], mu=d["mu"], l_c=d["l_c"])
    return tissue, model, integrator, s_noise
