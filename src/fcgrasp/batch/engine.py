"""Run the per-item job over many items on Dask, resumably: :func:`run`.

Items go to the workers in chunks (one task each); as each chunk finishes, the client writes
its rows as one Parquet part, whole, in the folder ``OUT.parts/`` beside the output (a local
file or an fsspec URL: :mod:`fcgrasp.batch.store`). Each row carries its item's key: a hash
of the input, its depth, ROI and gripper and of the run's settings
(:func:`fcgrasp.batch.job.settings_hash`).
A run first reads the keys of the parts already there and skips those items, so a run that
was stopped (Ctrl-C, a lost client, a killed job) goes on where it stopped, losing at most
the chunks in flight. Dask reruns the tasks of a worker that died; a chunk's result reaches
the client once, and the final table keeps one row per key, so nothing is lost or written
twice. At the end the rows of this run's items, in input order, are written whole to
``OUT``; the parts stay as the run's ledger (delete ``OUT.parts`` to start afresh).

Each worker loads the compiled kernels once, when it starts
(:class:`fcgrasp.batch.plugin.KernelWarmup`), not per item; a local cluster's workers are
set up to run the job as fast as a plain loop does (:mod:`fcgrasp.batch.cluster`); a chunk
holds enough items that the scheduler's cost per task (about a millisecond) stays small
against the work.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
from dataclasses import dataclass

from .cluster import local_client
from .items import Item, expand_items
from .job import Settings, settings_hash
from .local import fetch_local
from .rows import ERROR, error_row, grasp_row
from .store import Store, parts_folder, table_of

__all__ = ["run", "BatchResult", "run_chunk", "item_key",
           "parts_folder", "default_chunk_size", "map_ordered", "local_client"]


def item_key(item: Item, settings: Settings) -> tuple[str, str]:
    """``(key, settings hash)`` of an item: equal inputs and settings, equal key."""
    s = settings.with_item(roi=item.roi, gripper=item.gripper)
    h = settings_hash(s)
    text = "\0".join([item.input, item.depth or "", h, item.error or ""])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:24], h


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def run_chunk(chunk, settings: Settings) -> list:
    """The rows of ``chunk``, a list of ``(item, key, settings hash)`` (run on a worker).

    Every item gives a row: one that cannot be read, fitted or grasped gives its error.
    A row's ``cpu_s`` is the CPU time of its whole job on this thread (reading to row).
    """
    worker = _worker_name()
    rows = []
    for item, key, h in chunk:
        c0 = time.thread_time()
        row = _item_row(item, key, h, settings, worker)
        row["cpu_s"] = time.thread_time() - c0
        rows.append(row)
    return rows


def _item_row(item, key, h, settings, worker) -> dict:
    from .job import grasp_item, item_payload

    if item.error is not None:
        return error_row(item, key, h, item.error, worker=worker)
    s = settings.with_item(roi=item.roi, gripper=item.gripper)
    t0 = time.perf_counter()
    try:
        with fetch_local(item.input, item.depth) as (path, depth):
            done = grasp_item(path, s, depth=depth)
        payload = item_payload(done.grasp, done.traced, s.scale, gripper=s.gripper)
        payload.pop("compile_ms")
        return grasp_row(item, key, h, payload, load_s=done.load_s, synth_s=done.synth_s,
                         worker=worker)
    except (ValueError, OSError) as exc:
        msg = str(exc) if isinstance(exc, ValueError) else \
            f"{exc.strerror or exc}: {exc.filename or item.input}"
        return error_row(item, key, h, msg, load_s=time.perf_counter() - t0, worker=worker)
    except Exception as exc:  # a bug on one item must not end the run: its row says it
        return error_row(item, key, h, f"{type(exc).__name__}: {exc}",
                         load_s=time.perf_counter() - t0, worker=worker)


@dataclass(frozen=True)
class BatchResult:
    """What a batch did.

    Attributes
    ----------
    table : pyarrow.Table
        One row per item, in input order (:mod:`fcgrasp.batch.rows`).
    computed, skipped : int
        Items worked on by this run, and found done by an earlier one.
    elapsed_s : float
        Wall time of the work (from the first task to the last row).
    workers : int
    out : str or None
    """

    table: object
    computed: int
    skipped: int
    elapsed_s: float
    workers: int
    out: str | None = None

    def to_pandas(self):
        """The rows as a ``pandas.DataFrame`` (needs pandas)."""
        return self.table.to_pandas()

    def summary(self) -> dict:
        """Success rate, force-closure rate, time per item, items per second per worker."""
        col = self.table.column
        n = self.table.num_rows
        status = col("status").to_pylist()
        fc = sum(bool(v) for v in col("force_closure").to_pylist())
        errors = sum(s == ERROR for s in status)
        times = [t for t, s in zip(col("total_s").to_pylist(), status) if s != ERROR and t]
        rate = self.computed / self.elapsed_s if self.elapsed_s > 0 else float("nan")
        return {"items": n, "computed": self.computed, "skipped": self.skipped,
                "errors": errors, "success_rate": (n - errors) / n if n else float("nan"),
                "force_closure_rate": fc / n if n else float("nan"),
                "time_per_item_s": sum(times) / len(times) if times else float("nan"),
                "items_per_s": rate, "workers": self.workers,
                "items_per_s_per_worker": rate / max(1, self.workers),
                "elapsed_s": self.elapsed_s}


def default_chunk_size(todo: int, workers: int) -> int:
    """About four chunks per worker, from 1 to 16 items each: few enough tasks that their
    scheduling is cheap, enough that the workers finish together and a stopped run loses
    little."""
    return max(1, min(16, math.ceil(todo / (4 * max(1, workers)))))


def _chunks(todo, size):
    return [todo[i:i + size] for i in range(0, len(todo), size)]


def _lost(chunk, exc) -> list:
    """Rows for a chunk whose task failed as a whole (its workers kept dying on it)."""
    return [error_row(item, key, h, f"the worker died on this chunk ({type(exc).__name__})")
            for item, key, h in chunk]


def _on_dask(client, chunks, settings, sink, bar):
    from distributed import as_completed

    futures = {}
    for chunk in chunks:
        name = "fcgrasp-chunk-" + hashlib.sha256(
            "\0".join(k for _, k, _ in chunk).encode()).hexdigest()[:20]
        futures[client.submit(run_chunk, chunk, settings, key=name, pure=False)] = chunk
    try:
        for future in as_completed(list(futures)):
            chunk = futures[future]
            try:
                rows = future.result()
            except Exception as exc:  # KilledWorker: each of its workers died on it
                rows = _lost(chunk, exc)
            sink(rows)
            bar(len(rows), rows)
            future.release()
    finally:
        client.cancel([f for f in futures if not f.done()])


def _apply(function, chunk) -> list:
    return [function(x) for x in chunk]


def map_ordered(client, function, values, done=None, *, chunk_size: int | None = None) -> list:
    """``[function(v) for v in values]`` on the ``client``'s workers, in chunks, in order;
    ``done(n)`` as each chunk comes back (the evaluations' runner, see
    :func:`fcgrasp.evaluation.evaluate_cornell`)."""
    from distributed import as_completed

    from .plugin import ensure_warm

    values = list(values)
    ensure_warm(client)
    n_workers = max(1, len(client.scheduler_info().get("workers", {})))
    chunks = _chunks(values, chunk_size or default_chunk_size(len(values), n_workers))
    futures = {client.submit(_apply, function, c, pure=False): k for k, c in enumerate(chunks)}
    out = [None] * len(chunks)
    for future in as_completed(list(futures)):
        out[futures[future]] = future.result()
        if done is not None:
            done(len(out[futures[future]]))
    return [x for chunk in out for x in chunk]


def run(items, *, client=None, workers: int | None = None, out=None, settings=None,
        chunk_size: int | None = None, progress=None, resume: bool = True,
        **options) -> BatchResult:
    """Find the grasp of every item (as ``fcgrasp synth`` would), on Dask or in this process.

    Parameters
    ----------
    items : sequence of str or Item
        Files, folders, globs, manifests (:func:`fcgrasp.batch.items.expand_items`).
    client : distributed.Client, optional
        Run on this Dask cluster (its workers need fcgrasp and the inputs' files).
    workers : int, optional
        Without a ``client``: a ``LocalCluster`` of this many worker processes; neither:
        a plain loop in this process.
    out : str or path-like, optional
        The Parquet file; its parts (``OUT.parts``) make the run resumable.
    settings : Settings, optional
        The synthesis options; or give them as keyword ``options`` (``mu=0.5``, ...).
    chunk_size : int, optional
        Items per task (default :func:`default_chunk_size`).
    progress : callable, optional
        ``progress(n, rows)`` after each chunk (the command line's progress line).
    resume : bool
        Skip the items whose rows are in ``OUT.parts`` already.

    Returns
    -------
    BatchResult
    """
    from .. import checks

    if settings is None:
        settings = Settings(**options)
    elif options:
        raise ValueError(f"{sorted(options)[0]}: give either settings or options, not both")
    checks.instance(settings, "settings", Settings)
    if workers is not None:
        workers = checks.integer(workers, "workers", low=1)
    if chunk_size is not None:
        chunk_size = checks.integer(chunk_size, "chunk_size", low=1)
    keyed = [(item, *item_key(item, settings)) for item in expand_items(items)]
    store = None if out is None else Store(out)
    if store is not None:
        store.prepare()
    done = store.done_keys() if store is not None and resume else set()
    todo = [k for k in keyed if k[1] not in done]
    fresh = []

    def sink(rows):
        if store is not None:
            store.write_part(rows)
        else:
            fresh.extend(rows)

    bar = progress if progress is not None else (lambda n, rows: None)
    own = None
    n_workers = 1
    t0 = time.perf_counter()
    try:
        if client is None and workers is not None and todo:
            client = own = local_client(workers)
        if client is not None and todo:
            from .plugin import ensure_warm

            ensure_warm(client)
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            size = chunk_size or default_chunk_size(len(todo), n_workers)
            t0 = time.perf_counter()
            _on_dask(client, _chunks(todo, size), settings, sink, bar)
        else:
            t0 = time.perf_counter()
            for chunk in _chunks(todo, chunk_size or 1):
                rows = run_chunk(chunk, settings)
                sink(rows)
                bar(len(rows), rows)
        elapsed = time.perf_counter() - t0
    finally:
        if own is not None:
            own.close()
    keys = [k for _, k, _ in keyed]
    table = table_of(keys, fresh) if store is None else store.collect(keys, fresh)
    if store is not None:
        store.write_table(table)
    return BatchResult(table=table, computed=len(todo), skipped=len(keyed) - len(todo),
                       elapsed_s=elapsed, workers=n_workers,
                       out=None if out is None else os.fspath(out))
