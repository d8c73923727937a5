"""Numba kernels for the seed's Eq. 9 and its potential, in digit-keeping forms.

The scalar functions take plain floats. ``s`` arguments are ``sqrt(1 - r^2 k^2)``;
callers pass them in so that points near the kink limit r|k| = 1 can be parametrised by
``s`` itself without losing digits (see ``_exact``). ``force_array`` and
``potential_array`` evaluate f and F over an array (for ``kinkmap.model``).

Notation (docs/model.md): the force of Eq. 9 (kappa'' + f(kappa) = 0) and its potential,

    f(k) = -J^2/k^3 - c k + k^3/2 + (2 pi sigma1/(r k))(1 - 1/sqrt(1 - r^2 k^2)),
    F(k) = J^2/(2k^2) - c k^2/2 + k^4/8 + (2 pi sigma1/r) ln(1 + sqrt(1 - r^2 k^2)),

F' = f. F keeps the 1/r of the traction term that the seed's Hamiltonian drops.

``JIT`` holds the options of every kernel: ``nogil`` (dask threads call them),
``cache=True`` (compiled once per machine, loaded from ``__pycache__`` afterwards; see
``_batch`` for what invalidates the cache) and ``error_model="numpy"`` (a division by
zero gives inf/NaN, which the kernels test for, rather than raising).
"""

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
EPS = 2.220446049250313e-16

JIT = dict(nogil=True, cache=True, error_model="numpy")


@njit(**JIT)
def root_one_minus_sq(x):
    """sqrt(1 - x^2) for |x| <= 1, as sqrt((1-|x|)(1+|x|)): exact digits near |x| = 1."""
    a = abs(x)
    if a >= 1.0:
        return 0.0
    return math.sqrt((1.0 - a) * (1.0 + a))


@njit(**JIT)
def log1p_ratio(y):
    """log1p(y) / y, continuous at y = 0 (series below |y| < 1e-4, error < 1e-17)."""
    if abs(y) < 1e-4:
        return 1.0 - y * (0.5 - y * (1.0 / 3.0 - 0.25 * y))
    return math.log1p(y) / y


@njit(**JIT)
def traction_force(k, s, sigma1, r):
    """Traction part of f (Eq. 9) without cancellation.

    (2 pi sigma1/(r k))(1 - 1/s) == -2 pi sigma1 r k / ((1 + s) s); requires s > 0.
    """
    return -TWO_PI * sigma1 * r * k / ((1.0 + s) * s)


@njit(**JIT)
def force(k, s, sigma1, c, J, r):
    """f(k) of Eq. 9 (kappa'' + f(kappa) = 0); ``s = sqrt(1 - r^2 k^2) > 0``."""
    val = -c * k + 0.5 * k * k * k + traction_force(k, s, sigma1, r)
    if J != 0.0:
        val -= J * J / (k * k * k)
    return val


@njit(**JIT)
def force_scale(k, s, sigma1, c, J, r):
    """Sum of the magnitudes of the terms of f(k): the scale of its rounding error."""
    val = abs(c * k) + 0.5 * abs(k) ** 3 + abs(traction_force(k, s, sigma1, r))
    if J != 0.0:
        val += J * J / abs(k) ** 3
    return val


@njit(**JIT)
def potential(k, s, sigma1, c, J, r):
    """F(k), the potential of Eq. 9 with the 1/r factor the seed's Hamiltonian drops."""
    k2 = k * k
    val = -0.5 * c * k2 + 0.125 * k2 * k2 + (TWO_PI * sigma1 / r) * math.log1p(s)
    if J != 0.0:
        val += 0.5 * J * J / k2
    return val


@njit(**JIT)
def _bracket(y, den, k, D, sigma1, c, J, r):
    """B(k) given y with log1p(y) = ln((1 + sD)/(1 + sk)) and den = (sD + sk)(1 + sk)."""
    b = -0.5 * c + 0.125 * (D * D + k * k) - TWO_PI * sigma1 * r * log1p_ratio(y) / den
    if J != 0.0:
        b -= 0.5 * J * J / (D * D * k * k)
    return b


