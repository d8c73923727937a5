"""An independent reference on a stratified subsample of the benchmark grid (mpmath).

    nice -n 19 python benchmarks/reference_sample.py [--quick] [--out DIR] [--jobs 2]

The subsample of ``_common.benchmark_points()``: in every family, the (sigma1, D)
rectangle cut into 10 x 10 blocks with ``RECT_PER_BLOCK`` random points per block; in
every kink-boundary band (sigma1 = sigma1_c (1 +- delta)) ``BAND_POINTS`` random points;
every separatrix-band point. Each point is computed by ``_mpref.reference`` at
``DPS`` = 60 digits (next to a saddle F(D) - F(k) cancels ~15 of them; at 30 a kink
1e-6 past the boundary was 1.2e-11 off), and a seeded ``CHECK_FRACTION`` of them plus
every point of the 1 +- 1e-4 bands again at ``CHECK_DPS`` = 90 digits, which bounds
the reference's own error. ``--quick``: the quick grid, one point in each of 3 x 3
blocks per rectangle, one per band (a smoke run of a few minutes).

Writes to results/ (results/quick/ with --quick):

* reference_sample.jsonl  the cache: one JSON object per (point, dps), appended as
  each point finishes, so an interrupted run loses nothing; a rerun skips the points
  already there (same D, sigma1, c, J, r to the bit, same dps);
* reference_sample.json   the sample's description, the reference's self-check and
  the errors of kinkmap's methods against it, per subset;
* reference_sample.md     the same as tables.

The script lowers its own priority to nice 19 and runs at most ``--jobs`` (default 2)
worker processes, each point with a time limit (a hang is recorded, not waited for).
Nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp_
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C           # noqa: E402

DPS = 60
CHECK_DPS = 90
CHECK_FRACTION = 0.04
RECT_BLOCKS = 10              # the rectangle is cut into RECT_BLOCKS x RECT_BLOCKS blocks
RECT_PER_BLOCK = 2
BAND_POINTS = 25              # per kink-boundary band and family (of 50)
TIMEOUT = 1200.0              # s per point
SEED = 20240613
REF_QUAD_TRUST = 1e-20        # value errors only where mpmath's quadrature estimate is below
REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
CODE = {name: k for k, name in enumerate(REGIMES)}

# the kinkmap settings measured against the reference
METHODS = (
    ("exact", {"rtol": 1e-10}, "exact rtol=1e-10"),
    ("exact", {"rtol": 1e-12}, "exact rtol=1e-12 (default)"),
    ("rk4", {}, "rk4 controlled, rtol=1e-9 (default)"),
    ("rk4", {"h": 0.05}, "rk4 h=0.05 (the seed's fixed step)"),
    ("ebm", {"variant": "consistent"}, "ebm consistent (default)"),
    ("ebm", {"variant": "published"}, "ebm published"),
)


# ------------------------------------------------------------------ the sample
def point_key(D, sigma1, c, J, r, dps) -> str:
    """The cache key: the five inputs to the bit (float.hex) and the working precision."""
    return "|".join(float(x).hex() for x in (D, sigma1, c, J, r)) + f"|{int(dps)}"


def select(P, quick=False):
    """Indices into ``P`` (benchmark_points) of the stratified subsample, and the indices
    (a subset of them) recomputed at CHECK_DPS. Deterministic (seeded)."""
    rng = np.random.default_rng(SEED)
    kinds = np.array([C.subset_kind(s) for s in P["subset"]])
    blocks = 3 if quick else RECT_BLOCKS
    per_block = 1 if quick else RECT_PER_BLOCK
    n_band = 1 if quick else BAND_POINTS
    picks = []
    for fam in dict.fromkeys(P["family"]):          # the families in grid order
        infam = P["family"] == fam
        rect = np.flatnonzero(infam & (kinds == "rectangle"))
        # block of each rectangle point from its rank along sigma1 and D
        iS = np.unique(P["sigma1"][rect], return_inverse=True)[1]
        iD = np.unique(P["D"][rect], return_inverse=True)[1]
        nS, nD = iS.max() + 1, iD.max() + 1
        block = (iS * blocks // nS) * blocks + iD * blocks // nD
        for b in range(blocks * blocks):
            cand = rect[block == b]
            if cand.size:
                picks += list(rng.choice(cand, min(per_block, cand.size), replace=False))
        for label in dict.fromkeys(P["subset"][infam]):
            cand = np.flatnonzero(infam & (P["subset"] == label))
            if label.startswith("kink boundary"):
                picks += list(rng.choice(cand, min(n_band, cand.size), replace=False))
            elif label.startswith("separatrix"):
                picks += list(cand[:1] if quick else cand)
    picks = np.array(sorted(set(int(i) for i in picks)))
    hard = np.isin(P["subset"][picks], ["kink boundary 1-0.0001", "kink boundary 1+0.0001",
                                        "separatrix 1-0.0001", "separatrix 1+0.0001"])
    n_check = max(1, int(round(CHECK_FRACTION * picks.size)))
    rest = picks[~hard]
    check = np.concatenate([picks[hard] if not quick else picks[hard][:2],
                            rng.choice(rest, min(n_check, rest.size), replace=False)])
    return picks, np.array(sorted(set(int(i) for i in check)))


# ------------------------------------------------------------------ the cache
def load_cache(path: Path) -> dict:
    """key -> record of every complete line of the cache (a torn last line is ignored)."""
    out = {}
    if not path.exists():
        return out
    with open(path) as fh:
        for line in fh:
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if rec.get("status") == "ok":
                out[rec["key"]] = rec
            else:
                out.setdefault(rec["key"], rec)
    return out


def append(path: Path, rec: dict) -> None:
    with open(path, "a") as fh:
        fh.write(json.dumps(rec, allow_nan=True) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


# ------------------------------------------------------------------ worker processes
def _worker(conn):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _mpref
    while True:
        msg = conn.recv()
        if msg is None:
            return
        p, dps = msg
        t0 = time.perf_counter()
        try:
            res = _mpref.reference(p["D"], p["sigma1"], p["c"], p["J"], p["r"], dps=dps)
            conn.send(("ok", res, time.perf_counter() - t0))
        except Exception as exc:        # noqa: BLE001 - recorded, not raised
            conn.send(("error", f"{type(exc).__name__}: {exc}", time.perf_counter() - t0))


class Worker(C.ChildProcess):
    """One mpmath worker process; a point that runs past its limit kills and restarts it."""

    def __init__(self, ctx):
        self.task = None
        super().__init__(_worker, ctx)

    def submit(self, task):
        self.task = task
        self.t0 = time.monotonic()
        self.parent.send((task["p"], task["dps"]))

    def poll(self, timeout):
        """The finished (task, message) or None; a hang past TIMEOUT is a message too."""
        if self.task is None:
            return None
        if self.parent.poll(timeout):
            try:
                msg = self.parent.recv()
            except EOFError:
                msg = ("error", "worker died", time.monotonic() - self.t0)
                self.restart()
        elif time.monotonic() - self.t0 > TIMEOUT:
            msg = ("hang", f"no answer within {TIMEOUT:g} s (process killed)", TIMEOUT)
            self.restart()
        else:
            return None
        task, self.task = self.task, None
        return task, msg


def compute(tasks, cache_path, jobs, log):
    """Run the tasks on ``jobs`` workers, appending each result to the cache as it comes."""
    if not tasks:
        return
    ctx = mp_.get_context("spawn")
    workers = [Worker(ctx) for _ in range(max(1, min(jobs, len(tasks))))]
    queue = list(tasks)
    done, t_start = 0, time.monotonic()
    try:
        while queue or any(w.task is not None for w in workers):
            for w in workers:
                if w.task is None and queue:
                    w.submit(queue.pop(0))
            for w in workers:
                got = w.poll(0.05)
                if got is None:
                    continue
                task, (status, res, dt) = got
                rec = {"key": task["key"], **task["p"], "dps": task["dps"],
                       "family": task["family"], "subset": task["subset"],
                       "status": status, "seconds": dt}
                if status == "ok":
                    rec.update({k: res[k] for k in ("regime", "omega", "period", "s_kink",
                                                    "k_lo", "k_hi", "quad_error")})
                else:
                    rec["message"] = res
                append(cache_path, rec)
                done += 1
                if done % 25 == 0 or done == len(tasks) or status != "ok":
                    el = time.monotonic() - t_start
                    log(f"  {done}/{len(tasks)} points ({el:.0f} s, "
                        f"{el / done:.2f} s/point, eta {el / done * (len(tasks) - done):.0f} s)"
                        + ("" if status == "ok" else f"; {status}: {res}"))
    finally:
        for w in workers:
            w.close()


# ------------------------------------------------------------------ errors against it
def groups(fam, subset):
    """The table rows a point belongs to."""
    kind = np.array([C.subset_kind(s) for s in subset])
    out = {"all": np.ones(len(subset), bool)}
    for k in ("rectangle", "kink boundary", "separatrix"):
        out[k] = kind == k
    for f in dict.fromkeys(fam):
        out[f"rectangle: {f}"] = (kind == "rectangle") & (fam == f)
    for d in ("0.1", "0.01", "0.001", "0.0001"):
        for k in ("kink boundary", "separatrix"):
            out[f"{k} 1+-{d}"] = np.isin(subset, [f"{k} 1+{d}", f"{k} 1-{d}"])
    return {k: v for k, v in out.items() if v.any()}


def stats(ref, res, trusted, mask):
    """Errors of one method's result dict against the reference on ``mask``."""
    rr, mr = ref["regime"], res["regime"]
    n = int(mask.sum())
    osc = mask & trusted & (rr == C.OSC) & (mr == C.OSC) & np.isfinite(res["omega"])
    kink = mask & trusted & (rr == C.KINK) & (mr == C.KINK) & np.isfinite(res.get(
        "s_kink", np.full(rr.size, np.nan)))
    eo = C.rel_error(res["omega"][osc], ref["omega"][osc])
    out = {"n": n, "n_oscillation": int(np.sum(mask & (rr == C.OSC))),
           "n_kink": int(np.sum(mask & (rr == C.KINK))),
           "regime_mismatch": int(np.sum(mask & (rr != mr))),
           "kink_flag_wrong": int(np.sum(mask & ((rr == C.KINK) != (mr == C.KINK)))),
           "unresolved": int(np.sum(mask & (mr == C.UNRESOLVED))),
           "n_omega": int(osc.sum()),
           "median_omega": float(np.median(eo)) if eo.size else math.nan,
           "max_omega": float(np.max(eo)) if eo.size else math.nan}
    if "s_kink" in res and np.any(np.isfinite(res["s_kink"])):
        ek = C.rel_error(res["s_kink"][kink], ref["s_kink"][kink])
        out.update({"n_s_kink": int(kink.sum()),
                    "median_s_kink": float(np.median(ek)) if ek.size else math.nan,
                    "max_s_kink": float(np.max(ek)) if ek.size else math.nan})
    else:
        out.update({"n_s_kink": 0, "median_s_kink": math.nan, "max_s_kink": math.nan})
    if "rel_error" in res:
        # is the method's own estimate an upper bound on its error?
        err = np.full(rr.size, np.nan)
        err[osc] = eo
        if out["n_s_kink"]:
            err[kink] = ek
        ok = np.isfinite(err)
        out["n_error_above_estimate"] = int(np.sum(ok & (err > res["rel_error"])))
        out["n_error_above_estimate_and_1e-13"] = int(np.sum(ok & (err > res["rel_error"])
                                                          & (err > 1e-13)))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = err[ok] / res["rel_error"][ok]
        out["max_error_over_estimate"] = float(np.max(ratio)) if ratio.size else math.nan
    return out


