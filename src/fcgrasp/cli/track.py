"""``fcgrasp track``: keep a force-closure grasp through a video or a sequence of frames.

Each frame goes through the image pipeline of ``fcgrasp synth`` (segmentation,
outline, EFD contour: :mod:`fcgrasp.images.pipeline`) and then the tracker
(:mod:`fcgrasp.tracking`): the contacts are carried to the new outline by their
place in the image and the control law runs a few iterations.

Exit codes: 0 every frame ended with a grasp; 1 the run was fine but some frame
did not (a bad frame, or force closure lost and not recovered; the outputs are
still written); 2 bad input or usage (no such input, a folder without images,
an unreadable video, frames of changing size, no object in any frame; with
``--fingers N > 2`` a gripper option, a soft preference, ``--video``, ``--plot``,
``--law tanh`` or ``--target-quality``). With ``--fingers N > 2`` the JSON lines have
``N`` contacts, ``fingers`` and ``epsilon`` (the Ferrari-Canny quality, also ``quality``).
"""

from __future__ import annotations

import contextlib
import glob
import math
import os
import sys
import time

from .common import (EXIT_GRASP, EXIT_NO_GRASP, MAX_ITER, MAX_STARTS, PLOT_SUFFIXES, UsageError,
                     check_outputs, integer_in, json_text, jsonl_output, number, positive_int)

__all__ = ["COMMANDS", "register", "run"]

COMMANDS = {"track": "track a force-closure grasp through a video or frames"}

#: Inputs at least this long (frames) get a progress line on a terminal.
LONG_INPUT = 30


def register(p, _name: str = "track") -> None:
    from ..closure.laws import LAWS
    from ..synthesis.synthesize import DEFAULT_STARTS, DEFAULT_TARGET_QUALITY
    from .fingers import add_fingers_option
    from .gripper import add_gripper_options
    from .synth import add_constraint_options

    p.description = ("Track a force-closure grasp (two fingers, or --fingers N point fingers) "
                     "through a video file, a folder of frames or a glob of images "
                     "(Section VI).")
    p.add_argument("input", metavar="INPUT",
                   help="video file (.mp4, .avi, .mov, .mkv, .webm, .gif, ...), folder of "
                   "frames, or a glob such as 'frames/*.png' (quote it)")
    p.add_argument("--mu", type=number, default=0.364,
                   help="friction coefficient (default 0.364, alpha = 20 deg)")
    p.add_argument("--iterations-per-frame", type=integer_in(0, MAX_ITER), default=1,
                   metavar="K", help=f"control iterations per frame (default 1, at most "
                   f"{MAX_ITER})")
    p.add_argument("--law", choices=sorted(LAWS), default="lm",
                   help="control law (default lm: damped Gauss-Newton)")
    p.add_argument("--target-quality", type=number, default=DEFAULT_TARGET_QUALITY,
                   metavar="Q", help="a frame's control stops at quality m >= Q "
                   f"(default {DEFAULT_TARGET_QUALITY})")
    p.add_argument("--starts", type=integer_in(1, MAX_STARTS), default=DEFAULT_STARTS, metavar="N",
                   help=f"spread starts of the first synthesis and of a re-synthesis "
                   f"(default {DEFAULT_STARTS})")
    p.add_argument("--no-recover", action="store_true",
                   help="do not re-synthesise when force closure is lost")
    p.add_argument("--harmonics", type=positive_int, metavar="H",
                   help="EFD harmonics of every frame's contour (default: chosen on the first "
                   "frame with an object, then kept)")
    p.add_argument("--jsonl", metavar="PATH",
                   help="write one JSON object per frame ('-': stdout)")
    p.add_argument("--video", metavar="OUT",
                   help="write the frames with the outline and the contacts (.mp4 or .gif)")
    p.add_argument("--fps", type=number, metavar="FPS",
                   help="frame rate of --video (default: the input's, else 10)")
    p.add_argument("--plot", metavar="PATH",
                   help="write a figure of the run like Fig. 7 (PNG)")
    p.add_argument("--holes", action="store_true",
                   help="also grasp across the rims of the object's holes and inside them "
                   "(holes the gripper's fingers can enter), as synth --holes, and track that "
                   "grasp; JSON contacts gain curve, kind")
    p.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help="threads for the image pipeline (default 2, at most the CPUs; "
                   "following the object, frames make two chains, so more than 2 add "
                   "nothing; 1: no frame is read ahead)")
    p.add_argument("--progress", choices=("auto", "always", "never"), default="auto",
                   help="progress line on standard error (auto: on a terminal, for inputs "
                   f"of {LONG_INPUT} frames or more)")
    add_fingers_option(p)
    add_constraint_options(p)
    add_gripper_options(p)
    p.set_defaults(handler=run, command_parser=p)


