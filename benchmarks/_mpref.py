"""Arbitrary-precision reference for Eq. 9, written from docs/model.md without kinkmap.

    F(k) = J^2/(2 k^2) - c k^2/2 + k^4/8 + (2 pi sigma1 / r) ln(1 + sqrt(1 - r^2 k^2)),
    f = F',  kappa'^2/2 + F(kappa) = F(D).

From rest at D the orbit covers the connected piece of {F <= F(D)} holding D:

* critical points of F on (0, 1/r): sign changes of f on a fine grid (geometric near
  both ends), refined by ``mp.findroot``; F is monotone between them;
* walking from |D| downhill (the sign of f(|D|)), the first segment end with
  F(end) > F(D) brackets the far turning point (``mp.findroot``, bracketing solver);
  reaching 1/r first is a kink; for J = 0 reaching 0 means the orbit crosses zero and
  turns at -|D| (F is even);
* period T = 2 int dk / sqrt(2 (F(D) - F(k))) between the turning points, s_kink the
  same integral from |D| to 1/r, by tanh-sinh ``mp.quad``. The substitutions
  k = k1 + (k2 - k1) sin^2(theta/2) (period) and k1 = |D|, k2 = 1/r (kink) make
  the integrands bounded at the turning points and smooth at the cusp r k = 1; critical points of F inside the range
  (and kappa = 0) are break points, so the near-separatrix peaks sit at interval ends
  where tanh-sinh clusters its nodes.

Working precision dps = 30 (mp.workdps). A separatrix is declared when
|F(D) - F(critical point)| < 10^-(dps - 5) relative.
"""

from __future__ import annotations

import math

import mpmath as mp

DPS = 30


def _F(k, s1, c, J, r):
    sq = mp.sqrt(1 - (r * k) ** 2)
    v = -c * k * k / 2 + k ** 4 / 8 + (2 * mp.pi * s1 / r) * mp.log(1 + sq)
    if J:
        v += J * J / (2 * k * k)
    return v


def _f(k, s1, c, J, r):
    sq = mp.sqrt(1 - (r * k) ** 2)
    v = -c * k + k ** 3 / 2 - 2 * mp.pi * s1 * r * k / ((1 + sq) * sq)
    if J:
        v -= J * J / k ** 3
    return v


def _bisect_root(g, lo, hi, glo=None):
    """Root of g on [lo, hi] with a sign change: mp.findroot (anderson), bisection fallback."""
    glo = g(lo) if glo is None else glo
    try:
        x = mp.findroot(g, (lo, hi), solver="anderson")
        if lo <= x <= hi:
            return x
    except (ValueError, ZeroDivisionError):
        pass
    a, b, ga = lo, hi, glo
    for _ in range(400):
        m = (a + b) / 2
        gm = g(m)
        if (gm > 0) == (ga > 0):
            a, ga = m, gm
        else:
            b = m
        if b - a < mp.mpf(10) ** (-(mp.mp.dps + 2)) * abs(b):
            break
    return (a + b) / 2


