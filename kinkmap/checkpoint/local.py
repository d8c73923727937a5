"""A checkpointed sweep run: :func:`sweep_to_file`, chunk by chunk into a zarr store,
resumable, in this process or (``scheduler=``) on a dask cluster.
"""

from __future__ import annotations

import contextlib
import math
import os
import pathlib
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import checks
from ..cluster import check_scheduler, check_worker_timeout
from ..estimate import Estimate
from ..io import (canonical_digest, JOB_ATTR, ZARR_DONE, ZARR_SWEEP, is_zarr_path, map_job, mark_complete,
                  remove_stale_temporaries)
from ..machine import signals_as_interrupts
from ..progress import close_progress, progress_callback
from ..routes import ChunkLayout, checkpoint_dir, chunk_shape, default_chunk_points, store_path
from ..text import history_time
from .assemble import ChunkGone, assemble_map
from .errors import CheckpointError, CheckpointWarning, SweepInterrupted
from .fingerprint import fingerprint_parts, mismatch_message, plan_summary
from .lock import Lock
from .output import check_output_path, existing_output, prepare
from .remote import run_on_cluster
from .store import (CHECKPOINT_FORMAT, check_chunk, compute_chunk, create_store, open_arrays,
                    read_sweep_attrs, remove_store, reopen_store)

__all__ = ["sweep_to_file"]

_RETRIES = 3                            # assembly attempts when a chunk file goes bad


