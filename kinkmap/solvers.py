"""The solver registry and the single-point API: ``orbit`` and ``trajectory``.

Every method takes flat float64 parameter arrays and returns the same schema
(``regime`` codes plus float outputs), so sweeps, plots and benchmarks treat them
alike. Methods are looked up by name in :data:`METHODS`. Each :class:`Method` carries
its own behaviour: its options as data (:class:`Option`: default, bounds or choices, help,
CLI flag), its outputs and default outputs, its one-point result and its trajectory, and a
cost hint for sizing checkpoint chunks; callers never branch on a method's name.
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import xarray as xr

from . import _codes, _trajectory, checks
from . import variables as _variables
from ._kernels import _ebm, _exact, _margin, _rk4
from .checks import KinkmapTypeError, suggest
from .model import J_MIN, validate_params

__all__ = ["METHODS", "Method", "Option", "OrbitResult", "orbit", "trajectory", "get_method",
           "COMMON_OUTPUTS", "DEFAULT_OUTPUTS", "PhaseLossWarning", "kernels_cached",
           "kernels_compiled"]

COMMON_OUTPUTS = ("regime", "kink", "omega", "period", "s_kink", "kappa_max", "kappa_min")
"""Outputs every method gives (names of :data:`kinkmap.variables.VARIABLES`)."""
DEFAULT_OUTPUTS = ("regime", "kink", "omega", "s_kink", "kappa_max", "kappa_min")
"""What a sweep computes when no outputs are named (plus each method's own defaults)."""


@dataclass(frozen=True)
class Option:
    """One option of a method, declared as data: its default, what is allowed, its help.

    Attributes
    ----------
    name : str
        Keyword name (``sweep(..., s_max=...)``, ``orbit(..., s_max=...)``, TOML key).
    default : float or str
    help : str
        One line for ``--help`` and the docs (without the method's name).
    type : type
        ``float`` (a finite number within `bounds`) or ``str`` (one of `choices`).
    bounds : (float, float) or None
        Closed interval of allowed values of a float option.
    choices : tuple of str or None
        Allowed values of a str option.
    flag : str
        Its CLI flag (``"--s-max"``).
    units : str
        Units of a float option ("l" for lengths, "1" if dimensionless).
    """

    name: str
    default: Any
    help: str
    type: type = float
    bounds: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    flag: str = ""
    units: str = "1"

    def check(self, value, method: str = ""):
        """`value` converted to the option's type.

        Raises
        ------
        kinkmap.checks.KinkmapTypeError
            For a value of the wrong type: a str option takes a str, a float option a
            real number (not a str such as "1e-9", not a bool; the rule of
            :mod:`kinkmap.checks`).
        ValueError
            For a value outside the choices or the bounds, naming what is allowed.
        """
        who = f"{method} option {self.name}" if method else self.name
        if self.choices is not None:
            if not isinstance(value, str):
                raise KinkmapTypeError(f"{who} must be one of {sorted(self.choices)} (a str); "
                                       f"{checks.got(self.name, value)}")
            if value not in self.choices:
                raise ValueError(f"{who} must be one of {sorted(self.choices)}, got "
                                 f"{self.name}={value!r}{suggest(value, self.choices)}")
            return value
        lo, hi = self.bounds if self.bounds is not None else (-math.inf, math.inf)
        if not checks.is_real(value):
            raise KinkmapTypeError(f"{who} must be a real number in [{lo:g}, {hi:g}]; "
                                   f"{checks.got(self.name, value)}")
        try:
            x = float(value)
        except OverflowError:
            x = math.inf
        if not (math.isfinite(x) and lo <= x <= hi):
            raise ValueError(f"{who} must lie in [{lo:g}, {hi:g}], got "
                             f"{self.name}={checks.shown(value, 40)}")
        return x


def _options(*options: Option) -> Mapping[str, Option]:
    return MappingProxyType({o.name: o for o in options})


class Method:
    """A solver: its name, options, outputs, kernel call and single-point results.

    Subclasses declare :attr:`options` (a mapping of :class:`Option`) and implement
    :meth:`compute` and :meth:`trajectory`; everything that differs between methods
    lives in them, so callers never branch on a method's name.
    """

    name = ""
    description = ""
    options: Mapping[str, Option] = MappingProxyType({})
    extra_outputs: tuple = ()
    default_outputs: tuple = DEFAULT_OUTPUTS
    is_reference = False
    """Whether other methods are compared with this one (``omega_rel_error_<m>``)."""
    summary_fields: tuple = ()
    """:class:`OrbitResult` fields worth showing next to its regime (e.g. ``rel_error``)."""

    @property
    def defaults(self) -> dict:
        """{option name: default value}."""
        return {k: o.default for k, o in self.options.items()}

    @property
    def outputs(self):
        """Every output the method can give."""
        return COMMON_OUTPUTS + self.extra_outputs

    def check_options(self, options: Mapping) -> dict:
        """Merge ``options`` into the defaults, checking each.

        Raises
        ------
        kinkmap.checks.KinkmapTypeError
            For an option the method does not have (with the closest one), or a value of
            the wrong type.
        ValueError
            For a value outside the option's bounds or choices.
        """
        if not isinstance(options, Mapping):
            raise KinkmapTypeError(f"the options of method {self.name!r} must be a mapping "
                                   f"of option names to values, got {checks.shown(options)}")
        merged = self.defaults
        for key, value in options.items():
            if key not in self.options:
                valid = ", ".join(sorted(self.options)) or "none"
                raise KinkmapTypeError(f"unknown option {checks.shown(key, 40)} for method "
                                       f"{self.name!r}{suggest(key, self.options)}; valid "
                                       f"options: {valid}")
            merged[key] = self.options[key].check(value, self.name)
        self._check_together(merged)
        return merged

    def _check_together(self, options: dict) -> None:
        """Checks that involve several options (ValueError); none by default."""

    def cost_per_point(self, options: Mapping) -> float:
        """Work per grid point relative to the exact method's (1.0), for chunk sizing."""
        return 1.0

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        """Run the kernel on flat float64 arrays; returns a dict of output arrays.

        Parameters constant over the batch may be length-1 arrays. ``parallel=False``
        runs on the calling thread (dask workers own the cores).
        """
        raise NotImplementedError

    def orbit_extras(self, res: Mapping) -> dict:
        """:class:`OrbitResult` fields beyond the common ones, from a one-point ``res``."""
        return {}

    def check_trajectory(self, options: Mapping, s_end: float) -> None:
        """Refuse (ValueError) a trajectory to arclength `s_end` beyond the method's work
        bound; none by default."""

    def trajectory(self, p, options: Mapping, s: np.ndarray, ref: "OrbitResult"):
        """kappa(s), kappa'(s), s_kink and the regime at validated parameters ``p``.

        ``ref`` is the exact method's orbit (its period and kink arclength). Returns
        ``(kappa, dkappa, s_kink, regime)``; NaN past a kink or where the method gives
        no curve.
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


PARALLEL_MIN_POINTS = 512   # below this, starting the thread pool costs more than it saves


def _threads(parallel, n):
    """Whether a batch of n points runs on the parallel kernel."""
    return parallel and n >= PARALLEL_MIN_POINTS


def _size(*arrays):
    """Points in a batch: parameters constant over it may be passed as length-1 arrays."""
    return max(a.size for a in arrays)


def _tiny_J_invalid(D, J, r):
    """`D` with NaN where 0 < J r^3 < :data:`kinkmap.model.J_MIN`: such points lie outside
    the domain (a scalar J there is refused), and a NaN D makes every kernel mark them
    ``invalid``, with NaN outputs."""
    with np.errstate(over="ignore", under="ignore"):
        tiny = (J > 0.0) & (J * r * r * r < J_MIN)
    return np.where(tiny, np.nan, D) if np.any(tiny) else D


class Exact(Method):
    """Energy quadrature (reference): the period and kink arclength as integrals of Eq. 9."""

    name = "exact"
    description = "energy quadrature (reference)"
    options = _options(
        Option("rtol", 1e-12, "target relative error of the quadratures",
               bounds=(1e-15, 1e-2), flag="--rtol"))
    extra_outputs = ("rel_error",)
    is_reference = True
    summary_fields = ("rel_error",)

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        D = _tiny_J_invalid(D, J, r)
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax, err = (np.empty(n) for _ in range(5))
        want_period = bool({"omega", "period"} & set(outputs))
        want_skink = "s_kink" in outputs
        kernel = _exact.exact_batch if _threads(parallel, n) else _exact.exact_batch_serial
        kernel(D, sigma1, c, J, r, options["rtol"], want_period, want_skink,
                           regime, omega, s_kink, kmin, kmax, err)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs, {"rel_error": err})

    def orbit_extras(self, res):
        return {"rel_error": float(res["rel_error"][0])}

    def trajectory(self, p, options, s, ref):
        kappa, dkappa, s_kink = _trajectory.exact_trajectory(p, ref, s)
        return kappa, dkappa, s_kink, ref.regime


_RK4_MAX_STEPS = 1e9        # s_max / h per point at most (a bound on the work)
# 2**20 exact points take about as long as 2**18 fixed-step rk4 points at h = 0.05 (s_max/h =
# 40 000); the fixed mode's work grows in proportion to its steps.
_RK4_COST_AT_H = 4.0
_RK4_H_REF = 0.05
# The controlled mode at rtol 1e-9 takes about 5x exact's time per point on the benchmark
# grid (benchmarks/rk4_study.py); its steps grow as rtol^(-1/5).
_RK4_COST_AT_RTOL = 5.0
_RK4_RTOL_REF = 1e-9
_RK4_H_MIN = 1e-6
# rk4_status: a regime is near a degeneracy where the classifier's relative energy gap to it
# (kinkmap._kernels._margin) is below RK4's tolerance, rtol (h = 0) or 10 (h/r)^4 (fixed
# step: RK4's energy error per unit time ~ h^4 in the scale-free step h/r), never below
# 1e-12 (rounding accumulated over the steps). On points 1e-2 .. 1e-12 from kink
# boundaries and separatrices every wrong regime had a gap below rtol/100 (h = 0) or
# (h/r)^4/5 (h = 0.2 .. 0.002); docs/rk4.md.
_RK4_TOL_FIXED = 10.0
_RK4_TOL_FLOOR = 1e-12


class RK4(Method):
    """Classical Runge-Kutta on Eq. 9, followed until it kinks or closes.

    Two modes. ``h > 0``: the seed's fixed step h in arclength on (kappa, kappa'). ``h = 0``
    (default): steps controlled by step doubling to the relative tolerance ``rtol``, in the
    variables r kappa = sin(theta), sqrt(1 - r^2 kappa^2) = cos(theta) and the Sundman time
    ds = cos(theta) dtau, in which the traction's square-root cusp at the kink limit is
    smooth (see ``kinkmap._kernels._rk4``).

    Output ``rk4_status`` (default) flags the points whose regime lies within RK4's
    tolerance of a degeneracy, where it may be wrong (:meth:`status`, docs/rk4.md).
    """

    name = "rk4"
    description = "Runge-Kutta: error-controlled (rtol), or fixed step h"
    options = _options(
        Option("h", 0.0, "fixed step in arclength (the seed's method); 0: steps "
               "controlled to rtol", bounds=(0.0, 10.0), flag="--h", units="l"),
        Option("rtol", 1e-9, "relative tolerance per step of the controlled mode (h = 0); "
               "ignored with a fixed step", bounds=(1e-14, 1e-2), flag="--rtol"),
        # the orbit is followed until it kinks, closes or has run this far
        Option("s_max", 2000.0, "arclength budget per point", bounds=(1e-6, 1e8),
               flag="--s-max", units="l"))
    extra_outputs = ("rk4_status",)
    default_outputs = DEFAULT_OUTPUTS + ("rk4_status",)
    summary_fields = ("rk4_status",)

    @staticmethod
    def fixed_step(options) -> bool:
        """Whether (checked) ``options`` select the fixed-step mode (h > 0)."""
        return options["h"] > 0.0

    def check_options(self, options):
        """As :meth:`Method.check_options`; with a fixed step (h > 0) ``rtol`` is dropped
        from the result (it does not apply), so the options are the seed mode's own."""
        merged = super().check_options(options)
        if self.fixed_step(merged):
            del merged["rtol"]
        return merged

    def _check_together(self, options):
        h = options["h"]
        if 0.0 < h < _RK4_H_MIN:
            raise ValueError(f"rk4 option h must be 0 (controlled steps) or lie in "
                             f"[{_RK4_H_MIN:g}, 10], got h={h!r}")
        if self.fixed_step(options):
            steps = options["s_max"] / h
            if steps > _RK4_MAX_STEPS:
                raise ValueError(f"rk4: s_max/h = {steps:.3g} steps per point exceeds the "
                                 "bound 1e9; raise h or lower s_max")

    def check_trajectory(self, options, s_end):
        if self.fixed_step(options) and s_end / options["h"] > _RK4_MAX_STEPS:
            raise ValueError(f"rk4: a trajectory to s = {s_end:.6g} with the fixed step "
                             f"h = {options['h']:g} takes {s_end / options['h']:.3g} steps, "
                             "beyond the bound 1e9; sample a shorter arclength, raise h, or "
                             "use the controlled mode (h = 0)")

    def cost_per_point(self, options):
        if self.fixed_step(options):
            steps = max(options["s_max"] / options["h"], 1.0)
            return _RK4_COST_AT_H * steps / (self.options["s_max"].default / _RK4_H_REF)
        return _RK4_COST_AT_RTOL * (options["rtol"] / _RK4_RTOL_REF) ** -0.2

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        D = _tiny_J_invalid(D, J, r)
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax = (np.empty(n) for _ in range(4))
        threads = _threads(parallel, n)
        if self.fixed_step(options):
            kernel = _rk4.rk4_batch if threads else _rk4.rk4_batch_serial
            kernel(D, sigma1, c, J, r, options["h"], options["s_max"],
                   regime, omega, s_kink, kmin, kmax)
        else:
            kernel = _rk4.rk4c_batch if threads else _rk4.rk4c_batch_serial
            kernel(D, sigma1, c, J, r, options["rtol"], options["s_max"],
                   regime, omega, s_kink, kmin, kmax, np.empty(n))
        extra = {}
        if "rk4_status" in outputs:
            extra["rk4_status"] = self.status(D, sigma1, c, J, r, options, threads)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs, extra)

    def tolerance(self, r, options):
        """RK4's relative energy tolerance at cross-section radius(es) `r` (see
        :meth:`status`): max(rtol, 1e-12) for h = 0, max(10 (h/r)^4, 1e-12) for a fixed h."""
        if self.fixed_step(options):
            return np.maximum(_RK4_TOL_FIXED * (options["h"] / r) ** 4, _RK4_TOL_FLOOR)
        return np.full(np.shape(r), max(options["rtol"], _RK4_TOL_FLOOR))

    def status(self, D, sigma1, c, J, r, options, threads=True):
        """``rk4_status`` codes (``kinkmap._codes.RK4_*``) of flat parameter arrays.

        A point is ``near_separatrix`` or ``near_kink_limit`` where the exact classifier's
        relative energy gap to that degeneracy (``kinkmap._kernels._margin``: F only, no
        integration) is below :meth:`tolerance`: RK4's energy error may carry the orbit
        across it, and its regime may be wrong. Otherwise ``clear`` (``invalid`` outside
        the domain).
        """
        n = _size(D, sigma1, c, J, r)
        margin = np.empty(n)
        kind = np.empty(n, np.int8)
        kernel = _margin.margin_batch if threads else _margin.margin_batch_serial
        # the fixed step follows a crossing orbit to -|D|, the controlled mode to kappa = 0
        kernel(D, sigma1, c, J, r, self.fixed_step(options), margin, kind)
        near = margin < self.tolerance(np.broadcast_to(r, n), options)
        status = np.full(n, _codes.RK4_CLEAR, np.int8)
        status[near & (kind == _margin.MAXIMUM)] = _codes.RK4_NEAR_SEPARATRIX
        status[near & (kind == _margin.KINK_LIMIT)] = _codes.RK4_NEAR_KINK_LIMIT
        status[kind == _margin.NOT_IN_DOMAIN] = _codes.RK4_INVALID
        return status

    def orbit_extras(self, res):
        return {"rk4_status": _codes.RK4_STATUS_NAMES[int(res["rk4_status"][0])]}

    def trajectory(self, p, options, s, ref):
        kappa = np.full(s.size, np.nan)
        dkappa = np.full(s.size, np.nan)
        if self.fixed_step(options):
            s_kink = _rk4.rk4_trajectory(p.D, p.sigma1, p.c, p.J, p.r, options["h"], s, kappa,
                                         dkappa)
        else:
            s_kink = _rk4.rk4c_trajectory(p.D, p.sigma1, p.c, p.J, p.r, options["rtol"], s,
                                          kappa, dkappa)
        if math.isfinite(s_kink):
            regime = "kink"
        else:
            regime = orbit(p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method=self.name,
                           **options).regime
        return kappa, dkappa, s_kink, regime


