"""The benchmark figures' one display per solver (benchmarks/_figures.py SOLVERS).

Fast: no benchmark runs. The solver lines the scripts can plot are those of the stored
results (results/peers.json, results/work_precision.json), through the same keys the
scripts' plot functions look up; both figures are drawn from them into a temporary
directory and their lines checked against the table.
"""

import json
import os
import sys
from itertools import combinations
from pathlib import Path

import matplotlib
import matplotlib.figure
import matplotlib.lines
import pytest
from matplotlib.colors import to_hex

import kinkmap
from kinkmap.plot.style import method_style

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"
sys.path.insert(0, str(REPO / "benchmarks"))       # as benchmarks/run_all.py does
import _figures as F            # noqa: E402
import work_precision as WP     # noqa: E402

_env = dict(os.environ)
import peers as PEERS           # noqa: E402  (sets one-thread variables at import)
os.environ.clear()
os.environ.update(_env)         # ... which this session is not to inherit

PEER_SOLVERS = {"scipy DOP853", "scipy RK45", "CyRK nbsolve_ivp", "CyRK nbsolve2_ivp",
                "CyRK pysolve_ivp", "diffrax"}


def _json(name):
    return json.loads((RESULTS / name).read_text())


def plotted_keys():
    """Every SOLVERS key the two scripts' figures look up for the stored results."""
    keys = {WP.solver_key(r) for r in _json("work_precision.json")["rows"]}
    for res in _json("peers.json")["results"].values():
        keys |= {r["family"] for r in res["rows"]}
    return keys


def test_every_plotted_solver_has_an_entry():
    missing = plotted_keys() - set(F.SOLVERS)
    assert not missing, f"no entry in _figures.SOLVERS for {sorted(missing)}"
    solvers = {d.solver for d in F.SOLVERS.values()}
    assert PEER_SOLVERS | {"exact", "rk4", "ebm"} <= solvers


def test_one_distinct_colour_per_solver():
    for (ka, a), (kb, b) in combinations(F.SOLVERS.items(), 2):
        same = to_hex(a.color) == to_hex(b.color)
        if a.solver == b.solver:
            assert same, f"{ka!r} and {kb!r} are both {a.solver}: {a.color} != {b.color}"
            assert (a.marker, a.linestyle) != (b.marker, b.linestyle), (ka, kb)
        else:
            assert not same, f"{ka!r} ({a.solver}) and {kb!r} ({b.solver}): {a.color}"
    fronts = {to_hex(F.FRONT_ALL[1]), to_hex(F.FRONT_PEERS[1])}
    assert len(fronts) == 2 and not fronts & {to_hex(d.color) for d in F.SOLVERS.values()}


def test_kinkmap_methods_take_their_style_colour():
    own = [d for d in F.SOLVERS.values() if d.solver in kinkmap.METHODS]
    assert {d.solver for d in own} == {"exact", "rk4", "ebm"}
    for d in own:
        colour = method_style(d.solver).get("color")
        if colour is not None:
            assert to_hex(d.color) == to_hex(colour), d


def test_unknown_solver_raises_naming_it_and_the_known_ones():
    with pytest.raises(KeyError) as info:
        F.display("scipy LSODA (events)")
    msg = str(info.value)
    assert "'scipy LSODA (events)'" in msg and "'kinkmap exact'" in msg
    assert "'diffrax vmap (events)'" in msg


def test_both_figures_draw_each_solver_in_its_display(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda self, *a, **k: figures.append(self))
    monkeypatch.setattr(F, "place_labels", lambda *a, **k: None)     # slow, not tested here
    peers = _json("peers.json")
    PEERS.plot(peers["results"]["oscillation ladder"], tmp_path / "p.png", peers["machine"])
    WP.plot(_json("work_precision.json"), peers, tmp_path / "w.png")
    by_label = {d.label: d for d in F.SOLVERS.values()}
    for fig in figures:
        drawn = [ln for ax in fig.axes for ln in ax.get_lines()
                 if ln.get_label() in by_label]
        assert drawn
        for ln in drawn:
            d = by_label[ln.get_label()]
            assert to_hex(ln.get_color()) == to_hex(d.color), d
            assert ln.get_marker() == d.marker, d
            assert ln.get_linestyle() == matplotlib.lines.Line2D([], [], ls=d.linestyle
                                                                 ).get_linestyle(), d
