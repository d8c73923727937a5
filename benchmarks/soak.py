"""Random-grid soak at full size: many random points through ``kinkmap.sweep`` with every
method, every value checked against the NaN rules of its regime.

Usage::

    python benchmarks/soak.py                  # 100,000 points per method (the full size)
    python benchmarks/soak.py --points 20000   # the size tests/test_soak.py runs in CI
    python benchmarks/soak.py --seed 7 --out results/

The grids and the checks are ``tests/_soak.py`` (the tests' NaN rules; see its docstring).
This command writes the counts of regimes, of cross-method disagreements and of known
artefacts to ``results/soak.md`` (table) and ``results/soak.json``, and fails (exit
status 1) on a crash or an unexplained NaN.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

import kinkmap

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"
sys.path.insert(0, str(REPO / "tests"))
from _soak import METHODS, REGIMES, failures, soak  # noqa: E402  (the tests' soak core)


def markdown(result):
    lines = [f"# Random-grid soak: {result['points']:,} points per method",
             "",
             f"{result['grids']} random grids through `kinkmap.sweep(method=[\"exact\", \"rk4\", "
             f"\"ebm\"])`, seed {result['seed']}, {result['seconds']:.1f} s "
             f"(kinkmap {kinkmap.__version__}, Python {platform.python_version()}, "
             f"{os.cpu_count()} CPUs). Command: `python benchmarks/soak.py --points "
             f"{result['requested']} --seed {result['seed']}`.",
             "",
             "| method | " + " | ".join(REGIMES) + " | total |",
             "|---|" + "---:|" * (len(REGIMES) + 1)]
    for m in METHODS:
        c = result["regimes"][m]
        lines.append(f"| {m} | " + " | ".join(f"{c.get(k, 0):,}" for k in REGIMES)
                     + f" | {sum(c.values()):,} |")
    lines += ["", f"Crashes: {len(result['crashes'])}. Unexplained NaN or finite values "
              "(against the regime's NaN rules): "
              + (", ".join(f"{m} {v} {n}" for m, bad in result["unexplained"].items()
                           for v, n in bad.items()) or "none") + ".",
              "", "| cross-method disagreement or known artefact | points |", "|---|---:|"]
    for k, v in sorted(result["artefacts"].items()):
        lines.append(f"| {k} | {v:,} |")
    lines += ["", "NaN rules: omega and period finite > 0 for an oscillation (0 and inf at a "
              "separatrix), NaN otherwise; s_kink finite >= 0 for a kink (exact, rk4), NaN "
              "otherwise and always for ebm; kappa_min/kappa_max finite unless invalid or "
              "unresolved (ebm: only for an oscillation); rel_error finite unless invalid; "
              "invalid exactly outside 0 < r|D| < 1.", ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=100_000,
                    help="points per method (default 100000, the full size)")
    ap.add_argument("--seed", type=int, default=20240611)
    ap.add_argument("--out", default=str(RESULTS), help="directory for soak.md and soak.json")
    args = ap.parse_args(argv)
    if args.points < 1:
        ap.error("--points must be >= 1")

    def progress(done, total):
        print(f"\r{min(done, total):,}/{total:,} points", end="", file=sys.stderr, flush=True)
    result = soak(args.points, args.seed, progress)
    print(file=sys.stderr)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = markdown(result)
    (out / "soak.md").write_text(text)
    (out / "soak.json").write_text(json.dumps(result, indent=1))
    print(text)
    problems = failures(result)
    for p in problems:
        print("FAIL:", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
