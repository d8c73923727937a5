"""Sampled curves (kappa(s), a centreline): arclength grids that resolve an orbit
(:func:`orbit_samples`), and how samples may be drawn: a line where each period is
resolved by :data:`MIN_SAMPLES_PER_PERIOD` samples, an envelope over windows of one
period each, points otherwise."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .. import checks
from ..solvers import METHODS, orbit, reference_method
from .arguments import check_int

MIN_SAMPLES_PER_PERIOD = 16
"""Fewer samples per period and a sampled curve is not drawn as a line (see
:func:`orbit_figure`)."""

ORBIT_SAMPLES_PER_PERIOD = 64
"""Samples per period of the grids :func:`orbit_samples` makes."""

ORBIT_MAX_SAMPLES = 200_000
"""The most samples :func:`orbit_samples` puts on one grid."""


def period_of(attrs: Mapping, method: str | None = None,
              options: Mapping | None = None) -> float | None:
    """The period of the orbit from rest at ``attrs``' D, sigma1, c, J, r by `method`
    (with `options`); None if it does not oscillate or the attributes do not say."""
    try:
        D, sigma1 = float(attrs["D"]), float(attrs["sigma1"])
        c, J, r = (float(attrs.get(k, d)) for k, d in (("c", 0.0), ("J", 0.0), ("r", 1.0)))
    except (KeyError, TypeError, ValueError):
        return None
    method = method if method in METHODS else reference_method().name
    try:
        res = orbit(D, sigma1, c=c, J=J, r=r, method=method, **dict(options or {}))
    except (TypeError, ValueError):
        return None
    period = float(res.period)
    if res.regime == "oscillation" and math.isfinite(period) and period > 0:
        return period
    return None


def trajectory_period(traj: xr.Dataset) -> float | None:
    """The period of a :func:`kinkmap.trajectory` Dataset's own method and options."""
    a = traj.attrs
    method = str(a.get("method", ""))
    if method not in METHODS:
        return period_of(a)
    return period_of(a, method, METHODS[method].options_from_attrs(a, single=True))


@dataclasses.dataclass
class _Sampling:
    """How a sampled curve may be drawn: ``"curve"`` (every period resolved),
    ``"envelope"`` (separate windows of at least one resolved period each) or
    ``"samples"`` (too coarse for a curve)."""

    mode: str
    period: float | None
    per_period: float          # samples per period at the coarsest step within a run
    runs: list                 # (start, stop) index ranges of contiguous samples


def sampling_of(s, period: float | None) -> _Sampling:
    """How the samples at arclengths `s` of an orbit with `period` may be drawn."""
    s = np.asarray(s, dtype=float)
    if period is None or s.size < 2:
        return _Sampling("curve", period, math.inf, [(0, s.size)])
    steps = np.diff(s)
    breaks = np.flatnonzero(steps > period / MIN_SAMPLES_PER_PERIOD * (1 + 1e-9))
    starts = np.concatenate(([0], breaks + 1))
    stops = np.concatenate((breaks + 1, [s.size]))
    runs = list(zip(starts.tolist(), stops.tolist()))
    inner = np.delete(steps, breaks)
    coarsest = float(inner.max()) if inner.size else float(steps.max())
    per = period / coarsest if coarsest > 0 else math.inf
    if len(runs) == 1:
        return _Sampling("curve", period, per, runs)
    spans = s[stops - 1] - s[starts]
    if np.all(spans >= period * (1 - 1e-9)):
        return _Sampling("envelope", period, per, runs)
    return _Sampling("samples", period, period / float(steps.max()), runs)


def draw_sampled(ax, s, y, sampling: _Sampling, *, label: str | None, style: Mapping,
                 name: str = "") -> str | None:
    """Draw the samples y(s) as `sampling` allows; returns a sentence saying how, or
    None for a plain curve.

    A curve is a line; an envelope is the band from the least to the greatest value in
    each window (its two edges drawn through the windows' centres); samples too coarse
    for a curve are drawn as points. The legend label gets "(envelope)" or "(points
    only)"."""
    s, y = np.asarray(s, float), np.asarray(y, float)
    color = style.get("color")
    if sampling.mode == "curve":
        ax.plot(s, y, label=label, **style)
        return None
    who = f"{name}: " if name else ""
    if sampling.mode == "envelope":
        centre, lo, hi = [], [], []
        for a, b in sampling.runs:
            part = y[a:b][np.isfinite(y[a:b])]
            if part.size:
                centre.append(0.5 * (s[a] + s[b - 1]))
                lo.append(part.min())
                hi.append(part.max())
        # the band's two edges, in the curve's own style (so methods stay apart)
        ax.plot(centre, hi, label=f"{label} (envelope)" if label else None, **style)
        ax.plot(centre, lo, **style)
        total = (np.nanmax(s) - np.nanmin(s)) / sampling.period
        return (f"{who}envelope: least to greatest value over one period in each of "
                f"{len(sampling.runs)} windows ({total:.4g} periods, too many to draw "
                "one by one)")
    ax.plot(s, y, linestyle="none", marker=".", markersize=3, color=color,
            label=f"{label} (points only)" if label else None)
    return (f"{who}{sampling.per_period:.2g} samples per period of {sampling.period:.4g} l, "
            f"too few for a curve (>= {MIN_SAMPLES_PER_PERIOD}): drawn as points")


