"""``vertexmix run [CONFIG.toml] --out DIR [flags] [--resume]``: one Brownian run on disk."""

from __future__ import annotations

import sys

from .common import add_config_args, add_json_flag, config_from_args, emit


def register(sub) -> None:
    p = sub.add_parser("run", help="run a Brownian vertex-model simulation",
                       description="Run a simulation into a folder (trajectory.h5, "
                                   "checkpoint.h5, config.toml, summary.json).")
    p.add_argument("config_file", nargs="?", metavar="CONFIG.toml",
                   help="TOML configuration (flags override its values)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in DIR from its last checkpoint")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run in DIR")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_config_args(p)
    add_json_flag(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from ..runner import run_folder

    if args.config_file and args.config:
        raise ValueError("give the configuration either as CONFIG.toml or as --config, not both")
    args.config = args.config or args.config_file
    steps = None
    if args.resume:
        cfg = None
        if args.cfg_run_steps is not None:
            steps = config_from_args(args)["run"]["steps"]
    else:
        cfg = config_from_args(args)
    progress = not args.no_progress and not args.json and sys.stderr.isatty()
    sim = run_folder(cfg, args.out, resume=args.resume, overwrite=args.overwrite,
                     progress=progress, steps=steps)
    emit(sim.summary(), args.json, title=f"run finished: {args.out}")
    return 0
