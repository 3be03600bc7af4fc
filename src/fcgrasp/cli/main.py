"""``fcgrasp`` command line: ``synth`` and ``demo``.

Exit codes: 0 a force-closure grasp was found; 1 the run was fine but found no
force-closure grasp (the JSON is still written, the reason in ``status`` and
``reason``); 2 bad input or usage, with a one-line message and no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

__all__ = ["main", "build_parser"]

EXIT_GRASP = 0
EXIT_NO_GRASP = 1
EXIT_USAGE = 2


class UsageError(Exception):
    """Bad input or usage: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


def _fractions(text: str):
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected F1,F2, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers F1,F2, got {text!r}") from None
    return values


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _arc(text: str):
    parts = text.split(":")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected F1:F2, got {text!r}")
    try:
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two fractions F1:F2, got {text!r}") from None


def _gain(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=GAIN, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number after {name}=, got {value!r}") from None


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``fcgrasp``."""
    from .. import __version__
    from ..closure.laws import LAWS
    from ..synthesis.synthesize import DEFAULT_STARTS, DEFAULT_TARGET_QUALITY

    parser = _Parser(prog="fcgrasp", description="Two-finger force-closure grasps on "
                     "planar objects, found by control.")
    parser.add_argument("--version", action="version", version=f"fcgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    def common(p):
        p.add_argument("--mu", type=_number, default=0.364,
                       help="friction coefficient (default 0.364, alpha = 20 deg)")
        p.add_argument("--law", choices=sorted(LAWS), default="lm",
                       help="control law (default lm: damped Gauss-Newton)")
        p.add_argument("--max-iter", type=_positive_int, default=None, metavar="K",
                       help="iteration cap per start (default: the law's)")
        p.add_argument("--target-quality", type=_number, default=DEFAULT_TARGET_QUALITY,
                       metavar="Q", help=f"stop at quality m >= Q (default {DEFAULT_TARGET_QUALITY})")
        p.add_argument("--json", metavar="PATH", help="write the result as JSON ('-': stdout)")
        p.add_argument("--plot", metavar="PATH", help="write a figure like Fig. 5 (PNG)")

    synth = sub.add_parser("synth", help="find a force-closure grasp on an outline")
    synth.add_argument("input", metavar="INPUT",
                       help="contour file (.csv x,y rows or .npy (N, 2)) or image")
    synth.add_argument("--start", type=_fractions, metavar="F1,F2",
                       help="one start pair, fractions of the perimeter in [0, 1)")
    synth.add_argument("--starts", type=_positive_int, metavar="N",
                       help=f"number of spread starts (default {DEFAULT_STARTS})")
    synth.add_argument("--harmonics", type=_positive_int, metavar="H",
                       help="EFD harmonics (default: chosen from the fit)")
    cons = synth.add_argument_group("constraints (Section V)")
    cons.add_argument("--max-opening", type=_number, metavar="D",
                      help="maximal finger opening d_max (hard)")
    cons.add_argument("--opening-goal", type=_number, metavar="D",
                      help="opening the d_max constraint drives to (default d_max / 2)")
    cons.add_argument("--min-opening", type=_number, metavar="D",
                      help="minimal finger opening (hard)")
    cons.add_argument("--prefer-center", action="store_true",
                      help="rank grasps by how near their midpoint is to the centroid (soft)")
    cons.add_argument("--prefer-flat", action="store_true",
                      help="rank grasps by low curvature at the contacts (soft)")
    cons.add_argument("--avoid", type=_arc, action="append", metavar="F1:F2",
                      help="keep the contacts out of this arc of perimeter fractions "
                      "(repeatable; F2 < F1 wraps through 0)")
    cons.add_argument("--gain", type=_gain, action="append", metavar="NAME=G",
                      help="gain of a constraint as a multiple of the force-closure gain "
                      "(> 1, eq. (20)); NAME in max_opening, min_opening, avoid, center, flat")
    common(synth)

    demo = sub.add_parser("demo", help="the phone example of the paper's Fig. 5")
    common(demo)
    demo.set_defaults(plot="fcgrasp-demo.png")
    return parser


def _write_json(path: str, payload: dict) -> None:
    from ..io.atomic import atomic_write_text

    text = json.dumps(payload, indent=2) + "\n"
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write_text(path, text)


def _check_output(path: str | None, name: str) -> None:
    if path is None or path == "-":
        return
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{name}: the folder of {path!r} does not exist")


def _summary(grasp, title: str) -> str:
    lines = [f"{title}: {'force closure' if grasp.force_closure else 'NO force closure'} "
             f"({grasp.status}: {grasp.reason})",
             f"  quality m = {grasp.quality:.4f}   mu = {grasp.mu:g} "
             f"(alpha = {math.degrees(grasp.alpha):.2f} deg)   law = {grasp.law}",
             f"  iterations = {grasp.iterations} (all {grasp.n_starts} starts: "
             f"{grasp.total_iterations})   time = {1e3 * grasp.elapsed_s:.2f} ms",
             f"  opening = {grasp.opening:.6g}   contour: length {grasp.contour.length:.6g}, "
             f"{grasp.contour.harmonics} harmonics"]
    for c in grasp.constraints:
        limit = "" if c["limit"] is None else f" (limit {c['limit']})"
        value = c["value"]
        value = ", ".join(f"{v:.4g}" for v in value) if isinstance(value, list) else f"{value:.6g}"
        lines.append(f"  constraint {c['name']}: {value}{limit} "
                     f"{'holds' if c['holds'] else 'VIOLATED'}")
    for i in range(2):
        p, n = grasp.points[i], grasp.normals[i]
        lines.append(f"  contact {i + 1}: s/L = {grasp.fractions[i]:.4f}  point = "
                     f"({p[0]:.6g}, {p[1]:.6g})  normal = ({n[0]:.4f}, {n[1]:.4f})  "
                     f"theta = {math.degrees(grasp.theta[i]):.3f} deg")
    return "\n".join(lines)


def _report(grasp, args, title: str) -> int:
    if args.json:
        _write_json(args.json, grasp.to_dict())
    if args.plot:
        from ..plots import plot_synthesis, save_figure

        save_figure(plot_synthesis(grasp), args.plot)
    if args.json != "-":
        print(_summary(grasp, title))
        if args.plot:
            print(f"  figure: {args.plot}")
    return EXIT_GRASP if grasp.force_closure else EXIT_NO_GRASP


def _synth(args) -> int:
    from ..io.inputs import load_contour
    from ..synthesis import synthesize

    _check_output(args.json, "--json")
    _check_output(args.plot, "--plot")
    if args.start is not None and args.starts is not None:
        raise UsageError("--start: give either --start or --starts, not both")
    constraints = _constraints(args)
    contour = load_contour(args.input, harmonics=args.harmonics)
    grasp = synthesize(contour, mu=args.mu, start=args.start, starts=args.starts,
                       law=args.law, target_quality=args.target_quality,
                       max_iter=args.max_iter, constraints=constraints)
    return _report(grasp, args, os.path.basename(args.input))


def _constraints(args) -> list:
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
    if args.max_opening is not None:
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


def _demo(args) -> int:
    from ..geometry.contour import Contour
    from ..geometry.shapes import phone_outline
    from ..synthesis import synthesize

    _check_output(args.json, "--json")
    _check_output(args.plot, "--plot")
    contour = Contour.from_points(phone_outline(), harmonics=32)
    grasp = synthesize(contour, mu=args.mu, start=(0.12, 0.55), law=args.law,
                       target_quality=args.target_quality, max_iter=args.max_iter)
    return _report(grasp, args, "demo (phone-like outline, 32 harmonics)")


def main(argv=None) -> int:
    """Run ``fcgrasp``; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_USAGE
        handler = {"synth": _synth, "demo": _demo}[args.command]
        return handler(args)
    except UsageError as exc:
        print(f"fcgrasp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:
        print(f"fcgrasp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"fcgrasp: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
