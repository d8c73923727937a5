"""The rod curvature equation (the seed's Eq. 9): parameters, validation, f and F.

    kappa'' + f(kappa) = 0,  kappa(0) = D,  kappa'(0) = 0,
    f(k) = -J^2/k^3 - c k + k^3/2 + (2 pi sigma1/(r k)) (1 - 1/sqrt(1 - r^2 k^2)),
    F(k) = J^2/(2 k^2) - c k^2/2 + k^4/8 + (2 pi sigma1/r) ln(1 + sqrt(1 - r^2 k^2)).

Lengths are in the scene's unit (the seed takes r = 1); sigma1 = sigma/A is the
interfacial factor over the bending stiffness, c and J the integration constants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import checks
from ._kernels import _model

__all__ = ["Params", "validate_params", "validate_model", "force", "potential", "kink_limit",
           "J_MIN"]

J_MIN = 1e-50
"""The smallest J r^3 > 0 of the domain (J = 0 is in it). Below, the wall J^2/(2 kappa^2)
is too thin for double precision: J^2 and the cube of its turning point's curvature
underflow and the critical points of F near kappa = 0 fall below the classifier's search
floor, so results are erratic (on random points, 45 % of the oscillations at J r^3 = 1e-60
crossed kappa = 0 with half the omega; none at 1e-55). J r^3 is J in the scaling r = 1.
As J -> 0+ an orbit that stays on one side of kappa = 0 at J = 0 tends to that orbit, and
one that crosses zero at J = 0 bounces off the wall instead: it tends to |kappa(s)| of the
J = 0 orbit, with half its period (docs/methods.md)."""


@dataclass(frozen=True)
class Params:
    """One validated parameter point of Eq. 9.

    Attributes
    ----------
    D : float
        Initial curvature kappa(0) (1/length), 0 < |D| < 1/r.
    sigma1 : float
        Interfacial factor sigma/A (1/length^3 in the scene's units); any finite real.
    c : float
        Integration constant c of Eq. 8-9 (1/length^2); any finite real.
    J : float
        Integration constant J = kappa^2 (tau - m/2) (1/length^3): 0, or J r^3 >=
        :data:`J_MIN`.
    r : float
        Cross-section radius (length), r > 0.
    """

    D: float
    sigma1: float
    c: float = 0.0
    J: float = 0.0
    r: float = 1.0


def _finite_float(name: str, value) -> float:
    return checks.real(name, value)


@checks.checked
def validate_model(sigma1, c=0.0, J=0.0, r=1.0) -> tuple[float, float, float, float]:
    """Check the parameters other than D: sigma1, c finite; J = 0 or J r^3 >= 1e-50; r > 0.

    Parameters
    ----------
    sigma1, c, J, r : real number
        An int, a float or a numpy scalar each (the type rule of :mod:`kinkmap.checks`).

    Returns
    -------
    tuple of float
        ``(sigma1, c, J, r)``.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If a parameter is not a real number (a str such as "0.5", a bool, None, ...).
    ValueError
        Naming the parameter, its value and the valid range otherwise; J must be 0 or
        J r^3 >= :data:`J_MIN` (1e-50).
    """
    sigma1 = _finite_float("sigma1", sigma1)
    c = _finite_float("c", c)
    J = _finite_float("J", J)
    r = _finite_float("r", r)
    if r <= 0.0:
        raise ValueError(f"r must be > 0 (cross-section radius), got r={r!r}")
    if J < 0.0:
        raise ValueError(f"J must be >= 0, got J={J!r}")
    if J > 0.0 and J * r * r * r < J_MIN:        # (r**3 of a float may raise OverflowError)
        raise ValueError(
            f"J must be 0 or at least {J_MIN:g}/r^3 = {J_MIN / r / r / r:.3g} (r = {r!r}), got "
            f"J={J!r}: a thinner wall J^2/(2 kappa^2) is beyond double precision. Use J = 0; "
            "the limit J -> 0+ is the J = 0 orbit, except that one crossing kappa = 0 bounces "
            "off the wall instead: |kappa(s)| of it, with half its period")
    return sigma1, c, J, r


@checks.checked
def validate_params(D, sigma1, c=0.0, J=0.0, r=1.0) -> Params:
    """Check one parameter point against the model's domain.

    Parameters
    ----------
    D, sigma1, c, J, r : real number
        An int, a float or a numpy scalar each.

    Returns
    -------
    Params

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If a parameter is not a real number (a str such as "0.5", a bool, None, ...).
    ValueError
        Naming the parameter, its value and the valid range: r > 0, 0 < |D| < 1/r,
        J = 0 or J r^3 >= :data:`J_MIN`, sigma1 and c any finite real.
    """
    sigma1, c, J, r = validate_model(sigma1, c, J, r)
    D = _finite_float("D", D)
    if D == 0.0 or r * abs(D) >= 1.0:
        raise ValueError(
            f"D must satisfy 0 < |D| < 1/r = {1.0 / r!r} (the kink limit r|kappa| = 1), got D={D!r}")
    return Params(D, sigma1, c, J, r)


def _apply(kernel, k, sigma1, c, J, r):
    sigma1, c, J, r = validate_model(sigma1, c, J, r)
    karr = checks.real_array("k", k)
    out = np.empty(karr.size)
    kernel(np.ascontiguousarray(karr.ravel()), sigma1, c, J, r, out)
    out = out.reshape(karr.shape)
    return float(out) if out.ndim == 0 else out


@checks.checked
def force(k, sigma1, c=0.0, J=0.0, r=1.0):
    """f(kappa) of Eq. 9, cancellation-free; NaN outside |k| < 1/r (and at k = 0 if J > 0).

    Parameters
    ----------
    k : float or array_like
        Curvature (1/length): a real number or an array of them (NaN gives NaN).
    sigma1, c, J, r : float
        Model parameters (see :class:`Params`), real numbers.

    Returns
    -------
    float or numpy.ndarray
        A float for a number `k`, an array of its shape otherwise.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If `k` or a parameter is not a real number (or array of them).
    ValueError
        If a parameter lies outside the model's domain (J = 0 or J r^3 >= 1e-50, r > 0,
        finite).
    """
    return _apply(_model.force_array, k, sigma1, c, J, r)


@checks.checked
def potential(k, sigma1, c=0.0, J=0.0, r=1.0):
    """F(kappa), the potential of Eq. 9 with F' = f (includes the 1/r the seed drops).

    Defined on |k| <= 1/r (k != 0 if J > 0), NaN elsewhere; parameters, return value and
    errors as for :func:`force`.
    """
    return _apply(_model.potential_array, k, sigma1, c, J, r)


@checks.checked
def kink_limit(r=1.0) -> float:
    """The curvature 1/r at which Eq. 9's traction term diverges (the kink onset).

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If `r` is not a real number.
    ValueError
        Unless r is finite and > 0.
    """
    r = _finite_float("r", r)
    if r <= 0.0:
        raise ValueError(f"r must be > 0 (cross-section radius), got r={r!r}")
    return 1.0 / r
