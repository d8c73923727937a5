"""A boundary's plan: the checked arguments of :func:`kinkmap.boundary`, built once.

:class:`BoundaryPlan` holds what the user asked for (D, c, J, r, the salt law and its
swept parameters, the searched ranges, the tolerance, the EBM's option) and what the
boundary is traced along (:mod:`kinkmap.boundary_along`). It is what travels: the
estimate (:func:`kinkmap.boundary_estimate.estimate_boundary` and its pilot in
:mod:`kinkmap.budget`) reads its sizes, ``kinkmap boundary`` builds it once and both
estimates and traces it, :func:`kinkmap.boundary.run_boundary` wraps its trace in a
Dataset.

Its arguments are checked in two steps, so that nothing of the result's size is made
before the estimate fits: building it checks every argument but the axes' values;
:meth:`BoundaryPlan.made` makes the axes (once) and checks each of their values.
"""

from __future__ import annotations

import copy
import inspect
import itertools
import math
from dataclasses import dataclass

import numpy as np

from . import checks
from .boundary_along import ALONG, Searched, parameter_values
from .checks import KinkmapTypeError
from .grids import axis_values
from .model import validate_model
from .parameters import SALT_PARAMETERS
from .salt import SaltLaw
from .solvers import boundary_tracer
from .units import PhysicalScene

__all__ = ["BoundaryPlan"]


def _parameters() -> list[str]:
    """:func:`kinkmap.boundary`'s named parameters: the plan's, and ``progress`` (how it
    runs)."""
    plan = inspect.signature(BoundaryPlan.__init__).parameters
    return [p for p in plan if p not in ("self", "salt_parameters")] + ["progress"]


@dataclass(frozen=True)
class Made:
    """A plan's axes, made and checked (:meth:`BoundaryPlan.made`).

    Attributes
    ----------
    d_axis : float or 1-D array
        D as given (checked); ``d_arr`` it as a contiguous 1-D float64 array.
    model_values : dict
        c, J, r: each a float or a 1-D array.
    salt : SaltLaw or None
        The salt law with the scalar salt parameters applied (along eta).
    salt_values : dict
        The salt parameters: floats or 1-D arrays.
    salt_dims, outer : list of str
        The swept salt parameters (in DIM_ORDER); every swept parameter besides D
        (r, J, c, then the salt's), the result's outer dimensions.
    outer_values : dict
        Every parameter besides D.
    outer_shape : tuple of int
    window : tuple or None
        The searched sigma1 interval, if the same at every point (along sigma1).
    """

    d_axis: object
    d_arr: np.ndarray
    model_values: dict
    salt: object
    salt_values: dict
    salt_dims: list
    outer: list
    outer_values: dict
    outer_shape: tuple
    window: object


