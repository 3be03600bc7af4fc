"""``fcgrasp`` command line.

Exit codes: 0 success (a force-closure grasp was found); 1 the run was fine but
found none (the JSON is still written, the reason in ``status`` and
``reason``); 2 bad input or usage, with a one-line message and no traceback.
Each subcommand is a module of this package (see :mod:`fcgrasp.cli.common`).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

from .common import EXIT_USAGE, UsageError

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommand modules, in the order of ``fcgrasp --help``.
COMMANDS = ("synth", "eval", "track", "reach")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``fcgrasp``."""
    from .. import __version__

    parser = _Parser(prog="fcgrasp", description="Two-finger force-closure grasps on "
                     "planar objects, found and tracked by control.")
    parser.add_argument("--version", action="version", version=f"fcgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        if importlib.util.find_spec(f"{__package__}.{name}") is not None:
            importlib.import_module(f"{__package__}.{name}").register(sub)
    return parser


def main(argv=None) -> int:
    """Run ``fcgrasp``; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_USAGE
        return args.handler(args)
    except (UsageError, ValueError) as exc:
        print(f"fcgrasp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"fcgrasp: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
