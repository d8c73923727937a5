"""The zarr (format 3) map store: its encoding, writing and the complete mark, checked
opening, the job key it carries, its description, and its size on disk.

Every array is compressed (blosc: bit shuffle, zstd) and checksummed (the ``crc32c``
codec, checked on every read: a flipped byte is an error, not another map), every chunk
is written even when it equals the fill value, and the group attribute
:data:`~kinkmap.io.schema.ZARR_COMPLETE` is written last: a store without it (a sweep
still running, or killed) or with a chunk missing is refused by :func:`open_map_file`, so
a partial store never opens as a map. The record :data:`kinkmap.io.formats.ZARR`
gathers these functions. zarr itself is imported only when a store is read or written.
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
from .keys import JOB_ATTR
from .schema import (FORMAT_NAME, ZARR_COMPLETE, ZARR_DONE, ZARR_SWEEP, methods_text,
                     typed_output)
from .streaming import write_streamed

_ZSTD_LEVEL = 5              # blosc's zstd after bit shuffling: about the netCDF file's size
_BLOSC = {"cname": "zstd", "clevel": _ZSTD_LEVEL, "shuffle": "bitshuffle"}
_CHECKSUM_BYTES = 4          # crc32c, per chunk
_METADATA = ("zarr.json", ".zgroup")    # a group's metadata: zarr format 3, format 2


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
        ``{name: encoding}`` for :meth:`xarray.Dataset.to_zarr`; int8 and bool variables
        get ``fill_value = None`` (zarr's 0, never read as missing: every chunk is
        written and checked by :func:`kinkmap.io.open_map`).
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
            if var.dtype == np.int8 or var.dtype == bool:
                enc["_FillValue"] = None
        encoding[name] = enc
    return encoding


def write_map(ds: xr.Dataset, target: str, progress: Callable[[float], Any] | None) -> None:
    """``ds.to_zarr(target)`` with the map encoding, streaming dask chunks
    (:func:`kinkmap.io.streaming.write_streamed`), then the complete mark."""
    ds = ds.copy(deep=False)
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
    """Set the group attribute ``kinkmap_complete = true`` of the zarr store; call only
    once every chunk is written. (Metadata is not consolidated: zarr format 3 does not
    specify it, and a store is opened once per map.)"""
    import zarr

    group = zarr.open_group(os.fspath(store), mode="r+")
    group.attrs[ZARR_COMPLETE] = True


# -- reading ----------------------------------------------------------------------------

def open_map_file(path: str, chunks) -> xr.Dataset:
    """The Dataset of the complete kinkmap zarr store `path`, unchecked schema."""
    import zarr

    if not os.path.exists(path):
        raise FileNotFoundError(f"kinkmap map store {path!r} does not exist")
    if not os.path.isdir(path):
        raise ValueError(f"{path!r} is not a zarr store (a .zarr map is a directory)")
    try:
        group = zarr.open_group(path, mode="r")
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
    try:
        ds = xr.open_zarr(path, chunks=chunks, consolidated=False, zarr_format=3,
                          mask_and_scale=True, decode_times=False)
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as a zarr map, it is truncated or "
                         f"corrupt: {type(exc).__name__}: {exc}") from exc
    ds = ds.drop_vars([ZARR_DONE], errors="ignore")
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in (ZARR_COMPLETE, ZARR_SWEEP)}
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

    group = zarr.open_group(path, mode="r")
    attrs = dict(group.attrs)
    if attrs.get("kinkmap_format") != FORMAT_NAME:
        return None
    record = attrs.get(ZARR_SWEEP)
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