class BoundaryPlan:
    """A checked kink boundary: :func:`kinkmap.boundary`'s arguments but ``progress``.

    Parameters
    ----------
    D, along, c, J, r, salt, sigma1_range, eta_range, rtol, ebm_variant, physical,
    **salt_parameters
        As for :func:`kinkmap.boundary` (axes may be :class:`kinkmap.grids.LazyAxis`;
        nothing of their size is made until :meth:`made`).

    Attributes
    ----------
    D : float, array or LazyAxis
        The initial curvatures, as given.
    given : dict
        c, J, r (r resolved: by the physical scene, else 1) and the salt parameters, as
        given: the axes the estimate counts.
    along : AlongSigma1 or AlongEta
        What the boundary is traced along.
    salt : SaltLaw or None
        The salt law (along eta: ``SaltModel()`` unless given, or the scene's).
    sigma1_range, eta_range : tuple or None
        The searched ranges, as given (checked when made).
    rtol : float
    ebm_variant : str
        The EBM's boundary option (default filled in); ``code`` its kernel code.
    physical : PhysicalScene or None

    Raises
    ------
    kinkmap.checks.KinkmapTypeError, ValueError
        As :func:`kinkmap.boundary`, for every argument but the axes' values (those from
        :meth:`made`).

    Examples
    --------
    >>> plan = BoundaryPlan([0.3, 0.6], c=[0.0, 0.01])
    >>> plan.along.name, plan.made().outer, plan.made().outer_shape
    ('sigma1', ['c'], (2,))
    """

    @checks.checked
    def __init__(self, D, *, along="sigma1", c=0.0, J=0.0, r=None, salt=None,
                 sigma1_range=(-1e4, 1e4), eta_range=None, rtol=1e-12, ebm_variant=None,
                 physical=None, **salt_parameters):
        checks.keywords("boundary", salt_parameters, _parameters(), SALT_PARAMETERS,
                        options_text="with along='eta', the salt model's parameters "
                                     f"({', '.join(SALT_PARAMETERS)})")
        checks.name("along", along, tuple(ALONG))
        if salt is not None and not isinstance(salt, SaltLaw):
            raise KinkmapTypeError("salt must be a kinkmap salt model (a SaltLaw: SaltModel, "
                                   f"LinearSalt, TableSalt, SeawaterSalt); {checks.got('salt', salt)}")
        self.along = ALONG[along](sigma1_range=sigma1_range, eta_range=eta_range)
        ebm = boundary_tracer()
        variant = ebm.boundary_option
        if ebm_variant is None:
            ebm_variant = variant.default
        checks.name("ebm_variant", ebm_variant, sorted(variant.choices))
        self.ebm_variant = ebm_variant
        self.code = ebm.boundary_code(ebm_variant)
        rtol = checks.real("rtol", rtol, finite=False)
        if not 1e-15 <= rtol <= 1e-2:
            raise ValueError(f"rtol must lie in [1e-15, 1e-2], got rtol={rtol!r}")
        self.rtol = rtol
        PhysicalScene.check_type(physical)
        if physical is not None:
            r, salt = physical.resolve(r, salt, need_salt=self.along.needs_salt)
        self.physical = physical
        self.salt = self.along.default_salt(salt)
        self.D = D
        self.given = {"c": c, "J": J, "r": 1.0 if r is None else r, **salt_parameters}
        self.sigma1_range, self.eta_range = sigma1_range, eta_range
        self._made = None

    @classmethod
    def of(cls, D, keywords) -> "BoundaryPlan":
        """`D` if it is a plan (then `keywords` must be empty), else the plan of
        ``boundary(D, **keywords)``."""
        if isinstance(D, cls):
            if keywords:
                raise KinkmapTypeError("give a BoundaryPlan or boundary's keywords, not both; "
                                       f"got {', '.join(keywords)}")
            return D
        return cls(D, **keywords)

    def at(self, D=None, **values) -> "BoundaryPlan":
        """This plan at other D values and other values of its parameters (numbers or
        1-D arrays, e.g. points of its own axes, for the pilot); nothing checked again
        but what :meth:`made` checks."""
        unknown = [k for k in values if k not in self.given]
        if unknown:
            raise KeyError(f"the plan has no parameter {unknown[0]!r}")
        plan = copy.copy(self)
        plan.D = self.D if D is None else D
        plan.given = {**self.given, **values}
        plan._made = None
        return plan

    def made(self) -> Made:
        """The axes made and every value of them checked (once; after the estimate fits).

        Raises
        ------
        kinkmap.checks.KinkmapTypeError, ValueError
            For a value outside the model's domain, a salt parameter the law does not
            have (or one along sigma1), an invalid searched range.
        """
        if self._made is not None:
            return self._made
        given = self.given
        model_values = {k: parameter_values(k, given[k]) for k in ("c", "J", "r")}
        for k, v in model_values.items():
            for x in np.atleast_1d(v):
                validate_model(0.0, **{"c": 0.0, "J": 0.0, "r": 1.0, k: float(x)})
        # J's lower bound scales with r (J r^3 >= 1e-50): its worst pair, the least J > 0
        # with the least r
        positive_j = [float(x) for x in np.atleast_1d(model_values["J"]) if x > 0]
        if positive_j:
            validate_model(0.0, J=min(positive_j), r=float(np.min(model_values["r"])))
        d_axis = axis_values("D", self.D)
        d_arr = np.ascontiguousarray(np.atleast_1d(np.asarray(d_axis, dtype=float)))
        salt_parameters = {k: v for k, v in given.items() if k not in model_values}
        salt, salt_values, salt_dims, window = self.along.made(self.salt, salt_parameters,
                                                               _parameters())
        outer = [d for d in ("r", "J", "c") if np.ndim(model_values[d])] + salt_dims
        outer_values = {**model_values, **salt_values}
        self._made = Made(d_axis=d_axis, d_arr=d_arr, model_values=model_values, salt=salt,
                          salt_values=salt_values, salt_dims=salt_dims, outer=outer,
                          outer_values=outer_values,
                          outer_shape=tuple(np.size(outer_values[d]) for d in outer),
                          window=window)
        return self._made

    @property
    def dims(self) -> tuple:
        """The result's dimensions: the swept parameters, then D if it is an axis."""
        m = self.made()
        return tuple(m.outer) + (("D",) if np.ndim(m.d_axis) else ())

    def trace(self, progress=None) -> tuple[dict, Searched]:
        """Trace the boundary at every point of the axes.

        Parameters
        ----------
        progress : callable, optional
            As for :func:`kinkmap.boundary` (checked by the caller).

        Returns
        -------
        (dict, Searched)
            ``{variable: array of shape outer_shape + (D values,)}`` in the result's
            order, and what the search covered.
        """
        m = self.made()
        n = m.d_arr.size
        out = {k: np.empty(m.outer_shape + (n,), np.int8 if k.startswith("reason") else float)
               for k in self.along.names}
        searched = Searched()
        total = n * math.prod(m.outer_shape)          # exact: an int64 product wraps
        for count, idx in enumerate(itertools.product(*[range(k) for k in m.outer_shape])):
            def report(k, what="sigma1", base=count * n):
                if progress is not None:
                    progress(base + k, total, what)

            point = {d: float(m.outer_values[d][i]) for d, i in zip(m.outer, idx)}
            p = {k: point.get(k, m.model_values[k]) for k in ("c", "J", "r")}
            model = m.salt.with_parameters(**{k: point[k] for k in m.salt_dims}) \
                if m.salt_dims else m.salt
            row = self.along.trace(m.d_arr, p, model, m.window, self.rtol, self.code,
                                   searched, report)
            for k, v in row.items():
                if k not in out:            # a variable only some laws give: NaN elsewhere
                    out[k] = np.full(m.outer_shape + (n,), np.nan)
                out[k][idx] = v
        return out, searched

    def attrs(self, searched: Searched) -> dict:
        """The result's global attributes (after the file format's): what was traced
        and searched, the salt's and the physical scene's."""
        m = self.made()
        attrs = {"along": self.along.name,
                 **{k: v for k, v in m.model_values.items() if np.ndim(v) == 0},
                 "rtol": self.rtol, "ebm_variant": self.ebm_variant,
                 "search_sigma1_low": searched.s_lo, "search_sigma1_high": searched.s_hi}
        attrs.update(self.along.attrs(m.salt, m.salt_dims, searched))
        if self.physical is not None:
            attrs.update(self.physical.attrs())
        return attrs
