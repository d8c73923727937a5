"""The Odijk-Skolnick-Fixman electrostatic persistence length of DNA
(:func:`osf_persistence_length`) and the ionic strength of a salt (:func:`ionic_strength`);
used only when asked for."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .. import checks
from ..checks import KinkmapTypeError
from ._shared import _argument, _parameter, _result

OSF_CONSTANT = 0.0324e-9
"""m mol/L: the OSF electrostatic persistence length of DNA is OSF_CONSTANT / I."""


@checks.checked
def ionic_strength(concentration, charges=(1, -1), stoichiometry=None):
    """Ionic strength I = 1/2 sum_i nu_i c z_i^2 of a salt at concentration c.

    Parameters
    ----------
    concentration : float or array_like
        Salt concentration c, mol/L, finite, ``>= 0``.
    charges : sequence of int, default (1, -1)
        Valences z_i of the salt's ions, e.g. (2, -1) for MgCl2 or ZnCl2.
    stoichiometry : sequence of int, optional
        Ions per formula unit nu_i, same length as `charges`. Default for two ions:
        the smallest neutral formula (|z2|/g, z1/g with g = gcd(z1, z2)), e.g. (1, 2)
        for charges (2, -1).

    Returns
    -------
    float or numpy.ndarray
        I, mol/L (NaCl: I = c; MgCl2: I = 3 c).

    Raises
    ------
    ValueError
        If the charges are not nonzero integers of both signs, the formula is not
        neutral, or the concentration is invalid.
    """
    c, scalar, _ = _argument("concentration", concentration, "mol/L", nonnegative=True)
    z = list(charges) if isinstance(charges, (list, tuple, np.ndarray)) else None
    if z is None:
        raise KinkmapTypeError(f"charges must be a sequence of nonzero integers, got "
                               f"charges={checks.shown(charges)}")
    if len(z) < 2 or any(isinstance(q, bool) or not isinstance(q, numbers.Integral) or q == 0
                         for q in z) or not (min(z) < 0 < max(z)):
        raise ValueError(f"charges must be nonzero integers of both signs, got {charges!r}")
    if stoichiometry is None:
        if len(z) != 2:
            raise ValueError("give stoichiometry for a salt of more than two ions")
        g = math.gcd(int(z[0]), int(z[1]))
        nu = [abs(int(z[1])) // g, abs(int(z[0])) // g]
    else:
        if not isinstance(stoichiometry, (list, tuple, np.ndarray)):
            raise KinkmapTypeError(f"stoichiometry must be a sequence of positive integers, "
                                   f"got stoichiometry={checks.shown(stoichiometry)}")
        nu = list(stoichiometry)
        if len(nu) != len(z) or any(isinstance(n, bool) or not isinstance(n, numbers.Integral)
                                    or n <= 0 for n in nu):
            raise ValueError(f"stoichiometry must be positive integers, one per charge, "
                             f"got {stoichiometry!r}")
    if sum(n * q for n, q in zip(nu, z)) != 0:
        raise ValueError(f"the formula is not neutral: sum nu*z = "
                         f"{sum(n * q for n, q in zip(nu, z))} for charges {z} and "
                         f"stoichiometry {nu}")
    return _result(0.5 * c * sum(n * q * q for n, q in zip(nu, z)), scalar)


@checks.checked
def osf_persistence_length(ionic_strength, *, bare: float = 50e-9):
    """Odijk-Skolnick-Fixman persistence length of DNA, L_p = L_0 + 0.0324 nm mol/L / I.

    The electrostatic part ``1 / (4 kappa_D^2 l_B)`` (Debye screening kappa_D, Bjerrum
    length l_B = 0.71 nm in water at 25 C, charges condensed to one per l_B) is
    0.0324 nm at I = 1 mol/L. Used only when asked for: kinkmap's models take a
    constant persistence length; pass ``persistence_length=osf_persistence_length(I)``
    to a model to use it at one concentration.

    Parameters
    ----------
    ionic_strength : float or array_like
        I, mol/L, finite, ``> 0`` (see :func:`ionic_strength`).
    bare : float, default 50e-9
        Non-electrostatic persistence length L_0, m, ``> 0``.

    Returns
    -------
    float or numpy.ndarray
        L_p, m.

    Raises
    ------
    ValueError
        If I is not finite and > 0, or `bare` is invalid.
    """
    bare = _parameter("bare", bare, "m", positive=True)
    I, scalar, arr = _argument("ionic_strength", ionic_strength, "mol/L", nonnegative=True)
    if np.any(arr == 0):
        raise ValueError("ionic_strength must be > 0 (mol/L): the OSF length diverges "
                         "without screening")
    return _result(bare + OSF_CONSTANT / I, scalar)
