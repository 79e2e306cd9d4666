"""Nuclei tables: CSV files with one row per nucleus, read with strict validation.

Format (header row required, columns in any order, extra columns kept as floats when
numeric and ignored otherwise)::

    frame,x,y,type[,id][,area,intensity,intensity_raw,p_type1]

* ``frame``: whole number >= 0 (the time point; time = frame * time step);
* ``x``, ``y``: nucleus centre in px (``x`` = column, ``y`` = row), finite numbers;
* ``type``: 0 or 1;
* ``id``: optional whole-number label of the nucleus (e.g. a track id).

CellProfiler output can be read by naming its columns, e.g. ``columns={"frame":
"ImageNumber", "x": "Location_Center_X", "y": "Location_Center_Y", "type": "Class"}``.
Any problem (a missing column, a non-numeric or non-finite coordinate, a type other than
0/1, an empty table) raises :class:`ConfigError` naming the file, the column and the line.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import write_text
from ..errors import ConfigError

REQUIRED = ("frame", "x", "y", "type")
OPTIONAL_FLOAT = ("area", "intensity", "intensity_raw", "p_type1")


@dataclass
class NucleiTable:
    """Nuclei of all frames, one entry per nucleus (row); ``extra`` holds further numeric
    columns (``area`` px^2, ``intensity`` ...)."""

    frame: np.ndarray
    x: np.ndarray
    y: np.ndarray
    type: np.ndarray
    id: np.ndarray | None = None
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    source: str = "table"

    def __len__(self) -> int:
        return int(self.frame.shape[0])

    @property
    def frames(self) -> np.ndarray:
        """The distinct frame numbers, sorted."""
        return np.unique(self.frame)

    def select(self, frame: int) -> tuple[np.ndarray, np.ndarray]:
        """Points ``(N, 2)`` px and types ``(N,)`` of one frame."""
        m = self.frame == frame
        return np.column_stack([self.x[m], self.y[m]]), self.type[m]


def _number(text: str, where: str, column: str, integer: bool = False) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"{where}, column {column!r}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ConfigError(f"{where}, column {column!r}: {text!r} is not a finite number")
    if integer and v != int(v):
        raise ConfigError(f"{where}, column {column!r}: {text!r} is not a whole number")
    return v


def read_nuclei_csv(path: str | Path, columns: Mapping[str, str] | None = None) -> NucleiTable:
    """Read a nuclei table (module docstring). ``columns`` maps the standard names
    (``frame``, ``x``, ``y``, ``type``, ``id``) to the file's own column names."""
    path = Path(path)
    names = {k: k for k in (*REQUIRED, "id")}
    names.update(columns or {})
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such table file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text (CSV) file") from None
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if not header:
        raise ConfigError(f"{path}: empty file (expected a header row with columns "
                          f"{', '.join(REQUIRED)})")
    header = [h.strip() for h in header]
    missing = [names[k] for k in REQUIRED if names[k] not in header]
    if missing:
        raise ConfigError(f"{path}: missing column(s) {', '.join(map(repr, missing))} "
                          f"(found {', '.join(map(repr, header))}); required: "
                          f"{', '.join(names[k] for k in REQUIRED)}")
    col = {k: header.index(names[k]) for k in (*REQUIRED, "id") if names[k] in header}
    extra_cols = [(h, i) for i, h in enumerate(header)
                  if h and i not in col.values()]
    rows: dict[str, list[float]] = {k: [] for k in col}
    extras: dict[str, list[float]] = {h: [] for h, _ in extra_cols}
    numeric_extra = {h: True for h, _ in extra_cols}
    for lineno, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        where = f"{path}, line {lineno}"
        if len(row) < len(header):
            raise ConfigError(f"{where}: {len(row)} fields, expected {len(header)} "
                              f"({', '.join(header)})")
        for k, i in col.items():
            v = _number(row[i].strip(), where, names[k], integer=k in ("frame", "type", "id"))
            if k == "frame" and v < 0:
                raise ConfigError(f"{where}, column {names[k]!r}: frame must be >= 0, got {v:g}")
            if k == "type" and v not in (0.0, 1.0):
                raise ConfigError(f"{where}, column {names[k]!r}: type must be 0 or 1, "
                                  f"got {row[i].strip()!r}")
            rows[k].append(v)
        for h, i in extra_cols:
            if numeric_extra[h]:
                try:
                    extras[h].append(float(row[i]))
                except ValueError:
                    numeric_extra[h] = False
    if not rows["frame"]:
        raise ConfigError(f"{path}: the table has a header but no rows (no nuclei)")
    ident = np.asarray(rows["id"], dtype=np.int64) if "id" in rows else None
    return NucleiTable(
        frame=np.asarray(rows["frame"], dtype=np.int64),
        x=np.asarray(rows["x"], dtype=np.float64), y=np.asarray(rows["y"], dtype=np.float64),
        type=np.asarray(rows["type"], dtype=np.int32), id=ident,
        extra={h: np.asarray(v) for h, v in extras.items() if numeric_extra[h]},
        source=str(path))


def write_nuclei_csv(path: str | Path, table: NucleiTable) -> None:
    """Write a nuclei table (atomically); ``id`` and the ``extra`` columns when present."""
    cols = ["frame", "x", "y", "type"] + (["id"] if table.id is not None else [])
    extra = [k for k in table.extra]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols + extra)
    data = [table.frame, table.x, table.y, table.type]
    if table.id is not None:
        data.append(table.id)
    data += [table.extra[k] for k in extra]
    fmt = ["{:d}", "{:.3f}", "{:.3f}", "{:d}"] + (["{:d}"] if table.id is not None else [])
    fmt += ["{:.6g}"] * len(extra)
    for vals in zip(*data, strict=True):
        w.writerow([f.format(int(v) if f == "{:d}" else float(v))
                    for f, v in zip(fmt, vals, strict=True)])
    write_text(path, buf.getvalue())


def table_from_frames(frames: list[tuple[int, np.ndarray, np.ndarray, dict[str, np.ndarray]]]
                      ) -> NucleiTable:
    """Assemble a table from ``(frame, points, types, extra)`` per frame; ids count the
    nuclei of each frame from 0."""
    fr, xs, ys, ts, ids = [], [], [], [], []
    extra: dict[str, list[np.ndarray]] = {}
    for f, pts, typ, ex in frames:
        n = len(typ)
        fr.append(np.full(n, f, dtype=np.int64))
        xs.append(pts[:, 0])
        ys.append(pts[:, 1])
        ts.append(np.asarray(typ, dtype=np.int32))
        ids.append(np.arange(n, dtype=np.int64))
        for k, v in ex.items():
            extra.setdefault(k, []).append(np.asarray(v, dtype=np.float64))

    def cat(a, dt):
        return np.concatenate(a) if a else np.zeros(0, dt)

    return NucleiTable(cat(fr, np.int64), cat(xs, float), cat(ys, float), cat(ts, np.int32),
                       cat(ids, np.int64), {k: np.concatenate(v) for k, v in extra.items()})
