"""A salt law written outside kinkmap works everywhere kinkmap takes a law.

The law is the example of docs/salt.md ("A salt law of your own"), defined here, in
this test module, from the document's own text: one class against the public contract
(``kinkmap.salt.SaltLaw``, ``kinkmap.salt.parameter``), no kinkmap file touched. It must
sweep with its parameters as axes, build from a TOML ``[salt]`` table and from
``--salt`` pairs, survive ``save_map`` / ``open_map``, be named by ``kinkmap info`` and
the figures' titles, and reach the command line through an entry point. The law is
defined per test module (a fixture) and forgotten after it, so that the other modules
see kinkmap's own laws only.
"""

from __future__ import annotations

import doctest
import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap import parameters
from kinkmap.boundary import open_boundary
from kinkmap.cli import main
from kinkmap.cli.options import salt_from_pairs
from kinkmap.config import load_sweep_config, salt_keys, salt_model, sweep_kwargs
from kinkmap.describe import describe_map
from kinkmap.salt import LAWS, SaltLaw, SaltModel, forget_law, make_salt, parameter
from test_docs import fenced_blocks

DOC = Path(__file__).resolve().parents[2] / "docs" / "salt.md"
SECTION = "## A salt law of your own"
PNG = b"\x89PNG\r\n\x1a\n"
# kinkmap's own dimensions, in the order that fixes every map's layout
BUILTIN_ORDER = ("r", "J", "c", "sigma0", "gamma_max", "increment", "temperature", "K",
                 "density", "molar_mass", "bending_stiffness", "persistence_length",
                 "length_unit", "sigma1", "eta", "D")


def _law_source() -> str:
    """The first Python block after the section's heading: the law class, as code."""
    text = DOC.read_text()
    heading = text[:text.index(SECTION)].count("\n") + 1
    start, block = next((start, block) for lang, start, block, _ in fenced_blocks(DOC)
                        if lang == "python" and start > heading)
    return "".join(e.source for e in doctest.DocTestParser().get_examples(block))


@pytest.fixture(scope="module")
def Law():
    """The documented law, defined in this module's name (outside the package)."""
    namespace = {"__name__": __name__}
    exec(compile(_law_source(), str(DOC), "exec", dont_inherit=True), namespace)
    yield namespace["SaturatingSalt"]
    forget_law("saturating")


@pytest.fixture
def law(Law):
    return Law(rise=3e-3, eta_scale=0.2)


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


# -- the contract ---------------------------------------------------------------------

def test_defining_the_class_registers_it_and_its_parameters(Law, law):
    assert Law.__module__ == __name__ and LAWS["saturating"] is Law
    assert isinstance(law, SaltLaw) and law.direction == 1
    rise, scale = parameters.PARAMETERS["rise"], parameters.PARAMETERS["eta_scale"]
    assert (rise.units, rise.role, rise.law) == ("N/m", "salt", "saturating")
    assert scale.long_name == "saturation concentration" and scale.bounds_text() == "> 0"
    assert (rise.toml_key, rise.cli, rise.sweepable) == ("rise", "--salt rise=VALUE", True)
    assert Law.scalar_parameters() == ("sigma0", "rise", "eta_scale", "temperature",
                                       "bending_stiffness", "persistence_length",
                                       "length_unit")
    # its parameters join the sweep's: after kinkmap's own, the layout of their maps kept
    assert tuple(parameters.DIM_ORDER) == BUILTIN_ORDER[:13] + ("rise", "eta_scale") + \
        BUILTIN_ORDER[13:]
    assert {"rise", "eta_scale"} <= set(importlib.import_module("kinkmap.sweep").SALT_PARAMETERS)
    assert law.units == ("sigma0 N/m; rise N/m; eta_scale mol/L; temperature K; "
                         "bending_stiffness J m; persistence_length m; length_unit m; "
                         "eta mol/L")


