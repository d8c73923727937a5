"""Big work, measured before it starts: the points, memory, disk and time of a sweep or a
boundary, and the refusal of what cannot fit.

Every entry point that starts big work asks here first, before it allocates or writes
anything: :func:`kinkmap.sweep` (in memory, or lazy with ``chunks=``),
:func:`kinkmap.checkpoint.sweep_to_file` (``kinkmap sweep``, a scene's maps) and
:func:`kinkmap.boundary` (``kinkmap boundary``, with ``--over`` axes). Each builds an
:class:`Estimate` and calls :meth:`Estimate.check`, which raises :class:`BudgetError`
(a ``ValueError``: the command line prints it as one line and exits with status 2) when
the work does not fit in the memory available (at most :data:`MEMORY_FRACTION` of it) or
on the disk of its output (at most :data:`DISK_FRACTION` of the free space), with the
numbers and what to change.

The other big routes are estimated here too, before their work: drawing a map
(:func:`kinkmap.plot.estimate_map_plot`: the slice a figure reads and draws, and the map read whole
by ``kinkmap plot``), rendering a figure (:func:`estimate_figure`: its pixels, at most
:data:`MAX_FIGURE_PIXELS`), reading a boundary file (:func:`estimate_file`) and the seed's
figures (:func:`estimate_samples`, through :func:`kinkmap.seed.estimate_seed_figure`).
Counts and sizes are exact Python ints: numpy's int64 products wrap past 2**63, and a
2**64-point grid must not read as 0 points. Expected times include the per-chunk and
per-call overheads (:data:`CHUNK_WRITE_SECONDS` and the constants beside it).

An estimate is made from the sizes of the axes and the variable registry alone, so that
a grid too big to exist is refused without being made: a ``{start, stop, num}`` axis of a
config is a :class:`RangeAxis` (or a :class:`MappedAxis` of one, for a ``[physical]``
axis), whose size and ends are known before its values are computed. With
``pilot=True`` the estimate also runs the real kernels on a few thousand points of the
real grid (:func:`measure_sweep`), warm (the compile time apart, and said when the kernels
were cold), and gives the expected time from the measured rate, and the compressed disk
size of the checkpoint and the map from the pilot's own values compressed the way the
files are.

What the estimate counts, in bytes (``Estimate.memory_parts``):

* ``results``: the arrays a sweep holds per point (:meth:`SweepPlan.bytes_per_point`),
  times the points held at once: the whole grid in memory, one chunk for a checkpointed
  sweep, one block per thread for a lazy one;
* ``kernel scratch``: the kernels' inputs and own arrays for one slab of
  :data:`kinkmap.sweep.SLAB` points;
* ``axes``: :data:`AXIS_BYTES` per coordinate value (the values and their copies while
  checked and written), summed over the axes: it grows with the axes' lengths, not with
  the grid's size (a 1000 x 1000 x 1000 grid has 3000 coordinate values);
* ``tasks``: the dask tasks of a lazy sweep, or of writing the map from a checkpoint
  (about :data:`TASK_BYTES` per chunk and variable);
* ``writing the map``: a netCDF map written from the checkpoint's chunks (a chunk per
  thread, and netCDF's chunk cache, :data:`NETCDF_CACHE_BYTES` per variable);
* ``zarr and dask``: what those libraries hold once a chunked sweep runs
  (:data:`LIBRARY_BYTES`).

Nothing here prints: the library reports an estimate through callbacks, the CLI prints
:meth:`Estimate.summary`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
import os
import pathlib
import shutil
import time
import zlib
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .grids import check_axis

__all__ = ["BudgetError", "Estimate", "LazyAxis", "RangeAxis", "MappedAxis", "axis_values",
           "estimate_sweep", "checked_plan", "estimate_boundary", "measure_sweep",
           "available_memory",
           "disk_free", "MEMORY_FRACTION", "DISK_FRACTION", "AXIS_BYTES", "format_bytes",
           "format_seconds", "estimate_figure", "estimate_file",
           "estimate_samples", "map_bytes", "MAX_FIGURE_PIXELS"]

MEMORY_FRACTION = 0.5
"""Big work may plan for at most this share of the available memory."""
DISK_FRACTION = 0.95
"""... and for at most this share of the free space on its output's disk."""
AXIS_BYTES = 16
"""Bytes per coordinate value at the peak: the float64 values (8), and a copy while they
are encoded into a file (8). Measured on a one-dimensional 1e7-point sweep (peak RSS over
the same grid as 3162 x 3162): 7 bytes per value in memory, 7 checkpointed into a .zarr
store, 15 into a netCDF map."""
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
PILOT_SECONDS = 0.2
"""Time a pilot aims at (after the warm-up), for the exact method at its usual rate."""
PILOT_POINTS = (256, 1 << 16)
"""A pilot's fewest and most points."""
PILOT_RUN = 64
"""A pilot is runs of this many contiguous grid points at seeded random places."""
COLD_SECONDS = 0.05
"""A warm-up slower than the warm call by more than this means the kernels were cold
(compiled, or loaded from numba's cache, in this process)."""
PLOT_BYTES_PER_CELL = 200
"""Bytes a drawn map cell holds while the figure is made and rendered (the values as
float64, the QuadMesh's coordinates and colours, the rendering's paths). Measured (peak
RSS of drawing and saving, at 50 dpi): 110 bytes per cell for phase diagrams of 1000 x
1000 and 2000 x 2000 cells, 120 for a 1500 x 1500 colour map of omega; counted with a
margin."""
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
_EXACT_RATE = 1e6              # exact points per second on two cores, for pilot sizing only
_CSV_BYTES_PER_ROW = 256
BOUNDARY_PILOT = 128
"""D values (spread over the axis) a boundary's pilot traces, after a one-value call that
gives the cost of a call itself."""
BOUNDARY_PILOT_OUTER = 4
"""Points of the other axes (their first and last values) a boundary's pilot traces at."""       # a boundary row of text: seven reprs and two reason names
BOUNDARY_PILOT_GRID = 16
"""Points of the other axes (spread over each) a boundary's pilot traces at one D value:
the cost of a pass of the loop over them, which an N-D boundary pays per point of them."""


class BudgetError(ValueError):
    """Big work refused before it starts: it does not fit in memory or on the disk.

    ``str(exc)`` gives the numbers and what to change; ``exc.estimate`` is the
    :class:`Estimate` (None if the refusal came before one could be made).
    """

    def __init__(self, message: str, estimate: "Estimate | None" = None):
        super().__init__(message)
        self.estimate = estimate


# -- axes known before their values --------------------------------------------------------

