"""Checkpointed sweeps (kinkmap.checkpoint.sweep_to_file): resume, refusal, kills.

What is checked:

* the map written chunk by chunk is identical to the eager ``kinkmap.sweep`` (all
  variables bitwise, coords and attributes; ``history`` carries a timestamp);
* an interrupted sweep resumes computing only the chunks not on disk, and ends with
  the same map; damaged chunk files are recomputed, stale temporary files removed;
* a checkpoint of a different config is refused naming what differs; ``fresh=True``
  discards it; a second writer of the same output is refused by the lock;
* real sweep processes killed with SIGKILL at several moments (after the first chunk,
  mid-way, while writing the map, after writing it, at random times), then resumed,
  give the uninterrupted map; SIGINT and SIGTERM stop cleanly with a message saying
  how to resume and never leave a partial file at the output path.
"""

from __future__ import annotations

import json
import os
import queue
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kinkmap
from kinkmap import checkpoint as ck
from kinkmap.checkpoint import (CheckpointError, CheckpointWarning, SweepInterrupted,
                                checkpoint_dir, sweep_to_file)


# -- helpers -----------------------------------------------------------------------------

def assert_same_map(ds, ref):
    """Identical Datasets up to the history attribute; every variable bitwise equal."""
    a, b = ds.copy(), ref.copy()
    assert "history" in a.attrs and "history" in b.attrs
    a.attrs.pop("history")
    b.attrs.pop("history")
    xr.testing.assert_identical(a, b)
    for name in ref.variables:
        x, y = np.asarray(ds[name].values), np.asarray(ref[name].values)
        assert x.dtype == y.dtype, name
        assert x.tobytes() == y.tobytes(), f"{name} differs bitwise"


def assert_matches_eager(path, kwargs):
    assert_same_map(kinkmap.open_map(path), kinkmap.sweep(**kwargs))


class Recorder:
    """A progress callback keeping every message; can raise at a chosen message."""

    def __init__(self, stop_at=None, exc=KeyboardInterrupt, action=None):
        self.messages = []
        self.stop_at = stop_at
        self.exc = exc
        self.action = action

    def __call__(self, done, total, message):
        assert 0 <= done <= total
        self.messages.append((done, total, message))
        if self.stop_at is not None and re.search(self.stop_at, message):
            if self.action is not None:
                self.action()
            else:
                raise self.exc()

    @property
    def computed(self):
        return [m for _, _, m in self.messages if m.startswith("computed chunk")]

    def first(self):
        return self.messages[0][2]


def sweep_record(out):
    """The store's kinkmap_sweep record (the fingerprint and layout), or None."""
    return ck._read_sweep_attrs(ck.store_path(out))


def done_chunks(out):
    """The chunks whose done flag is set in the checkpoint store (not verified)."""
    import zarr
    flags = zarr.open_array(ck.store_path(out), path="kinkmap_done", mode="r")[...]
    return np.flatnonzero(flags).tolist()


def chunk_file(out, var, index):
    """The file holding chunk `index` of variable `var` in the checkpoint store."""
    record = sweep_record(out)
    grid = ck._Layout(record["shape"], record["chunk_shape"]).grid
    coords = np.unravel_index(index, grid) if grid else ()
    return ck.store_path(out).joinpath(var, "c", *map(str, coords))


def interrupted(kwargs, path, after, **kw):
    """Run until `after` chunks are computed, then interrupt with KeyboardInterrupt."""
    rec = Recorder(stop_at=rf"^computed chunk \d+ \({after}/")
    with pytest.raises(SweepInterrupted) as info:
        sweep_to_file(kwargs, path, progress=rec, **kw)
    return info.value


GRID = dict(D=np.linspace(-0.95, 0.95, 41), sigma1=np.linspace(-0.5, 0.5, 10), c=0.2)
# chunk_points=50 -> 10 chunks of one sigma1 row (41 points); 100 -> 5 chunks of two rows


# -- identical to the eager sweep --------------------------------------------------------

CONFIGS = {
    "exact 2-D": dict(GRID),
    "three methods, c swept": dict(D=np.linspace(0.05, 0.95, 23), sigma1=[-0.2, 0.0, 0.3],
                                   c=[-0.5, 0.1, 1.0], method=["exact", "rk4", "ebm"]),
    "eta with salt, K swept, ebm": dict(D=np.linspace(0.1, 0.9, 9), eta=np.geomspace(1e-5, 1, 7),
                                        K=[10.0, 1e3, 1e5],
                                        salt=kinkmap.SaltModel(sigma0=1e-3, gamma_max=1e-8),
                                        method="ebm"),
    "r, J, c, D swept, rk4": dict(D=np.linspace(0.05, 0.45, 5), sigma1=0.01, c=[0.0, 0.5],
                                  J=[0.0, 0.01, 0.1], r=[0.5, 1.0, 2.0], method="rk4", h=0.02),
    "one point": dict(D=0.8, sigma1=1e-5, c=0.01),
    "D only, chosen outputs": dict(D=np.linspace(-0.99, 0.99, 57), sigma1=0.05,
                                   outputs=["regime", "period", "rel_error"], rtol=1e-10),
    "invalid points": dict(D=np.linspace(-1.5, 1.5, 31), sigma1=0.1, J=[0.0, 0.2], r=[1.0, 2.0]),
}


