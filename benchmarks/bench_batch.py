"""Items per second: a plain loop, ``batch --workers 1`` and ``--workers 2``, on 400 items.

Run:  python3 benchmarks/bench_batch.py [DATA_DIR] [--items N] [--repeat R] [--no-ablation]
                                        [--all-cores]

The items are the shared photos and silhouettes (DATA_DIR, default ../shared/data beside the
repository; not shipped): the 50 Cornell photos with their depth images and the Cornell
gripper, then a third of the rest cornell-crops photos with the crops' gripper (116), then MPEG-7
silhouettes with no gripper (234), 400 in all, given as one manifest (per-item depth and
gripper).

The plain loop runs the engine's per-item job (:func:`fcgrasp.batch.engine.run_chunk`: the
grasp, its ``synth --json`` payload and its row) item by item in this process, with no Dask
and no Parquet, on one thread as a worker does: numba on one thread, and OpenMP, MKL and
OpenBLAS on one thread as Dask's nanny sets them for its workers (set here before numpy
loads; OpenBLAS's second thread would otherwise spin on the other core after every call).
"grasp only" is the loop without the payload and row (what an earlier version of this bench
timed). The engine rows time the work from the first task to the last part written (the
cluster's start-up, printed apart, is paid once per run). Kernels are warm in every case.

The machine is shared: each repeat runs every row once, in turn, and the table gives the
median and the range over repeats; ratios are taken within a repeat. ``job CPU`` is the CPU
time of one item's job on the thread that runs it (the rows' ``cpu_s``): it does not grow
with the machine's load as wall time does, so it shows whether a worker does the job slower.
The ablation rows run one worker without one of the changes a batch's workers get
(:data:`fcgrasp.batch.cluster.WORKER_TUNING`), and with none (Dask's defaults): what each
saves.
"""

from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ[_name] = "1"   # before numpy loads: the environment of a Dask worker

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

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


def _cpu():
    return time.process_time()


def _threads():
    """``{thread id: (s on a CPU, s waiting for a CPU)}`` of this process (Linux)."""
    out = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{tid}/schedstat") as fh:
                on, wait, _ = fh.read().split()
        except OSError:
            continue
        out[tid] = (int(on) * 1e-9, int(wait) * 1e-9)
    return out


def _waited(before, after) -> float:
    """Seconds the busiest thread (the one that ran the jobs) waited for a CPU."""
    deltas = [(a[0] - before.get(t, (0, 0))[0], a[1] - before.get(t, (0, 0))[1])
              for t, a in after.items()]
    return max(deltas)[1] if deltas else 0.0


def task_cost(client, n=2000):
    """Per task that does nothing: ``(wall s, CPU s of this process -- the client and the
    scheduler --, CPU s of the workers)``."""
    client.gather(client.map(_noop, range(50), pure=False))  # warm
    w0, c0, k0 = time.perf_counter(), time.process_time(), sum(client.run(_cpu).values())
    client.gather(client.map(_noop, range(n), pure=False))
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return wall / n, cpu / n, (sum(client.run(_cpu).values()) - k0) / n


