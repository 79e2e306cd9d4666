"""T1 barriers: edge classes, the symmetric four-cell cluster, tissue barriers, bad input."""

import numpy as np
import pytest

from vertexmix.base.errors import ConfigError, SimulationError
from vertexmix.engine import build
from vertexmix.engine.build import assign_types, random_tissue
from vertexmix.engine.geometry import edge_length, regular_polygon_shape_index
from vertexmix.engine.model import VertexModel
from vertexmix.landscape import barriers as B
from vertexmix.landscape import edges, four_cell
from vertexmix.landscape.anneal import Anneal
from vertexmix.landscape.held_edge import ZERO_LENGTH


def test_four_cell_cluster_geometry():
    t = build.four_cell_cluster()
    t.check(periodic=False)
    from vertexmix.engine.geometry import cell_areas_perimeters

    a, p = cell_areas_perimeters(t)
    np.testing.assert_allclose(a, 1.0)
    assert edge_length(t, 0, 1) == pytest.approx(build.HEX_EDGE)
    assert edges.edge_table(t).classes[0] == edges.class_index("11|00")


@pytest.mark.parametrize("s0", [3.82, 3.85])
def test_four_cell_barrier_vanishes_above_pentagon(s0):
    p = four_cell.four_cell_barrier(s0)
    assert abs(p.barrier) < 1e-8
    assert p.lengths[0] == pytest.approx(build.HEX_EDGE) and p.lengths[-1] == 0.0


def test_four_cell_barrier_positive_below_pentagon():
    assert regular_polygon_shape_index(5) == pytest.approx(3.812, abs=1e-3)
    p = four_cell.four_cell_barrier(3.75)
    assert p.barrier > 1e-3 and p.converged
    # profile rises monotonically towards the 4-fold vertex, starts at E(l_H) = E_0
    assert np.all(np.diff(p.energies) >= -1e-9)
    # the threshold lies within 0.01 of the pentagon index 3.812
    assert four_cell.four_cell_barrier(3.805).barrier > 1e-5


def test_edge_classes_match_cell_types():
    t = assign_types(random_tissue(60, seed=3), "random", seed=4)
    table = edges.edge_table(t)
    assert sum(table.counts().values()) == np.sum(table.classes >= 0) == len(t.edges())
    for e in range(0, len(table.classes), 17):
        u, d, left, right = table.cells[e]
        i, j = table.vertices[e]
        assert u in t.vertex_cells[i] and u in t.vertex_cells[j]
        assert d in t.vertex_cells[i] and d in t.vertex_cells[j]
        assert left in t.vertex_cells[i] and left not in t.vertex_cells[j]
        assert right in t.vertex_cells[j] and right not in t.vertex_cells[i]
        ty = t.cell_types
        name = f"{edges.PAIR_CODES[ty[u] + ty[d]]}|{edges.PAIR_CODES[ty[left] + ty[right]]}"
        assert edges.CLASS_NAMES[table.classes[e]] == name


def test_tissue_barrier_and_class_sample():
    model = VertexModel.bidisperse(3.75, 0.1, ka=10.0)
    t = assign_types(random_tissue(40, seed=5), "random", seed=5)
    p = B.edge_barrier(t, model, 4, n_steps=10)
    assert p.converged and np.isfinite(p.barrier)
    assert p.barrier == pytest.approx(p.energies[-1] - p.e0)
    assert p.lengths[-1] == 0.0 and ZERO_LENGTH < 1e-10
    s = B.sample_class(model, "00|01", 3, n_cells=40, seed=2, n_steps=8)
    assert s.barriers.size == 3 and np.isfinite(s.mean) and np.isfinite(s.se_edges)
    assert s.n_tissues == 1 and np.isnan(s.se)  # one tissue: no error between tissues
    m = B.sample_class(model, "00|01", 3, n_cells=40, seed=2, n_steps=8, per_tissue=1)
    assert m.n_tissues == 3 and list(m.tissues) == [0, 1, 2]
    # three tissues of one edge each: the cluster error is the plain one over edges
    assert m.se == pytest.approx(m.se_edges)
    with pytest.raises(ConfigError, match="per_tissue"):
        B.sample_class(model, "00|01", 3, n_cells=40, per_tissue=0)
    d = edges.signed_disparity(model, "00|01")
    assert d["delta_s"] == pytest.approx(0.1) and d["role"] == "end"
    assert edges.signed_disparity(model, "11|01")["delta_s"] == pytest.approx(-0.1)
    assert edges.signed_disparity(model, "01|01") is None


