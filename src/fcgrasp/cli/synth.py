"""``fcgrasp synth`` and ``fcgrasp demo``: a force-closure grasp on an outline, or on many.

One input writes ``--json`` and ``--plot`` and exits 0 (a grasp), 1 (none) or 2
(bad input or usage). Several inputs (files, or globs that fcgrasp expands
itself) -- or any number with ``--jsonl`` -- run in one process, one JSON line
per input in input order, each with the input's path as ``"input"``; an input
that cannot be read or fitted is a line ``{"input": ..., "status": "error",
"error": "..."}`` and the run goes on. The exit code is then 0 when every input
gave a grasp, 1 when some gave none or could not be processed, and 2 only for
usage errors, found before any input is read (``--json``/``--plot`` with
several inputs, a bad option, an output that cannot be written, a glob that
matches nothing).

A photo's depth image is ``--depth FILE`` (one input) or found by name with
``--depth-pattern``: ``'{stem}_depth.png'`` (``{stem}``: the photo's name
without its suffix, relative to the photo's folder) or ``END:NEW``, the photo's
path with its ending ``END`` replaced by ``NEW`` (Cornell's ``pcdNNNNr.png`` /
``pcdNNNNd.tiff``: ``r.png:d.tiff``). A missing depth file is that input's error.
"""

from __future__ import annotations

import math
import os
import sys

from .common import (EXIT_GRASP, EXIT_NO_GRASP, MAX_STARTS, PLOT_SUFFIXES, UsageError,
                     add_law_options, add_segmentation_options, arc, check_outputs,
                     expand_inputs, fractions, gain, integer_in, json_text, jsonl_output,
                     number, positive_int, roi, write_json)
from .fingers import add_fingers_option, run_fingers
from .gripper import add_gripper_options, gripper_from_args
from .jobs import settings_from_args
from .objects import add_object_options

__all__ = ["COMMANDS", "register", "run_synth", "run_demo", "summary", "constraints_from_args",
           "depth_for", "check_synthesis_options", "check_common_options", "LONG_INPUT"]

COMMANDS = {"synth": "find a force-closure grasp on an outline, or on many (--jsonl)",
            "demo": "the phone example of the paper's Fig. 5"}

#: Runs of at least this many inputs get a progress line on a terminal.
LONG_INPUT = 10


def register(p, name: str) -> None:
    """Fill the parser of ``synth`` or ``demo``."""
    if name == "demo":
        add_law_options(p)
        p.set_defaults(plot="fcgrasp-demo.png", handler=run_demo)
        return
    from ..synthesis.synthesize import DEFAULT_STARTS

    p.add_argument("input", metavar="INPUT", nargs="+",
                   help="contour file (.csv x,y rows or .npy (N, 2)) or image; several, or a "
                   "glob such as 'photos/*.png' (quoted: fcgrasp expands it), with --jsonl")
    p.add_argument("--start", type=fractions, metavar="F1,F2",
                   help="one start pair, fractions of the perimeter in [0, 1)")
    p.add_argument("--starts", type=integer_in(1, MAX_STARTS), metavar="N",
                   help=f"number of spread starts (default {DEFAULT_STARTS}, at most "
                   f"{MAX_STARTS})")
    p.add_argument("--harmonics", type=positive_int, metavar="H",
                   help="EFD harmonics (default: chosen from the fit)")
    img = p.add_argument_group("image inputs")
    img.add_argument("--roi", type=roi, metavar="X0,Y0,X1,Y1",
                     help="search the object in this region only (pixels)")
    img.add_argument("--depth", metavar="FILE",
                     help="depth image of the same size: what stands above the table plane")
    img.add_argument("--depth-pattern", metavar="PATTERN",
                     help="each photo's depth image by name: '{stem}_depth.png' ({stem}: the "
                     "photo's name without suffix, beside it) or END:NEW (the photo's path "
                     "with END replaced by NEW; Cornell: r.png:d.tiff)")
    img.add_argument("--scale", type=number, metavar="MM_PER_PX",
                     help="also report lengths in millimetres")
    img.add_argument("--holes", action="store_true",
                     help="also grasp across the rims of the object's holes and inside them "
                     "(holes the gripper's fingers can enter); JSON contacts gain curve, kind")
    add_segmentation_options(img)
    add_object_options(img)
    add_constraint_options(p)
    add_gripper_options(p)
    add_law_options(p)
    add_fingers_option(p)
    p.add_argument("--jsonl", metavar="PATH",
                   help="write one JSON line per input ('-': stdout); needed for several inputs "
                   "to be written")
    p.add_argument("--progress", choices=("auto", "always", "never"), default="auto",
                   help=f"progress line on standard error (auto: on a terminal, for "
                   f"{LONG_INPUT} inputs or more)")
    p.set_defaults(handler=run_synth, command_parser=p)


