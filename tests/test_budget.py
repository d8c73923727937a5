"""Big work measured before it starts (kinkmap.budget), and refused when it cannot fit.

What is checked:

* a ``{start, stop, num}`` axis is not made before the estimate (a 1e12-point axis is
  parsed in no time and memory), and its values, once made, are bitwise numpy's;
* every entry point refuses what does not fit before anything is computed or written
  (:class:`kinkmap.budget.BudgetError`, a ValueError with the numbers and what to
  change): the in-memory and the lazy sweep, ``sweep_to_file`` (memory, disk),
  ``boundary`` (also N-D), a TOML file too big to read. The machine's memory and disk are
  monkeypatched to small numbers rather than filled;
* the real CLI in a subprocess: a 1e9-point TOML axis is refused at once with a small
  peak RSS (under an address-space limit, so that the verdict does not depend on the
  machine); ``--dry-run`` prints the estimate, exits 0 and writes nothing; an N-D
  boundary too big is refused;
* the estimate's points and bytes per point are the written map's; its disk is an upper
  bound of the files written (uncompressed), and the pilot's compressed estimate is
  above what was written yet not far above it;
* the checkpoint's chunks are compressed; the fingerprint hashes the axes without
  copying them and gives the digest of older checkpoints; an eager sweep holds its
  result once (not twice); the pilot computes the real grid's values;
* ``kinkmap.boundary`` reports progress, its values unchanged by it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap import budget, machine, pilot, plot, routes
from kinkmap import checkpoint as ck
from kinkmap.budget import BudgetError, RangeAxis, estimate_sweep
from kinkmap.checkpoint import checkpoint_dir, store_path, sweep_to_file
from kinkmap.cli import main
from kinkmap.config import parse_axis, parse_axis_text, read_toml, sweep_kwargs
from kinkmap.sweep import SweepPlan

ROOT = Path(__file__).resolve().parents[1]
GRID = dict(D=np.linspace(0.05, 0.95, 60), sigma1=np.geomspace(1e-4, 1.0, 40), c=0.01)


def _tree_size(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def _listing(path: Path) -> list[str]:
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


# -- axes known before they are made --------------------------------------------------------

SPECS = [(0.01, 0.99, 1), (0.01, 0.99, 2), (0.01, 0.99, 7), (-3.0, 5.5, 1001),
         (0.99, 0.01, 333), (1e-300, 2e-300, 50), (0.0, 0.0, 1), (5.0, -5.0, 65537)]
LOG_SPECS = [(1e-5, 1.0, 150), (1.0, 1e-5, 9), (-1e-3, -10.0, 77), (2.0, 3.0, 1),
             (1e-12, 1e12, 4099)]


@pytest.mark.parametrize("start, stop, num", SPECS)
def test_range_axis_is_numpy_linspace_bitwise(start, stop, num):
    ax = RangeAxis(start, stop, num)
    ref = np.linspace(start, stop, num)
    assert np.asarray(ax).tobytes() == ref.tobytes()
    for a, b in [(0, num), (0, 1), (num // 3, num), (num // 2, num // 2 + 5), (num - 1, num)]:
        assert ax[a:b].tobytes() == ref[a:b].tobytes(), (a, b)
    assert ax[-1] == ref[-1] and ax[0] == ref[0] and len(ax) == ax.size == num


@pytest.mark.parametrize("start, stop, num", LOG_SPECS)
def test_range_axis_is_numpy_geomspace_bitwise(start, stop, num):
    ax = RangeAxis(start, stop, num, "log")
    ref = np.geomspace(start, stop, num)
    assert np.asarray(ax).tobytes() == ref.tobytes()
    for a, b in [(0, num), (1, num), (num // 2, num), (num - 1, num), (0, 1)]:
        assert ax[a:b].tobytes() == ref[a:b].tobytes(), (a, b)


def test_range_axis_random_specs_bitwise():
    rng = np.random.default_rng(3)
    for _ in range(200):
        start, stop = rng.normal(0, 10, 2) * 10.0 ** rng.integers(-5, 5, 2)
        num = int(rng.integers(1, 5000))
        ref = np.linspace(start, stop, num)
        ax = RangeAxis(start, stop, num)
        a = int(rng.integers(0, num))
        assert ax[a:].tobytes() == ref[a:].tobytes()
        if start * stop > 0:
            ref = np.geomspace(start, stop, num)
            assert RangeAxis(start, stop, num, "log")[a:].tobytes() == ref[a:].tobytes()


def test_range_axis_checks_what_it_cannot_prove():
    # 1000 values within 1e-14 of 1: numpy's linspace repeats values; the check says so
    with pytest.raises(ValueError, match="D has a duplicated value"):
        RangeAxis(1.0, 1.0 + 1e-14, 1000).materialise("D")
    with pytest.raises(ValueError, match="duplicated"):
        RangeAxis(0.5, 0.5, 3).materialise("D")
    # an ordinary axis is proved monotonic from its spec, and made once (8 bytes a value)
    tracemalloc.start()
    values = RangeAxis(0.01, 0.99, 1_000_000).materialise("D")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert values.size == 1_000_000 and peak < 1.2 * values.nbytes


def test_toml_table_axis_is_not_made():
    tracemalloc.start()
    t0 = time.perf_counter()
    ax = parse_axis("D", {"start": 0.01, "stop": 0.99, "num": 10 ** 12})
    kw = sweep_kwargs({"D": {"start": 0.01, "stop": 0.99, "num": 10 ** 12},
                       "physical": {"tension": {"start": 0.02, "stop": 0.07, "num": 10 ** 12}}})
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert isinstance(ax, RangeAxis) and ax.size == 10 ** 12 and ax[-1] == 0.99
    assert kw["D"].size == kw["sigma1"].size == 10 ** 12
    assert elapsed < 1.0 and peak < 1 << 20
    # the [physical] axis converts each value as the eager conversion did
    small = sweep_kwargs({"D": [0.3], "physical": {"tension": {"start": 0.02, "stop": 0.07,
                                                              "num": 5}}})
    scene = kinkmap.PhysicalScene()
    ref = scene.sigma1([(float(v), "N/m") for v in np.linspace(0.02, 0.07, 5)])
    assert np.asarray(small["sigma1"]).tobytes() == ref.tobytes()
    assert isinstance(parse_axis_text("D", "0.1:0.9:5"), RangeAxis)


# -- refusals, before anything is made or written --------------------------------------------

def _small_memory(monkeypatch, available):
    monkeypatch.setattr(machine, "available_memory", lambda: available)


def test_in_memory_sweep_refused_before_computing(monkeypatch):
    _small_memory(monkeypatch, 50_000_000)
    calls = []
    D = RangeAxis(0.01, 0.99, 2000)
    with pytest.raises(BudgetError) as info:
        kinkmap.sweep(D=D, sigma1=np.geomspace(1e-5, 1, 2000), progress=calls.append)
    msg = str(info.value)
    assert isinstance(info.value, ValueError) and not calls
    assert "this sweep of 4,000,000 points (sigma1 2,000 x D 2,000, in memory)" in msg
    assert "more than 50% of the 47.7 MiB available" in msg and "chunks=" in msg
    assert info.value.estimate.points == 4_000_000
    # a checkpointed sweep's memory does not grow with the grid: 1e10 points in 2 GiB
    big = dict(D=RangeAxis(0.01, 0.99, 100_000), sigma1=RangeAxis(1e-5, 1, 100_000, "log"))
    assert estimate_sweep(big).memory > 300 << 30
    est = estimate_sweep(big, route="checkpointed")
    assert est.memory < 2 << 30 and est.chunks == 10_000


def test_lazy_sweep_with_too_many_chunks_refused():
    D = np.linspace(0.01, 0.99, 100_000)
    with pytest.raises(BudgetError, match=r"larger chunks \(100,000,000 chunks now"):
        kinkmap.sweep(D=D, sigma1=D, chunks=10)
    # a lazy sweep of sensible chunks is only its template
    lazy = kinkmap.sweep(D=D, sigma1=D, chunks=10_000, outputs=["regime", "kink"])
    assert lazy.kink.shape == (100_000, 100_000)


def test_sweep_to_file_refused_for_memory_writes_nothing(monkeypatch, tmp_path):
    _small_memory(monkeypatch, 200_000_000)
    out = tmp_path / "map.nc"
    seen = []
    grid = dict(D=RangeAxis(0.05, 0.95, 1000), sigma1=RangeAxis(1e-4, 1.0, 1000, "log"))
    with pytest.raises(BudgetError, match="smaller chunks") as info:
        sweep_to_file(grid, out, chunk_points=1_000_000, estimate=seen.append)
    assert _listing(tmp_path) == [] and not seen
    assert "now up to 1,000,000 points" in str(info.value)
    sweep_to_file({**grid, "D": RangeAxis(0.05, 0.95, 10)}, out, chunk_points=5000,
                  estimate=seen.append)                 # small chunks fit
    assert len(seen) == 1 and seen[0].chunks == 2


def test_sweep_to_file_refused_for_disk_writes_nothing(monkeypatch, tmp_path):
    monkeypatch.setattr(machine, "disk_free", lambda path: 10_000)
    out = tmp_path / "map.nc"
    with pytest.raises(BudgetError) as info:
        sweep_to_file(GRID, out)
    msg = str(info.value)
    assert f"to {tmp_path}" in msg and "more than 95% of the 9.77 KiB free there" in msg
    assert "compressed as measured on a pilot" in msg       # the bound did not fit: measured
    assert "a .zarr output" in msg and "fewer outputs" in msg
    assert _listing(tmp_path) == []
    with pytest.raises(BudgetError, match="KiB free there") as info:
        sweep_to_file(GRID, tmp_path / "map.zarr")
    assert "a .zarr output" not in str(info.value) and _listing(tmp_path) == []


def test_disk_between_compressed_and_raw_is_measured_and_fits(monkeypatch, tmp_path):
    out = tmp_path / "map.nc"
    kw = dict(D=np.linspace(0.05, 0.95, 300), sigma1=np.geomspace(1e-4, 1.0, 200), c=0.01)
    raw = estimate_sweep(kw, output=out)
    measured = estimate_sweep(kw, output=out, pilot=True)
    assert not raw.compressed and measured.compressed
    need, bound = measured.disk_needed, raw.disk_needed
    assert need < bound
    free = int((need + bound) / 2 / budget.DISK_FRACTION)
    monkeypatch.setattr(machine, "disk_free", lambda path: free)
    seen = []
    sweep_to_file(kw, out, estimate=seen.append)
    assert len(seen) == 1 and seen[0].compressed and seen[0].disk_free == free
    assert kinkmap.open_map(out).regime.shape == (200, 300)


def test_boundary_refused_before_tracing(monkeypatch):
    _small_memory(monkeypatch, 1_000_000)
    calls = []
    with pytest.raises(BudgetError) as info:
        kinkmap.boundary(np.linspace(0.05, 0.95, 1000), c=np.linspace(0, 0.01, 100),
                         progress=lambda *a: calls.append(a))
    assert "this boundary of 100,000 points (c 100 x D 1,000, boundary)" in str(info.value)
    assert "fewer D values or fewer --over values" in str(info.value) and not calls


def test_toml_file_too_big_to_read(monkeypatch, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("D = [" + ", ".join(["0.5"] * 2000) + "]\nsigma1 = 0.1\n")
    _small_memory(monkeypatch, 20_000)
    with pytest.raises(BudgetError, match=r"c.toml: the file is 9.\d+ KiB; reading it needs"):
        read_toml(cfg)


# -- the real CLI, in a subprocess ----------------------------------------------------------

# ``python -m kinkmap`` that records its own peak RSS (VmHWM of its own memory map) at exit:
# the ru_maxrss of wait4 would include the pytest process the child was forked from.
_CHILD = """
import atexit, os, sys

