"""Salt laws where users meet them: TOML [salt] model = ..., --salt model=..., kinkmap
info and plot titles naming the law, and boundary files read by kinkmap info / plot.

References: the models built directly through their classes (kinkmap.salt), whose
numbers tests/salt/test_salt.py checks against closed forms and the published correlation.
"""

import numpy as np
import pytest

import kinkmap
from kinkmap import LinearSalt, SaltModel, SeawaterSalt, TableSalt
from kinkmap.boundary import open_boundary
from kinkmap.cli import main
from kinkmap.config import load_sweep_config, salt_model, sweep_kwargs
from kinkmap.salt import SharqawySeawaterSalt

PNG = b"\x89PNG\r\n\x1a\n"


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("table, expected", [
    ({}, SaltModel()),
    ({"model": "szyszkowski", "gamma_max": -4.4e-7, "K": 1.93},
     SaltModel(gamma_max=-4.4e-7, K=1.93)),
    ({"model": "linear", "increment": 1.6e-3}, LinearSalt(increment=1.6e-3)),
    ({"model": "seawater", "temperature": 293.15}, SeawaterSalt(temperature=293.15)),
    ({"model": "seawater_sharqawy2010", "temperature": 293.15},
     SharqawySeawaterSalt(temperature=293.15)),
    ({"model": "table", "eta": [0.0, 0.5, 1.0], "sigma": [0.072, 0.0728, 0.0736],
      "source": "made up"},
     TableSalt([0.0, 0.5, 1.0], [0.072, 0.0728, 0.0736], source="made up")),
])
def test_salt_table_builds_each_model(table, expected):
    got = salt_model("cfg.toml", table)
    assert type(got) is type(expected) and got == expected


def test_table_file_is_relative_to_the_toml_file(tmp_path):
    sub = tmp_path / "scenes"
    sub.mkdir()
    (sub / "nacl.csv").write_text("eta,sigma\n0.0,0.0720\n0.5,0.0728\n1.0,0.0736\n")
    cfg = sub / "t.toml"
    cfg.write_text('D = [0.3, 0.6]\neta = [0.1, 0.5]\n[salt]\nmodel = "table"\n'
                   'file = "nacl.csv"\n')
    kw = load_sweep_config(cfg)          # read from elsewhere: the path is the file's
    assert isinstance(kw["salt"], TableSalt)
    assert kw["salt"].eta_points == (0.0, 0.5, 1.0)


@pytest.mark.parametrize("table, match", [
    ({"model": "sea"}, r"unknown model 'sea' \(did you mean 'seawater'\?\)"),
    ({"model": "seawater", "sigma0": 0.07}, r"\[salt\] \(model 'seawater'\): unknown key "
                                            "'sigma0'"),
    ({"model": "linear"}, "needs increment"),
    ({"model": "table", "eta": [0.0, "a"], "sigma": [1.0, 2.0]}, "list of numbers"),
    ({"model": "seawater", "extrapolate": 1}, "true or false"),
    ({"model": "table", "file": "missing.csv"}, "missing.csv"),
])
def test_salt_table_errors(table, match):
    with pytest.raises(ValueError, match=match):
        salt_model("cfg.toml", table)


def test_cli_salt_model_and_boundary_files(tmp_path, capsys):
    out = tmp_path / "b.nc"
    status, _, err = run(capsys, "boundary", "--D", "0.3:0.8:6", "--c", 0.01, "--along", "eta",
                         "--salt", "model=linear", "--salt", "sigma0=0.008", "--salt",
                         "increment=0.002", "-o", out)
    assert status == 0, err
    ref = kinkmap.boundary(np.linspace(0.3, 0.8, 6), along="eta", c=0.01,
                           salt=LinearSalt(sigma0=0.008, increment=0.002))
    got = open_boundary(out)
    np.testing.assert_array_equal(got.eta_critical.values, ref.eta_critical.values)
    status, text, _ = run(capsys, "info", out)
    assert status == 0
    assert "kink iff eta above eta_critical" in text
    assert "salt model (linear, sigma0 = 0.008 N/m" in text and "illustrative" not in text
    status, _, err = run(capsys, "plot", out, "-o", tmp_path / "b.png")
    assert status == 0, err
    assert (tmp_path / "b.png").read_bytes()[:8] == PNG


