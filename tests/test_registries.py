"""Tests for the registries: variables (kinkmap.variables), method options (Option) and the
public sweep plan (SweepPlan).

Expected names, units, defaults and bounds are written out here, not read from the
package, so that a change in a registry shows up as a failure; the plan's blocks are
checked bitwise against the eager sweep (a block of a grid is that part of the grid).
"""

import ast
import pathlib

import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap import METHODS, SweepPlan, open_map, save_map, sweep, variables
from kinkmap.solvers import Option

PACKAGE = pathlib.Path(kinkmap.__file__).parent
REGIMES = "oscillation kink equilibrium separatrix unresolved invalid"
EBM_STATUS = ("valid omega_sq_nonpositive J_positive orbit_not_crossing_zero orbit_kinks "
              "degenerate_orbit")
# units in the scene's length unit l
UNITS = {"D": "1/l", "sigma1": "1/l^3", "c": "1/l^2", "J": "1/l^3", "r": "l", "eta": "mol/L",
         "omega": "1/l", "period": "l", "s_kink": "l", "kappa_max": "1/l", "kappa_min": "1/l",
         "rel_error": "1", "omega_rel_error": "1", "kappa": "1/l", "dkappa": "1/l^2",
         "s": "l", "sigma1_critical": "1/l^3", "eta_critical": "mol/L"}


# ----------------------------------------------------------------------- variables
def test_every_output_of_every_method_is_registered_with_its_dtype():
    for m in METHODS.values():
        for o in m.outputs + m.default_outputs:
            assert o in variables.VARIABLES, (m.name, o)
    expected = {"regime": np.int8, "kink": np.bool_, "ebm_status": np.int8,
                "kink_mismatch": np.bool_, "omega": np.float64, "rel_error": np.float64}
    for name, dtype in expected.items():
        assert variables.dtype_of(name) == np.dtype(dtype), name
        assert variables.dtype_of(f"{name}_rk4") == np.dtype(dtype), name


def test_units_are_the_scene_units():
    for name, units in UNITS.items():
        assert variables.attrs_for(name)["units"] == units, name
        assert "scene_units" not in variables.attrs_for(name)


def test_units_use_udunits_syntax():
    # products by a space, quotients by "/", groups in parentheses, integer powers by "^":
    # no "**", no "per", no Unicode (tests/io/test_cf.py parses what reaches the files)
    allowed = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789/^ ()")
    for v in list(variables.VARIABLES.values()) + list(variables.COORDINATES.values()):
        assert set(v.units) <= allowed and v.units, v.name


def test_split_and_build_names():
    assert variables.split_name("kappa_max_rk4") == ("kappa_max", "rk4")
    assert variables.split_name("kappa_max") == ("kappa_max", None)
    assert variables.split_name("omega_rel_error_ebm") == ("omega_rel_error", "ebm")
    assert variables.split_name("regime_exact") == ("regime", "exact")
    assert variables.split_name("omega_spline") == ("omega_spline", None)   # not a method
    for m in METHODS:
        for base in ("regime", "kink", "s_kink", "kink_mismatch"):
            name = variables.variable_name(base, m, single=False)
            assert name == f"{base}_{m}"
            assert variables.split_name(name) == (base, m)
            assert variables.variable_name(base, m, single=True) == base


def test_attrs_carry_the_methods_own_nan_reason():
    assert variables.attrs_for("s_kink")["nan_reason"] == \
        "regime is not kink (or the method gives none)"
    ebm = "the energy balance method gives no kink arclength"
    assert variables.attrs_for("s_kink_ebm")["nan_reason"] == ebm
    assert variables.attrs_for("s_kink", method="ebm")["nan_reason"] == ebm
    assert variables.attrs_for("s_kink_ebm")["method"] == "ebm"
    assert "method" not in variables.attrs_for("s_kink", method="ebm")
    flags = variables.attrs_for("regime_rk4")
    assert flags["flag_values"].dtype == np.int8 and flags["flag_meanings"] == REGIMES
    assert variables.attrs_for("ebm_status")["flag_meanings"] == EBM_STATUS
    with pytest.raises(ValueError, match="unknown variable 'omgea'.*did you mean 'omega'"):
        variables.attrs_for("omgea")


