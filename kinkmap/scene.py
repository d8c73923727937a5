"""Scenes and sweep configurations: TOML files in, validated keyword arguments out.

One parser serves both the ``kinkmap sweep`` config files and the scene that
``kinkmap run`` renders (``kinkmap/data/default_scene.toml``), so a ``[maps.NAME]``
table of a scene can be copied into a file of its own and swept as it stands.

Sweep config format
-------------------
Top-level keys are the keyword arguments of :func:`kinkmap.sweep`:

* axes ``D``, ``sigma1`` or ``eta``, ``c``, ``J``, ``r`` and the salt-model parameters
  ``sigma0``, ``gamma_max``, ``temperature``, ``K``, ``bending_stiffness``,
  ``persistence_length``, ``length_unit`` (swept with ``eta``). Each is a number, a list
  of numbers, or a table ``{start, stop, num, spacing = "linear" | "log"}`` (numpy
  linspace / geomspace, both ends included; ``spacing`` defaults to "linear");
* ``method`` (a name or a list of ``"exact"``, ``"rk4"``, ``"ebm"``), ``outputs`` (a list
  of variable names), ``chunks`` (an int, or a table of dimension sizes);
* method options ``rtol`` (exact), ``h`` and ``s_max`` (rk4), ``variant`` (ebm);
* an optional ``[salt]`` table of :class:`kinkmap.SaltModel` keyword arguments.

Unknown keys raise ValueError naming the key and the nearest valid one. The values
themselves are checked by :func:`kinkmap.sweep`.

The module also builds what the scene's figures need (:func:`seed_figure1_data`,
:func:`seed_figure2_data`), traces the kink boundary that matches a map
(:func:`map_boundary`), and renders a whole scene to files (:func:`render_scene`).
Nothing here prints; progress and written files are reported through callbacks.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
import tomllib
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .boundary import boundary
from .centerline import centerline, torsion_from_curvature
from .io import save_map
from .salt import SaltModel
from .solvers import METHODS, orbit, trajectory
from .sweep import SALT_PARAMETERS, sweep

__all__ = [
    "AXIS_KEYS", "SWEEP_KEYS", "Scene", "parse_axis", "parse_axis_text", "sweep_kwargs",
    "load_sweep_config", "load_scene", "default_scene_path", "map_boundary",
    "seed_figure1_data", "seed_figure2_data", "render_scene", "DEFAULT_M",
]

AXIS_KEYS = ("D", "sigma1", "eta", "c", "J", "r") + SALT_PARAMETERS
OPTION_KEYS = tuple(sorted({k for m in METHODS.values() for k in m.defaults}))
SWEEP_KEYS = AXIS_KEYS + ("method", "outputs", "chunks") + OPTION_KEYS + ("salt",)
SALT_KEYS = tuple(f.name for f in dataclasses.fields(SaltModel))
_AXIS_TABLE_KEYS = ("start", "stop", "num", "spacing")
_SPACINGS = ("linear", "log")
_STRING_OPTIONS = ("variant",)

SCENE_KEYS = ("title", "common", "maps", "figure1", "figure2")
_FIGURE_MODEL_KEYS = ("D", "sigma1", "c", "J", "r")
FIGURE1_KEYS = _FIGURE_MODEL_KEYS + ("periods", "num", "h")
FIGURE2_KEYS = _FIGURE_MODEL_KEYS + ("m", "periods", "num")
DEFAULT_M = 0.2
"""Default of the seed's m = omega_3 - a/2 for Figure 2 (the seed gives none; our choice)."""

_MIN_SCALED_NUM = 3
_BOUNDARY_MIN_POINTS = 200


# -- small checks ------------------------------------------------------------------------

def _suggest(name: str, valid) -> str:
    close = difflib.get_close_matches(str(name), list(valid), n=1, cutoff=0.5)
    if not close:  # case slips ("d" for "D", "Sigma1") are the commonest
        close = [v for v in valid if str(v).lower() == str(name).lower()][:1]
    return f" (did you mean {close[0]!r}?)" if close else ""


