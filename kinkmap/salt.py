"""Interfacial energy factor as a function of salt concentration (seed Eq. 12).

The seed closes its model with the Szyszkowski-Langmuir isotherm of Xiao, Huang and
Wang (2014)::

    sigma(eta) = sigma0 - Gamma_max R T ln(1 + K eta)            (seed Eq. 12)

and feeds ``sigma`` into the shape equation through ``sigma1 = sigma / A``
(seed Eq. 8-9), made dimensionless with the length unit ``l`` of the scene:
``sigma1 = sigma l**3 / A`` (see MODEL.md, "The salt model"). The seed writes "log";
the isotherm is the natural logarithm.

The seed gives no parameter values and its source (Xiao, Huang, Wang 2014, J. Biol.
Phys. 40:179-192) was not available to us, so every default below is ILLUSTRATIVE:
an order of magnitude, not a fitted value. Every parameter can be set.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any

import numpy as np

__all__ = ["GAS_CONSTANT", "BOLTZMANN", "SaltModel", "DEFAULT_SALT"]

GAS_CONSTANT = 8.314462618  # R, J/(mol K) (CODATA 2018, exact to these digits)
BOLTZMANN = 1.380649e-23    # k_B, J/K (SI, exact)

_ATTR_PREFIX = "salt_"
_DESCRIPTION = ("Szyszkowski-Langmuir isotherm, seed Eq. 12: "
                "sigma = sigma0 - gamma_max*R*T*ln(1 + K*eta); "
                "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9); "
                "defaults illustrative")
_UNITS = ("sigma0 N/m; gamma_max mol/m^2; temperature K; K L/mol; bending_stiffness J m; "
          "persistence_length m; length_unit m; eta mol/L")
# Relative tolerance for bending_stiffness == k_B T persistence_length when both are given.
_CONSISTENCY_RTOL = 1e-12


def _is_dataarray(obj: Any) -> bool:
    """Duck-typed test for xarray.DataArray (salt.py does not import xarray)."""
    return hasattr(obj, "dims") and hasattr(obj, "coords") and hasattr(obj, "where")


def _parameter(name: str, value: Any, unit: str, *, positive: bool = False,
               nonnegative: bool = False) -> float:
    """Return the model parameter ``value`` as a float, or raise ValueError naming it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a finite real number ({unit}), got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite real number ({unit}), got {value!r}")
    if positive and not value > 0.0:
        raise ValueError(f"{name} must be > 0 ({unit}), got {value!r}")
    if nonnegative and not value >= 0.0:
        raise ValueError(f"{name} must be >= 0 ({unit}), got {value!r}")
    return value


def _argument(name: str, values: Any, unit: str, *, nonnegative: bool) -> tuple[Any, bool]:
    """Check that ``values`` are real, finite (and ``>= 0`` if asked).

    Returns ``(values, scalar)``: a float64 ndarray for scalars and array-likes, the
    DataArray itself for xarray input (numpy ufuncs then keep its coords), and whether
    the input was a scalar.
    """
    arr = np.asarray(values)  # loads a dask-backed DataArray once, for the check only
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be real numbers ({unit}), got {values!r} "
                         f"of dtype {arr.dtype}")
    bad = ~np.isfinite(arr)
    if nonnegative:
        bad |= arr < 0
    if bad.any():
        allowed = "finite and >= 0" if nonnegative else "finite"
        raise ValueError(f"{name} must be {allowed} ({unit}); got {int(bad.sum())} "
                         f"value(s) that are not, e.g. {arr[bad].flat[0]!r}")
    if _is_dataarray(values):
        return values, False
    return arr.astype(np.float64, copy=False), arr.ndim == 0


def _result(values: Any, scalar: bool) -> Any:
    """Python float for scalar input, the array (ndarray or DataArray) otherwise."""
    return float(values) if scalar else values


