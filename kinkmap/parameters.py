"""The parameter registry: what every parameter of kinkmap *is*, one record per name.

A :class:`Parameter` says a name's role (Eq. 9's numbers, the salt concentration, a salt
law's own parameter, the mechanics every law shares, a key of a ``[salt]`` table that is
no field, a quantity of a physical scene), its type, bounds and units, its CF attributes
(``long_name``, and how a figure writes it), the spellings a ``[salt]`` table and
``--salt`` also take, and the plausible range of a quantity given in physical units.
The tables the rest of kinkmap reads are derived from it: the sweep's axes and their
order (:data:`SALT_PARAMETERS`, :data:`MODEL_PARAMETERS`, :data:`DIM_ORDER`,
:data:`AXIS_PARAMETERS`), the coordinates' attributes (:mod:`kinkmap.variables`), the keys
and types of a ``[salt]`` table (:mod:`kinkmap.config`, :mod:`kinkmap.cli.options`), each
salt law's ``salt_units``, and the unit spellings and plausible ranges of
:mod:`kinkmap.units`.

A salt law defined later - in kinkmap or outside it - adds the records of its own
parameters (:func:`register`, called by :class:`kinkmap.salt.SaltLaw` for each field
declared with :func:`kinkmap.salt.parameter`); the name tables are live views, so its
scalar parameters are axes of a sweep at once. This module imports nothing of kinkmap:
every other module may read it.
"""

from __future__ import annotations

import dataclasses
import keyword
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from types import MappingProxyType
from typing import Any

from . import checks

__all__ = [
    "Parameter", "ROLES", "PARAMETERS", "UNITS", "UNIT_ALIASES", "SALT_PARAMETERS",
    "MODEL_PARAMETERS", "AXIS_PARAMETERS", "DIM_ORDER", "MECHANICS", "RESERVED", "Names",
    "register", "forget", "salt_key", "units_text", "plausible",
]

ROLES = {
    "model": "a number of Eq. 9 (the seed's D, sigma1, c, J, r)",
    "concentration": "the salt concentration eta, mapped to sigma1 by a salt law",
    "salt": "a salt law's own parameter (a field of the law)",
    "mechanics": "a field every salt law has: A = k_B T L_p and the length unit l",
    "salt_option": "a key of a [salt] table that is no field (how a table law is read)",
    "physical": "a quantity of a physical scene (kinkmap.units.PhysicalScene)",
}
"""The roles of the parameters, and what each means."""

