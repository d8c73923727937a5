"""The colours figures give regimes, flags and methods, and the two functions every
figure asks for a method's legend label and line style (:func:`method_label`,
:func:`method_style`)."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap

from .. import _codes, variables
from ..solvers import METHODS

REGIME_COLORS = {
    "oscillation": "#c6dbef",   # pale blue      (CIE L* 87)
    "kink": "#e6550d",          # orange         (L* 55)
    "equilibrium": "#1b7837",   # green          (L* 44)
    "separatrix": "#54278f",    # purple         (L* 28)
    "unresolved": "#a6a6a6",    # grey           (L* 68)
    "invalid": "#1a1a1a",       # near black     (L* 9)
}
"""Colour of each regime, in code order, used by every figure (keys: ``kinkmap._codes.REGIME_NAMES``).
Their lightnesses lie at least 11 apart in CIE L*, so that the regimes stay apart in
greyscale (a print, a colour-blind reader); oscillation and kink, the two of nearly every
map, are 31 apart."""

NAN_COLOR = "#ececec"
"""Colour of a cell with no value (NaN)."""

_FLAG_COLORS = ("#66c2a5", "#fc8d62", "#8da0cb", "#e78ac3", "#a6d854", "#ffd92f",
                "#e5c494", "#b3b3b3")


def method_label(name: str) -> str:
    """The legend label of method `name` (its :attr:`~kinkmap.solvers.Method.label`,
    ``"RK4"``); an unknown name is its own label."""
    method = METHODS.get(name)
    return method.label if method is not None else name


def method_style(name: str) -> dict:
    """The line style of method `name`'s curves (matplotlib ``plot`` keywords: colour,
    line style and width, alpha), a new dict the caller may change; ``{}`` (matplotlib's
    defaults) for an unknown name."""
    method = METHODS.get(name)
    return dict(method.style) if method is not None else {}


def regime_colormap() -> tuple[ListedColormap, BoundaryNorm]:
    """The categorical colormap and norm of regime codes 0..5 (:data:`REGIME_COLORS`)."""
    cmap = ListedColormap([REGIME_COLORS[n] for n in _codes.REGIME_NAMES], name="regimes")
    norm = BoundaryNorm(np.arange(-0.5, len(_codes.REGIME_NAMES) + 0.5),
                        len(_codes.REGIME_NAMES))
    return cmap, norm


def flag_tables(da: xr.DataArray):
    """(names, colours) of the codes 0..n-1 of a regime or flag variable (its
    ``flag_values``, ``flag_meanings``): a regime in :data:`REGIME_COLORS`."""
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


def categories(da: xr.DataArray):
    """(names, colours) of a regime, flag or bool variable; None for numbers."""
    if da.dtype == bool:
        base = variables.split_name(da.name)[0]
        names = [f"not {base}", base] if base == "kink" else ["false", "true"]
        # kink in its regime colour; "not kink" neutral (it is several regimes)
        colors = ["#f7f7f7", REGIME_COLORS["kink"]] if base == "kink" else \
            ["#f7f7f7", "#4d4d4d"]
        return names, colors
    if variables.is_flag(da):
        return flag_tables(da)
    return None
