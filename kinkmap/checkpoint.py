"""Checkpointed sweeps: a grid computed chunk by chunk into a zarr store, resumable.

:func:`sweep_to_file` runs :func:`kinkmap.sweep` on a grid split into rectangular
chunks along its outer dimensions and writes every finished chunk into a zarr store
(:mod:`kinkmap.io`'s map format: blosc-zstd, a crc32c checksum per chunk) whose chunks are the
sweep's. For a netCDF output the store is the checkpoint, beside the output::

    MAP.nc.partial/
        lock           held (flock) by the one process writing MAP.nc
        store.zarr/    the map's arrays, the done flags, the sweep record

and the netCDF file is written from it at the end; for a ``.zarr`` output the store
*is* the output, and ``MAP.zarr.partial/`` holds only the lock. In the store, the
group attribute ``kinkmap_sweep`` records the sweep's fingerprint and chunk layout, and
the array ``kinkmap_done`` one int8 flag per chunk, set to 1 only after that chunk's
data is written: a chunk whose flag is 0 is computed again, whatever its data. The store
is created whole (in a temporary directory, then renamed), so it exists complete or not
at all. With ``scheduler=`` the chunks are computed and written by the workers of a dask
cluster (:mod:`kinkmap.cluster`), each into its own region, with the same flags.

Killed at any moment (SIGINT, SIGTERM, SIGKILL, power loss), the same call run again
reads the done flags, verifies those chunks (present, checksum right), computes only the
others, writes the netCDF map with :func:`kinkmap.save_map` (atomic: the output path
never holds a partial file) and removes the checkpoint directory; a ``.zarr`` output
gets the attribute ``kinkmap_complete`` last, without which :func:`kinkmap.open_map`
refuses it. Every point is computed by the same kernels as an eager
:func:`kinkmap.sweep`, whose per-point results do not depend on the other points of the
batch, so the map's values are bitwise those of an uninterrupted eager sweep.

A checkpoint is tied to its sweep by a fingerprint: sha256 of a canonical JSON of the
coordinate values (the sha256 of the bytes of every float64 axis, hashed in place a block
of :data:`kinkmap.io.HASH_BLOCK` values at a time, so that it costs no copy of the axis), methods,
method options (defaults filled in), outputs, salt model and the kinkmap, numba and
numpy versions. A checkpoint with another fingerprint is refused
(:class:`CheckpointError`), never mixed in; ``fresh=True`` (the CLI's ``--fresh``)
discards it.

Before anything is made or written, :func:`sweep_to_file` estimates the sweep
(:func:`kinkmap.budget.estimate_sweep`: its points, peak memory, and the disk of the store
and the map, uncompressed, or as a pilot's values compress when that bound does not fit)
and refuses what does not fit (:class:`kinkmap.budget.BudgetError`). The store's chunks
are compressed like every zarr map (blosc, bit shuffle and zstd, :func:`kinkmap.io.
zarr_encoding`): 15.4 bytes per point on the default scene's (sigma1, D) grid, whose
variables hold 78 bytes per point uncompressed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import errno
import hashlib
import json
import math
import os
import pathlib
import secrets
import shutil
import signal
import socket
import warnings
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from . import checks
from ._version import __version__
from .budget import Estimate, checked_plan
from .io import (ZARR_COMPLETE, ZARR_DONE, ZARR_SWEEP, is_zarr_path, mark_complete,
                 zarr_encoding)
from .io import (JOB_ATTR, OutputExistsError, array_digest, check_output, check_replace,
                 parse_temporary, remove_stale_temporaries, temporary_path,
                 describe_existing, file_job, map_job)
from .machine import pid_alive, signals_as_interrupts
from .sweep import SweepPlan, history_time

try:                                    # POSIX advisory locks; absent on Windows
    import fcntl
except ImportError:                     # pragma: no cover - exercised by monkeypatching
    fcntl = None

__all__ = ["sweep_to_file", "checkpoint_dir", "store_path", "CheckpointError", "CheckpointWarning",
           "SweepInterrupted", "DEFAULT_CHUNK_POINTS", "CHECKPOINT_FORMAT",
           "check_sweep_output"]

CHECKPOINT_FORMAT = 1
SUFFIX = ".partial"
STORE = "store.zarr"
LOCK = "lock"
DEFAULT_CHUNK_POINTS = 1 << 20          # about 1.4 s of the exact method on two cores
# A costlier method (Method.cost_per_point, relative to exact) gets a default chunk
# smaller in proportion, so that Ctrl-C (handled between kernel calls) and checkpoints
# stay a few seconds apart.
MIN_DEFAULT_CHUNK_POINTS = 1 << 12
_RETRIES = 3                            # assembly attempts when a chunk file goes bad


class CheckpointError(ValueError):
    """A checkpoint cannot be used: another config's, locked by a live process, damaged."""


