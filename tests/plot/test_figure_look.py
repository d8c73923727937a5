"""Figures fit for a paper (issue 19, item 7): text sizes from matplotlib's rcParams,
``--figsize`` and ``--style`` on the command line, log colour bars with enough labelled
ticks, the length unit said on the figure, panel letters on facets."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from matplotlib.text import Text
from PIL import Image

import kinkmap
from kinkmap import plot
from kinkmap.cli import main
from kinkmap.plot.labels import length_note, panel_letter
from kinkmap.plot.scales import log_ticks

D = np.linspace(0.1, 0.9, 9)


@pytest.fixture(scope="module")
def three_c():
    return kinkmap.sweep(D=D, sigma1=np.geomspace(1e-3, 1.0, 7), c=[0.0, 0.01, 0.02],
                         method=["exact", "ebm"])


def _text_sizes(fig) -> list[float]:
    return sorted(t.get_fontsize() for t in fig.findobj(Text)
                  if t.get_text().strip() and t.get_visible())


FIGURES = {
    "phase_diagram": lambda ds: plot.phase_diagram(ds.sel(c=0.01)),
    "map_plot": lambda ds: plot.map_plot(ds.sel(c=0.01), "omega_exact"),
    "facet_figure": lambda ds: plot.facet_figure(ds, "regime", facet="c"),
    "boundary_plot": lambda ds: plot.boundary_plot(kinkmap.boundary([0.3, 0.6], c=0.01)),
    "orbit_figure": lambda ds: plot.orbit_figure(
        [kinkmap.trajectory(0.5, 0.01, c=0.01, method=m, s=np.linspace(0, 30, 400))
         for m in ("exact", "ebm")]),
}


@pytest.mark.parametrize("name", FIGURES)
def test_every_text_follows_the_rcparams_font_size(three_c, name):
    """No size is fixed in points: doubling font.size doubles every text of the figure
    (titles, labels, ticks, legends, notes)."""
    sizes = {}
    for base in (6.0, 12.0):
        with matplotlib.rc_context({"font.size": base}):
            sizes[base] = _text_sizes(FIGURES[name](three_c))
    assert sizes[6.0] and len(sizes[6.0]) == len(sizes[12.0])
    np.testing.assert_allclose(sizes[12.0], 2.0 * np.asarray(sizes[6.0]), rtol=1e-12)


def test_facet_panels_carry_letters_in_order(three_c):
    fig = plot.facet_figure(three_c, "regime", facet="c")
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert [t.split()[0] for t in titles] == ["(a)", "(b)", "(c)"]
    assert "c = 0.01" in titles[1]


def test_panel_letters_go_on_past_z():
    assert [panel_letter(i) for i in (0, 1, 25, 26, 27, 51, 52)] == \
        ["(a)", "(b)", "(z)", "(aa)", "(ab)", "(az)", "(ba)"]


@pytest.mark.parametrize("lo, hi", [(0.2, 0.8), (0.011, 0.09), (3e-5, 2e-4), (0.31, 0.38),
                                    (1.0, 10.0)])
def test_a_log_range_of_few_decades_gets_at_least_three_ticks(lo, hi):
    ticks = log_ticks(lo, hi)
    assert ticks is not None and len(ticks) >= 3
    assert all(lo * (1 - 1e-12) <= t <= hi * (1 + 1e-12) for t in ticks)
    assert ticks == sorted(ticks)


def test_a_log_range_of_three_decades_keeps_matplotlib_s_ticks():
    assert log_ticks(3e-3, 3.0) is None       # 0.01, 0.1, 1: one per decade is enough


def test_the_colour_bar_of_a_narrow_log_map_is_labelled():
    ds = kinkmap.sweep(D=np.linspace(0.2, 0.6, 9), sigma1=np.linspace(0.0, 0.02, 6), c=0.01,
                       method="exact")
    omega = ds.omega.values
    assert np.nanmax(omega) / np.nanmin(omega[omega > 0]) < 10   # less than a decade
    fig = plot.map_plot(ds, "omega", log=True)
    fig.canvas.draw()
    bar = fig.axes[-1]
    labels = [t.get_text() for t in bar.get_yticklabels() if t.get_text()]
    assert len(labels) >= 3, labels


def test_the_figure_says_what_the_length_unit_is(three_c):
    title = plot.phase_diagram(three_c.sel(c=0.01)).axes[0].get_title()
    assert "l = the rod radius" in title
    physical = kinkmap.sweep(D=D, sigma1=[0.0, 0.1], c=0.01, method="exact",
                             physical=kinkmap.PhysicalScene(length_unit="0.55 nm"))
    assert "l = 0.55 nm" in plot.phase_diagram(physical).axes[0].get_title()
    salt = kinkmap.sweep(D=D, eta=[1e-3, 0.1], salt=kinkmap.SaltModel(), c=0.01)
    metres = salt.attrs["salt_length_unit"]
    assert f"l = {metres * 1e9:.4g} nm" in plot.phase_diagram(salt).axes[0].get_title()
    bnd = plot.boundary_plot(kinkmap.boundary([0.3, 0.6], c=0.01, r=2.0))
    assert "l = rod radius / 2" in bnd.axes[0].get_title()


def test_orbit_figures_say_what_the_length_unit_is():
    trajs = [kinkmap.trajectory(0.2, 1e-4, c=0.01, r=2.0, method=m, s=np.linspace(0, 30, 400))
             for m in ("exact", "ebm")]
    assert "l = rod radius / 2" in plot.orbit_figure(trajs)._suptitle.get_text()


def test_length_note_without_one_radius():
    assert length_note({}, None) == "l: the length unit"
    assert length_note({}, float("nan")) == "l: the length unit"
    assert length_note({"physical_length_unit_m": 2e-9}, 1.0) == "l = 2 nm"


# ----------------------------------------------------------------------- the CLI flags
@pytest.fixture(scope="module")
def saved(tmp_path_factory, three_c):
    path = tmp_path_factory.mktemp("look") / "m.nc"
    kinkmap.save_map(three_c, path)
    return path


def test_figsize_and_style_shape_the_figure(saved, tmp_path):
    out = tmp_path / "small.png"
    assert main(["plot", str(saved), "--sel", "c=0.01", "--figsize", "3.4,2.8", "--dpi",
                 "100", "--style", "grayscale", "-o", str(out), "-q"]) == 0
    with Image.open(out) as im:
        assert im.size == (340, 280)
        pixels = np.asarray(im.convert("RGB")).reshape(-1, 3).astype(int)
    # grayscale's white background; kinkmap's regime colours stay (orange is not grey)
    assert np.any(np.ptp(pixels, axis=1) > 60)


def test_the_same_look_rewrites_its_figure_another_needs_force(saved, tmp_path, capsys):
    out = tmp_path / "f.png"
    argv = ["plot", str(saved), "--sel", "c=0", "-o", str(out), "-q"]
    assert main(argv + ["--figsize", "4,3"]) == 0
    assert main(argv + ["--figsize", "4,3"]) == 0          # its own figure: replaced
    capsys.readouterr()
    assert main(argv + ["--figsize", "5,3"]) != 0          # another size: refused
    assert "--force" in capsys.readouterr().err
    assert main(argv + ["--figsize", "5,3", "--force"]) == 0


@pytest.mark.parametrize("flag, value, words", [
    ("--figsize", "3.4", "WIDTH,HEIGHT"), ("--figsize", "0.1,3", "width"),
    ("--figsize", "3,500", "height"), ("--figsize", "a,b", "not a number"),
    ("--style", "seaborn-paper-nonexistent", "neither a matplotlib style"),
    ("--style", "ggplt", "ggplot")])
def test_bad_figure_flags_are_refused_by_name(saved, tmp_path, capsys, flag, value, words):
    assert main(["plot", str(saved), "-o", str(tmp_path / "x.png"), flag, value]) == 2
    err = capsys.readouterr().err
    assert flag in err and words in err, err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("command", [["orbit", "--D", "0.5", "--sigma1", "0.01"],
                                     ["boundary", "--D", "0.3,0.6"]])
def test_orbit_and_boundary_figures_take_the_flags(tmp_path, command):
    out = tmp_path / "fig.png"
    assert main(command + ["--plot", str(out), "--figsize", "6,4", "--dpi", "50",
                           "-q"]) == 0
    with Image.open(out) as im:
        assert im.size == (300, 200)
