"""The classifier's margin: how far an orbit's energy is from a degeneracy of its regime.

The regime of the orbit from rest at D follows from F alone (``_classify``): it changes
only where F(D) equals F at a segment end the orbit meets, a maximum z of F (the separatrix
through z: the kink boundary for sigma1 > 0, the boundary between one-well and crossing
orbits at z = 0 for J = 0, and D itself on a maximum, where f(D) = 0) or the kink limit 1/r
(a turning point on r|kappa| = 1: the kink boundary for sigma1 <= 0). The margin of an
orbit is its smallest relative gap to such an end e, with F(D) - F(e) = (D - e)(D + e) B(e):

* for the ends the orbit meets on its way from D, the maxima of F and 1/r inside its
  curvature range and the first one beyond its far turning point, the energy gap
  |F(D) - F(e)| / (|terms of B(e)| max(D, e)^2), against the size of F's variation up to
  the larger of D and e;
* for the end behind D (a maximum next to D: f(D) nearly 0), |B(e)| / |terms of B(e)|,
  linear in D - e like f(D), whose sign sets the direction of departure; an integrator
  that follows a crossing orbit to its turning point -|D| (``whole_crossing``) meets the
  mirror image of that end there, and the energy gap counts for it too.

For D next to a maximum the energy gap is quadratic in D - e: it is the energy an
integrator's error must supply to carry the orbit across. One whose relative energy error
stays well below the margin gets the regime right; with a larger error it may not
(kinkmap.solvers: RK4's ``rk4_status``).

Costs one classification per point (critical points once per run of equal (sigma1, c, J,
r)), no integration. This module only adds to ``_classify``; it changes no other kernel.
"""

import numpy as np
from numba import njit

from .._codes import EQUILIBRIUM, SEPARATRIX
from ._batch import batch_functions, block_span, params_at
from ._classify import classify, critical_points, in_domain
from ._model import (JIT, energy_bracket, energy_bracket_scale, reduced_force,
                     reduced_force_slope, root_one_minus_sq)

# What the smallest gap is measured against (``kind``).
NONE = 0           # no degeneracy decides the regime (an equilibrium; m = inf)
MAXIMUM = 1        # a maximum of F: the separatrix through it
KINK_LIMIT = 2     # the kink limit r|kappa| = 1
NOT_IN_DOMAIN = 3  # the point is outside the model's domain (m = NaN)


@njit(**JIT)
def _relative_gap(e, a, sa, sigma1, c, J, r, energy):
    """``energy``: |F(a) - F(e)| over the size of F's variation up to the larger of a, e
    (the terms of B(e) times max(a, e)^2); else |B(e)| over its terms, which next to e = a
    is linear in a - e like f(a) (the force that sets the direction of departure)."""
    se = root_one_minus_sq(r * e)
    g = (abs(energy_bracket(e, se, a, sa, sigma1, c, J, r))
         / energy_bracket_scale(e, se, a, sa, sigma1, c, J, r))
    if energy:
        size = max(a, e)
        g *= abs((a - e) * (a + e)) / (size * size)
    return g


@njit(**JIT)
def _candidate(j, sigma1, c, J, r, ncrit, z1, z2):
    """End j of (0, z1, z2, 1/r) and its kind: MAXIMUM, KINK_LIMIT or NONE (not a maximum
    of F, or absent)."""
    if j == 3:
        return 1.0 / r, KINK_LIMIT
    if j == 0:
        # J = 0 and h = f/k <= 0 next to 0: F falls away from 0 (J > 0 walls it off)
        is_max = J == 0.0 and reduced_force(1e-30 / r, 1.0, sigma1, c, J, r) <= 0.0
        return 0.0, MAXIMUM if is_max else NONE
    if j > ncrit:
        return np.nan, NONE
    z = z1 if j == 1 else z2
    # h falls through zero at z: f goes from + to -, a maximum of F
    is_max = reduced_force_slope(z, root_one_minus_sq(r * z), sigma1, c, J, r) < 0.0
    return z, MAXIMUM if is_max else NONE


@njit(**JIT)
def degeneracy_margin(a, sigma1, c, J, r, ncrit, z1, z2, whole_crossing):
    """(m, kind) for the orbit from rest at a = |D| > 0 (see the module docstring).

    ``ncrit, z1, z2`` are :func:`_classify.critical_points`. ``whole_crossing``: the
    integrator follows a crossing orbit to its turning point -a (not only to kappa = 0),
    where it meets the mirror image of the end behind a. m = 0 for a separatrix, inf for
    an equilibrium.
    """
    regime, lo, hi, crossing = classify(a, sigma1, c, J, r, ncrit, z1, z2)
    if regime == EQUILIBRIUM:
        return np.inf, NONE
    if regime == SEPARATRIX:
        return 0.0, MAXIMUM
    if crossing:
        lo, hi = 0.0, a          # [-a, a] is symmetric: its positive half decides
    lo = min(lo, a)
    hi = max(hi, a)
    sa = root_one_minus_sq(r * a)
    # the candidate ends in increasing order (j = 0..3): 0, z1, z2, 1/r, where they are a
    # maximum of F (0: for J = 0) or the kink limit
    below = -1
    above = -1
    m = np.inf
    kind = NONE
    for j in range(4):
        e, kj = _candidate(j, sigma1, c, J, r, ncrit, z1, z2)
        if kj == NONE:
            continue
        if e <= lo:
            below = j           # the last end at or below the range
        elif e < hi:
            g = _relative_gap(e, a, sa, sigma1, c, J, r, True)   # an end passed
            if g < m:
                m, kind = g, kj
        elif above < 0:
            above = j           # the first end at or above the range
    # the end beyond the far turning point, and the one behind a (departure; for a
    # crossing orbit followed to -a also its mirror image, as a far end)
    far, behind = (below, above) if lo < a else (above, below)
    for j in (far, behind):
        if j >= 0:
            e, kj = _candidate(j, sigma1, c, J, r, ncrit, z1, z2)
            energy = j == far or (crossing and whole_crossing)
            g = _relative_gap(e, a, sa, sigma1, c, J, r, energy)
            if g < m:
                m, kind = g, kj
    return m, kind


@njit(**JIT)
def _margin_block(b, D, sigma1, c, J, r, whole_crossing, margin, kind):
    """The points of block b (see ``_batch``)."""
    last = (np.nan, np.nan, np.nan, np.nan)
    ncrit, z1, z2 = 0, np.nan, np.nan
    start, stop = block_span(b, margin.size)
    for i in range(start, stop):
        Di, s1i, ci, Ji, ri = params_at(i, D, sigma1, c, J, r)
        if not in_domain(Di, s1i, ci, Ji, ri):
            margin[i] = np.nan
            kind[i] = NOT_IN_DOMAIN
            continue
        key = (s1i, ci, Ji, ri)
        if key != last:
            ncrit, z1, z2 = critical_points(s1i, ci, Ji, ri)
            last = key
        margin[i], kind[i] = degeneracy_margin(abs(Di), s1i, ci, Ji, ri, ncrit, z1, z2,
                                               whole_crossing)


margin_batch, margin_batch_serial = batch_functions(
    _margin_block, "margin_batch",
    """The classifier's margin over flat parameter arrays, on all cores.

    D, sigma1, c, J, r: float64 arrays (length n, or 1 for a constant); whole_crossing
    as for ``degeneracy_margin``. Written, length n
    each: margin (float64, the relative energy gap to the nearest deciding degeneracy;
    inf for an equilibrium, NaN outside the domain) and kind (int8: NONE, MAXIMUM,
    KINK_LIMIT or NOT_IN_DOMAIN).
    """, size="margin")
