"""The model (Eq. 9, its potential) and the closed forms the other tests lean on.

References: Eq. 9 and F as written in docs/model.md, evaluated in mpmath at 30 digits; the
Duffing (sigma1 = 0, J = 0) Jacobi-elliptic solutions checked against the ODE itself.
"""

import math

import mpmath as mp
import numpy as np
import pytest

import kinkmap
from _helpers import EPS, F_mp, assert_close, duffing, duffing_kappa, f_mp

PARAMS = [  # (sigma1, c, J, r)
    (1e-5, 0.01, 0.0, 1.0),
    (0.05, -0.1, 0.0, 1.0),
    (-0.03, 0.2, 0.0, 1.0),
    (0.02, 0.05, 0.01, 1.0),
    (0.01, 0.1, 0.0, 2.0),
    (-0.01, -0.3, 0.002, 0.5),
]


def _k_grid(r, J):
    lim = 1.0 / r
    fr = np.array([1e-3, 1e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1 - 1e-6, 1 - 1e-10])
    k = np.concatenate([fr * lim, -fr * lim])
    if J == 0.0:
        k = np.concatenate([k, [1e-8 * lim]])
    return k


def _force_scale(k, sigma1, c, J, r):
    """Sum of |terms| of f: the scale of any rounding error in f."""
    s = math.sqrt(1 - (r * k) ** 2)
    return (abs(c * k) + abs(k) ** 3 / 2 + abs(2 * math.pi * sigma1 * r * k / ((1 + s) * s))
            + (J * J / abs(k) ** 3 if J else 0.0))


@pytest.mark.parametrize("sigma1,c,J,r", PARAMS)
def test_force_matches_eq9_in_mpmath(sigma1, c, J, r):
    k = _k_grid(r, J)
    got = kinkmap.force(k, sigma1, c=c, J=J, r=r)
    with mp.workdps(30):
        ref = np.array([float(f_mp(kk, sigma1, c, J, r)) for kk in k])
    scale = np.array([_force_scale(kk, sigma1, c, J, r) for kk in k])
    # rounding: a few ulps of the largest term (f itself may cancel between terms)
    err = np.abs(got - ref) / (8 * EPS * scale)
    assert np.all(err <= 1.0), (k[err > 1], err.max())


@pytest.mark.parametrize("sigma1,c,J,r", PARAMS)
def test_potential_matches_mpmath_including_the_1_over_r(sigma1, c, J, r):
    k = np.concatenate([_k_grid(r, J), [1.0 / r, -1.0 / r]])
    got = kinkmap.potential(k, sigma1, c=c, J=J, r=r)
    with mp.workdps(30):
        ref = np.array([float(F_mp(kk, sigma1, c, J, r)) for kk in k])
        lnr = np.array([float(abs(2 * mp.pi * sigma1 / r * mp.log(1 + mp.sqrt(1 - (r * mp.mpf(kk)) ** 2))))
                        for kk in k])
    scale = np.abs(c) * k**2 / 2 + k**4 / 8 + lnr + (J * J / (2 * k**2) if J else 0.0)
    assert np.all(np.abs(got - ref) <= 8 * EPS * scale + 1e-300), np.abs(got - ref) / scale
    if r != 1.0 and sigma1 != 0.0:
        # the seed's printed Hamiltonian (no 1/r) differs; kinkmap must not be using it
        with mp.workdps(30):
            seed = np.array([float(F_mp(kk, sigma1 * r, c, J, r)) for kk in k])
        assert np.max(np.abs(got - seed)) > 1e3 * EPS * np.max(scale)


@pytest.mark.parametrize("sigma1,c,J,r", PARAMS)
def test_F_prime_is_f(sigma1, c, J, r):
    """docs/model.md's claim F' = f, in mpmath; and kinkmap's potential/force agree likewise."""
    with mp.workdps(30):
        for kk in (0.1 / r, -0.37 / r, 0.8 / r, 0.999 / r):
            dF = mp.diff(lambda x: F_mp(x, sigma1, c, J, r), mp.mpf(kk))
            assert abs(dF - f_mp(kk, sigma1, c, J, r)) < mp.mpf(10) ** -20 * (1 + abs(dF))
    k = np.array([0.1, -0.37, 0.8]) / r
    h = 1e-5 / r
    fd = (kinkmap.potential(k + h, sigma1, c=c, J=J, r=r)
          - kinkmap.potential(k - h, sigma1, c=c, J=J, r=r)) / (2 * h)
    f = kinkmap.force(k, sigma1, c=c, J=J, r=r)
    assert_close(fd, f, rtol=1e-7, atol=1e-9, what="central difference of F")


