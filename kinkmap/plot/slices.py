"""The slice of an N-D map a figure shows (:func:`select_2d`): the plot's dimensions,
selections inside the grid (the nearest grid value between grid points), each reduced
dimension marked with how its value was chosen; and the facet a figure spreads over
panels (:func:`check_facet`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .. import checks, variables
from ..grids import spacing
from .arguments import check_arguments, check_dim, check_facet_apart, check_int, not_a_dimension

MAX_FACETS = 16
"""The most panels :func:`facet_figure` draws in one figure."""

SLICE = "kinkmap_slice"   # attribute of a scalar coordinate: how a figure's slice chose it


def is_log_axis(name: str, values: np.ndarray) -> bool:
    """Whether a plot draws axis `name` on a log scale: eta always (concentrations span
    decades), other positive axes that span two decades or more with equal ratios."""
    values = np.asarray(values, dtype=float)
    if values.size < 2 or np.any(values <= 0):
        return False
    if name == "eta":
        return True
    if values.max() / values.min() < 100:
        return False
    # two values that far apart count as log spaced ("" is spacing's answer for them)
    return spacing(np.sort(values), rtol=1e-3) in ("log", "")


def _default_dims(dims: Sequence[str], x: str | None, y: str | None):
    """(x, y) with defaults filled in: D across, sigma1 or eta (else the innermost other
    dimension) up; None where `dims` has nothing left."""
    if x is None:
        rest = [d for d in dims if d != y]
        x = "D" if "D" in rest else (rest[-1] if rest else None)
    if y is None:
        rest = [d for d in dims if d != x]
        prefer = [d for d in ("sigma1", "eta") if d in rest]
        y = prefer[0] if prefer else (rest[-1] if rest else None)
    return x, y


def plot_dims(dims: Sequence[str], x: str | None, y: str | None) -> tuple[str, str | None]:
    """The plot's (x, y) among `dims` (y None for a 1-D map), defaults filled in; refused
    when a dimension is named that `dims` lacks, or `dims` has more than x and y."""
    dims = [str(d) for d in dims]
    for name, dim in (("x", x), ("y", y)):
        if dim is not None and dim not in dims:
            raise not_a_dimension(f"{name} dimension", dim, dims)
    if not dims:
        raise ValueError("the map has no dimension to plot (all parameters are scalars)")
    x, y = _default_dims(dims, x, y)
    if x is None:
        raise ValueError(f"x and y cannot both be {y!r}")
    if x == y:
        raise ValueError(f"x and y must differ, both are {x!r}")
    extra = [d for d in dims if d not in (x, y)]
    if extra:
        raise ValueError(f"the map has more dimensions than the plot: {', '.join(extra)} "
                         "besides x and y; select one value of each first (kinkmap plot "
                         "--sel DIM=VALUE or --facet DIM, or sel= / facet= / "
                         "kinkmap.plot.select_2d)")
    return x, y


def _grid_range(ds: xr.Dataset, dim: str) -> str:
    """``"[0, 0.02] 1/l$^2$ (3 values)"`` in plain text: a dimension's grid."""
    v = np.asarray(ds[dim].values, dtype=float)
    units = ds[dim].attrs.get("units")
    if units is None and dim in variables.COORDINATES:
        units = variables.get(dim).units
    units = "" if units in (None, "", "1") else f" {units}"
    return f"[{v.min():.6g}, {v.max():.6g}]{units} ({v.size} value{'s' * (v.size != 1)})"


def _nearest(ds: xr.Dataset, dim: str, value) -> tuple[int, bool]:
    """The index of `dim`'s grid value nearest `value` (in log space on an axis figures
    draw logarithmically, e.g. eta), and whether it is `value` itself (to a relative 1e-9
    of the grid's scale).

    Raises
    ------
    ValueError
        If `value` is not a finite number or lies outside the grid's range.
    """
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"selection {dim}={value!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"selection {dim}={value!r} is not a finite number")
    grid = np.asarray(ds[dim].values, dtype=float)
    lo, hi = float(grid.min()), float(grid.max())
    tol = 1e-9 * max(hi - lo, abs(lo), abs(hi), 1e-300)
    if not lo - tol <= value <= hi + tol:
        raise ValueError(f"selection {dim}={value:.6g} is outside the map's {dim} grid "
                         f"{_grid_range(ds, dim)}; choose a value in that range")
    if is_log_axis(dim, grid) and value > 0:     # nearest as the axis is drawn
        i = int(np.argmin(np.abs(np.log(grid) - math.log(value))))
    else:
        i = int(np.argmin(np.abs(grid - value)))
    return i, bool(abs(grid[i] - value) <= tol)


