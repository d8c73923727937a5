"""Named hard cases, one test each: no NaN, no hang, the right regime, finite values where
defined, and (for exact) the accuracy it claims, against mpmath or closed forms.

Critical parameters (separatrices, kink boundaries) are located here with mpmath on the
test's own F, never with kinkmap.
"""

import math

import mpmath as mp
import numpy as np
import pytest

import kinkmap
from _helpers import (
    EPS, F_mp, assert_close, dop853_reference, duffing, duffing_period_mp, f_mp, mp_reference,
    rel_err,
)


def value(res):
    return res.period if res.regime == "oscillation" else res.s_kink


def ref_value(ref):
    return float(ref["period"] if ref["regime"] == "oscillation" else ref["s_kink"])


def check_exact(p, ref=None, floor=1e-10, accurate=True):
    """exact at p: regime as mpmath says, finite outputs, error <= max(floor, 10 rel_error)
    (the estimate is honest) and, if ``accurate``, error <= 1e-8."""
    D, sigma1, c, J, r = p
    ref = mp_reference(*p) if ref is None else ref
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="exact")
    assert res.regime == ref["regime"], (p, res)
    assert math.isfinite(value(res)) and math.isfinite(res.kappa_min) and math.isfinite(res.kappa_max)
    actual = rel_err(value(res), ref_value(ref))
    assert actual <= max(floor, 10 * res.rel_error), (p, actual, res.rel_error)
    if accurate:
        assert actual <= 1e-8, (p, actual, res.rel_error)
    return res, actual


def check_rk4(p, regime):
    D, sigma1, c, J, r = p
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4", h=0.01)
    assert res.regime == regime, (p, res)
    assert math.isfinite(value(res)) and math.isfinite(res.kappa_min) and math.isfinite(res.kappa_max)
    return res


# ------------------------------------------------------------ D within 1e-3 of 1/r
@pytest.mark.parametrize("r", [1.0, 2.0, 0.5])
@pytest.mark.parametrize("sigma1,c", [(1e-5, 0.01), (0.05, 0.01), (-0.05, 0.01), (1e-5, -0.1),
                                      (-0.05, 0.3), (0.0, 0.3)])
@pytest.mark.parametrize("gap", [1e-3, 1e-4, 1e-6])
def test_D_within_1e_3_of_the_kink_limit(r, sigma1, c, gap):
    """r|D| = 1 - gap: the cusp of F at r|k| = 1 sits next to the starting turning point."""
    p = ((1 - gap) / r, sigma1 / r**3, c / r**2, 0.0, r)
    ref = mp_reference(*p)
    res, _ = check_exact(p, ref)
    if gap >= 1e-3:
        # closer in, the force ~ 1/sqrt(1 - r|k|) defeats fixed-step RK4 at h = 0.01: with
        # sigma1 < 0 it can overshoot a turning point 1e-4 short of the limit and "kink"
        check_rk4(p, ref["regime"])
    neg = kinkmap.orbit(-p[0], p[1], c=p[2], r=r)
    assert neg.regime == res.regime and neg.kappa_min == -res.kappa_max


# ------------------------------------------------------------ Duffing separatrix D^2 = 4c
C_SEP = 0.01


def _dsep(delta):
    return math.sqrt(4 * C_SEP * (1 + delta))


def _conditioned_floor(D, c):
    """Rounding D to a double moves the period by cond * eps (cond = |d ln T / d ln D|);
    near the separatrix cond ~ 1/distance, a few ulps of backward error is all one can ask."""
    with mp.workdps(30):
        h = mp.mpf(D) * mp.mpf(10) ** -12
        T0 = duffing_period_mp(D, c)
        cond = abs((duffing_period_mp(mp.mpf(D) + h, c) - T0) / h * D / T0)
    return float(1e-11 + 8 * cond * EPS)


@pytest.mark.parametrize("delta", [1e-6, -1e-6])
def test_duffing_within_1e_6_of_the_separatrix(delta):
    D = _dsep(delta)
    branch = duffing(D, C_SEP)["branch"]
    assert branch == ("cn" if delta > 0 else "dn")
    with mp.workdps(30):
        T = float(duffing_period_mp(D, C_SEP))
    res = kinkmap.orbit(D, 0.0, c=C_SEP, method="exact")
    assert res.regime == "oscillation"
    assert_close(res.period, T, rtol=_conditioned_floor(D, C_SEP), what="period near separatrix")
    assert_close(res.kappa_max, D, rtol=1e-15, what="start")
    d = duffing(D, C_SEP)
    assert_close([res.kappa_min, res.kappa_max], [d["kappa_min"], d["kappa_max"]], rtol=1e-6,
                 atol=1e-9, what="turning points (the inner one is ill-conditioned)")
    rk = check_rk4((D, 0.0, C_SEP, 0.0, 1.0), "oscillation")
    assert rel_err(rk.period, T) < 1e-5