class Bench:
    """The runs of one repeat, each giving ``(items/s, job CPU s per item, start-up s)``."""

    def __init__(self, path, n, tmp):
        from fcgrasp.batch import Settings, expand_items
        from fcgrasp.batch.engine import item_key

        self.path, self.n, self.tmp = path, n, tmp
        self.settings = Settings()
        self.items = expand_items([path])
        self.keyed = [(i, *item_key(i, self.settings)) for i in self.items]
        self.count = 0
        self.costs = {}

    def loop(self, threads):
        import numba

        from fcgrasp.batch.engine import run_chunk

        before = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            t0, s0 = time.perf_counter(), _threads()
            rows = [row for k in self.keyed for row in run_chunk([k], self.settings)]
            elapsed, waited = time.perf_counter() - t0, _waited(s0, _threads())
        finally:
            numba.set_num_threads(before)
        return (self.n / elapsed, sum(r["cpu_s"] for r in rows) / self.n, 0.0,
                self.n / (elapsed - waited))

    def grasp_only(self):
        import numba

        from fcgrasp.batch import grasp_item

        before = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            t0, s0 = time.perf_counter(), _threads()
            for item in self.items:
                try:
                    grasp_item(item.input, self.settings.with_item(gripper=item.gripper),
                               depth=item.depth)
                except ValueError:
                    pass
            elapsed, waited = time.perf_counter() - t0, _waited(s0, _threads())
        finally:
            numba.set_num_threads(before)
        return self.n / elapsed, float("nan"), 0.0, self.n / (elapsed - waited)

    def engine(self, workers, tuning, cost=False):
        from fcgrasp.batch import run
        from fcgrasp.batch.cluster import local_client

        self.count += 1
        t1 = time.perf_counter()
        client = local_client(workers, tuning=tuning)
        try:
            start = time.perf_counter() - t1
            s0 = client.run(_threads)
            res = run([self.path], client=client, settings=self.settings,
                      out=os.path.join(self.tmp, f"run{self.count}.parquet"))
            s1 = client.run(_threads)
            waited = statistics.mean(_waited(s0[w], s1[w]) for w in s1 if w in s0)
            if cost:
                self.costs.setdefault(workers, []).append(task_cost(client))
        finally:
            client.close()
        cpu = [c for c in res.table.column("cpu_s").to_pylist() if c is not None]
        return (res.computed / res.elapsed_s, sum(cpu) / len(cpu), start,
                res.computed / (res.elapsed_s - waited))


def _rows(tuning_all, all_cores):
    rows = [("plain loop, 1 thread", lambda b: b.loop(1)),
            ("plain loop, grasp only", lambda b: b.grasp_only())]
    if all_cores:
        rows.append(("plain loop, numba on all cores", lambda b: b.loop(os.cpu_count() or 1)))
    return rows + [("batch --workers 1", lambda b: b.engine(1, tuning_all, cost=True)),
                   ("batch --workers 2", lambda b: b.engine(2, tuning_all, cost=True))]


def _ablations(tuning_all):
    out = [(f"--workers 1 without {fix}",
            (lambda t: lambda b: b.engine(1, t))(tuple(x for x in tuning_all if x != fix)))
           for fix in tuning_all]
    out.append(("--workers 1, Dask's defaults", lambda b: b.engine(1, ())))
    return out


