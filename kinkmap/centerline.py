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

from . import checks
from ._kernels._centerline import frenet_serret

__all__ = ["CenterlineResult", "centerline", "torsion_from_curvature"]

# Tolerance on the orthonormality of the user's (T0, N0); the accepted pair is then
# re-orthonormalised exactly, so this only guards against a wrong frame, not rounding.
_FRAME_TOL = 1e-10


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
    return checks.real_array(name, value)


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


@checks.checked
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
    frenet_serret(s_arr, k_arr, t_arr, frames, position)

    return CenterlineResult(
        s=s_arr.copy(), position=position,
        tangent=frames[:, 0, :].copy(), normal=frames[:, 1, :].copy(),
        binormal=frames[:, 2, :].copy(), curvature=k_arr.copy(), torsion=t_arr.copy(),
    )


@checks.checked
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
        The seed's m (1/length): m = 2 omega_3 - a = (C/A) Delta, the form with which
        its Eq. 8 follows from Eq. 7 (it prints m = omega_3 - a/2, see docs/slips.md;
        tau = m/2 + J/kappa^2 holds with either reading). The seed does not give a value for m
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
