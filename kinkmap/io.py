"""Reading and writing kinkmap maps: xarray Datasets in netCDF4 files or zarr stores.

A kinkmap map is an :class:`xarray.Dataset` with this schema (format version 1):

* global attributes ``kinkmap_format = "kinkmap-map"``, ``kinkmap_format_version = 1``
  (int) and ``kinkmap_version`` (str);
* at least one data variable named ``regime`` or ``regime_<method>``: int8 codes of
  :mod:`kinkmap._codes` (the regime of seed Eq. 9's orbit), with attributes
  ``flag_values`` (int8 0..5) and ``flag_meanings`` (CF flag conventions);
* a data variable whose name starts with that of a flag or bool output of
  :mod:`kinkmap.variables` has its dtype: ``regime*`` and ``ebm_status*`` (the energy
  balance method's validity, seed Eq. 11) int8 with that output's ``flag_values`` and
  ``flag_meanings``, ``kink*`` bool; every other data variable is float64;
* ``units`` attributes in the scene's length unit ``l`` (``"1/l"`` for curvature); files
  written by kinkmap 0.1.0 had ``units = "1"`` beside ``scene_units``, which
  :func:`open_map` reads as the units.

:func:`save_map` checks the schema, writes atomically (temporary file in the same
directory, fsync, :func:`os.replace`) and streams dask-backed data chunk by chunk;
:func:`open_map` checks the file and the schema and returns a loaded Dataset with the
file closed.

A path ending in ``.zarr`` (or an existing zarr directory) is a zarr (format 3) store
holding the same Dataset: every array compressed (blosc: bit shuffle, zstd) and
checksummed (the ``crc32c``
codec, checked on every read: a flipped byte is an error, not another map), every chunk
written even when it equals the fill value, and the group attribute
``kinkmap_complete = true`` written last. A store without it (a sweep still running, or
killed) or with a chunk missing is refused by :func:`open_map`, so a partial store never
opens as a map. Sweep stores (:mod:`kinkmap.checkpoint`) also hold ``kinkmap_done``, one
int8 flag per chunk, and a ``kinkmap_sweep`` attribute; :func:`open_map` drops both.

In a netCDF file, bool variables are stored as int8 with the attribute ``dtype = "bool"``
(xarray's convention, decoded back to bool by xarray); int8 flag and bool variables are
written without ``_FillValue`` so that every code survives unmasked. Float variables
keep xarray's default ``_FillValue = NaN``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import json
import os
import re
import secrets
import struct
import warnings
from collections.abc import Callable, Hashable, Mapping
from typing import Any

import dask
import dask.base
import numpy as np
import xarray as xr
from dask.callbacks import Callback

from . import checks, variables
from .solvers import METHODS

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "save_map", "open_map", "regime_names",
           "is_zarr_path", "zarr_encoding", "ZARR_COMPLETE", "ZARR_DONE", "ZARR_SWEEP",
           "mark_complete", "replace_directory", "replace_atomically", "OutputExistsError",
           "JOB_ATTR", "job_key", "map_job", "mark_job", "special_file", "check_distinct",
           "FIGURE_FORMATS", "figure_format", "KEYED_FORMATS",
           "temporary_path", "parse_temporary", "stale_temporaries", "remove_stale_temporaries",
           "KinkmapFileWarning", "file_job", "figure_metadata", "check_replace",
           "check_output", "write_output", "describe_existing", "array_digest", "HASH_BLOCK"]

FORMAT_NAME = "kinkmap-map"
FORMAT_VERSION = 1

_ENGINE = "netcdf4"
_COMPRESSION = {"zlib": True, "complevel": 1}
# netCDF classic ("CDF\x01", "CDF\x02", "CDF\x05") and HDF5 (netCDF4) signatures.
_CDF_SIGNATURE = b"CDF"
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"

ZARR_COMPLETE = "kinkmap_complete"    # group attribute, True once every chunk is written
ZARR_DONE = "kinkmap_done"            # sweep stores: int8 per chunk, 1 once it is written
ZARR_SWEEP = "kinkmap_sweep"          # sweep stores: fingerprint and layout (a dict)
_ZARR_SUFFIX = ".zarr"
_ZSTD_LEVEL = 5              # blosc's zstd after bit shuffling: about the netCDF file's size


# -- schema -----------------------------------------------------------------------------

# The outputs that are not float64, longest name first (kink_mismatch before kink).
_TYPED = sorted((v for v in variables.VARIABLES.values()
                 if v.kind in ("output", "comparison") and np.dtype(v.dtype) != np.float64),
                key=lambda v: -len(v.name))


def _typed(name: Hashable) -> variables.Variable | None:
    """The flag or bool output whose name `name` starts with (None: a float64 variable)."""
    return next((v for v in _TYPED if str(name).startswith(v.name)), None)


def _is_regime(name: Hashable) -> bool:
    v = _typed(name)
    return v is not None and v.flags == variables.REGIME_FLAGS


def _is_kink(name: Hashable) -> bool:
    v = _typed(name)
    return v is not None and v.name == "kink"


def _schema_problems(ds: xr.Dataset, *, reading: bool) -> list[str]:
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
        typed = _typed(name)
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


# -- writing ----------------------------------------------------------------------------

# -- never replacing what the user has --------------------------------------------------
#
# The rule, for every file kinkmap writes (maps, boundaries, figures, CSV tables, scene
# outputs): an existing output is replaced only if the caller asks (``overwrite=True``,
# ``--force``) or if it carries the key of the job about to write it (the same job's own
# file, e.g. a rerun of the same script or command). A file where a directory (a zarr
# store) is meant, or a directory where a file is meant, is never replaced.

JOB_ATTR = "kinkmap_job"
"""The attribute (netCDF/zarr global attribute, PNG text chunk) holding an output's job key."""

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PDF_SIGNATURE = b"%PDF"
_JOB_PREFIX = JOB_ATTR + "="      # PDF Keywords and SVG dc:identifier hold "kinkmap_job=KEY"
_MAX_SCANNED = 1 << 26            # bytes of a PDF or SVG searched for the key
# Attributes that do not decide a map's content: when and by which version it was written,
# its key, bookkeeping of stores, and prose.
_NOT_IDENTITY = ("history", "kinkmap_version", JOB_ATTR, ZARR_COMPLETE, ZARR_SWEEP, "title",
                 "comment", "Conventions")


