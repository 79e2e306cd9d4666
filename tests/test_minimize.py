"""FIRE minimization: return to the regular lattice, held-edge constraint, validation."""

import numpy as np
import pytest

from vertexmix.build import assign_types, hexagonal_tissue, random_tissue
from vertexmix.errors import ConfigError
from vertexmix.geometry import cell_areas_perimeters, regular_polygon_shape_index
from vertexmix.minimize import FIRE, ZERO_LENGTH, edge_length, max_force, minimize
from vertexmix.model import VertexModel

Q_HEX = regular_polygon_shape_index(6)  # 3.7224


@pytest.mark.parametrize("s0", [3.5, 3.7])
def test_fire_returns_to_regular_lattice(s0):
    t = hexagonal_tissue(8, 8)
    rng = np.random.default_rng(4)
    t.positions = np.mod(t.positions + rng.normal(0.0, 0.03, t.positions.shape), t.box)
    model = VertexModel(ka=1.0, kp=1.0, s0=(s0, s0))
    r = minimize(t, model, tol=1e-13)
    assert r.converged and r.max_force < 1e-13
    assert r.t1_count == 0
    n = t.n_cells
    assert r.energy == pytest.approx(n * 1.0 * (Q_HEX - s0) ** 2, rel=1e-9, abs=1e-12)
    areas, perims = cell_areas_perimeters(r.tissue)
    np.testing.assert_allclose(areas, 1.0, atol=1e-9)
    np.testing.assert_allclose(perims, Q_HEX, atol=1e-9)
    # every edge has the regular-hexagon length
    lengths = [edge_length(r.tissue, i, j) for i, j in r.tissue.edges()]
    np.testing.assert_allclose(lengths, np.sqrt(2 / (3 * np.sqrt(3))), atol=1e-8)
    assert max_force(r.tissue, model) < 1e-13
    r.tissue.check()


def test_fire_bidisperse_random_tissue_converges_honestly():
    t = assign_types(random_tissue(100, seed=2), "random", seed=3)
    model = VertexModel.bidisperse(3.85, 0.2, ka=100.0)
    r = minimize(t, model, tol=1e-12)
    assert r.converged == (r.max_force < 1e-12)
    assert max_force(r.tissue, model) == pytest.approx(r.max_force, abs=1e-12)
    r.tissue.check()
    capped = minimize(t, model, tol=1e-12, max_steps=10)
    assert capped.steps == 10 and not capped.converged and capped.max_force > 1e-12


def _solid_tissue():
    t = assign_types(random_tissue(40, seed=7), "random", seed=7)
    model = VertexModel.bidisperse(3.65, 0.1, ka=10.0)
    return minimize(t, model, tol=1e-12).tissue, model


def test_held_edge_keeps_length_and_profile_is_continuous():
    tissue, model = _solid_tissue()
    i, j = tissue.edges()[3]
    l0 = edge_length(tissue, i, j)

    def profile(n):
        cur, energies = tissue, []
        for length in l0 * (1 - np.arange(n + 1) / n):
            r = minimize(cur, model, held_edge=(i, j), length=length, tol=1e-11)
            assert r.converged
            assert abs(edge_length(r.tissue, i, j) - max(length, ZERO_LENGTH)) < 1e-10
            cur = r.tissue
            energies.append(r.energy)
        return np.asarray(energies)

    coarse, fine = profile(10), profile(20)
    np.testing.assert_allclose(fine[::2], coarse, atol=1e-8)  # same path: a continuous E(l)
    jumps_c = np.abs(np.diff(coarse)).max()
    jumps_f = np.abs(np.diff(fine)).max()
    assert jumps_f < 0.7 * jumps_c  # jumps shrink with the step: no discontinuity
    assert coarse[-1] > coarse[0]  # shrinking an edge in a solid tissue costs energy


def test_fire_validation():
    with pytest.raises(ConfigError, match="dt_max"):
        FIRE(dt_start=0.1, dt_max=0.01)
    with pytest.raises(ConfigError, match="n_min"):
        FIRE(n_min=-1)
    tissue, model = _solid_tissue()
    with pytest.raises(ConfigError, match="do not share an edge"):
        minimize(tissue, model, held_edge=(0, 0), length=0.1)
    with pytest.raises(ConfigError, match="out of range"):
        minimize(tissue, model, held_edge=(0, 10**6), length=0.1)
