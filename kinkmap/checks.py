"""The type rule and the small checks shared by every entry point (API, TOML, CLI).

One home for what kinkmap accepts as a number, an array of numbers, a count, a name, a
flag and a path, so that a type is accepted or refused the same way by every public
function; for the "did you mean" hint, so that a misspelt name gets the same suggestion
wherever it is typed; and for the checks of a call's keywords (:func:`keywords`,
:func:`checked`).

The rule:

* **a real number** is an ``int``, a ``float``, a numpy integer or floating scalar, or a
  0-d numpy array of one of them (any :class:`numbers.Real`). ``bool`` (``True`` is not
  1.0 here), ``str`` (``"0.5"``), ``None``, complex numbers, lists and everything else
  are refused with :class:`KinkmapTypeError`;
* **an array of numbers** is anything numpy turns into an int or float array (lists,
  tuples, numpy arrays, xarray DataArrays) whose elements are real numbers as above;
  str, bytes, bool, complex, object and ragged arrays are refused;
* **a count** is an ``int`` or numpy integer (not a float, not a bool) in a bounded range;
* **a name** (a method, an output, a choice) is a ``str``;
* **a flag** is ``True`` or ``False`` (also numpy's);
* **a path** is a ``str`` or an :class:`os.PathLike` giving one, not empty;
* **an object** of a kind (a salt law, a scene, a Dataset) is an instance of its class
  (:func:`instance`).

A value of the wrong type raises :class:`KinkmapTypeError`; a value of the right type
that is out of range or not finite raises ``ValueError`` with the allowed range. Both
messages name the parameter, its value and what is allowed.
"""

from __future__ import annotations

import difflib
import functools
import inspect
import math
import numbers
import os
from collections.abc import Callable, Iterable, Mapping

import numpy as np

__all__ = ["KinkmapTypeError", "suggest", "closest", "shown", "got", "is_real", "real",
           "real_array", "count", "name", "names", "flag", "path", "instance", "callback",
           "unknown_parameter", "keywords", "checked", "checked_class"]


class KinkmapTypeError(TypeError, ValueError):
    """A parameter of the wrong type (a str where a number is needed, an unknown keyword).

    kinkmap's own ``TypeError``: the message names the parameter, the value given and
    what is allowed. It is also a ``ValueError``, what kinkmap raised for these before
    the type rule existed, so that one ``except ValueError`` still catches every bad
    argument (the command line turns both into one line and exit status 2).
    """


# -- the "did you mean" hint ----------------------------------------------------------------

def closest(name, valid: Iterable) -> tuple[str | None, float]:
    """The entry of `valid` closest to `name` and its similarity (0 to 1).

    Parameters
    ----------
    name : object
        What the user typed (converted with ``str``).
    valid : iterable
        The allowed names.

    Returns
    -------
    (str or None, float)
        The closest entry with a similarity of at least 0.5 (difflib's ratio; a case slip
        such as "d" for "D" counts as 0.99), or ``(None, 0.0)``.
    """
    valid = [str(v) for v in valid]
    text = str(name)
    best, score = None, 0.0
    for v in valid:
        ratio = difflib.SequenceMatcher(None, v, text).ratio()   # as get_close_matches
        if ratio > score or (ratio == score and best is not None and v > best):
            best, score = v, ratio
    if score >= 0.5:
        return best, score
    case = [v for v in valid if v.lower() == text.lower()]   # "d" for "D", "Sigma1"
    return (case[0], 0.99) if case else (None, 0.0)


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
    best, _ = closest(name, valid)
    return f" (did you mean {best!r}?)" if best is not None else ""


def shown(value, limit: int = 80) -> str:
    """``repr(value)`` for a message, cut to about `limit` characters (a 400-digit int,
    a long list)."""
    try:
        text = repr(value)
    except Exception:                               # noqa: BLE001 - a hostile __repr__
        text = f"<{type(value).__name__} object>"
    return text if len(text) <= limit else text[:limit - 4] + " ..."


def got(name: str, value) -> str:
    """``"got D='0.5' (a str)"``: the value given and its type, for a message."""
    return f"got {name}={shown(value)}{_kind(value)}"


