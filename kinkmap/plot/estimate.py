"""What drawing a map takes in memory, found from its coordinates before it is read
(:func:`estimate_map_plot`)."""

from __future__ import annotations

import math

from ..estimate import PLOT_BYTES_PER_CELL, Estimate
from .. import machine
from .lookup import get_variable
from .slices import check_facet, select_2d


def estimate_map_plot(ds, var: str = "regime", *, x=None, y=None, sel=None, facet=None,
                      loaded: int = 0, source=None) -> Estimate:
    """What drawing variable `var` of a map takes in memory, found before it is read.

    The slice a figure draws (x by y, by the facet's panels) is found from the map's
    coordinates alone (:func:`select_2d`, which reads nothing of a lazy map
    such as ``open_map(path, chunks={})``); counted are the variable's values over it (and
    a float64 copy), :data:`kinkmap.budget.PLOT_BYTES_PER_CELL` per cell drawn, and `loaded` bytes (the
    map read whole first: :func:`kinkmap.budget.map_bytes`).

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map, lazy or in memory.
    var, x, y, sel, facet
        As for :func:`kinkmap.plot.phase_diagram` / :func:`kinkmap.plot.map_plot`.
    loaded : int
        Bytes read before the slice is taken (0: only the slice is read).
    source : str, optional
        The map's file, for the message.

    Returns
    -------
    Estimate
        ``unit="cell"``; not checked.

    Raises
    ------
    ValueError
        For a selection, facet or variable the figure would refuse.
    """
    if facet is not None:
        check_facet(ds, facet)
    sliced, _ = select_2d(ds, x=x, y=y, sel=sel, facet=facet)
    da = get_variable(sliced, var)
    shape = {str(d): int(n) for d, n in zip(da.dims, da.shape)}
    cells = math.prod(shape.values())
    parts = {}
    if loaded:
        parts["the map read whole"] = int(loaded)
    parts["its slice"] = cells * (da.dtype.itemsize + 8)
    parts["drawing"] = cells * PLOT_BYTES_PER_CELL
    name = f" of {source}" if source else ""
    est = Estimate(what=f"figure of {da.name}{name}",
                   route="the map read whole" if loaded else "the slice read",
                   points=cells, shape=shape, bytes_per_point=da.dtype.itemsize,
                   memory_parts=parts, memory_available=machine.available_memory(), unit="cell")
    if est.memory_short:
        further = [d for d in ds.dims if d not in shape]
        est.tips.append("a smaller slice: " + ", ".join(
            ([f"--sel on {' or '.join(map(str, further))} (sel=)"] if further else [])
            + ([f"no --facet {facet} (facet=)"] if facet else [])
            + [f"a thinned map (ds.isel({next(iter(shape), 'D')}=slice(None, None, 10)))"]))
    return est