def test_small_curvature_traction_shifts_c_by_pi_sigma_r():
    """f(k)/k -> -c - pi sigma1 r as k -> 0 (docs/model.md), with no cancellation at tiny k."""
    sigma1, c, r = 0.03, 0.07, 1.7
    for k in (1e-6, 1e-9, 1e-12):
        got = kinkmap.force(k, sigma1, c=c, r=r) / k
        # next term: k^2/2 - (3/4) pi sigma1 r^3 k^2  (from 1/((1+s)s) = (1 + 3x/4 + ...)/2)
        ref = -c - math.pi * sigma1 * r + (0.5 - 0.75 * math.pi * sigma1 * r**3) * k * k
        assert_close(got, ref, rtol=1e-14, what=f"f(k)/k at k={k}")


def test_force_and_potential_are_nan_outside_the_domain():
    sigma1, c, r = 0.01, 0.02, 2.0
    out = kinkmap.force([0.5, -0.5, 0.6, 3.0], sigma1, c=c, r=r)
    assert np.all(np.isnan(out))
    pot = kinkmap.potential([0.5, -0.5, 0.50001], sigma1, c=c, r=r)
    assert np.all(np.isfinite(pot[:2])) and np.isnan(pot[2])
    assert np.isnan(kinkmap.force(0.0, sigma1, c=c, J=0.1, r=r))
    assert np.isnan(kinkmap.potential(0.0, sigma1, c=c, J=0.1, r=r))
    assert kinkmap.force(0.0, sigma1, c=c, r=r) == 0.0          # J = 0: f is odd, f(0) = 0
    assert math.isnan(kinkmap.force(math.nan, sigma1))


def test_force_is_odd_for_J_zero_and_shapes_are_kept():
    k = np.linspace(-0.95, 0.95, 12).reshape(3, 4)
    f = kinkmap.force(k, 0.02, c=0.1)
    assert f.shape == (3, 4)
    assert_close(kinkmap.force(-k, 0.02, c=0.1), -f, atol=1e-300, what="f(-k) = -f(k)")
    F = kinkmap.potential(k, 0.02, c=0.1)
    assert_close(kinkmap.potential(-k, 0.02, c=0.1), F, atol=1e-300, what="F(-k) = F(k)")
    assert isinstance(kinkmap.force(0.3, 0.02), float)


def test_kink_limit_and_validate_params():
    assert kinkmap.kink_limit(0.25) == 4.0
    p = kinkmap.validate_params(-0.3, np.float32(0.25), c=-1, J=0.5, r=np.int64(2))
    assert (p.D, p.sigma1, p.c, p.J, p.r) == (-0.3, 0.25, -1.0, 0.5, 2.0)
    with pytest.raises(TypeError, match="sigma1 must be a real number"):   # the type rule
        kinkmap.validate_params(-0.3, "0.01")
    with pytest.raises(ValueError, match="r must be > 0"):
        kinkmap.kink_limit(0.0)


@pytest.mark.parametrize("J", [1e-51, 1e-100, 1e-120, 1e-200, 5e-324])
def test_J_below_1e_50_is_refused_naming_it(J):
    """0 < J r^3 < 1e-50: the wall J^2/(2 kappa^2) is too thin for doubles (results were
    erratic: half or twice the omega, a J > 0 orbit crossing zero, rel_error 1). Refused
    by every entry point, before any work, with J, its value and the allowed range."""
    msg = rf"J must be 0 or at least 1e-50/r\^3 = 1e-50 \(r = 1.0\), got J={J!r}"
    for call in (lambda: kinkmap.orbit(0.5, 0.01, J=J),
                 lambda: kinkmap.orbit(0.5, 0.01, J=J, method="rk4"),
                 lambda: kinkmap.trajectory(0.5, 0.01, J=J, method="ebm"),
                 lambda: kinkmap.validate_params(0.5, 0.01, J=J),
                 lambda: kinkmap.force(0.5, 0.01, J=J),
                 lambda: kinkmap.sweep(D=[0.3, 0.5], sigma1=0.01, J=J)):
        with pytest.raises(ValueError, match=msg):
            call()


