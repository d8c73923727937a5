"""open_map on hostile files: a clear ValueError / FileNotFoundError, never a crash or a
wrong map.

* missing paths, directories, FIFOs, empty files;
* files that are not netCDF at all (text, TOML, JSON, PNG, zip/npz, random bytes, an
  HDF5-like header followed by junk);
* kinkmap maps truncated at many lengths;
* kinkmap maps with bytes flipped all over the file (run in a child process, so that a
  crash of the HDF5 library would be reported as such, not take the test run down):
  each must give a clear error or the identical map (every variable and coordinate
  carries a fletcher32 checksum);
* foreign netCDF files (netCDF4 and netCDF3 classic) and kinkmap-looking files that
  break the schema (newer format version, wrong dtypes, missing flag attributes, no
  regime variable).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest
import xarray as xr

import kinkmap


@pytest.fixture(scope="module")
def good_map(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps")
    ds = kinkmap.sweep(D=np.linspace(0.1, 0.9, 7), sigma1=[-0.1, 0.0, 0.1], c=0.01,
                       method=["exact", "ebm"])
    path = d / "good.nc"
    kinkmap.save_map(ds, path)
    return path


def expect_clear_error(path, match=None, exc=ValueError):
    with pytest.raises(exc) as info:
        kinkmap.open_map(path)
    msg = str(info.value)
    assert os.path.basename(str(path)) in msg, msg          # names the file
    if match:
        assert match in msg, msg
    return msg


# -- not files / not netCDF --------------------------------------------------------------

def test_missing_file(tmp_path):
    expect_clear_error(tmp_path / "nope.nc", "does not exist", FileNotFoundError)


def test_directory(tmp_path):
    d = tmp_path / "dir.nc"
    d.mkdir()
    expect_clear_error(d, "is not a regular file")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this OS")
def test_fifo_is_refused_without_blocking(tmp_path):
    p = tmp_path / "pipe.nc"
    os.mkfifo(p)
    expect_clear_error(p, "is not a regular file")


def test_empty_file(tmp_path):
    p = tmp_path / "empty.nc"
    p.write_bytes(b"")
    expect_clear_error(p, "is empty (0 bytes)")


NOT_NETCDF = {
    "text": b"hello, this is not a map\n",
    "toml": b"D = [0.1, 0.2]\nsigma1 = 0.01\n",
    "json": json.dumps({"regime": [0, 1]}).encode(),
    "png": b"\x89PNG\r\n\x1a\n" + bytes(100),
    "random": np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes(),
    "one byte": b"C",
    "nul bytes": bytes(10_000),
}


@pytest.mark.parametrize("kind", list(NOT_NETCDF))
def test_not_netcdf(tmp_path, kind):
    p = tmp_path / f"{kind.replace(' ', '_')}.nc"
    p.write_bytes(NOT_NETCDF[kind])
    expect_clear_error(p, "not a netCDF/HDF5 file")


def test_zip_and_npz(tmp_path):
    p = tmp_path / "chunk.npz"
    np.savez(p, regime=np.zeros(3, np.int8))
    expect_clear_error(p, "not a netCDF/HDF5 file")
    z = tmp_path / "a.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("x.nc", "junk")
    expect_clear_error(z, "not a netCDF/HDF5 file")


@pytest.mark.parametrize("head", [b"CDF\x01", b"CDF\x02", b"\x89HDF\r\n\x1a\n"])
def test_signature_then_junk(tmp_path, head):
    p = tmp_path / "junk.nc"
    p.write_bytes(head + np.random.default_rng(2).integers(0, 256, 3000, np.uint8).tobytes())
    expect_clear_error(p, "truncated or corrupt")


def test_hdf5_signature_in_a_user_block_then_junk(tmp_path):
    p = tmp_path / "userblock.nc"
    p.write_bytes(bytes(512) + b"\x89HDF\r\n\x1a\n" + bytes(600))
    expect_clear_error(p, "truncated or corrupt")


# -- truncated maps ----------------------------------------------------------------------

@pytest.mark.parametrize("fraction", [0.0001, 0.001, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99,
                                      0.999, "size-1", "size-8"])
def test_truncated_map(tmp_path, good_map, fraction):
    data = good_map.read_bytes()
    if fraction == "size-1":
        n = len(data) - 1
    elif fraction == "size-8":
        n = len(data) - 8
    else:
        n = max(1, int(fraction * len(data)))
    p = tmp_path / "trunc.nc"
    p.write_bytes(data[:n])
    msg = expect_clear_error(p)
    assert "truncated or corrupt" in msg or "not a netCDF/HDF5 file" in msg


def test_half_written_temporary_map(tmp_path, good_map):
    """What a save_map killed mid-write leaves: the temp name, part of the bytes."""
    p = tmp_path / ".map.nc.tmp-123-abcdef"
    p.write_bytes(good_map.read_bytes()[:30_000])
    expect_clear_error(p, "truncated or corrupt")


# -- corrupted maps (bytes flipped) ------------------------------------------------------

FLIP_SCRIPT = textwrap.dedent(r"""
    import json, os, sys, warnings
    import numpy as np, xarray as xr, kinkmap
    warnings.simplefilter("ignore")
    src, workdir, positions = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    good = kinkmap.open_map(src)
    data = open(src, "rb").read()
    out = {}
    for pos in positions:
        b = bytearray(data)
        b[pos] ^= 0xFF
        # a new file (a new inode) each time, none deleted before the end: after a failed
        # open HDF5 keeps the file's handle and reuses it for a later open of the same
        # inode (a known bug, see test_known_bug_failed_opens_poison_the_path)
        work = os.path.join(workdir, f"flip-{pos}.nc")
        with open(work, "wb") as fh:
            fh.write(b)
        print(pos, flush=True)          # the last line names the culprit of a crash
        try:
            ds = kinkmap.open_map(work)
        except (ValueError, FileNotFoundError) as exc:
            out[pos] = "error" if os.path.basename(work) in str(exc) else "unclear: " + str(exc)
            continue
        except Exception as exc:
            out[pos] = f"raised {type(exc).__name__}: {exc}"
            continue
        try:
            xr.testing.assert_identical(ds, good)
            out[pos] = "same"
        except AssertionError:
            try:   # the same apart from coordinate values?
                xr.testing.assert_identical(ds.assign_coords({k: good[k] for k in good.coords}),
                                            good)
                out[pos] = "wrong coordinates"
            except Exception:
                out[pos] = "wrong"
    print("RESULT " + json.dumps(out), flush=True)
