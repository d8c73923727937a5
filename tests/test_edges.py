"""The edges a fresh machine, odd paths and signals reach (issue 18, items 1, 2 and 4).

* A job's identity is what was asked for: an axis ``{start, stop, num, spacing}`` keys a
  job by that spec, so values 1 ulp apart (another CPU's numpy) give the same keys,
  fingerprints and the committed results' keys; a subset of a map is not the same job.
* kinkmap's bookkeeping never deletes what it did not make: a checkpoint directory
  holding a user's files is refused (also with fresh and overwrite), a file that looks
  like a kinkmap temporary but holds the user's data is kept, a FIFO is refused at once,
  two outputs of one job on one path are refused before any work.
* Signals and pipes: SIGTERM during a write removes the temporary and exits 143 with one
  line; a killed process's temporary is removed by the next write and said so; Ctrl-C
  while the command line loads is one line; a closed pipe is silent.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap.grids import RangeAxis
from kinkmap.checkpoint import (CheckpointError, _fingerprint_parts, checkpoint_dir,
                                sweep_to_file)
from kinkmap.io import (KinkmapFileWarning, OutputExistsError, check_distinct, check_output,
                        file_job, map_job, open_map, remove_stale_temporaries, save_map,
                        stale_temporaries)
from kinkmap.scene import load_scene, scene_outputs
from kinkmap.sweep import SweepPlan

ROOT = Path(__file__).resolve().parents[1]
GRID = dict(D=RangeAxis(0.1, 0.9, 7), sigma1=RangeAxis(1e-4, 1.0, 5, "log"), c=0.01,
            outputs=["regime", "kink"])


def _dead_pid() -> int:
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    return int(done.stdout)


@pytest.fixture
def another_cpu(monkeypatch):
    """RangeAxis values as another CPU's numpy may give them: every interior value of a
    log axis 1 ulp up (numpy's power and log10 on another SIMD path)."""
    real = RangeAxis.block

    def block(self, start, stop):
        y = real(self, start, stop)
        if self.spacing == "log" and y.size:
            inner = np.arange(max(start, 1), min(stop, self.num - 1)) - start
            y[inner] = np.nextafter(y[inner], np.inf)
        return y
    monkeypatch.setattr(RangeAxis, "block", block)


# -- 1. identity is the request --------------------------------------------------------

def test_the_fixture_really_moves_values(another_cpu):
    ax = RangeAxis(1e-5, 1.0, 300, "log")
    assert np.count_nonzero(np.asarray(ax) != np.geomspace(1e-5, 1.0, 300)) >= 290


def test_keys_and_fingerprints_do_not_depend_on_the_last_bit(monkeypatch):
    here = (map_job(kinkmap.sweep(**GRID, chunks={})),
            _fingerprint_parts(SweepPlan(**GRID)),
            scene_outputs(load_scene(None), ROOT / "results"))
    real = RangeAxis.block
    monkeypatch.setattr(RangeAxis, "block", lambda self, a, b: np.nextafter(
        real(self, a, b), np.inf) if self.spacing == "log" else real(self, a, b))
    assert not np.array_equal(np.asarray(GRID["sigma1"]), np.geomspace(1e-4, 1.0, 5))
    there = (map_job(kinkmap.sweep(**GRID, chunks={})),
             _fingerprint_parts(SweepPlan(**GRID)),
             scene_outputs(load_scene(None), ROOT / "results"))
    assert here == there


def test_committed_results_are_this_jobs_own_on_another_cpu(another_cpu):
    """The README's first command on another machine: kinkmap run replaces its own
    committed results/ (the keys of the files are the scene's, whatever the last bits)."""
    results = ROOT / "results"
    keys = scene_outputs(load_scene(None), results)
    checked = 0
    for path, key in keys.items():
        if path.suffix in (".nc", ".png") and path.exists():
            assert file_job(path) == key, path.name
            checked += 1
    if not checked:
        pytest.skip("no committed results in this checkout")


def test_an_array_axis_is_known_by_its_values():
    """What the API user passes as an array is the request: other values, another job."""
    a = dict(GRID, sigma1=np.geomspace(1e-4, 1.0, 5))
    b = dict(GRID, sigma1=np.nextafter(np.geomspace(1e-4, 1.0, 5), np.inf))
    assert map_job(kinkmap.sweep(**a, chunks={})) != map_job(kinkmap.sweep(**b, chunks={}))


def test_a_subset_of_a_map_is_not_the_same_job(tmp_path):
    """xarray carries encoding (where a read map keeps its file's key) through isel: the
    subset must not replace the whole map as 'the same job'."""
    path = tmp_path / "m.nc"
    save_map(kinkmap.sweep(**GRID), path)
    ds = open_map(path)
    assert map_job(ds) == file_job(path)
    part = ds.isel(D=slice(0, 3))
    assert map_job(part) != file_job(path)
    with pytest.raises(OutputExistsError):
        save_map(part, path)
    assert open_map(path).sizes["D"] == 7


# -- 2. never delete what kinkmap did not make -----------------------------------------

@pytest.mark.parametrize("flags", [{}, {"fresh": True}, {"overwrite": True},
                                   {"fresh": True, "overwrite": True}])
def test_a_checkpoint_directory_holding_user_files_is_refused(tmp_path, flags):
    out = tmp_path / "map.nc"
    partial = checkpoint_dir(out)
    partial.mkdir()
    (partial / "notes.txt").write_text("my notes")
    (partial / "store.zarr").mkdir()
    (partial / "store.zarr" / "data.bin").write_bytes(b"mine")
    with pytest.raises(OutputExistsError, match="did not make"):
        sweep_to_file(dict(GRID), out, **flags)
    assert (partial / "notes.txt").read_text() == "my notes"
    assert (partial / "store.zarr" / "data.bin").read_bytes() == b"mine"
    assert not out.exists()


def test_a_foreign_zarr_store_in_the_checkpoint_is_never_deleted(tmp_path):
    import zarr

    out = tmp_path / "map.nc"
    store = checkpoint_dir(out) / "store.zarr"
    store.parent.mkdir()
    zarr.open_group(os.fspath(store), mode="w").attrs["owner"] = "me"
    for flags in ({}, {"fresh": True}, {"fresh": True, "overwrite": True}):
        with pytest.raises(CheckpointError, match="not written by a kinkmap sweep"):
            sweep_to_file(dict(GRID), out, **flags)
        assert (store / "zarr.json").exists()


def test_a_user_file_named_like_a_temporary_is_kept(tmp_path):
    """Only names kinkmap makes, of dead processes, holding what kinkmap writes, go."""
    pid = _dead_pid()
    user = tmp_path / f".map.nc.tmp-{pid}-0123456789ab"
    user.write_text("a user's text, not a netCDF file")
    ours = tmp_path / f".map.nc.tmp-{pid}-00000000000a"
    ours.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 64)
    assert stale_temporaries(tmp_path / "map.nc") == [str(ours)]
    with pytest.warns(KinkmapFileWarning, match="killed kinkmap process"):
        save_map(kinkmap.sweep(**GRID), tmp_path / "map.nc")
    assert user.read_text() == "a user's text, not a netCDF file"
    assert not ours.exists()


