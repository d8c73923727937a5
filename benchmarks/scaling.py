"""Scaling of kinkmap sweeps: grid size, threads, peak memory, start-up.

    python benchmarks/scaling.py [--quick] [--out DIR]

Writes scaling.csv, scaling.md and scaling.json to results/ (results/quick/ with --quick):

* points per second against grid size (1e2 ... 1e7 points of the seed's (sigma1, D)
  map) for the exact method (default outputs, and kink-only), EBM and RK4;
* the same at 1 and 2 numba threads (numba.set_num_threads);
* peak memory (ru_maxrss of a child process) of a 1e8-point chunked (dask) sweep
  written to netCDF with save_map;
* wall time of ``kinkmap run --out TMPDIR`` from a cold numba cache (fresh
  NUMBA_CACHE_DIR) and warm, and of ``import kinkmap`` + the first call of each
  method (the kernels' compile time).
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import math
import os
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
_, MAP_C, MAP_J, MAP_R, MAP_SIGMA = C.FAMILIES[0]
MEMORY_LIMIT_MB = 1.5 * 1024
CLI_TIMEOUT = 600


def grid(npoints):
    """A near-square (sigma1, D) grid of the seed's family with about npoints points."""
    nD = max(2, int(round(math.sqrt(npoints))))
    nS = max(1, int(round(npoints / nD)))
    D = np.linspace(0.01, 0.99, nD) / MAP_R
    S = np.linspace(MAP_SIGMA[0], MAP_SIGMA[1], nS)
    return D, S