@pytest.mark.parametrize("delta", [1e-8, 1e-10, 1e-12, -1e-8, -1e-10, -1e-12])
def test_duffing_period_far_into_the_separatrix(delta):
    """Closer than 1e-6 the midpoint rule in theta could not resolve the logarithmic peak of
    ds/dtheta at the saddle (1e-5 off at delta = 1e-8, 20 % at 1e-12, with rel_error 9 %).
    The saddle's own maps (sinh over it, cosh from a turning point next to it) leave the
    conditioning: rounding D moves T by cond * eps, and F(D) - F(0), a difference of O(1)
    terms, by as much again. The error stays within a few times that floor, and rel_error
    bounds it."""
    D = _dsep(delta)
    with mp.workdps(40):
        T = float(duffing_period_mp(D, C_SEP))
    res = kinkmap.orbit(D, 0.0, c=C_SEP, method="exact")
    assert res.regime == "oscillation"
    actual = rel_err(res.period, T)
    assert actual <= 4 * _conditioned_floor(D, C_SEP), (actual, res.rel_error)
    assert actual <= res.rel_error


def test_duffing_separatrix_log_law():
    """T ~ (n / sqrt(c)) ln(1/delta): n = 2 for the crossing orbit (the saddle at 0 is passed
    twice a period), n = 1 inside one well. From delta = 1e-6 to 1e-8 the period grows by
    n ln(100) / sqrt(c), to O(delta ln delta)."""
    for sign, n in ((1, 2), (-1, 1)):
        T = [kinkmap.orbit(_dsep(sign * d), 0.0, c=C_SEP).period
             for d in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)]
        assert all(t0 < t1 for t0, t1 in zip(T, T[1:]))
        for lo, hi in ((1, 2), (3, 4)):
            assert_close(T[hi] - T[lo], n * math.log(100) / math.sqrt(C_SEP), rtol=1e-3,
                         what=f"log-law period growth, {'outside' if sign > 0 else 'inside'}")


def test_duffing_exact_separatrix_and_its_neighbours_by_rk4():
    """RK4 cannot certify an infinite period: its O(h^4) energy error puts the orbit just off
    the separatrix, so the period is long and grows (logarithmically) as h shrinks."""
    T = []
    for h in (0.05, 0.01):
        res = kinkmap.orbit(0.5, 0.0, c=0.0625, method="rk4", h=h, s_max=500.0)
        assert res.regime in ("unresolved", "oscillation")
        T.append(res.period if res.regime == "oscillation" else math.inf)
    assert T[0] > duffing(0.5 * 1.01, 0.0625)["period"] and T[1] > T[0]
    for delta in (1e-6, -1e-6):
        D = math.sqrt(4 * 0.0625 * (1 + delta))
        assert kinkmap.orbit(D, 0.0, c=0.0625, method="exact").regime == "oscillation"


# ------------------------------------------------------------ kink boundary, sigma1 > 0
def _saddle_z2(sigma1, c, J, r):
    """The maximum of F below 1/r (zero of f where f' < 0), by mpmath."""
    with mp.workdps(30):
        ks = [mp.mpf(j) / 2000 / r for j in range(1, 2000)]
        vals = [f_mp(k, sigma1, c, J, r) for k in ks]
        for k0, k1, v0, v1 in zip(ks[::-1][1:], ks[::-1], vals[::-1][1:], vals[::-1]):
            if v0 > 0 > v1 or v0 < 0 < v1:
                z = mp.findroot(lambda k: f_mp(k, sigma1, c, J, r), (k0, k1), solver="anderson")
                if mp.diff(lambda k: f_mp(k, sigma1, c, J, r), z) < 0:
                    return z
        raise AssertionError("no saddle")


@pytest.fixture(scope="module")
def kink_boundary():
    """c = 0, sigma1 = 0.04: F(0) > F(z2), so orbits from small D kink and from larger D
    oscillate in one well; the boundary D* has F(D*) = F(z2): a separatrix through z2."""
    sigma1, c, J, r = 0.04, 0.0, 0.0, 1.0
    with mp.workdps(30):
        z2 = _saddle_z2(sigma1, c, J, r)
        Fz = F_mp(z2, sigma1, c, J, r)
        Dstar = mp.findroot(lambda D: F_mp(D, sigma1, c, J, r) - Fz, (0.05, 0.3), solver="anderson")
        lam = mp.sqrt(-mp.diff(lambda k: f_mp(k, sigma1, c, J, r), z2))
    return dict(p=(sigma1, c, J, r), z2=float(z2), Dstar=float(Dstar), lam=float(lam))


