"""Tests for kinkmap.config (the TOML schema shared by sweep configs and scenes),
kinkmap.scene (the default scene, boundaries matched to maps, rendering) and kinkmap.seed
(the data of the seed's figures).

References are numpy's linspace/geomspace, kinkmap.boundary called directly, closed-form
facts (tau = m/2 for J = 0, |T| = 1) and the seed's stated parameters, never the
modules' own output.
"""

import math

import numpy as np
import pytest

import kinkmap
from kinkmap import scene, seed
from kinkmap.config import load_sweep_config, parse_axis, parse_axis_text, sweep_kwargs
from kinkmap.scene import load_scene, map_boundary
from kinkmap.seed import seed_figure1_data, seed_figure2_data


# -- axes -------------------------------------------------------------------------------

def test_axis_number_list_and_tables():
    assert parse_axis("c", 0.01) == 0.01
    assert parse_axis("c", 3) == 3.0 and isinstance(parse_axis("c", 3), float)
    np.testing.assert_array_equal(parse_axis("D", [0.1, 0.2]), [0.1, 0.2])
    np.testing.assert_array_equal(parse_axis("D", {"start": 0.01, "stop": 0.99, "num": 7}),
                                  np.linspace(0.01, 0.99, 7))
    np.testing.assert_array_equal(
        parse_axis("sigma1", {"start": 1e-5, "stop": 1.0, "num": 6, "spacing": "log"}),
        np.geomspace(1e-5, 1.0, 6))
    np.testing.assert_array_equal(
        parse_axis("D", {"start": 0.1, "stop": 0.9, "num": 5, "spacing": "linear"}),
        np.linspace(0.1, 0.9, 5))


