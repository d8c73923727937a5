"""The exact method: Eq. 9 solved by energy conservation and quadrature.

From rest at D, kappa'^2/2 + F(kappa) = F(D) (docs/model.md); the classifier
(``_classify``) finds the regime and the curvature range from F alone. Periods and kink
arclengths are then integrals of dk / sqrt(2 (F(D) - F(k))), whose inverse-square-root
endpoint singularities are removed by substitutions:

* oscillation between k1 and k2: k = k1 + (k2-k1) sin^2(theta/2), giving a smooth,
  even, periodic integrand in theta (the trapezoidal rule is spectrally accurate; it is
  refined by doubling, which reuses every node);
* kink path: split into segments whose substitutions remove its endpoint
  singularities and resolve its slow parts (kink_segments). By default k = cos(phi)/r
  with phi = phi_D (1 - t^2), which removes both the turning point at D and the
  square-root cusp of F at r k = 1, leaving a smooth even integrand in t. Where the orbit
  creeps away from an unstable equilibrium (kappa = 0 for r D < 1/16, or a maximum z of
  F just behind D) it starts with k = z + (D - z) cosh(u); where it grazes a maximum z of
  F ahead (next to the kink boundary for sigma1 > 0) it passes z by k = z -/+ w sinh(v),
  w the width of the logarithmic peak of ds/dk. Each segment takes Gauss-Legendre rules
  doubled until they agree. A single t path does not resolve those slow parts (it is
  21 % off for D ~ 1e-8, 26 % at 1e-6 from the sigma1 > 0 kink boundary), and a path in
  s_k = sin(phi) converges 1.5x slower than one in phi.

Kernels work with |D| (F is even in k) and mirror the curvature range at the end.
"""

import math

import numpy as np
from numba import njit

from .._codes import INVALID, KINK, OSCILLATION, SEPARATRIX
from ._batch import batch_functions, block_span, params_at
from ._classify import (
    ROOT_B_PHI, brent, classify, critical_points, in_domain, saddle,
)
from ._model import (
    EPS, JIT, TWO_PI, energy_bracket, energy_bracket_cusp, energy_bracket_scale, energy_gap,
    force, force_scale, log1p_ratio, root_one_minus_sq,
)
from ._quadrature import GL_LEVELS, GL_NODES, GL_OFFSETS, GL_WEIGHTS

TRAPEZOID_START = 8          # intervals of the first trapezoidal rule; doubled up to the cap
TRAPEZOID_LEVELS = 12        # 8 * 2**11 = 16384 intervals at most
LOOSEST_AGREEMENT = 1e-8     # two quadrature levels never count as converged further apart
NOISE_FLOOR = 1e-8           # level differences this small that grow again are rounding noise

# Substitutions k(v) for the segments of a kink path (kink_segments) or of a half-orbit
# next to a saddle or the cusp (_segmented_period).
SPLIT_RK = 0.5               # r k where a kink path started on COSH about 0 goes on to END
SPLIT_PHI = math.acos(SPLIT_RK)
COSH_START_RD = 1.0 / 16.0   # below this r D a kink path starts on k = D cosh(u)
PATH_PHI = 0                 # t in [0, 1]: k = cos(phi0 + delta t^2) / r
PATH_COSH = 1                # u: k = z + (D - z) cosh(u), z = 0 or a saddle of F
PATH_T2 = 2                  # t in [0, 1]: k = D + (m - D) t^2
PATH_SINH_DOWN = 3           # v: k = z - w sinh(v), z a saddle of F
PATH_SINH_UP = 4             # v: k = z + w sinh(v)
PATH_END = 5                 # phi: k = cos(phi) / r
SADDLE_NEAR = 1.0 / 16.0     # a saddle this close (relative to the orbit) gets its own map
# The rounding terms of rel_error (_saddle_noise, _start_noise) are orders of magnitude:
# against mpmath (benchmarks/reference_sample.py) the errors they bound reach 1.1 times
# the bare term, so each is counted twice.
ROUNDING_SAFETY = 2.0
# Below this agreement the 8- and 16-node rules of a PHI kink path seldom agree (6 % of
# the paths of the c = 0.01 map at rtol 1e-10, 3 % at 1e-12), so they start at 16 nodes.
PHI_FIRST_ACCEPT = 1e-6


@njit(**JIT)
def _crossing_integrand(cos_theta, a, sa, sigma1, c, r):
    """ds/dtheta on the crossing orbit, k = a cos(theta), theta in [0, pi/2] (J = 0)."""
    k = a * cos_theta
    sk = root_one_minus_sq(r * k)
    b = energy_bracket(k, sk, a, sa, sigma1, c, 0.0, r)
    return 1.0 / math.sqrt(2.0 * abs(b))


@njit(**JIT)
def _well_integrand(sin2, cos2, a, sa, k1, k2, sigma1, c, J, r):
    """ds/dtheta on k = k1 + (k2 - k1) sin^2(theta/2); sin2, cos2 = sin^2, cos^2(theta/2)."""
    delta = k2 - k1
    if sin2 < 0.5:
        k = k1 + delta * sin2
        a_plus_k = (a + k1) + delta * sin2   # exact near k1 = -a (crossing orbit), not a + k
    else:
        k = k2 - delta * cos2
        a_plus_k = (a + k2) - delta * cos2
    far = delta * sin2 if a == k2 else delta * cos2      # distance to the far turning point
    sk = root_one_minus_sq(r * k)
    b = energy_bracket(k, sk, a, sa, sigma1, c, J, r)
    den = 2.0 * a_plus_k * abs(b)
    if den <= 0.0:
        den = 1e-300
    return math.sqrt(far / den)


