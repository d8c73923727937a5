"""The kink boundary traced rather than sampled.

For each initial curvature D the critical interfacial factor sigma1_c above which the
orbit reaches r|kappa| = 1 (exact classifier, bisection to a relative tolerance),
beside the energy balance method's prediction (where Eq. 11's omega^2 changes sign).
With a salt model the same boundary is given in concentration: kinks occur below eta_c
where sigma falls with eta (a surfactant, Eq. 12 with Gamma_max > 0) and above it where
sigma rises (an inorganic salt at an air-water interface, Gamma_max < 0), since the kink
set is sigma1 > sigma1_c in either case. c, J, r and the salt model's parameters may be
arrays: the result is then a Dataset over all of them and D.
"""

from __future__ import annotations

import inspect
import itertools
import math

import numpy as np
import xarray as xr

from . import checks, variables
from ._kernels import _boundary
from ._version import __version__
from .boundary_estimate import SLAB, estimate_boundary
from .estimate import estimate_file
from .grids import axis_values
from .checks import KinkmapTypeError
from .io import open_netcdf
from .model import validate_model
from .salt import SaltLaw, SaltModel
from .solvers import boundary_tracer
from .parameters import DIM_ORDER, SALT_PARAMETERS
from .units import PhysicalScene

__all__ = ["boundary", "REASON_NAMES", "BOUNDARY_FORMAT", "is_boundary", "open_boundary",
           "peek_is_boundary", "SLAB"]

ETA_SLAB = 1 << 8
"""D values per progress report while eta_c is refined (a Python loop, ~1 ms per D)."""

BOUNDARY_FORMAT = "kinkmap-boundary"
"""The ``kinkmap_format`` attribute of a boundary Dataset (a map's is "kinkmap-map")."""

REASON_NAMES = variables.BOUNDARY_REASON_FLAGS.names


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


def _axis_values(name, value):
    """A boundary parameter as a float or a 1-D float array (checked like a sweep axis)."""
    v = axis_values(name, value)
    return v if np.ndim(v) else float(v)


def _parameters() -> list[str]:
    return [p for p in inspect.signature(boundary).parameters if p != "salt_parameters"]


def _check_keywords(salt_parameters) -> None:
    """Refuse a keyword that is no salt parameter and closer to one of boundary's named
    parameters ("sigma_range" for "sigma1_range") than to a salt parameter."""
    for key in salt_parameters:
        if key in SALT_PARAMETERS:
            continue
        _, by_name = checks.closest(key, _parameters())
        _, by_salt = checks.closest(key, SALT_PARAMETERS)
        if by_name > 0 and by_name >= by_salt:
            raise checks.unknown_parameter(
                "boundary", key, _parameters(),
                options_text="with along='eta', the salt model's parameters "
                             f"({', '.join(SALT_PARAMETERS)})")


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


def _eta_long_name(directions):
    if directions == {-1}:
        return "critical concentration of the kink onset (kink iff eta below)"
    if directions == {1}:
        return "critical concentration of the kink onset (kink iff eta above)"
    return ("critical concentration of the kink onset (kink iff eta below where sigma falls "
            "with eta, above where it rises: see salt_direction)")


