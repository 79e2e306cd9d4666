"""The ``vertexmix`` command line: a thin dispatcher over the library.

Each subcommand lives in ``vertexmix/commands/<name>.py`` and provides
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``. Modules are
imported when the command line is parsed; each command imports heavy dependencies lazily.
Every error a user can cause is reported as one line ``vertexmix: error: ...`` with exit
status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import VertexmixError

COMMANDS = ("run", "demo", "benchmark", "analyze", "minimize", "barrier", "tension",
            "experiment", "sweep", "reproduce", "export", "movie")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other error."""

    def error(self, message: str):
        print(f"vertexmix: error: {self.prog}: {message}", file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vertexmix",
        description="Vertex-model simulations and analysis of two-cell-type tissues.",
    )
    parser.add_argument("--version", action="version", version=f"vertexmix {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"vertexmix.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"vertexmix.commands.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (VertexmixError, ValueError, OSError, KeyError) as exc:
        msg = str(exc) if not isinstance(exc, KeyError) else f"missing {exc}"
        print(f"vertexmix: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("vertexmix: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
