"""Side-by-side timing of the kernels against those of another git revision.

    python benchmarks/kernels_ab.py REV [--methods exact,rk4,ebm] [--parallel]
                                        [--repeats N] [--threads T] [--quick]
                                        [--rtol RTOL] [--new-rtol RTOL] [--json FILE]

REV's ``kinkmap/_kernels`` and ``_codes.py`` are exported (``git archive``) into a
temporary package and imported beside the working tree's; both run each method's batch
kernel (exact: period and s_kink at rtol 1e-12, or ``--rtol``; rk4: h 0.05, s_max 2000; ebm: the
consistent variant with its status) on the benchmark grid (``_common.benchmark_points``),
per family and per subset, alternately in one process. By default the serial drivers
(``*_batch_serial``) run; ``--parallel`` times the threaded ones (``*_batch``) on T threads
(default 1, the least sensitive to a shared machine). Printed: the median time per point
of each and the median of the paired ratios new/old, which a noisy machine disturbs far
less than the absolute figures, and the load average before and after. Compile time is
spent before the first timing.

REV's kernels must define the drivers with the same signatures and import nothing from
kinkmap outside ``_kernels`` but ``_codes``; nothing is written.
"""

from __future__ import annotations

import argparse
import importlib
import io
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

# method: (kernel module, driver, its options, dtypes of its outputs)
KERNELS = {
    "exact": ("_exact", "exact_batch", (1e-12, True, True), ("i1", "f8", "f8", "f8", "f8", "f8")),
    "rk4": ("_rk4", "rk4_batch", (0.05, 2000.0), ("i1", "f8", "f8", "f8", "f8")),
    "ebm": ("_ebm", "ebm_batch", (1, True), ("i1", "f8", "i1")),   # 1: VARIANT_CONSISTENT
}