def test_a_store_moved_aside_by_a_killed_process_is_put_back(tmp_path):
    path = tmp_path / "m.zarr"
    save_map(kinkmap.sweep(**GRID), path)
    aside = tmp_path / f".m.zarr.old-{_dead_pid()}-0123456789ab"
    os.rename(path, aside)                   # killed between its two renames
    with pytest.warns(KinkmapFileWarning, match="restored"):
        assert remove_stale_temporaries(path) == [str(aside)]
    assert (path / "zarr.json").exists() and not aside.exists()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("overwrite", [False, True])
def test_a_fifo_output_is_refused_at_once(tmp_path, overwrite):
    fifo = tmp_path / "map.nc"
    os.mkfifo(fifo)
    with pytest.raises(OutputExistsError, match="FIFO"):
        check_output(fifo, overwrite=overwrite)
    # the command line too, without waiting for a writer (a timeout would fail the test)
    cfg = tmp_path / "c.toml"
    cfg.write_text("D = [0.2, 0.5]\nsigma1 = 0.01\nc = 0.01\n")
    done = subprocess.run([sys.executable, "-m", "kinkmap", "sweep", str(cfg), "-o", str(fifo)]
                          + (["--force"] if overwrite else []),
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "FIFO" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_two_outputs_on_one_path_are_refused_before_work(tmp_path):
    (tmp_path / "sub").mkdir()
    with pytest.raises(OutputExistsError, match="same path"):
        check_distinct({"-o": tmp_path / "a.png", "--plot": tmp_path / "sub" / ".." / "a.png"})
    os.symlink(tmp_path, tmp_path / "link")
    with pytest.raises(OutputExistsError, match="same path"):
        check_distinct({"-o": tmp_path / "a.png", "--plot": tmp_path / "link" / "a.png"})
    check_distinct({"-o": tmp_path / "a.nc", "--plot": tmp_path / "a.png", "x": None})
    cfg = tmp_path / "c.toml"
    cfg.write_text("D = [0.2, 0.5]\nsigma1 = 0.01\nc = 0.01\n")
    done = subprocess.run([sys.executable, "-m", "kinkmap", "sweep", str(cfg), "-o",
                           str(tmp_path / "m.nc"), "--plot", str(tmp_path / "m.nc")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "same path" in done.stderr
    assert not (tmp_path / "m.nc").exists()


def test_an_unknown_figure_suffix_fails_before_the_sweep(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("D = [0.2, 0.5]\nsigma1 = 0.01\nc = 0.01\n")
    done = subprocess.run([sys.executable, "-m", "kinkmap", "sweep", str(cfg), "-o",
                           str(tmp_path / "m.nc"), "--plot", str(tmp_path / "m.pnx")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "unknown format '.pnx'" in done.stderr
    assert not (tmp_path / "m.nc").exists()


# -- 4. signals and pipes --------------------------------------------------------------

def _run_script(code, **kw):
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=300, **kw)


def test_sigterm_during_a_write_leaves_no_temporary(tmp_path):
    """A figure being written when SIGTERM comes: the CLI cleans up, one line, 143."""
    out = tmp_path / "fig.png"
    done = _run_script(f"""
        import os, signal, sys
        import kinkmap.io.overwrite as io
        real = io.replace_atomically
        def killed_midway(path, write, **kw):
            def write_then_die(tmp):
                write(tmp)
                os.kill(os.getpid(), signal.SIGTERM)
            return real(path, write_then_die, **kw)
        io.replace_atomically = killed_midway
        from kinkmap.cli import main
        sys.exit(main(["orbit", "--D", "0.5", "--sigma1", "0.001", "--c", "0.01", "--plot", {str(out)!r}]))
        """)
    assert done.returncode == 128 + signal.SIGTERM, done.stderr
    assert done.stderr.strip().splitlines() == ["kinkmap: interrupted: SIGTERM"]
    assert os.listdir(tmp_path) == []


def test_ctrl_c_while_the_command_line_loads_is_one_line():
    done = _run_script("""
        import sys
        class Interrupt:
            def find_spec(self, name, path=None, target=None):
                if name == "kinkmap.cli":
                    raise KeyboardInterrupt
        sys.meta_path.insert(0, Interrupt())
        from kinkmap.__main__ import main
        sys.exit(main())
        """)
    assert done.returncode == 130
    assert done.stderr.strip().splitlines() == ["kinkmap: interrupted"]


def test_a_closed_pipe_is_silent(tmp_path):
    path = tmp_path / "m.nc"
    save_map(kinkmap.sweep(**GRID), path)
    r, w = os.pipe()
    os.close(r)                               # the reader is gone before anything is written
    with warnings.catch_warnings():
        done = subprocess.run([sys.executable, "-m", "kinkmap", "info", str(path)],
                              stdout=w, stderr=subprocess.PIPE, text=True, timeout=300)
    os.close(w)
    assert done.returncode == 141
    assert done.stderr == ""


# -- 1. byte-identical outputs with SOURCE_DATE_EPOCH -----------------------------------

def test_every_promised_output_is_byte_identical(tmp_path):
    """What docs/usage.md promises byte for byte: kinkmap sweep's netCDF (chunked) and
    zarr maps, a boundary file, SVG and PDF figures, each written twice."""
    cfg = tmp_path / "c.toml"
    cfg.write_text('D = { start = 0.1, stop = 0.9, num = 12 }\n'
                   'sigma1 = { start = 1e-4, stop = 1.0, num = 6, spacing = "log" }\n'
                   'c = 0.01\n')
    env = dict(os.environ, SOURCE_DATE_EPOCH="0")

    def kinkmap_cli(*args):
        done = subprocess.run([sys.executable, "-m", "kinkmap", *map(str, args), "-q",
                               "--force"], capture_output=True, text=True, env=env,
                              timeout=600)
        assert done.returncode == 0, done.stderr

    def tree(path):
        if path.is_dir():
            return {str(p.relative_to(path)): p.read_bytes()
                    for p in sorted(path.rglob("*")) if p.is_file()}
        return path.read_bytes()

    made = {}
    for run in ("a", "b"):
        d = tmp_path / run
        d.mkdir()
        kinkmap_cli("sweep", cfg, "-o", d / "m.nc", "--chunk-points", 7)
        kinkmap_cli("sweep", cfg, "-o", d / "m.zarr", "--chunk-points", 7)
        kinkmap_cli("boundary", "--D", "0.2,0.5,0.8", "--c", "0.01", "-o", d / "b.nc")
        kinkmap_cli("plot", d / "m.nc", "-o", d / "f.svg")
        kinkmap_cli("plot", d / "m.nc", "-o", d / "f.pdf")
        made[run] = {name: tree(d / name) for name in ("m.nc", "m.zarr", "b.nc", "f.svg",
                                                       "f.pdf")}
    for name in made["a"]:
        assert made["a"][name] == made["b"][name], name
