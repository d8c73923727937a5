"""kinkmap's exact method side by side with compiled ODE peers, one thread, in one run.

    python benchmarks/peers.py [--quick] [--out DIR] [--cpu N] [--rounds 7]

The peers (``pip install ".[bench]"``; a peer that does not import is reported, not
faked): scipy ``solve_ivp`` DOP853; CyRK's Numba ``nbsolve_ivp`` (rk_method=2, DOP853)
and ``nbsolve2_ivp`` (Numba calling CyRK's C++ solver, "DOP853"), both called from an
njit loop over the points; CyRK ``pysolve_ivp`` DOP853 (C++ solver, Python right-hand
side and events); diffrax ``Dopri8`` (jax on CPU, float64), jit-compiled, batched by
``jax.vmap`` and, separately, by ``jax.lax.map`` (one point after another in one
compiled loop).

Two ways to get omega:

* **events** (scipy, CyRK ``pysolve_ivp``, diffrax): from rest at D, integrate up to
  s = 2000 with two terminal events, kappa' = 0 (the first turning point, half a
  period by time reversal) and r|kappa| = 1 - 1e-10 (the kink limit), as
  ``_common.ivp_point`` does; the peer classifies the point itself.
* **one known half period, no event search** (CyRK's Numba entry points have no events
  in 0.20; diffrax also run this way for comparison): integrate exactly over
  [0, T_ref/2], T_ref the mpmath period, and take omega = pi / s* with
  s* = T_ref/2 - kappa'/kappa'' from the final state (one Newton step on kappa' = 0).
  The peer is told the answer's scale and cannot tell a kink from an oscillation:
  a **lower bound on its work**, not a usable method.

The points: the oscillation points (and, for the event peers, the kink points) of the
rectangles of ``reference_sample.py``'s stratified subsample of the benchmark grid, with
errors against its mpmath reference (dps 60). Run ``reference_sample.py`` first.

One thread: before numpy, numba or jax load, ``NUMBA_NUM_THREADS``, ``OMP_NUM_THREADS``,
``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` are 1, ``XLA_FLAGS`` turns off XLA's
multi-threaded Eigen and intra-op parallelism; then the process is pinned to one CPU
(``os.sched_setaffinity``), which bounds every library to one core whatever threads it
starts; the CPU time / wall time of each timed call is recorded as a check. kinkmap
runs its serial kernel (``parallel=False``).

Timing: every method is called once untimed (compile / JIT / first call, reported
apart), its inner repeat count is set so one sample takes >= 0.2 s, then in each of
``--rounds`` rounds every method is timed once, in an order rotated each round, so a
load change on the shared machine hits all of them alike. Reported: the median over
rounds of the seconds per point, and the median over rounds of the paired ratio
kinkmap exact / peer (same round). Nothing here asserts.

Writes peers.md, peers.json and peers_work_precision.png to results/ (results/quick/).
"""

from __future__ import annotations

import os

_ONE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
               "MKL_NUM_THREADS": "1", "JAX_PLATFORMS": "cpu", "JAX_ENABLE_X64": "1",
               "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"}
for _k, _v in _ONE_THREAD.items():          # before numpy / numba / jax are imported
    os.environ[_k] = _v

import argparse      # noqa: E402
import math          # noqa: E402
import statistics    # noqa: E402
import sys           # noqa: E402
import time          # noqa: E402
import warnings      # noqa: E402
from pathlib import Path   # noqa: E402

import numpy as np   # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C            # noqa: E402
import _figures as F           # noqa: E402
import reference_sample as RS  # noqa: E402

GAP = C.KINK_EVENT_GAP          # the kink event fires at r|kappa| = 1 - GAP
S_MAX = 2000.0                  # arclength budget of the event runs (as ivp_point)
MAIN_RTOL = 1e-10
LADDER = (1e-6, 1e-8, 1e-10, 1e-12, 1e-13)
EXACT_LADDER = (1e-6, 1e-8, 1e-10, 1e-12, 1e-14)
RK4_LADDER = (1e-6, 1e-8, 1e-9, 1e-10, 1e-12)   # kinkmap's controlled RK4 (default 1e-9)
QUICK_LADDER = (1e-6, 1e-10)
MIN_SAMPLE_S = 0.2              # one timing sample lasts at least this long
EXACT_TILE_POINTS = 200_000     # kinkmap exact: the points tiled to this batch


def atol_of(rtol):
    return 1e-3 * rtol          # as _common.ivp_point


# ------------------------------------------------------------------ the peers
class Peer:
    """A peer at one tolerance: ``run()`` over the point set returns (omega, s_kink,
    steps per point); ``warm()`` compiles. ``mode`` is 'events' or 'known half period'."""

    def __init__(self, name, rtol, mode, run, warm=None, family="", note=""):
        self.name, self.rtol, self.mode = name, rtol, mode
        self.run, self.warm = run, warm or run
        self.family = family or name            # the figure's line: a key of _figures.SOLVERS
        self.note = note