@pytest.mark.parametrize("side", [-1, 1])
def test_kink_boundary_separatrix_sigma_positive_both_sides(kink_boundary, side):
    sigma1, c, J, r = kink_boundary["p"]
    D = kink_boundary["Dstar"] * (1 + side * 1e-6)
    expected = "kink" if side < 0 else "oscillation"      # below D*: F(D) > F(z2)
    p = (D, sigma1, c, J, r)
    ref = mp_reference(*p)
    assert ref["regime"] == expected
    # 1e-6 from the separatrix the period's midpoint rule (at most 21870 nodes) missed 1e-8
    # (~2e-8 here); the period and the kink path both pass the saddle on its own map now
    res, _ = check_exact(p, ref)
    assert res.rel_error < 1e-8
    if expected == "oscillation":
        assert res.kappa_max < kink_boundary["z2"] and res.kappa_min == D
    check_rk4(p, expected)


def _log_law(kink_boundary, side, key):
    sigma1, c, J, r = kink_boundary["p"]
    Ds, lam = kink_boundary["Dstar"], kink_boundary["lam"]
    v = [getattr(kinkmap.orbit(Ds * (1 + side * d), sigma1, c=c, J=J, r=r), key)
         for d in (1e-4, 1e-6, 1e-8, 1e-10)]
    assert all(v0 < v1 for v0, v1 in zip(v, v[1:])), v
    for lo, hi in ((1, 2), (2, 3)):
        assert_close(v[hi] - v[lo], math.log(100) / lam, rtol=1e-3, what=f"log law, {key}")


def test_kink_boundary_separatrix_log_law_period(kink_boundary):
    """The one-well orbit above D* passes the saddle z2 once a period: the period grows by
    ln(100) / lambda from 1e-6 to 1e-8, lambda^2 = -f'(z2)."""
    _log_law(kink_boundary, 1, "period")


def test_kink_boundary_separatrix_log_law_s_kink(kink_boundary):
    """Below D* the kink path passes z2 once: s_kink grows by ln(100) / lambda too. (The
    single Gauss-Legendre path in t could not resolve the logarithmic peak of ds/dk at
    z2 and missed this law; the sinh maps around z2 follow it.)"""
    _log_law(kink_boundary, -1, "s_kink")


@pytest.mark.parametrize("dist", [1e-3, 1e-4, 1e-6, 1e-8])
def test_kink_boundary_separatrix_s_kink_accuracy(kink_boundary, dist):
    """The kink path grazing the saddle z2 of F at dist below D*: once 26 % off at 1e-6
    (rel_error 0.22). What is left at 1e-8 (~2e-9) is the rounding of F(D) - F(z2),
    a difference of O(1) terms, which rel_error includes."""
    sigma1, c, J, r = kink_boundary["p"]
    res, actual = check_exact((kink_boundary["Dstar"] * (1 - dist), sigma1, c, J, r))
    assert res.rel_error <= 1e-14 / dist          # the conditioning: G(z2) ~ dist


def _sigma1_equilibrium_at(D, c, r):
    """sigma1* = (D^2/2 - c)(1 + s) s / (2 pi r), s = sqrt(1 - r^2 D^2): f(D) = 0 (J = 0)."""
    rD = r * D
    s = math.sqrt(1 - rD * rD)
    return (D * D / 2 - c) * (1 + s) * s / (2 * math.pi * r)


@pytest.mark.parametrize("dist", [1e-4, 1e-8])
def test_kink_starting_next_to_the_saddle_accuracy(dist):
    """D just past the maximum z2 of F (sigma1 a relative dist above the value that puts
    z2 at D): s_kink ~ ln(1/dist)/lambda, to the accuracy rel_error claims (which grows
    as 1/dist: F(D) - F(k) near z2 is a small difference of O(1) terms)."""
    D, c, r = 0.9, 0.01, 1.0
    sigma1 = _sigma1_equilibrium_at(D, c, r) * (1 + dist)
    res, actual = check_exact((D, sigma1, c, 0.0, r))
    assert res.rel_error <= 1e-15 / dist


@pytest.mark.parametrize("side", [-1, 1])
def test_kink_boundary_at_the_saddle_itself(side):
    """D = z2 exactly at sigma1* = (D^2/2 - c)(1 + s) s / (2 pi r) (f(D) = 0): slightly more
    traction kinks at once, slightly less sends the orbit back through zero."""
    D, c, r = 0.9, 0.01, 1.0
    sig_star = _sigma1_equilibrium_at(D, c, r)
    assert abs(f_mp(D, sig_star, c, 0.0, r)) < 1e-15
    sigma1 = sig_star * (1 + side * 1e-6)
    p = (D, sigma1, c, 0.0, r)
    ref = mp_reference(*p)
    assert ref["regime"] == ("kink" if side > 0 else "oscillation")
    # the kink starts at rest next to the saddle and creeps away from it (the single t
    # path lost 0.7 % here, 19 % at 1e-8); the cosh map about the saddle follows it
    res, _ = check_exact(p, ref)
    assert res.rel_error <= 1e-9
    at = kinkmap.orbit(D, sig_star, c=c, method="exact")
    assert at.regime in ("equilibrium", "separatrix")


