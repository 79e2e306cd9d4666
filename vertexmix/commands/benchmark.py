"""``vertexmix benchmark [--sizes N ...] [--json]``: kernel steps/s versus N on one core."""

from __future__ import annotations

from ..validate import argtype, whole_number
from .common import add_json_flag


def register(sub) -> None:
    p = sub.add_parser("benchmark", help="measure steps per second versus N",
                       description="Steps per second (one core, CPU time) of the full "
                                   "Brownian step with T1s; Ka = 1, dt = 0.01, T = 0.01.")
    p.add_argument("--sizes", type=argtype(whole_number, "--sizes", lo=3), nargs="+",
                   default=[400, 1600, 6400],
                   metavar="N", help="numbers of cells (default 400 1600 6400)")
    add_json_flag(p)
    p.set_defaults(func=main)


def main(args) -> int:
    import json

    from .. import benchmark
    from ..build import check_cells

    for n in args.sizes:  # every size fits in memory, before the first is measured
        check_cells(n)
    compile_s = benchmark.compile_seconds()
    rows = [benchmark.measure(n) for n in args.sizes]
    if args.json:
        print(json.dumps({"compile_or_cache_seconds": compile_s, "results": rows,
                          "flat_cost_ratio": benchmark.flat_cost_ratio(rows)}))
    else:
        print(f"kernel load (compile or cache): {compile_s:.2f} s")
        print(benchmark.markdown(rows))
        print(f"cost per vertex-step, largest / smallest: {benchmark.flat_cost_ratio(rows):.2f}")
    return 0
