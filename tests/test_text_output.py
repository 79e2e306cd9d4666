"""Text output of the commands: an aligned two-column table, never a dict or list repr."""

from vertexmix.commands.common import emit


def test_nested_values_become_dotted_rows(capsys):
    emit({"n": 3, "d_eff_by_type": {"0": 0.123456789, "1": float("nan")}, "xi": None,
          "files": ["a.h5", "b.h5"], "empty": {}}, False, title="t")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "t"
    rows = dict(line.split(None, 1) for line in lines[1:])
    assert rows == {"n": "3", "d_eff_by_type.0": "0.123457", "d_eff_by_type.1": "-",
                    "xi": "-", "files": "a.h5, b.h5", "empty": "-"}
    starts = {line.index(v) for line, v in zip(lines[1:], rows.values(), strict=True)}
    assert len(starts) == 1  # one aligned value column
    assert not any("{'" in line or "['" in line for line in lines)