@njit(**JIT)
def energy_bracket(k, sk, D, sD, sigma1, c, J, r):
    """B(k) with F(D) - F(k) = (D - k)(D + k) B(k), free of cancellation.

    B is even in k and D. B(k) = 0 (k != -D) marks the far turning points of the
    orbit started at rest from D; B(D) = f(D) / (2 D).
    """
    den = (sD + sk) * (1.0 + sk)           # > 0 because |D| < 1/r gives sD > 0
    y = -r * r * (D - k) * (D + k) / den   # ln((1 + sD)/(1 + sk)) = log1p(y)
    return _bracket(y, den, k, D, sigma1, c, J, r)


@njit(**JIT)
def energy_bracket_cusp(k, sk, D, sD, sigma1, c, J, r):
    """energy_bracket for k and D next to the cusp r k = 1, from the s values.

    There s = sqrt(1 - r^2 k^2) is the accurate variable (a turning point 1e-18 short of
    1/r rounds to k = 1/r, its s = 2e-9 does not), and log1p's argument
    -r^2 (D - k)(D + k) / ((sD + sk)(1 + sk)) is exactly (sD - sk) / (1 + sk).
    """
    den = (sD + sk) * (1.0 + sk)
    return _bracket((sD - sk) / (1.0 + sk), den, k, D, sigma1, c, J, r)


@njit(**JIT)
def energy_bracket_scale(k, sk, D, sD, sigma1, c, J, r):
    """Magnitude of the terms of B(k): the scale of its rounding error."""
    den = (sD + sk) * (1.0 + sk)
    y = -r * r * (D - k) * (D + k) / den
    val = 0.5 * abs(c) + 0.125 * (D * D + k * k) + abs(TWO_PI * sigma1 * r * log1p_ratio(y) / den)
    if J != 0.0:
        val += 0.5 * J * J / (D * D * k * k)
    return val


@njit(**JIT)
def energy_gap(k, sk, D, sD, sigma1, c, J, r):
    """F(D) - F(k) = 2 x (kinetic energy kappa'^2/2 at curvature k), cancellation-free."""
    return (D - k) * (D + k) * energy_bracket(k, sk, D, sD, sigma1, c, J, r)


@njit(**JIT)
def reduced_force(k, s, sigma1, c, J, r):
    """h = f(k)/k as a function of k > 0; concave in k^2 for sigma1 >= 0 (see _exact)."""
    val = -c + 0.5 * k * k - TWO_PI * sigma1 * r / ((1.0 + s) * s)
    if J != 0.0:
        k2 = k * k
        val -= J * J / (k2 * k2)
    return val


@njit(**JIT)
def reduced_force_slope(k, s, sigma1, c, J, r):
    """d h / d(k^2): strictly decreasing in k^2 for sigma1 >= 0."""
    x = k * k
    val = 0.5 - TWO_PI * sigma1 * r * r * r * (1.0 + 2.0 * s) / (2.0 * s * s * s * (1.0 + s) ** 2)
    if J != 0.0:
        val += 2.0 * J * J / (x * x * x)
    return val


@njit(**JIT)
def force_array(k, sigma1, c, J, r, out):
    """out[i] = f(k[i]); NaN outside r|k| < 1, and at k = 0 for J > 0."""
    for i in range(k.size):
        if r * abs(k[i]) < 1.0 and (k[i] != 0.0 or J == 0.0):
            s = root_one_minus_sq(r * k[i])
            out[i] = force(k[i], s, sigma1, c, J, r)
        else:
            out[i] = np.nan


@njit(**JIT)
def potential_array(k, sigma1, c, J, r, out):
    """out[i] = F(k[i]); NaN outside r|k| <= 1, and at k = 0 for J > 0."""
    for i in range(k.size):
        if r * abs(k[i]) <= 1.0 and (k[i] != 0.0 or J == 0.0):
            s = root_one_minus_sq(r * k[i])
            out[i] = potential(k[i], s, sigma1, c, J, r)
        else:
            out[i] = np.nan
