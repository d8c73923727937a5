"""kinkmap: phase diagrams of DNA kink onset in the Kirchhoff rod under interfacial traction.

Public API (everything else is private):

* :func:`orbit`, :func:`trajectory` - one parameter point by ``"exact"``, ``"rk4"`` or ``"ebm"``;
* :func:`force`, :func:`potential`, :func:`validate_params` - the seed's Eq. 9 and its potential;
* :data:`METHODS` - the solver registry.
"""

from ._version import __version__
from .model import Params, force, kink_limit, potential, validate_params
from .solvers import METHODS, OrbitResult, orbit, trajectory

__all__ = [
    "__version__", "Params", "force", "potential", "kink_limit", "validate_params",
    "METHODS", "OrbitResult", "orbit", "trajectory",
]
