"""Sweeps on a dask cluster into zarr stores (sweep_to_file(scheduler=...), kinkmap sweep
--scheduler), and the zarr output of the checkpointed sweep.

Every test ends in a complete map equal bit for bit to the eager ``kinkmap.sweep``, or in
a one-line refusal, never in a partial store that opens as a map:

* ``local:2`` (a LocalCluster of two worker processes) and ``local:1`` give the eager map,
  as a ``.zarr`` store and as a ``.nc`` file;
* a worker process killed (SIGKILL) mid-run costs its chunks only: dask runs them on the
  other worker, and the map is the eager one;
* a client process killed with SIGKILL at random moments leaves a store that open_map
  refuses as partial; rerunning the same command finishes it;
* a second client on a store being written is refused by the lock; a store of another
  config is refused naming what differs; chunks truncated or deleted by hand are
  recomputed; a hand-edited sweep record is refused.
"""

from __future__ import annotations

import json
import logging
import os
import random
import re
import signal
import sys
import time

import numpy as np
import pytest

import kinkmap
from kinkmap.checkpoint import CheckpointError, CheckpointWarning, sweep_to_file
from kinkmap.io import OutputExistsError

from test_checkpoint import (KILL_CHUNK, KILL_CHUNKS, KILL_KWARGS, Recorder, Sweeper,
                             _toml_list, assert_matches_eager, assert_same_map, chunk_file,
                             interrupted)

distributed = pytest.importorskip("distributed")

GRID = dict(D=np.linspace(-0.95, 0.95, 41), sigma1=np.linspace(-0.5, 0.5, 10), c=0.2,
            method=["exact", "ebm"])


@pytest.fixture(scope="module")
def kill_reference():
    return kinkmap.sweep(**KILL_KWARGS)


# -- zarr output, this process -----------------------------------------------------------

def test_zarr_output_interrupted_resumed_equals_eager(tmp_path):
    out = tmp_path / "map.zarr"
    exc = interrupted(GRID, out, after=3, chunk_points=50)
    assert f"3 of 10 chunks are saved in {str(out)!r}" in str(exc)
    assert sorted(os.listdir(tmp_path)) == ["map.zarr"]
    with pytest.raises(ValueError, match=r"partial store \(3 of 10 chunks done\)"):
        kinkmap.open_map(out)
    rec = Recorder()
    sweep_to_file(GRID, out, progress=rec)
    assert rec.first().endswith("3 of 10 chunks already done")
    assert len(rec.computed) == 7
    assert_matches_eager(out, GRID)
    assert sorted(os.listdir(tmp_path)) == ["map.zarr"]        # the lock directory went
    rec = Recorder()
    sweep_to_file(GRID, out, progress=rec)                     # complete: nothing to do
    assert rec.computed == []
    assert_matches_eager(out, GRID)


def test_zarr_store_of_another_config_is_refused(tmp_path):
    out = tmp_path / "map.zarr"
    sweep_to_file(GRID, out, chunk_points=100)
    other = dict(GRID, c=0.25)
    for fresh in (False, True):        # a finished map is not a checkpoint: --fresh keeps it
        with pytest.raises(OutputExistsError, match="a complete kinkmap sweep store .* of "
                                                    "another config: coordinate c"):
            sweep_to_file(other, out, fresh=fresh)
    assert_matches_eager(out, GRID)                            # untouched
    assert sorted(os.listdir(tmp_path)) == ["map.zarr"]        # no lock left behind
    sweep_to_file(other, out, overwrite=True)
    assert_matches_eager(out, other)


def test_foreign_directories_are_never_overwritten(tmp_path):
    out = tmp_path / "data.zarr"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    for fresh in (False, True):
        with pytest.raises(OutputExistsError, match="not a zarr store"):
            sweep_to_file(GRID, out, fresh=fresh, overwrite=fresh)
    assert (out / "notes.txt").read_text() == "keep"
    plain = tmp_path / "plain.zarr"
    kinkmap.save_map(kinkmap.sweep(**GRID), plain)             # a map, but not a sweep's
    with pytest.raises(OutputExistsError, match="a complete kinkmap map store"):
        sweep_to_file(dict(GRID, c=0.25), plain)               # another map: refused
    sweep_to_file(GRID, plain)                                 # the same map: this job's
    assert_matches_eager(plain, GRID)


