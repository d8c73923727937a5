"""The exact method (energy quadrature) against independent references.

* sigma1 = 0, J = 0: the Jacobi-elliptic closed forms of docs/model.md (cn, dn, nd branches)
  for the period, the turning points and trajectory() values;
* general points: mpmath at 30 digits (turning points by mp.findroot, tanh-sinh quadrature
  of dk / sqrt(2 (F(D) - F(k))) straight in k, F written in _helpers from docs/model.md);
* invariants: kappa -> -kappa for J = 0, equilibria, the exact separatrix.
"""

import math

import mpmath as mp
import numpy as np
import pytest

import kinkmap
from _helpers import (
    F_mp, assert_close, duffing, duffing_kappa, duffing_period_mp, f_mp, mp_reference, rel_err,
)

DUFFING = [  # (D, c, branch): every branch, both signs of D and c
    (0.8, 0.01, "cn"), (0.3, 0.01, "cn"), (0.5, -0.2, "cn"), (0.7, 0.0, "cn"), (0.999, 0.01, "cn"),
    (0.19, 0.01, "dn"), (0.15, 0.01, "dn"), (0.11, 0.01, "nd"), (0.01, 0.01, "nd"),
    (-0.8, 0.01, "cn"), (-0.15, 0.01, "dn"), (-0.05, 0.01, "nd"), (0.6, 0.16, "dn"),
]


@pytest.mark.parametrize("D,c,branch", DUFFING)
def test_duffing_period_and_turning_points(D, c, branch):
    d = duffing(D, c)
    assert d["branch"] == branch
    res = kinkmap.orbit(D, 0.0, c=c, method="exact")
    assert res.regime == "oscillation"
    with mp.workdps(30):
        T = float(duffing_period_mp(D, c))
    assert_close(res.period, T, rtol=1e-12, what="period")
    assert_close(res.omega, 2 * math.pi / T, rtol=1e-12, what="omega")
    assert_close([res.kappa_min, res.kappa_max], [d["kappa_min"], d["kappa_max"]],
                 rtol=1e-13, atol=1e-15, what="turning points")
    assert res.rel_error <= 1e-12
    assert math.isnan(res.s_kink) and not res.kink


@pytest.mark.parametrize("D,c,branch", DUFFING)
def test_duffing_trajectory_exact(D, c, branch):
    d = duffing(D, c)
    s = np.linspace(0.0, 2.3 * d["period"], 377)
    ds = kinkmap.trajectory(D, 0.0, c=c, method="exact", s=s)
    k, p = duffing_kappa(s, D, c)
    K = max(abs(d["kappa_min"]), abs(d["kappa_max"]))
    assert_close(ds["kappa"].values, k, atol=1e-10 * K, what="kappa(s)")
    # the speed comes from sqrt(2 (F(D) - F(kappa))): near a turning point an error
    # e in kappa becomes ~ sqrt(2 |f| e) in kappa', so its budget is sqrt-sized
    assert_close(ds["dkappa"].values, p, atol=1e-8 * K, what="kappa'(s)")
    assert ds.attrs["regime"] == "oscillation" and ds.attrs["method"] == "exact"


def test_trajectory_default_grid_is_two_periods():
    ds = kinkmap.trajectory(0.8, 0.0, c=0.01, num=11)
    T = duffing(0.8, 0.01)["period"]
    assert ds.sizes["s"] == 11
    assert_close(ds["s"].values[-1], 2 * T, rtol=1e-12, what="s_max")
    assert_close(ds["kappa"].values[[0, -1]], [0.8, 0.8], rtol=1e-10, what="kappa at 0 and 2T")
    assert ds["kappa"].attrs["units"] == "1/l" and ds["s"].attrs["units"] == "l"


