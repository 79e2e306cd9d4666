"""Bad inputs to ``vertexmix experiment``: each gives exit status 2, one line on stderr that
names the culprit, and writes nothing (all options and inputs are checked first)."""

import numpy as np
import pytest
import tifffile

from vertexmix.cli import main
from vertexmix.experiment.synthetic import render_points, write_stack


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    rng = np.random.default_rng(0)
    pts, typ = rng.random((40, 2)) * 110 + 5, rng.integers(0, 2, 40)
    frame = render_points(pts, typ, (120, 120), seed=1)
    write_stack(d / "stack.tif", [frame, frame, frame])
    (d / "nuc.csv").write_text("frame,x,y,type\n" + "".join(
        f"0,{x:.2f},{y:.2f},{t}\n" for (x, y), t in zip(pts, typ, strict=True)))
    (d / "out.csv").write_text("cell,x,y\n" + "".join(
        f"{c},{x},{y}\n" for c in range(3) for x, y in ((0, 0), (4, 0), (4, 3), (0, 3))))
    (d / "notatiff.tif").write_text("plain text")
    tifffile.imwrite(d / "complex.tif", np.zeros((2, 16, 16), np.complex64))
    with pytest.warns(UserWarning, match="zero-size"):
        tifffile.imwrite(d / "empty.tif", np.zeros((0, 16), np.uint16))
    full = (d / "stack.tif").read_bytes()
    (d / "truncated.tif").write_bytes(full[: len(full) // 3])
    tifffile.imwrite(d / "labels_small.tif", np.zeros((3, 60, 60), np.uint16),
                     photometric="minisblack", metadata={"axes": "TYX"})
    return d


N, IM, S, Y = "nuclei", "images", "shapes", "synthetic"
CASES = [  # (command, arguments after the command; {d} is the inputs folder), culprit
    (IM, ["{d}/empty.tif"], "empty.tif: the image has zero size"),
    (IM, ["{d}/complex.tif"], "complex.tif: pixel type complex64"),
    (IM, ["{d}/truncated.tif"], "truncated.tif: the file is truncated"),
    (IM, ["{d}/notatiff.tif"], "notatiff.tif: not a readable TIFF"),
    (IM, ["{d}/stack.tif", "--frames", "5:10"], "--frames 5:10"),
    (IM, ["{d}/stack.tif", "--frames", "1:x"], "--frames"),
    (IM, ["{d}/stack.tif", "--control", "{d}/notatiff.tif"], "notatiff.tif"),
    (IM, ["{d}/stack.tif", "--type-channel", "0"], "--type-channel 0 is the nuclear"),
    (IM, ["{d}/stack.tif", "--diameter", "-5"], "--diameter"),
    (IM, ["{d}/stack.tif", "--min-area", "-5"], "--min-area"),
    (IM, ["{d}/stack.tif", "--min-area", "50", "--max-area", "20"], "--max-area"),
    (IM, ["{d}/stack.tif", "--ring", "-1"], "--ring"),
    (IM, ["{d}/stack.tif", "--labels", "{d}/labels_small.tif"], "labels_small.tif"),
    (IM, ["{d}/stack.tif", "--labels", "{d}/nuc.csv"], "nuc.csv"),
    (IM, ["{d}/stack.tif", "--labels", "{d}/stack.tif", "--diameter", "8"], "--diameter"),
    (N, ["{d}/nuc.csv", "--bins", "1000000000"], "--bins: needs about"),
    (N, ["{d}/nuc.csv", "--bins", "0"], "--bins"),
    (N, ["{d}/nuc.csv", "--r-max", "0"], "--r-max"),
    (N, ["{d}/nuc.csv", "--time-step", "inf"], "--time-step"),
    (N, ["{d}/nuc.csv", "--null", "-1"], "--null"),
    (N, ["{d}/nuc.csv", "--columns", "foo=x"], "'foo'"),
    (N, ["{d}/nuc.csv", "--columns", "x"], "--columns"),
    (N, ["{d}/nuc.csv", "--window", "500", "500", "600", "600"], "--window 500 500 600 600"),
    (N, ["{d}/nuc.csv", "--window", "10", "10", "5", "50"], "--window"),
    (N, ["{d}/nuc.csv", "--control", "a={d}/nuc.csv", "--control", "a={d}/nuc.csv"],
     "--control"),
    (N, ["{d}/nuc.csv", "--control", "{d}/missing.csv"], "missing.csv"),
    (N, ["{d}/nuc.csv", "--types", "A"], "--types"),
    (N, ["{d}/nuc.csv", "--threshold", "3"], "--classify-column"),
    (N, ["{d}/nuc.csv", "--classify-column", "nope"], "'nope'"),
    (N, ["{d}/nuc.csv", "--names", "A", "A"], "--names 'A' 'A': the two types need two"),
    (N, ["{d}/nuc.csv", "--names", "", ""], "a type name is blank"),
    (N, ["{d}/nuc.csv", "--names", "A", " "], "a type name is blank"),
    (IM, ["{d}/stack.tif", "--ring", "1e9"], "--ring 1e+09: wider than the image"),
    (IM, ["{d}/stack.tif", "--names", "A", "A"], "--names"),
    (S, ["{d}/out.csv", "--names", "A", "A"], "--names"),
    (Y, ["--out", "{d}/nuc.csv"], "nuc.csv: exists and is not a folder"),
    (N, ["{d}/nuc.csv", "--out", "{d}/nuc.csv"], "nuc.csv: exists and is not a folder"),
    (S, ["{d}/out.csv", "--types", "7"], "--types"),
    (S, ["{d}/out.csv", "--tolerance", "-1"], "--tolerance"),
    (S, ["{d}/out.csv", "--tolerance", "nan"], "--tolerance"),
    (S, ["{d}/out.csv", "--pixel-size", "0"], "--pixel-size"),
    (S, ["{d}/out.csv", "--pixel-size", "nan"], "--pixel-size"),
    (S, ["{d}/out.csv", "{d}/out.csv", "--isolates", "a"], "--isolates"),
    (S, ["{d}/out.csv", "{d}/truncated.tif"], "truncated.tif"),
    (Y, ["--pixel-size", "-1"], "--pixel-size"),
    (Y, ["--px-per-cell", "0"], "--px-per-cell"),
    (Y, ["--cells", "1e400"], "--cells"),
    (Y, ["--frames", "nan"], "--frames"),
]


@pytest.mark.parametrize("command, argv, culprit", CASES,
                         ids=[f"{c}-{' '.join(a)[-40:]}" for c, a, _ in CASES])
def test_bad_input(inputs, tmp_path, capsys, command, argv, culprit):
    out = tmp_path / "out"
    before = {p.name: p.read_bytes() for p in inputs.iterdir()}
    args = ["experiment", command, *(a.format(d=inputs) for a in argv)]
    if "--out" not in argv:
        args += ["--out", str(out)]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's usage errors
        rc = exc.code
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and cap.out == "", cap.err
    assert lines[0].startswith("vertexmix: error:") and culprit in lines[0]
    assert not out.exists() or not any(out.iterdir())
    assert {p.name: p.read_bytes() for p in inputs.iterdir()} == before


def test_a_control_that_demixes_is_warned_of(inputs, tmp_path, capsys):
    """A monotypic control has two dye populations by design (docs/experiment.md), so a
    random one passes; a demixed one (types by side), or the sample itself, is warned of."""
    rows = (inputs / "nuc.csv").read_text().splitlines()
    sides = tmp_path / "sides.csv"
    sides.write_text("\n".join([rows[0]] + [
        r.rsplit(",", 1)[0] + ("," + str(int(float(r.split(",")[1]) < 60))) for r in rows[1:]])
        + "\n")
    for control, needle in ((inputs / "nuc.csv", "the sample's own file"),
                            (sides, "departs from 0"), (None, None)):
        out = tmp_path / f"o_{needle is None}_{getattr(control, 'stem', '')}"
        if control is None:  # a random, well-mixed control of its own file
            control = tmp_path / "mixed.csv"
            control.write_text((inputs / "nuc.csv").read_text())
        assert main(["experiment", "nuclei", str(inputs / "nuc.csv"), "--control",
                     f"c={control}", "--out", str(out), "--null", "200"]) == 0
        err = capsys.readouterr().err
        if needle is None:
            assert "control c" not in err, err
        else:
            assert "warning: control c" in err and needle in err, err