def add_constraint_options(p) -> None:
    """The constraint options of Section V (``synth``, and the commands built on it)."""
    cons = p.add_argument_group("constraints (Section V)")
    cons.add_argument("--max-opening", type=number, metavar="D",
                      help="maximal finger opening d_max (hard)")
    cons.add_argument("--opening-goal", type=number, metavar="D",
                      help="opening the d_max constraint drives to (default d_max / 2)")
    cons.add_argument("--min-opening", type=number, metavar="D",
                      help="minimal finger opening (hard)")
    cons.add_argument("--prefer-center", action="store_true",
                      help="rank grasps by how near their midpoint is to the centroid (soft)")
    cons.add_argument("--prefer-flat", action="store_true",
                      help="rank grasps by low curvature at the contacts (soft)")
    cons.add_argument("--avoid", type=arc, action="append", metavar="F1:F2",
                      help="keep the contacts out of this arc of perimeter fractions "
                      "(repeatable; F2 < F1 wraps through 0)")
    cons.add_argument("--gain", type=gain, action="append", metavar="NAME=G",
                      help="gain of a constraint as a multiple of the force-closure gain "
                      "(> 1, eq. (20)); NAME in max_opening, min_opening, avoid, center, flat")


def summary(grasp, title: str, compile_ms: float = 0.0) -> str:
    """The text report of a grasp; ``compile_ms`` (the kernels' first compilation) is told
    apart from the synthesis time."""
    compiled = f" (+ {compile_ms / 1e3:.1f} s compiling the kernels, once)" if compile_ms else ""
    lines = [f"{title}: {'force closure' if grasp.force_closure else 'NO force closure'} "
             f"({grasp.status}: {grasp.reason})",
             f"  quality m = {grasp.quality:.4f}   mu = {grasp.mu:g} "
             f"(alpha = {math.degrees(grasp.alpha):.2f} deg)   law = {grasp.law}",
             f"  iterations = {grasp.iterations} (all {grasp.n_starts} starts: "
             f"{grasp.total_iterations})   time = {1e3 * grasp.elapsed_s:.2f} ms{compiled}",
             f"  opening = {grasp.opening:.6g}   contour: length {grasp.contour.length:.6g}, "
             f"{grasp.contour.harmonics} harmonics"]
    for c in grasp.constraints:
        limit = "" if c["limit"] is None else f" (limit {c['limit']})"
        value = c["value"]
        value = ", ".join(f"{v:.4g}" for v in value) if isinstance(value, list) else f"{value:.6g}"
        lines.append(f"  constraint {c['name']}: {value}{limit} "
                     f"{'holds' if c['holds'] else 'VIOLATED'}")
    ex = getattr(grasp, "execution", None)
    if ex is not None:
        g = ex.gripper
        hand = (f"jaw {g.jaw:g}, clearance {g.clearance:g}" if g.kind == "parallel_jaw"
                else f"fingertips of radius {g.finger_radius:g}")
        widest = "" if g.max_opening is None else f" of {g.max_opening:g}"
        lift = "-" if not math.isfinite(ex.lift_force) else f"{ex.lift_force:.3g}"
        lines.append(f"  gripper ({hand}): pre-grasp opening {ex.opening:.4g}{widest}; "
                     f"{'executable' if ex.executable else 'NOT executable'}; lift force "
                     f"{lift} x weight; contact lengths {ex.contact_length[0]:.3g}, "
                     f"{ex.contact_length[1]:.3g}; {'stable' if ex.stable else 'unstable'} "
                     f"squeeze ({ex.rank})")
    for i in range(2):
        p, n = grasp.points[i], grasp.normals[i]
        lines.append(f"  contact {i + 1}: s/L = {grasp.fractions[i]:.4f}  point = "
                     f"({p[0]:.6g}, {p[1]:.6g})  normal = ({n[0]:.4f}, {n[1]:.4f})  "
                     f"theta = {math.degrees(grasp.theta[i]):.3f} deg")
    return "\n".join(lines)