def test_sweep_writes_the_registry_attributes():
    ds = sweep(D=[0.3, 0.6], sigma1=[1e-3, 0.1], c=0.01, method=["exact", "ebm"])
    for name in ds.variables:
        expect = variables.attrs_for(name)
        assert set(expect) <= set(ds[name].attrs), name
        assert ds[name].dtype == variables.dtype_of(name), name
    assert ds["D"].attrs["units"] == "1/l" and ds["sigma1"].attrs["units"] == "1/l^3"
    assert "litre" in ds.attrs["comment"]


def test_labels_in_mathtext_and_plain_text():
    assert variables.label("D") == "initial curvature D (1/l)"
    assert variables.label("sigma1") == r"interfacial factor $\sigma_1$ (1/l$^3$)"
    assert variables.label("sigma1", tex=False) == "interfacial factor sigma1 (1/l^3)"
    assert variables.label("eta", tex=False) == "salt concentration eta (mol/L)"
    assert variables.label("omega_ebm") == r"$\omega$ (1/l)"
    assert variables.label("rel_error") == "estimated relative error (dimensionless)"
    assert variables.label("gamma_max") == \
        r"saturation surface excess $\Gamma_\mathrm{max}$ (mol/m$^2$)"
    assert variables.label("foo", {"units": "m"}) == "foo (m)"       # not registered
    assert variables.short_label("sigma1") == r"$\sigma_1$"
    assert variables.short_label("sigma1", tex=False) == "sigma1"
    assert variables.title("regime") == "Kink phase diagram"
    assert variables.title("kink") == "curvature reaches the kink limit r|kappa| = 1"


def test_labels_render_in_matplotlib():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    for name in list(variables.VARIABLES) + list(variables.COORDINATES):
        ax.set_xlabel(variables.label(name))
        ax.set_title(variables.title(name))
        fig.canvas.draw()             # a mathtext error raises here


def test_is_regime_and_is_flag():
    ds = sweep(D=[0.3, 0.6], sigma1=1e-3, method=["exact", "ebm"])
    assert variables.is_regime(ds.regime_ebm) and variables.is_flag(ds.regime_ebm)
    assert variables.is_flag(ds.ebm_status_ebm) and not variables.is_regime(ds.ebm_status_ebm)
    assert not variables.is_flag(ds.omega_ebm)


def test_open_map_reads_the_units_of_version_0_1_0_files(tmp_path):
    ds = sweep(D=[0.3, 0.6], sigma1=[1e-3, 0.1], c=0.01)
    old = ds.copy()
    for name, units in (("D", "1/l"), ("sigma1", "1/l^3"), ("omega", "1/l"), ("s_kink", "l")):
        old[name].attrs.update(units="1", scene_units=units)
    save_map(old, tmp_path / "old.nc")
    with xr.open_dataset(tmp_path / "old.nc") as raw:
        assert raw["D"].attrs["units"] == "1" and raw["D"].attrs["scene_units"] == "1/l"
    back = open_map(tmp_path / "old.nc")
    for name in ("D", "sigma1", "omega", "s_kink"):
        assert back[name].attrs["units"] == ds[name].attrs["units"], name
        assert "scene_units" not in back[name].attrs
        assert back[name].values.tobytes() == ds[name].values.tobytes()


# ----------------------------------------------------------------------- method options
def test_option_declarations():
    assert METHODS["ebm"].options["variant"].choices == ("consistent", "published")
    assert METHODS["ebm"].options["variant"].default == "consistent"
    assert METHODS["rk4"].options["s_max"].default == 2000.0
    assert METHODS["rk4"].options["h"].default == 0.0          # 0: the controlled mode
    assert METHODS["rk4"].options["rtol"].default == 1e-9
    assert METHODS["exact"].options["rtol"].default == 1e-12
    flags = {k: o.flag for m in METHODS.values() for k, o in m.options.items()}
    assert flags == {"rtol": "--rtol", "h": "--h", "s_max": "--s-max", "variant": "--variant"}
    for m in METHODS.values():
        assert m.defaults == {k: o.default for k, o in m.options.items()}
        assert m.check_options({}) == m.defaults
        for o in m.options.values():
            assert o.help and o.name and (o.bounds is None) != (o.choices is None)