def test_hand_edited_zarr_store(tmp_path):
    out = tmp_path / "map.zarr"
    interrupted(GRID, out, after=4, chunk_points=50)
    chunk_file(out, "omega_exact", 1).write_bytes(b"\x00" * 7)          # truncated
    chunk_file(out, "regime_ebm", 2).unlink()                           # deleted
    rec = Recorder()
    with pytest.warns(CheckpointWarning, match="unreadable"):
        sweep_to_file(GRID, out, progress=rec)
    assert sorted(int(m.split()[2]) for m in rec.computed) == [1, 2] + list(range(4, 10))
    assert_matches_eager(out, GRID)
    # the sweep record edited by hand: its fingerprint no longer matches; the map still
    # carries this job's key (as after a numba upgrade): this job's own, computed again
    # (a complete store keeps the record in its child group kinkmap_sweep)
    meta = out / "kinkmap_sweep" / "zarr.json"
    doc = json.loads(meta.read_text())
    doc["attributes"]["kinkmap_sweep"]["fingerprint"] = "0" * 64
    meta.write_text(json.dumps(doc))
    rec = Recorder()
    sweep_to_file(GRID, out, progress=rec)
    assert rec.first().startswith("starting") and rec.computed   # from scratch
    assert_matches_eager(out, GRID)
    doc = json.loads(meta.read_text())
    doc["attributes"]["kinkmap_sweep"]["fingerprint"] = "0" * 64
    meta.write_text(json.dumps(doc))
    root = json.loads((out / "zarr.json").read_text())
    root["attributes"]["kinkmap_job"] = "map:0"
    (out / "zarr.json").write_text(json.dumps(root))
    with pytest.raises(OutputExistsError, match="of another config: unknown differences"):
        sweep_to_file(GRID, out)
    doc["attributes"]["kinkmap_sweep"] = "garbage"
    meta.write_text(json.dumps(doc))
    with pytest.raises(CheckpointError, match="unreadable kinkmap_sweep record"):
        sweep_to_file(GRID, out)


def test_truncated_store_is_refused_until_fresh(tmp_path):
    out = tmp_path / "map.zarr"
    interrupted(GRID, out, after=2, chunk_points=50)
    import shutil
    shutil.rmtree(out / "kinkmap_done")                  # an array of the store gone
    with pytest.raises(CheckpointError, match=r"store .* is damaged .*fresh=True") as info:
        sweep_to_file(GRID, out)
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match="partial store"):
        kinkmap.open_map(out)
    sweep_to_file(GRID, out, fresh=True)
    assert_matches_eager(out, GRID)


def test_bad_scheduler_names(tmp_path):
    for bad, match in [("local:0", r"an int in \[1, "), ("local:x", r"an int in \[1, "),
                       ("local:1000000", r"4 per core"),
                       (3, "must be a name"), ("not an address", "not a dask scheduler")]:
        with pytest.raises(ValueError, match=match):
            sweep_to_file(GRID, tmp_path / "m.zarr", scheduler=bad)
    assert os.listdir(tmp_path) == []


# -- on a LocalCluster ---------------------------------------------------------------------

@pytest.mark.slow
def test_local_cluster_equals_eager(tmp_path):
    rec = Recorder()
    sweep_to_file(GRID, tmp_path / "m.zarr", chunk_points=100, scheduler="local:2",
                  progress=rec)
    assert sorted(int(m.split()[2]) for m in rec.computed) == [0, 1, 2, 3, 4]
    assert [m for _, _, m in rec.messages if re.match(r"dask dashboard: http://\S+:\d+/", m)]
    assert_matches_eager(tmp_path / "m.zarr", GRID)
    sweep_to_file(GRID, tmp_path / "m.nc", chunk_points=100, scheduler="local:1")
    assert_matches_eager(tmp_path / "m.nc", GRID)
    assert sorted(os.listdir(tmp_path)) == ["m.nc", "m.zarr"]


@pytest.mark.slow
def test_worker_killed_mid_run_costs_only_its_chunks(tmp_path, kill_reference):
    out = tmp_path / "map.zarr"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=logging.CRITICAL) \
            as cluster, distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        assert len(pids) == 2
        killed = []

        def kill_one():
            if not killed:
                killed.append(pids[0])
                os.kill(pids[0], signal.SIGKILL)
        rec = Recorder(stop_at=r"^computed chunk \d+ \(1/", action=kill_one)
        lost = next(a for a, pid in client.run(os.getpid).items() if pid == pids[0])
        with pytest.warns(CheckpointWarning) as caught:
            sweep_to_file(KILL_KWARGS, out, chunk_points=KILL_CHUNK,
                          scheduler=cluster.scheduler_address, progress=rec)
        assert killed
    gone = [str(w.message) for w in caught if "was lost" in str(w.message)]
    assert gone[:1] == [f"dask worker {lost} was lost; its chunks are run again on the "
                        "other workers"], gone
    chunks = [int(m.split()[2]) for m in rec.computed]
    assert sorted(chunks) == list(range(KILL_CHUNKS))           # each reported once
    assert_same_map(kinkmap.open_map(out), kill_reference)


