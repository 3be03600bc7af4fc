"""``fcgrasp batch``: the grasp of every item of a data set, on Dask, into one Parquet file.

``fcgrasp batch INPUT... --out RESULTS.parquet [--jsonl PATH] [--scheduler ADDRESS |
--workers N]`` with the options of ``synth`` (mu, law, constraints, gripper,
``--depth-pattern``). INPUT: files, folders, globs or manifest CSVs, local or fsspec URLs
(:mod:`fcgrasp.batch.items`). Without ``--scheduler`` a ``LocalCluster`` of ``--workers``
processes (default: the cores) runs the items; with it, the cluster of that scheduler.
Each row is the grasp ``synth`` gives for that item (:mod:`fcgrasp.batch.rows`); the run is
resumable (:mod:`fcgrasp.batch.engine`). A bad item is a row with its error; a bad option,
an unreachable scheduler or an output that cannot be written exit 2 before any work. Exit 0
when every item gave a force-closure grasp, else 1.
"""

from __future__ import annotations

import json
import os

from .common import (EXIT_GRASP, EXIT_NO_GRASP, UsageError, check_outputs, json_text,
                     jsonl_output, positive_int)

__all__ = ["COMMANDS", "register", "run", "add_engine_options", "connect", "need_engine"]

COMMANDS = {"batch": "grasps for a whole data set, on Dask, into a Parquet file (resumable)"}


def add_engine_options(p) -> None:
    """``--scheduler`` and ``--workers`` (``batch`` and ``eval``)."""
    g = p.add_argument_group("engine (Dask)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler's cluster (tcp://host:8786)")
    g.add_argument("--workers", type=positive_int, metavar="N",
                   help="a local cluster of N worker processes (batch default: the cores)")


def register(p, _name: str = "batch") -> None:
    from .synth import register as register_synth

    register_synth(p, "synth")  # every synth option, then batch's own
    p.add_argument("--out", metavar="RESULTS.parquet", required=True,
                   help="the Parquet file of one row per item; its parts go to "
                   "RESULTS.parquet.parts (the resume ledger)")
    p.add_argument("--chunk-size", type=positive_int, metavar="K",
                   help="items per task (default: about four tasks per worker, at most 16)")
    p.add_argument("--no-resume", action="store_true",
                   help="redo the items the parts already hold")
    add_engine_options(p)
    p.set_defaults(handler=run, command_parser=p)


def connect(args):
    """``(client, own cluster)`` for ``--scheduler`` or ``--workers``, or ``(None, None)``.

    Raises
    ------
    UsageError
        Both given, or a scheduler that does not answer.
    """
    if args.scheduler is not None and args.workers is not None:
        raise UsageError("--workers: give either --scheduler or --workers, not both")
    if args.scheduler is None:
        return None, None
    need_engine("--scheduler")
    from distributed import Client

    try:
        return Client(args.scheduler, timeout="5s"), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise UsageError(f"--scheduler: cannot reach {args.scheduler!r} "
                         f"({type(exc).__name__})") from None


def need_engine(flag: str) -> None:
    """Exit 2 with one line when the ``batch`` extra (Dask, pyarrow, fsspec) is missing."""
    import importlib.util

    for module in ("distributed", "pyarrow", "fsspec"):
        if importlib.util.find_spec(module) is None:
            raise UsageError(f"{flag}: needs {module}; install the batch extra "
                             "(python3 -m pip install 'fcgrasp[batch]')")


def _check(args):
    from .synth import check_common_options

    need_engine("batch")
    if getattr(args, "fingers", 2) != 2:
        raise UsageError("--fingers: batch finds two-finger grasps (synth --fingers N for more)")
    for flag, value in (("--json", args.json), ("--plot", args.plot), ("--depth", args.depth)):
        if value is not None:
            raise UsageError(f"{flag}: not for batch (rows go to --out and --jsonl"
                             + ("; depth images: --depth-pattern or a manifest's depth column)"
                                if flag == "--depth" else ")"))
    check_common_options(args)


