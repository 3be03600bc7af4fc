"""The first run compiles the kernels: say so before it starts, and keep it out of the timings.

The check is :func:`fcgrasp._kernels.cache.cold_kernels`; this module prints the
one line. The grasp's own time is then measured again on the compiled kernels
(see :mod:`fcgrasp.cli.synth`) and the difference reported as ``compile_ms``.
Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import sys

from .._kernels.cache import cold_kernels

__all__ = ["compile_notice"]


def compile_notice(command: str, stream=None) -> bool:
    """Print one line on ``stream`` (standard error) if ``command`` is about to compile kernels.

    Returns
    -------
    bool
        Whether it will compile (the kernels' cache is cold).
    """
    cold = cold_kernels(command)
    if cold:
        stream = sys.stderr if stream is None else stream
        print("fcgrasp: compiling the kernels for their first run (20 s to a few minutes, once; "
              "later runs load them from the cache)", file=stream, flush=True)
    return bool(cold)