class OutputExistsError(ValueError):
    """An output path already holds a file that this job did not write.

    Raised before any work starts; the message says what is there and how to replace it.
    """


def _jsonable(value: Any) -> Any:
    """A JSON form of `value` for :func:`job_key`: exact numbers, numeric arrays (and lazy
    axes) by shape and :func:`array_digest`, other arrays as lists."""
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


def job_key(kind: str, identity: Any) -> str:
    """The key of one job: ``"kind:hex"``, a digest of its JSON-able `identity`.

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
    text = json.dumps(identity, sort_keys=True, default=_jsonable, separators=(",", ":"))
    return f"{kind}:{hashlib.sha256(text.encode()).hexdigest()[:20]}"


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


def figure_metadata(fmt: str, job: str | None) -> dict:
    """The ``metadata`` argument of :meth:`matplotlib.figure.Figure.savefig` that stores
    the job key `job` in a figure of format `fmt` (``{}`` if there is none to store or
    the format cannot hold it): a PNG text chunk ``kinkmap_job``, the PDF ``Keywords``
    or the SVG ``dc:identifier`` ``"kinkmap_job=KEY"``. :func:`file_job` reads them."""
    if not job:
        return {}
    fmt = fmt.lower()
    if fmt == "png":
        return {JOB_ATTR: job}
    if fmt == "pdf":
        return {"Keywords": _JOB_PREFIX + job}
    if fmt == "svg":
        return {"Identifier": _JOB_PREFIX + job}
    return {}


def _png_text(path: str, keyword: str) -> str | None:
    """The tEXt chunk `keyword` of the PNG file `path` (None if absent or not a PNG)."""
    with open(path, "rb") as fh:
        if fh.read(8) != _PNG_SIGNATURE:
            return None
        for _ in range(10_000):  # a bound: real PNGs have a few dozen chunks
            head = fh.read(8)
            if len(head) < 8:
                return None
            length, kind = struct.unpack(">I4s", head)
            if kind == b"IEND" or length > 1 << 26:
                return None
            if kind != b"tEXt":
                fh.seek(length + 4, os.SEEK_CUR)
                continue
            key, _, value = fh.read(length).partition(b"\0")
            fh.seek(4, os.SEEK_CUR)
            if key.decode("latin-1") == keyword:
                return value.decode("latin-1")
    return None


_TEXT_JOB = re.compile(rb"(?:/Keywords \(|<dc:identifier>)" + re.escape(_JOB_PREFIX.encode())
                       + rb"([A-Za-z0-9_.-]+:[0-9a-f]+)[)<]")


def file_job(path: str | os.PathLike) -> str | None:
    """The job key of the kinkmap output at `path`, or None.

    Read from a netCDF file's or zarr store's global attribute :data:`JOB_ATTR`, a PNG
    file's text chunk of that name, or the ``"kinkmap_job=KEY"`` of a PDF's Keywords or an
    SVG's ``dc:identifier`` (see :func:`figure_metadata`); None for anything else
    (another program's file, a CSV, a damaged file), which only ``overwrite=True`` may
    replace.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    str or None
    """
    path = os.fspath(path)
    try:
        if os.path.isdir(path):
            meta = os.path.join(path, "zarr.json")
            if not os.path.isfile(meta):
                return None
            with open(meta, encoding="utf-8") as fh:
                value = json.load(fh).get("attributes", {}).get(JOB_ATTR)
        else:
            with open(path, "rb") as fh:
                head = fh.read(8)
            if head == _PNG_SIGNATURE:
                return _png_text(path, JOB_ATTR)
            if head.startswith(_PDF_SIGNATURE) or head.lstrip().startswith(b"<"):
                with open(path, "rb") as fh:
                    found = _TEXT_JOB.search(fh.read(_MAX_SCANNED))
                return found.group(1).decode("ascii") if found else None
            if not (head.startswith(_CDF_SIGNATURE) or head == _HDF5_SIGNATURE):
                return None
            import netCDF4

            with netCDF4.Dataset(path) as nc:
                value = getattr(nc, JOB_ATTR, None)
    except (OSError, ValueError, RuntimeError):  # unreadable: treat as not ours
        return None
    return value if isinstance(value, str) else None


def _size_text(size: int) -> str:
    return "1 byte" if size == 1 else f"{size:,} bytes"


def _dims_text(sizes: Mapping[str, int], order: list[str] | None = None) -> str:
    names = [d for d in (order or []) if d in sizes] + [d for d in sizes
                                                         if d not in (order or [])]
    return " x ".join(f"{d} {sizes[d]}" for d in names) or "one point"


def _methods_text(methods: Any) -> str:
    return ", ".join(str(methods).split()) or "?"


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
            what = [f"methods {_methods_text(getattr(nc, 'methods', '?'))}"] + scalars
            return f"a kinkmap map over {_dims_text(sizes, order)} ({', '.join(what)})"
        if isinstance(fmt, str) and "boundary" in fmt:
            return (f"a kinkmap boundary over {_dims_text(sizes)} (along "
                    f"{getattr(nc, 'along', '?')})")
    return None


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
    what = [f"methods {_methods_text(attrs.get('methods', '?'))}"]
    for name in ("c", "J", "r"):
        if name in group and group[name].shape == ():
            what.append(f"{name} = {float(group[name][()]):.6g}")
    return f"{state} kinkmap map store over {_dims_text(sizes, order)} ({', '.join(what)})"


def describe_existing(path: str | os.PathLike) -> str:
    """A short description of what is at `path` (which exists), for a refusal message.

    For a kinkmap map its dimensions, methods and scalar c, J, r; for a sweep store its
    state and config summary; for a boundary its dimensions; otherwise what kind of file
    or directory it is and its size.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    str
        E.g. ``"a kinkmap map over sigma1 2 x D 3 (methods exact, c = 0.01, J = 0, r = 1)
        of 38,850 bytes"``, ``"a file of 4 bytes"``, ``"a directory"``.
    """
    path = os.fspath(path)
    if os.path.islink(path) and not os.path.exists(path):
        return f"a broken symbolic link (to {os.readlink(path)})"
    if os.path.isdir(path):
        if os.path.isfile(os.path.join(path, "zarr.json")) \
                or os.path.isfile(os.path.join(path, ".zgroup")):
            try:
                return _store_summary(path) or "a zarr store not written by kinkmap"
            except Exception:            # noqa: BLE001 - unreadable: say what it looks like
                return "an unreadable zarr store"
        return "a directory"
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError as exc:
        return f"a file kinkmap cannot read ({exc.strerror})"
    if size == 0:
        return "an empty file"
    summary = None
    if head.startswith(_CDF_SIGNATURE) or head == _HDF5_SIGNATURE:
        try:
            summary = _netcdf_summary(path)
        except Exception:                # noqa: BLE001 - damaged: describe it as a file
            summary = None
        summary = summary or "a netCDF file not written by kinkmap"
    elif file_job(path):
        summary = "a kinkmap figure"
    else:
        summary = "a file"
    return f"{summary} of {_size_text(size)}"


def check_replace(path: str | os.PathLike, *, overwrite: bool = False,
                  job: str | None = None, parameter: str = "path",
                  how: str = "overwrite=True") -> None:
    """Refuse to replace an existing output unless asked to or it is this job's own.

    Call it before any work starts. Nothing happens if `path` does not exist, if
    `overwrite` is true, or if the output there carries the same job key `job` (see
    :func:`job_key` and :func:`file_job`): a job may replace what it wrote before, e.g.
    ``kinkmap run`` its own ``results/``.

    Parameters
    ----------
    path : str or os.PathLike
        The output the caller is about to write.
    overwrite : bool, default False
        Replace whatever is there.
    job : str, optional
        The key of the job about to write `path`.
    parameter : str, default "path"
        How the caller names `path` in the message (``"-o"``, ``"path"``).
    how : str, default "overwrite=True"
        How the user asks for the replacement (the CLI passes ``"--force"``).

    Raises
    ------
    OutputExistsError
        If `path` exists and none of the above holds; the message names the path, what
        is there and `how`.
    kinkmap.checks.KinkmapTypeError
        (a TypeError) If `overwrite` is not a bool.
    """
    overwrite = checks.flag("overwrite", overwrite)   # the one type rule
    path = os.fspath(path)
    if overwrite or not os.path.lexists(path):
        return
    if job is not None and file_job(path) == job:
        return
    suffix = os.path.splitext(path.rstrip("/" + os.sep))[1].lower().lstrip(".")
    if suffix not in KEYED_FORMATS and not os.path.isdir(path):
        # not "this job did not write it": the file cannot say which job wrote it
        raise OutputExistsError(
            f"{parameter} {path}: {describe_existing(path)} is already there, and a "
            f"{'.' + suffix if suffix else 'suffix-less'} file cannot record which job "
            f"wrote it, so replacing one always needs {how} (or choose another name)")
    raise OutputExistsError(
        f"{parameter} {path}: {describe_existing(path)} is already there and this job did "
        f"not write it; pass {how} to replace it, or choose another name")


KEYED_FORMATS = ("nc", "zarr", "png", "pdf", "svg")
"""Output formats that carry their job key (:func:`figure_metadata`, :data:`JOB_ATTR`), so
that the same job may replace its own file without being asked."""


FIGURE_FORMATS = ("eps", "jpeg", "jpg", "pdf", "png", "ps", "raw", "rgba", "svg", "svgz",
                  "tif", "tiff", "webp")
"""Figure file formats (suffixes) kinkmap writes: matplotlib's Agg, PDF, PS and SVG
canvases (pgf needs LaTeX and is not offered)."""


def figure_format(path: str | os.PathLike, parameter: str = "path") -> str:
    """The format of figure file `path` from its suffix, checked before any work.

    Raises
    ------
    ValueError
        For a suffix that is not one of :data:`FIGURE_FORMATS`, naming `parameter`.
    """
    suffix = os.path.splitext(os.fspath(path))[1]
    fmt = suffix.lstrip(".").lower()
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"{parameter} {os.fspath(path)}: cannot write a figure there: "
                         f"unknown format {suffix or '(no suffix)'!r}; use one of "
                         f"{', '.join('.' + k for k in FIGURE_FORMATS)}")
    return fmt


def special_file(path: str | os.PathLike) -> str | None:
    """What `path` is if it is neither a regular file nor a directory (following a
    symlink): ``"FIFO"``, ``"character device"``, ``"block device"`` or ``"socket"``;
    None otherwise (also for a missing path or a dangling symlink)."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, name in ((stat.S_ISFIFO, "FIFO"), (stat.S_ISCHR, "character device"),
                       (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket")):
        if test(mode):
            return name
    return None


def check_distinct(outputs: Mapping[str, Any]) -> None:
    """Refuse, before any work, two outputs of one job that fall on the same path.

    Parameters
    ----------
    outputs : mapping of str to path or None
        ``{parameter as the user gave it (e.g. "-o", "--plot"): path}``; None entries are
        skipped. Paths are compared after resolving ``.``, ``..`` and symlinks of their
        directories, and by device and inode where both exist (hard links, a case-folding
        file system).

    Raises
    ------
    OutputExistsError
        Naming both parameters and the path.
    """
    seen: dict[str, tuple[str, str]] = {}
    for parameter, path in outputs.items():
        if path is None:
            continue
        path = os.fspath(path)
        real = os.path.join(os.path.realpath(os.path.dirname(os.path.abspath(path))),
                            os.path.basename(path.rstrip("/" + os.sep)))
        for other, (other_path, other_real) in seen.items():
            same = real == other_real
            if not same and os.path.exists(real) and os.path.exists(other_real):
                same = os.path.samefile(real, other_real)
            if same:
                raise OutputExistsError(
                    f"{parameter} {path} and {other} {other_path} are the same path: one "
                    "job's two outputs would overwrite each other; give different names")
        seen[parameter] = (path, real)


def check_output(path: str | os.PathLike, *, directory: bool = False,
                 overwrite: bool = False, job: str | None = None, parameter: str = "path",
                 how: str = "overwrite=True") -> None:
    """Check an output path before any work: :func:`check_replace`, and the right kind.

    On top of :func:`check_replace`'s rule, refused whatever `overwrite` says: a
    directory where a file is meant, a file (or a directory that is not a zarr store)
    where a zarr store is meant, and a path below a file. A missing directory is not an
    error here (the CLI creates it; :func:`save_map` refuses it).

    Parameters
    ----------
    path : str or os.PathLike
        The output about to be written.
    directory : bool, default False
        Whether the output is a zarr store (a directory) rather than a file.
    overwrite, job, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        If something is in the way (see above); the message names `path` and what is
        there.
    kinkmap.checks.KinkmapTypeError
        (a TypeError) If `overwrite` is not a bool.
    """
    overwrite = checks.flag("overwrite", overwrite)   # the one type rule
    path = os.fspath(path)
    if not path or path.endswith(("/", os.sep)) and not directory:
        raise OutputExistsError(f"{parameter} {path!r}: give a file name, not a directory")
    ancestor = os.path.dirname(path.rstrip("/" + os.sep))
    while ancestor and not os.path.lexists(ancestor):
        parent = os.path.dirname(ancestor)
        if parent == ancestor:
            break
        ancestor = parent
    if ancestor and os.path.lexists(ancestor) and not os.path.isdir(ancestor):
        raise OutputExistsError(f"{parameter} {path}: {ancestor} is a file, not a directory")
    if not os.path.lexists(path):
        return
    kind = special_file(path)
    if kind:
        # never opened: reading a FIFO for its job key would wait for a writer
        raise OutputExistsError(
            f"{parameter} {path}: a {kind} is there; kinkmap writes only regular files "
            "and zarr directories and does not replace it, even when asked: choose "
            "another name")
    store = os.path.isdir(path) and (os.path.isfile(os.path.join(path, "zarr.json"))
                                     or os.path.isfile(os.path.join(path, ".zgroup")))
    if directory and not os.path.isdir(path):
        raise OutputExistsError(
            f"{parameter} {path}: {describe_existing(path)} is there, where a zarr store (a "
            "directory) goes; kinkmap does not replace a file with a directory, even when "
            "asked: delete it or choose another name")
    if directory and not store:
        raise OutputExistsError(
            f"{parameter} {path}: a directory that is not a zarr store is there; kinkmap "
            "never deletes one, even when asked: delete it or choose another name")
    if not directory and os.path.isdir(path) and not store:
        raise OutputExistsError(f"{parameter} {path} is a directory; give a file name")
    check_replace(path, overwrite=overwrite, job=job, parameter=parameter, how=how)


def write_output(path: str | os.PathLike, write: Callable[[str], Any], *,
                 overwrite: bool = False, job: str | None = None, parameter: str = "path",
                 how: str = "overwrite=True") -> None:
    """:func:`check_output`, then ``write(tmp)`` through :func:`replace_atomically`.

    The check runs first (before `write` does any work) and again just before the
    temporary file is moved onto `path`, so that a file that appeared meanwhile is not
    replaced either. `write` should store `job` in the file (:data:`JOB_ATTR`, or
    :func:`figure_metadata` for a figure) so that the same job may replace it later.

    Parameters
    ----------
    path : str or os.PathLike
        The output file; its directory must exist.
    write : callable
        ``write(tmp)`` writes the whole file at the path `tmp`.
    overwrite, job, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        See :func:`check_output`; nothing is written then.
    OSError
        If the file cannot be written (the temporary file is removed).
    """
    def check():
        check_output(path, overwrite=overwrite, job=job, parameter=parameter, how=how)
    check()
    replace_atomically(path, write, check=check)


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

    A `path` ending in ``.zarr`` is written as a zarr store (see the module docstring),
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
        The map; must follow the schema in the module docstring.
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
    problems = _schema_problems(ds, reading=False)
    if problems:
        raise ValueError("ds is not a valid kinkmap map: " + "; ".join(problems))
    checks.flag("compute", compute)
    checks.callback("progress", progress)
    given = os.fspath(path)
    directory = is_zarr_path(given)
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
    if is_zarr_path(path):
        replace_directory(path, lambda tmp: _write_zarr(box.ds, tmp, progress), check=check)
    else:
        replace_atomically(path, lambda tmp: _write(box.ds, tmp, progress), check=check)


# -- kinkmap's own temporary names -------------------------------------------------------
# One builder and one reader: ".NAME.tmp-PID-HEX" (being written) and ".NAME.old-PID-HEX"
# (a zarr store being replaced, renamed aside), beside NAME.

_TEMP_NAME = re.compile(r"^\.(?P<name>.+)\.(?P<kind>tmp|old)-(?P<pid>\d+)-(?P<hex>[0-9a-f]{12})$")


def temporary_path(path: str | os.PathLike, kind: str = "tmp") -> str:
    """A new temporary name beside `path`: ``.{name}.{kind}-{pid}-{12 hex digits}``."""
    directory, name = os.path.split(os.fspath(path))
    return os.path.join(directory, f".{name}.{kind}-{os.getpid()}-{secrets.token_hex(6)}")


def parse_temporary(name: str) -> tuple[str, str, int] | None:
    """``(name it stands for, kind, pid)`` of a :func:`temporary_path` base name, or None.

    >>> parse_temporary(".map.nc.tmp-123-0a1b2c3d4e5f")
    ('map.nc', 'tmp', 123)
    """
    m = _TEMP_NAME.match(name)
    return (m["name"], m["kind"], int(m["pid"])) if m else None


_MAGIC = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89PNG\r\n\x1a\n",
          b"%PDF", b"<?xml", b"<svg")


def _looks_written_by_us(p: str) -> bool:
    """Whether the temporary `p` holds what kinkmap writes there: a file that is empty or
    starts as a netCDF/HDF5, PNG, PDF or SVG file does, a directory whose entries are a
    zarr store's (``zarr.json`` and arrays) does; anything else may be the user's."""
    if os.path.islink(p):
        return False
    if os.path.isdir(p):
        return all(e == "zarr.json" or os.path.isdir(os.path.join(p, e))
                   for e in os.listdir(p))
    if not os.path.isfile(p):
        return False
    with open(p, "rb") as fh:
        head = fh.read(16)
    return not head or head.startswith(_MAGIC)


def stale_temporaries(path: str | os.PathLike) -> list[str]:
    """kinkmap's temporaries beside `path` that a dead process left behind.

    Only names :func:`temporary_path` makes for `path`, of a process of this machine that
    is no longer alive (:func:`kinkmap.machine.pid_alive`), holding what kinkmap writes
    (:func:`_looks_written_by_us`): a file of the user's that happens to look like one is
    never listed.
    """
    from .machine import pid_alive

    directory, name = os.path.split(os.path.abspath(os.fspath(path)))
    out = []
    with contextlib.suppress(OSError):
        for entry in sorted(os.listdir(directory)):
            parsed = parse_temporary(entry)
            if parsed is None or parsed[0] != name or parsed[2] == os.getpid() \
                    or pid_alive(parsed[2]):
                continue
            full = os.path.join(directory, entry)
            if _looks_written_by_us(full):
                out.append(full)
    return out


def remove_stale_temporaries(path: str | os.PathLike, *, what: str = "temporary file",
                             warn: Callable[[str], Any] | None = None) -> list[str]:
    """Remove :func:`stale_temporaries` of `path`, saying so for each (``warn(message)``,
    by default a :class:`KinkmapFileWarning`; `what` names the file in the message); a
    store renamed aside (``.old-``) while `path` is missing is put back instead.
    Returns what was removed or restored."""
    import shutil

    if warn is None:
        def warn(message):
            warnings.warn(message, KinkmapFileWarning, stacklevel=4)
    done = []
    for p in stale_temporaries(path):
        parsed = parse_temporary(os.path.basename(p))
        try:
            if parsed[1] == "old" and not os.path.lexists(path):
                os.rename(p, path)
                warn(f"restored {os.fspath(path)!r} from {p!r}, where a killed kinkmap "
                     "process had moved it aside while replacing it")
            else:
                shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
                warn(f"removed {p!r}, a {what} left by a killed kinkmap process")
        except FileNotFoundError:       # another process cleaned it meanwhile
            continue
        done.append(p)
    return done


class KinkmapFileWarning(UserWarning):
    """kinkmap removed or restored a file of its own (a killed process's temporary)."""


def replace_atomically(path: str | os.PathLike, write: Callable[[str], Any], *,
                       check: Callable[[], Any] | None = None) -> None:
    """``write(tmp)`` a file at a temporary name beside `path`, fsync it, os.replace it
    onto `path`; on any failure (KeyboardInterrupt included) the temporary file is removed
    and `path` is left as it was. The temporary name is ``.{name}.tmp-{pid}-{hex}``.

    ``check()``, if given, runs just before the replacement; if it raises (e.g.
    :func:`check_output` finding a file that appeared meanwhile), nothing is replaced.
    It decides nothing by itself: use :func:`write_output` for a checked write."""
    directory = os.path.dirname(os.fspath(path))
    remove_stale_temporaries(path)
    tmp = temporary_path(path)
    try:
        write(tmp)
        with open(tmp, "r+b") as f:  # r+ because Windows refuses fsync on read-only
            os.fsync(f.fileno())
        if check is not None:
            check()
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise
    _fsync_directory(directory)


def _write(ds: xr.Dataset, target: str, progress: Callable[[float], Any] | None) -> None:
    """``ds.to_netcdf(target)`` with the map encoding, streaming dask chunks."""
    ds = ds.copy(deep=False)  # shallow: no data copied; encodings below are our own
    for var in ds.variables.values():
        var.encoding = {}
    encoding = {}
    for name, var in ds.data_vars.items():
        enc = dict(_COMPRESSION, fletcher32=True)
        if var.dtype == np.int8 or var.dtype == bool:
            enc["_FillValue"] = None  # no masking: every code is data
        encoding[name] = enc
    for name, var in ds.coords.items():
        if var.ndim:
            # a checksum, so that a flipped byte in a coordinate is an error, not another map
            encoding[name] = {"fletcher32": True}

    report = progress if progress is not None else (lambda fraction: None)
    report(0.0)
    to_netcdf = functools.partial(ds.to_netcdf, target, engine=_ENGINE, format="NETCDF4",
                                  encoding=encoding)
    if all(var.chunks is None for var in ds.variables.values()):  # nothing dask-backed
        to_netcdf()
    elif _distributed_active():
        # xarray sees the distributed scheduler: the workers reopen the file one at a
        # time under a distributed lock and write their chunks, so they must see
        # target's directory.
        to_netcdf(compute=False).compute()
    else:
        # Threads, whatever the global scheduler (a "processes" scheduler cannot share
        # the HDF5 handle), unless the caller asked for the synchronous one (chunks in
        # order: the same file layout every run); xarray picks its lock from the
        # scheduler active at the call.
        if dask.config.get("scheduler", None) in ("synchronous", "sync", "single-threaded"):
            _write_in_order(ds, target, to_netcdf, report)
        else:
            with dask.config.set(scheduler="threads"), _Progress(report):
                to_netcdf(compute=False).compute()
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


class _Progress(Callback):
    """dask local-scheduler callback reporting the fraction of tasks finished."""

    def __init__(self, report: Callable[[float], Any]):
        super().__init__()
        self._report = report

    def _posttask(self, key, result, dsk, state, worker_id) -> None:
        done = len(state["finished"])
        todo = sum(len(state[k]) for k in ("ready", "waiting", "running"))
        self._report(done / max(done + todo, 1))


def _distributed_active() -> bool:
    """Whether dask's current scheduler is a ``distributed`` client."""
    try:
        from distributed import Client
    except ImportError:
        return False
    return isinstance(getattr(dask.base.get_scheduler(), "__self__", None), Client)


def _fsync_directory(directory: str) -> None:
    """Make the rename durable on POSIX; a no-op where directories cannot be opened."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# -- zarr stores --------------------------------------------------------------------------

def is_zarr_path(path: str | os.PathLike) -> bool:
    """Whether `path` names a zarr store: it ends in ``.zarr`` or is a directory holding
    a ``zarr.json`` (zarr format 3) or ``.zgroup`` (format 2)."""
    path = os.fspath(path)
    if path.rstrip("/\\").lower().endswith(_ZARR_SUFFIX):
        return True
    return os.path.isdir(path) and (os.path.exists(os.path.join(path, "zarr.json"))
                                    or os.path.exists(os.path.join(path, ".zgroup")))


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
        written and checked by :func:`open_map`).
    """
    from zarr.codecs import BloscCodec, Crc32cCodec

    encoding = {}
    for name, var in ds.variables.items():
        enc: dict[str, Any] = {"compressors": [
            BloscCodec(cname="zstd", clevel=_ZSTD_LEVEL, shuffle="bitshuffle"), Crc32cCodec()]}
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


def _write_zarr(ds: xr.Dataset, target: str, progress: Callable[[float], Any] | None) -> None:
    """``ds.to_zarr(target)`` with the map encoding, then the complete mark."""
    ds = ds.copy(deep=False)
    for var in ds.variables.values():
        var.encoding = {}
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in (ZARR_COMPLETE, ZARR_SWEEP)}
    report = progress if progress is not None else (lambda fraction: None)
    report(0.0)
    to_zarr = functools.partial(ds.to_zarr, target, mode="w-", zarr_format=3,
                                consolidated=False, write_empty_chunks=True,
                                encoding=zarr_encoding(ds))
    if all(var.chunks is None for var in ds.variables.values()):
        to_zarr()
    elif _distributed_active():
        to_zarr(compute=False).compute()
    else:
        with dask.config.set(scheduler="threads"), _Progress(report):
            to_zarr(compute=False).compute()
    mark_complete(target)
    report(1.0)


