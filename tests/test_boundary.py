"""Tests for kinkmap.boundary: the kink boundary in sigma1 (or eta), exact and EBM.

References, independent of the code under test:

* the energy argument of docs/model.md ("The kink boundary"): from rest at D the orbit kinks iff
  F(D) - F(k) > 0 for every k in (|D|, 1/r]. F(D) - F(k) = A(k) + sigma1 B(k) with
  B(k) = (2 pi / r) ln((1 + s_D)/(1 + s_k)) > 0 there, so the boundary is
  sigma1_c = sup_k -A(k)/B(k), found here by a dense scan refined with scipy;
* Eq. 11 restated with math: its omega^2 is affine in sigma1, so its root is explicit;
* single orbits by kinkmap.orbit and dense kink maps by kinkmap.sweep (other code paths).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import kinkmap
from kinkmap import SaltModel, boundary, orbit, sweep

REASONS = ("found", "kinks_throughout_range", "no_kink_in_range", "invalid_point",
           "ebm_no_sign_change_in_range")
FOUND, ALL_KINK, NO_KINK, INVALID_POINT, EBM_NO_CROSSING = range(5)
# (c, J, r): one or two wells, J > 0, r != 1, thresholds of both signs
PARAMS = [(0.01, 0.0, 1.0), (0.0, 0.0, 1.0), (-0.05, 0.0, 1.0), (0.2, 0.0, 1.0),
          (0.01, 0.01, 1.0), (0.01, 0.0, 0.5), (0.01, 0.0, 2.0), (0.3, 0.0, 1.0)]


def threshold_reference(D, c, J, r):
    """sup over k in (D, 1/r] of -A(k)/B(k) (see the module docstring), D > 0."""
    def g(k):
        k = np.asarray(k, dtype=float)
        u = (k - D) * (k + D)                                   # k^2 - D^2 without cancellation
        q = -c / 2 + (D * D + k * k) / 8 - (J * J / (2 * D * D * k * k) if J else 0.0)
        sD = math.sqrt((1 - r * D) * (1 + r * D))
        sk = np.sqrt(np.maximum((1 - r * k) * (1 + r * k), 0.0))
        B = (2 * math.pi / r) * np.log1p(r * r * u / ((sD + sk) * (1 + sk)))
        return u * q / B

    top = 1.0 / r
    t = np.unique(np.concatenate([np.geomspace(1e-13, 1.0, 4000), np.linspace(0, 1, 4001)[1:]]))
    k = D + (top - D) * t
    k[-1] = top
    vals = g(k)
    i = int(np.argmax(vals))
    best = vals[i]
    lo, hi = k[max(i - 1, 0)], k[min(i + 1, k.size - 1)]
    if hi > lo:
        res = minimize_scalar(lambda x: -float(g(x)), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-15 * top})
        best = max(best, -res.fun)
    return best


def ebm_reference(D, c, J, r, published=False):
    """sigma1 at which Eq. 11's omega^2 vanishes (math only)."""
    rest = -J * J / (2 * D * D) - c * D * D / 4 + 3 * D**4 / 32
    log = math.log((1 + math.sqrt(1 - r * r * D * D)) / (1 + math.sqrt(1 - r * r * D * D / 2)))
    factor = 2 * math.pi * (1.0 if published else 1.0 / r)
    return -rest / (factor * log)


def d_values(r, n=8):
    return np.linspace(0.05, 0.95, n) / r


# ----------------------------------------------------------------------- exact boundary
@pytest.mark.parametrize("c, J, r", PARAMS)
def test_against_energy_reference(c, J, r):
    D = d_values(r)
    b = boundary(D, c=c, J=J, r=r)
    assert np.all(b.reason.values == FOUND)
    ref = np.array([threshold_reference(d, c, J, r) for d in D])
    np.testing.assert_allclose(b.sigma1_critical.values, ref, rtol=1e-10, atol=1e-13)


@pytest.mark.parametrize("c, J, r", PARAMS)
def test_orbit_kinks_just_above_not_below(c, J, r):
    D = d_values(r)
    b = boundary(D, c=c, J=J, r=r)
    for d, s in zip(D, b.sigma1_critical.values):
        below = orbit(d, s - 1e-9 * abs(s), c=c, J=J, r=r)
        above = orbit(d, s + 1e-9 * abs(s), c=c, J=J, r=r)
        assert below.regime != "kink", (d, s, below.regime)
        assert above.regime == "kink", (d, s, above.regime)
        # and the negative curvature gives the same boundary (F is even for J = 0)
        if J == 0.0:
            assert orbit(-d, s + 1e-9 * abs(s), c=c, r=r).kink


