"""The variable registry: what every coordinate and output of kinkmap *is*.

One :class:`Variable` record per name says its dtype, its CF attributes (``long_name``,
``units``, ``nan_reason``, flag tables), how a figure labels it and what a figure showing
it is titled. Sweeps (:mod:`kinkmap.sweep`), the boundary tracer, trajectories, the file
schema (:mod:`kinkmap.io`), the plots and the CLI read it; nothing else restates it.

Names
-----
A map computed by one method names its variables by their base name (``omega``); a map of
several methods suffixes each with the method (``omega_ebm``). :func:`variable_name` builds
such a name and :func:`split_name` takes it apart.

Units
-----
Lengths are in the scene's length unit ``l`` (the seed's r = 1; its size in metres is the
salt model's ``length_unit``), so curvature D is in 1/l and the interfacial factor
sigma1 = sigma/A (seed Eq. 9) in 1/l^3. The ``units`` attribute carries these (UDUNITS
syntax), so that ``xarray.open_dataset(path)[name].plot()`` labels the axes correctly;
:data:`LENGTH_UNIT_NOTE`, written as the files' ``comment``, says that ``l`` there is the
scene's length unit and not UDUNITS' litre. Quantities without dimension have units "1".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
import xarray as xr

from . import _codes, parameters

__all__ = [
    "Flags", "Variable", "VARIABLES", "COORDINATES", "REGIME_FLAGS", "EBM_STATUS_FLAGS",
    "RK4_STATUS_FLAGS", "BOUNDARY_REASON_FLAGS", "LENGTH_UNIT_NOTE", "get", "attrs_for",
    "dtype_of", "flags_of", "label", "short_label", "title", "split_name", "variable_name", "is_flag", "is_regime",
]

LENGTH_UNIT_NOTE = ("units: l is the scene's length unit (the seed's r = 1; in metres, the "
                    "salt model's length_unit), not the litre; concentrations are in mol/L")


@dataclasses.dataclass(frozen=True)
class Flags:
    """A CF flag table: codes 0..n-1 (int8) and their names."""

    names: tuple[str, ...]

    @property
    def values(self) -> np.ndarray:
        """``flag_values``: int8 codes 0..n-1."""
        return np.arange(len(self.names), dtype=np.int8)

    @property
    def meanings(self) -> str:
        """``flag_meanings``: the names, blank-separated."""
        return " ".join(self.names)

    def attrs(self) -> dict:
        return {"flag_values": self.values, "flag_meanings": self.meanings}


REGIME_FLAGS = Flags(_codes.REGIME_NAMES)
EBM_STATUS_FLAGS = Flags(_codes.EBM_STATUS_NAMES)
RK4_STATUS_FLAGS = Flags(_codes.RK4_STATUS_NAMES)
BOUNDARY_REASON_FLAGS = Flags(tuple(_codes.BOUNDARY_REASON_NAMES))


@dataclasses.dataclass(frozen=True)
class Variable:
    """One coordinate or output variable.

    Attributes
    ----------
    name : str
        Base name (without a method suffix).
    long_name : str
        CF ``long_name``.
    units : str
        CF ``units`` (UDUNITS syntax; ``l`` is the scene's length unit, see
        :data:`LENGTH_UNIT_NOTE`; "1" where dimensionless).
    kind : str
        ``"coordinate"``, ``"output"`` (of :func:`kinkmap.sweep`), ``"comparison"`` (a
        multi-method sweep's difference against the reference method), ``"derived"``
        (computed by :func:`kinkmap.plot.get_variable`), ``"boundary"`` (of
        :func:`kinkmap.boundary`) or ``"trajectory"`` (of :func:`kinkmap.trajectory`).
    dtype : numpy dtype
        float64, int8 for flags, bool for yes/no variables.
    symbol : str
        How a figure writes it (matplotlib mathtext allowed, e.g. ``r"$\\sigma_1$"``).
    text : str
        How plain text writes it (default: the name).
    description : str
        Words put before the symbol in an axis label ("initial curvature").
    title : str
        Title of a figure showing the variable (default: the long name).
    nan_reason : str or None
        Why a value is NaN (CF-style attribute ``nan_reason``).
    flags : Flags or None
        The flag table of an int8 flag variable.
    attrs : mapping
        Further attributes written with the variable.
    by_method : mapping
        Attribute overrides for one method (``{"ebm": {"nan_reason": ...}}``), e.g. the
        energy balance method's own reason for a NaN.
    """

    name: str
    long_name: str
    units: str = "1"
    kind: str = "output"
    dtype: type = np.float64
    symbol: str = ""
    text: str = ""
    description: str = ""
    title: str = ""
    nan_reason: str | None = None
    flags: Flags | None = None
    attrs: Mapping = dataclasses.field(default_factory=dict)
    by_method: Mapping = dataclasses.field(default_factory=dict)

    def cf_attrs(self, method: str | None = None) -> dict:
        """The attributes written with the variable, as computed by `method`."""
        out = {"long_name": self.long_name, "units": self.units, **self.attrs}
        if self.nan_reason is not None:
            out["nan_reason"] = self.nan_reason
        if self.flags is not None:
            out.update(self.flags.attrs())
        if method is not None:
            out.update(self.by_method.get(method, {}))
        return out


_NO_EBM_ORBIT = "regime is not oscillation (no trial orbit D cos(omega s))"


def _table(*variables: Variable) -> Mapping[str, Variable]:
    return MappingProxyType({v.name: v for v in variables})


class _WithParameters(Mapping):
    """Read-only Variables by name: a coordinate for every parameter that can be an axis
    (:data:`kinkmap.parameters.AXIS_PARAMETERS`, as the registry describes it; live, so a
    salt law defined later adds its own), then the `fixed` ones."""

    def __init__(self, fixed: Mapping[str, Variable]):
        self._fixed = fixed
        self._cache: tuple | None = None

    def _table(self) -> Mapping[str, Variable]:
        names = tuple(parameters.AXIS_PARAMETERS)
        if self._cache is None or self._cache[0] != names:
            table = {n: _coordinate(parameters.PARAMETERS[n]) for n in names}
            self._cache = (names, MappingProxyType({**table, **self._fixed}))
        return self._cache[1]

    def __getitem__(self, name) -> Variable:
        return self._table()[name]

    def __iter__(self):
        return iter(self._table())

    def __len__(self) -> int:
        return len(self._table())


def _coordinate(p: parameters.Parameter) -> Variable:
    return Variable(p.name, p.long_name, p.units, "coordinate", symbol=p.symbol, text=p.text,
                    description=p.description, attrs=p.attrs)


_FIXED_COORDINATES = _table(
    Variable("s", "arclength", "l", "coordinate", symbol="s", description="arclength"),
)

VARIABLES = _table(
    # -- outputs of every method (kinkmap.sweep, kinkmap.orbit)
    Variable("regime", "regime of the orbit from rest at D", dtype=np.int8,
             flags=REGIME_FLAGS, title="Kink phase diagram"),
    Variable("kink", "curvature reaches the kink limit r|kappa| = 1", dtype=np.bool_),
    Variable("omega", "angular frequency 2 pi / period of kappa(s)", "1/l",
             symbol=r"$\omega$", text="omega",
             title=r"Angular frequency $\omega = 2\pi/T$ of $\kappa(s)$, $T$ its period",
             nan_reason="regime is not oscillation (0 at a separatrix)"),
    Variable("period", "period of kappa(s)", "l", symbol="period",
             title=r"Period of $\kappa(s)$",
             nan_reason="regime is not oscillation (inf at a separatrix)"),
    Variable("s_kink", "arclength at which r|kappa| reaches 1", "l",
             symbol=r"$s_\mathrm{kink}$",
             title=r"Arclength $s_\mathrm{kink}$ at which $r|\kappa|$ reaches 1",
             nan_reason="regime is not kink (or the method gives none)",
             by_method={"ebm": {"nan_reason": "the energy balance method gives no kink "
                                              "arclength"}}),
    Variable("kappa_max", "largest signed curvature on the orbit", "1/l",
             symbol=r"$\kappa_\mathrm{max}$",
             title=r"Largest curvature $\kappa_\mathrm{max}$ on the orbit",
             nan_reason="regime is invalid or unresolved",
             by_method={"ebm": {"nan_reason": _NO_EBM_ORBIT}}),
    Variable("kappa_min", "smallest signed curvature on the orbit", "1/l",
             symbol=r"$\kappa_\mathrm{min}$",
             title=r"Smallest curvature $\kappa_\mathrm{min}$ on the orbit",
             nan_reason="regime is invalid or unresolved",
             by_method={"ebm": {"nan_reason": _NO_EBM_ORBIT}}),
    # -- outputs of one method
    Variable("rel_error", "estimated relative error of the exact quadrature",
             description="estimated relative error",
             title="Estimated relative error of the exact quadrature",
             nan_reason="regime is invalid"),
    Variable("ebm_status", "validity of the energy balance method's trial function",
             dtype=np.int8, flags=EBM_STATUS_FLAGS,
             title="Validity of the energy balance method's trial function"),
    Variable("rk4_status", "whether the RK4 regime lies within RK4's tolerance of a "
             "degeneracy (near_*: the regime may be wrong)", dtype=np.int8,
             flags=RK4_STATUS_FLAGS,
             title="RK4 regimes within its tolerance of a separatrix or the kink limit",
             attrs={"comment": "near_*: the exact classifier's relative energy gap to the "
                               "nearest separatrix or kink-limit turning point is below "
                               "max(rtol, 1e-12) (h = 0) or max(10 (h/r)^4, 1e-12) (fixed "
                               "step h); see docs/rk4.md"}),
    # -- a multi-method sweep's comparisons with the reference method
    Variable("omega_rel_error", "relative error of omega against the exact method",
             kind="comparison",
             symbol=r"$(\omega - \omega_\mathrm{exact})\,/\,\omega_\mathrm{exact}$",
             text="(omega - omega_exact) / omega_exact",
             title=r"Relative error of $\omega$ against the exact solution",
             nan_reason="either method gives no omega"),
    Variable("kink_mismatch", "kink flag differs from the exact method's", kind="comparison",
             dtype=np.bool_),
    # -- derived by kinkmap.plot.get_variable
    Variable("ebm_error", "EBM omega relative error |omega_ebm - omega_exact| / omega_exact",
             kind="derived",
             symbol=r"$|\omega_\mathrm{EBM} - \omega_\mathrm{exact}|\,/\,\omega_\mathrm{exact}$",
             text="|omega_EBM - omega_exact| / omega_exact",
             title=r"EBM error in $\omega$ against the exact solution",
             nan_reason="EBM or exact gives no omega (no zero-crossing oscillation)",
             attrs={"method": "ebm"}),
    Variable("r_kappa_max", "r kappa_max (1 = kink limit)", kind="derived",
             symbol=r"$r\,\kappa_\mathrm{max}$", text="r kappa_max",
             title=r"Largest $r\kappa$ on the orbit, 1 at the kink limit"),
    # -- kinkmap.boundary: exact unsuffixed, the EBM's prediction suffixed _ebm
    Variable("sigma1_critical", "critical sigma1 of the kink onset (kink iff sigma1 above)",
             "1/l^3", "boundary", symbol=r"$\sigma_1$", text="sigma1",
             description="critical interfacial factor", nan_reason="see reason",
             by_method={"ebm": {"long_name": "sigma1 where Eq. 11's omega^2 changes sign "
                                             "(EBM)", "nan_reason": "see reason_ebm"}}),
    Variable("eta_critical", "critical concentration of the kink onset (kink iff eta below it "
             "where sigma falls with eta, above it where sigma rises)",
             "mol/L", "boundary", symbol=r"$\eta$", text="eta",
             description="critical salt concentration", nan_reason="see reason",
             by_method={"ebm": {"long_name": "eta where Eq. 11's omega^2 changes sign (EBM)",
                                "nan_reason": "see reason_ebm"}}),
    Variable("eta_critical_stderr", "standard error of eta_critical from the salt model's "
             "calibration (implicit differentiation, first order)", "mol/L", "boundary",
             symbol=r"$\delta\eta$", text="stderr(eta)",
             description="standard error of the critical concentration",
             nan_reason="see reason; inf where sigma is flat in eta"),
    Variable("reason", "outcome of the exact search", kind="boundary", dtype=np.int8,
             flags=BOUNDARY_REASON_FLAGS,
             by_method={"ebm": {"long_name": "outcome of the EBM search"}}),
    # -- kinkmap.trajectory
    Variable("kappa", "curvature", "1/l", "trajectory", symbol=r"$\kappa$",
             description="curvature"),
    Variable("dkappa", "d kappa / d s", "1/l^2", "trajectory",
             symbol=r"$d\kappa/ds$"),
)

COORDINATES = _WithParameters(_FIXED_COORDINATES)
_ALL = _WithParameters({**_FIXED_COORDINATES, **VARIABLES})


def _method_names() -> tuple[str, ...]:
    from .solvers import METHODS          # the method registry imports this module

    return tuple(METHODS)


def split_name(var) -> tuple[str, str | None]:
    """A variable's base name and method: ``"omega_ebm"`` -> ``("omega", "ebm")``.

    Parameters
    ----------
    var : str
        A variable name, with or without a method suffix.

    Returns
    -------
    (str, str or None)
        The registered base name and the method, or ``(var, None)`` if `var` is itself
        registered or carries no suffix of a registered method on a registered base.

    Examples
    --------
    >>> split_name("kappa_max_rk4"), split_name("kappa_max"), split_name("reason_ebm")
    (('kappa_max', 'rk4'), ('kappa_max', None), ('reason', 'ebm'))
    """
    var = str(var)
    if var in _ALL:
        return var, None
    for m in _method_names():
        base = var[: -len(m) - 1]
        if var.endswith("_" + m) and base in _ALL:
            return base, m
    return var, None


def variable_name(base: str, method: str, single: bool) -> str:
    """The name of output `base` of `method`: `base` in a one-method map, else suffixed.

    Examples
    --------
    >>> variable_name("omega", "ebm", single=True), variable_name("omega", "ebm", False)
    ('omega', 'omega_ebm')
    """
    return base if single else f"{base}_{method}"


def get(name) -> Variable:
    """The registered :class:`Variable` of `name` (a method suffix is allowed).

    Raises
    ------
    ValueError
        If neither `name` nor its base is registered.
    """
    base, _ = split_name(name)
    try:
        return _ALL[base]
    except KeyError:
        from .checks import suggest

        raise ValueError(f"unknown variable {name!r}{suggest(name, _ALL)}; registered: "
                         f"{', '.join(_ALL)}") from None


def attrs_for(var, method: str | None = None) -> dict:
    """The attributes written with variable `var` (CF ``long_name``, ``units``, ...).

    Parameters
    ----------
    var : str
        A registered variable or coordinate, with or without a method suffix.
    method : str, optional
        The method that computed it when `var` has no suffix (a one-method map): picks the
        method's own ``nan_reason`` where it has one.

    Returns
    -------
    dict
        ``long_name``, ``units`` and, as they apply, ``description``, ``nan_reason``,
        ``flag_values`` (int8) and ``flag_meanings``; a suffixed name also gets
        ``method``.
    """
    base, suffix = split_name(var)
    attrs = get(base).cf_attrs(suffix or method)
    if suffix is not None:
        attrs["method"] = suffix
    return attrs


def dtype_of(var) -> np.dtype:
    """The dtype of variable `var` (float64 for names not registered)."""
    base, _ = split_name(var)
    return np.dtype(_ALL[base].dtype if base in _ALL else np.float64)


def flags_of(var) -> Flags | None:
    """The flag table of variable `var`, None if it is not a registered flag variable."""
    base, _ = split_name(var)
    return _ALL[base].flags if base in _ALL else None


def _tex_units(units: str) -> str:
    """``1/l^3`` -> ``1/l$^3$`` (mathtext exponents), leaving other text as is."""
    out = []
    for i, part in enumerate(units.split("^")):
        if i == 0:
            out.append(part)
            continue
        digits = len(part) - len(part.lstrip("-0123456789"))
        out.append(f"$^{{{part[:digits]}}}$" if digits > 1 else f"$^{part[:digits]}$")
        out.append(part[digits:])
    return "".join(out)


def _units_text(units: str | None, tex: bool) -> str:
    if units is None:
        return ""
    if units == "1":
        return " (dimensionless)"
    return f" ({_tex_units(units) if tex else units})"


def short_label(name, *, tex: bool = True) -> str:
    """How a figure (``tex=True``: mathtext) or plain text writes `name`: ``$\\sigma_1$``.

    Names that are not registered are returned as they are.
    """
    base, _ = split_name(name)
    v = _ALL.get(base)
    if v is None:
        return base
    if tex:
        return v.symbol or v.description or v.name
    return v.text or (v.symbol if v.symbol and "$" not in v.symbol else v.name)


def label(name, attrs: Mapping | None = None, *, tex: bool = True) -> str:
    """An axis or colour-bar label with units: ``"interfacial factor $\\sigma_1$ (1/l$^3$)"``.

    Parameters
    ----------
    name : str
        A coordinate or variable, with or without a method suffix.
    attrs : mapping, optional
        The variable's attributes, used for a name that is not registered (its ``units``).
    tex : bool, default True
        Matplotlib mathtext (Greek letters, exponents) for figures; plain text otherwise
        (``"interfacial factor sigma1 (1/l^3)"``).

    Returns
    -------
    str
        ``"<description> <symbol> (<units>)"``; "(dimensionless)" for units "1".
    """
    base, _ = split_name(name)
    v = _ALL.get(base)
    if v is None:
        units = dict(attrs or {}).get("units")
        return f"{base}{_units_text(units, tex)}"
    if v.symbol or not v.description:
        text = f"{v.description} {short_label(base, tex=tex)}".lstrip()
    else:
        text = v.description
    return f"{text}{_units_text(v.units, tex)}"


def title(name, attrs: Mapping | None = None) -> str:
    """The title of a figure showing `name` (its ``long_name`` if it has no title)."""
    base, _ = split_name(name)
    v = _ALL.get(base)
    if v is not None:
        return v.title or v.long_name
    return str(dict(attrs or {}).get("long_name", name))


def is_flag(da: xr.DataArray) -> bool:
    """Whether `da` holds CF flag codes (has ``flag_values`` and ``flag_meanings``)."""
    return "flag_values" in da.attrs and "flag_meanings" in da.attrs


def is_regime(da: xr.DataArray) -> bool:
    """Whether `da` holds regime codes (the flag table of :data:`REGIME_FLAGS`)."""
    return is_flag(da) and str(da.attrs["flag_meanings"]) == REGIME_FLAGS.meanings
