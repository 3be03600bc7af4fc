"""Shared pieces of the command line: argument types, errors, inputs, outputs.

Every subcommand lives in its own module of :mod:`fcgrasp.cli` with ``COMMANDS``
(its command names and one-line helps), ``register(parser, name)`` (fill the
command's parser, ``set_defaults(handler=run)``) and ``run(args) -> int``;
:mod:`fcgrasp.cli.main` lists the modules in ``COMMANDS``. Modules import the
library inside functions, so that a command loads only what it runs.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import json
import math
import os
import sys
import tempfile

from ..io.jsonsafe import finite_json

__all__ = ["UsageError", "EXIT_GRASP", "EXIT_NO_GRASP", "EXIT_USAGE", "fractions", "positive_int",
           "non_negative_int", "integer_at_least", "integer_in", "number", "arc", "gain", "roi",
           "write_json", "json_text", "finite_json", "jsonl_output", "check_output",
           "check_outputs", "check_folder_output", "expand_inputs", "add_law_options",
           "positive_number", "add_segmentation_options", "MAX_ITER", "MAX_STARTS",
           "PLOT_SUFFIXES", "SEGMENTATION_DEFAULTS"]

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


#: The largest ``--max-iter`` (a run records every iteration: 40 bytes each) and
#: ``--iterations-per-frame``.
MAX_ITER = 1_000_000
#: The largest ``--starts``.
MAX_STARTS = 100_000
#: The photo segmentation's default thresholds (:mod:`fcgrasp.images.photo`), here so that
#: a command's help does not load the image stack (a test keeps them equal).
SEGMENTATION_DEFAULTS = {"height_threshold": 8.0, "colour_threshold": 6.0}


def integer_in(low: int, high: int | None = None):
    """An argument type: an integer in ``[low, high]`` (no upper bound for ``None``)."""
    if high is not None:
        what = f"an integer from {low} to {high}"
    else:
        what = "a positive integer" if low == 1 else f"an integer >= {low}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return value

    return parse


def integer_at_least(low: int):
    """An argument type: an integer >= ``low``."""
    return integer_in(low)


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
    d = SEGMENTATION_DEFAULTS
    parser.add_argument("--height-threshold", type=positive_number, metavar="K",
                        help=f"{prefix}depth cue: object = more than K noise levels above the "
                        f"table (default {d['height_threshold']:g})")
    parser.add_argument("--colour-threshold", type=positive_number, metavar="K",
                        help=f"{prefix}colour cue: object = more than K noise levels from the "
                        f"paper's shading (default {d['colour_threshold']:g})")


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


def json_text(payload, *, indent=None) -> str:
    """Strict JSON (never a ``NaN`` token: see :func:`finite_json`)."""
    return json.dumps(finite_json(payload), indent=indent, allow_nan=False)


def write_json(path: str, payload: dict) -> None:
    """Write ``payload`` as JSON to ``path`` whole, or to standard output for ``"-"``."""
    from ..io.atomic import atomic_write_text

    text = json_text(payload, indent=2) + "\n"
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write_text(path, text)


@contextlib.contextmanager
def jsonl_output(path):
    """A stream for JSON lines: ``None`` (no path), standard output (``"-"``), or a file
    written whole -- it appears at ``path`` only when the block ends without an error."""
    from ..io.atomic import atomic_path

    if path is None:
        yield None
    elif path == "-":
        yield sys.stdout
        sys.stdout.flush()
    else:
        with atomic_path(path, suffix=".jsonl") as tmp:
            with open(tmp, "w", encoding="utf-8") as fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())


#: Suffixes of ``--plot`` (matplotlib's formats; no suffix: PNG).
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".jpg", ".jpeg", ".tif", ".tiff", ".webp",
                 ".eps", ".ps", ".pgf", ".raw", ".rgba")


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _writable_folder(folder: str) -> bool:
    """Whether a file can be created in ``folder`` (tried: permissions alone mislead root and
    read-only file systems)."""
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".fcgrasp-probe-"):
            return True
    except OSError:
        return False


def check_output(path: str | None, name: str, *, stdout: bool = True, suffixes=None,
                 inputs=()) -> None:
    """Check an output path before any work: raise :class:`UsageError` naming the option
    ``name`` and the user's ``path``.

    Parameters
    ----------
    stdout : bool
        ``"-"`` (standard output) is allowed.
    suffixes : tuple of str, optional
        The file suffixes of the format the option writes (no suffix is allowed too: the
        writer's default format).
    inputs : sequence of str
        The run's input files: an output must not be one of them.
    """
    if path is None:
        return
    if path == "-":
        if stdout:
            return
        raise UsageError(f"{name}: cannot write this to standard output ('-'); give a file")
    if not path.strip():
        raise UsageError(f"{name}: expected a file name, got {path!r}")
    if os.path.isdir(path):
        raise UsageError(f"{name}: {path!r} is a folder, expected a file")
    if os.path.exists(path) and not os.path.isfile(path):
        raise UsageError(f"{name}: {path!r} exists and is not a regular file")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{name}: the folder of {path!r} does not exist")
    if not _writable_folder(folder):
        raise UsageError(f"{name}: cannot write in the folder of {path!r}")
    suffix = os.path.splitext(path)[1].lower()
    if suffixes is not None and suffix and suffix not in suffixes:
        listed = ", ".join(suffixes[:-1]) + " or " + suffixes[-1] if len(suffixes) > 1 \
            else suffixes[0]
        raise UsageError(f"{name}: expected a file ending in {listed}, got {path!r}")
    for source in inputs:
        if _same_file(path, source):
            raise UsageError(f"{name}: {path!r} is an input of this run; refusing to "
                             "overwrite it")


def check_folder_output(path: str | None, name: str, *, inputs=()) -> None:
    """Check an output folder before any work (it may not exist yet: then its parent must);
    it must not be one of the ``inputs`` folders, whose files it would overwrite."""
    if path is None:
        return
    if not path.strip():
        raise UsageError(f"{name}: expected a folder, got {path!r}")
    if os.path.exists(path) and not os.path.isdir(path):
        raise UsageError(f"{name}: {path!r} exists and is not a folder")
    folder = path if os.path.isdir(path) else os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{name}: the folder of {path!r} does not exist")
    if not _writable_folder(folder):
        raise UsageError(f"{name}: cannot write in {folder!r}")
    for source in inputs:
        if _same_file(path, source):
            raise UsageError(f"{name}: {path!r} is the input folder; its files would be "
                             "overwritten")


def check_outputs(outputs, *, inputs=()) -> None:
    """:func:`check_output` for every ``(name, path, options)`` of ``outputs``, and no two
    outputs on the same file."""
    seen = {}
    for name, path, options in outputs:
        check_output(path, name, inputs=inputs, **options)
        if path is None or path == "-":
            continue
        key = os.path.realpath(path)
        if key in seen:
            raise UsageError(f"{name}: {path!r} is also the {seen[key]} output")
        seen[key] = name


def expand_inputs(patterns) -> list:
    """Command-line inputs with their globs expanded (for shells that do not), in order, each
    file once.

    A pattern (``*``, ``?``, ``[``) that is not itself a file stands for the files it
    matches (sorted); one that matches none is a usage error.
    """
    out, seen = [], set()
    for pattern in patterns:
        if any(c in pattern for c in "*?[") and not os.path.exists(pattern):
            matches = [m for m in sorted(glob.glob(pattern)) if os.path.isfile(m)]
            if not matches:
                raise UsageError(f"INPUT: no file matches {pattern!r}")
        else:
            matches = [pattern]
        for m in matches:
            key = os.path.normpath(m)
            if key not in seen:
                seen.add(key)
                out.append(m)
    return out


def add_law_options(p, *, default_law: str = "lm",
                    law_help: str = "control law (default lm: damped Gauss-Newton)",
                    default_quality: float | None = None) -> None:
    """``--mu --law --max-iter --target-quality --json --plot``, shared by the grasp commands
    (``default_quality``: the command's own default target quality, else the synthesis')."""
    from ..closure.laws import LAWS
    from ..synthesis.synthesize import DEFAULT_TARGET_QUALITY

    quality = DEFAULT_TARGET_QUALITY if default_quality is None else default_quality

    p.add_argument("--mu", type=number, default=0.364,
                   help="friction coefficient (default 0.364, alpha = 20 deg)")
    p.add_argument("--law", choices=sorted(LAWS), default=default_law, help=law_help)
    p.add_argument("--max-iter", type=integer_in(1, MAX_ITER), default=None, metavar="K",
                   help=f"iteration cap per start, at most {MAX_ITER} (default: the law's)")
    p.add_argument("--target-quality", type=number, default=quality,
                   metavar="Q", help=f"stop at quality m >= Q (default {quality})")
    p.add_argument("--json", metavar="PATH", help="write the result as JSON ('-': stdout)")
    p.add_argument("--plot", metavar="PATH",
                   help="write a figure (PNG; or PDF, SVG, ... by the suffix)")