class LazyAxis:
    """A 1-D coordinate axis whose size and ends are known before its values are made.

    Acts as a 1-D float64 array where one is taken (``numpy.asarray`` makes the values,
    ``len``, ``size``, ``shape``, ``ndim``, ``nbytes``, ``axis[i]`` and ``axis[a:b]``
    do not make the others), so that an estimate can refuse a grid too big to exist.
    """

    ndim = 1
    dtype = np.dtype(np.float64)
    size: int

    @property
    def shape(self) -> tuple[int]:
        return (self.size,)

    @property
    def nbytes(self) -> int:
        """Bytes of the values once made (8 per value)."""
        return 8 * self.size

    def __len__(self) -> int:
        return self.size

    def block(self, start: int, stop: int) -> np.ndarray:
        """Values ``start`` to ``stop - 1``, bitwise those of the whole axis."""
        raise NotImplementedError

    def spec(self) -> dict | None:
        """The axis as asked for (a JSON-able dict), or None: then its values are its
        identity in job keys and fingerprints."""
        return None

    def materialise(self, name: str = "axis") -> np.ndarray:
        """The values, checked as :func:`kinkmap.grids.check_axis` checks an axis (finite,
        strictly monotonic), `name` in the messages."""
        raise NotImplementedError

    def __array__(self, dtype=None, copy=None):
        values = self.materialise()
        return values if dtype is None else values.astype(dtype, copy=False)

    def __getitem__(self, key):
        if isinstance(key, (numbers.Integral, np.integer)):
            i = int(key) + (self.size if key < 0 else 0)
            if not 0 <= i < self.size:
                raise IndexError(f"index {key} is out of bounds for an axis of {self.size}")
            return float(self.block(i, i + 1)[0])
        if isinstance(key, slice) and key.step in (None, 1):
            start, stop, _ = key.indices(self.size)
            return self.block(start, max(start, stop))
        return np.asarray(self)[key]

    def head(self, k: int = 2) -> np.ndarray:
        """The first `k` values (all if fewer)."""
        return self.block(0, min(int(k), self.size))


class RangeAxis(LazyAxis):
    """``numpy.linspace(start, stop, num)`` or ``numpy.geomspace(...)``, made when asked.

    Parameters
    ----------
    start, stop : float
        The ends, both included.
    num : int
        Number of values (>= 1).
    spacing : {"linear", "log"}
        linspace or geomspace (then start and stop are non-zero and of one sign).

    Notes
    -----
    :meth:`block` computes a piece of the axis by numpy's own formulas (linspace:
    ``i * step + start``, the last value ``stop``; geomspace: ``10 ** linspace(log10
    start, log10 stop)`` with both ends exact), so a piece equals the same slice of
    the numpy array bit for bit (``tests/test_budget.py`` checks it). :meth:`materialise`
    checks the axis from its spec, without the temporaries of ``numpy.diff``, wherever the
    step is larger than the rounding of the values can undo; elsewhere it checks the
    values themselves.

    Examples
    --------
    >>> ax = RangeAxis(0.0, 1.0, 5)
    >>> ax.size, ax[-1], ax[1:3].tolist()
    (5, 1.0, [0.25, 0.5])
    """

    def __init__(self, start: float, stop: float, num: int, spacing: str = "linear"):
        if spacing not in ("linear", "log"):
            raise ValueError(f"spacing must be 'linear' or 'log', got {spacing!r}")
        if isinstance(num, bool) or not isinstance(num, (numbers.Integral, np.integer)) \
                or num < 1:
            raise ValueError(f"num must be an integer >= 1, got {num!r}")
        self.start, self.stop, self.num = float(start), float(stop), int(num)
        self.spacing = spacing
        self.size = self.num
        if not (math.isfinite(self.start) and math.isfinite(self.stop)):
            raise ValueError(f"start and stop must be finite, got {start!r}, {stop!r}")
        if spacing == "log" and not (self.start * self.stop > 0):
            raise ValueError(f"a log axis needs start and stop non-zero and of one sign, "
                             f"got {start!r}, {stop!r}")

    def __repr__(self):
        return (f"RangeAxis({self.start!r}, {self.stop!r}, {self.num}, "
                f"spacing={self.spacing!r})")

    def __eq__(self, other):
        if isinstance(other, RangeAxis):
            return (self.start, self.stop, self.num, self.spacing) == \
                (other.start, other.stop, other.num, other.spacing)
        return NotImplemented

    __hash__ = None

    def spec(self) -> dict:
        """What the user asked for, ``{"axis": "range", start, stop, num, spacing}``: the
        axis's identity in job keys and fingerprints. Its values are not: numpy's log10 and
        power may differ in the last bit on another CPU, the request does not."""
        return {"axis": "range", "start": self.start, "stop": self.stop, "num": self.num,
                "spacing": self.spacing}

    def _linear(self, start, stop, a, b):
        """linspace(start, stop, num)[a:b] by numpy's formula."""
        y = np.arange(a, b, dtype=np.float64)
        div = self.num - 1
        if div > 0:
            delta = stop - start
            step = delta / div
            if step == 0:
                y /= div
                y *= delta
            else:
                y *= step
        else:
            y *= stop - start
        y += start
        if self.num > 1 and b == self.num and b > a:
            y[-1] = stop
        return y

    def block(self, start: int, stop: int) -> np.ndarray:
        a, b = max(0, int(start)), min(self.num, int(stop))
        if b <= a:
            return np.empty(0)
        if self.spacing == "linear":
            return self._linear(self.start, self.stop, a, b)
        sign = math.copysign(1.0, self.start)
        lo, hi = self.start / sign, self.stop / sign
        # numpy's log10 (not math's: they may differ in the last bit)
        y = self._linear(float(np.log10(lo)), float(np.log10(hi)), a, b)
        np.power(10.0, y, out=y)
        if a == 0:
            y[0] = lo
        if self.num > 1 and b == self.num:
            y[-1] = hi
        if sign < 0:
            y *= sign
        return y

    def _surely_monotonic(self) -> bool:
        """True if the spec alone proves every value finite and strictly monotonic: the
        step exceeds what the rounding of i * step + start (4 eps of the largest value)
        or of 10 ** x can move the values."""
        if self.num == 1:
            return True
        eps = np.finfo(float).eps
        if self.spacing == "linear":
            step = abs(self.stop - self.start) / (self.num - 1)
            scale = max(abs(self.start), abs(self.stop))
            return step > 8 * eps * scale
        lo, hi = abs(self.start), abs(self.stop)
        if max(lo, hi) > 1e300 or min(lo, hi) < 1e-300:
            return False
        l0, l1 = math.log10(lo), math.log10(hi)
        rel = abs(l1 - l0) / (self.num - 1) * math.log(10.0)
        return rel > 16 * eps * (max(abs(l0), abs(l1)) * math.log(10.0) + 1.0)

    def materialise(self, name: str = "axis") -> np.ndarray:
        if self.spacing == "linear":
            values = np.linspace(self.start, self.stop, self.num)
        else:
            values = self.block(0, self.num)
        if self._surely_monotonic():
            return values
        return check_axis(name, values)


class MappedAxis(LazyAxis):
    """An axis whose values are ``fn(base values)``, made a block at a time.

    For an axis given in physical units (``[physical] tension = {start, stop, num}``):
    `fn` converts a block of the base axis (an array) to an array of the same size; it
    must be elementwise, so that a block of the result is the same slice of the whole.

    Parameters
    ----------
    base : LazyAxis
    fn : callable
        ``fn(ndarray) -> ndarray``.
    """

    BLOCK = 1 << 16

    def __init__(self, base: LazyAxis, fn: Callable[[np.ndarray], np.ndarray]):
        self.base, self.fn, self.size = base, fn, base.size

    def __repr__(self):
        return f"MappedAxis({self.base!r}, {getattr(self.fn, '__name__', self.fn)!r})"

    def spec(self) -> dict | None:
        """The base axis's spec and the conversion's own (``fn.spec()``), or None if
        either has none (then the values are the identity)."""
        base = self.base.spec()
        fn = getattr(self.fn, "spec", lambda: None)()
        if base is None or fn is None:
            return None
        return {"axis": "mapped", "of": base, "by": fn}

    def block(self, start: int, stop: int) -> np.ndarray:
        return np.asarray(self.fn(self.base.block(start, stop)), dtype=float)

    def materialise(self, name: str = "axis") -> np.ndarray:
        out = np.empty(self.size)
        for a in range(0, self.size, self.BLOCK):
            b = min(self.size, a + self.BLOCK)
            out[a:b] = self.block(a, b)
        return check_axis(name, out)