# ------------------------------------------------------------ kink boundary, sigma1 < 0 (cusp)
@pytest.fixture(scope="module")
def cusp_boundary():
    """sigma1 < 0, c = 0.5: F rises to a finite cusp at 1/r; D* has F(D*) = F(1/r). Below D*
    the orbit reaches r|k| = 1 at a finite speed, above it turns just short (no separatrix:
    both sides stay finite and s_kink(D*-) = period(D*+)/2)."""
    sigma1, c, J, r = -0.01, 0.5, 0.0, 1.0
    with mp.workdps(30):
        Ds = mp.findroot(lambda D: F_mp(D, sigma1, c, J, r) - F_mp(1 / mp.mpf(r), sigma1, c, J, r),
                         (0.3, 0.8), solver="anderson")
    return dict(p=(sigma1, c, J, r), Dstar=float(Ds))


@pytest.mark.parametrize("dist", [1e-2, 1e-3, 1e-4, 1e-6])
@pytest.mark.parametrize("side", [-1, 1])
def test_kink_boundary_cusp_sigma_negative_both_sides(cusp_boundary, side, dist):
    sigma1, c, J, r = cusp_boundary["p"]
    D = cusp_boundary["Dstar"] * (1 + side * dist)
    expected = "kink" if side < 0 else "oscillation"
    p = (D, sigma1, c, J, r)
    ref = mp_reference(*p)
    assert ref["regime"] == expected
    check_exact(p, ref, floor=1e-10, accurate=dist > 1e-6)
    if dist >= 1e-2:                   # RK4 at h = 0.01 resolves the boundary only so far
        check_rk4(p, expected)


@pytest.mark.parametrize("dist", [1e-6, 1e-9, 1e-12])
def test_kink_boundary_cusp_period_accuracy(cusp_boundary, dist):
    """Just above D* the far turning point sits ~dist^2 short of the cusp of F at r k = 1
    (1e-12 at dist 1e-6, 1e-24 at 1e-12: far below what a double k resolves next to 1/r).
    The midpoint rule in theta missed the peak of ds/dtheta there (3e-8 off at 1e-6); the
    half-orbit from that turning point now runs in phi = arccos(r k), the turning point
    found again in phi, and keeps double precision."""
    sigma1, c, J, r = cusp_boundary["p"]
    res, actual = check_exact((cusp_boundary["Dstar"] * (1 + dist), sigma1, c, J, r))
    assert actual <= 1e-13 and res.rel_error <= 1e-12


def test_kink_boundary_cusp_continuity(cusp_boundary):
    sigma1, c, J, r = cusp_boundary["p"]
    Ds = cusp_boundary["Dstar"]
    below = kinkmap.orbit(Ds * (1 - 1e-6), sigma1, c=c, J=J, r=r)
    above = kinkmap.orbit(Ds * (1 + 1e-6), sigma1, c=c, J=J, r=r)
    assert (below.regime, above.regime) == ("kink", "oscillation")
    assert_close(above.period / 2, below.s_kink, rtol=1e-4, what="s_kink(D*-) vs T(D*+)/2")
    assert above.kappa_max > 1 - 1e-9


# ------------------------------------------------------------ small curvature
def test_small_curvature_harmonic_limit():
    """D = 1e-3: omega^2 = -(c + pi sigma1 r) + (3/4) beta D^2, beta = 1/2 - (3/4) pi sigma1 r^3
    (Lindstedt; the traction expanded as in docs/model.md, "Small curvature"), error O(D^4)."""
    for sigma1, c, r in [(0.01, -0.1, 1.0), (-0.02, 0.03, 1.0), (0.005, -0.05, 2.0)]:
        D = 1e-3 / r
        w0sq = -(c + math.pi * sigma1 * r)
        beta = 0.5 - 0.75 * math.pi * sigma1 * r**3
        w = math.sqrt(w0sq + 0.75 * beta * D * D)
        res = kinkmap.orbit(D, sigma1, c=c, r=r, method="exact")
        assert res.regime == "oscillation"
        assert_close(res.omega, w, rtol=1e-9, what="small-amplitude omega")
        assert (res.kappa_min, res.kappa_max) == (-D, D)
        check_rk4((D, sigma1, c, 0.0, r), "oscillation")


