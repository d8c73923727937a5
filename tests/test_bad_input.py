"""Bad user input to the core API raises ValueError at once, naming the parameter."""

import math

import numpy as np
import pytest

import kinkmap

GOOD = dict(D=0.8, sigma1=1e-5, c=0.01, J=0.0, r=1.0)


def call_orbit(**kw):
    p = {**GOOD, **kw}
    D, sigma1 = p.pop("D"), p.pop("sigma1")
    return kinkmap.orbit(D, sigma1, **p)


def call_trajectory(**kw):
    p = {**GOOD, **kw}
    D, sigma1 = p.pop("D"), p.pop("sigma1")
    return kinkmap.trajectory(D, sigma1, num=5, **p)


ENTRY = [call_orbit, call_trajectory]


@pytest.mark.parametrize("call", ENTRY)
@pytest.mark.parametrize("D", [0.0, -0.0, 1.0, -1.0, 1.5, 2.0])
def test_D_outside_the_kink_limit(call, D):
    with pytest.raises(ValueError, match=r"\bD\b"):
        call(D=D)


@pytest.mark.parametrize("call", ENTRY)
def test_D_relative_to_r(call):
    call(D=0.49, r=2.0)
    with pytest.raises(ValueError, match=r"\bD\b"):
        call(D=0.5, r=2.0)
    with pytest.raises(ValueError, match=r"\bD\b"):
        call(D=-0.6, r=2.0)


@pytest.mark.parametrize("call", ENTRY)
@pytest.mark.parametrize("r", [0.0, -1.0, -0.5])
def test_r_not_positive(call, r):
    with pytest.raises(ValueError, match=r"\br\b"):
        call(r=r)


@pytest.mark.parametrize("call", ENTRY)
@pytest.mark.parametrize("J", [-1e-3, -1.0])
def test_J_negative(call, J):
    with pytest.raises(ValueError, match=r"\bJ\b"):
        call(J=J)


@pytest.mark.parametrize("call", ENTRY)
@pytest.mark.parametrize("name", ["D", "sigma1", "c", "J", "r"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "abc", "", None, [0.1, 0.2], 1j])
def test_non_finite_or_non_numeric(call, name, bad):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call(**{name: bad})


def test_numpy_scalars_are_accepted_numeric_strings_are_not():
    """The type rule of kinkmap.checks: numbers are ints, floats and numpy scalars; a str
    such as "0.8" is refused (as by sweep and boundary), with kinkmap's TypeError."""
    a = kinkmap.orbit(0.8, np.float32(1e-5), c=np.float64(0.01), J=np.int64(0), r=1)
    assert a.regime == "oscillation"
    with pytest.raises(TypeError, match=r"D must be a real number.*got D='0\.8' \(a str\)"):
        kinkmap.orbit("0.8", np.float32(1e-5), c=np.float64(0.01), J=0, r=1)


@pytest.mark.parametrize("method", ["RK4", "euler", "", None, 3])
def test_unknown_method(method):
    with pytest.raises(ValueError, match="method"):
        kinkmap.orbit(0.8, 1e-5, c=0.01, method=method)
    with pytest.raises(ValueError, match="method"):
        kinkmap.trajectory(0.8, 1e-5, c=0.01, method=method)


def test_unknown_method_lists_valid_names():
    with pytest.raises(ValueError) as e:
        kinkmap.orbit(0.8, 1e-5, method="rk45")
    for name in kinkmap.METHODS:
        assert name in str(e.value)


@pytest.mark.parametrize("method,option", [
    ("exact", "h"), ("exact", "tol"), ("rk4", "tol"), ("rk4", "step"), ("ebm", "h"),
    ("ebm", "rtol"), ("ebm", "variants"),
])
def test_unknown_option_for_each_method(method, option):
    with pytest.raises(ValueError, match=option) as e:
        kinkmap.orbit(0.8, 1e-5, c=0.01, method=method, **{option: 1})
    assert method in str(e.value)
    with pytest.raises(ValueError, match=option):
        kinkmap.trajectory(0.8, 1e-5, c=0.01, method=method, **{option: 1})


@pytest.mark.parametrize("method,option,value", [
    ("rk4", "h", 1e-7), ("rk4", "h", -0.01), ("rk4", "h", math.nan), ("rk4", "h", math.inf),
    ("rk4", "h", "fast"), ("rk4", "s_max", 0.0), ("rk4", "s_max", -5.0), ("rk4", "s_max", math.nan),
    ("exact", "rtol", 0.0), ("exact", "rtol", -1e-10), ("exact", "rtol", 1.0), ("exact", "rtol", 0.5),
    ("exact", "rtol", 1e-17), ("exact", "rtol", math.nan), ("exact", "rtol", "tight"),
    ("ebm", "variant", "paper"), ("ebm", "variant", "Consistent"), ("ebm", "variant", None),
    ("ebm", "variant", 1),
])
def test_bad_option_values(method, option, value):
    with pytest.raises(ValueError, match=option):
        kinkmap.orbit(0.8, 1e-5, c=0.01, method=method, **{option: value})


def test_rk4_step_count_bound():
    with pytest.raises(ValueError, match="s_max"):
        kinkmap.orbit(0.8, 1e-5, c=0.01, method="rk4", h=1e-5, s_max=1e6)


@pytest.mark.parametrize("s", [[], [0.0, math.nan], [-1.0, 0.0], [0.0, 2.0, 1.0], [0.0, math.inf]])
def test_trajectory_bad_s(s):
    with pytest.raises(ValueError, match=r"\bs\b"):
        kinkmap.trajectory(0.8, 1e-5, c=0.01, s=s)


@pytest.mark.parametrize("s_max", [0.0, -1.0, math.nan, math.inf])
def test_trajectory_bad_s_max(s_max):
    with pytest.raises(ValueError, match="s_max"):
        kinkmap.trajectory(0.8, 1e-5, c=0.01, s_max=s_max)


@pytest.mark.parametrize("name,bad", [("sigma1", math.nan), ("c", "x"), ("J", -1.0), ("r", 0.0),
                                      ("r", -2.0)])
def test_force_and_potential_check_model_parameters(name, bad):
    kw = {**dict(sigma1=0.01, c=0.0, J=0.0, r=1.0), name: bad}
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        kinkmap.force(0.5, **kw)
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        kinkmap.potential(0.5, **kw)


def test_validate_params_messages_name_value_and_range():
    with pytest.raises(ValueError) as e:
        kinkmap.validate_params(1.2, 0.0, r=1.0)
    msg = str(e.value)
    assert "D" in msg and "1.2" in msg and "1/r" in msg
    with pytest.raises(ValueError) as e:
        kinkmap.validate_params(0.5, 0.0, r=-3.0)
    assert "r" in str(e.value) and "-3.0" in str(e.value) and "> 0" in str(e.value)


def test_bad_input_is_not_an_assert():
    """Input checks must survive python -O: they raise ValueError, never AssertionError."""
    for kw in (dict(D=0.0), dict(r=-1.0), dict(J=-1.0), dict(sigma1=math.nan)):
        try:
            call_orbit(**kw)
        except ValueError:
            pass
        else:                                        # pragma: no cover
            raise AssertionError(f"no ValueError for {kw}")