def test_bad_input_errors():
    model = VertexModel.bidisperse(3.8, 0.0, ka=10.0)
    t = assign_types(random_tissue(30, seed=1), "all0")
    with pytest.raises(ConfigError, match="does not exist"):
        B.edge_barrier(t, model, 10_000)
    with pytest.raises(ConfigError, match="does not exist"):
        B.edge_barrier(t, model, -1)
    with pytest.raises(ConfigError, match="no edge of class '01\\|01'"):
        B.sample_class(model, "01|01", 5, tissue=t)
    with pytest.raises(ConfigError, match="unknown edge class"):
        B.sample_class(model, "02|00", 5, tissue=t)


def test_class_sample_does_not_depend_on_the_number_of_workers():
    model = VertexModel.bidisperse(3.85, 0.2, ka=100.0)
    one = B.sample_class(model, "00|01", 6, n_cells=40, seed=5, n_steps=4)
    two = B.sample_class(model, "00|01", 6, n_cells=40, seed=5, n_steps=4, workers=2)
    assert one.barriers.size == 6
    assert np.array_equal(one.barriers, two.barriers)
    assert one.n_tissues <= two.n_tissues


def test_unconverged_profiles_are_counted_and_left_out():
    model = VertexModel.bidisperse(3.75, 0.1, ka=10.0)
    s = B.sample_class(model, "00|01", 3, n_cells=40, seed=2, n_steps=4,
                       fire=B.BARRIER_FIRE.replace(max_steps=30), anneal=Anneal(time=0.0))
    d = s.as_dict()
    assert len(s.profiles) == 3 and s.n_unconverged == 3 and s.barriers.size == 0
    assert d["converged_fraction"] == 0.0 and np.isnan(d["mean"])
    ok = B.sample_class(model, "00|01", 3, n_cells=40, seed=2, n_steps=4)
    assert ok.as_dict()["converged_fraction"] == 1.0 and ok.n_unconverged == 0


def test_monodisperse_fluid_barriers_nearly_vanish_after_annealing():
    model = VertexModel.bidisperse(3.85, 0.0, ka=1.0)
    s = B.sample_class(model, "00|01", 4, n_cells=36, seed=1, n_steps=5)
    raw = B.sample_class(model, "00|01", 4, n_cells=36, seed=1, n_steps=5,
                         anneal=Anneal(time=0.0))
    assert s.n_unconverged == 0 and np.sum(np.abs(s.barriers) < 1e-12) >= 2
    assert np.all(np.abs(raw.barriers) > 1e-3)  # the frozen tiling gives spurious barriers
    assert s.mean < 0.5 * raw.mean


def test_an_inverted_cell_is_an_error_not_an_absent_class():
    model = VertexModel.bidisperse(3.85, 0.1, ka=100.0)
    with pytest.raises(SimulationError, match="inverted"):
        B.sample_class(model, "00|01", 2, n_cells=36, seed=1, n_steps=3,
                       fire=B.BARRIER_FIRE.replace(dt_start=5.0, dt_max=5.0),
                       anneal=Anneal(time=0.0))


