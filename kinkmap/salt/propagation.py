"""A calibrated law's parameter covariance carried to a derived quantity (:func:`propagate`,
:class:`Propagation`), by the delta method or by sampling."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import checks
from ..checks import KinkmapTypeError
from ._shared import _parameter
from .base import SaltLaw

@dataclasses.dataclass(frozen=True, eq=False)
class Propagation:
    """A derived quantity with its standard error (see :func:`propagate`).

    Attributes
    ----------
    value : float or numpy.ndarray
        g at the best-fit parameters.
    stderr : float or numpy.ndarray
        Its standard error.
    method : str
        "delta" or "sampling".
    mean : float or numpy.ndarray
        Mean of g over the draws ("sampling"; equal to `value` for "delta").
    samples : int
        Draws used ("sampling"; 0 for "delta").
    rejected : int
        Draws that gave no valid model (e.g. K < 0) and were left out.
    """

    value: Any
    stderr: Any
    method: str
    mean: Any
    samples: int = 0
    rejected: int = 0


def _replaced(model, names, theta):
    return dataclasses.replace(model, **{n: float(v) for n, v in zip(names, theta)})


@checks.checked
def propagate(model: SaltLaw, g: Callable[[SaltLaw], Any], *, method: str = "delta",
              step: float = 1e-3, samples: int = 4000, seed=None) -> Propagation:
    """Carry a calibrated model's parameter covariance to a derived quantity g(model).

    Parameters
    ----------
    model : SaltLaw
        A model with a calibration (from ``SaltModel.fit`` or ``LinearSalt.fit``).
    g : callable
        ``g(m)`` for a model ``m`` of the same kind with other fitted parameters
        (built by ``dataclasses.replace``); returns a float or an array, e.g.
        ``lambda m: m.eta_for_sigma1(s)`` or ``eta_critical`` from ``boundary``.
    method : {"delta", "sampling"}
        "delta": first order, ``stderr^2 = J C J^T`` with J by central differences of
        g. "sampling": draw the parameters from N(values, C), evaluate g on each draw,
        and take the standard deviation (no linearisation; draws that make an invalid
        model are counted in ``rejected`` and left out, non-finite g ignored).
    step : float, default 1e-3
        "delta": the difference step of each parameter, in units of its standard error.
    samples : int, default 4000
        "sampling": number of draws.
    seed : int or numpy.random.Generator, optional
        "sampling": the random generator or its seed.

    Returns
    -------
    Propagation

    Raises
    ------
    ValueError
        If the model has no calibration, its covariance is not finite, or an option is
        invalid.
    """
    if not isinstance(model, SaltLaw):
        raise KinkmapTypeError(f"model must be a calibrated salt model (SaltModel.fit, "
                               f"LinearSalt.fit), got model={checks.shown(model)}")
    checks.callback("g", g, allow_none=False)
    checks.name("method", method, ("delta", "sampling"))
    cal = model._require_calibration()
    if not np.all(np.isfinite(cal.covariance)):
        raise ValueError("the calibration's covariance is not finite: nothing to propagate "
                         f"({'; '.join(cal.problems)})")
    names, theta, cov = cal.parameters, np.asarray(cal.values), cal.covariance
    value = g(model)
    scalar = np.ndim(value) == 0
    if method == "delta":
        step = _parameter("step", step, "standard errors", positive=True)
        jac = []
        for i, s in enumerate(np.sqrt(np.diag(cov))):
            h = step * s if s > 0 else 0.0
            if h == 0.0:
                jac.append(np.zeros(np.shape(value)))
                continue
            e = np.zeros_like(theta)
            e[i] = h
            up = np.asarray(g(_replaced(model, names, theta + e)), dtype=float)
            down = np.asarray(g(_replaced(model, names, theta - e)), dtype=float)
            jac.append((up - down) / (2.0 * h))
        jac = np.stack(jac)                         # (n,) + shape of g
        stderr = np.sqrt(np.einsum("i...,ij,j...->...", jac, cov, jac))
        return Propagation(value if scalar else np.asarray(value),
                           float(stderr) if scalar else stderr, "delta",
                           value if scalar else np.asarray(value))
    samples = checks.count("samples", samples, minimum=2, maximum=10**8)
    rng = np.random.default_rng(seed)
    # Draw in units of the standard errors: the covariance's entries span many decades
    # (K^2 against gamma_max^2), and its eigenvectors would carry rounding from the
    # largest into the smallest; the correlation matrix is well scaled.
    se = np.sqrt(np.diag(cov))
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = np.where(np.outer(se, se) > 0, cov / np.outer(se, se), 0.0)
    np.fill_diagonal(corr, 1.0)
    z = rng.multivariate_normal(np.zeros(theta.size), corr, size=int(samples), method="eigh")
    draws = theta + z * se
    out, rejected = [], 0
    for t in draws:
        try:
            m = _replaced(model, names, t)
        except ValueError:
            rejected += 1
            continue
        out.append(np.asarray(g(m), dtype=float))
    if len(out) < 2:
        raise ValueError(f"only {len(out)} of {samples} draws gave a valid model")
    vals = np.stack(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        stderr = np.nanstd(vals, axis=0, ddof=1)
        mean = np.nanmean(vals, axis=0)
    return Propagation(value if scalar else np.asarray(value),
                       float(stderr) if scalar else stderr, "sampling",
                       float(mean) if scalar else mean, len(out), rejected)
