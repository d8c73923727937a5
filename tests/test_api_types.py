"""The type rule, kept by every entry point alike (kinkmap.checks; docs/usage.md "Errors:
one line, kinkmap's own").

A number is an int, a float or a numpy scalar (or a 0-d numpy array); an axis an array of
them. A str such as "0.5", a bool, None and complex numbers are refused with
:class:`kinkmap.checks.KinkmapTypeError` (a TypeError, also a ValueError) naming the
parameter, its value and "a real number", by orbit as by sweep, boundary, force, the salt
laws and the rest. A misspelt keyword gets the closest parameter's name.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

import kinkmap
from kinkmap import checks
from kinkmap.checks import KinkmapTypeError
from kinkmap.grids import check_axis
from kinkmap.units import PhysicalScene

SALT = kinkmap.SaltModel()
SCENE = PhysicalScene()

# (entry point, parameter) -> (call with that parameter set to `v`, the rest valid and
# tiny; a valid value of the parameter)
NUMBER_ENTRIES = {
    ("orbit", "D"): (lambda v: kinkmap.orbit(v, 0.1), 0.5),
    ("orbit", "sigma1"): (lambda v: kinkmap.orbit(0.5, v), 0.1),
    ("orbit", "c"): (lambda v: kinkmap.orbit(0.5, 0.1, c=v), 0.01),
    ("orbit", "J"): (lambda v: kinkmap.orbit(0.5, 0.1, J=v), 0.01),
    ("orbit", "r"): (lambda v: kinkmap.orbit(0.5, 0.1, r=v), 1.5),
    ("orbit", "eta"): (lambda v: kinkmap.orbit(0.5, eta=v, salt=SALT), 1e-3),
    ("orbit", "rtol"): (lambda v: kinkmap.orbit(0.5, 0.1, rtol=v), 1e-10),
    ("orbit", "h"): (lambda v: kinkmap.orbit(0.5, 0.1, method="rk4", h=v), 0.5),
    ("trajectory", "D"): (lambda v: kinkmap.trajectory(v, 0.1, num=5), 0.5),
    ("trajectory", "sigma1"): (lambda v: kinkmap.trajectory(0.5, v, num=5), 0.1),
    ("trajectory", "s_max"): (lambda v: kinkmap.trajectory(0.5, 0.1, s_max=v, num=5), 2.0),
    ("sweep", "D"): (lambda v: kinkmap.sweep(D=v, sigma1=0.1), 0.5),
    ("sweep", "sigma1"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], sigma1=v), 0.1),
    ("sweep", "c"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, c=v), 0.01),
    ("sweep", "J"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, J=v), 0.01),
    ("sweep", "r"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, r=v), 1.5),
    ("sweep", "eta"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], eta=v, salt=SALT), 1e-3),
    ("sweep", "rtol"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, rtol=v), 1e-10),
    ("sweep", "sigma0"): (lambda v: kinkmap.sweep(D=[0.2, 0.5], eta=1e-3, salt=SALT,
                                                  sigma0=v), 0.07),
    ("boundary", "D"): (lambda v: kinkmap.boundary(v), 0.5),
    ("boundary", "c"): (lambda v: kinkmap.boundary(0.5, c=v), 0.01),
    ("boundary", "J"): (lambda v: kinkmap.boundary(0.5, J=v), 0.01),
    ("boundary", "r"): (lambda v: kinkmap.boundary(0.5, r=v), 1.5),
    ("boundary", "rtol"): (lambda v: kinkmap.boundary(0.5, rtol=v), 1e-10),
    ("boundary", "sigma0"): (lambda v: kinkmap.boundary(0.5, along="eta", sigma0=v), 0.07),
    ("force", "k"): (lambda v: kinkmap.force(v, 0.1), 0.5),
    ("force", "sigma1"): (lambda v: kinkmap.force(0.5, v), 0.1),
    ("force", "c"): (lambda v: kinkmap.force(0.5, 0.1, c=v), 0.01),
    ("potential", "k"): (lambda v: kinkmap.potential(v, 0.1), 0.5),
    ("potential", "J"): (lambda v: kinkmap.potential(0.5, 0.1, J=v), 0.01),
    ("kink_limit", "r"): (lambda v: kinkmap.kink_limit(v), 1.5),
    ("validate_params", "D"): (lambda v: kinkmap.validate_params(v, 0.1), 0.5),
    ("validate_params", "sigma1"): (lambda v: kinkmap.validate_params(0.5, v), 0.1),
    ("SaltModel", "sigma0"): (lambda v: kinkmap.SaltModel(sigma0=v), 0.07),
    ("SaltModel", "K"): (lambda v: kinkmap.SaltModel(K=v), 2.0),
    ("LinearSalt", "increment"): (lambda v: kinkmap.LinearSalt(increment=v), 1e-3),
    ("SeawaterSalt", "density"): (lambda v: kinkmap.SeawaterSalt(density=v), 1.02),
    ("SaltModel.sigma", "eta"): (lambda v: SALT.sigma(v), 1e-3),
    ("SaltModel.sigma1", "eta"): (lambda v: SALT.sigma1(v), 1e-3),
    ("SaltModel.eta_for_sigma1", "sigma1"): (lambda v: SALT.eta_for_sigma1(v), 0.3),
    ("check_axis", "D"): (lambda v: check_axis("D", v), 0.5),
    ("PhysicalScene.tension", "sigma1"): (lambda v: SCENE.tension(v), 0.3),
}
ENTRY_IDS = [f"{f}-{p}" for f, p in NUMBER_ENTRIES]

NONE_IS_THE_DEFAULT = {(f, p) for f, p in NUMBER_ENTRIES
                       if p in ("sigma1", "eta", "s_max") and f in ("orbit", "trajectory", "sweep")
                       or (f, p) in (("sweep", "r"), ("boundary", "r"))}

# the types of a number: the valid value as each of them
NUMBER_TYPES = [float, np.float64, np.float32, np.array, np.longdouble]
REFUSED_TYPES = ["0.5", b"0.5", True, False, np.bool_(True), None, 0.5 + 0j, {0.5: 1},
                 object()]


@pytest.mark.parametrize("entry", NUMBER_ENTRIES, ids=ENTRY_IDS)
@pytest.mark.parametrize("cast", NUMBER_TYPES, ids=lambda t: t.__name__)
def test_numbers_and_numpy_scalars_are_accepted_everywhere(entry, cast):
    call, valid = NUMBER_ENTRIES[entry]
    call(cast(valid))


@pytest.mark.parametrize("call", [
    lambda v: kinkmap.orbit(0.5, v), lambda v: kinkmap.orbit(0.5, 0.1, c=v),
    lambda v: kinkmap.orbit(0.5, 0.1, r=v + 1), lambda v: kinkmap.sweep(D=[0.5], sigma1=v),
    lambda v: kinkmap.sweep(D=[0.5], sigma1=0.1, J=v), lambda v: kinkmap.boundary(0.5, c=v),
    lambda v: kinkmap.force(0.5, v), lambda v: kinkmap.SaltModel(K=v),
    lambda v: SALT.sigma(v), lambda v: kinkmap.trajectory(0.5, 0.1, s_max=v + 1, num=3),
    lambda v: kinkmap.trajectory(0.5, 0.1, num=v + 2),
])
@pytest.mark.parametrize("value", [0, np.int64(0), np.int32(0), np.uint8(0), np.int8(0)],
                         ids=lambda v: type(v).__name__)
def test_ints_and_numpy_ints_are_accepted(call, value):
    call(value)


@pytest.mark.parametrize("entry", NUMBER_ENTRIES, ids=ENTRY_IDS)
@pytest.mark.parametrize("value", REFUSED_TYPES, ids=lambda v: f"{type(v).__name__}")
def test_wrong_types_are_refused_everywhere_alike(entry, value):
    """The same TypeError (kinkmap's, naming the parameter) from every entry point."""
    name = entry[1]
    if value is None and entry in NONE_IS_THE_DEFAULT:
        pytest.skip("None is this parameter's default: not given")
    with pytest.raises(KinkmapTypeError) as info:
        NUMBER_ENTRIES[entry][0](value)
    msg = str(info.value)
    assert name in msg, msg
    assert "real number" in msg or "one number" in msg, msg


def test_the_issue_cases():
    """orbit("0.5", ...) was accepted and sweep(c="0.01") refused; both are refused now,
    the same way, with kinkmap's TypeError naming the parameter, the value and what is
    allowed."""
    with pytest.raises(TypeError, match=r"D must be a real number.*got D='0\.5' \(a str\)"):
        kinkmap.orbit("0.5", 0.1)
    with pytest.raises(TypeError, match=r"c must be a real number.*got c='0\.01' \(a str\)"):
        kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, c="0.01")
    with pytest.raises(TypeError, match=r"sigma1 must be a real number.*got sigma1='0\.1'"):
        kinkmap.force(0.5, "0.1")
    with pytest.raises(TypeError, match=r"r must be a real number"):
        kinkmap.boundary(0.5, r="1")


