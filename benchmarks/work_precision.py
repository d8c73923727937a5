"""Work-precision study: kinkmap's methods, scipy and the compiled peers, against mpmath.

    python benchmarks/work_precision.py [--quick] [--out DIR]

Writes to results/ (results/quick/ with --quick):

* work_precision.csv   one row per method and setting: warm seconds per point on the
  benchmark grid, errors against the mpmath reference sample
* work_precision_by_subset.csv   the same errors per part of the sample (rectangles per
  family, kink-boundary and separatrix bands per distance)
* work_precision.png   time per point against the maximum error, with Pareto fronts: the
  benchmark grid (kinkmap's methods on all cores, scipy looped) and, from peers.json, the
  one-thread side-by-side run of kinkmap and the compiled peers (benchmarks/peers.py)
* work_precision.json  every figure, for benchmark_summary.md (run_all.py)

Protocol: every kinkmap call is made once untimed (its time is the first-call /
compile column), then timed ``REPEATS`` times on the whole benchmark grid; the median
is reported. Errors: each setting is run again on the points of the stratified mpmath
reference sample (``reference_sample.py``, dps 60; 2,175 points of the grid over every
regime, the kink-boundary and the separatrix bands; with --quick every 6th of them), and
compared there: omega where both call the point an oscillation, s_kink where both call
it a kink. Nothing here compares a method with itself at a tighter tolerance, except the
1000 x 1000 headline map, whose million points are checked against the exact method at
rtol 1e-15 and, at a few of them, against mpmath.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C           # noqa: E402
import _figures as F          # noqa: E402
import _mpref                 # noqa: E402
import reference_sample as RS  # noqa: E402

FIG1 = dict(D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0)     # the seed's Figure 1 point
MAP_FAMILY = C.FAMILIES[0]                                 # the seed's c = 0.01, J = 0, r = 1

CSV_COLUMNS = ["method", "setting", "seconds_per_point", "median_rel_error_omega",
               "max_rel_error_omega", "median_rel_error_s_kink", "max_rel_error_s_kink",
               "kink_wrong", "regime_mismatch", "unresolved", "points_per_second",
               "first_call_seconds", "repeats", "timed_points", "n_sample", "n_omega",
               "n_s_kink", "n_error_above_estimate_and_1e-13", "error_domain"]


def settings(quick):
    exact = [1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14]
    rk4 = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005]
    rk4c = [1e-6, 1e-8, 1e-9, 1e-10, 1e-12]
    dop = [1e-6, 1e-8, 1e-10, 1e-12]
    rk45 = [1e-4, 1e-6, 1e-8]
    if quick:
        exact = [1e-6, 1e-10, 1e-12]
        rk4 = [0.2, 0.05]
        rk4c = [1e-7, 1e-9]
        dop = [1e-6, 1e-10]
        rk45 = [1e-6]
    return exact, rk4, rk4c, dop, rk45


def fmt(x, digits=3):
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "nan"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}g}"


def flat(P, idx=None):
    keys = ("D", "sigma1", "c", "J", "r")
    if idx is None:
        return [np.ascontiguousarray(P[k]) for k in keys]
    return [np.ascontiguousarray(P[k][idx]) for k in keys]


def worst_point(ref, res, key, code):
    """The sample point of the largest error of ``key`` (omega or s_kink), as a dict."""
    m = ref["trusted"] & (ref["regime"] == code) & (res["regime"] == code) \
        & np.isfinite(res[key]) & np.isfinite(ref[key])
    if not m.any():
        return None
    e = C.rel_error(res[key][m], ref[key][m])
    i = int(np.flatnonzero(m)[np.argmax(e)])
    return {"D": float(ref["D"][i]), "sigma1": float(ref["sigma1"][i]), "c": float(ref["c"][i]),
            "J": float(ref["J"][i]), "r": float(ref["r"][i]), "family": str(ref["family"][i]),
            "subset": str(ref["subset"][i]), "rel_error": float(np.max(e))}


# ------------------------------------------------------------------ the headline map
def headline_map(quick, repeats, log):
    """The 1000 x 1000 (sigma1, D) map of the seed's family: exact (full, kink-only),
    EBM; errors against rtol=1e-15 on non-degenerate points."""
    import kinkmap
    n = 200 if quick else 1000
    _, c, J, r, (s_lo, s_hi) = MAP_FAMILY
    D = np.linspace(0.01, 0.99, n) / r
    S = np.linspace(s_lo, s_hi, n)
    grid = dict(D=D, sigma1=S, c=c, J=J, r=r)
    out = {"shape": [n, n], "points": n * n, "c": c, "J": J, "r": r,
           "D_range": [D[0], D[-1]], "sigma1_range": [S[0], S[-1]]}
    runs = {
        "exact_full_default": dict(method="exact"),
        "exact_full_rtol1e-10": dict(method="exact", rtol=1e-10),
        "exact_kink_only": dict(method="exact", outputs=["kink"]),
        "ebm_omega_only": dict(method="ebm", outputs=["regime", "omega"]),
        "ebm_default_outputs": dict(method="ebm"),
    }
    results = {}
    for name, kw in runs.items():
        tm, ds = C.time_warm(lambda kw=kw: kinkmap.sweep(**grid, **kw), repeats=repeats)
        results[name] = ds
        out[name] = {**tm.as_dict(), "points_per_second": n * n / tm.median,
                     "call": f"kinkmap.sweep(D=linspace({D[0]:g},{D[-1]:g},{n}), "
                             f"sigma1=linspace({S[0]:g},{S[-1]:g},{n}), c={c}, "
                             + ", ".join(f"{k}={v!r}" for k, v in kw.items()) + ")"}
        log(f"  map {name:>22s}: {n * n / tm.median:,.0f} points/s "
            f"(median {tm.median:.3f} s of {tm.repeats}, first call {tm.first:.2f} s)")
    # the EBM kernel alone (no xarray, no broadcasting): what the sweep wrapper costs
    SS, DD = np.meshgrid(S, D, indexing="ij")
    fl = [DD.ravel(), SS.ravel(), np.full(n * n, c), np.full(n * n, J), np.full(n * n, r)]
    tm, _ = C.time_warm(lambda: C.run_method("ebm", *fl, outputs=["regime", "omega"]),
                        repeats=repeats)
    out["ebm_kernel_flat"] = {**tm.as_dict(), "points_per_second": n * n / tm.median}
    log(f"  map {'ebm kernel (flat)':>22s}: {n * n / tm.median:,.0f} points/s")
    # reference and degeneracy: regime and zero-crossing at D (1 +- 1e-6) agree
    t0 = time.perf_counter()
    refs = {}
    for tag, fac in (("+", 1 + 1e-6), ("-", 1 - 1e-6)):     # regimes only: default rtol
        refs[tag] = kinkmap.sweep(D=D * fac, sigma1=S, c=c, J=J, r=r, method="exact",
                                  outputs=["regime", "kappa_min"])
    cands = [kinkmap.sweep(D=D, sigma1=S, c=c, J=J, r=r, method="exact", rtol=rt,
                           outputs=["regime", "omega", "kappa_min", "rel_error"])
             for rt in C.REF_RTOLS]
    best, disagree = C.best_reference([{k: ds[k].values.ravel() for k in ds.data_vars}
                                       for ds in cands])
    refs["0"] = cands[0].copy(data={k: best[k].reshape(cands[0][k].shape)
                                    for k in cands[0].data_vars})
    out["reference_seconds"] = time.perf_counter() - t0
    reg = refs["0"].regime.values
    osc = reg == C.OSC
    crossing = {t: refs[t].kappa_min.values < 0 for t in refs}
    stable = (refs["+"].regime.values == reg) & (refs["-"].regime.values == reg) & \
        (crossing["+"] == crossing["0"]) & (crossing["-"] == crossing["0"])
    trusted = best["trusted"].reshape(reg.shape)
    disagree = disagree.reshape(reg.shape)
    out["n_reference_untrusted"] = int(np.sum(osc & ~trusted))
    nondeg = osc & stable & trusted
    out["regime_counts"] = {nm: int(np.sum(reg == code)) for code, nm in
                            enumerate(("oscillation", "kink", "equilibrium", "separatrix",
                                       "unresolved", "invalid"))}
    out["n_nondegenerate_oscillation"] = int(nondeg.sum())
    out["n_degenerate_oscillation"] = int((osc & ~stable).sum())
    ref_omega = refs["0"].omega.values
    for name in ("exact_full_default", "exact_full_rtol1e-10", "ebm_omega_only"):
        ds = results[name]
        om = ds.omega.values
        same = ds.regime.values == reg
        e_all = C.rel_error(om[osc & same], ref_omega[osc & same])
        e_nd = C.rel_error(om[nondeg & same], ref_omega[nondeg & same])
        out[name].update({
            "regime_mismatch_points": int(np.sum(~same)),
            "omega_error_nondegenerate": {
                "median": float(np.median(e_nd)) if e_nd.size else math.nan,
                "p99.9": float(np.quantile(e_nd, 0.999)) if e_nd.size else math.nan,
                "max": float(np.max(e_nd)) if e_nd.size else math.nan,
                "n_above_1e-10": int(np.sum(e_nd > 1e-10)), "n": int(e_nd.size)},
            "omega_error_all_oscillation": {
                "median": float(np.median(e_all)) if e_all.size else math.nan,
                "max": float(np.max(e_all)) if e_all.size else math.nan, "n": int(e_all.size)},
        })
        if name.startswith("exact") and e_nd.size:
            worst = np.flatnonzero(nondeg & same)[np.argmax(e_nd)]
            iS, iD = np.unravel_index(worst, reg.shape)
            mp = _mpref.reference(D[iD], S[iS], c, J, r)       # is the worst error real?
            out[name]["worst_nondegenerate_point"] = {
                "D": D[iD], "sigma1": S[iS], "rel_error_vs_reference": float(np.max(e_nd)),
                "rel_error_vs_mpmath": abs(om[iS, iD] - mp["omega"]) / mp["omega"],
                "reference_rel_error_vs_mpmath": abs(ref_omega[iS, iD] - mp["omega"]) / mp["omega"]}
    kink_ref = reg == C.KINK
    out["exact_kink_only"]["kink_mismatch_vs_reference"] = int(
        np.sum(results["exact_kink_only"].kink.values != kink_ref))
    # a few map points against mpmath, so the map reference is itself checked
    rng = np.random.default_rng(7)
    checks = []
    for flat_i in rng.choice(np.flatnonzero(nondeg), 2 if quick else 8, replace=False):
        iS, iD = np.unravel_index(flat_i, reg.shape)
        mp = _mpref.reference(D[iD], S[iS], c, J, r)
        checks.append({"D": D[iD], "sigma1": S[iS], "mp_regime": mp["regime"],
                       "ref_rel_error": abs(ref_omega[iS, iD] - mp["omega"]) / mp["omega"],
                       "default_rel_error": abs(results["exact_full_default"].omega.values[iS, iD]
                                                - mp["omega"]) / mp["omega"]})
    # ... and the points where the candidate references disagree most
    dis_osc = np.where(osc & np.isfinite(disagree), disagree, 0.0)
    for flat_i in np.argsort(-dis_osc.ravel())[: (1 if quick else 3)]:
        if dis_osc.ravel()[flat_i] <= C.REF_TRUST:
            break
        iS, iD = np.unravel_index(flat_i, reg.shape)
        mp = _mpref.reference(D[iD], S[iS], c, J, r)
        checks.append({"D": D[iD], "sigma1": S[iS], "mp_regime": mp["regime"],
                       "reference_inconsistent": True,
                       "ref_rel_error": abs(ref_omega[iS, iD] - mp["omega"]) / mp["omega"],
                       "candidate_rel_errors": {f"{rt:g}": abs(cd.omega.values[iS, iD] - mp["omega"])
                                                / mp["omega"] for rt, cd in zip(C.REF_RTOLS, cands)},
                       "default_rel_error": abs(results["exact_full_default"].omega.values[iS, iD]
                                                - mp["omega"]) / mp["omega"]})
    out["mp_checks"] = checks
    out["kink_only_speedup"] = (out["exact_kink_only"]["points_per_second"]
                                / out["exact_full_default"]["points_per_second"])
    return out


# ------------------------------------------------------------------ main study
def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--figure-only", action="store_true",
                    help="only redraw work_precision.png from work_precision.json and peers.json")
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    if args.figure_only:
        wp = json.loads((out / "work_precision.json").read_text())
        plot(wp, load_peers(out), out / "work_precision.png")
        return 0
    quick = args.quick
    repeats = 5
    t_start = time.perf_counter()

    def log(msg):
        print(f"[work_precision {time.perf_counter() - t_start:6.1f}s] {msg}", flush=True)

    info = C.machine_info()
    log(f"machine: {info['nproc']} CPUs, {info['cpu_model']}, numba "
        f"{info['versions']['numba']} ({info['numba_threading_layer']})")
    P = C.benchmark_points(quick)
    n = P["D"].size
    kinds = np.array([C.subset_kind(s) for s in P["subset"]])
    log(f"benchmark grid: {n} points ({', '.join(f'{k}: {np.sum(kinds == k)}' for k in np.unique(kinds))})")
    ref = RS.study_reference(out, quick)
    if ref is None:
        log("no complete mpmath reference sample (results/reference_sample.jsonl): run "
            "`nice -n 19 python benchmarks/reference_sample.py` first")
        return 2
    S = RS.sample_arrays(ref)
    ns = ref["regime"].size
    G = RS.groups(ref["family"], ref["subset"])
    counts = {nm: int(np.sum(ref["regime"] == code)) for nm, code in RS.CODE.items()}
    log(f"mpmath reference sample: {ns} points ({ {k: v for k, v in counts.items() if v} }), "
        f"{int(np.sum(~ref['trusted']))} without a trusted value")

    rows, subset_rows = [], []
    exact_l, rk4_l, rk4c_l, dop_l, rk45_l = settings(quick)

    def record(method, setting, tm, res, npts, domain, mask=None, by_subset=True):
        """A row: timing (tm over npts points) and the errors of res (on the sample)."""
        m_all = np.ones(ns, bool) if mask is None else mask
        st = RS.stats(ref, res, ref["trusted"], m_all)
        row = {"method": method, "setting": setting, "seconds_per_point": tm.median / npts,
               "points_per_second": npts / tm.median, "first_call_seconds": tm.first,
               "repeats": tm.repeats, "timed_points": npts, "error_domain": domain,
               "n_sample": st["n"], "n_omega": st["n_omega"], "n_s_kink": st["n_s_kink"],
               "median_rel_error_omega": st["median_omega"], "max_rel_error_omega": st["max_omega"],
               "median_rel_error_s_kink": st["median_s_kink"],
               "max_rel_error_s_kink": st["max_s_kink"], "kink_wrong": st["kink_flag_wrong"],
               "regime_mismatch": st["regime_mismatch"], "unresolved": st["unresolved"],
               "worst_omega_point": worst_point(ref, {**res, "regime": np.where(m_all, res["regime"], -1)},
                                                "omega", C.OSC),
               "worst_s_kink_point": worst_point(ref, {**res, "regime": np.where(m_all, res["regime"], -1)},
                                                 "s_kink", C.KINK)}
        for k in ("n_error_above_estimate", "n_error_above_estimate_and_1e-13",
                  "max_error_over_estimate"):
            if k in st:
                row[k] = st[k]
        rows.append(row)
        if by_subset:
            for g, gm in G.items():
                subset_rows.append({"method": method, "setting": setting, "subset": g,
                                    **RS.stats(ref, res, ref["trusted"], gm & m_all)})
        log(f"  {method:>12s} {setting:>24s}: {npts / tm.median:12,.0f} pts/s  omega med "
            f"{fmt(st['median_omega'])} max {fmt(st['max_omega'])}  s_kink max "
            f"{fmt(st['max_s_kink'])}  kink wrong {st['kink_flag_wrong']}")
        return row

    def kinkmap_setting(method, opts, outputs=None, budget=None):
        tm, _ = C.time_warm(lambda: C.run_method(method, *flat(P), opts, outputs=outputs),
                            repeats=repeats, budget=budget)
        res = C.run_method(method, *S, opts, outputs=outputs)
        if "s_kink" not in res:
            res["s_kink"] = np.full(ns, np.nan)
        return tm, res

    log(f"kinkmap methods: timed on the {n}-point grid, errors on the {ns}-point sample")
    import kinkmap
    rk4_rtol = kinkmap.METHODS["rk4"].defaults["rtol"]
    for rtol in exact_l:
        tm, res = kinkmap_setting("exact", {"rtol": rtol})
        record("exact", f"rtol={rtol:g}" + (" (default)" if rtol == 1e-12 else ""), tm, res, n,
               "reference sample")
    for rtol in rk4c_l:
        tm, res = kinkmap_setting("rk4", {"rtol": rtol}, budget=60)
        record("rk4 controlled", f"rtol={rtol:g}" + (" (default)" if rtol == rk4_rtol else ""),
               tm, res, n, "reference sample")
    for h in rk4_l:
        tm, res = kinkmap_setting("rk4", {"h": h}, budget=60)
        record("rk4 fixed step", f"h={h:g}" + (" (the seed's)" if h == 0.05 else ""), tm, res,
               n, "reference sample")
    for variant in ("consistent", "published"):
        tm, res = kinkmap_setting("ebm", {"variant": variant},
                                  outputs=["regime", "kink", "omega"])
        record("ebm", f"variant={variant}", tm, res, n, "reference sample")
        full = C.run_method("ebm", *S, {"variant": variant})
        record("ebm", f"variant={variant} [valid]", tm, res, n,
               "sample points with ebm_status == valid (zero-crossing orbits, J = 0)",
               mask=full["ebm_status"] == 0, by_subset=False)

    # scipy on a random subsample of the sample's rectangle points
    rng = np.random.default_rng(2024)
    n_ivp = 20 if quick else 200
    rect = np.flatnonzero(np.array([C.subset_kind(x) == "rectangle" for x in ref["subset"]])
                          & ref["trusted"])
    idx = np.sort(rng.choice(rect, min(n_ivp, rect.size), replace=False))
    n_ivp = idx.size
    sub_mask = np.zeros(ns, bool)
    sub_mask[idx] = True
    S_sub = [x[idx] for x in S]
    log(f"scipy solve_ivp on {n_ivp} random rectangle points of the sample (looped):")
    ivp_rows = {}
    for meth, ladder in (("DOP853", dop_l), ("RK45", rk45_l)):
        for rtol in ladder:
            C.ivp_batch(*(x[:1] for x in S_sub), meth, rtol)         # warm (imports)
            samples = []
            reps = repeats if not quick else 3
            for _ in range(reps):
                t0 = time.perf_counter()
                res, nfev = C.ivp_batch(*S_sub, meth, rtol)
                samples.append(time.perf_counter() - t0)
            tm = C.Timing(math.nan, float(np.median(samples)), min(samples), reps, samples)
            full = {"regime": np.full(ns, C.INVALID, np.int8), "omega": np.full(ns, np.nan),
                    "s_kink": np.full(ns, np.nan)}
            for k in full:
                full[k][idx] = res[k]
            row = record(f"scipy {meth}", f"rtol={rtol:g}, atol=1e-3*rtol", tm, full, n_ivp,
                         f"{n_ivp} random rectangle points of the sample", mask=sub_mask,
                         by_subset=False)
            row["median_nfev"] = float(np.median(nfev))
            ivp_rows[(meth, rtol)] = row
    # kinkmap exact on exactly the same points, tiled to a batch (side by side)
    reps_tile = max(1, (20_000 if quick else 200_000) // n_ivp)
    tiled = [np.ascontiguousarray(np.tile(x, reps_tile)) for x in S_sub]
    side = {}
    for rtol in (1e-10, 1e-12):
        tm, res = C.time_warm(lambda rtol=rtol: C.run_method("exact", *tiled, {"rtol": rtol}),
                              repeats=repeats)
        side[rtol] = {"seconds_per_point": tm.median / tiled[0].size, "first_call_s": tm.first,
                      "repeats": tm.repeats, "points": tiled[0].size}
        log(f"  exact rtol={rtol:g} on the same {n_ivp} points tiled x{reps_tile}: "
            f"{tiled[0].size / tm.median:,.0f} pts/s")

    # RK4 on the seed's Figure 1 point
    log("RK4 on the seed's Figure 1 point (D=0.8, sigma1=1e-5, c=0.01, J=0, r=1):")
    mp_fig1 = _mpref.reference(**FIG1)
    fig1 = {"mp_omega": mp_fig1["omega"], "exact_default_omega": kinkmap.orbit(
        FIG1["D"], FIG1["sigma1"], c=FIG1["c"]).omega}
    n_fig = 10_000 if quick else 100_000
    fl_fig = [np.full(n_fig, FIG1[k]) for k in ("D", "sigma1", "c", "J", "r")]
    for label, opts in ([("h=0.05", {"h": 0.05}), ("controlled", {})] if quick else
                        [("h=0.2", {"h": 0.2}), ("h=0.1", {"h": 0.1}), ("h=0.05", {"h": 0.05}),
                         ("h=0.02", {"h": 0.02}), ("controlled", {})]):
        tm, res = C.time_warm(lambda o=opts: C.run_method("rk4", *fl_fig, o), repeats=repeats)
        om = kinkmap.orbit(FIG1["D"], FIG1["sigma1"], c=FIG1["c"], method="rk4", **opts).omega
        fig1[label] = {"omega": om, "rel_error_vs_mpmath": abs(om - mp_fig1["omega"]) / mp_fig1["omega"],
                       "points_per_second": n_fig / tm.median, **tm.as_dict()}
        log(f"  {label}: omega rel error {fig1[label]['rel_error_vs_mpmath']:.3g}, "
            f"{n_fig / tm.median:,.0f} pts/s on {n_fig} copies")
    for variant in ("consistent", "published"):
        om = kinkmap.orbit(FIG1["D"], FIG1["sigma1"], c=FIG1["c"], method="ebm", variant=variant).omega
        fig1[f"ebm_{variant}_rel_error"] = abs(om - mp_fig1["omega"]) / mp_fig1["omega"]
    grid_rate = {r["method"] + " " + r["setting"]: r["points_per_second"] for r in rows}
    fig1["rk4_default_grid_points_per_second"] = grid_rate.get(
        f"rk4 controlled rtol={rk4_rtol:g} (default)", math.nan)
    fig1["rk4_h0.05_grid_points_per_second"] = grid_rate.get("rk4 fixed step h=0.05 (the seed's)",
                                                             math.nan)

    log("the headline (sigma1, D) map:")
    hmap = headline_map(quick, repeats, log)

    # DOP853 at rtol = 1e-10 against exact, side by side
    dop10 = ivp_rows.get(("DOP853", 1e-10))
    ratio = {}
    if dop10 is not None:
        ratio = {"n_points": n_ivp, "dop853_rtol1e-10_seconds_per_point": dop10["seconds_per_point"],
                 "dop853_median_omega_error": dop10["median_rel_error_omega"],
                 "exact_default_same_points_seconds_per_point": side[1e-12]["seconds_per_point"],
                 "exact_rtol1e-10_same_points_seconds_per_point": side[1e-10]["seconds_per_point"],
                 "exact_map_seconds_per_point": 1.0 / hmap["exact_full_default"]["points_per_second"]}
        ratio["speedup_same_points_default"] = dop10["seconds_per_point"] / side[1e-12]["seconds_per_point"]
        ratio["speedup_same_points_rtol1e-10"] = dop10["seconds_per_point"] / side[1e-10]["seconds_per_point"]
        ratio["speedup_vs_map"] = dop10["seconds_per_point"] * hmap["exact_full_default"]["points_per_second"]
        log(f"DOP853 rtol=1e-10 vs exact: {ratio['speedup_same_points_default']:,.0f}x "
            f"(same points, default rtol), {ratio['speedup_vs_map']:,.0f}x (vs the map)")

    # ---- write
    with open(out / "work_precision.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: (fmt(v, 4) if isinstance(v, float) else v) for k, v in row.items()})
    sub_cols = ["method", "setting", "subset", "n", "n_omega", "median_omega", "max_omega",
                "n_s_kink", "median_s_kink", "max_s_kink", "kink_flag_wrong", "regime_mismatch",
                "unresolved", "n_error_above_estimate_and_1e-13"]
    with open(out / "work_precision_by_subset.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=sub_cols, extrasaction="ignore")
        w.writeheader()
        for row in subset_rows:
            w.writerow({k: (fmt(v, 4) if isinstance(v, float) else v) for k, v in row.items()})
    info["load_average_at_end"] = list(__import__("os").getloadavg())
    summary = {
        "machine": info, "quick": quick, "grid_points": n,
        "grid_counts": {k: int(np.sum(kinds == k)) for k in np.unique(kinds)},
        "families": [list(f) for f in C.FAMILIES],
        "reference": {"kind": "mpmath sample (reference_sample.py)", "dps": RS.DPS,
                      "points": ns, "regimes": counts,
                      "untrusted": int(np.sum(~ref["trusted"])),
                      "groups": {g: int(m.sum()) for g, m in G.items()}},
        "rows": rows, "side_by_side": {str(k): v for k, v in side.items()},
        "dop853_ratio": ratio, "fig1": fig1, "map": hmap,
        "elapsed_s": time.perf_counter() - t_start}
    C.write_json(out / "work_precision.json", summary)
    plot(json.loads((out / "work_precision.json").read_text()), load_peers(out),
         out / "work_precision.png")
    log(f"wrote {out / 'work_precision.csv'}, .png, .json, work_precision_by_subset.csv "
        f"in {time.perf_counter() - t_start:.0f} s")
    return 0


# ------------------------------------------------------------------ figure
def load_peers(out):
    """peers.json of the same output directory (None if peers.py has not run)."""
    p = Path(out) / "peers.json"
    try:
        return json.loads(p.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def solver_key(row):
    """The figure line (a key of benchmarks/_figures.py SOLVERS) of a work_precision row:
    'kinkmap exact', 'kinkmap ebm consistent', 'scipy DOP853 (events)' ..."""
    method = row["method"]
    if method.startswith("scipy"):
        return f"{method} (events)"
    if method == "ebm":                       # setting 'variant=consistent [valid]'
        return "kinkmap ebm " + row["setting"].removeprefix("variant=").split()[0]
    return f"kinkmap {method}"


def _max_error(r):
    """The largest relative error of a row: omega and, where the method has it, s_kink."""
    vals = [r.get("max_rel_error_omega"), r.get("max_rel_error_s_kink")]
    vals = [v for v in vals if isinstance(v, (int, float)) and math.isfinite(v)]
    return max(vals) if vals else math.nan


def _label(setting):
    """'rtol=0.0001 (default)' -> '1e-4*': the value alone, * for a default."""
    lab = setting.replace(", atol=1e-3*rtol", "").replace(" (default)", "*")
    lab = lab.replace(" (the seed's)", "*").replace("variant=", "")
    if lab.startswith("rtol="):
        star = "*" if lab.endswith("*") else ""
        lab = f"{float(lab[5:].rstrip('*')):.0e}".replace("e-0", "e-") + star
    return lab


def _panel(ax, series, xlabel, title, peer_front=False):
    """series: list of (display, [(x, y, label, is_peer)]), display a _figures.Display.
    Draws lines and the Pareto fronts; returns the point labels and lines to avoid."""
    items, lines, all_pts, peer_pts = [], [], [], []
    for st, pts in series:
        col = st.color
        pts = [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1])]
        if not pts:
            continue
        xs = np.array([max(p[0], 1e-17) for p in pts])
        ys = np.array([p[1] for p in pts])
        ax.plot(xs, ys, marker=st.marker, color=col, ls=st.linestyle, lw=1.2, ms=5,
                label=st.label)
        lines.append((xs, ys))
        tight = xs.size > 2 and xs.max() / xs.min() < 3 and ys.max() / ys.min() < 3
        if tight:          # a cluster (exact: the error hardly moves with rtol): one label
            i = int(np.argmin(ys))
            items.append((xs[i], ys[i], f"{pts[-1][2]} .. {pts[0][2]}", col))
        else:
            items += [(x, y, p[2], col) for x, y, p in zip(xs, ys, pts)]
        all_pts += list(zip(xs, ys))
        peer_pts += [(x, y) for x, y, p in zip(xs, ys, pts) if p[3]]
    xs_all = [x for x, _ in all_pts]
    lo, hi = math.log10(min(xs_all)), math.log10(max(xs_all))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(10 ** (lo - 0.1 * (hi - lo) - 0.2), 10 ** (hi + 0.1 * (hi - lo) + 0.2))
    xmax = ax.get_xlim()[1]
    fronts = [(all_pts, F.FRONT_ALL)]
    if peer_pts:
        fronts.append((peer_pts, F.FRONT_PEERS))
    for pts, (lab, col, ls) in fronts:
        fr = F.pareto_front(pts)
        if fr:
            fx, fy = zip(*(fr + [(xmax, fr[-1][1])]))
            ax.step(fx, fy, where="post", color=col, ls=ls, lw=1.0, alpha=0.8, label=lab)
            lines.append((np.array(fx), np.array(fy)))
    ax.set_xlabel(xlabel)
    ax.set_title(title, fontsize="medium")
    ax.grid(True, which="major", alpha=0.3)
    ax.margins(y=0.12)
    return items, lines


def plot(wp, peers, path):
    """work_precision.png: left the benchmark grid (all cores; scipy looped on a
    subsample), right the one-thread side-by-side run of peers.py (if it ran)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in wp["rows"] if "[valid]" not in r["setting"]]
    lad = (peers or {}).get("results", {}).get("oscillation ladder")
    ncols = 2 if lad else 1
    fig, axes = plt.subplots(1, ncols, figsize=(7.2 * ncols, 7.4), squeeze=False)
    axes = axes[0]
    series = []
    for key in dict.fromkeys(map(solver_key, rows)):   # ebm: one point per variant
        sel = [r for r in rows if solver_key(r) == key]
        sel.sort(key=lambda r: -_max_error(r) if math.isfinite(_max_error(r)) else 0)
        series.append((F.display(key),
                       [(_max_error(r), r["seconds_per_point"], _label(r["setting"]),
                         not key.startswith("kinkmap")) for r in sel]))
    m = wp["machine"]
    la = m["load_average_at_start"][0], m.get("load_average_at_end", [math.nan])[0]
    n_ivp = (wp.get("dop853_ratio") or {}).get("n_points", "?")
    drawn = [(axes[0], *_panel(
        axes[0], series, "maximum relative error against mpmath (omega, and s_kink where "
        "computed)", f"benchmark grid: {wp['grid_points']:,} points, all {m['nproc']} cores "
        f"(scipy: looped on {n_ivp});\nerrors on the {wp['reference']['points']:,}-point "
        f"mpmath sample; load average {la[0]:.1f} before, {la[1]:.1f} after"))]
    axes[0].set_ylabel("warm seconds per point")
    if lad:
        pr = lad["rows"]
        fams = list(dict.fromkeys(r["family"] for r in pr))
        keep = _fastest_diffrax(pr, fams)
        series = []
        for fam in (f for f in fams if f in keep):
            sel = sorted((r for r in pr if r["family"] == fam), key=lambda r: -r["rtol"])
            series.append((F.display(fam),
                           [(r["max_omega"], r["seconds_per_point"],
                             f"{r['rtol']:.0e}".replace("e-0", "e-"),
                             not r["family"].startswith("kinkmap")) for r in sel]))
        pm = peers["machine"]
        drawn.append((axes[1], *_panel(
            axes[1], series, "maximum relative error of omega against mpmath",
            f"side by side, one thread: {lad['n_points']} oscillation points of the sample\n"
            f"load average {lad['load_average_before'][0]:.1f} before, "
            f"{lad['load_average_after'][0]:.1f} after (peers.py, {pm['date_utc'][:10]})",
            peer_front=True)))
        axes[1].set_ylabel("warm seconds per oscillation point (one thread)")
    hs, labs = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labs:
                hs.append(h)
                labs.append(lab)
    fronts = {F.FRONT_ALL[0], F.FRONT_PEERS[0]}       # the solvers first, the fronts last
    order = sorted(range(len(labs)), key=lambda i: labs[i] in fronts)
    hs, labs = [hs[i] for i in order], [labs[i] for i in order]
    fig.legend(hs, labs, loc="lower center", ncol=4 if ncols == 2 else 2, fontsize="small",
               frameon=False)
    fig.suptitle("Work against precision: kinkmap and its peers. Point labels: rtol or step h "
                 "(* the default, or the seed's step); dashed: one known half period, no event "
                 "search (a lower bound on the peer's work)\n" + f"{m['nproc']} CPUs "
                 f"({m['cpu_model']}), kinkmap {m['git_commit']}, {m['date_utc'][:10]}",
                 fontsize="medium")
    nrows = math.ceil(len(hs) / (4 if ncols == 2 else 2))
    fig.tight_layout(rect=(0, 0.03 * nrows + 0.02, 1, 1))
    for ax, items, lines in drawn:
        F.place_labels(ax, items, lines)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _fastest_diffrax(rows, fams):
    """Every line but, for diffrax, only the faster batching (vmap or lax.map) per mode."""
    keep = []
    for mode in ("events", "lower bound"):
        dx = [f for f in fams if f.startswith("diffrax") and mode in f]
        t = {f: min((r["seconds_per_point"] for r in rows if r["family"] == f), default=math.inf)
             for f in dx}
        if dx:
            keep.append(min(dx, key=t.get))
    return [f for f in fams if not f.startswith("diffrax") or f in keep]


if __name__ == "__main__":
    sys.exit(main())