def _versions():
    out = {}
    for mod, dist in (("CyRK", "CyRK"), ("jax", "jax"), ("jaxlib", "jaxlib"),
                      ("diffrax", "diffrax"), ("equinox", "equinox"),
                      ("optimistix", "optimistix"), ("scipy", "scipy"), ("numba", "numba")):
        try:
            from importlib.metadata import version
            out[dist] = version(dist)
        except Exception:      # noqa: BLE001 - informational
            out[dist] = "missing"
    return out


def scipy_peers(pts, rtols):
    def make(rtol, sub):
        def run():
            res, nfev = C.ivp_batch(*sub, "DOP853", rtol)
            return res["omega"], res["s_kink"], nfev / 12.0       # DOP853: 12 stages/step
        return run
    return [Peer("scipy solve_ivp DOP853", rt, "events", make(rt, pts),
                 warm=make(rt, [x[:2] for x in pts]), family="scipy DOP853 (events)")
            for rt in rtols]


def cyrk_numba_peers(pts, T2, rtols):
    """CyRK's two Numba entry points over [0, T2] per point, from an njit loop."""
    import numba as nb
    from CyRK import nb_diffeq_addr, nbsolve2_ivp, nbsolve_ivp

    @nb.njit
    def f_scalar(k, s1, c, J, r):         # _common._f_scalar, compiled
        x = min(r * abs(k), 1.0 - 1e-16)
        s = math.sqrt((1.0 - x) * (1.0 + x))
        v = -c * k + 0.5 * k ** 3 - 2.0 * math.pi * s1 * r * k / ((1.0 + s) * s)
        if J != 0.0:
            v -= J * J / k ** 3
        return v

    @nb.njit
    def rhs(t, y, s1, c, J, r):
        dy = np.empty(2)
        dy[0] = y[1]
        dy[1] = -f_scalar(y[0], s1, c, J, r)
        return dy

    @nb.njit
    def loop1(D, S, c, J, r, T2, rtol, atol):
        n = D.size
        om, steps = np.empty(n), np.empty(n)
        for i in range(n):
            y0 = np.array([D[i], 0.0])
            res = nbsolve_ivp(rhs, (0.0, T2[i]), y0, args=(S[i], c[i], J[i], r[i]),
                              rtol=rtol, atol=atol, rk_method=2, warnings=False)
            m = res.t.size
            t, k, v = res.t[m - 1], res.y[0, m - 1], res.y[1, m - 1]
            om[i] = math.pi / (t - v / -f_scalar(k, S[i], c[i], J[i], r[i])) \
                if res.success else np.nan
            steps[i] = m - 1
        return om, steps

    def rhs_c(dy, t, y, args):                # the C callback of nbsolve2_ivp
        k = y[0]
        s1, c, J, r = args[0], args[1], args[2], args[3]
        x = min(r * abs(k), 1.0 - 1e-16)
        s = math.sqrt((1.0 - x) * (1.0 + x))
        v = -c * k + 0.5 * k ** 3 - 2.0 * math.pi * s1 * r * k / ((1.0 + s) * s)
        if J != 0.0:
            v -= J * J / k ** 3
        dy[0] = y[1]
        dy[1] = -v
    addr = nb_diffeq_addr(rhs_c)

    @nb.njit
    def loop2(D, S, c, J, r, T2, rtol, atol):
        n = D.size
        om, steps = np.empty(n), np.empty(n)
        args = np.empty(4)
        for i in range(n):
            y0 = np.array([D[i], 0.0])
            args[0], args[1], args[2], args[3] = S[i], c[i], J[i], r[i]
            sol = nbsolve2_ivp(addr, (0.0, T2[i]), y0, method="DOP853", args=args,
                               rtol=rtol, atol=atol)
            m = sol.size
            ok = sol.success
            t, yy = sol.t, sol.y
            tt, k, v = t[m - 1], yy[0, m - 1], yy[1, m - 1]
            steps[i] = sol.steps_taken
            sol.free()
            om[i] = math.pi / (tt - v / -f_scalar(k, S[i], c[i], J[i], r[i])) if ok else np.nan
        return om, steps

    nan = np.full(pts[0].size, np.nan)
    peers = []
    for loop, nm in ((loop1, "CyRK nbsolve_ivp DOP853 (Numba)"),
                     (loop2, "CyRK nbsolve2_ivp DOP853 (Numba -> C++)")):
        for rt in rtols:
            def run(loop=loop, rt=rt, sub=pts, T=T2):
                om, st = loop(*sub, T, rt, atol_of(rt))
                return om, nan[:om.size], st
            peers.append(Peer(nm, rt, "known half period", run,
                              warm=lambda run=run: run(), family=nm + " (lower bound)"))
    return peers


