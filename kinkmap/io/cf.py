"""CF metadata on disk: a map's or a boundary's attributes as CF tools (cfchecks, the
IOOS compliance checker, UDUNITS through cf_units) read them, and back.

In memory kinkmap writes units in the scene's length unit ``l`` (``"1/l"`` for a
curvature, ``"1/l^3"`` for sigma1), which is what a figure should say; but ``l`` is the
litre to UDUNITS. So a file carries, for every variable whose unit involves ``l``:

* ``scene_units``: the unit in ``l``, as in memory;
* ``units``: the same in UDUNITS, in metres where the map fixes ``l`` (a global
  ``physical_length_unit_m`` of a :class:`kinkmap.units.PhysicalScene`, else a salt
  law's ``salt_length_unit``): ``"(5.5e-10 m)-1"`` for 1/l; else ``"1"``, the values
  being pure numbers in a unit the file's ``comment`` explains.

A bool variable (stored as int8 0/1 with xarray's ``dtype = "bool"``) also carries
``flag_values = [0, 1]`` and ``flag_meanings = "no_kink kink"``. Coordinates are
written without ``_FillValue`` (they are never missing: the schema refuses NaN ones),
as CF requires. There is no ``axis``: CF reserves X, Y, Z and T for longitude,
latitude, height and time, and a curvature axis is none of them; and ``standard_name``
only where the CF table has one (``status_flag`` on the status variables of
:mod:`kinkmap.variables`). :func:`encode` makes these attributes on writing,
:func:`decode` restores the in-memory ones on reading (the ``units = "1"`` plus
``scene_units`` of kinkmap 0.1.0's files included).
"""

from __future__ import annotations

import re
from collections.abc import Hashable, Mapping

import numpy as np
import xarray as xr

from .schema import typed_output

__all__ = ["LENGTH_UNIT_ATTRS", "length_unit_m", "udunits", "encode", "decode",
           "coordinate_encoding"]

LENGTH_UNIT_ATTRS = ("physical_length_unit_m", "salt_length_unit")
"""Global attributes that fix the scene's length unit l in metres, the first present
wins (a physical scene's, then a salt law's)."""

SCENE_UNITS = "scene_units"
_IN_L = re.compile(r"^(?P<inverse>1/)?l(\^(?P<power>[1-9]))?$")   # l, 1/l, 1/l^3


def length_unit_m(attrs: Mapping) -> float | None:
    """The scene's length unit l in metres that the global attributes `attrs` fix (None
    if none does: a map of dimensionless numbers, or one whose length unit is swept)."""
    for name in LENGTH_UNIT_ATTRS:
        value = attrs.get(name)
        if isinstance(value, (int, float, np.integer, np.floating)) \
                and not isinstance(value, (bool, np.bool_)) and np.isfinite(value) \
                and value > 0:
            return float(value)
    return None


def udunits(scene_units: str, length_m: float | None) -> str:
    """`scene_units` in UDUNITS syntax: a power of ``l`` as a power of `length_m` metres
    (``"1/l^3"``, 5.5e-10 -> ``"(5.5e-10 m)-3"``), or ``"1"`` with no length in metres;
    a unit without ``l`` as it is (``"mol/L"``), ``""`` as ``"1"``.

    Examples
    --------
    >>> udunits("1/l", 5.5e-10), udunits("l", 1e-09), udunits("1/l^3", None)
    ('(5.5e-10 m)-1', '1e-09 m', '1')
    >>> udunits("mol/L", 1e-09), udunits("", None)
    ('mol/L', '1')
    """
    match = _IN_L.match(scene_units.strip())
    if match is None:
        return scene_units.strip() or "1"
    if length_m is None:
        return "1"
    power = int(match["power"] or 1) * (-1 if match["inverse"] else 1)
    metres = f"{float(length_m)!r} m"
    return metres if power == 1 else f"({metres}){power}"


def _bool_meanings(name: Hashable) -> str:
    typed = typed_output(name)
    base = typed.name if typed is not None else str(name)
    return f"no_{base} {base}"


def encode(ds: xr.Dataset) -> xr.Dataset:
    """`ds` (a map or a boundary, as in memory) with the attributes of its file.

    A shallow copy: no data is copied, `ds` is not changed. Encoding twice gives the
    same attributes (``scene_units`` is read before ``units``).
    """
    out = ds.copy(deep=False)
    length = length_unit_m(ds.attrs)
    for name, var in out.variables.items():
        attrs = dict(var.attrs)
        scene = attrs.get(SCENE_UNITS, attrs.get("units"))
        if isinstance(scene, str):
            cf = udunits(scene, length)
            if cf != scene:
                attrs[SCENE_UNITS] = scene
            attrs["units"] = cf
        if var.dtype == bool:
            attrs["flag_values"] = np.array([0, 1], dtype=np.int8)
            attrs["flag_meanings"] = _bool_meanings(name)
        var.attrs = attrs
    return out


def decode(ds: xr.Dataset) -> xr.Dataset:
    """The attributes of a file's Dataset `ds` as in memory, in place (and returned): the
    ``scene_units`` become the ``units``, a bool's flag attributes are dropped."""
    for name, var in ds.variables.items():
        if SCENE_UNITS in var.attrs:
            var.attrs["units"] = var.attrs.pop(SCENE_UNITS)
        if var.dtype == bool and var.attrs.get("flag_meanings") == _bool_meanings(name):
            var.attrs.pop("flag_meanings")
            var.attrs.pop("flag_values", None)
    return ds


def coordinate_encoding(ds: xr.Dataset) -> dict:
    """``{name: {"_FillValue": None}}`` for every coordinate of `ds`: CF forbids a fill
    value on a coordinate variable (xarray writes NaN on float ones by default)."""
    return {name: {"_FillValue": None} for name in ds.coords}
