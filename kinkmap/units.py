"""Physical units in, Eq. 9's dimensionless parameters out.

A :class:`PhysicalScene` holds the physical setting of a scene: the rod's radius, the
length unit l of the dimensionless model (default: the radius, so that r = 1 as in the
seed), the bending stiffness A (or the persistence length L_p, A = k_B T L_p) and the
temperature. It converts physical quantities to the numbers Eq. 9 takes (see
docs/units.md)::

    r = radius / l,   sigma1 = sigma l**3 / A,   D = kappa l,   c = c_phys l**2,
    J = J_phys l**3,  eta = concentration in mol/L

Quantities are given as SI floats or as text with a unit (``"1 nm"``, ``"72 mN/m"``,
``"10 mmol/L"``, ``"25 degC"``, ``"mN m^-1"``, ``"mol/dm^3"``; :func:`quantity`). pint
reads the unit text (imported on the first unit other than SI parsed, one registry per
process) and gives its factor to the kind's SI unit; kinkmap keeps its own checks on
top: a unit of the wrong dimension or an unknown one is an error naming the parameter,
and implausible values for DNA in water are errors naming the value and the likely slip
(a tension of 72 N/m, a temperature of 25 K, a length unit of 1 m).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import re
import threading
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import checks, parameters
from .checks import KinkmapTypeError
from .salt import BOLTZMANN

__all__ = ["UNITS", "quantity", "PhysicalScene", "PHYSICAL_KEYS", "ATTR_PREFIX"]

ATTR_PREFIX = "physical_"

# the spellings listed per kind of quantity (the first is SI), kinkmap's own readings of
# a few, and the ranges plausible for DNA in water with the slip a value outside them
# suggests: the parameter registry's (kinkmap.parameters)
UNITS = parameters.UNITS
_SI = {kind: units[0] for kind, units in UNITS.items()}
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
_EXPONENT = re.compile(r"(?<=[A-Za-zµÅ])([-+]?\d+)(?![\w.])")     # "m-1", "dm3": "m^-1"
_WORD = re.compile(r"[A-Za-zµÅ°_]+")
_PLAUSIBLE = parameters.plausible()
_REGISTRY = None        # pint's UnitRegistry, made on the first text parsed
_MAKING = threading.Lock()


@checks.checked
def quantity(value: Any, kind: str, name: str) -> float:
    """A physical quantity in SI units (K for temperatures, mol/L for concentrations).

    Parameters
    ----------
    value : float, str or (float, str)
        A number already in the SI unit of `kind` (see ``_SI``), or a number with a unit
        of that kind's dimension, in any spelling pint reads: ``"1 nm"``, ``"72 mN/m"``,
        ``"50 mN m^-1"``, ``"10 mmol/l"``, ``"1 mol/dm^3"``, ``(25, "degC")``. The
        spellings of :data:`UNITS` ``[kind]`` give exactly the SI values they always gave
        (``"A"`` is an ångström and ``"C"`` a degree Celsius, as before).
    kind : str
        A key of :data:`UNITS`.
    name : str
        The parameter's name, for messages.

    Returns
    -------
    float

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If the value is neither a real number, nor text, nor a (number, unit) pair (a
        bool, None, a list, ...).
    ValueError
        If the value is not finite, or its unit is unknown (with a suggestion of the same
        dimension and the units allowed), or of another dimension than `kind`'s.
    """
    units = UNITS[checks.name("kind", kind, UNITS)]
    if isinstance(value, (tuple, list)) and len(value) == 2 and isinstance(value[1], str):
        number, unit = value
    elif isinstance(value, str):
        m = _NUMBER.match(value)
        if not m:
            raise ValueError(f"{name} = {value!r}: expected a number and a unit, e.g. "
                             f"'1 {units[0]}'")
        number, unit = float(m.group(1)), m.group(2) or None
    else:
        number, unit = value, None
    if not checks.is_real(number):
        raise KinkmapTypeError(f"{name} must be a real number (in {_SI[kind]}), text with a "
                               f"unit (e.g. '1 {units[0]}') or a (number, unit) "
                               f"pair; {checks.got(name, value)}")
    try:
        finite = math.isfinite(float(number))
    except OverflowError:
        finite = False
    if not finite:
        raise ValueError(f"{name} must be a finite number (with a unit), got "
                         f"{checks.shown(value, 40)}")
    if unit is None or unit.strip() == _SI[kind]:     # the SI unit needs no conversion
        return float(number)
    scale, offset = _conversion(kind, unit, name, value)
    return float(number) * scale + offset if offset else float(number) * scale


def _registry():
    """pint's registry, made once per process on the first unit parsed (it takes about
    half a second and 15 MB: ``import kinkmap``, SI numbers, a unit spelled as its kind's
    SI one and the default scene never pay it)."""
    global _REGISTRY
    with _MAKING:
        if _REGISTRY is None:
            import pint

            _REGISTRY = pint.UnitRegistry()
    return _REGISTRY


def _parse(unit: str):
    """pint's units of `unit` text, or None if pint cannot read it."""
    try:
        return _registry().parse_units(_EXPONENT.sub(r"^\1", unit))
    except Exception:       # noqa: BLE001 - pint raises many kinds for text it cannot read
        return None


