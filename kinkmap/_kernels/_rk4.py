"""Classical fourth-order Runge-Kutta for Eq. 9: the seed's fixed step, and a controlled mode.

Fixed step (``rk4_point``, ``rk4_batch``, ``rk4_trajectory``): RK4 on (kappa, kappa') with
step h in arclength.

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

Controlled (``rk4c_point``, ``rk4c_batch``, ``rk4c_trajectory``): the same RK4 stages on
(x, y, p, s) = (r kappa, sqrt(1 - r^2 kappa^2), kappa', s) in the Sundman time tau,
ds = y dtau, where the kink limit is a simple zero of y and every right-hand side is smooth
(see the section below). Steps by step doubling: one step of 2h against two of h, the
estimate |two - one| / 15 of each component held below rtol times its change over the
step (at least MOTION_FLOOR of its size), the Richardson value two + (two - one) / 15
continued. Turning points (p = 0), the kink (y = 0) and, for J = 0, the crossing of
kappa = 0 (x = 0) are located on cubic Hermite interpolants in tau of each half step. f is
odd for J = 0, so a crossing orbit is symmetric about kappa = 0 and its period is four
times the arclength to the crossing: the orbit is never integrated into a turning point
at -D next to a maximum of F (near the kink boundary with r|D| near 1), where the energy
error of every step moves the turning point by about that error / f, and the period with
it (2.4e-4 off at rtol 1e-9 on the benchmark grid when the period was twice the arclength
to the turning point). The global error is proportional to rtol; per double step it is
O(h^5) (tests/test_rk4.py fits both).
"""

import math

import numpy as np
from numba import njit

from .._codes import EQUILIBRIUM, INVALID, KINK, OSCILLATION, UNRESOLVED
from ._batch import batch_functions, block_span, params_at
from ._classify import in_domain, is_equilibrium
from ._model import EPS, JIT, TWO_PI, force, root_one_minus_sq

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


# ------------------------------------------------------------------ the controlled mode
# Eq. 9 in the variables x = r kappa = sin(theta), y = sqrt(1 - r^2 kappa^2) = cos(theta),
# p = kappa' and the Sundman time tau with ds = y dtau. In them the traction term is
# y (2 pi sigma1/(r k))(1 - 1/y) = -2 pi sigma1 x/(1 + y), smooth at the kink limit y = 0,
# and the limit is reached at a simple zero of y(tau) (dy/dtau = -r p x): the square-root
# cusp of F at r|kappa| = 1 is gone, so s_kink keeps RK4's order. Away from the limit
# y = 1 + O(kappa^2) and the system is Eq. 9 in arclength to leading order.
SAFETY = 0.9                    # step-size controller: h_new = h SAFETY err^(-1/5),
GROW_MAX = 5.0                  # within [1/SHRINK_MAX, GROW_MAX] times h
SHRINK_MAX = 5.0
MAX_STEPS = 2_000_000           # accepted plus rejected double steps per point at most
TINY = 1e-300                   # floor of an error scale (a component exactly zero)
MOTION_FLOOR = 0.03            # error scale floor, relative to a component's size (0.1: 1.1e-8
                                # off on the grid's separatrix bands at rtol 1e-9)
EXTRAPOLATE = True              # continue from the Richardson-extrapolated double step


@njit(**JIT)
def _sundman_rhs(x, y, p, sigma1, c, J, r):
    """d/dtau of (x, y, p, s); the third is -y f(kappa), the traction in its smooth form."""
    k = x / r
    f0 = -c * k + 0.5 * k * k * k
    if J != 0.0:
        f0 -= J * J / (k * k * k)
    return r * p * y, -r * p * x, -y * f0 + TWO_PI * sigma1 * x / (1.0 + y), y


@njit(**JIT)
def _sundman_step(x, y, p, s, dx, dy, dp, ds, h, sigma1, c, J, r):
    """One classical RK4 step of length h in tau from (x, y, p, s), slope (dx, ..., ds)."""
    h2 = 0.5 * h
    ax, ay, ap, a_s = _sundman_rhs(x + h2 * dx, y + h2 * dy, p + h2 * dp, sigma1, c, J, r)
    bx, by, bp, b_s = _sundman_rhs(x + h2 * ax, y + h2 * ay, p + h2 * ap, sigma1, c, J, r)
    cx, cy, cp, c_s = _sundman_rhs(x + h * bx, y + h * by, p + h * bp, sigma1, c, J, r)
    h6 = h / 6.0
    return (x + h6 * (dx + 2.0 * ax + 2.0 * bx + cx), y + h6 * (dy + 2.0 * ay + 2.0 * by + cy),
            p + h6 * (dp + 2.0 * ap + 2.0 * bp + cp), s + h6 * (ds + 2.0 * a_s + 2.0 * b_s + c_s))


