"""The analysis objects (Demixing, Clusters, PairCorrelation, MSD) give exactly the numbers
of the array functions they wrap, accumulate frames as the average does, and refuse to be
read before compute."""

import matplotlib
import numpy as np
import pytest

import vertexmix as vm
from vertexmix.analysis import (
    MSD,
    Clusters,
    Demixing,
    NotComputedError,
    PairCorrelation,
    analyze_trajectory,
    average,
    demixing_baseline,
    demixing_by_type,
    demixing_parameter,
    find_clusters,
    frame_observables,
    local_demixing,
    pair_correlation,
)
from vertexmix.files import Trajectory, TrajectoryWriter


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 64-cell 50:50 mixture, s_av = 3.85, delta = 0.4, run 3000 steps (t = 30),
    a frame every 100 steps."""
    path = tmp_path_factory.mktemp("objects") / "run.h5"
    tissue = vm.assign_types(vm.random_tissue(64, seed=3), "random", seed=3)
    sim = vm.Simulation(tissue, vm.VertexModel.bidisperse(3.85, 0.4),
                        vm.Brownian(dt=0.01, temperature=0.02), seed=3)
    writer = TrajectoryWriter(path, 100, sim)
    sim.operations.append(writer)
    sim.run(3000)
    writer.close()
    return path


@pytest.fixture(scope="module")
def frames(run):
    with Trajectory(run) as traj:
        return list(traj.iter_tissues())


def test_demixing_equals_array_functions(frames):
    t = frames[-1]
    types, pairs = t.cell_types, t.cell_neighbor_pairs()
    d = Demixing().compute(t)
    assert d.dp == demixing_parameter(types, pairs)
    assert d.dp_random == demixing_baseline(types)
    assert d.dp_excess == pytest.approx(d.dp - demixing_baseline(types), abs=0)
    assert d.dp_by_type == demixing_by_type(types, pairs)
    assert np.array_equal(d.local, local_demixing(types, pairs), equal_nan=True)
    obs = frame_observables(t)
    assert d.dp == obs["dp"] and d.dp_excess == obs["dp_excess"]
    assert "dp_excess=" in repr(d) and len(repr(d)) < 120
    mask = np.arange(t.n_cells) % 2 == 0
    assert Demixing().compute(t, include=mask).dp == demixing_parameter(types, pairs, mask)


def test_clusters_equal_find_clusters(frames):
    t = frames[-1]
    c = Clusters().compute(t)
    ref = find_clusters(t.cell_types, t.cell_neighbor_pairs(), vm.cell_centroids(t), t.box)
    assert np.array_equal(c.labels, ref.labels) and np.array_equal(c.sizes, ref.sizes)
    assert np.array_equal(c.radius, ref.radius, equal_nan=True)
    assert np.array_equal(c.radius_gyration, ref.radius_gyration, equal_nan=True)
    assert c.sizes.sum() == t.n_cells
    obs = frame_observables(t)
    for b in (0, 1):
        assert c.wraps[b] == bool(obs["cluster_wraps"][b])
        assert c.mean_radius[b] == pytest.approx(obs["cluster_radius"][b], nan_ok=True, abs=0)
        assert c.mean_radius_gyration[b] == pytest.approx(obs["cluster_radius_gyration"][b],
                                                          nan_ok=True, abs=0)
        assert c.largest_fraction[b] == obs["largest_cluster_fraction"][b]
    assert "clusters" in repr(c) and len(repr(c)) < 120
    singles = Clusters(min_size=1).compute(t)
    assert singles.mean_radius[1] == pytest.approx(ref.mean_radius(1, 1), nan_ok=True, abs=0)


def test_pair_correlation_equals_and_accumulates(frames):
    r_max, width = 3.0, 0.1
    n_bins = 30
    single = [pair_correlation(vm.cell_centroids(t), t.cell_types, r_max, n_bins, box=t.box)
              for t in frames[-3:]]
    gr = PairCorrelation(r_max, width).compute(frames[-3])
    assert np.array_equal(gr.r, single[0].r)
    for key in single[0].g:
        assert np.array_equal(gr.g[key], single[0].g[key], equal_nan=True)
    for t in frames[-2:]:
        gr.compute(t, reset=False)
    avg = average(single)
    assert gr.n_frames == 3
    for key in avg.g:
        assert np.allclose(gr.g[key], avg.g[key], equal_nan=True, rtol=1e-12, atol=0)
    # the accumulated estimate differs from the last frame alone, and reset starts over
    assert not np.allclose(gr.g["all"], single[-1].g["all"])
    gr.compute(frames[-1])
    assert gr.n_frames == 1 and np.array_equal(gr.g["all"], single[-1].g["all"],
                                               equal_nan=True)
    assert repr(gr) == "PairCorrelation(r_max=3, bin_width=0.1, 1 frame(s))"


def test_msd_equals_trajectory_analysis(run):
    ref = analyze_trajectory(run, t_eq=0)
    summary = ref.summary()
    m = MSD().compute(run)
    assert np.array_equal(m.lag_times, ref.msd.t)
    assert np.allclose(m.msd, ref.msd.msd, rtol=1e-12, atol=0)
    for b in (0, 1):
        assert np.allclose(m.msd_by_type[b], ref.msd.by_type[b], rtol=1e-12, atol=0)
        assert m.d_eff_by_type[b] == pytest.approx(summary["d_eff_by_type"][str(b)], rel=1e-9)
    assert m.d_eff == pytest.approx(summary["d_eff"], rel=1e-9)
    assert m.d_s == pytest.approx(summary["d_s"], rel=1e-9)
    assert m.msd[-1] > 0
    with Trajectory(run) as traj:  # an open trajectory works too, and t_eq drops frames
        late = MSD(t_eq=10.0).compute(traj)
        assert late.lag_times.size == len(traj) - 10
    assert np.allclose(late.msd, analyze_trajectory(run, t_eq=10.0).msd.msd, rtol=1e-12)
    assert "d_eff=" in repr(m)


@pytest.mark.parametrize("obj", [Demixing(), Clusters(), PairCorrelation(2.0), MSD()])
def test_reading_before_compute_raises(obj):
    name = {"Demixing": "dp", "Clusters": "sizes", "PairCorrelation": "g", "MSD": "d_eff"}
    with pytest.raises(NotComputedError, match=r"call \.compute"):
        getattr(obj, name[type(obj).__name__])
    with pytest.raises(NotComputedError):
        obj.plot()
    assert repr(obj).endswith("not computed)")
    assert not hasattr(obj, name[type(obj).__name__])  # an AttributeError, as freud's


def test_bad_parameters_are_config_errors():
    with pytest.raises(vm.ConfigError, match="r_max"):
        PairCorrelation(-1.0)
    with pytest.raises(vm.ConfigError, match="min_size"):
        Clusters(min_size=0)
    with pytest.raises(vm.ConfigError, match="every"):
        MSD(every=0)


def test_plots_return_axes_without_changing_the_backend(run, frames):
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    backend = matplotlib.get_backend()
    t = frames[-1]
    objs = [Demixing().compute(t), Clusters().compute(t), PairCorrelation(3.0).compute(t),
            MSD().compute(run)]
    for obj in objs:
        ax = Figure().add_subplot()
        assert obj.plot(ax) is ax and ax.has_data()
        fresh = obj.plot()
        assert isinstance(fresh, Axes) and fresh is not ax
        import matplotlib.pyplot as plt

        plt.close(fresh.figure)
    assert matplotlib.get_backend() == backend


def test_analysis_exports_transport_and_trajectory_analysis():
    import vertexmix.analysis as analysis
    from vertexmix.analysis import ensemble, trajectory, transport

    for name in ("mean_squared_displacement", "fit_diffusion", "transport_coefficients",
                 "plateau", "half_time", "unwrap"):
        assert getattr(analysis, name) is getattr(transport, name)
    for name in ("analyze_trajectory", "frame_observables"):
        assert getattr(analysis, name) is getattr(trajectory, name)
    for name in ("summarize", "ensemble_curves"):
        assert getattr(analysis, name) is getattr(ensemble, name)
    assert all(hasattr(analysis, name) for name in analysis.__all__)


def test_voronoi_tissues_are_analysed_at_their_centres():
    from vertexmix.voronoi import VoronoiTissue

    rng = np.random.default_rng(4)
    spv = VoronoiTissue.from_points(rng.random((49, 2)) * 7.0, (7.0, 7.0),
                                    cell_types=rng.integers(0, 2, 49))
    pairs = spv.neighbor_pairs()
    d = Demixing().compute(spv)
    assert d.dp == pytest.approx(demixing_parameter(spv.cell_types, pairs))
    c = Clusters().compute(spv)
    ref = find_clusters(spv.cell_types, pairs, spv.points, spv.box)
    np.testing.assert_array_equal(c.labels, ref.labels)
    np.testing.assert_allclose(c.radius, ref.radius, equal_nan=True)
    g = PairCorrelation(r_max=3.0).compute(spv)
    ref = pair_correlation(spv.points, spv.cell_types, 3.0, g.n_bins, box=spv.box)
    np.testing.assert_allclose(g.g["all"], ref.g["all"])
    # the vertex view's centroids are other positions: its g(r) differs
    view = PairCorrelation(r_max=3.0).compute(spv.to_tissue())
    assert not np.allclose(view.g["all"], g.g["all"])
