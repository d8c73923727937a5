"""Tests for kinkmap.sweep: labels, attributes, NaN bookkeeping, outputs=, methods, salt.

Expected names, orders and codes are written out here rather than imported, so that a
change in the package shows up as a failure. Values are checked against independent
computations (Eq. 11 and Eq. 12 restated with numpy/math) or against other code paths
of the package at the level of bitwise identity (a subset of a sweep is the sweep).
"""

import importlib
import inspect
import math

import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap import SaltModel, sweep

sweep_module = importlib.import_module("kinkmap.sweep")   # kinkmap.sweep is the function

REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
OSC, KINK, EQUI, SEP, UNRES, INVALID = range(6)
EBM_STATUS = ("valid", "omega_sq_nonpositive", "J_positive", "orbit_not_crossing_zero",
              "orbit_kinks", "degenerate_orbit")
# documented order of dimensions, outer to inner
ORDER = ("r", "J", "c", "sigma0", "gamma_max", "temperature", "K", "bending_stiffness",
         "persistence_length", "length_unit", "sigma1", "eta", "D")
DEFAULT_VARS = ["regime", "kink", "omega", "s_kink", "kappa_max", "kappa_min"]
R_GAS = 8.314462618
K_B = 1.380649e-23

D_AX = np.linspace(0.05, 0.95, 7)
S_AX = np.linspace(-0.02, 0.08, 6)


def data_equal(a, b):
    """Bitwise equality of two arrays, NaN positions included."""
    a, b = np.asarray(a), np.asarray(b)
    return (a.dtype == b.dtype and a.shape == b.shape
            and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))


def sigma1_eq12(eta, *, sigma0=0.072, gamma_max=1e-6, temperature=298.15, K=1e3,
                persistence_length=50e-9, length_unit=1e-9, bending_stiffness=None):
    """Eq. 12 restated: sigma1 = (sigma0 - Gamma R T ln(1 + K eta)) l^3 / A, A = k_B T L_p."""
    A = K_B * temperature * persistence_length if bending_stiffness is None else bending_stiffness
    sigma = sigma0 - gamma_max * R_GAS * temperature * np.log1p(K * np.asarray(eta, float))
    return sigma * length_unit ** 3 / A


# ----------------------------------------------------------------------- dimensions
@pytest.mark.parametrize("kwargs, dims", [
    (dict(D=D_AX, sigma1=S_AX), ("sigma1", "D")),
    (dict(sigma1=S_AX, D=D_AX, c=[0.0, 0.01]), ("c", "sigma1", "D")),
    (dict(D=D_AX, r=[0.9, 1.0], sigma1=0.01, J=[0.0, 0.01]), ("r", "J", "D")),
    (dict(c=[0.0, 0.01], D=0.5, sigma1=S_AX), ("c", "sigma1")),
    (dict(D=D_AX, sigma1=0.01, c=0.01), ("D",)),
    (dict(D=D_AX, eta=[0.0, 1e-3, 1e-2], sigma0=[0.01, 0.02]), ("sigma0", "eta", "D")),
    (dict(eta=[0.0, 1e-3], K=[1e2, 1e3], D=D_AX, temperature=[290.0, 300.0], c=[0.0, 0.1],
          salt=SaltModel()), ("c", "temperature", "K", "eta", "D")),
    (dict(D=D_AX, eta=1e-3, length_unit=[1e-9, 2e-9], salt=SaltModel()), ("length_unit", "D")),
])
def test_dimension_order(kwargs, dims):
    ds = sweep(**kwargs, outputs=["kink", "omega"])
    assert tuple(ds.dims) == dims
    assert dims == tuple(d for d in ORDER if d in dims)       # the documented order
    assert ds.attrs["dims_order"] == " ".join(dims)
    for name in ("kink", "omega"):
        assert ds[name].dims == dims
        assert ds[name].shape == tuple(np.size(kwargs[d]) for d in dims)
    for d in dims:
        np.testing.assert_array_equal(ds[d].values, np.asarray(kwargs[d], float))


def test_scalars_become_scalar_coordinates():
    ds = sweep(D=D_AX, sigma1=0.03, c=0.01, J=0.002, r=0.9)
    assert tuple(ds.dims) == ("D",)
    for name, value in dict(sigma1=0.03, c=0.01, J=0.002, r=0.9).items():
        assert ds[name].ndim == 0 and ds[name].item() == value
        assert name in ds.coords and name not in ds.dims
    # all scalars: a 0-d dataset
    ds0 = sweep(D=0.5, sigma1=0.01)
    assert ds0.sizes == {} and ds0.regime.item() == OSC and ds0.D.item() == 0.5