def test_negative_D_same_boundary():
    D = np.array([-0.9, -0.5, -0.1, 0.1, 0.5, 0.9])
    b = boundary(D, c=0.01)
    crit = b.sigma1_critical.values
    np.testing.assert_allclose(crit[:3], crit[3:][::-1], rtol=1e-11)


@pytest.mark.parametrize("c", [0.01, 0.3])
def test_agrees_with_dense_map_edge(c):
    D = np.linspace(0.1, 0.9, 9)
    b = boundary(D, c=c)
    crit = b.sigma1_critical.values
    span = crit.max() - crit.min()
    s1 = np.linspace(crit.min() - 0.1 * span, crit.max() + 0.1 * span, 2001)
    kink = sweep(D=D, sigma1=s1, c=c, outputs=["kink"]).kink.values      # (sigma1, D)
    for j in range(D.size):
        col = kink[:, j]
        first = int(np.argmax(col))
        assert col[first] and not col[:first].any() and col[first:].all(), D[j]
        assert 0 < first
        assert s1[first - 1] <= crit[j] < s1[first], (D[j], s1[first - 1], crit[j], s1[first])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(d=st.floats(0.02, 0.98), c=st.floats(-0.1, 0.4), J=st.sampled_from([0.0, 1e-3, 0.02]),
       r=st.floats(0.5, 2.0))
def test_bracket_property(d, c, J, r):
    D = d / r
    b = boundary(D, c=c, J=J, r=r)
    if int(b.reason) != FOUND:
        assert int(b.reason) in (ALL_KINK, NO_KINK) and math.isnan(float(b.sigma1_critical))
        return
    s = float(b.sigma1_critical)
    tol = 1e-9 * abs(s) + 1e-15
    assert orbit(D, s - tol, c=c, J=J, r=r).regime != "kink"
    assert orbit(D, s + tol, c=c, J=J, r=r).kink


# ----------------------------------------------------------------------- EBM boundary
@pytest.mark.parametrize("variant", ["consistent", "published"])
@pytest.mark.parametrize("c, J, r", [(0.01, 0.0, 1.0), (0.2, 0.0, 1.0), (0.01, 0.01, 1.0),
                                     (0.01, 0.0, 0.8), (-0.05, 0.005, 1.6)])
def test_ebm_threshold_is_eq11_root(c, J, r, variant):
    D = d_values(r, 10)
    b = boundary(D, c=c, J=J, r=r, ebm_variant=variant)
    ref = np.array([ebm_reference(d, c, J, r, variant == "published") for d in D])
    ok = np.abs(ref) <= 1e4                          # inside the default search range
    np.testing.assert_array_equal(b.reason_ebm.values, np.where(ok, FOUND, EBM_NO_CROSSING))
    np.testing.assert_allclose(b.sigma1_critical_ebm.values[ok], ref[ok], rtol=1e-10)
    assert np.all(np.isnan(b.sigma1_critical_ebm.values[~ok]))
    assert b.attrs["ebm_variant"] == variant


def test_ebm_threshold_is_where_ebm_sweep_changes_regime():
    D = np.linspace(0.1, 0.9, 5)
    b = boundary(D, c=0.01, r=0.9)
    for d, s in zip(D, b.sigma1_critical_ebm.values):
        ds = sweep(D=d, sigma1=[s - 1e-9 * abs(s), s + 1e-9 * abs(s)], c=0.01, r=0.9,
                   method="ebm", outputs=["regime"])
        np.testing.assert_array_equal(ds.regime.values, [0, 1])   # oscillation, then kink


# ----------------------------------------------------------------------- along eta
SALT = SaltModel(sigma0=0.01)       # sigma1(0) ~ 0.049: the boundary (~0.03-0.05) is crossed


