"""Tests for kinkmap.plot: figures from Datasets, consistent regime colours, files.

Each test builds a small map with kinkmap.sweep and checks what the figure shows (the
colours of given cells, legend entries, line data, axis scales and labels), not pixels.
"""

import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import LogNorm, to_hex
from matplotlib.figure import Figure

import kinkmap
from kinkmap import plot
from kinkmap.scene import map_boundary
from kinkmap.seed import seed_figure1_data, seed_figure2_data

REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def eta_map():
    salt = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10)
    return kinkmap.sweep(D=np.linspace(0.05, 0.95, 12), eta=np.geomspace(1e-6, 1, 10),
                         salt=salt, c=0.01)


def mesh_of(fig):
    ax = fig.axes[0]
    return ax, ax.collections[0]


def legend_labels(fig):
    legends = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend()]
    return [t.get_text() for lg in legends for t in lg.get_texts()]


def cell_color(mesh, value):
    return to_hex(mesh.cmap(mesh.norm(value)))


def test_regime_colours_cover_every_regime_in_code_order():
    assert tuple(plot.REGIME_COLORS) == REGIMES == kinkmap._codes.REGIME_NAMES
    cmap, norm = plot.regime_colormap()
    for code, name in enumerate(REGIMES):
        assert to_hex(cmap(norm(code))) == to_hex(plot.REGIME_COLORS[name])
    assert len({to_hex(c) for c in plot.REGIME_COLORS.values()}) == len(REGIMES)


def test_phase_diagram(two_methods):
    bnd = map_boundary(two_methods)
    fig = plot.phase_diagram(two_methods, boundary=bnd)
    assert isinstance(fig, Figure)
    ax, mesh = mesh_of(fig)
    codes = two_methods.regime_exact.values
    # the same colour for the same regime, whatever the map holds
    for code in np.unique(codes):
        assert cell_color(mesh, code) == to_hex(plot.REGIME_COLORS[REGIMES[code]])
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(codes.shape), codes)
    labels = legend_labels(fig)
    present = {REGIMES[c] for c in np.unique(codes)}
    assert {lab.split(" (")[0] for lab in labels if not lab.startswith("kink boundary")} \
        == present                                       # only regimes present
    assert any("exact" in lab for lab in labels) and any("EBM" in lab for lab in labels)
    assert ax.get_yscale() == "log" and ax.get_xscale() == "linear"
    assert ax.get_xlabel() == "initial curvature D (1/l)"
    assert ax.get_ylabel() == r"interfacial factor $\sigma_1$ (1/l$^3$)"
    solid, dashed = ax.lines[0], ax.lines[1]
    assert solid.get_linestyle() == "-" and dashed.get_linestyle() != "-"
    np.testing.assert_array_equal(solid.get_ydata(), bnd["sigma1_critical"].values)
    assert "exact" in ax.get_title() and "c = 0.01" in ax.get_title()


def test_phase_diagram_eta_axis(eta_map):
    fig = plot.phase_diagram(eta_map, boundary=map_boundary(eta_map))
    ax, _ = mesh_of(fig)
    assert ax.get_ylabel() == r"salt concentration $\eta$ (mol/L)" and ax.get_yscale() == "log"
    assert "illustrative" in ax.get_title()
    assert len(ax.lines) >= 1


def test_phase_diagram_swapped_axes_and_regime_ebm(two_methods):
    fig = plot.phase_diagram(two_methods, "regime_ebm", x="sigma1", y="D",
                             boundary=map_boundary(two_methods))
    ax, mesh = mesh_of(fig)
    assert ax.get_xscale() == "log" and ax.get_ylabel().startswith("initial curvature")
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(12, 10),
                                  two_methods.regime_ebm.transpose("D", "sigma1").values)
    assert "(ebm)" in ax.get_title()


def test_phase_diagram_1d_strips():
    ds = kinkmap.sweep(D=np.linspace(0.05, 0.95, 9), sigma1=0.03, method=["exact", "ebm"])
    fig = plot.phase_diagram(ds)
    ax, mesh = mesh_of(fig)
    assert [t.get_text() for t in ax.get_yticklabels()] == ["exact", "ebm"]
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(2, 9),
                                  np.stack([ds.regime_exact.values, ds.regime_ebm.values]))


def test_phase_diagram_rejects_other_variables(two_methods):
    with pytest.raises(ValueError, match="not a regime variable"):
        plot.phase_diagram(two_methods, "omega")


