"""The Szyszkowski-Langmuir isotherm of seed Eq. 12 (:class:`SaltModel`, kinkmap's default
salt law, with its calibration :meth:`SaltModel.fit`) and :data:`DEFAULT_SALT`."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import checks
from ._fitting import _correlation_limit, _curve_fit, _fit_data, _fit_mechanics
from ._shared import GAS_CONSTANT, _parameter, _plausible_tensions, _where
from .base import SaltLaw
from .calibration import Calibration

_CHI2_1DOF_95 = 3.841458820694124  # 95 % quantile of chi^2 with one degree of freedom

_SZ_DESCRIPTION = ("Szyszkowski-Langmuir isotherm, seed Eq. 12: "
                   "sigma = sigma0 - gamma_max*R*T*ln(1 + K*eta) (gamma_max > 0: tension "
                   "falls, a surfactant; < 0: it rises, an inorganic salt); "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9); "
                   "defaults illustrative")


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class SaltModel(SaltLaw):
    r"""Interfacial tension against salt concentration, seed Eq. 12 (Szyszkowski).

    .. math::

        \sigma(\eta) = \sigma_0 - \Gamma_{max} R T \ln(1 + K\eta),
        \qquad \sigma_1 = \sigma\, l^3 / A

    with :math:`\sigma_1` the dimensionless traction parameter of seed Eq. 9 (the seed
    defines :math:`\sigma_1 = \sigma/A` after Eq. 8; ``l`` makes it dimensionless, see
    docs/model.md). ``R`` is :data:`GAS_CONSTANT`; the logarithm is natural.

    The surface excess is signed (Gibbs): ``gamma_max > 0`` is a surfactant, adsorbed at
    the interface, and the tension falls with eta; ``gamma_max < 0`` is a salt depleted
    from the interface (NaCl, MgCl2, ZnCl2 at air-water), and the tension rises. The
    seawater correlation of Sharqawy et al. 2010 (:class:`SharqawySeawaterSalt`) has
    this form with ``gamma_max = -4.4e-7 mol/m^2`` and ``K = 1.93 L/mol`` at 25 C.

    All defaults are ILLUSTRATIVE orders of magnitude: the seed gives no values and
    its source (Xiao, Huang, Wang 2014, J. Biol. Phys. 40:179-192) was not available.

    Parameters
    ----------
    sigma0 : float, default 0.072
        Interfacial tension of the pure solvent, N/m, finite, ``|sigma0| <= 1`` N/m
        (a larger value is a tension in mN/m read as N/m, and is refused naming the
        slip). Default: water at 25 C (0.0720 N/m).
    gamma_max : float, default 1e-6
        Saturation surface excess Gamma_max, mol/m^2, any finite real (sign as above).
        Default: an order of magnitude for a saturated adsorbed monolayer (about
        1.7 nm^2 per molecule).
    temperature : float, default 298.15
        Temperature T, K, ``> 0``.
    K : float, default 1e3
        Adsorption constant, L/mol, ``>= 0`` (so that 1 + K eta > 0 for every eta >= 0,
        the isotherm's domain). Default puts the isotherm's knee (``K eta = 1``) at
        1 mM, the Zn2+ range of Han et al. (1997).
    bending_stiffness : float or None, default None
        Bending stiffness A, J m, ``> 0``. ``None`` means
        ``k_B * temperature * persistence_length`` (about 2.06e-28 J m at the
        defaults). After construction this field always holds the value used.
    persistence_length : float or None, default None
        Persistence length L_p, m, ``> 0``. ``None`` means 50e-9 m (B-DNA) when
        `bending_stiffness` is None, and ``A / (k_B T)`` when it is given. Giving
        both raises ValueError unless ``A == k_B T L_p`` to 1e-12 relative.
    length_unit : float, default 1e-9
        Length unit l of the dimensionless model, m, ``> 0``. Default: the B-DNA
        radius, so that ``r = 1`` in the seed's units.

    Raises
    ------
    ValueError
        If a parameter is not a finite real number or is out of its range.

    Notes
    -----
    With ``gamma_max > 0``, sigma becomes negative for
    ``ln(1 + K eta) > sigma0 / (Gamma_max R T)``; :meth:`sigma` allows it (Eq. 9 stays
    defined and the traction changes sign) and :meth:`check_sigma_positive` refuses it.

    Examples
    --------
    >>> m = SaltModel()
    >>> eta = m.eta_for_sigma1(m.sigma1(1e-3))   # mol/L, round trip
    >>> SaltModel(gamma_max=-4.4e-7, K=1.93).direction   # an inorganic salt
    1
    """

    sigma0: float = 0.072
    gamma_max: float = 1e-6
    temperature: float = 298.15
    K: float = 1e3
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "szyszkowski"
    law_parameters = ("sigma0", "gamma_max", "K")
    description = _SZ_DESCRIPTION

    def _checked(self, temperature):
        sigma0 = _parameter("sigma0", self.sigma0, "N/m")
        _plausible_tensions(sigma0, lambda i: "sigma0", "sigma0 is in N/m")
        return {
            "sigma0": sigma0,
            "gamma_max": _parameter("gamma_max", self.gamma_max,
                                    "mol/m^2; > 0 for a surfactant, < 0 for a salt that "
                                    "raises the tension"),
            "K": _parameter("K", self.K, "L/mol", nonnegative=True,
                            why=", so that 1 + K*eta > 0 for every eta >= 0"),
        }

    def illustrative_apart_from(self, swept) -> bool:
        if self.calibration is not None:
            return False
        defaults = {f.name: f.default for f in dataclasses.fields(SaltModel)}
        return any(getattr(self, name) == defaults[name] and name not in swept
                   for name in ("gamma_max", "K"))

    def label(self) -> str:
        return (f"Eq. 12, sigma0 = {self.sigma0 * 1e3:.4g} mN/m, "
                f"gamma_max = {self.gamma_max:.3g} mol/m^2, K = {self.K:.4g} L/mol")

    @property
    def _rt_gamma(self) -> float:
        """Gamma_max R T, N/m: the isotherm's tension scale (signed)."""
        return self.gamma_max * GAS_CONSTANT * self.temperature

    @property
    def direction(self) -> int:
        return int(-np.sign(self.gamma_max * self.K))

    def _sigma(self, eta):
        return self.sigma0 - self._rt_gamma * np.log1p(self.K * eta)

    def _dsigma_deta(self, eta):
        return -self._rt_gamma * self.K / (1.0 + self.K * eta)

    def _dsigma_dparameters(self, eta):
        rt = GAS_CONSTANT * self.temperature
        return np.stack([np.ones_like(eta), -rt * np.log1p(self.K * eta),
                         -self._rt_gamma * eta / (1.0 + self.K * eta)])

    def _eta_for_sigma1(self, sigma1):
        """Closed form of seed Eq. 12 solved for eta (either sign of gamma_max)::

            eta = (exp((sigma0 - sigma1 A / l**3) / (Gamma_max R T)) - 1) / K

        NaN where no eta >= 0 gives sigma1 (sigma1 above sigma1(0) for gamma_max > 0,
        below it for gamma_max < 0), and everywhere when ``gamma_max * K == 0`` (flat).
        ``inf`` where eta exists but exceeds the float range: the isotherm is unbounded
        on its open side, so every sigma1 on that side is reached.
        """
        if self.gamma_max * self.K == 0.0:
            return sigma1 * np.nan
        # Difference in sigma1 units first: sigma1(0) is sigma0*scale to the last bit, so
        # eta = 0 round-trips exactly and rounding never produces a spurious x < 0.
        x = (self.sigma0 * self.scale - sigma1) / (self.scale * self._rt_gamma)
        with np.errstate(over="ignore"):
            eta = np.expm1(x) / self.K
        # x < 0 would give eta in (-1/K, 0): no physical concentration.
        return _where(x >= 0, eta)

    @classmethod
    def fit(cls, eta, sigma, sigma_err=None, *, temperature: float = 298.15,
            absolute_sigma: bool | None = None, correlation_limit: float = 0.999,
            **mechanics) -> "SaltModel":
        r"""Calibrate Eq. 12 on measured tensions (scipy.optimize.curve_fit).

        Fitted: ``sigma0`` (N/m), ``gamma_max`` (mol/m^2, either sign) and ``K``
        (L/mol, kept > 0 by fitting ln K). Fixed: ``temperature`` (Gamma_max enters
        only as Gamma_max R T) and the mechanics. The start is the best K on a
        logarithmic grid with (sigma0, Gamma_max) solved by linear least squares for
        each, so no initial guess is needed.

        Parameters
        ----------
        eta : array_like
            Concentrations, mol/L, 1-D, finite, ``>= 0``, at least 3 distinct values
            and one ``> 0``, at most 30 mol/L (a larger value is mmol/L read as mol/L).
        sigma : array_like
            Measured tensions, N/m, same length, finite, ``|sigma| <= 1`` N/m (a larger
            value is mN/m read as N/m, refused naming the slip).
        sigma_err : float or array_like, optional
            One-standard-deviation errors of `sigma`, N/m, ``> 0``. Without it the
            points are weighted equally and the noise is estimated from the residuals.
        temperature : float, default 298.15
            Temperature of the measurements, K.
        absolute_sigma : bool, optional
            True: `sigma_err` are absolute errors and the covariance is
            ``(J^T W J)^-1``; False: it is scaled by chi^2 / (n - 3). Default: True
            when `sigma_err` is given, False otherwise.
        correlation_limit : float, default 0.999
            Parameters whose correlation exceeds this in magnitude are reported as not
            identifiable (see Notes).
        **mechanics
            ``bending_stiffness``, ``persistence_length``, ``length_unit`` of the
            returned model (as for :class:`SaltModel`).

        Returns
        -------
        SaltModel
            The best-fit model; ``.calibration`` holds the covariance of
            (sigma0, gamma_max, K) in those units (``.covariance``,
            ``.fitted_parameters``), the standard errors, correlations and problems.

        Warns
        -----
        SaltFitWarning
            If the data do not determine the parameters (``calibration.identifiable``
            is then False, and ``calibration.problems`` says why).

        Raises
        ------
        ValueError
            On invalid data or options.

        Notes
        -----
        In the near-linear regime ``K eta << 1`` the isotherm is
        ``sigma0 - Gamma_max R T K eta (1 - K eta / 2 + ...)``: only the product
        Gamma_max K (the initial slope) is determined, Gamma_max and K separately are
        not, their correlation tends to -1 and their standard errors exceed the values.
        That is reported as a problem rather than as an interval of +-800 %; fit
        :class:`LinearSalt` instead, or measure to concentrations where K eta ~ 1.
        Likewise, at ``K eta >> 1`` everywhere only ``sigma0 - Gamma_max R T ln K`` is
        determined. Three checks, any of which makes a problem: the profile likelihood
        of K (chi^2 minimised over sigma0 and Gamma_max at each K of the grid, not
        linearised) stays within 3.84 of its minimum out to an end of the grid; a
        correlation exceeds `correlation_limit`; a standard error exceeds its value.
        """
        from scipy.optimize import curve_fit

        T = _parameter("temperature", temperature, "K", positive=True)
        eta, sigma, err, absolute = _fit_data(cls, eta, sigma, sigma_err, absolute_sigma,
                                              len(cls.law_parameters))
        limit = _correlation_limit(correlation_limit)
        mechanics = _fit_mechanics(cls, mechanics)
        rt = GAS_CONSTANT * T
        positive = eta[eta > 0]
        if positive.size == 0 or np.unique(eta).size < 3:
            raise ValueError("SaltModel.fit needs at least 3 distinct concentrations, one "
                             f"of them > 0 (three parameters), got eta = {eta.tolist()!r}")
        # Profile over K: for a fixed K, Eq. 12 is linear in (sigma0, Gamma_max R T).
        grid = np.geomspace(1e-4 / eta.max(), 1e4 / positive.min(), 321)
        # Weighted normal equations of (sigma0, Gamma R T) for every K of the grid at once.
        w2 = err ** -2.0
        L = -np.log1p(grid[:, None] * eta[None, :])           # d sigma / d(Gamma R T)
        s_1, s_L, s_LL = w2.sum(), L @ w2, (L * L) @ w2
        s_y, s_Ly = w2 @ sigma, (L * sigma) @ w2
        det = s_1 * s_LL - s_L ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            s0 = (s_LL * s_y - s_L * s_Ly) / det
            a = (s_1 * s_Ly - s_L * s_y) / det
            ss = ((s0[:, None] + a[:, None] * L - sigma) ** 2) @ w2
        ss = np.where(det > 0, ss, np.nan)
        i_best = int(np.nanargmin(ss))
        coef = (s0[i_best], a[i_best])
        problems = []
        # Profile likelihood of K, not linearised: the 95 % set {chi2(K) <= min + 3.84}
        # (chi2 with one degree of freedom; noise from the residuals if not absolute)
        # must end inside the grid, or the data do not bound K.
        scale2 = 1.0 if absolute else ss[i_best] / (eta.size - 3)
        inside = ss <= ss[i_best] + _CHI2_1DOF_95 * scale2
        if inside[0] or inside[-1]:
            side = "small" if inside[0] else "large"
            problems.append(
                f"the profile likelihood does not bound K: chi2 stays within "
                f"{_CHI2_1DOF_95} of its minimum out to K = "
                f"{grid[0] if inside[0] else grid[-1]:.3g} L/mol (K*eta "
                f"{'<< 1' if side == 'small' else '>> 1'} at every point)")

        def f(x, s0, a, u):
            return s0 - a * np.log1p(np.exp(u) * x)

        def jac(x, s0, a, u):
            k = np.exp(u)
            return np.column_stack([np.ones_like(x), -np.log1p(k * x), -a * k * x / (1 + k * x)])

        p0 = np.array([coef[0], coef[1], math.log(grid[i_best])])
        popt, pcov, converged = _curve_fit(curve_fit, f, jac, eta, sigma, err, p0)
        if not converged:
            problems.append("curve_fit did not converge; the values are the grid search's")
        K = math.exp(popt[2])
        # (sigma0, Gamma R T, ln K) -> (sigma0, Gamma, K): the Jacobian is diagonal
        t = np.array([1.0, 1.0 / rt, K])
        pcov = pcov * np.outer(t, t)
        values = (float(popt[0]), float(popt[1] / rt), K)
        chi2 = float(np.sum(((f(eta, *popt) - sigma) / err) ** 2))
        model = cls(sigma0=values[0], gamma_max=values[1], temperature=T, K=K, **mechanics)
        cal = Calibration.build(cls.law_parameters, values, pcov, absolute, eta.size, chi2,
                                limit, problems, cls.__name__)
        return model._with_calibration(cal)


DEFAULT_SALT = SaltModel()
"""The illustrative default :class:`SaltModel` (see its docstring for the values)."""