def test_along_eta_consistent_with_salt_model():
    D = np.linspace(0.1, 0.9, 9)
    b = boundary(D, along="eta", c=0.01, salt=SALT, eta_range=(0.0, 1.0))
    assert np.all(b.reason.values == FOUND)
    eta_c, s_c = b.eta_critical.values, b.sigma1_critical.values
    assert np.all((eta_c > 0) & (eta_c < 1.0))
    np.testing.assert_allclose(SALT.eta_for_sigma1(s_c), eta_c, rtol=1e-9)
    np.testing.assert_allclose(SALT.sigma1(eta_c), s_c, rtol=1e-11)
    # the same boundary as along sigma1 over the sigma1 range that eta_range maps to
    bs = boundary(D, c=0.01, sigma1_range=(SALT.sigma1(1.0), SALT.sigma1(0.0)))
    np.testing.assert_allclose(s_c, bs.sigma1_critical.values, rtol=1e-11)
    np.testing.assert_allclose(s_c, [threshold_reference(d, 0.01, 0.0, 1.0) for d in D],
                               rtol=1e-9)
    # kink below eta_c, none above (sigma1 falls with eta)
    for d, e in zip(D, eta_c):
        assert orbit(d, SALT.sigma1(e * (1 - 1e-9)), c=0.01).kink
        assert not orbit(d, SALT.sigma1(e * (1 + 1e-9)), c=0.01).kink
    # EBM in eta is the EBM sigma1 root mapped by Eq. 12
    ok = b.reason_ebm.values == FOUND
    assert ok.any()
    np.testing.assert_allclose(b.eta_critical_ebm.values[ok],
                               SALT.eta_for_sigma1(b.sigma1_critical_ebm.values[ok]), rtol=1e-12)
    # attributes
    assert b.attrs["along"] == "eta" and b.attrs["salt_sigma0"] == 0.01
    assert (b.attrs["search_eta_low"], b.attrs["search_eta_high"]) == (0.0, 1.0)
    assert b.eta_critical.attrs["units"] == "mol/L"


def test_along_eta_tolerance_where_K_eta_is_small():
    """eta_c ~ 2e-7 mol/L (K eta ~ 2e-4): a 1e-12 bracket in sigma1 would be ~1e-8 in eta."""
    salt = SaltModel(sigma0=0.008232)
    D = np.array([0.3])
    b = boundary(D, along="eta", c=0.01, salt=salt)
    e = float(b.eta_critical[0])
    assert int(b.reason[0]) == FOUND and 1e-8 < e < 1e-6
    assert orbit(0.3, salt.sigma1(e * (1 - 1e-10)), c=0.01).kink
    assert not orbit(0.3, salt.sigma1(e * (1 + 1e-10)), c=0.01).kink


def test_along_eta_reasons():
    D = np.array([0.3, 0.5, 1.2])
    allk = boundary(D, along="eta", c=0.01, salt=SALT, eta_range=(0.0, 1e-5))
    none = boundary(D, along="eta", c=0.01, salt=SALT, eta_range=(0.5, 1.0))
    np.testing.assert_array_equal(allk.reason.values, [ALL_KINK, ALL_KINK, INVALID_POINT])
    np.testing.assert_array_equal(none.reason.values, [NO_KINK, NO_KINK, INVALID_POINT])
    for b in (allk, none):
        assert np.all(np.isnan(b.eta_critical.values)) and np.all(np.isnan(b.sigma1_critical))


# ----------------------------------------------------------------------- reasons, attrs
def test_reasons_for_no_crossing_and_invalid_D():
    D = np.array([0.0, 0.3, 0.6, 1.0, 1.5])
    base = boundary(D, c=0.01)
    np.testing.assert_array_equal(base.reason.values, [INVALID_POINT, FOUND, FOUND,
                                                       INVALID_POINT, INVALID_POINT])
    np.testing.assert_array_equal(base.reason_ebm.values, base.reason.values)
    allk = boundary(D, c=0.01, sigma1_range=(0.1, 1.0))
    none = boundary(D, c=0.01, sigma1_range=(-1.0, 0.0))
    np.testing.assert_array_equal(allk.reason.values[1:3], [ALL_KINK, ALL_KINK])
    np.testing.assert_array_equal(none.reason.values[1:3], [NO_KINK, NO_KINK])
    # a range holding the exact boundary but not Eq. 11's root
    s = base.sigma1_critical.values[1]
    e = base.sigma1_critical_ebm.values[1]
    lo, hi = sorted((s * 0.9, s * 1.1))
    assert not lo <= e <= hi
    narrow = boundary(0.3, c=0.01, sigma1_range=(lo, hi))
    assert int(narrow.reason) == FOUND and int(narrow.reason_ebm) == EBM_NO_CROSSING
    assert math.isnan(float(narrow.sigma1_critical_ebm))
    np.testing.assert_allclose(float(narrow.sigma1_critical), s, rtol=1e-11)
    for b in (base, allk, none):
        crit, reason = b.sigma1_critical.values, b.reason.values
        np.testing.assert_array_equal(np.isnan(crit), reason != FOUND)
        np.testing.assert_array_equal(np.isnan(b.sigma1_critical_ebm.values),
                                      b.reason_ebm.values != FOUND)
        meanings = b.reason.attrs["flag_meanings"].split()
        assert meanings == list(REASONS)
        np.testing.assert_array_equal(b.reason.attrs["flag_values"], np.arange(5))
        assert b.reason.dtype == np.int8


