"""Dask-backed maps written chunk by chunk: the scheduler a write runs on, and its
progress reported as the fraction of tasks done.

dask is imported only when a Dataset to write is dask-backed.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import xarray as xr

_SYNCHRONOUS = ("synchronous", "sync", "single-threaded")


def distributed_active() -> bool:
    """Whether dask's current scheduler is a ``distributed`` client."""
    try:
        from distributed import Client
    except ImportError:
        return False
    import dask.base

    return isinstance(getattr(dask.base.get_scheduler(), "__self__", None), Client)


@functools.cache
def _progress_class():
    """The dask local-scheduler callback class, made once dask is imported."""
    from dask.callbacks import Callback

    class Progress(Callback):
        """dask local-scheduler callback reporting the fraction of tasks finished."""

        def __init__(self, report: Callable[[float], Any]):
            super().__init__()
            self._report = report

        def _posttask(self, key, result, dsk, state, worker_id) -> None:
            done = len(state["finished"])
            todo = sum(len(state[k]) for k in ("ready", "waiting", "running"))
            self._report(done / max(done + todo, 1))

    return Progress


def write_streamed(ds: xr.Dataset, write: Callable[..., Any], report: Callable[[float], Any],
                   in_order: Callable[[], Any] | None = None) -> None:
    """Run ``write()`` (an xarray ``to_netcdf``/``to_zarr`` of `ds`) on the right scheduler.

    Eager `ds`: at once. Under a ``distributed`` client: ``write(compute=False)`` computed
    by its workers (which must see the target's directory). Otherwise on dask's threads,
    whatever the global scheduler (a "processes" scheduler cannot share an HDF5 handle),
    reporting the fraction of tasks done, unless the caller asked for the synchronous
    scheduler and `in_order` is given: then ``in_order()`` (chunks in a fixed order: the
    same file layout every run).
    """
    if all(var.chunks is None for var in ds.variables.values()):  # nothing dask-backed
        write()
        return
    import dask

    if distributed_active():
        # xarray sees the distributed scheduler: the workers reopen the file one at a
        # time under a distributed lock and write their chunks
        write(compute=False).compute()
    elif in_order is not None and dask.config.get("scheduler", None) in _SYNCHRONOUS:
        in_order()
    else:
        # xarray picks its lock from the scheduler active at the call
        with dask.config.set(scheduler="threads"), _progress_class()(report):
            write(compute=False).compute()
