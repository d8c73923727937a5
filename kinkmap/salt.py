"""Salt models: interfacial tension against salt concentration, scaled to Eq. 9's sigma1.

Every model is a :class:`SaltLaw`: a law ``sigma(eta)`` (N/m against mol/L) and the
mechanics that make it the dimensionless traction parameter of seed Eq. 9::

    sigma1 = sigma(eta) l**3 / A,        A = k_B T L_p

(the seed writes ``sigma1 = sigma / A`` after Eq. 8; the scene's length unit ``l`` makes
it dimensionless, see docs/model.md). The laws share one interface (``sigma``,
``sigma1``, ``eta_for_sigma1``, ``attrs``/``from_attrs``, ...) and differ only in
``sigma(eta)``:

* :class:`SaltModel` - the Szyszkowski-Langmuir isotherm of seed Eq. 12,
  ``sigma0 - Gamma_max R T ln(1 + K eta)``, with a SIGNED surface excess: Gamma_max > 0
  (a surfactant) lowers the tension, Gamma_max < 0 (an inorganic salt) raises it;
* :class:`LinearSalt` - the linear increment law ``sigma0 + (d sigma/d eta) eta``;
* :class:`TableSalt` - measured (eta, sigma) pairs, monotone cubic (PCHIP) interpolation,
  no extrapolation unless asked for;
* :class:`SeawaterSalt` - the reference correlation for seawater of Nayar, Panchanathan,
  McKinley and Lienhard (2014), the default, and :class:`SharqawySeawaterSalt`, the
  older one of Sharqawy, Lienhard and Zubair (2010), both shipped as package data
  (``kinkmap/data/salts/``).

Calibration from measurements: :meth:`SaltModel.fit` and :meth:`LinearSalt.fit`
(scipy.optimize.curve_fit) return a model that carries its :class:`Calibration`
(covariance, identifiability). :meth:`SaltLaw.eta_for_sigma1_stderr` carries the
covariance to the concentration at a given sigma1 by implicit differentiation;
:func:`propagate` carries it to any derived quantity by the delta method or by sampling.

The Odijk-Skolnick-Fixman electrostatic persistence length (:func:`ionic_strength`,
:func:`osf_persistence_length`) is available, and used only when asked for.

The seed gives no parameter values for Eq. 12 and its source (Xiao, Huang, Wang 2014,
J. Biol. Phys. 40:179-192) was not available, so :class:`SaltModel`'s defaults are
ILLUSTRATIVE. docs/salt.md describes every model, its units and signs.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import numbers
import os
import tomllib
import warnings
from collections.abc import Callable, Mapping
from importlib import resources
from typing import Any, ClassVar

import numpy as np

from . import checks
from .checks import KinkmapTypeError, suggest

__all__ = [
    "GAS_CONSTANT", "BOLTZMANN", "SaltLaw", "SaltModel", "LinearSalt", "TableSalt",
    "SeawaterSalt", "SharqawySeawaterSalt", "SEAWATER", "DEFAULT_SALT", "LAWS", "make_salt",
    "Calibration", "Propagation", "propagate", "SaltFitWarning", "SaltExtrapolationWarning",
    "ionic_strength", "osf_persistence_length", "OSF_CONSTANT",
]

GAS_CONSTANT = 8.314462618  # R, J/(mol K) (CODATA 2018, exact to these digits)
BOLTZMANN = 1.380649e-23    # k_B, J/K (SI, exact)

_ATTR_PREFIX = "salt_"
_FIT_PREFIX = "salt_fit_"
# Relative tolerance for bending_stiffness == k_B T persistence_length when both are given.
_CONSISTENCY_RTOL = 1e-12
_CHI2_1DOF_95 = 3.841458820694124  # 95 % quantile of chi^2 with one degree of freedom
_MECHANICS_UNITS = "temperature K; bending_stiffness J m; persistence_length m; length_unit m"

LAWS: dict[str, type] = {}
"""Registry of the salt laws by name (``SaltLaw.law``), as stored in ``salt_law``."""


class SaltFitWarning(UserWarning):
    """A calibration whose parameters the data do not determine (see Calibration.problems)."""


class SaltExtrapolationWarning(UserWarning):
    """A salt model evaluated outside its data or validity range, with extrapolate=True."""


# -- input checks ------------------------------------------------------------------------

def _is_dataarray(obj: Any) -> bool:
    """Duck-typed test for xarray.DataArray (salt.py does not import xarray)."""
    return hasattr(obj, "dims") and hasattr(obj, "coords") and hasattr(obj, "where")


def _parameter(name: str, value: Any, unit: str, *, positive: bool = False,
               nonnegative: bool = False, why: str = "") -> float:
    """Return the model parameter ``value`` as a float: KinkmapTypeError if it is not a
    real number (:func:`kinkmap.checks.real`), ValueError naming it if out of range."""
    value = checks.real(name, value, unit=unit)
    if positive and not value > 0.0:
        raise ValueError(f"{name} must be > 0 ({unit}){why}, got {value!r}")
    if nonnegative and not value >= 0.0:
        raise ValueError(f"{name} must be >= 0 ({unit}){why}, got {value!r}")
    return value


def _flag(name: str, value: Any) -> bool:
    return checks.flag(name, value)


def _argument(name: str, values: Any, unit: str, *, nonnegative: bool):
    """Check that ``values`` are real, finite (and ``>= 0`` if asked).

    Returns ``(values, scalar, arr)``: a float64 ndarray for scalars and array-likes, the
    DataArray itself for xarray input (numpy ufuncs then keep its coords), whether the
    input was a scalar, and the values as a plain float ndarray (for range checks).
    """
    # loads a dask-backed DataArray once, for the check only; KinkmapTypeError for str,
    # bool, complex, None, ... (the type rule of kinkmap.checks)
    arr = checks.real_array(name, values, unit=unit)
    bad = ~np.isfinite(arr)
    if nonnegative:
        bad |= arr < 0
    if bad.any():
        allowed = "finite and >= 0" if nonnegative else "finite"
        raise ValueError(f"{name} must be {allowed} ({unit}); got {int(bad.sum())} "
                         f"value(s) that are not, e.g. {arr[bad].flat[0]!r}")
    arr = arr.astype(np.float64, copy=False)
    if _is_dataarray(values):
        return values, False, arr
    return arr, arr.ndim == 0, arr


def _result(values: Any, scalar: bool) -> Any:
    """Python float for scalar input, the array (ndarray or DataArray) otherwise."""
    return float(values) if scalar else values


def _where(keep, values):
    """``values`` where ``keep``, NaN elsewhere; a DataArray stays a DataArray."""
    if _is_dataarray(values):
        return values.where(keep)
    return np.where(keep, values, np.nan)


def _elementwise(func: Callable[[np.ndarray], np.ndarray], values):
    """Apply a numpy function to an ndarray, or to a DataArray keeping its coords (and
    its dask chunks: the function then runs block by block)."""
    if not _is_dataarray(values):
        return func(np.asarray(values, dtype=np.float64))
    import xarray as xr

    return xr.apply_ufunc(func, values, dask="parallelized", output_dtypes=[np.float64])


def _vector(name: str, values: Any, unit: str) -> np.ndarray:
    """A 1-D float array of finite reals: KinkmapTypeError if `values` are not real numbers,
    ValueError naming ``name`` if not 1-D or not finite."""
    arr = checks.real_array(name, values, unit=unit)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D ({unit}), got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name} must be finite ({unit}); {name}[{i}] = {float(arr[i])!r}")
    return arr


# Plausible magnitudes, PhysicalScene's (kinkmap.units): no liquid has a surface tension of
# 1 N/m (water 0.072, mercury 0.49), and no salt solution reaches 30 mol/L. A value beyond
# them is a unit slip (mN/m read as N/m, mmol/L as mol/L), refused naming the likely value.
_TENSION_LIMIT = 1.0          # N/m, on |sigma|
_CONCENTRATION_LIMIT = 30.0   # mol/L


def _plausible_tensions(values, where: Callable[[int], str], fix: str) -> None:
    """ValueError naming the first of `values` (N/m) beyond +-1 N/m and the likely slip.

    ``where(i)`` names value i in the message ("sigma0", "sigma_points[2]"); `fix` says
    how to give the value right ("sigma0 is in N/m", "pass sigma_unit='mN/m'").
    """
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    bad = np.abs(arr) > _TENSION_LIMIT
    if not bad.any():
        return
    i = int(np.flatnonzero(bad)[0])
    v = float(arr[i])
    slip = (f"did you mean {v / 1e3:g} N/m, i.e. {v:g} mN/m? {fix}"
            if abs(v) / 1e3 <= _TENSION_LIMIT else f"tensions are in N/m; {fix}")
    raise ValueError(f"{where(i)} = {v:g} N/m is implausible for a surface tension (at most "
                     f"{_TENSION_LIMIT:g} N/m in magnitude; water against air is 0.072 N/m): "
                     f"{slip}")


def _plausible_concentrations(values, where: Callable[[int], str], fix: str) -> None:
    """ValueError naming the first of `values` (mol/L) above 30 mol/L and the likely slip
    (mmol/L read as mol/L); `where` and `fix` as for :func:`_plausible_tensions`."""
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    bad = arr > _CONCENTRATION_LIMIT
    if not bad.any():
        return
    i = int(np.flatnonzero(bad)[0])
    v = float(arr[i])
    slip = (f"did you mean {v / 1e3:g} mol/L, i.e. {v:g} mmol/L? {fix}"
            if v / 1e3 <= _CONCENTRATION_LIMIT else f"concentrations are in mol/L; {fix}")
    raise ValueError(f"{where(i)} = {v:g} mol/L is implausible for a salt concentration (at "
                     f"most {_CONCENTRATION_LIMIT:g} mol/L; saturated NaCl is 6.1 mol/L): "
                     f"{slip}")


def _mechanics(model) -> dict[str, float]:
    """Validated temperature, length unit, and a consistent pair A = k_B T L_p."""
    temperature = _parameter("temperature", model.temperature, "K", positive=True)
    length_unit = _parameter("length_unit", model.length_unit, "m", positive=True)
    kT = BOLTZMANN * temperature
    stiffness, persistence = model.bending_stiffness, model.persistence_length
    if stiffness is not None:
        stiffness = _parameter("bending_stiffness", stiffness, "J m", positive=True)
    if persistence is not None:
        persistence = _parameter("persistence_length", persistence, "m", positive=True)
    if stiffness is None:
        if persistence is None:
            persistence = model.DEFAULT_PERSISTENCE_LENGTH
        stiffness = kT * persistence
    elif persistence is None:
        persistence = stiffness / kT
    elif not math.isclose(stiffness, kT * persistence, rel_tol=_CONSISTENCY_RTOL):
        raise ValueError(
            f"bending_stiffness={stiffness!r} J m disagrees with "
            f"k_B*temperature*persistence_length={kT * persistence!r} J m; "
            "give one of them, or both consistent")
    return {"temperature": temperature, "bending_stiffness": stiffness,
            "persistence_length": persistence, "length_unit": length_unit}


# -- the shared interface ------------------------------------------------------------------

@checks.checked_class
class SaltLaw:
    """Base of every salt model: a law sigma(eta) and its scaling to sigma1 (seed Eq. 9).

    A subclass is a frozen dataclass whose fields are its law's parameters followed by
    the mechanics ``temperature`` (K), ``bending_stiffness`` (A, J m),
    ``persistence_length`` (L_p, m) and ``length_unit`` (l, m), and implements
    ``_checked``, ``_sigma``, ``_dsigma_deta`` and ``_eta_for_sigma1`` (and
    ``_dsigma_dparameters`` if it can be calibrated). Everything else - argument
    checks, ``sigma1 = sigma l**3 / A``, the range checks, the metadata, the propagation
    of a calibration's covariance - lives here, once.

    ``isinstance(salt, SaltLaw)`` is the test for "a salt model" wherever ``salt=`` is
    taken. Models compare equal when their fields are equal (a calibration is not
    compared), and ``dataclasses.replace`` gives a model without calibration.
    """

    law: ClassVar[str] = ""
    law_parameters: ClassVar[tuple[str, ...]] = ()   # calibrated parameters, in order
    description: ClassVar[str] = ""
    units: ClassVar[str] = ""
    DEFAULT_PERSISTENCE_LENGTH: ClassVar[float] = 50e-9  # m, B-DNA
    _ARRAY_FIELDS: ClassVar[tuple[str, ...]] = ()        # fields stored as float tuples

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("law"):
            LAWS[cls.law] = cls

    def __post_init__(self) -> None:
        checked = _mechanics(self)
        checked.update(self._checked(checked["temperature"]))
        for name, value in checked.items():
            object.__setattr__(self, name, value)  # frozen: store the validated values

    # -- what a law implements ----------------------------------------------------------

    def _checked(self, temperature: float) -> dict[str, Any]:
        """The law's own fields, validated (ValueError naming a bad one)."""
        raise NotImplementedError

    def _sigma(self, eta):
        """sigma(eta) in N/m for checked eta (ndarray or DataArray)."""
        raise NotImplementedError

    def _dsigma_deta(self, eta: np.ndarray) -> np.ndarray:
        """d sigma / d eta in N/m per mol/L, for checked eta (ndarray)."""
        raise NotImplementedError

    def _dsigma_dparameters(self, eta: np.ndarray) -> np.ndarray:
        """d sigma / d theta for theta in ``law_parameters``, shape (n,) + eta.shape."""
        raise ValueError(f"the {self.law!r} salt model has no calibrated parameters")

    def _eta_for_sigma1(self, sigma1):
        """The inverse of sigma1 for checked sigma1 (ndarray or DataArray); NaN where the
        model reaches no such value."""
        raise NotImplementedError

    @property
    def eta_valid(self) -> tuple[float, float]:
        """Concentrations (mol/L) where the law is defined by its data or validity range."""
        return (0.0, math.inf)

    @property
    def direction(self) -> int:
        """+1 if sigma rises with eta, -1 if it falls, 0 if it is flat."""
        raise NotImplementedError

    # -- the scaling to Eq. 9 ----------------------------------------------------------

    @property
    def scale(self) -> float:
        """``d sigma1 / d sigma = l**3 / A``, in m^2/N (so that sigma1 is dimensionless)."""
        return self.length_unit ** 3 / self.bending_stiffness

    def _check_range(self, arr: np.ndarray, name: str = "eta") -> None:
        lo, hi = self.eta_valid
        outside = (arr < lo) | (arr > hi)
        if not outside.any():
            return
        first = float(arr[outside].flat[0])
        msg = (f"{name} = {first!r} mol/L is outside the {self.law} salt model's range "
               f"[{lo:.6g}, {hi:.6g}] mol/L ({self._range_reason()})")
        if getattr(self, "extrapolate", False):
            warnings.warn(msg + "; extrapolating, as asked by extrapolate=True",
                          SaltExtrapolationWarning, stacklevel=4)
            return
        raise ValueError(msg + "; pass extrapolate=True to evaluate beyond it")

    def _range_reason(self) -> str:
        return "its validity range"

    def sigma(self, eta):
        """Interfacial tension sigma(eta) of the model.

        Parameters
        ----------
        eta : float, array_like or xarray.DataArray
            Salt concentration, mol/L, finite and ``>= 0`` (and inside :attr:`eta_valid`
            unless the model was built with ``extrapolate=True``).

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            sigma in N/m, same shape as `eta` (float for scalar input). May be negative.

        Raises
        ------
        ValueError
            If `eta` is not real, not finite, negative, or outside the model's range.
        """
        eta, scalar, arr = _argument("eta", eta, "mol/L", nonnegative=True)
        self._check_range(arr)
        with np.errstate(over="ignore", invalid="ignore"):
            out = self._sigma(eta)
        self._check_finite(arr, out, "sigma")
        return _result(out, scalar)

    def _check_finite(self, eta: np.ndarray, values, what: str) -> None:
        """ValueError naming the first concentration whose `what` overflows the floats
        (eta = 1e308 mol/L); a lazy (dask) DataArray is not computed for it."""
        if _is_dataarray(values) and getattr(values, "chunks", None) is not None:
            return
        values = np.asarray(values, dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            first = float(np.broadcast_to(eta, values.shape)[bad].flat[0])
            raise ValueError(f"eta = {first!r} mol/L gives {what} = {float(values[bad].flat[0])!r} "
                             f"by the {self.law} salt model, beyond the range of a float; give "
                             "a smaller concentration or other salt parameters")

    def sigma1(self, eta):
        """Dimensionless traction parameter ``sigma1 = sigma(eta) l**3 / A`` of seed Eq. 9.

        Parameters
        ----------
        eta : float, array_like or xarray.DataArray
            Salt concentration, mol/L, as for :meth:`sigma`.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            sigma1 (dimensionless), same shape as `eta` (float for scalar input).

        Raises
        ------
        ValueError
            As :meth:`sigma`.
        """
        sigma = self.sigma(eta)
        with np.errstate(over="ignore"):
            out = sigma * self.scale
        if not _is_dataarray(sigma):        # (a DataArray may be lazy: not computed here)
            self._check_finite(np.asarray(eta, dtype=float), out, "sigma1")
        return out

    def eta_for_sigma1(self, sigma1):
        """Concentration at which the model gives `sigma1`: the inverse of :meth:`sigma1`.

        The laws are strictly monotone (or flat), so the inverse is unique where it
        exists.

        Parameters
        ----------
        sigma1 : float, array_like or xarray.DataArray
            Dimensionless traction parameter of seed Eq. 9, finite.

        Returns
        -------
        float, numpy.ndarray or xarray.DataArray
            eta in mol/L, same shape as `sigma1` (float for scalar input). NaN where the
            model reaches no such sigma1 at an eta >= 0 inside its range (see each
            model), and everywhere for a flat law (eta is then not determined).

        Raises
        ------
        ValueError
            If `sigma1` is not real or not finite.
        """
        sigma1, scalar, _ = _argument("sigma1", sigma1, "dimensionless", nonnegative=False)
        return _result(self._eta_for_sigma1(sigma1), scalar)

    def dsigma_deta(self, eta):
        """Slope d sigma / d eta, N/m per mol/L (N L m^-1 mol^-1), at `eta` (as for sigma).

        Its sign is :attr:`direction`: > 0 for a tension-raising salt.
        """
        _, scalar, arr = _argument("eta", eta, "mol/L", nonnegative=True)
        self._check_range(arr)
        return _result(self._dsigma_deta(arr), scalar)

    def check_sigma_positive(self, eta, *, name: str = "eta") -> None:
        """Raise ValueError if the model gives sigma < 0 anywhere on the axis `eta`.

        The error names the first such concentration (in the order given) and where
        sigma changes sign. A negative sigma reverses the sign of the traction after
        Eq. 3; Eq. 9 stays defined, so whether it is an error is the caller's choice.

        Parameters
        ----------
        eta : float or array_like
            Concentrations, mol/L, as for :meth:`sigma`.
        name : str
            The axis's name in the message.

        Raises
        ------
        ValueError
            If some sigma(eta) < 0, or `eta` is invalid.
        """
        _, _, arr = _argument(name, eta, "mol/L", nonnegative=True)
        self._check_range(arr, name)
        values = np.asarray(self._sigma(arr), dtype=float)
        bad = values < 0
        if not bad.any():
            return
        i = int(np.flatnonzero(bad.ravel())[0])
        zero = float(np.asarray(self._eta_for_sigma1(np.asarray(0.0))))
        where = (f"; sigma changes sign at eta = {zero:.6g} mol/L" if math.isfinite(zero)
                 else "")
        first = float(arr.ravel()[i])
        raise ValueError(
            f"the {self.law} salt model gives sigma < 0 at {name} = {first!r} mol/L "
            f"(index {i} of {name}; sigma = {values.ravel()[i]:.6g} N/m){where}; "
            f"choose {name} where sigma >= 0 or other salt parameters")

    # -- calibration ---------------------------------------------------------------------

    @property
    def calibration(self) -> "Calibration | None":
        """The :class:`Calibration` of a fitted model, None otherwise."""
        return self.__dict__.get("_calibration")

    @property
    def covariance(self) -> np.ndarray | None:
        """Covariance of :attr:`fitted_parameters` (their SI units), None if not fitted."""
        cal = self.calibration
        return None if cal is None else cal.covariance

    @property
    def fitted_parameters(self) -> tuple[str, ...] | None:
        """Names of the fitted parameters, in the order of :attr:`covariance`."""
        cal = self.calibration
        return None if cal is None else cal.parameters

    def _with_calibration(self, calibration: "Calibration"):
        object.__setattr__(self, "_calibration", calibration)
        return self

    def _require_calibration(self) -> "Calibration":
        cal = self.calibration
        if cal is None:
            raise ValueError(f"this {type(self).__name__} carries no covariance; build it "
                             f"with {type(self).__name__}.fit(eta, sigma, sigma_err)")
        return cal

    def eta_for_sigma1_stderr(self, sigma1):
        """Standard error of :meth:`eta_for_sigma1` from the calibration's covariance.

        Implicit differentiation of ``sigma1(eta; theta) = sigma1`` at fixed sigma1 (the
        sigma1 of a kink boundary depends on D, c, J, r only, not on the salt)::

            d eta / d theta = -(d sigma / d theta) / (d sigma / d eta)

        and ``stderr = sqrt(g^T C g)``, first order in the parameter errors (the
        delta method); :func:`propagate` checks it by sampling.

        Parameters
        ----------
        sigma1 : float or array_like
            Dimensionless traction parameter(s), finite.

        Returns
        -------
        float or numpy.ndarray
            Standard error of eta, mol/L (NaN where eta_for_sigma1 is NaN, inf where
            sigma is flat in eta).

        Raises
        ------
        ValueError
            If the model carries no calibration, or `sigma1` is invalid.
        """
        cal = self._require_calibration()
        sigma1, scalar, arr = _argument("sigma1", sigma1, "dimensionless", nonnegative=False)
        eta = np.asarray(self._eta_for_sigma1(arr), dtype=float)
        out = np.full(eta.shape, np.nan)
        ok = np.isfinite(eta)
        if ok.any():
            e = eta[ok]
            with np.errstate(divide="ignore", invalid="ignore"):
                grad = -self._dsigma_dparameters(e) / self._dsigma_deta(e)
                out[ok] = np.sqrt(np.einsum("ik,ij,jk->k", grad, cal.covariance, grad))
        return _result(out, scalar)

    # -- what a reader is told ----------------------------------------------------------

    @property
    def illustrative(self) -> bool:
        """True if the law rests on kinkmap's illustrative defaults rather than on values
        the user gave or fitted (only :class:`SaltModel`'s gamma_max and K have such
        defaults)."""
        return self.illustrative_apart_from(())

    def illustrative_apart_from(self, swept) -> bool:
        """:attr:`illustrative`, not counting the parameters named in `swept` (a map
        that sweeps them replaces their values, default or not)."""
        return False

    def label(self) -> str:
        """A short name of the law and its parameters for titles and ``kinkmap info``,
        e.g. ``"Eq. 12, sigma0 = 72 mN/m, gamma_max = -4.4e-07 mol/m^2, K = 1.93 L/mol"``."""
        return self.law

    # -- variations ----------------------------------------------------------------------

    def with_parameters(self, **params) -> "SaltLaw":
        """This model with some scalar parameters replaced, A = k_B T L_p kept consistent.

        A model stores both the bending stiffness A and the persistence length L_p, so
        replacing T, L_p or A alone would contradict the other field: giving A frees
        L_p (L_p = A / k_B T); otherwise giving T or L_p frees A (A = k_B T L_p). This
        is the one rule by which sweeps over salt parameters and the boundary of a map
        slice rebuild a model.

        Parameters
        ----------
        **params : float
            Values of :meth:`scalar_parameters` of this model's type, in their SI units
            (``salt_units``).

        Returns
        -------
        SaltLaw
            A new model of the same type, without calibration.

        Raises
        ------
        ValueError
            If a name is not a scalar parameter of this model's type, or a value is
            invalid.
        """
        valid = self.scalar_parameters()
        for name in params:
            if name not in valid:
                raise ValueError(f"{name!r} is not a parameter of the {self.law} salt model "
                                 f"({type(self).__name__}){suggest(name, valid)}; its "
                                 f"parameters: {', '.join(valid)}")
        p = dict(params)
        if "bending_stiffness" in p:
            p.setdefault("persistence_length", None)
        elif "temperature" in p or "persistence_length" in p:
            p["bending_stiffness"] = None
        return dataclasses.replace(self, **p)

    # -- metadata ------------------------------------------------------------------------

    @classmethod
    def scalar_parameters(cls) -> tuple[str, ...]:
        """The model's float parameters (fields) in order: those a sweep may vary."""
        flags = {"extrapolate", "source"}
        return tuple(f.name for f in dataclasses.fields(cls)
                     if f.name not in flags and f.name not in cls._ARRAY_FIELDS)

    def attrs(self) -> dict[str, Any]:
        """The model as flat netCDF attributes, keys prefixed ``salt_``.

        Returns
        -------
        dict of str to float, int, str or numpy.ndarray
            One value per field (floats in the SI units of ``salt_units``; tables as
            float arrays; True/False as 1/0), ``salt_law`` (which model: a key of
            :data:`LAWS`), ``salt_model`` (its equation) and ``salt_units``; for a
            calibrated model also the ``salt_fit_*`` keys of its :class:`Calibration`.
        """
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                value = int(value)
            elif isinstance(value, tuple):
                value = np.asarray(value, dtype=np.float64)
            elif not isinstance(value, str):
                value = float(value)
            out[_ATTR_PREFIX + f.name] = value
        out[_ATTR_PREFIX + "model"] = self.description
        out[_ATTR_PREFIX + "units"] = self.units
        out[_ATTR_PREFIX + "law"] = self.law
        if self.calibration is not None:
            out.update(self.calibration.attrs())
        return out

    @classmethod
    def from_attrs(cls, attrs: Mapping) -> "SaltLaw":
        """Rebuild a model from :meth:`attrs` output (e.g. a map's ``ds.attrs``).

        ``salt_law`` says which model wrote them; attributes without it (maps of
        kinkmap 0.1.0) are read as a :class:`SaltModel`, and ``salt_law = "seawater"``
        without ``salt_correlation`` (maps of the versions before Nayar et al. 2014
        became the seawater law) as a :class:`SharqawySeawaterSalt`, the law that
        computed them. Called on :class:`SaltLaw`,
        any model is returned; called on a model class, the attributes must be of
        that model.

        Parameters
        ----------
        attrs : mapping
            Must hold every ``salt_<field>`` key of the model; other keys are ignored.

        Returns
        -------
        SaltLaw
            Equal to the model that wrote `attrs`, with its calibration if it had one.

        Raises
        ------
        ValueError
            If ``salt_law`` is unknown or names another model than `cls`, if a key is
            missing, or a value is invalid.
        """
        law = attrs.get(_ATTR_PREFIX + "law", SaltModel.law)
        law = law.item() if isinstance(law, np.generic) else law
        correlation = attrs.get(_ATTR_PREFIX + "correlation")
        if law == SeawaterSalt.law and correlation is None:
            # written when kinkmap's one seawater law was Sharqawy et al. (2010)
            law = SharqawySeawaterSalt.law
        if law not in LAWS:
            raise ValueError(f"unknown salt_law {law!r}{suggest(law, LAWS)}; "
                             f"known: {', '.join(LAWS)}")
        target = LAWS[law]
        if correlation is not None and str(correlation) != getattr(target, "correlation",
                                                                   None):
            raise ValueError(f"salt_correlation {str(correlation)!r} does not belong to "
                             f"salt_law {law!r}; the attributes are inconsistent")
        if cls is not SaltLaw and target is not cls:
            raise ValueError(f"the attributes describe a {law!r} salt model (salt_law), "
                             f"not a {cls.law!r} one; read them with SaltLaw.from_attrs")
        names = [f.name for f in dataclasses.fields(target)]
        missing = [_ATTR_PREFIX + n for n in names if _ATTR_PREFIX + n not in attrs]
        if missing:
            raise ValueError(f"attrs lacks the salt model keys {missing}; "
                             f"expected all of {[_ATTR_PREFIX + n for n in names]}")
        values = {}
        for n in names:
            value = attrs[_ATTR_PREFIX + n]
            if n in target._ARRAY_FIELDS:
                value = tuple(np.atleast_1d(np.asarray(value, dtype=np.float64)).tolist())
            elif isinstance(value, (np.generic, np.ndarray)) and np.ndim(value) == 0:
                value = value.item()
            if n == "extrapolate" and isinstance(value, numbers.Integral) \
                    and not isinstance(value, bool) and value in (0, 1):
                value = bool(value)
            values[n] = value
        model = target(**values)
        if _FIT_PREFIX + "parameters" in attrs:
            model._with_calibration(Calibration.from_attrs(attrs))
        return model


# -- Szyszkowski (seed Eq. 12) ------------------------------------------------------------

_SZ_DESCRIPTION = ("Szyszkowski-Langmuir isotherm, seed Eq. 12: "
                   "sigma = sigma0 - gamma_max*R*T*ln(1 + K*eta) (gamma_max > 0: tension "
                   "falls, a surfactant; < 0: it rises, an inorganic salt); "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9); "
                   "defaults illustrative")
