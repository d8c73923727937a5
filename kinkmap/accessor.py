"""The ``kinkmap`` accessor of xarray Datasets: a map's figures, summary and traced kink
boundary, asked of the map itself (for notebooks)::

    ds = kinkmap.open_map("map.nc")
    text = ds.kinkmap.info()                  # what ``kinkmap info`` says
    fig = ds.kinkmap.phase_diagram()          # the regimes, the kink boundaries overlaid
    bnd = ds.kinkmap.boundary()               # traced at the map's own c, J, r (and salt)
    fig = ds.kinkmap.plot("omega")            # any variable

Each method is one call of the public function that does the work:
:func:`kinkmap.describe.describe_map`, :func:`kinkmap.scene.map_boundary`,
:func:`kinkmap.plot.phase_diagram` and :func:`kinkmap.plot.map_plot` (matplotlib is
imported only when a figure is drawn). On a Dataset that is not a kinkmap map (global
attribute ``kinkmap_format`` other than ``"kinkmap-map"``) every method raises a
``ValueError`` saying so.

When ``ds.kinkmap`` is there
----------------------------
xarray knows the accessor once this module has been imported, for the rest of the
process: after ``import kinkmap.accessor``, or once a function or class that makes or
reads maps has been taken from the package itself (``kinkmap.sweep``, ``SweepPlan``,
``kinkmap.boundary``, ``kinkmap.open_map``, ``save_map``, ``regime_names``,
``OutputExistsError``: the package loads its names on first use, PEP 562, and imports
this module with the first of these; not a light name such as ``SaltModel``, and not a
name taken from a submodule, ``from kinkmap.io import open_map``). A plain ``import
kinkmap`` does not: it stays free of xarray, numba and dask. So a map read with ``xarray.open_dataset`` in a process that has used no kinkmap
function yet has no ``.kinkmap``; ``import kinkmap.accessor`` gives it one.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import checks
from .boundary import is_boundary
from .describe import describe_map
from .io import FORMAT_NAME
from .parameters import SALT_PARAMETERS
from .salt import SaltLaw
from .scene import map_boundary

__all__ = ["KinkmapAccessor"]

# the parameters a boundary is traced at, one value each (kinkmap.scene.map_boundary)
_SINGLE = ("c", "J", "r")


@xr.register_dataset_accessor("kinkmap")
@checks.checked_class
class KinkmapAccessor:
    """``ds.kinkmap``: what kinkmap does with a map, as methods of the map.

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map (from :func:`kinkmap.sweep` or :func:`kinkmap.open_map`), or a
        slice of one; anything else is refused by each method, not here.
    """

    def __init__(self, ds: xr.Dataset):
        self._ds = ds

    def _map(self, method: str) -> xr.Dataset:
        """The Dataset, if it is a kinkmap map; a ValueError naming what is missing."""
        ds = self._ds
        found = ds.attrs.get("kinkmap_format")
        if found == FORMAT_NAME:
            return ds
        hint = ("it is a traced kink boundary (kinkmap.boundary): draw it with "
                "kinkmap.plot.boundary_plot" if is_boundary(ds) else
                "a map comes from kinkmap.sweep or kinkmap.open_map, or is a slice of one")
        raise ValueError(f"ds.kinkmap.{method}(): this Dataset is not a kinkmap map: its "
                         f"global attribute kinkmap_format is {found!r}, expected "
                         f"{FORMAT_NAME!r}; {hint}")

    def info(self, source: str = "") -> str:
        """What the map holds, as ``kinkmap info`` says it
        (:func:`kinkmap.describe.describe_map`).

        Parameters
        ----------
        source : str, optional
            Where the map came from (a file name), for the first line.

        Returns
        -------
        str
            The description, one item per line (dimensions, parameters, methods and
            options, salt law, counts of regimes and flags, every variable, history).
        """
        source = checks.instance("source", source, str, "a str")
        return "\n".join(describe_map(self._map("info"), source))

    def boundary(self, min_points: int = 200) -> xr.Dataset:
        """The traced kink boundary over the map's D range at the map's own scalar
        parameters (:func:`kinkmap.scene.map_boundary`, as ``kinkmap plot`` draws it).

        Along sigma1 for a (sigma1, D) map; along eta, through the salt law stored in
        the map's attributes, for an (eta, D) map. The EBM variant is the map's.

        Parameters
        ----------
        min_points : int, default 200
            Traced at the map's D values, or at this many points spread over its D
            range if the map has fewer.

        Returns
        -------
        xarray.Dataset
            As :func:`kinkmap.boundary` returns it.

        Raises
        ------
        ValueError
            If the map has no D dimension, neither a sigma1 nor an eta coordinate, or
            sweeps c, J, r or a salt parameter (select one value first), or its salt
            law cannot be read from its attributes; the message says which.
        """
        ds = self._map("boundary")
        min_points = checks.count("min_points", min_points)
        found = map_boundary(ds, min_points=min_points)
        if found is None:
            raise ValueError(f"ds.kinkmap.boundary(): no boundary matches this map: "
                             f"{_why_no_boundary(ds)}")
        return found

    def phase_diagram(self, var: str = "regime", *, boundary=True, **kwargs):
        """The kink phase diagram of the map (:func:`kinkmap.plot.phase_diagram`).

        Parameters
        ----------
        var : str, default "regime"
            The regime variable (``regime_ebm`` for what the EBM says).
        boundary : bool, xarray.Dataset or callable, default True
            True: the kink boundaries traced at the parameters of the slice shown
            (:meth:`boundary`; none where no boundary matches it, e.g. c swept and
            faceted); False: none; a Dataset or a function of a slice: as
            :func:`kinkmap.plot.phase_diagram` takes it.
        **kwargs
            ``x``, ``y``, ``sel``, ``facet``, ``title``, ``ax``: as
            :func:`kinkmap.plot.phase_diagram` takes them.

        Returns
        -------
        matplotlib.figure.Figure
            Save it with ``fig.savefig(path)`` or :func:`kinkmap.plot.save_figure`.
        """
        from . import plot  # matplotlib only when drawing

        ds = self._map("phase_diagram")
        return plot.phase_diagram(ds, var, boundary=_boundary_arg(boundary), **kwargs)

    def plot(self, var: str, *, boundary=True, **kwargs):
        """A map of any variable (:func:`kinkmap.plot.map_plot`): a colour scale for
        numbers, categories for flags, a phase diagram for a regime.

        Parameters
        ----------
        var : str
            A variable name as :func:`kinkmap.plot.get_variable` takes it (``s_kink``,
            ``omega``, ``r_kappa_max``, ``ebm_error``, ``kink_exact`` ...).
        boundary : bool, xarray.Dataset or callable, default True
            As in :meth:`phase_diagram`.
        **kwargs
            ``x``, ``y``, ``sel``, ``facet``, ``log``, ``cmap``, ``title``, ``ax``: as
            :func:`kinkmap.plot.map_plot` takes them.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from . import plot  # matplotlib only when drawing

        ds = self._map("plot")
        return plot.map_plot(ds, var, boundary=_boundary_arg(boundary), **kwargs)


def _boundary_arg(boundary):
    """The `boundary` argument of a plot function for the accessor's `boundary`."""
    if isinstance(boundary, (bool, np.bool_)):
        return map_boundary if boundary else None
    return boundary          # a Dataset, a function or None: the plot checks it


def _why_no_boundary(ds: xr.Dataset) -> str:
    """Why :func:`kinkmap.scene.map_boundary` finds no boundary for map `ds` (it
    returned None), in the order it looks."""
    if "D" not in ds.dims:
        return (f"it has no D dimension (the boundary is traced over D; dimensions: "
                f"{', '.join(map(str, ds.dims)) or 'none'})")
    swept = [k for k in _SINGLE if k in ds.dims]
    if "sigma1" not in ds.coords and not swept:
        if "eta" not in ds.coords:
            return "it has neither a sigma1 nor an eta coordinate"
        try:
            SaltLaw.from_attrs(ds.attrs)
        except ValueError as exc:
            return f"its salt law cannot be read from its attributes: {exc}"
        swept = [k for k in SALT_PARAMETERS if k in ds.dims]
    return (f"it sweeps {', '.join(swept)}, and a boundary is traced at one value of each: "
            f"select one first, e.g. ds.isel({swept[0]}=0).kinkmap.boundary()")
