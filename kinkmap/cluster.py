"""Dask clusters for checkpointed sweeps: the ``scheduler=`` of
:func:`kinkmap.checkpoint.sweep_to_file` (the CLI's ``kinkmap sweep --scheduler``).

A scheduler is named by the address of a running ``dask scheduler``
(``"tcp://10.0.0.5:8786"``, ``"10.0.0.5:8786"``) or by ``"local:N"``: a
:class:`distributed.LocalCluster` of N worker processes of one thread each, started for
one sweep and closed after it. Each task runs numba's parallel kernels on as many threads
as its worker has dask threads (``--nthreads``), so the cores are not oversubscribed;
a scheduler with no workers is given up after :data:`WORKER_TIMEOUT` seconds. The chunks, their store and their done flags are :mod:`kinkmap.checkpoint`'s.
docs/cluster.md says how to start a cluster by hand or with dask-jobqueue.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import time

from . import checks

__all__ = ["check_scheduler", "connect", "LOCAL_PREFIX", "NoWorkersError", "WORKER_TIMEOUT"]

LOCAL_PREFIX = "local:"
#: seconds a sweep waits while its scheduler has no worker before it gives up
WORKER_TIMEOUT = 300.0
_ADDRESS = re.compile(r"^([a-z][a-z0-9+.-]*://)?[^\s:/]+(:\d+)?/?$|^[a-z][a-z0-9+.-]*://\S+$")


def max_local_workers() -> int:
    """The most worker processes ``local:N`` may start here: 4 per core (at least 4);
    more only share the cores and each holds its own interpreter and kernels."""
    return 4 * max(1, os.cpu_count() or 1)


def check_scheduler(scheduler) -> str | int:
    """Validate a scheduler name: the worker count of ``"local:N"``, else the address.

    Raises
    ------
    ValueError
        If `scheduler` is ``"local:N"`` with N not an int in [1, 4 per core], or not an
        address (``host:port`` or ``protocol://host:port``).
    KinkmapTypeError
        If `scheduler` is not a str.
    """
    checks.name("scheduler", scheduler)
    if scheduler.startswith(LOCAL_PREFIX):
        n = scheduler[len(LOCAL_PREFIX):]
        most = max_local_workers()
        if not n.isdigit() or not 1 <= int(n) <= most:
            raise ValueError(f"scheduler {scheduler!r}: 'local:N' needs N, the number of "
                             f"worker processes on this machine, an int in [1, {most}] "
                             f"(4 per core; e.g. 'local:2')")
        return int(n)
    if not _ADDRESS.match(scheduler):
        raise ValueError(f"scheduler {scheduler!r} is not a dask scheduler address "
                         "('tcp://host:8786', 'host:8786') nor 'local:N'")
    return scheduler


@contextlib.contextmanager
def connect(scheduler: str, *, timeout: float = 30.0):
    """A :class:`distributed.Client` of `scheduler` (see :func:`check_scheduler`),
    closed on exit together with the LocalCluster it started, if any.

    Raises
    ------
    OSError
        If no scheduler answers at the address within `timeout` seconds.
    """
    from distributed import Client, LocalCluster

    target = check_scheduler(scheduler)
    with contextlib.ExitStack() as stack:
        if isinstance(target, int):
            cluster = stack.enter_context(LocalCluster(
                n_workers=target, threads_per_worker=1, processes=True,
                dashboard_address=":0", silence_logs=logging.ERROR))   # a free port
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(target, timeout=timeout))
            except (OSError, TimeoutError) as exc:
                raise OSError(f"no dask scheduler answered at {target!r} within "
                              f"{timeout:g} s ({type(exc).__name__}: {exc}); start one "
                              "with 'dask scheduler' (docs/cluster.md)") from exc
        yield client


class NoWorkersError(TimeoutError):
    """The scheduler had no worker for longer than the worker time-out (an OSError)."""


def check_worker_timeout(worker_timeout) -> float:
    """Validate a worker time-out: a real number of seconds > 0 (``math.inf``: wait forever).

    Raises
    ------
    ValueError
        If `worker_timeout` is not > 0 (or is NaN).
    KinkmapTypeError
        If `worker_timeout` is not a real number.
    """
    value = checks.real("worker_timeout", worker_timeout, finite=False, unit="s")
    if not value > 0:
        raise ValueError(f"worker_timeout must be > 0 seconds (math.inf to wait forever), "
                         f"got {worker_timeout!r}")
    return float(value)


class WorkerWatch:
    """The workers of a client's scheduler, polled while a sweep runs.

    :meth:`poll` calls ``warn`` once for each worker that left (naming it) and ``note``
    when the scheduler has no worker; it raises :class:`NoWorkersError` once there has
    been none for `worker_timeout` seconds (wall clock).
    """

    def __init__(self, client, worker_timeout: float, note, warn):
        self.client, self.timeout, self.note, self.warn = client, worker_timeout, note, warn
        self.known: set[str] = set()
        self.empty_since: float | None = None

    def poll(self):
        now = set(self.client.nthreads())          # address -> threads, all workers
        for address in sorted(self.known - now):
            self.warn(f"dask worker {address} was lost; its chunks are run again on the "
                      "other workers")
        self.known = now
        if now:
            self.empty_since = None
            return
        address = self.client.scheduler.address
        if self.empty_since is None:
            self.empty_since = time.monotonic()
            self.note(f"waiting for dask workers: the scheduler {address} has none (giving "
                      f"up after {self.timeout:g} s; start them with 'dask worker {address}')")
        elif time.monotonic() - self.empty_since >= self.timeout:
            raise NoWorkersError(
                f"the dask scheduler {address} had no worker for {self.timeout:g} s; start "
                f"workers with 'dask worker {address}' (docs/cluster.md), or wait longer "
                "(worker_timeout)")
