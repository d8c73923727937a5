"""The variable registry: what every coordinate and output of kinkmap *is*.

One :class:`Variable` record per name says its dtype, its CF attributes (``long_name``,
``units``, ``nan_reason``, flag tables), how a figure labels it and what a figure showing
it is titled; a method's own attributes of a variable (its reasons for a NaN) are the
method's (:attr:`kinkmap.solvers.Method.variable_attrs`). Sweeps (:mod:`kinkmap.sweep`),
the boundary tracer, trajectories, the file schema (:mod:`kinkmap.io`), the plots and the
CLI read it; nothing else restates it. The records themselves are in
:mod:`kinkmap._variable_table`, below the methods (their trajectories read them); this
module adds what needs the method registry: the names and each method's attributes.

Names
-----
A map computed by one method names its variables by their base name (``omega``); a map of
several methods suffixes each with the method (``omega_ebm``). :func:`variable_name` builds
such a name and :func:`split_name` takes it apart.

Units
-----
Lengths are in the scene's length unit ``l`` (the seed's r = 1; its size in metres is the
salt model's ``length_unit``), so curvature D is in 1/l and the interfacial factor
sigma1 = sigma/A (seed Eq. 9) in 1/l^3. In memory the ``units`` attribute carries these,
so that ``ds[name].plot()`` labels the axes in the scene's unit. In a file (UDUNITS reads
``l`` as the litre) ``units`` are UDUNITS' and ``scene_units`` keeps the unit in ``l``
(:mod:`kinkmap.io.cf`); :data:`LENGTH_UNIT_NOTE`, the files' ``comment``, says so.
Quantities without dimension have units "1".
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from ._variable_table import (BOUNDARY_REASON_FLAGS, COORDINATES, EBM_STATUS_FLAGS,
                              LENGTH_UNIT_NOTE, RECORDS, REGIME_FLAGS, RK4_STATUS_FLAGS,
                              VARIABLES, Flags, Variable)
from .checks import suggest
from .solvers import METHODS

__all__ = [
    "Flags", "Variable", "VARIABLES", "COORDINATES", "REGIME_FLAGS", "EBM_STATUS_FLAGS",
    "RK4_STATUS_FLAGS", "BOUNDARY_REASON_FLAGS", "LENGTH_UNIT_NOTE", "get", "attrs_for",
    "dtype_of", "flags_of", "label", "short_label", "title", "split_name", "variable_name",
    "is_flag", "is_regime",
]


def split_name(var) -> tuple[str, str | None]:
    """A variable's base name and method: ``"omega_ebm"`` -> ``("omega", "ebm")``.

    Parameters
    ----------
    var : str
        A variable name, with or without a method suffix.

    Returns
    -------
    (str, str or None)
        The registered base name and the method, or ``(var, None)`` if `var` is itself
        registered or carries no suffix of a registered method on a registered base.

    Examples
    --------
    >>> split_name("kappa_max_rk4"), split_name("kappa_max"), split_name("reason_ebm")
    (('kappa_max', 'rk4'), ('kappa_max', None), ('reason', 'ebm'))
    """
    var = str(var)
    if var in RECORDS:
        return var, None
    for m in METHODS:
        base = var[: -len(m) - 1]
        if var.endswith("_" + m) and base in RECORDS:
            return base, m
    return var, None


def variable_name(base: str, method: str, single: bool) -> str:
    """The name of output `base` of `method`: `base` in a one-method map, else suffixed.

    Examples
    --------
    >>> variable_name("omega", "ebm", single=True), variable_name("omega", "ebm", False)
    ('omega', 'omega_ebm')
    """
    return base if single else f"{base}_{method}"


def get(name) -> Variable:
    """The registered :class:`Variable` of `name` (a method suffix is allowed).

    Raises
    ------
    ValueError
        If neither `name` nor its base is registered.
    """
    base, _ = split_name(name)
    try:
        return RECORDS[base]
    except KeyError:
        raise ValueError(f"unknown variable {name!r}{suggest(name, RECORDS)}; registered: "
                         f"{', '.join(RECORDS)}") from None


def attrs_for(var, method: str | None = None) -> dict:
    """The attributes written with variable `var` (CF ``long_name``, ``units``, ...).

    Parameters
    ----------
    var : str
        A registered variable or coordinate, with or without a method suffix.
    method : str, optional
        The method that computed it when `var` has no suffix (a one-method map): picks the
        method's own ``nan_reason`` where it has one.

    Returns
    -------
    dict
        ``long_name``, ``units`` and, as they apply, ``description``, ``nan_reason``,
        ``flag_values`` (int8) and ``flag_meanings``; a suffixed name also gets
        ``method``.
    """
    base, suffix = split_name(var)
    attrs = get(base).cf_attrs()
    by = METHODS.get(suffix or method)
    if by is not None:
        attrs.update(by.variable_attrs.get(base, {}))
    if suffix is not None:
        attrs["method"] = suffix
    return attrs


def dtype_of(var) -> np.dtype:
    """The dtype of variable `var` (float64 for names not registered)."""
    base, _ = split_name(var)
    return np.dtype(RECORDS[base].dtype if base in RECORDS else np.float64)


def flags_of(var) -> Flags | None:
    """The flag table of variable `var`, None if it is not a registered flag variable."""
    base, _ = split_name(var)
    return RECORDS[base].flags if base in RECORDS else None


def _tex_units(units: str) -> str:
    """``1/l^3`` -> ``1/l$^3$`` (mathtext exponents), leaving other text as is."""
    out = []
    for i, part in enumerate(units.split("^")):
        if i == 0:
            out.append(part)
            continue
        digits = len(part) - len(part.lstrip("-0123456789"))
        out.append(f"$^{{{part[:digits]}}}$" if digits > 1 else f"$^{part[:digits]}$")
        out.append(part[digits:])
    return "".join(out)


def _units_text(units: str | None, tex: bool) -> str:
    if units is None:
        return ""
    if units == "1":
        return " (dimensionless)"
    return f" ({_tex_units(units) if tex else units})"


def short_label(name, *, tex: bool = True) -> str:
    """How a figure (``tex=True``: mathtext) or plain text writes `name`: ``$\\sigma_1$``.

    Names that are not registered are returned as they are.
    """
    base, _ = split_name(name)
    v = RECORDS.get(base)
    if v is None:
        return base
    if tex:
        return v.symbol or v.description or v.name
    return v.text or (v.symbol if v.symbol and "$" not in v.symbol else v.name)


def label(name, attrs: Mapping | None = None, *, tex: bool = True) -> str:
    """An axis or colour-bar label with units: ``"interfacial factor $\\sigma_1$ (1/l$^3$)"``.

    Parameters
    ----------
    name : str
        A coordinate or variable, with or without a method suffix.
    attrs : mapping, optional
        The variable's attributes, used for a name that is not registered (its ``units``).
    tex : bool, default True
        Matplotlib mathtext (Greek letters, exponents) for figures; plain text otherwise
        (``"interfacial factor sigma1 (1/l^3)"``).

    Returns
    -------
    str
        ``"<description> <symbol> (<units>)"``; "(dimensionless)" for units "1".
    """
    base, _ = split_name(name)
    v = RECORDS.get(base)
    if v is None:
        units = dict(attrs or {}).get("units")
        return f"{base}{_units_text(units, tex)}"
    if v.symbol or not v.description:
        text = f"{v.description} {short_label(base, tex=tex)}".lstrip()
    else:
        text = v.description
    return f"{text}{_units_text(v.units, tex)}"


def title(name, attrs: Mapping | None = None) -> str:
    """The title of a figure showing `name` (its ``long_name`` if it has no title)."""
    base, _ = split_name(name)
    v = RECORDS.get(base)
    if v is not None:
        return v.title or v.long_name
    return str(dict(attrs or {}).get("long_name", name))


def is_flag(da: xr.DataArray) -> bool:
    """Whether `da` holds CF flag codes (has ``flag_values`` and ``flag_meanings``)."""
    return "flag_values" in da.attrs and "flag_meanings" in da.attrs


def is_regime(da: xr.DataArray) -> bool:
    """Whether `da` holds regime codes (the flag table of :data:`REGIME_FLAGS`)."""
    return is_flag(da) and str(da.attrs["flag_meanings"]) == REGIME_FLAGS.meanings
