"""Figures from kinkmap Datasets (matplotlib, object-oriented, no pyplot).

* :func:`phase_diagram` - regimes as a categorical map with a legend, the traced exact
  kink boundary solid and the EBM-predicted one dashed;
* :func:`map_plot` - any variable of a map (``s_kink``, ``omega``, ``r_kappa_max``,
  ``ebm_error``, flags ...) with the boundaries overlaid;
* :func:`facet_figure` - one panel per value of a third dimension, on one shared colour
  scale (also ``phase_diagram(..., facet=DIM)`` and ``map_plot(..., facet=DIM)``);
* :func:`select_2d` - the slice of an N-D map a figure shows; :func:`why_empty` - why a
  figure of a slice shows nothing (if it does not);
* :func:`seed_figure1`, :func:`seed_figure2` - the seed's Figures 1 and 2 from the data
  built by :func:`kinkmap.seed.seed_figure1_data` and
  :func:`kinkmap.seed.seed_figure2_data`;
* :func:`orbit_figure`, :func:`boundary_plot` - one point's kappa(s) and centreline, and
  a traced boundary; :func:`orbit_samples` - an arclength grid that resolves an orbit;
* :func:`save_figure` - atomic write of a figure to a file.

Figures are built on :class:`matplotlib.figure.Figure` directly, so nothing here selects
a backend or opens a window; files are rendered by Agg (PNG, also PDF/SVG by suffix).
Every function that draws into one set of axes takes ``ax=`` to draw into yours.

Regimes have the same colours in every figure (:data:`REGIME_COLORS`).

Honest figures
--------------
A figure shows what the data are, or refuses with a ``ValueError`` that says why:

* a slice of an N-D map names every fixed coordinate in its title, with its value, its
  units and how it was chosen (the first value by default, a selection, the grid value
  nearest to a selection between grid points, or a facet); a title of the caller's own
  replaces only the first line, the slice and parameters stay below it;
* every cell is drawn where its coordinate says: each axis in ascending order of its
  coordinate, whatever the map's order (descending, shuffled by ``isel``); a coordinate
  with NaN or repeated values is refused;
* an empty figure says why on its axes (no point at all, every point invalid, no value
  anywhere, with the variable's ``nan_reason`` and the points' regimes):
  :func:`why_empty` gives the same sentence;
* a selection outside the grid is refused (it names the dimension, the value and the
  grid's range); between grid points the nearest grid value is used and the title says
  which (:func:`select_2d`);
* values a colour scale cannot show (``<= 0`` on a log scale, ``+inf`` and ``-inf`` on
  any) are drawn in colours of their own and counted apart in the legend, never merged
  with "no value" (NaN); a log scale asked for data with no positive value is refused;
* a sampled curve (kappa(s), a centreline) is drawn as a line only when each period is
  resolved by at least :data:`MIN_SAMPLES_PER_PERIOD` samples; a grid of one-period
  windows (:func:`orbit_samples` for very long arclengths) is drawn as an envelope and
  says so; coarser samples are drawn as points, and a centreline from them is refused;
* an axis with one value is drawn as one narrow cell at its one tick (no invented range),
  a constant map gets a one-tick colour bar, an all-NaN map no colour bar; a boundary is
  listed in the legend only where it is drawn (otherwise the legend says why not).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import matplotlib
from matplotlib.cm import ScalarMappable
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize, to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator, NullLocator

from . import _codes, variables
from . import checks
from .checks import suggest
from .grids import spacing
from .estimate import PLOT_BYTES_PER_CELL, Estimate, estimate_figure
from .machine import available_memory
from .io import figure_format, figure_metadata, write_output
from .solvers import METHODS, orbit, reference_method

__all__ = [
    "REGIME_COLORS", "regime_colormap", "axis_label", "has_variable", "get_variable",
    "variable_names", "select_2d", "phase_diagram", "map_plot", "facet_figure", "why_empty",
    "check_facet", "seed_figure1", "seed_figure2", "orbit_figure", "orbit_samples", "boundary_plot",
    "save_figure", "MAX_FACETS", "MIN_SAMPLES_PER_PERIOD", "ORBIT_SAMPLES_PER_PERIOD",
    "ORBIT_MAX_SAMPLES",
]

REGIME_COLORS = {
    "oscillation": "#9ecae1",   # light blue
    "kink": "#f4a582",          # salmon
    "equilibrium": "#1b7837",   # green
    "separatrix": "#762a83",    # purple
    "unresolved": "#bababa",    # grey
    "invalid": "#404040",       # dark grey
}
"""Colour of each regime, used by every figure (keys: ``kinkmap._codes.REGIME_NAMES``)."""

NAN_COLOR = "#ececec"
METHOD_STYLES = {
    "exact": {"color": "black", "linestyle": "-", "linewidth": 2.6, "alpha": 0.45},
    "rk4": {"color": "#d6604d", "linestyle": "--", "linewidth": 1.3},
    "ebm": {"color": "#2166ac", "linestyle": ":", "linewidth": 1.8},
}
METHOD_LABELS = {"exact": "exact (energy quadrature)", "rk4": "RK4", "ebm": "EBM (Eq. 11)"}
BOUNDARY_STYLES = {
    "exact": {"color": "black", "linestyle": "-", "linewidth": 1.8},
    "ebm": {"color": "black", "linestyle": (0, (5, 3)), "linewidth": 1.5},
}
_FLAG_COLORS = ("#66c2a5", "#fc8d62", "#8da0cb", "#e78ac3", "#a6d854", "#ffd92f",
                "#e5c494", "#b3b3b3")

# computed by get_variable from a map's variables
_DERIVED = tuple(n for n, v in variables.VARIABLES.items() if v.kind == "derived")
_FIGSIZE = (7.5, 6.2)

MAX_FACETS = 16
"""The most panels :func:`facet_figure` draws in one figure."""

MIN_SAMPLES_PER_PERIOD = 16
"""Fewer samples per period and a sampled curve is not drawn as a line (see
:func:`orbit_figure`)."""

ORBIT_SAMPLES_PER_PERIOD = 64
"""Samples per period of the grids :func:`orbit_samples` makes."""

ORBIT_MAX_SAMPLES = 200_000
"""The most samples :func:`orbit_samples` puts on one grid."""

# colours for values a colour scale cannot show; the ones farthest from the colormap win
_SPECIAL_CANDIDATES = ("#e7298a", "#00d2ff", "#ff7f00", "#1f78b4", "#33a02c", "#e31a1c",
                       "#000000", "#a6761d")
_SLICE = "kinkmap_slice"   # attribute of a scalar coordinate: how a figure's slice chose it


# -- variables --------------------------------------------------------------------------

def _methods_of(ds: xr.Dataset) -> list[str]:
    """The map's methods, the reference (exact) first."""
    names = str(ds.attrs.get("methods", "")).split()
    ref = reference_method().name
    return [m for m in (ref, *names) if m in names or m == ref]


def _lookup(ds: xr.Dataset, name: str) -> str | None:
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
        return _lookup(ds, "kappa_max") is not None
    return _lookup(ds, name) is not None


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
        base = ds[_lookup(ds, "kappa_max")]
        r = ds["r"] if "r" in ds.coords else 1.0
        out = (base * r).rename("r_kappa_max")
        out.attrs = {**variables.attrs_for("r_kappa_max"),
                     "nan_reason": base.attrs.get("nan_reason", ""),
                     "method": base.attrs.get("method", "")}
        return out
    found = _lookup(ds, name)
    if found is None:
        valid = variable_names(ds)
        raise ValueError(f"the map has no variable {name!r}{suggest(name, valid)}; it has: "
                         f"{', '.join(valid)}")
    return ds[found]


# -- axes -------------------------------------------------------------------------------

def axis_label(name: str, da: xr.DataArray | None = None) -> str:
    """The axis label a figure gives coordinate `name`, with units (matplotlib mathtext,
    e.g. ``"salt concentration $\\eta$ (mol/L)"``; see :func:`kinkmap.variables.label`)."""
    return variables.label(name, da.attrs if da is not None else None)


def _value_label(da: xr.DataArray) -> str:
    """The colour-bar label of a variable, with units."""
    return variables.label(str(da.name), da.attrs)


def _units(name: str, attrs: Mapping | None = None) -> str:
    """The units a figure writes after a value of `name` (mathtext; "" if dimensionless or
    unknown), taken from the label the variable registry gives it."""
    text = variables.label(name, attrs)
    if not text.endswith(")") or " (" not in text:
        return ""
    units = text[text.rindex(" (") + 2:-1]
    return "" if units == "dimensionless" else units


def _number(value: float, other: float | None = None) -> str:
    """``%.4g`` of `value`, with more digits if needed to tell it from `other`."""
    for digits in (4, 6, 8, 10, 12, 17):
        text = f"{value:.{digits}g}"
        if other is None or text != f"{other:.{digits}g}":
            return text
    return text


def _value_text(name: str, value: float, attrs: Mapping | None = None,
                other: float | None = None) -> str:
    """``"$T$ = 290 K"``: a coordinate's symbol, value and units."""
    units = _units(name, attrs)
    return (f"{variables.short_label(name)} = {_number(value, other)}"
            + (f" {units}" if units else ""))


def _is_log_axis(name: str, values: np.ndarray) -> bool:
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


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around sorted or reversed centres (midpoints, in log space if log);
    at least two centres."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    e = np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))
    return np.exp(e) if log else e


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


def _plot_dims(dims: Sequence[str], x: str | None, y: str | None) -> tuple[str, str | None]:
    dims = [str(d) for d in dims]
    for name, dim in (("x", x), ("y", y)):
        if dim is not None and dim not in dims:
            raise ValueError(f"{name} dimension {dim!r} is not a dimension of the map"
                             f"{suggest(dim, dims)} (dimensions: {', '.join(dims) or 'none'})")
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


def _check_dim(ds: xr.Dataset, dim, what: str) -> str:
    dims = [str(d) for d in ds.dims]
    if not isinstance(dim, str):
        raise TypeError(f"{what} must be a dimension name (str), got {dim!r}")
    if dim not in dims:
        raise ValueError(f"{what} {dim!r} is not a dimension of the map{suggest(dim, dims)} "
                         f"(dimensions: {', '.join(dims) or 'none'})")
    return dim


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
    if _is_log_axis(dim, grid) and value > 0:     # nearest as the axis is drawn
        i = int(np.argmin(np.abs(np.log(grid) - math.log(value))))
    else:
        i = int(np.argmin(np.abs(grid - value)))
    return i, bool(abs(grid[i] - value) <= tol)


