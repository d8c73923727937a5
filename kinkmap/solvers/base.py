"""The method contract: what every solver declares and gives, and what callers rely on.

Every method takes flat float64 parameter arrays and returns the same schema
(``regime`` codes plus float outputs), so sweeps, plots and benchmarks treat them
alike. Each :class:`Method` carries its own behaviour and knowledge: its options as data
(:class:`Option`: default, bounds or choices, help, CLI flag), its outputs and default
outputs, its one-point result and its trajectory, a cost hint for sizing checkpoint
chunks, how figures label and draw it, its own attributes of the variables it computes
(NaN reasons), how it records its options in a file's attributes (:meth:`Method.option_attrs`,
:meth:`Method.options_from_attrs`) and whether and how :func:`kinkmap.boundary` traces its
kink boundary (:class:`BoundaryTrace`); callers never branch on a method's name. The
methods themselves are in :mod:`.exact`, :mod:`.rk4` and :mod:`.ebm`, registered in
:mod:`.registry`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from .. import _codes, checks
from ..checks import KinkmapTypeError, suggest

__all__ = ["Option", "Method", "BoundaryTrace", "COMMON_OUTPUTS", "DEFAULT_OUTPUTS",
           "OPTION_PREFIX", "recorded_options", "option_table", "PARALLEL_MIN_POINTS",
           "use_threads", "batch_size", "tiny_J_invalid"]


COMMON_OUTPUTS = ("regime", "kink", "omega", "period", "s_kink", "kappa_max", "kappa_min")
"""Outputs every method gives (names of :data:`kinkmap.variables.VARIABLES`)."""
DEFAULT_OUTPUTS = ("regime", "kink", "omega", "s_kink", "kappa_max", "kappa_min")
"""What a sweep computes when no outputs are named (plus each method's own defaults)."""


@dataclass(frozen=True)
class Option:
    """One option of a method, declared as data: its default, what is allowed, its help.

    Attributes
    ----------
    name : str
        Keyword name (``sweep(..., s_max=...)``, ``orbit(..., s_max=...)``, TOML key).
    default : float or str
    help : str
        One line for ``--help`` and the docs (without the method's name).
    type : type
        ``float`` (a finite number within `bounds`) or ``str`` (one of `choices`).
    bounds : (float, float) or None
        Closed interval of allowed values of a float option.
    choices : tuple of str or None
        Allowed values of a str option.
    flag : str
        Its CLI flag (``"--s-max"``).
    units : str
        Units of a float option ("l" for lengths, "1" if dimensionless).
    """

    name: str
    default: Any
    help: str
    type: type = float
    bounds: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    flag: str = ""
    units: str = "1"

    def check(self, value, method: str = ""):
        """`value` converted to the option's type.

        Raises
        ------
        kinkmap.checks.KinkmapTypeError
            For a value of the wrong type: a str option takes a str, a float option a
            real number (not a str such as "1e-9", not a bool; the rule of
            :mod:`kinkmap.checks`).
        ValueError
            For a value outside the choices or the bounds, naming what is allowed.
        """
        who = f"{method} option {self.name}" if method else self.name
        if self.choices is not None:
            return checks.name(self.name, value, sorted(self.choices), label=who)
        lo, hi = self.bounds if self.bounds is not None else (-math.inf, math.inf)
        if not checks.is_real(value):
            raise KinkmapTypeError(f"{who} must be a real number in [{lo:g}, {hi:g}]; "
                                   f"{checks.got(self.name, value)}")
        try:
            x = float(value)
        except OverflowError:
            x = math.inf
        if not (math.isfinite(x) and lo <= x <= hi):
            raise ValueError(f"{who} must lie in [{lo:g}, {hi:g}], got "
                             f"{self.name}={checks.shown(value, 40)}")
        return x


def option_table(*options: Option) -> Mapping[str, Option]:
    """A method's :attr:`Method.options`: {name: Option}, read-only."""
    return MappingProxyType({o.name: o for o in options})


OPTION_PREFIX = "option_"
"""Attributes recording method options start with it: ``option_<method>_<key>`` in a map
(which may hold several methods), ``option_<key>`` in a trajectory (one method's)."""


def recorded_options(attrs: Mapping) -> dict:
    """Every method option recorded in `attrs`, by its attribute name without
    :data:`OPTION_PREFIX` (``{"ebm_variant": "consistent"}`` for a map), in the order of
    `attrs`."""
    return {str(k)[len(OPTION_PREFIX):]: v for k, v in attrs.items()
            if str(k).startswith(OPTION_PREFIX)}


@dataclass(frozen=True)
class BoundaryTrace:
    """How :func:`kinkmap.boundary` traces a method's kink boundary, and how figures draw it.

    The boundary kernel traces the exact classifier's boundary by bisection (the
    reference method's, unsuffixed ``sigma1_critical``) and, beside it, the energy balance
    method's, where Eq. 11's omega^2 changes sign (``sigma1_critical_ebm``).

    Attributes
    ----------
    label : str
        Its legend entry in a boundary figure.
    map_label : str
        Its legend entry where it is drawn over a map.
    style : mapping
        Matplotlib line style (color, linestyle, linewidth).
    marker : mapping
        Marker of a boundary drawn as points (``hollow``: an unfilled marker).
    option : str or None
        The method option the trace takes (:func:`kinkmap.boundary`'s ``ebm_variant``);
        None if it takes none.
    """

    label: str
    map_label: str
    style: Mapping
    marker: Mapping
    option: str | None = None


class Method:
    """A solver: its name, options, outputs, kernel call and single-point results.

    Subclasses declare :attr:`options` (a mapping of :class:`Option`) and implement
    :meth:`compute` and :meth:`trajectory`; everything that differs between methods
    lives in them, so callers never branch on a method's name.
    """

    name = ""
    description = ""
    options: Mapping[str, Option] = MappingProxyType({})
    extra_outputs: tuple = ()
    default_outputs: tuple = DEFAULT_OUTPUTS
    is_reference = False
    """Whether other methods are compared with this one (``omega_rel_error_<m>``)."""
    summary_fields: tuple = ()
    """:class:`OrbitResult` fields worth showing next to its regime (e.g. ``rel_error``)."""
    label = ""
    """How a figure's legend names the method."""
    style: Mapping = MappingProxyType({})
    """Matplotlib line style of its curves (color, linestyle, linewidth, alpha)."""
    variable_attrs: Mapping = MappingProxyType({})
    """Its own attributes of the variables it computes or traces, over the registry's
    (:func:`kinkmap.variables.attrs_for`): ``{variable: {attribute: value}}``, e.g. its own
    reason for a NaN (``nan_reason``)."""
    boundary: BoundaryTrace | None = None
    """How :func:`kinkmap.boundary` traces its kink boundary; None if it does not."""

    @property
    def traces_boundary(self) -> bool:
        """Whether :func:`kinkmap.boundary` traces this method's kink boundary."""
        return self.boundary is not None

    @property
    def boundary_option(self) -> Option | None:
        """The option its boundary trace takes (:attr:`BoundaryTrace.option`), if any."""
        if self.boundary is None or self.boundary.option is None:
            return None
        return self.options[self.boundary.option]

    def boundary_code(self, value) -> int:
        """The boundary kernel's code for `value` of :attr:`boundary_option` (already
        checked); 0 for a trace without an option."""
        return 0

    @property
    def defaults(self) -> dict:
        """{option name: default value}."""
        return {k: o.default for k, o in self.options.items()}

    @property
    def outputs(self):
        """Every output the method can give."""
        return COMMON_OUTPUTS + self.extra_outputs

    def check_options(self, options: Mapping) -> dict:
        """Merge ``options`` into the defaults, checking each.

        Raises
        ------
        kinkmap.checks.KinkmapTypeError
            For an option the method does not have (with the closest one), or a value of
            the wrong type.
        ValueError
            For a value outside the option's bounds or choices.
        """
        if not isinstance(options, Mapping):
            raise KinkmapTypeError(f"the options of method {self.name!r} must be a mapping "
                                   f"of option names to values, got {checks.shown(options)}")
        merged = self.defaults
        for key, value in options.items():
            if key not in self.options:
                valid = ", ".join(sorted(self.options)) or "none"
                raise KinkmapTypeError(f"unknown option {checks.shown(key, 40)} for method "
                                       f"{self.name!r}{suggest(key, self.options)}; valid "
                                       f"options: {valid}")
            merged[key] = self.options[key].check(value, self.name)
        self._check_together(merged)
        return merged

    def _check_together(self, options: dict) -> None:
        """Checks that involve several options (ValueError); none by default."""

    def option_attrs(self, options: Mapping, single: bool = False) -> dict:
        """The attributes recording checked `options`: ``option_<method>_<key>`` (a map,
        which may hold several methods' options), or ``option_<key>`` with `single` (a
        trajectory: one method's). Read back by :meth:`options_from_attrs`."""
        prefix = self._option_prefix(single)
        return {prefix + k: v for k, v in options.items()}

    def options_from_attrs(self, attrs: Mapping, single: bool = False) -> dict:
        """The options of this method that `attrs` record (:meth:`option_attrs`), by option
        name, in the order of :attr:`options`; options not recorded are left out."""
        prefix = self._option_prefix(single)
        return {k: attrs[prefix + k] for k in self.options if prefix + k in attrs}

    def _option_prefix(self, single: bool) -> str:
        return OPTION_PREFIX if single else f"{OPTION_PREFIX}{self.name}_"

    def cost_per_point(self, options: Mapping) -> float:
        """Work per grid point relative to the exact method's (1.0), for chunk sizing."""
        return 1.0

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        """Run the kernel on flat float64 arrays; returns a dict of output arrays.

        Parameters constant over the batch may be length-1 arrays. ``parallel=False``
        runs on the calling thread (dask workers own the cores).
        """
        raise NotImplementedError

    def compute_point(self, p, options: Mapping) -> dict:
        """Every output (:attr:`outputs`) at one validated point `p`
        (:class:`kinkmap.model.Params`) with checked `options`: ``{output: length-1 array}``."""
        arr = [np.array([v], dtype=float) for v in (p.D, p.sigma1, p.c, p.J, p.r)]
        return self.compute(*arr, outputs=self.outputs, options=options)

    def orbit_extras(self, res: Mapping) -> dict:
        """:class:`OrbitResult` fields beyond the common ones, from a one-point ``res``."""
        return {}

    def check_trajectory(self, options: Mapping, s_end: float) -> None:
        """Refuse (ValueError) a trajectory to arclength `s_end` beyond the method's work
        bound; none by default."""

    def trajectory(self, p, options: Mapping, s: np.ndarray, ref: "OrbitResult"):
        """kappa(s), kappa'(s), s_kink and the regime at validated parameters ``p``.

        ``ref`` is the exact method's orbit (its period and kink arclength). Returns
        ``(kappa, dkappa, s_kink, regime)``; NaN past a kink or where the method gives
        no curve.
        """
        raise NotImplementedError

    @staticmethod
    def _finish(regime, omega, s_kink, kmin, kmax, outputs, extra=None):
        res = {"regime": regime, "omega": omega, "s_kink": s_kink,
               "kappa_min": kmin, "kappa_max": kmax, **(extra or {})}
        out = {k: res[k] for k in outputs if k in res}
        if "kink" in outputs:
            out["kink"] = regime == _codes.KINK
        if "period" in outputs:
            with np.errstate(divide="ignore"):
                out["period"] = np.where(regime == _codes.SEPARATRIX, np.inf, 2.0 * np.pi / omega)
        return out


PARALLEL_MIN_POINTS = 512   # below this, starting the thread pool costs more than it saves


def use_threads(parallel, n):
    """Whether a batch of n points runs on the parallel kernel."""
    return parallel and n >= PARALLEL_MIN_POINTS


def batch_size(*arrays):
    """Points in a batch: parameters constant over it may be passed as length-1 arrays."""
    return max(a.size for a in arrays)


def tiny_J_invalid(D, J, r):
    """`D` with NaN where 0 < J r^3 < :data:`kinkmap.model.J_MIN`: such points lie outside
    the domain (a scalar J there is refused), and a NaN D makes every kernel mark them
    ``invalid``, with NaN outputs."""
    from ..model import J_MIN   # kinkmap.model loads the Numba kernels: at the first compute

    with np.errstate(over="ignore", under="ignore"):
        tiny = (J > 0.0) & (J * r * r * r < J_MIN)
    return np.where(tiny, np.nan, D) if np.any(tiny) else D