def _trapezoid_fractions(levels):
    """Node positions x in [0, 1] of the nested trapezoidal rules, level by level:
    level 0 is the TRAPEZOID_START-interval rule x = j/N, j = 0..N (the ends first);
    level L > 0 adds the midpoints (j + 1/2)/n, n = TRAPEZOID_START * 2**(L-1), which with
    the earlier levels is the 2n-interval rule."""
    parts, offsets = [], [0]
    for level in range(levels):
        if level == 0:
            inner = np.arange(1, TRAPEZOID_START) / TRAPEZOID_START
            x = np.concatenate(([0.0, 1.0], inner))
        else:
            n = TRAPEZOID_START * 2 ** (level - 1)
            x = (np.arange(n) + 0.5) / n
        parts.append(x)
        offsets.append(offsets[-1] + x.size)
    return np.concatenate(parts), np.array(offsets, dtype=np.int64)


# Trigonometry of the first levels' nodes, tabulated once (levels beyond compute it).
TABLE_LEVELS = 6
_X, NODE_OFFSETS = _trapezoid_fractions(TABLE_LEVELS)
CROSS_COS = np.cos(0.5 * np.pi * _X)          # crossing: theta = (pi/2) x
WELL_SIN2 = np.sin(0.5 * np.pi * _X) ** 2     # well: theta = pi x, sin^2(theta/2)
WELL_COS2 = np.cos(0.5 * np.pi * _X) ** 2


@njit(**JIT)
def _node_value(kind, j, a, sa, k1, k2, sigma1, c, J, r):
    """The integrand at the tabulated node j (see _level_sum)."""
    if kind == 0:
        return _crossing_integrand(CROSS_COS[j], a, sa, sigma1, c, r)
    return _well_integrand(WELL_SIN2[j], WELL_COS2[j], a, sa, k1, k2, sigma1, c, J, r)


@njit(**JIT)
def _level_sum(kind, level, a, sa, k1, k2, sigma1, c, J, r):
    """Weighted sum of the integrand over the nodes that level ``level`` adds (see
    _trapezoid_fractions); the ends of level 0 count half.

    kind 0: crossing orbit on theta in [0, pi/2]; kind 1: between k1 and k2, theta in
    [0, pi]. There the end at the far turning point e (B(e) = 0) is the limit
    sqrt((k2 - k1) / (2 |f(e)|)) of the integrand, whose formula is 0/0 at e.
    """
    if level == 0:
        total = 0.0
        for j in range(2, NODE_OFFSETS[1]):
            total += _node_value(kind, j, a, sa, k1, k2, sigma1, c, J, r)
        if kind == 0:
            ends = _node_value(0, 0, a, sa, k1, k2, sigma1, c, J, r) \
                + _node_value(0, 1, a, sa, k1, k2, sigma1, c, J, r)
        else:
            e = k1 if a == k2 else k2
            fe = force(e, root_one_minus_sq(r * e), sigma1, c, J, r)
            far_end = math.sqrt((k2 - k1) / max(2.0 * abs(fe), 1e-300))
            near_end = _node_value(1, 1 if a == k2 else 0, a, sa, k1, k2, sigma1, c, J, r)
            ends = far_end + near_end
        return total + 0.5 * ends
    total = 0.0
    if level < TABLE_LEVELS:
        for j in range(NODE_OFFSETS[level], NODE_OFFSETS[level + 1]):
            total += _node_value(kind, j, a, sa, k1, k2, sigma1, c, J, r)
        return total
    n = TRAPEZOID_START * 2 ** (level - 1)
    for j in range(n):
        phi = 0.5 * math.pi * (j + 0.5) / n        # as in the tables
        if kind == 0:
            total += _crossing_integrand(math.cos(phi), a, sa, sigma1, c, r)
        else:
            total += _well_integrand(math.sin(phi) ** 2, math.cos(phi) ** 2,
                                     a, sa, k1, k2, sigma1, c, J, r)
    return total


@njit(**JIT)
def period(a, k1, k2, crossing, sigma1, c, J, r, rtol):
    """Period of kappa(s) and an estimate of its relative error.

    Trapezoidal rule in theta (the integrand is smooth, even and periodic, so the rule
    converges geometrically), doubled (nodes reused): the accepted level costs twice the
    coarser one, where tripling a midpoint rule costs three times. The error of the
    finer level is estimated as diff * q: diff the relative change between the last two
    levels and q = diff / (previous diff), capped at 1, the observed contraction (for a
    geometric rate each doubling contracts the error by the square of the previous
    contraction, so the estimate is conservative). A single agreement is not trusted:
    next to the cusp of F at r|k| = 1 (r|D| near 1, or a turning point near it for
    sigma1 < 0) two under-resolved levels agree to 1e-7 while both are off by
    1e-10..1e-7, where a rule that trusted one agreement (error = diff^2) would claim
    1e-14.
    """
    sa = root_one_minus_sq(r * a)
    if crossing:
        kind, width, factor = 0, 0.5 * math.pi, 4.0
    else:
        kind, width, factor = 1, math.pi, 2.0
    n = TRAPEZOID_START
    total = _level_sum(kind, 0, a, sa, k1, k2, sigma1, c, J, r)
    prev = factor * width * total / n
    err = np.inf
    prev_diff = 0.0
    for level in range(1, TRAPEZOID_LEVELS):
        total += _level_sum(kind, level, a, sa, k1, k2, sigma1, c, J, r)
        n *= 2
        cur = factor * width * total / n
        diff = abs(cur - prev) / abs(cur)
        prev = cur
        est = diff * min(1.0, diff / prev_diff) if prev_diff > 0.0 else diff
        if est <= rtol and diff <= LOOSEST_AGREEMENT:
            return cur, max(est, EPS)
        if 0.0 < prev_diff <= diff <= NOISE_FLOOR:
            # the levels stopped converging: rounding in F(D) - F(k) (a narrow orbit next
            # to a stable equilibrium) grows with the nodes crowding the turning points
            return cur, diff
        prev_diff = diff
        err = diff
    return prev, err