def test_scalar_point_equals_grid_point():
    grid = sweep(D=D_AX, sigma1=S_AX, c=0.01)
    one = sweep(D=D_AX[3], sigma1=S_AX[2], c=0.01)
    for v in DEFAULT_VARS:
        assert data_equal(grid[v].values[2, 3], one[v].values), v


# ----------------------------------------------------------------------- attributes
def _check_cf(ds):
    for name, var in ds.variables.items():
        assert isinstance(var.attrs.get("long_name"), str) and var.attrs["long_name"], name
        assert isinstance(var.attrs.get("units"), str) and var.attrs["units"], name


@pytest.mark.parametrize("kwargs", [
    dict(D=D_AX, sigma1=S_AX),
    dict(D=D_AX, sigma1=S_AX, method="ebm", outputs=["regime", "omega", "ebm_status",
                                                     "kappa_max"]),
    dict(D=D_AX, sigma1=S_AX, method=["exact", "rk4", "ebm"], c=[0.0, 0.01]),
    dict(D=D_AX, eta=[0.0, 1e-3], sigma0=[0.01, 0.02], outputs=["regime", "kink", "period",
                                                                "rel_error"]),
])
def test_units_and_long_name_everywhere(kwargs):
    _check_cf(sweep(**kwargs))


def test_flag_attributes_and_dtypes():
    ds = sweep(D=D_AX, sigma1=S_AX, method=["exact", "ebm"])
    for name in ("regime_exact", "regime_ebm"):
        attrs = ds[name].attrs
        assert ds[name].dtype == np.int8
        assert attrs["flag_values"].dtype == np.int8
        np.testing.assert_array_equal(attrs["flag_values"], np.arange(6))
        assert attrs["flag_meanings"] == " ".join(REGIMES)
    st = ds["ebm_status_ebm"]
    assert st.dtype == np.int8
    np.testing.assert_array_equal(st.attrs["flag_values"], np.arange(len(EBM_STATUS)))
    assert st.attrs["flag_meanings"].split() == list(EBM_STATUS)
    for name, var in ds.data_vars.items():
        if name.startswith("kink"):
            assert var.dtype == bool, name
        elif not (name.startswith("regime") or name.startswith("ebm_status")):
            assert var.dtype == np.float64, name
            assert "nan_reason" in var.attrs, name


def test_global_attributes():
    ds = sweep(D=D_AX, sigma1=S_AX, c=0.01, method=["exact", "rk4", "ebm"], rtol=1e-10,
               h=0.02, variant="published")
    a = ds.attrs
    assert a["kinkmap_version"] == kinkmap.__version__
    assert a["methods"] == "exact rk4 ebm"
    assert a["option_exact_rtol"] == 1e-10
    assert a["option_rk4_h"] == 0.02
    assert a["option_rk4_s_max"] == 2000.0           # defaults recorded too
    assert a["option_ebm_variant"] == "published"
    assert a["Conventions"].startswith("CF-")
    hist = a["history"]
    assert "\n" not in hist and kinkmap.__version__ in hist and "sweep(" in hist
    assert "method=exact,rk4,ebm" in hist
    assert not any(k.startswith("salt_") for k in a)   # no salt model used
    assert "sigma_negative_points" not in a
    # per-method variables carry their method
    assert ds.omega_rk4.attrs["method"] == "rk4"
    assert ds.omega_rel_error_ebm.attrs["method"] == "ebm"


def test_salt_attributes():
    salt = SaltModel(sigma0=0.03, K=500.0, temperature=300.0)
    ds = sweep(D=D_AX, eta=[0.0, 1e-3, 1e-2], salt=salt)
    a = ds.attrs
    for field in ("sigma0", "gamma_max", "temperature", "K", "bending_stiffness",
                  "persistence_length", "length_unit"):
        assert a[f"salt_{field}"] == getattr(salt, field), field
    assert "salt_model" in a
    assert SaltModel.from_attrs(a) == salt
    assert a["sigma_negative_points"] == 0


def test_ebm_nan_reason_names_its_regime():
    ds = sweep(D=D_AX, sigma1=S_AX, method="ebm", outputs=["kappa_max", "s_kink"])
    assert "oscillation" in ds.kappa_max.attrs["nan_reason"]
    assert "oscillation" not in sweep(D=D_AX, sigma1=S_AX, outputs=["kappa_max"]
                                      ).kappa_max.attrs["nan_reason"]


