"""``vertexmix demo [--out DIR]``: a small shape-bidisperse mixture, a picture and numbers.

400 cells, 50:50, s_av = 3.85, Delta = 0.4 (s0 = 3.65 and 4.05), Ka = 100, Kp = 1,
dt = 0.001, T = 0.01, run for ``--steps`` steps (default 50,000, i.e. t = 50 tau).
"""

from __future__ import annotations

import sys

from ..validate import argtype, whole_number
from .common import add_json_flag, emit

DEMO_CONFIG = {
    "tissue": {"cells": 400, "types": "random", "fraction": 0.5},
    "model": {"s0": 3.85, "delta": 0.4, "ka": 100.0, "kp": 1.0},
    "dynamics": {"dt": 0.001, "temperature": 0.01},
    "run": {"steps": 50_000, "seed": 1, "write_every": 5_000, "checkpoint_every": 50_000,
            "analyze_every": 0},
}


def register(sub) -> None:
    p = sub.add_parser("demo", help="run a small demo mixture and draw it",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="demo-out", metavar="DIR", help="output folder")
    p.add_argument("--steps", type=argtype(whole_number, "--steps", lo=0),
                   default=DEMO_CONFIG["run"]["steps"], help="number of steps (default 50000)")
    p.add_argument("--seed", type=argtype(whole_number, "--seed", lo=0), default=1,
                   help="random seed")
    add_json_flag(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from .. import config as cfgmod
    from ..analysis.mixing import demixing_parameter
    from ..plot import save_snapshot
    from ..runner import check_out, run_folder

    raw = {s: dict(t) for s, t in DEMO_CONFIG.items()}
    raw["run"].update(steps=args.steps, seed=args.seed,
                      checkpoint_every=max(1, args.steps), write_every=max(1, args.steps // 10))
    cfg = cfgmod.validate(raw)
    out = check_out(args.out)
    progress = not args.json and sys.stderr.isatty()
    sim = run_folder(cfg, out, overwrite=True, progress=progress)
    t = sim.tissue
    summary = sim.summary()
    summary["dp"] = demixing_parameter(t.cell_types, t.cell_neighbor_pairs())
    summary["snapshot"] = str(out / "snapshot.png")
    summary["trajectory"] = str(out / "trajectory.h5")
    save_snapshot(t, out / "snapshot.png",
                  title=f"s0 = 3.65 (yellow) / 4.05 (blue), t = {sim.time:g}, "
                        f"DP = {summary['dp']:.3f}")
    emit(summary, args.json, title="vertexmix demo: 400-cell shape-bidisperse mixture")
    return 0