def _span(values, fmt):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return "-"
    med = statistics.median(values)
    if len(values) == 1:
        return format(med, fmt)
    return f"{format(med, fmt)} ({format(min(values), fmt)} to {format(max(values), fmt)})"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("data", nargs="?", default=os.path.join(HERE, "..", "..", "shared", "data"))
    ap.add_argument("--items", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--no-ablation", action="store_true")
    ap.add_argument("--all-cores", action="store_true",
                    help="also the loop with numba on every core")
    a = ap.parse_args()
    if not os.path.isdir(os.path.join(a.data, "mpeg7")):
        print(f"skipped: no shared data in {a.data}")
        return 0
    from fcgrasp.batch.cluster import WORKER_TUNING
    from fcgrasp.batch.job import warm_kernels

    tmp = tempfile.mkdtemp(prefix="bench-batch-")
    path = os.path.join(tmp, "items.csv")
    n = manifest(a.data, a.items, path)
    bench = Bench(path, n, tmp)
    warm_kernels()
    rows = _rows(WORKER_TUNING, a.all_cores) + ([] if a.no_ablation else _ablations(WORKER_TUNING))
    results = {name: [] for name, _ in rows}
    for r in range(a.repeat):
        for name, job in rows:
            load = os.getloadavg()[0]
            results[name].append(job(bench))
            rate, cpu, _, free = results[name][-1]
            print(f"  repeat {r + 1}: {name:34s} {rate:6.2f} items/s ({free:6.2f} not waiting "
                  f"for a CPU), job CPU {1e3 * cpu:5.1f} ms/item (load {load:.1f})", flush=True)
        report(a, n, rows, results, bench.costs, r + 1)  # after each repeat: stop any time
    return 0


WALL, CPU, START, FREE = range(4)
PLAIN, W1, W2 = "plain loop, 1 thread", "batch --workers 1", "batch --workers 2"


def report(a, n, rows, results, costs, done):
    """The table, the task cost and chunk size, what each fix saves, and the targets."""
    from fcgrasp.batch.cluster import WORKER_TUNING

    def ratio(name, base=PLAIN, k=WALL):
        return [x[k] / y[k] for x, y in zip(results[name][:done], results[base][:done])]

    def pct(values):
        return _span([100 * v for v in values], "+.1f")

    print(f"\n{n} items ({a.data}); {os.cpu_count()} cores; {done} repeat(s): median "
          "(min-max). 'free': the rate without the time the job's thread waited for a CPU "
          "(what an idle machine would give)")
    print(f"{'run':34s} {'items/s':>22s} {'vs loop':>19s} {'free items/s':>22s} "
          f"{'vs loop':>19s} {'job CPU ms':>20s} {'start s':>16s}")
    for name, _ in rows:
        rs = results[name]
        print(f"{name:34s} {_span([x[WALL] for x in rs], '.2f'):>22s} "
              f"{_span(ratio(name), '.2f'):>19s} {_span([x[FREE] for x in rs], '.2f'):>22s} "
              f"{_span(ratio(name, k=FREE), '.2f'):>19s} "
              f"{_span([1e3 * x[CPU] for x in rs], '.1f'):>20s} "
              f"{_span([x[START] for x in rs], '.1f'):>16s}")
    per_item = 1 / statistics.median(x[FREE] for x in results[PLAIN])
    cost = {w: [statistics.median(c[k] for c in cs) for k in range(3)]
            for w, cs in costs.items()}
    for w, (wall, here, workers) in sorted(cost.items()):
        print(f"task cost ({w} worker(s), no-op tasks): {1e3 * wall:.2f} ms wall per task; "
              f"CPU per task {1e3 * here:.2f} ms in the client and scheduler, "
              f"{1e3 * workers:.2f} ms in the workers")
    worst = max(c[0] for c in cost.values())
    chunk = max(1, math.ceil(worst / (0.05 * per_item)))
    print(f"per item {1e3 * per_item:.0f} ms on one core ({1 / per_item:.2f} items/s per "
          f"core, free): a chunk of {chunk} item(s) keeps the task cost under 5%")
    for k, label in ((WALL, "wall"), (FREE, "free")):
        payload = [1 - x for x in ratio(PLAIN, "plain loop, grasp only", k)]
        print(f"[{label}] the payload and row (epsilon, JSON) take {pct(payload)}% of the "
              "loop's time")
        if not a.no_ablation:
            for fix in WORKER_TUNING:
                saved = [x - 1 for x in ratio(W1, f"--workers 1 without {fix}", k)]
                print(f"[{label}] fix {fix:14s}: --workers 1 is {pct(saved)}% faster with it")
            saved = [x - 1 for x in ratio(W1, "--workers 1, Dask's defaults", k)]
            print(f"[{label}] all fixes          : {pct(saved)}% against Dask's defaults")
        scaling = ratio(W2, W1, k)
        engine = [1 - x for x in ratio(W1, k=k)]
        print(f"[{label}] scaling 1 -> 2 workers: {_span(scaling, '.2f')}x (target >= 1.8x: "
              f"{'met' if statistics.median(scaling) >= 1.8 else 'not met'})")
        print(f"[{label}] engine cost at 1 worker against the loop on one thread: "
              f"{pct(engine)}% (target < 10%: "
              f"{'met' if statistics.median(engine) < 0.10 else 'not met'})")
        if a.all_cores:
            print(f"[{label}] 2 workers against the loop with numba on all cores: "
                  f"{_span(ratio(W2, 'plain loop, numba on all cores', k), '.2f')}x")


if __name__ == "__main__":
    sys.exit(main())
