"""Tests for kinkmap.salt: the seed's Eq. 12 and its scaling to Eq. 9's sigma1.

Reference values are computed here with ``math`` and literal constants, independently
of the module under test.
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from kinkmap.salt import DEFAULT_SALT, SaltModel

R = 8.314462618      # J/(mol K)
KB = 1.380649e-23    # J/K
EPS = np.finfo(float).eps


def close(got, ref, *, rtol, atol=0.0):
    """Error scaled by tolerance, |got - ref| / (atol + rtol |ref|) <= 1, elementwise."""
    got, ref = np.asarray(got, float), np.asarray(ref, float)
    return bool(np.all(np.abs(got - ref) <= atol + rtol * np.abs(ref)))


def eq12(eta, sigma0=0.072, gamma_max=1e-6, T=298.15, K=1e3):
    """Seed Eq. 12 by hand, natural log."""
    return sigma0 - gamma_max * R * T * math.log(1.0 + K * eta)


A_DEFAULT = KB * 298.15 * 50e-9  # J m


# -- Eq. 12 and sigma1 --------------------------------------------------------------------

@pytest.mark.parametrize("eta", [0.0, 1e-7, 1e-4, 1e-3, 0.1, 2.5])
def test_sigma_matches_eq12_by_hand(eta):
    assert close(SaltModel().sigma(eta), eq12(eta), rtol=4 * EPS)


def test_sigma_at_1mM_literal():
    # 0.072 - 1e-6 * 8.314462618 * 298.15 * ln 2, worked out by hand.
    assert close(SaltModel().sigma(1e-3), 0.072 - 2.4789570295567e-3 * 0.6931471805599453,
                 rtol=1e-12)


def test_natural_log_not_log10():
    m = SaltModel()
    drop = m.sigma(0.0) - m.sigma(9e-3)  # ln(1 + 9) = ln 10
    assert close(drop, 1e-6 * R * 298.15 * math.log(10.0), rtol=1e-10)
    assert not close(drop, 1e-6 * R * 298.15 * 1.0, rtol=1e-3)


def test_sigma_custom_parameters():
    m = SaltModel(sigma0=0.05, gamma_max=3e-6, temperature=310.0, K=250.0)
    for eta in (0.0, 0.02, 1.0):
        assert close(m.sigma(eta), eq12(eta, 0.05, 3e-6, 310.0, 250.0), rtol=8 * EPS)


def test_sigma1_scaling():
    m = SaltModel()
    assert close(m.bending_stiffness, A_DEFAULT, rtol=2 * EPS)
    assert close(A_DEFAULT, 2.058e-28, rtol=1e-3)  # docs/model.md: A = 2.06e-28 J m at 298 K
    assert close(m.scale, 1e-27 / A_DEFAULT, rtol=4 * EPS)
    for eta in (0.0, 1e-3, 0.5):
        assert close(m.sigma1(eta), eq12(eta) * 1e-27 / A_DEFAULT, rtol=8 * EPS)


def test_sigma1_length_unit_cubed():
    a, b = SaltModel(length_unit=1e-9), SaltModel(length_unit=2e-9)
    assert close(b.sigma1(1e-3), 8.0 * a.sigma1(1e-3), rtol=8 * EPS)


def test_negative_sigma_is_allowed():
    m = SaltModel(gamma_max=1e-5)
    eta = 1.0  # ln(1001) * 1e-5 R T = 0.171 N/m > sigma0
    assert m.sigma(eta) < 0 and m.sigma1(eta) < 0
    assert close(m.sigma(eta), eq12(eta, gamma_max=1e-5), rtol=8 * EPS)
    assert close(m.eta_for_sigma1(m.sigma1(eta)), eta, rtol=1e-12)


def test_zero_concentration_gives_sigma0():
    m = SaltModel()
    assert m.sigma(0.0) == 0.072
    assert m.sigma1(0) == 0.072 * m.scale


# -- return types, vectorisation ------------------------------------------------------------

@pytest.mark.parametrize("eta", [1e-3, 1, np.float64(1e-3), np.float32(1e-3), np.array(1e-3)])
def test_scalar_in_float_out(eta):
    m = SaltModel()
    for f in (m.sigma, m.sigma1):
        assert type(f(eta)) is float
    assert type(m.eta_for_sigma1(m.sigma1(eta))) is float


def test_arrays_vectorised():
    m = SaltModel()
    eta = np.array([[0.0, 1e-4], [1e-3, 1e-1]])
    got = m.sigma(eta)
    assert isinstance(got, np.ndarray) and got.shape == (2, 2) and got.dtype == np.float64
    ref = np.array([[eq12(e) for e in row] for row in eta])
    assert close(got, ref, rtol=4 * EPS)
    assert isinstance(m.sigma1([0.0, 1e-3]), np.ndarray)
    back = m.eta_for_sigma1(m.sigma1(eta))
    assert isinstance(back, np.ndarray) and back.shape == (2, 2)


def test_dataarray_keeps_coords():
    m = SaltModel()
    eta = xr.DataArray([0.0, 1e-3, 1e-2], dims="eta", coords={"eta": [0.0, 1e-3, 1e-2]})
    s1 = m.sigma1(eta)
    assert isinstance(s1, xr.DataArray)
    xr.testing.assert_identical(s1.coords.to_dataset(), eta.coords.to_dataset())
    assert close(s1.values, [eq12(e) * m.scale for e in eta.values], rtol=8 * EPS)
    s1 = s1.copy(data=np.append(s1.values[:2], 2 * m.sigma1(0.0)))  # last has no eta
    back = m.eta_for_sigma1(s1)
    assert isinstance(back, xr.DataArray) and back.dims == ("eta",)
    assert close(back.values[:2], eta.values[:2], rtol=1e-9, atol=1e-15)
    assert np.isnan(back.values[2])


def test_dask_dataarray():
    m = SaltModel()
    eta = xr.DataArray(np.linspace(0, 1e-2, 10), dims="eta").chunk(5)
    out = m.sigma1(eta)
    assert out.chunks is not None
    assert close(out.values, m.sigma1(eta.values), rtol=0)


# -- inverse ---------------------------------------------------------------------------------

def test_inverse_closed_form_by_hand():
    m = SaltModel()
    for sigma1 in (0.30, 0.34, 0.3498):
        x = (0.072 - sigma1 * A_DEFAULT / 1e-27) / (1e-6 * R * 298.15)
        ref = (math.exp(x) - 1.0) / 1e3
        assert close(m.eta_for_sigma1(sigma1), ref, rtol=1e-9)


def test_inverse_round_trip_grid():
    m = SaltModel()
    eta = np.concatenate([[0.0], np.logspace(-9, 1, 41)])
    back = m.eta_for_sigma1(m.sigma1(eta))
    assert back[0] == 0.0  # exact: sigma1(0) is sigma0 * scale to the last bit
    # eta is ill-conditioned in sigma1 near 0: absolute tolerance from one ulp of sigma0.
    atol = 16 * EPS * 0.072 / (1e-6 * R * 298.15) * (1 + 1e3 * eta) / 1e3
    assert close(back, eta, rtol=1e-12, atol=atol)


def test_inverse_forward_round_trip():
    m = SaltModel()
    sigma1 = np.linspace(-1.0, m.sigma1(0.0), 7)
    assert close(m.sigma1(m.eta_for_sigma1(sigma1)), sigma1, rtol=1e-12, atol=1e-15)


def test_inverse_nan_without_nonnegative_solution():
    m = SaltModel()
    s0 = m.sigma1(0.0)
    got = m.eta_for_sigma1([s0 * (1 + 1e-9), s0 + 1.0, s0])
    assert np.isnan(got[0]) and np.isnan(got[1]) and got[2] == 0.0
    assert math.isnan(m.eta_for_sigma1(10.0))


@pytest.mark.parametrize("kwargs", [{"gamma_max": 0.0}, {"K": 0.0}])
def test_inverse_flat_isotherm_is_nan(kwargs):
    m = SaltModel(**kwargs)
    assert m.sigma(5.0) == 0.072  # flat
    assert np.all(np.isnan(m.eta_for_sigma1([0.1, m.sigma1(0.0), 1.0])))


def test_inverse_overflow_is_inf_without_warning():
    m = SaltModel()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert m.eta_for_sigma1(-1e6) == math.inf


@settings(max_examples=200, deadline=None)
@given(eta=st.floats(0.0, 10.0),
       sigma0=st.floats(0.01, 0.1),
       gamma_max=st.floats(1e-8, 1e-5),
       K=st.floats(1.0, 1e5),
       temperature=st.floats(250.0, 370.0))
def test_inverse_round_trip_property(eta, sigma0, gamma_max, K, temperature):
    m = SaltModel(sigma0=sigma0, gamma_max=gamma_max, K=K, temperature=temperature)
    s1 = m.sigma1(eta)
    back = m.eta_for_sigma1(s1)
    # Rounding of sigma1 (a few ulp of max(|sigma0|, |sigma|)) maps to eta through
    # d eta / d sigma = (1 + K eta) / (K Gamma_max R T).
    ulps = 16 * EPS * max(abs(sigma0), abs(m.sigma(eta)))
    atol = ulps * (1 + K * eta) / (K * gamma_max * R * temperature)
    assert close(back, eta, rtol=1e-12, atol=atol)


# -- validation ------------------------------------------------------------------------------

BAD_PARAMETERS = [
    ("sigma0", math.nan), ("sigma0", math.inf), ("sigma0", "0.07"), ("sigma0", None),
    ("sigma0", True),
    ("gamma_max", math.nan), ("gamma_max", math.inf), ("gamma_max", "1e-6"),
    ("temperature", 0.0), ("temperature", -5.0), ("temperature", math.inf),
    ("K", -1.0), ("K", math.nan), ("K", 1j),
    ("bending_stiffness", 0.0), ("bending_stiffness", -1e-28), ("bending_stiffness", math.nan),
    ("persistence_length", 0.0), ("persistence_length", -50e-9), ("persistence_length", "50nm"),
    ("length_unit", 0.0), ("length_unit", -1e-9), ("length_unit", math.inf),
]


@pytest.mark.parametrize("name, value", BAD_PARAMETERS)
def test_bad_parameter_raises_naming_it(name, value):
    with pytest.raises(ValueError, match=name):
        SaltModel(**{name: value})


def test_sigma0_any_finite_real_and_zero_ranges_ok():
    SaltModel(sigma0=-0.01, gamma_max=0.0, K=0.0)  # no error


def test_parameters_stored_as_float():
    m = SaltModel(sigma0=np.float32(0.07), K=100, temperature=np.int64(300))
    for f in dataclasses.fields(m):
        assert type(getattr(m, f.name)) is float, f.name


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_SALT.sigma0 = 1.0


@pytest.mark.parametrize("eta", [-1e-12, math.nan, math.inf, [0.0, -1.0], "1e-3", 1j, None,
                                 np.array([1e-3, np.nan])])
def test_bad_eta_raises(eta):
    m = SaltModel()
    for f in (m.sigma, m.sigma1):
        with pytest.raises(ValueError, match="eta"):
            f(eta)


def test_bad_eta_dataarray_raises():
    with pytest.raises(ValueError, match="eta"):
        SaltModel().sigma(xr.DataArray([1e-3, -1e-3], dims="x"))


@pytest.mark.parametrize("sigma1", [math.nan, -math.inf, "0.3", [0.3, math.nan]])
def test_bad_sigma1_raises(sigma1):
    with pytest.raises(ValueError, match="sigma1"):
        SaltModel().eta_for_sigma1(sigma1)


# -- bending stiffness and persistence length ----------------------------------------------

def test_bending_stiffness_follows_temperature():
    m = SaltModel(temperature=310.0)
    assert close(m.bending_stiffness, KB * 310.0 * 50e-9, rtol=2 * EPS)
    assert m.persistence_length == 50e-9


def test_bending_stiffness_from_persistence_length():
    m = SaltModel(persistence_length=45e-9)
    assert close(m.bending_stiffness, KB * 298.15 * 45e-9, rtol=2 * EPS)


def test_explicit_bending_stiffness_derives_persistence_length():
    m = SaltModel(bending_stiffness=2e-28)
    assert m.bending_stiffness == 2e-28
    assert close(m.persistence_length, 2e-28 / (KB * 298.15), rtol=2 * EPS)
    assert close(m.scale, 1e-27 / 2e-28, rtol=2 * EPS)


def test_consistent_pair_accepted_inconsistent_rejected():
    SaltModel(bending_stiffness=KB * 298.15 * 40e-9, persistence_length=40e-9)
    with pytest.raises(ValueError, match="bending_stiffness"):
        SaltModel(bending_stiffness=2e-28, persistence_length=40e-9)


# -- attributes ------------------------------------------------------------------------------

def test_attrs_flat_and_prefixed():
    attrs = SaltModel().attrs()
    assert all(k.startswith("salt_") for k in attrs)
    assert all(isinstance(v, (float, str)) for v in attrs.values())
    assert attrs["salt_K"] == 1e3 and attrs["salt_gamma_max"] == 1e-6
    assert attrs["salt_sigma0"] == 0.072 and attrs["salt_temperature"] == 298.15
    assert attrs["salt_length_unit"] == 1e-9 and attrs["salt_persistence_length"] == 50e-9
    assert close(attrs["salt_bending_stiffness"], A_DEFAULT, rtol=2 * EPS)


@pytest.mark.parametrize("model", [SaltModel(), SaltModel(bending_stiffness=1.7e-28),
                                   SaltModel(sigma0=-0.01, gamma_max=0.0, temperature=273.15,
                                             K=0.0, persistence_length=30e-9,
                                             length_unit=2e-9)])
def test_from_attrs_round_trip(model):
    assert SaltModel.from_attrs(model.attrs()) == model
    # As read back from netCDF: numpy scalars, other global attributes mixed in.
    attrs = {k: (np.float64(v) if isinstance(v, float) else v) for k, v in model.attrs().items()}
    attrs.update(kinkmap_version="0.1.0", history="x")
    assert SaltModel.from_attrs(attrs) == model


def test_from_attrs_missing_key():
    attrs = SaltModel().attrs()
    del attrs["salt_K"]
    with pytest.raises(ValueError, match="salt_K"):
        SaltModel.from_attrs(attrs)


def test_from_attrs_bad_value():
    attrs = SaltModel().attrs()
    attrs["salt_temperature"] = -1.0
    with pytest.raises(ValueError, match="temperature"):
        SaltModel.from_attrs(attrs)


def test_default_salt():
    assert DEFAULT_SALT == SaltModel()
    assert "ILLUSTRATIVE" in SaltModel.__doc__


# ==========================================================================================
# Signed surface excess, the shared SaltLaw interface, and the other laws
# ==========================================================================================

import dataclasses as _dc  # noqa: E402  (kept apart from the 0.1.0 tests above)

from scipy.interpolate import CubicSpline  # noqa: E402

import kinkmap  # noqa: E402
from kinkmap.salt import (  # noqa: E402
    LAWS, SEAWATER, Calibration, LinearSalt, SaltExtrapolationWarning, SaltFitWarning,
    SaltLaw, SeawaterSalt, SharqawySeawaterSalt, TableSalt, ionic_strength, make_salt,
    osf_persistence_length, propagate)

RT25 = R * 298.15


def test_physical_scaling_sigma1_is_4_86_sigma():
    # A = k_B T L_p with L_p = 50 nm, T = 298.15 K, l = 1 nm: sigma1 = 1e-27/A sigma.
    m = SaltModel()
    assert close(m.scale, 1e-27 / (1.380649e-23 * 298.15 * 50e-9), rtol=4 * EPS)
    assert round(m.scale, 2) == 4.86
    assert close(m.sigma1(0.0), 4.8586 * 0.072, rtol=1e-4)       # air-water: 0.35


@pytest.mark.parametrize("gamma_max, direction", [(2e-6, -1), (-4.4e-7, 1), (0.0, 0)])
def test_direction_of_sigma_for_both_signs(gamma_max, direction):
    m = SaltModel(gamma_max=gamma_max, K=2.0)
    eta = np.linspace(0.0, 5.0, 51)
    d = np.diff(m.sigma(eta))
    assert m.direction == direction
    assert np.all(np.sign(d) == direction)
    assert np.all(np.sign(m.dsigma_deta(eta)) == direction)
    ref = [eq12(e, gamma_max=gamma_max, K=2.0) for e in eta]
    assert close(m.sigma(eta), ref, rtol=4 * EPS)


def test_negative_gamma_max_accepted_and_raises_the_tension():
    # 0.1.0 refused gamma_max < 0; a negative surface excess is a tension-raising salt.
    m = SaltModel(gamma_max=-4.4e-7, K=1.93)
    by_hand = 0.072 + 4.4e-7 * RT25 * math.log(1 + 1.93 * 0.5)
    assert close(m.sigma(0.5), by_hand, rtol=4 * EPS)
    assert m.sigma(0.5) > m.sigma(0.0) == 0.072


def test_inverse_for_a_rising_sigma():
    m = SaltModel(gamma_max=-4.4e-7, K=1.93)
    s0 = m.sigma1(0.0)
    for s1 in (s0 * 1.001, s0 * 1.01, s0 * 1.05):
        x = (s1 * A_DEFAULT / 1e-27 - 0.072) / (4.4e-7 * RT25)     # by hand
        assert close(m.eta_for_sigma1(s1), math.expm1(x) / 1.93, rtol=1e-9)
    # below sigma1(0): no eta >= 0 (the tension only rises)
    assert math.isnan(m.eta_for_sigma1(s0 * 0.999))
    assert m.eta_for_sigma1(s0) == 0.0
    eta = np.concatenate([[0.0], np.geomspace(1e-6, 10.0, 30)])
    back = m.eta_for_sigma1(m.sigma1(eta))
    atol = 16 * EPS * 0.08 / (4.4e-7 * RT25) * (1 + 1.93 * eta) / 1.93
    assert close(back, eta, rtol=1e-12, atol=atol)


@settings(max_examples=150, deadline=None)
@given(eta=st.floats(0.0, 10.0), sigma0=st.floats(0.01, 0.1),
       gamma_max=st.floats(-1e-5, -1e-9), K=st.floats(0.1, 1e4))
def test_inverse_round_trip_property_negative_excess(eta, sigma0, gamma_max, K):
    m = SaltModel(sigma0=sigma0, gamma_max=gamma_max, K=K)
    back = m.eta_for_sigma1(m.sigma1(eta))
    ulps = 16 * EPS * max(abs(sigma0), abs(m.sigma(eta)))
    atol = ulps * (1 + K * eta) / (K * abs(gamma_max) * RT25)
    assert close(back, eta, rtol=1e-12, atol=atol)


def test_K_domain_error_names_the_domain():
    with pytest.raises(ValueError, match=r"K must be >= 0 .*1 \+ K\*eta > 0"):
        SaltModel(K=-0.5)


def test_check_sigma_positive_names_the_first_negative_eta():
    m = SaltModel(gamma_max=1e-5)
    zero = math.expm1(0.072 / (1e-5 * RT25)) / 1e3              # sigma = 0, by hand
    assert 0.01 < zero < 0.02
    m.check_sigma_positive([0.0, 1e-3, 0.01])                   # fine
    with pytest.raises(ValueError, match=r"eta = 0\.02 mol/L \(index 3 of eta") as exc:
        m.check_sigma_positive([0.0, 1e-3, 0.01, 0.02, 0.5])
    assert f"{zero:.6g}" in str(exc.value)
    with pytest.raises(ValueError, match=r"eta = 0\.5 mol/L \(index 0"):
        m.check_sigma_positive([0.5, 0.02, 0.0])                # in the order given
    SaltModel(gamma_max=-1e-5).check_sigma_positive(np.geomspace(1e-6, 100, 9))
    with pytest.raises(ValueError, match="eta"):
        m.check_sigma_positive([-1.0])


def test_every_law_is_a_saltlaw_and_registered():
    assert set(LAWS) == {"szyszkowski", "linear", "table", "seawater",
                         "seawater_sharqawy2010"}
    for cls in LAWS.values():
        assert issubclass(cls, SaltLaw) and LAWS[cls.law] is cls
    assert isinstance(DEFAULT_SALT, SaltLaw) and isinstance(SEAWATER, SaltLaw)
    assert SaltModel.scalar_parameters() == ("sigma0", "gamma_max", "temperature", "K",
                                             "bending_stiffness", "persistence_length",
                                             "length_unit")
    assert "eta_points" not in TableSalt.scalar_parameters()


# -- linear increment law ---------------------------------------------------------------

def test_linear_law_by_hand_and_inverse():
    m = LinearSalt(sigma0=0.072, increment=1.6e-3)
    assert close(m.sigma([0.0, 0.5, 2.0]), [0.072, 0.0728, 0.0752], rtol=4 * EPS)
    assert m.direction == 1 and LinearSalt(increment=-1e-3).direction == -1
    assert close(m.dsigma_deta(0.3), 1.6e-3, rtol=0)
    s1 = m.sigma1(0.7)
    assert close(m.eta_for_sigma1(s1), 0.7, rtol=1e-12)
    assert math.isnan(m.eta_for_sigma1(m.sigma1(0.0) * 0.99))   # would need eta < 0
    assert np.all(np.isnan(LinearSalt(increment=0.0).eta_for_sigma1([0.1, 0.35])))
    assert m == LinearSalt.from_attrs(m.attrs())


def test_linear_is_the_dilute_limit_of_eq12():
    sz = SaltModel(gamma_max=-4.4e-7, K=1.93)
    lin = LinearSalt(increment=4.4e-7 * RT25 * 1.93)
    assert close(sz.sigma(1e-6), lin.sigma(1e-6), rtol=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    (dict(increment=math.nan), "increment"), (dict(increment="1e-3"), "increment"),
    (dict(increment=1e-3, sigma0=math.inf), "sigma0"),
    (dict(increment=1e-3, temperature=-3.0), "temperature")])
def test_linear_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        LinearSalt(**kwargs)


def test_linear_needs_increment():
    with pytest.raises(TypeError, match="increment"):
        LinearSalt()


# -- measured table ---------------------------------------------------------------------

STEP_ETA = [0.0, 0.1, 0.2, 0.3, 0.4, 1.0]
STEP_SIGMA = [0.0720, 0.0721, 0.0722, 0.0740, 0.0741, 0.0742]   # monotone with a jump


def test_table_passes_through_its_points_and_is_monotone():
    t = TableSalt(STEP_ETA, STEP_SIGMA)
    assert close(t.sigma(STEP_ETA), STEP_SIGMA, rtol=4 * EPS)
    fine = np.linspace(0.0, 1.0, 4001)
    assert np.all(np.diff(t.sigma(fine)) > 0)
    assert np.all(t.dsigma_deta(fine) >= 0)
    # why PCHIP: a cubic spline through the same points overshoots and turns back
    assert np.any(np.diff(CubicSpline(STEP_ETA, STEP_SIGMA)(fine)) < 0)
    down = TableSalt(STEP_ETA, STEP_SIGMA[::-1])
    assert down.direction == -1 and np.all(np.diff(down.sigma(fine)) < 0)


def test_table_of_a_line_reproduces_the_line():
    eta = [0.0, 0.2, 0.5, 0.9, 1.5]
    t = TableSalt(eta, [0.072 + 1.6e-3 * e for e in eta])
    x = np.linspace(0.0, 1.5, 301)
    assert close(t.sigma(x), 0.072 + 1.6e-3 * x, rtol=1e-14)


def test_table_inverse_round_trip():
    t = TableSalt(STEP_ETA, STEP_SIGMA)
    eta = np.concatenate([STEP_ETA, np.linspace(0.0, 1.0, 97)])
    back = t.eta_for_sigma1(t.sigma1(eta))
    assert close(back, eta, rtol=1e-9, atol=1e-12)
    s = t.sigma1([0.0, 1.0])
    assert np.all(np.isnan(t.eta_for_sigma1([s[0] * 0.999, s[1] * 1.001])))


def test_table_refuses_to_extrapolate():
    t = TableSalt([0.01, 0.5, 1.0], [0.0720, 0.0728, 0.0736])
    for bad in (0.0, 1.5, [0.2, 2.0]):
        with pytest.raises(ValueError, match=r"eta = .* mol/L is outside .*extrapolate=True"):
            t.sigma(bad)
    with pytest.raises(ValueError, match="1.5"):
        t.sigma1([0.5, 1.5])


def test_table_extrapolates_linearly_when_asked():
    t = TableSalt([0.0, 0.5, 1.0], [0.0720, 0.0728, 0.0736], extrapolate=True)
    slope = float(t.dsigma_deta(1.0))
    with pytest.warns(SaltExtrapolationWarning, match="extrapolat"):
        got = t.sigma(2.0)
    assert close(got, 0.0736 + slope * 1.0, rtol=1e-14)
    with pytest.warns(SaltExtrapolationWarning):
        back = t.eta_for_sigma1(t.scale * (0.0736 + slope * 1.0))
    assert close(back, 2.0, rtol=1e-12)


def test_table_dataarray_and_dask():
    t = TableSalt(STEP_ETA, STEP_SIGMA)
    eta = xr.DataArray(np.linspace(0, 1, 10), dims="eta", coords={"eta": np.linspace(0, 1, 10)})
    out = t.sigma1(eta)
    assert isinstance(out, xr.DataArray) and out.dims == ("eta",)
    assert np.array_equal(out.values, t.sigma1(eta.values))
    lazy = t.sigma1(eta.chunk(5))
    assert lazy.chunks is not None and np.array_equal(lazy.values, out.values)
    back = t.eta_for_sigma1(out)
    assert isinstance(back, xr.DataArray) and close(back.values, eta.values, rtol=1e-9,
                                                    atol=1e-12)


@pytest.mark.parametrize("eta, sigma, match", [
    ([0.0], [0.072], "at least 2"),
    ([0.0, 0.1], [0.072], "same length"),
    ([-0.1, 0.1], [0.072, 0.073], r"eta_points\[0\]"),
    ([0.0, 0.2, 0.2], [0.072, 0.073, 0.074], r"strictly increasing; eta_points\[2\]"),
    ([0.0, 0.3, 0.2], [0.072, 0.073, 0.074], "strictly increasing"),
    ([0.0, 0.1, 0.2], [0.072, 0.073, 0.0725], r"strictly monotone.*sigma_points\[2\]"),
    ([0.0, 0.1, 0.2], [0.072, 0.072, 0.073], r"sigma_points\[1\]"),
    ([0.0, math.nan], [0.072, 0.073], "finite"),
    ([0.0, 0.1], [0.072, math.inf], "sigma_points"),
    ("abc", [0.072], "eta_points"),
    ([[0.0, 0.1]], [[0.072, 0.073]], "1-D"),
])
def test_table_bad_input(eta, sigma, match):
    with pytest.raises(ValueError, match=match):
        TableSalt(eta, sigma)


def test_table_bad_flags():
    with pytest.raises(ValueError, match="extrapolate"):
        TableSalt([0, 1], [0.072, 0.073], extrapolate="yes")
    with pytest.raises(ValueError, match="source"):
        TableSalt([0, 1], [0.072, 0.073], source=3)


def test_table_from_csv(tmp_path):
    p = tmp_path / "nacl.csv"
    p.write_text("# made-up numbers for the test\neta_mM,sigma_mNm\n0,72.0\n500,72.8\n1000,73.6\n")
    t = TableSalt.from_csv(p, eta_unit="mmol/L", sigma_unit="mN/m", source="test")
    assert close(t.eta_points, [0.0, 0.5, 1.0], rtol=EPS)
    assert close(t.sigma_points, [0.072, 0.0728, 0.0736], rtol=2 * EPS)
    assert t.source == "test"
    with pytest.raises(ValueError, match="eta_unit"):
        TableSalt.from_csv(p, eta_unit="M")
    with pytest.raises(ValueError, match="sigma_unit"):
        TableSalt.from_csv(p, sigma_unit="dyn/cm")
    (tmp_path / "bad.csv").write_text("a,b,c\n1,2,3\n4,5,6\n")
    with pytest.raises(ValueError, match="2 columns"):
        TableSalt.from_csv(tmp_path / "bad.csv")
    (tmp_path / "text.csv").write_text("a,b\nx,y\n")
    with pytest.raises(ValueError, match="numeric"):
        TableSalt.from_csv(tmp_path / "text.csv")


# -- seawater (Sharqawy, Lienhard and Zubair 2010, Eq. 28) -------------------------------

A1, A2, A3 = 2.2637334337e-4, 9.4579521377e-3, 3.3104954843e-2   # as published


def sigma_water(T):
    """IAPWS 1994, by hand."""
    tau = 1 - T / 647.096
    return 0.2358 * tau ** 1.256 * (1 - 0.625 * tau)


def test_seawater_pure_water_against_iapws_table():
    # IAPWS (1994) tabulates 71.97 mN/m at 25 C and 75.65 mN/m at 0.01 C.
    assert round(SharqawySeawaterSalt(temperature=298.15).sigma(0.0) * 1e3, 2) == 71.97
    assert round(SharqawySeawaterSalt(temperature=273.16).sigma(0.0) * 1e3, 2) == 75.65
    # (and at 25 C and 50 C for the default law, Nayar et al., whose range starts at 1 C)
    assert round(SeawaterSalt(temperature=298.15).sigma(0.0) * 1e3, 2) == 71.97
    assert round(SeawaterSalt(temperature=323.15).sigma(0.0) * 1e3, 2) == 67.94


@pytest.mark.parametrize("T, eta", [(298.15, 0.6), (273.15, 0.1), (313.15, 0.3), (290.0, 0.0)])
def test_seawater_eq28_by_hand(T, eta):
    S = eta * 58.443 / 1.0                                       # g/kg
    ref = sigma_water(T) * (1 + (A1 * (T - 273.15) + A2) * math.log(1 + A3 * S))
    m = SharqawySeawaterSalt(temperature=T)
    assert close(m.sigma(eta), ref, rtol=8 * EPS)
    assert close(m.salinity(eta), S, rtol=EPS)


def test_seawater_is_eq12_with_negative_excess():
    sw = SharqawySeawaterSalt()
    sz = sw.szyszkowski()
    assert isinstance(sz, SaltModel)
    assert close(sz.gamma_max, -sigma_water(298.15) * (A1 * 25 + A2) / RT25, rtol=1e-12)
    assert round(sz.gamma_max, 9) == -4.39e-7 and round(sz.K, 3) == 1.935
    eta = np.linspace(0.0, 0.68, 35)
    assert close(sz.sigma(eta), sw.sigma(eta), rtol=4 * EPS)
    assert sw.direction == 1 and np.all(np.diff(sw.sigma(eta)) > 0)
    assert sz.bending_stiffness == sw.bending_stiffness


def test_seawater_validity_range():
    sw = SharqawySeawaterSalt()
    assert close(sw.eta_valid[1], 40.0 / 58.443, rtol=EPS)
    sw.sigma(40.0 / 58.443)
    with pytest.raises(ValueError, match=r"eta = 0\.7 mol/L is outside .*S <= 40 g/kg"):
        sw.sigma([0.1, 0.7])
    for T in (272.0, 314.0, 25.0):
        with pytest.raises(ValueError, match=r"temperature = .* K is outside .*0-40 C"):
            SharqawySeawaterSalt(temperature=T)
    with pytest.warns(SaltExtrapolationWarning, match="temperature"):
        hot = SharqawySeawaterSalt(temperature=330.0, extrapolate=True)
    with pytest.warns(SaltExtrapolationWarning, match="eta"):
        hot.sigma(1.0)
    with pytest.raises(ValueError, match="critical temperature"):
        SharqawySeawaterSalt(temperature=700.0, extrapolate=True)
    for cls in (SeawaterSalt, SharqawySeawaterSalt):
        for name in ("density", "molar_mass"):
            with pytest.raises(ValueError, match=name):
                cls(**{name: 0.0})


@pytest.mark.parametrize("cls", [SeawaterSalt, SharqawySeawaterSalt])
def test_seawater_inverse(cls):
    sw = cls()
    eta = np.linspace(0.0, sw.eta_valid[1], 18)
    assert close(sw.eta_for_sigma1(sw.sigma1(eta)), eta, rtol=1e-11, atol=1e-13)
    top = sw.sigma1(sw.eta_valid[1])
    assert math.isnan(sw.eta_for_sigma1(top * 1.0001))         # beyond the top salinity
    assert math.isnan(sw.eta_for_sigma1(sw.sigma1(0.0) * 0.999))
    wide = cls(extrapolate=True)
    assert math.isfinite(wide.eta_for_sigma1(top * 1.0001))


def test_seawater_package_data_is_the_published_correlation():
    from kinkmap.salt.seawater import _seawater_data

    data = _seawater_data("sharqawy2010")
    assert data["coefficients"] == {"a1": A1, "a2": A2, "a3": A3}
    assert data["doi"] == "10.5004/dwt.2010.1079" and "Eq. 28" in data["citation"]
    assert data["validity"]["salinity_max"] == 40.0
    assert "10.5004/dwt.2010.1079" in SharqawySeawaterSalt().citation
    assert SEAWATER == SeawaterSalt() and SEAWATER.law == "seawater"


# -- the direction of the concentration effect on kinks --------------------------------

@pytest.mark.parametrize("gamma_max, kinks_above", [(-1e-6, True), (1e-6, False)])
def test_direction_of_the_kink_transition(gamma_max, kinks_above):
    """sigma1(eta) = sigma1*(D) solved by brentq on the forward law (not by
    eta_for_sigma1): a tension-raising salt kinks ABOVE eta_c, a surfactant BELOW it."""
    from scipy.optimize import brentq

    D, c = 0.5, 0.01
    crit = float(kinkmap.boundary(D, c=c).sigma1_critical)
    salt = SaltModel(sigma0=0.008 if gamma_max < 0 else 0.010, gamma_max=gamma_max, K=10.0)
    eta_c = brentq(lambda e: salt.sigma1(e) - crit, 0.0, 1.0, xtol=1e-15, rtol=1e-14)
    assert close(salt.eta_for_sigma1(crit), eta_c, rtol=1e-10)
    below = kinkmap.orbit(D, salt.sigma1(eta_c * 0.999), c=c).regime == "kink"
    above = kinkmap.orbit(D, salt.sigma1(eta_c * 1.001), c=c).regime == "kink"
    assert (above, below) == ((True, False) if kinks_above else (False, True))


# -- calibration ----------------------------------------------------------------------

FIT_ETA = np.geomspace(1e-4, 1.0, 20)
TRUE = SaltModel(sigma0=0.072, gamma_max=2e-6, K=500.0)


@pytest.mark.parametrize("truth, eta", [
    (TRUE, FIT_ETA),
    (SaltModel(sigma0=0.0719, gamma_max=-4.4e-7, K=1.93), np.linspace(0.0, 5.0, 12)),
    (SaltModel(sigma0=0.05, gamma_max=3e-6, temperature=310.0, K=2e4),
     np.geomspace(1e-6, 1e-2, 15))])
def test_fit_recovers_parameters_from_exact_data(truth, eta):
    with warnings.catch_warnings():
        warnings.simplefilter("error", SaltFitWarning)
        m = SaltModel.fit(eta, truth.sigma(eta), temperature=truth.temperature)
    for name in ("sigma0", "gamma_max", "K"):
        assert close(getattr(m, name), getattr(truth, name), rtol=1e-8), name
    assert m.fitted_parameters == ("sigma0", "gamma_max", "K")
    assert m.covariance.shape == (3, 3) and m.calibration.identifiable
    assert m.temperature == truth.temperature and m.bending_stiffness == truth.bending_stiffness


def test_fit_covers_the_truth_at_the_nominal_rate():
    rng = np.random.default_rng(20240610)
    noise, n = 3e-4, 300
    hits = np.zeros(3)
    hits_t = np.zeros(3)
    for _ in range(n):
        y = TRUE.sigma(FIT_ETA) + rng.normal(0.0, noise, FIT_ETA.size)
        for err, tally in ((noise, hits), (None, hits_t)):
            m = SaltModel.fit(FIT_ETA, y, err)
            assert m.calibration.identifiable
            iv = m.calibration.interval(0.95)
            tally += [iv[k][0] <= getattr(TRUE, k) <= iv[k][1]
                      for k in ("sigma0", "gamma_max", "K")]
    # binomial sd at n = 300 is 0.0126: [0.90, 0.99] is about 4 sd either side
    assert np.all((hits / n >= 0.90) & (hits / n <= 0.99)), hits / n
    assert np.all((hits_t / n >= 0.90) & (hits_t / n <= 0.99)), hits_t / n


def test_fit_flags_the_near_linear_regime():
    rng = np.random.default_rng(7)
    eta = np.linspace(0.0, 1e-4, 20)                            # K eta <= 0.05
    y = TRUE.sigma(eta) + rng.normal(0.0, 2e-5, eta.size)
    with pytest.warns(SaltFitWarning, match=r"not identifiable.*corr\(gamma_max, K\)"):
        m = SaltModel.fit(eta, y, 2e-5)
    assert not m.calibration.identifiable
    assert any("corr(gamma_max, K)" in p for p in m.calibration.problems)
    assert "not identifiable" in m.calibration.summary() and "+-" not in m.calibration.summary()
    # the slope is what the data determine
    with warnings.catch_warnings():
        warnings.simplefilter("error", SaltFitWarning)
        lin = LinearSalt.fit(eta, y, 2e-5)
    slope = -TRUE.gamma_max * RT25 * TRUE.K
    assert abs(lin.increment - slope) < 4 * lin.calibration.stderr[1]


def test_near_linear_flag_is_not_a_lucky_draw():
    eta = np.linspace(0.0, 1e-4, 20)
    flagged = 0
    for seed in range(40):
        y = TRUE.sigma(eta) + np.random.default_rng(seed).normal(0.0, 2e-5, eta.size)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SaltFitWarning)
            flagged += not SaltModel.fit(eta, y, 2e-5).calibration.identifiable
    assert flagged >= 36                      # ~98 % are; the profile check does most


def test_linear_fit_matches_ordinary_least_squares_by_hand():
    rng = np.random.default_rng(3)
    eta = np.linspace(0.0, 2.0, 15)
    y = 0.072 + 1.6e-3 * eta + rng.normal(0.0, 5e-5, eta.size)
    m = LinearSalt.fit(eta, y)
    X = np.column_stack([np.ones_like(eta), eta])
    beta = np.linalg.solve(X.T @ X, X.T @ y)
    res = y - X @ beta
    cov = (res @ res) / (eta.size - 2) * np.linalg.inv(X.T @ X)
    assert close([m.sigma0, m.increment], beta, rtol=1e-10)
    assert close(m.covariance, cov, rtol=1e-8, atol=1e-30)
    assert m.calibration.dof == 13 and not m.calibration.absolute_sigma
    m_abs = LinearSalt.fit(eta, y, 5e-5)
    assert close(m_abs.covariance, 5e-5 ** 2 * np.linalg.inv(X.T @ X), rtol=1e-8, atol=1e-30)


def test_fitted_model_round_trips_with_its_covariance(tmp_path):
    rng = np.random.default_rng(5)
    m = SaltModel.fit(FIT_ETA, TRUE.sigma(FIT_ETA) + rng.normal(0, 3e-4, 20), 3e-4)
    ds = xr.Dataset(attrs=m.attrs())
    ds.to_netcdf(tmp_path / "fit.nc")
    with xr.open_dataset(tmp_path / "fit.nc") as back_ds:
        back = SaltLaw.from_attrs(back_ds.attrs)
    assert back == m and isinstance(back, SaltModel)
    assert np.array_equal(back.covariance, m.covariance)
    assert back.fitted_parameters == m.fitted_parameters
    assert back.calibration.problems == () and back.calibration.absolute_sigma
    assert _dc.replace(m, length_unit=2e-9).calibration is None   # a changed model
    with pytest.raises(ValueError):
        m.covariance[0, 0] = 1.0                                 # read-only


def test_calibration_problems_round_trip():
    rng = np.random.default_rng(7)
    eta = np.linspace(0.0, 1e-4, 20)
    with pytest.warns(SaltFitWarning):
        m = SaltModel.fit(eta, TRUE.sigma(eta) + rng.normal(0.0, 2e-5, 20), 2e-5)
    back = Calibration.from_attrs(m.attrs())
    assert back.problems == m.calibration.problems and not back.identifiable


@pytest.mark.parametrize("kwargs, match", [
    (dict(eta=[0.0, 0.1, 0.2], sigma=[0.07, 0.07]), "same length"),
    (dict(eta=[-0.1, 0.1, 0.2, 0.3], sigma=[0.07] * 4), r"eta\[0\]"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07, 0.07, math.nan, 0.07]), "sigma"),
    (dict(eta=[0.0, 0.1, 0.1, 0.1], sigma=[0.07] * 4), "3 distinct"),
    (dict(eta=[0.0, 0.1, 0.2], sigma=[0.07, 0.069, 0.068]), "degree of freedom"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, sigma_err=0.0), "sigma_err must be > 0"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, sigma_err=[1e-4, -1e-4, 1e-4, 1e-4]),
     r"sigma_err\[1\]"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, absolute_sigma=True), "needs sigma_err"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, absolute_sigma="no"), "absolute_sigma"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, temperature=0.0), "temperature"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, correlation_limit=1.0),
     "correlation_limit"),
    (dict(eta=[0.0, 0.1, 0.2, 0.3], sigma=[0.07] * 4, lenght_unit=1e-9),
     "did you mean 'length_unit'"),
])
def test_fit_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SaltModel.fit(**kwargs)


def test_linear_fit_bad_input():
    with pytest.raises(ValueError, match="2 distinct"):
        LinearSalt.fit([0.1, 0.1, 0.1], [0.07, 0.071, 0.072])


# -- propagation -----------------------------------------------------------------------

def _noisy_fit(seed=11):
    rng = np.random.default_rng(seed)
    return SaltModel.fit(FIT_ETA, TRUE.sigma(FIT_ETA) + rng.normal(0, 2e-4, 20), 2e-4)


@pytest.mark.parametrize("eta_at", [1e-3, 0.05, 0.5])
def test_eta_stderr_implicit_against_delta_and_sampling(eta_at):
    m = _noisy_fit()
    s1 = m.sigma1(eta_at)
    implicit = m.eta_for_sigma1_stderr(s1)
    delta = propagate(m, lambda mm: mm.eta_for_sigma1(s1))
    sampled = propagate(m, lambda mm: mm.eta_for_sigma1(s1), method="sampling",
                        samples=4000, seed=1)
    assert delta.method == "delta" and sampled.method == "sampling"
    assert close(delta.value, eta_at, rtol=1e-10)
    assert close(delta.stderr, implicit, rtol=1e-5)
    # sampling: Monte Carlo error of a standard deviation ~ 1/sqrt(2 n) = 1.1 %
    assert close(sampled.stderr, implicit, rtol=0.05)
    assert sampled.samples + sampled.rejected == 4000


def test_eta_stderr_linear_by_hand():
    m = LinearSalt.fit(np.linspace(0, 2, 10), 0.072 + 1.6e-3 * np.linspace(0, 2, 10)
                       + np.random.default_rng(2).normal(0, 5e-5, 10), 5e-5)
    s1 = m.sigma1(1.2)
    # eta = (sigma - sigma0) / increment: gradient (-1/inc, -eta/inc)
    g = np.array([-1.0 / m.increment, -1.2 / m.increment])
    assert close(m.eta_for_sigma1_stderr(s1), math.sqrt(g @ m.covariance @ g), rtol=1e-9)
    assert np.isnan(m.eta_for_sigma1_stderr([m.sigma1(0.0) * 0.9]))[0]


def test_propagate_array_valued():
    m = _noisy_fit()
    s1 = m.sigma1(np.array([1e-3, 0.5]))
    p = propagate(m, lambda mm: mm.eta_for_sigma1(s1))
    assert p.stderr.shape == (2,)
    assert close(p.stderr, m.eta_for_sigma1_stderr(s1), rtol=1e-5)


def test_propagate_bad_input():
    with pytest.raises(ValueError, match="no covariance"):
        propagate(SaltModel(), lambda m: m.sigma(0.1))
    with pytest.raises(ValueError, match="no covariance"):
        SaltModel().eta_for_sigma1_stderr(0.3)
    m = _noisy_fit()
    with pytest.raises(ValueError, match="method"):
        propagate(m, lambda mm: mm.sigma(0.1), method="montecarlo")
    with pytest.raises(ValueError, match="samples"):
        propagate(m, lambda mm: mm.sigma(0.1), method="sampling", samples=1)
    with pytest.raises(ValueError, match="step"):
        propagate(m, lambda mm: mm.sigma(0.1), step=0.0)


# -- attributes and construction from a table --------------------------------------------

@pytest.mark.parametrize("model", [
    SaltModel(gamma_max=-4.4e-7, K=1.93), LinearSalt(increment=1.6e-3, length_unit=2e-9),
    TableSalt(STEP_ETA, STEP_SIGMA, source="made-up test data", extrapolate=True),
    SeawaterSalt(temperature=283.15, density=1.02), SEAWATER,
    SharqawySeawaterSalt(temperature=283.15, density=1.02)])
def test_every_model_round_trips_through_attrs_and_netcdf(model, tmp_path):
    attrs = model.attrs()
    assert attrs["salt_law"] == model.law and "salt_model" in attrs and "salt_units" in attrs
    assert SaltLaw.from_attrs(attrs) == model
    assert type(model).from_attrs(attrs) == model
    xr.Dataset(attrs=attrs).to_netcdf(tmp_path / "m.nc")
    with xr.open_dataset(tmp_path / "m.nc") as ds:
        assert SaltLaw.from_attrs(ds.attrs) == model


def test_from_attrs_of_maps_before_salt_law():
    attrs = SaltModel(K=250.0).attrs()
    del attrs["salt_law"]
    assert SaltLaw.from_attrs(attrs) == SaltModel(K=250.0)


def test_from_attrs_wrong_or_unknown_law():
    with pytest.raises(ValueError, match="'table' salt model .*SaltLaw.from_attrs"):
        SaltModel.from_attrs(TableSalt(STEP_ETA, STEP_SIGMA).attrs())
    attrs = SaltModel().attrs()
    attrs["salt_law"] = "szyszkowsky"
    with pytest.raises(ValueError, match="did you mean 'szyszkowski'"):
        SaltLaw.from_attrs(attrs)


def test_make_salt():
    assert make_salt({}) == SaltModel()
    assert make_salt({"gamma_max": 2.9e-6}) == SaltModel(gamma_max=2.9e-6)
    assert make_salt({"model": "linear", "increment": 1e-3}) == LinearSalt(increment=1e-3)
    assert make_salt({"model": "seawater", "temperature": 283.15}) == SeawaterSalt(
        temperature=283.15)
    t = make_salt({"model": "table", "eta": [0.0, 1.0], "sigma": [0.072, 0.0736]})
    assert t == TableSalt((0.0, 1.0), (0.072, 0.0736))


def test_make_salt_from_csv(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("eta,sigma\n0,72.0\n1,73.6\n")
    t = make_salt({"model": "table", "file": str(p), "sigma_unit": "mN/m"})
    assert close(t.sigma_points, [0.072, 0.0736], rtol=2 * EPS)


@pytest.mark.parametrize("spec, match", [
    ({"model": "langmuir"}, "unknown salt model 'langmuir'"),
    ({"model": "lineal", "increment": 1e-3}, "did you mean 'linear'"),
    ({"model": "linear", "incrment": 1e-3}, "did you mean 'increment'"),
    ({"model": "linear"}, "needs increment"),
    ({"model": "table", "eta": [0, 1]}, "needs eta and sigma"),
    ({"model": "table", "eta": [0, 1], "eta_points": [0, 1], "sigma": [1, 2]}, "not both"),
    ({"model": "seawater", "temperature": 370.0}, "temperature"),            # > 92 C
    ({"model": "seawater_sharqawy2010", "temperature": 350.0}, "temperature"),  # > 40 C
    ({"gama_max": 1e-6}, "did you mean 'gamma_max'"),
    ([1, 2], "table of parameters"),
])
def test_make_salt_bad_input(spec, match):
    with pytest.raises(ValueError, match=match):
        make_salt(spec)


# -- Odijk-Skolnick-Fixman ----------------------------------------------------------------

def test_ionic_strength():
    assert ionic_strength(0.1) == pytest.approx(0.1, rel=1e-15)
    assert ionic_strength(0.1, charges=(2, -1)) == pytest.approx(0.3, rel=1e-15)  # MgCl2
    assert ionic_strength(0.1, charges=(2, -2)) == pytest.approx(0.4, rel=1e-15)  # MgSO4
    assert ionic_strength(0.1, charges=(3, -2)) == pytest.approx(1.5, rel=1e-15)  # M2X3
    assert ionic_strength(0.2, charges=(1, 2, -1), stoichiometry=(1, 1, 3)) == \
        pytest.approx(0.2 * 0.5 * (1 + 4 + 3), rel=1e-15)
    assert np.allclose(ionic_strength([0.0, 1.0]), [0.0, 1.0])


@pytest.mark.parametrize("kwargs, match", [
    (dict(concentration=-1.0), "concentration"),
    (dict(concentration=0.1, charges=(1, 1)), "both signs"),
    (dict(concentration=0.1, charges=(1.5, -1)), "integers"),
    (dict(concentration=0.1, charges=(1, -1, 2)), "stoichiometry"),
    (dict(concentration=0.1, charges=(2, -1), stoichiometry=(1, 1)), "not neutral"),
    (dict(concentration=0.1, charges=(2, -1), stoichiometry=(1, 0)), "positive integers"),
])
def test_ionic_strength_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ionic_strength(**kwargs)


def test_osf_constant_from_first_principles():
    # L_OSF = 1 / (4 kappa_D^2 l_B), kappa_D^2 = 8 pi l_B N_A I, l_B = e^2/(4 pi eps0 epsr kT)
    e, eps0, NA = 1.602176634e-19, 8.8541878128e-12, 6.02214076e23
    l_B = e ** 2 / (4 * math.pi * eps0 * 78.4 * KB * 298.15)        # water, 25 C
    assert 0.71e-9 < l_B < 0.72e-9
    L_1M = 1.0 / (4.0 * 8.0 * math.pi * l_B * NA * 1e3 * l_B)       # I = 1 mol/L = 1e3 mol/m^3
    assert close(L_1M, 0.0324e-9, rtol=0.01)
    assert close(osf_persistence_length(0.01), 50e-9 + 3.24e-9, rtol=1e-12)
    assert close(osf_persistence_length([0.1, 1.0], bare=45e-9),
                 [45e-9 + 0.324e-9, 45e-9 + 0.0324e-9], rtol=1e-12)
    for bad in (0.0, -0.1, math.nan):
        with pytest.raises(ValueError, match="ionic_strength"):
            osf_persistence_length(bad)
    with pytest.raises(ValueError, match="bare"):
        osf_persistence_length(0.1, bare=0.0)
