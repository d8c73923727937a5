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

__all__ = ["cache_is_warm"]


def cache_is_warm() -> bool:
    """Whether the kernels load from Numba's on-disk cache instead of compiling.

    True when every method's drivers (the ``*_batch`` entry points) have a cache entry
    and no cached kernel's entry is stale (Numba discards an index whose source file's
    time stamp or size changed, i.e. after an edit). The first run on a machine, or
    after an edit of a kernel's module, compiles for up to a minute. A kernel that was
    never compiled and is not a driver (used only by some calls) does not count. If
    Numba's cache internals cannot be read, the answer is False, so that a caller warns
    rather than stays silent.

    Returns
    -------
    bool
    """
    import os

    try:
        from numba.core.registry import CPUDispatcher

        for info in pkgutil.iter_modules(__path__):
            module = importlib.import_module(f"{__name__}.{info.name}")
            for name, obj in vars(module).items():
                if not isinstance(obj, CPUDispatcher) or obj._cache is None:
                    continue
                cache_file = getattr(obj._cache, "_cache_file", None)
                if cache_file is None:  # a NullCache: not cached at all
                    continue
                driver = name.endswith(("_batch", "_batch_serial"))
                on_disk = os.path.exists(cache_file._index_path)
                if (driver or on_disk) and not cache_file._load_index():
                    return False
    except Exception:  # noqa: BLE001 - a private API: any failure means "don't know"
        return False
    return True