def critical_points(s1, c, J, r, n=3000):
    """Zeros of f on (0, 1/r), increasing."""
    kmax = 1 / r
    # grid: geometric near 0 and near 1/r, linear in between
    pts = set()
    for j in range(n // 3):
        t = mp.mpf(10) ** (-12 + 12 * mp.mpf(j) / (n // 3))
        pts.add(t * kmax)
        pts.add(kmax * (1 - t))
    for j in range(1, n // 3):
        pts.add(kmax * mp.mpf(j) / (n // 3))
    grid = sorted(p for p in pts if 0 < p < kmax)
    g = [_f(k, s1, c, J, r) for k in grid]
    roots = []
    for i in range(len(grid) - 1):
        if g[i] == 0:
            roots.append(grid[i])
        elif (g[i] > 0) != (g[i + 1] > 0):
            roots.append(_bisect_root(lambda k: _f(k, s1, c, J, r), grid[i], grid[i + 1], g[i]))
    return roots


def reference(D, sigma1, c=0.0, J=0.0, r=1.0, dps=DPS):
    """Regime, omega, period, s_kink, turning points and the quadrature error estimate.

    Returns a dict of floats (and the regime name).
    """
    with mp.workdps(dps):
        s1, c_, J_, r_ = (mp.mpf(x) for x in (sigma1, c, J, r))
        a = abs(mp.mpf(D))
        kmax = 1 / r_
        FD = _F(a, s1, c_, J_, r_)
        fa = _f(a, s1, c_, J_, r_)
        crit = critical_points(s1, c_, J_, r_)
        tiny = mp.mpf(10) ** (-(dps - 5))
        scale = abs(FD) + abs(c_) * a * a + a ** 4 + abs(2 * mp.pi * s1 / r_) + \
            (J_ * J_ / (a * a) if J_ else 0)

        def gap(k):        # F(D) - F(k)
            return FD - _F(k, s1, c_, J_, r_)

        def out(regime, **kw):
            res = {"regime": regime, "omega": math.nan, "period": math.nan,
                   "s_kink": math.nan, "k_lo": math.nan, "k_hi": math.nan,
                   "quad_error": math.nan, "critical_points": [float(z) for z in crit]}
            res.update({k: float(v) for k, v in kw.items()})
            if D < 0:
                res["k_lo"], res["k_hi"] = -res["k_hi"], -res["k_lo"]
            return res

        if abs(fa) < tiny * (abs(c_ * a) + a ** 3 + abs(2 * mp.pi * s1 * r_ * a)):
            return out("equilibrium", k_lo=a, k_hi=a)

        def period_integral(k1, k2):
            """int_{k1}^{k2} dk / sqrt(2 gap) with k = k1 + L sin^2(theta/2): the
            inverse square roots at both turning points become bounded."""
            L = k2 - k1

            def integrand(th):
                sn, cs = mp.sin(th / 2), mp.cos(th / 2)
                k = k1 + L * sn * sn if sn * sn < mp.mpf(0.5) else k2 - L * cs * cs
                g = abs(gap(k))
                return L * sn * cs / mp.sqrt(2 * g) if g else mp.mpf(0)
            brk = [2 * mp.asin(mp.sqrt((z - k1) / L)) for z in crit + [-z for z in crit] + [mp.mpf(0)]
                   if k1 < z < k2]
            pts = sorted({mp.mpf(0), mp.pi, *brk})
            return mp.quad(integrand, pts, error=True, maxdegree=10)

        def oscillation(k1, k2):
            """The orbit between its turning points k1 < k2: T = 2 int_{k1}^{k2}."""
            I, err = period_integral(k1, k2)
            T = 2 * I
            return out("oscillation", omega=2 * mp.pi / T, period=T, k_lo=k1, k_hi=k2,
                       quad_error=2 * err / T)

        if fa < 0:          # F falls to the right: kappa grows
            ends = [z for z in crit if z > a] + [kmax]
            prev = a
            for e in ends:
                ge = gap(e)
                if e != kmax and abs(ge) < tiny * scale:
                    return out("separatrix", k_lo=a, k_hi=e, omega=0.0, period=math.inf)
                if ge < 0:       # F(e) > F(D): turning point in (prev, e)
                    return oscillation(a, _bisect_root(gap, prev, e))
                prev = e
            # int_a^{1/r}: the same substitution also smooths the square-root cusp of F at
            # r k = 1 (1/r - k = L cos^2(theta/2))
            I, err = period_integral(a, kmax)
            return out("kink", s_kink=I, k_lo=a, k_hi=kmax, quad_error=err / I)
        # F rises to the right: kappa shrinks
        ends = [z for z in reversed(crit) if z < a]
        prev = a
        for e in ends:
            ge = gap(e)
            if abs(ge) < tiny * scale:
                return out("separatrix", k_lo=e, k_hi=a, omega=0.0, period=math.inf)
            if ge < 0:
                return oscillation(_bisect_root(gap, e, prev), a)
            prev = e
        if J_:
            lo = prev
            while gap(lo) >= 0:        # the wall J^2 / (2 k^2)
                lo /= 2
            return oscillation(_bisect_root(gap, lo, prev), a)
        g0 = gap(mp.mpf(0))
        if abs(g0) < tiny * scale:
            return out("separatrix", k_lo=0.0, k_hi=a, omega=0.0, period=math.inf)
        if g0 < 0:          # kappa = 0 is a maximum of F above F(D): one well
            return oscillation(_bisect_root(gap, mp.mpf(0), prev), a)
        # crosses zero and turns at -a by symmetry: T = 2 int_{-a}^{a}
        return oscillation(-a, a)
