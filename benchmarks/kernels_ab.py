"""Side-by-side timing of the exact kernels against those of another git revision.

    python benchmarks/kernels_ab.py REV [--repeats N] [--threads T] [--quick]

REV's ``kinkmap/_kernels`` and ``_codes.py`` are exported (``git archive``) into a
temporary package and imported beside the working tree's; both run the exact method
(period and s_kink, rtol 1e-12) on the benchmark grid (``_common.benchmark_points``),
per family and per subset, alternately in one process on T threads (default 1, the
least sensitive to a shared machine). Printed: the median time per point of each and the
median of the paired ratios new/old, which a noisy machine disturbs far less than the
absolute figures. Compile time is spent before the first timing.

REV's kernels must have the same ``exact_batch_serial`` signature; nothing is written.
"""

from __future__ import annotations

import argparse
import importlib
import io
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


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
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="the small benchmark grid")
    args = ap.parse_args(argv)

    import numba

    sys.path.insert(0, str(HERE))
    import _common as C
    from kinkmap._kernels import _exact as new

    with tempfile.TemporaryDirectory() as tmp:
        name = export_kernels(args.rev, Path(tmp))
        sys.path.insert(0, tmp)
        old = importlib.import_module(f"{name}._kernels._exact")
        numba.set_num_threads(args.threads)
        pts = C.benchmark_points(quick=args.quick)
        cols = [np.ascontiguousarray(pts[k], dtype=float) for k in ("D", "sigma1", "c", "J", "r")]
        family = np.asarray(pts["family"])
        subset = np.asarray([s.split(" 1")[0] for s in pts["subset"]])

        def run(module, sel):
            n = int(sel.sum())
            out = [np.empty(n, np.int8)] + [np.empty(n) for _ in range(5)]
            picked = [x[sel].copy() for x in cols]
            t0 = time.perf_counter()
            module.exact_batch_serial(*picked, 1e-12, True, True, *out)
            return time.perf_counter() - t0

        everything = np.ones(cols[0].size, bool)
        for module in (old, new):          # compile outside the timings
            run(module, everything)
        groups = [("all", everything)]
        groups += [(f, family == f) for f in np.unique(family)]
        groups += [(s, subset == s) for s in np.unique(subset)]
        print(f"exact kernels, rtol 1e-12, {args.threads} thread(s), {args.repeats} repeats: "
              f"working tree vs {args.rev}")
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
