"""The map formats, one record each: a netCDF4 file (:data:`NETCDF`) and a zarr store
(:data:`ZARR`).

A :class:`MapFormat` holds what kinkmap knows of one format: its name and suffixes,
whether it is a directory, how to recognise one, how to write, replace and open a map in
it, the job key it carries, how to describe one, and its memory and disk model for the
estimates of :mod:`kinkmap.budget`. :func:`map_format` gives a path's format:
:data:`MAP_FORMATS` is the table it looks in. Code that writes or reads maps asks the
record rather than testing suffixes itself.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from . import netcdf, zarr
from .atomic import replace_atomically, replace_directory

__all__ = ["MapFormat", "NETCDF", "ZARR", "MAP_FORMATS", "map_format", "stored_format",
           "is_zarr_path"]


@dataclasses.dataclass(frozen=True)
class MapFormat:
    """One map file format.

    Attributes
    ----------
    name : str
        Its key in :data:`MAP_FORMATS` (``"netcdf"``, ``"zarr"``).
    noun : str
        What one is called in messages (``"netCDF file"``, ``"zarr store"``).
    suffixes : tuple of str
        Lower-case suffixes that name it (``(".nc",)``). A directory format is also
        named by its suffix alone; every path no directory format names is netCDF's.
    directory : bool
        Whether a map in it is a directory (a store) rather than a file.
    holds : callable
        ``holds(path)``: whether `path` holds one, by its content (signature, metadata).
    write : callable
        ``write(ds, target, progress)``: the whole map into the new path `target` (a
        temporary), dask-backed data chunk by chunk; ``progress(fraction)`` or None.
    replace : callable
        ``replace(path, write, check=...)``: the atomic replacement of `path` by what
        ``write(tmp)`` puts at a temporary path (:mod:`kinkmap.io.atomic`).
    open : callable
        ``open(path, chunks)``: the Dataset at `path` (lazy unless ``chunks`` is None),
        its file or store checked (refusing a damaged or partial one), its schema not.
    read_job : callable
        ``read_job(path)``: the job key (:data:`~kinkmap.io.keys.JOB_ATTR`) it carries,
        or None; may raise OSError or ValueError on a damaged one.
    describe : callable
        ``describe(path)``: what one at `path` holds, in a few words (never raises).
    assembled : bool
        Whether a checkpointed sweep writes it at its end from its zarr checkpoint (a
        second copy on disk, the assembly's memory and time) rather than into the output
        itself, which is then the checkpoint.
    cache_bytes : int
        Memory its library keeps per variable while a map is written block by block.
    chunk_sizer : callable
        ``chunk_sizer()`` returns ``size(array)``, the bytes an array takes stored as
        one chunk (compressed, with its checksum): disk estimates from a pilot.
    """

    name: str
    noun: str
    suffixes: tuple[str, ...]
    directory: bool
    holds: Callable[[str], bool]
    write: Callable[[xr.Dataset, str, Callable[[float], Any] | None], None]
    replace: Callable[..., None]
    open: Callable[[str, Any], xr.Dataset]
    read_job: Callable[[str], Any]
    describe: Callable[[str], str]
    assembled: bool
    cache_bytes: int
    chunk_sizer: Callable[[], Callable[[np.ndarray], int]]

    def save(self, ds: xr.Dataset, path: str, progress: Callable[[float], Any] | None,
             check: Callable[[], Any] | None = None) -> None:
        """``ds`` written to a temporary path beside `path` and moved onto it (after
        ``check()``, which raises if `path` may no longer be replaced)."""
        self.replace(path, lambda tmp: self.write(ds, tmp, progress), check=check)


NETCDF = MapFormat(
    name="netcdf", noun="netCDF file", suffixes=(".nc",), directory=False,
    holds=netcdf.is_netcdf, write=netcdf.write_map, replace=replace_atomically,
    open=netcdf.open_map_file, read_job=netcdf.read_job, describe=netcdf.describe,
    assembled=True, cache_bytes=netcdf.CHUNK_CACHE_BYTES, chunk_sizer=netcdf.chunk_sizer)
"""A netCDF4 file (:mod:`kinkmap.io.netcdf`); every path that names no store."""

ZARR = MapFormat(
    name="zarr", noun="zarr store", suffixes=(".zarr",), directory=True,
    holds=zarr.is_store, write=zarr.write_map, replace=replace_directory,
    open=zarr.open_map_file, read_job=zarr.read_job, describe=zarr.describe,
    assembled=False, cache_bytes=0, chunk_sizer=zarr.chunk_sizer)
"""A zarr format 3 store (:mod:`kinkmap.io.zarr`), also a checkpointed sweep's own."""

MAP_FORMATS = {NETCDF.name: NETCDF, ZARR.name: ZARR}
"""Every map format by name; :func:`map_format` looks here."""

_DEFAULT = NETCDF.name


def map_format(path: str | os.PathLike) -> MapFormat:
    """The format a map at `path` is written in or read from.

    A directory format (a zarr store) if `path` ends in its suffix (``.zarr``) or holds
    one (a directory with ``zarr.json`` or ``.zgroup``); else netCDF, whatever the suffix.
    """
    path = os.fspath(path)
    name = path.rstrip("/\\").lower()
    for fmt in MAP_FORMATS.values():
        if fmt.directory and (name.endswith(fmt.suffixes) or fmt.holds(path)):
            return fmt
    return MAP_FORMATS[_DEFAULT]


def stored_format(path: str | os.PathLike) -> MapFormat | None:
    """The format of the file or store at `path`, by its content (None: no map format's;
    a missing path, another program's file, a plain directory). Reads a file's first
    bytes: OSError if it cannot be read."""
    path = os.fspath(path)
    return next((fmt for fmt in MAP_FORMATS.values() if fmt.holds(path)), None)


def is_zarr_path(path: str | os.PathLike) -> bool:
    """Whether `path` names a zarr store (:func:`map_format`): it ends in ``.zarr`` or is
    a directory holding a ``zarr.json`` (zarr format 3) or ``.zgroup`` (format 2)."""
    return map_format(path).name == ZARR.name
