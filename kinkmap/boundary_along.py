"""What a kink boundary is traced along: sigma1 itself, or a salt concentration eta.

The boundary is always bisected in sigma1 (the kink set is sigma1 > sigma1_c, exact
classifier); along eta the searched concentrations are mapped to sigma1 by the salt law
(Eq. 12) and eta_c is then refined in eta itself. Each of :class:`AlongSigma1` and
:class:`AlongEta` owns what differs between the two: the searched range, the salt and
its swept parameters, the conversion sigma1 <-> eta, the refinement, the variables it
adds, their long names and the global attributes. :data:`ALONG` maps ``along`` to them.
"""

from __future__ import annotations

import math

import numpy as np

from . import checks, variables
from ._kernels import _boundary
from .checks import KinkmapTypeError
from .grids import axis_values
from .parameters import DIM_ORDER, SALT_PARAMETERS
from .salt import SaltModel

__all__ = ["AlongSigma1", "AlongEta", "ALONG", "Searched", "parameter_values", "SLAB",
           "ETA_SLAB"]

SLAB = 1 << 12
"""D values per call of the bisection kernel: progress is reported between calls (about
0.1 s of work each along sigma1)."""

ETA_SLAB = 1 << 8
"""D values per progress report while eta_c is refined (a Python loop, ~1 ms per D)."""

_NAMES = ("sigma1_critical", "sigma1_critical_ebm", "reason", "reason_ebm")


def _range(name, value):
    pair = list(value) if isinstance(value, (list, tuple)) or (
        isinstance(value, np.ndarray) and value.ndim == 1) else None
    if pair is None or len(pair) != 2 or not all(map(checks.is_real, pair)):
        raise KinkmapTypeError(f"{name} must be a pair (low, high) of real numbers; "
                               f"{checks.got(name, value)}")
    try:
        lo, hi = (float(v) for v in value)
    except OverflowError:
        lo = hi = math.inf
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} must be finite with low < high, got {value!r}")
    return lo, hi


def parameter_values(name, value):
    """A boundary parameter as a float or a 1-D float array (checked like a sweep axis)."""
    v = axis_values(name, value)
    return v if np.ndim(v) else float(v)


def _one_boundary(d_arr, c, J, r, lo, hi, rtol, variant_code, report=None):
    """The thresholds at every D of `d_arr`, :data:`SLAB` D values per kernel call;
    ``report(k)`` after each call, k the D values done (per-point results do not depend
    on the others of a call)."""
    n = d_arr.size
    crit, crit_ebm = np.empty(n), np.empty(n)
    reason, reason_ebm = np.empty(n, np.int8), np.empty(n, np.int8)
    for a in range(0, n, SLAB):
        b = min(n, a + SLAB)
        _boundary.threshold_batch(d_arr[a:b], c, J, r, lo, hi, rtol, variant_code,
                                  crit[a:b], reason[a:b], crit_ebm[a:b], reason_ebm[a:b])
        if report is not None:
            report(b)
    return crit, reason, crit_ebm, reason_ebm


def _row(d_arr, p, lo, hi, rtol, code, report):
    """The sigma1 thresholds (exact and EBM) and their reasons at one point `p` of the
    other axes, searched in [lo, hi]."""
    crit, reason, crit_ebm, reason_ebm = _one_boundary(d_arr, p["c"], p["J"], p["r"], lo, hi,
                                                       rtol, code, report)
    return dict(zip(_NAMES, (crit, crit_ebm, reason, reason_ebm)))


class Searched:
    """What the search covered over every point of the other axes: the sigma1 interval
    and, along eta, the concentrations and the salt laws' directions (-1 or +1)."""

    def __init__(self):
        self.s_lo, self.s_hi = math.inf, -math.inf
        self.e_lo, self.e_hi = math.inf, -math.inf
        self.directions = set()

    def add(self, lo, hi):
        self.s_lo, self.s_hi = min(self.s_lo, lo), max(self.s_hi, hi)