class CheckpointWarning(UserWarning):
    """Something was repaired on resume (an unreadable chunk, a stale lock or temp file)."""


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was stopped by SIGINT or SIGTERM; the finished chunks are kept.

    ``str(exc)`` says how far it got and how to resume. Attributes: ``path`` (the
    output), ``partial`` (the checkpoint directory), ``chunks_done``, ``chunks_total``,
    ``signal_name`` ("SIGINT", "SIGTERM" or "SIGHUP") and its number ``signum``.
    """

    def __init__(self, message, *, path=None, partial=None, chunks_done=0, chunks_total=0,
                 signal_name="SIGINT"):
        super().__init__(message)
        self.path = path
        self.partial = partial
        self.chunks_done = chunks_done
        self.chunks_total = chunks_total
        self.signal_name = signal_name
        self.signum = int(getattr(signal, signal_name, signal.SIGINT))

    def __str__(self):
        return str(self.args[0]) if self.args else ""


def checkpoint_dir(path) -> pathlib.Path:
    """The checkpoint directory of output `path`: ``path + ".partial"``."""
    return pathlib.Path(os.path.abspath(os.fspath(path)) + SUFFIX)


# -- the plan ----------------------------------------------------------------------------

_SWEEP_ONLY = {"progress": "pass progress= to sweep_to_file itself"}


def _plan(sweep_kwargs, *, estimate=None, **estimate_args):
    """Validate `sweep_kwargs` as :func:`kinkmap.sweep` would, and refuse what does not
    fit: (plan, template, chunks).

    The estimate of a checkpointed sweep (:func:`kinkmap.budget.estimate_sweep` with
    `estimate_args`: the output, chunk_points, scheduler) is checked before the plan makes
    the axes (:class:`kinkmap.budget.BudgetError`), and passed to ``estimate(est)`` if
    given. The template is the lazy Dataset of
    ``sweep(**sweep_kwargs, chunks={})``: its coords and attributes are those of the
    eager sweep; nothing is computed. ``chunks`` is the normalised
    ``sweep_kwargs["chunks"]`` (per-dimension sizes) or None.
    """
    if not isinstance(sweep_kwargs, Mapping):
        raise ValueError(f"sweep_kwargs must be a dict of kinkmap.sweep keyword arguments, "
                         f"got {type(sweep_kwargs).__name__}")
    kwargs = dict(sweep_kwargs)
    chunks = kwargs.pop("chunks", None)
    for key, why in _SWEEP_ONLY.items():
        if key in kwargs:
            raise ValueError(f"sweep_kwargs must not contain {key!r}: {why}")
    for key in kwargs:
        if not isinstance(key, str):
            raise ValueError(f"sweep_kwargs keys must be str, got {key!r}")
    if "D" not in kwargs:
        raise ValueError("sweep_kwargs lacks 'D' (the initial curvature(s) kappa(0))")
    estimate_args.setdefault("route", "cluster" if estimate_args.get("scheduler")
                             else "checkpointed")
    plan, est = checked_plan(kwargs, chunks=chunks, **estimate_args)
    if estimate is not None:
        estimate(est)
    template = plan.template()
    if chunks is not None:
        chunks = plan.normalise_chunks(chunks)
    return plan, template, chunks


def _hex(x):
    return float(x).hex()


def _jsonable(value):
    """Option values and salt fields in an exact, canonical JSON form."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float, np.integer, np.floating)):
        return _hex(value)
    if value is None or isinstance(value, str):
        return value
    return repr(value)


def _fingerprint_parts(plan):
    """{part name: canonical JSON-able value}; a mismatch message names the parts."""
    import numba

    parts = {}
    for name, v in plan.values.items():
        if name in plan.axis_specs:     # as asked for: the values may differ on another CPU
            parts[f"coordinate {name}"] = plan.axis_specs[name]
        elif np.ndim(v):
            arr = np.asarray(v)
            parts[f"coordinate {name}"] = {
                "n": int(arr.size), "sha256": array_digest(arr),
                "first": _hex(arr[0]), "last": _hex(arr[-1])}
        else:
            parts[f"coordinate {name}"] = {"scalar": _hex(v)}
    parts["methods"] = [m.name for m in plan.methods]
    parts["method options"] = {m: {k: _jsonable(x) for k, x in sorted(o.items())}
                               for m, o in plan.options.items()}
    parts["outputs"] = list(plan.output_names())
    parts["salt model"] = (None if plan.salt is None else
                           {k: _jsonable(x) for k, x in dataclasses.asdict(plan.salt).items()})
    parts["software versions"] = {"kinkmap": __version__, "numba": numba.__version__,
                                  "numpy": np.__version__}
    return parts


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def _digest(obj) -> str:
    return hashlib.sha256(_canonical(obj).encode()).hexdigest()


def _summary(plan):
    """Human-readable description of each fingerprint part (for error messages)."""
    out = {}
    for name, v in plan.values.items():
        if np.ndim(v):
            out[f"coordinate {name}"] = f"{v.size} values [{v[0]:.6g} .. {v[-1]:.6g}]"
        else:
            out[f"coordinate {name}"] = f"{v:.17g}"
    out["methods"] = ", ".join(m.name for m in plan.methods)
    out["method options"] = "; ".join(f"{m}: " + ", ".join(f"{k}={x!r}" for k, x in o.items())
                                      for m, o in plan.options.items())
    out["outputs"] = ", ".join(plan.output_names())
    out["salt model"] = "none" if plan.salt is None else repr(plan.salt)
    return out


# -- chunk layout ------------------------------------------------------------------------

def default_chunk_points(plan) -> int:
    """Points per chunk: DEFAULT_CHUNK_POINTS over the costliest method's cost per point,
    rounded down to a power of two, at least MIN_DEFAULT_CHUNK_POINTS."""
    points = DEFAULT_CHUNK_POINTS
    for m in plan.methods:
        cost = m.cost_per_point(plan.options[m.name])
        if cost > 1.0:
            scaled = DEFAULT_CHUNK_POINTS / cost
            points = min(points, max(MIN_DEFAULT_CHUNK_POINTS,
                                     1 << int(math.floor(math.log2(max(scaled, 1.0))))))
    return points


