"""Demixing parameter, composition-corrected DP and same-type clusters."""

import numpy as np
import pytest

import vertexmix as vm
from vertexmix.analysis import (
    demixing_by_type,
    demixing_parameter,
    find_clusters,
    local_demixing,
    neighbor_counts,
)
from vertexmix.analysis.mixing import demixing_baseline, dispersed_type, random_demixing

A_HEX = np.sqrt(2.0 / np.sqrt(3.0))  # centre spacing of unit-area hexagons


@pytest.fixture(scope="module")
def random400():
    t = vm.random_tissue(400, seed=3)
    return t, t.cell_neighbor_pairs()


def test_neighbor_pairs_are_the_cells_sharing_each_edge(random400):
    t, pairs = random400
    expected = set()
    for i, j in t.edges():
        shared = sorted(set(t.vertex_cells[i]) & set(t.vertex_cells[j]))
        assert len(shared) == 2
        expected.add(tuple(shared))
    assert {tuple(p) for p in pairs} == expected
    assert np.all(pairs[:, 0] < pairs[:, 1])


@pytest.mark.parametrize("nx", [8, 10, 16])
def test_sorted_stripes_dp_is_one_minus_boundary(nx):
    # two stripes on a hexagonal lattice: each straight boundary is crossed by 2 ny edges
    # (one within each row, one between each pair of rows); each heterotypic edge lowers
    # N_s/N_t by 1/6 for both its cells, so DP = 1 - 2 E_h / (3 N) = 1 - 8 / (3 nx)
    ny = 8
    t = vm.assign_types(vm.hexagonal_tissue(nx, ny), "sorted")
    pairs = t.cell_neighbor_pairs()
    n_same, n_total = neighbor_counts(t.cell_types, pairs)
    assert np.all(n_total == 6)
    hetero = int(np.sum(t.cell_types[pairs[:, 0]] != t.cell_types[pairs[:, 1]]))
    assert hetero == 4 * ny
    dp = demixing_parameter(t.cell_types, pairs)
    assert dp == pytest.approx(1.0 - 8.0 / (3.0 * nx), abs=1e-12)
    by_type = demixing_by_type(t.cell_types, pairs)
    assert by_type[0] == pytest.approx(dp, abs=1e-12)
    assert by_type[1] == pytest.approx(dp, abs=1e-12)


def test_dp_zero_for_random_assignments(random400):
    t, pairs = random400
    rng = np.random.default_rng(0)
    n = t.n_cells
    coin = [demixing_parameter(rng.integers(0, 2, n), pairs) for _ in range(300)]
    exact = [demixing_parameter(rng.permutation(np.arange(n) % 2), pairs) for _ in range(300)]
    for values, expected in ((coin, 0.0), (exact, -1.0 / (n - 1))):
        mean = np.mean(values)
        sem = np.std(values, ddof=1) / np.sqrt(len(values))
        assert abs(mean - expected) < 3 * sem, (mean, sem)
        assert sem < 0.005
    # eq. 3 is biased for unequal fractions, the corrected per-type form is not
    biased, corrected = [], []
    for _ in range(300):
        types = (rng.random(n) < 0.3).astype(int)
        inc = types == 1
        biased.append(demixing_parameter(types, pairs, include=inc))
        corrected.append(demixing_by_type(types, pairs)[1])
    assert np.mean(biased) == pytest.approx(-0.4, abs=0.02)
    assert abs(np.mean(corrected)) < 3 * np.std(corrected, ddof=1) / np.sqrt(300) + 1 / n


def test_corrected_equals_eq3_at_half(random400):
    t, pairs = random400
    types = vm.assign_types(t, "random", seed=5).cell_types
    by_type = demixing_by_type(types, pairs)
    for b in (0, 1):
        assert by_type[b] == pytest.approx(demixing_parameter(types, pairs, include=types == b),
                                           abs=1e-12)
    # equal numbers: the mean of the two is eq. 3 over all cells
    assert 0.5 * (by_type[0] + by_type[1]) == pytest.approx(demixing_parameter(types, pairs))
    # given fractions are used as they are
    given = demixing_by_type(types, pairs, fractions={0: 0.5, 1: 0.5})
    assert given == pytest.approx(by_type)