class AlongSigma1:
    """The boundary traced in sigma1 over ``sigma1_range``; no salt, no salt parameters."""

    name = "sigma1"
    needs_salt = False
    variable_bytes = 0
    """Bytes per point beyond the sigma1 thresholds and reasons."""
    names = _NAMES
    """The variables every point gives, in the order of the result."""

    def __init__(self, *, sigma1_range, eta_range):
        self.sigma1_range = sigma1_range

    def default_salt(self, salt):
        return salt

    def made(self, salt, salt_parameters, parameters):
        """Refuse salt parameters (naming the closest of `parameters` for one that is
        none). Returns ``(salt, {}, [], window)``, the window the checked sigma1_range."""
        if salt_parameters:
            name = next(iter(salt_parameters))
            if name in SALT_PARAMETERS:
                raise ValueError(f"salt parameter {name!r} given to boundary(along='sigma1'): "
                                 "salt parameters need along='eta' and a salt model")
            raise checks.unknown_parameter(
                "boundary", name, parameters, options=SALT_PARAMETERS,
                options_text="with along='eta', the salt model's parameters "
                             f"({', '.join(SALT_PARAMETERS)})")
        return salt, {}, [], _range("sigma1_range", self.sigma1_range)

    def trace(self, d_arr, p, model, window, rtol, code, searched, report):
        """The thresholds at one point `p` of the other axes, searched in `window`,
        progress per kernel call."""
        lo, hi = window
        searched.add(lo, hi)
        return _row(d_arr, p, lo, hi, rtol, code, report)

    def rule(self, salt) -> str:
        """Where the kinks lie, for a table's heading."""
        return "kink iff sigma1 > sigma1_critical"

    def variable_attrs(self, name, searched):
        """The attributes of the result's variable `name`."""
        return variables.attrs_for(name)

    def attrs(self, salt, salt_dims, searched):
        """Global attributes beyond the plan's."""
        return {}


class AlongEta:
    """The boundary traced in salt concentration: sigma1 bisected over the image of
    ``eta_range`` under the salt law, then eta_c refined in eta itself."""

    name = "eta"
    needs_salt = True
    variable_bytes = 16
    names = _NAMES + ("eta_critical", "eta_critical_ebm")

    def __init__(self, *, sigma1_range, eta_range):
        self.eta_range = eta_range

    def default_salt(self, salt):
        return SaltModel() if salt is None else salt

    def made(self, salt, salt_parameters, parameters):
        """The salt parameters as floats or axes, each value making a valid model; the
        scalar ones applied to `salt`. Returns ``(salt, salt_values, salt_dims, None)``:
        the searched window is each point's law's (:meth:`trace`)."""
        salt_values = {k: parameter_values(k, v) for k, v in salt_parameters.items()}
        for k, v in salt_values.items():       # every value must make a valid model
            probe = {n: (w if np.ndim(w) == 0 else w[0]) for n, w in salt_values.items()}
            for x in np.atleast_1d(v):
                salt.with_parameters(**{**probe, k: float(x)})
        scalars = {k: v for k, v in salt_values.items() if np.ndim(v) == 0}
        if scalars:
            salt = salt.with_parameters(**scalars)
        salt_dims = [k for k in DIM_ORDER if k in salt_values and np.ndim(salt_values[k])]
        return salt, salt_values, salt_dims, None

    def trace(self, d_arr, p, model, window, rtol, code, searched, report):
        """The thresholds and eta_c at one point `p` of the other axes (salt law `model`),
        progress while eta_c is refined."""
        e_lo, e_hi, lo, hi = _eta_search_range(model, self.eta_range)
        searched.directions.add(model.direction)
        searched.e_lo, searched.e_hi = min(searched.e_lo, e_lo), max(searched.e_hi, e_hi)
        row = _row(d_arr, p, lo, hi, rtol, code, None)
        searched.add(lo, hi)
        crit, reason, n = row["sigma1_critical"], row["reason"], d_arr.size
        row["eta_critical"] = np.empty(n)
        for a in range(0, n, ETA_SLAB):   # in slabs, for progress
            b = min(n, a + ETA_SLAB)
            row["eta_critical"][a:b] = _refine_eta(d_arr[a:b], p["c"], p["J"], p["r"], model,
                                                   crit[a:b], reason[a:b], e_lo, e_hi, rtol)
            report(b, "eta")
        row["eta_critical_ebm"] = _eta_of(model, row["sigma1_critical_ebm"])
        if model.calibration is not None:      # with_parameters drops a calibration
            stderr = np.full(n, np.nan)
            ok = np.isfinite(crit)
            if ok.any():
                stderr[ok] = model.eta_for_sigma1_stderr(crit[ok])
            row["eta_critical_stderr"] = stderr
        return row

    def rule(self, salt) -> str:
        return ("kink iff eta > eta_critical (the tension rises with eta)"
                if salt.direction > 0 else "kink iff eta < eta_critical")

    def variable_attrs(self, name, searched):
        attrs = variables.attrs_for(name)
        if name == "eta_critical":
            attrs["long_name"] = _eta_long_name(searched.directions)
        return attrs

    def attrs(self, salt, salt_dims, searched):
        attrs = dict(salt.attrs())
        if salt_dims:
            attrs["salt_swept_parameters"] = " ".join(salt_dims)
        if len(searched.directions) == 1:
            attrs["salt_direction"] = int(next(iter(searched.directions)))
        attrs["search_eta_low"], attrs["search_eta_high"] = searched.e_lo, searched.e_hi
        return attrs


