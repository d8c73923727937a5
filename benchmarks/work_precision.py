"""Work-precision study of kinkmap's methods against scipy's solve_ivp.

    python benchmarks/work_precision.py [--quick] [--out DIR]

Writes to results/ (results/quick/ with --quick):

* work_precision.csv   one row per method and setting (warm seconds per point, errors)
* work_precision_by_subset.csv   the same errors split by part of the grid
* work_precision.png   log time per point against log omega error, Pareto front
* reference_check.csv  the reference (exact, rtol=1e-15) against mpmath (dps=30)
* work_precision.json  every figure, for benchmark_summary.md (run_all.py)

Protocol: every kinkmap call is made once untimed (its time is the first-call /
compile column), then timed ``REPEATS`` times; the median is reported. Errors are
relative to the exact method at rtol=1e-15 on the same points, whose own error is
measured against the independent mpmath reference (_mpref.py).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C           # noqa: E402
import _mpref                 # noqa: E402

FIG1 = dict(D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0)     # the seed's Figure 1 point
MAP_FAMILY = C.FAMILIES[0]                                 # the seed's c = 0.01, J = 0, r = 1

CSV_COLUMNS = ["method", "setting", "seconds_per_point", "median_rel_error_omega",
               "max_rel_error_omega", "max_rel_error_s_kink", "kink_misclassified_fraction",
               # extra columns (after the required ones)
               "points_per_second", "first_call_seconds", "repeats", "n_points", "n_omega",
               "n_s_kink", "n_reference_untrusted", "median_rel_error_s_kink",
               "regime_mismatch_fraction", "error_domain", "points"]


def settings(quick):
    exact = [1e-4, 1e-6, 1e-8, 1e-9, 1e-10, 1e-12, 1e-14]
    rk4 = [0.4, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005]
    dop = [1e-6, 1e-8, 1e-10, 1e-12]
    rk45 = [1e-4, 1e-6, 1e-8]
    if quick:
        exact = [1e-6, 1e-10, 1e-12]
        rk4 = [0.2, 0.05, 0.01]
        dop = [1e-6, 1e-10]
        rk45 = [1e-6]
    return exact, rk4, dop, rk45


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
        return [P[k] for k in keys]
    return [np.ascontiguousarray(P[k][idx]) for k in keys]


# ------------------------------------------------------------------ reference check
def mp_check(P, ref, ref_default, n, rng, log, ref_alt=None, extra=()):
    """The reference (and exact at its default) against mpmath on a stratified subset,
    plus the ``extra`` points (those where the reference disagrees with itself)."""
    kinds = np.array([C.subset_kind(s) for s in P["subset"]])
    fams = np.unique(P["family"])
    picks = []
    per = max(1, n // (2 * len(fams)))
    for fam in fams:
        for want in ("osc", "kink"):
            m = (P["family"] == fam) & (kinds == "rectangle") & \
                (ref["regime"] == (C.OSC if want == "osc" else C.KINK))
            cand = np.flatnonzero(m)
            if cand.size:
                picks += list(rng.choice(cand, min(per, cand.size), replace=False))
    if len(picks) > n:
        picks = list(rng.choice(picks, n, replace=False))
    # a few from the hard bands
    bands = ("kink boundary 1-0.01", "kink boundary 1+0.01", "kink boundary 1+0.0001",
             "separatrix 1-0.001", "separatrix 1+0.001")
    for label in bands[2:3] if n < 10 else bands:
        cand = np.flatnonzero(P["subset"] == label)
        if cand.size:
            picks.append(int(rng.choice(cand)))
    picks = [(int(i), "") for i in picks] + [(int(i), " [reference inconsistent]") for i in extra]
    rows = []
    for i, tag_extra in picks:
        t0 = time.perf_counter()
        mp = _mpref.reference(P["D"][i], P["sigma1"][i], P["c"][i], P["J"][i], P["r"][i])
        dt = time.perf_counter() - t0
        row = {"family": P["family"][i], "subset": P["subset"][i] + tag_extra, "D": P["D"][i],
               "sigma1": P["sigma1"][i], "c": P["c"][i], "J": P["J"][i], "r": P["r"][i],
               "mp_regime": mp["regime"], "mp_omega": mp["omega"], "mp_s_kink": mp["s_kink"],
               "mp_quad_error": mp["quad_error"], "mp_seconds": dt,
               "ref_own_error_estimate": float(ref["rel_error"][i]),
               "ref_trusted": bool(ref["trusted"][i]) if "trusted" in ref else True}
        for tag, res in (("ref", ref), ("default", ref_default),
                         *((("alt", ref_alt),) if ref_alt is not None else ())):
            code = int(res["regime"][i])
            row[f"{tag}_regime"] = ("oscillation", "kink", "equilibrium", "separatrix",
                                    "unresolved", "invalid")[code]
            row[f"{tag}_omega_rel_error"] = (abs(res["omega"][i] - mp["omega"]) / mp["omega"]
                                             if mp["regime"] == "oscillation" else math.nan)
            row[f"{tag}_s_kink_rel_error"] = (abs(res["s_kink"][i] - mp["s_kink"]) / mp["s_kink"]
                                              if mp["regime"] == "kink" else math.nan)
        rows.append(row)
        log(f"  mpmath {P['family'][i]:>22s} {row['subset']:>22s} {mp['regime']:>11s} "
            f"ref err {fmt(row['ref_omega_rel_error'] if mp['regime'] == 'oscillation' else row['ref_s_kink_rel_error'])}"
            f" ({dt:.1f}s)")
    return rows


def summarize_check(all_rows):
    sample = [r for r in all_rows if "inconsistent" not in r["subset"]]
    rows = [r for r in sample if r["ref_trusted"]]
    untrusted = [r for r in sample if not r["ref_trusted"]]
    bad = [r for r in all_rows if "inconsistent" in r["subset"]]

    def mx(key, rr=None):
        v = [r[key] for r in (rows if rr is None else rr) if key in r and np.isfinite(r[key])]
        return max(v) if v else math.nan
    return {"n": len(rows), "n_untrusted_checked": len(untrusted),
            "untrusted_max_ref_omega_rel_error": mx("ref_omega_rel_error", untrusted),
            "untrusted_max_ref_s_kink_rel_error": mx("ref_s_kink_rel_error", untrusted),
            "n_inconsistent_checked": len(bad),
            "inconsistent_max_ref_omega_rel_error": mx("ref_omega_rel_error", bad),
            "inconsistent_max_alt_omega_rel_error": mx("alt_omega_rel_error", bad),
            "inconsistent_max_ref_s_kink_rel_error": mx("ref_s_kink_rel_error", bad),
            "inconsistent_max_alt_s_kink_rel_error": mx("alt_s_kink_rel_error", bad),
            "regime_agreement": sum(r["mp_regime"] == r["ref_regime"] for r in sample),
            "n_sample": len(sample),
            "max_ref_omega_rel_error": mx("ref_omega_rel_error"),
            "max_ref_s_kink_rel_error": mx("ref_s_kink_rel_error"),
            "max_default_omega_rel_error": mx("default_omega_rel_error"),
            "max_default_s_kink_rel_error": mx("default_s_kink_rel_error"),
            "max_mp_quad_error": mx("mp_quad_error"),
            "mp_seconds_total": sum(r["mp_seconds"] for r in rows)}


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
    args = ap.parse_args(argv)
    out = C.out_dir(args)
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

    # reference: exact at the rtols of C.REF_RTOLS, per point the one with the smallest
    # own error estimate; value errors only where that estimate is <= C.REF_TRUST
    t0 = time.perf_counter()
    cands = [C.run_method("exact", *flat(P), options={"rtol": rt}) for rt in C.REF_RTOLS]
    ref, disagreement = C.best_reference(cands)
    ref_seconds = time.perf_counter() - t0
    ref_default = C.run_method("exact", *flat(P))
    trusted = ref["trusted"]
    counts = {nm: int(np.sum(ref["regime"] == code)) for code, nm in
              enumerate(("oscillation", "kink", "equilibrium", "separatrix", "unresolved",
                         "invalid"))}
    n_untrusted = int(np.sum(~trusted))
    log(f"reference exact rtol in {C.REF_RTOLS} (per point the better converged): {counts}; "
        f"untrusted (own estimate > {C.REF_TRUST:g}): {n_untrusted}; chosen: "
        f"{ {f'{rt:g}': int(np.sum(ref['choice'] == k)) for k, rt in enumerate(C.REF_RTOLS)} }")
    rng = np.random.default_rng(2024)
    worst = np.argsort(-np.where(np.isfinite(disagreement), disagreement, 1.0))
    extra = [int(i) for i in worst[: (1 if quick else 3)] if disagreement[i] > C.REF_TRUST]
    ref_alt = {k: np.stack([c[k] for c in cands])[1 - np.minimum(ref["choice"], 1),
                                                  np.arange(n)]
               for k in ("regime", "omega", "s_kink")}     # the candidate not chosen
    log("reference check against mpmath (dps=30):")
    check_rows = mp_check(P, ref, ref_default, 4 if quick else 26, rng, log, ref_alt, extra)
    check = summarize_check(check_rows)
    with open(out / "reference_check.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(check_rows[0].keys()))
        w.writeheader()
        for row in check_rows:
            w.writerow({k: (fmt(v, 6) if isinstance(v, float) else v) for k, v in row.items()})
    log(f"reference vs mpmath: {check}")

    rows, subset_rows = [], []
    exact_l, rk4_l, dop_l, rk45_l = settings(quick)
    subsets = {"all": np.ones(n, bool), **{k: kinds == k for k in np.unique(kinds)}}

    def record(method, setting, tm, res, nfev=None, mask=None, domain="all points",
               npts=None, extra_subsets=True):
        st = C.error_stats(ref if mask is None else ref, res, mask)
        npts = npts if npts is not None else n
        for key in ("worst_omega_index", "worst_s_kink_index"):
            i = st.pop(key, -1)
            if i is not None and i >= 0:
                st[key.replace("_index", "_point")] = {
                    "D": float(P["D"][i]), "sigma1": float(P["sigma1"][i]), "c": float(P["c"][i]),
                    "J": float(P["J"][i]), "r": float(P["r"][i]), "subset": str(P["subset"][i]),
                    "family": str(P["family"][i])}
        row = {"method": method, "setting": setting, "seconds_per_point": tm.median / npts,
               "points_per_second": npts / tm.median, "first_call_seconds": tm.first,
               "repeats": tm.repeats, "error_domain": domain, "points": npts, **st}
        rows.append(row)
        if extra_subsets:
            for sname, sm in subsets.items():
                s2 = C.error_stats(ref, res, sm if mask is None else (sm & mask))
                s2.pop("worst_omega_index", None)
                s2.pop("worst_s_kink_index", None)
                subset_rows.append({"method": method, "setting": setting, "subset": sname, **s2})
        log(f"  {method:>6s} {setting:>22s}: {npts / tm.median:12,.0f} pts/s  "
            f"omega med {fmt(st['median_rel_error_omega'])} max {fmt(st['max_rel_error_omega'])}"
            f"  s_kink max {fmt(st['max_rel_error_s_kink'])}  kink wrong "
            f"{fmt(st['kink_misclassified_fraction'])}")
        return row

    log("kinkmap methods on the benchmark grid (warm, median of repeats):")
    for rtol in exact_l:
        tm, res = C.time_warm(lambda rtol=rtol: C.run_method("exact", *flat(P), {"rtol": rtol}),
                              repeats=repeats)
        record("exact", f"rtol={rtol:g}", tm, res)
    for h in rk4_l:
        tm, res = C.time_warm(lambda h=h: C.run_method("rk4", *flat(P), {"h": h}),
                              repeats=repeats, budget=60)
        record("rk4", f"h={h:g}" + (" (default)" if h == 0.05 else ""), tm, res)
    for variant in ("consistent", "published"):
        tm, res = C.time_warm(lambda v=variant: C.run_method(
            "ebm", *flat(P), {"variant": v}, outputs=["regime", "kink", "omega"]), repeats=repeats)
        res = {**res, "s_kink": np.full(n, np.nan)}
        record("ebm", f"variant={variant}", tm, res)
        full = C.run_method("ebm", *flat(P), {"variant": variant})
        valid = full["ebm_status"] == 0
        record("ebm", f"variant={variant} [valid]", tm, res, mask=valid,
               domain="ebm_status == valid only (zero-crossing orbits, J = 0)",
               extra_subsets=False)

    # scipy peer on a random subsample of the rectangles
    n_ivp = 20 if quick else 200
    rect = np.flatnonzero(kinds == "rectangle")
    idx = np.sort(rng.choice(rect, n_ivp, replace=False))
    sub_mask = np.zeros(n, bool)
    sub_mask[idx] = True
    fl_sub = flat(P, idx)
    ref_sub = {k: v[idx] for k, v in ref.items()}
    log(f"scipy solve_ivp on {n_ivp} random rectangle points (looped, one call per point):")
    ivp_rows = {}
    for meth, ladder in (("DOP853", dop_l), ("RK45", rk45_l)):
        for rtol in ladder:
            C.ivp_batch(*(x[:1] for x in fl_sub), meth, rtol)         # warm (imports)
            samples = []
            reps = repeats if not quick else 3
            for _ in range(reps):
                t0 = time.perf_counter()
                res, nfev = C.ivp_batch(*fl_sub, meth, rtol)
                samples.append(time.perf_counter() - t0)
            tm = C.Timing(math.nan, float(np.median(samples)), min(samples), reps, samples)
            full = {"regime": np.full(n, C.INVALID, np.int8), "omega": np.full(n, np.nan),
                    "s_kink": np.full(n, np.nan)}
            for k in full:
                full[k][idx] = res[k]
            st_row = record(f"scipy {meth}", f"rtol={rtol:g}, atol=1e-3*rtol", tm,
                            full, mask=sub_mask, domain=f"{n_ivp} random rectangle points",
                            npts=n_ivp, extra_subsets=False)
            st_row["median_nfev"] = float(np.median(nfev))
            ivp_rows[(meth, rtol)] = st_row
    # kinkmap exact on exactly the same points, tiled to a batch (side by side)
    reps_tile = max(1, (20_000 if quick else 200_000) // n_ivp)
    tiled = [np.ascontiguousarray(np.tile(x, reps_tile)) for x in fl_sub]
    side = {}
    for rtol in (1e-10, 1e-12):
        tm, res = C.time_warm(lambda rtol=rtol: C.run_method("exact", *tiled, {"rtol": rtol}),
                              repeats=repeats)
        side[rtol] = {"seconds_per_point": tm.median / tiled[0].size,
                      "first_call_s": tm.first, "repeats": tm.repeats,
                      "points": tiled[0].size}
        res_one = {k: v[:n_ivp] for k, v in res.items()}
        st = C.error_stats(ref_sub, res_one)
        side[rtol].update(st)
        log(f"  exact rtol={rtol:g} on the same {n_ivp} points tiled x{reps_tile}: "
            f"{tiled[0].size / tm.median:,.0f} pts/s")

    # RK4 on the seed's Figure 1 point
    log("RK4 on the seed's Figure 1 point (D=0.8, sigma1=1e-5, c=0.01, J=0, r=1):")
    import kinkmap
    mp_fig1 = _mpref.reference(**FIG1)
    fig1 = {"mp_omega": mp_fig1["omega"], "exact_default_omega": kinkmap.orbit(
        FIG1["D"], FIG1["sigma1"], c=FIG1["c"]).omega}
    n_fig = 10_000 if quick else 100_000
    fl_fig = [np.full(n_fig, FIG1[k]) for k in ("D", "sigma1", "c", "J", "r")]
    for h in ([0.05] if quick else [0.2, 0.1, 0.05, 0.02]):
        tm, res = C.time_warm(lambda h=h: C.run_method("rk4", *fl_fig, {"h": h}), repeats=repeats)
        om = kinkmap.orbit(FIG1["D"], FIG1["sigma1"], c=FIG1["c"], method="rk4", h=h).omega
        fig1[f"h={h:g}"] = {"omega": om, "rel_error_vs_mpmath": abs(om - mp_fig1["omega"]) / mp_fig1["omega"],
                            "points_per_second": n_fig / tm.median, **tm.as_dict()}
        log(f"  h={h:g}: omega rel error {fig1[f'h={h:g}']['rel_error_vs_mpmath']:.3g}, "
            f"{n_fig / tm.median:,.0f} pts/s on {n_fig} copies")
    for variant in ("consistent", "published"):
        om = kinkmap.orbit(FIG1["D"], FIG1["sigma1"], c=FIG1["c"], method="ebm", variant=variant).omega
        fig1[f"ebm_{variant}_rel_error"] = abs(om - mp_fig1["omega"]) / mp_fig1["omega"]
    rk4_default_row = next(rw for rw in rows if rw["method"] == "rk4" and "default" in rw["setting"]) \
        if any(rw["method"] == "rk4" and "default" in rw["setting"] for rw in rows) else None
    fig1["rk4_default_grid_points_per_second"] = (rk4_default_row["points_per_second"]
                                                  if rk4_default_row else math.nan)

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
    sub_cols = ["method", "setting", "subset", "n_points", "n_omega", "median_rel_error_omega",
                "max_rel_error_omega", "n_s_kink", "max_rel_error_s_kink",
                "kink_misclassified_fraction", "regime_mismatch_fraction", "nan_in_oscillation"]
    with open(out / "work_precision_by_subset.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=sub_cols, extrasaction="ignore")
        w.writeheader()
        for row in subset_rows:
            w.writerow({k: (fmt(v, 4) if isinstance(v, float) else v) for k, v in row.items()})
    plot(rows, out / "work_precision.png", info, n, n_ivp)
    info["load_average_at_end"] = list(__import__("os").getloadavg())
    C.write_json(out / "work_precision.json", {
        "machine": info, "quick": quick, "grid_points": n,
        "grid_counts": {k: int(np.sum(kinds == k)) for k in np.unique(kinds)},
        "families": [list(f) for f in C.FAMILIES],
        "reference_counts": counts, "reference_seconds": ref_seconds,
        "reference_rtols": list(C.REF_RTOLS),
        "reference_choice": {f"{rt:g}": int(np.sum(ref["choice"] == k))
                             for k, rt in enumerate(C.REF_RTOLS)},
        "reference_untrusted": n_untrusted,
        "reference_untrusted_by_subset": {k: int(np.sum(~trusted & (kinds == k)))
                                          for k in np.unique(kinds)},
        "reference_max_disagreement": float(np.max(disagreement[np.isfinite(disagreement)]))
        if np.any(np.isfinite(disagreement)) else math.nan,
        "reference_check": check, "rows": rows, "side_by_side": {str(k): v for k, v in side.items()},
        "dop853_ratio": ratio, "fig1": fig1, "map": hmap,
        "elapsed_s": time.perf_counter() - t_start})
    log(f"wrote {out / 'work_precision.csv'}, .png, .json, reference_check.csv "
        f"in {time.perf_counter() - t_start:.0f} s")


def plot(rows, path, info, n, n_ivp):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), sharey=True)
    styles = {"exact": ("C0", "o"), "rk4": ("C1", "s"), "ebm": ("C2", "D"),
              "scipy DOP853": ("C3", "^"), "scipy RK45": ("C4", "v")}
    for ax, key, title in ((axes[0], "median_rel_error_omega", "median"),
                           (axes[1], "max_rel_error_omega", "maximum")):
        pts = []
        for method, (col, mk) in styles.items():
            sel = [r for r in rows if r["method"] == method and r["error_domain"] == "all points"
                   or (r["method"] == method and method.startswith("scipy"))]
            xs = np.array([max(r[key], 1e-17) for r in sel])
            ys = np.array([r["seconds_per_point"] for r in sel])
            ok = np.isfinite(xs) & np.isfinite(ys)
            if not ok.any():
                continue
            ax.plot(xs[ok], ys[ok], marker=mk, color=col, label=method, lw=1.2)
            for r, x, y in zip(sel, xs, ys):
                if np.isfinite(x):
                    lab = r["setting"].replace(", atol=1e-3*rtol", "").replace(" (default)", "*")
                    lab = lab.replace("variant=", "")
                    dy = -9 if lab == "published" else 3
                    ax.annotate(lab, (x, y), fontsize=6, xytext=(3, dy), textcoords="offset points")
                    pts.append((x, y))
        # Pareto front: points no other point beats in both time and error
        pts = sorted(set(pts))
        front, best = [], math.inf
        for x, y in pts:
            if y < best:
                front.append((x, y))
                best = y
        if front:
            fx, fy = zip(*front)
            ax.step(fx, fy, where="post", color="k", ls="--", lw=0.8, alpha=0.6,
                    label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{title} relative error of omega (vs the reference; 0 drawn at 1e-17)")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(f"{title} error")
    axes[0].set_ylabel("warm seconds per grid point")
    axes[0].legend(fontsize=8, loc="center right")
    fig.suptitle(f"kinkmap work-precision: {n} grid points (scipy: {n_ivp}-point subsample, "
                 f"looped); {info['nproc']} CPUs, {info['cpu_model']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    main()
