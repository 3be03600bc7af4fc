"""Shared pieces of the command line: argument types, errors, outputs.

Every subcommand lives in its own module of :mod:`fcgrasp.cli` with
``register(subparsers, options)`` (add its parser, ``set_defaults(handler=run)``)
and ``run(args) -> int``; :mod:`fcgrasp.cli.main` lists them in ``COMMANDS``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

__all__ = ["UsageError", "EXIT_GRASP", "EXIT_NO_GRASP", "EXIT_USAGE", "fractions", "positive_int",
           "non_negative_int", "integer_at_least", "number", "arc", "gain", "roi", "write_json", "check_output", "add_law_options",
           "positive_number", "add_segmentation_options"]

EXIT_GRASP = 0
EXIT_NO_GRASP = 1
EXIT_USAGE = 2


class UsageError(Exception):
    """Bad input or usage: printed as one line, exit code 2."""


def fractions(text: str):
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected F1,F2, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers F1,F2, got {text!r}") from None
    return values


def integer_at_least(low: int):
    """An argument type: an integer >= ``low``."""
    what = "a positive integer" if low == 1 else f"an integer >= {low}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return value

    return parse


positive_int = integer_at_least(1)
non_negative_int = integer_at_least(0)


def number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_number(text: str) -> float:
    value = number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def add_segmentation_options(parser, *, prefix: str = "") -> None:
    """``--height-threshold`` and ``--colour-threshold`` of the photo segmentation.

    ``prefix`` starts their help (e.g. ``"cornell: "`` where they apply to one case).
    """
    from ..images.photo import COLOUR_THRESHOLD, HEIGHT_THRESHOLD

    parser.add_argument("--height-threshold", type=positive_number, metavar="K",
                        help=f"{prefix}depth cue: object = more than K noise levels above the "
                        f"table (default {HEIGHT_THRESHOLD:g})")
    parser.add_argument("--colour-threshold", type=positive_number, metavar="K",
                        help=f"{prefix}colour cue: object = more than K noise levels from the "
                        f"paper's shading (default {COLOUR_THRESHOLD:g})")


def arc(text: str):
    parts = text.split(":")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected F1:F2, got {text!r}")
    try:
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two fractions F1:F2, got {text!r}") from None


def roi(text: str):
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X0,Y0,X1,Y1, got {text!r}") from None
    if len(values) != 4:
        raise argparse.ArgumentTypeError(f"expected X0,Y0,X1,Y1, got {text!r}")
    return values


def gain(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=GAIN, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number after {name}=, got {value!r}") from None


def write_json(path: str, payload: dict) -> None:
    from ..io.atomic import atomic_write_text

    text = json.dumps(payload, indent=2) + "\n"
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write_text(path, text)


def check_output(path: str | None, name: str) -> None:
    if path is None or path == "-":
        return
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{name}: the folder of {path!r} does not exist")




def add_law_options(p, *, default_law: str = "lm",
                    law_help: str = "control law (default lm: damped Gauss-Newton)") -> None:
    """``--mu --law --max-iter --target-quality --json --plot``, shared by the grasp commands."""
    from ..closure.laws import LAWS
    from ..synthesis.synthesize import DEFAULT_TARGET_QUALITY

    p.add_argument("--mu", type=number, default=0.364,
                   help="friction coefficient (default 0.364, alpha = 20 deg)")
    p.add_argument("--law", choices=sorted(LAWS), default=default_law, help=law_help)
    p.add_argument("--max-iter", type=positive_int, default=None, metavar="K",
                   help="iteration cap per start (default: the law's)")
    p.add_argument("--target-quality", type=number, default=DEFAULT_TARGET_QUALITY,
                   metavar="Q", help=f"stop at quality m >= Q (default {DEFAULT_TARGET_QUALITY})")
    p.add_argument("--json", metavar="PATH", help="write the result as JSON ('-': stdout)")
    p.add_argument("--plot", metavar="PATH", help="write a figure (PNG)")