@checks.checked
def boundary(D, *, along="sigma1", c=0.0, J=0.0, r=None, salt=None, sigma1_range=(-1e4, 1e4),
             eta_range=None, rtol=1e-12, ebm_variant=None, physical=None, progress=None,
             **salt_parameters) -> xr.Dataset:
    """Critical sigma1 (or eta) of the kink onset for each D (and c, J, r, salt parameters).

    Parameters
    ----------
    D : float or 1-D array
        Initial curvatures (0 < |D| < 1/r; others give reason ``invalid_point``).
    along : {"sigma1", "eta"}
        Trace the boundary in sigma1, or in salt concentration eta (needs ``salt``).
    c, J, r : float or 1-D array
        Model parameters (Eq. 9; 1/l^2, 1/l^3, l). Arrays become dimensions of the
        result; every value must lie in the model's domain (J >= 0, r > 0). r defaults
        to 1, or to the physical scene's radius / length_unit.
    salt : SaltLaw, optional
        For ``along="eta"``: any salt model (``SaltModel``, ``LinearSalt``,
        ``TableSalt``, ``SeawaterSalt``; default ``SaltModel()``, illustrative values).
    sigma1_range : (float, float)
        Searched sigma1 interval for ``along="sigma1"``.
    eta_range : (float, float), optional
        Searched concentrations (mol/L) for ``along="eta"``; default [0, 10] clipped to
        ``salt.eta_valid``. Mapped to sigma1 by the salt law; a range outside the law's
        validity raises ValueError (unless the model was built with ``extrapolate``).
    rtol : float
        Relative width of the final bisection bracket (default 1e-12, so the boundary is
        good to 1e-10 and better).
    ebm_variant : {"consistent", "published"}, optional
        Eq. 11 with or without the 1/r of Eq. 9's potential (the choices and default of
        the EBM's ``variant`` option: consistent).
    physical : kinkmap.PhysicalScene, optional
        The physical setting (radius, length unit, A or L_p, temperature), as for
        :func:`kinkmap.sweep`: it fixes r, the salt's mechanics must agree with it (or,
        without ``salt``, ``along="eta"`` uses ``SaltModel(**physical.salt_mechanics())``),
        and its values are stored in the ``physical_*`` attributes.
    progress : callable, optional
        ``progress(done, total, what)``: ``done`` of ``total`` points (D values times the
        points of the other axes) traced, called after every :data:`SLAB` D values;
        ``what`` is ``"sigma1"``, or ``"eta"`` while eta_c is refined.
    **salt_parameters : float or 1-D array
        For ``along="eta"``: salt-model parameters, each one of
        ``salt.scalar_parameters()`` (e.g. ``sigma0``, ``gamma_max``, ``K`` of a
        SaltModel); arrays become dimensions. A = k_B T L_p is kept consistent as by
        :meth:`SaltLaw.with_parameters`.

    Returns
    -------
    xarray.Dataset
        Dimensions ``r, J, c, <salt parameters>, D`` (those given as arrays; a scalar D
        gives no D dimension): ``sigma1_critical`` (kink iff sigma1 > it),
        ``sigma1_critical_ebm``, ``reason`` and ``reason_ebm`` (int8 flags naming why a
        value is NaN); with ``along="eta"`` also ``eta_critical`` (kink iff eta below it
        for a law whose sigma falls with eta, above it for one whose sigma rises: the
        global attribute ``salt_direction`` is -1 or +1; bisected in eta itself to
        ``rtol``) and ``eta_critical_ebm``; for a calibrated model (``SaltModel.fit``)
        also ``eta_critical_stderr``, the calibration's covariance carried to eta_c by
        implicit differentiation of sigma1(eta_c; theta) = sigma1_c (see
        :meth:`SaltLaw.eta_for_sigma1_stderr`; sigma1_c does not depend on the salt).

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        For an argument of the wrong type (numbers must be ints, floats or numpy scalars,
        as for :func:`kinkmap.orbit` and :func:`kinkmap.sweep`; a salt a SaltLaw) or an
        unknown keyword (naming the closest parameter).
    kinkmap.budget.BudgetError
        (a ValueError) If the result and the axes need more than half the memory
        available (:func:`kinkmap.budget.estimate_boundary`), before anything is made.
    ValueError
        On an invalid value (naming it), a salt parameter the model does not have,
        a flat salt law, or an eta range outside the law's.

    Examples
    --------
    >>> import kinkmap
    >>> b = kinkmap.boundary([0.3, 0.6], c=[0.0, 0.01])
    >>> b.sigma1_critical.dims
    ('c', 'D')
    """
    _check_keywords(salt_parameters)
    checks.name("along", along, ("sigma1", "eta"))
    if salt is not None and not isinstance(salt, SaltLaw):
        raise KinkmapTypeError("salt must be a kinkmap salt model (a SaltLaw: SaltModel, "
                               f"LinearSalt, TableSalt, SeawaterSalt); {checks.got('salt', salt)}")
    ebm = boundary_tracer()
    variant = ebm.boundary_option
    if ebm_variant is None:
        ebm_variant = variant.default
    checks.name("ebm_variant", ebm_variant, sorted(variant.choices))
    rtol = checks.real("rtol", rtol, finite=False)
    if not 1e-15 <= rtol <= 1e-2:
        raise ValueError(f"rtol must lie in [1e-15, 1e-2], got rtol={rtol!r}")
    PhysicalScene.check_type(physical)
    if physical is not None:
        r, salt = physical.resolve(r, salt, need_salt=along == "eta")
    r = 1.0 if r is None else r
    checks.callback("progress", progress)
    # BudgetError before anything of the result's size is made
    estimate_boundary(D, along=along, c=c, J=J, r=r, **salt_parameters).check()
    model_values = {k: _axis_values(k, v) for k, v in (("c", c), ("J", J), ("r", r))}
    for k, v in model_values.items():
        for x in np.atleast_1d(v):
            validate_model(0.0, **{"c": 0.0, "J": 0.0, "r": 1.0, k: float(x)})
    # J's lower bound scales with r (J r^3 >= 1e-50): its worst pair, the least J > 0
    # with the least r
    positive_j = [float(x) for x in np.atleast_1d(model_values["J"]) if x > 0]
    if positive_j:
        validate_model(0.0, J=min(positive_j), r=float(np.min(model_values["r"])))
    d_axis = axis_values("D", D)
    d_arr = np.ascontiguousarray(np.atleast_1d(np.asarray(d_axis, dtype=float)))
    if along == "eta":
        if salt is None:
            salt = SaltModel()
        if not isinstance(salt, SaltLaw):
            raise KinkmapTypeError("salt must be a kinkmap salt model (a SaltLaw: SaltModel, "
                                   f"LinearSalt, TableSalt, SeawaterSalt); {checks.got('salt', salt)}")
        salt_values = {k: _axis_values(k, v) for k, v in salt_parameters.items()}
        for k, v in salt_values.items():       # every value must make a valid model
            probe = {n: (w if np.ndim(w) == 0 else w[0]) for n, w in salt_values.items()}
            for x in np.atleast_1d(v):
                salt.with_parameters(**{**probe, k: float(x)})
        scalars = {k: v for k, v in salt_values.items() if np.ndim(v) == 0}
        if scalars:
            salt = salt.with_parameters(**scalars)
        salt_dims = [k for k in DIM_ORDER if k in salt_values and np.ndim(salt_values[k])]
    else:
        if salt_parameters:
            name = next(iter(salt_parameters))
            if name in SALT_PARAMETERS:
                raise ValueError(f"salt parameter {name!r} given to boundary(along='sigma1'): "
                                 "salt parameters need along='eta' and a salt model")
            raise checks.unknown_parameter(
                "boundary", name, _parameters(), options=SALT_PARAMETERS,
                options_text="with along='eta', the salt model's parameters "
                             f"({', '.join(SALT_PARAMETERS)})")
        salt_values, salt_dims = {}, []
        lo, hi = _range("sigma1_range", sigma1_range)
    outer = [d for d in ("r", "J", "c") if np.ndim(model_values[d])] + salt_dims
    outer_values = {**model_values, **salt_values}
    outer_shape = tuple(np.size(outer_values[d]) for d in outer)
    n = d_arr.size
    names = ["sigma1_critical", "sigma1_critical_ebm", "reason", "reason_ebm"]
    if along == "eta":
        names += ["eta_critical", "eta_critical_ebm"]
    out = {k: np.empty(outer_shape + (n,), np.int8 if k.startswith("reason") else float)
           for k in names}
    stderr = None
    directions, s_lo, s_hi, e_lo_all, e_hi_all = set(), math.inf, -math.inf, math.inf, -math.inf
    code = ebm.boundary_code(ebm_variant)
    total = n * math.prod(outer_shape)          # exact: an int64 product wraps
    for count, idx in enumerate(itertools.product(*[range(k) for k in outer_shape])):
        def report(k, what="sigma1", base=count * n):
            if progress is not None:
                progress(base + k, total, what)

        point = {d: float(outer_values[d][i]) for d, i in zip(outer, idx)}
        p = {k: point.get(k, model_values[k]) for k in ("c", "J", "r")}
        if along == "eta":
            model = salt.with_parameters(**{k: point[k] for k in salt_dims}) \
                if salt_dims else salt
            e_lo, e_hi, lo, hi = _eta_search_range(model, eta_range)
            directions.add(model.direction)
            e_lo_all, e_hi_all = min(e_lo_all, e_lo), max(e_hi_all, e_hi)
        crit, reason, crit_ebm, reason_ebm = _one_boundary(
            d_arr, p["c"], p["J"], p["r"], lo, hi, rtol, code,
            None if along == "eta" else report)
        s_lo, s_hi = min(s_lo, lo), max(s_hi, hi)
        row = {"sigma1_critical": crit, "sigma1_critical_ebm": crit_ebm, "reason": reason,
               "reason_ebm": reason_ebm}
        if along == "eta":
            row["eta_critical"] = np.empty(n)
            for a in range(0, n, ETA_SLAB):   # in slabs, for progress
                b = min(n, a + ETA_SLAB)
                row["eta_critical"][a:b] = _refine_eta(d_arr[a:b], p["c"], p["J"], p["r"],
                                                       model, crit[a:b], reason[a:b],
                                                       e_lo, e_hi, rtol)
                report(b, "eta")
            row["eta_critical_ebm"] = _eta_of(model, crit_ebm)
            if model.calibration is not None:      # with_parameters drops a calibration
                if stderr is None:
                    stderr = np.full(outer_shape + (n,), np.nan)
                ok = np.isfinite(crit)
                if ok.any():
                    stderr[idx][ok] = model.eta_for_sigma1_stderr(crit[ok])
        for k, v in row.items():
            out[k][idx] = v
    if stderr is not None:
        out["eta_critical_stderr"] = stderr
    dims = tuple(outer) + (("D",) if np.ndim(d_axis) else ())
    shape = (lambda a: a) if np.ndim(d_axis) else (lambda a: a[..., 0])
    data = {}
    for k, v in out.items():
        attrs = variables.attrs_for(k)
        if k == "eta_critical":
            attrs["long_name"] = _eta_long_name(directions)
        data[k] = (dims, shape(v), attrs)
    attrs = {"comment": variables.LENGTH_UNIT_NOTE, "kinkmap_version": __version__,
             "kinkmap_format": BOUNDARY_FORMAT, "along": along,
             **{k: v for k, v in model_values.items() if np.ndim(v) == 0},
             "rtol": rtol, "ebm_variant": ebm_variant,
             "search_sigma1_low": s_lo, "search_sigma1_high": s_hi}
    if along == "eta":
        attrs.update(salt.attrs())
        if salt_dims:
            attrs["salt_swept_parameters"] = " ".join(salt_dims)
        if len(directions) == 1:
            attrs["salt_direction"] = int(next(iter(directions)))
        attrs["search_eta_low"], attrs["search_eta_high"] = e_lo_all, e_hi_all
    if physical is not None:
        attrs.update(physical.attrs())
    coords = {"D": (("D",) if np.ndim(d_axis) else (), d_axis if np.ndim(d_axis)
                    else float(d_axis), variables.attrs_for("D"))}
    for k in outer:          # scalar c, J, r are global attributes, scalar salt ones salt_*
        coords[k] = ((k,), outer_values[k], variables.attrs_for(k))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def is_boundary(ds: xr.Dataset) -> bool:
    """True if `ds` is a result of :func:`boundary` (by its attributes, or, for files
    written before ``kinkmap_format`` was set on boundaries, by its variables)."""
    if ds.attrs.get("kinkmap_format") == BOUNDARY_FORMAT:
        return True
    return ("kinkmap_format" not in ds.attrs and "sigma1_critical" in ds.data_vars
            and "reason" in ds.data_vars and ds.attrs.get("along") in ("sigma1", "eta"))