@pytest.mark.parametrize("value, error", [
    (math.nan, ValueError), (math.inf, ValueError), (10 ** 400, ValueError),
    ("0.5", KinkmapTypeError), (True, KinkmapTypeError),
])
def test_values_are_value_errors_types_are_type_errors(value, error):
    with pytest.raises(error) as info:
        kinkmap.orbit(0.5, 0.1, c=value)
    assert "c" in str(info.value)
    assert (error is KinkmapTypeError) == isinstance(info.value, TypeError)


def test_kinkmaps_type_error_is_a_type_error_and_a_value_error():
    assert issubclass(KinkmapTypeError, TypeError) and issubclass(KinkmapTypeError, ValueError)
    with pytest.raises(ValueError):                # code that caught ValueError still does
        kinkmap.orbit("0.5", 0.1)


@pytest.mark.parametrize("call, name", [
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, method=["exact", 3]), "method"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, method=None), "method"),
    (lambda: kinkmap.orbit(0.5, 0.1, method=3), "method"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, outputs=[1]), "outputs"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, chunks=True), "chunks"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, chunks={"D": 1.5}), "chunks"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, progress=1), "progress"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, physical="1 nm"), "physical"),
    (lambda: kinkmap.sweep(D=[0.5], eta=0.1, salt="seawater"), "salt"),
    (lambda: kinkmap.sweep(D=[0.5], eta=0.1, salt=SALT, negative_sigma=False),
     "negative_sigma"),
    (lambda: kinkmap.orbit(0.5, eta=0.1, salt="seawater"), "salt"),
    (lambda: kinkmap.orbit(0.5, 0.1, method="ebm", variant=1), "variant"),
    (lambda: kinkmap.trajectory(0.5, 0.1, num=5.0), "num"),
    (lambda: kinkmap.trajectory(0.5, 0.1, s=["0", "1"]), "s"),
    (lambda: kinkmap.boundary(0.5, along=1), "along"),
    (lambda: kinkmap.boundary(0.5, sigma1_range="0,1"), "sigma1_range"),
    (lambda: kinkmap.boundary(0.5, salt="seawater"), "salt"),
    (lambda: kinkmap.boundary(0.5, ebm_variant=2), "ebm_variant"),
    (lambda: kinkmap.SeawaterSalt(extrapolate=1), "extrapolate"),
    (lambda: kinkmap.TableSalt(["0", "1"], [0.07, 0.08]), "eta_points"),
    (lambda: kinkmap.TableSalt([0, 1], [0.07, 0.08], source=3), "source"),
    (lambda: kinkmap.make_salt([("model", "linear")]), "table"),
    (lambda: kinkmap.make_salt({"model": 3}), "model"),
    (lambda: PhysicalScene(radius=True), "radius"),
    (lambda: PhysicalScene().sigma1(None), "tension"),
    (lambda: kinkmap.units.quantity([1, "nm", 3], "length", "radius"), "radius"),
])
def test_other_wrong_types(call, name):
    with pytest.raises(KinkmapTypeError) as info:
        call()
    assert name in str(info.value), str(info.value)


