"""RK4, both modes: convergence orders fitted from several step sizes or tolerances,
energy drift, regimes, the kink limit.

The fixed-step mode (``h > 0``, the seed's method) is fitted against h; the controlled mode
(``h = 0``, the default: step doubling in the Sundman time) against rtol and against its
number of steps. References are the Duffing closed forms, mpmath quadrature and scipy's
DOP853, never RK4 or the exact method itself.
"""

import math

import numpy as np
import pytest
import xarray as xr

import kinkmap
from scipy.stats import linregress

from kinkmap._kernels import _rk4
from _helpers import (
    assert_close, dop853_reference, dop853_trajectory, duffing, duffing_kappa, mp_reference, rel_err,
)

HS = np.array([0.1, 0.05, 0.025, 0.0125])


def fitted_order(hs, errs):
    """Slope of log(err) against log(h) by least squares."""
    errs = np.asarray(errs, dtype=float)
    assert np.all(errs > 0) and np.all(np.isfinite(errs)), errs
    return float(np.polyfit(np.log(hs), np.log(errs), 1)[0])


ORDER_CASES = [  # (D, sigma1, c, J, r)
    (0.8, 0.0, 0.01, 0.0, 1.0),       # Duffing cn
    (0.8, 1e-5, 0.01, 0.0, 1.0),      # seed Figure 1
    (0.15, 0.0, 0.01, 0.0, 1.0),      # Duffing dn (one well)
    (0.5, 0.01, 0.1, 0.01, 1.0),      # J > 0
    (0.4, -0.02, 0.1, 0.0, 2.0),      # sigma1 < 0, r = 2
]


@pytest.mark.parametrize("p", ORDER_CASES)
def test_rk4_period_converges_at_fourth_order(p):
    D, sigma1, c, J, r = p
    ref = float(mp_reference(*p)["period"])
    periods = [kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4", h=h).period for h in HS]
    errs = [rel_err(T, ref) for T in periods]
    order = fitted_order(HS, errs)
    assert 3.7 <= order <= 4.3, (order, errs)
    # and the step size the seed's Figure 1 comparison uses is accurate at the h^4 level
    assert errs[1] < 1e-6


@pytest.mark.parametrize("D,c", [(0.8, 0.01), (0.5, -0.2), (0.16, 0.01), (-0.1, 0.01)])
def test_rk4_turning_points_and_trajectory_end_values_converge_at_fourth_order(D, c):
    d = duffing(D, c)
    s_end = 40.0                                   # a multiple of every h
    k_ref, p_ref = duffing_kappa(s_end, D, c)
    ek, ep, eturn = [], [], []
    for h in HS:
        s = np.arange(int(round(s_end / h)) + 1) * h
        ds = kinkmap.trajectory(D, 0.0, c=c, method="rk4", h=h, s=s)
        ek.append(abs(ds["kappa"].values[-1] - k_ref))
        ep.append(abs(ds["dkappa"].values[-1] - p_ref))
        res = kinkmap.orbit(D, 0.0, c=c, method="rk4", h=h)
        far = res.kappa_min if abs(res.kappa_max - D) < abs(res.kappa_min - D) else res.kappa_max
        far_ref = d["kappa_min"] if far == res.kappa_min else d["kappa_max"]
        eturn.append(abs(far - far_ref))
        # the start is a turning point, kept exactly
        assert D in (res.kappa_min, res.kappa_max)
    for name, e in (("kappa(s_end)", ek), ("kappa'(s_end)", ep)):
        order = fitted_order(HS, e)
        assert 3.7 <= order <= 4.3, (name, order, e)
    # the far turning point comes from the Hermite interpolant at the located kappa' = 0; its
    # error is O(h^4) with a factor that depends on where in the step the turn falls, too
    # irregular for a fitted slope: ask for better than third order over the 8x range of h
    assert eturn[-1] <= max(eturn[0] / 8**3, 1e-14), eturn


def test_rk4_trajectory_end_values_general_point_vs_dop853():
    """sigma1 != 0, J > 0, r != 1: RK4 end values against DOP853 at rtol 1e-13."""
    D, sigma1, c, J, r = -0.35, 0.02, 0.08, 0.02, 0.8
    s_end = 30.0
    k_ref, p_ref = dop853_trajectory(D, sigma1, c, J, r, [s_end])[:, 0]
    ek, ep = [], []
    for h in HS:
        s = np.arange(int(round(s_end / h)) + 1) * h
        ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method="rk4", h=h, s=s)
        ek.append(abs(ds["kappa"].values[-1] - k_ref))
        ep.append(abs(ds["dkappa"].values[-1] - p_ref))
    assert ek[-1] > 1e-11 and ep[-1] > 1e-11          # still well above DOP853's own error
    for e in (ek, ep):
        order = fitted_order(HS, e)
        assert 3.7 <= order <= 4.3, (order, e)