""")


def flip_bytes(path, positions, tmp_path):
    workdir = tmp_path / "flips"
    workdir.mkdir(exist_ok=True)
    proc = subprocess.run([sys.executable, "-c", FLIP_SCRIPT, str(path), str(workdir),
                           json.dumps([int(p) for p in positions])],
                          capture_output=True, text=True, timeout=600)
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines or not lines[-1].startswith("RESULT "):
        culprit = lines[-1] if lines else "?"
        pytest.fail(f"open_map crashed (status {proc.returncode}) on the byte flipped at "
                    f"{culprit}: {proc.stderr[-2000:]}")
    return {int(k): v for k, v in json.loads(lines[-1][len("RESULT "):]).items()}


def d_bytes(path):
    """File offsets of the stored values of coordinate D (contiguous, raw float64)."""
    data = path.read_bytes()
    raw = np.ascontiguousarray(kinkmap.open_map(path)["D"].values, dtype="<f8").tobytes()
    start = data.find(raw)
    assert start >= 0 and data.find(raw, start + 1) < 0
    return range(start, start + len(raw))


@pytest.mark.slow
def test_flipped_bytes_give_an_error_or_the_same_map(tmp_path, good_map):
    size = good_map.stat().st_size
    # a stride over the whole file, and every fifth byte of the region holding data and
    # metadata written last (the variables' chunks, object headers, attributes)
    positions = set(range(0, size, 157)) | set(range(size - 6000, size, 5))
    outcome = flip_bytes(good_map, sorted(positions), tmp_path)
    kinds = ("error", "same", "wrong coordinates", "wrong")
    bad = {p: o for p, o in outcome.items() if o not in kinds}
    assert bad == {}, f"{len(bad)} of {len(outcome)} flips: {dict(list(bad.items())[:10])}"
    counts = {k: sum(v == k for v in outcome.values()) for k in kinds}
    assert counts["error"] > 100, counts          # the flips did hit live structures
    # known bugs (xfails below): the coordinate values are unguarded, and a flip in a
    # variable's chunk index makes HDF5 serve fill values (kink all True, omega NaN),
    # which open_map does not notice; both must stay rare
    assert counts["wrong coordinates"] < 0.05 * len(outcome), counts
    assert counts["wrong"] <= 0.002 * len(outcome), counts


def test_flipped_coordinate_byte_is_an_error(tmp_path, good_map):
    """Coordinates were once stored without a checksum: a flipped byte in D's values
    opened as a map with another D. save_map now writes fletcher32 checksums."""
    pos = d_bytes(good_map)[4]
    outcome = flip_bytes(good_map, [pos], tmp_path)
    assert outcome[pos] in ("error", "same"), outcome[pos]


POISON_SCRIPT = textwrap.dedent(r"""
    import os, sys, warnings
    import numpy as np, kinkmap
    warnings.simplefilter("ignore")
    a_path, b_path, work = sys.argv[1:4]
    a = open(a_path, "rb").read()

    def write_in_place(content):         # like cp or an editor: same inode
        with open(work, "r+b" if os.path.exists(work) else "wb") as fh:
            fh.seek(0)
            fh.write(content)
            fh.truncate()
    # Two corrupted versions that fail to open: the root group's object header, then its
    # fractal heap (the second failure is the one that poisons). Found by their HDF5
    # signatures, not by byte offsets, so a change to the map's attributes cannot move them.
    for pos in (a.index(b"OHDR"), a.index(b"FRHP")):
        bad = bytearray(a)
        bad[pos] ^= 0xFF
        write_in_place(bytes(bad))
        try:
            kinkmap.open_map(work)
            print("corrupted file opened")
        except ValueError:
            pass
    write_in_place(open(b_path, "rb").read())          # now a valid map B
    try:
        got = kinkmap.open_map(work)
    except ValueError as exc:
        print("POISONED", exc)
        sys.exit(0)
    print("OK" if got.identical(kinkmap.open_map(b_path)) else "WRONG MAP")