def test_small_curvature_near_unstable_zero():
    """c > 0, D = 1e-3: the orbit starts next to the maximum of F at 0 (nd branch, long period)."""
    D, c = 1e-3, 0.01
    d = duffing(D, c)
    assert d["branch"] == "nd"
    res = kinkmap.orbit(D, 0.0, c=c)
    with mp.workdps(30):
        assert_close(res.period, float(duffing_period_mp(D, c)), rtol=1e-10, what="nd period")
    assert_close(res.kappa_max, d["kappa_max"], rtol=1e-12, what="outer turning point")
    check_exact((1e-3, 0.01, 0.05, 0.0, 1.0))
    check_rk4((D, 0.0, c, 0.0, 1.0), "oscillation")


def test_small_curvature_inner_turning_point_with_J():
    """J > 0 walls off 0: with J = 1e-4 the inner turning point is ~1e-3, with 1e-6 ~1e-5."""
    for J in (1e-4, 1e-6):
        p = (0.4, 0.01, -0.05, J, 1.0)
        ref = mp_reference(*p)
        res, _ = check_exact(p, ref)
        assert_close(res.kappa_min, float(ref["kappa_min"]), rtol=1e-10, what="inner turning point")
        assert 0 < res.kappa_min < 2e-3
        check_rk4(p, "oscillation")


# ------------------------------------------------------------ J, r, sigma1 < 0, c < 0
def test_J_positive_keeps_the_sign_of_kappa():
    for p in [(0.5, 0.01, 0.1, 0.01, 1.0), (-0.5, 0.01, 0.1, 0.01, 1.0), (0.2, -0.02, -0.1, 0.05, 1.0),
              (0.3, 0.01, 0.1, 0.01, 2.0)]:
        ref = mp_reference(*p)
        res, _ = check_exact(p, ref)
        assert np.sign(res.kappa_min) == np.sign(res.kappa_max) == np.sign(p[0])
        check_rk4(p, ref["regime"])
        s = np.linspace(0.0, 40.0, 201)
        k = kinkmap.trajectory(p[0], p[1], c=p[2], J=p[3], r=p[4], s=s)["kappa"].values
        k = k[np.isfinite(k)]
        assert k.size > 10 and np.all(np.sign(k) == np.sign(p[0]))


def test_r_not_one_scaling_invariance():
    """kappa -> kappa/r, s -> r s maps Eq. 9 at r to r = 1 with sigma1 r^3, c r^2, J r^3:
    period(D; r) = r period(r D; 1), s_kink likewise, turning points scale by 1/r."""
    for D1, s1, c1, J1 in [(0.8, 1e-5, 0.01, 0.0), (0.5, 0.05, 0.01, 0.0), (0.4, 0.01, 0.1, 0.01),
                           (0.7, -0.05, 0.3, 0.0)]:
        base = kinkmap.orbit(D1, s1, c=c1, J=J1, r=1.0)
        for r in (0.5, 2.0, 3.7):
            res = kinkmap.orbit(D1 / r, s1 / r**3, c=c1 / r**2, J=J1 / r**3, r=r)
            assert res.regime == base.regime
            assert_close(value(res), r * value(base), rtol=1e-11, what=f"scaled value r={r}")
            assert_close([res.kappa_min, res.kappa_max], [base.kappa_min / r, base.kappa_max / r],
                         rtol=1e-12, atol=1e-15, what="scaled range")
        check_exact((D1 / 2.0, s1 / 8.0, c1 / 4.0, J1 / 8.0, 2.0))


def test_sigma_negative():
    for p in [(0.5, -0.02, 0.1, 0.0, 1.0), (0.7, -0.05, 0.3, 0.0, 1.0), (0.95, -0.1, -0.2, 0.0, 1.0),
              (0.3, -0.2, 0.8, 0.01, 1.0)]:
        ref = mp_reference(*p)
        check_exact(p, ref)
        check_rk4(p, ref["regime"])


def test_c_negative():
    for p in [(0.5, 0.01, -0.1, 0.0, 1.0), (0.3, 0.03, -0.5, 0.0, 1.0), (0.95, 0.1, -0.5, 0.0, 1.0),
              (0.6, 0.0, -1.0, 0.02, 1.2)]:
        ref = mp_reference(*p)
        check_exact(p, ref)
        check_rk4(p, ref["regime"])