# ----------------------------------------------------------------------- NaN bookkeeping
# A grid through every regime: invalid D (0, >= 1/r), a separatrix (sigma1 = 0, J = 0,
# D^2 = 4c: D = 0.5, c = 0.0625) and an equilibrium (f(D) = 0: D = 0.5, c = D^2/2).
NAN_GRID = dict(D=np.array([-0.9, -0.5, -0.1, 0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0, 1.3]),
                sigma1=np.array([-0.05, 0.0, 0.02, 0.04, 0.06, 0.2]),
                c=np.array([-0.05, 0.0, 0.0625, 0.125, 0.3]), J=np.array([0.0, 0.01]))


def _invalid_mask(ds):
    D, J = ds.D, ds.J
    r = ds.r
    mask = (D == 0) | (r * abs(D) >= 1) | (J < 0) | (r <= 0)
    return mask.broadcast_like(ds.regime).transpose(*ds.regime.dims).values


def test_nan_explained_exact():
    ds = sweep(**NAN_GRID, outputs=DEFAULT_VARS + ["period", "rel_error"])
    reg = ds.regime.values
    present = set(np.unique(reg))
    assert {OSC, KINK, EQUI, SEP, INVALID} <= present, present
    assert UNRES not in present
    np.testing.assert_array_equal(reg == INVALID, _invalid_mask(ds))
    np.testing.assert_array_equal(ds.kink.values, reg == KINK)
    om = ds.omega.values
    np.testing.assert_array_equal(np.isfinite(om), (reg == OSC) | (reg == SEP))
    assert np.all(om[reg == SEP] == 0.0) and np.all(om[reg == OSC] > 0.0)
    per = ds.period.values
    assert np.all(np.isinf(per[reg == SEP]))
    np.testing.assert_array_equal(np.isfinite(per), reg == OSC)
    np.testing.assert_array_equal(np.isnan(per), ~np.isin(reg, [OSC, SEP]))
    sk = ds.s_kink.values
    np.testing.assert_array_equal(np.isfinite(sk), reg == KINK)
    assert np.all(sk[reg == KINK] > 0)
    for v in ("kappa_max", "kappa_min"):
        np.testing.assert_array_equal(np.isfinite(ds[v].values), reg != INVALID)
    np.testing.assert_array_equal(np.isfinite(ds.rel_error.values), reg != INVALID)
    # the separatrix and equilibrium points are where they were put
    sel = dict(D=0.5, sigma1=0.0, J=0.0)
    assert ds.regime.sel(**sel, c=0.0625).item() == SEP
    assert ds.regime.sel(**sel, c=0.125).item() == EQUI
    eq = ds.sel(**sel, c=0.125)
    assert eq.kappa_max.item() == eq.kappa_min.item() == 0.5
    # kink points reach 1/r on their side
    kmax, kmin, Dg = ds.kappa_max.values, ds.kappa_min.values, np.broadcast_to(
        ds.D.values, reg.shape)
    kinks = reg == KINK
    assert np.all(np.where(Dg[kinks] > 0, kmax[kinks], -kmin[kinks]) == 1.0)


@pytest.mark.parametrize("s_max", [100.0, 0.5])
def test_nan_explained_rk4(s_max):
    ds = sweep(**NAN_GRID, method="rk4", h=0.05, s_max=s_max)
    reg = ds.regime.values
    present = set(np.unique(reg))
    assert {KINK, EQUI, INVALID} <= present, present
    assert SEP not in present                      # RK4 cannot tell a separatrix
    assert (UNRES if s_max < 1 else OSC) in present
    np.testing.assert_array_equal(reg == INVALID, _invalid_mask(ds))
    np.testing.assert_array_equal(np.isfinite(ds.omega.values), reg == OSC)
    np.testing.assert_array_equal(np.isfinite(ds.s_kink.values), reg == KINK)
    for v in ("kappa_max", "kappa_min"):
        np.testing.assert_array_equal(np.isfinite(ds[v].values), ~np.isin(reg, [INVALID, UNRES]))


def test_nan_explained_ebm():
    ds = sweep(**NAN_GRID, method="ebm")
    reg = ds.regime.values
    assert set(np.unique(reg)) == {OSC, KINK, INVALID}       # Eq. 11's own criterion
    np.testing.assert_array_equal(reg == INVALID, _invalid_mask(ds))
    np.testing.assert_array_equal(np.isfinite(ds.omega.values), reg == OSC)
    assert np.all(np.isnan(ds.s_kink.values))
    for v in ("kappa_max", "kappa_min"):
        np.testing.assert_array_equal(np.isfinite(ds[v].values), reg == OSC)
    Dg = np.broadcast_to(ds.D.values, reg.shape)
    ok = reg == OSC
    np.testing.assert_array_equal(ds.kappa_max.values[ok], np.abs(Dg[ok]))
    np.testing.assert_array_equal(ds.kappa_min.values[ok], -np.abs(Dg[ok]))
    # ebm_status: J > 0 and omega^2 <= 0 are named as such
    st = ds.ebm_status.values
    Jg = np.broadcast_to(ds.J.values[:, None, None, None], reg.shape)
    assert np.all(st[(Jg > 0) & (reg != INVALID)] == EBM_STATUS.index("J_positive"))
    assert np.all(st[(Jg == 0) & (reg == KINK)] == EBM_STATUS.index("omega_sq_nonpositive"))


