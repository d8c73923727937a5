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
