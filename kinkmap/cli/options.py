"""Argument types and option groups that several commands share.

The types turn command-line text into values and fail with argparse's one-line usage
error (naming the option and what it takes); the groups (``--c --J --r``, ``--salt``,
``--scale``) are written once so that every command spells and explains them alike. The
methods' flags (``--rtol``, ``--h``, ``--s-max``, ``--variant``, ...) are made from the
method registry (``METHODS[name].options``): a new option of a method is a new flag with
no change here.
"""

from __future__ import annotations

import argparse
import math

from ..config import salt_model
from ..solvers import METHODS

__all__ = ["number", "positive_int", "pair", "key_value", "SCALE_HELP", "model_options",
           "salt_option", "salt_from_pairs", "method_flags", "method_options",
           "method_option_values", "option_help"]

SCALE_HELP = ("multiply the number of points of every axis table by F (e.g. 0.1 for a "
              "quick look at a tenth of the resolution; at least 3 points per axis)")


def number(text: str) -> float:
    """A finite float (argparse type)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return x


def positive_int(text: str) -> int:
    """An integer >= 1 (argparse type)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


def pair(text: str) -> tuple[float, float]:
    """``LOW,HIGH`` as two finite floats (argparse type)."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected LOW,HIGH, got {text!r}")
    return number(parts[0]), number(parts[1])


def key_value(text: str) -> tuple[str, str]:
    """``KEY=VALUE`` as two stripped strings (argparse type)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def model_options(p: argparse.ArgumentParser) -> None:
    """--c, --J and --r: Eq. 9's integration constants and the cross-section radius."""
    p.add_argument("--c", type=number, default=0.0, metavar="C",
                   help="integration constant c (1/l^2; default 0; the seed's is 0.01)")
    p.add_argument("--J", type=number, default=0.0, metavar="J",
                   help="integration constant J >= 0 (1/l^3; default 0)")
    p.add_argument("--r", type=number, default=1.0, metavar="R",
                   help="cross-section radius r > 0 (l; default 1)")


def salt_option(p: argparse.ArgumentParser) -> None:
    """--salt KEY=VALUE (repeatable): the salt model's parameters; read by
    :func:`salt_from_pairs`."""
    p.add_argument("--salt", type=key_value, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="the salt model for eta (repeatable): model=szyszkowski (default, "
                        "Eq. 12), linear, table or seawater, and its parameters, e.g. "
                        "sigma0 (N/m), gamma_max (mol/m^2, < 0 raises the tension), "
                        "temperature (K), K (L/mol), increment (N/m per mol/L), "
                        "file (a table's CSV), bending_stiffness (J m), "
                        "persistence_length (m), length_unit (m); Eq. 12's defaults are "
                        "illustrative")


def salt_from_pairs(pairs):
    """The salt model of the ``--salt KEY=VALUE`` pairs (``model=`` picks the law).

    Raises
    ------
    ValueError
        For a value that is not a number, an unknown key (with a suggestion) or a value
        the salt model refuses.
    """
    table = {}
    for key, value in pairs:
        if key in ("model", "file", "source", "eta_unit", "sigma_unit"):
            table[key] = value
        elif key == "extrapolate":
            if value.lower() not in ("true", "false"):
                raise ValueError(f"--salt extrapolate={value}: give true or false")
            table[key] = value.lower() == "true"
        else:
            try:
                table[key] = float(value)
            except ValueError:
                raise ValueError(f"--salt {key}={value}: {value!r} is not a number") from None
    return salt_model("--salt", table)


def option_help(option) -> str:
    """A method option's help text with its default (and units), from the registry."""
    if option.choices is not None:
        return f"{option.help} (default {option.default})"
    units = "" if option.units == "1" else f" {option.units}"
    return f"{option.help} (default {option.default:g}{units})"


def method_flags() -> dict:
    """``{flag: [(method name, Option), ...]}``: each flag of the methods' options and
    the options it sets (one per method that declares it)."""
    flags: dict = {}
    for method in METHODS.values():
        for option in method.options.values():
            flags.setdefault(option.flag, []).append((method.name, option))
    return flags


def _dest(flag: str) -> str:
    # a namespace of its own, so that no option can clash with a command's arguments
    return "method_option_" + flag.lstrip("-").replace("-", "_")


def method_options(p: argparse.ArgumentParser) -> None:
    """One flag per method option of the registry, unset by default (the method's own
    default applies); read back by :func:`method_option_values`."""
    for flag, owners in method_flags().items():
        option = owners[0][1]
        # a flag several methods declare (--rtol) says what it means to each
        text = "; ".join(f"{name}: {option_help(o)}" for name, o in owners)
        kwargs = {"choices": option.choices} if option.choices is not None else \
            {"type": number}
        p.add_argument(flag, dest=_dest(flag), default=None, metavar=option.name.upper()
                       if option.choices is None else None, help=text, **kwargs)


def method_option_values(args, names) -> dict[str, dict]:
    """The method options given on the command line, for each of the methods `names`.

    Returns
    -------
    dict
        ``{method name: {option name: value}}`` for the names that are methods (unknown
        names are left to :func:`kinkmap.orbit` to refuse).

    Raises
    ------
    ValueError
        For a flag given that none of `names` takes.
    """
    given = {}
    for flag, owners in method_flags().items():
        value = getattr(args, _dest(flag))
        if value is None:
            continue
        takers = [name for name, _ in owners]
        if not set(takers) & set(names):
            who = (f"method {takers[0]!r}, which is" if len(takers) == 1 else
                   f"methods {', '.join(map(repr, takers))}, which are")
            raise ValueError(f"{flag} is an option of {who} not among --method "
                             f"{','.join(names)}")
        for name, option in owners:
            given.setdefault(name, {})[option.name] = value
    return {name: given.get(name, {}) for name in names if name in METHODS}