def test_the_text_of_a_physical_quantity_is_its_own_type():
    """PhysicalScene and quantity take text with a unit by design ("1 nm"): a physical
    quantity, not a plain number, so it is not under the number rule."""
    assert SCENE.sigma1("72 mN/m") == pytest.approx(SCENE.sigma1(0.072))
    assert PhysicalScene(radius="1 nm").r == 1.0


# -- keywords --------------------------------------------------------------------------------

@pytest.mark.parametrize("call, wrong, right", [
    (lambda: kinkmap.sweep(D=0.5, sigma=0.1), "sigma", "sigma1"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, output=["kink"]), "output", "outputs"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, chunk=2), "chunk", "chunks"),
    (lambda: kinkmap.sweep(D=[0.5], sigma1=0.1, metod="ebm"), "metod", "method"),
    (lambda: kinkmap.orbit(0.5, sigma=0.1), "sigma", "sigma1"),
    (lambda: kinkmap.orbit(0.5, 0.1, methd="ebm"), "methd", "method"),
    (lambda: kinkmap.orbit(0.5, 0.1, rtl=1e-10), "rtl", "rtol"),
    (lambda: kinkmap.trajectory(0.5, 0.1, nun=5), "nun", "num"),
    (lambda: kinkmap.trajectory(0.5, 0.1, smax=5.0), "smax", "s_max"),
    (lambda: kinkmap.boundary(0.5, sigma_range=(0, 1)), "sigma_range", "sigma1_range"),
    (lambda: kinkmap.boundary(0.5, cc=[0, 0.01]), "cc", "c"),
    (lambda: kinkmap.force(0.5, sigma=0.1), "sigma", "sigma1"),
    (lambda: kinkmap.potential(0.5, 0.1, j=0.1), "j", "J"),
    (lambda: kinkmap.validate_params(0.5, 0.1, R=1), "R", "r"),
    (lambda: kinkmap.SaltModel(sigma=0.07), "sigma", "sigma0"),
    (lambda: kinkmap.SaltModel(gama_max=1e-6), "gama_max", "gamma_max"),
    (lambda: kinkmap.SeawaterSalt(temprature=300.0), "temprature", "temperature"),
    (lambda: kinkmap.LinearSalt(incremnt=1e-3), "incremnt", "increment"),
    (lambda: PhysicalScene(radiu="1 nm"), "radiu", "radius"),
    (lambda: SALT.sigma(eta_=1.0), "eta_", "eta"),
    (lambda: SALT.with_parameters(sigma=0.07), "sigma", "sigma0"),
    (lambda: kinkmap.SaltModel.fit([0, 1, 2, 3], [0.07] * 4, temprature=300), "temprature",
     "temperature"),
])
def test_misspelt_keywords_get_a_suggestion(call, wrong, right):
    with pytest.raises((KinkmapTypeError, ValueError)) as info:
        call()
    msg = str(info.value)
    assert repr(wrong) in msg and f"did you mean {right!r}" in msg, msg
    assert isinstance(info.value, TypeError) or "is not a parameter of" in msg, msg


