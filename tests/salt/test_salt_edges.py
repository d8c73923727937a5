"""Salt laws at their edges: values that can only be unit slips, salt tables that are not
tables, and the two seawater correlations (Nayar et al. 2014, the default, and Sharqawy
et al. 2010) with their ranges, their maps and how far apart their eta_c lie.

References: the published formulas evaluated here with mpmath (50 digits) from the
papers' coefficients, typed in this file; IAPWS's tabulated pure-water tensions; closed
forms of the two laws' inverses.
"""

import math

import mpmath as mp
import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap.cli import main
from kinkmap.salt import (
    SEAWATER, LinearSalt, SaltExtrapolationWarning, SaltLaw, SaltModel, SeawaterSalt,
    SharqawySeawaterSalt, TableSalt, make_salt)

mp.mp.dps = 50

# -- values that can only be mN/m read as N/m (or mmol/L as mol/L) ------------------------

SLIP = (r"= 72 N/m is implausible for a surface tension .*did you mean 0\.072 N/m, i\.e\. "
        r"72 mN/m\?")


@pytest.mark.parametrize("build, name", [
    (lambda: SaltModel(sigma0=72), "sigma0"),
    (lambda: SaltModel(sigma0=72.0, gamma_max=-4e-7, K=2.0), "sigma0"),
    (lambda: LinearSalt(sigma0=72, increment=1.6e-3), "sigma0"),
    (lambda: SaltModel().with_parameters(sigma0=72), "sigma0"),     # a swept sigma0
    (lambda: TableSalt([0.0, 0.5, 1.0], [72.0, 72.8, 73.6]), r"sigma_points\[0\]"),
    (lambda: TableSalt([0.0, 0.5, 1.0], [0.070, 72.0, 73.6]), r"sigma_points\[1\]"),
    (lambda: make_salt({"model": "table", "eta": [0, 1], "sigma": [72, 73.6]}),
     r"sigma_points\[0\]"),
    (lambda: make_salt({"model": "linear", "sigma0": 72, "increment": 1e-3}), "sigma0"),
])
def test_a_tension_in_mN_per_m_is_refused_naming_the_slip(build, name):
    with pytest.raises(ValueError, match=name + " " + SLIP):
        build()


def test_tension_slip_messages_and_bounds():
    with pytest.raises(ValueError, match=r"sigma0 = -72 N/m .*did you mean -0\.072 N/m"):
        SaltModel(sigma0=-72)
    with pytest.raises(ValueError, match=r"sigma0 = 72000 N/m .*tensions are in N/m"):
        SaltModel(sigma0=72000)                    # not mN/m either: no guess
    for ok in (1.0, -1.0, 0.49, 0.0, -0.01):        # mercury is 0.49 N/m
        SaltModel(sigma0=ok, gamma_max=0.0, K=0.0)
    with pytest.raises(ValueError, match="sigma0 = 1.01 N/m"):
        SaltModel(sigma0=1.01)
    with pytest.raises(ValueError, match="give sigma_points in N/m"):
        TableSalt([0.0, 1.0], [72.0, 73.0])


def test_the_bounds_are_physical_scenes():
    """One notion of a plausible tension and concentration in kinkmap."""
    from kinkmap import units
    from kinkmap.salt import _shared as salt

    assert units._PLAUSIBLE["tension"][0] == (-salt._TENSION_LIMIT, salt._TENSION_LIMIT)
    assert units._PLAUSIBLE["concentration"][0][1] == salt._CONCENTRATION_LIMIT


def test_a_concentration_in_mmol_per_l_is_refused_naming_the_slip():
    with pytest.raises(ValueError, match=r"eta_points\[1\] = 500 mol/L is implausible .*did "
                                         r"you mean 0\.5 mol/L, i\.e\. 500 mmol/L\?"):
        TableSalt([0.0, 500.0, 1000.0], [0.072, 0.0722, 0.073])
    TableSalt([0.0, 30.0], [0.072, 0.12])           # 30 mol/L: the bound, allowed


def test_fits_refuse_measurements_in_the_wrong_unit():
    eta = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    sigma = 0.072 + 1.6e-3 * eta
    for fit in (SaltModel.fit, LinearSalt.fit):
        with pytest.raises(ValueError, match=r"\.fit: sigma\[0\] = 72 N/m .*72 mN/m"):
            fit(eta, sigma * 1e3)
        with pytest.raises(ValueError, match=r"\.fit: eta\[1\] = 250 mol/L .*250 mmol/L"):
            fit(eta * 1e3, sigma)