def test_include_mask_keeps_excluded_cells_as_neighbours():
    # path 0-1-2 with types 0,0,1: DP_j = 1, 0, -1
    types = np.array([0, 0, 1])
    pairs = np.array([[0, 1], [1, 2]])
    assert np.allclose(local_demixing(types, pairs), [1.0, 0.0, -1.0])
    assert demixing_parameter(types, pairs, include=[False, True, True]) == pytest.approx(-0.5)
    # an isolated cell is skipped
    assert demixing_parameter(np.array([0, 0, 1, 1]), pairs) == pytest.approx(0.0)


def test_bad_input_messages(random400):
    t, pairs = random400
    with pytest.raises(ValueError, match="types"):
        demixing_parameter(t.cell_types[:-10], pairs)
    with pytest.raises(ValueError, match="pairs"):
        demixing_parameter(t.cell_types, pairs[:, :1])
    with pytest.raises(ValueError, match="include"):
        demixing_parameter(t.cell_types, pairs, include=np.ones(3, bool))
    with pytest.raises(ValueError, match="centres"):
        find_clusters(t.cell_types, pairs, np.zeros((3, 2)), t.box)


def _centres_and_types(nx=8, ny=8):
    t = vm.hexagonal_tissue(nx, ny)
    return t, vm.cell_centroids(t), t.cell_neighbor_pairs()


def test_hand_built_clusters_with_wrapping():
    t, c, pairs = _centres_and_types()
    lx = t.box[0]
    types = np.zeros(t.n_cells, dtype=int)
    # cluster A: three consecutive cells of one row in the middle of the box
    row = np.flatnonzero(np.isclose(c[:, 1], c[:, 1][np.argsort(c[:, 1])][4 * 8]))
    row = row[np.argsort(c[row, 0])]
    a_cells = row[2:5]
    types[a_cells] = 1
    # cluster B: first and last cell of another row, neighbours across x = 0
    row_b = np.flatnonzero(np.isclose(c[:, 1], c[:, 1][np.argsort(c[:, 1])][0]))
    row_b = row_b[np.argsort(c[row_b, 0])]
    b_cells = np.array([row_b[0], row_b[-1]])
    types[b_cells] = 1
    cl = find_clusters(types, pairs, c, t.box)
    ones = np.flatnonzero(cl.types == 1)
    assert sorted(cl.sizes[ones].tolist()) == [2, 3]
    la, lb = cl.labels[a_cells[0]], cl.labels[b_cells[0]]
    assert np.all(cl.labels[a_cells] == la) and np.all(cl.labels[b_cells] == lb)
    # hand values: three collinear centres a apart: R_g = a sqrt(2/3); two: a/2
    assert cl.radius_gyration[la] == pytest.approx(A_HEX * np.sqrt(2.0 / 3.0), rel=1e-9)
    assert cl.radius_gyration[lb] == pytest.approx(A_HEX / 2.0, rel=1e-9)
    assert cl.radius[la] == pytest.approx(np.sqrt(2.0) * cl.radius_gyration[la], rel=1e-12)
    assert abs(c[b_cells[0], 0] - c[b_cells[1], 0]) > lx / 2  # it really wraps
    assert not cl.percolating[la] and not cl.percolating[lb]
    assert cl.mean_radius(1, gyration=True) == pytest.approx(
        0.5 * (A_HEX * np.sqrt(2 / 3) + A_HEX / 2))
    assert cl.wraps(0) and not cl.wraps(1)
    # the majority type wraps around the box: one percolating cluster, no finite radius
    zero = np.flatnonzero(cl.types == 0)
    assert zero.size == 1 and cl.percolating[zero[0]] and np.isnan(cl.radius[zero[0]])
    assert cl.largest_fraction(0) == 1.0
    assert cl.largest_fraction(1) == pytest.approx(3 / 5)
    assert dispersed_type({0: 1.0, 1: 0.6}) == 1