def _kind(value) -> str:
    """`` (a str)``, `` (an int)``; nothing for None."""
    if value is None:
        return ""
    kind = type(value).__name__
    return f" ({'an' if kind[:1].lower() in 'aeiou' else 'a'} {kind})"


# -- numbers ----------------------------------------------------------------------------------

def is_real(value) -> bool:
    """Whether `value` is a real number by kinkmap's type rule (not a bool, not a str).

    Examples
    --------
    >>> is_real(1), is_real(np.float32(0.5)), is_real(np.array(2.0))
    (True, True, True)
    >>> is_real(True), is_real("0.5"), is_real(None), is_real(1j)
    (False, False, False, False)
    """
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Real):
        return True
    return isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf"


def real(name: str, value, *, finite: bool = True, unit: str = "") -> float:
    """`value` as a float if it is a real number (and finite, unless ``finite=False``).

    Parameters
    ----------
    name : str
        The parameter's name, for messages.
    value : object
        What the user passed.
    finite : bool, default True
        Refuse NaN and infinities (ValueError).
    unit : str
        Its unit, shown in messages (e.g. "mol/L").

    Returns
    -------
    float

    Raises
    ------
    KinkmapTypeError
        If `value` is not a real number (a str, a bool, None, a list, ...).
    ValueError
        If it is not finite, or too large for a float (a huge int).

    Examples
    --------
    >>> real("c", 1), real("c", np.float32(0.5))
    (1.0, 0.5)
    """
    units = f" ({unit})" if unit else ""
    if not is_real(value):
        raise KinkmapTypeError(f"{name} must be a real number{units}: an int, a float or a "
                               f"numpy scalar; {got(name, value)}")
    try:
        x = float(value)
    except OverflowError:
        raise ValueError(f"{name} must be a finite real number{units}, got {name}="
                         f"{shown(value, 40)}, too large for a float") from None
    if finite and not math.isfinite(x):
        raise ValueError(f"{name} must be a finite real number{units}, got {x!r}")
    return x


def real_array(name: str, value, *, finite: bool = False, unit: str = "") -> np.ndarray:
    """`value` as a float64 array if it holds real numbers only (any shape, 0-d included).

    Parameters
    ----------
    name : str
        The parameter's name, for messages.
    value : number or array_like
        A real number, or a (nested) sequence or array of them.
    finite : bool, default False
        Refuse NaN and infinities (ValueError naming the first).
    unit : str
        Its unit, shown in messages.

    Returns
    -------
    numpy.ndarray
        float64; a 0-d array for a number.

    Raises
    ------
    KinkmapTypeError
        For a str or bytes, a bool, a mapping or set, None, or elements that are not real
        numbers (str, bool, complex, objects), or a ragged sequence.
    ValueError
        For values too large for a float, or (with ``finite``) non-finite values.

    Examples
    --------
    >>> real_array("D", [0.1, 1]).tolist(), real_array("D", 3).shape
    ([0.1, 1.0], ())
    """
    units = f" ({unit})" if unit else ""
    wanted = f"{name} must be a real number or an array of real numbers{units}"
    if isinstance(value, (str, bytes, bool, np.bool_, Mapping, set, frozenset)) \
            or value is None:
        raise KinkmapTypeError(f"{wanted}; {got(name, value)}")
    if is_real(value):
        return np.asarray(real(name, value, finite=finite, unit=unit), dtype=np.float64)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:          # ragged, or an object numpy refuses
        raise KinkmapTypeError(f"{wanted}; got {name}={shown(value)}, which numpy cannot "
                               f"make an array of ({' '.join(str(exc).split())})") from None
    kind = arr.dtype.kind
    if kind == "O":
        flat = arr.ravel()
        bad = next((v for v in flat if not is_real(v) or isinstance(v, np.ndarray)), _NONE)
        if bad is not _NONE:
            raise KinkmapTypeError(f"{wanted}; got {name}={shown(value)}, which holds "
                                   f"{shown(bad, 40)}{_kind(bad)}")
        try:
            arr = arr.astype(np.float64)
        except OverflowError:
            raise ValueError(f"{wanted}{'' if not finite else ', finite'}; {name}="
                             f"{shown(value)} holds a value too large for a float") from None
    elif kind not in "iuf":
        what = {"b": "bool", "c": "complex", "U": "str", "S": "bytes", "M": "datetime",
                "m": "timedelta", "V": "structured"}.get(kind, str(arr.dtype))
        raise KinkmapTypeError(f"{wanted}; got {name}={shown(value)} (values of type {what})")
    arr = np.asarray(arr, dtype=np.float64)
    if finite and arr.size and not np.all(np.isfinite(arr)):
        bad = float(arr[~np.isfinite(arr)].flat[0])
        raise ValueError(f"{name} must hold finite values only{units}, found {bad!r}")
    return arr


