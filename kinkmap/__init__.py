"""kinkmap: phase diagrams of DNA kink onset in the Kirchhoff rod under interfacial traction.

Public API (everything else is private):

* :func:`orbit`, :func:`trajectory` - one parameter point by ``"exact"``, ``"rk4"`` or ``"ebm"``;
* :func:`sweep` - grids into xarray Datasets (eager, or lazy with dask ``chunks=``), and
  :class:`SweepPlan`, a validated sweep that computes any block of its grid;
* :func:`boundary` - the kink boundary traced by root-finding on the exact classifier;
* salt laws, concentration (mol/L) to sigma (N/m) and sigma1, all :class:`SaltLaw`:
  :class:`SaltModel` (the seed's Eq. 12 with a signed surface excess), :class:`LinearSalt`,
  :class:`TableSalt` (measured data), :class:`SeawaterSalt` (a published correlation),
  :func:`make_salt` (from a TOML-style table), :func:`propagate` (a fit's uncertainty);
* :func:`save_map`, :func:`open_map` - atomic netCDF maps, checked on reading;
* :func:`centerline` - the rod's centreline from curvature and torsion (Frenet-Serret);
* :func:`force`, :func:`potential`, :func:`validate_params` - Eq. 9 and its potential;
* :data:`METHODS` - the solver registry (each method's options, outputs, behaviour);
* :mod:`kinkmap.variables` - the variable registry (dtype, CF attributes, labels);
* :class:`PhysicalScene` (:mod:`kinkmap.units`) - a scene in nm, mN/m, mmol/L and K,
  converted to Eq. 9's dimensionless numbers;
* the errors: bad values raise ``ValueError``, wrong types :class:`KinkmapTypeError` (a
  ``TypeError``, also a ``ValueError``), an output already there
  :class:`OutputExistsError` (a ``ValueError``; ``overwrite=True`` replaces it).
"""

from . import variables
from ._version import __version__
from .boundary import boundary
from .checks import KinkmapTypeError
from .centerline import CenterlineResult, centerline, torsion_from_curvature
from .io import OutputExistsError, open_map, regime_names, save_map
from .model import Params, force, kink_limit, potential, validate_params
from .salt import (LinearSalt, SaltLaw, SaltModel, SeawaterSalt, TableSalt, make_salt,
                   propagate)
from .solvers import METHODS, OrbitResult, orbit, trajectory
from .sweep import SweepPlan, sweep
from .units import PhysicalScene

__all__ = [
    "__version__", "Params", "force", "potential", "kink_limit", "validate_params",
    "METHODS", "OrbitResult", "orbit", "trajectory", "sweep", "SweepPlan", "boundary",
    "SaltLaw", "SaltModel", "LinearSalt", "TableSalt", "SeawaterSalt", "make_salt",
    "propagate", "PhysicalScene", "variables",
    "save_map", "open_map", "regime_names", "centerline", "CenterlineResult",
    "torsion_from_curvature", "KinkmapTypeError", "OutputExistsError",
]
