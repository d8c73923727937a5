"""A one-line progress bar on stderr for the long commands (run, reproduce, sweep)."""

from __future__ import annotations

import math
import shutil
import sys
import time

from ..text import duration_text

__all__ = ["ProgressBar"]


class ProgressBar:
    """A one-line progress bar on stderr, rewritten with carriage returns.

    Called as ``bar(done, total, what)``: the protocol of :func:`kinkmap.sweep`
    (``what`` is the method being run) and of ``kinkmap.checkpoint.sweep_to_file``
    (``what`` is a message such as "computed chunk 3 (4/9 chunks done)"); ``what`` is
    optional. Draws nothing unless `enabled` (by default: the stream is a terminal, so
    that logs and pipes get no carriage returns); redraws at most every `interval`
    seconds, and always at 100 %.

    Parameters
    ----------
    enabled : bool, optional
        Draw at all; default: whether `stream` is a terminal.
    methods : sequence of str
        The methods of the sweep, so that a method's name is shown as "ebm (2/2)".
    stream : file, optional
        Where to draw (default ``sys.stderr``).
    interval : float
        Seconds between redraws.
    """

    WIDTH = 24

    def __init__(self, *, enabled: bool | None = None, methods=(), stream=None,
                 interval: float = 0.1):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.methods = list(methods)
        self.interval = interval
        self._start = time.monotonic()
        self._last = -math.inf
        self._width = 0
        self._pending = None
        self.drawn = False

    def __call__(self, done, total, what=None, *_ignored) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval:
            self._pending = (done, total, what)   # drawn by close() if nothing follows
            return
        self._draw(done, total, what, now)

    def _draw(self, done, total, what, now) -> None:
        self._pending = None
        self._last = now
        done, total = float(done), float(total)
        frac = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        fill = int(round(self.WIDTH * frac))
        label = "" if what is None else str(what)
        if label in self.methods and len(self.methods) > 1:
            label += f" ({self.methods.index(label) + 1}/{len(self.methods)})"
        elapsed = now - self._start
        if 0 < frac < 1 and elapsed > 1.0:
            eta = duration_text(elapsed * (1 - frac) / frac, clock=True)
            clock = f"{duration_text(elapsed, clock=True)}, ETA {eta}"
        else:
            clock = duration_text(elapsed, clock=True)
        line = (f"[{'#' * fill}{'-' * (self.WIDTH - fill)}] {100 * frac:5.1f}%  "
                f"{_count(done)}/{_count(total)} points  {clock}  {label}").rstrip()
        columns = shutil.get_terminal_size((100, 20)).columns - 1
        line = line[:columns]
        self.stream.write("\r" + line.ljust(min(self._width, columns)))
        self.stream.flush()
        self._width = max(self._width, len(line))
        self.drawn = True

    def close(self) -> None:
        """End the bar's line (call once the work is over, also on errors)."""
        if self._pending is not None and self.drawn:
            self._draw(*self._pending, time.monotonic())
        self._pending = None
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False


def _count(n: float) -> str:
    n = int(n)
    for unit, size in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if n >= size:
            return f"{n / size:.3g}{unit}"
    return str(n)
