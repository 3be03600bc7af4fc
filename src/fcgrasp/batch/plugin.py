"""The Dask worker plugin of a batch: each worker loads the compiled kernels once.

Registered on the client's workers before a batch (:func:`ensure_warm`); a worker that
joins later (one that replaces a dead worker) runs it too, before its first task.
"""

from __future__ import annotations

from distributed import WorkerPlugin

__all__ = ["KernelWarmup", "ensure_warm"]


class KernelWarmup(WorkerPlugin):
    """Load (or compile) the kernels when a worker starts, not on its first item.

    Parameters
    ----------
    freeze : bool
        Then freeze what the worker holds (:func:`gc.freeze`): the collector no longer
        walks it on every collection, as fcgrasp's command line does.
    """

    name = "fcgrasp-kernels"

    def __init__(self, freeze: bool = True):
        self.freeze = bool(freeze)

    def setup(self, worker):
        import gc

        from .job import warm_kernels

        warm_kernels()
        from ..images import pipeline  # noqa: F401  (the image stack, imported once here)

        if self.freeze:
            gc.freeze()


def _has_plugin(dask_worker) -> bool:
    return KernelWarmup.name in dask_worker.plugins


def ensure_warm(client) -> None:
    """Register :class:`KernelWarmup` on the ``client``'s cluster unless each worker has it
    (a :func:`fcgrasp.batch.cluster.local_client` registers its own)."""
    have = client.run(_has_plugin)
    if not have or not all(have.values()):
        client.register_plugin(KernelWarmup(), name=KernelWarmup.name)
