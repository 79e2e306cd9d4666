"""Export to VTK, XDMF, GSD, CSV and tyssue's tables: every format read back by its reader."""

import json
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import vertexmix as vm
from vertexmix.base.errors import MissingDependencyError
from vertexmix.cli import main
from vertexmix.engine.geometry import unwrapped_polygons
from vertexmix.export import export, to_tyssue
from vertexmix.files import Trajectory, TrajectoryWriter
from vertexmix.landscape.tension import edge_tensions


def shoelace(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.fixture(scope="module")
def traj(tmp_path_factory):
    path = tmp_path_factory.mktemp("export") / "trajectory.h5"
    tissue = vm.assign_types(vm.random_tissue(36, seed=5), "random", seed=5)
    sim = vm.Simulation(tissue, vm.VertexModel.bidisperse(3.85, 0.4, gamma=0.1),
                        vm.Brownian(dt=0.01), seed=5)
    writer = TrajectoryWriter(path, 50, sim)
    sim.operations.append(writer)
    sim.run(200)
    writer.close()
    return path


def local_dp_by_hand(tissue) -> np.ndarray:
    """DP_c = 2 (N_s/N_t - 1/2), counting each cell's neighbours one pair at a time."""
    types = tissue.cell_types
    same, total = np.zeros(tissue.n_cells), np.zeros(tissue.n_cells)
    for a, b in tissue.cell_neighbor_pairs():
        for c in (a, b):
            total[c] += 1
            same[c] += types[a] == types[b]
    return 2 * (same / total - 0.5)


def convex_polygon(poly: np.ndarray) -> bool:
    """Every turn of the counter-clockwise polygon is to the left."""
    d = np.roll(poly, -1, axis=0) - poly
    return bool(np.all(d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1) > 0))


def crosses_boundary(polys, box) -> bool:
    return any(np.any(p < 0) or np.any(p >= box) for p in polys)


def test_vtk_cells_read_back_by_meshio_are_whole_and_have_the_cells_areas(traj, tmp_path):
    meshio = pytest.importorskip("meshio")
    files = export(traj, tmp_path, "vtk", frames="1:")
    assert len(files) == 2 * 4 + 2
    with Trajectory(traj) as tr:
        tissue, times, model = tr.tissue(4), tr.times, tr.model
    areas, perims = vm.cell_areas_perimeters(tissue)
    mesh = meshio.read(tmp_path / "cells_000004.vtu")
    polys = [mesh.points[c, :2] for block in mesh.cells for c in block.data]
    assert len(polys) == tissue.n_cells
    assert np.allclose([shoelace(p) for p in polys], areas, rtol=1e-12)
    extent = np.array([p.max(axis=0) - p.min(axis=0) for p in polys])
    assert np.all(extent < tissue.box / 2)
    assert crosses_boundary(polys, tissue.box)  # the unwrapping was needed
    data = {k: np.concatenate(v) for k, v in mesh.cell_data.items()}
    assert np.array_equal(data["cell_id"], np.arange(tissue.n_cells))
    assert np.array_equal(data["type"], tissue.cell_types)
    assert np.allclose(data["perimeter"], perims)
    assert np.allclose(data["shape_index"], perims / np.sqrt(areas))
    assert np.allclose(data["pressure"], -2 * model.ka * (areas - model.cell_a0(tissue.cell_types)))
    assert np.allclose(data["local_dp"], local_dp_by_hand(tissue))
    edges = meshio.read(tmp_path / "edges_000004.vtu")
    et = edge_tensions(tissue, model)
    assert np.allclose(edges.cell_data["tension"][0], et.tension)
    assert np.array_equal(edges.cell_data["heterotypic"][0], et.heterotypic)
    pvd = ET.parse(tmp_path / "cells.pvd").getroot()
    sets = pvd.findall("./Collection/DataSet")
    assert [s.get("file") for s in sets] == [f"cells_{i:06d}.vtu" for i in (1, 2, 3, 4)]
    assert np.allclose([float(s.get("timestep")) for s in sets], times[1:])