def test_the_law_is_a_law_by_its_numbers(law):
    eta = np.array([0.0, 0.1, 0.5, 2.0])
    sigma = 0.072 + 3e-3 * (1 - np.exp(-eta / 0.2))
    np.testing.assert_allclose(law.sigma(eta), sigma, rtol=1e-15)
    np.testing.assert_allclose(law.sigma1(eta), sigma * law.scale, rtol=1e-15)
    np.testing.assert_allclose(law.eta_for_sigma1(law.sigma1(eta)), eta, rtol=1e-9, atol=1e-15)
    assert math.isnan(law.eta_for_sigma1(0.0))                   # below sigma1(0)
    assert math.isnan(law.eta_for_sigma1(law.sigma1(0.0) + 1.0))  # beyond saturation
    np.testing.assert_allclose(law.dsigma_deta(0.0), 3e-3 / 0.2, rtol=1e-15)


def test_its_declared_bounds_are_checked(Law):
    with pytest.raises(ValueError, match=r"eta_scale must be > 0 \(mol/L\), got -1\.0"):
        Law(eta_scale=-1.0)
    with pytest.raises(TypeError, match="rise must be a real number"):
        Law(rise="3 mN/m")
    with pytest.raises(ValueError, match="rise"):
        Law(rise=math.nan)


def test_a_law_breaking_the_contract_is_refused():
    import dataclasses

    with pytest.raises(ValueError, match="'K' is already registered by kinkmap"):
        @dataclasses.dataclass(frozen=True)
        class Clash(SaltLaw):              # K is Eq. 12's adsorption constant already
            K: float = parameter(1.0, units="1/K", long_name="another K")
            law = "clash"
    with pytest.raises(ValueError, match="'method' is reserved"):
        @dataclasses.dataclass(frozen=True)
        class Reserved(SaltLaw):
            method: float = parameter(1.0, units="1", long_name="a method?")
            law = "reserved"

    @dataclasses.dataclass(frozen=True)
    class Undeclared(SaltLaw):
        slope: float = 1.0                 # no parameter(...): kinkmap knows no 'slope'
        temperature: float = 298.15
        bending_stiffness: float | None = None
        persistence_length: float | None = None
        length_unit: float = 1e-9
        law = "undeclared"

    try:
        with pytest.raises(TypeError, match="field 'slope' of salt law Undeclared is no "
                                            "parameter kinkmap knows: declare it"):
            Undeclared()
    finally:
        forget_law("undeclared")
    for name in ("clash", "reserved"):
        forget_law(name)
    assert "clash" not in LAWS and parameters.PARAMETERS["K"].units == "L/mol"


# -- sweeps and boundaries --------------------------------------------------------------

def test_a_sweep_takes_its_parameter_as_an_axis(law):
    eta, D = [0.0, 0.05, 0.5], [0.3, 0.6]
    ds = kinkmap.sweep(D=D, eta=eta, c=-1.15, salt=law, eta_scale=[0.1, 0.4])
    assert ds.regime.dims == ("eta_scale", "eta", "D")
    assert ds.eta_scale.attrs["units"] == "mol/L"
    assert ds.eta_scale.attrs["long_name"] == "saturation concentration"
    assert ds.attrs["salt_law"] == "saturating" and ds.attrs["salt_swept_parameters"] == "eta_scale"
    for value in (0.1, 0.4):               # each slice is the sweep of that law
        one = kinkmap.sweep(D=D, eta=eta, c=-1.15, salt=law.with_parameters(eta_scale=value))
        np.testing.assert_array_equal(ds.regime.sel(eta_scale=value).values, one.regime.values)
    assert ds.regime.sel(eta_scale=0.1).values.tolist() != ds.regime.sel(eta_scale=0.4).values.tolist()