def cyrk_pysolve_peers(pts, rtols):
    """CyRK pysolve_ivp: the C++ DOP853 with scipy-like terminal events, Python callbacks."""
    from CyRK import pysolve_ivp
    f = C._f_scalar

    def point(D, s1, c, J, r, rtol):
        def rhs(dy, t, y):
            dy[0] = y[1]
            dy[1] = -f(y[0], s1, c, J, r)
        a0 = -f(D, s1, c, J, r)

        def turn(t, y):
            return y[1]
        turn.terminal = True
        turn.direction = -1 if a0 > 0 else 1

        def wall(t, y):
            return (1.0 - GAP) - r * abs(y[0])
        wall.terminal = True
        wall.direction = -1
        sol = pysolve_ivp(rhs, (0.0, S_MAX), np.array([D, 0.0]), method="DOP853",
                          events=[turn, wall], rtol=rtol, atol=atol_of(rtol),
                          pass_dy_as_arg=True)
        te, ye = sol.t_events, sol.y_events
        if te[0].size:
            return math.pi / te[0][0], math.nan, sol.steps_taken
        if te[1].size:
            k, v = ye[1][0, 0], ye[1][1, 0]
            return math.nan, te[1][0] + max(1.0 / r - abs(k), 0.0) / max(abs(v), 1e-300), \
                sol.steps_taken
        return math.nan, math.nan, sol.steps_taken

    def make(rt, sub):
        def run():
            out = np.array([point(*(float(x[i]) for x in sub), rt) for i in range(sub[0].size)])
            return out[:, 0], out[:, 1], out[:, 2]
        return run
    return [Peer("CyRK pysolve_ivp DOP853 (C++, Python RHS)", rt, "events", make(rt, pts),
                 warm=make(rt, [x[:2] for x in pts]), family="CyRK pysolve_ivp (events)")
            for rt in rtols]


def diffrax_peers(pts, T2, rtols, with_known=True):
    """diffrax Dopri8, jit over the batch (vmap, lax.map); events and known half period."""
    import diffrax
    import jax
    import jax.numpy as jnp
    import optimistix as optx
    jax.config.update("jax_enable_x64", True)

    def fk(k, s1, c, J, r):
        x = jnp.minimum(r * jnp.abs(k), 1.0 - 1e-16)
        s = jnp.sqrt((1.0 - x) * (1.0 + x))
        v = -c * k + 0.5 * k ** 3 - 2.0 * jnp.pi * s1 * r * k / ((1.0 + s) * s)
        return v - jnp.where(J != 0.0, J * J / k ** 3, 0.0)

    term = diffrax.ODETerm(lambda t, y, a: jnp.stack([y[1], -fk(y[0], *a)]))
    solver = diffrax.Dopri8()

    def known(D, s1, c, J, r, T, rtol, atol):
        sol = diffrax.diffeqsolve(
            term, solver, 0.0, T, None, jnp.stack([D, 0.0]), args=(s1, c, J, r),
            stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
            saveat=diffrax.SaveAt(t1=True), max_steps=100_000)
        k, v = sol.ys[-1, 0], sol.ys[-1, 1]
        om = jnp.pi / (sol.ts[-1] - v / -fk(k, s1, c, J, r))
        ok = sol.result == diffrax.RESULTS.successful
        return jnp.where(ok, om, jnp.nan), jnp.nan * om, sol.stats["num_steps"]

    def events(D, s1, c, J, r, T, rtol, atol):
        sg = jnp.sign(-fk(D, s1, c, J, r))

        def turn(t, y, args, **kw):       # kappa' back to 0; positive at s = 0
            return jnp.where(t > 0, y[1] * sg, 1.0)

        def wall(t, y, args, **kw):
            return (1.0 - GAP) - args[3] * jnp.abs(y[0])
        ev = diffrax.Event((turn, wall), root_finder=optx.Newton(rtol=1e-14, atol=1e-14))
        sol = diffrax.diffeqsolve(
            term, solver, 0.0, S_MAX, None, jnp.stack([D, 0.0]), args=(s1, c, J, r),
            stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
            saveat=diffrax.SaveAt(t1=True), event=ev, max_steps=100_000)
        t, k, v = sol.ts[-1], sol.ys[-1, 0], sol.ys[-1, 1]
        m_turn, m_wall = sol.event_mask
        om = jnp.where(m_turn, jnp.pi / t, jnp.nan)
        sk = jnp.where(m_wall, t + jnp.maximum(1.0 / r - jnp.abs(k), 0.0)
                       / jnp.maximum(jnp.abs(v), 1e-300), jnp.nan)
        return om, sk, sol.stats["num_steps"]

    compiled = {}
    for fn_name, fn in (("events", events), ("known", known)):
        if fn_name == "known" and not with_known:
            continue
        vm = jax.jit(jax.vmap(fn, in_axes=(0, 0, 0, 0, 0, 0, None, None)))
        lm = jax.jit(lambda *a, fn=fn: jax.lax.map(lambda x: fn(*x[:6], a[6], a[7]), a[:6]))
        compiled[(fn_name, "vmap")] = vm
        compiled[(fn_name, "lax.map")] = lm
    peers = []
    for (fn_name, batch), fj in compiled.items():
        for rt in rtols:
            def run(fj=fj, rt=rt, sub=pts, T=T2):
                out = fj(*(jnp.asarray(x) for x in sub), jnp.asarray(T),
                         jnp.asarray(rt), jnp.asarray(atol_of(rt)))
                return tuple(np.asarray(jax.block_until_ready(o), float) for o in out)
            mode = "events" if fn_name == "events" else "known half period"
            nm = f"diffrax Dopri8, {batch}"
            peers.append(Peer(nm, rt, mode, run, warm=run,
                              family=f"diffrax {batch} ({'events' if mode == 'events' else 'lower bound'})"))
    return peers


