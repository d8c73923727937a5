"""The routes a sweep runs by, and what each takes before it starts.

A sweep runs in memory (:func:`kinkmap.sweep`: the kernels on slabs of :data:`SLAB`
points), lazy (``chunks=``: a dask task per block), checkpointed
(:func:`kinkmap.checkpoint.sweep_to_file`: chunks of :func:`chunk_shape`, kept in a zarr
store at :func:`store_path`) or on a cluster (the same chunks computed by dask workers).
This module says how each route cuts the grid and where a checkpoint keeps its pieces,
and estimates a sweep on its route (:func:`estimate_sweep`; :func:`checked_plan` makes
the plan only once the estimate fits), before anything of the grid's size is made.

An estimate is made from the sizes of the axes and the variable registry alone, so that
a grid too big to exist is refused without being made: a ``{start, stop, num}`` axis of a
config is a :class:`kinkmap.grids.RangeAxis` (or a :class:`kinkmap.grids.MappedAxis` of
one), whose size and ends are known before its values are computed. The plan's type and
the names of its axes come from the caller (:class:`kinkmap.sweep.SweepPlan`,
:data:`kinkmap.sweep.DIM_ORDER`; :mod:`kinkmap.budget` passes them): a plan of the sweep
with every long axis cut to two values has the sweep's dimensions, methods, options and
variables. With ``pilot=True`` the kernels also run on a few thousand points of the real
grid (:mod:`kinkmap.pilot`) for the expected time and the compressed disk size. Expected
times include the per-chunk and per-call overheads (:data:`CHUNK_WRITE_SECONDS` and the
constants beside it).

What the estimate counts, in bytes (``Estimate.memory_parts``):

* ``results``: the arrays a sweep holds per point (:meth:`SweepPlan.bytes_per_point`),
  times the points held at once: the whole grid in memory, one chunk for a checkpointed
  sweep, one block per thread for a lazy one;
* ``kernel scratch``: the kernels' inputs and own arrays for one slab of :data:`SLAB`
  points;
* ``axes``: :data:`kinkmap.estimate.AXIS_BYTES` per coordinate value (the values and their
  copies while checked and written), summed over the axes: it grows with the axes'
  lengths, not with the grid's size (a 1000 x 1000 x 1000 grid has 3000 coordinate values);
* ``tasks``: the dask tasks of a lazy sweep, or of writing the map from a checkpoint
  (about :data:`TASK_BYTES` per chunk and variable);
* ``writing the map``: a netCDF map written from the checkpoint's chunks (a chunk per
  thread, and netCDF's chunk cache, :data:`NETCDF_CACHE_BYTES` per variable);
* ``zarr and dask``: what those libraries hold once a chunked sweep runs
  (:data:`LIBRARY_BYTES`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import pathlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import checks, machine
from .cluster import LOCAL_PREFIX, check_scheduler
from .estimate import PLOT_BYTES_PER_CELL, AXIS_BYTES, Estimate, count
from .grids import LazyAxis, axis_head, axis_size
from .io import is_zarr_path
from .pilot import measure_sweep
from .text import bytes_text

__all__ = ["SLAB", "DEFAULT_CHUNK_POINTS", "MIN_DEFAULT_CHUNK_POINTS", "default_chunk_points",
           "chunk_shape", "ChunkLayout", "SUFFIX", "STORE", "checkpoint_dir", "store_path",
           "estimate_sweep", "checked_plan", "RUN_KEYS", "TASK_BYTES", "LIBRARY_BYTES",
           "NETCDF_CACHE_BYTES", "COMPRESSION_MARGIN", "FILE_OVERHEAD", "CALL_SECONDS",
           "CHUNK_SECONDS", "CHUNK_WRITE_SECONDS", "CHUNK_ASSEMBLY_SECONDS",
           "STORE_VARIABLE_SECONDS", "STAND_IN_POINTS", "Route", "InMemoryRoute", "LazyRoute",
           "CheckpointedRoute", "ClusterRoute", "ROUTES"]

SLAB = 1 << 18
"""Points per kernel call of a sweep in memory (and per call within a chunk or block):
progress is reported between slabs, and one slab's scratch is held at a time."""

