"""Gauss-Legendre tables for the exact method's quadratures.

The tables are built once at import (scipy) and frozen into the compiled kernels as
constants; only the positive half of each symmetric rule is kept, because ``_exact``
applies it to even integrands or folds the integrand about the midpoint.
"""

import numpy as np
from scipy.special import roots_legendre

# Gauss-Legendre levels N = 8, 16, ..., 1024 (doubling).
GL_LEVELS = np.array([8 * 2**i for i in range(8)], dtype=np.int64)


def _half_tables():
    nodes, weights, offsets = [], [], [0]
    for n in GL_LEVELS:
        x, w = roots_legendre(int(n))
        keep = x > 0.0
        nodes.append(x[keep])
        weights.append(w[keep])
        offsets.append(offsets[-1] + int(keep.sum()))
    return np.concatenate(nodes), np.concatenate(weights), np.array(offsets, dtype=np.int64)


GL_NODES, GL_WEIGHTS, GL_OFFSETS = _half_tables()