def test_a_swept_sigma0_in_mN_per_m_is_refused_before_any_work():
    with pytest.raises(ValueError, match="sigma0 " + SLIP):
        kinkmap.sweep(D=[0.3, 0.5], eta=[0.0, 0.1], sigma0=[0.07, 72.0], chunks={"D": 1})


# -- salt tables that are not tables ------------------------------------------------------

GOOD = "eta,sigma\n0,0.0720\n0.5,0.0728\n1.0,0.0736\n"


@pytest.mark.parametrize("content, match", [
    (b"eta,sigma\n0,0.072\n0.5,0.0728\xff\n", r"not UTF-8 text \(byte 0xff on line 3\)"),
    ("eta,sigma\n0,0.072\n0.5,0.0728\n".encode("latin-1") + "\u00b5".encode("latin-1"),
     "not UTF-8"),
    (b"\x00\x01\x02eta", r"a binary file"),
    (b"", "no header and no data"),
    (b"# only a comment\n\n", "no header and no data"),
    (b"eta,sigma\n", r"no data after the header line 'eta,sigma'"),
    (b"eta,sigma\n# nothing\n", "no data after the header"),
    (b"0,0.072\n0.5,0.0728\n1,0.0736\n", r"line 1: '0,0\.072' holds numbers, not a header"),
    (b"eta,sigma,err\n0,0.072,1e-4\n1,0.0736,1e-4\n",
     r"line 1: expected 2 columns \(eta, sigma\), got 3 in the header"),
    (b"eta,sigma\n0,0.072,1\n0.5,0.0728,2\n",
     r"line 2: expected 2 columns \(eta, sigma\), got 3: '0,0\.072,1'"),
    (b"eta,sigma\n0,0.072\n# a comment\n\n0.5,0.0728,2\n",
     r"line 5: expected 2 columns"),                  # physical line numbers
    (b"eta,sigma\n0,0.072,\n0.5,0.0728,\n", r"line 2: .*got 3 \(a trailing comma\?\)"),
    (b"eta,sigma\n0,0.072\n0.5\n", r"line 3: expected 2 columns \(eta, sigma\), got 1"),
    (b"eta;sigma\n0;0.072\n", r"line 1: .*separated by a comma"),
    (b"eta,sigma\n0\t0.072\n1\t0.08\n", r"line 2: .*separated by a comma"),
    (b"eta,sigma\n0,0.072\nx,0.0728\n", r"line 3: eta = 'x' is not a number .*numeric"),
    (b"eta,sigma\n0,nan\n0.5,0.0728\n", r"line 2: sigma = nan is not finite"),
    (b"eta,sigma\n0,0.072\ninf,0.0728\n", r"line 3: eta = inf is not finite"),
    (b"eta,sigma\n0,0.072\n", r"only one data line \(line 2\)"),
    (b"eta,sigma\n0,0.072\n0,0.0728\n", (r"eta \(line 3\) = 0\.0 follows eta \(line 2\) = "
                                          r"0\.0 \(the same concentration twice")),
    (b"eta,sigma\n0.5,0.072\n0,0.0728\n", r"strictly increasing; eta \(line 3\).*sort"),
    (b"eta,sigma\n-0.1,0.072\n0.5,0.0728\n", r"eta must be >= 0 .*eta \(line 2\) = -0\.1"),
    (b"eta,sigma\n0,0.072\n0.5,0.0729\n1,0.0725\n",
     r"strictly monotone .*sigma \(line 4\) = 0\.0725 N/m after sigma \(line 3\)"),
    (b"eta,sigma\n0,72.0\n0.5,72.8\n", (r"sigma \(line 2\) = 72 N/m is implausible .*72 "
                                        r"mN/m\? pass sigma_unit='mN/m'")),
    (b"eta,sigma\n0,0.072\n500,0.0728\n", (r"eta \(line 3\) = 500 mol/L is implausible "
                                           r".*500 mmol/L\? pass eta_unit='mmol/L'")),
])
def test_a_bad_csv_table_is_one_error_naming_the_file(tmp_path, content, match):
    path = tmp_path / "nacl.csv"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=match) as exc:
        TableSalt.from_csv(path)
    assert str(exc.value).startswith(f"{path}")
    assert type(exc.value) is ValueError                   # not a UnicodeDecodeError