def export_kernels(rev: str, into: Path) -> str:
    """Write REV's kernels as the package ``kinkmap_rev`` under ``into``; its name."""
    name = "kinkmap_rev"
    pkg = into / name
    pkg.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "kinkmap/_kernels",
                              "kinkmap/_codes.py"], check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        for member in tar.getmembers():
            if member.isfile():
                target = pkg / Path(member.name).relative_to("kinkmap")
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(tar.extractfile(member).read())
    (pkg / "__init__.py").write_text("")
    return name


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", help="git revision whose kernels are the baseline")
    ap.add_argument("--methods", default="exact",
                    help=f"comma-separated, from {','.join(KERNELS)} (default exact)")
    ap.add_argument("--parallel", action="store_true",
                    help="time the threaded drivers instead of the serial ones")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="the small benchmark grid")
    ap.add_argument("--rtol", type=float, default=None,
                    help="the exact method's rtol (default 1e-12)")
    ap.add_argument("--new-rtol", type=float, default=None,
                    help="the working tree's exact rtol, if not --rtol (to compare the two at "
                         "equal accuracy: both are measured against the mpmath sample)")
    ap.add_argument("--json", default=None,
                    help="also write the figures to this JSON file (for run_all.py)")
    args = ap.parse_args(argv)
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    if args.rtol is not None and not (0.0 < args.rtol < 1.0):
        ap.error(f"--rtol must be in (0, 1), got {args.rtol!r}")
    unknown = [m for m in methods if m not in KERNELS]
    if unknown or not methods:
        ap.error(f"--methods must be a comma-separated subset of {', '.join(KERNELS)}, "
                 f"got {args.methods!r}")

    import numba

    sys.path.insert(0, str(HERE))
    import _common as C

    with tempfile.TemporaryDirectory() as tmp:
        name = export_kernels(args.rev, Path(tmp))
        sys.path.insert(0, tmp)
        numba.set_num_threads(args.threads)
        pts = C.benchmark_points(quick=args.quick)
        n_grid = pts["D"].size
        # the c = 0.01 (sigma1, D) map of the headline figure, MAP_N x MAP_N of its points
        _, c0, J0, r0, (s_lo, s_hi) = C.FAMILIES[0]
        n_map = 60 if args.quick else MAP_N
        SS, DD = np.meshgrid(np.linspace(s_lo, s_hi, n_map), np.linspace(0.01, 0.99, n_map) / r0,
                             indexing="ij")
        extra = {"D": DD.ravel(), "sigma1": SS.ravel(), "c": np.full(n_map ** 2, c0),
                 "J": np.full(n_map ** 2, J0), "r": np.full(n_map ** 2, r0)}
        cols = [np.ascontiguousarray(np.concatenate([pts[k], extra[k]]), dtype=float)
                for k in ("D", "sigma1", "c", "J", "r")]
        family = np.concatenate([np.asarray(pts["family"]), np.full(n_map ** 2, "")])
        subset = np.concatenate([np.asarray([s.split(" 1")[0] for s in pts["subset"]]),
                                 np.full(n_map ** 2, "")])
        grid = np.arange(cols[0].size) < n_grid
        groups = [("all", grid)]
        groups += [(f, family == f) for f in np.unique(family[grid])]
        groups += [(s, subset == s) for s in np.unique(subset[grid])]
        groups += [(f"map c=0.01 {n_map}x{n_map}", ~grid)]
        everything = np.ones(cols[0].size, bool)
        record = {"rev": args.rev, "parallel": args.parallel, "threads": args.threads,
                  "repeats": args.repeats, "quick": args.quick,
                  "load_average_before": list(os.getloadavg()), "methods": {}}
        kind = "threaded" if args.parallel else "serial"
        print(f"load average {os.getloadavg()[0]:.2f}; {kind} drivers, {args.threads} "
              f"thread(s), {args.repeats} repeats: working tree vs {args.rev}")
        for method in methods:
            module, driver, options, dtypes = KERNELS[method]
            if method == "exact" and args.rtol is not None:
                options = (args.rtol,) + options[1:]
            new_options = options
            if method == "exact" and args.new_rtol is not None:
                new_options = (args.new_rtol,) + options[1:]
            driver = driver if args.parallel else driver + "_serial"
            new = getattr(importlib.import_module(f"kinkmap._kernels.{module}"), driver)
            old = getattr(importlib.import_module(f"{name}._kernels.{module}"), driver)

            def run(kernel, sel, inner=1):
                """Seconds per call of kernel on the points sel (mean of ``inner`` calls)."""
                n = int(sel.sum())
                out = [np.empty(n, dtype) for dtype in dtypes]
                picked = [x[sel].copy() for x in cols]
                opts = new_options if kernel is new else options
                t0 = time.perf_counter()
                for _ in range(inner):
                    kernel(*picked, *opts, *out)
                return (time.perf_counter() - t0) / inner

            for kernel in (old, new):          # compile outside the timings
                run(kernel, everything)
            print(f"\n{method}: {driver}, options {options}"
                  + (f" ({args.rev}), {new_options} (new)" if new_options != options else ""))
            print(f"{'points':28s} {'n':>7s} {args.rev[:10]:>12s} {'new':>12s} {'new/old':>8s}")
            rows = []
            # per regime of the map: oscillation and kink points apart
            reg = np.empty(cols[0].size, np.int8)
            scratch = [np.empty(cols[0].size, dt) for dt in dtypes[1:]]
            new(*cols, *new_options, reg, *scratch)
            extra_groups = [("map: oscillation points", ~grid & (reg == 0)),
                            ("map: kink points", ~grid & (reg == 1))]
            for label, sel in groups + extra_groups:
                # inner calls so that a sample lasts >= MIN_SAMPLE_S: a short sample on a
                # shared machine is one scheduling slice, and its ratio noise
                inner = max(1, math.ceil(MIN_SAMPLE_S / max(run(old, sel), 1e-6)))
                t_old, t_new = [], []
                for _ in range(args.repeats):
                    t_old.append(run(old, sel, inner))
                    t_new.append(run(new, sel, inner))
                n = int(sel.sum())
                ratio = float(np.median(np.asarray(t_new) / np.asarray(t_old)))
                print(f"{label:28s} {n:7d} {np.median(t_old) / n * 1e6:9.2f} us "
                      f"{np.median(t_new) / n * 1e6:9.2f} us {ratio:8.2f}", flush=True)
                rows.append({"points": label, "n": n, "old_s_per_point": float(np.median(t_old)) / n,
                             "new_s_per_point": float(np.median(t_new)) / n,
                             "new_over_old": ratio})
            record["methods"][method] = {"driver": driver, "options": list(options),
                                         "new_options": list(new_options), "rows": rows,
                                         "accuracy": accuracy(method, old, new, options,
                                                              new_options, dtypes, args.quick)}
            acc = record["methods"][method]["accuracy"]
            if acc:
                print("against the mpmath reference sample: " + "; ".join(
                    f"{k} omega max {v['max_omega']:.2g}, s_kink max {v['max_s_kink']:.2g}"
                    + (f", error above max(rel_error, 1e-13) at {v['n_error_above_estimate_and_1e-13']}"
                       if "n_error_above_estimate_and_1e-13" in v else "")
                    for k, v in acc.items()))
        record["load_average_after"] = list(os.getloadavg())
        print(f"\nload average {os.getloadavg()[0]:.2f}")
        if args.json:
            C.write_json(Path(args.json), record)
    return 0


MAP_N = 300
MIN_SAMPLE_S = 0.2


def accuracy(method, old, new, options, new_options, dtypes, quick):
    """Both kernels on the mpmath reference sample (reference_sample.py): their errors."""
    import reference_sample as RS
    ref = RS.study_reference(None, quick)
    if ref is None or method != "exact":
        return {}
    S = RS.sample_arrays(ref)
    n = S[0].size
    out = {}
    for name, kernel, opts in (("old", old, options), ("new", new, new_options)):
        res = [np.empty(n, dt) for dt in dtypes]
        kernel(*S, *opts, *res)
        regime, omega, s_kink, _, _, rel = res
        d = {"regime": regime, "omega": omega, "s_kink": s_kink, "rel_error": rel}
        out[name] = RS.stats(ref, d, ref["trusted"], np.ones(n, bool))
    return out


if __name__ == "__main__":
    raise SystemExit(main())
