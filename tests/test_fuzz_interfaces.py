"""Fuzz over the interfaces (hypothesis): every CLI option of every command, every API
parameter, with valid, extreme and wrong-typed values.

The promise (docs/usage.md, "Errors: one line, kinkmap's own"):

* the command line ends every run with exit status 0, or 2 and exactly one stderr line
  ``kinkmap: error: ...`` (after any ``kinkmap: note:`` / ``kinkmap: warning:`` lines, and
  ``kinkmap: debug:`` ones with ``--verbose``);
  never a traceback, never a line that is not kinkmap's, never a temporary file's name;
  exit 1 would be a kinkmap bug (an unexpected exception) and fails here;
* the API raises only kinkmap's ``ValueError`` (a bad value) or
  :class:`kinkmap.checks.KinkmapTypeError` (a wrong type; also a ValueError), and the
  message names the parameter.

The CLI's options are read from its parser, so a new flag is fuzzed with no change here
(with the generic pool of hostile values, unless :data:`POOLS` gives it its own). Values
are drawn from pools, never from open ranges: a valid but huge request (10^7 boundary
points) would be slow, not wrong. Grids are tiny and examples bounded; the draws are the
same on every run (the profile of tests/conftest.py). A few runs go through a real
``python -m kinkmap`` subprocess.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

import kinkmap
from kinkmap import checks
from kinkmap.checks import KinkmapTypeError
from kinkmap.cli import build_parser, main
from kinkmap.grids import check_axis, spacing
from kinkmap.units import PhysicalScene, quantity

ROOT = Path(__file__).resolve().parents[1]
TEMPORARY = re.compile(r"\.(?:tmp|old)-\d+-[0-9a-f]{6,}")

# -- the workspace every CLI example runs in ------------------------------------------------

CFG = "cfg.toml"
BADCFG = "bad.toml"
TEXT = "notes.txt"
EMPTY = "empty.nc"
DIR = "adir"
MISSING = "missing.nc"
MAP = "map.nc"
BOUNDARY = "bnd.nc"
SCENE = "scene.toml"
UNWRITABLE = "/proc/kinkmap-fuzz-out"      # a directory nobody may create files in

TINY_SCENE = """\
title = "tiny"
[common]
c = 0.01
[maps.a]
D = { start = 0.1, stop = 0.9, num = 3 }
sigma1 = { start = 1e-3, stop = 0.1, num = 3, spacing = "log" }
method = ["exact", "ebm"]
[figure1]
D = 0.8
sigma1 = 1e-5
periods = 1.0
num = 51
h = 0.05
[figure2]
D = [0.8]
sigma1 = 1e-5
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    ws = tmp_path_factory.mktemp("fuzz_cli")
    (ws / CFG).write_text("D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\n")
    (ws / BADCFG).write_text("D = [0.2, 0.5\n")
    (ws / TEXT).write_text("not a map\n")
    (ws / EMPTY).write_bytes(b"")
    (ws / DIR).mkdir()
    (ws / SCENE).write_text(TINY_SCENE)
    kinkmap.save_map(kinkmap.sweep(D=[0.2, 0.5, 0.8], sigma1=[0.0, 0.1], c=0.01), ws / MAP)
    kinkmap.boundary([0.3, 0.6], c=0.01).to_netcdf(ws / BOUNDARY, engine="netcdf4")
    return ws


# -- value pools ----------------------------------------------------------------------------

BAD_NUMBERS = ["", " ", "abc", "nan", "inf", "-inf", "1e308", "-1e308", "1e400", "-1e400",
               "0x10", "1,2", "1e-400", "é"]
GENERIC = BAD_NUMBERS + ["-1", "0", "1e18", "a=b", ":", "1:2:3", DIR, MISSING, TEXT]
PLOT_OUT = ["f.png", "f.pdf", "f.txt", DIR, f"{UNWRITABLE}.png", "", "sub/f.png"]

