"""Analysis of one tissue, of one HDF5 trajectory streamed frame by frame, and of ensembles.

Per frame: DP (eq. 3), composition-corrected DP per type, same-type clusters (radius of
gyration per type, largest-cluster fraction); over the last ``gr_fraction`` of the frames
the frame-averaged ``g_ab(r)``; over all frames the MSD of the unwrapped cell centres.
Only one frame's topology is in memory at a time; the unwrapped centres of all analysed
frames are kept for the MSD (16 bytes x N cells x F frames: 64 MB for N = 400,
F = 10,000).

The cluster radius ``R`` reported is that of the *dispersed* type, the one whose largest
cluster holds the smaller fraction of its cells over the plateau (ties: type 1), as the
mean radius of gyration over its clusters of two or more cells that do not wrap around the
box (:mod:`vertexmix.analysis.mixing`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import cell_centroids
from ..io import Trajectory
from . import structure
from .mixing import (
    demixing_by_type,
    demixing_parameter,
    dispersed_type,
    find_clusters,
)
from .transport import (
    MSD,
    Unwrapper,
    fit_diffusion,
    half_time,
    mean_sem,
    mean_squared_displacement,
    plateau,
    transport_coefficients,
)

TYPES = (0, 1)
R_DEFINITION = ("mean radius of gyration of the clusters (>= 2 cells, not wrapping the box) "
                "of the dispersed type")


def frame_observables(tissue, centres=None) -> dict[str, np.ndarray | float]:
    """DP, per-type corrected DP, per-type mean cluster radius and largest-cluster fraction
    of one tissue (arrays are indexed by type 0, 1)."""
    c = cell_centroids(tissue) if centres is None else centres
    pairs = tissue.cell_neighbor_pairs()
    types = tissue.cell_types
    by_type = demixing_by_type(types, pairs)
    cl = find_clusters(types, pairs, c, tissue.box)
    return {
        "dp": demixing_parameter(types, pairs),
        "dp_by_type": np.array([by_type.get(b, np.nan) for b in TYPES]),
        "cluster_radius": np.array([cl.mean_radius(b) for b in TYPES]),
        "largest_cluster_fraction": np.array([cl.largest_fraction(b) for b in TYPES]),
    }


@dataclass
class TrajectoryAnalysis:
    """Everything measured on one trajectory (curves indexed by analysed frame)."""

    path: str
    times: np.ndarray
    steps: np.ndarray
    dp: np.ndarray
    dp_by_type: np.ndarray  # (F, 2)
    cluster_radius: np.ndarray  # (F, 2)
    largest_cluster_fraction: np.ndarray  # (F, 2)
    gr: structure.PairCorrelation
    msd: MSD
    mu: float
    temperature: float
    n_cells: int
    box: np.ndarray
    cell_types: np.ndarray
    plateau_fraction: float
    fit_range: tuple[float, float] | None = None
    final_tissue: object = field(default=None, repr=False)

    def summary(self) -> dict:
        return summarize([self])


def plateau_rows(a: np.ndarray, fraction: float) -> np.ndarray:
    n = a.shape[0]
    return a[n - max(1, int(round(fraction * n))):]


def analyze_trajectory(path, *, every: int = 1, gr_fraction: float = 0.25,
                       plateau_fraction: float = 0.25, r_max: float | None = None,
                       bin_width: float = 0.05, fit_range=None) -> TrajectoryAnalysis:
    """Stream the frames ``0, every, 2 every, ...`` of the trajectory at ``path``.

    ``g(r)`` is averaged over the last ``gr_fraction`` of the analysed frames, on bins of
    ``bin_width`` up to ``r_max`` (default half the shorter box side).
    """
    if int(every) < 1:
        raise ValueError(f"every: must be a whole number >= 1, got {every!r}")
    with Trajectory(path) as traj:
        idx = np.arange(0, len(traj), int(every))
        f, n = idx.size, traj.n_cells
        box = traj.box
        r_max = 0.5 * float(box.min()) if r_max is None else float(r_max)
        n_bins = max(1, int(round(r_max / bin_width)))
        gr_start = f - max(1, int(round(gr_fraction * f)))
        dp = np.empty(f)
        dp_t, radius, largest = (np.empty((f, 2)) for _ in range(3))
        centres = np.empty((f, n, 2))
        unwrap = Unwrapper(box)
        grs = []
        tissue = None
        for k, i in enumerate(idx):
            tissue = traj.tissue(int(i))
            if tissue.n_cells != traj.cell_types.size:
                raise ValueError(f"{path}: frame {i} has {tissue.n_cells} cells, cell_types "
                                 f"has {traj.cell_types.size}")
            c = cell_centroids(tissue)
            obs = frame_observables(tissue, c)
            dp[k] = obs["dp"]
            dp_t[k], radius[k], largest[k] = (obs[name] for name in (
                "dp_by_type", "cluster_radius", "largest_cluster_fraction"))
            centres[k] = unwrap(c)
            if k >= gr_start:
                grs.append(structure.pair_correlation(c, tissue.cell_types, r_max, n_bins,
                                                      box=box))
        times, steps = traj.times[idx], traj.steps[idx]
        msd = (mean_squared_displacement(centres, times, traj.cell_types) if f >= 2 else
               MSD(np.zeros(1), np.zeros(1), {0: np.zeros(1), 1: np.zeros(1)}, np.ones(1)))
        return TrajectoryAnalysis(
            str(path), times, steps, dp, dp_t, radius, largest, structure.average(grs), msd,
            traj.integrator.mu, traj.integrator.temperature, n, box.copy(),
            traj.cell_types.copy(), plateau_fraction,
            None if fit_range is None else tuple(fit_range), tissue)


# ---------------------------------------------------------------------------- ensembles
def _common_length(runs: list[TrajectoryAnalysis]) -> int:
    n = min(r.times.size for r in runs)
    t0 = runs[0].times[:n]
    for r in runs[1:]:
        if not np.allclose(r.times[:n], t0, rtol=1e-9, atol=1e-12):
            raise ValueError(f"{r.path}: its frame times differ from those of {runs[0].path}; "
                             "an ensemble needs runs sampled at the same times")
    return n


def _nanmean(values) -> float:
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else float("nan")


def _nan(x) -> float | None:
    x = float(x)
    return None if not np.isfinite(x) else x


def ensemble_curves(runs: list[TrajectoryAnalysis]) -> dict[str, np.ndarray]:
    """Mean and standard error over runs of every time series, truncated to the frames
    all runs share: keys ``time``, ``step``, ``dp``, ``dp_sem``, ``dp_type{b}``,
    ``cluster_radius_type{b}``, ``largest_cluster_fraction_type{b}`` (each with
    ``_sem``), and ``msd_t``, ``msd``, ``msd_sem``, ``msd_type{b}``."""
    n = _common_length(runs)
    out: dict[str, np.ndarray] = {"time": runs[0].times[:n], "step": runs[0].steps[:n]}
    out["dp"], out["dp_sem"] = mean_sem([r.dp[:n] for r in runs])
    for name in ("dp_by_type", "cluster_radius", "largest_cluster_fraction"):
        label = "dp" if name == "dp_by_type" else name
        for b in TYPES:
            m, s = mean_sem([getattr(r, name)[:n, b] for r in runs])
            out[f"{label}_type{b}"], out[f"{label}_type{b}_sem"] = m, s
    out["msd_t"] = runs[0].msd.t[:n]
    out["msd"], out["msd_sem"] = mean_sem([r.msd.msd[:n] for r in runs])
    for b in TYPES:
        curves = [r.msd.by_type.get(b, np.full(n, np.nan))[:n] for r in runs]
        out[f"msd_type{b}"], out[f"msd_type{b}_sem"] = mean_sem(curves)
    return out


def summarize(runs: list[TrajectoryAnalysis]) -> dict:
    """The JSON summary of one run or an ensemble (keys in docs/cli.md)."""
    if not runs:
        raise ValueError("no trajectories to summarise")
    curves = ensemble_curves(runs)
    frac = runs[0].plateau_fraction
    one = len(runs) == 1
    dpf = [plateau(r.dp, frac) for r in runs]
    dp_final = float(np.mean([v for v, _ in dpf]))
    dp_final_sem = dpf[0][1] if one else float(mean_sem([v for v, _ in dpf])[1])
    # the dispersed type from the pooled plateau of the largest-cluster fractions
    f0, f1 = (_nanmean([_nanmean(plateau_rows(r.largest_cluster_fraction, frac)[:, b])
                        for r in runs]) for b in TYPES)
    disp = dispersed_type({0: f0, 1: f1})
    radii = [plateau(r.cluster_radius[:, disp], frac) for r in runs]
    cluster_radius = _nanmean([v for v, _ in radii])
    cluster_radius_sem = radii[0][1] if one else float(mean_sem([v for v, _ in radii])[1])
    gr = structure.average([r.gr for r in runs])
    err = gr.g_err
    xi_by_pair = {f"{a}{b}": _nan(structure.decay_length(gr.r, gr.g[(a, b)], sigma=err[(a, b)]))
                  for a, b in ((0, 0), (0, 1), (1, 1))}
    d_eff, d_s, d_eff_type = [], [], {b: [] for b in TYPES}
    fits = []
    for r in runs:
        fit = fit_diffusion(r.msd.t, r.msd.msd, r.fit_range) if r.msd.t.size > 2 else None
        fits.append(fit)
        co = transport_coefficients(fit.d_s if fit else np.nan, r.mu, r.temperature)
        d_eff.append(co["d_eff"])
        d_s.append(co["d_s"])
        for b in TYPES:
            m = r.msd.by_type.get(b)
            if m is None or fit is None:
                d_eff_type[b].append(np.nan)
                continue
            fb = fit_diffusion(r.msd.t, m, (fit.t_min, fit.t_max))
            d_eff_type[b].append(transport_coefficients(fb.d_s, r.mu, r.temperature)["d_eff"])
    d_s_mean = _nanmean(d_s)
    return {
        "n_runs": len(runs),
        "files": [r.path for r in runs],
        "n_cells": runs[0].n_cells,
        "n_frames": int(curves["time"].size),
        "time_final": float(curves["time"][-1]),
        "temperature": runs[0].temperature,
        "mu": runs[0].mu,
        "plateau_fraction": frac,
        "dp_final": _nan(dp_final),
        "dp_final_sem": _nan(dp_final_sem),
        "dp_by_type_final": {str(b): _nan(plateau(curves[f"dp_type{b}"], frac)[0])
                             for b in TYPES},
        "t_half": _nan(half_time(curves["time"], curves["dp"], dp_final)),
        "cluster_radius": _nan(cluster_radius),
        "cluster_radius_sem": _nan(cluster_radius_sem),
        "cluster_radius_type": disp,
        "cluster_radius_definition": R_DEFINITION,
        "largest_cluster_fraction_final": {"0": _nan(f0), "1": _nan(f1)},
        "xi": xi_by_pair[f"{disp}{disp}"],
        "xi_pair": f"{disp}{disp}",
        "xi_by_pair": xi_by_pair,
        "d_s": _nan(d_s_mean),
        "d_eff": _nan(_nanmean(d_eff)),
        "d_eff_sem": None if one else _nan(mean_sem(d_eff)[1]),
        "d_eff_by_type": {str(b): _nan(_nanmean(v)) for b, v in d_eff_type.items()},
        "tau_s": _nan(1.0 / (4.0 * d_s_mean)) if d_s_mean > 0 else None,
        "msd_fit_range": None if fits[0] is None else [fits[0].t_min, fits[0].t_max],
    }
