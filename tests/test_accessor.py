"""The ``ds.kinkmap`` accessor (kinkmap/accessor.py): each method is the public function
it names, on a map from a sweep and on a map read from a file; a Dataset that is not a
map is refused naming what is missing; and the accessor is there exactly when the
module docstring says (after ``import kinkmap.accessor`` or the first public function
or class of the package, never after a plain ``import kinkmap``).
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import textwrap

import matplotlib
import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

import kinkmap
import kinkmap.accessor  # noqa: F401 (the accessor itself, as the docstring says)
from kinkmap import plot
from kinkmap.checks import KinkmapTypeError
from kinkmap.describe import describe_map
from kinkmap.scene import map_boundary

ROOT = pathlib.Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tiny():
    return kinkmap.sweep(D=np.linspace(0.05, 0.95, 6), sigma1=np.geomspace(1e-4, 1, 5),
                         c=0.01, method=["exact", "ebm"])


@pytest.fixture(scope="module")
def opened(tiny, tmp_path_factory):
    path = tmp_path_factory.mktemp("accessor") / "tiny.nc"
    kinkmap.save_map(tiny, path)
    return kinkmap.open_map(path)


@pytest.mark.parametrize("which", ["tiny", "opened"])
def test_info_is_the_text_of_kinkmap_info(which, request):
    ds = request.getfixturevalue(which)
    text = ds.kinkmap.info()
    assert isinstance(text, str) and text == "\n".join(describe_map(ds))
    assert "methods: exact, ebm" in text
    assert ds.kinkmap.info("tiny.nc").startswith("tiny.nc: kinkmap map")


@pytest.mark.parametrize("which", ["tiny", "opened"])
def test_boundary_is_the_maps_own(which, request):
    ds = request.getfixturevalue(which)
    xr.testing.assert_identical(ds.kinkmap.boundary(), map_boundary(ds))
    few = ds.kinkmap.boundary(min_points=10)
    assert few.sizes["D"] == 10 and few.attrs["c"] == 0.01
    assert few.attrs["ebm_variant"] == "consistent"


@pytest.mark.parametrize("which", ["tiny", "opened"])
def test_phase_diagram_writes_a_png(which, request, tmp_path):
    matplotlib.use("Agg")
    ds = request.getfixturevalue(which)
    fig = ds.kinkmap.phase_diagram()
    assert isinstance(fig, Figure)
    out = tmp_path / "phase.png"
    fig.savefig(out)
    assert out.read_bytes()[:8] == PNG
    # the boundaries traced at the map's parameters are drawn, as kinkmap plot does
    def legend(figure):
        return [t.get_text() for lg in figure.legends for t in lg.get_texts()]

    assert "kink boundary, exact (traced)" in legend(fig) and len(fig.axes[0].lines) == 2
    assert legend(fig) == legend(plot.phase_diagram(ds, boundary=map_boundary(ds)))
    bare = ds.kinkmap.phase_diagram(boundary=False)
    assert not bare.axes[0].lines and "kink boundary, exact (traced)" not in legend(bare)
    assert ds.kinkmap.phase_diagram("regime_ebm", title="EBM").axes[0].get_title() \
        .startswith("EBM")


def test_plot_draws_any_variable(tiny, tmp_path):
    matplotlib.use("Agg")
    fig = tiny.kinkmap.plot("omega_exact", log=False)
    assert isinstance(fig, Figure)
    fig.savefig(tmp_path / "omega.png")
    assert (tmp_path / "omega.png").read_bytes()[:8] == PNG
    with pytest.raises(ValueError, match="omgea"):
        tiny.kinkmap.plot("omgea")


def test_a_dataset_that_is_no_map_is_refused_naming_what_is_missing():
    other = xr.Dataset({"x": ("D", [1.0, 2.0])})
    for call in (lambda a: a.info(), lambda a: a.boundary(), lambda a: a.phase_diagram(),
                 lambda a: a.plot("x")):
        with pytest.raises(ValueError, match=r"not a kinkmap map: its global attribute "
                           r"kinkmap_format is None, expected 'kinkmap-map'"):
            call(other.kinkmap)
    bnd = kinkmap.boundary([0.3, 0.5], c=0.01)
    with pytest.raises(ValueError, match="traced kink boundary.*boundary_plot"):
        bnd.kinkmap.info()


def test_boundary_says_why_none_matches():
    two_c = kinkmap.sweep(D=[0.3, 0.6], sigma1=[1e-3, 0.1], c=[0.0, 0.01], outputs=["kink"])
    with pytest.raises(ValueError, match=r"sweeps c, .*ds\.isel\(c=0\)\.kinkmap\.boundary"):
        two_c.kinkmap.boundary()
    assert two_c.isel(c=0).kinkmap.boundary().attrs["c"] == 0.0
    one_d = kinkmap.sweep(D=0.5, sigma1=[1e-3, 0.1], outputs=["kink"])
    with pytest.raises(ValueError, match="no D dimension"):
        one_d.kinkmap.boundary()


def test_wrong_types_get_kinkmaps_message(tiny):
    with pytest.raises(KinkmapTypeError, match="min_points"):
        tiny.kinkmap.boundary(min_points="many")
    with pytest.raises(KinkmapTypeError, match="source"):
        tiny.kinkmap.info(3)
    with pytest.raises(KinkmapTypeError, match="did you mean 'source'"):
        tiny.kinkmap.info(sourse="x")
    with pytest.raises(TypeError, match="boundary"):
        tiny.kinkmap.phase_diagram(boundary="yes")


# -- when the accessor is there (fresh processes) -------------------------------------------

def _run(code: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_import_kinkmap_stays_light_and_registers_nothing():
    out = _run("""
        import sys
        import kinkmap
        print(sorted(m for m in ("numba", "xarray", "dask", "matplotlib", "kinkmap.accessor")
                     if m in sys.modules))
        """)
    assert out.strip() == "[]"


def test_the_accessor_is_there_after_the_first_public_name(tmp_path, tiny):
    path = tmp_path / "m.nc"
    kinkmap.save_map(tiny, path)
    out = _run(f"""
        import sys
        import kinkmap
        import xarray as xr
        ds = xr.open_dataset({str(path)!r})
        print(hasattr(ds, "kinkmap"))              # a plain import kinkmap: not yet
        kinkmap.regime_names                       # a public function that reads maps
        print(hasattr(ds, "kinkmap"), "matplotlib" in sys.modules)
        print(ds.kinkmap.info().splitlines()[0])
        """)
    assert out.splitlines() == ["False", "True False", "map: kinkmap map (format 1, written "
                                f"by kinkmap {kinkmap.__version__})"]
    out = _run("""
        import sys
        from kinkmap import SaltModel                # a light name stays light
        print("kinkmap.accessor" in sys.modules, "xarray" in sys.modules)
        from kinkmap import SweepPlan                # a class that makes maps counts
        import xarray as xr
        print(hasattr(xr.Dataset(), "kinkmap"))
        """)
    assert out.splitlines() == ["False False", "True"]


def test_the_accessor_is_there_after_importing_its_module(tmp_path, tiny):
    path = tmp_path / "m.nc"
    kinkmap.save_map(tiny, path)
    out = _run(f"""
        import xarray as xr
        import kinkmap.accessor
        print(xr.open_dataset({str(path)!r}).kinkmap.boundary(min_points=3).sizes["D"])
        """)
    assert out.strip() == "6"