POOLS = {
    "--D": ["0.5", "0.2,0.5", "0.1:0.9:3", "0.1:0.9:3:log", "0", "1", "2", "-0.5", "1e308",
            "0.5:0.6:1000000000000", "0.1:0.9:-1", "0.1:0.9:2.5", "a:b:c", "0.1:0.9",
            "1,,2", "nan", "0.1:0.9:3:lin"],
    "--sigma1": ["0.1", "0", "-0.3", "1e308", "-1e308", "1e-320", "nan", "abc", ""],
    "--eta": ["0.001", "0", "-1", "1e308", "nan", "1e-300", "x"],
    "--c": ["0.01", "-1", "1e308", "-1e308", "nan", "0", "c"],
    "--J": ["0", "0.001", "-1", "1e308", "nan", "J"],
    "--r": ["1", "0.5", "0", "-1", "1e-308", "1e308", "inf"],
    "--rtol": ["1e-10", "0", "1", "-1", "1e-15", "1e-20", "1e308", "nan", "tight"],
    "--h": ["0", "0.05", "0.5", "1e-7", "-1", "11", "nan", "fast"],
    "--s-max": ["10", "2000", "0", "-1", "1e9", "1e308"],
    "--variant": ["consistent", "published", "printed", ""],
    "--method": ["exact", "rk4", "ebm", "all", "exact,ebm", "rk5", "", ",", "EXACT"],
    "--salt": ["model=linear", "increment=0.001", "K=nan", "sigma0=1e308", "model=sea",
               "temperature=-1", "abc", "=1", f"file={MISSING}", f"file={DIR}",
               "extrapolate=yes", "gamma_max=-4e-7", "sigma0=x"],
    "--periods": ["1", "2", "0", "-1", "1e308", "nan"],
    "--m": ["0.2", "1e308", "-1e308", "nan", "m"],
    "--plot": PLOT_OUT,
    "--along": ["sigma1", "eta", "x"],
    "--sigma1-range": ["-1,1", "1,-1", "0,0", "1", "a,b", "-1e308,1e308", "nan,1", "0,1e400"],
    "--eta-range": ["0,1", "0,1e308", "-1,1", "1,0", "0,0.5", "0"],
    "--over": ["c=0,0.01", "cc=1", "J=-1", "c=0:1:1000000000000", "sigma0=0.06,0.07", "c=",
               "=1", "r=0", "c=abc", "gamma_max=1e-6,2e-6"],
    "--output": ["out.csv", "out.nc", "out.zarr", "out.txt", DIR, f"{UNWRITABLE}.nc", "",
                 "sub/out.nc"],
    "--scale": ["1", "0.5", "0", "-1", "101", "1e308", "nan", "0.01"],
    "--chunk-points": ["1", "4", "0", "-1", "1e18", "1e3", "2.5", "1e400", "abc", "2**53"],
    "--scheduler": ["local:0", "local:x", "foo", "", "local:-1"],   # no valid one: no cluster
    "--var": ["regime", "omega", "ebm_error", "r_kappa_max", "omgea", "", "kink", "s_kink"],
    "--x": ["D", "sigma1", "c", "x", ""],
    "--y": ["D", "sigma1", "eta", "y", ""],
    "--sel": ["c=0.01", "c=abc", "x=1", "=1", "c", "D=0.5"],
    "--title": ["t", "", "$\\alpha$", "$bad{", "a\nb"],
    "--dpi": ["72", "150", "0", "-1", "abc", "2.5", "1e400", "1e18"],
    "--out": ["outdir", TEXT, UNWRITABLE, "", "sub/outdir"],
    "--scene": [SCENE, MISSING, DIR, TEXT, BADCFG],
}
# flags fuzzed without a value; --debug re-raises by design, so it is not drawn
SKIP = {"--debug", "--help", "--version"}
POSITIONALS = {
    "sweep": [CFG, BADCFG, MISSING, DIR, TEXT, ""],
    "plot": [MAP, BOUNDARY, MISSING, DIR, TEXT, EMPTY, ""],
    "info": [MAP, BOUNDARY, MISSING, DIR, TEXT, EMPTY, ""],
    "convert": [MAP, MISSING, DIR, TEXT, EMPTY, "", "conv.nc", "conv.zarr",
                f"{UNWRITABLE}.nc"],
}
# valid starting points, overridden by the drawn flags (argparse: the last value wins)
BASES = {
    "orbit": [["--D", "0.5", "--sigma1", "0.1"], ["--D", "0.8", "--eta", "0.001"],
              ["--D", "0.5", "--sigma1", "0.1", "--method", "all"], []],
    "boundary": [["--D", "0.3,0.6"], ["--D", "0.5", "--along", "eta"], []],
    "sweep": [[CFG, "-o", "s.nc"], [CFG, "-o", "s.zarr"], [CFG], []],
    "plot": [[MAP, "-o", "p.png"], [BOUNDARY, "-o", "pb.png"], [MAP]],
    "info": [[MAP], [BOUNDARY]],
    "convert": [[MAP, "conv.zarr"], [MAP, "conv.nc"]],
    "run": [["--scene", SCENE, "-o", "runout"]],
    "reproduce": [["--scene", SCENE, "-o", "repout"]],
}
EXAMPLES = {"orbit": 40, "boundary": 30, "sweep": 20, "plot": 12, "info": 10, "convert": 10,
            "run": 5, "reproduce": 4}


