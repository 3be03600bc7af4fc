"""``fcgrasp eval cornell DIR`` and ``fcgrasp eval silhouettes DIR``.

``--json`` and ``--figures`` are written whole: the figures go to a hidden folder
beside ``--figures`` and move into it only when the whole run succeeded.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import tempfile

from .common import (UsageError, add_segmentation_options, check_folder_output, check_outputs,
                     number, write_json)
from .gripper import add_gripper_options, gripper_from_args

__all__ = ["COMMANDS", "register", "run"]

COMMANDS = {"eval": "evaluate the pipeline on a folder of real images"}


def register(ev, _name: str = "eval") -> None:
    ev.add_argument("dataset", choices=["cornell", "silhouettes"],
                    help="cornell: photos scored against labelled grasp rectangles; "
                    "silhouettes: the fraction with a force-closure grasp")
    ev.add_argument("folder", metavar="DIR")
    ev.add_argument("--mu", type=number, default=0.364, help="friction coefficient")
    ev.add_argument("--max-opening", type=number, metavar="PX",
                    help="cornell: the gripper's widest opening in pixels (with --jaw; default: "
                    "the cornell gripper's, 100)")
    add_gripper_options(ev, prefix="cornell (default: cornell, 100 px opening, 20 px jaws, "
                        "8 px clearance): ")
    ev.add_argument("--no-depth", action="store_true",
                    help="cornell: ignore the depth images (pcdNNNNd.tiff); by default they "
                    "are used where present")
    add_segmentation_options(ev, prefix="cornell: ")
    ev.add_argument("--figures", metavar="DIR", help="write an overlay per image here")
    ev.add_argument("--json", metavar="PATH", help="write the report as JSON ('-': stdout)")
    from .batch import add_engine_options

    add_engine_options(ev)  # --scheduler / --workers: the images on Dask, as fcgrasp batch
    ev.set_defaults(handler=run, command_parser=ev)


def _fmt(v, spec):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def _folder_files(folder: str) -> list:
    """The files of ``folder`` an evaluation may read: images and Cornell's label files."""
    from ..io.images import IMAGE_SUFFIXES

    try:
        names = os.listdir(folder)
    except OSError:
        return []
    return [os.path.join(folder, f) for f in names
            if os.path.splitext(f)[1].lower() in IMAGE_SUFFIXES + (".txt",)]


@contextlib.contextmanager
def _staged(folder):
    """A hidden folder beside ``folder`` for the figures; on success they move into ``folder``
    (created if need be), on any error or interrupt they are removed: a failed run leaves
    no figure."""
    if folder is None:
        yield None
        return
    parent = os.path.dirname(os.path.abspath(folder))
    staged = tempfile.mkdtemp(prefix=".fcgrasp-", dir=parent)
    try:
        yield staged
        os.makedirs(folder, exist_ok=True)
        for name in sorted(os.listdir(staged)):
            os.replace(os.path.join(staged, name), os.path.join(folder, name))
        os.rmdir(staged)
    except BaseException:
        shutil.rmtree(staged, ignore_errors=True)
        raise


def _warm_up(args, gripper) -> float:
    """Compile the kernels on a drawn photo of a ring (:func:`~fcgrasp.cli.compiling.
    warm_up_image`), so that no image's time holds the compilation; returns milliseconds."""
    import time

    from .compiling import warm_up_image

    t0 = time.perf_counter()
    warm_up_image(mu=args.mu, gripper=gripper, holes=True)
    return 1e3 * (time.perf_counter() - t0)


def _engine(args):
    """``(client, runner)`` for ``--scheduler``/``--workers`` (:mod:`fcgrasp.cli.batch`), or
    ``(None, None)``: the images in this process."""
    import functools

    from .batch import connect

    client, _ = connect(args)
    if client is None and args.workers is not None:
        from ..batch.engine import local_client
        from .batch import need_engine

        need_engine("--workers")
        client = local_client(args.workers)
    if client is None:
        return None, None
    from ..batch.engine import map_ordered

    return client, functools.partial(map_ordered, client)


