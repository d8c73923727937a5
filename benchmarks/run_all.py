"""Run the whole kinkmap benchmark study and write results/benchmark_summary.md.

    python benchmarks/run_all.py            # the full study, 13-21 min on 2 shared cores
    python benchmarks/run_all.py --quick    # smoke run into results/quick/ (3-6 minutes)
    python benchmarks/run_all.py --summary-only   # rebuild the summary from the JSON files

Each part runs in its own process, in this order (each also runs alone):

* reference_sample.py: the mpmath reference on 2,175 stratified grid points (resumable:
  a complete cache in results/ makes it a tabulation of kinkmap's errors against it;
  with --quick only that tabulation, from results/reference_sample.jsonl);
* peers.py: kinkmap beside CyRK, diffrax and scipy, one pinned CPU, side by side;
* rk4_study.py: RK4's fixed step and controlled default on the grid and the hard cases;
* work_precision.py: every method's time on the benchmark grid and its error against the
  mpmath sample; the headline 1000 x 1000 map; work_precision.png (with the peers);
* scaling.py: grid size, threads, memory, start-up;
* hard_cases.py: every named hard case against mpmath, in worker processes;
* kernels_ab.py REV: the exact kernels side by side with those of BASELINE_REV (before
  issue 13's changes), one thread, paired ratios, and both against the mpmath sample.

One failing part does not stop the others; the summary says which parts failed and
tabulates each target: measured, pass or miss, by how much and the measured cause.
Benchmarks are not tests: nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _common as C       # noqa: E402

PARTS = ("reference_sample", "peers", "rk4_study", "work_precision", "scaling", "hard_cases",
         "kernels_ab")
BASELINE_REV = "4519cf6"   # the exact kernels when issue 13 was opened (its "2x faster")
AB_RTOL = 1e-10
TARGET_RK4 = 1e-8


def part_command(part, out, quick):
    cmd = [sys.executable, str(HERE / f"{part}.py")]
    if part == "kernels_ab":
        cmd += [BASELINE_REV, "--rtol", f"{AB_RTOL:g}", "--json", str(out / "kernels_ab.json")]
        if quick:
            cmd += ["--quick", "--repeats", "3"]
        return cmd
    cmd += ["--out", str(out)]
    if part == "reference_sample" and quick:
        # no mpmath in a smoke run: kinkmap's errors against the full sample's cache
        return cmd + ["--no-compute", "--cache", str(C.RESULTS / "reference_sample.jsonl")]
    if quick:
        cmd.append("--quick")
    return cmd


def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--parts", nargs="+", choices=PARTS, default=None,
                    help="run only these parts (the summary uses whatever JSON is there)")
    ap.add_argument("--summary-only", action="store_true",
                    help="only rebuild benchmark_summary.md from the parts' JSON files")
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    parts = args.parts or list(PARTS)
    status = {}
    t0 = time.perf_counter()
    if not args.summary_only:
        for part in parts:
            cmd = part_command(part, out, args.quick)
            print(f"=== {' '.join(cmd)}  (load {os.getloadavg()[0]:.2f})", flush=True)
            t1 = time.perf_counter()
            if part == "kernels_ab":
                with open(out / f"kernels_ab_{BASELINE_REV}.txt", "w") as fh:
                    rc = subprocess.call(cmd, cwd=HERE.parent, stdout=fh)
            else:
                rc = subprocess.call(cmd, cwd=HERE.parent)
            status[part] = {"rc": rc, "seconds": time.perf_counter() - t1,
                            "load_average_after": os.getloadavg()[0]}
            print(f"=== {part}: rc {rc}, {status[part]['seconds']:.0f} s", flush=True)
        C.write_json(out / "run_all_status.json", {"parts": status, "quick": args.quick,
                                                   "total_s": time.perf_counter() - t0})
    elif (out / "run_all_status.json").exists():
        status = json.loads((out / "run_all_status.json").read_text())["parts"]
    path = write_summary(out, status, quick=args.quick)
    print(f"=== wrote {path} (total {time.perf_counter() - t0:.0f} s)")
    return 0 if all(s["rc"] == 0 for s in status.values()) else 1


# ------------------------------------------------------------------ the summary
def _load(out, name):
    p = out / f"{name}.json"
    if not p.exists():
        return None
    try:
        return json.loads(p.read_text())
    except json.JSONDecodeError:
        return None


def _num(x, d=3):
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if abs(x) >= 1e4:
        return f"{x:,.0f}"
    return f"{x:.{d}g}"


def _verdict(value, target, higher_is_better=True):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "not measured", ""
    ok = value >= target if higher_is_better else value <= target
    if ok:
        return "**pass**", ""
    if higher_is_better:
        return "**miss**", f"{value / target:.2f} of the target ({target / value:.2f}x short)"
    return "**miss**", f"{value / target:.2f}x the limit"


def _fx(x):
    """'12.3x' style, 3 significant digits."""
    return f"{x:.3g}x"


def _err(x):
    return "-" if x is None or not math.isfinite(x) else f"{x:.2g}"


def _load_of(d):
    """'load a-b' from a part's machine record (1-minute averages at start and end)."""
    if not d or "machine" not in d:
        return ""
    m = d["machine"]
    a = m.get("load_average_at_start", [math.nan])[0]
    b = (m.get("load_average_at_end") or [math.nan])[0]
    return f"load {a:.1f}-{b:.1f}"