@njit(**JIT)
def _phi_integrand(t, a, sa, phi0, delta, sigma1, c, J, r):
    """d s / d t on k = cos(phi0 + delta t^2) / r from the turning point a = cos(phi0)/r.

    phi = arccos(r k) is the variable in which F is smooth up to its square-root cusp at
    r k = 1 (phi = 0), and t^2 removes the turning point. a - k = (2/r) sin(mid) sin(x)
    with x = |phi - phi0|/2 and mid = (phi + phi0)/2 = min(phi, phi0) + x, so that
    neither factor cancels. delta = -phi_a: the kink path up to 1/r; delta > 0: from a
    turning point next to the cusp down into the orbit.
    """
    phi = phi0 + delta * t * t
    cos_phi = math.cos(phi)
    k = cos_phi / r
    sk = math.sin(phi)
    x = 0.5 * abs(delta) * t * t
    sin_x = math.sin(x)
    sinc = sin_x / x if x > 1e-8 else 1.0 - x * x / 6.0
    if delta < 0.0:
        sin_lo, cos_lo = sk, cos_phi
        b = energy_bracket(k, sk, a, sa, sigma1, c, J, r)
    else:                                    # a turning point next to the cusp
        sin_lo, cos_lo = math.sin(phi0), math.cos(phi0)
        b = energy_bracket_cusp(k, sk, a, sa, sigma1, c, J, r)
    # sin(mid) = sin(lo + x), a sum of non-negative terms (lo + x <= pi/2)
    sin_mid = sin_lo * math.sqrt((1.0 - sin_x) * (1.0 + sin_x)) + cos_lo * sin_x
    span = abs(delta)
    den = (2.0 * span / r) * sin_mid * sinc * (a + k) * abs(b)
    if den <= 0.0:
        den = 1e-300
    return (2.0 * span * sk / r) / math.sqrt(den)


@njit(**JIT)
def _kink_phi_integrand(t, a, sa, phi0, scale, sigma1, c, J, r):
    """_phi_integrand on the kink path (delta = -phi0: from the turning point a, where
    cos(phi0) = r a and sin(phi0) = sa, up to 1/r), with B(k) of _model.energy_bracket
    written out so that one sine and three divisions serve a node (the general form takes
    three sines and eight divisions, whose latency is most of a node's time).

    phi = phi0 - 2x, x = phi0 t^2 / 2: cos(phi), sin(phi) and sin(mid) = sin(phi0 - x)
    follow from sin(x), cos(x) by the addition theorems (sin(phi) cancels as phi -> 0,
    relative rounding ~ EPS phi0 / phi: below phi0 / 16 it is taken directly). With
    P = sin(mid) sin(x) (a + k) = r (k - a)(k + a) / 2 > 0, free of cancellation,
    log1p's argument of B is y = 2 r P / ((sa + sk)(1 + sk)) and its traction term
    2 pi sigma1 r log1p(y) / (y (sa + sk)(1 + sk)) = pi sigma1 log1p(y) / P; and
    ds/dt = (phi0 / sqrt(r)) t sin(phi) / sqrt(P |B|), ``scale`` = phi0 / sqrt(r).
    """
    ra = r * a
    x = 0.5 * phi0 * t * t
    sin_x = math.sin(x)
    cos2_x = (1.0 - sin_x) * (1.0 + sin_x)
    cos_x = math.sqrt(cos2_x)
    sin_2x = 2.0 * sin_x * cos_x
    cos_2x = cos2_x - sin_x * sin_x
    rk = ra * cos_2x + sa * sin_2x                   # cos(phi) = r k
    if phi0 - 2.0 * x < 0.0625 * phi0:
        sk = math.sin(phi0 - 2.0 * x)
    else:
        sk = sa * cos_2x - ra * sin_2x
    k = rk / r
    sin_mid = sa * cos_x - ra * sin_x                # sin(phi0 - x), phi0 - x >= phi0 / 2
    P = sin_mid * sin_x * (a + k)
    den = (sa + sk) * (1.0 + sk)
    y = 2.0 * r * P / den
    if y < 1e-4:
        trac = TWO_PI * sigma1 * r * log1p_ratio(y) / den
    else:
        trac = math.pi * sigma1 * math.log1p(y) / P
    b = -0.5 * c + 0.125 * (a * a + k * k) - trac
    if J != 0.0:
        b -= 0.5 * J * J / (a * a * k * k)
    g = P * abs(b)
    if g <= 0.0:
        g = 1e-300
    return scale * t * sk / math.sqrt(g)


@njit(**JIT)
def _cosh_path(a, z, u):
    """z + (a - z) cosh(u); for z = 0 without overflow (cosh(u) alone overflows for
    u > 710, reached from a subnormal a)."""
    if z != 0.0:
        return z + (a - z) * math.cosh(u)
    if u < 700.0:
        return a * math.cosh(u)
    return 0.5 * math.exp(math.log(a) + u)


