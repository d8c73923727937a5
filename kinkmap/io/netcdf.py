"""The netCDF4 map file: its encoding, writing (streamed chunk by chunk), checked opening,
the job key it carries, its description, and its size on disk.

Every data variable is compressed (shuffle, then zlib at level 1) and checksummed
(fletcher32), coordinates checksummed too: a flipped byte is an error, not another map.
Bool variables are stored as int8 with the attribute ``dtype = "bool"`` (xarray's
convention); int8 flag and bool variables have no ``_FillValue``, so that every code
survives unmasked; float data variables keep xarray's default ``_FillValue = NaN``,
coordinates have none; the attributes are CF's (:mod:`kinkmap.io.cf`). The record
:data:`kinkmap.io.formats.NETCDF` gathers these functions. netCDF4 itself is imported only
when a file is read or written block by block.
"""

from __future__ import annotations

import functools
import os
import zlib
from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from ..text import shape_text
from .cf import coordinate_encoding
from .cf import encode as encode_cf
from .keys import JOB_ATTR
from .schema import FORMAT_NAME, methods_text
from .streaming import write_streamed

ENGINE = "netcdf4"
"""xarray's engine for every netCDF file kinkmap reads or writes."""
_COMPRESSION = {"zlib": True, "complevel": 1}
# netCDF classic ("CDF\x01", "CDF\x02", "CDF\x05") and HDF5 (netCDF4) signatures.
_CDF_SIGNATURE = b"CDF"
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
CHUNK_CACHE_BYTES = 64 << 20
"""netCDF-C's chunk cache per variable (``get_var_chunk_cache``: 64 MiB): writing a map
block by block keeps up to this much of each variable in memory."""
_CHECKSUM_BYTES = 4                     # fletcher32, per chunk


def is_netcdf(path: str) -> bool:
    """Whether `path` is a file that starts with a netCDF or HDF5 signature."""
    if not os.path.isfile(path):
        return False
    with open(path, "rb") as fh:
        head = fh.read(8)
    return head.startswith(_CDF_SIGNATURE) or head == _HDF5_SIGNATURE


# -- writing ----------------------------------------------------------------------------

def write_map(ds: xr.Dataset, target: str, progress: Callable[[float], Any] | None) -> None:
    """``ds.to_netcdf(target)`` with the map encoding, streaming dask chunks
    (:func:`kinkmap.io.streaming.write_streamed`); `progress` gets the fraction done."""
    ds = encode_cf(ds)        # shallow: no data copied; encodings below are our own
    for var in ds.variables.values():
        var.encoding = {}
    encoding = coordinate_encoding(ds)
    for name, var in ds.data_vars.items():
        enc = dict(_COMPRESSION, fletcher32=True)
        if var.dtype == np.int8 or var.dtype == bool:
            enc["_FillValue"] = None  # no masking: every code is data
        encoding[name] = enc
    for name, var in ds.coords.items():
        if var.ndim:
            # a checksum, so that a flipped byte in a coordinate is an error, not another map
            encoding[name]["fletcher32"] = True

    report = progress if progress is not None else (lambda fraction: None)
    report(0.0)
    to_netcdf = functools.partial(ds.to_netcdf, target, engine=ENGINE, format="NETCDF4",
                                  encoding=encoding)
    # chunks in order under the synchronous scheduler: the same file layout every run
    write_streamed(ds, to_netcdf, report,
                   in_order=lambda: _write_in_order(ds, target, to_netcdf, report))
    report(1.0)


def _write_in_order(ds: xr.Dataset, target: str, to_netcdf, report) -> None:
    """The dask-backed variables of `ds` written one block at a time, variable by
    variable in name order and each in C order of its blocks: the same HDF5 layout on
    every run (dask's task order, and so the threaded write's layout, follows random
    task names). xarray writes the metadata and the numpy-backed variables first."""
    import netCDF4

    to_netcdf(compute=False)               # the file, its coordinates; data still to write
    lazy = sorted(str(n) for n, v in ds.data_vars.items() if v.chunks is not None)
    blocks = sum(int(np.prod(ds[n].data.numblocks)) for n in lazy)
    done = 0
    with netCDF4.Dataset(target, "r+") as nc:
        for name in lazy:
            data = ds[name].data
            target_var = nc.variables[name]
            target_var.set_auto_maskandscale(False)    # codes and bools as stored
            starts = [np.cumsum((0,) + c[:-1]) for c in data.chunks]
            for index in np.ndindex(*data.numblocks):
                piece = data.blocks[index] if data.ndim else data
                block = np.asarray(piece.compute(scheduler="synchronous"))
                region = tuple(slice(int(s[i]), int(s[i]) + n)
                               for s, i, n in zip(starts, index, block.shape))
                if data.ndim:
                    target_var[region] = block.astype(target_var.dtype, copy=False)
                else:
                    target_var.assignValue(block.astype(target_var.dtype))
                done += 1
                report(done / max(blocks, 1))