def test_fig5c_correlation_and_its_error():
    from vertexmix.studies.demixing_correlation import correlation, correlation_check

    x = [0.0, 0.01, 0.02, 0.03]
    # exact points: only r's own sampling error remains, 1 / sqrt(n - 3) in z = atanh r
    r, se = correlation(x, [1.0, 2.0, 3.0, 4.0], [0, 0, 0, 0], [0, 0, 0, 0])
    assert r == pytest.approx(1.0) and se == pytest.approx(1.0)
    x8 = np.linspace(0.0, 0.07, 8)
    r, se = correlation(x8, -x8 + 0.001 * np.sin(40 * x8), [1e-4] * 8, [1e-4] * 8)
    assert r < -0.99 and se > 1.0 / np.sqrt(5)
    assert correlation_check("c", r, se, 8, "").holds is False
    r, se = correlation(x, [1.0, 2.0, 3.0, 4.0], [0.02] * 4, [5.0] * 4)  # errors swamp it
    assert se > 1.2  # redraw spread on top of 1 / sqrt(n - 3) = 1
    assert np.isnan(correlation([0.0, 1.0], [0.0, 1.0], [0, 0], [0, 0])[0])
    # three points with r = 0.5 and tiny error bars: r's own error is undefined (Pearson
    # p = 0.67), so the check is undecided whatever the error bars
    x3, y3 = [0.04, 0.08, 0.12], [0.010, 0.0095, 0.0105]
    r, se = correlation(x3, y3, [1e-6] * 3, [1e-6] * 3)
    assert r == pytest.approx(0.5) and np.isnan(se)
    c = correlation_check("c", r, se, 3, "")
    assert c.holds is None and "at least 4 Deltas" in c.detail
    # four exact points with r = 0.56: z = 0.64 against SE 1: undecided, and it names the
    # number of Deltas that would resolve it (2 / sqrt(n - 3) < 0.64: n >= 13)
    x4, y4 = [0.0, 1.0, 2.0, 3.0], [0.0, 2.0, 0.0, 2.0 + 2.0 / 3.0]
    r, se = correlation(x4, y4, [1e-9] * 4, [1e-9] * 4)
    c = correlation_check("c", r, se, 4, "")
    assert c.holds is None and "about 13 Deltas (now 4)" in c.detail


def test_area_correlation_reads_the_area_mixtures_table(tmp_path):
    from vertexmix import studies
    from vertexmix.base.atomic import write_csv
    from vertexmix.studies import demixing_correlation as dc
    from vertexmix.studies.base import Context

    study = studies.get("t1-barriers")
    ctx = Context(study, "tiny", study.params("tiny"), tmp_path)
    barriers = [{"s0": s0, "alpha": a, "delta_eb": 0.001 * a, "se": 1e-4}
                for s0 in (3.82, 3.85) for a in (1.5, 2.0, 2.5, 3.0)]
    assert dc.demixing_correlation(ctx, dc.AREA, barriers) is None  # no DP table yet
    assert "run the study area-mixtures" in ctx.notes[0]
    write_csv(tmp_path / "area-mixtures" / "summary.csv",
              ["point", "alpha", "dp_excess", "dp_excess_sem"],
              [[f"alpha = {a}", a, 0.01 * a, 0.001] for a in (1.0, 1.5, 2.0, 2.5)])
    (ctx.out).mkdir(parents=True)
    corr = dc.demixing_correlation(ctx, dc.AREA, barriers)
    # s0 = 3.85 only, alpha = 3 outside the DP grid left out; the grid points exactly
    assert [q["alpha"] for q in corr["rows"]] == [1.5, 2.0, 2.5]
    assert [q["dp_excess"] for q in corr["rows"]] == pytest.approx([0.015, 0.02, 0.025])
    assert corr["r"] == pytest.approx(1.0) and np.isnan(corr["z_se"])  # 3 points
    assert (ctx.out / "figS6c.png").exists() and (ctx.out / "figS6c.csv").exists()
    check = dc.demixing_check(dc.AREA, corr)
    assert check.holds is None and "at least 4 alphas (now 3)" in check.detail
    mid = dc.interpolate([{"alpha": 1.0, "dp_excess": 0.0, "dp_excess_sem": 0.002},
                          {"alpha": 2.0, "dp_excess": 0.02, "dp_excess_sem": 0.002}],
                         [{"alpha": 1.5, "delta_eb": 0.0, "se": 0.0}], "alpha")
    assert mid[0]["dp_excess"] == pytest.approx(0.01)
    assert mid[0]["dp_excess_sem"] == pytest.approx(0.002 / np.sqrt(2))
