"""The kink boundary traced rather than sampled.

For each initial curvature D the critical interfacial factor sigma1_c above which the
orbit reaches r|kappa| = 1 (exact classifier, bisection to a relative tolerance),
beside the energy balance method's prediction (where Eq. 11's omega^2 changes sign).
With a salt model the same boundary is given in concentration: kinks occur below eta_c
where sigma falls with eta (a surfactant, Eq. 12 with Gamma_max > 0) and above it where
sigma rises (an inorganic salt at an air-water interface, Gamma_max < 0), since the kink
set is sigma1 > sigma1_c in either case. c, J, r and the salt model's parameters may be
arrays: the result is then a Dataset over all of them and D.

:func:`boundary` builds the :class:`kinkmap.boundary_plan.BoundaryPlan` of its arguments
and :func:`run_boundary` traces it (:mod:`kinkmap.boundary_along`: along sigma1 or eta)
into a Dataset; the file of a boundary is read by :func:`open_boundary`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import checks, variables
from ._version import __version__
from .boundary_along import SLAB
from .boundary_estimate import estimate_boundary
from .boundary_plan import BoundaryPlan
from .estimate import estimate_file
from .io import decode_cf, open_netcdf
from .progress import close_progress, progress_callback
from .text import history_line

__all__ = ["boundary", "run_boundary", "BoundaryPlan", "REASON_NAMES", "BOUNDARY_FORMAT",
           "is_boundary", "open_boundary", "peek_is_boundary", "SLAB"]

BOUNDARY_FORMAT = "kinkmap-boundary"
"""The ``kinkmap_format`` attribute of a boundary Dataset (a map's is "kinkmap-map")."""

REASON_NAMES = variables.BOUNDARY_REASON_FLAGS.names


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
    progress : callable or bool, optional
        ``progress(done, total, what)``: ``done`` of ``total`` points (D values times the
        points of the other axes) traced, called after every :data:`SLAB` D values;
        ``what`` is ``"sigma1"``, or ``"eta"`` while eta_c is refined. True draws a
        ``tqdm.auto`` bar (a widget in a notebook).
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
    plan = BoundaryPlan(D, along=along, c=c, J=J, r=r, salt=salt, sigma1_range=sigma1_range,
                        eta_range=eta_range, rtol=rtol, ebm_variant=ebm_variant,
                        physical=physical, **salt_parameters)
    return run_boundary(plan, progress)


def run_boundary(plan: BoundaryPlan, progress=None) -> xr.Dataset:
    """The boundary of a plan: its estimate checked, traced, wrapped in a Dataset.

    Parameters
    ----------
    plan : BoundaryPlan
        The checked arguments of :func:`boundary` (built once, e.g. by ``kinkmap
        boundary``, which estimates it first).
    progress : callable, optional
        As for :func:`boundary`.

    Returns
    -------
    xarray.Dataset
        As :func:`boundary`'s.

    Raises
    ------
    kinkmap.budget.BudgetError
        If it does not fit (before anything of its size is made).
    kinkmap.checks.KinkmapTypeError, ValueError
        For a bad `progress` or a value of the plan's axes :meth:`BoundaryPlan.made`
        refuses.
    """
    progress = progress_callback("progress", progress)
    # BudgetError before anything of the result's size is made
    estimate_boundary(plan).check()
    made = plan.made()
    try:
        out, searched = plan.trace(progress)
    finally:
        close_progress(progress)
    dims = plan.dims
    shape = (lambda a: a) if np.ndim(made.d_axis) else (lambda a: a[..., 0])
    data = {k: (dims, shape(v), plan.along.variable_attrs(k, searched))
            for k, v in out.items()}
    attrs = {"title": "kinkmap kink boundary (the onset of r|kappa| = 1 in Eq. 9 of Wang et "
                      "al. 2016, Genet. Mol. Res. 15(2))",
             "Conventions": "CF-1.8", "comment": variables.LENGTH_UNIT_NOTE,
             "kinkmap_version": __version__, "kinkmap_format": BOUNDARY_FORMAT,
             **plan.attrs(searched),
             "history": history_line("boundary", {"D": made.d_axis, **made.outer_values},
                                     f"along={plan.along.name}")}
    d_axis = made.d_axis
    coords = {"D": (("D",) if np.ndim(d_axis) else (), d_axis if np.ndim(d_axis)
                    else float(d_axis), variables.attrs_for("D"))}
    for k in made.outer:     # scalar c, J, r are global attributes, scalar salt ones salt_*
        coords[k] = ((k,), made.outer_values[k], variables.attrs_for(k))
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
    return decode_cf(ds)


def peek_is_boundary(path) -> bool:
    """True if the file at `path` reads as a kinkmap boundary; False on any failure
    (then :func:`kinkmap.open_map` gives the reason)."""
    try:
        with open_netcdf(path) as ds:
            return is_boundary(ds)
    except Exception:
        return False
