"""Shape index of outlines (CSV, ROI zip, label image) and Welch's t-test."""

import json

import numpy as np
import pytest
import roifile
from scipy import stats
from skimage.draw import polygon as draw_polygon

from vertexmix.cli import main
from vertexmix.errors import ConfigError
from vertexmix.experiment import shapes


def regular(n, radius=40.0, centre=(100.0, 100.0), phase=0.1):
    th = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th)])


def test_polygon_shape_index_exact():
    assert shapes.shape_index(regular(6)) == pytest.approx(3.7224194, abs=1e-6)
    assert shapes.shape_index(regular(4)) == pytest.approx(4.0, abs=1e-12)
    # orientation (clockwise) and a repeated closing vertex do not matter
    hexa = regular(6)[::-1]
    assert shapes.shape_index(np.vstack([hexa, hexa[:1]])) == pytest.approx(3.7224194, abs=1e-6)


def test_outline_csv_and_roi_zip(tmp_path):
    lines = ["cell,x,y,type"]
    for k, (n, t) in enumerate([(6, 0), (4, 1)]):
        lines += [f"c{k},{x},{y},{t}" for x, y in regular(n)]
    (tmp_path / "o.csv").write_text("\n".join(lines) + "\n")
    o = shapes.load_outlines(tmp_path / "o.csv")
    q, a, p = o.measure()
    np.testing.assert_allclose(q, [3.7224194, 4.0], atol=1e-6)
    np.testing.assert_array_equal(o.types, [0, 1])
    for n in (6, 4):
        roifile.ImagejRoi.frompoints(regular(n)).tofile(tmp_path / "r.zip")
    roi = shapes.load_outlines(tmp_path / "r.zip", 1)
    np.testing.assert_allclose(roi.measure()[0], [3.7224194, 4.0], atol=1e-5)
    assert list(roi.types) == [1, 1]


def test_label_image_close_to_polygon():
    lab = np.zeros((400, 400), np.int32)
    for k, (n, c) in enumerate([(6, (100, 100)), (4, (300, 100)), (6, (100, 300))]):
        poly = regular(n, 40, c, phase=np.pi / 4 if n == 4 else 0.1)
        rr, cc = draw_polygon(poly[:, 1], poly[:, 0], lab.shape)
        lab[rr, cc] = k + 1
    lab[390:, 390:] = 9  # touches the border: dropped
    o = shapes.outlines_from_labels(lab)
    assert len(o) == 3 and o.skipped == 1
    np.testing.assert_allclose(o.measure()[0], [3.7224, 4.0, 3.7224], rtol=0.01)


def test_welch_matches_scipy():
    a = np.array([4.02, 4.11, 4.05, 4.15, 4.08, 3.99, 4.12])
    b = np.array([4.21, 4.52, 4.33, 4.40, 4.25, 4.56])
    t, p, df = shapes.welch_ttest(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic, rel=1e-12) and p == pytest.approx(ref.pvalue,
                                                                              rel=1e-12)
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    assert t == pytest.approx((a.mean() - b.mean()) / np.sqrt(va + vb))
    assert df == pytest.approx((va + vb) ** 2 / (va**2 / 6 + vb**2 / 5))
    s = shapes.statistics(np.concatenate([a, b]), np.r_[np.zeros(7), np.ones(6)])
    assert s.mean[0] == pytest.approx(a.mean()) and s.sd[1] == pytest.approx(b.std(ddof=1))
    assert s.p == pytest.approx(ref.pvalue) and s.p < 0.01


def test_bad_outlines(tmp_path):
    (tmp_path / "b.csv").write_text("cell,x\n1,2\n")
    with pytest.raises(ConfigError, match=r"b\.csv: missing column\(s\) 'y'"):
        shapes.load_outlines(tmp_path / "b.csv")
    (tmp_path / "c.csv").write_text("cell,x,y\n1,2,oops\n")
    with pytest.raises(ConfigError, match=r"c\.csv, line 2, column 'y': 'oops'"):
        shapes.load_outlines(tmp_path / "c.csv")
    with pytest.raises(ConfigError, match="unknown outline format"):
        shapes.load_outlines(tmp_path / "x.txt")


def test_cli_shapes(tmp_path, capsys):
    rng = np.random.default_rng(3)
    files = []
    for k, (n, jit) in enumerate([(6, 0.02), (5, 0.08)]):
        lines = ["cell,x,y"]
        for c in range(30):
            poly = regular(n, 20, (0, 0), phase=rng.random()) * (1 + jit * rng.normal(size=(n, 1)))
            lines += [f"{c},{x},{y}" for x, y in poly]
        files.append(tmp_path / f"g{k}.csv")
        files[-1].write_text("\n".join(lines) + "\n")
    assert main(["experiment", "shapes", *map(str, files), "--out", str(tmp_path / "o"),
                 "--names", "Ctr", "KO", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_cells"] == 60 and out["shape_index"]["n"] == {"0": 30, "1": 30}
    assert out["shape_index"]["mean"]["0"] < out["shape_index"]["mean"]["1"]
    assert (tmp_path / "o" / "shape_index_hist.png").stat().st_size > 0