@pytest.mark.parametrize("p", [(0.8, 1e-5, 0.01, 0.0, 1.0), (0.4, -0.02, 0.1, 0.0, 2.0),
                               (0.3, 0.0, 0.01, 0.0, 1.0)])
def test_rk4_energy_error_shrinks_as_h4(p):
    """kappa'^2/2 + F(kappa) - F(D) at samples on the step grid (multiples of h).

    Within a period the energy error oscillates at O(h^4) (fitted over half a period, where
    the drift below has not built up); over many periods RK4's secular energy drift on a
    periodic orbit, O(h^5) per unit length, takes over, so the fitted order over ten
    periods lies between 4 and 5 (measured 4.6..4.9).
    """
    D, sigma1, c, J, r = p
    T = float(mp_reference(*p)["period"])
    F0 = kinkmap.potential(D, sigma1, c=c, J=J, r=r)
    for span, lo, hi in ((T / 2, 3.7, 4.3), (10 * T, 3.7, 5.3)):
        errs = []
        for h in HS:
            s = np.arange(int(span / h) + 1) * h
            ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method="rk4", h=h, s=s)
            k, dk = ds["kappa"].values, ds["dkappa"].values
            E = dk**2 / 2 + kinkmap.potential(k, sigma1, c=c, J=J, r=r) - F0
            errs.append(np.max(np.abs(E)))
        order = fitted_order(HS, errs)
        assert lo <= order <= hi, (span, order, errs)


def test_rk4_trajectory_matches_closed_form_at_small_h():
    D, c = 0.8, 0.01
    T = duffing(D, c)["period"]
    s = np.linspace(0.0, 2 * T, 301)
    k, p = duffing_kappa(s, D, c)
    errs = []
    for h in (0.02, 0.01):
        ds = kinkmap.trajectory(D, 0.0, c=c, method="rk4", h=h, s=s)   # Hermite between steps
        errs.append(np.max(np.abs(ds["kappa"].values - k)))
        assert_close(ds["dkappa"].values, p, atol=1e-7, what=f"kappa' at h={h}")
    assert errs[1] < 1e-8
    # the dense output keeps the order: halving h cuts the error ~16x (between 10x and 24x)
    assert 10 < errs[0] / errs[1] < 24, errs


@pytest.mark.parametrize("p", [(0.5, 0.05, 0.01, 0.0, 1.0), (0.9, 0.05, 0.01, 0.0, 1.0),
                               (0.3, 0.01, 0.1, 0.01, 2.0)])
def test_rk4_kink_arclength_converges(p):
    """Near r|kappa| = 1 the force diverges like 1/sqrt(1 - r|kappa|): fixed-step RK4 loses
    its order there (observed ~1-1.5), so only convergence and a modest accuracy are asked."""
    D, sigma1, c, J, r = p
    ref = float(mp_reference(*p)["s_kink"])
    errs = []
    for h in (0.2, 0.05, 0.0125):
        res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4", h=h)
        assert res.regime == "kink" and res.kappa_max == 1.0 / r
        assert math.isnan(res.period)
        errs.append(rel_err(res.s_kink, ref))
    assert errs[-1] < 1e-5 and errs[-1] < errs[0], errs
    s = np.linspace(0.0, 1.2 * ref, 121)
    ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method="rk4", h=0.0125, s=s)
    assert ds.attrs["regime"] == "kink"
    assert_close(ds.attrs["s_kink"], ref, rtol=1e-5, what="trajectory s_kink")
    k = ds["kappa"].values
    assert np.all(np.isnan(k[s > ref * (1 + 1e-5)])) and np.all(np.isfinite(k[s < ref * 0.999]))
    assert np.all(np.abs(k[np.isfinite(k)]) < 1.0 / r)


