"""The estimate of big work, and its refusal: :class:`Estimate` and :class:`BudgetError`.

Every entry point that starts big work builds an :class:`Estimate` before it allocates
or writes anything (:mod:`kinkmap.routes` for a sweep on each of its routes,
:mod:`kinkmap.boundary_estimate` for a boundary, :func:`estimate_figure`,
:func:`estimate_file` and :func:`estimate_samples` here for a figure, a file read whole
and the seed's figures) and calls :meth:`Estimate.check`, which raises
:class:`BudgetError` (a ``ValueError``: the command line prints it as one line and exits
with status 2) when the work does not fit in the memory available (at most
:data:`MEMORY_FRACTION` of it, :func:`kinkmap.machine.available_memory`) or on the disk of
its output (at most :data:`DISK_FRACTION` of the free space), with the numbers and what to
change. :mod:`kinkmap.budget` gathers every estimate's public name.

Counts and sizes are exact Python ints (:func:`count`): numpy's int64 products wrap past
2**63, and a 2**64-point grid must not read as 0 points. Nothing here prints: the library
reports an estimate through callbacks, the CLI prints :meth:`Estimate.summary`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from . import machine
from .text import bytes_text, duration_text, points_text, shape_text

format_bytes = bytes_text           # the names kinkmap.budget has always exported
format_seconds = duration_text

__all__ = ["BudgetError", "Estimate", "MEMORY_FRACTION", "DISK_FRACTION", "AXIS_BYTES",
           "PLOT_BYTES_PER_CELL", "count", "points_text", "format_bytes", "format_seconds",
           "estimate_figure", "estimate_file", "estimate_samples", "map_bytes",
           "MAX_FIGURE_PIXELS", "FIGURE_BYTES_PER_PIXEL", "AGG_MAX_PIXELS_PER_SIDE",
           "SEED_FIGURE_BYTES_PER_SAMPLE"]

MEMORY_FRACTION = 0.5
"""Big work may plan for at most this share of the available memory."""
DISK_FRACTION = 0.95
"""... and for at most this share of the free space on its output's disk."""
AXIS_BYTES = 16
"""Bytes per coordinate value at the peak: the float64 values (8), and a copy while they
are encoded into a file (8). Measured on a one-dimensional 1e7-point sweep (peak RSS over
the same grid as 3162 x 3162): 7 bytes per value in memory, 7 checkpointed into a .zarr
store, 15 into a netCDF map."""
PLOT_BYTES_PER_CELL = 200
"""Bytes a drawn map cell holds while the figure is made and rendered (the values as
float64, the QuadMesh's coordinates and colours, the rendering's paths). Measured (peak
RSS of drawing and saving, at 50 dpi): 110 bytes per cell for phase diagrams of 1000 x
1000 and 2000 x 2000 cells, 120 for a 1500 x 1500 colour map of omega; counted with a
margin."""


class BudgetError(ValueError):
    """Big work refused before it starts: it does not fit in memory or on the disk.

    ``str(exc)`` gives the numbers and what to change; ``exc.estimate`` is the
    :class:`Estimate` (None if the refusal came before one could be made).
    """

    def __init__(self, message: str, estimate: "Estimate | None" = None):
        super().__init__(message)
        self.estimate = estimate



