"""Nuclei tables: round trip and strict validation."""

import numpy as np
import pytest

from vertexmix.cli import main
from vertexmix.errors import ConfigError
from vertexmix.experiment.tables import (
    NucleiTable,
    read_nuclei_csv,
    table_from_frames,
    write_nuclei_csv,
)


def _write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    pts = rng.random((50, 2)) * 100
    typ = rng.integers(0, 2, 50)
    tab = table_from_frames([(0, pts, typ, {"area": np.full(50, 3.0)}),
                             (3, pts + 1, typ, {"area": np.full(50, 4.0)})])
    write_nuclei_csv(tmp_path / "n.csv", tab)
    back = read_nuclei_csv(tmp_path / "n.csv")
    assert list(back.frames) == [0, 3]
    np.testing.assert_allclose(back.x, tab.x, atol=1e-3)
    np.testing.assert_array_equal(back.type, tab.type)
    np.testing.assert_array_equal(back.id, tab.id)
    np.testing.assert_allclose(back.extra["area"], tab.extra["area"])
    p, t = back.select(3)
    assert p.shape == (50, 2) and t.shape == (50,)


def test_missing_column_names_file_and_column(tmp_path):
    p = _write(tmp_path, "frame,x,type\n0,1,0\n", "cells.csv")
    with pytest.raises(ConfigError, match=r"cells\.csv: missing column\(s\) 'y'"):
        read_nuclei_csv(p)


def test_non_numeric_coordinate_names_line_and_column(tmp_path):
    p = _write(tmp_path, "frame,x,y,type\n0,1,2,0\n0,3,abc,1\n", "bad.csv")
    with pytest.raises(ConfigError, match=r"bad\.csv, line 3, column 'y': 'abc' is not a number"):
        read_nuclei_csv(p)
    p = _write(tmp_path, "frame,x,y,type\n0,nan,2,0\n", "nan.csv")
    with pytest.raises(ConfigError, match=r"nan\.csv, line 2, column 'x'.*not a finite"):
        read_nuclei_csv(p)


@pytest.mark.parametrize("text, pattern", [
    ("frame,x,y,type\n0,1,2,2\n", r"column 'type': one type label only \('2'\)"),
    ("frame,x,y,type\n0,1,2,0\n0,3,4,1\n0,5,6,2\n", r"3 different type labels"),
    ("frame,x,y,type\n0.5,1,2,1\n", r"line 2, column 'frame'.*not a whole number"),
    ("frame,x,y,type\n-1,1,2,1\n", r"frame must be >= 0"),
    ("frame,x,y,type\n0,1\n", r"line 2: 2 fields, expected 4"),
    ("frame,x,y,type\n", r"no rows"),
    ("", r"empty file"),
])
def test_other_bad_tables(tmp_path, text, pattern):
    with pytest.raises(ConfigError, match=pattern):
        read_nuclei_csv(_write(tmp_path, text))


def test_cellprofiler_columns(tmp_path):
    p = _write(tmp_path, "ImageNumber,Location_Center_X,Location_Center_Y,Class,Other\n"
                         "1,10,20,1,foo\n1,30,20,0,bar\n")
    tab = read_nuclei_csv(p, {"frame": "ImageNumber", "x": "Location_Center_X",
                              "y": "Location_Center_Y", "type": "Class"})
    assert isinstance(tab, NucleiTable) and len(tab) == 2 and "Other" not in tab.extra
    np.testing.assert_array_equal(tab.type, [1, 0])


def test_cli_reports_bad_table(tmp_path, capsys):
    p = _write(tmp_path, "frame,x,y\n0,1,2\n", "nuc.csv")
    assert main(["experiment", "nuclei", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vertexmix: error:") and "nuc.csv" in err and "'type'" in err
    assert not (tmp_path / "o").exists()
