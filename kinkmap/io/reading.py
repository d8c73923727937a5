"""Reading a map back: :func:`open_map` checks the file or store (its format's
:attr:`~kinkmap.io.formats.MapFormat.open`), the schema and the flag codes, and returns
the Dataset with the file closed and the file's job key in its encoding."""

from __future__ import annotations

import os

import xarray as xr

from .. import checks
from .cf import decode as decode_cf
from .formats import map_format
from .keys import JOB_ATTR, mark_job
from .schema import schema_problems, unknown_codes


@checks.checked
def open_map(path: str | os.PathLike, *, chunks=None) -> xr.Dataset:
    """Read a kinkmap map written by :func:`save_map`, checking file and schema.

    Parameters
    ----------
    path : str or os.PathLike
        The netCDF4 file, or a zarr store (a path ending in ``.zarr``, or a directory
        holding ``zarr.json``): refused unless complete, every chunk present and its
        crc32c checksum right.
    chunks : optional
        None (default): load everything and close the file, so that it can be
        overwritten or deleted at once on any OS. Otherwise passed to
        :func:`xarray.open_dataset` for a lazy, dask-backed Dataset; the file then stays
        open until the Dataset is closed.

    Returns
    -------
    xarray.Dataset
        The map, with dtypes (int8 flags, bool ``kink*``, float64), coordinates and
        attributes as in memory (:func:`kinkmap.io.cf.decode`: a file's ``scene_units``
        become the ``units``, a bool's flag attributes go; kinkmap 0.1.0's files
        alike). The file's job key (global attribute
        ``kinkmap_job``, see :func:`save_map`) is not among the attributes but in
        ``ds.encoding["kinkmap_job"]``, where :func:`map_job` finds it.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ValueError
        If `path` is not a file, not a netCDF/HDF5 file, truncated or corrupt, not a
        kinkmap map, of a newer format version, or violates the schema; a zarr store
        that is partial (a sweep running or stopped), lacks chunks or fails a checksum;
        the message names the path and the problem.
    """
    path = checks.path("path", path)
    ds = map_format(path).open(path, chunks)
    try:
        problems = schema_problems(ds, reading=True)
        if problems:
            raise ValueError(f"{path!r}: " + "; ".join(problems))
        if chunks is None:
            try:
                ds.load()
            except Exception as exc:
                raise ValueError(f"{path!r}: reading the data failed, the file is "
                                 f"truncated or corrupt: {type(exc).__name__}: {exc}"
                                 ) from exc
            bad = unknown_codes(ds)
            if bad:
                raise ValueError(f"{path!r}: " + "; ".join(bad) + " (the file is corrupt or "
                                 "was not written by kinkmap)")
    except BaseException:
        ds.close()
        raise
    if chunks is None:
        ds.close()
    decode_cf(ds)
    job = ds.attrs.pop(JOB_ATTR, None)     # the attributes as they were given to save_map
    if isinstance(job, str) and job:
        mark_job(ds, job)
    return ds