def test_J_bound_is_on_J_r_cubed():
    """J r^3 is J in the scaling r = 1 (J ~ 1/length^3): with r = 0.5 the bound on J is 8e-50."""
    with pytest.raises(ValueError, match=r"at least 1e-50/r\^3 = 8e-50 \(r = 0.5\), got J=5e-50"):
        kinkmap.orbit(0.5, 0.01, J=5e-50, r=0.5)
    assert kinkmap.orbit(0.5, 0.01, J=1e-49, r=0.5).regime == "oscillation"
    assert kinkmap.orbit(0.5, 0.01, J=1e-50).kappa_min > 0.0       # the bound itself: allowed
    assert kinkmap.orbit(0.5, 0.01, J=0.0).kappa_min == -0.5


def test_swept_J_below_1e_50_is_invalid():
    """Inside a swept axis such points are regime ``invalid`` (NaN outputs, rk4_status
    ``invalid``), as any point outside the domain; their neighbours are computed as alone."""
    J = [0.0, 5e-324, 1e-120, 1e-40]
    ds = kinkmap.sweep(D=[0.3, 0.5], sigma1=0.01, J=J, method=["exact", "rk4", "ebm"])
    for m in ("exact", "rk4", "ebm"):
        names = kinkmap.regime_names(ds[f"regime_{m}"].transpose("J", "D")).values
        assert set(names[1:3].ravel()) == {"invalid"}, m
        assert "invalid" not in set(names[[0, 3]].ravel()), m
        assert np.all(np.isnan(ds[f"omega_{m}"].transpose("J", "D").values[1:3]))
    st = kinkmap.regime_names(ds["rk4_status_rk4"].transpose("J", "D")).values
    assert set(st[1:3].ravel()) == {"invalid"}
    alone = kinkmap.orbit(0.5, 0.01, J=1e-40)
    assert float(ds.omega_exact.sel(J=1e-40, D=0.5)) == alone.omega
    # a swept r moves J r^3 across the bound: J = 1e-49 is allowed at r = 1, not at r = 0.1
    ds = kinkmap.sweep(D=[0.3, 0.5], sigma1=0.01, J=1e-49, r=[0.1, 1.0])
    assert list(kinkmap.regime_names(ds.regime.sel(D=0.5)).values) == ["invalid", "oscillation"]


# ----------------------------------------------------------------- Duffing closed forms
FD6 = np.array([2, -27, 270, -490, 270, -27, 2]) / 180.0   # 6th-order second derivative
DUFFING = [  # (D, c, branch)
    (0.8, 0.01, "cn"), (0.5, -0.2, "cn"), (0.3, 0.0, "cn"), (0.25, 0.01, "cn"),
    (0.18, 0.01, "dn"), (0.16, 0.01, "dn"), (0.12, 0.01, "nd"), (0.02, 0.01, "nd"),
    (-0.18, 0.01, "dn"), (-0.6, 0.05, "cn"),
]


@pytest.mark.parametrize("D,c,branch", DUFFING)
def test_duffing_closed_form_solves_the_ode(D, c, branch):
    """kappa'' - c kappa + kappa^3/2 = 0 by a 6th-order finite difference; initial data."""
    d = duffing(D, c)
    assert d["branch"] == branch
    s = np.linspace(0.0, 1.5 * d["period"], 41)
    h = 0.05
    st = [duffing_kappa(s + j * h, D, c)[0] for j in (-3, -2, -1, 0, 1, 2, 3)]
    kpp = sum(wj * kj for wj, kj in zip(FD6, st)) / (h * h)
    k = st[3]
    resid = kpp - c * k + k**3 / 2
    # truncation ~ h^6 kappa^(8) / 560 < 1e-12 here; ellipj's ~1e-14 noise times 6/h^2
    K = max(abs(d["kappa_min"]), abs(d["kappa_max"]))
    assert np.max(np.abs(resid)) < 1e-9 * (abs(c) * K + K**3 / 2) + 1e-10 * K
    k0, p0 = duffing_kappa(0.0, D, c)
    assert_close(k0, D, rtol=1e-15, what="kappa(0)")
    assert abs(p0) < 1e-15
    # kappa' formula against a 6th-order central difference of kappa (error ~ h^6 / 140)
    dk = (-st[0] + 9 * st[1] - 45 * st[2] + 45 * st[4] - 9 * st[5] + st[6]) / (60 * h)
    assert_close(duffing_kappa(s, D, c)[1], dk, atol=1e-9 * abs(D), what="kappa' closed form")