_SZ_UNITS = ("sigma0 N/m; gamma_max mol/m^2; temperature K; K L/mol; bending_stiffness J m; "
             "persistence_length m; length_unit m; eta mol/L")


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class SaltModel(SaltLaw):
    r"""Interfacial tension against salt concentration, seed Eq. 12 (Szyszkowski).

    .. math::

        \sigma(\eta) = \sigma_0 - \Gamma_{max} R T \ln(1 + K\eta),
        \qquad \sigma_1 = \sigma\, l^3 / A

    with :math:`\sigma_1` the dimensionless traction parameter of seed Eq. 9 (the seed
    defines :math:`\sigma_1 = \sigma/A` after Eq. 8; ``l`` makes it dimensionless, see
    docs/model.md). ``R`` is :data:`GAS_CONSTANT`; the logarithm is natural.

    The surface excess is signed (Gibbs): ``gamma_max > 0`` is a surfactant, adsorbed at
    the interface, and the tension falls with eta; ``gamma_max < 0`` is a salt depleted
    from the interface (NaCl, MgCl2, ZnCl2 at air-water), and the tension rises. The
    seawater correlation of Sharqawy et al. 2010 (:class:`SharqawySeawaterSalt`) has
    this form with ``gamma_max = -4.4e-7 mol/m^2`` and ``K = 1.93 L/mol`` at 25 C.

    All defaults are ILLUSTRATIVE orders of magnitude: the seed gives no values and
    its source (Xiao, Huang, Wang 2014, J. Biol. Phys. 40:179-192) was not available.

    Parameters
    ----------
    sigma0 : float, default 0.072
        Interfacial tension of the pure solvent, N/m, finite, ``|sigma0| <= 1`` N/m
        (a larger value is a tension in mN/m read as N/m, and is refused naming the
        slip). Default: water at 25 C (0.0720 N/m).
    gamma_max : float, default 1e-6
        Saturation surface excess Gamma_max, mol/m^2, any finite real (sign as above).
        Default: an order of magnitude for a saturated adsorbed monolayer (about
        1.7 nm^2 per molecule).
    temperature : float, default 298.15
        Temperature T, K, ``> 0``.
    K : float, default 1e3
        Adsorption constant, L/mol, ``>= 0`` (so that 1 + K eta > 0 for every eta >= 0,
        the isotherm's domain). Default puts the isotherm's knee (``K eta = 1``) at
        1 mM, the Zn2+ range of Han et al. (1997).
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
    With ``gamma_max > 0``, sigma becomes negative for
    ``ln(1 + K eta) > sigma0 / (Gamma_max R T)``; :meth:`sigma` allows it (Eq. 9 stays
    defined and the traction changes sign) and :meth:`check_sigma_positive` refuses it.

    Examples
    --------
    >>> m = SaltModel()
    >>> eta = m.eta_for_sigma1(m.sigma1(1e-3))   # mol/L, round trip
    >>> SaltModel(gamma_max=-4.4e-7, K=1.93).direction   # an inorganic salt
    1
    """

    sigma0: float = 0.072
    gamma_max: float = 1e-6
    temperature: float = 298.15
    K: float = 1e3
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "szyszkowski"
    law_parameters = ("sigma0", "gamma_max", "K")
    description = _SZ_DESCRIPTION
    units = _SZ_UNITS

    def _checked(self, temperature):
        sigma0 = _parameter("sigma0", self.sigma0, "N/m")
        _plausible_tensions(sigma0, lambda i: "sigma0", "sigma0 is in N/m")
        return {
            "sigma0": sigma0,
            "gamma_max": _parameter("gamma_max", self.gamma_max,
                                    "mol/m^2; > 0 for a surfactant, < 0 for a salt that "
                                    "raises the tension"),
            "K": _parameter("K", self.K, "L/mol", nonnegative=True,
                            why=", so that 1 + K*eta > 0 for every eta >= 0"),
        }

    def illustrative_apart_from(self, swept) -> bool:
        if self.calibration is not None:
            return False
        defaults = {f.name: f.default for f in dataclasses.fields(SaltModel)}
        return any(getattr(self, name) == defaults[name] and name not in swept
                   for name in ("gamma_max", "K"))

    def label(self) -> str:
        return (f"Eq. 12, sigma0 = {self.sigma0 * 1e3:.4g} mN/m, "
                f"gamma_max = {self.gamma_max:.3g} mol/m^2, K = {self.K:.4g} L/mol")

    @property
    def _rt_gamma(self) -> float:
        """Gamma_max R T, N/m: the isotherm's tension scale (signed)."""
        return self.gamma_max * GAS_CONSTANT * self.temperature

    @property
    def direction(self) -> int:
        return int(-np.sign(self.gamma_max * self.K))

    def _sigma(self, eta):
        return self.sigma0 - self._rt_gamma * np.log1p(self.K * eta)

    def _dsigma_deta(self, eta):
        return -self._rt_gamma * self.K / (1.0 + self.K * eta)

    def _dsigma_dparameters(self, eta):
        rt = GAS_CONSTANT * self.temperature
        return np.stack([np.ones_like(eta), -rt * np.log1p(self.K * eta),
                         -self._rt_gamma * eta / (1.0 + self.K * eta)])

    def _eta_for_sigma1(self, sigma1):
        """Closed form of seed Eq. 12 solved for eta (either sign of gamma_max)::

            eta = (exp((sigma0 - sigma1 A / l**3) / (Gamma_max R T)) - 1) / K

        NaN where no eta >= 0 gives sigma1 (sigma1 above sigma1(0) for gamma_max > 0,
        below it for gamma_max < 0), and everywhere when ``gamma_max * K == 0`` (flat).
        ``inf`` where eta exists but exceeds the float range: the isotherm is unbounded
        on its open side, so every sigma1 on that side is reached.
        """
        if self.gamma_max * self.K == 0.0:
            return sigma1 * np.nan
        # Difference in sigma1 units first: sigma1(0) is sigma0*scale to the last bit, so
        # eta = 0 round-trips exactly and rounding never produces a spurious x < 0.
        x = (self.sigma0 * self.scale - sigma1) / (self.scale * self._rt_gamma)
        with np.errstate(over="ignore"):
            eta = np.expm1(x) / self.K
        # x < 0 would give eta in (-1/K, 0): no physical concentration.
        return _where(x >= 0, eta)

    @classmethod
    def fit(cls, eta, sigma, sigma_err=None, *, temperature: float = 298.15,
            absolute_sigma: bool | None = None, correlation_limit: float = 0.999,
            **mechanics) -> "SaltModel":
        r"""Calibrate Eq. 12 on measured tensions (scipy.optimize.curve_fit).

        Fitted: ``sigma0`` (N/m), ``gamma_max`` (mol/m^2, either sign) and ``K``
        (L/mol, kept > 0 by fitting ln K). Fixed: ``temperature`` (Gamma_max enters
        only as Gamma_max R T) and the mechanics. The start is the best K on a
        logarithmic grid with (sigma0, Gamma_max) solved by linear least squares for
        each, so no initial guess is needed.

        Parameters
        ----------
        eta : array_like
            Concentrations, mol/L, 1-D, finite, ``>= 0``, at least 3 distinct values
            and one ``> 0``, at most 30 mol/L (a larger value is mmol/L read as mol/L).
        sigma : array_like
            Measured tensions, N/m, same length, finite, ``|sigma| <= 1`` N/m (a larger
            value is mN/m read as N/m, refused naming the slip).
        sigma_err : float or array_like, optional
            One-standard-deviation errors of `sigma`, N/m, ``> 0``. Without it the
            points are weighted equally and the noise is estimated from the residuals.
        temperature : float, default 298.15
            Temperature of the measurements, K.
        absolute_sigma : bool, optional
            True: `sigma_err` are absolute errors and the covariance is
            ``(J^T W J)^-1``; False: it is scaled by chi^2 / (n - 3). Default: True
            when `sigma_err` is given, False otherwise.
        correlation_limit : float, default 0.999
            Parameters whose correlation exceeds this in magnitude are reported as not
            identifiable (see Notes).
        **mechanics
            ``bending_stiffness``, ``persistence_length``, ``length_unit`` of the
            returned model (as for :class:`SaltModel`).

        Returns
        -------
        SaltModel
            The best-fit model; ``.calibration`` holds the covariance of
            (sigma0, gamma_max, K) in those units (``.covariance``,
            ``.fitted_parameters``), the standard errors, correlations and problems.

        Warns
        -----
        SaltFitWarning
            If the data do not determine the parameters (``calibration.identifiable``
            is then False, and ``calibration.problems`` says why).

        Raises
        ------
        ValueError
            On invalid data or options.

        Notes
        -----
        In the near-linear regime ``K eta << 1`` the isotherm is
        ``sigma0 - Gamma_max R T K eta (1 - K eta / 2 + ...)``: only the product
        Gamma_max K (the initial slope) is determined, Gamma_max and K separately are
        not, their correlation tends to -1 and their standard errors exceed the values.
        That is reported as a problem rather than as an interval of +-800 %; fit
        :class:`LinearSalt` instead, or measure to concentrations where K eta ~ 1.
        Likewise, at ``K eta >> 1`` everywhere only ``sigma0 - Gamma_max R T ln K`` is
        determined. Three checks, any of which makes a problem: the profile likelihood
        of K (chi^2 minimised over sigma0 and Gamma_max at each K of the grid, not
        linearised) stays within 3.84 of its minimum out to an end of the grid; a
        correlation exceeds `correlation_limit`; a standard error exceeds its value.
        """
        from scipy.optimize import curve_fit

        T = _parameter("temperature", temperature, "K", positive=True)
        eta, sigma, err, absolute = _fit_data(cls, eta, sigma, sigma_err, absolute_sigma,
                                              len(cls.law_parameters))
        limit = _correlation_limit(correlation_limit)
        mechanics = _fit_mechanics(cls, mechanics)
        rt = GAS_CONSTANT * T
        positive = eta[eta > 0]
        if positive.size == 0 or np.unique(eta).size < 3:
            raise ValueError("SaltModel.fit needs at least 3 distinct concentrations, one "
                             f"of them > 0 (three parameters), got eta = {eta.tolist()!r}")
        # Profile over K: for a fixed K, Eq. 12 is linear in (sigma0, Gamma_max R T).
        grid = np.geomspace(1e-4 / eta.max(), 1e4 / positive.min(), 321)
        # Weighted normal equations of (sigma0, Gamma R T) for every K of the grid at once.
        w2 = err ** -2.0
        L = -np.log1p(grid[:, None] * eta[None, :])           # d sigma / d(Gamma R T)
        s_1, s_L, s_LL = w2.sum(), L @ w2, (L * L) @ w2
        s_y, s_Ly = w2 @ sigma, (L * sigma) @ w2
        det = s_1 * s_LL - s_L ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            s0 = (s_LL * s_y - s_L * s_Ly) / det
            a = (s_1 * s_Ly - s_L * s_y) / det
            ss = ((s0[:, None] + a[:, None] * L - sigma) ** 2) @ w2
        ss = np.where(det > 0, ss, np.nan)
        i_best = int(np.nanargmin(ss))
        coef = (s0[i_best], a[i_best])
        problems = []
        # Profile likelihood of K, not linearised: the 95 % set {chi2(K) <= min + 3.84}
        # (chi2 with one degree of freedom; noise from the residuals if not absolute)
        # must end inside the grid, or the data do not bound K.
        scale2 = 1.0 if absolute else ss[i_best] / (eta.size - 3)
        inside = ss <= ss[i_best] + _CHI2_1DOF_95 * scale2
        if inside[0] or inside[-1]:
            side = "small" if inside[0] else "large"
            problems.append(
                f"the profile likelihood does not bound K: chi2 stays within "
                f"{_CHI2_1DOF_95} of its minimum out to K = "
                f"{grid[0] if inside[0] else grid[-1]:.3g} L/mol (K*eta "
                f"{'<< 1' if side == 'small' else '>> 1'} at every point)")

        def f(x, s0, a, u):
            return s0 - a * np.log1p(np.exp(u) * x)

        def jac(x, s0, a, u):
            k = np.exp(u)
            return np.column_stack([np.ones_like(x), -np.log1p(k * x), -a * k * x / (1 + k * x)])

        p0 = np.array([coef[0], coef[1], math.log(grid[i_best])])
        popt, pcov, converged = _curve_fit(curve_fit, f, jac, eta, sigma, err, p0)
        if not converged:
            problems.append("curve_fit did not converge; the values are the grid search's")
        K = math.exp(popt[2])
        # (sigma0, Gamma R T, ln K) -> (sigma0, Gamma, K): the Jacobian is diagonal
        t = np.array([1.0, 1.0 / rt, K])
        pcov = pcov * np.outer(t, t)
        values = (float(popt[0]), float(popt[1] / rt), K)
        chi2 = float(np.sum(((f(eta, *popt) - sigma) / err) ** 2))
        model = cls(sigma0=values[0], gamma_max=values[1], temperature=T, K=K, **mechanics)
        cal = Calibration.build(cls.law_parameters, values, pcov, absolute, eta.size, chi2,
                                limit, problems, cls.__name__)
        return model._with_calibration(cal)


