"""Tissue-aware analysis objects in the compute pattern (freud): configure in ``__init__``,
feed a tissue or a trajectory to ``compute(...)`` (which returns the object), read the
results as properties::

    from vertexmix.analysis import Clusters, Demixing, MSD, PairCorrelation
    Demixing().compute(tissue).dp_excess
    gr = PairCorrelation(r_max=4.0, bin_width=0.05)
    for frame in traj.iter_tissues(50):
        gr.compute(frame, reset=False)      # accumulates frames
    gr.plot()
    MSD().compute("run.h5").d_eff

A tissue is a vertex-model :class:`~vertexmix.engine.tissue.Tissue` (cell positions: the
area-weighted centroids; neighbours: cells sharing an edge) or a self-propelled Voronoi
:class:`~vertexmix.voronoi.VoronoiTissue` (``sim.state`` of an SPV run; positions: its
centres, the degrees of freedom the dynamics move and the MSD follows; neighbours: its
Delaunay neighbours), not the vertex view of an SPV state, whose centroids are not the
centres. Each object only gathers the tissue's arrays and calls the array functions of
:mod:`~vertexmix.analysis.mixing`, :mod:`~vertexmix.analysis.structure` and
:mod:`~vertexmix.analysis.transport`, so its numbers are exactly theirs (definitions and
units in those modules). Reading a result before ``compute`` raises
:class:`NotComputedError`. ``plot(ax=None)`` draws on ``ax`` (a new figure when None) and
returns the Axes; no matplotlib backend is selected.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..base.errors import ConfigError, VertexmixError
from ..base.optional import require
from ..base.validate import real_number, whole_number
from ..engine.geometry import cell_centroids
from ..files import Trajectory
from ..voronoi import VoronoiTissue
from . import mixing, structure, transport
from .trajectory import gr_bins, unwrapped_centres


def cell_positions_and_pairs(tissue) -> tuple[np.ndarray, np.ndarray]:
    """The cells' positions (N, 2) and neighbour pairs (M, 2) of a vertex ``Tissue``
    (centroids, shared edges) or a ``VoronoiTissue`` (centres, Delaunay neighbours)."""
    if isinstance(tissue, VoronoiTissue):
        return tissue.points, tissue.neighbor_pairs()
    return cell_centroids(tissue), tissue.cell_neighbor_pairs()


class NotComputedError(VertexmixError, AttributeError):
    """A result of an analysis object was read before its ``compute`` was called."""


class _Compute:
    """Holds the last result; ``_need`` refuses to read it before ``compute``."""

    _result = None

    def _need(self):
        if self._result is None:
            raise NotComputedError(f"{type(self).__name__}: no result yet; call "
                                   f".compute(...) first")
        return self._result

    def __repr__(self) -> str:
        if self._result is None:
            return f"{type(self).__name__}({self._config()}not computed)"
        return f"{type(self).__name__}({self._config()}{self._summary()})"

    def _config(self) -> str:
        return ""

    def _summary(self) -> str:  # pragma: no cover - every subclass defines it
        raise NotImplementedError


def _of_result(attr: str, doc: str) -> property:
    """A read-only property: ``attr`` of the object's result record (``self.result``)."""
    return property(lambda self: getattr(self.result, attr), doc=doc)


