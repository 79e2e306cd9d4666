"""CSV export: three long-format tables, one row per frame, per cell and frame, per edge
and frame.

* ``OUT/frames.csv``: ``frame, step, time, energy, t1_count``;
* ``OUT/cells.csv``: ``frame, step, time`` and the cell quantities of :mod:`.frames`
  (``cell_id, type, n_sides, area, perimeter, shape_index, pressure, local_dp, x, y``);
* ``OUT/edges.csv``: ``frame, step, time, v0, v1, cell_a, cell_b, length, tension,
  heterotypic``.

``frame`` is the frame's index in the trajectory. Floats are written with 10 significant
digits. Each file is written atomically once all frames are done.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..atomic import write_text
from .frames import iter_frames, opened


def _rows(buf: io.StringIO, head: dict, columns: dict[str, np.ndarray]) -> None:
    n = len(next(iter(columns.values())))
    cols = [np.full(n, v) for v in head.values()] + list(columns.values())
    for row in zip(*cols, strict=True):
        buf.write(",".join(f"{v:.10g}" if isinstance(v, float) else str(v) for v in row)
                  + "\n")


def write_csv(traj, out, frames: str | None = None, *, progress: bool = False) -> list[Path]:
    """Write ``frames.csv``, ``cells.csv`` and ``edges.csv`` into ``out`` (module doc)."""
    out = Path(out)
    bufs = {name: io.StringIO() for name in ("frames", "cells", "edges")}
    with opened(traj) as tr:
        for count, fd in enumerate(iter_frames(tr, frames, progress=progress)):
            head = {"frame": fd.index, "step": fd.step, "time": fd.time}
            if count == 0:
                bufs["frames"].write("frame,step,time,energy,t1_count\n")
                bufs["cells"].write(",".join([*head, *fd.cells]) + "\n")
                bufs["edges"].write(",".join([*head, *fd.edges]) + "\n")
            bufs["frames"].write(f"{fd.index},{fd.step},{fd.time:.10g},{fd.energy:.10g},"
                                 f"{fd.t1_count}\n")
            _rows(bufs["cells"], head, {k: v.tolist() for k, v in fd.cells.items()})
            _rows(bufs["edges"], head, {k: v.tolist() for k, v in fd.edges.items()})
    written = []
    for name, buf in bufs.items():
        write_text(out / f"{name}.csv", buf.getvalue())
        written.append(out / f"{name}.csv")
    return written
