"""Figures from kinkmap Datasets (matplotlib, object-oriented, no pyplot).

* :func:`phase_diagram` - regimes as a categorical map with a legend, the traced exact
  kink boundary solid and the EBM-predicted one dashed;
* :func:`map_plot` - any variable of a map (``s_kink``, ``omega``, ``r_kappa_max``,
  ``ebm_error``, flags ...) with the boundaries overlaid;
* :func:`seed_figure1`, :func:`seed_figure2` - the seed's Figures 1 and 2 from the data
  built by :func:`kinkmap.seed.seed_figure1_data` and
  :func:`kinkmap.seed.seed_figure2_data`;
* :func:`orbit_figure`, :func:`boundary_plot` - one point's kappa(s) and centreline, and
  a traced boundary;
* :func:`save_figure` - atomic write of a figure to a file.

Figures are built on :class:`matplotlib.figure.Figure` directly, so nothing here selects
a backend or opens a window; files are rendered by Agg (PNG, also PDF/SVG by suffix).
Every function that draws into one set of axes takes ``ax=`` to draw into yours.

Regimes have the same colours in every figure (:data:`REGIME_COLORS`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import matplotlib
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from . import _codes, variables
from .checks import suggest
from .grids import spacing
from .io import figure_metadata, write_output
from .solvers import METHODS, reference_method

__all__ = [
    "REGIME_COLORS", "regime_colormap", "axis_label", "has_variable", "get_variable",
    "variable_names", "select_2d", "phase_diagram", "map_plot", "seed_figure1",
    "seed_figure2", "orbit_figure", "boundary_plot", "save_figure",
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
    """Cell edges around sorted or reversed centres (midpoints, in log space if log)."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if v.size == 1:
        half = 0.5 if not log else 0.1
        e = np.array([v[0] - half, v[0] + half]) if v[0] != 0 or log else np.array([-0.5, 0.5])
    else:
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
            raise ValueError(f"{name} dimension {dim!r} is not a dimension of the map "
                             f"(dimensions: {', '.join(dims) or 'none'})")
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
                         "--sel DIM=VALUE, or kinkmap.plot.select_2d)")
    return x, y


def select_2d(ds: xr.Dataset, *, x: str | None = None, y: str | None = None,
              sel: Mapping[str, float] | None = None) -> tuple[xr.Dataset, dict]:
    """Reduce a map to the two dimensions of a plot.

    Parameters
    ----------
    ds : xarray.Dataset
    x, y : str, optional
        The plot's dimensions (default: D across, and sigma1 or eta, else another
        dimension, up).
    sel : mapping, optional
        Values of other dimensions to select (nearest grid value).

    Returns
    -------
    (xarray.Dataset, dict)
        The slice, and the values picked for dimensions not named in `sel` (the first
        of each), so that a caller can say what it chose.

    Raises
    ------
    ValueError
        If a named dimension is not in the map.
    """
    sel = dict(sel or {})
    dims = [str(d) for d in ds.dims]
    for d in [*sel, *(v for v in (x, y) if v is not None)]:
        if d not in dims:
            raise ValueError(f"{d!r} is not a dimension of the map (dimensions: "
                             f"{', '.join(dims) or 'none'})")
    if sel:
        ds = ds.sel({d: v for d, v in sel.items()}, method="nearest")
    dims = [str(d) for d in ds.dims]
    x, y = _default_dims(dims, x, y)
    picked = {}
    for d in dims:
        if d not in (x, y):
            picked[d] = float(ds[d].values[0])
            ds = ds.isel({d: 0})
    return ds, picked


def _params_text(values: Mapping, names: Sequence[str]) -> str:
    """``"c = 0.01, J = 0"``: the entries of `values` named in `names` that are numbers."""
    return ", ".join(f"{variables.short_label(k)} = {float(values[k]):.4g}" for k in names
                     if k in values and isinstance(values[k], (int, float, np.number)))


def _salt_note(attrs: Mapping) -> str:
    """The salt law a map's eta axis goes through, as a title names it."""
    from .salt import SaltLaw

    try:
        model = SaltLaw.from_attrs(attrs)
    except ValueError:
        return "salt model Eq. 12, illustrative parameters"
    if model.illustrative:
        return "salt model Eq. 12, illustrative parameters"
    return "salt: " + model.label()