# ----------------------------------------------------------------------- invalid points
@pytest.mark.parametrize("method", ["exact", "rk4", "ebm"])
def test_invalid_where_D_exceeds_one_over_r(method):
    D = np.array([0.3, 0.45, 0.5, 0.6, 0.9])
    r = np.array([-1.0, 0.0, 0.5, 1.0, 2.0])
    ds = sweep(D=D, sigma1=0.01, c=0.01, r=r, method=method)
    expect = (r[:, None] <= 0) | (r[:, None] * D[None, :] >= 1.0)
    np.testing.assert_array_equal(ds.regime.values == INVALID, expect)
    assert expect.sum() == 2 * 5 + 3            # r <= 0 rows; D = 0.5, 0.6, 0.9 at r = 2
    for v in ds.data_vars:
        if ds[v].dtype == np.float64:
            assert np.all(np.isnan(ds[v].values[expect])), v
    assert not ds.kink.values[expect].any()
    # the valid rows are the sweeps at those r, bit for bit: the sweep went on
    for i, ri in enumerate(r):
        if ri > 0:
            row = sweep(D=D, sigma1=0.01, c=0.01, r=ri, method=method)
            for v in ds.data_vars:
                assert data_equal(ds[v].values[i], row[v].values), (ri, v)


def test_invalid_where_J_negative():
    J = np.array([-0.1, -1e-12, 0.0, 0.01])
    ds = sweep(D=D_AX, sigma1=S_AX, J=J, method=["exact", "ebm"])
    for m in ("exact", "ebm"):
        reg = ds[f"regime_{m}"].values
        np.testing.assert_array_equal(np.all(reg == INVALID, axis=(1, 2)), J < 0)
        assert not np.any(reg[J >= 0] == INVALID)
        assert np.all(np.isnan(ds[f"omega_{m}"].values[J < 0]))
    with pytest.raises(ValueError, match="J"):
        sweep(D=D_AX, sigma1=S_AX, J=-0.1)                   # a scalar J < 0 is bad input


# ----------------------------------------------------------------------- outputs=
FULL = ["regime", "kink", "omega", "period", "s_kink", "kappa_max", "kappa_min", "rel_error"]


@pytest.mark.parametrize("method, subset", [
    ("exact", ["kink"]), ("exact", ["omega"]), ("exact", ["s_kink", "kappa_max"]),
    ("exact", ["regime", "period", "rel_error"]), ("rk4", ["kink"]), ("rk4", ["omega", "s_kink"]),
    ("ebm", ["kink"]), ("ebm", ["omega", "ebm_status"]),
])
def test_outputs_subset_bitwise(method, subset):
    grid = dict(D=NAN_GRID["D"], sigma1=NAN_GRID["sigma1"], c=[0.0, 0.0625])
    kw = dict(s_max=200.0) if method == "rk4" else {}
    full_names = [o for o in FULL + ["ebm_status"] if o in kinkmap.METHODS[method].outputs]
    full = sweep(**grid, method=method, outputs=full_names, **kw)
    part = sweep(**grid, method=method, outputs=subset, **kw)
    assert list(part.data_vars) == subset
    for v in subset:
        xr.testing.assert_identical(part[v], full[v])


def test_outputs_subset_multi_method():
    grid = dict(D=D_AX, sigma1=S_AX, method=["exact", "ebm"])
    full = sweep(**grid)
    part = sweep(**grid, outputs=["kink"])
    assert sorted(part.data_vars) == ["kink_ebm", "kink_exact", "kink_mismatch_ebm"]
    for v in part.data_vars:
        xr.testing.assert_identical(part[v], full[v])


