"""HDF5 trajectories and checkpoints.

Trajectory schema (``attrs["schema"] == "vertexmix-trajectory"``, version 2; the full
table with units is docs/formats.md)::

    /                      attrs: schema, version, created_by, units (JSON), box,
                                  model (JSON), integrator (JSON), config (JSON, may be "{}")
    /cell_types            (Nc,) int32
    /frames/step           (F,) int64       /frames/time      (F,) float64
    /frames/energy         (F,) float64     /frames/t1_count  (F,) int64
    /frames/positions      (F, Nv, 2) float64
    /frames/cell_vertices  (F, Nc, MAX_SIDES) int32 (gzip; -1 padding)
    /frames/cell_nverts    (F, Nc) int32 (gzip)
    /series/<name>/step    (S,) int64       /series/<name>/value  (S, ...) float64

Only filters every HDF5 build has (gzip, shuffle) are used, so h5dump, HDFView, MATLAB
and ParaView read every dataset; version-1 files (LZF-compressed topology, readable
through h5py only) still open. Frames are appended to resizable datasets and flushed one
by one; ``frames/step`` is written last, so its length is the number of complete frames.
``vertex_cells`` is not stored: it is rebuilt from ``cell_vertices``. A checkpoint is one
small HDF5 file with the full state (topology, positions, step, T1 count and the random
generator's ``bit_generator.state``), written atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .atomic import atomic_path, no_room_reason, output_error
from .dynamics import Brownian
from .errors import FrameError, OutputError, TrajectoryError
from .model import VertexModel
from .tissue import Tissue
from .validate import writable_bytes

SCHEMA = "vertexmix-trajectory"
CHECKPOINT_SCHEMA = "vertexmix-checkpoint"
VERSION = 2
"""Trajectory schema version written; :data:`READABLE_VERSIONS` are read."""
READABLE_VERSIONS = {SCHEMA: (1, 2), CHECKPOINT_SCHEMA: (1,)}
CHECKPOINT_VERSION = 1
UNITS = {"length": "sqrt(<A0>)", "area": "<A0>", "time": "tau (mu = 1)",
         "energy": "Kp <A0>", "positions": "length", "box": "length", "frames/time": "time",
         "frames/energy": "energy"}
"""Units of the stored quantities (docs/model.md): lengths in the square root of the mean
preferred area, energies in Kp <A0>, time in tau; ids and counts are dimensionless."""
FRAME_FIELDS = ("step", "time", "energy", "t1_count", "positions", "cell_vertices",
                "cell_nverts")


def vertex_cells_from(cell_vertices: np.ndarray, cell_nverts: np.ndarray, n_vertices: int
                      ) -> np.ndarray:
    """Rebuild ``vertex_cells`` (Nv, 3) from the cell lists (-1 where fewer than 3 cells)."""
    k = np.arange(cell_vertices.shape[1])
    valid = k[None, :] < cell_nverts[:, None]
    ids = cell_vertices[valid]
    if ids.size and (ids.min() < 0 or ids.max() >= n_vertices):
        bad = int(ids.max() if ids.max() >= n_vertices else ids.min())
        raise TrajectoryError(f"vertex id {bad} in cell_vertices is out of range for "
                              f"{n_vertices} vertices")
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
    if p.is_dir():
        raise TrajectoryError(f"{p}: is a folder, not an HDF5 file")
    if mode in ("r", "r+") and not p.exists():
        raise TrajectoryError(f"{p}: no such file")
    try:
        return h5py.File(p, mode)
    except OSError as exc:
        text = str(exc)
        if "unable to lock file" in text or "errno = 11" in text:
            from .claim import read_owner

            owner = read_owner(p.parent)
            who = f"process {owner['pid']} on {owner['host']}" if owner else "another process"
            raise TrajectoryError(f"{p}: is in use by {who} (a run is writing it); wait for "
                                  "it to finish, or read a copy") from None
        if no_room_reason(exc):
            raise output_error(p, exc) from None
        raise TrajectoryError(
            f"{p}: cannot be read as HDF5 (truncated or corrupt?): {text.splitlines()[0]}"
        ) from None


_GZIP = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
_METADATA_MARGIN = 128 * 1024
"""Bytes kept free beyond the data of a write (HDF5 metadata: chunk indices, headers)."""


def ensure_room(path, n_bytes: int) -> None:
    """Refuse a write of about ``n_bytes`` into ``path`` that the disk (or ``ulimit -f``)
    cannot take, *before* writing: HDF5 leaves a file it failed to write unreadable (and
    may crash closing it), so a full disk is caught here, with the file still intact."""
    room = writable_bytes(path)
    if n_bytes + _METADATA_MARGIN > room:
        reason = "File too large" if _fsize_limited() else "No space left on device"
        raise OutputError(f"{path}: cannot be written: {reason} (the next write needs about "
                          f"{n_bytes + _METADATA_MARGIN:,} bytes, {max(room, 0):,} are left; "
                          "files written before are intact)")


def _fsize_limited() -> bool:
    try:
        import resource
    except ImportError:  # pragma: no cover
        return False
    return resource.getrlimit(resource.RLIMIT_FSIZE)[0] != resource.RLIM_INFINITY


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
            f = _open(self.path, "w")
            f.attrs["schema"] = SCHEMA
            f.attrs["version"] = VERSION
            f.attrs["created_by"] = f"vertexmix {__version__}"
            f.attrs["units"] = json.dumps(UNITS)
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
                ("cell_vertices", (nc, ms), np.int32, _GZIP),
                ("cell_nverts", (nc,), np.int32, _GZIP),
            ):
                chunk = (1,) + shape if shape else (1024,)
                g.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape,
                                 dtype=dtype, chunks=chunk, **kw)
            f.create_group("series")
            f.flush()
        else:
            f = _open(self.path, "r+")
            _check_schema(f, self.path, SCHEMA)
            _check_frames(f, self.path)
        self.file = f
        self._broken = False

    def __call__(self, sim) -> None:
        g = self.file["frames"]
        n = g["step"].shape[0]
        t = sim.tissue
        values = {
            "time": sim.time, "energy": sim.energy, "t1_count": sim.t1_count,
            "positions": t.positions, "cell_vertices": t.cell_vertices,
            "cell_nverts": t.cell_nverts, "step": sim.step,
        }
        ensure_room(self.path, 2 * (t.positions.nbytes + t.cell_vertices.nbytes
                                    + t.cell_nverts.nbytes) + 64)
        try:
            for name, value in values.items():  # step last: its length counts whole frames
                ds = g[name]
                ds.resize(n + 1, axis=0)
                ds[n] = value
            self.file.flush()
        except (OSError, RuntimeError) as exc:
            raise self._failed(exc, f"frame of step {sim.step}") from None

    def _failed(self, exc: Exception, what: str) -> Exception:
        """The error for a write HDF5 could not do (:func:`ensure_room` failed to foresee
        it: another process filled the disk). The file is not closed again, which could
        crash HDF5; the frames flushed before are usually readable."""
        self._broken = True
        if not no_room_reason(exc):
            return TrajectoryError(f"{self.path}: cannot write the {what}: "
                                   f"{str(exc).splitlines()[0]}")
        return output_error(self.path, exc)

    def append_series(self, name: str, step: int, value) -> None:
        """Append one sample of a named time series (a scalar or a fixed-shape array)."""
        value = np.asarray(value, dtype=np.float64)
        ensure_room(self.path, 2 * value.nbytes + 64)
        s = self.file["series"]
        if name not in s:
            grp = s.create_group(name)
            grp.create_dataset("value", shape=(0,) + value.shape, maxshape=(None,) + value.shape,
                               dtype=np.float64, chunks=(64,) + value.shape)
            grp.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64,
                               chunks=(64,))
        grp = s[name]
        n = grp["step"].shape[0]
        try:
            grp["value"].resize(n + 1, axis=0)
            grp["value"][n] = value
            grp["step"].resize(n + 1, axis=0)
            grp["step"][n] = step
            self.file.flush()
        except (OSError, RuntimeError) as exc:
            raise self._failed(exc, f"series {name!r} at step {step}") from None

    def close(self) -> None:
        """Close the file (not after a write HDF5 failed: see :meth:`_failed`)."""
        if self.file.id.valid and not self._broken:
            self.file.close()


def _check_schema(f: h5py.File, path, schema: str) -> None:
    if f.attrs.get("schema") != schema:
        raise TrajectoryError(f"{path}: not a {schema} file (schema attribute missing or wrong)")
    version = f.attrs.get("version")
    if version not in READABLE_VERSIONS[schema]:
        raise TrajectoryError(f"{path}: unsupported {schema} version {version} (this "
                              f"vertexmix reads {READABLE_VERSIONS[schema]})")


def _kept(steps: np.ndarray, step: int, period: int) -> int:
    """How many leading samples a run resumed at ``step`` keeps: those before ``step``, and
    the one at ``step`` if the run wrote it on its period (then it is not written again)."""
    keep_at = step > 0 and period > 0 and step % period == 0
    return int(np.searchsorted(steps, step, side="right" if keep_at else "left"))


def truncate_trajectory(path, step: int, frame_period: int, series_period: int = 0) -> int:
    """Cut a trajectory back to what a run at ``step`` (its checkpoint) had written, so that
    continuing from there writes the same frames as an uninterrupted run: the frames before
    ``step``, and the one at ``step`` when ``step`` is a positive multiple of
    ``frame_period`` (a final frame off the period, or the frame of step 0, is written again
    by the resumed run). Series samples likewise with ``series_period``. Returns the number
    of frames kept."""
    with _open(path, "r+") as f:
        _check_schema(f, path, SCHEMA)
        _check_frames(f, path)
        g = f["frames"]
        n = min(ds.shape[0] for ds in g.values())
        frames = _kept(g["step"][:n], step, frame_period)
        for ds in g.values():
            ds.resize(frames, axis=0)
        for grp in f.get("series", {}).values():
            m = min(grp["step"].shape[0], grp["value"].shape[0])
            keep = _kept(grp["step"][:m], step, series_period)
            grp["step"].resize(keep, axis=0)
            grp["value"].resize(keep, axis=0)
    return frames


def _check_frames(f: h5py.File, path) -> None:
    missing = [n for n in FRAME_FIELDS if f"frames/{n}" not in f]
    if missing:
        raise TrajectoryError(f"{path}: not a complete vertexmix trajectory (no "
                              f"frames/{missing[0]} dataset)")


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
        _check_frames(self.file, self.path)
        g = self.file["frames"]
        self._n = int(min(g[name].shape[0] for name in FRAME_FIELDS))
        if self._n == 0:
            raise TrajectoryError(f"{self.path}: the trajectory has no frames")
        try:
            self.box = np.asarray(self.file.attrs["box"], dtype=np.float64)
            self.cell_types = self.file["cell_types"][:]
            self.model = VertexModel(**json.loads(self.file.attrs["model"]))
            self.integrator = Brownian(**json.loads(self.file.attrs["integrator"]))
            self.config = json.loads(self.file.attrs.get("config", "{}"))
        except (KeyError, TypeError, ValueError) as exc:  # ConfigError is a ValueError
            self.close()
            raise TrajectoryError(f"{self.path}: not a complete vertexmix trajectory "
                                  f"({type(exc).__name__}: {exc})") from None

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
            raise FrameError(f"{self.path}: frame {i} out of range: the trajectory has "
                             f"{self._n} frames (0..{self._n - 1}, or -1..-{self._n})")
        return j

    def tissue(self, i: int) -> Tissue:
        """Frame ``i`` as a :class:`Tissue` (negative ``i`` counts from the end)."""
        j = self._index(i)
        g = self.file["frames"]
        cv = g["cell_vertices"][j]
        nverts = g["cell_nverts"][j]
        pos = g["positions"][j]
        try:
            vc = vertex_cells_from(cv, nverts, pos.shape[0])
        except TrajectoryError as exc:
            raise TrajectoryError(f"{self.path}: frame {i}: {exc}") from None
        return Tissue(self.box, pos, cv, nverts, vc, self.cell_types)

    def iter_tissues(self, start: int = 0, stop: int | None = None, step: int = 1):
        """Yield the frames ``start:stop:step`` one at a time."""
        for i in range(*slice(start, stop, step).indices(self._n)):
            yield self.tissue(i)

    def series_names(self) -> list[str]:
        return sorted(self.file.get("series", {}).keys())

    def series(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``(steps, values)`` of a time series stored by a live analyser."""
        if name not in self.series_names():
            raise TrajectoryError(f"{self.path}: no time series named {name!r} "
                                  f"(has: {', '.join(self.series_names()) or 'none'})")
        grp = self.file["series"][name]
        n = min(grp["step"].shape[0], grp["value"].shape[0])
        return grp["step"][:n], grp["value"][:n]


