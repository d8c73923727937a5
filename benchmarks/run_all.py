"""Run the whole kinkmap benchmark study and write results/benchmark_summary.md.

    python benchmarks/run_all.py            # full study, about 15-20 min on 2 cores
    python benchmarks/run_all.py --quick    # smoke run into results/quick/
    python benchmarks/run_all.py --summary-only   # rebuild the summary from the JSON files

Each part runs in its own process (work_precision.py, scaling.py, hard_cases.py; each
also runs alone), so one failing part does not stop the others; the summary says which
parts failed. Benchmarks are not tests: nothing here asserts, misses are reported.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _common as C       # noqa: E402

PARTS = ("work_precision", "scaling", "hard_cases")


def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS),
                    help="run only these parts (the summary uses whatever JSON is there)")
    ap.add_argument("--summary-only", action="store_true",
                    help="only rebuild benchmark_summary.md from the parts' JSON files")
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    status = {}
    t0 = time.perf_counter()
    if not args.summary_only:
        for part in args.parts:
            cmd = [sys.executable, str(HERE / f"{part}.py"), "--out", str(out)]
            if args.quick:
                cmd.append("--quick")
            print(f"=== {' '.join(cmd)}", flush=True)
            t1 = time.perf_counter()
            rc = subprocess.call(cmd, cwd=HERE.parent)
            status[part] = {"rc": rc, "seconds": time.perf_counter() - t1}
            print(f"=== {part}: rc {rc}, {status[part]['seconds']:.0f} s", flush=True)
    path = write_summary(out, status, quick=args.quick, total=time.perf_counter() - t0)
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


def write_summary(out: Path, status, quick=False, total=None) -> Path:
    wp = _load(out, "work_precision")
    sc = _load(out, "scaling")
    hc = _load(out, "hard_cases")
    machine = next((d["machine"] for d in (wp, sc, hc) if d), None)
    L = ["# kinkmap benchmark summary", ""]
    if quick or any(d and d.get("quick") for d in (wp, sc, hc)):
        L += ["> **Quick smoke run** (`--quick`): small grids and few points; the figures "
              "below are NOT the study's numbers (run `python benchmarks/run_all.py`).", ""]
    if machine:
        L += [C.machine_md(machine), ""]
        loads = [d["machine"].get("load_average_at_start", [0])[0] for d in (wp, sc, hc) if d]
        nproc = machine.get("nproc") or 1
        if loads and max(loads) > 0.5 * nproc:
            L += [f"> **The machine was busy**: 1-minute load average up to {max(loads):.1f} on "
                  f"{nproc} CPUs when the parts started (other processes were running). Parallel "
                  "timings are pessimistic; re-run on an idle machine for the final numbers.", ""]
    L += ["Command: `python benchmarks/run_all.py` (parts: `python benchmarks/work_precision.py`, "
          "`python benchmarks/scaling.py`, `python benchmarks/hard_cases.py`; `--quick` for a "
          "smoke run). Warm timings: one untimed call first (its time is reported as the "
          "first-call / compile time), then the median of >= 5 repeats. Details: "
          "`work_precision.csv/.png/.json`, `work_precision_by_subset.csv`, "
          "`reference_check.csv`, `scaling.csv/.md/.json`, `hard_cases.md/.json`.", ""]
    if status:
        bad = {k: v for k, v in status.items() if v["rc"] != 0}
        L += [("Parts: " + ", ".join(f"{k} {v['seconds']:.0f} s (rc {v['rc']})"
                                     for k, v in status.items()))
              + (f"; total {total:.0f} s." if total else "."), ""]
        if bad:
            L += [f"> **Failed parts**: {', '.join(bad)}; their figures below are missing "
                  "or stale.", ""]

    rows = []   # (target, measured, verdict, by how much / cause)
    # ---- exact map
    if wp:
        m = wp["map"]
        shape = "x".join(str(s) for s in m["shape"])
        full = m["exact_full_default"]
        e = full["omega_error_nondegenerate"]
        r10 = m["exact_full_rtol1e-10"]
        e10 = r10["omega_error_nondegenerate"]
        ko = m["exact_kink_only"]
        n = m["points"]
        counts = m["regime_counts"]
        n_osc = counts["oscillation"]
        t_full = 1 / full["points_per_second"] * n
        t_ko = 1 / ko["points_per_second"] * n
        per_osc = (t_full - t_ko) / max(n_osc, 1)
        settings_ = [(full["points_per_second"], e, "rtol=1e-12 (default)", full),
                     (r10["points_per_second"], e10, "rtol=1e-10", r10)]
        ok_set = [t for t in settings_ if t[0] >= 1e6 and t[1]["max"] <= 1e-10]
        verdict = "**pass**" if ok_set else "**miss**"
        thr = _thread_speedup(sc, "exact", "default outputs")
        parts = []
        if not ok_set:
            best_speed = max(t[0] for t in settings_)
            if best_speed < 1e6:
                parts.append(f"speed {best_speed / 1e6:.2f} of the target "
                             f"({1e6 / best_speed:.2f}x short) at the faster setting")
            for rate, err, lab, d in settings_:
                if err["max"] > 1e-10:
                    w = d.get("worst_nondegenerate_point", {})
                    parts.append(
                        f"accuracy at {lab}: {err['n_above_1e-10']} of {err['n']:,} points above "
                        f"1e-10, worst {err['max']:.2g} against the reference at D={w.get('D', math.nan):.4g}, "
                        f"sigma1={w.get('sigma1', math.nan):.4g}; against mpmath there "
                        f"{w.get('rel_error_vs_mpmath', math.nan):.2g} (the reference: "
                        f"{w.get('reference_rel_error_vs_mpmath', math.nan):.2g})")
            parts.append(f"measured cost split: classification (the kink-only map) "
                         f"{t_ko / n * 1e6:.2f} us/point; period quadrature {per_osc * 1e6:.2f} us "
                         f"per oscillation point ({n_osc:,} of {n:,} points oscillate)"
                         + (f"; 2-thread / 1-thread throughput {thr:.2f}" if thr else ""))
        cause = "; ".join(parts) + ("." if parts else "") + (_load_note(machine) if parts else "")
        if m.get("n_reference_untrusted"):
            cause += (f" {m['n_reference_untrusted']:,} oscillation points left out (the "
                      f"reference's own error estimate exceeds {C.REF_TRUST:g}).")
        if any(c.get("reference_inconsistent") for c in m.get("mp_checks", [])):
            cause += f" mpmath where the candidate references disagree most: {_mp_inconsistent(m)}."
        rows.append((f"exact: >= 1,000,000 points/s on a {shape} (sigma1, D) map with both regimes, "
                     "omega rel. error <= 1e-10 on non-degenerate points",
                     f"default (rtol=1e-12): {full['points_per_second']:,.0f} points/s, max omega "
                     f"error {e['max']:.2g} (median {e['median']:.2g}); rtol=1e-10: "
                     f"{r10['points_per_second']:,.0f} points/s, max error {e10['max']:.2g}; on "
                     f"{e['n']:,} non-degenerate oscillation points ({counts['oscillation']:,} "
                     f"oscillation, {counts['kink']:,} kink)", verdict, cause))
        ratio = wp.get("dop853_ratio") or {}
        if ratio:
            sp = ratio["speedup_same_points_default"]
            v, how = _verdict(sp, 1000)
            rows.append(("exact >= 1000x faster per point than scipy DOP853 at rtol=1e-10 "
                         "(same run)",
                         f"{sp:,.0f}x on the same {ratio.get('n_points', '?')} "
                         f"points (DOP853 {ratio['dop853_rtol1e-10_seconds_per_point'] * 1e3:.2f} ms/point, "
                         f"exact {ratio['exact_default_same_points_seconds_per_point'] * 1e6:.2f} us/point); "
                         f"{ratio['speedup_vs_map']:,.0f}x against the map's per-point time",
                         v, how))
        ebm_sweep = m["ebm_omega_only"]["points_per_second"]
        ebm_flat = m["ebm_kernel_flat"]["points_per_second"]
        ebm_def = m["ebm_default_outputs"]["points_per_second"]
        big = _best_rate(sc, "ebm", "regime, omega")
        best_ebm = big[0] if big and big[1] >= m["points"] else ebm_sweep
        v, how = _verdict(best_ebm, 3e7)
        cause = ""
        if v != "**pass**":
            thr_e = _thread_speedup(sc, "ebm", "regime, omega")
            if ebm_flat > 1.5 * ebm_sweep:
                cause = (f"{how}. The kernel alone runs {ebm_flat:,.0f} points/s on the same "
                         f"points (flat arrays): the sweep wrapper (broadcasting five float64 "
                         f"inputs, xarray) costs the difference.")
            else:
                cause = (f"{how}. The kernel alone (flat arrays, no sweep wrapper) runs "
                         f"{ebm_flat:,.0f} points/s on the same points: the kernel itself is the "
                         f"limit" + (f"; 2-thread speed-up {thr_e:.2f}x" if thr_e else "") + ".")
            cause += _load_note(machine)
        rows.append(("EBM: >= 30,000,000 points/s",
                     (f"sweep, outputs regime+omega: {big[0]:,.0f} points/s at {big[1]:,} "
                      f"points (verdict), {ebm_sweep:,.0f} on the {shape} map"
                      if big and big[1] >= m["points"] else
                      f"sweep, outputs regime+omega: {ebm_sweep:,.0f} points/s ({shape})")
                     + f"; default outputs (with ebm_status, i.e. an exact classification per "
                       f"point): {ebm_def:,.0f}; kernel on flat arrays: {ebm_flat:,.0f}",
                     v, cause))
        f1 = wp["fig1"]
        d = f1.get("h=0.05")
        if d:
            v1, _ = _verdict(d["rel_error_vs_mpmath"], 1e-6, higher_is_better=False)
            v2, how = _verdict(d["points_per_second"], 5e4)
            verdict = "**pass**" if v1 == v2 == "**pass**" else "**miss**"
            rows.append(("RK4 default (h=0.05): omega rel. error <= 1e-6 on the seed's Figure 1 "
                         "point at >= 50,000 points/s",
                         f"error {d['rel_error_vs_mpmath']:.2g} (vs mpmath); "
                         f"{d['points_per_second']:,.0f} points/s on copies of the point; "
                         f"{f1.get('rk4_default_grid_points_per_second', math.nan):,.0f} points/s on "
                         "the benchmark grid",
                         verdict, "" if verdict == "**pass**" else
                         (how if v2 != "**pass**" else "accuracy")))
        sp = m["kink_only_speedup"]
        v, how = _verdict(sp, 2.0)
        rows.append(("kink-only map (outputs=[\"kink\"]) >= 2x faster than the full exact map",
                     f"{sp:.2f}x ({ko['points_per_second']:,.0f} vs {full['points_per_second']:,.0f} "
                     f"points/s; kink flags differing from the reference: "
                     f"{ko['kink_mismatch_vs_reference']})", v, how))
    if sc:
        mem = [r for r in sc["rows"] if r["study"] == "peak memory (1e8 target)"]
        if mem:
            r = mem[0]
            v, how = _verdict(r["peak_rss_MB"], sc["memory_limit_MB"], higher_is_better=False)
            if r["grid_points"] < 1e8:
                v = v + " (not the 1e8 run)"
            rows.append(("peak memory of the 1e8-point chunked sweep to netCDF < 1.5 GB",
                         f"{_num(r['peak_rss_MB'])} MB for {r['grid_points']:,} points, outputs "
                         f"[{r['outputs']}], {_num(r['seconds_median'])} s "
                         f"({_num(r['points_per_second'])} points/s); {r['note']}", v, how))
        for state, limit in (("cold", 60.0), ("warm", 10.0)):
            cli = [r for r in sc["rows"] if r["study"] == "start-up" and r["method"] == "cli"
                   and state in r["outputs"]]
            if cli:
                r = cli[0]
                val = r["seconds_median"]
                if val is None or (isinstance(val, float) and not math.isfinite(val)):
                    rows.append((f"`kinkmap run` from a {state} cache < {limit:g} s", "-",
                                 "not measured", r["note"]))
                else:
                    v, how = _verdict(val, limit, higher_is_better=False)
                    rows.append((f"`kinkmap run` from a {state} cache < {limit:g} s",
                                 f"{val:.1f} s wall", v, how + ("" if v == "**pass**" else
                                                               " " + r["note"])))
            elif quick and state == "cold":
                rows.append((f"`kinkmap run` from a {state} cache < {limit:g} s", "-",
                             "not measured", "skipped in --quick"))
    L += ["## Target figures", "", "| target | measured | verdict | by how much / measured cause |",
          "|---|---|---|---|"]
    for t, meas, v, cause in rows:
        L.append(f"| {t} | {meas} | {v} | {cause} |")
    L.append("")
    if sc:
        st = sc.get("startup", {})
        cold = st.get("first calls cold")
        warm = st.get("first calls warm")
        if cold or warm:
            L += ["## Compile time (reported apart from the warm timings)", "",
                  "A fresh process: `import kinkmap`, then the first call of each entry point "
                  "(seconds; cold = empty NUMBA_CACHE_DIR, so the kernels compile; warm = the "
                  "same cache reused).", "", "| step | cold s | warm s |", "|---|---:|---:|"]
            keys = [k for k in (cold or warm) if k not in ("rc", "wall_s")]
            for k in keys:
                c_ = (cold or {}).get(k)
                w_ = (warm or {}).get(k)
                L.append(f"| {k} | {_num(c_) if c_ is not None else '-'} | "
                         f"{_num(w_) if w_ is not None else '-'} |")
            L.append(f"| process wall time | {_num((cold or {}).get('wall_s'))} | "
                     f"{_num((warm or {}).get('wall_s'))} |")
            L.append("")

    if wp:
        chk = wp["reference_check"]
        L += ["## The reference and its own error", "",
              f"Reference: kinkmap's exact method at rtol = "
              f"{' and '.join(f'{x:g}' for x in wp.get('reference_rtols', [1e-15]))}, per point "
              f"the result with the smaller own error estimate (chosen: "
              f"{wp.get('reference_choice', {})}). Checked against the independent "
              f"mpmath computation (`benchmarks/_mpref.py`, dps = 30) on {chk['n']} points of the "
              f"benchmark grid: regimes agree on {chk['regime_agreement']}/{chk.get('n_sample', chk['n'])}; "
              f"on the {chk['n']} where the reference is trusted, max relative "
              f"error of the reference: omega {_num(chk['max_ref_omega_rel_error'])}, s_kink "
              f"{_num(chk['max_ref_s_kink_rel_error'])}; exact at its default rtol: omega "
              f"{_num(chk['max_default_omega_rel_error'])}, s_kink "
              f"{_num(chk['max_default_s_kink_rel_error'])}"
              + (f"; on the {chk['n_untrusted_checked']} untrusted ones the reference is off by "
                 f"up to {_num(chk['untrusted_max_ref_omega_rel_error'])} (omega) / "
                 f"{_num(chk['untrusted_max_ref_s_kink_rel_error'])} (s_kink)"
                 if chk.get("n_untrusted_checked") else "")
              + " (per point: `reference_check.csv`). "
              f"The map's reference was checked on "
              f"{sum(not c.get('reference_inconsistent') for c in wp['map']['mp_checks'])} more "
              f"random points: max error "
              f"{_num(max((c['ref_rel_error'] for c in wp['map']['mp_checks'] if not c.get('reference_inconsistent')), default=math.nan))}. "
              f"Value errors are taken only where the reference is trusted, i.e. its own error "
              f"estimate is <= {C.REF_TRUST:g} (untrusted: {wp.get('reference_untrusted', '?')} "
              f"grid points, {wp.get('reference_untrusted_by_subset', {})}; counted per row in "
              f"`n_reference_untrusted`). The two candidate references differ by up to "
              f"{_num(wp.get('reference_max_disagreement'))} (relative)."
              + (f" At the {chk['n_inconsistent_checked']} points where they differ most, mpmath "
                 f"gives: chosen reference off by up to "
                 f"{_num(chk['inconsistent_max_ref_omega_rel_error'])} (omega) / "
                 f"{_num(chk['inconsistent_max_ref_s_kink_rel_error'])} (s_kink), the other "
                 f"candidate by {_num(chk['inconsistent_max_alt_omega_rel_error'])} / "
                 f"{_num(chk['inconsistent_max_alt_s_kink_rel_error'])}."
                 if chk.get("n_inconsistent_checked") else ""), ""]
        L += ["## Work-precision (benchmark grid)", "",
              f"{wp['grid_points']:,} points ({', '.join(f'{k}: {v:,}' for k, v in wp['grid_counts'].items())}) "
              f"over {len(wp['families'])} (c, J, r) families; scipy on a random subsample. "
              "Errors against the reference; `work_precision.png` plots them.", "",
              "| method | setting | s/point | points/s | median omega err | max omega err | "
              "max s_kink err | kink wrong | first call s |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in wp["rows"]:
            L.append(f"| {r['method']} | {r['setting']} | {r['seconds_per_point']:.3g} | "
                     f"{_num(r['points_per_second'])} | {_num(r['median_rel_error_omega'])} | "
                     f"{_num(r['max_rel_error_omega'])} | {_num(r['max_rel_error_s_kink'])} | "
                     f"{_num(r['kink_misclassified_fraction'])} | {_num(r['first_call_seconds'])} |")
        L.append("")
    obs = observations(wp, sc, hc)
    if obs:
        L += ["## Observations (computed from the data above)", ""]
        L += [f"* {o}" for o in obs]
        L.append("")
    if hc:
        L += ["## Hard cases", "", "Full table: `hard_cases.md`.", "",
              "| method | stable | right regime | max rel. error | worst case |", "|---|---:|---:|---:|---|"]
        labels = []
        for e in hc["cases"]:
            for mm in e["methods"]:
                if mm["method"] not in labels:
                    labels.append(mm["method"])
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


def _mp_inconsistent(m):
    bad = [c for c in m.get("mp_checks", []) if c.get("reference_inconsistent")]
    if not bad:
        return "not checked"
    return "; ".join(f"D={c['D']:.4g}, sigma1={c['sigma1']:.4g}: reference off by "
                     f"{c['ref_rel_error']:.2g} ("
                     + ", ".join(f"rtol={k}: {v:.2g}" for k, v in c["candidate_rel_errors"].items())
                     + f"), default rtol off by {c['default_rel_error']:.2g}" for c in bad)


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


def observations(wp, sc, hc):
    """Statements that follow from the measured data (no hand-written claims)."""
    obs = []
    if wp:
        for r in wp["rows"]:
            if r["method"] not in ("exact", "rk4") or "[valid]" in r["setting"]:
                continue
            for key, wk in (("max_rel_error_omega", "worst_omega_point"),
                            ("max_rel_error_s_kink", "worst_s_kink_point")):
                v = r.get(key)
                w = r.get(wk)
                rtol = float(r["setting"].split("=")[1]) if r["method"] == "exact" else None
                lim = 1e-2 if rtol is None else 10 * rtol
                if isinstance(v, float) and math.isfinite(v) and v > lim and w:
                    obs.append(f"{r['method']} {r['setting']}: max {key.split('error_')[1]} error "
                               f"{v:.2g}" + (f" ({v / rtol:.0f}x its rtol)" if rtol else "")
                               + f" at D={w['D']:.4g}, sigma1={w['sigma1']:.4g}, c={w['c']:g}, "
                               f"J={w['J']:g}, r={w['r']:g} ({w['family']}, {w['subset']}).")
        untrusted = max((r.get("n_reference_untrusted", 0) for r in wp["rows"]), default=0)
        if untrusted:
            obs.append(f"{untrusted} grid points were left out of the value errors because the "
                       f"reference's own error estimate exceeds {C.REF_TRUST:g} there.")
        m = wp["map"]
        if m["n_degenerate_oscillation"]:
            obs.append(f"map: {m['n_degenerate_oscillation']:,} oscillation points lie within 1e-6 "
                       "(relative, in D) of a separatrix or the kink boundary and are counted as "
                       "degenerate; the error over all oscillation points is "
                       f"{_num(m['exact_full_default']['omega_error_all_oscillation']['max'])} (max).")
    if sc:
        d = {r["outputs"]: r for r in sc["rows"] if r["study"] == "dask output cost"}
        if "regime" in d and "regime, kink" in d:
            a, b = d["regime"]["seconds_median"], d["regime, kink"]["seconds_median"]
            if a and b and math.isfinite(a) and math.isfinite(b):
                obs.append(f"chunked (dask) sweep to netCDF: outputs [regime, kink] took {b:.2f} s, "
                           f"[regime] {a:.2f} s ({b / a:.2f}x) for {d['regime']['grid_points']:,} "
                           "points" + (": a second output variable costs almost a whole second "
                                       "sweep (the kernel runs once per variable)" if b / a > 1.5
                                       else ": a second output variable costs no second sweep")
                           + ".")
        for meth, outs in (("exact", "default outputs"), ("exact", "kink only"),
                           ("ebm", "regime, omega"), ("rk4", "default outputs (h=0.05)")):
            s = _thread_speedup(sc, meth, outs)
            if s is not None:
                obs.append(f"threads: {meth} ({outs}): 2-thread / 1-thread throughput {s:.2f}.")
    if hc:
        for e in hc["cases"]:
            notes = []
            for mm in e["methods"]:
                if mm["method"].startswith("exact") and isinstance(mm["rel_error"], float) \
                        and math.isfinite(mm["rel_error"]) and mm["rel_error"] > 1e-6:
                    est = mm["result"].get("rel_error") if isinstance(mm["result"], dict) else None
                    notes.append(f"{mm['method']} is off by {mm['rel_error']:.2g} against mpmath"
                                 + (f" (its own error estimate {est:.2g})" if est is not None else ""))
                if not mm["stable"]:
                    notes.append(f"{mm['method']} unstable ({mm['reason']})")
            if notes:
                obs.append(f"hard case '{e['name']}': " + "; ".join(notes) + ".")
    return obs


if __name__ == "__main__":
    sys.exit(main())
