"""What every study shares: scales, the sweep runs, figures, tables and the verdict.

A :class:`Study` is a paper result (a figure and its table of parameters) with three
**scales** of parameters: ``paper`` (the paper's tables S1-S4 as they are), ``quick``
(sizes, times and ensembles shrunk so that it finishes in under 15 minutes on 2 cores) and
``tiny`` (seconds, for the tests). Its ``compute(ctx)`` runs the numbers, draws the
figures through ``ctx`` and returns the checks of the paper's statements.

Layout of ``OUT`` (the ``--out`` folder)::

    OUT/<study>/                   one folder per study
        <figure>.png, <table>.csv  what the study drew and the numbers it plotted
        verdict.txt, verdict.json  the checks, what was shrunk, the files (written last)
    OUT/sweeps/<sweep>-<scale>/    the simulation sweeps (vertexmix.sweep), shared by
                                   studies that need the same runs (shape-mixtures and
                                   components), skipped when already done

Every file is written atomically. Time: the simulation unit is ``tau``; the paper quotes
times in ``tau_s^0 = 1000 tau``, the time a monodisperse s0 = 3.85 cell takes to move its
own length; axes and verdicts use ``t / tau_s^0``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import savefig, write_text
from ..errors import ConfigError
from ..sweep.collect import flatten

SCALES = ("quick", "paper", "tiny")
TAU_S0 = 1000.0
"""tau_s^0 in simulation time units tau (Methods: "tau_s^0 = 1000 tau")."""
TIME_LABEL = "t / tau_s^0   (tau_s^0 = 1000 tau)"
STEPS_PER_CORE_SECOND = {64: 200_000, 100: 120_000, 400: 28_000, 1600: 6_500}
"""Measured Brownian steps per second on one core of the 2-core development machine
(``vertexmix benchmark``); about 42 ns per vertex step. Used for paper-scale costs."""


def steps_per_second(n_cells: int) -> float:
    """Interpolated speed (steps per core-second) at ``n_cells`` (~ 1 / N)."""
    ns = np.array(sorted(STEPS_PER_CORE_SECOND))
    rate = np.array([STEPS_PER_CORE_SECOND[n] * n for n in ns], dtype=float)
    return float(np.interp(n_cells, ns, rate) / n_cells)


def sim_core_hours(n_runs: int, n_cells: int, steps: int) -> float:
    """Core-hours of ``n_runs`` Brownian runs of ``steps`` steps at ``n_cells`` cells."""
    return n_runs * steps / steps_per_second(n_cells) / 3600.0


@dataclass
class Check:
    """One statement of the paper and whether the numbers bear it out (``holds``: True,
    False, or None when they cannot decide), with the numbers in ``detail``."""

    claim: str
    holds: bool | None
    detail: str

    def as_dict(self) -> dict:
        return {"claim": self.claim, "holds": self.holds, "detail": self.detail}


def check(claim: str, condition, detail: str) -> Check:
    """A :class:`Check` whose outcome is ``bool(condition)``, or None for a NaN/None one.

    Only for exact statements (a count, a zero-temperature identity); a statement about a
    measured number goes through :func:`significance` so that it carries its error."""
    if condition is None or (isinstance(condition, float) and math.isnan(condition)):
        return Check(claim, None, detail)
    return Check(claim, bool(condition), detail)


# ---------------------------------------------------------------------------- verdicts
N_SE = 2.0
"""A check holds or fails only when its effect is more than ``N_SE`` standard errors from
zero (an error known exactly or from many samples); in between it is undecided. An error
estimated from ``n`` samples has ``n - 1`` degrees of freedom: then the threshold is the
Student-t quantile of the same two-sided level (:func:`critical`)."""


def critical(dof: float | None, n_se: float = N_SE) -> float:
    """How many standard errors an effect must exceed: ``n_se`` when ``dof`` is None (the
    normal limit), else the Student-t quantile ``t_{Phi(n_se)}(dof)`` of the same level
    (for ``n_se = 2``: 14.0 at 1 dof, 4.53 at 2, 2.32 at 9, 2.0 for dof -> inf); infinite
    (never decided) below 1 dof."""
    if dof is None:
        return n_se
    if not dof >= 1:
        return math.inf
    from scipy import stats

    return float(stats.t.ppf(stats.norm.cdf(n_se), dof))


@dataclass(frozen=True)
class Scale:
    """What a measurement averaged over: ``samples`` independent samples (runs, tilings,
    barriers; named by ``unit``) of ``n_cells`` cells, each of ``time_tau`` (tau) when a
    run. :func:`significance` uses it to name the scale that would resolve an effect."""

    n_cells: int | None = None
    samples: int | None = None
    time_tau: float | None = None
    unit: str = "runs"

    @property
    def dof(self) -> int | None:
        """Degrees of freedom of a standard error over the ``samples``: ``samples - 1``
        (None when unknown)."""
        return None if self.samples is None else int(self.samples) - 1

    def describe(self, samples: float | None = None) -> str:
        n = self.samples if samples is None else samples
        parts = [] if n is None else [f"{int(math.ceil(n)):,} {self.unit}"]
        if self.n_cells is not None:
            parts.append(f"N = {self.n_cells}")
        if self.time_tau is not None:
            parts.append(f"t = {self.time_tau / TAU_S0:g} tau_s^0")
        return ", ".join(parts)


def run_scale(params: dict, samples: int | None = None) -> Scale:
    """The :class:`Scale` of a Brownian study's parameters (``n_cells``, ``replicas``,
    ``time_tau``); ``samples`` overrides the number of runs averaged."""
    n = params.get("n_cells")
    return Scale(n if isinstance(n, int) else None,
                 params.get("replicas") if samples is None else samples,
                 params.get("time_tau"), "runs")


def decide(effect: float, se: float, n_se: float = N_SE, dof: float | None = None) -> bool | None:
    """True when ``effect > c * se``, False when ``effect < -c * se``, None (undecided) in
    between or when either is NaN or the error is unknown; ``c = critical(dof, n_se)``
    (``dof``: the degrees of freedom of ``se``, None for the normal limit)."""
    if effect is None or se is None or not (np.isfinite(effect) and np.isfinite(se)):
        return None
    c = critical(dof, n_se)
    if effect > c * se:
        return True
    if effect < -c * se:
        return False
    return None


def _dof(dof: float | None, scale: Scale | None) -> float | None:
    """The degrees of freedom given, else those of ``scale`` (its samples - 1)."""
    return dof if dof is not None or scale is None else scale.dof


def _threshold(n_se: float, dof: float | None) -> str:
    c = critical(dof, n_se)
    if not math.isfinite(c):
        return f"any SE (the error has {dof:g} degrees of freedom)"
    return f"{n_se:g} SE" if dof is None else f"{fmt(c, digits=3)} SE (Student t, {dof:g} dof)"


def resolving(se: float, size: float, scale: Scale | None, n_se: float = N_SE,
              dof: float | None = None) -> str:
    """The scale at which an effect of ``size`` would lie beyond the threshold
    (:func:`critical`, with ``dof`` from the scale's samples unless given), assuming
    ``se ~ 1 / sqrt(samples)`` and ``dof = samples - 1`` (more cells or a longer plateau
    shrink the error too, about as ``1 / sqrt(N t)`` for a plateau mean)."""
    if scale is None:
        return ""
    dof = _dof(dof, scale)
    if not (se is not None and np.isfinite(se) and se > 0):
        return (f"; no standard error at {scale.describe()} "
                f"(needs at least 2 {scale.unit})" if scale.samples is not None and
                scale.samples < 2 else "; no standard error")
    if not (size is not None and np.isfinite(size) and size != 0):
        return f"; no effect size to resolve at {scale.describe()}"
    factor = (n_se * se / abs(size)) ** 2
    if scale.samples is None:
        return f"; resolving {fmt(abs(size))} needs about {fmt(factor, digits=2)}x the samples"
    n = max(2.0, scale.samples * factor)
    if dof is not None:
        # se(n) = se sqrt(n0 / n) with n - 1 dof; c(n - 1) / sqrt(n) falls with n, so the
        # smallest n with c(n - 1) se(n) <= |size| is found by doubling, then bisection
        def resolved(m: int) -> bool:
            return critical(m - 1, n_se) * se * math.sqrt(scale.samples / m) <= abs(size)

        lo, hi = 1, 2
        while not resolved(hi):
            lo, hi = hi, 2 * hi
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (lo, mid) if resolved(mid) else (mid, hi)
        n = float(hi)
    return (f"; resolving an effect of {fmt(abs(size))} needs SE < "
            f"{fmt(abs(size) / critical(None if dof is None else n - 1, n_se))}: "
            f"about {scale.describe(n)} (now {scale.describe()})")


def significance(claim: str, effect: float, se: float, detail: str, *,
                 size: float | None = None, scale: Scale | None = None,
                 n_se: float = N_SE, dof: float | None = None) -> Check:
    """A check of ``effect > 0`` (write the claim so that it is: a slope times its sign, a
    difference ``ours - bound``, a ratio minus one): holds beyond ``+c`` standard errors,
    fails beyond ``-c``, undecided in between (:func:`decide`; ``c = critical(dof)``, with
    ``dof`` the standard error's degrees of freedom, by default ``scale.samples - 1``).
    The detail gets the effect, its error and their ratio; when undecided, also the scale
    (:class:`Scale`) that would resolve an effect of ``size`` (default: the measured
    ``|effect|``, i.e. the scale at which the present value would be significant)."""
    dof = _dof(dof, scale)
    holds = decide(effect, se, n_se, dof)
    z = effect / se if (se is not None and np.isfinite(effect) and np.isfinite(se)
                        and se > 0) else float("nan")
    text = f"{detail}; effect {fmt(effect, se)} ({fmt(z, digits=2)} SE)"
    if holds is None:
        text += f" (within {_threshold(n_se, dof)}: undecided)" + resolving(
            se, abs(effect) if size is None else size, scale, n_se, dof)
    return Check(claim, holds, text)


def combined_se(*errors: float) -> float:
    """``sqrt(sum se_i^2)`` (independent errors); NaN when any is NaN or None."""
    e = np.array([np.nan if v is None else v for v in errors], dtype=float)
    return float(np.sqrt(np.sum(e**2))) if np.all(np.isfinite(e)) else float("nan")


def against_paper(claim: str, ours: float, se: float, paper: float, paper_se: float,
                  detail: str, *, scale: Scale | None = None, n_se: float = N_SE,
                  dof: float | None = None) -> Check:
    """Is our number consistent with the paper's ``paper +- paper_se``? It *fails* when
    they differ by more than ``critical(dof)`` combined standard errors (``dof``: of our
    error, by default ``scale.samples - 1``) and is otherwise undecided (agreement within
    errors is not proof); never holds."""
    dof = _dof(dof, scale)
    diff = float(ours) - float(paper)
    err = combined_se(se, paper_se)
    differs = decide(abs(diff), err, n_se, dof)
    text = (f"{detail}; ours {fmt(ours, se, 4)} vs paper {fmt(paper, paper_se, 4)}: "
            f"difference {fmt(diff, err)}")
    if differs:
        return Check(claim, False, text + f" (beyond {_threshold(n_se, dof)}: disagrees)")
    return Check(claim, None, text + f" (within {_threshold(n_se, dof)}: consistent, "
                 "undecided)" + resolving(se, abs(diff) if abs(diff) > 0 else paper_se,
                                          scale, n_se, dof))


@dataclass(frozen=True)
class Study:
    """A paper result as a runnable study (module doc)."""

    name: str
    figures: str
    claim: str
    scales: Mapping[str, dict]
    compute: Callable[[Context], list[Check]]
    cost: Callable[[dict], float] | None = None
    """Core-hours of a scale's parameters (the paper scale is quoted in the verdict)."""

    def params(self, scale: str) -> dict:
        if scale not in self.scales:
            raise ConfigError(f"--scale: expected one of {SCALES}, got {scale!r}")
        return dict(self.scales[scale])


@dataclass
class Context:
    """What ``compute`` gets: the parameters of the scale and the output helpers."""

    study: Study
    scale: str
    params: dict
    root: Path
    workers: int | None = None
    scheduler: str | None = None
    backend: str = "cpu"
    files: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def out(self) -> Path:
        return self.root / self.study.name

    def figure(self, fig, name: str, dpi: int = 110) -> Path:
        """Save a matplotlib figure as ``<study>/<name>.png`` (one of :func:`plt_figure`:
        a bare figure, which nothing else holds, so nothing is left open)."""
        path = self.out / f"{name}.png"
        savefig(fig, path, dpi=dpi)
        self.files.append(path.name)
        return path

    def table(self, name: str, rows: list[dict]) -> Path:
        """Write ``rows`` (dicts; columns in first-seen order) as ``<study>/<name>.csv``."""
        path = self.out / f"{name}.csv"
        write_text(path, csv_text(rows))
        self.files.append(path.name)
        return path

    def sweep(self, name: str, base: dict, points: list[dict], replicas: int,
              analyses: Iterable[str] = ("demixing",), seed: int = 1) -> SweepData:
        """Run (or finish) the sweep ``OUT/sweeps/<name>-<scale>`` and collect it."""
        from .. import sweep as sw

        spec = sw.parse({"base": base, "points": points,
                         "sweep": {"replicas": int(replicas), "seed": int(seed),
                                   "analyses": list(analyses)}})
        folder = self.root / "sweeps" / f"{name}-{self.scale}"
        manifest = sw.execute(spec, folder, workers=self.workers, scheduler=self.scheduler,
                              backend=self.backend)
        failed = [rid for rid, e in manifest["runs"].items() if e["status"] == "failed"]
        if failed:
            self.notes.append(f"sweep {folder.name}: {len(failed)} run(s) failed, e.g. "
                              f"{failed[0]}: {manifest['runs'][failed[0]].get('error')}")
        data = sw.collect(folder)
        return SweepData(folder, points, data["runs"], data["curves"])


@dataclass
class SweepData:
    """A collected sweep: its folder, the points asked for, every run's row (flattened
    ``result.json``) and the ensemble curves per point label.

    The observables of the studies come from :meth:`analyses`: every run's trajectory
    analysed again by :func:`vertexmix.analysis.trajectory.analyze_trajectory` (with the
    run's stored ``run.t_eq``), so that a finished sweep is read with the present
    definitions (cluster radius, DP excess, equilibration) whenever it was run."""

    folder: Path
    points: list[dict]
    rows: list[dict]
    curves: dict
    _analysed: dict = field(default_factory=dict, repr=False)

    def runs_at(self, point: dict) -> list[dict]:
        """The done runs of ``point``."""
        return [r for r in self.rows if r["status"] == "done"
                and all(_same(r.get(k), v) for k, v in point.items())]

    def analyses(self, point: dict) -> list:
        """:class:`~vertexmix.analysis.trajectory.TrajectoryAnalysis` of every done run of
        ``point`` (computed once per run)."""
        from ..analysis.trajectory import analyze_trajectory

        out = []
        for path in self.trajectories(point):
            key = str(path)
            if key not in self._analysed:
                self._analysed[key] = analyze_trajectory(path)
            out.append(self._analysed[key])
        return out

    def summaries(self, point: dict) -> list[dict]:
        """The flattened analysis summary of every done run of ``point``."""
        rows = []
        for a in self.analyses(point):
            flat: dict = {}
            flatten("", a.summary(), flat)
            rows.append(flat)
        return rows

    def values(self, point: dict, key: str) -> np.ndarray:
        """``key`` (e.g. ``"dp_excess"``, ``"d_eff_by_type.1"``) of every done run of
        ``point`` from the present analysis, else from the sweep's row (NaN where
        missing)."""
        runs = self.runs_at(point)
        summaries = self.summaries(point) if runs else []
        return np.array([_float(s[key] if key in s else r.get(key))
                         for r, s in zip(runs, summaries, strict=True)], dtype=float)

    def mean_sem(self, point: dict, key: str) -> tuple[float, float, int]:
        """Mean, standard error over runs and count of the finite values. A single run has
        no error (NaN): the block error of its plateau leaves out how much the plateau
        depends on the initial tiling and types, which dominates at small N."""
        return mean_sem(self.values(point, key))

    def plateau(self, point: dict, series: str, column: int,
                fraction: float = 0.25) -> tuple[float, float, int]:
        """Plateau (last ``fraction`` of the equilibrated frames) of the per-type series
        ``series`` (e.g. ``"cluster_radius"``) of type ``column``, per run; mean, standard
        error over runs and count."""
        from ..analysis.transport import plateau

        return mean_sem([plateau(a.equilibrated(getattr(a, series))[:, column], fraction)[0]
                         for a in self.analyses(point)])

    def curve(self, point: dict) -> dict[str, np.ndarray] | None:
        """Ensemble-mean columns of ``point`` (``time``, ``dp.mean``, ``dp.sem``,
        ``dp_excess.mean``, ``cluster_radius_type{b}.mean``, ``cluster_wraps_type{b}.mean``,
        ``msd_t``, ``msd.mean``...) or None when it has no analysed run."""
        from ..analysis.trajectory import ensemble_curves

        runs = self.analyses(point)
        if not runs:
            return None
        c = ensemble_curves(runs)
        return {("time" if k == "time" else "msd_t" if k == "msd_t" else
                 k.removesuffix("_sem") + (".sem" if k.endswith("_sem") else ".mean")): v
                for k, v in c.items() if k != "step"}

    def trajectories(self, point: dict) -> list[Path]:
        return [self.folder / "runs" / r["run_id"] / "trajectory.h5"
                for r in self.runs_at(point)]


def _same(a, b) -> bool:
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=1e-12)
    except (TypeError, ValueError):
        return a == b


def _float(v) -> float:
    try:
        return float(v) if v not in (None, "") else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def mean_sem(values) -> tuple[float, float, int]:
    """Mean, standard error (ddof 1; NaN below two values) and count of finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan"), 0
    se = float(v.std(ddof=1) / np.sqrt(v.size)) if v.size > 1 else float("nan")
    return float(v.mean()), se, int(v.size)


def csv_text(rows: list[dict]) -> str:
    columns = list(dict.fromkeys(k for r in rows for k in r))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, restval="")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()


def fmt(x: float, se: float | None = None, digits: int = 3) -> str:
    """``x`` (and ``+- se``) with ``digits`` significant figures; ``nan`` stays ``nan``."""
    if x is None or not np.isfinite(x):
        return "nan"
    s = f"{x:.{digits}g}"
    return s if se is None or not np.isfinite(se) else f"{s} +- {se:.2g}"


def below(claim: str, ours: float, se: float, bound: float, bound_se: float,
          detail: str, *, scale: Scale | None = None) -> Check:
    """``ours < bound`` (the paper's bound with its quoted error ``bound_se``, 0 when it
    quotes none): :func:`significance` of ``bound - ours`` with the combined error."""
    return significance(claim, float(bound) - float(ours), combined_se(se, bound_se),
                        f"{detail}; ours {fmt(ours, se)} vs bound {fmt(bound, bound_se)}",
                        scale=scale)


def every(claim: str, checks: list[Check], detail: str = "") -> Check:
    """One check from several (one per point): fails when any fails, holds when all hold,
    undecided otherwise (or without any); the detail lists each."""
    marks = {True: "holds", False: "fails", None: "undecided"}
    outcomes = [c.holds for c in checks]
    holds = (None if not checks else False if False in outcomes
             else True if all(o is True for o in outcomes) else None)
    parts = [f"{c.claim}: {marks[c.holds]} ({c.detail})" for c in checks]
    return Check(claim, holds, "; ".join(([detail] if detail else []) + parts))


def log10_se(mean: float, se: float) -> tuple[float, float]:
    """``log10(mean)`` and its standard error ``se / (mean ln 10)`` (NaN for mean <= 0)."""
    if not (mean is not None and np.isfinite(mean) and mean > 0):
        return float("nan"), float("nan")
    return float(np.log10(mean)), float(se / (mean * np.log(10.0))) if se is not None \
        else float("nan")


def crossing_with_error(x, y, se, level: float) -> tuple[float, float]:
    """:func:`crossing` of ``y`` through ``level`` and its standard error, propagated from
    the errors ``se`` of the two points it interpolates between: with ``u = (level -
    y0)/(y1 - y0)``, ``se_x = (x1 - x0)/(y1 - y0) sqrt((1 - u)^2 se0^2 + u^2 se1^2)``."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    e = np.asarray([np.nan if v is None else v for v in se], dtype=float)
    xc = crossing(x, y, level)
    if not np.isfinite(xc):
        return xc, float("nan")
    ok = np.isfinite(x) & np.isfinite(y)
    order = np.argsort(x[ok])
    xs, ys, es = x[ok][order], y[ok][order], e[ok][order]
    i = int(np.searchsorted(xs, xc))
    i = min(max(i, 1), xs.size - 1)
    dy = ys[i] - ys[i - 1]
    u = (level - ys[i - 1]) / dy
    err = (xs[i] - xs[i - 1]) / abs(dy) * np.sqrt((1 - u) ** 2 * es[i - 1] ** 2
                                                  + u ** 2 * es[i] ** 2)
    return xc, float(err)


def trend(x, y) -> float:
    """Least-squares slope of ``y`` on ``x`` over the finite pairs (NaN below two)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2 or np.ptp(x[ok]) == 0:
        return float("nan")
    return float(np.polyfit(x[ok], y[ok], 1)[0])


def slope_with_error(x, y, sem=None) -> tuple[float, float]:
    """Least-squares slope of ``y`` on ``x`` and its standard error.

    With standard errors ``sem`` of every ``y`` (all finite and > 0) the fit is weighted,
    ``w = 1/sem^2``, and ``se = 1 / sqrt(sum w (x - x_w)^2)``; otherwise the error comes
    from the residuals (NaN with fewer than three points).
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    e = np.full(x.shape, np.nan) if sem is None else np.asarray(
        [np.nan if v is None else v for v in sem], dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, e = x[ok], y[ok], e[ok]
    if x.size < 2 or np.ptp(x) == 0:
        return float("nan"), float("nan")
    if np.all(np.isfinite(e) & (e > 0)):
        w = 1.0 / e**2
        xm = np.sum(w * x) / w.sum()
        sxx = np.sum(w * (x - xm) ** 2)
        slope = np.sum(w * (x - xm) * y) / sxx
        return float(slope), float(1.0 / np.sqrt(sxx))
    slope, icpt = np.polyfit(x, y, 1)
    if x.size < 3:
        return float(slope), float("nan")
    resid = y - (slope * x + icpt)
    se = np.sqrt(np.sum(resid**2) / (x.size - 2) / np.sum((x - x.mean()) ** 2))
    return float(slope), float(se)


def trend_check(claim: str, x, y, sem, sign: int, detail: str, *,
                scale: Scale | None = None, size: float | None = None,
                dof: float | None = None) -> Check:
    """Does ``y`` rise (``sign = +1``) or fall (``-1``) with ``x``? :func:`significance` of
    ``sign * slope`` (weighted by ``sem`` when given): holds when the slope has that sign by
    more than the threshold (:func:`critical`; ``dof`` by default that of each ``sem``,
    ``scale.samples - 1``), fails when it has the other sign by more, and is undecided in
    between, or without an error estimate."""
    slope, se = slope_with_error(x, y, sem)
    return significance(claim, sign * slope, se,
                        f"{detail}; slope {fmt(slope)} +- {fmt(se)}", scale=scale, size=size,
                        dof=dof)


def shrunk(params: dict, paper: dict) -> list[str]:
    """What a scale changed relative to the paper's: ``"key: paper -> this"`` lines."""
    return [f"{k}: {paper[k]} -> {params[k]}" for k in paper
            if k in params and params[k] != paper[k] and not k.startswith("_")]


def run_study(study: Study, scale: str = "quick", out: str | Path = "reproduce", *,
              workers: int | None = None, scheduler: str | None = None,
              backend: str = "cpu") -> dict:
    """Run ``study`` at ``scale`` into ``out`` (module doc); returns the verdict dict.
    ``backend="gpu"``: its sweeps run in GPU batches (vertexmix.gpu)."""
    params = study.params(scale)
    ctx = Context(study, scale, params, Path(out), workers, scheduler, backend)
    ctx.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    checks = study.compute(ctx)
    seconds = time.perf_counter() - t0
    paper = dict(study.scales["paper"])
    changes = shrunk(params, paper)
    verdict = {
        "study": study.name, "figures": study.figures, "claim": study.claim, "scale": scale,
        "parameters": params, "shrunk": changes, "seconds": round(seconds, 1),
        "paper_core_hours": None if study.cost is None else round(study.cost(paper), 2),
        "checks": [c.as_dict() for c in checks],
        "agree": sum(c.holds is True for c in checks),
        "disagree": sum(c.holds is False for c in checks),
        "undecided": sum(c.holds is None for c in checks),
        "notes": list(ctx.notes), "files": list(ctx.files) + ["verdict.txt", "verdict.json"],
        "time_unit": "tau_s^0 = 1000 tau (monodisperse s0 = 3.85)",
    }
    write_text(ctx.out / "verdict.txt", verdict_text(verdict))
    write_text(ctx.out / "verdict.json", json.dumps(verdict, indent=1, default=float) + "\n")
    return verdict


def verdict_text(v: dict) -> str:
    mark = {True: "AGREES   ", False: "DISAGREES", None: "UNDECIDED"}
    lines = [f"{v['study']} ({v['figures']}) at scale {v['scale']}: {v['seconds']} s",
             f"paper: {v['claim']}", ""]
    for c in v["checks"]:
        lines.append(f"[{mark[c['holds']]}] {c['claim']}")
        lines.append(f"            {c['detail']}")
    lines.append("")
    if v["shrunk"]:
        lines.append("shrunk from the paper's parameters:")
        lines += [f"  {s}" for s in v["shrunk"]]
    else:
        lines.append("the paper's parameters, unchanged")
    if v["paper_core_hours"] is not None:
        lines.append(f"paper scale costs about {v['paper_core_hours']} core-hours "
                     "(measured speed of this machine)")
    lines += [f"note: {n}" for n in v["notes"]]
    lines.append(f"times in {v['time_unit']}")
    return "\n".join(lines) + "\n"


def time_base(n_cells: int, dt: float, temperature: float, time_tau: float, frames: int,
              t_eq: float = 0.0, **model) -> dict:
    """The ``[base]`` table of a Brownian sweep running ``time_tau`` (tau, equilibration
    included: the tables' "total time 2 x 10^5 + t_eq") in ``frames`` trajectory frames;
    the first ``t_eq`` (tau) is recorded as ``run.t_eq`` and left out of the plateaus and
    fits by the analysis."""
    steps = int(round(time_tau / dt))
    every = max(1, steps // int(frames))
    return {"tissue": {"cells": int(n_cells)},
            "model": {k: float(v) for k, v in model.items()},
            "dynamics": {"dt": float(dt), "temperature": float(temperature)},
            "run": {"steps": steps, "write_every": every,
                    "checkpoint_every": max(every, steps // 4), "t_eq": float(t_eq)}}


def plt_figure(ncols: int = 1, nrows: int = 1, width: float = 4.2, height: float = 3.4):
    """A bare :class:`~matplotlib.figure.Figure` (no pyplot, no backend selected: module
    doc of :mod:`vertexmix.plot`) with an ``nrows x ncols`` grid of axes (always a 2-D
    array), for :meth:`Context.figure`."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height * nrows))
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def colors(n: int, cmap: str | None = None) -> list:
    """``n`` colours; by default from green to dark red (the paper's order of increasing
    disparity), dark enough to read on white."""
    import matplotlib
    from matplotlib.colors import LinearSegmentedColormap

    cm = (LinearSegmentedColormap.from_list("disparity", ["#1a9850", "#7a8f00", "#d95f02",
                                                          "#b2182b"])
          if cmap is None else matplotlib.colormaps[cmap])
    return [cm(i / max(1, n - 1)) if cmap is None else cm(0.1 + 0.8 * i / max(1, n - 1))
            for i in range(n)]


def crossing(x, y, level: float) -> float:
    """The first ``x`` at which ``y`` rises through ``level`` (linear interpolation over
    the finite points, sorted by ``x``); NaN when it does not inside the range (never
    reaches it, or starts above it)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    order = np.argsort(x)
    x, y = x[order], y[order]
    if x.size == 0:
        return float("nan")
    if y[0] >= level:
        return float("nan")  # above the level already: the crossing lies below the range
    for i in range(1, x.size):
        if y[i - 1] < level <= y[i]:
            return float(x[i - 1] + (level - y[i - 1]) / (y[i] - y[i - 1]) * (x[i] - x[i - 1]))
    return float("nan")