@pytest.mark.parametrize("name", list(CONFIGS))
@pytest.mark.parametrize("chunk_points", [1, 37, None])
def test_identical_to_eager_sweep(tmp_path, name, chunk_points):
    kwargs = CONFIGS[name]
    if chunk_points == 1 and ck.output.prepare(kwargs)[0].size > 100:
        chunk_points = 7
    out = tmp_path / "map.nc"
    rec = Recorder()
    got = sweep_to_file(kwargs, out, chunk_points=chunk_points, progress=rec)
    assert got == out and got.is_absolute()
    assert_matches_eager(out, kwargs)
    assert sorted(os.listdir(tmp_path)) == ["map.nc"]       # checkpoint removed
    assert rec.messages[-1][:2] == (rec.messages[-1][1], rec.messages[-1][1])
    assert rec.messages[-1][2] == f"wrote {out}"
    n = int(re.search(r"starting (\d+) chunks", rec.first()).group(1))
    assert len(rec.computed) == n


@settings(max_examples=15, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(nd=st.integers(1, 30), ns=st.integers(1, 6), nc=st.integers(1, 3),
       chunk_points=st.integers(1, 200), method=st.sampled_from(["exact", "rk4", "ebm"]),
       stop_after=st.integers(0, 5), seed=st.integers(0, 2 ** 16))
def test_random_grids_interrupted_anywhere_equal_eager(tmp_path_factory, nd, ns, nc,
                                                       chunk_points, method, stop_after, seed):
    rng = np.random.default_rng(seed)
    kwargs = dict(D=np.sort(rng.uniform(-1.1, 1.1, nd)), sigma1=np.sort(rng.uniform(-5, 5, ns)),
                  c=np.sort(rng.uniform(-2, 2, nc)) if nc > 1 else 0.1, J=0.0, method=method)
    if np.unique(kwargs["D"]).size < nd or np.unique(kwargs["sigma1"]).size < ns:
        return
    out = tmp_path_factory.mktemp("rand") / "m.nc"
    if stop_after:
        rec = Recorder(stop_at=rf"^computed chunk \d+ \({stop_after}/")
        try:
            sweep_to_file(kwargs, out, chunk_points=chunk_points, progress=rec)
        except SweepInterrupted:
            assert not out.exists()
    sweep_to_file(kwargs, out, chunk_points=chunk_points)
    assert_matches_eager(out, kwargs)


def test_progress_true_draws_a_tqdm_bar(tmp_path, capsys):
    out = tmp_path / "m.nc"
    sweep_to_file(GRID, out, chunk_points=100, progress=True)
    err = capsys.readouterr().err
    assert "410/410" in err and "100%" in err and "wrote " in err   # tqdm.auto, on stderr
    assert_matches_eager(out, GRID)
    sweep_to_file(GRID, tmp_path / "n.nc", progress=False)           # False: no bar
    assert capsys.readouterr().err == ""


def test_chunks_entry_sets_the_layout(tmp_path):
    kwargs = dict(GRID, chunks={"D": 10})
    rec = Recorder()
    sweep_to_file(kwargs, tmp_path / "m.nc", progress=rec)
    # D (41) in pieces of 10 -> 5, sigma1 (10) whole -> 5 chunks of up to 100 points
    assert rec.first() == "starting 5 chunks of up to 100 points"
    eager = {k: v for k, v in kwargs.items() if k != "chunks"}
    assert_matches_eager(tmp_path / "m.nc", eager)
    with pytest.raises(ValueError, match="not both"):
        sweep_to_file(kwargs, tmp_path / "n.nc", chunk_points=10)


def test_chunk_shape_slabs():
    assert ck._chunk_shape((3, 50, 301), 5000) == [1, 13, 301]
    assert ck._chunk_shape((3, 50, 301), 10 ** 9) == [3, 50, 301]
    assert ck._chunk_shape((4, 1000), 100) == [1, 100]
    assert ck._chunk_shape((4, 1000), 999) == [1, 500]       # equal pieces
    assert ck._chunk_shape((), 5) == []
    lay = ck._Layout((3, 50, 301), [1, 13, 301])
    assert lay.n == 12
    assert sum(lay.points(i) for i in range(lay.n)) == 3 * 50 * 301


def test_rk4_default_chunks_shrink_with_steps():
    plan, _, _ = ck.output.prepare(dict(D=[0.5], sigma1=0.0, method="rk4", h=0.005))
    assert ck._default_chunk_points(plan) == 1 << 14            # 10x the default steps
    plan, _, _ = ck.output.prepare(dict(D=[0.5], sigma1=0.0, method=["exact", "ebm"]))
    assert ck._default_chunk_points(plan) == ck.DEFAULT_CHUNK_POINTS


def test_a_plan_is_checked_and_run_without_being_made_again(tmp_path, monkeypatch):
    """The plan an estimate made travels in place of its keyword arguments."""
    from kinkmap.sweep import SweepPlan

    plan = SweepPlan.from_kwargs(GRID)
    made = []
    real = SweepPlan.__init__
    monkeypatch.setattr(SweepPlan, "__init__",
                        lambda self, **kw: made.append(kw) or real(self, **kw))
    out = tmp_path / "map.nc"
    assert ck.check_sweep_output(plan, out) == ck.check_sweep_output(GRID, out)
    made.clear()
    ck.check_sweep_output(plan, out, chunks={"sigma1": 5})
    sweep_to_file(plan, out, chunks={"sigma1": 5})
    assert made == []
    assert sorted(os.listdir(tmp_path)) == ["map.nc"]          # checkpoint removed
    assert_matches_eager(out, GRID)
    with pytest.raises(ValueError, match="not both"):
        sweep_to_file({**GRID, "chunks": 5}, tmp_path / "other.nc", chunks=5)


# -- resume ------------------------------------------------------------------------------

def test_interrupt_then_resume_computes_only_missing(tmp_path):
    out = tmp_path / "map.nc"
    exc = interrupted(GRID, out, after=3, chunk_points=50)
    assert exc.chunks_done == 3 and exc.chunks_total == 10
    assert exc.signal_name == "SIGINT" and exc.path == out
    assert "run the same command again to resume" in str(exc)
    assert "3 of 10 chunks are saved" in str(exc)
    assert not out.exists()
    partial = checkpoint_dir(out)
    # (the .npz chunk files and manifest of old are now the store's done flags and record)
    assert done_chunks(out) == [0, 1, 2]
    record = sweep_record(out)
    assert record["chunks"] == 10 and record["total_points"] == 41 * 10
    rec = Recorder()
    sweep_to_file(GRID, out, chunk_points=50, progress=rec)
    assert rec.first().endswith("3 of 10 chunks already done")
    assert rec.messages[0][0] == 3 * 41
    assert [m.split()[2] for m in rec.computed] == [str(i) for i in range(3, 10)]
    assert_matches_eager(out, GRID)
    assert not partial.exists()


def test_resume_keeps_the_original_layout(tmp_path):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    rec = Recorder()
    sweep_to_file(GRID, out, chunk_points=400, progress=rec)   # ignored on resume
    assert len(rec.computed) == 8
    assert_matches_eager(out, GRID)


def test_explicit_defaults_resume_the_same_checkpoint(tmp_path):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    same = dict(GRID, method="exact", rtol=1e-12, J=0.0, r=1.0,
                D=list(GRID["D"]), sigma1=tuple(GRID["sigma1"]))
    rec = Recorder()
    sweep_to_file(same, out, progress=rec)
    assert len(rec.computed) == 8
    assert_matches_eager(out, GRID)


def test_rerun_after_the_map_was_written_computes_nothing(tmp_path):
    """Killed after the map was written but before the checkpoint was removed."""
    out = tmp_path / "map.nc"
    with pytest.raises(SweepInterrupted) as info:
        sweep_to_file(GRID, out, chunk_points=100, progress=Recorder(stop_at="^wrote "))
    assert "after the map was written" in str(info.value)
    assert out.exists() and checkpoint_dir(out).exists()
    assert_matches_eager(out, GRID)                         # the map is complete
    rec = Recorder()
    sweep_to_file(GRID, out, chunk_points=100, progress=rec)
    assert rec.computed == []
    assert not checkpoint_dir(out).exists()
    assert_matches_eager(out, GRID)


def test_interrupt_while_writing_leaves_no_file(tmp_path):
    out = tmp_path / "map.nc"
    with pytest.raises(SweepInterrupted) as info:
        sweep_to_file(GRID, out, chunk_points=100, progress=Recorder(stop_at=r"^writing .*\(\d+%\)"))
    assert "5 of 5 chunks are saved" in str(info.value)
    assert sorted(os.listdir(tmp_path)) == ["map.nc.partial"]   # no map, no temp file
    rec = Recorder()
    sweep_to_file(GRID, out, chunk_points=100, progress=rec)
    assert rec.computed == []
    assert_matches_eager(out, GRID)


def test_existing_map_is_replaced_only_when_complete(tmp_path):
    out = tmp_path / "map.nc"
    other = dict(GRID, c=-0.3)
    sweep_to_file(other, out)
    before = out.read_bytes()
    interrupted(GRID, out, after=2, chunk_points=50, overwrite=True)   # replacing on purpose
    assert out.read_bytes() == before                      # the old map is untouched
    sweep_to_file(GRID, out, overwrite=True)
    assert_matches_eager(out, GRID)


# -- a .zarr output in plain xarray -------------------------------------------------------

def test_zarr_output_in_plain_xarray(tmp_path):
    """A killed sweep's store: plain xarray shows the points not computed as NaN (not as
    regime code 0) and warns of unconsolidated metadata; the finished store opens in
    plain xarray without a warning and without the sweep's bookkeeping."""
    import zarr
    out = tmp_path / "map.zarr"
    interrupted(GRID, out, after=3, chunk_points=50)           # 3 of 10 rows of 41 points
    eager = kinkmap.sweep(**GRID)
    with pytest.warns(RuntimeWarning, match="consolidated metadata"):
        partial = xr.open_zarr(out)
    regime = partial["regime"].values
    missing = np.isnan(regime)
    assert missing.sum() == 7 * 41 and missing.all(axis=1).sum() == 7
    assert np.array_equal(regime[~missing], eager["regime"].values[~missing])
    assert "kinkmap_done" in partial.data_vars and "kinkmap_sweep" in partial.attrs
    sweep_to_file(GRID, out)
    for _ in range(2):                                         # finished, then repeated
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            done = xr.open_zarr(out)
        assert "kinkmap_done" not in done.data_vars and "kinkmap_sweep" not in done.attrs
        assert done.attrs["kinkmap_complete"] is True
        assert not np.isnan(done["regime"].values).any()
        assert np.array_equal(done["regime"].values, eager["regime"].values)
        assert zarr.open_group(out, mode="r").metadata.consolidated_metadata is not None
        assert_matches_eager(out, GRID)
        rec = Recorder()
        sweep_to_file(GRID, out, progress=rec)                 # its own store: nothing to do
        assert rec.computed == []


def test_finished_zarr_output_with_a_bad_chunk_is_repaired(tmp_path):
    """A repeated sweep checks every chunk of its finished store, recomputes a damaged
    one, and leaves the store finished and clean again."""
    out = tmp_path / "map.zarr"
    sweep_to_file(GRID, out, chunk_points=50)
    chunk_file(out, "omega", 4).write_bytes(b"\x00" * 7)
    rec = Recorder()
    with pytest.warns(CheckpointWarning, match="chunk 4 .* unreadable"):
        sweep_to_file(GRID, out, progress=rec)
    assert [int(m.split()[2]) for m in rec.computed] == [4]
    assert not (out / "kinkmap_done").exists()
    assert_matches_eager(out, GRID)


def test_zarr_output_of_an_earlier_kinkmap_resumes(tmp_path):
    """A finished store in the layout of an earlier kinkmap (done flags kept, the record
    a group attribute, int8 fill value 0, not consolidated) opens, and a repeated sweep
    computes nothing and brings it to today's layout."""
    import shutil
    import zarr
    out = tmp_path / "map.zarr"
    interrupted(GRID, out, after=10, chunk_points=50)          # all computed, not marked
    old = tmp_path / "old.zarr"
    eager = kinkmap.sweep(**GRID)
    chunks = dict(zip(eager["regime"].dims, sweep_record(out)["chunk_shape"]))
    encoding = kinkmap.io.zarr_encoding(eager, chunks)         # today's, but fill value 0
    flags = [name for name, var in eager.data_vars.items() if var.dtype == np.int8]
    for name in flags:
        del encoding[name]["fill_value"]
        encoding[name]["_FillValue"] = None
    eager.to_zarr(old, zarr_format=3, consolidated=False, write_empty_chunks=True,
                  encoding=encoding)
    shutil.rmtree(out / "kinkmap_done")
    for name in flags:                                         # the old arrays, same chunks
        shutil.rmtree(out / name)
        shutil.copytree(old / name, out / name)
    group = zarr.open_group(out, mode="r+")
    group.create_array("kinkmap_done", shape=(10,), chunks=(1,), dtype="int8",
                       fill_value=0, dimension_names=["kinkmap_chunk"])[...] = 1
    group.attrs["kinkmap_complete"] = True
    assert zarr.open_array(out, path="regime", mode="r").fill_value == 0
    assert "_FillValue" not in zarr.open_array(out, path="regime", mode="r").attrs
    assert_matches_eager(out, GRID)
    rec = Recorder()
    sweep_to_file(GRID, out, progress=rec)
    assert rec.computed == []
    assert not (out / "kinkmap_done").exists()
    assert "kinkmap_sweep" not in xr.open_zarr(out).attrs
    assert_matches_eager(out, GRID)


# -- damaged checkpoints -----------------------------------------------------------------

def test_damaged_chunks_are_recomputed(tmp_path):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=4, chunk_points=50)
    # damage in the zarr store (was: in the .npz chunk files)
    c0, c1, c2, c3 = (chunk_file(out, "omega", i) for i in (0, 1, 2, 3))
    good0 = c0.read_bytes()
    c0.write_bytes(good0[: len(good0) // 2])                 # truncated
    c1.write_bytes(os.urandom(len(good0)))                   # garbage
    chunk_file(out, "regime", 2).write_bytes(b"")            # empty
    import zarr                                              # flagged done, no data written:
    zarr.open_array(ck.store_path(out), path="kinkmap_done", mode="r+")[5] = 1
    (c3.parent / "3.0123abcd.partial").write_bytes(b"half")  # a killed write's temp file
    rec = Recorder()
    with pytest.warns(CheckpointWarning, match="unreadable") as record:
        sweep_to_file(GRID, out, progress=rec)
    assert len([w for w in record if "unreadable" in str(w.message)]) == 4
    assert rec.first().endswith("1 of 10 chunks already done")
    assert sorted(int(m.split()[2]) for m in rec.computed) == [0, 1, 2, 4, 5, 6, 7, 8, 9]
    assert_matches_eager(out, GRID)
    assert sorted(os.listdir(tmp_path)) == ["map.nc"]


def test_quiet_suppresses_repair_warnings(tmp_path):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    chunk_file(out, "regime", 0).write_bytes(b"PK\x03\x04 not a chunk")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sweep_to_file(GRID, out, quiet=True)
    assert_matches_eager(out, GRID)


def test_chunk_damaged_during_the_final_write_is_recomputed(tmp_path, monkeypatch):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=10, chunk_points=50)    # all done, interrupted at the end
    real = ck._load_var
    hits = []

    def flaky(store, index, var, sl, shape, dtype):
        if index == 4 and not hits:
            hits.append(index)
            with open(chunk_file(out, var, index), "wb") as fh:   # the disk ate it
                fh.write(b"x")
        return real(store, index, var, sl, shape, dtype)
    monkeypatch.setattr(ck.assemble, "load_var", flaky)
    rec = Recorder()
    with pytest.warns(CheckpointWarning, match="chunk 4 became unreadable"):
        sweep_to_file(GRID, out, progress=rec)
    assert [m.split()[2] for m in rec.computed] == ["4"]
    assert_matches_eager(out, GRID)


def test_stale_temporary_map_of_a_dead_process_is_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    pid = int(dead.stdout)
    stale = tmp_path / f".map.nc.tmp-{pid}-0123456789ab"
    stale.write_bytes(b"CDF\x01 half a map")
    live = tmp_path / f".map.nc.tmp-{os.getppid()}-0123456789ab"   # a live writer's: kept
    live.write_bytes(b"CDF\x01")
    with pytest.warns(CheckpointWarning, match="temporary map file"):
        sweep_to_file(GRID, tmp_path / "map.nc")
    assert not stale.exists() and live.exists()


def test_unreadable_manifest_is_refused_until_fresh(tmp_path):
    """The store's metadata (where the manifest was) hand-edited into garbage."""
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    (ck.store_path(out) / "zarr.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="store .* is unreadable.*fresh=True"):
        sweep_to_file(GRID, out)
    rec = Recorder()
    sweep_to_file(GRID, out, fresh=True, progress=rec, chunk_points=50)
    assert len(rec.computed) == 10
    assert_matches_eager(out, GRID)


# -- another config's checkpoint ----------------------------------------------------------

CHANGES = {
    "grid": (dict(D=np.linspace(-0.95, 0.95, 42)), "coordinate D"),
    "one value": (dict(sigma1=np.r_[GRID["sigma1"][:-1], 0.5000000000000001]), "coordinate sigma1"),
    "scalar": (dict(c=0.2000000000000001), "coordinate c"),
    "new axis": (dict(J=[0.0, 0.1]), "coordinate J"),
    "method": (dict(method="rk4"), "methods"),
    "option": (dict(rtol=1e-9), "method options"),
    "outputs": (dict(outputs=["regime", "omega"]), "outputs"),
    "salt": (dict(sigma1=None, eta=[0.0, 1e-3], salt=kinkmap.SaltModel()), "salt model"),
}


@pytest.mark.parametrize("change", list(CHANGES))
def test_checkpoint_of_another_config_is_refused(tmp_path, change):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    partial = checkpoint_dir(out)
    before = {p: p.read_bytes() for p in partial.rglob("*") if p.is_file() and p.name != "lock"}
    delta, part = CHANGES[change]
    kwargs = {k: v for k, v in {**GRID, **delta}.items() if v is not None}
    with pytest.raises(CheckpointError) as info:
        sweep_to_file(kwargs, out)
    msg = str(info.value)
    assert "belongs to a different config" in msg and part in msg
    assert "fresh=True" in msg and "delete the directory" in msg
    assert isinstance(info.value, ValueError)
    after = {p: p.read_bytes() for p in partial.rglob("*") if p.is_file() and p.name != "lock"}
    assert after == before                                  # nothing touched
    assert not out.exists()
    rec = Recorder()
    sweep_to_file(kwargs, out, fresh=True, progress=rec)
    assert rec.first().startswith("starting")
    assert_matches_eager(out, kwargs)


def test_other_software_version_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "map.nc"
    interrupted(GRID, out, after=2, chunk_points=50)
    monkeypatch.setattr(ck.fingerprint, "__version__", "99.0")
    with pytest.raises(CheckpointError, match="software versions"):
        sweep_to_file(GRID, out)


# -- bad arguments never touch the disk --------------------------------------------------

@pytest.mark.parametrize("kwargs, args, match", [
    (dict(GRID, D=[]), {}, "D is an empty array"),
    (dict(GRID, method="rk5"), {}, "unknown method 'rk5'"),
    (dict(GRID, h=0.1), {}, "unknown option 'h'"),
    (dict(sigma1=0.1), {}, "lacks 'D'"),
    (dict(GRID, progress=print), {}, "must not contain 'progress'"),
    (dict(GRID, chunks={"eta": 3}), {}, "not a swept dimension"),
    ([("D", 0.5)], {}, "must be a dict"),
    (GRID, dict(chunk_points=0), "chunk_points must be an int >= 1"),
    (GRID, dict(chunk_points=2.5), "chunk_points must be an int >= 1"),
    (GRID, dict(chunk_points=True), "chunk_points must be an int >= 1"),
    (GRID, dict(progress="yes"), "progress must be a callable"),
    (GRID, dict(fresh="no"), "fresh must be True or False"),
    (GRID, dict(quiet=1), "quiet must be True or False"),
])
def test_bad_arguments_raise_before_writing(tmp_path, kwargs, args, match):
    with pytest.raises(ValueError, match=match):
        sweep_to_file(kwargs, tmp_path / "map.nc", **args)
    assert os.listdir(tmp_path) == []


def test_bad_output_paths(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        sweep_to_file(GRID, tmp_path / "nowhere" / "map.nc")
    (tmp_path / "dir.nc").mkdir()
    with pytest.raises(ValueError, match="is a directory"):
        sweep_to_file(GRID, tmp_path / "dir.nc")
    with pytest.raises(ValueError, match="ends in '.partial'"):
        sweep_to_file(GRID, tmp_path / "x.partial")
    with pytest.raises(ValueError, match="path must be a str"):
        sweep_to_file(GRID, 42)


# -- locks and signals -------------------------------------------------------------------

def test_second_writer_of_the_same_output_is_refused(tmp_path):
    out = tmp_path / "map.nc"
    refused = []

    def second():
        for kwargs in (GRID, dict(GRID, c=0.7)):            # same or another config
            with pytest.raises(CheckpointError, match="another sweep is writing") as info:
                sweep_to_file(kwargs, out)
            refused.append(str(info.value))
    sweep_to_file(GRID, out, chunk_points=50,
                  progress=Recorder(stop_at=r"^computed chunk 3 ", action=second))
    assert len(refused) == 2 and f"process {os.getpid()}" in refused[0]
    assert_matches_eager(out, GRID)


def _dead_pid():
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    return int(proc.stdout)


def test_pid_file_lock_without_flock(tmp_path, monkeypatch):
    """Where flock is missing: an O_EXCL pid file; a dead holder's lock is taken over."""
    monkeypatch.setattr(ck.lock, "fcntl", None)
    out = tmp_path / "map.nc"
    partial = checkpoint_dir(out)
    partial.mkdir()
    lock = partial / "lock"
    lock.write_text(json.dumps({"pid": os.getppid(), "host": socket.gethostname(),
                                "started": "now"}))
    with pytest.raises(CheckpointError, match=f"process {os.getppid()} on"):
        sweep_to_file(GRID, out)
    lock.write_text(json.dumps({"pid": _dead_pid(), "host": socket.gethostname()}))
    with pytest.warns(CheckpointWarning, match="stale lock of dead process"):
        sweep_to_file(GRID, out)
    assert_matches_eager(out, GRID)
    assert not partial.exists()
    # and the pid file keeps a second writer out while the first runs
    refused = []

    def second():
        with pytest.raises(CheckpointError, match="another sweep is writing"):
            sweep_to_file(GRID, out)
        refused.append(True)
    sweep_to_file(GRID, out, chunk_points=100,
                  progress=Recorder(stop_at="^computed chunk 1 ", action=second))
    assert refused == [True]


def test_sigterm_in_process_stops_cleanly_and_handler_is_restored(tmp_path):
    out = tmp_path / "map.nc"
    sentinel = signal.getsignal(signal.SIGTERM)
    rec = Recorder(stop_at=r"^computed chunk 1 ",
                   action=lambda: os.kill(os.getpid(), signal.SIGTERM))
    with pytest.raises(SweepInterrupted) as info:
        sweep_to_file(GRID, out, chunk_points=50, progress=rec)
    assert info.value.signal_name == "SIGTERM"
    assert "interrupted by SIGTERM" in str(info.value)
    assert signal.getsignal(signal.SIGTERM) is sentinel
    assert not out.exists()
    sweep_to_file(GRID, out)
    assert signal.getsignal(signal.SIGTERM) is sentinel
    assert_matches_eager(out, GRID)


def test_works_off_the_main_thread(tmp_path):
    out = tmp_path / "map.nc"
    errors = []

    def run():
        try:
            sweep_to_file(GRID, out, chunk_points=100)
        except Exception as exc:           # noqa: BLE001
            errors.append(exc)
    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert errors == []
    assert_matches_eager(out, GRID)


# -- real processes, real signals -----------------------------------------------------------

# big enough for several seconds and ten chunks: rk4 with a small step
KILL_KWARGS = dict(D=np.linspace(0.02, 0.98, 250).tolist(),
                   sigma1=np.linspace(-0.5, 0.5, 200).tolist(), c=0.3, method="rk4", h=0.002)
KILL_CHUNK = 5000
KILL_CHUNKS = 10

SCRIPT = r"""
import json, os, re, sys, time
from kinkmap.checkpoint import sweep_to_file, SweepInterrupted
cfg = json.loads(sys.argv[1])
pause = os.environ.get("KINKMAP_TEST_PAUSE")
def progress(done, total, message):
    print(message, flush=True)
    if pause and re.search(pause, message):
        print("PAUSED", flush=True)
        time.sleep(120)
try:
    sweep_to_file(cfg["kwargs"], cfg["out"], chunk_points=cfg["chunk_points"],
                  progress=progress)
except SweepInterrupted as exc:
    print("INTERRUPTED:", exc, file=sys.stderr, flush=True)
    sys.exit(130)
print("DONE", flush=True)
"""


_CHILDREN = []


@pytest.fixture(autouse=True)
def _reap_children():
    yield
    while _CHILDREN:
        proc = _CHILDREN.pop()
        if proc.poll() is None:
            proc.kill()
            proc.wait()


class Sweeper:
    """A sweep in a child process; its progress lines are read as they come."""

    def __init__(self, argv, pause=None, cwd=None):
        env = dict(os.environ)
        env.pop("KINKMAP_TEST_PAUSE", None)
        if pause:
            env["KINKMAP_TEST_PAUSE"] = pause
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env=env, cwd=cwd)
        _CHILDREN.append(self.proc)
        self.lines = []
        self._queue = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self._queue.put(line.rstrip("\n"))
        self._queue.put(None)

    def wait_for(self, pattern, count=1, timeout=120):
        """Block until `count` lines matching `pattern` were printed."""
        deadline = time.monotonic() + timeout
        while sum(bool(re.search(pattern, ln)) for ln in self.lines) < count:
            left = deadline - time.monotonic()
            if left <= 0:
                self.kill()
                raise AssertionError(f"timeout waiting for {pattern!r}; got {self.lines[-5:]}")
            try:
                line = self._queue.get(timeout=left)
            except queue.Empty:
                continue
            if line is None:
                raise AssertionError(f"child ended before {pattern!r}: rc "
                                     f"{self.proc.wait()}, {self.proc.stderr.read()[-2000:]}")
            self.lines.append(line)

    def kill(self, sig=signal.SIGKILL):
        self.proc.send_signal(sig)
        return self.finish()

    def finish(self, timeout=300):
        rc = self.proc.wait(timeout=timeout)
        self._reader.join(timeout=10)
        while True:
            try:
                line = self._queue.get_nowait()
            except queue.Empty:
                break
            if line is not None:
                self.lines.append(line)
        self.stderr = self.proc.stderr.read()
        return rc

    @property
    def computed(self):
        return [ln for ln in self.lines if ln.startswith("computed chunk")]


def api_sweeper(out, pause=None, kwargs=KILL_KWARGS):
    cfg = json.dumps({"kwargs": kwargs, "out": str(out), "chunk_points": KILL_CHUNK})
    return Sweeper([sys.executable, "-c", SCRIPT, cfg], pause=pause)


def valid_chunks(out):
    """Chunk files on disk that a resume will accept."""
    record = sweep_record(out)
    lay = ck._Layout(record["shape"], record["chunk_shape"])
    dtypes = {v: np.dtype(s) for v, s in record["variables"].items()}
    arrays = ck._open_arrays(ck.store_path(out), dtypes)
    return [i for i in done_chunks(out) if ck._check_chunk(arrays, lay, i, dtypes) is None]


def resume_count(sweeper):
    first = next(ln for ln in sweeper.lines if ln.startswith(("resuming", "starting")))
    m = re.search(r"(\d+) of (\d+) chunks already done", first)
    return int(m.group(1)) if m else 0


@pytest.fixture(scope="module")
def kill_reference():
    return kinkmap.sweep(**KILL_KWARGS)


def no_partial_file(out):
    """The output path holds the complete map or nothing; no temporary maps around."""
    temps = [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.tmp-")]
    return temps


@pytest.mark.slow
def test_sigkill_at_several_moments_then_resume(tmp_path, kill_reference):
    out = tmp_path / "map.nc"
    kills = 0
    total_computed = 0

    # 1: right after the first chunk file appears
    s = api_sweeper(out)
    s.wait_for(r"^computed chunk ")
    assert s.kill() == -signal.SIGKILL
    kills += 1
    assert not out.exists()
    on_disk = valid_chunks(out)
    assert len(on_disk) >= 1
    total_computed += len(s.computed)

    # 2: mid-way through the resumed run
    s = api_sweeper(out)
    s.wait_for(r"^computed chunk ", count=4)
    assert s.kill() == -signal.SIGKILL
    kills += 1
    assert resume_count(s) == len(on_disk)
    assert not out.exists()
    before, on_disk = on_disk, valid_chunks(out)
    assert set(before) < set(on_disk) and len(on_disk) < KILL_CHUNKS
    total_computed += len(s.computed)

    # 3: while the map is being written (the temporary netCDF is open)
    s = api_sweeper(out, pause=r"^writing .*\([1-9]\d?%\)")
    s.wait_for("^PAUSED")
    assert s.kill() == -signal.SIGKILL
    kills += 1
    assert resume_count(s) == len(on_disk)
    assert len(s.computed) == KILL_CHUNKS - len(on_disk)  # only the missing ones
    total_computed += len(s.computed)
    assert not out.exists()                               # never a partial map at out
    assert valid_chunks(out) == list(range(KILL_CHUNKS))

    # 4: after the map was written, before the checkpoint was removed
    s = api_sweeper(out, pause="^wrote ")
    s.wait_for("^PAUSED")
    assert s.kill() == -signal.SIGKILL
    kills += 1
    assert s.computed == []
    assert_same_map(kinkmap.open_map(out), kill_reference)

    # 5: to the end
    s = api_sweeper(out)
    assert s.finish() == 0, s.stderr
    assert s.computed == [] and resume_count(s) == KILL_CHUNKS
    assert_same_map(kinkmap.open_map(out), kill_reference)
    assert sorted(os.listdir(tmp_path)) == ["map.nc"]      # checkpoint and temps gone
    assert total_computed <= KILL_CHUNKS
    assert kills == 4
    print(f"SIGKILLs survived: {kills}")


@pytest.mark.slow
def test_sigkill_at_random_times_then_resume(tmp_path, kill_reference):
    out = tmp_path / "map.nc"
    rng = random.Random(20240611)
    kills = 0
    for _ in range(3):
        before = valid_chunks(out) if sweep_record(out) is not None else []
        s = api_sweeper(out)
        s.wait_for(r"^(starting|resuming)")               # imported and running
        time.sleep(rng.uniform(0.0, 1.5))
        rc = s.kill()
        assert resume_count(s) == len(before)
        assert len(s.computed) <= KILL_CHUNKS - len(before)
        if rc == 0:                                        # finished before the kill
            break
        kills += 1
        if out.exists():                                   # only ever the complete map
            assert any(ln.startswith("wrote ") for ln in s.lines)
    s = api_sweeper(out)
    assert s.finish() == 0, s.stderr
    assert_same_map(kinkmap.open_map(out), kill_reference)
    assert sorted(os.listdir(tmp_path)) == ["map.nc"]
    assert kills >= 1
    print(f"SIGKILLs at random times survived: {kills}")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("moment", ["computing", "writing"])
def test_sigint_sigterm_stop_cleanly(tmp_path, kill_reference, sig, moment):
    out = tmp_path / "map.nc"
    if moment == "computing":
        s = api_sweeper(out)
        s.wait_for(r"^computed chunk ", count=2)
    else:
        s = api_sweeper(out, pause=r"^writing .*\([1-9]\d?%\)")
        s.wait_for("^PAUSED")
    rc = s.kill(sig)
    assert rc == 130, s.stderr
    name = signal.Signals(sig).name
    assert f"interrupted by {name}" in s.stderr
    assert "run the same command again to resume" in s.stderr
    assert "was not written" in s.stderr
    assert not out.exists() and no_partial_file(out) == []
    done = valid_chunks(out)
    assert len(done) >= 2
    s = api_sweeper(out)
    assert s.finish() == 0, s.stderr
    assert resume_count(s) == len(done)
    assert len(s.computed) == KILL_CHUNKS - len(done)
    assert_same_map(kinkmap.open_map(out), kill_reference)


@pytest.mark.slow
def test_concurrent_process_is_refused_then_killed_writer_resumed(tmp_path, kill_reference):
    out = tmp_path / "map.nc"
    s = api_sweeper(out, pause=r"^computed chunk \d+ \(2/")
    s.wait_for("^PAUSED")
    with pytest.raises(CheckpointError, match=f"process {s.proc.pid} on"):
        sweep_to_file(KILL_KWARGS, out, chunk_points=KILL_CHUNK)
    other = api_sweeper(out)                               # a second process likewise
    assert other.finish() != 0
    assert "another sweep is writing" in other.stderr
    assert s.kill() == -signal.SIGKILL                     # the kernel drops its flock
    rec = Recorder()
    sweep_to_file(KILL_KWARGS, out, progress=rec)
    assert rec.first().endswith(f"2 of {KILL_CHUNKS} chunks already done")
    assert_same_map(kinkmap.open_map(out), kill_reference)


# -- through the command line, when it exists -------------------------------------------------

def _cli_supports_sweep():
    try:
        import kinkmap.cli as cli
    except ImportError:
        return False
    return hasattr(cli, "main")


def _toml_list(values):
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


@pytest.mark.slow
@pytest.mark.skipif(not _cli_supports_sweep(), reason="kinkmap.cli (kinkmap sweep) not written yet")
def test_cli_sigkill_and_sigint_then_resume(tmp_path, kill_reference):
    cfg = tmp_path / "cfg.toml"
    cfg.write_text(
        f"D = {_toml_list(KILL_KWARGS['D'])}\n"
        f"sigma1 = {_toml_list(KILL_KWARGS['sigma1'])}\n"
        f"c = {KILL_KWARGS['c']!r}\nmethod = 'rk4'\nh = {KILL_KWARGS['h']!r}\n"
        f"chunks = {{ sigma1 = {KILL_CHUNK // 250} }}\n")
    out = tmp_path / "map.nc"
    argv = [sys.executable, "-m", "kinkmap", "sweep", str(cfg), "-o", str(out)]
    s = Sweeper(argv, cwd=tmp_path)
    time.sleep(0.5)
    deadline = time.monotonic() + 120
    while not (sweep_record(out) and done_chunks(out)):
        assert s.proc.poll() is None, s.finish() and s.stderr
        assert time.monotonic() < deadline
        time.sleep(0.05)
    assert s.kill() == -signal.SIGKILL
    assert not out.exists()
    first = valid_chunks(out)
    s = Sweeper(argv, cwd=tmp_path)
    while len(valid_chunks(out)) < len(first) + 2:
        assert s.proc.poll() is None, s.finish() and s.stderr
        time.sleep(0.05)
    rc = s.kill(signal.SIGINT)
    assert rc != 0
    assert "resume" in s.stderr.lower(), s.stderr
    assert not out.exists()
    s = Sweeper(argv, cwd=tmp_path)
    assert s.finish() == 0, s.stderr
    assert_same_map(kinkmap.open_map(out), kill_reference)
    assert sorted(os.listdir(tmp_path)) == ["cfg.toml", "map.nc"]
