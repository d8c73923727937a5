"""Tests for kinkmap.io: the map file format, atomic writes, hostile files."""

import dataclasses
import os
import pathlib

import dask
import dask.array
from dask.delayed import Delayed
import netCDF4
import numpy as np
import pytest
import xarray as xr

from kinkmap import io
from kinkmap.io import (FORMAT_NAME, FORMAT_VERSION, OutputExistsError, open_map, regime_names,
                        save_map)
from kinkmap.salt import SaltModel

# Written out here, not imported, so that a change in kinkmap._codes shows up.
REGIMES = ("oscillation", "kink", "equilibrium", "separatrix", "unresolved", "invalid")
EBM = ("valid", "omega_sq_nonpositive", "J_positive", "orbit_not_crossing_zero",
       "orbit_kinks", "degenerate_orbit")


def flag_attrs(names):
    return {"flag_values": np.arange(len(names), dtype=np.int8),
            "flag_meanings": " ".join(names)}


def make_map(n_sigma=5, n_d=7, *, ebm=False):
    """A small valid map on (sigma1, D) with every kind of variable in the schema."""
    sigma1 = np.logspace(-5, -1, n_sigma)
    d = np.linspace(0.05, 0.95, n_d)
    codes = (np.arange(n_sigma * n_d) % 6).astype(np.int8).reshape(n_sigma, n_d)
    omega = np.outer(sigma1, d) + 1.0
    omega[codes != 0] = np.nan
    ds = xr.Dataset(
        {
            "regime": (("sigma1", "D"), codes, flag_attrs(REGIMES)),
            "kink": (("sigma1", "D"), codes == 1, {"long_name": "orbit reaches r|kappa| = 1"}),
            "omega": (("sigma1", "D"), omega, {"units": "1", "long_name": "EBM frequency"}),
        },
        coords={"sigma1": ("sigma1", sigma1, {"long_name": "traction parameter"}),
                "D": ("D", d, {"units": "1"})},
        attrs={"kinkmap_format": "kinkmap-map", "kinkmap_format_version": 1,
               "kinkmap_version": "0.1.0", "history": "2024-01-01 kinkmap sweep --test",
               "r": 1.0, "c": 0.01, "J": 0.0},
    )
    if ebm:
        ds["regime_rk4"] = ds["regime"].copy(data=codes[::-1].copy())
        ds["ebm_status"] = (("sigma1", "D"), (codes[:, ::-1] % 6).astype(np.int8),
                            flag_attrs(EBM))
        ds["kink_s"] = ds["kink"] & (ds["sigma1"] < 1e-3)
    return ds


def temp_files(directory):
    return sorted(p.name for p in pathlib.Path(directory).iterdir() if ".tmp-" in p.name)


# -- round trip --------------------------------------------------------------------------

@pytest.mark.parametrize("ebm", [False, True])
def test_round_trip_identical(tmp_path, ebm):
    ds = make_map(ebm=ebm)
    path = tmp_path / "map.nc"
    assert save_map(ds, path) is None
    back = open_map(path)
    xr.testing.assert_identical(back, ds)
    for name, var in ds.variables.items():
        assert back[name].dtype == var.dtype, name
    assert back["regime"].dtype == np.int8 and back["kink"].dtype == bool
    assert back["omega"].dtype == np.float64
    assert back["regime"].attrs["flag_values"].dtype == np.int8
    assert int(np.isnan(back["omega"]).sum()) == int(np.isnan(ds["omega"]).sum()) > 0
    assert temp_files(tmp_path) == []


def test_file_encoding(tmp_path):
    """int8 codes and bools stored unmasked (no _FillValue); data compressed."""
    path = tmp_path / "map.nc"
    save_map(make_map(ebm=True), str(path))
    with netCDF4.Dataset(path) as nc:
        assert nc.getncattr("kinkmap_format") == "kinkmap-map"
        assert nc.getncattr("kinkmap_format_version") == 1
        for name in ("regime", "regime_rk4", "ebm_status", "kink", "kink_s"):
            var = nc.variables[name]
            assert var.dtype == np.int8, name
            assert "_FillValue" not in var.ncattrs(), name
            assert var.filters()["zlib"] and var.filters()["complevel"] == 1, name
        assert nc.variables["kink"].getncattr("dtype") == "bool"
        assert nc.variables["omega"].filters()["complevel"] == 1