class Demixing(_Compute):
    """Demixing parameter DP (eq. 3) of a tissue, its mixed-state baseline and excess,
    the composition-corrected DP per type and the per-cell ``DP_j``
    (:mod:`vertexmix.analysis.mixing`). ``include``: optional (N,) mask of counted cells."""

    def compute(self, tissue, include=None) -> Demixing:
        types, pairs = tissue.cell_types, cell_positions_and_pairs(tissue)[1]
        self._result = {
            "dp": mixing.demixing_parameter(types, pairs, include),
            "dp_random": mixing.demixing_baseline(types),
            "dp_by_type": mixing.demixing_by_type(types, pairs, include),
            "local": mixing.local_demixing(types, pairs),
            "types": np.array(types, copy=True),
        }
        return self

    @property
    def dp(self) -> float:
        """DP = <2 (N_s/N_t - 1/2)> over the (included) cells."""
        return self._need()["dp"]

    @property
    def dp_random(self) -> float:
        """Expected DP of a random placement of this tissue's types (the mixed state)."""
        return self._need()["dp_random"]

    @property
    def dp_excess(self) -> float:
        """``dp - dp_random``: the demixing relative to the mixed state."""
        return self.dp - self.dp_random

    @property
    def dp_by_type(self) -> dict[int, float]:
        """Composition-corrected ``DP_b`` of each type ``b``."""
        return dict(self._need()["dp_by_type"])

    @property
    def local(self) -> np.ndarray:
        """Per-cell ``DP_j`` (N,), NaN for a cell without neighbours."""
        return self._need()["local"].copy()

    def _summary(self) -> str:
        return (f"N={self._need()['types'].size}, dp={self.dp:.4f}, "
                f"dp_random={self.dp_random:.4f}, dp_excess={self.dp_excess:.4f}")

    def plot(self, ax=None):
        """Histogram of the per-cell ``DP_j`` of each type, with DP and its baseline
        (:func:`vertexmix.plot.analysis.plot_local_dp`)."""
        from ..plot.analysis import plot_local_dp

        res = self._need()
        return plot_local_dp(res["local"], res["types"], self.dp, self.dp_random, ax)


class Clusters(_Compute):
    """Same-type clusters of a tissue (connected same-type neighbours), with radii from
    centres unwrapped along each cluster's bonds (:func:`~vertexmix.analysis.mixing.
    find_clusters`). Per-type means run over clusters of at least ``min_size`` cells that
    do not wrap the box."""

    def __init__(self, min_size: int = 2) -> None:
        self.min_size = whole_number("min_size", min_size, lo=1)

    def compute(self, tissue) -> Clusters:
        centres, pairs = cell_positions_and_pairs(tissue)
        self._result = mixing.find_clusters(tissue.cell_types, pairs, centres, tissue.box)
        return self

    @property
    def result(self) -> mixing.Clusters:
        """The underlying :class:`vertexmix.analysis.mixing.Clusters` record."""
        return self._need()

    labels = _of_result("labels", "Cluster id of every cell (N,).")
    cluster_types = _of_result("types", "Cell type of every cluster, indexed by cluster id.")
    sizes = _of_result("sizes", "Number of cells of every cluster.")
    radius = _of_result("radius", "Equivalent-disc radius ``sqrt(2) R_g`` of every cluster "
                        "(NaN if it wraps).")
    radius_gyration = _of_result("radius_gyration", "Radius of gyration ``R_g`` of every "
                                 "cluster (NaN if it wraps).")
    percolating = _of_result("percolating", "Whether each cluster wraps around the box.")

    def _per_type(self, get) -> dict[int, float]:
        res = self._need()
        return {int(b): get(res, int(b)) for b in np.unique(res.types)}

    @property
    def wraps(self) -> dict[int, bool]:
        """Per type: whether one of its clusters wraps the box (stripe, network)."""
        return self._per_type(lambda r, b: r.wraps(b))

    @property
    def mean_radius(self) -> dict[int, float]:
        """Per type: mean equivalent-disc radius over its clusters (``min_size``, not
        wrapping)."""
        return self._per_type(lambda r, b: r.mean_radius(b, self.min_size))

    @property
    def mean_radius_gyration(self) -> dict[int, float]:
        """Per type: mean ``R_g`` over the same clusters as :attr:`mean_radius`."""
        return self._per_type(lambda r, b: r.mean_radius(b, self.min_size, gyration=True))

    @property
    def largest_fraction(self) -> dict[int, float]:
        """Per type: the largest cluster's share of the type's cells."""
        return self._per_type(lambda r, b: r.largest_fraction(b))

    @property
    def dispersed_type(self) -> int:
        """The type whose largest cluster holds the smaller share of its cells."""
        return mixing.dispersed_type(self.largest_fraction)

    def _config(self) -> str:
        return f"min_size={self.min_size}, "

    def _summary(self) -> str:
        r = self.mean_radius
        return (f"{self.sizes.size} clusters, R=" + "/".join(f"{r[b]:.3g}" for b in sorted(r))
                + f", wraps={self.wraps}")

    def plot(self, ax=None):
        """Cluster sizes, largest first, coloured by type; a hatched bar wraps the box
        (:func:`vertexmix.plot.analysis.plot_cluster_sizes`)."""
        from ..plot.analysis import plot_cluster_sizes

        res = self._need()
        return plot_cluster_sizes(res.sizes, res.types, res.percolating, ax)


