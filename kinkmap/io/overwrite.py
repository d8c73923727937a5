"""Never replacing what the user has: the check before any work, and the checked write.

The rule, for every file kinkmap writes (maps, boundaries, figures, CSV tables, scene
outputs): an existing output is replaced only if the caller asks (``overwrite=True``,
``--force``) or if it carries the key of the job about to write it (the same job's own
file, e.g. a rerun of the same script or command; :mod:`kinkmap.io.keys`). A file where a
directory (a zarr store) is meant, or a directory where a file is meant, is never
replaced. What is there is described in the refusal (:func:`describe_existing`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import Any

from .. import checks
from .atomic import replace_atomically
from .figures import KEYED_FIGURE_FORMATS, figure_job
from .formats import MAP_FORMATS, stored_format

KEYED_FORMATS = tuple(suffix.lstrip(".") for fmt in MAP_FORMATS.values()
                      for suffix in fmt.suffixes) + KEYED_FIGURE_FORMATS
"""Output formats that carry their job key (every map format, and the figures of
:data:`~kinkmap.io.figures.KEYED_FIGURE_FORMATS`), so that the same job may replace its
own file without being asked."""


class OutputExistsError(ValueError):
    """An output path already holds a file that this job did not write.

    Raised before any work starts; the message says what is there and how to replace it.
    """


OutputExistsError.__module__ = "kinkmap.io"  # its public name, in tracebacks and pickles


def file_job(path: str | os.PathLike) -> str | None:
    """The job key of the kinkmap output at `path`, or None.

    Read from a netCDF file's or zarr store's global attribute :data:`JOB_ATTR` (its
    format's :attr:`MapFormat.read_job`), a PNG file's text chunk of that name, or the
    ``"kinkmap_job=KEY"`` of a PDF's Keywords or an SVG's ``dc:identifier`` (see
    :func:`figure_metadata`); None for anything else (another program's file, a CSV, a
    damaged file), which only ``overwrite=True`` may replace.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    str or None
    """
    path = os.fspath(path)
    try:
        fmt = stored_format(path)
        if fmt is not None:
            value = fmt.read_job(path)
        elif os.path.isdir(path):
            return None
        else:
            return figure_job(path)
    except (OSError, ValueError, RuntimeError):  # unreadable: treat as not ours
        return None
    return value if isinstance(value, str) else None


def _size_text(size: int) -> str:
    return "1 byte" if size == 1 else f"{size:,} bytes"


def describe_existing(path: str | os.PathLike) -> str:
    """A short description of what is at `path` (which exists), for a refusal message.

    For a kinkmap map its dimensions, methods and scalar c, J, r; for a sweep store its
    state and config summary; for a boundary its dimensions; otherwise what kind of file
    or directory it is and its size.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    str
        E.g. ``"a kinkmap map over sigma1 2 x D 3 (methods exact, c = 0.01, J = 0, r = 1)
        of 38,850 bytes"``, ``"a file of 4 bytes"``, ``"a directory"``.
    """
    path = os.fspath(path)
    if os.path.islink(path) and not os.path.exists(path):
        return f"a broken symbolic link (to {os.readlink(path)})"
    if os.path.isdir(path):
        fmt = stored_format(path)
        return fmt.describe(path) if fmt is not None else "a directory"
    try:
        size = os.path.getsize(path)
        fmt = stored_format(path)               # reads the first bytes
    except OSError as exc:
        return f"a file kinkmap cannot read ({exc.strerror})"
    if size == 0:
        return "an empty file"
    if fmt is not None:
        summary = fmt.describe(path)
    elif file_job(path):
        summary = "a kinkmap figure"
    else:
        summary = "a file"
    return f"{summary} of {_size_text(size)}"


def check_replace(path: str | os.PathLike, *, overwrite: bool = False,
                  job: str | None = None, parameter: str = "path",
                  how: str = "overwrite=True") -> None:
    """Refuse to replace an existing output unless asked to or it is this job's own.

    Call it before any work starts. Nothing happens if `path` does not exist, if
    `overwrite` is true, or if the output there carries the same job key `job` (see
    :func:`job_key` and :func:`file_job`): a job may replace what it wrote before, e.g.
    ``kinkmap run`` its own ``results/``.

    Parameters
    ----------
    path : str or os.PathLike
        The output the caller is about to write.
    overwrite : bool, default False
        Replace whatever is there.
    job : str, optional
        The key of the job about to write `path`.
    parameter : str, default "path"
        How the caller names `path` in the message (``"-o"``, ``"path"``).
    how : str, default "overwrite=True"
        How the user asks for the replacement (the CLI passes ``"--force"``).

    Raises
    ------
    OutputExistsError
        If `path` exists and none of the above holds; the message names the path, what
        is there and `how`.
    kinkmap.checks.KinkmapTypeError
        (a TypeError) If `overwrite` is not a bool.
    """
    overwrite = checks.flag("overwrite", overwrite)   # the one type rule
    path = os.fspath(path)
    if overwrite or not os.path.lexists(path):
        return
    if job is not None and file_job(path) == job:
        return
    suffix = os.path.splitext(path.rstrip("/" + os.sep))[1].lower().lstrip(".")
    if suffix not in KEYED_FORMATS and not os.path.isdir(path):
        # not "this job did not write it": the file cannot say which job wrote it
        raise OutputExistsError(
            f"{parameter} {path}: {describe_existing(path)} is already there, and a "
            f"{'.' + suffix if suffix else 'suffix-less'} file cannot record which job "
            f"wrote it, so replacing one always needs {how} (or choose another name)")
    raise OutputExistsError(
        f"{parameter} {path}: {describe_existing(path)} is already there and this job did "
        f"not write it; pass {how} to replace it, or choose another name")


def special_file(path: str | os.PathLike) -> str | None:
    """What `path` is if it is neither a regular file nor a directory (following a
    symlink): ``"FIFO"``, ``"character device"``, ``"block device"`` or ``"socket"``;
    None otherwise (also for a missing path or a dangling symlink)."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, name in ((stat.S_ISFIFO, "FIFO"), (stat.S_ISCHR, "character device"),
                       (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket")):
        if test(mode):
            return name
    return None


def check_distinct(outputs: Mapping[str, Any]) -> None:
    """Refuse, before any work, two outputs of one job that fall on the same path.

    Parameters
    ----------
    outputs : mapping of str to path or None
        ``{parameter as the user gave it (e.g. "-o", "--plot"): path}``; None entries are
        skipped. Paths are compared after resolving ``.``, ``..`` and symlinks of their
        directories, and by device and inode where both exist (hard links, a case-folding
        file system).

    Raises
    ------
    OutputExistsError
        Naming both parameters and the path.
    """
    seen: dict[str, tuple[str, str]] = {}
    for parameter, path in outputs.items():
        if path is None:
            continue
        path = os.fspath(path)
        real = os.path.join(os.path.realpath(os.path.dirname(os.path.abspath(path))),
                            os.path.basename(path.rstrip("/" + os.sep)))
        for other, (other_path, other_real) in seen.items():
            same = real == other_real
            if not same and os.path.exists(real) and os.path.exists(other_real):
                same = os.path.samefile(real, other_real)
            if same:
                raise OutputExistsError(
                    f"{parameter} {path} and {other} {other_path} are the same path: one "
                    "job's two outputs would overwrite each other; give different names")
        seen[parameter] = (path, real)


def check_output(path: str | os.PathLike, *, directory: bool = False,
                 overwrite: bool = False, job: str | None = None, parameter: str = "path",
                 how: str = "overwrite=True") -> None:
    """Check an output path before any work: :func:`check_replace`, and the right kind.

    On top of :func:`check_replace`'s rule, refused whatever `overwrite` says: a
    directory where a file is meant, a file (or a directory that is not a zarr store)
    where a zarr store is meant, and a path below a file. A missing directory is not an
    error here (the CLI creates it; :func:`save_map` refuses it).

    Parameters
    ----------
    path : str or os.PathLike
        The output about to be written.
    directory : bool, default False
        Whether the output is a zarr store (a directory) rather than a file.
    overwrite, job, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        If something is in the way (see above); the message names `path` and what is
        there.
    kinkmap.checks.KinkmapTypeError
        (a TypeError) If `overwrite` is not a bool.
    """
    overwrite = checks.flag("overwrite", overwrite)   # the one type rule
    path = os.fspath(path)
    if not path or path.endswith(("/", os.sep)) and not directory:
        raise OutputExistsError(f"{parameter} {path!r}: give a file name, not a directory")
    ancestor = os.path.dirname(path.rstrip("/" + os.sep))
    while ancestor and not os.path.lexists(ancestor):
        parent = os.path.dirname(ancestor)
        if parent == ancestor:
            break
        ancestor = parent
    if ancestor and os.path.lexists(ancestor) and not os.path.isdir(ancestor):
        raise OutputExistsError(f"{parameter} {path}: {ancestor} is a file, not a directory")
    if not os.path.lexists(path):
        return
    kind = special_file(path)
    if kind:
        # never opened: reading a FIFO for its job key would wait for a writer
        raise OutputExistsError(
            f"{parameter} {path}: a {kind} is there; kinkmap writes only regular files "
            "and zarr directories and does not replace it, even when asked: choose "
            "another name")
    store = os.path.isdir(path) and stored_format(path) is not None
    if directory and not os.path.isdir(path):
        raise OutputExistsError(
            f"{parameter} {path}: {describe_existing(path)} is there, where a zarr store (a "
            "directory) goes; kinkmap does not replace a file with a directory, even when "
            "asked: delete it or choose another name")
    if directory and not store:
        raise OutputExistsError(
            f"{parameter} {path}: a directory that is not a zarr store is there; kinkmap "
            "never deletes one, even when asked: delete it or choose another name")
    if not directory and os.path.isdir(path) and not store:
        raise OutputExistsError(f"{parameter} {path} is a directory; give a file name")
    check_replace(path, overwrite=overwrite, job=job, parameter=parameter, how=how)


def write_output(path: str | os.PathLike, write: Callable[[str], Any], *,
                 overwrite: bool = False, job: str | None = None, parameter: str = "path",
                 how: str = "overwrite=True") -> None:
    """:func:`check_output`, then ``write(tmp)`` through :func:`replace_atomically`.

    The check runs first (before `write` does any work) and again just before the
    temporary file is moved onto `path`, so that a file that appeared meanwhile is not
    replaced either. `write` should store `job` in the file (:data:`JOB_ATTR`, or
    :func:`figure_metadata` for a figure) so that the same job may replace it later.

    Parameters
    ----------
    path : str or os.PathLike
        The output file; its directory must exist.
    write : callable
        ``write(tmp)`` writes the whole file at the path `tmp`.
    overwrite, job, parameter, how
        As for :func:`check_replace`.

    Raises
    ------
    OutputExistsError
        See :func:`check_output`; nothing is written then.
    OSError
        If the file cannot be written (the temporary file is removed).
    """
    def check():
        check_output(path, overwrite=overwrite, job=job, parameter=parameter, how=how)
    check()
    replace_atomically(path, write, check=check)
