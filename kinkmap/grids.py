"""Coordinate axes: checking what a user passes as an axis, and telling its spacing.

One home for "is this a valid axis" (:func:`check_axis`, used by the sweeps and the
boundary tracer) and for "is this axis linear or logarithmic" (:func:`spacing`, used by
the plots' log scales, ``kinkmap info`` and the scene's boundary tracing).
"""

from __future__ import annotations

import math

import numpy as np

from . import checks

__all__ = ["check_axis", "spacing"]


@checks.checked
def check_axis(name: str, value):
    """A user's axis as a float (a scalar) or a strictly monotonic 1-D float64 array.

    Parameters
    ----------
    name : str
        The parameter's name, for messages.
    value : number or array_like
        A number, or a 1-D sequence of numbers.

    Returns
    -------
    float or numpy.ndarray
        The scalar, or the 1-D array (float64).

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If `value` is not a real number or an array of them (a str such as "0.5", a bool,
        None, complex numbers; :func:`kinkmap.checks.real_array`).
    ValueError
        If it is not finite, of more than one dimension, empty, or not strictly monotonic
        (the message names the parameter and the offending value).

    Examples
    --------
    >>> check_axis("c", 3), check_axis("D", [0.1, 0.2]).tolist()
    (3.0, [0.1, 0.2])
    """
    arr = checks.real_array(name, value)
    if arr.ndim == 0:
        x = float(arr)
        if not math.isfinite(x):
            raise ValueError(f"{name} must be finite, got {name}={x!r}")
        return x
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is an empty array; give at least one value")
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)][0]
        raise ValueError(f"{name} must hold finite values only, found {float(bad)!r}")
    if arr.size > 1:
        d = np.diff(arr)
        if np.any(d == 0):
            i = int(np.flatnonzero(d == 0)[0])
            raise ValueError(f"{name} has a duplicated value {float(arr[i])!r} (at index {i + 1}); "
                             "coordinates must be strictly monotonic")
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError(f"{name} is not monotonic; give strictly increasing or "
                             "decreasing values")
    return arr


@checks.checked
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
    values = checks.real_array("values", values).ravel()
    rtol = checks.real("rtol", rtol)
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