def test_rk4_regime_unresolved_within_budget():
    # the fixed step integrates to the first turning point, half a period ~ 6.7
    res = kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", h=0.05, s_max=5.0)
    assert res.regime == "unresolved"
    assert math.isnan(res.period) and math.isnan(res.kappa_min) and math.isnan(res.kappa_max)
    ok = kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", h=0.05, s_max=7.0)
    assert ok.regime == "oscillation"


def test_rk4_agrees_with_dop853_on_regime_and_values_at_h_0_05():
    for p in [(0.5, 0.05, 0.01, 0.0, 1.0), (0.7, -0.05, 0.3, 0.0, 1.0), (0.3, 0.04, 0.0, 0.0, 1.0),
              (0.2, -0.01, -0.05, 0.003, 1.5)]:
        ref = dop853_reference(*p)
        res = kinkmap.orbit(p[0], p[1], c=p[2], J=p[3], r=p[4], method="rk4", h=0.05)
        assert res.regime == ref["regime"], p
        if ref["regime"] == "oscillation":
            assert_close(res.period, ref["period"], rtol=1e-5, what="rk4 period at h=0.05")
        else:
            assert_close(res.s_kink, ref["s_kink"], rtol=1e-4, what="rk4 s_kink at h=0.05")


# ------------------------------------------------------------------ the controlled mode
RTOLS = np.array([1e-6, 1e-7, 1e-8, 1e-9, 1e-10])   # 1e-11 reaches rounding (~1e-15)


def fitted_slope(x, errs):
    """Least-squares slope of log(err) against log(x) (scipy.stats.linregress)."""
    errs = np.asarray(errs, dtype=float)
    assert np.all(errs > 0) and np.all(np.isfinite(errs)), errs
    return float(linregress(np.log(x), np.log(errs)).slope)


def controlled(p, rtol):
    """(regime, period, s_kink, double steps) of the controlled kernel at one point."""
    arr = [np.array([v]) for v in p]
    reg = np.empty(1, np.int8)
    om, sk, kmin, kmax, steps = (np.empty(1) for _ in range(5))
    _rk4.rk4c_batch_serial(*arr, rtol, 2000.0, reg, om, sk, kmin, kmax, steps)
    return int(reg[0]), 2 * math.pi / om[0], sk[0], steps[0]


def test_controlled_is_the_default_and_h_selects_the_seeds_fixed_step():
    rk4 = kinkmap.METHODS["rk4"]
    assert rk4.defaults["h"] == 0.0 and rk4.defaults["rtol"] == 1e-9
    D, sigma1, c = 0.8, 1e-5, 0.01                     # the seed's Figure 1
    ref = float(mp_reference(D, sigma1, c)["period"])
    default = kinkmap.orbit(D, sigma1, c=c, method="rk4")
    fixed = kinkmap.orbit(D, sigma1, c=c, method="rk4", h=0.05)
    assert default.options == {"h": 0.0, "rtol": 1e-9, "s_max": 2000.0}
    assert rel_err(default.period, ref) < 1e-10
    assert 1e-9 < rel_err(fixed.period, ref) < 1e-6        # h^4: the seed's accuracy
    # with a fixed step rtol is ignored (a shared --rtol of exact and rk4 keeps h's meaning)
    assert kinkmap.orbit(D, sigma1, c=c, method="rk4", h=0.05, rtol=1e-6).period == fixed.period
    # the options a result carries select the same mode again
    again = kinkmap.orbit(D, sigma1, c=c, method="rk4", **default.options)
    assert again.period == default.period and again.options == default.options
    with pytest.raises(ValueError, match=r"h must be 0 \(controlled steps\) or lie in"):
        kinkmap.orbit(D, sigma1, c=c, method="rk4", h=1e-7)


