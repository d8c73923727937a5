"""The lock of a checkpoint directory: one process writes one output at a time.

flock where the platform has it (released by the kernel when the holder dies, even by
SIGKILL); elsewhere an O_CREAT|O_EXCL file naming the holder's pid and host, taken over
when that pid is dead (:func:`kinkmap.machine.pid_alive`).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import json
import os
import pathlib
import secrets
import socket

from ..machine import pid_alive
from .errors import CheckpointError

try:                                    # POSIX advisory locks; absent on Windows
    import fcntl
except ImportError:                     # pragma: no cover - exercised by monkeypatching
    fcntl = None

__all__ = ["LOCK", "Lock"]

LOCK = "lock"
"""The lock file's name in the checkpoint directory."""

def _lock_owner(lock_path) -> dict:
    try:
        with open(lock_path) as fh:
            info = json.loads(fh.read() or "{}")
        return info if isinstance(info, dict) else {}
    except (OSError, ValueError):
        return {}


def _describe_owner(info) -> str:
    if not info:
        return "another process"
    return (f"process {info.get('pid', '?')} on {info.get('host', '?')} "
            f"(started {info.get('started', '?')})")


def _lock_record() -> bytes:
    return json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                       "started": _dt.datetime.now(_dt.timezone.utc)
                       .isoformat(timespec="seconds")}).encode()


class Lock:
    """Exclusive right to write one output. flock where available (released by the
    kernel when the holder dies, even by SIGKILL); elsewhere an O_CREAT|O_EXCL file
    with the holder's pid, taken over when that pid is dead."""

    def __init__(self, partial: pathlib.Path, output: pathlib.Path, warn):
        self.partial = partial
        self.output = output
        self.path = partial / LOCK
        self.fd = None
        self.mode = None
        self._warn = warn

    def _refuse(self, info):
        raise CheckpointError(
            f"another sweep is writing {str(self.output)!r}: {_describe_owner(info)} holds "
            f"the lock {str(self.path)!r}. Wait for it to finish or stop it (it can be "
            "resumed later); two sweeps must not write the same output at once")

    def acquire(self):
        for _ in range(20):
            self.partial.mkdir(exist_ok=True)
            if fcntl is not None and self._try_flock():
                return self
            if self.mode == "flock":       # lock file replaced or directory gone: retry
                continue
            if self._try_pidfile():
                return self
        raise CheckpointError(f"could not take the lock {str(self.path)!r} "
                              "(the checkpoint directory keeps disappearing)")

    def _try_flock(self) -> bool:
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except FileNotFoundError:          # the directory was just removed by its finisher
            self.mode = "flock"
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                self._refuse(_lock_owner(self.path))
            self.mode = None               # flock unsupported here (e.g. some NFS):
            with contextlib.suppress(OSError):   # fall back to the pid file
                if os.path.getsize(self.path) == 0:
                    os.remove(self.path)
            return False
        try:                               # the file we locked must still be the lock
            same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            self.mode = "flock"
            return False
        os.ftruncate(fd, 0)
        os.write(fd, _lock_record())
        os.fsync(fd)
        self.fd, self.mode = fd, "flock"
        return True

    def _try_pidfile(self) -> bool:
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            info = _lock_owner(self.path)
            pid = info.get("pid")
            same_host = info.get("host") == socket.gethostname()
            if isinstance(pid, int) and same_host and pid != os.getpid() \
                    and not pid_alive(pid):
                stale = self.path.with_name(f"{LOCK}.stale-{os.getpid()}-{secrets.token_hex(4)}")
                with contextlib.suppress(FileNotFoundError):
                    os.rename(self.path, stale)
                    os.remove(stale)
                    self._warn(f"took over the stale lock of dead process {pid}")
                return False               # retry the O_EXCL create
            if not info:                   # being written right now, or unreadable
                raise CheckpointError(
                    f"the lock {str(self.path)!r} exists but names no process; if no sweep "
                    f"is writing {str(self.output)!r}, delete the lock file")
            self._refuse(info)
        except FileNotFoundError:
            return False
        os.write(fd, _lock_record())
        os.fsync(fd)
        self.fd, self.mode = fd, "pidfile"
        return True

    def release(self, remove_file=False):
        if self.fd is None:
            return
        if remove_file or self.mode == "pidfile":
            with contextlib.suppress(FileNotFoundError):
                os.remove(self.path)
        os.close(self.fd)                  # drops the flock
        self.fd = None