def fmt(x, d=2):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{d}g}" if x != 0 else "0"


def load_reference(out: Path, quick=False, P=None):
    """The sample as arrays (D, sigma1, c, J, r, family, subset) with the reference's
    regime, omega, s_kink, quad_error and ``trusted``; for peers.py and work_precision.py.

    Returns None when the cache lacks points of the sample (run this script first)."""
    P = C.benchmark_points(quick=quick) if P is None else P
    picks, _ = select(P, quick)
    cache = load_cache(out / "reference_sample.jsonl")
    recs = [cache.get(point_key(*(P[k][i] for k in ("D", "sigma1", "c", "J", "r")), DPS))
            for i in picks]
    if any(r is None or r["status"] != "ok" for r in recs):
        return None
    ref = {k: np.array([P[k][i] for i in picks]) for k in ("D", "sigma1", "c", "J", "r",
                                                          "family", "subset")}
    ref["index"] = picks
    ref["regime"] = np.array([CODE[r["regime"]] for r in recs], np.int8)
    for k in ("omega", "s_kink", "quad_error", "k_lo", "k_hi"):
        ref[k] = np.array([r[k] for r in recs], float)
    ref["trusted"] = ~(ref["quad_error"] > REF_QUAD_TRUST)     # NaN (no quadrature) trusted
    return ref


