"""RK4's two modes against the exact method: errors, convergence orders, speed.

    python benchmarks/rk4_study.py [--quick] [--out DIR]

Writes rk4_study.md and rk4_study.json to results/ (results/quick/ with --quick).

* Reference: the exact method at rtol 1e-13 (its own accuracy is checked against mpmath
  in tests/solvers/test_hard_cases.py and tests/solvers/test_exact.py); value errors only where its own
  error estimate is <= 1e-12 (``_common.REF_TRUST``). On the named hard cases the
  mpmath values of results/hard_cases.json (dps 60) are shown beside it where present.
* Modes: the fixed step ``h`` (the seed's method, h = 0.05 the old default) and the
  controlled mode (``h = 0``, the default: step doubling to ``rtol`` in the Sundman
  time of ``kinkmap._kernels._rk4``).
* Per setting, on the benchmark grid (``_common.benchmark_points``): max and median
  relative error of omega and s_kink, wrong kink flags, regimes that differ,
  ``unresolved`` points, points per second (warm, all threads, median of repeats) and the
  load average while it ran (the machine is shared).
* Convergence orders: slope of log(median error) against log(h) (fixed) and against
  log(rtol) and log(mean double steps) (controlled), by least squares
  (scipy.stats.linregress).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import linregress

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C        # noqa: E402
import hard_cases as HC    # noqa: E402
import reference_sample as RS  # noqa: E402

REF_RTOL = 1e-13
TARGET = 1e-8
DEGENERATE = "+-1e-6"      # hard-case groups within 1e-6 of a degeneracy (targets exempt)


def settings(quick):
    fixed = [0.1, 0.05, 0.02, 0.01] if quick else [0.2, 0.1, 0.05, 0.02, 0.01, 0.005]
    controlled = [1e-7, 1e-9, 1e-11] if quick else [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
    return fixed, controlled


def _flat(P, idx=None):
    keys = ("D", "sigma1", "c", "J", "r")
    return [np.ascontiguousarray(P[k] if idx is None else P[k][idx]) for k in keys]


def _steps(P, rtol):
    """Double steps per point of the controlled mode (the kernel's work counter)."""
    from kinkmap._kernels import _rk4
    arr = _flat(P)
    n = arr[0].size
    reg = np.empty(n, np.int8)
    om, sk, kmin, kmax, steps = (np.empty(n) for _ in range(5))
    _rk4.rk4c_batch(*arr, rtol, 2000.0, reg, om, sk, kmin, kmax, steps)
    return steps


def sample_errors(mref, opts):
    """Errors of one RK4 setting against the mpmath reference sample (all its points)."""
    res = C.run_method("rk4", *RS.sample_arrays(mref), opts)
    return RS.stats(mref, res, mref["trusted"], np.ones(mref["regime"].size, bool))


def grid_study(P, ref, fixed, controlled, repeats, log, mref=None):
    rows = []
    n = P["D"].size
    for mode, ladder in (("fixed", fixed), ("controlled", controlled)):
        for val in ladder:
            opts = {"h": val} if mode == "fixed" else {"rtol": val}
            load0 = os.getloadavg()[0]
            tm, res = C.time_warm(lambda o=opts: C.run_method("rk4", *_flat(P), o),
                                  repeats=repeats, min_repeats=2, budget=10.0)
            load1 = os.getloadavg()[0]
            st = C.error_stats(ref, res)
            valid = ref["regime"] != C.INVALID
            row = {"mode": mode, "setting": f"h={val:g}" if mode == "fixed" else f"rtol={val:g}",
                   "value": val, **st,
                   "kink_wrong": int(np.sum(valid & ((ref["regime"] == C.KINK)
                                                     != (res["regime"] == C.KINK)))),
                   "regime_differs": int(np.sum(valid & (ref["regime"] != res["regime"]))),
                   "unresolved": int(np.sum(res["regime"] == C.UNRESOLVED)),
                   "points": n, "points_per_second": n / tm.median, "timing": tm.as_dict(),
                   "load_average_1min": [load0, load1]}
            if mode == "controlled":
                row["mean_double_steps"] = float(np.mean(_steps(P, val)[valid]))
            if mref is not None:
                row["mpmath_sample"] = sample_errors(mref, opts)
            rows.append(row)
            log(f"  {mode:>10s} {row['setting']:>10s}: omega max {st['max_rel_error_omega']:.2e} "
                f"med {st['median_rel_error_omega']:.2e}, s_kink max "
                f"{st['max_rel_error_s_kink']:.2e} med {st['median_rel_error_s_kink']:.2e}, "
                f"kink wrong {row['kink_wrong']}, unresolved {row['unresolved']}, "
                f"{row['points_per_second']:,.0f} pts/s (load {load0:.1f}-{load1:.1f})")
    return rows


def conditioning(P, ref, res, rtol, log):
    """Where the default misses the target: the condition number of the value (omega or
    s_kink) with respect to D, |d ln value / d ln D| by central differences of the exact
    method (rtol 1e-13, D (1 +- 1e-6)), and the error over it (a backward error in D)."""
    valid = ref["regime"] != C.INVALID
    err = np.full(P["D"].size, np.nan)
    for key, code in (("omega", C.OSC), ("s_kink", C.KINK)):
        both = valid & ref["trusted"] & (ref["regime"] == code) & (res["regime"] == code)
        err[both] = C.rel_error(res[key][both], ref[key][both])
    idx = np.flatnonzero(err > TARGET)
    out = []
    if idx.size == 0:
        return out
    d = 1e-6
    vals = []
    for sgn in (1, -1):
        Q = {k: P[k][idx].copy() for k in ("D", "sigma1", "c", "J", "r")}
        Q["D"] = Q["D"] * (1 + sgn * d)
        vals.append(C.run_method("exact", *_flat(Q), {"rtol": REF_RTOL}))
    for j, i in enumerate(idx):
        key = "omega" if ref["regime"][i] == C.OSC else "s_kink"
        v0 = ref[key][i]
        dv = (vals[0][key][j] - vals[1][key][j]) / (2 * d * v0)
        cond = abs(dv)
        out.append({"index": int(i), "subset": str(P["subset"][i]), "family": str(P["family"][i]),
                    "D": float(P["D"][i]), "sigma1": float(P["sigma1"][i]), "c": float(P["c"][i]),
                    "J": float(P["J"][i]), "r": float(P["r"][i]), "value": key,
                    "rel_error": float(err[i]), "condition_D": cond,
                    "error_over_condition": float(err[i] / cond) if cond > 0 else math.inf})
    worst = max(o["error_over_condition"] for o in out)
    log(f"  rtol {rtol:g}: {len(out)} points above {TARGET:g}; condition numbers "
        f"{min(o['condition_D'] for o in out):.3g}..{max(o['condition_D'] for o in out):.3g}, "
        f"error / condition at most {worst:.2e}")
    return out


def fit(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(y) & (y > 0)
    if ok.sum() < 2:
        return {"slope": math.nan, "r": math.nan, "points": int(ok.sum())}
    lr = linregress(np.log(x[ok]), np.log(y[ok]))
    return {"slope": float(lr.slope), "r": float(lr.rvalue), "points": int(ok.sum())}


def orders(rows):
    out = {}
    fx = [r for r in rows if r["mode"] == "fixed"]
    ct = [r for r in rows if r["mode"] == "controlled"]
    for key in ("omega", "s_kink"):
        out[f"fixed: median {key} error vs h"] = fit([r["value"] for r in fx],
                                                      [r[f"median_rel_error_{key}"] for r in fx])
        out[f"fixed: max {key} error vs h"] = fit([r["value"] for r in fx],
                                                   [r[f"max_rel_error_{key}"] for r in fx])
        out[f"controlled: median {key} error vs rtol"] = fit(
            [r["value"] for r in ct], [r[f"median_rel_error_{key}"] for r in ct])
        # error against the work: N double steps ~ 1/(mean step); order q: error ~ N^-q
        out[f"controlled: median {key} error vs 1/mean double steps"] = fit(
            [1.0 / r["mean_double_steps"] for r in ct], [r[f"median_rel_error_{key}"] for r in ct])
    return out


def hard_case_study(quick, controlled_default, log):
    import kinkmap
    mp_refs = {}
    path = C.RESULTS / "hard_cases.json"
    if path.exists():
        for case in json.loads(path.read_text())["cases"]:
            if case.get("reference"):
                mp_refs[case["name"]] = case["reference"]
    settings_ = [("controlled (default)", {}), ("fixed h=0.05", {"h": 0.05}),
                 ("fixed h=0.005", {"h": 0.005})]
    out = []
    for case in HC.cases(quick):
        p = case["p"]
        kw = dict(c=p["c"], J=p["J"], r=p["r"])
        ref = kinkmap.orbit(p["D"], p["sigma1"], method="exact", rtol=REF_RTOL, **kw)
        refval = ref.omega if ref.regime == "oscillation" else ref.s_kink
        mp = mp_refs.get(case["name"])
        entry = {**case, "reference": {"regime": ref.regime, "omega": ref.omega,
                                       "s_kink": ref.s_kink, "rel_error": ref.rel_error},
                 "mpmath": mp, "degenerate": case["group"].endswith(DEGENERATE), "methods": []}
        for label, opts in settings_:
            res = kinkmap.orbit(p["D"], p["sigma1"], method="rk4", **opts, **kw)
            val = res.omega if res.regime == "oscillation" else res.s_kink
            err = abs(val - refval) / abs(refval) if res.regime == ref.regime and \
                math.isfinite(refval) and refval != 0 else math.nan
            entry["methods"].append({"method": label, "regime": res.regime, "value": val,
                                     "rel_error": err, "regime_ok": res.regime == ref.regime})
        out.append(entry)
        m0 = entry["methods"][0]
        log(f"  {case['name'][:70]:70s} {ref.regime:>11s} controlled {m0['regime']:>11s} "
            f"err {m0['rel_error']:.2e}")
    return out


def write_md(path, info, rows, ords, hard, missed, ratios, default_rtol):
    L = ["# RK4: the fixed step and the controlled mode against the exact method", "",
         C.machine_md(info), "",
         f"Reference: the exact method at rtol {REF_RTOL:g}, values only where its own error "
         f"estimate is <= {C.REF_TRUST:g}. Target of the controlled default (issue 13): "
         f"relative error <= {TARGET:g} on omega and s_kink, no wrong kink flag, no "
         "`unresolved`, >= 1e5 points/s on the 2 cores. Points/s are warm medians over all "
         "threads on a shared machine: the 1-minute load average before and after each "
         "setting is shown.", "",
         "## Benchmark grid", "",
         "| mode | setting | omega max | omega median | s_kink max | s_kink median | wrong kink "
         "flags | regime differs | unresolved | double steps/point | points/s | load |",
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        L.append(f"| {r['mode']} | {r['setting']} | {r['max_rel_error_omega']:.2e} | "
                 f"{r['median_rel_error_omega']:.2e} | {r['max_rel_error_s_kink']:.2e} | "
                 f"{r['median_rel_error_s_kink']:.2e} | {r['kink_wrong']} | "
                 f"{r['regime_differs']} | {r['unresolved']} | "
                 f"{r.get('mean_double_steps', math.nan):.0f} | {r['points_per_second']:,.0f} | "
                 f"{r['load_average_1min'][0]:.1f}-{r['load_average_1min'][1]:.1f} |")
    L += ["", f"{rows[0]['points']} points, {rows[0]['n_reference_untrusted']} of them without "
          "a trusted reference value.", ""]
    if all("mpmath_sample" in r for r in rows):
        n_s = rows[0]["mpmath_sample"]["n"]
        L += ["## Against the mpmath reference sample", "",
              f"The same settings on the {n_s} points of `reference_sample.py` (dps 60; every "
              "regime, the kink-boundary and separatrix bands down to 1e-4):", "",
              "| mode | setting | omega max | omega median | s_kink max | s_kink median | "
              "wrong kink flags | regime differs | unresolved |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in rows:
            m = r["mpmath_sample"]
            L.append(f"| {r['mode']} | {r['setting']} | {m['max_omega']:.2e} | "
                     f"{m['median_omega']:.2e} | {m['max_s_kink']:.2e} | "
                     f"{m['median_s_kink']:.2e} | {m['kink_flag_wrong']} | "
                     f"{m['regime_mismatch']} | {m['unresolved']} |")
        L.append("")
    L += ["## Convergence orders (least-squares slopes)", "",
          "| fit | slope | r | points |", "|---|---:|---:|---:|"]
    for k, v in ords.items():
        L.append(f"| {k} | {v['slope']:.2f} | {v['r']:.4f} | {v['points']} |")
    L += ["", f"## Where the default (rtol {default_rtol:g}) misses {TARGET:g} on the grid", "",
          f"{len(missed)} points. Condition number = |d ln value / d ln D| (exact method, "
          "central differences); error / condition = the relative change of D that would "
          "explain the error (a backward error).", ""]
    if missed:
        L += ["| subset | family | D | sigma1 | value | rel. error | condition | error / "
              "condition |", "|---|---|---:|---:|---|---:|---:|---:|"]
        for o in sorted(missed, key=lambda o: -o["rel_error"]):
            L.append(f"| {o['subset']} | {o['family']} | {o['D']:.6g} | {o['sigma1']:.6g} | "
                     f"{o['value']} | {o['rel_error']:.2e} | {o['condition_D']:.3g} | "
                     f"{o['error_over_condition']:.2e} |")
    L += ["", "Time per point, same run: " + "; ".join(
        f"{k} {v:.2f}" for k, v in ratios.items() if k != "load_average_1min")
        + f" (load {ratios['load_average_1min']:.1f}).", ""]
    L += ["", "## Named hard cases (benchmarks/hard_cases.py)", "",
          "Relative error of omega (oscillation) or s_kink (kink) against the exact method "
          f"at rtol {REF_RTOL:g}; cases within 1e-6 of a degeneracy are marked (the target "
          "exempts them).", "",
          "| case | regime | " + " | ".join(m["method"] for m in hard[0]["methods"]) + " |",
          "|---|---|" + "---:|" * len(hard[0]["methods"])]
    for e in hard:
        cells = []
        for m in e["methods"]:
            cells.append(f"{m['rel_error']:.1e}" if m["regime_ok"] else f"**{m['regime']}**")
        L.append(f"| {e['name']}{' (degenerate)' if e['degenerate'] else ''} | "
                 f"{e['reference']['regime']} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(L) + "\n")


def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    t_start = time.perf_counter()

    def log(msg):
        print(f"[rk4_study {time.perf_counter() - t_start:6.1f}s] {msg}", flush=True)

    info = C.machine_info()
    fixed, controlled = settings(args.quick)
    P = C.benchmark_points(quick=args.quick)
    log(f"{P['D'].size} benchmark points; reference exact rtol={REF_RTOL:g}")
    ref = C.run_method("exact", *_flat(P), {"rtol": REF_RTOL})
    ref["trusted"] = np.where(np.isfinite(ref["rel_error"]), ref["rel_error"], np.inf) \
        <= C.REF_TRUST
    mref = RS.study_reference(out, args.quick)
    rows = grid_study(P, ref, fixed, controlled, 3 if args.quick else 5, log, mref)
    ords = orders(rows)
    import kinkmap
    default_rtol = kinkmap.METHODS["rk4"].defaults["rtol"]
    res_default = C.run_method("rk4", *_flat(P), {})
    missed = conditioning(P, ref, res_default, default_rtol, log)
    t_exact, _ = C.time_warm(lambda: C.run_method("exact", *_flat(P), {}), repeats=3,
                             min_repeats=2, budget=10.0)
    t_rk4, _ = C.time_warm(lambda: C.run_method("rk4", *_flat(P), {}), repeats=3,
                           min_repeats=2, budget=10.0)
    t_fix, _ = C.time_warm(lambda: C.run_method("rk4", *_flat(P), {"h": 0.05}), repeats=3,
                           min_repeats=2, budget=10.0)
    ratios = {"rk4 default / exact default (time per point)": t_rk4.median / t_exact.median,
              "rk4 default / rk4 h=0.05 (time per point)": t_rk4.median / t_fix.median,
              "load_average_1min": os.getloadavg()[0]}
    log(f"  time ratios: {ratios}")
    for k, v in ords.items():
        log(f"  order {k}: {v['slope']:.2f} (r {v['r']:.4f})")
    log("hard cases")
    hard = hard_case_study(args.quick, default_rtol, log)
    info["load_average_at_end"] = list(os.getloadavg())
    C.write_json(out / "rk4_study.json", {"machine": info, "quick": args.quick,
                                          "reference_rtol": REF_RTOL, "grid": rows,
                                          "orders": ords, "hard_cases": hard,
                                          "default_misses": missed, "time_ratios": ratios,
                                          "elapsed_s": time.perf_counter() - t_start})
    write_md(out / "rk4_study.md", info, rows, ords, hard, missed, ratios, default_rtol)
    log(f"wrote {out / 'rk4_study.md'}")


if __name__ == "__main__":
    main()