@functools.lru_cache(maxsize=None)
def _dimension(kind: str):
    return _registry().parse_units(_SI[kind]).dimensionality


def _dimension_text(dimension) -> str:
    """``"a tension ([mass] / [time] ** 2)"``: the kind of a dimension, if it has one."""
    if not dimension:
        return "a pure number (dimensionless)"
    kinds = [k for k in UNITS if _dimension(k) == dimension]
    return f"a {kinds[0].replace('_', ' ')} ({dimension})" if kinds else \
        f"of dimension {dimension}"


@functools.lru_cache(maxsize=512)
def _factors(kind: str, unit: str):
    """``(scale, offset)`` from `unit` to the SI unit of `kind` (``si = x scale + offset``),
    or the reason it has none: ``"unknown"`` or pint's units of another dimension."""
    text = parameters.UNIT_ALIASES.get(kind, {}).get(unit.strip(), unit)
    units = _parse(text)
    if units is None:
        return "unknown"
    if units.dimensionality != _dimension(kind):
        return units
    q = _registry().Quantity
    zero = q(0.0, units).to(_SI[kind]).magnitude
    scale = (q(1.0, units) - q(0.0, units)).to(_SI[kind]).magnitude
    return _decimal(float(scale)), float(zero)


def _decimal(factor: float) -> float:
    """`factor` without the last bits of pint's float arithmetic: the 12-digit decimal
    it is within two ulps of (1/nm is 999999999.9999999 from pint, 1e9 exactly here, as
    kinkmap always had it), else `factor` itself."""
    short = float(f"{factor:.12g}")
    return short if abs(short - factor) <= 2 * math.ulp(factor) else factor


def _conversion(kind: str, unit: str, name: str, value) -> tuple[float, float]:
    """``(scale, offset)`` of `unit` for `kind`; a clear ValueError if it has none."""
    units = UNITS[kind]
    if kind == "stiffness" and "kT" in _WORD.findall(unit):
        raise ValueError(f"{name} = {value!r}: kT needs a temperature; give it to "
                         "PhysicalScene(bending_stiffness=..., temperature=...) as "
                         "'50 kT nm', or give J m")
    found = _factors(kind, unit)
    if isinstance(found, tuple):
        return found
    what = f"a {kind.replace('_', ' ')} ({', '.join(units[:6])}, ...)"
    if found == "unknown":
        raise ValueError(f"{name} = {value!r}: unknown unit {unit!r} for a {kind}"
                         f"{_suggestion(kind, unit)}; units: {', '.join(units)}, or any "
                         f"other {kind.replace('_', ' ')} pint reads")
    raise ValueError(f"{name} = {value!r}: {unit!r} ({found}) is "
                     f"{_dimension_text(found.dimensionality)}, not a "
                     f"{kind.replace('_', ' ')}; give {what}")