QUICK_STRIDE = 6              # --quick studies: every 6th sample point of each subset


def study_reference(out: Path = None, quick=False):
    """The reference sample for the other parts of the study (work_precision, peers,
    rk4_study, kernels_ab): the full sample of the full benchmark grid, read from the
    cache in ``out`` if that one is complete, else from results/. With ``quick`` every
    QUICK_STRIDE-th point of each subset (deterministic), so that a smoke run measures
    against the same mpmath values without computing any. None if no complete cache."""
    P = C.benchmark_points(quick=False)
    ref = None
    for d in dict.fromkeys(p for p in (out, C.RESULTS) if p is not None):
        ref = load_reference(Path(d), quick=False, P=P)
        if ref is not None:
            break
    if ref is None or not quick:
        return ref
    keep = np.zeros(ref["regime"].size, bool)
    for label in dict.fromkeys(ref["subset"]):
        idx = np.flatnonzero(ref["subset"] == label)
        keep[idx[::QUICK_STRIDE]] = True
    return {k: v[keep] for k, v in ref.items()}


def sample_arrays(ref):
    """The five parameter arrays of a reference sample (contiguous float64)."""
    return [np.ascontiguousarray(ref[k], dtype=float) for k in ("D", "sigma1", "c", "J", "r")]


# ------------------------------------------------------------------ main
def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--jobs", type=int, default=2,
                    help="mpmath worker processes (default 2, at most 2 on the shared machine)")
    ap.add_argument("--no-compute", action="store_true",
                    help="only tabulate what the cache holds (no mpmath)")
    ap.add_argument("--cache", default=None,
                    help="the cache to read and extend, a file named reference_sample.jsonl "
                         "(default OUT/reference_sample.jsonl)")
    args = ap.parse_args(argv)
    os.nice(max(0, 19 - os.nice(0)))            # the workers inherit it
    jobs = max(1, min(args.jobs, 2))
    out = C.out_dir(args)
    cache_path = Path(args.cache) if args.cache else out / "reference_sample.jsonl"
    t_start = time.perf_counter()

    def log(msg):
        print(msg, flush=True)

    info = C.machine_info()
    P = C.benchmark_points(quick=args.quick)
    picks, check = select(P, args.quick)
    keys5 = ("D", "sigma1", "c", "J", "r")
    cache = load_cache(cache_path)
    tasks = []
    for idx_set, dps in ((picks, DPS), (check, CHECK_DPS)):
        for i in idx_set:
            p = {k: float(P[k][i]) for k in keys5}
            key = point_key(*p.values(), dps)
            if key in cache and cache[key]["status"] == "ok":
                continue
            tasks.append({"key": key, "p": p, "dps": dps, "family": str(P["family"][i]),
                          "subset": str(P["subset"][i])})
    kinds = np.array([C.subset_kind(s) for s in P["subset"][picks]])
    log(f"sample: {picks.size} of {P['D'].size} grid points "
        f"({', '.join(f'{k} {np.sum(kinds == k)}' for k in dict.fromkeys(kinds))}); "
        f"{check.size} again at dps {CHECK_DPS}; {len(tasks)} to compute "
        f"({len(cache)} in the cache), {jobs} processes at nice {os.nice(0)}")
    t_mp = time.perf_counter()
    if not args.no_compute:
        compute(tasks, cache_path, jobs, log)
    t_mp = time.perf_counter() - t_mp
    cache = load_cache(cache_path)

    ref = load_reference(cache_path.parent, args.quick, P)     # a reference_sample.jsonl
    if ref is None:
        missing = sum(1 for i in picks if cache.get(point_key(*(P[k][i] for k in keys5), DPS),
                                                    {}).get("status") != "ok")
        log(f"the cache lacks {missing} points of the sample: rerun to complete it")
        return 1
    n = picks.size
    # the reference's self-check: dps 60 against dps 90
    chk_rows = []
    for i in check:
        a = cache.get(point_key(*(P[k][i] for k in keys5), DPS))
        b = cache.get(point_key(*(P[k][i] for k in keys5), CHECK_DPS))
        if not (a and b and a["status"] == b["status"] == "ok"):
            continue
        val = "omega" if a["regime"] == "oscillation" else "s_kink"
        d = (abs(a[val] - b[val]) / abs(b[val]) if a["regime"] == b["regime"]
             and a["regime"] in ("oscillation", "kink") else math.nan)
        chk_rows.append({"subset": a["subset"], "regime_60": a["regime"],
                         "regime_90": b["regime"], "rel_diff": d})
    diffs = [r["rel_diff"] for r in chk_rows if np.isfinite(r["rel_diff"])]
    self_check = {"n": len(chk_rows), "dps": [DPS, CHECK_DPS],
                  "regime_disagreements": sum(r["regime_60"] != r["regime_90"] for r in chk_rows),
                  "max_rel_diff": max(diffs) if diffs else math.nan,
                  "median_rel_diff": float(np.median(diffs)) if diffs else math.nan}
    log(f"reference self-check dps {DPS} vs {CHECK_DPS}: {self_check}")

    # kinkmap's methods on the sample
    fl = [np.ascontiguousarray(ref[k]) for k in keys5]
    G = groups(ref["family"], ref["subset"])
    results, table = {}, []
    for name, opts, label in METHODS:
        res = C.run_method(name, *fl, options=opts, parallel=False)
        if "s_kink" not in res:
            res["s_kink"] = np.full(n, np.nan)
        results[label] = res
        for g, m in G.items():
            table.append({"method": label, "group": g, **stats(ref, res, ref["trusted"], m)})
        a = table[-len(G)]
        log(f"  {label:>28s}: omega max {fmt(a['max_omega'])}, s_kink max "
            f"{fmt(a['max_s_kink'])}, kink flag wrong {a['kink_flag_wrong']}, "
            f"regime mismatch {a['regime_mismatch']}")
    info["load_average_at_end"] = list(os.getloadavg())
    mp_secs = [r["seconds"] for r in cache.values() if r.get("status") == "ok"]
    counts = {nm: int(np.sum(ref["regime"] == c)) for nm, c in CODE.items()}
    summary = {
        "machine": info, "quick": args.quick, "dps": DPS, "check_dps": CHECK_DPS,
        "seed": SEED, "n_sample": n, "n_grid": int(P["D"].size),
        "sample_counts": {g: int(m.sum()) for g, m in G.items()},
        "reference_regimes": counts,
        "n_untrusted": int(np.sum(~ref["trusted"])), "quad_trust": REF_QUAD_TRUST,
        "self_check": self_check, "self_check_rows": chk_rows,
        "mp_seconds_this_run": t_mp, "mp_seconds_per_point_median": float(np.median(mp_secs)),
        "mp_seconds_total_cached": float(np.sum(mp_secs)),
        "errors": table, "elapsed_s": time.perf_counter() - t_start}
    C.write_json(out / "reference_sample.json", summary)
    (out / "reference_sample.md").write_text(markdown(summary))
    log(f"wrote {out / 'reference_sample.json'}, .md ({time.perf_counter() - t_start:.0f} s)")
    return 0


