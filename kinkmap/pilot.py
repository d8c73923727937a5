"""A pilot: a few thousand points of a sweep's real grid, run before the sweep to measure
its rate and how its values compress.

The kernels run first on a few of the pilot's points twice (the first call compiles or
loads them if they are cold), then on the whole pilot, warm, in parallel as a sweep runs
them (:func:`measure_sweep`). The pilot's values are compressed the way a zarr store and a
netCDF map compress them. :mod:`kinkmap.routes` turns the measurement into a sweep's
expected time and compressed disk size.
"""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np

from .io import MAP_FORMATS

__all__ = ["measure_sweep", "PILOT_SECONDS", "PILOT_POINTS", "PILOT_RUN", "COLD_SECONDS"]

PILOT_SECONDS = 0.2
"""Time a pilot aims at (after the warm-up), for the exact method at its usual rate."""
PILOT_POINTS = (256, 1 << 16)
"""A pilot's fewest and most points."""
PILOT_RUN = 64
"""A pilot is runs of this many contiguous grid points at seeded random places."""
COLD_SECONDS = 0.05
"""A warm-up slower than the warm call by more than this means the kernels were cold
(compiled, or loaded from numba's cache, in this process)."""
_EXACT_RATE = 1e6              # exact points per second on two cores, for pilot sizing only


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


def _compressed_bytes(data: Mapping[str, np.ndarray]):
    """(zarr bytes, netCDF bytes, seconds) of the arrays compressed as the files do."""
    zarr_size, nc_size = MAP_FORMATS["zarr"].chunk_sizer(), MAP_FORMATS["netcdf"].chunk_sizer()
    zarr_total = nc_total = 0
    t0 = time.perf_counter()
    for arr in data.values():
        zarr_total += zarr_size(arr)
        nc_total += nc_size(arr)
    return zarr_total, nc_total, time.perf_counter() - t0
