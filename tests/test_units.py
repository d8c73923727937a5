"""Physical units front end (kinkmap.units): conversions against hand-computed values.

References: k_B = 1.380649e-23 J/K (SI, exact). At T = 298.15 K, L_p = 50 nm:
A = k_B T L_p = 1.380649e-23 * 298.15 * 50e-9 = 2.058202e-28 J m, and with l = 1 nm
sigma1 per N/m = l^3 / A = 1e-27 / 2.058202e-28 = 4.85861 (the issue's 4.86).
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap.cli import main
from kinkmap.config import sweep_kwargs
from kinkmap.units import UNITS, PhysicalScene, quantity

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


# -- pint reads the units (issue 19) ---------------------------------------------------------

# every spelling the hand table of kinkmap 0.x took, with its SI factor as an exact decimal
# (SI here: m, N/m, mol/L, K, J m, 1/m, 1/m^2, 1/m^3); the value of "x UNIT" must be the
# float x * FACTOR, bit for bit, as the table computed it (degrees Celsius: x + 273.15)
OLD_TABLE = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "nm": 1e-9,
               "pm": 1e-12, "A": 1e-10, "Å": 1e-10, "angstrom": 1e-10},
    "tension": {"N/m": 1.0, "mN/m": 1e-3, "uN/m": 1e-6, "µN/m": 1e-6, "J/m^2": 1.0,
                "mJ/m^2": 1e-3, "dyn/cm": 1e-3, "pN/nm": 1e-3},
    "concentration": {"mol/L": 1.0, "M": 1.0, "mmol/L": 1e-3, "mM": 1e-3, "umol/L": 1e-6,
                      "uM": 1e-6, "µM": 1e-6, "nmol/L": 1e-9, "nM": 1e-9, "mol/m^3": 1e-3},
    "temperature": {"K": 1.0},
    "stiffness": {"J m": 1.0, "J*m": 1.0, "N m^2": 1.0, "pN nm^2": 1e-30},
    "curvature": {"1/m": 1.0, "1/nm": 1e9, "1/um": 1e6},
    "inverse_area": {"1/m^2": 1.0, "1/nm^2": 1e18},
    "inverse_volume": {"1/m^3": 1.0, "1/nm^3": 1e27},
}
CELSIUS = ("degC", "°C", "C")
NUMBERS = (1.0, 0.5, 3.0, 72.0, 2.5e-3, 1e5, 0.1, 7.0, 123.456, 25.0, -4.25)


@pytest.mark.parametrize("kind, unit", [(k, u) for k, units in OLD_TABLE.items()
                                        for u in units])
def test_the_old_table_gives_the_same_bits(kind, unit):
    factor = OLD_TABLE[kind][unit]
    for x in NUMBERS:
        want = (x * factor).hex()
        assert quantity(f"{x!r} {unit}", kind, "x").hex() == want, (unit, x)
        assert quantity((x, unit), kind, "x").hex() == want, (unit, x)


@pytest.mark.parametrize("unit", CELSIUS)
def test_celsius_gives_the_same_bits(unit):
    for x in NUMBERS:
        assert quantity(f"{x!r} {unit}", "temperature", "t").hex() == (x + 273.15).hex()
        assert quantity((x, unit), "temperature", "t").hex() == (x + 273.15).hex()


def test_every_listed_spelling_is_pinned():
    """The spellings messages list are the old table's, plus new ones pinned below."""
    new = {"nanometer", "mN m^-1", "mol/dm^3", "kelvin", "kT nm"}
    for kind, units in UNITS.items():
        assert set(units) - new == set(OLD_TABLE[kind]) | (set(CELSIUS) if kind ==
                                                             "temperature" else set())


@pytest.mark.parametrize("text, kind, si", [
    ("298 kelvin", "temperature", 298.0),
    ("1 nanometer", "length", 1e-9),
    ("2.5 nanometre", "length", 2.5e-9),
    ("10 mmol/l", "concentration", 0.01),            # 10 * 1e-3 mol/L
    ("10 mmol L-1", "concentration", 0.01),
    ("50 mN m^-1", "tension", 0.05),                 # 50 * 1e-3 N/m
    ("72 mN m-1", "tension", 0.072),
    ("2 mol/dm^3", "concentration", 2.0),            # 1 dm^3 = 1 L
    ("2 mol/dm3", "concentration", 2.0),
    ("500 mol/m^3", "concentration", 0.5),           # 1 mol/m^3 = 1e-3 mol/L
    ("0.5 nm^-1", "curvature", 5e8),
    ("-25 degF", "temperature", 241.48333333333332),  # (-25 - 32) * 5/9 + 273.15
])
def test_units_as_people_write_them(text, kind, si):
    assert quantity(text, kind, "x") == pytest.approx(si, rel=4e-16, abs=0)