def test_attributes_and_labels():
    D = np.linspace(0.1, 0.9, 4)
    b = boundary(D, c=0.02, J=0.001, r=0.9, rtol=1e-11)
    assert tuple(b.dims) == ("D",)
    np.testing.assert_array_equal(b.D.values, D)
    for name, var in b.variables.items():
        assert var.attrs.get("long_name") and var.attrs.get("units"), name
    a = b.attrs
    assert a["kinkmap_version"] == kinkmap.__version__
    assert (a["c"], a["J"], a["r"], a["rtol"], a["along"]) == (0.02, 0.001, 0.9, 1e-11, "sigma1")
    assert (a["search_sigma1_low"], a["search_sigma1_high"]) == (-1e4, 1e4)
    scalar = boundary(0.5, c=0.02, J=0.001, r=0.9, rtol=1e-11)
    assert scalar.sigma1_critical.ndim == 0
    assert "D" not in scalar.dims and float(scalar.D) == 0.5
    assert float(scalar.sigma1_critical) == float(
        boundary([0.5], c=0.02, J=0.001, r=0.9, rtol=1e-11).sigma1_critical[0])


@pytest.mark.parametrize("kwargs, name", [
    (dict(D=[]), "D"),
    (dict(D=[0.1, 0.3, 0.2]), "D"),
    (dict(D=[0.1, 0.1]), "D"),
    (dict(D=[0.1, np.nan]), "D"),
    (dict(D=0.5, along="c"), "along"),
    (dict(D=0.5, ebm_variant="paper"), "ebm_variant"),
    (dict(D=0.5, rtol=0.5), "rtol"),
    (dict(D=0.5, rtol="1e-12"), "rtol"),
    (dict(D=0.5, sigma1_range=(1.0, 0.0)), "sigma1_range"),
    (dict(D=0.5, sigma1_range=(0.0, np.inf)), "sigma1_range"),
    (dict(D=0.5, sigma1_range=(0.0,)), "sigma1_range"),
    (dict(D=0.5, along="eta", eta_range=(-1.0, 1.0)), "eta_range"),
    (dict(D=0.5, along="eta", salt="water"), "salt"),
    (dict(D=0.5, along="eta", salt=SaltModel(K=0.0)), "salt model"),
    (dict(D=0.5, c=np.nan), "c"),
    (dict(D=0.5, J=-1.0), "J"),
    (dict(D=0.5, r=0.0), "r"),
])
def test_bad_input(kwargs, name):
    with pytest.raises(ValueError) as info:
        boundary(**kwargs)
    assert name in str(info.value), str(info.value)


# ----------------------------------------------------------------------- salt laws of both signs
RISING = SaltModel(sigma0=0.008, gamma_max=-1e-6, K=10.0)    # an inorganic salt: sigma rises
FALLING = SaltModel(sigma0=0.010, gamma_max=1e-6, K=10.0)    # a surfactant: sigma falls