def mark_slice(ds: xr.Dataset, dim: str, index: int, size: int, how: str) -> xr.Dataset:
    """`ds` (already reduced at `dim`) with the scalar coordinate `dim` marked as a slice:
    ``how`` is "first", "selected", "nearest:<requested>" or "facet"."""
    coord = ds[dim].copy()
    coord.attrs = {**coord.attrs, SLICE: how, f"{SLICE}_index": int(index),
                   f"{SLICE}_size": int(size)}
    return ds.assign_coords({dim: coord})


@checks.checked
def select_2d(ds: xr.Dataset, *, x: str | None = None, y: str | None = None,
              sel: Mapping[str, float] | None = None,
              facet: str | None = None) -> tuple[xr.Dataset, dict]:
    """Reduce a map to the dimensions of a plot (x, y, and a facet's if given).

    Every dimension reduced is kept as a scalar coordinate that records how its value
    was chosen; the figures name each in their title, with its value and units.

    Parameters
    ----------
    ds : xarray.Dataset
    x, y : str, optional
        The plot's dimensions (default: D across, and sigma1 or eta, else another
        dimension, up).
    sel : mapping, optional
        Values of other dimensions to select. A value must lie within its dimension's
        grid (to 1e-9 of its scale); between two grid values the nearest one is used
        (by ratio on an axis drawn logarithmically, such as eta; the first of two equally
        near), and the title says so.
    facet : str, optional
        A dimension to keep besides x and y (one panel per value, see
        :func:`facet_figure`).

    Returns
    -------
    (xarray.Dataset, dict)
        The slice, and the values picked for dimensions neither selected nor kept (the
        first of each), so that a caller can say what it chose.

    Raises
    ------
    ValueError
        If a named dimension is not in the map, a selection is not a finite number or
        lies outside its grid, a dimension is both selected and plotted (x, y or facet).
    TypeError
        If `sel` is not a mapping.
    """
    check_arguments(ds, dims=(("x", x), ("y", y), ("facet", facet)), sel=sel)
    sel = dict(sel or {})
    for d in sel:
        check_dim(ds, d, "selection")
    for what, d in (("x dimension", x), ("y dimension", y), ("facet", facet)):
        if d is not None:
            check_dim(ds, d, what)
            if d in sel:
                raise ValueError(f"{d!r} is both selected (sel {d}={sel[d]!r}) and the "
                                 f"plot's {what}; drop one of them")
    check_facet_apart(facet, x, y)
    for d, value in sel.items():
        size = ds.sizes[d]
        i, exact = _nearest(ds, d, value)
        ds = mark_slice(ds.isel({d: i}), d, i, size,
                        "selected" if exact else f"nearest:{float(value)!r}")
    dims = [str(d) for d in ds.dims if d != facet]
    x, y = _default_dims(dims, x, y)
    picked = {}
    for d in dims:
        if d not in (x, y):
            picked[d] = float(ds[d].values[0])
            ds = mark_slice(ds.isel({d: 0}), d, 0, ds.sizes[d], "first")
    return ds, picked


def strict_slice(ds, x, y, sel, facet=None):
    """`ds` reduced by `sel` (the API's rule: every further dimension must be selected,
    besides x, y and the `facet` kept)."""
    if sel is None:
        return ds
    out, picked = select_2d(ds, x=x, y=y, sel=sel, facet=facet)
    if picked:
        besides = "the plot's" if facet is None else "the plot's and the facet's"
        raise ValueError(
            f"sel= must name every dimension besides {besides}: also "
            + ", ".join(f"{d} {_grid_range(ds, d)}" for d in picked))
    return out


@checks.checked
def check_facet(ds: xr.Dataset, facet, *, max_panels: int = MAX_FACETS) -> int:
    """Check that `facet` can be spread over the panels of one figure; returns its size.

    Raises
    ------
    ValueError
        If `facet` is not a dimension of `ds` or has more than `max_panels` values (the
        message says the limit and how to pick one slice instead).
    TypeError
        If `facet` is not a str.
    """
    check_int("max_panels", max_panels, 1)
    facet = check_dim(ds, facet, "facet")
    n = ds.sizes[facet]
    if n > max_panels:
        grid = np.asarray(ds[facet].values, float)
        raise ValueError(f"facet {facet} has {n} values, more than the {max_panels} "
                         f"panels one figure draws; choose one slice with --sel "
                         f"{facet}=VALUE (sel=), e.g. {facet}={grid[0]:.6g}, or thin the "
                         f"map first (ds.isel({facet}=slice(None, None, "
                         f"{math.ceil(n / max_panels)})))")
    return n
