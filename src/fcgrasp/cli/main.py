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

__all__ = ["main", "build_parser", "cli_message", "COMMANDS"]

#: Subcommand modules, in the order of ``fcgrasp --help``.
COMMANDS = ("synth", "eval", "track", "reach")


#: Library argument names that stand for a command's positional input.
_INPUT_NAMES = ("input", "path", "source", "xy", "image", "points")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


def _flags(parser: argparse.ArgumentParser) -> dict:
    """Library argument name -> how the command line spells it (``max_iter`` -> ``--max-iter``,
    a positional -> its metavariable)."""
    out = {}
    for action in parser._actions:  # argparse keeps no public list of its actions
        if action.option_strings:
            out[action.dest] = max(action.option_strings, key=len)
        elif action.dest not in ("help", "command"):
            name = action.metavar or action.dest.upper()
            out[action.dest] = name
            if action.dest in ("input", "folder"):
                out.update({alias: name for alias in _INPUT_NAMES if alias not in out})
    return out


def cli_message(message: str, parser: argparse.ArgumentParser | None) -> str:
    """A library error with its argument name replaced by the command's flag for it.

    The library names arguments as Python does (``max_iter: expected ...``); the
    command line says ``--max-iter: expected ...``.
    """
    name, sep, rest = message.partition(":")
    if not sep or parser is None or " " in name.strip():
        return message
    flag = _flags(parser).get(name.strip())
    return f"{flag}:{rest}" if flag else message


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``fcgrasp``."""
    from ..version import __version__

    parser = _Parser(prog="fcgrasp", description="Two-finger force-closure grasps on "
                     "planar objects, found and tracked by control.")
    parser.add_argument("--version", action="version", version=f"fcgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        if importlib.util.find_spec(f"{__package__}.{name}") is not None:
            importlib.import_module(f"{__package__}.{name}").register(sub)
    parser.commands = dict(sub.choices)  # command name -> its parser (for error messages)
    return parser


def main(argv=None) -> int:
    """Run ``fcgrasp``; returns the exit code."""
    parser = build_parser()
    command = None
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_USAGE
        command = parser.commands.get(args.command)
        return args.handler(args)
    except UsageError as exc:
        print(f"fcgrasp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:
        print(f"fcgrasp: error: {cli_message(str(exc), command)}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"fcgrasp: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
