"""Scenes: a set of maps and the seed's figures, read from TOML and rendered to files.

A scene file (``kinkmap/data/default_scene.toml`` is the one ``kinkmap run`` and
``kinkmap reproduce`` render) holds ``[maps.NAME]`` tables, each a sweep config in the
schema of :mod:`kinkmap.config`, and the ``[figure1]`` / ``[figure2]`` tables of the
seed's figures (:mod:`kinkmap.seed`). :func:`render_scene` sweeps the maps, traces the
kink boundary that matches each (:func:`map_boundary`) and writes maps and figures.
Nothing here prints; progress and written files are reported through callbacks.

Every output carries a job key (:mod:`kinkmap.io`'s rule for existing files) made of
what decides that file: a map a key of its name and sweep arguments in the scene, a
figure or boundary that of its map and what it draws, a seed figure its table. So
rendering the same scene again replaces its own files (``kinkmap run`` in a checkout
whose ``results/`` holds the committed outputs), while a file of another scene or of the
user in the way is refused before anything is computed (:func:`check_scene_outputs`).
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .budget import estimate_figure, estimate_sweep
from .boundary import boundary
from .config import check_number, read_toml, sweep_kwargs, unknown_key
from .grids import spacing
from .io import JOB_ATTR, OutputExistsError, check_output, job_key, save_map, save_netcdf
from .salt import SaltLaw
from .seed import estimate_seed_figure, seed_figure1_data, seed_figure2_data
from .solvers import boundary_tracer
from .parameters import SALT_PARAMETERS
from .sweep import sweep

__all__ = ["SCENE_KEYS", "FIGURE1_KEYS", "FIGURE2_KEYS", "Scene", "load_scene",
           "default_scene_path", "SHIPPED_SCENES", "map_boundary", "render_scene",
           "scene_outputs", "check_scene_outputs"]

SHIPPED_SCENES = {"default": "default_scene.toml", "salts": "salt_scenes.toml"}
"""Scenes shipped in ``kinkmap/data``, by the name ``kinkmap run --scene NAME`` takes."""

SCENE_KEYS = ("title", "common", "maps", "figure1", "figure2", "boundaries")
"""The top-level keys of a scene file."""
_FIGURE_MODEL_KEYS = ("D", "sigma1", "c", "J", "r")
FIGURE1_KEYS = _FIGURE_MODEL_KEYS + ("periods", "num", "h")
"""The keys of ``[figure1]`` (:func:`kinkmap.seed.seed_figure1_data`'s arguments)."""
FIGURE2_KEYS = _FIGURE_MODEL_KEYS + ("m", "periods", "num")
"""The keys of ``[figure2]`` (:func:`kinkmap.seed.seed_figure2_data`'s arguments)."""

_BOUNDARY_MIN_POINTS = 200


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
        Keyword arguments of :func:`kinkmap.seed.seed_figure1_data` and
        :func:`kinkmap.seed.seed_figure2_data`.
    source : str
        Where the scene was read from.
    boundaries : bool
        Also write each map's traced boundary (``boundary_NAME.nc`` and ``.png``).
    """

    title: str
    maps: dict
    figure1: dict
    figure2: dict
    source: str
    boundaries: bool = False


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
            raise unknown_key(where, "key", key, keys)
        if key == "D" and isinstance(value, list):
            out[key] = [check_number(where, "D", v) for v in value]
        elif key == "num":
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise ValueError(f"{where}: num must be an integer >= 2, got {value!r}")
            out[key] = value
        else:
            out[key] = check_number(where, key, value)
    return out


def load_scene(path=None, *, scale: float = 1.0) -> Scene:
    """Read a scene file (default: the embedded default scene).

    Parameters
    ----------
    path : str or os.PathLike, optional
        A scene TOML file (see ``kinkmap/data/default_scene.toml`` for the layout), or
        the name of a shipped scene (:data:`SHIPPED_SCENES`: "default", "salts") when
        no such file exists.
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
    if path is None or (str(path) in SHIPPED_SCENES and not Path(path).exists()):
        key = "default" if path is None else str(path)
        name = SHIPPED_SCENES[key]
        source = f"{key} scene (kinkmap/data/{name})"
        raw = tomllib.loads(resources.files("kinkmap").joinpath("data", name)
                            .read_text(encoding="utf-8"))
        path = None
    else:
        source = str(path)
        raw = read_toml(path)
    for key in raw:
        if key not in SCENE_KEYS:
            raise unknown_key(source, "key", key, SCENE_KEYS)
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
                                  scale=scale,
                                  base_dir=None if path is None else Path(path).parent)
    return Scene(
        title=str(raw.get("title", "kinkmap scene")),
        maps=maps,
        figure1=_figure(f"{source}: [figure1]", raw.get("figure1", {}), FIGURE1_KEYS, common),
        figure2=_figure(f"{source}: [figure2]", raw.get("figure2", {}), FIGURE2_KEYS, common),
        source=source,
        boundaries=_flag(source, "boundaries", raw.get("boundaries", False)),
    )