@njit(**JIT)
def _acosh_ratio(m, a):
    """acosh(m / a) for 0 < a <= m / 2, without forming m / a (it may overflow)."""
    inv = a / m
    return math.log(m) - math.log(a) + math.log1p(math.sqrt((1.0 - inv) * (1.0 + inv)))


@njit(**JIT)
def path_k(kind, v, a, p0, p1, r):
    """The curvature k at the variable v of a kink-path segment (see kink_segments)."""
    if kind == PATH_PHI:
        return math.cos(p0 + p1 * v * v) / r
    if kind == PATH_COSH:
        return _cosh_path(a, p0, v)
    if kind == PATH_T2:
        return a + (p0 - a) * v * v
    if kind == PATH_SINH_DOWN:
        return p0 - p1 * math.sinh(v)
    if kind == PATH_SINH_UP:
        return p0 + p1 * math.sinh(v)
    return math.cos(v) / r


@njit(**JIT)
def path_integrand(kind, v, a, sa, p0, p1, sigma1, c, J, r):
    """|d s / d v| on one segment of a kink path (kink_segments) or of a half-orbit next
    to a saddle or the cusp (_segmented_period), starting from the turning point a.

    ds = |dk| / sqrt(2 G(k)), G(k) = F(a) - F(k) = (a - k)(a + k) B(k) > 0 on the path
    (B < 0 where k > a, B > 0 where k < a). Where k is near a the substitution cancels
    k - a by hand (signs below for k > a):

    * PHI, k = cos(p0 + p1 t^2)/r, p0 = arccos(r a): see _phi_integrand;
    * COSH, k = p0 + (a - p0) cosh(u) with k - a = 2 (a - p0) sinh^2(u/2):
      ds/du = cosh(u/2) sqrt((a - p0) / ((k + a)(-B(k)))), = 1/sqrt(-2 B(k)) for p0 = 0;
    * T2, k = a + (p0 - a) t^2: ds/dt = sqrt(2 (p0 - a) / ((a + k)(-B(k))));

    the others keep k - a >= (saddle - a)/2 and use G = (a - k)(a + k) B directly:

    * SINH_DOWN / SINH_UP, k = p0 -/+ p1 sinh(v) around a saddle p0 of F with
      G ~ eps + lambda^2 (k - p0)^2 / 2, p1 = sqrt(2 eps)/lambda: ds/dv ~ 1/lambda,
      smooth however close the path grazes the saddle;
    * END, k = cos(phi)/r: removes the square-root cusp of F at r k = 1.
    """
    if kind == PATH_PHI:
        return _phi_integrand(v, a, sa, p0, p1, sigma1, c, J, r)
    k = path_k(kind, v, a, p0, p1, r)
    sk = math.sin(v) if kind == PATH_END else root_one_minus_sq(r * k)
    b = energy_bracket(k, sk, a, sa, sigma1, c, J, r)
    # |.|: the same maps serve half-orbits that run down from a (k < a, B > 0)
    if kind == PATH_COSH:
        if p0 == 0.0:
            return 1.0 / math.sqrt(max(2.0 * abs(b), 1e-300))
        return math.cosh(0.5 * v) * math.sqrt(abs(a - p0) / max((k + a) * abs(b), 1e-300))
    if kind == PATH_T2:
        return math.sqrt(2.0 * abs(p0 - a) / max((a + k) * abs(b), 1e-300))
    gap2 = max(2.0 * (k - a) * (k + a) * -b, 1e-300)
    if kind == PATH_END:
        return sk / (r * math.sqrt(gap2))
    return p1 * math.cosh(v) / math.sqrt(gap2)


@njit(**JIT)
def _bracket_noise(k, a, sigma1, c, J, r):
    """Relative rounding error of B(k) (so of G(k) = F(a) - F(k)): B is a small
    difference of O(1) terms near a saddle of F."""
    sk = root_one_minus_sq(r * k)
    sa = root_one_minus_sq(r * a)
    b = energy_bracket(k, sk, a, sa, sigma1, c, J, r)
    return 2.0 * EPS * energy_bracket_scale(k, sk, a, sa, sigma1, c, J, r) / max(abs(b), 1e-300)


@njit(**JIT)
def _saddle_noise(k, z, a, sigma1, c, J, r):
    """Relative rounding that moves a path next to the saddle z, for the orbit from a.

    k = a: the orbit starts next to z, where B(a) = f(a)/(2a) ~ (a - z) is small; else
    k = z: it passes or turns at k next to z, which G(z) = F(a) - F(z) decides, a small
    difference of O(1) terms. s (period or arclength) ~ ln(1/G)/lambda moves by about
    this noise / lambda.
    """
    return _bracket_noise(a if k == a else z, a, sigma1, c, J, r)


