"""Grasps for a whole data set: the per-item job, run over many items on Dask, resumably.

:func:`run` takes files, folders, globs or manifests (:mod:`fcgrasp.batch.items`), runs the
job of ``fcgrasp synth`` on each (:func:`fcgrasp.batch.job.grasp_item`) on a Dask cluster --
an existing ``client``, a ``LocalCluster`` of ``workers`` processes, or a plain loop in this
process -- and returns, or writes as Parquet, one row per item (:mod:`fcgrasp.batch.rows`).
Dask, pyarrow and fsspec load only when a batch runs.
"""

from .engine import BatchResult, run
from .items import Item, expand_items
from .job import Settings, grasp_item

__all__ = ["run", "BatchResult", "Item", "Settings", "expand_items", "grasp_item"]
