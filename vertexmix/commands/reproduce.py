"""``vertexmix reproduce NAME [--scale quick|paper|tiny] --out DIR``; ``reproduce --list``
(or ``reproduce list``): the studies, those beyond the paper marked."""

from __future__ import annotations

import json

from ..base.errors import ConfigError
from .common import add_json_flag, add_progress_flag, show_progress


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="rerun one of the paper's results (a study); 'reproduce list'",
        description="Run a study of the paper (figure, CSV of the plotted numbers and a "
                    "verdict against the paper's statements) into DIR/NAME/. Simulations "
                    "run as sweeps under DIR/sweeps/ (skipped when done). 'vertexmix "
                    "reproduce --list' lists the studies and marks those beyond the paper "
                    "(other models or published results, judged the same way).")
    p.add_argument("name", metavar="NAME | list", nargs="?",
                   help="the study to run (see 'vertexmix reproduce --list'), or 'list'")
    p.add_argument("--list", action="store_true", dest="list_studies",
                   help="list the studies (those beyond the paper marked) and exit")
    p.add_argument("--scale", default="quick", choices=("quick", "paper", "tiny"),
                   help="quick: shrunk to < 15 min on 2 cores (default); paper: the paper's "
                        "tables S1-S4; tiny: seconds (tests)")
    p.add_argument("--out", metavar="DIR", help="output folder (required to run a study)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes for the sweeps and the landscape ensembles "
                        "(default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address for the sweeps and the landscape ensembles "
                        "(sorted-vs-mixed, t1-barriers), e.g. tcp://10.0.0.5:8786")
    p.add_argument("--backend", choices=("cpu", "gpu"), default="cpu",
                   help="cpu: the sweeps' runs in worker processes (default); gpu: in "
                        "batches on the GPU (needs numba-cuda)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="params",
                   help="replace a parameter of the scale, VALUE in JSON, e.g. --set "
                        "'n_cells=[100, 400]' --set 'realizations={\"100\": 50, \"400\": 50}'"
                        " (repeatable; the verdict lists what differs from the paper)")
    add_json_flag(p)
    add_progress_flag(p)
    p.set_defaults(func=main)


def parse_changes(items: list[str]) -> dict:
    """``KEY=VALUE`` strings (VALUE in JSON, or a bare word) as a dict."""
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set: expected KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = json.loads(text)
        except json.JSONDecodeError:
            out[key.strip()] = text
    return out


def main(args) -> int:
    from .. import studies

    if args.list_studies or args.name == "list":
        rows = []
        for name in studies.names():
            s = studies.get(name)
            rows.append({"name": name, "figures": s.figures, "claim": s.claim,
                         "beyond_the_paper": studies.beyond_the_paper(name)})
        if args.json:
            print(json.dumps(rows))
        else:
            wn = max(len(r["name"]) for r in rows) + 1
            wf = max(len(r["figures"]) for r in rows) + 1
            for r in rows:
                group = "beyond" if r["beyond_the_paper"] else "paper"
                print(f"{r['name']:<{wn}} {group:<7}{r['figures']:<{wf}} {r['claim']}")
            print("paper: a result of Sahu et al.; beyond: beyond the paper "
                  "(docs/reproduction.md)")
        return 0
    if args.name is None:
        raise ConfigError("reproduce: name a study or give --list")
    if not args.out:
        raise ConfigError("reproduce: --out DIR is required")
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: must be >= 1, got {args.workers}")
    try:
        study = studies.get(args.name)
    except KeyError as exc:
        raise ConfigError(f"reproduce: unknown {exc.args[0]}") from None
    verdict = studies.run_study(study, args.scale, args.out, workers=args.workers,
                                scheduler=args.scheduler, backend=args.backend,
                                progress=show_progress(args),
                                params=parse_changes(args.params))
    if args.json:
        print(json.dumps(verdict, default=float))
    else:
        from ..studies.base import verdict_text

        print(verdict_text(verdict), end="")
        print(f"files: {args.out}/{study.name}/ ({', '.join(verdict['files'])})")
    return 0
