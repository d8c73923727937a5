"""The kink boundary in sigma1 by bisection on the exact classifier (``_classify``).

With F the potential of Eq. 9, for k in (|D|, 1/r] F(D) - F(k) grows with sigma1 (its
traction part is (2 pi sigma1/r) ln((1 + s_D)/(1 + s_k)) with s_k < s_D), and the orbit kinks iff
F(D) - F(k) > 0 on all of (|D|, 1/r]. So the kink set is {sigma1 > sigma1_c}: one
threshold per (D, c, J, r), found by bisection on the regime to a relative width.
The energy balance method's threshold, where Eq. 11's omega^2 changes sign, is beside it.
"""

import math

import numpy as np
from numba import njit, prange

from .._codes import (BOUNDARY_EBM_NO_CROSSING, BOUNDARY_FOUND, BOUNDARY_INVALID_POINT,
                      BOUNDARY_KINKS_THROUGHOUT, BOUNDARY_NO_KINK_IN_RANGE,
                      BOUNDARY_REASON_NAMES, KINK)
from ._ebm import ebm_omega_sq
from ._classify import classify, critical_points, in_domain
from ._model import JIT

MAX_BISECTIONS = 400

# reason codes: kinkmap._codes.BOUNDARY_*
FOUND = BOUNDARY_FOUND
KINKS_THROUGHOUT = BOUNDARY_KINKS_THROUGHOUT
NO_KINK_IN_RANGE = BOUNDARY_NO_KINK_IN_RANGE
INVALID_POINT = BOUNDARY_INVALID_POINT
EBM_NO_CROSSING = BOUNDARY_EBM_NO_CROSSING
REASON_NAMES = BOUNDARY_REASON_NAMES


@njit(**JIT)
def kinks(D, sigma1, c, J, r):
    ncrit, z1, z2 = critical_points(sigma1, c, J, r)
    code, _, _, _ = classify(abs(D), sigma1, c, J, r, ncrit, z1, z2)
    return code == KINK


@njit(**JIT)
def sigma1_threshold(D, c, J, r, lo, hi, rtol):
    """(sigma1_c, reason) with kink iff sigma1 > sigma1_c, searched in [lo, hi]."""
    if not (in_domain(D, lo, c, J, r) and in_domain(D, hi, c, J, r)):
        return np.nan, INVALID_POINT
    if kinks(D, lo, c, J, r):
        return np.nan, KINKS_THROUGHOUT
    if not kinks(D, hi, c, J, r):
        return np.nan, NO_KINK_IN_RANGE
    for _ in range(MAX_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if hi - lo <= rtol * max(abs(lo), abs(hi)) or mid == lo or mid == hi:
            break
        if kinks(D, mid, c, J, r):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi), FOUND


@njit(parallel=True, nogil=True, cache=True, error_model="numpy")
def threshold_batch(D, c, J, r, lo, hi, rtol, variant, out, reason, out_ebm, reason_ebm):
    """Exact and EBM thresholds in sigma1 for each D (c, J, r scalars)."""
    for i in prange(D.size):
        out[i], reason[i] = sigma1_threshold(D[i], c, J, r, lo, hi, rtol)
        if not in_domain(D[i], 0.0, c, J, r):
            out_ebm[i] = np.nan
            reason_ebm[i] = INVALID_POINT
            continue
        # omega^2 of Eq. 11 is affine in sigma1 and decreasing (its log factor is < 0)
        w0 = ebm_omega_sq(D[i], 0.0, c, J, r, variant)
        w1 = ebm_omega_sq(D[i], 1.0, c, J, r, variant)
        root = -w0 / (w1 - w0) if w1 != w0 else np.nan
        if math.isfinite(root) and lo <= root <= hi:
            out_ebm[i] = root
            reason_ebm[i] = FOUND
        else:
            out_ebm[i] = np.nan
            reason_ebm[i] = EBM_NO_CROSSING