@pytest.mark.parametrize("method, key, value, match", [
    ("exact", "rtol", 1e-16, r"exact option rtol must lie in \[1e-15, 0.01\], got rtol=1e-16"),
    ("exact", "rtol", "tight", r"exact option rtol must be a real number in \[1e-15, 0.01\]; "
                               r"got rtol='tight' \(a str\)"),
    ("rk4", "h", 11.0, r"rk4 option h must lie in \[0, 10\], got h=11.0"),
    ("rk4", "s_max", float("nan"), r"rk4 option s_max must lie in \[1e-06, 1e\+08\]"),
    ("ebm", "variant", "publshed", r"ebm option variant must be one of \['consistent', "
                                   r"'published'\], got variant='publshed' \(did you mean "
                                   r"'published'\?\)"),
])
def test_option_errors_name_parameter_value_and_range(method, key, value, match):
    with pytest.raises(ValueError, match=match):
        METHODS[method].check_options({key: value})


def test_options_checked_together():
    with pytest.raises(ValueError, match=r"s_max/h = 1e\+10 steps per point exceeds"):
        METHODS["rk4"].check_options({"h": 1e-6, "s_max": 1e4})


def test_option_type():
    opt = Option("x", 1.0, "a number", bounds=(0.0, 2.0))
    assert opt.check(2) == 2.0 and isinstance(opt.check(2), float)
    with pytest.raises(ValueError, match=r"^x must lie in \[0, 2\], got x=3$"):
        opt.check(3)


def test_boundary_takes_the_ebm_variants():
    with pytest.raises(ValueError, match=r"ebm_variant must be one of \['consistent', "
                                         r"'published'\], got ebm_variant='printed'"):
        kinkmap.boundary([0.5], ebm_variant="printed")
    assert kinkmap.boundary([0.5]).attrs["ebm_variant"] == "consistent"


def test_cost_hint_is_relative_to_exact():
    assert METHODS["exact"].cost_per_point(METHODS["exact"].defaults) == 1.0
    rk4 = METHODS["rk4"]
    assert rk4.cost_per_point({"h": 0.05, "s_max": 2000.0}) == 4.0   # 2**20 exact ~ 2**18 rk4
    assert rk4.cost_per_point(rk4.defaults) == 5.0          # controlled, rtol 1e-9
    assert rk4.cost_per_point({"h": 0.005, "s_max": 2000.0}) == pytest.approx(40.0)


def test_no_branching_on_a_method_name_outside_the_methods():
    # a comparison of a method's name with a literal belongs in the method objects
    names = set(METHODS)
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Compare):
                consts = [c.value for c in [node.left, *node.comparators]
                          if isinstance(c, ast.Constant)]
                assert not (set(consts) & names), f"{path.name}:{node.lineno}"


# What differs between methods lives in the method objects (kinkmap.solvers): outside that
# package nothing keys a table by method names, looks a method up by a literal name, writes
# or parses the option attributes itself, or reaches a module through importlib.


def _modules_outside_solvers():
    """(path relative to the package, parsed tree) of every module outside kinkmap.solvers."""
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel.split("/")[0] != "solvers":
            yield rel, ast.parse(path.read_text(encoding="utf-8"))


def _method_literal_sites(tree, names):
    """Line numbers and kinds of the method-keyed literals in `tree`."""
    def is_name(node):
        return isinstance(node, ast.Constant) and node.value in names

    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript) and is_name(node.slice):
            yield node.lineno, f"subscript [{node.slice.value!r}]"       # METHODS["ebm"]
        elif isinstance(node, ast.Dict) and any(is_name(k) for k in node.keys if k):
            yield node.lineno, "dict keyed by method names"            # {"ebm": ...}
        elif isinstance(node, ast.Call):
            func = node.func
            if isinstance(func, ast.Name) and func.id == "dict" and \
                    any(k.arg in names for k in node.keywords):
                yield node.lineno, "dict keyed by method names"        # dict(ebm=...)
            elif isinstance(func, ast.Attribute) and func.attr == "get" and node.args and \
                    is_name(node.args[0]):
                yield node.lineno, f"get({node.args[0].value!r})"      # STYLES.get("ebm")


def _option_attribute_sites(tree, names):
    """Line numbers of option attribute names built or matched outside the codec
    (``f"option_{m}_{k}"``, ``"option_ebm_variant"``, ``startswith("option_")``)."""
    prefix = "option_"
    docstrings = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr)
                  and isinstance(node.value, ast.Constant)}
    fstring_parts = {id(v) for node in ast.walk(tree) if isinstance(node, ast.JoinedStr)
                     for v in node.values}
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr) and node.values and \
                isinstance(node.values[0], ast.Constant) and \
                str(node.values[0].value).startswith(prefix):
            yield node.lineno
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                id(node) not in docstrings | fstring_parts and (node.value == prefix or any(
                    node.value.startswith(f"{prefix}{m}_") for m in names)):
            yield node.lineno


