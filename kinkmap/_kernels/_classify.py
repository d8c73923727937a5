"""The classifier: the model's domain, the critical points of F, and the regime of an orbit.

Eq. 9 conserves kappa'^2/2 + F(kappa) = F(D) (F' = f; docs/model.md). From rest at D the
orbit covers the connected piece of {F <= F(D)} that contains D, so its regime follows from
F alone, without integrating:

* the critical points of F on (0, 1/r) are found from h(x) = f(k)/k, x = k^2, which is
  strictly increasing for sigma1 <= 0 and concave for sigma1 > 0 (at most two zeros);
  between 0, those zeros and 1/r, F is monotone (:func:`critical_points`);
* walking from D downhill in F, the first segment end where F climbs back above F(D)
  brackets the far turning point (a root of B, F(D) - F(k) = (D-k)(D+k) B(k));
  reaching 1/r first is a kink; F(end) = F(D) to rounding at a critical point is a
  separatrix (:func:`classify`).

Roots are bracketed and found by Brent-Dekker (:func:`brent`) on a target chosen by an
integer (``ROOT_*``), so that the kernels stay cacheable (no function arguments).
The quadratures (``_exact``), the energy balance method's validity check (``_ebm``),
the kink boundary (``_boundary``) and RK4's domain and equilibrium tests (``_rk4``) build
on these.
"""

import math

import numpy as np
from numba import njit

from .._codes import EQUILIBRIUM, KINK, OSCILLATION, SEPARATRIX
from ._model import (
    EPS, JIT, energy_bracket, energy_bracket_cusp, energy_bracket_scale, energy_gap, force,
    force_scale, reduced_force, reduced_force_slope, root_one_minus_sq,
)

MAX_ROOT_ITER = 200
SEPARATRIX_ULPS = 32.0       # |F(D) - F(E)| below this many rounding units: separatrix

# Targets of brent: h' = dh/d(k^2), h = f/k, B(k), and B at k = cos(x)/r with x = phi.
ROOT_H_SLOPE = 0
ROOT_H = 1
ROOT_B = 2
ROOT_B_PHI = 3


@njit(**JIT)
def in_domain(D, sigma1, c, J, r):
    """The model's domain: r > 0, 0 < |D| < 1/r, J >= 0, all finite."""
    if not (math.isfinite(D) and math.isfinite(sigma1) and math.isfinite(c)
            and math.isfinite(J) and math.isfinite(r)):
        return False
    return r > 0.0 and J >= 0.0 and D != 0.0 and r * abs(D) < 1.0


@njit(**JIT)
def force_is_zero(fk, k, sk, sigma1, c, J, r):
    """fk = f(k) vanishes to rounding: k is an equilibrium of Eq. 9 (sk = sqrt(1 - r^2 k^2))."""
    return math.isfinite(fk) and abs(fk) <= SEPARATRIX_ULPS * EPS * force_scale(k, sk, sigma1,
                                                                               c, J, r)


@njit(**JIT)
def is_equilibrium(k, sigma1, c, J, r):
    """The orbit from rest at k stays there: f(k) = 0 to rounding."""
    sk = root_one_minus_sq(r * k)
    return force_is_zero(force(k, sk, sigma1, c, J, r), k, sk, sigma1, c, J, r)


@njit(**JIT)
def _target(mode, k, D, sD, sigma1, c, J, r):
    """The function whose root brent seeks (see ROOT_*); D, sD only for B."""
    if mode == ROOT_B_PHI:
        return energy_bracket_cusp(math.cos(k) / r, math.sin(k), D, sD, sigma1, c, J, r)
    s = root_one_minus_sq(r * k)
    if mode == ROOT_H_SLOPE:
        return reduced_force_slope(k, s, sigma1, c, J, r)
    if mode == ROOT_H:
        return reduced_force(k, s, sigma1, c, J, r)
    return energy_bracket(k, s, D, sD, sigma1, c, J, r)


