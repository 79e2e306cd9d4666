"""T1 energy barriers: one edge shrunk to zero length in a relaxed tissue (paper:
"Zero-temperature T1 energy barriers", Fig. 5, S6, S9).

Tissue barrier. The tissue is first annealed (Brownian dynamics at T = 0.01, Table S4;
:mod:`vertexmix.landscape.anneal`) and relaxed with FIRE (energy ``E_0``). A chosen edge of
relaxed length ``l_0`` is then held at ``l_k = l_0 (1 - k / n_steps)``, ``k = 0..n_steps``
(default 20 equal steps), minimizing everything else at each ``l_k`` starting from the
previous minimum (:func:`vertexmix.landscape.minimize.minimize` with ``held_edge``). The
profile is ``E(l_k)`` and the barrier ``E_b = E(l = 0) - E_0`` (energy units Kp <A0>).

Classes of edges (the types of their four cells) and the signed disparities
``Delta_s``, ``alpha_s`` of the 3:1 classes: :mod:`vertexmix.landscape.edges`;
``delta E_b(Delta) = E_b(Delta_s = +Delta) - E_b(Delta_s = -Delta)``. The symmetric
four-cell cluster: :mod:`vertexmix.landscape.four_cell`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.statistics import mean_sem
from ..base.errors import ConfigError, SimulationError
from ..base.optional import require
from ..base.progress import progress_bar
from ..base.tasks import TaskStore, ordered_results
from ..engine.fire import FIRE
from ..engine.geometry import edge_length
from ..engine.model import VertexModel
from ..engine.tissue import Tissue
from .anneal import TABLE_ANNEAL, Anneal
from .edges import CLASS_NAMES, class_index, edge_table
from .held_edge import ZERO_LENGTH
from .minimize import minimize

BARRIER_FIRE = FIRE(tol=1e-13, max_steps=100_000)
"""FIRE settings of the relaxed tissue and of the final ``l = 0`` minimization: the
paper's (Table S4; the tolerance is raised to the rounding floor where that is higher,
:func:`vertexmix.landscape.minimize.force_floor`). Profiles whose relaxed tissue or final
minimization did not converge are counted in ``n_unconverged`` and left out of means."""
PROFILE_TOL = 1e-6
"""Force tolerance of the intermediate ``0 < l < l_0`` minimizations (they only carry the
tissue along the path and draw the profile; energy error ~ tol^2 / stiffness)."""
DEFAULT_STEPS = 20
"""Shrinking steps of a tissue barrier profile (the paper's Table S4 does not say)."""
DEFAULT_EDGES = 250
"""Edges sampled per class (the paper's Table S4: 250 edges)."""


@dataclass
class BarrierProfile:
    """``E(l)`` along the shrinking of one edge: ``lengths`` (l_0 ... 0), ``energies``,
    ``e0`` (relaxed energy), ``barrier = E(0) - e0``, ``converged`` (every step reached the
    force tolerance), ``edge`` (vertex ids) and ``class_name``."""

    lengths: np.ndarray
    energies: np.ndarray
    e0: float
    barrier: float
    converged: bool
    edge: tuple[int, int]
    class_name: str = ""
    max_force: float = 0.0
    failed: str = ""
    """The :class:`SimulationError` that ended the profile (two vertices met, a cell
    inverted), or "": a failed profile is not converged and has a NaN barrier."""

    def as_dict(self) -> dict:
        return {"edge": list(self.edge), "class": self.class_name, "barrier": self.barrier,
                "e0": self.e0, "converged": self.converged, "max_force": self.max_force,
                "failed": self.failed,
                "profile": {"length": self.lengths.tolist(),
                            "energy_minus_e0": (self.energies - self.e0).tolist()}}


def shrink_edge(tissue: Tissue, model: VertexModel, edge: tuple[int, int], *,
                n_steps: int = DEFAULT_STEPS, fire: FIRE = BARRIER_FIRE,
                profile_tol: float = PROFILE_TOL, e0: float | None = None,
                start_length: float | None = None, class_name: str = "") -> BarrierProfile:
    """Hold ``edge`` at ``l_k = l_0 (1 - k/n_steps)`` and minimize at each (module doc).

    ``tissue`` should already be relaxed; ``e0`` defaults to its energy at ``l_0``.
    ``start_length`` replaces ``l_0`` (the four-cell cluster starts from ``l_H``). The
    first and last points use ``fire.tol``, the others ``max(profile_tol, fire.tol)``;
    ``converged`` refers to the last (the barrier).
    """
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
        raise ConfigError(f"steps: expected a whole number >= 1, got {n_steps!r}")
    i, j = int(edge[0]), int(edge[1])
    l0 = edge_length(tissue, i, j) if start_length is None else float(start_length)
    lengths = l0 * (1.0 - np.arange(n_steps + 1) / n_steps)
    energies = np.empty(n_steps + 1)
    current, ok, fmax = tissue, True, 0.0
    loose = fire.replace(tol=max(float(profile_tol), fire.tol))
    for k, length in enumerate(lengths):
        f = fire if k in (0, n_steps) else loose
        r = minimize(current, model, f, held_edge=(i, j), length=length)
        current = r.tissue
        energies[k] = r.energy
    ok, fmax = r.converged, r.max_force
    e_ref = energies[0] if e0 is None else float(e0)
    return BarrierProfile(lengths, energies, e_ref, float(energies[-1] - e_ref), bool(ok),
                          (i, j), class_name, fmax)


def relax(tissue: Tissue, model: VertexModel, fire: FIRE = BARRIER_FIRE,
          anneal: Anneal = TABLE_ANNEAL, seed: int | None = None) -> tuple:
    """Anneal ``tissue`` (:func:`vertexmix.landscape.anneal.anneal`, noise from ``seed``) and
    minimize it: the relaxed state of a barrier computation. Returns the
    :class:`vertexmix.landscape.minimize.MinimizeResult` and the
    :class:`vertexmix.landscape.anneal.AnnealResult`."""
    from .anneal import anneal as run_anneal

    a = run_anneal(tissue, model, anneal, seed=seed)
    return minimize(a.tissue, model, fire), a


def edge_barrier(tissue: Tissue, model: VertexModel, index: int, *, relaxed: bool = False,
                 n_steps: int = DEFAULT_STEPS, fire: FIRE = BARRIER_FIRE,
                 anneal: Anneal = TABLE_ANNEAL, seed: int | None = None) -> BarrierProfile:
    """Barrier of edge ``index`` of ``tissue.edges()`` after annealing and relaxing the
    tissue (:func:`relax`; skipped if ``relaxed``). The index refers to the relaxed tissue
    (T1s may renumber edges). ``converged`` needs the relaxation converged too."""
    ok = True
    if not relaxed:
        r, _ = relax(tissue, model, fire, anneal, seed)
        tissue, e0, ok = r.tissue, r.energy, r.converged
    else:
        e0 = None
    table = edge_table(tissue)
    n = table.vertices.shape[0]
    if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < n:
        raise ConfigError(f"edge: index {index!r} does not exist (the tissue has {n} edges, "
                          f"0..{n - 1})")
    k = int(table.classes[index])
    if k < 0:
        raise ConfigError(f"edge: edge {index} does not have four distinct cells")
    p = shrink_edge(tissue, model, tuple(table.vertices[index]), n_steps=n_steps,
                    fire=fire, e0=e0, class_name=CLASS_NAMES[k])
    p.converged = p.converged and ok
    return p


@dataclass
class ClassSample:
    """Barriers of many edges of one class: ``barriers`` of the converged profiles (the
    relaxed tissue and the final minimization both converged) and the tissue each came
    from (``tissues``), their ``mean`` and standard error ``se``, every profile in
    ``profiles``, ``n_unconverged`` profiles left out, and the number of tissues used.

    The edges of one tissue are not independent: in an annealed fluid tissue many give the
    same barrier to 1e-10 (docs/landscape.md). ``se`` is therefore the cluster-robust
    error over tissues, ``sqrt(T/(T-1) sum_t n_t^2 (m_t - m)^2) / n`` (``n_t`` converged
    edges of mean ``m_t`` in tissue ``t``, ``T`` tissues, ``n`` edges): NaN from a single
    tissue; ``se_edges`` is the naive ``std / sqrt(n)`` over edges."""

    class_name: str
    barriers: np.ndarray
    profiles: list = field(default_factory=list)
    n_tissues: int = 0
    n_unconverged: int = 0
    anneal_dt_used: float = float("nan")
    """The smallest annealing step used (:mod:`vertexmix.landscape.anneal`: halved after an
    inverted cell)."""
    tissues: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    failed_tissues: list = field(default_factory=list)
    """The messages of the tissues whose relaxation failed numerically (no profiles)."""

    @property
    def n_failed(self) -> int:
        """Profiles that failed numerically (counted in ``n_unconverged`` too)."""
        return sum(bool(p.failed) for p in self.profiles)

    @property
    def mean(self) -> float:
        return mean_sem(self.barriers)[0]

    @property
    def se(self) -> float:
        n = self.barriers.size
        ids = np.unique(self.tissues)
        if n < 2 or ids.size < 2:
            return float("nan")
        m = self.barriers.mean()
        s2 = sum((self.tissues == t).sum() ** 2
                 * (self.barriers[self.tissues == t].mean() - m) ** 2 for t in ids)
        return float(np.sqrt(ids.size / (ids.size - 1) * s2) / n)

    @property
    def se_edges(self) -> float:
        return mean_sem(self.barriers)[1]

    @property
    def converged_fraction(self) -> float:
        return self.barriers.size / max(1, len(self.profiles))

    def to_dataframe(self):
        """One row per converged edge: ``tissue`` (the tissue it came from) and ``barrier``,
        as a pandas DataFrame (needs pandas: ``pip install "vertexmix[dataframe]"``)."""
        return require("pandas", extra="dataframe").DataFrame(
            {"tissue": self.tissues, "barrier": self.barriers})

    def as_dict(self, profiles: bool = False) -> dict:
        d = {"class": self.class_name, "n_edges": len(self.profiles),
             "n_converged": int(self.barriers.size), "n_unconverged": self.n_unconverged,
             "converged_fraction": self.converged_fraction, "mean": self.mean, "se": self.se,
             "se_edges": self.se_edges, "n_failed": self.n_failed,
             "n_failed_tissues": len(self.failed_tissues),
             "n_tissues": self.n_tissues, "anneal_dt_used": self.anneal_dt_used}
        if profiles:
            d["profiles"] = [p.as_dict()["profile"] for p in self.profiles]
        return d


def _tissue_barriers(args) -> tuple[list, float, str]:
    """Anneal and relax tissue ``t`` (or a random one from ``seeds``) and shrink, in a
    seeded random order, every edge of class ``k`` it has, up to ``cap``:
    ``(profiles, annealing step used, failure)``. A profile that fails numerically is kept
    as failed (:attr:`BarrierProfile.failed`); a relaxation that fails gives no profiles
    and its message as ``failure``."""
    model, name, k, t, seeds, n_cells, cap, n_steps, fire, anneal = args
    from ..engine.build import assign_types, random_tissue

    s1, s2, s3 = seeds
    if t is None:
        t = assign_types(random_tissue(n_cells, seed=s1), "random", seed=s2)
    try:
        r, a = relax(t, model, fire, anneal, seed=s1 ^ s3)
    except SimulationError as exc:
        return [], float("nan"), str(exc)
    table = edge_table(r.tissue)
    idx = np.flatnonzero(table.classes == k)
    np.random.default_rng(s3).shuffle(idx)
    profiles = []
    for e in idx[:cap]:
        edge = tuple(int(v) for v in table.vertices[e])
        try:
            p = shrink_edge(r.tissue, model, edge, n_steps=n_steps, fire=fire, e0=r.energy,
                            class_name=name)
        except SimulationError as exc:
            nan = np.full(n_steps + 1, np.nan)
            p = BarrierProfile(nan, nan, r.energy, float("nan"), False, edge, name,
                               float("nan"), str(exc))
        p.converged = p.converged and r.converged
        profiles.append(p)
    return profiles, a.dt, ""


MAX_FAILED_TISSUES = 10
"""A class sample stops when this many tissues have failed numerically in their relaxation
before any profile is done (a :class:`SimulationError` if every tissue tried failed)."""


def sample_class(model: VertexModel, name: str, n_edges: int = DEFAULT_EDGES, *, n_cells: int = 80,
                 seed: int = 0, tissue: Tissue | None = None, max_tissues: int = 1000,
                 n_steps: int = DEFAULT_STEPS, fire: FIRE = BARRIER_FIRE,
                 anneal: Anneal = TABLE_ANNEAL, per_tissue: int | None = None,
                 workers: int = 1, progress: bool = False,
                 store: TaskStore | str | Path | None = None,
                 scheduler: str | None = None) -> ClassSample:
    """Barriers of ``n_edges`` random edges of class ``name``.

    With ``tissue`` given, edges come from that one tissue (annealed and relaxed first; at
    most as many as it has). Otherwise from fresh random tissues of ``n_cells`` cells with
    random 50:50 types (as in the paper: N = 80, 250 edges), each annealed and relaxed
    (:func:`relax`), until ``n_edges`` are done, at most ``per_tissue`` from each (default:
    all it has). Tissue ``m`` is built from the seeds
    ``SeedSequence(seed).spawn(...)[m]``, and its class edges are taken in a seeded random
    order, so the result does not depend on ``workers`` (spawned processes that each take
    whole tissues, consumed in order; the last tissues in flight may be computed and
    dropped). A class absent from every tissue tried raises :class:`ConfigError`. With a
    ``store`` folder each tissue's profiles are kept as they finish and not computed again
    (:mod:`vertexmix.base.tasks`): a killed sample resumes, and a larger one with the
    same ``per_tissue`` extends it (a tissue's task asks for ``min(n_edges, per_tissue)``
    edges). With a Dask ``scheduler`` address its workers compute the tissues.
    ``progress`` shows the edges done on a bar on stderr (:mod:`vertexmix.base.progress`).
    """
    k = class_index(name)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers: expected a whole number >= 1, got {workers!r}")
    if per_tissue is not None and (isinstance(per_tissue, bool)
                                   or not isinstance(per_tissue, int) or per_tissue < 1):
        raise ConfigError(f"per_tissue: expected a whole number >= 1, got {per_tissue!r}")
    cap = n_edges if per_tissue is None else per_tissue
    limit = 1 if tissue is not None else max_tissues
    children = np.random.SeedSequence(seed).spawn(limit)

    def task(m: int, cap: int) -> tuple:
        seeds = tuple(int(x) for x in children[m].generate_state(3) & 0x7FFFFFFF)
        return (model, name, k, tissue, seeds, n_cells, cap, n_steps, fire, anneal)

    profiles: list = []
    origin: list = []  # the tissue of each profile
    dts: list = []
    n_t = 0
    bar = progress_bar(n_edges, enabled=progress, desc=f"class {name}", unit="edge")
    # every tissue is asked for min(n_edges, cap) edges and the last one is cut, so that a
    # tissue's task (and its stored result) does not depend on what came before it
    tasks = (task(m, min(n_edges, cap)) for m in range(limit))
    results = ordered_results(_tissue_barriers, tasks, workers=workers, store=store,
                              scheduler=scheduler)
    failures: list[str] = []
    for done, dt, failure in results:
        if failure:
            failures.append(failure)
            n_t += 1
            if not profiles and len(failures) >= min(MAX_FAILED_TISSUES, limit):
                break
            continue
        dts.append(dt)
        done = done[: n_edges - len(profiles)]
        profiles += done
        origin += [n_t] * len(done)
        n_t += 1
        bar.update(len(done))
        if len(profiles) >= n_edges:
            break
    results.close()
    bar.close()
    if not profiles and failures and len(failures) == n_t:
        raise SimulationError(f"class {name}: the relaxation failed in every one of {n_t} "
                              f"tissue(s) tried: {failures[0]}")
    if not profiles:
        where = "the tissue" if tissue is not None else f"{n_t} random tissues"
        failed = f" ({len(failures)} of them failed numerically)" if failures else ""
        raise ConfigError(f"class: no edge of class {name!r} in {where}{failed}")
    ok = np.array([p.converged for p in profiles], dtype=bool)
    barriers = np.array([p.barrier for p in profiles])[ok]
    return ClassSample(name, barriers, profiles, n_t, int((~ok).sum()),
                       float(min(dts)) if dts else float("nan"),
                       np.asarray(origin, dtype=np.int64)[ok], failures)


def differential_barrier(s_av: float, delta: float, *, role: str = "end",
                         n_edges: int = DEFAULT_EDGES,
                         seed: int = 0, **kw) -> dict:
    """``delta E_b(Delta) = E_b(Delta_s = +Delta) - E_b(Delta_s = -Delta)`` for the 3:1
    classes with the minority cell at an end (``role="end"``) or in the pair."""
    model_kw = {k: kw.pop(k) for k in ("ka", "kp", "a0_ratio", "gamma") if k in kw}
    model = VertexModel.bidisperse(s_av, delta, **model_kw)
    names = ("00|01", "11|01") if role == "end" else ("01|00", "01|11")
    if role not in ("end", "pair"):
        raise ConfigError(f"role: expected 'end' or 'pair', got {role!r}")
    a = sample_class(model, names[0], n_edges, seed=seed, **kw)  # minority type 1
    b = sample_class(model, names[1], n_edges, seed=seed, **kw)  # minority type 0
    # Delta_s = s0[minority] - s0[majority]: +Delta for minority type 1 when delta > 0
    plus, minus = (a, b) if delta >= 0 else (b, a)
    return {"delta": delta, "role": role, "eb_plus": plus.mean, "se_plus": plus.se,
            "eb_minus": minus.mean, "se_minus": minus.se,
            "delta_eb": plus.mean - minus.mean, "se": float(np.hypot(plus.se, minus.se)),
            "n_converged": int(plus.barriers.size + minus.barriers.size),
            "n_profiles": len(plus.profiles) + len(minus.profiles),
            "anneal_dt_used": min(plus.anneal_dt_used, minus.anneal_dt_used)}


def converged_barrier(profile: BarrierProfile) -> float:
    """The barrier of ``profile``, NaN when its minimizations did not converge."""
    return profile.barrier if profile.converged else float("nan")


__all__ = ["BARRIER_FIRE", "ZERO_LENGTH", "BarrierProfile", "ClassSample",
           "converged_barrier", "differential_barrier", "edge_barrier", "relax",
           "sample_class", "shrink_edge"]
