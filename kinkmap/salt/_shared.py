"""What the salt modules share below the law contract: the physical constants, the
warnings, the prefixes of a law's attributes, and the checks of arguments (types, ranges,
plausible magnitudes, the mechanics A = k_B T L_p, a [salt] table's keys).

Every law and the fitting, propagation and electrostatics functions check their inputs
with these, so that a bad value gets the same message wherever it is given.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import checks
from ..checks import KinkmapTypeError, suggest
from ..parameters import PARAMETERS, Parameter

GAS_CONSTANT = 8.314462618  # R, J/(mol K) (CODATA 2018, exact to these digits)
BOLTZMANN = 1.380649e-23    # k_B, J/K (SI, exact)

_ATTR_PREFIX = "salt_"         # a law's attributes (SaltLaw.attrs)
_FIT_PREFIX = "salt_fit_"      # its calibration's (Calibration.attrs)
# Relative tolerance for bending_stiffness == k_B T persistence_length when both are given.
_CONSISTENCY_RTOL = 1e-12


class SaltFitWarning(UserWarning):
    """A calibration whose parameters the data do not determine (see Calibration.problems)."""


class SaltExtrapolationWarning(UserWarning):
    """A salt model evaluated outside its data or validity range, with extrapolate=True."""


def _is_dataarray(obj: Any) -> bool:
    """Duck-typed test for xarray.DataArray (kinkmap.salt does not import xarray)."""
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


def _declared(record: Parameter, value: Any) -> Any:
    """A law's field `value` checked as its registry record says: a real number within
    its bounds (a float), a bool, a str, or a 1-D list of finite numbers (a tuple)."""
    name, unit = record.name, record.units or "no units"
    if record.type is bool:
        return _flag(name, value)
    if record.type is str:
        if not isinstance(value, str):
            raise KinkmapTypeError(f"{name} must be a str, got {name}={checks.shown(value)}")
        return value
    if record.type is tuple:
        arr = _vector(name, value, unit)
        bad = [float(v) for v in arr if not record.within(float(v))]
        if bad:
            raise ValueError(f"{name} must be {record.bounds_text()} ({unit}), got {bad[0]!r}")
        return tuple(arr.tolist())
    value = checks.real(name, value, unit=unit)
    if not record.within(value):
        raise ValueError(f"{name} must be {record.bounds_text()} ({unit}), got {value!r}")
    return value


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
_TENSION_LIMIT = PARAMETERS["tension"].plausible[1]                # N/m, on |sigma|
_CONCENTRATION_LIMIT = PARAMETERS["concentration"].plausible[1]    # mol/L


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


def _unknown_keys(law, kwargs, valid) -> None:
    """KinkmapTypeError for the first key of `kwargs` (a [salt] table) not in `valid`."""
    checks.keywords(law, kwargs, valid, near_only=False, error=lambda key: KinkmapTypeError(
        f"unknown key {key!r} for the {law} salt model{suggest(key, valid)}; valid keys: "
        f"model, {', '.join(valid)}"))