def test_a_boundary_traces_over_its_parameter(law):
    b = kinkmap.boundary([0.3, 0.6], along="eta", c=-1.15, salt=law, rise=[2e-3, 4e-3])
    assert b.eta_critical.dims == ("rise", "D")
    eta_c = b.eta_critical.sel(D=0.3).values
    assert np.all(np.isfinite(eta_c)) and eta_c[0] > eta_c[1]   # a larger rise kinks sooner
    for rise, e in zip((2e-3, 4e-3), eta_c):
        s1 = float(b.sigma1_critical.sel(rise=rise, D=0.3))
        assert law.with_parameters(rise=rise).sigma1(float(e)) == pytest.approx(s1, rel=1e-9)


# -- configs and the command line ---------------------------------------------------------

def test_toml_salt_tables_build_it(Law, law, tmp_path):
    assert salt_model("cfg.toml", {"model": "saturating", "rise": 3e-3, "eta_scale": 0.2}) == law
    assert make_salt({"model": "saturating"}) == Law()
    assert salt_keys("saturating") == ("model", "sigma0", "rise", "eta_scale", "temperature",
                                       "bending_stiffness", "persistence_length",
                                       "length_unit")
    with pytest.raises(ValueError, match=r"unknown key 'rize' \(did you mean 'rise'\?\)"):
        salt_model("cfg.toml", {"model": "saturating", "rize": 3e-3})
    with pytest.raises(ValueError, match="salt.rise must be a number"):
        salt_model("cfg.toml", {"model": "saturating", "rise": "3e-3"})
    kw = sweep_kwargs({"D": [0.3, 0.6], "eta": [0.0, 0.5], "c": -1.15,
                       "rise": {"start": 1e-3, "stop": 3e-3, "num": 3},
                       "salt": {"model": "saturating", "eta_scale": 0.2}})
    assert kinkmap.sweep(**kw).regime.dims == ("rise", "eta", "D")
    cfg = tmp_path / "saturating.toml"
    cfg.write_text('D = [0.3, 0.6]\neta = [0.0, 0.5]\nc = -1.15\neta_scale = [0.1, 0.4]\n'
                   '[salt]\nmodel = "saturating"\nrise = 0.003\n')
    assert load_sweep_config(cfg)["salt"] == Law(rise=3e-3)


def test_the_command_line_takes_it(Law, law, tmp_path, capsys):
    assert salt_from_pairs([("model", "saturating"), ("rise", "0.003"),
                            ("eta_scale", "0.2")]) == law
    status, out, err = run(capsys, "orbit", "--D", "0.3", "--eta", "0.25", "--c", "-1.15",
                           "--salt", "model=saturating", "--salt", "rise=0.003",
                           "--salt", "eta_scale=0.2")
    assert status == 0, err
    assert ("salt model saturating, sigma0 = 0.072 N/m, rise = 0.003 N/m, "
            "eta_scale = 0.2 mol/L") in out
    cfg = tmp_path / "saturating.toml"
    cfg.write_text('D = [0.3, 0.6]\neta = [0.0, 0.5]\nc = -1.15\neta_scale = [0.1, 0.4]\n'
                   '[salt]\nmodel = "saturating"\nrise = 0.003\n')
    status, _, err = run(capsys, "sweep", cfg, "-o", tmp_path / "m.nc", "--quiet")
    assert status == 0, err
    ds = kinkmap.open_map(tmp_path / "m.nc")
    assert ds.regime.dims == ("eta_scale", "eta", "D")
    assert SaltLaw.from_attrs(ds.attrs) == Law(rise=3e-3)
    status, _, err = run(capsys, "boundary", "--along", "eta", "--D", "0.3,0.6", "--c",
                         "-1.15", "--salt", "model=saturating", "--salt", "eta_scale=0.2",
                         "--over", "rise=0.002,0.004", "-o", tmp_path / "b.nc", "--quiet")
    assert status == 0, err
    b = open_boundary(tmp_path / "b.nc")
    assert b.eta_critical.dims == ("rise", "D") and b.attrs["salt_law"] == "saturating"
    status, _, err = run(capsys, "orbit", "--D", "0.3", "--eta", "0.25",
                         "--salt", "model=saturating", "--salt", "rize=0.003")
    assert status == 2 and "unknown key 'rize' (did you mean 'rise'?)" in err