@pytest.mark.parametrize("content", [
    GOOD, "\ufeff" + GOOD, GOOD.replace("\n", "\r\n"),
    "# measured at 25 C\n\neta , sigma\n0, 0.0720  # first\n\n0.5,0.0728\n1.0 ,0.0736\n"])
def test_csv_tables_that_are_fine(tmp_path, content):
    path = tmp_path / "t.csv"
    path.write_bytes(content.encode("utf-8"))
    t = TableSalt.from_csv(path)
    assert t.eta_points == (0.0, 0.5, 1.0) and t.sigma_points == (0.072, 0.0728, 0.0736)


def test_csv_units_are_applied_before_the_checks(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("c_mM,sigma_mNm\n0,72.0\n500,72.8\n1000,73.6\n")
    t = TableSalt.from_csv(path, eta_unit="mmol/L", sigma_unit="mN/m")
    assert np.allclose(t.eta_points, [0.0, 0.5, 1.0], rtol=1e-15)
    assert np.allclose(t.sigma_points, [0.072, 0.0728, 0.0736], rtol=1e-15)
    with pytest.raises(ValueError, match=r"sigma \(line 2\) = 72 N/m .*check the file's "
                                         "sigma column"):
        path.write_text("eta,sigma\n0,72000\n1,72800\n")        # in uN/m, given as mN/m
        TableSalt.from_csv(path, sigma_unit="mN/m")


def test_csv_keyword_type_errors_stay_type_errors(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(GOOD)
    with pytest.raises(kinkmap.checks.KinkmapTypeError, match="source"):
        TableSalt.from_csv(path, source=3)


def test_a_bad_table_file_from_a_config_or_the_command_line(tmp_path, capsys):
    path = tmp_path / "mn.csv"
    path.write_text("eta,sigma\n0,72.0\n0.5,72.8\n")
    with pytest.raises(ValueError, match=r"mn\.csv: sigma \(line 2\) = 72 N/m"):
        make_salt({"model": "table", "file": str(path)})
    status = main(["boundary", "--D", "0.5", "--along", "eta", "--salt", "model=table",
                   "--salt", f"file={path}", "-o", str(tmp_path / "b.nc")])
    err = capsys.readouterr().err
    assert status == 2 and "sigma_unit='mN/m'" in err and "mn.csv" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


# -- seawater: Nayar et al. 2014, by hand -------------------------------------------------

B1, B2 = mp.mpf("3.766e-4"), mp.mpf("2.347e-6")      # kg/g, kg/(g degC): as published


def sigma_water_mp(T):
    """IAPWS pure-water surface tension, N/m (R1-76(2014), the 1994 equation)."""
    tau = 1 - mp.mpf(T) / mp.mpf("647.096")
    return mp.mpf("0.2358") * tau ** mp.mpf("1.256") * (1 - mp.mpf("0.625") * tau)


def nayar_mp(S, t):
    """sigma_sw = sigma_w (1 + b1 S + b2 S t), S in g/kg, t in degC."""
    S, t = mp.mpf(S), mp.mpf(t)
    return sigma_water_mp(t + mp.mpf("273.15")) * (1 + B1 * S + B2 * S * t)


@pytest.mark.parametrize("S, t, rho", [(35, 20, 1.0), (0, 1, 1.0), (131, 92, 1.0),
                                       (80, 60, 1.05), (10, 4, 0.999), (120, 25, 1.09)])
def test_nayar_against_the_formula_in_arbitrary_precision(S, t, rho):
    T = t + 273.15
    sw = SeawaterSalt(temperature=T, density=rho)
    eta = S * rho / 58.443
    assert sw.sigma(eta) == pytest.approx(float(nayar_mp(S, t)), rel=1e-13)
    assert sw.salinity(eta) == pytest.approx(S, rel=1e-15)
    # the slope: d sigma / d eta = sigma_w (b1 + b2 t) M / rho, the same at every eta
    slope = float(sigma_water_mp(T) * (B1 + B2 * t) * mp.mpf(58.443) / mp.mpf(rho))
    assert sw.dsigma_deta([0.0, eta]) == pytest.approx([slope, slope], rel=1e-13)


def test_nayar_by_hand_against_iapws_tables():
    # IAPWS tabulates 72.74 mN/m at 20 C and 67.94 mN/m at 50 C for pure water; at
    # S = 35 g/kg the correlation multiplies by 1 + 3.766e-4 * 35 + 2.347e-6 * 35 * 20
    # = 1.0148239 (and by 1 + 0.013181 + 0.0041073 at 50 C).
    sw = SeawaterSalt(temperature=293.15)
    assert round(sw.sigma(0.0) * 1e3, 2) == 72.74
    assert sw.sigma(35 / 58.443) * 1e3 == pytest.approx(72.74 * 1.0148239, abs=0.006)
    hot = SeawaterSalt(temperature=323.15)
    assert hot.sigma(35 / 58.443) * 1e3 == pytest.approx(67.94 * 1.0172883, abs=0.006)


def test_nayar_is_the_default_seawater_law():
    assert SEAWATER == SeawaterSalt() and SEAWATER.correlation == "nayar2014"
    assert make_salt({"model": "seawater"}) == SeawaterSalt()
    assert make_salt({"model": "seawater_sharqawy2010"}) == SharqawySeawaterSalt()
    assert "10.1063/1.4899037" in SeawaterSalt().citation
    assert SeawaterSalt().direction == 1 and SharqawySeawaterSalt().direction == 1


def test_nayar_is_a_linear_law():
    sw = SeawaterSalt(temperature=283.15, density=1.02)
    lin = sw.linear()
    eta = np.linspace(0.0, sw.eta_valid[1], 25)
    assert isinstance(lin, LinearSalt)
    np.testing.assert_allclose(lin.sigma(eta), sw.sigma(eta), rtol=4e-16, atol=0)
    np.testing.assert_allclose(lin.sigma1(eta), sw.sigma1(eta), rtol=4e-16, atol=0)
    assert lin.bending_stiffness == sw.bending_stiffness


def test_nayar_range_and_its_edges():
    sw = SeawaterSalt()
    assert sw.eta_valid == (0.0, pytest.approx(131.0 / 58.443, rel=1e-15))
    sw.sigma(sw.eta_valid[1])                                    # the top: inside
    with pytest.raises(ValueError, match=r"eta = 2\.25 mol/L is outside the seawater salt "
                                         r"model's range .*S <= 131 g/kg"):
        sw.sigma([0.1, 2.25])
    for T in (274.15, 365.15, 298.15):                           # 1 C and 92 C: inside
        SeawaterSalt(temperature=T)
    for T in (274.0, 273.15, 365.2, 25.0):
        with pytest.raises(ValueError, match=r"temperature = .* K is outside the seawater "
                                             r"correlation's .*274\.15-365\.15 K \(1-92 C\)"):
            SeawaterSalt(temperature=T)
    with pytest.warns(SaltExtrapolationWarning, match="1-92 C"):
        cold = SeawaterSalt(temperature=273.15, extrapolate=True)
    with pytest.warns(SaltExtrapolationWarning, match="eta"):
        cold.sigma(3.0)
    with pytest.raises(ValueError, match="critical temperature"):
        SeawaterSalt(temperature=650.0, extrapolate=True)
    # the inverse: the top round-trips, above it NaN (unless extrapolate)
    assert sw.eta_for_sigma1(sw.sigma1(sw.eta_valid[1])) == sw.eta_valid[1]
    assert math.isnan(sw.eta_for_sigma1(sw.sigma1(sw.eta_valid[1]) * (1 + 1e-12)))


def test_sharqawy_keeps_its_values_and_range():
    """The old law, by hand from Sharqawy et al.'s Eq. 28 (as before it was renamed)."""
    a1, a2, a3 = 2.2637334337e-4, 9.4579521377e-3, 3.3104954843e-2
    old = SharqawySeawaterSalt()
    S = 0.5 * 58.443
    tau = 1 - 298.15 / 647.096
    ref = 0.2358 * tau ** 1.256 * (1 - 0.625 * tau) * (1 + (a1 * 25 + a2) * math.log1p(a3 * S))
    assert old.sigma(0.5) == pytest.approx(ref, rel=1e-14)
    assert round(old.sigma(0.5) * 1e3, 2) == 72.71
    assert old.eta_valid[1] == pytest.approx(40 / 58.443, rel=1e-15)
    with pytest.raises(ValueError, match=r"outside the seawater_sharqawy2010 salt model's "
                                         r"range .*S <= 40 g/kg"):
        old.sigma(0.7)
    with pytest.raises(ValueError, match=r"0-40 C"):
        SharqawySeawaterSalt(temperature=320.0)


# -- seawater maps and their attributes ---------------------------------------------------

@pytest.mark.parametrize("law", [SeawaterSalt(), SharqawySeawaterSalt(temperature=288.15)])
def test_a_map_with_either_seawater_law_reopens_with_it(law, tmp_path):
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.0, 0.3], c=-1.15, salt=law, outputs=["regime"])
    assert ds.attrs["salt_correlation"] == law.correlation
    kinkmap.save_map(ds, tmp_path / "m.nc")
    back = kinkmap.open_map(tmp_path / "m.nc")
    got = SaltLaw.from_attrs(back.attrs)
    assert type(got) is type(law) and got == law