def _mark(ds: xr.Dataset, dim: str, index: int, size: int, how: str) -> xr.Dataset:
    """`ds` (already reduced at `dim`) with the scalar coordinate `dim` marked as a slice:
    ``how`` is "first", "selected", "nearest:<requested>" or "facet"."""
    coord = ds[dim].copy()
    coord.attrs = {**coord.attrs, _SLICE: how, f"{_SLICE}_index": int(index),
                   f"{_SLICE}_size": int(size)}
    return ds.assign_coords({dim: coord})



def _check_arguments(ds=None, *, var=None, dims=(), title=None, log=None, sel=None,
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
    _check_arguments(ds, dims=(("x", x), ("y", y), ("facet", facet)), sel=sel)
    sel = dict(sel or {})
    for d in sel:
        _check_dim(ds, d, "selection")
    for what, d in (("x dimension", x), ("y dimension", y), ("facet", facet)):
        if d is not None:
            _check_dim(ds, d, what)
            if d in sel:
                raise ValueError(f"{d!r} is both selected (sel {d}={sel[d]!r}) and the "
                                 f"plot's {what}; drop one of them")
    if facet is not None and facet in (x, y):
        raise ValueError(f"facet {facet!r} is also the plot's "
                         f"{'x' if facet == x else 'y'} dimension; facet over another one")
    for d, value in sel.items():
        size = ds.sizes[d]
        i, exact = _nearest(ds, d, value)
        ds = _mark(ds.isel({d: i}), d, i, size,
                   "selected" if exact else f"nearest:{float(value)!r}")
    dims = [str(d) for d in ds.dims if d != facet]
    x, y = _default_dims(dims, x, y)
    picked = {}
    for d in dims:
        if d not in (x, y):
            picked[d] = float(ds[d].values[0])
            ds = _mark(ds.isel({d: 0}), d, 0, ds.sizes[d], "first")
    return ds, picked


def _slice_coords(coords) -> dict:
    """The scalar coordinates of `coords` marked as a slice by :func:`select_2d`."""
    return {str(k): v for k, v in coords.items() if v.ndim == 0 and _SLICE in v.attrs}


def _slice_text(name: str, coord: xr.DataArray) -> str:
    """``"$T$ = 290 K (first of 3 values)"``: one fixed coordinate of a slice."""
    how = str(coord.attrs[_SLICE])
    i, n = int(coord.attrs[f"{_SLICE}_index"]), int(coord.attrs[f"{_SLICE}_size"])
    value = float(coord.values)
    if how.startswith("nearest:"):
        asked = float(how.split(":", 1)[1])
        return (f"{_value_text(name, value, coord.attrs, other=asked)} (grid value nearest "
                f"the selected {_number(asked, value)}; {i + 1} of {n})")
    if how == "first":
        return f"{_value_text(name, value, coord.attrs)} (first of {n} values)"
    return f"{_value_text(name, value, coord.attrs)} ({i + 1} of {n} values)"


def _params_text(values: Mapping, names: Sequence[str]) -> str:
    """``"c = 0.01, J = 0"``: the entries of `values` named in `names` that are numbers."""
    return ", ".join(f"{variables.short_label(k)} = {float(values[k]):.4g}" for k in names
                     if k in values and isinstance(values[k], (int, float, np.number)))


def _salt_note(attrs: Mapping, fixed: Mapping | None = None) -> str:
    """The salt law a map's eta axis goes through, as a title names it.

    A swept salt parameter's attribute is the law's unused base value: the law is named
    with the slice's value of it (`fixed`, the 0-d coordinates) instead."""
    from .salt import SaltLaw

    try:
        model = SaltLaw.from_attrs(attrs)
        swept = str(attrs.get("salt_swept_parameters", "")).split()
        values = {k: float(fixed[k]) for k in swept if fixed is not None and k in fixed}
        if values:
            model = model.with_parameters(**values)
    except ValueError:
        return "salt model Eq. 12, illustrative parameters"
    if model.illustrative:
        return "salt model Eq. 12, illustrative parameters"
    return "salt: " + model.label()


_PARAMS = ("c", "J", "r", "sigma1", "eta")


def _title_context(da: xr.DataArray, xname, yname, attrs: Mapping | None = None, *,
                   skip: Sequence[str] = ()) -> str:
    """A title's further lines: the slice (every coordinate a selection fixed, with its
    value and units), the scalar parameters, and the salt law (noting illustrative
    defaults) when an axis is eta. Coordinates in `skip` are left out."""
    marked = {k: v for k, v in _slice_coords(da.coords).items() if k not in skip}
    scalars = {str(k): v.values[()] for k, v in da.coords.items()
               if v.ndim == 0 and k not in marked and k not in skip}
    # a fixed coordinate that is no model parameter (e.g. one the caller selected)
    others = [f"{_value_text(k, float(v), da.coords[k].attrs)}" for k, v in scalars.items()
              if k not in _PARAMS and isinstance(v, (int, float, np.number))
              and np.isfinite(v)]
    lines = []
    if marked:
        lines.append("slice: " + ", ".join(_slice_text(k, v) for k, v in marked.items()))
    extra = ", ".join(p for p in (_params_text(scalars, _PARAMS), ", ".join(others)) if p)
    text = "".join(f"\n{line}" for line in lines) + (f"\n{extra}" if extra else "")
    if "eta" in (xname, yname):
        fixed = {str(k): v.values[()] for k, v in da.coords.items() if v.ndim == 0}
        note = _salt_note(attrs if attrs is not None else da.attrs, fixed)
        # a named law gets a line of its own; the default's note stays where it was
        text += ("; " if note.startswith("salt model Eq. 12, illustrative") and extra
                 else "\n") + note
    return text


def _titled(title: str | None, default: str, context: str) -> str:
    """The title a figure shows: its `default` or the caller's `title`, followed in
    either case by `context` (the lines of :func:`_title_context`: the slice, the
    parameters, the salt law), so that a title of one's own never hides which slice is
    drawn."""
    head = default if title is None else title
    return head + context if head else context.lstrip("\n")


# where sweep marks a point invalid (kinkmap._kernels._classify.in_domain)
_DOMAIN = "outside the model's domain r > 0, 0 < |D| < 1/r, J = 0 or J r^3 >= 1e-50, all finite"


def _regimes_of(ds: xr.Dataset, da: xr.DataArray) -> list[xr.DataArray]:
    """The regime variables that say why `da` has no value: its own method's (the
    reference's if it names none), and the reference's too for a comparison with it."""
    method = da.attrs.get("method") or variables.split_name(da.name)[1]
    base = variables.VARIABLES.get(variables.split_name(da.name)[0])
    names = [variables.variable_name("regime", method, single=False)] if method else []
    if not names or (base is not None and base.kind in ("comparison", "derived")):
        names.append(_lookup(ds, "regime"))
    out = []
    for name in dict.fromkeys(names):
        if name in ds.data_vars and set(ds[name].dims) == set(da.dims):
            out.append(ds[name])
    if not out and "regime" in ds.data_vars and set(ds["regime"].dims) == set(da.dims):
        out.append(ds["regime"])
    return out


def _regime_shares(regime: xr.DataArray) -> str:
    """``"regime_exact: kink 60%, oscillation 40%"``: the regimes of a map's points."""
    codes = np.asarray(regime.values).ravel()
    names = str(regime.attrs.get("flag_meanings", _codes.FLAG_MEANINGS)).split()
    counts = np.bincount(codes[(codes >= 0) & (codes < len(names))].astype(int),
                         minlength=len(names))
    parts = [f"{names[i]} {_percent(counts[i], codes.size)}"
             for i in np.argsort(-counts, kind="stable") if counts[i]]
    return f"{regime.name}: {', '.join(parts)}"


def _empty_text(ds: xr.Dataset, da: xr.DataArray, values) -> str | None:
    """Why a figure of `da` (a variable of the slice `ds`) shows nothing, or None if it
    shows something: no point at all (a dimension without values), every point
    invalid, or (a number) no point with a value, with the variable's ``nan_reason``
    and the regimes of its points."""
    values = np.asarray(values)
    if values.size == 0:
        none = [str(d) for d, n in da.sizes.items() if n == 0]
        return (f"no points to draw: {' and '.join(none)} "
                f"{'has' if len(none) == 1 else 'have'} no values (an empty selection)")
    regimes = _regimes_of(ds, da)
    if regimes and all(np.all(np.asarray(r.values) == _codes.INVALID) for r in regimes):
        return f"every point is invalid: {_DOMAIN}"
    if _categories(da) is not None or not np.all(np.isnan(values.astype(float))):
        return None
    reason = da.attrs.get("nan_reason") or "undefined"
    shares = "; ".join(_regime_shares(r) for r in regimes)
    return (f"no value at any of the {values.size:,} points: {reason}"
            + (f" ({shares})" if shares else ""))


def _say_empty(ax, text: str | None, width: int = 60) -> None:
    """Write `text` (why the axes show nothing) across the middle of `ax`."""
    import re
    import textwrap

    if text:
        # no line break inside "0 < |D| < 1/r" (non-breaking spaces while wrapping)
        kept = re.sub(r" ([<>]=?|=) ", "\xa0\\1\xa0", text)
        lines = textwrap.fill(kept, width).replace("\xa0", " ")
        ax.text(0.5, 0.5, lines, ha="center", va="center",
                transform=ax.transAxes, fontsize=10, color="0.15", zorder=10,
                bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9,
                      "edgecolor": "0.6"})


@checks.checked
def why_empty(ds: xr.Dataset, var: str = "regime", *, facet: str | None = None
              ) -> str | None:
    """Why a figure of `var` of the map (or slice) `ds` shows nothing, as the figure's
    own axes say it; None if it shows something.

    A figure is empty when the map has no point (a dimension without values, e.g. an
    empty ``sel``), when every point is invalid (outside the model's domain), or, for a
    number, when no point has a value (all NaN: the sentence gives the variable's
    ``nan_reason`` and the regimes of the points). With `facet`, each panel is judged
    on its own.

    Parameters
    ----------
    ds : xarray.Dataset
        The map or the slice drawn (e.g. from :func:`select_2d`).
    var : str, default "regime"
        As for :func:`map_plot`.
    facet : str, optional
        The dimension a :func:`facet_figure` spreads over panels.

    Returns
    -------
    str or None
        ``"the figure is empty: ..."``, ``"2 of 3 panels are empty: c = 0, 0.01: ..."``,
        or None.
    """
    _check_arguments(ds, var=var, dims=(("facet", facet),))
    if facet is None:
        da = get_variable(ds, var)
        reason = _empty_text(ds, da, da.values)
        return None if reason is None else f"the figure is empty: {reason}"
    facet = _check_dim(ds, facet, "facet")
    n = ds.sizes[facet]
    if n == 0:
        return (f"the figure is empty: no points to draw: {facet} has no values (an empty "
                "selection)")
    by_reason = {}
    for i in range(n):
        panel = ds.isel({facet: i})
        pda = get_variable(panel, var)
        reason = _empty_text(panel, pda, pda.values)
        if reason is not None:
            by_reason.setdefault(reason, []).append(_number(float(panel[facet].values)))
    empty = sum(map(len, by_reason.values()))
    if not empty:
        return None
    if empty == n and len(by_reason) == 1:
        return f"the figure is empty: {next(iter(by_reason))}"
    return (f"{empty} of {n} panels are empty: "
            + "; ".join(f"{facet} = {', '.join(at)}: {reason}"
                        for reason, at in by_reason.items()))