def test_reopened_map_resaves(tmp_path):
    """A map read back (with its file encoding) saves again to the same path."""
    path = tmp_path / "map.nc"
    save_map(make_map(), path)
    ds = open_map(path)
    # a subset is another map, not the same job's: replacing the file needs overwrite
    with pytest.raises(OutputExistsError):
        save_map(ds.isel(D=slice(0, 3)), path)
    save_map(ds.isel(D=slice(0, 3)), path, overwrite=True)  # stale encoding must not leak
    assert ds["regime"].encoding["chunksizes"] == (5, 7)  # the caller's encoding is kept
    xr.testing.assert_identical(open_map(path), make_map().isel(D=slice(0, 3)))


def test_salt_attrs_survive_netcdf(tmp_path):
    model = SaltModel(K=250.0, bending_stiffness=1.9e-28)
    ds = make_map().assign_attrs(model.attrs())
    save_map(ds, tmp_path / "m.nc")
    assert SaltModel.from_attrs(open_map(tmp_path / "m.nc").attrs) == model


def test_open_map_closes_file(tmp_path):
    path = tmp_path / "map.nc"
    save_map(make_map(), path)
    ds = open_map(path)
    fd_dir = pathlib.Path("/proc/self/fd")
    if fd_dir.exists():
        targets = {os.path.realpath(p) for p in fd_dir.iterdir() if p.is_symlink()}
        assert os.path.realpath(path) not in targets
    path.unlink()  # data already in memory
    assert float(ds["omega"].sum()) > 0


def test_open_map_lazy(tmp_path):
    path = tmp_path / "map.nc"
    save_map(make_map(), path)
    ds = open_map(path, chunks={})
    try:
        assert ds["omega"].chunks is not None
        xr.testing.assert_identical(ds.load(), make_map())
    finally:
        ds.close()


# -- dask ---------------------------------------------------------------------------------

def test_dask_write_equals_eager(tmp_path):
    ds = make_map(ebm=True)
    lazy = ds.chunk({"sigma1": 2, "D": 3})
    save_map(ds, tmp_path / "eager.nc")
    fractions = []
    save_map(lazy, tmp_path / "lazy.nc", progress=fractions.append)
    assert lazy["omega"].chunks is not None  # the caller's Dataset stays lazy
    eager_back, lazy_back = open_map(tmp_path / "eager.nc"), open_map(tmp_path / "lazy.nc")
    xr.testing.assert_identical(lazy_back, eager_back)
    xr.testing.assert_identical(lazy_back, ds)
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert np.all(np.diff(fractions) >= 0) and len(set(fractions)) > 3


@pytest.mark.parametrize("compute", [True, False])
def test_dask_write_streams_chunks(tmp_path, compute):
    """Each chunk is computed on its own: the writer never asks for the whole array."""
    ds = make_map(n_sigma=8, n_d=12)
    seen = []

    def block(x):
        seen.append(x.shape)
        return x

    lazy = ds.chunk({"sigma1": 4, "D": 4})
    lazy["omega"] = lazy["omega"].copy(data=lazy["omega"].data.map_blocks(block))
    seen.clear()  # map_blocks probes the function with tiny arrays
    result = save_map(lazy, tmp_path / "m.nc", compute=compute)
    if not compute:
        assert seen == []
        result.compute()
    assert len(seen) >= 6
    assert all(s[0] <= 4 and s[1] <= 4 for s in seen)
    xr.testing.assert_identical(open_map(tmp_path / "m.nc"), ds)


def test_dask_write_ignores_processes_scheduler(tmp_path):
    ds = make_map()
    with dask.config.set(scheduler="processes"):
        save_map(ds.chunk({"D": 2}), tmp_path / "m.nc")
    xr.testing.assert_identical(open_map(tmp_path / "m.nc"), ds)


def test_compute_false_defers_everything(tmp_path):
    ds = make_map()
    path = tmp_path / "m.nc"
    delayed = save_map(ds.chunk({"D": 2}), path, compute=False)
    assert isinstance(delayed, Delayed)
    assert not path.exists() and temp_files(tmp_path) == []
    delayed.compute()
    xr.testing.assert_identical(open_map(path), ds)


