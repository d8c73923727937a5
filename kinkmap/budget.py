"""Big work, measured before it starts: the points, memory, disk and time of a sweep, a
boundary, a figure or a file read whole, and the refusal of what cannot fit.

Every entry point that starts big work asks first, before it allocates or writes
anything: :func:`kinkmap.sweep` (in memory, or lazy with ``chunks=``),
:func:`kinkmap.checkpoint.sweep_to_file` (``kinkmap sweep``, a scene's maps) and
:func:`kinkmap.boundary` (``kinkmap boundary``, with ``--over`` axes), drawing and
rendering figures, reading a boundary file. Each builds an :class:`Estimate` and calls
:meth:`Estimate.check`, which raises :class:`BudgetError` (a ``ValueError``) when the work
does not fit in the memory available (at most :data:`MEMORY_FRACTION` of it) or on the
disk of its output (at most :data:`DISK_FRACTION` of the free space).

This module is the estimates' public face, above the modules that make them:

* :mod:`kinkmap.estimate` - the :class:`Estimate`, its refusal and text; a figure's
  (:func:`estimate_figure`), a file's (:func:`estimate_file`), the seed's figures'
  (:func:`estimate_samples`);
* :mod:`kinkmap.routes` - a sweep on each of its routes (in memory, lazy, checkpointed,
  cluster); :func:`estimate_sweep` and :func:`checked_plan` here give it the plan type,
  :class:`kinkmap.sweep.SweepPlan`, and its axes;
* :mod:`kinkmap.pilot` - the pilot of a sweep's real grid points (:func:`measure_sweep`);
* :mod:`kinkmap.boundary_estimate` - a boundary's points, memory and disk, from its plan
  (:class:`kinkmap.boundary_plan.BoundaryPlan`); :func:`estimate_boundary` here adds its
  pilot, the plan traced at a few D values;
* :mod:`kinkmap.grids` - the lazy axes (:class:`RangeAxis`, :class:`MappedAxis`), whose
  size and ends are known before their values are made;
* :mod:`kinkmap.machine` - the memory available and a disk's free space.
"""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

from . import routes
from ._kernels._boundary import MAX_BISECTIONS
from .boundary import run_boundary
from . import boundary_estimate
from .boundary_estimate import is_swept, over_axes
from .boundary_plan import BoundaryPlan
from .estimate import (AGG_MAX_PIXELS_PER_SIDE, AXIS_BYTES, DISK_FRACTION,  # noqa: F401
                       FIGURE_BYTES_PER_PIXEL, MAX_FIGURE_PIXELS, MEMORY_FRACTION,
                       PLOT_BYTES_PER_CELL, SEED_FIGURE_BYTES_PER_SAMPLE, BudgetError,
                       Estimate, count, estimate_figure, estimate_file, estimate_samples,
                       format_bytes, format_seconds, map_bytes)
from .grids import LazyAxis, MappedAxis, RangeAxis, axis_size, axis_values  # noqa: F401
from .machine import available_memory, disk_free  # noqa: F401
from .pilot import (COLD_SECONDS, PILOT_POINTS, PILOT_RUN, PILOT_SECONDS,  # noqa: F401
                    measure_sweep)
from .routes import (CALL_SECONDS, CHUNK_ASSEMBLY_SECONDS, CHUNK_SECONDS,  # noqa: F401
                     CHUNK_WRITE_SECONDS, COMPRESSION_MARGIN, FILE_OVERHEAD, LIBRARY_BYTES,
                     NETCDF_CACHE_BYTES, STAND_IN_POINTS, STORE_VARIABLE_SECONDS,
                     TASK_BYTES)
from .parameters import DIM_ORDER
from .sweep import SweepPlan

__all__ = ["BudgetError", "Estimate", "LazyAxis", "RangeAxis", "MappedAxis", "axis_values",
           "estimate_sweep", "checked_plan", "estimate_boundary", "measure_sweep",
           "available_memory",
           "disk_free", "MEMORY_FRACTION", "DISK_FRACTION", "AXIS_BYTES", "format_bytes",
           "format_seconds", "estimate_figure", "estimate_file",
           "estimate_samples", "map_bytes", "MAX_FIGURE_PIXELS"]

BOUNDARY_PILOT = 128
"""D values (spread over the axis) a boundary's pilot traces, after a one-value call that
gives the cost of a call itself."""
BOUNDARY_PILOT_OUTER = 4
"""Points of the other axes (their first and last values) a boundary's pilot traces at."""
BOUNDARY_PILOT_GRID = 16
"""Points of the other axes (spread over each) a boundary's pilot traces at one D value:
the cost of a pass of the loop over them, which an N-D boundary pays per point of them."""


# -- sweeps ----------------------------------------------------------------------------------

