"""HDF5 trajectories and checkpoints.

Trajectory schema (``attrs["schema"] == "vertexmix-trajectory"``, version 1)::

    /                      attrs: schema, version, box, model (JSON), integrator (JSON),
                                  config (JSON of the run configuration, may be "{}")
    /cell_types            (Nc,) int32
    /frames/step           (F,) int64       /frames/time      (F,) float64
    /frames/energy         (F,) float64     /frames/t1_count  (F,) int64
    /frames/positions      (F, Nv, 2) float64
    /frames/cell_vertices  (F, Nc, MAX_SIDES) int32 (lzf-compressed; -1 padding)
    /frames/cell_nverts    (F, Nc) int32
    /series/<name>/step    (S,) int64       /series/<name>/value  (S, ...) float64

Frames are appended to resizable datasets and flushed one by one; ``frames/step`` is
written last, so its length is the number of complete frames. ``vertex_cells`` is not
stored: it is rebuilt from ``cell_vertices``. A checkpoint is one small HDF5 file with
the full state (topology, positions, step, T1 count and the random generator's
``bit_generator.state``), written atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from .atomic import atomic_path
from .dynamics import Brownian
from .errors import TrajectoryError
from .model import VertexModel
from .tissue import Tissue

SCHEMA = "vertexmix-trajectory"
CHECKPOINT_SCHEMA = "vertexmix-checkpoint"
VERSION = 1


def vertex_cells_from(cell_vertices: np.ndarray, cell_nverts: np.ndarray, n_vertices: int
                      ) -> np.ndarray:
    """Rebuild ``vertex_cells`` (Nv, 3) from the cell lists (-1 where fewer than 3 cells)."""
    k = np.arange(cell_vertices.shape[1])
    valid = k[None, :] < cell_nverts[:, None]
    ids = cell_vertices[valid]
    owner = np.repeat(np.arange(cell_nverts.size, dtype=np.int32), cell_nverts)
    order = np.argsort(ids, kind="stable")
    ids, owner = ids[order], owner[order]
    out = np.full((n_vertices, 3), -1, dtype=np.int32)
    start = np.searchsorted(ids, np.arange(n_vertices))
    slot = np.arange(ids.size) - start[ids]
    if np.any(slot > 2):
        raise TrajectoryError("a vertex belongs to more than three cells")
    out[ids, slot] = owner
    return out


def _open(path, mode="r") -> h5py.File:
    p = Path(path)
    if mode == "r" and not p.exists():
        raise TrajectoryError(f"{p}: no such file")
    try:
        return h5py.File(p, mode)
    except OSError as exc:
        raise TrajectoryError(
            f"{p}: cannot be read as HDF5 (truncated or corrupt?): {exc}"
        ) from None


class TrajectoryWriter:
    """An operation that appends a frame every ``period`` steps to an HDF5 trajectory.

    ``mode="w"`` creates the file (refusing to overwrite unless ``overwrite``); ``"a"``
    reopens it for a resumed run after :func:`truncate_trajectory`.
    """

    def __init__(self, path, period: int, simulation, *, mode: str = "w",
                 config: dict | None = None, overwrite: bool = False) -> None:
        self.path = Path(path)
        self.period = int(period)
        t = simulation.tissue
        if mode == "w":
            if self.path.exists() and not overwrite:
                raise TrajectoryError(f"{self.path}: exists already (use --resume or --overwrite)")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            f = h5py.File(self.path, "w")
            f.attrs["schema"] = SCHEMA
            f.attrs["version"] = VERSION
            f.attrs["box"] = t.box
            f.attrs["model"] = json.dumps(simulation.model.as_dict())
            f.attrs["integrator"] = json.dumps(simulation.integrator.as_dict())
            f.attrs["config"] = json.dumps(config or {})
            f.create_dataset("cell_types", data=t.cell_types)
            g = f.create_group("frames")
            nv, nc, ms = t.n_vertices, t.n_cells, t.cell_vertices.shape[1]
            for name, shape, dtype, kw in (
                ("step", (), np.int64, {}),
                ("time", (), np.float64, {}),
                ("energy", (), np.float64, {}),
                ("t1_count", (), np.int64, {}),
                ("positions", (nv, 2), np.float64, {}),
                ("cell_vertices", (nc, ms), np.int32, {"compression": "lzf"}),
                ("cell_nverts", (nc,), np.int32, {"compression": "lzf"}),
            ):
                chunk = (1,) + shape if shape else (1024,)
                g.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape,
                                 dtype=dtype, chunks=chunk, **kw)
            f.create_group("series")
            f.flush()
        else:
            f = _open(self.path, "a")
            _check_schema(f, self.path, SCHEMA)
        self.file = f

    def __call__(self, sim) -> None:
        g = self.file["frames"]
        n = g["step"].shape[0]
        t = sim.tissue
        values = {
            "time": sim.time, "energy": sim.energy, "t1_count": sim.t1_count,
            "positions": t.positions, "cell_vertices": t.cell_vertices,
            "cell_nverts": t.cell_nverts,
        }
        for name, value in values.items():
            ds = g[name]
            ds.resize(n + 1, axis=0)
            ds[n] = value
        g["step"].resize(n + 1, axis=0)
        g["step"][n] = sim.step
        self.file.flush()

    def append_series(self, name: str, step: int, value) -> None:
        """Append one sample of a named time series (a scalar or a fixed-shape array)."""
        value = np.asarray(value, dtype=np.float64)
        s = self.file["series"]
        if name not in s:
            grp = s.create_group(name)
            grp.create_dataset("value", shape=(0,) + value.shape, maxshape=(None,) + value.shape,
                               dtype=np.float64, chunks=(64,) + value.shape)
            grp.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64,
                               chunks=(64,))
        grp = s[name]
        n = grp["step"].shape[0]
        grp["value"].resize(n + 1, axis=0)
        grp["value"][n] = value
        grp["step"].resize(n + 1, axis=0)
        grp["step"][n] = step
        self.file.flush()

    def close(self) -> None:
        if self.file.id.valid:
            self.file.close()


def _check_schema(f: h5py.File, path, schema: str) -> None:
    if f.attrs.get("schema") != schema:
        raise TrajectoryError(f"{path}: not a {schema} file (schema attribute missing or wrong)")
    if int(f.attrs.get("version", -1)) != VERSION:
        raise TrajectoryError(f"{path}: unsupported version {f.attrs.get('version')}")


def truncate_trajectory(path, last_step: int) -> None:
    """Drop the frames and series samples written after ``last_step`` (for a resume)."""
    with _open(path, "a") as f:
        _check_schema(f, path, SCHEMA)
        steps = f["frames/step"][:]
        keep = int(np.searchsorted(steps, last_step, side="right"))
        for ds in f["frames"].values():
            ds.resize(keep, axis=0)
        for grp in f["series"].values():
            n = int(np.searchsorted(grp["step"][:], last_step, side="right"))
            grp["step"].resize(n, axis=0)
            grp["value"].resize(n, axis=0)


class Trajectory:
    """Read access to a trajectory, frame by frame (frames are never all loaded at once).

    ``len(traj)``, ``traj.steps``, ``traj.times``, ``traj.energies``, ``traj.t1_counts``,
    ``traj.tissue(i)``, ``traj.iter_tissues(start, stop, step)``, ``traj.series(name)``,
    ``traj.model``, ``traj.integrator``, ``traj.config``. Use as a context manager.
    """

    def __init__(self, path) -> None:
        self.path = Path(path)
        self.file = _open(self.path)
        _check_schema(self.file, self.path, SCHEMA)
        g = self.file["frames"]
        self._n = int(min(ds.shape[0] for ds in g.values()))
        if self._n == 0:
            raise TrajectoryError(f"{self.path}: the trajectory has no frames")
        self.box = np.asarray(self.file.attrs["box"], dtype=np.float64)
        self.cell_types = self.file["cell_types"][:]
        self.model = VertexModel(**json.loads(self.file.attrs["model"]))
        self.integrator = Brownian(**json.loads(self.file.attrs["integrator"]))
        self.config = json.loads(self.file.attrs.get("config", "{}"))

    def __len__(self) -> int:
        return self._n

    def __enter__(self) -> Trajectory:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.file.id.valid:
            self.file.close()

    def _column(self, name: str) -> np.ndarray:
        return self.file["frames"][name][: self._n]

    @property
    def steps(self) -> np.ndarray:
        return self._column("step")

    @property
    def times(self) -> np.ndarray:
        return self._column("time")

    @property
    def energies(self) -> np.ndarray:
        return self._column("energy")

    @property
    def t1_counts(self) -> np.ndarray:
        return self._column("t1_count")

    @property
    def n_cells(self) -> int:
        return int(self.cell_types.size)

    def _index(self, i: int) -> int:
        j = i + self._n if i < 0 else i
        if not 0 <= j < self._n:
            raise IndexError(f"{self.path}: frame {i} out of range (0..{self._n - 1})")
        return j

    def tissue(self, i: int) -> Tissue:
        """Frame ``i`` as a :class:`Tissue` (negative ``i`` counts from the end)."""
        j = self._index(i)
        g = self.file["frames"]
        cv = g["cell_vertices"][j]
        nverts = g["cell_nverts"][j]
        pos = g["positions"][j]
        return Tissue(self.box, pos, cv, nverts, vertex_cells_from(cv, nverts, pos.shape[0]),
                      self.cell_types)

    def iter_tissues(self, start: int = 0, stop: int | None = None, step: int = 1):
        """Yield the frames ``start:stop:step`` one at a time."""
        for i in range(*slice(start, stop, step).indices(self._n)):
            yield self.tissue(i)

    def series_names(self) -> list[str]:
        return sorted(self.file["series"].keys())

    def series(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``(steps, values)`` of a time series stored by a live analyser."""
        if name not in self.file["series"]:
            raise TrajectoryError(f"{self.path}: no time series named {name!r} "
                                  f"(has: {', '.join(self.series_names()) or 'none'})")
        grp = self.file["series"][name]
        n = min(grp["step"].shape[0], grp["value"].shape[0])
        return grp["step"][:n], grp["value"][:n]


