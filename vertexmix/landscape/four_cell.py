"""The symmetric four-cell cluster and its T1 barrier (paper SI, Fig. S7, S8).

Four unit-area regular hexagons around one edge
(:func:`vertexmix.engine.build.four_cell_cluster`): the pair sharing it (type 1) and the
two ends (type 0). The shared edge is shrunk from ``l_H`` to zero as in a tissue
(:func:`vertexmix.landscape.barriers.shrink_edge`).
"""

from __future__ import annotations

import numpy as np

from ..base.errors import ConfigError
from ..engine.build import HEX_EDGE, four_cell_cluster
from ..engine.fire import FIRE
from ..engine.model import VertexModel
from .barriers import BarrierProfile, converged_barrier, shrink_edge

FOUR_CELL_KA = 1000.0
"""Area stiffness of the cluster (paper SI: Ka = 1000)."""
FOUR_CELL_STEPS = 40
"""Shrinking steps of the shared edge, ``l_H`` to 0."""
FOUR_CELL_FIRE = FIRE(dt_start=0.002, dt_max=0.01, tol=1e-13, l_c=0.0)
"""Ka = 1000 needs a smaller dt_max; the tolerance is the paper's 1e-13, raised to the
rounding floor (1.4e-11 at Ka = 1000, :func:`vertexmix.landscape.minimize.force_floor`);
no T1s in the cluster."""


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
                      n_steps: int = FOUR_CELL_STEPS, ka: float = FOUR_CELL_KA,
                      fire: FIRE = FOUR_CELL_FIRE) -> BarrierProfile:
    """Barrier of the symmetric four-cell cluster (paper SI, Fig. S7, S8).

    The shared edge is held at ``l_k = l_H (1 - k/n_steps)``, each minimization started from
    the previous one; ``barrier = E(0) - E(l_H)``. For one cell type the barrier vanishes
    for ``s0 >= 3.812`` (the pair cells can become regular pentagons at l = 0).
    """
    s0_other = s0_pair if s0_other is None else s0_other
    model = four_cell_model(s0_pair, s0_other, a0_ratio, ka=ka)
    return shrink_edge(four_cell_cluster(), model, (0, 1), n_steps=n_steps, fire=fire,
                       start_length=HEX_EDGE, class_name="11|00")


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
