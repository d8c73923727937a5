"""The centreline kernel: Frenet-Serret by a fourth-order Magnus step on SE(3).

The seed builds the rod's conformation (its Figure 2) from kappa(s) and tau(s) through
T' = kappa N, N' = -kappa T + tau B, B' = -tau N, r' = T. The pose g = [[Q, r], [0, 1]],
Q = [T | N | B], obeys g' = g xi(s) with the twist xi = (d, e1), body Darboux vector
d = (tau, 0, kappa), e1 = (1, 0, 0). Each step [s_i, s_{i+1}] of length h is

    M0 = h/6 (xi_i + 4 xi_mid + xi_{i+1}),   M1 = h/12 (xi_{i+1} - xi_i),
    Omega = M0 + [M0, M1],                   g_{i+1} = g_i exp(Omega),

with exp on SE(3) in closed form (Rodrigues for the rotation, its integral for the
translation): the frame stays orthonormal to rounding and constant kappa, tau give the
exact helix at any step. Only the midpoint values come from an interpolant (a local cubic,
or the endpoint average where its stencil is ill-conditioned). ``kinkmap.centerline``
validates the input and calls :func:`frenet_serret`.
"""

import numpy as np
from numba import njit

from ._model import JIT

# Largest Lebesgue sum (sum of |Lagrange weights|) accepted for the midpoint cubic. It is
# 1.25 on a uniform grid and grows without bound when the neighbouring steps are much shorter
# than the step itself (e.g. a jump in kappa encoded by a nearly repeated s); beyond this the
# cubic would amplify data errors, and the step falls back to the endpoint average.
MAX_LEBESGUE = 4.0


@njit(**JIT)
def _midpoint_cubic(s, f, i):
    """Value at (s[i] + s[i+1]) / 2 of the Lagrange interpolant through up to 4 nodes
    around the interval [s[i], s[i+1]] (i-1..i+2, shifted inwards at the ends); the endpoint
    average where that stencil is ill-conditioned (see MAX_LEBESGUE)."""
    n = s.shape[0]
    npts = 4 if n >= 4 else n
    lo = i - 1
    if lo < 0:
        lo = 0
    if lo + npts > n:
        lo = n - npts
    x = 0.5 * (s[i] + s[i + 1])
    val = 0.0
    lebesgue = 0.0
    for a in range(lo, lo + npts):
        w = 1.0
        for b in range(lo, lo + npts):
            if b != a:
                w *= (x - s[b]) / (s[a] - s[b])
        val += w * f[a]
        lebesgue += abs(w)
    if lebesgue > MAX_LEBESGUE:
        return 0.5 * (f[i] + f[i + 1])
    return val


@njit(**JIT)
def _series(t2, first, nterms):
    """sum_k (-1)^k t^(2k) first! / (first + 2k)!, k = 0..nterms-1, nested (Horner)."""
    acc = 1.0
    for k in range(nterms - 1, 0, -1):
        acc = 1.0 - t2 / ((first + 2 * k - 1) * (first + 2 * k)) * acc
    return acc


@njit(**JIT)
def _se3_coefficients(theta):
    """sin(t)/t, (1 - cos t)/t^2, (t - sin t)/t^3 without cancellation at small t."""
    if theta < 1.0:
        # Taylor series to t^16: truncation error below 3e-20 relative for t < 1, whereas
        # t - sin t loses about 6 eps / t^2 to cancellation.
        t2 = theta * theta
        a = _series(t2, 1, 9)
        b = 0.5 * _series(t2, 2, 9)
        c = _series(t2, 3, 9) / 6.0
    else:
        sn = np.sin(theta)
        half = np.sin(0.5 * theta)
        a = sn / theta
        b = 2.0 * half * half / (theta * theta)
        c = (theta - sn) / (theta * theta * theta)
    return a, b, c


