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
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import LogNorm

import kinkmap
from kinkmap import plot, variables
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
    assert n > 1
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
        assert any(lab.startswith("1 value -inf (") for lab in labels), labels
        nan = np.isnan(om).sum()
        assert f"no value ({100 * nan / om.size:.3g}%)" in " ".join(labels)
        assert layer(ax, "+inf").cmap(0.5) != layer(ax, "-inf").cmap(0.5)


def test_zeros_on_a_log_scale_are_called_zeros(two_methods):
    fig = plot.map_plot(two_methods.assign(
        omega_rel_error_ebm=np.abs(two_methods.omega_rel_error_ebm).where(
            two_methods.D > 0.3, 0.0)), "omega_rel_error_ebm", log=True)
    assert any(re.search(r" values? = 0 \(", lab) for lab in legend_labels(fig))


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
    assert [a.get_title() for a in panels] == ["(a) c = 0 1/l$^2$", "(b) c = 0.01 1/l$^2$",
                                               "(c) c = 0.05 1/l$^2$"]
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
    assert [a.get_title() for a in fig.axes if a.get_title()] == ["(a) c = 0 1/l$^2$",
                                                                  "(b) c = 0.01 1/l$^2$"]
    sub, _ = plot.select_2d(salt_cube, facet="temperature")
    fig = plot.facet_figure(sub, "omega", facet="temperature")
    assert "slice: c = 0 1/l$^2$ (first of 2 values)" in suptitle(fig)
    assert "(a) T = 290 K" in [a.get_title() for a in fig.axes]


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


# -- issue 18, item 5: titles, empty figures, coordinate order -------------------------

def test_a_title_of_ones_own_keeps_the_slice(cube, salt_cube, cube_file, tmp_path,
                                             monkeypatch):
    sub, _ = plot.select_2d(cube)
    for fig in (plot.phase_diagram(sub, title="My figure"),
                plot.map_plot(sub, "omega", title="My figure")):
        first, *rest = fig.axes[0].get_title().split("\n")
        assert first == "My figure"
        assert "slice: c = 0 1/l$^2$ (first of 3 values)" in rest
        assert "J = 0, r = 1, l = the rod radius" in rest
    title = plot.map_plot(cube, "omega", sel={"c": 0.012}, title="T").axes[0].get_title()
    assert title.startswith("T\n") and "(grid value nearest the selected 0.012; 2 of 3)" in title
    fig = plot.facet_figure(salt_cube, "regime", facet="c", sel={"temperature": 310.0},
                            title="Facets")
    assert suptitle(fig).startswith("Facets\n") and "slice: T = 310 K (3 of 3 values)" in \
        suptitle(fig)
    bnd = kinkmap.boundary([0.3, 0.6, 0.9], c=np.linspace(0.0, 0.05, 10), J=[0.0, 0.01])
    title = plot.boundary_plot(bnd, title="B").axes[0].get_title()
    assert title.startswith("B\n") and "c = 0 1/l$^2$ (first of 10 values)" in title
    # the command line's --title, on a 3-D map drawn at its first c
    figs = []
    monkeypatch.setattr(plot, "save_figure", lambda fig, path, **kw: figs.append(fig))
    assert main(["plot", str(cube_file), "--title", "Mine", "-o", str(tmp_path / "a.png"),
                 "-q"]) == 0
    title = figs[-1].axes[0].get_title()
    assert title.startswith("Mine\n") and "slice: c = 0 1/l$^2$ (first of 3 values)" in title


def _flat(fig):
    """Every text drawn on the axes of `fig`, lines joined."""
    return [" ".join(t.get_text().split()) for a in fig.axes for t in a.texts]


@pytest.fixture(scope="module")
def all_invalid():
    """Every point outside the domain: |D| >= 1/r."""
    return kinkmap.sweep(D=np.linspace(1.1, 1.5, 4), sigma1=np.geomspace(1e-3, 1e-1, 3),
                         c=0.01, method=["exact", "ebm"])


