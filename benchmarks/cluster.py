"""Sweeps into zarr stores: eager vs checkpointed vs a dask LocalCluster of 1 and 2 workers.

    python benchmarks/cluster.py [--quick] [--out DIR]

Writes cluster.json and cluster.md to results/ (results/quick/ with --quick). The same
sweep (the exact method's default outputs on a (sigma1, D) grid of 1e7 points; 1e5 with
--quick) is run, each mode in a fresh child process so that its peak memory is its own:

* ``eager``: ``kinkmap.sweep`` then ``save_map`` to netCDF (and the sweep alone);
* ``checkpoint-nc``: ``sweep_to_file(kwargs, MAP.nc)`` (zarr checkpoint, netCDF at the end);
* ``checkpoint-zarr``: ``sweep_to_file(kwargs, MAP.zarr)``;
* ``cluster-1``, ``cluster-2``: ``sweep_to_file(kwargs, MAP.zarr, scheduler=ADDRESS)`` on a
  LocalCluster of 1 and 2 single-threaded worker processes started (and warmed on a
  tiny sweep) before the clock starts; the cluster's start-up is reported apart;

with the points per second, the overhead per chunk against the eager sweep + write,
the peak resident memory (ru_maxrss) of the client and of each worker, and the disk
size of the checkpoint store against the final file. Then the cold-cluster cost: a
small sweep on a new LocalCluster of 2 workers whose numba cache (NUMBA_CACHE_DIR) is
empty, against the same on a new cluster with that cache filled.

Nothing here asserts; the numbers are for docs/cluster.md. The machine is shared: the
load average at start and end is recorded.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C       # noqa: E402

HERE = Path(__file__).resolve()
MODES = ("eager", "checkpoint-nc", "checkpoint-zarr", "cluster-1", "cluster-2")


def grid(points: int) -> dict:
    """A (sigma1, D) grid of about `points` points, D innermost (the seed's map axes)."""
    n_d = 4000 if points >= 10 ** 6 else 400
    n_s = max(1, points // n_d)
    return dict(D=np.linspace(-0.99, 0.99, n_d), sigma1=np.linspace(-0.5, 0.5, n_s), c=0.01)


def du(path: Path) -> int:
    """Bytes of a file or of every file under a directory."""
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def maxrss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # Linux: kB


def _workers_maxrss(client) -> list[float]:
    return sorted(client.run(maxrss_mb).values())


def run_one(mode: str, points: int, workdir: Path) -> dict:
    """One mode in this (fresh) process; returns its timings and sizes."""
    import logging

    import kinkmap
    from kinkmap.checkpoint import sweep_to_file

    kwargs = grid(points)
    size = int(np.prod([np.size(v) for v in kwargs.values()]))
    kinkmap.sweep(D=kwargs["D"][:8], sigma1=kwargs["sigma1"][:2], c=0.01)   # load kernels
    out: dict = {"mode": mode, "points": size}
    store_sizes = []

    def watch(done, total, message):
        if message.startswith("writing") and not store_sizes:
            store_sizes.append(du(workdir / "map.nc.partial"))

    if mode == "eager":
        t0 = time.perf_counter()
        ds = kinkmap.sweep(**kwargs)
        t1 = time.perf_counter()
        kinkmap.save_map(ds, workdir / "map.nc")
        t2 = time.perf_counter()
        out.update(seconds=t2 - t0, sweep_seconds=t1 - t0, file_bytes=du(workdir / "map.nc"))
    elif mode.startswith("checkpoint"):
        target = workdir / ("map.nc" if mode.endswith("nc") else "map.zarr")
        t0 = time.perf_counter()
        sweep_to_file(kwargs, target, progress=watch, quiet=True)
        out.update(seconds=time.perf_counter() - t0, file_bytes=du(target))
        if store_sizes:
            out["checkpoint_store_bytes"] = store_sizes[0]
    else:
        from distributed import Client, LocalCluster

        n = int(mode.split("-")[1])
        t0 = time.perf_counter()
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as client:
            small = dict(D=kwargs["D"][:64], sigma1=kwargs["sigma1"][:4], c=0.01)
            sweep_to_file(small, workdir / "warm.zarr", chunk_points=64,
                          scheduler=cluster.scheduler_address, quiet=True)
            out["cluster_start_seconds"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            sweep_to_file(kwargs, workdir / "map.zarr", scheduler=cluster.scheduler_address,
                          quiet=True)
            out["seconds"] = time.perf_counter() - t0
            out["workers_maxrss_mb"] = _workers_maxrss(client)
        out["file_bytes"] = du(workdir / "map.zarr")
    if mode == "checkpoint-zarr":          # the layout the checkpoint chose
        import zarr
        record = zarr.open_group(workdir / "map.zarr", mode="r").attrs["kinkmap_sweep"]
        out.update(chunks=record["chunks"], chunk_shape=record["chunk_shape"])
    out["client_maxrss_mb"] = maxrss_mb()
    return out


def cold_cluster(workdir: Path) -> dict:
    """A small sweep on a 2-worker LocalCluster with an empty, then a filled numba cache."""
    import logging

    from distributed import Client, LocalCluster

    from kinkmap.checkpoint import sweep_to_file

    cache = workdir / "numba-cache"
    kwargs = dict(D=np.linspace(-0.99, 0.99, 400), sigma1=np.linspace(-0.5, 0.5, 10),
                  c=0.01)
    out = {}
    for label in ("cold cache", "warm cache"):
        t0 = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR,
                          env={"NUMBA_CACHE_DIR": str(cache)}) as cluster, \
                Client(cluster):
            started = time.perf_counter()
            store = workdir / f"cold-{label.split()[0]}.zarr"
            sweep_to_file(kwargs, store, chunk_points=2000,
                          scheduler=cluster.scheduler_address, quiet=True)
            done = time.perf_counter()
        out[label] = {"cluster_start_seconds": started - t0,
                      "first_sweep_seconds": done - started}
    return out


def main(argv=None) -> int:
    parser = C.add_common_args(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    parser.add_argument("--one", choices=MODES + ("cold",), help=argparse.SUPPRESS)
    parser.add_argument("--points", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--workdir", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    points = args.points or (10 ** 5 if args.quick else 10 ** 7)
    if args.one:                                   # a child: one mode, JSON on stdout
        workdir = Path(args.workdir)
        result = cold_cluster(workdir) if args.one == "cold" else run_one(args.one, points,
                                                                         workdir)
        print(json.dumps(result))
        return 0

    info = C.machine_info()
    results = {}
    for mode in MODES + ("cold",):
        workdir = Path(tempfile.mkdtemp(prefix=f"kinkmap-cluster-{mode}-"))
        try:
            proc = subprocess.run([sys.executable, str(HERE), "--one", mode, "--points",
                                   str(points), "--workdir", str(workdir)],
                                  capture_output=True, text=True, check=True)
            results[mode] = json.loads(proc.stdout.strip().splitlines()[-1])
        finally:
            shutil.rmtree(workdir, ignore_errors=True)
        print(mode, results[mode], flush=True)
    info["load_average_at_end"] = os.getloadavg()

    kwargs = grid(points)
    shape = (kwargs["sigma1"].size, kwargs["D"].size)
    chunk, nchunks = results["checkpoint-zarr"]["chunk_shape"], results["checkpoint-zarr"]["chunks"]
    eager = results["eager"]["seconds"]
    rows = []
    for mode in MODES:
        r = results[mode]
        r["points_per_second"] = r["points"] / r["seconds"]
        r["overhead_vs_eager"] = r["seconds"] / eager - 1.0
        r["overhead_per_chunk_seconds"] = (r["seconds"] - eager) / nchunks
        rows.append(r)
    out = C.out_dir(args)
    C.write_json(out / "cluster.json", {"machine": info, "chunks": nchunks,
                                        "chunk_shape": chunk, "results": results})
    lines = ["# Sweeps into zarr stores: eager, checkpointed, LocalCluster", "",
             C.machine_md(info), "",
             f"Grid: exact method, default outputs, (sigma1, D) = {shape[0]} x {shape[1]} = "
             f"{rows[0]['points']:,} points; {nchunks} chunks of {chunk[0]} x {chunk[1]} "
             "(the checkpoint's default, ~2^20 points). Each mode in a fresh process. "
             f"Eager sweep alone: {results['eager']['sweep_seconds']:.1f} s.", "",
             "| mode | wall s | points/s | vs eager + write | overhead per chunk s | "
             "client peak MB | worker peak MB | file MB |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        workers = ", ".join(f"{x:.0f}" for x in r.get("workers_maxrss_mb", [])) or "-"
        lines.append(f"| {r['mode']} | {r['seconds']:.1f} | {r['points_per_second']:.3g} | "
                     f"{100 * r['overhead_vs_eager']:+.1f} % | "
                     f"{r['overhead_per_chunk_seconds']:+.3f} | {r['client_maxrss_mb']:.0f} | "
                     f"{workers} | {r['file_bytes'] / 2 ** 20:.1f} |")
    ck = results["checkpoint-nc"]
    if "checkpoint_store_bytes" in ck:
        lines += ["", f"Checkpoint store (zarr, blosc-zstd) when complete: "
                      f"{ck['checkpoint_store_bytes'] / 2 ** 20:.1f} MB; final netCDF file "
                      f"{ck['file_bytes'] / 2 ** 20:.1f} MB "
                      f"(ratio {ck['checkpoint_store_bytes'] / ck['file_bytes']:.2f})."]
    cold = results["cold"]
    lines += ["", "Cluster start-up (2 workers) and a 4,000-point sweep, numba cache empty vs "
                  "filled (NUMBA_CACHE_DIR shared by the workers):", ""]
    for label, c in cold.items():
        lines.append(f"- {label}: cluster start {c['cluster_start_seconds']:.1f} s, first "
                     f"sweep {c['first_sweep_seconds']:.1f} s")
    for n in (1, 2):
        r = results[f"cluster-{n}"]
        lines.append(f"- LocalCluster of {n} started and warmed in "
                     f"{r['cluster_start_seconds']:.1f} s (not in the table's wall time)")
    (out / "cluster.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
