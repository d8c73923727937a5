"""A fast start: ``kinkmap --help`` loads none of the heavy libraries, and
``kinkmap --print-completion SHELL`` prints a shell completion script (shtab).

Each check runs in a fresh interpreter (``python -X importtime``, or a small ``-c``
script), since this test process has long imported everything. No timing is asserted:
what is loaded is what decides the time.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from kinkmap.cli import COMMANDS
from kinkmap.seed import DEFAULT_M

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("numba", "xarray", "dask", "distributed", "zarr", "netCDF4", "matplotlib",
         "scipy", "pandas")
"""What building the parser must not import (the library loads them in `execute`)."""


def _python(*args, check=True):
    """``python ARGS`` from the repository root, with this checkout first on the path."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    done = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)
    if check:
        assert done.returncode == 0, done.stderr[-2000:]
    return done


def _imported(importtime: str) -> set[str]:
    """The top-level packages named in ``-X importtime`` output."""
    names = set()
    for line in importtime.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            name = line.rsplit("|", 1)[1].strip()
            if name != "package":               # the header line
                names.add(name.split(".")[0])
    return names


@pytest.mark.parametrize("argv", [["--help"], ["sweep", "--help"], ["orbit", "--help"]])
def test_help_imports_no_heavy_library(argv):
    done = _python("-X", "importtime", "-m", "kinkmap", *argv)
    assert "usage: kinkmap" in done.stdout
    imported = _imported(done.stderr)
    assert "kinkmap" in imported and "argparse" in imported   # the output was read
    assert not imported & set(HEAVY), sorted(imported & set(HEAVY))


def test_building_the_parser_imports_no_heavy_library():
    script = ("import sys; from kinkmap.cli import build_parser; build_parser(); "
              f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    assert _python("-c", script).stdout.strip() == "[]"


def test_the_methods_and_their_options_load_without_their_kernels():
    # the registry (and so the CLI's method flags) is light; a method's kernels load at
    # its first compute
    script = ("import sys; from kinkmap.solvers import METHODS; "
              "before = sorted(m for m in ('numba', 'xarray') if m in sys.modules); "
              "import kinkmap; kinkmap.orbit(0.5, 0.01, method='ebm', variant='published'); "
              "print(before, 'numba' in sys.modules, sorted(METHODS))")
    assert _python("-c", script).stdout.split() == \
        ["[]", "True", "['ebm',", "'exact',", "'rk4']"]


def test_orbit_help_names_the_seed_default_m():
    # --m's default is set in execute (kinkmap.seed is heavy): its help must stay true
    out = _python("-m", "kinkmap", "orbit", "--help").stdout
    assert f"(default {DEFAULT_M:g}, our choice)" in " ".join(out.split())


def test_print_completion_bash_names_every_command_and_completes_files():
    done = _python("-m", "kinkmap", "--print-completion", "bash")
    script = done.stdout
    line = next(line for line in script.splitlines()
                if line.startswith("_shtab_kinkmap_subparsers="))
    assert line.split("=", 1)[1].strip("()").split() == list(COMMANDS)
    # file arguments complete as files (the map, -o), a directory as a directory
    assert "_shtab_kinkmap_info_pos_0_COMPGEN=_shtab_compgen_files" in script
    assert "_shtab_kinkmap_sweep___output_COMPGEN=_shtab_compgen_files" in script
    assert "_shtab_kinkmap_run___out_COMPGEN=_shtab_compgen_dirs" in script
    assert "complete" in script and done.stderr == ""


@pytest.mark.parametrize("shell", ["zsh", "tcsh"])
def test_print_completion_other_shells(shell):
    done = _python("-m", "kinkmap", "--print-completion", shell)
    assert all(name in done.stdout for name in COMMANDS)


def test_print_completion_of_an_unknown_shell_is_a_usage_error():
    done = _python("-m", "kinkmap", "--print-completion", "bahs", check=False)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.startswith("kinkmap: error: argument --print-completion: invalid "
                                  "choice: 'bahs'") and "(did you mean 'bash'?)" in done.stderr


def test_bash_completes_commands_and_files(tmp_path):
    bash = "/bin/bash"
    if not os.path.exists(bash):
        pytest.skip("no bash")
    script = tmp_path / "kinkmap.bash"
    script.write_text(_python("-m", "kinkmap", "--print-completion", "bash").stdout)
    (tmp_path / "my.nc").write_text("")
    probe = (f"source {script}\n"
             "complete_words() { COMP_WORDS=(\"$@\"); COMP_CWORD=$(($# - 1)); "
             "COMP_LINE=\"$*\"; COMP_POINT=${#COMP_LINE}; COMPREPLY=(); "
             "_shtab_kinkmap; printf '%s\\n' \"${COMPREPLY[@]}\"; }\n"
             f"cd {tmp_path}\n"
             "complete_words kinkmap sw\necho ---\ncomplete_words kinkmap info my\n")
    done = subprocess.run([bash, "-c", probe], capture_output=True, text=True, timeout=60)
    before, _, after = done.stdout.partition("---\n")
    assert before.split() == ["sweep"], done
    assert "my.nc" in after.split(), done
