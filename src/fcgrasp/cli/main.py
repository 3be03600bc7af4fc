"""``fcgrasp`` command line.

Exit codes: 0 success (a force-closure grasp was found); 1 the run was fine but
found none (the JSON is still written, the reason in ``status`` and
``reason``); 2 bad input or usage, with a one-line message and no traceback.
An interrupted run removes its unfinished outputs and exits 130 (Ctrl-C) or
143 (SIGTERM) with one line; a closed standard output (``fcgrasp ... | head``)
ends the run quietly with 141, the code of a process killed by SIGPIPE.
Each subcommand is a module of this package (see :mod:`fcgrasp.cli.common`).

Only the chosen command's options are built, so that ``fcgrasp --help`` and a
command that needs neither images nor figures never import them.

A command line runs BLAS on one thread (:data:`BLAS_THREADS`, unless the environment
says otherwise): fcgrasp's linear algebra is small (a table fit of a few thousand
pixels by ten terms, 6 x 6 normal equations), where BLAS threads gain nothing and, spinning
after each call, take the cores from the compiled kernels' own threads and from other
processes (``benchmarks/bench_images.py``: 192 against 87 ms per Cornell photo with one
other busy process). Worker processes started by the command inherit it.

The kernels (:mod:`fcgrasp._kernels`) are reached only through the commands' modules and
:mod:`fcgrasp._kernels.cache`; conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import importlib
import os
import signal
import sys
import threading
import time

from .common import EXIT_USAGE, UsageError

__all__ = ["main", "run", "build_parser", "cli_message", "COMMANDS", "EXIT_INTERRUPTED",
           "EXIT_TERMINATED", "EXIT_BROKEN_PIPE", "BLAS_THREADS"]

#: Subcommand modules, in the order of ``fcgrasp --help``; each lists its commands and their
#: one-line help in ``COMMANDS`` and fills a command's parser with ``register(parser, name)``.
COMMANDS = ("synth", "batch", "eval", "track", "reach")

#: Ctrl-C (128 + SIGINT), SIGTERM (128 + SIGTERM), a closed standard output (128 + SIGPIPE).
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
EXIT_BROKEN_PIPE = 141

#: Thread-count variables of the BLAS libraries numpy and scipy may load, set to 1 for a
#: command line before numpy is imported (kept when the environment sets them).
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")

#: Library argument names that stand for a command's positional input.
_INPUT_NAMES = ("input", "path", "source", "xy", "image", "points")


class _Parser(argparse.ArgumentParser):
    """No prefix matching (``--json`` is never ``--jsonl``) and one-line errors."""

    def __init__(self, *args, **kwargs):
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, no usage dump
        raise UsageError(message)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that unfinished outputs are removed on the way out
    (a ``BaseException``, like ``KeyboardInterrupt``: no ``except Exception`` swallows it)."""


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


def _command_modules() -> dict:
    """Command name -> (its module, its one-line help), in the order of ``--help``."""
    out = {}
    for module in COMMANDS:
        mod = importlib.import_module(f"{__package__}.{module}")
        out.update({name: (mod, help) for name, help in mod.COMMANDS.items()})
    return out


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``fcgrasp``.

    Parameters
    ----------
    command : str, optional
        Build the options of this command only (the others keep their name and
        help); default all of them.
    """
    from ..version import __version__

    parser = _Parser(prog="fcgrasp", description="Two-finger force-closure grasps on "
                     "planar objects, found and tracked by control.")
    parser.add_argument("--version", action="version", version=f"fcgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (mod, help) in _command_modules().items():
        p = sub.add_parser(name, help=help)
        if command is None or command == name:
            mod.register(p, name)
    parser.commands = dict(sub.choices)  # command name -> its parser (for error messages)
    return parser


def _chosen(argv) -> str | None:
    """The command word of ``argv`` (the first argument that is not an option: the top
    level has only ``--help`` and ``--version``, which take no value)."""
    return next((a for a in argv if not a.startswith("-")), None)


def in_fragile_frame(frame) -> bool:
    """Whether a signal's exception raised in ``frame`` would be mangled: it runs the
    kernels' compiler's loading of a cached kernel
    (:func:`fcgrasp._kernels.cache.in_fragile_frame`; ``False`` while no kernel is loaded)."""
    cache = sys.modules.get(f"{__package__.rpartition('.')[0]}._kernels.cache")
    return cache is not None and cache.in_fragile_frame(frame)


@contextlib.contextmanager
def _signals():
    """SIGTERM raises :class:`Terminated` while the command runs (main thread only), so that
    the atomic outputs' clean-up runs; the previous handler is restored after.

    A signal's exception raised while a finalizer (``__del__``, a weakref callback) runs is
    printed and dropped by Python ("Exception ignored in ..."), and the run would go on: such
    a :class:`Terminated` or ``KeyboardInterrupt`` is delivered again (the signal sent once
    more, from another thread), so that it lands outside the finalizer; so is one that lands
    while a cached kernel is unpickled (:func:`in_fragile_frame`).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    in_hook = threading.Event()

    def later(signum):
        """Send ``signum`` again from another thread, a moment later."""
        def send():
            time.sleep(0.001)
            os.kill(os.getpid(), signum)

        threading.Thread(target=send, daemon=True).start()

    def handler(error):
        def handle(signum, frame):
            if in_hook.is_set() or in_fragile_frame(frame):  # raised here it would be
                later(signum)  # dropped or mangled: once more, later
                return
            raise error()
        return handle

    def unraisable(info):
        signum = (signal.SIGTERM if isinstance(info.exc_value, Terminated) else
                  signal.SIGINT if isinstance(info.exc_value, KeyboardInterrupt) else None)
        if signum is None:
            hook(info)
            return
        in_hook.set()
        try:
            later(signum)
        finally:
            in_hook.clear()

    previous = signal.signal(signal.SIGTERM, handler(Terminated))
    interrupt = signal.getsignal(signal.SIGINT)
    if interrupt is signal.default_int_handler:   # Ctrl-C as Python's, but never dropped
        signal.signal(signal.SIGINT, handler(KeyboardInterrupt))
    hook, sys.unraisablehook = sys.unraisablehook, unraisable
    try:
        yield
    finally:
        sys.unraisablehook = hook
        signal.signal(signal.SIGTERM, previous)
        if interrupt is signal.default_int_handler:
            signal.signal(signal.SIGINT, interrupt)


