"""The random-grid soak's core: random sweeps through ``kinkmap.sweep`` with every method,
every value checked against the NaN rules of its regime.

Used by ``tests/test_soak.py`` (20,000 points per method in CI) and by the full-size
command ``python benchmarks/soak.py`` (100,000 points, writes results/soak.md). It lives
with the tests because the NaN rules are the tests' knowledge; the benchmark imports it.

Each grid is random: 1-2 values of r, 1-3 of c, J = 0 or 0 and 1-2 random values,
3-15 of sigma1 (or, for one grid in ten, 3-15 of a salt concentration eta mapped by a
random SaltModel), 10-80 of D (now and then with corners: D next to +-1/r, tiny D), mostly
inside the domain 0 < r|D| < 1 and a few percent outside it; every grid runs
``method=["exact", "rk4", "ebm"]`` with every output. Every point is checked against
the NaN rules of the result schema (``check_method``); a crash or an unexplained NaN (a
value that is NaN, or finite, where the regime says it must be finite, or NaN) is a failure.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

import kinkmap

METHODS = ("exact", "rk4", "ebm")
OSC, KINK, EQUILIBRIUM, SEPARATRIX, UNRESOLVED, INVALID = range(6)     # kinkmap._codes
REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
OUTPUTS = ["regime", "kink", "omega", "period", "s_kink", "kappa_max", "kappa_min",
           "rel_error", "ebm_status"]


# -- random grids ------------------------------------------------------------------------

def _sorted_unique(x):
    x = np.unique(np.asarray(x, dtype=float))
    return x


def random_grid(rng):
    """Keyword arguments of one random sweep (all methods, all outputs)."""
    nr = int(rng.integers(1, 3))
    r = _sorted_unique(rng.uniform(0.2, 5.0, nr))
    rmax = float(r.max())
    nd = int(rng.integers(10, 81))
    u = rng.uniform(-1.0, 1.0, nd)
    outside = rng.random(nd) < 0.03                       # a few points beyond 1/r_max
    u[outside] *= rng.uniform(1.0, 1.5, int(outside.sum()))
    D = u / rmax
    if rng.random() < 0.2:                                # hard corners now and then
        lim = 1.0 / rmax
        D = np.r_[D, lim * (1 - 1e-12), -lim * (1 - 1e-9), 1e-8, -1e-6, lim]
    D = _sorted_unique(D)
    c = _sorted_unique(rng.uniform(-5.0, 5.0, int(rng.integers(1, 4))))
    if rng.random() < 0.4:
        J = 0.0
    else:
        J = _sorted_unique(np.r_[0.0, rng.uniform(0.0, 1.0, int(rng.integers(1, 3)))])
    kw = dict(D=D, c=c if c.size > 1 else float(c[0]), J=J,
              r=r if r.size > 1 else float(r[0]), method=list(METHODS), outputs=OUTPUTS)
    if rng.random() < 0.1:
        salt = kinkmap.SaltModel(sigma0=float(rng.uniform(-0.05, 0.1)),
                                 gamma_max=float(10 ** rng.uniform(-9, -5)),
                                 K=float(10 ** rng.uniform(0, 5)))
        kw.update(eta=_sorted_unique(np.r_[0.0, 10 ** rng.uniform(-6, 1, int(rng.integers(2, 15)))]),
                  salt=salt)
    else:
        kw["sigma1"] = _sorted_unique(rng.uniform(-10.0, 10.0, int(rng.integers(3, 16))))
    return kw


def grid_points(kw):
    n = 1
    for k in ("D", "sigma1", "eta", "c", "J", "r"):
        if k in kw:
            n *= np.size(kw[k])
    return n


# -- the NaN rules ------------------------------------------------------------------------

def _in_domain(ds):
    """Broadcast boolean: 0 < r|D| < 1, J >= 0 (sigma1, c finite by construction)."""
    D, J, r = (ds[k] for k in ("D", "J", "r"))
    ok = (D != 0) & (r * abs(D) < 1.0) & (J >= 0) & (r > 0)
    return ok.broadcast_like(ds["regime_exact"]).values


def check_method(ds, m):
    """(regime counts, unexplained-value counts by variable) for method m of a sweep."""
    reg = ds[f"regime_{m}"].values
    counts = Counter({REGIMES[i]: int(np.sum(reg == i)) for i in range(6)})
    bad = Counter()

    def need(name, ok_mask):
        bad[name] += int(np.sum(~ok_mask))

    fin = np.isfinite
    osc, kink, sep = reg == OSC, reg == KINK, reg == SEPARATRIX
    om = ds[f"omega_{m}"].values
    need("omega", np.where(osc, fin(om) & (om > 0),
                           np.where(sep, om == 0.0, np.isnan(om))))
    per = ds[f"period_{m}"].values
    need("period", np.where(osc, fin(per) & (per > 0),
                            np.where(sep, per == np.inf, np.isnan(per))))
    sk = ds[f"s_kink_{m}"].values
    if m == "ebm":
        need("s_kink", np.isnan(sk))
    else:
        need("s_kink", np.where(kink, fin(sk) & (sk >= 0), np.isnan(sk)))
    has_range = osc if m == "ebm" else np.isin(reg, (OSC, KINK, EQUILIBRIUM, SEPARATRIX))
    for v in ("kappa_max", "kappa_min"):
        x = ds[f"{v}_{m}"].values
        need(v, np.where(has_range, fin(x), np.isnan(x)))
    kflag = ds[f"kink_{m}"].values
    need("kink", kflag == kink)
    dom = _in_domain(ds)
    need("regime", (reg == INVALID) == ~dom)
    if m == "exact":
        err = ds["rel_error_exact"].values
        need("rel_error", np.where(reg == INVALID, np.isnan(err), fin(err) & (err >= 0)))
    if m == "ebm":
        st = ds["ebm_status_ebm"].values
        need("ebm_status", (st >= 0) & (st <= 5))
    return counts, bad


def artefacts(ds):
    """Counts of known artefacts and cross-method disagreements (reported, not failures)."""
    out = Counter()
    ex, rk, eb = (ds[f"regime_{m}"].values for m in METHODS)
    valid = ex != INVALID
    out["rk4 regime differs from exact"] = int(np.sum(valid & (rk != ex)))
    out["ebm kink flag differs from exact"] = int(np.sum(valid & ((eb == KINK) != (ex == KINK))))
    err = ds["rel_error_exact"].values
    out["exact rel_error > 1e-8"] = int(np.sum(valid & (err > 1e-8)))
    J = ds["J"].broadcast_like(ds["regime_exact"]).values
    D = ds["D"].broadcast_like(ds["regime_exact"]).values
    r = ds["r"].broadcast_like(ds["regime_exact"]).values
    kmin, kmax = ds["kappa_min_rk4"].values, ds["kappa_max_rk4"].values
    with np.errstate(invalid="ignore"):
        resolved = np.isin(rk, (OSC, KINK))
        out["rk4 J>0 orbit changes sign (steps through the J wall)"] = int(np.sum(
            resolved & (J > 0) & (np.sign(kmin) != np.sign(kmax))))
        out["rk4 oscillation beyond 1/r"] = int(np.sum(
            (rk == OSC) & (r * np.maximum(abs(kmin), abs(kmax)) >= 1.0)))
        out["rk4 kink on the side opposite to D"] = int(np.sum(
            (rk == KINK) & (((D > 0) & (kmax != 1 / r)) | ((D < 0) & (kmin != -1 / r)))))
    return out


# -- the soak -------------------------------------------------------------------------------

def soak(points=100_000, seed=20240611, progress=None):
    """Random grids through sweep until `points` points per method; the counts.

    Returns a dict: points, grids, seconds, regimes[method][regime], unexplained
    [method][variable], crashes (list of (grid index, error)), artefacts.
    """
    rng = np.random.default_rng(seed)
    regimes = {m: Counter() for m in METHODS}
    unexplained = {m: Counter() for m in METHODS}
    arte = Counter()
    crashes = []
    done = grids = 0
    t0 = time.perf_counter()
    while done < points:
        kw = random_grid(rng)
        n = grid_points(kw)
        try:
            ds = kinkmap.sweep(**kw)
            for m in METHODS:
                counts, bad = check_method(ds, m)
                regimes[m].update(counts)
                unexplained[m].update(bad)
            arte.update(artefacts(ds))
        except Exception as exc:                 # noqa: BLE001 - a crash is a finding
            crashes.append((grids, f"{type(exc).__name__}: {exc}"))
        done += n
        grids += 1
        if progress is not None:
            progress(done, points)
    return dict(points=done, requested=points, grids=grids, seed=seed,
                seconds=time.perf_counter() - t0,
                regimes={m: dict(regimes[m]) for m in METHODS},
                unexplained={m: {k: v for k, v in unexplained[m].items() if v}
                             for m in METHODS},
                crashes=crashes, artefacts=dict(arte))


def failures(result):
    """Human-readable reasons the soak failed (empty list: passed)."""
    out = [f"crash in grid {i}: {e}" for i, e in result["crashes"]]
    for m, bad in result["unexplained"].items():
        for var, n in bad.items():
            out.append(f"{m}: {n} unexplained {var} values")
    return out
