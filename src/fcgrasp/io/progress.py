"""Progress out: the one-line progress report of ``fcgrasp track`` and ``fcgrasp eval``."""

from __future__ import annotations

import math
import sys
import time

from ..checks import integer, non_negative

__all__ = ["Progress"]


class Progress:
    """A one-line progress report on a stream (standard error by default).

    Redrawn at most every ``interval`` seconds with a carriage return;
    :meth:`close` draws the final count and ends the line. Disabled, it
    counts and writes nothing.

    Parameters
    ----------
    total : int or None
        Items expected, if known: then a bar and ``count/total`` are drawn.
    enabled : bool or None
        ``None``: only when the stream is a terminal.
    stream : file, optional
        Default :data:`sys.stderr`.
    interval : float
        Seconds between redraws.
    label : str
        Starts the line (e.g. the command).
    unit : str
        What is counted, in the plural.

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> bar = Progress(4, stream=out, interval=0.0, label="eval", unit="images")
    >>> for name in ("a", "b", "c", "d"):
    ...     bar.update(note=name)
    >>> bar.close()
    >>> out.getvalue().splitlines()[-1].split("]")[1].split(",")[0]
    ' 4/4 images'
    """

    def __init__(self, total=None, *, enabled: bool | None = True, stream=None,
                 interval: float = 0.2, label: str = "track", unit: str = "frames"):
        self.total = None if total is None else integer(total, "total", low=0)
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = bool(enabled)
        self.interval = non_negative(interval, "interval")
        self.label = label
        self.unit = unit
        self.note = ""
        self._start = time.perf_counter()
        self._last = -math.inf
        self._drawn = False
        self._width = 0
        self.count = 0

    def _draw(self, end: str = "") -> None:
        text = self._text(time.perf_counter())
        self._width = max(self._width, len(text))
        self.stream.write("\r" + text.ljust(self._width) + end)  # covers a longer line
        self.stream.flush()
        self._drawn = True

    def _text(self, now) -> str:
        rate = self.count / (now - self._start) if now > self._start else 0.0
        note = f" {self.note}" if self.note else ""
        if self.total:
            width = 24
            done = int(round(width * min(1.0, self.count / self.total)))
            return (f"{self.label} [{'#' * done}{'-' * (width - done)}] "
                    f"{self.count}/{self.total} {self.unit}, {rate:.1f}/s{note}")
        return f"{self.label} {self.count} {self.unit}, {rate:.1f}/s{note}"

    def update(self, n: int = 1, *, note: str | None = None) -> None:
        """Count ``n`` more items (``note``: what is being worked on); redraw if it is time."""
        self.count += n
        if note is not None:
            self.note = note
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last >= self.interval:
            self._last = now
            self._draw()

    def close(self) -> None:
        """Draw the final count and end the line."""
        if self.enabled and (self._drawn or self.count):
            self.note = ""
            self._draw("\n")