# ---------------------------------------------------------------- mpmath references
MP_POINTS = [  # (D, sigma1, c, J, r)
    (0.8, 1e-5, 0.01, 0.0, 1.0),      # seed Figure 1
    (0.5, 1e-5, 0.01, 0.0, 1.0),      # seed Figure 2, second curve
    (0.15, 0.0, 0.01, 0.0, 1.0),      # Duffing dn
    (0.05, 0.0, 0.01, 0.0, 1.0),      # Duffing nd
    (0.9, 0.05, 0.01, 0.0, 1.0),      # kink
    (0.5, 0.05, 0.01, 0.0, 1.0),      # kink from mid-range
    (0.95, 0.02, 0.01, 0.0, 1.0),     # crossing, strong traction
    (0.5, -0.02, 0.1, 0.0, 1.0),      # sigma1 < 0
    (0.7, -0.05, 0.3, 0.0, 1.0),      # sigma1 < 0, one well
    (0.5, 0.01, -0.1, 0.0, 1.0),      # c < 0
    (0.3, 0.03, -0.5, 0.0, 1.0),      # c < 0, strong
    (0.5, 0.01, 0.1, 0.01, 1.0),      # J > 0
    (0.3, 0.01, 0.1, 0.01, 2.0),      # J > 0, r = 2, kink
    (1.5, 0.01, 0.1, 0.0, 0.5),       # r = 0.5
    (0.4, 0.0, 0.0, 1e-4, 1.0),       # J > 0, inner turning point ~ 1e-3
    (0.9, 0.1, 0.2, 0.01, 1.0),       # J > 0, kink
    (-0.6, 0.02, 0.05, 0.0, 1.0),     # D < 0
    (0.2, -0.01, -0.05, 0.003, 1.5),  # everything at once
    (1e-3, 0.01, -0.1, 0.0, 1.0),     # tiny curvature
    (0.3, 0.04, 0.0, 0.0, 1.0),       # F(0) > F(z2): one well above the kink boundary
    (0.1, 0.04, 0.0, 0.0, 1.0),       # ... and the kink below it
    (-0.35, 0.02, 0.08, 0.02, 0.8),   # J > 0, D < 0, r != 1
]


@pytest.fixture(scope="module")
def mp_refs():
    cache = {}

    def get(p):
        if p not in cache:
            cache[p] = mp_reference(*p)
        return cache[p]
    return get


def test_mp_reference_reproduces_duffing_closed_forms(mp_refs):
    """The mpmath reference itself, checked against mp.ellipk closed forms."""
    for D, c in [(0.8, 0.01), (0.15, 0.01), (0.05, 0.01), (0.5, -0.2)]:
        ref = mp_refs((D, 0.0, c, 0.0, 1.0))
        with mp.workdps(30):
            T = duffing_period_mp(D, c)
            assert abs(ref["period"] / T - 1) < 1e-14
        d = duffing(D, c)
        assert_close([float(ref["kappa_min"]), float(ref["kappa_max"])],
                     [d["kappa_min"], d["kappa_max"]], rtol=1e-14, what="mp turning points")


@pytest.mark.parametrize("p", MP_POINTS, ids=lambda p: "D{}_s{}_c{}_J{}_r{}".format(*p))
def test_exact_vs_mpmath(p, mp_refs):
    D, sigma1, c, J, r = p
    ref = mp_refs(p)
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="exact")
    assert res.regime == ref["regime"]
    assert float(ref["quad_err"]) < 1e-13          # the reference is converged
    if ref["regime"] == "oscillation":
        assert_close(res.period, float(ref["period"]), rtol=1e-10, what="period")
        assert math.isnan(res.s_kink)
    else:
        assert_close(res.s_kink, float(ref["s_kink"]), rtol=1e-10, what="s_kink")
        assert math.isnan(res.period) and math.isnan(res.omega) and res.kink
    lim = 1.0 / r
    assert_close([res.kappa_min, res.kappa_max], [float(ref["kappa_min"]), float(ref["kappa_max"])],
                 rtol=1e-12, atol=1e-14 * lim, what="curvature range")
    # the reported error estimate is honest: it bounds the actual error (within 10x; the
    # floor 1e-12 is the default rtol, above the rounding and conditioning of F near turning points)
    actual = rel_err(res.period if ref["regime"] == "oscillation" else res.s_kink,
                     ref["period"] if ref["regime"] == "oscillation" else ref["s_kink"])
    assert actual <= max(10 * res.rel_error, 1e-12), (actual, res.rel_error)


def test_exact_rtol_option_is_honoured(mp_refs):
    """A loose rtol may cost digits but the estimate must still bound the error."""
    for p in MP_POINTS[:8]:
        ref = mp_refs(p)
        key = "period" if ref["regime"] == "oscillation" else "s_kink"
        for rtol in (1e-4, 1e-8, 1e-12):
            res = kinkmap.orbit(*p[:2], c=p[2], J=p[3], r=p[4], method="exact", rtol=rtol)
            actual = rel_err(getattr(res, key), ref[key])
            assert actual <= max(10 * rtol, 1e-12), (p, rtol, actual)
            assert actual <= max(10 * res.rel_error, 1e-12), (p, rtol, actual, res.rel_error)


