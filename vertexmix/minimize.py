"""FIRE energy minimization of the vertex model, optionally with one edge length held fixed.

FIRE (Bitzek, Koskinen, Gaehler, Moseler, Gumbsch, PRL 97, 170201 (2006)) is damped
molecular dynamics (unit vertex masses) with velocity mixing. One step, in order:

1. forces ``F = -dE/dr`` at the current positions (T1s on edges shorter than ``l_c``
   are done first, then forces recomputed; a T1 zeroes all velocities);
2. ``P = F . v``; ``v <- (1 - alpha) v + alpha |v| F_hat``;
3. if ``P > 0`` for more than ``n_min`` steps in a row: ``dt <- min(f_inc dt, dt_max)``,
   ``alpha <- f_alpha alpha``; if ``P <= 0``: ``dt <- f_dec dt``, ``v <- 0``,
   ``alpha <- alpha_start``;
4. semi-implicit Euler: ``v <- v + F dt``, ``r <- r + v dt`` (wrapped into the box).

It stops when the largest vertex force ``max_i |F_i|`` is below ``tol`` (the paper uses
1e-13, energy units per length) or after ``max_steps`` steps; ``converged`` says which.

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
:data:`ZERO_LENGTH`; the energy differs from the 4-fold vertex by ``O(1e-12)``. T1s are
never done on the held edge nor on an edge that touches it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from .energy import EnergyKernelInputs, accumulate_forces
from .errors import ConfigError
from .geometry import min_image, wrap
from .model import _number
from .tissue import Tissue
from .topology import T1_NEW_LENGTH_FACTOR, apply_t1s

ZERO_LENGTH = 1e-12
"""Length used for a held edge asked to be 0 (the 4-fold vertex), in units of sqrt(<A0>)."""

ROTATION_LENGTH = 0.01
"""Below this held length the orientation's inertia stops shrinking with ``l``: the
rotation freezes as ``l -> 0``, where the energy no longer depends on it (and the force
across a nearly zero-length edge is dominated by rounding of its unit vector)."""


@dataclass(frozen=True)
class FIRE:
    """FIRE parameters (Bitzek et al. 2006; their recommended values except the time steps:
    ``dt_start`` is the paper's Table S3 dt = 0.01, ``dt_max = 5 dt_start``, because at
    Ka = 100 a larger dt_max makes FIRE creep without converging).

    dt_start: initial time step. dt_max: largest time step. n_min: steps with ``P > 0``
    before dt may grow. f_inc, f_dec: dt growth and cut factors. alpha_start: initial
    mixing. f_alpha: mixing decay factor. tol: stop when max |F_i| < tol. max_steps: step
    cap. l_c: T1 threshold edge length during minimization (0 disables T1s).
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

    def __post_init__(self) -> None:
        s = object.__setattr__
        for name in ("dt_start", "dt_max", "f_inc", "f_dec", "alpha_start", "f_alpha", "tol"):
            s(self, name, _number(name, getattr(self, name), positive=True))
        s(self, "l_c", _number("l_c", self.l_c, nonnegative=True))
        for name in ("n_min", "max_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ConfigError(f"{name}: expected a whole number >= 0, got {v!r}")
            s(self, name, int(v))
        if self.dt_max < self.dt_start:
            raise ConfigError(f"dt_max: must be >= dt_start ({self.dt_start}), got {self.dt_max}")
        if not (self.f_dec < 1.0 and self.f_inc >= 1.0 and self.f_alpha < 1.0):
            raise ConfigError("f_dec and f_alpha must be < 1 and f_inc >= 1")

    def replace(self, **kw) -> FIRE:
        d = self.as_dict()
        d.update(kw)
        return FIRE(**d)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass
class MinimizeResult:
    """Outcome of a minimization: the relaxed ``tissue`` (a new object), its ``energy``,
    the largest (constrained) vertex force ``max_force``, ``steps`` taken, ``converged``
    (``max_force < tol``), ``t1_count`` T1s done, ``bad_cell`` (>= 0 if a cell inverted: the
    result is then unusable)."""

    tissue: Tissue
    energy: float
    max_force: float
    steps: int
    converged: bool
    t1_count: int
    bad_cell: int = -1


@nb.njit(cache=True)
def _held_drop(candidates, n_short, cell_vertices, cell_nverts, hi, hj):
    """Remove T1 candidates that touch vertex ``hi`` or ``hj``; return the new count."""
    max_sides = cell_vertices.shape[1]
    m = 0
    for s in range(n_short):
        c = candidates[s] // max_sides
        k = candidates[s] % max_sides
        a = cell_vertices[c, k]
        b = cell_vertices[c, (k + 1) % cell_nverts[c]]
        if a == hi or a == hj or b == hi or b == hj:
            continue
        candidates[m] = candidates[s]
        m += 1
    return m


@nb.njit(cache=True)
def fire_kernel(
    positions, cell_vertices, cell_nverts, vertex_cells, cell_types, cell_a0, cell_p0,
    ka, kp, gamma, box, dt_start, dt_max, n_min, f_inc, f_dec, alpha_start, f_alpha,
    tol, max_steps, l_c, hi, hj, held_length, forces, vel, candidates, stamps, step0,
):
    """Minimize in place. ``hi < 0``: no held edge. Returns
    ``(energy, max_force, steps, t1_done, bad_cell)``."""
    nv = positions.shape[0]
    new_length = T1_NEW_LENGTH_FACTOR * l_c
    held = hi >= 0
    half_l = 0.5 * held_length
    mx = 0.0
    my = 0.0
    theta = 0.0
    vmx = 0.0
    vmy = 0.0
    omega = 0.0
    inertia = 0.5 * max(held_length, ROTATION_LENGTH)
    if held:
        dx = min_image(positions[hj, 0] - positions[hi, 0], box[0])
        dy = min_image(positions[hj, 1] - positions[hi, 1], box[1])
        theta = math.atan2(dy, dx)
        mx = positions[hi, 0] + 0.5 * dx
        my = positions[hi, 1] + 0.5 * dy
    dt = dt_start
    alpha = alpha_start
    n_pos = 0
    t1_done = 0
    for v in range(nv):
        vel[v, 0] = 0.0
        vel[v, 1] = 0.0
    energy = 0.0
    fmax = np.inf
    step = 0
    while True:
        if held:  # place the held pair from (m, theta)
            cx = math.cos(theta)
            cy = math.sin(theta)
            positions[hi, 0] = wrap(mx - half_l * cx, box[0])
            positions[hi, 1] = wrap(my - half_l * cy, box[1])
            positions[hj, 0] = wrap(mx + half_l * cx, box[0])
            positions[hj, 1] = wrap(my + half_l * cy, box[1])
        energy, n_short, bad = accumulate_forces(
            positions, cell_vertices, cell_nverts, vertex_cells, cell_types, cell_a0, cell_p0,
            ka, kp, gamma, box, forces, l_c, candidates,
        )
        if bad >= 0:
            return energy, np.inf, step, t1_done, bad
        if n_short > 0 and held:
            n_short = _held_drop(candidates, n_short, cell_vertices, cell_nverts, hi, hj)
        if n_short > 0:
            done = apply_t1s(candidates, n_short, positions, cell_vertices, cell_nverts,
                             vertex_cells, box, new_length, stamps, step0 + step)
            if done > 0:
                t1_done += done
                energy, n_short, bad = accumulate_forces(
                    positions, cell_vertices, cell_nverts, vertex_cells, cell_types, cell_a0,
                    cell_p0, ka, kp, gamma, box, forces, 0.0, candidates,
                )
                if bad >= 0:
                    return energy, np.inf, step, t1_done, bad
                for v in range(nv):
                    vel[v, 0] = 0.0
                    vel[v, 1] = 0.0
                vmx = vmy = omega = 0.0
                alpha = alpha_start
                n_pos = 0
        # generalised forces of the held pair; zero the Cartesian ones
        fmx = fmy = q = aq = rel = 0.0
        if held:
            nx = -math.sin(theta)
            ny = math.cos(theta)
            fmx = forces[hi, 0] + forces[hj, 0]
            fmy = forces[hi, 1] + forces[hj, 1]
            rel = (forces[hj, 0] - forces[hi, 0]) * nx + (forces[hj, 1] - forces[hi, 1]) * ny
            q = half_l * rel
            aq = q / inertia
            forces[hi, 0] = 0.0
            forces[hi, 1] = 0.0
            forces[hj, 0] = 0.0
            forces[hj, 1] = 0.0
        # convergence test on the largest (constrained) vertex force
        f2max = 0.0
        for v in range(nv):
            f2 = forces[v, 0] * forces[v, 0] + forces[v, 1] * forces[v, 1]
            if f2 > f2max:
                f2max = f2
        if held:
            f2 = 0.25 * (fmx * fmx + fmy * fmy) + 0.25 * aq * aq
            if f2 > f2max:
                f2max = f2
        fmax = math.sqrt(f2max)
        if fmax < tol or step >= max_steps:
            break
        # FIRE mixing on the generalised velocity (v, v_m, omega)
        power = 0.0
        v2 = 0.0
        a2 = 0.0
        for v in range(nv):
            power += forces[v, 0] * vel[v, 0] + forces[v, 1] * vel[v, 1]
            v2 += vel[v, 0] * vel[v, 0] + vel[v, 1] * vel[v, 1]
            a2 += forces[v, 0] * forces[v, 0] + forces[v, 1] * forces[v, 1]
        if held:
            power += fmx * vmx + fmy * vmy + q * omega
            v2 += vmx * vmx + vmy * vmy + omega * omega
            a2 += 0.25 * (fmx * fmx + fmy * fmy) + aq * aq
        if power > 0.0:
            scale = alpha * math.sqrt(v2 / a2) if a2 > 0.0 else 0.0
            keep = 1.0 - alpha
            for v in range(nv):
                vel[v, 0] = keep * vel[v, 0] + scale * forces[v, 0]
                vel[v, 1] = keep * vel[v, 1] + scale * forces[v, 1]
            if held:
                vmx = keep * vmx + scale * 0.5 * fmx
                vmy = keep * vmy + scale * 0.5 * fmy
                omega = keep * omega + scale * aq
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
            vmx = vmy = omega = 0.0
        # semi-implicit Euler step
        for v in range(nv):
            vel[v, 0] += dt * forces[v, 0]
            vel[v, 1] += dt * forces[v, 1]
            positions[v, 0] = wrap(positions[v, 0] + dt * vel[v, 0], box[0])
            positions[v, 1] = wrap(positions[v, 1] + dt * vel[v, 1], box[1])
        if held:
            vmx += dt * 0.5 * fmx
            vmy += dt * 0.5 * fmy
            omega += dt * aq
            mx += dt * vmx
            my += dt * vmy
            theta += dt * omega
        step += 1
    if held:
        mx = wrap(mx, box[0])
        my = wrap(my, box[1])
    return energy, fmax, step, t1_done, -1


def minimize(tissue: Tissue, model, fire: FIRE | None = None, *,
             held_edge: tuple[int, int] | None = None, length: float | None = None,
             **overrides) -> MinimizeResult:
    """Relax ``tissue`` to the nearest local minimum of the energy (eq. 2) with FIRE.

    ``held_edge=(i, j)`` (two vertex ids sharing an edge) with ``length=l`` keeps
    ``|r_j - r_i| = l`` (``l = 0`` means :data:`ZERO_LENGTH`); everything else relaxes.
    ``overrides`` replace fields of ``fire`` (``tol=1e-12``...). The input is not changed.
    """
    fire = (fire or FIRE())
    if overrides:
        fire = fire.replace(**overrides)
    t = tissue.copy()
    p = EnergyKernelInputs(t, model)
    hi = hj = -1
    held_l = 0.0
    if held_edge is not None:
        hi, hj = (int(held_edge[0]), int(held_edge[1]))
        check_edge(t, hi, hj)
        if length is None:
            raise ConfigError("length: a held edge needs a length")
        held_l = _number("length", length, nonnegative=True)
        held_l = max(held_l, ZERO_LENGTH)
    forces = np.empty_like(t.positions)
    vel = np.empty_like(t.positions)
    candidates = np.empty(t.n_cells * t.cell_vertices.shape[1], dtype=np.int64)
    stamps = np.full(t.n_cells, -1, dtype=np.int64)
    e, fmax, steps, t1s, bad = fire_kernel(
        t.positions, t.cell_vertices, t.cell_nverts, t.vertex_cells, t.cell_types,
        p.cell_a0, p.cell_p0, p.ka, p.kp, p.gamma, t.box, fire.dt_start, fire.dt_max,
        fire.n_min, fire.f_inc, fire.f_dec, fire.alpha_start, fire.f_alpha, fire.tol,
        fire.max_steps, fire.l_c, hi, hj, held_l, forces, vel, candidates, stamps, 0,
    )
    return MinimizeResult(t, float(e), float(fmax), int(steps),
                          bool(bad < 0 and fmax < fire.tol), int(t1s), int(bad))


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


def edge_length(tissue: Tissue, i: int, j: int) -> float:
    """Minimum-image distance between vertices ``i`` and ``j``."""
    d = tissue.positions[j] - tissue.positions[i]
    d -= tissue.box * np.round(d / tissue.box)
    return float(np.hypot(d[0], d[1]))


def max_force(tissue: Tissue, model) -> float:
    """Largest vertex force ``max_i |F_i|`` of an unconstrained tissue."""
    from .energy import energy_and_forces

    _, f = energy_and_forces(tissue, model)
    return float(np.sqrt((f * f).sum(axis=1)).max())