@njit(**JIT)
def kink_segments(a, sigma1, c, J, r, ncrit, z1, z2):
    """The kink path from a to 1/r as up to four segments, each a substitution k(v),
    v in [0, V]; returns (n, kinds, Vs, p0s, p1s) with 4-tuples (unused entries 0).

    "Near" is within SADDLE_NEAR of the path's size; farther away the peaks are broad
    and the paths below resolve them with fewer nodes.

    * a saddle z of F ahead (a < z, sigma1 > 0), w near: [a, m1] by COSH about 0 (if
      m1 > 4 a) or T2, SINH_DOWN over [m1, z] (v runs from V down to 0 as k rises),
      SINH_UP over [z, m2], END over [m2, 1/r]; m1, m2 halfway to z. Near the kink
      boundary the path grazes z and ds/dk has a logarithmic peak of width w; the sinh
      maps resolve it (a single PHI path is 26 % off at 1e-6 from the boundary);
    * a saddle just behind (z < a, a - z near): COSH about z to halfway to 1/r,
      then END: the orbit creeps away from the saddle for ~ln(1/(a - z)) (a single PHI
      path is 19 % off at 1e-8 from that boundary);
    * otherwise, r a < COSH_START_RD: COSH about 0 to r k = SPLIT_RK, where the orbit creeps
      away from kappa = 0 for ~ln(1/a), then END;
    * otherwise PHI from phi_a down to 0 (t in [0, 1]).
    """
    z, lam = saddle(sigma1, c, J, r, ncrit, z1, z2)
    top = 1.0 / r
    w = np.nan
    if a < z < top:
        sz = root_one_minus_sq(r * z)
        gap = energy_gap(z, sz, a, root_one_minus_sq(r * a), sigma1, c, J, r)
        # a separatrix (gap 0) is classified as such; keep the width positive regardless
        w = max(math.sqrt(max(2.0 * gap, 0.0)) / lam, EPS * z)
    if w < SADDLE_NEAR * min(z - a, top - z):    # a narrow peak at z (False for nan)
        m1 = 0.5 * (a + z)
        m2 = 0.5 * (z + top)
        if m1 > 4.0 * a:
            kind0, v0 = PATH_COSH, _acosh_ratio(m1, a)
        else:
            kind0, v0 = PATH_T2, 1.0
        return 4, (kind0, PATH_SINH_DOWN, PATH_SINH_UP, PATH_END), \
            (v0, math.asinh((z - m1) / w), math.asinh((m2 - z) / w), math.acos(r * m2)), \
            (m1 if kind0 == PATH_T2 else 0.0, z, z, 0.0), (0.0, w, w, 0.0)
    if z < a and a - z < SADDLE_NEAR * (top - a):
        m = 0.5 * (a + top)
        return 2, (PATH_COSH, PATH_END, 0, 0), \
            (_acosh_ratio(m - z, a - z), math.acos(r * m), 0.0, 0.0), \
            (z, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)
    if r * a < COSH_START_RD:
        return 2, (PATH_COSH, PATH_END, 0, 0), \
            (_acosh_ratio(SPLIT_RK / r, a), SPLIT_PHI, 0.0, 0.0), \
            (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)
    phi_a = math.atan2(root_one_minus_sq(r * a), r * a)
    return 1, (PATH_PHI, 0, 0, 0), (1.0, 0.0, 0.0, 0.0), \
        (phi_a, 0.0, 0.0, 0.0), (-phi_a, 0.0, 0.0, 0.0)


@njit(**JIT)
def _turning_segment(e, m, z, a, sigma1, c, J, r, accept):
    """Integral of ds from the turning point e to m (between e and the orbit's other end)
    and its agreement difference, G measured from e itself (cancellation-free there);
    ``a`` is the start D of the orbit.

    COSH about z if a saddle z lies just beyond e (z == z), PHI if e is next to the cusp
    of F at r k = 1 (where ds/dk varies on the scale 1 - r e), else T2.
    """
    se = root_one_minus_sq(r * e)
    if z == z and e != z:
        return _gl_converged(PATH_COSH, _acosh_ratio(abs(m - z), abs(e - z)), e, se, z, 0.0,
                             sigma1, c, J, r, accept)
    if e > m and 1.0 / r - e < SADDLE_NEAR * (e - m):
        phi_m = math.atan2(root_one_minus_sq(r * m), r * m)
        if e == a:
            phi_e = math.atan2(se, r * e)
        else:
            # the far turning point again, in phi: as a double k it may round to 1/r
            sa = root_one_minus_sq(r * a)
            b_top = energy_bracket_cusp(1.0 / r, 0.0, a, sa, sigma1, c, J, r)
            b_m = energy_bracket(m, root_one_minus_sq(r * m), a, sa, sigma1, c, J, r)
            if (b_top > 0.0) != (b_m > 0.0):
                phi_e = brent(ROOT_B_PHI, 0.0, phi_m, b_top, b_m, a, sa, sigma1, c, J, r)
            else:                                  # rounding: keep the turning point found
                phi_e = math.atan2(se, r * e)
            se = math.sin(phi_e)
            e = math.cos(phi_e) / r
        return _gl_converged(PATH_PHI, 1.0, e, se, phi_e, phi_m - phi_e, sigma1, c, J, r,
                             accept)
    return _gl_converged(PATH_T2, 1.0, e, se, m, 0.0, sigma1, c, J, r, accept)


