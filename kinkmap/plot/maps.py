"""Figures of a map's variables: :func:`phase_diagram` (regimes), :func:`map_plot` (any
variable) and :func:`facet_figure` (one panel per value of a third dimension, on one
shared colour scale), each with the kink boundaries overlaid."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import xarray as xr
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure

from .. import checks, variables
from .arguments import check_arguments, check_boundary, check_facet_apart
from .boundaries import overlay_boundary, panel_boundary, resolve_boundary
from .frame import FIGSIZE, add_legend, dress_axes, make_frame, new_axes
from .honest import ascending, empty_text, refuse_panel, say_empty, title_context, titled
from .labels import panel_letter, value_text
from .lookup import get_variable
from .scales import (add_colorbar, categories_or_scale, category_handles, draw_categorical,
                     draw_numeric, numeric_handles)
from .slices import MAX_FACETS, check_facet, mark_slice, plot_dims, strict_slice
from .style import flag_tables


def _grid(da: xr.DataArray, x, y):
    """(x name, y name or None, x values, y values, 2-D values in (y, x) order), each
    axis in ascending order of its coordinate (:func:`ascending`)."""
    x, y = plot_dims(da.dims, x, y)
    da = ascending(da, (x, y))
    if y is None:
        values = np.asarray(da.transpose(x).values)[None, :]
        return x, None, np.asarray(da[x].values, float), None, values
    values = np.asarray(da.transpose(y, x).values)
    return x, y, np.asarray(da[x].values, float), np.asarray(da[y].values, float), values


def _method_text(da: xr.DataArray) -> str:
    """``" (ebm)"``: the method of a variable, as a title names it ("" for none)."""
    m = da.attrs.get("method") or variables.split_name(da.name)[1]
    return f" ({m})" if m else ""


def _regime_variable(ds: xr.Dataset, var: str) -> xr.DataArray:
    """Variable `var` of `ds` (:func:`get_variable`), refused unless it holds regimes."""
    da = get_variable(ds, var)
    if not variables.is_regime(da):
        raise ValueError(f"{da.name!r} is not a regime variable; use map_plot for it")
    return da


def _no_ax_for_facets(ax) -> None:
    """Refuse axes of the caller's for a faceted figure (it makes a figure of its own)."""
    if ax is not None:
        raise ValueError("facet= draws a figure of its own; it does not take ax=")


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
    check_arguments(ds, var=var, dims=(("x", x), ("y", y), ("facet", facet)),
                    title=title, sel=sel)
    check_boundary(boundary)
    if facet is not None:
        _no_ax_for_facets(ax)
        _regime_variable(ds, var)
        return facet_figure(ds, var, facet=facet, x=x, y=y, sel=sel, boundary=boundary,
                            title=title)
    ds = strict_slice(ds, x, y, sel)
    da = _regime_variable(ds, var)
    xname, yname, xv, yv, codes = _grid(da, x, y)
    rows = None
    if yname is None:   # a 1-D map: one strip per method (all of them for "regime")
        group = [da] if var != "regime" else \
            [v for v in ds.data_vars.values() if variables.is_regime(v) and v.dims == da.dims]
        codes = np.stack([np.asarray(ascending(v, (xname,)).transpose(xname).values)
                          for v in group])
        rows = [_method_text(v).strip(" ()") or str(v.name) for v in group]
    own = ax is None
    fig, ax = new_axes(ax, figsize=FIGSIZE if rows is None else
                       (FIGSIZE[0], 2.2 + 0.45 * len(rows)))
    frame = make_frame(xname, yname, xv, yv, nrows=codes.shape[0], rows=rows)
    names, colors = flag_tables(da)
    _, counts = draw_categorical(ax, frame, codes, names, colors)
    dress_axes(ax, frame)
    handles = category_handles(counts, names, colors, shares=not (rows and len(rows) > 1))
    handles += overlay_boundary(ax, resolve_boundary(boundary, ds), frame, da)
    add_legend(ax, handles, own=own)
    say_empty(ax, empty_text(ds, da, codes))
    default = f"{variables.title('regime')}{_method_text(da) if rows is None else ''}"
    ax.set_title(titled(title, default, title_context(da, xname, yname, ds.attrs)))
    return fig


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
        Matplotlib colormap name (default viridis; magma for ``ebm_error``; RdYlBu_r,
        centred on 0, for a variable of both signs).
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
    check_arguments(ds, var=var, title=title, log=log, sel=sel,
                    dims=(("x", x), ("y", y), ("facet", facet), ("cmap", cmap)))
    check_boundary(boundary)
    if facet is not None:
        _no_ax_for_facets(ax)
        return facet_figure(ds, var, facet=facet, x=x, y=y, sel=sel, boundary=boundary,
                            log=log, title=title, cmap=cmap)
    ds = strict_slice(ds, x, y, sel)
    da = get_variable(ds, var)
    if variables.is_regime(da):
        return phase_diagram(ds, str(da.name), x=x, y=y, boundary=boundary, ax=ax,
                             title=title)
    own = ax is None
    xname, yname, xv, yv, values = _grid(da, x, y)
    fig, ax = new_axes(ax, figsize=FIGSIZE if yname is not None else (FIGSIZE[0], 3.0))
    frame = make_frame(xname, yname, xv, yv)
    cats, scale = categories_or_scale(da, values, log=log, cmap=cmap, var=var)
    if cats is not None:
        names, colors = cats
        _, counts = draw_categorical(ax, frame, values.astype(float), names, colors)
        handles = category_handles(counts, names, colors)
    else:
        values = values.astype(float)
        mesh, counts = draw_numeric(ax, frame, values, scale)
        add_colorbar(fig, mesh, scale, da, ax)
        drawn = values.size - sum(counts.values())
        handles = numeric_handles(counts, values.size, scale, da, drawn)
    dress_axes(ax, frame)
    handles += overlay_boundary(ax, resolve_boundary(boundary, ds), frame, da)
    add_legend(ax, handles, own=own)
    say_empty(ax, empty_text(ds, da, values))
    ax.set_title(titled(title, _map_title(da), title_context(da, xname, yname, ds.attrs)))
    return fig