@pytest.mark.parametrize("p", ORDER_CASES)
def test_controlled_period_error_is_proportional_to_rtol(p):
    """Tolerance proportionality: the global error ~ rtol (slope 1 in log-log), the error
    ~ N^-q in the number N of double steps with q about 5 (each step carries RK4's local
    error O(h^5), and the Richardson combination of the doubled step is continued)."""
    D, sigma1, c, J, r = p
    ref = float(mp_reference(*p)["period"])
    errs, steps = [], []
    for rtol in RTOLS:
        code, T, _, n = controlled(p, rtol)
        assert code == 0
        errs.append(rel_err(T, ref))
        steps.append(n)
    slope = fitted_slope(RTOLS, errs)
    assert 0.7 <= slope <= 1.3, (slope, errs)
    q = -fitted_slope(steps, errs)
    assert 4.0 <= q <= 6.0, (q, errs, steps)
    assert errs[3] < 1e-9          # rtol 1e-9, the default


KINK_CASES = [(0.5, 0.05, 0.01, 0.0, 1.0), (0.9, 0.05, 0.01, 0.0, 1.0),
              (0.3, 0.01, 0.1, 0.01, 2.0), (-0.6, 0.08, 0.01, 0.0, 1.0)]


@pytest.mark.parametrize("p", KINK_CASES)
def test_controlled_kink_arclength_converges_at_full_order(p):
    """In the Sundman variables the traction's cusp at r|kappa| = 1 is smooth: s_kink keeps
    the order the fixed step loses there (1-1.5, test_rk4_kink_arclength_converges)."""
    D, sigma1, c, J, r = p
    ref = float(mp_reference(*p)["s_kink"])
    errs, steps = [], []
    for rtol in RTOLS:
        code, _, sk, n = controlled(p, rtol)
        assert code == 1
        errs.append(rel_err(sk, ref))
        steps.append(n)
    assert 0.8 <= fitted_slope(RTOLS, errs) <= 1.3, errs
    q = -fitted_slope(steps, errs)
    assert q >= 4.0, (q, errs, steps)
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4")
    assert res.regime == "kink" and rel_err(res.s_kink, ref) < 1e-9
    assert (res.kappa_max if D > 0 else -res.kappa_min) == 1.0 / r
    s = np.linspace(0.0, 1.2 * ref, 121)
    ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method="rk4", s=s)
    assert ds.attrs["regime"] == "kink" and rel_err(ds.attrs["s_kink"], ref) < 1e-9
    k = ds["kappa"].values
    assert np.all(np.isnan(k[s > ref * (1 + 1e-9)])) and np.all(np.isfinite(k[s < ref]))
    assert np.all(np.abs(k[np.isfinite(k)]) <= 1.0 / r)


@pytest.mark.parametrize("p", [
    (1 - 1e-3, 1e-5, 0.01, 0.0, 1.0),        # D next to the kink limit, oscillation
    (1 - 1e-6, 1e-5, 0.01, 0.0, 1.0),
    (1 - 1e-3, 0.05, 0.01, 0.0, 1.0),        # ... and a kink
    ((1 - 1e-3) / 2, 0.01, 0.01, 0.0, 2.0),
    (1e-3, 0.01, -0.05, 0.0, 1.0),           # small curvature
    (1e-3, 1e-5, 0.01, 0.0, 1.0),
    (0.3, 1e-3, -0.05, 8e-5, 1.0),           # kappa_min ~ 1e-3 at the J wall
    (0.02, 0.01, 0.05, 0.01, 1.0),           # start next to the wall
    (0.8, 0.08, 0.05, 0.01, 1.0),
    (1.5, 0.05, 0.01, 0.0, 0.5),
    (0.5, -1.0, 0.01, 0.0, 1.0),
    (0.9, 0.1, -1.0, 0.0, 1.0),
])
def test_controlled_default_on_hard_cases(p):
    """The named hard cases that are not within 1e-6 of a degeneracy (benchmarks/hard_cases.py):
    the right regime and a relative error <= 1e-8, against mpmath."""
    D, sigma1, c, J, r = p
    ref = mp_reference(*p)
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4")
    assert res.regime == ref["regime"], (p, res)
    if res.regime == "oscillation":
        assert rel_err(res.period, float(ref["period"])) <= 1e-8, p
        assert_close([res.kappa_min, res.kappa_max],
                     [float(ref["kappa_min"]), float(ref["kappa_max"])], rtol=1e-8, atol=1e-12,
                     what="turning points")
    else:
        assert rel_err(res.s_kink, float(ref["s_kink"])) <= 1e-8, p


