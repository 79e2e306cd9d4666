"""``vertexmix experiment nuclei|images|shapes|synthetic``: the microscopy pipeline.

* ``nuclei TABLE.csv``: Voronoi neighbours -> DP(t) per type, number ratio(t), g(r);
* ``images STACK.tif``: the same from two-channel TIFF stacks (nuclei segmented, typed);
* ``shapes FILE...``: shape index of cell outlines per type, Welch's t-test;
* ``synthetic``: render a random tissue as a two-channel stack, with its ground truth.

Every command writes CSV tables, PNG figures and ``summary.json`` to ``--out DIR``;
``--json`` prints that summary object on stdout (keys in docs/cli.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("experiment", help="analyse microscopy data (nuclei, images, "
                              "cell shapes)", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="experiment_command", metavar="WHAT", required=True)

    def common(q, json_ok=True):
        q.add_argument("--out", required=True, type=Path, help="output folder")
        q.add_argument("--pixel-size", type=float, default=None, metavar="UM",
                       help="µm per pixel (lengths then in µm; default px)")
        q.add_argument("--names", nargs=2, default=("type 0", "type 1"), metavar=("T0", "T1"),
                       help="names of types 0 and 1 in figures")
        if json_ok:
            q.add_argument("--json", action="store_true", help="print the summary as JSON")

    def series(q):
        q.add_argument("--control", action="append", default=[], metavar="[NAME=]FILE",
                       help="a monotypic control sample analysed the same way (repeatable)")
        q.add_argument("--time-step", type=float, default=None, metavar="H",
                       help="hours per frame (default: time in frames)")
        q.add_argument("--r-max", type=float, default=None,
                       help="g(r) range, in px or µm (default: a quarter of the field)")
        q.add_argument("--bins", type=int, default=40, help="g(r) bins (default 40)")
        q.add_argument("--null", type=int, default=100, metavar="N",
                       help="random relabellings for the DP noise level (default 100)")

    q = sub.add_parser("nuclei", help="from CSV tables frame,x,y,type[,id]")
    q.add_argument("table", type=Path)
    g = q.add_mutually_exclusive_group()
    g.add_argument("--window", type=float, nargs=4, metavar=("XMIN", "YMIN", "XMAX", "YMAX"),
                   help="field of view in px (default: bounding box of the nuclei)")
    g.add_argument("--image-size", type=int, nargs=2, metavar=("W", "H"),
                   help="field of view = a W x H px image")
    q.add_argument("--columns", default=None, metavar="frame=COL,x=COL,...",
                   help="the table's own column names (e.g. CellProfiler's)")
    common(q)
    series(q)
    q.set_defaults(func=_run_nuclei)

    q = sub.add_parser("images", help="from two-channel TIFF stacks")
    q.add_argument("stack", type=Path)
    q.add_argument("--nuclear-channel", type=int, default=0)
    q.add_argument("--type-channel", type=int, default=1)
    q.add_argument("--axes", default=None, help="axes of the TIFF, e.g. TCYX (default: "
                   "from the file)")
    q.add_argument("--frames", default=None, metavar="A:B[:S]",
                   help="frames to analyse: a slice or one frame number (default: all)")
    q.add_argument("--diameter", type=float, default=None, help="nuclear diameter, px "
                   "(default: estimated)")
    q.add_argument("--min-area", type=float, default=None, help="px^2")
    q.add_argument("--max-area", type=float, default=None, help="px^2")
    q.add_argument("--threshold", type=float, default=None,
                   help="type-channel intensity threshold (default: automatic)")
    q.add_argument("--method", choices=("otsu", "gmm"), default="otsu")
    q.add_argument("--bright-type", type=int, choices=(0, 1), default=1,
                   help="type of the nuclei bright in the type channel (default 1)")
    q.add_argument("--no-progress", action="store_true")
    common(q)
    series(q)
    q.set_defaults(func=_run_images)

    q = sub.add_parser("shapes", help="shape index of cell outlines (CSV, ROI zip, labels)")
    q.add_argument("files", nargs="+", type=Path)
    q.add_argument("--types", type=int, nargs="+", default=None,
                   help="cell type of each file (default: 0, 1, ... in order; a CSV's own "
                        "type column wins)")
    q.add_argument("--tolerance", type=float, default=1.0,
                   help="outline simplification of label images, px (default 1)")
    common(q)
    q.set_defaults(func=_run_shapes)

    q = sub.add_parser("synthetic", help="render a random tissue as a two-channel stack")
    q.add_argument("--cells", type=int, default=400)
    q.add_argument("--frames", type=int, default=1)
    q.add_argument("--scheme", choices=("random", "sorted"), default="random")
    q.add_argument("--px-per-cell", type=float, default=25.0,
                   help="pixels per unit length (the mean cell diameter is about 1)")
    q.add_argument("--seed", type=int, default=0)
    common(q, json_ok=False)
    q.set_defaults(func=_run_synthetic)


def _finish(args, summary: dict) -> int:
    from ..atomic import write_text

    path = args.out / "summary.json"
    summary["outputs"] = sorted(summary.get("outputs", []) + [str(path)])
    text = json.dumps(summary, indent=1, allow_nan=False)
    write_text(path, text + "\n")
    if getattr(args, "json", False):
        print(text)
    else:
        print(f"wrote {len(summary['outputs'])} files to {args.out}")
    return 0


def _units(args) -> tuple[float, str, float, str]:
    ts = 1.0 if args.time_step is None else args.time_step
    ps = 1.0 if args.pixel_size is None else args.pixel_size
    for name, v in (("--time-step", ts), ("--pixel-size", ps)):
        if not v > 0:
            raise ValueError(f"{name}: must be positive, got {v}")
    return ts, ("frame" if args.time_step is None else "h"), ps, (
        "px" if args.pixel_size is None else "µm")


def _controls(args) -> list[tuple[str, Path]]:
    out = []
    for c in args.control:
        name, _, path = c.rpartition("=")
        out.append((name or Path(path).stem, Path(path)))
    return out


def _series_outputs(args, main, controls: dict, units, outputs: list[str]) -> dict:
    """Tables and figures shared by the nuclei and images commands."""
    from ..atomic import write_text
    from ..experiment import observables as ob
    from ..experiment import plots
    from ..experiment.neighbors import voronoi_neighbors

    ts, tunit, ps, lunit = units
    out = args.out
    samples = {"sample": main, **controls}
    for name, res in samples.items():
        fn = out / ("frames.csv" if name == "sample" else f"frames_{name}.csv")
        write_text(fn, ob.rows_to_csv(ob.series_rows(res.frames)))
        outputs.append(str(fn))
    series = {Path(main.source).stem: main.frames,
              **{k: v.frames for k, v in controls.items()}}
    outputs.append(str(plots.dp_time(series, out / "dp_time.png", names=args.names,
                                     time_unit=tunit)))
    outputs.append(str(plots.ratio_time(series, out / "ratio_time.png", names=args.names,
                                        time_unit=tunit)))
    fr = sorted(main.points)
    grs = ob.pair_correlations(((main.points[f], main.types[f]) for f in fr), main.window,
                               r_max=args.r_max, n_bins=args.bins, pixel_size=ps)
    mean = ob.average_pair_correlation(grs)
    cols = {"r": mean.r}
    for label, gr in (("first", grs[0]), ("last", grs[-1]), ("mean", mean)):
        for key in ((0, 0), (0, 1), (1, 1), "all"):
            tag = "all" if key == "all" else f"{key[0]}{key[1]}"
            cols[f"g{tag}_{label}"] = gr.g[key]
    lines = [",".join(cols)] + [",".join(f"{v:.6g}" for v in row)
                                for row in zip(*cols.values(), strict=True)]
    write_text(out / "gr.csv", "\n".join(lines) + "\n")
    outputs.append(str(out / "gr.csv"))
    curves = {f"frame {fr[0]}": grs[0]}
    if len(fr) > 1:
        curves[f"frame {fr[-1]}"] = grs[-1]
    outputs.append(str(plots.pair_correlation(curves, out / "gr.png", names=args.names,
                                              length_unit=lunit)))
    for label, f in (("first", fr[0]), ("last", fr[-1])):
        vf = voronoi_neighbors(main.points[f], main.window)
        outputs.append(str(plots.voronoi(vf, main.types[f], out / f"voronoi_{label}.png",
                                         names=args.names, title=f"Voronoi, frame {f}")))
        if len(fr) == 1:
            break
    return {"source": main.source, "window": list(main.window),
            "units": {"time": tunit, "time_step": ts, "length": lunit, "pixel_size": ps},
            "frames": main.frame_dicts(),
            "controls": {k: {"source": v.source, "frames": v.frame_dicts()}
                         for k, v in controls.items()}}


def _run_nuclei(args) -> int:
    from ..experiment import observables as ob
    from ..experiment.tables import read_nuclei_csv

    units = _units(args)
    columns = None
    if args.columns:
        try:
            columns = dict(kv.split("=", 1) for kv in args.columns.split(","))
        except ValueError:
            raise ValueError(f"--columns: expected name=COLUMN,..., got {args.columns!r}"
                             ) from None
    window = tuple(args.window) if args.window else (
        (-0.5, -0.5, args.image_size[0] - 0.5, args.image_size[1] - 0.5)
        if args.image_size else None)

    def load(path):
        return ob.analyze_table(read_nuclei_csv(path, columns), window=window,
                                time_step=units[0], n_null=args.null)

    main = load(args.table)
    controls = {name: load(p) for name, p in _controls(args)}
    outputs: list[str] = []
    summary = {"command": "nuclei", **_series_outputs(args, main, controls, units, outputs),
               "outputs": outputs}
    return _finish(args, summary)


def _run_images(args) -> int:
    from ..experiment import observables as ob
    from ..experiment import plots
    from ..experiment.nuclei import TiffStack
    from ..experiment.tables import table_from_frames, write_nuclei_csv

    units = _units(args)
    seg = {"diameter": args.diameter, "min_area": args.min_area, "max_area": args.max_area}
    cls = {"threshold": args.threshold, "method": args.method, "bright_type": args.bright_type}
    outputs: list[str] = []

    def load(path, name):
        with TiffStack(path, nuclear_channel=args.nuclear_channel,
                       type_channel=args.type_channel, axes=args.axes) as st:
            frames = None
            if args.frames:
                try:
                    parts = [int(v) if v else None for v in args.frames.split(":")]
                except ValueError:
                    raise ValueError(f"--frames: expected A:B[:S] or one frame number, got "
                                     f"{args.frames!r}") from None
                frames = (range(st.n_frames)[slice(*parts)] if ":" in args.frames
                          else [parts[0]])
            res = ob.analyze_stack(st, frames=frames, time_step=units[0], n_null=args.null,
                                   progress=not args.no_progress, **cls, **seg)
            tab = table_from_frames([(f, res.points[f], res.types[f], res.extra[f])
                                     for f in sorted(res.points)])
            fn = args.out / ("nuclei.csv" if name == "sample" else f"nuclei_{name}.csv")
            write_nuclei_csv(fn, tab)
            outputs.append(str(fn))
            if name == "sample":
                fr = sorted(res.points)
                for label, f in (("first", fr[0]), ("last", fr[-1])):
                    nuc, typ = st.frame(f)
                    outputs.append(str(plots.overlay(
                        nuc, typ, res.points[f], res.types[f], args.out / f"overlay_{label}.png",
                        names=args.names, title=f"{Path(path).name}, frame {f}")))
                    if len(fr) == 1:
                        break
        return res

    main = load(args.stack, "sample")
    controls = {name: load(p, name) for name, p in _controls(args)}
    summary = {"command": "images", **_series_outputs(args, main, controls, units, outputs),
               "outputs": outputs}
    return _finish(args, summary)


def _run_shapes(args) -> int:
    import numpy as np

    from ..atomic import write_text
    from ..experiment import plots, shapes

    if args.types is not None and len(args.types) != len(args.files):
        raise ValueError(f"--types: {len(args.types)} types for {len(args.files)} files")
    ps = 1.0 if args.pixel_size is None else args.pixel_size
    lunit = "px" if args.pixel_size is None else "µm"
    rows, q_all, a_all, t_all, files = ["file,cell,type,shape_index,area,perimeter"], [], [], [], []
    for k, path in enumerate(args.files):
        t = args.types[k] if args.types is not None else min(k, 1)
        kw = {"tolerance": args.tolerance} if path.suffix.lower() in (".tif", ".tiff",
                                                                         ".png") else {}
        o = shapes.load_outlines(path, t, **kw)
        q, a, p = o.measure(ps)
        for name, ti, qi, ai, pi in zip(o.names, o.types, q, a, p, strict=True):
            rows.append(f"{path.name},{name},{ti},{qi:.6g},{ai:.6g},{pi:.6g}")
        q_all.append(q)
        a_all.append(a)
        t_all.append(o.types)
        files.append({"file": str(path), "cells": len(o), "skipped": o.skipped})
    q, a, t = np.concatenate(q_all), np.concatenate(a_all), np.concatenate(t_all)
    sq, sa = shapes.statistics(q, t), shapes.statistics(a, t)
    outputs = [str(args.out / "shapes.csv")]
    write_text(args.out / "shapes.csv", "\n".join(rows) + "\n")
    outputs.append(str(plots.shape_histograms(q, t, args.out / "shape_index_hist.png",
                                              stats=sq, names=args.names)))
    outputs.append(str(plots.shape_histograms(a, t, args.out / "area_hist.png", stats=sa,
                                              names=args.names,
                                              quantity=f"cell area ({lunit}$^2$)",
                                              title="Cell area per type", reference=None)))
    summary = {"command": "shapes", "files": files, "n_cells": int(q.size),
               "names": list(args.names), "shape_index": sq.to_dict(), "area": sa.to_dict(),
               "area_unit": f"{lunit}^2", "outputs": outputs}
    return _finish(args, summary)


def _run_synthetic(args) -> int:
    import numpy as np

    from ..build import assign_types, random_tissue
    from ..experiment.synthetic import render_tissue, write_stack
    from ..experiment.tables import table_from_frames, write_nuclei_csv

    tissue = assign_types(random_tissue(args.cells, args.seed), args.scheme, seed=args.seed)
    frames = [render_tissue(tissue, px_per_unit=args.px_per_cell, seed=args.seed + k)
              for k in range(args.frames)]
    write_stack(args.out / "synthetic.tif", frames, pixel_size=args.pixel_size)
    write_nuclei_csv(args.out / "truth.csv", table_from_frames(
        [(k, f.points, f.types, {}) for k, f in enumerate(frames)]))
    h, w = frames[0].nuclear.shape
    print(f"wrote {args.out / 'synthetic.tif'} ({args.frames} x 2 x {h} x {w}, TCYX) and "
          f"{args.out / 'truth.csv'} ({len(frames[0].types)} nuclei per frame, "
          f"{int(np.sum(frames[0].types))} of type 1)")
    return 0
