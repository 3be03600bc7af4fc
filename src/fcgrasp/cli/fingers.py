"""``fcgrasp synth --fingers N``: a grasp of ``N`` point fingers (``N > 2``) on one input.

``--fingers 2`` (the default) is the pair synthesis of :mod:`fcgrasp.cli.synth`, unchanged
but for ``epsilon`` (the Ferrari-Canny quality) beside ``quality`` in its JSON. For more
fingers the JSON has ``contacts`` with ``N`` entries (``theta_deg`` null: the pair's errors
have no meaning there), ``fingers``, ``epsilon`` and ``quality`` (= ``epsilon``). The
constraints carry over: ``--max-opening`` bounds the span, ``--min-opening`` the spacing,
``--avoid`` every contact. Exit codes: 0 a grasp, 1 none (also when ``N`` fingers cannot be
held ``--min-opening`` apart, with the reason), 2 bad usage: a gripper option (they describe
a parallel-jaw hand or its two fingertips), a soft preference, ``--start``, several inputs.
"""

from __future__ import annotations

import math
import os

from .common import (EXIT_GRASP, EXIT_NO_GRASP, PLOT_SUFFIXES, UsageError, check_outputs,
                     integer_in)

__all__ = ["add_fingers_option", "run_fingers", "finger_summary", "pair_epsilon",
           "refuse_pair_options", "check_track_fingers"]

_PAIR_ONLY = (("--gripper", "gripper"), ("--jaw", "jaw"), ("--clearance", "clearance"),
              ("--jaw-depth", "jaw_depth"), ("--finger-radius", "finger_radius"),
              ("--prefer-center", "prefer_center"), ("--prefer-flat", "prefer_flat"),
              ("--start", "start"), ("--jsonl", "jsonl"), ("--depth-pattern", "depth_pattern"))
#: The options of ``fcgrasp track`` that describe two fingers, or draw two (the figure
#: draws a pair's contacts and m; the video overlay draws N).
_PAIR_ONLY_TRACK = _PAIR_ONLY[:7] + (("--plot", "plot"),)


def add_fingers_option(p) -> None:
    """Add ``--fingers N`` to a parser."""
    from ..closure.wrenches import MAX_FINGERS

    p.add_argument("--fingers", type=integer_in(2, MAX_FINGERS), default=2, metavar="N",
                   help=f"number of point fingers (default 2; at most {MAX_FINGERS}); more "
                   "than 2: the Ferrari-Canny quality epsilon, contacts on N points")


def pair_epsilon(grasp) -> float | None:
    """The Ferrari-Canny quality of a two-finger grasp's contacts on one contour; ``None``
    for a grasp across a rim or inside a hole (its contacts on other curves)."""
    from ..closure.wrenches import epsilon

    if getattr(grasp, "kind", "external") != "external":
        return None
    return float(epsilon(grasp.contour, grasp.s, mu=grasp.mu))


def finger_summary(grasp, title: str) -> str:
    """The text report of an ``N``-finger grasp."""
    lines = [f"{title}: {'force closure' if grasp.force_closure else 'NO force closure'} "
             f"({grasp.status}: {grasp.reason})",
             f"  {grasp.fingers} fingers   epsilon = {grasp.epsilon:.4f}   mu = {grasp.mu:g} "
             f"(alpha = {math.degrees(grasp.alpha):.2f} deg)   law = {grasp.law}",
             f"  iterations = {grasp.iterations} (all {grasp.n_starts} starts: "
             f"{grasp.total_iterations})   time = {1e3 * grasp.elapsed_s:.2f} ms",
             f"  span = {grasp.opening:.6g}   contour: length {grasp.contour.length:.6g}, "
             f"{grasp.contour.harmonics} harmonics"]
    for c in grasp.constraints:
        value = c["value"]
        value = ", ".join(f"{v:.4g}" for v in value) if isinstance(value, list) else \
            f"{value:.6g}"
        lines.append(f"  constraint {c['name']}: {value} (limit {c['limit']}) "
                     f"{'holds' if c['holds'] else 'VIOLATED'}")
    for i in range(grasp.fingers):
        p, n = grasp.points[i], grasp.normals[i]
        lines.append(f"  contact {i + 1}: s/L = {grasp.fractions[i]:.4f}  point = "
                     f"({p[0]:.6g}, {p[1]:.6g})  normal = ({n[0]:.4f}, {n[1]:.4f})")
    return "\n".join(lines)


def refuse_pair_options(args, flags=_PAIR_ONLY) -> None:
    """Exit 2 (a :class:`UsageError`) for an option of ``flags`` given with
    ``--fingers N > 2``."""
    for flag, name in flags:
        if getattr(args, name, None) not in (None, False):
            raise UsageError(f"{flag}: is for two fingers (a parallel-jaw or two-fingertip "
                             f"hand); --fingers {args.fingers} models point fingers")
    if args.law == "tanh":
        raise UsageError("--law: the n-finger law is lm or gradient, not tanh")


def check_track_fingers(args) -> None:
    """The usage checks of ``fcgrasp track --fingers N > 2``: no gripper option, soft
    preference, ``--plot`` (it draws a pair), tanh law or
    ``--target-quality`` (the pair's ``m``)."""
    from ..synthesis.synthesize import DEFAULT_TARGET_QUALITY

    refuse_pair_options(args, _PAIR_ONLY_TRACK)
    if args.target_quality != DEFAULT_TARGET_QUALITY:
        raise UsageError(f"--target-quality: the quality m of a pair; with --fingers "
                         f"{args.fingers} every frame runs --iterations-per-frame iterations")


def run_fingers(args, constraints) -> int:
    """Synthesise an ``args.fingers``-finger grasp on ``args.input`` (one input)."""
    from ..io.images import IMAGE_SUFFIXES
    from ..io.inputs import load_input
    from ..synthesis.multi import synthesize_fingers
    from .common import expand_inputs, write_json
    from .compiling import compile_notice
    from .objects import frame_constraints, object_kwargs

    refuse_pair_options(args)
    inputs = expand_inputs(args.input)
    if len(inputs) > 1:
        raise UsageError(f"--fingers: one input at a time for more than two fingers, got "
                         f"{len(inputs)}")
    check_outputs([("--json", args.json, {}),
                   ("--plot", args.plot, {"stdout": False, "suffixes": PLOT_SUFFIXES})],
                  inputs=inputs)
    image = os.path.splitext(str(inputs[0]))[1].lower() in IMAGE_SUFFIXES
    compile_notice("fingers_image" if image else "fingers")
    contour, traced = load_input(inputs[0], harmonics=args.harmonics, depth=args.depth,
                                 roi=args.roi, height_threshold=args.height_threshold,
                                 colour_threshold=args.colour_threshold, **object_kwargs(args))
    grasp = synthesize_fingers(contour, fingers=args.fingers, mu=args.mu, starts=args.starts,
                               law=args.law, max_iter=args.max_iter,
                               constraints=list(constraints) + frame_constraints(traced))
    payload = grasp.to_dict()
    if args.json:
        write_json(args.json, payload)
    if args.plot:
        from ..plots import save_figure

        save_figure(grasp.plot(), args.plot)
    if args.json != "-":
        print(finger_summary(grasp, os.path.basename(inputs[0])))
        if args.plot:
            print(f"  figure: {args.plot}")
    return EXIT_GRASP if grasp.force_closure else EXIT_NO_GRASP