def _unknown(where: str, what: str, key: str, valid) -> ValueError:
    return ValueError(f"{where}: unknown {what} {key!r}{_suggest(key, valid)}; "
                      f"valid {what}s: {', '.join(valid)}")


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _number(where: str, key: str, value) -> float:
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
    float or numpy.ndarray
        A float for a number, a float64 array of shape (n,) otherwise.

    Raises
    ------
    ValueError
        For a value of the wrong type, an unknown table key (with a suggestion), a
        ``num`` that is not an integer >= 1, or a log spacing with a non-positive end.
    """
    scale = _check_scale(scale)
    if _is_number(value):
        return _number(where, name, value)
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError(f"{where}: {name} is an empty list; give at least one value")
        bad = [v for v in value if not _is_number(v)]
        if bad:
            raise ValueError(f"{where}: {name} must be a list of numbers, found {bad[0]!r}")
        return np.array([float(v) for v in value])
    if isinstance(value, Mapping):
        for key in value:
            if key not in _AXIS_TABLE_KEYS:
                raise _unknown(f"{where}: axis {name}", "key", key, _AXIS_TABLE_KEYS)
        missing = [k for k in ("start", "stop", "num") if k not in value]
        if missing:
            raise ValueError(f"{where}: axis {name} lacks {', '.join(missing)}; an axis table "
                             "is {start = ..., stop = ..., num = ..., spacing = "
                             "\"linear\" | \"log\"}")
        start = _number(where, f"{name}.start", value["start"])
        stop = _number(where, f"{name}.stop", value["stop"])
        num = value["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ValueError(f"{where}: {name}.num must be an integer >= 1, got {num!r}")
        spacing = value.get("spacing", "linear")
        if spacing not in _SPACINGS:
            raise ValueError(f"{where}: {name}.spacing must be \"linear\" or \"log\", got "
                             f"{spacing!r}{_suggest(spacing, _SPACINGS)}")
        if scale != 1.0 and num > 1:
            num = max(_MIN_SCALED_NUM, int(round(num * scale)))
        if spacing == "log":
            if not (start > 0 and stop > 0):
                raise ValueError(f"{where}: {name} has spacing = \"log\", so start and stop "
                                 f"must be > 0; got start={start!r}, stop={stop!r}")
            return np.geomspace(start, stop, num)
        return np.linspace(start, stop, num)
    raise ValueError(f"{where}: {name} must be a number, a list of numbers or a table "
                     f"{{start, stop, num, spacing}}, got {value!r}")


def parse_axis_text(name: str, text: str, *, scale: float = 1.0):
    """An axis from command-line text.

    ``"0.5"`` is a number, ``"0.1,0.2,0.4"`` a list, ``"0.01:0.99:50"`` a linear range
    (start:stop:num) and ``"1e-5:1:50:log"`` a log range.

    Returns
    -------
    float or numpy.ndarray
        As :func:`parse_axis`.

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


def _salt(where: str, table) -> SaltModel:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where}: salt must be a table of SaltModel parameters "
                         f"([salt] with {', '.join(SALT_KEYS)}), got {table!r}")
    for key, value in table.items():
        if key not in SALT_KEYS:
            raise _unknown(f"{where}: [salt]", "key", key, SALT_KEYS)
        _number(where, f"salt.{key}", value)
    try:
        return SaltModel(**table)
    except ValueError as exc:
        raise ValueError(f"{where}: [salt]: {exc}") from None


def sweep_kwargs(config: Mapping, *, where: str = "config", scale: float = 1.0) -> dict:
    """Keyword arguments for :func:`kinkmap.sweep` from a parsed sweep config.

    Parameters
    ----------
    config : mapping
        The config's top-level keys (see the module docstring).
    where : str
        Prefix for error messages (e.g. the file name).
    scale : float, default 1
        Multiplies the ``num`` of every axis table (see :func:`parse_axis`).

    Returns
    -------
    dict
        Ready for ``kinkmap.sweep(**kwargs)``: axes as floats or float64 arrays,
        ``salt`` as a :class:`kinkmap.SaltModel`.

    Raises
    ------
    ValueError
        For an unknown key (naming the nearest valid one) or a value of the wrong type.
    """
    if not isinstance(config, Mapping):
        raise ValueError(f"{where}: a sweep config must be a table of keys, got {config!r}")
    out: dict[str, Any] = {}
    for key, value in config.items():
        if key not in SWEEP_KEYS:
            raise _unknown(where, "key", key, SWEEP_KEYS)
        if key in AXIS_KEYS:
            out[key] = parse_axis(key, value, scale=scale, where=where)
        elif key in ("method", "outputs"):
            out[key] = _names(where, key, value)
        elif key == "chunks":
            out[key] = _chunks(where, value)
        elif key == "salt":
            out[key] = _salt(where, value)
        elif key in _STRING_OPTIONS:
            if not isinstance(value, str):
                raise ValueError(f"{where}: {key} must be a string, got {value!r}")
            out[key] = value
        else:
            out[key] = _number(where, key, value)
    if "D" not in out:
        raise ValueError(f"{where}: no D axis; a sweep needs D (initial curvatures) and "
                         "sigma1 or eta")
    if "sigma1" not in out and "eta" not in out:
        raise ValueError(f"{where}: give sigma1 (interfacial factor) or eta (salt "
                         "concentration, mol/L, with an optional [salt] table)")
    return out