def _peak():
    with open("/proc/self/status") as fh:
        kib = next(line.split()[1] for line in fh if line.startswith("VmHWM:"))
    with open(os.environ["KINKMAP_TEST_PEAK"], "w") as fh:
        fh.write(kib)

atexit.register(_peak)
from kinkmap.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _run(args, cwd, *, address_space=None, timeout=300):
    """(exit status, stdout, stderr, peak RSS in bytes, seconds) of ``python -m kinkmap``."""
    peak = cwd / ".peak"
    env = {**os.environ, "KINKMAP_TEST_PEAK": str(peak), "PYTHONPATH": os.pathsep.join(
        [str(ROOT), os.environ.get("PYTHONPATH", "")])}

    def limit():
        if address_space is not None:
            resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
    out, err = cwd / ".stdout", cwd / ".stderr"
    t0 = time.monotonic()
    with open(out, "w") as fo, open(err, "w") as fe:
        proc = subprocess.Popen([sys.executable, "-c", _CHILD, *map(str, args)], cwd=cwd,
                                stdout=fo, stderr=fe, env=env, preexec_fn=limit)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    seconds = time.monotonic() - t0
    text = out.read_text(), err.read_text()
    out.unlink()
    err.unlink()
    rss = int(peak.read_text()) * 1024 if peak.exists() else 1 << 62  # no report: fail
    peak.unlink(missing_ok=True)
    return proc.returncode, text[0], text[1], rss, seconds


