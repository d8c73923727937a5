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
    assert close(A_DEFAULT, 2.058e-28, rtol=1e-3)  # docs/model.md: A ~ 2.1e-28 J m at 298 K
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
