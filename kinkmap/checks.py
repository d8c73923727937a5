"""Small checks shared by every entry point (API, TOML, CLI).

One home for the "did you mean" hint, so that a misspelt name gets the same
suggestion wherever it is typed.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["suggest"]


def suggest(name, valid: Iterable) -> str:
    """A hint naming the valid entry closest to ``name``, or "" if none is close.

    Parameters
    ----------
    name : object
        What the user typed (converted with ``str``).
    valid : iterable
        The allowed names.

    Returns
    -------
    str
        ``" (did you mean 'x'?)"`` or ``""``; case slips ("d" for "D") count as close.

    Examples
    --------
    >>> suggest("sigma", ["sigma1", "eta"])
    " (did you mean 'sigma1'?)"
    >>> suggest("d", ["D", "c"])
    " (did you mean 'D'?)"
    """
    valid = [str(v) for v in valid]
    close = difflib.get_close_matches(str(name), valid, n=1, cutoff=0.5)
    if not close:  # case slips ("d" for "D", "Sigma1") are the commonest
        close = [v for v in valid if v.lower() == str(name).lower()][:1]
    return f" (did you mean {close[0]!r}?)" if close else ""
