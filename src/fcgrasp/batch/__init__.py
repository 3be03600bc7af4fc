"""Grasps for a whole data set: the per-item job, run over many items on Dask, resumably.

:func:`run` takes files, folders, globs or manifests (:mod:`fcgrasp.batch.items`), runs the
job of ``fcgrasp synth`` on each (:func:`fcgrasp.batch.job.grasp_item`) on a Dask cluster --
an existing ``client``, a ``LocalCluster`` of ``workers`` processes, or a plain loop in this
process -- and returns, or writes as Parquet, one row per item (:mod:`fcgrasp.batch.rows`).
Dask, pyarrow and fsspec load only when a batch runs.

The names are loaded on first use (PEP 562), so that ``fcgrasp synth``, which runs the
per-item job of :mod:`fcgrasp.batch.job`, does not load the batch engine.
"""

from ..lazy import lazy_names

__all__ = ["run", "BatchResult", "Item", "Settings", "expand_items", "grasp_item"]

#: Public name -> the module of this package that defines it.
_LAZY = {"run": "engine", "BatchResult": "engine", "Item": "items", "expand_items": "items",
         "Settings": "job", "grasp_item": "job"}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