def test_controlled_trajectory_matches_closed_form():
    D, c = 0.8, 0.01
    T = duffing(D, c)["period"]
    s = np.linspace(0.0, 3 * T, 401)
    k, p = duffing_kappa(s, D, c)
    errs = []
    for rtol in (1e-8, 1e-10):
        ds = kinkmap.trajectory(D, 0.0, c=c, method="rk4", rtol=rtol, s=s)
        errs.append(max(np.max(np.abs(ds["kappa"].values - k)),
                        np.max(np.abs(ds["dkappa"].values - p))))
    assert errs[1] < 1e-8 and errs[1] < errs[0] / 20, errs


def test_controlled_serial_and_parallel_kernels_agree_bitwise():
    rng = np.random.default_rng(13)
    n = 3000
    D = rng.uniform(-0.95, 0.95, n)
    sigma1 = rng.uniform(-0.05, 0.1, n)
    c = rng.uniform(-0.2, 0.2, n)
    outs = []
    for kernel in (_rk4.rk4c_batch, _rk4.rk4c_batch_serial):
        reg = np.empty(n, np.int8)
        arrs = [np.empty(n) for _ in range(5)]
        kernel(D, sigma1, c, np.zeros(1), np.ones(1), 1e-9, 2000.0, reg, *arrs)
        outs.append(np.concatenate([reg.astype(float)] + arrs))
    assert outs[0].tobytes() == outs[1].tobytes()


def test_controlled_unresolved_only_past_the_budget():
    # a crossing orbit (J = 0) is integrated to kappa = 0, a quarter period ~ 3.36
    res = kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", s_max=3.0)
    assert res.regime == "unresolved" and math.isnan(res.period)
    assert kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", s_max=3.5).regime == "oscillation"
    # a one-well orbit to its far turning point, half a period ~ 7.5
    res = kinkmap.orbit(0.3, 0.0, c=0.1, method="rk4", s_max=7.0)
    assert res.regime == "unresolved" and math.isnan(res.period)
    assert kinkmap.orbit(0.3, 0.0, c=0.1, method="rk4", s_max=8.0).regime == "oscillation"


@pytest.mark.parametrize("p", [
    # next to the kink boundary with D near 1/r: the orbit leaves rest next to a maximum of
    # F and, by symmetry, arrives at -D next to its mirror image; omega's condition number
    # |d ln omega / d ln D| is ~5,400 there (the grid points of benchmarks/_common that
    # missed 1e-8 by up to 2.4e-4 when the period was twice the arclength to -D)
    (0.95, 0.032685109316516685, -0.05, 0.0, 1.0),
    (0.95, 0.028772677278628127, 0.01, 0.0, 1.0),
    (1.9, 0.23409385026702725, 0.01, 0.0, 0.5),
    # just outside a separatrix through the maximum of F at 0: a slow passage over 0
    (0.7900617409477573, 0.01294117647058823, 0.1, 0.0, 1.0),
])
def test_controlled_crossing_orbits_next_to_saddles(p):
    """A crossing orbit (J = 0) is symmetric about kappa = 0, so its period is four times
    the arclength to the crossing: the slow arrival next to a saddle, where the energy
    error of any step would move the turning point by ~1/f there, is never integrated."""
    D, sigma1, c, J, r = p
    ref = mp_reference(*p, dps=40)
    assert ref["regime"] == "oscillation" and float(ref["kappa_min"]) == -D
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="rk4")
    assert res.regime == "oscillation"
    assert rel_err(res.period, float(ref["period"])) <= 1e-8, (p, res.period)
    assert (res.kappa_min, res.kappa_max) == (-D, D)


# ------------------------------------------------------------ rk4_status
RK4_STATUS = "clear near_separatrix near_kink_limit invalid"