def _payload(grasp, traced, scale, compile_ms, gripper=None) -> dict:
    from ..batch.job import item_payload  # the library's per-item JSON

    return item_payload(grasp, traced, scale, compile_ms, gripper=gripper)


def _write_outputs(args, payload: dict, draw) -> None:
    """Write ``--json`` and ``--plot`` whole; if either fails, neither is left."""
    import contextlib

    from ..io.atomic import atomic_path

    with contextlib.ExitStack() as stack:
        json_tmp = plot_tmp = None
        if args.json and args.json != "-":
            json_tmp = stack.enter_context(atomic_path(args.json, suffix=".json"))
        if args.plot:
            suffix = os.path.splitext(args.plot)[1] or ".png"
            plot_tmp = stack.enter_context(atomic_path(args.plot, suffix=suffix))
        if json_tmp is not None:
            with open(json_tmp, "w", encoding="utf-8") as fh:
                fh.write(json_text(payload, indent=2) + "\n")
        if plot_tmp is not None:
            from ..plots import save_figure

            save_figure(draw(), plot_tmp)
    if args.json == "-":
        write_json("-", payload)


def _figure(grasp, traced, source):
    from ..plots import plot_overlay, plot_synthesis

    if traced is None:
        return plot_synthesis(grasp)
    from matplotlib.figure import Figure

    from ..io.images import read_color_image

    fig = Figure(figsize=(9, 7), layout="constrained")
    plot_overlay(read_color_image(source), grasp, outline=traced.outline, ax=fig.subplots())
    return fig


def _shape_summary(g, title: str) -> str:
    """The text report of a grasp across a rim or inside a hole."""
    lines = [f"{title}: {'force closure' if g.force_closure else 'NO force closure'} "
             f"({g.kind} grasp, {g.status}: {g.reason})",
             f"  quality m = {g.quality:.4f}   mu = {g.mu:g}   opening = {g.opening:.6g}"]
    for i in range(2):
        p = g.points[i]
        where = "outer" if g.curves[i] == 0 else "hole"
        lines.append(f"  contact {i + 1}: curve {g.curves[i]} ({where})"
                     f"  point = ({p[0]:.6g}, {p[1]:.6g})  theta = "
                     f"{math.degrees(g.theta[i]):.3f} deg")
    return "\n".join(lines)


def _report(grasp, args, title: str, traced=None, compile_ms: float = 0.0,
            source: str | None = None, gripper=None) -> int:
    scale = getattr(args, "scale", None)
    # the JSON (its epsilon: one more kernel) only when it is written
    payload = _payload(grasp, traced, scale, compile_ms, gripper) if args.json else None
    _write_outputs(args, payload, lambda: _figure(grasp, traced, source))
    if args.json != "-":
        print(summary(grasp, title, compile_ms) if not hasattr(grasp, "curves")
              else _shape_summary(grasp, title))
        if traced is not None:
            print(f"  image: {traced.n_objects} object(s) found, segmentation {traced.method}, "
                  f"fit RMS {traced.contour.fit_residual:.2f} px")
        if scale is not None:
            print(f"  opening = {grasp.opening * scale:.4g} mm at {scale:g} mm/px")
        if args.plot:
            print(f"  figure: {args.plot}")
    return EXIT_GRASP if grasp.force_closure else EXIT_NO_GRASP