def test_kink_only_sweep_computes_no_period(monkeypatch):
    """outputs=["kink"] asks the exact kernel for neither the period nor s_kink."""
    from kinkmap._kernels import _exact
    calls = []
    for name in ("exact_batch", "exact_batch_serial"):
        kernel = getattr(_exact, name)
        sig = inspect.signature(kernel.py_func)

        def spy(*args, _kernel=kernel, _sig=sig):
            calls.append(dict(_sig.bind(*args).arguments))
            return _kernel(*args)
        monkeypatch.setattr(_exact, name, spy)
    sweep(D=D_AX, sigma1=S_AX, outputs=["kink"])
    sweep(D=D_AX, sigma1=S_AX, outputs=["kink"], chunks=3).compute()
    assert len(calls) >= 2
    assert not any(c["want_period"] or c["want_skink"] for c in calls)
    calls.clear()
    sweep(D=D_AX, sigma1=S_AX, outputs=["omega"])
    assert calls and all(c["want_period"] and not c["want_skink"] for c in calls)


# ----------------------------------------------------------------------- several methods
def test_multi_method_variables_and_differences():
    grid = dict(D=np.linspace(0.05, 0.95, 10), sigma1=np.linspace(-0.01, 0.06, 8),
                c=[0.0, 0.01, 0.3])
    ds = sweep(**grid, method=["exact", "rk4", "ebm"], h=0.05)
    names = set(ds.data_vars)
    for m in ("exact", "rk4", "ebm"):
        assert {f"{v}_{m}" for v in DEFAULT_VARS} <= names
    assert {"omega_rel_error_rk4", "omega_rel_error_ebm", "kink_mismatch_rk4",
            "kink_mismatch_ebm", "ebm_status_ebm"} <= names
    assert not any(n.endswith("_error_exact") or n == "kink_mismatch_exact" for n in names)
    # per-method variables are the single-method sweeps, bit for bit
    for m in ("exact", "rk4", "ebm"):
        one = sweep(**grid, method=m, **({"h": 0.05} if "h" in kinkmap.METHODS[m].options else {}))
        for v in DEFAULT_VARS:
            assert data_equal(ds[f"{v}_{m}"].values, one[v].values), (m, v)
    ex = ds.omega_exact.values
    for m in ("rk4", "ebm"):
        with np.errstate(invalid="ignore"):
            expect = (ds[f"omega_{m}"].values - ex) / ex
        assert data_equal(ds[f"omega_rel_error_{m}"].values, expect), m
        np.testing.assert_array_equal(ds[f"kink_mismatch_{m}"].values,
                                      ds[f"kink_{m}"].values != ds.kink_exact.values)
    # the comparison is informative: RK4 at h = 0.05 is close, EBM is not exact
    rk = ds.omega_rel_error_rk4.values
    assert np.nanmax(np.abs(rk)) < 1e-3
    assert np.nanmax(np.abs(ds.omega_rel_error_ebm.values)) > 1e-3
    assert ds.kink_mismatch_ebm.values.any()         # Eq. 11's kink criterion is approximate


def test_multi_method_options_go_to_their_method():
    grid = dict(D=D_AX, sigma1=S_AX)
    ds = sweep(**grid, method=["exact", "rk4"], h=0.1, rtol=1e-8)
    rk = sweep(**grid, method="rk4", h=0.1)
    ex = sweep(**grid, method="exact", rtol=1e-8)
    assert data_equal(ds.omega_rk4.values, rk.omega.values)
    assert data_equal(ds.omega_exact.values, ex.omega.values)
    with pytest.raises(ValueError, match="'h'"):
        sweep(**grid, method=["exact", "ebm"], h=0.1)


# ----------------------------------------------------------------------- salt model
SALT = SaltModel(sigma0=0.01)            # sigma < 0 above eta = (exp(0.01/(Gamma R T)) - 1)/K
ETA = np.concatenate([[0.0], np.geomspace(1e-5, 0.1, 30)])


def test_eq12_restated_matches_salt_model():
    np.testing.assert_allclose(SALT.sigma1(ETA), sigma1_eq12(ETA, sigma0=0.01), rtol=1e-14)


def test_eta_sweep_is_sigma1_sweep_at_eq12_values():
    D = np.linspace(0.05, 0.95, 9)
    de = sweep(D=D, eta=ETA, salt=SALT, c=0.01, method=["exact", "ebm"])
    s1 = SALT.sigma1(ETA)                                  # strictly decreasing in eta
    ds = sweep(D=D, sigma1=s1, c=0.01, method=["exact", "ebm"])
    assert tuple(de.dims) == ("eta", "D")
    for v in ds.data_vars:
        assert data_equal(de[v].values, ds[v].values), v
    assert {OSC, KINK} <= set(np.unique(de.regime_exact.values))
    # sigma < 0 is allowed and counted, in grid points
    neg = sigma1_eq12(ETA, sigma0=0.01) < 0
    assert 0 < neg.sum() < ETA.size
    assert de.attrs["sigma_negative_points"] == neg.sum() * D.size


