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
        from .job import warm_kernels

        warm_kernels()