@njit(**JIT)
def _component_error(u, v, full, rtol):
    """|v - full| / 15, the step-doubling estimate of v's error, against rtol times the
    component's change over the step |v - u|, but no less than ``MOTION_FLOOR`` times its
    size max(|u|, |v|)."""
    scale = max(abs(v - u), MOTION_FLOOR * max(abs(u), abs(v)), TINY)
    return abs(v - full) / (15.0 * rtol * scale)


@njit(**JIT)
def _event(f0, f1, d0, d1, h):
    """Fraction of the step where the Hermite cubic of f crosses zero, or 2 if f keeps its
    sign (f0 > 0 >= f1 or f0 < 0 <= f1 is a crossing)."""
    if (f0 > 0.0 and f1 <= 0.0) or (f0 < 0.0 and f1 >= 0.0):
        return _turning_fraction(f0, f1, d0, d1, h)
    return 2.0


@njit(**JIT)
def _initial_step(D, acc, rtol):
    """A first double step in tau: rtol^(1/5) of the time to move |D| at the start's
    acceleration ``acc`` (the controller corrects it within a few steps)."""
    scale = math.sqrt(abs(D) / abs(acc)) if acc != 0.0 else 1.0
    return min(max(rtol ** 0.2, 1e-3) * scale, 1.0)


@njit(**JIT)
def _sundman_double(x, y, p, s, dx, dy, dp, ds, H, rtol, sigma1, c, J, r, half_out):
    """A double step H by step doubling: returns (error norm, x, y, p, s at the end);
    ``half_out`` receives the state at H/2. NaN error if a state is not finite or, for
    J > 0, crosses the wall x = 0."""
    fx, fy, fp, fs = _sundman_step(x, y, p, s, dx, dy, dp, ds, H, sigma1, c, J, r)
    h = 0.5 * H
    mx, my, mp, ms = _sundman_step(x, y, p, s, dx, dy, dp, ds, h, sigma1, c, J, r)
    half_out[0], half_out[1], half_out[2], half_out[3] = mx, my, mp, ms
    ex, ey, ep, es = _sundman_rhs(mx, my, mp, sigma1, c, J, r)
    vx, vy, vp, vs = _sundman_step(mx, my, mp, ms, ex, ey, ep, es, h, sigma1, c, J, r)
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(vp) and math.isfinite(vs)
            and math.isfinite(mx) and math.isfinite(fx)):
        return np.nan, vx, vy, vp, vs
    if J != 0.0 and not ((mx > 0.0) == (x > 0.0) and (vx > 0.0) == (x > 0.0)):
        return np.nan, vx, vy, vp, vs
    err = max(_component_error(x, vx, fx, rtol), _component_error(y, vy, fy, rtol),
              _component_error(p, vp, fp, rtol), _component_error(s, vs, fs, rtol))
    if EXTRAPOLATE:
        vx += (vx - fx) / 15.0
        vy += (vy - fy) / 15.0
        vp += (vp - fp) / 15.0
        vs += (vs - fs) / 15.0
    return err, vx, vy, vp, vs


@njit(**JIT)
def _kappa_at(x0, x1, y0, y1, dx0, dx1, dy0, dy1, h, t, r):
    """kappa at fraction t of a step from the Hermite cubics of x = r kappa and y: from x
    where |x| <= |y|, else from y as sqrt(1 - y^2) (next to the limit x is flat in tau and
    its cubic loses the digits that y keeps)."""
    x = hermite(x0, x1, dx0, dx1, h, t)
    y = hermite(y0, y1, dy0, dy1, h, t)
    if abs(x) <= abs(y):
        return x / r
    ya = min(abs(y), 1.0)
    return math.copysign(math.sqrt((1.0 - ya) * (1.0 + ya)), x) / r