TASK_BYTES = 8192
"""Bytes counted per dask task of a lazy sweep (one per block and variable) or of a
checkpoint's assembly (two per chunk and variable). Measured with tracemalloc on graphs of
1e4 and 5e4 chunks: 1.0 KiB per block and variable of a lazy sweep's graph, 3.6 KiB per
chunk and variable of the assembly's; the scheduler's state while it runs comes on top,
hence the margin."""
LIBRARY_BYTES = 64 << 20
"""Memory of zarr, its codecs' buffers and dask's threads once a chunked sweep runs
(measured: 64 MB of a checkpointed 1e7-point sweep beyond its arrays)."""
NETCDF_CACHE_BYTES = 64 << 20
"""netCDF-C's chunk cache per variable (``get_var_chunk_cache``: 64 MiB): writing a map
block by block keeps up to this much of each variable in memory (1.25 times it is
counted). Measured: writing a 1e7-point map of 7 variables (3 int8, 4 float64) from its
checkpoint takes 315 MB over the zarr route's (30 MB + 4 x 64 MiB = 286 MB)."""
COMPRESSION_MARGIN = 1.5
"""The compressed disk size from a pilot is multiplied by this (a pilot is a few
thousand points, a map is its neighbours too), and never counted below 1/1000 of the
uncompressed size nor above it."""
FILE_OVERHEAD = 4096
"""Bytes of disk per file of a zarr store at least (one file system block): a checkpoint
keeps one file per chunk and variable, and one per done flag."""
CALL_SECONDS = 2e-4
"""Seconds per call of a method's kernels on a block (a chunk, a slab, a lazy block),
warm, beyond its points: the thread pool's start and the block's own arrays."""
CHUNK_SECONDS = 1e-3
"""Seconds of bookkeeping per chunk of a checkpointed sweep (its done flag read, the
progress report) or per block of a lazy one (its dask task)."""
CHUNK_WRITE_SECONDS = 3e-3
"""Seconds per chunk and stored array (each variable, and the done flag) written into
the zarr checkpoint, beyond the compression a pilot measures per point."""
CHUNK_ASSEMBLY_SECONDS = 11e-3
"""Seconds per chunk and variable of writing a netCDF map from the checkpoint (a dask
task that opens the chunk, reads it and writes it into the map)."""
STORE_VARIABLE_SECONDS = 0.08
"""Seconds per variable of making the checkpoint store and writing the finished map,
whatever the chunks.

The overheads were measured on this 2-core machine, kernels warm, by
``kinkmap.checkpoint.sweep_to_file`` of one grid (2,000 points, D 100 x sigma1 20, EBM)
in 1 chunk and in 200 chunks of 10 points, into a ``.zarr`` store and into a netCDF map,
with 7 variables (the default outputs) and with 1 (``outputs=["regime"]``): the extra
time per extra chunk was 6.6 / 23.8 ms (zarr, 1 / 7 variables) and 14.7 / 99 ms (netCDF),
that is about 1 ms + 2.9 ms per stored array, and 11 ms per variable more for the
netCDF map; the 1-chunk runs took 0.12 to 0.63 s. ``CALL_SECONDS`` is the mean of 200
warm ``SweepPlan.compute_block`` calls on one point (0.14 ms exact to 0.20 ms EBM and
RK4)."""

DEFAULT_CHUNK_POINTS = 1 << 20          # about 1.4 s of the exact method on two cores
# A costlier method (Method.cost_per_point, relative to exact) gets a default chunk
# smaller in proportion, so that Ctrl-C (handled between kernel calls) and checkpoints
# stay a few seconds apart.
MIN_DEFAULT_CHUNK_POINTS = 1 << 12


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


class ChunkLayout:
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


# -- where a checkpointed route keeps its chunks ---------------------------------------

SUFFIX = ".partial"
"""The checkpoint directory of an output is its path with this suffix."""
STORE = "store.zarr"
"""The zarr store of a netCDF output's chunks, in its checkpoint directory."""


def checkpoint_dir(path) -> pathlib.Path:
    """The checkpoint directory of output `path`: ``path + ".partial"``."""
    return pathlib.Path(os.path.abspath(os.fspath(path)) + SUFFIX)


def store_path(path) -> pathlib.Path:
    """The zarr store a sweep into output `path` writes its chunks to: `path` itself for
    a ``.zarr`` output, ``path + ".partial/store.zarr"`` for a netCDF one."""
    path = pathlib.Path(os.path.abspath(os.fspath(path)))
    return path if is_zarr_path(path) else checkpoint_dir(path) / STORE


# -- the estimate of a sweep -------------------------------------------------------------

RUN_KEYS = ("chunks", "progress")
"""Keyword arguments of :func:`kinkmap.sweep` that say how it runs, not what it computes:
never part of its plan."""