@pytest.mark.parametrize("var", ["s_kink", "omega", "r_kappa_max", "kappa_max_exact",
                                 "omega_rel_error_ebm"])
def test_map_plot_numbers(two_methods, var):
    fig = plot.map_plot(two_methods, var, boundary=map_boundary(two_methods))
    ax, mesh = mesh_of(fig)
    assert len(fig.axes) == 2                          # map and colour bar
    assert fig.axes[1].get_ylabel()                    # colour bar labelled
    assert ax.get_title()


def test_map_plot_ebm_error_log_scale_and_nan_legend(two_methods):
    fig = plot.map_plot(two_methods, "ebm_error")
    ax, mesh = mesh_of(fig)
    assert isinstance(mesh.norm, LogNorm)
    err = np.abs(two_methods.omega_rel_error_ebm.values)
    assert mesh.norm.vmin == pytest.approx(np.nanmin(err[err > 0]))
    assert r"\omega_\mathrm{EBM} - \omega_\mathrm{exact}" in fig.axes[1].get_ylabel()
    assert any(lab.startswith("no value") for lab in legend_labels(fig))


def test_map_plot_flags_and_bools(two_methods):
    fig = plot.map_plot(two_methods, "kink_exact")
    assert {"kink", "not kink"} >= {lab.split(" (")[0] for lab in legend_labels(fig)}
    assert cell_color(mesh_of(fig)[1], 1) == to_hex(plot.REGIME_COLORS["kink"])
    fig = plot.map_plot(two_methods, "ebm_status")
    names = kinkmap._codes.EBM_STATUS_NAMES
    present = {names[c] for c in np.unique(two_methods.ebm_status_ebm.values)}
    assert {lab.split(" (")[0] for lab in legend_labels(fig)} == present
    fig = plot.map_plot(two_methods, "regime")          # regimes go to the phase diagram
    assert any(lab.startswith("oscillation") for lab in legend_labels(fig))


def test_map_plot_log_and_linear_options(two_methods):
    ax, mesh = mesh_of(plot.map_plot(two_methods, "omega", log=True))
    assert isinstance(mesh.norm, LogNorm)
    ax, mesh = mesh_of(plot.map_plot(two_methods, "ebm_error", log=False))
    assert not isinstance(mesh.norm, LogNorm)
    with pytest.raises(ValueError, match="colormap"):
        plot.map_plot(two_methods, "omega", cmap="not-a-colormap")


def test_draws_into_given_axes(two_methods):
    fig = Figure()
    ax = fig.add_subplot()
    assert plot.phase_diagram(two_methods, ax=ax) is fig
    assert ax.collections and ax.get_legend() is not None


def test_get_variable_resolution(two_methods):
    assert plot.get_variable(two_methods, "omega").name == "omega_exact"
    assert plot.get_variable(two_methods, "omega_ebm").name == "omega_ebm"
    rk = plot.get_variable(two_methods, "r_kappa_max")
    xr.testing.assert_equal(rk, (two_methods.kappa_max_exact * 1.0).rename("r_kappa_max"))
    err = plot.get_variable(two_methods, "ebm_error")
    np.testing.assert_array_equal(err.values, np.abs(two_methods.omega_rel_error_ebm.values))
    with pytest.raises(ValueError, match=r"no variable 'omegaa' \(did you mean"):
        plot.get_variable(two_methods, "omegaa")
    single = kinkmap.sweep(D=np.array([0.3, 0.6]), sigma1=0.01, r=0.9, outputs=["kappa_max"])
    np.testing.assert_allclose(plot.get_variable(single, "r_kappa_max").values,
                               0.9 * single.kappa_max.values)
    assert not plot.has_variable(single, "ebm_error")
    assert "ebm_error" in plot.variable_names(two_methods)


def test_select_2d_and_dimension_errors():
    ds = kinkmap.sweep(D=np.linspace(0.1, 0.9, 4), sigma1=np.geomspace(1e-3, 0.1, 3),
                       c=np.array([0.0, 0.01, 0.05]), outputs=["regime"])
    with pytest.raises(ValueError, match="more dimensions than the plot: c"):
        plot.phase_diagram(ds)
    sub, picked = plot.select_2d(ds)
    assert picked == {"c": 0.0} and set(sub.dims) == {"sigma1", "D"}
    sub, picked = plot.select_2d(ds, sel={"c": 0.012})
    assert picked == {} and float(sub.c) == 0.01
    sub, picked = plot.select_2d(ds, x="D", y="c")
    assert set(picked) == {"sigma1"} and set(sub.dims) == {"c", "D"}
    with pytest.raises(ValueError, match="'J' is not a dimension"):
        plot.select_2d(ds, sel={"J": 0.0})
    with pytest.raises(ValueError, match="x dimension 'eta'"):
        plot.phase_diagram(sub, x="eta")
    with pytest.raises(ValueError, match="must differ"):
        plot.phase_diagram(sub, x="D", y="D")