def _importlib_sites(rel, tree):
    """Line numbers of modules reached by name: ``importlib.import_module``,
    ``__import__``, ``sys.modules[...]`` and ``sys.modules.get``. A package's __init__
    loading its own submodules (``f"{__name__}.x"``: downwards) and a module's
    ``sys.modules[__name__]`` (itself) are not reaches."""
    def own_name(node):
        return isinstance(node, ast.Name) and node.id == "__name__"

    def own_submodule(arg):
        return rel.endswith("__init__.py") and isinstance(arg, ast.JoinedStr) and \
            arg.values and isinstance(arg.values[0], ast.FormattedValue) and \
            own_name(arg.values[0].value) and len(arg.values) > 1 and \
            isinstance(arg.values[1], ast.Constant) and str(arg.values[1].value).startswith(".")

    def is_sys_modules(node):
        return isinstance(node, ast.Attribute) and node.attr == "modules" and \
            isinstance(node.value, ast.Name) and node.value.id == "sys"

    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            loads = (isinstance(func, ast.Attribute) and func.attr == "import_module") or \
                (isinstance(func, ast.Name) and func.id in ("import_module", "__import__"))
            if loads and not (node.args and own_submodule(node.args[0])):
                yield node.lineno
            if isinstance(func, ast.Attribute) and func.attr == "get" and \
                    is_sys_modules(func.value):
                yield node.lineno
        elif isinstance(node, ast.Subscript) and is_sys_modules(node.value) and \
                not own_name(node.slice):
            yield node.lineno


def test_no_method_keyed_literals_outside_the_methods():
    names = set(METHODS)
    found = [f"{rel}:{line} {what}" for rel, tree in _modules_outside_solvers()
             for line, what in _method_literal_sites(tree, names)]
    assert not found, "method-keyed literals outside kinkmap.solvers:\n" + "\n".join(found)


def test_option_attributes_only_through_the_methods_codec():
    # Method.option_attrs / options_from_attrs and solvers.recorded_options
    names = set(METHODS)
    found = [f"{rel}:{line}" for rel, tree in _modules_outside_solvers()
             for line in _option_attribute_sites(tree, names)]
    assert not found, "option_ attributes built or parsed outside the codec: " + \
        ", ".join(found)


def test_no_module_reaches_another_through_importlib():
    found = [f"{rel}:{line}" for rel, tree in _modules_outside_solvers()
             for line in _importlib_sites(rel, tree)]
    assert not found, "modules reached by name (an import the import graph does not " \
        "show): " + ", ".join(found)


def test_the_checks_see_the_sites_they_look_for():
    names = {"ebm", "rk4"}
    tree = ast.parse('''
STYLES = {"ebm": 1}
x = METHODS["rk4"].options
y = dict(ebm=2)
z = STYLES.get("ebm")
a = f"option_{m}_{k}"
b = attrs.get("option_ebm_variant")
c = [k for k in attrs if k.startswith("option_")]
m = importlib.import_module(f"{__package__}.sweep")
n = sys.modules["kinkmap.sweep"]
o = sys.modules.get("kinkmap.io")
sys.modules[__name__].__class__ = object
''')
    assert sorted(line for line, _ in _method_literal_sites(tree, names)) == [2, 3, 4, 5]
    assert sorted(_option_attribute_sites(tree, names)) == [6, 7, 8]
    assert sorted(_importlib_sites("budget.py", tree)) == [9, 10, 11]
    own = ast.parse('importlib.import_module(f"{__name__}.{name}")')
    assert list(_importlib_sites("cli/__init__.py", own)) == []
    assert list(_importlib_sites("budget.py", own)) == [1]