STAND_IN_POINTS = 1 << 16
"""An axis longer than this is cut to its first two values for the estimate's plan."""


def _stand_in(kwargs: Mapping, axes) -> dict:
    """The sweep's keyword arguments with every long or lazy axis (a key of `axes`) cut to
    its first two values: a plan of it has the sweep's dimensions, methods, options and
    variables, and costs nothing of the grid's size. Shorter axes are kept whole, so that
    their errors are the sweep's own."""
    out, cut = {}, False
    for k, v in kwargs.items():
        if k in RUN_KEYS:
            continue
        short = k in axes and (isinstance(v, LazyAxis) or axis_size(v) > STAND_IN_POINTS)
        out[k] = axis_head(v) if short else v
        cut = cut or short
    return out, cut


def _plan_kwargs(sweep_kwargs: Mapping) -> dict:
    """The keyword arguments of the sweep's plan: `sweep_kwargs` without :data:`RUN_KEYS`."""
    return {k: v for k, v in sweep_kwargs.items() if k not in RUN_KEYS}


def estimate_sweep(sweep_kwargs, *, plan_type, axes=(), output=None,
                   chunk_points: int | None = None, chunks=None, scheduler: str | None = None,
                   pilot: bool = False, plot: bool = False, route: str | None = None,
                   plan=None) -> Estimate:
    """What a sweep will take: points, peak memory, disk, and (``pilot=True``) time.

    Parameters
    ----------
    sweep_kwargs : mapping or plan
        Keyword arguments of :func:`kinkmap.sweep` (axes as numbers, arrays or
        :class:`kinkmap.grids.LazyAxis`; ``chunks`` makes it lazy), checked as the sweep
        checks them, on the first two values of each long axis: nothing of the grid's size
        is made. Or the sweep's plan (a `plan_type`), already made.
    plan_type : type
        The plan: :class:`kinkmap.sweep.SweepPlan` (its ``from_kwargs``, ``dims``,
        ``values``, ``methods``, ``options``, ``bytes_per_point``, ``dtypes``, ...).
    axes : collection of str
        The keyword arguments that are axes (:data:`kinkmap.sweep.DIM_ORDER`): those cut
        to two values for the estimate's plan.
    output : path, optional
        The map of a checkpointed sweep (:func:`kinkmap.checkpoint.sweep_to_file`): a
        netCDF file (a zarr checkpoint beside it, then the file) or a ``.zarr`` store.
        Without it the sweep is in memory (or lazy, with ``chunks``).
    chunk_points : int, optional
        Points per checkpoint chunk (default as ``sweep_to_file`` chooses).
    chunks : int or dict, optional
        Per-dimension chunk sizes (a lazy sweep's, or a checkpoint's instead of
        `chunk_points`); default ``sweep_kwargs["chunks"]``.
    scheduler : str, optional
        A dask scheduler computing the chunks (then only this process's share counts;
        ``local:N`` starts N worker processes here, counted too).
    pilot : bool, default False
        Also run the kernels on a few thousand points of the real grid, warm, for the
        expected time and the compressed disk size (:func:`kinkmap.pilot.measure_sweep`).
        The axes are made for this, so only once the estimate without a pilot fits.
    plot : bool, default False
        The map is drawn afterwards (``kinkmap sweep --plot``): a 2-D slice is loaded.
    route : str, optional
        The route, one of :data:`kinkmap.routes.ROUTES` (``"in memory"``, ``"lazy"``,
        ``"checkpointed"``, ``"cluster"``); default: from `output`, `scheduler` and
        `chunks`.
    plan : SweepPlan, optional
        The sweep's plan, if already made (then nothing is made again).

    Returns
    -------
    Estimate
        Not checked: call :meth:`Estimate.check` to refuse what does not fit.

    Raises
    ------
    ValueError
        For arguments :func:`kinkmap.sweep` refuses.
    """
    if scheduler is not None:          # a bad name is refused in its own terms, first
        check_scheduler(scheduler)
    if isinstance(sweep_kwargs, plan_type):
        plan, sweep_kwargs = sweep_kwargs, {}
    elif not isinstance(sweep_kwargs, Mapping):
        raise ValueError(f"sweep keyword arguments must be a mapping, got "
                         f"{type(sweep_kwargs).__name__}")
    if chunks is None:
        chunks = sweep_kwargs.get("chunks")
    whole = plan
    if plan is None:
        stand_in, cut = _stand_in(sweep_kwargs, axes)
        probe = plan_type.from_kwargs(stand_in)
        whole = None if cut else probe
    else:
        probe = plan
    dims = list(probe.dims)
    shape = {d: (plan.values[d].size if plan is not None else axis_size(sweep_kwargs[d]))
             for d in dims}
    points = count(shape.values())          # exact: an int64 product wraps at 2**63
    axis_values_total = sum(shape.values())
    axes_bytes = AXIS_BYTES * axis_values_total
    per_point = probe.bytes_per_point()
    out_bpp = probe.output_bytes_per_point()
    itemsizes = [d.itemsize for d in probe.dtypes().values()]
    nvars = len(itemsizes)
    eta_table = 0
    if "eta" in probe.values:
        salt_eta = [d for d in dims if d == "eta" or d in _salt_dims(probe)]
        eta_table = 8 * count(shape[d] for d in salt_eta)
    route = _route(route, output, scheduler, chunks)
    parts: dict[str, int] = {"axes": axes_bytes}
    est = Estimate(what="sweep", route=route.name, points=points, shape=shape,
                   bytes_per_point=out_bpp, memory_parts=parts,
                   memory_available=machine.available_memory(), axes_bytes=axes_bytes,
                   flags={"plot": plot, "variables": nvars, "methods": len(probe.methods)})
    route.memory(est, _Grid(probe, shape, points, per_point, itemsizes, eta_table),
                 chunks=chunks, chunk_points=chunk_points, output=output, scheduler=scheduler)
    if plot:
        inner = list(shape.values())[-2:]
        parts["plot"] = count(inner) * PLOT_BYTES_PER_CELL
    if output is not None:
        _disk(est, output, shape, out_bpp, itemsizes)
    if pilot:
        if whole is None:
            est.check(memory_only=True)     # a pilot makes the axes: only if they fit
            whole = plan_type.from_kwargs(_plan_kwargs(sweep_kwargs))
        _apply_pilot(est, route, measure_sweep(whole), output)
    est.plan = whole
    return est


