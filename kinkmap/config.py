"""Sweep configurations: TOML tables in, validated :func:`kinkmap.sweep` keyword arguments out.

One schema serves the ``kinkmap sweep`` config files and the ``[maps.NAME]`` tables of a
scene (:mod:`kinkmap.scene`), so a map of a scene can be copied into a file of its own
and swept as it stands.

Format
------
Top-level keys are the keyword arguments of :func:`kinkmap.sweep`:

* axes ``D``, ``sigma1`` or ``eta``, ``c``, ``J``, ``r`` and the salt-model parameters
  ``sigma0``, ``gamma_max``, ``temperature``, ``K``, ``bending_stiffness``,
  ``persistence_length``, ``length_unit``, ... (swept with ``eta``: every scalar
  parameter of :data:`kinkmap.parameters.SALT_PARAMETERS`, a law's of your own too).
  Each is a number, a list of numbers, or a table ``{start, stop, num, spacing =
  "linear" | "log"}`` (numpy linspace / geomspace, both ends included; ``spacing``
  defaults to "linear");
* ``method`` (a name or a list of ``"exact"``, ``"rk4"``, ``"ebm"``), ``outputs`` (a list
  of variable names), ``chunks`` (an int, or a table of dimension sizes);
* the methods' options (:data:`OPTION_KEYS`, declared in ``METHODS[name].options``:
  ``rtol`` of exact, ``h`` and ``s_max`` of rk4, ``variant`` of ebm);
* an optional ``[salt]`` table: ``model = "szyszkowski" | "linear" | "table" |
  "seawater"`` or any law of ``kinkmap.salt.LAWS`` (default "szyszkowski", Eq. 12) and
  that model's keyword arguments (:func:`salt_keys`, typed by the parameter registry); a
  table model takes ``eta`` and ``sigma`` lists or ``file``, a CSV path relative to the
  TOML file;
* an optional ``[physical]`` table (:class:`kinkmap.units.PhysicalScene`): ``radius``,
  ``length_unit``, ``persistence_length`` or ``bending_stiffness``, ``temperature``
  (numbers in SI units or text with a unit, "1 nm", "25 degC"), and axes in physical
  units: ``tension`` (with ``tension_unit``, default "N/m") for sigma1,
  ``concentration`` (``concentration_unit``, default "mol/L") for eta, ``curvature``
  (``curvature_unit``, default "1/nm") for D. The ``[salt]`` table takes its
  temperature, A and l from it;
* ``negative_sigma`` ("allow" or "error", see :func:`kinkmap.sweep`).

Unknown keys raise ValueError naming the key and the nearest valid one; types are
checked here, the values themselves by :func:`kinkmap.sweep`. Nothing here prints.
"""

from __future__ import annotations

import math
import numbers
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import parameters
from .grids import LazyAxis, MappedAxis, RangeAxis
from .checks import suggest
from .parameters import MECHANICS, Names
from .salt import DEFAULT_LAW, LAWS, find_law, make_salt
from .solvers import METHODS
from .text import bytes_text

__all__ = [
    "AXIS_KEYS", "OPTION_KEYS", "SWEEP_KEYS", "SALT_KEYS", "parse_axis", "parse_axis_text",
    "sweep_kwargs", "load_sweep_config", "salt_model", "salt_keys", "read_toml",
    "check_number", "unknown_key",
]

AXIS_KEYS = parameters.AXIS_PARAMETERS
"""Keys whose value is an axis (a number, a list or a range table): Eq. 9's numbers, eta
and every salt parameter of the registry (a live view: a salt law defined later adds its
own)."""
OPTION_KEYS = tuple(sorted({k for m in METHODS.values() for k in m.options}))
"""The methods' option names (``METHODS[name].options``), as :func:`kinkmap.sweep` takes
them."""
SWEEP_KEYS = Names(lambda: AXIS_KEYS + ("method", "outputs", "chunks") + OPTION_KEYS
                   + ("salt", "physical", "negative_sigma"))
"""Every top-level key of a sweep config."""
SALT_KEYS = LAWS[DEFAULT_LAW].spec_keys()
"""The keys of a ``[salt]`` table of the default model (:class:`kinkmap.SaltModel`'s
fields); every model's: :func:`salt_keys`."""


def salt_keys(model: str) -> tuple[str, ...]:
    """The keys of a ``[salt]`` table for salt model `model` (a key of ``salt.LAWS``),
    ``model`` itself included (``SaltLaw.spec_keys``)."""
    cls = find_law(model)
    if cls is None:
        raise KeyError(model)
    return ("model", *cls.spec_keys())