def test_kink_trajectory_reaches_the_limit_at_s_kink(mp_refs):
    p = (0.5, 0.05, 0.01, 0.0, 1.0)
    ref = mp_refs(p)
    sk = float(ref["s_kink"])
    s = np.concatenate([np.linspace(0.0, sk * (1 - 1e-9), 200), [sk * 1.01, sk * 2]])
    ds = kinkmap.trajectory(0.5, 0.05, c=0.01, s=s)
    assert ds.attrs["regime"] == "kink"
    assert_close(ds.attrs["s_kink"], sk, rtol=1e-10, what="trajectory s_kink")
    k = ds["kappa"].values
    assert np.all(np.isnan(k[-2:]))                  # past the kink: NaN
    assert np.all(np.isfinite(k[:-2]))
    assert np.all(np.diff(k[:-2]) > 0)              # monotone climb from rest
    assert_close(k[0], 0.5, rtol=1e-13, what="kappa(0)")
    assert_close(k[-3], 1.0, atol=1e-8, what="kappa(s_kink)")     # 1e-9 s_kink short of it
    # the energy is F(D) along the way, so the speed matches sqrt(2 (F(D) - F(kappa)))
    with mp.workdps(30):
        gap = [float(F_mp(0.5, 0.05, 0.01) - F_mp(kk, 0.05, 0.01)) for kk in k[1:-2]]
    assert_close(ds["dkappa"].values[1:-2], np.sqrt(2 * np.array(gap)), rtol=1e-8, atol=1e-12,
                 what="speed on the kink path")


def test_trajectory_exact_general_point_against_energy(mp_refs):
    """J > 0, r != 1: kappa stays in the mp turning-point range, reaches both, energy kept."""
    p = (-0.35, 0.02, 0.08, 0.02, 0.8)
    ref = mp_refs(p)
    T = float(ref["period"])
    s = np.linspace(0.0, 2 * T, 801)
    ds = kinkmap.trajectory(p[0], p[1], c=p[2], J=p[3], r=p[4], s=s)
    k, dk = ds["kappa"].values, ds["dkappa"].values
    lo, hi = float(ref["kappa_min"]), float(ref["kappa_max"])
    assert np.all(k <= 0)
    assert_close([k.min(), k.max()], [lo, hi], atol=1e-6, what="range reached")   # grid-limited
    assert_close(k[[0, 400, 800]], [p[0], p[0], p[0]], rtol=1e-10, what="periodicity")
    with mp.workdps(30):
        E = [float(kk * kk / 2 + F_mp(x, *p[1:]) - F_mp(p[0], *p[1:])) for x, kk in zip(k, dk)]
    assert_close(E, np.zeros_like(k), atol=1e-12, what="energy along the exact trajectory")


# ---------------------------------------------------------------- invariants
SYMMETRY = [(0.8, 1e-5, 0.01), (0.15, 0.0, 0.01), (0.9, 0.05, 0.01), (0.7, -0.05, 0.3),
            (0.3, 0.04, 0.0), (0.1, 0.04, 0.0)]


@pytest.mark.parametrize("method", ["exact", "rk4", "ebm"])
@pytest.mark.parametrize("D,sigma1,c", SYMMETRY)
def test_J_zero_mirror_symmetry(method, D, sigma1, c):
    """J = 0: f is odd, so the orbit from -D is the mirror image of the orbit from D."""
    a = kinkmap.orbit(D, sigma1, c=c, method=method)
    b = kinkmap.orbit(-D, sigma1, c=c, method=method)
    assert a.regime == b.regime
    assert_close(b.kappa_max, -a.kappa_min, rtol=1e-14, atol=1e-300, equal_nan=True,
                 what="kappa_max(-D)")
    assert_close(b.kappa_min, -a.kappa_max, rtol=1e-14, atol=1e-300, equal_nan=True,
                 what="kappa_min(-D)")
    for key in ("period", "omega", "s_kink"):
        va, vb = getattr(a, key), getattr(b, key)
        assert (math.isnan(va) and math.isnan(vb)) or va == pytest.approx(vb, rel=1e-14), key
    if method != "ebm" or a.regime == "oscillation":
        s = np.linspace(0.0, 30.0, 61)
        ta = kinkmap.trajectory(D, sigma1, c=c, method=method, s=s)
        tb = kinkmap.trajectory(-D, sigma1, c=c, method=method, s=s)
        ka, kb = ta["kappa"].values, tb["kappa"].values
        assert np.array_equal(np.isnan(ka), np.isnan(kb))
        ok = ~np.isnan(ka)
        assert_close(kb[ok], -ka[ok], rtol=1e-13, atol=1e-15, what="kappa(s; -D)")


