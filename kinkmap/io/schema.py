"""The map schema (format version 1): what a kinkmap map holds, the check of a Dataset
against it, and its flag codes decoded.

A map's global attributes ``kinkmap_format`` (:data:`FORMAT_NAME`),
``kinkmap_format_version`` (:data:`FORMAT_VERSION`) and ``kinkmap_version``; its variables'
dtypes (int8 flags with CF ``flag_values``/``flag_meanings``, bool ``kink*``, float64
else: the flag and bool outputs of :mod:`kinkmap.variables`); the bookkeeping a zarr store
adds (:data:`ZARR_COMPLETE`, :data:`ZARR_DONE`, :data:`ZARR_SWEEP`); a map's shape and
methods in words. The package docstring of :mod:`kinkmap.io` states the schema in full.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import numpy as np
import xarray as xr

from .. import checks, variables
from ..solvers import METHODS

FORMAT_NAME = "kinkmap-map"
FORMAT_VERSION = 1

ZARR_COMPLETE = "kinkmap_complete"    # group attribute, True once every chunk is written
ZARR_DONE = "kinkmap_done"            # sweep stores: int8 per chunk, 1 once it is written
ZARR_SWEEP = "kinkmap_sweep"          # sweep stores: fingerprint and layout (a dict)

# The outputs that are not float64, longest name first (kink_mismatch before kink).
_TYPED = sorted((v for v in variables.VARIABLES.values()
                 if v.kind in ("output", "comparison") and np.dtype(v.dtype) != np.float64),
                key=lambda v: -len(v.name))


def typed_output(name: Hashable) -> variables.Variable | None:
    """The flag or bool output whose name `name` starts with (None: a float64 variable)."""
    return next((v for v in _TYPED if str(name).startswith(v.name)), None)


def _is_regime(name: Hashable) -> bool:
    v = typed_output(name)
    return v is not None and v.flags == variables.REGIME_FLAGS


def _is_kink(name: Hashable) -> bool:
    v = typed_output(name)
    return v is not None and v.name == "kink"


def schema_problems(ds: xr.Dataset, *, reading: bool) -> list[str]:
    """Every way ``ds`` departs from the map schema (empty list if it conforms)."""
    attrs = ds.attrs
    if attrs.get("kinkmap_format") != FORMAT_NAME:
        return [f"not a kinkmap map: global attribute kinkmap_format is "
                f"{attrs.get('kinkmap_format')!r}, expected {FORMAT_NAME!r}"]
    problems = []
    version = attrs.get("kinkmap_format_version")
    if isinstance(version, (bool, np.bool_)) or not isinstance(version, (int, np.integer)):
        problems.append(f"global attribute kinkmap_format_version must be an int, "
                        f"got {version!r}")
    elif version > FORMAT_VERSION and reading:
        problems.append(f"kinkmap_format_version {int(version)} is newer than the "
                        f"supported version {FORMAT_VERSION}; upgrade kinkmap")
    elif version != FORMAT_VERSION:
        problems.append(f"kinkmap_format_version must be {FORMAT_VERSION}, "
                        f"got {int(version)}")
    if not isinstance(attrs.get("kinkmap_version"), str):
        problems.append(f"global attribute kinkmap_version must be a str, got "
                        f"{attrs.get('kinkmap_version')!r}")

    methods = attrs.get("methods")
    if methods is not None:
        unknown = [m for m in str(methods).split() if m not in METHODS]
        if not isinstance(methods, str) or not str(methods).split():
            problems.append(f"global attribute methods must name the methods, got {methods!r}")
        elif unknown:
            problems.append(f"global attribute methods names {', '.join(map(repr, unknown))}, "
                            f"not a method of this kinkmap ({', '.join(METHODS)}): written by "
                            "a newer kinkmap, or edited")
    problems += _coordinate_problems(ds)
    # an outcome per point: the regime, or the kink flag alone (the fastest route)
    if not any(_is_regime(name) or _is_kink(name) for name in ds.data_vars):
        problems.append("no regime variable and no kink variable (a data variable named "
                        "'regime', 'regime_*', 'kink' or 'kink_*'); data variables are "
                        f"{sorted(map(str, ds.data_vars))}")
    for name, var in ds.data_vars.items():
        typed = typed_output(name)
        if typed is not None and typed.flags is not None:
            problems += _flag_problems(name, var, typed.flags.values, typed.flags.meanings)
        elif typed is not None:
            if var.dtype != bool:
                problems.append(f"variable {name!r} must be bool, got {var.dtype}")
        elif var.dtype != np.float64:
            problems.append(f"variable {name!r} must be float64, got {var.dtype}")
    return problems


def _coordinate_problems(ds: xr.Dataset) -> list[str]:
    """An empty map, and coordinates no sweep makes: NaN or infinite values, a dimension
    coordinate that is not strictly monotonic (its figure would misplace columns)."""
    problems = []
    empty = [f"{d} has 0 points" for d, n in ds.sizes.items() if n == 0]
    if empty:
        problems.append("the map is empty: " + ", ".join(map(str, empty)))
    for name, var in ds.coords.items():
        if var.dtype.kind != "f" or var.ndim > 1:
            continue
        values = np.asarray(var.values)
        if not np.all(np.isfinite(values)):
            problems.append(f"coordinate {name!r} holds NaN or infinite values")
        elif var.ndim == 1 and values.size > 1 and name in ds.dims:
            step = np.diff(values)
            if not (np.all(step > 0) or np.all(step < 0)):
                problems.append(f"coordinate {name!r} is not strictly monotonic (a repeated "
                                "or out-of-order value)")
    return problems


def _flag_problems(name: Hashable, var: xr.DataArray, values: np.ndarray,
                   meanings: str) -> list[str]:
    """How the flag variable ``var`` departs from int8 codes with CF flag attributes."""
    problems = []
    if var.dtype != np.int8:
        problems.append(f"flag variable {name!r} must be int8, got {var.dtype}")
    got_values = var.attrs.get("flag_values")
    if got_values is None or not np.array_equal(np.atleast_1d(got_values), values) \
            or np.asarray(got_values).dtype != np.int8:
        problems.append(f"flag variable {name!r} must have attribute flag_values = "
                        f"int8 {values.tolist()}, got {got_values!r}")
    if var.attrs.get("flag_meanings") != meanings:
        problems.append(f"flag variable {name!r} must have attribute flag_meanings = "
                        f"{meanings!r}, got {var.attrs.get('flag_meanings')!r}")
    return problems


def unknown_codes(ds: xr.Dataset) -> list[str]:
    """Flag variables holding codes outside their flag_values (checked on loaded data)."""
    out = []
    for name, var in ds.data_vars.items():
        values = var.attrs.get("flag_values")
        if values is None:
            continue
        codes = np.unique(np.asarray(var.values))
        unknown = np.setdiff1d(codes, np.asarray(values))
        if unknown.size:
            out.append(f"variable {name!r} holds codes {unknown.tolist()} outside its "
                       f"flag_values {np.asarray(values).tolist()}")
    return out


# -- a map in words (what an existing file holds, for a refusal) --------------------------

def methods_text(methods: Any) -> str:
    """The ``methods`` attribute as ``"exact, ebm"``."""
    return ", ".join(str(methods).split()) or "?"


# -- decoding ---------------------------------------------------------------------------

def regime_names(da: xr.DataArray) -> xr.DataArray:
    """Decode an int8 flag variable (``regime*``, ``ebm_status*``) into its names.

    Parameters
    ----------
    da : xarray.DataArray
        Integer codes with CF attributes ``flag_values`` and ``flag_meanings``.

    Returns
    -------
    xarray.DataArray
        Same name, dims, coords and attributes (less the flag attributes), str dtype:
        ``flag_meanings.split()[i]`` where ``da == flag_values[i]``. Lazy if `da` is
        dask-backed.

    Raises
    ------
    ValueError
        If `da` is not an integer DataArray with consistent flag attributes, or holds a
        code not listed in ``flag_values`` (raised when computed, for dask data).
    """
    checks.instance("da", da, xr.DataArray, "an xarray.DataArray of flag codes")
    if da.dtype.kind not in "iu":
        raise ValueError(f"da ({da.name!r}) must hold integer flag codes, got {da.dtype}")
    if "flag_values" not in da.attrs or "flag_meanings" not in da.attrs:
        raise ValueError(f"da ({da.name!r}) lacks the flag_values/flag_meanings attributes")
    values = np.atleast_1d(np.asarray(da.attrs["flag_values"]))
    meanings = np.array(str(da.attrs["flag_meanings"]).split())
    if values.ndim != 1 or values.size != meanings.size or np.unique(values).size != values.size:
        raise ValueError(f"da ({da.name!r}) has inconsistent flag attributes: flag_values "
                         f"{values.tolist()}, flag_meanings {meanings.tolist()}")
    order = np.argsort(values)
    values, meanings = values[order], meanings[order]

    def decode(codes: np.ndarray) -> np.ndarray:
        index = np.clip(np.searchsorted(values, codes), 0, values.size - 1)
        unknown = values[index] != codes
        if unknown.any():
            raise ValueError(f"da ({da.name!r}) holds codes {np.unique(codes[unknown]).tolist()} "
                             f"not in flag_values {values.tolist()}")
        return meanings[index]

    out = xr.apply_ufunc(decode, da, dask="parallelized", output_dtypes=[meanings.dtype],
                         keep_attrs=True)
    out.attrs = {k: v for k, v in da.attrs.items() if k not in ("flag_values", "flag_meanings")}
    return out
