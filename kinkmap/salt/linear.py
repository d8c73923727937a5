"""The linear increment law ``sigma0 + (d sigma/d eta) eta`` (:class:`LinearSalt`, with
its calibration :meth:`LinearSalt.fit`)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import checks
from ._fitting import _correlation_limit, _curve_fit, _fit_data, _fit_mechanics
from ._shared import _parameter, _plausible_tensions, _where
from .base import SaltLaw
from .calibration import Calibration

@checks.checked_class
@dataclasses.dataclass(frozen=True, kw_only=True)
class LinearSalt(SaltLaw):
    r"""Linear increment law: :math:`\sigma(\eta) = \sigma_0 + (d\sigma/d\eta)\,\eta`.

    The common description of simple inorganic salts at an air-water interface, whose
    tension rises by a few mN/m per mol/L (a positive increment); a negative increment
    lowers it. It is Eq. 12's limit ``K eta << 1`` with
    ``increment = -Gamma_max R T K``.

    Parameters
    ----------
    sigma0 : float, default 0.072
        Tension at eta = 0, N/m, finite, ``|sigma0| <= 1`` N/m (as for
        :class:`SaltModel`). Default: water at 25 C.
    increment : float
        Surface tension increment d sigma / d eta, N/m per mol/L (N L m^-1 mol^-1), any
        finite real. Required: kinkmap ships no value for any salt.
    temperature, bending_stiffness, persistence_length, length_unit
        As for :class:`SaltModel` (K, J m, m, m); here the temperature enters only
        A = k_B T L_p.

    Raises
    ------
    ValueError
        If a parameter is not a finite real number or is out of its range.

    Examples
    --------
    >>> salt = LinearSalt(increment=1.6e-3)            # 1.6 mN/m per mol/L
    >>> round(salt.sigma(0.5), 6)
    0.0728
    """

    sigma0: float = 0.072
    increment: float
    temperature: float = 298.15
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "linear"
    law_parameters = ("sigma0", "increment")
    description = ("linear increment law: sigma = sigma0 + increment*eta; "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")

    def _checked(self, temperature):
        sigma0 = _parameter("sigma0", self.sigma0, "N/m")
        _plausible_tensions(sigma0, lambda i: "sigma0", "sigma0 is in N/m")
        return {"sigma0": sigma0,
                "increment": _parameter("increment", self.increment, "(N/m)/(mol/L)")}

    @property
    def direction(self) -> int:
        return int(np.sign(self.increment))

    def label(self) -> str:
        return (f"linear, sigma0 = {self.sigma0:.4g} N/m, "
                f"d sigma/d eta = {self.increment:.4g} N/m per mol/L")

    def _sigma(self, eta):
        return self.sigma0 + self.increment * eta

    def _dsigma_deta(self, eta):
        return np.full(np.shape(eta), self.increment)

    def _dsigma_dparameters(self, eta):
        return np.stack([np.ones_like(eta), np.asarray(eta, dtype=float)])

    def _eta_for_sigma1(self, sigma1):
        """eta = (sigma1 - sigma0 l^3/A) / (increment l^3/A); NaN where that is < 0 or
        the increment is 0; every sigma1 on the law's side of sigma1(0) is reached."""
        if self.increment == 0.0:
            return sigma1 * np.nan
        eta = (sigma1 - self.sigma0 * self.scale) / (self.increment * self.scale)
        return _where(eta >= 0, eta)

    @classmethod
    def fit(cls, eta, sigma, sigma_err=None, *, temperature: float = 298.15,
            absolute_sigma: bool | None = None, correlation_limit: float = 0.999,
            **mechanics) -> "LinearSalt":
        """Calibrate the linear law on measured tensions (scipy.optimize.curve_fit).

        Fitted: ``sigma0`` (N/m) and ``increment`` (N/m per mol/L); fixed: the
        temperature and the mechanics. Parameters, returns, warnings and errors as
        for :meth:`SaltModel.fit` (at least 2 distinct concentrations; the covariance
        is exact for this linear model).
        """
        from scipy.optimize import curve_fit

        T = _parameter("temperature", temperature, "K", positive=True)
        eta, sigma, err, absolute = _fit_data(cls, eta, sigma, sigma_err, absolute_sigma,
                                              len(cls.law_parameters))
        limit = _correlation_limit(correlation_limit)
        mechanics = _fit_mechanics(cls, mechanics)
        if np.unique(eta).size < 2:
            raise ValueError("LinearSalt.fit needs at least 2 distinct concentrations, "
                             f"got eta = {eta.tolist()!r}")

        def f(x, s0, inc):
            return s0 + inc * x

        def jac(x, s0, inc):
            return np.column_stack([np.ones_like(x), x])

        w = 1.0 / err
        p0 = np.linalg.lstsq(np.column_stack([w, w * eta]), w * sigma, rcond=None)[0]
        popt, pcov, converged = _curve_fit(curve_fit, f, jac, eta, sigma, err, p0)
        problems = [] if converged else ["curve_fit did not converge"]
        chi2 = float(np.sum(((f(eta, *popt) - sigma) / err) ** 2))
        values = (float(popt[0]), float(popt[1]))
        model = cls(sigma0=values[0], increment=values[1], temperature=T, **mechanics)
        cal = Calibration.build(cls.law_parameters, values, pcov, absolute, eta.size, chi2,
                                limit, problems, cls.__name__)
        return model._with_calibration(cal)
