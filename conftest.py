"""Session set-up of the test suite: doctest imports, and the numba kernels warmed in CI.

Doctests: pytest's ``--import-mode=importlib`` reuses ``sys.modules[name]`` when
a module of ``src`` is already imported, and otherwise loads the file by its
path. Importing each module by name first makes the doctests run on the same
modules as the tests, from wherever ``import fcgrasp`` finds the package
(``src`` with ``PYTHONPATH=src``; the installed copy in CI), never two trees.

Kernels: with ``FCGRASP_WARM_KERNELS=1`` (set by ``.ci/run``) the session starts
by compiling, or loading from numba's cache, the kernels of the calls below, so
that no test is charged for it. It runs here and not as a command of its own
before pytest because the README's command reinstalls the package (pip always
reinstalls a local path, with new file times) and numba drops a cache whose
source file's time changed.
"""

import importlib
import os
import time
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent / "src"
_WARMED = []


def warm_kernels() -> float:
    """Run each kernel once on a small shape (both array flavours); returns seconds."""
    import numpy as np

    import fcgrasp
    from fcgrasp.closure.constraints import MaxOpening, constraint_terms
    from fcgrasp.shapes import ellipse
    from fcgrasp.tracking import fig7_motion, track
    from fcgrasp.tracking.carry import nearest_arc_length

    t0 = time.perf_counter()
    contour = fcgrasp.Contour.from_points(ellipse(3.0, 2.0).sample(64))
    fcgrasp.synthesize(contour, mu=0.364)
    fcgrasp.synthesize(contour, mu=0.364, max_opening=3.0, prefer_center=True)
    fcgrasp.brute_force(contour, mu=0.364, samples=16)
    frozen = np.array([0.1, 0.5])
    frozen.flags.writeable = False  # results hand out read-only arrays: another signature
    for s in (np.array([0.1, 0.5]), frozen):
        fcgrasp.contact_errors(contour, s)
        contour.evaluate(s)
    constraint_terms(contour, MaxOpening(3.0), [0.1, 0.5])
    nearest_arc_length(contour, [[3.5, 0.0]])
    motion = fig7_motion()
    track(motion, times=motion.times(3), mu=0.364)
    return time.perf_counter() - t0


def pytest_sessionstart(session):
    if os.environ.get("FCGRASP_WARM_KERNELS") == "1":
        _WARMED.append(warm_kernels())


def pytest_report_header(config):
    if _WARMED:
        return f"numba kernels compiled or loaded before the tests: {_WARMED[0]:.1f} s"
    return None


@pytest.hookimpl(tryfirst=True)
def pytest_collect_file(file_path, parent):
    if file_path.suffix != ".py" or file_path.name == "__main__.py":
        return None
    if not file_path.is_relative_to(SRC) or not parent.config.option.doctestmodules:
        return None
    parts = file_path.relative_to(SRC).with_suffix("").parts
    importlib.import_module(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return None