def test_an_empty_figure_says_every_point_is_invalid(all_invalid):
    assert set(np.unique(all_invalid.regime_exact.values)) == {5}      # 5: invalid
    for fig in (plot.phase_diagram(all_invalid), plot.map_plot(all_invalid, "omega"),
                plot.map_plot(all_invalid, "ebm_error"),
                plot.map_plot(all_invalid, "kink_exact")):
        texts = _flat(fig)
        assert len(texts) == 1 and texts[0].startswith("every point is invalid: outside "
                                                       "the model's domain r > 0, 0 < |D|")
    assert plot.why_empty(all_invalid, "omega").startswith(
        "the figure is empty: every point is invalid")


def test_an_empty_figure_says_why_a_variable_has_no_value(two_methods):
    da = two_methods.s_kink_ebm
    assert np.all(np.isnan(da.values))
    kinks = int(np.count_nonzero(two_methods.regime_ebm.values == 1))      # 1: kink
    assert kinks                                 # the EBM says kink, yet gives no s_kink
    share = f"{100 * kinks / da.size:.3g}%"
    fig = plot.map_plot(two_methods, "s_kink_ebm")
    [text] = _flat(fig)
    assert text.startswith(f"no value at any of the {da.size} points: the energy balance "
                           "method gives no kink arclength (regime_ebm: ")
    assert f"kink {share}" in text
    assert plot.why_empty(two_methods, "s_kink_ebm") == f"the figure is empty: {text}"
    assert plot.why_empty(two_methods, "omega_ebm") is None            # it has values
    assert _flat(plot.map_plot(two_methods, "omega_ebm")) == []


def test_an_empty_selection_draws_an_empty_figure_that_says_so(cube):
    sub = cube.isel(c=0)
    none = sub.sel(D=slice(2.0, 3.0))                   # no D in [2, 3]
    assert none.sizes["D"] == 0
    for fig in (plot.phase_diagram(none), plot.map_plot(none, "omega")):
        assert _flat(fig) == ["no points to draw: D has no values (an empty selection)"]
        assert not fig.axes[0].get_xticks().size
    fig = plot.facet_figure(cube.isel(c=[]), "omega", facet="c")
    assert _flat(fig) == ["no points to draw: c has no values (an empty selection)"]
    assert plot.why_empty(cube.isel(c=[]), "omega", facet="c") == (
        "the figure is empty: no points to draw: c has no values (an empty selection)")


def test_each_empty_facet_panel_says_why(cube):
    ds = cube.copy()
    ds["omega"] = ds.omega.where(ds.c != 0.0)           # no value in the c = 0 panel
    fig = plot.facet_figure(ds, "omega", facet="c")
    panels = [a for a in fig.axes if a.get_title()]
    said = [" ".join(t.get_text().split()) for a in panels for t in a.texts]
    assert [bool(a.texts) for a in panels] == [True, False, False]
    assert said[0].startswith("no value at any of the 20 points: " +
                              ds.omega.attrs["nan_reason"])
    assert plot.why_empty(ds, "omega", facet="c") == f"1 of 3 panels are empty: c = 0: {said[0]}"


def test_the_cli_notes_an_empty_figure(all_invalid, two_methods, tmp_path, capsys):
    for ds, var, start in ((all_invalid, "omega", "every point is invalid"),
                           (two_methods, "s_kink_ebm", "no value at any of the 120 points")):
        path = tmp_path / f"{var}.nc"
        kinkmap.save_map(ds, path)
        assert main(["plot", str(path), "--var", var, "-o", str(tmp_path / f"{var}.png"),
                     "--no-boundary"]) == 0
        err = capsys.readouterr().err
        assert f"kinkmap: note: the figure is empty: {start}" in err, err
    path = tmp_path / "fine.nc"
    kinkmap.save_map(two_methods, path)
    assert main(["plot", str(path), "--var", "omega_ebm", "-o", str(tmp_path / "f.png"),
                 "--no-boundary"]) == 0
    assert "empty" not in capsys.readouterr().err


# a map built by hand: the value of each cell says where it belongs
D_SHUFFLED = np.array([0.7, 0.1, 0.5, 0.3, 0.9])
S_SHUFFLED = np.array([1e-2, 1e-4, 1e-1, 1e-3])