def count(name: str, value, *, minimum: int = 1, maximum: int | None = None,
          allow_none: bool = False):
    """`value` as an int if it is an integer in ``[minimum, maximum]``.

    Parameters
    ----------
    name : str
        The parameter's name, for messages.
    value : int or numpy integer
        Not a float (``5.0``), not a bool, not a str.
    minimum, maximum : int
        The allowed range (``maximum=None``: no upper bound).
    allow_none : bool
        Let ``None`` through (returned as None).

    Raises
    ------
    KinkmapTypeError
        If `value` is not an integer.
    ValueError
        If it lies outside the range.

    Examples
    --------
    >>> count("num", np.int64(5), maximum=10)
    5
    """
    if value is None and allow_none:
        return None
    span = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum:,}]"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        if not (isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu"):
            raise KinkmapTypeError(f"{name} must be an integer {span}"
                                   f"{' or None' if allow_none else ''}; {got(name, value)}")
    n = int(value)
    if n < minimum or (maximum is not None and n > maximum):
        raise ValueError(f"{name} must be an integer {span}, got {name}={shown(n, 40)}")
    return n


# -- names, flags, paths, callbacks -----------------------------------------------------------

def name(what: str, value, choices: Iterable | None = None, *, label: str | None = None
         ) -> str:
    """`value` if it is a str (and, with `choices`, one of them).

    Parameters
    ----------
    what : str
        The parameter's name, for messages ("got variant='x'").
    value : object
        What the user passed.
    choices : iterable of str, optional
        The allowed names, in the order the message lists them.
    label : str, optional
        What the message says must be one of them, if not `what` ("ebm option variant").

    Raises
    ------
    KinkmapTypeError
        If `value` is not a str.
    ValueError
        If it is not among `choices` (with a suggestion).

    Examples
    --------
    >>> name("variant", "printed", ["consistent", "published"], label="ebm option variant")
    Traceback (most recent call last):
    ...
    ValueError: ebm option variant must be one of ['consistent', 'published'], got variant=...
    """
    choices = None if choices is None else [str(c) for c in choices]
    allowed = f"{label or what} must be " + (f"one of {choices}" if choices is not None
                                             else "a name")
    if not isinstance(value, str):
        raise KinkmapTypeError(f"{allowed} (a str); {got(what, value)}")
    if choices is not None and value not in choices:
        raise ValueError(f"{allowed}, got {what}={value!r}{suggest(value, choices)}")
    return value


def names(what: str, value, *, one: str = "a name") -> list[str]:
    """A str or a list/tuple of str as a list (order kept); KinkmapTypeError otherwise.

    Parameters
    ----------
    what : str
        The parameter's name, for messages.
    value : str or sequence of str
    one : str
        What one entry is, for messages ("a method name").
    """
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim == 1):
        items = list(value)
        bad = next((v for v in items if not isinstance(v, str)), None)
        if bad is None:
            return items
        raise KinkmapTypeError(f"{what} must be {one} or a list of them (str); got "
                               f"{what}={shown(value)}, which holds {shown(bad, 40)}"
                               f"{_kind(bad)}")
    raise KinkmapTypeError(f"{what} must be {one} or a list of them (str); {got(what, value)}")


