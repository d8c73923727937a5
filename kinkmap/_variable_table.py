"""The variable records: what every coordinate and output of kinkmap *is*.

One :class:`Variable` record per name says its dtype, its CF attributes (``long_name``,
``units``, ``nan_reason``, flag tables), how a figure labels it and what a figure showing
it is titled. :mod:`kinkmap.variables` is their public face: it adds the
``<output>_<method>`` naming and each method's own attributes, which need the method
registry; the records are below the methods, whose trajectories read them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from . import _codes, parameters

__all__ = ["Flags", "Variable", "VARIABLES", "COORDINATES", "RECORDS", "REGIME_FLAGS",
           "EBM_STATUS_FLAGS", "RK4_STATUS_FLAGS", "BOUNDARY_REASON_FLAGS", "LENGTH_UNIT_NOTE"]

LENGTH_UNIT_NOTE = ("units: lengths are in the scene's length unit l (the seed's r = 1; in "
                    "metres the physical scene's physical_length_unit_m, else the salt "
                    "model's salt_length_unit, where the map has one). A variable's "
                    "scene_units give its unit in l (1/l for a curvature); its units are "
                    "the same in UDUNITS, in metres where the map fixes l, else 1 (a pure "
                    "number in l). In memory kinkmap writes the unit in l as units. "
                    "Concentrations are in mol/L (L the litre).")


Flags = _codes.CodeTable
"""A CF flag table: int8 codes 0..n-1, their names and meanings (``flag_values``,
``flag_meanings``)."""

REGIME_FLAGS = _codes.REGIME
EBM_STATUS_FLAGS = _codes.EBM_STATUS
RK4_STATUS_FLAGS = _codes.RK4_STATUS
BOUNDARY_REASON_FLAGS = _codes.BOUNDARY_REASON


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
        Units in the scene's length unit ``l`` (UDUNITS syntax otherwise; "1" where
        dimensionless); a file spells them in UDUNITS (:mod:`kinkmap.io.cf`).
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
        Further attributes written with the variable (a method's own, e.g. its reason for
        a NaN, are the method's: :attr:`kinkmap.solvers.Method.variable_attrs`).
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

    def cf_attrs(self) -> dict:
        """The attributes written with the variable (before any method's own)."""
        out = {"long_name": self.long_name, "units": self.units, **self.attrs}
        if self.nan_reason is not None:
            out["nan_reason"] = self.nan_reason
        if self.flags is not None:
            out.update(self.flags.attrs())
        return out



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
             nan_reason="regime is not kink (or the method gives none)"),
    Variable("kappa_max", "largest signed curvature on the orbit", "1/l",
             symbol=r"$\kappa_\mathrm{max}$",
             title=r"Largest curvature $\kappa_\mathrm{max}$ on the orbit",
             nan_reason="regime is invalid or unresolved"),
    Variable("kappa_min", "smallest signed curvature on the orbit", "1/l",
             symbol=r"$\kappa_\mathrm{min}$",
             title=r"Smallest curvature $\kappa_\mathrm{min}$ on the orbit",
             nan_reason="regime is invalid or unresolved"),
    # -- outputs of one method
    Variable("rel_error", "estimated relative error of the exact quadrature",
             description="estimated relative error",
             title="Estimated relative error of the exact quadrature",
             nan_reason="regime is invalid"),
    Variable("ebm_status", "validity of the energy balance method's trial function",
             dtype=np.int8, flags=EBM_STATUS_FLAGS, attrs={"standard_name": "status_flag"},
             title="Validity of the energy balance method's trial function"),
    Variable("rk4_status", "whether the RK4 regime lies within RK4's tolerance of a "
             "degeneracy (near_*: the regime may be wrong)", dtype=np.int8,
             flags=RK4_STATUS_FLAGS,
             title="RK4 regimes within its tolerance of a separatrix or the kink limit",
             attrs={"standard_name": "status_flag",
                    "comment": "near_*: the exact classifier's relative energy gap to the "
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
             description="critical interfacial factor", nan_reason="see reason"),
    Variable("eta_critical", "critical concentration of the kink onset (kink iff eta below it "
             "where sigma falls with eta, above it where sigma rises)",
             "mol/L", "boundary", symbol=r"$\eta$", text="eta",
             description="critical salt concentration", nan_reason="see reason"),
    Variable("eta_critical_stderr", "standard error of eta_critical from the salt model's "
             "calibration (implicit differentiation, first order)", "mol/L", "boundary",
             symbol=r"$\delta\eta$", text="stderr(eta)",
             description="standard error of the critical concentration",
             nan_reason="see reason; inf where sigma is flat in eta"),
    Variable("reason", "outcome of the exact search", kind="boundary", dtype=np.int8,
             flags=BOUNDARY_REASON_FLAGS, attrs={"standard_name": "status_flag"}),
    # -- kinkmap.trajectory
    Variable("kappa", "curvature", "1/l", "trajectory", symbol=r"$\kappa$",
             description="curvature"),
    Variable("dkappa", "d kappa / d s", "1/l^2", "trajectory",
             symbol=r"$d\kappa/ds$"),
)

COORDINATES = _WithParameters(_FIXED_COORDINATES)
RECORDS = _WithParameters({**_FIXED_COORDINATES, **VARIABLES})
"""Every coordinate and variable by name."""