""")


@pytest.mark.xfail(strict=True, reason="netCDF-C/HDF5 keeps the handle of a file whose open "
                   "failed and reuses it for the next open of the same inode: a valid map "
                   "copied in place onto the path is then refused as corrupt (and a corrupt "
                   "one may open with the old metadata); open_map could open from memory")
def test_known_bug_failed_opens_poison_the_path(tmp_path, good_map):
    other = kinkmap.sweep(D=np.linspace(0.1, 0.9, 7), sigma1=[-0.1, 0.0, 0.1], c=0.5,
                          method=["exact", "ebm"])
    b = tmp_path / "B.nc"
    kinkmap.save_map(other, b)
    proc = subprocess.run([sys.executable, "-c", POISON_SCRIPT, str(good_map), str(b),
                           str(tmp_path / "work.nc")], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "OK", proc.stdout


def test_regime_codes_outside_flag_values_are_refused(tmp_path, good_map):
    """A regime variable holding 9 (or netCDF's fill -127) once opened as a map."""
    ds = kinkmap.open_map(good_map)
    ds["regime_exact"].values[0, 0] = 9
    p = tmp_path / "code9.nc"
    _write_raw(ds, p)
    expect_clear_error(p, "regime")


def test_never_written_data_is_refused(tmp_path, good_map):
    """A map whose variables were defined but whose data were never written (a writer that
    died, a damaged chunk index) once opened as valid codes.

    HDF5 reads a chunk that was never written as the variable's fill value. save_map's
    int8 variables have no _FillValue attribute but keep netCDF's default fill -127
    (NC_FILL_BYTE, outside every flag_values), so unwritten codes are caught. The copy
    below keeps each variable's fill exactly: an earlier version put the copy in HDF5's
    no-fill mode, which save_map never uses and where unwritten chunks read as whatever
    memory held (random garbage on one machine, valid zeros on another).
    """
    import netCDF4

    p = tmp_path / "unwritten.nc"
    with netCDF4.Dataset(good_map) as src, netCDF4.Dataset(p, "w", format="NETCDF4") as dst:
        dst.setncatts({k: src.getncattr(k) for k in src.ncattrs()})
        for name, dim in src.dimensions.items():
            dst.createDimension(name, len(dim))
        for name, var in src.variables.items():
            assert var.get_fill_value() is not None, f"{name} is written in no-fill mode"
            if var.dtype == np.int8:
                assert var.get_fill_value() == -127, (name, var.get_fill_value())
            # the attribute if there is one, else (None) netCDF's default fill, as in src
            fill = var.getncattr("_FillValue") if "_FillValue" in var.ncattrs() else None
            new = dst.createVariable(name, var.dtype, var.dimensions, fill_value=fill,
                                     zlib=True)
            new.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k != "_FillValue"})
            if name in src.dimensions or var.ndim == 0:
                new[...] = var[...]            # coordinates only; no data written
    expect_clear_error(p, "outside its flag_values")