class PairCorrelation(_Compute):
    """Pair correlation ``g_ab(r)`` of the cell positions (module doc) in the periodic box
    on bins of ``bin_width`` up to ``r_max`` (at most half the shorter box side; lengths in
    sqrt(<A0>)), :func:`~vertexmix.analysis.structure.pair_correlation`. ``compute(tissue,
    reset=False)`` adds the frame to the previous ones (ratio of summed estimators,
    :func:`~vertexmix.analysis.structure.average`)."""

    def __init__(self, r_max: float, bin_width: float = 0.05) -> None:
        self.r_max = real_number("r_max", r_max, lo=0.0, open_lo=True)
        self.n_bins = gr_bins(self.r_max, bin_width)
        self.bin_width = float(bin_width)

    def compute(self, tissue, reset: bool = True) -> PairCorrelation:
        frame = structure.pair_correlation(cell_positions_and_pairs(tissue)[0],
                                           tissue.cell_types, self.r_max, self.n_bins,
                                           box=tissue.box)
        if reset or self._result is None:
            self._result = frame
        else:
            self._result = structure.average([self._result, frame])
        return self

    @property
    def result(self) -> structure.PairCorrelation:
        """The underlying :class:`vertexmix.analysis.structure.PairCorrelation` record."""
        return self._need()

    r = _of_result("r", "Bin centres.")
    g = _of_result("g", "``g[(a, b)]`` for ``a <= b`` and ``g['all']``, one value per bin.")
    g_err = _of_result("g_err", "Poisson standard error of every ``g`` bin.")
    n_frames = _of_result("n_frames", "Number of frames accumulated.")

    def decay_length(self, pair=(1, 1)) -> float:
        """Decay length ``xi`` of the envelope of ``|g_pair - 1|``
        (:func:`~vertexmix.analysis.structure.fit_envelope`, weighted by ``g_err``)."""
        res = self._need()
        key = pair if pair == "all" else tuple(pair)
        return structure.decay_length(res.r, res.g[key], sigma=res.g_err[key])

    def to_dataframe(self):
        """``r`` and ``g_00, g_01, g_11, g_all`` with their errors ``g_*_err``, one row per
        bin, as a pandas DataFrame (needs pandas: ``pip install "vertexmix[dataframe]"``)."""
        res = self._need()
        cols = {"r": res.r}
        for key in ((0, 0), (0, 1), (1, 1), "all"):
            tag = "all" if key == "all" else f"{key[0]}{key[1]}"
            cols[f"g_{tag}"], cols[f"g_{tag}_err"] = res.g[key], res.g_err[key]
        return require("pandas", extra="dataframe").DataFrame(cols)

    def _config(self) -> str:
        return f"r_max={self.r_max:g}, bin_width={self.bin_width:g}, "

    def _summary(self) -> str:
        return f"{self.n_frames} frame(s)"

    def plot(self, ax=None, pair=(1, 1)):
        """``g_00``, ``g_01`` and ``g_11`` (``pair`` drawn bold), as in ``vertexmix analyze``."""
        from ..plot.analysis import plot_gr

        return plot_gr(self._need(), ax, pair=pair)