# ---------------------------------------------------------------------------- checkpoints
def write_checkpoint(path, sim, config: dict | None = None) -> None:
    """Write the full state of ``sim`` atomically to ``path``."""
    t = sim.tissue
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["schema"] = CHECKPOINT_SCHEMA
        f.attrs["version"] = VERSION
        f.attrs["step"] = sim.step
        f.attrs["t1_count"] = sim.t1_count
        f.attrs["model"] = json.dumps(sim.model.as_dict())
        f.attrs["integrator"] = json.dumps(sim.integrator.as_dict())
        f.attrs["rng_state"] = json.dumps(sim.rng.bit_generator.state)
        f.attrs["rng_kind"] = type(sim.rng.bit_generator).__name__
        f.attrs["config"] = json.dumps(config or {})
        for name in ("box", "positions", "cell_vertices", "cell_nverts", "vertex_cells",
                     "cell_types"):
            f.create_dataset(name, data=getattr(t, name))


def read_checkpoint(path):
    """Return ``(simulation, config)`` restored from a checkpoint file."""
    from .simulation import Simulation

    with _open(path) as f:
        _check_schema(f, path, CHECKPOINT_SCHEMA)
        try:
            arrays = {name: f[name][:] for name in ("box", "positions", "cell_vertices",
                                                    "cell_nverts", "vertex_cells", "cell_types")}
            attrs = dict(f.attrs)
        except KeyError as exc:
            raise TrajectoryError(f"{path}: incomplete checkpoint ({exc})") from None
    tissue = Tissue(**arrays)
    bit_gen = getattr(np.random, str(attrs["rng_kind"]))()
    bit_gen.state = json.loads(attrs["rng_state"])
    sim = Simulation(
        tissue,
        VertexModel(**json.loads(attrs["model"])),
        Brownian(**json.loads(attrs["integrator"])),
        rng=np.random.Generator(bit_gen),
        step=int(attrs["step"]),
        t1_count=int(attrs["t1_count"]),
    )
    return sim, json.loads(attrs["config"])


class CheckpointWriter:
    """An operation that writes a checkpoint every ``period`` steps (atomically)."""

    def __init__(self, path, period: int, config: dict | None = None) -> None:
        self.path = Path(path)
        self.period = int(period)
        self.config = config

    def __call__(self, sim) -> None:
        write_checkpoint(self.path, sim, self.config)