def test_info_names_the_law_and_a_calibration(tmp_path, capsys):
    eta = np.geomspace(1e-3, 1.0, 15)
    fit = SaltModel.fit(eta, SaltModel(sigma0=0.05, gamma_max=2e-6, K=50.0).sigma(eta)
                        + np.random.default_rng(3).normal(0, 1e-5, eta.size), 1e-5)
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.01, 0.1], salt=fit, outputs=["regime"])
    kinkmap.save_map(ds, tmp_path / "f.nc")
    status, text, _ = run(capsys, "info", tmp_path / "f.nc")
    assert status == 0
    assert "salt model (Eq. 12, Szyszkowski)" in text and "illustrative" not in text
    assert "calibration (fitted):" in text and "gamma_max = " in text and "+-" in text
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.01, 0.1], salt=SharqawySeawaterSalt(),
                       outputs=["regime"])
    kinkmap.save_map(ds, tmp_path / "s.nc")
    status, text, _ = run(capsys, "info", tmp_path / "s.nc")
    assert "salt model (seawater (Sharqawy, Lienhard and Zubair 2010)" in text
    assert "tension rises with eta: kinks above" in text
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.01, 0.1], salt=SeawaterSalt(), outputs=["regime"])
    kinkmap.save_map(ds, tmp_path / "n.nc")
    status, text, _ = run(capsys, "info", tmp_path / "n.nc")
    assert "salt model (seawater (Nayar, Panchanathan, McKinley and Lienhard 2014)" in text
    assert "tension rises with eta: kinks above" in text


def test_plot_title_names_the_salt_law():
    from kinkmap.plot import phase_diagram

    ds = kinkmap.sweep(D=np.linspace(0.2, 0.8, 4), eta=[0.0, 0.1, 0.3],
                       salt=SharqawySeawaterSalt())
    title = phase_diagram(ds).axes[0].get_title()
    assert "salt: seawater (Sharqawy, Lienhard and Zubair 2010)" in title
    assert "illustrative" not in title
    ds = kinkmap.sweep(D=np.linspace(0.2, 0.8, 4), eta=[0.0, 0.1, 0.3], salt=SeawaterSalt())
    title = phase_diagram(ds).axes[0].get_title()
    assert "salt: seawater (Nayar, Panchanathan, McKinley and Lienhard 2014)" in title
    default = kinkmap.sweep(D=np.linspace(0.2, 0.8, 4), eta=[0.0, 0.1], salt=SaltModel())
    assert "illustrative" in phase_diagram(default).axes[0].get_title()


def test_toml_sweep_with_seawater(tmp_path):
    kw = sweep_kwargs({"D": [0.3, 0.6], "eta": [0.0, 0.3], "c": 0.01,
                       "salt": {"model": "seawater"}})
    ds = kinkmap.sweep(**kw)
    assert ds.attrs["salt_law"] == "seawater"
    np.testing.assert_array_equal(
        ds.kink.values, kinkmap.sweep(D=[0.3, 0.6], eta=[0.0, 0.3], c=0.01,
                                      salt=SeawaterSalt()).kink.values)


def test_salt_scenes_render_both_directions(tmp_path):
    """The shipped salt scenes: sea salt kinks above eta_c, the surfactant below it,
    each with its map, phase diagram and boundary files."""
    from kinkmap.boundary import open_boundary
    from kinkmap.scene import load_scene, render_scene

    sc = load_scene("salts", scale=0.1)
    assert sc.boundaries and set(sc.maps) == {"seawater_eta_D", "surfactant_eta_D"}
    names = {p.name for p in render_scene(sc, tmp_path)}
    for m in sc.maps:
        assert {f"{m}.nc", f"phase_{m}.png", f"boundary_{m}.nc", f"boundary_{m}.png"} <= names
    sea = open_boundary(tmp_path / "boundary_seawater_eta_D.nc")
    surf = open_boundary(tmp_path / "boundary_surfactant_eta_D.nc")
    assert sea.attrs["salt_direction"] == 1 and surf.attrs["salt_direction"] == -1
    ds = kinkmap.open_map(tmp_path / "seawater_eta_D.nc")
    assert ds.attrs["physical_sigma1_per_N_per_m"] == pytest.approx(4.85861, rel=1e-5)
    # each column switches at most once, in the direction the law says
    for name, kinks_high in (("seawater_eta_D", True), ("surfactant_eta_D", False)):
        k = kinkmap.open_map(tmp_path / f"{name}.nc").kink_exact.values    # (eta, D)
        steps = np.diff(k.astype(int), axis=0)
        assert np.all(np.abs(steps).sum(axis=0) <= 1)
        assert np.all(steps >= 0) if kinks_high else np.all(steps <= 0)