def test_compute_false_keeps_data_lazy(tmp_path, monkeypatch):
    """The delayed save hands the writer the lazy Dataset, not one computed whole."""
    real, lazy_seen = io.MAP_FORMATS["netcdf"].write, []

    def spy(ds, target, progress):
        lazy_seen.append(ds["omega"].chunks is not None)
        return real(ds, target, progress)

    monkeypatch.setitem(io.MAP_FORMATS, "netcdf", dataclasses.replace(io.MAP_FORMATS["netcdf"], write=spy))
    save_map(make_map().chunk({"D": 2}), tmp_path / "m.nc", compute=False).compute()
    assert lazy_seen == [True]


# -- atomicity ----------------------------------------------------------------------------

def failing_map(fail_at_block):
    """A dask-backed map whose omega raises while chunk `fail_at_block` is computed."""
    ds = make_map(n_sigma=6, n_d=6).chunk({"sigma1": 2, "D": 6})

    def block(x, block_info=None):
        if block_info is not None and block_info[0]["chunk-location"][0] == fail_at_block:
            raise RuntimeError("boom in chunk")
        return x

    ds["omega"] = ds["omega"].copy(data=ds["omega"].data.map_blocks(block, dtype=float))
    return ds


def previous_file(tmp_path):
    path = tmp_path / "map.nc"
    save_map(make_map(n_sigma=2, n_d=2), path)
    return path, path.read_bytes()


@pytest.mark.parametrize("existing", [False, True])
def test_failure_mid_dask_write_leaves_nothing(tmp_path, existing):
    path, before = previous_file(tmp_path) if existing else (tmp_path / "map.nc", None)
    with pytest.raises(RuntimeError, match="boom in chunk"):
        save_map(failing_map(fail_at_block=2), path, overwrite=True)
    assert temp_files(tmp_path) == []
    if existing:
        assert path.read_bytes() == before
    else:
        assert not path.exists()