def _subcommands():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, sub.choices


def _options(subparser):
    """(flag, takes a value) for every option of a subcommand, its first long name."""
    out = []
    for action in subparser._actions:
        if not action.option_strings or set(action.option_strings) & SKIP:
            continue
        flag = next((s for s in action.option_strings if s.startswith("--")),
                    action.option_strings[0])
        out.append((flag, action.nargs != 0))
    return out


def _pool(flag):
    if flag in POOLS:
        return POOLS[flag]
    if flag == "-o":
        return POOLS["--output"]
    return GENERIC


@st.composite
def argvs(draw, command, subparser):
    argv = [command] + list(draw(st.sampled_from(BASES.get(command, [[]]))))
    if command in POSITIONALS and draw(st.booleans()):
        n = sum(1 for a in subparser._actions if not a.option_strings and a.nargs != "?")
        n = max(n, 1)
        argv[1:1 + n] = [draw(st.sampled_from(POSITIONALS[command])) for _ in range(n)]
    for flag, takes_value in draw(st.lists(st.sampled_from(_options(subparser)), unique=True,
                                           max_size=4)):
        if not takes_value:
            argv.append(flag)
            continue
        value = draw(st.sampled_from(_pool(flag)))
        argv += [f"{flag}={value}"] if draw(st.booleans()) else [flag, value]
    return argv


