"""The energy balance method (Eq. 11) and the seed's Figure 1 point, EBM/RK4/exact side by side.

Eq. 11 is written out here by hand with math.log; the truth comes from mpmath (period)
and DOP853 (kappa(s)). EBM's error is whatever Eq. 11 makes it: the test derives that
error independently and checks kinkmap reproduces it, rather than bounding it by fiat.
"""

import math

import numpy as np
import pytest

import kinkmap
from _helpers import assert_close, dop853_trajectory, mp_reference

FIG1 = dict(D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0)


def eq11_omega_sq(D, sigma1, c, J, r, consistent=True):
    """omega^2 of the seed's Eq. 11; ``consistent`` divides the traction by r (docs/model.md)."""
    factor = 2 * math.pi * sigma1 / (r if consistent else 1.0)
    log_term = math.log((1 + math.sqrt(1 - r * r * D * D)) / (1 + math.sqrt(1 - r * r * D * D / 2)))
    bracket = -J * J / (2 * D * D) - c * D * D / 4 + 3 * D**4 / 32 + factor * log_term
    return 4 / (D * D) * bracket


@pytest.fixture(scope="module")
def fig1_truth():
    ref = mp_reference(FIG1["D"], FIG1["sigma1"], FIG1["c"], FIG1["J"], FIG1["r"])
    assert ref["regime"] == "oscillation" and ref["crossing"]
    return ref


def test_figure1_ebm_omega_is_eq11(fig1_truth):
    res = kinkmap.orbit(0.8, 1e-5, c=0.01, method="ebm")
    w_hand = math.sqrt(eq11_omega_sq(**FIG1))
    assert_close(res.omega, w_hand, rtol=1e-14, what="EBM omega vs Eq. 11 by hand")
    assert_close(res.period, 2 * math.pi / w_hand, rtol=1e-14, what="EBM period")
    assert res.regime == "oscillation" and res.ebm_status == "valid" and res.ebm_valid
    assert (res.kappa_min, res.kappa_max) == (-0.8, 0.8)


def test_figure1_exact_vs_mpmath(fig1_truth):
    res = kinkmap.orbit(0.8, 1e-5, c=0.01, method="exact")
    assert_close(res.period, float(fig1_truth["period"]), rtol=1e-11, what="exact period")
    assert_close(res.omega, 2 * math.pi / float(fig1_truth["period"]), rtol=1e-11, what="omega")


def test_figure1_side_by_side(fig1_truth):
    """EBM, RK4 (the seed's comparison, default h = 0.05) and exact, against the truth."""
    T = float(fig1_truth["period"])
    w_true = 2 * math.pi / T
    w_hand = math.sqrt(eq11_omega_sq(**FIG1))
    ebm_err_derived = w_hand / w_true - 1            # Eq. 11 by hand against mpmath
    assert 0.01 < abs(ebm_err_derived) < 0.05        # a visible error, as in the seed's figure

    ebm = kinkmap.orbit(0.8, 1e-5, c=0.01, method="ebm")
    rk4 = kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4")
    ex = kinkmap.orbit(0.8, 1e-5, c=0.01, method="exact")
    assert ebm.regime == rk4.regime == ex.regime == "oscillation"
    assert_close(ebm.omega / w_true - 1, ebm_err_derived, atol=1e-12, what="EBM relative error")
    assert_close(ebm.omega / ex.omega - 1, ebm_err_derived, atol=1e-11, what="EBM vs exact")
    assert abs(rk4.omega / w_true - 1) < 1e-6       # RK4 at h = 0.05: O(h^4), see test_rk4
    assert abs(rk4.omega / w_true - 1) < abs(ebm_err_derived) / 1e4

    s = np.linspace(0.0, 2 * T, 401)
    k_true, p_true = dop853_trajectory(0.8, 1e-5, 0.01, 0.0, 1.0, s)
    t_ex = kinkmap.trajectory(0.8, 1e-5, c=0.01, method="exact", s=s)
    t_rk = kinkmap.trajectory(0.8, 1e-5, c=0.01, method="rk4", s=s)
    t_eb = kinkmap.trajectory(0.8, 1e-5, c=0.01, method="ebm", s=s)
    assert_close(t_ex["kappa"].values, k_true, atol=1e-9, what="exact kappa(s)")
    assert_close(t_ex["dkappa"].values, p_true, atol=1e-8, what="exact kappa'(s)")
    assert_close(t_rk["kappa"].values, k_true, atol=1e-6, what="rk4 kappa(s)")
    assert_close(t_eb["kappa"].values, 0.8 * np.cos(w_hand * s), atol=1e-13, what="EBM D cos(w s)")
    assert_close(t_eb["dkappa"].values, -0.8 * w_hand * np.sin(w_hand * s), atol=1e-13,
                 what="EBM kappa'")
    # the EBM curve's distance from the truth over two periods is what the derived omega makes it
    derived = np.max(np.abs(0.8 * np.cos(w_hand * s) - k_true))
    got = np.max(np.abs(t_eb["kappa"].values - t_ex["kappa"].values))
    assert_close(got, derived, rtol=1e-6, what="max |EBM - exact| over two periods")
    assert derived > 0.05                             # two periods drift a visible phase


