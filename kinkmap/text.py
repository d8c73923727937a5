"""How kinkmap writes a shape, a duration, a size in bytes, a count of points and a
file's ``history`` line for people.

One home for these texts, so that a map's dimensions read the same in ``kinkmap info``,
in an estimate, in a refusal to replace a file and in what the CLI says it wrote, a
time the same in an estimate and on the progress bar, and a map's history like a
boundary's. It imports nothing from kinkmap but its version: every layer may use it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from datetime import datetime, timezone

import numpy as np

from ._version import __version__

__all__ = ["shape_text", "duration_text", "bytes_text", "points_text", "history_time",
           "history_line"]


def shape_text(sizes, order: Iterable[str] | None = None, *, none: str = "one point",
               thousands: bool = False) -> str:
    """``"sigma1 9 x D 12"``: dimensions and their sizes.

    Parameters
    ----------
    sizes : mapping or xarray.Dataset
        {dimension: size}, in their order; a Dataset (anything with ``sizes``) gives its
        own, in the order of its ``dims``.
    order : iterable of str, optional
        Dimensions to put first, in this order (a map's ``dims_order``); names not in
        `sizes` are skipped.
    none : str
        The text for no dimension at all.
    thousands : bool
        Group the sizes' digits (``"D 1,000"``).

    Examples
    --------
    >>> shape_text({"D": 3, "sigma1": 2}, ["sigma1"])
    'sigma1 2 x D 3'
    >>> shape_text({"D": 1000}, thousands=True), shape_text({})
    ('D 1,000', 'one point')
    """
    sizes = getattr(sizes, "sizes", sizes)
    first = [d for d in (order or ()) if d in sizes]
    names = first + [d for d in sizes if d not in first]
    size = "{:,}" if thousands else "{}"
    return " x ".join(f"{d} {size.format(sizes[d])}" for d in names) or none


def duration_text(seconds: float, *, clock: bool = False) -> str:
    """``75`` -> ``"1 min 15 s"``.

    Parameters
    ----------
    seconds : float
        The duration (s); not finite: ``"unknown"``.
    clock : bool
        A running clock's reading (the progress bar): tenths of a second below a minute,
        whole seconds cut rather than rounded above it, hours however many. Otherwise an
        estimate: ``"under 0.1 s"``, whole seconds from 10 s on, days from 48 h on.
    """
    if not math.isfinite(seconds):
        return "unknown"
    if clock and seconds < 60:
        return f"{seconds:.1f} s"
    if seconds < 0.1:
        return "under 0.1 s"
    if seconds < 10:
        return f"{seconds:.1f} s"
    if seconds < 60:
        return f"{seconds:.0f} s"
    minutes, sec = divmod(int(seconds) if clock else int(round(seconds)), 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    if hours < 48 or clock:
        return f"{hours} h {minutes:02d} min"
    return f"{hours / 24:.1f} days"


def bytes_text(n: float) -> str:
    """``1536`` -> ``"1.5 KiB"`` (binary units)."""
    n = float(n)
    for unit, size in (("TiB", 2 ** 40), ("GiB", 2 ** 30), ("MiB", 2 ** 20), ("KiB", 2 ** 10)):
        if abs(n) >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def points_text(n: int, unit: str = "point") -> str:
    """``"1 point"``, ``"2,000 points"``: exact, with thousands separators, however large
    (``"18,446,744,073,709,551,616 points"``)."""
    return f"{int(n):,} {unit}{'' if n == 1 else 's'}"


def history_time() -> str:
    """The time stamp of a file's ``history`` attribute (UTC, ISO 8601, seconds).

    ``SOURCE_DATE_EPOCH`` (integer seconds since 1970, the reproducible-builds
    convention) replaces the clock, so that recomputing a map gives the same bytes.
    """
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch:
        try:
            stamp = datetime.fromtimestamp(int(epoch), timezone.utc)
        except (ValueError, OverflowError, OSError):
            raise ValueError(f"SOURCE_DATE_EPOCH must be an integer number of seconds since "
                             f"1970-01-01, got {epoch!r}") from None
    else:
        stamp = datetime.now(timezone.utc)
    return stamp.isoformat(timespec="seconds")


def history_line(function: str, values: Mapping, *extra: str) -> str:
    """A CF ``history`` line: ``"<time> kinkmap 0.1.0: sweep(D=[0.01 .. 0.99] (300), ...)"``.

    Parameters
    ----------
    function : str
        The call recorded (``"sweep"``, ``"boundary"``).
    values : mapping
        {name: scalar or 1-D array}: a scalar as ``name=value``, an axis by its ends and
        size (6 significant digits: a record for people, not a key).
    *extra : str
        Further ``name=value`` parts, as given.
    """
    parts = []
    for k, v in values.items():
        if np.ndim(v):     # v[0], v[-1], v.size: a lazy axis is not made whole
            parts.append(f"{k}=[{v[0]:.6g} .. {v[-1]:.6g}] ({v.size})")
        else:
            parts.append(f"{k}={v:.6g}")
    return (f"{history_time()} kinkmap {__version__}: "
            f"{function}({', '.join(parts + list(extra))})")
