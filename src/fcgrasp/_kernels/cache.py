"""Whether the kernels come from numba's cache or will compile: the query behind the notice.

Numba compiles :mod:`fcgrasp._kernels` on first use (about 20 s after an install)
and caches the machine code: beside the sources (``_kernels/__pycache__``), or
under ``NUMBA_CACHE_DIR``, or in the user's cache folder, as the dispatcher's
``stats.cache_path`` says. A kernel comes from the cache when that folder holds
its index file ``<module>.<name>-<line>.py<XY>.nbi`` written by the same Numba
version for the same source: the index starts with the version and holds the
source file's SHA-256 (older Numba versions: its modification time and size).

:func:`cold_kernels` makes that check (a directory listing and a few small reads,
well under a millisecond) for the kernel modules a command runs, so that the
command prints one line on standard error before it compiles
(:func:`fcgrasp.cli.compiling.compile_notice`). It reads numba's own cache
files, which is why it lives with the kernels. Conventions:
``docs/conventions.md``.

:func:`load_registries` makes numba load its typing and lowering registries, which it
does once per process on the first compiled call (from the cache or not): a command line
calls it while it starts up, with the garbage collector off (:func:`fcgrasp.cli.main.main`).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import os
import pickle
import sys

__all__ = ["KERNELS", "cold_kernels", "module_cached", "load_registries", "load_blas_module",
           "in_fragile_frame", "FRAGILE_FILES"]

#: Kernel modules (of :mod:`fcgrasp._kernels`) each command runs (for ``synth``, a test runs
#: it on a contour file and compares; ``synth_image``: ``synth`` with an image among its
#: inputs, whose segmentation runs the mask kernels; ``fingers_image`` the same for
#: ``synth --fingers N``); a module that does not exist is skipped.
KERNELS = {
    "synth": ("brute", "curve", "grasp", "multi", "outline", "polygon"),
    "track": ("brute", "curve", "grasp", "law", "outline", "polygon", "track", "nearest",
              "masks"),  # masks: the segmentation of the frames
}
KERNELS.update(demo=KERNELS["synth"], synth_image=KERNELS["synth"] + ("masks",),  # an image's
               # eval: no epsilon (multi) in its report; the gripper, photos, holes
               eval=("brute", "curve", "grasp", "outline", "polygon", "pads", "masks",
                     "twocurves"),
               reach=KERNELS["track"],
               fingers=KERNELS["synth"] + ("tuples", "polish"))  # synth --fingers N > 2
KERNELS["fingers_image"] = KERNELS["fingers"] + ("masks",)


def _dispatchers(module):
    """The compiled kernels defined in ``module`` (duck-typed: a ``py_func`` and ``stats``)."""
    return [v for v in vars(module).values()
            if hasattr(v, "py_func") and hasattr(v, "stats")
            and getattr(v.py_func, "__module__", None) == module.__name__]


def _source_stamps(path: str) -> tuple:
    """What an index may hold for an up-to-date source: its SHA-256, or (mtime, size)."""
    with open(path, "rb") as fh:
        digest = hashlib.sha256(fh.read()).digest()
    st = os.stat(path)
    return digest, (st.st_mtime, st.st_size)


def _fresh(index: str, version: str, stamps: tuple, layer: str | None = None) -> bool:
    try:
        with open(index, "rb") as fh:
            if pickle.load(fh) != version:  # the first record: the compiler's version
                return False
            data = fh.read()
    except (OSError, pickle.UnpicklingError, EOFError, ValueError):
        return False
    if layer is not None and layer.encode() not in data:
        return False  # stamped before the layer's sources changed (fcgrasp._kernels.layer)
    if stamps[0] in data:
        return True
    try:  # an older index format: (mtime, size) first in the record
        stamp = pickle.loads(data)[0]
    except Exception:  # any unpickling failure means: not usable
        return False
    return stamp == stamps[1]


def module_cached(module) -> bool:
    """Whether some kernel of ``module`` has a fresh cache index (see the module docstring)."""
    kernels = _dispatchers(module)
    if not kernels:
        return True
    compiler = sys.modules.get(type(kernels[0]).__module__.partition(".")[0])
    version = getattr(compiler, "__version__", None)
    stamps = _source_stamps(module.__file__)
    tag = f".py{sys.version_info[0]}{sys.version_info[1]}{getattr(sys, 'abiflags', '')}.nbi"
    folders = {}
    for k in kernels:
        folder = k.stats.cache_path
        if folder not in folders:
            try:
                folders[folder] = set(os.listdir(folder))
            except OSError:
                folders[folder] = set()
        short = module.__name__.rpartition(".")[2]
        name = f"{short}.{k.py_func.__qualname__}-{k.py_func.__code__.co_firstlineno}{tag}"
        name = name.replace("<", "").replace(">", "")
        layer = getattr(getattr(k, "_cache", None), "_impl", None)
        layer = getattr(getattr(layer, "_locator", None), "layer_digest", None)
        if name in folders[folder] and _fresh(os.path.join(folder, name), version, stamps,
                                              layer):
            return True
    return False


def cold_kernels(command: str) -> tuple:
    """The kernel modules of ``command`` (see :data:`KERNELS`) that will compile on first use.

    Returns
    -------
    tuple of str
        Empty when every module has a fresh cache.
    """
    out = []
    for name in KERNELS.get(command, ()):
        try:
            module = importlib.import_module(f"{__package__}.{name}")
        except ImportError:  # a module renamed: nothing to say about it
            continue
        if not module_cached(module):
            out.append(name)
    return tuple(out)


def load_registries() -> bool:
    """Load numba's typing and lowering registries now, as its first compiled call would.

    Numba loads them once per process, before the first kernel is compiled or loaded from
    the cache: they import ``numba.np.arraymath`` (whose BLAS check imports
    ``scipy.linalg.cython_blas``: loaded first by :func:`load_blas_module`, without the rest
    of ``scipy.linalg``) and build about a hundred thousand objects, about a third of a warm
    command's start-up (``benchmarks/bench_startup.py``). Loading them a moment earlier
    changes nothing that is computed; a command line does it while it starts up, with the
    garbage collector off, so that the collector does not walk what they build again and
    again during the command's first call (:func:`fcgrasp.cli.main.main`).

    Returns
    -------
    bool
        Whether they were loaded here: ``False`` when this numba has no such step
        (``refresh`` of its CPU target's contexts), and the first call loads them as usual.
    """
    from numba.core.registry import cpu_target

    load_blas_module()
    loaded = False
    for context in ("target_context", "typing_context"):
        refresh = getattr(getattr(cpu_target, context, None), "refresh", None)
        if callable(refresh):
            refresh()  # idempotent: numba refreshes them again before every compilation
            loaded = True
    return loaded


#: The module whose import is numba's BLAS check, and the package it belongs to.
BLAS_MODULE, BLAS_PACKAGE = "scipy.linalg.cython_blas", "scipy.linalg"


def load_blas_module() -> bool:
    """Load ``scipy.linalg.cython_blas`` by itself, so that numba's BLAS check finds it.

    Numba's registries check that a BLAS exists by importing ``scipy.linalg.cython_blas``;
    importing it the usual way first imports all of ``scipy.linalg`` (its ``__init__``:
    about 0.09 s, a sixth of a warm command) for a module that needs none of it (the
    extension imports only ``scipy`` and ``scipy._lib``). Loaded here from its own file
    under its own name, the check finds it in :data:`sys.modules`, and ``scipy.linalg``
    is imported only by a command that uses it. When it is, :class:`_Attach` makes the
    module its attribute, as the usual import would have (``scipy.linalg.cython_blas``).

    Returns
    -------
    bool
        Whether it was loaded here: ``False`` when it or its package is already imported,
        or its file is not found (then numba imports it the usual way).
    """
    if BLAS_MODULE in sys.modules or BLAS_PACKAGE in sys.modules:
        return False
    try:
        scipy = importlib.import_module("scipy")
        folder = os.path.join(os.path.dirname(scipy.__file__), "linalg")
        paths = [os.path.join(folder, "cython_blas" + suffix)
                 for suffix in importlib.machinery.EXTENSION_SUFFIXES]
        path = next(p for p in paths if os.path.isfile(p))
        spec = importlib.util.spec_from_file_location(BLAS_MODULE, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[BLAS_MODULE] = module
        spec.loader.exec_module(module)
    except Exception:  # no such file, or it would not load: numba imports it as usual
        sys.modules.pop(BLAS_MODULE, None)
        return False
    # a new list, not one changed in place: an import going through the old one (another
    # thread's) goes on through it unchanged
    sys.meta_path = [_Attach(), *sys.meta_path]
    return True


class _Attach:
    """An import finder that, when ``scipy.linalg`` is imported, sets the BLAS module
    loaded by :func:`load_blas_module` as its attribute, then leaves ``sys.meta_path``.

    It leaves when the package is executed, not when it is looked up (a look-up,
    ``importlib.util.find_spec``, imports nothing), and for a new list without it: an
    import under way in another thread, going through the old list, would skip a finder
    if it were changed in place.
    """

    def find_spec(self, name, path=None, target=None):
        if name != BLAS_PACKAGE:
            return None
        spec = None
        for finder in sys.meta_path:  # the finders that would have found it
            find = None if finder is self else getattr(finder, "find_spec", None)
            spec = find(name, path, target) if callable(find) else None
            if spec is not None:
                break
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            self._leave()  # nothing to attach to
            return spec
        execute = spec.loader.exec_module

        def exec_module(module):
            self._leave()
            execute(module)
            if BLAS_MODULE in sys.modules:
                module.cython_blas = sys.modules[BLAS_MODULE]

        spec.loader.exec_module = exec_module
        return spec

    def _leave(self) -> None:
        if self in sys.meta_path:
            sys.meta_path = [f for f in sys.meta_path if f is not self]


#: Python code that C code calls and whose exception the C code turns into a chain of
#: ``SystemError`` (a traceback and exit 1 where a signal should end a command with 143):
#: numba's unpickling of a cached kernel.
FRAGILE_FILES = (os.path.join("numba", "core", "serialize.py"),)


def in_fragile_frame(frame) -> bool:
    """Whether ``frame`` or a caller of it runs one of :data:`FRAGILE_FILES`: a command
    line's signal handler sends its signal again a moment later there
    (:func:`fcgrasp.cli.main.in_fragile_frame`)."""
    while frame is not None:
        if frame.f_code.co_filename.endswith(FRAGILE_FILES):
            return True
        frame = frame.f_back
    return False
