"""Header layouts of the nuclei tables that other tools export, recognised from the header.

* **vertexmix** (and hand-made tables): one header row; standard names ``frame, x, y,
  type, id``.
* **CellProfiler** (ExportToSpreadsheet, per-object file): one header row of feature
  names beginning ``ImageNumber, ObjectNumber`` (``Location_Center_X``,
  ``Location_Center_Y``, ``Intensity_MeanIntensity_<image>`` ...). When several objects
  are exported into one file, CellProfiler writes two header rows, the object names
  (``Image, Nuclei, Nuclei ...``) above the feature names; the columns are then named
  ``<Object>_<feature>`` (``Nuclei_Location_Center_X``) except ``ImageNumber`` and
  ``ObjectNumber``. Defaults: ``frame = ImageNumber - 1`` (CellProfiler counts image sets
  from 1), ``id = ObjectNumber``, ``x``/``y`` the first ``...Location_Center_X/Y``
  column. CellProfiler's centres are pixel indices (0-based, pixel centres at integers),
  as vertexmix's.
* **TrackMate** (spots table exported as CSV, TrackMate 7 and later): the header row of
  feature keys (``LABEL, ID, TRACK_ID, QUALITY, POSITION_X, POSITION_Y, POSITION_Z,
  POSITION_T, FRAME, ..., MEAN_INTENSITY_CH1 ...``) is followed by up to three rows of
  feature names, short names and units (``(micron)``), which are skipped; older versions
  write the key row only. Defaults: ``frame = FRAME`` (from 0), ``x = POSITION_X``,
  ``y = POSITION_Y``, ``id = ID``. TrackMate positions are in the image's calibrated unit
  (the units row; ``(pixel)`` for an uncalibrated image): :attr:`Layout.unit`.

Neither tool writes a cell type: give its column (``--columns type=Metadata_Type``) or
classify the types from an intensity column (``--classify-column``). Comma- and
tab-separated files are both read.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field


@dataclass
class Layout:
    """How to read one table: its column names and where its data begin."""

    name: str
    """``vertexmix``, ``cellprofiler`` or ``trackmate``"""
    header: list[str]
    data_start: int
    """index of the first data row (0-based, header rows included)"""
    columns: dict[str, str] = field(default_factory=dict)
    """default file column of each standard name"""
    frame_base: int = 0
    """number of the first frame in the file (subtracted)"""
    unit: str = "px"
    """length unit of ``x`` and ``y``"""


def delimiter(first_line: str) -> str:
    """``"\\t"`` for a tab-separated first line, else ``","``."""
    return "\t" if first_line.count("\t") > first_line.count(",") else ","


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _first(header: list[str], suffix: str) -> str | None:
    return next((h for h in header if h.endswith(suffix)), None)


def detect(rows: list[list[str]]) -> Layout:
    """The :class:`Layout` of a table from its first rows (stripped cells)."""
    head = rows[0]
    if "POSITION_X" in head and "POSITION_Y" in head:
        ix = head.index("POSITION_X")
        start, unit = 1, "px"
        while start < min(len(rows), 4) and len(rows[start]) > ix and \
                not _is_number(rows[start][ix]):
            found = re.fullmatch(r"\((.+)\)", rows[start][ix])
            if found:
                unit = "px" if found.group(1).lower() in ("pixel", "pixels") else found.group(1)
            start += 1
        cols = {"x": "POSITION_X", "y": "POSITION_Y"}
        cols.update({k: v for k, v in (("frame", "FRAME"), ("id", "ID")) if v in head})
        return Layout("trackmate", head, start, cols, 0, unit)
    header, start = head, 1
    if len(rows) > 1 and "ImageNumber" in rows[1] and "ObjectNumber" in rows[1] and \
            "ImageNumber" not in head:
        header = [f if f in ("ImageNumber", "ObjectNumber") or not o else f"{o}_{f}"
                  for o, f in zip(head + [""] * (len(rows[1]) - len(head)), rows[1],
                                  strict=False)]
        start = 2
    if "ImageNumber" in header and "ObjectNumber" in header:
        cols = {"frame": "ImageNumber", "id": "ObjectNumber"}
        for k, suffix in (("x", "Location_Center_X"), ("y", "Location_Center_Y")):
            name = _first(header, suffix)
            if name:
                cols[k] = name
        return Layout("cellprofiler", header, start, cols, 1)
    return Layout("vertexmix", head, 1)