@njit(**JIT)
def brent(mode, a, b, fa, fb, D, sD, sigma1, c, J, r):
    """Root of the target ``mode`` (ROOT_*) on [a, b] with fa * fb < 0.

    Brent-Dekker to a few rounding units of the root, at most MAX_ROOT_ITER steps.
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    cc, fc = a, fa
    d = b - a
    e = d
    for _ in range(MAX_ROOT_ITER):
        if (fb > 0.0) == (fc > 0.0):
            cc, fc = a, fa
            d = b - a
            e = d
        if abs(fc) < abs(fb):
            a, b, cc = b, cc, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * EPS * abs(b) + 1e-300
        m = 0.5 * (cc - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == cc:
                p = 2.0 * m * s
                q = 1.0 - s
            else:
                q0 = fa / fc
                r0 = fb / fc
                p = s * (2.0 * m * q0 * (q0 - r0) - (b - a) * (r0 - 1.0))
                q = (q0 - 1.0) * (r0 - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e = d
                d = p / q
            else:
                d = m
                e = m
        else:
            d = m
            e = m
        a, fa = b, fb
        if abs(d) > tol:
            b += d
        else:
            b += tol if m > 0.0 else -tol
        fb = _target(mode, b, D, sD, sigma1, c, J, r)
    return b


@njit(**JIT)
def critical_points(sigma1, c, J, r):
    """Zeros of f on (0, 1/r) in increasing order, as (n, z1, z2) with n in {0, 1, 2}.

    k_top, the largest k with s = sqrt(1 - r^2 k^2) resolvable, stands in for 1/r.
    """
    k_top = (1.0 - 4.0 * EPS) / r
    k_bot = 1e-300 ** 0.25 if J != 0.0 else 0.0
    z1 = np.nan
    z2 = np.nan
    if sigma1 <= 0.0:
        # h strictly increasing in k: at most one zero (a minimum of F).
        h_lo = _target(ROOT_H, max(k_bot, 1e-30 / r), 0.0, 1.0, sigma1, c, J, r)
        h_hi = _target(ROOT_H, k_top, 0.0, 1.0, sigma1, c, J, r)
        if h_lo < 0.0 < h_hi:
            z1 = brent(ROOT_H, max(k_bot, 1e-30 / r), k_top, h_lo, h_hi, 0.0, 1.0, sigma1, c, J, r)
            return 1, z1, z2
        return 0, z1, z2
    # sigma1 > 0: h concave in k^2 with h -> -inf at 1/r. Locate its peak first.
    k_lo = max(k_bot, 1e-30 / r)
    g_lo = _target(ROOT_H_SLOPE, k_lo, 0.0, 1.0, sigma1, c, J, r)
    g_hi = _target(ROOT_H_SLOPE, k_top, 0.0, 1.0, sigma1, c, J, r)
    if g_lo <= 0.0:
        k_peak = k_lo
    elif g_hi >= 0.0:
        k_peak = k_top
    else:
        k_peak = brent(ROOT_H_SLOPE, k_lo, k_top, g_lo, g_hi, 0.0, 1.0, sigma1, c, J, r)
    h_peak = _target(ROOT_H, k_peak, 0.0, 1.0, sigma1, c, J, r)
    if h_peak <= 0.0:
        return 0, z1, z2
    h_hi = _target(ROOT_H, k_top, 0.0, 1.0, sigma1, c, J, r)
    n = 0
    h_lo = _target(ROOT_H, k_lo, 0.0, 1.0, sigma1, c, J, r)
    if h_lo < 0.0:
        z1 = brent(ROOT_H, k_lo, k_peak, h_lo, h_peak, 0.0, 1.0, sigma1, c, J, r)
        n = 1
    if h_hi < 0.0:
        zb = brent(ROOT_H, k_peak, k_top, h_peak, h_hi, 0.0, 1.0, sigma1, c, J, r)
        if n == 0:
            z1 = zb
        else:
            z2 = zb
        n += 1
    return n, z1, z2


@njit(**JIT)
def _gap_is_zero(gap, k, sk, a, sa, sigma1, c, J, r):
    """|F(D) - F(k)| at rounding level (a turning point exactly on a critical point)."""
    u = abs((a - k) * (a + k))
    return abs(gap) <= SEPARATRIX_ULPS * EPS * u * energy_bracket_scale(k, sk, a, sa, sigma1, c, J, r)


@njit(**JIT)
def classify(a, sigma1, c, J, r, ncrit, z1, z2):
    """Regime of the orbit from rest at a = |D| > 0 and its curvature range.

    Returns (regime, k_lo, k_hi, crossing): for an oscillation the turning points
    (crossing: the orbit is [-a, a], J = 0); for a kink [a, 1/r]; for a separatrix
    the range up to the critical point approached; for an equilibrium [a, a].
    """
    sa = root_one_minus_sq(r * a)
    fa = force(a, sa, sigma1, c, J, r)
    if force_is_zero(fa, a, sa, sigma1, c, J, r):
        return EQUILIBRIUM, a, a, False
    inv_r = 1.0 / r
    # Segment ends 0 < z1 < z2 < 1/r; F is monotone between consecutive ends and its
    # direction alternates from one segment to the next.
    ends = (0.0, z1 if ncrit > 0 else inv_r, z2 if ncrit > 1 else inv_r, inv_r)
    nseg = ncrit + 1
    seg = 0
    while seg < nseg - 1 and a > ends[seg + 1]:
        seg += 1
    k_mid0 = 0.5 * ends[1]
    rising0 = _target(ROOT_H, k_mid0, 0.0, 1.0, sigma1, c, J, r) > 0.0
    rising_seg = rising0 if seg % 2 == 0 else not rising0
    if rising_seg != (fa > 0.0):
        # a sits on a segment end to within the end's rounding: trust the sign of f(a)
        if a - ends[seg] < ends[seg + 1] - a:
            seg = max(seg - 1, 0)
        else:
            seg = min(seg + 1, nseg - 1)
    if fa < 0.0:
        # F falls to the right of a: the curvature grows. Every other segment rises.
        for j in range(seg + 1, nseg, 2):
            e = ends[j + 1]
            se = root_one_minus_sq(r * e) if j + 1 < nseg else 0.0
            gap = energy_gap(e, se, a, sa, sigma1, c, J, r)
            if _gap_is_zero(gap, e, se, a, sa, sigma1, c, J, r):
                if j + 1 < nseg:
                    return SEPARATRIX, a, e, False
                return KINK, a, inv_r, False        # reaches r k = 1 with zero speed
            if gap < 0.0:
                lo = ends[j]
                slo = root_one_minus_sq(r * lo)
                blo = energy_bracket(lo, slo, a, sa, sigma1, c, J, r)
                bhi = energy_bracket(e, se, a, sa, sigma1, c, J, r)
                return OSCILLATION, a, brent(ROOT_B, lo, e, blo, bhi, a, sa, sigma1, c, J, r), False
        return KINK, a, inv_r, False
    # F rises to the right of a: the curvature shrinks. Segment seg is passed to its
    # left end; on the next one to the left F climbs as kappa falls towards its left end.
    j = seg
    while j > 0:
        j -= 1
        e = ends[j]
        hi = ends[j + 1]
        shi = root_one_minus_sq(r * hi)
        if j == 0 and J != 0.0:
            # the wall J^2/(2k^2): halve k until F climbs above F(D) (bounded: F -> inf)
            lo = hi
            for _ in range(2100):
                lo *= 0.5
                slo = root_one_minus_sq(r * lo)
                if energy_gap(lo, slo, a, sa, sigma1, c, J, r) < 0.0:
                    break
            blo = energy_bracket(lo, slo, a, sa, sigma1, c, J, r)
            bhi = energy_bracket(hi, shi, a, sa, sigma1, c, J, r)
            return OSCILLATION, brent(ROOT_B, lo, hi, blo, bhi, a, sa, sigma1, c, J, r), a, False
        se = root_one_minus_sq(r * e)
        gap = energy_gap(e, se, a, sa, sigma1, c, J, r)
        if _gap_is_zero(gap, e, se, a, sa, sigma1, c, J, r):
            return SEPARATRIX, e, a, False
        if gap < 0.0:
            blo = energy_bracket(e, se, a, sa, sigma1, c, J, r)
            bhi = energy_bracket(hi, shi, a, sa, sigma1, c, J, r)
            return OSCILLATION, brent(ROOT_B, e, hi, blo, bhi, a, sa, sigma1, c, J, r), a, False
        j -= 1          # F falls again towards the next end on the left
    # reached kappa = 0 with F(0) < F(D) (J = 0): the orbit crosses zero, symmetric in k
    return OSCILLATION, -a, a, True


@njit(**JIT)
def saddle(sigma1, c, J, r, ncrit, z1, z2):
    """The maximum z of F in (0, 1/r) and lambda = sqrt(-f'(z)), or (nan, nan).

    Only sigma1 > 0 makes one: the last zero of h = f/k, where h falls (critical_points).
    """
    if sigma1 <= 0.0 or ncrit == 0:
        return np.nan, np.nan
    z = z2 if ncrit == 2 else z1
    # f'(z) = h(z) + 2 z^2 dh/d(k^2) = 2 z^2 dh/d(k^2) at a zero of h
    lam2 = -2.0 * z * z * reduced_force_slope(z, root_one_minus_sq(r * z), sigma1, c, J, r)
    if not lam2 > 0.0:
        return np.nan, np.nan
    return z, math.sqrt(lam2)