def _new_axes(ax, figsize=_FIGSIZE):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _ascending(da: xr.DataArray, dims) -> xr.DataArray:
    """`da` (a DataArray or Dataset) in ascending order of each dimension in `dims`, so
    that every cell is drawn where its coordinate says: cell edges are midpoints between
    neighbours, and a coordinate out of order (e.g. after ``isel`` with a list) would
    put cells between the wrong edges, over each other; a descending one (e.g. a file
    written with a reversed axis) is drawn ascending like any other.

    Raises
    ------
    ValueError
        If a coordinate of `dims` holds NaN or an infinity, or repeats a value (two
        cells cannot be drawn at one coordinate).
    """
    for d in dims:
        if d is None or d not in da.coords:
            continue
        v = np.asarray(da[d].values, dtype=float)
        bad = ~np.isfinite(v)
        if bad.any():
            raise ValueError(f"coordinate {d} has {int(bad.sum())} value(s) that are not "
                             f"finite ({', '.join(map(str, np.unique(v[bad])))}); a figure "
                             f"cannot place their cells: drop them first "
                             f"(ds.isel({d}=np.isfinite(ds.{d})))")
        order = np.argsort(v, kind="stable")
        ranked = v[order]
        if np.any(ranked[1:] == ranked[:-1]):
            twice = ranked[1:][ranked[1:] == ranked[:-1]][0]
            raise ValueError(f"coordinate {d} repeats the value {_number(float(twice))}; a "
                             f"figure cannot draw two cells at one coordinate: drop the "
                             f"repeats first (ds.drop_duplicates({d!r}))")
        if np.any(np.diff(order) != 1):
            da = da.isel({d: order})
    return da


def _grid(da: xr.DataArray, x, y):
    """(x name, y name or None, x values, y values, 2-D values in (y, x) order), each
    axis in ascending order of its coordinate (:func:`_ascending`)."""
    x, y = _plot_dims(da.dims, x, y)
    da = _ascending(da, (x, y))
    if y is None:
        values = np.asarray(da.transpose(x).values)[None, :]
        return x, None, np.asarray(da[x].values, float), None, values
    values = np.asarray(da.transpose(y, x).values)
    return x, y, np.asarray(da[x].values, float), np.asarray(da[y].values, float), values


@dataclasses.dataclass
class _Frame:
    """Where a map's cells go: edges, scales and limits of both axes."""

    xname: str
    yname: str | None
    xv: np.ndarray
    yv: np.ndarray | None
    xe: np.ndarray
    ye: np.ndarray
    xlog: bool
    ylog: bool
    xlim: tuple
    ylim: tuple
    rows: list | None = None

    @property
    def single(self) -> dict:
        """The axes ("x", "y") that have one value (drawn as one narrow cell)."""
        out = {}
        if self.xv.size == 1:
            out["x"] = float(self.xv[0])
        if self.yname is not None and self.yv.size == 1:
            out["y"] = float(self.yv[0])
        return out


def _axis_cells(name: str, v: np.ndarray):
    """(edges, log, limits) of one axis. One value gets a narrow cell in the middle of
    limits four times as wide: its position is its one tick, no range is implied. No
    value (an empty selection) gets no cell and no tick."""
    if v.size == 0:
        return np.array([0.0, 1.0]), False, (0.0, 1.0)
    if v.size == 1:
        c = float(v[0])
        w = 0.05 * abs(c) if c != 0 else 0.05
        return np.array([c - w, c + w]), False, (c - 4 * w, c + 4 * w)
    log = _is_log_axis(name, v)
    e = _edges(v, log)
    return e, log, (float(e.min()), float(e.max()))


def _frame(xname, yname, xv, yv, nrows: int = 1, rows=None) -> _Frame:
    xe, xlog, xlim = _axis_cells(xname, xv)
    if yname is None:
        ye, ylog, ylim = np.arange(nrows + 1.0), False, (0.0, float(nrows))
    else:
        ye, ylog, ylim = _axis_cells(yname, yv)
    return _Frame(xname, yname, xv, yv, xe, ye, xlog, ylog, xlim, ylim, rows)


def _cells(ax, frame: _Frame, values, **kw):
    """pcolormesh of `values` (rows along y) on the frame's cell edges."""
    if np.size(values) == 0:         # no point: one masked cell, hidden
        mesh = ax.pcolormesh(frame.xe, frame.ye, np.ma.masked_all((len(frame.ye) - 1,
                                                                  len(frame.xe) - 1)),
                             shading="flat", **kw)
        mesh.set_visible(False)
        return mesh
    return ax.pcolormesh(frame.xe, frame.ye, values, shading="flat", rasterized=True, **kw)


def _dress(ax, frame: _Frame, *, xlabel: bool = True, ylabel: bool = True) -> None:
    """Scales, limits, labels and ticks of a map's axes."""
    if frame.xlog:
        ax.set_xscale("log")
    if frame.ylog:
        ax.set_yscale("log")
    ax.set_xlim(*frame.xlim)
    ax.set_ylim(*frame.ylim)
    single = frame.single
    if xlabel:
        ax.set_xlabel(axis_label(frame.xname) + (" (one value)" if "x" in single else
                                                 " (no value)" if not frame.xv.size else ""))
    if not frame.xv.size:
        ax.set_xticks([])
    if "x" in single:
        ax.set_xticks([single["x"]], [_number(single["x"])])
        ax.xaxis.set_minor_locator(NullLocator())
    if frame.yname is None:
        ax.invert_yaxis()
        if frame.rows:
            ax.set_yticks(np.arange(len(frame.rows)) + 0.5, frame.rows)
        else:
            ax.set_yticks([])
    else:
        if ylabel:
            ax.set_ylabel(axis_label(frame.yname) + (" (one value)" if "y" in single else
                                                     " (no value)" if not frame.yv.size
                                                     else ""))
        if not frame.yv.size:
            ax.set_yticks([])
        if "y" in single:
            ax.set_yticks([single["y"]], [_number(single["y"])])
            ax.yaxis.set_minor_locator(NullLocator())


def _curve(ax, x, y, *, label=None, marker="o", hollow=False, **style) -> bool:
    """A line through (x, y), with a marker on every finite point that has no finite
    neighbour (a line alone would not show it). Returns whether such points exist."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    prev = np.concatenate(([False], ok[:-1]))
    nxt = np.concatenate((ok[1:], [False]))
    lone = ok & ~prev & ~nxt
    ax.plot(x, y, label=label, **style)
    if lone.any():
        keep = {k: v for k, v in style.items() if k in ("color", "alpha")}
        ax.plot(x[lone], y[lone], linestyle="none", marker=marker, markersize=6,
                markerfacecolor="none" if hollow else keep.get("color"), **keep)
    return bool(lone.any())


def _visible(x, y, xlim, ylim) -> bool:
    """Whether any finite point, or any segment between two finite points, of a curve
    meets the box xlim x ylim."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    (x0, x1), (y0, y1) = sorted(xlim), sorted(ylim)
    if np.any(ok & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)):
        return True
    seg = ok[1:] & ok[:-1]
    xa, xb, ya, yb = x[:-1], x[1:], y[:-1], y[1:]
    meets = (np.minimum(xa, xb) <= x1) & (np.maximum(xa, xb) >= x0) & \
        (np.minimum(ya, yb) <= y1) & (np.maximum(ya, yb) >= y0)
    return bool(np.any(seg & meets))


def _note_handle(text: str) -> Patch:
    """A legend entry that is only words."""
    return Patch(facecolor="none", edgecolor="none", label=text)


_BOUNDARY_KINDS = (("exact", "{along}_critical", "kink boundary, exact (traced)"),
                   ("ebm", "{along}_critical_ebm", r"kink boundary, EBM ($\omega^2 = 0$)"))
_BOUNDARY_MARKERS = {"exact": {"marker": "o"}, "ebm": {"marker": "s", "hollow": True}}


def _overlay_boundary(ax, boundary, frame: _Frame, da: xr.DataArray | None = None) -> list:
    """Draw the traced boundaries; returns legend handles: one per boundary drawn (inside
    the axes), or a note saying why a given boundary is not drawn."""
    if boundary is None or frame.yname is None or not frame.xv.size or not frame.yv.size:
        return []
    along = str(boundary.attrs.get("along", "sigma1"))
    xname, yname = frame.xname, frame.yname
    if {xname, yname} != {"D", along}:
        return []
    kinds = [(k, var.format(along=along), lab) for k, var, lab in _BOUNDARY_KINDS
             if var.format(along=along) in boundary]
    if not kinds:
        return []
    # a boundary traced at other parameters than the map's is not this map's
    if da is not None:
        for k in ("c", "J", "r"):
            if k in boundary.attrs and k in da.coords and da.coords[k].ndim == 0:
                mine, theirs = float(da.coords[k].values), float(boundary.attrs[k])
                if not math.isclose(mine, theirs, rel_tol=1e-9, abs_tol=1e-300):
                    return [_note_handle(
                        f"kink boundary not drawn: traced at {variables.short_label(k)} = "
                        f"{_number(theirs, mine)}, the map has {_number(mine, theirs)}")]
    along_axis = "y" if yname == along else "x"
    if along_axis in frame.single:
        return [_note_handle(f"kink boundary not drawn: the map has one "
                             f"{variables.short_label(along)} value")]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    order = np.argsort(np.asarray(boundary["D"].values, float), kind="stable")
    D = np.asarray(boundary["D"].values, float)[order]      # a line in order of D
    handles = []
    for kind, var, label in kinds:
        crit = np.asarray(boundary[var].values, float)[order]
        if ax.get_yscale() == "log" and yname == along or \
                ax.get_xscale() == "log" and xname == along:
            crit[~(crit > 0)] = np.nan
        px, py = (D, crit) if xname == "D" else (crit, D)
        short = label.replace("kink boundary, ", "")
        if not np.any(np.isfinite(crit)):
            handles.append(_note_handle(f"kink boundary ({short}): none found"))
            continue
        if not _visible(px, py, xlim, ylim):
            handles.append(_note_handle(f"kink boundary ({short}): outside the plotted "
                                        "range"))
            continue
        lone = _curve(ax, px, py, **_BOUNDARY_MARKERS[kind], **BOUNDARY_STYLES[kind])
        mark = {}
        if lone:
            mk = _BOUNDARY_MARKERS[kind]
            mark = {"marker": mk["marker"], "markersize": 6,
                    "markerfacecolor": "none" if mk.get("hollow") else
                    BOUNDARY_STYLES[kind]["color"]}
        handles.append(Line2D([], [], label=label, **BOUNDARY_STYLES[kind], **mark))
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return handles


