"""Tests for the kinkmap command line: every command, exit codes, files, messages.

Most tests call ``kinkmap.cli.main([...])`` in-process (fast); a few run
``python -m kinkmap`` in a subprocess to check the real entry point. Grids are tiny
(``--scale`` for the scene commands).
"""

import argparse
import csv
import io
import os
import subprocess
import sys
import textwrap
import types

import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap.cli import ProgressBar, main
from kinkmap.cli import info as info_command
from kinkmap.config import SWEEP_KEYS
from kinkmap.sweep import SweepPlan

PNG = b"\x89PNG\r\n\x1a\n"
SMALL = """\
D = { start = 0.05, stop = 0.95, num = 12 }
sigma1 = { start = 1e-4, stop = 1.0, num = 9, spacing = "log" }
c = 0.01
method = ["exact", "ebm"]
"""


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


@pytest.fixture
def small_map(tmp_path, config):
    out = tmp_path / "small.nc"
    assert main(["sweep", str(config), "-o", str(out), "-q"]) == 0
    return out


def run(capsys, *argv):
    """main(argv) -> (status, stdout, stderr)."""
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def assert_usage_error(status, err, *fragments):
    """Exit 2, one line 'kinkmap: error: ...' on stderr, no traceback."""
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("kinkmap: error: ")
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])


# -- run and reproduce ------------------------------------------------------------------

RUN_FILES = {"sigma1_D.nc", "eta_D.nc", "phase_sigma1_D.png", "phase_eta_D.png",
             "ebm_error_sigma1_D.png", "ebm_error_eta_D.png", "s_kink_sigma1_D.png",
             "s_kink_eta_D.png"}


def test_run_writes_maps_and_figures(tmp_path, capsys):
    out = tmp_path / "results"
    status, stdout, _ = run(capsys, "run", "--out", out, "--scale", 0.04)
    assert status == 0
    assert {p.name for p in out.iterdir()} == RUN_FILES
    for name in RUN_FILES:
        assert f"wrote {out / name}" in stdout
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == PNG
    a = kinkmap.open_map(out / "sigma1_D.nc")
    b = kinkmap.open_map(out / "eta_D.nc")
    assert a.sizes == {"sigma1": 12, "D": 12} and b.sizes == {"eta": 12, "D": 12}
    assert float(a.c) == 0.01 and a.attrs["methods"] == "exact ebm"
    assert b.attrs["salt_gamma_max"] == 2.9e-6 and b.attrs["salt_length_unit"] == 5.5e-10
    np.testing.assert_allclose(a.sigma1.values, np.geomspace(1e-5, 1, 12))


def test_reproduce_adds_seed_figures(tmp_path, capsys):
    out = tmp_path / "r"
    status, stdout, _ = run(capsys, "reproduce", "--out", out, "--scale", 0.02, "--m", 0.3,
                            "-q")
    assert status == 0 and stdout == ""
    names = {p.name for p in out.iterdir()}
    assert names >= RUN_FILES | {"figure1_seed.png", "figure2_seed.png",
                                 "omega_sigma1_D.png", "r_kappa_max_sigma1_D.png"}
    assert not any("bench" in n for n in names)


