"""T1 energy barriers: one edge shrunk to zero length in a relaxed tissue, and the
symmetric four-cell cluster (paper: "Zero-temperature T1 energy barriers", Fig. 5, S6-S8).

Tissue barrier. The tissue is first annealed (Brownian dynamics at T = 0.01, Table S4;
:mod:`vertexmix.anneal`) and relaxed with FIRE (energy ``E_0``). A chosen edge of
relaxed length ``l_0`` is then held at ``l_k = l_0 (1 - k / n_steps)``, ``k = 0..n_steps``
(default 20 equal steps), minimizing everything else at each ``l_k`` starting from the
previous minimum (:func:`vertexmix.minimize.minimize` with ``held_edge``). The profile is
``E(l_k)`` and the barrier ``E_b = E(l = 0) - E_0`` (energy units Kp <A0>).

Classes. An edge has four cells (see :mod:`vertexmix.topology`): the pair ``U, D`` that
share it (they lose contact in the T1) and the ends ``L, R`` (they gain it). Its class is
``"PP|EE"``: the types of the pair and of the ends, each written as ``00``, ``01`` or
``11`` (9 classes). The 3:1 classes are a single cell of the minority type among three of
the other: ``00|01`` and ``11|01`` (minority at an end: it invades between the pair),
``01|00`` and ``01|11`` (minority in the pair: it leaves). Signed disparities:
``Delta_s = s0[minority] - s0[majority]`` and ``alpha_s = A0[majority] / A0[minority]``;
``delta E_b(Delta) = E_b(Delta_s = +Delta) - E_b(Delta_s = -Delta)``.

Four-cell barrier: see :func:`four_cell_cluster` and :func:`four_cell_barrier`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .anneal import TABLE_ANNEAL, Anneal
from .errors import ConfigError
from .geometry import edge_cells, edge_length
from .minimize import FIRE, ZERO_LENGTH, minimize
from .model import VertexModel
from .tissue import MAX_SIDES, Tissue

PAIR_CODES = ("00", "01", "11")
CLASS_NAMES = tuple(f"{p}|{e}" for p in PAIR_CODES for e in PAIR_CODES)
"""The 9 edge classes ``"pair|ends"``; index ``3 * (types of pair) + (types of ends)``."""

MINORITY_AT_END = {"00|01": 1, "11|01": 0}
MINORITY_IN_PAIR = {"01|00": 1, "01|11": 0}
BARRIER_FIRE = FIRE(tol=1e-13, max_steps=100_000)
"""FIRE settings of the relaxed tissue and of the final ``l = 0`` minimization: the
paper's (Table S4; the tolerance is raised to the rounding floor where that is higher,
:func:`vertexmix.minimize.force_floor`). Profiles whose relaxed tissue or final
minimization did not converge are counted in ``n_unconverged`` and left out of means."""
PROFILE_TOL = 1e-6
"""Force tolerance of the intermediate ``0 < l < l_0`` minimizations (they only carry the
tissue along the path and draw the profile; energy error ~ tol^2 / stiffness)."""
DEFAULT_STEPS = 20


def class_index(name: str) -> int:
    """Index of a class name such as ``"00|01"`` (raises :class:`ConfigError`)."""
    if name not in CLASS_NAMES:
        raise ConfigError(f"class: unknown edge class {name!r}; choose one of {CLASS_NAMES}")
    return CLASS_NAMES.index(name)


@dataclass
class EdgeTable:
    """Every unique edge of a tissue: ``vertices`` (Ne, 2), ``cells`` (Ne, 4) as
    ``U, D, L, R`` (pair first, -1 where missing), ``classes`` (Ne,) index into
    :data:`CLASS_NAMES` (-1: not four distinct cells, no T1 possible)."""

    vertices: np.ndarray
    cells: np.ndarray
    classes: np.ndarray

    def of_class(self, name: str) -> np.ndarray:
        """Indices of the edges of class ``name``."""
        return np.flatnonzero(self.classes == class_index(name))

    def counts(self) -> dict[str, int]:
        return {n: int(np.sum(self.classes == k)) for k, n in enumerate(CLASS_NAMES)}


def edge_table(tissue: Tissue) -> EdgeTable:
    """Classify every edge of ``tissue`` by the types of its four cells (module doc)."""
    e, pair = edge_cells(tissue)
    ci, cj = tissue.vertex_cells[e[:, 0]], tissue.vertex_cells[e[:, 1]]
    ok = np.all(pair >= 0, axis=1)  # two cells share the edge
    rows = np.arange(e.shape[0])
    off_i = (ci != pair[:, :1]) & (ci != pair[:, 1:])  # the third cell at each end
    off_j = (cj != pair[:, :1]) & (cj != pair[:, 1:])
    cells = np.column_stack([pair, ci[rows, np.argmax(off_i, axis=1)],
                             cj[rows, np.argmax(off_j, axis=1)]]).astype(np.int64)
    cells[~ok] = -1
    valid = ok & np.all(cells >= 0, axis=1)
    distinct = valid.copy()
    srt = np.sort(cells, axis=1)
    distinct &= np.all(srt[:, 1:] != srt[:, :-1], axis=1)
    types = tissue.cell_types[np.maximum(cells, 0)]
    cls = 3 * (types[:, 0] + types[:, 1]) + types[:, 2] + types[:, 3]
    cls = np.where(distinct, cls, -1)
    return EdgeTable(e.astype(np.int64), cells, cls.astype(np.int64))


def signed_disparity(model: VertexModel, name: str) -> dict | None:
    """``Delta_s`` and ``alpha_s`` of a 3:1 class (module doc), or None for the others."""
    minority = MINORITY_AT_END.get(name, MINORITY_IN_PAIR.get(name))
    if minority is None:
        return None
    major = 1 - minority
    return {"delta_s": model.s0[minority] - model.s0[major],
            "alpha_s": model.a0[major] / model.a0[minority],
            "minority_type": minority,
            "role": "end" if name in MINORITY_AT_END else "pair"}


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

    def as_dict(self) -> dict:
        return {"edge": list(self.edge), "class": self.class_name, "barrier": self.barrier,
                "e0": self.e0, "converged": self.converged, "max_force": self.max_force,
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
    """Anneal ``tissue`` (:func:`vertexmix.anneal.anneal`, noise from ``seed``) and
    minimize it: the relaxed state of a barrier computation. Returns the
    :class:`vertexmix.minimize.MinimizeResult` and the
    :class:`vertexmix.anneal.AnnealResult`."""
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
    """The smallest annealing step used (:mod:`vertexmix.anneal`: halved after an
    inverted cell)."""
    tissues: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def mean(self) -> float:
        return float(self.barriers.mean()) if self.barriers.size else float("nan")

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
        n = self.barriers.size
        return float(self.barriers.std(ddof=1) / np.sqrt(n)) if n > 1 else float("nan")

    @property
    def converged_fraction(self) -> float:
        return self.barriers.size / max(1, len(self.profiles))

    def as_dict(self, profiles: bool = False) -> dict:
        d = {"class": self.class_name, "n_edges": len(self.profiles),
             "n_converged": int(self.barriers.size), "n_unconverged": self.n_unconverged,
             "converged_fraction": self.converged_fraction, "mean": self.mean, "se": self.se,
             "se_edges": self.se_edges,
             "n_tissues": self.n_tissues, "anneal_dt_used": self.anneal_dt_used}
        if profiles:
            d["profiles"] = [p.as_dict()["profile"] for p in self.profiles]
        return d


def _tissue_barriers(args) -> tuple[list, int]:
    """Anneal and relax tissue ``t`` (or a random one from ``seeds``) and shrink, in a
    seeded random order, every edge of class ``k`` it has, up to ``cap``:
    ``(profiles, annealing step used)``."""
    model, name, k, t, seeds, n_cells, cap, n_steps, fire, anneal = args
    from .build import assign_types, random_tissue

    s1, s2, s3 = seeds
    if t is None:
        t = assign_types(random_tissue(n_cells, seed=s1), "random", seed=s2)
    r, a = relax(t, model, fire, anneal, seed=s1 ^ s3)
    table = edge_table(r.tissue)
    idx = np.flatnonzero(table.classes == k)
    np.random.default_rng(s3).shuffle(idx)
    profiles = [shrink_edge(r.tissue, model, tuple(table.vertices[e]), n_steps=n_steps,
                            fire=fire, e0=r.energy, class_name=name) for e in idx[:cap]]
    for p in profiles:
        p.converged = p.converged and r.converged
    return profiles, a.dt


def sample_class(model: VertexModel, name: str, n_edges: int = 250, *, n_cells: int = 80,
                 seed: int = 0, tissue: Tissue | None = None, max_tissues: int = 1000,
                 n_steps: int = DEFAULT_STEPS, fire: FIRE = BARRIER_FIRE,
                 anneal: Anneal = TABLE_ANNEAL, per_tissue: int | None = None,
                 workers: int = 1) -> ClassSample:
    """Barriers of ``n_edges`` random edges of class ``name``.

    With ``tissue`` given, edges come from that one tissue (annealed and relaxed first; at
    most as many as it has). Otherwise from fresh random tissues of ``n_cells`` cells with
    random 50:50 types (as in the paper: N = 80, 250 edges), each annealed and relaxed
    (:func:`relax`), until ``n_edges`` are done, at most ``per_tissue`` from each (default:
    all it has). Tissue ``m`` is built from the seeds
    ``SeedSequence(seed).spawn(...)[m]``, and its class edges are taken in a seeded random
    order, so the result does not depend on ``workers`` (spawned processes that each take
    whole tissues, consumed in order; the last tissues in flight may be computed and
    dropped). A class absent from every tissue tried raises :class:`ConfigError`.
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
    if workers == 1:
        while len(profiles) < n_edges and n_t < limit:
            done, dt = _tissue_barriers(task(n_t, min(n_edges - len(profiles), cap)))
            profiles += done
            origin += [n_t] * len(done)
            dts.append(dt)
            n_t += 1
    else:
        # tissues are consumed in order while `workers` more are in flight; a tissue's time
        # varies several-fold (minimizations that hit the step cap), so no lockstep batches
        import multiprocessing as mp
        from collections import deque
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
            pending: deque = deque()
            submitted = 0
            while len(profiles) < n_edges and (pending or submitted < limit):
                while len(pending) < workers and submitted < limit:
                    pending.append(pool.submit(_tissue_barriers,
                                               task(submitted, min(n_edges, cap))))
                    submitted += 1
                done, dt = pending.popleft().result()
                dts.append(dt)
                done = done[: n_edges - len(profiles)]
                profiles += done
                origin += [n_t] * len(done)
                n_t += 1
            for fut in pending:
                fut.cancel()
    if not profiles:
        where = "the tissue" if tissue is not None else f"{n_t} random tissues"
        raise ConfigError(f"class: no edge of class {name!r} in {where}")
    ok = np.array([p.converged for p in profiles], dtype=bool)
    barriers = np.array([p.barrier for p in profiles])[ok]
    return ClassSample(name, barriers, profiles, n_t, int((~ok).sum()), float(min(dts)),
                       np.asarray(origin, dtype=np.int64)[ok])