def count(sizes) -> int:
    """The product of `sizes` as an exact Python int (1 for none): numpy's int64 product
    wraps past 2**63, so that 2**64 points would read as 0."""
    return math.prod(int(n) for n in sizes)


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
        Bytes available now (:func:`kinkmap.machine.available_memory`).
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
    plan : object or None
        A sweep's plan (:class:`kinkmap.sweep.SweepPlan`), if the estimate made one of
        the whole grid (a pilot's, or one of a grid it did not cut): passed on, it is not
        made again.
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
    plan: Any = dataclasses.field(default=None, repr=False, compare=False)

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

    def memory_text(self, parts: bool = True) -> str:
        """The peak memory, with its largest parts."""
        top = sorted(((k, v) for k, v in self.memory_parts.items() if v > 0),
                     key=lambda kv: -kv[1])
        text = bytes_text(self.memory)
        if parts and top:
            text += " (" + ", ".join(f"{k} {bytes_text(v)}" for k, v in top[:3]) + ")"
        return text

    def disk_text(self) -> str:
        """What is written, compressed or not, and the free space."""
        if not self.disk:
            return "none"
        text = bytes_text(sum(self.disk.values()))
        if len(self.disk) > 1:
            text += " (" + " + ".join(f"{k} {bytes_text(v)}" for k, v in self.disk.items()) + ")"
        else:
            text += f" ({next(iter(self.disk))})"
        if self.compressed:
            text += (f", compressed as measured on the pilot, at most "
                     f"{bytes_text(self.disk_uncompressed)}")
        else:
            text += ", uncompressed"
        if self.disk_present:
            text += f", {bytes_text(self.disk_present)} of it there already"
        if self.disk_free is not None:
            text += f"; {bytes_text(self.disk_free)} free"
        return text

    def time_text(self) -> str:
        """The expected time and how it was measured."""
        if self.seconds is None:
            return "not measured (no pilot)"
        text = duration_text(self.seconds)
        if self.rate:
            text += f" ({self.rate:,.0f} points/s on a pilot of {points_text(self.pilot_points)}"
            if self.overhead_seconds >= 0.05:
                text += (f"; {duration_text(self.overhead_seconds)} of it per-chunk and "
                         "per-call overhead")
            if self.compile_seconds is not None:
                text += (f"; the kernels were cold: {duration_text(self.compile_seconds)} to "
                         "compile or load them, not included")
            if self.route == "cluster":
                text += "; this machine's rate, the workers' may differ"
            text += ")"
        return text

    def summary(self) -> str:
        """One line: the points, the peak memory, the disk, the expected time."""
        shape = shape_text(self.shape, thousands=True)
        head = f"{points_text(self.points, self.unit)} ({shape}), {self.route}"
        if self.chunks is not None and self.chunks > 1:
            head += f" in {self.chunks:,} chunks of up to {self.chunk_points:,} points"
        return (f"estimate: {head}; peak memory {self.memory_text(parts=False)} (limit "
                f"{bytes_text(self.memory_limit)}); disk {self.disk_text()}; "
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
                       f"than {MEMORY_FRACTION:.0%} of the {bytes_text(self.memory_available)}"
                       " available")
        out.extend(self.refusals)
        if self.disk_short and not memory_only:
            how = "compressed as measured on a pilot" if self.compressed else "uncompressed"
            what = " + ".join(f"{k} {bytes_text(v)}" for k, v in self.disk.items())
            out.append(f"it writes about {bytes_text(self.disk_needed)} to "
                       f"{self.disk_path} ({what}, {how}), more than {DISK_FRACTION:.0%} of the "
                       f"{bytes_text(self.disk_free)} free there")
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
            shape = shape_text(self.shape, thousands=True)
            raise BudgetError(
                f"this {self.what} of {points_text(self.points, self.unit)} ({shape}, "
                f"{self.route}) does not fit: {'; and '.join(problems)}. Change: "
                f"{'; or '.join(self.advice(memory_only))}", estimate=self)
        return self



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
                   memory_available=machine.available_memory(), unit="pixel")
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
    return sum(count(v.shape) * v.dtype.itemsize for v in ds.variables.values())


def estimate_file(ds, *, what: str) -> Estimate:
    """What reading a file whole takes in memory (:func:`map_bytes` of its lazily opened
    Dataset `ds`); `what` names it in the message. Not checked."""
    nbytes = map_bytes(ds)
    shape = {str(d): int(n) for d, n in ds.sizes.items()}
    est = Estimate(what=what, route="read whole", points=count(shape.values()),
                   shape=shape, bytes_per_point=0, memory_parts={"its variables": nbytes},
                   memory_available=machine.available_memory())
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
                   memory_available=machine.available_memory(), unit="sample")
    if est.memory_short:
        fits = max(2, est.memory_limit // (per * panels))
        est.tips.append(f"a smaller num (now {num:,}; {fits:,} fits; the default 2,001 draws "
                        "smooth curves)")
    return est