@pytest.mark.parametrize("salt", [RISING, FALLING], ids=["rising", "falling"])
def test_along_eta_both_signs_against_brentq(salt):
    """eta_c solves sigma1(eta) = sigma1*(D): sigma1* from the energy reference, eta by
    brentq on the forward law (neither boundary's bisection nor eta_for_sigma1)."""
    from scipy.optimize import brentq

    D = np.linspace(0.3, 0.8, 6)
    b = boundary(D, along="eta", c=0.01, salt=salt, eta_range=(0.0, 1.0))
    assert np.all(b.reason.values == FOUND)
    for d, e in zip(D, b.eta_critical.values):
        s_star = threshold_reference(d, 0.01, 0.0, 1.0)
        ref = brentq(lambda x: salt.sigma1(x) - s_star, 0.0, 1.0, xtol=1e-16, rtol=1e-15)
        assert e == pytest.approx(ref, rel=1e-8), d
        below = orbit(d, salt.sigma1(e * (1 - 1e-7)), c=0.01).kink
        above = orbit(d, salt.sigma1(e * (1 + 1e-7)), c=0.01).kink
        assert (below, above) == ((False, True) if salt.direction > 0 else (True, False))
    side = "above" if salt.direction > 0 else "below"
    assert f"kink iff eta {side}" in b.eta_critical.attrs["long_name"]
    assert b.attrs["salt_direction"] == salt.direction


def test_along_eta_rising_salt_regression_value():
    """D = 0.5, c = 0.01: the tension-raising salt's eta_c is 0.0498 mol/L (the range's
    end, 1.0, before the kink side was taken from the law's direction)."""
    b = boundary(0.5, along="eta", c=0.01, salt=RISING, eta_range=(0.0, 1.0))
    assert float(b.eta_critical) == pytest.approx(0.04979, rel=1e-3)


@pytest.mark.parametrize("salt", [
    kinkmap.LinearSalt(sigma0=0.008, increment=0.002),
    kinkmap.TableSalt([0.0, 0.5, 1.0, 2.0], [0.008, 0.0085, 0.0092, 0.0110]),
], ids=["linear", "table"])
def test_along_eta_other_laws(salt):
    from scipy.optimize import brentq

    D = np.array([0.4, 0.6])
    b = boundary(D, along="eta", c=0.01, salt=salt)
    lo, hi = b.attrs["search_eta_low"], b.attrs["search_eta_high"]
    assert (lo, hi) == (max(0.0, salt.eta_valid[0]), min(10.0, salt.eta_valid[1]))
    for d, e in zip(D, b.eta_critical.values):
        s_star = threshold_reference(d, 0.01, 0.0, 1.0)
        ref = brentq(lambda x: salt.sigma1(x) - s_star, lo, hi, xtol=1e-16, rtol=1e-15)
        assert e == pytest.approx(ref, rel=1e-8)


def test_default_eta_range_clipped_to_the_law():
    sw = kinkmap.SeawaterSalt()
    b = boundary([0.5], along="eta", c=0.01, salt=sw)
    assert b.attrs["search_eta_high"] == pytest.approx(sw.eta_valid[1])
    with pytest.raises(ValueError, match="outside the seawater salt model's range"):
        boundary([0.5], along="eta", c=0.01, salt=sw, eta_range=(0.0, 3.0))


def test_eta_critical_stderr_against_sampling():
    """Implicit differentiation (boundary) against the spread of eta_c over parameter
    draws from the fit's covariance, each solved by brentq."""
    from scipy.optimize import brentq

    truth = FALLING
    eta = np.geomspace(1e-3, 1.0, 25)
    rng = np.random.default_rng(7)
    fitted = SaltModel.fit(eta, truth.sigma(eta) + rng.normal(0.0, 2e-5, eta.size), 2e-5)
    assert fitted.calibration.identifiable
    D = np.array([0.3, 0.6])
    b = boundary(D, along="eta", c=0.01, salt=fitted, eta_range=(0.0, 1.0))
    se = b.eta_critical_stderr.values
    assert b.eta_critical_stderr.attrs["units"] == "mol/L" and np.all(se > 0)
    theta = rng.multivariate_normal([fitted.sigma0, fitted.gamma_max, fitted.K],
                                    fitted.covariance, size=1500)
    for j, s_star in enumerate(b.sigma1_critical.values):
        draws = []
        for s0, g, k in theta:
            m = fitted.with_parameters(sigma0=s0, gamma_max=g, K=k)
            draws.append(brentq(lambda x: m.sigma1(x) - s_star, 0.0, 5.0, xtol=1e-16))
        assert np.std(draws, ddof=1) == pytest.approx(se[j], rel=0.1), j
    # no calibration, no stderr
    assert "eta_critical_stderr" not in boundary(D, along="eta", c=0.01, salt=truth,
                                                 eta_range=(0.0, 1.0))


