"""What the calibrations of the salt laws share (``SaltModel.fit``, ``LinearSalt.fit``):
the checks of the measured data and of the options, and the least-squares call."""

from __future__ import annotations

import inspect
import warnings

import numpy as np

from .. import checks
from ..checks import KinkmapTypeError, suggest
from ._shared import (_flag, _parameter, _plausible_concentrations, _plausible_tensions,
                      _vector)


def _fit_data(cls, eta, sigma, sigma_err, absolute_sigma, n_params):
    """Checked fit inputs: (eta, sigma, sigma_err as an array, absolute_sigma)."""
    name = cls.__name__ + ".fit"
    eta = _vector("eta", eta, "mol/L")
    sigma = _vector("sigma", sigma, "N/m")
    if sigma.size != eta.size:
        raise ValueError(f"{name}: eta and sigma must have the same length, got "
                         f"{eta.size} and {sigma.size}")
    if np.any(eta < 0):
        i = int(np.flatnonzero(eta < 0)[0])
        raise ValueError(f"{name}: eta must be >= 0 (mol/L); eta[{i}] = {float(eta[i])!r}")
    try:            # measured values in mN/m or mmol/L, read as N/m or mol/L
        _plausible_concentrations(eta, lambda i: f"eta[{i}]", "give eta in mol/L")
        _plausible_tensions(sigma, lambda i: f"sigma[{i}]", "give sigma in N/m")
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    if sigma_err is None:
        err = np.ones_like(sigma)
    else:
        err = checks.real_array("sigma_err", sigma_err, unit="N/m")
        if err.ndim and err.shape != sigma.shape:
            raise ValueError(f"{name}: sigma_err must be one number or one per point "
                             f"({sigma.size}), got shape {err.shape}")
        err = _vector("sigma_err", np.broadcast_to(err, sigma.shape), "N/m")
        if np.any(err <= 0):
            i = int(np.flatnonzero(err <= 0)[0])
            raise ValueError(f"{name}: sigma_err must be > 0 (N/m); "
                             f"sigma_err[{i}] = {float(err[i])!r}")
    if absolute_sigma is None:
        absolute_sigma = sigma_err is not None
    absolute_sigma = _flag("absolute_sigma", absolute_sigma)
    if absolute_sigma and sigma_err is None:
        raise ValueError(f"{name}: absolute_sigma=True needs sigma_err (the absolute "
                         "errors of sigma, N/m)")
    if not absolute_sigma and eta.size <= n_params:
        raise ValueError(f"{name}: {eta.size} points leave no degree of freedom to estimate "
                         f"the noise of {n_params} parameters; give more points or sigma_err")
    return eta, sigma, err, absolute_sigma


def _correlation_limit(value) -> float:
    value = _parameter("correlation_limit", value, "1")
    if not 0.0 < value < 1.0:
        raise ValueError(f"correlation_limit must lie in (0, 1), got {value!r}")
    return value


def _fit_mechanics(cls, mechanics: dict) -> dict:
    allowed = ["bending_stiffness", "persistence_length", "length_unit"]
    named = [p for p in inspect.signature(cls.fit).parameters if p != "mechanics"]
    checks.keywords(f"{cls.__name__}.fit", mechanics, allowed, near_only=False,
                    error=lambda key: KinkmapTypeError(
                        f"{cls.__name__}.fit got an unknown keyword {key!r}"
                        f"{suggest(key, named + allowed)}; its parameters: "
                        f"{', '.join(named)} and the model's {', '.join(allowed)}"))
    return mechanics


def _curve_fit(curve_fit, f, jac, eta, sigma, err, p0):
    """(popt, unscaled covariance, converged). The covariance is (J^T W J)^-1 at popt
    (curve_fit with absolute_sigma=True); scaling by the residuals is done by
    Calibration, which also keeps the correlations when chi^2 is 0."""
    from scipy.optimize import OptimizeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        try:
            popt, pcov = curve_fit(f, eta, sigma, p0=p0, sigma=err, absolute_sigma=True,
                                   jac=jac, method="lm", maxfev=20000)
            return popt, pcov, True
        except RuntimeError:
            J = jac(eta, *p0) / err[:, None]
            return np.asarray(p0, float), np.linalg.pinv(J.T @ J), False