@pytest.mark.parametrize("method", ["exact", "rk4"])
def test_equilibria(method):
    """D at a zero of f: constant curvature (Duffing D = sqrt(2c); traction and J too)."""
    cases = [(math.sqrt(2 * 0.02), 0.0, 0.02, 0.0, 1.0), (math.sqrt(2 * 0.3), 0.0, 0.3, 0.0, 1.0)]
    with mp.workdps(30):
        # sigma1 != 0: the well bottom near sqrt(2c), found in mpmath
        for sigma1, c, J, r in [(0.01, 0.1, 0.0, 1.0), (-0.02, 0.05, 0.01, 2.0)]:
            z = mp.findroot(lambda k: f_mp(k, sigma1, c, J, r), math.sqrt(2 * c) / (1 + (r - 1) / 2))
            cases.append((float(z), sigma1, c, J, r))
    for D, sigma1, c, J, r in cases:
        assert 0 < D < 1 / r
        res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method=method)
        assert res.regime == "equilibrium", (D, sigma1, c, J, r, res)
        assert res.kappa_min == res.kappa_max == D
        assert math.isnan(res.period) and math.isnan(res.s_kink)
        ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method=method, s=np.linspace(0, 50, 11))
        assert_close(ds["kappa"].values, np.full(11, D), rtol=1e-12, what="constant curvature")


def test_exact_separatrix():
    """D^2 = 4c exactly (c = 1/16, D = 1/2): the sech orbit, infinite period."""
    res = kinkmap.orbit(0.5, 0.0, c=0.0625, method="exact")
    assert res.regime == "separatrix"
    assert res.period == math.inf and res.omega == 0.0
    assert_close([res.kappa_min, res.kappa_max], [0.0, 0.5], atol=1e-15, what="range")
    s = np.linspace(0.0, 40.0, 81)
    ds = kinkmap.trajectory(0.5, 0.0, c=0.0625, s=s)
    assert ds.attrs["regime"] == "separatrix"
    assert_close(ds["kappa"].values, 0.5 / np.cosh(0.25 * s), atol=1e-9, what="sech orbit")
    neg = kinkmap.orbit(-0.5, 0.0, c=0.0625, method="exact")
    assert neg.regime == "separatrix" and (neg.kappa_min, neg.kappa_max) == (-0.5, -0.0)


@pytest.mark.parametrize("p", [
    # a narrow orbit next to the bottom of a well: every B(k) is a small difference
    (0.5346464646464646, 0.033030303030303035, 0.01, 0.0, 1.0),
    (1.0098989898989899, 0.25858585858585864, 0.01, 0.0, 0.5),
    # 1e-4 below a J > 0 kink boundary: the far turning point next to a maximum of F
    (0.7846938775510204, 0.04120540210204134, 0.05, 0.01, 1.0),
    # 1e-4 above kink boundaries: a single phi path slowed by a maximum of F ahead
    (1.4959183673469387, 0.3908648172974194, 0.01, 0.0, 0.5),
    (0.7295918367346939, 0.057974403120788776, -0.05, 0.0, 1.0),
])
@pytest.mark.parametrize("rtol", [1e-10, 1e-12])
def test_rel_error_bounds_the_rounding_error(p, rtol):
    """Points of the stratified mpmath sample (benchmarks/reference_sample.py) where the
    quadratures converge but rounding in F(D) - F(k) leaves 1e-13..3e-12: rel_error
    counts that rounding (it claimed 2e-16..3e-12 there, up to 490 times too little)."""
    D, sigma1, c, J, r = p
    ref = mp_reference(*p, dps=50)
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="exact", rtol=rtol)
    assert res.regime == ref["regime"]
    value = res.period if res.regime == "oscillation" else res.s_kink
    actual = rel_err(value, float(ref["period"] if res.regime == "oscillation" else ref["s_kink"]))
    assert actual <= max(res.rel_error, 1e-14), (actual, res.rel_error)
    assert res.rel_error <= 1e-10          # and it is not made up: still small