def test_rk4_status_is_a_default_output_and_an_orbit_field():
    """A flag table of its own in every rk4 sweep (also in a file), and a field of
    OrbitResult; the other methods have none. A point outside the domain is ``invalid``."""
    ds = kinkmap.sweep(D=[0.3, 0.8, 1.2], sigma1=[1e-5, 0.02], c=0.01, method=["rk4", "exact"])
    st = ds["rk4_status_rk4"]
    assert st.dtype == np.int8 and st.attrs["flag_meanings"] == RK4_STATUS
    np.testing.assert_array_equal(st.attrs["flag_values"], np.arange(4))
    names = kinkmap.regime_names(st).values
    assert set(names[:, 2]) == {"invalid"} and set(names[:, :2].ravel()) == {"clear"}
    assert "rk4_status_exact" not in ds and "rk4_status" not in kinkmap.METHODS["exact"].outputs
    assert kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4").rk4_status == "clear"
    assert kinkmap.orbit(0.8, 1e-5, c=0.01, method="exact").rk4_status is None


def test_rk4_status_changes_no_number():
    """Asking for the status leaves every other rk4 output bitwise as it was."""
    grid = dict(D=np.linspace(0.05, 0.95, 7), sigma1=[-0.01, 1e-5, 0.03], c=[0.0, 0.0625],
                method="rk4")
    for options in ({}, {"h": 0.05}):
        full = kinkmap.sweep(**grid, **options)
        assert "rk4_status" in full
        bare = kinkmap.sweep(**grid, **options, outputs=[o for o in full.data_vars
                                                         if o != "rk4_status"])
        xr.testing.assert_identical(full.drop_vars("rk4_status"), bare)


def _duffing_sep(eps, r=1.0, c=0.01):
    """D = 2 sqrt(c)(1 + eps), sigma1 = 0, J = 0, scaled by r (D/r, c/r^2): next to the
    separatrix through kappa = 0. Its relative energy gap there is |delta|/(2 + delta),
    delta = (1 + eps)^2 - 1 (B(0) = F(D)/D^2 = -c/2 + D^2/8 = c delta/2 against the terms
    c/2 + D^2/8 = c (2 + delta)/2): 1e-8 for eps = -1e-8."""
    return (2 * math.sqrt(c) * (1 + eps) / r, 0.0, c / r**2, 0.0, r)


@pytest.mark.parametrize("options, flagged", [
    ({"rtol": 1e-7}, True), ({"rtol": 1e-9}, False), ({"rtol": 1e-12}, False),
    ({"h": 0.01}, True), ({"h": 0.001}, False)])
def test_rk4_status_tolerance_follows_rtol_and_h(options, flagged):
    """1e-8 (relative energy, closed form) from the Duffing separatrix: flagged where RK4's
    tolerance is larger, rtol or 10 (h/r)^4 (1e-7 at h = 0.01, 1e-11 at 0.001); the same
    at r = 2 with the problem and h scaled by r (the status is scale-free)."""
    for r in (1.0, 2.0):
        D, sigma1, c, J, rr = _duffing_sep(-1e-8, r)
        opts = {k: v * r if k == "h" else v for k, v in options.items()}
        res = kinkmap.orbit(D, sigma1, c=c, J=J, r=rr, method="rk4", **opts)
        assert (res.rk4_status == "near_separatrix") == flagged, (r, opts, res.rk4_status)


def test_rk4_fixed_step_trajectory_beyond_the_step_bound_is_refused():
    """A fixed-step trajectory to s = 1e9 at h = 0.05 would take 2e10 steps (hours): refused
    at once, like a sweep whose s_max/h exceeds 1e9."""
    with pytest.raises(ValueError, match=r"rk4: a trajectory to s = 1e\+09 with the fixed "
                                         r"step h = 0.05 takes 2e\+10 steps, beyond the bound"):
        kinkmap.trajectory(0.8, 1e-5, c=0.01, method="rk4", h=0.05, s=[0.0, 1e9])
    ds = kinkmap.trajectory(0.8, 1e-5, c=0.01, method="rk4", h=0.05, s=[0.0, 100.0])
    assert np.all(np.isfinite(ds.kappa.values))
