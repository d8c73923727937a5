"""The text a figure writes: axis and colour-bar labels with units, numbers with as
many digits as tell them apart, parameter lists, shares, and the salt law a title names
(labels come from :mod:`kinkmap.variables`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from .. import variables
from ..io.cf import length_unit_m
from ..salt import SaltLaw


def axis_label(name: str, da: xr.DataArray | None = None) -> str:
    """The axis label a figure gives coordinate `name`, with units (matplotlib mathtext,
    e.g. ``"salt concentration $\\eta$ (mol/L)"``; see :func:`kinkmap.variables.label`)."""
    return variables.label(name, da.attrs if da is not None else None)


def value_label(da: xr.DataArray) -> str:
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


def number_text(value: float, other: float | None = None) -> str:
    """``%.4g`` of `value`, with more digits if needed to tell it from `other`."""
    for digits in (4, 6, 8, 10, 12, 17):
        text = f"{value:.{digits}g}"
        if other is None or text != f"{other:.{digits}g}":
            return text
    return text


def value_text(name: str, value: float, attrs: Mapping | None = None,
               other: float | None = None) -> str:
    """``"$T$ = 290 K"``: a coordinate's symbol, value and units."""
    units = _units(name, attrs)
    return (f"{variables.short_label(name)} = {number_text(value, other)}"
            + (f" {units}" if units else ""))


def params_text(values: Mapping, names: Sequence[str]) -> str:
    """``"c = 0.01, J = 0"``: the entries of `values` named in `names` that are numbers."""
    return ", ".join(f"{variables.short_label(k)} = {float(values[k]):.4g}" for k in names
                     if k in values and isinstance(values[k], (int, float, np.number)))


def panel_letter(i: int) -> str:
    """``"(a)"``: the letter of panel `i` (0-based) of a figure of several panels, as a
    paper's caption names it; past z, ``"(aa)"``, ``"(ab)"``, ..."""
    letters = "abcdefghijklmnopqrstuvwxyz"
    text = letters[i % 26]
    while i >= 26:
        i = i // 26 - 1
        text = letters[i % 26] + text
    return f"({text})"


def length_note(attrs: Mapping, r=None) -> str:
    """What the length unit ``l`` of a figure's units is: ``"l = 0.55 nm"`` where the
    map fixes it in metres (a physical scene's, else a salt law's), else ``"l = the rod
    radius"`` (r = 1) or ``"l = rod radius / 2"`` (r = 2), or ``"l: the length unit"``
    when r is not one number."""
    metres = length_unit_m(attrs)
    if metres is not None:
        return f"l = {number_text(metres * 1e9)} nm"
    try:
        r = float(r)
    except (TypeError, ValueError):
        return "l: the length unit"
    if not (np.isfinite(r) and r > 0):
        return "l: the length unit"
    return "l = the rod radius" if r == 1.0 else f"l = rod radius / {number_text(r)}"


def percent(n: int, total: int) -> str:
    return f"{100.0 * n / max(total, 1):.3g}%"


def salt_note(attrs: Mapping, fixed: Mapping | None = None) -> str:
    """The salt law a map's eta axis goes through, as a title names it.

    A swept salt parameter's attribute is the law's unused base value: the law is named
    with the slice's value of it (`fixed`, the 0-d coordinates) instead."""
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