_EBM_VARIANTS = {"consistent": _ebm.VARIANT_CONSISTENT, "published": _ebm.VARIANT_PUBLISHED}


class EBM(Method):
    """Energy balance method, Eq. 11: the trial orbit D cos(omega s) and its omega."""

    name = "ebm"
    description = "energy balance method (Eq. 11)"
    options = _options(
        Option("variant", "consistent", "Eq. 11 with the 1/r of Eq. 9's potential "
               "(consistent) or as printed in the seed (published)", type=str,
               choices=tuple(_EBM_VARIANTS), flag="--variant"))
    extra_outputs = ("ebm_status",)
    default_outputs = DEFAULT_OUTPUTS + ("ebm_status",)
    summary_fields = ("ebm_status",)

    @staticmethod
    def variant_code(variant: str) -> int:
        """The kernels' code of an (already checked) ``variant`` name."""
        return _EBM_VARIANTS[variant]

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        D = _tiny_J_invalid(D, J, r)
        n = _size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega = np.empty(n)
        status = np.empty(n, np.int8)
        kernel = _ebm.ebm_batch if _threads(parallel, n) else _ebm.ebm_batch_serial
        kernel(D, sigma1, c, J, r, self.variant_code(options["variant"]),
                       "ebm_status" in outputs, regime, omega, status)
        nan = np.full(n, np.nan) if {"s_kink", "kappa_max", "kappa_min"} & set(outputs) else None
        kmax = kmin = None
        if {"kappa_max", "kappa_min"} & set(outputs):
            kmax = np.where(regime == _codes.OSCILLATION, np.abs(np.broadcast_to(D, n)), nan)
            kmin = -kmax
        return self._finish(regime, omega, nan, kmin, kmax, outputs, {"ebm_status": status})

    def orbit_extras(self, res):
        status = int(res["ebm_status"][0])
        return {"ebm_status": _codes.EBM_STATUS_NAMES[status],
                "ebm_valid": status == _codes.EBM_VALID}

    def trajectory(self, p, options, s, ref):
        res = orbit(p.D, p.sigma1, c=p.c, J=p.J, r=p.r, method=self.name, **options)
        kappa = np.full(s.size, np.nan)
        dkappa = np.full(s.size, np.nan)
        if res.regime == "oscillation":
            kappa = p.D * np.cos(res.omega * s)
            dkappa = -p.D * res.omega * np.sin(res.omega * s)
        return kappa, dkappa, math.nan, res.regime


