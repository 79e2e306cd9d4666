"""The Simulation API: state ownership, read-only model and integrator, short reprs."""

import numpy as np
import pytest

import vertexmix as vm
from vertexmix.errors import ConfigError, TopologyError
from vertexmix.io import Trajectory, TrajectoryWriter

MODEL = vm.VertexModel.bidisperse(3.85, 0.4, 2.5, gamma=0.1)
HOT = vm.Brownian(dt=0.005, temperature=0.05)


def mixture(n=36, seed=2):
    return vm.assign_types(vm.random_tissue(n, seed=seed), "random", seed=seed)


def test_run_leaves_the_callers_tissue_unchanged():
    tissue = mixture()
    before = tissue.copy()
    sim = vm.Simulation(tissue, MODEL, HOT, seed=1)
    sim.run(200)
    assert not np.array_equal(sim.tissue.positions, before.positions)
    for name in ("positions", "cell_vertices", "cell_nverts", "vertex_cells", "cell_types"):
        assert np.array_equal(getattr(tissue, name), getattr(before, name)), name


def test_adopt_takes_the_tissue_without_a_copy():
    tissue = mixture()
    before = tissue.positions.copy()
    sim = vm.Simulation(tissue, MODEL, HOT, seed=1, adopt=True)
    sim.run(50)
    assert sim.tissue is tissue
    assert not np.array_equal(tissue.positions, before)


def test_the_tissue_is_validated_at_construction():
    tissue = mixture()
    tissue.vertex_cells[0] = tissue.vertex_cells[1]
    with pytest.raises(TopologyError, match="vertex_cells"):
        vm.Simulation(tissue, MODEL)
    with pytest.raises(ConfigError, match="model"):
        vm.Simulation(mixture(), {"ka": 1.0})


@pytest.mark.parametrize("name", ["model", "integrator", "tissue"])
def test_model_integrator_and_tissue_cannot_be_reassigned(name):
    sim = vm.Simulation(mixture(), MODEL, HOT, seed=1)
    kept = getattr(sim, name)
    with pytest.raises(AttributeError, match=f"Simulation.{name} is fixed.*new Simulation"):
        setattr(sim, name, vm.VertexModel(ka=50.0))
    assert getattr(sim, name) is kept


def test_a_new_model_means_a_new_simulation_whose_kernel_uses_it():
    """The energy the simulation reports is the one its kernel relaxes: with gamma = 0 the
    heterotypic edges carry no tension, with a large gamma they shrink."""
    tissue = mixture(64, seed=5)
    cold = vm.Brownian(dt=0.005, temperature=0.0)
    lengths = []
    for gamma in (0.0, 0.5):
        sim = vm.Simulation(tissue, vm.VertexModel.bidisperse(3.85, 0.0, gamma=gamma), cold)
        sim.run(400)
        assert sim.model.gamma == gamma
        assert sim.energy == vm.energy(sim.tissue, sim.model)
        lengths.append(_heterotypic_length(sim.tissue))
    assert lengths[1] < 0.9 * lengths[0]


def _heterotypic_length(tissue):
    """Total length of the edges between cells of different type: the energy with only
    gamma = 1."""
    return vm.energy(tissue, vm.VertexModel(ka=0.0, kp=0.0, gamma=1.0))


def test_reprs_are_one_short_line(tmp_path):
    tissue = mixture(100)
    sim = vm.Simulation(tissue, MODEL, HOT, seed=1)
    sim.run(20)
    expect = {
        repr(tissue): ["100 cells", "200 vertices", "box=(10, 10)", "types=50/50"],
        repr(MODEL): ["ka=1", "s0=(3.65, 4.05)", "a0=(0.5714, 1.429)", "gamma=0.1"],
        repr(HOT): ["dt=0.005", "temperature=0.05", "l_c=0.04"],
        repr(sim): ["N=100", "step=20", "t=0.1", "s0=3.65/4.05", "Brownian(dt=0.005"],
    }
    path = tmp_path / "run.h5"
    writer = TrajectoryWriter(path, 10, sim)
    writer(sim)
    sim.run(10)
    writer(sim)
    writer.close()
    with Trajectory(path) as traj:
        expect[repr(traj)] = ["'run.h5'", "2 frames", "N=100", "t=0.1..0.15"]
    assert repr(traj).endswith("closed)")
    for text, parts in expect.items():
        assert "\n" not in text and len(text) < 120, text
        for part in parts:
            assert part in text, (part, text)