def check_run(status, err, argv):
    """The CLI's promise for one run."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert status in (0, 2), (argv, status, err)
    assert "Traceback" not in err, (argv, err)
    assert not TEMPORARY.search(err), (argv, err)
    for ln in lines:
        assert ln.startswith(("kinkmap: error: ", "kinkmap: note: ", "kinkmap: warning: ",
                              "kinkmap: debug: ", "kinkmap: interrupted")), (argv, ln)
    errors = [ln for ln in lines if ln.startswith("kinkmap: error: ")]
    if status == 2:
        assert len(errors) == 1 and lines[-1] == errors[0], (argv, err)
    else:
        assert not errors, (argv, err)


@pytest.mark.parametrize("command", sorted(EXAMPLES))
def test_cli_options_fuzz(command, workspace, capsys, monkeypatch):
    """Every option of `command` with valid, extreme and wrong values: exit 0, or exit 2
    and one line; never a traceback, a foreign line or a temporary file's name."""
    monkeypatch.chdir(workspace)
    _, commands = _subcommands()
    subparser = commands[command]

    @settings(max_examples=EXAMPLES[command], deadline=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(argvs(command, subparser))
    def one(argv):
        note(repr(argv))
        capsys.readouterr()
        status = main(argv)
        check_run(status, capsys.readouterr().err, argv)

    one()


@pytest.mark.parametrize("command", ["orbit", "boundary", "info", "convert", "sweep", "plot"])
def test_cli_each_value_once(command, workspace, capsys, monkeypatch):
    """Every value of every flag's pool, once, on a valid starting point: the draws above
    need not pick each (the cheap commands; the others are left to the fuzz)."""
    monkeypatch.chdir(workspace)
    _, commands = _subcommands()
    base = BASES[command][0]
    for flag, takes_value in _options(commands[command]):
        for value in (_pool(flag) if takes_value else [None]):
            argv = [command, *base] + ([flag] if value is None else [f"{flag}={value}"])
            capsys.readouterr()
            status = main(argv)
            check_run(status, capsys.readouterr().err, argv)


def test_every_flag_has_a_pool_or_the_generic_one():
    """Each command's options are fuzzed; the pools name only flags that exist."""
    _, commands = _subcommands()
    flags = {flag for sub in commands.values() for flag, _ in _options(sub)}
    assert set(POOLS) <= flags | {"--output"}, set(POOLS) - flags
    assert set(commands) == set(EXAMPLES), set(commands) ^ set(EXAMPLES)


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=st.lists(st.sampled_from(["--version", "-q", "--quiet", "frobnicate", "", "-x",
                                      "--force", "orbit", "--D", "0.5", "--help", "info"]),
                     max_size=3))
def test_top_level_fuzz(capsys, argv):
    capsys.readouterr()
    status = main(argv)
    captured = capsys.readouterr()
    if "--help" in argv or "--version" in argv:
        assert status in (0, 2)
        return
    check_run(status, captured.err, argv)


# -- the extreme values the issue names, one by one (in-process) ----------------------------

@pytest.mark.parametrize("argv, fragment", [
    (["sweep", CFG, "--chunk-points", "1e18"], "argument --chunk-points: must be at most"),
    (["sweep", CFG, "--chunk-points", "-1"], "argument --chunk-points"),
    (["sweep", CFG, "--chunk-points", "10000000000000000000"], "argument --chunk-points"),
    (["orbit", "--D", "0.5", "--sigma1", "0.1", "--J", "-1"], "argument --J: J must be >= 0"),
    (["orbit", "--D", "0.5", "--sigma1", "0.1", "--r", "0"], "argument --r: r must be > 0"),
    (["orbit", "--D", "0.5", "--sigma1", "0.1", "--rtol", "1e308"], "argument --rtol"),
    (["orbit", "--D", "0.5", "--sigma1", "0.1", "--method", "rk4", "--s-max", "inf"],
     "argument --s-max"),
    (["orbit", "--D", "0.5", "--eta", "1e308"], "eta = 1e+308 mol/L gives sigma"),
    (["orbit", "--D", "1e308", "--sigma1", "0.1"], "D must satisfy"),
    (["boundary", "--D", "0.5:0.6:1000000000000"], "does not fit"),
    (["boundary", "--D", "0.5", "--sigma1-range", "-1,1"], "--sigma1-range=VALUE"),
    (["info", DIR], "is not a regular file"),
    (["sweep", DIR], "is a directory"),
    (["run", "--scene", DIR], "is a directory"),
    (["plot", MAP, "-o", DIR], "is a directory"),
])
def test_extreme_cli_values_are_one_line(argv, fragment, workspace, capsys, monkeypatch):
    monkeypatch.chdir(workspace)
    capsys.readouterr()
    status = main(argv)
    err = capsys.readouterr().err
    check_run(status, err, argv)
    assert status == 2 and fragment in err, err


@pytest.mark.parametrize("dpi", ["1", "100000"])
def test_dpi_out_of_range_names_the_flag(dpi, workspace, capsys, monkeypatch):
    monkeypatch.chdir(workspace)
    capsys.readouterr()
    status = main(["plot", MAP, "-o", "dpi.png", "--dpi", dpi, "--force"])
    err = capsys.readouterr().err
    assert status == 2 and "argument --dpi" in err, err