def test_kink_path_integrand_is_the_general_one():
    """The common kink path's integrand (one sine, three divisions a node) is ds/dt of the
    general phi path with delta = -phi0, to rounding, over the whole domain of t, from
    a next to 0 to a next to 1/r, with traction of both signs and J > 0: to 64 EPS, and
    to the rounding of B(k) where B is a small difference of its terms (both forms
    evaluate it in their own order; ds/dt ~ B^(-1/2) carries half of it)."""
    from kinkmap._kernels import _exact, _model
    rng = np.random.default_rng(20261215)
    worst = 0.0
    for _ in range(400):
        r = float(rng.choice([0.5, 1.0, 2.0]))
        a = float(rng.uniform(1.0 / 16, 1 - 1e-6)) / r
        sigma1, c = float(rng.uniform(-0.1, 0.3)), float(rng.uniform(-0.2, 0.2))
        J = float(rng.choice([0.0, 0.01]))
        sa = math.sqrt((1 - r * a) * (1 + r * a))
        phi0 = math.atan2(sa, r * a)
        for t in np.concatenate([rng.uniform(0, 1, 8), [1e-7, 0.5, 0.97, 0.999999]]):
            old = _exact._phi_integrand(t, a, sa, phi0, -phi0, sigma1, c, J, r)
            new = _exact._kink_phi_integrand(t, a, sa, phi0, phi0 / math.sqrt(r), sigma1, c, J, r)
            if math.isfinite(old) and old > 0:
                k = math.cos(phi0 * (1 - t * t)) / r
                sk = math.sin(phi0 * (1 - t * t))
                b = _model.energy_bracket(k, sk, a, sa, sigma1, c, J, r)
                scale = _model.energy_bracket_scale(k, sk, a, sa, sigma1, c, J, r)
                tol = 64 * _model.EPS * (1 + scale / abs(b))
                worst = max(worst, abs(new - old) / old / tol)
    assert worst < 1.0, worst


# ------------------------------------------------------------------- J -> 0+
@pytest.mark.parametrize("J", [1e-50, 1e-30])
def test_J_to_zero_limit_is_the_J_zero_orbit_reflected_at_the_wall(J):
    """The smallest allowed J (kinkmap.model.J_MIN = 1e-50) is the limit J -> 0+ to the
    accuracy rel_error claims: a one-well orbit is the J = 0 one (Duffing dn); an orbit that
    crosses zero at J = 0 (cn) bounces off the wall instead, at kappa_w = J / sqrt(2 (F(D) -
    F(0))) (J^2/(2 kappa_w^2) = F(D) - F(0), the speed over the wall being constant to
    O(kappa_w^2)), so its period is half the cn period (|kappa(s)| of the J = 0 orbit)."""
    c = 0.01
    one = kinkmap.orbit(0.15, 0.0, c=c, J=J)
    dn = duffing(0.15, c)
    assert dn["branch"] == "dn"
    assert rel_err(one.period, dn["period"]) <= max(1e-13, 10 * one.rel_error)
    assert one.kappa_min == pytest.approx(dn["kappa_min"], rel=1e-12)
    D = 0.5
    cn = duffing(D, c)
    assert cn["branch"] == "cn"
    res = kinkmap.orbit(D, 0.0, c=c, J=J)
    actual = rel_err(res.period, 0.5 * cn["period"])
    assert actual <= 10 * res.rel_error and actual <= 1e-8, (actual, res.rel_error)
    k_wall = J / math.sqrt(2.0 * (-c * D**2 / 2 + D**4 / 8))
    assert res.kappa_max == D and res.kappa_min == pytest.approx(k_wall, rel=1e-9)


# ------------------------------------------------------------------- the phase at large s
def _phase_lost_from(period, digits=6):
    """The first power of two s from which doubles are more than 10^-digits periods apart
    (np.spacing, by search: independent of the code's log2 formula)."""
    e = 0
    while np.spacing(2.0 ** e) <= 10.0 ** -digits * period:
        e += 1
    return 2.0 ** e


def test_trajectory_warns_where_the_phase_is_lost_to_rounding():
    """At s = 1e17 periods the doubles are more than a period apart: kappa(s) has no phase
    left. trajectory() says so (PhaseLossWarning), and from which s on; up to 1e9 periods
    (spacing < 1e-6 of the period) it is silent."""
    import re
    import warnings

    from kinkmap.solvers import PhaseLossWarning

    D, c = 0.8, 0.01
    T = float(duffing(D, c)["period"])
    s_from = _phase_lost_from(T)
    assert 1e9 * T < s_from < 1e17 * T
    for method in ("exact", "ebm"):
        with pytest.warns(PhaseLossWarning, match=re.escape(
                f"from s = {s_from:.6g} on the spacing of floats exceeds 1e-6 of the period")):
            kinkmap.trajectory(D, 0.0, c=c, method=method, s=[0.0, T, 1e17 * T])
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            ds = kinkmap.trajectory(D, 0.0, c=c, method=method, s=[0.0, 1e9 * T])
        assert np.all(np.isfinite(ds.kappa.values))
    with warnings.catch_warnings():                 # a kink has no phase to lose
        warnings.simplefilter("error")
        kinkmap.trajectory(0.5, 0.1, c=0.01, s=[0.0, 1e30])
