"""Maps and boundary files as CF tools read them.

The two checkers the field uses run on every kind of file kinkmap writes: the CF
Checker (``cfchecks``, through cfunits and the UDUNITS-2 C library: ``.ci/run``
installs ``libudunits2-0``; without it these tests skip, saying so) and the IOOS compliance checker (``compliance-checker
--test cf:1.8``, through cf_units, whose wheel bundles UDUNITS-2). Both run offline: the
standard-name table is the one compliance-checker ships, the area-type and region
tables an empty one (kinkmap uses neither).
"""

from __future__ import annotations

import ctypes.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import cf_units
import numpy as np
import pytest
import xarray as xr

import kinkmap
from kinkmap.io import decode_cf, encode_cf, save_netcdf
from kinkmap.io.cf import udunits


EMPTY_TABLE = ('<?xml version="1.0"?><standard_region_list><version_number>0'
               '</version_number><date>offline</date></standard_region_list>')
D = np.linspace(0.2, 0.8, 4)


def _tool(name):
    path = shutil.which(name, path=os.path.dirname(sys.executable) + os.pathsep
                        + os.environ.get("PATH", ""))
    if path is None:
        pytest.fail(f"{name} is not installed: pip install '.[test]'")
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """One file of each kind kinkmap writes, by the public API."""
    d = tmp_path_factory.mktemp("cf")
    out = {}
    kinkmap.save_map(kinkmap.sweep(D=D, sigma1=[-0.1, 0.0, 0.1], c=0.01,
                                   method=["exact", "ebm"]), d / "sigma1.nc")
    out["sigma1 map"] = d / "sigma1.nc"
    salt = kinkmap.sweep(D=D, eta=[1e-3, 0.1, 1.0], salt=kinkmap.SaltModel(), c=0.01,
                         method=["exact", "ebm"])
    kinkmap.save_map(salt, d / "eta.nc")
    out["eta map"] = d / "eta.nc"
    physical = kinkmap.sweep(D=D, sigma1=[0.0, 0.1], c=0.01, method="exact",
                             physical=kinkmap.PhysicalScene())
    kinkmap.save_map(physical, d / "physical.nc")
    out["physical map"] = d / "physical.nc"
    save_netcdf(kinkmap.boundary([0.3, 0.5], c=0.01), d / "bnd_sigma1.nc")
    out["sigma1 boundary"] = d / "bnd_sigma1.nc"
    save_netcdf(kinkmap.boundary([0.3, 0.5], along="eta", salt=kinkmap.SeawaterSalt()),
                d / "bnd_eta.nc")
    out["eta boundary"] = d / "bnd_eta.nc"
    kinkmap.save_map(salt, d / "eta.zarr")
    out["eta zarr"] = d / "eta.zarr"
    return out


NETCDF = ["sigma1 map", "eta map", "physical map", "sigma1 boundary", "eta boundary"]


@pytest.mark.parametrize("kind", NETCDF)
def test_cfchecks_finds_no_error_and_no_warning(files, kind, tmp_path):
    cfchecks = _tool("cfchecks")
    if ctypes.util.find_library("udunits2") is None:     # a system library, not a wheel
        pytest.skip("cfchecks needs the UDUNITS-2 C library (apt-get install "
                    "libudunits2-0; .ci/run installs it); compliance-checker still ran")
    import compliance_checker
    names = Path(compliance_checker.__file__).parent / "data" / "cf-standard-name-table.xml"
    empty = tmp_path / "empty.xml"
    empty.write_text(EMPTY_TABLE)
    run = subprocess.run([cfchecks, "-v", "1.8", "-s", str(names), "-a", str(empty),
                          "-r", str(empty), str(files[kind])],
                         capture_output=True, text=True, timeout=300)
    report = run.stdout + run.stderr
    assert "ERRORS detected: 0" in report, report[-4000:]
    assert "WARNINGS given: 0" in report, report[-4000:]


@pytest.mark.parametrize("kind", NETCDF)
def test_compliance_checker_cf_1_8_strict_passes(files, kind, tmp_path):
    checker = _tool("compliance-checker")
    report = tmp_path / "report.json"
    run = subprocess.run([checker, "--test", "cf:1.8", "--criteria", "strict",
                          "--format", "json", "--output", str(report), str(files[kind])],
                         capture_output=True, text=True, timeout=300)
    assert report.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    result = json.loads(report.read_text())["cf:1.8"]
    failed = [(p["name"], p["msgs"]) for level in ("high_priorities", "medium_priorities",
                                                    "low_priorities")
              for p in result.get(level, []) if p["value"][0] < p["value"][1]]
    assert not failed, failed
    assert run.returncode == 0, run.stdout[-2000:]