def checked_plan(sweep_kwargs, *, plan_type, axes=(), **estimate_args):
    """The sweep's plan, made only once its estimate fits, and the estimate.

    Parameters
    ----------
    sweep_kwargs : mapping or plan
        Keyword arguments of :func:`kinkmap.sweep` (``chunks`` and ``progress`` say how
        it runs and are left out of the plan), or its plan, already made (then it is
        only estimated and checked).
    plan_type, axes
        As for :func:`estimate_sweep`.
    **estimate_args
        Of :func:`estimate_sweep` (``output``, ``chunk_points``, ``chunks``,
        ``scheduler``, ``pilot``, ``plot``, ``route``).

    Returns
    -------
    (SweepPlan, Estimate)

    Raises
    ------
    BudgetError
        If the sweep does not fit (:meth:`Estimate.check`), before its axes are made.
    ValueError
        For arguments :func:`kinkmap.sweep` refuses.
    """
    if isinstance(sweep_kwargs, Mapping) and estimate_args.get("chunks") is None:
        estimate_args["chunks"] = sweep_kwargs.get("chunks")
    est = estimate_sweep(sweep_kwargs, plan_type=plan_type, axes=axes, **estimate_args)
    if est.disk_short and not est.memory_short and not est.compressed:
        # the uncompressed bound does not fit: measure what the files will hold (on the
        # plan, if the first estimate made one)
        again = est.plan if est.plan is not None else sweep_kwargs
        est = estimate_sweep(again, plan_type=plan_type, axes=axes,
                             **{**estimate_args, "pilot": True})
    est.check()
    plan, est.plan = est.plan, None
    if plan is None:
        plan = plan_type.from_kwargs(_plan_kwargs(sweep_kwargs))
    return plan, est


# -- the routes ----------------------------------------------------------------------------

_WORKER_BYTES = 200 << 20      # a dask worker process with kinkmap imported


@dataclasses.dataclass(frozen=True)
class _Grid:
    """What a route's estimate reads of a sweep: its plan (of the whole grid, or of two
    values of each long axis), sizes, bytes per point and variables."""

    probe: Any
    shape: dict
    points: int
    per_point: int
    itemsizes: list
    eta_table: int


class Route:
    """A way a sweep runs: how it holds the grid, and what that costs.

    :meth:`memory` puts the route's parts of the peak memory into an estimate,
    :meth:`overhead_seconds` gives its per-chunk and per-call time beyond its points'.
    """

    name = ""
    stores = False
    """Whether its chunks are written into a zarr store (then into the map)."""

    def memory(self, est: Estimate, grid: _Grid, *, chunks, chunk_points, output,
               scheduler) -> None:
        raise NotImplementedError

    def overhead_seconds(self, est: Estimate) -> float:
        return 0.0


