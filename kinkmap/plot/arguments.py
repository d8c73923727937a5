"""The checks of the arguments the figures share, made before anything is drawn: types
(:mod:`kinkmap.checks`'s rule), dimension names, counts, boundaries, a facet apart from
the plot's axes."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .. import checks
from ..checks import suggest


def check_arguments(ds=None, *, var=None, dims=(), title=None, log=None, sel=None,
                    datasets=None):
    """The type rule (:mod:`kinkmap.checks`) for the arguments the figures share: a
    wrong type is a KinkmapTypeError naming the parameter before anything is drawn."""
    if ds is not None:
        checks.instance("ds", ds, xr.Dataset, "an xarray.Dataset (a kinkmap map)")
    if var is not None:
        checks.name("var", var)
    for what, value in dims:
        if value is not None:
            checks.name(what, value)
    if title is not None:
        checks.name("title", title)
    if log is not None:
        checks.flag("log", log)
    if sel is not None and not isinstance(sel, Mapping):
        raise checks.KinkmapTypeError("sel must be a mapping of dimension names to values "
                                      f"or None; {checks.got('sel', sel)}")
    for what, value in datasets or ():
        checks.instance(what, value, xr.Dataset, "an xarray.Dataset")


def not_a_dimension(what: str, dim: str, dims: Sequence[str]) -> ValueError:
    """The error for `dim` (the `what`: "facet", "x dimension" ...) not among `dims`."""
    return ValueError(f"{what} {dim!r} is not a dimension of the map{suggest(dim, dims)} "
                      f"(dimensions: {', '.join(dims) or 'none'})")


def check_dim(ds: xr.Dataset, dim, what: str) -> str:
    """`dim` if it is a str naming a dimension of `ds` (`what` names it in messages)."""
    dims = [str(d) for d in ds.dims]
    if not isinstance(dim, str):
        raise TypeError(f"{what} must be a dimension name (str), got {dim!r}")
    if dim not in dims:
        raise not_a_dimension(what, dim, dims)
    return dim


def check_facet_apart(facet: str | None, x: str | None, y: str | None) -> None:
    """Refuse a facet that is also the plot's x or y dimension."""
    if facet is not None and facet in (x, y):
        raise ValueError(f"facet {facet!r} is also the plot's "
                         f"{'x' if facet == x else 'y'} dimension; facet over another one")


def check_int(name: str, value, low: int) -> int:
    """`value` if it is an int (not a bool) >= `low`."""
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
        raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
    return value


def check_boundary(boundary):
    """`boundary` if it is a Dataset, a function of a map, or None."""
    if boundary is None or isinstance(boundary, xr.Dataset) or callable(boundary):
        return boundary
    raise TypeError(f"boundary must be an xarray.Dataset, a function of a map, or None; "
                    f"got {type(boundary).__name__}")