def test_cli_boundary_over_a_salt_parameter(tmp_path, capsys):
    out = tmp_path / "o.nc"
    # (sigma0 is swept by --over, so --salt does not give it: giving both is refused)
    status, _, err = run(capsys, "boundary", "--D", "0.3,0.6", "--c", 0.01, "--along", "eta",
                         "--salt", "K=10", "--salt", "gamma_max=1e-6",
                         "--over", "sigma0=0.009,0.01,0.011", "--eta-range", "0,1", "-o", out,
                         "--plot", tmp_path / "o.png")
    assert status == 0, err
    from kinkmap.boundary import open_boundary
    b = open_boundary(out)
    ref = kinkmap.boundary([0.3, 0.6], along="eta", c=0.01, eta_range=(0.0, 1.0),
                           salt=SaltModel(sigma0=0.01, K=10.0, gamma_max=1e-6),
                           sigma0=[0.009, 0.01, 0.011])
    np.testing.assert_array_equal(b.eta_critical.values, ref.eta_critical.values)
    assert b.eta_critical.dims == ("sigma0", "D")
    assert (tmp_path / "o.png").read_bytes()[:8] == PNG
    status, _, err = run(capsys, "boundary", "--D", "0.5", "--over", "c=0,0.01")
    assert status == 2 and "write it with -o FILE.nc" in err
    status, _, err = run(capsys, "boundary", "--D", "0.5", "--over", "cc=0,0.01", "-o",
                         tmp_path / "cc.nc")       # (o.nc is another boundary's: refused)
    assert status == 2 and "unknown parameter 'cc' (did you mean 'c'?)" in err


def test_toml_negative_sigma():
    kw = sweep_kwargs({"D": [0.3], "eta": [0.0, 1.0], "negative_sigma": "error",
                       "salt": {"sigma0": 0.01}})
    with pytest.raises(ValueError, match="sigma < 0 at eta = 1.0 mol/L"):
        kinkmap.sweep(**kw)
    with pytest.raises(ValueError, match="negative_sigma must be a string"):
        sweep_kwargs({"D": [0.3], "eta": [0.0], "negative_sigma": True})


# -- orbit / trajectory take a concentration, boundary takes a physical scene ---------------

def test_orbit_and_trajectory_take_eta_with_a_salt_law():
    sea = kinkmap.SeawaterSalt()
    sigma1 = float(sea.sigma1(0.3))
    by_eta = kinkmap.orbit(0.5, eta=0.3, salt=sea, c=-1.15)
    by_sigma1 = kinkmap.orbit(0.5, sigma1, c=-1.15)
    assert repr(by_eta) == repr(by_sigma1)       # every field, NaNs included
    a = kinkmap.trajectory(0.5, eta=0.3, salt=sea, c=-1.15, num=51)
    b = kinkmap.trajectory(0.5, sigma1, c=-1.15, num=51)
    assert a.kappa.values.tobytes() == b.kappa.values.tobytes()
    assert a.attrs["sigma1"] == sigma1


@pytest.mark.parametrize("kwargs, match", [
    (dict(), "give sigma1 .* or eta"),
    (dict(sigma1=0.1, eta=0.1, salt=kinkmap.SaltModel()), "exactly one of them"),
    (dict(eta=0.1), "eta needs a salt model"),
    (dict(eta=0.1, salt="seawater"), "eta needs a salt model"),
    (dict(sigma1=0.1, salt=kinkmap.SaltModel()), "salt is used only with eta"),
    (dict(eta=[0.1, 0.2], salt=kinkmap.SaltModel()), "eta must be one number"),
    (dict(eta=3.0, salt=kinkmap.SeawaterSalt()), "outside the seawater salt model's range"),
    (dict(eta=2.0, salt=SharqawySeawaterSalt()),
     "outside the seawater_sharqawy2010 salt model's range"),
])
def test_orbit_refuses_a_muddled_concentration(kwargs, match):
    with pytest.raises(ValueError, match=match):
        kinkmap.orbit(0.5, **kwargs)


def test_boundary_in_a_physical_scene():
    ps = kinkmap.PhysicalScene(radius="1 nm", length_unit="0.5 nm", persistence_length="50 nm")
    plain = kinkmap.boundary([0.5, 1.0], c=-1.0, r=ps.r)
    phys = kinkmap.boundary([0.5, 1.0], c=-1.0, physical=ps)
    assert ps.r == pytest.approx(2.0)
    np.testing.assert_array_equal(phys.sigma1_critical.values, plain.sigma1_critical.values)
    assert phys.attrs["physical_r"] == ps.r and phys.attrs["r"] == ps.r
    # along eta without a salt: the scene's mechanics; a salt of other mechanics is refused
    eta = kinkmap.boundary([0.5], along="eta", c=-1.0, physical=ps, eta_range=(0.0, 1.0))
    assert eta.attrs["salt_length_unit"] == ps.length_unit
    with pytest.raises(ValueError, match="differs from the physical scene"):
        kinkmap.boundary([0.5], along="eta", physical=ps, salt=kinkmap.SaltModel())
    with pytest.raises(ValueError, match="disagrees with the physical scene's"):
        kinkmap.boundary([0.5], physical=ps, r=1.0)
    with pytest.raises(ValueError, match="physical must be a kinkmap.units.PhysicalScene"):
        kinkmap.boundary([0.5], physical={"radius": 1e-9})
