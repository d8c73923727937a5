"""Figures show what the data are, or refuse with a reason (issue 11, class 4).

Each test builds a small map (kinkmap.sweep) or orbit (kinkmap.trajectory) and inspects
the Figure: axes titles, the arrays and masks of the drawn cells, line data, legend texts,
colour-bar ticks. Two tests run the real command line in a child process.

* slices: every figure of an N-D map names each fixed coordinate (value, units, how it
  was chosen: first value, selection, nearest grid value, facet);
* selections outside the grid are refused, on every path (select_2d, sel= of each
  figure, --sel); between grid points the nearest is used and named;
* values a colour scale cannot show (<= 0 on a log scale, +-inf on any) are drawn in
  their own colour and counted apart from NaN;
* sampled curves are drawn as lines only when each period is resolved;
* degenerate maps (1x1, 1xN, Nx1, constant, all-NaN) invent no range and list only
  boundaries they draw;
* facets: one panel per value on a shared scale, refused with a reason when they cannot.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import LogNorm

import kinkmap
from kinkmap import plot
from kinkmap.centerline import centerline, torsion_from_curvature
from kinkmap.cli import main
from kinkmap.scene import map_boundary
from kinkmap.seed import seed_figure1_data, seed_figure2_data, shown_length

ROOT = Path(kinkmap.__file__).resolve().parents[1]


# -- helpers ----------------------------------------------------------------------------

def legend_labels(fig):
    legends = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend()]
    return [t.get_text() for lg in legends for t in lg.get_texts()]


def layer(ax, label):
    """The drawn cell collection of `ax` whose label is `label` (see _draw_numeric)."""
    found = [c for c in ax.collections if c.get_label() == label]
    assert len(found) == 1, [c.get_label() for c in ax.collections]
    return found[0]


def shown_mask(collection, shape):
    """Which cells a pcolormesh draws (not masked), as an array of `shape`."""
    arr = collection.get_array()
    return ~np.ma.getmaskarray(arr).reshape(shape)


def suptitle(fig):
    return fig._suptitle.get_text() if fig._suptitle is not None else ""


@pytest.fixture(scope="module")
def cube():
    """A 3-D map over (c, sigma1, D), 3 values of c."""
    return kinkmap.sweep(D=np.linspace(0.1, 0.9, 5), sigma1=np.geomspace(1e-3, 0.1, 4),
                         c=np.array([0.0, 0.01, 0.05]), outputs=["regime", "omega"])


@pytest.fixture(scope="module")
def two_methods():
    return kinkmap.sweep(D=np.linspace(0.05, 0.95, 12), sigma1=np.geomspace(1e-4, 1, 10),
                         c=0.01, method=["exact", "ebm"])


@pytest.fixture(scope="module")
def salt_cube():
    """A 4-D eta map: c and temperature besides (eta, D)."""
    salt = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10)
    return kinkmap.sweep(D=np.linspace(0.1, 0.9, 4), eta=np.geomspace(1e-4, 1, 4),
                         salt=salt, c=[0.0, 0.01], temperature=[290.0, 300.0, 310.0],
                         outputs=["regime", "omega"])


# -- slices name their fixed coordinates ------------------------------------------------

def test_default_slice_is_named_with_value_units_and_how(cube):
    sub, picked = plot.select_2d(cube)
    assert picked == {"c": 0.0}
    for fig in (plot.phase_diagram(sub), plot.map_plot(sub, "omega")):
        title = fig.axes[0].get_title()
        assert "slice: c = 0 1/l$^2$ (first of 3 values)" in title, title
        assert "J = 0, r = 1" in title


def test_selected_and_nearest_slices_are_named(cube):
    sub, _ = plot.select_2d(cube, sel={"c": 0.05})
    title = plot.phase_diagram(sub).axes[0].get_title()
    assert "slice: c = 0.05 1/l$^2$ (3 of 3 values)" in title
    # between grid points: the nearest grid value, and the title says which and why
    sub, picked = plot.select_2d(cube, sel={"c": 0.012})
    assert picked == {} and float(sub.c) == 0.01
    title = plot.phase_diagram(sub).axes[0].get_title()
    assert "c = 0.01 1/l$^2$ (grid value nearest the selected 0.012; 2 of 3)" in title


def test_slice_chosen_by_the_xy_choice_is_named(cube):
    sub, picked = plot.select_2d(cube, x="D", y="c")
    assert picked == {"sigma1": 0.001}
    title = plot.map_plot(sub, "omega", x="D", y="c").axes[0].get_title()
    assert r"slice: $\sigma_1$ = 0.001 1/l$^3$ (first of 4 values)" in title


def test_salt_parameter_slice_is_named(salt_cube):
    sub, picked = plot.select_2d(salt_cube, sel={"temperature": 303.0})
    assert picked == {"c": 0.0}
    title = plot.phase_diagram(sub).axes[0].get_title()
    assert "T = 300 K (grid value nearest the selected 303; 2 of 3)" in title
    assert "c = 0 1/l$^2$ (first of 2 values)" in title


def test_api_sel_on_the_figures_is_strict(cube, salt_cube):
    fig = plot.phase_diagram(cube, sel={"c": 0.01})
    assert "slice: c = 0.01 1/l$^2$ (2 of 3 values)" in fig.axes[0].get_title()
    fig = plot.map_plot(cube, "omega", sel={"c": 0.0})
    assert "slice: c = 0 1/l$^2$" in fig.axes[0].get_title()
    with pytest.raises(ValueError, match=r"sel= must name every dimension .*also c \[0, "
                                         r"0.01\]"):
        plot.phase_diagram(salt_cube, sel={"temperature": 300.0})
    with pytest.raises(ValueError, match="more dimensions than the plot: c"):
        plot.phase_diagram(cube)                          # no sel, no guessing


def test_a_slice_the_caller_made_still_names_its_coordinate(salt_cube):
    sub = salt_cube.isel(c=1, temperature=2)
    title = plot.phase_diagram(sub).axes[0].get_title()
    assert "T = 310 K" in title and "c = 0.01" in title


# -- selections outside the grid are refused ----------------------------------------------

@pytest.mark.parametrize("value", [5.0, -1.0, 0.0500001, float("inf")])
def test_out_of_grid_selection_refused_everywhere(cube, value):
    calls = [lambda: plot.select_2d(cube, sel={"c": value}),
             lambda: plot.phase_diagram(cube, sel={"c": value}),
             lambda: plot.map_plot(cube, "omega", sel={"c": value}),
             lambda: plot.facet_figure(cube, "omega", facet="sigma1", x="D", y=None,
                                       sel={"c": value})]
    for call in calls:
        with pytest.raises(ValueError, match=r"selection c=\S+ is (outside the map's c grid "
                                             r"\[0, 0\.05\] 1/l\^2 \(3 values\)|not a finite)"):
            call()


def test_nearest_is_measured_as_the_axis_is_drawn(salt_cube):
    # eta grid 1e-4, 2.15e-3, ...: 7e-4 is nearer 1e-4 by difference, 2.15e-3 by ratio
    grid = salt_cube.eta.values
    sub, _ = plot.select_2d(salt_cube, x="D", y="c", sel={"eta": 7e-4, "temperature": 300})
    assert abs(7e-4 - grid[0]) < abs(7e-4 - grid[1])
    assert float(sub.eta) == grid[1]                     # log-nearest on a log axis
    sub, _ = plot.select_2d(salt_cube, sel={"temperature": 304.0, "c": 0.006})
    assert float(sub.temperature) == 300.0 and float(sub.c) == 0.01   # linear axes


def test_selection_at_the_grid_edge_and_bad_selections(cube):
    sub, _ = plot.select_2d(cube, sel={"c": 0.05 * (1 + 1e-12)})   # rounding at the edge
    assert float(sub.c) == 0.05
    with pytest.raises(ValueError, match=r"selection c=nan is not a finite number"):
        plot.select_2d(cube, sel={"c": float("nan")})
    with pytest.raises(ValueError, match="'cc' is not a dimension of the map \\(did you mean"):
        plot.select_2d(cube, sel={"cc": 0.0})
    with pytest.raises(ValueError, match="'D' is both selected .* and the plot's x"):
        plot.select_2d(cube, x="D", sel={"D": 0.5})
    with pytest.raises(TypeError, match="sel must be a mapping"):
        plot.select_2d(cube, sel=[("c", 0.0)])


# -- what a colour scale cannot show is drawn and counted apart ---------------------------

def test_log_scale_draws_nonpositive_values_apart_from_nan(two_methods):
    v = two_methods.omega_rel_error_ebm.transpose("sigma1", "D").values
    nonpos = np.isfinite(v) & (v <= 0)
    assert nonpos.sum() > 0 and np.isnan(v).sum() > 0          # the map has both
    fig = plot.map_plot(two_methods, "omega_rel_error_ebm", log=True)
    ax = fig.axes[0]
    main_mesh = layer(ax, "values")
    assert isinstance(main_mesh.norm, LogNorm)
    assert main_mesh.norm.vmin == pytest.approx(v[v > 0].min())
    np.testing.assert_array_equal(shown_mask(main_mesh, v.shape), np.isfinite(v) & (v > 0))
    np.testing.assert_array_equal(shown_mask(layer(ax, "nonpositive"), v.shape), nonpos)
    labels = legend_labels(fig)
    n, size = int(nonpos.sum()), v.size
    assert f"{n} values <= 0 ({100 * n / size:.3g}%): a log scale cannot show them" in labels
    nan_label = [lab for lab in labels if lab.startswith("no value")]
    assert nan_label == [f"no value ({100 * np.isnan(v).sum() / size:.3g}%): "
                         f"{two_methods.omega_rel_error_ebm.attrs['nan_reason']}"]


def test_log_scale_without_positive_values_is_refused(two_methods):
    ds = two_methods.copy()
    ds["omega_rel_error_ebm"] = -np.abs(ds.omega_rel_error_ebm) - 1e-3
    with pytest.raises(ValueError, match="cannot draw omega_rel_error_ebm on a log colour "
                                         "scale: none of its .* finite values is > 0"):
        plot.map_plot(ds, "omega_rel_error_ebm", log=True)


def test_infinities_are_drawn_and_counted_apart_on_every_scale(two_methods):
    ds = two_methods.copy()
    om = ds.omega_exact.transpose("sigma1", "D").values.copy()
    ok = np.argwhere(np.isfinite(om))
    om[tuple(ok[0])], om[tuple(ok[1])], om[tuple(ok[2])] = np.inf, np.inf, -np.inf
    ds["omega_exact"] = (("sigma1", "D"), om, ds.omega_exact.attrs)
    for log in (False, True):
        fig = plot.map_plot(ds, "omega", log=log)
        ax = fig.axes[0]
        np.testing.assert_array_equal(shown_mask(layer(ax, "+inf"), om.shape), om == np.inf)
        np.testing.assert_array_equal(shown_mask(layer(ax, "-inf"), om.shape), om == -np.inf)
        labels = legend_labels(fig)
        assert any(lab.startswith("2 values +inf (") for lab in labels), labels
        assert any(lab.startswith("1 values -inf (") for lab in labels), labels
        nan = np.isnan(om).sum()
        assert f"no value ({100 * nan / om.size:.3g}%)" in " ".join(labels)
        assert layer(ax, "+inf").cmap(0.5) != layer(ax, "-inf").cmap(0.5)


def test_zeros_on_a_log_scale_are_called_zeros(two_methods):
    fig = plot.map_plot(two_methods.assign(
        omega_rel_error_ebm=np.abs(two_methods.omega_rel_error_ebm).where(
            two_methods.D > 0.3, 0.0)), "omega_rel_error_ebm", log=True)
    assert any(" values = 0 (" in lab for lab in legend_labels(fig))


def test_special_colours_are_not_in_the_colormap(two_methods):
    fig = plot.map_plot(two_methods, "omega_rel_error_ebm", log=True, cmap="magma")
    ax = fig.axes[0]
    special = np.array(layer(ax, "nonpositive").cmap(0.5)[:3])
    cmap = layer(ax, "values").cmap
    samples = np.array([cmap(x)[:3] for x in np.linspace(0, 1, 256)])
    assert np.min(np.sum((samples - special) ** 2, axis=1)) > 0.05


# -- degenerate maps --------------------------------------------------------------------

@pytest.fixture(scope="module")
def one_by_one():
    return kinkmap.sweep(D=[0.5], sigma1=[0.01], c=0.01)


def test_one_by_one_map_is_a_small_cell_at_its_true_coordinates(one_by_one):
    bnd = map_boundary(one_by_one)
    for fig in (plot.phase_diagram(one_by_one, boundary=bnd),
                plot.map_plot(one_by_one, "omega", boundary=bnd)):
        ax = fig.axes[0]
        assert list(ax.get_xticks()) == [0.5] and list(ax.get_yticks()) == [0.01]
        assert ax.get_xscale() == ax.get_yscale() == "linear"
        assert ax.get_xlabel().endswith("(one value)")
        # the cell is narrow: a quarter of the axes' span, centred on its value
        (x0, x1), (_y0, _y1) = ax.get_xlim(), ax.get_ylim()
        cell = ax.collections[0].get_coordinates()
        assert cell[..., 0].min() > x0 + 0.3 * (x1 - x0) and cell[..., 0].max() < x1
        assert np.isclose(cell[..., 0].mean(), 0.5) and np.isclose(cell[..., 1].mean(), 0.01)
        labels = legend_labels(fig)
        assert not any(lab.startswith("kink boundary, exact") for lab in labels)
        assert r"kink boundary not drawn: the map has one $\sigma_1$ value" in labels
        assert not ax.lines                                    # nothing drawn, nothing listed
    fig = plot.map_plot(one_by_one, "omega")
    value = float(one_by_one.omega.values.squeeze())
    assert list(fig.axes[1].get_yticks()) == pytest.approx([value])   # one colour-bar tick
    assert f"constant: all 1 drawn values are {value:.4g}" in legend_labels(fig)


def test_one_by_n_map_draws_the_boundary_as_points():
    ds = kinkmap.sweep(D=[0.5], sigma1=np.geomspace(1e-4, 1, 10), c=0.01)
    bnd = map_boundary(ds)
    fig = plot.phase_diagram(ds, boundary=bnd)
    ax = fig.axes[0]
    assert list(ax.get_xticks()) == [0.5] and ax.get_yscale() == "log"
    marks = [ln for ln in ax.lines if ln.get_marker() not in ("None", None, "")]
    ys = sorted(float(ln.get_ydata()[0]) for ln in marks)
    assert ys == pytest.approx(sorted([bnd.sigma1_critical.item(),
                                       bnd.sigma1_critical_ebm.item()]))
    labels = legend_labels(fig)
    assert "kink boundary, exact (traced)" in labels


def test_n_by_one_map_lists_no_boundary_it_does_not_draw():
    ds = kinkmap.sweep(D=np.linspace(0.05, 0.95, 7), sigma1=[0.01], c=0.01)
    fig = plot.phase_diagram(ds, boundary=map_boundary(ds))
    ax = fig.axes[0]
    assert list(ax.get_yticks()) == [0.01] and not ax.lines
    assert r"kink boundary not drawn: the map has one $\sigma_1$ value" in legend_labels(fig)


def test_all_nan_map_has_no_colour_scale():
    ds = kinkmap.sweep(D=np.linspace(0.05, 0.5, 5), sigma1=np.geomspace(1e-5, 1e-4, 4),
                       c=0.01)
    assert np.all(np.isnan(ds.s_kink.values))
    fig = plot.map_plot(ds, "s_kink")
    assert len(fig.axes) == 1                                 # no invented colour bar
    labels = legend_labels(fig)
    assert labels == [f"no value (100%): {ds.s_kink.attrs['nan_reason']}"]
    assert any("no value at any of the 20 points" in t.get_text() for t in fig.axes[0].texts)


def test_constant_map_has_a_one_tick_colour_bar(cube):
    ds = cube.isel(c=0).copy()
    ds["omega"] = ds.omega * 0 + 0.3                     # NaN stays NaN
    drawn = int(np.isfinite(ds.omega.values).sum())
    assert 0 < drawn < ds.omega.size
    for log in (False, True):
        fig = plot.map_plot(ds, "omega", log=log)
        assert list(fig.axes[1].get_yticks()) == pytest.approx([0.3])
        assert f"constant: all {drawn} drawn values are 0.3" in legend_labels(fig)


def test_boundary_of_other_parameters_or_outside_is_not_listed(two_methods):
    wrong = kinkmap.boundary(np.linspace(0.1, 0.9, 5), c=0.05)
    fig = plot.phase_diagram(two_methods, boundary=wrong)
    assert not fig.axes[0].lines
    assert "kink boundary not drawn: traced at c = 0.05, the map has 0.01" in legend_labels(fig)
    low = kinkmap.sweep(D=np.linspace(0.1, 0.9, 5), sigma1=np.geomspace(1e-5, 1e-4, 3),
                        c=0.01)
    fig = plot.phase_diagram(low, boundary=map_boundary(low))
    labels = legend_labels(fig)
    assert "kink boundary (exact (traced)): outside the plotted range" in labels
    assert not any(lab == "kink boundary, exact (traced)" for lab in labels)


# -- facets -----------------------------------------------------------------------------

def test_facet_panels_share_one_scale_and_are_titled(cube):
    fig = plot.map_plot(cube, "omega", facet="c")
    panels = [a for a in fig.axes if a.get_title()]
    assert [a.get_title() for a in panels] == ["c = 0 1/l$^2$", "c = 0.01 1/l$^2$",
                                               "c = 0.05 1/l$^2$"]
    om = cube.omega.values
    for a in panels:                                    # one scale, from every panel
        norm = layer(a, "values").norm
        assert (norm.vmin, norm.vmax) == (np.nanmin(om), np.nanmax(om))
    assert len(fig.axes) == len(panels) + 1              # and one colour bar
    for i, a in enumerate(panels):
        got = layer(a, "values").get_array().reshape(4, 5)
        np.testing.assert_array_equal(np.ma.filled(got, np.nan),
                                      cube.omega.isel(c=i).transpose("sigma1", "D").values)
    assert "one panel per c" in suptitle(fig)
    nan = np.isnan(om).sum()
    assert f"no value ({100 * nan / om.size:.3g}%)" in " ".join(legend_labels(fig))


def test_facet_phase_diagram_counts_over_all_panels_and_draws_each_boundary(cube):
    fig = plot.phase_diagram(cube, facet="c", boundary=map_boundary)
    codes = cube.regime.values
    names = kinkmap._codes.REGIME_NAMES
    for code in np.unique(codes):
        share = 100 * np.count_nonzero(codes == code) / codes.size
        assert f"{names[code]} ({share:.3g}%)" in legend_labels(fig)
    panels = [a for a in fig.axes if a.get_title()]
    for a, c in zip(panels, cube.c.values):
        ref = kinkmap.boundary(map_boundary(cube.isel(c=0)).D.values, c=float(c))
        np.testing.assert_allclose(a.lines[0].get_ydata(), ref.sigma1_critical.values)


def test_facet_of_a_4d_map_names_the_remaining_slice(salt_cube):
    fig = plot.facet_figure(salt_cube, "regime", facet="c", sel={"temperature": 310.0})
    assert "slice: T = 310 K (3 of 3 values)" in suptitle(fig)
    assert [a.get_title() for a in fig.axes if a.get_title()] == ["c = 0 1/l$^2$",
                                                                  "c = 0.01 1/l$^2$"]
    sub, _ = plot.select_2d(salt_cube, facet="temperature")
    fig = plot.facet_figure(sub, "omega", facet="temperature")
    assert "slice: c = 0 1/l$^2$ (first of 2 values)" in suptitle(fig)
    assert "T = 290 K" in [a.get_title() for a in fig.axes]


def test_facet_refusals(cube):
    with pytest.raises(ValueError, match=r"facet 'cc' is not a dimension of the map "
                                         r"\(did you mean 'c'\?\)"):
        plot.facet_figure(cube, facet="cc")
    with pytest.raises(ValueError, match="facet 'c' is also the plot's x dimension"):
        plot.facet_figure(cube, facet="c", x="c")
    with pytest.raises(ValueError, match=r"'c' is both selected \(sel c=0.01\) and the "
                                         "plot's facet"):
        plot.select_2d(cube, facet="c", sel={"c": 0.01})
    with pytest.raises(ValueError, match=r"facet c has 3 values, more than the 2 panels one "
                                         r"figure draws; choose one slice with --sel c=VALUE"):
        plot.facet_figure(cube, facet="c", max_panels=2)
    many = kinkmap.sweep(D=[0.2, 0.6], sigma1=[0.01, 0.1], c=np.linspace(0, 0.05, 17),
                         outputs=["regime"])
    with pytest.raises(ValueError, match="facet c has 17 values, more than the 16 panels"):
        plot.phase_diagram(many, facet="c")
    with pytest.raises(ValueError, match="does not take ax="):
        plot.phase_diagram(cube, facet="c", ax=object())


# -- sampled curves ---------------------------------------------------------------------

D0, S0, C0 = 0.8, 1e-5, 0.01


@pytest.fixture(scope="module")
def period():
    return kinkmap.orbit(D0, S0, c=C0).period


def _crossings(y):
    y = np.asarray(y, float)
    return int(np.count_nonzero(np.sign(y[1:]) != np.sign(y[:-1])))


def test_long_orbit_on_orbit_samples_resolves_every_period(period):
    periods = 1000
    s, rod = plot.orbit_samples(shown_length(D0, S0, c=C0, periods=periods), period)
    assert np.max(np.diff(s)) <= period / plot.ORBIT_SAMPLES_PER_PERIOD * (1 + 1e-9)
    traj = kinkmap.trajectory(D0, S0, c=C0, s=s)
    fig = plot.orbit_figure([traj])
    line = fig.axes[0].lines[0]
    x, y = line.get_xdata(), line.get_ydata()
    assert line.get_linestyle() == "-" and x.size == s.size
    # the drawn line crosses zero twice per period, as the orbit does
    assert abs(_crossings(y) - 2 * periods) <= 1
    zeros = x[1:][np.sign(y[1:]) != np.sign(y[:-1])]
    np.testing.assert_allclose(np.diff(zeros[::2]), period, rtol=2e-3)
    assert "too few" not in suptitle(fig) and "envelope" not in suptitle(fig)


def test_too_coarse_samples_are_drawn_as_points_and_the_rod_refused(period):
    s = np.linspace(0.0, 1000 * period, 2001)              # what kinkmap orbit used to do
    traj = kinkmap.trajectory(D0, S0, c=C0, s=s)
    kappa = traj.kappa.values
    tau = torsion_from_curvature(kappa, 0.0, 0.2)
    cl = centerline(s, kappa, tau).to_dataset()
    cl.attrs.update({"m": 0.2, "method": "exact"})
    fig = plot.orbit_figure([traj], cl)
    line = fig.axes[0].lines[0]
    assert line.get_linestyle() == "None" and line.get_marker() == "."
    assert "exact: 2 samples per period of 13.42 l, too few for a curve (>= 16): drawn as " \
           "points" in suptitle(fig)
    assert any(lab.endswith("(points only)") for lab in legend_labels(fig))
    rod_panel = fig.axes[1]
    assert rod_panel.name != "3d"
    assert "centreline not drawn" in " ".join(t.get_text() for t in rod_panel.texts)


def test_very_long_orbit_is_an_envelope_and_says_so(period):
    length = 5000 * period
    s, rod = plot.orbit_samples(length, period, max_samples=40_000)
    traj = kinkmap.trajectory(D0, S0, c=C0, s=s)
    rod_traj = kinkmap.trajectory(D0, S0, c=C0, s=rod)
    cl = centerline(rod, rod_traj.kappa.values,
                    torsion_from_curvature(rod_traj.kappa.values, 0.0, 0.2)).to_dataset()
    cl.attrs.update({"m": 0.2, "method": "exact"})
    fig = plot.orbit_figure([traj], cl)
    hi, lo = fig.axes[0].lines[0], fig.axes[0].lines[1]
    assert hi.get_xdata().size == lo.get_xdata().size >= 50          # one point per window
    # kappa_max and kappa_min; samples P/64 apart miss a turning point by <= ~(pi/64)^2/2
    np.testing.assert_allclose(hi.get_ydata(), D0, atol=2e-3)
    np.testing.assert_allclose(lo.get_ydata(), -D0, atol=2e-3)
    assert np.max(hi.get_ydata()) == pytest.approx(D0, abs=1e-6)
    assert "envelope: least to greatest value over one period in each of" in suptitle(fig)
    assert any(lab.endswith("(envelope)") for lab in legend_labels(fig))
    rod_title = fig.axes[1].get_title()
    assert fig.axes[1].name == "3d"
    assert f"of the {length:.4g} l at left" in rod_title and "periods)" in rod_title
    assert float(rod[-1]) < length


def test_orbit_samples_rules(period):
    s, rod = plot.orbit_samples(2 * period, period)
    assert s.size == 2001 and rod is s                               # the old default
    s, rod = plot.orbit_samples(10.0, None)
    assert s.size == 2001
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="length must be a finite number > 0"):
            plot.orbit_samples(bad, period)
    with pytest.raises(ValueError, match="period must be a finite number > 0"):
        plot.orbit_samples(10.0, [period, -1.0])
    with pytest.raises(ValueError, match="per_period must be an int >= 16"):
        plot.orbit_samples(10.0, period, per_period=4)


def test_seed_figure1_says_when_its_samples_are_too_coarse():
    fig = plot.seed_figure1(seed_figure1_data(periods=300, num=301))
    assert "too few for a curve" in suptitle(fig)
    fig = plot.seed_figure1(seed_figure1_data(num=201))
    assert "too few" not in suptitle(fig)
    assert all(ln.get_linestyle() != "None" for ln in fig.axes[0].lines)


def test_seed_figure2_refuses_a_centreline_from_too_few_samples():
    fig = plot.seed_figure2(seed_figure2_data(D=[0.8], periods=300, num=301))
    assert fig.axes[0].name != "3d"
    assert "centreline not drawn" in " ".join(t.get_text() for t in fig.axes[0].texts)
    fig = plot.seed_figure2(seed_figure2_data(D=[0.8], num=201))
    assert fig.axes[0].name == "3d"


def test_boundary_plot_says_what_it_thins_and_which_slice_it_shows():
    bnd = kinkmap.boundary([0.3, 0.6, 0.9], c=np.linspace(0.0, 0.05, 10))
    assert "(8 of the 10 values of c drawn)" in legend_labels(plot.boundary_plot(bnd))
    bnd = kinkmap.boundary([0.3, 0.6, 0.9], c=np.linspace(0.0, 0.05, 10), J=[0.0, 0.01])
    assert list(bnd.dims)[0] == "J"                    # one curve per J, c fixed
    title = plot.boundary_plot(bnd).axes[0].get_title()
    assert "c = 0 1/l$^2$ (first of 10 values)" in title
    one = kinkmap.boundary([0.5], c=0.01)              # one D: a marked point, not nothing
    ax = plot.boundary_plot(one).axes[0]
    assert any(ln.get_marker() == "o" and ln.get_xdata().size == 1 for ln in ax.lines)


# -- the command line -------------------------------------------------------------------

@pytest.fixture(scope="module")
def cube_file(tmp_path_factory, cube):
    path = tmp_path_factory.mktemp("honest") / "cube.nc"
    kinkmap.save_map(cube, path)
    return path


def _kinkmap(*args, cwd):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH",
                                                                              "")}
    return subprocess.run([sys.executable, "-m", "kinkmap", *map(str, args)], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=600)


def test_cli_subprocess_refuses_out_of_grid_selection_and_bad_facets(cube_file, tmp_path):
    res = _kinkmap("plot", cube_file, "--sel", "c=5", "-o", "a.png", cwd=tmp_path)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr == ("kinkmap: error: selection c=5 is outside the map's c grid "
                          "[0, 0.05] 1/l^2 (3 values); choose a value in that range\n")
    res = _kinkmap("plot", cube_file, "--facet", "cc", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert res.stderr.startswith("kinkmap: error: facet 'cc' is not a dimension of the map "
                                 "(did you mean 'c'?)")
    res = _kinkmap("plot", cube_file, "--facet", "c", "--sel", "c=0.01", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert not list(tmp_path.iterdir())                      # nothing written


def test_cli_subprocess_facet_writes_one_figure(cube_file, tmp_path):
    res = _kinkmap("plot", cube_file, "--facet", "c", "--var", "omega", "-o", "f.png",
                   cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote f.png (omega)" in res.stdout and res.stderr == ""


def test_cli_titles_name_the_slice(cube_file, tmp_path, monkeypatch, capsys):
    figs = []
    monkeypatch.setattr(plot, "save_figure", lambda fig, path, **kw: figs.append(fig))
    assert main(["plot", str(cube_file), "--sel", "c=0.02", "-o", str(tmp_path / "a.png")]) == 0
    assert "c = 0.01 1/l$^2$ (grid value nearest the selected 0.02; 2 of 3)" in \
        figs[-1].axes[0].get_title()
    assert main(["plot", str(cube_file), "-o", str(tmp_path / "b.png")]) == 0
    assert "slice: c = 0 1/l$^2$ (first of 3 values)" in figs[-1].axes[0].get_title()
    assert "or draw them all with --facet c" in capsys.readouterr().err
    assert main(["plot", str(cube_file), "--sel", "c=0.01", "--sel", "c=0.05"]) == 2
    assert "--sel c is given twice" in capsys.readouterr().err


def test_cli_boundary_file_refuses_map_flags(tmp_path, capsys):
    out = tmp_path / "b.nc"
    assert main(["boundary", "--D", "0.2:0.8:4", "--c", "0.01", "-o", str(out), "-q"]) == 0
    assert main(["plot", str(out), "--facet", "c"]) == 2
    assert "is a boundary file, drawn against D as it is; --facet applies to maps only" in \
        capsys.readouterr().err