def test_swept_salt_parameters_equal_separate_models():
    D = np.linspace(0.1, 0.9, 5)
    sigma0 = np.array([0.005, 0.01, 0.02])
    ds = sweep(D=D, eta=ETA, sigma0=sigma0, c=[0.0, 0.01], outputs=["regime", "omega"])
    assert tuple(ds.dims) == ("c", "sigma0", "eta", "D")
    assert ds.attrs["salt_swept_parameters"] == "sigma0"
    neg = 0
    for i, s0 in enumerate(sigma0):
        one = sweep(D=D, eta=ETA, salt=SaltModel(sigma0=s0), c=[0.0, 0.01],
                    outputs=["regime", "omega"])
        for v in ("regime", "omega"):
            assert data_equal(ds[v].values[:, i], one[v].values), (s0, v)
        neg += one.attrs["sigma_negative_points"]
    assert ds.attrs["sigma_negative_points"] == neg > 0


@pytest.mark.parametrize("swept, fixed", [
    (dict(temperature=[280.0, 300.0, 320.0]), {}),
    (dict(temperature=[280.0, 300.0, 320.0]), dict(bending_stiffness=3e-28)),
    (dict(persistence_length=[40e-9, 50e-9, 60e-9]), dict(temperature=310.0)),
    (dict(bending_stiffness=[1e-28, 2e-28, 4e-28]), {}),
])
def test_salt_parameters_that_set_the_stiffness(swept, fixed):
    """T, L_p and A are tied by A = k_B T L_p; sweeping one of them must not be refused."""
    (name, values), = swept.items()
    D = np.linspace(0.1, 0.9, 5)
    ds = sweep(D=D, eta=ETA, **swept, **fixed, outputs=["omega"])
    for i, x in enumerate(values):
        s1 = sigma1_eq12(ETA, **{name: x}, **fixed)
        model = SaltModel(**{name: x}, **fixed)
        np.testing.assert_allclose(model.sigma1(ETA), s1, rtol=1e-14)
        one = sweep(D=D, eta=ETA, salt=model, outputs=["omega"])
        assert data_equal(ds.omega.values[i], one.omega.values), (name, x)


def test_sigma_negative_points_zero_and_scalar_eta():
    ds = sweep(D=D_AX, eta=1e-3, salt=SaltModel())
    assert ds.attrs["sigma_negative_points"] == 0 and tuple(ds.dims) == ("D",)
    ds = sweep(D=D_AX, eta=1.0, salt=SALT)
    assert ds.attrs["sigma_negative_points"] == D_AX.size


# ----------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, name", [
    (dict(D=[], sigma1=0.01), "D"),
    (dict(D=D_AX, sigma1=[]), "sigma1"),
    (dict(D=[0.1, np.nan, 0.3], sigma1=0.01), "D"),
    (dict(D=D_AX, sigma1=0.01, c=[0.0, np.inf]), "c"),
    (dict(D=D_AX, sigma1=np.inf), "sigma1"),
    (dict(D=[0.1, 0.3, 0.2], sigma1=0.01), "D"),
    (dict(D=D_AX, sigma1=[0.0, 0.01, 0.01, 0.02]), "sigma1"),
    (dict(D=D_AX, sigma1=0.01, r=[1.0, 0.5, 1.0]), "r"),
    (dict(D=D_AX, sigma1=0.01, J=[0.1, 0.1]), "J"),
    (dict(D=np.ones((2, 2)) * 0.5, sigma1=0.01), "D"),
    (dict(D="0.5", sigma1=0.01), "D"),
    (dict(D=[0.1, "x"], sigma1=0.01), "D"),
    (dict(D=D_AX, sigma1=0.01, eta=0.001, salt=SaltModel()), "eta"),
    (dict(D=D_AX, eta=[0.0, 1e-3]), "salt"),
    (dict(D=D_AX), "sigma1"),
    (dict(D=D_AX, eta=[-1e-3, 1e-3], salt=SaltModel()), "eta"),
    (dict(D=D_AX, eta=1e-3, salt="water"), "salt"),
    (dict(D=D_AX, sigma1=0.01, sigma0=[0.01, 0.02]), "sigma0"),
    (dict(D=D_AX, eta=1e-3, salt=SaltModel(), temperature=[300.0, -1.0]), "temperature"),
    (dict(D=D_AX, sigma1=0.01, rtl=1e-9), "rtl"),
    (dict(D=D_AX, sigma1=0.01, method="rk4", rtol=0.5), "rtol"),
    (dict(D=D_AX, sigma1=0.01, rtol=1.0), "rtol"),
    (dict(D=D_AX, sigma1=0.01, method="euler"), "euler"),
    (dict(D=D_AX, sigma1=0.01, method=[]), "method"),
    (dict(D=D_AX, sigma1=0.01, method=["exact", "exact"]), "method"),
    (dict(D=D_AX, sigma1=0.01, outputs=["omgea"]), "omgea"),
    (dict(D=D_AX, sigma1=0.01, outputs=[]), "outputs"),
    (dict(D=D_AX, sigma1=0.01, method="rk4", outputs=["ebm_status"]), "ebm_status"),
    (dict(D=D_AX, sigma1=0.01, chunks=0), "chunks"),
    (dict(D=D_AX, sigma1=0.01, chunks={"sigma1": 2}), "sigma1"),
    (dict(D=D_AX, sigma1=0.01, chunks={"D": 2.5}), "chunks"),
    (dict(D=D_AX, sigma1=0.01, r=0.0), "r"),
    (dict(D=D_AX, sigma1=0.01, J=-1.0), "J"),
])
def test_bad_input(kwargs, name):
    calls = []
    with pytest.raises(ValueError) as info:
        sweep(**kwargs, progress=lambda *a: calls.append(a))
    assert name in str(info.value), str(info.value)
    assert not calls                                       # nothing was computed


