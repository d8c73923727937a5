"""Argument types and option groups that several commands share.

The types turn command-line text into values and fail with argparse's one-line usage
error (naming the option, the text given and what it takes): a number is finite, a count
an integer within bounds (``1e6`` is read as 1000000; ``1e18`` points or a dpi of 100000
are refused here, before any memory is taken), and every flag has the bounds of the
parameter it sets where those are known without the others (``--J >= 0``, ``--r > 0``,
a method option's bounds); the groups (``--c --J --r``, ``--salt``,
``--scale``) are written once so that every command spells and explains them alike. The
methods' flags (``--rtol``, ``--h``, ``--s-max``, ``--variant``, ...) are made from the
method registry (``METHODS[name].options``): a new option of a method is a new flag with
no change here. :func:`path` marks an argument that names a file (or a directory) for the
shell completion script (``kinkmap --print-completion SHELL``, made by shtab).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import shtab

from .. import parameters
from ..checks import suggest
from ..config import salt_model
from ..parameters import PARAMETERS
from ..solvers import METHODS

__all__ = ["StoreGiven", "check_clashes", "number", "number_in", "integer", "positive_int", "dpi", "scale", "pair",
           "key_value", "FIGSIZE_RANGE", "figsize", "style", "figure_options", "DEFAULT_LOOK", "figure_look",
           "complete_look", "look_key",
           "SCALE_HELP", "MAX_COUNT", "DPI_RANGE", "model_options", "salt_option",
           "salt_from_pairs", "method_flags", "method_options", "method_option_values",
           "option_help", "path"]

SCALE_HELP = ("multiply the number of points of every axis table by F (e.g. 0.1 for a "
              "quick look at a tenth of the resolution; at least 3 points per axis)")


MAX_COUNT = 2 ** 53
"""The largest count a flag takes (floats count exactly up to it; no grid comes near)."""
DPI_RANGE = (10, 1200)
"""Resolutions a figure may take: below 10 dpi the fonts cannot be drawn, above 1200 a
figure takes minutes and gigabytes."""


def _shown(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:36]) + "..."


def number(text: str) -> float:
    """A finite float (argparse type)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{_shown(text)} is not a finite number")
    return x


def number_in(low: float = -math.inf, high: float = math.inf, *, open_low: bool = False,
              name: str = ""):
    """An argparse type: a finite float in [low, high] (or (low, high] with `open_low`);
    `name` (the parameter) starts its message, after argparse's "argument --FLAG:".

    Examples
    --------
    >>> number_in(0.0, open_low=True)("2")
    2.0
    """
    def check(text: str) -> float:
        x = number(text)
        if (x <= low if open_low else x < low) or x > high:
            if math.isinf(high):
                allowed = f"be > {low:g}" if open_low else f"be >= {low:g}"
            else:
                allowed = f"lie in {'(' if open_low else '['}{low:g}, {high:g}]"
            raise argparse.ArgumentTypeError(f"{name + ' ' if name else ''}must {allowed}, "
                                             f"got {x:g}")
        return x

    check.__name__ = "number"
    return check


def integer(low: int = 1, high: int = MAX_COUNT):
    """An argparse type: an integer in [low, high]; ``1e6`` is read as 1000000.

    Examples
    --------
    >>> integer(1, 10)("7"), integer(1, 10**7)("1e6")
    (7, 1000000)
    """
    def check(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            try:
                x = float(text)
            except ValueError:
                x = math.nan
            if not (math.isfinite(x) and x == int(x)):
                raise argparse.ArgumentTypeError(f"{_shown(text)} is not an integer") from None
            n = int(x)
        shown = str(n) if abs(n) < 10 ** 15 else f"{n:.3g}"
        if n < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}, got {shown}")
        if n > high:
            raise argparse.ArgumentTypeError(f"must be at most {high}, got {shown}")
        return n

    check.__name__ = "integer"
    return check


positive_int = integer(1, MAX_COUNT)
"""An integer in [1, 2**53] (argparse type)."""

dpi = integer(*DPI_RANGE)
"""A figure's resolution, an integer in :data:`DPI_RANGE` (argparse type)."""