def test_cli_refuses_a_1e9_point_toml_axis_at_once(tmp_path):
    cfg = tmp_path / "huge.toml"
    cfg.write_text("D = { start = 0.01, stop = 0.99, num = 1000000000 }\nsigma1 = 0.3\n")
    # 4 GiB of address space: the 8 GB the axis would take cannot be had, and the
    # estimate sees the limit, so the verdict is this machine's and every other's
    status, out, err, rss, seconds = _run(["sweep", cfg, "-o", "h.nc"], tmp_path,
                                          address_space=4 << 30)
    assert status == 2, err
    line = err.strip()
    assert "\n" not in line and "Traceback" not in line, err
    assert line.startswith(f"kinkmap: error: {cfg}: this sweep of 1,000,000,000 points "
                           "(D 1,000,000,000, checkpointed) does not fit: it needs about "
                           "15.7 GiB (axes 14.9 GiB"), line
    assert "fewer values along D (now 1,000,000,000; each coordinate value costs 16 bytes)" \
        in line
    assert out == ""
    assert rss < 400 << 20, f"peak RSS {rss / 2**20:.0f} MB"       # measured: 171 MB
    assert seconds < 60, seconds                                     # measured: 1.3 s
    assert sorted(p.name for p in tmp_path.iterdir()) == ["huge.toml"]
    # without a limit too, on any machine: a 1e12-point axis (16 TB of coordinates)
    cfg.write_text("D = 0.5\nsigma1 = { start = 1e-5, stop = 1, num = 1000000000000, "
                   "spacing = \"log\" }\n")
    status, _, err, rss, seconds = _run(["sweep", cfg, "-o", "h.nc"], tmp_path)
    assert status == 2 and "this sweep of 1,000,000,000,000 points" in err, err
    assert rss < 400 << 20 and seconds < 60


