"""Centreline of the rod from its curvature and torsion (Frenet-Serret).

The seed (Figure 2, text after Eq. 9) builds the DNA conformation from kappa(s) and tau(s)
through the Frenet-Serret formulas

    T' = kappa N,    N' = -kappa T + tau B,    B' = -tau N,    r' = T,

with torsion from the first integral of Eq. 8, ``kappa^2 (tau - m/2) = J``.

Method
------
Write the frame as the rotation Q = [T | N | B] (columns) and the pose as the rigid motion
g = [[Q, r], [0, 1]] in SE(3). Then g' = g xi(s) with the constant-shape twist
xi = (d, e1), body Darboux vector d = (tau, 0, kappa) and body velocity e1 = (1, 0, 0).
Each step [s_i, s_{i+1}] (length h) is a fourth-order Magnus step on SE(3):

    M0 = h/6 (xi_i + 4 xi_mid + xi_{i+1})      (Simpson for the integral of xi)
    M1 = h/12 (xi_{i+1} - xi_i)                (its first moment, Simpson)
    Omega = M0 + [M0, M1]                      (Magnus-4 for right multiplication)
    g_{i+1} = g_i exp(Omega)

The samples at both ends are used as given; only the midpoint value comes from a local cubic
(4-point Lagrange) interpolant of kappa and tau, so any grid spacing works. exp on SE(3) is
closed form (Rodrigues for the rotation, its integral for the translation), so

* the frame is advanced by an exact rotation: orthonormality drift is rounding only;
* Omega is a constant twist over the step, so r advances by the exact integral of the
  rotating tangent for that twist. For constant kappa and tau the commutator vanishes,
  M0 is exact and the result is the exact helix (or circle) at any step size.

For smooth kappa, tau the global error is O(h^4) in both frame and position. With fewer
than four samples the interpolant drops to the highest degree the samples allow; where the
neighbouring steps are much shorter than the step itself (a 4-point stencil whose Lagrange
weights sum in magnitude to more than 4, e.g. next to a nearly repeated s that encodes a jump
in kappa), that step uses the endpoint average instead (second order locally), so a jump
cannot make the cubic overshoot.

Lengths (s, position, 1/kappa, 1/tau) are in the scene's length unit, the unit of the seed's
Eq. 9 (its figures take the cross-section radius as that unit); the code is unit-agnostic.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["CenterlineResult", "centerline", "torsion_from_curvature"]

# Tolerance on the orthonormality of the user's (T0, N0); the accepted pair is then
# re-orthonormalised exactly, so this only guards against a wrong frame, not rounding.
_FRAME_TOL = 1e-10

# Largest Lebesgue sum (sum of |Lagrange weights|) accepted for the midpoint cubic. It is
# 1.25 on a uniform grid and grows without bound when the neighbouring steps are much shorter
# than the step itself (e.g. a jump in kappa encoded by a nearly repeated s); beyond this the
# cubic would amplify data errors, and the step falls back to the endpoint average.
_MAX_LEBESGUE = 4.0


# --------------------------------------------------------------------------- kernel
# cache=True: the kernel has one signature (float64 arrays) and is compiled once per
# machine; caching keeps import-and-first-call cheap for the CLI and for tests. It is
# safe under dask threads (nogil, no global state); numbagg's caveat concerns
# concurrent cache *writes* from several processes on first compile, which at worst
# recompiles.


@njit(cache=True, nogil=True)
def _midpoint_cubic(s, f, i):
    """Value at (s[i] + s[i+1]) / 2 of the Lagrange interpolant through up to 4 nodes
    around the interval [s[i], s[i+1]] (i-1..i+2, shifted inwards at the ends); the endpoint
    average where that stencil is ill-conditioned (see _MAX_LEBESGUE)."""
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
    if lebesgue > _MAX_LEBESGUE:
        return 0.5 * (f[i] + f[i + 1])
    return val


@njit(cache=True, nogil=True)
def _series(t2, first, nterms):
    """sum_k (-1)^k t^(2k) first! / (first + 2k)!, k = 0..nterms-1, nested (Horner)."""
    acc = 1.0
    for k in range(nterms - 1, 0, -1):
        acc = 1.0 - t2 / ((first + 2 * k - 1) * (first + 2 * k)) * acc
    return acc


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
def _frenet_serret_kernel(s, kappa, tau, frames, position):
    """Advance frame and position along the grid (Magnus-4 on SE(3), see module doc).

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