def test_axis_scale_shrinks_tables_only():
    table = {"start": 0.0, "stop": 1.0, "num": 300}
    assert parse_axis("D", table, scale=0.1).size == 30
    assert parse_axis("D", table, scale=0.001).size == 3          # at least 3 points
    assert parse_axis("D", {"start": 0.5, "stop": 0.5, "num": 1}, scale=10).size == 1
    np.testing.assert_array_equal(parse_axis("D", [0.1, 0.2, 0.3], scale=0.1), [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="scale"):
        parse_axis("D", table, scale=0)


@pytest.mark.parametrize("value, match", [
    ({"start": 0.1, "stop": 0.9, "nun": 3}, r"unknown key 'nun' \(did you mean 'num'\?\)"),
    ({"start": 0.1, "stop": 0.9}, "lacks num"),
    ({"start": 0.1, "stop": 0.9, "num": 2.5}, "num must be an integer"),
    ({"start": 0.1, "stop": 0.9, "num": 0}, "num must be an integer >= 1"),
    ({"start": 0.1, "stop": 0.9, "num": True}, "num must be an integer"),
    ({"start": 0.1, "stop": 0.9, "num": 3, "spacing": "logg"}, r"did you mean 'log'\?"),
    ({"start": 0.0, "stop": 1.0, "num": 3, "spacing": "log"}, "must be > 0"),
    ({"start": "a", "stop": 1.0, "num": 3}, "D.start must be a number"),
    ([0.1, "x"], "list of numbers"),
    ([], "empty list"),
    (True, "must be a number, a list"),
    ("0.1", "must be a number, a list"),
])
def test_axis_errors_name_the_problem(value, match):
    with pytest.raises(ValueError, match=match):
        parse_axis("D", value, where="cfg.toml")


def test_axis_errors_start_with_where():
    with pytest.raises(ValueError, match=r"^cfg\.toml: "):
        parse_axis("D", [], where="cfg.toml")


def test_axis_text_forms():
    assert parse_axis_text("D", "0.5") == 0.5
    np.testing.assert_array_equal(parse_axis_text("D", "0.1,0.2,0.4"), [0.1, 0.2, 0.4])
    np.testing.assert_array_equal(parse_axis_text("D", "0.01:0.99:5"), np.linspace(0.01, 0.99, 5))
    np.testing.assert_array_equal(parse_axis_text("eta", "1e-3:1:4:log"),
                                  np.geomspace(1e-3, 1, 4))
    for bad in ("abc", "0.1:0.2", "0.1:0.2:x", "0.1:0.2:3:cubic", "1:2:3:4:5"):
        with pytest.raises(ValueError, match="--D"):
            parse_axis_text("D", bad)


# -- sweep configs ----------------------------------------------------------------------

@pytest.mark.parametrize("key, suggestion", [("sigma", "sigma1"), ("d", "D"),
                                             ("methd", "method"), ("gama_max", "gamma_max"),
                                             ("rtoll", "rtol")])
def test_unknown_key_suggests_nearest(key, suggestion):
    cfg = {"D": [0.5], "sigma1": 0.01, key: 1.0}
    with pytest.raises(ValueError, match=rf"unknown key '{key}' \(did you mean '{suggestion}'\?\)"):
        sweep_kwargs(cfg, where="my.toml")


def test_unknown_key_without_close_match_lists_valid_keys():
    with pytest.raises(ValueError, match="valid keys: D, sigma1, eta") as info:
        sweep_kwargs({"D": [0.5], "sigma1": 0.01, "zzzzqqq": 1})
    assert "did you mean" not in str(info.value)


def test_sweep_kwargs_types():
    kw = sweep_kwargs({
        "D": {"start": 0.1, "stop": 0.9, "num": 4}, "eta": [1e-3, 1e-2], "c": 0.01,
        "method": ["exact", "ebm"], "outputs": ["regime", "omega"], "chunks": {"D": 2},
        "rtol": 1e-10, "variant": "published", "gamma_max": [1e-6, 2e-6],
        "salt": {"length_unit": 5.5e-10, "K": 500},
    })
    assert kw["method"] == ["exact", "ebm"] and kw["outputs"] == ["regime", "omega"]
    assert kw["chunks"] == {"D": 2} and kw["rtol"] == 1e-10 and kw["variant"] == "published"
    assert kw["salt"] == kinkmap.SaltModel(length_unit=5.5e-10, K=500)
    np.testing.assert_array_equal(kw["gamma_max"], [1e-6, 2e-6])
    ds = kinkmap.sweep(**kw)
    assert ds.regime_exact.dims == ("gamma_max", "eta", "D")


@pytest.mark.parametrize("cfg, match", [
    ({"sigma1": 0.01}, "no D axis"),
    ({"D": [0.5]}, "give sigma1"),
    ({"D": [0.5], "sigma1": 0.01, "method": 3}, "method must be a name"),
    ({"D": [0.5], "sigma1": 0.01, "method": []}, "method must be a name"),
    ({"D": [0.5], "sigma1": 0.01, "chunks": "big"}, "chunks must be"),
    ({"D": [0.5], "sigma1": 0.01, "chunks": {"D": 1.5}}, "chunks.D must be an integer"),
    ({"D": [0.5], "sigma1": 0.01, "h": "small"}, "h must be a number"),
    ({"D": [0.5], "sigma1": 0.01, "variant": 1}, "variant must be a string"),
    ({"D": [0.5], "eta": 0.1, "salt": {"gamma_mx": 1e-6}},
     r"\[salt\]: unknown key 'gamma_mx' \(did you mean 'gamma_max'\?\)"),
    ({"D": [0.5], "eta": 0.1, "salt": {"K": "x"}}, "salt.K must be a number"),
    ({"D": [0.5], "eta": 0.1, "salt": {"temperature": -1.0}}, r"\[salt\]: temperature must be > 0"),
    ({"D": [0.5], "eta": 0.1, "salt": 3}, "salt must be a table"),
])
def test_sweep_kwargs_errors(cfg, match):
    with pytest.raises(ValueError, match=match):
        sweep_kwargs(cfg, where="cfg.toml")


def test_load_sweep_config_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('D = {start = 0.1, stop = 0.9, num = 9}\nsigma1 = [1e-4, 1e-2]\n'
                    'c = 0.01\nmethod = "exact"\n')
    kw = load_sweep_config(path)
    np.testing.assert_array_equal(kw["D"], np.linspace(0.1, 0.9, 9))
    assert kw["c"] == 0.01 and kw["method"] == "exact"
    assert load_sweep_config(path, scale=0.5)["D"].size == 4


def test_load_sweep_config_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_sweep_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("D = [0.1, 0.2\n")
    with pytest.raises(ValueError, match=r"bad\.toml: not valid TOML"):
        load_sweep_config(bad)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00D = 1")
    with pytest.raises(ValueError, match="bin.toml"):
        load_sweep_config(binary)
    with pytest.raises(ValueError, match="directory"):
        load_sweep_config(tmp_path)


def test_example_config_parses_and_sweeps():
    import tomllib
    from importlib import resources

    text = resources.files("kinkmap").joinpath("data", "example_sweep.toml").read_text()
    kw = sweep_kwargs(tomllib.loads(text), scale=0.05)
    assert kw["method"] == ["exact", "ebm"]
    ds = kinkmap.sweep(**kw)
    assert set(ds.dims) == {"sigma1", "D"}


# -- the default scene ------------------------------------------------------------------

def test_default_scene_matches_the_design():
    sc = load_scene()
    assert list(sc.maps) == ["sigma1_D", "eta_D"]
    a, b = sc.maps["sigma1_D"], sc.maps["eta_D"]
    np.testing.assert_array_equal(a["D"], np.linspace(0.01, 0.99, 300))
    np.testing.assert_array_equal(a["sigma1"], np.geomspace(1e-5, 1, 300))
    np.testing.assert_array_equal(b["eta"], np.geomspace(1e-6, 1, 300))
    for kw in (a, b):                       # the seed's parameters
        assert (kw["c"], kw["J"], kw["r"]) == (0.01, 0.0, 1.0)
        assert kw["method"] == ["exact", "ebm"]
    assert b["salt"] == kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10)
    assert sc.figure1 == {"c": 0.01, "J": 0.0, "r": 1.0, "D": 0.8, "sigma1": 1e-5,
                          "periods": 2.0, "num": 2001, "h": 0.05}
    assert sc.figure2["D"] == [0.8, 0.5] and sc.figure2["m"] == seed.DEFAULT_M