def _show_progress(mode: str, count) -> bool:
    if mode != "auto":
        return mode == "always"
    return sys.stderr.isatty() and (count is None or count >= LONG_INPUT)


class _Stats:
    def __init__(self, quality: str = "m"):
        self.quality = quality
        self.frames = 0
        self.bad = 0
        self.grasps = 0
        self.statuses: dict = {}
        self.kinds: dict = {}
        self.min_quality = math.inf
        self.control_s: list = []
        self.image_s: list = []
        self.first_error = None

    def add(self, result) -> None:
        self.frames += 1
        self.image_s.append(result.image_s + result.read_s)
        if not result.ok:
            self.bad += 1
            self.statuses["bad_frame"] = self.statuses.get("bad_frame", 0) + 1
            if self.first_error is None:
                self.first_error = f"frame {result.index}: {result.error}"
            return
        t = result.track
        self.statuses[t.status] = self.statuses.get(t.status, 0) + 1
        self.grasps += bool(t.force_closure)
        if hasattr(t, "kind") and t.force_closure:  # --holes: the grasps by kind
            self.kinds[t.kind] = self.kinds.get(t.kind, 0) + 1
        self.min_quality = min(self.min_quality, float(t.quality))
        if t.index > 0:
            self.control_s.append(t.elapsed_s)

    def summary(self, name: str, wall: float) -> str:
        import numpy as np

        parts = ", ".join(f"{v} {k}" for k, v in sorted(self.statuses.items()))
        lines = [f"{name}: {self.frames} frames, force closure in {self.grasps} ({parts})"]
        if self.grasps:
            lines.append(f"  min quality {self.quality} = {self.min_quality:.4f}")
        if self.kinds:
            kinds = sorted(self.kinds.items())
            lines.append("  grasps: " + ", ".join(f"{v} {k}" for k, v in kinds))
        if self.control_s:
            median = 1e6 * float(np.median(self.control_s))
            lines.append(f"  control update: median {median:.1f} us per frame")
        if self.image_s:
            lines.append(f"  image pipeline (read, outline, contour): median "
                         f"{1e3 * float(np.median(self.image_s)):.2f} ms per frame")
        lines.append(f"  wall time {wall:.2f} s ({self.frames / wall if wall > 0 else 0.0:.1f} "
                     f"frames per second)")
        if self.first_error:
            lines.append(f"  first bad frame: {self.first_error}")
        return "\n".join(lines)


def _input_error(exc: ValueError) -> UsageError:
    """The library names the input ``source`` (:func:`fcgrasp.io.frames.open_frames`); here it
    is INPUT."""
    msg = str(exc)
    return UsageError("INPUT: " + msg[len("source: "):] if msg.startswith("source: ") else msg)


def _input_files(source: str) -> list:
    """The files a track input reads: the file, a folder's images, a glob's matches."""
    from ..io.images import IMAGE_SUFFIXES

    if os.path.isdir(source):
        return [os.path.join(source, f) for f in os.listdir(source)
                if os.path.splitext(f)[1].lower() in IMAGE_SUFFIXES]
    if os.path.exists(source):
        return [source]
    return glob.glob(source)


def _warm_up(args, gripper) -> float:
    """Compile the kernels on a drawn photo of a ring (the frames' segmentation,
    :func:`~fcgrasp.cli.compiling.warm_up_image`) and a small deforming ellipse before the
    first frame, so that no frame's time holds the compilation; returns milliseconds."""
    from ..tracking import fig7_motion, track
    from .compiling import warm_up_image

    t0 = time.perf_counter()
    warm_up_image(mu=args.mu, gripper=gripper, holes=args.holes)
    motion = fig7_motion()
    track(motion, times=motion.times(3), mu=args.mu, law=args.law, fingers=args.fingers)
    if args.holes:  # and the kernels of a grasp across a rim
        from ..geometry.shape import Shape
        from ..geometry.shapes import ellipse

        ring = [Shape(ellipse(3.0, 3.0, center=(x, 0.0)), (ellipse(2.0, 2.0, center=(x, 0.0)),))
                for x in (0.0, 0.05, 0.1)]
        track(ring, mu=args.mu, law=args.law)
    return 1e3 * (time.perf_counter() - t0)