_AXIS_TABLE_KEYS = ("start", "stop", "num", "spacing")
_SPACINGS = ("linear", "log")
_STRING_OPTIONS = tuple(sorted({k for m in METHODS.values() for k, o in m.options.items()
                                 if o.type is str}))
_MIN_SCALED_NUM = 3


# -- checks shared with the scene files -------------------------------------------------

def unknown_key(where: str, what: str, key: str, valid) -> ValueError:
    """The error for an unknown `key`: names it, the closest valid one and all of them.

    Parameters
    ----------
    where : str
        Prefix of the message (the file, the table).
    what : str
        What the key is (e.g. "key").
    key : str
        What was given.
    valid : sequence of str
        What is allowed.

    Returns
    -------
    ValueError
        To be raised by the caller.
    """
    return ValueError(f"{where}: unknown {what} {key!r}{suggest(key, valid)}; "
                      f"valid {what}s: {', '.join(valid)}")


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def check_number(where: str, key: str, value) -> float:
    """`value` as a float if it is a finite real number (not a bool).

    Raises
    ------
    ValueError
        Naming `where`, `key` and `value` otherwise.
    """
    if not _is_number(value):
        raise ValueError(f"{where}: {key} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{where}: {key} must be finite, got {value!r}")
    return x


def _check_scale(scale) -> float:
    if not _is_number(scale) or not (0.0 < float(scale) <= 100.0):
        raise ValueError(f"scale must be a number in (0, 100], got {scale!r}")
    return float(scale)


TOML_BYTES_PER_BYTE = 5
"""Memory per byte of a TOML file while it is read (tomllib holds its bytes, its text and a
Python float per number; measured 4.0 for a 40 MB list of floats, plus the array made of
the list)."""


def _check_toml_size(path: Path) -> None:
    """Refuse (BudgetError) a TOML file too big to read into the memory available."""
    from .estimate import MEMORY_FRACTION, BudgetError
    from .machine import available_memory

    try:
        size = path.stat().st_size
    except OSError:
        return                              # open() below says why
    need = TOML_BYTES_PER_BYTE * size
    available = available_memory()
    if need > MEMORY_FRACTION * available:
        raise BudgetError(
            f"{path}: the file is {bytes_text(size)}; reading it needs about "
            f"{bytes_text(need)} of memory, more than {MEMORY_FRACTION:.0%} of the "
            f"{bytes_text(available)} available. Give long axes as tables "
            "{start = ..., stop = ..., num = ...} instead of lists of numbers")