def estimate_sweep(sweep_kwargs, *, output=None, chunk_points: int | None = None,
                   chunks=None, scheduler: str | None = None, pilot: bool = False,
                   plot: bool = False, route: str | None = None, plan=None) -> Estimate:
    """What a sweep will take: points, peak memory, disk, and (``pilot=True``) time.

    :func:`kinkmap.routes.estimate_sweep` for :func:`kinkmap.sweep`'s plans
    (:class:`kinkmap.sweep.SweepPlan`, dimensions in :data:`kinkmap.parameters.DIM_ORDER`).

    Parameters
    ----------
    sweep_kwargs, output, chunk_points, chunks, scheduler, pilot, plot, route, plan
        As for :func:`kinkmap.routes.estimate_sweep`: the sweep's keyword arguments or
        its plan, where it is written, how it is chunked and run, whether a pilot
        measures its time and compressed size.

    Returns
    -------
    Estimate
        Not checked: call :meth:`Estimate.check` to refuse what does not fit.

    Raises
    ------
    ValueError
        For arguments :func:`kinkmap.sweep` refuses.
    """
    return routes.estimate_sweep(sweep_kwargs, plan_type=SweepPlan, axes=DIM_ORDER,
                                 output=output, chunk_points=chunk_points, chunks=chunks,
                                 scheduler=scheduler, pilot=pilot, plot=plot, route=route,
                                 plan=plan)


def checked_plan(sweep_kwargs, **estimate_args):
    """The sweep's plan, made only once its estimate fits, and the estimate:
    :func:`kinkmap.routes.checked_plan` (its parameters, returns and errors) for a
    :class:`kinkmap.sweep.SweepPlan`, dimensions in :data:`kinkmap.parameters.DIM_ORDER`.
    """
    return routes.checked_plan(sweep_kwargs, plan_type=SweepPlan, axes=DIM_ORDER,
                               **estimate_args)


# -- boundaries ------------------------------------------------------------------------------

def estimate_boundary(D, *, output=None, pilot: bool = False, **boundary_kwargs) -> Estimate:
    """What :func:`kinkmap.boundary` will take: points, memory, disk, time.

    Parameters
    ----------
    D : BoundaryPlan, or float, array or LazyAxis
        The boundary's plan (:class:`kinkmap.boundary_plan.BoundaryPlan`); or the initial
        curvatures, the plan then built from `boundary_kwargs`.
    output : path, optional
        A ``.nc`` or ``.csv`` file the boundary is written to (its disk is counted).
    pilot : bool, default False
        Trace the boundary at a few D values (spread over the axis) of the first point of
        the other axes, warm, for the expected time and the bisection steps.
    **boundary_kwargs
        Without a plan, the other arguments of :func:`kinkmap.boundary` (``c``, ``J``,
        ``r`` and salt parameters may be arrays or LazyAxis: the "over" axes).

    Returns
    -------
    Estimate
        ``what="boundary"``; not checked (:meth:`Estimate.check`). Without a pilot,
        :func:`kinkmap.boundary_estimate.estimate_boundary`'s.
    """
    plan = BoundaryPlan.of(D, boundary_kwargs)
    est = boundary_estimate.estimate_boundary(plan, output=output)
    if pilot:
        est.check()
        _boundary_pilot(est, plan)
    return est


def _boundary_pilot(est: Estimate, plan: BoundaryPlan):
    """The pilot: `plan` traced at a few of its D values and points of its other axes
    (the plan at them: nothing checked again), warm, timed."""
    D, given = plan.D, plan.given
    n_d = axis_size(D)
    if is_swept(D):
        pick = np.unique(np.linspace(0, n_d - 1, min(n_d, BOUNDARY_PILOT)).round()
                         .astype(np.intp))
        d_values = np.array([float(D[int(i)]) for i in pick])
    else:
        d_values = np.array([float(D)])
    # the other axes at their first and last values (at most BOUNDARY_PILOT_OUTER points)
    swept = over_axes(given)
    ends = [sorted({0, axis_size(given[k]) - 1}) for k in swept]
    combos = list(itertools.product(*ends))[:BOUNDARY_PILOT_OUTER]
    points = [{k: float(given[k][i]) for k, i in zip(swept, combo)} for combo in combos]

    def timed(d, where, repeat=1):
        best = math.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = run_boundary(plan.at(d, **where))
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
        picks = [np.unique(np.linspace(0, axis_size(given[a]) - 1,
                                       min(k, axis_size(given[a]))).round().astype(np.intp))
                 for a in swept]
        grid = {a: np.array([float(given[a][int(i)]) for i in pick])
                for a, pick in zip(swept, picks)}
        m = count(pick.size for pick in picks)
        if m > 1:
            t_outer, _ = timed(d_values[:1], grid, repeat=2)
            per_outer = t_outer / m
    res = run_boundary(plan.at(d_values, **points[0]))
    est.pilot_points = n * len(points)
    est.seconds = one + (outer - 1) * per_outer + (est.points - outer) * per_point
    est.overhead_seconds = max(one - per_point, 0.0) + \
        (outer - 1) * max(per_outer - per_point, 0.0)
    est.rate = 1.0 / per_point if per_point > 0 else None
    if cold - one > COLD_SECONDS:
        est.compile_seconds = cold - one
    crit = np.abs(np.asarray(res["sigma1_critical"].values, dtype=float)).ravel()
    crit = crit[np.isfinite(crit) & (crit > 0)]
    lo, hi = plan.sigma1_range
    rtol = plan.rtol
    if crit.size:
        # halves first: hi - lo overflows for a range like (-1e308, 1e308)
        half_width = max(0.5 * float(hi) - 0.5 * float(lo), 1e-300)
        steps = 1.0 + math.log2(half_width) - math.log2(rtol * float(np.median(crit)))
        est.notes.append(f"about {min(MAX_BISECTIONS, max(1, math.ceil(steps))) + 2} "
                         f"classifier calls per point (bisection to rtol {rtol:g})")