def axis_values(name: str, value):
    """A sweep or boundary parameter as :func:`kinkmap.grids.check_axis` returns it (a
    float, or a checked 1-D float64 array), a :class:`LazyAxis` made without the
    temporaries of checking an array."""
    if isinstance(value, LazyAxis):
        return value.materialise(name)
    return check_axis(name, value)


def _axis_size(value) -> int:
    """Values of an axis given as a number, a sequence, an array or a LazyAxis (1 for a
    scalar)."""
    if isinstance(value, LazyAxis):
        return value.size
    if isinstance(value, (numbers.Number, str)) or value is None:
        return 1
    return int(np.size(value))


def _count(sizes) -> int:
    """The product of `sizes` as an exact Python int (1 for none): numpy's int64 product
    wraps past 2**63, so that 2**64 points would read as 0."""
    return math.prod(int(n) for n in sizes)


def _axis_head(value, k=2):
    """The first `k` values of a swept axis (the axis itself if it is a scalar)."""
    if isinstance(value, LazyAxis):
        return value.head(k)
    if isinstance(value, (numbers.Number, str)) or value is None or np.ndim(value) == 0:
        return value
    return np.asarray(value)[:k]


# -- what this machine has -----------------------------------------------------------------

def available_memory() -> int:
    """Bytes this process may still allocate: :func:`kinkmap.sweep._available_memory`
    (the kernel's MemAvailable, within a cgroup's limit and the address-space rlimit)."""
    import importlib

    # the module, not the function kinkmap.sweep that the package's name is bound to
    return int(importlib.import_module(f"{__package__}.sweep")._available_memory())


def _existing_dir(path) -> pathlib.Path:
    p = pathlib.Path(os.path.abspath(os.fspath(path)))
    while not p.is_dir() and p != p.parent:
        p = p.parent
    return p


def _points(n: int, unit: str = "point") -> str:
    """``"1 point"``, ``"2,000 points"``: exact, with thousands separators, however large
    (``"18,446,744,073,709,551,616 points"``)."""
    return f"{int(n):,} {unit}{'' if n == 1 else 's'}"


def disk_free(path) -> int | None:
    """Free bytes on the disk that holds `path` (or would, for a path not yet made:
    its nearest existing directory), by :func:`shutil.disk_usage`; None where there is
    no disk to measure (a pseudo file system such as /proc, of total size 0, or one that
    cannot be asked): the write itself then says what is wrong, naming the path."""
    try:
        usage = shutil.disk_usage(_existing_dir(path))
    except OSError:
        return None
    return int(usage.free) if usage.total > 0 else None


def _tree_bytes(path: pathlib.Path) -> int:
    """Bytes allocated on disk by the files under `path` (0 if it does not exist)."""
    total = 0
    stack = [path]
    while stack:
        p = stack.pop()
        try:
            with os.scandir(p) as it:
                for entry in it:
                    try:
                        if entry.is_dir(follow_symlinks=False):
                            stack.append(entry.path)
                        else:
                            st = entry.stat(follow_symlinks=False)
                            total += getattr(st, "st_blocks", 0) * 512 or st.st_size
                    except OSError:
                        continue
        except (FileNotFoundError, NotADirectoryError):
            continue
    return total


# -- formatting ------------------------------------------------------------------------------

