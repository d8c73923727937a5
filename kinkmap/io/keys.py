"""Job keys: the identity of what a job writes, and the one canonical hash.

An output carries the key of the job that wrote it (:data:`JOB_ATTR`), so that the same
job may replace it and nothing else (:mod:`kinkmap.io.overwrite`). A key is a digest of
the inputs that decide the output's content, in the one canonical JSON form
(:func:`canonical_json`, :func:`canonical_digest`) that checkpoint fingerprints share;
numbers by their exact repr, arrays by :func:`array_digest`. A map's key
(:func:`map_job`) comes from its coordinates, variables and attributes, or from the
request a sweep recorded (:func:`mark_job`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr

from .schema import ZARR_COMPLETE, ZARR_SWEEP

JOB_ATTR = "kinkmap_job"
"""The attribute (netCDF/zarr global attribute, PNG text chunk) holding an output's job key."""

# Attributes that do not decide a map's content: when and by which version it was written,
# its key, bookkeeping of stores, and prose.
_NOT_IDENTITY = ("history", "kinkmap_version", JOB_ATTR, ZARR_COMPLETE, ZARR_SWEEP, "title",
                 "comment", "Conventions")


def _jsonable(value: Any) -> Any:
    """A JSON form of `value` for :func:`canonical_json`: exact numbers, numeric arrays
    (and lazy axes) by shape and :func:`array_digest`, other arrays as lists."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
        # numbers by digest: a key costs no memory that grows with an array
        return {"dtype": value.dtype.str, "shape": list(value.shape),
                "sha256": array_digest(value)}
    if isinstance(value, np.ndarray):
        return {"dtype": value.dtype.str, "shape": list(value.shape),
                "values": value.tolist()}
    if hasattr(value, "block") and hasattr(value, "shape"):
        # a lazy axis: as asked for (its values may differ in the last bit on another CPU)
        spec = value.spec()
        if spec is not None:
            return spec
        return {"dtype": "<f8", "shape": list(value.shape), "sha256": array_digest(value)}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"type": type(value).__name__,
                **{f.name: getattr(value, f.name) for f in dataclasses.fields(value)}}
    if isinstance(value, Mapping):
        return {str(k): v for k, v in value.items()}
    if isinstance(value, (set, frozenset)):
        return sorted(value, key=repr)
    if isinstance(value, tuple):
        return list(value)
    return repr(value)


def canonical_json(obj: Any) -> str:
    """`obj` as canonical JSON text: keys sorted, no spaces, ASCII only.

    What JSON cannot hold is turned into JSON by :func:`_jsonable` (numpy arrays by
    dtype, shape and :func:`array_digest`, numpy scalars by value, dataclasses by their
    fields, paths as str, sets sorted; anything else by its repr). For an `obj` of JSON
    types only (dicts with str keys, lists, str, numbers, bools, None) it is
    ``json.dumps(obj, sort_keys=True, separators=(",", ":"))``, so equal objects give
    equal text on every machine.

    Examples
    --------
    >>> canonical_json({"b": [1, 2.5], "a": None})
    '{"a":null,"b":[1,2.5]}'
    """
    return json.dumps(obj, sort_keys=True, default=_jsonable, separators=(",", ":"))


def canonical_digest(obj: Any) -> str:
    """sha256 (64 hex digits) of :func:`canonical_json` of `obj`: the one hash of job keys
    (:func:`job_key`) and checkpoint fingerprints.

    >>> canonical_digest({"a": 1}) == canonical_digest({"a": 1})
    True
    """
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()


def job_key(kind: str, identity: Any) -> str:
    """The key of one job: ``"kind:hex"``, the first 20 hex digits of
    :func:`canonical_digest` of its JSON-able `identity`.

    Two calls with equal identities (the inputs that decide the output's content) get the
    same key, so a job may replace the output it wrote before and nothing else. Numbers
    enter exactly (a float by its shortest round-trip repr), numpy arrays by dtype, shape
    and values, dataclasses (a salt law) by their fields.

    Parameters
    ----------
    kind : str
        What the job writes (``"map"``, ``"figure"``, ``"boundary"``, ...).
    identity : JSON-able
        The inputs that decide the output (dicts, lists, numbers, str, numpy arrays,
        dataclasses).

    Returns
    -------
    str

    Examples
    --------
    >>> job_key("sweep", {"D": [0.1, 0.2]}) == job_key("sweep", {"D": [0.1, 0.2]})
    True
    >>> job_key("sweep", {"D": [0.1]})[:6]
    'sweep:'
    """
    return f"{kind}:{canonical_digest(identity)[:20]}"


HASH_BLOCK = 1 << 20
"""Values hashed at a time by :func:`array_digest` (8 MiB of float64)."""


def array_digest(values) -> str:
    """sha256 (hex) of the little-endian float64 bytes of the 1-D array `values`.

    Fed :data:`HASH_BLOCK` values at a time, it equals the digest of
    ``values.astype("<f8").tobytes()`` without that copy: memory of one block at most,
    none for a contiguous float64 axis (hashed in place), so a key or fingerprint costs
    nothing that grows with an axis. A lazy axis (:class:`kinkmap.budget.LazyAxis`,
    anything with ``block(start, stop)``) is hashed block by block as it is made, to the
    digest of its values.
    """
    if not isinstance(values, np.ndarray) and hasattr(values, "block"):
        n, part = len(values), values.block
    else:
        flat = np.asarray(values).reshape(-1)
        n, part = flat.size, (lambda a, b: flat[a:b])
    h = hashlib.sha256()
    for a in range(0, n, HASH_BLOCK):
        block = np.ascontiguousarray(part(a, min(n, a + HASH_BLOCK)), dtype="<f8")
        h.update(memoryview(block).cast("B"))
    return h.hexdigest()


def _coordinate_identity(var: xr.DataArray):
    """A coordinate's values as a map key sees them: a digest for numbers, the values
    themselves for anything else (text labels)."""
    values = np.asarray(var.values)
    if values.dtype.kind in "fiub":
        return {"n": int(values.size), "sha256": array_digest(values)}
    return values


def _map_identity(ds: xr.Dataset, axes: Mapping | None = None, *,
                  values: bool = True) -> dict:
    """What decides a map's content (see :func:`map_job`); `axes` gives the identity of
    some coordinates (an axis's spec) in place of their values; ``values=False`` leaves
    every coordinate's values out (the map's structure alone)."""
    axes = axes or {}

    def coordinate(name, var):
        if not values:
            return list(var.shape)
        return axes[name] if name in axes else _coordinate_identity(var)

    return {
        "coords": {str(name): [list(map(str, var.dims)), var.dtype.str,
                               coordinate(str(name), var)]
                   for name, var in ds.coords.items()},
        "variables": {str(name): [list(map(str, var.dims)), var.dtype.str]
                      for name, var in ds.data_vars.items()},
        "attrs": {str(k): v for k, v in ds.attrs.items() if k not in _NOT_IDENTITY},
    }


_JOB_OF = JOB_ATTR + "_of"     # encoding: the structure the key in encoding was made for


def mark_job(ds: xr.Dataset, job: str | None = None, *, axes: Mapping | None = None
             ) -> xr.Dataset:
    """Record in ``ds.encoding`` the job key of `ds` as it stands: `job` (the key of the
    file it was read from) or, without one, the key of a map whose coordinates in `axes`
    are known by what was asked for (an axis's spec, not its values). The key is tied to
    the map's structure (coordinates' sizes, variables, attributes): xarray carries
    ``encoding`` through ``isel``, ``sel`` and the like, and a subset is not the same job,
    so :func:`map_job` uses the key only while the structure is unchanged."""
    if job is None:
        job = job_key("map", _map_identity(ds, axes))
    ds.encoding[JOB_ATTR] = job
    ds.encoding[_JOB_OF] = job_key("structure", _map_identity(ds, values=False))
    return ds


def map_job(ds: xr.Dataset) -> str:
    """The job key of a map (or a boundary): the key :func:`save_map` writes into its file.

    ``ds.attrs["kinkmap_job"]`` when set, else the key :func:`mark_job` recorded in
    ``ds.encoding`` (a sweep's result: a key of its request; a map read by
    :func:`open_map`: the key of its file) while the map's structure is the one it was
    recorded for, else a digest of what decides the map's content: its coordinates
    (names, dims, dtypes and every value, numbers by :func:`array_digest`, so the key
    costs no memory that grows with the axes), its data variables' names, dims and
    dtypes, and its global attributes (methods, method options, salt model, physical
    scene) other than ``history``, ``kinkmap_version`` and the prose ones (``title``,
    ``comment``, ``Conventions``). Data values are not read, so the key of a lazy sweep
    (``kinkmap.sweep(..., chunks={})``) is known before anything is computed, and equals
    that of the eager sweep of the same arguments.

    Parameters
    ----------
    ds : xarray.Dataset

    Returns
    -------
    str
        ``"map:<hex>"`` (or the key stored in the attributes).
    """
    value = ds.attrs.get(JOB_ATTR)
    if isinstance(value, str) and value:
        return value
    value = ds.encoding.get(JOB_ATTR)
    if isinstance(value, str) and value and ds.encoding.get(_JOB_OF) == job_key(
            "structure", _map_identity(ds, values=False)):
        return value
    return job_key("map", _map_identity(ds))