def _map_title(da: xr.DataArray) -> str:
    """The default title of a map of `da` (naming its method where the registry's does
    not)."""
    title = variables.title(str(da.name), da.attrs)
    base = variables.VARIABLES.get(variables.split_name(da.name)[0])
    if base is None or "method" not in base.attrs:   # ebm_error's title names EBM
        title += _method_text(da)
    return title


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
    check_arguments(ds, var=var, title=title, log=log, sel=sel,
                    dims=(("facet", facet), ("x", x), ("y", y), ("cmap", cmap)))
    n = check_facet(ds, facet, max_panels=max_panels)
    check_boundary(boundary)
    if sel is None:
        check_facet_apart(facet, x, y)    # (select_2d checks it with a selection)
    ds = strict_slice(ds, x, y, sel, facet)
    da = get_variable(ds, var)
    rest = [str(d) for d in da.dims if d != facet]
    xname, yname = plot_dims(rest, x, y)
    what = (variables.title("regime") + _method_text(da)) if variables.is_regime(da) \
        else _map_title(da)
    title = titled(title, f"{what}: one panel per {variables.short_label(facet)}",
                   title_context(da, xname, yname, ds.attrs, skip=(facet,)))
    if n == 0:                        # an empty selection: one panel that says so
        fig = Figure(figsize=FIGSIZE, layout="constrained")
        refuse_panel(fig.add_subplot(), empty_text(ds, da, da.values))
        fig.suptitle(title)
        return fig
    ds = ascending(ds, (facet,))     # panels in ascending order of the facet
    panels = [mark_slice(ds.isel({facet: i}), facet, i, n, "facet") for i in range(n)]
    grids = [_grid(get_variable(p, var), xname, yname) for p in panels]
    every = np.stack([g[4] for g in grids])
    cats, scale = categories_or_scale(da, every, log=log, cmap=cmap, var=var)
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
        frame = make_frame(xname, yname, xv, yv, nrows=values.shape[0])
        if cats is not None:
            _, counts = draw_categorical(ax, frame, values.astype(float), *cats)
        else:
            mesh, counts = draw_numeric(ax, frame, values.astype(float), scale)
            counts = {**counts, "drawn": values.size - sum(counts.values())}
        totals = counts if totals is None else (
            totals + counts if cats is not None else
            {k: totals.get(k, 0) + v for k, v in counts.items()})
        bottom = i + ncols >= n            # no panel below it
        dress_axes(ax, frame, xlabel=bottom, ylabel=i % ncols == 0)
        if bottom:
            ax.xaxis.set_tick_params(labelbottom=True)
        pda = get_variable(panel, var)
        # a strip has no boundary to draw: no boundary traced for it either
        bnd = panel_boundary(boundary, panel, facet) if yname is not None else None
        for h in overlay_boundary(ax, bnd, frame, pda):
            handles_by_label.setdefault(h.get_label(), h)
        say_empty(ax, empty_text(panel, pda, values), width=40)
        ax.set_title(f"{panel_letter(i)} "
                     + value_text(facet, float(panel[facet].values), panel[facet].attrs),
                     fontsize="medium")
    for j in range(n, nrows * ncols):
        axes[j // ncols][j % ncols].remove()
    if cats is not None:
        handles = category_handles(totals, *cats)
    else:
        drawn = totals.pop("drawn")
        handles = numeric_handles(totals, every.size, scale, da, drawn)
        if scale.norm is not None:
            add_colorbar(fig, ScalarMappable(norm=scale.norm, cmap=scale.cmap), scale, da,
                         axes.ravel()[:n].tolist())
    handles += list(handles_by_label.values())
    add_legend(axes[0][0], handles, own=True, fig=fig)
    fig.suptitle(title)
    return fig