def _known(D, s1):
    """A value that names its cell: 10 D + (log10 sigma1 + 5) / 10, e.g. 7.3 at
    D = 0.7, sigma1 = 1e-2."""
    return 10 * D + (np.log10(s1) + 5) / 10


def _hand_map(D=D_SHUFFLED, s1=S_SHUFFLED):
    DD, SS = np.meshgrid(D, s1)
    regime = np.where(DD > 0.4, 1, 0).astype(np.int8)     # kink right of D = 0.4
    return xr.Dataset(
        {"omega": (("sigma1", "D"), _known(DD, SS), variables.attrs_for("omega")),
         "regime": (("sigma1", "D"), regime, variables.attrs_for("regime"))},
        coords={"D": ("D", D, variables.attrs_for("D")),
                "sigma1": ("sigma1", s1, variables.attrs_for("sigma1")),
                "c": 0.01},
        attrs={"methods": "exact"})


def _inside(coords, a, b):
    """The one coordinate value strictly between edges a and b (in either order)."""
    lo, hi = min(a, b), max(a, b)
    found = coords[(coords > lo) & (coords < hi)]
    assert found.size == 1, (lo, hi, found)
    return found[0]


def _cells_at_their_coordinates(mesh, D, s1, check):
    """Each drawn cell holds exactly one coordinate pair inside it, `check` of its value
    and that pair holds, and the cells run in ascending order (so none overlaps)."""
    xy = mesh.get_coordinates()                      # (ny + 1, nx + 1, 2) cell corners
    values = np.ma.getdata(mesh.get_array()).reshape(xy.shape[0] - 1, xy.shape[1] - 1)
    xe, ye = xy[0, :, 0], xy[:, 0, 1]
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            check(values[i, j], _inside(D, xe[j], xe[j + 1]), _inside(s1, ye[i], ye[i + 1]))
    assert np.all(np.diff(xe) > 0) and np.all(np.diff(ye) > 0)


@pytest.mark.parametrize("order", ["shuffled", "descending", "ascending"])
def test_every_cell_is_drawn_where_its_coordinates_say(order):
    D, s1 = {"shuffled": (D_SHUFFLED, S_SHUFFLED),
             "descending": (np.sort(D_SHUFFLED)[::-1], np.sort(S_SHUFFLED)[::-1]),
             "ascending": (np.sort(D_SHUFFLED), np.sort(S_SHUFFLED))}[order]
    ds = _hand_map(D, s1)
    fig = plot.map_plot(ds, "omega")
    _cells_at_their_coordinates(layer(fig.axes[0], "values"), D, s1,
                                lambda v, d, s: np.testing.assert_allclose(v, _known(d, s)))
    fig = plot.phase_diagram(ds)
    _cells_at_their_coordinates(fig.axes[0].collections[0], D, s1,
                                lambda v, d, s: assert_equal(v, 1 if d > 0.4 else 0))
    fig = plot.map_plot(ds, "omega", x="sigma1", y="D")            # swapped axes
    xy = layer(fig.axes[0], "values").get_coordinates()
    _cells_at_their_coordinates(layer(fig.axes[0], "values"), s1, D,
                                lambda v, s, d: np.testing.assert_allclose(v, _known(d, s)))
    assert xy.shape == (D.size + 1, s1.size + 1, 2)


def assert_equal(a, b):
    assert a == b, (a, b)


