"""What a calibration of a salt law on measured tensions determined: :class:`Calibration`
(values, covariance, identifiability), as a model carries it and a map stores it."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from ._shared import _FIT_PREFIX, SaltFitWarning, _parameter


@dataclasses.dataclass(frozen=True, eq=False)
class Calibration:
    """What a fit determined: values, covariance, and whether the data determine them.

    Attributes
    ----------
    parameters : tuple of str
        Fitted parameter names, in the order of `values` and `covariance`.
    values : tuple of float
        Best-fit values (SI units of the model's fields; K in L/mol).
    covariance : numpy.ndarray
        Parameter covariance, shape (n, n), same units squared (read-only).
    correlation : numpy.ndarray
        Correlation matrix, shape (n, n) (NaN where undefined).
    absolute_sigma : bool
        True if the covariance comes from the given absolute errors; False if scaled
        by chi^2 / dof (the noise estimated from the residuals).
    n_points : int
        Number of data points.
    chi2 : float
        Weighted residual sum of squares.
    problems : tuple of str
        Why parameters are not identifiable (empty if they are).
    """

    parameters: tuple
    values: tuple
    covariance: np.ndarray
    correlation: np.ndarray
    absolute_sigma: bool
    n_points: int
    chi2: float
    problems: tuple

    @classmethod
    def build(cls, names, values, unscaled, absolute, n_points, chi2, limit, problems,
              who) -> "Calibration":
        """Scale the covariance, diagnose identifiability, warn (SaltFitWarning)."""
        unscaled = np.asarray(unscaled, dtype=float)
        dof = n_points - len(names)
        if absolute:
            cov = unscaled.copy()
        else:
            cov = unscaled * (chi2 / dof)
        problems = list(problems)
        finite = bool(np.all(np.isfinite(unscaled)))
        d = np.sqrt(np.abs(np.diag(unscaled))) if finite else np.full(len(names), np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            corr = unscaled / np.outer(d, d)
        if not finite:
            problems.append("the covariance is not finite: the Jacobian is singular, so "
                            "some parameters are not determined by the data")
        else:
            for i in range(len(names)):
                for j in range(i + 1, len(names)):
                    if abs(corr[i, j]) > limit:
                        problems.append(f"corr({names[i]}, {names[j]}) = {corr[i, j]:+.4f} "
                                        f"(|corr| > {limit:g}): only a combination of the "
                                        "two is determined")
            se = np.sqrt(np.diag(cov))
            for name, v, s in zip(names, values, se):
                if s > abs(v):
                    rel = "infinitely many" if v == 0 else f"{s / abs(v):.2g}"
                    problems.append(f"the standard error of {name} is {rel} times its value "
                                    f"({v:.4g}): not determined by the data")
        cov.setflags(write=False)
        corr.setflags(write=False)
        out = cls(tuple(names), tuple(float(v) for v in values), cov, corr, bool(absolute),
                  int(n_points), float(chi2), tuple(problems))
        if problems:
            hint = (" In the near-linear regime K*eta << 1 only the initial slope "
                    "-gamma_max*R*T*K is determined: fit LinearSalt, or measure where "
                    "K*eta ~ 1." if "gamma_max" in names else "")
            warnings.warn(f"{who}.fit: the parameters are not identifiable from these "
                          f"data: {'; '.join(problems)}.{hint}", SaltFitWarning, stacklevel=3)
        return out

    @property
    def identifiable(self) -> bool:
        """True if no problem was found (the standard errors then mean something)."""
        return not self.problems

    @property
    def dof(self) -> int:
        """Degrees of freedom, n_points - number of parameters."""
        return self.n_points - len(self.parameters)

    @property
    def stderr(self) -> np.ndarray:
        """Standard errors of `values` (square roots of the covariance's diagonal)."""
        return np.sqrt(np.diag(self.covariance))

    def interval(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Confidence intervals value +- q stderr, q the normal quantile (absolute
        errors) or Student's t with `dof` degrees of freedom (estimated noise).

        Parameters
        ----------
        level : float, default 0.95
            Coverage, in (0, 1).

        Returns
        -------
        dict of str to (float, float)
            (low, high) for each parameter.
        """
        from scipy import stats

        level = _parameter("level", level, "1")
        if not 0.0 < level < 1.0:
            raise ValueError(f"level must lie in (0, 1), got {level!r}")
        p = 0.5 * (1.0 + level)
        q = stats.norm.ppf(p) if self.absolute_sigma else stats.t.ppf(p, self.dof)
        return {n: (v - q * s, v + q * s)
                for n, v, s in zip(self.parameters, self.values, self.stderr)}

    def summary(self) -> str:
        """A few lines for people: each value with its standard error, or the problems
        instead of meaningless intervals."""
        if not self.identifiable:
            return ("not identifiable from these data: " + "; ".join(self.problems)
                    + "\nbest-fit values (no meaningful errors): "
                    + ", ".join(f"{n} = {v:.6g}" for n, v in zip(self.parameters,
                                                                 self.values)))
        lines = [f"{n} = {v:.6g} +- {s:.2g}"
                 for n, v, s in zip(self.parameters, self.values, self.stderr)]
        noise = "absolute errors" if self.absolute_sigma else "noise from the residuals"
        lines.append(f"({self.n_points} points, chi2 = {self.chi2:.4g}, {noise})")
        return "\n".join(lines)

    def attrs(self) -> dict[str, Any]:
        """As flat netCDF attributes, keys prefixed ``salt_fit_``."""
        return {_FIT_PREFIX + "parameters": " ".join(self.parameters),
                _FIT_PREFIX + "values": np.asarray(self.values, dtype=float),
                _FIT_PREFIX + "covariance": np.asarray(self.covariance, dtype=float).ravel(),
                _FIT_PREFIX + "correlation": np.asarray(self.correlation, dtype=float).ravel(),
                _FIT_PREFIX + "absolute_sigma": int(self.absolute_sigma),
                _FIT_PREFIX + "points": int(self.n_points),
                _FIT_PREFIX + "chi2": float(self.chi2),
                _FIT_PREFIX + "problems": " | ".join(self.problems)}

    @classmethod
    def from_attrs(cls, attrs: Mapping) -> "Calibration":
        """Rebuild from :meth:`attrs` output; ValueError if a key is missing or bad."""
        keys = ("parameters", "values", "covariance", "correlation", "absolute_sigma",
                "points", "chi2", "problems")
        missing = [_FIT_PREFIX + k for k in keys if _FIT_PREFIX + k not in attrs]
        if missing:
            raise ValueError(f"attrs lacks the calibration keys {missing}")
        names = tuple(str(attrs[_FIT_PREFIX + "parameters"]).split())
        n = len(names)
        values = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "values"], dtype=float))
        cov = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "covariance"], dtype=float))
        corr = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "correlation"], dtype=float))
        if values.size != n or cov.size != n * n or corr.size != n * n:
            raise ValueError(f"salt_fit_* attributes are inconsistent: {n} parameters, "
                             f"{values.size} values, {cov.size} covariance entries")
        cov, corr = cov.reshape(n, n), corr.reshape(n, n)
        cov.setflags(write=False)
        corr.setflags(write=False)
        problems = str(attrs[_FIT_PREFIX + "problems"])
        return cls(names, tuple(values.tolist()), cov, corr,
                   bool(int(attrs[_FIT_PREFIX + "absolute_sigma"])),
                   int(attrs[_FIT_PREFIX + "points"]), float(attrs[_FIT_PREFIX + "chi2"]),
                   tuple(problems.split(" | ")) if problems else ())