def test_run_with_a_scene_file_and_errors(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text('[maps.mine]\nD = [0.2, 0.5, 0.8]\nsigma1 = [1e-3, 1e-1]\n')
    status, _, _ = run(capsys, "run", "--scene", scene, "--out", tmp_path / "o", "-q")
    assert status == 0
    assert {p.name for p in (tmp_path / "o").iterdir()} == {"mine.nc", "phase_mine.png",
                                                           "s_kink_mine.png"}
    scene.write_text('[maps.mine]\nD = [0.2]\nsigma1 = 0.1\nsigmaa = 1\n')
    status, _, err = run(capsys, "run", "--scene", scene, "--out", tmp_path / "o")
    assert_usage_error(status, err, "unknown key 'sigmaa'", "did you mean 'sigma1'")
    status, _, err = run(capsys, "run", "--scene", tmp_path / "none.toml")
    assert_usage_error(status, err, "none.toml")
    status, _, err = run(capsys, "run", "--scale", -1, "--out", tmp_path / "o")
    assert_usage_error(status, err, "scale")
    (tmp_path / "file").write_text("x")
    status, _, err = run(capsys, "run", "--out", tmp_path / "file")
    assert_usage_error(status, err, "not a directory")


# -- sweep ------------------------------------------------------------------------------

def test_sweep_writes_the_map(tmp_path, capsys, config):
    out = tmp_path / "sub" / "m.nc"               # the directory is created
    status, stdout, err = run(capsys, "sweep", config, "-o", out)
    assert status == 0
    ds = kinkmap.open_map(out)
    ref = kinkmap.sweep(D=np.linspace(0.05, 0.95, 12), sigma1=np.geomspace(1e-4, 1, 9),
                        c=0.01, method=["exact", "ebm"])
    np.testing.assert_array_equal(ds.regime_exact.values, ref.regime_exact.values)
    assert f"wrote {out}" in stdout and "kink at" in stdout
    assert "\r" not in err                         # no progress bar off a terminal


def test_sweep_default_output_quiet_scale_and_plot(tmp_path, capsys, config, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, stdout, _ = run(capsys, "sweep", config, "-q", "--scale", 0.5, "--plot", "p.png")
    assert status == 0 and stdout == ""
    ds = kinkmap.open_map(tmp_path / "small.nc")   # CONFIG's name with .nc, in cwd
    assert ds.sizes == {"sigma1": 4, "D": 6}
    assert (tmp_path / "p.png").read_bytes()[:8] == PNG


def test_sweep_adds_regime_to_outputs(tmp_path, capsys):
    cfg = tmp_path / "o.toml"
    cfg.write_text('D = [0.2, 0.5]\nsigma1 = 0.01\noutputs = ["omega"]\n')
    status, _, err = run(capsys, "sweep", cfg, "-o", tmp_path / "o.nc")
    assert status == 0 and "added 'regime'" in err
    assert set(kinkmap.open_map(tmp_path / "o.nc").data_vars) == {"regime", "omega"}


def test_sweep_example_is_a_working_config(tmp_path, capsys):
    status, stdout, _ = run(capsys, "sweep", "--example")
    assert status == 0 and "kinkmap sweep" in stdout
    path = tmp_path / "ex.toml"
    path.write_text(stdout)
    status, _, _ = run(capsys, "sweep", path, "-o", tmp_path / "ex.nc", "--scale", 0.05, "-q")
    assert status == 0
    assert set(kinkmap.open_map(tmp_path / "ex.nc").dims) == {"sigma1", "D"}


@pytest.mark.parametrize("text, fragments", [
    ("D = [0.1, 0.2\n", ["bad.toml", "not valid TOML"]),
    ("D = [0.1]\nsigma = 0.1\n", ["unknown key 'sigma'", "did you mean 'sigma1'"]),
    ("D = {start = 0.1, stop = 0.9, nmu = 3}\nsigma1 = 0.1\n",
     ["unknown key 'nmu'", "did you mean 'num'"]),
    ("D = [0.1]\nsigma1 = 0.1\nr = -1.0\n", ["bad.toml", "r must be > 0"]),
    ("D = [0.1]\nsigma1 = 0.1\nmethod = \"exakt\"\n", ["unknown method 'exakt'",
                                                      "did you mean 'exact'"]),
    ("D = [0.1]\nsigma1 = 0.1\neta = 0.1\n", ["either sigma1 or eta"]),
    ("D = [0.1]\neta = 0.1\n[salt]\nK = -1.0\n", ["K must be >= 0"]),
])
def test_sweep_bad_config(tmp_path, capsys, text, fragments):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    status, _, err = run(capsys, "sweep", path, "-o", tmp_path / "out.nc")
    assert_usage_error(status, err, *fragments)
    assert not (tmp_path / "out.nc").exists()


def test_sweep_missing_config(tmp_path, capsys):
    status, _, err = run(capsys, "sweep", tmp_path / "nope.toml", "-o", tmp_path / "o.nc")
    assert_usage_error(status, err, "nope.toml", "No such file")
    status, _, err = run(capsys, "sweep")
    assert_usage_error(status, err, "give a config file", "--example")


def test_sweep_goes_through_checkpoint_when_available(tmp_path, capsys, config, monkeypatch):
    calls = []

    class CheckpointError(ValueError):
        pass

    from kinkmap.checkpoint import sweep_to_file as real     # before the module is replaced

    def sweep_to_file(plan, path, *, chunk_points=None, progress=None, quiet=False,
                      fresh=False, overwrite=False, chunks=None):
        calls.append((plan, path, chunk_points, quiet, fresh))
        progress(0, 10, "starting")
        if plan.values["c"] == 0.02:
            raise CheckpointError("checkpoint belongs to another config")
        real(plan, path, chunks=chunks, quiet=True)
        progress(10, 10, "wrote")

    fake = types.ModuleType("kinkmap.checkpoint")
    fake.sweep_to_file, fake.CheckpointError = sweep_to_file, CheckpointError
    monkeypatch.setitem(sys.modules, "kinkmap.checkpoint", fake)
    out = tmp_path / "m.nc"
    status, _, _ = run(capsys, "sweep", config, "-o", out, "--chunk-points", 7, "-q", "--fresh")
    assert status == 0 and kinkmap.open_map(out).sizes == {"sigma1": 9, "D": 12}
    plan, path, chunk_points, quiet, fresh = calls[0]     # the estimate's plan, not made again
    assert isinstance(plan, SweepPlan)
    assert plan.values["c"] == 0.01 and [m.name for m in plan.methods] == ["exact", "ebm"]
    assert path == out and chunk_points == 7 and quiet is True and fresh is True
    config.write_text(SMALL.replace("c = 0.01", "c = 0.02"))
    status, _, err = run(capsys, "sweep", config, "-o", out)   # another config's map there
    assert_usage_error(status, err, f"-o {out}: a kinkmap map", "--force")
    assert len(calls) == 1                          # refused before sweep_to_file
    status, _, err = run(capsys, "sweep", config, "-o", out, "--force")
    assert_usage_error(status, err, "checkpoint belongs to another config")
    assert str(config) not in err                  # a checkpoint error, not the config's


def test_sweep_fallback_without_checkpoint(tmp_path, capsys, config, monkeypatch):
    monkeypatch.setitem(sys.modules, "kinkmap.checkpoint", None)   # import fails
    out = tmp_path / "m.nc"
    status, _, err = run(capsys, "sweep", config, "-o", out, "--chunk-points", 5)
    assert status == 0 and "--chunk-points" in err
    assert kinkmap.open_map(out).sizes == {"sigma1": 9, "D": 12}


def test_sweep_interrupted(tmp_path, capsys, config, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt("stopped after 2 of 5 chunks; run again to resume")

    monkeypatch.setattr(sys.modules["kinkmap.sweep"], "sweep", interrupted)
    monkeypatch.setitem(sys.modules, "kinkmap.checkpoint", None)
    status, _, err = run(capsys, "sweep", config, "-o", tmp_path / "m.nc")
    assert status == 130
    assert err.strip() == "kinkmap: interrupted: stopped after 2 of 5 chunks; run again to resume"
    with pytest.raises(KeyboardInterrupt):
        main(["sweep", str(config), "-o", str(tmp_path / "m.nc"), "--debug"])


# -- progress bar -----------------------------------------------------------------------

class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal():
    stream = FakeTTY()
    bar = ProgressBar(stream=stream, methods=["exact", "ebm"], interval=0.0)
    bar(0, 100, "exact")
    bar(50, 100, "exact")
    bar(100, 100, "ebm")
    bar.close()
    text = stream.getvalue()
    assert text.count("\r") == 3 and text.endswith("\n") and "\n" not in text[:-1]
    assert " 50.0%" in text and "100.0%" in text and "ebm (2/2)" in text


def test_progress_bar_off_and_throttled():
    quiet = FakeTTY()
    bar = ProgressBar(stream=quiet, enabled=False)
    bar(1, 2)
    bar.close()
    assert quiet.getvalue() == ""
    pipe = io.StringIO()                            # not a terminal: off by default
    bar = ProgressBar(stream=pipe)
    bar(1, 2, "x")
    bar.close()
    assert pipe.getvalue() == ""
    slow = FakeTTY()
    bar = ProgressBar(stream=slow, interval=3600.0)
    for i in range(100):
        bar(i, 100, "exact")
    bar.close()                                     # the last state is drawn at close
    assert slow.getvalue().count("\r") == 2 and " 99.0%" in slow.getvalue()


# -- plot -------------------------------------------------------------------------------

def test_plot_phase_diagram_and_variables(tmp_path, capsys, small_map):
    status, stdout, _ = run(capsys, "plot", small_map, "-o", tmp_path / "f.png")
    assert status == 0 and "regime_exact" in stdout
    assert (tmp_path / "f.png").read_bytes()[:8] == PNG
    for var in ("s_kink", "ebm_error", "omega_ebm", "kink_exact", "ebm_status",
                "r_kappa_max"):
        status, _, _ = run(capsys, "plot", small_map, "--var", var, "-q")
        assert status == 0
        assert (tmp_path / f"small_{var}.png").read_bytes()[:8] == PNG   # default name
    status, _, _ = run(capsys, "plot", small_map, "--x", "sigma1", "--y", "D", "--log",
                       "--title", "T", "--dpi", 50, "--no-boundary", "-o", tmp_path / "g.svg")
    assert status == 0 and (tmp_path / "g.svg").exists()


def test_plot_selects_extra_dimensions(tmp_path, capsys):
    cfg = tmp_path / "three.toml"
    cfg.write_text("D = [0.2, 0.5, 0.8]\nsigma1 = [1e-3, 1e-2]\nc = [0.0, 0.01, 0.05]\n")
    assert main(["sweep", str(cfg), "-o", str(tmp_path / "t.nc"), "-q"]) == 0
    status, _, err = run(capsys, "plot", tmp_path / "t.nc", "-o", tmp_path / "a.png")
    assert status == 0 and "showing c = 0 (the first of 3 values)" in err
    status, _, err = run(capsys, "plot", tmp_path / "t.nc", "--sel", "c=0.05",
                         "-o", tmp_path / "b.png")
    assert status == 0 and err == ""
    status, _, _ = run(capsys, "plot", tmp_path / "t.nc", "--x", "D", "--y", "c",
                       "-o", tmp_path / "c.png", "-q")
    assert status == 0


@pytest.mark.parametrize("args, fragments", [
    (["--var", "omegaa"], ["no variable 'omegaa'", "did you mean"]),
    (["--x", "eta"], ["'eta' is not a dimension"]),
    (["--sel", "c=0.1"], ["'c' is not a dimension"]),
    (["--sel", "D=abc"], ["'abc' is not a number"]),
    (["--sel", "nonsense"], ["expected KEY=VALUE"]),
    (["-o", "f.jpgg"], ["unknown format '.jpgg'"]),
    (["--log", "--linear"], ["not allowed with"]),
])
def test_plot_errors(tmp_path, capsys, small_map, args, fragments):
    status, _, err = run(capsys, "plot", small_map, *args)
    assert_usage_error(status, err, *fragments)


def test_plot_and_info_refuse_missing_and_foreign_files(tmp_path, capsys, config):
    for cmd in ("plot", "info"):
        status, _, err = run(capsys, cmd, tmp_path / "none.nc")
        assert_usage_error(status, err, "none.nc", "does not exist")
        status, _, err = run(capsys, cmd, config)
        assert_usage_error(status, err, "not a netCDF/HDF5 file")


# -- info -------------------------------------------------------------------------------

def test_info_says_what_the_map_holds(capsys, small_map):
    status, out, _ = run(capsys, "info", small_map)
    assert status == 0
    ds = kinkmap.open_map(small_map)
    assert "sigma1 9 x D 12, 108 points" in out
    assert "0.05 .. 0.95" in out and "0.0001 .. 1" in out
    assert "log" in out and "linear" in out
    assert "parameters: c = 0.01, J = 0, r = 1" in out
    assert "methods: exact, ebm" in out and "rtol = 1e-12" in out
    counts = np.bincount(ds.regime_exact.values.ravel(), minlength=6)
    assert f"oscillation {counts[0]:,}" in out and f"kink {counts[1]:,}" in out
    assert "regime_ebm:" in out and "ebm_status_ebm:" in out
    assert "omega_exact" in out and "1/l" in out and "history:" in out


def test_info_salt_model(tmp_path, capsys):
    cfg = tmp_path / "e.toml"
    cfg.write_text("D = [0.2, 0.5]\neta = [1e-3, 1e-1]\n[salt]\ngamma_max = 2.9e-6\n")
    assert main(["sweep", str(cfg), "-o", str(tmp_path / "e.nc"), "-q"]) == 0
    status, out, _ = run(capsys, "info", tmp_path / "e.nc")
    assert status == 0
    assert "salt model (Eq. 12, illustrative parameters)" in out and "gamma_max = 2.9e-06" in out
    assert "eta (mol/L)" in out


def test_describe_map_returns_lines_and_prints_nothing(capsys, small_map):
    from kinkmap.describe import describe_map

    capsys.readouterr()
    lines = describe_map(kinkmap.open_map(small_map), "m.nc")
    assert capsys.readouterr() == ("", "")
    assert all(isinstance(line, str) and "\n" not in line for line in lines)
    assert lines[0].startswith("m.nc: kinkmap map")


def test_info_json_is_what_the_map_holds(capsys, small_map):
    import json

    status, out, err = run(capsys, "info", small_map, "--json")
    assert status == 0 and err == ""
    got = json.loads(out)                       # one JSON object, nothing else on stdout
    ds = kinkmap.open_map(small_map)
    assert got["kind"] == "map" and got["file"] == str(small_map)
    assert [d["name"] for d in got["dimensions"]] == list(ds.dims)
    for d in got["dimensions"]:
        v = ds[d["name"]].values
        assert d["size"] == v.size and d["min"] == v.min() and d["max"] == v.max()
    assert {d["name"]: d["spacing"] for d in got["dimensions"]} == {"sigma1": "log",
                                                                      "D": "linear"}
    assert got["parameters"] == {"c": 0.01, "J": 0.0, "r": 1.0}
    assert got["methods"] == ["exact", "ebm"]
    assert got["options"]["exact_rtol"] == 1e-12
    counts = np.bincount(ds.regime_exact.values.ravel(), minlength=6)
    meanings = ds.regime_exact.attrs["flag_meanings"].split()
    assert got["flags"]["regime_exact"] == dict(zip(meanings, counts.tolist()))
    assert sum(got["flags"]["regime_exact"].values()) == 12 * 9
    omega = ds.omega_exact.values
    entry = got["variables"]["omega_exact"]
    assert entry["min"] == np.nanmin(omega) and entry["max"] == np.nanmax(omega)
    assert entry["missing"] == int(np.isnan(omega).sum()) and entry["units"] == "1/l"
    assert got["variables"]["kink_exact"]["true"] == int(ds.kink_exact.values.sum())
    assert got["history"] == ds.attrs["history"]
    assert "NaN" not in out                     # JSON has no NaN: null instead


def test_info_json_of_a_boundary(tmp_path, capsys):
    import json

    from kinkmap.boundary import open_boundary

    path = tmp_path / "b.nc"
    assert main(["boundary", "--D", "0.1,0.5,0.9", "--c", "0.01", "-o", str(path), "-q"]) == 0
    status, out, _ = run(capsys, "info", path, "--json")
    assert status == 0
    got = json.loads(out)
    bnd = open_boundary(path)
    assert got["kind"] == "boundary" and got["along"] == "sigma1"
    assert got["dimensions"][0]["name"] == "D" and got["dimensions"][0]["size"] == 3
    assert got["parameters"]["c"] == 0.01
    crit = bnd.sigma1_critical.values
    entry = got["variables"]["sigma1_critical"]
    assert entry["min"] == np.nanmin(crit) and entry["max"] == np.nanmax(crit)
    meanings = bnd.reason.attrs["flag_meanings"].split()
    codes = bnd.reason.values.ravel()
    assert got["flags"]["reason"] == {m: int((codes == i).sum()) for i, m in enumerate(meanings)}


def test_info_has_no_force(capsys, small_map):
    status, out, _ = run(capsys, "info", "--help")
    assert status == 0 and "--force" not in out and "--json" in out
    status, _, err = run(capsys, "info", small_map, "--force")
    assert_usage_error(status, err, "--force", "writes no file", "kinkmap info --help")
    status, out, _ = run(capsys, "sweep", "--help")       # the writing commands keep it
    assert status == 0 and "--force" in out


# -- orbit ------------------------------------------------------------------------------

def test_orbit_prints_each_method(tmp_path, capsys):
    status, out, _ = run(capsys, "orbit", "--D", 0.8, "--sigma1", 1e-5, "--c", 0.01,
                         "--method", "all", "--plot", tmp_path / "o.png")
    assert status == 0
    ref = {m: kinkmap.orbit(0.8, 1e-5, c=0.01, method=m) for m in ("exact", "rk4", "ebm")}
    lines = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    for m, res in ref.items():
        assert lines[m][1] == "oscillation"
        assert float(lines[m][2]) == pytest.approx(res.omega, rel=1e-9)
    assert "ebm_status valid" in out
    assert (tmp_path / "o.png").read_bytes()[:8] == PNG


def test_orbit_options_salt_and_kink(tmp_path, capsys):
    status, out, _ = run(capsys, "orbit", "--D", 0.9, "--eta", 1e-3, "--salt",
                         "gamma_max=2.9e-6", "--salt", "length_unit=5.5e-10", "--c", 0.01,
                         "--plot", tmp_path / "k.png", "--m", 0.4)
    assert status == 0
    sigma1 = kinkmap.SaltModel(gamma_max=2.9e-6, length_unit=5.5e-10).sigma1(1e-3)
    assert f"sigma1 = {sigma1:.8g}" in out and " kink " in out
    status, out, _ = run(capsys, "orbit", "--D", 0.5, "--sigma1", 0.01, "--method", "rk4",
                         "--h", 0.01, "--s-max", 100)
    assert status == 0 and "rk4" in out


@pytest.mark.parametrize("args, fragments", [
    (["--D", 2, "--sigma1", 0.1], ["D must satisfy 0 < |D| < 1/r"]),
    (["--D", 0.5, "--sigma1", 0.1, "--r", -1], ["r must be > 0"]),
    (["--D", 0.5, "--sigma1", 0.1, "--J", -1], ["J must be"]),
    (["--D", "x", "--sigma1", 0.1], ["argument --D", "'x' is not a number"]),
    (["--D", 0.5], ["one of the arguments --sigma1 --eta is required"]),
    (["--D", 0.5, "--sigma1", 0.1, "--method", "rk5"], ["unknown method 'rk5'",
                                                        "did you mean 'rk4'"]),
    (["--D", 0.5, "--sigma1", 0.1, "--rtol", 1e-8, "--method", "ebm"],
     ["--rtol is an option of methods 'exact', 'rk4'"]),
    (["--D", 0.5, "--sigma1", 0.1, "--method", "rk4", "--h", 100],
     ["rk4 option h must lie in"]),
    (["--D", 0.5, "--eta", 0.1, "--salt", "gama_max=1e-6"],
     ["unknown key 'gama_max'", "did you mean 'gamma_max'"]),
    (["--D", 0.5, "--eta", 0.1, "--salt", "K=x"], ["'x' is not a number"]),
    (["--D", 0.5, "--sigma1", 0.1, "--salt", "K=1"], ["--salt needs --eta"]),
])
def test_orbit_errors(capsys, args, fragments):
    status, _, err = run(capsys, "orbit", *args)
    assert_usage_error(status, err, *fragments)


def test_orbit_flags_are_the_registrys_options(capsys):
    status, out, _ = run(capsys, "orbit", "--help")
    assert status == 0
    text = " ".join(out.split())
    for method in kinkmap.METHODS.values():
        for option in method.options.values():
            assert option.flag in out and f"{method.name}: {option.help}" in text
            if option.choices is not None:
                assert "{" + ",".join(option.choices) + "}" in out
    # a flag reaches the method that declares it: rk4 at h = 1 differs from its default
    status, out, _ = run(capsys, "orbit", "--D", 0.8, "--sigma1", 1e-5, "--c", 0.01,
                         "--method", "rk4", "--h", 1.0)
    coarse = kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", h=1.0)
    assert coarse.omega != kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4").omega
    row = next(line.split() for line in out.splitlines() if line.startswith("rk4"))
    assert float(row[2]) == pytest.approx(coarse.omega, rel=1e-9)


# -- boundary ---------------------------------------------------------------------------

def test_boundary_table_csv_netcdf(tmp_path, capsys):
    D = np.linspace(0.1, 0.9, 5)
    ref = kinkmap.boundary(D, c=0.01)
    status, out, _ = run(capsys, "boundary", "--D", "0.1:0.9:5", "--c", 0.01)
    assert status == 0
    lines = out.strip().splitlines()
    assert "kink iff sigma1 > sigma1_critical" in lines[0]
    assert lines[1].split() == ["D", "sigma1_critical", "sigma1_critical_ebm", "reason",
                                "reason_ebm"]
    assert len(lines) == 2 + 5
    assert float(lines[2].split()[1]) == pytest.approx(ref.sigma1_critical.values[0],
                                                       rel=1e-9)
    status, _, _ = run(capsys, "boundary", "--D", "0.1:0.9:5", "--c", 0.01, "-o",
                       tmp_path / "b.csv", "--plot", tmp_path / "b.png", "-q")
    assert status == 0 and (tmp_path / "b.png").read_bytes()[:8] == PNG
    with open(tmp_path / "b.csv") as fh:
        rows = list(csv.DictReader(fh))
    np.testing.assert_array_equal([float(r["sigma1_critical"]) for r in rows],
                                  ref.sigma1_critical.values)
    assert {r["reason"] for r in rows} == {"found"}
    status, _, _ = run(capsys, "boundary", "--D", "0.1,0.5", "--along", "eta", "--salt",
                       "gamma_max=2.9e-6", "--salt", "length_unit=5.5e-10", "--c", 0.01,
                       "-o", tmp_path / "b.nc")
    assert status == 0
    with xr.open_dataset(tmp_path / "b.nc") as ds:
        assert ds.attrs["along"] == "eta" and ds.sizes["D"] == 2
        assert np.all(np.isfinite(ds.eta_critical.values))


def test_boundary_single_D(capsys):
    status, out, _ = run(capsys, "boundary", "--D", 0.5)
    assert status == 0 and len(out.strip().splitlines()) == 3


@pytest.mark.parametrize("args, fragments", [
    (["--D", "0.1:0.9"], ["--D", "start:stop:num"]),
    (["--D", "0.5", "-o", "b.txt"], ["give a .nc (netCDF) or .csv"]),
    (["--D", "0.5", "--r", 0], ["r must be > 0"]),
    (["--D", "0.5", "--sigma1-range", "1"], ["expected LOW,HIGH"]),
    (["--D", "0.5", "--sigma1-range", "1,0"], ["low < high"]),
    (["--D", "0.5", "--salt", "K=1"], ["--salt needs --along eta"]),
    (["--along", "salt"], ["invalid choice: 'salt'"]),
])
def test_boundary_errors(tmp_path, capsys, monkeypatch, args, fragments):
    monkeypatch.chdir(tmp_path)
    status, _, err = run(capsys, "boundary", *args)
    assert_usage_error(status, err, *fragments)


# -- entry point ------------------------------------------------------------------------

def test_no_command_unknown_command_version_help(capsys):
    status, _, err = run(capsys)
    assert_usage_error(status, err, "choose a command", "kinkmap run")
    status, _, err = run(capsys, "frobnicate")
    assert_usage_error(status, err, "invalid choice: 'frobnicate'")
    status, out, _ = run(capsys, "--version")
    assert status == 0 and out.strip() == f"kinkmap {kinkmap.__version__}"
    for cmd in ("run", "reproduce", "sweep", "plot", "info", "orbit", "boundary", "convert"):
        status, out, _ = run(capsys, cmd, "--help")
        assert status == 0 and f"usage: kinkmap {cmd}" in out


def test_misspelt_command_or_choice_did_you_mean(capsys):
    status, _, err = run(capsys, "swep", "x.toml")
    assert_usage_error(status, err, "unknown command 'swep' (did you mean 'sweep'?)",
                       "run, reproduce, sweep, plot, info, orbit, boundary, convert")
    status, _, err = run(capsys, "inof", "m.nc")
    assert_usage_error(status, err, "(did you mean 'info'?)")
    status, _, err = run(capsys, "frobnicate")           # nothing close: no guess
    assert_usage_error(status, err, "unknown command 'frobnicate'")
    assert "did you mean" not in err
    status, _, err = run(capsys, "boundary", "--along", "sigm")
    assert_usage_error(status, err, "invalid choice: 'sigm'", "(did you mean 'sigma1'?)")


def _help_examples():
    """{command: [example lines of its --help epilog]}."""
    from kinkmap.cli import COMMANDS, build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {name: [line.strip() for line in (sub.choices[name].epilog or "").splitlines()
                   if line.strip().startswith("kinkmap ")] for name in COMMANDS}


def test_every_help_has_examples_that_run(tmp_path, capsys, monkeypatch):
    import shlex

    from kinkmap.cli import build_parser

    examples = _help_examples()
    assert all(1 <= len(lines) <= 3 for lines in examples.values()), examples
    monkeypatch.chdir(tmp_path)
    for name in ("sweep", "info", "plot", "convert", "orbit", "boundary", "run", "reproduce"):
        for line in examples[name]:
            argv = shlex.split(line, comments=True)[1:]
            target = None
            if ">" in argv:
                argv, target = argv[:argv.index(">")], argv[argv.index(">") + 1]
            if name in ("run", "reproduce"):   # whole scenes (30 s and more): parsed only
                assert build_parser().parse_args(argv).command == name, line
                continue
            status, out, err = run(capsys, *argv)
            assert status == 0, (line, err)
            if target:
                (tmp_path / target).write_text(out)
    assert (tmp_path / "my.png").read_bytes()[:8] == PNG
    assert (tmp_path / "copy.nc").exists() and (tmp_path / "b.nc").exists()


def test_debug_reraises(tmp_path):
    with pytest.raises(FileNotFoundError):
        main(["info", str(tmp_path / "none.nc"), "--debug"])
    with pytest.raises(FileNotFoundError):
        main(["--debug", "info", str(tmp_path / "none.nc")])


def test_keyboard_interrupt_exits_130(capsys, monkeypatch):
    def boom(args, ui):
        raise KeyboardInterrupt

    monkeypatch.setattr(info_command, "execute", boom)
    status, _, err = run(capsys, "info", "x.nc")
    assert status == 130 and err.strip() == "kinkmap: interrupted"


def test_warnings_are_one_line(capsys, monkeypatch):
    import warnings

    def warn(args, ui):
        warnings.warn("a stale lock\nwas removed", UserWarning)

    monkeypatch.setattr(info_command, "execute", warn)
    status, _, err = run(capsys, "info", "x.nc")
    assert status == 0 and err == "kinkmap: warning: a stale lock was removed\n"


def _python_m(*args, cwd):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "kinkmap", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


def test_python_m_kinkmap_end_to_end(tmp_path, config):
    res = _python_m("sweep", config, "-o", "m.nc", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "\r" not in res.stderr
    res = _python_m("info", "m.nc", cwd=tmp_path)
    assert res.returncode == 0 and "regime_exact:" in res.stdout
    res = _python_m("plot", "m.nc", "-o", "m.png", cwd=tmp_path)
    assert res.returncode == 0 and (tmp_path / "m.png").read_bytes()[:8] == PNG


def test_python_m_kinkmap_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(textwrap.dedent("""\
        D = [0.5]
        sigma1 = 0.01
        methd = "exact"
        """))
    res = _python_m("sweep", bad, cwd=tmp_path)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.strip().splitlines() == [
        f"kinkmap: error: {bad}: unknown key 'methd' (did you mean 'method'?); valid keys: "
        + ", ".join(SWEEP_KEYS)]
    res = _python_m("info", "missing.nc", cwd=tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.startswith("kinkmap: error: ")