@njit(**JIT)
def _segmented_period(a, k1, k2, crossing, sigma1, c, J, r, rtol, ncrit, z1, z2):
    """Period of an orbit that passes or turns next to a saddle of F, or turns next to
    its cusp at r k = 1; (nan, nan) for any other orbit (``period`` is faster there).

    Next to a separatrix ds/dtheta has a logarithmic peak at the saddle, next to the
    cusp a peak of width ~ 1 - r k at the turning point; the midpoint rule in theta
    cannot resolve either (1e-5 off at 1e-8 from the Duffing separatrix, 20 % at 1e-12;
    ~2e-8 within 1e-5 of the sigma1 < 0 kink boundary). Instead, with m halfway:

    * crossing orbit (J = 0) over the maximum of F at 0 (lambda^2 = c + pi sigma1 r > 0)
      or turning next to a maximum of F beyond a (sigma1 > 0): the quarter period is
      SINH_UP about 0 over [0, a/2] (width w = sqrt(2 G(0))/lambda, or a) plus the
      turning segment from a down to a/2;
    * one-well orbit [k1, k2]: the turning segments (_turning_segment) from k1 and from
      k2 to m, COSH about a saddle z just beyond a turning point (0 for J = 0, or the
      maximum of F for sigma1 > 0), PHI next to the cusp.

    "Next to" is within SADDLE_NEAR of the orbit's size. The error estimate adds the
    rounding of G(z) = F(D) - F(z) near a saddle, as kink_arclength does.
    """
    accept = min(rtol ** 0.75, LOOSEST_AGREEMENT)
    top = 1.0 / r
    lam2 = c + math.pi * sigma1 * r           # -f'(0) for J = 0
    if crossing:
        m = 0.5 * a
        near_cusp = top - a < SADDLE_NEAR * m
        near_saddle = False
        w = a                                  # no saddle at 0: a near-linear sinh map
        sa = root_one_minus_sq(r * a)
        if lam2 > 0.0:
            lam0 = math.sqrt(lam2)
            gap0 = a * a * energy_bracket(0.0, 1.0, a, sa, sigma1, c, J, r)
            w0 = max(math.sqrt(max(2.0 * gap0, 0.0)) / lam0, EPS * a)
            if w0 < SADDLE_NEAR * a:
                near_saddle, w = True, w0
        # a maximum of F just beyond the turning point a (sigma1 > 0)
        z_hi, lam_hi = np.nan, np.nan
        if sigma1 > 0.0 and ncrit > 0:
            zs, lams = saddle(sigma1, c, J, r, ncrit, z1, z2)
            if zs >= a and zs - a < SADDLE_NEAR * a:
                z_hi, lam_hi = zs, lams
        if not (near_saddle or near_cusp or z_hi == z_hi):
            return np.nan, np.nan
        q1, d1 = _gl_converged(PATH_SINH_UP, math.asinh(m / w), a, sa, 0.0, w,
                               sigma1, c, J, r, accept)
        q2, d2 = _turning_segment(a, m, z_hi, a, sigma1, c, J, r, accept)
        quarter = q1 + q2
        err = q1 * _agreement_error(d1, accept) + q2 * _agreement_error(d2, accept)
        if near_saddle:
            err += _bracket_noise(0.0, a, sigma1, c, J, r) / lam0    # an arclength
        if z_hi == z_hi:
            err += _saddle_noise(a, z_hi, a, sigma1, c, J, r) / lam_hi
        return 4.0 * quarter, max(err / quarter, EPS)
    m = 0.5 * (k1 + k2)
    near = SADDLE_NEAR * (k2 - k1)
    # the saddle just beyond each turning point, if one is that close (nan otherwise)
    z_lo, lam_lo = np.nan, np.nan
    if J == 0.0 and lam2 > 0.0 and k1 < near:
        z_lo, lam_lo = 0.0, math.sqrt(lam2)
    z_hi, lam_hi = np.nan, np.nan
    if sigma1 > 0.0 and ncrit > 0:              # the maximum of F, see saddle
        z = z2 if ncrit == 2 else z1
        if (z <= k1 and k1 - z < near) or (z >= k2 and z - k2 < near):
            zs, lams = saddle(sigma1, c, J, r, ncrit, z1, z2)
            if zs <= k1:
                z_lo, lam_lo = zs, lams
            elif zs >= k2:
                z_hi, lam_hi = zs, lams
    if not (z_lo == z_lo or z_hi == z_hi or top - k2 < SADDLE_NEAR * (k2 - m)):
        return np.nan, np.nan
    h1, d1 = _turning_segment(k1, m, z_lo, a, sigma1, c, J, r, accept)
    h2, d2 = _turning_segment(k2, m, z_hi, a, sigma1, c, J, r, accept)
    half = h1 + h2
    err = h1 * _agreement_error(d1, accept) + h2 * _agreement_error(d2, accept)
    if z_lo == z_lo:
        err += _saddle_noise(k1, z_lo, a, sigma1, c, J, r) / lam_lo   # an arclength
    if z_hi == z_hi:
        err += _saddle_noise(k2, z_hi, a, sigma1, c, J, r) / lam_hi
    return 2.0 * half, max(err / half, EPS)


@njit(**JIT)
def _gl_converged(kind, hi, a, sa, p0, p1, sigma1, c, J, r, accept):
    """Integral of path_integrand over [0, hi] by Gauss-Legendre rules of 8, 16, ... nodes
    until two agree to ``accept``; returns (value, |last difference| relative).

    The PHI and T2 integrands are even in t, so their half rule on [0, 1] is the whole
    rule on [-1, 1] halved; the others use the whole rule mapped onto [0, hi]. A PHI
    path starts at 16 nodes when ``accept`` is below PHI_FIRST_ACCEPT (see there).
    """
    prev = np.nan
    diff = np.inf
    half = 0.5 * hi
    even = kind == PATH_T2
    first = 1 if kind == PATH_PHI and accept < PHI_FIRST_ACCEPT else 0
    scale = p0 / math.sqrt(r)
    for lev in range(first, GL_LEVELS.size):
        total = 0.0
        if kind == PATH_PHI and p1 == -p0:     # the common kink path, for speed
            for j in range(GL_OFFSETS[lev], GL_OFFSETS[lev + 1]):
                total += GL_WEIGHTS[j] * _kink_phi_integrand(GL_NODES[j], a, sa, p0, scale,
                                                             sigma1, c, J, r)
        elif kind == PATH_PHI:
            for j in range(GL_OFFSETS[lev], GL_OFFSETS[lev + 1]):
                total += GL_WEIGHTS[j] * _phi_integrand(GL_NODES[j], a, sa, p0, p1,
                                                        sigma1, c, J, r)
        elif even:
            for j in range(GL_OFFSETS[lev], GL_OFFSETS[lev + 1]):
                total += GL_WEIGHTS[j] * path_integrand(kind, GL_NODES[j], a, sa, p0, p1,
                                                        sigma1, c, J, r)
        else:
            for j in range(GL_OFFSETS[lev], GL_OFFSETS[lev + 1]):
                x = GL_NODES[j]
                total += GL_WEIGHTS[j] * half * (
                    path_integrand(kind, half * (1.0 + x), a, sa, p0, p1, sigma1, c, J, r)
                    + path_integrand(kind, half * (1.0 - x), a, sa, p0, p1, sigma1, c, J, r))
        if lev > first:
            diff = abs(total - prev) / abs(total)
            if diff <= accept:
                return total, diff
        prev = total
    return prev, diff


