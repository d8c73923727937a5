"""The single-point API: :func:`orbit` (one point's regime, frequency, kink) and
:func:`trajectory` (its kappa(s)), by any registered method."""

from __future__ import annotations

import html
import inspect
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .. import _codes, checks
from .._variable_table import COORDINATES, VARIABLES
from ..checks import KinkmapTypeError
from ..salt import SaltLaw
from .base import Method
from .registry import METHODS, get_method, reference_method

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["OrbitResult", "orbit", "trajectory", "check_keywords", "PhaseLossWarning",
           "MAX_TRAJECTORY_POINTS", "PHASE_DIGITS"]


MAX_TRAJECTORY_POINTS = 10_000_000
"""The most points :func:`trajectory` samples on its own (``num``; 240 MB of output)."""

PHASE_DIGITS = 6
""":func:`trajectory` warns (:class:`PhaseLossWarning`) where the spacing of floats in s
exceeds 10^-PHASE_DIGITS of the period."""


class PhaseLossWarning(UserWarning):
    """:func:`trajectory` sampled an oscillation at arclengths so large that the spacing of
    floats there is a sizeable part of the period: kappa(s) keeps few digits of its phase
    (none where the spacing exceeds the period)."""


def _warn_phase_loss(s, period) -> None:
    """Warn if the largest of the sorted arclengths `s` has lost digits of the phase s/T.

    Doubles in [2^e, 2^(e+1)) are 2^(e-52) apart, so the phase of s is resolved to
    2^(e-52)/T: below 10^-PHASE_DIGITS up to ``s_from``, not at all from ``s_none`` on.
    """
    if not (math.isfinite(period) and period > 0.0) or s.size == 0:
        return
    tol = 10.0 ** -PHASE_DIGITS * period
    if np.spacing(float(s[-1])) <= tol:
        return
    s_from = 2.0 ** (math.floor(math.log2(tol)) + 53)
    s_none = 2.0 ** (math.ceil(math.log2(period)) + 52)
    lost = int(np.count_nonzero(s >= s_from))
    warnings.warn(
        f"trajectory: the phase of kappa(s) is lost to rounding at large s: from s = "
        f"{s_from:.6g} on the spacing of floats exceeds 1e-{PHASE_DIGITS} of the period "
        f"{period:.6g}, so fewer than {PHASE_DIGITS} digits of the phase s/period are left "
        f"(none from s = {s_none:.6g} on, where the spacing exceeds the period); {lost} of "
        f"the {s.size} samples lie there, up to s = {float(s[-1]):.6g}. Sample a shorter "
        "arclength (kappa(s) repeats with the period)", PhaseLossWarning, stacklevel=4)


def _one_method(func: str, method) -> Method:
    """The method of :func:`orbit` or :func:`trajectory` (`func`), which take one name:
    a list (``["rk4", "rk4"]``) is refused with what to do instead."""
    if isinstance(method, (list, tuple, set, frozenset, np.ndarray)):
        raise KinkmapTypeError(
            f"{func}() solves with one method: method must be one of {', '.join(METHODS)} "
            f"(a str); {checks.got('method', method)}. Call {func}() once per method, or "
            "kinkmap.sweep(method=[...]) for several")
    return get_method(method)


def check_keywords(func, options: Mapping, methods) -> None:
    """Refuse a keyword in `options` that is closer to one of `func`'s named parameters
    than to an option of `methods` ("sigma" for "sigma1": KinkmapTypeError naming it).

    Keywords that are options of a method, or closest to one, are left to
    :meth:`Method.check_options` (and its "unknown option ... for method" message).
    """
    names = [p for p in inspect.signature(func).parameters
             if p not in ("options", "salt_parameters")]
    listed = ", ".join(f"{m.name}: {', '.join(m.options) or 'none'}" for m in methods)
    checks.keywords(func.__name__, options, names, [k for m in methods for k in m.options],
                    options_text=f"and the method options ({listed})")


