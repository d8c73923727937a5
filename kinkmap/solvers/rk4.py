"""RK4: classical Runge-Kutta on Eq. 9, error-controlled or with the seed's fixed step."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np

from .. import _codes
from .base import DEFAULT_OUTPUTS, Method, Option, batch_size, option_table, tiny_J_invalid, \
    use_threads

__all__ = ["RK4"]


_RK4_MAX_STEPS = 1e9        # s_max / h per point at most (a bound on the work)
# 2**20 exact points take about as long as 2**18 fixed-step rk4 points at h = 0.05 (s_max/h =
# 40 000); the fixed mode's work grows in proportion to its steps.
_RK4_COST_AT_H = 4.0
_RK4_H_REF = 0.05
# The controlled mode at rtol 1e-9 takes about 5x exact's time per point on the benchmark
# grid (benchmarks/rk4_study.py); its steps grow as rtol^(-1/5).
_RK4_COST_AT_RTOL = 5.0
_RK4_RTOL_REF = 1e-9
_RK4_H_MIN = 1e-6
# rk4_status: a regime is near a degeneracy where the classifier's relative energy gap to it
# (kinkmap._kernels._margin) is below RK4's tolerance, rtol (h = 0) or 10 (h/r)^4 (fixed
# step: RK4's energy error per unit time ~ h^4 in the scale-free step h/r), never below
# 1e-12 (rounding accumulated over the steps). On points 1e-2 .. 1e-12 from kink
# boundaries and separatrices every wrong regime had a gap below rtol/100 (h = 0) or
# (h/r)^4/5 (h = 0.2 .. 0.002); docs/rk4.md.
_RK4_TOL_FIXED = 10.0
_RK4_TOL_FLOOR = 1e-12


class RK4(Method):
    """Classical Runge-Kutta on Eq. 9, followed until it kinks or closes.

    Two modes. ``h > 0``: the seed's fixed step h in arclength on (kappa, kappa'). ``h = 0``
    (default): steps controlled by step doubling to the relative tolerance ``rtol``, in the
    variables r kappa = sin(theta), sqrt(1 - r^2 kappa^2) = cos(theta) and the Sundman time
    ds = cos(theta) dtau, in which the traction's square-root cusp at the kink limit is
    smooth (see ``kinkmap._kernels._rk4``).

    Output ``rk4_status`` (default) flags the points whose regime lies within RK4's
    tolerance of a degeneracy, where it may be wrong (:meth:`status`, docs/rk4.md).
    """

    name = "rk4"
    description = "Runge-Kutta: error-controlled (rtol), or fixed step h"
    options = option_table(
        Option("h", 0.0, "fixed step in arclength (the seed's method); 0: steps "
               "controlled to rtol", bounds=(0.0, 10.0), flag="--h", units="l"),
        Option("rtol", 1e-9, "relative tolerance per step of the controlled mode (h = 0); "
               "ignored with a fixed step", bounds=(1e-14, 1e-2), flag="--rtol"),
        # the orbit is followed until it kinks, closes or has run this far
        Option("s_max", 2000.0, "arclength budget per point", bounds=(1e-6, 1e8),
               flag="--s-max", units="l"))
    extra_outputs = ("rk4_status",)
    default_outputs = DEFAULT_OUTPUTS + ("rk4_status",)
    summary_fields = ("rk4_status",)
    label = "RK4"
    style = MappingProxyType({"color": "#d6604d", "linestyle": "--", "linewidth": 1.3})

    @staticmethod
    def fixed_step(options) -> bool:
        """Whether (checked) ``options`` select the fixed-step mode (h > 0)."""
        return options["h"] > 0.0

    def check_options(self, options):
        """As :meth:`Method.check_options`; with a fixed step (h > 0) ``rtol`` is dropped
        from the result (it does not apply), so the options are the seed mode's own."""
        merged = super().check_options(options)
        if self.fixed_step(merged):
            del merged["rtol"]
        return merged

    def _check_together(self, options):
        h = options["h"]
        if 0.0 < h < _RK4_H_MIN:
            raise ValueError(f"rk4 option h must be 0 (controlled steps) or lie in "
                             f"[{_RK4_H_MIN:g}, 10], got h={h!r}")
        if self.fixed_step(options):
            steps = options["s_max"] / h
            if steps > _RK4_MAX_STEPS:
                raise ValueError(f"rk4: s_max/h = {steps:.3g} steps per point exceeds the "
                                 "bound 1e9; raise h or lower s_max")

    def check_trajectory(self, options, s_end):
        if self.fixed_step(options) and s_end / options["h"] > _RK4_MAX_STEPS:
            raise ValueError(f"rk4: a trajectory to s = {s_end:.6g} with the fixed step "
                             f"h = {options['h']:g} takes {s_end / options['h']:.3g} steps, "
                             "beyond the bound 1e9; sample a shorter arclength, raise h, or "
                             "use the controlled mode (h = 0)")

    def cost_per_point(self, options):
        if self.fixed_step(options):
            steps = max(options["s_max"] / options["h"], 1.0)
            return _RK4_COST_AT_H * steps / (self.options["s_max"].default / _RK4_H_REF)
        return _RK4_COST_AT_RTOL * (options["rtol"] / _RK4_RTOL_REF) ** -0.2

    def compute(self, D, sigma1, c, J, r, outputs, options, parallel=True):
        from .._kernels import _rk4  # Numba: loaded at the first compute

        D = tiny_J_invalid(D, J, r)
        n = batch_size(D, sigma1, c, J, r)
        regime = np.empty(n, np.int8)
        omega, s_kink, kmin, kmax = (np.empty(n) for _ in range(4))
        threads = use_threads(parallel, n)
        if self.fixed_step(options):
            kernel = _rk4.rk4_batch if threads else _rk4.rk4_batch_serial
            kernel(D, sigma1, c, J, r, options["h"], options["s_max"],
                   regime, omega, s_kink, kmin, kmax)
        else:
            kernel = _rk4.rk4c_batch if threads else _rk4.rk4c_batch_serial
            kernel(D, sigma1, c, J, r, options["rtol"], options["s_max"],
                   regime, omega, s_kink, kmin, kmax, np.empty(n))
        extra = {}
        if "rk4_status" in outputs:
            extra["rk4_status"] = self.status(D, sigma1, c, J, r, options, threads)
        return self._finish(regime, omega, s_kink, kmin, kmax, outputs, extra)

    def tolerance(self, r, options):
        """RK4's relative energy tolerance at cross-section radius(es) `r` (see
        :meth:`status`): max(rtol, 1e-12) for h = 0, max(10 (h/r)^4, 1e-12) for a fixed h."""
        if self.fixed_step(options):
            return np.maximum(_RK4_TOL_FIXED * (options["h"] / r) ** 4, _RK4_TOL_FLOOR)
        return np.full(np.shape(r), max(options["rtol"], _RK4_TOL_FLOOR))

    def status(self, D, sigma1, c, J, r, options, threads=True):
        """``rk4_status`` codes (``kinkmap._codes.RK4_*``) of flat parameter arrays.

        A point is ``near_separatrix`` or ``near_kink_limit`` where the exact classifier's
        relative energy gap to that degeneracy (``kinkmap._kernels._margin``: F only, no
        integration) is below :meth:`tolerance`: RK4's energy error may carry the orbit
        across it, and its regime may be wrong. Otherwise ``clear`` (``invalid`` outside
        the domain).
        """
        from .._kernels import _margin  # Numba: loaded at the first use

        n = batch_size(D, sigma1, c, J, r)
        margin = np.empty(n)
        kind = np.empty(n, np.int8)
        kernel = _margin.margin_batch if threads else _margin.margin_batch_serial
        # the fixed step follows a crossing orbit to -|D|, the controlled mode to kappa = 0
        kernel(D, sigma1, c, J, r, self.fixed_step(options), margin, kind)
        near = margin < self.tolerance(np.broadcast_to(r, n), options)
        status = np.full(n, _codes.RK4_CLEAR, np.int8)
        status[near & (kind == _margin.MAXIMUM)] = _codes.RK4_NEAR_SEPARATRIX
        status[near & (kind == _margin.KINK_LIMIT)] = _codes.RK4_NEAR_KINK_LIMIT
        status[kind == _margin.NOT_IN_DOMAIN] = _codes.RK4_INVALID
        return status

    def orbit_extras(self, res):
        return {"rk4_status": _codes.RK4_STATUS.names[int(res["rk4_status"][0])]}

    def trajectory(self, p, options, s, ref):
        from .._kernels import _rk4  # Numba: loaded at the first use

        kappa = np.full(s.size, np.nan)
        dkappa = np.full(s.size, np.nan)
        if self.fixed_step(options):
            s_kink = _rk4.rk4_trajectory(p.D, p.sigma1, p.c, p.J, p.r, options["h"], s, kappa,
                                         dkappa)
        else:
            s_kink = _rk4.rk4c_trajectory(p.D, p.sigma1, p.c, p.J, p.r, options["rtol"], s,
                                          kappa, dkappa)
        if math.isfinite(s_kink):
            regime = "kink"
        else:
            regime = _codes.REGIME.names[int(self.compute_point(p, options)["regime"][0])]
        return kappa, dkappa, s_kink, regime