def test_unknown_option_suggests():
    with pytest.raises(ValueError, match="did you mean 'rtol'"):
        sweep(D=D_AX, sigma1=0.01, rtl=1e-9)


def test_memory_check(monkeypatch):
    # 60 MB available: the eager result and its kernel scratch (~75 MB) need more than half
    monkeypatch.setattr("kinkmap.machine.available_memory", lambda: 60_000_000)
    grid = dict(D=np.linspace(0.05, 0.95, 1000), sigma1=np.linspace(0, 0.1, 1000))
    calls = []
    with pytest.raises(ValueError, match="chunks=") as info:
        sweep(**grid, progress=lambda *a: calls.append(a))
    assert "1,000,000 points" in str(info.value)
    assert not calls
    # the lazy sweep of the same grid is fine: it never holds the whole result
    lazy = sweep(**grid, chunks={"D": 100, "sigma1": 100})
    assert lazy.kink.chunks is not None
    assert lazy.kink[:10, :10].values.shape == (10, 10)


def test_progress_reports_every_method():
    calls = []
    sweep(D=D_AX, sigma1=S_AX, method=["exact", "ebm"], progress=lambda *a: calls.append(a))
    n = D_AX.size * S_AX.size
    assert (n, n, "exact") in calls and (n, n, "ebm") in calls


def test_progress_true_draws_a_tqdm_bar(capsys):
    grid = dict(D=D_AX, sigma1=S_AX, method=["exact", "ebm"])
    ds = sweep(**grid, progress=True)
    err = capsys.readouterr().err
    n = D_AX.size * S_AX.size
    assert f"{n}/{n}" in err and "ebm" in err                     # tqdm.auto, on stderr
    ref = sweep(**grid, progress=False)
    assert capsys.readouterr().err == ""                            # False: no bar
    for name in ref.data_vars:
        np.testing.assert_array_equal(ds[name].values, ref[name].values)
    with pytest.raises(kinkmap.checks.KinkmapTypeError,
                       match=r"progress must be a callable or None; got progress='yes' "
                             r"\(a str\); True draws a tqdm bar"):
        sweep(**grid, progress="yes")


# ----------------------------------------------------------------------- a big map
def test_kink_map_1000_by_1000():
    D = np.linspace(0.001, 0.999, 1000)
    s1 = np.linspace(-0.05, 0.15, 1000)
    ds = sweep(D=D, sigma1=s1, c=0.01, outputs=["kink"])
    assert list(ds.data_vars) == ["kink"]
    assert ds.kink.shape == (1000, 1000) and ds.kink.dtype == bool
    k = ds.kink.values
    assert k.any() and not k.all()
    # the kink set is {sigma1 > sigma1_c(D)} (docs/model.md, "The kink boundary"): along sigma1
    # every column switches from no kink to kink at most once
    assert np.all(np.diff(k.astype(np.int8), axis=0) >= 0)
    assert k[0].sum() == 0 and k[-1].all()


