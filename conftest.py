"""Doctest collection of ``src/fcgrasp`` imports the package by name, from one tree.

pytest's ``--import-mode=importlib`` reuses ``sys.modules[name]`` when a module
is already imported, and otherwise loads the file by its path. Importing each
module by name first makes the doctests run on the same modules as the tests,
from wherever ``import fcgrasp`` finds the package (``src`` with
``PYTHONPATH=src``; the installed copy in CI), and never mixes two trees.
"""

import importlib
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent / "src"


@pytest.hookimpl(tryfirst=True)
def pytest_collect_file(file_path, parent):
    if file_path.suffix != ".py" or file_path.name == "__main__.py":
        return None
    if not file_path.is_relative_to(SRC) or not parent.config.option.doctestmodules:
        return None
    parts = file_path.relative_to(SRC).with_suffix("").parts
    importlib.import_module(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return None
