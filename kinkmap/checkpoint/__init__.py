"""Checkpointed sweeps: a grid computed chunk by chunk into a zarr store, resumable.

:func:`sweep_to_file` runs :func:`kinkmap.sweep` on a grid split into rectangular
chunks along its outer dimensions and writes every finished chunk into a zarr store
(:mod:`kinkmap.io`'s map format: blosc-zstd, a crc32c checksum per chunk) whose chunks are the
sweep's. For a netCDF output the store is the checkpoint, beside the output::

    MAP.nc.partial/
        lock           held (flock) by the one process writing MAP.nc
        store.zarr/    the map's arrays, the done flags, the sweep record

and the netCDF file is written from it at the end; for a ``.zarr`` output the store
*is* the output, and ``MAP.zarr.partial/`` holds only the lock. In the store, the
group attribute ``kinkmap_sweep`` records the sweep's fingerprint and chunk layout, and
the array ``kinkmap_done`` one int8 flag per chunk, set to 1 only after that chunk's
data is written: a chunk whose flag is 0 is computed again, whatever its data. The store
is created whole (in a temporary directory, then renamed), so it exists complete or not
at all. With ``scheduler=`` the chunks are computed and written by the workers of a dask
cluster (:mod:`kinkmap.cluster`), each into its own region, with the same flags.

Killed at any moment (SIGINT, SIGTERM, SIGKILL, power loss), the same call run again
reads the done flags, verifies those chunks (present, checksum right), computes only the
others, writes the netCDF map with :func:`kinkmap.save_map` (atomic: the output path
never holds a partial file) and removes the checkpoint directory; a ``.zarr`` output
gets the attribute ``kinkmap_complete`` last, without which :func:`kinkmap.open_map`
refuses it. Every point is computed by the same kernels as an eager
:func:`kinkmap.sweep`, whose per-point results do not depend on the other points of the
batch, so the map's values are bitwise those of an uninterrupted eager sweep.

A checkpoint is tied to its sweep by a fingerprint: sha256 of a canonical JSON of the
coordinate values (the sha256 of the bytes of every float64 axis, hashed in place a block
of :data:`kinkmap.io.HASH_BLOCK` values at a time, so that it costs no copy of the axis), methods,
method options (defaults filled in), outputs, salt model and the kinkmap, numba and
numpy versions. A checkpoint with another fingerprint is refused
(:class:`CheckpointError`), never mixed in; ``fresh=True`` (the CLI's ``--fresh``)
discards it.

Before anything is made or written, :func:`sweep_to_file` estimates the sweep
(:func:`kinkmap.budget.estimate_sweep`: its points, peak memory, and the disk of the store
and the map, uncompressed, or as a pilot's values compress when that bound does not fit)
and refuses what does not fit (:class:`kinkmap.budget.BudgetError`). The store's chunks
are compressed like every zarr map (blosc, bit shuffle and zstd, :func:`kinkmap.io.
zarr_encoding`): 15.4 bytes per point on the default scene's (sigma1, D) grid, whose
variables hold 78 bytes per point uncompressed.

The package, one concept per module: :mod:`~kinkmap.checkpoint.output` (the plan checked
against its budget, what is at the output), :mod:`~kinkmap.checkpoint.fingerprint`,
:mod:`~kinkmap.checkpoint.store` (the zarr store, its chunks and done flags),
:mod:`~kinkmap.checkpoint.lock`, :mod:`~kinkmap.checkpoint.local` (the run,
:func:`sweep_to_file`), :mod:`~kinkmap.checkpoint.remote` (the chunks on a dask cluster),
:mod:`~kinkmap.checkpoint.assemble` (the map from the store). The chunk layout and the
checkpoint's paths are the checkpointed route's (:mod:`kinkmap.routes`).
"""

from __future__ import annotations

from ..routes import (DEFAULT_CHUNK_POINTS, MIN_DEFAULT_CHUNK_POINTS, STORE, SUFFIX,
                      ChunkLayout, checkpoint_dir, chunk_shape, default_chunk_points,
                      store_path)
from .assemble import ChunkGone, assemble_map, load_var
from .errors import CheckpointError, CheckpointWarning, SweepInterrupted
from .fingerprint import fingerprint_parts
from .local import sweep_to_file
from .lock import LOCK
from .output import check_sweep_output
from .store import CHECKPOINT_FORMAT, check_chunk, open_arrays, read_sweep_attrs

__all__ = ["sweep_to_file", "checkpoint_dir", "store_path", "CheckpointError", "CheckpointWarning",
           "SweepInterrupted", "DEFAULT_CHUNK_POINTS", "CHECKPOINT_FORMAT",
           "check_sweep_output"]

# the private names of kinkmap <= 0.1, which tests and older scripts use
_default_chunk_points = default_chunk_points
_chunk_shape = chunk_shape
_Layout = ChunkLayout
_fingerprint_parts = fingerprint_parts
_open_arrays = open_arrays
_read_sweep_attrs = read_sweep_attrs
_check_chunk = check_chunk
_load_var = load_var
