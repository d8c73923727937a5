"""Shared pieces of the kinkmap benchmark study (not a test suite: nothing here asserts).

* machine and software description written into every result file;
* warm timing: one untimed call (its time reported as the first-call / compile time),
  then the median of repeats;
* the fixed benchmark point set over (sigma1, D) and (c, J, r);
* ``run_method``: any registered kinkmap method over flat parameter arrays;
* ``ivp_point``: scipy's ``solve_ivp`` peer with terminal events (turning point, kink);
* error statistics against a reference.

Only kinkmap's public API is used (``orbit``, ``sweep``, ``boundary``, ``METHODS`` and
its documented ``check_options`` / ``compute`` schema), so the study survives kernel
rewrites.
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import subprocess
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"
OSC, KINK, EQUILIBRIUM, SEPARATRIX, UNRESOLVED, INVALID = range(6)   # kinkmap._codes


# --------------------------------------------------------------------------- output dirs
def out_dir(args) -> Path:
    """results/ for a full run, results/quick/ for --quick (never clobbers the full run)."""
    if getattr(args, "out", None):
        p = Path(args.out)
    else:
        p = RESULTS / "quick" if getattr(args, "quick", False) else RESULTS
    p.mkdir(parents=True, exist_ok=True)
    return p


def add_common_args(parser):
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: small grids, few points (about a minute)")
    parser.add_argument("--out", default=None,
                        help="output directory (default results/, or results/quick/ with --quick)")
    return parser


def write_json(path: Path, obj) -> None:
    def default(o):
        if isinstance(o, (np.integer,)):
            return int(o)
        if isinstance(o, (np.floating,)):
            return float(o)
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, Path):
            return str(o)
        return str(o)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, default=default, allow_nan=True))
    os.replace(tmp, path)


# --------------------------------------------------------------------------- machine info
def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _git(*args) -> str:
    try:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True,
                              timeout=20).stdout.strip()
    except Exception:          # noqa: BLE001 - informational only
        return "unknown"


def machine_info() -> dict:
    """nproc, CPU, load, numba threading layer and thread count, versions, git state."""
    import numba
    import scipy
    import xarray

    import kinkmap

    # the threading layer is only known after a parallel kernel has run
    D = np.linspace(0.1, 0.9, 256)
    kinkmap.sweep(D=D, sigma1=1e-5, c=0.01, method="ebm", outputs=["regime"])
    try:
        layer = numba.threading_layer()
    except Exception:          # noqa: BLE001
        layer = "unknown"
    versions = {"python": platform.python_version(), "kinkmap": kinkmap.__version__,
                "numba": numba.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
                "xarray": xarray.__version__}
    for mod in ("llvmlite", "dask", "distributed", "mpmath", "netCDF4", "matplotlib"):
        try:
            versions[mod] = __import__(mod).__version__
        except Exception:      # noqa: BLE001
            versions[mod] = "missing"
    dirty = _git("status", "--porcelain", "--", "kinkmap")
    return {
        "date_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "host": platform.node(), "platform": platform.platform(),
        "nproc": os.cpu_count(), "cpu_model": _cpu_model(),
        "load_average_at_start": os.getloadavg(),
        "numba_threading_layer": layer, "numba_num_threads": numba.get_num_threads(),
        "NUMBA_CACHE_DIR": os.environ.get("NUMBA_CACHE_DIR", "(default: __pycache__)"),
        "versions": versions,
        "git_commit": _git("rev-parse", "--short", "HEAD"),
        "kinkmap_sources_modified": bool(dirty),
    }


def machine_md(info: dict) -> str:
    v = info["versions"]
    vs = ", ".join(f"{k} {val}" for k, val in v.items())
    load = info.get("load_average_at_start")
    load_s = ", ".join(f"{x:.2f}" for x in load) if load else "?"
    end = info.get("load_average_at_end")
    end_s = (", ".join(f"{x:.2f}" for x in end)) if end else "?"
    return (f"Machine: {info['nproc']} CPUs, {info['cpu_model']}; numba threading layer "
            f"`{info['numba_threading_layer']}`, {info['numba_num_threads']} threads; "
            f"load average at start {load_s}, at end {end_s}.  \n"
            f"Versions: {vs}.  \nkinkmap git commit {info['git_commit']}"
            f"{' (kinkmap/ has uncommitted changes)' if info['kinkmap_sources_modified'] else ''};"
            f" run {info['date_utc']}.")


# --------------------------------------------------------------------------- timing
@dataclass
class Timing:
    first: float          # the untimed warm-up call (compile or cache load + run)
    median: float
    best: float
    repeats: int
    samples: list

    def as_dict(self):
        return {"first_call_s": self.first, "median_s": self.median, "best_s": self.best,
                "repeats": self.repeats, "samples_s": self.samples}


def time_warm(fn, repeats=5, min_repeats=5, budget=None, warm=None):
    """Run ``warm`` (default ``fn``) once untimed (reported as ``first``), then time
    ``repeats`` calls of ``fn``.

    Returns (Timing, result of the last call). ``budget`` (s) may cut the repeats but
    never below ``min_repeats``. A small ``warm`` call compiles the same kernels as a
    huge ``fn`` at a fraction of its cost.
    """
    t0 = time.perf_counter()
    result = (warm or fn)()
    first = time.perf_counter() - t0
    samples = []
    start = time.perf_counter()
    for i in range(max(repeats, min_repeats)):
        t0 = time.perf_counter()
        result = fn()
        samples.append(time.perf_counter() - t0)
        if budget is not None and i + 1 >= min_repeats and time.perf_counter() - start > budget:
            break
    return Timing(first, statistics.median(samples), min(samples), len(samples), samples), result


# --------------------------------------------------------------------------- methods
def run_method(name, D, sigma1, c, J, r, options=None, outputs=None, parallel=True):
    """A registered kinkmap method over flat float64 arrays (the kernels' schema)."""
    from kinkmap import METHODS
    m = METHODS[name]
    opts = m.check_options(dict(options or {}))
    outs = list(outputs) if outputs is not None else list(m.outputs)
    arrs = [np.ascontiguousarray(np.broadcast_to(np.asarray(x, float), np.shape(D)))
            for x in (D, sigma1, c, J, r)]
    return m.compute(*arrs, outputs=outs, options=opts, parallel=parallel)


class ChildProcess:
    """A worker process fed through a pipe, which can be killed and started afresh.

    ``target(conn)`` runs in the child: it reads tasks from ``conn`` until it gets None.
    A caller whose task hangs or crashes the child calls :meth:`restart`; :meth:`close`
    asks the child to stop and kills it if it does not.
    """

    def __init__(self, target, ctx):
        self.target, self.ctx = target, ctx
        self._start()

    def _start(self):
        self.parent, child = self.ctx.Pipe()
        self.proc = self.ctx.Process(target=self.target, args=(child,), daemon=True)
        self.proc.start()

    def restart(self):
        self.proc.kill()
        self.proc.join(5)
        self._start()

    def close(self):
        try:
            self.parent.send(None)
            self.proc.join(10)
        finally:
            if self.proc.is_alive():
                self.proc.kill()


def rel_error(x, ref):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(np.asarray(x, float) - ref) / np.abs(ref)


REF_TRUST = 1e-12     # value errors only where the reference's own estimate is below this
REF_RTOLS = (1e-15, 1e-13)   # the reference: exact at these, per point the better converged


def best_reference(cands):
    """The reference per point: of the exact method's results at several rtol (``cands``,
    same points), the one whose own error estimate (``rel_error``) is smallest (the first,
    i.e. the tightest, on ties). Adds ``trusted`` (chosen estimate <= REF_TRUST) and
    ``choice`` (index into cands); returns (reference, disagreement between the cands)."""
    est = np.vstack([np.where(np.isfinite(c["rel_error"]), c["rel_error"], np.inf) for c in cands])
    choice = np.argmin(est, axis=0)
    cols = np.arange(choice.size)
    ref = {k: np.stack([c[k] for c in cands])[choice, cols] for k in cands[0]
           if all(k in c for c in cands)}
    ref["choice"] = choice
    ref["trusted"] = est[choice, cols] <= REF_TRUST
    dis = np.zeros(choice.size)
    for key in ("omega", "s_kink"):
        if key in ref:
            vals = np.stack([c[key] for c in cands])
            with np.errstate(invalid="ignore", divide="ignore"):
                d = (np.nanmax(vals, axis=0) - np.nanmin(vals, axis=0)) / np.abs(ref[key])
            dis = np.fmax(dis, np.where(np.isfinite(d), d, 0.0))
    same = np.all(np.stack([c["regime"] for c in cands]) == cands[0]["regime"], axis=0)
    return ref, np.where(same, dis, np.inf)


def error_stats(ref, res, mask=None):
    """Error statistics of a method's result dict against a reference result dict.

    omega: points where both say oscillation with finite, positive omega;
    s_kink: points where both say kink with finite s_kink; both only where the
    reference's own error estimate (``rel_error``, if present) is <= REF_TRUST;
    kink_misclassified_fraction: kink flag differs, over all (masked) valid points.
    """
    n = ref["regime"].size
    mask = np.ones(n, bool) if mask is None else mask
    valid = mask & (ref["regime"] != INVALID)
    out = {"n_points": int(valid.sum())}
    trusted = valid
    if "trusted" in ref:
        trusted = valid & ref["trusted"]
    elif "rel_error" in ref:
        trusted = valid & (ref["rel_error"] <= REF_TRUST)
    out["n_reference_untrusted"] = int(np.sum(valid & ~trusted))
    r_reg, m_reg = ref["regime"], res["regime"]
    both_osc = trusted & (r_reg == OSC) & (m_reg == OSC) & np.isfinite(ref["omega"]) \
        & (ref["omega"] > 0) & np.isfinite(res["omega"])
    e = rel_error(res["omega"][both_osc], ref["omega"][both_osc])
    out["n_omega"] = int(both_osc.sum())
    out["worst_omega_index"] = int(np.flatnonzero(both_osc)[np.argmax(e)]) if e.size else -1
    out["median_rel_error_omega"] = float(np.median(e)) if e.size else math.nan
    out["max_rel_error_omega"] = float(np.max(e)) if e.size else math.nan
    if "s_kink" in res and np.any(np.isfinite(res["s_kink"])):
        both_k = trusted & (r_reg == KINK) & (m_reg == KINK) & np.isfinite(ref["s_kink"]) \
            & np.isfinite(res["s_kink"])
        ek = rel_error(res["s_kink"][both_k], ref["s_kink"][both_k])
        out["n_s_kink"] = int(both_k.sum())
        out["worst_s_kink_index"] = int(np.flatnonzero(both_k)[np.argmax(ek)]) if ek.size else -1
        out["median_rel_error_s_kink"] = float(np.median(ek)) if ek.size else math.nan
        out["max_rel_error_s_kink"] = float(np.max(ek)) if ek.size else math.nan
    else:
        out["n_s_kink"] = 0
        out["median_rel_error_s_kink"] = math.nan
        out["max_rel_error_s_kink"] = math.nan
    rk = r_reg == KINK
    mk = m_reg == KINK
    out["kink_misclassified_fraction"] = float(np.mean((rk != mk)[valid])) if valid.any() else math.nan
    out["regime_mismatch_fraction"] = float(np.mean((r_reg != m_reg)[valid])) if valid.any() else math.nan
    out["nan_in_oscillation"] = int(np.sum(valid & (m_reg == OSC) & ~np.isfinite(res["omega"])))
    return out


# --------------------------------------------------------------------------- the model (double)
def F_np(k, sigma1, c, J, r):
    """F(k) as in docs/model.md (double precision; for locating separatrices only)."""
    k = np.asarray(k, float)
    s = np.sqrt(np.maximum(1.0 - (r * k) ** 2, 0.0))
    val = -0.5 * c * k * k + k ** 4 / 8.0 + (2.0 * math.pi * sigma1 / r) * np.log1p(s)
    if J:
        val = val + 0.5 * J * J / (k * k)
    return val


def separatrix_D(sigma1, c, r):
    """J = 0: the D > 0 on the separatrix through the local maximum kappa = 0 of F
    (F(D) = F(0)), when c_eff = c + pi sigma1 r > 0 makes 0 a maximum; else NaN.

    Found by a grid scan and brentq on F(k) - F(0), written independently of kinkmap.
    """
    from scipy.optimize import brentq
    if c + math.pi * sigma1 * r <= 0:
        return math.nan

    def g(k):
        # F(k) - F(0) without the cancellation of the log terms:
        # ln(1+s) - ln 2 = log1p((s - 1)/2), s - 1 = -r^2 k^2 / (1 + s)
        k = np.asarray(k, float)
        s = np.sqrt(np.maximum((1 - r * k) * (1 + r * k), 0.0))
        return (-0.5 * c * k * k + k ** 4 / 8.0
                + (2 * math.pi * sigma1 / r) * np.log1p(-0.5 * r * r * k * k / (1 + s)))

    ks = np.linspace(1e-6 / r, (1 - 1e-12) / r, 20001)
    vals = g(ks)
    idx = np.flatnonzero((vals[:-1] < 0) & (vals[1:] >= 0))   # first crossing outwards
    if idx.size == 0:
        return math.nan
    i = idx[0]
    return brentq(lambda k: float(g(k)), ks[i], ks[i + 1], xtol=1e-16, rtol=1e-15, maxiter=200)


# --------------------------------------------------------------------------- the benchmark grid
# (family name, c, J, r, sigma1 range of the rectangle, D range as a fraction of 1/r)
FAMILIES = (
    ("seed c=0.01", 0.01, 0.0, 1.0, (-0.03, 0.10)),
    ("deep well c=0.1", 0.1, 0.0, 1.0, (-0.02, 0.12)),
    ("c<0 (c=-0.05)", -0.05, 0.0, 1.0, (-0.02, 0.10)),
    ("J>0 (J=0.01, c=0.05)", 0.05, 0.01, 1.0, (-0.02, 0.08)),
    ("r=0.5, c=0.01", 0.01, 0.0, 0.5, (-0.05, 0.60)),
)


def benchmark_points(quick=False):
    """The fixed benchmark point set: flat arrays D, sigma1, c, J, r and labels.

    Per family (c, J, r): a rectangle in (sigma1, D) with D in (0.01, 0.99)/r; a band
    around the kink boundary (sigma1 = sigma1_c (1 +- delta), sigma1_c from
    kinkmap.boundary); for J = 0 a band around the separatrix through kappa = 0
    (D = D_sep (1 +- delta), D_sep from an independent root of F(D) = F(0)).
    """
    import kinkmap
    n_rect = 20 if quick else 100
    n_bd = 10 if quick else 50
    n_sep = 4 if quick else 16
    deltas = (1e-1, 1e-2, 1e-3, 1e-4)
    cols = {k: [] for k in ("D", "sigma1", "c", "J", "r", "family", "subset")}

    def add(D, s1, fam, c, J, r, subset):
        D = np.atleast_1d(np.asarray(D, float))
        s1 = np.broadcast_to(np.asarray(s1, float), D.shape)
        cols["D"].append(D)
        cols["sigma1"].append(s1)
        for key, val in (("c", c), ("J", J), ("r", r)):
            cols[key].append(np.full(D.size, val))
        cols["family"] += [fam] * D.size
        cols["subset"] += [subset] * D.size

    for fam, c, J, r, (s_lo, s_hi) in FAMILIES:
        Dax = np.linspace(0.01, 0.99, n_rect) / r
        Sax = np.linspace(s_lo, s_hi, n_rect)
        SS, DD = np.meshgrid(Sax, Dax, indexing="ij")
        add(DD.ravel(), SS.ravel(), fam, c, J, r, "rectangle")
        Db = np.linspace(0.05, 0.95, n_bd) / r
        bd = kinkmap.boundary(Db, c=c, J=J, r=r, sigma1_range=(-1.0, 10.0))
        sc = bd.sigma1_critical.values
        ok = np.isfinite(sc) & (np.abs(sc) > 0)
        for d in deltas:
            for sgn in (-1, 1):
                add(Db[ok], sc[ok] * (1 + sgn * d * np.sign(sc[ok])), fam, c, J, r,
                    f"kink boundary 1{'+' if sgn > 0 else '-'}{d:g}")
        if J == 0.0:
            s1s = np.linspace(s_lo, s_hi, n_sep + 2)[1:-1]
            for s1 in s1s:
                dsep = separatrix_D(s1, c, r)
                if not np.isfinite(dsep):
                    continue
                for d in deltas:
                    for sgn in (-1, 1):
                        D = dsep * (1 + sgn * d)
                        if 0 < D * r < 1:
                            add([D], s1, fam, c, J, r,
                                f"separatrix 1{'+' if sgn > 0 else '-'}{d:g}")
    out = {k: np.concatenate(v) for k, v in cols.items() if k not in ("family", "subset")}
    out["family"] = np.array(cols["family"])
    out["subset"] = np.array(cols["subset"])
    return out


def subset_kind(label: str) -> str:
    """'rectangle', 'kink boundary' or 'separatrix'."""
    return label.split(" 1")[0]


# --------------------------------------------------------------------------- scipy peer
def _f_scalar(k, sigma1, c, J, r):
    """f(k) of Eq. 9 (cancellation-free traction form), as a user would write it."""
    x = min(r * abs(k), 1.0 - 1e-16)      # trial stages may overshoot 1/r: clamp
    s = math.sqrt((1.0 - x) * (1.0 + x))
    val = -c * k + 0.5 * k ** 3 - 2.0 * math.pi * sigma1 * r * k / ((1.0 + s) * s)
    if J:
        val -= J * J / k ** 3
    return val


KINK_EVENT_GAP = 1e-10      # the kink event fires at r|kappa| = 1 - this


def ivp_point(D, sigma1, c, J, r, method="DOP853", rtol=1e-10, atol=None, s_max=2000.0):
    """One point by scipy.integrate.solve_ivp, as a user would pick it.

    Terminal events: kappa' = 0 (the first turning point; the period is twice its
    arclength, by the time-reversal symmetry of an orbit from rest) and
    r|kappa| = 1 - 1e-10 (the kink limit; s_kink adds the remaining distance over the
    speed). Returns (regime code, omega, s_kink, number of RHS evaluations).
    """
    from scipy.integrate import solve_ivp
    atol = rtol * 1e-3 if atol is None else atol
    f = _f_scalar

    def rhs(s, y):
        return (y[1], -f(y[0], sigma1, c, J, r))

    a0 = -f(D, sigma1, c, J, r)
    if a0 == 0.0:
        return EQUILIBRIUM, math.nan, math.nan, 0

    def turn(s, y):
        return y[1]
    turn.terminal = True
    turn.direction = -1.0 if a0 > 0 else 1.0       # kappa' returns to zero

    def wall(s, y):
        return (1.0 - KINK_EVENT_GAP) - r * abs(y[0])
    wall.terminal = True
    wall.direction = -1.0

    sol = solve_ivp(rhs, (0.0, s_max), [D, 0.0], method=method, rtol=rtol, atol=atol,
                    events=[turn, wall])
    if sol.t_events[0].size:
        return OSC, math.pi / sol.t_events[0][0], math.nan, sol.nfev
    if sol.t_events[1].size:
        y = sol.y_events[1][0]
        s_k = sol.t_events[1][0] + max(1.0 / r - abs(y[0]), 0.0) / max(abs(y[1]), 1e-300)
        return KINK, math.nan, s_k, sol.nfev
    return UNRESOLVED, math.nan, math.nan, sol.nfev


def ivp_batch(D, sigma1, c, J, r, method, rtol):
    """ivp_point over flat arrays; returns a result dict like run_method's and nfev."""
    n = len(D)
    regime = np.empty(n, np.int8)
    omega = np.full(n, np.nan)
    s_kink = np.full(n, np.nan)
    nfev = np.zeros(n, np.int64)
    import warnings
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        for i in range(n):
            regime[i], omega[i], s_kink[i], nfev[i] = ivp_point(
                float(D[i]), float(sigma1[i]), float(c[i]), float(J[i]), float(r[i]),
                method, rtol)
    return {"regime": regime, "omega": omega, "s_kink": s_kink, "kink": regime == KINK}, nfev
