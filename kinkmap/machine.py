"""The process and its machine, as kinkmap's bookkeeping needs them, in one home.

Whether a process is alive (:func:`pid_alive`) decides whether a lock or a temporary file
is stale; psutil answers it on every platform. :func:`signals_as_interrupts` turns a
termination signal into an exception, so that a write interrupted by one cleans up
after itself as it does on Ctrl-C. What big work may still take (:mod:`kinkmap.budget`)
is measured here: the memory this process may allocate (:func:`available_memory`,
within its cgroup's limit and its address-space rlimit), the free space of a disk
(:func:`disk_free`) and what a directory already holds on it (:func:`tree_bytes`).
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import signal
import threading

import psutil

__all__ = ["pid_alive", "Signalled", "signals_as_interrupts", "available_memory",
           "disk_free", "tree_bytes", "nearest_directory"]

# (limit, usage) files of the process's memory cgroup: v2, then v1
_CGROUP_MEMORY = (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                  ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                   "/sys/fs/cgroup/memory/memory.usage_in_bytes"))


def pid_alive(pid: int) -> bool:
    """Whether process `pid` of this machine is running (a zombie counts as dead).

    Parameters
    ----------
    pid : int

    Returns
    -------
    bool
        True for this process and for any process that exists and is not a zombie; when
        the answer cannot be had (no permission), True: kinkmap then keeps the file.
    """
    if pid == os.getpid():
        return True
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False
    except (psutil.AccessDenied, OSError):
        return True


class Signalled(KeyboardInterrupt):
    """A termination signal (SIGTERM, SIGHUP) turned into an exception by
    :func:`signals_as_interrupts`, so that every ``finally`` and ``except BaseException``
    on the way out runs: temporaries are removed, a checkpoint says what it kept."""

    def __init__(self, signum):
        self.signum = int(signum)
        self.signal_name = signal.Signals(signum).name
        super().__init__(self.signal_name)


_TERMINATING = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                     if hasattr(signal, name))


@contextlib.contextmanager
def signals_as_interrupts():
    """Within the block, SIGTERM and SIGHUP raise :class:`Signalled` (a
    KeyboardInterrupt) in the main thread instead of killing the process; the previous
    handlers come back after. Elsewhere than the main thread of the main interpreter it
    does nothing."""
    def handler(signum, frame):
        raise Signalled(signum)

    old = {}
    if threading.current_thread() is threading.main_thread():
        for signum in _TERMINATING:
            try:
                old[signum] = signal.signal(signum, handler)
            except (ValueError, OSError):      # not the main interpreter
                break
    try:
        yield
    finally:
        for signum, previous in old.items():
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)


# -- memory and disk ---------------------------------------------------------------------

def _cgroup_room() -> int | None:
    """Bytes the process's memory cgroup may still take (its limit less its usage), or
    None without a limit (``max``, v1's huge "no limit", or no cgroup files)."""
    for limit_file, usage_file in _CGROUP_MEMORY:
        try:
            with open(limit_file) as fh:
                text = fh.read().strip()
            if text == "max":
                continue
            limit = int(text)
            with open(usage_file) as fh:
                used = int(fh.read().strip())
        except (OSError, ValueError):
            continue
        if limit < (1 << 60):               # v1 reports "no limit" as a huge number
            return max(0, limit - used)
    return None


def _rlimit_room() -> int | None:
    """Address space the process may still map under its ``RLIMIT_AS`` (less what it
    maps now), or None without such a limit (or where the platform has none)."""
    limit = getattr(psutil, "RLIMIT_AS", None)
    if limit is None:                       # not Linux
        return None
    try:
        process = psutil.Process()
        soft, _ = process.rlimit(limit)
        if soft == psutil.RLIM_INFINITY:
            return None
        return max(0, soft - process.memory_info().vms)
    except (psutil.Error, OSError, ValueError):
        return None


def available_memory() -> int:
    """Bytes this process may still allocate.

    Returns
    -------
    int
        The least of the memory the system can give without swapping (psutil's
        ``virtual_memory().available``: the kernel's MemAvailable on Linux), the room
        left in the process's memory cgroup (v2 ``memory.max`` less ``memory.current``,
        or v1 ``memory.limit_in_bytes`` less ``memory.usage_in_bytes``) and the room left
        under its address-space rlimit (``RLIMIT_AS`` less the address space in use).
    """
    found = [int(psutil.virtual_memory().available)]
    for room in (_cgroup_room(), _rlimit_room()):
        if room is not None:
            found.append(int(room))
    return min(found)


def nearest_directory(path) -> pathlib.Path:
    """`path` made absolute if it is a directory, else its nearest existing parent."""
    p = pathlib.Path(os.path.abspath(os.fspath(path)))
    while not p.is_dir() and p != p.parent:
        p = p.parent
    return p


def disk_free(path) -> int | None:
    """Free bytes on the disk that holds `path` (or would, for a path not yet made:
    its nearest existing directory), by :func:`psutil.disk_usage`; None where there is
    no disk to measure (a pseudo file system such as /proc, of total size 0, or one that
    cannot be asked): the write itself then says what is wrong, naming the path."""
    try:
        usage = psutil.disk_usage(os.fspath(nearest_directory(path)))
    except OSError:
        return None
    return int(usage.free) if usage.total > 0 else None


def tree_bytes(path) -> int:
    """Bytes allocated on disk by the files under `path` (0 if it does not exist)."""
    total = 0
    stack = [path]
    while stack:
        p = stack.pop()
        try:
            with os.scandir(p) as it:
                for entry in it:
                    try:
                        if entry.is_dir(follow_symlinks=False):
                            stack.append(entry.path)
                        else:
                            st = entry.stat(follow_symlinks=False)
                            total += getattr(st, "st_blocks", 0) * 512 or st.st_size
                    except OSError:
                        continue
        except (FileNotFoundError, NotADirectoryError):
            continue
    return total
