"""Coordinate axes: checking what a user passes as an axis, telling its spacing, and
axes known before their values are made.

One home for "is this a valid axis" (:func:`check_axis`, used by the sweeps and the
boundary tracer), for "is this axis linear or logarithmic" (:func:`spacing`, used by
the plots' log scales, ``kinkmap info`` and the scene's boundary tracing), and for the
lazy axes (:class:`LazyAxis`: :class:`RangeAxis`, a config's ``{start, stop, num}``, and
:class:`MappedAxis`, a ``[physical]`` axis), whose size and ends are known before their
values are computed, so that an estimate (:mod:`kinkmap.budget`) can refuse a grid too
big to exist without making it.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable

import numpy as np

from . import checks

__all__ = ["check_axis", "spacing", "LazyAxis", "RangeAxis", "MappedAxis", "axis_values",
           "axis_size", "axis_head"]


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


# -- axes known before their values (lazy axes) ------------------------------------------

class LazyAxis:
    """A 1-D coordinate axis whose size and ends are known before its values are made.

    Acts as a 1-D float64 array where one is taken (``numpy.asarray`` makes the values,
    ``len``, ``size``, ``shape``, ``ndim``, ``nbytes``, ``axis[i]`` and ``axis[a:b]``
    do not make the others), so that an estimate can refuse a grid too big to exist.
    """

    ndim = 1
    dtype = np.dtype(np.float64)
    size: int

    @property
    def shape(self) -> tuple[int]:
        return (self.size,)

    @property
    def nbytes(self) -> int:
        """Bytes of the values once made (8 per value)."""
        return 8 * self.size

    def __len__(self) -> int:
        return self.size

    def block(self, start: int, stop: int) -> np.ndarray:
        """Values ``start`` to ``stop - 1``, bitwise those of the whole axis."""
        raise NotImplementedError

    def spec(self) -> dict | None:
        """The axis as asked for (a JSON-able dict), or None: then its values are its
        identity in job keys and fingerprints."""
        return None

    def materialise(self, name: str = "axis") -> np.ndarray:
        """The values, checked as :func:`kinkmap.grids.check_axis` checks an axis (finite,
        strictly monotonic), `name` in the messages."""
        raise NotImplementedError

    def __array__(self, dtype=None, copy=None):
        values = self.materialise()
        return values if dtype is None else values.astype(dtype, copy=False)

    def __getitem__(self, key):
        if isinstance(key, (numbers.Integral, np.integer)):
            i = int(key) + (self.size if key < 0 else 0)
            if not 0 <= i < self.size:
                raise IndexError(f"index {key} is out of bounds for an axis of {self.size}")
            return float(self.block(i, i + 1)[0])
        if isinstance(key, slice) and key.step in (None, 1):
            start, stop, _ = key.indices(self.size)
            return self.block(start, max(start, stop))
        return np.asarray(self)[key]

    def head(self, k: int = 2) -> np.ndarray:
        """The first `k` values (all if fewer)."""
        return self.block(0, min(int(k), self.size))


class RangeAxis(LazyAxis):
    """``numpy.linspace(start, stop, num)`` or ``numpy.geomspace(...)``, made when asked.

    Parameters
    ----------
    start, stop : float
        The ends, both included.
    num : int
        Number of values (>= 1).
    spacing : {"linear", "log"}
        linspace or geomspace (then start and stop are non-zero and of one sign).

    Notes
    -----
    :meth:`block` computes a piece of the axis by numpy's own formulas (linspace:
    ``i * step + start``, the last value ``stop``; geomspace: ``10 ** linspace(log10
    start, log10 stop)`` with both ends exact), so a piece equals the same slice of
    the numpy array bit for bit (``tests/test_budget.py`` checks it). :meth:`materialise`
    checks the axis from its spec, without the temporaries of ``numpy.diff``, wherever the
    step is larger than the rounding of the values can undo; elsewhere it checks the
    values themselves.

    Examples
    --------
    >>> ax = RangeAxis(0.0, 1.0, 5)
    >>> ax.size, ax[-1], ax[1:3].tolist()
    (5, 1.0, [0.25, 0.5])
    """

    def __init__(self, start: float, stop: float, num: int, spacing: str = "linear"):
        if spacing not in ("linear", "log"):
            raise ValueError(f"spacing must be 'linear' or 'log', got {spacing!r}")
        if isinstance(num, bool) or not isinstance(num, (numbers.Integral, np.integer)) \
                or num < 1:
            raise ValueError(f"num must be an integer >= 1, got {num!r}")
        self.start, self.stop, self.num = float(start), float(stop), int(num)
        self.spacing = spacing
        self.size = self.num
        if not (math.isfinite(self.start) and math.isfinite(self.stop)):
            raise ValueError(f"start and stop must be finite, got {start!r}, {stop!r}")
        if spacing == "log" and not (self.start * self.stop > 0):
            raise ValueError(f"a log axis needs start and stop non-zero and of one sign, "
                             f"got {start!r}, {stop!r}")

    def __repr__(self):
        return (f"RangeAxis({self.start!r}, {self.stop!r}, {self.num}, "
                f"spacing={self.spacing!r})")

    def __eq__(self, other):
        if isinstance(other, RangeAxis):
            return (self.start, self.stop, self.num, self.spacing) == \
                (other.start, other.stop, other.num, other.spacing)
        return NotImplemented

    __hash__ = None

    def spec(self) -> dict:
        """What the user asked for, ``{"axis": "range", start, stop, num, spacing}``: the
        axis's identity in job keys and fingerprints. Its values are not: numpy's log10 and
        power may differ in the last bit on another CPU, the request does not."""
        return {"axis": "range", "start": self.start, "stop": self.stop, "num": self.num,
                "spacing": self.spacing}

    def _linear(self, start, stop, a, b):
        """linspace(start, stop, num)[a:b] by numpy's formula."""
        y = np.arange(a, b, dtype=np.float64)
        div = self.num - 1
        if div > 0:
            delta = stop - start
            step = delta / div
            if step == 0:
                y /= div
                y *= delta
            else:
                y *= step
        else:
            y *= stop - start
        y += start
        if self.num > 1 and b == self.num and b > a:
            y[-1] = stop
        return y

    def block(self, start: int, stop: int) -> np.ndarray:
        a, b = max(0, int(start)), min(self.num, int(stop))
        if b <= a:
            return np.empty(0)
        if self.spacing == "linear":
            return self._linear(self.start, self.stop, a, b)
        sign = math.copysign(1.0, self.start)
        lo, hi = self.start / sign, self.stop / sign
        # numpy's log10 (not math's: they may differ in the last bit)
        y = self._linear(float(np.log10(lo)), float(np.log10(hi)), a, b)
        np.power(10.0, y, out=y)
        if a == 0:
            y[0] = lo
        if self.num > 1 and b == self.num:
            y[-1] = hi
        if sign < 0:
            y *= sign
        return y

    def _surely_monotonic(self) -> bool:
        """True if the spec alone proves every value finite and strictly monotonic: the
        step exceeds what the rounding of i * step + start (4 eps of the largest value)
        or of 10 ** x can move the values."""
        if self.num == 1:
            return True
        eps = np.finfo(float).eps
        if self.spacing == "linear":
            step = abs(self.stop - self.start) / (self.num - 1)
            scale = max(abs(self.start), abs(self.stop))
            return step > 8 * eps * scale
        lo, hi = abs(self.start), abs(self.stop)
        if max(lo, hi) > 1e300 or min(lo, hi) < 1e-300:
            return False
        l0, l1 = math.log10(lo), math.log10(hi)
        rel = abs(l1 - l0) / (self.num - 1) * math.log(10.0)
        return rel > 16 * eps * (max(abs(l0), abs(l1)) * math.log(10.0) + 1.0)

    def materialise(self, name: str = "axis") -> np.ndarray:
        if self.spacing == "linear":
            values = np.linspace(self.start, self.stop, self.num)
        else:
            values = self.block(0, self.num)
        if self._surely_monotonic():
            return values
        return check_axis(name, values)