# -- what the CLI makes of exceptions --------------------------------------------------------

def _raising(exc):
    def execute(args, ui):
        raise exc
    return execute


def _run_info(monkeypatch, capsys, exc, *extra):
    from kinkmap.cli import info

    monkeypatch.setattr(info, "execute", _raising(exc))
    capsys.readouterr()
    status = main(["info", "x.nc", *extra])
    return status, capsys.readouterr().err


@pytest.mark.parametrize("exc", [RuntimeError("boom"), TypeError("unsupported operand"),
                                 KeyError("regime"), AttributeError("no attribute"),
                                 ZeroDivisionError("division by zero")])
def test_an_unexpected_exception_is_one_line_saying_it_is_a_bug(exc, monkeypatch, capsys):
    status, err = _run_info(monkeypatch, capsys, exc)
    assert status == 1                          # EXIT_BUG, not the 2 of bad input
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinkmap: error: internal error, a bug "
                                                   "in kinkmap: " + type(exc).__name__)
    assert "--debug" in lines[0] and "Traceback" not in err


def test_debug_shows_the_traceback_of_a_bug(monkeypatch, capsys):
    from kinkmap.cli import info

    monkeypatch.setattr(info, "execute", _raising(RuntimeError("boom")))
    with pytest.raises(RuntimeError, match="boom"):
        main(["info", "x.nc", "--debug"])


def test_kinkmaps_type_error_is_bad_input_not_a_bug(monkeypatch, capsys):
    status, err = _run_info(monkeypatch, capsys, KinkmapTypeError("D must be a real number"))
    assert status == 2 and err.strip() == "kinkmap: error: D must be a real number"


def test_memory_error_is_one_line(monkeypatch, capsys):
    status, err = _run_info(monkeypatch, capsys, MemoryError("Unable to allocate 7 TiB"))
    assert status == 2
    assert err.strip().startswith("kinkmap: error: not enough memory for this request "
                                  "(Unable to allocate 7 TiB); ask for fewer points")


@pytest.mark.parametrize("error", [
    IsADirectoryError(21, "Is a directory"), PermissionError(13, "Permission denied"),
    OSError(30, "Read-only file system"), OSError(28, "No space left on device"),
])
def test_a_failed_write_names_the_users_path_not_the_temporary_one(error, tmp_path, capsys,
                                                                   monkeypatch):
    """kinkmap.io.replace_atomically writes .NAME.tmp-PID-HEX and renames it onto NAME; an
    error of that rename (or of writing the temporary file) names NAME."""
    monkeypatch.chdir(tmp_path)
    real_replace = os.replace

    def replace(src, dst, *a, **k):
        if ".tmp-" in os.fspath(src):
            raise type(error)(error.errno, error.strerror, os.fspath(src), None,
                              os.fspath(dst))
        return real_replace(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", replace)
    capsys.readouterr()
    status = main(["boundary", "--D", "0.5", "-o", "b.csv"])
    err = capsys.readouterr().err
    check_run(status, err, "boundary -o b.csv")
    assert status == 2 and f"b.csv: {error.strerror}" in err and ".tmp-" not in err, err


def test_a_temporary_name_inside_a_message_is_the_users_path(monkeypatch, capsys):
    status, err = _run_info(monkeypatch, capsys, ValueError(
        "HDF5 error: unable to create file '/out/.m.nc.tmp-1234-0a1b2c3d4e5f'"))
    assert status == 2 and "'/out/m.nc'" in err and ".tmp-" not in err, err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="needs a POSIX user for whom a read-only directory is read-only")