@njit(**JIT)
def rk4c_point(D, sigma1, c, J, r, rtol, s_max, out, stats):
    """Controlled RK4 outputs for one point; ``out`` = (period, s_kink, kappa_min,
    kappa_max), ``stats`` = (accepted, rejected) double steps.

    Returns the regime code (oscillation, kink, equilibrium or unresolved).
    """
    out[0] = np.nan
    out[1] = np.nan
    out[2] = D
    out[3] = D
    stats[0] = 0.0
    stats[1] = 0.0
    if is_equilibrium(D, sigma1, c, J, r):
        return EQUILIBRIUM
    half = np.empty(4)
    x, y, p, s = r * D, root_one_minus_sq(r * D), 0.0, 0.0
    dx, dy, dp, ds = _sundman_rhs(x, y, p, sigma1, c, J, r)
    H = _initial_step(D, dp, rtol)
    for _ in range(MAX_STEPS):
        if s >= s_max:
            return UNRESOLVED
        err, vx, vy, vp, vs = _sundman_double(x, y, p, s, dx, dy, dp, ds, H, rtol,
                                              sigma1, c, J, r, half)
        if not err <= 1.0:
            stats[1] += 1.0
            H *= max(1.0 / SHRINK_MAX, SAFETY * err ** -0.2) if err > 1.0 else 1.0 / SHRINK_MAX
            if not H > 0.0:
                return UNRESOLVED
            continue
        stats[0] += 1.0
        mx, my, mp, ms = half[0], half[1], half[2], half[3]
        ex, ey, ep, es = _sundman_rhs(mx, my, mp, sigma1, c, J, r)
        wx, wy, wp, ws = _sundman_rhs(vx, vy, vp, sigma1, c, J, r)
        h = 0.5 * H
        # the first event (turning point p = 0, kink limit y = 0) in either half step, on
        # the cubic Hermite interpolants in tau
        for j in range(2):
            if j == 0:
                a = (x, y, p, s, dx, dy, dp, ds)
                b = (mx, my, mp, ms, ex, ey, ep, es)
            else:
                a = (mx, my, mp, ms, ex, ey, ep, es)
                b = (vx, vy, vp, vs, wx, wy, wp, ws)
            t_turn = _event(a[2], b[2], a[6], b[6], h)
            t_kink = _event(a[1], b[1], a[5], b[5], h) if a[1] > 0.0 else 2.0
            # J = 0: f is odd, so an orbit that crosses kappa = 0 is symmetric about it
            # and its period is four times the arclength to the crossing
            t_zero = _event(a[0], b[0], a[4], b[4], h) if J == 0.0 else 2.0
            t = min(t_turn, t_kink, t_zero)
            if t <= 1.0:
                s_at = hermite(a[3], b[3], a[7], b[7], h, t)
                if t_zero <= t_turn and t_zero <= t_kink:
                    out[0] = 4.0 * s_at
                    out[2] = -abs(D)
                    out[3] = abs(D)
                    return OSCILLATION
                k_at = _kappa_at(a[0], b[0], a[1], b[1], a[4], b[4], a[5], b[5], h, t, r)
                if t_turn <= t_kink:
                    out[0] = 2.0 * s_at
                    out[2] = min(D, k_at)
                    out[3] = max(D, k_at)
                    return OSCILLATION
                out[1] = s_at
                if k_at > 0.0:
                    out[3] = 1.0 / r
                else:
                    out[2] = -1.0 / r
                return KINK
        x, y, p, s, dx, dy, dp, ds = vx, vy, vp, vs, wx, wy, wp, ws
        H *= min(GROW_MAX, SAFETY * err ** -0.2) if err > 0.0 else GROW_MAX
    return UNRESOLVED


@njit(**JIT)
def _rk4c_block(b, D, sigma1, c, J, r, rtol, s_max, regime, omega, s_kink, kappa_min,
                kappa_max, steps):
    """The points of block b (see ``_batch``); steps: double steps tried per point."""
    out = np.empty(4)
    stats = np.empty(2)
    start, stop = block_span(b, regime.size)
    for i in range(start, stop):
        Di, s1i, ci, Ji, ri = params_at(i, D, sigma1, c, J, r)
        if not in_domain(Di, s1i, ci, Ji, ri):
            regime[i] = INVALID
            omega[i] = np.nan
            s_kink[i] = np.nan
            kappa_min[i] = np.nan
            kappa_max[i] = np.nan
            steps[i] = 0.0
            continue
        code = rk4c_point(Di, s1i, ci, Ji, ri, rtol, s_max, out, stats)
        regime[i] = code
        omega[i] = 2.0 * math.pi / out[0]
        s_kink[i] = out[1]
        resolved = code != UNRESOLVED
        kappa_min[i] = out[2] if resolved else np.nan
        kappa_max[i] = out[3] if resolved else np.nan
        steps[i] = stats[0] + stats[1]


