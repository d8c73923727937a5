"""A salt law from a table of parameters (a TOML ``[salt]`` section): :func:`make_salt`."""

from __future__ import annotations

from collections.abc import Mapping

from .. import checks
from ..checks import KinkmapTypeError, suggest
from .base import DEFAULT_LAW, LAWS, SaltLaw, find_law


@checks.checked
def make_salt(spec: Mapping) -> SaltLaw:
    """A salt model from a table such as a TOML ``[salt]`` section.

    Parameters
    ----------
    spec : mapping
        ``model`` (a key of :data:`LAWS`: "szyszkowski", "linear", "table",
        "seawater" (Nayar et al. 2014), "seawater_sharqawy2010", or a law defined
        outside kinkmap; default "szyszkowski", so that tables of SaltModel keywords
        keep working) and that model's keyword arguments (its fields; the law's
        :meth:`SaltLaw.from_spec` reads them). A "table" takes ``eta`` and
        ``sigma`` lists (or ``eta_points``, ``sigma_points``), or ``file`` (a CSV path
        for :meth:`TableSalt.from_csv`, with
        optional ``eta_unit`` and ``sigma_unit``).

    Returns
    -------
    SaltLaw

    Raises
    ------
    ValueError
        On an unknown model or key (with a suggestion), or invalid values.
    """
    if not isinstance(spec, Mapping):
        raise KinkmapTypeError(f"a salt model is given by a table of parameters (a mapping), "
                               f"got spec={checks.shown(spec)}")
    kwargs = dict(spec)
    law = kwargs.pop("model", DEFAULT_LAW)
    if not isinstance(law, str):
        raise KinkmapTypeError(f"model must be one of {', '.join(LAWS)} (a str); "
                               f"{checks.got('model', law)}")
    cls = find_law(law)
    if cls is None:
        raise ValueError(f"unknown salt model {law!r}{suggest(law, LAWS)}; "
                         f"known: {', '.join(LAWS)}")
    return cls.from_spec(kwargs)