def test_a_read_only_directory_is_one_line_naming_the_path(tmp_path, capsys, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        monkeypatch.chdir(tmp_path)
        capsys.readouterr()
        status = main(["boundary", "--D", "0.5", "-o", "ro/b.csv"])
        err = capsys.readouterr().err
    finally:
        ro.chmod(0o755)
    check_run(status, err, "boundary -o ro/b.csv")
    assert status == 2 and "ro/b.csv" in err and ".tmp-" not in err, err


# -- the real command line, in a subprocess -----------------------------------------------

def _kinkmap(cwd, *argv):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    return subprocess.run([sys.executable, "-m", "kinkmap", *argv], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


@pytest.mark.parametrize("argv, status, fragment", [
    (["orbit", "--D", "0.5", "--sigma1", "0.1", "--c", "1e308"], 0, None),
    (["orbit", "--D", "0.5", "--sigma1", "nan"], 2, "argument --sigma1: 'nan' is not a finite"),
    (["sweep", CFG, "--chunk-points", "1e18"], 2, "argument --chunk-points"),
    (["boundary", "--D", "0.1:0.9:1000000000000"], 2, "does not fit"),
    (["info", DIR], 2, "is not a regular file"),
])
def test_cli_subprocess(argv, status, fragment, workspace):
    proc = _kinkmap(workspace, *argv)
    check_run(proc.returncode, proc.stderr, argv)
    assert proc.returncode == status, proc.stderr
    if fragment:
        assert fragment in proc.stderr, proc.stderr


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux's /proc")
def test_cli_subprocess_unwritable_path_names_the_users_file(workspace):
    """/proc takes no new files: the temporary file beside the output cannot be made;
    the one line names the user's path, not the temporary name."""
    proc = _kinkmap(workspace, "boundary", "--D", "0.5", "-o", "/proc/kinkmap-fuzz.csv")
    check_run(proc.returncode, proc.stderr, "boundary -o /proc/...")
    assert proc.returncode == 2
    assert "/proc/kinkmap-fuzz.csv" in proc.stderr and ".tmp-" not in proc.stderr


# -- the API -------------------------------------------------------------------------------

class _Weird:
    def __repr__(self):
        return "<weird>"


WRONG = st.one_of(
    st.text(max_size=4), st.binary(max_size=3), st.booleans(), st.none(),
    st.complex_numbers(max_magnitude=10), st.dictionaries(st.text(max_size=2), st.integers(),
                                                          max_size=2),
    st.just(object()), st.just(_Weird()), st.just(np.bool_(True)), st.just(np.array(["0.5"])),
    st.just([0.1, "a"]), st.just([[0.1, 0.2], [0.3]]), st.just({0.5}),
    st.just(np.datetime64("2020-01-01")), st.just(b"0.5"), st.just("0.5"),
)
NUMBERS = st.one_of(
    st.floats(), st.integers(min_value=-10 ** 400, max_value=10 ** 400),
    st.sampled_from([0, -1, 1, 1e-320, 1e308, -1e308, math.nan, math.inf, -math.inf,
                     np.float32(0.5), np.int64(3), np.float64(-0.25), np.array(0.3),
                     np.uint8(2), 10 ** 400]),
    st.lists(st.floats(), max_size=4),
    st.lists(st.floats(-1, 1), min_size=1, max_size=4).map(np.array),
)
HOSTILE = st.one_of(WRONG, NUMBERS)


def check_api(call, name, value):
    """`call()` returns, or raises kinkmap's ValueError / TypeError naming `name` (or one
    of the words of a tuple `name`)."""
    words = name if isinstance(name, tuple) else (name,)
    try:
        call()
    except KinkmapTypeError as exc:
        assert any(w in str(exc) for w in words), (name, checks.shown(value), str(exc))
    except TypeError as exc:                  # a TypeError that is not kinkmap's
        raise AssertionError(f"{name}={checks.shown(value)}: foreign TypeError: "
                             f"{type(exc).__name__}: {exc}") from exc
    except ValueError as exc:
        assert any(w in str(exc) for w in words), (name, checks.shown(value), str(exc))


GRID = dict(D=[0.2, 0.5], sigma1=[0.0, 0.1], c=0.01)
SALT = kinkmap.SaltModel()


def _orbit(**kw):
    base = dict(D=0.5, sigma1=0.1)
    base.update(kw)
    if "eta" in kw:
        base.pop("sigma1")
        base.setdefault("salt", SALT)
    return lambda: kinkmap.orbit(**base)


API = {
    # name: (parameters, call(name, value))
    "orbit": (["D", "sigma1", "eta", "salt", "c", "J", "r", "method", "rtol"],
              lambda n, v: _orbit(**{n: v})),
    "orbit_rk4": (["h", "s_max", "rtol"], lambda n, v: _orbit(method="rk4", **{n: v})
                  if n != "h" or not (checks.is_real(v) and 0 < float(v) < 0.01)
                  else (lambda: None)),
    "orbit_ebm": (["variant"], lambda n, v: _orbit(method="ebm", **{n: v})),
    "trajectory": (["D", "sigma1", "c", "J", "r", "s", "s_max", "num", "method"],
                   lambda n, v: (lambda: kinkmap.trajectory(
                       **{"D": 0.5, "sigma1": 0.1, "num": 11, **{n: v}}))
                   if n != "num" or not (checks.is_real(v) and 10 ** 5 < abs(v) <= 10 ** 7)
                   else (lambda: None)),
    "sweep": (["D", "sigma1", "eta", "salt", "c", "J", "r", "method", "outputs",
               "negative_sigma", "physical", "chunks", "progress", "rtol", "sigma0"],
              lambda n, v: lambda: kinkmap.sweep(**_sweep_kwargs(n, v))),
    "boundary": (["D", "along", "c", "J", "r", "salt", "sigma1_range", "eta_range", "rtol",
                  "ebm_variant", "physical"],
                 lambda n, v: lambda: kinkmap.boundary(**{"D": [0.3, 0.6], **{n: v}})),
    "force": (["k", "sigma1", "c", "J", "r"],
              lambda n, v: lambda: kinkmap.force(**{"k": 0.5, "sigma1": 0.1, n: v})),
    "potential": (["k", "sigma1", "c", "J", "r"],
                  lambda n, v: lambda: kinkmap.potential(**{"k": 0.5, "sigma1": 0.1, n: v})),
    "kink_limit": (["r"], lambda n, v: lambda: kinkmap.kink_limit(v)),
    "validate_params": (["D", "sigma1", "c", "J", "r"],
                        lambda n, v: lambda: kinkmap.validate_params(
                            **{"D": 0.5, "sigma1": 0.1, n: v})),
    "SaltModel": (["sigma0", "gamma_max", "temperature", "K", "bending_stiffness",
                   "persistence_length", "length_unit"],
                  lambda n, v: lambda: kinkmap.SaltModel(**{n: v})),
    "LinearSalt": (["sigma0", "increment", "temperature"],
                   lambda n, v: lambda: kinkmap.LinearSalt(**{"increment": 1e-3, n: v})),
    "TableSalt": (["eta_points", "sigma_points", "extrapolate", "source"],
                  lambda n, v: lambda: kinkmap.TableSalt(
                      **{"eta_points": [0, 1], "sigma_points": [0.07, 0.08], n: v})),
    "SeawaterSalt": (["temperature", "density", "molar_mass", "extrapolate"],
                     lambda n, v: lambda: kinkmap.SeawaterSalt(**{n: v})),
    "salt_methods": (["eta", "sigma1"],
                     lambda n, v: (lambda: SALT.sigma(v)) if n == "eta"
                     else (lambda: SALT.eta_for_sigma1(v))),
    "salt_sigma1": (["eta"], lambda n, v: lambda: SALT.sigma1(v)),
    "make_salt": (["spec", "model", "sigma0"],
                  lambda n, v: (lambda: kinkmap.make_salt(v)) if n == "spec"
                  else (lambda: kinkmap.make_salt({n: v}))),
    "PhysicalScene": (["radius", "length_unit", "persistence_length", "bending_stiffness",
                       "temperature"], lambda n, v: lambda: PhysicalScene(**{n: v})),
    "PhysicalScene_methods": (["tension", "concentration", "curvature"],
                              lambda n, v: lambda: getattr(PhysicalScene(), {
                                  "tension": "sigma1", "concentration": "eta",
                                  "curvature": "D"}[n])(v)),
    "quantity": (["radius"], lambda n, v: lambda: quantity(v, "length", n)),
    "check_axis": (["D"], lambda n, v: lambda: check_axis(n, v)),
    "spacing": (["values", "rtol"], lambda n, v: (lambda: spacing(v)) if n == "values"
                else (lambda: spacing([1.0, 2.0, 3.0], rtol=v))),
}


def _sweep_kwargs(name, value):
    kw = dict(GRID)
    if name in ("eta", "salt", "sigma0", "negative_sigma"):
        kw.pop("sigma1")
        kw["eta"] = [0.0, 1e-3]
        kw["salt"] = SALT
    kw[name] = value
    return kw


@pytest.mark.parametrize("function", sorted(API))
def test_api_parameters_fuzz(function):
    """Wrong types and bad values for every parameter: the call works, or raises
    kinkmap's ValueError or TypeError (KinkmapTypeError) whose message names it."""
    names, make = API[function]

    @settings(max_examples=60, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(st.sampled_from(names), HOSTILE)
    def one(name, value):
        note(f"{function}({name}={checks.shown(value)})")
        # the errors about a table's contents name its key (or the model)
        words = ("spec", "key", "model") if (function, name) == ("make_salt", "spec") else name
        check_api(make(name, value), words, value)

    one()


@pytest.mark.parametrize("function, call", [
    ("orbit", lambda k: kinkmap.orbit(0.5, 0.1, **{k: 1})),
    ("trajectory", lambda k: kinkmap.trajectory(0.5, 0.1, **{k: 1})),
    ("sweep", lambda k: kinkmap.sweep(D=[0.5], sigma1=0.1, **{k: 1})),
    ("boundary", lambda k: kinkmap.boundary(0.5, **{k: 1})),
    ("force", lambda k: kinkmap.force(0.5, 0.1, **{k: 1})),
    ("SaltModel", lambda k: kinkmap.SaltModel(**{k: 1})),
    ("PhysicalScene", lambda k: PhysicalScene(**{k: 1})),
])
@settings(max_examples=20, deadline=None)
@given(key=st.text(alphabet="abcdeghijklmnopqrstuvwxyz_", min_size=1, max_size=8))
def test_unknown_keywords_fuzz(function, call, key):
    """A keyword the function does not take: kinkmap's TypeError naming it (or the call
    works, when the drawn name happens to be a real parameter or option)."""
    try:
        call(key)
    except KinkmapTypeError as exc:
        assert repr(key) in str(exc) or key in str(exc), str(exc)
    except TypeError as exc:
        raise AssertionError(f"{function}({key}=1): foreign TypeError: {exc}")
    except ValueError as exc:               # a real parameter given a bad value
        assert key in str(exc), str(exc)


# -- public names outside this helper's files (their owners' changes at merge) -------------

@settings(max_examples=20, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=WRONG)
def test_io_paths_fuzz(tmp_path, monkeypatch, value):
    monkeypatch.chdir(tmp_path)           # a text drawn is a valid file name: written here
    ds = kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1)
    check_api(lambda: kinkmap.save_map(ds, value), "path", value)
    check_api(lambda: kinkmap.open_map(value), "path", value)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["s", "kappa", "tau"]), HOSTILE)
def test_centerline_fuzz(name, value):
    kw = dict(s=[0.0, 1.0], kappa=[1.0, 1.0], tau=[0.0, 0.0])
    kw[name] = value
    try:
        kinkmap.centerline(**kw)
    except KinkmapTypeError:
        pass
    except ValueError as exc:
        assert name in str(exc)
        assert checks.is_real(value) or isinstance(value, (list, np.ndarray)), \
            f"a wrong type gave a plain ValueError: {exc}"
