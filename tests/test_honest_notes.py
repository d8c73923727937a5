"""What the tool says is true (issue 11, class 5): the compile note only when the
kernels will be compiled, and ``kinkmap info`` showing a swept salt parameter as swept,
not as the law's unused base value."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap import cli, solvers
from kinkmap.describe import salt_lines

ROOT = Path(__file__).resolve().parents[1]


def _env(**extra):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.update(extra)
    return env


def test_kernels_cached_is_false_with_an_empty_cache(tmp_path):
    """A fresh machine (an empty Numba cache directory) is reported as cold."""
    code = "from kinkmap.solvers import kernels_cached; print(kernels_cached())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_env(NUMBA_CACHE_DIR=str(tmp_path / "cache")), check=True)
    assert out.stdout.strip() == "False"


def test_kernels_cached_after_the_drivers_ran():
    """Once every method's drivers ran in this process (and so were cached), warm."""
    for method in ("exact", "rk4", "ebm"):
        kinkmap.sweep(D=[0.3, 0.5], sigma1=[0.1, 0.2], c=0.01, method=method)
    kinkmap.sweep(D=[0.3, 0.5], sigma1=[0.1, 0.2], c=0.01, method="rk4", h=0.05)
    assert solvers.kernels_cached()


@pytest.mark.parametrize("cached, compiled, before, after", [
    (True, 0, False, False),     # warm: nothing said
    (False, 5, True, False),     # cold: said before, not again after
    (True, 3, False, True),      # a driver's first use in a warm cache: said after the run
])
def test_run_says_it_compiles_only_when_it_does(cached, compiled, before, after, tmp_path,
                                                capsys, monkeypatch):
    monkeypatch.setattr("kinkmap.cli.run.kernels_cached", lambda: cached)
    monkeypatch.setattr("kinkmap.cli.run.kernels_compiled", lambda: compiled)
    scene = tmp_path / "tiny.toml"
    scene.write_text('title = "tiny"\n[maps.tiny]\nD = [0.3, 0.5]\nsigma1 = [0.1, 0.2]\n'
                     'c = 0.01\n')
    monkeypatch.chdir(tmp_path)
    status = cli.main(["run", "--scene", str(scene), "-o", "out"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    lines = captured.out.splitlines()
    assert any("not in the on-disk cache yet" in line for line in lines) is before
    assert ("compiling 3 Numba kernels" in lines[-1]) is after


def test_info_shows_a_swept_salt_parameter_as_swept(tmp_path):
    ds = kinkmap.sweep(D=[0.2, 0.4], eta=[0.1, 0.5], sigma0=[0.06, 0.07], c=0.01)
    assert ds.attrs["salt_sigma0"] == 0.072  # the law's base value, not used by any point
    lines = salt_lines(ds.attrs)
    assert "sigma0 = swept" in lines[0]
    assert "0.072" not in lines[0]


def test_info_illustrative_only_for_defaults_the_sweep_kept():
    both = kinkmap.sweep(D=[0.2, 0.4], eta=[0.1, 0.5], gamma_max=[1e-6, 2e-6],
                         K=[10.0, 100.0], c=0.01)
    assert "illustrative" not in salt_lines(both.attrs)[0]
    one = kinkmap.sweep(D=[0.2, 0.4], eta=[0.1, 0.5], gamma_max=[1e-6, 2e-6], c=0.01)
    assert "illustrative" in salt_lines(one.attrs)[0]  # K is still kinkmap's default
    own = kinkmap.sweep(D=[0.2, 0.4], eta=[0.1, 0.5], c=0.01,
                        salt=kinkmap.SaltModel(gamma_max=2e-6, K=50.0))
    assert "illustrative" not in salt_lines(own.attrs)[0]
    assert np.isfinite(own.attrs["salt_K"])


def test_plot_names_the_salt_law_of_the_slice_not_its_base_value():
    from kinkmap import plot

    ds = kinkmap.sweep(D=[0.2, 0.4], eta=[0.1, 0.5], sigma0=[0.06, 0.07], c=0.01,
                       salt=kinkmap.SaltModel(gamma_max=2e-6, K=50.0))
    title = plot.phase_diagram(ds, x="eta", y="D", sel={"sigma0": 0.06}).axes[0].get_title()
    assert "sigma0 = 60 mN/m" in title and "72 mN/m" not in title


def test_kernels_compiled_counts_a_first_compilation(tmp_path):
    """A process that compiles a kernel (an empty cache) reports it; one that loads all
    from a warm cache reports none."""
    code = ("import kinkmap; from kinkmap.solvers import kernels_compiled, kernels_cached;"
            "kinkmap.sweep(D=[0.3, 0.5], sigma1=[0.1, 0.2], c=0.01, outputs=['regime']);"
            "print(kernels_compiled() > 0, kernels_cached())")
    env = _env(NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, check=True)
    assert first.stdout.split() == ["True", "True"]   # compiled, and cached now
    second = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env=env, check=True)
    assert second.stdout.split() == ["False", "True"]