rk4c_batch, rk4c_batch_serial = batch_functions(
    _rk4c_block, "rk4c_batch",
    """Controlled RK4 (step doubling in the Sundman time) over flat parameter arrays.

    D, sigma1, c, J, r: float64 arrays (length n, or 1 for a constant); rtol the
    relative tolerance per step and s_max the arclength budget. Written, length n each:
    regime (int8 codes of ``_codes``), omega, s_kink, kappa_min, kappa_max (NaN where
    unresolved), steps (double steps tried, accepted or not: the work).
    """)


@njit(**JIT)
def _sample_fraction(s0, s1, d0, d1, h, target, t_hi):
    """Fraction t in [0, t_hi] where the Hermite cubic of s(tau) equals target, by
    bisection (s increases on [0, t_hi]: up to the kink limit, where ds/dtau = 0)."""
    lo, hi = 0.0, t_hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if hermite(s0, s1, d0, d1, h, mid) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(**JIT)
def rk4c_trajectory(D, sigma1, c, J, r, rtol, s_out, kappa_out, dkappa_out):
    """kappa(s), kappa'(s) at sorted s_out >= 0 by the controlled RK4 (Sundman time).

    Between steps the state is the cubic Hermite interpolant in tau; a sample's tau is
    the root of the (increasing) interpolant of s. Samples past the kink limit are NaN.
    Returns the kink arclength (NaN if none within s_out[-1]).
    """
    n = s_out.size
    for i in range(n):
        kappa_out[i] = np.nan
        dkappa_out[i] = np.nan
    half = np.empty(4)
    x, y, p, s = r * D, root_one_minus_sq(r * D), 0.0, 0.0
    i = 0
    while i < n and s_out[i] == 0.0:
        kappa_out[i] = D
        dkappa_out[i] = 0.0
        i += 1
    if is_equilibrium(D, sigma1, c, J, r):
        for j in range(i, n):
            kappa_out[j] = D
            dkappa_out[j] = 0.0
        return np.nan
    dx, dy, dp, ds = _sundman_rhs(x, y, p, sigma1, c, J, r)
    H = _initial_step(D, dp, rtol)
    for _ in range(MAX_STEPS):
        if i >= n:
            return np.nan
        err, vx, vy, vp, vs = _sundman_double(x, y, p, s, dx, dy, dp, ds, H, rtol,
                                              sigma1, c, J, r, half)
        if not err <= 1.0:
            H *= max(1.0 / SHRINK_MAX, SAFETY * err ** -0.2) if err > 1.0 else 1.0 / SHRINK_MAX
            if not H > 0.0:
                return np.nan           # the rest stays NaN
            continue
        mx, my, mp, ms = half[0], half[1], half[2], half[3]
        ex, ey, ep, es = _sundman_rhs(mx, my, mp, sigma1, c, J, r)
        wx, wy, wp, ws = _sundman_rhs(vx, vy, vp, sigma1, c, J, r)
        h = 0.5 * H
        for j in range(2):
            if j == 0:
                a = (x, y, p, s, dx, dy, dp, ds)
                b = (mx, my, mp, ms, ex, ey, ep, es)
            else:
                a = (mx, my, mp, ms, ex, ey, ep, es)
                b = (vx, vy, vp, vs, wx, wy, wp, ws)
            t_kink = _event(a[1], b[1], a[5], b[5], h) if a[1] > 0.0 else 2.0
            s_end = b[3] if t_kink > 1.0 else hermite(a[3], b[3], a[7], b[7], h, t_kink)
            while i < n and s_out[i] <= s_end:
                t = _sample_fraction(a[3], b[3], a[7], b[7], h, s_out[i], min(t_kink, 1.0))
                kappa_out[i] = _kappa_at(a[0], b[0], a[1], b[1], a[4], b[4], a[5], b[5], h, t, r)
                dkappa_out[i] = hermite(a[2], b[2], a[6], b[6], h, t)
                i += 1
            if t_kink <= 1.0:
                return s_end
        x, y, p, s, dx, dy, dp, ds = vx, vy, vp, vs, wx, wy, wp, ws
        H *= min(GROW_MAX, SAFETY * err ** -0.2) if err > 0.0 else GROW_MAX
    return np.nan
