"""Numba kernels: plain floats and arrays in, preallocated arrays out; no xarray, no I/O.

Layers, each module importing only those above it:

* ``_model``: f and F of Eq. 9 in digit-keeping forms, their array versions, ``JIT``;
* ``_quadrature``: Gauss-Legendre tables;
* ``_batch``: blocks of points, their scattering over threads, and the factory that makes
  every method's parallel and serial drivers from its block kernel;
* ``_classify``: the model's domain, the critical points of F, root-finding and the regime
  of an orbit from F alone;
* ``_exact``, ``_rk4``, ``_ebm``: the methods (a per-point kernel, a block kernel, the
  drivers; ``_exact`` and ``_rk4`` also the trajectory helpers);
* ``_boundary``: the kink boundary in sigma1 by bisection on the classifier;
* ``_centerline``: the rod's centreline from kappa and tau (Frenet-Serret on SE(3)).
"""

from __future__ import annotations

import importlib
import pkgutil

__all__ = ["cache_is_warm", "kernels_compiled"]


def _cached_dispatchers():
    """(name, dispatcher, cache file) of every cached kernel of this package."""
    from numba.core.registry import CPUDispatcher

    for info in pkgutil.iter_modules(__path__):
        module = importlib.import_module(f"{__name__}.{info.name}")
        for name, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj._cache is not None:
                cache_file = getattr(obj._cache, "_cache_file", None)
                if cache_file is not None:  # None: a NullCache, not cached at all
                    yield name, obj, cache_file


def cache_is_warm() -> bool:
    """Whether the kernels will load from Numba's on-disk cache rather than compile.

    False when no method driver (a ``*_batch`` entry point) has a cache entry yet (the
    first run on a machine) or when any cached kernel's entry is stale (Numba discards
    an index whose source file's time stamp or size changed, i.e. after an edit); such a
    run compiles for up to a minute. A driver never called before (a serial one, rk4's)
    still compiles at its first call: :func:`kernels_compiled` tells afterwards. If
    Numba's cache internals cannot be read, the answer is False, so that a caller warns
    rather than stays silent.

    Returns
    -------
    bool
    """
    import os

    try:
        drivers = 0
        for name, _, cache_file in _cached_dispatchers():
            if not os.path.exists(cache_file._index_path):
                continue
            if not cache_file._load_index():
                return False  # stale: its module was edited
            drivers += name.endswith(("_batch", "_batch_serial"))
    except Exception:  # noqa: BLE001 - a private API: any failure means "don't know"
        return False
    return drivers > 0


def kernels_compiled() -> int:
    """How many cached kernels this process compiled instead of loading (0 if unknown).

    Returns
    -------
    int
    """
    try:
        return sum(1 for _, obj, _ in _cached_dispatchers() if obj.stats.cache_misses)
    except Exception:  # noqa: BLE001 - a private API
        return 0