def _suggestion(kind: str, unit: str) -> str:
    """``" (did you mean 'nm'?)"``: the unknown words of `unit` replaced by the closest
    words of the kind's spellings, offered only if pint reads the result with the kind's
    dimension. Words pint knows are never changed, so a unit that is only unknown to a
    word is never 'corrected' to one a factor off ('dm' stays 'dm')."""
    vocabulary = sorted({w for spelling in UNITS[kind] for w in _WORD.findall(spelling)})
    words = _WORD.findall(unit)
    fixed = unit
    for word in dict.fromkeys(words):
        if _parse(word) is not None:
            continue
        best, _ = checks.closest(word, vocabulary)
        if best is None:
            return ""
        fixed = re.sub(rf"(?<![\w°]){re.escape(word)}(?![\w°])", best, fixed)
    if fixed == unit or not isinstance(_factors(kind, fixed), tuple):
        return ""
    return f" (did you mean {fixed!r}?)"


def _plausible(name: str, value: float, given: Any) -> float:
    (lo, hi), unit, hint = _PLAUSIBLE[name]
    if not lo <= value <= hi:
        shown = f"{given!r} ({value:.6g} {unit})" if isinstance(given, str) else \
            f"{value:.6g} {unit}"
        raise ValueError(f"{name} = {shown} is implausible for DNA in water (expected "
                         f"{lo:g} to {hi:g} {unit}): {hint}")
    return value