def test_a_map_from_before_nayar_reopens_as_sharqawy(tmp_path):
    """Maps written when kinkmap's one seawater law was Sharqawy et al. (2010) say
    salt_law = "seawater" and have no salt_correlation: they are read as that law."""
    old = SharqawySeawaterSalt()
    ds = kinkmap.sweep(D=[0.3, 0.6], eta=[0.0, 0.3], c=-1.15, salt=old, outputs=["regime"])
    del ds.attrs["salt_correlation"]
    ds.attrs["salt_law"] = "seawater"
    ds.to_netcdf(tmp_path / "old.nc")
    with xr.open_dataset(tmp_path / "old.nc") as back:
        got = SaltLaw.from_attrs(back.attrs)
    assert type(got) is SharqawySeawaterSalt and got == old
    with pytest.raises(ValueError, match="'seawater_sharqawy2010' salt model"):
        SeawaterSalt.from_attrs(ds.attrs)
    ds.attrs["salt_correlation"] = "sharqawy2010"                 # seawater + the old law
    with pytest.raises(ValueError, match="salt_correlation 'sharqawy2010' does not belong"):
        SaltLaw.from_attrs(ds.attrs)


# -- how far the choice moves eta_c -------------------------------------------------------

def _ratio(x):
    """Nayar's eta over Sharqawy's for the same relative tension rise x at 25 C (closed
    forms of the two inverses): x / (b1 + b2 t) against (exp(x / (a1 t + a2)) - 1) / a3,
    both over M / rho."""
    a1, a2, a3 = 2.2637334337e-4, 9.4579521377e-3, 3.3104954843e-2
    return (x / (3.766e-4 + 2.347e-6 * 25)) / (math.expm1(x / (a1 * 25 + a2)) / a3)