# ------------------------------------------------------------------ child processes
def child_chunked(npoints, path, outputs, chunk_points):
    """Run in a child: a chunked sweep written by save_map; prints a JSON line."""
    import resource

    import kinkmap
    D, S = grid(npoints)
    rows_per_chunk = max(1, chunk_points // D.size)
    t0 = time.perf_counter()
    ds = kinkmap.sweep(D=D, sigma1=S, c=MAP_C, J=MAP_J, r=MAP_R, method="exact",
                       outputs=outputs, chunks={"sigma1": rows_per_chunk})
    kinkmap.save_map(ds, path)
    dt = time.perf_counter() - t0
    print(json.dumps({"points": int(D.size * S.size), "seconds": dt,
                      "self_maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                      "file_bytes": os.path.getsize(path), "chunk_points": rows_per_chunk * D.size,
                      "chunks": int(math.ceil(S.size / rows_per_chunk))}), flush=True)


def child_startup():
    """Run in a child: import kinkmap and time the first call of each method."""
    t0 = time.perf_counter()
    import kinkmap
    out = {"import_s": time.perf_counter() - t0}
    D = np.linspace(0.05, 0.95, 64)
    for name, fn in (
            ("exact sweep", lambda: kinkmap.sweep(D=D, sigma1=[0.0, 0.05], c=0.01)),
            ("exact kink-only sweep", lambda: kinkmap.sweep(D=D, sigma1=[0.0, 0.05], c=0.01,
                                                            outputs=["kink"])),
            ("rk4 sweep", lambda: kinkmap.sweep(D=D, sigma1=[0.0, 0.05], c=0.01, method="rk4")),
            ("ebm sweep", lambda: kinkmap.sweep(D=D, sigma1=[0.0, 0.05], c=0.01, method="ebm")),
            ("orbit exact", lambda: kinkmap.orbit(0.8, 1e-5, c=0.01)),
            ("boundary", lambda: kinkmap.boundary(D[:4], c=0.01)),
            ("trajectory exact", lambda: kinkmap.trajectory(0.8, 1e-5, c=0.01, num=101))):
        t1 = time.perf_counter()
        try:
            fn()
            out[name] = time.perf_counter() - t1
        except Exception as exc:       # noqa: BLE001 - reported, not fatal
            out[name] = f"failed: {type(exc).__name__}: {exc}"
    out["total_s"] = time.perf_counter() - t0
    print(json.dumps(out), flush=True)


_WRAPPER = (
    "import json, resource, subprocess, sys, time\n"
    "t = time.perf_counter()\n"
    "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "dt = time.perf_counter() - t\n"
    "print(json.dumps({'rc': p.returncode, 'wall_s': dt, "
    "'children_maxrss_kb': resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, "
    "'stdout': p.stdout[-4000:], 'stderr': p.stderr[-4000:]}))\n")


def run_measured(cmd, env=None, timeout=CLI_TIMEOUT):
    """Run cmd under a fresh wrapper process whose only child is cmd, so that its
    RUSAGE_CHILDREN ru_maxrss is cmd's own peak RSS. Returns the wrapper's dict."""
    try:
        p = subprocess.run([sys.executable, "-c", _WRAPPER, *cmd], capture_output=True,
                           text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"rc": None, "wall_s": timeout, "children_maxrss_kb": math.nan,
                "stdout": "", "stderr": f"timed out after {timeout} s"}
    try:
        return json.loads(p.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        return {"rc": p.returncode, "wall_s": math.nan, "children_maxrss_kb": math.nan,
                "stdout": p.stdout[-2000:], "stderr": p.stderr[-2000:]}


def last_json(text):
    for line in reversed(text.strip().splitlines()):
        try:
            return json.loads(line)
        except json.JSONDecodeError:
            continue
    return {}


# ------------------------------------------------------------------ main
def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--child-chunked", nargs=4, metavar=("N", "PATH", "OUTPUTS", "CHUNK"),
                    help=argparse.SUPPRESS)
    ap.add_argument("--child-startup", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child_chunked:
        n, path, outputs, chunk = args.child_chunked
        child_chunked(int(float(n)), path, outputs.split(","), int(float(chunk)))
        return
    if args.child_startup:
        child_startup()
        return

    import numba

    import kinkmap
    out = C.out_dir(args)
    quick = args.quick
    t_start = time.perf_counter()

    def log(msg):
        print(f"[scaling {time.perf_counter() - t_start:6.1f}s] {msg}", flush=True)

    info = C.machine_info()
    rows = []
    max_threads = numba.config.NUMBA_NUM_THREADS

    # ---- points per second against grid size
    sizes = [1e2, 1e3, 1e4, 1e5] if quick else [1e2, 1e3, 1e4, 1e5, 1e6, 1e7]
    cases = [("exact", "default outputs", {}, None),
             ("exact", "default outputs, rtol 1e-10", {"rtol": 1e-10}, None),
             ("exact", "kink only", {"outputs": ["kink"]}, None),
             ("ebm", "regime, omega", {"outputs": ["regime", "omega"]}, None),
             ("rk4", "default outputs (controlled)", {}, 1e4 if quick else 1e5),
             ("rk4", "default outputs (h=0.05)", {"h": 0.05}, 1e4 if quick else 1e5)]
    log(f"grid-size scaling at {numba.get_num_threads()} threads:")
    for size in sizes:
        D, S = grid(size)
        npts = D.size * S.size
        for method, label, kw, cap in cases:
            if cap is not None and size > cap:
                continue
            # warm-up on a 1e4-point grid: same kernels, compiled or loaded, at little cost
            Dw, Sw = grid(min(size, 1e4))
            tm, _ = C.time_warm(lambda: kinkmap.sweep(D=D, sigma1=S, c=MAP_C, J=MAP_J, r=MAP_R,
                                                      method=method, **kw), repeats=5,
                                warm=lambda: kinkmap.sweep(D=Dw, sigma1=Sw, c=MAP_C, J=MAP_J,
                                                           r=MAP_R, method=method, **kw))
            rows.append({"study": "grid size", "method": method, "outputs": label,
                         "grid_points": npts, "threads": numba.get_num_threads(),
                         "seconds_median": tm.median, "seconds_best": tm.best,
                         "points_per_second": npts / tm.median, "first_call_s": tm.first,
                         "repeats": tm.repeats, "peak_rss_MB": math.nan, "note": ""})
            log(f"  {method:>5s} {label:>24s} {npts:>10,d} points: {npts / tm.median:14,.0f} pts/s")

    # ---- threads
    size = 1e5 if quick else 1e6
    D, S = grid(size)
    npts = D.size * S.size
    log(f"threads (1 .. {max_threads}) at {npts:,} points:")
    thread_rows = {}
    for threads in sorted({1, min(2, max_threads), max_threads}):
        numba.set_num_threads(threads)
        for method, label, kw, cap in cases:
            n_here = npts
            Dh, Sh = D, S
            if cap is not None and size > cap:
                Dh, Sh = grid(cap)
                n_here = Dh.size * Sh.size
            Dw, Sw = grid(1e4)
            tm, _ = C.time_warm(lambda: kinkmap.sweep(D=Dh, sigma1=Sh, c=MAP_C, J=MAP_J, r=MAP_R,
                                                      method=method, **kw), repeats=5,
                                warm=lambda: kinkmap.sweep(D=Dw, sigma1=Sw, c=MAP_C, J=MAP_J,
                                                           r=MAP_R, method=method, **kw))
            row = {"study": "threads", "method": method, "outputs": label, "grid_points": n_here,
                   "threads": threads, "seconds_median": tm.median, "seconds_best": tm.best,
                   "points_per_second": n_here / tm.median, "first_call_s": tm.first,
                   "repeats": tm.repeats, "peak_rss_MB": math.nan, "note": ""}
            rows.append(row)
            thread_rows[(method, label, threads)] = row
            log(f"  {threads} thread(s) {method:>5s} {label:>24s}: {n_here / tm.median:14,.0f} pts/s")
    numba.set_num_threads(max_threads)
    for (method, label, threads), row in thread_rows.items():
        one = thread_rows.get((method, label, 1))
        if one and threads > 1:
            row["note"] = f"speed-up over 1 thread: {row['points_per_second'] / one['points_per_second']:.2f}x"

    # ---- chunked sweeps to netCDF (peak memory of the child)
    tmp = Path(tempfile.mkdtemp(prefix="kinkmap_bench_"))
    mem = {}
    try:
        big = 1e6 if quick else 1e8
        chunk = 1e5 if quick else 1e6
        plans = [(big, "regime,kink", chunk, "peak memory (1e8 target)")]
        plans += [(1e5 if quick else 1e7, outs, chunk, "dask output cost")
                  for outs in ("regime", "regime,kink")]
        for n, outs, ch, study in plans:
            path = tmp / f"map_{int(n)}_{outs.replace(',', '_')}.nc"
            log(f"chunked sweep of {n:.0e} points, outputs [{outs}], {ch:.0e}-point chunks, to netCDF ...")
            res = run_measured([sys.executable, str(HERE), "--child-chunked", str(n), str(path),
                                outs, str(ch)], timeout=1800)
            child = last_json(res.get("stdout", ""))
            peak_mb = res.get("children_maxrss_kb", math.nan) / 1024
            ok = res.get("rc") == 0 and child
            note = (f"{child.get('chunks')} chunks of {child.get('chunk_points'):,} points; "
                    f"file {child.get('file_bytes', 0) / 2**20:.1f} MiB; child's own "
                    f"ru_maxrss {child.get('self_maxrss_kb', math.nan) / 1024:.0f} MB"
                    if ok else f"FAILED rc={res.get('rc')}: {res.get('stderr', '')[-600:]}")
            row = {"study": study, "method": "exact", "outputs": outs.replace(",", ", "),
                   "grid_points": child.get("points", int(n)), "threads": "dask threads",
                   "seconds_median": child.get("seconds", math.nan), "seconds_best": math.nan,
                   "points_per_second": (child["points"] / child["seconds"]) if ok else math.nan,
                   "first_call_s": math.nan, "repeats": 1, "peak_rss_MB": peak_mb, "note": note}
            rows.append(row)
            mem[f"{n:.0e} {outs}"] = {**row, "wall_s": res.get("wall_s")}
            log(f"  peak RSS {peak_mb:,.0f} MB, {row['seconds_median']:.1f} s, "
                f"{row['points_per_second']:,.0f} pts/s; {note[:200]}")
            path.unlink(missing_ok=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    # ---- start-up: import + first calls, and kinkmap run, cold and warm cache
    startup = {}
    cache = Path(tempfile.mkdtemp(prefix="kinkmap_numba_cache_"))
    try:
        # --quick: no cold start (it recompiles everything); warm = the existing cache
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)} if not quick else None
        for state in (("cold", "warm") if not quick else ("warm",)):
            res = run_measured([sys.executable, str(HERE), "--child-startup"], env=env)
            child = last_json(res.get("stdout", ""))
            startup[f"first calls {state}"] = {"wall_s": res.get("wall_s"), **child,
                                               "rc": res.get("rc")}
            rows.append({"study": "start-up", "method": "all",
                         "outputs": f"import kinkmap + first call of each method, {state} cache",
                         "grid_points": math.nan, "threads": max_threads,
                         "seconds_median": res.get("wall_s"), "seconds_best": math.nan,
                         "points_per_second": math.nan, "first_call_s": math.nan, "repeats": 1,
                         "peak_rss_MB": res.get("children_maxrss_kb", math.nan) / 1024,
                         "note": "; ".join(f"{k} {v:.2f} s" if isinstance(v, float) else f"{k} {v}"
                                           for k, v in child.items())})
            log(f"  start-up ({state} cache): {res.get('wall_s', math.nan):.1f} s wall; {child}")
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    startup["cli"] = cli_startup(rows, quick, log, max_threads)

    # ---- write
    info["load_average_at_end"] = list(os.getloadavg())
    cols = ["study", "method", "outputs", "grid_points", "threads", "seconds_median",
            "seconds_best", "points_per_second", "first_call_s", "repeats", "peak_rss_MB", "note"]
    with open(out / "scaling.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})
    write_md(out / "scaling.md", rows, info)
    C.write_json(out / "scaling.json", {"machine": info, "quick": quick, "rows": rows,
                                        "memory": mem, "startup": startup,
                                        "memory_limit_MB": MEMORY_LIMIT_MB,
                                        "elapsed_s": time.perf_counter() - t_start})
    log(f"wrote {out / 'scaling.csv'}, scaling.md, scaling.json in "
        f"{time.perf_counter() - t_start:.0f} s")


def cli_startup(rows, quick, log, threads):
    """Cold and warm wall time of ``kinkmap run --out TMPDIR`` (skipped if no CLI)."""
    if importlib.util.find_spec("kinkmap.cli") is None:
        note = ("skipped: kinkmap has no CLI yet (module kinkmap.cli not found; the "
                "console script 'kinkmap' in pyproject points at kinkmap.cli:main)")
        for state in ("cold", "warm"):
            rows.append({"study": "start-up", "method": "cli",
                         "outputs": f"kinkmap run --out TMPDIR, {state} cache",
                         "grid_points": math.nan, "threads": threads,
                         "seconds_median": math.nan, "seconds_best": math.nan,
                         "points_per_second": math.nan, "first_call_s": math.nan, "repeats": 0,
                         "peak_rss_MB": math.nan, "note": note})
        log(f"  kinkmap run: {note}")
        return {"skipped": note}
    script = Path(sys.executable).parent / "kinkmap"
    base = [str(script)] if script.exists() else [
        sys.executable, "-c", "import sys; from kinkmap.cli import main; sys.exit(main())"]
    result = {}
    cache = Path(tempfile.mkdtemp(prefix="kinkmap_numba_cache_"))
    try:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)} if not quick else None
        if quick:
            log("  --quick: cold start-up skipped (a full recompile); warm uses the existing cache")
        for state in (("cold", "warm") if not quick else ("warm",)):
            outdir = Path(tempfile.mkdtemp(prefix="kinkmap_run_"))
            try:
                cmd = [*base, "run", "--out", str(outdir)]
                res = run_measured(cmd, env=env)
                files = sorted(p.name for p in outdir.rglob("*") if p.is_file())
            finally:
                shutil.rmtree(outdir, ignore_errors=True)
            ok = res.get("rc") == 0
            note = (f"command: {' '.join(cmd[-3:])}; wrote {len(files)} file(s): "
                    f"{', '.join(files[:6])}" if ok else
                    f"FAILED rc={res.get('rc')}: {(res.get('stderr') or '')[-500:]}")
            result[state] = {"wall_s": res.get("wall_s"), "rc": res.get("rc"), "files": files,
                             "stderr_tail": (res.get("stderr") or "")[-1000:]}
            rows.append({"study": "start-up", "method": "cli",
                         "outputs": f"kinkmap run --out TMPDIR, {state} cache",
                         "grid_points": math.nan, "threads": threads,
                         "seconds_median": res.get("wall_s") if ok else math.nan,
                         "seconds_best": math.nan, "points_per_second": math.nan,
                         "first_call_s": math.nan, "repeats": 1,
                         "peak_rss_MB": res.get("children_maxrss_kb", math.nan) / 1024,
                         "note": note})
            log(f"  kinkmap run ({state} cache): {res.get('wall_s', math.nan):.1f} s, rc {res.get('rc')}")
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    return result


