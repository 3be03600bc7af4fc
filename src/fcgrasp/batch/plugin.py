"""The Dask worker plugin of a batch: each worker loads the compiled kernels once.

Registered by :func:`fcgrasp.batch.run` on the client's workers; a worker that joins later
(one that replaces a dead worker) runs it too, before its first task.
"""

from __future__ import annotations

from distributed import WorkerPlugin

__all__ = ["KernelWarmup"]


class KernelWarmup(WorkerPlugin):
    """Load (or compile) the kernels when a worker starts, not on its first item."""

    name = "fcgrasp-kernels"

    def setup(self, worker):
        import gc

        from .job import warm_kernels

        warm_kernels()
        from ..images import pipeline  # noqa: F401  (the image stack, imported once here)

        # what the worker holds now (its modules, Dask's own state) stays: frozen, the
        # collector no longer walks it on every collection (as fcgrasp's command line does)
        gc.freeze()