@checks.checked_class
@dataclasses.dataclass(frozen=True)
class PhysicalScene:
    """The physical setting of a scene, and its conversion to Eq. 9's numbers.

    Parameters
    ----------
    radius : float or str, default 1e-9
        Rod (cross-section) radius; m, or text with a unit ("1 nm", B-DNA's).
    length_unit : float or str, optional
        Length unit l of the dimensionless model; default the radius (r = 1).
    persistence_length : float or str, optional
        L_p (m, or text); default 50 nm when `bending_stiffness` is not given either.
    bending_stiffness : float or str, optional
        A (J m, or text such as "2.06e-28 J m" or "50 kT nm"); default k_B T L_p.
        Giving both needs A = k_B T L_p (to 1e-9 relative).
    temperature : float or str, default 298.15
        K, or text ("25 degC").

    Raises
    ------
    ValueError
        For an unknown unit, a value that is not a finite number, an implausible value
        for DNA in water (naming the likely slip), or A and L_p that disagree.

    Examples
    --------
    >>> ps = PhysicalScene(radius="1 nm", persistence_length="50 nm", temperature=298.15)
    >>> round(ps.sigma1("1 N/m"), 3), ps.r
    (4.859, 1.0)
    """

    radius: Any = 1e-9      # 1 nm, in m: the default scene loads no units library
    length_unit: Any = None
    persistence_length: Any = None
    bending_stiffness: Any = None
    temperature: Any = 298.15

    def __post_init__(self) -> None:
        t = _plausible("temperature", quantity(self.temperature, "temperature", "temperature"),
                       self.temperature)
        radius = _plausible("radius", quantity(self.radius, "length", "radius"), self.radius)
        unit = radius if self.length_unit is None else _plausible(
            "length_unit", quantity(self.length_unit, "length", "length_unit"),
            self.length_unit)
        kT = BOLTZMANN * t
        lp = None if self.persistence_length is None else _plausible(
            "persistence_length", quantity(self.persistence_length, "length",
                                           "persistence_length"), self.persistence_length)
        a = None
        if self.bending_stiffness is not None:
            given = self.bending_stiffness
            if isinstance(given, str) and given.strip().endswith("kT nm"):
                a = quantity(given.replace("kT nm", "nm"), "length", "bending_stiffness") * kT
            else:
                a = quantity(given, "stiffness", "bending_stiffness")
            a = _plausible("bending_stiffness", a, given)
        if a is None:
            lp = 50e-9 if lp is None else lp
            a = kT * lp
        elif lp is None:
            lp = a / kT
        elif not math.isclose(a, kT * lp, rel_tol=1e-9):
            raise ValueError(f"bending_stiffness = {a:.6g} J m disagrees with k_B T L_p = "
                             f"{kT * lp:.6g} J m; give one of them")
        for field, v in (("radius", radius), ("length_unit", unit),
                         ("persistence_length", lp), ("bending_stiffness", a),
                         ("temperature", t)):
            object.__setattr__(self, field, v)   # frozen: store SI values

    # -- the dimensionless numbers ----------------------------------------------------

    @property
    def r(self) -> float:
        """Cross-section radius in l (Eq. 9's r)."""
        return self.radius / self.length_unit

    @property
    def sigma1_per_tension(self) -> float:
        """``l**3 / A``: sigma1 per N/m of tension (m^2/N)."""
        return self.length_unit ** 3 / self.bending_stiffness

    def _each(self, values, kind, name, check=None):
        if isinstance(values, (str, numbers.Real)) or checks.is_real(values) or (
                isinstance(values, tuple) and len(values) == 2 and isinstance(values[1], str)):
            v = quantity(values, kind, name)
            return v if check is None else _plausible(check, v, values)
        if not (isinstance(values, (list, tuple)) or (isinstance(values, np.ndarray)
                                                      and values.ndim == 1)):
            raise KinkmapTypeError(f"{name} must be a quantity (a number in {_SI[kind]}, or "
                                   "text with a unit) or a 1-D list or array of them; "
                                   f"{checks.got(name, values)}")
        items = list(values)
        out = np.array([quantity(v, kind, name) for v in items], dtype=float)
        if check is not None:
            for v, g in zip(out, items):
                _plausible(check, float(v), g)
        return out

    def sigma1(self, tension):
        """Eq. 9's sigma1 = sigma l**3 / A of a tension (N/m, or text; a list or array of
        them gives an array). Tensions beyond 1 N/m are refused (no liquid has one)."""
        return self._scaled(self._each(tension, "tension", "tension", "tension"),
                            self.sigma1_per_tension)

    def tension(self, sigma1):
        """The tension (N/m) of a sigma1: the inverse of :meth:`sigma1`."""
        arr = checks.real_array("sigma1", sigma1)
        return arr / self.sigma1_per_tension if arr.ndim else \
            float(arr) / self.sigma1_per_tension

    def eta(self, concentration):
        """A concentration in mol/L (from mol/L, mmol/L, ... text), checked >= 0 and
        below 30 mol/L."""
        return self._each(concentration, "concentration", "concentration", "concentration")

    def D(self, curvature):
        """Eq. 9's D = kappa l of a curvature (1/m, or text such as "0.5 1/nm")."""
        return self._scaled(self._each(curvature, "curvature", "curvature"), self.length_unit)

    def c(self, value):
        """Eq. 9's c (1/l^2) of c in 1/m^2 (or text "0.01 1/nm^2")."""
        return self._scaled(self._each(value, "inverse_area", "c"), self.length_unit ** 2)

    def J(self, value):
        """Eq. 9's J (1/l^3) of J in 1/m^3 (or text "0.001 1/nm^3")."""
        return self._scaled(self._each(value, "inverse_volume", "J"), self.length_unit ** 3)

    @staticmethod
    def _scaled(values, factor):
        return values * factor if isinstance(values, np.ndarray) else float(values) * factor

    def salt_mechanics(self) -> dict[str, float]:
        """The mechanics keywords of a salt model consistent with this scene
        (``temperature``, ``bending_stiffness``, ``length_unit``)."""
        return {"temperature": self.temperature, "bending_stiffness": self.bending_stiffness,
                "length_unit": self.length_unit}

    def check_salt(self, salt) -> None:
        """Raise ValueError unless `salt`'s temperature, A and l are this scene's."""
        for key, mine in self.salt_mechanics().items():
            theirs = getattr(salt, key)
            if not math.isclose(theirs, mine, rel_tol=1e-9):
                raise ValueError(f"the salt model's {key} = {theirs:.6g} differs from the "
                                 f"physical scene's {mine:.6g}; build the salt model with "
                                 "physical.salt_mechanics() (the [salt] table takes them "
                                 "from [physical] when it does not set them)")

    def resolve(self, r, salt, *, need_salt: bool):
        """The radius and salt model a computation in this scene uses.

        Parameters
        ----------
        r : float, array or None
            The r the user gave (``None``: the scene's ``radius / length_unit``); a scalar
            must agree with the scene's.
        salt : SaltLaw or None
            The user's salt model, checked against the scene's mechanics; ``None`` with
            ``need_salt`` gives ``SaltModel(**self.salt_mechanics())``.
        need_salt : bool
            Whether the computation maps concentrations (an eta axis or boundary).

        Returns
        -------
        (r, salt)

        Raises
        ------
        ValueError
            If r or the salt's temperature, A or l disagree with the scene.
        """
        if r is not None and np.ndim(r) == 0 and not math.isclose(
                checks.real("r", r), self.r, rel_tol=1e-12):
            raise ValueError(f"r = {r!r} disagrees with the physical scene's "
                             f"radius / length_unit = {self.r!r}; give one of them")
        r = self.r if r is None else r
        if salt is not None:
            self.check_salt(salt)
        elif need_salt:
            from .salt import SaltModel

            salt = SaltModel(**self.salt_mechanics())
        return r, salt

    @staticmethod
    def check_type(physical) -> None:
        """KinkmapTypeError (a TypeError, also a ValueError) naming the type unless
        `physical` is a PhysicalScene or None."""
        if physical is not None and not isinstance(physical, PhysicalScene):
            raise KinkmapTypeError("physical must be a kinkmap.units.PhysicalScene; "
                                   f"{checks.got('physical', physical)}")

    def attrs(self) -> dict[str, float]:
        """The scene as map attributes, prefixed ``physical_`` (SI values, and r and
        sigma1 per N/m: the dimensionless numbers used)."""
        return {ATTR_PREFIX + "radius_m": self.radius,
                ATTR_PREFIX + "length_unit_m": self.length_unit,
                ATTR_PREFIX + "persistence_length_m": self.persistence_length,
                ATTR_PREFIX + "bending_stiffness_J_m": self.bending_stiffness,
                ATTR_PREFIX + "temperature_K": self.temperature,
                ATTR_PREFIX + "r": self.r,
                ATTR_PREFIX + "sigma1_per_N_per_m": self.sigma1_per_tension}

    @classmethod
    def from_table(cls, table: Mapping, where: str = "[physical]") -> "PhysicalScene":
        """A scene from a TOML ``[physical]`` table's setting keys (:data:`SETTING_KEYS`)."""
        if not isinstance(table, Mapping):
            raise KinkmapTypeError(f"{where}: must be a table of settings, got "
                                   f"{checks.shown(table)}")
        kwargs = {k: table[k] for k in SETTING_KEYS if k in table}
        try:
            return cls(**kwargs)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None


SETTING_KEYS = tuple(f.name for f in dataclasses.fields(PhysicalScene))
"""Keys of a ``[physical]`` table that set the scene."""
PHYSICAL_KEYS = SETTING_KEYS + ("tension", "tension_unit", "concentration",
                                "concentration_unit", "curvature", "curvature_unit")
"""Every key of a ``[physical]`` table: the setting, and axes given in physical units."""
