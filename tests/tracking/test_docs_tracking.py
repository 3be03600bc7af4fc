"""The docstring examples of the tracking modules run."""

import doctest
import importlib

import pytest

MODULES = ["fcgrasp.tracking.tracker", "fcgrasp.tracking.carry", "fcgrasp.geometry.motion"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
