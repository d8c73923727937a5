"""Figure helpers of the benchmark study: one display (label, colour, marker, line
style) per solver for every figure, point labels that do not overlap, Pareto fronts."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from kinkmap.plot.style import method_style


class Display(NamedTuple):
    """How a solver's line looks in every benchmark figure."""
    solver: str       # the solver (one colour each); its variants share the colour
    label: str        # legend label
    color: str
    marker: str
    linestyle: str


def _kinkmap_colour(method, fallback):
    """The colour kinkmap's own figures give `method` (its ``style``), else `fallback`."""
    return method_style(method).get("color", fallback)


# One colour per solver: kinkmap's methods in the colours of kinkmap's map figures
# (only the colour: their map line styles are not used, since here dashed means "lower
# bound"), the peers in Dark2 without its orange and grey (too near rk4 and the fronts).
_EXACT = _kinkmap_colour("exact", "C0")
_RK4 = _kinkmap_colour("rk4", "C1")
_EBM = _kinkmap_colour("ebm", "C2")
_DIFFRAX = "#a6761d"

_LINES = (
    # (key, solver, colour, marker, line style); key: the line's name in the results'
    # JSON (peers.json's "family"; work_precision rows via work_precision.solver_key),
    # also its legend label
    ("kinkmap exact", "exact", _EXACT, "o", "-"),
    # rk4's two modes share its colour: square and solid for the controlled default,
    # diamond and dotted for the fixed step
    ("kinkmap rk4 controlled", "rk4", _RK4, "s", "-"),
    ("kinkmap rk4 fixed step", "rk4", _RK4, "D", ":"),
    # ebm's two variants (single points, no line) share its colour: plus and cross
    ("kinkmap ebm consistent", "ebm", _EBM, "P", "-"),
    ("kinkmap ebm published", "ebm", _EBM, "X", "-"),
    ("scipy DOP853 (events)", "scipy DOP853", "#1b9e77", "^", "-"),
    ("scipy RK45 (events)", "scipy RK45", "#66a61e", "v", "-"),
    # dashed: one known half period, no event search (a lower bound on the peer's work)
    ("CyRK nbsolve_ivp DOP853 (Numba) (lower bound)", "CyRK nbsolve_ivp", "#7570b3", "<",
     "--"),
    ("CyRK nbsolve2_ivp DOP853 (Numba -> C++) (lower bound)", "CyRK nbsolve2_ivp",
     "#e7298a", ">", "--"),
    ("CyRK pysolve_ivp (events)", "CyRK pysolve_ivp", "#e6ab02", "h", "-"),
    # diffrax Dopri8: one colour; its batchings and modes by marker, lower bound dashed
    ("diffrax vmap (events)", "diffrax", _DIFFRAX, "*", "-"),
    ("diffrax lax.map (events)", "diffrax", _DIFFRAX, "d", "-"),
    ("diffrax vmap (lower bound)", "diffrax", _DIFFRAX, "p", "--"),
    ("diffrax lax.map (lower bound)", "diffrax", _DIFFRAX, "8", "--"),
)
SOLVERS = {key: Display(solver, key, colour, marker, ls)
           for key, solver, colour, marker, ls in _LINES}
"""Every solver line of the benchmark figures: its :class:`Display`, by key."""

# the Pareto fronts: greys, no solver's colour; (label, colour, line style)
FRONT_ALL = ("Pareto front, all methods", "0.3", ":")
FRONT_PEERS = ("Pareto front of the peers", "0.6", "-.")


class UnknownSolver(KeyError):
    """A solver name with no entry in :data:`SOLVERS`."""

    def __str__(self):
        return self.args[0]


def display(name: str) -> Display:
    """The display of solver line `name` (a key of :data:`SOLVERS`); an unknown name
    raises :class:`UnknownSolver` (a KeyError) naming it and the known ones."""
    try:
        return SOLVERS[name]
    except KeyError:
        raise UnknownSolver(f"no figure style for solver {name!r}; known: "
                            + ", ".join(map(repr, SOLVERS))
                            + " (add it to benchmarks/_figures.py SOLVERS)") from None


