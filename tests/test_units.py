"""Physical units front end (kinkmap.units): conversions against hand-computed values.

References: k_B = 1.380649e-23 J/K (SI, exact). At T = 298.15 K, L_p = 50 nm:
A = k_B T L_p = 1.380649e-23 * 298.15 * 50e-9 = 2.058202e-28 J m, and with l = 1 nm
sigma1 per N/m = l^3 / A = 1e-27 / 2.058202e-28 = 4.85861 (the issue's 4.86).
"""

import numpy as np
import pytest

import kinkmap
from kinkmap.cli import main
from kinkmap.config import sweep_kwargs
from kinkmap.units import PhysicalScene, quantity

A_HAND = 1.380649e-23 * 298.15 * 50e-9


def test_sigma1_per_tension_by_hand():
    ps = PhysicalScene(radius="1 nm", persistence_length="50 nm", temperature="298.15 K")
    assert ps.bending_stiffness == pytest.approx(2.058202e-28, rel=1e-6)
    assert ps.sigma1_per_tension == pytest.approx(4.85861, rel=1e-5)
    assert ps.sigma1("72 mN/m") == pytest.approx(0.072 * 1e-27 / A_HAND, rel=1e-12)
    assert ps.sigma1((2.0, "uN/m")) == pytest.approx(9.717e-6, rel=1e-3)   # the seed's 1e-5
    assert ps.tension(ps.sigma1(0.05)) == pytest.approx(0.05, rel=1e-14)
    assert ps.r == 1.0


def test_other_conversions_by_hand():
    ps = PhysicalScene(radius="1 nm", length_unit="0.5 nm", bending_stiffness="50 kT nm",
                       temperature="25 degC")
    assert ps.temperature == pytest.approx(298.15)
    assert ps.bending_stiffness == pytest.approx(A_HAND, rel=1e-12)
    assert ps.persistence_length == pytest.approx(50e-9, rel=1e-12)
    assert ps.r == pytest.approx(2.0)
    assert ps.sigma1(1.0) == pytest.approx(0.125e-27 / A_HAND, rel=1e-12)
    assert ps.D("0.5 1/nm") == pytest.approx(0.25)          # kappa l
    assert ps.c("0.04 1/nm^2") == pytest.approx(0.01)       # c l^2
    assert ps.J("0.008 1/nm^3") == pytest.approx(0.001)     # J l^3
    np.testing.assert_allclose(ps.eta(["10 mmol/L", "2 M", (5, "uM")]), [0.01, 2.0, 5e-6])
    assert quantity("3 Å", "length", "x") == pytest.approx(3e-10)
    assert quantity("72 dyn/cm", "tension", "x") == pytest.approx(0.072)


@pytest.mark.parametrize("kwargs, match", [
    (dict(temperature=25), "temperature = 25 K is implausible.*'25 degC'"),
    (dict(length_unit=1.0), "length_unit = 1 m is implausible"),
    (dict(radius="1 nn"), r"unknown unit 'nn' for a length \(did you mean 'nm'\?\)"),
    (dict(persistence_length="50 um"), "persistence_length .* is implausible"),
    (dict(bending_stiffness=2e-28, persistence_length="10 nm"), "disagrees"),
    (dict(radius="one nm"), "expected a number and a unit"),
])
def test_implausible_settings(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PhysicalScene(**kwargs)


def test_implausible_tension_and_concentration():
    ps = PhysicalScene()
    with pytest.raises(ValueError, match=r"tension = 72 N/m is implausible.*'72 mN/m'"):
        ps.sigma1(72)
    with pytest.raises(ValueError, match="concentration .* is implausible"):
        ps.eta("100 M")
    with pytest.raises(ValueError, match="concentration .* is implausible"):
        ps.eta(-0.1)


def test_sweep_records_the_physical_scene():
    ps = PhysicalScene(radius="1 nm", persistence_length="50 nm")
    D = [0.3, 0.6]
    ds = kinkmap.sweep(D=D, sigma1=ps.sigma1(["10 uN/m", "1 mN/m"]), physical=ps, c=0.01)
    assert ds.attrs["physical_sigma1_per_N_per_m"] == pytest.approx(4.85861, rel=1e-5)
    assert ds.attrs["physical_r"] == 1.0 and float(ds.r) == 1.0
    ref = kinkmap.sweep(D=D, sigma1=[4.85861e-5, 4.85861e-3], c=0.01)
    np.testing.assert_array_equal(ds.regime.values, ref.regime.values)
    with pytest.raises(ValueError, match="r = 2.0 disagrees"):
        kinkmap.sweep(D=D, sigma1=0.1, physical=ps, r=2.0)
    with pytest.raises(ValueError, match="length_unit .* differs from the physical scene"):
        kinkmap.sweep(D=D, eta=[0.0, 0.1], physical=ps, salt=kinkmap.SaltModel(length_unit=2e-9))


def test_toml_physical_table(tmp_path, capsys):
    cfg = {"D": [0.3, 0.6], "c": 0.01,
           "physical": {"radius": "1 nm", "persistence_length": "50 nm", "temperature":
                        "25 degC", "concentration": [1, 10, 100], "concentration_unit": "mmol/L"},
           "salt": {"model": "seawater"}}
    kw = sweep_kwargs(cfg)
    np.testing.assert_allclose(kw["eta"], [0.001, 0.01, 0.1])
    assert kw["salt"].length_unit == 1e-9 and kw["salt"].temperature == pytest.approx(298.15)
    kw = sweep_kwargs({"D": [0.3], "physical": {"tension": [0.01, 1.0], "tension_unit": "mN/m"}})
    np.testing.assert_allclose(kw["sigma1"], np.array([1e-5, 1e-3]) * 1e-27 / A_HAND)
    with pytest.raises(ValueError, match="give sigma1 or \\[physical\\] tension"):
        sweep_kwargs({"D": [0.3], "sigma1": 0.1, "physical": {"tension": 0.01}})
    with pytest.raises(ValueError, match=r"\[physical\]: tension = 72 N/m is implausible"):
        sweep_kwargs({"D": [0.3], "physical": {"tension": 72}})
    toml = tmp_path / "p.toml"
    toml.write_text('D = [0.3, 0.6]\nc = 0.01\n[physical]\nradius = "1 nm"\n'
                    'tension = [0.01, 1.0]\ntension_unit = "mN/m"\n')
    assert main(["sweep", str(toml), "-o", str(tmp_path / "p.nc"), "-q"]) == 0
    capsys.readouterr()
    assert main(["info", str(tmp_path / "p.nc")]) == 0
    out = capsys.readouterr().out
    assert "physical scene: radius 1 nm, length unit l = 1 nm, persistence length 50 nm" in out
    assert "dimensionless: r = 1, sigma1 = 4.85861 x sigma[N/m]" in out
