"""What a map's cells hold, in colour: categories (regimes, flags, bools) with fixed
colours and their shares, numbers on a linear or log colour scale with the values it
cannot show (<= 0 on a log scale, +inf, -inf) in colours of their own, counted apart
from NaN."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import matplotlib
import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize, to_rgb
from matplotlib.patches import Patch
from matplotlib.ticker import NullLocator

from .frame import Frame, draw_cells, note_handle
from .labels import number_text, percent, value_label
from .style import NAN_COLOR, categories

# colours for values a colour scale cannot show; the ones farthest from the colormap win
_SPECIAL_CANDIDATES = ("#e7298a", "#00d2ff", "#ff7f00", "#1f78b4", "#33a02c", "#e31a1c",
                       "#000000", "#a6761d")


def draw_categorical(ax, frame: Frame, codes, names, colors):
    """Draw integer codes 0..n-1 with fixed colours; returns (mesh, count per code)."""
    n = len(names)
    cmap = ListedColormap(list(colors)[:n]).with_extremes(bad=NAN_COLOR)
    norm = BoundaryNorm(np.arange(-0.5, n + 0.5), n)
    codes = np.asarray(codes, dtype=float)
    mesh = draw_cells(ax, frame, np.ma.masked_invalid(codes), cmap=cmap, norm=norm)
    ok = np.isfinite(codes)
    counts = np.bincount(codes[ok].astype(int), minlength=n)[:n]
    return mesh, counts


def category_handles(counts, names, colors, *, shares: bool = True) -> list:
    """Legend patches for the codes present, with their share of the finite cells."""
    total = int(np.sum(counts))
    handles = []
    for code in np.flatnonzero(counts):
        label = f"{names[code]} ({percent(counts[code], total)})" if shares else names[code]
        handles.append(Patch(facecolor=colors[code], edgecolor="0.6", linewidth=0.5,
                             label=label))
    return handles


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
    shown = finite[finite > 0] if log else finite
    # values of both signs (a signed error, omega_rel_error_*): a diverging map centred on
    # 0 (pale yellow there, apart from the grey of a cell with no value)
    signed = bool(not log and shown.size and shown.min() < 0 < shown.max())
    default = "magma" if var == "ebm_error" else ("RdYlBu_r" if signed else "viridis")
    colormap = _colormap(cmap or default).with_extremes(bad=NAN_COLOR)
    norm, constant = None, None
    if shown.size:
        lo, hi = float(shown.min()), float(shown.max())
        if signed:
            reach = max(-lo, hi)
            norm = Normalize(-reach, reach)     # centred on 0, whatever the colour map
        elif lo == hi:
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


def draw_numeric(ax, frame: Frame, values, scale: _Scale):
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
    mesh = draw_cells(ax, frame, np.ma.masked_where(hidden, values), cmap=scale.cmap, norm=norm)
    mesh.set_label("values")
    for kind in ("nonpositive", "+inf", "-inf"):
        mask = masks.get(kind)
        if mask is not None and mask.any():
            # one colour for its cells (a placeholder value: pcolormesh hides infinities)
            layer = draw_cells(ax, frame, np.ma.masked_where(~mask, np.full(values.shape, 0.5)),
                               cmap=ListedColormap([scale.specials[kind]]),
                               norm=Normalize(0.0, 1.0))
            layer.set_label(kind)
    return mesh, {k: int(np.count_nonzero(m)) for k, m in masks.items()}


def numeric_handles(counts: Mapping, total: int, scale: _Scale, da: xr.DataArray,
                    drawn: int) -> list:
    """Legend entries of a numeric map: what has no value (NaN) and, counted apart,
    what the scale cannot show; a constant map's one value."""
    handles = []
    if counts.get("nan"):
        reason = da.attrs.get("nan_reason") or "undefined"
        handles.append(Patch(facecolor=NAN_COLOR, edgecolor="0.6",
                             label=f"no value ({percent(counts['nan'], total)}): {reason}"))
    n = counts.get("nonpositive", 0)
    if n:
        what = "= 0" if scale.zero_only else "<= 0"
        handles.append(Patch(facecolor=scale.specials["nonpositive"], edgecolor="0.6",
                             label=f"{n} value{'s' * (n != 1)} {what} "
                                   f"({percent(n, total)}): a log scale cannot show "
                                   f"{'them' if n != 1 else 'it'}"))
    for kind in ("+inf", "-inf"):
        if counts.get(kind):
            handles.append(Patch(facecolor=scale.specials[kind], edgecolor="0.6",
                                 label=f"{counts[kind]} value"
                                       f"{'s' * (counts[kind] != 1)} {kind} "
                                       f"({percent(counts[kind], total)})"))
    if scale.constant is not None and drawn:
        handles.append(note_handle(f"constant: all {drawn} drawn values are "
                                   f"{number_text(scale.constant)}"))
    return handles


def add_colorbar(fig, mappable, scale: _Scale, da: xr.DataArray, ax):
    """The colour bar of a numeric map (none when nothing has a value); a constant map's
    has one tick, its value."""
    if scale.norm is None:
        return None
    cbar = fig.colorbar(mappable, ax=ax, location="right", pad=0.02, shrink=0.9)
    cbar.set_label(value_label(da))
    if scale.constant is not None:
        cbar.set_ticks([scale.constant], labels=[number_text(scale.constant)])
        cbar.ax.yaxis.set_minor_locator(NullLocator())
    elif scale.log:
        ticks = log_ticks(scale.norm.vmin, scale.norm.vmax)
        if ticks is not None:
            cbar.set_ticks(ticks, labels=[number_text(t) for t in ticks])
    return cbar


def log_ticks(lo: float, hi: float, least: int = 3):
    """Labelled ticks for a log scale on [lo, hi] (0 < lo < hi) that spans too few
    decades for matplotlib's (one per decade): 1, 2, 5 times the powers of ten, or 1 to
    9 times, whichever first gives `least` ticks in the range; None when the decades
    alone give `least` (matplotlib's ticks are then right). A range narrower than
    that gets `least` ticks spaced evenly in log from lo to hi."""
    low, high = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    decades = [10.0 ** k for k in range(low, high + 1)]
    for subs in ((1,), (1, 2, 5), (1, 2, 3, 4, 5, 6, 7, 8, 9)):
        ticks = [m * d for d in decades for m in subs if lo <= m * d <= hi]
        if len(ticks) >= least:
            return None if subs == (1,) else ticks
    return [float(t) for t in np.geomspace(lo, hi, least)]


def categories_or_scale(da: xr.DataArray, values, *, log, cmap, var):
    """(categories or None, scale or None) of a variable from all the values drawn."""
    cats = categories(da)
    if cats is not None:
        return cats, None
    return None, _numeric_scale(values, str(da.name), log=log, cmap=cmap, var=var)
