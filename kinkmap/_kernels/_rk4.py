"""Classical fixed-step fourth-order Runge-Kutta for Eq. 9 on (kappa, kappa').

* The traction term is evaluated only where r|kappa| < 1 (no square root of a
  negative number): a step whose stages would leave the domain is retried at half
  the step; the step size grows back to h once the orbit is clear of the limit.
  A failed step within rounding of 1/r means the kink limit is reached; s_kink is the
  arclength there plus the remaining distance over the speed. For J > 0 a step that
  crosses kappa = 0 (the wall J^2/(2 kappa^2)) also fails and is halved; a point still
  failing after 50 halvings is ``unresolved``.
  The traction's 1/sqrt singularity at the limit lowers RK4's order for s_kink.
* Turning points (kappa' = 0) are located inside a step by the cubic Hermite
  interpolant of kappa' (values and kappa'' = -f at both ends), whose error,
  O(h^4) per step, matches the method's own; by time-reversal symmetry of an orbit
  started at rest the period is twice the arclength to the first turning point.
* Orbits that neither turn nor kink within the arclength budget s_max are
  ``unresolved``; the loop count is bounded by s_max / h plus the halvings.
"""

import math

import numpy as np
from numba import njit

from .._codes import EQUILIBRIUM, INVALID, KINK, OSCILLATION, UNRESOLVED
from ._batch import batch_functions, block_span, params_at
from ._classify import in_domain, is_equilibrium
from ._model import EPS, JIT, force, root_one_minus_sq

MAX_HALVINGS = 50


@njit(**JIT)
def _accel(k, sigma1, c, J, r):
    """kappa'' = -f(kappa); NaN outside r|kappa| < 1 (never a negative square root)."""
    if not r * abs(k) < 1.0:
        return np.nan
    return -force(k, root_one_minus_sq(r * k), sigma1, c, J, r)


@njit(**JIT)
def rk4_step(k, p, h, sigma1, c, J, r):
    """One RK4 step; returns (k, p, kappa'' at the new point); NaNs if it leaves the domain."""
    a1 = _accel(k, sigma1, c, J, r)
    k2 = k + 0.5 * h * p
    p2 = p + 0.5 * h * a1
    a2 = _accel(k2, sigma1, c, J, r)
    k3 = k + 0.5 * h * p2
    p3 = p + 0.5 * h * a2
    a3 = _accel(k3, sigma1, c, J, r)
    k4 = k + h * p3
    p4 = p + h * a3
    a4 = _accel(k4, sigma1, c, J, r)
    kn = k + h * (p + 2.0 * p2 + 2.0 * p3 + p4) / 6.0
    pn = p + h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
    an = _accel(kn, sigma1, c, J, r)
    if not (math.isfinite(a2) and math.isfinite(a3) and math.isfinite(a4) and math.isfinite(an)):
        return np.nan, np.nan, np.nan
    return kn, pn, an


@njit(**JIT)
def hermite(y0, y1, d0, d1, h, t):
    """Cubic Hermite interpolant at fraction t of a step of length h."""
    t2 = t * t
    t3 = t2 * t
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * h * d0
            + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * h * d1)


@njit(**JIT)
def _turning_fraction(p0, p1, a0, a1, h):
    """Fraction t in [0, 1] of the step where the Hermite kappa'(s) vanishes (p0 p1 <= 0)."""
    lo, hi = 0.0, 1.0
    flo = p0
    t = p0 / (p0 - p1) if p0 != p1 else 0.5
    for _ in range(100):
        ft = hermite(p0, p1, a0, a1, h, t)
        if ft == 0.0:
            return t
        if (ft > 0.0) == (flo > 0.0):
            lo, flo = t, ft
        else:
            hi = t
        # Newton step on the cubic, kept inside the bracket
        t2 = t * t
        dft = ((6.0 * t2 - 6.0 * t) * p0 + (3.0 * t2 - 4.0 * t + 1.0) * h * a0
               + (-6.0 * t2 + 6.0 * t) * p1 + (3.0 * t2 - 2.0 * t) * h * a1)
        tn = t - ft / dft if dft != 0.0 else 0.5 * (lo + hi)
        if not (lo < tn < hi):
            tn = 0.5 * (lo + hi)
        if abs(tn - t) <= 4.0 * EPS:
            return tn
        t = tn
    return t


@njit(**JIT)
def _inside(k, k_new, J, r):
    """k_new is in the domain r|k| < 1 and, for J > 0, on the side of zero k is on
    (the wall J^2/(2k^2) cannot be crossed: a step that crosses it was too long)."""
    if not (math.isfinite(k_new) and r * abs(k_new) < 1.0):
        return False
    return J == 0.0 or (k_new > 0.0) == (k > 0.0)