_INF = math.inf


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One parameter.

    Attributes
    ----------
    name : str
        The name: a keyword of :func:`kinkmap.sweep`, a key of a sweep config or of its
        ``[salt]`` table, a field of a salt law, a map's coordinate.
    role : str
        One of :data:`ROLES`.
    units : str
        Units of its values, as a map's CF ``units`` and a law's ``salt_units`` write them
        (UDUNITS syntax; ``l`` is the scene's length unit); "" for a value without units
        (a flag, a text).
    long_name : str
        CF ``long_name``.
    type : type
        ``float`` (a number; sweepable if of a salt law), ``bool``, ``str``, or ``tuple``
        (a list of numbers, e.g. a table's points).
    bounds : (float, float)
        The values allowed, ``low <= x <= high`` (``low < x`` if `low_open`).
    low_open : bool
        Whether the lower bound is excluded.
    symbol, text, description : str
        How a figure writes it (mathtext allowed), how plain text does (default: the
        name), and the words put before the symbol in an axis label.
    attrs : mapping
        Further CF attributes of its coordinate.
    aliases : tuple of str
        Other spellings of it in a ``[salt]`` table and in ``--salt`` pairs.
    kind : str
        The kind of quantity in :data:`UNITS` that text such as "1 nm" gives it in
        (a physical scene); "" if it is given as a number only.
    plausible : (float, float) or None
        The range of values plausible for DNA in water; a value outside is a unit slip,
        refused naming `hint`.
    hint : str
        How to give the value right when it is implausible.
    law : str
        The salt law that declared the record ("" for kinkmap's own records).
    """

    name: str
    role: str
    units: str
    long_name: str
    type: type = float
    bounds: tuple[float, float] = (-_INF, _INF)
    low_open: bool = False
    symbol: str = ""
    text: str = ""
    description: str = ""
    attrs: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    aliases: tuple[str, ...] = ()
    kind: str = ""
    plausible: tuple[float, float] | None = None
    hint: str = ""
    law: str = ""

    def __post_init__(self) -> None:
        checks.name("role", self.role, ROLES, label=f"parameter {self.name!r}: role")
        if self.type not in (float, bool, str, tuple):
            raise ValueError(f"parameter {self.name!r}: type must be float, bool, str or "
                             f"tuple, got {self.type!r}")
        lo, hi = self.bounds
        if not lo <= hi:
            raise ValueError(f"parameter {self.name!r}: bounds must be (low, high) with "
                             f"low <= high, got {self.bounds!r}")

    @property
    def sweepable(self) -> bool:
        """Whether it can be an axis of a sweep: a number of a salt law or its mechanics."""
        return self.role in ("salt", "mechanics") and self.type is float

    @property
    def toml_key(self) -> str:
        """Its key in a sweep config: top level for an axis, in ``[salt]`` otherwise."""
        if self.role in ("model", "concentration") or self.sweepable:
            return self.name
        if self.role == "physical":
            return f"physical.{self.name}"
        return f"salt.{self.name}"

    @property
    def cli(self) -> str:
        """How the command line gives it: ``--c C``, ``--salt sigma0=VALUE``."""
        if self.role in ("model", "concentration"):
            return f"--{self.name} {self.name.upper()}"
        if self.role == "physical":
            return f"[physical] {self.name} (a sweep config)"
        return f"--salt {self.name}=VALUE"

    def bounds_text(self) -> str:
        """The bounds for a message: ``"> 0"``, ``">= 0"``, ``"in [0, 1]"``, ``""``."""
        lo, hi = self.bounds
        if lo == -_INF and hi == _INF:
            return ""
        if hi == _INF:
            return f"{'>' if self.low_open else '>='} {lo:g}"
        if lo == -_INF:
            return f"<= {hi:g}"
        return f"in {'(' if self.low_open else '['}{lo:g}, {hi:g}]"

    def within(self, value: float) -> bool:
        """Whether the number `value` lies within the bounds."""
        lo, hi = self.bounds
        return (value > lo if self.low_open else value >= lo) and value <= hi


def _p(name, role, units, long_name, **kwargs) -> Parameter:
    return Parameter(name, role, units, long_name, **kwargs)


_POSITIVE = {"bounds": (0.0, _INF), "low_open": True}
_NONNEGATIVE = {"bounds": (0.0, _INF)}
_MAP = "in the scene's length unit l (the seed's r = 1)"

# In this order: a sweep's axes and keys (AXIS_PARAMETERS), and the salt parameters'
# place among the dimensions (DIM_ORDER), which fixes the layout of every map written.
_BUILTIN = (
    _p("D", "model", "1/l", "initial curvature kappa(0)", symbol="D",
       description="initial curvature", attrs={"description": f"curvature {_MAP}"}),
    _p("sigma1", "model", "1/l^3", "interfacial factor sigma/A (Eq. 9)", symbol=r"$\sigma_1$",
       description="interfacial factor"),
    _p("eta", "concentration", "mol/L", "salt concentration (Eq. 12)", symbol=r"$\eta$",
       description="salt concentration", **_NONNEGATIVE),
    _p("c", "model", "1/l^2", "integration constant c (Eq. 9)", symbol="c",
       description="integration constant"),
    _p("J", "model", "1/l^3", "integration constant J = kappa^2 (tau - m/2) (Eq. 9)",
       symbol="J", description="integration constant", **_NONNEGATIVE),
    _p("r", "model", "l", "cross-section radius", symbol="r",
       description="cross-section radius", **_POSITIVE),
    _p("sigma0", "salt", "N/m", "interfacial tension of the pure solvent (Eq. 12)",
       symbol=r"$\sigma_0$", description="solvent's interfacial tension"),
    _p("gamma_max", "salt", "mol/m^2", "saturation surface excess (Eq. 12)",
       symbol=r"$\Gamma_\mathrm{max}$", description="saturation surface excess"),
    _p("increment", "salt", "(N/m)/(mol/L)",
       "surface tension increment d sigma/d eta (linear salt law)",
       symbol=r"$d\sigma/d\eta$", text="dsigma/deta", description="surface tension increment"),
    _p("temperature", "mechanics", "K", "temperature (Eq. 12)", symbol="T",
       description="temperature", kind="temperature", plausible=(250.0, 400.0),
       hint="liquid water is 273-373 K; for degrees Celsius write e.g. '25 degC'",
       **_POSITIVE),
    _p("K", "salt", "L/mol", "adsorption constant (Eq. 12)", symbol="K",
       description="adsorption constant", **_NONNEGATIVE),
    _p("density", "salt", "kg/L", "solution density (seawater salt law)", symbol=r"$\rho$",
       text="rho", description="solution density", **_POSITIVE),
    _p("molar_mass", "salt", "g/mol", "molar mass of the salt counted by eta", symbol="M",
       description="molar mass", **_POSITIVE),
    _p("bending_stiffness", "mechanics", "J m", "bending stiffness A", symbol="A",
       description="bending stiffness", kind="stiffness", plausible=(1e-31, 1e-25),
       hint="dsDNA's A = k_B T L_p is about 2e-28 J m", **_POSITIVE),
    _p("persistence_length", "mechanics", "m", "persistence length L_p (A = k_B T L_p)",
       symbol=r"$L_p$", text="L_p", description="persistence length", kind="length",
       plausible=(1e-10, 1e-5), hint="dsDNA's is about 50 nm: give '50 nm' or 5e-08",
       **_POSITIVE),
    _p("length_unit", "mechanics", "m", "scene length unit l", symbol="l",
       description="scene length unit", kind="length", plausible=(1e-11, 1e-6),
       hint="the model's length unit is of the rod's radius (B-DNA: 1 nm); give '1 nm' "
            "or 1e-9", **_POSITIVE),
    # a salt law's fields that are no numbers
    _p("eta_points", "salt", "mol/L", "concentrations of a measured table", type=tuple,
       aliases=("eta",), **_NONNEGATIVE),
    _p("sigma_points", "salt", "N/m", "tensions of a measured table", type=tuple,
       aliases=("sigma",)),
    _p("extrapolate", "salt", "", "evaluate beyond the law's data or validity range, "
       "with a warning", type=bool),
    _p("source", "salt", "", "where the data come from (a citation)", type=str),
    # what a [salt] table of a table law may say instead of its points
    _p("file", "salt_option", "", "a CSV table (eta, sigma) to read the points from",
       type=str),
    _p("eta_unit", "salt_option", "", "unit of the CSV table's eta column (mol/L, mmol/L)",
       type=str),
    _p("sigma_unit", "salt_option", "", "unit of the CSV table's sigma column (N/m, mN/m)",
       type=str),
    # a physical scene's quantities, with the ranges plausible for DNA in water
    _p("radius", "physical", "m", "rod (cross-section) radius", kind="length",
       plausible=(1e-10, 1e-7), hint="B-DNA's radius is 1 nm: give '1 nm' or 1e-9",
       **_POSITIVE),
    _p("tension", "physical", "N/m", "interfacial tension sigma", kind="tension",
       plausible=(-1.0, 1.0), hint="water against air is 0.072 N/m; for mN/m write e.g. "
                                   "'72 mN/m'"),
    _p("concentration", "physical", "mol/L", "salt concentration", kind="concentration",
       plausible=(0.0, 30.0), hint="saturated NaCl is 6.1 mol/L; for mmol/L write e.g. "
                                   "'10 mmol/L'", **_NONNEGATIVE),
)

_REGISTRY: dict[str, Parameter] = {p.name: p for p in _BUILTIN}
PARAMETERS: Mapping[str, Parameter] = MappingProxyType(_REGISTRY)
"""Every parameter by name (read-only; :func:`register` adds a salt law's own)."""
_version = 0      # bumped on every change, so that the name views recompute


# the spellings of each kind of quantity that messages list and a did-you-mean picks from
# (kinkmap.units reads any spelling pint knows, of the kind's dimension); the first is the
# kind's SI unit (mol/L for concentrations, as the salt laws take them). A units library
# converts: tests/test_units.py pins the SI value of every spelling listed here.
UNITS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "length": ("m", "cm", "mm", "um", "µm", "nm", "pm", "A", "Å", "angstrom", "nanometer"),
    "tension": ("N/m", "mN/m", "uN/m", "µN/m", "J/m^2", "mJ/m^2", "dyn/cm", "pN/nm",
                "mN m^-1"),
    "concentration": ("mol/L", "M", "mmol/L", "mM", "umol/L", "uM", "µM", "nmol/L", "nM",
                      "mol/m^3", "mol/dm^3"),
    "temperature": ("K", "degC", "°C", "C", "kelvin"),
    "stiffness": ("J m", "J*m", "N m^2", "pN nm^2", "kT nm"),   # kT nm: PhysicalScene's
    "curvature": ("1/m", "1/nm", "1/um"),
    "inverse_area": ("1/m^2", "1/nm^2"),
    "inverse_volume": ("1/m^3", "1/nm^3"),
})
"""The units a physical quantity may be given in, per kind: the spellings listed in
messages (the first is SI); any other spelling pint reads with the kind's dimension is
taken too."""

UNIT_ALIASES: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "length": MappingProxyType({"A": "angstrom"}),       # pint: ampere
    "temperature": MappingProxyType({"C": "degC"}),      # pint: coulomb
})
"""kinkmap's own readings of a whole unit text that pint reads otherwise, per kind."""


