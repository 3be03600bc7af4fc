"""The local cluster of a batch: worker processes that run the per-item job as fast as a
plain loop in one process does (:func:`local_client`).

A Dask worker differs from a plain Python process in ways that cost the job time; each
change below is one of :data:`WORKER_TUNING`, and ``benchmarks/bench_batch.py`` measures
what each saves by running one worker without it (400 items, 3 repeats on a shared 2-core
machine, the rate without the time the job's thread waited for a CPU):

``"malloc-trim"``
    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (to hand memory back
    to the system): every image-sized array freed is then unmapped and the next one faulted
    in again. Dropped: glibc's own default (128 KiB, raised as large blocks are freed) is
    what the plain loop runs with. Saves 21% (19-30%); the job's CPU time per item goes from
    87 to 71 ms.
``"kernel-threads"``
    The nanny limits OpenMP, MKL and OpenBLAS to one thread per worker process, but not the
    compiled kernels, whose parallel loops (the multi-start's batches) would start one thread
    per core in every worker: one per worker thread
    (:data:`fcgrasp._kernels.THREADS_VARIABLE`; ``docs/conventions.md``). This is against
    oversubscription when each core has its worker; one worker alone on two cores was 4-13%
    faster without it (its kernels then use the idle core).
``"profiler"``
    Every 10 ms a worker's event loop takes the GIL from the task to sample its stack (for
    the dashboard's profile page, which a batch does not use): off. Measured: no saving
    (one worker without it was 5-14% faster, in runs that came after the tuned one).
``"gc-freeze"``
    After the kernels are warm, what the worker holds (its modules, Dask's state) is frozen
    (:func:`gc.freeze`), so that the collector does not walk it on every collection
    (:class:`fcgrasp.batch.plugin.KernelWarmup`). Measured: no saving (without it 5-12%
    faster, in runs that came after the tuned one).

With all four a worker runs the job at 0.95 (0.92-0.97) of the plain loop's rate; with
Dask's defaults at 0.75 (2 repeats).

A cluster the user brings (``--scheduler``) is theirs: its workers get the warm kernels and
the frozen heap (the plugin); the rest is how its workers are started (the kernels' threads
variable in their environment, ``distributed.worker.profile.enabled: false`` in their Dask
config).
"""

from __future__ import annotations

import os

from .._kernels import THREADS_VARIABLE

__all__ = ["WORKER_TUNING", "local_client", "worker_config"]

#: The changes from Dask's defaults that a batch's local workers get (see the module).
WORKER_TUNING = ("malloc-trim", "kernel-threads", "profiler", "gc-freeze")


def worker_config(tuning=WORKER_TUNING) -> dict:
    """The Dask configuration (``dask.config.set`` keys) of local workers with ``tuning``."""
    import dask

    unknown = sorted(set(tuning) - set(WORKER_TUNING))
    if unknown:
        raise ValueError(f"tuning: unknown {unknown[0]!r}; expected some of {WORKER_TUNING}")
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ"))
    if "malloc-trim" in tuning:
        environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    if "kernel-threads" in tuning:
        environ[THREADS_VARIABLE] = "1"
    config = {"distributed.nanny.pre-spawn-environ": environ}
    if "profiler" in tuning:
        config["distributed.worker.profile.enabled"] = False
    return config


def local_client(workers: int, *, tuning=WORKER_TUNING):
    """A ``Client`` on a new ``LocalCluster`` of ``workers`` processes (one thread each),
    with the kernels warm on each (:class:`~fcgrasp.batch.plugin.KernelWarmup`); closing
    the client closes the cluster.

    Parameters
    ----------
    workers : int
    tuning : sequence of str
        Which of :data:`WORKER_TUNING` to apply (all by default; fewer only to measure them).
    """
    import logging

    import dask
    from distributed import Client

    from .plugin import KernelWarmup

    config = worker_config(tuning)
    # the nanny writes its pre-spawn environment into this process's os.environ for good,
    # and a variable already there overrides the configuration: then a cluster started
    # after another would inherit the other's MALLOC_TRIM_THRESHOLD_ or kernel threads
    saved = dict(os.environ)
    if "malloc-trim" in tuning:
        os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    try:
        with dask.config.set(config):
            client = Client(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.ERROR)
    finally:
        os.environ.clear()
        os.environ.update(saved)
        if "malloc-trim" in tuning:  # nor does a worker the nanny starts again
            os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    try:
        client.wait_for_workers(workers, timeout=120)
        client.register_plugin(KernelWarmup(freeze="gc-freeze" in tuning),
                               name=KernelWarmup.name)
    except BaseException:
        client.close()
        raise
    return client