def _title_context(da: xr.DataArray, xname, yname, attrs: Mapping | None = None) -> str:
    """A title's second line: the scalar parameters, and the salt law (noting
    illustrative defaults) when an axis is eta."""
    scalars = {k: v.values[()] for k, v in da.coords.items() if v.ndim == 0}
    extra = _params_text(scalars, ("c", "J", "r", "sigma1", "eta"))
    text = f"\n{extra}" if extra else ""
    if "eta" in (xname, yname):
        note = _salt_note(attrs if attrs is not None else da.attrs)
        # a named law gets a line of its own; the default's note stays where it was
        text += ("; " if note.startswith("salt model Eq. 12, illustrative") else "\n") + note
    return text


def _new_axes(ax, figsize=_FIGSIZE):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _grid(da: xr.DataArray, x, y):
    """(x name, y name or None, x values, y values, 2-D values in (y, x) order)."""
    x, y = _plot_dims(da.dims, x, y)
    if y is None:
        values = np.asarray(da.transpose(x).values)[None, :]
        return x, None, np.asarray(da[x].values, float), None, values
    values = np.asarray(da.transpose(y, x).values)
    return x, y, np.asarray(da[x].values, float), np.asarray(da[y].values, float), values


def _mesh(ax, xname, yname, xv, yv, values, rows=None, **kw):
    """pcolormesh on cell edges; for 1-D data (yname None) one row per entry of `rows`."""
    xlog = _is_log_axis(xname, xv)
    ylog = yname is not None and _is_log_axis(yname, yv)
    xe = _edges(xv, xlog)
    ye = _edges(yv, ylog) if yname is not None else np.arange(values.shape[0] + 1.0)
    mesh = ax.pcolormesh(xe, ye, values, shading="flat", rasterized=True, **kw)
    if xlog:
        ax.set_xscale("log")
    if ylog:
        ax.set_yscale("log")
    ax.set_xlim(xe.min(), xe.max())
    ax.set_ylim(ye.min(), ye.max())
    ax.set_xlabel(axis_label(xname))
    if yname is None:
        ax.invert_yaxis()
        if rows:
            ax.set_yticks(np.arange(len(rows)) + 0.5, rows)
        else:
            ax.set_yticks([])
    else:
        ax.set_ylabel(axis_label(yname))
    return mesh


def _overlay_boundary(ax, boundary, xname, yname) -> list:
    """Draw the traced boundaries; returns legend handles (empty if they do not fit)."""
    if boundary is None or yname is None:
        return []
    along = str(boundary.attrs.get("along", "sigma1"))
    if {xname, yname} != {"D", along}:
        return []
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    D = np.asarray(boundary["D"].values, float)
    handles = []
    for kind, var, label in (
            ("exact", f"{along}_critical", "kink boundary, exact (traced)"),
            ("ebm", f"{along}_critical_ebm", r"kink boundary, EBM ($\omega^2 = 0$)")):
        if var not in boundary:
            continue
        crit = np.asarray(boundary[var].values, float).copy()
        if ax.get_yscale() == "log" and yname == along or \
                ax.get_xscale() == "log" and xname == along:
            crit[~(crit > 0)] = np.nan
        if not np.any(np.isfinite(crit)):
            continue
        px, py = (D, crit) if xname == "D" else (crit, D)
        ax.plot(px, py, **BOUNDARY_STYLES[kind])
        handles.append(Line2D([], [], label=label, **BOUNDARY_STYLES[kind]))
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return handles


def _legend(ax, handles, *, own: bool):
    """Legend under the plot in our own figures, inside the axes in a caller's."""
    if not handles:
        return
    if not own:
        ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.85)
        return
    ncols = 1 if any(len(h.get_label()) > 38 for h in handles) else 2
    ax.figure.legend(handles=handles, loc="outside lower left", frameon=False, ncols=ncols,
                     fontsize=9, handlelength=2.4, columnspacing=2.0)