# ----------------------------------------------------------------------- N-D boundaries
def test_boundary_over_several_parameters_equals_separate_calls():
    D = np.array([0.3, 0.6])
    c = np.array([0.0, 0.01])
    sigma0 = np.array([0.009, 0.010, 0.011])
    b = boundary(D, along="eta", c=c, sigma0=sigma0, salt=FALLING, eta_range=(0.0, 1.0))
    assert b.eta_critical.dims == ("c", "sigma0", "D")
    assert b.attrs["salt_swept_parameters"] == "sigma0"
    for i, ci in enumerate(c):
        for j, s0 in enumerate(sigma0):
            one = boundary(D, along="eta", c=ci, salt=SaltModel(sigma0=s0, gamma_max=1e-6,
                                                                 K=10.0), eta_range=(0.0, 1.0))
            for v in one.data_vars:
                np.testing.assert_array_equal(b[v].values[i, j], one[v].values, err_msg=v)
    s = boundary(D, c=c, J=[0.0, 1e-3], r=[0.9, 1.0])
    assert s.sigma1_critical.dims == ("r", "J", "c", "D")
    np.testing.assert_array_equal(
        s.sigma1_critical.values[0, 1, 1], boundary(D, c=0.01, J=1e-3, r=0.9).sigma1_critical)


@pytest.mark.parametrize("kwargs, match", [
    (dict(along="eta", salt=kinkmap.SeawaterSalt(), sigma0=[0.07, 0.08]), "sigma0"),
    (dict(along="eta", salt=FALLING, K=[1.0, -1.0]), "K"),
    (dict(sigma0=[0.07, 0.08]), "along='eta'"),
    (dict(c=[0.0, np.nan]), "c"),
    (dict(J=[0.0, -1.0]), "J"),
    (dict(along="eta", salt=FALLING, gamma_max=[1e-6, 0.0]), "single sigma1"),
])
def test_bad_salt_and_model_axes(kwargs, match):
    with pytest.raises(ValueError, match=match):
        boundary([0.5], **kwargs)


# -- big N-D boundaries and boundary files: estimated, exact, refused before work --------------

def test_nd_boundary_count_is_exact_past_int64():
    from kinkmap.budget import BudgetError, RangeAxis, estimate_boundary

    # 2**16 values along D, c, J and r: 2**64 points, which an int64 product reads as 0;
    # along eta with a salt axis, 2**64 + 2**32 (2**32 x (2**32 + 1))
    axes = dict(c=RangeAxis(0.0, 0.02, 2 ** 16), J=RangeAxis(0.0, 1e-3, 2 ** 16),
                r=RangeAxis(0.5, 1.0, 2 ** 16))
    with pytest.raises(BudgetError) as info:
        boundary(RangeAxis(0.05, 0.95, 2 ** 16), **axes)
    assert "this boundary of 18,446,744,073,709,551,616 points (c 65,536 x J 65,536 x " \
           "r 65,536 x D 65,536, boundary)" in str(info.value)
    assert info.value.estimate.points == 2 ** 64
    est = estimate_boundary(RangeAxis(0.05, 0.95, 2 ** 32), along="eta",
                            sigma0=RangeAxis(0.06, 0.08, 2 ** 32 + 1))
    assert est.points == 2 ** 64 + 2 ** 32 and est.memory > 2 ** 64


def test_open_boundary_refused_before_reading_what_does_not_fit(tmp_path, monkeypatch,
                                                                capsys):
    import sys

    from kinkmap.budget import BudgetError
    from kinkmap.cli import main

    boundary_module = sys.modules["kinkmap.boundary"]      # kinkmap.boundary is the function
    path = tmp_path / "b.nc"
    boundary(np.linspace(0.1, 0.9, 50), c=np.linspace(0.0, 0.02, 40)).to_netcdf(
        path, engine="netcdf4")
    read = []
    real = boundary_module.xr.load_dataset
    monkeypatch.setattr(boundary_module.xr, "load_dataset",
                        lambda *a, **k: read.append(a) or real(*a, **k))
    # its 2,000 values of 6 variables need about 54 KB; half of 20 KB is available
    monkeypatch.setattr("kinkmap.machine.available_memory", lambda: 20_000)
    with pytest.raises(BudgetError, match=r"this boundary file '.*b.nc' of 2,000 points "
                                          r"\(c 40 x D 50, read whole\) does not fit"):
        boundary_module.open_boundary(path)
    assert main(["plot", str(path), "-o", str(tmp_path / "b.png")]) == 2
    assert "does not fit" in capsys.readouterr().err and not read
    assert not (tmp_path / "b.png").exists()
    monkeypatch.undo()
    assert boundary_module.open_boundary(path).sigma1_critical.shape == (40, 50)