def test_xdmf_time_series_decodes_to_the_cells_areas(traj, tmp_path):
    export(traj, tmp_path, "xdmf", frames="::2")
    root = ET.parse(tmp_path / "cells.xdmf").getroot()
    grids = root.findall("./Domain/Grid/Grid")
    with Trajectory(traj) as tr, h5py.File(tmp_path / "tissue.h5") as f:
        assert np.allclose([float(g.find("Time").get("Value")) for g in grids], tr.times[::2])
        for g, i in zip(grids, (0, 2, 4), strict=True):
            tissue = tr.tissue(i)

            def read(xpath, g=g):
                return f[g.find(xpath).text.split(":", 1)[1]][()]

            topo, pts = read("./Topology/DataItem"), read("./Geometry/DataItem")
            polys, k = [], 0
            while k < topo.size:
                assert topo[k] == 3
                n = topo[k + 1]
                polys.append(pts[topo[k + 2:k + 2 + n], :2])
                k += 2 + n
            assert len(polys) == tissue.n_cells
            assert np.allclose([shoelace(p) for p in polys], vm.cell_areas_perimeters(tissue)[0])
            area = next(a for a in g.findall("Attribute") if a.get("Name") == "area")
            assert area.get("Center") == "Cell"
    edges = ET.parse(tmp_path / "edges.xdmf").getroot().findall("./Domain/Grid/Grid")
    assert len(edges) == 3


def test_gsd_read_back_gives_cell_centres_types_and_edges(traj, tmp_path):
    hoomd = pytest.importorskip("gsd.hoomd")
    export(traj, tmp_path, "gsd")
    with Trajectory(traj) as tr, hoomd.open(tmp_path / "trajectory.gsd", "r") as g:
        assert len(g) == len(tr)
        frame, tissue = g[3], tr.tissue(3)
        nc, nv = tissue.n_cells, tissue.n_vertices
        assert frame.configuration.step == tr.steps[3]
        assert frame.particles.N == nc + nv
        assert [frame.particles.types[t] for t in frame.particles.typeid[:nc]] == [
            f"type{t}" for t in tissue.cell_types]
        pos = frame.particles.position[:, :2] + tissue.box / 2
        assert np.allclose(pos[:nc], vm.cell_centroids(tissue), atol=1e-5)
        assert np.allclose(pos[nc:], tissue.positions, atol=1e-5)
        assert frame.bonds.N == len(tissue.edges())
        assert np.array_equal(np.sort(frame.bonds.group - nc, axis=1), tissue.edges())
        het = np.array(frame.bonds.types)[frame.bonds.typeid] == "heterotypic"
        assert np.array_equal(het, edge_tensions(tissue, tr.model).heterotypic)
        assert np.allclose(frame.log["particles/area"][:nc], vm.cell_areas_perimeters(tissue)[0])


def test_tyssue_tables_are_consistent_and_give_the_face_areas(traj):
    pytest.importorskip("pandas")
    with Trajectory(traj) as tr:
        tissue, model = tr.tissue(-1), tr.model
    d = to_tyssue(tissue, model)
    vert, edge, face = d["vert"], d["edge"], d["face"]
    assert list(vert.columns[:2]) == ["x", "y"] and len(vert) == tissue.n_vertices
    assert {"srce", "trgt", "face", "dx", "dy", "length", "nz", "sub_area"} <= set(edge.columns)
    # each face's half-edges form a closed chain: trgt of one is srce of the next
    for _, g in edge.groupby("face"):
        assert np.array_equal(g["trgt"].to_numpy(), np.roll(g["srce"].to_numpy(), -1))
    # every half-edge has its opposite, in another face
    fwd = dict(zip(zip(edge.srce, edge.trgt, strict=True), edge.face, strict=True))
    assert all(fwd[(t, s)] != f for (s, t), f in fwd.items())
    areas, perims = vm.cell_areas_perimeters(tissue)
    assert np.allclose(face["area"], areas)
    assert np.allclose(edge.groupby("face")["nz"].sum() / 2, areas, rtol=1e-12)
    assert np.allclose(edge.groupby("face")["length"].sum(), perims)
    assert np.array_equal(edge.groupby("face").size(), face["num_sides"])
    sx = vert.x.to_numpy()[edge.trgt] - vert.x.to_numpy()[edge.srce]
    lx = tissue.box[0]
    assert np.allclose(edge.dx, sx - lx * np.round(sx / lx))
    assert np.allclose(face["area_elasticity"], 2 * model.ka)
    het = edge.line_tension > 0
    assert het.any() and np.allclose(edge.line_tension[het], model.gamma)