def test_default_scene_scale():
    sc = load_scene(scale=0.1)
    assert sc.maps["sigma1_D"]["D"].size == 30 and sc.maps["eta_D"]["eta"].size == 30


def test_default_salt_crosses_the_boundary_inside_the_window():
    """The TOML's claim: sigma1(eta) crosses the kink boundary for eta in [1e-6, 1]."""
    salt = load_scene().maps["eta_D"]["salt"]
    D = np.linspace(0.05, 0.95, 10)
    crit = kinkmap.boundary(D, c=0.01, along="sigma1")["sigma1_critical"].values
    s_lo, s_hi = salt.sigma1(1.0), salt.sigma1(1e-6)    # sigma1 falls with eta
    assert np.all((crit > s_lo) & (crit < s_hi))
    # and with SaltModel's defaults every point kinks (why the scene sets its own)
    assert kinkmap.SaltModel().sigma1(1.0) > crit.max()


def test_scene_errors(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('titel = "x"\n')
    with pytest.raises(ValueError, match=r"unknown key 'titel' \(did you mean 'title'\?\)"):
        load_scene(p)
    p.write_text('[maps.a]\nD = [0.5]\nsigma1 = 0.01\nsigmaa = 2\n')
    with pytest.raises(ValueError, match=r"\[maps\.a\]: unknown key 'sigmaa'"):
        load_scene(p)
    p.write_text('[maps."../x"]\nD = [0.5]\nsigma1 = 0.01\n')
    with pytest.raises(ValueError, match="cannot be a file name"):
        load_scene(p)
    p.write_text('[figure2]\nmm = 0.3\n')
    with pytest.raises(ValueError, match=r"unknown key 'mm' \(did you mean 'm'\?\)"):
        load_scene(p)
    with pytest.raises(FileNotFoundError):
        load_scene(tmp_path / "missing.toml")


# -- boundaries matched to maps ---------------------------------------------------------

def test_map_boundary_sigma1_equals_direct_call():
    D = np.linspace(0.1, 0.9, 5)
    ds = kinkmap.sweep(D=D, sigma1=np.geomspace(1e-3, 1e-1, 4), c=0.01, outputs=["regime"])
    bnd = map_boundary(ds, min_points=3)
    ref = kinkmap.boundary(D, c=0.01, along="sigma1")
    np.testing.assert_array_equal(bnd["sigma1_critical"].values, ref["sigma1_critical"].values)
    assert map_boundary(ds, min_points=50).sizes["D"] == 50      # refined over D's range


def test_map_boundary_eta_uses_the_maps_salt_model():
    salt = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10)
    D = np.linspace(0.1, 0.9, 5)
    ds = kinkmap.sweep(D=D, eta=np.geomspace(1e-5, 1, 4), salt=salt, c=0.01,
                       outputs=["regime"])
    bnd = map_boundary(ds, min_points=3)
    ref = kinkmap.boundary(D, c=0.01, along="eta", salt=salt)
    np.testing.assert_allclose(bnd["eta_critical"].values, ref["eta_critical"].values,
                               rtol=1e-12)