def _load_compiler(command: str) -> None:
    """The last of a command line's start-up: the kernels' compiler loads its registries (once
    per process), for a command that runs compiled kernels
    (:func:`fcgrasp._kernels.cache.load_registries`)."""
    from .._kernels.cache import KERNELS, load_registries

    if command in KERNELS:
        load_registries()


def _quiet_stdout() -> None:
    """After a broken pipe: point standard output at /dev/null, so that the interpreter's
    last flush does not complain (the recipe of Python's ``signal`` documentation)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return  # not a real file (a test's capture): nothing is flushed at exit
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _run(argv, starting: bool = False) -> int:
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    parser = build_parser(_chosen(argv) or "")
    command = None
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_USAGE
        command = parser.commands.get(args.command)
        if starting:  # a command line's start-up is over (see main)
            _load_compiler(args.command)
            gc.freeze()
            gc.enable()
        return args.handler(args)
    except UsageError as exc:
        print(f"fcgrasp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:
        print(f"fcgrasp: error: {cli_message(str(exc), command)}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        raise
    except OSError as exc:
        print(f"fcgrasp: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return EXIT_USAGE


def _interrupted(argv, message: str) -> None:
    print(f"fcgrasp: {message}", file=sys.stderr)
    if argv is None:
        # a real command line, about to exit: objects the interrupt left half-built (a
        # reader stopped inside its __init__) may complain from __del__ at exit; the one
        # line above already says why the run ended
        sys.unraisablehook = lambda unraisable: None


def main(argv=None) -> int:
    """Run ``fcgrasp`` (``argv``: default the command line); returns the exit code.

    Notes
    -----
    A command line (``argv`` None: a process that exits after it) imports the command's
    modules and the kernels' compiler (:mod:`fcgrasp._kernels`): hundreds of thousands of
    objects that live until the exit, which the cyclic garbage collector would walk again
    and again while they are built, and once more at the exit (about a fifth of a short
    run's time, ``benchmarks/bench_startup.py``). So collection is off while the command
    starts up; once its options are parsed (its modules imported) and, for a command that
    runs compiled kernels, the compiler has loaded its typing and lowering registries (which it
    does once per process, on the first compiled call: another hundred thousand objects,
    which the collector walked some 150 times during that call), what start-up built is
    frozen (:func:`gc.freeze`: collections skip it) and collection is on again for the
    work, which may be long (a batch, a track); at the exit everything is frozen, so that
    the interpreter does not walk it once more before the process ends. A call from Python
    (``argv`` given) leaves the collector alone.
    """
    real = argv is None
    if real:
        gc.disable()
        for name in BLAS_THREADS:
            os.environ.setdefault(name, "1")
    try:
        with _signals():
            return _run(argv, starting=real)
    except KeyboardInterrupt:
        _interrupted(argv, "interrupted")
        return EXIT_INTERRUPTED
    except Terminated:
        _interrupted(argv, "terminated")
        return EXIT_TERMINATED
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    finally:
        if real:
            gc.freeze()
            gc.enable()


def _flushed(code: int) -> int:
    """Flush the standard streams as the interpreter's exit would; a standard output closed
    by its reader ends the run with :data:`EXIT_BROKEN_PIPE`, quietly (as in :func:`main`)."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _quiet_stdout()
        code = EXIT_BROKEN_PIPE
    except (AttributeError, OSError, ValueError):
        pass  # no standard output, or a closed one
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()
    return code


def run() -> None:
    """The command line's entry point (the ``fcgrasp`` script, ``python -m fcgrasp``):
    :func:`main`, then the exit without the interpreter's tear-down.

    At its exit the interpreter runs the ``atexit`` handlers (the libraries' clean-up: the
    temporary folders of ``weakref.finalize``, worker processes and threads), flushes the
    standard streams and then frees every object of every module one by one: with the compiler's
    registries loaded, about a fifth of a million objects and some 15 ms, for memory the
    operating system takes back at once. So the handlers run and the streams are flushed
    here, and the process ends with :func:`os._exit`. Where that cannot be done as Python
    would, it exits as usual (:class:`SystemExit`): another non-daemon thread still runs
    (Python waits for it), no ``atexit._run_exitfuncs``, or the process is not done at the
    command's end: a profiler or tracer runs it (``python -m cProfile -m fcgrasp``, a
    debugger), or Python is to stay interactive (``python -i``).
    """
    code = main()
    others = [t for t in threading.enumerate()
              if t is not threading.main_thread() and not t.daemon and t.is_alive()]
    handlers = getattr(atexit, "_run_exitfuncs", None)  # what Python's own exit calls
    watched = sys.getprofile() is not None or sys.gettrace() is not None or sys.flags.inspect
    if others or watched or not callable(handlers):
        sys.exit(code)
    code = _flushed(code)
    handlers()
    os._exit(_flushed(code))


if __name__ == "__main__":  # pragma: no cover
    run()