def _items(args):
    from ..batch.items import expand_items, is_url
    from .synth import _pattern_depth

    pattern = args.depth_pattern
    try:
        items = expand_items(args.input, depth_for=None if pattern is None else
                             (lambda path: _pattern_depth(path, pattern)))
    except ValueError as exc:
        msg = str(exc)
        raise UsageError("INPUT" + msg[len("input"):] if msg.startswith("input:") else msg) \
            from None
    local = [i.input for i in items if not is_url(i.input)]
    return items, local + [i.depth for i in items if i.depth and not is_url(i.depth)]


def _progress(args, total):
    from ..io.progress import Progress
    from .synth import _show_progress

    bar = Progress(total, enabled=_show_progress(args.progress, total), label="batch",
                   unit="items")
    errors = [0]

    def update(n, rows):
        errors[0] += sum(r["status"] == "error" for r in rows)
        bar.update(n, note=f"{errors[0]} errors")
    return bar, update


def _write_jsonl(path, table) -> None:
    with jsonl_output(path) as out:
        for row in table.to_pylist():
            if row["status"] == "error":
                line = {"input": row["input"], "status": "error", "error": row["error"]}
            else:
                line = {"input": row["input"], **json.loads(row["json"]), "compile_ms": 0.0}
            out.write(json_text(line) + "\n")


def _check_out(args, sources) -> None:
    """``--out`` (a local file, a ``file://`` or an fsspec URL) and ``--jsonl``, before any
    work: a URL's filesystem must load and take the parts folder."""
    from ..batch.items import is_url
    from ..batch.store import Store

    out = args.out
    local = out[len("file://"):] if out.startswith("file://") else out
    remote = is_url(local)
    check_outputs([("--out", None if remote else local,
                    {"stdout": False, "suffixes": (".parquet",)}),
                   ("--jsonl", args.jsonl, {})], inputs=sources)
    if remote and os.path.splitext(local)[1].lower() not in (".parquet", ""):
        raise UsageError(f"--out: expected a file ending in .parquet, got {out!r}")
    parts = local + ".parts"
    if not remote and os.path.exists(parts) and not os.path.isdir(parts):
        raise UsageError(f"--out: {parts!r} (its parts folder) exists and is not a folder")
    try:
        store = Store(out)
        if remote:  # a local folder was checked above
            store.prepare()
    except ValueError as exc:
        raise UsageError("--out" + str(exc)[len("out"):]) from None


def run(args) -> int:
    from .gripper import gripper_from_args
    from .jobs import settings_from_args
    from .synth import check_synthesis_options, constraints_from_args

    _check(args)
    gripper = gripper_from_args(args)
    constraints = constraints_from_args(args, gripper=gripper)
    check_synthesis_options(args, constraints)
    settings = settings_from_args(args, constraints, gripper)
    items, sources = _items(args)
    _check_out(args, sources)
    client, _ = connect(args)
    workers = None if client is not None else (args.workers or os.cpu_count() or 1)
    from ..batch import run as run_batch

    bar, update = _progress(args, len(items))
    try:
        result = run_batch(items, client=client, workers=workers, out=args.out,
                           settings=settings, chunk_size=args.chunk_size, progress=update,
                           resume=not args.no_resume)
    finally:
        bar.close()
        if client is not None:
            client.close()
    if args.jsonl is not None:
        _write_jsonl(args.jsonl, result.table)
    s = result.summary()
    if args.jsonl != "-":
        print(f"{s['items']} items ({s['computed']} run, {s['skipped']} done before): "
              f"{s['success_rate']:.1%} processed, {s['force_closure_rate']:.1%} force closure, "
              f"{s['errors']} errors; {1e3 * s['time_per_item_s']:.1f} ms per item, "
              f"{s['items_per_s']:.1f} items/s on {s['workers']} worker(s) "
              f"({s['items_per_s_per_worker']:.1f} per worker); out: {args.out}")
    fc = sum(bool(v) for v in result.table.column("force_closure").to_pylist())
    return EXIT_GRASP if fc == s["items"] else EXIT_NO_GRASP
