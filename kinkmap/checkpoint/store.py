"""A checkpoint's zarr store: its arrays chunked as the sweep, the done flags, the sweep
record; creating it whole, writing and verifying a chunk, removing only a sweep's store.

The group attribute ``kinkmap_sweep`` records the sweep's fingerprint and chunk layout,
and the array ``kinkmap_done`` one int8 flag per chunk, set to 1 only after that chunk's
data is written: a chunk whose flag is 0 is computed again, whatever its data. The store
is created in a temporary directory, then renamed, so it exists complete or not at all.
Once a ``.zarr`` output is complete (:func:`kinkmap.io.mark_complete`) the flags are gone
and the record is in the child group ``kinkmap_sweep``; a repeated sweep finds it there
and makes the flags again, all set (:func:`reopen_store`), to check every chunk.
"""

from __future__ import annotations

import os
import pathlib
import shutil

import numpy as np

from ..io import (ZARR_COMPLETE, ZARR_DONE, ZARR_SWEEP, encode_cf, sweep_record,
                  temporary_path, zarr_encoding)
from .errors import CheckpointError

__all__ = ["CHECKPOINT_FORMAT", "open_arrays", "read_sweep_attrs", "create_store",
           "reopen_store", "write_chunk", "check_chunk", "compute_chunk", "remove_store"]

CHECKPOINT_FORMAT = 1
"""The version of the store's sweep record."""

def _zarr():
    import zarr
    return zarr


def open_arrays(store, variables, mode="r"):
    """{name: zarr.Array} of the data variables and the done flags of `store`."""
    zarr = _zarr()
    # a chunk equal to the fill value is data too: written, so that a missing one shows
    return {v: zarr.open_array(os.fspath(store), path=v, mode=mode)
            .with_config({"write_empty_chunks": True}) for v in [*variables, ZARR_DONE]}


def read_sweep_attrs(store: pathlib.Path):
    """The ``kinkmap_sweep`` record of the store (None: no store, or not yet created),
    with ``complete``: whether the store is marked complete."""
    if not (store / "zarr.json").exists():
        return None
    try:
        group = _zarr().open_group(os.fspath(store), mode="r", use_consolidated=False)
        attrs = dict(group.attrs)
        record = sweep_record(group)
    except Exception as exc:               # noqa: BLE001 - any failure: unreadable
        raise CheckpointError(
            f"the checkpoint store {str(store)!r} is unreadable ({type(exc).__name__}: "
            f"{exc}); discard the checkpoint: delete the directory or run again with "
            "fresh=True (kinkmap sweep --fresh)") from exc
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


def create_store(store: pathlib.Path, template, plan, layout, record):
    """A new store at `store`: coordinates, empty data arrays chunked as `layout`, the
    done flags (all 0) and the sweep record, created in a temporary directory and
    renamed into place, so that a store either exists whole or not at all."""
    zarr = _zarr()
    from zarr.codecs import Crc32cCodec

    tmp = pathlib.Path(temporary_path(store))
    try:
        chunks = dict(zip(plan.dims, layout.chunk))
        lazy = encode_cf(template.chunk(chunks) if chunks else template)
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


def reopen_store(store: pathlib.Path, n: int):
    """The done flags of the complete store `store` made again, all set, if
    :func:`kinkmap.io.mark_complete` deleted them: a repeated sweep checks every chunk
    and recomputes only an unreadable one; marking the store complete again deletes
    them again."""
    zarr = _zarr()
    from zarr.codecs import Crc32cCodec

    group = zarr.open_group(os.fspath(store), mode="r+", use_consolidated=False)
    if ZARR_DONE in group:
        return
    done = group.create_array(ZARR_DONE, shape=(n,), chunks=(1,), dtype="int8",
                              fill_value=0, compressors=[Crc32cCodec()],
                              dimension_names=["kinkmap_chunk"])
    done[...] = 1


def _chunk_key_exists(arr, coords) -> bool:
    from zarr.core.sync import sync
    key = arr.metadata.encode_chunk_key(coords)
    return sync(arr.store_path.store.exists(f"{arr.path}/{key}"))


def write_chunk(arrays, layout, index, data, variables):
    """The block's values into its region of every variable, then its done flag: a
    chunk is marked done only once all its data is in the store."""
    sl = layout.slices(index)
    for v in variables:
        arrays[v][sl] = np.asarray(data[v])
    arrays[ZARR_DONE][index] = 1


def check_chunk(arrays, layout, index, dtypes):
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


def compute_chunk(plan, arrays, layout, index, variables, report, base, total):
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
    write_chunk(arrays, layout, index, data, variables)


def remove_store(store: pathlib.Path, *, foreign: bool = False):
    """Delete a kinkmap sweep's zarr store, refusing anything else: a store another
    program wrote only if `foreign` (the user asked to replace the output), never a
    directory that is not a zarr store."""
    if not store.exists():
        return
    if not (store / "zarr.json").exists():
        raise CheckpointError(f"{str(store)!r} is not a zarr store; not deleting it")
    try:
        ours = foreign or read_sweep_attrs(store) is not None
    except CheckpointError:                # a damaged sweep store: removed when asked
        ours = True
    if not ours:
        raise CheckpointError(f"{str(store)!r} is a zarr store not written by a kinkmap "
                              "sweep; kinkmap does not delete it: move it or choose another "
                              "output name")
    shutil.rmtree(store)