def _legend(ax, handles, *, own: bool, fig=None):
    """Legend under the plot in our own figures, inside the axes in a caller's."""
    if not handles:
        return
    if not own:
        ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.85)
        return
    fig = fig if fig is not None else ax.figure
    ncols = 1 if any(len(h.get_label()) > 38 for h in handles) else 2
    fig.legend(handles=handles, loc="outside lower left", frameon=False, ncols=ncols,
               fontsize=9, handlelength=2.4, columnspacing=2.0)


# -- what a map's cells hold ------------------------------------------------------------

def _percent(n: int, total: int) -> str:
    return f"{100.0 * n / max(total, 1):.3g}%"


def _draw_categorical(ax, frame: _Frame, codes, names, colors):
    """Draw integer codes 0..n-1 with fixed colours; returns (mesh, count per code)."""
    n = len(names)
    cmap = ListedColormap(list(colors)[:n]).with_extremes(bad=NAN_COLOR)
    norm = BoundaryNorm(np.arange(-0.5, n + 0.5), n)
    codes = np.asarray(codes, dtype=float)
    mesh = _cells(ax, frame, np.ma.masked_invalid(codes), cmap=cmap, norm=norm)
    ok = np.isfinite(codes)
    counts = np.bincount(codes[ok].astype(int), minlength=n)[:n]
    return mesh, counts


def _category_handles(counts, names, colors, *, shares: bool = True) -> list:
    """Legend patches for the codes present, with their share of the finite cells."""
    total = int(np.sum(counts))
    handles = []
    for code in np.flatnonzero(counts):
        label = f"{names[code]} ({_percent(counts[code], total)})" if shares else names[code]
        handles.append(Patch(facecolor=colors[code], edgecolor="0.6", linewidth=0.5,
                             label=label))
    return handles


def regime_colormap() -> tuple[ListedColormap, BoundaryNorm]:
    """The categorical colormap and norm of regime codes 0..5 (:data:`REGIME_COLORS`)."""
    cmap = ListedColormap([REGIME_COLORS[n] for n in _codes.REGIME_NAMES], name="regimes")
    norm = BoundaryNorm(np.arange(-0.5, len(_codes.REGIME_NAMES) + 0.5),
                        len(_codes.REGIME_NAMES))
    return cmap, norm


def _flag_tables(da: xr.DataArray):
    values = np.atleast_1d(np.asarray(da.attrs["flag_values"])).astype(int)
    meanings = str(da.attrs["flag_meanings"]).split()
    if not np.array_equal(values, np.arange(len(values))):
        raise ValueError(f"{da.name!r}: flag_values must be 0..n-1 to plot, got "
                         f"{values.tolist()}")
    if variables.is_regime(da):
        colors = [REGIME_COLORS[n] for n in meanings]
    else:
        colors = [_FLAG_COLORS[i % len(_FLAG_COLORS)] for i in range(len(meanings))]
    return meanings, colors


def _categories(da: xr.DataArray):
    """(names, colours) of a regime, flag or bool variable; None for numbers."""
    if da.dtype == bool:
        base = variables.split_name(da.name)[0]
        names = [f"not {base}", base] if base == "kink" else ["false", "true"]
        # kink in its regime colour; "not kink" neutral (it is several regimes)
        colors = ["#f7f7f7", REGIME_COLORS["kink"]] if base == "kink" else \
            ["#f7f7f7", "#4d4d4d"]
        return names, colors
    if variables.is_flag(da):
        return _flag_tables(da)
    return None


def _method_text(da: xr.DataArray) -> str:
    m = da.attrs.get("method") or variables.split_name(da.name)[1]
    return f" ({m})" if m else ""


def _colormap(name):
    try:
        return matplotlib.colormaps[name]
    except KeyError:
        raise ValueError(f"unknown matplotlib colormap {name!r}") from None


def _special_colors(cmap) -> dict:
    """Colours for the values a scale cannot show, each as far as can be from the
    colormap's colours, the no-value grey and the others chosen."""
    taken = [np.asarray(c[:3]) for c in cmap(np.linspace(0.0, 1.0, 64))]
    taken.append(np.asarray(to_rgb(NAN_COLOR)))
    out = {}
    for key in ("nonpositive", "+inf", "-inf"):
        best = max((c for c in _SPECIAL_CANDIDATES if c not in out.values()),
                   key=lambda c: min(float(np.sum((np.asarray(to_rgb(c)) - t) ** 2))
                                     for t in taken))
        out[key] = best
        taken.append(np.asarray(to_rgb(best)))
    return out


@dataclasses.dataclass
class _Scale:
    """A numeric colour scale: its norm and colormap, and how it treats what it cannot
    show (``log``: values <= 0 apart; always: +inf and -inf apart)."""

    norm: Normalize | None      # None: no finite value to scale (an all-NaN map)
    cmap: object
    log: bool
    constant: float | None      # the one value of a constant map
    specials: dict              # colour of "nonpositive", "+inf", "-inf"
    zero_only: bool = False     # log scale: the values it cannot show are all 0


def _numeric_scale(values, name: str, *, log=None, cmap=None, var=None) -> _Scale:
    """The colour scale of numeric `values` (all panels of a figure).

    Raises
    ------
    ValueError
        If a log scale is asked for (``log=True``) and no finite value is > 0.
    """
    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values)]
    if log is None:
        log = (var == "ebm_error" and np.any(finite > 0)) or (
            finite.size > 0 and finite.min() > 0 and finite.max() / finite.min() > 100)
    elif log and finite.size and not np.any(finite > 0):
        raise ValueError(f"cannot draw {name} on a log colour scale: none of its "
                         f"{finite.size} finite values is > 0 (they lie in "
                         f"[{finite.min():.6g}, {finite.max():.6g}]); use a linear scale "
                         "(log=False, kinkmap plot --linear)")
    colormap = _colormap(cmap or ("magma" if var == "ebm_error" else "viridis")
                         ).with_extremes(bad=NAN_COLOR)
    shown = finite[finite > 0] if log else finite
    norm, constant = None, None
    if shown.size:
        lo, hi = float(shown.min()), float(shown.max())
        if lo == hi:
            constant = lo
            norm = LogNorm(lo / 1.5, lo * 1.5) if log else \
                Normalize(lo - (0.05 * abs(lo) or 0.05), hi + (0.05 * abs(hi) or 0.05))
        else:
            norm = LogNorm(lo, hi) if log else Normalize(lo, hi)
    zero_only = bool(log and not np.any(finite < 0))
    return _Scale(norm, colormap, bool(log), constant, _special_colors(colormap), zero_only)


def _special_masks(values, scale: _Scale) -> dict:
    """Masks of the cells a scale cannot show, by kind (NaN under "nan")."""
    out = {"nan": np.isnan(values), "+inf": values == np.inf, "-inf": values == -np.inf}
    if scale.log:
        out["nonpositive"] = np.isfinite(values) & (values <= 0)
    return out


def _draw_numeric(ax, frame: _Frame, values, scale: _Scale):
    """Draw numbers on `scale`; values it cannot show drawn in their own colours.

    Returns (mesh of the scaled values, {kind: count} of the cells it cannot show).
    Each layer's ``get_label()`` says what it holds ("values", "nonpositive", "+inf",
    "-inf")."""
    values = np.asarray(values, dtype=float)
    masks = _special_masks(values, scale)
    hidden = np.zeros(values.shape, bool)
    for m in masks.values():
        hidden |= m
    norm = scale.norm if scale.norm is not None else Normalize(0.0, 1.0)
    mesh = _cells(ax, frame, np.ma.masked_where(hidden, values), cmap=scale.cmap, norm=norm)
    mesh.set_label("values")
    for kind in ("nonpositive", "+inf", "-inf"):
        mask = masks.get(kind)
        if mask is not None and mask.any():
            # one colour for its cells (a placeholder value: pcolormesh hides infinities)
            layer = _cells(ax, frame, np.ma.masked_where(~mask, np.full(values.shape, 0.5)),
                           cmap=ListedColormap([scale.specials[kind]]),
                           norm=Normalize(0.0, 1.0))
            layer.set_label(kind)
    return mesh, {k: int(np.count_nonzero(m)) for k, m in masks.items()}


def _numeric_handles(counts: Mapping, total: int, scale: _Scale, da: xr.DataArray,
                     drawn: int) -> list:
    """Legend entries of a numeric map: what has no value (NaN) and, counted apart,
    what the scale cannot show; a constant map's one value."""
    handles = []
    if counts.get("nan"):
        reason = da.attrs.get("nan_reason") or "undefined"
        handles.append(Patch(facecolor=NAN_COLOR, edgecolor="0.6",
                             label=f"no value ({_percent(counts['nan'], total)}): {reason}"))
    n = counts.get("nonpositive", 0)
    if n:
        what = "= 0" if scale.zero_only else "<= 0"
        handles.append(Patch(facecolor=scale.specials["nonpositive"], edgecolor="0.6",
                             label=f"{n} values {what} ({_percent(n, total)}): a log "
                                   "scale cannot show them"))
    for kind in ("+inf", "-inf"):
        if counts.get(kind):
            handles.append(Patch(facecolor=scale.specials[kind], edgecolor="0.6",
                                 label=f"{counts[kind]} values {kind} "
                                       f"({_percent(counts[kind], total)})"))
    if scale.constant is not None and drawn:
        handles.append(_note_handle(f"constant: all {drawn} drawn values are "
                                    f"{_number(scale.constant)}"))
    return handles


def _colorbar(fig, mappable, scale: _Scale, da: xr.DataArray, ax):
    """The colour bar of a numeric map (none when nothing has a value); a constant map's
    has one tick, its value."""
    if scale.norm is None:
        return None
    cbar = fig.colorbar(mappable, ax=ax, location="right", pad=0.02, shrink=0.9)
    cbar.set_label(_value_label(da))
    if scale.constant is not None:
        cbar.set_ticks([scale.constant], labels=[_number(scale.constant)])
        cbar.ax.yaxis.set_minor_locator(NullLocator())
    return cbar


def _field(da: xr.DataArray, values, *, log, cmap, var):
    """(categories or None, scale or None) of a variable from all the values drawn."""
    cats = _categories(da)
    if cats is not None:
        return cats, None
    return None, _numeric_scale(values, str(da.name), log=log, cmap=cmap, var=var)


# -- maps -------------------------------------------------------------------------------

