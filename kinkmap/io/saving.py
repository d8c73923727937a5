"""Saving: a map into its format's file or store, atomically and only where the replace
rule allows (:func:`save_map`); a Dataset that is not a map, such as a boundary, into a
netCDF file (:func:`save_netcdf`) and a table into a CSV file (:func:`save_csv`) the same
way."""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import xarray as xr

from .. import checks
from .formats import map_format
from .keys import JOB_ATTR, map_job
from .netcdf import write_netcdf
from .overwrite import check_output, write_output
from .schema import schema_problems


@checks.checked
def save_map(ds: xr.Dataset, path: str | os.PathLike, *, overwrite: bool = False,
             compute: bool = True, progress: Callable[[float], Any] | None = None):
    """Write a kinkmap map to a netCDF4 file or a zarr store, atomically.

    An existing output is never replaced unasked: `path` must not exist, or hold a map
    with the same job key (:func:`map_job`: the same coordinates, variables, methods,
    options and salt model; a rerun of the same script rewrites its own file), or
    ``overwrite=True`` must be given; otherwise :class:`OutputExistsError` is raised
    before anything is computed or written. The key is stored in the file (global
    attribute ``kinkmap_job``). A directory where a file is meant, or a file where a
    zarr store is meant, is refused even with ``overwrite=True``.

    A `path` ending in ``.zarr`` is written as a zarr store (see :mod:`kinkmap.io`),
    to a temporary directory beside it that is then renamed onto `path` (an existing
    kinkmap store there is replaced; any other directory is refused). Every other path
    is a netCDF4 file, as follows.

    The map goes to a temporary file ``.{name}.tmp-{pid}-{random}`` in the directory of
    `path`, is fsynced and then moved onto `path` with :func:`os.replace`. On any error
    (including KeyboardInterrupt) the temporary file is deleted and the error re-raised:
    `path` either keeps its previous content or receives the complete new map.

    Dask-backed variables are written chunk by chunk, never loaded whole. Without a
    ``distributed`` client the threaded scheduler is used (whatever the global dask
    scheduler is); with an active client the chunks are computed and written by its
    workers, which must see the directory of `path` (a shared or local filesystem).

    Parameters
    ----------
    ds : xarray.Dataset
        The map; must follow the schema in the docstring of :mod:`kinkmap.io`.
    path : str or os.PathLike
        Destination file. Its directory must exist.
    overwrite : bool, default False
        Replace whatever map or file is at `path` (not a directory where a file goes).
    compute : bool, default True
        If False, nothing is written now and a :class:`dask.delayed.Delayed` is returned
        whose ``.compute()`` performs the whole atomic save (with the local scheduler:
        under a distributed client call ``save_map(..., compute=True)`` instead, since
        the delayed task would run, and nest its own computation, on a worker).
    progress : callable, optional
        Called with the fraction of dask tasks done, from 0.0 to 1.0 (non-decreasing).
        For eager data, and under a distributed client, only 0.0 and 1.0 are reported.

    Returns
    -------
    None or dask.delayed.Delayed
        None when `compute` is True.

    Raises
    ------
    OutputExistsError
        (a ValueError) If `path` holds something this map may not replace (see above);
        the message names the path, what is there and ``overwrite=True``.
    ValueError
        If `ds` is not an xarray.Dataset following the map schema, `compute` or
        `progress` has the wrong type, or the directory of `path` does not exist.
    kinkmap.checks.KinkmapTypeError
        (a TypeError) If `overwrite` is not a bool.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import os, tempfile, numpy as np, kinkmap
    >>> ds = kinkmap.sweep(D=[0.2, 0.5], sigma1=[0.1, 0.2], outputs=["regime"])
    >>> path = os.path.join(tempfile.mkdtemp(), "m.nc")
    >>> kinkmap.save_map(ds, path)
    >>> kinkmap.save_map(ds, path)             # the same map again: its own file
    >>> other = kinkmap.sweep(D=[0.2, 0.5], sigma1=[0.1, 0.3], outputs=["regime"])
    >>> kinkmap.save_map(other, path)          # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    kinkmap.io.OutputExistsError: path ...m.nc: a kinkmap map over sigma1 2 x D 2 ...
    >>> kinkmap.save_map(other, path, overwrite=True)
    """
    checks.instance("ds", ds, xr.Dataset, "an xarray.Dataset (a kinkmap map)")
    path = checks.path("path", path)
    problems = schema_problems(ds, reading=False)
    if problems:
        raise ValueError("ds is not a valid kinkmap map: " + "; ".join(problems))
    checks.flag("compute", compute)
    checks.callback("progress", progress)
    given = os.fspath(path)
    directory = map_format(given).directory
    job = map_job(ds)

    def check():
        check_output(given, directory=directory, overwrite=overwrite, job=job)
    check()                                  # before any work
    path = os.path.abspath(given)
    parent = os.path.dirname(path)
    if not os.path.isdir(parent):
        raise ValueError(f"path {given}: the directory {parent} does not exist")
    ds = ds.copy(deep=False)                 # shallow: the key goes into the file only
    ds.attrs = {**ds.attrs, JOB_ATTR: job}
    if not compute:
        import dask

        return dask.delayed(_save_atomic, pure=False)(_Opaque(ds), path, progress, check)
    _save_atomic(_Opaque(ds), path, progress, check)
    return None


class _Opaque:
    """Hides a Dataset from dask.delayed, which would otherwise compute it whole."""

    def __init__(self, ds: xr.Dataset):
        self.ds = ds


def _save_atomic(box: _Opaque, path: str, progress: Callable[[float], Any] | None,
                 check: Callable[[], Any] | None = None) -> None:
    """Write ``box.ds`` to a temporary file next to `path`, then replace `path` (after
    ``check()``, which raises if `path` may no longer be replaced)."""
    map_format(path).save(box.ds, path, progress, check)


def save_netcdf(ds: xr.Dataset, path: str | os.PathLike, *, job: str | None = None,
                overwrite: bool = False, parameter: str = "path",
                how: str = "overwrite=True") -> None:
    """Write `ds`, a Dataset that is not a map (a boundary), to the netCDF4 file `path`
    as xarray writes it, carrying the job key `job` (global attribute
    :data:`JOB_ATTR`), through :func:`write_output` (the replace rule, then the atomic
    write).

    Parameters
    ----------
    ds : xarray.Dataset
    path : str or os.PathLike
        The output file; its directory must exist.
    job : str, optional
        The key of the job writing it (:func:`job_key`), stored in the file so that the
        same job may replace it.
    overwrite, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        If `path` holds something this job may not replace; nothing is written then.
    """
    if job is not None:
        ds = ds.assign_attrs({JOB_ATTR: job})
    write_output(path, lambda tmp: write_netcdf(ds, tmp), overwrite=overwrite, job=job,
                 parameter=parameter, how=how)


def save_csv(path: str | os.PathLike, header: Sequence[str], rows: Iterable[Sequence[str]], *,
             overwrite: bool = False, parameter: str = "path",
             how: str = "overwrite=True") -> None:
    """Write a table to the CSV file `path` (the :mod:`csv` module's default dialect: a
    header line, then `rows`) through :func:`write_output`. A CSV file cannot carry a
    job key: an existing one is replaced only with `overwrite`.

    Parameters
    ----------
    path : str or os.PathLike
        The output file; its directory must exist.
    header : sequence of str
        The column names.
    rows : iterable of sequences of str
        The rows, as the cells' text.
    overwrite, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        If `path` holds something and `overwrite` is false; nothing is written then.
    """
    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            w.writerows(rows)
    write_output(path, write, overwrite=overwrite, parameter=parameter, how=how)