def test_no_module_imports_another_modules_private_names():
    for path in sorted(PACKAGE.rglob("*.py")):
        if "_kernels" in path.parts:
            continue          # the kernel package's modules share its private layers
        name = str(path.relative_to(PACKAGE).with_suffix(""))
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level >= 1 and node.module and \
                    not node.module.startswith("_"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert not private, f"{name}.py imports {private} from .{node.module}"
        # nor reaches them as module attributes (``sweep._axis``)
        modules = {a.asname or a.name for node in ast.walk(tree)
                   if isinstance(node, ast.ImportFrom) and node.level >= 1
                   for a in node.names if (PACKAGE / f"{a.name}.py").exists()
                   or (PACKAGE / a.name / "__init__.py").exists()     # a package (solvers)
                   or (PACKAGE / (node.module or "") / f"{a.name}.py").exists()}
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and \
                    node.value.id in modules and node.attr.startswith("_") and \
                    not node.attr.startswith("__"):
                raise AssertionError(f"{name}.py:{node.lineno} reaches "
                                     f"{node.value.id}.{node.attr}")


# ----------------------------------------------------------------------- the sweep plan
def attrs_equal(a, b):
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


GRID = dict(D=np.linspace(-0.9, 0.95, 9), sigma1=np.geomspace(1e-4, 0.3, 5), c=[0.0, 0.01],
            method=["exact", "rk4", "ebm"], h=0.1)


def test_plan_interface():
    plan = SweepPlan.from_kwargs(GRID)
    assert plan.dims == ["c", "sigma1", "D"] and plan.shape == (2, 5, 9) and plan.size == 90
    assert [m.name for m in plan.methods] == ["exact", "rk4", "ebm"]
    assert plan.options["rk4"] == {"h": 0.1, "s_max": 2000.0}
    names = plan.output_names()
    assert names[:2] == ["regime_exact", "kink_exact"] and names[-1] == "kink_mismatch_ebm"
    dtypes = plan.dtypes()
    assert dtypes["regime_rk4"] == np.int8 and dtypes["kink_exact"] == bool
    assert dtypes["ebm_status_ebm"] == np.int8 and dtypes["omega_rel_error_rk4"] == np.float64
    assert plan.bytes_per_point() > sum(d.itemsize for d in dtypes.values()) // 2
    assert plan.normalise_chunks(4) == {"c": 4, "sigma1": 4, "D": 4}
    assert plan.normalise_chunks({"D": 3}) == {"D": 3}
    with pytest.raises(ValueError, match="chunks names 'eta', which is not a swept"):
        plan.normalise_chunks({"eta": 3})


def test_plan_template_is_the_lazy_sweep():
    plan = SweepPlan.from_kwargs(GRID)
    tmpl = plan.template()
    lazy = sweep(**GRID, chunks={})
    assert list(tmpl.data_vars) == list(lazy.data_vars) == plan.output_names()
    for v in tmpl.data_vars:
        assert tmpl[v].chunks is not None and tmpl[v].dtype == plan.dtypes()[v]
        assert attrs_equal(tmpl[v].attrs, lazy[v].attrs), v
    assert {k: a for k, a in tmpl.attrs.items() if k != "history"} == \
        {k: a for k, a in lazy.attrs.items() if k != "history"}


def test_plan_blocks_are_the_eager_sweep_bitwise():
    plan = SweepPlan.from_kwargs(GRID)
    eager = sweep(**GRID)
    block = {"c": plan.values["c"][1:], "sigma1": plan.values["sigma1"][1:4],
             "D": plan.values["D"][2:7]}
    got = plan.compute_block(block, parallel=False)
    assert list(got) == plan.output_names()
    for v, arr in got.items():
        ref = eager[v].values[1:, 1:4, 2:7]
        assert arr.dtype == ref.dtype and arr.tobytes() == ref.tobytes(), v
    seen = []
    plan.compute_block(block, progress=lambda done, total, m: seen.append((done, total, m)))
    assert seen == [(15, 15, "exact"), (15, 15, "rk4"), (15, 15, "ebm")]   # 1 x 3 x 5


def test_plan_refuses_what_is_not_part_of_a_plan():
    with pytest.raises(ValueError, match="a sweep plan takes no 'chunks'"):
        SweepPlan(D=[0.5], sigma1=0.0, chunks=4)
    with pytest.raises(ValueError, match="D .* is required"):
        SweepPlan.from_kwargs({"sigma1": 0.0})
    with pytest.raises(ValueError, match="unknown option 'hh'.*did you mean 'h'"):
        SweepPlan(D=[0.5], sigma1=0.0, method="rk4", hh=0.1)


def test_check_axis():
    from kinkmap.grids import check_axis

    assert check_axis("c", 3) == 3.0
    np.testing.assert_array_equal(check_axis("D", [0.1, 0.2]), [0.1, 0.2])
    with pytest.raises(ValueError, match=r"D has a duplicated value 0.2 \(at index 2\)"):
        check_axis("D", [0.1, 0.2, 0.2])
    with pytest.raises(ValueError, match="c must be finite, got c=inf"):
        check_axis("c", float("inf"))