def test_the_issue_example_message():
    with pytest.raises(TypeError) as info:
        kinkmap.sweep(D=0.5, sigma=0.1)
    assert str(info.value).startswith(
        "sweep() got an unknown parameter 'sigma' (did you mean 'sigma1'?)"), str(info.value)


def test_missing_and_extra_arguments_name_the_function():
    with pytest.raises(KinkmapTypeError, match=r"^orbit\(\): missing a required argument: 'D'"):
        kinkmap.orbit()
    with pytest.raises(KinkmapTypeError, match=r"^force\(\): too many positional arguments"):
        kinkmap.force(0.5, 0.1, 0.0, 0.0, 1.0, 7)
    with pytest.raises(KinkmapTypeError, match=r"^sweep\(\): too many positional arguments"):
        kinkmap.sweep([0.5])


@pytest.mark.parametrize("func", [kinkmap.orbit, kinkmap.trajectory, kinkmap.sweep,
                                  kinkmap.boundary, kinkmap.force, kinkmap.potential,
                                  kinkmap.kink_limit, kinkmap.validate_params,
                                  kinkmap.make_salt, kinkmap.propagate, check_axis])
def test_checked_functions_keep_their_signature_and_docs(func):
    sig = inspect.signature(func)
    assert sig == inspect.signature(func.__wrapped__)
    assert func.__doc__ and func.__doc__ == func.__wrapped__.__doc__
    assert func.__name__ == func.__wrapped__.__name__


def test_checked_classes_keep_their_signature():
    assert list(inspect.signature(kinkmap.SaltModel).parameters)[:2] == ["sigma0", "gamma_max"]
    assert "radius" in inspect.signature(PhysicalScene).parameters
    assert list(inspect.signature(kinkmap.sweep).parameters)[:2] == ["D", "sigma1"]
    assert {"negative_sigma", "physical"} <= set(inspect.signature(kinkmap.sweep).parameters)


def test_a_type_error_from_inside_passes_through_unchanged():
    """checked rewords only calls that do not bind; a TypeError raised inside the function
    (a bug) stays what it was."""
    @checks.checked
    def f(x, *, y=1):
        raise TypeError("inside")

    with pytest.raises(TypeError, match="^inside$") as info:
        f(1)
    assert not isinstance(info.value, KinkmapTypeError)
    with pytest.raises(KinkmapTypeError, match=r"unknown parameter 'yy' \(did you mean 'y'"):
        f(1, yy=2)


# -- the rule's own pieces -------------------------------------------------------------------

@pytest.mark.parametrize("value", [1, 1.5, np.float32(2), np.int8(3), np.array(4.0),
                                   np.uint64(5), -0.0])
def test_is_real_accepts(value):
    assert checks.is_real(value)
    assert isinstance(checks.real("x", value), float)