@dataclasses.dataclass(frozen=True)
class SaltModel:
    r"""Interfacial energy factor against salt concentration, seed Eq. 12.

    .. math::

        \sigma(\eta) = \sigma_0 - \Gamma_{max} R T \ln(1 + K\eta),
        \qquad \sigma_1 = \sigma\, l^3 / A

    with :math:`\sigma_1` the dimensionless traction parameter of seed Eq. 9
    (the seed defines :math:`\sigma_1 = \sigma/A` after Eq. 8; ``l`` makes it
    dimensionless, see MODEL.md). ``R`` is :data:`GAS_CONSTANT`.

    All defaults are ILLUSTRATIVE orders of magnitude: the seed gives no values and
    its source (Xiao, Huang, Wang 2014, J. Biol. Phys. 40:179-192) was not available.

    Parameters
    ----------
    sigma0 : float, default 0.072
        Interfacial tension of the pure solvent, N/m (any finite real). Default: water
        at 25 C (0.0720 N/m).
    gamma_max : float, default 1e-6
        Saturation surface excess Gamma_max, mol/m^2, ``>= 0``. Default: an order of
        magnitude for a saturated adsorbed monolayer (about 1.7 nm^2 per molecule).
    temperature : float, default 298.15
        Temperature T, K, ``> 0``.
    K : float, default 1e3
        Adsorption constant, L/mol, ``>= 0``. Default puts the isotherm's knee
        (``K eta = 1``) at 1 mM, the Zn2+ range of Han et al. (1997).
    bending_stiffness : float or None, default None
        Bending stiffness A, J m, ``> 0``. ``None`` means
        ``k_B * temperature * persistence_length`` (about 2.06e-28 J m at the
        defaults). After construction this field always holds the value used.
    persistence_length : float or None, default None
        Persistence length L_p, m, ``> 0``. ``None`` means 50e-9 m (B-DNA) when
        `bending_stiffness` is None, and ``A / (k_B T)`` when it is given. Giving
        both raises ValueError unless ``A == k_B T L_p`` to 1e-12 relative.
    length_unit : float, default 1e-9
        Length unit l of the dimensionless model, m, ``> 0``. Default: the B-DNA
        radius, so that ``r = 1`` in the seed's units.

    Raises
    ------
    ValueError
        If a parameter is not a finite real number or is out of its range.

    Notes
    -----
    ``sigma`` becomes negative for ``ln(1 + K eta) > sigma0 / (Gamma_max R T)``; this
    is allowed, Eq. 9 stays defined and the traction changes sign.

    Examples
    --------
    >>> m = SaltModel()
    >>> eta = m.eta_for_sigma1(m.sigma1(1e-3))   # mol/L, round trip
    """

    sigma0: float = 0.072
    gamma_max: float = 1e-6
    temperature: float = 298.15
    K: float = 1e3
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    DEFAULT_PERSISTENCE_LENGTH = 50e-9  # m; class constant, not a field (no annotation)

    def __post_init__(self) -> None:
        checked = {
            "sigma0": _parameter("sigma0", self.sigma0, "N/m"),
            "gamma_max": _parameter("gamma_max", self.gamma_max, "mol/m^2", nonnegative=True),
            "temperature": _parameter("temperature", self.temperature, "K", positive=True),
            "K": _parameter("K", self.K, "L/mol", nonnegative=True),
            "length_unit": _parameter("length_unit", self.length_unit, "m", positive=True),
        }
        kT = BOLTZMANN * checked["temperature"]
        stiffness, persistence = self.bending_stiffness, self.persistence_length
        if stiffness is not None:
            stiffness = _parameter("bending_stiffness", stiffness, "J m", positive=True)
        if persistence is not None:
            persistence = _parameter("persistence_length", persistence, "m", positive=True)
        if stiffness is None:
            if persistence is None:
                persistence = self.DEFAULT_PERSISTENCE_LENGTH
            stiffness = kT * persistence
        elif persistence is None:
            persistence = stiffness / kT
        elif not math.isclose(stiffness, kT * persistence, rel_tol=_CONSISTENCY_RTOL):
            raise ValueError(
                f"bending_stiffness={stiffness!r} J m disagrees with "
                f"k_B*temperature*persistence_length={kT * persistence!r} J m; "
                "give one of them, or both consistent")
        checked["bending_stiffness"] = stiffness
        checked["persistence_length"] = persistence
        for name, value in checked.items():
            object.__setattr__(self, name, value)  # frozen: store the validated floats

    # -- Eq. 12 and its scaling to Eq. 9 -------------------------------------------------

    @property
    def scale(self) -> float:
        """``d sigma1 / d sigma = l**3 / A``, in m^2/N (so that sigma1 is dimensionless)."""
        return self.length_unit ** 3 / self.bending_stiffness

    @property
    def _rt_gamma(self) -> float:
        """Gamma_max R T, N/m: the isotherm's tension scale."""
        return self.gamma_max * GAS_CONSTANT * self.temperature

    def sigma(self, eta):
        """Interfacial energy factor sigma(eta), seed Eq. 12.

        Parameters
        ----------
        eta : float, array_like or xarray.DataArray
            Salt concentration, mol/L, finite and ``>= 0``.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            sigma in N/m, same shape as `eta` (float for scalar input). May be negative.

        Raises
        ------
        ValueError
            If `eta` is not real, not finite or negative.
        """
        eta, scalar = _argument("eta", eta, "mol/L", nonnegative=True)
        return _result(self.sigma0 - self._rt_gamma * np.log1p(self.K * eta), scalar)

    def sigma1(self, eta):
        """Dimensionless traction parameter ``sigma1 = sigma(eta) l**3 / A`` of seed Eq. 9.

        Parameters
        ----------
        eta : float, array_like or xarray.DataArray
            Salt concentration, mol/L, finite and ``>= 0``.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            sigma1 (dimensionless), same shape as `eta` (float for scalar input).

        Raises
        ------
        ValueError
            If `eta` is not real, not finite or negative.
        """
        return self.sigma(eta) * self.scale

    def eta_for_sigma1(self, sigma1):
        """Concentration at which the model gives `sigma1`: the inverse of :meth:`sigma1`.

        Closed form of seed Eq. 12 solved for eta::

            eta = (exp((sigma0 - sigma1 A / l**3) / (Gamma_max R T)) - 1) / K

        Parameters
        ----------
        sigma1 : float, array_like or xarray.DataArray
            Dimensionless traction parameter of seed Eq. 9, finite.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            eta in mol/L, same shape as `sigma1` (float for scalar input). NaN where no
            non-negative eta exists, i.e. ``sigma1 > sigma1(0) = sigma0 l**3 / A``, and
            everywhere when ``gamma_max * K == 0`` (the isotherm is flat, so eta is not
            determined by sigma1). ``inf`` where eta exists but exceeds the float range.

        Raises
        ------
        ValueError
            If `sigma1` is not real or not finite.
        """
        sigma1, scalar = _argument("sigma1", sigma1, "dimensionless", nonnegative=False)
        if self.gamma_max * self.K == 0.0:
            return _result(sigma1 * np.nan, scalar)
        # Difference in sigma1 units first: sigma1(0) is sigma0*scale to the last bit, so
        # eta = 0 round-trips exactly and rounding never produces a spurious x < 0.
        x = (self.sigma0 * self.scale - sigma1) / (self.scale * self._rt_gamma)
        with np.errstate(over="ignore"):
            eta = np.expm1(x) / self.K
        # x < 0 would give eta in (-1/K, 0): no physical concentration.
        eta = eta.where(x >= 0) if _is_dataarray(eta) else np.where(x >= 0, eta, np.nan)
        return _result(eta, scalar)

    # -- metadata --------------------------------------------------------------------------

    def attrs(self) -> dict[str, float | str]:
        """Parameters as flat netCDF attributes, keys prefixed ``salt_``.

        Returns
        -------
        dict of str to float or str
            One float per parameter (SI units as in the class docstring, K in L/mol),
            plus ``salt_model`` (the equation) and ``salt_units``.
        """
        out: dict[str, float | str] = {
            _ATTR_PREFIX + f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}
        out[_ATTR_PREFIX + "model"] = _DESCRIPTION
        out[_ATTR_PREFIX + "units"] = _UNITS
        return out

    @classmethod
    def from_attrs(cls, attrs: dict) -> "SaltModel":
        """Rebuild a model from :meth:`attrs` output (e.g. a map's ``ds.attrs``).

        Parameters
        ----------
        attrs : mapping
            Must hold every ``salt_<field>`` key; other keys are ignored.

        Returns
        -------
        SaltModel
            Equal to the model that wrote `attrs`.

        Raises
        ------
        ValueError
            If a parameter key is missing or its value is invalid.
        """
        names = [f.name for f in dataclasses.fields(cls)]
        missing = [_ATTR_PREFIX + n for n in names if _ATTR_PREFIX + n not in attrs]
        if missing:
            raise ValueError(f"attrs lacks the salt model keys {missing}; "
                             f"expected all of {[_ATTR_PREFIX + n for n in names]}")
        values = {}
        for n in names:
            value = attrs[_ATTR_PREFIX + n]
            values[n] = value.item() if isinstance(value, np.generic) else value
        return cls(**values)


DEFAULT_SALT = SaltModel()
"""The illustrative default :class:`SaltModel` (see its docstring for the values)."""