def _read_toml(path) -> dict:
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a TOML file")
    with open(path, "rb") as fh:
        try:
            return tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: not valid TOML: {exc}") from None
        except UnicodeDecodeError as exc:
            raise ValueError(f"{path}: not a text (UTF-8) TOML file: {exc}") from None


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
    return sweep_kwargs(_read_toml(path), where=str(path), scale=scale)


# -- scenes ------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Scene:
    """A parsed scene: the maps to sweep and the seed figures to draw.

    Attributes
    ----------
    title : str
    maps : dict of str to dict
        Map name to :func:`kinkmap.sweep` keyword arguments.
    figure1, figure2 : dict
        Keyword arguments of :func:`seed_figure1_data` and :func:`seed_figure2_data`.
    source : str
        Where the scene was read from.
    """

    title: str
    maps: dict
    figure1: dict
    figure2: dict
    source: str


def default_scene_path():
    """The embedded default scene file (``kinkmap/data/default_scene.toml``)."""
    return resources.files("kinkmap").joinpath("data", "default_scene.toml")


def _figure(where: str, table, keys, common) -> dict:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table, got {table!r}")
    merged = {k: v for k, v in common.items() if k in keys}
    merged.update(table)
    out = {}
    for key, value in merged.items():
        if key not in keys:
            raise _unknown(where, "key", key, keys)
        if key == "D" and isinstance(value, list):
            out[key] = [_number(where, "D", v) for v in value]
        elif key == "num":
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise ValueError(f"{where}: num must be an integer >= 2, got {value!r}")
            out[key] = value
        else:
            out[key] = _number(where, key, value)
    return out


def load_scene(path=None, *, scale: float = 1.0) -> Scene:
    """Read a scene file (default: the embedded default scene).

    Parameters
    ----------
    path : str or os.PathLike, optional
        A scene TOML file; see ``kinkmap/data/default_scene.toml`` for the layout.
    scale : float, default 1
        Multiplies the ``num`` of every map axis table (e.g. 0.1 for a quick look).

    Returns
    -------
    Scene

    Raises
    ------
    FileNotFoundError
        If `path` does not exist.
    ValueError
        For invalid TOML, unknown keys (with a suggestion) or bad values.
    """
    if path is None:
        source = "default scene (kinkmap/data/default_scene.toml)"
        raw = tomllib.loads(default_scene_path().read_text(encoding="utf-8"))
    else:
        source = str(path)
        raw = _read_toml(path)
    for key in raw:
        if key not in SCENE_KEYS:
            raise _unknown(source, "key", key, SCENE_KEYS)
    common = raw.get("common", {})
    if not isinstance(common, Mapping):
        raise ValueError(f"{source}: [common] must be a table, got {common!r}")
    maps_raw = raw.get("maps", {})
    if not isinstance(maps_raw, Mapping) or not all(isinstance(v, Mapping)
                                                    for v in maps_raw.values()):
        raise ValueError(f"{source}: maps must be tables [maps.NAME]")
    maps = {}
    for name, table in maps_raw.items():
        if not name or any(ch in name for ch in "/\\") or name.startswith("."):
            raise ValueError(f"{source}: map name {name!r} cannot be a file name")
        maps[name] = sweep_kwargs({**common, **table}, where=f"{source}: [maps.{name}]",
                                  scale=scale)
    return Scene(
        title=str(raw.get("title", "kinkmap scene")),
        maps=maps,
        figure1=_figure(f"{source}: [figure1]", raw.get("figure1", {}), FIGURE1_KEYS, common),
        figure2=_figure(f"{source}: [figure2]", raw.get("figure2", {}), FIGURE2_KEYS, common),
        source=source,
    )


# -- boundaries that match a map ----------------------------------------------------------

def _scalar_coord(ds: xr.Dataset, name: str, default: float) -> float | None:
    """The map's scalar value of `name`, `default` if absent, None if it is swept."""
    if name in ds.dims:
        return None
    if name in ds.coords:
        return float(ds.coords[name].values)
    return default


def _is_geometric(values: np.ndarray) -> bool:
    if values.size < 3 or np.any(values <= 0):
        return False
    steps = np.diff(np.log(values))
    return bool(np.allclose(steps, steps[0], rtol=1e-6, atol=0))


