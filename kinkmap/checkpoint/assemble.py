"""The map assembled from a checkpoint's store: its chunks streamed by dask into
:func:`kinkmap.save_map`, one by one in order, so that the file's layout (and with
SOURCE_DATE_EPOCH its every byte) is the same each run; a chunk that went bad on the way
raises :class:`ChunkGone`, and the run computes it again.
"""

from __future__ import annotations

import os

import numpy as np

from ..io import save_map

__all__ = ["ChunkGone", "load_var", "assemble_map"]

class ChunkGone(Exception):
    def __init__(self, index, reason):
        super().__init__(f"chunk {index}: {reason}")
        self.index = index
        self.reason = reason


def load_var(store, index, var, sl, shape, dtype):
    """One variable of one chunk, read from the store (a dask task of the final write)."""
    import zarr

    try:
        a = np.asarray(zarr.open_array(os.fspath(store), path=var, mode="r")[sl])
    except Exception as exc:             # noqa: BLE001
        raise ChunkGone(index, f"{type(exc).__name__}: {exc}") from exc
    if a.shape != shape or a.dtype != dtype:
        raise ChunkGone(index, f"{var} has shape {a.shape} {a.dtype}, expected {shape} {dtype}")
    return a


def assemble_map(template, plan, layout, store, dtypes, path, total, report, overwrite):
    """The map from the store, streamed by dask into :func:`kinkmap.save_map`.

    Without `overwrite` the map replaces only what this job's key allows (nothing, or
    its own earlier map), as decided at the start; :func:`kinkmap.save_map` checks again
    just before its rename, so a file that appeared at `path` during a long sweep is
    refused, not replaced, and the finished chunks stay for a rerun with
    ``overwrite=True`` (``--force``)."""
    import dask
    import dask.array as da
    import xarray as xr

    variables = {}
    for v, dtype in dtypes.items():
        blocks = np.empty(layout.grid, dtype=object)
        for index in range(layout.n):
            shape = layout.block_shape(index)
            task = dask.delayed(load_var, pure=True)(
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
    except ChunkGone:
        raise
    except Exception as exc:
        cause = exc
        while cause is not None and not isinstance(cause, ChunkGone):
            cause = cause.__cause__ or cause.__context__
        if cause is not None:
            raise cause from None
        raise