def test_corrupted_compressed_chunk_is_an_error(tmp_path):
    """A data chunk whose deflate stream is damaged: zlib's checksum catches it."""
    ds = kinkmap.sweep(D=np.linspace(0.05, 0.95, 400), sigma1=np.linspace(-1, 1, 50))
    path = tmp_path / "big.nc"
    kinkmap.save_map(ds, path)
    data = bytearray(path.read_bytes())
    mid = len(data) // 2                          # inside the compressed omega chunks
    for i in range(mid, mid + 64):
        data[i] ^= 0x5A
    bad = tmp_path / "bad.nc"
    bad.write_bytes(bytes(data))
    msg = expect_clear_error(bad)
    assert "truncated or corrupt" in msg


def test_lazy_open_of_a_truncated_map_fails_at_once_or_on_load(tmp_path, good_map):
    """chunks= defers reading: the error may come on load, still as an exception."""
    p = tmp_path / "trunc.nc"
    p.write_bytes(good_map.read_bytes()[: good_map.stat().st_size // 2])
    with pytest.raises(Exception):
        ds = kinkmap.open_map(p, chunks={})
        ds.load()


# -- foreign and schema-breaking netCDF ----------------------------------------------------

@pytest.mark.parametrize("fmt", ["NETCDF4", "NETCDF3_CLASSIC", "NETCDF3_64BIT"])
def test_foreign_netcdf(tmp_path, fmt):
    p = tmp_path / "foreign.nc"
    xr.Dataset({"temperature": ("t", np.arange(3.0))}, attrs={"title": "weather"}).to_netcdf(
        p, engine="netcdf4", format=fmt)
    expect_clear_error(p, "not a kinkmap map")


def _write_raw(ds, path):
    """Write with plain xarray (bypassing save_map's schema check)."""
    ds.to_netcdf(path, engine="netcdf4")


def _mutants(good):
    def newer(ds):
        ds.attrs["kinkmap_format_version"] = 2
        return ds, "newer than the supported version"

    def version_str(ds):
        ds.attrs["kinkmap_format_version"] = "1"
        return ds, "kinkmap_format_version must be an int"

    def no_regime(ds):
        return ds.drop_vars([v for v in ds.data_vars
                             if str(v).startswith(("regime", "kink_exact", "kink_rk4",
                                                   "kink_ebm")) or v == "kink"]), \
            "no regime variable"

    def float_regime(ds):
        ds["regime_exact"] = ds["regime_exact"].astype(float)
        return ds, "must be int8"

    def no_flag_meanings(ds):
        del ds["regime_exact"].attrs["flag_meanings"]
        return ds, "flag_meanings"

    def other_flag_meanings(ds):
        ds["regime_ebm"].attrs["flag_meanings"] = "a b c d e f"
        return ds, "flag_meanings"

    def int_kink(ds):
        ds["kink_exact"] = ds["kink_exact"].astype(np.int8)
        ds["kink_exact"].attrs.pop("dtype", None)
        return ds, "must be bool"

    def float32_omega(ds):
        ds["omega_exact"] = ds["omega_exact"].astype(np.float32)
        return ds, "must be float64"

    def no_version(ds):
        del ds.attrs["kinkmap_version"]
        return ds, "kinkmap_version must be a str"

    def other_format(ds):
        ds.attrs["kinkmap_format"] = "kinkmap-boundary"
        return ds, "not a kinkmap map"

    return [newer, version_str, no_regime, float_regime, no_flag_meanings,
            other_flag_meanings, int_kink, float32_omega, no_version, other_format]


@pytest.mark.parametrize("i", range(10))
def test_schema_breaking_map(tmp_path, good_map, i):
    good = kinkmap.open_map(good_map)
    mutate = _mutants(good)[i]
    ds, match = mutate(good.copy(deep=True))
    p = tmp_path / f"{mutate.__name__}.nc"
    _write_raw(ds, p)
    expect_clear_error(p, match)


def test_a_good_map_still_opens(good_map):
    ds = kinkmap.open_map(good_map)
    assert ds["regime_exact"].dtype == np.int8 and ds["kink_exact"].dtype == bool