def test_ebm_kink_is_where_eq11_changes_sign():
    """Eq. 11 restated with math: EBM regime is oscillation iff omega^2 > 0."""
    D = np.linspace(0.05, 0.95, 13)
    s1 = np.linspace(-0.02, 0.08, 11)
    c, J, r = 0.01, 0.0, 0.9
    D = D / r * 0.99
    ds = sweep(D=D, sigma1=s1, c=c, J=J, r=r, method="ebm", outputs=["regime", "omega"])
    for i, s in enumerate(s1):
        for j, d in enumerate(D):
            sD, sH = math.sqrt(1 - r * r * d * d), math.sqrt(1 - r * r * d * d / 2)
            w2 = 4 / d**2 * (-J**2 / (2 * d**2) - c * d**2 / 4 + 3 * d**4 / 32
                             + 2 * math.pi * s / r * math.log((1 + sD) / (1 + sH)))
            assert ds.regime.values[i, j] == (OSC if w2 > 0 else KINK)
            if w2 > 0:
                assert abs(ds.omega.values[i, j] - math.sqrt(w2)) <= 1e-12 * math.sqrt(w2)


# -- salt laws: axes the model has, ranges checked when the sweep is built -------------------
def test_salt_axis_must_be_a_parameter_of_the_model():
    from kinkmap import SeawaterSalt
    with pytest.raises(ValueError, match="'sigma0' is not a parameter of the seawater salt"):
        sweep(D=[0.3, 0.5], eta=[0.0, 0.1], salt=SeawaterSalt(), sigma0=[0.07, 0.08])
    ds = sweep(D=[0.3, 0.5], eta=[0.0, 0.1], salt=SeawaterSalt(), density=[1.0, 1.02],
               outputs=["kink"])
    assert ds.kink.dims == ("density", "eta", "D")


def test_eta_outside_the_law_fails_when_the_sweep_is_built():
    from kinkmap import SeawaterSalt, TableSalt
    table = TableSalt([0.0, 0.5, 1.0], [0.0720, 0.0728, 0.0736])
    for salt, eta in ((SeawaterSalt(), [0.0, 3.0]), (table, [0.5, 2.0])):
        with pytest.raises(ValueError, match="outside the"):
            sweep(D=[0.3], eta=eta, salt=salt, chunks={"D": 1})     # lazy: nothing computed


def test_negative_sigma_error_names_the_eta():
    salt = SaltModel(sigma0=0.01)       # gamma_max R T ln(1 + K eta) passes 0.01 N/m
    eta = np.array([0.0, 1e-3, 1.0])
    assert sweep(D=[0.3], eta=eta, salt=salt).attrs["sigma_negative_points"] == 1
    with pytest.raises(ValueError, match=r"sigma < 0 at eta = 1.0 mol/L"):
        sweep(D=[0.3], eta=eta, salt=salt, negative_sigma="error")
    with pytest.raises(ValueError, match="negative_sigma must be one of"):
        sweep(D=[0.3], eta=eta, salt=salt, negative_sigma="warn")


def test_source_date_epoch_makes_recomputed_maps_byte_identical(tmp_path, monkeypatch):
    """The history attribute takes SOURCE_DATE_EPOCH for its time stamp, so a map
    recomputed in a checkout is the same file (reproducible-builds convention)."""
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1765800000")
    grid = dict(D=np.linspace(0.1, 0.9, 5), sigma1=np.geomspace(1e-3, 0.1, 4), c=0.01)
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    kinkmap.save_map(kinkmap.sweep(**grid), a)
    kinkmap.save_map(kinkmap.sweep(**grid), b)
    assert a.read_bytes() == b.read_bytes()
    assert kinkmap.open_map(a).attrs["history"].startswith("2025-12-15T12:00:00+00:00 ")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "yesterday")
    with pytest.raises(ValueError, match="SOURCE_DATE_EPOCH must be an integer"):
        kinkmap.sweep(**grid)


def test_plan_repr_says_what_it_computes():
    plan = kinkmap.SweepPlan(D=np.linspace(0.1, 0.9, 10), sigma1=np.geomspace(1e-3, 0.1, 8),
                             c=0.01, method=["exact", "ebm"], outputs=["regime", "kink", "omega"])
    assert repr(plan) == (
        "SweepPlan(sigma1 8 x D 10 = 80 points at c=0.01, J=0, r=1;\n"
        "          methods exact (rtol=1e-12), ebm (variant='consistent');\n"
        "          outputs regime, kink, omega;\n"
        "          salt: none)")
    one = kinkmap.SweepPlan(D=0.5, sigma1=0.1)
    assert repr(one).startswith("SweepPlan(one point at D=0.5, c=0, J=0, r=1, sigma1=0.1;\n")
    salty = kinkmap.SweepPlan(D=[0.2, 0.5], eta=np.linspace(0, 1, 1000), outputs=["kink"],
                              salt=kinkmap.SeawaterSalt())
    text = repr(salty)
    assert text.startswith("SweepPlan(eta 1,000 x D 2 = 2,000 points at ")
    assert text.endswith(f"salt: {salty.salt.label()})") and "seawater" in text
    assert len(text.splitlines()) == 4
