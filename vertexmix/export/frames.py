"""What every export format writes for one frame: cells, edges and unwrapped polygons.

Per cell ``c`` (arrays of length Nc, in vertexmix's cell order):

* ``type`` (0/1), ``n_sides``, ``area`` A_c (<A0>), ``perimeter`` P_c (sqrt(<A0>)),
  ``shape_index`` q_c = P_c / sqrt(A_c), ``x``, ``y`` (area-weighted centroid, in the box);
* ``pressure`` Pi_c = -2 Ka (A_c - A0_c) (energy per area,
  :func:`vertexmix.landscape.tension.cell_pressures`);
* ``local_dp`` DP_c = 2 (N_s/N_t - 1/2) (paper eq. 3 before the average);
* for self-propelled cells (a trajectory with polarity frames): ``polarity``, the angle
  theta_c of the propulsion direction wrapped to [-pi, pi) (radians), and its unit vector
  ``polarity_x`` = cos theta_c, ``polarity_y`` = sin theta_c.

Per unique edge ``e`` (Ne): its vertices ``v0 < v1``, the cells on either side
``cell_a < cell_b``, ``length``, the line tension ``tension`` T_e (energy per length,
:func:`vertexmix.landscape.tension.edge_tensions`) and ``heterotypic`` (0/1).

Polygons: the vertices of each cell unwrapped as a chain, each vertex at the minimum image
of its edge from the one before it, starting from the first vertex
(:func:`vertexmix.engine.geometry.unwrapped_polygons`), so each cell is one whole polygon; the
first vertex lies in the box, the others may lie up to one cell size outside it.
Each polygon has its own copy of its vertices (``point_vertex`` maps them back to the
shared vertex ids), since a vertex on the boundary has a different unwrapped position in
each of its cells.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.mixing import local_demixing
from ..base.errors import ConfigError
from ..engine.geometry import (
    cell_areas_perimeters,
    cell_centroids,
    min_image_vectors,
    unwrapped_polygons,
)
from ..files import Trajectory
from ..landscape.tension import cell_pressures, edge_tensions

if TYPE_CHECKING:
    from ..engine.model import VertexModel
    from ..engine.tissue import Tissue

TrajectoryLike = Trajectory | str | os.PathLike
"""What the exporters take: an open :class:`~vertexmix.files.Trajectory` or the path of one."""


@dataclass
class FrameData:
    """One frame ready to write: its place in the trajectory, cells, edges, polygons."""

    index: int
    step: int
    time: float
    energy: float
    t1_count: int
    box: np.ndarray
    positions: np.ndarray  # (Nv, 2) vertex positions, in the box
    cells: dict[str, np.ndarray]
    edges: dict[str, np.ndarray]
    points: np.ndarray  # (M, 2) unwrapped polygon vertices, cell after cell
    offsets: np.ndarray  # (Nc + 1,) polygon c is points[offsets[c]:offsets[c + 1]]
    point_vertex: np.ndarray  # (M,) the vertex id of each point
    segments: np.ndarray  # (Ne, 2, 2) edge end points, the second unwrapped from the first


def frame_data(tissue: Tissue, model: VertexModel, *, index: int = 0, step: int = 0,
               time: float = 0.0, energy: float = float("nan"), t1_count: int = 0,
               polarity: np.ndarray | None = None) -> FrameData:
    """Cells, edges and polygons of ``tissue`` under ``model`` (module doc); ``polarity``:
    the cells' polarity angles (radians, any winding), for self-propelled cells."""
    areas, perims = cell_areas_perimeters(tissue)
    centres = cell_centroids(tissue)
    types = tissue.cell_types
    cells = {
        "cell_id": np.arange(tissue.n_cells, dtype=np.int64),
        "type": types.astype(np.int64),
        "n_sides": tissue.cell_nverts.astype(np.int64),
        "area": areas,
        "perimeter": perims,
        "shape_index": perims / np.sqrt(areas),
        "pressure": cell_pressures(tissue, model),
        "local_dp": local_demixing(types, tissue.cell_neighbor_pairs()),
        "x": centres[:, 0],
        "y": centres[:, 1],
    }
    if polarity is not None:
        theta = np.asarray(polarity, dtype=np.float64)
        if theta.shape != (tissue.n_cells,):
            raise ConfigError(f"polarity: expected {tissue.n_cells} angles, one per cell, "
                              f"got shape {theta.shape}")
        cells["polarity"] = (theta + np.pi) % (2 * np.pi) - np.pi
        cells["polarity_x"] = np.cos(theta)
        cells["polarity_y"] = np.sin(theta)
    et = edge_tensions(tissue, model)
    pos, box = tissue.positions, tissue.box
    a = pos[et.vertices[:, 0]]
    b = a + min_image_vectors(pos[et.vertices[:, 1]] - a, box)
    edges = {
        "v0": et.vertices[:, 0].astype(np.int64),
        "v1": et.vertices[:, 1].astype(np.int64),
        "cell_a": et.cells[:, 0].astype(np.int64),
        "cell_b": et.cells[:, 1].astype(np.int64),
        "length": np.linalg.norm(b - a, axis=1),
        "tension": et.tension,
        "heterotypic": et.heterotypic.astype(np.int64),
    }
    polys = unwrapped_polygons(tissue)
    n = tissue.cell_nverts.astype(np.int64)
    k = np.arange(tissue.cell_vertices.shape[1])
    return FrameData(
        index=index, step=step, time=time, energy=energy, t1_count=t1_count,
        box=np.asarray(box, dtype=np.float64), positions=pos, cells=cells, edges=edges,
        points=np.concatenate(polys), offsets=np.concatenate([[0], np.cumsum(n)]),
        point_vertex=tissue.cell_vertices[k[None, :] < n[:, None]].astype(np.int64),
        segments=np.stack([a, b], axis=1),
    )