def map_boundary(ds: xr.Dataset, *, min_points: int = _BOUNDARY_MIN_POINTS):
    """The traced kink boundary over a map's D range, with the map's parameters.

    For a map over D and sigma1, ``kinkmap.boundary(D, along="sigma1")``; over D and eta,
    ``along="eta"`` with the salt model stored in the map's attributes. c, J and r (and
    any salt-model parameter) must be single values in `ds` (select a slice first).

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map (or a slice of one).
    min_points : int
        The boundary is traced at the map's D values, or at this many points spread
        over its D range if the map has fewer.

    Returns
    -------
    xarray.Dataset or None
        The result of :func:`kinkmap.boundary`; None if the map has no D dimension, no
        sigma1 or eta coordinate, or c, J, r or a salt parameter is still swept.
    """
    if "D" not in ds.dims:
        return None
    params = {k: _scalar_coord(ds, k, d) for k, d in (("c", 0.0), ("J", 0.0), ("r", 1.0))}
    if any(v is None for v in params.values()):
        return None
    D = np.asarray(ds["D"].values, dtype=float)
    if D.size < min_points:
        lo, hi = float(D.min()), float(D.max())
        if lo == hi:
            D = np.array([lo])
        elif _is_geometric(np.sort(D)):
            D = np.geomspace(lo, hi, min_points)
        else:
            D = np.linspace(lo, hi, min_points)
    variant = str(ds.attrs.get("option_ebm_variant", "consistent"))
    if variant not in ("consistent", "published"):
        variant = "consistent"
    if "sigma1" in ds.coords:
        return boundary(D, along="sigma1", ebm_variant=variant, **params)
    if "eta" not in ds.coords:
        return None
    try:
        salt = SaltModel.from_attrs(ds.attrs)
    except ValueError:
        return None
    replace = {}
    for name in SALT_PARAMETERS:
        if name in ds.dims:
            return None
        if name in ds.coords:
            replace[name] = float(ds.coords[name].values)
    if replace:
        # bending stiffness and persistence length are tied: keep the one the map swept
        if "bending_stiffness" in replace and "persistence_length" not in replace:
            replace["persistence_length"] = None
        elif "persistence_length" in replace and "bending_stiffness" not in replace:
            replace["bending_stiffness"] = None
        salt = dataclasses.replace(salt, **replace)
    eta = np.asarray(ds["eta"].values, dtype=float)
    eta_range = (0.0, max(10.0, 10.0 * float(np.max(eta))))
    return boundary(D, along="eta", salt=salt, eta_range=eta_range, ebm_variant=variant,
                    **params)


# -- the seed's figures -----------------------------------------------------------------

def _periods_length(D, sigma1, c, J, r, periods) -> float:
    ref = orbit(D, sigma1, c=c, J=J, r=r, method="exact")
    if ref.regime == "oscillation" and math.isfinite(ref.period):
        return periods * ref.period
    if ref.regime == "kink":
        return ref.s_kink
    return 50.0


def seed_figure1_data(*, D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0, periods=2.0, num=2001,
                      h=0.05) -> xr.Dataset:
    """kappa(s) by the exact, RK4 and EBM solvers: the data of the seed's Figure 1.

    Parameters
    ----------
    D, sigma1, c, J, r : float
        The point (default: the seed's, D = 0.8, sigma1 = 1e-5, c = 0.01, J = 0, r = 1).
    periods : float
        Arclength covered, in periods of the exact orbit (up to the kink if it kinks).
    num : int
        Samples of s.
    h : float
        RK4 step.

    Returns
    -------
    xarray.Dataset
        ``kappa_exact``, ``kappa_rk4``, ``kappa_ebm`` over ``s`` (NaN past a kink), with
        the parameters and each method's regime in the attributes.
    """
    s_max = _periods_length(D, sigma1, c, J, r, periods)
    s = np.linspace(0.0, s_max, int(num))
    data, attrs = {}, {"D": D, "sigma1": sigma1, "c": c, "J": J, "r": r, "periods": periods,
                       "option_rk4_h": h}
    for method in ("exact", "rk4", "ebm"):
        opts = {"h": h} if method == "rk4" else {}
        traj = trajectory(D, sigma1, c=c, J=J, r=r, method=method, s=s, **opts)
        data[f"kappa_{method}"] = ("s", traj["kappa"].values,
                                   {"long_name": f"curvature ({method})", "units": "1/l"})
        attrs[f"regime_{method}"] = traj.attrs["regime"]
    return xr.Dataset(data, coords={"s": ("s", s, {"long_name": "arclength", "units": "l"})},
                      attrs=attrs)