def test_batch_of_hard_points_has_no_nan_without_a_code():
    """Every method at every hard point: outputs are NaN only where the regime says so."""
    pts = [(0.999999, 1e-5, 0.01, 0.0, 1.0), (_dsep(1e-8), 0.0, C_SEP, 0.0, 1.0),
           (_dsep(-1e-8), 0.0, C_SEP, 0.0, 1.0), (1e-3, 0.0, 0.01, 0.0, 1.0),
           (0.4, 0.01, 0.02, 1e-6, 1.0), (0.4999995, -0.05 / 8, 0.3 / 4, 0.0, 2.0)]
    for method in ("exact", "rk4", "ebm"):
        for D, sigma1, c, J, r in pts:
            res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method=method)
            if res.regime == "oscillation":
                assert math.isfinite(res.period) and res.period > 0 and math.isnan(res.s_kink)
                assert math.isfinite(res.kappa_min) and math.isfinite(res.kappa_max)
            elif res.regime == "kink":
                if method != "ebm":
                    assert math.isfinite(res.s_kink) and math.isnan(res.period)
            else:
                assert res.regime in ("separatrix", "equilibrium", "unresolved"), res


# ------------------------------------------------------------ exact trajectories at hard points
def _cn_dn_mp(s, D, c):
    """Duffing kappa(s) near the separatrix by mpmath's ellipfun (scipy's ellipj is not
    reliable for m within 1e-6 of 1)."""
    with mp.workdps(30):
        D_, c_ = mp.mpf(D), mp.mpf(c)
        if D_ * D_ > 4 * c_:
            W = mp.sqrt(-c_ + D_**2 / 2)
            m = D_**2 / (4 * (-c_ + D_**2 / 2))
            return np.array([float(D_ * mp.ellipfun("cn", W * x, m=m)) for x in s])
        W = mp.sqrt(D_**2 / 4)
        m = 2 * (-c_ + D_**2 / 2) / (D_**2 / 2)
        return np.array([float(D_ * mp.ellipfun("dn", W * x, m=m)) for x in s])


@pytest.mark.parametrize("delta", [1e-4, 1e-6, -1e-4, -1e-6])
def test_exact_trajectory_near_the_duffing_separatrix(delta):
    """The orbit lingers near the saddle at 0; a single global polynomial in theta cannot
    follow its narrow peak of ds/dtheta (the trajectory used to be off by O(D) there)."""
    D = _dsep(delta)
    T = duffing(D, C_SEP)["period"]
    s = np.linspace(0.0, 1.5 * T, 31)
    ds = kinkmap.trajectory(D, 0.0, c=C_SEP, s=s)
    ref = _cn_dn_mp(s, D, C_SEP)
    # budget: inside the well (delta < 0) the inner turning point sqrt(4 c delta) sits at the
    # saddle, where B(k) = (F(D) - F(k))/(D^2 - k^2) is flat (B' = k/4) and keeps only
    # ~eps c / (B' distance) of its digits; ~1e-8 D is what double precision leaves there
    assert_close(ds["kappa"].values, ref, atol=5e-8 * D, what=f"kappa(s), delta={delta}")
    if delta > 0:       # crossing orbits keep full digits since B(0) has no such cancellation
        assert_close(ds["kappa"].values, ref, atol=1e-10 * D, what=f"kappa(s), delta={delta}")


@pytest.mark.parametrize("p", [(1 - 1e-4, 1e-5, 0.01, 0.0, 1.0), (1 - 1e-4, -0.05, 0.01, 0.0, 1.0),
                               ((1 - 1e-4) / 2, 0.05 / 8, 0.01 / 4, 0.0, 2.0)])
def test_exact_trajectory_next_to_the_kink_limit(p):
    """r|D| = 1 - 1e-4: the cusp of F sits next to the start; trajectory vs DOP853."""
    D, sigma1, c, J, r = p
    ref = dop853_reference(*p, dense=True)
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r)
    assert res.regime == ref["regime"]
    s_hi = 0.5 * ref["period"] if ref["regime"] == "oscillation" else ref["sol"].t[-1]
    s = np.linspace(0.0, s_hi, 41)
    ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, s=s)
    k_ref, _ = ref["sol"].sol(s)
    assert_close(ds["kappa"].values, k_ref, rtol=1e-8, atol=1e-9 / r, what="kappa(s)")


def _split_path_case(case, kink_boundary):
    if case == "tiny D":                         # COSH about 0, then END
        return (1e-6, 1.0, 1.0, 0.0, 1.0)
    if case == "grazing the saddle":             # COSH/T2, SINH_DOWN, SINH_UP, END
        sigma1, c, J, r = kink_boundary["p"]
        return (kink_boundary["Dstar"] * (1 - 1e-6), sigma1, c, J, r)
    D, c = 0.9, 0.01                             # COSH about the saddle, then END
    return (D, _sigma1_equilibrium_at(D, c, 1.0) * (1 + 1e-6), c, 0.0, 1.0)