# candidate label offsets (points) around a marker: a ring, then the same twice and
# three and four times as far (those get a thin leader line back to their marker)
_RING = ((5, 3), (5, -11), (-5, 3), (-5, -11), (0, 7), (0, -15), (9, -4), (-9, -4))
_OFFSETS = _RING + tuple((k * dx, k * dy) for k in (2, 3, 4) for dx, dy in _RING)


def _hits(box, boxes):
    return any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
               for b in boxes)


def place_labels(ax, items, lines=(), fontsize="x-small"):
    """Annotate points of a drawn axes so that the labels do not overlap.

    Each label takes the first offset of ``_OFFSETS`` whose box stays inside the axes
    and misses every earlier label, every marker and every line; where none is free, the
    first that misses the earlier labels (markers and lines may then be crossed). Points
    of one colour within 5 pixels of each other share one label ("a, b").
    Call after the axes' limits and the figure layout are final (boxes are measured in
    display space).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    items : iterable of (x, y, text, colour)
        The points (data coordinates) and their labels.
    lines : iterable of (xs, ys)
        Polylines drawn on the axes (data coordinates) that labels should not cross.
    fontsize : float or str
        matplotlib font size ("x-small": relative to rcParams["font.size"]).
    """
    fig = ax.figure
    fig.canvas.draw()
    rend = fig.canvas.get_renderer()
    merged = []                 # points of one colour drawn on top of each other: one label
    for x, y, text, color in items:
        px, py = ax.transData.transform((x, y))
        for m in merged:
            if m[3] == color and abs(m[4] - px) < 5 and abs(m[5] - py) < 5:
                m[2] += ", " + text
                break
        else:
            merged.append([x, y, text, color, px, py])
    items = [tuple(m[:4]) for m in merged]
    marks = []
    for x, y, _, _ in items:
        px, py = ax.transData.transform((x, y))
        marks.append((px - 4, py - 4, px + 4, py + 4))
    for xs, ys in lines:                       # sampled in display space
        P = ax.transData.transform(np.column_stack([xs, ys]))
        for a, b in zip(P[:-1], P[1:]):
            for t in np.linspace(0, 1, 40):
                px, py = a + t * (b - a)
                marks.append((px - 1.5, py - 1.5, px + 1.5, py + 1.5))
    frame = ax.get_window_extent()
    labels = []

    def attempt(x, y, text, color, dx, dy):
        far = abs(dx) > 9 or abs(dy) > 15
        t = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points",
                        fontsize=fontsize, color=color, va="bottom",
                        ha="left" if dx > 0 else ("right" if dx < 0 else "center"),
                        arrowprops=dict(arrowstyle="-", lw=0.4, color=color, shrinkA=0,
                                        shrinkB=3) if far else None)
        bb = t.get_window_extent(rend)
        return t, (bb.x0 - 1, bb.y0 - 1, bb.x1 + 1, bb.y1 + 1)

    for x, y, text, color in items:
        chosen = None
        for strict in (True, False):
            for dx, dy in _OFFSETS:
                t, box = attempt(x, y, text, color, dx, dy)
                inside = (box[0] >= frame.x0 and box[2] <= frame.x1 and box[1] >= frame.y0
                          and box[3] <= frame.y1)
                if not _hits(box, labels) and (not strict or (inside and not _hits(box, marks))):
                    chosen = box
                    break
                t.remove()
            if chosen is not None:
                break
        if chosen is None:                      # nowhere free: the first offset
            t, chosen = attempt(x, y, text, color, *_OFFSETS[0])
        labels.append(chosen)


def pareto_front(pts):
    """The (error, time) points that no other point beats in both, by increasing error."""
    front, best = [], math.inf
    for x, y in sorted(set(pts)):
        if y < best:
            front.append((x, y))
            best = y
    return front