# ---------------------------------------------------------------------------- checkpoints
def write_checkpoint(path, sim, config: dict | None = None) -> None:
    """Write the full state of ``sim`` atomically to ``path``."""
    t = sim.tissue
    ensure_room(path, sum(getattr(t, n).nbytes for n in ("positions", "cell_vertices",
                                                         "cell_nverts", "vertex_cells",
                                                         "cell_types")) + 4096)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["schema"] = CHECKPOINT_SCHEMA
        f.attrs["version"] = CHECKPOINT_VERSION
        f.attrs["created_by"] = f"vertexmix {__version__}"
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
    try:
        tissue = Tissue(**arrays)
        kind = str(attrs["rng_kind"])
        if kind not in _BIT_GENERATORS:
            raise ValueError(f"unknown random generator {kind!r}")
        bit_gen = getattr(np.random, kind)()
        bit_gen.state = json.loads(attrs["rng_state"])
        model = VertexModel(**json.loads(attrs["model"]))
        integrator = Brownian(**json.loads(attrs["integrator"]))
        step, t1_count = int(attrs["step"]), int(attrs["t1_count"])
        config = json.loads(attrs["config"])
    except (KeyError, TypeError, ValueError) as exc:  # ConfigError is a ValueError
        raise TrajectoryError(f"{path}: incomplete or damaged checkpoint "
                              f"({type(exc).__name__}: {exc})") from None
    sim = Simulation(tissue, model, integrator, rng=np.random.Generator(bit_gen), step=step,
                     t1_count=t1_count)
    return sim, config


_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


class CheckpointWriter:
    """An operation that writes a checkpoint every ``period`` steps (atomically)."""

    def __init__(self, path, period: int, config: dict | None = None) -> None:
        self.path = Path(path)
        self.period = int(period)
        self.config = config

    def __call__(self, sim) -> None:
        write_checkpoint(self.path, sim, self.config)