def check_synthesis_options(args, constraints) -> None:
    """Validate the synthesis options before any input is read (the library's checks, whose
    messages name the argument: :func:`fcgrasp.cli.main.cli_message` maps it to the flag)."""
    from ..closure.constraints import build_constraints
    from ..closure.problem import Problem
    from ..synthesis.synthesize import check_start_fractions

    Problem.build(mu=args.mu, law=args.law, target_quality=args.target_quality,
                  max_iter=args.max_iter, constraints=build_constraints(constraints=constraints))
    if getattr(args, "start", None) is not None:
        check_start_fractions(args.start, "start")


def _check_depth_pattern(pattern: str) -> None:
    if "{stem}" in pattern:
        rest = pattern.replace("{stem}", "")
        if "{" in rest or "}" in rest:
            raise UsageError(f"--depth-pattern: only {{stem}} may stand in braces, got "
                             f"{pattern!r}")
        return
    end, sep, new = pattern.partition(":")
    if not sep or not end or not new or ":" in new:
        raise UsageError(f"--depth-pattern: expected a name with {{stem}} (e.g. "
                         f"'{{stem}}_depth.png') or END:NEW (e.g. r.png:d.tiff), got {pattern!r}")


def check_common_options(args) -> None:
    """The option checks ``synth`` and ``batch`` share: ``--depth-pattern``, ``--start`` with
    ``--starts``, ``--scale``."""
    if args.depth_pattern is not None:
        _check_depth_pattern(args.depth_pattern)
    if args.start is not None and args.starts is not None:
        raise UsageError("--start: give either --start or --starts, not both")
    if args.scale is not None and args.scale <= 0:
        raise UsageError(f"--scale: expected a positive number of mm per pixel, got {args.scale:g}")


def depth_for(photo: str, pattern: str) -> str:
    """The depth file of ``photo`` by ``--depth-pattern`` (module docstring).

    Raises
    ------
    ValueError
        Naming ``depth``, when ``photo`` does not end with the pattern's ``END``.

    Examples
    --------
    >>> depth_for("cornell/pcd0100r.png", "r.png:d.tiff")
    'cornell/pcd0100d.tiff'
    >>> depth_for("shots/mug.png", "{stem}_depth.png")
    'shots/mug_depth.png'
    """
    if "{stem}" in pattern:
        folder, name = os.path.split(photo)
        return os.path.join(folder, pattern.replace("{stem}", os.path.splitext(name)[0]))
    end, _, new = pattern.partition(":")
    if not photo.endswith(end):
        raise ValueError(f"depth: {os.path.basename(photo)!r} does not end with {end!r} "
                         f"(--depth-pattern {pattern})")
    return photo[:-len(end)] + new


class _Runner:
    """Load and synthesise one input at a time. While the kernels are cold (the first run after
    an install), the first input is done twice: the second time gives the grasp's own time and
    the difference is the compilation's (``compile_ms``)."""

    def __init__(self, args, constraints, cold: bool, gripper=None):
        self.args, self.constraints, self.cold = args, constraints, cold
        self.gripper = gripper
        self.settings = settings_from_args(args, constraints, gripper)

    def _once(self, path, depth):
        from ..batch.job import grasp_item  # the job fcgrasp batch runs too

        done = grasp_item(path, self.settings, depth=depth)
        return done.grasp, done.traced, done.total_s

    def __call__(self, path, depth=None):
        grasp, traced, first = self._once(path, depth)
        compile_ms = 0.0
        if self.cold:
            self.cold = False
            grasp, traced, again = self._once(path, depth)
            compile_ms = max(0.0, 1e3 * (first - again))
        return grasp, traced, compile_ms