def sweep_to_file(sweep_kwargs, path, *, chunk_points: int | None = None,
                  progress: Callable[[int, int, str], Any] | bool | None = None,
                  quiet: bool = False,
                  fresh: bool = False, scheduler: str | None = None,
                  overwrite: bool = False,
                  estimate: Callable[[Estimate], Any] | None = None,
                  worker_timeout: float | None = None, chunks=None) -> pathlib.Path:
    """Run ``kinkmap.sweep(**sweep_kwargs)`` into the map file `path`, checkpointed.

    Finished chunks are kept in a zarr store (:func:`store_path`: ``path +
    ".partial/store.zarr"``, or `path` itself when it ends in ``.zarr``); a later call
    with the same `sweep_kwargs` and `path` resumes, computing only the chunks not done
    or unreadable there. A netCDF map is written atomically with
    :func:`kinkmap.save_map` and the checkpoint directory removed; a zarr map is marked
    complete. The values are bitwise those of the eager
    ``kinkmap.sweep(**sweep_kwargs)``; variables, coordinates and attributes are the
    same (the ``history`` attribute carries the time of writing).

    Parameters
    ----------
    sweep_kwargs : dict or SweepPlan
        Keyword arguments of :func:`kinkmap.sweep` (``D``, ``sigma1`` or ``eta``,
        ``salt``, ``c``, ``J``, ``r``, ``method``, ``outputs``, method options and swept
        salt parameters), without ``progress``. Validated, by building the sweep plan,
        before anything is written. A ``chunks`` entry (an int or a dict of dimension
        sizes, as for :func:`kinkmap.sweep`) sets the checkpoint's chunk sizes instead
        of `chunk_points`; it is not part of the fingerprint. Or the sweep's
        :class:`kinkmap.sweep.SweepPlan`, already made (:attr:`kinkmap.budget.Estimate.
        plan`): it is not made again, and the chunk sizes are `chunks`.
    path : str or os.PathLike
        The output: a netCDF file, or a zarr store if it ends in ``.zarr``. Its
        directory must exist. What is there already is this sweep's own (a store or
        checkpoint of the same fingerprint, resumed; a map with the same job key,
        :func:`kinkmap.io.map_job`, rewritten when the sweep completes) or is refused
        before anything is computed (:class:`kinkmap.io.OutputExistsError`, saying what
        is there) unless `overwrite`.
    chunk_points : int, optional
        Points per chunk (>= 1) when a checkpoint is started: C-order slabs, whole inner
        dimensions (D innermost). Default :data:`DEFAULT_CHUNK_POINTS`, less for a
        method that costs more per point than the exact one, in proportion
        (:meth:`kinkmap.solvers.Method.cost_per_point`: rk4's grows with its steps per
        point ``s_max/h``). A resumed checkpoint keeps the layout it was started with.
    progress : callable or bool, optional
        ``progress(done_points, total_points, message)``, called on start/resume, inside
        each chunk, after each chunk (message ``"computed chunk I (K/N chunks done)"``),
        while writing, and at the end (message ``"wrote PATH"``); or True for a
        ``tqdm.auto`` bar (:class:`kinkmap.progress.TqdmBar`: the widget in a notebook).
        Nothing is drawn otherwise.
    quiet : bool, default False
        Suppress the :class:`CheckpointWarning` s issued when something is repaired
        (an unreadable chunk recomputed, a stale lock or temporary file removed).
    fresh : bool, default False
        Discard an existing checkpoint for `path` (of any config) and start over. A
        finished map of another config is not a checkpoint: only `overwrite` replaces it.
    scheduler : str, optional
        Compute the chunks on a dask cluster instead of in this process: the address of
        a running ``dask scheduler`` (``"tcp://host:8786"``; its workers must reach the
        store's path), or ``"local:N"`` to start a :class:`distributed.LocalCluster` of
        N single-threaded worker processes for this call. A lost worker costs only the
        chunks it was computing, which dask runs again elsewhere.
    worker_timeout : float, optional
        Seconds a cluster sweep waits while its scheduler has no worker before raising
        :class:`kinkmap.cluster.NoWorkersError` (an OSError; the chunks done are kept).
        Default :data:`kinkmap.cluster.WORKER_TIMEOUT` (300); ``math.inf`` waits forever.
    overwrite : bool, default False
        Replace a map or file at `path` that another job wrote, and discard another
        config's checkpoint (a netCDF map is still replaced only once the new one is
        complete). A directory where the file goes, or a file where a store goes, is
        refused even so. Without it the check is made again before the finished map is
        renamed onto `path`: a file that appeared there meanwhile is refused
        (OutputExistsError), the chunks are kept, and a rerun with ``overwrite=True``
        resumes and replaces it.
    chunks : int or dict, optional
        The checkpoint's chunk sizes when `sweep_kwargs` is a plan (a dict gives them as
        its ``chunks`` entry).
    estimate : callable, optional
        ``estimate(kinkmap.budget.Estimate)``, called once before anything is written,
        with the sweep's points, peak memory (bytes), disk (bytes: the checkpoint store
        and the map, uncompressed unless that did not fit, then as measured on a pilot)
        and the free space (:func:`kinkmap.budget.estimate_sweep`).

    Returns
    -------
    pathlib.Path
        The absolute path of the written map.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) What is at `path` is not this sweep's and `overwrite` is false (see
        `path`); raised before anything is computed or written.
    ValueError
        Bad `sweep_kwargs` (the messages of :func:`kinkmap.sweep`), bad arguments, or an
        output path whose directory does not exist.
    kinkmap.budget.BudgetError
        (a ValueError) The sweep does not fit: its peak memory exceeds half the memory
        available, or what it writes exceeds 95 % of the free space on the output's disk
        (the message gives the numbers and what to change). Raised before the axes are
        made and before anything is written.
    CheckpointError
        (a ValueError) The checkpoint belongs to a different config, is damaged beyond
        repair, or another live process is writing `path`.
    SweepInterrupted
        (a KeyboardInterrupt) SIGINT or SIGTERM arrived; finished chunks are kept and the
        message says how to resume. The output path is untouched.
    OSError
        The files cannot be written.
    """
    progress = progress_callback("progress", progress)
    checks.callback("estimate", estimate)
    checks.flag("quiet", quiet)
    checks.flag("fresh", fresh)
    if chunk_points is not None and (isinstance(chunk_points, (bool, np.bool_))
                                     or not isinstance(chunk_points, (int, np.integer))
                                     or chunk_points < 1):
        raise ValueError(f"chunk_points must be an int >= 1 or None, got {chunk_points!r}")
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    if scheduler is not None:
        check_scheduler(scheduler)
    if worker_timeout is not None:
        check_worker_timeout(worker_timeout)
    given = os.fspath(path)
    path = pathlib.Path(os.path.abspath(given))
    check_output_path(path, given)
    # user errors, and work that does not fit (BudgetError), raise here, before any write
    plan, template, chunks = prepare(sweep_kwargs, chunks=chunks, output=path,
                                     chunk_points=chunk_points, scheduler=scheduler,
                                     estimate=estimate)
    if chunks is not None and chunk_points is not None:
        raise ValueError("give chunk_points or sweep_kwargs['chunks'] (per-dimension chunk "
                         "sizes), not both")
    layout_request = chunks if chunks is not None else chunk_points
    parts = fingerprint_parts(plan)
    fingerprint = canonical_digest(parts)
    template.attrs[JOB_ATTR] = map_job(template)   # written into the store and the map
    fresh = existing_output(path, given, template.attrs[JOB_ATTR], plan,
                            overwrite=overwrite, fresh=fresh, parameter="path",
                            how="overwrite=True")
    report = progress if progress is not None else (lambda done, tot, msg: None)

    def warn(message):
        if not quiet:
            warnings.warn(message, CheckpointWarning, stacklevel=3)

    partial = checkpoint_dir(path)
    state = {"done": 0, "n": 0}
    lock = Lock(partial, path, warn)
    try:
        with signals_as_interrupts():
            lock.acquire()
            try:
                _run(plan, template, parts, fingerprint, path, partial, layout_request,
                     fresh, report, warn, lock, state, sweep_kwargs, scheduler, overwrite,
                     worker_timeout)
            finally:
                # a .zarr output's checkpoint is the store itself: its lock directory goes
                lock.release(remove_file=is_zarr_path(path))
                if is_zarr_path(path):
                    with contextlib.suppress(OSError):
                        partial.rmdir()
    except KeyboardInterrupt as exc:
        name = getattr(exc, "signal_name", "SIGINT")
        if state.get("written"):
            raise SweepInterrupted(
                f"sweep to {str(path)!r} interrupted by {name} after the map was written: "
                f"{str(path)!r} is complete, but its checkpoint {str(partial)!r} was left "
                "behind; run the same command again (it computes nothing) or delete it",
                path=path, partial=partial, chunks_done=state["done"],
                chunks_total=state["n"], signal_name=name) from None
        saved = store_path(path) if is_zarr_path(path) else partial
        if saved.exists():
            how = (f"{state['done']} of {state['n']} chunks are saved in {str(saved)!r}; run "
                   "the same command again to resume (only the missing chunks are computed)")
        else:
            how = "nothing was saved yet; run the same command again to start over"
        raise SweepInterrupted(
            f"sweep to {str(path)!r} interrupted by {name}: {how}. {str(path)!r} was not "
            "written", path=path, partial=partial, chunks_done=state["done"],
            chunks_total=state["n"], signal_name=name) from None
    finally:
        close_progress(progress)
    return path