# --------------------------------------------------------------------------- wrapper
@dataclass(frozen=True, eq=False)      # eq=False: array fields have no scalar ==
class CenterlineResult:
    """Centreline and Frenet frame of the rod on an arclength grid.

    All lengths are in the scene's length unit (dimensionless in kinkmap's scaling).

    Attributes
    ----------
    s : numpy.ndarray, shape (n,)
        Arclength of the samples.
    position : numpy.ndarray, shape (n, 3)
        Centreline r(s).
    tangent, normal, binormal : numpy.ndarray, shape (n, 3)
        Unit vectors T(s), N(s), B(s) = T x N. With signed curvature, N is the normal of
        the signed convention (it flips with kappa's sign; see :func:`centerline`).
    curvature, torsion : numpy.ndarray, shape (n,)
        The input kappa(s) and tau(s) (tau broadcast to the grid), in 1/length.
    """

    s: np.ndarray
    position: np.ndarray
    tangent: np.ndarray
    normal: np.ndarray
    binormal: np.ndarray
    curvature: np.ndarray
    torsion: np.ndarray

    @property
    def frames(self):
        """numpy.ndarray, shape (n, 3, 3): the frame with rows (T, N, B) at each sample."""
        return np.stack((self.tangent, self.normal, self.binormal), axis=1)

    def to_dataset(self):
        """Return the centreline as an :class:`xarray.Dataset`.

        Returns
        -------
        xarray.Dataset
            Dimensions ``s`` (n) and ``xyz`` (3, coordinate labels "x", "y", "z").
            Variables ``position``, ``tangent``, ``normal``, ``binormal`` on (s, xyz) and
            ``curvature``, ``torsion`` on (s,). Units are "1": lengths are in the
            scene's length unit, curvature and torsion in its inverse.
        """
        import xarray as xr

        vec = ("s", "xyz")
        ds = xr.Dataset(
            {
                "position": (vec, self.position, {
                    "long_name": "centreline position r(s)", "units": "1"}),
                "tangent": (vec, self.tangent, {
                    "long_name": "unit tangent T = dr/ds", "units": "1"}),
                "normal": (vec, self.normal, {
                    "long_name": "principal normal N (signed-curvature convention)",
                    "units": "1"}),
                "binormal": (vec, self.binormal, {
                    "long_name": "binormal B = T x N", "units": "1"}),
                "curvature": ("s", self.curvature, {
                    "long_name": "signed curvature kappa", "units": "1"}),
                "torsion": ("s", self.torsion, {
                    "long_name": "torsion tau", "units": "1"}),
            },
            coords={
                "s": ("s", self.s, {"long_name": "arclength", "units": "1"}),
                "xyz": ("xyz", np.array(["x", "y", "z"]), {
                    "long_name": "Cartesian component"}),
            },
            attrs={
                "title": "Rod centreline from curvature and torsion",
                "source": "kinkmap.centerline: Frenet-Serret, 4th-order Magnus step on SE(3)",
                "references": "Wang, Zhang, Wang, Yang, Genet. Mol. Res. 15(2), 2016, Fig. 2",
                "comment": "lengths in the scene's length unit; T' = kappa N, "
                           "N' = -kappa T + tau B, B' = -tau N, r' = T",
            },
        )
        return ds


def _float_array(name, value):
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be real numbers (a float or an array of floats), "
                         f"got {value!r}") from exc
    return arr