CLUSTER_SCRIPT = r"""
import json, os, re, sys, time
from kinkmap.checkpoint import sweep_to_file, SweepInterrupted
if __name__ == "__main__":
    cfg = json.loads(sys.argv[1])
    pause = os.environ.get("KINKMAP_TEST_PAUSE")
    def progress(done, total, message):
        print(message, flush=True)
        if pause and re.search(pause, message):
            print("PAUSED", flush=True)
            time.sleep(120)
    sweep_to_file(cfg["kwargs"], cfg["out"], chunk_points=cfg["chunk_points"],
                  progress=progress, scheduler=cfg["scheduler"])
    print("DONE", flush=True)
"""


def cluster_sweeper(out, scheduler="local:2", pause=None):
    cfg = json.dumps({"kwargs": KILL_KWARGS, "out": str(out), "chunk_points": KILL_CHUNK,
                      "scheduler": scheduler})
    return Sweeper([sys.executable, "-c", CLUSTER_SCRIPT, cfg], pause=pause)


@pytest.mark.slow
def test_second_client_on_the_store_is_refused(tmp_path, kill_reference):
    out = tmp_path / "map.zarr"
    s = cluster_sweeper(out, pause=r"^computed chunk \d+ \(2/")
    s.wait_for("^PAUSED", timeout=300)
    with pytest.raises(CheckpointError, match=f"another sweep is writing .*process {s.proc.pid}"):
        sweep_to_file(KILL_KWARGS, out, chunk_points=KILL_CHUNK, scheduler="local:1")
    with pytest.raises(ValueError, match="partial store"):
        kinkmap.open_map(out)
    assert s.kill() == -signal.SIGKILL
    sweep_to_file(KILL_KWARGS, out)                     # finished here, without a cluster
    assert_same_map(kinkmap.open_map(out), kill_reference)


@pytest.mark.slow
def test_cli_client_killed_at_random_moments_then_rerun(tmp_path, kill_reference):
    cfg = tmp_path / "cfg.toml"
    cfg.write_text(
        f"D = {_toml_list(KILL_KWARGS['D'])}\n"
        f"sigma1 = {_toml_list(KILL_KWARGS['sigma1'])}\n"
        f"c = {KILL_KWARGS['c']!r}\nmethod = 'rk4'\nh = {KILL_KWARGS['h']!r}\n"
        f"chunks = {{ sigma1 = {KILL_CHUNK // 250} }}\n")
    out = tmp_path / "map.zarr"
    argv = [sys.executable, "-m", "kinkmap", "sweep", str(cfg), "-o", str(out),
            "--scheduler", "local:2"]
    rng = random.Random(20261215)
    kills = 0
    for _ in range(3):
        s = Sweeper(argv, cwd=tmp_path)
        time.sleep(rng.uniform(2.0, 12.0))
        if s.proc.poll() is not None:
            break
        s.kill()
        kills += 1
        try:                                    # never a partial store that opens
            ds = kinkmap.open_map(out)
        except (ValueError, FileNotFoundError) as exc:
            assert re.search("partial store|does not exist", str(exc)), exc
        else:
            assert_same_map(ds, kill_reference)
    s = Sweeper(argv, cwd=tmp_path)
    assert s.finish() == 0, s.stderr
    assert_same_map(kinkmap.open_map(out), kill_reference)
    assert sorted(os.listdir(tmp_path)) == ["cfg.toml", "map.zarr"]
    assert kills >= 1
    # and a store of another config: a one-line refusal naming what differs
    cfg.write_text(cfg.read_text().replace(f"c = {KILL_KWARGS['c']!r}", "c = 0.31"))
    s = Sweeper(argv, cwd=tmp_path)
    assert s.finish() == 2
    err = [ln for ln in s.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and "a complete kinkmap sweep store" in err[0] \
        and "of another config: coordinate c (there: 0.2999" in err[0] \
        and "--force" in err[0], s.stderr


# -- numba threads, workers that come and go, the dashboard ----------------------------------

@pytest.mark.slow
def test_numba_threads_per_chunk_are_the_workers_dask_threads(tmp_path):
    """A single-threaded worker computes its chunks on one numba thread, not on every
    core (numba's default), and its thread's setting is restored after each chunk."""
    numba = pytest.importorskip("numba")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=logging.CRITICAL) \
            as cluster, distributed.Client(cluster) as client:
        (address,) = client.nthreads()
        before = client.submit(numba.get_num_threads, pure=False).result()
        rec = Recorder()
        sweep_to_file(GRID, tmp_path / "m.zarr", chunk_points=100,
                      scheduler=cluster.scheduler_address, progress=rec)
        # the worker's one executor thread ran the chunks: its numba setting is back
        after = client.submit(numba.get_num_threads, pure=False).result()
    assert before == numba.config.NUMBA_NUM_THREADS    # every core, by default
    assert after == before
    lines = [m for _, _, m in rec.messages if m.startswith("dask worker")]
    assert lines == [f"dask worker {address}: 1 numba thread per chunk"]
    assert_matches_eager(tmp_path / "m.zarr", GRID)


