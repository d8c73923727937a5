"""Shared references for the core test suite, written independently of kinkmap.

Nothing here imports kinkmap. The model is restated from docs/model.md:

    kappa'' + f(kappa) = 0,  kappa(0) = D,  kappa'(0) = 0,
    f(k) = -J^2/k^3 - c k + k^3/2 + (2 pi sigma1/(r k)) (1 - 1/sqrt(1 - r^2 k^2)),
    F(k) = J^2/(2 k^2) - c k^2/2 + k^4/8 + (2 pi sigma1/r) ln(1 + sqrt(1 - r^2 k^2)).

* ``assert_close`` / ``scaled_error``: the one tolerance helper, error scaled as
  |y - y_ref| / (atol + rtol |y_ref|) (<= 1 passes).
* ``duffing_*``: the Jacobi-elliptic closed forms for sigma1 = 0, J = 0 (scipy.special
  in double precision, mpmath for high precision).
* ``mp_reference``: regime, turning points, period and kink arclength by mpmath
  (turning points by ``mp.findroot`` on a bracket found by scanning F, integrals by
  tanh-sinh ``mp.quad`` of dk / sqrt(2 (F(D) - F(k))) straight in k).
* ``dop853_reference``: scipy's solve_ivp (DOP853) with events for kappa' = 0 and
  r|kappa| = 1 - small.
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
from scipy.integrate import solve_ivp
from scipy.special import ellipj, ellipk

EPS = float(np.finfo(float).eps)


# --------------------------------------------------------------------------- tolerance
def scaled_error(y, ref, rtol=0.0, atol=0.0, equal_nan=False):
    """max |y - ref| / (atol + rtol |ref|) over all elements (atol may be an array); inf if
    shapes differ or a NaN appears (with ``equal_nan``: unless both are NaN there).

    Infinities compare equal when both are the same infinity.
    """
    y = np.asarray(y, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if y.shape != ref.shape:
        return math.inf
    both_nan = np.isnan(y) & np.isnan(ref) if equal_nan else np.zeros(y.shape, bool)
    if np.any((np.isnan(y) | np.isnan(ref)) & ~both_nan):
        return math.inf
    same_inf = np.isinf(y) & np.isinf(ref) & (np.sign(y) == np.sign(ref))
    if np.any(np.isinf(y) ^ np.isinf(ref)) or np.any(np.isinf(y) & ~same_inf):
        return math.inf
    fin = ~same_inf & ~both_nan
    if not np.any(fin):
        return 0.0
    scale = np.broadcast_to(np.asarray(atol, dtype=float), y.shape)[fin] + rtol * np.abs(ref[fin])
    if np.any(scale <= 0.0):
        raise ValueError("assert_close needs atol + rtol |ref| > 0")
    return float(np.max(np.abs(y[fin] - ref[fin]) / scale))


def assert_close(y, ref, rtol=0.0, atol=0.0, what="value", equal_nan=False):
    """Assert |y - ref| <= atol + rtol |ref| elementwise; returns the scaled error (<= 1)."""
    err = scaled_error(y, ref, rtol, atol, equal_nan)
    atol_s = f"{atol:g}" if np.ndim(atol) == 0 else "array"
    assert err <= 1.0, (f"{what}: scaled error {err:.3g} > 1 (rtol={rtol:g}, atol={atol_s});\n"
                        f"  got {np.asarray(y)!r}\n  ref {np.asarray(ref)!r}")
    return err


def rel_err(y, ref):
    return abs(float(y) - float(ref)) / abs(float(ref))


# --------------------------------------------------------------------------- the model
def f_np(k, sigma1, c=0.0, J=0.0, r=1.0):
    """f(k) in double precision, with the cancellation-free traction form of docs/model.md."""
    k = np.asarray(k, dtype=float)
    x = r * np.abs(k)
    s = np.sqrt(np.maximum((1.0 - x) * (1.0 + x), 0.0))
    s = np.maximum(s, 1e-12)      # only reached beyond the kink limit (solve_ivp stages)
    val = -c * k + 0.5 * k**3 - 2.0 * math.pi * sigma1 * r * k / ((1.0 + s) * s)
    if J != 0.0:
        val = val - J * J / k**3
    return val


def f_scalar(k, sigma1, c=0.0, J=0.0, r=1.0):
    """f(k) for one float (same formula as f_np; fast enough for solve_ivp's Python RHS)."""
    x = r * abs(k)
    s = math.sqrt(max((1.0 - x) * (1.0 + x), 0.0))
    s = max(s, 1e-12)
    val = -c * k + 0.5 * k * k * k - 2.0 * math.pi * sigma1 * r * k / ((1.0 + s) * s)
    if J != 0.0:
        val -= J * J / (k * k * k)
    return val


def F_np(k, sigma1, c=0.0, J=0.0, r=1.0):
    k = np.asarray(k, dtype=float)
    x = r * np.abs(k)
    s = np.sqrt(np.maximum((1.0 - x) * (1.0 + x), 0.0))
    val = -0.5 * c * k**2 + k**4 / 8.0 + (2.0 * math.pi * sigma1 / r) * np.log1p(s)
    if J != 0.0:
        val = val + 0.5 * J * J / k**2
    return val


def f_mp(k, sigma1, c=0.0, J=0.0, r=1.0):
    """f(k) of Eq. 9 exactly as printed (docs/model.md), in mpmath at the working precision."""
    k, sigma1, c, J, r = (mp.mpf(v) for v in (k, sigma1, c, J, r))
    return (-J**2 / k**3 - c * k + k**3 / 2
            + (2 * mp.pi * sigma1 / (r * k)) * (1 - 1 / mp.sqrt(1 - r**2 * k**2)))


def F_mp(k, sigma1, c=0.0, J=0.0, r=1.0):
    """F(k) (docs/model.md, with the 1/r), in mpmath; J = 0 allows k = 0."""
    k, sigma1, c, J, r = (mp.mpf(v) for v in (k, sigma1, c, J, r))
    val = -c * k**2 / 2 + k**4 / 8 + (2 * mp.pi * sigma1 / r) * mp.log(1 + mp.sqrt(1 - r**2 * k**2))
    if J != 0:
        val += J**2 / (2 * k**2)
    return val


# --------------------------------------------------------------------------- Duffing
def duffing(D, c):
    """Closed form (docs/model.md) for sigma1 = 0, J = 0: x'' + a x + b x^3 = 0, a = -c, b = 1/2.

    Returns dict(branch, W, m, period, kappa_min, kappa_max) in double precision.
    """
    a, b = -c, 0.5
    D2 = D * D
    if c <= 0.0 or D2 > 4.0 * c:
        W = math.sqrt(a + b * D2)
        m = b * D2 / (2.0 * (a + b * D2))
        return dict(branch="cn", W=W, m=m, period=4.0 * ellipk(m) / W,
                    kappa_min=-abs(D), kappa_max=abs(D))
    if D2 > 2.0 * c:
        W = math.sqrt(b * D2 / 2.0)
        m = 2.0 * (a + b * D2) / (b * D2)
        inner = abs(D) * math.sqrt(1.0 - m)
    else:
        W = math.sqrt(-a - b * D2 / 2.0)
        m = 2.0 * (a + b * D2) / (2.0 * a + b * D2)
        inner = abs(D) / math.sqrt(1.0 - m)
    branch = "dn" if D2 > 2.0 * c else "nd"
    lo, hi = sorted((abs(D), inner))
    if D < 0:
        lo, hi = -hi, -lo
    return dict(branch=branch, W=W, m=m, period=2.0 * ellipk(m) / W, kappa_min=lo, kappa_max=hi)


def duffing_kappa(s, D, c):
    """kappa(s), kappa'(s) of the Duffing closed form via scipy.special.ellipj."""
    d = duffing(D, c)
    W, m = d["W"], d["m"]
    sn, cn, dn, _ = ellipj(W * np.asarray(s, dtype=float), m)
    if d["branch"] == "cn":
        return D * cn, -D * W * sn * dn
    if d["branch"] == "dn":
        return D * dn, -D * W * m * sn * cn
    return D / dn, D * W * m * sn * cn / dn**2


def duffing_period_mp(D, c):
    """The Duffing period in mpmath (exact float inputs, working precision)."""
    D, c = mp.mpf(D), mp.mpf(c)
    a, b = -c, mp.mpf(1) / 2
    if c <= 0 or D * D > 4 * c:
        W = mp.sqrt(a + b * D * D)
        return 4 * mp.ellipk(b * D * D / (2 * (a + b * D * D))) / W
    if D * D > 2 * c:
        W = mp.sqrt(b * D * D / 2)
        return 2 * mp.ellipk(2 * (a + b * D * D) / (b * D * D)) / W
    W = mp.sqrt(-a - b * D * D / 2)
    return 2 * mp.ellipk(2 * (a + b * D * D) / (2 * a + b * D * D)) / W


# --------------------------------------------------------------------------- mpmath reference
def _scan_grid(start, end, n):
    """Points from start towards end (end included), dense near both ends."""
    start, end = mp.mpf(start), mp.mpf(end)
    span = end - start
    fr = [mp.mpf(j) / n for j in range(1, n + 1)]
    fr += [mp.mpf(10) ** (-e) for e in range(3, 15)]
    fr += [1 - mp.mpf(10) ** (-e) for e in range(3, 15)]
    fr = sorted(set(fr))
    return [start + span * t for t in fr]


def mp_reference(D, sigma1, c=0.0, J=0.0, r=1.0, dps=30, nscan=1500, want_integral=True):
    """Independent regime and outputs of the orbit from rest at D (float inputs taken exactly).

    Returns dict(regime, crossing, kappa_min, kappa_max, period, s_kink, quad_err) as mpf
    (NaN where undefined). The piece of {F <= F(D)} containing D is found by scanning
    F(D) - F(k) from D in the direction of the initial acceleration -f(D); every sign
    change of f on the scan grid is refined to the critical point (so that a narrow dip
    of F(D) - F(k) below zero next to a maximum of F, near a separatrix, is not missed).

    F(D) - F(k) is evaluated as a difference, which loses about 2 log10(1/(r|D|)) digits
    for a small D (F ~ 1, the gap ~ (k^2 - D^2) at nodes crowding k = D): ``dps`` is
    raised by 3 digits per decade of r|D| below 1 (at dps 30 the s_kink of D = 1e-8 was
    off by 8e-10).
    """
    small = -math.log10(r * abs(D))
    if small > 0:
        dps = max(dps, 30 + 3 * math.ceil(small))
    with mp.workdps(dps):
        sigma1, c, J, r = (mp.mpf(v) for v in (sigma1, c, J, r))
        a = abs(mp.mpf(D))
        sgn = 1 if D > 0 else -1
        FD = F_mp(a, sigma1, c, J, r)
        lim = 1 / r

        def G(k):
            return FD - F_mp(k, sigma1, c, J, r)

        def f(k):
            return f_mp(k, sigma1, c, J, r)

        def integrand(k):
            gap = abs(G(k))
            # tanh-sinh may put a node within the working precision of a turning point,
            # where the gap rounds to 0: its weight is far below the precision there
            return 1 / mp.sqrt(2 * gap) if gap else mp.mpf(0)

        fa = f(a)

        def inside(k):
            # f is singular at k = 0 (end of a J = 0 path) and at k = 1/r: look just inside
            # (1e-12 a above 0, where Eq. 9's printed form still has 18 digits at dps 30)
            if k == 0:
                return a * mp.mpf(10) ** (-12)
            if k == lim:
                return lim * (1 - mp.mpf(10) ** (-25))
            return k

        crit = []          # critical points passed: breakpoints for the quadrature

        def first_turn(end):
            """The first zero of G from a towards end, or None."""
            prev, f_prev = a, fa
            for k in _scan_grid(a, end, nscan):
                if G(k) < 0:
                    return mp.findroot(G, (prev, k), solver="anderson")
                fk = f(inside(k))
                if mp.sign(fk) != mp.sign(f_prev):
                    z = mp.findroot(f, (prev, inside(k)), solver="anderson")
                    if G(z) < 0:
                        return mp.findroot(G, (prev, z), solver="anderson")
                    crit.append(z)
                prev, f_prev = k, fk
            return None

        out = dict(regime=None, crossing=False, period=mp.nan, s_kink=mp.nan, quad_err=mp.mpf(0))
        if fa == 0:
            raise ValueError("equilibrium: not a reference case")
        if fa > 0:                                   # kappa falls towards 0
            end = mp.mpf(0) if J == 0 else a * mp.mpf(10) ** (-20)
            turn = first_turn(end)
            if turn is None:
                if J != 0:
                    raise ValueError("inner turning point below 1e-20 D")
                if G(0) == 0:
                    raise ValueError("separatrix through 0")
                out.update(regime="oscillation", crossing=True, k_lo=-a, k_hi=a)
            else:
                out.update(regime="oscillation", k_lo=turn, k_hi=a)
        else:                                        # kappa grows towards 1/r
            turn = first_turn(lim)
            if turn is None:
                out.update(regime="kink", k_lo=a, k_hi=lim)
            else:
                out.update(regime="oscillation", k_lo=a, k_hi=turn)
        if want_integral:
            if out["regime"] == "kink":
                # near the kink boundary ds/dk peaks (log-like, width ~ sqrt(G)) at a
                # maximum of F on the path: break the interval there
                pts = sorted({a, lim, *(z for z in crit if a < z < lim)})
                pts = [x for pair in zip(pts, pts[1:]) for x in (pair[0], (pair[0] + pair[1]) / 2)]
                val, err = mp.quad(integrand, pts + [lim], error=True)
                out["s_kink"] = val
                out["quad_err"] = err / val
            elif out["crossing"]:
                val, err = mp.quad(integrand, [0, a / 2, a], error=True)
                out["period"] = 4 * val
                out["quad_err"] = err / val
            else:
                lo, hi = out["k_lo"], out["k_hi"]
                val, err = mp.quad(integrand, [lo, (lo + hi) / 2, hi], error=True)
                out["period"] = 2 * val
                out["quad_err"] = err / val
        lo, hi = out.pop("k_lo"), out.pop("k_hi")
        if sgn < 0:
            lo, hi = -hi, -lo
        out["kappa_min"], out["kappa_max"] = lo, hi
        return out


# --------------------------------------------------------------------------- scipy DOP853
def dop853_reference(D, sigma1, c=0.0, J=0.0, r=1.0, s_max=400.0, small=1e-8,
                     rtol=1e-12, atol=1e-16, dense=False):
    """Integrate Eq. 9 with DOP853 until kappa' returns to 0 or r|kappa| = 1 - small.

    Returns dict(regime, period, s_kink, kappa_turn, speed_at_limit, sol); regime is
    "oscillation", "kink" or "none" (no event within s_max). s_kink adds the last
    (1/r - |kappa|)/|kappa'| (its error is O(small^1.5), see the test module).
    """
    f0 = f_scalar(D, sigma1, c, J, r)
    first = -math.copysign(1.0, f0)            # sign of kappa'' at s = 0

    def rhs(s, y):
        return [y[1], -f_scalar(y[0], sigma1, c, J, r)]

    def turning(s, y):
        return y[1]
    turning.terminal = True
    turning.direction = -first                 # kappa' starts with sign `first`

    def limit(s, y):
        return (1.0 - small) - r * abs(y[0])
    limit.terminal = True
    limit.direction = -1

    sol = solve_ivp(rhs, (0.0, s_max), [D, 0.0], method="DOP853", rtol=rtol, atol=atol,
                    events=[turning, limit], dense_output=dense)
    out = dict(regime="none", period=math.nan, s_kink=math.nan, kappa_turn=math.nan,
               speed_at_limit=math.nan, sol=sol)
    if sol.t_events[0].size:
        out.update(regime="oscillation", period=2.0 * sol.t_events[0][0],
                   kappa_turn=sol.y_events[0][0][0])
    elif sol.t_events[1].size:
        k_e, p_e = sol.y_events[1][0]
        rest = (1.0 / r - abs(k_e)) / abs(p_e)
        out.update(regime="kink", s_kink=sol.t_events[1][0] + rest, speed_at_limit=abs(p_e))
    return out


def dop853_trajectory(D, sigma1, c, J, r, s, rtol=1e-13, atol=1e-16):
    """(kappa, kappa') at the sorted arclengths s by DOP853 (no events; s inside the domain)."""
    s = np.asarray(s, dtype=float)

    def rhs(_, y):
        return [y[1], -f_scalar(y[0], sigma1, c, J, r)]
    sol = solve_ivp(rhs, (0.0, float(s[-1])), [D, 0.0], method="DOP853", rtol=rtol, atol=atol,
                    t_eval=s)
    assert sol.success, sol.message
    return sol.y