def _check_finite(name, arr):
    flat = np.ravel(arr)
    bad = np.flatnonzero(~np.isfinite(flat))
    if bad.size:
        raise ValueError(f"{name} must be finite, got {float(flat[bad[0]])} at flat index "
                         f"{bad[:5].tolist()}")


def _vector3(name, value):
    arr = _float_array(name, value)
    if arr.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got shape {arr.shape}: {value!r}")
    _check_finite(name, arr)
    return arr


def centerline(s, kappa, tau, *, T0=(0.0, 0.0, 1.0), N0=(1.0, 0.0, 0.0),
               origin=(0.0, 0.0, 0.0)):
    """Reconstruct the rod's centreline from curvature and torsion samples.

    Integrates the Frenet-Serret equations T' = kappa N, N' = -kappa T + tau B,
    B' = -tau N, r' = T (seed, Figure 2) with a fourth-order Magnus step on SE(3):
    the frame is advanced by exact rotations (orthonormal to rounding) and the position by
    the exact integral of the tangent for the step's constant twist, so constant kappa and
    tau give the exact helix at any step size. See the module docstring for the scheme.

    Parameters
    ----------
    s : array_like, shape (n,)
        Arclength samples, strictly increasing, any spacing, n >= 2 (length unit).
    kappa : array_like, shape (n,)
        Curvature at the samples (1/length). Signed values are allowed: a negative kappa
        means the curve bends towards -N, and the equations hold as written.
    tau : float or array_like, shape (n,)
        Torsion at the samples (1/length); a scalar means constant torsion.
    T0 : array_like, shape (3,), optional
        Unit tangent at s[0]. Default (0, 0, 1).
    N0 : array_like, shape (3,), optional
        Unit normal at s[0], orthogonal to `T0`. Default (1, 0, 0). B0 = T0 x N0.
    origin : array_like, shape (3,), optional
        Position at s[0] (length unit). Default (0, 0, 0).

    Returns
    -------
    CenterlineResult
        Position and frame (T, N, B) at every sample.

    Raises
    ------
    ValueError
        If `s` is not 1-D, has fewer than 2 samples, is not strictly increasing, if
        `kappa` or `tau` do not match its length, if any input is not finite, or if
        `T0`, `N0` are not unit and orthogonal to within 1e-10.

    Notes
    -----
    Accuracy: O(h^4) globally for smooth kappa, tau (h the largest step); kappa and tau
    are used as given at the samples and interpolated by a local cubic only at step
    midpoints, so data with a jump in value or slope converge at a lower order near it.
    A jump can be encoded by two samples a tiny distance apart: the steps next to it then
    use the endpoint average rather than the cubic (see the module docstring). With 2 or 3
    samples the interpolant is linear or quadratic.
    """
    s_arr = _float_array("s", s)
    if s_arr.ndim != 1:
        raise ValueError(f"s must be 1-D, got shape {s_arr.shape}")
    n = s_arr.shape[0]
    if n < 2:
        raise ValueError(f"s must have at least 2 samples, got {n}")
    _check_finite("s", s_arr)
    ds = np.diff(s_arr)
    if not np.all(ds > 0.0):
        i = int(np.flatnonzero(~(ds > 0.0))[0])
        raise ValueError(f"s must be strictly increasing, got s[{i}] = {float(s_arr[i])} >= "
                         f"s[{i + 1}] = {float(s_arr[i + 1])}")

    k_arr = _float_array("kappa", kappa)
    if k_arr.shape != (n,):
        raise ValueError(f"kappa must have the shape of s, {(n,)}, got {k_arr.shape}")
    _check_finite("kappa", k_arr)

    t_arr = _float_array("tau", tau)
    if t_arr.ndim == 0:
        t_arr = np.full(n, float(t_arr))
    elif t_arr.shape != (n,):
        raise ValueError(f"tau must be a scalar or have the shape of s, {(n,)}, "
                         f"got {t_arr.shape}")
    _check_finite("tau", t_arr)

    t0 = _vector3("T0", T0)
    n0 = _vector3("N0", N0)
    r0 = _vector3("origin", origin)
    for name, vec in (("T0", t0), ("N0", n0)):
        norm = float(np.linalg.norm(vec))
        if abs(norm - 1.0) > _FRAME_TOL:
            raise ValueError(f"{name} must be a unit vector (|{name}| - 1 within "
                             f"{_FRAME_TOL:g}), got {vec.tolist()} with norm {norm!r}")
    dot = float(t0 @ n0)
    if abs(dot) > _FRAME_TOL:
        raise ValueError(f"T0 and N0 must be orthogonal (|T0 . N0| within {_FRAME_TOL:g}), "
                         f"got T0 = {t0.tolist()}, N0 = {n0.tolist()}, T0 . N0 = {dot!r}")
    # Exact re-orthonormalisation of the accepted frame (Gram-Schmidt).
    t0 = t0 / np.linalg.norm(t0)
    n0 = n0 - (t0 @ n0) * t0
    n0 = n0 / np.linalg.norm(n0)
    b0 = np.cross(t0, n0)

    frames = np.empty((n, 3, 3))
    frames[0, 0], frames[0, 1], frames[0, 2] = t0, n0, b0
    position = np.empty((n, 3))
    position[0] = r0
    s_arr = np.ascontiguousarray(s_arr)
    k_arr = np.ascontiguousarray(k_arr)
    t_arr = np.ascontiguousarray(t_arr)
    _frenet_serret_kernel(s_arr, k_arr, t_arr, frames, position)

    return CenterlineResult(
        s=s_arr.copy(), position=position,
        tangent=frames[:, 0, :].copy(), normal=frames[:, 1, :].copy(),
        binormal=frames[:, 2, :].copy(), curvature=k_arr.copy(), torsion=t_arr.copy(),
    )