scale = number_in(0.0, 100.0, open_low=True, name="scale")
"""``--scale F``: a factor in (0, 100] on the points of every axis table (argparse type;
the range of :func:`kinkmap.config.parse_axis`'s `scale`)."""


def pair(text: str) -> tuple[float, float]:
    """``LOW,HIGH`` as two finite floats (argparse type)."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected LOW,HIGH, got {text!r}")
    return number(parts[0]), number(parts[1])


FIGSIZE_RANGE = (1.0, 100.0)
"""Widths and heights a figure may take, in inches (a page is 8.3 x 11.7)."""


def figsize(text: str) -> tuple[float, float]:
    """``W,H``: a figure's width and height in inches, each in :data:`FIGSIZE_RANGE`
    (argparse type)."""
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected WIDTH,HEIGHT in inches (e.g. 7,5), got "
                                         f"{_shown(text)}")
    low, high = FIGSIZE_RANGE
    size = tuple(number_in(low, high, name=side)(part)
                 for side, part in zip(("width", "height"), parts))
    return size


def style(text: str) -> str:
    """A matplotlib style sheet: a name of ``matplotlib.style.available`` or an existing
    ``.mplstyle`` file (argparse type; a file is returned as an absolute path)."""
    import matplotlib.style    # only when the flag is given: not for every --help

    if Path(text).is_file():
        return str(Path(text).resolve())
    names = sorted(matplotlib.style.available) + ["default"]
    if text in names:
        return text
    hint = suggest(text, names)
    raise argparse.ArgumentTypeError(
        f"{_shown(text)} is neither a matplotlib style nor a style file "
        + (hint or f"(styles: {', '.join(names)})"))


def figure_options(p, *, dpi_flag: bool = True) -> None:
    """``--dpi``, ``--figsize``, ``--style``: how a command's figures look, spelt alike in
    every command that draws (read back by :func:`figure_look`)."""
    g = p.add_argument_group("figure")
    if dpi_flag:
        g.add_argument("--dpi", type=dpi, default=150,
                       help=f"resolution, {DPI_RANGE[0]} to {DPI_RANGE[1]} (default 150)")
    g.add_argument("--figsize", type=figsize, default=None, metavar="W,H",
                   help="figure size in inches, e.g. 3.4,2.8 for one column of a paper "
                        "(default: the figure's own, 7.5,6.2 for one map); the layout and "
                        "the legend follow")
    g.add_argument("--style", type=style, default=None, metavar="STYLE",
                   help="a matplotlib style for fonts, lines and background: a name of "
                        "matplotlib.style.available (e.g. seaborn-v0_8-paper, "
                        "seaborn-v0_8-talk, grayscale) or a .mplstyle file; kinkmap's "
                        "regime colours and colour maps stay")


DEFAULT_LOOK = {"dpi": 150, "figsize": None, "style": None}
"""A figure's look without figure flags: 150 dpi, its own size, matplotlib's rcParams."""


def figure_look(args=None) -> dict:
    """``{"dpi": N, "figsize": [W, H] or None, "style": NAME or None}``: the figure flags
    (:func:`figure_options`) in `args`, :data:`DEFAULT_LOOK` where a command has none;
    what :func:`kinkmap.cli.plot.save_drawing` applies."""
    size = getattr(args, "figsize", None)
    return {"dpi": getattr(args, "dpi", DEFAULT_LOOK["dpi"]),
            "figsize": list(size) if size else None, "style": getattr(args, "style", None)}


def complete_look(look: dict | None) -> dict:
    """`look` with :data:`DEFAULT_LOOK`'s entries where it has none."""
    return {**DEFAULT_LOOK, **(look or {})}


def look_key(look: dict | None) -> dict:
    """The entries of `look` that differ from :data:`DEFAULT_LOOK`, for a figure's job
    key: a figure drawn without figure flags keeps the key it had before they existed."""
    return {k: v for k, v in complete_look(look).items() if v != DEFAULT_LOOK[k]}


def key_value(text: str) -> tuple[str, str]:
    """``KEY=VALUE`` as two stripped strings (argparse type)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


class StoreGiven(argparse.Action):
    """``store``, also recording the flag in ``namespace.given`` ({dest: flag}), so that
    a command can tell a value the user gave from a default (see :func:`check_clashes`)."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        given = dict(getattr(namespace, "given", None) or {})
        given[self.dest] = option_string
        namespace.given = given