def run(args) -> int:
    from ..io.video import OUTPUT_VIDEO_SUFFIXES
    from .compiling import compile_notice
    from .synth import check_synthesis_options, constraints_from_args

    if args.holes and args.fingers != 2:
        raise UsageError(f"--holes: a grasp across a rim or inside a hole has two fingers, not "
                         f"--fingers {args.fingers}")
    if args.fingers != 2:
        from .fingers import check_track_fingers

        check_track_fingers(args)
    check_outputs([("--jsonl", args.jsonl, {}),
                   ("--video", args.video, {"stdout": False, "suffixes": OUTPUT_VIDEO_SUFFIXES}),
                   ("--plot", args.plot, {"stdout": False, "suffixes": PLOT_SUFFIXES})],
                  inputs=_input_files(args.input))
    if args.video is not None and os.path.splitext(args.video)[1].lower() \
            not in OUTPUT_VIDEO_SUFFIXES:
        raise UsageError(f"--video: expected a file ending in "
                         f"{' or '.join(OUTPUT_VIDEO_SUFFIXES)}, got {args.video!r}")
    if args.fps is not None and args.fps <= 0:
        raise UsageError(f"--fps: expected a positive number, got {args.fps:g}")
    from .gripper import gripper_from_args

    gripper = gripper_from_args(args)
    constraints = constraints_from_args(args, gripper=gripper)
    args.max_iter = args.start = None  # what track does not take (for the shared checks)
    check_synthesis_options(args, constraints)
    options = {"iterations_per_frame": args.iterations_per_frame, "law": args.law,
               "target_quality": args.target_quality, "starts": args.starts,
               "recover": not args.no_recover, "constraints": constraints}
    if args.fingers != 2:
        from ..tracking.tracker import check_tracker_options

        del options["target_quality"]
        options["fingers"] = args.fingers
        check_tracker_options(mu=args.mu, **options)
    if gripper is not None:
        options.update(gripper=gripper, rank="lift" if args.rank == "auto" else args.rank)
    if args.plot:
        options["history"] = None
    if args.holes:
        from ..tracking.tracker import check_tracker_options

        options["holes"] = True
        check_tracker_options(mu=args.mu, **{k: v for k, v in options.items()
                                             if k not in ("gripper", "rank")})
    from ..io.frames import open_frames

    try:
        source = open_frames(args.input)
    except ValueError as exc:
        raise _input_error(exc) from None
    compile_ms = _warm_up(args, gripper) if compile_notice("track") or _rim_cold(args) else 0.0
    return _track(args, source, options, compile_ms)


def _rim_cold(args) -> bool:
    """With ``--holes``, whether the two-curve kernels will compile on first use
    (:func:`fcgrasp.tracking.holes.rim_kernels_cold`)."""
    if not args.holes:
        return False
    from ..tracking.holes import rim_kernels_cold

    return rim_kernels_cold()


def _line(result, fingers: int) -> dict:
    """The JSON line of a frame: with ``fingers`` and ``epsilon`` for more than two."""
    doc = result.to_dict()
    if fingers != 2:
        doc["fingers"] = fingers
        doc["epsilon"] = float(result.track.epsilon) if result.ok else None
    return doc


def _track(args, source, options, compile_ms: float) -> int:
    from ..io.progress import Progress
    from ..io.video import VideoWriter
    from ..plots.raster import draw_overlay
    from ..tracking.frames import track_frames

    fps = args.fps or source.fps or 10.0
    stats = _Stats("m" if args.fingers == 2 else "epsilon")
    frames = []
    progress = Progress(source.count, enabled=_show_progress(args.progress, source.count),
                        label="track", unit="frames")
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        out = stack.enter_context(jsonl_output(args.jsonl))
        writer = stack.enter_context(VideoWriter(args.video, fps=fps)) if args.video else None
        try:
            for result in track_frames(source, mu=args.mu, harmonics=args.harmonics,
                                       workers=args.workers, **options):
                stats.add(result)
                if out is not None:
                    out.write(json_text(_line(result, args.fingers)) + "\n")
                    if args.jsonl == "-":
                        out.flush()  # a line per frame as it is tracked
                if writer is not None:
                    writer.write(draw_overlay(result.image, result))
                if args.plot and result.ok:
                    frames.append(result.track)
                progress.update()
        except ValueError as exc:
            raise _input_error(exc) from None
        finally:
            progress.close()
        if stats.frames and stats.bad == stats.frames:
            raise UsageError(f"INPUT: none of the {stats.frames} frames could be tracked "
                             f"({stats.first_error})")
    wall = time.perf_counter() - t0
    if args.plot and frames:
        from ..plots import save_figure
        from ..plots.tracking import plot_track

        save_figure(plot_track(frames, y_down=True), args.plot)
    if args.jsonl != "-":
        print(stats.summary(os.path.basename(os.path.normpath(args.input)), wall))
        if compile_ms:
            print(f"  compiled the kernels first, once: {compile_ms / 1e3:.1f} s (not in the "
                  "times above)")
        for label, path in (("jsonl", args.jsonl), ("video", args.video), ("figure", args.plot)):
            if path:
                print(f"  {label}: {path}")
    return EXIT_GRASP if stats.grasps == stats.frames else EXIT_NO_GRASP