def write_netcdf(ds: xr.Dataset, target: str) -> None:
    """``ds`` into the new netCDF4 file `target` as xarray writes it (no map encoding,
    but the CF attributes of :mod:`kinkmap.io.cf`): a Dataset that is not a map, such
    as a boundary."""
    ds = encode_cf(ds)
    ds.to_netcdf(target, engine=ENGINE, format="NETCDF4", encoding=coordinate_encoding(ds))


# -- reading ----------------------------------------------------------------------------

def open_map_file(path: str, chunks) -> xr.Dataset:
    """The Dataset of the netCDF map file `path`, its file checked, its schema not."""
    _check_file(path)
    try:
        return xr.open_dataset(path, engine=ENGINE, chunks=chunks)
    except Exception as exc:
        raise ValueError(f"{path!r} cannot be read as netCDF, the file is truncated or "
                         f"corrupt: {type(exc).__name__}: {exc}") from exc


def _check_file(path: str) -> None:
    """Raise unless `path` is a non-empty file with a netCDF or HDF5 signature."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"kinkmap map file {path!r} does not exist")
    if not os.path.isfile(path):
        raise ValueError(f"{path!r} is not a regular file")
    size = os.path.getsize(path)
    if size == 0:
        raise ValueError(f"{path!r} is empty (0 bytes), not a kinkmap map")
    with open(path, "rb") as f:
        if f.read(3) == _CDF_SIGNATURE:
            return
        # HDF5 looks for its superblock at 0, 512, 1024, 2048, ... (user blocks).
        offset = 0
        while offset < size:
            f.seek(offset)
            if f.read(len(_HDF5_SIGNATURE)) == _HDF5_SIGNATURE:
                return
            offset = 512 if offset == 0 else 2 * offset
    raise ValueError(f"{path!r} is not a netCDF/HDF5 file (no netCDF or HDF5 signature)")


def open_netcdf(path: str | os.PathLike, *, load: bool = False) -> xr.Dataset:
    """The netCDF file `path` as xarray opens it, unchecked: lazy (its sizes and
    attributes, nothing else read) or, with `load`, read whole and the file closed.

    For netCDF files that are not maps (a boundary); a map is read by
    :func:`kinkmap.io.open_map`, which checks it.
    """
    if load:
        return xr.load_dataset(path, engine=ENGINE)
    return xr.open_dataset(path, engine=ENGINE)


def read_job(path: str) -> Any:
    """The global attribute :data:`~kinkmap.io.keys.JOB_ATTR` of the netCDF file `path`
    (None if absent)."""
    import netCDF4

    with netCDF4.Dataset(path) as nc:
        return getattr(nc, JOB_ATTR, None)


def _netcdf_summary(path: str) -> str | None:
    """What the kinkmap netCDF file `path` holds, in a few words (None: not kinkmap's)."""
    import netCDF4

    with netCDF4.Dataset(path) as nc:
        fmt = getattr(nc, "kinkmap_format", None)
        sizes = {name: len(dim) for name, dim in nc.dimensions.items()}
        order = str(getattr(nc, "dims_order", "")).split()
        if fmt == FORMAT_NAME:
            scalars = [f"{name} = {float(var[...]):.6g}" for name, var in nc.variables.items()
                       if name in ("c", "J", "r") and var.ndim == 0]
            what = [f"methods {methods_text(getattr(nc, 'methods', '?'))}"] + scalars
            return f"a kinkmap map over {shape_text(sizes, order)} ({', '.join(what)})"
        if isinstance(fmt, str) and "boundary" in fmt:
            return (f"a kinkmap boundary over {shape_text(sizes)} (along "
                    f"{getattr(nc, 'along', '?')})")
    return None


def describe(path: str) -> str:
    """What the netCDF file `path` holds, in a few words (a damaged file is described as
    another program's)."""
    try:
        summary = _netcdf_summary(path)
    except Exception:                # noqa: BLE001 - damaged: describe it as a file
        summary = None
    return summary or "a netCDF file not written by kinkmap"


# -- its size on disk -------------------------------------------------------------------

def chunk_sizer() -> Callable[[np.ndarray], int]:
    """``size(array)``: the bytes `array` takes as one chunk of a map file (shuffled, zlib
    at the map's level, and its fletcher32 checksum), for disk estimates from a pilot."""
    level = _COMPRESSION["complevel"]

    def size(array: np.ndarray) -> int:
        a = np.ascontiguousarray(array)
        if a.dtype == bool:
            a = a.view(np.uint8)
        shuffled = np.ascontiguousarray(a.view(np.uint8).reshape(-1, a.itemsize).T)
        return len(zlib.compress(shuffled.tobytes(), level)) + _CHECKSUM_BYTES

    return size
