"""The kink boundary traced rather than sampled.

For each initial curvature D the critical interfacial factor sigma1_c above which the
orbit reaches r|kappa| = 1 (exact classifier, bisection to a relative tolerance),
beside the energy balance method's prediction (where Eq. 11's omega^2 changes sign).
With a salt model the same boundary is given in concentration: sigma1 falls with eta
(Eq. 12), so kinks occur below eta_c.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from . import variables
from ._kernels import _boundary
from ._version import __version__
from .checks import suggest
from .grids import check_axis
from .model import validate_model
from .salt import SaltModel
from .solvers import METHODS

__all__ = ["boundary", "REASON_NAMES"]

REASON_NAMES = variables.BOUNDARY_REASON_FLAGS.names


def _range(name, value):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} must be finite with low < high, got {value!r}")
    return lo, hi


def _eta_of(salt, sigma1):
    """Concentrations giving sigma1 (NaN where sigma1 is NaN)."""
    out = np.full(sigma1.shape, np.nan)
    ok = np.isfinite(sigma1)
    if ok.any():
        out[ok] = salt.eta_for_sigma1(sigma1[ok])
    return out


def _refine_eta(d_arr, c, J, r, salt, crit, reason, e_lo, e_hi, rtol):
    """eta_c (kink iff eta < eta_c) to a relative bracket width rtol, bisecting in eta.

    The sigma1 bisection's relative width does not carry over to eta where K eta is
    small (d eta / eta = d sigma1 / (eta d sigma1/d eta) grows like 1/(K eta)), so the
    bracket is narrowed in eta itself, starting from the sigma1 result. NaN where the
    sigma1 search found no crossing.
    """
    out = np.full(crit.shape, np.nan)
    for i in np.flatnonzero(reason == _boundary.FOUND):
        D = float(d_arr[i])

        def kinks(eta):
            return _boundary.kinks(D, float(salt.sigma1(eta)), c, J, r)

        # sigma1 falls with eta: e_lo kinks and e_hi does not (the sigma1 search's ends)
        w = 8.0 * rtol * abs(crit[i]) + 1e-300
        lo = float(salt.eta_for_sigma1(crit[i] + w))
        hi = float(salt.eta_for_sigma1(crit[i] - w))
        if not (math.isfinite(lo) and e_lo <= lo <= e_hi and kinks(lo)):
            lo = e_lo
        if not (math.isfinite(hi) and lo < hi <= e_hi and not kinks(hi)):
            hi = e_hi
        for _ in range(2 * _boundary.MAX_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if hi - lo <= rtol * hi or mid == lo or mid == hi:
                break
            if kinks(mid):
                lo = mid
            else:
                hi = mid
        out[i] = 0.5 * (lo + hi)
    return out


def boundary(D, *, along="sigma1", c=0.0, J=0.0, r=1.0, salt=None, sigma1_range=(-1e4, 1e4),
             eta_range=(0.0, 10.0), rtol=1e-12, ebm_variant=None) -> xr.Dataset:
    """Critical sigma1 (or eta) of the kink onset for each D.

    Parameters
    ----------
    D : float or 1-D array
        Initial curvatures (0 < |D| < 1/r; others give reason ``invalid_point``).
    along : {"sigma1", "eta"}
        Trace the boundary in sigma1, or in salt concentration eta (needs ``salt``).
    c, J, r : float
        Model parameters (scalars).
    salt : SaltModel, optional
        For ``along="eta"`` (default ``SaltModel()``, illustrative values).
    sigma1_range : (float, float)
        Searched sigma1 interval for ``along="sigma1"``.
    eta_range : (float, float)
        Searched concentrations (mol/L) for ``along="eta"``; mapped to sigma1 by Eq. 12.
    rtol : float
        Relative width of the final bisection bracket (default 1e-12, so the boundary is
        good to 1e-10 and better).
    ebm_variant : {"consistent", "published"}, optional
        Eq. 11 with or without the 1/r of Eq. 9's potential (the choices and default of
        ``METHODS["ebm"].options["variant"]``: consistent).

    Returns
    -------
    xarray.Dataset
        Over dimension D: ``sigma1_critical`` (kink iff sigma1 > it), ``sigma1_critical_ebm``,
        ``reason`` and ``reason_ebm`` (int8 flags naming why a value is NaN); with
        ``along="eta"`` also ``eta_critical`` (kink iff eta < it; bisected in eta itself to
        ``rtol``, since a relative width in sigma1 is a far wider one in eta where K eta is
        small) and ``eta_critical_ebm``.
    """
    if along not in ("sigma1", "eta"):
        raise ValueError(f"along must be 'sigma1' or 'eta', got along={along!r}")
    ebm = METHODS["ebm"]
    variant = ebm.options["variant"]
    if ebm_variant is None:
        ebm_variant = variant.default
    if ebm_variant not in variant.choices:
        raise ValueError(f"ebm_variant must be one of {sorted(variant.choices)}, got "
                         f"{ebm_variant!r}{suggest(ebm_variant, variant.choices)}")
    if not (isinstance(rtol, (int, float)) and 1e-15 <= rtol <= 1e-2):
        raise ValueError(f"rtol must lie in [1e-15, 1e-2], got rtol={rtol!r}")
    _, c, J, r = validate_model(0.0, c, J, r)
    d_axis = check_axis("D", D)
    d_arr = np.atleast_1d(np.asarray(d_axis, dtype=float))
    if along == "eta":
        if salt is None:
            salt = SaltModel()
        if not isinstance(salt, SaltModel):
            raise ValueError(f"salt must be a kinkmap.SaltModel, got {type(salt).__name__}")
        e_lo, e_hi = _range("eta_range", eta_range)
        if e_lo < 0:
            raise ValueError(f"eta_range must lie in eta >= 0 (mol/L), got {eta_range!r}")
        s_a, s_b = float(salt.sigma1(e_lo)), float(salt.sigma1(e_hi))
        lo, hi = min(s_a, s_b), max(s_a, s_b)
        if lo == hi:
            raise ValueError("the salt model maps eta_range to a single sigma1 "
                             "(gamma_max or K is 0): no concentration effect to trace")
    else:
        lo, hi = _range("sigma1_range", sigma1_range)
    n = d_arr.size
    crit, crit_ebm = np.empty(n), np.empty(n)
    reason, reason_ebm = np.empty(n, np.int8), np.empty(n, np.int8)
    _boundary.threshold_batch(np.ascontiguousarray(d_arr), c, J, r, lo, hi, float(rtol),
                              ebm.variant_code(ebm_variant), crit, reason, crit_ebm, reason_ebm)
    dims = ("D",) if np.ndim(d_axis) else ()
    shape = (lambda a: a) if dims else (lambda a: a[0])
    data = {name: (dims, shape(values), variables.attrs_for(name)) for name, values in (
        ("sigma1_critical", crit), ("sigma1_critical_ebm", crit_ebm),
        ("reason", reason), ("reason_ebm", reason_ebm))}
    attrs = {"comment": variables.LENGTH_UNIT_NOTE, "kinkmap_version": __version__,
             "along": along, "c": c, "J": J, "r": r,
             "rtol": float(rtol), "ebm_variant": ebm_variant,
             "search_sigma1_low": lo, "search_sigma1_high": hi}
    if along == "eta":
        # sigma1 falls with eta: the reasons read the other way round in eta
        eta_c = _refine_eta(d_arr, c, J, r, salt, crit, reason, e_lo, e_hi, float(rtol))
        data["eta_critical"] = (dims, shape(eta_c), variables.attrs_for("eta_critical"))
        data["eta_critical_ebm"] = (dims, shape(_eta_of(salt, crit_ebm)),
                                    variables.attrs_for("eta_critical_ebm"))
        attrs.update(salt.attrs())
        attrs["search_eta_low"], attrs["search_eta_high"] = e_lo, e_hi
    coords = {"D": (dims, d_axis if dims else float(d_axis), variables.attrs_for("D"))}
    return xr.Dataset(data, coords=coords, attrs=attrs)