def test_cli_dry_run_prints_the_estimate_and_writes_nothing(tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text('D = { start = 0.05, stop = 0.95, num = 300 }\n'
                   'sigma1 = { start = 1e-4, stop = 1, num = 200, spacing = "log" }\n'
                   'c = 0.01\n')
    before = _listing(tmp_path)
    status, out, err, _, _ = _run(["sweep", cfg, "-o", "out/sub/m.nc", "--plot", "f.png",
                                   "--dry-run"], tmp_path)
    assert status == 0, err
    lines = out.strip().splitlines()
    assert lines[0].startswith(f"kinkmap sweep: {cfg}: estimate: 60,000 points (sigma1 200 x "
                               "D 300), checkpointed; peak memory "), out
    assert "; disk " in lines[0] and "(checkpoint " in lines[0] and " free; time " in lines[0]
    assert "points/s on a pilot of " in lines[0]
    assert lines[1] == "dry run: nothing computed or written"
    assert _listing(tmp_path) == before                    # not even out/sub/
    status, out, err, _, _ = _run(["boundary", "--D", "0.1:0.9:500", "--over", "c=0,0.01",
                                   "-o", "b/bnd.nc", "--dry-run"], tmp_path)
    assert status == 0, err
    assert out.startswith("kinkmap boundary: estimate: 1,000 points (c 2 x D 500), boundary;")
    assert "dry run: nothing traced or written" in out
    assert _listing(tmp_path) == before


def test_cli_refuses_an_nd_boundary_too_big(tmp_path):
    status, out, err, rss, seconds = _run(
        ["boundary", "--D", "0.05:0.95:100000", "--over", "c=0:0.01:100000", "-o", "b.nc"],
        tmp_path)
    assert status == 2 and out == ""
    assert err.startswith("kinkmap: error: this boundary of 10,000,000,000 points (c 100,000 x "
                          "D 100,000, boundary) does not fit"), err
    assert rss < 400 << 20 and seconds < 60
    assert _listing(tmp_path) == []


def test_cli_sweep_passes_its_plan_on(tmp_path, capsys, monkeypatch):
    # the estimate's plan (its pilot's) is the one the outputs are checked with and the
    # one the run computes: one plan per call
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "s.toml"
    cfg.write_text("D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\n")
    made = []
    real = SweepPlan.__init__
    monkeypatch.setattr(SweepPlan, "__init__",
                        lambda self, **kw: made.append(kw) or real(self, **kw))
    assert main(["sweep", str(cfg), "-o", "s.nc"]) == 0
    assert len(made) == 1                   # the estimate's, handed on to the run
    assert kinkmap.open_map("s.nc").sizes == {"sigma1": 2, "D": 3}


def test_cli_real_run_prints_the_estimate_before_starting(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "s.toml"
    cfg.write_text("D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\n")
    assert main(["sweep", str(cfg), "-o", "s.nc"]) == 0
    out = capsys.readouterr().out.splitlines()
    est = next(i for i, line in enumerate(out) if "estimate: 6 points" in line)
    wrote = next(i for i, line in enumerate(out) if line.startswith("wrote s.nc"))
    assert est < wrote
    assert main(["boundary", "--D", "0.2,0.5", "-o", "b.csv"]) == 0
    captured = capsys.readouterr()
    assert "kinkmap boundary: estimate: 2 points (D 2), boundary;" in captured.out
    assert main(["boundary", "--D", "0.2,0.5"]) == 0           # table on stdout: note on stderr
    captured = capsys.readouterr()
    assert "estimate:" not in captured.out and "kinkmap: note: kinkmap boundary: estimate" \
        in captured.err


# -- the estimate against what is written ---------------------------------------------------

@pytest.mark.parametrize("name", ["map.nc", "map.zarr"])
def test_estimate_matches_the_written_map(tmp_path, name):
    kw = dict(D=np.linspace(0.05, 0.95, 400), sigma1=np.geomspace(1e-4, 1.0, 300), c=0.01,
              method=["exact", "ebm"])
    out = tmp_path / name
    seen = []
    sweep_to_file(kw, out, chunk_points=30_000, estimate=seen.append)
    (est,) = seen
    ds = kinkmap.open_map(out)
    assert est.points == int(np.prod(list(ds.sizes.values()))) == 120_000
    assert est.shape == dict(ds.sizes)
    assert est.bytes_per_point == sum(v.dtype.itemsize for v in ds.data_vars.values())
    assert est.chunks == 4 and est.chunk_points == 30_000
    written = _tree_size(out)
    # the uncompressed bound holds; the checkpoint store held at most as much
    assert written <= est.disk_uncompressed
    # the pilot's compressed estimate is above what was written, and not far above
    measured = estimate_sweep(kw, output=tmp_path / ("again" + out.suffix),
                              chunk_points=30_000, pilot=True)
    key = "map" if name.endswith(".nc") else "checkpoint"
    assert written <= measured.disk[key] <= 4 * written + 4 * (1 << 16), \
        (written, measured.disk)
    assert 1000 < measured.pilot_points <= budget.PILOT_POINTS[1] and measured.rate > 0


def test_estimate_time_is_the_measured_rate():
    kw = dict(D=np.linspace(0.05, 0.95, 500), sigma1=np.geomspace(1e-4, 1.0, 400), c=0.01)
    est = estimate_sweep(kw, pilot=True)
    est = estimate_sweep(kw, pilot=True)                  # warm now
    assert est.compile_seconds is None
    assert est.seconds == pytest.approx(est.points / est.rate)
    t0 = time.perf_counter()
    kinkmap.sweep(**kw)
    actual = time.perf_counter() - t0
    assert 0.1 < actual / est.seconds < 10, (actual, est.seconds)


def test_compressed_checkpoint(tmp_path):
    out = tmp_path / "map.nc"
    kw = dict(D=np.linspace(0.05, 0.95, 300), sigma1=np.geomspace(1e-4, 1.0, 200), c=0.01)

    def stop(done, total, message):
        if message.startswith("computed chunk 0 "):
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        sweep_to_file(kw, out, chunk_points=20_000, progress=stop)
    store = store_path(out)
    plan = SweepPlan.from_kwargs(kw)
    raw = 20_000 * plan.output_bytes_per_point()
    chunk_files = [p for v in plan.output_names() for p in (store / v).rglob("*")
                   if p.is_file() and p.name != "zarr.json"]
    stored = sum(p.stat().st_size for p in chunk_files)
    assert len(chunk_files) == len(plan.output_names())            # one chunk each
    assert stored < 0.5 * raw, (stored, raw)                      # measured: 0.22
    codecs = json.loads((store / "omega" / "zarr.json").read_text())["codecs"]
    assert [c["name"] for c in codecs] == ["bytes", "blosc", "crc32c"]
    assert codecs[1]["configuration"]["cname"] == "zstd"


# -- memory that does not grow with the grid ------------------------------------------------

def test_fingerprint_hashes_axes_without_copies():
    D = np.linspace(0.01, 0.99, 2_000_000)
    plan = SweepPlan(D=D, sigma1=np.geomspace(1e-5, 1, 3), c=0.01)
    tracemalloc.start()
    parts = ck._fingerprint_parts(plan)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 1 << 20, peak                         # tobytes() would be 16 MB
    # the digest of older checkpoints (sha256 of the bytes), so they still resume
    assert parts["coordinate D"]["sha256"] == hashlib.sha256(D.tobytes()).hexdigest()
    strided = np.linspace(0, 1, 10)[::3]
    assert kinkmap.io.array_digest(strided) == hashlib.sha256(strided.copy().tobytes()).hexdigest()


def test_eager_sweep_holds_its_result_once():
    kw = dict(D=np.linspace(0.05, 0.95, 1000), sigma1=np.geomspace(1e-4, 1.0, 1000), c=0.01,
              method="ebm")
    plan = SweepPlan(**kw)
    kinkmap.sweep(**{**kw, "D": kw["D"][:10]})            # compiled, warm
    tracemalloc.start()
    ds = kinkmap.sweep(**kw, progress=lambda *a: None)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    result = plan.size * plan.bytes_per_point()
    assert sum(v.nbytes for v in ds.data_vars.values()) == result
    # the result, plus one slab's inputs and kernel arrays: not a second copy
    assert peak < result + plan.scratch_bytes() + (4 << 20), (peak, result)


def test_pilot_points_are_the_grids():
    salt = kinkmap.SaltModel()
    plan = SweepPlan(D=np.linspace(0.05, 0.95, 7), eta=np.geomspace(1e-4, 1, 5),
                     sigma0=[0.06, 0.072], c=[0.0, 0.01], method=["exact", "ebm"], salt=salt)
    full = plan.compute_block({d: plan.values[d] for d in plan.dims})
    idx = pilot._pilot_index(plan.size, 50, seed=1)
    got = plan.compute_points(idx)
    for v, arr in full.items():
        assert arr.ravel()[idx].tobytes() == got[v].tobytes(), v
    m = budget.measure_sweep(plan)
    assert m["points"] == plan.size and m["rate"] > 0 and m["zarr_bytes_per_point"] > 0


def test_axis_memory_bound_is_stated_and_summed():
    est = estimate_sweep(dict(D=RangeAxis(0, 1, 1000), sigma1=RangeAxis(1, 2, 1000),
                              c=RangeAxis(0, 0.1, 1000)), route="checkpointed")
    # a billion points, three thousand coordinate values: the axes cost their values only
    assert est.points == 10 ** 9
    assert est.memory_parts["axes"] == budget.AXIS_BYTES * 3000


# -- boundary progress ------------------------------------------------------------------------

def test_boundary_reports_progress_and_values_unchanged():
    D = np.linspace(0.05, 0.95, 10_000)
    calls = []
    b = kinkmap.boundary(D, c=0.01, progress=lambda *a: calls.append(a))
    assert [c[0] for c in calls] == [4096, 8192, 10_000]
    assert all(c[1] == 10_000 and c[2] == "sigma1" for c in calls)
    ref = kinkmap.boundary(D, c=0.01)
    assert b.sigma1_critical.values.tobytes() == ref.sigma1_critical.values.tobytes()
    calls.clear()
    kinkmap.boundary(D[:5000], c=[0.0, 0.01, 0.02], progress=lambda *a: calls.append(a))
    done = [c[0] for c in calls]
    assert done == sorted(done) and done[-1] == 15_000 and len(done) == 6
    calls.clear()
    kinkmap.boundary(D[:600], along="eta", c=0.01, salt=kinkmap.SaltModel(),
                     eta_range=(0, 1), progress=lambda *a: calls.append(a))
    assert calls[-1] == (600, 600, "eta") and len(calls) == 3


def test_boundary_estimate_counts_over_axes():
    est = budget.estimate_boundary(RangeAxis(0.05, 0.95, 1000), c=np.linspace(0, 0.01, 7),
                                   J=0.0, pilot=True)
    assert est.points == 7000 and est.shape == {"c": 7, "D": 1000}
    assert est.pilot_points == 2 * 128 and est.seconds > 0       # at c = 0 and c = 0.01
    assert any("classifier calls per point" in n for n in est.notes)
    assert math.isfinite(est.rate)
    assert not checkpoint_dir(Path("nothing.nc")).exists()


# -- counts past int64, every big route estimated, overheads in the time -----------------------

# axes whose product is 2**64 + k, all lazy: nothing of their size is made
_PAST_INT64 = {
    0: [65_536] * 4,
    1: [274_177, 67_280_421_310_721],              # 2**64 + 1 = 274177 * 67280421310721
    2 ** 32: [2 ** 32, 2 ** 32 + 1],
}


def _lazy_grid(sizes):
    names = ["D", "sigma1", "c", "J"]
    stops = {"D": (0.01, 0.99), "sigma1": (1e-5, 1.0), "c": (0.0, 0.02), "J": (0.0, 0.1)}
    return {n: RangeAxis(*stops[n], s) for n, s in zip(names, sizes)}


@pytest.mark.parametrize("k", sorted(_PAST_INT64))
def test_counts_past_int64_are_exact_and_refused(k):
    sizes = _PAST_INT64[k]
    assert math.prod(sizes) == 2 ** 64 + k
    grid = _lazy_grid(sizes)
    est = estimate_sweep({**grid, "method": "ebm"})
    assert est.points == 2 ** 64 + k and type(est.points) is int
    assert est.memory > 2 ** 64                      # 34 bytes a point, never wrapped to 0
    with pytest.raises(BudgetError) as info:
        kinkmap.sweep(**grid, method="ebm")
    assert f"this sweep of {2 ** 64 + k:,} points" in str(info.value)
    # a checkpoint's chunks: the exact ceiling product
    est = estimate_sweep(grid, output="never.nc", chunk_points=1 << 20)
    layout = ck.chunk_shape(sizes[::-1], 1 << 20)
    assert est.chunks == math.prod(-(-n // c) for n, c in zip(sizes[::-1], layout))
    assert est.chunk_points == math.prod(layout)
    # a boundary: D times the other axes
    D, *over = sizes
    others = dict(zip(["c", "J", "r"], [RangeAxis(0.0, 0.02, n) for n in over]))
    b = budget.estimate_boundary(RangeAxis(0.05, 0.95, D), **others)
    assert b.points == 2 ** 64 + k
    with pytest.raises(BudgetError, match=f"this boundary of {2 ** 64 + k:,} points"):
        kinkmap.boundary(RangeAxis(0.05, 0.95, D), **others)


def test_cli_refusal_prints_the_exact_count(tmp_path, capsys):
    cfg = tmp_path / "huge.toml"
    cfg.write_text('D = { start = 0.01, stop = 0.99, num = 274177 }\n'
                   'sigma1 = { start = 1e-5, stop = 1.0, num = 67280421310721, '
                   'spacing = "log" }\nmethod = "ebm"\n')
    for extra in (["--dry-run"], ["--dry-run", "--chunk-points", "100"], []):
        assert main(["sweep", str(cfg), "-o", str(tmp_path / "m.nc"), *extra]) == 2
        err = capsys.readouterr().err
        assert "this sweep of 18,446,744,073,709,551,617 points (sigma1 67,280,421,310,721 " \
               "x D 274,177, checkpointed) does not fit" in err, err
    assert main(["boundary", "--D", "0.05:0.95:65536", "--over", "c=0:0.02:65536",
                 "--over", "J=0:0.1:65536", "--over", "r=0.5:1:65536",
                 "-o", str(tmp_path / "b.nc"), "--dry-run"]) == 2
    assert "this boundary of 18,446,744,073,709,551,616 points" in capsys.readouterr().err
    assert _listing(tmp_path) == ["huge.toml"]


def _fixed_pilot(rate):
    return lambda plan, **kw: {"points": 1000, "rate": rate, "compile_seconds": None,
                               "zarr_bytes_per_point": 1.0, "netcdf_bytes_per_point": 1.0,
                               "encode_seconds_per_point": 0.0}


def test_time_estimate_counts_chunks_and_calls(monkeypatch, tmp_path):
    # the kernels' rate fixed: only the overheads of 1,000 chunks tell the two apart
    monkeypatch.setattr(routes, "measure_sweep", _fixed_pilot(1e6))
    kw = dict(D=np.linspace(0.01, 0.99, 200), sigma1=np.geomspace(1e-5, 1.0, 100), c=0.01,
              method="ebm")
    nvars = len(SweepPlan.from_kwargs(kw).dtypes())
    one = estimate_sweep(kw, output=tmp_path / "m.nc", chunk_points=20_000, pilot=True)
    many = estimate_sweep(kw, output=tmp_path / "m.nc", chunk_points=20, pilot=True)
    assert (one.chunks, many.chunks) == (1, 1000)
    # each further chunk writes its variables and its done flag into the store, and is read
    # back into the netCDF map (measured: 96 s for this grid in 1,000 chunks)
    floor = 999 * ((nvars + 1) * budget.CHUNK_WRITE_SECONDS
                   + nvars * budget.CHUNK_ASSEMBLY_SECONDS)
    assert many.seconds - one.seconds >= floor > 50
    assert many.overhead_seconds > 50 and "per-chunk and per-call overhead" in many.summary()
    zarr = estimate_sweep(kw, output=tmp_path / "m.zarr", chunk_points=20, pilot=True)
    assert floor > zarr.seconds - one.seconds >= 999 * (nvars + 1) * budget.CHUNK_WRITE_SECONDS
    assert _listing(tmp_path) == []


def test_boundary_time_counts_the_loop_not_the_call(monkeypatch):
    # a fake clock and a boundary whose cost is known: a call A, a pass of the loop over
    # the other axes B, a D value p; an N-D boundary of 3 D values x 1,000 c values
    A, B, p = 5e-3, 1e-3, 1e-4
    clock = [0.0]
    boundary_module = sys.modules["kinkmap.boundary"]
    real = boundary_module.run_boundary

    def fake(plan, **kw):
        D, kw = plan.D, plan.given
        outer = math.prod(np.size(v) for k, v in kw.items() if k in ("c", "J", "r"))
        clock[0] += A + outer * (B + np.size(D) * p)
        return real(plan.at(np.atleast_1d(D)[:1], **{k: v if np.ndim(v) == 0 else v[0]
                                                     for k, v in kw.items()}))

    class FakeTime:
        @staticmethod
        def perf_counter():
            return clock[0]

    monkeypatch.setattr(budget, "run_boundary", fake)     # the pilot's
    monkeypatch.setattr(budget, "time", FakeTime)
    est = budget.estimate_boundary(np.linspace(0.05, 0.95, 3), c=np.linspace(0, 0.02, 1000),
                                   pilot=True)
    true = A + 1000 * (B + 3 * p)             # 1.305 s; a call's cost per point: 6.3 s
    assert true <= est.seconds <= 1.5 * true, est.seconds
    est = budget.estimate_boundary(np.linspace(0.05, 0.95, 500), c=0.01, pilot=True)
    true = A + B + 500 * p
    assert true <= est.seconds <= 1.5 * true, est.seconds


def test_figure_pixels_refused_before_rendering(monkeypatch):
    from kinkmap.budget import MAX_FIGURE_PIXELS, estimate_figure

    # a 16-panel facet figure (16.6 x 15.1 in) at 1200 dpi: 19,920 x 18,120 pixels
    est = estimate_figure((16.6, 15.1), 1200, what="facet figure")
    assert est.points == 19_920 * 18_120 > MAX_FIGURE_PIXELS
    with pytest.raises(BudgetError) as info:
        est.check()
    msg = str(info.value)
    assert "this facet figure of 360,950,400 pixels (width 19,920 x height 18,120" in msg
    assert "more than the 200,000,000 pixels" in msg and "at most 893 fits" in msg
    assert 16.6 * 893 * 15.1 * 893 <= MAX_FIGURE_PIXELS < 16.6 * 894 * 15.1 * 894
    estimate_figure((7.5, 6.2), 1200).check()                 # one diagram at 1200 dpi fits
    with pytest.raises(BudgetError, match="90,000 pixels on a side"):
        estimate_figure((600, 1), 150).check()               # matplotlib's Agg refuses it
    _small_memory(monkeypatch, 8_000_000)                     # 4 bytes a pixel, half of it
    with pytest.raises(BudgetError, match="of memory at its peak"):
        estimate_figure((7.5, 6.2), 150).check()              # 1.05 million pixels


@pytest.fixture(scope="module")
def facet_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("facets") / "f.nc"
    ds = kinkmap.sweep(D=np.linspace(0.05, 0.95, 12), sigma1=np.geomspace(1e-4, 1, 10),
                       c=np.linspace(0.0, 0.02, 16), method="ebm")
    kinkmap.save_map(ds, path)
    return path


def test_cli_facet_figure_at_1200_dpi_refused(facet_map, tmp_path, capsys):
    out = tmp_path / "f.png"
    assert main(["plot", str(facet_map), "--facet", "c", "--dpi", "1200", "--no-boundary",
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "facet figure of 360,950,400 pixels" in err and "--dpi" in err and "--sel" in err
    assert not out.exists()
    assert main(["plot", str(facet_map), "--facet", "c", "--no-boundary", "-o",
                 str(out)]) == 0 and out.exists()


def test_cli_plot_reads_only_the_slice_of_a_map_too_big_to_read(facet_map, tmp_path,
                                                                 capsys, monkeypatch):
    from kinkmap import io as kinkmap_io   # `kinkmap plot` imports open_map when it runs

    whole = budget.map_bytes(kinkmap.open_map(facet_map))
    reads = []
    real = kinkmap_io.open_map

    def recording(path, chunks=None):
        reads.append(chunks)
        return real(path, chunks=chunks)

    monkeypatch.setattr(kinkmap_io, "open_map", recording)
    # the map read whole and drawn does not fit in half the memory; a 12 x 10 slice does,
    # and so do its 75 x 62 pixels at 10 dpi
    slice_and_drawing = 120 * (budget.PLOT_BYTES_PER_CELL + 1 + 8)
    _small_memory(monkeypatch, whole + 2 * slice_and_drawing)
    out = tmp_path / "g.png"
    assert main(["plot", str(facet_map), "--sel", "c=0.01", "--no-boundary", "--dpi", "10",
                 "-o", str(out)]) == 0
    assert out.exists() and reads == [{}]           # lazily: only the slice was read
    # a slice that does not fit is refused, naming its cells and how to make it smaller
    _small_memory(monkeypatch, 40_000)
    assert main(["plot", str(facet_map), "--facet", "c", "--no-boundary",
                 "-o", str(tmp_path / "h.png")]) == 2
    err = capsys.readouterr().err
    assert "this figure of regime of 1,920 cells (c 16 x sigma1 10 x D 12, the slice read)" \
        in err, err
    assert "no --facet c" in err and not (tmp_path / "h.png").exists()


def test_map_plot_estimate_counts_the_slice(facet_map):
    ds = kinkmap.open_map(facet_map, chunks={})
    try:
        est = plot.estimate_map_plot(ds, "omega", sel={"c": 0.0})
        assert est.points == 120 and est.unit == "cell"
        assert est.memory_parts["drawing"] == 120 * budget.PLOT_BYTES_PER_CELL
        est = plot.estimate_map_plot(ds, "regime", facet="c", loaded=10 ** 6)
        assert est.points == 16 * 120 and est.memory_parts["the map read whole"] == 10 ** 6
    finally:
        ds.close()


def test_seed_figures_refused_before_computing(monkeypatch):
    from kinkmap import seed

    calls = []
    monkeypatch.setattr(seed, "shown_length", lambda *a, **k: calls.append(a) or 1.0)
    with pytest.raises(BudgetError, match=r"seed figure 1 of 1,000,000,000,000 samples"):
        seed.seed_figure1_data(num=10 ** 12)
    with pytest.raises(BudgetError, match=r"seed figure 2 of 3,000,000,000,000 samples "
                                          r"\(num 1,000,000,000,000 x D 3"):
        seed.seed_figure2_data(num=10 ** 12, D=[0.3, 0.5, 0.8])
    assert not calls                                   # nothing computed
    with pytest.raises(kinkmap.checks.KinkmapTypeError, match="num must be an integer"):
        seed.seed_figure1_data(num=2.5)
    est = seed.estimate_seed_figure(2, num=1000, D=[0.3, 0.5, 0.8])
    assert est.points == 3000 and est.memory_parts["curves"] == \
        3000 * budget.SEED_FIGURE_BYTES_PER_SAMPLE[2]


def test_scene_seed_figure_samples_refused_before_any_map(tmp_path, monkeypatch):
    from kinkmap import scene as scene_module

    toml = tmp_path / "s.toml"
    toml.write_text("[maps.tiny]\nD = [0.2, 0.5]\nsigma1 = [0.0, 0.1]\n"
                    "[figure1]\nnum = 1000000000000\n")
    sc = scene_module.load_scene(toml)
    swept = []
    real = scene_module.sweep
    monkeypatch.setattr(scene_module, "sweep", lambda **kw: swept.append(kw) or real(**kw))
    with pytest.raises(BudgetError, match="seed figure 1 of 1,000,000,000,000 samples"):
        scene_module.render_scene(sc, tmp_path / "out", figures=True)
    assert not swept and not (tmp_path / "out").exists()
    assert main(["reproduce", "--scene", str(toml), "-o", str(tmp_path / "out")]) == 2
    assert not swept and not (tmp_path / "out").exists()
