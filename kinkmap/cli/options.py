"""Argument types and option groups that several commands share.

The types turn command-line text into values and fail with argparse's one-line usage
error (naming the option and what it takes); the groups (``--c --J --r``, ``--salt``,
``--scale``) are written once so that every command spells and explains them alike.
"""

from __future__ import annotations

import argparse
import math

from ..config import salt_model

__all__ = ["number", "positive_int", "pair", "key_value", "SCALE_HELP", "model_options",
           "salt_option", "salt_from_pairs"]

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
                   help="a SaltModel parameter for eta (repeatable): sigma0 (N/m), "
                        "gamma_max (mol/m^2), temperature (K), K (L/mol), "
                        "bending_stiffness (J m), persistence_length (m), length_unit (m); "
                        "the defaults are illustrative")


def salt_from_pairs(pairs):
    """The :class:`kinkmap.SaltModel` of the ``--salt KEY=VALUE`` pairs.

    Raises
    ------
    ValueError
        For a value that is not a number, an unknown key (with a suggestion) or a value
        the salt model refuses.
    """
    table = {}
    for key, value in pairs:
        try:
            table[key] = float(value)
        except ValueError:
            raise ValueError(f"--salt {key}={value}: {value!r} is not a number") from None
    return salt_model("--salt", table)
