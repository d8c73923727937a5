"""The progress of the long commands (run, reproduce, sweep, boundary) on stderr: a tqdm bar
on a terminal, a plain line at a fixed interval anywhere else (a log file, a pipe, a batch
job), nothing with ``--quiet``.

The interval of the plain lines is ``KINKMAP_PROGRESS_SECONDS`` (default
:data:`LOG_SECONDS`). tqdm is imported when a bar is first drawn, so ``kinkmap --help``
does not load it.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import logging
import math
import os
import re
import shutil
import sys
import time

from ..text import duration_text

__all__ = ["ProgressBar", "LOG_SECONDS", "ENV_SECONDS", "program", "log_seconds",
           "write_line"]

LOG_SECONDS = 30.0
"""Seconds between two plain progress lines off a terminal, by default."""
ENV_SECONDS = "KINKMAP_PROGRESS_SECONDS"
"""The environment variable that sets them."""

_PROGRAM = contextvars.ContextVar("kinkmap_progress_program", default="kinkmap")
_LOG = logging.getLogger(__name__)
_OPEN_BARS = []                 # the tqdm bars drawn now: a line written meanwhile clears them
_PERCENT = re.compile(r" \(\d+(?:\.\d*)?%\)$")   # "writing m.nc (12%)": one debug line


@contextlib.contextmanager
def program(name: str):
    """Within this context, plain progress lines start with `name` (``"kinkmap sweep"``)."""
    token = _PROGRAM.set(name)
    try:
        yield
    finally:
        _PROGRAM.reset(token)


def log_seconds() -> float:
    """The seconds between plain progress lines: ``KINKMAP_PROGRESS_SECONDS``, else
    :data:`LOG_SECONDS`.

    Raises
    ------
    ValueError
        If the variable is set to anything but a number of seconds >= 0.
    """
    text = os.environ.get(ENV_SECONDS, "").strip()
    if not text:
        return LOG_SECONDS
    try:
        seconds = float(text)
    except ValueError:
        seconds = math.nan
    if not seconds >= 0 or math.isinf(seconds):
        raise ValueError(f"{ENV_SECONDS} must be a number of seconds >= 0 (the interval "
                         f"between progress lines), got {text!r}")
    return seconds


def write_line(text: str, stream=None) -> None:
    """`text` as one line on `stream` (default ``sys.stderr``); a progress bar drawn there
    is cleared first and drawn again below it."""
    stream = stream if stream is not None else sys.stderr
    if _OPEN_BARS:
        with _OPEN_BARS[0].external_write_mode(file=stream):
            stream.write(text + "\n")
    else:
        stream.write(text + "\n")
    stream.flush()


class ProgressBar:
    """The progress of a long command on stderr, called as ``bar(done, total, what)``.

    The protocol of :func:`kinkmap.sweep` (``what`` is the method being run) and of
    ``kinkmap.checkpoint.sweep_to_file`` (``what`` is a message such as "computed chunk 3
    (4/9 chunks done)"); ``what`` is optional. On a terminal, a tqdm bar (percentage,
    points done/total, time, time left, rate, ``what``) redrawn at most every `interval`
    seconds; the report that reaches the total waits for the next one, and what is not
    yet drawn is drawn by :meth:`close`. Anywhere else, one self-contained line every
    `interval` seconds (``kinkmap sweep: 1,234,567/4,000,000 points (31%), 52 s, about
    1 min 55 s left``) and a last one at :meth:`close`: work shorter than the interval
    prints none. A new ``what`` other than a method's name is also a debug line of the
    ``kinkmap`` logger (one for "writing m.nc (N%)", whatever N).

    Parameters
    ----------
    enabled : bool, optional
        Report at all (False for ``--quiet``); default True.
    methods : sequence of str
        The methods of the sweep, so that a method's name is shown as "ebm (2/2)".
    stream : file, optional
        Where to write (default ``sys.stderr``); a bar if it is a terminal.
    interval : float, optional
        Seconds between redraws: default 0.1 on a terminal, :func:`log_seconds`
        (``KINKMAP_PROGRESS_SECONDS``, 30) for plain lines.
    clock : callable
        The clock, in seconds (``time.monotonic``).
    """

    WIDTH = 24

    def __init__(self, *, enabled: bool | None = None, methods=(), stream=None,
                 interval: float | None = None, clock=time.monotonic):
        self.stream = stream if stream is not None else sys.stderr
        self.terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = True if enabled is None else bool(enabled)
        self.methods = list(methods)
        if interval is None:
            interval = 0.1 if self.terminal or not self.enabled else log_seconds()
        self.interval = interval
        self.program = _PROGRAM.get()
        self._clock = clock
        self._start = clock()
        self._phase = (self._start, 0.0)   # (time, done) where this phase began
        self._seen = (math.inf, None)       # (done, total) of the last call
        self._last = -math.inf if self.terminal else self._start
        self._pending = None
        self._bar = None              # the tqdm bar being drawn (terminal)
        self._lines = 0               # plain lines written since the last close
        self._what = None

    def __call__(self, done, total, what=None, *_ignored) -> None:
        if not self.enabled:
            return
        now = self._clock()
        done, total = float(done), float(total)
        seen_done, seen_total = self._seen
        if done < seen_done or total != seen_total:
            self._phase = (now, done)     # the next method, a resumed checkpoint
        self._seen = (done, total)
        # the report that reaches the total waits for the next one or for close(): a
        # finished bar is drawn once (reports at the total after it, "writing ...", are not)
        reached = done >= total and not (seen_total is not None and seen_done >= seen_total)
        label = "" if what is None else str(what)
        step = _PERCENT.sub("", label)
        if step != self._what:
            self._what = step
            if step and step not in self.methods:
                _LOG.debug(label)
        state = (done, total, label, now)
        if now - self._last < self.interval or (self.terminal and reached):
            self._pending = state         # drawn by close() if nothing follows
            return
        self._show(state)

    def close(self) -> None:
        """End the line of the bar, or write the last plain line (call once the work is
        over, also on errors); a later call starts again."""
        pending, self._pending = self._pending, None
        if self.terminal:
            if pending is not None:
                self._draw(pending)
            if self._bar is not None:
                self._bar.close()             # its last state stays, with a line break
                _OPEN_BARS.remove(self._bar)
                self._bar = None
            self._last = -math.inf
        else:
            if pending is not None and self._lines:
                self._write(pending)
            self._lines = 0

    # -- drawing ------------------------------------------------------------------------

    def _show(self, state) -> None:
        self._pending = None
        self._last = state[-1]
        if self.terminal:
            drawn = self._bar is not None
            self._draw(state)
            if drawn:                         # a new bar has drawn itself
                self._bar.refresh()
        else:
            self._write(state)

    def _draw(self, state) -> None:
        """Set the bar to `state`, making it (which draws it) if there is none."""
        fields = self._fields(*state)
        ncols = shutil.get_terminal_size((100, 20)).columns - 1
        if self._bar is None:
            self._bar = _terminal_bar()(fields, file=self.stream, ncols=ncols)
            _OPEN_BARS.append(self._bar)
        else:
            self._bar.fields, self._bar.ncols = fields, ncols

    def _fields(self, done, total, label, now) -> dict:
        """What the terminal bar shows besides tqdm's own bar: its format's fields."""
        if label in self.methods and len(self.methods) > 1:
            label += f" ({self.methods.index(label) + 1}/{len(self.methods)})"
        frac = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        elapsed = now - self._start
        rate, left = self._rate(done, total, now)
        clock = duration_text(elapsed, clock=True)
        if 0 < frac < 1 and elapsed > 1.0 and math.isfinite(left):
            clock += f", ETA {duration_text(left, clock=True)}"
        return {"frac": frac, "points": f"{_count(done)}/{_count(total)}", "clock": clock,
                "speed": f", {_count(rate)} points/s" if rate > 0 and elapsed > 1.0 else "",
                "label": label}

    def _rate(self, done, total, now) -> tuple[float, float]:
        """Points per second in this phase, and the seconds left at that rate."""
        began, start_done = self._phase
        seconds = now - began
        rate = (done - start_done) / seconds if seconds > 0 else 0.0
        left = (total - done) / rate if rate > 0 else math.inf
        return rate, left

    def _write(self, state) -> None:
        """One plain line: ``kinkmap sweep: 1,234/4,000 points (31%), 52 s, about 2 min
        left; exact (1/2)``."""
        done, total, label, now = state
        if label in self.methods and len(self.methods) > 1:
            label += f" ({self.methods.index(label) + 1}/{len(self.methods)})"
        frac = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        line = (f"{self.program}: {int(done):,}/{int(total):,} points ({100 * frac:.0f}%), "
                f"{duration_text(now - self._start)}")
        _, left = self._rate(done, total, now)
        if frac < 1 and math.isfinite(left) and left >= 0.1:
            line += f", about {duration_text(left)} left"
        write_line(line + (f"; {label}" if label else ""), self.stream)
        self._lines += 1


@functools.cache
def _terminal_bar():
    """The tqdm bar class of a terminal (tqdm imported on the first bar)."""
    from tqdm.std import tqdm

    class TerminalBar(tqdm):
        """tqdm's bar with kinkmap's fields (points, clock, speed, label), drawn only
        when :class:`ProgressBar` says so; no monitor thread."""

        monitor_interval = 0

        def __init__(self, fields, **kwargs):
            self.fields = fields
            super().__init__(total=1.0, leave=True, mininterval=0, bar_format=(
                f"{{percentage:5.1f}}%|{{bar:{ProgressBar.WIDTH}}}| {{points}} points  "
                "{clock}{speed}  {label}"), **kwargs)

        @property
        def format_dict(self):
            d = super().format_dict
            d.update(self.fields, n=self.fields["frac"], total=1.0)
            return d

        def __str__(self):
            return super().__str__().rstrip()

    return TerminalBar


def _count(n: float) -> str:
    n = int(n)
    for unit, size in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if n >= size:
            return f"{n / size:.3g}{unit}"
    return str(n)