def _flag(where, key, value) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{where}: {key} must be true or false, got {value!r}")
    return value


# -- boundaries that match a map ----------------------------------------------------------

def _scalar_coord(ds: xr.Dataset, name: str, default: float) -> float | None:
    """The map's scalar value of `name`, `default` if absent, None if it is swept."""
    if name in ds.dims:
        return None
    if name in ds.coords:
        return float(ds.coords[name].values)
    return default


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
    call = _boundary_call(ds, min_points)
    return None if call is None else boundary(call[0], **call[1])


def _boundary_call(ds: xr.Dataset, min_points: int = _BOUNDARY_MIN_POINTS):
    """``(D, kwargs)`` of the :func:`kinkmap.boundary` call matching map `ds`, or None
    (see :func:`map_boundary`); reads only coordinates and attributes, so a lazy
    template answers too."""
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
        elif lo > 0 and spacing(np.log(np.sort(D))) == "linear":  # geometric D
            D = np.geomspace(lo, hi, min_points)
        else:
            D = np.linspace(lo, hi, min_points)
    tracer = boundary_tracer()
    option = tracer.boundary_option
    variant = str(tracer.options_from_attrs(ds.attrs).get(option.name, option.default))
    if variant not in option.choices:  # a map without EBM, or from a foreign writer
        variant = option.default
    if "sigma1" in ds.coords:
        return D, dict(along="sigma1", ebm_variant=variant, **params)
    if "eta" not in ds.coords:
        return None
    try:
        salt = SaltLaw.from_attrs(ds.attrs)
    except ValueError:
        return None
    replace = {}
    for name in SALT_PARAMETERS:
        if name in ds.dims:
            return None
        if name in ds.coords:
            replace[name] = float(ds.coords[name].values)
    if replace:
        # the rule by which kinkmap.sweep rebuilt the map's model for its salt axes
        salt = salt.with_parameters(**replace)
    eta = np.asarray(ds["eta"].values, dtype=float)
    v_lo, v_hi = salt.eta_valid          # a table's ends, seawater's 40 g/kg
    eta_range = (max(0.0, v_lo), min(v_hi, max(10.0, 10.0 * float(np.max(eta)))))
    return D, dict(along="eta", salt=salt, eta_range=eta_range, ebm_variant=variant,
                   **params)


# -- rendering a scene ------------------------------------------------------------------

def _extra_maps(figures: bool) -> tuple[str, ...]:
    """The variables drawn as ``VAR_NAME.png`` beside each phase diagram."""
    return ("s_kink", "ebm_error") + (("omega", "r_kappa_max") if figures else ())


def scene_outputs(scene: Scene, out_dir, *, figures: bool = False,
                  m: float | None = None) -> dict[Path, str]:
    """The files :func:`render_scene` writes, each with its job key, computing nothing.

    Parameters
    ----------
    scene : Scene
    out_dir : str or os.PathLike
    figures : bool
    m : float, optional
        As for :func:`render_scene`.

    Returns
    -------
    dict of pathlib.Path to str
        Output path (in `out_dir`) to the key the file carries: a map a key of its name
        and its sweep's arguments as the scene gives them, a figure or boundary file a
        key of its map's and of what it draws, a seed figure a key of its table.
    """
    from . import plot  # matplotlib only when drawing

    out = Path(out_dir)
    outputs: dict[Path, str] = {}
    if figures:
        # the seed figures' samples (num, per D value) first (BudgetError)
        estimate_seed_figure(1, **scene.figure1).check()
        estimate_seed_figure(2, **scene.figure2).check()
    for name, kwargs in scene.maps.items():
        # the scene sweeps each map in memory: refuse that first (BudgetError), in its terms
        estimate_sweep(kwargs, route="in memory").check()
        template = sweep(**{**kwargs, "chunks": {}})     # lazy: which files, not their keys
        # the scene's own inputs, not the map's attributes: a kinkmap that records more in
        # a map still recognises the files the same scene wrote before
        key = job_key("scene map", {"name": name, "sweep": kwargs})
        outputs[out / f"{name}.nc"] = key
        outputs[out / f"phase_{name}.png"] = job_key("figure", {"map": key, "draw": "phase"})
        if scene.boundaries and _boundary_call(template) is not None:
            bkey = job_key("boundary", {"map": key})
            outputs[out / f"boundary_{name}.nc"] = bkey
            outputs[out / f"boundary_{name}.png"] = job_key("figure", {"boundary": bkey})
        for var in _extra_maps(figures):
            if plot.has_variable(template, var):
                outputs[out / f"{var}_{name}.png"] = job_key("figure",
                                                             {"map": key, "draw": var})
    if figures:
        outputs[out / "figure1_seed.png"] = job_key("figure", {"seed figure 1": scene.figure1})
        fig2 = dict(scene.figure2)
        if m is not None:
            fig2["m"] = m
        outputs[out / "figure2_seed.png"] = job_key("figure", {"seed figure 2": fig2})
    return outputs