def _run(plan, template, parts, fingerprint, path, partial, layout_request, fresh, report,
         warn, lock, state, sweep_kwargs, scheduler, overwrite=False, worker_timeout=None):
    total = plan.size
    store = store_path(path)
    to_zarr = store == path
    # only what this sweep's own bookkeeping made is removed: the store (when it is a
    # kinkmap sweep's), kinkmap's temporaries of dead processes, nothing else in `partial`
    if not to_zarr:
        remove_stale_temporaries(store, what="temporary checkpoint store", warn=warn)
    remove_stale_temporaries(path, what="temporary map file", warn=warn)
    if fresh and store.exists():
        # a .zarr output's replacement was decided by the replace rule (existing_output);
        # a checkpoint's store is removed only if it is a kinkmap sweep's
        remove_store(store, foreign=to_zarr)
    dtypes = plan.dtypes()
    variables = {v: dtype.str for v, dtype in dtypes.items()}
    summary = plan_summary(plan)
    if store.exists() and not (store / "zarr.json").exists():
        raise CheckpointError(f"{str(store)!r} exists and is not a zarr store; "
                              "not touching it (delete it or choose another name)")
    record = read_sweep_attrs(store)
    if record is None and store.exists():
        raise CheckpointError(
            f"{str(store)!r} is a zarr store not written by a kinkmap sweep (no "
            f"{ZARR_SWEEP} record); kinkmap does not delete it: " +
            ("delete it or run again with overwrite=True (kinkmap sweep --force) to "
             "replace it" if to_zarr else "move it or choose another output name"))
    if record is not None and record.get("fingerprint") != fingerprint:
        raise CheckpointError(mismatch_message(store if to_zarr else partial, record,
                                               parts, summary))
    if record is None:
        if isinstance(layout_request, dict):
            chunk = [min(layout_request.get(d, n), n) for d, n in zip(plan.dims, plan.shape)]
        else:
            cp = layout_request if layout_request is not None else default_chunk_points(plan)
            chunk = chunk_shape(plan.shape, int(cp))
        layout = ChunkLayout(plan.shape, chunk)
        record = {
            "kinkmap_checkpoint": CHECKPOINT_FORMAT, "output": path.name,
            "fingerprint": fingerprint, "parts": parts, "summary": summary,
            "dims": list(plan.dims), "shape": list(layout.shape),
            "chunk_shape": list(layout.chunk), "chunks": layout.n, "total_points": total,
            "variables": variables,
            "created": history_time(),    # SOURCE_DATE_EPOCH if set: reproducible stores
        }
        create_store(store, template, plan, layout, record)
        resumed = False
    else:
        if record.get("shape") != list(plan.shape) or record.get("variables") != variables:
            raise CheckpointError(
                f"the checkpoint store {str(store)!r} does not match its fingerprint (shape "
                "or variables differ); discard it: delete the directory or run again with "
                "fresh=True (kinkmap sweep --fresh)")
        chunk = record.get("chunk_shape")
        if not (isinstance(chunk, list) and len(chunk) == len(plan.shape)
                and all(isinstance(c, int) and c >= 1 for c in chunk)):
            raise CheckpointError(
                f"the checkpoint store {str(store)!r} has a bad chunk_shape {chunk!r}; "
                "discard it: delete the directory or run again with fresh=True "
                "(kinkmap sweep --fresh)")
        layout = ChunkLayout(plan.shape, chunk)
        resumed = True
    state["n"] = layout.n
    try:
        if resumed and record.get("complete"):
            reopen_store(store, layout.n)          # a finished .zarr output: flags gone
        arrays = open_arrays(store, variables, mode="r+")
        if arrays[ZARR_DONE].shape != (layout.n,):
            raise ValueError(f"{ZARR_DONE} has shape {arrays[ZARR_DONE].shape}, expected "
                             f"({layout.n},)")
        flags = np.asarray(arrays[ZARR_DONE][...])
    except Exception as exc:              # noqa: BLE001 - a hand-edited or truncated store
        raise CheckpointError(
            f"the checkpoint store {str(store)!r} is damaged ({type(exc).__name__}: {exc}); "
            "discard it: delete the directory or run again with fresh=True "
            "(kinkmap sweep --fresh)") from exc

    done = set()
    if resumed:
        for index in np.flatnonzero(flags).tolist():
            reason = check_chunk(arrays, layout, index, dtypes)
            if reason is None:
                done.add(index)
            else:
                arrays[ZARR_DONE][index] = 0
                warn(f"chunk {index} of {str(store)!r} is unreadable ({reason}); "
                     "recomputing it")
    state["done"] = len(done)
    done_points = sum(layout.points(i) for i in done)
    if resumed:
        report(done_points, total, f"resuming from {store if to_zarr else partial}: "
                                   f"{len(done)} of {layout.n} chunks already done")
    else:
        report(0, total, f"starting {layout.n} chunks of up to "
                         f"{math.prod(layout.chunk)} points")

    counter = {"points": done_points}

    def finished(index):
        done.add(index)
        counter["points"] += layout.points(index)
        state["done"] = len(done)
        report(counter["points"], total,
               f"computed chunk {index} ({len(done)}/{layout.n} chunks done)")

    for attempt in range(_RETRIES):
        todo = [i for i in range(layout.n) if i not in done]
        if scheduler is not None and todo:
            run_on_cluster(scheduler, sweep_kwargs, fingerprint, store, layout, todo,
                           variables, finished, warn=warn, worker_timeout=worker_timeout,
                           note=lambda message: report(counter["points"], total, message))
        else:
            for index in todo:
                compute_chunk(plan, arrays, layout, index, variables, report,
                              counter["points"], total)
                finished(index)
        if to_zarr:
            mark_complete(store)
            break
        try:
            assemble_map(template, plan, layout, store, dtypes, path, total, report, overwrite)
            break
        except ChunkGone as gone:
            if attempt == _RETRIES - 1:
                raise CheckpointError(
                    f"chunk {gone.index} of {str(store)!r} keeps becoming unreadable "
                    f"({gone.reason}); check the disk") from None
            arrays[ZARR_DONE][gone.index] = 0
            warn(f"chunk {gone.index} became unreadable while writing the map "
                 f"({gone.reason}); recomputing it")
            done.discard(gone.index)
            counter["points"] -= layout.points(gone.index)
            state["done"] = len(done)
    state["written"] = True
    report(total, total, f"wrote {path}")
    # the map is in place: the checkpoint (for a .zarr output: only the lock) goes
    if not to_zarr:
        remove_store(store)
    lock.release(remove_file=True)
    with contextlib.suppress(OSError):     # a new writer may have just created a lock
        partial.rmdir()