def test_map_boundary_of_a_slice_at_one_temperature():
    # the map's model at T = 320 K is A = k_B T L_p with the default L_p, as if built so
    salt = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10)
    D = np.linspace(0.1, 0.9, 5)
    ds = kinkmap.sweep(D=D, eta=np.geomspace(1e-5, 1, 4), salt=salt, c=0.01,
                       temperature=[280.0, 320.0], outputs=["regime"])
    bnd = map_boundary(ds.isel(temperature=1), min_points=3)
    at_320 = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10, temperature=320.0)
    ref = kinkmap.boundary(D, c=0.01, along="eta", salt=at_320)
    np.testing.assert_allclose(bnd["eta_critical"].values, ref["eta_critical"].values,
                               rtol=1e-12)


def test_map_boundary_not_applicable():
    ds = kinkmap.sweep(D=np.array([0.2, 0.5]), sigma1=0.01, c=np.array([0.0, 0.01]),
                       outputs=["regime"])
    assert map_boundary(ds) is None                      # c still swept
    assert map_boundary(ds.isel(c=0)) is not None
    one = kinkmap.sweep(D=0.5, sigma1=np.array([0.01, 0.02]), outputs=["regime"])
    assert map_boundary(one) is None                     # no D dimension


# -- the seed's figures -----------------------------------------------------------------

def test_seed_figure1_data():
    ds = seed_figure1_data(num=401)
    period = kinkmap.orbit(0.8, 1e-5, c=0.01).period
    assert ds.attrs["D"] == 0.8 and ds.attrs["sigma1"] == 1e-5 and ds.attrs["c"] == 0.01
    assert ds["s"].values[-1] == pytest.approx(2 * period)
    for m in ("exact", "rk4", "ebm"):
        assert ds[f"kappa_{m}"].values[0] == pytest.approx(0.8, abs=1e-12)
        assert ds.attrs[f"regime_{m}"] == "oscillation"
    rk4 = np.max(np.abs(ds.kappa_rk4 - ds.kappa_exact))
    ebm = np.max(np.abs(ds.kappa_ebm - ds.kappa_exact))
    assert rk4 < 1e-5 < ebm          # RK4 at h = 0.05 is far closer than the EBM


def test_seed_figure2_data():
    out = seed_figure2_data(num=301, m=0.3)
    assert [d.attrs["D"] for d in out] == [0.8, 0.5]
    for d in out:
        np.testing.assert_allclose(d["torsion"].values, 0.15)    # tau = m/2 for J = 0
        assert np.all(np.isfinite(d["position"].values))
        np.testing.assert_allclose(np.linalg.norm(d["tangent"].values, axis=1), 1.0,
                                   atol=1e-12)
        assert d["curvature"].values[0] == pytest.approx(d.attrs["D"])


def test_render_scene_writes_and_reports(tmp_path):
    sc = load_scene(scale=0.03)
    seen = []
    written = scene.render_scene(sc, tmp_path / "out", report=seen.append)
    assert written == seen
    names = {p.name for p in written}
    assert names == {"sigma1_D.nc", "phase_sigma1_D.png", "s_kink_sigma1_D.png",
                     "ebm_error_sigma1_D.png", "eta_D.nc", "phase_eta_D.png",
                     "s_kink_eta_D.png", "ebm_error_eta_D.png"}
    ds = kinkmap.open_map(tmp_path / "out" / "eta_D.nc")
    assert ds.sizes == {"eta": 9, "D": 9}
    assert math.isclose(ds.attrs["salt_gamma_max"], 2.9e-6)