def markdown(s) -> str:
    sc = s["self_check"]
    L = ["# kinkmap against an independent mpmath reference", "",
         ("> **Quick smoke run** (`--quick`): a handful of points; not the study's numbers.\n"
          if s["quick"] else ""),
         C.machine_md(s["machine"]), "",
         f"Command: `nice -n 19 python benchmarks/reference_sample.py` (resumable; the cache "
         f"`reference_sample.jsonl` holds one line per point and precision). The sample: "
         f"{s['n_sample']} of the {s['n_grid']} benchmark-grid points "
         f"(`_common.benchmark_points()`), stratified: in each family's (sigma1, D) rectangle "
         f"{RECT_PER_BLOCK} random points in each of {RECT_BLOCKS} x {RECT_BLOCKS} blocks, "
         f"{BAND_POINTS} random points of each kink-boundary band (sigma1 = sigma1_c (1 +- "
         f"delta)) per family, every separatrix-band point (D = D_sep (1 +- delta)); seed "
         f"{s['seed']}. Reference: `_mpref.reference` (F from the model, turning points by "
         f"`mp.findroot`, period and s_kink by tanh-sinh `mp.quad`) at dps {s['dps']}; "
         f"regimes {', '.join(f'{k} {v}' for k, v in s['reference_regimes'].items() if v)}; "
         f"value errors only where mpmath's quadrature estimate is <= {s['quad_trust']:g} "
         f"({s['n_untrusted']} points above it). mpmath median "
         f"{s['mp_seconds_per_point_median']:.2f} s per point, "
         f"{s['mp_seconds_total_cached'] / 3600:.2f} worker-hours in the cache (wall time of "
         f"each point in its niced worker, summed).", "",
         f"**The reference's own error**: {sc['n']} points (every point of the 1 +- 1e-4 "
         f"bands and a random {CHECK_FRACTION:.0%} of the rest) again at dps {sc['dps'][1]}: "
         f"regime disagreements {sc['regime_disagreements']}, relative difference of omega / "
         f"s_kink median {fmt(sc['median_rel_diff'])}, max {fmt(sc['max_rel_diff'])}.", "",
         "## Sample", "", "| subset | points |", "|---|---|"]
    L += [f"| {g} | {v} |" for g, v in s["sample_counts"].items()]
    L += ["", "## Errors against the reference", "",
          "Relative errors of omega (points both call an oscillation) and s_kink (both call "
          "a kink). *kink wrong*: points whose kink flag differs from the reference's; "
          "*regime*: points whose regime differs; *unres.*: `unresolved`. For exact, "
          "*err > est.*: points whose error exceeds the method's own `rel_error` estimate, "
          "/ those of them with an error above 1e-13 (and the largest error / estimate).", ""]
    methods = list(dict.fromkeys(r["method"] for r in s["errors"]))
    for m in methods:
        rows = [r for r in s["errors"] if r["method"] == m]
        est = "n_error_above_estimate" in rows[0]
        L += [f"### {m}", "",
              "| subset | n | omega n | omega median | omega max | s_kink n | s_kink median | "
              "s_kink max | kink wrong | regime | unres. |" + (" err > est. |" if est else ""),
              "|---|" + "---|" * (10 + est)]
        for r in rows:
            L.append(f"| {r['group']} | {r['n']} | {r['n_omega']} | {fmt(r['median_omega'])} | "
                     f"{fmt(r['max_omega'])} | {r['n_s_kink']} | {fmt(r['median_s_kink'])} | "
                     f"{fmt(r['max_s_kink'])} | {r['kink_flag_wrong']} | "
                     f"{r['regime_mismatch']} | {r['unresolved']} |"
                     + (f" {r['n_error_above_estimate']} / "
                        f"{r['n_error_above_estimate_and_1e-13']} ({fmt(r['max_error_over_estimate'])}) |"
                        if est else ""))
        L.append("")
    L.append(f"Elapsed {s['elapsed_s']:.0f} s (mpmath this run {s['mp_seconds_this_run']:.0f} s).")
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    sys.exit(main())