@dataclass(frozen=True)
class OrbitResult:
    """The orbit kappa(s) of Eq. 9 from rest at D, as one method sees it.

    Attributes
    ----------
    regime : str
        "oscillation", "kink", "equilibrium", "separatrix" or "unresolved".
    omega : float
        2 pi / period (1/l); NaN unless oscillation (0 for a separatrix).
    period : float
        Period of kappa(s) (l); inf for a separatrix, NaN where undefined.
    s_kink : float
        Arclength at which r|kappa| reaches 1 (l); NaN unless kink.
    kappa_max, kappa_min : float
        Largest and smallest signed curvature on the orbit (up to the kink).
    method : str
    options : dict
        The options used (defaults filled in).
    rel_error : float
        exact: estimated relative error of its quadrature; NaN for other methods.
    ebm_valid : bool or None
        ebm: whether Eq. 11's trial function describes this orbit.
    ebm_status : str or None
        ebm: why it does or does not (see ``kinkmap._codes.EBM_STATUS``).
    rk4_status : str or None
        rk4: "clear", or "near_separatrix" / "near_kink_limit" where the regime lies within
        RK4's tolerance of that degeneracy and may be wrong (``kinkmap._codes.RK4_*``,
        docs/rk4.md).
    """

    regime: str
    omega: float
    period: float
    s_kink: float
    kappa_max: float
    kappa_min: float
    method: str
    options: dict = field(default_factory=dict)
    rel_error: float = math.nan
    ebm_valid: bool | None = None
    ebm_status: str | None = None
    rk4_status: str | None = None

    @property
    def kink(self) -> bool:
        return self.regime == "kink"

    def _repr_html_(self) -> str:
        """A small HTML table for Jupyter (the text repr stays the dataclass's): the
        method and its options, regime, omega, period, s_kink and the method's
        :attr:`~kinkmap.solvers.Method.summary_fields`, with their units."""
        method = METHODS.get(self.method)
        options = ", ".join(f"{k}={v!r}" for k, v in self.options.items())
        rows = [("method", f"{self.method} ({options})" if options else self.method, "")]
        for name in ("regime", "omega", "period", "s_kink",
                     *(method.summary_fields if method is not None else ())):
            value = getattr(self, name)
            if isinstance(value, (float, int)) and not isinstance(value, bool):
                record = VARIABLES.get(name)
                units = record.units if record is not None and record.units != "1" else ""
                rows.append((name, f"{value:.10g}", units))
            else:
                rows.append((name, str(value), ""))
        cells = "".join(
            f'<tr><th style="text-align:left">{html.escape(name)}</th>'
            f'<td style="text-align:left">{html.escape(text)}</td>'
            f'<td style="text-align:left">{html.escape(units)}</td></tr>'
            for name, text, units in rows)
        return (f'<table class="kinkmap-orbit"><caption>OrbitResult</caption>'
                f"<tr><th>field</th><th>value</th><th>units</th></tr>{cells}</table>")


def _point_sigma1(sigma1, eta, salt):
    """sigma1 of one point: given, or from a concentration by a salt law (Eq. 12)."""
    if (sigma1 is None) == (eta is None):
        raise ValueError("give sigma1 (the interfacial factor) or eta (a concentration, "
                         "mol/L, with salt=...), exactly one of them")
    if eta is None:
        if salt is not None:
            raise ValueError("salt is used only with eta; with sigma1 given, drop salt")
        return sigma1
    if not isinstance(salt, SaltLaw):
        error = ValueError if salt is None else KinkmapTypeError
        raise error("eta needs a salt model: pass salt=kinkmap.SaltModel(...) (or another "
                    f"SaltLaw: LinearSalt, TableSalt, SeawaterSalt); {checks.got('salt', salt)}")
    if not checks.is_real(eta):
        raise KinkmapTypeError("eta must be one number (mol/L) here: an int, a float or a "
                               f"numpy scalar; {checks.got('eta', eta)}")
    eta = checks.real("eta", eta, unit="mol/L")
    sigma1 = float(salt.sigma1(eta))
    if not math.isfinite(sigma1):
        raise ValueError(f"eta = {eta!r} mol/L gives sigma1 = {sigma1!r} by the {salt.law} "
                         "salt model (a tension beyond the range of a float); give a smaller "
                         "concentration or other salt parameters")
    return sigma1


@checks.checked
def orbit(D, sigma1=None, *, eta=None, salt=None, c=0.0, J=0.0, r=1.0, method="exact",
          **options) -> OrbitResult:
    """Solve Eq. 9 at one parameter point.

    Parameters
    ----------
    D : float
        Initial curvature kappa(0), 0 < |D| < 1/r (1/l).
    sigma1 : float, optional
        Interfacial factor sigma/A (Eq. 8-9), 1/l^3.
    eta : float, optional
        Instead of sigma1: a salt concentration (mol/L), mapped to sigma1 by ``salt``
        (any salt law: ``SaltModel`` for Eq. 12, ``LinearSalt``, ``TableSalt``,
        ``SeawaterSalt``). Exactly one of sigma1 and eta is given.
    salt : SaltLaw, optional
        The salt model for ``eta``.
    c, J, r : float
        Integration constants (J = 0 or J r^3 >= 1e-50, :data:`kinkmap.model.J_MIN`) and
        cross-section radius (r > 0).
    method : {"exact", "rk4", "ebm"}
    **options
        Options of the method, declared in ``METHODS[method].options`` (exact ``rtol``;
        rk4 ``h`` (fixed step) or ``rtol`` (controlled, the default), ``s_max``; ebm ``variant``); defaults fill the others.

    Returns
    -------
    OrbitResult
        rk4 also says whether its regime lies within its tolerance of a degeneracy
        (``rk4_status``).

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        For a parameter of the wrong type (every number must be an int, a float or a numpy
        scalar: ``orbit("0.5", ...)`` is refused, as by :func:`kinkmap.sweep`), a salt that
        is not a SaltLaw, a `method` that is not one name (a list: call orbit once per
        method), or an unknown keyword (naming the closest parameter or option).
    ValueError
        For a value outside the model's domain or an option's bounds (naming the
        parameter, its value and the valid range).

    Examples
    --------
    >>> res = orbit(0.8, 1e-5, c=0.01)          # the seed's Figure 1 point
    >>> res.regime, round(res.omega, 6)
    ('oscillation', 0.468139)
    """
    m = _one_method("orbit", method)
    check_keywords(orbit, options, [m])
    from ..model import validate_params  # with the Numba kernels: at the first point

    p = validate_params(D, _point_sigma1(sigma1, eta, salt), c, J, r)
    opts = m.check_options(options)
    res = m.compute_point(p, opts)
    code = int(res["regime"][0])
    return OrbitResult(
        regime=_codes.REGIME.names[code], omega=float(res["omega"][0]),
        period=float(res["period"][0]), s_kink=float(res["s_kink"][0]),
        kappa_max=float(res["kappa_max"][0]), kappa_min=float(res["kappa_min"][0]),
        method=m.name, options=opts, **m.orbit_extras(res))