class Names(Sequence):
    """A tuple of parameter names that follows the registry: a salt law defined later
    adds its parameters. It iterates, indexes, tests membership, compares equal and
    concatenates (``("r",) + SALT_PARAMETERS``) as the tuple of its names now."""

    __slots__ = ("_select", "_cache")

    def __init__(self, select: Callable[[], tuple[str, ...]]):
        self._select = select
        self._cache: tuple[int, tuple[str, ...]] | None = None

    def _names(self) -> tuple[str, ...]:
        if self._cache is None or self._cache[0] != _version:
            self._cache = (_version, tuple(self._select()))
        return self._cache[1]

    def __getitem__(self, index):
        return self._names()[index]

    def __len__(self) -> int:
        return len(self._names())

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __contains__(self, name) -> bool:
        return name in self._names()

    def __add__(self, other) -> tuple[str, ...]:
        return self._names() + tuple(other)

    def __radd__(self, other) -> tuple[str, ...]:
        return tuple(other) + self._names()

    def __eq__(self, other) -> bool:
        if isinstance(other, (tuple, Names)):
            return self._names() == tuple(other)
        return NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return repr(self._names())


def _with_role(*roles: str, sweepable: bool = False) -> tuple[str, ...]:
    return tuple(p.name for p in _REGISTRY.values()
                 if p.role in roles and (p.sweepable or not sweepable))


