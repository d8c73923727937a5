"""Integer codes shared by kernels, wrappers and files.

Per-point outcomes are data, not exceptions: every kernel writes one of these
codes for every point, and every NaN in a result is explained by its code.
"""

import numpy as np

# Regime of the orbit kappa(s) started at rest from kappa(0) = D (seed Eq. 9).
OSCILLATION = 0   # periodic orbit between two turning points
KINK = 1          # r|kappa| reaches 1 at finite arclength s_kink
EQUILIBRIUM = 2   # f(D) = 0 to rounding: constant curvature
SEPARATRIX = 3    # a turning point sits on a critical point of F: infinite period
UNRESOLVED = 4    # the method could not decide within its budget
INVALID = 5       # the point lies outside the model's domain (|D| >= 1/r, 0 < J r^3 < 1e-50, ...)

REGIME_NAMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
REGIME_CODES = {name: code for code, name in enumerate(REGIME_NAMES)}
FLAG_VALUES = np.arange(len(REGIME_NAMES), dtype=np.int8)
FLAG_MEANINGS = " ".join(REGIME_NAMES)

# Validity of the energy balance method (seed Eq. 11) at a point.
EBM_VALID = 0            # zero-crossing periodic orbit, omega^2 > 0
EBM_OMEGA_SQ_NONPOSITIVE = 1
EBM_J_POSITIVE = 2       # trial function D cos(omega s) cannot keep one sign
EBM_NOT_CROSSING = 3     # true orbit oscillates in one well
EBM_TRUE_KINK = 4        # true orbit reaches r|kappa| = 1
EBM_DEGENERATE = 5       # true orbit is an equilibrium, separatrix or unresolved
EBM_STATUS_NAMES = ("valid", "omega_sq_nonpositive", "J_positive", "orbit_not_crossing_zero",
                    "orbit_kinks", "degenerate_orbit")
EBM_FLAG_MEANINGS = " ".join(EBM_STATUS_NAMES)

# Why a traced boundary value is NaN (the kink boundary in sigma1 or eta, see boundary.py).
BOUNDARY_FOUND = 0
BOUNDARY_KINKS_THROUGHOUT = 1     # the whole searched range kinks
BOUNDARY_NO_KINK_IN_RANGE = 2     # no point of the searched range kinks
BOUNDARY_INVALID_POINT = 3        # D, c, J, r outside the model's domain
BOUNDARY_EBM_NO_CROSSING = 4      # EBM's omega^2 keeps one sign over the range
BOUNDARY_REASON_NAMES = ("found", "kinks_throughout_range", "no_kink_in_range",
                         "invalid_point", "ebm_no_sign_change_in_range")

# Whether RK4's regime is within its tolerance of a degeneracy of the regime (solvers.RK4,
# from the classifier's margin, kinkmap._kernels._margin): there the regime may be wrong.
RK4_CLEAR = 0              # the margin exceeds RK4's tolerance
RK4_NEAR_SEPARATRIX = 1    # F(D) within it of F at a maximum of F (D itself on one: f(D) ~ 0)
RK4_NEAR_KINK_LIMIT = 2    # F(D) within it of F(1/r): a turning point on the kink limit
RK4_INVALID = 3            # the point lies outside the model's domain
RK4_STATUS_NAMES = ("clear", "near_separatrix", "near_kink_limit", "invalid")
