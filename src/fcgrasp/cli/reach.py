"""``fcgrasp reach``: synthesise a grasp while an arm-hand reaches for it (Section VII).

Without ``--robot`` a default robot (:func:`fcgrasp.manipulator.default_robot`:
a 3-link arm with two 2-link fingers) is sized by the object's bounding box and
placed below it, so that ``fcgrasp reach outline.csv`` works on any outline in
any units. Exit codes: 0 the fingertips reached a force-closure grasp; 1 the
run was fine but did not reach one (unreachable, joint limits, collision,
singular, no grasp: the JSON is still written, the reason in ``status``); 2 bad
input (a robot file whose fingers cannot open, a negative radius, ...).
"""

from __future__ import annotations

import math
import os

from .common import (EXIT_GRASP, EXIT_NO_GRASP, MAX_STARTS, PLOT_SUFFIXES, UsageError,
                     add_law_options, check_outputs, fractions, integer_in, number, positive_int,
                     write_json)
from .synth import add_constraint_options, check_synthesis_options, constraints_from_args, summary

__all__ = ["COMMANDS", "register", "run", "reach_summary", "MAX_STEPS", "MAX_FPS"]

COMMANDS = {"reach": "reach a grasp with an arm-hand while it is synthesised"}

#: The most simulated steps of a run after the synthesis (``--max-time / --dt``), and the
#: most synthesis iterations (each is an arm step too): a step costs about 0.4 ms in Python
#: and there are two runs (synchronised, sequential), so a run stays under a minute or so.
MAX_STEPS = 100_000
#: The largest ``--fps`` of an animation.
MAX_FPS = 1000


def _pair(text: str):
    import argparse

    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected VX,VY, got {text!r}")
    try:
        return tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers VX,VY, got {text!r}") from None


def register(p, _name: str = "reach") -> None:
    from ..manipulator.reaching import METRICS
    from ..manipulator.simulation import (DEFAULT_DT, DEFAULT_LAW, DEFAULT_MAX_TIME,
                                          DEFAULT_REACH_QUALITY, DEFAULT_TRACKING_LAW,
                                          PAIRINGS)

    p.description = ("Simulate an arm-hand pursuing the contact points while the synthesis moves "
                     "them (the paper's Section VII), against the sequential baseline "
                     "(synthesise, then reach).")
    p.add_argument("input", metavar="INPUT",
                   help="contour file (.csv x,y rows or .npy (N, 2)) or image")
    p.add_argument("--robot", metavar="FILE",
                   help="robot file (.json or .toml); default: a 3-link arm with two 2-link "
                   "fingers sized and placed for the object")
    p.add_argument("--start", type=fractions, metavar="F1,F2",
                   help="one synthesis start pair, fractions of the perimeter in [0, 1)")
    p.add_argument("--starts", type=integer_in(1, MAX_STARTS), metavar="N",
                   help="number of spread starts (default 32); the best run is played back")
    p.add_argument("--harmonics", type=positive_int, metavar="H",
                   help="EFD harmonics (default: chosen from the fit)")
    add_constraint_options(p)
    add_law_options(p, default_law=None, default_quality=DEFAULT_REACH_QUALITY,
                    law_help=f"synthesis law (default {DEFAULT_LAW}: eq. (18), whose bounded "
                    "steps give smooth references; a moving object is tracked with "
                    f"{DEFAULT_TRACKING_LAW}, the damped Gauss-Newton law, which follows "
                    "contacts whose curvature grows)")
    r = p.add_argument_group("reaching (Section VII)")
    r.add_argument("--animation", metavar="OUT",
                   help="write an animation of the synchronised reach (.gif or .mp4)")
    r.add_argument("--dt", type=number, default=DEFAULT_DT, metavar="S",
                   help=f"sampling time in seconds: one synthesis iteration and one arm step "
                   f"(default {DEFAULT_DT}; --max-time / --dt at most {MAX_STEPS} steps)")
    r.add_argument("--tolerance", type=number, metavar="D",
                   help="reach tolerance in object units (default 0.01 R, R = perimeter / 2 pi)")
    r.add_argument("--max-time", type=number, default=None, metavar="S",
                   help=f"simulated seconds allowed after the synthesis (default "
                   f"{DEFAULT_MAX_TIME:g}); with a moving object, the whole run")
    r.add_argument("--reach-gain", type=number, metavar="G",
                   help="gain of the reaching law, a rate in 1/s (default 5 for the damped "
                   "metric, 20 for the identity)")
    r.add_argument("--metric", choices=METRICS, default="damped",
                   help="metric of the reaching law: damped least squares (default) or the "
                   "paper's identity (Jacobian transpose)")
    r.add_argument("--pairing", choices=PAIRINGS, default="final",
                   help="pair the fingers with the final grasp (default) or the start contacts")
    r.add_argument("--trajectory", metavar="PATH",
                   help="write the synchronised run's joint angles (radians, robot file order) "
                   "and fingertip centres per tick (.csv or .npz)")
    r.add_argument("--no-sequential", action="store_true",
                   help="skip the sequential baseline")
    r.add_argument("--fps", type=integer_in(1, MAX_FPS), default=25, metavar="N",
                   help=f"animation frames per simulated second (default 25, at most {MAX_FPS})")
    m = p.add_argument_group("moving object (tracking, Section VI)")
    m.add_argument("--object-velocity", type=_pair, metavar="VX,VY",
                   help="translate the object at this velocity (units/s) while reaching")
    m.add_argument("--object-spin", type=number, metavar="DEG_S",
                   help="rotate the object about its centroid (deg/s) while reaching")
    p.set_defaults(handler=run, command_parser=p)


