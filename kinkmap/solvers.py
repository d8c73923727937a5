"""The solver registry and the single-point API: ``orbit`` and ``trajectory``.

Every method takes flat float64 parameter arrays and returns the same schema
(``regime`` codes plus float outputs), so sweeps, plots and benchmarks treat them
alike. Methods are looked up by name in :data:`METHODS`.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from . import _codes
from . import _trajectory
from ._kernels import _ebm, _exact, _rk4
from .model import validate_params

__all__ = ["METHODS", "OrbitResult", "orbit", "trajectory", "get_method", "COMMON_OUTPUTS"]

COMMON_OUTPUTS = ("regime", "kink", "omega", "period", "s_kink", "kappa_max", "kappa_min")


def _suggest(name, valid):
    close = difflib.get_close_matches(str(name), list(valid), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _positive_float(method, key, value, lo, hi):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{method} option {key} must be a number, got {value!r}") from None
    if not (math.isfinite(x) and lo <= x <= hi):
        raise ValueError(f"{method} option {key} must lie in [{lo:g}, {hi:g}], got {key}={value!r}")
    return x


class Method:
    """A solver: its name, option defaults and checks, and its kernel call."""

    name = ""
    defaults: dict = {}
    extra_outputs: tuple = ()

    @property
    def outputs(self):
        return COMMON_OUTPUTS + self.extra_outputs

    def check_options(self, options: dict) -> dict:
        """Merge ``options`` into the defaults; unknown names raise ValueError."""
        merged = dict(self.defaults)
        for key, value in options.items():
            if key not in self.defaults:
                valid = ", ".join(sorted(self.defaults)) or "none"
                raise ValueError(f"unknown option {key!r} for method {self.name!r}"
                                 f"{_suggest(key, self.defaults)}; valid options: {valid}")
            merged[key] = self._check(key, value)
        return merged

    def _check(self, key, value):
        raise NotImplementedError

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        """Run the kernel on flat float64 arrays; returns a dict of output arrays.

        ``parallel=False`` runs on the calling thread (dask workers own the cores).
        """
        raise NotImplementedError

    @staticmethod
    def _finish(regime, omega, s_kink, kmin, kmax, outputs, extra=None):
        res = {"regime": regime, "omega": omega, "s_kink": s_kink,
               "kappa_min": kmin, "kappa_max": kmax, **(extra or {})}
        out = {k: res[k] for k in outputs if k in res}
        if "kink" in outputs:
            out["kink"] = regime == _codes.KINK
        if "period" in outputs:
            with np.errstate(divide="ignore"):
                out["period"] = np.where(regime == _codes.SEPARATRIX, np.inf, 2.0 * np.pi / omega)
        return out


PARALLEL_MIN_POINTS = 512   # below this, starting the thread pool costs more than it saves


def _threads(parallel, n):
    """Whether a batch of n points runs on the parallel kernel."""
    return parallel and n >= PARALLEL_MIN_POINTS


def _size(*arrays):
    """Points in a batch: parameters constant over it may be passed as length-1 arrays."""
    return max(a.size for a in arrays)


class Exact(Method):
    """Energy quadrature (reference). Options: ``rtol`` target relative error."""

    name = "exact"
    defaults = {"rtol": 1e-12}
    extra_outputs = ("rel_error",)

    def _check(self, key, value):
        return _positive_float(self.name, key, value, 1e-15, 1e-2)

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax, err = (np.empty(n) for _ in range(5))
        want_period = bool({"omega", "period"} & set(outputs))
        want_skink = "s_kink" in outputs
        kernel = _exact.exact_batch if _threads(parallel, n) else _exact.exact_batch_serial
        kernel(D, sigma1, c, J, r, options["rtol"], want_period, want_skink,
                           regime, omega, s_kink, kmin, kmax, err)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs, {"rel_error": err})


class RK4(Method):
    """Fixed-step classical Runge-Kutta. Options: step ``h`` and arclength budget ``s_max``."""

    name = "rk4"
    defaults = {"h": 0.05, "s_max": 2000.0}

    def _check(self, key, value):
        if key == "h":
            return _positive_float(self.name, key, value, 1e-6, 10.0)
        return _positive_float(self.name, key, value, 1e-6, 1e8)

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax = (np.empty(n) for _ in range(4))
        if options["s_max"] / options["h"] > 1e9:
            raise ValueError(f"rk4: s_max/h = {options['s_max'] / options['h']:.3g} steps per point "
                             "exceeds the bound 1e9; raise h or lower s_max")
        kernel = _rk4.rk4_batch if _threads(parallel, n) else _rk4.rk4_batch_serial
        kernel(D, sigma1, c, J, r, options["h"], options["s_max"],
                       regime, omega, s_kink, kmin, kmax)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs)


class EBM(Method):
    """Energy balance method, Eq. 11. Option ``variant``: "consistent" (default, with
    the 1/r of Eq. 9's potential) or "published" (as printed in the seed)."""

    name = "ebm"
    defaults = {"variant": "consistent"}
    extra_outputs = ("ebm_status",)
    VARIANTS = {"consistent": _ebm.VARIANT_CONSISTENT, "published": _ebm.VARIANT_PUBLISHED}

    def _check(self, key, value):
        if value not in self.VARIANTS:
            raise ValueError(f"ebm option variant must be one of {sorted(self.VARIANTS)}, "
                             f"got variant={value!r}{_suggest(value, self.VARIANTS)}")
        return value

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega = np.empty(n)
        status = np.empty(n, np.int8)
        kernel = _ebm.ebm_batch if _threads(parallel, n) else _ebm.ebm_batch_serial
        kernel(D, sigma1, c, J, r, self.VARIANTS[options["variant"]],
                       "ebm_status" in outputs, regime, omega, status)
        nan = np.full(n, np.nan) if {"s_kink", "kappa_max", "kappa_min"} & set(outputs) else None
        kmax = kmin = None
        if {"kappa_max", "kappa_min"} & set(outputs):
            kmax = np.where(regime == _codes.OSCILLATION, np.abs(np.broadcast_to(D, n)), nan)
            kmin = -kmax
        return self._finish(regime, omega, nan, kmin, kmax, outputs, {"ebm_status": status})


METHODS = {m.name: m for m in (Exact(), RK4(), EBM())}


def get_method(name) -> Method:
    """The registered method called ``name``; ValueError listing the valid names otherwise."""
    try:
        return METHODS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown method {name!r}{_suggest(name, METHODS)}; "
                         f"valid methods: {', '.join(METHODS)}") from None