def run_synth(args) -> int:
    from ..io.images import IMAGE_SUFFIXES
    from .compiling import compile_notice

    if args.fingers != 2:
        return run_fingers(args, constraints_from_args(args))
    inputs = expand_inputs(args.input)
    batch = args.jsonl is not None or len(inputs) > 1
    for flag, value in (("--json", args.json), ("--plot", args.plot), ("--depth", args.depth)):
        if value is None or not batch:
            continue
        if len(inputs) == 1:  # one input and --jsonl
            raise UsageError(f"{flag}: give either {flag} or --jsonl, not both")
        raise UsageError(f"{flag}: is for one input; with {len(inputs)} inputs use "
                         + ("--depth-pattern" if flag == "--depth" else
                            "--jsonl (one line per input)"))
    if args.depth is not None and args.depth_pattern is not None:
        raise UsageError("--depth-pattern: give either --depth or --depth-pattern, not both")
    check_common_options(args)
    sources = list(inputs) + ([args.depth] if args.depth else [])
    if args.depth_pattern is not None:  # the depth files the pattern names are inputs too
        for path in inputs:
            try:
                sources.append(depth_for(path, args.depth_pattern))
            except ValueError:
                pass  # that input's error, later
    check_outputs([("--json", args.json, {}),
                   ("--plot", args.plot, {"stdout": False, "suffixes": PLOT_SUFFIXES}),
                   ("--jsonl", args.jsonl, {})], inputs=sources)
    gripper = gripper_from_args(args)
    constraints = constraints_from_args(args, gripper=gripper)
    check_synthesis_options(args, constraints)
    images = any(os.path.splitext(str(p))[1].lower() in IMAGE_SUFFIXES for p in inputs)
    runner = _Runner(args, constraints, compile_notice("synth_image" if images else "synth"),
                     gripper)
    if batch:
        return _run_batch(args, inputs, runner)
    path = inputs[0]
    depth = args.depth
    if args.depth_pattern is not None:
        depth = _pattern_depth(path, args.depth_pattern)
    grasp, traced, compile_ms = runner(path, depth)
    return _report(grasp, args, os.path.basename(path), traced, compile_ms, source=path,
                   gripper=gripper)


def _pattern_depth(path, pattern):
    from ..io.images import IMAGE_SUFFIXES

    if os.path.splitext(path)[1].lower() not in IMAGE_SUFFIXES:
        raise ValueError(f"depth: --depth-pattern applies to image inputs only, not to {path!r}")
    depth = depth_for(path, pattern)
    if not os.path.isfile(depth):
        raise ValueError(f"depth: no such file {depth!r} (--depth-pattern {pattern})")
    return depth


def _show_progress(mode: str, count: int) -> bool:
    if mode != "auto":
        return mode == "always"
    return sys.stderr.isatty() and count >= LONG_INPUT