def _f(x, digits=3):
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, (int, np.integer)):
        return f"{int(x):,d}"
    if abs(x) >= 1e4:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}"


def write_md(path, rows, info):
    lines = ["# kinkmap scaling", "", C.machine_md(info), "",
             "Warm timings: one untimed call first (on a 1e4-point grid: same kernels), then the "
             "median of 5 repeats "
             "(`kinkmap.sweep` on the seed's (sigma1, D) map, c = 0.01, J = 0, r = 1). "
             "Peak memory is the child process's ru_maxrss (read through "
             "RUSAGE_CHILDREN of a wrapper whose only child it is).", ""]
    for study, title in (("grid size", "Points per second against grid size"),
                         ("threads", "Threads (numba.set_num_threads)"),
                         ("peak memory (1e8 target)", "Chunked sweep to netCDF: peak memory"),
                         ("dask output cost", "Chunked sweep to netCDF: cost per output variable"),
                         ("start-up", "Start-up (subprocess wall time)")):
        sel = [r for r in rows if r["study"] == study]
        if not sel:
            continue
        lines += [f"## {title}", "",
                  "| method | outputs | points | threads | median s | points/s | first call s | peak RSS MB | note |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---|"]
        for r in sel:
            lines.append(f"| {r['method']} | {r['outputs']} | {_f(r['grid_points'])} | {r['threads']} | "
                         f"{_f(r['seconds_median'])} | {_f(r['points_per_second'])} | "
                         f"{_f(r['first_call_s'])} | {_f(r['peak_rss_MB'])} | {r['note']} |")
        lines.append("")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
