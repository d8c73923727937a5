"""Atomic replacement: a file or a directory written whole at a temporary name beside its
path, made durable (fsync), then renamed onto the path, so that the path holds the old
content or the complete new one, never a partial one.

The temporary names are :func:`kinkmap.io.temporary.temporary_path`'s; a killed process's
are removed first. Whether a path may be replaced at all is decided elsewhere
(:func:`kinkmap.io.overwrite.write_output`, the checked write); these functions decide
nothing by themselves.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from typing import Any

from .temporary import remove_stale_temporaries, temporary_path


def replace_atomically(path: str | os.PathLike, write: Callable[[str], Any], *,
                       check: Callable[[], Any] | None = None) -> None:
    """``write(tmp)`` a file at a temporary name beside `path`, fsync it, os.replace it
    onto `path`; on any failure (KeyboardInterrupt included) the temporary file is removed
    and `path` is left as it was. The temporary name is ``.{name}.tmp-{pid}-{hex}``.

    ``check()``, if given, runs just before the replacement; if it raises (e.g.
    :func:`check_output` finding a file that appeared meanwhile), nothing is replaced.
    It decides nothing by itself: use :func:`write_output` for a checked write."""
    directory = os.path.dirname(os.fspath(path))
    remove_stale_temporaries(path)
    tmp = temporary_path(path)
    try:
        write(tmp)
        with open(tmp, "r+b") as f:  # r+ because Windows refuses fsync on read-only
            os.fsync(f.fileno())
        if check is not None:
            check()
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise
    _fsync_directory(directory)


def replace_directory(path: str | os.PathLike, write: Callable[[str], Any], *,
                      check: Callable[[], Any] | None = None) -> None:
    """:func:`replace_atomically` for a directory (a zarr store).

    ``write(tmp)`` fills a temporary directory ``.{name}.tmp-{pid}-{hex}`` beside `path`;
    its files are fsynced and it is renamed onto `path`. An existing kinkmap zarr store at
    `path` is first renamed aside and deleted after: `path` holds the old store, nothing
    for an instant, or the complete new one, never a partial one. On any failure the
    temporary directory is removed. ``check()``, if given, runs just before the rename
    (see :func:`replace_atomically`).

    Raises
    ------
    ValueError
        If `path` exists and is not a zarr store (a file, or a directory without
        ``zarr.json``): it is never deleted.
    """
    import shutil

    path = os.fspath(path)
    if os.path.lexists(path) and not (os.path.isdir(path) and
                                      os.path.exists(os.path.join(path, "zarr.json"))):
        raise ValueError(f"{path!r} exists and is not a zarr store; not replacing it "
                         "(delete it or choose another name)")
    directory = os.path.dirname(path)
    remove_stale_temporaries(path)
    tmp = temporary_path(path)
    old = temporary_path(path, "old")
    try:
        write(tmp)
        _fsync_tree(tmp)
        if check is not None:
            check()
        if os.path.exists(path):
            os.rename(path, old)
        os.rename(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if os.path.exists(old) and not os.path.exists(path):
            os.rename(old, path)
        raise
    _fsync_directory(directory or ".")
    shutil.rmtree(old, ignore_errors=True)


def _fsync_tree(root: str) -> None:
    for directory, _, files in os.walk(root):
        for name in files:
            with open(os.path.join(directory, name), "r+b") as f:
                os.fsync(f.fileno())
        _fsync_directory(directory)


def _fsync_directory(directory: str) -> None:
    """Make the rename durable on POSIX; a no-op where directories cannot be opened."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
