"""Pixel size and frame interval of a microscopy TIFF, from its OME or ImageJ metadata.

Read by default (``--pixel-size`` and ``--time-step`` override), in the pipeline's units:
µm per pixel and hours per frame.

* **OME-TIFF** (Bio-Formats, tifffile, most acquisition software): the ``Pixels``
  attributes ``PhysicalSizeX`` (with ``PhysicalSizeXUnit``, default µm) and
  ``TimeIncrement`` (with ``TimeIncrementUnit``, default s) of the first image;
* **ImageJ/Fiji TIFF**: the ``XResolution`` tag (pixels per ``unit``) with the ``unit`` of
  the ImageJ description (``micron``, ``um``, ``µm``, ``nm``, ``mm``, ``cm``) and its
  ``finterval`` (in ``tunit``, seconds by default);
* a plain TIFF whose ``ResolutionUnit`` is centimetre: its ``XResolution``. Inch-based
  resolutions are ignored: cameras and image editors write 72 or 96 dpi by default, which
  says nothing about the sample.

Anything missing, zero or not understood gives ``None`` (the pipeline then reports px and
frames); the source of each value is reported beside it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

_LENGTH_UM = {"um": 1.0, "µm": 1.0, "\u03bcm": 1.0, "micron": 1.0, "microns": 1.0,
              "micrometer": 1.0, "micrometre": 1.0, "nm": 1e-3, "nanometer": 1e-3,
              "mm": 1e3, "millimeter": 1e3, "cm": 1e4, "centimeter": 1e4, "m": 1e6}
_TIME_H = {"h": 1.0, "hr": 1.0, "hour": 1.0, "hours": 1.0, "min": 1 / 60, "minute": 1 / 60,
           "minutes": 1 / 60, "s": 1 / 3600, "sec": 1 / 3600, "second": 1 / 3600,
           "seconds": 1 / 3600, "ms": 1 / 3.6e6, "d": 24.0, "day": 24.0}


@dataclass
class ImageMetadata:
    """Calibration found in a file; ``None`` where the file says nothing usable."""

    pixel_size: float | None = None
    """µm per pixel"""
    time_step: float | None = None
    """hours per frame"""
    source: str = "none"
    """where the values came from: ``ome``, ``imagej``, ``tiff`` or ``none``"""

    def to_dict(self) -> dict:
        return {"pixel_size_um": self.pixel_size, "time_step_h": self.time_step,
                "source": self.source}


def _positive(v) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) and x > 0 else None


def _unit(table: dict, unit: str | None, default: str) -> float | None:
    key = (unit or default).strip().replace("\\u00B5", "µ").replace("\\u00b5", "µ")
    return table.get(key, table.get(key.lower()))


def _ome(xml: str) -> ImageMetadata | None:
    m = re.search(r"<(?:\w+:)?Pixels\b([^>]*)>", xml)
    if not m:
        return None
    attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
    ps = _positive(attrs.get("PhysicalSizeX"))
    scale = _unit(_LENGTH_UM, attrs.get("PhysicalSizeXUnit"), "µm")
    dt = _positive(attrs.get("TimeIncrement"))
    tscale = _unit(_TIME_H, attrs.get("TimeIncrementUnit"), "s")
    return ImageMetadata(ps * scale if ps and scale else None,
                         dt * tscale if dt and tscale else None, "ome")


def _resolution(page) -> float | None:
    """Pixels per unit of the ``XResolution`` tag, or None."""
    tag = page.tags.get("XResolution")
    if tag is None:
        return None
    v = tag.value
    if isinstance(v, tuple) and len(v) == 2:
        return _positive(v[0] / v[1]) if v[1] else None
    return _positive(v)


def read_metadata(tif) -> ImageMetadata:
    """Pixel size and frame interval of an open ``tifffile.TiffFile`` (module docstring)."""
    if getattr(tif, "is_ome", False) and tif.ome_metadata:
        found = _ome(tif.ome_metadata)
        if found is not None and (found.pixel_size or found.time_step):
            return found
    page = tif.pages[0]
    ij = getattr(tif, "imagej_metadata", None) if getattr(tif, "is_imagej", False) else None
    if ij:
        res = _resolution(page)
        scale = _unit(_LENGTH_UM, str(ij.get("unit", "")), "")
        ps = scale / res if res and scale else None
        dt = _positive(ij.get("finterval"))
        tscale = _unit(_TIME_H, str(ij.get("tunit", "")) or None, "sec")
        return ImageMetadata(ps, dt * tscale if dt and tscale else None, "imagej")
    unit = page.tags.get("ResolutionUnit")
    if unit is not None and int(unit.value) == 3:  # centimetre
        res = _resolution(page)
        if res:
            return ImageMetadata(1e4 / res, None, "tiff")
    return ImageMetadata()
