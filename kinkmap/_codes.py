"""Integer codes shared by kernels, wrappers and files.

Per-point outcomes are data, not exceptions: every kernel writes one of these
codes for every point, and every NaN in a result is explained by its code. Each family
of codes is one :class:`CodeTable` of (code, name, meaning) rows; the kernels' constants
(``KINK``, ``EBM_VALID``, ...) and the CF flag attributes of the files (``flag_values``,
``flag_meanings``) are read from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CodeTable:
    """One family of int8 codes 0..n-1: rows of (code, name, meaning).

    Attributes
    ----------
    rows : tuple of (int, str, str)
        The code, its name (one word: a CF ``flag_meanings`` entry) and what it means,
        in the order of the codes.
    """

    rows: tuple[tuple[int, str, str], ...]

    def __post_init__(self):
        # CF flag_values are written as 0..n-1: the codes must be those, in order
        if [row[0] for row in self.rows] != list(range(len(self.rows))):
            raise ValueError(f"codes must be 0..n-1 in order, got {self.rows!r}")

    @property
    def names(self) -> tuple[str, ...]:
        """The names, indexed by code."""
        return tuple(row[1] for row in self.rows)

    @property
    def values(self) -> np.ndarray:
        """``flag_values``: int8 codes 0..n-1."""
        return np.arange(len(self.rows), dtype=np.int8)

    @property
    def meanings(self) -> str:
        """``flag_meanings``: the names, blank-separated."""
        return " ".join(self.names)

    def attrs(self) -> dict:
        """The CF flag attributes: ``flag_values`` and ``flag_meanings``."""
        return {"flag_values": self.values, "flag_meanings": self.meanings}

    def code(self, name: str) -> int:
        """The code called `name` (KeyError if there is none)."""
        for code, n, _ in self.rows:
            if n == name:
                return code
        raise KeyError(name)

    def meaning(self, code: int) -> str:
        """What `code` means."""
        return self.rows[code][2]


REGIME = CodeTable((
    # the orbit kappa(s) started at rest from kappa(0) = D (seed Eq. 9)
    (0, "oscillation", "periodic orbit between two turning points"),
    (1, "kink", "r|kappa| reaches 1 at finite arclength s_kink"),
    (2, "equilibrium", "f(D) = 0 to rounding: constant curvature"),
    (3, "separatrix", "a turning point sits on a critical point of F: infinite period"),
    (4, "unresolved", "the method could not decide within its budget"),
    (5, "invalid", "the point lies outside the model's domain (|D| >= 1/r, "
                   "0 < J r^3 < 1e-50, ...)"),
))
"""Regime of the orbit from rest at D."""

EBM_STATUS = CodeTable((
    (0, "valid", "zero-crossing periodic orbit, omega^2 > 0"),
    (1, "omega_sq_nonpositive", "Eq. 11's omega^2 <= 0"),
    (2, "J_positive", "J > 0: the trial function D cos(omega s) cannot keep one sign"),
    (3, "orbit_not_crossing_zero", "the true orbit oscillates in one well"),
    (4, "orbit_kinks", "the true orbit reaches r|kappa| = 1"),
    (5, "degenerate_orbit", "the true orbit is an equilibrium, separatrix or unresolved"),
))
"""Validity of the energy balance method (seed Eq. 11) at a point."""

RK4_STATUS = CodeTable((
    # from the classifier's margin (kinkmap._kernels._margin): near_*, the regime may be wrong
    (0, "clear", "the margin exceeds RK4's tolerance"),
    (1, "near_separatrix", "F(D) within RK4's tolerance of F at a maximum of F (D itself "
                           "on one: f(D) ~ 0)"),
    (2, "near_kink_limit", "F(D) within RK4's tolerance of F(1/r): a turning point on the "
                           "kink limit"),
    (3, "invalid", "the point lies outside the model's domain"),
))
"""Whether RK4's regime is within its tolerance of a degeneracy of the regime."""

BOUNDARY_REASON = CodeTable((
    (0, "found", "the boundary value was found"),
    (1, "kinks_throughout_range", "the whole searched range kinks"),
    (2, "no_kink_in_range", "no point of the searched range kinks"),
    (3, "invalid_point", "D, c, J, r outside the model's domain"),
    (4, "ebm_no_sign_change_in_range", "EBM's omega^2 keeps one sign over the range"),
))
"""Why a traced boundary value is NaN (the kink boundary in sigma1 or eta, boundary.py)."""

# -- the constants the kernels use
OSCILLATION = REGIME.code("oscillation")
KINK = REGIME.code("kink")
EQUILIBRIUM = REGIME.code("equilibrium")
SEPARATRIX = REGIME.code("separatrix")
UNRESOLVED = REGIME.code("unresolved")
INVALID = REGIME.code("invalid")

EBM_VALID = EBM_STATUS.code("valid")
EBM_OMEGA_SQ_NONPOSITIVE = EBM_STATUS.code("omega_sq_nonpositive")
EBM_J_POSITIVE = EBM_STATUS.code("J_positive")
EBM_NOT_CROSSING = EBM_STATUS.code("orbit_not_crossing_zero")
EBM_TRUE_KINK = EBM_STATUS.code("orbit_kinks")
EBM_DEGENERATE = EBM_STATUS.code("degenerate_orbit")

RK4_CLEAR = RK4_STATUS.code("clear")
RK4_NEAR_SEPARATRIX = RK4_STATUS.code("near_separatrix")
RK4_NEAR_KINK_LIMIT = RK4_STATUS.code("near_kink_limit")
RK4_INVALID = RK4_STATUS.code("invalid")

BOUNDARY_FOUND = BOUNDARY_REASON.code("found")
BOUNDARY_KINKS_THROUGHOUT = BOUNDARY_REASON.code("kinks_throughout_range")
BOUNDARY_NO_KINK_IN_RANGE = BOUNDARY_REASON.code("no_kink_in_range")
BOUNDARY_INVALID_POINT = BOUNDARY_REASON.code("invalid_point")
BOUNDARY_EBM_NO_CROSSING = BOUNDARY_REASON.code("ebm_no_sign_change_in_range")

# -- the names by code, as the kernels (_boundary), plot.py and the tests read them
REGIME_NAMES = REGIME.names
EBM_STATUS_NAMES = EBM_STATUS.names
BOUNDARY_REASON_NAMES = BOUNDARY_REASON.names