@checks.checked
def trajectory(D, sigma1=None, *, eta=None, salt=None, c=0.0, J=0.0, r=1.0, method="exact",
               s=None, s_max=None, num=1001, **options) -> xr.Dataset:
    """kappa(s) and kappa'(s) of Eq. 9 sampled on a grid of arclength.

    Parameters
    ----------
    D, sigma1, eta, salt, c, J, r : float
        As for :func:`orbit`.
    method : {"exact", "rk4", "ebm"}
        exact: inversion of the energy quadrature s(kappa) (spectral accuracy);
        rk4: RK4 with cubic Hermite output between steps (in tau for the controlled mode); ebm: D cos(omega s), Eq. 11.
    s : array_like, optional
        Sorted arclengths >= 0. Default: ``num`` points on [0, s_max].
    s_max : float, optional
        Default: two periods (exact), or up to the kink, or 50 if neither is known.
    num : int, default 1001
        Points on [0, s_max] when `s` is not given: an integer in [1, 10,000,000].
    **options
        Method options as in :func:`orbit`.

    Returns
    -------
    xarray.Dataset
        ``kappa`` and ``dkappa`` over dimension ``s``; NaN past a kink; attrs carry the
        regime, the kink arclength, the method and the parameters.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        As for :func:`orbit`; also for an `s` that is not an array of real numbers or a
        `num` that is not an integer.
    ValueError
        As for :func:`orbit`; also for an `s` that is empty, unsorted, negative or not
        finite, an `s_max` that is not a finite number > 0, a `num` out of range, or (rk4
        with a fixed step h) an arclength beyond 1e9 steps.

    Warns
    -----
    PhaseLossWarning
        For an oscillation sampled where the spacing of floats in s exceeds 1e-6 of its
        period (from about 5e9 periods on): kappa(s) there keeps fewer than 6 digits of its
        phase, none where the spacing exceeds the period (about 1e17 periods). The message
        says from which s on.
    """
    m = _one_method("trajectory", method)
    check_keywords(trajectory, options, [m])
    import xarray as xr  # at the first trajectory, so that `kinkmap --help` is fast

    from ..model import validate_params

    p = validate_params(D, _point_sigma1(sigma1, eta, salt), c, J, r)
    opts = m.check_options(options)
    if s is None:
        num = checks.count("num", num, minimum=1, maximum=MAX_TRAJECTORY_POINTS)
        if s_max is not None:
            s_max = checks.real("s_max", s_max, finite=False)
    else:
        s = checks.real_array("s", s)
    ref = orbit(p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method=reference_method().name)
    if s is None:
        if s_max is None:
            if ref.regime == "oscillation":
                s_max = 2.0 * ref.period
            elif ref.regime == "kink":
                s_max = ref.s_kink
            else:
                s_max = 50.0
        s_max = float(s_max)
        if not (math.isfinite(s_max) and s_max > 0):
            raise ValueError(f"s_max must be a finite number > 0, got s_max={s_max!r}")
        s_arr = np.linspace(0.0, s_max, num)
    else:
        s_arr = s.ravel()
        if s_arr.size == 0 or not np.all(np.isfinite(s_arr)) or np.any(s_arr < 0) \
                or np.any(np.diff(s_arr) < 0):
            raise ValueError("s must be a non-empty, sorted array of finite arclengths >= 0")
    m.check_trajectory(opts, float(s_arr[-1]))
    if ref.regime == "oscillation":
        _warn_phase_loss(s_arr, ref.period)
    kappa, dkappa, s_kink, regime = m.trajectory(p, opts, s_arr, ref)
    ds = xr.Dataset(
        {"kappa": ("s", kappa, VARIABLES["kappa"].cf_attrs()),
         "dkappa": ("s", dkappa, VARIABLES["dkappa"].cf_attrs())},
        coords={"s": ("s", s_arr, COORDINATES["s"].cf_attrs())},
        attrs={"method": m.name, "regime": regime, "s_kink": s_kink, "D": p.D,
               "sigma1": p.sigma1, "c": p.c, "J": p.J, "r": p.r,
               **m.option_attrs(opts, single=True)})
    return ds