@pytest.mark.parametrize("D,c,branch", DUFFING)
def test_duffing_closed_form_period_energy_and_turning_points(D, c, branch):
    d = duffing(D, c)
    T = d["period"]
    s = np.linspace(0.0, T, 201)
    k, p = duffing_kappa(s, D, c)
    # periodic with the stated period, and not with half of it (except cn: half-period = -D)
    k2, _ = duffing_kappa(s + T, D, c)
    assert_close(k2, k, atol=1e-12, what="kappa(s + T)")
    kh, _ = duffing_kappa(0.5 * T, D, c)
    if branch == "cn":
        assert_close(kh, -D, atol=1e-13, what="cn half-period")
    else:
        other = d["kappa_max"] if abs(D) == abs(d["kappa_min"]) else d["kappa_min"]
        assert_close(kh, other, atol=1e-13, what="dn/nd half-period is the other turning point")
    # energy kappa'^2/2 - c k^2/2 + k^4/8 is constant
    E = p**2 / 2 - c * k**2 / 2 + k**4 / 8
    assert_close(E, np.full_like(E, -c * D**2 / 2 + D**4 / 8), atol=1e-15, what="energy")
    # kappa stays between the turning points and reaches both
    assert np.min(k) >= d["kappa_min"] - 1e-14 and np.max(k) <= d["kappa_max"] + 1e-14
    assert_close([np.min(k), np.max(k)], [d["kappa_min"], d["kappa_max"]], atol=1e-12,
                 what="range of kappa over a period")


def test_duffing_separatrix_is_sech():
    """D^2 = 4c: x = D sech(sqrt(c) s) solves the ODE and is the m -> 1 limit of cn."""
    c = 0.0625
    D = 0.5
    s = np.linspace(0.0, 30.0, 61)
    x = D / np.cosh(math.sqrt(c) * s)
    h = 0.05
    xs = [D / np.cosh(math.sqrt(c) * (s + j * h)) for j in (-3, -2, -1, 0, 1, 2, 3)]
    resid = sum(wj * xj for wj, xj in zip(FD6, xs)) / h**2 - c * x + x**3 / 2
    assert np.max(np.abs(resid)) < 1e-10 * c * D
    # energy equals F(0) = 0: the orbit is the separatrix through the saddle at 0
    p = -D * math.sqrt(c) * np.tanh(math.sqrt(c) * s) / np.cosh(math.sqrt(c) * s)
    assert_close(p**2 / 2 - c * x**2 / 2 + x**4 / 8, np.zeros_like(x), atol=1e-16, what="energy")
    # cn(W s | m) with D^2 = 4c (1 + delta), delta -> 0 tends to sech (mpmath: m near 1)
    with mp.workdps(30):
        delta = mp.mpf(10) ** -20
        Dd = mp.sqrt(4 * c * (1 + delta))
        W = mp.sqrt(-c + Dd**2 / 2)
        m = Dd**2 / (4 * (-c + Dd**2 / 2))
        for sv in (0.5, 3.0, 12.0):
            cn = Dd * mp.ellipfun("cn", W * sv, m=m)
            assert abs(cn - D * mp.sech(mp.sqrt(c) * sv)) < 1e-15


def test_duffing_branches_meet_continuously():
    """Periods on either side of D^2 = 2c (dn / nd) agree: the branches are one family."""
    c = 0.01
    D = math.sqrt(2 * c)
    below = duffing(D * (1 - 1e-9), c)
    above = duffing(D * (1 + 1e-9), c)
    assert (below["branch"], above["branch"]) == ("nd", "dn")
    assert_close(below["period"], above["period"], rtol=1e-7, what="period across D^2 = 2c")
    # and the small-oscillation limit at the bottom of the well: 2 pi / sqrt(f'(sqrt(2c))) = 2 pi/sqrt(2c)
    assert_close(above["period"], 2 * math.pi / math.sqrt(2 * c), rtol=1e-7, what="well bottom")
    # harmonic limit of cn for c < 0, D -> 0: period 2 pi / sqrt(-c)
    d = duffing(1e-6, -0.09)
    assert_close(d["period"], 2 * math.pi / 0.3, rtol=1e-10, what="harmonic limit")