def check_scene_outputs(scene: Scene, out_dir, *, figures: bool = False,
                        m: float | None = None, overwrite: bool = False,
                        parameter: str = "output", how: str = "overwrite=True"
                        ) -> dict[Path, str]:
    """Refuse, before anything is computed, to render `scene` over files it did not write.

    Every file of :func:`scene_outputs` must be absent, carry its job key (the same
    scene's file from an earlier run) or be replaced with `overwrite`; `out_dir` must be
    a directory or absent.

    Parameters
    ----------
    scene, out_dir, figures, m
        As for :func:`render_scene`.
    overwrite : bool, default False
        Replace whatever files are in the way.
    parameter, how : str
        As for :func:`kinkmap.io.check_replace` (the CLI passes ``"--force"``).

    Returns
    -------
    dict of pathlib.Path to str
        :func:`scene_outputs`.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) Naming the first file in the way, what is there and `how`, and
        how many more are.
    """
    out = Path(out_dir)
    if os.path.lexists(out) and not out.is_dir():
        raise OutputExistsError(f"{parameter} directory {out} is a file, not a directory; "
                                "give a directory name")
    outputs = scene_outputs(scene, out, figures=figures, m=m)
    refused = []
    for path, key in outputs.items():
        try:
            check_output(path, overwrite=overwrite, job=key, parameter=parameter, how=how)
        except OutputExistsError as exc:
            refused.append((path, exc))
    if refused:
        more = ""
        if len(refused) > 1:
            names = ", ".join(p.name for p, _ in refused[1:4])
            more = (f" ({len(refused) - 1} more of the scene's outputs in {out} are in the "
                    f"way: {names}{', ...' if len(refused) > 4 else ''})")
        raise OutputExistsError(f"{refused[0][1]}{more}")
    return outputs


def render_scene(scene: Scene, out_dir, *, figures: bool = False, m: float | None = None,
                 progress: Callable | None = None,
                 report: Callable[[Path], Any] | None = None,
                 overwrite: bool = False) -> list[Path]:
    """Sweep every map of `scene` and write maps and figures into `out_dir`.

    For each map NAME: ``NAME.nc`` (the map), ``phase_NAME.png`` (regimes with the traced
    exact and EBM boundaries), ``s_kink_NAME.png`` and, where the map holds exact and
    EBM, ``ebm_error_NAME.png`` (EBM's omega relative error). With ``figures=True``
    also ``omega_NAME.png``, ``r_kappa_max_NAME.png``, ``figure1_seed.png`` and
    ``figure2_seed.png``.

    Every output is checked before anything is computed (:func:`check_scene_outputs`):
    a file of the same scene (carrying its job key) is replaced, anything else is
    refused unless `overwrite`.

    Parameters
    ----------
    scene : Scene
    out_dir : str or os.PathLike
        Created if missing. Files of the same names written by this scene are replaced
        (atomically); others only with `overwrite`.
    figures : bool
        Also the seed's figures and the extra maps (``kinkmap reproduce``).
    m : float, optional
        Overrides the scene's m for Figure 2.
    progress : callable, optional
        ``progress(done, total, method)`` from each sweep.
    report : callable, optional
        Called with each path once it is written.
    overwrite : bool, default False
        Replace files in `out_dir` that this scene did not write.

    Returns
    -------
    list of pathlib.Path
        The files written, in order.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) If an output is in the way (see above); nothing is written then.
    """
    from . import plot  # matplotlib only when drawing

    out = Path(out_dir)
    keys = check_scene_outputs(scene, out, figures=figures, m=m, overwrite=overwrite)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def done(path: Path) -> None:
        written.append(path)
        if report is not None:
            report(path)

    def draw(fig, name: str) -> None:
        path = out / name
        estimate_figure(fig, what=f"figure {name}").check()     # its pixels, before rendering
        plot.save_figure(fig, path, overwrite=overwrite, job=keys[path])
        done(path)

    for name, kwargs in scene.maps.items():
        ds = sweep(**kwargs, progress=progress)
        path = out / f"{name}.nc"
        ds.attrs[JOB_ATTR] = keys[path]
        save_map(ds, path, overwrite=overwrite)
        done(path)
        bnd = map_boundary(ds)
        draw(plot.phase_diagram(ds, boundary=bnd), f"phase_{name}.png")
        if scene.boundaries and bnd is not None:
            path = out / f"boundary_{name}.nc"
            key = keys[path]
            save_netcdf(bnd, path, job=key, overwrite=overwrite)
            done(path)
            if "D" in bnd.dims:
                draw(plot.boundary_plot(bnd), f"boundary_{name}.png")
        for var in _extra_maps(figures):
            if plot.has_variable(ds, var):
                draw(plot.map_plot(ds, var, boundary=bnd), f"{var}_{name}.png")
    if figures:
        draw(plot.seed_figure1(seed_figure1_data(**scene.figure1)), "figure1_seed.png")
        fig2 = dict(scene.figure2)
        if m is not None:
            fig2["m"] = m
        draw(plot.seed_figure2(seed_figure2_data(**fig2)), "figure2_seed.png")
    return written