@pytest.mark.parametrize("case", ["tiny D", "grazing the saddle", "next to the saddle"])
def test_exact_kink_trajectory_on_split_paths(case, kink_boundary):
    """The kink trajectory inverts s(k) segment by segment of the split kink path: it
    ends at the orbit's s_kink and follows DOP853 (rtol 1e-12), whose own error near a
    saddle grows with the time spent there."""
    p = _split_path_case(case, kink_boundary)
    D, sigma1, c, J, r = p
    ref = dop853_reference(*p, dense=True)
    assert ref["regime"] == "kink"
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r)
    s = np.linspace(0.0, 0.999 * ref["sol"].t[-1], 41)
    ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, s=s)
    assert_close(ds.attrs["s_kink"], res.s_kink, rtol=1e-10, what="trajectory s_kink")
    tol = 1e-9 if case == "tiny D" else 1e-6
    assert_close(res.s_kink, ref["s_kink"], rtol=tol, what="s_kink vs DOP853")
    k_ref, _ = ref["sol"].sol(s)
    assert_close(ds["kappa"].values, k_ref, rtol=tol, atol=1e-3 * tol, what="kappa(s)")


def test_rel_error_is_honest_next_to_kink_boundaries():
    """Random points a relative 1e-11 .. 1e-2 either side of the kink boundary (traced by
    kinkmap.boundary), over c, J and r: the regime is mpmath's and the period or s_kink is
    within 10 rel_error of it (or 1e-12). Before the saddle and cusp maps, 11 of 40 such
    points were off by up to 5e-9 with rel_error 2e-16."""
    rng = np.random.default_rng(20261213)
    checked = 0
    while checked < 16:
        r = float(rng.choice([0.5, 1.0, 2.0]))
        c = rng.uniform(-0.5, 1.0)
        J = 0.0 if rng.random() < 0.6 else 10 ** rng.uniform(-4, -1)
        D = rng.uniform(0.02, 0.98) / r
        crit = float(kinkmap.boundary(np.array([D]), c=c, J=J, r=r,
                                      sigma1_range=(-5.0, 5.0)).sigma1_critical.values[0])
        if not math.isfinite(crit) or abs(crit) < 1e-3:
            continue
        sigma1 = crit * (1 + rng.choice([-1, 1]) * 10 ** rng.uniform(-11, -2))
        res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r)
        ref = mp_reference(D, sigma1, c, J, r, dps=50)
        assert res.regime == ref["regime"], (D, sigma1, c, J, r)
        actual = rel_err(value(res), ref_value(ref))
        assert actual <= max(1e-12, 10 * res.rel_error), ((D, sigma1, c, J, r), actual, res)
        assert actual <= 1e-6
        checked += 1


@pytest.mark.parametrize("p", [
    (0.7846938775510204, 0.041168313531292425, 0.05, 0.01, 1.0),
    (0.5346464646464646, 0.04787878787878787, -0.05, 0.0, 1.0),
    (0.7295918367346939, 0.05796280939953674, -0.05, 0.0, 1.0),
    (0.6237373737373737, 0.04090909090909091, 0.01, 0.0, 1.0),
])
def test_period_turning_next_to_a_maximum_of_F(p):
    """One-well orbits of the benchmark grid (sigma1 > 0, up to 1e-3 from the kink
    boundary) whose far turning point lies next to the maximum of F, but not so close
    that the saddle map takes over: F(D) - F(k) cancels digits there. The period is
    mpmath's to 1e-10 at the default rtol and within 10 rel_error of it (a midpoint rule
    was 1.2e-10..1.1e-9 off here)."""
    D, sigma1, c, J, r = p
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r)
    ref = mp_reference(D, sigma1, c, J, r, dps=50)
    assert res.regime == ref["regime"] == "oscillation", (p, res.regime, ref["regime"])
    actual = rel_err(res.period, ref["period"])
    assert actual <= 1e-10, (p, actual)
    assert actual <= max(1e-13, 10 * res.rel_error), (p, actual, res.rel_error)


# ------------------------------------------------------------ RK4 next to a degeneracy: rk4_status
# Where F(D) lies within RK4's tolerance of F at a maximum of F (a separatrix) or at the kink
# limit, RK4's energy error can carry the orbit across and its regime may be wrong; such
# points are flagged (rk4_status near_separatrix / near_kink_limit). Truths below come from
# closed forms (Duffing, sigma1 = 0: the separatrix D^2 = 4c through kappa = 0, and for
# 1/4 < c < 1/2 the turning point on r kappa = 1 at D^2 = 4c - 1, from
# F(D) - F(1) = (D^2 - 1)(D^2 + 1 - 4c)/8) and from the mpmath kink boundary D* above.
RK4_SETTINGS = [{}, {"rtol": 1e-6}, {"h": 0.05}, {"h": 0.01}]
C_CUSP = 0.3


