"""exact against scipy's DOP853 (rtol 1e-12) on hypothesis-generated points in every regime.

DOP853 integrates Eq. 9 (f written in _helpers from docs/model.md) from rest at D with events
kappa' = 0 (turning point: period = 2 s_turn) and r|kappa| = 1 - 1e-8 (kink: s_kink adds
the last (1/r - |kappa|)/|kappa'|, whose error is O(1e-8^1.5) relative).

Points DOP853 cannot resolve are filtered out, on DOP853's own output:
* no event before s_max (near a separatrix, the period diverges logarithmically);
* a turning point within 1e-4 of the kink limit, or a kink reached at a speed below
  0.02 / r^2 (the cusp of F at r|kappa| = 1: there the kink event at 1 - 1e-8 cannot
  tell a turn at 1 - 1e-12 from a kink);
* |f(D)| tiny (an equilibrium).
Parameters are drawn in the scale-free combinations sigma1 r^3, c r^2, J r^3, r D
(Eq. 9 is invariant under kappa -> kappa / r, s -> r s with those), so every r sees the
same variety of orbits.
"""

import math

import numpy as np
from hypothesis import HealthCheck, assume, event, example, given, settings, strategies as st

import kinkmap
from _helpers import assert_close, dop853_reference, f_np, f_scalar, mp_reference, scaled_error

RTOL = 1e-9          # measured: exact vs DOP853 <= 2e-11 on 300 random points (DOP853-limited)
S_MAX = 150.0        # in units of r


def point(sig=(-0.08, 0.08), c=(-0.5, 0.5), J=None, r=None):
    r_st = st.just(1.0) | st.floats(0.5, 2.0) if r is None else st.just(r)
    J_st = st.just(0.0) | st.floats(1e-4, 0.05) if J is None else J
    return st.tuples(
        st.floats(0.02, 0.98),                 # r |D|
        st.sampled_from([1.0, -1.0]),
        st.floats(*sig),                       # sigma1 r^3
        st.floats(*c),                         # c r^2
        J_st,                                  # J r^3
        r_st,
    ).map(lambda t: (t[1] * t[0] / t[5], t[2] / t[5] ** 3, t[3] / t[5] ** 2, t[4] / t[5] ** 3, t[5]))


SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])


def check_against_dop853(p):
    D, sigma1, c, J, r = p
    a = abs(D)
    scale = abs(c * a) + a**3 / 2 + abs(2 * math.pi * sigma1 * r * a) + J * J / a**3
    assume(abs(f_scalar(D, sigma1, c, J, r)) > 1e-6 * scale)
    ref = dop853_reference(D, sigma1, c, J, r, s_max=S_MAX * r, dense=True)
    assume(ref["regime"] != "none")
    if ref["regime"] == "oscillation":
        assume(r * abs(ref["kappa_turn"]) < 1 - 1e-4)
    else:
        assume(ref["speed_at_limit"] > 0.02 / r**2)
    event(f"{ref['regime']}{', J>0' if J else ''}{', r!=1' if r != 1 else ''}"
          f"{', sigma1<0' if sigma1 < 0 else ''}{', c<0' if c < 0 else ''}")

    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="exact")
    assert res.regime == ref["regime"], (p, res, ref["regime"])
    lim = 1.0 / r
    if ref["regime"] == "oscillation":
        assert_close(res.period, ref["period"], rtol=RTOL, what="period")
        if abs(res.kappa_max - D) > abs(res.kappa_min - D):
            far = res.kappa_max
        else:
            far = res.kappa_min
        assert_close(far, ref["kappa_turn"], rtol=RTOL, atol=1e-10 * lim, what="far turning point")
        assert D in (res.kappa_min, res.kappa_max)
        s_hi = 0.5 * ref["period"]
    else:
        if scaled_error(res.s_kink, ref["s_kink"], RTOL, 0.0) > 1.0:
            # DOP853 stops 1e-8 short of the limit and extrapolates linearly; where F's cusp
            # decelerates the orbit there (sigma1 < 0, slow arrival) that costs it ~1e-9.
            # Settle such points with the arbitrary-precision reference, at a tighter rtol.
            mp_ref = mp_reference(D, sigma1, c, J, r)
            assert mp_ref["regime"] == "kink", (p, mp_ref)
            assert_close(res.s_kink, float(mp_ref["s_kink"]), rtol=1e-10, what="s_kink vs mpmath")
        assert (res.kappa_max if D > 0 else -res.kappa_min) == lim
        s_hi = ref["sol"].t[-1]
    # trajectory values on the stretch DOP853 integrated
    s = np.linspace(0.0, s_hi, 9)
    ds = kinkmap.trajectory(D, sigma1, c=c, J=J, r=r, method="exact", s=s)
    k_ref, p_ref = ref["sol"].sol(s)
    assert_close(ds["kappa"].values, k_ref, rtol=RTOL, atol=1e-9 * lim, what="kappa(s)")
    # kappa' comes from the energy, sqrt(2 (F(D) - F(kappa))): an error e in kappa shows as
    # ~e |f| / |kappa'| in kappa', which near a turning point is at most sqrt(2 |f| e)
    e_k = RTOL * np.abs(k_ref) + 1e-9 * lim
    f_ref = np.abs(f_np(k_ref, sigma1, c, J, r))
    p_tol = np.minimum(np.sqrt(2 * f_ref * e_k), f_ref * e_k / np.maximum(np.abs(p_ref), 1e-300))
    assert_close(ds["dkappa"].values, p_ref, rtol=1e-8, atol=p_tol + 1e-12 * lim**2,
                 what="kappa'(s)")


@settings(max_examples=40, **SETTINGS)
@given(point())
def test_exact_vs_dop853_everywhere(p):
    check_against_dop853(p)


@settings(max_examples=15, **SETTINGS)
@given(point(sig=(0.005, 0.12), J=st.just(0.0)))
def test_exact_vs_dop853_kinks_and_near_misses(p):
    check_against_dop853(p)


@settings(max_examples=15, **SETTINGS)
@given(point(sig=(-0.1, 0.0), c=(-0.2, 0.8)))
@example((0.03125, -0.07715984543808072, -0.07421875, 0.03125, 1.0))  # DOP853 1.1e-9 off
def test_exact_vs_dop853_sigma_negative(p):
    check_against_dop853(p)


@settings(max_examples=15, **SETTINGS)
@given(point(J=st.floats(1e-4, 0.08), r=None))
def test_exact_vs_dop853_J_positive(p):
    check_against_dop853(p)