@njit(**JIT)
def kink_arclength(a, sigma1, c, J, r, rtol, ncrit, z1, z2):
    """Arclength from rest at a to r kappa = 1, and an estimate of its relative error.

    On each segment of the path (kink_segments), Gauss-Legendre rules of 8, 16, ...
    nodes until two agree to rtol**(3/4); the finer rule's error falls at least as the
    4/3 power of the difference (an empirical rate), which is the estimate returned.
    ``ncrit, z1, z2`` are ``critical_points(sigma1, c, J, r)``.

    Next to a kink boundary the path grazes a saddle z of F, or starts next to one, and
    s_kink ~ ln(1/G) / lambda: the rounding of G near z (relative ``noise``) moves it
    by about noise / (lambda s_kink), which is added to the estimate.
    """
    sa = root_one_minus_sq(r * a)
    # a loose rtol must not accept two under-resolved rules that agree by chance
    accept = min(rtol ** 0.75, LOOSEST_AGREEMENT)
    n, kinds, his, p0s, p1s = kink_segments(a, sigma1, c, J, r, ncrit, z1, z2)
    if n == 1:                                   # the common case, without the loop
        total, diff = _gl_converged(PATH_PHI, 1.0, a, sa, p0s[0], p1s[0], sigma1, c, J, r,
                                    accept)
        return total, _agreement_error(diff, accept) + _path_noise(a, total, sigma1, c, J, r,
                                                                   ncrit, z1, z2)
    total = 0.0
    weighted_err = 0.0
    for i in range(n):
        part, diff = _gl_converged(kinds[i], his[i], a, sa, p0s[i], p1s[i],
                                   sigma1, c, J, r, accept)
        total += part
        weighted_err += part * _agreement_error(diff, accept)
    err = weighted_err / total
    if n == 4 or (kinds[0] == PATH_COSH and p0s[0] != 0.0):   # grazing z, or leaving it
        z, lam = saddle(sigma1, c, J, r, ncrit, z1, z2)
        err += ROUNDING_SAFETY * _saddle_noise(a if n == 2 else z, z, a, sigma1, c, J, r) \
            / (lam * total)
    else:
        err += _path_noise(a, total, sigma1, c, J, r, ncrit, z1, z2)
    return total, max(err, EPS)


@njit(**JIT)
def _path_noise(a, total, sigma1, c, J, r, ncrit, z1, z2):
    """Rounding terms of a kink path of arclength ``total`` without a segment about a
    saddle: a maximum z of F ahead (sigma1 > 0, not close enough for its own segments)
    still slows the path, and the rounding of G(z) moves it by about noise / lambda
    (as in kink_arclength); a start next to a critical point, _start_noise."""
    err = _start_noise(a, sigma1, c, J, r)
    if sigma1 > 0.0 and ncrit > 0:
        z, lam = saddle(sigma1, c, J, r, ncrit, z1, z2)
        if a < z < 1.0 / r:
            err += ROUNDING_SAFETY * _saddle_noise(z, z, a, sigma1, c, J, r) / (lam * total)
    return err


@njit(**JIT)
def _agreement_error(diff, accept):
    """Error estimate of a Gauss-Legendre sequence whose last two rules differ by diff."""
    if diff <= accept:
        return max(diff ** (4.0 / 3.0), EPS)
    return diff


@njit(**JIT)
def _start_noise(a, sigma1, c, J, r):
    """Relative rounding of the energy F(D) - F(k) that the start a = |D| sets: B(a) =
    f(a)/(2a) is a small difference of O(1) terms where a lies next to a critical point
    of F, and so is every B(k) of a narrow orbit next to a stable equilibrium, whose
    ds/dk ~ B^(-1/2) carries half that rounding everywhere (the period was 1.04 times it
    off at such a point of the mpmath sample). Twice the relative rounding of f(a), times
    ROUNDING_SAFETY; a few EPS elsewhere. A start next to a maximum of F has its own,
    smaller term (_segmented_period, kink_segments' cosh map)."""
    sa = root_one_minus_sq(r * a)
    fa = force(a, sa, sigma1, c, J, r)
    return ROUNDING_SAFETY * 2.0 * EPS * force_scale(a, sa, sigma1, c, J, r) / max(abs(fa), 1e-300)


