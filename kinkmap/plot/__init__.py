"""Figures from kinkmap Datasets (matplotlib, object-oriented, no pyplot).

* :func:`phase_diagram` - regimes as a categorical map with a legend, the traced exact
  kink boundary solid and the EBM-predicted one dashed;
* :func:`map_plot` - any variable of a map (``s_kink``, ``omega``, ``r_kappa_max``,
  ``ebm_error``, flags ...) with the boundaries overlaid;
* :func:`facet_figure` - one panel per value of a third dimension, on one shared colour
  scale (also ``phase_diagram(..., facet=DIM)`` and ``map_plot(..., facet=DIM)``);
* :func:`select_2d` - the slice of an N-D map a figure shows; :func:`why_empty` - why a
  figure of a slice shows nothing (if it does not);
* :func:`seed_figure1`, :func:`seed_figure2` - the seed's Figures 1 and 2 from the data
  built by :func:`kinkmap.seed.seed_figure1_data` and
  :func:`kinkmap.seed.seed_figure2_data`;
* :func:`orbit_figure`, :func:`boundary_plot` - one point's kappa(s) and centreline, and
  a traced boundary; :func:`orbit_samples` - an arclength grid that resolves an orbit;
* :func:`save_figure` - atomic write of a figure to a file; :func:`estimate_map_plot` -
  what drawing a map takes in memory, before it is read.

Figures are built on :class:`matplotlib.figure.Figure` directly, so nothing here selects
a backend or opens a window; files are rendered by Agg (PNG, also PDF/SVG by suffix).
Every function that draws into one set of axes takes ``ax=`` to draw into yours.

Regimes have the same colours in every figure (:data:`REGIME_COLORS`).

Honest figures
--------------
A figure shows what the data are, or refuses with a ``ValueError`` that says why:

* a slice of an N-D map names every fixed coordinate in its title, with its value, its
  units and how it was chosen (the first value by default, a selection, the grid value
  nearest to a selection between grid points, or a facet); a title of the caller's own
  replaces only the first line, the slice and parameters stay below it;
* every cell is drawn where its coordinate says: each axis in ascending order of its
  coordinate, whatever the map's order (descending, shuffled by ``isel``); a coordinate
  with NaN or repeated values is refused;
* an empty figure says why on its axes (no point at all, every point invalid, no value
  anywhere, with the variable's ``nan_reason`` and the points' regimes):
  :func:`why_empty` gives the same sentence;
* a selection outside the grid is refused (it names the dimension, the value and the
  grid's range); between grid points the nearest grid value is used and the title says
  which (:func:`select_2d`);
* values a colour scale cannot show (``<= 0`` on a log scale, ``+inf`` and ``-inf`` on
  any) are drawn in colours of their own and counted apart in the legend, never merged
  with "no value" (NaN); a log scale asked for data with no positive value is refused;
* a sampled curve (kappa(s), a centreline) is drawn as a line only when each period is
  resolved by at least :data:`MIN_SAMPLES_PER_PERIOD` samples; a grid of one-period
  windows (:func:`orbit_samples` for very long arclengths) is drawn as an envelope and
  says so; coarser samples are drawn as points, and a centreline from them is refused;
* an axis with one value is drawn as one narrow cell at its one tick (no invented range),
  a constant map gets a one-tick colour bar, an all-NaN map no colour bar; a boundary is
  listed in the legend only where it is drawn (otherwise the legend says why not).

Where each part lives
---------------------
One concept per module; this package re-exports the public names:

* :mod:`~kinkmap.plot.maps` - :func:`phase_diagram`, :func:`map_plot`, :func:`facet_figure`;
* :mod:`~kinkmap.plot.boundaries` - :func:`boundary_plot`, boundaries drawn over a map;
* :mod:`~kinkmap.plot.orbits` - :func:`orbit_figure`, :func:`seed_figure1`,
  :func:`seed_figure2`; :mod:`~kinkmap.plot.curves` - :func:`orbit_samples` and how
  sampled curves are drawn;
* :mod:`~kinkmap.plot.slices` - :func:`select_2d`, :func:`check_facet`;
  :mod:`~kinkmap.plot.honest` - titles that name the slice, :func:`why_empty`, cells in
  ascending order of their coordinates;
* :mod:`~kinkmap.plot.lookup` - :func:`get_variable` and the derived variables;
* :mod:`~kinkmap.plot.frame` (cell edges, axes, legends), :mod:`~kinkmap.plot.scales`
  (categorical and numeric colour scales), :mod:`~kinkmap.plot.style` (colours of
  regimes, flags and methods: :func:`~kinkmap.plot.style.method_label`,
  :func:`~kinkmap.plot.style.method_style`), :mod:`~kinkmap.plot.labels` (the text a
  figure writes), :mod:`~kinkmap.plot.arguments` (checks of shared arguments);
* :mod:`~kinkmap.plot.estimate` - :func:`estimate_map_plot`; :mod:`~kinkmap.plot.save` -
  :func:`save_figure`.

Importing this package imports matplotlib; ``import kinkmap`` does not import it.
"""

from __future__ import annotations

from .boundaries import boundary_plot
from .curves import (MIN_SAMPLES_PER_PERIOD, ORBIT_MAX_SAMPLES, ORBIT_SAMPLES_PER_PERIOD,
                     orbit_samples)
from .estimate import estimate_map_plot
from .honest import why_empty
from .labels import axis_label
from .lookup import get_variable, has_variable, variable_names
from .maps import facet_figure, map_plot, phase_diagram
from .orbits import orbit_figure, seed_figure1, seed_figure2
from .save import save_figure
from .slices import MAX_FACETS, check_facet, select_2d
from .style import NAN_COLOR, REGIME_COLORS, regime_colormap

__all__ = [
    "REGIME_COLORS", "regime_colormap", "axis_label", "has_variable", "get_variable",
    "variable_names", "select_2d", "phase_diagram", "map_plot", "facet_figure", "why_empty",
    "check_facet", "seed_figure1", "seed_figure2", "orbit_figure", "orbit_samples", "boundary_plot",
    "save_figure", "MAX_FACETS", "MIN_SAMPLES_PER_PERIOD", "ORBIT_SAMPLES_PER_PERIOD",
    "ORBIT_MAX_SAMPLES",
]
