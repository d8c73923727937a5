"""Measured tensions: :class:`TableSalt`, a table (eta, sigma) with monotone cubic
(PCHIP) interpolation, and its reading from a CSV file (:meth:`TableSalt.from_csv`)."""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import warnings
from collections.abc import Callable

import numpy as np

from .. import checks
from ..checks import KinkmapTypeError
from ._shared import (SaltExtrapolationWarning, _elementwise, _flag, _plausible_concentrations,
                      _plausible_tensions, _unknown_keys, _vector)
from .base import SaltLaw


def _check_table(eta: np.ndarray, sigma: np.ndarray, point: Callable[[str, int], str],
                 names: tuple[str, str], fixes: tuple[str, str]) -> None:
    """The checks of a salt table's finite, equally long columns, shared by
    :class:`TableSalt` and :meth:`TableSalt.from_csv`: eta >= 0, plausible magnitudes (no
    unit slip), eta strictly increasing, sigma strictly monotone.

    ``point(column, i)`` names value i of column "eta" or "sigma" in a message
    ("eta_points[3]", "eta (line 5)"); `names` are the columns' names and `fixes` say how
    to give each in the right unit.
    """
    if np.any(eta < 0):
        i = int(np.flatnonzero(eta < 0)[0])
        raise ValueError(f"{names[0]} must be >= 0 (mol/L), got {point('eta', i)} = "
                         f"{float(eta[i])!r}")
    _plausible_concentrations(eta, lambda i: point("eta", i), fixes[0])
    step = np.diff(eta)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        why = ("the same concentration twice: merge or drop one" if eta[i] == eta[i - 1]
               else "sort the points by concentration")
        raise ValueError(f"{names[0]} must be strictly increasing; {point('eta', i)} = "
                         f"{float(eta[i])!r} follows {point('eta', i - 1)} = "
                         f"{float(eta[i - 1])!r} ({why})")
    _plausible_tensions(sigma, lambda i: point("sigma", i), fixes[1])
    d = np.sign(np.diff(sigma))
    if np.any(d == 0) or np.any(d != d[0]):
        i = int(np.flatnonzero((d == 0) | (d != d[0]))[0]) + 1
        raise ValueError(
            f"{names[1]} must be strictly monotone in eta (its inverse gives the kink "
            f"boundary); {point('sigma', i)} = {float(sigma[i])!r} N/m after "
            f"{point('sigma', i - 1)} = {float(sigma[i - 1])!r} breaks the trend; smooth "
            "the data or fit a law (SaltModel.fit, LinearSalt.fit)")


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class TableSalt(SaltLaw):
    """Measured tensions: a table (eta, sigma) with monotone cubic interpolation.

    Between the points sigma(eta) is the PCHIP interpolant (Fritsch-Carlson,
    scipy.interpolate.PchipInterpolator): it passes through every point, has a
    continuous slope, and is monotone wherever the data are, with no overshoot.
    That matters here: the kink boundary in eta is found by inverting sigma(eta), which
    needs a strictly monotone law. A cubic spline can overshoot between points (and
    make a monotone table non-invertible); linear interpolation is monotone too but has
    a slope that jumps at every point.

    Outside the table the model refuses (ValueError naming the concentration) unless
    ``extrapolate=True``; then it continues linearly with the end slopes and warns
    (:class:`SaltExtrapolationWarning`).

    Parameters
    ----------
    eta_points : sequence of float
        Concentrations, mol/L, finite, ``>= 0``, strictly increasing, at least 2, at most
        30 mol/L (a larger value is mmol/L read as mol/L, refused naming the slip).
    sigma_points : sequence of float
        Tensions at `eta_points`, N/m, finite, strictly monotone (rising or falling),
        ``|sigma| <= 1`` N/m (a larger value is mN/m read as N/m, refused naming the
        slip).
    extrapolate : bool, default False
        Allow eta outside [eta_points[0], eta_points[-1]] (with a warning).
    source : str, default ""
        Where the data come from (a citation); stored in the metadata.
    temperature, bending_stiffness, persistence_length, length_unit
        As for :class:`SaltModel` (K, J m, m, m); the temperature enters only
        A = k_B T L_p and should be the one of the measurements.

    Raises
    ------
    ValueError
        If the table is not as described, or another parameter is invalid.

    Examples
    --------
    >>> salt = TableSalt([0.0, 0.5, 1.0], [0.0720, 0.0728, 0.0736])
    >>> salt.direction
    1
    """

    eta_points: tuple
    sigma_points: tuple
    extrapolate: bool = False
    source: str = ""
    temperature: float = 298.15
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "table"
    description = ("measured table (eta, sigma), monotone cubic (PCHIP) interpolation, "
                   "linear beyond the ends only with extrapolate; "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")
    # salt_units in the order of the maps written before the registry (no eta)
    units_order = ("eta_points", "sigma_points", "temperature", "bending_stiffness",
                   "persistence_length", "length_unit")
    spec_options = ("file", "eta_unit", "sigma_unit")        # from_spec: a CSV table

    def _checked(self, temperature):
        eta = _vector("eta_points", self.eta_points, "mol/L")
        sigma = _vector("sigma_points", self.sigma_points, "N/m")
        if eta.size < 2:
            raise ValueError(f"a salt table needs at least 2 points, got eta_points = "
                             f"{eta.tolist()}")
        if sigma.size != eta.size:
            raise ValueError(f"eta_points and sigma_points must have the same length, got "
                             f"{eta.size} and {sigma.size}")
        _check_table(eta, sigma, lambda column, i: f"{column}_points[{i}]",
                     ("eta_points", "sigma_points"),
                     ("give eta_points in mol/L", "give sigma_points in N/m"))
        if not isinstance(self.source, str):
            raise KinkmapTypeError(f"source must be a str (a citation), got "
                                   f"source={checks.shown(self.source)}")
        return {"eta_points": tuple(eta.tolist()), "sigma_points": tuple(sigma.tolist()),
                "extrapolate": _flag("extrapolate", self.extrapolate)}

    @classmethod
    def from_spec(cls, spec):
        """The table from a ``[salt]`` table: ``eta`` and ``sigma`` lists (or
        ``eta_points``, ``sigma_points``), or ``file`` (a CSV table, read by
        :meth:`from_csv` with the optional ``eta_unit`` and ``sigma_unit``), and the
        other fields."""
        kwargs = dict(spec)
        valid = [f.name for f in dataclasses.fields(cls)]
        if "file" in kwargs:
            path = kwargs.pop("file")
            units = {k: kwargs.pop(k) for k in ("eta_unit", "sigma_unit") if k in kwargs}
            valid = [v for v in valid if v not in cls._array_fields()]
            _unknown_keys(cls.law, kwargs, valid + list(cls.spec_options))
            return cls.from_csv(path, **units, **kwargs)
        for short, name in (("eta", "eta_points"), ("sigma", "sigma_points")):
            if short in kwargs:
                if name in kwargs:
                    raise ValueError(f"give {short} or {name} for the table salt model, "
                                     "not both")
                kwargs[name] = kwargs.pop(short)
        _unknown_keys(cls.law, kwargs, valid + ["eta", "sigma", "file"])
        if not {"eta_points", "sigma_points"} <= set(kwargs):
            raise ValueError("the table salt model needs eta and sigma (lists, mol/L and "
                             "N/m) or file (a CSV table)")
        return cls(**kwargs)

    def label(self) -> str:
        src = f", {self.source}" if self.source else ""
        return (f"measured table of {len(self.eta_points)} points, "
                f"eta {self.eta_points[0]:.4g}-{self.eta_points[-1]:.4g} mol/L{src}")

    @functools.cached_property
    def _pchip(self):
        from scipy.interpolate import PchipInterpolator

        return PchipInterpolator(np.asarray(self.eta_points), np.asarray(self.sigma_points),
                                 extrapolate=False)

    @functools.cached_property
    def _end_slopes(self) -> tuple[float, float]:
        d = self._pchip.derivative()
        return float(d(self.eta_points[0])), float(d(self.eta_points[-1]))

    @property
    def eta_valid(self):
        return (self.eta_points[0], self.eta_points[-1])

    def _range_reason(self):
        return f"the table's {len(self.eta_points)} points"

    @property
    def direction(self) -> int:
        return int(np.sign(self.sigma_points[-1] - self.sigma_points[0]))

    def _evaluate(self, eta: np.ndarray, slope: bool = False) -> np.ndarray:
        lo, hi = self.eta_points[0], self.eta_points[-1]
        inside = np.clip(eta, lo, hi)
        out = (self._pchip.derivative() if slope else self._pchip)(inside)
        s_lo, s_hi = self._end_slopes
        below, above = eta < lo, eta > hi
        if slope:
            return np.where(below, s_lo, np.where(above, s_hi, out))
        out = np.where(below, self.sigma_points[0] + s_lo * (eta - lo), out)
        return np.where(above, self.sigma_points[-1] + s_hi * (eta - hi), out)

    def _sigma(self, eta):
        return _elementwise(self._evaluate, eta)

    def _dsigma_deta(self, eta):
        return self._evaluate(np.asarray(eta, dtype=float), slope=True)

    def _eta_for_sigma1(self, sigma1):
        """Inverse of the interpolant (root of the cubic piece, Brent's method); NaN
        outside the table's sigma range unless extrapolate=True (then the linear
        continuation, where it gives eta >= 0, with a warning)."""
        return _elementwise(self._invert, sigma1)

    def _invert(self, sigma1: np.ndarray) -> np.ndarray:
        from scipy.optimize import brentq

        d = self.direction
        eta_k = np.asarray(self.eta_points)
        key = d * np.asarray(self.sigma_points)               # increasing along eta
        target = d * np.asarray(sigma1, dtype=float) / self.scale
        out = np.full(target.shape, np.nan)
        flat_t, flat_o = target.ravel(), out.ravel()
        tol = 8 * np.finfo(float).eps * float(np.max(np.abs(key)))
        extrapolated = False
        for j, y in enumerate(flat_t):
            if key[0] - tol <= y <= key[-1] + tol:
                y = min(max(y, key[0]), key[-1])
                k = int(np.searchsorted(key, y))
                if key[k] == y:
                    flat_o[j] = eta_k[k]
                    continue
                a, b = eta_k[k - 1], eta_k[k]

                def g(e, y=y):
                    return d * float(self._pchip(e)) - y

                ga, gb = g(a), g(b)
                if ga >= 0 or gb <= 0:                 # y within rounding of a knot
                    flat_o[j] = a if abs(ga) <= abs(gb) else b
                else:
                    flat_o[j] = brentq(g, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps)
            elif self.extrapolate:
                s_lo, s_hi = self._end_slopes
                end, slope = (0, s_lo) if y < key[0] else (-1, s_hi)
                if slope != 0:
                    e = eta_k[end] + (d * y - self.sigma_points[end]) / slope
                    if e >= 0:
                        flat_o[j] = e
                        extrapolated = True
        if extrapolated:
            warnings.warn("eta_for_sigma1: some sigma1 lie outside the table's range; "
                          "extrapolating linearly, as asked by extrapolate=True",
                          SaltExtrapolationWarning, stacklevel=4)
        return out

    @classmethod
    def from_csv(cls, path, *, eta_unit: str = "mol/L", sigma_unit: str = "N/m",
                 **kwargs) -> "TableSalt":
        """Read a table from a CSV file with two columns (eta, sigma) and a header line.

        Parameters
        ----------
        path : str or path-like
            The file, UTF-8 text (a byte-order mark is allowed): a header line naming
            the two columns, then one line ``eta,sigma`` per point. Blank lines, lines
            starting with ``#`` and anything after a ``#`` are comments.
        eta_unit : {"mol/L", "mmol/L"}
            Unit of the first column.
        sigma_unit : {"N/m", "mN/m"}
            Unit of the second column.
        **kwargs
            Other :class:`TableSalt` parameters (``source``, ``extrapolate``, ...).

        Raises
        ------
        ValueError
            On an unknown unit, or a file that is not such a table, naming the file and
            the line: not UTF-8, empty, no header line (the first line holds numbers),
            no data, a line of more or fewer than 2 columns, a value that is not a
            finite number, or values the table refuses (see :class:`TableSalt`; a
            tension beyond 1 N/m or a concentration beyond 30 mol/L names the unit
            slip and the ``sigma_unit`` / ``eta_unit`` to pass).
        """
        eta_scale = {"mol/L": 1.0, "mmol/L": 1e-3}
        sigma_scale = {"N/m": 1.0, "mN/m": 1e-3}
        path = checks.path("path", path)
        checks.name("eta_unit", eta_unit, list(eta_scale))
        checks.name("sigma_unit", sigma_unit, list(sigma_scale))
        if os.path.isdir(path):
            raise ValueError(f"{path}: is a directory, not a CSV table")
        lines, rows = _csv_rows(path)
        eta = rows[:, 0] * eta_scale[eta_unit]
        sigma = rows[:, 1] * sigma_scale[sigma_unit]
        other = {"mol/L": "mmol/L", "mmol/L": "mol/L", "N/m": "mN/m", "mN/m": "N/m"}
        fixes = (f"pass eta_unit={other[eta_unit]!r} if the file is in {other[eta_unit]}"
                 if eta_unit == "mol/L" else "check the file's eta column",
                 f"pass sigma_unit={other[sigma_unit]!r} if the file is in "
                 f"{other[sigma_unit]}" if sigma_unit == "N/m"
                 else "check the file's sigma column")
        try:
            _check_table(eta, sigma, lambda column, i: f"{column} (line {lines[i]})",
                         ("eta", "sigma"), fixes)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        try:
            return cls(tuple(eta), tuple(sigma), **kwargs)
        except KinkmapTypeError:
            raise                                   # a keyword's type: not the file's
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _csv_rows(path: str) -> tuple[list[int], np.ndarray]:
    """The data of a two-column CSV salt table: (line numbers, array of shape (n, 2)).

    Parsed here rather than by numpy.loadtxt so that every refusal names the file and
    the line (loadtxt counts rows from the first data line and reads a file of one
    numeric line as a header plus nothing).
    """
    with open(path, "rb") as fh:
        raw = fh.read()
    if b"\0" in raw:
        raise ValueError(f"{path}: a binary file (it holds NUL bytes), not a CSV text table")
    try:
        text = raw.decode("utf-8-sig")          # -sig: a spreadsheet's byte-order mark
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ValueError(f"{path}: not UTF-8 text (byte {raw[exc.start]:#04x} on line "
                         f"{line}); save the table as UTF-8 CSV") from None
    content = [(n, ln.split("#", 1)[0].strip())
               for n, ln in enumerate(text.splitlines(), start=1)]
    content = [(n, ln) for n, ln in content if ln]
    expected = ("a salt table is a header line naming its 2 columns (e.g. 'eta,sigma') "
                "and one line 'eta,sigma' per point")
    if not content:
        raise ValueError(f"{path}: no header and no data: {expected}")
    (n0, header), data = content[0], content[1:]
    fields = [f.strip() for f in header.split(",")]
    if len(fields) == 2 and all(_is_float(f) for f in fields):
        raise ValueError(f"{path}, line {n0}: {header!r} holds numbers, not a header: "
                         f"{expected}; add a header line (the first line is not read as "
                         "data)")
    if len(fields) != 2:
        raise ValueError(f"{path}, line {n0}: expected 2 columns (eta, sigma), got "
                         f"{len(fields)}{_separator_hint(header, fields)} in the header "
                         f"{header!r}")
    if not data:
        raise ValueError(f"{path}: no data after the header line {header!r}: {expected}")
    lines, rows = [], []
    for n, ln in data:
        fields = [f.strip() for f in ln.split(",")]
        if len(fields) != 2:
            raise ValueError(f"{path}, line {n}: expected 2 columns (eta, sigma), got "
                             f"{len(fields)}{_separator_hint(ln, fields)}: {ln!r}")
        for column, f in zip(("eta", "sigma"), fields):
            if not _is_float(f):
                raise ValueError(f"{path}, line {n}: {column} = {f!r} is not a number "
                                 "(expected a numeric two-column table after the header)")
            if not math.isfinite(float(f)):
                raise ValueError(f"{path}, line {n}: {column} = {f} is not finite")
        lines.append(n)
        rows.append([float(f) for f in fields])
    if len(rows) < 2:
        raise ValueError(f"{path}: only one data line (line {lines[0]}); a salt table needs "
                         "at least 2 points")
    return lines, np.array(rows, dtype=float)


def _separator_hint(line: str, fields: list[str]) -> str:
    """Why a CSV line may not have 2 columns, if a common cause shows."""
    if len(fields) > 2 and fields[-1] == "":
        return " (a trailing comma?)"
    if len(fields) == 1 and any(c in line for c in ";\t "):
        return " (the columns must be separated by a comma)"
    return ""


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