def _strict_slice(ds, x, y, sel, facet=None):
    """`ds` reduced by `sel` (the API's rule: every further dimension must be selected)."""
    if sel is None:
        return ds
    out, picked = select_2d(ds, x=x, y=y, sel=sel, facet=facet)
    if picked:
        raise ValueError(
            "sel= must name every dimension besides the plot's: also "
            + ", ".join(f"{d} {_grid_range(ds, d)}" for d in picked))
    return out


@checks.checked
def phase_diagram(ds: xr.Dataset, var: str = "regime", *, x: str | None = None,
                  y: str | None = None, boundary=None, ax=None,
                  title: str | None = None, sel: Mapping | None = None,
                  facet: str | None = None) -> Figure:
    """Kink phase diagram: regimes as a categorical map, the kink boundaries overlaid.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map with at most two dimensions besides those `sel` fixes and `facet`
        spreads over panels (see :func:`select_2d`).
    var : str, default "regime"
        The regime variable (``regime`` resolves to ``regime_exact`` in a multi-method
        map; ``regime_ebm`` shows what the EBM says).
    x, y : str, optional
        Dimensions across and up (default D across, sigma1 or eta up).
    boundary : xarray.Dataset or callable, optional
        From :func:`kinkmap.boundary` (or :func:`kinkmap.scene.map_boundary`): the exact
        boundary is drawn solid, the EBM's dashed, where the plot's axes are D and the
        boundary's ``along`` variable and it was traced at the map's c, J and r. With
        `facet`, also a function of a panel's slice returning its boundary.
    ax : matplotlib Axes, optional
        Draw here instead of a new figure (not with `facet`).
    title : str, optional
    sel : mapping, optional
        The value of every further dimension (:func:`select_2d`'s rules: inside the
        grid, nearest grid value between grid points; the title names each).
    facet : str, optional
        One panel per value of this dimension (:func:`facet_figure`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If `var` is no regime variable, the map has dimensions left over, or a
        selection or facet is refused (see :func:`select_2d`, :func:`facet_figure`).
    """
    _check_arguments(ds, var=var, dims=(("x", x), ("y", y), ("facet", facet)),
                     title=title, sel=sel)
    _check_boundary(boundary)
    if facet is not None:
        if ax is not None:
            raise ValueError("facet= draws a figure of its own; it does not take ax=")
        da = get_variable(ds, var)
        if not variables.is_regime(da):
            raise ValueError(f"{da.name!r} is not a regime variable; use map_plot for it")
        return facet_figure(ds, var, facet=facet, x=x, y=y, sel=sel, boundary=boundary,
                            title=title)
    ds = _strict_slice(ds, x, y, sel)
    da = get_variable(ds, var)
    if not variables.is_regime(da):
        raise ValueError(f"{da.name!r} is not a regime variable; use map_plot for it")
    xname, yname, xv, yv, codes = _grid(da, x, y)
    rows = None
    if yname is None:   # a 1-D map: one strip per method (all of them for "regime")
        group = [da] if var != "regime" else \
            [v for v in ds.data_vars.values() if variables.is_regime(v) and v.dims == da.dims]
        codes = np.stack([np.asarray(_ascending(v, (xname,)).transpose(xname).values)
                          for v in group])
        rows = [_method_text(v).strip(" ()") or str(v.name) for v in group]
    own = ax is None
    fig, ax = _new_axes(ax, figsize=_FIGSIZE if rows is None else
                        (_FIGSIZE[0], 2.2 + 0.45 * len(rows)))
    frame = _frame(xname, yname, xv, yv, nrows=codes.shape[0], rows=rows)
    names, colors = _flag_tables(da)
    _, counts = _draw_categorical(ax, frame, codes, names, colors)
    _dress(ax, frame)
    handles = _category_handles(counts, names, colors, shares=not (rows and len(rows) > 1))
    handles += _overlay_boundary(ax, _resolve_boundary(boundary, ds), frame, da)
    _legend(ax, handles, own=own)
    _say_empty(ax, _empty_text(ds, da, codes))
    default = f"{variables.title('regime')}{_method_text(da) if rows is None else ''}"
    ax.set_title(_titled(title, default, _title_context(da, xname, yname, ds.attrs)),
                 fontsize=11)
    return fig


def _check_boundary(boundary):
    """`boundary` if it is a Dataset, a function of a map, or None."""
    if boundary is None or isinstance(boundary, xr.Dataset) or callable(boundary):
        return boundary
    raise TypeError(f"boundary must be an xarray.Dataset, a function of a map, or None; "
                    f"got {type(boundary).__name__}")


def _resolve_boundary(boundary, ds):
    """A boundary Dataset for the map (slice) `ds`: `boundary` itself, or its value for
    `ds` when it is a function of the slice."""
    if boundary is None or isinstance(boundary, xr.Dataset):
        return boundary
    return _check_boundary(boundary)(ds)


@checks.checked
def map_plot(ds: xr.Dataset, var: str, *, x: str | None = None, y: str | None = None,
             boundary=None, log: bool | None = None, ax=None, title: str | None = None,
             cmap: str | None = None, sel: Mapping | None = None,
             facet: str | None = None) -> Figure:
    """A map of any variable: a colour scale for numbers, categories for flags.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map with at most two dimensions besides those `sel` fixes and `facet`
        spreads over panels (see :func:`select_2d`).
    var : str
        A variable name as accepted by :func:`get_variable` (``s_kink``, ``omega``,
        ``r_kappa_max``, ``ebm_error``, ``kink_exact``, ``ebm_status_ebm`` ...).
    x, y : str, optional
        Dimensions across and up.
    boundary : xarray.Dataset or callable, optional
        Traced boundaries to overlay (as in :func:`phase_diagram`).
    log : bool, optional
        Log colour scale; default: for positive data spanning more than 2 decades, and
        always for ``ebm_error`` (when any value is > 0). ``log=True`` for data without
        a positive value is refused.
    ax : matplotlib Axes, optional
    title : str, optional
    cmap : str, optional
        Matplotlib colormap name (default viridis; magma for ``ebm_error``).
    sel : mapping, optional
        The value of every further dimension (see :func:`phase_diagram`).
    facet : str, optional
        One panel per value of this dimension (:func:`facet_figure`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If the map has no such variable or dimensions left over, a selection or facet is
        refused, or ``log=True`` finds no positive value.

    Notes
    -----
    NaN points are drawn light grey; the legend says why they have no value (the
    variable's ``nan_reason``). Values the scale cannot show (``<= 0`` on a log scale,
    ``+inf``, ``-inf``) are drawn in colours of their own and counted apart. A constant
    map's colour bar has one tick, an all-NaN map has none.
    """
    _check_arguments(ds, var=var, title=title, log=log, sel=sel,
                     dims=(("x", x), ("y", y), ("facet", facet), ("cmap", cmap)))
    _check_boundary(boundary)
    if facet is not None:
        if ax is not None:
            raise ValueError("facet= draws a figure of its own; it does not take ax=")
        return facet_figure(ds, var, facet=facet, x=x, y=y, sel=sel, boundary=boundary,
                            log=log, title=title, cmap=cmap)
    ds = _strict_slice(ds, x, y, sel)
    da = get_variable(ds, var)
    if variables.is_regime(da):
        return phase_diagram(ds, str(da.name), x=x, y=y, boundary=boundary, ax=ax,
                             title=title)
    own = ax is None
    xname, yname, xv, yv, values = _grid(da, x, y)
    fig, ax = _new_axes(ax, figsize=_FIGSIZE if yname is not None else (_FIGSIZE[0], 3.0))
    frame = _frame(xname, yname, xv, yv)
    cats, scale = _field(da, values, log=log, cmap=cmap, var=var)
    if cats is not None:
        names, colors = cats
        _, counts = _draw_categorical(ax, frame, values.astype(float), names, colors)
        handles = _category_handles(counts, names, colors)
    else:
        values = values.astype(float)
        mesh, counts = _draw_numeric(ax, frame, values, scale)
        _colorbar(fig, mesh, scale, da, ax)
        drawn = values.size - sum(counts.values())
        handles = _numeric_handles(counts, values.size, scale, da, drawn)
    _dress(ax, frame)
    handles += _overlay_boundary(ax, _resolve_boundary(boundary, ds), frame, da)
    _legend(ax, handles, own=own)
    _say_empty(ax, _empty_text(ds, da, values))
    ax.set_title(_titled(title, _map_title(da), _title_context(da, xname, yname, ds.attrs)),
                 fontsize=11)
    return fig


def _map_title(da: xr.DataArray) -> str:
    title = variables.title(str(da.name), da.attrs)
    base = variables.VARIABLES.get(variables.split_name(da.name)[0])
    if base is None or "method" not in base.attrs:   # ebm_error's title names EBM
        title += _method_text(da)
    return title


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
    if not isinstance(max_panels, (int, np.integer)) or isinstance(max_panels, bool) \
            or max_panels < 1:
        raise ValueError(f"max_panels must be an int >= 1, got {max_panels!r}")
    facet = _check_dim(ds, facet, "facet")
    n = ds.sizes[facet]
    if n > max_panels:
        grid = np.asarray(ds[facet].values, float)
        raise ValueError(f"facet {facet} has {n} values, more than the {max_panels} "
                         f"panels one figure draws; choose one slice with --sel "
                         f"{facet}=VALUE (sel=), e.g. {facet}={grid[0]:.6g}, or thin the "
                         f"map first (ds.isel({facet}=slice(None, None, "
                         f"{math.ceil(n / max_panels)})))")
    return n