@pytest.mark.parametrize("value", [True, np.bool_(False), "1", b"1", None, 1j, [1],
                                   np.array([1.0]), np.array("1"), object()])
def test_is_real_refuses(value):
    assert not checks.is_real(value)
    with pytest.raises(KinkmapTypeError, match=r"x must be a real number"):
        checks.real("x", value)


@pytest.mark.parametrize("value", [[1, 2], (1.5,), np.arange(3), [[1.0, 2.0]], 3,
                                   np.array([1, 2], dtype=np.int16)])
def test_real_array_accepts(value):
    assert checks.real_array("x", value).dtype == np.float64


@pytest.mark.parametrize("value", ["1", [1, "2"], [True, False], np.array([1j]), None,
                                   [[1.0], [1.0, 2.0]], {1: 2}, {1.0}, [None],
                                   np.array(["a"]), [np.array([1.0, 2.0]), 3.0]])
def test_real_array_refuses(value):
    with pytest.raises(KinkmapTypeError, match=r"x must be a real number or an array"):
        checks.real_array("x", value)


def test_real_array_huge_and_non_finite():
    with pytest.raises(ValueError, match="too large for a float"):
        checks.real_array("x", [1, 10 ** 400])
    with pytest.raises(ValueError, match="x must hold finite values only"):
        checks.real_array("x", [1.0, math.nan], finite=True)


@pytest.mark.parametrize("value, error", [
    (5.0, KinkmapTypeError), ("5", KinkmapTypeError), (True, KinkmapTypeError),
    (0, ValueError), (11, ValueError), (10 ** 400, ValueError),
])
def test_count(value, error):
    assert checks.count("n", np.int32(5), maximum=10) == 5
    with pytest.raises(error, match=r"n must be an integer in \[1, 10\]"):
        checks.count("n", value, maximum=10)


def test_path():
    from pathlib import Path

    assert checks.path("p", Path("a/b")) == "a/b"
    for bad in (3, None, b"a"):
        with pytest.raises(KinkmapTypeError, match="p must be a path"):
            checks.path("p", bad)
    for bad, match in (("", "empty path"), ("a\0b", "NUL")):
        with pytest.raises(ValueError, match=match):
            checks.path("p", bad)


def test_suggest_prefers_the_closest_and_case_slips():
    assert checks.suggest("sigma", ["sigma1", "sigma0", "eta"]) == " (did you mean 'sigma1'?)"
    assert checks.suggest("d", ["D", "c"]) == " (did you mean 'D'?)"
    assert checks.suggest("zzz", ["D", "c"]) == ""


# -- the figures (kinkmap.plot) follow the same rule --------------------------------------

def _tiny_map():
    return kinkmap.sweep(D=[0.2, 0.4, 0.6], sigma1=[0.1, 0.2])


@pytest.mark.parametrize("call, names", [
    (lambda p, ds: p.phase_diagram(3), "ds"),
    (lambda p, ds: p.boundary_plot(3), "bnd"),
    (lambda p, ds: p.map_plot(ds, "omega", log="yes"), "log"),
    (lambda p, ds: p.map_plot(ds, 3), "var"),
    (lambda p, ds: p.select_2d(ds, sel=3), "sel"),
    (lambda p, ds: p.phase_diagram(ds, x=1.5), "x"),
    (lambda p, ds: p.save_figure(p.phase_diagram(ds), "never.png", dpi=True), "dpi"),
    (lambda p, ds: p.save_figure(p.phase_diagram(ds), "never.png", dpi="x"), "dpi"),
    (lambda p, ds: p.save_figure(p.phase_diagram(ds), 42), "path"),
    (lambda p, ds: p.phase_diagram(ds, vra="omega"), "'var'"),
])
def test_plot_arguments_of_the_wrong_type_are_kinkmap_type_errors(call, names, tmp_path,
                                                                   monkeypatch):
    from kinkmap import plot

    monkeypatch.chdir(tmp_path)
    with pytest.raises(TypeError) as info:
        call(plot, _tiny_map())
    assert isinstance(info.value, kinkmap.KinkmapTypeError)
    assert names in str(info.value)
    assert not (tmp_path / "never.png").exists()


def test_plot_dpi_out_of_range_is_a_value_error(tmp_path):
    from kinkmap import plot

    with pytest.raises(ValueError, match=r"dpi must be an integer in \[10, 1,200\]"):
        plot.save_figure(plot.phase_diagram(_tiny_map()), tmp_path / "f.png", dpi=1)
