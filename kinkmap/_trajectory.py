"""Exact trajectories kappa(s): the energy quadrature s(kappa) inverted.

On a half-orbit between turning points k1 < k2 the substitution
k = k1 + (k2 - k1) sin^2(theta/2) makes ds/dtheta smooth; its Chebyshev interpolant
(degree 128) is integrated to s(theta) and inverted by bisection, which is spectrally
accurate and monotone by construction. The kink path uses t of ``_exact`` likewise.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import Chebyshev

from ._codes import EQUILIBRIUM, KINK, OSCILLATION
from ._kernels import _exact, _rk4

DEGREE = 128
BISECTIONS = 64


def _invert(cum, lo, hi, target):
    """theta in [lo, hi] with cum(theta) = target for increasing cum (vectorised bisection)."""
    a = np.full(target.shape, lo)
    b = np.full(target.shape, hi)
    for _ in range(BISECTIONS):
        mid = 0.5 * (a + b)
        below = cum(mid) < target
        a = np.where(below, mid, a)
        b = np.where(below, b, mid)
    return 0.5 * (a + b)


def _gap(k, a, p):
    out = np.empty(k.size)
    _exact.energy_gap_array(np.ascontiguousarray(k, dtype=float), a, p.sigma1, p.c, p.J, p.r, out)
    return np.maximum(out, 0.0)


def exact_trajectory(p, ref, s):
    """kappa(s), kappa'(s) and s_kink for validated parameters ``p`` (see ``trajectory``)."""
    a = abs(p.D)
    sign = 1.0 if p.D > 0 else -1.0
    ncrit, z1, z2 = _exact.critical_points(p.sigma1, p.c, p.J, p.r)
    regime, k1, k2, crossing = _exact.classify(a, p.sigma1, p.c, p.J, p.r, ncrit, z1, z2)
    kappa = np.full(s.size, np.nan)
    dkappa = np.full(s.size, np.nan)
    s_kink = math.nan
    if regime == OSCILLATION:
        def ds_dtheta(theta):
            out = np.empty(theta.size)
            _exact.well_integrand_array(np.ascontiguousarray(theta), a, k1, k2,
                                        p.sigma1, p.c, p.J, p.r, out)
            return out
        g = Chebyshev.interpolate(ds_dtheta, DEGREE, domain=[0.0, math.pi])
        cum = g.integ(lbnd=0.0)
        half = float(cum(math.pi))
        s_mod = np.mod(s, 2.0 * half)
        outbound = s_mod <= half
        dist = np.where(outbound, s_mod, 2.0 * half - s_mod)   # arclength from the start a
        start_high = a == k2
        target = half - dist if start_high else dist
        theta = _invert(cum, 0.0, math.pi, target)
        k = k1 + (k2 - k1) * np.sin(0.5 * theta) ** 2
        speed = np.sqrt(2.0 * _gap(k, a, p))
        direction = np.where(outbound, -1.0, 1.0) * (1.0 if start_high else -1.0)
        kappa, dkappa = sign * k, sign * direction * speed
    elif regime == KINK:
        def ds_dt(t):
            out = np.empty(t.size)
            _exact.kink_integrand_array(np.ascontiguousarray(t), a, p.sigma1, p.c, p.J, p.r, out)
            return out
        g = Chebyshev.interpolate(ds_dt, DEGREE, domain=[0.0, 1.0])
        cum = g.integ(lbnd=0.0)
        s_kink = float(cum(1.0))
        inside = s <= s_kink
        t = _invert(cum, 0.0, 1.0, s[inside])
        sa = math.sqrt((1.0 - r_a(p)) * (1.0 + r_a(p)))
        phi_a = math.atan2(sa, p.r * a)
        k = np.cos(phi_a * (1.0 - t * t)) / p.r
        kappa[inside] = sign * k
        dkappa[inside] = sign * np.sqrt(2.0 * _gap(k, a, p))
    elif regime == EQUILIBRIUM:
        kappa[:] = p.D
        dkappa[:] = 0.0
    else:
        # separatrix: s(kappa) diverges at the critical point; a fine RK4 stands in.
        _rk4.rk4_trajectory(p.D, p.sigma1, p.c, p.J, p.r, 1e-3, s, kappa, dkappa)
    return kappa, dkappa, s_kink


def r_a(p):
    return p.r * abs(p.D)