def read_toml(path) -> dict:
    """A TOML file as a dict; every failure is a ValueError or OSError naming `path`.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    kinkmap.budget.BudgetError
        (a ValueError) If reading it would need more than half the memory available
        (:data:`TOML_BYTES_PER_BYTE` per byte of the file).
    ValueError
        If it is a directory, not UTF-8 text, or not valid TOML.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a TOML file")
    _check_toml_size(path)
    with open(path, "rb") as fh:
        try:
            return tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: not valid TOML: {exc}") from None
        except UnicodeDecodeError as exc:
            raise ValueError(f"{path}: not a text (UTF-8) TOML file: {exc}") from None


# -- axes -------------------------------------------------------------------------------

def parse_axis(name: str, value: Any, *, scale: float = 1.0, where: str = "config"):
    """One axis of a sweep from its config value.

    Parameters
    ----------
    name : str
        The key (used in messages).
    value : number, list of numbers, or mapping
        A number gives a scalar; a list a 1-D array; a table ``{start, stop, num,
        spacing}`` ``numpy.linspace(start, stop, num)`` (``spacing = "linear"``, the
        default) or ``numpy.geomspace(start, stop, num)`` (``"log"``).
    scale : float, default 1
        Multiplies ``num`` of a table (rounded, at least 3), to shrink or refine grids;
        numbers and lists are left as they are.
    where : str
        Prefix for error messages (e.g. the file name).

    Returns
    -------
    float, numpy.ndarray or kinkmap.budget.RangeAxis
        A float for a number, a float64 array of shape (n,) for a list, and for a table a
        :class:`kinkmap.budget.RangeAxis`: the same values (``numpy.asarray`` makes them,
        bitwise those of linspace / geomspace), known by their size and ends until then,
        so that a sweep too big to fit is refused before its axes exist.

    Raises
    ------
    ValueError
        For a value of the wrong type, an unknown table key (with a suggestion), a
        ``num`` that is not an integer >= 1, or a log spacing with a non-positive end.
    """
    scale = _check_scale(scale)
    if _is_number(value):
        return check_number(where, name, value)
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError(f"{where}: {name} is an empty list; give at least one value")
        bad = next((v for v in value if not _is_number(v)), None)
        if bad is not None:
            raise ValueError(f"{where}: {name} must be a list of numbers, found {bad!r}")
        return np.fromiter((float(v) for v in value), dtype=float, count=len(value))
    if isinstance(value, Mapping):
        for key in value:
            if key not in _AXIS_TABLE_KEYS:
                raise unknown_key(f"{where}: axis {name}", "key", key, _AXIS_TABLE_KEYS)
        missing = [k for k in ("start", "stop", "num") if k not in value]
        if missing:
            raise ValueError(f"{where}: axis {name} lacks {', '.join(missing)}; an axis table "
                             "is {start = ..., stop = ..., num = ..., spacing = "
                             "\"linear\" | \"log\"}")
        start = check_number(where, f"{name}.start", value["start"])
        stop = check_number(where, f"{name}.stop", value["stop"])
        num = value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ValueError(f"{where}: {name}.num must be an integer >= 1, got {num!r}")
        spacing = value.get("spacing", "linear")
        if spacing not in _SPACINGS:
            raise ValueError(f"{where}: {name}.spacing must be \"linear\" or \"log\", got "
                             f"{spacing!r}{suggest(spacing, _SPACINGS)}")
        if scale != 1.0 and num > 1:
            num = max(_MIN_SCALED_NUM, int(round(num * scale)))
        if spacing == "log":
            if not (start > 0 and stop > 0):
                raise ValueError(f"{where}: {name} has spacing = \"log\", so start and stop "
                                 f"must be > 0; got start={start!r}, stop={stop!r}")
        # not made here: an estimate can refuse a grid too big to exist (kinkmap.budget)
        return RangeAxis(start, stop, num, spacing)
    raise ValueError(f"{where}: {name} must be a number, a list of numbers or a table "
                     f"{{start, stop, num, spacing}}, got {value!r}")


def parse_axis_text(name: str, text: str, *, scale: float = 1.0):
    """An axis from command-line text.

    ``"0.5"`` is a number, ``"0.1,0.2,0.4"`` a list, ``"0.01:0.99:50"`` a linear range
    (start:stop:num) and ``"1e-5:1:50:log"`` a log range.

    Returns
    -------
    float, numpy.ndarray or kinkmap.budget.RangeAxis
        As :func:`parse_axis` (a range is a RangeAxis).

    Raises
    ------
    ValueError
        If the text is none of these forms.
    """
    where = f"--{name}"
    text = text.strip()

    def num(part):
        try:
            return float(part)
        except ValueError:
            raise ValueError(f"{where}: {part!r} is not a number (give a number, a list "
                             "a,b,c, or a range start:stop:num[:log])") from None

    if ":" in text:
        parts = text.split(":")
        if len(parts) not in (3, 4):
            raise ValueError(f"{where}: a range is start:stop:num or start:stop:num:log, "
                             f"got {text!r}")
        try:
            n = int(parts[2])
        except ValueError:
            raise ValueError(f"{where}: num must be an integer, got {parts[2]!r}") from None
        table = {"start": num(parts[0]), "stop": num(parts[1]), "num": n}
        if len(parts) == 4:
            table["spacing"] = parts[3]
        return parse_axis(name, table, scale=scale, where=where)
    if "," in text:
        return parse_axis(name, [num(p) for p in text.split(",") if p.strip()], where=where)
    return parse_axis(name, num(text), where=where)


# -- sweep configs ----------------------------------------------------------------------

def _names(where: str, key: str, value) -> str | list[str]:
    if isinstance(value, str):
        return value
    if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        return list(value)
    raise ValueError(f"{where}: {key} must be a name or a list of names, got {value!r}")


def _chunks(where: str, value):
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    if isinstance(value, Mapping):
        for dim, size in value.items():
            if isinstance(size, bool) or not isinstance(size, int):
                raise ValueError(f"{where}: chunks.{dim} must be an integer, got {size!r}")
        return dict(value)
    raise ValueError(f"{where}: chunks must be an integer or a table of dimension sizes, "
                     f"got {value!r}")


def salt_model(where: str, table, *, base_dir=None, mechanics=None):
    """A salt model from a ``[salt]`` table (or ``--salt KEY=VALUE`` pairs).

    Parameters
    ----------
    where : str
        Prefix for error messages (the file, or the command-line flag).
    table : mapping
        ``model`` (default "szyszkowski": :class:`kinkmap.SaltModel`; "linear",
        "table", "seawater") and that model's keyword arguments (:func:`salt_keys`):
        numbers, except a table's ``eta``/``sigma`` lists, ``extrapolate`` (a bool) and
        ``source``, ``file``, ``eta_unit``, ``sigma_unit`` (strings).
    base_dir : path, optional
        Directory a table model's relative ``file`` is read from (the TOML file's);
        default the working directory.
    mechanics : mapping, optional
        ``temperature``, ``bending_stiffness``, ``length_unit`` of a physical scene, used
        where `table` does not set them (and sets no persistence length).

    Returns
    -------
    kinkmap.SaltLaw

    Raises
    ------
    ValueError
        For a table that is not a mapping, an unknown model or key (with a suggestion),
        a value of the wrong type, or one the salt model refuses.
    """
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: salt must be a table of salt-model parameters "
                         f"([salt] with model = {' | '.join(repr(k) for k in LAWS)} and its "
                         f"keys, e.g. {', '.join(SALT_KEYS)}), got {table!r}")
    spec = dict(table)
    model = spec.get("model", DEFAULT_LAW)
    if find_law(model) is None:
        raise ValueError(f"{where}: [salt]: unknown model {model!r}{suggest(str(model), LAWS)}; "
                         f"valid models: {', '.join(LAWS)}")
    valid = salt_keys(model)
    for key, value in spec.items():
        if key not in valid:
            named = f" (model {model!r})" if "model" in spec else ""
            raise unknown_key(f"{where}: [salt]{named}", "key", key, valid)
        if key == "model":
            continue
        record = parameters.salt_key(key)      # its type: the registry's
        kind = float if record is None else record.type
        if kind is str:
            if not isinstance(value, str):
                raise ValueError(f"{where}: salt.{key} must be a string, got {value!r}")
        elif kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"{where}: salt.{key} must be true or false, "
                                 f"got {value!r}")
        elif kind is tuple:
            if not (isinstance(value, list) and all(_is_number(v) for v in value)):
                raise ValueError(f"{where}: salt.{key} must be a list of numbers, "
                                 f"got {value!r}")
        else:
            check_number(where, f"salt.{key}", value)
    if mechanics:
        free = [k for k in MECHANICS if k in spec]
        if free and set(free) != {"length_unit"}:
            raise ValueError(f"{where}: [salt] sets {', '.join(free)}, which [physical] "
                             "already sets; set them in [physical] only")
        for k, v in mechanics.items():
            if k in valid:
                spec.setdefault(k, v)
    if "file" in spec and base_dir is not None:
        path = Path(spec["file"])
        spec["file"] = str(path if path.is_absolute() else Path(base_dir) / path)
    try:
        return make_salt(spec)
    except (ValueError, OSError) as exc:
        raise ValueError(f"{where}: [salt]: {exc}") from None


def sweep_kwargs(config: Mapping, *, where: str = "config", scale: float = 1.0,
                 base_dir=None) -> dict:
    """Keyword arguments for :func:`kinkmap.sweep` from a parsed sweep config.

    Parameters
    ----------
    config : mapping
        The config's top-level keys (see the module docstring).
    where : str
        Prefix for error messages (e.g. the file name).
    scale : float, default 1
        Multiplies the ``num`` of every axis table (see :func:`parse_axis`).
    base_dir : path, optional
        Directory relative file names (a table salt model's ``file``) are read from.

    Returns
    -------
    dict
        Ready for ``kinkmap.sweep(**kwargs)``: axes as floats or float64 arrays,
        ``salt`` as a :class:`kinkmap.SaltLaw`.

    Raises
    ------
    ValueError
        For an unknown key (naming the nearest valid one) or a value of the wrong type.
    """
    if not isinstance(config, Mapping):
        raise ValueError(f"{where}: a sweep config must be a table of keys, got {config!r}")
    out: dict[str, Any] = {}
    phys = config.get("physical")
    if isinstance(phys, Mapping):
        for axis, target in (("tension", "sigma1"), ("concentration", "eta"),
                             ("curvature", "D")):
            if axis in phys and target in config:
                raise ValueError(f"{where}: give {target} or [physical] {axis}, not both "
                                 f"({axis} is converted to {target})")
    for key, value in config.items():
        if key not in SWEEP_KEYS:
            raise unknown_key(where, "key", key, SWEEP_KEYS)
        if key in AXIS_KEYS:
            out[key] = parse_axis(key, value, scale=scale, where=where)
        elif key in ("method", "outputs"):
            out[key] = _names(where, key, value)
        elif key == "chunks":
            out[key] = _chunks(where, value)
        elif key == "salt":
            continue                       # after [physical], which sets its mechanics
        elif key == "physical":
            out.update(_physical(where, value, scale=scale))
        elif key == "negative_sigma":
            if not isinstance(value, str):
                raise ValueError(f"{where}: negative_sigma must be a string, got {value!r}")
            out[key] = value
        elif key in _STRING_OPTIONS:
            if not isinstance(value, str):
                raise ValueError(f"{where}: {key} must be a string, got {value!r}")
            out[key] = value
        else:
            out[key] = check_number(where, key, value)
    if "salt" in config:
        phys = out.get("physical")
        out["salt"] = salt_model(where, config["salt"], base_dir=base_dir,
                                 mechanics=None if phys is None else phys.salt_mechanics())
    if "D" not in out:
        raise ValueError(f"{where}: no D axis; a sweep needs D (initial curvatures) and "
                         "sigma1 or eta")
    if "sigma1" not in out and "eta" not in out:
        raise ValueError(f"{where}: give sigma1 (interfacial factor) or eta (salt "
                         "concentration, mol/L, with an optional [salt] table)")
    return out


def _physical(where: str, table, *, scale: float) -> dict:
    """sweep kwargs from a ``[physical]`` table: ``physical`` and the axes it converts."""
    from .units import PHYSICAL_KEYS, PhysicalScene

    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: physical must be a table ([physical] with "
                         f"{', '.join(PHYSICAL_KEYS)}), got {table!r}")
    for key in table:
        if key not in PHYSICAL_KEYS:
            raise unknown_key(f"{where}: [physical]", "key", key, PHYSICAL_KEYS)
    scene = PhysicalScene.from_table(table, where=f"{where}: [physical]")
    out: dict[str, Any] = {"physical": scene}
    for axis, target, convert, default in (("tension", "sigma1", scene.sigma1, "N/m"),
                                           ("concentration", "eta", scene.eta, "mol/L"),
                                           ("curvature", "D", scene.D, "1/nm")):
        if axis not in table:
            if f"{axis}_unit" in table:
                raise ValueError(f"{where}: [physical] has {axis}_unit but no {axis}")
            continue
        unit = table.get(f"{axis}_unit", default)
        if not isinstance(unit, str):
            raise ValueError(f"{where}: [physical] {axis}_unit must be a string, got {unit!r}")
        values = parse_axis(axis, table[axis], scale=scale, where=f"{where}: [physical]")
        fn = _Convert(convert, unit, f"{where}: [physical]")
        if isinstance(values, LazyAxis):
            # converted a block at a time once the sweep fits; the ends (and so, for a
            # monotonic axis, every value's plausibility) are checked now
            fn(values.head(1))
            fn(values[-1:])
            out[target] = MappedAxis(values, fn)
        else:
            out[target] = fn(np.atleast_1d(values)) if np.ndim(values) else fn(values)
    return out


class _Convert:
    """A [physical] axis's conversion to Eq. 9's numbers (``PhysicalScene.sigma1`` etc.)
    as a picklable function of a block of values (or of one number), its errors
    prefixed with `where`."""

    def __init__(self, convert, unit: str, where: str):
        self.convert, self.unit, self.where = convert, unit, where

    def __call__(self, values):
        try:
            if np.ndim(values):
                return self.convert([(float(v), self.unit) for v in values])
            return self.convert((float(values), self.unit))
        except ValueError as exc:
            raise ValueError(f"{self.where}: {exc}") from None

    def spec(self) -> dict:
        """The conversion as asked for: which of the scene's conversions, from which unit
        (the scene itself is part of the sweep's identity)."""
        return {"convert": getattr(self.convert, "__name__", repr(self.convert)),
                "unit": self.unit}


def load_sweep_config(path, *, scale: float = 1.0) -> dict:
    """Read a sweep config file into :func:`kinkmap.sweep` keyword arguments.

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file (format in the module docstring).
    scale : float, default 1
        Multiplies the ``num`` of every axis table.

    Returns
    -------
    dict
        As :func:`sweep_kwargs`.

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ValueError
        If it is not valid TOML or holds an unknown key or a bad value; the message
        starts with the path.
    """
    return sweep_kwargs(read_toml(path), where=str(path), scale=scale,
                        base_dir=Path(path).parent)