def frame_indices(n_frames: int, spec: str | None) -> range:
    """The frames selected by ``spec``: ``None`` (all), ``"A:B[:S]"`` (a Python slice, empty
    fields allowed, negative numbers from the end) or one frame number ``"K"``."""
    if spec is None or spec == "":
        return range(n_frames)
    try:
        parts = [int(v) if v.strip() else None for v in str(spec).split(":")]
    except ValueError:
        raise ConfigError(f"frames: expected A:B[:S] or one frame number, got {spec!r}") \
            from None
    if len(parts) == 1:
        k = parts[0]
        if k is None or not -n_frames <= k < n_frames:
            raise ConfigError(f"frames: frame {spec} out of range (0..{n_frames - 1})")
        return range(k % n_frames, k % n_frames + 1)
    if len(parts) > 3 or (len(parts) == 3 and parts[2] is not None and parts[2] < 1):
        raise ConfigError(f"frames: expected A:B[:S] with a positive step S, got {spec!r}")
    chosen = range(n_frames)[slice(*parts)]
    if len(chosen) == 0:
        raise ConfigError(f"frames: {spec!r} selects no frame of the {n_frames}")
    return chosen


def output_folder(out: str | os.PathLike) -> Path:
    """The export folder ``out``, created if missing; a path that exists and is not a
    folder is one ``ConfigError`` naming ``out``."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


@contextlib.contextmanager
def opened(traj: TrajectoryLike) -> Iterator[Trajectory]:
    """``traj`` itself if it is an open :class:`Trajectory`, else the file it names."""
    if isinstance(traj, Trajectory):
        yield traj
        return
    with Trajectory(traj) as tr:
        yield tr


def iter_frames(traj: Trajectory, frames: str | None = None, *,
                progress: bool = False) -> Iterator[FrameData]:
    """Yield :class:`FrameData` for the frames ``frames`` (:func:`frame_indices`) of an
    open trajectory, with a progress bar on stderr when ``progress``."""
    from ..base.progress import track

    chosen = frame_indices(len(traj), frames)
    steps, times = traj.steps, traj.times
    energies, t1s = traj.energies, traj.t1_counts
    for i in track(chosen, enabled=progress, desc="export", unit="frame"):
        yield frame_data(traj.tissue(i), traj.model, index=i, step=int(steps[i]),
                         time=float(times[i]), energy=float(energies[i]),
                         t1_count=int(t1s[i]),
                         polarity=traj.polarity(i) if traj.has_polarity else None)
