"""Zarr stores as kinkmap maps (kinkmap.io) and ``kinkmap convert``.

What is checked: a map saved to ``.zarr`` opens identical to the Dataset written and to
the netCDF map of it, every variable bitwise (the netCDF map is the reference: its
format and checks are older and tested in test_io); dask-backed maps stream into a
store; the store refuses to open when it is partial (no complete mark), lacks a chunk,
has a byte flipped in a chunk (crc32c), a hand-edited schema or is not a kinkmap store;
save_map never deletes a directory that is not a zarr store; ``kinkmap convert`` goes
either way bit for bit.
"""

import json
import os

import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap import io
from kinkmap.cli import main
from kinkmap.io import open_map, save_map

from test_io import make_map, temp_files


def assert_bitwise(a, b):
    xr.testing.assert_identical(a, b)
    for name in b.variables:
        x, y = np.asarray(a[name].values), np.asarray(b[name].values)
        assert x.dtype == y.dtype, name
        assert x.tobytes() == y.tobytes(), f"{name} differs bitwise"


def sweep_map():
    return kinkmap.sweep(D=np.linspace(-1.2, 0.95, 23), sigma1=np.linspace(-0.5, 0.5, 6),
                         c=0.2, method=["exact", "ebm"])


@pytest.mark.parametrize("ebm", [False, True])
def test_round_trip_identical_and_equal_to_netcdf(tmp_path, ebm):
    ds = make_map(ebm=ebm)
    save_map(ds, tmp_path / "m.zarr")
    save_map(ds, tmp_path / "m.nc")
    got = open_map(tmp_path / "m.zarr")
    assert_bitwise(got, ds)
    assert_bitwise(got, open_map(tmp_path / "m.nc"))
    assert got["regime"].attrs["flag_values"].dtype == np.int8
    assert got["kink"].dtype == bool
    assert temp_files(tmp_path) == []


def test_sweep_map_round_trip_and_resave(tmp_path):
    ds = sweep_map()
    save_map(ds, tmp_path / "m.zarr")
    again = open_map(tmp_path / "m.zarr")
    assert_bitwise(again, ds)
    save_map(again, tmp_path / "m.zarr")          # an existing store is replaced
    assert_bitwise(open_map(tmp_path / "m.zarr"), ds)
    assert sorted(os.listdir(tmp_path)) == ["m.zarr"]


def test_every_array_is_compressed_and_checksummed(tmp_path):
    save_map(make_map(ebm=True), tmp_path / "m.zarr")
    for meta in (tmp_path / "m.zarr").glob("*/zarr.json"):
        codecs = [c["name"] for c in json.loads(meta.read_text())["codecs"]]
        assert codecs == ["bytes", "blosc", "crc32c"], (meta, codecs)


def test_dask_backed_map_streams_into_a_store(tmp_path):
    ds = sweep_map()
    lazy = kinkmap.sweep(D=ds.D.values, sigma1=ds.sigma1.values, c=0.2,
                         method=["exact", "ebm"], chunks={"sigma1": 2, "D": 10})
    seen = []
    save_map(lazy, tmp_path / "lazy.zarr", progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    a = open_map(tmp_path / "lazy.zarr")
    a.attrs = {k: v for k, v in a.attrs.items() if k != "history"}
    ds.attrs = {k: v for k, v in ds.attrs.items() if k != "history"}
    assert_bitwise(a, ds)
    lazily = open_map(tmp_path / "lazy.zarr", chunks={})
    assert lazily["regime_exact"].chunks is not None
    assert_bitwise(lazily.load(), open_map(tmp_path / "lazy.zarr"))


def test_partial_store_is_refused(tmp_path):
    import zarr
    save_map(make_map(), tmp_path / "m.zarr")
    group = zarr.open_group(tmp_path / "m.zarr", mode="r+")
    del group.attrs["kinkmap_complete"]
    with pytest.raises(ValueError, match="is a partial store, not a complete map.*run the "
                                         "same kinkmap sweep command again"):
        open_map(tmp_path / "m.zarr")


def _chunk_file(store, var):
    files = sorted(p for p in (store / var / "c").rglob("*") if p.is_file())
    assert files
    return files[0]


def test_missing_chunk_is_refused(tmp_path):
    store = tmp_path / "m.zarr"
    save_map(make_map(), store)
    _chunk_file(store, "omega").unlink()
    with pytest.raises(ValueError, match=r"chunks missing from the store.*omega \(0 of 1"):
        open_map(store)


@pytest.mark.parametrize("var", ["regime", "omega", "D"])
def test_flipped_byte_is_refused(tmp_path, var):
    store = tmp_path / "m.zarr"
    save_map(make_map(), store)
    chunk = _chunk_file(store, var)
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0x10
    chunk.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="truncated or corrupt"):
        open_map(store)


def test_truncated_chunk_is_refused(tmp_path):
    store = tmp_path / "m.zarr"
    save_map(make_map(), store)
    chunk = _chunk_file(store, "kink")
    chunk.write_bytes(chunk.read_bytes()[:5])
    with pytest.raises(ValueError, match="truncated or corrupt"):
        open_map(store)


