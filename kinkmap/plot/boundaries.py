"""The traced kink boundary in figures: drawn alone against D (:func:`boundary_plot`),
or over a map whose axes are D and the boundary's ``along`` variable, where it was
traced at the map's parameters (the legend says why a boundary is not drawn)."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .. import checks, variables
from ..solvers import METHODS, boundary_tracer
from .arguments import check_arguments, check_boundary
from .frame import Frame, new_axes, note_handle
from .honest import ascending, titled
from .labels import axis_label, length_note, number_text, salt_note, value_text

def traced(along: str):
    """(method, variable) of every kink boundary a boundary file may hold, in the order of
    :data:`~kinkmap.solvers.METHODS`: each method that traces one
    (:attr:`~kinkmap.solvers.Method.boundary`: its label, line style and marker), its
    variable ``{along}_critical`` for the reference method, else suffixed."""
    return [(m, variables.variable_name(f"{along}_critical", m.name, single=m.is_reference))
            for m in METHODS.values() if m.traces_boundary]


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


def _same(a: float, b: float) -> bool:
    """Whether a boundary's value of a parameter is the map's (to a relative 1e-9)."""
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-300)


def overlay_boundary(ax, boundary, frame: Frame, da: xr.DataArray | None = None) -> list:
    """Draw the traced boundaries; returns legend handles: one per boundary drawn (inside
    the axes), or a note saying why a given boundary is not drawn."""
    if boundary is None or frame.yname is None or not frame.xv.size or not frame.yv.size:
        return []
    along = str(boundary.attrs.get("along", "sigma1"))
    xname, yname = frame.xname, frame.yname
    if {xname, yname} != {"D", along}:
        return []
    kinds = [(m.boundary, var, m.boundary.map_label) for m, var in traced(along)
             if var in boundary]
    if not kinds:
        return []
    # a boundary traced at other parameters than the map's is not this map's
    if da is not None:
        for k in ("c", "J", "r"):
            if k in boundary.attrs and k in da.coords and da.coords[k].ndim == 0:
                mine, theirs = float(da.coords[k].values), float(boundary.attrs[k])
                if not _same(mine, theirs):
                    return [note_handle(
                        f"kink boundary not drawn: traced at {variables.short_label(k)} = "
                        f"{number_text(theirs, mine)}, the map has {number_text(mine, theirs)}")]
    along_axis = "y" if yname == along else "x"
    if along_axis in frame.single:
        return [note_handle(f"kink boundary not drawn: the map has one "
                            f"{variables.short_label(along)} value")]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    order = np.argsort(np.asarray(boundary["D"].values, float), kind="stable")
    D = np.asarray(boundary["D"].values, float)[order]      # a line in order of D
    handles = []
    for trace, var, label in kinds:
        crit = np.asarray(boundary[var].values, float)[order]
        if ax.get_yscale() == "log" and yname == along or \
                ax.get_xscale() == "log" and xname == along:
            crit[~(crit > 0)] = np.nan
        px, py = (D, crit) if xname == "D" else (crit, D)
        short = label.replace("kink boundary, ", "")
        if not np.any(np.isfinite(crit)):
            handles.append(note_handle(f"kink boundary ({short}): none found"))
            continue
        if not _visible(px, py, xlim, ylim):
            handles.append(note_handle(f"kink boundary ({short}): outside the plotted "
                                       "range"))
            continue
        lone = _curve(ax, px, py, **trace.marker, **trace.style)
        mark = {}
        if lone:
            mark = {"marker": trace.marker["marker"], "markersize": 6,
                    "markerfacecolor": "none" if trace.marker.get("hollow") else
                    trace.style["color"]}
        handles.append(Line2D([], [], label=label, **trace.style, **mark))
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    return handles


def resolve_boundary(boundary, ds):
    """A boundary Dataset for the map (slice) `ds`: `boundary` itself, or its value for
    `ds` when it is a function of the slice."""
    if boundary is None or isinstance(boundary, xr.Dataset):
        return boundary
    return check_boundary(boundary)(ds)


def panel_boundary(boundary, panel: xr.Dataset, facet: str):
    """The boundary of one facet panel (None if `boundary` has no value there)."""
    if isinstance(boundary, xr.Dataset) and facet in boundary.dims:
        value = float(panel[facet].values)
        grid = np.asarray(boundary[facet].values, float)
        i = int(np.argmin(np.abs(grid - value)))
        if not _same(grid[i], value):
            return None
        return boundary.isel({facet: i})
    return resolve_boundary(boundary, panel)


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
    check_arguments(datasets=[("bnd", bnd)], title=title)
    if "D" not in bnd.dims:
        raise ValueError("boundary_plot needs a boundary over a D dimension (several D)")
    bnd = ascending(bnd, ("D",))     # each curve drawn in order of D
    along = str(bnd.attrs.get("along", "sigma1"))
    others = [d for d in bnd.dims if d != "D"]
    fixed = {d: (float(bnd[d].values[0]), bnd.sizes[d], dict(bnd[d].attrs))
             for d in others[1:]}
    if fixed:
        bnd = bnd.isel({d: 0 for d in others[1:]})
    fig, ax = new_axes(ax, figsize=(7.0, 4.8))
    D = bnd["D"].values
    anything = False
    if others:
        family = others[0]
        idx = np.unique(np.linspace(0, bnd.sizes[family] - 1, min(8, bnd.sizes[family]))
                        .round().astype(int))
        cmap = matplotlib.colormaps["viridis"]
        tracer = boundary_tracer()            # the method traced beside the reference
        reference = variables.variable_name(f"{along}_critical", "", single=True)
        other = variables.variable_name(f"{along}_critical", tracer.name, single=False)
        dashed = tracer.boundary.style["linestyle"]
        unit = bnd[family].attrs.get("units", "")
        for j, i in enumerate(idx):
            one = bnd.isel({family: int(i)})
            color = cmap(j / max(len(idx) - 1, 1))
            value = float(one[family].values)
            # the traced boundary labelled, the EBM's in the same colour, dashed
            for var, style, lab in (
                    (reference, {"linewidth": 1.4},
                     f"{variables.short_label(family)} = {value:.4g} {unit}"),
                    (other, {"linewidth": 0.9, "linestyle": dashed}, None)):
                y = one[var].values if var in one else None
                if y is not None and np.any(np.isfinite(y)):
                    _curve(ax, D, y, color=color, label=lab, **style)
                    anything = True
        if len(idx) < bnd.sizes[family]:
            ax.plot([], [], linestyle="none",
                    label=f"({len(idx)} of the {bnd.sizes[family]} values of "
                          f"{variables.short_label(family)} drawn)")
        ax.plot([], [], color="0.4", linestyle=dashed, linewidth=0.9,
                label=f"dashed: {tracer.boundary.label}")
    else:
        for m, var in traced(along):
            if var in bnd and np.any(np.isfinite(bnd[var].values)):
                _curve(ax, D, bnd[var].values, label=m.boundary.label, **m.boundary.marker,
                       **m.boundary.style)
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
    params += [f"{value_text(k, v, attrs)} (first of {n} values)"
               for k, (v, n, attrs) in fixed.items()]
    params.append(length_note(bnd.attrs, bnd.attrs.get("r")))
    context = "\n" + ", ".join(params) if params else ""
    if along == "eta" and "salt_law" in bnd.attrs:
        context += "\n" + salt_note(bnd.attrs)
    ax.set_title(titled(title, f"Kink boundary: kink for {variables.short_label(along)} "
                                f"{where} the curve", context), fontsize="medium")
    if anything:
        ax.legend(fontsize="x-small" if others else "small")
    ax.grid(True, color="0.9", linewidth=0.6)
    return fig
