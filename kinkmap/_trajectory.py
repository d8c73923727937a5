"""Exact trajectories kappa(s): the energy quadrature s(kappa) inverted.

On a half-orbit between turning points k1 < k2 the substitution
k = k1 + (k2 - k1) sin^2(theta/2) makes ds/dtheta smooth; a piecewise Chebyshev
interpolant of it (degree :data:`DEGREE` = 128 per panel, panels halved until the
coefficient tail is negligible against the whole integral) is integrated to s(theta) and inverted by
bisection, which is spectrally accurate and monotone by construction. Panels matter
near a separatrix or the cusp of F at r|k| = 1, where ds/dtheta has a narrow peak
that no single polynomial of moderate degree resolves. The kink path uses the
variables of ``_exact.kink_segments`` likewise, one cumulative per segment.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import Chebyshev

from ._codes import EQUILIBRIUM, KINK, OSCILLATION
from ._kernels import _classify, _exact, _rk4

DEGREE = 128           # per panel
TAIL_TOL = 1e-14       # panel's coefficient tail x width, relative to the whole integral
MAX_DEPTH = 20         # panels no narrower than 2**-20 of the interval
MAX_STALL = 3          # consecutive halvings that did not halve the tail: rounding noise
MAX_FITS = 2048        # Chebyshev fits per trajectory at most (a bound on the work)
BISECTIONS = 64


class _Cumulative:
    """s(x) = integral from lo to x of g, for a smooth g > 0 given as a vectorised function.

    [lo, hi] is split into panels: a panel is halved while its Chebyshev coefficient tail
    times its width exceeds TAIL_TOL times ``scale`` (an estimate of the whole integral).
    The integrands lose digits next to a turning point (the bracket B(k) cancels there),
    so a chain of MAX_STALL halvings that never halved the tail is taken for rounding
    noise; and a panel whose halves end up with a larger total tail than its own is kept
    whole.
    """

    def __init__(self, g, lo, hi, scale):
        goal = TAIL_TOL * scale
        fits = [0]

        def panel(a, b):
            fits[0] += 1
            poly = Chebyshev.interpolate(g, DEGREE, domain=[a, b])
            return poly, float(np.max(np.abs(poly.coef[-3:]))) * (b - a)

        def build(a, b, poly, err, depth, stall):
            if err <= goal or depth >= MAX_DEPTH or fits[0] >= MAX_FITS:
                return [(a, b, poly)], err
            mid = 0.5 * (a + b)
            left, e_left = panel(a, mid)
            right, e_right = panel(mid, b)
            stall = 0 if e_left + e_right <= 0.5 * err else stall + 1
            if stall >= MAX_STALL:
                return [(a, b, poly)], err
            pl, el = build(a, mid, left, e_left, depth + 1, stall)
            pr, er = build(mid, b, right, e_right, depth + 1, stall)
            if el + er >= err:
                return [(a, b, poly)], err
            return pl + pr, el + er

        poly, err = panel(lo, hi)
        done, _ = build(lo, hi, poly, err, 0, 0)
        self.lo = np.array([t[0] for t in done])
        self.hi = np.array([t[1] for t in done])
        self.integrals = [poly.integ(lbnd=a) for a, _, poly in done]
        self.offset = np.concatenate([[0.0], np.cumsum([P(b) for (_, b, _), P in
                                                        zip(done, self.integrals)])])
        self.total = float(self.offset[-1])

    def invert(self, target):
        """x with s(x) = target (0 <= target <= total), by bisection within each panel."""
        target = np.asarray(target, dtype=float)
        j = np.clip(np.searchsorted(self.offset, target, side="right") - 1, 0, len(self.lo) - 1)
        x = np.empty(target.shape)
        for i in np.unique(j):
            sel = j == i
            P, rest = self.integrals[i], target[sel] - self.offset[i]
            a = np.full(rest.shape, self.lo[i])
            b = np.full(rest.shape, self.hi[i])
            for _ in range(BISECTIONS):
                mid = 0.5 * (a + b)
                below = P(mid) < rest
                a = np.where(below, mid, a)
                b = np.where(below, b, mid)
            x[sel] = 0.5 * (a + b)
        return x


def _gap(k, a, p):
    out = np.empty(k.size)
    _exact.energy_gap_array(np.ascontiguousarray(k, dtype=float), a, p.sigma1, p.c, p.J, p.r, out)
    return np.maximum(out, 0.0)


def exact_trajectory(p, ref, s):
    """kappa(s), kappa'(s) and s_kink for validated parameters ``p`` (see ``trajectory``)."""
    a = abs(p.D)
    sign = 1.0 if p.D > 0 else -1.0
    ncrit, z1, z2 = _classify.critical_points(p.sigma1, p.c, p.J, p.r)
    regime, k1, k2, crossing = _classify.classify(a, p.sigma1, p.c, p.J, p.r, ncrit, z1, z2)
    kappa = np.full(s.size, np.nan)
    dkappa = np.full(s.size, np.nan)
    s_kink = math.nan
    if regime == OSCILLATION:
        def ds_dtheta(theta):
            out = np.empty(theta.size)
            _exact.well_integrand_array(np.ascontiguousarray(theta), a, k1, k2,
                                        p.sigma1, p.c, p.J, p.r, out)
            return out
        cum = _Cumulative(ds_dtheta, 0.0, math.pi, 0.5 * ref.period)
        half = cum.total
        s_mod = np.mod(s, 2.0 * half)
        outbound = s_mod <= half
        dist = np.where(outbound, s_mod, 2.0 * half - s_mod)   # arclength from the start a
        start_high = a == k2
        target = half - dist if start_high else dist
        theta = cum.invert(target)
        k = k1 + (k2 - k1) * np.sin(0.5 * theta) ** 2
        speed = np.sqrt(2.0 * _gap(k, a, p))
        direction = np.where(outbound, -1.0, 1.0) * (1.0 if start_high else -1.0)
        kappa, dkappa = sign * k, sign * direction * speed
    elif regime == KINK:
        n, kinds, his, p0s, p1s = _exact.kink_segments(a, p.sigma1, p.c, p.J, p.r,
                                                       ncrit, z1, z2)
        s_kink = 0.0
        k_at = np.full(s.size, np.nan)
        for i in range(n):
            kind, p0, p1 = kinds[i], p0s[i], p1s[i]
            # k rises with v on every segment but SINH_DOWN and END, which run from V to 0
            down = kind in (_exact.PATH_SINH_DOWN, _exact.PATH_END)
            orient, x0, x1 = (-1.0, -his[i], 0.0) if down else (1.0, 0.0, his[i])

            def path(x, kind=kind, p0=p0, p1=p1, orient=orient):
                v = np.ascontiguousarray(orient * np.asarray(x, dtype=float))
                k, ds = np.empty(v.size), np.empty(v.size)
                _exact.path_array(kind, v, a, p0, p1, p.sigma1, p.c, p.J, p.r, k, ds)
                return k, ds
            # the cumulative runs in x = orient * v, which grows with s
            cum = _Cumulative(lambda x, path=path: path(x)[1], x0, x1, ref.s_kink)
            here = (s >= s_kink) & (s <= s_kink + cum.total)
            k_at[here] = path(cum.invert(s[here] - s_kink))[0]
            s_kink += cum.total
        inside = np.isfinite(k_at)
        k = k_at[inside]
        kappa[inside] = sign * k
        dkappa[inside] = sign * np.sqrt(2.0 * _gap(k, a, p))
    elif regime == EQUILIBRIUM:
        kappa[:] = p.D
        dkappa[:] = 0.0
    else:
        # separatrix: s(kappa) diverges at the critical point; a fine RK4 stands in.
        _rk4.rk4_trajectory(p.D, p.sigma1, p.c, p.J, p.r, 1e-3, s, kappa, dkappa)
    return kappa, dkappa, s_kink