def grouped_notes(notes: Sequence[str]) -> list[str]:
    """``["exact: X", "rk4: X"]`` -> ``["exact, rk4: X"]`` (notes that say the same)."""
    by_text = {}
    for note in notes:
        who, sep, text = note.partition(": ")
        if not sep:
            who, text = "", note
        by_text.setdefault(text, []).append(who)
    return [f"{', '.join(w for w in who if w)}: {text}" if any(who) else text
            for text, who in by_text.items()]


def stops_early(traj: xr.Dataset) -> str | None:
    """A note when a trajectory has no value over the end of its arclength though it
    does not kink (the method stopped there)."""
    s, k = np.asarray(traj["s"].values, float), np.asarray(traj["kappa"].values, float)
    ok = np.isfinite(k)
    if not ok.any() or ok[-1] or traj.attrs.get("regime") == "kink":
        return None
    last = float(s[ok][-1])
    return f"{traj.attrs.get('method', 'curve')}: no value beyond s = {last:.4g} l"


@checks.checked
def orbit_samples(length: float, period=None, *, per_period: int = ORBIT_SAMPLES_PER_PERIOD,
                  max_samples: int = ORBIT_MAX_SAMPLES, min_samples: int = 2001
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Arclength grids that resolve an orbit over `length`: one for kappa(s), one for
    the centreline.

    Parameters
    ----------
    length : float
        The arclength to show (l), e.g. :func:`kinkmap.seed.shown_length`.
    period : float or sequence of float, optional
        The orbit's period by each method drawn (l); None for an orbit without one
        (a kink, an equilibrium): then `min_samples` points.
    per_period : int
        Samples per shortest period (at least :data:`MIN_SAMPLES_PER_PERIOD`).
    max_samples : int
        The most samples on either grid.
    min_samples : int
        The fewest samples of the kappa(s) grid.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``s`` for kappa(s): uniform over [0, length] with `per_period` samples per
        shortest period if that fits in `max_samples`; otherwise windows of one longest
        period each, sampled as finely, spread evenly over [0, length] (as many as fit),
        which :func:`orbit_figure` draws as an envelope and says so. ``s`` for the
        centreline: uniform over [0, length], or over the first part of it that fits in
        `max_samples` at that resolution (:func:`orbit_figure` names the part).

    Raises
    ------
    ValueError
        If `length` or a period is not a finite number > 0, or the counts are too small.
    """
    for name, value, low in (("per_period", per_period, MIN_SAMPLES_PER_PERIOD),
                             ("min_samples", min_samples, 2),
                             ("max_samples", max_samples, 4 * per_period
                              if isinstance(per_period, int) else 2)):
        check_int(name, value, low)
    length = float(length)
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a finite number > 0, got {length!r}")
    if period is None:
        s = np.linspace(0.0, length, int(min_samples))
        return s, s
    periods = np.atleast_1d(np.asarray(period, dtype=float)).ravel()
    if periods.size == 0 or not np.all(np.isfinite(periods) & (periods > 0)):
        raise ValueError(f"period must be a finite number > 0 or a sequence of them, got "
                         f"{period!r}")
    shortest, longest = float(periods.min()), float(periods.max())
    step = shortest / per_period
    needed = math.ceil(length / step) + 1
    if needed <= max_samples:
        s = np.linspace(0.0, length, max(int(min_samples), needed))
        return s, s
    rod = np.linspace(0.0, step * (max_samples - 1), int(max_samples))
    window = 1.02 * longest
    per_window = math.ceil(window / step) + 1
    count = max_samples // per_window
    if count < 2 or count * window >= length:
        raise ValueError(f"max_samples={max_samples} is too small for windows of one "
                         f"period ({longest:.6g} l) over length {length:.6g}")
    starts = np.linspace(0.0, length - window, count)
    s = (starts[:, None] + np.linspace(0.0, window, per_window)[None, :]).ravel()
    return s, rod
