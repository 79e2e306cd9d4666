"""GSD export (HOOMD schema) for OVITO, HOOMD-blue and freud users.

``OUT/trajectory.gsd``, one GSD frame per exported frame (``configuration/step`` is the
simulation step). Particles, in this order:

* ``Nc`` cell centres (area-weighted centroids), of particle type ``type0`` or ``type1``
  (the cell type), with ``diameter = 2 sqrt(A_c / pi)`` (a disc of the cell's area);
* ``Nv`` vertices of the tiling, of type ``vertex``, ``diameter`` 0.1.

Bonds join the vertex particles along every edge of the tiling, of bond type
``homotypic0``, ``homotypic1`` or ``heterotypic``: OVITO draws them, across the periodic
boundary, as the cell outlines. GSD's ``particles/type_shapes`` gives one shape per
particle *type*, so it cannot hold a polygon per cell; the polygons are these bonds
instead. Per-particle and per-bond quantities go to the ``log`` chunks, which OVITO
loads as particle and bond properties: ``log/particles/{area, perimeter, shape_index,
pressure, local_dp}`` (NaN on vertex particles) and ``log/bonds/{tension, length}``;
per frame ``log/vertexmix/{time, energy, t1_count}``. Self-propelled cells also have
``log/particles/polarity`` (the angle, radians) and their polarity as the cell particles'
``orientation``, the quaternion ``(cos theta/2, 0, 0, sin theta/2)`` of a rotation by theta
about z, which OVITO shows as the particles' direction (vertices: the identity).

The box is 2D (``Lz = 0``, ``dimensions = 2``). GSD boxes are centred on the origin, so
positions are shifted by ``-L/2``: vertexmix's ``[0, Lx) x [0, Ly)`` becomes
``[-Lx/2, Lx/2) x [-Ly/2, Ly/2)``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..base.atomic import atomic_path
from .frames import FrameData, TrajectoryLike, iter_frames, opened, output_folder

if TYPE_CHECKING:
    import gsd.hoomd

PARTICLE_TYPES = ["type0", "type1", "vertex"]
BOND_TYPES = ["homotypic0", "homotypic1", "heterotypic"]
VERTEX_DIAMETER = 0.1
CELL_LOGS = ("area", "perimeter", "shape_index", "pressure", "local_dp")


def gsd_frame(fd: FrameData) -> gsd.hoomd.Frame:
    """One frame as a :class:`gsd.hoomd.Frame` (module doc)."""
    from ..base.optional import require

    hoomd = require("gsd.hoomd")
    c = fd.cells
    nc, nv = c["type"].size, fd.positions.shape[0]
    half = fd.box / 2
    frame = hoomd.Frame()
    frame.configuration.step = fd.step
    frame.configuration.box = [fd.box[0], fd.box[1], 0.0, 0.0, 0.0, 0.0]
    frame.configuration.dimensions = 2
    xy = np.concatenate([np.column_stack([c["x"], c["y"]]), fd.positions]) - half
    p = frame.particles
    p.N = nc + nv
    p.types = PARTICLE_TYPES
    p.typeid = np.concatenate([c["type"], np.full(nv, 2)]).astype(np.uint32)
    p.position = np.column_stack([xy, np.zeros(nc + nv)]).astype(np.float32)
    p.diameter = np.concatenate([2 * np.sqrt(c["area"] / np.pi),
                                 np.full(nv, VERTEX_DIAMETER)]).astype(np.float32)
    e = fd.edges
    b = frame.bonds
    b.N = e["v0"].size
    b.types = BOND_TYPES
    kind = np.where(e["heterotypic"] == 1, 2, c["type"][np.maximum(e["cell_a"], 0)])
    b.typeid = kind.astype(np.uint32)
    b.group = (np.column_stack([e["v0"], e["v1"]]) + nc).astype(np.uint32)
    if "polarity" in c:  # a rotation by theta about z: q = (cos theta/2, 0, 0, sin theta/2)
        q = np.zeros((nc + nv, 4))
        q[:, 0] = 1.0
        q[:nc, 0] = np.cos(c["polarity"] / 2)
        q[:nc, 3] = np.sin(c["polarity"] / 2)
        p.orientation = q.astype(np.float32)
    pad = np.full(nv, np.nan)
    frame.log = {f"particles/{k}": np.concatenate([c[k], pad]) for k in CELL_LOGS + (
        ("polarity",) if "polarity" in c else ())}
    frame.log.update({"bonds/tension": e["tension"], "bonds/length": e["length"],
                      "vertexmix/time": np.array([fd.time]),
                      "vertexmix/energy": np.array([fd.energy]),
                      "vertexmix/t1_count": np.array([fd.t1_count], dtype=np.int64)})
    return frame


def write_gsd(traj: TrajectoryLike, out: str | os.PathLike, frames: str | None = None, *,
              progress: bool = False) -> list[Path]:
    """Write the frames ``frames`` of ``traj`` to ``out/trajectory.gsd`` (module doc)."""
    from ..base.optional import require

    hoomd = require("gsd.hoomd")
    out = output_folder(out)
    path = out / "trajectory.gsd"
    with opened(traj) as tr, atomic_path(path) as tmp:
        with hoomd.open(name=str(tmp), mode="w") as f:
            for fd in iter_frames(tr, frames, progress=progress):
                f.append(gsd_frame(fd))
    return [path]