def open_boundary(path) -> xr.Dataset:
    """Read a boundary written by ``kinkmap boundary -o FILE.nc`` (or ``to_netcdf``).

    Parameters
    ----------
    path : str or os.PathLike
        A netCDF file holding a :func:`boundary` result.

    Returns
    -------
    xarray.Dataset
        Loaded into memory, the file closed.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    kinkmap.budget.BudgetError
        (a ValueError) If its variables need more than half the memory available
        (:func:`kinkmap.budget.estimate_file`), before they are read.
    ValueError
        If it cannot be read as netCDF or is not a kinkmap boundary.
    """
    import os

    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"kinkmap boundary file {path!r} does not exist")
    try:
        with open_netcdf(path) as peek:     # its sizes, nothing read
            est = estimate_file(peek, what=f"boundary file {path!r}")
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as netCDF: {type(exc).__name__}: "
                         f"{exc}") from exc
    est.check()          # BudgetError (a ValueError) before anything of its size is read
    try:
        ds = open_netcdf(path, load=True)
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as netCDF: {type(exc).__name__}: "
                         f"{exc}") from exc
    if not is_boundary(ds):
        raise ValueError(f"{path!r} is not a kinkmap boundary (kinkmap_format is "
                         f"{ds.attrs.get('kinkmap_format')!r}, not {BOUNDARY_FORMAT!r})")
    return ds


def peek_is_boundary(path) -> bool:
    """True if the file at `path` reads as a kinkmap boundary; False on any failure
    (then :func:`kinkmap.open_map` gives the reason)."""
    try:
        with open_netcdf(path) as ds:
            return is_boundary(ds)
    except Exception:
        return False
