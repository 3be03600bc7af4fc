"""Outputs written whole: to a temporary file beside the target, then renamed."""

from __future__ import annotations

import contextlib
import os
import tempfile

__all__ = ["atomic_path", "atomic_write_text", "atomic_write_bytes"]


def _file_mode() -> int:
    """The mode a plain ``open(path, "w")`` would give: 0o666 less the umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path, suffix: str = ""):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    On any exception -- ``KeyboardInterrupt`` and the command line's SIGTERM
    included -- the temporary file is removed and ``path`` is untouched; an
    ``OSError`` about the temporary file names ``path`` instead (the user never
    chose the hidden name). A ``path`` that is a symbolic link is written
    through: the file it points to is replaced, the link stays.

    Parameters
    ----------
    path : str or path-like
    suffix : str
        Suffix of the temporary file (some writers pick the format from it).
    """
    path = os.fspath(path)
    target = os.path.realpath(path) if os.path.islink(path) else path
    folder = os.path.dirname(os.path.abspath(target))
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".fcgrasp-", suffix=suffix, dir=folder)
        os.close(fd)
        yield tmp
        os.chmod(tmp, _file_mode())  # mkstemp makes it private (0o600)
        os.replace(tmp, target)
    except BaseException as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)
        if isinstance(exc, OSError):
            if tmp is None:  # mkstemp failed: it names the hidden file it tried
                exc.filename = path
            elif exc.filename == tmp:
                exc.filename = path
            if tmp is not None and exc.filename2 == tmp:
                exc.filename2 = path
        raise


def atomic_write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` whole."""
    atomic_write_bytes(path, text.encode("utf-8"))
