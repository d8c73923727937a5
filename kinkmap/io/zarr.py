"""The zarr (format 3) map store: its encoding, writing and the complete mark, checked
opening, the job key it carries, its description, and its size on disk.

Every array is compressed (blosc: bit shuffle, zstd) and checksummed (the ``crc32c``
codec, checked on every read: a flipped byte is an error, not another map), every chunk
is written even when it equals the fill value, and the group attribute
:data:`~kinkmap.io.schema.ZARR_COMPLETE` is written last: a store without it (a sweep
still running, or killed) or with a chunk missing is refused by :func:`open_map_file`, so
a partial store never opens as a map. Plain xarray sees the difference too: an int8 flag
variable's fill value is :data:`FLAG_FILL`, declared as its ``_FillValue``, so a chunk
not yet written reads as NaN, not as flag code 0; a complete store has consolidated
metadata, and a sweep's bookkeeping (the ``kinkmap_done`` array, the ``kinkmap_sweep``
record) is out of its variables and attributes (the record kept in a child group, where
:func:`sweep_record` finds it). The record :data:`kinkmap.io.formats.ZARR` gathers these
functions. zarr itself is imported only when a store is read or written.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
from collections.abc import Callable, Hashable, Mapping
from typing import Any

import numpy as np
import xarray as xr

from ..text import shape_text
from .cf import encode as encode_cf
from .keys import JOB_ATTR
from .schema import (FORMAT_NAME, ZARR_COMPLETE, ZARR_DONE, ZARR_SWEEP, methods_text,
                     typed_output)
from .streaming import write_streamed

_ZSTD_LEVEL = 5              # blosc's zstd after bit shuffling: about the netCDF file's size
_BLOSC = {"cname": "zstd", "clevel": _ZSTD_LEVEL, "shuffle": "bitshuffle"}
_CHECKSUM_BYTES = 4          # crc32c, per chunk
_METADATA = ("zarr.json", ".zgroup")    # a group's metadata: zarr format 3, format 2

FLAG_FILL = -1
"""The zarr fill value (and CF ``_FillValue``) of int8 flag variables in a store: never a
flag code (flag_values are 0..n-1), so a chunk not yet written is missing in plain
xarray; :func:`open_map_file` reads the codes unmasked. (A bool variable has no value to
spare: its fill value stays False.)"""


def is_store(path: str | os.PathLike) -> bool:
    """Whether `path` is a zarr store: a directory holding a ``zarr.json`` (zarr format 3)
    or ``.zgroup`` (format 2) file."""
    return os.path.isdir(path) and any(os.path.isfile(os.path.join(path, name))
                                       for name in _METADATA)


# -- writing ----------------------------------------------------------------------------

def zarr_encoding(ds: xr.Dataset, chunks: Mapping[Hashable, int] | None = None) -> dict:
    """The zarr encoding of a map's variables: blosc (bit shuffle, zstd), then a crc32c
    checksum per chunk.

    Parameters
    ----------
    ds : xarray.Dataset
        The map (or its lazy template).
    chunks : mapping, optional
        Chunk size per dimension of the data variables (default: the dask chunks of
        each variable, else the whole array).

    Returns
    -------
    dict
        ``{name: encoding}`` for :meth:`xarray.Dataset.to_zarr`; int8 flag variables get
        the fill value :data:`FLAG_FILL`, declared as their ``_FillValue`` (a chunk not
        written is NaN in plain xarray), bool variables ``_FillValue = None`` (zarr's
        False). Every chunk of a complete store is written and checked by
        :func:`kinkmap.io.open_map`, so the fill value is never read as data.
    """
    from zarr.codecs import BloscCodec, Crc32cCodec

    encoding = {}
    for name, var in ds.variables.items():
        enc: dict[str, Any] = {"compressors": [BloscCodec(**_BLOSC), Crc32cCodec()]}
        if name in ds.data_vars:
            if chunks is not None:
                enc["chunks"] = tuple(min(int(chunks.get(d, n)), n) or 1
                                      for d, n in zip(var.dims, var.shape))
            elif var.chunks is not None:
                enc["chunks"] = tuple(c[0] if c else 1 for c in var.chunks)
            if _is_flag(name, var):
                enc["_FillValue"] = enc["fill_value"] = FLAG_FILL
            elif var.dtype == np.int8 or var.dtype == bool:
                enc["_FillValue"] = None
        else:
            enc["_FillValue"] = None      # CF: a coordinate has no fill value
        encoding[name] = enc
    return encoding


def _is_flag(name: Hashable, var) -> bool:
    """Whether `var` is an int8 flag variable of the schema (codes 0..n-1)."""
    typed = typed_output(name)
    return var.dtype == np.int8 and typed is not None and typed.flags is not None


def write_map(ds: xr.Dataset, target: str, progress: Callable[[float], Any] | None) -> None:
    """``ds.to_zarr(target)`` with the map encoding, streaming dask chunks
    (:func:`kinkmap.io.streaming.write_streamed`), then the complete mark."""
    ds = encode_cf(ds)                  # a shallow copy, with its file's CF attributes
    for var in ds.variables.values():
        var.encoding = {}
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in (ZARR_COMPLETE, ZARR_SWEEP)}
    report = progress if progress is not None else (lambda fraction: None)
    report(0.0)
    to_zarr = functools.partial(ds.to_zarr, target, mode="w-", zarr_format=3,
                                consolidated=False, write_empty_chunks=True,
                                encoding=zarr_encoding(ds))
    write_streamed(ds, to_zarr, report)
    mark_complete(target)
    report(1.0)


def mark_complete(store: str | os.PathLike) -> None:
    """Mark the zarr store complete; call only once every chunk is written.

    A sweep's bookkeeping leaves the map: the ``kinkmap_done`` array is deleted and the
    ``kinkmap_sweep`` record moved into the child group of that name (a resumed or
    repeated sweep still finds it, :func:`sweep_record`; ``xarray.open_zarr`` does not
    show it), then the group attribute ``kinkmap_complete = true`` is set and the
    metadata consolidated (``zarr.consolidate_metadata``), so that plain xarray opens
    the finished store without a warning. A partial store is never consolidated.
    """
    import warnings

    import zarr

    group = zarr.open_group(os.fspath(store), mode="r+", use_consolidated=False)
    record = group.attrs.get(ZARR_SWEEP)
    if record is not None:
        child = (group[ZARR_SWEEP] if ZARR_SWEEP in group
                 else group.create_group(ZARR_SWEEP))
        child.attrs[ZARR_SWEEP] = record
        del group.attrs[ZARR_SWEEP]
    if ZARR_DONE in group:
        del group[ZARR_DONE]
    group.attrs[ZARR_COMPLETE] = True
    with warnings.catch_warnings():
        # "consolidated metadata is not part of the zarr format 3 specification": known
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(os.fspath(store))


def sweep_record(group) -> Any:
    """The ``kinkmap_sweep`` record of the zarr group `group` (a sweep's fingerprint and
    layout): its attribute while the sweep runs, in its child group once complete
    (:func:`mark_complete`); None if neither has one."""
    import zarr

    record = group.attrs.get(ZARR_SWEEP)
    if record is None and ZARR_SWEEP in group:
        child = group[ZARR_SWEEP]
        if isinstance(child, zarr.Group):          # not an array of that name
            record = child.attrs.get(ZARR_SWEEP)
    return record


# -- reading ----------------------------------------------------------------------------

def open_map_file(path: str, chunks) -> xr.Dataset:
    """The Dataset of the complete kinkmap zarr store `path`, unchecked schema."""
    import zarr

    if not os.path.exists(path):
        raise FileNotFoundError(f"kinkmap map store {path!r} does not exist")
    if not os.path.isdir(path):
        raise ValueError(f"{path!r} is not a zarr store (a .zarr map is a directory)")
    try:
        group = zarr.open_group(path, mode="r", use_consolidated=False)   # what is there
        attrs = dict(group.attrs)
        arrays = dict(group.arrays())
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as a zarr store, it is truncated or "
                         f"corrupt: {type(exc).__name__}: {exc}") from exc
    if attrs.get("kinkmap_format") != FORMAT_NAME:
        raise ValueError(f"{path!r}: not a kinkmap map: global attribute kinkmap_format is "
                         f"{attrs.get('kinkmap_format')!r}, expected {FORMAT_NAME!r}")
    if attrs.get(ZARR_COMPLETE) is not True:
        done = arrays.get(ZARR_DONE)
        how = ""
        if done is not None:
            with contextlib.suppress(Exception):
                how = f" ({int(np.count_nonzero(done[...]))} of {done.size} chunks done)"
        raise ValueError(f"{path!r} is a partial store{how}, not a complete map: a sweep "
                         "into it is running or was stopped; run the same kinkmap sweep "
                         "command again to finish it")
    missing = [f"{name} ({arr.nchunks_initialized} of {arr.nchunks} chunks)"
               for name, arr in arrays.items()
               if name != ZARR_DONE and arr.nchunks_initialized != arr.nchunks]
    if missing:
        raise ValueError(f"{path!r}: chunks missing from the store, it is truncated or was "
                         f"edited: {', '.join(missing)}")
    # flag codes unmasked: a store of an earlier kinkmap has fill value 0, a code
    mask = {name: False for name, arr in arrays.items() if _is_flag(name, arr)}
    try:
        ds = xr.open_zarr(path, chunks=chunks, consolidated=False, zarr_format=3,
                          mask_and_scale=mask or True, decode_times=False)
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as a zarr map, it is truncated or "
                         f"corrupt: {type(exc).__name__}: {exc}") from exc
    ds = ds.drop_vars([ZARR_DONE], errors="ignore")
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in (ZARR_COMPLETE, ZARR_SWEEP)}
    for name in mask:
        if name in ds.variables:
            ds[name].attrs.pop("_FillValue", None)
    for name, var in ds.data_vars.items():
        # zarr attributes are JSON: flag codes come back as a list of ints
        typed = typed_output(name)
        got = var.attrs.get("flag_values")
        if typed is not None and typed.flags is not None and isinstance(got, list) \
                and all(isinstance(x, int) and -128 <= x < 128 for x in got):
            var.attrs["flag_values"] = np.asarray(got, dtype=np.int8)
    return ds


def read_job(path: str) -> Any:
    """The group attribute :data:`~kinkmap.io.keys.JOB_ATTR` of the zarr store `path`,
    from its ``zarr.json`` (None if absent)."""
    with open(os.path.join(path, "zarr.json"), encoding="utf-8") as fh:
        return json.load(fh).get("attributes", {}).get(JOB_ATTR)


def _store_summary(path: str) -> str | None:
    """What the zarr store `path` holds, in a few words (None: not a kinkmap store)."""
    import zarr

    group = zarr.open_group(path, mode="r", use_consolidated=False)
    attrs = dict(group.attrs)
    if attrs.get("kinkmap_format") != FORMAT_NAME:
        return None
    record = sweep_record(group)
    state = "a complete" if attrs.get(ZARR_COMPLETE) is True else "a partial"
    if isinstance(record, dict) and isinstance(record.get("summary"), dict):
        summary = "; ".join(f"{k}: {v}" for k, v in record["summary"].items()
                            if k != "method options")
        return f"{state} kinkmap sweep store ({summary})"
    sizes: dict[str, int] = {}
    for _, arr in group.arrays():
        names = getattr(arr.metadata, "dimension_names", None) or ()
        sizes.update({str(n): int(s) for n, s in zip(names, arr.shape) if n})
    sizes.pop("kinkmap_chunk", None)
    order = str(attrs.get("dims_order", "")).split()
    what = [f"methods {methods_text(attrs.get('methods', '?'))}"]
    for name in ("c", "J", "r"):
        if name in group and group[name].shape == ():
            what.append(f"{name} = {float(group[name][()]):.6g}")
    return f"{state} kinkmap map store over {shape_text(sizes, order)} ({', '.join(what)})"


def describe(path: str) -> str:
    """What the zarr store `path` holds, in a few words."""
    try:
        return _store_summary(path) or "a zarr store not written by kinkmap"
    except Exception:            # noqa: BLE001 - unreadable: say what it looks like
        return "an unreadable zarr store"


# -- its size on disk -------------------------------------------------------------------

def chunk_sizer() -> Callable[[np.ndarray], int]:
    """``size(array)``: the bytes `array` takes as one chunk of a map store (blosc with
    the map encoding's settings, and its crc32c checksum), for disk estimates from a
    pilot."""
    from numcodecs import Blosc

    shuffle = {"noshuffle": Blosc.NOSHUFFLE, "shuffle": Blosc.SHUFFLE,
               "bitshuffle": Blosc.BITSHUFFLE}[_BLOSC["shuffle"]]
    codec = Blosc(cname=_BLOSC["cname"], clevel=_BLOSC["clevel"], shuffle=shuffle)

    def size(array: np.ndarray) -> int:
        a = np.ascontiguousarray(array)
        if a.dtype == bool:
            a = a.view(np.uint8)
        return len(codec.encode(a)) + _CHECKSUM_BYTES

    return size