def test_no_workers_times_out_and_keeps_the_store(tmp_path, monkeypatch):
    from kinkmap import cluster as kcluster
    monkeypatch.setattr(kcluster, "WORKER_TIMEOUT", 2.0)
    out = tmp_path / "m.zarr"
    with distributed.LocalCluster(n_workers=0, processes=True, dashboard_address=None,
                                  silence_logs=logging.CRITICAL) as cluster:
        rec = Recorder()
        with pytest.raises(kcluster.NoWorkersError,
                           match=f"scheduler {cluster.scheduler_address} had no worker "
                                 "for 2 s; start workers with 'dask worker") as info:
            sweep_to_file(GRID, out, chunk_points=100, scheduler=cluster.scheduler_address,
                          progress=rec)
    assert isinstance(info.value, OSError)
    assert any(m.startswith("waiting for dask workers: the scheduler "
                            f"{cluster.scheduler_address} has none (giving up after 2 s")
               for _, _, m in rec.messages)
    with pytest.raises(ValueError, match="partial store"):
        kinkmap.open_map(out)
    sweep_to_file(GRID, out)                   # the lock was released: resumed here
    assert_matches_eager(out, GRID)


def test_bad_worker_timeout():
    from kinkmap.checks import KinkmapTypeError
    from kinkmap.cluster import check_worker_timeout
    assert check_worker_timeout(float("inf")) == float("inf")
    for bad in (0, -1.0, float("nan")):
        with pytest.raises(ValueError, match=r"worker_timeout must be > 0 seconds"):
            check_worker_timeout(bad)
    with pytest.raises(KinkmapTypeError, match="worker_timeout must be a real number"):
        check_worker_timeout("300")


# -- dask-jobqueue: the job scripts docs/cluster.md's arguments write -------------------------

JOBQUEUE_COMMON = dict(cores=8, processes=8, memory="32GiB", walltime="04:00:00",
                       worker_extra_args=["--lifetime", "3h50m", "--lifetime-stagger", "4m"],
                       job_script_prologue=["export NUMBA_CACHE_DIR=/shared/numba-cache"])


@pytest.mark.parametrize("name, extra, header", [
    ("SLURMCluster", {}, ["#SBATCH --cpus-per-task=8", "#SBATCH -t 04:00:00"]),
    ("PBSCluster", {"resource_spec": "select=1:ncpus=8:mem=32GB"},
     ["#PBS -l select=1:ncpus=8:mem=32GB", "#PBS -l walltime=04:00:00"]),
    ("SGECluster", {"resource_spec": "h_vmem=4G", "job_extra_directives": ["-pe smp 8"]},
     ["#$ -l h_vmem=4G", "#$ -pe smp 8", "#$ -l h_rt=04:00:00"]),
    ("LSFCluster", {"ncpus": 8}, ["#BSUB -n 8", "#BSUB -W 04:00:00"]),
])
def test_jobqueue_advice_writes_the_job_script_it_says(name, extra, header):
    jobqueue = pytest.importorskip("dask_jobqueue")
    with getattr(jobqueue, name)(**JOBQUEUE_COMMON, **extra,
                                 scheduler_options={"dashboard_address": None}) as cluster:
        script = cluster.job_script()
    lines = script.splitlines()
    for line in header:
        assert line in lines, (line, script)
    # one CPU request per job, of 8 CPUs
    cpus = [ln for ln in lines if re.search(r"cpus-per-task|ncpus|-pe |BSUB -n", ln)]
    assert len(cpus) == 1, script
    worker = lines[-1].split()
    for flag, value in [("--nworkers", "8"), ("--nthreads", "1"), ("--lifetime", "3h50m"),
                        ("--lifetime-stagger", "4m")]:
        assert worker[worker.index(flag) + 1] == value, script
    assert "export NUMBA_CACHE_DIR=/shared/numba-cache" in lines


def test_jobqueue_slurm_cpus_in_extra_directives_are_doubled():
    """What docs/cluster.md warns against (its former advice): two --cpus-per-task."""
    jobqueue = pytest.importorskip("dask_jobqueue")
    with jobqueue.SLURMCluster(cores=1, processes=1, memory="4GiB", walltime="04:00:00",
                               job_extra_directives=["--cpus-per-task=8"],
                               scheduler_options={"dashboard_address": None}) as cluster:
        script = cluster.job_script()
    assert re.findall(r"--cpus-per-task=\d+", script) == ["--cpus-per-task=1",
                                                          "--cpus-per-task=8"]
