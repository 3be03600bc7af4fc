"""The docstring examples run, and the README's commands and names stay true."""

import doctest
import importlib
import pathlib
import re

import pytest

MODULES = ["fcgrasp.synthesis.synthesize", "fcgrasp.geometry.shapes"]
ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0


def test_readme_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    cmd = 'python3 -m pip install ".[test]" && python3 -m pytest'
    assert cmd in readme and cmd in ci
    assert "python3 -m pip install . && fcgrasp demo" in readme


def test_readme_lists_every_dependency():
    import tomllib

    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    readme = (ROOT / "README.md").read_text()
    for dep in deps:
        name = re.split(r"[<>=!~ ]", dep)[0]
        assert f"| {name} |" in readme, f"README does not say what {name} is for"