SALT_PARAMETERS = Names(lambda: _with_role("salt", "mechanics", sweepable=True))
"""Every scalar parameter of a salt law (``SaltLaw.scalar_parameters()`` of each law is a
subset): the salt axes a sweep may have."""
MODEL_PARAMETERS = _with_role("model")
"""Eq. 9's numbers: ``("D", "sigma1", "c", "J", "r")``."""
MECHANICS = _with_role("mechanics")
"""The fields every salt law has: temperature, bending_stiffness, persistence_length,
length_unit."""
AXIS_PARAMETERS = Names(lambda: _with_role("model", "concentration") + tuple(SALT_PARAMETERS))
"""Every parameter that can be an axis of a sweep (a config's axis keys)."""
# Outer to inner, D last, so that points sharing (sigma1, c, J, r) are adjacent and the
# kernels reuse F's critical points along D. Exactly one of sigma1 / eta is given.
_OUTER, _INNER = ("r", "J", "c"), ("sigma1", "eta", "D")
DIM_ORDER = Names(lambda: _OUTER + tuple(SALT_PARAMETERS) + _INNER)
"""The order of a map's dimensions: r, J, c, the salt parameters, sigma1, eta, D."""

RESERVED = frozenset({"model", "method", "outputs", "chunks", "salt", "physical",
                      "negative_sigma", "progress", "along"})