class MappedAxis(LazyAxis):
    """An axis whose values are ``fn(base values)``, made a block at a time.

    For an axis given in physical units (``[physical] tension = {start, stop, num}``):
    `fn` converts a block of the base axis (an array) to an array of the same size; it
    must be elementwise, so that a block of the result is the same slice of the whole.

    Parameters
    ----------
    base : LazyAxis
    fn : callable
        ``fn(ndarray) -> ndarray``.
    """

    BLOCK = 1 << 16

    def __init__(self, base: LazyAxis, fn: Callable[[np.ndarray], np.ndarray]):
        self.base, self.fn, self.size = base, fn, base.size

    def __repr__(self):
        return f"MappedAxis({self.base!r}, {getattr(self.fn, '__name__', self.fn)!r})"

    def spec(self) -> dict | None:
        """The base axis's spec and the conversion's own (``fn.spec()``), or None if
        either has none (then the values are the identity)."""
        base = self.base.spec()
        fn = getattr(self.fn, "spec", lambda: None)()
        if base is None or fn is None:
            return None
        return {"axis": "mapped", "of": base, "by": fn}

    def block(self, start: int, stop: int) -> np.ndarray:
        return np.asarray(self.fn(self.base.block(start, stop)), dtype=float)

    def materialise(self, name: str = "axis") -> np.ndarray:
        out = np.empty(self.size)
        for a in range(0, self.size, self.BLOCK):
            b = min(self.size, a + self.BLOCK)
            out[a:b] = self.block(a, b)
        return check_axis(name, out)


def axis_values(name: str, value):
    """A sweep or boundary parameter as :func:`kinkmap.grids.check_axis` returns it (a
    float, or a checked 1-D float64 array), a :class:`LazyAxis` made without the
    temporaries of checking an array."""
    if isinstance(value, LazyAxis):
        return value.materialise(name)
    return check_axis(name, value)


def axis_size(value) -> int:
    """Values of an axis given as a number, a sequence, an array or a LazyAxis (1 for a
    scalar)."""
    if isinstance(value, LazyAxis):
        return value.size
    if isinstance(value, (numbers.Number, str)) or value is None:
        return 1
    return int(np.size(value))


def axis_head(value, k=2):
    """The first `k` values of a swept axis (the axis itself if it is a scalar)."""
    if isinstance(value, LazyAxis):
        return value.head(k)
    if isinstance(value, (numbers.Number, str)) or value is None or np.ndim(value) == 0:
        return value
    return np.asarray(value)[:k]
