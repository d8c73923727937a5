"""Lazy sweeps: chunks= gives dask-backed Datasets equal to the eager sweep bit for bit,
under the threaded scheduler and under dask.distributed (two worker processes), and
written to netCDF chunk by chunk with kinkmap.save_map."""

import logging

import dask
import numpy as np
import pytest
import xarray as xr

from kinkmap import SaltModel, open_map, save_map, sweep

GRID = dict(D=np.array([-0.9, -0.4, 0.0, 0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95, 1.0, 1.2]),
            sigma1=np.linspace(-0.02, 0.08, 9), c=np.array([0.0, 0.0625, 0.3]))
CHUNKS = {"D": 5, "sigma1": 4, "c": 2}
METHODS = ["exact", "rk4", "ebm", ["exact", "rk4", "ebm"]]


def assert_same_map(lazy_result, eager):
    """Data variables and coordinates identical (values bitwise, dtypes, attrs); global
    attributes equal except the history line's time stamp."""
    assert set(lazy_result.data_vars) == set(eager.data_vars)
    for v in eager.data_vars:
        xr.testing.assert_identical(lazy_result[v], eager[v])
    drop = lambda a: {k: v for k, v in a.items() if k != "history"}   # noqa: E731
    assert drop(lazy_result.attrs) == drop(eager.attrs)


def _kw(method):
    return dict(s_max=300.0) if "rk4" in np.atleast_1d(method) else {}


@pytest.mark.parametrize("method", METHODS, ids=str)
def test_chunked_equals_eager(method):
    eager = sweep(**GRID, method=method, **_kw(method))
    lazy = sweep(**GRID, method=method, chunks=CHUNKS, **_kw(method))
    for v in lazy.data_vars:
        assert lazy[v].chunks is not None, v                 # dask-backed until computed
        assert lazy[v].dtype == eager[v].dtype, v            # declared as it will be
        assert dict(zip(lazy[v].dims, lazy[v].data.chunksize)) == {
            d: min(CHUNKS[d], GRID[d].size) for d in lazy[v].dims}
    assert tuple(lazy.dims) == tuple(eager.dims)
    assert_same_map(lazy.compute(), eager)


def test_chunked_int_and_partial_dict():
    eager = sweep(**GRID)
    assert_same_map(sweep(**GRID, chunks=4).compute(), eager)
    part = sweep(**GRID, chunks={"D": 7})                  # other dims in one chunk
    assert part.regime.data.chunks == ((3,), (9,), (7, 5))
    assert_same_map(part.compute(), eager)


def test_chunked_eta_sweep_with_salt_parameter():
    kw = dict(D=np.linspace(0.05, 0.95, 11), eta=np.concatenate([[0], np.geomspace(1e-5, 1.0, 9)]),
              sigma0=[0.01, 0.02], salt=SaltModel(K=500.0), method=["exact", "ebm"])
    eager = sweep(**kw)
    lazy = sweep(**kw, chunks={"eta": 3, "D": 4, "sigma0": 1})
    assert lazy.attrs["sigma_negative_points"] == eager.attrs["sigma_negative_points"] > 0
    assert_same_map(lazy.compute(), eager)


def test_chunked_scalar_point():
    assert_same_map(sweep(D=0.5, sigma1=0.01, chunks=1).compute(), sweep(D=0.5, sigma1=0.01))


def test_lazy_sweep_computes_each_block_once(monkeypatch):
    """All variables of one block come from one kernel run, not one run per variable."""
    import kinkmap.solvers as solvers
    runs = []
    exact = solvers.METHODS["exact"]
    original = type(exact).compute

    def counting(self, *args, **kwargs):
        runs.append(1)
        return original(self, *args, **kwargs)
    monkeypatch.setattr(type(exact), "compute", counting)
    lazy = sweep(**GRID, chunks=CHUNKS)                     # 6 variables
    nblocks = int(np.prod(lazy.regime.data.numblocks))
    with dask.config.set(scheduler="synchronous"):
        lazy.compute()
    assert len(runs) == nblocks


def test_save_map_streams_chunks_and_round_trips(tmp_path):
    method = ["exact", "ebm"]
    eager = sweep(**GRID, method=method)
    lazy = sweep(**GRID, method=method, chunks=CHUNKS)
    fractions = []
    path = tmp_path / "map.nc"
    save_map(lazy, path, progress=fractions.append)
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert any(0.0 < f < 1.0 for f in fractions)          # written task by task
    back = open_map(path)
    xr.testing.assert_identical(back, lazy.compute())      # every attribute survives
    assert_same_map(back, eager)
    eager_path = tmp_path / "eager.nc"
    save_map(eager, eager_path)
    xr.testing.assert_identical(open_map(eager_path), eager)


# ----------------------------------------------------------------------- distributed
@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR)
    # not the default client: only the tests below use it
    cl = distributed.Client(cluster, set_as_default=False)
    try:
        yield cl
    finally:
        cl.close()
        cluster.close()


def test_distributed_equals_eager(client):
    method = ["exact", "rk4", "ebm"]
    eager = sweep(**GRID, method=method, **_kw(method))
    lazy = sweep(**GRID, method=method, chunks=CHUNKS, **_kw(method))
    import distributed
    with client.as_current(), distributed.get_task_stream(client) as stream:
        result = lazy.compute()
    assert_same_map(result, eager)
    # the kernels ran in the two worker processes
    kernel_tasks = [t for t in stream.data if "block_kernel" in str(t["key"])]
    assert len(kernel_tasks) == int(np.prod(lazy.regime_exact.data.numblocks))
    assert len({t["worker"] for t in kernel_tasks}) == 2


def test_distributed_save_map(client, tmp_path):
    kw = dict(D=np.linspace(0.05, 0.95, 40), sigma1=np.linspace(-0.02, 0.08, 30), c=0.01)
    eager = sweep(**kw)
    lazy = sweep(**kw, chunks={"D": 10, "sigma1": 10})
    path = tmp_path / "dist.nc"
    with client.as_current():
        save_map(lazy, path)
    assert_same_map(open_map(path), eager)