def mark_complete(store: str | os.PathLike) -> None:
    """Set the group attribute ``kinkmap_complete = true`` of the zarr store; call only
    once every chunk is written. (Metadata is not consolidated: zarr format 3 does not
    specify it, and a store is opened once per map.)"""
    import zarr

    group = zarr.open_group(os.fspath(store), mode="r+")
    group.attrs[ZARR_COMPLETE] = True


def _fsync_tree(root: str) -> None:
    for directory, _, files in os.walk(root):
        for name in files:
            with open(os.path.join(directory, name), "r+b") as f:
                os.fsync(f.fileno())
        _fsync_directory(directory)


def replace_directory(path: str | os.PathLike, write: Callable[[str], Any], *,
                      check: Callable[[], Any] | None = None) -> None:
    """:func:`replace_atomically` for a directory (a zarr store).

    ``write(tmp)`` fills a temporary directory ``.{name}.tmp-{pid}-{hex}`` beside `path`;
    its files are fsynced and it is renamed onto `path`. An existing kinkmap zarr store at
    `path` is first renamed aside and deleted after: `path` holds the old store, nothing
    for an instant, or the complete new one, never a partial one. On any failure the
    temporary directory is removed. ``check()``, if given, runs just before the rename
    (see :func:`replace_atomically`).

    Raises
    ------
    ValueError
        If `path` exists and is not a zarr store (a file, or a directory without
        ``zarr.json``): it is never deleted.
    """
    import shutil

    path = os.fspath(path)
    if os.path.lexists(path) and not (os.path.isdir(path) and
                                      os.path.exists(os.path.join(path, "zarr.json"))):
        raise ValueError(f"{path!r} exists and is not a zarr store; not replacing it "
                         "(delete it or choose another name)")
    directory = os.path.dirname(path)
    remove_stale_temporaries(path)
    tmp = temporary_path(path)
    old = temporary_path(path, "old")
    try:
        write(tmp)
        _fsync_tree(tmp)
        if check is not None:
            check()
        if os.path.exists(path):
            os.rename(path, old)
        os.rename(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if os.path.exists(old) and not os.path.exists(path):
            os.rename(old, path)
        raise
    _fsync_directory(directory or ".")
    shutil.rmtree(old, ignore_errors=True)


def _open_zarr(path: str, chunks) -> xr.Dataset:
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
        typed = _typed(name)
        got = var.attrs.get("flag_values")
        if typed is not None and typed.flags is not None and isinstance(got, list) \
                and all(isinstance(x, int) and -128 <= x < 128 for x in got):
            var.attrs["flag_values"] = np.asarray(got, dtype=np.int8)
    return ds


# -- reading ----------------------------------------------------------------------------

def _unknown_codes(ds: xr.Dataset) -> list[str]:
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
        attributes as written (the units of a kinkmap 0.1.0 file read as today's: its
        ``scene_units`` become the ``units``). The file's job key (global attribute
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
    if is_zarr_path(path):
        ds = _open_zarr(path, chunks)
    else:
        _check_file(path)
        try:
            ds = xr.open_dataset(path, engine=_ENGINE, chunks=chunks)
        except Exception as exc:
            raise ValueError(f"{path!r} cannot be read as netCDF, the file is truncated or "
                             f"corrupt: {type(exc).__name__}: {exc}") from exc
    try:
        problems = _schema_problems(ds, reading=True)
        if problems:
            raise ValueError(f"{path!r}: " + "; ".join(problems))
        if chunks is None:
            try:
                ds.load()
            except Exception as exc:
                raise ValueError(f"{path!r}: reading the data failed, the file is "
                                 f"truncated or corrupt: {type(exc).__name__}: {exc}"
                                 ) from exc
            bad = _unknown_codes(ds)
            if bad:
                raise ValueError(f"{path!r}: " + "; ".join(bad) + " (the file is corrupt or "
                                 "was not written by kinkmap)")
    except BaseException:
        ds.close()
        raise
    if chunks is None:
        ds.close()
    _read_legacy_units(ds)
    job = ds.attrs.pop(JOB_ATTR, None)     # the attributes as they were given to save_map
    if isinstance(job, str) and job:
        mark_job(ds, job)
    return ds


def _read_legacy_units(ds: xr.Dataset) -> None:
    """Units of a kinkmap 0.1.0 file (``units = "1"``, ``scene_units``) as written now."""
    for var in ds.variables.values():
        if "scene_units" in var.attrs and var.attrs.get("units") == "1":
            var.attrs["units"] = var.attrs.pop("scene_units")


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
