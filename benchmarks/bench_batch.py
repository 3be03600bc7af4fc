"""Items per second: a plain loop, ``batch --workers 1`` and ``--workers 2``, on 400 items.

Run:  python3 benchmarks/bench_batch.py [DATA_DIR] [--items N]

The items are the shared photos and silhouettes (DATA_DIR, default ../shared/data beside the
repository; not shipped): the 50 Cornell photos with their depth images and the Cornell
gripper, then a third of the rest cornell-crops photos with the crops' gripper (116), then MPEG-7
silhouettes with no gripper (234), 400 in all, given as one manifest (per-item depth and
gripper). The plain loop is :func:`fcgrasp.batch.grasp_item` in this process (no engine, no
Parquet), once on every core and once on one thread as a Dask worker runs it; the engine
rows time the work from the first task to the last part written (the
cluster's start-up, printed apart, is paid once per run). Kernels are warm in every case.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))


def manifest(data, n, path):
    cornell = sorted(f for f in os.listdir(os.path.join(data, "cornell")) if f.endswith("r.png"))
    crops = sorted(f for f in os.listdir(os.path.join(data, "cornell-crops"))
                   if f.endswith("r.png"))
    sil = sorted(os.listdir(os.path.join(data, "mpeg7")))
    rows = [(f"cornell/{f}", f"cornell/{f[:-5]}d.tiff", "cornell") for f in cornell]
    rest = n - len(rows)
    rows += [(f"cornell-crops/{f}", "", "cornell-crops") for f in crops[:rest // 3]]
    rows += [(f"mpeg7/{f}", "", "") for f in sil[:n - len(rows)]]
    with open(path, "w") as fh:
        fh.write("input,depth,gripper\n")
        for r in rows[:n]:
            fh.write(",".join(os.path.join(data, x) if x and "/" in x else x for x in r) + "\n")
    return len(rows[:n])


def _noop(x):
    return x


def task_cost(client, n=2000) -> float:
    """Seconds per task of the scheduler, client and worker for tasks that do nothing."""
    client.gather(client.map(_noop, range(50), pure=False))  # warm
    t0 = time.perf_counter()
    client.gather(client.map(_noop, range(n), pure=False))
    return (time.perf_counter() - t0) / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("data", nargs="?", default=os.path.join(HERE, "..", "..", "shared", "data"))
    ap.add_argument("--items", type=int, default=400)
    a = ap.parse_args()
    if not os.path.isdir(os.path.join(a.data, "mpeg7")):
        print(f"skipped: no shared data in {a.data}")
        return 0
    from fcgrasp.batch import Settings, expand_items, grasp_item, run
    from fcgrasp.batch.engine import local_client
    from fcgrasp.batch.job import warm_kernels

    tmp = tempfile.mkdtemp(prefix="bench-batch-")
    path = os.path.join(tmp, "items.csv")
    n = manifest(a.data, a.items, path)
    items = expand_items([path])
    settings = Settings()
    warm_kernels()

    def loop():
        t0 = time.perf_counter()
        for item in items:
            try:
                grasp_item(item.input, settings.with_item(gripper=item.gripper),
                           depth=item.depth)
            except ValueError:
                pass
        return n / (time.perf_counter() - t0)

    import numba

    all_cores = loop()
    # a Dask worker runs its tasks on one thread (threads_per_worker=1, and the nanny's
    # OMP_NUM_THREADS=1): the engine's cost is against the same loop on one thread; the
    # loop on every core (numba's parallel batches) is printed beside it
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        plain = loop()
    finally:
        numba.set_num_threads(threads)
    table = [(f"plain loop, {threads} threads", all_cores, 1, 0.0),
             ("plain loop, 1 thread", plain, 1, 0.0)]
    costs = []
    for workers in (1, 2):
        t1 = time.perf_counter()
        client = local_client(workers)
        try:
            start = time.perf_counter() - t1
            res = run([path], client=client, settings=settings,
                      out=os.path.join(tmp, f"w{workers}.parquet"))
            cost = task_cost(client)
        finally:
            client.close()
        table.append((f"batch --workers {workers}", res.computed / res.elapsed_s, workers,
                      start))
        costs.append(cost)
    print(f"{n} items ({a.data}); {os.cpu_count()} cores")
    print(f"{'run':28s} {'items/s':>8s} {'per worker':>10s} {'vs plain':>8s} {'start s':>7s}")
    for name, rate, w, start in table:
        print(f"{name:28s} {rate:8.2f} {rate / w:10.2f} {rate / plain:8.2f} {start:7.1f}")
    per_item = 1 / plain
    chunk = max(1, math.ceil(max(costs) / (0.05 * per_item)))
    print(f"scheduler cost per task (no-op tasks): {1e3 * costs[0]:.2f} ms (1 worker), "
          f"{1e3 * costs[1]:.2f} ms (2 workers); per item {1e3 * per_item:.0f} ms: a chunk "
          f"of {chunk} item(s) keeps the task cost under 5%")
    print(f"scaling 1 -> 2 workers: {table[3][1] / table[2][1]:.2f}x (target >= 1.8x); engine "
          f"cost at 1 worker against the loop on one thread: {1 - table[2][1] / plain:+.1%} "
          f"(target < 10%); 2 workers against the loop on every core: "
          f"{table[3][1] / all_cores:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
