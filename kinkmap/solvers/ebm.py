"""The energy balance method (seed Eq. 11): the trial orbit D cos(omega s) and its omega."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from .. import _codes
from .base import DEFAULT_OUTPUTS, BoundaryTrace, Method, Option, batch_size, option_table, \
    tiny_J_invalid, use_threads

__all__ = ["EBM"]

# each variant and the name of its code in the kernels (kinkmap._kernels._ebm, loaded at the
# first compute: the option table stays light for the registry and `kinkmap --help`)
_EBM_VARIANTS = {"consistent": "VARIANT_CONSISTENT", "published": "VARIANT_PUBLISHED"}
_NO_ORBIT = "regime is not oscillation (no trial orbit D cos(omega s))"


class EBM(Method):
    """Energy balance method, Eq. 11: the trial orbit D cos(omega s) and its omega."""

    name = "ebm"
    description = "energy balance method (Eq. 11)"
    options = option_table(
        Option("variant", "consistent", "Eq. 11 with the 1/r of Eq. 9's potential "
               "(consistent) or as printed in the seed (published)", type=str,
               choices=tuple(_EBM_VARIANTS), flag="--variant"))
    extra_outputs = ("ebm_status",)
    default_outputs = DEFAULT_OUTPUTS + ("ebm_status",)
    summary_fields = ("ebm_status",)
    label = "EBM (Eq. 11)"
    style = MappingProxyType({"color": "#2166ac", "linestyle": ":", "linewidth": 1.8})
    # it gives no kink arclength and no curvature range but that of its trial orbit; its
    # boundary is where omega^2 changes sign, and says why not in reason_ebm
    variable_attrs = MappingProxyType({
        "s_kink": {"nan_reason": "the energy balance method gives no kink arclength"},
        "kappa_max": {"nan_reason": _NO_ORBIT},
        "kappa_min": {"nan_reason": _NO_ORBIT},
        "sigma1_critical": {"long_name": "sigma1 where Eq. 11's omega^2 changes sign (EBM)",
                            "nan_reason": "see reason_ebm"},
        "eta_critical": {"long_name": "eta where Eq. 11's omega^2 changes sign (EBM)",
                         "nan_reason": "see reason_ebm"},
        "reason": {"long_name": "outcome of the EBM search"},
    })
    # the sigma1 where Eq. 11's omega^2 changes sign, beside the exact boundary
    # (kinkmap._kernels._boundary), for the variant given
    boundary = BoundaryTrace(
        label=r"EBM (Eq. 11: $\omega^2 = 0$)", map_label=r"kink boundary, EBM ($\omega^2 = 0$)",
        style=MappingProxyType({"color": "black", "linestyle": (0, (5, 3)), "linewidth": 1.5}),
        marker=MappingProxyType({"marker": "s", "hollow": True}), option="variant")

    @staticmethod
    def variant_code(variant: str) -> int:
        """The kernels' code of an (already checked) ``variant`` name."""
        from .._kernels import _ebm

        return getattr(_ebm, _EBM_VARIANTS[variant])

    def boundary_code(self, value) -> int:
        return self.variant_code(value)

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        from .._kernels import _ebm  # Numba: loaded at the first compute

        D = tiny_J_invalid(D, J, r)
        n = batch_size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega = np.empty(n)
        status = np.empty(n, np.int8)
        kernel = _ebm.ebm_batch if use_threads(parallel, n) else _ebm.ebm_batch_serial
        kernel(D, sigma1, c, J, r, self.variant_code(options["variant"]),
               "ebm_status" in outputs, regime, omega, status)
        nan = np.full(n, np.nan) if {"s_kink", "kappa_max", "kappa_min"} & set(outputs) else None
        kmax = kmin = None
        if {"kappa_max", "kappa_min"} & set(outputs):
            kmax = np.where(regime == _codes.OSCILLATION, np.abs(np.broadcast_to(D, n)), nan)
            kmin = -kmax
        return self._finish(regime, omega, nan, kmin, kmax, outputs, {"ebm_status": status})

    def orbit_extras(self, res):
        status = int(res["ebm_status"][0])
        return {"ebm_status": _codes.EBM_STATUS.names[status],
                "ebm_valid": status == _codes.EBM_VALID}

    def trajectory(self, p, options, s, ref):
        res = self.compute_point(p, options)
        regime = _codes.REGIME.names[int(res["regime"][0])]
        omega = float(res["omega"][0])
        kappa = np.full(s.size, np.nan)
        dkappa = np.full(s.size, np.nan)
        if regime == "oscillation":
            kappa = p.D * np.cos(omega * s)
            dkappa = -p.D * omega * np.sin(omega * s)
        return kappa, dkappa, math.nan, regime