# -- files, descriptions, figures -----------------------------------------------------

def test_save_map_and_open_map_restore_it(law, tmp_path):
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.0, 0.5], c=-1.15, salt=law)
    kinkmap.save_map(ds, tmp_path / "m.nc")
    back = kinkmap.open_map(tmp_path / "m.nc")
    restored = SaltLaw.from_attrs(back.attrs)
    assert type(restored) is type(law) and restored == law
    assert back.attrs["salt_units"] == law.units and back.attrs["salt_model"] == law.description
    with pytest.raises(ValueError, match="describe a 'saturating' salt model"):
        SaltModel.from_attrs(back.attrs)


def test_info_and_titles_name_it(law, tmp_path, capsys):
    import matplotlib

    matplotlib.use("Agg")
    from kinkmap.plot import phase_diagram

    label = "saturating, sigma0 = 0.072 N/m, rise = 0.003 N/m, eta_scale = 0.2 mol/L"
    ds = kinkmap.sweep(D=np.linspace(0.2, 0.8, 4), eta=[0.0, 0.1, 0.3], c=-1.15, salt=law)
    assert any(f"salt model ({label})" in line for line in describe_map(ds))
    kinkmap.save_map(ds, tmp_path / "m.nc")
    status, out, err = run(capsys, "info", tmp_path / "m.nc")
    assert status == 0, err
    assert f"salt model ({label})" in out and "tension rises with eta: kinks above" in out
    fig = phase_diagram(ds)
    assert f"salt: {label}" in fig.axes[0].get_title()
    fig.savefig(tmp_path / "phase.png")
    assert (tmp_path / "phase.png").read_bytes()[:8] == PNG
    # a map over its own parameter: the axis is labelled from its declaration
    swept = kinkmap.sweep(D=np.linspace(0.2, 0.8, 4), eta=0.1, c=-1.15, salt=law,
                          rise=[1e-3, 2e-3, 3e-3])
    fig = phase_diagram(swept)
    assert fig.axes[0].get_ylabel() == r"saturation rise $\Delta\sigma$ (N/m)"
    fig.savefig(tmp_path / "rise.png")
    status, _, err = run(capsys, "plot", tmp_path / "m.nc", "-o", tmp_path / "cli.png")
    assert status == 0, err
    assert (tmp_path / "cli.png").read_bytes()[:8] == PNG


# -- the command line of an installed package -----------------------------------------

def test_an_entry_point_brings_a_law_to_the_command_line(tmp_path, monkeypatch, capsys):
    """A package that names its law module in the group kinkmap.salt_laws: the law is
    imported the first time its name is asked for."""
    (tmp_path / "plugin_laws.py").write_text(
        "import dataclasses\nfrom kinkmap.salt import SaltModel\n\n\n"
        "@dataclasses.dataclass(frozen=True)\nclass PluginSalt(SaltModel):\n"
        "    law = 'plugin_eq12'\n")
    info = tmp_path / "plugin_laws-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: plugin-laws\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[kinkmap.salt_laws]\nplugin = plugin_laws\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr("kinkmap.salt.base._entry_points_loaded", False)
    assert "plugin_eq12" not in LAWS
    try:
        status, out, err = run(capsys, "orbit", "--D", "0.3", "--eta", "0.01",
                               "--salt", "model=plugin_eq12", "--salt", "gamma_max=-4e-7",
                               "--salt", "K=2")
        assert status == 0, err
        assert LAWS["plugin_eq12"].__name__ == "PluginSalt"
        assert LAWS["plugin_eq12"].__module__ == "plugin_laws"
        assert "sigma1 = " in out
    finally:
        forget_law("plugin_eq12")
        sys.modules.pop("plugin_laws", None)
