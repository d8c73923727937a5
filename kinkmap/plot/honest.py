"""What keeps a figure honest: its title names the slice it draws (:func:`titled`), an
empty figure says why (:func:`why_empty`), and cells are drawn in ascending order of
their coordinates (:func:`ascending`)."""

from __future__ import annotations

import re
import textwrap
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .. import _codes, checks, variables
from .arguments import check_arguments, check_dim
from .labels import length_note, number_text, params_text, percent, salt_note, value_text
from .lookup import data_variable, get_variable
from .slices import SLICE
from .style import categories


def _slice_coords(coords) -> dict:
    """The scalar coordinates of `coords` marked as a slice by :func:`select_2d`."""
    return {str(k): v for k, v in coords.items() if v.ndim == 0 and SLICE in v.attrs}


def _slice_text(name: str, coord: xr.DataArray) -> str:
    """``"$T$ = 290 K (first of 3 values)"``: one fixed coordinate of a slice."""
    how = str(coord.attrs[SLICE])
    i, n = int(coord.attrs[f"{SLICE}_index"]), int(coord.attrs[f"{SLICE}_size"])
    value = float(coord.values)
    if how.startswith("nearest:"):
        asked = float(how.split(":", 1)[1])
        return (f"{value_text(name, value, coord.attrs, other=asked)} (grid value nearest "
                f"the selected {number_text(asked, value)}; {i + 1} of {n})")
    if how == "first":
        return f"{value_text(name, value, coord.attrs)} (first of {n} values)"
    return f"{value_text(name, value, coord.attrs)} ({i + 1} of {n} values)"


_PARAMS = ("c", "J", "r", "sigma1", "eta")


def title_context(da: xr.DataArray, xname, yname, attrs: Mapping | None = None, *,
                  skip: Sequence[str] = ()) -> str:
    """A title's further lines: the slice (every coordinate a selection fixed, with its
    value and units), the scalar parameters, and the salt law (noting illustrative
    defaults) when an axis is eta. Coordinates in `skip` are left out."""
    marked = {k: v for k, v in _slice_coords(da.coords).items() if k not in skip}
    scalars = {str(k): v.values[()] for k, v in da.coords.items()
               if v.ndim == 0 and k not in marked and k not in skip}
    # a fixed coordinate that is no model parameter (e.g. one the caller selected)
    others = [f"{value_text(k, float(v), da.coords[k].attrs)}" for k, v in scalars.items()
              if k not in _PARAMS and isinstance(v, (int, float, np.number))
              and np.isfinite(v)]
    attrs = attrs if attrs is not None else da.attrs
    lines = []
    if marked:
        lines.append("slice: " + ", ".join(_slice_text(k, v) for k, v in marked.items()))
    extra = ", ".join(p for p in (params_text(scalars, _PARAMS), ", ".join(others),
                                  length_note(attrs, scalars.get("r"))) if p)
    text = "".join(f"\n{line}" for line in lines) + (f"\n{extra}" if extra else "")
    if "eta" in (xname, yname):
        fixed = {str(k): v.values[()] for k, v in da.coords.items() if v.ndim == 0}
        note = salt_note(attrs, fixed)
        # a named law gets a line of its own; the default's note stays where it was
        text += ("; " if note.startswith("salt model Eq. 12, illustrative") and extra
                 else "\n") + note
    return text


def titled(title: str | None, default: str, context: str) -> str:
    """The title a figure shows: its `default` or the caller's `title`, followed in
    either case by `context` (the lines of :func:`title_context`: the slice, the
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
        names.append(data_variable(ds, "regime"))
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
    names = str(regime.attrs.get("flag_meanings", variables.REGIME_FLAGS.meanings)).split()
    counts = np.bincount(codes[(codes >= 0) & (codes < len(names))].astype(int),
                         minlength=len(names))
    parts = [f"{names[i]} {percent(counts[i], codes.size)}"
             for i in np.argsort(-counts, kind="stable") if counts[i]]
    return f"{regime.name}: {', '.join(parts)}"


def empty_text(ds: xr.Dataset, da: xr.DataArray, values) -> str | None:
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
    if categories(da) is not None or not np.all(np.isnan(values.astype(float))):
        return None
    reason = da.attrs.get("nan_reason") or "undefined"
    shares = "; ".join(_regime_shares(r) for r in regimes)
    return (f"no value at any of the {values.size:,} points: {reason}"
            + (f" ({shares})" if shares else ""))


def say_empty(ax, text: str | None, width: int = 60) -> None:
    """Write `text` (why the axes show nothing) across the middle of `ax`."""
    if text:
        # no line break inside "0 < |D| < 1/r" (non-breaking spaces while wrapping)
        kept = re.sub(r" ([<>]=?|=) ", "\xa0\\1\xa0", text)
        lines = textwrap.fill(kept, width).replace("\xa0", " ")
        ax.text(0.5, 0.5, lines, ha="center", va="center",
                transform=ax.transAxes, fontsize="medium", color="0.15", zorder=10,
                bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.9,
                      "edgecolor": "0.6"})


def refuse_panel(ax, text: str) -> None:
    """An empty panel that says why it is empty."""
    ax.set_axis_off()
    lines = "\n".join(textwrap.fill(part, 44) for part in text.split("\n"))
    ax.text(0.5, 0.5, lines, ha="center", va="center", transform=ax.transAxes,
            fontsize="small", color="0.25")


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
    check_arguments(ds, var=var, dims=(("facet", facet),))
    if facet is None:
        da = get_variable(ds, var)
        reason = empty_text(ds, da, da.values)
        return None if reason is None else f"the figure is empty: {reason}"
    facet = check_dim(ds, facet, "facet")
    n = ds.sizes[facet]
    if n == 0:
        return (f"the figure is empty: no points to draw: {facet} has no values (an empty "
                "selection)")
    by_reason = {}
    for i in range(n):
        panel = ds.isel({facet: i})
        pda = get_variable(panel, var)
        reason = empty_text(panel, pda, pda.values)
        if reason is not None:
            by_reason.setdefault(reason, []).append(number_text(float(panel[facet].values)))
    empty = sum(map(len, by_reason.values()))
    if not empty:
        return None
    if empty == n and len(by_reason) == 1:
        return f"the figure is empty: {next(iter(by_reason))}"
    return (f"{empty} of {n} panels are empty: "
            + "; ".join(f"{facet} = {', '.join(at)}: {reason}"
                        for reason, at in by_reason.items()))


def ascending(da: xr.DataArray, dims) -> xr.DataArray:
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
            raise ValueError(f"coordinate {d} repeats the value {number_text(float(twice))}; a "
                             f"figure cannot draw two cells at one coordinate: drop the "
                             f"repeats first (ds.drop_duplicates({d!r}))")
        if np.any(np.diff(order) != 1):
            da = da.isel({d: order})
    return da