def test_strips_facets_and_boundaries_follow_their_coordinates():
    ds = _hand_map()
    # a 1-D map (one strip per regime variable) and a facet's panels
    one = ds.isel(sigma1=0)
    mesh = plot.phase_diagram(one).axes[0].collections[0]
    xe = mesh.get_coordinates()[0, :, 0]
    codes = np.ma.getdata(mesh.get_array()).ravel()
    for j, code in enumerate(codes):
        assert code == (1 if _inside(D_SHUFFLED, xe[j], xe[j + 1]) > 0.4 else 0)
    fig = plot.facet_figure(ds, "omega", facet="sigma1", x="D")
    titles = [a.get_title() for a in fig.axes if a.get_title()]
    assert titles == [rf"({letter}) $\sigma_1$ = {v:g} 1/l$^3$"
                      for letter, v in zip("abcdefgh", np.sort(S_SHUFFLED))]
    for a, s in zip([a for a in fig.axes if a.get_title()], np.sort(S_SHUFFLED)):
        m = layer(a, "values")
        xe = m.get_coordinates()[0, :, 0]
        for j, v in enumerate(np.ma.getdata(m.get_array()).ravel()):
            assert v == pytest.approx(_known(_inside(D_SHUFFLED, xe[j], xe[j + 1]), s))
    # a boundary over shuffled D is drawn as a line in order of D, not a zigzag
    shuffle = np.argsort(np.argsort(D_SHUFFLED))        # sorted -> D_SHUFFLED's order
    real = kinkmap.sweep(D=np.sort(D_SHUFFLED), sigma1=np.geomspace(1e-3, 0.1, 4),
                         c=0.01).isel(D=shuffle)
    bnd = kinkmap.boundary(np.sort(D_SHUFFLED), c=0.01).isel(D=shuffle)
    assert np.array_equal(bnd.D.values, D_SHUFFLED)
    for fig in (plot.phase_diagram(real, boundary=bnd), plot.boundary_plot(bnd)):
        line = max(fig.axes[0].lines, key=lambda ln: len(ln.get_xdata()))
        x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        assert np.all(np.diff(x) > 0)
        want = dict(zip(bnd.D.values, bnd.sigma1_critical.values))
        np.testing.assert_allclose(y, [want[d] for d in x])


def test_a_file_with_a_reversed_axis_is_drawn_at_its_coordinates(tmp_path, monkeypatch):
    ds = kinkmap.sweep(D=np.linspace(0.1, 0.9, 5), sigma1=np.geomspace(1e-3, 0.1, 4),
                       c=0.01, outputs=["regime", "omega"])
    path = tmp_path / "reversed.nc"
    kinkmap.save_map(ds.isel(D=slice(None, None, -1)), path)
    figs = []
    monkeypatch.setattr(plot, "save_figure", lambda fig, path, **kw: figs.append(fig))
    assert main(["plot", str(path), "--var", "omega", "--no-boundary", "-q",
                 "-o", str(tmp_path / "r.png")]) == 0
    omega = ds.omega.transpose("sigma1", "D")
    _cells_at_their_coordinates(
        layer(figs[-1].axes[0], "values"), ds.D.values, ds.sigma1.values,
        lambda v, d, s: np.testing.assert_array_equal(v, omega.sel(D=d, sigma1=s).values))


def test_coordinates_a_figure_cannot_place_are_refused():
    ds = _hand_map()
    with pytest.raises(ValueError, match="coordinate D repeats the value 0.7; a figure "
                                         r"cannot draw two cells at one coordinate: drop the "
                                         r"repeats first \(ds.drop_duplicates\('D'\)\)"):
        plot.map_plot(ds.isel(D=[0, 0, 1]), "omega")
    bad = ds.assign_coords(D=("D", [0.7, np.nan, 0.5, 0.3, 0.9], ds.D.attrs))
    with pytest.raises(ValueError, match=r"coordinate D has 1 value\(s\) that are not "
                                         r"finite \(nan\)"):
        plot.phase_diagram(bad)


def test_kinkmap_info_says_an_axis_is_descending_or_not_monotonic():
    from kinkmap.describe import describe_map
    ds = kinkmap.sweep(D=np.linspace(0.1, 0.9, 5), sigma1=np.geomspace(1e-3, 0.1, 4),
                       c=0.01, outputs=["regime"])

    def row(m, name):
        [line] = [ln for ln in describe_map(m) if ln.split()[:1] == [name]]
        return " ".join(line.split())

    assert row(ds, "D") == "D 5 0.1 .. 0.9 linear initial curvature D (1/l)"
    assert row(ds.isel(D=slice(None, None, -1)), "D") == \
        "D 5 0.1 .. 0.9 linear, descending initial curvature D (1/l)"
    assert row(ds.isel(sigma1=slice(None, None, -1)), "sigma1").startswith(
        "sigma1 4 0.001 .. 0.1 log, descending")
    assert row(ds.isel(D=[3, 0, 4, 1, 2]), "D") == \
        "D 5 0.1 .. 0.9 not monotonic initial curvature D (1/l)"
