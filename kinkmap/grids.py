"""Coordinate axes: checking what a user passes as an axis, and telling its spacing.

One home for "is this axis linear or logarithmic", used by the plots (log scales),
``kinkmap info`` (the spacing column) and the scene's boundary tracing.
"""

from __future__ import annotations

import numpy as np

__all__ = ["spacing"]


def spacing(values, *, rtol: float = 1e-6) -> str:
    """How the values of a 1-D axis are spaced.

    Parameters
    ----------
    values : array_like
        The axis, in its stored order.
    rtol : float, default 1e-6
        Relative tolerance on the equality of the steps (of the values, or of their
        logarithms).

    Returns
    -------
    str
        ``"linear"`` (equal steps), ``"log"`` (equal ratios, all values of one sign),
        ``"irregular"``, or ``""`` for fewer than three values (no spacing to tell).

    Examples
    --------
    >>> spacing([1.0, 2.0, 3.0]), spacing([1.0, 10.0, 100.0]), spacing([1.0, 2.0, 5.0])
    ('linear', 'log', 'irregular')
    """
    values = np.asarray(values, dtype=float)
    if values.size < 3:
        return ""
    d = np.diff(values)
    if np.allclose(d, d[0], rtol=rtol, atol=0):
        return "linear"
    if np.all(values > 0) or np.all(values < 0):
        dl = np.diff(np.log(np.abs(values)))
        if np.allclose(dl, dl[0], rtol=rtol, atol=0):
            return "log"
    return "irregular"