@njit(**JIT)
def rk4_point(D, sigma1, c, J, r, h, s_max, out):
    """RK4 outputs for one point; ``out`` = (period, s_kink, kappa_min, kappa_max).

    Returns the regime code (oscillation, kink, equilibrium or unresolved).
    """
    out[0] = np.nan
    out[1] = np.nan
    out[2] = D
    out[3] = D
    if is_equilibrium(D, sigma1, c, J, r):
        return EQUILIBRIUM
    inv_r = 1.0 / r
    k, p = D, 0.0
    acc = _accel(k, sigma1, c, J, r)
    s = 0.0
    hl = h
    t = 0.0
    k_turn = D
    max_iter = int(s_max / h) + 2 + 4 * MAX_HALVINGS * 64
    for _ in range(max_iter):
        if s >= s_max:
            break
        kn, pn, an = rk4_step(k, p, hl, sigma1, c, J, r)
        turned = (p > 0.0 and pn <= 0.0) or (p < 0.0 and pn >= 0.0)
        ok = _inside(k, kn, J, r)
        if ok and turned:
            t = _turning_fraction(p, pn, acc, an, hl)
            k_turn = hermite(k, kn, p, pn, hl, t)
            ok = _inside(k, k_turn, J, r)       # an overshoot means the step was too long
        if not ok:
            dist = max(inv_r - abs(k), 0.0)
            if dist <= 8.0 * EPS * inv_r:
                # the kink limit lies within rounding: finish along the velocity
                out[1] = s + min(dist / abs(p), hl) if p != 0.0 else s
                if k > 0.0:
                    out[3] = inv_r
                else:
                    out[2] = -inv_r
                return KINK
            if hl <= h * 2.0 ** -MAX_HALVINGS:
                return UNRESOLVED       # stiff beyond the halvings (e.g. at the J wall)
            hl *= 0.5
            continue
        if turned:
            out[0] = 2.0 * (s + t * hl)
            out[2] = min(D, k_turn)
            out[3] = max(D, k_turn)
            return OSCILLATION
        s += hl
        k, p, acc = kn, pn, an
        if hl < h:
            hl = min(2.0 * hl, h)
    return UNRESOLVED


@njit(**JIT)
def _rk4_block(b, D, sigma1, c, J, r, h, s_max, regime, omega, s_kink, kappa_min, kappa_max):
    """The points of block b (see ``_batch``)."""
    out = np.empty(4)
    start, stop = block_span(b, regime.size)
    for i in range(start, stop):
        Di, s1i, ci, Ji, ri = params_at(i, D, sigma1, c, J, r)
        if not in_domain(Di, s1i, ci, Ji, ri):
            regime[i] = INVALID
            omega[i] = np.nan
            s_kink[i] = np.nan
            kappa_min[i] = np.nan
            kappa_max[i] = np.nan
            continue
        code = rk4_point(Di, s1i, ci, Ji, ri, h, s_max, out)
        regime[i] = code
        omega[i] = 2.0 * math.pi / out[0]
        s_kink[i] = out[1]
        resolved = code != UNRESOLVED
        kappa_min[i] = out[2] if resolved else np.nan
        kappa_max[i] = out[3] if resolved else np.nan


rk4_batch, rk4_batch_serial = batch_functions(
    _rk4_block, "rk4_batch",
    """RK4 over flat parameter arrays of one length, on all cores.

    D, sigma1, c, J, r: float64 arrays (length n, or 1 for a constant); h the step and
    s_max the arclength budget. Written, length n each: regime (int8 codes of ``_codes``),
    omega, s_kink, kappa_min, kappa_max (NaN where unresolved).
    """)


@njit(**JIT)
def rk4_trajectory(D, sigma1, c, J, r, h, s_out, kappa_out, dkappa_out):
    """kappa(s), kappa'(s) at sorted s_out >= 0 by RK4 with Hermite output.

    Samples past the kink limit are NaN. Returns the kink arclength (NaN if none
    within s_out[-1]).
    """
    n = s_out.size
    for i in range(n):
        kappa_out[i] = np.nan
        dkappa_out[i] = np.nan
    k, p = D, 0.0
    acc = _accel(k, sigma1, c, J, r)
    s = 0.0
    hl = h
    i = 0
    inv_r = 1.0 / r
    max_iter = int(s_out[n - 1] / h) + 2 + 4 * MAX_HALVINGS * 64
    for _ in range(max_iter):
        while i < n and s_out[i] <= s:
            if s_out[i] == s:
                kappa_out[i] = k
                dkappa_out[i] = p
            i += 1
        if i >= n:
            return np.nan
        kn, pn, an = rk4_step(k, p, hl, sigma1, c, J, r)
        if not _inside(k, kn, J, r):
            dist = max(inv_r - abs(k), 0.0)
            if dist <= 8.0 * EPS * inv_r:
                return s + min(dist / abs(p), hl) if p != 0.0 else s
            if hl <= h * 2.0 ** -MAX_HALVINGS:
                return np.nan          # stiff beyond the halvings: the rest stays NaN
            hl *= 0.5
            continue
        while i < n and s_out[i] < s + hl:
            t = (s_out[i] - s) / hl
            kappa_out[i] = hermite(k, kn, p, pn, hl, t)
            dkappa_out[i] = hermite(p, pn, acc, an, hl, t)
            i += 1
        s += hl
        k, p, acc = kn, pn, an
        if hl < h:
            hl = min(2.0 * hl, h)
    return np.nan