def run(args) -> int:
    from ..checks import positive
    from ..evaluation import evaluate_cornell, evaluate_silhouettes
    from .compiling import compile_notice

    positive(args.mu, "mu")
    if args.max_opening is not None and args.max_opening <= 0:
        raise UsageError(f"--max-opening: expected a positive number, got {args.max_opening:g}")
    gripper = None
    if args.dataset == "cornell":
        if args.gripper is None and args.jaw is None and args.finger_radius is None:
            args.gripper = "cornell"  # the default, with what the other options change
        gripper = gripper_from_args(args)
    else:  # silhouettes: a gripper only if one is given
        gripper = gripper_from_args(args)
        for flag, value in (("--height-threshold", args.height_threshold),
                            ("--colour-threshold", args.colour_threshold)):
            if value is not None:
                raise UsageError(f"{flag}: applies to eval cornell only (silhouettes are "
                                 "binary images)")
    if not os.path.isdir(args.folder):
        raise UsageError(f"DIR: no such folder {args.folder!r}")
    check_outputs([("--json", args.json, {})], inputs=_folder_files(args.folder))
    check_folder_output(args.figures, "--figures", inputs=[args.folder])
    client, runner = _engine(args)
    compile_ms = _warm_up(args, gripper) if runner is None and compile_notice("eval") \
        else 0.0
    with contextlib.ExitStack() as stack, _staged(args.figures) as figures:
        if client is not None:
            stack.callback(client.close)
        if args.dataset == "cornell":
            thresholds = {k: v for k, v in (("height_threshold", args.height_threshold),
                                            ("colour_threshold", args.colour_threshold))
                          if v is not None}
            rank = "lift" if args.rank == "auto" else args.rank
            rep = evaluate_cornell(args.folder, mu=args.mu, gripper=gripper, rank=rank,
                                   use_depth=not args.no_depth, figures=figures, runner=runner,
                                   **thresholds)
        else:
            rank = "lift" if args.rank == "auto" else args.rank
            rep = evaluate_silhouettes(args.folder, mu=args.mu, gripper=gripper, rank=rank,
                                       figures=figures, runner=runner)
        if args.json:
            write_json(args.json, {**rep.to_dict(), "compile_ms": compile_ms})
    if args.json == "-":
        return 0
    lines = []
    if args.dataset == "cornell":
        lines.append(f"{'image':10s} {'correct':>7s} {'base':>4s} {'FC':>3s} {'m':>6s} "
                     f"{'opening':>8s} {'IoU':>5s} {'angle':>6s} {'H':>4s} {'ms':>7s}  status")
        for r in rep.images:
            lines.append(f"{r.name:10s} {'yes' if r.correct else 'no':>7s} "
                         f"{'yes' if r.baseline_correct else 'no':>4s} "
                         f"{'y' if r.force_closure else 'n':>3s} {_fmt(r.quality, '6.3f')} "
                         f"{_fmt(r.opening, '8.1f')} {_fmt(r.iou, '5.2f')} "
                         f"{_fmt(r.angle_deg, '6.1f')} {r.harmonics:4d} {r.elapsed_ms:7.1f}  "
                         f"{r.status}{': ' + r.error if r.error else ''}")
        g = gripper
        lo, hi = rep.success_interval
        blo, bhi = rep.baseline_interval
        dlo, dhi = rep.difference_interval
        hand = (f"opening {g.max_opening:g} px, jaw {g.jaw:g} px, clearance {g.clearance:g} px"
                if g.kind == "parallel_jaw" else f"fingertips r = {g.finger_radius:g} px")
        lines.append(f"success (rectangle metric, the gripper's rectangle): fcgrasp "
                     f"{rep.success_rate:.1%} [95% {lo:.1%}-{hi:.1%}], principal-axis baseline "
                     f"on the same masks {rep.baseline_rate:.1%} [{blo:.1%}-{bhi:.1%}], "
                     f"difference [{dlo:+.1%}, {dhi:+.1%}] of {len(rep.images)} photos")
        lines.append(f"force closure {rep.force_closure_rate:.1%}; time per image median "
                     f"{rep.median_ms:.1f} ms, max {rep.max_ms:.1f} ms (gripper: {hand}; rank "
                     f"{rep.settings['rank']}; depth {'off' if args.no_depth else 'on'}; "
                     f"thresholds: height {rep.settings['height_threshold']:g}, colour "
                     f"{rep.settings['colour_threshold']:g})")
    else:
        lines.append(f"{'image':22s} {'FC':>3s} {'m':>6s} {'H':>4s} {'ms':>7s}  status")
        for r in rep.images:
            lines.append(f"{r.name:22s} {'y' if r.force_closure else 'n':>3s} "
                         f"{_fmt(r.quality, '6.3f')} {r.harmonics:4d} {r.elapsed_ms:7.1f}  "
                         f"{r.status}{': ' + r.error if r.error else ''}")
        fails = [r for r in rep.images if not r.force_closure]
        hand = ""
        if gripper is not None:
            tool = (f"fingertips r = {gripper.finger_radius:g}" if gripper.kind == "fingertips"
                    else f"jaw {gripper.jaw:g}")
            hand = f"; executable by the gripper ({tool})"
        lines.append(f"force closure{hand}: {rep.force_closure_rate:.1%} of {len(rep.images)} "
                     f"silhouettes (mu = {args.mu:g}); {len(fails)} failed; time per image "
                     f"median {rep.median_ms:.1f} ms, max {rep.max_ms:.1f} ms")
    if compile_ms:
        lines.append(f"(compiled the kernels first, once: {compile_ms / 1e3:.1f} s; not in the "
                     "times above)")
    print("\n".join(lines))
    return 0