@pytest.mark.parametrize("existing", [False, True])
def test_failure_after_partial_eager_write(tmp_path, monkeypatch, existing):
    path, before = previous_file(tmp_path) if existing else (tmp_path / "map.nc", None)
    real = xr.Dataset.to_netcdf
    written = []

    def half_then_fail(self, target, *args, **kwargs):
        real(self, target, *args, **kwargs)
        written.append(target)
        with open(target, "r+b") as f:
            f.truncate(os.path.getsize(target) // 2)
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", half_then_fail)
    with pytest.raises(OSError, match="disk full"):
        save_map(make_map(), path, overwrite=True)
    assert len(written) == 1 and os.path.dirname(written[0]) == str(tmp_path)
    assert os.path.basename(written[0]).startswith(".map.nc.tmp-")
    assert temp_files(tmp_path) == []
    if existing:
        assert path.read_bytes() == before
    else:
        assert not path.exists()


def test_failure_in_replace(tmp_path, monkeypatch):
    path, before = previous_file(tmp_path)

    def no_replace(src, dst):
        raise PermissionError("replace refused")

    monkeypatch.setattr(io.atomic.os, "replace", no_replace)
    with pytest.raises(PermissionError):
        save_map(make_map(), path, overwrite=True)
    assert temp_files(tmp_path) == [] and path.read_bytes() == before


def test_interrupt_during_write(tmp_path):
    path, before = previous_file(tmp_path)

    def interrupt(fraction):
        if 0.0 < fraction < 1.0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        save_map(make_map().chunk({"D": 2}), path, progress=interrupt, overwrite=True)
    assert temp_files(tmp_path) == [] and path.read_bytes() == before


# -- save_map input checks ------------------------------------------------------------------

def _drop_attr(ds, var, key):
    ds[var].attrs.pop(key)
    return ds


BAD_MAPS = {
    "no format": (lambda ds: ds.drop_attrs(deep=False), "not a kinkmap map"),
    "wrong format": (lambda ds: ds.assign_attrs(kinkmap_format="other"), "not a kinkmap map"),
    "version 2": (lambda ds: ds.assign_attrs(kinkmap_format_version=2), "must be 1"),
    "version str": (lambda ds: ds.assign_attrs(kinkmap_format_version="1"), "must be an int"),
    "version bool": (lambda ds: ds.assign_attrs(kinkmap_format_version=True), "must be an int"),
    "no kinkmap_version": (lambda ds: ds.drop_attrs(deep=False).assign_attrs(
        kinkmap_format="kinkmap-map", kinkmap_format_version=1), "kinkmap_version"),
    "no regime": (lambda ds: ds.drop_vars(["regime", "kink"]), "no regime variable"),
    "regime float": (lambda ds: ds.assign(regime=ds["regime"].astype(float)), "int8"),
    "regime int32": (lambda ds: ds.assign(regime=ds["regime"].astype(np.int32)), "int8"),
    "no flag_meanings": (lambda ds: _drop_attr(ds, "regime", "flag_meanings"), "flag_meanings"),
    "no flag_values": (lambda ds: _drop_attr(ds, "regime", "flag_values"), "flag_values"),
    "flag_values int64": (lambda ds: ds.assign(regime=ds["regime"].assign_attrs(
        flag_values=np.arange(6))), "flag_values"),
    "ebm flags of regime": (lambda ds: ds.assign(ebm_status=ds["regime"]), "ebm_status"),
    "kink float": (lambda ds: ds.assign(kink=ds["kink"].astype(float)), "bool"),
    "omega float32": (lambda ds: ds.assign(omega=ds["omega"].astype(np.float32)), "float64"),
}


@pytest.mark.parametrize("case", sorted(BAD_MAPS))
def test_save_rejects_bad_map(tmp_path, case):
    mutate, message = BAD_MAPS[case]
    with pytest.raises(ValueError, match=message):
        save_map(mutate(make_map()), tmp_path / "m.nc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kwargs, message", [({"compute": "yes"}, "compute"),
                                             ({"progress": 3}, "progress")])
def test_save_rejects_bad_options(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        save_map(make_map(), tmp_path / "m.nc", **kwargs)


def test_save_rejects_non_dataset(tmp_path):
    with pytest.raises(ValueError, match="xarray.Dataset"):
        save_map(make_map()["omega"], tmp_path / "m.nc")


def test_format_constants():
    assert FORMAT_NAME == "kinkmap-map" and FORMAT_VERSION == 1


# -- hostile files --------------------------------------------------------------------------

def valid_bytes(tmp_path):
    path = tmp_path / "valid.nc"
    save_map(make_map(n_sigma=30, n_d=40), path)
    return path.read_bytes()


def write_plain(ds, path):
    """Bypass save_map's checks, as a foreign tool would."""
    ds.to_netcdf(path, engine="netcdf4")


def hostile(kind, tmp_path):
    """Write a hostile file of the given kind; return (path, expected message part)."""
    path = tmp_path / f"{kind}.nc"
    if kind == "empty":
        path.write_bytes(b"")
        return path, "empty"
    if kind.startswith("truncated"):
        data = valid_bytes(tmp_path)
        keep = {"truncated_head": 64, "truncated_half": len(data) // 2,
                "truncated_last_byte": len(data) - 1}[kind]
        path.write_bytes(data[:keep])
        return path, "truncated or corrupt"
    if kind == "random":
        path.write_bytes(np.random.default_rng(0).bytes(4096))
        return path, "not a netCDF/HDF5 file"
    if kind == "text":
        path.write_text("sigma1,D,regime\n1e-5,0.8,kink\n")
        return path, "not a netCDF/HDF5 file"
    if kind == "hdf5_signature_garbage":
        path.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\x00" * 100)
        return path, "truncated or corrupt"
    if kind == "plain_netcdf":
        write_plain(xr.Dataset({"x": ("t", np.arange(3.0))}), path)
        return path, "not a kinkmap map"
    if kind == "version_99":
        write_plain(make_map().assign_attrs(kinkmap_format_version=99), path)
        return path, "newer than the supported version 1"
    if kind == "no_regime":
        write_plain(make_map().drop_vars(["regime", "kink"]), path)
        return path, "no regime variable"
    if kind == "no_flag_attrs":
        ds = make_map()
        ds["regime"].attrs = {}
        write_plain(ds, path)
        return path, "flag_values"
    if kind == "regime_float":
        write_plain(make_map().assign(regime=lambda d: d["regime"].astype(float)), path)
        return path, "int8"
    raise AssertionError(kind)


HOSTILE = ["empty", "truncated_head", "truncated_half", "truncated_last_byte", "random",
           "text", "hdf5_signature_garbage", "plain_netcdf", "version_99", "no_regime",
           "no_flag_attrs", "regime_float"]


@pytest.mark.parametrize("kind", HOSTILE)
def test_open_hostile_file(tmp_path, kind):
    path, message = hostile(kind, tmp_path)
    with pytest.raises(ValueError, match=message) as info:
        open_map(path)
    assert str(path) in str(info.value)
    os.remove(path)  # the failed open left no handle behind (matters on Windows)


def test_open_missing_file(tmp_path):
    path = tmp_path / "nope.nc"
    with pytest.raises(FileNotFoundError, match="nope.nc"):
        open_map(path)


def test_open_directory(tmp_path):
    with pytest.raises(ValueError, match="not a regular file"):
        open_map(tmp_path)


# -- regime_names ---------------------------------------------------------------------------

def test_regime_names_decodes():
    ds = make_map(n_sigma=2, n_d=3)
    names = regime_names(ds["regime"])
    assert names.dims == ("sigma1", "D") and names.dtype.kind == "U"
    assert names.values.tolist() == [["oscillation", "kink", "equilibrium"],
                                     ["separatrix", "unresolved", "invalid"]]
    xr.testing.assert_identical(names.coords.to_dataset(), ds["regime"].coords.to_dataset())
    assert names.name == "regime" and "flag_values" not in names.attrs


def test_regime_names_ebm_status(tmp_path):
    save_map(make_map(n_sigma=2, n_d=3, ebm=True), tmp_path / "m.nc")
    status = open_map(tmp_path / "m.nc")["ebm_status"]
    # make_map: codes [[0, 1, 2], [3, 4, 5]] with the columns reversed.
    assert regime_names(status).values.tolist() == [[EBM[2], EBM[1], EBM[0]],
                                                    [EBM[5], EBM[4], EBM[3]]]


def test_regime_names_lazy():
    regime = make_map()["regime"].chunk({"D": 2})
    names = regime_names(regime)
    assert names.chunks is not None
    assert names.values.tolist() == regime_names(regime.load()).values.tolist()


def test_regime_names_unordered_flag_values():
    da = xr.DataArray(np.array([7, 3, 7], np.int8), dims="x",
                      attrs={"flag_values": np.array([7, 3], np.int8),
                             "flag_meanings": "seven three"})
    assert regime_names(da).values.tolist() == ["seven", "three", "seven"]


def test_regime_names_errors():
    regime = make_map()["regime"]
    with pytest.raises(ValueError, match="codes \\[9\\]"):
        regime_names(regime.where(regime != 5, 9).astype(np.int8))
    with pytest.raises(ValueError, match="flag_values"):
        regime_names(regime.drop_attrs())
    with pytest.raises(ValueError, match="inconsistent"):
        regime_names(regime.assign_attrs(flag_meanings="a b"))
    with pytest.raises(ValueError, match="integer"):
        regime_names(regime.astype(float))
    with pytest.raises(ValueError, match="DataArray"):
        regime_names(regime.values)


# -- distributed ----------------------------------------------------------------------------

@pytest.mark.slow
def test_save_under_distributed_client(tmp_path):
    distributed = pytest.importorskip("distributed")
    import logging

    ds = make_map(n_sigma=20, n_d=30, ebm=True)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            distributed.Client(cluster) as client:
        assert io.streaming.distributed_active()
        lazy = client.persist(ds.chunk({"sigma1": 5, "D": 10}))  # chunks live on workers
        save_map(lazy, tmp_path / "persisted.nc")
        save_map(ds.chunk({"D": 7}), tmp_path / "lazy.nc")  # graph sent from the client
        save_map(ds.chunk({"D": 7}), tmp_path / "lazy.nc")  # and overwritten
        save_map(ds, tmp_path / "eager.nc")
    assert not io.streaming.distributed_active()
    for name in ("persisted.nc", "lazy.nc", "eager.nc"):
        xr.testing.assert_identical(open_map(tmp_path / name), ds)
    assert temp_files(tmp_path) == []
