"""docs/cli.md documents every flag that ``vertexmix ... --help`` shows.

The argparse tree of ``vertexmix.cli.build_parser()`` is walked; every option string
(except ``-h``/``--help``) of a command must appear in that command's ``## ...`` section of
docs/cli.md (the top-level flags anywhere in it), so a new flag cannot land undocumented;
and every flag the doc names must exist. Parsing only: nothing runs.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from vertexmix.cli import COMMANDS, build_parser

DOC = Path(__file__).resolve().parents[1] / "docs" / "cli.md"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _flags(parser: argparse.ArgumentParser) -> list[str]:
    """Option strings shown by ``--help`` (help not suppressed), without -h/--help."""
    return [s for a in parser._actions if a.option_strings and a.help != argparse.SUPPRESS
            and not isinstance(a, argparse._HelpAction) for s in a.option_strings]


def _walk(parser, path=()):
    """``(command path, flags)`` for the parser and every subcommand below it."""
    yield path, _flags(parser)
    for name, sub in _subparsers(parser).items():
        yield from _walk(sub, (*path, name))


def _sections(text: str) -> dict[str, str]:
    """Level-2 sections of the doc by the first ``vertexmix CMD`` their heading names;
    a heading naming several commands (``minimize``, ``barrier``, ``tension``) serves all."""
    out: dict[str, str] = {}
    parts = re.split(r"^## ", text, flags=re.M)[1:]
    for part in parts:
        heading, _, body = part.partition("\n")
        for name in re.findall(r"[`\s]?(\w[\w-]*)`?", heading.replace("vertexmix", " ")):
            if name in COMMANDS:
                out.setdefault(name, heading + "\n" + body)
    return out


def _mentioned(flag: str, text: str) -> bool:
    """``--flag`` appears, not as the start of a longer flag (``--s0`` in ``--s0-pair``)."""
    return re.search(re.escape(flag) + r"(?![\w-])", text) is not None


def missing_flags(doc: str) -> list[str]:
    """Every ``COMMAND --flag`` shown by --help that ``doc`` does not document."""
    sections = _sections(doc)
    missing = []
    for path, flags in _walk(build_parser()):
        text = sections.get(path[0], "") if path else doc
        for flag in flags:
            if not _mentioned(flag, text):
                missing.append(" ".join(("vertexmix", *path, flag)))
    return missing


def test_every_command_has_a_section():
    sections = _sections(DOC.read_text(encoding="utf-8"))
    registered = set(_subparsers(build_parser()))
    assert registered == set(COMMANDS)
    assert sorted(registered - set(sections)) == []


def test_every_flag_of_every_command_is_documented():
    missing = missing_flags(DOC.read_text(encoding="utf-8"))
    assert missing == [], "flags shown by --help but not in docs/cli.md:\n" + "\n".join(missing)


def test_every_flag_the_doc_names_exists():
    """The other way round: a flag removed from the commands cannot stay in the doc."""
    shown = {f for _, flags in _walk(build_parser()) for f in flags}
    named = set(re.findall(r"(?<![\w-])--[a-z][\w-]*", DOC.read_text(encoding="utf-8")))
    assert sorted(named - shown) == []


@pytest.mark.parametrize("flag", ["--t-eq", "--replicas", "--anneal", "--isolates"])
def test_a_flag_taken_out_of_the_doc_is_reported(flag):
    doc = DOC.read_text(encoding="utf-8")
    stripped = re.sub(re.escape(flag) + r"(?![\w-])", "--x-removed", doc)
    assert any(m.endswith(" " + flag) for m in missing_flags(stripped))


def test_a_longer_flag_does_not_document_its_prefix():
    assert not _mentioned("--s0", "`--s0-pair X --s0-other Y`")
    assert _mentioned("--s0", "`--s0 X` or `--s0-pair`")
