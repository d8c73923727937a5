"""Existing files are never replaced unasked (issue 11, class 1).

Every writer, in the API and on the command line, is tried against an output that is
already there: another job's output and a user's own file are refused before any work,
their bytes untouched and nothing else left behind; ``overwrite=True`` / ``--force``
replaces them; the same job's own file (a rerun) is replaced without asking. A directory
where a file goes, a file where a directory goes, is refused even when asked. Most CLI
tests call ``kinkmap.cli.main`` in-process; the ones at the end run ``python -m
kinkmap`` in a subprocess, as a user does.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

import kinkmap
from kinkmap import io
from kinkmap.checkpoint import (CheckpointError, check_sweep_output, checkpoint_dir,
                                sweep_to_file)
from kinkmap.cli import main
from kinkmap.io import JOB_ATTR, OutputExistsError, file_job, map_job
from kinkmap.scene import check_scene_outputs, load_scene, render_scene, scene_outputs
from kinkmap.sweep import SweepPlan

ROOT = Path(__file__).resolve().parents[2]
GRID = dict(D=[0.2, 0.5, 0.8], sigma1=[0.0, 0.1], c=0.01, outputs=["regime", "kink"])
OTHER = dict(GRID, sigma1=[0.0, 0.2])
A_TOML = 'D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\noutputs = ["regime", "kink"]\n'
B_TOML = A_TOML.replace("[0.0, 0.1]", "[0.0, 0.2]")
SCENE = '[maps.mine]\nD = [0.2, 0.5, 0.8]\nsigma1 = [1e-3, 1e-1]\nc = 0.01\n'


# -- helpers ------------------------------------------------------------------------------

def listing(directory):
    """Every path under `directory` with its bytes (directories as None)."""
    out = {}
    for root, dirs, files in os.walk(directory):
        for name in dirs:
            out[os.path.relpath(os.path.join(root, name), directory)] = None
        for name in files:
            p = os.path.join(root, name)
            out[os.path.relpath(p, directory)] = Path(p).read_bytes()
    return out


@pytest.fixture
def no_compute(monkeypatch):
    """Make any grid computation fail loudly: a refusal must come before it."""
    calls = []

    def refuse(self, *args, **kwargs):
        calls.append(1)
        raise AssertionError("a sweep was computed before the output was checked")
    monkeypatch.setattr(SweepPlan, "compute_block", refuse)
    return calls


def cli(capsys, *argv):
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def refused(status, err, *fragments):
    """Exit 2 with one line naming the fragments; no traceback, no temporary name."""
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("kinkmap: error: "), err
    assert ".tmp-" not in err and "Traceback" not in err
    for f in fragments:
        assert str(f) in lines[0], (f, lines[0])


def png_pixels(path):
    """The decompressed image data of a PNG (its IDAT chunks), without the metadata."""
    data = Path(path).read_bytes()
    pos, idat = 8, b""
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        if kind == b"IDAT":
            idat += data[pos + 8:pos + 8 + length]
        pos += 12 + length
    return zlib.decompress(idat)


# -- job keys -----------------------------------------------------------------------------

def test_map_key_is_known_before_computing_and_decided_by_the_inputs(monkeypatch):
    eager = kinkmap.sweep(**GRID)
    lazy = kinkmap.sweep(**GRID, chunks={})
    assert map_job(lazy) == map_job(eager)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "86400")       # another history time stamp
    assert map_job(kinkmap.sweep(**GRID, chunks={})) == map_job(eager)
    keys = {map_job(kinkmap.sweep(**kw, chunks={})) for kw in (
        GRID, OTHER, dict(GRID, c=0.02), dict(GRID, rtol=1e-8), dict(GRID, outputs=["regime"]),
        dict(GRID, method=["exact", "ebm"]),
        dict(D=[0.2], eta=[0.0, 0.1], c=0.01, salt=kinkmap.SaltModel(K=10.0)),
        dict(D=[0.2], eta=[0.0, 0.1], c=0.01, salt=kinkmap.SaltModel(K=11.0)))}
    assert len(keys) == 8
    assert map_job(eager.assign_attrs({JOB_ATTR: "map:given"})) == "map:given"


def test_job_key_is_exact_for_arrays_and_dataclasses():
    a = np.linspace(0, 1, 5000)                    # numpy's repr would elide the middle
    b = a.copy()
    b[2500] = np.nextafter(b[2500], 2)
    assert io.job_key("x", {"a": a}) != io.job_key("x", {"a": b})
    assert io.job_key("x", {"a": a}) == io.job_key("x", {"a": a.copy()})
    assert io.job_key("x", kinkmap.SaltModel(K=10.0)) != io.job_key("x", kinkmap.SaltModel(K=10.5))


# -- save_map -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["m.nc", "m.zarr"])
def test_save_map_refuses_another_map_and_replaces_when_asked(tmp_path, name):
    path = tmp_path / name
    ds, other = kinkmap.sweep(**GRID), kinkmap.sweep(**OTHER)
    kinkmap.save_map(ds, path)
    assert file_job(path) == map_job(ds)
    before = listing(tmp_path)
    with pytest.raises(OutputExistsError, match=r"a (complete )?kinkmap map (store )?over "
                                                r"sigma1 2 x D 3") as info:
        kinkmap.save_map(other, path)
    assert str(path) in str(info.value) and "overwrite=True" in str(info.value)
    assert isinstance(info.value, ValueError)
    assert listing(tmp_path) == before                        # untouched, nothing left
    kinkmap.save_map(ds, path)                                # the same map: its own file
    kinkmap.save_map(kinkmap.open_map(path), path)            # read back, saved back
    kinkmap.save_map(other, path, overwrite=True)
    assert kinkmap.open_map(path).sigma1.values.tolist() == [0.0, 0.2]
    assert sorted(os.listdir(tmp_path)) == [name]


def test_save_map_refuses_a_users_file_before_computing(tmp_path, no_compute):
    path = tmp_path / "notes.nc"
    path.write_text("my notes")
    lazy = kinkmap.sweep(**GRID, chunks={"D": 1})
    with pytest.raises(OutputExistsError, match="a file of 8 bytes is already there"):
        kinkmap.save_map(lazy, path)
    with pytest.raises(OutputExistsError):
        kinkmap.save_map(lazy, path, compute=False)           # refused at the call too
    assert no_compute == [] and path.read_text() == "my notes"
    assert sorted(os.listdir(tmp_path)) == ["notes.nc"]


def test_save_map_delayed_checks_again_before_the_rename(tmp_path):
    path = tmp_path / "m.nc"
    delayed = kinkmap.save_map(kinkmap.sweep(**GRID, chunks={}), path, compute=False)
    path.write_text("appeared meanwhile")
    with pytest.raises(OutputExistsError, match="a file of 18 bytes"):
        delayed.compute()
    assert path.read_text() == "appeared meanwhile"
    assert sorted(os.listdir(tmp_path)) == ["m.nc"]


def test_save_map_never_swaps_files_and_directories(tmp_path):
    ds = kinkmap.sweep(**GRID)
    (tmp_path / "folder.nc").mkdir()
    (tmp_path / "file.zarr").write_text("x")
    mine = tmp_path / "data.zarr"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    (tmp_path / "plain").write_text("x")
    cases = [("folder.nc", "folder.nc is a directory; give a file name"),
             ("file.zarr", "where a zarr store (a directory) goes"),
             ("data.zarr", "a directory that is not a zarr store is there"),
             ("plain/m.nc", "plain is a file, not a directory")]
    before = listing(tmp_path)
    for name, message in cases:
        with pytest.raises(OutputExistsError, match=message.replace("(", r"\(")
                           .replace(")", r"\)")):
            kinkmap.save_map(ds, tmp_path / name, overwrite=True)   # not even when asked
    assert listing(tmp_path) == before
    with pytest.raises(ValueError, match="does not exist"):
        kinkmap.save_map(ds, tmp_path / "nowhere" / "m.nc")
    with pytest.raises(TypeError, match="overwrite must be True or False"):
        kinkmap.save_map(ds, tmp_path / "m.nc", overwrite="yes")


# -- plot.save_figure -------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", ["png", "pdf", "svg"])
def test_save_figure_keeps_what_it_did_not_draw(tmp_path, suffix):
    from matplotlib.figure import Figure

    from kinkmap import plot

    fig = Figure()
    fig.add_subplot().plot([0, 1], [1, 0])
    path = tmp_path / f"f.{suffix}"
    plot.save_figure(fig, path, job="figure:0001")
    assert file_job(path) == "figure:0001"
    plot.save_figure(fig, path, job="figure:0001")            # its own figure: rewritten
    before = path.read_bytes()
    for job in ("figure:0002", None):
        with pytest.raises(OutputExistsError, match="a kinkmap figure of"):
            plot.save_figure(fig, path, job=job)
    assert path.read_bytes() == before
    plot.save_figure(fig, path, job="figure:0002", overwrite=True)
    assert file_job(path) == "figure:0002"
    user = tmp_path / f"mine.{suffix}"
    user.write_bytes(b"not a figure")
    with pytest.raises(OutputExistsError, match="a file of 12 bytes"):
        plot.save_figure(fig, user, job="figure:0001")
    (tmp_path / "dir.png").mkdir()
    with pytest.raises(OutputExistsError, match="is a directory"):
        plot.save_figure(fig, tmp_path / "dir.png", overwrite=True)
    assert sorted(os.listdir(tmp_path)) == sorted(["dir.png", f"f.{suffix}", f"mine.{suffix}"])


def test_the_key_changes_a_png_only_in_its_metadata(tmp_path):
    from matplotlib.figure import Figure

    from kinkmap import plot

    fig = Figure()
    fig.add_subplot().imshow(np.arange(12.0).reshape(3, 4))
    plot.save_figure(fig, tmp_path / "plain.png")
    plot.save_figure(fig, tmp_path / "keyed.png", job="figure:00ff")
    assert png_pixels(tmp_path / "plain.png") == png_pixels(tmp_path / "keyed.png")
    assert file_job(tmp_path / "plain.png") is None


# -- sweep_to_file ----------------------------------------------------------------------------

def test_sweep_to_file_refuses_another_configs_map_before_computing(tmp_path, monkeypatch):
    out = tmp_path / "m.nc"
    sweep_to_file(GRID, out)
    assert file_job(out) == map_job(kinkmap.sweep(**GRID)) == check_sweep_output(GRID, out)
    before = listing(tmp_path)
    messages = []
    with monkeypatch.context() as m:
        m.setattr(SweepPlan, "compute_block", lambda *a, **k: pytest.fail("computed"))
        with pytest.raises(OutputExistsError, match=r"a kinkmap map over sigma1 2 x D 3 "
                                                    r"\(methods exact, c = 0.01"):
            sweep_to_file(OTHER, out, progress=lambda *a: messages.append(a))
    assert messages == [] and listing(tmp_path) == before      # no checkpoint either
    sweep_to_file(GRID, out)                                   # the same sweep again
    sweep_to_file(OTHER, out, overwrite=True)
    assert kinkmap.open_map(out).sigma1.values.tolist() == [0.0, 0.2]
    assert sorted(os.listdir(tmp_path)) == ["m.nc"]


def test_resumed_sweep_is_its_own_job(tmp_path):
    out = tmp_path / "m.nc"
    big = dict(GRID, D=np.linspace(0.1, 0.9, 20))

    def stop(done, total, message):
        if message.startswith("computed chunk 0 "):
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        sweep_to_file(big, out, chunk_points=20, progress=stop)
    assert checkpoint_dir(out).exists() and not out.exists()
    with pytest.raises(CheckpointError, match="belongs to a different config"):
        sweep_to_file(GRID, out)                        # another config's checkpoint
    sweep_to_file(big, out)                             # resumed: no overwrite needed
    assert not checkpoint_dir(out).exists()
    sweep_to_file(big, out)                             # and rewritten
    with pytest.raises(KeyboardInterrupt):              # a checkpoint over a finished map
        sweep_to_file(GRID, out, chunk_points=3, progress=stop, overwrite=True)
    with pytest.raises(OutputExistsError):              # still another config's map there
        sweep_to_file(GRID, out)
    sweep_to_file(GRID, out, overwrite=True)            # finishes the checkpoint
    assert kinkmap.open_map(out).sizes["D"] == 3


def test_sweep_to_file_zarr_store(tmp_path):
    out = tmp_path / "m.zarr"
    sweep_to_file(GRID, out)
    sweep_to_file(GRID, out)                            # its own store: nothing to do
    with pytest.raises(OutputExistsError, match=r"a complete kinkmap sweep store "
                                                r"\(coordinate D: 3 values.* of another "
                                                r"config: coordinate sigma1 \(there: 2 "
                                                r"values \[0 .. 0.1\], now: 2 values"):
        sweep_to_file(OTHER, out)
    with pytest.raises(OutputExistsError):              # --fresh discards checkpoints only
        sweep_to_file(OTHER, out, fresh=True)
    assert kinkmap.open_map(out).sigma1.values.tolist() == [0.0, 0.1]
    sweep_to_file(OTHER, out, overwrite=True)
    assert kinkmap.open_map(out).sigma1.values.tolist() == [0.0, 0.2]
    # a store of the same map written by save_map (kinkmap convert) is this job's too
    copy = tmp_path / "c.zarr"
    kinkmap.save_map(kinkmap.sweep(**GRID), copy)
    sweep_to_file(GRID, copy)
    assert file_job(copy) == map_job(kinkmap.sweep(**GRID))
    (tmp_path / "f.zarr").write_text("x")
    with pytest.raises(OutputExistsError, match="where a zarr store"):
        sweep_to_file(GRID, tmp_path / "f.zarr", overwrite=True)
    assert sorted(os.listdir(tmp_path)) == ["c.zarr", "f.zarr", "m.zarr"]


def test_sweep_to_file_refuses_a_file_where_the_checkpoint_goes(tmp_path):
    out = tmp_path / "m.nc"
    checkpoint_dir(out).write_text("mine")
    with pytest.raises(OutputExistsError, match="where the sweep keeps its checkpoint"):
        sweep_to_file(GRID, out, overwrite=True)
    assert checkpoint_dir(out).read_text() == "mine" and not out.exists()


# -- scenes -------------------------------------------------------------------------------------

def test_a_scene_rewrites_its_own_files_and_nothing_else(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")             # byte-identical reruns
    scene_file = tmp_path / "scene.toml"
    scene_file.write_text(SCENE)
    scene = load_scene(scene_file)
    out = tmp_path / "o"
    written = render_scene(scene, out)
    assert {p.name for p in written} == {"mine.nc", "phase_mine.png", "s_kink_mine.png"}
    keys = scene_outputs(scene, out)
    assert all(file_job(p) == keys[p] for p in written)       # each file carries its key
    first = listing(out)
    render_scene(scene, out)                                   # the same scene: replaced
    assert listing(out) == first                               # (and byte-identical)
    render_scene(scene, out, figures=True)                     # reproduce after run
    # another scene with a map of the same name is refused before any sweep
    scene_file.write_text(SCENE.replace("c = 0.01", "c = 0.02"))
    other = load_scene(scene_file)
    before = listing(out)
    with pytest.raises(OutputExistsError, match=r"mine.nc: a kinkmap map over .*c = 0.01.* "
                                                r"\(\d+ more of the scene's outputs"):
        render_scene(other, out)
    assert listing(out) == before
    (out / "phase_mine.png").unlink()
    (out / "phase_mine.png").write_bytes(b"user")             # a user's file in the way
    with pytest.raises(OutputExistsError, match="phase_mine.png: a file of 4 bytes"):
        check_scene_outputs(scene, out)
    render_scene(other, out, overwrite=True)
    assert float(kinkmap.open_map(out / "mine.nc").c) == 0.02
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OutputExistsError, match="afile is a file, not a directory"):
        render_scene(scene, tmp_path / "afile", overwrite=True)


# -- the command line, in-process -----------------------------------------------------------

@pytest.fixture
def configs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.toml").write_text(A_TOML)
    (tmp_path / "b.toml").write_text(B_TOML)
    return tmp_path / "a.toml", tmp_path / "b.toml"


def test_cli_sweep(tmp_path, capsys, configs, monkeypatch):
    a, b = configs
    assert cli(capsys, "sweep", a, "-o", "m.nc", "-q")[0] == 0
    assert cli(capsys, "sweep", a, "-o", "m.nc", "-q")[0] == 0      # rerun: its own map
    before = listing(tmp_path)
    with monkeypatch.context() as m:
        m.setattr(SweepPlan, "compute_block", lambda *a, **k: pytest.fail("computed"))
        status, _, err = cli(capsys, "sweep", b, "-o", "m.nc")
        refused(status, err, "-o m.nc: a kinkmap map over sigma1 2 x D 3", "--force")
        (tmp_path / "notes.png").write_text("mine")
        status, _, err = cli(capsys, "sweep", a, "-o", "new/n.nc", "--plot", "notes.png")
        refused(status, err, "--plot notes.png: a file of 4 bytes", "--force")
    (tmp_path / "notes.png").unlink()
    assert listing(tmp_path) == before                     # no new/, no n.nc.partial
    assert cli(capsys, "sweep", b, "-o", "m.nc", "-q", "--force")[0] == 0
    assert kinkmap.open_map("m.nc").sigma1.values.tolist() == [0.0, 0.2]
    # the default output name, and --plot rerun
    assert cli(capsys, "sweep", a, "-q", "--plot", "a.png")[0] == 0
    assert cli(capsys, "sweep", a, "-q", "--plot", "a.png")[0] == 0
    status, _, err = cli(capsys, "sweep", b, "-q", "-o", "b.nc", "--plot", "a.png")
    refused(status, err, "--plot a.png: a kinkmap figure")
    assert not Path("b.nc").exists()


def test_cli_sweep_zarr(tmp_path, capsys, configs):
    a, b = configs
    assert cli(capsys, "sweep", a, "-o", "m.zarr", "-q")[0] == 0
    assert cli(capsys, "sweep", a, "-o", "m.zarr", "-q")[0] == 0
    status, _, err = cli(capsys, "sweep", b, "-o", "m.zarr", "--fresh")
    refused(status, err, "-o m.zarr: a complete kinkmap sweep store (coordinate D: 3 values",
            "--force")
    assert cli(capsys, "sweep", b, "-o", "m.zarr", "-q", "--force")[0] == 0
    Path("f.zarr").write_text("x")
    status, _, err = cli(capsys, "sweep", a, "-o", "f.zarr", "--force")
    refused(status, err, "f.zarr: a file of 1 byte is there, where a zarr store")
    assert Path("f.zarr").read_text() == "x"


def test_cli_boundary(tmp_path, capsys, configs):
    a, _ = configs
    assert cli(capsys, "sweep", a, "-o", "map.nc", "-q")[0] == 0
    before = Path("map.nc").read_bytes()
    args = ["boundary", "--D", "0.2:0.8:3", "--c", "0.01", "-q"]
    status, _, err = cli(capsys, *args, "-o", "map.nc")      # the case
    refused(status, err, "-o map.nc: a kinkmap map over", "--force")
    assert Path("map.nc").read_bytes() == before
    assert cli(capsys, "info", "map.nc")[0] == 0
    for name in ("b.nc", "b.csv"):
        assert cli(capsys, *args, "-o", name, "--plot", f"{name}.png")[0] == 0
    assert cli(capsys, *args, "-o", "b.nc", "--plot", "b.nc.png")[0] == 0   # rerun
    csv_before = Path("b.csv").read_bytes()
    status, _, err = cli(capsys, *args, "-o", "b.csv")       # a CSV cannot carry a key
    refused(status, err, "-o b.csv: a file of", "--force")
    status, _, err = cli(capsys, "boundary", "--D", "0.3", "--c", "0.01", "-o", "b.nc")
    refused(status, err, "-o b.nc: a kinkmap boundary over D 3")
    status, _, err = cli(capsys, "boundary", "--D", "0.3", "-o", "new.nc", "--plot",
                         "b.csv.png")
    refused(status, err, "--plot b.csv.png: a kinkmap figure")
    assert not Path("new.nc").exists() and Path("b.csv").read_bytes() == csv_before
    assert cli(capsys, *args, "-o", "b.csv", "--force")[0] == 0
    status, _, err = cli(capsys, "boundary", "--D", "0.3", "-o", "b.txt")
    refused(status, err, "-o b.txt: give a .nc (netCDF) or .csv file name")
    assert cli(capsys, "boundary", "--D", "0.3", "--c", "0.01", "-o", "b.nc", "--force",
               "-q")[0] == 0
    assert cli(capsys, "info", "b.nc")[0] == 0


def test_cli_plot_convert_orbit(tmp_path, capsys, configs):
    a, b = configs
    assert cli(capsys, "sweep", a, "-o", "a.nc", "-q")[0] == 0
    assert cli(capsys, "sweep", b, "-o", "b.nc", "-q")[0] == 0
    # plot
    assert cli(capsys, "plot", "a.nc", "-o", "f.png", "-q")[0] == 0
    assert cli(capsys, "plot", "a.nc", "-o", "f.png", "-q")[0] == 0          # rerun
    before = Path("f.png").read_bytes()
    status, _, err = cli(capsys, "plot", "b.nc", "-o", "f.png")
    refused(status, err, "-o f.png: a kinkmap figure of", "--force")
    status, _, err = cli(capsys, "plot", "a.nc", "-o", "f.png", "--dpi", "72")
    refused(status, err, "-o f.png")                     # another figure: asked first
    assert Path("f.png").read_bytes() == before
    assert cli(capsys, "plot", "b.nc", "-o", "f.png", "-q", "--force")[0] == 0
    assert cli(capsys, "plot", "a.nc", "-q")[0] == 0                        # a.png
    Path("b.png").write_text("mine")
    status, _, err = cli(capsys, "plot", "b.nc")
    refused(status, err, "the figure b.png: a file of 4 bytes")
    # convert
    assert cli(capsys, "convert", "a.nc", "c.zarr", "-q")[0] == 0
    assert cli(capsys, "convert", "a.nc", "c.zarr", "-q")[0] == 0           # rerun
    assert cli(capsys, "convert", "c.zarr", "d.nc", "-q")[0] == 0
    assert file_job("d.nc") == file_job("c.zarr") == file_job("a.nc")
    status, _, err = cli(capsys, "convert", "b.nc", "c.zarr")
    refused(status, err, "B c.zarr: a complete kinkmap map store over sigma1 2 x D 3")
    status, _, err = cli(capsys, "convert", "b.nc", "a.nc")
    refused(status, err, "B a.nc: a kinkmap map over")
    assert cli(capsys, "convert", "b.nc", "c.zarr", "-q", "--force")[0] == 0
    assert kinkmap.open_map("c.zarr").sigma1.values.tolist() == [0.0, 0.2]
    # a sweep of the map a store was converted from continues it (same job key)
    assert cli(capsys, "sweep", b, "-o", "c.zarr", "-q")[0] == 0
    # orbit --plot
    args = ["orbit", "--D", "0.8", "--sigma1", "1e-5", "--c", "0.01", "--plot", "o.png"]
    assert cli(capsys, *args)[0] == 0 and cli(capsys, *args)[0] == 0
    status, _, err = cli(capsys, "orbit", "--D", "0.7", "--sigma1", "1e-5", "--plot", "o.png")
    refused(status, err, "--plot o.png: a kinkmap figure")
    assert "regime" not in err
    assert cli(capsys, "orbit", "--D", "0.7", "--sigma1", "1e-5", "--plot", "o.png",
               "--force")[0] == 0
    os.mkdir("dir.png")
    status, _, err = cli(capsys, "orbit", "--D", "0.7", "--sigma1", "1e-5", "--plot",
                         "dir.png", "--force")
    refused(status, err, "dir.png is a directory")


def test_cli_run_and_reproduce(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("scene.toml").write_text(SCENE)
    run = ["run", "--scene", "scene.toml", "--out", "res", "-q"]
    assert cli(capsys, *run)[0] == 0
    assert cli(capsys, *run)[0] == 0                        # its own results/
    assert cli(capsys, "reproduce", "--scene", "scene.toml", "--out", "res", "-q")[0] == 0
    Path("res/s_kink_mine.png").write_bytes(b"user")        # the user's file in the way
    before = listing("res")
    with monkeypatch.context() as m:
        m.setattr(SweepPlan, "compute_block", lambda *a, **k: pytest.fail("computed"))
        status, _, err = cli(capsys, *run)
    refused(status, err, f"output {Path('res') / 's_kink_mine.png'}: a file of 4 bytes",
            "--force")
    assert listing("res") == before
    assert cli(capsys, *run, "--force")[0] == 0
    assert file_job("res/s_kink_mine.png") is not None
    Path("file").write_text("x")
    status, _, err = cli(capsys, "run", "--scene", "scene.toml", "--out", "file")
    refused(status, err, "file is a file, not a directory")


# -- the command line, as a user runs it ------------------------------------------------------

def kinkmap_cli(cwd, *argv):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "kinkmap", *map(str, argv)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


def test_subprocess_sweep_refuses_another_config_and_force_replaces(tmp_path):
    (tmp_path / "a.toml").write_text(A_TOML)
    (tmp_path / "b.toml").write_text(B_TOML)
    assert kinkmap_cli(tmp_path, "sweep", "a.toml", "-o", "m.nc", "-q")[0] == 0
    assert kinkmap_cli(tmp_path, "sweep", "a.toml", "-o", "m.nc", "-q")[0] == 0
    before = listing(tmp_path)
    status, out, err = kinkmap_cli(tmp_path, "sweep", "b.toml", "-o", "m.nc")
    refused(status, err, "-o m.nc: a kinkmap map over sigma1 2 x D 3 (methods exact, "
                         "c = 0.01, J = 0, r = 1)", "--force")
    assert out == "" and listing(tmp_path) == before
    status, _, err = kinkmap_cli(tmp_path, "sweep", "b.toml", "-o", "m.nc", "-q", "--force")
    assert status == 0, err
    assert kinkmap.open_map(tmp_path / "m.nc").sigma1.values.tolist() == [0.0, 0.2]


def test_subprocess_boundary_over_a_map_keeps_it_readable(tmp_path):
    (tmp_path / "a.toml").write_text(A_TOML)
    assert kinkmap_cli(tmp_path, "sweep", "a.toml", "-o", "map.nc", "-q")[0] == 0
    before = (tmp_path / "map.nc").read_bytes()
    status, _, err = kinkmap_cli(tmp_path, "boundary", "--D", "0.2:0.8:3", "-o", "map.nc")
    refused(status, err, "-o map.nc: a kinkmap map over", "--force")
    assert (tmp_path / "map.nc").read_bytes() == before
    status, out, err = kinkmap_cli(tmp_path, "info", "map.nc")
    assert status == 0 and "regime" in out, err


def test_subprocess_run_refuses_a_users_file_and_reruns_its_own(tmp_path):
    (tmp_path / "scene.toml").write_text(SCENE)
    run = ["run", "--scene", "scene.toml", "--out", "res", "-q"]
    assert kinkmap_cli(tmp_path, *run)[0] == 0
    assert kinkmap_cli(tmp_path, *run)[0] == 0
    (tmp_path / "res" / "phase_mine.png").write_bytes(b"my own figure")
    before = listing(tmp_path)
    status, _, err = kinkmap_cli(tmp_path, *run)
    refused(status, err, "phase_mine.png: a file of 13 bytes is already there", "--force")
    assert listing(tmp_path) == before
    assert kinkmap_cli(tmp_path, *run, "--force")[0] == 0
    assert (tmp_path / "res" / "phase_mine.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_subprocess_directory_where_a_file_goes(tmp_path):
    (tmp_path / "a.toml").write_text(A_TOML)
    (tmp_path / "out.nc").mkdir()
    status, _, err = kinkmap_cli(tmp_path, "sweep", "a.toml", "-o", "out.nc", "--force")
    refused(status, err, "out.nc is a directory; give a file name")
    assert os.listdir(tmp_path / "out.nc") == []


# -- the committed results ----------------------------------------------------------------------

@pytest.mark.parametrize("scene, names", [
    ("default", ["sigma1_D.nc", "eta_D.nc", "phase_sigma1_D.png", "phase_eta_D.png"]),
    ("salts", ["seawater_eta_D.nc", "phase_seawater_eta_D.png"])])
def test_committed_results_carry_their_scenes_keys(scene, names):
    """``kinkmap run`` in the checkout replaces its own results/ without --force."""
    results = ROOT / "results"
    keys = scene_outputs(load_scene(scene), results)
    for name in names:
        path = results / name
        if not path.exists():
            pytest.skip(f"{path} is not in this checkout")
        assert file_job(path) == keys[path], name
    check_scene_outputs(load_scene(scene), results)         # nothing refused


def test_a_file_appearing_during_a_sweep_is_refused_not_replaced(tmp_path):
    """The decision made at the start is checked again before the map's rename: a file
    someone puts at the output while the chunks are computed is kept, the chunks too,
    and a rerun with overwrite=True resumes and replaces it."""
    out = tmp_path / "m.nc"
    grid = dict(D=np.linspace(0.1, 0.9, 9), sigma1=[0.0, 0.05, 0.1], c=0.01,
                outputs=["regime", "kink"])

    def someone_writes(done, total, message=""):
        if str(message).startswith("computed chunk") and not out.exists():
            out.write_bytes(b"a user's notes")

    with pytest.raises(OutputExistsError, match="this job did not write it"):
        sweep_to_file(grid, out, chunk_points=9, progress=someone_writes)
    assert out.read_bytes() == b"a user's notes"
    assert checkpoint_dir(out).exists()                     # the finished chunks are kept
    resumed = []
    sweep_to_file(grid, out, chunk_points=9, overwrite=True,
                  progress=lambda done, total, message="": resumed.append(str(message)))
    assert not any(m.startswith("computed chunk") for m in resumed)  # nothing recomputed
    ds = kinkmap.open_map(out)
    eager = kinkmap.sweep(**grid)
    assert np.array_equal(ds.regime.values, eager.regime.values)