def format_bytes(n: float) -> str:
    """``1536`` -> ``"1.5 KiB"`` (binary units)."""
    n = float(n)
    for unit, size in (("TiB", 2 ** 40), ("GiB", 2 ** 30), ("MiB", 2 ** 20), ("KiB", 2 ** 10)):
        if abs(n) >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def format_seconds(s: float) -> str:
    """``75`` -> ``"1 min 15 s"``."""
    if not math.isfinite(s):
        return "unknown"
    if s < 0.1:
        return "under 0.1 s"
    if s < 10:
        return f"{s:.1f} s"
    if s < 60:
        return f"{s:.0f} s"
    minutes, sec = divmod(int(round(s)), 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    if hours < 48:
        return f"{hours} h {minutes:02d} min"
    return f"{hours / 24:.1f} days"


# -- the estimate ----------------------------------------------------------------------------

@dataclasses.dataclass
class Estimate:
    """What a piece of big work will take, before it starts.

    Attributes
    ----------
    what : str
        ``"sweep"`` or ``"boundary"``.
    route : str
        How it runs: ``"in memory"``, ``"lazy"`` (dask), ``"checkpointed"`` (chunks in
        a zarr store, then the map), ``"cluster"`` (chunks computed by dask workers),
        ``"boundary"``.
    points : int
        Grid points (a boundary: D values times the points of its other axes).
    shape : dict
        {dimension: size}.
    bytes_per_point : int
        Bytes per point of the result's variables, uncompressed.
    memory : int
        Peak memory it adds to this process, in bytes (the sum of `memory_parts`).
    memory_parts : dict
        {what: bytes}: results, kernel scratch, axes, assembly, ...
    memory_available : int
        Bytes available now (:func:`available_memory`).
    disk : dict
        {what: bytes} it writes at its peak (``checkpoint``, ``map``; both exist at the end
        of a netCDF sweep), compressed if measured (`compressed`), else uncompressed.
    disk_uncompressed : int
        The same without compression: an upper bound.
    disk_present : int
        Bytes of that already on the disk (a checkpoint being resumed).
    disk_free : int or None
        Free bytes on the output's disk; None without an output.
    disk_path : str or None
        Where that was measured.
    compressed : bool
        Whether `disk` is the pilot's compressed size (times :data:`COMPRESSION_MARGIN`).
    seconds : float or None
        Expected time, from the pilot's rate (None without a pilot).
    rate : float or None
        Points per second measured on the pilot (warm kernels).
    compile_seconds : float or None
        Time the kernels took to compile or load in this process (None if they were warm).
    pilot_points : int
        Points of the real grid the pilot computed.
    chunk_points : int or None
        Points per chunk of a checkpointed, cluster or lazy sweep.
    chunks : int or None
        Number of chunks.
    notes : list of str
        What else the reader should know.
    unit : str
        What `points` counts: ``"point"`` (a sweep, a boundary), ``"pixel"`` (a figure),
        ``"cell"`` (a map's slice drawn), ``"sample"`` (a seed figure's curves).
    overhead_seconds : float
        The part of `seconds` that is per-chunk and per-call overhead (writing a chunk's
        arrays, reading them back into the map, calling the kernels), not points.
    refusals : list of str
        Why it does not fit besides memory and disk (a figure over
        :data:`MAX_FIGURE_PIXELS`), found by the function that made the estimate.
    tips : list of str
        What to change, given by that function, said before the general advice.
    """

    what: str
    route: str
    points: int
    shape: dict
    bytes_per_point: int
    memory_parts: dict
    memory_available: int
    disk: dict = dataclasses.field(default_factory=dict)
    disk_uncompressed: int = 0
    disk_present: int = 0
    disk_free: int | None = None
    disk_path: str | None = None
    compressed: bool = False
    seconds: float | None = None
    rate: float | None = None
    compile_seconds: float | None = None
    pilot_points: int = 0
    chunk_points: int | None = None
    chunks: int | None = None
    notes: list = dataclasses.field(default_factory=list)
    axes_bytes: int = 0
    flags: dict = dataclasses.field(default_factory=dict)
    unit: str = "point"
    overhead_seconds: float = 0.0
    refusals: list = dataclasses.field(default_factory=list)
    tips: list = dataclasses.field(default_factory=list)
    _plan: Any = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def memory(self) -> int:
        return int(sum(self.memory_parts.values()))

    @property
    def memory_limit(self) -> int:
        return int(MEMORY_FRACTION * self.memory_available)

    @property
    def disk_needed(self) -> int:
        """Bytes still to be written at the peak (`disk` less what is there already)."""
        return max(0, int(sum(self.disk.values())) - self.disk_present)

    @property
    def disk_limit(self) -> int | None:
        return None if self.disk_free is None else int(DISK_FRACTION * self.disk_free)

    # -- text ------------------------------------------------------------------------

    def _shape_text(self) -> str:
        swept = [f"{d} {n:,}" for d, n in self.shape.items()]
        return " x ".join(swept) if swept else "one point"

    def memory_text(self, parts: bool = True) -> str:
        """The peak memory, with its largest parts."""
        top = sorted(((k, v) for k, v in self.memory_parts.items() if v > 0),
                     key=lambda kv: -kv[1])
        text = format_bytes(self.memory)
        if parts and top:
            text += " (" + ", ".join(f"{k} {format_bytes(v)}" for k, v in top[:3]) + ")"
        return text

    def disk_text(self) -> str:
        """What is written, compressed or not, and the free space."""
        if not self.disk:
            return "none"
        text = format_bytes(sum(self.disk.values()))
        if len(self.disk) > 1:
            text += " (" + " + ".join(f"{k} {format_bytes(v)}" for k, v in self.disk.items()) + ")"
        else:
            text += f" ({next(iter(self.disk))})"
        if self.compressed:
            text += (f", compressed as measured on the pilot, at most "
                     f"{format_bytes(self.disk_uncompressed)}")
        else:
            text += ", uncompressed"
        if self.disk_present:
            text += f", {format_bytes(self.disk_present)} of it there already"
        if self.disk_free is not None:
            text += f"; {format_bytes(self.disk_free)} free"
        return text

    def time_text(self) -> str:
        """The expected time and how it was measured."""
        if self.seconds is None:
            return "not measured (no pilot)"
        text = format_seconds(self.seconds)
        if self.rate:
            text += f" ({self.rate:,.0f} points/s on a pilot of {_points(self.pilot_points)}"
            if self.overhead_seconds >= 0.05:
                text += (f"; {format_seconds(self.overhead_seconds)} of it per-chunk and "
                         "per-call overhead")
            if self.compile_seconds is not None:
                text += (f"; the kernels were cold: {format_seconds(self.compile_seconds)} to "
                         "compile or load them, not included")
            if self.route == "cluster":
                text += "; this machine's rate, the workers' may differ"
            text += ")"
        return text

    def summary(self) -> str:
        """One line: the points, the peak memory, the disk, the expected time."""
        head = f"{_points(self.points, self.unit)} ({self._shape_text()}), {self.route}"
        if self.chunks is not None and self.chunks > 1:
            head += f" in {self.chunks:,} chunks of up to {self.chunk_points:,} points"
        return (f"estimate: {head}; peak memory {self.memory_text(parts=False)} (limit "
                f"{format_bytes(self.memory_limit)}); disk {self.disk_text()}; "
                f"time {self.time_text()}")

    # -- the refusal -----------------------------------------------------------------

    @property
    def memory_short(self) -> bool:
        """Whether the memory it needs exceeds :attr:`memory_limit`."""
        return self.memory > self.memory_limit

    @property
    def disk_short(self) -> bool:
        """Whether the disk it writes exceeds :attr:`disk_limit`."""
        return self.disk_limit is not None and self.disk_needed > self.disk_limit

    def problems(self, memory_only: bool = False) -> list[str]:
        """Why it does not fit ([] if it does)."""
        out = []
        if self.memory_short:
            out.append(f"it needs about {self.memory_text()} of memory at its peak, more "
                       f"than {MEMORY_FRACTION:.0%} of the {format_bytes(self.memory_available)}"
                       " available")
        out.extend(self.refusals)
        if self.disk_short and not memory_only:
            how = "compressed as measured on a pilot" if self.compressed else "uncompressed"
            what = " + ".join(f"{k} {format_bytes(v)}" for k, v in self.disk.items())
            out.append(f"it writes about {format_bytes(self.disk_needed)} to "
                       f"{self.disk_path} ({what}, {how}), more than {DISK_FRACTION:.0%} of the "
                       f"{format_bytes(self.disk_free)} free there")
        return out

    def advice(self, memory_only: bool = False) -> list[str]:
        """What to change, for the parts that do not fit."""
        tips = list(self.tips)
        if self.memory_short and self.what in ("sweep", "boundary"):
            parts = {k: v for k, v in self.memory_parts.items()
                     if k not in ("axes", "zarr and dask")}
            big = max(parts, key=parts.get) if parts else ""
            if self.axes_bytes > self.memory_limit / 2:
                longest = max(self.shape, key=self.shape.get) if self.shape else "D"
                tips.append(f"fewer values along {longest} (now {self.shape.get(longest, 0):,};"
                            f" each coordinate value costs {AXIS_BYTES} bytes), or several "
                            "sweeps over parts of it")
            elif self.route == "in memory":
                tips.append("a checkpointed sweep (kinkmap sweep, kinkmap.checkpoint."
                            "sweep_to_file) or chunks= (a lazy sweep): their memory does not "
                            "grow with the grid")
            elif big == "tasks" and self.chunks and self.chunks > 1000:
                tips.append(f"larger chunks ({self.chunks:,} chunks now, a task each: "
                            "--chunk-points, chunk_points=, chunks=)")
            elif big in ("results", "writing the map") and self.chunk_points:
                tips.append(f"smaller chunks (now up to {self.chunk_points:,} points: "
                            "--chunk-points, chunk_points=, chunks=)")
            if self.flags.get("plot"):
                tips.append("no --plot (draw the map afterwards with kinkmap plot)")
            if self.what == "boundary":
                tips.append("fewer D values or fewer --over values")
        if self.disk_short and not memory_only:
            if "checkpoint" in self.disk and "map" in self.disk:
                tips.append("a .zarr output (-o MAP.zarr: the checkpoint store is the map, "
                            "no second copy)")
            if self.what == "sweep":
                tips.append("fewer outputs (outputs = [...])")
            else:
                tips.append("fewer D values or fewer --over values")
            tips.append("an output on a disk with more free space")
        if self.what in ("sweep", "boundary"):
            tips.append("fewer points")
        return list(dict.fromkeys(tips))

    def check(self, memory_only: bool = False) -> "Estimate":
        """Raise :class:`BudgetError` if the work does not fit (in memory only, with
        `memory_only`); return self if it does."""
        problems = self.problems(memory_only)
        if problems:
            raise BudgetError(
                f"this {self.what} of {_points(self.points, self.unit)} ({self._shape_text()}, "
                f"{self.route}) does not fit: {'; and '.join(problems)}. Change: "
                f"{'; or '.join(self.advice(memory_only))}", estimate=self)
        return self


# -- sweeps ----------------------------------------------------------------------------------

_RUN_KEYS = ("chunks", "progress")


STAND_IN_POINTS = 1 << 16
"""An axis longer than this is cut to its first two values for the estimate's plan."""


def _stand_in(kwargs: Mapping) -> dict:
    """The sweep's keyword arguments with every long or lazy axis cut to its first two
    values: a plan of it has the sweep's dimensions, methods, options and variables, and
    costs nothing of the grid's size. Shorter axes are kept whole, so that their errors
    are the sweep's own."""
    out, cut = {}, False
    for k, v in kwargs.items():
        if k in _RUN_KEYS:
            continue
        short = _is_axis_key(k) and (isinstance(v, LazyAxis) or _axis_size(v) > STAND_IN_POINTS)
        out[k] = _axis_head(v) if short else v
        cut = cut or short
    return out, cut


def _is_axis_key(key) -> bool:
    from .sweep import MODEL_PARAMETERS, SALT_PARAMETERS

    return key in MODEL_PARAMETERS or key in SALT_PARAMETERS or key == "eta"


def estimate_sweep(sweep_kwargs: Mapping, *, output=None, chunk_points: int | None = None,
                   chunks=None, scheduler: str | None = None, pilot: bool = False,
                   plot: bool = False, route: str | None = None, plan=None) -> Estimate:
    """What a sweep will take: points, peak memory, disk, and (``pilot=True``) time.

    Parameters
    ----------
    sweep_kwargs : mapping
        Keyword arguments of :func:`kinkmap.sweep` (axes as numbers, arrays or
        :class:`LazyAxis`; ``chunks`` makes it lazy). Checked as the sweep checks them, on
        the first two values of each axis: nothing of the grid's size is made.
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
        expected time and the compressed disk size (:func:`measure_sweep`). The axes are
        made for this, so only once the estimate without a pilot fits.
    plot : bool, default False
        The map is drawn afterwards (``kinkmap sweep --plot``): a 2-D slice is loaded.
    route : str, optional
        Force ``"in memory"`` or ``"lazy"`` (default: from `output` and `chunks`).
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
        from .cluster import check_scheduler

        check_scheduler(scheduler)
    from .sweep import SweepPlan

    if not isinstance(sweep_kwargs, Mapping):
        raise ValueError(f"sweep keyword arguments must be a mapping, got "
                         f"{type(sweep_kwargs).__name__}")
    if chunks is None:
        chunks = sweep_kwargs.get("chunks")
    whole = plan
    if plan is None:
        stand_in, cut = _stand_in(sweep_kwargs)
        probe = SweepPlan.from_kwargs(stand_in)
        whole = None if cut else probe
    else:
        probe = plan
    dims = list(probe.dims)
    shape = {d: (plan.values[d].size if plan is not None else _axis_size(sweep_kwargs[d]))
             for d in dims}
    points = _count(shape.values())          # exact: an int64 product wraps at 2**63
    axis_values_total = sum(shape.values())
    axes_bytes = AXIS_BYTES * axis_values_total
    per_point = probe.bytes_per_point()
    out_bpp = probe.output_bytes_per_point()
    itemsizes = [d.itemsize for d in probe.dtypes().values()]
    nvars = len(itemsizes)
    eta_table = 0
    if "eta" in probe.values:
        salt_eta = [d for d in dims if d == "eta" or d in _salt_dims(probe)]
        eta_table = 8 * _count(shape[d] for d in salt_eta)
    if route is None:
        route = ("cluster" if scheduler else "checkpointed") if output is not None else \
            ("lazy" if chunks is not None else "in memory")
    parts: dict[str, int] = {"axes": axes_bytes}
    est = Estimate(what="sweep", route=route, points=points, shape=shape,
                   bytes_per_point=out_bpp, memory_parts=parts,
                   memory_available=available_memory(), axes_bytes=axes_bytes,
                   flags={"plot": plot, "variables": nvars, "methods": len(probe.methods)})
    threads = max(1, os.cpu_count() or 1)
    from .io import is_zarr_path

    # a checkpoint without a known output is counted as a netCDF one (the costlier)
    to_netcdf = route in ("checkpointed", "cluster") and (
        output is None or not is_zarr_path(output))
    if route == "in memory":
        parts["results"] = points * per_point
        parts["kernel scratch"] = probe.scratch_bytes(points)
        if eta_table:
            parts["sigma1 from eta"] = eta_table
    else:
        chunk_shape = _chunk_layout(probe, shape, chunks, chunk_points)
        cpts = _count(chunk_shape)
        nchunks = _count(-(-n // c) for n, c in zip(shape.values(), chunk_shape))
        est.chunk_points, est.chunks = cpts, nchunks
        est.flags["to_netcdf"] = to_netcdf
        if route != "lazy":
            parts["zarr and dask"] = LIBRARY_BYTES
        # a block's arrays, its kernel scratch, and the encoding of one variable of it
        block = cpts * per_point + probe.scratch_bytes(cpts) + 2 * cpts * max(itemsizes)
        if eta_table:
            block += min(eta_table, 8 * cpts)
        # writing a netCDF map: a block per thread in flight, and netCDF's chunk cache
        # (NETCDF_CACHE_BYTES per variable, or the variable if smaller)
        write = threads * cpts * max(itemsizes) * 3
        if to_netcdf:
            write += int(1.25 * sum(min(NETCDF_CACHE_BYTES, points * i) for i in itemsizes))
        if route == "lazy":
            # computing it: a block per thread, and its tasks (writing it is save_map's)
            parts["results"] = min(threads, nchunks) * block
            parts["tasks"] = nchunks * (nvars + 1) * TASK_BYTES
        elif route == "checkpointed":
            parts["results"] = block
            if to_netcdf:                   # the map written from the store's chunks
                parts["writing the map"] = write
                parts["tasks"] = nchunks * (2 * nvars + 2) * TASK_BYTES
            else:
                parts["tasks"] = nchunks * 256
        else:                               # cluster: this process holds the futures
            parts["tasks"] = nchunks * (2 * nvars + 4) * TASK_BYTES
            if to_netcdf:
                parts["writing the map"] = write
            local = _local_workers(scheduler)
            if local:
                parts["workers"] = local * (block + _WORKER_BYTES)
            else:
                est.notes.append(f"each worker needs about {format_bytes(block)}")
    if plot:
        inner = list(shape.values())[-2:]
        parts["plot"] = _count(inner) * PLOT_BYTES_PER_CELL
    if output is not None:
        _disk(est, probe, output, shape, out_bpp, itemsizes)
    if pilot:
        if whole is None:
            est.check(memory_only=True)     # a pilot makes the axes: only if they fit
            whole = SweepPlan.from_kwargs({k: v for k, v in sweep_kwargs.items()
                                           if k not in _RUN_KEYS})
        _apply_pilot(est, measure_sweep(whole), output)
    est._plan = whole
    return est


def checked_plan(sweep_kwargs: Mapping, **estimate_args):
    """The sweep's plan, made only once its estimate fits, and the estimate.

    Parameters
    ----------
    sweep_kwargs : mapping
        Keyword arguments of :func:`kinkmap.sweep` (``chunks`` and ``progress`` say how
        it runs and are left out of the plan).
    **estimate_args
        Of :func:`estimate_sweep` (``output``, ``chunk_points``, ``chunks``,
        ``scheduler``, ``pilot``, ``plot``).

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
    from .sweep import SweepPlan

    est = estimate_sweep(sweep_kwargs, **estimate_args)
    if est.disk_short and not est.memory_short and not est.compressed:
        # the uncompressed bound does not fit: measure what the files will hold
        est = estimate_sweep(sweep_kwargs, **{**estimate_args, "pilot": True})
    est.check()
    plan = est._plan
    est._plan = None
    if plan is None:
        plan = SweepPlan.from_kwargs({k: v for k, v in sweep_kwargs.items()
                                      if k not in _RUN_KEYS})
    return plan, est


_WORKER_BYTES = 200 << 20      # a dask worker process with kinkmap imported


def _local_workers(scheduler) -> int:
    if isinstance(scheduler, str) and scheduler.startswith("local:"):
        n = scheduler[len("local:"):]
        return int(n) if n.isdigit() else 0
    return 0


def _salt_dims(plan):
    from .sweep import SALT_PARAMETERS

    return [d for d in plan.dims if d in SALT_PARAMETERS]


def _chunk_layout(probe, shape, chunks, chunk_points):
    """Chunk sizes per dimension, as the lazy sweep or the checkpoint will choose them."""
    from . import checkpoint

    dims = list(shape)
    sizes = list(shape.values())
    if chunks is not None:
        norm = probe.normalise_chunks(chunks)
        return [min(norm.get(d, n), n) for d, n in zip(dims, sizes)]
    if chunk_points is None:
        chunk_points = checkpoint.default_chunk_points(probe)
    return checkpoint.chunk_shape(sizes, int(chunk_points))


def _disk(est: Estimate, probe, output, shape, out_bpp, itemsizes):
    """The disk a checkpointed sweep writes into `output`, uncompressed (an upper bound)."""
    from . import checkpoint
    from .io import is_zarr_path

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
    est.disk_path = str(_existing_dir(path.parent))
    est.disk_free = disk_free(path.parent)
    est.disk_present = _tree_bytes(checkpoint.store_path(path))
    est.flags["files"] = files
    est.flags["coords"] = coords


def _apply_pilot(est: Estimate, measured: dict, output):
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
    est.overhead_seconds = _overhead_seconds(est)
    est.seconds = seconds + est.overhead_seconds


def _overhead_seconds(est: Estimate) -> float:
    """The per-chunk and per-call time of a sweep, beyond its points' (which a pilot's
    rate gives): :data:`CALL_SECONDS` per kernel call (a method on a chunk, a lazy block
    or a slab), :data:`CHUNK_SECONDS` per chunk or block, and for a checkpoint
    :data:`CHUNK_WRITE_SECONDS` per chunk and stored array, :data:`CHUNK_ASSEMBLY_SECONDS`
    per chunk and variable of a netCDF map, :data:`STORE_VARIABLE_SECONDS` per variable.
    Nothing for a sweep in memory: a call per slab of :data:`kinkmap.sweep.SLAB` points, like
    the pilot's own."""
    from .sweep import SLAB

    nvars = est.flags.get("variables", 1)
    methods = est.flags.get("methods", 1)
    if est.chunks is None:                  # in memory: the pilot's one call is the sweep's
        return 0.0
    calls = est.chunks * -(-(est.chunk_points or 1) // SLAB) * methods
    seconds = calls * CALL_SECONDS + est.chunks * CHUNK_SECONDS
    if est.route in ("checkpointed", "cluster"):
        seconds += nvars * STORE_VARIABLE_SECONDS + \
            est.chunks * (nvars + 1) * CHUNK_WRITE_SECONDS
        if est.flags.get("to_netcdf"):
            seconds += est.chunks * nvars * CHUNK_ASSEMBLY_SECONDS
    return seconds


def _pilot_index(size: int, want: int, seed: int = 0) -> np.ndarray:
    """`want` flat indices of a grid of `size` points: runs of :data:`PILOT_RUN`
    contiguous points at seeded random places, sorted (all points if want >= size)."""
    if want >= size:
        return np.arange(size, dtype=np.intp)
    runs = max(1, want // PILOT_RUN)
    run = min(PILOT_RUN, max(1, want // runs))
    rng = np.random.default_rng(seed)
    starts = np.sort(rng.integers(0, max(1, size - run + 1), size=runs))
    idx = (starts[:, None] + np.arange(run)[None, :]).ravel()
    return np.unique(idx).astype(np.intp)


def measure_sweep(plan, *, seconds: float = PILOT_SECONDS, seed: int = 0) -> dict:
    """Run a pilot of `plan`'s real grid points and measure its rate and compression.

    The kernels run first on a few of the pilot's points twice (the first call compiles
    or loads them if they are cold: its extra time is ``compile_seconds``), then on the
    whole pilot, warm, in parallel as a sweep runs them.

    Parameters
    ----------
    plan : kinkmap.SweepPlan
    seconds : float
        Time the pilot aims at, for the exact method at its usual rate (the pilot's
        points are scaled by the methods' :meth:`~kinkmap.solvers.Method.cost_per_point`),
        within :data:`PILOT_POINTS`.
    seed : int
        Seed of the pilot's random places (the same grid gets the same pilot).

    Returns
    -------
    dict
        ``points`` (computed), ``rate`` (points per second, warm), ``compile_seconds``
        (None if the kernels were warm), ``zarr_bytes_per_point`` and
        ``netcdf_bytes_per_point`` (the pilot's variables compressed as a zarr store
        (blosc zstd, bit shuffle) and a netCDF map (shuffle, zlib 1) compress them),
        ``encode_seconds_per_point`` (the time of that compression per point).
    """
    cost = sum(max(m.cost_per_point(plan.options[m.name]), 1e-3) for m in plan.methods)
    lo, hi = PILOT_POINTS
    want = int(min(hi, max(lo, seconds * _EXACT_RATE / cost)))
    idx = _pilot_index(plan.size, min(want, plan.size), seed)
    warm = idx[:min(idx.size, 512)]
    t0 = time.perf_counter()
    plan.compute_points(warm)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    plan.compute_points(warm)
    second = time.perf_counter() - t0
    compile_seconds = first - second if first - second > COLD_SECONDS else None
    t0 = time.perf_counter()
    data = plan.compute_points(idx)
    elapsed = max(time.perf_counter() - t0, 1e-9)
    zarr_bytes, nc_bytes, encode = _compressed_bytes(data)
    return {"points": int(idx.size), "rate": idx.size / elapsed,
            "compile_seconds": compile_seconds,
            "zarr_bytes_per_point": zarr_bytes / idx.size,
            "netcdf_bytes_per_point": nc_bytes / idx.size,
            "encode_seconds_per_point": encode / idx.size}


_NETCDF_ZLIB_LEVEL = 1          # kinkmap.save_map's netCDF: shuffle, then zlib at level 1


def _zarr_codec():
    """numcodecs' Blosc with the settings of the zarr map encoding (io.zarr_encoding)."""
    import xarray as xr
    from numcodecs import Blosc

    from .io import zarr_encoding

    enc = zarr_encoding(xr.Dataset({"x": ("d", np.zeros(2))}))["x"]["compressors"][0]
    shuffle = {"noshuffle": Blosc.NOSHUFFLE, "shuffle": Blosc.SHUFFLE,
               "bitshuffle": Blosc.BITSHUFFLE}[getattr(enc.shuffle, "value", enc.shuffle)]
    return Blosc(cname=getattr(enc.cname, "value", enc.cname), clevel=int(enc.clevel),
                 shuffle=shuffle)


def _compressed_bytes(data: Mapping[str, np.ndarray]):
    """(zarr bytes, netCDF bytes, seconds) of the arrays compressed as the files do."""
    codec = _zarr_codec()
    zarr_total = nc_total = 0
    t0 = time.perf_counter()
    for arr in data.values():
        a = np.ascontiguousarray(arr)
        if a.dtype == bool:
            a = a.view(np.uint8)
        zarr_total += len(codec.encode(a)) + 4                     # + crc32c
        shuffled = np.ascontiguousarray(a.view(np.uint8).reshape(-1, a.itemsize).T)
        nc_total += len(zlib.compress(shuffled.tobytes(), _NETCDF_ZLIB_LEVEL)) + 4
    return zarr_total, nc_total, time.perf_counter() - t0


# -- boundaries ------------------------------------------------------------------------------

_BOUNDARY_VARIABLE_BYTES = 4 * 8 + 2 * 1 + 8     # sigma1/eta criticals, reasons, stderr


def estimate_boundary(D, *, output=None, pilot: bool = False, **boundary_kwargs) -> Estimate:
    """What :func:`kinkmap.boundary` will take: points, memory, disk, time.

    Parameters
    ----------
    D : float, array or LazyAxis
        The initial curvatures.
    output : path, optional
        A ``.nc`` or ``.csv`` file the boundary is written to (its disk is counted).
    pilot : bool, default False
        Trace the boundary at a few D values (spread over the axis) of the first point of
        the other axes, warm, for the expected time and the bisection steps.
    **boundary_kwargs
        The other arguments of :func:`kinkmap.boundary` (``c``, ``J``, ``r`` and salt
        parameters may be arrays or LazyAxis: the "over" axes).

    Returns
    -------
    Estimate
        ``what="boundary"``; not checked (:meth:`Estimate.check`).
    """
    n_d = _axis_size(D)
    over = {k: _axis_size(v) for k, v in boundary_kwargs.items()
            if k != "D" and _is_axis_key(k) and _is_swept(v)}
    shape = {**over, **({"D": n_d} if _is_swept(D) else {})}
    points = _count([*over.values(), n_d])
    along = boundary_kwargs.get("along", "sigma1")
    per_point = _BOUNDARY_VARIABLE_BYTES + (16 if along == "eta" else 0)
    axes_bytes = AXIS_BYTES * (n_d + sum(over.values()))
    parts = {"results": points * per_point, "axes": axes_bytes,
             "kernel scratch": min(n_d, _boundary_slab()) * 64}
    est = Estimate(what="boundary", route="boundary", points=points, shape=shape,
                   bytes_per_point=per_point, memory_parts=parts,
                   memory_available=available_memory(), axes_bytes=axes_bytes)
    if output is not None:
        path = pathlib.Path(os.path.abspath(os.fspath(output)))
        if path.suffix.lower() == ".csv":
            est.disk = {"table": n_d * _CSV_BYTES_PER_ROW}
        else:
            est.disk = {"file": points * per_point + 8 * (n_d + sum(over.values())) + (1 << 16)}
            parts["write"] = points * per_point
        est.disk_uncompressed = int(sum(est.disk.values()))
        est.disk_path = str(_existing_dir(path.parent))
        est.disk_free = disk_free(path.parent)
    if pilot:
        est.check()
        _boundary_pilot(est, D, boundary_kwargs)
    return est


def _boundary_slab() -> int:
    from .boundary import SLAB

    return SLAB


def _is_swept(value) -> bool:
    """Whether a boundary or sweep parameter is an axis (a 1-D array, list or LazyAxis)."""
    if isinstance(value, LazyAxis):
        return True
    if value is None or isinstance(value, (numbers.Number, str)):
        return False
    return np.ndim(value) == 1


def _boundary_pilot(est: Estimate, D, kwargs):
    from ._kernels._boundary import MAX_BISECTIONS
    from .boundary import boundary

    n_d = _axis_size(D)
    if _is_swept(D):
        pick = np.unique(np.linspace(0, n_d - 1, min(n_d, BOUNDARY_PILOT)).round()
                         .astype(np.intp))
        d_values = np.array([float(D[int(i)]) for i in pick])
    else:
        d_values = np.array([float(D)])
    # the other axes at their first and last values (at most BOUNDARY_PILOT_OUTER points)
    swept = [k for k, v in kwargs.items() if _is_axis_key(k) and _is_swept(v)]
    ends = [sorted({0, _axis_size(kwargs[k]) - 1}) for k in swept]
    combos = list(itertools.product(*ends))[:BOUNDARY_PILOT_OUTER]
    points = [{**kwargs, **{k: float(kwargs[k][i]) for k, i in zip(swept, combo)}}
              for combo in combos]

    def timed(d, where, repeat=1):
        best = math.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = boundary(d, **where)
            best = min(best, time.perf_counter() - t0)
        return best, res

    cold, _ = timed(d_values[:1], points[0])
    # warm now: a call's own cost (checks, the Dataset) and one point's
    one, res = timed(d_values[:1], points[0], repeat=3)
    n = int(d_values.size)
    many = float(np.mean([timed(d_values, where)[0] for where in points]))
    # a further D value's cost: the call's own cost apart (or with it, if timing noise
    # hides the difference: an upper bound)
    per_point = (many - one) / (n - 1) if n > 1 and many > one else many / n
    # a further point of the other axes costs a pass of the loop, not a call: timed on
    # up to BOUNDARY_PILOT_GRID of them (spread over each axis) at one D value, the
    # call's own cost shared among them (an upper bound, robust to timing noise)
    outer = est.points // max(n_d, 1)
    per_outer = one
    if outer > 1:
        k = max(2, int(BOUNDARY_PILOT_GRID ** (1.0 / len(swept))))
        picks = [np.unique(np.linspace(0, _axis_size(kwargs[a]) - 1,
                                       min(k, _axis_size(kwargs[a]))).round().astype(np.intp))
                 for a in swept]
        grid = {a: np.array([float(kwargs[a][int(i)]) for i in pick])
                for a, pick in zip(swept, picks)}
        m = _count(pick.size for pick in picks)
        if m > 1:
            t_outer, _ = timed(d_values[:1], {**kwargs, **grid}, repeat=2)
            per_outer = t_outer / m
    res = boundary(d_values, **points[0])
    est.pilot_points = n * len(points)
    est.seconds = one + (outer - 1) * per_outer + (est.points - outer) * per_point
    est.overhead_seconds = max(one - per_point, 0.0) + \
        (outer - 1) * max(per_outer - per_point, 0.0)
    est.rate = 1.0 / per_point if per_point > 0 else None
    if cold - one > COLD_SECONDS:
        est.compile_seconds = cold - one
    crit = np.abs(np.asarray(res["sigma1_critical"].values, dtype=float)).ravel()
    crit = crit[np.isfinite(crit) & (crit > 0)]
    lo, hi = kwargs.get("sigma1_range", (-1e4, 1e4))
    rtol = float(kwargs.get("rtol", 1e-12))
    if crit.size:
        # halves first: hi - lo overflows for a range like (-1e308, 1e308)
        half_width = max(0.5 * float(hi) - 0.5 * float(lo), 1e-300)
        steps = 1.0 + math.log2(half_width) - math.log2(rtol * float(np.median(crit)))
        est.notes.append(f"about {min(MAX_BISECTIONS, max(1, math.ceil(steps))) + 2} "
                         f"classifier calls per point (bisection to rtol {rtol:g})")


# -- figures ---------------------------------------------------------------------------------

MAX_FIGURE_PIXELS = 200_000_000
"""The most pixels (width x height at the figure's dpi) a figure is rendered with, whatever
the memory: 800 MB of canvas. One phase diagram (7.5 x 6.2 in) has 1.0 million pixels at the
default 150 dpi and 67 million at 1200; a 16-panel facet figure (16.6 x 15.1 in) has 361
million at 1200 dpi and 5.6 million at 150."""
FIGURE_BYTES_PER_PIXEL = 4
"""Bytes per pixel of rendering a figure: matplotlib's Agg canvas is RGBA, one byte each.
Measured (peak RSS of ``Figure.savefig`` to PNG): 4.0 bytes per pixel on figures of 67
and 90 million pixels."""
AGG_MAX_PIXELS_PER_SIDE = 1 << 16
"""matplotlib's Agg canvas refuses an image this many pixels wide or high."""
SEED_FIGURE_BYTES_PER_SAMPLE = {1: 320, 2: 256}
"""Bytes per sample of s of the seed's Figure 1 (three methods' kappa(s), their errors and
curves) and per sample and D value of Figure 2 (kappa(s), the centreline's frame and its
3-D curve), computed and drawn. Measured (peak RSS) with ``num=1_000_000``: 299 bytes per
sample for Figure 1, 475 for Figure 2's two D values."""


def _fits_in(limit: int, pixels: int, dpi: int) -> int:
    """The largest dpi at which a figure of `pixels` at `dpi` has at most `limit` pixels."""
    return int(dpi * math.sqrt(limit / pixels)) if pixels else dpi


def estimate_figure(fig, dpi: int = 150, *, what: str = "figure",
                    tips: list | None = None) -> Estimate:
    """What rendering a figure takes: its pixels and their memory.

    Parameters
    ----------
    fig : matplotlib.figure.Figure or (float, float)
        The figure, or its size in inches (width, height).
    dpi : int, default 150
        Dots per inch it is written at (``--dpi``, ``save_figure(dpi=)``).
    what : str
        What it is, for the message (``"figure"``, ``"facet figure"``).
    tips : list of str, optional
        What else would make it smaller (fewer panels ...), said after a lower dpi.

    Returns
    -------
    Estimate
        ``unit="pixel"``: `points` is width x height in pixels; memory
        :data:`FIGURE_BYTES_PER_PIXEL` per pixel; refused (:meth:`Estimate.check`) beyond
        :data:`MAX_FIGURE_PIXELS` or :data:`AGG_MAX_PIXELS_PER_SIDE` on a side. Not checked.
    """
    size = fig.get_size_inches() if hasattr(fig, "get_size_inches") else fig
    w_in, h_in = (float(v) for v in size)
    dpi = int(dpi)
    width, height = round(w_in * dpi), round(h_in * dpi)
    pixels = width * height
    est = Estimate(what=what, route=f"{w_in:.3g} x {h_in:.3g} in at {dpi} dpi",
                   points=pixels, shape={"width": width, "height": height},
                   bytes_per_point=FIGURE_BYTES_PER_PIXEL,
                   memory_parts={"pixels": pixels * FIGURE_BYTES_PER_PIXEL},
                   memory_available=available_memory(), unit="pixel")
    limit = min(MAX_FIGURE_PIXELS, est.memory_limit // FIGURE_BYTES_PER_PIXEL)
    if pixels > MAX_FIGURE_PIXELS:
        est.refusals.append(f"it has more than the {MAX_FIGURE_PIXELS:,} pixels a figure "
                            "may have (kinkmap.budget.MAX_FIGURE_PIXELS)")
    side = max(width, height)
    if side >= AGG_MAX_PIXELS_PER_SIDE:
        est.refusals.append(f"it is {side:,} pixels on a side, and matplotlib renders "
                            f"fewer than {AGG_MAX_PIXELS_PER_SIDE:,}")
        limit = min(limit, pixels * ((AGG_MAX_PIXELS_PER_SIDE - 1) / side) ** 2)
    if est.refusals or est.memory_short:
        fits = _fits_in(int(limit), pixels, dpi)
        est.tips.append(f"a lower dpi (--dpi, dpi=; now {dpi}, at most {fits} fits)"
                        if fits >= 10 else "a smaller figure")
        est.tips.extend(tips or [])
    return est


def map_bytes(ds) -> int:
    """Bytes of every variable and coordinate of a Dataset once read, from its sizes and
    dtypes alone (nothing is read from a lazy, file-backed one)."""
    return sum(_count(v.shape) * v.dtype.itemsize for v in ds.variables.values())


def estimate_file(ds, *, what: str) -> Estimate:
    """What reading a file whole takes in memory (:func:`map_bytes` of its lazily opened
    Dataset `ds`); `what` names it in the message. Not checked."""
    nbytes = map_bytes(ds)
    shape = {str(d): int(n) for d, n in ds.sizes.items()}
    est = Estimate(what=what, route="read whole", points=_count(shape.values()),
                   shape=shape, bytes_per_point=0, memory_parts={"its variables": nbytes},
                   memory_available=available_memory())
    if est.memory_short:
        est.tips.append("a file of fewer values (write a part of it: ds.isel(...))")
    return est


def estimate_samples(figure: int, num: int, *, panels: int = 1) -> Estimate:
    """What computing and drawing the seed's Figure `figure` takes: `num` samples of s
    (per D value, `panels` of them, for Figure 2) at
    :data:`SEED_FIGURE_BYTES_PER_SAMPLE`. Not checked."""
    num, panels = int(num), int(panels)
    per = SEED_FIGURE_BYTES_PER_SAMPLE[figure]
    samples = num * panels
    shape = {"num": num, **({"D": panels} if figure == 2 else {})}
    est = Estimate(what=f"seed figure {figure}", route="computed and drawn", points=samples,
                   shape=shape, bytes_per_point=per, memory_parts={"curves": samples * per},
                   memory_available=available_memory(), unit="sample")
    if est.memory_short:
        fits = max(2, est.memory_limit // (per * panels))
        est.tips.append(f"a smaller num (now {num:,}; {fits:,} fits; the default 2,001 draws "
                        "smooth curves)")
    return est
