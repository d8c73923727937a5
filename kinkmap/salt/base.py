"""The salt-law contract: :class:`SaltLaw`, the base of every salt model, the registry of
the laws by name (:data:`LAWS`, :func:`find_law`) and :func:`parameter`, the field of a
parameter a law brings.

A law is a frozen dataclass subclassing :class:`SaltLaw` whose fields are registered
parameters (:mod:`kinkmap.parameters`; a new one declared with :func:`parameter`) and
that implements sigma(eta) (``_sigma``, ``_dsigma_deta``, ``_eta_for_sigma1``,
``direction``); everything else - argument checks, ``sigma1 = sigma l**3 / A`` (seed
Eq. 9), range checks, metadata, ``[salt]`` tables, the propagation of a calibration's
covariance - lives here, once. Defining the class registers it: kinkmap's own laws and a
law written outside kinkmap alike (docs/salt.md, "A salt law of your own").
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import warnings
import weakref
from collections.abc import Mapping
from importlib import metadata
from typing import Any, ClassVar

import numpy as np

from .. import checks, parameters
from ..checks import suggest
from ..parameters import MECHANICS, PARAMETERS
from ._shared import (_ATTR_PREFIX, _FIT_PREFIX, SaltExtrapolationWarning, _argument, _declared,
                      _is_dataarray, _mechanics, _result, _unknown_keys)
from .calibration import Calibration

_RECORD = "kinkmap.parameter"     # the field metadata key of parameter()
ENTRY_POINTS = "kinkmap.salt_laws"
"""The entry-point group in which an installed package names modules defining salt laws
(imported when a law's name is not known yet, e.g. by ``kinkmap sweep``)."""

DEFAULT_LAW = "szyszkowski"
"""The law of a ``[salt]`` table without ``model`` and of a map without ``salt_law``
(kinkmap 0.1.0): seed Eq. 12, :class:`kinkmap.salt.SaltModel`."""

LAWS: dict[str, type] = {}
"""Registry of the salt laws by name (``SaltLaw.law``), as stored in ``salt_law``."""
_entry_points_loaded = False
_contract_checked: weakref.WeakSet = weakref.WeakSet()    # the law classes found sound


def parameter(default: Any = dataclasses.MISSING, *, units: str, long_name: str,
              bounds: tuple[float, float] = (-math.inf, math.inf), low_open: bool = False,
              type: type = float, symbol: str = "", text: str = "", description: str = "",
              **field_options) -> Any:
    """The field of a salt-law parameter that kinkmap does not know yet (a dataclass field).

    Defining the law registers the parameter (:func:`kinkmap.parameters.register`): a
    float one is then an axis of :func:`kinkmap.sweep` and a coordinate with these
    attributes, a key of ``[salt]`` and ``--salt``, and part of the law's ``salt_units``.
    A field whose name kinkmap knows (``sigma0``, the mechanics) is declared as a plain
    field.

    Parameters
    ----------
    default : optional
        The field's default (none: the parameter is required).
    units : str
        Units of its values (UDUNITS syntax, e.g. "L/mol"; "1" if dimensionless).
    long_name : str
        What it is, as a map's CF ``long_name`` says it.
    bounds : (float, float), default (-inf, inf)
        Values allowed, checked when the law is built (unless the law checks its fields
        itself, in ``_checked``).
    low_open : bool, default False
        Exclude the lower bound (``bounds=(0, inf), low_open=True``: ``> 0``).
    type : {float, bool, str, tuple}, default float
        Only a float parameter can be swept.
    symbol, text, description : str
        How a figure writes it (mathtext allowed), how plain text does, and the words
        before the symbol in an axis label.
    **field_options
        Passed to :func:`dataclasses.field` (``kw_only``, ``repr``, ...).

    Returns
    -------
    dataclasses.Field
    """
    spec = {"units": units, "long_name": long_name, "bounds": tuple(bounds),
            "low_open": low_open, "type": type, "symbol": symbol, "text": text,
            "description": description}
    return dataclasses.field(default=default, metadata={_RECORD: spec}, **field_options)


def find_law(name) -> type | None:
    """The salt law registered as `name`, or None.

    A name not known yet first imports the modules that installed packages name in the
    entry-point group :data:`ENTRY_POINTS` (once), so that the command line knows their
    laws too.
    """
    global _entry_points_loaded
    if name not in LAWS and not _entry_points_loaded:
        _entry_points_loaded = True
        for entry in metadata.entry_points(group=ENTRY_POINTS):
            try:
                entry.load()
            except Exception as exc:       # a broken plugin: say so, keep the others
                warnings.warn(f"the salt laws of entry point {entry.name!r} ({entry.value}) "
                              f"could not be loaded: {exc}", stacklevel=2)
    return LAWS.get(name)


def forget_law(name: str) -> None:
    """Remove salt law `name` from :data:`LAWS`, and the parameters it declared from the
    registry (:func:`kinkmap.parameters.forget`)."""
    LAWS.pop(name, None)
    parameters.forget(name)


def _check_contract(cls) -> None:
    """TypeError at a law's first use unless its fields are registered parameters of a
    salt law (role salt or mechanics) and include the mechanics."""
    if cls in _contract_checked:
        return
    names = [f.name for f in dataclasses.fields(cls)]
    for name in names:
        record = PARAMETERS.get(name)
        if record is None or record.role not in ("salt", "mechanics"):
            what = "no parameter kinkmap knows" if record is None else \
                f"a parameter of role {record.role!r}, not of a salt law"
            raise TypeError(f"field {name!r} of salt law {cls.__name__} is {what}: declare "
                            f"it with kinkmap.salt.parameter(default, units=..., "
                            f"long_name=...), under a name of its own")
    missing = [m for m in MECHANICS if m not in names]
    if missing:
        raise TypeError(f"salt law {cls.__name__} lacks the field(s) {', '.join(missing)}: "
                        "every law has the mechanics temperature, bending_stiffness, "
                        "persistence_length and length_unit (docs/salt.md)")
    _contract_checked.add(cls)


class _UnitsText:
    """``SaltLaw.units``: the law's ``salt_units``, each field's (or each name of its
    ``units_order``) units from the parameter registry."""

    def __get__(self, obj, cls) -> str:
        if not dataclasses.is_dataclass(cls):
            return ""
        if cls.units_order is not None:
            return parameters.units_text(cls.units_order)
        names = [f.name for f in dataclasses.fields(cls) if PARAMETERS[f.name].units]
        return parameters.units_text(names + ["eta"])


@checks.checked_class
class SaltLaw:
    """Base of every salt model: a law sigma(eta) and its scaling to sigma1 (seed Eq. 9).

    A subclass is a frozen dataclass whose fields are its law's parameters followed by
    the mechanics ``temperature`` (K), ``bending_stiffness`` (A, J m),
    ``persistence_length`` (L_p, m) and ``length_unit`` (l, m); each field is a
    parameter of the registry (:mod:`kinkmap.parameters`), a new one declared with
    :func:`parameter`. It names itself (``law``, ``description``) and implements
    ``_sigma``, ``_dsigma_deta``, ``_eta_for_sigma1`` and ``direction`` (and may
    implement ``_checked``, ``eta_valid``, ``label``, ``_dsigma_dparameters`` if it can
    be calibrated, ``from_spec`` if its ``[salt]`` table has keys of its own). Defining
    it registers it in :data:`LAWS`. Everything else - argument checks,
    ``sigma1 = sigma l**3 / A``, the range checks, the metadata, the propagation of a
    calibration's covariance - lives here, once.

    ``isinstance(salt, SaltLaw)`` is the test for "a salt model" wherever ``salt=`` is
    taken. Models compare equal when their fields are equal (a calibration is not
    compared), and ``dataclasses.replace`` gives a model without calibration.
    """

    law: ClassVar[str] = ""
    law_parameters: ClassVar[tuple[str, ...]] = ()   # calibrated parameters, in order
    description: ClassVar[str] = ""
    units = _UnitsText()                              # salt_units
    units_order: ClassVar[tuple[str, ...] | None] = None   # salt_units' order if not the fields'
    spec_options: ClassVar[tuple[str, ...]] = ()      # [salt] keys that are no fields
    DEFAULT_PERSISTENCE_LENGTH: ClassVar[float] = 50e-9  # m, B-DNA

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        law = cls.__dict__.get("law", "")
        # the parameters it brings, registered now (before the dataclass decorator runs,
        # their fields are dataclasses.Field objects of the class body)
        for name, value in list(vars(cls).items()):
            if isinstance(value, dataclasses.Field) and _RECORD in value.metadata:
                parameters.register(parameters.Parameter(
                    name, "salt", law=law or f"{cls.__module__}.{cls.__qualname__}",
                    **value.metadata[_RECORD]))
        if law:
            LAWS[law] = cls

    def __post_init__(self) -> None:
        _check_contract(type(self))
        checked = _mechanics(self)
        checked.update(self._checked(checked["temperature"]))
        for name, value in checked.items():
            object.__setattr__(self, name, value)  # frozen: store the validated values

    # -- what a law implements ----------------------------------------------------------

    def _checked(self, temperature: float) -> dict[str, Any]:
        """The law's own fields, validated (ValueError naming a bad one); by default each
        as its registry record says (a real number within its bounds, a bool, a str, a
        list of finite numbers)."""
        return {f.name: _declared(PARAMETERS[f.name], getattr(self, f.name))
                for f in dataclasses.fields(self) if f.name not in MECHANICS}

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
        e.g. ``"Eq. 12, sigma0 = 72 mN/m, gamma_max = -4.4e-07 mol/m^2, K = 1.93 L/mol"``;
        by default the law's name and its own scalar parameters with their units."""
        own = [n for n in self.scalar_parameters() if n not in MECHANICS]
        return ", ".join([self.law] + [f"{n} = {getattr(self, n):.4g} {PARAMETERS[n].units}"
                                       for n in own])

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
        return tuple(f.name for f in dataclasses.fields(cls)
                     if f.name in PARAMETERS and PARAMETERS[f.name].sweepable)

    @classmethod
    def _array_fields(cls) -> tuple[str, ...]:
        """The fields stored as float tuples (a table's points)."""
        return tuple(f.name for f in dataclasses.fields(cls)
                     if f.name in PARAMETERS and PARAMETERS[f.name].type is tuple)

    # -- [salt] tables -------------------------------------------------------------------

    @classmethod
    def spec_keys(cls) -> tuple[str, ...]:
        """The keys of a ``[salt]`` table (and ``--salt`` pairs) of this law, ``model``
        aside: the fields' other spellings, the fields, the law's :attr:`spec_options`."""
        names = [f.name for f in dataclasses.fields(cls)]
        aliases = [a for n in names for a in PARAMETERS[n].aliases]
        return (*aliases, *names, *cls.spec_options)

    @classmethod
    def from_spec(cls, spec: Mapping) -> "SaltLaw":
        """The law from a ``[salt]`` table's keys other than ``model`` (its fields).

        Raises
        ------
        KinkmapTypeError
            For a key that is no field (naming the closest).
        ValueError
            For a required field not given, or a value the law refuses.
        """
        kwargs = dict(spec)
        fields = dataclasses.fields(cls)
        _unknown_keys(cls.law, kwargs, [f.name for f in fields])
        missing = [f.name for f in fields if f.name not in kwargs
                   and f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING]
        if missing:
            raise ValueError(f"the {cls.law} salt model needs "
                             + " and ".join(f"{n} ({PARAMETERS[n].units})" for n in missing))
        return cls(**kwargs)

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
        law = attrs.get(_ATTR_PREFIX + "law", DEFAULT_LAW)
        law = law.item() if isinstance(law, np.generic) else law
        correlation = attrs.get(_ATTR_PREFIX + "correlation")
        stored = find_law(law)
        if stored is None:
            raise ValueError(f"unknown salt_law {law!r}{suggest(law, LAWS)}; "
                             f"known: {', '.join(LAWS)}")
        law = stored._law_of(attrs)            # the law that wrote them (an old map's)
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
        arrays = target._array_fields()
        for n in names:
            value = attrs[_ATTR_PREFIX + n]
            if n in arrays:
                value = tuple(np.atleast_1d(np.asarray(value, dtype=np.float64)).tolist())
            elif isinstance(value, (np.generic, np.ndarray)) and np.ndim(value) == 0:
                value = value.item()
            if PARAMETERS[n].type is bool and isinstance(value, numbers.Integral) \
                    and not isinstance(value, bool) and value in (0, 1):
                value = bool(value)      # netCDF stores True/False as 1/0
            values[n] = value
        model = target(**values)
        if _FIT_PREFIX + "parameters" in attrs:
            model._with_calibration(Calibration.from_attrs(attrs))
        return model

    @classmethod
    def _law_of(cls, attrs: Mapping) -> str:
        """The name of the law that wrote `attrs`, which name this law in ``salt_law``
        (a law renamed since redirects an old map's attributes)."""
        return cls.law