METHODS = {m.name: m for m in (Exact(), RK4(), EBM())}


def reference_method() -> Method:
    """The method the others are compared with (the exact quadrature)."""
    return next(m for m in METHODS.values() if m.is_reference)


def get_method(name) -> Method:
    """The registered method called ``name``.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If `name` is not a str.
    ValueError
        If no method has that name (listing the valid names, with a suggestion).
    """
    if not isinstance(name, str):
        raise KinkmapTypeError(f"method must be one of {', '.join(METHODS)} (a str); "
                               f"{checks.got('method', name)}")
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}{suggest(name, METHODS)}; "
                         f"valid methods: {', '.join(METHODS)}") from None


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
    known = sorted({k for m in methods for k in m.options})
    for key in options:
        if not isinstance(key, str):
            raise KinkmapTypeError(f"{func.__name__}() keywords must be str, got "
                                   f"{checks.shown(key)}")
        if key in known:
            continue
        _, by_name = checks.closest(key, names)
        _, by_option = checks.closest(key, known)
        if by_name > 0 and by_name >= by_option:
            listed = ", ".join(f"{m.name}: {', '.join(m.options) or 'none'}" for m in methods)
            raise checks.unknown_parameter(func.__name__, key, names,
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
        ebm: why it does or does not (see ``kinkmap._codes.EBM_STATUS_NAMES``).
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


def _point_sigma1(sigma1, eta, salt):
    """sigma1 of one point: given, or from a concentration by a salt law (Eq. 12)."""
    if (sigma1 is None) == (eta is None):
        raise ValueError("give sigma1 (the interfacial factor) or eta (a concentration, "
                         "mol/L, with salt=...), exactly one of them")
    if eta is None:
        if salt is not None:
            raise ValueError("salt is used only with eta; with sigma1 given, drop salt")
        return sigma1
    from .salt import SaltLaw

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
    p = validate_params(D, _point_sigma1(sigma1, eta, salt), c, J, r)
    opts = m.check_options(options)
    arr = [np.array([v], dtype=float) for v in (p.D, p.sigma1, p.c, p.J, p.r)]
    res = m.compute(*arr, outputs=m.outputs, options=opts)
    code = int(res["regime"][0])
    return OrbitResult(
        regime=_codes.REGIME_NAMES[code], omega=float(res["omega"][0]),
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
        {"kappa": ("s", kappa, _variables.attrs_for("kappa")),
         "dkappa": ("s", dkappa, _variables.attrs_for("dkappa"))},
        coords={"s": ("s", s_arr, _variables.attrs_for("s"))},
        attrs={"method": m.name, "regime": regime, "s_kink": s_kink, "D": p.D,
               "sigma1": p.sigma1, "c": p.c, "J": p.J, "r": p.r,
               **{f"option_{k}": v for k, v in opts.items()}})
    return ds


def kernels_cached() -> bool:
    """Whether the methods' Numba kernels load from the on-disk cache (True) or must be
    compiled first (False: the first run on a machine, or after an edit of a kernel's
    module; up to a minute). The CLI says so only when it is False."""
    from ._kernels import cache_is_warm

    return cache_is_warm()


def kernels_compiled() -> int:
    """How many Numba kernels this process has compiled rather than loaded from the
    cache (a kernel's first use on this machine); the CLI reports them after a run."""
    from ._kernels import kernels_compiled as count

    return count()