def flag(what: str, value) -> bool:
    """`value` as a bool if it is ``True`` or ``False`` (numpy's too); KinkmapTypeError
    otherwise (1, "yes" and None are not flags)."""
    if not isinstance(value, (bool, np.bool_)):
        raise KinkmapTypeError(f"{what} must be True or False; {got(what, value)}")
    return bool(value)


def path(what: str, value) -> str:
    """`value` as a str path if it is a str or an os.PathLike giving one.

    Raises
    ------
    KinkmapTypeError
        For anything else (bytes, numbers, None).
    ValueError
        For an empty path or one holding a NUL character.
    """
    text = value
    if isinstance(value, os.PathLike):
        text = os.fspath(value)
    if not isinstance(text, str):
        raise KinkmapTypeError(f"{what} must be a path (a str or an os.PathLike); "
                               f"{got(what, value)}")
    if not text:
        raise ValueError(f"{what} is an empty path; give a file name")
    if "\0" in text:
        raise ValueError(f"{what} must not hold a NUL character, got {what}={text!r}")
    return text


def instance(what: str, value, types, description: str, *, allow_none: bool = False):
    """`value` if it is an instance of `types` (or None, with `allow_none`).

    Parameters
    ----------
    what : str
        The parameter's name, for messages.
    types : type or tuple of types
    description : str
        What is allowed, for people ("an xarray.Dataset, a kinkmap map").

    Raises
    ------
    KinkmapTypeError
        Otherwise, naming the parameter, the value and `description`.

    Examples
    --------
    >>> instance("salt", 3, str, "a salt model")
    Traceback (most recent call last):
    ...
    kinkmap.checks.KinkmapTypeError: salt must be a salt model; got salt=3 (an int)
    """
    if (value is None and allow_none) or isinstance(value, types):
        return value
    raise KinkmapTypeError(f"{what} must be {description}{' or None' if allow_none else ''}; "
                           f"{got(what, value)}")


def callback(what: str, value, *, allow_none: bool = True):
    """`value` if it is callable (or None); KinkmapTypeError otherwise."""
    if value is None and allow_none:
        return None
    if not callable(value):
        raise KinkmapTypeError(f"{what} must be a callable{' or None' if allow_none else ''}; "
                               f"{got(what, value)}")
    return value


# -- keywords ---------------------------------------------------------------------------------

def unknown_parameter(func: str, key, parameters: Iterable, *, options: Iterable = (),
                      options_text: str = "") -> KinkmapTypeError:
    """The error for a keyword `func` does not take, with the closest valid one.

    Parameters
    ----------
    func : str
        The function's name as the user called it ("sweep").
    key : str
        The keyword given.
    parameters : iterable of str
        `func`'s named parameters.
    options : iterable of str
        Further keywords it takes through ``**options`` (a method's options, salt
        parameters); suggested too.
    options_text : str
        How to list `options` in the message ("the options of method 'exact': rtol").

    Returns
    -------
    KinkmapTypeError
        To be raised by the caller.

    Examples
    --------
    >>> str(unknown_parameter("sweep", "sigma", ["D", "sigma1", "eta"]))
    "sweep() got an unknown parameter 'sigma' (did you mean 'sigma1'?); its parameters: D, sigma1, eta"
    """
    parameters, options = list(parameters), list(options)
    best, score = closest(key, parameters)
    best_opt, score_opt = closest(key, options)
    if score_opt > score:
        best = best_opt
    hint = f" (did you mean {best!r}?)" if best is not None else ""
    listed = ", ".join(parameters)
    if options_text:
        listed += f"; {options_text}"
    elif options:
        listed += ", " + ", ".join(options)
    return KinkmapTypeError(f"{func}() got an unknown parameter {shown(key, 40)}{hint}; "
                            f"its parameters: {listed}")