def torsion_from_curvature(kappa, J, m):
    """Torsion from the first integral of the seed's Eq. 8, kappa^2 (tau - m/2) = J.

    Parameters
    ----------
    kappa : float or array_like
        Curvature (1/length), signed allowed.
    J : float
        Integration constant of Eq. 8 (1/length^3). J = 0 gives tau = m/2 everywhere,
        including where kappa = 0.
    m : float
        The seed's m = omega_3 - a/2 (1/length). The seed does not give a value for m
        (not even for its Figure 2); it is required here, and wherever kinkmap needs it
        (e.g. to redraw Figure 2) it is a settable parameter whose default is a choice,
        not a value from the paper.

    Returns
    -------
    float or numpy.ndarray
        tau = m/2 + J / kappa^2 (1/length), with the shape of `kappa`.

    Raises
    ------
    ValueError
        If `J` or `m` is not a finite real number, if `kappa` has non-finite values, or
        if J != 0 and some kappa = 0 (the relation then has no solution: kappa^2 (...) = 0).
    """
    k_arr = _float_array("kappa", kappa)
    _check_finite("kappa", k_arr)
    J_val = _float_array("J", J)
    m_val = _float_array("m", m)
    for name, val in (("J", J_val), ("m", m_val)):
        if val.ndim != 0 or not np.isfinite(val):
            raise ValueError(f"{name} must be a finite real number, got {val!r}")
    J_val = float(J_val)
    m_val = float(m_val)
    if J_val == 0.0:
        tau = np.full(k_arr.shape, 0.5 * m_val)
    else:
        if np.any(k_arr == 0.0):
            raise ValueError(f"kappa must be nonzero when J != 0 (kappa^2 (tau - m/2) = J "
                             f"has no solution at kappa = 0), got J = {J_val!r} and kappa "
                             f"= 0 at index {np.flatnonzero(np.atleast_1d(k_arr) == 0.0)[:5].tolist()}")
        tau = 0.5 * m_val + J_val / (k_arr * k_arr)
    if tau.ndim == 0:
        return float(tau)
    return tau