def check_clashes(args, over) -> None:
    """Refuse a parameter given twice: as a flag (``--c``, or a ``--salt`` key) and as an
    ``--over`` axis, or twice as an ``--over`` axis; `over` is the (name, text) pairs."""
    flags = dict(getattr(args, "given", None) or {})
    flags.update({key: f"--salt {key}=..." for key, _ in getattr(args, "salt", None) or []})
    seen = {}
    for name, text in over:
        if name in seen:
            raise ValueError(f"--over {name}={seen[name]} and --over {name}={text} both give "
                             f"{name}: give one --over per parameter")
        if name in flags:
            raise ValueError(f"{flags[name]} and --over {name}={text} both give {name}: a "
                             "parameter is either fixed or swept; drop one")
        seen[name] = text


def path(action: argparse.Action, *, directory: bool = False) -> argparse.Action:
    """`action`, a command's argument, completed as a file name (a directory name with
    `directory`) by the shell completion script (``kinkmap --print-completion SHELL``,
    made by shtab); returns `action`."""
    action.complete = shtab.DIRECTORY if directory else shtab.FILE
    return action


def _bounded(name: str):
    """The argparse type of parameter `name`: a number within its registry bounds."""
    record = PARAMETERS[name]
    return number_in(*record.bounds, open_low=record.low_open, name=name)


def model_options(p: argparse.ArgumentParser) -> None:
    """--c, --J and --r: Eq. 9's integration constants and the cross-section radius."""
    p.add_argument("--c", type=_bounded("c"), default=0.0, metavar="C", action=StoreGiven,
                   help="integration constant c (1/l^2; default 0; the seed's is 0.01)")
    p.add_argument("--J", type=_bounded("J"), default=0.0, metavar="J",
                   action=StoreGiven, help="integration constant J = 0 or J r^3 >= 1e-50 (1/l^3; default 0)")
    p.add_argument("--r", type=_bounded("r"), default=1.0,
                   metavar="R", action=StoreGiven,
                   help="cross-section radius r > 0 (l; default 1)")


def salt_option(p: argparse.ArgumentParser) -> None:
    """--salt KEY=VALUE (repeatable): the salt model's parameters; read by
    :func:`salt_from_pairs`."""
    p.add_argument("--salt", type=key_value, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="the salt model for eta (repeatable): model=szyszkowski (default, "
                        "Eq. 12), linear, table, seawater (Nayar et al. 2014) or "
                        "seawater_sharqawy2010, and its parameters, e.g. "
                        "sigma0 (N/m), gamma_max (mol/m^2, < 0 raises the tension), "
                        "temperature (K), K (L/mol), increment (N/m per mol/L), "
                        "file (a table's CSV), bending_stiffness (J m), "
                        "persistence_length (m), length_unit (m); Eq. 12's defaults are "
                        "illustrative")


def salt_from_pairs(pairs):
    """The salt model of the ``--salt KEY=VALUE`` pairs (``model=`` picks the law).

    A key's value is read as the parameter registry types it (:mod:`kinkmap.parameters`):
    text for ``model`` and the text parameters (``file``, ``source``, ...), true/false for
    a flag (``extrapolate``), a number otherwise.

    Raises
    ------
    ValueError
        For a value that is not a number, an unknown key (with a suggestion) or a value
        the salt model refuses.
    """
    table = {}
    for key, value in pairs:
        record = parameters.salt_key(key)
        kind = str if key == "model" else (float if record is None else record.type)
        if kind is str:
            table[key] = value
        elif kind is bool:
            if value.lower() not in ("true", "false"):
                raise ValueError(f"--salt {key}={value}: give true or false")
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
        if option.choices is not None:
            kwargs = {"choices": option.choices}
        else:   # the widest bounds of the methods declaring it; each method checks its own
            low = min(o.bounds[0] for _, o in owners if o.bounds is not None)
            high = max(o.bounds[1] for _, o in owners if o.bounds is not None)
            who = f"{owners[0][0]} option {option.name}" if len(owners) == 1 else option.name
            kwargs = {"type": number_in(low, high, name=who)}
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
