"""Every row of docs/bad_input.md, tried: the bad input gets the error the table says.

The table's rows are read from the document itself (``| N | kind | input | where |
error |``, the error written as ``TypeName: "excerpt"`` or ``exit 2: "excerpt"``); each
row number has a case below that feeds that input to the library or to the command line
(``kinkmap.cli.main([...])``: exit status 2, the excerpt on stderr, no traceback). A row
without a case, or a case without a row, fails the test too, so the table and the
tests stay one list.

``python tests/test_bad_input_table.py`` prints what every case gets now (to write the
table from).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap.checkpoint import CheckpointError, checkpoint_dir, sweep_to_file

DOC = Path(__file__).resolve().parents[1] / "docs" / "bad_input.md"
GOOD = dict(D=np.linspace(0.1, 0.9, 9), sigma1=np.linspace(-0.2, 0.2, 5), c=0.01)


def _cli():
    try:
        from kinkmap import cli
    except ImportError:
        return None
    return cli if hasattr(cli, "main") else None


class CLIResult(Exception):
    """What a CLI case produced (raised so that every case is 'an error')."""

    def __init__(self, status, stderr):
        super().__init__(stderr.strip())
        self.status = status


def cli(tmp, *argv, capsys=None):
    mod = _cli()
    if mod is None:
        pytest.skip("kinkmap.cli is not written yet")
    argv = [str(a) for a in argv]
    if capsys is not None:
        capsys.readouterr()
        status = mod.main(argv)
        err = capsys.readouterr().err
    else:                                   # the printing helper: a child process
        proc = subprocess.run([sys.executable, "-m", "kinkmap", *argv], capture_output=True,
                              text=True, cwd=tmp)
        status, err = proc.returncode, proc.stderr
    raise CLIResult(status, err)


def toml(tmp, text, name="cfg.toml"):
    p = Path(tmp) / name
    p.write_text(text)
    return p


GOOD_TOML = "D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\n"


def a_map(tmp, name="map.nc", **kw):
    p = Path(tmp) / name
    kinkmap.save_map(kinkmap.sweep(**(kw or GOOD)), p)
    return p


def interrupted_checkpoint(tmp, kwargs=GOOD, name="map.nc"):
    out = Path(tmp) / name

    def stop(done, total, message):
        if message.startswith("computed chunk 1 "):
            raise KeyboardInterrupt
    try:
        sweep_to_file(kwargs, out, chunk_points=9, progress=stop)
    except KeyboardInterrupt:
        pass
    assert checkpoint_dir(out).exists()
    return out


# -- the cases, by row number --------------------------------------------------------------

def case_1(tmp, capsys):
    kinkmap.orbit(1.2, 0.1)


def case_2(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, r=-1.0)


def case_3(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, J=-0.1)


def case_4(tmp, capsys):
    kinkmap.orbit(0.5, float("nan"))


def case_5(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, method="rk5")


def case_6(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, method="rk4", hh=0.1)


def case_7(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, method="rk4", h=1e-7)


def case_8(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, method="ebm", variant="printed")


def case_9(tmp, capsys):
    kinkmap.sweep(D=[0.1, 0.1, 0.2], sigma1=0.0)


def case_10(tmp, capsys):
    kinkmap.sweep(D=[0.3, 0.1, 0.2], sigma1=0.0)


def case_11(tmp, capsys):
    kinkmap.sweep(D=[], sigma1=0.0)


def case_12(tmp, capsys):
    kinkmap.sweep(D=0.5)


def case_13(tmp, capsys):
    kinkmap.sweep(D=0.5, sigma1=0.1, eta=0.001)


def case_14(tmp, capsys):
    kinkmap.sweep(D=0.5, sigma1=0.1, outputs=["omgea"])


def case_15(tmp, capsys):
    kinkmap.sweep(D=[0.5, 0.6], sigma1=0.1, chunks={"eta": 2})


def case_16(tmp, capsys):
    kinkmap.sweep(D=0.5, sigma1=0.1, r=0.0)


def case_17(tmp, capsys):
    kinkmap.sweep(D=np.linspace(0.1, 0.9, 3), sigma1=0.1, method=["exact", "exact"])


def case_18(tmp, capsys):
    kinkmap.SaltModel(temperature=-1.0)


def case_19(tmp, capsys):
    kinkmap.SaltModel(bending_stiffness=1e-28, persistence_length=1e-6)


def case_20(tmp, capsys):
    kinkmap.sweep(D=0.5, eta=[-0.1, 0.1], salt=kinkmap.SaltModel())


def case_21(tmp, capsys):
    kinkmap.boundary(0.5, sigma1_range=(1.0, -1.0))


def case_22(tmp, capsys):
    kinkmap.save_map(xr.Dataset({"x": ("t", [1.0])}), Path(tmp) / "x.nc")


def case_23(tmp, capsys):
    sweep_to_file(dict(GOOD, progress=print), Path(tmp) / "map.nc")


def case_24(tmp, capsys):
    sweep_to_file(GOOD, Path(tmp) / "map.nc", chunk_points=0)


def case_25(tmp, capsys):
    sweep_to_file(GOOD, Path(tmp) / "no_such_dir" / "map.nc")


def case_26(tmp, capsys):
    out = interrupted_checkpoint(tmp)
    sweep_to_file(dict(GOOD, c=0.5), out)


def case_27(tmp, capsys):
    out = Path(tmp) / "map.nc"
    part = checkpoint_dir(out)
    part.mkdir()
    (part / "lock").write_text(json.dumps({"pid": os.getppid(), "host": socket.gethostname()}))
    import kinkmap.checkpoint.lock as ck
    saved, ck.fcntl = ck.fcntl, None          # the pid-file lock (no flock)
    try:
        sweep_to_file(GOOD, out)
    finally:
        ck.fcntl = saved


def case_28(tmp, capsys):
    out = interrupted_checkpoint(tmp)
    # the checkpoint's metadata (a zarr store since issue 12; was manifest.json)
    (checkpoint_dir(out) / "store.zarr" / "zarr.json").write_text("{ damaged")
    sweep_to_file(GOOD, out)


# TOML configs, through `kinkmap sweep CONFIG -o MAP.nc`

def _sweep_toml(tmp, capsys, text):
    cli(tmp, "sweep", toml(tmp, text), "-o", Path(tmp) / "out.nc", capsys=capsys)


def case_29(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\nsigma = 0.1\n")


def case_30(tmp, capsys):
    _sweep_toml(tmp, capsys, "sigma1 = 0.1\nc = 0.01\n")


def case_31(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5\nsigma1 = 0.1\n")


def case_32(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = { start = 0.1, stop = 0.9, num = 0 }\nsigma1 = 0.1\n")


def case_33(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\nsigma1 = { start = 0.0, stop = 1.0, num = 5, "
                             "spacing = \"log\" }\n")


def case_34(tmp, capsys):
    _sweep_toml(tmp, capsys, GOOD_TOML + "method = \"exakt\"\n")


def case_35(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = \"0.5\"\nsigma1 = 0.1\n")


def case_36(tmp, capsys):
    _sweep_toml(tmp, capsys, GOOD_TOML + "[salt]\ntempreature = 300.0\n")


def case_37(tmp, capsys):
    _sweep_toml(tmp, capsys, GOOD_TOML + "h = 0.01\n")


def case_38(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\nsigma1 = 0.1\nJ = -1.0\n")


def case_39(tmp, capsys):
    p = Path(tmp) / "latin1.toml"
    p.write_bytes("D = 0.5 # \xe9\nsigma1 = 0.1\n".encode("latin-1"))
    cli(tmp, "sweep", p, "-o", Path(tmp) / "out.nc", capsys=capsys)


def case_40(tmp, capsys):
    cli(tmp, "sweep", Path(tmp) / "missing.toml", "-o", Path(tmp) / "out.nc", capsys=capsys)


# CLI flags

def case_41(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", Path(tmp) / "o.nc", "--chunk-points", "0",
        capsys=capsys)


def case_42(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "--scale", "abc", capsys=capsys)


def case_43(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", capsys=capsys)


def case_44(tmp, capsys):
    cli(tmp, "orbit", "--D", "2", "--sigma1", "0.1", capsys=capsys)


def case_45(tmp, capsys):
    cli(tmp, "frobnicate", capsys=capsys)


def case_46(tmp, capsys):
    cli(tmp, "sweep", capsys=capsys)


def case_47(tmp, capsys):
    cli(tmp, "boundary", "--sigma1-range", "1", capsys=capsys)


def case_48(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--h", "0.1", capsys=capsys)


def case_49(tmp, capsys):
    d = Path(tmp) / "adir.nc"
    d.mkdir()
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", d, capsys=capsys)


def case_50(tmp, capsys):
    cfg = toml(tmp, "D = [0.1, 0.3, 0.5, 0.7, 0.9]\nsigma1 = [0.0, 0.1, 0.2]\n")
    out = Path(tmp) / "m.nc"
    interrupted_checkpoint(tmp, dict(D=[0.1, 0.3, 0.5, 0.7, 0.9], sigma1=[0.0, 0.1, 0.3]),
                           name="m.nc")
    cli(tmp, "sweep", cfg, "-o", out, capsys=capsys)


def case_51(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--method", "rk4", "--h", "nan",
        capsys=capsys)


# files

def case_52(tmp, capsys):
    kinkmap.open_map(Path(tmp) / "missing.nc")


def case_53(tmp, capsys):
    p = Path(tmp) / "empty.nc"
    p.write_bytes(b"")
    kinkmap.open_map(p)


def case_54(tmp, capsys):
    p = Path(tmp) / "notes.nc"
    p.write_text("not a map\n")
    kinkmap.open_map(p)


def case_55(tmp, capsys):
    good = a_map(tmp)
    p = Path(tmp) / "half.nc"
    p.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    kinkmap.open_map(p)


def case_56(tmp, capsys):
    p = Path(tmp) / "foreign.nc"
    xr.Dataset({"temperature": ("t", [1.0, 2.0])}).to_netcdf(p, engine="netcdf4")
    kinkmap.open_map(p)


def case_57(tmp, capsys):
    ds = kinkmap.open_map(a_map(tmp))
    ds.attrs["kinkmap_format_version"] = 2
    p = Path(tmp) / "future.nc"
    ds.to_netcdf(p, engine="netcdf4")
    kinkmap.open_map(p)


def case_58(tmp, capsys):
    ds = kinkmap.open_map(a_map(tmp))
    ds["regime"] = ds["regime"].astype(float)
    p = Path(tmp) / "float_regime.nc"
    ds.to_netcdf(p, engine="netcdf4")
    kinkmap.open_map(p)


def case_59(tmp, capsys):
    d = Path(tmp) / "folder.nc"
    d.mkdir()
    kinkmap.open_map(d)


def case_60(tmp, capsys):
    cli(tmp, "info", Path(tmp) / "missing.nc", capsys=capsys)


def case_61(tmp, capsys):
    p = Path(tmp) / "notes.nc"
    p.write_text("not a map\n")
    cli(tmp, "plot", p, capsys=capsys)


def case_62(tmp, capsys):
    kinkmap.sweep(D=0.5, eta=[0.0, 0.1], salt=kinkmap.SeawaterSalt(), sigma0=[0.07, 0.08])


def case_63(tmp, capsys):
    kinkmap.sweep(D=0.5, eta=[0.0, 3.0], salt=kinkmap.SeawaterSalt())


def case_64(tmp, capsys):
    kinkmap.sweep(D=0.5, eta=[0.0, 1.0], salt=kinkmap.SaltModel(sigma0=0.01), negative_sigma="error")


def case_65(tmp, capsys):
    kinkmap.boundary(0.5, along="eta", salt=kinkmap.SeawaterSalt(), eta_range=(0.0, 3.0))


def case_66(tmp, capsys):
    kinkmap.boundary(0.5, sigma0=[0.07, 0.08])


def case_67(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\neta = [0.0, 0.1]\n[salt]\nmodel = \"sea\"\n")


def case_68(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\neta = [0.0, 0.1]\n[salt]\nmodel = \"seawater\"\nsigma0 = 0.07\n")


def case_69(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\neta = [0.0, 0.1]\n[salt]\nmodel = \"table\"\nfile = \"nacl.csv\"\n")


def case_70(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.5", "--along", "eta", "--salt", "model=linear", capsys=capsys)


def case_71(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene(temperature=25)


def case_72(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene().sigma1(72)


def case_73(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene(length_unit=1.0)


def case_74(tmp, capsys):
    from kinkmap.units import PhysicalScene
    kinkmap.sweep(D=0.5, sigma1=0.1, physical=PhysicalScene(), r=2.0)


def case_75(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\nsigma1 = 0.1\n[physical]\nradius = \"1 nn\"\n")


def case_76(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\n[physical]\ntension = 72\n")


def case_77(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.5", "--over", "c=0,0.01", capsys=capsys)


def case_78(tmp, capsys):
    kinkmap.boundary(0.5, cc=[0.0, 0.01])


def case_79(tmp, capsys):
    out = Path(tmp) / "half.zarr"
    with contextlib.suppress(KeyboardInterrupt):
        sweep_to_file(GOOD, out, chunk_points=27, progress=_stop_after_first_chunk)
    kinkmap.open_map(out)


def case_80(tmp, capsys):
    out = Path(tmp) / "m.zarr"
    kinkmap.save_map(kinkmap.sweep(**GOOD), out)
    chunk = next(p for p in (out / "regime" / "c").rglob("*") if p.is_file())
    data = bytearray(chunk.read_bytes())
    data[-1] ^= 0x01                              # in the crc32c checksum itself
    chunk.write_bytes(bytes(data))
    kinkmap.open_map(out)


def case_81(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, "D = [0.2, 0.5]\nsigma1 = 0.1\n"), "-o",
        Path(tmp) / "m.zarr", "--scheduler", "local:0", capsys=capsys)


def case_82(tmp, capsys):
    kinkmap.orbit(0.5, eta=0.1)


def case_83(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, eta=0.1, salt=kinkmap.SaltModel())


def case_84(tmp, capsys):
    from kinkmap.units import PhysicalScene
    kinkmap.boundary(0.5, physical=PhysicalScene(), r=2.0)


# --- files (class 1) ---

OTHER_GOOD = dict(GOOD, sigma1=np.linspace(-0.2, 0.2, 3))
A_TOML = "D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.1]\nc = 0.01\n"
B_TOML = "D = [0.2, 0.5, 0.8]\nsigma1 = [0.0, 0.2]\nc = 0.01\n"
SMALL_SCENE = "[maps.mine]\nD = [0.2, 0.5, 0.8]\nsigma1 = [1e-3, 1e-1]\nc = 0.01\n"


def _cli_ok(tmp, *argv):
    from kinkmap.cli import main
    assert main([str(a) for a in argv] + ["-q"]) == 0


def case_100(tmp, capsys):
    a_map(tmp, "m.nc")
    kinkmap.save_map(kinkmap.sweep(**OTHER_GOOD), Path(tmp) / "m.nc")


def case_101(tmp, capsys):
    (Path(tmp) / "notes.nc").write_text("mine")
    kinkmap.save_map(kinkmap.sweep(**GOOD), Path(tmp) / "notes.nc")


def case_102(tmp, capsys):
    (Path(tmp) / "folder.nc").mkdir()
    kinkmap.save_map(kinkmap.sweep(**GOOD), Path(tmp) / "folder.nc", overwrite=True)


def case_103(tmp, capsys):
    (Path(tmp) / "m.zarr").write_text("x")
    kinkmap.save_map(kinkmap.sweep(**GOOD), Path(tmp) / "m.zarr", overwrite=True)


def case_104(tmp, capsys):
    (Path(tmp) / "data.zarr").mkdir()
    (Path(tmp) / "data.zarr" / "notes.txt").write_text("keep")
    kinkmap.save_map(kinkmap.sweep(**GOOD), Path(tmp) / "data.zarr", overwrite=True)


def case_105(tmp, capsys):
    from matplotlib.figure import Figure

    from kinkmap.plot import save_figure
    (Path(tmp) / "f.png").write_bytes(b"my figure")
    save_figure(Figure(), Path(tmp) / "f.png")


def case_106(tmp, capsys):
    sweep_to_file(GOOD, Path(tmp) / "m.nc")
    sweep_to_file(OTHER_GOOD, Path(tmp) / "m.nc")


def case_107(tmp, capsys):
    sweep_to_file(GOOD, Path(tmp) / "m.zarr")
    sweep_to_file(OTHER_GOOD, Path(tmp) / "m.zarr", fresh=True)


def case_108(tmp, capsys):
    from kinkmap.scene import load_scene, render_scene
    (Path(tmp) / "o").mkdir()
    (Path(tmp) / "o" / "phase_mine.png").write_bytes(b"mine")
    render_scene(load_scene(toml(tmp, SMALL_SCENE, "scene.toml")), Path(tmp) / "o")


def case_109(tmp, capsys):
    _cli_ok(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "m.nc")
    cli(tmp, "sweep", toml(tmp, B_TOML, "b.toml"), "-o", "m.nc", capsys=capsys)


def case_110(tmp, capsys):
    (Path(tmp) / "notes.png").write_text("mine")
    cli(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "new.nc", "--plot", "notes.png",
        capsys=capsys)


def case_111(tmp, capsys):
    _cli_ok(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "map.nc")
    cli(tmp, "boundary", "--D", "0.2:0.8:3", "-o", "map.nc", capsys=capsys)


def case_112(tmp, capsys):
    _cli_ok(tmp, "boundary", "--D", "0.2:0.8:3", "-o", "b.csv")
    cli(tmp, "boundary", "--D", "0.2:0.8:3", "-o", "b.csv", capsys=capsys)


def case_113(tmp, capsys):
    _cli_ok(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "a.nc")
    _cli_ok(tmp, "sweep", toml(tmp, B_TOML, "b.toml"), "-o", "b.nc")
    _cli_ok(tmp, "plot", "a.nc", "-o", "fig.png")
    cli(tmp, "plot", "b.nc", "-o", "fig.png", capsys=capsys)


def case_114(tmp, capsys):
    (Path(tmp) / "notes.png").write_text("mine")
    cli(tmp, "orbit", "--D", "0.8", "--sigma1", "1e-5", "--plot", "notes.png", capsys=capsys)


def case_115(tmp, capsys):
    _cli_ok(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "a.nc")
    _cli_ok(tmp, "sweep", toml(tmp, B_TOML, "b.toml"), "-o", "b.zarr")
    cli(tmp, "convert", "a.nc", "b.zarr", capsys=capsys)


def case_116(tmp, capsys):
    (Path(tmp) / "res").mkdir()
    (Path(tmp) / "res" / "mine.nc").write_text("mine")
    cli(tmp, "run", "--scene", toml(tmp, SMALL_SCENE, "scene.toml"), "--out", "res",
        capsys=capsys)


def case_117(tmp, capsys):
    (Path(tmp) / "res").write_text("x")
    cli(tmp, "run", "--out", "res", capsys=capsys)


def case_118(tmp, capsys):
    (Path(tmp) / "m.nc.partial").write_text("mine")
    cli(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "m.nc", "--force", capsys=capsys)


def case_119(tmp, capsys):
    (Path(tmp) / "m.zarr").write_text("x")
    cli(tmp, "sweep", toml(tmp, A_TOML, "a.toml"), "-o", "m.zarr", "--force", capsys=capsys)


def case_120(tmp, capsys):
    (Path(tmp) / "notes.txt").write_text("x")
    cli(tmp, "boundary", "--D", "0.5", "-o", "notes.txt/b.nc", capsys=capsys)


# --- errors (class 3) ---

def case_160(tmp, capsys):
    kinkmap.orbit("0.5", 0.1)


def case_161(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, c="0.01")


def case_162(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, J=True)


def case_163(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, c=10 ** 400)


def case_164(tmp, capsys):
    kinkmap.sweep(D=0.5, sigma=0.1)


def case_165(tmp, capsys):
    kinkmap.orbit(0.5, sigma=0.1)


def case_166(tmp, capsys):
    kinkmap.trajectory(0.5, 0.1, nu=3)


def case_167(tmp, capsys):
    kinkmap.boundary(0.5, sigma_range=(0.0, 1.0))


def case_168(tmp, capsys):
    kinkmap.force(0.5, sigma=0.1)


def case_169(tmp, capsys):
    kinkmap.SaltModel(gama_max=1e-6)


def case_170(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene(radiu="1 nm")


def case_171(tmp, capsys):
    kinkmap.orbit()


def case_172(tmp, capsys):
    kinkmap.trajectory(0.5, 0.1, num=5.0)


def case_173(tmp, capsys):
    kinkmap.trajectory(0.5, 0.1, num=10 ** 9)


def case_174(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, method=None)


def case_175(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, outputs=[1])


def case_176(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, chunks=True)


def case_177(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, chunks=10 ** 400)


def case_178(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], sigma1=0.1, progress=1)


def case_179(tmp, capsys):
    kinkmap.sweep(D=[0.2, 0.5], eta=0.1, salt="seawater")


def case_180(tmp, capsys):
    kinkmap.boundary(0.5, rtol="1e-10")


def case_181(tmp, capsys):
    kinkmap.boundary(0.5, sigma1_range=[[0.0, 1.0], [2.0]])


def case_182(tmp, capsys):
    kinkmap.force([0.5, "0.6"], 0.1)


def case_183(tmp, capsys):
    kinkmap.kink_limit(0)


def case_184(tmp, capsys):
    kinkmap.SaltModel(sigma0="0.072")


def case_185(tmp, capsys):
    kinkmap.SaltModel().sigma([0.001, None])


def case_186(tmp, capsys):
    kinkmap.SeawaterSalt(extrapolate=1)


def case_187(tmp, capsys):
    kinkmap.TableSalt(["0", "1"], [0.07, 0.08])


def case_188(tmp, capsys):
    kinkmap.SaltModel().sigma(1e308)


def case_189(tmp, capsys):
    kinkmap.orbit(0.5, eta=0.1, salt="seawater")


def case_190(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, method="ebm", variant=1)


def case_191(tmp, capsys):
    kinkmap.orbit(0.5, 0.1, rtol="1e-10")


def case_192(tmp, capsys):
    kinkmap.make_salt({"model": 3})


def case_193(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene(radius=True)


def case_194(tmp, capsys):
    kinkmap.boundary(0.5, physical={"radius": 1e-9})


def case_195(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", Path(tmp) / "o.nc", "--chunk-points", "1e18",
        capsys=capsys)


def case_196(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--J", "-1", capsys=capsys)


def case_197(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.5", "--r", "0", capsys=capsys)


def case_198(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--rtol", "1e308", capsys=capsys)


def case_199(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--method", "rk4", "--s-max", "inf",
        capsys=capsys)


def case_200(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--eta", "1e308", capsys=capsys)


def case_201(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.5:0.6:1000000000000", capsys=capsys)


def case_202(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.5", "--sigma1-range", "-1,1", capsys=capsys)


def case_203(tmp, capsys):
    from unittest import mock

    real = os.replace

    def replace(src, dst):                   # the rename onto -o meets a directory
        if ".tmp-" in os.fspath(src):
            raise IsADirectoryError(21, "Is a directory", os.fspath(src), None, os.fspath(dst))
        return real(src, dst)

    with mock.patch("os.replace", replace):
        cli(tmp, "boundary", "--D", "0.5", "-o", Path(tmp) / "b.csv", capsys=capsys)


def case_204(tmp, capsys):
    from unittest import mock

    from kinkmap.cli import info

    def execute(args, ui):
        raise MemoryError("Unable to allocate 7.28 TiB")

    with mock.patch.object(info, "execute", execute):
        cli(tmp, "info", Path(tmp) / "m.nc", capsys=capsys)


def case_205(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.1", "--method", "rk4", "--h=-1",
        capsys=capsys)


def case_206(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", Path(tmp) / "o.nc", "--chunk-points", "2.5",
        capsys=capsys)


def case_207(tmp, capsys):
    (Path(tmp) / "adir.toml").mkdir()
    cli(tmp, "run", "--scene", Path(tmp) / "adir.toml", "-o", Path(tmp) / "out",
        capsys=capsys)


def case_208(tmp, capsys):
    (Path(tmp) / "adir.csv").mkdir()
    cli(tmp, "orbit", "--D", "0.5", "--eta", "0.1", "--salt", "model=table", "--salt",
        f"file={Path(tmp) / 'adir.csv'}", capsys=capsys)


def case_209(tmp, capsys):
    kinkmap.TableSalt.from_csv(3)


def case_210(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, "D = [0.2, 0.5]\nsigma1 = 0.1\n"), "-o",
        Path(tmp) / "m.zarr", "--scheduler", "local:1000000", capsys=capsys)


def _stop_after_first_chunk(done, total, message):
    if message.startswith("computed chunk"):
        raise KeyboardInterrupt


# --- plots (class 4) ---

def _cube(**kw):
    """A small 3-D map over (c, sigma1, D), c in [0, 0.05]."""
    return kinkmap.sweep(**{"D": [0.2, 0.5, 0.8], "sigma1": [1e-3, 1e-2],
                            "c": [0.0, 0.01, 0.05], "outputs": ["regime", "omega"], **kw})


def _cube_file(tmp, name="cube.nc"):
    return a_map(tmp, name, D=[0.2, 0.5, 0.8], sigma1=[1e-3, 1e-2], c=[0.0, 0.01, 0.05],
                 outputs=["regime"])


def case_220(tmp, capsys):
    from kinkmap import plot
    plot.select_2d(_cube(), sel={"c": 5})


def case_221(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--sel", "c=5", capsys=capsys)


def case_222(tmp, capsys):
    from kinkmap import plot
    plot.phase_diagram(_cube(), sel={"c": float("nan")})


def case_223(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--sel", "c=0.01", "--sel", "c=0.05", capsys=capsys)


def case_224(tmp, capsys):
    from kinkmap import plot
    plot.select_2d(_cube(), x="D", sel={"D": 0.5})


def case_225(tmp, capsys):
    from kinkmap import plot
    ds = kinkmap.sweep(D=[0.2, 0.8], sigma1=[1e-3, 1e-2], c=[0.0, 0.01], J=[0.0, 0.1],
                       outputs=["regime"])
    plot.phase_diagram(ds, sel={"J": 0.0})


def case_226(tmp, capsys):
    from kinkmap import plot
    ds = _cube().isel(c=0)
    ds["omega"] = -abs(ds.omega) - 1.0
    plot.map_plot(ds, "omega", log=True)


def case_227(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--facet", "cc", capsys=capsys)


def case_228(tmp, capsys):
    p = a_map(tmp, "many.nc", D=[0.2, 0.6], sigma1=[0.01, 0.1], c=np.linspace(0, 0.05, 17),
              outputs=["regime"])
    cli(tmp, "plot", p, "--facet", "c", capsys=capsys)


def case_229(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--facet", "c", "--sel", "c=0.01", capsys=capsys)


def case_230(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--facet", "c", "--x", "c", capsys=capsys)


def case_231(tmp, capsys):
    from matplotlib.figure import Figure
    from kinkmap import plot
    plot.phase_diagram(_cube(), facet="c", ax=Figure().add_subplot())


def case_232(tmp, capsys):
    p = Path(tmp) / "b.nc"
    kinkmap.boundary([0.2, 0.5, 0.8], c=0.01).to_netcdf(p, engine="netcdf4")
    cli(tmp, "plot", p, "--facet", "c", capsys=capsys)


def case_233(tmp, capsys):
    from kinkmap import plot
    plot.orbit_samples(0.0, 13.4)


def case_234(tmp, capsys):
    from kinkmap import plot
    plot.orbit_samples(100.0, [13.4, -1.0])


def case_235(tmp, capsys):
    from kinkmap import plot
    plot.facet_figure(_cube(), facet="c", max_panels=0)


def case_236(tmp, capsys):
    from kinkmap import plot
    plot.select_2d(_cube(), sel=[("c", 0.0)])


def case_237(tmp, capsys):
    from kinkmap import plot
    plot.phase_diagram(_cube(), sel={"c": 0.0}, boundary="boundary.nc")


# --- budget (class 2) ---
# Big work that cannot fit, refused before anything is computed or written. The grids
# are far beyond any machine's memory or disk (1e10 points and more), so that the
# verdict is every machine's; the numbers of a refusal are tested in tests/test_budget.py.

_HUGE_AXIS = 10 ** 12


def case_130(tmp, capsys):
    kinkmap.sweep(D=np.linspace(0.01, 0.99, 10 ** 5), sigma1=np.geomspace(1e-5, 1, 10 ** 5))


def case_131(tmp, capsys):
    kinkmap.sweep(D=np.linspace(0.01, 0.99, 10 ** 5), sigma1=np.geomspace(1e-5, 1, 10 ** 5),
                  chunks=10)


def case_132(tmp, capsys):
    n = 316_228
    sweep_to_file(dict(D=np.linspace(0.01, 0.99, n), sigma1=np.geomspace(1e-5, 1, n)),
                  Path(tmp) / "map.nc", chunk_points=10 ** 7)


def case_133(tmp, capsys):
    kinkmap.boundary(np.linspace(0.05, 0.95, 10 ** 5), c=np.linspace(0, 0.01, 10 ** 5))


def case_134(tmp, capsys):
    _sweep_toml(tmp, capsys, f"D = {{ start = 0.01, stop = 0.99, num = {_HUGE_AXIS} }}\n"
                             "sigma1 = 0.3\n")


def case_135(tmp, capsys):
    _sweep_toml(tmp, capsys, f"D = 0.5\nsigma1 = {{ start = 1e-5, stop = 1.0, num = "
                             f"{_HUGE_AXIS}, spacing = \"log\" }}\n")


def case_136(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = 0.5\n[physical]\ntension = { start = 0.02, stop = 0.07, "
                             f"num = {_HUGE_AXIS} }}\n")


def case_137(tmp, capsys):
    scene = toml(tmp, "[maps.big]\nD = { start = 0.01, stop = 0.99, num = 100000 }\n"
                      "sigma1 = { start = 1e-5, stop = 1.0, num = 100000 }\n", "scene.toml")
    cli(tmp, "run", "--scene", scene, "--out", Path(tmp) / "out", capsys=capsys)


def case_138(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.05:0.95:100000", "--over", "c=0:0.01:100000", "-o",
        Path(tmp) / "b.nc", capsys=capsys)


def case_139(tmp, capsys):
    cli(tmp, "boundary", "--D", f"0.05:0.95:{_HUGE_AXIS}", capsys=capsys)


def case_140(tmp, capsys):
    cfg = toml(tmp, "D = { start = 0.01, stop = 0.99, num = 100000 }\n"
                    "sigma1 = { start = 1e-5, stop = 1.0, num = 100000 }\n")
    cli(tmp, "sweep", cfg, "-o", Path(tmp) / "m.nc", "--chunk-points", 10 ** 10,
        capsys=capsys)


def case_141(tmp, capsys):
    cfg = toml(tmp, f"D = {{ start = 0.01, stop = 0.99, num = {_HUGE_AXIS} }}\nsigma1 = 0.3\n")
    cli(tmp, "sweep", cfg, "-o", Path(tmp) / "m.nc", "--dry-run", capsys=capsys)


def case_142(tmp, capsys):
    cfg = Path(tmp) / "sparse.toml"
    with open(cfg, "wb") as fh:                      # 2 TiB, no block of it on the disk
        fh.write(b"D = 0.5\nsigma1 = 0.1\n")
        fh.truncate(1 << 41)
    cli(tmp, "sweep", cfg, capsys=capsys)


def case_143(tmp, capsys):
    from kinkmap.budget import RangeAxis
    kinkmap.sweep(D=RangeAxis(0.01, 0.99, _HUGE_AXIS), sigma1=0.3)


def case_144(tmp, capsys):
    cfg = toml(tmp, f"D = {{ start = 0.01, stop = 0.99, num = {_HUGE_AXIS} }}\nsigma1 = 0.3\n")
    cli(tmp, "sweep", cfg, "-o", Path(tmp) / "m.zarr", "--scheduler", "local:2",
        capsys=capsys)


# -- issue 18: unit slips, salt tables, estimates, figures, outputs, map files ----------------

def _csv(tmp, text, binary=False):
    p = Path(tmp) / "t.csv"
    p.write_bytes(text) if binary else p.write_text(text)
    return p


def _orbit_with_table(tmp, path, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--eta", "0.1", "--salt", "model=table", "--salt",
        f"file={path}", capsys=capsys)


def case_238(tmp, capsys):
    kinkmap.SaltModel(sigma0=72)


def case_239(tmp, capsys):
    kinkmap.TableSalt([0.0, 0.5], [72.0, 72.8])


def case_240(tmp, capsys):
    kinkmap.TableSalt([0.0, 500.0], [0.072, 0.0728])


def case_241(tmp, capsys):
    kinkmap.SaltModel.fit([0.0, 0.1, 0.5, 1.0], [72.0, 71.0, 69.0, 67.0])


def case_242(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, b"eta,sigma\n0,0.072\n\xff,0.073\n", binary=True), capsys)


def case_243(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "eta,sigma,err\n0,0.072,1\n0.5,0.0728,2\n"), capsys)


def case_244(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "eta,sigma\n0,0.072\n0.5,0.0728,2\n"), capsys)


def case_245(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "eta,sigma\n0,72\n0.5,72.8\n"), capsys)


def case_246(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "eta,sigma\n"), capsys)


def case_247(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "0,0.072\n0.5,0.0728\n"), capsys)


def case_248(tmp, capsys):
    _orbit_with_table(tmp, _csv(tmp, "eta,sigma\n0,nan\n0.5,0.0728\n"), capsys)


def case_249(tmp, capsys):
    kinkmap.SeawaterSalt(temperature=273.15)


def case_250(tmp, capsys):
    from kinkmap.budget import RangeAxis
    kinkmap.sweep(D=RangeAxis(0.01, 0.99, 65536), sigma1=RangeAxis(1e-5, 1.0, 65536, "log"),
                  c=RangeAxis(0.0, 0.02, 65536), J=RangeAxis(0.0, 0.1, 65536))


def case_251(tmp, capsys):
    cfg = toml(tmp, 'D = { start = 0.01, stop = 0.99, num = 274177 }\n'
                    'sigma1 = { start = 1e-5, stop = 1.0, num = 67280421310721, '
                    'spacing = "log" }\n')
    cli(tmp, "sweep", cfg, "--dry-run", capsys=capsys)


def case_252(tmp, capsys):
    cli(tmp, "boundary", "--D", "0.05:0.95:65536", "--over", "c=0:0.02:65536", "--over",
        "J=0:0.1:65536", "--over", "r=0.5:1:65536", "-o", Path(tmp) / "b.nc", "--dry-run",
        capsys=capsys)


def case_253(tmp, capsys):
    p = a_map(tmp, "many.nc", D=[0.2, 0.6], sigma1=[0.01, 0.1], c=np.linspace(0, 0.05, 16),
              outputs=["regime"])
    cli(tmp, "plot", p, "--facet", "c", "--dpi", "1200", "-o", Path(tmp) / "f.png",
        capsys=capsys)


def case_254(tmp, capsys):
    from kinkmap import budget
    budget.estimate_figure((600, 1), 150).check()


def case_255(tmp, capsys):
    from kinkmap.seed import seed_figure1_data
    seed_figure1_data(num=10**12)


def case_256(tmp, capsys):
    from kinkmap.seed import seed_figure2_data
    seed_figure2_data(num=2.5)


def case_257(tmp, capsys):
    scene = toml(tmp, 'title = "big"\n[common]\nc = 0.01\n[figure1]\nnum = 1000000000000\n',
                 name="scene.toml")
    cli(tmp, "reproduce", "--scene", scene, "--out", Path(tmp) / "out", capsys=capsys)


def case_258(tmp, capsys):
    from kinkmap import plot
    plot.map_plot(_cube().isel(c=0, D=[0, 0, 1]), "omega")


def case_259(tmp, capsys):
    from kinkmap import plot
    ds = _cube().isel(c=0)
    plot.phase_diagram(ds.assign_coords(D=[np.nan, 0.5, 0.8]))


def case_260(tmp, capsys):
    fifo = Path(tmp) / "map.nc"
    os.mkfifo(fifo)
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", fifo, "--force", capsys=capsys)


def case_261(tmp, capsys):
    out = Path(tmp) / "m.nc"
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", out, "--plot", out, capsys=capsys)


def case_262(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, GOOD_TOML), "-o", Path(tmp) / "m.nc", "--plot",
        Path(tmp) / "m.pnx", capsys=capsys)


def case_263(tmp, capsys):
    cli(tmp, "boundary", "--c", "0.02", "--over", "c=0,0.01", "-o", Path(tmp) / "b.nc",
        capsys=capsys)


def case_264(tmp, capsys):
    cli(tmp, "boundary", "--over", "c=0,0.01", "--over", "c=1,2", "-o", Path(tmp) / "b.nc",
        capsys=capsys)


def _edited_map(tmp, edit):
    ds = kinkmap.open_map(a_map(tmp, "good.nc"))
    p = Path(tmp) / "edited.nc"
    edit(ds).to_netcdf(p)
    return kinkmap.open_map(p)


def case_265(tmp, capsys):
    _edited_map(tmp, lambda ds: ds.assign_coords(D=np.r_[np.nan, ds.D.values[1:]]))


def case_266(tmp, capsys):
    _edited_map(tmp, lambda ds: ds.assign_coords(D=ds.D.values[[1, 0, *range(2, ds.D.size)]]))


def case_267(tmp, capsys):
    _edited_map(tmp, lambda ds: ds.isel(D=slice(0, 0)))


def case_268(tmp, capsys):
    _edited_map(tmp, lambda ds: ds.assign_attrs(methods="rk5"))


def case_269(tmp, capsys):
    out = Path(tmp) / "map.nc"
    checkpoint_dir(out).mkdir()
    (checkpoint_dir(out) / "notes.txt").write_text("mine")
    sweep_to_file(dict(GOOD), out, fresh=True, overwrite=True)


def case_270(tmp, capsys):
    import zarr
    out = Path(tmp) / "map.nc"
    store = checkpoint_dir(out) / "store.zarr"
    store.parent.mkdir()
    zarr.open_group(str(store), mode="w").attrs["owner"] = "me"
    sweep_to_file(dict(GOOD), out, fresh=True)


def case_271(tmp, capsys):
    p = a_map(tmp)
    fig = Path(tmp) / "fig.jpg"
    try:
        cli(tmp, "plot", p, "-o", fig, capsys=capsys)
    except CLIResult as first:
        assert first.status == 0, str(first)
    cli(tmp, "plot", p, "-o", fig, capsys=capsys)


def case_272(tmp, capsys):
    cli(tmp, "swep", "x.toml", capsys=capsys)


def case_273(tmp, capsys):
    cli(tmp, "boundary", "--along", "sigm", capsys=capsys)


def case_274(tmp, capsys):
    cli(tmp, "info", a_map(tmp), "--force", capsys=capsys)


def case_275(tmp, capsys):
    sweep_to_file(dict(GOOD), Path(tmp) / "m.zarr", scheduler="local:1", worker_timeout=0)


def case_276(tmp, capsys):
    kinkmap.orbit(0.5, 0.01, J=1e-120)


def case_277(tmp, capsys):
    kinkmap.orbit(0.5, 0.01, J=5e-50, r=0.5)


def case_278(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.01", "--J", "1e-200", capsys=capsys)


def case_279(tmp, capsys):
    cli(tmp, "sweep", toml(tmp, "D = [0.3, 0.5]\nsigma1 = 0.01\nJ = 1e-120\n"), "-o",
        Path(tmp) / "m.nc", capsys=capsys)


def case_280(tmp, capsys):
    kinkmap.orbit(0.5, 0.01, method=["rk4", "rk4"])


def case_281(tmp, capsys):
    cli(tmp, "orbit", "--D", "0.5", "--sigma1", "0.01", "--method", "rk4,rk4", capsys=capsys)


def case_282(tmp, capsys):
    kinkmap.trajectory(0.8, 1e-5, c=0.01, method="rk4", h=0.05, s=[0.0, 1e9])


def case_283(tmp, capsys):
    from kinkmap.units import PhysicalScene
    PhysicalScene(radius="1 mN/m")


def case_284(tmp, capsys):
    _sweep_toml(tmp, capsys, "D = [0.2, 0.5]\n[physical]\nconcentration = [1, 10]\n"
                             "concentration_unit = \"mmol/LL\"\n[salt]\nmodel = \"seawater\"\n")



def case_285(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--figsize", "0.1,3", capsys=capsys)


def case_286(tmp, capsys):
    cli(tmp, "plot", _cube_file(tmp), "--style", "ggplt", capsys=capsys)


CASES = {int(name.split("_")[1]): fn for name, fn in globals().items()
         if re.fullmatch(r"case_\d+", name)}


# -- the table -------------------------------------------------------------------------------

ROW = re.compile(r"^\|\s*(\d+)\s*\|(.*)\|\s*$")
ERROR = re.compile(r"`?([A-Za-z]+|exit 2)`?\s*:\s*\"(.+)\"")


def table_rows():
    rows = {}
    for line in DOC.read_text().splitlines():
        m = ROW.match(line)
        if not m:
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", m.group(2))]
        assert len(cells) == 4, f"row {m.group(1)}: expected kind | input | where | error"
        em = ERROR.search(cells[3])
        assert em, f"row {m.group(1)}: error column must read Type: \"excerpt\""
        rows[int(m.group(1))] = dict(kind=cells[0], input=cells[1], where=cells[2],
                                     type=em.group(1), excerpt=em.group(2).replace("\\|", "|"))
    return rows


def test_table_and_cases_are_one_list():
    rows = table_rows()
    assert sorted(rows) == sorted(CASES), (sorted(set(rows) ^ set(CASES)))
    assert len(rows) >= 24
    kinds = {r["kind"] for r in rows.values()}
    assert {"API", "TOML", "CLI", "file"} <= kinds
    # the counts stated in the introduction are the table's
    m = re.search(r"(\d+) bad inputs: (\d+) API arguments, (\d+) TOML configs, (\d+) CLI "
                  r"flags and invocations, (\d+) files", " ".join(DOC.read_text().split()))
    assert m, "the introduction must state the counts"
    by_kind = [sum(r["kind"] == k for r in rows.values()) for k in ("API", "TOML", "CLI", "file")]
    assert [int(g) for g in m.groups()] == [len(rows)] + by_kind


def _unescape(text):
    return text.replace("\\`", "`")


@pytest.mark.parametrize("n", sorted(CASES))
def test_row(n, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    row = table_rows()[n]
    with pytest.raises(Exception) as info:
        CASES[n](tmp_path, capsys)
    exc = info.value
    excerpt = _unescape(row["excerpt"])
    if row["type"] == "exit 2":
        assert isinstance(exc, CLIResult), f"row {n}: expected the CLI, got {exc!r}"
        assert exc.status == 2, (exc.status, str(exc))
        assert "Traceback" not in str(exc)
        assert str(exc).startswith("kinkmap: error:"), str(exc)
    else:
        assert type(exc).__name__ == row["type"], f"row {n}: {type(exc).__name__}: {exc}"
    assert excerpt in " ".join(str(exc).split()), f"row {n}: {excerpt!r} not in {str(exc)!r}"


def test_checkpoint_errors_are_value_errors():
    assert issubclass(CheckpointError, ValueError)


if __name__ == "__main__":                   # print what every case gets now
    import tempfile

    class _Cap:
        def readouterr(self):
            return None

    for n, fn in sorted(CASES.items()):
        with tempfile.TemporaryDirectory() as tmp:
            os.chdir(tmp)
            try:
                fn(tmp, None)
                print(n, "NO ERROR")
            except CLIResult as exc:
                print(n, f"exit {exc.status}:", " ".join(str(exc).split())[:300])
            except BaseException as exc:        # noqa: BLE001
                print(n, f"{type(exc).__name__}:", " ".join(str(exc).split())[:300])