def test_eta_c_ratio_limits_from_the_formulas():
    sw, old = SeawaterSalt(), SharqawySeawaterSalt()
    # dilute limit: the ratio of the initial slopes
    s1 = old.sigma1(0.0) * (1 + 1e-9)
    assert sw.eta_for_sigma1(s1) / old.eta_for_sigma1(s1) == pytest.approx(_ratio(1e-9),
                                                                           rel=1e-6)
    assert _ratio(1e-9) == pytest.approx(1.1497, abs=1e-4)
    # at Sharqawy's top salinity, 40 g/kg
    top = old.sigma1(old.eta_valid[1])
    x = top / old.sigma1(0.0) - 1
    assert sw.eta_for_sigma1(top) / old.eta_valid[1] == pytest.approx(_ratio(x), rel=1e-10)
    assert _ratio(x) == pytest.approx(0.7323, abs=1e-4)


def test_eta_c_in_the_salt_scene_follows_the_two_formulas():
    """The salt scene (c = -1.15, 25 C, B-DNA): at each D the boundary's eta_c by either
    law solves sigma1(eta) = sigma1_critical(D), so their ratio is _ratio of the rise
    sigma1_critical / sigma1(0) - 1; it spans +13 % to -26 % where both cross."""
    D = np.linspace(0.305, 0.349, 5)
    sw, old = SeawaterSalt(), SharqawySeawaterSalt()
    bn = kinkmap.boundary(D, along="eta", c=-1.15, salt=sw)
    bs = kinkmap.boundary(D, along="eta", c=-1.15, salt=old)
    crit = kinkmap.boundary(D, c=-1.15).sigma1_critical.values
    x = crit / old.sigma1(0.0) - 1
    want = np.array([_ratio(v) for v in x])
    got = bn.eta_critical.values / bs.eta_critical.values
    np.testing.assert_allclose(got, want, rtol=1e-6)
    assert 0.73 < got.min() < 0.74 and 1.12 < got.max() < 1.14