def target_rows(parts):
    """(target, measured, verdict, by how much / measured cause) for every target."""
    wp, sc, hc, pe, rk, rs, ab = (parts.get(k) for k in (
        "work_precision", "scaling", "hard_cases", "peers", "rk4_study", "reference_sample",
        "kernels_ab"))
    rows = []
    # ------------------------------------------------ issue 13: exact 2x faster
    if ab and ab.get("methods", {}).get("exact"):
        e = ab["methods"]["exact"]
        g = {r["points"]: r for r in e["rows"]}
        mp_ = next((k for k in g if k.startswith("map c=0.01")), None)
        acc = e.get("accuracy") or {}
        main_ = g.get(mp_) or g["all"]
        speed = 1.0 / main_["new_over_old"]
        same_acc = (not acc) or (acc["new"]["max_omega"] <= max(acc["old"]["max_omega"], 1e-12)
                                 and acc["new"]["max_s_kink"] <= max(acc["old"]["max_s_kink"], 1e-12))
        v, how = _verdict(speed, 2.0)
        if v == "**pass**" and not same_acc:
            v = "**miss**"
        osc, kink = g.get("map: oscillation points"), g.get("map: kink points")
        cause = how
        if v != "**pass**":
            cause += (". The paired ratio itself moves with the load (other processes share the "
                      f"caches): docs/benchmarks.md. Per oscillation point of the map {_fx(1 / osc['new_over_old'])} "
                      f"({osc['old_s_per_point'] * 1e6:.2f} -> {osc['new_s_per_point'] * 1e6:.2f} us), "
                      f"per kink point {_fx(1 / kink['new_over_old'])} ({kink['old_s_per_point'] * 1e6:.2f}"
                      f" -> {kink['new_s_per_point'] * 1e6:.2f} us): the kink paths, "
                      f"{kink['n'] / (osc['n'] + kink['n']):.0%} of the map's points, take "
                      f"{kink['new_s_per_point'] * kink['n'] / (kink['new_s_per_point'] * kink['n'] + osc['new_s_per_point'] * osc['n']):.0%} "
                      "of its time now (docs/benchmarks.md, \"Where the exact method's time goes\")"
                      if osc and kink else "")
        acc_s = (f"; against the mpmath sample: omega max {_err(acc['old']['max_omega'])} -> "
                 f"{_err(acc['new']['max_omega'])}, s_kink max {_err(acc['old']['max_s_kink'])} -> "
                 f"{_err(acc['new']['max_s_kink'])}, errors above max(rel_error, 1e-13) "
                 f"{acc['old'].get('n_error_above_estimate_and_1e-13', '?')} -> "
                 f"{acc['new'].get('n_error_above_estimate_and_1e-13', '?')}" if acc else "")
        la = ab.get("load_average_before", [math.nan])[0], ab.get("load_average_after", [math.nan])[0]
        rows.append((f"exact >= 2x faster at the same accuracy than the kernels of {ab['rev']} "
                     f"(before issue 13), rtol {e['options'][0]:g}, one thread, side by side",
                     f"{_fx(speed)} on the c = 0.01 map ({main_['n']:,} points, "
                     f"{main_['old_s_per_point'] * 1e6:.2f} -> {main_['new_s_per_point'] * 1e6:.2f} us "
                     f"per point), {_fx(1 / g['all']['new_over_old'])} over the benchmark grid"
                     f"{acc_s}; load {la[0]:.1f}-{la[1]:.1f}", v, cause))
    # ------------------------------------------------ issue 13: 100x the fastest compiled peer
    if pe and pe["results"].get("oscillation ladder"):
        lad = pe["results"]["oscillation ladder"]["rows"]
        ex = next((r for r in lad if r["mode"] == "exact" and r["rtol"] == pe["main_rtol"]), None)
        def paired(b):
            return sorted(a / e_ for a, e_ in zip(b["samples"], ex["samples"]))[len(b["samples"]) // 2]
        best, closest = None, None
        for fam in dict.fromkeys(r["family"] for r in lad):
            if fam.startswith("kinkmap") or "scipy" in fam or "pysolve" in fam:
                continue            # compiled peers only (scipy and pysolve_ivp call Python)
            fin = [r for r in lad if r["family"] == fam and r["omega_failed"] == 0
                   and math.isfinite(r["max_omega"])]
            sel = [r for r in fin if r["max_omega"] <= ex["max_omega"]]
            if fin:
                c_ = min(fin, key=lambda r: r["max_omega"])
                if closest is None or c_["max_omega"] < closest["max_omega"]:
                    closest = c_
            if not sel:
                continue
            b = min(sel, key=lambda r: r["seconds_per_point"])
            if best is None or paired(b) < best[0]:
                best = (paired(b), b)
        if best is None and closest is not None:
            ratio = paired(closest)
            v, how = _verdict(ratio, 100.0)
            rows.append((">= 100x faster per oscillation point than the fastest compiled peer at "
                         "equal or better error, one thread, side by side",
                         f"no compiled peer reaches exact's max error {_err(ex['max_omega'])} in the "
                         f"ladder; the most accurate, {closest['peer']} ({closest['mode']}) at rtol "
                         f"{closest['rtol']:g}, max error {_err(closest['max_omega'])}, takes "
                         f"{_fx(ratio)} exact's time; {_load_of(pe)}", v, how))
        if best:
            ratio, b = best
            v, how = _verdict(ratio, 100.0)
            at_main = next((r for r in lad if r["family"] == b["family"] and r["rtol"] == pe["main_rtol"]), None)
            cause = how
            if v != "**pass**":
                cause += (f". For 100x exact would have to take {b['seconds_per_point'] / 100 * 1e6:.2f} us "
                          f"per oscillation point against {ex['seconds_per_point'] * 1e6:.2f} us; the "
                          f"peer takes {b['steps_median']:.0f} steps of a 12-stage method over one known "
                          "half period; exact's classification and quadrature: docs/benchmarks.md, "
                          "\"Against the compiled peers\"")
            rows.append((f">= 100x faster per oscillation point than the fastest compiled peer "
                         f"at equal or better error (max omega error over "
                         f"{pe['results']['oscillation ladder']['n_points']} oscillation points), one "
                         "thread, side by side",
                         f"{_fx(ratio)}: {b['peer']} ({b['mode']}) needs rtol {b['rtol']:g} for max "
                         f"error {_err(b['max_omega'])} <= exact's {_err(ex['max_omega'])} "
                         f"(rtol {pe['main_rtol']:g}): {b['seconds_per_point'] * 1e6:.3g} us against "
                         f"{ex['seconds_per_point'] * 1e6:.3g} us"
                         + (f"; at rtol {pe['main_rtol']:g} it takes {at_main['seconds_per_point'] * 1e6:.3g} us "
                            f"({_fx(1 / at_main['exact_over_peer'])} exact's time) with max error "
                            f"{_err(at_main['max_omega'])}" if at_main and "exact_over_peer" in at_main else "")
                         + f"; {_load_of(pe)}", v, cause))
    # ------------------------------------------------ issue 13: the map at rtol 1e-10, 2e6 points/s
    if wp:
        m = wp["map"]
        shape = "x".join(str(x) for x in m["shape"])
        r10 = m["exact_full_rtol1e-10"]
        e10 = r10["omega_error_nondegenerate"]
        ko = m["exact_kink_only"]
        n = m["points"]
        t10 = n / r10["points_per_second"]
        tko = n / ko["points_per_second"]
        rate = r10["points_per_second"]
        v, how = _verdict(rate, 2e6)
        if e10["max"] > 1e-10:
            v = "**miss**"
        thr = _thread_speedup(sc, "exact", "default outputs, rtol 1e-10")
        cause = how
        if v != "**pass**":
            cause += (f". Measured split at rtol 1e-10, wall time per point on both cores: "
                      f"classification (the kink-only map) {tko / n * 1e6:.3f} us, quadratures "
                      f"{(t10 - tko) / n * 1e6:.3f} us"
                      + (f"; two threads give {thr:.2f}x one (scaling.py)" if thr else "")
                      + _load_note(wp["machine"]) + " docs/benchmarks.md, \"Where the exact "
                      "method's time goes\"")
        rows.append((f"exact: the {shape} (sigma1, D) map at rtol 1e-10 >= 2,000,000 points/s on "
                     "the 2 cores, omega error <= 1e-10",
                     f"{rate:,.0f} points/s, max omega error {_err(e10['max'])} against rtol 1e-15 "
                     f"on {e10['n']:,} non-degenerate oscillation points; {_load_of(wp)}", v, cause))
    # ------------------------------------------------ issue 13: RK4 controlled default
    if rk:
        grid = [r for r in rk["grid"] if r["mode"] == "controlled"]
        dflt = next((r for r in grid if r["value"] == 1e-9), None)
        hard = [e for e in rk["hard_cases"] if not e["degenerate"]]
        herr = [(e["methods"][0]["rel_error"], e["name"]) for e in hard if e["methods"][0]["regime_ok"]]
        hwrong = [e["name"] for e in hard if not e["methods"][0]["regime_ok"]]
        hmax = max(herr) if herr else (math.nan, "-")
        if dflt:
            gmax = max(dflt["max_rel_error_omega"], dflt["max_rel_error_s_kink"])
            ms = dflt.get("mpmath_sample", {})
            smax = max(ms.get("max_omega", math.nan), ms.get("max_s_kink", math.nan))
            rate = _best_rate(sc, "rk4", "default outputs (controlled)")
            rate = rate[0] if rate else dflt["points_per_second"]
            ok = (hmax[0] <= TARGET_RK4 and not hwrong and gmax <= TARGET_RK4
                  and (not ms or smax <= TARGET_RK4) and dflt["kink_wrong"] == 0
                  and dflt["unresolved"] == 0 and rate >= 1e5)
            misses = []
            if hmax[0] > TARGET_RK4 or hwrong:
                misses.append(f"hard case {hmax[1]}: {_err(hmax[0])}" + (f"; wrong regime: {hwrong}" if hwrong else ""))
            if gmax > TARGET_RK4:
                misses.append(f"grid max {_err(gmax)} ({len(rk.get('default_misses', []))} points above "
                              f"1e-8, rk4_study.md lists them with their condition numbers)")
            if ms and smax > TARGET_RK4:
                misses.append(f"mpmath sample max {_err(smax)}: docs/rk4.md, \"Where it still misses\"")
            if rate < 1e5:
                misses.append(f"{rate:,.0f} points/s ({1e5 / rate:.2f}x short){_load_note(rk['machine'])}")
            rows.append(("RK4 controlled default (rtol 1e-9): relative error <= 1e-8 on omega and "
                         "s_kink on every named hard case not within 1e-6 of a degeneracy and on the "
                         "benchmark grid, no wrong kink flag, no `unresolved`, >= 100,000 points/s on "
                         "the 2 cores",
                         f"hard cases: max {_err(hmax[0])} over {len(hard)}; grid ({dflt['points']:,} "
                         f"points, against exact at rtol {rk['reference_rtol']:g}): omega max "
                         f"{_err(dflt['max_rel_error_omega'])}, s_kink max {_err(dflt['max_rel_error_s_kink'])}"
                         + (f"; mpmath sample ({ms['n']:,} points): omega max {_err(ms['max_omega'])}, "
                            f"s_kink max {_err(ms['max_s_kink'])}" if ms else "")
                         + f"; wrong kink flags {dflt['kink_wrong']}, unresolved {dflt['unresolved']}; "
                         f"{rate:,.0f} points/s (scaling.py, 1e5-point map; {_load_of(sc or rk)})",
                         "**pass**" if ok else "**miss**", "; ".join(misses)))
    # ------------------------------------------------ issue 13: rel_error honest
    if rs:
        for e in rs["errors"]:
            if e["group"] != "all" or not e["method"].startswith("exact") or \
                    "n_error_above_estimate_and_1e-13" not in e:
                continue
            k = e["n_error_above_estimate_and_1e-13"]
            rows.append((f"{e['method']}: `rel_error` bounds the error (error <= max(rel_error, "
                         "1e-13)) on the mpmath sample",
                         f"{k} of {e['n']:,} points above; largest error / estimate "
                         f"{_err(e['max_error_over_estimate'])}; omega max {_err(e['max_omega'])}, "
                         f"s_kink max {_err(e['max_s_kink'])}",
                         "**pass**" if k == 0 else "**miss**", ""))
    # ------------------------------------------------ earlier targets
    if wp:
        m = wp["map"]
        full = m["exact_full_default"]
        e = full["omega_error_nondegenerate"]
        v, how = _verdict(full["points_per_second"], 1e6)
        rows.append((f"exact at its default rtol 1e-12: >= 1,000,000 points/s on the {shape} map",
                     f"{full['points_per_second']:,.0f} points/s, max omega error {_err(e['max'])}",
                     v, how))
        ratio = wp.get("dop853_ratio") or {}
        if ratio:
            sp = ratio["speedup_same_points_default"]
            v, how = _verdict(sp, 1000)
            rows.append(("exact >= 1000x faster per point than scipy DOP853 at rtol=1e-10",
                         f"{sp:,.0f}x on the same {ratio['n_points']} points (DOP853 "
                         f"{ratio['dop853_rtol1e-10_seconds_per_point'] * 1e3:.2f} ms, exact "
                         f"{ratio['exact_default_same_points_seconds_per_point'] * 1e6:.2f} us per point)",
                         v, how))
        big = _best_rate(sc, "ebm", "regime, omega")
        ebm = big[0] if big and big[1] >= m["points"] else m["ebm_omega_only"]["points_per_second"]
        v, how = _verdict(ebm, 3e7)
        rows.append(("EBM >= 30,000,000 points/s",
                     f"{ebm:,.0f} points/s" + (f" at {big[1]:,} points" if big else "")
                     + f"; kernel on flat arrays {m['ebm_kernel_flat']['points_per_second']:,.0f}",
                     v, how + (_load_note(wp["machine"]) if v != "**pass**" else "")))
        f1 = wp["fig1"]
        d = f1.get("h=0.05")
        if d:
            ok = d["rel_error_vs_mpmath"] <= 1e-6 and d["points_per_second"] >= 5e4
            rows.append(("RK4 at the seed's h=0.05: omega error <= 1e-6 at the Figure 1 point at "
                         ">= 50,000 points/s",
                         f"error {_err(d['rel_error_vs_mpmath'])}, {d['points_per_second']:,.0f} "
                         "points/s on copies of the point", "**pass**" if ok else "**miss**", ""))
        sp = m["kink_only_speedup"]
        v, how = _verdict(sp, 2.0)
        rows.append(("kink-only map >= 2x faster than the full exact map",
                     f"{sp:.2f}x ({m['exact_kink_only']['points_per_second']:,.0f} points/s; kink "
                     f"flags differing from the reference {m['exact_kink_only']['kink_mismatch_vs_reference']})",
                     v, how))
    if sc:
        mem = [r for r in sc["rows"] if r["study"] == "peak memory (1e8 target)"]
        if mem:
            r = mem[0]
            v, how = _verdict(r["peak_rss_MB"], sc["memory_limit_MB"], higher_is_better=False)
            if r["grid_points"] < 1e8:
                v += " (not the 1e8 run)"
            rows.append(("peak memory of the 1e8-point chunked sweep to netCDF < 1.5 GB",
                         f"{_num(r['peak_rss_MB'])} MB for {r['grid_points']:,} points, "
                         f"{_num(r['seconds_median'])} s", v, how))
        for state, limit in (("cold", 60.0), ("warm", 10.0)):
            cli = [r for r in sc["rows"] if r["study"] == "start-up" and r["method"] == "cli"
                   and state in r["outputs"]]
            if cli and isinstance(cli[0]["seconds_median"], float) and math.isfinite(cli[0]["seconds_median"]):
                v, how = _verdict(cli[0]["seconds_median"], limit, higher_is_better=False)
                rows.append((f"`kinkmap run` from a {state} cache < {limit:g} s",
                             f"{cli[0]['seconds_median']:.1f} s wall", v, how))
    return rows


def write_summary(out: Path, status, quick=False) -> Path:
    names = ("work_precision", "scaling", "hard_cases", "peers", "rk4_study",
             "reference_sample", "kernels_ab")
    parts = {k: _load(out, k) for k in names}
    if parts["reference_sample"] is None and out != C.RESULTS:
        parts["reference_sample"] = _load(C.RESULTS, "reference_sample")
    wp, sc, hc, pe = parts["work_precision"], parts["scaling"], parts["hard_cases"], parts["peers"]
    machine = next((d["machine"] for d in parts.values() if d and "machine" in d), None)
    L = ["# kinkmap benchmark summary", ""]
    if quick or any(d and d.get("quick") for d in parts.values()):
        L += ["> **Quick smoke run** (`--quick`): small grids, few points and rounds; the "
              "figures below are NOT the study's numbers (run `python benchmarks/run_all.py`).", ""]
    if machine:
        L += [C.machine_md(machine), ""]
    loads = {k: _load_of(d) for k, d in parts.items() if d and "machine" in d}
    if loads:
        L += ["1-minute load average at the start and end of each part (2 CPUs, shared with "
              "other work; only the side-by-side ratios are insensitive to it): "
              + "; ".join(f"{k} {v}" for k, v in loads.items()) + ".", ""]
    L += ["Command: `python benchmarks/run_all.py` (parts: " + ", ".join(f"`{p}.py`" for p in PARTS)
          + f"; `kernels_ab.py {BASELINE_REV} --rtol {AB_RTOL:g}`). Warm timings: one untimed call "
          "first (its time is reported as the first-call / compile time), then the median of >= 5 "
          "repeats (peers: 7 rotated rounds). Errors against the mpmath reference sample of "
          "`reference_sample.py` unless a row says otherwise.", ""]
    if status:
        bad = {k: v for k, v in status.items() if v["rc"] != 0}
        L += ["Parts: " + ", ".join(f"{k} {v['seconds']:.0f} s (rc {v['rc']})"
                                    for k, v in status.items()) + ".", ""]
        if bad:
            L += [f"> **Failed parts**: {', '.join(bad)}; their figures below are missing or stale.", ""]
    L += ["## Target figures", "", "| target | measured | verdict | by how much / measured cause |",
          "|---|---|---|---|"]
    for t, meas, v, cause in target_rows(parts):
        L.append(f"| {t} | {meas} | {v} | {cause} |")
    L.append("")
    rs = parts["reference_sample"]
    if rs:
        sc_ = rs["self_check"]
        L += ["## The reference", "",
              f"`reference_sample.py`: {rs['n_sample']:,} of the {rs['n_grid']:,} benchmark-grid "
              f"points, stratified (every family's rectangle, every kink-boundary and separatrix "
              f"band), by mpmath at dps {rs['dps']}; {sc_['n']} of them again at dps "
              f"{sc_['dps'][1]}: largest relative difference {_err(sc_['max_rel_diff'])}, "
              f"{sc_['regime_disagreements']} regime disagreements. Per subset: "
              "`reference_sample.md`.", ""]
    if wp:
        L += ["## Work against precision", "",
              f"Time per point: warm median on the {wp['grid_points']:,}-point benchmark grid, all "
              f"cores (scipy: looped on {wp['dop853_ratio'].get('n_points', '?')} sample points). "
              f"Errors: relative, on the {wp['reference']['points']:,}-point mpmath sample (omega "
              "where both say oscillation, s_kink where both say kink); *kink wrong*, *regime*, "
              "*unres.*: sample points. Figure: `work_precision.png`; per subset: "
              "`work_precision_by_subset.csv`.", "",
              "| method | setting | s/point | points/s | median omega err | max omega err | "
              "max s_kink err | kink wrong | regime | unres. | first call s |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in wp["rows"]:
            L.append(f"| {r['method']} | {r['setting']} | {r['seconds_per_point']:.3g} | "
                     f"{_num(r['points_per_second'])} | {_num(r['median_rel_error_omega'])} | "
                     f"{_num(r['max_rel_error_omega'])} | {_num(r['max_rel_error_s_kink'])} | "
                     f"{r['kink_wrong']} | {r['regime_mismatch']} | {r['unresolved']} | "
                     f"{_num(r['first_call_seconds'])} |")
        L.append("")
    if pe and pe["results"].get("oscillation"):
        res = pe["results"]["oscillation"]
        L += ["## Side by side with the peers (one thread, per oscillation point)", "",
              f"`peers.py`: {res['n_points']} oscillation points of the sample's rectangles, rtol "
              f"{pe['main_rtol']:g}, one pinned CPU, {pe['rounds']} rotated rounds; load "
              f"{res['load_average_before'][0]:.1f} before, {res['load_average_after'][0]:.1f} after. "
              "*lower bound*: one known half period, no event search. Full tables and the "
              "ladder: `peers.md`.", "",
              "| method | mode | us / point | max omega error | x exact's time |", "|---|---|---:|---:|---:|"]
        for r in res["rows"]:
            ratio = r.get("exact_over_peer")
            L.append(f"| {r['peer']} | {r['mode']} | {r['seconds_per_point'] * 1e6:.3g} | "
                     f"{_err(r['max_omega'])} | {_fx(1 / ratio) if ratio else '-'} |")
        L.append("")
    if sc:
        st = sc.get("startup", {})
        cold, warm = st.get("first calls cold"), st.get("first calls warm")
        if cold or warm:
            L += ["## Compile time (apart from the warm timings)", "",
                  "A fresh process: `import kinkmap`, then the first call of each entry point "
                  "(seconds; cold = empty NUMBA_CACHE_DIR; warm = the same cache reused).", "",
                  "| step | cold s | warm s |", "|---|---:|---:|"]
            for k in [k for k in (cold or warm) if k not in ("rc", "wall_s")]:
                c_, w_ = (cold or {}).get(k), (warm or {}).get(k)
                L.append(f"| {k} | {_num(c_) if c_ is not None else '-'} | "
                         f"{_num(w_) if w_ is not None else '-'} |")
            L.append(f"| process wall time | {_num((cold or {}).get('wall_s'))} | "
                     f"{_num((warm or {}).get('wall_s'))} |")
            L.append("")
    if hc:
        L += ["## Hard cases", "", "Full table: `hard_cases.md`.", "",
              "| method | stable | right regime | max rel. error | worst case |", "|---|---:|---:|---:|---|"]
        labels = list(dict.fromkeys(mm["method"] for e in hc["cases"] for mm in e["methods"]))
        for lab in labels:
            cells = [(e, mm) for e in hc["cases"] for mm in e["methods"] if mm["method"] == lab]
            errs = [(mm["rel_error"], e["name"]) for e, mm in cells
                    if isinstance(mm["rel_error"], float) and math.isfinite(mm["rel_error"])]
            worst = max(errs) if errs else (math.nan, "-")
            L.append(f"| {lab} | {sum(mm['stable'] for _, mm in cells)}/{len(cells)} | "
                     f"{sum(bool(mm['regime_ok']) for _, mm in cells)}/{len(cells)} | "
                     f"{_num(worst[0])} | {worst[1]} |")
        L.append("")
    path = out / "benchmark_summary.md"
    path.write_text("\n".join(L) + "\n")
    return path


def _load_note(machine):
    if not machine:
        return ""
    la = machine.get("load_average_at_start") or [0]
    nproc = machine.get("nproc") or 1
    if la[0] > 0.5 * nproc:
        return (f" The machine was busy (load average {la[0]:.1f} on {nproc} CPUs at the start "
                "of the part), which alone can explain a shortfall of parallel kernels.")
    return ""


def _thread_speedup(sc, method, outputs):
    if not sc:
        return None
    rows = [r for r in sc["rows"] if r["study"] == "threads" and r["method"] == method
            and r["outputs"] == outputs]
    one = [r for r in rows if r["threads"] == 1]
    many = [r for r in rows if isinstance(r["threads"], int) and r["threads"] > 1]
    if one and many:
        return many[-1]["points_per_second"] / one[0]["points_per_second"]
    return None


def _best_rate(sc, method, outputs):
    """Points per second at the largest grid of the grid-size study (throughput at scale)."""
    if not sc:
        return None
    rows = [r for r in sc["rows"] if r["study"] == "grid size" and r["method"] == method
            and r["outputs"] == outputs]
    if not rows:
        return None
    r = max(rows, key=lambda r: r["grid_points"])
    return r["points_per_second"], r["grid_points"]


if __name__ == "__main__":
    sys.exit(main())