def differential_barrier(s_av: float, delta: float, *, role: str = "end", n_edges: int = 250,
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


# ---------------------------------------------------------------- symmetric four-cell cluster
HEX_EDGE = float(np.sqrt(2.0 / (3.0 * np.sqrt(3.0))))
"""Edge length ``l_H`` of a regular hexagon of unit area (0.6204)."""
FOUR_CELL_KA = 1000.0
FOUR_CELL_FIRE = FIRE(dt_start=0.002, dt_max=0.01, tol=1e-13, l_c=0.0)
"""Ka = 1000 needs a smaller dt_max; the tolerance is the paper's 1e-13, raised to the
rounding floor (1.4e-11 at Ka = 1000, :func:`vertexmix.minimize.force_floor`); no T1s in
the cluster."""


def four_cell_cluster(box: float = 10.0) -> Tissue:
    """Four unit-area regular hexagons around one horizontal edge, free outer boundary.

    Cells: 0 = L, 1 = R (the ends, type 0), 2 = U, 3 = D (the pair sharing the central
    edge, type 1). The central edge is vertices ``(0, 1)``, length :data:`HEX_EDGE`. The
    cluster sits in the middle of a periodic box of side ``box`` (no cell sees an image).
    """
    a = HEX_EDGE
    h = a * np.sqrt(3.0) / 2.0
    pts = {"i": (-a / 2, 0), "j": (a / 2, 0), "p": (-a, h), "r": (a, h), "q": (-a, -h),
           "s": (a, -h), "u1": (a / 2, 2 * h), "u2": (-a / 2, 2 * h), "d1": (-a / 2, -2 * h),
           "d2": (a / 2, -2 * h), "l1": (-2 * a, h), "l2": (-2.5 * a, 0), "l3": (-2 * a, -h),
           "r1": (2 * a, -h), "r2": (2.5 * a, 0), "r3": (2 * a, h)}
    names = list(pts)
    rings = [["i", "p", "l1", "l2", "l3", "q"],  # L
             ["j", "s", "r1", "r2", "r3", "r"],  # R
             ["i", "j", "r", "u1", "u2", "p"],  # U
             ["j", "i", "q", "d1", "d2", "s"]]  # D
    positions = np.asarray([pts[n] for n in names]) + box / 2
    cv = np.full((4, MAX_SIDES), -1, dtype=np.int32)
    vc = np.full((len(names), 3), -1, dtype=np.int32)
    fill = np.zeros(len(names), dtype=np.int64)
    for c, ring in enumerate(rings):
        for k, n in enumerate(ring):
            v = names.index(n)
            cv[c, k] = v
            vc[v, fill[v]] = c
            fill[v] += 1
    return Tissue(np.array([box, box]), positions, cv, np.full(4, 6), vc,
                  np.array([0, 0, 1, 1]))


def four_cell_model(s0_pair: float, s0_other: float, a0_ratio: float = 1.0, *,
                    ka: float = FOUR_CELL_KA, kp: float = 1.0) -> VertexModel:
    """Model of the cluster: type 0 = ends, type 1 = pair; ``a0_ratio = A0_pair/A0_other``
    with the mean preferred area of the four cells kept at 1."""
    alpha = float(a0_ratio)
    if not alpha > 0:
        raise ConfigError(f"a0_ratio: must be > 0, got {a0_ratio!r}")
    a_other = 2.0 / (1.0 + alpha)
    return VertexModel(ka=ka, kp=kp, a0=(a_other, alpha * a_other), s0=(s0_other, s0_pair))


def four_cell_barrier(s0_pair: float, s0_other: float | None = None, a0_ratio: float = 1.0, *,
                      n_steps: int = 40, ka: float = FOUR_CELL_KA,
                      fire: FIRE = FOUR_CELL_FIRE) -> BarrierProfile:
    """Barrier of the symmetric four-cell cluster (paper SI, Fig. S6-S7).

    The shared edge is held at ``l_k = l_H (1 - k/n_steps)``, each minimization started from
    the previous one; ``barrier = E(0) - E(l_H)``. For one cell type the barrier vanishes
    for ``s0 >= 3.812`` (the pair cells can become regular pentagons at l = 0).
    """
    s0_other = s0_pair if s0_other is None else s0_other
    model = four_cell_model(s0_pair, s0_other, a0_ratio, ka=ka)
    return shrink_edge(four_cell_cluster(), model, (0, 1), n_steps=n_steps, fire=fire,
                       start_length=HEX_EDGE, class_name="11|00")


def converged_barrier(profile: BarrierProfile) -> float:
    """The barrier of ``profile``, NaN when its minimizations did not converge."""
    return profile.barrier if profile.converged else float("nan")


def four_cell_map(s0_pair_values, s0_other_values, a0_ratio: float = 1.0,
                  **kw) -> np.ndarray:
    """Barriers on a grid, shape ``(len(s0_other_values), len(s0_pair_values))``; NaN where
    a minimization did not converge."""
    return np.array([[converged_barrier(four_cell_barrier(sp, so, a0_ratio, **kw))
                      for sp in s0_pair_values] for so in s0_other_values])


def four_cell_area_map(a0_ratios, s0_values, **kw) -> np.ndarray:
    """Barriers over (area ratio ``A0_pair/A0_other``, s0 of all four cells), shape
    ``(len(s0_values), len(a0_ratios))``; ratios > 1 put the big cells in the pair; NaN
    where a minimization did not converge."""
    return np.array([[converged_barrier(four_cell_barrier(s, s, r, **kw)) for r in a0_ratios]
                     for s in s0_values])


def plot_profiles(profiles, path=None, *, title: str = "", ax=None):
    """``E(l) - E_0`` against ``l`` for one or more profiles, on ``ax`` (a new figure if
    None), written as a PNG at ``path`` when given; returns the Axes (conventions in
    :mod:`vertexmix.plot`)."""
    from .plot import new_axes, save_axes

    made = ax is None
    if made:
        ax = new_axes((5, 3.6), for_file=path is not None)
    for p in profiles:
        ax.plot(p.lengths, p.energies - p.e0, "-", lw=1, alpha=0.8 if len(profiles) < 10 else 0.3,
                marker="o" if len(profiles) == 1 else None, ms=3)
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlabel("held edge length l")
    ax.set_ylabel("E(l) - E_0")
    ax.invert_xaxis()
    if title:
        ax.set_title(title, fontsize=9)
    return save_axes(ax, path, dpi=150, tight=made)


def plot_map(values, x, y, path=None, *, xlabel: str, ylabel: str, title: str = "",
             ax=None):
    """Heat map of barriers ``values[len(y), len(x)]`` on ``ax`` (a new figure if None),
    written as a PNG at ``path`` when given; returns the Axes."""
    from .plot import new_axes, save_axes

    made = ax is None
    if made:
        ax = new_axes((5, 4), for_file=path is not None)
    im = ax.pcolormesh(x, y, values, shading="nearest", cmap="coolwarm",
                       vmin=0.0, vmax=max(float(np.nanmax(values)), 1e-6))
    ax.figure.colorbar(im, ax=ax, label="barrier E(0) - E(l_H)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    return save_axes(ax, path, dpi=150, tight=made)


__all__ = ["CLASS_NAMES", "HEX_EDGE", "ZERO_LENGTH", "BarrierProfile", "ClassSample",
           "EdgeTable", "differential_barrier", "edge_barrier", "edge_table",
           "four_cell_area_map", "four_cell_barrier", "four_cell_cluster", "four_cell_map",
           "relax", "sample_class", "shrink_edge", "signed_disparity"]