def test_hand_edited_schema_is_refused(tmp_path):
    store = tmp_path / "m.zarr"
    save_map(make_map(), store)
    meta = store / "regime" / "zarr.json"
    doc = json.loads(meta.read_text())
    doc["attributes"]["flag_meanings"] = "a b c d e f"
    meta.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="flag_meanings"):
        open_map(store)
    (store / "zarr.json").write_text("{not json")
    with pytest.raises(ValueError, match="cannot be read as a zarr store"):
        open_map(store)


def test_foreign_stores_and_paths_are_refused(tmp_path):
    foreign = tmp_path / "other.zarr"
    xr.Dataset({"x": ("i", np.arange(3.0))}).to_zarr(foreign, zarr_format=3, consolidated=False)
    with pytest.raises(ValueError, match="not a kinkmap map"):
        open_map(foreign)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        open_map(tmp_path / "none.zarr")
    (tmp_path / "file.zarr").write_text("x")
    with pytest.raises(ValueError, match="is not a zarr store"):
        open_map(tmp_path / "file.zarr")
    mine = tmp_path / "data.zarr"               # a user's directory is never deleted
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(ValueError, match="not a zarr store"):
        save_map(make_map(), mine, overwrite=True)             # not even when asked
    assert (mine / "notes.txt").read_text() == "keep"


def test_failure_mid_write_keeps_the_old_store(tmp_path, monkeypatch):
    store = tmp_path / "m.zarr"
    old = make_map()
    save_map(old, store)

    def boom(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(io.zarr, "mark_complete", boom)   # kinkmap.io.zarr, the store's writer
    with pytest.raises(KeyboardInterrupt):
        save_map(make_map(ebm=True), store, overwrite=True)
    assert_bitwise(open_map(store), old)
    assert sorted(os.listdir(tmp_path)) == ["m.zarr"]


def test_convert_both_ways_bitwise(tmp_path, capsys):
    ds = sweep_map()
    save_map(ds, tmp_path / "a.nc")
    assert main(["convert", str(tmp_path / "a.nc"), str(tmp_path / "b.zarr")]) == 0
    assert "zarr store" in capsys.readouterr().out
    assert main(["convert", str(tmp_path / "b.zarr"), str(tmp_path / "c.nc")]) == 0
    assert_bitwise(open_map(tmp_path / "b.zarr"), ds)
    assert_bitwise(open_map(tmp_path / "c.nc"), ds)
    assert main(["convert", str(tmp_path / "a.nc"), str(tmp_path / "a.nc")]) == 2
    assert "same path" in capsys.readouterr().err
    assert main(["convert", str(tmp_path / "none.nc"), str(tmp_path / "d.zarr")]) == 2
    assert not (tmp_path / "d.zarr").exists()


def test_info_reads_a_store(tmp_path, capsys):
    save_map(sweep_map(), tmp_path / "m.zarr")
    assert main(["info", str(tmp_path / "m.zarr")]) == 0
    assert "regime_exact" in capsys.readouterr().out


def test_flag_fill_value_is_no_code_and_complete_store_is_consolidated(tmp_path):
    import warnings
    import zarr
    ds = make_map(ebm=True)
    save_map(ds, tmp_path / "m.zarr")
    for name, var in ds.data_vars.items():
        arr = zarr.open_array(tmp_path / "m.zarr", path=name, mode="r")
        if var.dtype == np.int8:          # never a flag code: unwritten is missing
            assert arr.fill_value == -1 and arr.attrs["_FillValue"] == -1, name
            assert -1 not in var.attrs["flag_values"]
        elif var.dtype == bool:           # no value to spare: False, as before
            assert not arr.fill_value and "_FillValue" not in arr.attrs, name
    with warnings.catch_warnings():
        warnings.simplefilter("error")    # consolidated: no warning
        plain = xr.open_zarr(tmp_path / "m.zarr")
    assert np.array_equal(plain["regime"].values, ds["regime"].values)
    got = open_map(tmp_path / "m.zarr")
    assert_bitwise(got, ds)               # int8 codes, unmasked, no _FillValue attribute
    assert got["regime"].dtype == np.int8 and "_FillValue" not in got["regime"].attrs


def test_store_of_an_earlier_kinkmap_opens(tmp_path):
    """A complete store written before flag fill values, consolidation and the sweep
    record's child group: int8 fill value 0, kinkmap_done and kinkmap_sweep kept."""
    import zarr
    ds = make_map(ebm=True)
    encoding = io.zarr_encoding(ds)
    for name, var in ds.data_vars.items():
        if var.dtype == np.int8:
            del encoding[name]["fill_value"]
            encoding[name]["_FillValue"] = None
    old = ds.copy()
    old.attrs["kinkmap_sweep"] = {"fingerprint": "0" * 64}
    old.to_zarr(tmp_path / "old.zarr", zarr_format=3, consolidated=False,
                write_empty_chunks=True, encoding=encoding)
    group = zarr.open_group(tmp_path / "old.zarr", mode="r+")
    group.create_array("kinkmap_done", shape=(1,), dtype="int8", fill_value=0,
                       dimension_names=["kinkmap_chunk"])[...] = 1
    group.attrs["kinkmap_complete"] = True
    assert zarr.open_array(tmp_path / "old.zarr", path="regime", mode="r").fill_value == 0
    assert_bitwise(open_map(tmp_path / "old.zarr"), ds)
    assert "a complete kinkmap" in io.zarr.describe(str(tmp_path / "old.zarr"))
