"""kinkmap: phase diagrams of DNA kink onset in the Kirchhoff rod under interfacial traction.

Public API (everything else is private):

* :func:`orbit`, :func:`trajectory` - one parameter point by ``"exact"``, ``"rk4"`` or ``"ebm"``;
* :func:`sweep` - grids into xarray Datasets (eager, or lazy with dask ``chunks=``), and
  :class:`SweepPlan`, a validated sweep that computes any block of its grid;
* :func:`boundary` - the kink boundary traced by root-finding on the exact classifier;
* salt laws, concentration (mol/L) to sigma (N/m) and sigma1, all :class:`SaltLaw`:
  :class:`SaltModel` (the seed's Eq. 12 with a signed surface excess), :class:`LinearSalt`,
  :class:`TableSalt` (measured data), :class:`SeawaterSalt` (Nayar et al. 2014's seawater
  correlation; :class:`SharqawySeawaterSalt` the older one of Sharqawy et al. 2010),
  :func:`make_salt` (from a TOML-style table), :func:`propagate` (a fit's uncertainty);
* :func:`save_map`, :func:`open_map` - atomic netCDF maps, checked on reading;
* :func:`centerline` - the rod's centreline from curvature and torsion (Frenet-Serret);
* :func:`force`, :func:`potential`, :func:`validate_params` - Eq. 9 and its potential;
* ``ds.kinkmap`` (:mod:`kinkmap.accessor`) - a map's phase diagram, plots, summary and
  boundary as methods of the xarray Dataset, there once a function that makes or reads
  maps (``sweep``, ``boundary``, ``open_map``, ``save_map``, ...) has been taken from
  the package (or after ``import kinkmap.accessor``);
* :data:`METHODS` - the solver registry (each method's options, outputs, behaviour);
* :mod:`kinkmap.variables` - the variable registry (dtype, CF attributes, labels);
* :class:`PhysicalScene` (:mod:`kinkmap.units`) - a scene in nm, mN/m, mmol/L and K,
  converted to Eq. 9's dimensionless numbers;
* the errors: bad values raise ``ValueError``, wrong types :class:`KinkmapTypeError` (a
  ``TypeError``, also a ``ValueError``), an output already there
  :class:`OutputExistsError` (a ``ValueError``; ``overwrite=True`` replaces it).
"""

import importlib
import sys
import types

from ._version import __version__

# Loaded on first use (PEP 562), so that ``import kinkmap`` and ``kinkmap --help`` do not
# pay for numba, xarray, dask and matplotlib: {public name: module that defines it}.
_API = {
    "variables": None,
    "boundary": "boundary",
    "KinkmapTypeError": "checks",
    "CenterlineResult": "centerline", "centerline": "centerline",
    "torsion_from_curvature": "centerline",
    "OutputExistsError": "io", "open_map": "io", "regime_names": "io", "save_map": "io",
    "Params": "model", "force": "model", "kink_limit": "model", "potential": "model",
    "validate_params": "model",
    "LinearSalt": "salt", "SaltLaw": "salt", "SaltModel": "salt", "SeawaterSalt": "salt",
    "SharqawySeawaterSalt": "salt",
    "TableSalt": "salt", "make_salt": "salt", "propagate": "salt",
    "METHODS": "solvers", "OrbitResult": "solvers", "orbit": "solvers",
    "trajectory": "solvers", "PhaseLossWarning": "solvers",
    "SweepPlan": "sweep", "sweep": "sweep",
    "PhysicalScene": "units",
}

# the modules whose public names make or read maps: the first of them registers ds.kinkmap
_MAP_MODULES = ("io", "sweep", "boundary")

__all__ = [
    "__version__", "Params", "force", "potential", "kink_limit", "validate_params",
    "METHODS", "OrbitResult", "orbit", "trajectory", "sweep", "SweepPlan", "boundary",
    "SaltLaw", "SaltModel", "LinearSalt", "TableSalt", "SeawaterSalt",
    "SharqawySeawaterSalt", "make_salt",
    "propagate", "PhysicalScene", "variables",
    "save_map", "open_map", "regime_names", "centerline", "CenterlineResult",
    "torsion_from_curvature", "KinkmapTypeError", "OutputExistsError", "PhaseLossWarning",
]


class _Package(types.ModuleType):
    """The package module: public names load on first use, and the functions ``sweep``
    and ``boundary`` keep their names when their modules (of the same names) load."""

    def __getattr__(self, name):
        if name not in _API:
            raise AttributeError(f"module 'kinkmap' has no attribute {name!r}")
        where = _API[name]
        module = importlib.import_module(f"{__name__}.{where or name}")
        value = module if where is None else getattr(module, name)
        super().__setattr__(name, value)
        if where in _MAP_MODULES:
            # a function that makes or reads maps in hand: give xarray's Datasets
            # ``ds.kinkmap`` (kinkmap.accessor, an interface, so no lower module can
            # import it); those modules load xarray anyway, the light names stay light
            importlib.import_module(f"{__name__}.accessor")
        return value

    def __setattr__(self, name, value):
        # the import system sets kinkmap.sweep = <module kinkmap.sweep> when that module
        # loads; the public name is the function (the module stays in sys.modules)
        if isinstance(value, types.ModuleType) and _API.get(name) == name:
            return
        super().__setattr__(name, value)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(_API))


sys.modules[__name__].__class__ = _Package