def keywords(func: str, given: Iterable, parameters: Iterable, options: Iterable = (), *,
             options_text: str = "", near_only: bool = True, error: Callable | None = None
             ) -> None:
    """Refuse the first keyword of `given` that `func` does not take.

    A key among `parameters` or `options` passes. Another key is refused, with
    :func:`unknown_parameter` (the closest parameter or option named), when it is at least
    as close to one of `parameters` as to any of `options` ("sigma" for "sigma1"): a
    misspelt parameter, not an option. With `near_only` a key close to none of
    `parameters` passes too, left to the options' own check (a method's "unknown option"
    message); without it, it is refused.

    Parameters
    ----------
    func : str
        The function's name as the user called it ("sweep"), for messages.
    given : iterable
        The keywords given (a call's ``**options``, a table's keys).
    parameters : iterable of str
        `func`'s named parameters (or a table's valid keys).
    options : iterable of str
        Further keywords it takes through ``**options`` (a method's options, salt
        parameters).
    options_text : str
        How the message lists `options` (see :func:`unknown_parameter`).
    near_only : bool, default True
        Refuse only keys close to one of `parameters` (similarity above 0).
    error : callable, optional
        ``error(key)`` gives the exception to raise for a refused key, when the message is
        not :func:`unknown_parameter`'s (a ``[salt]`` table's "unknown key").

    Raises
    ------
    KinkmapTypeError
        For a refused key, or a key that is not a str ("func() keywords must be str").

    Examples
    --------
    >>> keywords("sweep", {"sigma": 1}, ["D", "sigma1"], ["rtol"])
    Traceback (most recent call last):
    ...
    kinkmap.checks.KinkmapTypeError: sweep() got an unknown parameter 'sigma' (did you mean ...
    """
    parameters, options = list(parameters), list(options)
    for key in given:
        if not isinstance(key, str) and error is None:
            raise KinkmapTypeError(f"{func}() keywords must be str, got {shown(key)}")
        if key in parameters or key in options:
            continue
        _, by_name = closest(key, parameters)
        _, by_option = closest(key, options)
        if (by_name > 0 or not near_only) and by_name >= by_option:
            if error is not None:
                raise error(key)
            raise unknown_parameter(func, key, parameters, options_text=options_text)


_NONE = object()       # "no such element" (None is a value here)


def _display(func) -> str:
    qual = getattr(func, "__qualname__", func.__name__)
    return qual[:-len(".__init__")] if qual.endswith(".__init__") else qual


def checked(func: Callable) -> Callable:
    """Decorator: a call `func`'s signature does not bind gives :class:`KinkmapTypeError`.

    An unknown keyword names the closest parameter ("sweep() got an unknown parameter
    'sigma' (did you mean 'sigma1'?)"); a missing or extra argument says so naming the
    function. The call itself is not slowed: the signature is consulted only when the
    call raised a ``TypeError``, and only a call that does not bind is reworded (a
    ``TypeError`` from inside `func` is raised as it was). The wrapper keeps `func`'s
    name, docstring and signature (``functools.wraps``; ``inspect.signature`` follows
    ``__wrapped__``).
    """
    if getattr(func, "__kinkmap_checked__", False):
        return func
    signature = inspect.signature(func)
    params = [p.name for p in signature.parameters.values()
              if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name not in
              ("self", "cls")]
    var_keyword = any(p.kind == p.VAR_KEYWORD for p in signature.parameters.values())
    shown_name = _display(func)

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except KinkmapTypeError:
            raise
        except TypeError:
            try:
                signature.bind(*args, **kwargs)
            except TypeError as bind_error:
                if not var_keyword:
                    unknown = [k for k in kwargs if k not in signature.parameters]
                    if unknown:
                        raise unknown_parameter(shown_name, unknown[0], params) from None
                raise KinkmapTypeError(f"{shown_name}(): {bind_error}") from None
            raise                    # it binds: a TypeError from inside func, as it was

    wrapper.__kinkmap_checked__ = True
    return wrapper


def checked_class(cls):
    """Class decorator: :func:`checked` on ``__init__`` and on every public method,
    classmethod and staticmethod the class itself defines (properties are left alone)."""
    for attr, value in list(vars(cls).items()):
        if attr.startswith("_") and attr != "__init__":
            continue
        if isinstance(value, classmethod):
            setattr(cls, attr, classmethod(checked(value.__func__)))
        elif isinstance(value, staticmethod):
            setattr(cls, attr, staticmethod(checked(value.__func__)))
        elif inspect.isfunction(value):
            setattr(cls, attr, checked(value))
    return cls