@checks.checked
def facet_figure(ds: xr.Dataset, var: str = "regime", *, facet: str, x: str | None = None,
                 y: str | None = None, sel: Mapping | None = None, boundary=None,
                 log: bool | None = None, title: str | None = None, cmap: str | None = None,
                 max_panels: int = MAX_FACETS) -> Figure:
    """One panel per value of dimension `facet`, on one shared colour scale.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map: its x, y and `facet` dimensions, and any others fixed by `sel`
        (or reduced first by :func:`select_2d`, whose choices the title names).
    var : str, default "regime"
        As for :func:`map_plot` (regimes give a phase diagram per panel).
    facet : str
        The dimension spread over panels, each titled with its value and units.
    x, y : str, optional
        Dimensions across and up, in every panel.
    sel : mapping, optional
        The value of every dimension besides x, y and `facet` (:func:`select_2d`).
    boundary : xarray.Dataset or callable, optional
        A boundary with a `facet` dimension (each panel draws its own value's), one
        without it (drawn where it was traced at the panel's c, J and r), or a function
        of a panel's slice returning its boundary (e.g.
        :func:`kinkmap.scene.map_boundary`).
    log, cmap : optional
        The shared colour scale (as for :func:`map_plot`), made from every panel's
        values.
    title : str, optional
        The figure's title (default: the variable, its slice and parameters).
    max_panels : int
        The most panels drawn (default :data:`MAX_FACETS`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If `facet` is not a dimension, is x or y or selected, has more than
        `max_panels` values, or dimensions are left over.
    """
    _check_arguments(ds, var=var, title=title, log=log, sel=sel,
                     dims=(("facet", facet), ("x", x), ("y", y), ("cmap", cmap)))
    n = check_facet(ds, facet, max_panels=max_panels)
    _check_boundary(boundary)
    if sel is not None:
        whole = ds
        ds, picked = select_2d(ds, x=x, y=y, sel=sel, facet=facet)
        if picked:
            raise ValueError(
                "sel= must name every dimension besides the plot's and the facet's: also "
                + ", ".join(f"{d} {_grid_range(whole, d)}" for d in picked))
    elif facet in (x, y):
        raise ValueError(f"facet {facet!r} is also the plot's "
                         f"{'x' if facet == x else 'y'} dimension; facet over another one")
    da = get_variable(ds, var)
    rest = [str(d) for d in da.dims if d != facet]
    xname, yname = _plot_dims(rest, x, y)
    what = (variables.title("regime") + _method_text(da)) if variables.is_regime(da) \
        else _map_title(da)
    title = _titled(title, f"{what}: one panel per {variables.short_label(facet)}",
                    _title_context(da, xname, yname, ds.attrs, skip=(facet,)))
    if n == 0:                        # an empty selection: one panel that says so
        fig = Figure(figsize=_FIGSIZE, layout="constrained")
        _refuse_panel(fig.add_subplot(), _empty_text(ds, da, da.values))
        fig.suptitle(title, fontsize=11)
        return fig
    ds = _ascending(ds, (facet,))     # panels in ascending order of the facet
    panels = [_mark(ds.isel({facet: i}), facet, i, n, "facet") for i in range(n)]
    grids = [_grid(get_variable(p, var), xname, yname) for p in panels]
    every = np.stack([g[4] for g in grids])
    cats, scale = _field(da, every, log=log, cmap=cmap, var=var)
    ncols = math.ceil(math.sqrt(n))
    nrows = math.ceil(n / ncols)
    # a panel of a 1-D slice is one strip of cells: a short panel, no invented height
    fig = Figure(figsize=(1.0 + 3.9 * ncols, 1.9 + (3.3 if yname else 1.3) * nrows),
                 layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False)
    totals = None
    handles_by_label = {}
    mesh = None
    for i, (panel, (_, _, xv, yv, values)) in enumerate(zip(panels, grids)):
        ax = axes[i // ncols][i % ncols]
        frame = _frame(xname, yname, xv, yv, nrows=values.shape[0])
        if cats is not None:
            _, counts = _draw_categorical(ax, frame, values.astype(float), *cats)
        else:
            mesh, counts = _draw_numeric(ax, frame, values.astype(float), scale)
            counts = {**counts, "drawn": values.size - sum(counts.values())}
        totals = counts if totals is None else (
            totals + counts if cats is not None else
            {k: totals.get(k, 0) + v for k, v in counts.items()})
        bottom = i + ncols >= n            # no panel below it
        _dress(ax, frame, xlabel=bottom, ylabel=i % ncols == 0)
        if bottom:
            ax.xaxis.set_tick_params(labelbottom=True)
        pda = get_variable(panel, var)
        # a strip has no boundary to draw: no boundary traced for it either
        bnd = _panel_boundary(boundary, panel, facet) if yname is not None else None
        for h in _overlay_boundary(ax, bnd, frame, pda):
            handles_by_label.setdefault(h.get_label(), h)
        _say_empty(ax, _empty_text(panel, pda, values), width=40)
        ax.set_title(_value_text(facet, float(panel[facet].values), panel[facet].attrs),
                     fontsize=10)
    for j in range(n, nrows * ncols):
        axes[j // ncols][j % ncols].remove()
    if cats is not None:
        handles = _category_handles(totals, *cats)
    else:
        drawn = totals.pop("drawn")
        handles = _numeric_handles(totals, every.size, scale, da, drawn)
        if scale.norm is not None:
            _colorbar(fig, ScalarMappable(norm=scale.norm, cmap=scale.cmap), scale, da,
                      axes.ravel()[:n].tolist())
    handles += list(handles_by_label.values())
    _legend(axes[0][0], handles, own=True, fig=fig)
    fig.suptitle(title, fontsize=11)
    return fig


def _panel_boundary(boundary, panel: xr.Dataset, facet: str):
    """The boundary of one facet panel (None if `boundary` has no value there)."""
    if isinstance(boundary, xr.Dataset) and facet in boundary.dims:
        value = float(panel[facet].values)
        grid = np.asarray(boundary[facet].values, float)
        i = int(np.argmin(np.abs(grid - value)))
        if not math.isclose(grid[i], value, rel_tol=1e-9, abs_tol=1e-300):
            return None
        return boundary.isel({facet: i})
    return _resolve_boundary(boundary, panel)


# -- sampled curves ---------------------------------------------------------------------

def _period_of(attrs: Mapping, method: str | None = None,
               options: Mapping | None = None) -> float | None:
    """The period of the orbit from rest at ``attrs``' D, sigma1, c, J, r by `method`
    (with `options`); None if it does not oscillate or the attributes do not say."""
    try:
        D, sigma1 = float(attrs["D"]), float(attrs["sigma1"])
        c, J, r = (float(attrs.get(k, d)) for k, d in (("c", 0.0), ("J", 0.0), ("r", 1.0)))
    except (KeyError, TypeError, ValueError):
        return None
    method = method if method in METHODS else reference_method().name
    try:
        res = orbit(D, sigma1, c=c, J=J, r=r, method=method, **dict(options or {}))
    except (TypeError, ValueError):
        return None
    period = float(res.period)
    if res.regime == "oscillation" and math.isfinite(period) and period > 0:
        return period
    return None


def _trajectory_period(traj: xr.Dataset) -> float | None:
    """The period of a :func:`kinkmap.trajectory` Dataset's own method and options."""
    a = traj.attrs
    method = str(a.get("method", ""))
    if method not in METHODS:
        return _period_of(a)
    opts = {k: a[f"option_{k}"] for k in METHODS[method].options if f"option_{k}" in a}
    return _period_of(a, method, opts)


@dataclasses.dataclass
class _Sampling:
    """How a sampled curve may be drawn: ``"curve"`` (every period resolved),
    ``"envelope"`` (separate windows of at least one resolved period each) or
    ``"samples"`` (too coarse for a curve)."""

    mode: str
    period: float | None
    per_period: float          # samples per period at the coarsest step within a run
    runs: list                 # (start, stop) index ranges of contiguous samples


def _sampling(s, period: float | None) -> _Sampling:
    """How the samples at arclengths `s` of an orbit with `period` may be drawn."""
    s = np.asarray(s, dtype=float)
    if period is None or s.size < 2:
        return _Sampling("curve", period, math.inf, [(0, s.size)])
    steps = np.diff(s)
    breaks = np.flatnonzero(steps > period / MIN_SAMPLES_PER_PERIOD * (1 + 1e-9))
    starts = np.concatenate(([0], breaks + 1))
    stops = np.concatenate((breaks + 1, [s.size]))
    runs = list(zip(starts.tolist(), stops.tolist()))
    inner = np.delete(steps, breaks)
    coarsest = float(inner.max()) if inner.size else float(steps.max())
    per = period / coarsest if coarsest > 0 else math.inf
    if len(runs) == 1:
        return _Sampling("curve", period, per, runs)
    spans = s[stops - 1] - s[starts]
    if np.all(spans >= period * (1 - 1e-9)):
        return _Sampling("envelope", period, per, runs)
    return _Sampling("samples", period, period / float(steps.max()), runs)


def _sampled(ax, s, y, sampling: _Sampling, *, label: str | None, style: Mapping,
             name: str = "") -> str | None:
    """Draw the samples y(s) as `sampling` allows; returns a sentence saying how, or
    None for a plain curve.

    A curve is a line; an envelope is the band from the least to the greatest value in
    each window (its two edges drawn through the windows' centres); samples too coarse
    for a curve are drawn as points. The legend label gets "(envelope)" or "(points
    only)"."""
    s, y = np.asarray(s, float), np.asarray(y, float)
    color = style.get("color")
    if sampling.mode == "curve":
        ax.plot(s, y, label=label, **style)
        return None
    who = f"{name}: " if name else ""
    if sampling.mode == "envelope":
        centre, lo, hi = [], [], []
        for a, b in sampling.runs:
            part = y[a:b][np.isfinite(y[a:b])]
            if part.size:
                centre.append(0.5 * (s[a] + s[b - 1]))
                lo.append(part.min())
                hi.append(part.max())
        # the band's two edges, in the curve's own style (so methods stay apart)
        ax.plot(centre, hi, label=f"{label} (envelope)" if label else None, **style)
        ax.plot(centre, lo, **style)
        total = (np.nanmax(s) - np.nanmin(s)) / sampling.period
        return (f"{who}envelope: least to greatest value over one period in each of "
                f"{len(sampling.runs)} windows ({total:.4g} periods, too many to draw "
                "one by one)")
    ax.plot(s, y, linestyle="none", marker=".", markersize=3, color=color,
            label=f"{label} (points only)" if label else None)
    return (f"{who}{sampling.per_period:.2g} samples per period of {sampling.period:.4g} l, "
            f"too few for a curve (>= {MIN_SAMPLES_PER_PERIOD}): drawn as points")


def _grouped(notes: Sequence[str]) -> list[str]:
    """``["exact: X", "rk4: X"]`` -> ``["exact, rk4: X"]`` (notes that say the same)."""
    by_text = {}
    for note in notes:
        who, sep, text = note.partition(": ")
        if not sep:
            who, text = "", note
        by_text.setdefault(text, []).append(who)
    return [f"{', '.join(w for w in who if w)}: {text}" if any(who) else text
            for text, who in by_text.items()]


def _stops_early(traj: xr.Dataset) -> str | None:
    """A note when a trajectory has no value over the end of its arclength though it
    does not kink (the method stopped there)."""
    s, k = np.asarray(traj["s"].values, float), np.asarray(traj["kappa"].values, float)
    ok = np.isfinite(k)
    if not ok.any() or ok[-1] or traj.attrs.get("regime") == "kink":
        return None
    last = float(s[ok][-1])
    return f"{traj.attrs.get('method', 'curve')}: no value beyond s = {last:.4g} l"


@checks.checked
def orbit_samples(length: float, period=None, *, per_period: int = ORBIT_SAMPLES_PER_PERIOD,
                  max_samples: int = ORBIT_MAX_SAMPLES, min_samples: int = 2001
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Arclength grids that resolve an orbit over `length`: one for kappa(s), one for
    the centreline.

    Parameters
    ----------
    length : float
        The arclength to show (l), e.g. :func:`kinkmap.seed.shown_length`.
    period : float or sequence of float, optional
        The orbit's period by each method drawn (l); None for an orbit without one
        (a kink, an equilibrium): then `min_samples` points.
    per_period : int
        Samples per shortest period (at least :data:`MIN_SAMPLES_PER_PERIOD`).
    max_samples : int
        The most samples on either grid.
    min_samples : int
        The fewest samples of the kappa(s) grid.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``s`` for kappa(s): uniform over [0, length] with `per_period` samples per
        shortest period if that fits in `max_samples`; otherwise windows of one longest
        period each, sampled as finely, spread evenly over [0, length] (as many as fit),
        which :func:`orbit_figure` draws as an envelope and says so. ``s`` for the
        centreline: uniform over [0, length], or over the first part of it that fits in
        `max_samples` at that resolution (:func:`orbit_figure` names the part).

    Raises
    ------
    ValueError
        If `length` or a period is not a finite number > 0, or the counts are too small.
    """
    for name, value, low in (("per_period", per_period, MIN_SAMPLES_PER_PERIOD),
                             ("min_samples", min_samples, 2),
                             ("max_samples", max_samples, 4 * per_period
                              if isinstance(per_period, int) else 2)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
    length = float(length)
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a finite number > 0, got {length!r}")
    if period is None:
        s = np.linspace(0.0, length, int(min_samples))
        return s, s
    periods = np.atleast_1d(np.asarray(period, dtype=float)).ravel()
    if periods.size == 0 or not np.all(np.isfinite(periods) & (periods > 0)):
        raise ValueError(f"period must be a finite number > 0 or a sequence of them, got "
                         f"{period!r}")
    shortest, longest = float(periods.min()), float(periods.max())
    step = shortest / per_period
    needed = math.ceil(length / step) + 1
    if needed <= max_samples:
        s = np.linspace(0.0, length, max(int(min_samples), needed))
        return s, s
    rod = np.linspace(0.0, step * (max_samples - 1), int(max_samples))
    window = 1.02 * longest
    per_window = math.ceil(window / step) + 1
    count = max_samples // per_window
    if count < 2 or count * window >= length:
        raise ValueError(f"max_samples={max_samples} is too small for windows of one "
                         f"period ({longest:.6g} l) over length {length:.6g}")
    starts = np.linspace(0.0, length - window, count)
    s = (starts[:, None] + np.linspace(0.0, window, per_window)[None, :]).ravel()
    return s, rod


# -- the seed's figures ------------------------------------------------------------------

@checks.checked
def seed_figure1(ds: xr.Dataset) -> Figure:
    """The seed's Figure 1: kappa(s) by EBM and RK4 with the exact solution, and errors.

    Parameters
    ----------
    ds : xarray.Dataset
        ``kappa_exact`` and any of ``kappa_rk4``, ``kappa_ebm`` over ``s`` (see
        :func:`kinkmap.seed.seed_figure1_data`).

    Returns
    -------
    matplotlib.figure.Figure
        Top: kappa(s) of each method. Bottom: ``|kappa_method - kappa_exact|`` on a log
        axis.
    """
    _check_arguments(ds)
    if "kappa_exact" not in ds:
        raise ValueError("seed_figure1 needs kappa_exact (the reference) in the Dataset")
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    s = ds["s"].values
    ref = ds["kappa_exact"].values
    samplings, notes = {}, []
    for m, method in METHODS.items():
        var = variables.variable_name("kappa", m, single=False)
        if var in ds:
            opts = {k: ds.attrs[f"option_{m}_{k}"] for k in method.options
                    if f"option_{m}_{k}" in ds.attrs}
            samplings[m] = _sampling(s, _period_of(ds.attrs, m, opts))
            note = _sampled(top, s, ds[var].values, samplings[m], label=METHOD_LABELS[m],
                            style=METHOD_STYLES[m], name=m)
            if note:
                notes.append(note)
    top.set_ylabel(variables.label("kappa"))
    top.axhline(0.0, color="0.75", linewidth=0.6, zorder=0)
    top.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=3, frameon=False,
               fontsize=9)
    fig.suptitle(f"Seed Figure 1: EBM and RK4 against the exact solution\n"
                 f"{_params_text(ds.attrs, ('sigma1', 'r', 'J', 'c', 'D'))}"
                 + "".join(f"\n{n}" for n in _grouped(notes)), fontsize=11)
    for m, method in METHODS.items():
        var = variables.variable_name("kappa", m, single=False)
        if method.is_reference or var not in ds:
            continue
        diff = np.abs(ds[var].values - ref)
        diff[~(diff > 0)] = np.nan
        style = dict(METHOD_STYLES[m])
        style["linestyle"] = "-"
        label = METHOD_LABELS[m]
        for key, opt in method.options.items():     # the numeric options the data record
            value = ds.attrs.get(f"option_{m}_{key}")
            if value is not None and opt.type is float:
                label += f", {key} = {value:g}"
        _sampled(bottom, s, diff, samplings[m], label=label, style=style)
    bottom.set_yscale("log")
    bottom.set_xlabel(axis_label("s"))
    bottom.set_ylabel(rf"$|\kappa - \kappa_\mathrm{{exact}}|$ ({variables.get('kappa').units})")
    bottom.legend(loc="lower right", fontsize=9, framealpha=0.9)
    bottom.grid(True, which="major", color="0.9", linewidth=0.6)
    bottom.set_xlim(s[0], s[-1])
    return fig


def _centerline_axes(ax, ds: xr.Dataset, title: str):
    pos = ds["position"].values
    ok = np.all(np.isfinite(pos), axis=1)
    pos = pos[ok]
    ax.plot(pos[:, 0], pos[:, 1], pos[:, 2], color="#2166ac", linewidth=2.0)
    ax.scatter(*pos[0], color="black", s=18, depthshade=False, label="s = 0")
    ax.scatter(*pos[-1], color="#b2182b", s=18, depthshade=False,
               label=f"s = {float(ds['s'].values[ok][-1]):.3g}")
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.05 or 1.0
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.85)
    ax.set_xlabel("x (l)")
    ax.set_ylabel("y (l)")
    ax.set_zlabel("z (l)")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=8)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=8, frameon=False)


def _refuse_panel(ax, text: str) -> None:
    """An empty panel that says why it is empty."""
    import textwrap

    ax.set_axis_off()
    lines = "\n".join(textwrap.fill(part, 44) for part in text.split("\n"))
    ax.text(0.5, 0.5, lines, ha="center", va="center", transform=ax.transAxes,
            fontsize=9, color="0.25")


def _centreline_refusal(ds: xr.Dataset, period: float | None) -> str | None:
    """Why a centreline is not drawn (None if its samples resolve every period)."""
    smp = _sampling(ds["s"].values, period)
    if smp.mode == "curve":
        return None
    if smp.mode == "envelope":
        return ("centreline not drawn: kappa(s) was sampled in separate windows, and the "
                "Frenet-Serret integration needs one continuous run (see "
                "kinkmap.plot.orbit_samples)")
    return (f"centreline not drawn: kappa(s) was sampled at {smp.per_period:.2g} points "
            f"per period ({period:.4g} l), and the Frenet-Serret integration needs >= "
            f"{MIN_SAMPLES_PER_PERIOD} (see kinkmap.plot.orbit_samples)")


@checks.checked
def seed_figure2(datasets: Sequence[xr.Dataset]) -> Figure:
    """The seed's Figure 2: the rod's 3-D centreline for each D, equal aspect.

    Parameters
    ----------
    datasets : sequence of xarray.Dataset
        Centrelines (:meth:`kinkmap.CenterlineResult.to_dataset`) with attributes D and m
        (see :func:`kinkmap.seed.seed_figure2_data`).

    Returns
    -------
    matplotlib.figure.Figure
        One 3-D panel per Dataset, labelled (A), (B), ...
    """
    datasets = list(datasets)
    if not datasets:
        raise ValueError("seed_figure2 needs at least one centreline Dataset")
    n = len(datasets)
    fig = Figure(figsize=(5.2 * n, 5.8))
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.02, top=0.84, wspace=0.05)
    for i, ds in enumerate(datasets):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        a = ds.attrs
        tau = float(np.nanmean(ds["torsion"].values))
        label = f"({chr(ord('A') + i)}) D = {a.get('D', float('nan')):.3g}"
        refusal = _centreline_refusal(ds, _period_of(a))
        if refusal is not None:
            ax.remove()
            _refuse_panel(fig.add_subplot(1, n, i + 1), f"{label}\n{refusal}")
            continue
        _centerline_axes(ax, ds, f"{label}\nm = {a.get('m', float('nan')):.3g}, "
                                 rf"$\tau = m/2 + J/\kappa^2$ = {tau:.3g} 1/l")
    first = datasets[0].attrs
    common = _params_text(first, ("sigma1", "r", "J", "c"))
    fig.suptitle(f"Seed Figure 2: rod centreline from Frenet-Serret\n{common}; "
                 "m is not given by the seed (our choice)", fontsize=11)
    return fig


@checks.checked
def orbit_figure(trajectories: Sequence[xr.Dataset], centreline: xr.Dataset | None = None
                 ) -> Figure:
    """One point's kappa(s) by each method and, if given, its 3-D centreline.

    Parameters
    ----------
    trajectories : sequence of xarray.Dataset
        From :func:`kinkmap.trajectory` (``kappa`` over ``s``; attrs ``method``, ...).
        For a long arclength make ``s`` with :func:`orbit_samples`.
    centreline : xarray.Dataset, optional
        From :meth:`kinkmap.CenterlineResult.to_dataset`, with attribute ``m``.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Each kappa(s) is checked against its own method's period (recomputed from the
    trajectory's attributes): with at least :data:`MIN_SAMPLES_PER_PERIOD` samples per
    period it is a line; as windows of one period each (:func:`orbit_samples` for very
    long arclengths) an envelope; coarser, points. The legend says which. A centreline
    from samples too coarse for a curve is not drawn (the panel says why); one over
    less arclength than kappa(s) says how much it covers.
    """
    trajectories = list(trajectories)
    if not trajectories:
        raise ValueError("orbit_figure needs at least one trajectory")
    fig = Figure(figsize=(11.0 if centreline is not None else 7.0, 4.8), layout="constrained")
    ax = fig.add_subplot(1, 2 if centreline is not None else 1, 1)
    notes = []
    for traj in trajectories:
        m = str(traj.attrs.get("method", ""))
        style = METHOD_STYLES.get(m, {})
        note = _sampled(ax, traj["s"].values, traj["kappa"].values,
                        _sampling(traj["s"].values, _trajectory_period(traj)),
                        label=f"{METHOD_LABELS.get(m, m)}: {traj.attrs.get('regime', '')}",
                        style=style, name=m)
        if note:
            notes.append(note)
        stop = _stops_early(traj)
        if stop:
            notes.append(stop)
    a = trajectories[0].attrs
    r = float(a.get("r", 1.0))
    finite = np.concatenate([t["kappa"].values[np.isfinite(t["kappa"].values)]
                             for t in trajectories])
    limits = [sign for sign in (1, -1) if np.any(sign * finite > 0.8 / r)]
    for sign in limits:
        ax.axhline(sign / r, color="#b2182b", linewidth=1.0, linestyle=":",
                   label=r"kink limit $r|\kappa| = 1$" if sign == limits[0] else None)
    ax.set_xlabel(axis_label("s"))
    ax.set_ylabel(variables.label("kappa"))
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=2, fontsize=9,
              frameon=False)
    fig.suptitle(f"Eq. 9 from rest at D: {_params_text(a, ('sigma1', 'r', 'J', 'c', 'D'))}"
                 + "".join(f"\n{n}" for n in _grouped(notes)), fontsize=11)
    if centreline is not None:
        m = centreline.attrs.get("m", float("nan"))
        period = _period_of(a)
        refusal = _centreline_refusal(centreline, period)
        if refusal is not None:
            _refuse_panel(fig.add_subplot(1, 2, 2), refusal)
            return fig
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        label = f"centreline ({centreline.attrs.get('method', 'exact')}), m = {m:.3g}"
        cs = np.asarray(centreline["s"].values, float)
        pos = np.asarray(centreline["position"].values, float)
        ok = np.all(np.isfinite(pos), axis=1)
        rod = float(cs[ok][-1] - cs[ok][0]) if ok.any() else 0.0
        shown = max(float(np.nanmax(t["s"].values)) for t in trajectories)
        if float(np.nanmax(cs)) < shown * (1 - 1e-9):
            label += f"\nthe first {float(np.nanmax(cs)):.4g} l of the {shown:.4g} l at left"
            if period is not None:
                label += f" ({float(np.nanmax(cs)) / period:.4g} periods)"
        if ok.sum() >= 2 and rod > 0:
            # a long coiled rod looks straight at its own scale: say how coiled it is
            reach = float(np.linalg.norm(pos[ok][-1] - pos[ok][0]))
            label += f"\nend to end {reach:.3g} l over {rod:.3g} l of rod"
        _centerline_axes(ax3, centreline, label)
    return fig


@checks.checked
def boundary_plot(bnd: xr.Dataset, *, ax=None, title: str | None = None) -> Figure:
    """The traced kink boundary against D: exact solid, EBM dashed.

    Parameters
    ----------
    bnd : xarray.Dataset
        From :func:`kinkmap.boundary` (over a D dimension). With one further dimension
        (e.g. sigma0) one exact curve per value is drawn (at most 8; more are thinned);
        further dimensions are shown at their first value (named in the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_arguments(datasets=[("bnd", bnd)], title=title)
    if "D" not in bnd.dims:
        raise ValueError("boundary_plot needs a boundary over a D dimension (several D)")
    bnd = _ascending(bnd, ("D",))     # each curve drawn in order of D
    along = str(bnd.attrs.get("along", "sigma1"))
    others = [d for d in bnd.dims if d != "D"]
    fixed = {d: (float(bnd[d].values[0]), bnd.sizes[d], dict(bnd[d].attrs))
             for d in others[1:]}
    if fixed:
        bnd = bnd.isel({d: 0 for d in others[1:]})
    fig, ax = _new_axes(ax, figsize=(7.0, 4.8))
    D = bnd["D"].values
    anything = False
    if others:
        family = others[0]
        idx = np.unique(np.linspace(0, bnd.sizes[family] - 1, min(8, bnd.sizes[family]))
                        .round().astype(int))
        cmap = matplotlib.colormaps["viridis"]
        unit = bnd[family].attrs.get("units", "")
        for j, i in enumerate(idx):
            one = bnd.isel({family: int(i)})
            color = cmap(j / max(len(idx) - 1, 1))
            value = float(one[family].values)
            # the traced boundary labelled, the EBM's in the same colour, dashed
            for var, style, lab in (
                    (f"{along}_critical", {"linewidth": 1.4},
                     f"{variables.short_label(family)} = {value:.4g} {unit}"),
                    (f"{along}_critical_ebm", {"linewidth": 0.9, "linestyle":
                                               BOUNDARY_STYLES["ebm"]["linestyle"]}, None)):
                y = one[var].values if var in one else None
                if y is not None and np.any(np.isfinite(y)):
                    _curve(ax, D, y, color=color, label=lab, **style)
                    anything = True
        if len(idx) < bnd.sizes[family]:
            ax.plot([], [], linestyle="none",
                    label=f"({len(idx)} of the {bnd.sizes[family]} values of "
                          f"{variables.short_label(family)} drawn)")
        ax.plot([], [], color="0.4", linestyle=BOUNDARY_STYLES["ebm"]["linestyle"],
                linewidth=0.9, label=r"dashed: EBM (Eq. 11: $\omega^2 = 0$)")
    else:
        for kind, var, lab in (("exact", f"{along}_critical", "exact (traced)"),
                               ("ebm", f"{along}_critical_ebm",
                                r"EBM (Eq. 11: $\omega^2 = 0$)")):
            if var in bnd and np.any(np.isfinite(bnd[var].values)):
                _curve(ax, D, bnd[var].values, label=lab, **_BOUNDARY_MARKERS[kind],
                       **BOUNDARY_STYLES[kind])
                anything = True
    if along == "eta":
        ax.set_yscale("log")
    ax.set_xlabel(axis_label("D"))
    ax.set_ylabel(variables.label(f"{along}_critical"))
    if along == "eta":
        where = {1: "above", -1: "below"}.get(int(bnd.attrs.get("salt_direction", -1)),
                                               "on the kinking side of")
    else:
        where = "above"
    params = [f"{k} = {bnd.attrs[k]:.4g}" for k in ("c", "J", "r") if k in bnd.attrs]
    params += [f"{_value_text(k, v, attrs)} (first of {n} values)"
               for k, (v, n, attrs) in fixed.items()]
    context = "\n" + ", ".join(params) if params else ""
    if along == "eta" and "salt_law" in bnd.attrs:
        context += "\n" + _salt_note(bnd.attrs)
    ax.set_title(_titled(title, f"Kink boundary: kink for {variables.short_label(along)} "
                                f"{where} the curve", context), fontsize=10)
    if anything:
        ax.legend(fontsize=8 if others else 9)
    ax.grid(True, color="0.9", linewidth=0.6)
    return fig


# -- what a figure costs ------------------------------------------------------------

def estimate_map_plot(ds, var: str = "regime", *, x=None, y=None, sel=None, facet=None,
                      loaded: int = 0, source=None) -> Estimate:
    """What drawing variable `var` of a map takes in memory, found before it is read.

    The slice a figure draws (x by y, by the facet's panels) is found from the map's
    coordinates alone (:func:`select_2d`, which reads nothing of a lazy map
    such as ``open_map(path, chunks={})``); counted are the variable's values over it (and
    a float64 copy), :data:`kinkmap.budget.PLOT_BYTES_PER_CELL` per cell drawn, and `loaded` bytes (the
    map read whole first: :func:`kinkmap.budget.map_bytes`).

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map, lazy or in memory.
    var, x, y, sel, facet
        As for :func:`kinkmap.plot.phase_diagram` / :func:`kinkmap.plot.map_plot`.
    loaded : int
        Bytes read before the slice is taken (0: only the slice is read).
    source : str, optional
        The map's file, for the message.

    Returns
    -------
    Estimate
        ``unit="cell"``; not checked.

    Raises
    ------
    ValueError
        For a selection, facet or variable the figure would refuse.
    """
    if facet is not None:
        check_facet(ds, facet)
    sliced, _ = select_2d(ds, x=x, y=y, sel=sel, facet=facet)
    da = get_variable(sliced, var)
    shape = {str(d): int(n) for d, n in zip(da.dims, da.shape)}
    cells = math.prod(shape.values())
    parts = {}
    if loaded:
        parts["the map read whole"] = int(loaded)
    parts["its slice"] = cells * (da.dtype.itemsize + 8)
    parts["drawing"] = cells * PLOT_BYTES_PER_CELL
    name = f" of {source}" if source else ""
    est = Estimate(what=f"figure of {da.name}{name}",
                   route="the map read whole" if loaded else "the slice read",
                   points=cells, shape=shape, bytes_per_point=da.dtype.itemsize,
                   memory_parts=parts, memory_available=available_memory(), unit="cell")
    if est.memory_short:
        further = [d for d in ds.dims if d not in shape]
        est.tips.append("a smaller slice: " + ", ".join(
            ([f"--sel on {' or '.join(map(str, further))} (sel=)"] if further else [])
            + ([f"no --facet {facet} (facet=)"] if facet else [])
            + [f"a thinned map (ds.isel({next(iter(shape), 'D')}=slice(None, None, 10)))"]))
    return est



# -- files ------------------------------------------------------------------------------

@checks.checked
def save_figure(fig: Figure, path, *, overwrite: bool = False, job: str | None = None,
                dpi: int = 150) -> Path:
    """Write `fig` to `path` atomically (format from the suffix: png, pdf, svg ...).

    The figure is rendered to a temporary file in the same directory, then moved onto
    `path`; on error the temporary file is removed and `path` is left as it was. An
    existing file is replaced only with ``overwrite=True`` or if it carries the same job
    key `job` (:func:`kinkmap.io.check_output`), checked before rendering; the key is
    stored in the figure (a PNG text chunk ``kinkmap_job``, the PDF Keywords, the SVG
    ``dc:identifier``; other formats cannot hold it, so only ``overwrite=True`` replaces
    them).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        The figure file; its directory must exist.
    overwrite : bool, default False
        Replace whatever file is at `path` (never a directory).
    job : str, optional
        The key of the job drawing `fig` (:func:`kinkmap.io.job_key`); without one, an
        existing file is refused unless `overwrite`.
    dpi : int, default 150

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) If `path` holds a file this job did not write, or a directory.
    ValueError
        If the suffix is not a format matplotlib writes.
    OSError
        If the directory does not exist or is not writable.
    """
    checks.instance("fig", fig, Figure, "a matplotlib Figure")
    path = Path(checks.path("path", path))
    dpi = checks.count("dpi", dpi, minimum=10, maximum=1200)
    fmt = figure_format(path)
    estimate_figure(fig, dpi).check()          # BudgetError before anything is rendered
    metadata = figure_metadata(fmt, job)

    def render(tmp):
        # SVG element ids from a fixed salt, not random ones: the same figure, the same bytes
        with matplotlib.rc_context({"svg.hashsalt": job or "kinkmap"}):
            fig.savefig(tmp, format=fmt, dpi=dpi, **({"metadata": metadata} if metadata else {}))
    write_output(path, render, overwrite=overwrite, job=job)
    return path