def reach_summary(result, title: str) -> str:
    """A few lines on a reach (the CLI's report)."""
    sync, seq = result.synchronised, result.sequential

    def t(x):
        return "not reached" if x is None else f"{x:.3f} s"

    lines = [f"{title}: {result.status} ({result.reason})"]
    if result.grasp is not None:
        lines.append(summary(result.grasp, "  grasp").replace("\n", "\n  "))
    else:
        f = result.final_frame
        fc = "force closure" if f.force_closure else "NO force closure"
        lines.append(f"  tracked grasp at the end: {fc}, m = {f.quality:.4f} ({f.status})")
    lines.append(f"  synthesis: {sync.synthesis_time_s:.3f} s simulated "
                 f"(dt = {result.dt:g} s per iteration)")
    lines.append(f"  time to grasp: synchronised {t(sync.time_to_grasp_s)}, sequential "
                 f"{t(None if seq is None else seq.time_to_grasp_s)}"
                 + ("" if seq is None else f" ({seq.status})"))
    if result.max_tracking_error is not None:
        lines.append(f"  max tracking error after catching up: {result.max_tracking_error:.4g} "
                     f"(tolerance {result.tolerance:.4g})")
    fingers = ", ".join(f"finger {f + 1} on contact {i + 1}" for i, f in enumerate(sync.fingers))
    lines.append(f"  {fingers}")
    if sync.min_clearance is not None:
        lines.append(f"  min clearance over the run: {sync.min_clearance:.4g} "
                     f"({sync.min_clearance_capsule})")
    if result.rejected:
        lines.append(f"  {len(result.rejected)} other grasps not gone for (JSON: rejected)")
    for i, p in enumerate(result.fingertips_final):
        lines.append(f"  fingertip on contact {i + 1} at the end: ({p[0]:.6g}, {p[1]:.6g})")
    return "\n".join(lines)


def _check_steps(args) -> None:
    """Bound the simulated steps before any work: ``--max-time / --dt`` of them."""
    from ..checks import positive
    from ..manipulator.simulation import DEFAULT_MAX_TIME, DEFAULT_REACH_QUALITY

    dt = positive(args.dt, "dt")
    max_time = DEFAULT_MAX_TIME if args.max_time is None else positive(args.max_time, "max_time")
    steps = math.ceil(max_time / dt)
    if steps > MAX_STEPS:
        raise UsageError(f"--dt: {max_time:g} s at --dt {dt:g} s is {steps:.3g} steps, at most "
                         f"{MAX_STEPS}; raise --dt or lower --max-time")
    if args.max_iter is not None and args.max_iter > MAX_STEPS:
        raise UsageError(f"--max-iter: at most {MAX_STEPS} for reach (every synthesis iteration "
                         f"is an arm step), got {args.max_iter}")


