"""Figure helpers of the benchmark study: point labels that do not overlap, Pareto fronts."""

from __future__ import annotations

import math

import numpy as np

# candidate label offsets (points) around a marker: a ring, then the same twice and
# three and four times as far (those get a thin leader line back to their marker)
_RING = ((5, 3), (5, -11), (-5, 3), (-5, -11), (0, 7), (0, -15), (9, -4), (-9, -4))
_OFFSETS = _RING + tuple((k * dx, k * dy) for k in (2, 3, 4) for dx, dy in _RING)


def _hits(box, boxes):
    return any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
               for b in boxes)


def place_labels(ax, items, lines=(), fontsize=7):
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
    fontsize : float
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