def test_variants_agree_at_r_one_and_differ_as_eq11_says():
    for p in [dict(D=0.8, sigma1=1e-5, c=0.01, J=0.0), dict(D=0.6, sigma1=0.02, c=-0.1, J=0.0)]:
        a = kinkmap.orbit(p["D"], p["sigma1"], c=p["c"], method="ebm", variant="consistent")
        b = kinkmap.orbit(p["D"], p["sigma1"], c=p["c"], method="ebm", variant="published")
        assert a.omega == b.omega
    assert kinkmap.orbit(0.8, 1e-5, c=0.01, method="ebm").options["variant"] == "consistent"
    for D, sigma1, c, r in [(0.3, 0.02, -0.3, 2.0), (1.2, 0.01, 0.05, 0.5), (0.4, -0.03, -0.2, 1.5)]:
        w2c = eq11_omega_sq(D, sigma1, c, 0.0, r, consistent=True)
        w2p = eq11_omega_sq(D, sigma1, c, 0.0, r, consistent=False)
        assert w2c > 0 and w2p > 0
        a = kinkmap.orbit(D, sigma1, c=c, r=r, method="ebm", variant="consistent")
        b = kinkmap.orbit(D, sigma1, c=c, r=r, method="ebm", variant="published")
        assert_close(a.omega, math.sqrt(w2c), rtol=1e-14, what="consistent variant")
        assert_close(b.omega, math.sqrt(w2p), rtol=1e-14, what="published variant")
        # the difference is the traction term times (1/r - 1)
        log_term = math.log((1 + math.sqrt(1 - r * r * D * D)) / (1 + math.sqrt(1 - r * r * D * D / 2)))
        diff = 4 / D**2 * 2 * math.pi * sigma1 * (1 / r - 1) * log_term
        assert_close(a.omega**2 - b.omega**2, diff, rtol=1e-9, what="omega^2 difference")
        assert abs(diff) > 1e-4 * w2c


def test_ebm_small_amplitude_duffing():
    """sigma1 = 0: Eq. 11 gives omega^2 = -c + 3 D^2/8, first-order Lindstedt; the true omega
    agrees up to O(D^4 / c^2)."""
    for D, c in [(0.01, -0.1), (0.001, -0.04)]:
        res = kinkmap.orbit(D, 0.0, c=c, method="ebm")
        assert_close(res.omega, math.sqrt(-c + 3 * D * D / 8), rtol=1e-14, what="EBM omega")
        true = 2 * math.pi / float(mp_reference(D, 0.0, c)["period"])
        assert abs(res.omega / true - 1) < 10 * D**4 / c**2


# ------------------------------------------------------------------- ebm_status
def test_ebm_status_J_positive():
    res = kinkmap.orbit(0.5, 0.01, c=-0.1, J=0.01, method="ebm")
    assert res.ebm_status == "J_positive" and res.ebm_valid is False
    assert_close(res.omega, math.sqrt(eq11_omega_sq(0.5, 0.01, -0.1, 0.01, 1.0)), rtol=1e-14,
                 what="omega still reported")
    # J > 0 takes precedence over omega^2 <= 0
    assert eq11_omega_sq(0.5, 0.01, 0.1, 0.01, 1.0) < 0
    res = kinkmap.orbit(0.5, 0.01, c=0.1, J=0.01, method="ebm")
    assert res.ebm_status == "J_positive" and math.isnan(res.omega)


def test_ebm_status_omega_sq_nonpositive():
    D, c = 0.1, 0.01                                   # -c + 3 D^2 / 8 < 0
    assert eq11_omega_sq(D, 0.0, c, 0.0, 1.0) < 0
    res = kinkmap.orbit(D, 0.0, c=c, method="ebm")
    assert res.ebm_status == "omega_sq_nonpositive" and not res.ebm_valid
    assert res.regime == "kink"                        # the method's own (approximate) criterion
    assert math.isnan(res.omega) and math.isnan(res.kappa_max)
    ds = kinkmap.trajectory(D, 0.0, c=c, method="ebm", s=np.linspace(0, 10, 5))
    assert np.all(np.isnan(ds["kappa"].values))


def test_ebm_status_one_well_orbit():
    D, c = 0.18, 0.01                                  # 8c/3 < D^2 < 4c: dn branch, omega^2 > 0
    assert eq11_omega_sq(D, 0.0, c, 0.0, 1.0) > 0
    assert not mp_reference(D, 0.0, c, want_integral=False)["crossing"]
    res = kinkmap.orbit(D, 0.0, c=c, method="ebm")
    assert res.ebm_status == "orbit_not_crossing_zero" and not res.ebm_valid
    assert res.regime == "oscillation"


@pytest.mark.parametrize("p", [(0.95, 0.1, -0.5, 0.0, 1.0), (0.99995, 0.001, 0.01, 0.0, 1.0)])
def test_ebm_status_true_kink(p):
    D, sigma1, c, J, r = p
    assert eq11_omega_sq(D, sigma1, c, J, r) > 0
    assert mp_reference(*p, want_integral=False)["regime"] == "kink"
    res = kinkmap.orbit(D, sigma1, c=c, J=J, r=r, method="ebm")
    assert res.ebm_status == "orbit_kinks" and not res.ebm_valid
    assert res.regime == "oscillation"                 # Eq. 11 alone misses the kink


def test_ebm_status_degenerate_orbit():
    """The exact separatrix D^2 = 4c: Eq. 11 gives omega^2 = c/2 > 0 for an infinite period."""
    res = kinkmap.orbit(0.5, 0.0, c=0.0625, method="ebm")
    assert_close(res.omega, math.sqrt(0.0625 / 2), rtol=1e-14, what="EBM omega at separatrix")
    assert res.ebm_status == "degenerate_orbit" and not res.ebm_valid


def test_ebm_status_valid_for_negative_D_and_r_not_one():
    res = kinkmap.orbit(-1.2, 0.01, c=0.05, r=0.5, method="ebm")
    assert res.ebm_status == "valid" and res.ebm_valid
    assert (res.kappa_min, res.kappa_max) == (-1.2, 1.2)