@njit(**JIT)
def _turning_saddle_noise(a, k1, k2, sigma1, c, J, r, ncrit, z1, z2, T):
    """Relative error of the period T of the one-well orbit [k1, k2] from rounding near a
    maximum z of F beyond one of its turning points (sigma1 > 0), 0 if there is none.

    The quadrature converges, but next to the kink boundary B near z (at D, or
    F(D) - F(z) at the far turning point) is a small difference of O(1) terms; its
    rounding moves that turning point and the slow passage next to z, each half period
    by about that relative rounding / lambda, as in _segmented_period, which takes over
    when z is closer still.
    """
    z, lam = saddle(sigma1, c, J, r, ncrit, z1, z2)
    if not z == z or k1 < z < k2:
        return 0.0
    end = k2 if z >= k2 else k1                  # the turning point next to z
    return ROUNDING_SAFETY * 2.0 * _saddle_noise(end, z, a, sigma1, c, J, r) / (lam * T)


@njit(**JIT)
def exact_point(D, sigma1, c, J, r, rtol, want_period, want_skink, ncrit, z1, z2, out):
    """All outputs for one point; ``out`` = (period, s_kink, kappa_min, kappa_max, rel_err).

    Returns the regime code. ``ncrit, z1, z2`` are ``critical_points(sigma1, c, J, r)``.
    """
    out[0] = np.nan
    out[1] = np.nan
    out[2] = np.nan
    out[3] = np.nan
    out[4] = 0.0
    a = abs(D)
    regime, k_lo, k_hi, crossing = classify(a, sigma1, c, J, r, ncrit, z1, z2)
    if regime == OSCILLATION and want_period:
        k1 = -a if crossing else k_lo
        out[0], out[4] = _segmented_period(a, k1, k_hi, crossing, sigma1, c, J, r, rtol,
                                           ncrit, z1, z2)
        if not out[0] == out[0]:             # no saddle or cusp nearby
            out[0], out[4] = period(a, k1, k_hi, crossing, sigma1, c, J, r, rtol)
            if not crossing:
                out[4] += _turning_saddle_noise(a, k1, k_hi, sigma1, c, J, r, ncrit, z1, z2,
                                                out[0])
            out[4] += _start_noise(a, sigma1, c, J, r)
    elif regime == KINK and want_skink:
        out[1], out[4] = kink_arclength(a, sigma1, c, J, r, rtol, ncrit, z1, z2)
    elif regime == SEPARATRIX:
        out[0] = np.inf
    if D >= 0.0:
        out[2] = k_lo
        out[3] = k_hi
    else:
        out[2] = -k_hi
        out[3] = -k_lo
    return regime


@njit(**JIT)
def _exact_block(b, D, sigma1, c, J, r, rtol, want_period, want_skink,
                 regime, omega, s_kink, kappa_min, kappa_max, rel_err):
    """The points of block b (see ``_batch``). The critical points of F, which do not
    depend on D, are reused while (sigma1, c, J, r) repeat."""
    out = np.empty(5)
    last = (np.nan, np.nan, np.nan, np.nan)
    ncrit, z1, z2 = 0, np.nan, np.nan
    start, stop = block_span(b, regime.size)
    for i in range(start, stop):
        Di, s1i, ci, Ji, ri = params_at(i, D, sigma1, c, J, r)
        if not in_domain(Di, s1i, ci, Ji, ri):
            regime[i] = INVALID
            omega[i] = np.nan
            s_kink[i] = np.nan
            kappa_min[i] = np.nan
            kappa_max[i] = np.nan
            rel_err[i] = np.nan
            continue
        key = (s1i, ci, Ji, ri)
        if key != last:
            ncrit, z1, z2 = critical_points(s1i, ci, Ji, ri)
            last = key
        code = exact_point(Di, s1i, ci, Ji, ri, rtol, want_period,
                           want_skink, ncrit, z1, z2, out)
        regime[i] = code
        omega[i] = 0.0 if code == SEPARATRIX else 2.0 * math.pi / out[0]
        s_kink[i] = out[1]
        kappa_min[i] = out[2]
        kappa_max[i] = out[3]
        rel_err[i] = out[4]


exact_batch, exact_batch_serial = batch_functions(
    _exact_block, "exact_batch",
    """The exact method over flat parameter arrays (all of one length), on all cores.

    D, sigma1, c, J, r: float64 arrays (length n, or 1 for a constant); rtol the target
    relative error; want_period, want_skink: integrate the period, s_kink (else they stay
    NaN). Written, length n each: regime (int8 codes of ``_codes``), omega (0 at a
    separatrix), s_kink, kappa_min, kappa_max and rel_err (estimated relative error).
    """)


@njit(**JIT)
def well_integrand_array(theta, a, k1, k2, sigma1, c, J, r, out):
    """d s / d theta on the half-orbit k = k1 + (k2 - k1) sin^2(theta/2) (for trajectories)."""
    sa = root_one_minus_sq(r * a)
    for i in range(theta.size):
        half = 0.5 * theta[i]
        out[i] = _well_integrand(math.sin(half) ** 2, math.cos(half) ** 2, a, sa, k1, k2,
                                 sigma1, c, J, r)


@njit(**JIT)
def path_array(kind, v, a, p0, p1, sigma1, c, J, r, k_out, ds_out):
    """k and |d s / d v| along one kink-path segment (for trajectories)."""
    sa = root_one_minus_sq(r * a)
    for i in range(v.size):
        k_out[i] = path_k(kind, v[i], a, p0, p1, r)
        ds_out[i] = path_integrand(kind, v[i], a, sa, p0, p1, sigma1, c, J, r)


@njit(**JIT)
def energy_gap_array(k, a, sigma1, c, J, r, out):
    """F(a) - F(k) for each k (cancellation-free)."""
    sa = root_one_minus_sq(r * a)
    for i in range(k.size):
        out[i] = energy_gap(k[i], root_one_minus_sq(r * k[i]), a, sa, sigma1, c, J, r)