def test_the_new_spellings_in_a_scene_and_a_config():
    ps = PhysicalScene(radius="1 nanometer", persistence_length="50 nanometer",
                       temperature="298.15 kelvin")
    assert (ps.radius, ps.persistence_length, ps.temperature) == (1e-9, 50 * 1e-9, 298.15)
    assert ps.persistence_length == PhysicalScene(persistence_length="50 nm").persistence_length
    assert ps.sigma1("72 mN m^-1") == ps.sigma1("72 mN/m")
    np.testing.assert_array_equal(ps.eta(["1 mol/dm^3", "10 mmol/l"]), [1.0, 0.01])
    kw = sweep_kwargs({"D": [0.3], "physical": {"concentration": [1, 10],
                                                "concentration_unit": "mmol/l"}})
    np.testing.assert_array_equal(kw["eta"], [0.001, 0.01])


@pytest.mark.parametrize("call, match", [
    (lambda: PhysicalScene(radius="1 mN/m"),
     r"radius = '1 mN/m': 'mN/m' \(millinewton / meter\) is a tension "
     r"\(\[mass\] / \[time\] \*\* 2\), not a length; give a length \(m, cm, mm, um, µm, nm, "),
    (lambda: PhysicalScene(temperature="25 nm"),
     r"temperature = '25 nm': 'nm' \(nanometer\) is a length \(\[length\]\), not a "
     r"temperature; give a temperature \(K, degC, "),
    (lambda: PhysicalScene().eta("10 mN/m"),
     r"concentration = '10 mN/m': .* is a tension .*, not a concentration; give a "
     r"concentration \(mol/L, M, mmol/L, "),
    (lambda: PhysicalScene().sigma1((1.0, "A")),            # an ampere, not an ångström
     r"tension = \(1.0, 'A'\): 'A' \(ampere\) is of dimension \[current\], not a tension"),
    (lambda: quantity("3 %", "length", "radius"), r"'%' \(percent\) is a pure number"),
])
def test_a_unit_of_another_dimension(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("text, kind, hint", [
    ("1 nn", "length", " (did you mean 'nm'?)"),
    ("10 mmol/LL", "concentration", " (did you mean 'mmol/L'?)"),
    ("1 mol/dmm^3", "concentration", " (did you mean 'mol/dm^3'?)"),
    ("72 mN/mm2x", "tension", ""),
    ("5 xyzzy", "length", ""),
])
def test_an_unknown_unit_and_its_suggestion(text, kind, hint):
    with pytest.raises(ValueError) as info:
        quantity(text, kind, "x")
    message = str(info.value)
    unit = text.split(" ", 1)[1]
    assert message.startswith(f"x = {text!r}: unknown unit {unit!r} for a {kind}{hint}; "
                              "units: "), message
    if not hint:
        assert "did you mean" not in message


def test_no_suggestion_is_a_factor_off():
    """mol/dm^3 used to get "did you mean 'mol/m^3'?", 1000 times off; it is read now,
    and a misspelt unit is only mended in its unknown word."""
    assert quantity("1 mol/dm^3", "concentration", "c") == 1.0
    with pytest.raises(ValueError, match=r"did you mean 'mol/dm\^3'") as info:
        quantity("1 mol/dmm^3", "concentration", "c")
    assert "mol/m^3'?" not in str(info.value)


def test_kt_needs_the_scene():
    assert PhysicalScene(bending_stiffness="50 kT nm").persistence_length == \
        pytest.approx(50e-9, rel=1e-12)
    with pytest.raises(ValueError, match="kT needs a temperature"):
        quantity("50 kT nm", "stiffness", "bending_stiffness")


def test_pint_is_imported_only_when_a_text_is_parsed():
    code = ("import sys, kinkmap, kinkmap.units as u\n"
            "assert 'pint' not in sys.modules, 'import'\n"
            "u.quantity(1e-9, 'length', 'radius'); u.quantity((300.0, 'K'), 'temperature', 't')\n"
            "u.quantity('0.07 N/m', 'tension', 'tension'); u.PhysicalScene().sigma1(0.07)\n"
            "assert 'pint' not in sys.modules, 'a number, an SI unit, the default scene'\n"
            "assert u.quantity('1 nm', 'length', 'radius') == 1e-9\n"
            "assert 'pint' in sys.modules\n"
            "assert u._registry() is u._registry()\n")
    root = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [root] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=root)
    assert done.returncode == 0, done.stderr