# -- the plan: checked once, estimated and traced -------------------------------------------

def _count_plans(monkeypatch):
    from kinkmap.boundary_plan import BoundaryPlan

    built = []
    init = BoundaryPlan.__init__

    def counting(self, *args, **kwargs):
        built.append(kwargs.get("along", "sigma1"))
        init(self, *args, **kwargs)

    monkeypatch.setattr(BoundaryPlan, "__init__", counting)
    return built


@pytest.mark.parametrize("argv", [
    ["--D", "0.1,0.5,0.9", "--c", "0.01"],
    ["--D", "0.2:0.8:4", "--along", "eta", "--c", "0.01", "--over", "sigma0=0.06,0.072",
     "-o", "b.nc"],
    ["--D", "0.2:0.8:4", "--c", "0.01", "--over", "J=0,0.001", "-o", "b.nc", "--dry-run"],
])
def test_cli_builds_the_plan_once(argv, tmp_path, monkeypatch, capsys):
    from kinkmap.cli import main

    monkeypatch.chdir(tmp_path)
    built = _count_plans(monkeypatch)
    assert main(["boundary", *argv]) == 0
    capsys.readouterr()
    # once, for the estimate (with its pilot, at a few of the plan's points) and the trace
    assert len(built) == 1, built


def test_plan_is_what_boundary_traces(monkeypatch):
    from kinkmap.boundary import run_boundary
    from kinkmap.boundary_plan import BoundaryPlan
    from kinkmap.budget import estimate_boundary

    kw = dict(along="eta", c=0.01, salt=SaltModel(), eta_range=(0.0, 1.0),
              sigma0=[0.06, 0.072])
    D = [0.3, 0.6]
    plan = BoundaryPlan(D, **kw)
    assert plan.along.name == "eta" and plan.made().salt_dims == ["sigma0"]
    assert plan.dims == ("sigma0", "D")
    built = _count_plans(monkeypatch)
    assert run_boundary(plan).identical(boundary(D, **kw))
    assert len(built) == 1                      # boundary()'s own, not run_boundary's
    # the estimate of a plan is that of its keywords, and builds no plan
    del built[:]
    assert estimate_boundary(plan).points == 4 and not built
    assert estimate_boundary(D, **kw).points == 4 and len(built) == 1
    with pytest.raises(kinkmap.checks.KinkmapTypeError, match="not both"):
        estimate_boundary(plan, c=0.0)
    # the plan at other values: nothing checked again but its values, the original kept
    del built[:]
    sub = plan.at([0.5], sigma0=0.072)
    assert not built and sub.made().outer == [] and plan.made().outer == ["sigma0"]
    assert run_boundary(sub).identical(boundary([0.5], **{**kw, "sigma0": 0.072}))


def test_plan_checks_keywords_before_the_budget_and_values_after():
    from kinkmap.boundary_plan import BoundaryPlan
    from kinkmap.budget import BudgetError, RangeAxis

    huge = RangeAxis(0.05, 0.95, 2 ** 40)
    with pytest.raises(ValueError, match="rtol must lie in"):
        BoundaryPlan(huge, rtol=1.0)               # cheap checks: nothing made
    with pytest.raises(BudgetError):
        kinkmap.boundary(huge, J=[-1.0, 0.0])      # the budget before the values
    plan = BoundaryPlan([0.5], J=[-1.0, 0.0])      # the values checked when made
    with pytest.raises(ValueError, match="J"):
        plan.made()
    with pytest.raises(ValueError, match="salt parameters need along='eta'"):
        BoundaryPlan([0.5], sigma0=[0.07, 0.08]).made()


def test_progress_true_draws_a_tqdm_bar(capsys):
    # progress=True: a tqdm.auto bar on stderr (a widget in a notebook), closed at the end
    b = kinkmap.boundary(np.linspace(0.2, 0.8, 5), c=0.01, progress=True)
    assert b.sizes["D"] == 5
    err = capsys.readouterr().err
    assert "5/5" in err