@dataclass(frozen=True)
class OrbitResult:
    """The orbit kappa(s) of Eq. 9 from rest at D, as one method sees it.

    Attributes
    ----------
    regime : str
        "oscillation", "kink", "equilibrium", "separatrix" or "unresolved".
    omega : float
        2 pi / period (1/length); NaN unless oscillation (0 for a separatrix).
    period : float
        Period of kappa(s) (length); inf for a separatrix, NaN where undefined.
    s_kink : float
        Arclength at which r|kappa| reaches 1 (length); NaN unless kink.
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
        ebm: why it does or does not (see ``kinkmap._codes.EBM_STATUS_NAMES``).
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

    @property
    def kink(self) -> bool:
        return self.regime == "kink"


def orbit(D, sigma1, *, c=0.0, J=0.0, r=1.0, method="exact", **options) -> OrbitResult:
    """Solve Eq. 9 at one parameter point.

    Parameters
    ----------
    D : float
        Initial curvature kappa(0), 0 < |D| < 1/r (1/length).
    sigma1 : float
        Interfacial factor sigma/A (Eq. 8-9).
    c, J, r : float
        Integration constants (J >= 0) and cross-section radius (r > 0).
    method : {"exact", "rk4", "ebm"}
    **options
        Method options: exact ``rtol``; rk4 ``h``, ``s_max``; ebm ``variant``.

    Returns
    -------
    OrbitResult

    Examples
    --------
    >>> res = orbit(0.8, 1e-5, c=0.01)          # the seed's Figure 1 point
    >>> res.regime, round(res.omega, 6)
    ('oscillation', 0.468139)
    """
    p = validate_params(D, sigma1, c, J, r)
    m = get_method(method)
    opts = m.check_options(options)
    arr = [np.array([v], dtype=float) for v in (p.D, p.sigma1, p.c, p.J, p.r)]
    res = m.compute(*arr, outputs=m.outputs, options=opts)
    code = int(res["regime"][0])
    extra = {}
    if m.name == "exact":
        extra["rel_error"] = float(res["rel_error"][0])
    if m.name == "ebm":
        status = int(res["ebm_status"][0])
        extra["ebm_status"] = _codes.EBM_STATUS_NAMES[status]
        extra["ebm_valid"] = status == _codes.EBM_VALID
    return OrbitResult(
        regime=_codes.REGIME_NAMES[code], omega=float(res["omega"][0]),
        period=float(res["period"][0]), s_kink=float(res["s_kink"][0]),
        kappa_max=float(res["kappa_max"][0]), kappa_min=float(res["kappa_min"][0]),
        method=m.name, options=opts, **extra)


def trajectory(D, sigma1, *, c=0.0, J=0.0, r=1.0, method="exact", s=None, s_max=None,
               num=1001, **options) -> xr.Dataset:
    """kappa(s) and kappa'(s) of Eq. 9 sampled on a grid of arclength.

    Parameters
    ----------
    D, sigma1, c, J, r : float
        As for :func:`orbit`.
    method : {"exact", "rk4", "ebm"}
        exact: inversion of the energy quadrature s(kappa) (spectral accuracy);
        rk4: RK4 with cubic Hermite output between steps; ebm: D cos(omega s), Eq. 11.
    s : array_like, optional
        Sorted arclengths >= 0. Default: ``num`` points on [0, s_max].
    s_max : float, optional
        Default: two periods (exact), or up to the kink, or 50 if neither is known.
    **options
        Method options as in :func:`orbit`.

    Returns
    -------
    xarray.Dataset
        ``kappa`` and ``dkappa`` over dimension ``s``; NaN past a kink; attrs carry the
        regime, the kink arclength, the method and the parameters.
    """
    p = validate_params(D, sigma1, c, J, r)
    m = get_method(method)
    opts = m.check_options(options)
    ref = orbit(p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method="exact")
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
        s_arr = np.linspace(0.0, s_max, int(num))
    else:
        s_arr = np.asarray(s, dtype=float).ravel()
        if s_arr.size == 0 or not np.all(np.isfinite(s_arr)) or np.any(s_arr < 0) \
                or np.any(np.diff(s_arr) < 0):
            raise ValueError("s must be a non-empty, sorted array of finite arclengths >= 0")
    kappa = np.full(s_arr.size, np.nan)
    dkappa = np.full(s_arr.size, np.nan)
    s_kink = math.nan
    regime = ref.regime
    if m.name == "rk4":
        s_kink = _rk4.rk4_trajectory(p.D, p.sigma1, p.c, p.J, p.r, opts["h"], s_arr, kappa, dkappa)
        regime = "kink" if math.isfinite(s_kink) else orbit(
            p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method="rk4", **opts).regime
    elif m.name == "ebm":
        res = orbit(p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method="ebm", **opts)
        regime = res.regime
        if res.regime == "oscillation":
            kappa = p.D * np.cos(res.omega * s_arr)
            dkappa = -p.D * res.omega * np.sin(res.omega * s_arr)
    else:
        kappa, dkappa, s_kink = _trajectory.exact_trajectory(p, ref, s_arr)
    ds = xr.Dataset(
        {"kappa": ("s", kappa, {"long_name": "curvature", "units": "1/length"}),
         "dkappa": ("s", dkappa, {"long_name": "d kappa / d s", "units": "1/length^2"})},
        coords={"s": ("s", s_arr, {"long_name": "arclength", "units": "length"})},
        attrs={"method": m.name, "regime": regime, "s_kink": s_kink, "D": p.D,
               "sigma1": p.sigma1, "c": p.c, "J": p.J, "r": p.r,
               **{f"option_{k}": v for k, v in opts.items()}})
    return ds