DEFAULT_SALT = SaltModel()
"""The illustrative default :class:`SaltModel` (see its docstring for the values)."""


# -- the linear increment law --------------------------------------------------------------

@checks.checked_class
@dataclasses.dataclass(frozen=True, kw_only=True)
class LinearSalt(SaltLaw):
    r"""Linear increment law: :math:`\sigma(\eta) = \sigma_0 + (d\sigma/d\eta)\,\eta`.

    The common description of simple inorganic salts at an air-water interface, whose
    tension rises by a few mN/m per mol/L (a positive increment); a negative increment
    lowers it. It is Eq. 12's limit ``K eta << 1`` with
    ``increment = -Gamma_max R T K``.

    Parameters
    ----------
    sigma0 : float, default 0.072
        Tension at eta = 0, N/m, finite, ``|sigma0| <= 1`` N/m (as for
        :class:`SaltModel`). Default: water at 25 C.
    increment : float
        Surface tension increment d sigma / d eta, N/m per mol/L (N L m^-1 mol^-1), any
        finite real. Required: kinkmap ships no value for any salt.
    temperature, bending_stiffness, persistence_length, length_unit
        As for :class:`SaltModel` (K, J m, m, m); here the temperature enters only
        A = k_B T L_p.

    Raises
    ------
    ValueError
        If a parameter is not a finite real number or is out of its range.

    Examples
    --------
    >>> salt = LinearSalt(increment=1.6e-3)            # 1.6 mN/m per mol/L
    >>> round(salt.sigma(0.5), 6)
    0.0728
    """

    sigma0: float = 0.072
    increment: float
    temperature: float = 298.15
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "linear"
    law_parameters = ("sigma0", "increment")
    description = ("linear increment law: sigma = sigma0 + increment*eta; "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")
    units = "sigma0 N/m; increment N/m per mol/L; " + _MECHANICS_UNITS + "; eta mol/L"

    def _checked(self, temperature):
        sigma0 = _parameter("sigma0", self.sigma0, "N/m")
        _plausible_tensions(sigma0, lambda i: "sigma0", "sigma0 is in N/m")
        return {"sigma0": sigma0,
                "increment": _parameter("increment", self.increment, "N/m per mol/L")}

    @property
    def direction(self) -> int:
        return int(np.sign(self.increment))

    def label(self) -> str:
        return (f"linear, sigma0 = {self.sigma0:.4g} N/m, "
                f"d sigma/d eta = {self.increment:.4g} N/m per mol/L")

    def _sigma(self, eta):
        return self.sigma0 + self.increment * eta

    def _dsigma_deta(self, eta):
        return np.full(np.shape(eta), self.increment)

    def _dsigma_dparameters(self, eta):
        return np.stack([np.ones_like(eta), np.asarray(eta, dtype=float)])

    def _eta_for_sigma1(self, sigma1):
        """eta = (sigma1 - sigma0 l^3/A) / (increment l^3/A); NaN where that is < 0 or
        the increment is 0; every sigma1 on the law's side of sigma1(0) is reached."""
        if self.increment == 0.0:
            return sigma1 * np.nan
        eta = (sigma1 - self.sigma0 * self.scale) / (self.increment * self.scale)
        return _where(eta >= 0, eta)

    @classmethod
    def fit(cls, eta, sigma, sigma_err=None, *, temperature: float = 298.15,
            absolute_sigma: bool | None = None, correlation_limit: float = 0.999,
            **mechanics) -> "LinearSalt":
        """Calibrate the linear law on measured tensions (scipy.optimize.curve_fit).

        Fitted: ``sigma0`` (N/m) and ``increment`` (N/m per mol/L); fixed: the
        temperature and the mechanics. Parameters, returns, warnings and errors as
        for :meth:`SaltModel.fit` (at least 2 distinct concentrations; the covariance
        is exact for this linear model).
        """
        from scipy.optimize import curve_fit

        T = _parameter("temperature", temperature, "K", positive=True)
        eta, sigma, err, absolute = _fit_data(cls, eta, sigma, sigma_err, absolute_sigma,
                                              len(cls.law_parameters))
        limit = _correlation_limit(correlation_limit)
        mechanics = _fit_mechanics(cls, mechanics)
        if np.unique(eta).size < 2:
            raise ValueError("LinearSalt.fit needs at least 2 distinct concentrations, "
                             f"got eta = {eta.tolist()!r}")

        def f(x, s0, inc):
            return s0 + inc * x

        def jac(x, s0, inc):
            return np.column_stack([np.ones_like(x), x])

        w = 1.0 / err
        p0 = np.linalg.lstsq(np.column_stack([w, w * eta]), w * sigma, rcond=None)[0]
        popt, pcov, converged = _curve_fit(curve_fit, f, jac, eta, sigma, err, p0)
        problems = [] if converged else ["curve_fit did not converge"]
        chi2 = float(np.sum(((f(eta, *popt) - sigma) / err) ** 2))
        values = (float(popt[0]), float(popt[1]))
        model = cls(sigma0=values[0], increment=values[1], temperature=T, **mechanics)
        cal = Calibration.build(cls.law_parameters, values, pcov, absolute, eta.size, chi2,
                                limit, problems, cls.__name__)
        return model._with_calibration(cal)


# -- measured data ---------------------------------------------------------------------------

def _check_table(eta: np.ndarray, sigma: np.ndarray, point: Callable[[str, int], str],
                 names: tuple[str, str], fixes: tuple[str, str]) -> None:
    """The checks of a salt table's finite, equally long columns, shared by
    :class:`TableSalt` and :meth:`TableSalt.from_csv`: eta >= 0, plausible magnitudes (no
    unit slip), eta strictly increasing, sigma strictly monotone.

    ``point(column, i)`` names value i of column "eta" or "sigma" in a message
    ("eta_points[3]", "eta (line 5)"); `names` are the columns' names and `fixes` say how
    to give each in the right unit.
    """
    if np.any(eta < 0):
        i = int(np.flatnonzero(eta < 0)[0])
        raise ValueError(f"{names[0]} must be >= 0 (mol/L), got {point('eta', i)} = "
                         f"{float(eta[i])!r}")
    _plausible_concentrations(eta, lambda i: point("eta", i), fixes[0])
    step = np.diff(eta)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        why = ("the same concentration twice: merge or drop one" if eta[i] == eta[i - 1]
               else "sort the points by concentration")
        raise ValueError(f"{names[0]} must be strictly increasing; {point('eta', i)} = "
                         f"{float(eta[i])!r} follows {point('eta', i - 1)} = "
                         f"{float(eta[i - 1])!r} ({why})")
    _plausible_tensions(sigma, lambda i: point("sigma", i), fixes[1])
    d = np.sign(np.diff(sigma))
    if np.any(d == 0) or np.any(d != d[0]):
        i = int(np.flatnonzero((d == 0) | (d != d[0]))[0]) + 1
        raise ValueError(
            f"{names[1]} must be strictly monotone in eta (its inverse gives the kink "
            f"boundary); {point('sigma', i)} = {float(sigma[i])!r} N/m after "
            f"{point('sigma', i - 1)} = {float(sigma[i - 1])!r} breaks the trend; smooth "
            "the data or fit a law (SaltModel.fit, LinearSalt.fit)")


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class TableSalt(SaltLaw):
    """Measured tensions: a table (eta, sigma) with monotone cubic interpolation.

    Between the points sigma(eta) is the PCHIP interpolant (Fritsch-Carlson,
    scipy.interpolate.PchipInterpolator): it passes through every point, has a
    continuous slope, and is monotone wherever the data are, with no overshoot.
    That matters here: the kink boundary in eta is found by inverting sigma(eta), which
    needs a strictly monotone law. A cubic spline can overshoot between points (and
    make a monotone table non-invertible); linear interpolation is monotone too but has
    a slope that jumps at every point.

    Outside the table the model refuses (ValueError naming the concentration) unless
    ``extrapolate=True``; then it continues linearly with the end slopes and warns
    (:class:`SaltExtrapolationWarning`).

    Parameters
    ----------
    eta_points : sequence of float
        Concentrations, mol/L, finite, ``>= 0``, strictly increasing, at least 2, at most
        30 mol/L (a larger value is mmol/L read as mol/L, refused naming the slip).
    sigma_points : sequence of float
        Tensions at `eta_points`, N/m, finite, strictly monotone (rising or falling),
        ``|sigma| <= 1`` N/m (a larger value is mN/m read as N/m, refused naming the
        slip).
    extrapolate : bool, default False
        Allow eta outside [eta_points[0], eta_points[-1]] (with a warning).
    source : str, default ""
        Where the data come from (a citation); stored in the metadata.
    temperature, bending_stiffness, persistence_length, length_unit
        As for :class:`SaltModel` (K, J m, m, m); the temperature enters only
        A = k_B T L_p and should be the one of the measurements.

    Raises
    ------
    ValueError
        If the table is not as described, or another parameter is invalid.

    Examples
    --------
    >>> salt = TableSalt([0.0, 0.5, 1.0], [0.0720, 0.0728, 0.0736])
    >>> salt.direction
    1
    """

    eta_points: tuple
    sigma_points: tuple
    extrapolate: bool = False
    source: str = ""
    temperature: float = 298.15
    bending_stiffness: float | None = None
    persistence_length: float | None = None
    length_unit: float = 1e-9

    law = "table"
    description = ("measured table (eta, sigma), monotone cubic (PCHIP) interpolation, "
                   "linear beyond the ends only with extrapolate; "
                   "sigma1 = sigma*length_unit**3/bending_stiffness (seed Eq. 9)")
    units = "eta_points mol/L; sigma_points N/m; " + _MECHANICS_UNITS
    _ARRAY_FIELDS = ("eta_points", "sigma_points")

    def _checked(self, temperature):
        eta = _vector("eta_points", self.eta_points, "mol/L")
        sigma = _vector("sigma_points", self.sigma_points, "N/m")
        if eta.size < 2:
            raise ValueError(f"a salt table needs at least 2 points, got eta_points = "
                             f"{eta.tolist()}")
        if sigma.size != eta.size:
            raise ValueError(f"eta_points and sigma_points must have the same length, got "
                             f"{eta.size} and {sigma.size}")
        _check_table(eta, sigma, lambda column, i: f"{column}_points[{i}]",
                     ("eta_points", "sigma_points"),
                     ("give eta_points in mol/L", "give sigma_points in N/m"))
        if not isinstance(self.source, str):
            raise KinkmapTypeError(f"source must be a str (a citation), got "
                                   f"source={checks.shown(self.source)}")
        return {"eta_points": tuple(eta.tolist()), "sigma_points": tuple(sigma.tolist()),
                "extrapolate": _flag("extrapolate", self.extrapolate)}

    def label(self) -> str:
        src = f", {self.source}" if self.source else ""
        return (f"measured table of {len(self.eta_points)} points, "
                f"eta {self.eta_points[0]:.4g}-{self.eta_points[-1]:.4g} mol/L{src}")

    @functools.cached_property
    def _pchip(self):
        from scipy.interpolate import PchipInterpolator

        return PchipInterpolator(np.asarray(self.eta_points), np.asarray(self.sigma_points),
                                 extrapolate=False)

    @functools.cached_property
    def _end_slopes(self) -> tuple[float, float]:
        d = self._pchip.derivative()
        return float(d(self.eta_points[0])), float(d(self.eta_points[-1]))

    @property
    def eta_valid(self):
        return (self.eta_points[0], self.eta_points[-1])

    def _range_reason(self):
        return f"the table's {len(self.eta_points)} points"

    @property
    def direction(self) -> int:
        return int(np.sign(self.sigma_points[-1] - self.sigma_points[0]))

    def _evaluate(self, eta: np.ndarray, slope: bool = False) -> np.ndarray:
        lo, hi = self.eta_points[0], self.eta_points[-1]
        inside = np.clip(eta, lo, hi)
        out = (self._pchip.derivative() if slope else self._pchip)(inside)
        s_lo, s_hi = self._end_slopes
        below, above = eta < lo, eta > hi
        if slope:
            return np.where(below, s_lo, np.where(above, s_hi, out))
        out = np.where(below, self.sigma_points[0] + s_lo * (eta - lo), out)
        return np.where(above, self.sigma_points[-1] + s_hi * (eta - hi), out)

    def _sigma(self, eta):
        return _elementwise(self._evaluate, eta)

    def _dsigma_deta(self, eta):
        return self._evaluate(np.asarray(eta, dtype=float), slope=True)

    def _eta_for_sigma1(self, sigma1):
        """Inverse of the interpolant (root of the cubic piece, Brent's method); NaN
        outside the table's sigma range unless extrapolate=True (then the linear
        continuation, where it gives eta >= 0, with a warning)."""
        return _elementwise(self._invert, sigma1)

    def _invert(self, sigma1: np.ndarray) -> np.ndarray:
        from scipy.optimize import brentq

        d = self.direction
        eta_k = np.asarray(self.eta_points)
        key = d * np.asarray(self.sigma_points)               # increasing along eta
        target = d * np.asarray(sigma1, dtype=float) / self.scale
        out = np.full(target.shape, np.nan)
        flat_t, flat_o = target.ravel(), out.ravel()
        tol = 8 * np.finfo(float).eps * float(np.max(np.abs(key)))
        extrapolated = False
        for j, y in enumerate(flat_t):
            if key[0] - tol <= y <= key[-1] + tol:
                y = min(max(y, key[0]), key[-1])
                k = int(np.searchsorted(key, y))
                if key[k] == y:
                    flat_o[j] = eta_k[k]
                    continue
                a, b = eta_k[k - 1], eta_k[k]

                def g(e, y=y):
                    return d * float(self._pchip(e)) - y

                ga, gb = g(a), g(b)
                if ga >= 0 or gb <= 0:                 # y within rounding of a knot
                    flat_o[j] = a if abs(ga) <= abs(gb) else b
                else:
                    flat_o[j] = brentq(g, a, b, xtol=1e-300, rtol=4 * np.finfo(float).eps)
            elif self.extrapolate:
                s_lo, s_hi = self._end_slopes
                end, slope = (0, s_lo) if y < key[0] else (-1, s_hi)
                if slope != 0:
                    e = eta_k[end] + (d * y - self.sigma_points[end]) / slope
                    if e >= 0:
                        flat_o[j] = e
                        extrapolated = True
        if extrapolated:
            warnings.warn("eta_for_sigma1: some sigma1 lie outside the table's range; "
                          "extrapolating linearly, as asked by extrapolate=True",
                          SaltExtrapolationWarning, stacklevel=4)
        return out

    @classmethod
    def from_csv(cls, path, *, eta_unit: str = "mol/L", sigma_unit: str = "N/m",
                 **kwargs) -> "TableSalt":
        """Read a table from a CSV file with two columns (eta, sigma) and a header line.

        Parameters
        ----------
        path : str or path-like
            The file, UTF-8 text (a byte-order mark is allowed): a header line naming
            the two columns, then one line ``eta,sigma`` per point. Blank lines, lines
            starting with ``#`` and anything after a ``#`` are comments.
        eta_unit : {"mol/L", "mmol/L"}
            Unit of the first column.
        sigma_unit : {"N/m", "mN/m"}
            Unit of the second column.
        **kwargs
            Other :class:`TableSalt` parameters (``source``, ``extrapolate``, ...).

        Raises
        ------
        ValueError
            On an unknown unit, or a file that is not such a table, naming the file and
            the line: not UTF-8, empty, no header line (the first line holds numbers),
            no data, a line of more or fewer than 2 columns, a value that is not a
            finite number, or values the table refuses (see :class:`TableSalt`; a
            tension beyond 1 N/m or a concentration beyond 30 mol/L names the unit
            slip and the ``sigma_unit`` / ``eta_unit`` to pass).
        """
        eta_scale = {"mol/L": 1.0, "mmol/L": 1e-3}
        sigma_scale = {"N/m": 1.0, "mN/m": 1e-3}
        path = checks.path("path", path)
        checks.name("eta_unit", eta_unit, list(eta_scale))
        checks.name("sigma_unit", sigma_unit, list(sigma_scale))
        if os.path.isdir(path):
            raise ValueError(f"{path}: is a directory, not a CSV table")
        lines, rows = _csv_rows(path)
        eta = rows[:, 0] * eta_scale[eta_unit]
        sigma = rows[:, 1] * sigma_scale[sigma_unit]
        other = {"mol/L": "mmol/L", "mmol/L": "mol/L", "N/m": "mN/m", "mN/m": "N/m"}
        fixes = (f"pass eta_unit={other[eta_unit]!r} if the file is in {other[eta_unit]}"
                 if eta_unit == "mol/L" else "check the file's eta column",
                 f"pass sigma_unit={other[sigma_unit]!r} if the file is in "
                 f"{other[sigma_unit]}" if sigma_unit == "N/m"
                 else "check the file's sigma column")
        try:
            _check_table(eta, sigma, lambda column, i: f"{column} (line {lines[i]})",
                         ("eta", "sigma"), fixes)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        try:
            return cls(tuple(eta), tuple(sigma), **kwargs)
        except KinkmapTypeError:
            raise                                   # a keyword's type: not the file's
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _csv_rows(path: str) -> tuple[list[int], np.ndarray]:
    """The data of a two-column CSV salt table: (line numbers, array of shape (n, 2)).

    Parsed here rather than by numpy.loadtxt so that every refusal names the file and
    the line (loadtxt counts rows from the first data line and reads a file of one
    numeric line as a header plus nothing).
    """
    with open(path, "rb") as fh:
        raw = fh.read()
    if b"\0" in raw:
        raise ValueError(f"{path}: a binary file (it holds NUL bytes), not a CSV text table")
    try:
        text = raw.decode("utf-8-sig")          # -sig: a spreadsheet's byte-order mark
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ValueError(f"{path}: not UTF-8 text (byte {raw[exc.start]:#04x} on line "
                         f"{line}); save the table as UTF-8 CSV") from None
    content = [(n, ln.split("#", 1)[0].strip())
               for n, ln in enumerate(text.splitlines(), start=1)]
    content = [(n, ln) for n, ln in content if ln]
    expected = ("a salt table is a header line naming its 2 columns (e.g. 'eta,sigma') "
                "and one line 'eta,sigma' per point")
    if not content:
        raise ValueError(f"{path}: no header and no data: {expected}")
    (n0, header), data = content[0], content[1:]
    fields = [f.strip() for f in header.split(",")]
    if len(fields) == 2 and all(_is_float(f) for f in fields):
        raise ValueError(f"{path}, line {n0}: {header!r} holds numbers, not a header: "
                         f"{expected}; add a header line (the first line is not read as "
                         "data)")
    if len(fields) != 2:
        raise ValueError(f"{path}, line {n0}: expected 2 columns (eta, sigma), got "
                         f"{len(fields)}{_separator_hint(header, fields)} in the header "
                         f"{header!r}")
    if not data:
        raise ValueError(f"{path}: no data after the header line {header!r}: {expected}")
    lines, rows = [], []
    for n, ln in data:
        fields = [f.strip() for f in ln.split(",")]
        if len(fields) != 2:
            raise ValueError(f"{path}, line {n}: expected 2 columns (eta, sigma), got "
                             f"{len(fields)}{_separator_hint(ln, fields)}: {ln!r}")
        for column, f in zip(("eta", "sigma"), fields):
            if not _is_float(f):
                raise ValueError(f"{path}, line {n}: {column} = {f!r} is not a number "
                                 "(expected a numeric two-column table after the header)")
            if not math.isfinite(float(f)):
                raise ValueError(f"{path}, line {n}: {column} = {f} is not finite")
        lines.append(n)
        rows.append([float(f) for f in fields])
    if len(rows) < 2:
        raise ValueError(f"{path}: only one data line (line {lines[0]}); a salt table needs "
                         "at least 2 points")
    return lines, np.array(rows, dtype=float)


def _separator_hint(line: str, fields: list[str]) -> str:
    """Why a CSV line may not have 2 columns, if a common cause shows."""
    if len(fields) > 2 and fields[-1] == "":
        return " (a trailing comma?)"
    if len(fields) == 1 and any(c in line for c in ";\t "):
        return " (the columns must be separated by a comma)"
    return ""


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# -- seawater, shipped correlations ------------------------------------------------------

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


_SEAWATER_UNITS = "density kg/L; molar_mass g/mol; " + _MECHANICS_UNITS + "; eta mol/L"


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
    units = _SEAWATER_UNITS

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
    units = _SEAWATER_UNITS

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


@checks.checked
def make_salt(spec: Mapping) -> SaltLaw:
    """A salt model from a table such as a TOML ``[salt]`` section.

    Parameters
    ----------
    spec : mapping
        ``model`` (a key of :data:`LAWS`: "szyszkowski", "linear", "table",
        "seawater" (Nayar et al. 2014), "seawater_sharqawy2010"; default
        "szyszkowski", so that tables of SaltModel keywords keep working) and that
        model's keyword arguments. A "table" takes ``eta`` and
        ``sigma`` lists (or ``eta_points``, ``sigma_points``), or ``file`` (a CSV path
        for :meth:`TableSalt.from_csv`, with
        optional ``eta_unit`` and ``sigma_unit``).

    Returns
    -------
    SaltLaw

    Raises
    ------
    ValueError
        On an unknown model or key (with a suggestion), or invalid values.
    """
    if not isinstance(spec, Mapping):
        raise KinkmapTypeError(f"a salt model is given by a table of parameters (a mapping), "
                               f"got spec={checks.shown(spec)}")
    kwargs = dict(spec)
    law = kwargs.pop("model", SaltModel.law)
    if not isinstance(law, str):
        raise KinkmapTypeError(f"model must be one of {', '.join(LAWS)} (a str); "
                               f"{checks.got('model', law)}")
    if law not in LAWS:
        raise ValueError(f"unknown salt model {law!r}{suggest(law, LAWS)}; "
                         f"known: {', '.join(LAWS)}")
    cls = LAWS[law]
    valid = [f.name for f in dataclasses.fields(cls)]
    if cls is TableSalt:
        if "file" in kwargs:
            path = kwargs.pop("file")
            units = {k: kwargs.pop(k) for k in ("eta_unit", "sigma_unit") if k in kwargs}
            valid = [v for v in valid if v not in TableSalt._ARRAY_FIELDS]
            _unknown_keys(law, kwargs, valid + ["file", "eta_unit", "sigma_unit"])
            return TableSalt.from_csv(path, **units, **kwargs)
        for short, name in (("eta", "eta_points"), ("sigma", "sigma_points")):
            if short in kwargs:
                if name in kwargs:
                    raise ValueError(f"give {short} or {name} for the table salt model, "
                                     "not both")
                kwargs[name] = kwargs.pop(short)
        _unknown_keys(law, kwargs, valid + ["eta", "sigma", "file"])
        if not {"eta_points", "sigma_points"} <= set(kwargs):
            raise ValueError("the table salt model needs eta and sigma (lists, mol/L and "
                             "N/m) or file (a CSV table)")
        return cls(**kwargs)
    _unknown_keys(law, kwargs, valid)
    if cls is LinearSalt and "increment" not in kwargs:
        raise ValueError("the linear salt model needs increment (N/m per mol/L)")
    return cls(**kwargs)


def _unknown_keys(law, kwargs, valid):
    for key in kwargs:
        if key not in valid:
            raise KinkmapTypeError(f"unknown key {key!r} for the {law} salt model"
                             f"{suggest(key, valid)}; valid keys: model, {', '.join(valid)}")


# -- calibration ---------------------------------------------------------------------------

def _fit_data(cls, eta, sigma, sigma_err, absolute_sigma, n_params):
    """Checked fit inputs: (eta, sigma, sigma_err as an array, absolute_sigma)."""
    name = cls.__name__ + ".fit"
    eta = _vector("eta", eta, "mol/L")
    sigma = _vector("sigma", sigma, "N/m")
    if sigma.size != eta.size:
        raise ValueError(f"{name}: eta and sigma must have the same length, got "
                         f"{eta.size} and {sigma.size}")
    if np.any(eta < 0):
        i = int(np.flatnonzero(eta < 0)[0])
        raise ValueError(f"{name}: eta must be >= 0 (mol/L); eta[{i}] = {float(eta[i])!r}")
    try:            # measured values in mN/m or mmol/L, read as N/m or mol/L
        _plausible_concentrations(eta, lambda i: f"eta[{i}]", "give eta in mol/L")
        _plausible_tensions(sigma, lambda i: f"sigma[{i}]", "give sigma in N/m")
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    if sigma_err is None:
        err = np.ones_like(sigma)
    else:
        err = checks.real_array("sigma_err", sigma_err, unit="N/m")
        if err.ndim and err.shape != sigma.shape:
            raise ValueError(f"{name}: sigma_err must be one number or one per point "
                             f"({sigma.size}), got shape {err.shape}")
        err = _vector("sigma_err", np.broadcast_to(err, sigma.shape), "N/m")
        if np.any(err <= 0):
            i = int(np.flatnonzero(err <= 0)[0])
            raise ValueError(f"{name}: sigma_err must be > 0 (N/m); "
                             f"sigma_err[{i}] = {float(err[i])!r}")
    if absolute_sigma is None:
        absolute_sigma = sigma_err is not None
    absolute_sigma = _flag("absolute_sigma", absolute_sigma)
    if absolute_sigma and sigma_err is None:
        raise ValueError(f"{name}: absolute_sigma=True needs sigma_err (the absolute "
                         "errors of sigma, N/m)")
    if not absolute_sigma and eta.size <= n_params:
        raise ValueError(f"{name}: {eta.size} points leave no degree of freedom to estimate "
                         f"the noise of {n_params} parameters; give more points or sigma_err")
    return eta, sigma, err, absolute_sigma


def _correlation_limit(value) -> float:
    value = _parameter("correlation_limit", value, "1")
    if not 0.0 < value < 1.0:
        raise ValueError(f"correlation_limit must lie in (0, 1), got {value!r}")
    return value


def _fit_mechanics(cls, mechanics: dict) -> dict:
    allowed = ("bending_stiffness", "persistence_length", "length_unit")
    for key in mechanics:
        if key not in allowed:
            named = [p for p in inspect.signature(cls.fit).parameters if p != "mechanics"]
            raise KinkmapTypeError(f"{cls.__name__}.fit got an unknown keyword {key!r}"
                                   f"{suggest(key, named + list(allowed))}; its parameters: "
                                   f"{', '.join(named)} and the model's "
                                   f"{', '.join(allowed)}")
    return mechanics


def _curve_fit(curve_fit, f, jac, eta, sigma, err, p0):
    """(popt, unscaled covariance, converged). The covariance is (J^T W J)^-1 at popt
    (curve_fit with absolute_sigma=True); scaling by the residuals is done by
    Calibration, which also keeps the correlations when chi^2 is 0."""
    from scipy.optimize import OptimizeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        try:
            popt, pcov = curve_fit(f, eta, sigma, p0=p0, sigma=err, absolute_sigma=True,
                                   jac=jac, method="lm", maxfev=20000)
            return popt, pcov, True
        except RuntimeError:
            J = jac(eta, *p0) / err[:, None]
            return np.asarray(p0, float), np.linalg.pinv(J.T @ J), False


@dataclasses.dataclass(frozen=True, eq=False)
class Calibration:
    """What a fit determined: values, covariance, and whether the data determine them.

    Attributes
    ----------
    parameters : tuple of str
        Fitted parameter names, in the order of `values` and `covariance`.
    values : tuple of float
        Best-fit values (SI units of the model's fields; K in L/mol).
    covariance : numpy.ndarray
        Parameter covariance, shape (n, n), same units squared (read-only).
    correlation : numpy.ndarray
        Correlation matrix, shape (n, n) (NaN where undefined).
    absolute_sigma : bool
        True if the covariance comes from the given absolute errors; False if scaled
        by chi^2 / dof (the noise estimated from the residuals).
    n_points : int
        Number of data points.
    chi2 : float
        Weighted residual sum of squares.
    problems : tuple of str
        Why parameters are not identifiable (empty if they are).
    """

    parameters: tuple
    values: tuple
    covariance: np.ndarray
    correlation: np.ndarray
    absolute_sigma: bool
    n_points: int
    chi2: float
    problems: tuple

    @classmethod
    def build(cls, names, values, unscaled, absolute, n_points, chi2, limit, problems,
              who) -> "Calibration":
        """Scale the covariance, diagnose identifiability, warn (SaltFitWarning)."""
        unscaled = np.asarray(unscaled, dtype=float)
        dof = n_points - len(names)
        if absolute:
            cov = unscaled.copy()
        else:
            cov = unscaled * (chi2 / dof)
        problems = list(problems)
        finite = bool(np.all(np.isfinite(unscaled)))
        d = np.sqrt(np.abs(np.diag(unscaled))) if finite else np.full(len(names), np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            corr = unscaled / np.outer(d, d)
        if not finite:
            problems.append("the covariance is not finite: the Jacobian is singular, so "
                            "some parameters are not determined by the data")
        else:
            for i in range(len(names)):
                for j in range(i + 1, len(names)):
                    if abs(corr[i, j]) > limit:
                        problems.append(f"corr({names[i]}, {names[j]}) = {corr[i, j]:+.4f} "
                                        f"(|corr| > {limit:g}): only a combination of the "
                                        "two is determined")
            se = np.sqrt(np.diag(cov))
            for name, v, s in zip(names, values, se):
                if s > abs(v):
                    rel = "infinitely many" if v == 0 else f"{s / abs(v):.2g}"
                    problems.append(f"the standard error of {name} is {rel} times its value "
                                    f"({v:.4g}): not determined by the data")
        cov.setflags(write=False)
        corr.setflags(write=False)
        out = cls(tuple(names), tuple(float(v) for v in values), cov, corr, bool(absolute),
                  int(n_points), float(chi2), tuple(problems))
        if problems:
            hint = (" In the near-linear regime K*eta << 1 only the initial slope "
                    "-gamma_max*R*T*K is determined: fit LinearSalt, or measure where "
                    "K*eta ~ 1." if "gamma_max" in names else "")
            warnings.warn(f"{who}.fit: the parameters are not identifiable from these "
                          f"data: {'; '.join(problems)}.{hint}", SaltFitWarning, stacklevel=3)
        return out

    @property
    def identifiable(self) -> bool:
        """True if no problem was found (the standard errors then mean something)."""
        return not self.problems

    @property
    def dof(self) -> int:
        """Degrees of freedom, n_points - number of parameters."""
        return self.n_points - len(self.parameters)

    @property
    def stderr(self) -> np.ndarray:
        """Standard errors of `values` (square roots of the covariance's diagonal)."""
        return np.sqrt(np.diag(self.covariance))

    def interval(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Confidence intervals value +- q stderr, q the normal quantile (absolute
        errors) or Student's t with `dof` degrees of freedom (estimated noise).

        Parameters
        ----------
        level : float, default 0.95
            Coverage, in (0, 1).

        Returns
        -------
        dict of str to (float, float)
            (low, high) for each parameter.
        """
        from scipy import stats

        level = _parameter("level", level, "1")
        if not 0.0 < level < 1.0:
            raise ValueError(f"level must lie in (0, 1), got {level!r}")
        p = 0.5 * (1.0 + level)
        q = stats.norm.ppf(p) if self.absolute_sigma else stats.t.ppf(p, self.dof)
        return {n: (v - q * s, v + q * s)
                for n, v, s in zip(self.parameters, self.values, self.stderr)}

    def summary(self) -> str:
        """A few lines for people: each value with its standard error, or the problems
        instead of meaningless intervals."""
        if not self.identifiable:
            return ("not identifiable from these data: " + "; ".join(self.problems)
                    + "\nbest-fit values (no meaningful errors): "
                    + ", ".join(f"{n} = {v:.6g}" for n, v in zip(self.parameters,
                                                                 self.values)))
        lines = [f"{n} = {v:.6g} +- {s:.2g}"
                 for n, v, s in zip(self.parameters, self.values, self.stderr)]
        noise = "absolute errors" if self.absolute_sigma else "noise from the residuals"
        lines.append(f"({self.n_points} points, chi2 = {self.chi2:.4g}, {noise})")
        return "\n".join(lines)

    def attrs(self) -> dict[str, Any]:
        """As flat netCDF attributes, keys prefixed ``salt_fit_``."""
        return {_FIT_PREFIX + "parameters": " ".join(self.parameters),
                _FIT_PREFIX + "values": np.asarray(self.values, dtype=float),
                _FIT_PREFIX + "covariance": np.asarray(self.covariance, dtype=float).ravel(),
                _FIT_PREFIX + "correlation": np.asarray(self.correlation, dtype=float).ravel(),
                _FIT_PREFIX + "absolute_sigma": int(self.absolute_sigma),
                _FIT_PREFIX + "points": int(self.n_points),
                _FIT_PREFIX + "chi2": float(self.chi2),
                _FIT_PREFIX + "problems": " | ".join(self.problems)}

    @classmethod
    def from_attrs(cls, attrs: Mapping) -> "Calibration":
        """Rebuild from :meth:`attrs` output; ValueError if a key is missing or bad."""
        keys = ("parameters", "values", "covariance", "correlation", "absolute_sigma",
                "points", "chi2", "problems")
        missing = [_FIT_PREFIX + k for k in keys if _FIT_PREFIX + k not in attrs]
        if missing:
            raise ValueError(f"attrs lacks the calibration keys {missing}")
        names = tuple(str(attrs[_FIT_PREFIX + "parameters"]).split())
        n = len(names)
        values = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "values"], dtype=float))
        cov = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "covariance"], dtype=float))
        corr = np.atleast_1d(np.asarray(attrs[_FIT_PREFIX + "correlation"], dtype=float))
        if values.size != n or cov.size != n * n or corr.size != n * n:
            raise ValueError(f"salt_fit_* attributes are inconsistent: {n} parameters, "
                             f"{values.size} values, {cov.size} covariance entries")
        cov, corr = cov.reshape(n, n), corr.reshape(n, n)
        cov.setflags(write=False)
        corr.setflags(write=False)
        problems = str(attrs[_FIT_PREFIX + "problems"])
        return cls(names, tuple(values.tolist()), cov, corr,
                   bool(int(attrs[_FIT_PREFIX + "absolute_sigma"])),
                   int(attrs[_FIT_PREFIX + "points"]), float(attrs[_FIT_PREFIX + "chi2"]),
                   tuple(problems.split(" | ")) if problems else ())


@dataclasses.dataclass(frozen=True, eq=False)
class Propagation:
    """A derived quantity with its standard error (see :func:`propagate`).

    Attributes
    ----------
    value : float or numpy.ndarray
        g at the best-fit parameters.
    stderr : float or numpy.ndarray
        Its standard error.
    method : str
        "delta" or "sampling".
    mean : float or numpy.ndarray
        Mean of g over the draws ("sampling"; equal to `value` for "delta").
    samples : int
        Draws used ("sampling"; 0 for "delta").
    rejected : int
        Draws that gave no valid model (e.g. K < 0) and were left out.
    """

    value: Any
    stderr: Any
    method: str
    mean: Any
    samples: int = 0
    rejected: int = 0


def _replaced(model, names, theta):
    return dataclasses.replace(model, **{n: float(v) for n, v in zip(names, theta)})


@checks.checked
def propagate(model: SaltLaw, g: Callable[[SaltLaw], Any], *, method: str = "delta",
              step: float = 1e-3, samples: int = 4000, seed=None) -> Propagation:
    """Carry a calibrated model's parameter covariance to a derived quantity g(model).

    Parameters
    ----------
    model : SaltLaw
        A model with a calibration (from ``SaltModel.fit`` or ``LinearSalt.fit``).
    g : callable
        ``g(m)`` for a model ``m`` of the same kind with other fitted parameters
        (built by ``dataclasses.replace``); returns a float or an array, e.g.
        ``lambda m: m.eta_for_sigma1(s)`` or ``eta_critical`` from ``boundary``.
    method : {"delta", "sampling"}
        "delta": first order, ``stderr^2 = J C J^T`` with J by central differences of
        g. "sampling": draw the parameters from N(values, C), evaluate g on each draw,
        and take the standard deviation (no linearisation; draws that make an invalid
        model are counted in ``rejected`` and left out, non-finite g ignored).
    step : float, default 1e-3
        "delta": the difference step of each parameter, in units of its standard error.
    samples : int, default 4000
        "sampling": number of draws.
    seed : int or numpy.random.Generator, optional
        "sampling": the random generator or its seed.

    Returns
    -------
    Propagation

    Raises
    ------
    ValueError
        If the model has no calibration, its covariance is not finite, or an option is
        invalid.
    """
    if not isinstance(model, SaltLaw):
        raise KinkmapTypeError(f"model must be a calibrated salt model (SaltModel.fit, "
                               f"LinearSalt.fit), got model={checks.shown(model)}")
    checks.callback("g", g, allow_none=False)
    checks.name("method", method, ("delta", "sampling"))
    cal = model._require_calibration()
    if not np.all(np.isfinite(cal.covariance)):
        raise ValueError("the calibration's covariance is not finite: nothing to propagate "
                         f"({'; '.join(cal.problems)})")
    names, theta, cov = cal.parameters, np.asarray(cal.values), cal.covariance
    value = g(model)
    scalar = np.ndim(value) == 0
    if method == "delta":
        step = _parameter("step", step, "standard errors", positive=True)
        jac = []
        for i, s in enumerate(np.sqrt(np.diag(cov))):
            h = step * s if s > 0 else 0.0
            if h == 0.0:
                jac.append(np.zeros(np.shape(value)))
                continue
            e = np.zeros_like(theta)
            e[i] = h
            up = np.asarray(g(_replaced(model, names, theta + e)), dtype=float)
            down = np.asarray(g(_replaced(model, names, theta - e)), dtype=float)
            jac.append((up - down) / (2.0 * h))
        jac = np.stack(jac)                         # (n,) + shape of g
        stderr = np.sqrt(np.einsum("i...,ij,j...->...", jac, cov, jac))
        return Propagation(value if scalar else np.asarray(value),
                           float(stderr) if scalar else stderr, "delta",
                           value if scalar else np.asarray(value))
    samples = checks.count("samples", samples, minimum=2, maximum=10**8)
    rng = np.random.default_rng(seed)
    # Draw in units of the standard errors: the covariance's entries span many decades
    # (K^2 against gamma_max^2), and its eigenvectors would carry rounding from the
    # largest into the smallest; the correlation matrix is well scaled.
    se = np.sqrt(np.diag(cov))
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = np.where(np.outer(se, se) > 0, cov / np.outer(se, se), 0.0)
    np.fill_diagonal(corr, 1.0)
    z = rng.multivariate_normal(np.zeros(theta.size), corr, size=int(samples), method="eigh")
    draws = theta + z * se
    out, rejected = [], 0
    for t in draws:
        try:
            m = _replaced(model, names, t)
        except ValueError:
            rejected += 1
            continue
        out.append(np.asarray(g(m), dtype=float))
    if len(out) < 2:
        raise ValueError(f"only {len(out)} of {samples} draws gave a valid model")
    vals = np.stack(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        stderr = np.nanstd(vals, axis=0, ddof=1)
        mean = np.nanmean(vals, axis=0)
    return Propagation(value if scalar else np.asarray(value),
                       float(stderr) if scalar else stderr, "sampling",
                       float(mean) if scalar else mean, len(out), rejected)


# -- electrostatic persistence length (Odijk-Skolnick-Fixman) ---------------------------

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
