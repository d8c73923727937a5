"""What tracing a kink boundary will take, before it starts: its points, memory and disk.

:func:`kinkmap.boundary` checks :func:`estimate_boundary` of its plan
(:class:`kinkmap.boundary_plan.BoundaryPlan`) before anything of the result's size is made
(a :class:`kinkmap.estimate.BudgetError` if it does not fit); the boundary is traced in
slabs of :data:`SLAB` D values, whose kernel scratch is counted here. The pilot
(``pilot=True``: the boundary traced at a few D values, for the expected time) needs the
tracer itself and is :func:`kinkmap.budget.estimate_boundary`'s.
"""

from __future__ import annotations

import numbers
import os
import pathlib

import numpy as np

from . import machine
from .boundary_along import SLAB
from .boundary_plan import BoundaryPlan
from .estimate import AXIS_BYTES, Estimate, count
from .grids import LazyAxis, axis_size
from .parameters import DIM_ORDER

__all__ = ["estimate_boundary", "over_axes", "is_swept", "SLAB"]

_CSV_BYTES_PER_ROW = 256       # a boundary row of text: seven reprs and two reason names
_BOUNDARY_VARIABLE_BYTES = 4 * 8 + 2 * 1 + 8     # sigma1/eta criticals, reasons, stderr


def is_swept(value) -> bool:
    """Whether a boundary or sweep parameter is an axis (a 1-D array, list or LazyAxis)."""
    if isinstance(value, LazyAxis):
        return True
    if value is None or isinstance(value, (numbers.Number, str)):
        return False
    return np.ndim(value) == 1


def over_axes(boundary_kwargs) -> list[str]:
    """The parameters of `boundary_kwargs` (the arguments of :func:`kinkmap.boundary`
    besides D, or a plan's ``given``) given as axes: c, J, r or a salt model's
    parameters, swept."""
    return [k for k, v in boundary_kwargs.items()
            if k != "D" and k in DIM_ORDER and is_swept(v)]


def estimate_boundary(D, *, output=None, **boundary_kwargs) -> Estimate:
    """What :func:`kinkmap.boundary` will take: points, memory, disk.

    Parameters
    ----------
    D : BoundaryPlan, or float, array or LazyAxis
        The boundary's plan; or the initial curvatures, the plan then built from
        `boundary_kwargs` (nothing of the axes' size is made).
    output : path, optional
        A ``.nc`` or ``.csv`` file the boundary is written to (its disk is counted).
    **boundary_kwargs
        Without a plan, the other arguments of :func:`kinkmap.boundary` (``c``, ``J``,
        ``r`` and salt parameters may be arrays or LazyAxis: the "over" axes).

    Returns
    -------
    Estimate
        ``what="boundary"``; not checked (:meth:`Estimate.check`).
    """
    plan = BoundaryPlan.of(D, boundary_kwargs)
    D = plan.D
    n_d = axis_size(D)
    over = {k: axis_size(plan.given[k]) for k in over_axes(plan.given)}
    shape = {**over, **({"D": n_d} if is_swept(D) else {})}
    points = count([*over.values(), n_d])
    per_point = _BOUNDARY_VARIABLE_BYTES + plan.along.variable_bytes
    axes_bytes = AXIS_BYTES * (n_d + sum(over.values()))
    parts = {"results": points * per_point, "axes": axes_bytes,
             "kernel scratch": min(n_d, SLAB) * 64}
    est = Estimate(what="boundary", route="boundary", points=points, shape=shape,
                   bytes_per_point=per_point, memory_parts=parts,
                   memory_available=machine.available_memory(), axes_bytes=axes_bytes)
    if output is not None:
        path = pathlib.Path(os.path.abspath(os.fspath(output)))
        if path.suffix.lower() == ".csv":
            est.disk = {"table": n_d * _CSV_BYTES_PER_ROW}
        else:
            est.disk = {"file": points * per_point + 8 * (n_d + sum(over.values())) + (1 << 16)}
            parts["write"] = points * per_point
        est.disk_uncompressed = int(sum(est.disk.values()))
        est.disk_path = str(machine.nearest_directory(path.parent))
        est.disk_free = machine.disk_free(path.parent)
    return est
