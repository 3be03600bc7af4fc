"""Every script in examples/ runs to completion and writes its figure.

Each runs as a script (``__name__ == "__main__"``, the figure's path in
``sys.argv``), in process: a subprocess per script would add a Python and numba
start-up each, and the CLI's subprocess tests already cover start-up.
"""

import pathlib
import runpy
import sys

import pytest

EXAMPLES = sorted((pathlib.Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


def test_there_are_examples():
    assert len(EXAMPLES) >= 4, EXAMPLES


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(script, tmp_path, monkeypatch, capsys):
    out = tmp_path / f"{script.stem}.png"
    monkeypatch.setattr(sys, "argv", [str(script), str(out)])
    monkeypatch.chdir(tmp_path)  # anything written beside the figure stays in tmp_path
    try:
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as exc:  # a script may end with sys.exit(code)
        assert exc.code in (None, 0), capsys.readouterr().err
    assert out.read_bytes()[:4] == b"\x89PNG"