def test_axis_labels_have_units():
    assert plot.axis_label("D") == "initial curvature D (1/l)"
    assert plot.axis_label("sigma1") == r"interfacial factor $\sigma_1$ (1/l$^3$)"
    assert plot.axis_label("eta") == r"salt concentration $\eta$ (mol/L)"
    assert "(K)" in plot.axis_label("temperature")


def test_seed_figures():
    fig1 = plot.seed_figure1(seed_figure1_data(num=201))
    top, bottom = fig1.axes
    assert len(top.lines) >= 3 and bottom.get_yscale() == "log"
    assert "Figure 1" in fig1._suptitle.get_text()
    fig2 = plot.seed_figure2(seed_figure2_data(num=201))
    assert len(fig2.axes) == 2 and all(a.name == "3d" for a in fig2.axes)
    assert "(A) D = 0.8" in fig2.axes[0].get_title()
    assert "(B) D = 0.5" in fig2.axes[1].get_title()
    with pytest.raises(ValueError):
        plot.seed_figure1(xr.Dataset())
    with pytest.raises(ValueError):
        plot.seed_figure2([])


def test_orbit_and_boundary_figures():
    traj = kinkmap.trajectory(0.9, 0.05, c=0.01, num=101)      # kinks
    fig = plot.orbit_figure([traj])
    assert any("kink limit" in lab for lab in legend_labels(fig))
    bnd = kinkmap.boundary(np.linspace(0.1, 0.9, 5), c=0.01)
    fig = plot.boundary_plot(bnd)
    assert len(fig.axes[0].lines) == 2
    with pytest.raises(ValueError, match="D dimension"):
        plot.boundary_plot(kinkmap.boundary(0.5))


def test_save_figure(tmp_path, two_methods):
    fig = plot.phase_diagram(two_methods)
    out = plot.save_figure(fig, tmp_path / "f.png")
    assert out.read_bytes()[:8] == PNG
    plot.save_figure(fig, tmp_path / "f.svg")
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()[:500]
    with pytest.raises(ValueError, match="unknown format '.pngg'"):
        plot.save_figure(fig, tmp_path / "f.pngg")
    with pytest.raises(OSError):
        plot.save_figure(fig, tmp_path / "missing-dir" / "f.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "f.svg"]  # no temp files


def _lightness(colour: str) -> float:
    """CIE 1976 L* of an sRGB hex colour (D65), written out from the standard."""
    rgb = [int(colour.lstrip("#")[i:i + 2], 16) / 255 for i in (0, 2, 4)]
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    y = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]
    return 116 * y ** (1 / 3) - 16 if y > (6 / 29) ** 3 else (29 / 3) ** 3 * y


def test_regime_colours_stay_apart_in_greyscale():
    from kinkmap.plot import REGIME_COLORS

    assert set(REGIME_COLORS) == {"oscillation", "kink", "equilibrium", "separatrix",
                                  "unresolved", "invalid"}
    lightness = sorted(_lightness(c) for c in REGIME_COLORS.values())
    assert min(b - a for a, b in zip(lightness, lightness[1:])) >= 10
    assert abs(_lightness(REGIME_COLORS["oscillation"]) - _lightness(REGIME_COLORS["kink"])) >= 25
    assert _lightness("#ffffff") == pytest.approx(100) and _lightness("#000000") == 0


def test_signed_variable_gets_a_diverging_scale_centred_on_zero(two_methods):
    err = two_methods.omega_rel_error_ebm.values
    finite = err[np.isfinite(err)]
    assert finite.min() < 0 < finite.max()           # the EBM errs to both sides here
    ax, mesh = mesh_of(plot.map_plot(two_methods, "omega_rel_error_ebm"))
    reach = max(-finite.min(), finite.max())
    assert (mesh.norm.vmin, mesh.norm.vmax) == (-reach, reach)
    assert mesh.cmap.name.startswith("RdYlBu_r")
    ax, mesh = mesh_of(plot.map_plot(two_methods, "omega_exact"))   # one sign: as before
    assert mesh.cmap.name.startswith("viridis")
    assert mesh.norm.vmin > 0
