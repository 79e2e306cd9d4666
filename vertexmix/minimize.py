"""FIRE energy minimization of the vertex model, optionally with one edge length held fixed.

FIRE (Bitzek, Koskinen, Gaehler, Moseler, Gumbsch, PRL 97, 170201 (2006)) is damped
molecular dynamics (unit vertex masses) with velocity mixing. One step, in order:

1. forces ``F = -dE/dr`` at the current positions (T1s on edges shorter than ``l_c``
   are done first, shortest edge first, by the driver of the Brownian dynamics,
   :func:`vertexmix.topology.t1_pass`; then forces are recomputed; a T1 zeroes all
   velocities);
2. ``P = F . v``; ``v <- (1 - alpha) v + alpha |v| F_hat``;
3. if ``P > 0`` for more than ``n_min`` steps in a row: ``dt <- min(f_inc dt, dt_max)``,
   ``alpha <- f_alpha alpha``; if ``P <= 0``: ``dt <- f_dec dt``, ``v <- 0``,
   ``alpha <- alpha_start``;
4. semi-implicit Euler: ``v <- v + F dt``, ``r <- r + v dt`` (wrapped into the box).

It stops when the largest vertex force ``max_i |F_i|`` is below ``tol`` (the paper uses
1e-13, energy units per length) or after ``max_steps`` steps; ``converged`` says which.
Three rules make that test mean what it says (docs/landscape.md has the measurements):

* Rounding floor. Positions are doubles in a box of side ``L``, so no state has forces
  much below ``(Ka max(A0) + Kp) ulp(L)``; ``tol`` is raised to :func:`force_floor`
  (8 times that: 1.4e-12 at Ka = 100, N = 80) where it is higher, and ``tol`` of the
  result says which was applied.
* Flip-flops. In fluid tissues an edge can collapse, T1, and collapse back for ever
  where the minimum has a four-fold vertex. A T1 on four cells that have already done
  :data:`FLIP_LIMIT` T1s in this minimization is not done: the edge is held at
  :data:`ZERO_LENGTH` (a four-fold vertex, counted in ``four_fold``) instead.
* Energy stall. In fluid tissues the minimum is flat (floppy modes) and the force decays
  as a power of the step, not exponentially. A run that reaches ``max_steps`` counts as
  converged, ``stalled``, when its energy changed by less than ``stall_de`` over the
  second half of the run and every force is below ``stall_force`` (runs of at least
  1000 steps; the energy is then within about ``stall_de`` of the minimum).

Held edge. For the T1 energy barriers one edge ``(i, j)`` is held at length ``l``: its two
vertices are replaced by generalised coordinates, the edge midpoint ``m`` (mass 2, force
``F_i + F_j``) and its orientation ``theta`` (``r_i = m - l/2 d``, ``r_j = m + l/2 d``,
``d = (cos theta, sin theta)``; generalised force ``Q = (l/2) (F_j - F_i) . n``,
``n = (-sin theta, cos theta)``, with inertia ``I = max(l, l_rot)/2``,
``l_rot =`` :data:`ROTATION_LENGTH`, so the rotation stays well conditioned as
``l -> 0``). The length is therefore exact to rounding (<< 1e-10) at every step. The
force reported for the held pair is ``max(|F_i + F_j|/2, |Q| / (2 I))``: for
``l >= l_rot`` this is the constrained Cartesian force ``(F_i + F_j)/2 +- ((F_j - F_i) . n
/ 2) n`` on each vertex. Forces are undefined at
``l = 0`` exactly (the unit vector of a zero-length edge), so ``l = 0`` is realised as
:data:`ZERO_LENGTH`; the energy differs from the 4-fold vertex by ``O(1e-12)``, and
there the orientation is no degree of freedom (its torque, ``O(l |F|)``, is left out of
the dynamics and of the force test). The four-fold vertices of flip-flops are held edges
of this kind too. T1s are never done on a held edge nor on an edge that touches one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from .energy import EnergyKernelInputs, accumulate_forces, mesh_of
from .errors import ConfigError, SimulationError
from .geometry import edge_vector, wrap
from .model import _number
from .tissue import Tissue
from .topology import T1_NEW_LENGTH_FACTOR, t1_pass

ZERO_LENGTH = 1e-12
"""Length used for a held edge asked to be 0 (the 4-fold vertex), in units of sqrt(<A0>)."""

ROTATION_LENGTH = 0.01
"""Below this held length the orientation's inertia stops shrinking with ``l``: the
rotation freezes as ``l -> 0``, where the energy no longer depends on it (and the force
across a nearly zero-length edge is dominated by rounding of its unit vector)."""

FLIP_LIMIT = 20
"""T1s on the same four cells allowed in one minimization; the next one is a flip-flop
and ends as a four-fold vertex (module doc)."""

FLOOR_FACTOR = 8.0
"""Safety factor of :func:`force_floor` (module doc; calibrated in docs/landscape.md)."""


@dataclass(frozen=True)
class FIRE:
    """FIRE parameters (Bitzek et al. 2006; their recommended values except the time steps:
    ``dt_start`` is the paper's Table S3 dt = 0.01, ``dt_max = 5 dt_start``, because at
    Ka = 100 a larger dt_max makes FIRE creep without converging).

    dt_start: initial time step. dt_max: largest time step. n_min: steps with ``P > 0``
    before dt may grow. f_inc, f_dec: dt growth and cut factors. alpha_start: initial
    mixing. f_alpha: mixing decay factor. tol: stop when max |F_i| < tol. max_steps: step
    cap. l_c: T1 threshold edge length during minimization (0 disables T1s). stall_de,
    stall_force: the energy stall criterion of the module doc (``stall_de = 0`` turns it
    off).
    """

    dt_start: float = 0.01
    dt_max: float = 0.05
    n_min: int = 5
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.1
    f_alpha: float = 0.99
    tol: float = 1e-13
    max_steps: int = 100_000
    l_c: float = 0.04
    stall_de: float = 1e-7
    stall_force: float = 1e-6

    def __post_init__(self) -> None:
        s = object.__setattr__
        for name in ("dt_start", "dt_max", "f_inc", "f_dec", "alpha_start", "f_alpha", "tol",
                     "stall_force"):
            s(self, name, _number(name, getattr(self, name), positive=True))
        for name in ("l_c", "stall_de"):
            s(self, name, _number(name, getattr(self, name), nonnegative=True))
        for name in ("n_min", "max_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ConfigError(f"{name}: expected a whole number >= 0, got {v!r}")
            s(self, name, int(v))
        if self.dt_max < self.dt_start:
            raise ConfigError(f"dt_max: must be >= dt_start ({self.dt_start}), got {self.dt_max}")
        if not (self.f_dec < 1.0 and self.f_inc >= 1.0 and self.f_alpha < 1.0):
            raise ConfigError("f_dec and f_alpha must be < 1 and f_inc >= 1")

    def settings(self, tol: float) -> FireSettings:
        """The fields as one :class:`FireSettings` for the kernel, with the force tolerance
        ``tol`` actually applied (:func:`force_floor`)."""
        d = self.as_dict()
        d["tol"] = float(tol)
        return FireSettings(**{k: (int if k in ("n_min", "max_steps") else float)(v)
                               for k, v in d.items()})

    def replace(self, **kw) -> FIRE:
        d = self.as_dict()
        d.update(kw)
        return FIRE(**d)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


class FireSettings(NamedTuple):
    """The :class:`FIRE` fields in the order the kernel reads them (a numba structure)."""

    dt_start: float
    dt_max: float
    n_min: int
    f_inc: float
    f_dec: float
    alpha_start: float
    f_alpha: float
    tol: float
    max_steps: int
    l_c: float
    stall_de: float
    stall_force: float


@dataclass
class MinimizeResult:
    """Outcome of a minimization: the relaxed ``tissue`` (a new object), its ``energy``,
    the largest (constrained) vertex force ``max_force``, ``steps`` taken, ``converged``
    (``max_force < tol``, or ``stalled``: the energy stall criterion of the module doc),
    ``t1_count`` T1s done, ``four_fold`` flip-flops ended as
    four-fold vertices (module doc) and ``tol``, the force tolerance applied (the larger
    of ``FIRE.tol`` and :func:`force_floor`)."""

    tissue: Tissue
    energy: float
    max_force: float
    steps: int
    converged: bool
    t1_count: int
    four_fold: int
    tol: float
    stalled: bool = False

    def as_dict(self) -> dict:
        """The numbers of the result (not the tissue)."""
        return {"energy": self.energy, "max_force": self.max_force, "steps": self.steps,
                "converged": self.converged, "stalled": self.stalled,
                "t1_count": self.t1_count, "four_fold": self.four_fold,
                "tol_applied": self.tol}


@nb.njit(cache=True)
def _hold(held, held_len, hstate, h, i, j, length, positions, box):
    """Make edge ``(i, j)`` held edge ``h`` at ``length``: its midpoint and orientation
    from the current positions, zero generalised velocity."""
    held[h, 0] = i
    held[h, 1] = j
    held_len[h] = length
    dx, dy = edge_vector(positions, i, j, box)
    hstate[h, 0] = positions[i, 0] + 0.5 * dx  # midpoint
    hstate[h, 1] = positions[i, 1] + 0.5 * dy
    hstate[h, 2] = math.atan2(dy, dx)  # theta
    hstate[h, 3] = 0.0  # midpoint velocity, angular velocity
    hstate[h, 4] = 0.0
    hstate[h, 5] = 0.0


@nb.njit(cache=True, inline="always")
def _place_held(positions, held, held_len, hstate, n_held, box):
    """Put the vertices of every held edge at ``m -+ (l/2) (cos theta, sin theta)``."""
    for h in range(n_held):
        i, j = held[h, 0], held[h, 1]
        half_l = 0.5 * held_len[h]
        cx = math.cos(hstate[h, 2])
        cy = math.sin(hstate[h, 2])
        positions[i, 0] = wrap(hstate[h, 0] - half_l * cx, box[0])
        positions[i, 1] = wrap(hstate[h, 1] - half_l * cy, box[1])
        positions[j, 0] = wrap(hstate[h, 0] + half_l * cx, box[0])
        positions[j, 1] = wrap(hstate[h, 1] + half_l * cy, box[1])


@nb.njit(cache=True)
def fire_kernel(
    mesh, params, settings, held, held_len, n_held, forces, vel, candidates, stamps, history,
):
    """Minimize the :class:`~vertexmix.energy.Mesh` ``mesh`` in place under the model
    :class:`~vertexmix.energy.Params` ``params`` with the :class:`FireSettings`
    ``settings`` (module doc). ``held[:n_held]`` are the
    edges held from the start (vertex pairs, lengths ``held_len``); rows beyond take the
    four-fold vertices of flip-flops. Returns ``(energy, max_force, steps, t1_done,
    bad_cell, n_held, stalled)``."""
    (dt_start, dt_max, n_min, f_inc, f_dec, alpha_start, f_alpha, tol, max_steps, l_c,
     stall_de, stall_force) = settings
    positions, box = mesh.positions, mesh.box
    nv = positions.shape[0]
    new_length = T1_NEW_LENGTH_FACTOR * l_c
    hstate = np.zeros((held.shape[0], 6))  # mx, my, theta, vmx, vmy, omega
    hforce = np.zeros((held.shape[0], 3))  # fmx, fmy, q / inertia
    for h in range(n_held):
        _hold(held, held_len, hstate, h, held[h, 0], held[h, 1], held_len[h], positions, box)
    dt = dt_start
    alpha = alpha_start
    n_pos = 0
    t1_done = 0
    n_hist = 0
    for v in range(nv):
        vel[v, 0] = 0.0
        vel[v, 1] = 0.0
    energy = 0.0
    fmax = np.inf
    step = 0
    e_half = np.inf  # energy at step max_steps // 2
    stalled = False
    while True:
        _place_held(positions, held, held_len, hstate, n_held, box)
        energy, n_short, bad = accumulate_forces(mesh, params, forces, l_c, candidates)
        if bad >= 0:
            return energy, np.inf, step, t1_done, bad, n_held, False
        if n_short > 0:
            before = n_held
            done, n_held, n_hist = t1_pass(candidates, n_short, mesh, params, new_length,
                                           stamps, step, None, held, n_held, history, n_hist,
                                           FLIP_LIMIT)
            for h in range(before, n_held):  # flip-flops: held as four-fold vertices
                _hold(held, held_len, hstate, h, held[h, 0], held[h, 1], ZERO_LENGTH,
                      positions, box)
            if done > 0 or n_held > before:
                t1_done += done
                _place_held(positions, held, held_len, hstate, n_held, box)  # new four-folds
                energy, n_short, bad = accumulate_forces(mesh, params, forces, 0.0, candidates)
                if bad >= 0:
                    return energy, np.inf, step, t1_done, bad, n_held, False
                for v in range(nv):
                    vel[v, 0] = 0.0
                    vel[v, 1] = 0.0
                for h in range(n_held):
                    hstate[h, 3] = hstate[h, 4] = hstate[h, 5] = 0.0
                alpha = alpha_start
                n_pos = 0
        # generalised forces of the held pairs; zero the Cartesian ones
        f2max = 0.0
        for h in range(n_held):
            i, j = held[h, 0], held[h, 1]
            nx = -math.sin(hstate[h, 2])
            ny = math.cos(hstate[h, 2])
            hforce[h, 0] = forces[i, 0] + forces[j, 0]
            hforce[h, 1] = forces[i, 1] + forces[j, 1]
            rel = (forces[j, 0] - forces[i, 0]) * nx + (forces[j, 1] - forces[i, 1]) * ny
            inertia = 0.5 * max(held_len[h], ROTATION_LENGTH)
            # a four-fold vertex (l = ZERO_LENGTH) is a point: its orientation is no
            # degree of freedom (the energy depends on it by O(l |F|) ~ 1e-12)
            hforce[h, 2] = 0.5 * held_len[h] * rel / inertia if held_len[h] > ZERO_LENGTH else 0.0
            for q in (i, j):
                forces[q, 0] = 0.0
                forces[q, 1] = 0.0
            f2 = 0.25 * (hforce[h, 0] ** 2 + hforce[h, 1] ** 2) + 0.25 * hforce[h, 2] ** 2
            if f2 > f2max:
                f2max = f2
        # convergence test on the largest (constrained) vertex force
        for v in range(nv):
            f2 = forces[v, 0] * forces[v, 0] + forces[v, 1] * forces[v, 1]
            if f2 > f2max:
                f2max = f2
        fmax = math.sqrt(f2max)
        if step == max_steps // 2:
            e_half = energy
        if fmax < tol:
            break
        if step >= max_steps:
            # the energy stall criterion (module doc): the last half of the run changed
            # the energy by less than stall_de, with every force below stall_force
            stalled = (max_steps >= 1000 and abs(e_half - energy) < stall_de
                       and fmax < stall_force)
            break
        # FIRE mixing on the generalised velocity (v, v_m, omega); the generalised force
        # of a rotation is Q = I * (q / I), so F.v = I aq omega and |F|^2 -> I aq^2 below
        power = 0.0
        v2 = 0.0
        a2 = 0.0
        for v in range(nv):
            power += forces[v, 0] * vel[v, 0] + forces[v, 1] * vel[v, 1]
            v2 += vel[v, 0] * vel[v, 0] + vel[v, 1] * vel[v, 1]
            a2 += forces[v, 0] * forces[v, 0] + forces[v, 1] * forces[v, 1]
        for h in range(n_held):
            inertia = 0.5 * max(held_len[h], ROTATION_LENGTH)
            power += (hforce[h, 0] * hstate[h, 3] + hforce[h, 1] * hstate[h, 4]
                      + inertia * hforce[h, 2] * hstate[h, 5])
            v2 += hstate[h, 3] ** 2 + hstate[h, 4] ** 2 + hstate[h, 5] ** 2
            a2 += 0.25 * (hforce[h, 0] ** 2 + hforce[h, 1] ** 2) + hforce[h, 2] ** 2
        if power > 0.0:
            scale = alpha * math.sqrt(v2 / a2) if a2 > 0.0 else 0.0
            keep = 1.0 - alpha
            for v in range(nv):
                vel[v, 0] = keep * vel[v, 0] + scale * forces[v, 0]
                vel[v, 1] = keep * vel[v, 1] + scale * forces[v, 1]
            for h in range(n_held):
                hstate[h, 3] = keep * hstate[h, 3] + scale * 0.5 * hforce[h, 0]
                hstate[h, 4] = keep * hstate[h, 4] + scale * 0.5 * hforce[h, 1]
                hstate[h, 5] = keep * hstate[h, 5] + scale * hforce[h, 2]
            n_pos += 1
            if n_pos > n_min:
                dt = min(dt * f_inc, dt_max)
                alpha *= f_alpha
        else:
            n_pos = 0
            dt *= f_dec
            alpha = alpha_start
            for v in range(nv):
                vel[v, 0] = 0.0
                vel[v, 1] = 0.0
            for h in range(n_held):
                hstate[h, 3] = hstate[h, 4] = hstate[h, 5] = 0.0
        # semi-implicit Euler step
        for v in range(nv):
            vel[v, 0] += dt * forces[v, 0]
            vel[v, 1] += dt * forces[v, 1]
            positions[v, 0] = wrap(positions[v, 0] + dt * vel[v, 0], box[0])
            positions[v, 1] = wrap(positions[v, 1] + dt * vel[v, 1], box[1])
        for h in range(n_held):
            hstate[h, 3] += dt * 0.5 * hforce[h, 0]
            hstate[h, 4] += dt * 0.5 * hforce[h, 1]
            hstate[h, 5] += dt * hforce[h, 2]
            hstate[h, 0] += dt * hstate[h, 3]
            hstate[h, 1] += dt * hstate[h, 4]
            hstate[h, 2] += dt * hstate[h, 5]
        step += 1
    return energy, fmax, step, t1_done, -1, n_held, stalled


def force_floor(tissue: Tissue, model) -> float:
    """Smallest largest-vertex force that double precision can resolve in ``tissue``:
    ``FLOOR_FACTOR * (Ka max(A0) + Kp) * ulp(L)``, with ``ulp(L)`` the spacing of doubles
    at the box side ``L`` (module doc)."""
    stiffness = float(model.ka) * float(max(model.a0)) + float(model.kp)
    return FLOOR_FACTOR * stiffness * float(np.spacing(float(np.max(tissue.box))))


def minimize(tissue: Tissue, model, fire: FIRE | None = None, *,
             held_edge: tuple[int, int] | None = None, length: float | None = None,
             **overrides) -> MinimizeResult:
    """Relax ``tissue`` to the nearest local minimum of the energy (eq. 2) with FIRE.

    ``held_edge=(i, j)`` (two vertex ids sharing an edge) with ``length=l`` keeps
    ``|r_j - r_i| = l`` (``l = 0`` means :data:`ZERO_LENGTH`); everything else relaxes.
    ``overrides`` replace fields of ``fire`` (``tol=1e-12``...). The input is not changed.
    Raises :class:`SimulationError` when a cell inverts (a numerical failure).
    """
    fire = (fire or FIRE())
    if overrides:
        fire = fire.replace(**overrides)
    t = tissue.copy()
    p = EnergyKernelInputs(t, model)
    capacity = 1 + t.n_cells  # the held edge, then the four-fold vertices of flip-flops
    held = np.full((capacity, 2), -1, dtype=np.int64)
    held_len = np.zeros(capacity)
    n_held = 0
    if held_edge is not None:
        hi, hj = (int(held_edge[0]), int(held_edge[1]))
        check_edge(t, hi, hj)
        if length is None:
            raise ConfigError("length: a held edge needs a length")
        held[0] = hi, hj
        held_len[0] = max(_number("length", length, nonnegative=True), ZERO_LENGTH)
        n_held = 1
    tol = max(fire.tol, force_floor(t, model))
    forces = np.empty_like(t.positions)
    vel = np.empty_like(t.positions)
    candidates = np.empty(t.n_cells * t.cell_vertices.shape[1], dtype=np.int64)
    stamps = np.full(t.n_cells, -1, dtype=np.int64)
    history = np.empty((4 * t.n_cells + 1024, 5), dtype=np.int64)
    e, fmax, steps, t1s, bad, n_final, stalled = fire_kernel(
        mesh_of(t), p.params, fire.settings(tol), held, held_len, n_held, forces, vel,
        candidates, stamps, history,
    )
    if bad >= 0:
        raise SimulationError(
            f"minimize: cell {bad} inverted after {steps} FIRE steps (Ka = {model.ka}, "
            f"dt_max = {fire.dt_max}); the minimization is numerically unstable: lower dt_max")
    return MinimizeResult(t, float(e), float(fmax), int(steps),
                          bool(fmax < tol or stalled), int(t1s), int(n_final - n_held), tol,
                          bool(stalled))


def check_edge(tissue: Tissue, i: int, j: int) -> None:
    """Raise :class:`ConfigError` unless vertices ``i`` and ``j`` share an edge."""
    nv = tissue.n_vertices
    if not (0 <= i < nv and 0 <= j < nv):
        raise ConfigError(f"edge: vertex ids ({i}, {j}) out of range 0..{nv - 1}")
    shared = set(tissue.vertex_cells[i]) & set(tissue.vertex_cells[j]) - {-1}
    if i == j or len(shared) < 1:
        raise ConfigError(f"edge: vertices {i} and {j} do not share an edge")
    c = next(iter(shared))
    ring = list(tissue.cell_vertices[c, : tissue.cell_nverts[c]])
    a, b = ring.index(i), ring.index(j)
    if (a - b) % len(ring) not in (1, len(ring) - 1):
        raise ConfigError(f"edge: vertices {i} and {j} do not share an edge")


def max_force(tissue: Tissue, model) -> float:
    """Largest vertex force ``max_i |F_i|`` of an unconstrained tissue."""
    from .energy import energy_and_forces

    _, f = energy_and_forces(tissue, model)
    return float(np.sqrt((f * f).sum(axis=1)).max())