def run(args) -> int:
    from ..io.inputs import load_contour
    from ..io.video import OUTPUT_VIDEO_SUFFIXES
    from ..manipulator import ReachingLaw, default_robot, load_robot, reach
    from ..manipulator.export import TRAJECTORY_SUFFIXES, write_trajectory
    from .compiling import compile_notice

    inputs = [args.input] + ([args.robot] if args.robot else [])
    check_outputs([("--json", args.json, {}),
                   ("--plot", args.plot, {"stdout": False, "suffixes": PLOT_SUFFIXES}),
                   ("--animation", args.animation,
                    {"stdout": False, "suffixes": OUTPUT_VIDEO_SUFFIXES}),
                  ("--trajectory", args.trajectory,
                   {"stdout": False, "suffixes": TRAJECTORY_SUFFIXES})], inputs=inputs)
    if args.trajectory is not None and \
            os.path.splitext(args.trajectory)[1].lower() not in TRAJECTORY_SUFFIXES:
        raise UsageError(f"--trajectory: expected a .csv or .npz file, got {args.trajectory!r}")
    if args.animation is not None and \
            os.path.splitext(args.animation)[1].lower() not in OUTPUT_VIDEO_SUFFIXES:
        raise UsageError(f"--animation: expected a .gif or .mp4 file, got {args.animation!r}")
    _check_steps(args)
    if args.start is not None and args.starts is not None:
        raise UsageError("--start: give either --start or --starts, not both")
    moving = args.object_velocity is not None or args.object_spin is not None
    if moving and (args.starts is not None or args.pairing != "final"):
        raise UsageError("--object-velocity/--object-spin: --starts and --pairing apply to a "
                         "static object only")
    constraints = constraints_from_args(args)
    check_synthesis_options(args, constraints)
    controller = ReachingLaw(gain=args.reach_gain, metric=args.metric)
    robot = load_robot(args.robot) if args.robot else None
    compile_notice("reach" if moving else "synth")
    contour = load_contour(args.input, harmonics=args.harmonics)
    if robot is None:
        robot = default_robot(contour)
    if moving:
        result = _run_moving(args, contour, robot, controller, constraints)
    else:
        options = {}
        if args.start is not None:
            options["start"] = args.start
        if args.starts is not None:
            options["starts"] = args.starts
        result = reach(contour, mu=args.mu, robot=robot, law=args.law,
                       controller=controller, dt=args.dt, tolerance=args.tolerance,
                       max_time=args.max_time, sequential=not args.no_sequential,
                       pairing=args.pairing, target_quality=args.target_quality,
                       max_iter=args.max_iter, constraints=constraints, **options)
    if args.json:
        write_json(args.json, result.to_dict())
    if args.plot:
        from ..plots import save_figure
        from ..plots.manipulator import plot_reach

        save_figure(plot_reach(result), args.plot)
    if args.trajectory:
        write_trajectory(result, args.trajectory)
    if args.animation:
        from ..plots.manipulator import save_animation

        save_animation(result, args.animation, fps=args.fps)
    if args.json != "-":
        print(reach_summary(result, os.path.basename(args.input)))
        if args.robot is None:
            b = robot.base
            print(f"  robot: default, arm {', '.join(f'{v:.4g}' for v in robot.arm_lengths)}, "
                  f"base at ({b[0]:.4g}, {b[1]:.4g}) facing {math.degrees(b[2]):.0f} deg")
        for name, path in (("figure", args.plot), ("animation", args.animation),
                           ("trajectory", args.trajectory)):
            if path:
                print(f"  {name}: {path}")
    return EXIT_GRASP if result.reached else EXIT_NO_GRASP


def _run_moving(args, contour, robot, controller, constraints):
    from ..geometry.motion import rigid_motion
    from ..manipulator import reach_moving
    from ..manipulator.simulation import DEFAULT_MAX_TIME, DEFAULT_REACH_QUALITY

    others = [c for c in constraints if c.name != "max_opening"]
    if others:
        raise UsageError(f"--{others[0].name.replace('_', '-')}: a moving object takes "
                         "--max-opening only")
    cap = next((c for c in constraints if c.name == "max_opening"), None)
    extra = {} if cap is None or cap.goal is None else {"opening_goal": cap.goal}
    spin = math.radians(args.object_spin) if args.object_spin is not None else 0.0
    motion = rigid_motion(contour, velocity=args.object_velocity or (0.0, 0.0),
                          angular_velocity=spin)
    duration = DEFAULT_MAX_TIME if args.max_time is None else args.max_time
    # the static reach's default target is where its played-back synthesis stops; a moving
    # object is tracked at the tracker's own target unless another one is asked for
    tracked = None if args.target_quality == DEFAULT_REACH_QUALITY else args.target_quality
    return reach_moving(motion, mu=args.mu, duration=duration, robot=robot, start=args.start,
                        law=args.law, max_opening=None if cap is None else cap.d_max,
                        controller=controller,
                        dt=args.dt, tolerance=args.tolerance,
                        sequential=not args.no_sequential, target_quality=tracked,
                        **extra)