def test_tyssue_needs_the_runs_model(traj):
    """No silent default model: the model columns are those of the run (bidisperse here)."""
    pytest.importorskip("pandas")
    from vertexmix.base.errors import ConfigError

    with Trajectory(traj) as tr:
        tissue, model = tr.tissue(-1), tr.model
    with pytest.raises(TypeError):
        to_tyssue(tissue)
    with pytest.raises(ConfigError, match="model is required"):
        to_tyssue(tissue, None)
    face = to_tyssue(tissue, model)["face"]
    types = tissue.cell_types
    assert np.allclose(face["prefered_perimeter"], model.cell_p0(types))
    p0 = face["prefered_perimeter"] / np.sqrt(face["prefered_area"])
    assert np.allclose(p0[types == 0], 3.65) and np.allclose(p0[types == 1], 4.05)
    areas = vm.cell_areas_perimeters(tissue)[0]
    assert np.allclose(face["pressure"], -2 * model.ka * (areas - model.cell_a0(types)))


def test_csv_tables_and_the_command_line(traj, tmp_path, capsys):
    out = tmp_path / "csv"
    assert main(["export", str(traj), "--format", "csv", "--out", str(out), "--frames=-2:",
                 "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_files"] == 3 and summary["n_frames_in_trajectory"] == 5
    rows = np.genfromtxt(out / "cells.csv", delimiter=",", names=True)
    assert rows.size == 2 * 36 and set(rows["frame"]) == {3, 4}
    with Trajectory(traj) as tr:
        tissue, model = tr.tissue(4), tr.model
    last = rows[rows["frame"] == 4]
    areas = vm.cell_areas_perimeters(tissue)[0]
    assert np.allclose(last["area"], areas, rtol=1e-9)
    a0 = model.cell_a0(tissue.cell_types)
    assert np.allclose(last["pressure"], -2 * model.ka * (areas - a0), rtol=1e-8, atol=1e-12)
    assert np.ptp(last["pressure"]) > 0.01  # not a constant column
    dp = local_dp_by_hand(tissue)
    assert np.allclose(last["local_dp"], dp) and len(set(np.round(dp, 6))) > 3
    frames = np.genfromtxt(out / "frames.csv", delimiter=",", names=True)
    assert frames["step"].tolist() == [150, 200]


def test_bad_requests_get_one_line(traj, tmp_path, capsys, monkeypatch):
    assert main(["export", str(traj), "--format", "csv", "--out", str(tmp_path),
                 "--frames", "7"]) == 2
    assert "--frames" in capsys.readouterr().err
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["export", str(traj), "--format", "vtk", "--out", str(afile)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"vertexmix: error: --out {afile}: exists and is not a folder")
    monkeypatch.setitem(__import__("sys").modules, "gsd.hoomd", None)
    with pytest.raises(MissingDependencyError, match=r"vertexmix\[export\]"):
        export(traj, tmp_path, "gsd")
    assert main(["export", str(traj), "--format", "gsd", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'pip install "vertexmix[export]"' in err[0]


def test_vtk_and_xdmf_open_in_vtk_itself(traj, tmp_path):
    """ParaView's readers are VTK's: the .vtu and .xdmf files open there with their times."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    export(traj, tmp_path / "vtk", "vtk", frames="-1")
    export(traj, tmp_path / "xdmf", "xdmf")
    with Trajectory(traj) as tr:
        tissue, times = tr.tissue(-1), tr.times
    areas = vm.cell_areas_perimeters(tissue)[0]
    convex = np.array([convex_polygon(p) for p in unwrapped_polygons(tissue)])
    assert convex.sum() > tissue.n_cells / 2
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(tmp_path / "vtk" / "cells_000004.vtu"))
    x = vtk.vtkXdmfReader()
    x.SetFileName(str(tmp_path / "xdmf" / "cells.xdmf"))
    x.UpdateInformation()
    steps = x.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    assert np.allclose(steps, times)
    x.UpdateTimeStep(times[-1])
    r.Update()
    for grid in (r.GetOutput(), x.GetOutputDataObject(0)):
        assert np.allclose(vtk_to_numpy(grid.GetCellData().GetArray("area")), areas)
        size = vtk.vtkCellSizeFilter()  # ParaView's Cell Size: right for convex cells only
        size.SetInputData(grid)
        size.Update()
        fan = vtk_to_numpy(size.GetOutput().GetCellData().GetArray("Area"))
        assert np.allclose(fan[convex], areas[convex])


@pytest.mark.parametrize("spec, frames", [(None, [0, 1, 2, 3, 4]), ("1:", [1, 2, 3, 4]),
                                          ("::2", [0, 2, 4]), ("-1", [4]), ("-2:", [3, 4]),
                                          ("1:4:2", [1, 3])])
def test_frame_selection(spec, frames):
    from vertexmix.export.frames import frame_indices

    assert list(frame_indices(5, spec)) == frames


@pytest.mark.parametrize("spec", ["a:b", "5:", "::0", "1:2:3:4", "5", "-6"])
def test_bad_frame_selections_are_refused(spec):
    from vertexmix.base.errors import ConfigError
    from vertexmix.export.frames import frame_indices

    with pytest.raises(ConfigError, match="^frames: "):
        frame_indices(5, spec)


def test_self_propelled_cells_export_their_polarity(tmp_path):
    path = tmp_path / "active.h5"
    tissue = vm.assign_types(vm.random_tissue(25, seed=2), "random", seed=2)
    sim = vm.Simulation(tissue, vm.VertexModel.bidisperse(3.85, 0.2),
                        vm.ActiveBrownian(dt=0.01, v0=(0.1, 0.3), dr=(1.0, 2.0)), seed=2)
    writer = TrajectoryWriter(path, 100, sim)
    sim.operations.append(writer)
    sim.run(400)
    writer.close()
    with Trajectory(path) as tr:
        theta = tr.polarity(len(tr) - 1)
    export(path, tmp_path / "csv", "csv")
    import csv

    with open(next((tmp_path / "csv").glob("cells*.csv"))) as fh:
        last = [r for r in csv.DictReader(fh) if int(r["frame"]) == 4]
    got = np.array([float(r["polarity"]) for r in last])
    assert np.all((-np.pi <= got) & (got < np.pi))
    np.testing.assert_allclose(np.cos(got), np.cos(theta), atol=1e-9)
    np.testing.assert_allclose([float(r["polarity_y"]) for r in last], np.sin(theta),
                               atol=1e-9)
    gsd = pytest.importorskip("gsd.hoomd")
    export(path, tmp_path / "gsd", "gsd")
    with gsd.open(str(tmp_path / "gsd" / "trajectory.gsd"), "r") as f:
        q = f[-1].particles.orientation[:25]
    np.testing.assert_allclose(2 * np.arctan2(q[:, 3], q[:, 0]) % (2 * np.pi),
                               theta % (2 * np.pi), atol=1e-5)
