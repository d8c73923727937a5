"""Tests for kinkmap.centerline: closed-form curves, invariants, convergence order, input checks.

References come from closed forms (circle, line, helix) or from scipy's DOP853 on the
12-component Frenet-Serret system, never from the code's own output.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp
from scipy.stats import linregress

from kinkmap.centerline import CenterlineResult, centerline, torsion_from_curvature


def scaled_error(y, y_ref, atol, rtol=0.0):
    """max |y - y_ref| / (atol + rtol |y_ref|); <= 1 means within tolerance."""
    y = np.asarray(y, dtype=float)
    y_ref = np.asarray(y_ref, dtype=float)
    return float(np.max(np.abs(y - y_ref) / (atol + rtol * np.abs(y_ref))))


EPS = np.finfo(float).eps


def rounding(n, scale=1.0):
    """Rounding budget after n steps: a few ulps per step, growing at most linearly."""
    return (1e-14 + 4 * EPS * n) * scale


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# An oblique initial frame, so no test relies on the default axes.
T_OBL = unit([1.0, 2.0, -0.5])
N_OBL = unit(np.cross(T_OBL, [0.3, -1.0, 2.0]))
B_OBL = np.cross(T_OBL, N_OBL)
ORIGIN = np.array([0.7, -1.2, 3.0])


def nonuniform_grid(L, n, amp=0.35, seed=None):
    """n+1 strictly increasing points on [0, L]: a smooth stretching, optionally jittered."""
    u = np.linspace(0.0, 1.0, n + 1)
    s = L * (u + amp * np.sin(2 * np.pi * u) / (2 * np.pi))
    if seed is not None:
        rng = np.random.default_rng(seed)
        h = np.diff(s) * rng.uniform(0.5, 1.5, n)
        s = np.concatenate([[0.0], np.cumsum(h)]) * (L / np.sum(h))
    return s


def helix_reference(s, kappa, tau, T0, N0, origin):
    """Closed-form Frenet helix with curvature kappa > 0 and torsion tau, frame (T0, N0) at s=0.

    Canonical helix: radius a = kappa/(kappa^2+tau^2), pitch 2 pi b with b = tau/(kappa^2+tau^2),
    r(s) = (a cos ws, a sin ws, b w s), w = sqrt(kappa^2 + tau^2); then rigidly moved.
    """
    w2 = kappa**2 + tau**2
    w = np.sqrt(w2)
    a, b = kappa / w2, tau / w2
    ws = w * s
    r = np.stack([a * np.cos(ws), a * np.sin(ws), b * w * s], axis=1)
    T = np.stack([-a * w * np.sin(ws), a * w * np.cos(ws), np.full_like(s, b * w)], axis=1)
    N = np.stack([-np.cos(ws), -np.sin(ws), np.zeros_like(s)], axis=1)
    B = np.stack([b * w * np.sin(ws), -b * w * np.cos(ws), np.full_like(s, a * w)], axis=1)
    local0 = np.stack([T[0], N[0], B[0]])               # rows: frame at s = 0
    target0 = np.stack([T0, N0, np.cross(T0, N0)])
    M = target0.T @ local0                               # maps local frame onto target
    return (origin + (r - r[0]) @ M.T, T @ M.T, N @ M.T, B @ M.T)


def frenet_dop853(kappa_fn, tau_fn, L, T0, N0, origin, rtol=1e-12, atol=1e-14):
    """End state (T, N, B, r) of the 12-component Frenet-Serret system by DOP853."""
    def rhs(s, y):
        T, N, B = y[0:3], y[3:6], y[6:9]
        k, t = kappa_fn(s), tau_fn(s)
        return np.concatenate([k * N, -k * T + t * B, -t * N, T])

    y0 = np.concatenate([T0, N0, np.cross(T0, N0), origin])
    sol = solve_ivp(rhs, (0.0, L), y0, method="DOP853", rtol=rtol, atol=atol)
    assert sol.success
    y = sol.y[:, -1]
    return y[0:3], y[3:6], y[6:9], y[9:12]


# --------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("kappa", [0.8, -0.8, 2.5])
@pytest.mark.parametrize("grid", ["coarse", "fine", "jittered"])
def test_circle_constant_curvature_zero_torsion(kappa, grid):
    L = 4 * np.pi / abs(kappa) + 1.0                     # more than two full turns
    s = {"coarse": np.linspace(0, L, 9),                 # |kappa| h > 1 rad per step
         "fine": np.linspace(0, L, 4001),
         "jittered": nonuniform_grid(L, 57, seed=1)}[grid]
    res = centerline(s, np.full_like(s, kappa), 0.0, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    ks = kappa * s
    c, sn = np.cos(ks)[:, None], np.sin(ks)[:, None]
    r_ref = ORIGIN + np.sin(ks)[:, None] / kappa * T_OBL + (1 - c) / kappa * N_OBL
    T_ref = c * T_OBL + sn * N_OBL
    N_ref = -sn * T_OBL + c * N_OBL
    n = s.size
    assert scaled_error(res.position, r_ref, atol=rounding(n, L)) <= 1
    assert scaled_error(res.tangent, T_ref, atol=rounding(n)) <= 1
    assert scaled_error(res.normal, N_ref, atol=rounding(n)) <= 1
    assert scaled_error(res.binormal, np.broadcast_to(B_OBL, res.binormal.shape), 1e-14) <= 1
    # radius 1/|kappa| about the centre origin + N0/kappa
    radius = np.linalg.norm(res.position - (ORIGIN + N_OBL / kappa), axis=1)
    assert scaled_error(radius, 1 / abs(kappa), atol=rounding(n, L)) <= 1


def test_straight_line_zero_curvature_twists_frame():
    s = nonuniform_grid(6.0, 40, seed=2)
    tau = 0.9
    res = centerline(s, np.zeros_like(s), tau, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    phi = (tau * s)[:, None]
    assert scaled_error(res.position, ORIGIN + s[:, None] * T_OBL, atol=1e-14) <= 1
    assert scaled_error(res.normal, np.cos(phi) * N_OBL + np.sin(phi) * B_OBL, 1e-14) <= 1
    assert scaled_error(res.binormal, -np.sin(phi) * N_OBL + np.cos(phi) * B_OBL, 1e-14) <= 1


@pytest.mark.parametrize("kappa, tau", [(1.0, 0.3), (0.5, -1.7), (2.0, 2.0), (0.05, 1.0)])
@pytest.mark.parametrize("n", [2, 3, 7, 2000])
def test_helix_constant_curvature_and_torsion(kappa, tau, n):
    L = 30.0
    s = np.linspace(0, L, n) if n < 100 else nonuniform_grid(L, n - 1, seed=3)
    res = centerline(s, np.full(n, kappa), tau, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    r_ref, T_ref, N_ref, B_ref = helix_reference(s, kappa, tau, T_OBL, N_OBL, ORIGIN)
    assert scaled_error(res.position, r_ref, atol=rounding(n, L)) <= 1
    assert scaled_error(res.tangent, T_ref, atol=rounding(n)) <= 1
    assert scaled_error(res.normal, N_ref, atol=rounding(n)) <= 1
    assert scaled_error(res.binormal, B_ref, atol=rounding(n)) <= 1


def test_helix_radius_and_pitch():
    kappa, tau = 1.3, 0.4
    w2 = kappa**2 + tau**2
    turn = 2 * np.pi / np.sqrt(w2)                       # arclength of one turn
    s = np.linspace(0, 3 * turn, 301)
    res = centerline(s, np.full_like(s, kappa), tau)
    # Axis direction of a Frenet helix: the (constant) Darboux vector tau T + kappa B.
    axis = unit(tau * res.tangent[0] + kappa * res.binormal[0])
    rel = res.position - res.position[0]
    along = rel @ axis
    # The axis passes through r0 + a N0 (a = radius): distance from it is the radius.
    radial = rel - np.outer(along, axis) - (kappa / w2) * res.normal[0]
    assert scaled_error(np.linalg.norm(radial, axis=1), kappa / w2, atol=1e-13) <= 1
    assert scaled_error(along[100], 2 * np.pi * tau / w2, atol=1e-13) <= 1   # pitch
    assert scaled_error(along[300], 3 * 2 * np.pi * tau / w2, atol=1e-13) <= 1


@settings(max_examples=60, deadline=None)
@given(kappa=st.floats(-3.0, 3.0).filter(lambda k: abs(k) > 1e-3),
       tau=st.floats(-3.0, 3.0),
       n=st.integers(2, 60),
       seed=st.integers(0, 2**32 - 1))
def test_helix_exact_at_any_step_property(kappa, tau, n, seed):
    """Constant kappa, tau: exact helix for any grid (steps up to several radians)."""
    rng = np.random.default_rng(seed)
    s = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 3.0, n - 1))])
    res = centerline(s, np.full(n, kappa), tau, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    # helix_reference wants kappa > 0: kappa -> -kappa is the same curve with N -> -N.
    sg = np.sign(kappa)
    r_ref, T_ref, N_ref, B_ref = helix_reference(s, abs(kappa), tau, T_OBL, sg * N_OBL, ORIGIN)
    L = s[-1]
    assert scaled_error(res.position, r_ref, atol=1e-13 * (1 + L)) <= 1
    assert scaled_error(res.tangent, T_ref, atol=1e-13) <= 1
    assert scaled_error(res.normal, sg * N_ref, atol=1e-13) <= 1
    assert scaled_error(res.binormal, sg * B_ref, atol=1e-13) <= 1


# --------------------------------------------------------------------- invariants
def test_zero_torsion_stays_in_plane():
    L = 40.0
    s = nonuniform_grid(L, 3000, seed=4)
    kappa = 0.2 + 1.1 * np.cos(0.7 * s) + 0.4 * np.sin(2.3 * s)      # changes sign
    res = centerline(s, kappa, 0.0, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    out_of_plane = (res.position - ORIGIN) @ B_OBL
    assert np.max(np.abs(out_of_plane)) < 1e-12
    assert np.max(np.abs(res.tangent @ B_OBL)) < 1e-13
    assert np.max(np.abs(res.normal @ B_OBL)) < 1e-13
    assert scaled_error(res.binormal, np.broadcast_to(B_OBL, res.binormal.shape), 1e-13) <= 1


def test_curvature_jump_at_repeated_node_gives_two_circular_arcs():
    """Hard case: a jump kappa1 -> kappa2 encoded by samples 1e-9 apart. The exact curve is
    two circular arcs glued with a common tangent; a 4-point cubic across the jump would
    overshoot by ~1e8 and bend the curve far away from it."""
    k1, k2, s1, L, eps = 0.7, -1.6, 3.0, 7.0, 1e-9
    s = np.concatenate([np.linspace(0, s1, 13), np.linspace(s1 + eps, L, 17)])
    kappa = np.where(s <= s1, k1, k2)
    res = centerline(s, kappa, 0.0, T0=T_OBL, N0=N_OBL, origin=ORIGIN)

    def arc(u, k, p0, t0, n0):
        c, sn = np.cos(k * u)[:, None], np.sin(k * u)[:, None]
        return (p0 + sn / k * t0 + (1 - c) / k * n0, c * t0 + sn * n0, -sn * t0 + c * n0)

    p1, t1, n1 = (a[0] for a in arc(np.array([s1]), k1, ORIGIN, T_OBL, N_OBL))
    first, second = s <= s1, s > s1
    r_a, T_a, _ = arc(s[first], k1, ORIGIN, T_OBL, N_OBL)
    r_b, T_b, _ = arc(s[second] - s1, k2, p1, t1, n1)
    r_ref, T_ref = np.concatenate([r_a, r_b]), np.concatenate([T_a, T_b])
    assert scaled_error(res.position, r_ref, atol=1e-8) <= 1
    assert scaled_error(res.tangent, T_ref, atol=1e-8) <= 1


def test_curvature_sign_flip_flips_normal_only():
    """(kappa, tau, N0) and (-kappa, tau, -N0) are the same curve with N, B negated."""
    s = nonuniform_grid(15.0, 500, seed=5)
    kappa = 1 + 0.5 * np.sin(s)
    tau = 0.3 + 0.2 * np.cos(1.3 * s)
    a = centerline(s, kappa, tau, T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    b = centerline(s, -kappa, tau, T0=T_OBL, N0=-N_OBL, origin=ORIGIN)
    assert scaled_error(b.position, a.position, atol=1e-12) <= 1
    assert scaled_error(b.tangent, a.tangent, atol=1e-13) <= 1
    assert scaled_error(b.normal, -a.normal, atol=1e-13) <= 1
    assert scaled_error(b.binormal, -a.binormal, atol=1e-13) <= 1


def test_orthonormality_drift_over_1e5_steps():
    n = 100_001
    s = nonuniform_grid(1000.0, n - 1, amp=0.3)
    kappa = 1 + 0.5 * np.sin(s) + 0.2 * np.cos(3.1 * s)
    tau = 0.3 + 0.4 * np.cos(0.7 * s)
    res = centerline(s, kappa, tau)
    F = res.frames                                       # (n, 3, 3), rows T, N, B
    gram = np.einsum("nij,nkj->nik", F, F) - np.eye(3)
    assert np.max(np.abs(gram)) < 1e-12
    # B = T x N stays right-handed, not just orthonormal
    assert np.max(np.abs(np.cross(res.tangent, res.normal) - res.binormal)) < 1e-12


# --------------------------------------------------------------------- convergence
CASES = {
    "kappa_sin_tau_const": (lambda s: 1 + 0.5 * np.sin(s), lambda s: 0.3 + 0 * s),
    "both_vary": (lambda s: 1 + 0.5 * np.sin(s) - 0.3 * np.cos(2 * s),
                  lambda s: 0.3 + 0.6 * np.sin(0.8 * s)),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("uniform", [True, False])
def test_fourth_order_convergence_against_dop853(case, uniform):
    kappa_fn, tau_fn = CASES[case]
    L = 10.0
    T_ref, N_ref, _, r_ref = frenet_dop853(kappa_fn, tau_fn, L, T_OBL, N_OBL, ORIGIN)
    steps, pos_err, frame_err = [], [], []
    for n in (80, 160, 320, 640, 1280):                  # near-asymptotic range, h <= 0.2
        s = np.linspace(0, L, n + 1) if uniform else nonuniform_grid(L, n)
        res = centerline(s, kappa_fn(s), tau_fn(s), T0=T_OBL, N0=N_OBL, origin=ORIGIN)
        steps.append(np.max(np.diff(s)))
        pos_err.append(np.max(np.abs(res.position[-1] - r_ref)))
        frame_err.append(max(np.max(np.abs(res.tangent[-1] - T_ref)),
                             np.max(np.abs(res.normal[-1] - N_ref))))
    # errors stay well above the reference's own error (~3e-13), so the fit is clean
    assert min(pos_err) > 1e-11 and min(frame_err) > 1e-11
    for err in (pos_err, frame_err):
        fit = linregress(np.log(steps), np.log(err))
        assert 3.8 < fit.slope < 4.3, (case, uniform, fit.slope, err)
        assert fit.rvalue > 0.999


def test_fine_grid_agrees_with_dop853():
    kappa_fn, tau_fn = CASES["both_vary"]
    L = 10.0
    T_ref, N_ref, B_ref, r_ref = frenet_dop853(kappa_fn, tau_fn, L, T_OBL, N_OBL, ORIGIN)
    s = np.linspace(0, L, 4001)
    res = centerline(s, kappa_fn(s), tau_fn(s), T0=T_OBL, N0=N_OBL, origin=ORIGIN)
    assert scaled_error(res.position[-1], r_ref, atol=1e-10) <= 1
    assert scaled_error(res.binormal[-1], B_ref, atol=1e-10) <= 1


# --------------------------------------------------------------------- result object
def test_result_and_dataset():
    s = np.linspace(0, 5, 11)
    res = centerline(s, 1 + 0.1 * s, 0.2)
    assert isinstance(res, CenterlineResult)
    for name in ("position", "tangent", "normal", "binormal"):
        assert getattr(res, name).shape == (11, 3)
    assert res.frames.shape == (11, 3, 3)
    np.testing.assert_array_equal(res.torsion, np.full(11, 0.2))
    with pytest.raises(AttributeError):
        res.s = s                                        # frozen
    ds = res.to_dataset()
    assert dict(ds.sizes) == {"s": 11, "xyz": 3}
    assert list(ds["xyz"].values) == ["x", "y", "z"]
    assert ds["position"].dims == ("s", "xyz")
    for name in ("s", "position", "tangent", "normal", "binormal", "curvature", "torsion"):
        assert ds[name].attrs["units"] == "1"
        assert "long_name" in ds[name].attrs
    np.testing.assert_array_equal(ds["position"].values, res.position)
    np.testing.assert_array_equal(ds["s"].values, s)


def test_default_frame_and_origin():
    s = np.linspace(0, 1, 5)
    res = centerline(s, np.zeros(5), 0.0)
    np.testing.assert_allclose(res.position, np.outer(s, [0, 0, 1]), atol=1e-15)
    np.testing.assert_allclose(res.normal, np.tile([1.0, 0, 0], (5, 1)), atol=1e-15)
    np.testing.assert_allclose(res.binormal, np.tile([0, 1.0, 0], (5, 1)), atol=1e-15)


# --------------------------------------------------------------------- bad input
GOOD_S = np.linspace(0, 1, 6)
GOOD_K = np.ones(6)


@pytest.mark.parametrize("kwargs, match", [
    (dict(s=[0, 1, 0.5, 2, 3, 4]), "s must be strictly increasing"),
    (dict(s=[0, 1, 1, 2, 3, 4]), "s must be strictly increasing"),
    (dict(s=[0.0]), "at least 2"),
    (dict(s=np.ones((2, 3)), kappa=np.ones(2)), "s must be 1-D"),
    (dict(s=[0, 1, np.nan, 2, 3, 4]), "s must be finite"),
    (dict(kappa=np.ones(5)), "kappa must have the shape"),
    (dict(kappa=[1, 1, np.nan, 1, 1, 1]), "kappa must be finite"),
    (dict(kappa=[1, 1, np.inf, 1, 1, 1]), "kappa must be finite"),
    (dict(kappa="abc"), "kappa must be a real number"),
    (dict(tau=np.ones(7)), "tau must be a scalar or have the shape"),
    (dict(tau=np.nan), "tau must be finite"),
    (dict(T0=(0, 0, 2)), "T0 must be a unit vector"),
    (dict(N0=(1, 1, 0)), "N0 must be a unit vector"),
    (dict(T0=(0, 0, 1), N0=unit([1, 0, 0.1])), "T0 and N0 must be orthogonal"),
    (dict(T0=(0, 0, 1), N0=(0, 0, 1)), "T0 and N0 must be orthogonal"),
    (dict(T0=(1, 0)), "T0 must be a 3-vector"),
    (dict(origin=(0, np.nan, 0)), "origin must be finite"),
])
def test_bad_input_raises(kwargs, match):
    args = dict(s=GOOD_S, kappa=GOOD_K, tau=0.1)
    args.update(kwargs)
    s, kappa, tau = args.pop("s"), args.pop("kappa"), args.pop("tau")
    with pytest.raises(ValueError, match=match):
        centerline(s, kappa, tau, **args)


def test_nearly_orthonormal_frame_is_accepted():
    T0 = unit([1, 1, 0]) * (1 + 1e-13)
    N0 = unit([1, -1, 0])
    res = centerline(GOOD_S, GOOD_K, 0.1, T0=T0, N0=N0)
    F = res.frames[0]
    assert np.max(np.abs(F @ F.T - np.eye(3))) < 1e-15


# --------------------------------------------------------------------- torsion helper
def test_torsion_from_curvature():
    kappa = np.array([0.5, -1.0, 2.0])
    J, m = 0.3, 0.8
    tau = torsion_from_curvature(kappa, J, m)
    np.testing.assert_allclose(tau, [0.4 + 0.3 / 0.25, 0.4 + 0.3, 0.4 + 0.3 / 4], rtol=1e-15)
    np.testing.assert_allclose(kappa**2 * (tau - m / 2), J, rtol=1e-14)
    assert torsion_from_curvature(2.0, J, m) == pytest.approx(0.4 + 0.075, rel=1e-15)
    assert isinstance(torsion_from_curvature(2.0, J, m), float)


def test_torsion_from_curvature_J_zero_allows_zero_curvature():
    kappa = np.array([0.8, 0.0, -0.8])
    np.testing.assert_array_equal(torsion_from_curvature(kappa, 0.0, 0.6), [0.3, 0.3, 0.3])


@pytest.mark.parametrize("kappa, J, m, match", [
    ([1.0, 0.0], 0.1, 0.0, "kappa must be nonzero"),
    ([1.0, np.nan], 0.0, 0.0, "kappa must be finite"),
    ([1.0], np.inf, 0.0, "J must be a finite"),
    ([1.0], 0.0, [1.0, 2.0], "m must be a finite"),
])
def test_torsion_from_curvature_bad_input(kappa, J, m, match):
    with pytest.raises(ValueError, match=match):
        torsion_from_curvature(kappa, J, m)