def test_stripe_percolates_and_singletons_have_zero_radius():
    t, c, pairs = _centres_and_types()
    types = (c[:, 0] < t.box[0] / 2).astype(int)
    cl = find_clusters(types, pairs, c, t.box)
    assert cl.sizes.tolist() == [32, 32] and cl.percolating.all()
    alternating = np.arange(t.n_cells) % 2
    cl2 = find_clusters(np.zeros(t.n_cells, int), pairs[:0], c, t.box)
    assert np.all(cl2.sizes == 1) and np.all(cl2.radius == 0.0)
    assert np.isnan(cl2.mean_radius(0))
    assert cl2.mean_radius(0, min_size=1) == 0.0  # counted only when asked: R = 0
    no_centres = find_clusters(alternating, pairs)
    assert np.all(np.isnan(no_centres.radius)) and no_centres.unwrapped is None


def test_cluster_radius_of_a_disc_is_its_equivalent_disc_radius():
    # 200 unit-area hexagons nearest a corner of the box (the disc crosses both boundaries)
    t = vm.hexagonal_tissue(30, 30)
    c, pairs = vm.cell_centroids(t), t.cell_neighbor_pairs()
    d = c - t.box * np.rint(c / t.box)
    disc = np.argsort(np.hypot(d[:, 0], d[:, 1]), kind="stable")[:200]
    types = np.zeros(t.n_cells, dtype=int)
    types[disc] = 1
    cl = find_clusters(types, pairs, c, t.box)
    (one,) = np.flatnonzero(cl.types == 1)
    assert cl.sizes[one] == 200 and not cl.percolating[one]
    assert cl.radius[one] == pytest.approx(np.sqrt(200 / np.pi), rel=0.05)
    assert cl.radius_gyration[one] == pytest.approx(np.sqrt(100 / np.pi), rel=0.05)
    assert cl.mean_radius(1) == cl.radius[one] and cl.wraps(0) and not cl.wraps(1)


@pytest.mark.parametrize("n1", [10, 6])
def test_random_baseline_is_the_mean_over_random_placements(n1):
    # a small irregular tissue (degrees 4 to 8), where the finite-N baseline is far from
    # the infinite-N one: at 50:50 dp_random = -1/(N - 1) = -0.053 against 0; 10^4
    # labellings give SE ~ 0.001, so 3 SE lies well below the gap and both are asserted
    t = vm.random_tissue(20, seed=5, lloyd_steps=0)
    pairs = t.cell_neighbor_pairs()
    n = t.n_cells
    f = np.array([n - n1, n1]) / n
    expected = random_demixing([n - n1, n1])
    types = (np.arange(n) < n1).astype(int)
    assert demixing_baseline(types) == expected
    rng = np.random.default_rng(n1)
    dp, by1 = [], []
    for _ in range(10_000):
        perm = rng.permutation(types)
        dp.append(demixing_parameter(perm, pairs))
        by1.append(demixing_by_type(perm, pairs)[1])
    for values, exact, naive in ((dp, expected, 2 * np.sum(f**2) - 1),
                                 (by1, -1.0 / (n - 1), 0.0)):
        mean, sem = np.mean(values), np.std(values, ddof=1) / np.sqrt(len(values))
        assert 3 * sem < abs(exact - naive) / 5, (sem, exact, naive)
        assert abs(mean - exact) < 3 * sem, (mean, exact, sem)
        assert abs(mean - naive) > 10 * sem, (mean, naive, sem)
    # the 50:50 value, and how far it is from the infinite-N 0 at N = 400
    assert random_demixing([200, 200]) == pytest.approx(-1 / 399, rel=1e-12)
    assert random_demixing([1]) != random_demixing([1])  # NaN below two cells