def _units_on_disk(path):
    with xr.open_dataset(path, decode_cf=False, engine="zarr" if path.suffix == ".zarr"
                         else None) as raw:
        return {name: dict(var.attrs) for name, var in raw.variables.items()}, \
            dict(raw.attrs), {name for name in raw.coords}


@pytest.mark.parametrize("kind", NETCDF + ["eta zarr"])
def test_every_unit_on_disk_is_udunits_and_coordinates_have_no_fill(files, kind):
    attrs, globals_, coords = _units_on_disk(files[kind])
    assert globals_["Conventions"] == "CF-1.8" and globals_["title"] and globals_["history"]
    for name, a in attrs.items():
        assert "units" in a, name
        cf_units.Unit(a["units"])       # raises on a unit UDUNITS cannot read
        if name in coords:
            assert "_FillValue" not in a, name
    # a length-unit-carrying file says curvatures in metres; the scene's spelling stays
    d = attrs["D"]
    assert d["scene_units"] == "1/l"
    if "physical" in kind or "eta" in kind:
        assert cf_units.Unit(d["units"]).is_convertible(cf_units.Unit("m-1")), d["units"]
    else:
        assert d["units"] == "1"


def test_the_zarr_store_carries_the_netcdf_files_attributes(files):
    nc, nc_globals, _ = _units_on_disk(files["eta map"])
    zr, zr_globals, _ = _units_on_disk(files["eta zarr"])
    for name in nc:
        for key in ("units", "scene_units", "flag_values", "flag_meanings",
                    "standard_name", "long_name"):
            if key in nc[name]:
                assert np.array_equal(np.asarray(nc[name][key]),
                                      np.asarray(zr[name][key])), (name, key)
    assert zr_globals["Conventions"] == nc_globals["Conventions"]


def test_bools_are_flags_on_disk_and_bools_in_memory(files):
    attrs, _, _ = _units_on_disk(files["eta map"])
    assert list(attrs["kink_exact"]["flag_values"]) == [0, 1]
    assert attrs["kink_exact"]["flag_meanings"] == "no_kink kink"
    back = kinkmap.open_map(files["eta map"])
    assert back["kink_exact"].dtype == bool
    assert "flag_values" not in back["kink_exact"].attrs


@pytest.mark.parametrize("kind", ["eta map", "physical map", "eta zarr"])
def test_open_map_gives_back_the_map_in_memory(files, kind):
    """Units in l, values bitwise: the file's CF attributes are undone on reading."""
    back = kinkmap.open_map(files[kind])
    assert back["D"].attrs["units"] == "1/l" and "scene_units" not in back["D"].attrs
    s_kink = "s_kink" if "physical" in kind else "s_kink_exact"
    assert back[s_kink].attrs["units"] == "l"
    again = kinkmap.sweep(D=D, eta=[1e-3, 0.1, 1.0], salt=kinkmap.SaltModel(), c=0.01,
                          method=["exact", "ebm"]) if "eta" in kind else \
        kinkmap.sweep(D=D, sigma1=[0.0, 0.1], c=0.01, method="exact",
                      physical=kinkmap.PhysicalScene())
    for name in again.data_vars:
        assert back[name].values.tobytes() == again[name].values.tobytes(), name
        assert _same_attrs(back[name].attrs, again[name].attrs), name


def _same_attrs(a, b):
    return a.keys() == b.keys() and all(np.array_equal(np.asarray(a[k]), np.asarray(b[k]))
                                        for k in a)


def test_encode_is_idempotent_and_decode_undoes_it():
    ds = kinkmap.sweep(D=D, eta=[1e-3, 1.0], salt=kinkmap.SaltModel(), c=0.01)
    once = encode_cf(ds)
    twice = encode_cf(once)
    for name in ds.variables:
        assert once[name].attrs.keys() == twice[name].attrs.keys(), name
        assert once[name].attrs.get("units") == twice[name].attrs.get("units"), name
    assert ds["D"].attrs["units"] == "1/l"            # encode leaves its input alone
    back = decode_cf(twice.copy(deep=False))
    for name in ds.variables:
        assert _same_attrs(back[name].attrs, ds[name].attrs), name


def test_udunits_spellings():
    length = 5.5e-10
    assert udunits("1/l", length) == "(5.5e-10 m)-1"
    assert udunits("1/l^3", length) == "(5.5e-10 m)-3"
    assert udunits("l", length) == "5.5e-10 m"
    assert udunits("1/l", None) == udunits("l", None) == udunits("", None) == "1"
    assert udunits("(N/m)/(mol/L)", length) == "(N/m)/(mol/L)"
    # UDUNITS reads them as the powers of the length they are
    metre = cf_units.Unit("m")
    for text, power in (("(5.5e-10 m)-1", -1), ("(5.5e-10 m)-3", -3), ("5.5e-10 m", 1)):
        assert np.isclose(cf_units.Unit(text).convert(1.0, metre ** power),
                          length ** power, rtol=1e-14), text
