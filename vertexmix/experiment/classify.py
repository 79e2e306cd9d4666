"""Two cell types from the mean type-channel intensity of each nucleus.

The cell-tracker dye makes one type bright and the other dim in the type channel; the
intensities are compared on a log scale (the variation from cell to cell is multiplicative).

* ``method="otsu"``: Otsu's threshold of ``log(intensity)`` (default);
* ``method="gmm"``: a two-component Gaussian mixture of ``log(intensity)`` fitted by EM;
  the threshold is where the two weighted components are equal;
* ``threshold=T``: a user threshold in intensity units (same units as the intensities).

Nuclei above the threshold get ``bright_type`` (default 1), the others the other type.
Whatever the method, a two-Gaussian mixture is fitted to report how trustworthy the split
is: ``probability`` is each nucleus's posterior probability of being type 1,
``confidence`` the mean posterior probability of the type it was given (1 = every nucleus
unambiguous, 0.5 = coin toss), ``ambiguous`` the number of nuclei whose posterior of their
type is below 0.9, and ``separation`` Ashman's ``D = sqrt(2) |mu_1 - mu_0| / sqrt(s_0^2 +
s_1^2)`` of the log intensities (``D > 2``: clean separation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

METHODS = ("otsu", "gmm")


@dataclass
class Classification:
    """Result of :func:`classify_types` (see the module docstring)."""

    types: np.ndarray
    threshold: float
    method: str
    confidence: float
    separation: float
    ambiguous: int
    probability: np.ndarray
    fractions: tuple[float, float]
    """number fractions of types 0 and 1"""

    def to_dict(self) -> dict:
        """JSON-ready summary (no per-nucleus arrays)."""
        return {"method": self.method, "threshold": self.threshold,
                "confidence": self.confidence, "separation": self.separation,
                "ambiguous": self.ambiguous, "n": int(self.types.size),
                "fractions": list(self.fractions)}


def _otsu(v: np.ndarray) -> float:
    from skimage.filters import threshold_otsu

    return float(threshold_otsu(v, nbins=256))


def _gmm(v: np.ndarray, t0: float, iters: int = 200):
    """EM for two 1D Gaussians started from the split at ``t0``; returns
    ``(weights, means, sds)`` with component 0 the lower mean."""
    lo, hi = v[v <= t0], v[v > t0]
    if lo.size < 2 or hi.size < 2:
        lo, hi = np.sort(v)[: v.size // 2], np.sort(v)[v.size // 2:]
    w = np.array([lo.size, hi.size], dtype=np.float64) / v.size
    mu = np.array([lo.mean(), hi.mean()])
    floor = 1e-3 * max(float(np.ptp(v)), 1e-12)
    sd = np.maximum([lo.std(), hi.std()], floor)
    for _ in range(iters):
        logp = -0.5 * ((v[:, None] - mu) / sd) ** 2 - np.log(sd) + np.log(np.maximum(w, 1e-300))
        logp -= logp.max(axis=1, keepdims=True)
        r = np.exp(logp)
        r /= r.sum(axis=1, keepdims=True)
        nk = r.sum(axis=0) + 1e-12
        mu_new = (r * v[:, None]).sum(axis=0) / nk
        sd = np.maximum(np.sqrt((r * (v[:, None] - mu_new) ** 2).sum(axis=0) / nk), floor)
        w = nk / v.size
        if np.allclose(mu_new, mu, atol=1e-10, rtol=0):
            mu = mu_new
            break
        mu = mu_new
    order = np.argsort(mu)
    return w[order], mu[order], sd[order]


def _posterior_high(v, w, mu, sd) -> np.ndarray:
    logp = -0.5 * ((v[:, None] - mu) / sd) ** 2 - np.log(sd) + np.log(np.maximum(w, 1e-300))
    logp -= logp.max(axis=1, keepdims=True)
    p = np.exp(logp)
    return p[:, 1] / p.sum(axis=1)


def _equal_density(w, mu, sd) -> float:
    """Where ``w0 N(mu0, sd0) = w1 N(mu1, sd1)`` between the two means."""
    grid = np.linspace(mu[0], mu[1], 2001)
    diff = (np.log(w[0]) - np.log(sd[0]) - 0.5 * ((grid - mu[0]) / sd[0]) ** 2) - (
        np.log(w[1]) - np.log(sd[1]) - 0.5 * ((grid - mu[1]) / sd[1]) ** 2)
    k = int(np.argmin(np.abs(diff)))
    return float(grid[k])


def classify_types(intensity: np.ndarray, *, threshold: float | None = None,
                   method: str = "otsu", bright_type: int = 1,
                   source: str = "intensities") -> Classification:
    """Split nuclei into two types by their type-channel intensity (module docstring).

    ``intensity`` (N,) positive values; ``threshold`` a user threshold (intensity units)
    overriding ``method``; ``bright_type`` the type (0 or 1) of the bright nuclei.
    ``source`` names the data in error messages."""
    v = np.asarray(intensity, dtype=np.float64)
    if method not in METHODS:
        raise ConfigError(f"classify: unknown method {method!r}; choose one of {METHODS}")
    if bright_type not in (0, 1):
        raise ConfigError(f"classify: bright_type must be 0 or 1, got {bright_type!r}")
    if v.ndim != 1 or v.size < 2:
        raise ConfigError(f"{source}: need at least 2 nuclei to classify, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ConfigError(f"{source}: type-channel intensities contain NaN or infinity "
                          "(no type channel?)")
    lv = np.log(np.maximum(v, 1e-12 * max(float(v.max()), 1e-300)))
    if np.ptp(lv) <= 1e-9 and threshold is None:
        raise ConfigError(f"{source}: all type-channel intensities are equal; cannot "
                          "separate two types (give a threshold)")
    if threshold is not None:
        if not np.isfinite(threshold) or threshold <= 0:
            raise ConfigError(f"classify: threshold must be a positive number, got {threshold!r}")
        t_log = float(np.log(threshold))
        used = "user"
    else:
        t_log = _otsu(lv)
        used = method
    w, mu, sd = _gmm(lv, t_log)
    if method == "gmm" and threshold is None:
        t_log = _equal_density(w, mu, sd)
    bright = lv > t_log
    p_high = _posterior_high(lv, w, mu, sd)
    p_assigned = np.where(bright, p_high, 1.0 - p_high)
    types = np.where(bright, bright_type, 1 - bright_type).astype(np.int32)
    p_type1 = p_high if bright_type == 1 else 1.0 - p_high
    sep = float(np.sqrt(2.0) * abs(mu[1] - mu[0]) / np.sqrt(sd[0] ** 2 + sd[1] ** 2))
    x1 = float(np.mean(types == 1))
    return Classification(types=types, threshold=float(np.exp(t_log)), method=used,
                          confidence=float(p_assigned.mean()), separation=sep,
                          ambiguous=int(np.sum(p_assigned < 0.9)), probability=p_type1,
                          fractions=(1.0 - x1, x1))
