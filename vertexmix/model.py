"""Parameters of the two-type vertex model energy (paper eq. 1 and 2).

    E = sum_c [ Ka (A_c - A0_c)^2 + Kp (P_c - P0_c)^2 ] + gamma * sum_{heterotypic e} l_e

with ``P0_c = s0_c sqrt(A0_c)``. ``Ka`` and ``Kp`` are global, ``A0`` and ``s0`` are per
cell type (index 0 and 1), ``gamma`` acts only on edges between cells of different type.
Units: lengths in sqrt(<A0>), energies in Kp <A0> when Kp = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError


def _number(name: str, value, *, positive: bool = False, nonnegative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{name}: expected a finite number, got {value!r}")
    if positive and x <= 0:
        raise ConfigError(f"{name}: must be > 0, got {value!r}")
    if nonnegative and x < 0:
        raise ConfigError(f"{name}: must be >= 0, got {value!r}")
    return x


def _pair(name: str, value, **kw) -> tuple[float, float]:
    if np.isscalar(value) and not isinstance(value, str):
        value = (value, value)
    try:
        items = list(value)
    except TypeError:
        raise ConfigError(
            f"{name}: expected a number or a pair of numbers, got {value!r}"
        ) from None
    if len(items) != 2:
        raise ConfigError(f"{name}: expected one value per cell type (2), got {len(items)}")
    return (_number(f"{name}[0]", items[0], **kw), _number(f"{name}[1]", items[1], **kw))


def _short(pair: tuple[float, float]) -> str:
    """A pair in a repr, four significant figures."""
    return f"({pair[0]:.4g}, {pair[1]:.4g})"


@dataclass(frozen=True)
class VertexModel:
    """Energy parameters, validated on construction.

    Attributes
    ----------
    ka: area stiffness Ka (>= 0).
    kp: perimeter stiffness Kp (>= 0).
    a0: preferred areas (A0 of type 0, A0 of type 1), > 0.
    s0: preferred shape indices (s0 of type 0, s0 of type 1), > 0.
    gamma: heterotypic line tension (energy per length), any sign.
    """

    ka: float = 1.0
    kp: float = 1.0
    a0: tuple[float, float] = (1.0, 1.0)
    s0: tuple[float, float] = (3.85, 3.85)
    gamma: float = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "ka", _number("ka", self.ka, nonnegative=True))
        set_(self, "kp", _number("kp", self.kp, nonnegative=True))
        set_(self, "a0", _pair("a0", self.a0, positive=True))
        set_(self, "s0", _pair("s0", self.s0, positive=True))
        set_(self, "gamma", _number("gamma", self.gamma))

    @classmethod
    def bidisperse(
        cls,
        s_av: float = 3.85,
        delta: float = 0.0,
        a0_ratio: float = 1.0,
        *,
        fraction: float = 0.5,
        ka: float = 1.0,
        kp: float = 1.0,
        gamma: float = 0.0,
    ) -> VertexModel:
        """The paper's parametrisation of a binary mixture.

        ``s0 = (s_av - delta/2, s_av + delta/2)`` (shape disparity Delta = s0_2 - s0_1) and
        ``a0 = (A0_1, alpha A0_1)`` with ``alpha = a0_ratio`` and ``A0_1`` chosen so that the
        number-weighted mean preferred area is 1: ``A0_1 = 1 / (1 - x + x alpha)`` for a
        number fraction ``x = fraction`` of type 1. For alpha = 2.5 at 50:50 this gives
        A0 = (0.571, 1.429), as in the paper.
        """
        s_av = _number("s0", s_av, positive=True)
        delta = _number("delta", delta)
        alpha = _number("a0_ratio", a0_ratio, positive=True)
        x = _number("fraction", fraction)
        if not 0.0 <= x <= 1.0:
            raise ConfigError(f"fraction: must lie in [0, 1], got {fraction!r}")
        if delta / 2 >= s_av:
            raise ConfigError(f"delta: {delta} makes s0 of type 0 non-positive")
        a01 = 1.0 / (1.0 - x + x * alpha)
        return cls(
            ka=ka,
            kp=kp,
            a0=(a01, alpha * a01),
            s0=(s_av - delta / 2, s_av + delta / 2),
            gamma=gamma,
        )

    def __repr__(self) -> str:
        return (f"VertexModel(ka={self.ka:g}, kp={self.kp:g}, a0={_short(self.a0)}, "
                f"s0={_short(self.s0)}, gamma={self.gamma:g})")

    def cell_a0(self, cell_types: np.ndarray) -> np.ndarray:
        """Preferred area of every cell, shape (Nc,)."""
        return np.asarray(self.a0, dtype=np.float64)[cell_types]

    def cell_p0(self, cell_types: np.ndarray) -> np.ndarray:
        """Preferred perimeter ``P0_c = s0_c sqrt(A0_c)`` of every cell, shape (Nc,)."""
        p0 = np.asarray(self.s0) * np.sqrt(np.asarray(self.a0))
        return p0.astype(np.float64)[cell_types]

    def as_dict(self) -> dict:
        return {"ka": self.ka, "kp": self.kp, "a0": list(self.a0), "s0": list(self.s0),
                "gamma": self.gamma}
