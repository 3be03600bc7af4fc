"""The docstring examples exist, and the README's commands and names stay true.

The examples themselves run as tests collected by pytest (``--doctest-modules``
over ``src`` in ``pyproject.toml``); here: the modules that have examples keep
them, and collection imported each module once, as ``fcgrasp.…``.
"""

import doctest
import importlib
import pathlib
import re
import sys

import pytest

#: Modules with docstring examples (each must keep at least one).
MODULES = ["fcgrasp.synthesis.synthesize", "fcgrasp.geometry.shapes",
           "fcgrasp.tracking.tracker", "fcgrasp.tracking.carry", "fcgrasp.geometry.motion",
           "fcgrasp.manipulator.robot", "fcgrasp.manipulator.reaching",
           "fcgrasp.manipulator.files", "fcgrasp.manipulator.simulation"]
ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", MODULES)
def test_modules_keep_their_docstring_examples(name):
    mod = importlib.import_module(name)
    examples = sum(len(t.examples) for t in doctest.DocTestFinder().find(mod))
    assert examples > 0, f"{name} has no examples"


def test_package_modules_are_imported_once_from_one_tree():
    """Doctest collection reuses the imported package, never a second copy under another name."""
    import fcgrasp

    tree = pathlib.Path(fcgrasp.__file__).resolve().parent
    here = {name: pathlib.Path(m.__file__).resolve() for name, m in list(sys.modules.items())
            if getattr(m, "__file__", None)}
    ours = {name: path for name, path in here.items() if name.split(".")[0] == "fcgrasp"}
    assert len(ours) > 10
    assert all(path.is_relative_to(tree) for path in ours.values()), \
        sorted(f"{n}: {p}" for n, p in ours.items() if not p.is_relative_to(tree))
    src = ROOT / "src" / "fcgrasp"
    strays = sorted(name for name, path in here.items() if name.split(".")[0] != "fcgrasp"
                    and (path.is_relative_to(tree) or path.is_relative_to(src)))
    assert not strays, f"package files imported under other names: {strays}"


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
