"""Where a map's cells go on its axes: cell edges (log-spaced on a log axis), one value as
one narrow cell at its tick, no value as no cell; the axes' scales, limits, labels and
ticks; the figure, its legend, and legend entries that are only words."""

from __future__ import annotations

import dataclasses

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import NullLocator

from .labels import axis_label, number_text
from .slices import is_log_axis

FIGSIZE = (7.5, 6.2)
"""Size of a figure of one map (inches)."""


def new_axes(ax, figsize=FIGSIZE):
    """(figure, axes): the caller's `ax` and its figure, or a new figure of `figsize`
    (inches, constrained layout) with one set of axes."""
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around sorted or reversed centres (midpoints, in log space if log);
    at least two centres."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    e = np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))
    return np.exp(e) if log else e


@dataclasses.dataclass
class Frame:
    """Where a map's cells go: edges, scales and limits of both axes."""

    xname: str
    yname: str | None
    xv: np.ndarray
    yv: np.ndarray | None
    xe: np.ndarray
    ye: np.ndarray
    xlog: bool
    ylog: bool
    xlim: tuple
    ylim: tuple
    rows: list | None = None

    @property
    def single(self) -> dict:
        """The axes ("x", "y") that have one value (drawn as one narrow cell)."""
        out = {}
        if self.xv.size == 1:
            out["x"] = float(self.xv[0])
        if self.yname is not None and self.yv.size == 1:
            out["y"] = float(self.yv[0])
        return out


def _axis_cells(name: str, v: np.ndarray):
    """(edges, log, limits) of one axis. One value gets a narrow cell in the middle of
    limits four times as wide: its position is its one tick, no range is implied. No
    value (an empty selection) gets no cell and no tick."""
    if v.size == 0:
        return np.array([0.0, 1.0]), False, (0.0, 1.0)
    if v.size == 1:
        c = float(v[0])
        w = 0.05 * abs(c) if c != 0 else 0.05
        return np.array([c - w, c + w]), False, (c - 4 * w, c + 4 * w)
    log = is_log_axis(name, v)
    e = _edges(v, log)
    return e, log, (float(e.min()), float(e.max()))


def make_frame(xname, yname, xv, yv, nrows: int = 1, rows=None) -> Frame:
    xe, xlog, xlim = _axis_cells(xname, xv)
    if yname is None:
        ye, ylog, ylim = np.arange(nrows + 1.0), False, (0.0, float(nrows))
    else:
        ye, ylog, ylim = _axis_cells(yname, yv)
    return Frame(xname, yname, xv, yv, xe, ye, xlog, ylog, xlim, ylim, rows)


def draw_cells(ax, frame: Frame, values, **kw):
    """pcolormesh of `values` (rows along y) on the frame's cell edges."""
    if np.size(values) == 0:         # no point: one masked cell, hidden
        mesh = ax.pcolormesh(frame.xe, frame.ye, np.ma.masked_all((len(frame.ye) - 1,
                                                                  len(frame.xe) - 1)),
                             shading="flat", **kw)
        mesh.set_visible(False)
        return mesh
    return ax.pcolormesh(frame.xe, frame.ye, values, shading="flat", rasterized=True, **kw)


def dress_axes(ax, frame: Frame, *, xlabel: bool = True, ylabel: bool = True) -> None:
    """Scales, limits, labels and ticks of a map's axes."""
    if frame.xlog:
        ax.set_xscale("log")
    if frame.ylog:
        ax.set_yscale("log")
    ax.set_xlim(*frame.xlim)
    ax.set_ylim(*frame.ylim)
    single = frame.single
    if xlabel:
        ax.set_xlabel(axis_label(frame.xname) + (" (one value)" if "x" in single else
                                                 " (no value)" if not frame.xv.size else ""))
    if not frame.xv.size:
        ax.set_xticks([])
    if "x" in single:
        ax.set_xticks([single["x"]], [number_text(single["x"])])
        ax.xaxis.set_minor_locator(NullLocator())
    if frame.yname is None:
        ax.invert_yaxis()
        if frame.rows:
            ax.set_yticks(np.arange(len(frame.rows)) + 0.5, frame.rows)
        else:
            ax.set_yticks([])
    else:
        if ylabel:
            ax.set_ylabel(axis_label(frame.yname) + (" (one value)" if "y" in single else
                                                     " (no value)" if not frame.yv.size
                                                     else ""))
        if not frame.yv.size:
            ax.set_yticks([])
        if "y" in single:
            ax.set_yticks([single["y"]], [number_text(single["y"])])
            ax.yaxis.set_minor_locator(NullLocator())


def note_handle(text: str) -> Patch:
    """A legend entry that is only words."""
    return Patch(facecolor="none", edgecolor="none", label=text)


def add_legend(ax, handles, *, own: bool, fig=None):
    """Legend under the plot in our own figures, inside the axes in a caller's."""
    if not handles:
        return
    if not own:
        ax.legend(handles=handles, loc="best", fontsize="small", framealpha=0.85)
        return
    fig = fig if fig is not None else ax.figure
    ncols = 1 if any(len(h.get_label()) > 38 for h in handles) else 2
    fig.legend(handles=handles, loc="outside lower left", frameon=False, ncols=ncols,
               fontsize="small", handlelength=2.4, columnspacing=2.0)
