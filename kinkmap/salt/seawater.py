"""Seawater against air: the shipped correlations of Nayar et al. (2014)
(:class:`SeawaterSalt`, the default seawater law, and :data:`SEAWATER`) and of Sharqawy
et al. (2010) (:class:`SharqawySeawaterSalt`), read from ``kinkmap/data/salts/``."""

from __future__ import annotations

import dataclasses
import functools
import tomllib
import warnings
from importlib import resources
from typing import Any, ClassVar

import numpy as np

from .. import checks
from ._shared import (_ATTR_PREFIX, GAS_CONSTANT, SaltExtrapolationWarning, _argument, _flag,
                      _parameter, _result, _where)
from .base import SaltLaw
from .linear import LinearSalt
from .szyszkowski import SaltModel


@functools.cache
def _seawater_data(correlation: str) -> dict:
    """The package data of a seawater correlation (coefficients, validity, citation):
    ``kinkmap/data/salts/seawater_<correlation>.toml``."""
    path = resources.files("kinkmap").joinpath("data", "salts", f"seawater_{correlation}.toml")
    return tomllib.loads(path.read_text(encoding="utf-8"))


@dataclasses.dataclass(frozen=True)
class _Seawater(SaltLaw):
    """What kinkmap's seawater correlations share: ``sigma_sw = sigma_w(T) x (a factor of
    t and S)``, the IAPWS pure-water tension sigma_w, the salinity ``S = eta M / rho``
    and the validity range, all read from the correlation's package data, and the fields
    (``temperature``, ``density``, ``molar_mass``, ``extrapolate`` and the mechanics).

    A subclass is a frozen dataclass with no fields of its own; it names its data file
    (``correlation``) and implements ``_coefficient`` and the law.
    """

    correlation: ClassVar[str] = ""   # seawater_<correlation>.toml; salt_correlation
    # salt_units in the order of the maps written before the registry
    units_order = ("density", "molar_mass", "temperature", "bending_stiffness",
                   "persistence_length", "length_unit", "eta")

    temperature: float = 298.15
    density: float = 1.0
    molar_mass: float = 58.443
    extrapolate: bool = False
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    @property
    def _data(self) -> dict:
        return _seawater_data(self.correlation)

    def _checked(self, temperature):
        out = {"density": _parameter("density", self.density, "kg/L", positive=True),
               "molar_mass": _parameter("molar_mass", self.molar_mass, "g/mol", positive=True),
               "extrapolate": _flag("extrapolate", self.extrapolate)}
        data = self._data
        lo, hi = data["validity"]["temperature_min"], data["validity"]["temperature_max"]
        if not lo <= temperature <= hi:
            msg = (f"temperature = {temperature!r} K is outside the seawater correlation's "
                   f"({data['short_citation']}) validity range {lo:g}-{hi:g} K "
                   f"({lo - 273.15:.4g}-{hi - 273.15:.4g} C)")
            if not out["extrapolate"]:
                raise ValueError(msg + "; pass extrapolate=True to use it anyway")
            if not temperature < data["pure_water"]["critical_temperature"]:
                raise ValueError(msg + " and not below water's critical temperature")
            warnings.warn(msg + "; extrapolating, as asked by extrapolate=True",
                          SaltExtrapolationWarning, stacklevel=4)
        return out

    def label(self) -> str:
        return f"seawater ({self._data['short_citation']}), T = {self.temperature:.5g} K"

    @property
    def citation(self) -> str:
        """The correlation's source, with its DOI."""
        return f"{self._data['citation']}, doi:{self._data['doi']}"

    @property
    def sigma_water(self) -> float:
        """Pure-water tension sigma_w(T) of the IAPWS release, N/m."""
        w = self._data["pure_water"]
        tau = 1.0 - self.temperature / w["critical_temperature"]
        return w["B"] * tau ** w["mu"] * (1.0 + w["b"] * tau)

    @property
    def _coefficient(self) -> float:
        """The correlation's salinity factor at this temperature (see each law)."""
        raise NotImplementedError

    @property
    def _salinity_per_eta(self) -> float:
        """M / rho, g/kg per mol/L: S = eta M / rho."""
        return self.molar_mass / self.density

    def salinity(self, eta):
        """Salinity S = eta M / rho, g/kg, of concentrations `eta` (mol/L)."""
        eta, scalar, _ = _argument("eta", eta, "mol/L", nonnegative=True)
        return _result(eta * self._salinity_per_eta, scalar)

    @property
    def eta_valid(self):
        v = self._data["validity"]
        return (v["salinity_min"] / self._salinity_per_eta,
                v["salinity_max"] / self._salinity_per_eta)

    def _range_reason(self):
        return (f"salinity S <= {self._data['validity']['salinity_max']:g} g/kg, the "
                "correlation's validity range")

    @property
    def direction(self) -> int:
        return int(np.sign(self._coefficient))

    def _valid_inverse(self, sigma1, eta, keep):
        """`eta` where `keep`, NaN elsewhere and, unless extrapolate=True, above the
        validity bound. The bound is compared in sigma1, computed as :meth:`sigma1`
        computes it, so that the top salinity itself round-trips (in eta, rounding
        would put it a few ulps above)."""
        if not self.extrapolate:
            top = self.eta_valid[1]
            keep = keep & (sigma1 <= float(self._sigma(np.asarray(top))) * self.scale)
            eta = np.minimum(eta, top)
        return _where(keep, eta)

    def attrs(self) -> dict[str, Any]:
        # salt_correlation tells the two seawater laws apart in maps of kinkmap
        # versions whose only seawater law was Sharqawy et al. (2010) (SaltLaw.from_attrs)
        out = super().attrs()
        out[_ATTR_PREFIX + "correlation"] = self.correlation
        return out


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class SeawaterSalt(_Seawater):
    r"""Surface tension of seawater against air: the reference correlation of Nayar,
    Panchanathan, McKinley and Lienhard (2014), kinkmap's default seawater law.

    .. math::

        \sigma_{sw} = \sigma_w(T)\,(1 + b_1 S + b_2 S t),\qquad
        \sigma_w = B\,\tau^{\mu}(1 + b\,\tau),\ \tau = 1 - T/T_c

    K. G. Nayar, D. Panchanathan, G. H. McKinley and J. H. Lienhard V, "Surface tension
    of seawater", J. Phys. Chem. Ref. Data 43 (2014) 043103, doi:10.1063/1.4899037
    (adopted as IAPWS Guideline G14-19); sigma_w is the IAPWS pure-water tension
    (R1-76(2014), the same equation as the 1994 release). ``t`` in degrees C,
    ``T = t + 273.15`` K, ``S`` the absolute salinity in g/kg; b1 = 3.766e-4 kg/g,
    b2 = 2.347e-6 kg/(g C), B = 0.2358 N/m, b = -0.625, mu = 1.256, Tc = 647.096 K
    (package data ``kinkmap/data/salts/seawater_nayar2014.toml``). Valid for 1-92 C
    and 0 <= S <= 131 g/kg (measured 20-131 g/kg, pure water at S = 0); mean absolute
    deviation from the data 0.19 %, largest 0.60 %.

    In eta the law is linear: it is the :class:`LinearSalt` given by :meth:`linear`,
    ``sigma0 = sigma_w``, ``increment = sigma_w (b1 + b2 t) M / rho``. The older
    correlation of Sharqawy, Lienhard and Zubair (2010) is
    :class:`SharqawySeawaterSalt` (``model = "seawater_sharqawy2010"``); docs/salt.md
    compares the two.

    Concentration: ``eta = S rho / M`` (mol/L), i.e. ``S = eta M / rho``, treating sea
    salt as one solute of molar mass M (default 58.443 g/mol: NaCl-equivalent
    moles, NaCl being the main salt) in a solution of constant density rho (default
    1.0 kg/L; seawater's density is 0.99-1.03 kg/L up to S = 40 g/kg, so the
    conversion is good to about 3 % there, and rises to about 1.1 kg/L at 131 g/kg:
    pass `density` for brines). The validity bound S <= 131 g/kg is
    ``eta <= 131 rho / M`` = 2.24 mol/L at the defaults.

    Parameters
    ----------
    temperature : float, default 298.15
        K, within 274.15-365.15 (1-92 C).
    density : float, default 1.0
        Solution density rho for the conversion, kg/L, ``> 0``.
    molar_mass : float, default 58.443
        Molar mass M of the salt counted by eta, g/mol, ``> 0``.
    extrapolate : bool, default False
        Allow temperatures and salinities outside the validity range, with a
        :class:`SaltExtrapolationWarning` instead of a ValueError (temperatures at or
        above water's critical point are still refused).
    bending_stiffness, persistence_length, length_unit
        As for :class:`SaltModel` (J m, m, m).

    Raises
    ------
    ValueError
        If a parameter is invalid, or the temperature is outside 1-92 C without
        `extrapolate`.

    Examples
    --------
    >>> sw = SeawaterSalt(temperature=298.15)
    >>> round(sw.sigma(0.0) * 1e3, 2)      # pure water at 25 C, mN/m
    71.97
    >>> round(sw.sigma(0.6) * 1e3, 2)      # S = 35.07 g/kg
    73.07
    """

    law = "seawater"
    correlation = "nayar2014"
    description = ("seawater against air, Nayar, Panchanathan, McKinley and Lienhard 2014 "
                   "(J. Phys. Chem. Ref. Data 43:043103, doi:10.1063/1.4899037): "
                   "sigma = sigma_w(T)*(1 + b1*S + b2*S*t), S = eta*molar_mass/density "
                   "g/kg, sigma_w IAPWS; valid 1-92 C, S <= 131 g/kg, 0.19 % mean "
                   "deviation; sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")

    @classmethod
    def _law_of(cls, attrs):
        # salt_law = "seawater" without salt_correlation: written when kinkmap's one
        # seawater law was Sharqawy et al. (2010), the law that computed them
        if attrs.get(_ATTR_PREFIX + "correlation") is None:
            return SharqawySeawaterSalt.law
        return cls.law

    @property
    def _coefficient(self) -> float:
        """b1 + b2 t (t in degrees C), kg/g: sigma_sw / sigma_w = 1 + (b1 + b2 t) S."""
        c = self._data["coefficients"]
        return c["b1"] + c["b2"] * (self.temperature - 273.15)

    @property
    def _slope(self) -> float:
        """d sigma / d eta = sigma_w (b1 + b2 t) M / rho, N/m per mol/L."""
        return self.sigma_water * self._coefficient * self._salinity_per_eta

    def _sigma(self, eta):
        return self.sigma_water * (1.0 + self._coefficient * self._salinity_per_eta * eta)

    def _dsigma_deta(self, eta):
        return np.full(np.shape(eta), self._slope)

    def _eta_for_sigma1(self, sigma1):
        """The linear law solved for eta; NaN below sigma1(0) (no eta >= 0) and above
        the validity bound unless extrapolate=True."""
        s_w = self.sigma_water * self.scale
        eta = (sigma1 - s_w) / (s_w * self._coefficient * self._salinity_per_eta)
        return self._valid_inverse(sigma1, eta, eta >= 0)

    def linear(self) -> LinearSalt:
        """The equal :class:`LinearSalt` at this temperature (without the validity range):
        ``sigma0 = sigma_w(T)``, ``increment = sigma_w (b1 + b2 t) M / rho`` (N/m per
        mol/L); same mechanics."""
        return LinearSalt(sigma0=self.sigma_water, increment=self._slope,
                          temperature=self.temperature,
                          bending_stiffness=self.bending_stiffness,
                          length_unit=self.length_unit)


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class SharqawySeawaterSalt(_Seawater):
    r"""Surface tension of seawater against air, the older correlation of Sharqawy,
    Lienhard and Zubair (2010) (``model = "seawater_sharqawy2010"``).

    .. math::

        \sigma_{sw} = \sigma_w(T)\,[1 + (a_1 t + a_2) \ln(1 + a_3 S)],\qquad
        \sigma_w = B\,\tau^{\mu}(1 + b\,\tau),\ \tau = 1 - T/T_c

    M. H. Sharqawy, J. H. Lienhard V and S. M. Zubair, "Thermophysical properties of
    seawater: a review of existing correlations and data", Desalination and Water
    Treatment 16 (2010) 354-380, Eq. 28, doi:10.5004/dwt.2010.1079; sigma_w is the
    IAPWS (1994) pure-water tension. ``t`` in degrees C, ``T = t + 273.15`` K, ``S`` the
    salinity in g/kg; a1 = 2.2637334337e-4 /C, a2 = 9.4579521377e-3,
    a3 = 3.3104954843e-2 kg/g, B = 0.2358 N/m, b = -0.625, mu = 1.256,
    Tc = 647.096 K (package data ``kinkmap/data/salts/seawater_sharqawy2010.toml``).
    Valid for 0-40 C and 0 <= S <= 40 g/kg, to 0.2 %. kinkmap's seawater law before
    :class:`SeawaterSalt` (Nayar et al. 2014) replaced it as the default; a map
    written then (``salt_law = "seawater"`` without ``salt_correlation``) is read back
    as this law.

    It is Eq. 12's form with a negative surface excess (sea salt raises the tension):
    :meth:`szyszkowski` gives the equal :class:`SaltModel`, with
    ``sigma0 = sigma_w``, ``Gamma_max R T = -sigma_w (a1 t + a2)`` and
    ``K = a3 M / rho``.

    Concentration as for :class:`SeawaterSalt` (``S = eta M / rho``; the constant
    density is good to about 3 % within this law's range). The validity bound
    S <= 40 g/kg is ``eta <= 40 rho / M`` = 0.684 mol/L at the defaults.

    Parameters
    ----------
    temperature : float, default 298.15
        K, within 273.15-313.15 (0-40 C).
    density, molar_mass, extrapolate, bending_stiffness, persistence_length, length_unit
        As for :class:`SeawaterSalt`.

    Raises
    ------
    ValueError
        If a parameter is invalid, or the temperature is outside 0-40 C without
        `extrapolate`.

    Examples
    --------
    >>> sw = SharqawySeawaterSalt(temperature=298.15)
    >>> round(sw.sigma(0.0) * 1e3, 2), round(sw.sigma(0.5) * 1e3, 2)      # mN/m
    (71.97, 72.71)
    """

    law = "seawater_sharqawy2010"
    correlation = "sharqawy2010"
    description = ("seawater against air, Sharqawy, Lienhard and Zubair 2010 (Desalination "
                   "and Water Treatment 16:354, Eq. 28, doi:10.5004/dwt.2010.1079): "
                   "sigma = sigma_w(T)*(1 + (a1*t + a2)*ln(1 + a3*S)), S = eta*molar_mass/"
                   "density g/kg; valid 0-40 C, S <= 40 g/kg, 0.2 %; "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")

    @property
    def _coefficient(self) -> float:
        """a1 t + a2 (t in degrees C), the factor of ln(1 + a3 S)."""
        c = self._data["coefficients"]
        return c["a1"] * (self.temperature - 273.15) + c["a2"]

    @property
    def _k(self) -> float:
        """a3 M / rho, L/mol: a3 S = K eta."""
        return self._data["coefficients"]["a3"] * self._salinity_per_eta

    def _sigma(self, eta):
        return self.sigma_water * (1.0 + self._coefficient * np.log1p(self._k * eta))

    def _dsigma_deta(self, eta):
        return self.sigma_water * self._coefficient * self._k / (1.0 + self._k * eta)

    def _eta_for_sigma1(self, sigma1):
        """Eq. 28 solved for S, then eta = S rho / M; NaN below sigma1(0) (no eta >= 0)
        and above the validity bound unless extrapolate=True."""
        s_w = self.sigma_water * self.scale
        x = (sigma1 - s_w) / (s_w * self._coefficient)
        with np.errstate(over="ignore"):
            eta = np.expm1(x) / self._k
        return self._valid_inverse(sigma1, eta, x >= 0)

    def szyszkowski(self) -> SaltModel:
        """The equal :class:`SaltModel` at this temperature (without the validity range).

        ``sigma0 = sigma_w(T)``, ``gamma_max = -sigma_w (a1 t + a2) / (R T)`` (mol/m^2,
        negative), ``K = a3 M / rho`` (L/mol); same mechanics.
        """
        return SaltModel(sigma0=self.sigma_water,
                         gamma_max=-self.sigma_water * self._coefficient
                         / (GAS_CONSTANT * self.temperature),
                         temperature=self.temperature, K=self._k,
                         bending_stiffness=self.bending_stiffness,
                         length_unit=self.length_unit)


SEAWATER = SeawaterSalt()
"""Seawater against air at 25 C (:class:`SeawaterSalt`, Nayar et al. 2014, with its
defaults)."""