class MSD(_Compute):
    """Mean squared displacement (eq. 5, all time origins, mean displacement of the tissue
    removed) of a trajectory, with ``D_s`` (eq. 6) fitted over ``fit_range`` (default
    ``[0.1, 0.5]`` of the analysed duration), ``D_eff = D_s / (mu T)`` (eq. 7) and
    ``tau_s`` (:mod:`vertexmix.analysis.transport`). ``compute(trajectory)`` takes a
    :class:`~vertexmix.files.Trajectory` or its path; frames before ``t_eq`` (tau after the
    first frame; default 0: every frame) are left out, and every ``every``-th frame is used.
    """

    def __init__(self, t_eq: float = 0.0, every: int = 1, fit_range=None) -> None:
        self.t_eq = real_number("t_eq", t_eq, lo=0.0)
        self.every = whole_number("every", every, lo=1)
        self.fit_range = None if fit_range is None else tuple(float(v) for v in fit_range)

    def compute(self, trajectory) -> MSD:
        if isinstance(trajectory, (str, Path)):
            with Trajectory(trajectory) as traj:
                return self.compute(traj)
        traj = trajectory
        idx = np.arange(0, len(traj), self.every)
        times = traj.times[idx]
        idx = idx[times >= times[0] + self.t_eq * (1 - 1e-12)]
        if idx.size < 2:
            raise ConfigError(f"t_eq: {self.t_eq:g} tau leaves {idx.size} frame(s) of "
                              f"{traj.path}; the MSD needs two")
        msd = transport.mean_squared_displacement(unwrapped_centres(traj, idx),
                                                  traj.times[idx], traj.cell_types)
        fit = transport.fit_diffusion(msd.t, msd.msd, self.fit_range)
        mu, temp = traj.integrator.mu, traj.integrator.temperature
        self._result = {"msd": msd, "fit": fit, "mu": mu, "temperature": temp,
                        "by_type": {b: transport.fit_diffusion(msd.t, m, (fit.t_min, fit.t_max))
                                    for b, m in msd.by_type.items()}}
        return self

    @property
    def result(self) -> transport.MSD:
        """The underlying :class:`vertexmix.analysis.transport.MSD` record."""
        return self._need()["msd"]

    lag_times = _of_result("t", "Lag times (lag 0 first), in tau.")
    msd = _of_result("msd", "MSD over all cells at every lag, in <A0>.")
    msd_by_type = _of_result("by_type", "MSD over the cells of each type (drift still "
                             "that of all cells).")

    @property
    def fit(self) -> transport.DiffusionFit:
        """The fit ``MSD = 4 D_s t + b`` over its window."""
        return self._need()["fit"]

    def _coefficients(self, d_s: float) -> dict[str, float]:
        res = self._need()
        return transport.transport_coefficients(d_s, res["mu"], res["temperature"])

    @property
    def d_s(self) -> float:
        """Self-diffusion constant ``D_s`` (sqrt(<A0>)^2 / tau)."""
        return self.fit.d_s

    @property
    def d_eff(self) -> float:
        """Effective diffusivity ``D_eff = D_s / (mu T)`` (dimensionless)."""
        return self._coefficients(self.d_s)["d_eff"]

    @property
    def d_eff_by_type(self) -> dict[int, float]:
        """``D_eff`` of each type, fitted over the same window."""
        return {b: self._coefficients(f.d_s)["d_eff"]
                for b, f in self._need()["by_type"].items()}

    @property
    def tau_s(self) -> float:
        """``1 / (4 D_s)``: time for a cell to move its own size (tau)."""
        return self._coefficients(self.d_s)["tau_s"]

    def to_dataframe(self):
        """``lag_time``, ``msd`` and ``msd_type0``, ``msd_type1`` (NaN for an absent type),
        one row per lag, as a pandas DataFrame (needs pandas)."""
        res = self.result
        nan = np.full(res.t.size, np.nan)
        return require("pandas", extra="dataframe").DataFrame(
            {"lag_time": res.t, "msd": res.msd,
             **{f"msd_type{b}": res.by_type.get(b, nan) for b in (0, 1)}})

    def _config(self) -> str:
        return f"t_eq={self.t_eq:g}, every={self.every}, "

    def _summary(self) -> str:
        return f"{self.lag_times.size} lags, d_eff={self.d_eff:.4g}"

    def plot(self, ax=None):
        """MSD per type, log-log, with the diffusive fit, as in ``vertexmix analyze``."""
        from ..plot.analysis import plot_msd

        res = self.result
        nan = np.full(res.t.size, np.nan)
        curves = {"msd_t": res.t, "msd": res.msd, "msd_sem": nan,
                  **{f"msd_type{b}": res.by_type.get(b, nan) for b in (0, 1)}}
        return plot_msd(curves, ax, fit=self.fit, d_eff=self.d_eff)


__all__ = ["Clusters", "Demixing", "MSD", "NotComputedError", "PairCorrelation"]
