"""Side-by-side timing of the kernels against those of another git revision.

    python benchmarks/kernels_ab.py REV [--methods exact,rk4,ebm] [--parallel]
                                        [--repeats N] [--threads T] [--quick]
                                        [--rtol RTOL]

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
        cols = [np.ascontiguousarray(pts[k], dtype=float) for k in ("D", "sigma1", "c", "J", "r")]
        family = np.asarray(pts["family"])
        subset = np.asarray([s.split(" 1")[0] for s in pts["subset"]])
        everything = np.ones(cols[0].size, bool)
        groups = [("all", everything)]
        groups += [(f, family == f) for f in np.unique(family)]
        groups += [(s, subset == s) for s in np.unique(subset)]
        kind = "threaded" if args.parallel else "serial"
        print(f"load average {os.getloadavg()[0]:.2f}; {kind} drivers, {args.threads} "
              f"thread(s), {args.repeats} repeats: working tree vs {args.rev}")
        for method in methods:
            module, driver, options, dtypes = KERNELS[method]
            if method == "exact" and args.rtol is not None:
                options = (args.rtol,) + options[1:]
            driver = driver if args.parallel else driver + "_serial"
            new = getattr(importlib.import_module(f"kinkmap._kernels.{module}"), driver)
            old = getattr(importlib.import_module(f"{name}._kernels.{module}"), driver)

            def run(kernel, sel):
                n = int(sel.sum())
                out = [np.empty(n, dtype) for dtype in dtypes]
                picked = [x[sel].copy() for x in cols]
                t0 = time.perf_counter()
                kernel(*picked, *options, *out)
                return time.perf_counter() - t0

            for kernel in (old, new):          # compile outside the timings
                run(kernel, everything)
            print(f"\n{method}: {driver}, options {options}")
            print(f"{'points':28s} {'n':>7s} {args.rev[:10]:>12s} {'new':>12s} {'new/old':>8s}")
            for label, sel in groups:
                t_old, t_new = [], []
                for _ in range(args.repeats):
                    t_old.append(run(old, sel))
                    t_new.append(run(new, sel))
                n = int(sel.sum())
                ratio = float(np.median(np.asarray(t_new) / np.asarray(t_old)))
                print(f"{label:28s} {n:7d} {np.median(t_old) / n * 1e6:9.2f} us "
                      f"{np.median(t_new) / n * 1e6:9.2f} us {ratio:8.2f}", flush=True)
        print(f"\nload average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
