"""The exact method: energy quadrature of Eq. 9, the reference the others are compared with."""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from .base import BoundaryTrace, Method, Option, batch_size, option_table, tiny_J_invalid, \
    use_threads

__all__ = ["Exact"]


class Exact(Method):
    """Energy quadrature (reference): the period and kink arclength as integrals of Eq. 9."""

    name = "exact"
    description = "energy quadrature (reference)"
    options = option_table(
        Option("rtol", 1e-12, "target relative error of the quadratures",
               bounds=(1e-15, 1e-2), flag="--rtol"))
    extra_outputs = ("rel_error",)
    is_reference = True
    summary_fields = ("rel_error",)
    label = "exact (energy quadrature)"
    style = MappingProxyType({"color": "black", "linestyle": "-", "linewidth": 2.6,
                              "alpha": 0.45})
    # the exact classifier's boundary, by bisection in sigma1 (kinkmap._kernels._boundary)
    boundary = BoundaryTrace(
        label="exact (traced)", map_label="kink boundary, exact (traced)",
        style=MappingProxyType({"color": "black", "linestyle": "-", "linewidth": 1.8}),
        marker=MappingProxyType({"marker": "o"}))

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        from .._kernels import _exact  # Numba: loaded at the first compute

        D = tiny_J_invalid(D, J, r)
        n = batch_size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax, err = (np.empty(n) for _ in range(5))
        want_period = bool({"omega", "period"} & set(outputs))
        want_skink = "s_kink" in outputs
        kernel = _exact.exact_batch if use_threads(parallel, n) else _exact.exact_batch_serial
        kernel(D, sigma1, c, J, r, options["rtol"], want_period, want_skink,
               regime, omega, s_kink, kmin, kmax, err)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs, {"rel_error": err})

    def orbit_extras(self, res):
        return {"rel_error": float(res["rel_error"][0])}

    def trajectory(self, p, options, s, ref):
        from .. import _trajectory  # the kernels (Numba): loaded at the first use

        kappa, dkappa, s_kink = _trajectory.exact_trajectory(p, ref, s)
        return kappa, dkappa, s_kink, ref.regime