def _duffing_cusp(delta):
    return math.sqrt(4 * C_CUSP - 1) * (1 + delta)


def _rk4(p, **options):
    D, sigma1, c, J, r = p
    return kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4", **options)


@pytest.mark.parametrize("side", [-1, 1])
def test_rk4_regime_1e_8_from_the_kink_boundary_is_flagged(kink_boundary, side):
    """D = D*(1 +- 1e-8) next to the sigma1 > 0 kink boundary (the path grazes the maximum
    z2 of F). The seed's step h = 0.05 called D*(1 + 1e-8), an oscillation, a kink, with no
    sign of doubt; the point is flagged now, by the default mode as well."""
    sigma1, c, J, r = kink_boundary["p"]
    p = (kink_boundary["Dstar"] * (1 + side * 1e-8), sigma1, c, J, r)
    for options in ({}, {"h": 0.05}):
        assert _rk4(p, **options).rk4_status == "near_separatrix", options


def test_rk4_one_well_or_crossing_1e_8_from_the_duffing_separatrix_is_flagged():
    """D = 2 sqrt(c) (1 - 1e-8): one well (closed form: dn, kappa_min > 0); at rtol 1e-6
    RK4 crossed zero. Flagged (the relative energy gap F(0) - F(D) is 1e-8 here)."""
    D = _dsep(-2e-8)                        # sqrt(4c (1 + delta)): D = 2 sqrt(c)(1 - 1e-8)
    assert duffing(D, C_SEP)["branch"] == "dn"
    for options in ({"rtol": 1e-6}, {"h": 0.05}):
        assert _rk4((D, 0.0, C_SEP, 0.0, 1.0), **options).rk4_status == "near_separatrix"


@pytest.mark.parametrize("side", [-1, 1])
def test_rk4_turning_point_1e_8_from_the_kink_limit_is_flagged(side):
    """D = sqrt(4c - 1)(1 +- 1e-8), c = 0.3: above, the orbit turns just short of kappa = 1
    (F(D) < F(1)); RK4 at rtol 1e-6 and at h = 0.05 reached the limit and called it a kink."""
    p = (_duffing_cusp(side * 1e-8), 0.0, C_CUSP, 0.0, 1.0)
    for options in ({"rtol": 1e-6}, {"h": 0.05}):
        assert _rk4(p, **options).rk4_status == "near_kink_limit", options


def test_rk4_far_from_degeneracies_is_clear(kink_boundary):
    """10 % from each degeneracy above, and the seed's Figure 1 point: clear."""
    sigma1, c, J, r = kink_boundary["p"]
    points = [(0.8, 1e-5, 0.01, 0.0, 1.0)]
    for side in (-1, 1):
        points += [(kink_boundary["Dstar"] * (1 + side * 0.1), sigma1, c, J, r),
                   (_dsep(side * 0.2), 0.0, C_SEP, 0.0, 1.0),
                   (_duffing_cusp(side * 0.1), 0.0, C_CUSP, 0.0, 1.0)]
    for p in points:
        for options in RK4_SETTINGS:
            assert _rk4(p, **options).rk4_status == "clear", (p, options)


def test_rk4_regime_is_never_wrong_without_a_flag(kink_boundary):
    """1e-2 .. 1e-12 from the three degeneracies, both sides, four RK4 settings: wherever
    RK4's regime (or whether the orbit crosses zero) differs from the truth, it is flagged.
    RK4 does get some of these wrong (the test has something to catch)."""
    sigma1, c, J, r = kink_boundary["p"]
    wrong = flagged = total = 0
    for k in range(2, 13):
        for side in (-1, 1):
            d = side * 10.0 ** -k
            cases = [  # (point, regime, crosses zero)
                ((kink_boundary["Dstar"] * (1 + d), sigma1, c, J, r),
                 "oscillation" if d > 0 else "kink", False),
                ((2 * math.sqrt(C_SEP) * (1 + d), 0.0, C_SEP, 0.0, 1.0), "oscillation", d > 0),
                ((_duffing_cusp(d), 0.0, C_CUSP, 0.0, 1.0),
                 "oscillation" if d > 0 else "kink", False)]
            for p, regime, crosses in cases:
                for options in RK4_SETTINGS:
                    res = _rk4(p, **options)
                    total += 1
                    flagged += res.rk4_status != "clear"
                    if res.regime == "unresolved":
                        continue              # honest already
                    bad = res.regime != regime or (
                        regime == "oscillation" and (res.kappa_min < 0) != crosses)
                    wrong += bad
                    assert not bad or res.rk4_status != "clear", (p, options, res)
    assert wrong >= 10 and flagged < total, (wrong, flagged, total)