ALONG = {"sigma1": AlongSigma1, "eta": AlongEta}
"""``along`` -> what the boundary is traced along."""


def _eta_of(salt, sigma1):
    """Concentrations giving sigma1 (NaN where sigma1 is NaN)."""
    out = np.full(sigma1.shape, np.nan)
    ok = np.isfinite(sigma1)
    if ok.any():
        out[ok] = salt.eta_for_sigma1(sigma1[ok])
    return out


def _refine_eta(d_arr, c, J, r, salt, crit, reason, e_lo, e_hi, rtol):
    """eta_c to a relative bracket width rtol, bisecting in eta itself.

    The kink set is sigma1 > sigma1_c, so in eta it lies below eta_c where sigma falls
    with eta (``salt.direction < 0``) and above it where sigma rises. The sigma1
    bisection's relative width does not carry over to eta where K eta is small
    (d eta / eta = d sigma1 / (eta d sigma1/d eta) grows like 1/(K eta)), so the bracket
    is narrowed in eta itself, starting from the sigma1 result. NaN where the sigma1
    search found no crossing.
    """
    out = np.full(crit.shape, np.nan)
    low_kinks = salt.direction < 0          # the low end of [e_lo, e_hi] is the kinking one
    for i in np.flatnonzero(reason == _boundary.FOUND):
        D = float(d_arr[i])

        def kinks(eta):
            return _boundary.kinks(D, float(salt.sigma1(eta)), c, J, r)

        # brackets a relative 8 rtol either side of sigma1_c, mapped to eta
        w = 8.0 * rtol * abs(crit[i]) + 1e-300
        kink_side = float(salt.eta_for_sigma1(crit[i] + w))
        other_side = float(salt.eta_for_sigma1(crit[i] - w))
        lo, hi = (kink_side, other_side) if low_kinks else (other_side, kink_side)
        if not (math.isfinite(lo) and e_lo <= lo <= e_hi and kinks(lo) == low_kinks):
            lo = e_lo
        if not (math.isfinite(hi) and lo < hi <= e_hi and kinks(hi) != low_kinks):
            hi = e_hi
        for _ in range(2 * _boundary.MAX_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if hi - lo <= rtol * hi or mid == lo or mid == hi:
                break
            if kinks(mid) == low_kinks:
                lo = mid
            else:
                hi = mid
        out[i] = 0.5 * (lo + hi)
    return out


def _eta_search_range(salt, eta_range):
    """The searched concentrations: `eta_range`, or [0, 10] mol/L clipped to the law's
    validity range (a table's ends, seawater's 40 g/kg)."""
    if eta_range is None:
        v_lo, v_hi = salt.eta_valid
        e_lo, e_hi = max(0.0, v_lo), min(10.0, v_hi)
    else:
        e_lo, e_hi = _range("eta_range", eta_range)
        if e_lo < 0:
            raise ValueError(f"eta_range must lie in eta >= 0 (mol/L), got {eta_range!r}")
    # ValueError naming the concentration if the range leaves the law's (unless extrapolate)
    s_a, s_b = (float(v) for v in salt.sigma1(np.array([e_lo, e_hi])))
    if s_a == s_b:
        raise ValueError(f"the salt model maps eta_range [{e_lo:.6g}, {e_hi:.6g}] mol/L to a "
                         f"single sigma1 (a flat law: {salt!r}): no concentration effect "
                         "to trace")
    return e_lo, e_hi, min(s_a, s_b), max(s_a, s_b)


def _eta_long_name(directions):
    if directions == {-1}:
        return "critical concentration of the kink onset (kink iff eta below)"
    if directions == {1}:
        return "critical concentration of the kink onset (kink iff eta above)"
    return ("critical concentration of the kink onset (kink iff eta below where sigma falls "
            "with eta, above where it rises: see salt_direction)")