def _run_batch(args, inputs, runner) -> int:
    """One JSON line per input (module docstring); a summary line per input on stdout unless
    the lines go there."""
    from ..io.progress import Progress
    from .main import cli_message

    parser = getattr(args, "command_parser", None)
    grasps = errors = 0
    bar = Progress(len(inputs), enabled=_show_progress(args.progress, len(inputs)),
                   label="synth", unit="inputs")
    with jsonl_output(args.jsonl) as out:
        try:
            for path in inputs:
                try:
                    depth = None if args.depth_pattern is None else \
                        _pattern_depth(path, args.depth_pattern)
                    grasp, traced, compile_ms = runner(path, depth)
                except (ValueError, OSError) as exc:
                    errors += 1
                    if isinstance(exc, OSError):
                        msg = f"{exc.strerror or exc}: {exc.filename or path}"
                    else:
                        msg = cli_message(str(exc), parser)
                    line = {"input": path, "status": "error", "error": msg}
                    text = f"{os.path.basename(path)}: error: {msg}"
                else:
                    grasps += bool(grasp.force_closure)
                    line = {"input": path, **_payload(grasp, traced, args.scale, compile_ms,
                                                      runner.gripper)}
                    text = (f"{os.path.basename(path)}: "
                            f"{'force closure' if grasp.force_closure else 'NO force closure'}"
                            f" m = {grasp.quality:.4f}, opening {grasp.opening:.6g} "
                            f"({grasp.status})")
                if out is not None:
                    out.write(json_text(line) + "\n")
                    if args.jsonl == "-":
                        out.flush()  # a line per input as it is done
                else:
                    print(text)
                bar.update(note=os.path.basename(path))
        finally:
            bar.close()
    if args.jsonl != "-":
        if out is not None:
            print(f"{len(inputs)} inputs: {grasps} with a force-closure grasp, "
                  f"{len(inputs) - grasps - errors} without, {errors} errors; "
                  f"jsonl: {args.jsonl}")
        else:
            print(f"{len(inputs)} inputs: {grasps} with a force-closure grasp, "
                  f"{len(inputs) - grasps - errors} without, {errors} errors")
    return EXIT_GRASP if grasps == len(inputs) else EXIT_NO_GRASP


def constraints_from_args(args, *, gripper=None) -> list:
    """The constraints the options give; with a ``gripper``, ``--max-opening`` is the
    gripper's (:mod:`fcgrasp.cli.gripper`), not a constraint of its own."""
    from ..closure import constraints as c

    gains = {}
    for name, value in args.gain or []:
        if name not in c.GAIN_NAMES:
            raise UsageError(f"--gain: unknown constraint {name!r}, expected one of "
                             f"{', '.join(c.GAIN_NAMES)}")
        gains[name] = value

    def kw(name):
        return {"gain": gains[name]} if name in gains else {}

    out = []
    if args.opening_goal is not None and args.max_opening is None:
        raise UsageError("--opening-goal: needs --max-opening")
    if args.max_opening is not None and gripper is None:
        out.append(c.MaxOpening(args.max_opening, goal=args.opening_goal, **kw("max_opening")))
    if args.min_opening is not None:
        out.append(c.MinOpening(args.min_opening, **kw("min_opening")))
    for f0, f1 in args.avoid or []:
        out.append(c.AvoidArc(f0, f1, **kw("avoid")))
    if args.prefer_center:
        out.append(c.NearCenter(**kw("center")))
    if args.prefer_flat:
        out.append(c.LowCurvature(**kw("flat")))
    unused = set(gains) - {x.name for x in out}
    if unused:
        raise UsageError(f"--gain: no {sorted(unused)[0]} constraint was given")
    return out


def run_demo(args) -> int:
    import time

    from ..geometry.contour import Contour
    from ..geometry.shapes import phone_outline
    from ..synthesis import synthesize
    from .compiling import compile_notice

    check_outputs([("--json", args.json, {}),
                   ("--plot", args.plot, {"stdout": False, "suffixes": PLOT_SUFFIXES})])
    check_synthesis_options(args, [])
    cold = compile_notice("demo")

    def once():
        t0 = time.perf_counter()
        contour = Contour.from_points(phone_outline(), harmonics=32)
        grasp = synthesize(contour, mu=args.mu, start=(0.12, 0.55), law=args.law,
                           target_quality=args.target_quality, max_iter=args.max_iter)
        return grasp, time.perf_counter() - t0

    grasp, first = once()
    compile_ms = 0.0
    if cold:  # again on the compiled kernels: the synthesis's own time
        grasp, again = once()
        compile_ms = max(0.0, 1e3 * (first - again))
    return _report(grasp, args, "demo (phone-like outline, 32 harmonics)", compile_ms=compile_ms)
