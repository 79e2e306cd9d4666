"""A run on disk: configuration -> trajectory, checkpoint and summary in one folder.

Layout of ``OUT``::

    OUT/config.toml       the validated configuration (written first)
    OUT/trajectory.h5     frames every ``run.write_every`` steps, plus the final state
    OUT/checkpoint.h5     the full state every ``run.checkpoint_every`` steps and at the end
    OUT/summary.json      the numbers of :meth:`Simulation.summary`, at the end

Resuming (``resume=True``) restores the checkpoint, drops the trajectory frames written
after it and continues, so the folder ends up exactly as an uninterrupted run leaves it.
Everything is validated before the first file is created.
"""

from __future__ import annotations

import json
from pathlib import Path

from . import config as cfgmod
from .atomic import write_text
from .errors import ConfigError, SimulationError, TrajectoryError
from .io import CheckpointWriter, TrajectoryWriter, read_checkpoint, truncate_trajectory
from .simulation import Simulation

TRAJECTORY = "trajectory.h5"
CHECKPOINT = "checkpoint.h5"


class _FinalFrame:
    """Write the last state as a frame unless the trajectory already ends there."""

    def __init__(self, writer: TrajectoryWriter) -> None:
        self.writer = writer

    def __call__(self, sim: Simulation) -> None:
        steps = self.writer.file["frames/step"]
        if steps.shape[0] == 0 or steps[-1] != sim.step:
            self.writer(sim)


def _operations(sim: Simulation, cfg: dict, writer: TrajectoryWriter, out: Path) -> list:
    ops = []
    every = cfg["run"]["analyze_every"]
    if every:
        from .analysis.live import LiveAnalyzer

        ops.append(LiveAnalyzer(writer, every))
    ops.append(writer)
    ops.append(CheckpointWriter(out / CHECKPOINT, cfg["run"]["checkpoint_every"], config=cfg))
    return ops


def run_folder(cfg: dict, out: str | Path, *, resume: bool = False, overwrite: bool = False,
               progress: bool = False, steps: int | None = None) -> Simulation:
    """Run the configuration ``cfg`` into folder ``out`` (see module doc); returns the
    finished simulation. ``steps`` overrides ``run.steps`` (the total, not the remainder)."""
    out = Path(out)
    if resume:
        ck = out / CHECKPOINT
        if not ck.exists():
            raise TrajectoryError(f"{ck}: no checkpoint to resume from")
        sim, cfg = read_checkpoint(ck)
        cfg = cfgmod.validate(cfg, where=f"{ck}: ")
        truncate_trajectory(out / TRAJECTORY, sim.step)
        writer = TrajectoryWriter(out / TRAJECTORY, cfg["run"]["write_every"], sim, mode="a")
    else:
        tissue, model, integrator, noise_seed = cfgmod.build(cfg)
        if (out / TRAJECTORY).exists() and not overwrite:
            raise ConfigError(f"{out / TRAJECTORY}: exists already; pass --resume to continue "
                              "it or --overwrite to start again")
        sim = Simulation(tissue, model, integrator, seed=noise_seed)
        out.mkdir(parents=True, exist_ok=True)
        write_text(out / "config.toml", cfgmod.dumps(cfg))
        writer = TrajectoryWriter(out / TRAJECTORY, cfg["run"]["write_every"], sim,
                                  config=cfg, overwrite=True)
    total = cfg["run"]["steps"] if steps is None else int(steps)
    sim.operations = _operations(sim, cfg, writer, out)
    try:
        sim.run(max(0, total - sim.step), progress=progress)
        _FinalFrame(writer)(sim)
        for op in sim.operations:
            if isinstance(op, CheckpointWriter):
                op(sim)
    except SimulationError:
        writer.close()
        raise
    writer.close()
    write_text(out / "summary.json", json.dumps(sim.summary(), indent=2) + "\n")
    return sim