"""Names no salt law may give a parameter: the keys of a sweep, a config and a [salt]
table that are no parameters."""


def register(record: Parameter) -> Parameter:
    """Add the record of a salt law's own parameter (``record.law`` names the law).

    A name already registered is refused unless its record is the same, or was declared
    by the same law (a law defined again, e.g. a notebook cell run twice, replaces its
    records).

    Returns
    -------
    Parameter
        The registered record.

    Raises
    ------
    ValueError
        For a name that is not an identifier, is reserved (:data:`RESERVED`), or is
        registered with another meaning; a role other than "salt".
    """
    global _version
    name = record.name
    if not name.isidentifier() or keyword.iskeyword(name) or name.startswith("_"):
        raise ValueError(f"a parameter's name must be a public Python identifier, got "
                         f"{name!r}")
    if name in RESERVED:
        raise ValueError(f"{name!r} is reserved (a key of a sweep or a [salt] table that "
                         f"is no parameter: {', '.join(sorted(RESERVED))}); give the "
                         "parameter another name")
    if record.role != "salt":
        raise ValueError(f"a salt law declares parameters of role 'salt', got "
                         f"{record.role!r} for {name!r}")
    taken = _REGISTRY.get(name) or next(
        (p for p in _REGISTRY.values() if name in p.aliases), None)
    if taken is not None and taken != record and not (record.law and taken.law == record.law):
        owner = f"the {taken.law} salt law" if taken.law else "kinkmap"
        raise ValueError(f"parameter {name!r} is already registered by {owner} "
                         f"({taken.long_name}, {taken.units or 'no units'}); use that "
                         "parameter as it is (declare the field without a record) or give "
                         "yours another name")
    _REGISTRY[name] = record
    _version += 1
    return record


def forget(law: str) -> list[str]:
    """Remove the records declared by salt law `law`; returns their names."""
    global _version
    names = [n for n, p in _REGISTRY.items() if law and p.law == law]
    for n in names:
        del _REGISTRY[n]
    _version += 1
    return names


def salt_key(key: str) -> Parameter | None:
    """The record a key of a ``[salt]`` table (or a ``--salt`` pair) names: a salt law's
    field or mechanics by name or alias, or a salt option; None if none (``model`` is
    none either)."""
    roles = ("salt", "mechanics", "salt_option")
    p = _REGISTRY.get(key)
    if p is not None and p.role in roles:
        return p
    return next((p for p in _REGISTRY.values() if p.role in roles and key in p.aliases), None)


def units_text(names) -> str:
    """``"sigma0 N/m; K L/mol; ..."``: each name with its units (a law's ``salt_units``)."""
    return "; ".join(f"{n} {_REGISTRY[n].units}" for n in names)


def plausible() -> dict[str, tuple[tuple[float, float], str, str]]:
    """``{name: ((low, high), SI unit, hint)}`` of the parameters with a plausible range."""
    return {p.name: (p.plausible, p.units, p.hint) for p in _REGISTRY.values()
            if p.plausible is not None}