@njit(**JIT)
def frenet_serret(s, kappa, tau, frames, position):
    """Advance frame and position along the grid (Magnus-4 on SE(3), see module docstring).

    Parameters
    ----------
    s, kappa, tau : float64 arrays, shape (n,)
    frames : float64 array, shape (n, 3, 3)
        ``frames[0]`` holds the initial frame as rows (T, N, B); rows 1.. are written.
    position : float64 array, shape (n, 3)
        ``position[0]`` holds the origin; rows 1.. are written.
    """
    n = s.shape[0]
    R = np.empty((3, 3))
    for i in range(n - 1):
        h = s[i + 1] - s[i]
        km = _midpoint_cubic(s, kappa, i)
        tm = _midpoint_cubic(s, tau, i)
        # M0, rotation part: Simpson of the body Darboux vector (tau, 0, kappa); M0's
        # translation part is h e1.
        w1 = h / 6.0 * (tau[i] + 4.0 * tm + tau[i + 1])
        w3 = h / 6.0 * (kappa[i] + 4.0 * km + kappa[i + 1])
        # M1 = h/12 (d_{i+1} - d_i), translation part zero.
        b1 = h / 12.0 * (tau[i + 1] - tau[i])
        b3 = h / 12.0 * (kappa[i + 1] - kappa[i])
        # Omega = M0 + [M0, M1]; se(3) bracket [(w, h e1), (b, 0)] = (w x b, h e1 x b).
        o1 = w1
        o2 = w3 * b1 - w1 * b3
        o3 = w3
        v1 = h
        v2 = -h * b3
        v3 = 0.0
        theta = np.sqrt(o1 * o1 + o2 * o2 + o3 * o3)
        ca, cb, cc = _se3_coefficients(theta)
        # Rotation exp(hat(Omega)) = I + ca K + cb K^2, K = hat(o) (Rodrigues).
        K00, K01, K02 = 0.0, -o3, o2
        K10, K11, K12 = o3, 0.0, -o1
        K20, K21, K22 = -o2, o1, 0.0
        R[0, 0] = 1.0 + cb * (K00 * K00 + K01 * K10 + K02 * K20)
        R[0, 1] = ca * K01 + cb * (K00 * K01 + K01 * K11 + K02 * K21)
        R[0, 2] = ca * K02 + cb * (K00 * K02 + K01 * K12 + K02 * K22)
        R[1, 0] = ca * K10 + cb * (K10 * K00 + K11 * K10 + K12 * K20)
        R[1, 1] = 1.0 + cb * (K10 * K01 + K11 * K11 + K12 * K21)
        R[1, 2] = ca * K12 + cb * (K10 * K02 + K11 * K12 + K12 * K22)
        R[2, 0] = ca * K20 + cb * (K20 * K00 + K21 * K10 + K22 * K20)
        R[2, 1] = ca * K21 + cb * (K20 * K01 + K21 * K11 + K22 * K21)
        R[2, 2] = 1.0 + cb * (K20 * K02 + K21 * K12 + K22 * K22)
        # Translation in body coordinates: (I + cb K + cc K^2) v (integral of the rotation).
        kv1 = o2 * v3 - o3 * v2
        kv2 = o3 * v1 - o1 * v3
        kv3 = o1 * v2 - o2 * v1
        kkv1 = o2 * kv3 - o3 * kv2
        kkv2 = o3 * kv1 - o1 * kv3
        kkv3 = o1 * kv2 - o2 * kv1
        d1 = v1 + cb * kv1 + cc * kkv1
        d2 = v2 + cb * kv2 + cc * kkv2
        d3 = v3 + cb * kv3 + cc * kkv3
        for c in range(3):
            T = frames[i, 0, c]
            N = frames[i, 1, c]
            B = frames[i, 2, c]
            position[i + 1, c] = position[i, c] + d1 * T + d2 * N + d3 * B
            # Q_{i+1} = Q_i R with Q = [T|N|B]: row j of the new frame is sum_k R[k, j] row_k.
            for j in range(3):
                frames[i + 1, j, c] = R[0, j] * T + R[1, j] * N + R[2, j] * B