def rk4_peer(pts, rtols):
    """kinkmap's controlled RK4 (Sundman time, step doubling), serial kernel, tiled as
    exact_peer: the time-stepping method of kinkmap beside the peers."""
    reps = max(1, (EXACT_TILE_POINTS // 10) // pts[0].size)
    tiled = [np.ascontiguousarray(np.tile(x, reps)) for x in pts]
    out = []
    for rt in rtols:
        def run(rt=rt):
            res = C.run_method("rk4", *tiled, options={"rtol": rt},
                               outputs=["regime", "omega", "s_kink"], parallel=False)
            n = pts[0].size
            return res["omega"][:n], res["s_kink"][:n], np.full(n, np.nan)
        p = Peer("kinkmap rk4 controlled", rt, "kinkmap", run, family="kinkmap rk4 controlled")
        p.points_per_call = tiled[0].size
        out.append(p)
    return out


def exact_peer(pts, rtols):
    """kinkmap exact, serial kernel, the points tiled to EXACT_TILE_POINTS."""
    reps = max(1, EXACT_TILE_POINTS // pts[0].size)
    tiled = [np.ascontiguousarray(np.tile(x, reps)) for x in pts]
    out = []
    for rt in rtols:
        def run(rt=rt):
            res = C.run_method("exact", *tiled, options={"rtol": rt},
                               outputs=["regime", "omega", "s_kink"], parallel=False)
            n = pts[0].size
            return res["omega"][:n], res["s_kink"][:n], np.full(n, np.nan)
        p = Peer("kinkmap exact", rt, "exact", run, family="kinkmap exact")
        p.points_per_call = tiled[0].size
        out.append(p)
    return out


# ------------------------------------------------------------------ timing
def cpu_wall(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    res = fn()
    return time.perf_counter() - t0, time.process_time() - c0, res


def measure(peers, npts, rounds, log):
    """Warm each peer, calibrate its inner repeats, then time all in rotated rounds."""
    rec = {}
    for p in peers:
        wall, cpu, _ = cpu_wall(p.warm)
        first = wall
        wall, cpu, res = cpu_wall(p.run)             # one call: for the calibration
        inner = max(1, math.ceil(MIN_SAMPLE_S / max(wall, 1e-6)))
        rec[id(p)] = {"first_call_s": first, "inner": inner, "samples": [], "cpu": [],
                      "result": res, "points_per_call": getattr(p, "points_per_call", npts)}
        log(f"    warm {p.name} rtol={p.rtol:g}: first call {first:.2f} s, one call "
            f"{wall * 1e3:.1f} ms, {inner} per sample")
    for k in range(rounds):
        order = peers[k % len(peers):] + peers[:k % len(peers)]
        for p in order:
            r = rec[id(p)]
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(r["inner"]):
                p.run()
            wall = time.perf_counter() - t0
            r["samples"].append(wall / r["inner"] / r["points_per_call"])
            r["cpu"].append((time.process_time() - c0) / wall)
        log(f"    round {k + 1}/{rounds} done, load {os.getloadavg()[0]:.2f}")
    return rec


# ------------------------------------------------------------------ errors
def errors(om, sk, ref, mask_osc, mask_kink):
    eo = C.rel_error(om[mask_osc], ref["omega"][mask_osc])
    ek = C.rel_error(sk[mask_kink], ref["s_kink"][mask_kink]) if mask_kink.any() else np.array([])
    okf = np.isfinite(eo)
    okk = np.isfinite(ek)
    return {"n_omega": int(mask_osc.sum()), "omega_failed": int(np.sum(~okf)),
            "median_omega": float(np.median(eo[okf])) if okf.any() else math.nan,
            "max_omega": float(np.max(eo[okf])) if okf.any() else math.nan,
            "n_s_kink": int(mask_kink.sum()), "s_kink_failed": int(np.sum(~okk)),
            "median_s_kink": float(np.median(ek[okk])) if okk.any() else math.nan,
            "max_s_kink": float(np.max(ek[okk])) if okk.any() else math.nan}


# ------------------------------------------------------------------ main
def main(argv=None):
    ap = C.add_common_args(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    ap.add_argument("--cpu", type=int, default=None,
                    help="pin the process to this CPU (default: the last allowed one)")
    ap.add_argument("--rounds", type=int, default=None, help="timing rounds (default 7, quick 3)")
    ap.add_argument("--report-only", action="store_true",
                    help="only redraw the figure and rewrite peers.md from peers.json")
    args = ap.parse_args(argv)
    out = C.out_dir(args)
    if args.report_only:
        import json
        summary = json.loads((out / "peers.json").read_text())
        if "oscillation ladder" in summary["results"]:
            plot(summary["results"]["oscillation ladder"], out / "peers_work_precision.png",
                 summary["machine"])
        (out / "peers.md").write_text(markdown(summary))
        return 0
    rounds = args.rounds or (3 if args.quick else 7)
    t_start = time.perf_counter()
    lines = []

    def log(msg):
        lines.append(msg)
        print(msg, flush=True)

    allowed = sorted(os.sched_getaffinity(0))
    cpu = allowed[-1] if args.cpu is None else args.cpu
    os.sched_setaffinity(0, {cpu})
    info = C.machine_info()
    info["pinned_cpu"] = cpu
    info["one_thread_env"] = dict(_ONE_THREAD)
    info["peer_versions"] = _versions()

    ref = RS.study_reference(out, args.quick)
    if ref is None:
        log("no complete mpmath reference sample (results/reference_sample.jsonl): run "
            "`nice -n 19 python benchmarks/reference_sample.py` first")
        return 2
    rect = np.array([C.subset_kind(s) == "rectangle" for s in ref["subset"]])
    osc = rect & ref["trusted"] & (ref["regime"] == C.OSC) & np.isfinite(ref["omega"])
    kink = rect & ref["trusted"] & (ref["regime"] == C.KINK) & np.isfinite(ref["s_kink"])
    keys = ("D", "sigma1", "c", "J", "r")
    sets = {}
    for nm, m in (("oscillation", osc), ("kink", kink)):
        idx = np.flatnonzero(m)
        sets[nm] = {"idx": idx, "pts": [np.ascontiguousarray(ref[k][idx]) for k in keys],
                    "ref": {k: ref[k][idx] for k in ("omega", "s_kink", "family")},
                    "T2": np.ascontiguousarray(np.pi / ref["omega"][idx])}
    per_fam = ", ".join(f"{f} {np.sum(osc & (ref['family'] == f))}"
                        for f in dict.fromkeys(ref["family"]))
    log(f"points: {osc.sum()} oscillation and {kink.sum()} kink points of the reference "
        f"sample's rectangles ({per_fam} oscillation); "
        f"pinned to CPU {cpu} of {allowed}; load {os.getloadavg()[0]:.2f}")
    missing = {}

    def build(setname, rtols, exact_rtols, with_known=True, rk4_rtols=()):
        s = sets[setname]
        pts, T2 = s["pts"], s["T2"]
        peers = exact_peer(pts, exact_rtols) + rk4_peer(pts, rk4_rtols) + scipy_peers(pts, rtols)
        for label, fn in (("CyRK (Numba)", lambda: cyrk_numba_peers(pts, T2, rtols)
                           if with_known else []),
                          ("CyRK pysolve_ivp", lambda: cyrk_pysolve_peers(pts, rtols)),
                          ("diffrax", lambda: diffrax_peers(pts, T2, rtols, with_known))):
            try:
                peers += fn()
            except ImportError as exc:
                missing[label] = f"{type(exc).__name__}: {exc}"
                log(f"  {label}: not importable ({exc}); skipped")
        return peers

    results = {}
    warnings.simplefilter("ignore", RuntimeWarning)
    for setname, rtols, ex_rtols, with_known in (
            ("oscillation", (MAIN_RTOL,), (MAIN_RTOL, 1e-12), True),
            ("kink", (MAIN_RTOL,), (MAIN_RTOL, 1e-12), False),
            ("oscillation ladder", LADDER if not args.quick else QUICK_LADDER,
             EXACT_LADDER if not args.quick else QUICK_LADDER, True)):
        base = setname.split()[0]
        s = sets[base]
        if s["idx"].size == 0:
            continue
        log(f"{setname}: {s['idx'].size} points, rtol {rtols}")
        load0 = os.getloadavg()
        peers = build(base, rtols, ex_rtols, with_known,
                      () if setname != "oscillation ladder" else
                      RK4_LADDER if not args.quick else QUICK_LADDER)
        rec = measure(peers, s["idx"].size, rounds, log)
        load1 = os.getloadavg()
        rows = []
        ex = {p.rtol: rec[id(p)] for p in peers if p.mode == "exact"}
        ex_main = ex.get(MAIN_RTOL)
        for p in peers:
            r = rec[id(p)]
            om, sk, steps = r["result"]
            m_o = np.ones(om.size, bool) if base == "oscillation" else np.zeros(om.size, bool)
            st = errors(np.asarray(om), np.asarray(sk), s["ref"], m_o, ~m_o)
            row = {"peer": p.name, "family": p.family, "mode": p.mode, "rtol": p.rtol,
                   "atol": atol_of(p.rtol) if p.mode != "exact" else math.nan,
                   "seconds_per_point": statistics.median(r["samples"]),
                   "seconds_per_point_min": min(r["samples"]),
                   "samples": r["samples"], "first_call_s": r["first_call_s"],
                   "inner_repeats": r["inner"], "cpu_over_wall": statistics.median(r["cpu"]),
                   "steps_median": float(np.nanmedian(steps)) if np.isfinite(steps).any()
                   else math.nan, **st}
            if ex_main is not None and p.mode != "exact":
                paired = [a / b for a, b in zip(ex_main["samples"], r["samples"])]
                row["exact_over_peer"] = statistics.median(paired)
            per_fam = {}
            for fam in dict.fromkeys(s["ref"]["family"]):
                fm = s["ref"]["family"] == fam
                per_fam[fam] = errors(np.asarray(om)[fm], np.asarray(sk)[fm],
                                      {k: v[fm] for k, v in s["ref"].items()},
                                      m_o[fm], ~m_o[fm])
            row["by_family"] = per_fam
            rows.append(row)
            log(f"  {p.name:>42s} rtol={p.rtol:<6g} {p.mode:>17s}: "
                f"{row['seconds_per_point'] * 1e6:9.2f} us/point, err med "
                f"{RS.fmt(st['median_omega'] if base == 'oscillation' else st['median_s_kink'])} "
                f"max {RS.fmt(st['max_omega'] if base == 'oscillation' else st['max_s_kink'])}"
                + (f", exact/peer {row['exact_over_peer']:.3g}" if "exact_over_peer" in row else ""))
        results[setname] = {"n_points": int(s["idx"].size), "rows": rows,
                            "load_average_before": list(load0), "load_average_after": list(load1)}
    info["load_average_at_end"] = list(os.getloadavg())
    summary = {"machine": info, "quick": args.quick, "rounds": rounds,
               "main_rtol": MAIN_RTOL, "missing_peers": missing, "results": results,
               "n_reference_sample": int(ref["regime"].size),
               "elapsed_s": time.perf_counter() - t_start}
    C.write_json(out / "peers.json", summary)
    if "oscillation ladder" in results:
        plot(results["oscillation ladder"], out / "peers_work_precision.png", info)
    (out / "peers.md").write_text(markdown(summary))
    log(f"wrote {out / 'peers.md'}, peers.json, peers_work_precision.png "
        f"({time.perf_counter() - t_start:.0f} s)")
    return 0


# ------------------------------------------------------------------ report
def _us(x):
    return "-" if not np.isfinite(x) else (f"{x * 1e6:,.0f}" if x >= 1e-4 else f"{x * 1e6:.3g}")


def _load(xs):
    return ", ".join(f"{x:.2f}" for x in xs)


def markdown(s) -> str:
    info = s["machine"]
    v = info["peer_versions"]
    env = " ".join(f"{k}={val!r}" if " " in val else f"{k}={val}"
                   for k, val in info["one_thread_env"].items())
    L = ["# kinkmap exact against compiled ODE peers (one thread, side by side)", ""]
    if s["quick"]:
        L += ["> **Quick smoke run** (`--quick`): few points and rounds; not the study's "
              "numbers.", ""]
    L += [C.machine_md(info), "",
          "Peers: " + ", ".join(f"{k} {val}" for k, val in v.items()) + ".", "",
          f"Command: `python benchmarks/peers.py` (after `nice -n 19 python "
          f"benchmarks/reference_sample.py`; peers from `pip install \".[bench]\"`). "
          f"One thread: `{env}` set before numpy / numba / jax load, the process pinned to "
          f"CPU {info['pinned_cpu']} (`os.sched_setaffinity`), kinkmap's serial kernel; "
          "*steps*: accepted steps per point, median (scipy: nfev / 12). *cpu/wall* is the process CPU time over the wall time of the timed calls "
          "(<= 1 on one core). Warm timing: one untimed call (its time is *first call*: "
          "Numba / XLA compilation included), inner repeats so a sample lasts >= "
          f"{MIN_SAMPLE_S} s, then {s['rounds']} rounds with every method timed once per "
          "round in a rotated order; medians over rounds. *exact / peer*: the median over "
          f"rounds of the paired ratio of kinkmap exact (rtol {s['main_rtol']:g}) to the peer "
          "in the same round; *x faster* its inverse. atol = 1e-3 rtol for every peer.", "",
          "Modes: **events**: from rest at D up to s = 2000 with terminal events kappa' = 0 "
          f"(the first turning point, half a period) and r|kappa| = 1 - {GAP:g} (the kink); "
          "the peer classifies the point. **known half period (lower bound)**: one known "
          "period, no event search (lower bound on the peer's work): integrated over "
          "exactly [0, T_ref/2] from the mpmath period, omega = pi / (T_ref/2 - kappa'/kappa'') "
          "from the final state; the peer is given the answer's scale and cannot classify "
          "the point. CyRK 0.20's Numba entry points (`nbsolve_ivp`, `nbsolve2_ivp`) have "
          "no events (\"Events not currently supported by nbsolve_ivp\" in its source), so "
          "they run only this way; CyRK's events need `pysolve_ivp` (Python callbacks) or "
          "Cython. Errors: relative, against the mpmath reference of `reference_sample.py` "
          f"(dps 60), over the oscillation (kink) points of its {s['n_reference_sample']}-point "
          "sample that lie in the five families' rectangles.", ""]
    if s["missing_peers"]:
        L += ["**Peers not run**: " + "; ".join(f"{k}: `{e}`" for k, e in
                                               s["missing_peers"].items()), ""]
    for setname, title in (("oscillation", "per oscillation point, rtol 1e-10"),
                           ("kink", "per kink point, rtol 1e-10 (event peers only)")):
        res = s["results"].get(setname)
        if not res:
            continue
        key = "omega" if setname == "oscillation" else "s_kink"
        L += [f"## Side by side: {title}", "",
              f"{res['n_points']} points; load average before {_load(res['load_average_before'])}, "
              f"after {_load(res['load_average_after'])}.", "",
              f"| method | mode | rtol | us / point (median) | min | first call (s) | steps | "
              f"{key} error median | max | failed | exact / peer | x faster | cpu/wall |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in res["rows"]:
            ratio = r.get("exact_over_peer", math.nan)
            L.append(f"| {r['peer']} | {r['mode']} | {r['rtol']:g} | "
                     f"{_us(r['seconds_per_point'])} | {_us(r['seconds_per_point_min'])} | "
                     f"{r['first_call_s']:.2f} | {RS.fmt(r['steps_median'], 3)} | "
                     f"{RS.fmt(r['median_' + key])} | {RS.fmt(r['max_' + key])} | "
                     f"{r[key + '_failed'] if key == 's_kink' else r['omega_failed']} | "
                     f"{RS.fmt(ratio, 3)} | {RS.fmt(1 / ratio, 3) if np.isfinite(ratio) else '-'} | "
                     f"{r['cpu_over_wall']:.2f} |")
        L.append("")
        if setname == "oscillation":
            fams = list(res["rows"][0]["by_family"])
            L += ["Per family (omega error median / max):", "",
                  "| method | mode | " + " | ".join(fams) + " |",
                  "|---|---|" + "---|" * len(fams)]
            for r in res["rows"]:
                L.append(f"| {r['peer']} rtol {r['rtol']:g} | {r['mode']} | " + " | ".join(
                    f"{RS.fmt(r['by_family'][f]['median_omega'])} / "
                    f"{RS.fmt(r['by_family'][f]['max_omega'])} (n {r['by_family'][f]['n_omega']})"
                    for f in fams) + " |")
            L.append("")
    lad = s["results"].get("oscillation ladder")
    if lad:
        L += ["## Work against precision (oscillation points)", "",
              f"{lad['n_points']} points; load average before {_load(lad['load_average_before'])}, "
              f"after {_load(lad['load_average_after'])}. Figure: `peers_work_precision.png`.", "",
              "| method | mode | rtol | us / point | omega error median | max | failed | "
              "exact (1e-10) / peer |", "|---|---|---|---|---|---|---|---|"]
        for r in lad["rows"]:
            L.append(f"| {r['peer']} | {r['mode']} | {r['rtol']:g} | "
                     f"{_us(r['seconds_per_point'])} | {RS.fmt(r['median_omega'])} | "
                     f"{RS.fmt(r['max_omega'])} | {r['omega_failed']} | "
                     f"{RS.fmt(r.get('exact_over_peer', math.nan), 3)} |")
        L.append("")
        L += equal_error(lad["rows"])
    L.append(f"Elapsed {s['elapsed_s']:.0f} s.")
    return "\n".join(L) + "\n"


def equal_error(rows):
    """For each peer line: its cheapest setting at an omega error (median, max) no worse
    than kinkmap exact's at the main rtol, and the time ratio; or its best error."""
    ex = next((r for r in rows if r["mode"] == "exact" and r["rtol"] == MAIN_RTOL), None)
    if ex is None:
        return []
    def paired(r):          # the median over rounds of peer / exact, same round
        return statistics.median(a / b for a, b in zip(r["samples"], ex["samples"]))
    L = ["### At equal or better error", "",
         f"kinkmap exact at rtol {MAIN_RTOL:g}: omega error median {RS.fmt(ex['median_omega'])}, "
         f"max {RS.fmt(ex['max_omega'])}, {_us(ex['seconds_per_point'])} us per point. Per "
         "peer, its cheapest setting of the ladder whose error is no worse (or, if none is, its "
         "most accurate one and by how much it falls short); *x exact's time* is the median over "
         "rounds of the paired ratio peer / exact:", "",
         "| peer | mode | for the median error | for the max error |", "|---|---|---|---|"]
    for fam in dict.fromkeys(r["family"] for r in rows if r["mode"] != "exact"):
        sel = [r for r in rows if r["family"] == fam]
        cells = []
        for key in ("median_omega", "max_omega"):
            good = [r for r in sel if np.isfinite(r[key]) and r[key] <= ex[key]
                    and r["omega_failed"] == 0]
            if good:
                b = min(good, key=lambda r: r["seconds_per_point"])
                cells.append(f"rtol {b['rtol']:g}: {_us(b['seconds_per_point'])} us, "
                             f"{paired(b):.3g}x exact's time")
            else:
                fin = [r for r in sel if np.isfinite(r[key])]
                if not fin:
                    cells.append("-")
                    continue
                b = min(fin, key=lambda r: r[key])
                cells.append(f"not reached: best {RS.fmt(b[key])} at rtol {b['rtol']:g} "
                             f"({b[key] / ex[key]:.3g}x exact's error), {_us(b['seconds_per_point'])} "
                             f"us, {paired(b):.3g}x exact's time")
        L.append(f"| {sel[0]['peer']} | {sel[0]['mode']} | {cells[0]} | {cells[1]} |")
    L.append("")
    return L


# ------------------------------------------------------------------ figure
def figure_families(rows):
    """The lines of the figure: every method, but for diffrax only the faster batching
    (vmap or lax.map, at the main rtol) of each mode."""
    fams = list(dict.fromkeys(r["family"] for r in rows))
    keep = []
    for mode in ("events", "lower bound"):
        dx = [f for f in fams if f.startswith("diffrax") and mode in f]
        if len(dx) > 1:
            t = {f: next((r["seconds_per_point"] for r in rows if r["family"] == f
                          and r["rtol"] == MAIN_RTOL), math.inf) for f in dx}
            keep.append(min(dx, key=t.get))
        else:
            keep += dx
    return [f for f in fams if not f.startswith("diffrax") or f in keep]


def plot(lad, path, info):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = lad["rows"]
    fams = figure_families(rows)
    styles = {f: F.display(f) for f in fams}
    fig, axes = plt.subplots(1, 2, figsize=(14, 7.0), sharey=True)
    drawn = {}
    for ax, key, title in ((axes[0], "median_omega", "median"), (axes[1], "max_omega", "maximum")):
        items, lines, all_pts, peer_pts = [], [], [], []
        for f in fams:
            st = styles[f]
            sel = sorted((r for r in rows if r["family"] == f), key=lambda r: r["rtol"])
            xs = np.array([max(r[key], 1e-17) for r in sel])
            ys = np.array([r["seconds_per_point"] for r in sel])
            ok = np.isfinite(xs) & np.isfinite(ys)
            if not ok.any():
                continue
            ax.plot(xs[ok], ys[ok], marker=st.marker, color=st.color, ls=st.linestyle,
                    lw=1.2, ms=5, label=st.label)
            lines.append((xs[ok], ys[ok]))
            lab = [f"{r['rtol']:.0e}".replace("e-0", "e-") for r in sel]
            gx, gy = xs[ok], ys[ok]
            if gx.size > 2 and gx.max() / gx.min() < 3 and gy.max() / gy.min() < 3:
                # a tight cluster (exact: its error hardly moves with rtol): one label
                i = int(np.argmin(gy))
                items.append((gx[i], gy[i], f"rtol {lab[0]} .. {lab[-1]}", st.color))
            for r, x, y, good, lb in zip(sel, xs, ys, ok, lab):
                if good:
                    if not (gx.size > 2 and gx.max() / gx.min() < 3 and gy.max() / gy.min() < 3):
                        items.append((x, y, lb, st.color))
                    all_pts.append((x, y))
                    if not r["family"].startswith("kinkmap"):
                        peer_pts.append((x, y))
        # the fronts as the least time at an error up to x (a staircase to the right edge)
        xs_all = [x for x, _ in all_pts]
        lo, hi = math.log10(min(xs_all)), math.log10(max(xs_all))
        ax.set_xlim(10 ** (lo - 0.12 * (hi - lo)), 10 ** (hi + 0.12 * (hi - lo)))
        xmax = ax.get_xlim()[1]
        for pts, (lab, col, ls) in ((all_pts, F.FRONT_ALL), (peer_pts, F.FRONT_PEERS)):
            fr = F.pareto_front(pts)
            if fr:
                fx, fy = zip(*(fr + [(xmax, fr[-1][1])]))
                ax.step(fx, fy, where="post", color=col, ls=ls, lw=1.0, alpha=0.8, label=lab)
                lines.append((np.array(fx), np.array(fy)))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{title} relative error of omega against mpmath (dps 60)")
        ax.set_title(f"{title} error over {lad['n_points']} oscillation points",
                     fontsize="medium")
        ax.grid(True, which="major", alpha=0.3)
        ax.margins(y=0.15)
        drawn[ax] = (items, lines)
    axes[0].set_ylabel("warm seconds per oscillation point (one thread)")
    h, lab = axes[1].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=3, fontsize="small", frameon=False)
    la = lad["load_average_before"][0], lad["load_average_after"][0]
    fig.suptitle("kinkmap exact against ODE peers, one thread. Point labels: rtol. Dashed: one "
                 "known half period, no event search (lower bound on the peer's work)\n"
                 f"{info['nproc']} CPUs ({info['cpu_model']}), pinned to one; 1-minute load "
                 f"average {la[0]:.1f} before, {la[1]:.1f} after (shared machine)",
                 fontsize="medium")
    nrows = math.ceil(len(h) / 3)
    fig.tight_layout(rect=(0, 0.035 * nrows + 0.02, 1, 1))
    for ax, (items, lines) in drawn.items():
        F.place_labels(ax, items, lines)
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
