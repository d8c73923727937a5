"""Every named hard case, each method against the mpmath reference.

    python benchmarks/hard_cases.py [--quick] [--out DIR]

Writes hard_cases.md and hard_cases.json to results/ (results/quick/ with --quick).

The cases (docs/reliability.md, "Hard cases"): D within 1e-3 (and 1e-6) of 1/r; orbits
within 1e-6 of a separatrix on both sides; curvatures as small as 1e-3; J > 0;
r != 1; sigma1 < 0; c < 0; points within 1e-6 (relative, in sigma1) of the kink
boundary on both sides, located with kinkmap.boundary.

Every (case, method) runs in a separate worker process with a time limit, so a hang
is recorded as a hang and never stops the study. "Stable" means: finished within the
limit, raised nothing, and every value its regime promises is finite (omega for an
oscillation, s_kink for a kink; kinkmap's EBM gives no s_kink).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp_
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C        # noqa: E402

REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
METHODS = (
    ("exact", "kinkmap", {}, "exact (rtol=1e-12, default)"),
    ("exact", "kinkmap", {"rtol": 1e-8}, "exact rtol=1e-8"),
    ("rk4", "kinkmap", {}, "rk4 controlled (rtol=1e-9, default)"),
    ("rk4", "kinkmap", {"h": 0.05}, "rk4 h=0.05 (the seed's fixed step)"),
    ("rk4", "kinkmap", {"h": 0.005}, "rk4 h=0.005"),
    ("ebm", "kinkmap", {"variant": "consistent"}, "ebm consistent (default)"),
    ("ebm", "kinkmap", {"variant": "published"}, "ebm published"),
    ("DOP853", "ivp", {"rtol": 1e-10}, "scipy DOP853 rtol=1e-10"),
)
TIMEOUT = {"kinkmap": 60.0, "ivp": 120.0, "mp": 600.0}
REF_DPS = 60


# ------------------------------------------------------------------ worker process
def _worker(conn):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _common
    import _mpref

    import kinkmap
    while True:
        msg = conn.recv()
        if msg is None:
            return
        kind, name, p, opts = msg
        t0 = time.perf_counter()
        try:
            if kind == "kinkmap":
                o = kinkmap.orbit(p["D"], p["sigma1"], c=p["c"], J=p["J"], r=p["r"],
                                  method=name, **opts)
                res = {"regime": o.regime, "omega": o.omega, "s_kink": o.s_kink,
                       "kappa_min": o.kappa_min, "kappa_max": o.kappa_max,
                       "ebm_status": o.ebm_status, "rel_error": o.rel_error}
            elif kind == "ivp":
                code, om, sk, nfev = _common.ivp_point(p["D"], p["sigma1"], p["c"], p["J"],
                                                       p["r"], name, opts["rtol"])
                res = {"regime": REGIMES[code], "omega": om, "s_kink": sk, "nfev": int(nfev)}
            else:
                # 60 digits: next to a saddle F(D) - F(k) cancels ~15 of them (at 30 the
                # reference of a kink 1e-6 past the sigma1 > 0 boundary was 1.2e-11 off)
                res = _mpref.reference(p["D"], p["sigma1"], p["c"], p["J"], p["r"], dps=REF_DPS)
            conn.send(("ok", res, time.perf_counter() - t0))
        except Exception as exc:      # noqa: BLE001 - recorded as instability
            conn.send(("error", f"{type(exc).__name__}: {exc}", time.perf_counter() - t0))


class Worker(C.ChildProcess):
    def __init__(self):
        super().__init__(_worker, mp_.get_context("spawn"))   # never fork after OpenMP ran

    def run(self, kind, name, p, opts, timeout):
        self.parent.send((kind, name, p, opts))
        if self.parent.poll(timeout):
            try:
                return self.parent.recv()
            except EOFError:
                self.restart()
                return ("error", "worker died", math.nan)
        self.restart()
        return ("hang", f"no answer within {timeout:g} s (process killed)", timeout)


# ------------------------------------------------------------------ the cases
def cases(quick=False):
    import kinkmap
    out = []

    def add(group, name, D, sigma1, c=0.0, J=0.0, r=1.0):
        out.append({"group": group, "name": name,
                    "p": {"D": float(D), "sigma1": float(sigma1), "c": float(c),
                          "J": float(J), "r": float(r)}})

    g = "D near 1/r"
    add(g, "D = 1/r - 1e-3, sigma1 = 1e-5 (oscillation)", 1 - 1e-3, 1e-5, 0.01)
    add(g, "D = 1/r - 1e-6, sigma1 = 1e-5", 1 - 1e-6, 1e-5, 0.01)
    add(g, "D = 1/r - 1e-3, sigma1 = 0.05 (kink)", 1 - 1e-3, 0.05, 0.01)
    add(g, "r = 2: D = (1 - 1e-3)/r, sigma1 = 0.01", (1 - 1e-3) / 2, 0.01, 0.01, 0.0, 2.0)
    g = "separatrix +-1e-6"
    for s1, c in ((1e-5, 0.01), (0.02, 0.1)) if not quick else ((1e-5, 0.01),):
        dsep = C.separatrix_D(s1, c, 1.0)
        for sgn, side in ((1, "outside (crosses zero)"), (-1, "inside (one well)")):
            add(g, f"D = D_sep (1 {'+' if sgn > 0 else '-'} 1e-6), {side}; c={c:g}, "
                   f"sigma1={s1:g}, D_sep={dsep:.6f}", dsep * (1 + sgn * 1e-6), s1, c)
    g = "small curvature"
    add(g, "D = 1e-3, c = -0.05, sigma1 = 0.01 (harmonic limit)", 1e-3, 0.01, -0.05)
    add(g, "D = 1e-3, c = 0.01, sigma1 = 1e-5 (inner turning point of a one-well orbit)",
        1e-3, 1e-5, 0.01)
    add(g, "J = 8e-5, D = 0.3, c = -0.05: kappa_min ~ 1e-3 (near the J wall)", 0.3, 1e-3,
        -0.05, 8e-5)
    g = "J > 0"
    add(g, "J = 0.01, c = 0.05, D = 0.3, sigma1 = 0.01", 0.3, 0.01, 0.05, 0.01)
    add(g, "J = 0.01, c = 0.05, D = 0.8, sigma1 = 0.08 (kink)", 0.8, 0.08, 0.05, 0.01)
    add(g, "J = 0.01, c = 0.05, D = 0.02 (start near the wall)", 0.02, 0.01, 0.05, 0.01)
    g = "r != 1"
    add(g, "r = 0.5, D = 1.5, sigma1 = 0.05, c = 0.01", 1.5, 0.05, 0.01, 0.0, 0.5)
    add(g, "r = 2, D = 0.3, sigma1 = 0.01, c = 0.01", 0.3, 0.01, 0.01, 0.0, 2.0)
    g = "sigma1 < 0"
    add(g, "sigma1 = -0.05, D = 0.8, c = 0.01", 0.8, -0.05, 0.01)
    add(g, "sigma1 = -1, D = 0.5, c = 0.01", 0.5, -1.0, 0.01)
    g = "c < 0"
    add(g, "c = -0.05, D = 0.5, sigma1 = 0.01", 0.5, 0.01, -0.05)
    add(g, "c = -1, D = 0.9, sigma1 = 0.1", 0.9, 0.1, -1.0)
    g = "kink boundary +-1e-6"
    spots = [(0.5, 0.01, 0.0, 1.0), (0.9, 0.01, 0.0, 1.0), (0.3, 0.05, 0.01, 1.0),
             (1.0, 0.01, 0.0, 0.5), (0.5, -0.05, 0.0, 1.0)]
    if quick:
        spots = spots[:2]
    for D, c, J, r in spots:
        bd = kinkmap.boundary([D], c=c, J=J, r=r, sigma1_range=(-1.0, 10.0))
        sc = float(bd.sigma1_critical.values[0])
        if not math.isfinite(sc):
            continue
        for sgn, side in ((1, "above: kink"), (-1, "below: no kink")):
            add(g, f"sigma1 = sigma1_c (1 {'+' if sgn > 0 else '-'} 1e-6) [{side}]; D={D:g}, "
                   f"c={c:g}, J={J:g}, r={r:g}, sigma1_c={sc:.10g}",
                D, sc * (1 + sgn * 1e-6 * np.sign(sc)), c, J, r)
    if quick:       # one case per group; both sides where sides are the point
        keep, seen = [], {}
        for case in out:
            n = seen.get(case["group"], 0)
            if n < (2 if case["group"].endswith("+-1e-6") else 1):
                keep.append(case)
            seen[case["group"]] = n + 1
        out = keep
    return out


def assess(res, ref):
    """(stable, reason, regime ok, relative error of the regime's value)."""
    status, val, dt = res
    if status == "hang":
        return False, "hang", False, math.nan
    if status == "error":
        return False, f"raised {val}", False, math.nan
    reg = val["regime"]
    if reg == "oscillation" and not math.isfinite(val["omega"]):
        return False, "NaN omega for an oscillation", False, math.nan
    if reg == "kink" and not math.isfinite(val["s_kink"]) and val.get("ebm_status") is None:
        return False, "NaN s_kink for a kink", False, math.nan
    ok = reg == ref["regime"]
    err = math.nan
    if ok and reg == "oscillation":
        err = abs(val["omega"] - ref["omega"]) / ref["omega"]
    elif ok and reg == "kink" and math.isfinite(val.get("s_kink", math.nan)):
        err = abs(val["s_kink"] - ref["s_kink"]) / ref["s_kink"]
    return True, ("unresolved (budget)" if reg == "unresolved" else ""), ok, err


def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    t_start = time.perf_counter()

    def log(msg):
        print(f"[hard_cases {time.perf_counter() - t_start:6.1f}s] {msg}", flush=True)

    info = C.machine_info()
    todo = cases(args.quick)
    methods = METHODS if not args.quick else tuple(m for m in METHODS if m[3] in (
        "exact (rtol=1e-12, default)", "rk4 controlled (rtol=1e-9, default)",
        "rk4 h=0.05 (the seed's fixed step)", "ebm consistent (default)",
        "scipy DOP853 rtol=1e-10"))
    log(f"{len(todo)} cases x {len(methods)} methods")
    worker = Worker()
    results = []
    try:
        for case in todo:
            p = case["p"]
            ref = worker.run("mp", "", p, {}, TIMEOUT["mp"])
            entry = {**case, "reference": ref[1] if ref[0] == "ok" else None,
                     "reference_status": ref[0], "reference_seconds": ref[2], "methods": []}
            if ref[0] != "ok":
                entry["reference_error"] = ref[1]
            log(f"{case['group']}: {case['name']}")
            log(f"    mpmath: {ref[1]['regime'] if ref[0] == 'ok' else ref}"
                f" omega={ref[1]['omega'] if ref[0] == 'ok' else '-'} "
                f"s_kink={ref[1]['s_kink'] if ref[0] == 'ok' else '-'} ({ref[2]:.1f} s)")
            for name, kind, opts, label in methods:
                res = worker.run(kind, name, p, opts, TIMEOUT[kind])
                if ref[0] == "ok":
                    stable, reason, regime_ok, err = assess(res, ref[1])
                else:
                    stable, reason, regime_ok, err = (res[0] == "ok", "", None, math.nan)
                entry["methods"].append({"method": label, "status": res[0],
                                         "result": res[1], "seconds": res[2],
                                         "stable": stable, "reason": reason,
                                         "regime_ok": regime_ok, "rel_error": err})
                got = res[1]["regime"] if res[0] == "ok" else res[0]
                log(f"    {label:>28s}: {got:>11s} err {err:.3g} "
                    f"{'stable' if stable else 'UNSTABLE ' + reason} ({res[2]:.2f} s)")
            results.append(entry)
    finally:
        worker.close()
    info["load_average_at_end"] = list(__import__("os").getloadavg())
    C.write_json(out / "hard_cases.json", {"machine": info, "quick": args.quick,
                                           "cases": results,
                                           "elapsed_s": time.perf_counter() - t_start})
    write_md(out / "hard_cases.md", results, methods, info)
    log(f"wrote {out / 'hard_cases.md'} in {time.perf_counter() - t_start:.0f} s")


def _v(x):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-" if x is None or math.isnan(x) else str(x)
    return f"{x:.15g}"


def write_md(path, results, methods, info):
    L = ["# Hard cases: every method against the mpmath reference", "", C.machine_md(info), "",
         "Reference: `benchmarks/_mpref.py` (F of docs/model.md, turning points by "
         f"mpmath.findroot, period / s_kink by tanh-sinh mpmath.quad, dps = {REF_DPS}). "
         "Each cell: the method's regime, "
         "and the relative error of omega (oscillation) or s_kink (kink) against the reference "
         "when the regime agrees. **Stable** = finished within the time limit "
         f"({TIMEOUT['kinkmap']:g} s kinkmap, {TIMEOUT['ivp']:g} s scipy), raised nothing, "
         "and no NaN where the regime promises a value. A regime differing from the "
         "reference is marked **wrong regime**.", ""]
    # per-method summary
    L += ["## Summary per method", "", "| method | stable | right regime | max rel. error (right regime) | worst case |",
          "|---|---:|---:|---:|---|"]
    for _, _, _, label in methods:
        cells = [(e, m) for e in results for m in e["methods"] if m["method"] == label]
        n = len(cells)
        st = sum(m["stable"] for _, m in cells)
        ok = sum(bool(m["regime_ok"]) for _, m in cells)
        errs = [(m["rel_error"], e["name"]) for e, m in cells if math.isfinite(m["rel_error"])]
        worst = max(errs) if errs else (math.nan, "-")
        L.append(f"| {label} | {st}/{n} | {ok}/{n} | {worst[0]:.3g} | {worst[1] if errs else '-'} |")
    L.append("")
    group = None
    for e in results:
        if e["group"] != group:
            group = e["group"]
            L += [f"## {group}", ""]
        p = e["p"]
        ref = e["reference"]
        L.append(f"### {e['name']}")
        L.append("")
        L.append(f"D = {_v(p['D'])}, sigma1 = {_v(p['sigma1'])}, c = {p['c']:g}, J = {p['J']:g}, "
                 f"r = {p['r']:g}  ")
        if ref is None:
            L.append(f"mpmath reference failed: {e.get('reference_error')}")
        else:
            L.append(f"mpmath: **{ref['regime']}**, omega = {_v(ref['omega'])}, s_kink = "
                     f"{_v(ref['s_kink'])}, curvature range [{_v(ref['k_lo'])}, {_v(ref['k_hi'])}], "
                     f"quadrature error estimate {ref['quad_error']:.1g} "
                     f"({e['reference_seconds']:.1f} s)")
        L += ["", "| method | regime | value | rel. error | stable | s |", "|---|---|---:|---:|---|---:|"]
        for m in e["methods"]:
            if m["status"] == "ok":
                r = m["result"]
                reg = r["regime"] + ("" if m["regime_ok"] or ref is None else " (**wrong regime**)")
                if r.get("ebm_status"):
                    reg += f" [ebm_status {r['ebm_status']}]"
                val = r["omega"] if r["regime"] == "oscillation" else r.get("s_kink", math.nan)
            else:
                reg, val = m["status"], math.nan
            L.append(f"| {m['method']} | {reg} | {_v(val)} | "
                     f"{m['rel_error']:.2g} | {'yes' if m['stable'] else '**no**: ' + m['reason']}"
                     f"{' (' + m['reason'] + ')' if m['stable'] and m['reason'] else ''} | {m['seconds']:.2f} |")
        L.append("")
    path.write_text("\n".join(L) + "\n")


if __name__ == "__main__":
    main()
