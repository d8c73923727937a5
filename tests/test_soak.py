"""Random-grid soak in CI: 20,000 random points per method through kinkmap.sweep.

The full size (100,000 points per method, the default) is a command:
``python benchmarks/soak.py`` (writes results/soak.md). Both run the same code,
``_soak.py`` beside this file: random grids over the whole domain (a few percent of
points outside it), ``method=["exact", "rk4", "ebm"]`` with every output, every value
checked against the NaN rules of its regime. The command is run as a user runs it, in a
subprocess: tests do not import benchmark code.
"""

import subprocess
import sys
from pathlib import Path

import pytest

import _soak as soak_mod

CI_POINTS = 20_000
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def result():
    return soak_mod.soak(CI_POINTS, seed=20240611)


def test_no_crash_and_no_unexplained_nan(result):
    assert soak_mod.failures(result) == []


def test_every_point_of_every_method_gets_a_regime(result):
    assert result["points"] >= CI_POINTS and result["grids"] >= 5
    for m in soak_mod.METHODS:
        counts = result["regimes"][m]
        assert sum(counts.values()) == result["points"], m
        assert counts.get("oscillation", 0) > 0 and counts.get("kink", 0) > 0
    # the invalid points are the same for every method: outside 0 < r|D| < 1
    invalid = {m: result["regimes"][m].get("invalid", 0) for m in soak_mod.METHODS}
    assert len(set(invalid.values())) == 1 and invalid["exact"] > 0
    assert result["regimes"]["exact"].get("unresolved", 0) == 0
    assert {k for k, v in result["regimes"]["ebm"].items() if v} <= {"oscillation", "kink", "invalid"}


def test_known_artefacts_stay_rare(result):
    """Regression guards on rk4's fixed-step artefacts and the methods' disagreement."""
    n = result["points"]
    a = result["artefacts"]
    assert a["rk4 regime differs from exact"] <= 0.05 * n
    assert a["rk4 J>0 orbit changes sign (steps through the J wall)"] <= 0.01 * n
    assert a["rk4 oscillation beyond 1/r"] <= 0.001 * n
    assert a["rk4 kink on the side opposite to D"] <= 0.02 * n
    assert a["exact rel_error > 1e-8"] <= 0.02 * n


def test_other_seeds_also_pass():
    small = soak_mod.soak(3_000, seed=7)
    assert soak_mod.failures(small) == []


def test_soak_command_writes_its_table(tmp_path):
    run = subprocess.run([sys.executable, str(REPO / "benchmarks" / "soak.py"), "--points", "500",
                          "--seed", "3", "--out", str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    text = (tmp_path / "soak.md").read_text()
    assert "| exact |" in text and "| rk4 |" in text and "| ebm |" in text
    assert (tmp_path / "soak.json").exists()
