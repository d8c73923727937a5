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
from kinkmap import budget
from kinkmap import checkpoint as ck
from kinkmap.budget import BudgetError, RangeAxis, estimate_sweep
from kinkmap.checkpoint import checkpoint_dir, store_path, sweep_to_file
from kinkmap.cli import main
from kinkmap.config import parse_axis, parse_axis_text, read_toml, sweep_kwargs
from kinkmap.sweep import SweepPlan

sweep_module = sys.modules["kinkmap.sweep"]        # kinkmap.sweep is the function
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
    monkeypatch.setattr(sweep_module, "_available_memory", lambda: available)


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
    monkeypatch.setattr(budget, "disk_free", lambda path: 10_000)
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
    monkeypatch.setattr(budget, "disk_free", lambda path: free)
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
    idx = budget._pilot_index(plan.size, 50, seed=1)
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
