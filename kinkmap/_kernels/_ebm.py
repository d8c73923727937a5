"""The energy balance method, the seed's Eq. 11.

Trial kappa = D cos(omega s) collocated at omega s = pi/4:

    omega^2 = (4/D^2) [ -J^2/(2D^2) - c D^2/4 + 3 D^4/32
                        + (2 pi sigma1 / r^p) ln((1 + sqrt(1 - r^2 D^2)) / (1 + sqrt(1 - r^2 D^2/2))) ]

p = 1 is consistent with Eq. 9 (the potential's 1/r, docs/model.md); p = 0 is the
formula as the seed prints it. Both agree at r = 1.
"""

import math

import numpy as np
from numba import njit

from .._codes import (
    EBM_DEGENERATE, EBM_J_POSITIVE, EBM_NOT_CROSSING, EBM_OMEGA_SQ_NONPOSITIVE, EBM_TRUE_KINK,
    EBM_VALID, INVALID, KINK, OSCILLATION,
)
from ._batch import batch_functions, block_span, params_at
from ._classify import classify, critical_points, in_domain
from ._model import JIT, TWO_PI, log1p_ratio, root_one_minus_sq

VARIANT_CONSISTENT = 1
VARIANT_PUBLISHED = 0


@njit(**JIT)
def ebm_omega_sq(D, sigma1, c, J, r, variant):
    """omega^2 of Eq. 11 (may be <= 0, where the method predicts no oscillation)."""
    D2 = D * D
    sD = root_one_minus_sq(r * D)
    sH = math.sqrt(1.0 - 0.5 * r * r * D2)      # >= sqrt(1/2): no cancellation
    # ln((1 + sD)/(1 + sH)) = log1p(y), y = (sD - sH)/(1 + sH), sD - sH = -(r^2 D^2/2)/(sD + sH)
    y = -0.5 * r * r * D2 / ((sD + sH) * (1.0 + sH))
    log_term = y * log1p_ratio(y)
    factor = TWO_PI * sigma1 / r if variant == VARIANT_CONSISTENT else TWO_PI * sigma1
    bracket = -0.25 * c * D2 + 3.0 / 32.0 * D2 * D2 + factor * log_term
    if J != 0.0:
        bracket -= 0.5 * J * J / D2
    return 4.0 * bracket / D2


@njit(**JIT)
def _ebm_block(b, D, sigma1, c, J, r, variant, want_status, regime, omega, status):
    """Eq. 11 on one block. regime: oscillation where omega^2 > 0, else kink (the
    method's own criterion). With ``want_status`` the validity of the trial function is
    checked against the exact classifier (costs a classification per point)."""
    last = (np.nan, np.nan, np.nan, np.nan)
    ncrit, z1, z2 = 0, np.nan, np.nan
    start, stop = block_span(b, regime.size)
    for i in range(start, stop):
        Di, s1i, ci, Ji, ri = params_at(i, D, sigma1, c, J, r)
        if not in_domain(Di, s1i, ci, Ji, ri):
            regime[i] = INVALID
            omega[i] = np.nan
            status[i] = EBM_DEGENERATE
            continue
        w2 = ebm_omega_sq(Di, s1i, ci, Ji, ri, variant)
        if w2 > 0.0:
            regime[i] = OSCILLATION
            omega[i] = math.sqrt(w2)
        else:
            regime[i] = KINK
            omega[i] = np.nan
        if Ji != 0.0:
            status[i] = EBM_J_POSITIVE
            continue
        if not w2 > 0.0:
            status[i] = EBM_OMEGA_SQ_NONPOSITIVE
            continue
        if not want_status:
            status[i] = EBM_VALID       # the orbit itself was not checked
            continue
        key = (s1i, ci, Ji, ri)
        if key != last:
            ncrit, z1, z2 = critical_points(s1i, ci, Ji, ri)
            last = key
        code, _, _, crossing = classify(abs(Di), s1i, ci, Ji, ri, ncrit, z1, z2)
        if code == OSCILLATION and crossing:
            status[i] = EBM_VALID
        elif code == OSCILLATION:
            status[i] = EBM_NOT_CROSSING
        elif code == KINK:
            status[i] = EBM_TRUE_KINK
        else:
            status[i] = EBM_DEGENERATE


ebm_batch, ebm_batch_serial = batch_functions(
    _ebm_block, "ebm_batch",
    """Eq. 11 over flat arrays of one length, on all cores.

    D, sigma1, c, J, r: float64 arrays (length n, or 1 for a constant); variant one of
    VARIANT_*; want_status: check the trial function against the exact classifier.
    Written, length n each: regime (int8 codes of ``_codes``), omega, status (int8 EBM
    status codes of ``_codes``).
    """)