def seed_figure2_data(*, D=(0.8, 0.5), sigma1=1e-5, c=0.01, J=0.0, r=1.0, m=DEFAULT_M,
                      periods=2.0, num=2001) -> list[xr.Dataset]:
    """The rod's centreline for each D: the data of the seed's Figure 2.

    kappa(s) from the exact solver, torsion ``tau = m/2 + J/kappa^2`` (MODEL.md; the
    seed gives no m, so `m` is a parameter, default :data:`DEFAULT_M`), centreline from
    :func:`kinkmap.centerline` (Frenet-Serret).

    Parameters
    ----------
    D : float or sequence of float
        One panel per value (default the seed's 0.8 and 0.5).
    sigma1, c, J, r : float
        Model parameters (default the seed's).
    m : float
        The seed's m = omega_3 - a/2 (1/l).
    periods : float
        Rod length in periods of kappa(s) (up to the kink if it kinks).
    num : int
        Samples along the rod.

    Returns
    -------
    list of xarray.Dataset
        :meth:`kinkmap.CenterlineResult.to_dataset` for each D, with attributes D,
        sigma1, c, J, r and m.
    """
    out = []
    for d in np.atleast_1d(np.asarray(D, dtype=float)):
        d = float(d)
        s_max = _periods_length(d, sigma1, c, J, r, periods)
        s = np.linspace(0.0, s_max, int(num))
        kappa = trajectory(d, sigma1, c=c, J=J, r=r, method="exact", s=s)["kappa"].values
        ok = np.isfinite(kappa)
        s, kappa = s[ok], kappa[ok]
        tau = torsion_from_curvature(kappa, J, m)
        ds = centerline(s, kappa, tau).to_dataset()
        ds.attrs.update({"D": d, "sigma1": sigma1, "c": c, "J": J, "r": r, "m": m,
                         "periods": periods})
        out.append(ds)
    return out


# -- rendering a scene ------------------------------------------------------------------

def render_scene(scene: Scene, out_dir, *, figures: bool = False, m: float | None = None,
                 progress: Callable | None = None,
                 report: Callable[[Path], Any] | None = None) -> list[Path]:
    """Sweep every map of `scene` and write maps and figures into `out_dir`.

    For each map NAME: ``NAME.nc`` (the map), ``phase_NAME.png`` (regimes with the traced
    exact and EBM boundaries), ``s_kink_NAME.png`` and, where the map holds exact and
    EBM, ``ebm_error_NAME.png`` (EBM's omega relative error). With ``figures=True``
    also ``omega_NAME.png``, ``r_kappa_max_NAME.png``, ``figure1_seed.png`` and
    ``figure2_seed.png``.

    Parameters
    ----------
    scene : Scene
    out_dir : str or os.PathLike
        Created if missing. Existing files of the same names are replaced (atomically).
    figures : bool
        Also the seed's figures and the extra maps (``kinkmap reproduce``).
    m : float, optional
        Overrides the scene's m for Figure 2.
    progress : callable, optional
        ``progress(done, total, method)`` from each sweep.
    report : callable, optional
        Called with each path once it is written.

    Returns
    -------
    list of pathlib.Path
        The files written, in order.
    """
    from . import plot  # matplotlib only when drawing

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def done(path: Path) -> None:
        written.append(path)
        if report is not None:
            report(path)

    def draw(fig, name: str) -> None:
        path = out / name
        plot.save_figure(fig, path)
        done(path)

    for name, kwargs in scene.maps.items():
        ds = sweep(**kwargs, progress=progress)
        path = out / f"{name}.nc"
        save_map(ds, path)
        done(path)
        bnd = map_boundary(ds)
        draw(plot.phase_diagram(ds, boundary=bnd), f"phase_{name}.png")
        if plot.has_variable(ds, "s_kink"):
            draw(plot.map_plot(ds, "s_kink", boundary=bnd), f"s_kink_{name}.png")
        if plot.has_variable(ds, "ebm_error"):
            draw(plot.map_plot(ds, "ebm_error", boundary=bnd), f"ebm_error_{name}.png")
        if figures:
            for var in ("omega", "r_kappa_max"):
                if plot.has_variable(ds, var):
                    draw(plot.map_plot(ds, var, boundary=bnd), f"{var}_{name}.png")
    if figures:
        draw(plot.seed_figure1(seed_figure1_data(**scene.figure1)), "figure1_seed.png")
        fig2 = dict(scene.figure2)
        if m is not None:
            fig2["m"] = m
        draw(plot.seed_figure2(seed_figure2_data(**fig2)), "figure2_seed.png")
    return written
