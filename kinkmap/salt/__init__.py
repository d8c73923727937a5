"""Salt models: interfacial tension against salt concentration, scaled to Eq. 9's sigma1.

Every model is a :class:`SaltLaw`: a law ``sigma(eta)`` (N/m against mol/L) and the
mechanics that make it the dimensionless traction parameter of seed Eq. 9::

    sigma1 = sigma(eta) l**3 / A,        A = k_B T L_p

(the seed writes ``sigma1 = sigma / A`` after Eq. 8; the scene's length unit ``l`` makes
it dimensionless, see docs/model.md). The laws share one interface (``sigma``,
``sigma1``, ``eta_for_sigma1``, ``attrs``/``from_attrs``, ...) and differ only in
``sigma(eta)``:

* :class:`SaltModel` - the Szyszkowski-Langmuir isotherm of seed Eq. 12,
  ``sigma0 - Gamma_max R T ln(1 + K eta)``, with a SIGNED surface excess: Gamma_max > 0
  (a surfactant) lowers the tension, Gamma_max < 0 (an inorganic salt) raises it;
* :class:`LinearSalt` - the linear increment law ``sigma0 + (d sigma/d eta) eta``;
* :class:`TableSalt` - measured (eta, sigma) pairs, monotone cubic (PCHIP) interpolation,
  no extrapolation unless asked for;
* :class:`SeawaterSalt` - the reference correlation for seawater of Nayar, Panchanathan,
  McKinley and Lienhard (2014), the default, and :class:`SharqawySeawaterSalt`, the
  older one of Sharqawy, Lienhard and Zubair (2010), both shipped as package data
  (``kinkmap/data/salts/``).

Calibration from measurements: :meth:`SaltModel.fit` and :meth:`LinearSalt.fit`
(scipy.optimize.curve_fit) return a model that carries its :class:`Calibration`
(covariance, identifiability). :meth:`SaltLaw.eta_for_sigma1_stderr` carries the
covariance to the concentration at a given sigma1 by implicit differentiation;
:func:`propagate` carries it to any derived quantity by the delta method or by sampling.

The Odijk-Skolnick-Fixman electrostatic persistence length (:func:`ionic_strength`,
:func:`osf_persistence_length`) is available, and used only when asked for.

A law of one's own is one class against the same contract (:class:`SaltLaw`; a new
parameter declared with :func:`parameter`): defining it registers it (:data:`LAWS`), and
sweeps, ``[salt]`` tables, ``--salt``, maps and figures take it like kinkmap's own
(docs/salt.md, "A salt law of your own").

The seed gives no parameter values for Eq. 12 and its source (Xiao, Huang, Wang 2014,
J. Biol. Phys. 40:179-192) was not available, so :class:`SaltModel`'s defaults are
ILLUSTRATIVE. docs/salt.md describes every model, its units and signs.

Layout: ``base`` (the contract and the registry of laws), one module per law
(``szyszkowski``, ``linear``, ``table``, ``seawater``), ``factory`` (:func:`make_salt`),
``calibration`` and ``_fitting`` (fits), ``propagation``, ``electrostatics``, and
``_shared`` (constants, warnings and the argument checks they all use).
"""

# the laws first, in this order: it is the order of LAWS, which messages list
from .szyszkowski import DEFAULT_SALT, SaltModel  # isort: skip
from .linear import LinearSalt  # isort: skip
from .table import TableSalt  # isort: skip
from .seawater import SEAWATER, SeawaterSalt, SharqawySeawaterSalt  # isort: skip
from ._shared import BOLTZMANN, GAS_CONSTANT, SaltExtrapolationWarning, SaltFitWarning
from .base import DEFAULT_LAW, ENTRY_POINTS, LAWS, SaltLaw, find_law, forget_law, parameter
from .calibration import Calibration
from .electrostatics import OSF_CONSTANT, ionic_strength, osf_persistence_length
from .factory import make_salt
from .propagation import Propagation, propagate

__all__ = [
    "GAS_CONSTANT", "BOLTZMANN", "SaltLaw", "SaltModel", "LinearSalt", "TableSalt",
    "SeawaterSalt", "SharqawySeawaterSalt", "SEAWATER", "DEFAULT_SALT", "LAWS", "make_salt",
    "Calibration", "Propagation", "propagate", "SaltFitWarning", "SaltExtrapolationWarning",
    "ionic_strength", "osf_persistence_length", "OSF_CONSTANT", "DEFAULT_LAW", "parameter",
    "find_law", "forget_law", "ENTRY_POINTS",
]
