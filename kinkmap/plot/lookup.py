"""Which variable of a map a name stands for: its data variables, base names resolved
to the exact method's variable first, and the derived ``ebm_error`` and ``r_kappa_max``
(:func:`get_variable`)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import variables
from ..checks import suggest
from ..solvers import METHODS, reference_method

# computed by get_variable from a map's variables
_DERIVED = tuple(n for n, v in variables.VARIABLES.items() if v.kind == "derived")


def _methods_of(ds: xr.Dataset) -> list[str]:
    """The map's methods, the reference (exact) first."""
    names = str(ds.attrs.get("methods", "")).split()
    ref = reference_method().name
    return [m for m in (ref, *names) if m in names or m == ref]


def data_variable(ds: xr.Dataset, name: str) -> str | None:
    """The data variable `name` stands for: itself, or `name`_<method> (exact first)."""
    if name in ds.data_vars:
        return name
    for m in dict.fromkeys(_methods_of(ds) + list(METHODS)):
        var = variables.variable_name(name, m, single=False)
        if var in ds.data_vars:
            return var
    return None


def variable_names(ds: xr.Dataset) -> list[str]:
    """Names :func:`get_variable` accepts for `ds`: its data variables and derived ones."""
    names = list(map(str, ds.data_vars))
    for name in _DERIVED:
        if has_variable(ds, name):
            names.append(name)
    return names


def has_variable(ds: xr.Dataset, name: str) -> bool:
    """Whether :func:`get_variable` can give `name` for `ds`."""
    if name == "ebm_error":
        return "omega_rel_error_ebm" in ds.data_vars
    if name in ("r_kappa_max", "r*kappa_max"):
        return data_variable(ds, "kappa_max") is not None
    return data_variable(ds, name) is not None


def get_variable(ds: xr.Dataset, name: str) -> xr.DataArray:
    """A variable of a map, by name.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map.
    name : str
        A data variable (``regime_exact``); a base name, resolved to the exact method's
        variable first (``omega`` -> ``omega_exact`` in a multi-method map); or a derived
        variable: ``ebm_error`` = ``|omega_rel_error_ebm|`` (EBM's omega error against
        exact) and ``r_kappa_max`` = r * kappa_max (1 at the kink limit).

    Returns
    -------
    xarray.DataArray

    Raises
    ------
    ValueError
        If `ds` has no such variable; the message lists the ones it has.
    """
    if name == "ebm_error" and has_variable(ds, name):
        err = np.abs(ds["omega_rel_error_ebm"])
        err.attrs = variables.attrs_for("ebm_error")
        return err.rename("ebm_error")
    if name in ("r_kappa_max", "r*kappa_max") and has_variable(ds, "r_kappa_max"):
        base = ds[data_variable(ds, "kappa_max")]
        r = ds["r"] if "r" in ds.coords else 1.0
        out = (base * r).rename("r_kappa_max")
        out.attrs = {**variables.attrs_for("r_kappa_max"),
                     "nan_reason": base.attrs.get("nan_reason", ""),
                     "method": base.attrs.get("method", "")}
        return out
    found = data_variable(ds, name)
    if found is None:
        valid = variable_names(ds)
        raise ValueError(f"the map has no variable {name!r}{suggest(name, valid)}; it has: "
                         f"{', '.join(valid)}")
    return ds[found]
