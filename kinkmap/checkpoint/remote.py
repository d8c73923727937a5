"""The chunks of a checkpointed sweep computed by the workers of a dask cluster
(``scheduler=``; :mod:`kinkmap.cluster` connects and watches the workers): a task per
chunk, each writing its own region of the store and its done flag.
"""

from __future__ import annotations

import secrets

from .. import cluster
from ..routes import ChunkLayout
from ..sweep import SweepPlan
from .store import compute_chunk, open_arrays

__all__ = ["run_on_cluster"]

def run_on_cluster(scheduler, sweep, fingerprint, store, layout, todo, variables,
                   finished, note=lambda message: None, warn=lambda message: None,
                   worker_timeout=None):
    """Chunks `todo` computed and written by the workers of `scheduler`, one task each;
    ``finished(index)`` as each completes. A task lost with its worker is run again by
    dask elsewhere; the done flags make a chunk written twice harmless (same values).
    `sweep` is the sweep's keyword arguments (each worker makes the plan once) or its
    plan (which goes with each task).

    ``note(message)`` gets the dashboard link, each worker's numba threads (once per
    worker) and a line when the scheduler has no worker; ``warn(message)`` one line per
    lost worker. With no worker for `worker_timeout` seconds (default
    :data:`kinkmap.cluster.WORKER_TIMEOUT`) it raises
    :class:`kinkmap.cluster.NoWorkersError`; the chunks done are kept."""
    from distributed import wait

    timeout = cluster.check_worker_timeout(
        cluster.WORKER_TIMEOUT if worker_timeout is None else worker_timeout)
    if isinstance(sweep, SweepPlan):
        source = {"plan": sweep}
    else:
        source = {"kwargs": {k: v for k, v in sweep.items() if k != "chunks"}}
    with cluster.connect(scheduler) as client:
        if client.dashboard_link:
            note(f"dask dashboard: {client.dashboard_link}")
        watch = cluster.WorkerWatch(client, timeout, note, warn)
        watch.poll()
        token = secrets.token_hex(4)
        futures = client.map(
            _chunk_task, todo, key=[f"kinkmap-chunk-{i}-{token}" for i in todo],
            store=str(store), fingerprint=fingerprint, shape=layout.shape,
            chunk=layout.chunk, variables=variables, pure=False, **source)
        seen = set()
        pending = set(futures)
        try:
            while pending:
                try:      # wake up every second to look at the workers
                    done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = ()
                for future in done:
                    index, worker, threads = future.result()
                    if worker not in seen:
                        seen.add(worker)
                        note(f"dask worker {worker}: {threads} numba thread"
                             f"{'s' if threads != 1 else ''} per chunk")
                    finished(index)
                watch.poll()
        finally:
            client.cancel(futures)


_WORKER_PLANS: dict[str, SweepPlan] = {}


def _chunk_task(index, *, store, fingerprint, shape, chunk, variables, kwargs=None,
                plan=None):
    """On a worker: compute chunk `index` of the sweep and write it into the store.

    Numba's parallel kernels share the worker's dask threads (``dask worker --nthreads``;
    1 for ``local:N``) with the chunks running beside this one: the threads divided by the
    chunks the worker is running, at least 1, never every core (N single-threaded workers
    on N cores would otherwise run N x N threads, and a worker of k threads running k
    chunks k x k). numba's thread count is per calling thread, so it is set for this task
    and restored after it.

    Returns
    -------
    tuple
        ``(index, worker address, numba threads the chunk was computed with)``.
    """
    import numba
    from distributed import get_worker

    if plan is None:
        plan = _WORKER_PLANS.get(fingerprint)
    if plan is None:                     # one plan per sweep and worker process
        plan = _WORKER_PLANS[fingerprint] = SweepPlan.from_kwargs(kwargs)
    layout = ChunkLayout(shape, chunk)
    arrays = open_arrays(store, variables, mode="r+")
    worker = get_worker()
    # numba refuses more threads than its pool (NUMBA_NUM_THREADS, the cores by default)
    running = max(1, int(getattr(worker.state, "executing_count", 1) or 1))
    threads = max(1, min(int(worker.state.nthreads) // running,
                         numba.config.NUMBA_NUM_THREADS))
    previous = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        used = numba.get_num_threads()
        compute_chunk(plan, arrays, layout, index, variables, lambda *a: None, 0, 1)
    finally:
        numba.set_num_threads(previous)
    return index, worker.address, used
