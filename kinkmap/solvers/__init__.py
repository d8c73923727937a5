"""The solvers: the method contract, the three methods, their registry and the single-point API.

* :mod:`.base`: :class:`Method` (what a method declares and gives, everything that
  differs between methods), :class:`Option`, :class:`BoundaryTrace`, the option-attribute
  codec (:meth:`Method.option_attrs`, :meth:`Method.options_from_attrs`,
  :func:`recorded_options`);
* :mod:`.exact`, :mod:`.rk4`, :mod:`.ebm`: one method each;
* :mod:`.registry`: :data:`METHODS` by name, :func:`get_method`, the methods by role
  (:func:`reference_method`, :func:`boundary_tracer`), the kernels' cache state;
* :mod:`.point`: :func:`orbit` and :func:`trajectory`, one parameter point by one method.
"""

from .base import (COMMON_OUTPUTS, DEFAULT_OUTPUTS, OPTION_PREFIX, PARALLEL_MIN_POINTS,
                   BoundaryTrace, Method, Option, recorded_options)
from .ebm import EBM
from .exact import Exact
from .point import (MAX_TRAJECTORY_POINTS, PHASE_DIGITS, OrbitResult, PhaseLossWarning,
                    check_keywords, orbit, trajectory)
from .registry import (METHODS, boundary_tracer, get_method, kernels_cached, kernels_compiled,
                       reference_method)
from .rk4 import RK4

__all__ = ["METHODS", "Method", "Option", "OrbitResult", "orbit", "trajectory", "get_method",
           "COMMON_OUTPUTS", "DEFAULT_OUTPUTS", "PhaseLossWarning", "kernels_cached",
           "kernels_compiled", "reference_method", "boundary_tracer", "BoundaryTrace",
           "OPTION_PREFIX", "recorded_options", "check_keywords", "Exact", "RK4", "EBM",
           "MAX_TRAJECTORY_POINTS", "PHASE_DIGITS", "PARALLEL_MIN_POINTS"]
