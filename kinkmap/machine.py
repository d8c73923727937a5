"""The process and its machine, as kinkmap's bookkeeping needs them, in one home.

Whether a process is alive (:func:`pid_alive`) decides whether a lock or a temporary file
is stale; psutil answers it on every platform. :func:`signals_as_interrupts` turns a
termination signal into an exception, so that a write interrupted by one cleans up
after itself as it does on Ctrl-C.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

import psutil

__all__ = ["pid_alive", "Signalled", "signals_as_interrupts"]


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