def _categorical(ax, xname, yname, xv, yv, codes, names, colors, rows=None):
    """Draw integer codes 0..n-1 with fixed colours; legend patches for present codes."""
    n = len(names)
    cmap = ListedColormap(list(colors)[:n]).with_extremes(bad=NAN_COLOR)
    norm = BoundaryNorm(np.arange(-0.5, n + 0.5), n)
    _mesh(ax, xname, yname, xv, yv, np.ma.masked_invalid(codes.astype(float)),
          rows=rows, cmap=cmap, norm=norm)
    present = np.unique(codes[np.isfinite(codes)]).astype(int)
    total = np.isfinite(codes).sum()
    handles = []
    for code in present:
        share = 100.0 * np.count_nonzero(codes == code) / max(total, 1)
        label = names[code] if rows and len(rows) > 1 else f"{names[code]} ({share:.3g}%)"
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


def _method_text(da: xr.DataArray) -> str:
    m = da.attrs.get("method") or variables.split_name(da.name)[1]
    return f" ({m})" if m else ""


# -- maps -------------------------------------------------------------------------------

def phase_diagram(ds: xr.Dataset, var: str = "regime", *, x: str | None = None,
                  y: str | None = None, boundary: xr.Dataset | None = None, ax=None,
                  title: str | None = None) -> Figure:
    """Kink phase diagram: regimes as a categorical map, the kink boundaries overlaid.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map with at most two dimensions (see :func:`select_2d`).
    var : str, default "regime"
        The regime variable (``regime`` resolves to ``regime_exact`` in a multi-method
        map; ``regime_ebm`` shows what the EBM says).
    x, y : str, optional
        Dimensions across and up (default D across, sigma1 or eta up).
    boundary : xarray.Dataset, optional
        From :func:`kinkmap.boundary` (or :func:`kinkmap.scene.map_boundary`): the exact
        boundary is drawn solid, the EBM's dashed, where the plot's axes are D and the
        boundary's ``along`` variable.
    ax : matplotlib Axes, optional
        Draw here instead of a new figure.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    da = get_variable(ds, var)
    if not variables.is_regime(da):
        raise ValueError(f"{da.name!r} is not a regime variable; use map_plot for it")
    xname, yname, xv, yv, codes = _grid(da, x, y)
    rows = None
    if yname is None:   # a 1-D map: one strip per method (all of them for "regime")
        group = [da] if var != "regime" else \
            [v for v in ds.data_vars.values() if variables.is_regime(v) and v.dims == da.dims]
        codes = np.stack([np.asarray(v.values) for v in group])
        rows = [_method_text(v).strip(" ()") or str(v.name) for v in group]
    own = ax is None
    fig, ax = _new_axes(ax, figsize=_FIGSIZE if rows is None else
                        (_FIGSIZE[0], 2.2 + 0.45 * len(rows)))
    names, colors = _flag_tables(da)
    handles = _categorical(ax, xname, yname, xv, yv, codes.astype(float), names, colors,
                           rows=rows)
    handles += _overlay_boundary(ax, boundary, xname, yname)
    _legend(ax, handles, own=own)
    if title is None:
        title = f"{variables.title('regime')}{_method_text(da) if rows is None else ''}"
        title += _title_context(da, xname, yname, ds.attrs)
    ax.set_title(title, fontsize=11)
    return fig


def map_plot(ds: xr.Dataset, var: str, *, x: str | None = None, y: str | None = None,
             boundary: xr.Dataset | None = None, log: bool | None = None, ax=None,
             title: str | None = None, cmap: str | None = None) -> Figure:
    """A map of any variable: a colour scale for numbers, categories for flags.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map with at most two dimensions (see :func:`select_2d`).
    var : str
        A variable name as accepted by :func:`get_variable` (``s_kink``, ``omega``,
        ``r_kappa_max``, ``ebm_error``, ``kink_exact``, ``ebm_status_ebm`` ...).
    x, y : str, optional
        Dimensions across and up.
    boundary : xarray.Dataset, optional
        Traced boundaries to overlay (as in :func:`phase_diagram`).
    log : bool, optional
        Log colour scale; default: for positive data spanning more than 2 decades, and
        always for ``ebm_error``.
    ax : matplotlib Axes, optional
    title : str, optional
    cmap : str, optional
        Matplotlib colormap name (default viridis; magma for ``ebm_error``).

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    NaN points are drawn light grey; the legend says why they have no value (the
    variable's ``nan_reason``).
    """
    da = get_variable(ds, var)
    if variables.is_regime(da):
        return phase_diagram(ds, str(da.name), x=x, y=y, boundary=boundary, ax=ax,
                             title=title)
    own = ax is None
    xname, yname, xv, yv, values = _grid(da, x, y)
    fig, ax = _new_axes(ax, figsize=_FIGSIZE if yname is not None else (_FIGSIZE[0], 3.0))
    if da.dtype == bool or variables.is_flag(da):
        if da.dtype == bool:
            base = variables.split_name(da.name)[0]
            names = [f"not {base}", base] if base == "kink" else ["false", "true"]
            # kink in its regime colour; "not kink" neutral (it is several regimes)
            colors = ["#f7f7f7", REGIME_COLORS["kink"]] if base == "kink" else \
                ["#f7f7f7", "#4d4d4d"]
        else:
            names, colors = _flag_tables(da)
        handles = _categorical(ax, xname, yname, xv, yv, values.astype(float), names, colors)
    else:
        values = values.astype(float)
        finite = values[np.isfinite(values)]
        if log is None:
            log = var == "ebm_error" or (
                finite.size > 0 and finite.min() > 0 and finite.max() / finite.min() > 100)
        if log and finite.size and not np.any(finite > 0):
            log = False
        colormap = _colormap(cmap or ("magma" if var == "ebm_error" else "viridis")
                             ).with_extremes(bad=NAN_COLOR)
        if finite.size == 0:
            norm = Normalize(0.0, 1.0)
        elif log:
            pos = finite[finite > 0]
            norm = LogNorm(pos.min(), pos.max()) if pos.min() < pos.max() else \
                LogNorm(pos.min() / 10, pos.max() * 10)
        else:
            lo, hi = float(finite.min()), float(finite.max())
            norm = Normalize(lo, hi) if lo < hi else Normalize(lo - 0.5, hi + 0.5)
        masked = np.ma.masked_invalid(values)
        if log:
            masked = np.ma.masked_where(~(values > 0), values)
        mesh = _mesh(ax, xname, yname, xv, yv, masked, cmap=colormap, norm=norm)
        cbar = fig.colorbar(mesh, ax=ax, location="right", pad=0.02, shrink=0.9)
        cbar.set_label(_value_label(da))
        handles = []
        missing = np.count_nonzero(~np.isfinite(values) | (log & ~(values > 0)))
        if missing:
            reason = da.attrs.get("nan_reason") or "undefined"
            handles.append(Patch(facecolor=NAN_COLOR, edgecolor="0.6",
                                 label=f"no value ({100 * missing / values.size:.3g}%): "
                                       f"{reason}"))
    handles += _overlay_boundary(ax, boundary, xname, yname)
    _legend(ax, handles, own=own)
    if title is None:
        title = variables.title(str(da.name), da.attrs)
        base = variables.VARIABLES.get(variables.split_name(da.name)[0])
        if base is None or "method" not in base.attrs:   # ebm_error's title names EBM
            title += _method_text(da)
        title += _title_context(da, xname, yname, ds.attrs)
    ax.set_title(title, fontsize=11)
    return fig


def _colormap(name):
    import matplotlib

    try:
        return matplotlib.colormaps[name]
    except KeyError:
        raise ValueError(f"unknown matplotlib colormap {name!r}") from None


# -- the seed's figures ------------------------------------------------------------------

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
    if "kappa_exact" not in ds:
        raise ValueError("seed_figure1 needs kappa_exact (the reference) in the Dataset")
    fig = Figure(figsize=(8.0, 6.4), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    s = ds["s"].values
    ref = ds["kappa_exact"].values
    for m in METHODS:
        var = variables.variable_name("kappa", m, single=False)
        if var in ds:
            top.plot(s, ds[var].values, label=METHOD_LABELS[m], **METHOD_STYLES[m])
    top.set_ylabel(variables.label("kappa"))
    top.axhline(0.0, color="0.75", linewidth=0.6, zorder=0)
    top.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=3, frameon=False,
               fontsize=9)
    fig.suptitle(f"Seed Figure 1: EBM and RK4 against the exact solution\n"
                 f"{_params_text(ds.attrs, ('sigma1', 'r', 'J', 'c', 'D'))}", fontsize=11)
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
        bottom.plot(s, diff, label=label, **style)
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
        _centerline_axes(ax, ds, f"{label}\nm = {a.get('m', float('nan')):.3g}, "
                                 rf"$\tau = m/2 + J/\kappa^2$ = {tau:.3g} 1/l")
    first = datasets[0].attrs
    common = _params_text(first, ("sigma1", "r", "J", "c"))
    fig.suptitle(f"Seed Figure 2: rod centreline from Frenet-Serret\n{common}; "
                 "m is not given by the seed (our choice)", fontsize=11)
    return fig


def orbit_figure(trajectories: Sequence[xr.Dataset], centreline: xr.Dataset | None = None
                 ) -> Figure:
    """One point's kappa(s) by each method and, if given, its 3-D centreline.

    Parameters
    ----------
    trajectories : sequence of xarray.Dataset
        From :func:`kinkmap.trajectory` (``kappa`` over ``s``; attrs ``method``, ...).
    centreline : xarray.Dataset, optional
        From :meth:`kinkmap.CenterlineResult.to_dataset`, with attribute ``m``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    trajectories = list(trajectories)
    if not trajectories:
        raise ValueError("orbit_figure needs at least one trajectory")
    fig = Figure(figsize=(11.0 if centreline is not None else 7.0, 4.8), layout="constrained")
    ax = fig.add_subplot(1, 2 if centreline is not None else 1, 1)
    for traj in trajectories:
        m = str(traj.attrs.get("method", ""))
        style = METHOD_STYLES.get(m, {})
        ax.plot(traj["s"].values, traj["kappa"].values,
                label=f"{METHOD_LABELS.get(m, m)}: {traj.attrs.get('regime', '')}", **style)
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
    fig.suptitle(f"Eq. 9 from rest at D: {_params_text(a, ('sigma1', 'r', 'J', 'c', 'D'))}",
                 fontsize=11)
    if centreline is not None:
        ax3 = fig.add_subplot(1, 2, 2, projection="3d")
        m = centreline.attrs.get("m", float("nan"))
        _centerline_axes(ax3, centreline,
                         f"centreline ({centreline.attrs.get('method', 'exact')}), "
                         f"m = {m:.3g}")
    return fig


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
    if "D" not in bnd.dims:
        raise ValueError("boundary_plot needs a boundary over a D dimension (several D)")
    along = str(bnd.attrs.get("along", "sigma1"))
    others = [d for d in bnd.dims if d != "D"]
    fixed = {d: bnd[d].values[0] for d in others[1:]}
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
                    ax.plot(D, y, color=color, label=lab, **style)
                    anything = True
        ax.plot([], [], color="0.4", linestyle=BOUNDARY_STYLES["ebm"]["linestyle"],
                linewidth=0.9, label=r"dashed: EBM (Eq. 11: $\omega^2 = 0$)")
    else:
        for kind, var, lab in (("exact", f"{along}_critical", "exact (traced)"),
                               ("ebm", f"{along}_critical_ebm",
                                r"EBM (Eq. 11: $\omega^2 = 0$)")):
            if var in bnd and np.any(np.isfinite(bnd[var].values)):
                ax.plot(D, bnd[var].values, label=lab, **BOUNDARY_STYLES[kind])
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
    if title is None:
        params = [f"{k} = {bnd.attrs[k]:.4g}" for k in ("c", "J", "r") if k in bnd.attrs]
        params += [f"{variables.short_label(k)} = {float(v):.4g}" for k, v in fixed.items()]
        title = (f"Kink boundary: kink for {variables.short_label(along)} {where} the curve"
                 + ("\n" + ", ".join(params) if params else ""))
        if along == "eta" and "salt_law" in bnd.attrs:
            title += "\n" + _salt_note(bnd.attrs)
    ax.set_title(title, fontsize=10)
    if anything:
        ax.legend(fontsize=8 if others else 9)
    ax.grid(True, color="0.9", linewidth=0.6)
    return fig


# -- files ------------------------------------------------------------------------------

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
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise ValueError(f"cannot write a figure to {str(path)!r}: unknown format "
                         f"{path.suffix or '(no suffix)'!r}; use one of "
                         f"{', '.join('.' + k for k in sorted(supported))}")
    metadata = figure_metadata(fmt, job)
    write_output(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi,
                                               **({"metadata": metadata} if metadata else {})),
                 overwrite=overwrite, job=job)
    return path
