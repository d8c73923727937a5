"""The method registry: :data:`METHODS` by name, the methods by role, and their kernels' cache."""

from __future__ import annotations

from .. import checks
from .._kernels import cache_is_warm
from .._kernels import kernels_compiled as _count_compiled
from ..checks import KinkmapTypeError, suggest
from .base import Method
from .ebm import EBM
from .exact import Exact
from .rk4 import RK4

__all__ = ["METHODS", "get_method", "reference_method", "boundary_tracer", "kernels_cached",
           "kernels_compiled"]

METHODS = {m.name: m for m in (Exact(), RK4(), EBM())}


def reference_method() -> Method:
    """The method the others are compared with (the exact quadrature)."""
    return next(m for m in METHODS.values() if m.is_reference)


def boundary_tracer() -> Method:
    """The method whose kink boundary :func:`kinkmap.boundary` traces beside the reference
    method's (the EBM: where Eq. 11's omega^2 changes sign; its ``*_ebm`` variables), and
    whose :attr:`~kinkmap.solvers.Method.boundary_option` it takes (``ebm_variant``)."""
    return next(m for m in METHODS.values() if m.traces_boundary and not m.is_reference)


def get_method(name) -> Method:
    """The registered method called ``name``.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        If `name` is not a str.
    ValueError
        If no method has that name (listing the valid names, with a suggestion).
    """
    if not isinstance(name, str):
        raise KinkmapTypeError(f"method must be one of {', '.join(METHODS)} (a str); "
                               f"{checks.got('method', name)}")
    try:
        return METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}{suggest(name, METHODS)}; "
                         f"valid methods: {', '.join(METHODS)}") from None


def kernels_cached() -> bool:
    """Whether the methods' Numba kernels load from the on-disk cache (True) or must be
    compiled first (False: the first run on a machine, or after an edit of a kernel's
    module; up to a minute). The CLI says so only when it is False."""
    return cache_is_warm()


def kernels_compiled() -> int:
    """How many Numba kernels this process has compiled rather than loaded from the
    cache (a kernel's first use on this machine); the CLI reports them after a run."""
    return _count_compiled()
