"""Before any work: the sweep's plan checked against its budget, and what is at its output.

:func:`prepare` validates the sweep's keyword arguments as :func:`kinkmap.sweep` does and
refuses what does not fit (:class:`kinkmap.budget.BudgetError`) before the axes are made.
:func:`check_sweep_output` refuses an output that holds what this sweep may not replace
(another config's map, a file kinkmap did not write) before anything is computed; the
sweep's own store or checkpoint is resumed, its own map rewritten.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Mapping

from ..io import (canonical_digest, OutputExistsError, check_output, check_replace, describe_existing,
                  file_job, is_zarr_path, map_job, parse_temporary)
from ..routes import STORE, SUFFIX, checked_plan, checkpoint_dir, store_path
from ..parameters import DIM_ORDER
from ..sweep import SweepPlan
from .errors import CheckpointError
from .fingerprint import differences, fingerprint_parts, plan_summary
from .lock import LOCK
from .store import read_sweep_attrs

__all__ = ["prepare", "check_output_path", "existing_output", "check_sweep_output"]

_SWEEP_ONLY = {"progress": "pass progress= to sweep_to_file itself"}


def prepare(sweep_kwargs, *, chunks=None, estimate=None, **estimate_args):
    """Validate `sweep_kwargs` as :func:`kinkmap.sweep` would, and refuse what does not
    fit: (plan, template, chunks).

    `sweep_kwargs` is a dict of :func:`kinkmap.sweep` keyword arguments (its ``chunks``
    entry the checkpoint's chunk sizes) or the sweep's :class:`kinkmap.sweep.SweepPlan`,
    already made (its chunk sizes then `chunks`): a plan is not made again. The estimate of
    a checkpointed sweep (:func:`kinkmap.routes.checked_plan` with `estimate_args`: the
    output, chunk_points, scheduler) is checked before the plan makes the axes
    (:class:`kinkmap.budget.BudgetError`), and passed to ``estimate(est)`` if given. The
    template is the lazy Dataset of ``sweep(**sweep_kwargs, chunks={})``: its coords and
    attributes are those of the eager sweep; nothing is computed. ``chunks`` is the
    normalised chunk sizes (per dimension) or None.
    """
    estimate_args.setdefault("route", "cluster" if estimate_args.get("scheduler")
                             else "checkpointed")
    if isinstance(sweep_kwargs, SweepPlan):
        return _checked(sweep_kwargs, chunks, estimate, estimate_args)
    if not isinstance(sweep_kwargs, Mapping):
        raise ValueError(f"sweep_kwargs must be a dict of kinkmap.sweep keyword arguments, "
                         f"got {type(sweep_kwargs).__name__}")
    kwargs = dict(sweep_kwargs)
    if chunks is not None and "chunks" in kwargs:
        raise ValueError("give the chunk sizes as sweep_kwargs['chunks'] or chunks=, not both")
    chunks = kwargs.pop("chunks", chunks)
    for key, why in _SWEEP_ONLY.items():
        if key in kwargs:
            raise ValueError(f"sweep_kwargs must not contain {key!r}: {why}")
    for key in kwargs:
        if not isinstance(key, str):
            raise ValueError(f"sweep_kwargs keys must be str, got {key!r}")
    if "D" not in kwargs:
        raise ValueError("sweep_kwargs lacks 'D' (the initial curvature(s) kappa(0))")
    return _checked(kwargs, chunks, estimate, estimate_args)


def _checked(sweep, chunks, estimate, estimate_args):
    """:func:`prepare` of checked keyword arguments or a plan."""
    plan, est = checked_plan(sweep, plan_type=SweepPlan, axes=DIM_ORDER, chunks=chunks,
                             **estimate_args)
    if estimate is not None:
        estimate(est)
    template = plan.template()
    if chunks is not None:
        chunks = plan.normalise_chunks(chunks)
    return plan, template, chunks


def check_output_path(path: pathlib.Path, given: str, parameter: str = "path", *,
                      parent: bool = True):
    """Refuse an output path that can never be a sweep's, whatever is asked: its
    directory missing (if `parent`), a directory (not a .zarr store) where the file goes,
    a file where the checkpoint directory goes, a name ending in the checkpoint suffix."""
    if parent and not path.parent.is_dir():
        raise ValueError(f"{parameter} {given}: the output directory {str(path.parent)!r} "
                         "does not exist")
    if path.is_dir() and not is_zarr_path(path):
        raise OutputExistsError(f"{parameter} {given} is a directory; give a file name")
    if path.name.endswith(SUFFIX):
        raise ValueError(f"{parameter} {given}: the name ends in {SUFFIX!r}, the suffix of "
                         "checkpoint directories; choose another name")
    partial = checkpoint_dir(path)
    if os.path.lexists(partial) and not partial.is_dir():
        raise OutputExistsError(
            f"{parameter} {given}: {given}{SUFFIX} is a file, where the sweep keeps its "
            "checkpoint directory; kinkmap does not replace it, even when asked: delete it "
            "or choose another name")
    foreign = sorted(p.name for p in partial.iterdir() if not _checkpoint_entry(p.name)) \
        if partial.is_dir() else []
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5
                                          else "")
        raise OutputExistsError(
            f"{parameter} {given}: {given}{SUFFIX}, the directory where the sweep keeps its "
            f"checkpoint, holds files kinkmap did not make ({shown}); kinkmap never deletes "
            "them, even when asked: move them or choose another output name")


def _checkpoint_entry(name: str) -> bool:
    """Whether `name` is one a checkpoint directory's bookkeeping makes: the lock, a lock
    being taken over, the store and its temporaries."""
    parsed = parse_temporary(name)
    return (name in (LOCK, STORE) or name.startswith(f"{LOCK}.stale-")
            or (parsed is not None and parsed[0] == STORE))


def existing_output(path: pathlib.Path, given: str, job: str, plan, *,
                    overwrite: bool, fresh: bool, parameter: str, how: str) -> bool:
    """Decide, before any work, about what is at the output `path` and its checkpoint.

    The sweep's own output (a store or checkpoint with the fingerprint of `plan`, or a
    map carrying the job key `job`) is continued or rewritten; a map or file of anything
    else is refused
    (:class:`kinkmap.io.OutputExistsError`, naming `given`, what is there and `how`)
    unless `overwrite`. Another config's unfinished checkpoint is left to the run
    (:func:`kinkmap.checkpoint.sweep_to_file`), which refuses it, unless `fresh` or
    `overwrite` discards it.

    Returns
    -------
    bool
        Whether the existing store or checkpoint must be discarded (start fresh).
    """
    parts = fingerprint_parts(plan)
    fingerprint = canonical_digest(parts)
    if is_zarr_path(path):
        check_output(given, directory=True, overwrite=True, parameter=parameter, how=how)
        if not path.exists():
            return fresh
        try:
            record = read_sweep_attrs(path)
        except CheckpointError:
            if overwrite:
                return True
            raise
        if record is not None and record.get("fingerprint") == fingerprint:
            return fresh                       # this sweep's own store: resume or rewrite
        if record is not None and not record["complete"]:
            return fresh or overwrite          # another config's unfinished sweep
        if record is not None and not overwrite and file_job(path) != job:
            raise OutputExistsError(
                f"{parameter} {given}: {describe_existing(given)} is already there, of another "
                f"config: {differences(record, parts, plan_summary(plan), 'there')}; pass "
                f"{how} to replace it, or choose another name")
        # a finished map of another config, or one written by save_map / kinkmap convert
        check_replace(given, overwrite=overwrite, job=job, parameter=parameter, how=how)
        return True
    check_output(given, overwrite=overwrite, job=job, parameter=parameter, how=how)
    if overwrite and not fresh:
        try:
            record = read_sweep_attrs(store_path(path))
        except CheckpointError:
            return True                        # an unreadable checkpoint: --force drops it
        return record is not None and record.get("fingerprint") != fingerprint
    return fresh


def check_sweep_output(sweep_kwargs, path, *, overwrite: bool = False,
                       fresh: bool = False, parameter: str = "path",
                       how: str = "overwrite=True", chunks=None) -> str:
    """Check the output of ``sweep_to_file(sweep_kwargs, path)`` before any work.

    :func:`sweep_to_file` does this itself; a caller with more outputs (the CLI's
    ``--plot``) calls it first, to refuse before anything is computed, naming the path
    as the user gave it (`parameter`, e.g. ``"-o"``) and how to replace it (`how`, e.g.
    ``"--force"``).

    Parameters
    ----------
    sweep_kwargs : dict or SweepPlan
        As for :func:`sweep_to_file` (validated here); a plan is not made again.
    path : str or os.PathLike
        The output.
    overwrite, fresh, chunks
        As for :func:`sweep_to_file`.
    parameter, how : str
        As for :func:`kinkmap.io.check_replace`.

    Returns
    -------
    str
        The map's job key (:func:`kinkmap.io.map_job`), which the written map carries.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) If `path` holds a map of another sweep or a file not written by
        kinkmap (the message says what is there) and `overwrite` is false; or whatever
        `overwrite` says, if a directory is where the map file goes or a file where a
        zarr store or the checkpoint directory goes.
    ValueError
        Bad `sweep_kwargs`, or a name ending in ``.partial`` (a missing output directory
        is not an error here: the caller creates it).
    CheckpointError
        If an existing store at `path` cannot be read and `overwrite` is false.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    given = os.fspath(path)
    absolute = pathlib.Path(os.path.abspath(given))
    check_output_path(absolute, given, parameter, parent=False)   # the CLI creates it
    plan, template, _ = prepare(sweep_kwargs, chunks=chunks)
    job = map_job(template)
    existing_output(absolute, given, job, plan, overwrite=overwrite, fresh=fresh,
                    parameter=parameter, how=how)
    return job