class InMemoryRoute(Route):
    """:func:`kinkmap.sweep` without chunks: the whole result, the kernels run on slabs of
    :data:`SLAB` points (a call per slab, like the pilot's own: no overhead beyond it)."""

    name = "in memory"

    def memory(self, est, grid, *, chunks, chunk_points, output, scheduler):
        parts = est.memory_parts
        parts["results"] = grid.points * grid.per_point
        parts["kernel scratch"] = grid.probe.scratch_bytes(grid.points)
        if grid.eta_table:
            parts["sigma1 from eta"] = grid.eta_table


class _ChunkedRoute(Route):
    """A route that holds the grid a block (a chunk) at a time."""

    def memory(self, est, grid, *, chunks, chunk_points, output, scheduler):
        parts = est.memory_parts
        chunk_sizes = _chunk_layout(grid.probe, grid.shape, chunks, chunk_points)
        cpts = count(chunk_sizes)
        nchunks = count(-(-n // c) for n, c in zip(grid.shape.values(), chunk_sizes))
        est.chunk_points, est.chunks = cpts, nchunks
        # a checkpoint without a known output is counted as a netCDF one (the costlier)
        to_netcdf = self.stores and (output is None or not is_zarr_path(output))
        est.flags["to_netcdf"] = to_netcdf
        if self.stores:
            parts["zarr and dask"] = LIBRARY_BYTES
        widest = max(grid.itemsizes)
        # a block's arrays, its kernel scratch, and the encoding of one variable of it
        block = cpts * grid.per_point + grid.probe.scratch_bytes(cpts) + 2 * cpts * widest
        if grid.eta_table:
            block += min(grid.eta_table, 8 * cpts)
        # writing a netCDF map: a block per thread in flight, and netCDF's chunk cache
        # (NETCDF_CACHE_BYTES per variable, or the variable if smaller)
        write = _threads() * cpts * widest * 3
        if to_netcdf:
            write += int(1.25 * sum(min(NETCDF_CACHE_BYTES, grid.points * i)
                                    for i in grid.itemsizes))
        self.blocks(est, block, write if to_netcdf else None, scheduler)

    def blocks(self, est, block: int, write: int | None, scheduler) -> None:
        """The parts of the peak memory for `block` bytes per block, `write` bytes of
        writing a netCDF map (None: no netCDF map)."""
        raise NotImplementedError

    def overhead_seconds(self, est):
        nvars = est.flags.get("variables", 1)
        methods = est.flags.get("methods", 1)
        calls = est.chunks * -(-(est.chunk_points or 1) // SLAB) * methods
        seconds = calls * CALL_SECONDS + est.chunks * CHUNK_SECONDS
        if self.stores:
            seconds += nvars * STORE_VARIABLE_SECONDS + \
                est.chunks * (nvars + 1) * CHUNK_WRITE_SECONDS
            if est.flags.get("to_netcdf"):
                seconds += est.chunks * nvars * CHUNK_ASSEMBLY_SECONDS
        return seconds


class LazyRoute(_ChunkedRoute):
    """:func:`kinkmap.sweep` with ``chunks=``: a dask task per block; computing it holds
    a block per thread and its tasks (writing it is :func:`kinkmap.save_map`'s)."""

    name = "lazy"

    def blocks(self, est, block, write, scheduler):
        nvars = est.flags["variables"]
        est.memory_parts["results"] = min(_threads(), est.chunks) * block
        est.memory_parts["tasks"] = est.chunks * (nvars + 1) * TASK_BYTES


class CheckpointedRoute(_ChunkedRoute):
    """:func:`kinkmap.checkpoint.sweep_to_file`: a chunk at a time in this process, into
    the zarr store, then (a netCDF output) the map written from the store's chunks."""

    name = "checkpointed"
    stores = True

    def blocks(self, est, block, write, scheduler):
        parts, nvars = est.memory_parts, est.flags["variables"]
        parts["results"] = block
        if write is not None:
            parts["writing the map"] = write
            parts["tasks"] = est.chunks * (2 * nvars + 2) * TASK_BYTES
        else:
            parts["tasks"] = est.chunks * 256


class ClusterRoute(_ChunkedRoute):
    """:func:`kinkmap.checkpoint.sweep_to_file` with ``scheduler=``: the chunks computed by
    dask workers; this process holds the futures (and ``local:N`` its N workers)."""

    name = "cluster"
    stores = True

    def blocks(self, est, block, write, scheduler):
        parts, nvars = est.memory_parts, est.flags["variables"]
        parts["tasks"] = est.chunks * (2 * nvars + 4) * TASK_BYTES
        if write is not None:
            parts["writing the map"] = write
        local = _local_workers(scheduler)
        if local:
            parts["workers"] = local * (block + _WORKER_BYTES)
        else:
            est.notes.append(f"each worker needs about {bytes_text(block)}")


ROUTES = {route.name: route for route in (InMemoryRoute(), LazyRoute(), CheckpointedRoute(),
                                          ClusterRoute())}
"""{name: Route}: the routes a sweep runs by."""


def _route(name, output, scheduler, chunks) -> Route:
    """The route named `name`, or (None) the one `output`, `scheduler` and `chunks` say."""
    if name is None:
        name = ("cluster" if scheduler else "checkpointed") if output is not None else \
            ("lazy" if chunks is not None else "in memory")
    return ROUTES[checks.name("route", name, ROUTES)]


def _threads() -> int:
    return max(1, os.cpu_count() or 1)


def _local_workers(scheduler) -> int:
    if isinstance(scheduler, str) and scheduler.startswith(LOCAL_PREFIX):
        n = scheduler[len(LOCAL_PREFIX):]
        return int(n) if n.isdigit() else 0
    return 0


def _salt_dims(plan):
    """The plan's swept salt-model parameters (each a parameter of its salt law)."""
    if plan.salt is None:
        return []
    return [d for d in plan.dims if d in plan.salt.scalar_parameters()]


def _chunk_layout(probe, shape, chunks, chunk_points):
    """Chunk sizes per dimension, as the lazy sweep or the checkpoint will choose them."""
    dims = list(shape)
    sizes = list(shape.values())
    if chunks is not None:
        norm = probe.normalise_chunks(chunks)
        return [min(norm.get(d, n), n) for d, n in zip(dims, sizes)]
    if chunk_points is None:
        chunk_points = default_chunk_points(probe)
    return chunk_shape(sizes, int(chunk_points))


def _disk(est: Estimate, output, shape, out_bpp, itemsizes):
    """The disk a checkpointed sweep writes into `output`, uncompressed (an upper bound)."""
    path = pathlib.Path(os.path.abspath(os.fspath(output)))
    coords = 8 * sum(shape.values())
    nvars = len(itemsizes)
    nchunks = est.chunks or 1
    files = nchunks * (nvars + 1) * FILE_OVERHEAD + (1 << 16)
    store = est.points * out_bpp + coords + files
    est.disk = {"checkpoint": store}
    if not is_zarr_path(path):
        est.disk["map"] = est.points * out_bpp + coords + (1 << 16)
    est.disk_uncompressed = int(sum(est.disk.values()))
    est.disk_path = str(machine.nearest_directory(path.parent))
    est.disk_free = machine.disk_free(path.parent)
    est.disk_present = machine.tree_bytes(store_path(path))
    est.flags["files"] = files
    est.flags["coords"] = coords


def _apply_pilot(est: Estimate, route: Route, measured: dict, output):
    """The pilot's rate and compression applied to `est`: the expected time (the points at
    the pilot's rate, their encoding, the route's overhead) and the compressed disk."""
    est.rate = measured["rate"]
    est.pilot_points = measured["points"]
    est.compile_seconds = measured["compile_seconds"]
    seconds = est.points / est.rate if est.rate else math.inf
    if output is not None:
        seconds += est.points * measured["encode_seconds_per_point"] * \
            (2 if "map" in est.disk else 1)
        # compressed sizes, with a margin, never below 1/1000 nor above the raw size
        raw = est.points * est.bytes_per_point
        coords, files = est.flags.get("coords", 0), est.flags.get("files", 0)
        zs = est.points * measured["zarr_bytes_per_point"] * COMPRESSION_MARGIN
        est.disk["checkpoint"] = int(min(raw, max(raw / 1000, zs))) + coords + files
        if "map" in est.disk:
            nc = est.points * measured["netcdf_bytes_per_point"] * COMPRESSION_MARGIN
            est.disk["map"] = int(min(raw, max(raw / 1000, nc))) + coords + (1 << 16)
        est.compressed = True
    est.overhead_seconds = route.overhead_seconds(est)
    est.seconds = seconds + est.overhead_seconds
