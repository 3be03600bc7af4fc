"""The compiled layer's cache stamp: a kernel's cache is stale when any kernel source changes.

Numba keeps a cached kernel while the source file that *defines* it is unchanged (its
SHA-256): a change in a kernel it calls or inlines from another file of this layer (the
law's step, inlined into the batch, the tracker and the input check) leaves the caller's
machine code as it was, silently, for a developer editing the layer and for a user whose
upgrade left numba's cache beside the new sources. Here every kernel of this folder is
stamped with its own file's stamp *and* the digest of all the layer's kernel sources
(:func:`layer_digest`), so that numba recompiles whatever the change reaches.

:func:`install` puts locators that add the digest (:func:`stamped_locators`, one for each
of numba's file-backed locators, in numba's order) in front of numba's own; they locate
only functions defined in this folder, so every other numba user is untouched. It runs
once, when :mod:`fcgrasp._kernels` is imported, before any kernel is defined. A numba
without these locators, or a user's ``NUMBA_CACHE_LOCATOR_CLASSES``, leaves numba's own
behaviour: :func:`install` returns ``False``. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import hashlib
import os

__all__ = ["layer_digest", "stamped_locators", "install", "LAYER_FOLDER"]

#: The folder of the compiled layer.
LAYER_FOLDER = os.path.dirname(os.path.abspath(__file__))


def layer_digest(folder: str = LAYER_FOLDER) -> str:
    """SHA-256 of the layer's kernel sources, by name, in name order: the ``*.py`` files of
    ``folder`` that define compiled kernels (``njit`` in their text) and its
    ``__init__.py`` (the named tuples the kernels take), not its other helpers (this
    module, the cache query), whose edits need no kernel recompiled."""
    h = hashlib.sha256()
    for name in sorted(f for f in os.listdir(folder) if f.endswith(".py")):
        with open(os.path.join(folder, name), "rb") as fh:
            source = fh.read()
        if name == "__init__.py" or b"njit" in source:
            h.update(name.encode())
            h.update(hashlib.sha256(source).digest())
    return h.hexdigest()


def stamped_locators(folder: str, digest: str) -> list:
    """Numba cache locators for the functions defined in ``folder``, stamped with ``digest``.

    Returns
    -------
    list of type
        Subclasses of numba's file-backed locators (those it has), in numba's order, whose
        ``from_function`` declines any file outside ``folder`` and whose source stamp is
        ``(numba's stamp, digest)``; empty if this numba has none of them.
    """
    from numba.core import caching

    folder = os.path.normcase(os.path.abspath(folder))
    out = []
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        base = getattr(caching, name, None)
        if base is None:
            continue

        class Stamped(base):
            @classmethod
            def from_function(cls, py_func, py_file):
                here = os.path.normcase(os.path.dirname(os.path.abspath(py_file)))
                return super().from_function(py_func, py_file) if here == folder else None

            def get_source_stamp(self):
                return super().get_source_stamp(), digest

        Stamped.__name__ = Stamped.__qualname__ = f"Layer{name}"
        out.append(Stamped)
    return out


def install(folder: str = LAYER_FOLDER) -> bool:
    """Put :func:`stamped_locators` for ``folder`` first among numba's cache locators.

    Returns
    -------
    bool
        Whether they are in place (also when they already were).
    """
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    classes = getattr(impl, "_locator_classes", None)
    if not isinstance(classes, list):
        return False
    tag = os.path.normcase(os.path.abspath(folder))
    if any(getattr(c, "layer_folder", None) == tag for c in classes):
        return True
    digest = layer_digest(folder)
    stamped = stamped_locators(folder, digest)
    for cls in stamped:
        cls.layer_folder, cls.layer_digest = tag, digest
    classes[:0] = stamped
    return bool(stamped)
