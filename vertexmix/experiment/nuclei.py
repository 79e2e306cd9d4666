"""Nuclei from two-channel fluorescence images: reading TIFF stacks and segmentation.

A stack holds frames (time points) of two channels: a nuclear stain (Hoechst, DAPI) and a
type channel (a cell-tracker dye that fills the cells of one type). :class:`TiffStack`
reads one frame at a time (tifffile, no whole-stack load); :func:`segment_nuclei` finds
the nuclei of one frame with scikit-image:

1. smoothing with a Gaussian of ``sigma`` px;
2. flat-fielding: the dark level (0.5th percentile) is subtracted and the image divided by
   its illumination estimate, a Gaussian blur of width ``2 * diameter`` (computed on an
   8x down-sampled copy), so that dim corners and bright centres get one threshold;
3. an automatic (Otsu) threshold of the flat-fielded image, holes filled;
4. splitting of touching nuclei: markers are the maxima of the smoothed distance
   transform at least ``diameter / 3`` apart, then a watershed of the distance map;
5. a size filter: objects outside ``[min_area, max_area]`` px^2 are dropped, and a
   contrast filter: objects whose peak is less than ``min_snr`` (10) noise SDs above the
   background (median and MAD of the pixels below threshold) are dropped, so an image of
   pure noise has no nuclei.

For each nucleus it records the centroid (px; ``x`` = column, ``y`` = row, pixel centres
at integers), the area (px^2) and the mean type-channel intensity inside the nucleus,
minus the camera offset (by default the nuclear channel's dark level, the same camera;
floored at 5 % of the median) and divided by the same illumination estimate
(``intensity``), and without that correction (``intensity_raw``). ``diameter`` is
estimated from the median area of the thresholded objects when not given.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

from ..errors import ConfigError

FRAME_AXES = "TZQI"
"""tifffile axis codes read as the frame (time) axis when no ``axes`` are given."""


@dataclass
class Nuclei:
    """The nuclei of one frame; every array has one entry per nucleus."""

    x: np.ndarray
    """centroid column, px"""
    y: np.ndarray
    """centroid row, px"""
    area: np.ndarray
    """area, px^2"""
    intensity: np.ndarray
    """mean type-channel intensity in the nucleus, dark-subtracted and flat-field corrected"""
    intensity_raw: np.ndarray
    """mean type-channel intensity in the nucleus as recorded"""
    shape: tuple[int, int]
    """image shape (rows, columns)"""
    diameter: float
    """nuclear diameter used for splitting and the size filter, px"""
    labels: np.ndarray | None = field(default=None, repr=False)
    """label image (0 = background, nucleus ``i`` has label ``i + 1``), when kept"""

    def __len__(self) -> int:
        return int(self.x.shape[0])

    @property
    def points(self) -> np.ndarray:
        """Centroids as an (N, 2) array of ``(x, y)`` px."""
        return np.column_stack([self.x, self.y])

    @property
    def window(self) -> tuple[float, float, float, float]:
        """The field of view ``(xmin, ymin, xmax, ymax)`` in px (pixel edges)."""
        return image_window(self.shape)


def image_window(shape: Sequence[int]) -> tuple[float, float, float, float]:
    """Field of view ``(xmin, ymin, xmax, ymax)`` of an image of ``shape = (rows, cols)``,
    in px, with pixel centres at integer coordinates."""
    return (-0.5, -0.5, float(shape[1]) - 0.5, float(shape[0]) - 0.5)


class TiffStack:
    """A multi-frame, multi-channel TIFF read lazily, one frame at a time.

    ``axes`` (e.g. ``"TCYX"``, ``"CYX"``, ``"TYXC"``) overrides the axes tifffile reports;
    otherwise ``T``/``Z``/``Q``/``I`` is the frame axis and ``C`` or ``S`` the channel axis.
    An unnamed 3D stack (``QYX``) is read as channels when it has at most 4 planes, as
    frames otherwise; an unnamed 4D stack as ``TCYX``. Use as a context manager.
    """

    def __init__(self, path: str | Path, *, nuclear_channel: int = 0,
                 type_channel: int | None = 1, axes: str | None = None) -> None:
        import tifffile

        self.path = Path(path)
        try:
            self._tif = tifffile.TiffFile(self.path)
        except FileNotFoundError:
            raise ConfigError(f"{self.path}: no such image file") from None
        except Exception as exc:  # tifffile raises several types for non-TIFF input
            raise ConfigError(f"{self.path}: not a readable TIFF file ({exc})") from None
        series = self._tif.series[0]
        shape = tuple(int(s) for s in series.shape)
        ax = (axes or series.axes).upper()
        if len(ax) != len(shape):
            self.close()
            raise ConfigError(f"{self.path}: axes {ax!r} do not match the image shape {shape}")
        if axes is None:
            ax = _guess_axes(ax, shape)
        self.axes, self._shape = ax, shape
        if "Y" not in ax or "X" not in ax:
            self.close()
            raise ConfigError(f"{self.path}: no Y and X axes in {ax!r}")
        t_ax = [i for i, a in enumerate(ax) if a in FRAME_AXES]
        c_ax = [i for i, a in enumerate(ax) if a in "CS"]
        if len(t_ax) > 1 or len(c_ax) > 1 or len(ax) - len(t_ax) - len(c_ax) != 2:
            self.close()
            raise ConfigError(f"{self.path}: cannot read axes {ax!r} (shape {shape}) as frames "
                              "x channels x Y x X; give axes explicitly (e.g. 'TCYX')")
        self._t = t_ax[0] if t_ax else None
        self._c = c_ax[0] if c_ax else None
        self.n_frames = shape[self._t] if self._t is not None else 1
        self.n_channels = shape[self._c] if self._c is not None else 1
        self.shape = (shape[ax.index("Y")], shape[ax.index("X")])
        for name, ch in (("nuclear channel", nuclear_channel), ("type channel", type_channel)):
            if ch is not None and not 0 <= ch < self.n_channels:
                self.close()
                need = "two channels are needed" if name == "type channel" else "bad channel"
                raise ConfigError(
                    f"{self.path}: {name} {ch} does not exist: the image has "
                    f"{self.n_channels} channel(s) (axes {ax}, shape {shape}); {need}")
        self.nuclear_channel, self.type_channel = nuclear_channel, type_channel
        self._series = series
        # leading axes stored as separate pages (everything before Y, X and in-page samples)
        self._page_axes = [i for i in range(len(ax)) if i < min(ax.index("Y"), ax.index("X"))]

    def __enter__(self) -> TiffStack:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._tif.close()

    def __len__(self) -> int:
        return self.n_frames

    def _plane(self, t: int, c: int) -> np.ndarray:
        idx = [0] * len(self._shape)
        if self._t is not None:
            idx[self._t] = t
        if self._c is not None:
            idx[self._c] = c
        page_shape = [self._shape[i] for i in self._page_axes]
        key = int(np.ravel_multi_index([idx[i] for i in self._page_axes], page_shape)) \
            if page_shape else 0
        data = self._series.asarray(key=key) if page_shape else self._series.asarray()
        rest = [i for i in range(len(self._shape)) if i not in self._page_axes]
        sel = tuple(idx[i] if self.axes[i] not in "YX" else slice(None) for i in rest)
        plane = np.asarray(data)[sel]
        if [self.axes[i] for i in rest if self.axes[i] in "YX"] == ["X", "Y"]:
            plane = plane.T
        return plane

    def frame(self, t: int) -> tuple[np.ndarray, np.ndarray | None]:
        """Frame ``t`` as ``(nuclear, type_channel)`` 2D arrays (``type_channel`` is None
        when the stack was opened with ``type_channel=None``)."""
        if not 0 <= t < self.n_frames:
            raise ConfigError(f"{self.path}: frame {t} out of range (0..{self.n_frames - 1})")
        nuc = self._plane(t, self.nuclear_channel)
        typ = None if self.type_channel is None else self._plane(t, self.type_channel)
        return nuc, typ

    def __iter__(self) -> Iterator[tuple[np.ndarray, np.ndarray | None]]:
        for t in range(self.n_frames):
            yield self.frame(t)


def _guess_axes(ax: str, shape: tuple[int, ...]) -> str:
    if ax.endswith("YXS") or "C" in ax or "T" in ax:
        return ax
    if ax == "QYX" or ax == "IYX":
        return "CYX" if shape[0] <= 4 else "TYX"
    if len(ax) == 4 and ax.endswith("YX"):
        return "TCYX"
    return ax


class Progress:
    """A one-line progress indicator on stderr: frames done, total and seconds elapsed."""

    def __init__(self, total: int, enabled: bool = True, label: str = "frame") -> None:
        self.total, self.enabled, self.label = total, enabled, label
        self.t0 = time.perf_counter()

    def update(self, done: int) -> None:
        if self.enabled:
            el = time.perf_counter() - self.t0
            sys.stderr.write(f"\r{self.label} {done}/{self.total} | {el:6.1f} s ")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _illumination(img: np.ndarray, width: float) -> np.ndarray:
    """Smooth illumination estimate: Gaussian of ``width`` px on an 8x block-mean copy."""
    f = 8
    h, w = img.shape
    hh, ww = -(-h // f) * f, -(-w // f) * f
    pad = np.pad(img, ((0, hh - h), (0, ww - w)), mode="edge")
    small = pad.reshape(hh // f, f, ww // f, f).mean(axis=(1, 3))
    small = ndi.gaussian_filter(small, max(width / f, 1.0), mode="nearest")
    big = ndi.zoom(small, f, order=1, mode="nearest", grid_mode=True)
    return big[:h, :w]


def segment_nuclei(nuclear: np.ndarray, type_channel: np.ndarray | None = None, *,
                   diameter: float | None = None, sigma: float = 1.0,
                   min_area: float | None = None, max_area: float | None = None,
                   threshold: float | None = None, min_snr: float = 10.0,
                   type_dark: float | None = None,
                   keep_labels: bool = False, source: str = "image") -> Nuclei:
    """Find the nuclei of one frame (see the module docstring for the steps).

    ``diameter``: typical nuclear diameter in px (estimated when None); ``sigma``: smoothing
    in px; ``min_area``/``max_area``: size filter in px^2 (defaults ``0.15`` and ``4`` times
    the area of a disc of that diameter); ``threshold``: a fixed threshold of the
    flat-fielded image (1 = local mean) instead of Otsu's; ``min_snr``: a nucleus's peak
    must exceed the background median by this many background noise SDs; ``type_dark``:
    the camera offset of the type channel (default: the nuclear channel's dark level).
    ``source`` names the input in error messages. Raises :class:`ConfigError` when no
    nuclei are found.
    """
    from skimage.feature import peak_local_max
    from skimage.filters import threshold_otsu
    from skimage.segmentation import watershed

    nuc = np.asarray(nuclear)
    if nuc.ndim != 2:
        raise ConfigError(f"{source}: nuclear channel must be a 2D image, got shape {nuc.shape}")
    if type_channel is not None and np.shape(type_channel) != nuc.shape:
        raise ConfigError(f"{source}: type channel shape {np.shape(type_channel)} differs "
                          f"from the nuclear channel's {nuc.shape}")
    sm = ndi.gaussian_filter(nuc.astype(np.float32), sigma) if sigma > 0 else \
        nuc.astype(np.float32)
    dark = float(np.percentile(sm[::4, ::4], 0.5))
    sm -= dark
    spread = float(sm.max())
    if not np.isfinite(spread) or spread <= 0:
        raise ConfigError(f"{source}: no nuclei found (the nuclear channel is blank)")
    width = 2.0 * (diameter if diameter else max(nuc.shape) / 40.0)
    illum = _illumination(sm, width)
    floor = 0.2 * float(np.median(illum)) + 1e-6 * spread
    illum = np.maximum(illum, floor)
    flat = sm / illum
    if threshold is None:
        try:
            threshold = float(threshold_otsu(flat[::2, ::2]))
        except ValueError:
            raise ConfigError(f"{source}: no nuclei found (uniform image)") from None
    mask = ndi.binary_fill_holes(flat > threshold)
    comp, n_comp = ndi.label(mask)
    if n_comp == 0:
        raise ConfigError(f"{source}: no nuclei found (nothing above threshold {threshold:.3g})")
    comp_area = np.bincount(comp.ravel())[1:]
    if diameter is None:
        big = comp_area[comp_area >= 9]
        if big.size == 0:
            raise ConfigError(f"{source}: no nuclei found (only specks above the threshold)")
        diameter = 2.0 * np.sqrt(np.median(big) / np.pi)
    disc = np.pi * diameter ** 2 / 4.0
    min_area = 0.15 * disc if min_area is None else float(min_area)
    max_area = 4.0 * disc if max_area is None else float(max_area)
    # split touching nuclei: watershed of the (smoothed) distance transform
    dist = ndi.distance_transform_edt(mask).astype(np.float32)
    dist = ndi.gaussian_filter(dist, 1.0)
    peaks = peak_local_max(dist, min_distance=max(2, int(round(diameter / 3.0))),
                           threshold_abs=max(1.0, 0.15 * diameter), labels=comp,
                           exclude_border=False)
    markers = np.zeros(mask.shape, dtype=np.int32)
    markers[peaks[:, 0], peaks[:, 1]] = np.arange(1, len(peaks) + 1)
    labels = watershed(-dist, markers, mask=mask)
    area = np.bincount(labels.ravel(), minlength=len(peaks) + 1).astype(np.float64)
    keep = (area >= min_area) & (area <= max_area)
    keep[0] = False
    # contrast filter: a nucleus must stand out of the background noise (pure noise
    # passes any automatic threshold, but not this)
    bg_vals = flat[::2, ::2][~mask[::2, ::2]]
    if bg_vals.size:
        bg = float(np.median(bg_vals))
        noise = 1.4826 * float(np.median(np.abs(bg_vals - bg))) + 1e-12
        peak = np.zeros(area.shape[0])
        peak[1:] = ndi.maximum(flat, labels, np.arange(1, area.shape[0]))
        keep &= peak > bg + min_snr * noise
    if not keep.any():
        raise ConfigError(f"{source}: no nuclei found (no object of {min_area:.0f}..."
                          f"{max_area:.0f} px^2 standing {min_snr:g} noise SDs above the "
                          "background; is this the nuclear channel?)")
    lut = np.zeros(area.shape[0], dtype=np.int32)
    lut[keep] = np.arange(1, int(keep.sum()) + 1)
    labels = lut[labels]
    n = int(keep.sum())
    flat_lab = labels.ravel()
    area = np.bincount(flat_lab, minlength=n + 1)[1:].astype(np.float64)
    rows, cols = np.indices(labels.shape, dtype=np.float32)
    wgt = np.clip(flat, 0.0, None).ravel()
    wsum = np.bincount(flat_lab, weights=wgt, minlength=n + 1)[1:]
    x = np.bincount(flat_lab, weights=wgt * cols.ravel(), minlength=n + 1)[1:] / wsum
    y = np.bincount(flat_lab, weights=wgt * rows.ravel(), minlength=n + 1)[1:] / wsum
    if type_channel is not None:
        typ = np.asarray(type_channel, dtype=np.float32)
        raw = np.bincount(flat_lab, weights=typ.ravel(), minlength=n + 1)[1:] / area
        tdark = dark if type_dark is None else float(type_dark)
        rel_illum = illum / float(np.median(illum))
        ill_c = np.bincount(flat_lab, weights=rel_illum.ravel(), minlength=n + 1)[1:] / area
        floor = 0.05 * max(float(np.median(raw)), 1e-12)
        corr = np.maximum(raw - tdark, floor) / ill_c
    else:
        raw = corr = np.full(n, np.nan)
    return Nuclei(x=x, y=y, area=area, intensity=corr, intensity_raw=raw,
                  shape=(int(nuc.shape[0]), int(nuc.shape[1])), diameter=float(diameter),
                  labels=labels if keep_labels else None)


def iter_stack_nuclei(stack: TiffStack, *, frames: Sequence[int] | None = None,
                      progress: bool = True, **kw) -> Iterator[tuple[int, Nuclei]]:
    """Segment the frames of ``stack`` one at a time (lazily), yielding
    ``(frame, Nuclei)``; ``kw`` go to :func:`segment_nuclei`. A progress line on stderr
    shows the frames done when ``progress`` is true."""
    todo = list(range(stack.n_frames)) if frames is None else list(frames)
    bar = Progress(len(todo), progress)
    try:
        for k, t in enumerate(todo):
            nuc, typ = stack.frame(t)
            yield t, segment_nuclei(nuc, typ, source=f"{stack.path} frame {t}", **kw)
            bar.update(k + 1)
    finally:
        bar.close()
