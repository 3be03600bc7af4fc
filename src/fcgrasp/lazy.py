"""A package's names loaded on first use (PEP 562), the one way this package does it.

A package whose names would import heavy modules (readers of video, the batch engine)
lists them by module and gives its ``__getattr__`` and ``__dir__`` from here::

    _LAZY = {"run": "engine", "Item": "items"}
    __getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["lazy_names"]


def lazy_names(package: str, lazy: dict, names) -> tuple:
    """``__getattr__`` and ``__dir__`` for ``package`` whose public ``names`` live in the
    modules of ``lazy`` (name -> module of the package); a name, once loaded, is kept in
    the package's namespace."""

    def __getattr__(name):
        if name not in lazy:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{lazy[name]}", package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