def chunk_shape(shape, chunk_points):
    """Chunk sizes per dimension: whole inner dimensions, the next one cut, outer ones 1.

    Chunks are C-order slabs of at most ``chunk_points`` points (at least one point).
    """
    chunk = [1] * len(shape)
    inner = 1
    for ax in range(len(shape) - 1, -1, -1):
        if inner * shape[ax] <= chunk_points:
            chunk[ax] = shape[ax]
            inner *= shape[ax]
        else:
            step = max(1, chunk_points // inner)
            pieces = -(-shape[ax] // step)
            chunk[ax] = -(-shape[ax] // pieces)     # equal pieces, none much smaller
            break
    return chunk


_default_chunk_points = default_chunk_points     # the names of kinkmap <= 0.1
_chunk_shape = chunk_shape


class _Layout:
    """The grid's chunks: index -> per-dimension slices."""

    def __init__(self, shape, chunk):
        self.shape = tuple(int(s) for s in shape)
        self.chunk = tuple(int(c) for c in chunk)
        self.grid = tuple(-(-s // c) for s, c in zip(self.shape, self.chunk))
        self.n = math.prod(int(g) for g in self.grid)

    def slices(self, index):
        pos = np.unravel_index(index, self.grid) if self.grid else ()
        return tuple(slice(int(p) * c, min(s, (int(p) + 1) * c))
                     for p, c, s in zip(pos, self.chunk, self.shape))

    def block_shape(self, index):
        return tuple(sl.stop - sl.start for sl in self.slices(index))

    def points(self, index):
        return math.prod(self.block_shape(index))


# -- the store ---------------------------------------------------------------------------

def store_path(path) -> pathlib.Path:
    """The zarr store a sweep into output `path` writes its chunks to: `path` itself for
    a ``.zarr`` output, ``path + ".partial/store.zarr"`` for a netCDF one."""
    path = pathlib.Path(os.path.abspath(os.fspath(path)))
    return path if is_zarr_path(path) else checkpoint_dir(path) / STORE


def _zarr():
    import zarr
    return zarr


def _open_arrays(store, variables, mode="r"):
    """{name: zarr.Array} of the data variables and the done flags of `store`."""
    zarr = _zarr()
    # a chunk equal to the fill value is data too: written, so that a missing one shows
    return {v: zarr.open_array(os.fspath(store), path=v, mode=mode)
            .with_config({"write_empty_chunks": True}) for v in [*variables, ZARR_DONE]}


def _read_sweep_attrs(store: pathlib.Path):
    """The ``kinkmap_sweep`` record of the store (None: no store, or not yet created)."""
    if not (store / "zarr.json").exists():
        return None
    try:
        attrs = dict(_zarr().open_group(os.fspath(store), mode="r").attrs)
    except Exception as exc:               # noqa: BLE001 - any failure: unreadable
        raise CheckpointError(
            f"the checkpoint store {str(store)!r} is unreadable ({type(exc).__name__}: "
            f"{exc}); discard the checkpoint: delete the directory or run again with "
            "fresh=True (kinkmap sweep --fresh)") from exc
    record = attrs.get(ZARR_SWEEP)
    if record is None:
        return None
    if not isinstance(record, dict) or "fingerprint" not in record:
        raise CheckpointError(
            f"the checkpoint store {str(store)!r} has an unreadable {ZARR_SWEEP} record "
            f"({record!r:.80}); discard the checkpoint: delete the directory or run again "
            "with fresh=True (kinkmap sweep --fresh)")
    record = dict(record)
    record["complete"] = attrs.get(ZARR_COMPLETE) is True
    return record


def _create_store(store: pathlib.Path, template, plan, layout, record):
    """A new store at `store`: coordinates, empty data arrays chunked as `layout`, the
    done flags (all 0) and the sweep record, created in a temporary directory and
    renamed into place, so that a store either exists whole or not at all."""
    zarr = _zarr()
    from zarr.codecs import Crc32cCodec

    tmp = pathlib.Path(temporary_path(store))
    try:
        chunks = dict(zip(plan.dims, layout.chunk))
        lazy = template.chunk(chunks) if chunks else template
        lazy.to_zarr(os.fspath(tmp), mode="w-", compute=False, zarr_format=3,
                     consolidated=False, write_empty_chunks=True,
                     encoding=zarr_encoding(lazy, chunks))
        group = zarr.open_group(os.fspath(tmp), mode="r+")
        group.create_array(ZARR_DONE, shape=(layout.n,), chunks=(1,), dtype="int8",
                           fill_value=0, compressors=[Crc32cCodec()],
                           dimension_names=["kinkmap_chunk"])
        group.attrs[ZARR_SWEEP] = record
        os.rename(tmp, store)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _chunk_key_exists(arr, coords) -> bool:
    from zarr.core.sync import sync
    key = arr.metadata.encode_chunk_key(coords)
    return sync(arr.store_path.store.exists(f"{arr.path}/{key}"))


def _write_chunk(arrays, layout, index, data, variables):
    """The block's values into its region of every variable, then its done flag: a
    chunk is marked done only once all its data is in the store."""
    sl = layout.slices(index)
    for v in variables:
        arrays[v][sl] = np.asarray(data[v])
    arrays[ZARR_DONE][index] = 1


def _check_chunk(arrays, layout, index, dtypes):
    """None if chunk `index` of every variable is in the store, decodes (its crc32c
    checksum checked) and has the right shape and dtype, else the reason it is not."""
    sl = layout.slices(index)
    coords = tuple(int(p) for p in np.unravel_index(index, layout.grid)) if layout.grid else ()
    shape = layout.block_shape(index)
    try:
        for v, dtype in dtypes.items():
            arr = arrays[v]
            if not _chunk_key_exists(arr, coords):
                return f"{v} has no chunk {coords} in the store"
            a = np.asarray(arr[sl])
            if a.shape != shape or a.dtype != dtype:
                return f"{v} has shape {a.shape} {a.dtype}, expected {shape} {dtype}"
    except Exception as exc:             # noqa: BLE001 - any failure means "recompute"
        return f"{type(exc).__name__}: {exc}"
    return None


class _ChunkGone(Exception):
    def __init__(self, index, reason):
        super().__init__(f"chunk {index}: {reason}")
        self.index = index
        self.reason = reason


def _load_var(store, index, var, sl, shape, dtype):
    """One variable of one chunk, read from the store (a dask task of the final write)."""
    try:
        a = np.asarray(_zarr().open_array(os.fspath(store), path=var, mode="r")[sl])
    except Exception as exc:             # noqa: BLE001
        raise _ChunkGone(index, f"{type(exc).__name__}: {exc}") from exc
    if a.shape != shape or a.dtype != dtype:
        raise _ChunkGone(index, f"{var} has shape {a.shape} {a.dtype}, expected {shape} {dtype}")
    return a


# -- the lock ----------------------------------------------------------------------------

def _lock_owner(lock_path) -> dict:
    try:
        with open(lock_path) as fh:
            info = json.loads(fh.read() or "{}")
        return info if isinstance(info, dict) else {}
    except (OSError, ValueError):
        return {}


def _describe_owner(info) -> str:
    if not info:
        return "another process"
    return (f"process {info.get('pid', '?')} on {info.get('host', '?')} "
            f"(started {info.get('started', '?')})")


def _lock_record() -> bytes:
    return json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                       "started": _dt.datetime.now(_dt.timezone.utc)
                       .isoformat(timespec="seconds")}).encode()


class _Lock:
    """Exclusive right to write one output. flock where available (released by the
    kernel when the holder dies, even by SIGKILL); elsewhere an O_CREAT|O_EXCL file
    with the holder's pid, taken over when that pid is dead."""

    def __init__(self, partial: pathlib.Path, output: pathlib.Path, warn):
        self.partial = partial
        self.output = output
        self.path = partial / LOCK
        self.fd = None
        self.mode = None
        self._warn = warn

    def _refuse(self, info):
        raise CheckpointError(
            f"another sweep is writing {str(self.output)!r}: {_describe_owner(info)} holds "
            f"the lock {str(self.path)!r}. Wait for it to finish or stop it (it can be "
            "resumed later); two sweeps must not write the same output at once")

    def acquire(self):
        for _ in range(20):
            self.partial.mkdir(exist_ok=True)
            if fcntl is not None and self._try_flock():
                return self
            if self.mode == "flock":       # lock file replaced or directory gone: retry
                continue
            if self._try_pidfile():
                return self
        raise CheckpointError(f"could not take the lock {str(self.path)!r} "
                              "(the checkpoint directory keeps disappearing)")

    def _try_flock(self) -> bool:
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except FileNotFoundError:          # the directory was just removed by its finisher
            self.mode = "flock"
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                self._refuse(_lock_owner(self.path))
            self.mode = None               # flock unsupported here (e.g. some NFS):
            with contextlib.suppress(OSError):   # fall back to the pid file
                if os.path.getsize(self.path) == 0:
                    os.remove(self.path)
            return False
        try:                               # the file we locked must still be the lock
            same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            self.mode = "flock"
            return False
        os.ftruncate(fd, 0)
        os.write(fd, _lock_record())
        os.fsync(fd)
        self.fd, self.mode = fd, "flock"
        return True

    def _try_pidfile(self) -> bool:
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            info = _lock_owner(self.path)
            pid = info.get("pid")
            same_host = info.get("host") == socket.gethostname()
            if isinstance(pid, int) and same_host and pid != os.getpid() \
                    and not pid_alive(pid):
                stale = self.path.with_name(f"{LOCK}.stale-{os.getpid()}-{secrets.token_hex(4)}")
                with contextlib.suppress(FileNotFoundError):
                    os.rename(self.path, stale)
                    os.remove(stale)
                    self._warn(f"took over the stale lock of dead process {pid}")
                return False               # retry the O_EXCL create
            if not info:                   # being written right now, or unreadable
                raise CheckpointError(
                    f"the lock {str(self.path)!r} exists but names no process; if no sweep "
                    f"is writing {str(self.output)!r}, delete the lock file")
            self._refuse(info)
        except FileNotFoundError:
            return False
        os.write(fd, _lock_record())
        os.fsync(fd)
        self.fd, self.mode = fd, "pidfile"
        return True

    def release(self, remove_file=False):
        if self.fd is None:
            return
        if remove_file or self.mode == "pidfile":
            with contextlib.suppress(FileNotFoundError):
                os.remove(self.path)
        os.close(self.fd)                  # drops the flock
        self.fd = None


# -- the sweep ---------------------------------------------------------------------------

def _mismatch_message(partial, manifest, parts, summary):
    what = _differences(manifest, parts, summary)
    return (f"the checkpoint {str(partial)!r} belongs to a different config, not mixing it "
            f"in: {what}. Run the original config again to finish it, or discard it: "
            f"delete the directory or run again with fresh=True (kinkmap sweep --fresh)")


def _differences(manifest, parts, summary, label="checkpoint") -> str:
    """How the sweep recorded in `manifest` differs from this one (`parts`, `summary`);
    `label` names the recorded one."""
    old_parts = manifest.get("parts", {})
    old_summary = manifest.get("summary", {})
    diffs = []
    for key in sorted(set(old_parts) | set(parts)):
        if key not in old_parts or key not in parts or \
                _canonical(old_parts[key]) != _canonical(parts[key]):
            if key == "software versions":
                diffs.append(f"software versions ({label}: {old_parts.get(key)}, "
                             f"now: {parts.get(key)})")
            else:
                diffs.append(f"{key} ({label}: {old_summary.get(key, '?')}, "
                             f"now: {summary.get(key, '?')})")
    return "; ".join(diffs) if diffs else "unknown differences (record format)"


def _check_output_path(path: pathlib.Path, given: str, parameter: str = "path", *,
                       parent: bool = True):
    """Refuse an output path that can never be a sweep's, whatever is asked: its
    directory missing (if `parent`), a directory (not a .zarr store) where the file goes,
    a file where the checkpoint directory goes, a name ending in the checkpoint suffix."""
    if parent and not path.parent.is_dir():
        raise ValueError(f"{parameter} {given}: the output directory {str(path.parent)!r} "
                         "does not exist")
    if path.is_dir() and not is_zarr_path(path):
        raise OutputExistsError(f"{parameter} {given} is a directory; give a file name")
    if path.name.endswith(SUFFIX):
        raise ValueError(f"{parameter} {given}: the name ends in {SUFFIX!r}, the suffix of "
                         "checkpoint directories; choose another name")
    partial = checkpoint_dir(path)
    if os.path.lexists(partial) and not partial.is_dir():
        raise OutputExistsError(
            f"{parameter} {given}: {given}{SUFFIX} is a file, where the sweep keeps its "
            "checkpoint directory; kinkmap does not replace it, even when asked: delete it "
            "or choose another name")
    foreign = sorted(p.name for p in partial.iterdir() if not _checkpoint_entry(p.name)) \
        if partial.is_dir() else []
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5
                                          else "")
        raise OutputExistsError(
            f"{parameter} {given}: {given}{SUFFIX}, the directory where the sweep keeps its "
            f"checkpoint, holds files kinkmap did not make ({shown}); kinkmap never deletes "
            "them, even when asked: move them or choose another output name")


def _checkpoint_entry(name: str) -> bool:
    """Whether `name` is one a checkpoint directory's bookkeeping makes: the lock, a lock
    being taken over, the store and its temporaries."""
    parsed = parse_temporary(name)
    return (name in (LOCK, STORE) or name.startswith(f"{LOCK}.stale-")
            or (parsed is not None and parsed[0] == STORE))


def _existing_output(path: pathlib.Path, given: str, job: str, plan, *,
                     overwrite: bool, fresh: bool, parameter: str, how: str) -> bool:
    """Decide, before any work, about what is at the output `path` and its checkpoint.

    The sweep's own output (a store or checkpoint with the fingerprint of `plan`, or a
    map carrying the job key `job`) is continued or rewritten; a map or file of anything
    else is refused
    (:class:`kinkmap.io.OutputExistsError`, naming `given`, what is there and `how`)
    unless `overwrite`. Another config's unfinished checkpoint is left to :func:`_run`,
    which refuses it, unless `fresh` or `overwrite` discards it.

    Returns
    -------
    bool
        Whether the existing store or checkpoint must be discarded (start fresh).
    """
    parts = _fingerprint_parts(plan)
    fingerprint = _digest(parts)
    if is_zarr_path(path):
        check_output(given, directory=True, overwrite=True, parameter=parameter, how=how)
        if not path.exists():
            return fresh
        try:
            record = _read_sweep_attrs(path)
        except CheckpointError:
            if overwrite:
                return True
            raise
        if record is not None and record.get("fingerprint") == fingerprint:
            return fresh                       # this sweep's own store: resume or rewrite
        if record is not None and not record["complete"]:
            return fresh or overwrite          # another config's unfinished sweep
        if record is not None and not overwrite and file_job(path) != job:
            raise OutputExistsError(
                f"{parameter} {given}: {describe_existing(given)} is already there, of another "
                f"config: {_differences(record, parts, _summary(plan), 'there')}; pass "
                f"{how} to replace it, or choose another name")
        # a finished map of another config, or one written by save_map / kinkmap convert
        check_replace(given, overwrite=overwrite, job=job, parameter=parameter, how=how)
        return True
    check_output(given, overwrite=overwrite, job=job, parameter=parameter, how=how)
    if overwrite and not fresh:
        try:
            record = _read_sweep_attrs(store_path(path))
        except CheckpointError:
            return True                        # an unreadable checkpoint: --force drops it
        return record is not None and record.get("fingerprint") != fingerprint
    return fresh


def check_sweep_output(sweep_kwargs: dict, path, *, overwrite: bool = False,
                       fresh: bool = False, parameter: str = "path",
                       how: str = "overwrite=True") -> str:
    """Check the output of ``sweep_to_file(sweep_kwargs, path)`` before any work.

    :func:`sweep_to_file` does this itself; a caller with more outputs (the CLI's
    ``--plot``) calls it first, to refuse before anything is computed, naming the path
    as the user gave it (`parameter`, e.g. ``"-o"``) and how to replace it (`how`, e.g.
    ``"--force"``).

    Parameters
    ----------
    sweep_kwargs : dict
        As for :func:`sweep_to_file` (validated here).
    path : str or os.PathLike
        The output.
    overwrite, fresh : bool
        As for :func:`sweep_to_file`.
    parameter, how : str
        As for :func:`kinkmap.io.check_replace`.

    Returns
    -------
    str
        The map's job key (:func:`kinkmap.io.map_job`), which the written map carries.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) If `path` holds a map of another sweep or a file not written by
        kinkmap (the message says what is there) and `overwrite` is false; or whatever
        `overwrite` says, if a directory is where the map file goes or a file where a
        zarr store or the checkpoint directory goes.
    ValueError
        Bad `sweep_kwargs`, or a name ending in ``.partial`` (a missing output directory
        is not an error here: the caller creates it).
    CheckpointError
        If an existing store at `path` cannot be read and `overwrite` is false.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    given = os.fspath(path)
    absolute = pathlib.Path(os.path.abspath(given))
    _check_output_path(absolute, given, parameter, parent=False)   # the CLI creates it
    plan, template, _ = _plan(sweep_kwargs)
    job = map_job(template)
    _existing_output(absolute, given, job, plan, overwrite=overwrite, fresh=fresh,
                     parameter=parameter, how=how)
    return job


def sweep_to_file(sweep_kwargs: dict, path, *, chunk_points: int | None = None,
                  progress: Callable[[int, int, str], Any] | None = None, quiet: bool = False,
                  fresh: bool = False, scheduler: str | None = None,
                  overwrite: bool = False,
                  estimate: Callable[[Estimate], Any] | None = None,
                  worker_timeout: float | None = None) -> pathlib.Path:
    """Run ``kinkmap.sweep(**sweep_kwargs)`` into the map file `path`, checkpointed.

    Finished chunks are kept in a zarr store (:func:`store_path`: ``path +
    ".partial/store.zarr"``, or `path` itself when it ends in ``.zarr``); a later call
    with the same `sweep_kwargs` and `path` resumes, computing only the chunks not done
    or unreadable there. A netCDF map is written atomically with
    :func:`kinkmap.save_map` and the checkpoint directory removed; a zarr map is marked
    complete. The values are bitwise those of the eager
    ``kinkmap.sweep(**sweep_kwargs)``; variables, coordinates and attributes are the
    same (the ``history`` attribute carries the time of writing).

    Parameters
    ----------
    sweep_kwargs : dict
        Keyword arguments of :func:`kinkmap.sweep` (``D``, ``sigma1`` or ``eta``,
        ``salt``, ``c``, ``J``, ``r``, ``method``, ``outputs``, method options and swept
        salt parameters), without ``progress``. Validated, by building the sweep plan,
        before anything is written. A ``chunks`` entry (an int or a dict of dimension
        sizes, as for :func:`kinkmap.sweep`) sets the checkpoint's chunk sizes instead
        of `chunk_points`; it is not part of the fingerprint.
    path : str or os.PathLike
        The output: a netCDF file, or a zarr store if it ends in ``.zarr``. Its
        directory must exist. What is there already is this sweep's own (a store or
        checkpoint of the same fingerprint, resumed; a map with the same job key,
        :func:`kinkmap.io.map_job`, rewritten when the sweep completes) or is refused
        before anything is computed (:class:`kinkmap.io.OutputExistsError`, saying what
        is there) unless `overwrite`.
    chunk_points : int, optional
        Points per chunk (>= 1) when a checkpoint is started: C-order slabs, whole inner
        dimensions (D innermost). Default :data:`DEFAULT_CHUNK_POINTS`, less for a
        method that costs more per point than the exact one, in proportion
        (:meth:`kinkmap.solvers.Method.cost_per_point`: rk4's grows with its steps per
        point ``s_max/h``). A resumed checkpoint keeps the layout it was started with.
    progress : callable, optional
        ``progress(done_points, total_points, message)``, called on start/resume, inside
        each chunk, after each chunk (message ``"computed chunk I (K/N chunks done)"``),
        while writing, and at the end (message ``"wrote PATH"``).
    quiet : bool, default False
        Suppress the :class:`CheckpointWarning` s issued when something is repaired
        (an unreadable chunk recomputed, a stale lock or temporary file removed).
    fresh : bool, default False
        Discard an existing checkpoint for `path` (of any config) and start over. A
        finished map of another config is not a checkpoint: only `overwrite` replaces it.
    scheduler : str, optional
        Compute the chunks on a dask cluster instead of in this process: the address of
        a running ``dask scheduler`` (``"tcp://host:8786"``; its workers must reach the
        store's path), or ``"local:N"`` to start a :class:`distributed.LocalCluster` of
        N single-threaded worker processes for this call. A lost worker costs only the
        chunks it was computing, which dask runs again elsewhere.
    worker_timeout : float, optional
        Seconds a cluster sweep waits while its scheduler has no worker before raising
        :class:`kinkmap.cluster.NoWorkersError` (an OSError; the chunks done are kept).
        Default :data:`kinkmap.cluster.WORKER_TIMEOUT` (300); ``math.inf`` waits forever.
    overwrite : bool, default False
        Replace a map or file at `path` that another job wrote, and discard another
        config's checkpoint (a netCDF map is still replaced only once the new one is
        complete). A directory where the file goes, or a file where a store goes, is
        refused even so. Without it the check is made again before the finished map is
        renamed onto `path`: a file that appeared there meanwhile is refused
        (OutputExistsError), the chunks are kept, and a rerun with ``overwrite=True``
        resumes and replaces it.
    estimate : callable, optional
        ``estimate(kinkmap.budget.Estimate)``, called once before anything is written,
        with the sweep's points, peak memory (bytes), disk (bytes: the checkpoint store
        and the map, uncompressed unless that did not fit, then as measured on a pilot)
        and the free space (:func:`kinkmap.budget.estimate_sweep`).

    Returns
    -------
    pathlib.Path
        The absolute path of the written map.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) What is at `path` is not this sweep's and `overwrite` is false (see
        `path`); raised before anything is computed or written.
    ValueError
        Bad `sweep_kwargs` (the messages of :func:`kinkmap.sweep`), bad arguments, or an
        output path whose directory does not exist.
    kinkmap.budget.BudgetError
        (a ValueError) The sweep does not fit: its peak memory exceeds half the memory
        available, or what it writes exceeds 95 % of the free space on the output's disk
        (the message gives the numbers and what to change). Raised before the axes are
        made and before anything is written.
    CheckpointError
        (a ValueError) The checkpoint belongs to a different config, is damaged beyond
        repair, or another live process is writing `path`.
    SweepInterrupted
        (a KeyboardInterrupt) SIGINT or SIGTERM arrived; finished chunks are kept and the
        message says how to resume. The output path is untouched.
    OSError
        The files cannot be written.
    """
    checks.callback("progress", progress)
    checks.callback("estimate", estimate)
    checks.flag("quiet", quiet)
    checks.flag("fresh", fresh)
    if chunk_points is not None and (isinstance(chunk_points, (bool, np.bool_))
                                     or not isinstance(chunk_points, (int, np.integer))
                                     or chunk_points < 1):
        raise ValueError(f"chunk_points must be an int >= 1 or None, got {chunk_points!r}")
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    if scheduler is not None:
        from .cluster import check_scheduler
        check_scheduler(scheduler)
    if worker_timeout is not None:
        from .cluster import check_worker_timeout
        check_worker_timeout(worker_timeout)
    given = os.fspath(path)
    path = pathlib.Path(os.path.abspath(given))
    _check_output_path(path, given)
    # user errors, and work that does not fit (BudgetError), raise here, before any write
    plan, template, chunks = _plan(sweep_kwargs, output=path, chunk_points=chunk_points,
                                   scheduler=scheduler, estimate=estimate)
    if chunks is not None and chunk_points is not None:
        raise ValueError("give chunk_points or sweep_kwargs['chunks'] (per-dimension chunk "
                         "sizes), not both")
    layout_request = chunks if chunks is not None else chunk_points
    parts = _fingerprint_parts(plan)
    fingerprint = _digest(parts)
    template.attrs[JOB_ATTR] = map_job(template)   # written into the store and the map
    fresh = _existing_output(path, given, template.attrs[JOB_ATTR], plan,
                             overwrite=overwrite, fresh=fresh, parameter="path",
                             how="overwrite=True")
    report = progress if progress is not None else (lambda done, tot, msg: None)

    def warn(message):
        if not quiet:
            warnings.warn(message, CheckpointWarning, stacklevel=3)

    partial = checkpoint_dir(path)
    state = {"done": 0, "n": 0}
    lock = _Lock(partial, path, warn)
    try:
        with signals_as_interrupts():
            lock.acquire()
            try:
                _run(plan, template, parts, fingerprint, path, partial, layout_request,
                     fresh, report, warn, lock, state, sweep_kwargs, scheduler, overwrite,
                     worker_timeout)
            finally:
                # a .zarr output's checkpoint is the store itself: its lock directory goes
                lock.release(remove_file=is_zarr_path(path))
                if is_zarr_path(path):
                    with contextlib.suppress(OSError):
                        partial.rmdir()
    except KeyboardInterrupt as exc:
        name = getattr(exc, "signal_name", "SIGINT")
        if state.get("written"):
            raise SweepInterrupted(
                f"sweep to {str(path)!r} interrupted by {name} after the map was written: "
                f"{str(path)!r} is complete, but its checkpoint {str(partial)!r} was left "
                "behind; run the same command again (it computes nothing) or delete it",
                path=path, partial=partial, chunks_done=state["done"],
                chunks_total=state["n"], signal_name=name) from None
        saved = store_path(path) if is_zarr_path(path) else partial
        if saved.exists():
            how = (f"{state['done']} of {state['n']} chunks are saved in {str(saved)!r}; run "
                   "the same command again to resume (only the missing chunks are computed)")
        else:
            how = "nothing was saved yet; run the same command again to start over"
        raise SweepInterrupted(
            f"sweep to {str(path)!r} interrupted by {name}: {how}. {str(path)!r} was not "
            "written", path=path, partial=partial, chunks_done=state["done"],
            chunks_total=state["n"], signal_name=name) from None
    return path


def _run(plan, template, parts, fingerprint, path, partial, layout_request, fresh, report,
         warn, lock, state, sweep_kwargs, scheduler, overwrite=False, worker_timeout=None):
    total = plan.size
    store = store_path(path)
    to_zarr = store == path
    # only what this sweep's own bookkeeping made is removed: the store (when it is a
    # kinkmap sweep's), kinkmap's temporaries of dead processes, nothing else in `partial`
    if not to_zarr:
        remove_stale_temporaries(store, what="temporary checkpoint store", warn=warn)
    remove_stale_temporaries(path, what="temporary map file", warn=warn)
    if fresh and store.exists():
        # a .zarr output's replacement was decided by the replace rule (_existing_output);
        # a checkpoint's store is removed only if it is a kinkmap sweep's
        _remove_store(store, foreign=to_zarr)
    dtypes = plan.dtypes()
    variables = {v: dtype.str for v, dtype in dtypes.items()}
    summary = _summary(plan)
    if store.exists() and not (store / "zarr.json").exists():
        raise CheckpointError(f"{str(store)!r} exists and is not a zarr store; "
                              "not touching it (delete it or choose another name)")
    record = _read_sweep_attrs(store)
    if record is None and store.exists():
        raise CheckpointError(
            f"{str(store)!r} is a zarr store not written by a kinkmap sweep (no "
            f"{ZARR_SWEEP} record); kinkmap does not delete it: " +
            ("delete it or run again with overwrite=True (kinkmap sweep --force) to "
             "replace it" if to_zarr else "move it or choose another output name"))
    if record is not None and record.get("fingerprint") != fingerprint:
        raise CheckpointError(_mismatch_message(store if to_zarr else partial, record,
                                                parts, summary))
    if record is None:
        if isinstance(layout_request, dict):
            chunk = [min(layout_request.get(d, n), n) for d, n in zip(plan.dims, plan.shape)]
        else:
            cp = layout_request if layout_request is not None else default_chunk_points(plan)
            chunk = chunk_shape(plan.shape, int(cp))
        layout = _Layout(plan.shape, chunk)
        record = {
            "kinkmap_checkpoint": CHECKPOINT_FORMAT, "output": path.name,
            "fingerprint": fingerprint, "parts": parts, "summary": summary,
            "dims": list(plan.dims), "shape": list(layout.shape),
            "chunk_shape": list(layout.chunk), "chunks": layout.n, "total_points": total,
            "variables": variables,
            "created": history_time(),    # SOURCE_DATE_EPOCH if set: reproducible stores
        }
        _create_store(store, template, plan, layout, record)
        resumed = False
    else:
        if record.get("shape") != list(plan.shape) or record.get("variables") != variables:
            raise CheckpointError(
                f"the checkpoint store {str(store)!r} does not match its fingerprint (shape "
                "or variables differ); discard it: delete the directory or run again with "
                "fresh=True (kinkmap sweep --fresh)")
        chunk = record.get("chunk_shape")
        if not (isinstance(chunk, list) and len(chunk) == len(plan.shape)
                and all(isinstance(c, int) and c >= 1 for c in chunk)):
            raise CheckpointError(
                f"the checkpoint store {str(store)!r} has a bad chunk_shape {chunk!r}; "
                "discard it: delete the directory or run again with fresh=True "
                "(kinkmap sweep --fresh)")
        layout = _Layout(plan.shape, chunk)
        resumed = True
    state["n"] = layout.n
    try:
        arrays = _open_arrays(store, variables, mode="r+")
        if arrays[ZARR_DONE].shape != (layout.n,):
            raise ValueError(f"{ZARR_DONE} has shape {arrays[ZARR_DONE].shape}, expected "
                             f"({layout.n},)")
        flags = np.asarray(arrays[ZARR_DONE][...])
    except Exception as exc:              # noqa: BLE001 - a hand-edited or truncated store
        raise CheckpointError(
            f"the checkpoint store {str(store)!r} is damaged ({type(exc).__name__}: {exc}); "
            "discard it: delete the directory or run again with fresh=True "
            "(kinkmap sweep --fresh)") from exc

    done = set()
    if resumed:
        for index in np.flatnonzero(flags).tolist():
            reason = _check_chunk(arrays, layout, index, dtypes)
            if reason is None:
                done.add(index)
            else:
                arrays[ZARR_DONE][index] = 0
                warn(f"chunk {index} of {str(store)!r} is unreadable ({reason}); "
                     "recomputing it")
    state["done"] = len(done)
    done_points = sum(layout.points(i) for i in done)
    if resumed:
        report(done_points, total, f"resuming from {store if to_zarr else partial}: "
                                   f"{len(done)} of {layout.n} chunks already done")
    else:
        report(0, total, f"starting {layout.n} chunks of up to "
                         f"{math.prod(layout.chunk)} points")

    counter = {"points": done_points}

    def finished(index):
        done.add(index)
        counter["points"] += layout.points(index)
        state["done"] = len(done)
        report(counter["points"], total,
               f"computed chunk {index} ({len(done)}/{layout.n} chunks done)")

    for attempt in range(_RETRIES):
        todo = [i for i in range(layout.n) if i not in done]
        if scheduler is not None and todo:
            _run_on_cluster(scheduler, sweep_kwargs, fingerprint, store, layout, todo,
                            variables, finished, warn=warn, worker_timeout=worker_timeout,
                            note=lambda message: report(counter["points"], total, message))
        else:
            for index in todo:
                _compute_chunk(plan, arrays, layout, index, variables, report,
                               counter["points"], total)
                finished(index)
        if to_zarr:
            mark_complete(store)
            break
        try:
            _save(template, plan, layout, store, dtypes, path, total, report, overwrite)
            break
        except _ChunkGone as gone:
            if attempt == _RETRIES - 1:
                raise CheckpointError(
                    f"chunk {gone.index} of {str(store)!r} keeps becoming unreadable "
                    f"({gone.reason}); check the disk") from None
            arrays[ZARR_DONE][gone.index] = 0
            warn(f"chunk {gone.index} became unreadable while writing the map "
                 f"({gone.reason}); recomputing it")
            done.discard(gone.index)
            counter["points"] -= layout.points(gone.index)
            state["done"] = len(done)
    state["written"] = True
    report(total, total, f"wrote {path}")
    # the map is in place: the checkpoint (for a .zarr output: only the lock) goes
    if not to_zarr:
        _remove_store(store)
    lock.release(remove_file=True)
    with contextlib.suppress(OSError):     # a new writer may have just created a lock
        partial.rmdir()


def _compute_chunk(plan, arrays, layout, index, variables, report, base, total):
    """Compute chunk `index` in this process (numba's threads) and write it."""
    sl = layout.slices(index)
    block = {d: np.asarray(plan.values[d])[s] for d, s in zip(plan.dims, sl)}
    npts = layout.points(index)
    names = [m.name for m in plan.methods]
    nmethods = len(names)

    def inner(stop, n, method):
        frac = (names.index(method) + stop / max(n, 1)) / nmethods
        report(base + int(npts * frac), total, f"chunk {index}: {method}")
    data = plan.compute_block(block, parallel=True, progress=inner)
    _write_chunk(arrays, layout, index, data, variables)


def _run_on_cluster(scheduler, sweep_kwargs, fingerprint, store, layout, todo, variables,
                    finished, note=lambda message: None, warn=lambda message: None,
                    worker_timeout=None):
    """Chunks `todo` computed and written by the workers of `scheduler`, one task each;
    ``finished(index)`` as each completes. A task lost with its worker is run again by
    dask elsewhere; the done flags make a chunk written twice harmless (same values).

    ``note(message)`` gets the dashboard link, each worker's numba threads (once per
    worker) and a line when the scheduler has no worker; ``warn(message)`` one line per
    lost worker. With no worker for `worker_timeout` seconds (default
    :data:`kinkmap.cluster.WORKER_TIMEOUT`) it raises
    :class:`kinkmap.cluster.NoWorkersError`; the chunks done are kept."""
    from distributed import wait

    from . import cluster

    timeout = cluster.check_worker_timeout(
        cluster.WORKER_TIMEOUT if worker_timeout is None else worker_timeout)
    kwargs = {k: v for k, v in sweep_kwargs.items() if k != "chunks"}
    with cluster.connect(scheduler) as client:
        if client.dashboard_link:
            note(f"dask dashboard: {client.dashboard_link}")
        watch = cluster.WorkerWatch(client, timeout, note, warn)
        watch.poll()
        token = secrets.token_hex(4)
        futures = client.map(
            _chunk_task, todo, key=[f"kinkmap-chunk-{i}-{token}" for i in todo],
            store=str(store), kwargs=kwargs, fingerprint=fingerprint, shape=layout.shape,
            chunk=layout.chunk, variables=variables, pure=False)
        seen = set()
        pending = set(futures)
        try:
            while pending:
                try:      # wake up every second to look at the workers
                    done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = ()
                for future in done:
                    index, worker, threads = future.result()
                    if worker not in seen:
                        seen.add(worker)
                        note(f"dask worker {worker}: {threads} numba thread"
                             f"{'s' if threads != 1 else ''} per chunk")
                    finished(index)
                watch.poll()
        finally:
            client.cancel(futures)


_WORKER_PLANS: dict[str, SweepPlan] = {}


def _chunk_task(index, *, store, kwargs, fingerprint, shape, chunk, variables):
    """On a worker: compute chunk `index` of the sweep and write it into the store.

    Numba's parallel kernels share the worker's dask threads (``dask worker --nthreads``;
    1 for ``local:N``) with the chunks running beside this one: the threads divided by the
    chunks the worker is running, at least 1, never every core (N single-threaded workers
    on N cores would otherwise run N x N threads, and a worker of k threads running k
    chunks k x k). numba's thread count is per calling thread, so it is set for this task
    and restored after it.

    Returns
    -------
    tuple
        ``(index, worker address, numba threads the chunk was computed with)``.
    """
    import numba
    from distributed import get_worker

    plan = _WORKER_PLANS.get(fingerprint)
    if plan is None:                     # one plan per sweep and worker process
        plan = _WORKER_PLANS[fingerprint] = SweepPlan.from_kwargs(kwargs)
    layout = _Layout(shape, chunk)
    arrays = _open_arrays(store, variables, mode="r+")
    worker = get_worker()
    # numba refuses more threads than its pool (NUMBA_NUM_THREADS, the cores by default)
    running = max(1, int(getattr(worker.state, "executing_count", 1) or 1))
    threads = max(1, min(int(worker.state.nthreads) // running,
                         numba.config.NUMBA_NUM_THREADS))
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        used = numba.get_num_threads()
        _compute_chunk(plan, arrays, layout, index, variables, lambda *a: None, 0, 1)
    finally:
        numba.set_num_threads(previous)
    return index, worker.address, used


def _remove_store(store: pathlib.Path, *, foreign: bool = False):
    """Delete a kinkmap sweep's zarr store, refusing anything else: a store another
    program wrote only if `foreign` (the user asked to replace the output), never a
    directory that is not a zarr store."""
    if not store.exists():
        return
    if not (store / "zarr.json").exists():
        raise CheckpointError(f"{str(store)!r} is not a zarr store; not deleting it")
    try:
        ours = foreign or _read_sweep_attrs(store) is not None
    except CheckpointError:                # a damaged sweep store: removed when asked
        ours = True
    if not ours:
        raise CheckpointError(f"{str(store)!r} is a zarr store not written by a kinkmap "
                              "sweep; kinkmap does not delete it: move it or choose another "
                              "output name")
    shutil.rmtree(store)


def _save(template, plan, layout, store, dtypes, path, total, report, overwrite):
    """The map from the store, streamed by dask into :func:`kinkmap.save_map`.

    Without `overwrite` the map replaces only what this job's key allows (nothing, or
    its own earlier map), as decided at the start; :func:`kinkmap.save_map` checks again
    just before its rename, so a file that appeared at `path` during a long sweep is
    refused, not replaced, and the finished chunks stay for a rerun with
    ``overwrite=True`` (``--force``)."""
    import dask
    import dask.array as da
    import xarray as xr

    from .io import save_map

    variables = {}
    for v, dtype in dtypes.items():
        blocks = np.empty(layout.grid, dtype=object)
        for index in range(layout.n):
            shape = layout.block_shape(index)
            task = dask.delayed(_load_var, pure=True)(
                str(store), index, v, layout.slices(index), shape, dtype,
                # a key of what is read, not a random one: dask orders tasks by their
                # keys, and the file's layout follows the order
                dask_key_name=f"kinkmap-chunk-{v}-{index}-"
                              f"{dask.base.tokenize(str(store), v, index)}")
            pos = np.unravel_index(index, layout.grid) if layout.grid else ()
            blocks[pos] = da.from_delayed(task, shape=shape, dtype=dtype)
        arr = blocks[()] if not layout.grid else da.block(blocks.tolist())
        variables[v] = (tuple(plan.dims), arr, dict(template[v].attrs))
    ds = xr.Dataset(variables, coords=template.coords, attrs=dict(template.attrs))
    last = [-1]

    def fraction(f):
        pct = int(100 * f)
        if pct != last[0]:
            last[0] = pct
            report(total, total, f"writing {path.name} ({pct}%)")
    try:
        # chunks read from the store are cheap: written one by one, in order, so that the
        # file's layout (and with SOURCE_DATE_EPOCH its every byte) is the same each run
        with dask.config.set(scheduler="synchronous"):
            save_map(ds, path, overwrite=overwrite, progress=fraction)
    except _ChunkGone:
        raise
    except Exception as exc:
        cause = exc
        while cause is not None and not isinstance(cause, _ChunkGone):
            cause = cause.__cause__ or cause.__context__
        if cause is not None:
            raise cause from None
        raise
