"""The batch layer of the kernels (kinkmap._kernels._batch).

* the threaded and serial drivers of every method write the same bits, and every point:
  the scattered block order visits each block once (outputs start as sentinels);
* the scattering stride is coprime to the number of blocks, so the order is a permutation;
* the drivers are cacheable across processes: no closure (Numba keys a closure's cache on
  its pickled cells, and a dispatcher pickles with a per-process UUID), and their code
  names their block kernel's file (whose edits must invalidate them);
* bad factory arguments raise ValueError naming them.
"""

import inspect
import math

import numpy as np
import pytest
from numba import njit

from kinkmap._codes import INVALID
from kinkmap._kernels import _batch, _ebm, _exact, _rk4

# method: (module, driver name, block kernel, options, output dtypes)
DRIVERS = {
    "exact": (_exact, "exact_batch", _exact._exact_block, (1e-12, True, True),
              ("i1", "f8", "f8", "f8", "f8", "f8")),
    "rk4": (_rk4, "rk4_batch", _rk4._rk4_block, (0.05, 200.0), ("i1", "f8", "f8", "f8", "f8")),
    "ebm": (_ebm, "ebm_batch", _ebm._ebm_block, (_ebm.VARIANT_CONSISTENT, True),
            ("i1", "f8", "i1")),
}
N = 1000                      # 16 blocks, the last one partial


def _points():
    """N points over oscillations and kinks, every 37th outside the domain (D = 0 or r|D| > 1);
    c, J, r constant over the batch (length-1 arrays)."""
    rng = np.random.default_rng(7)
    D = rng.uniform(0.05, 0.95, N)
    D[::37] = np.where(np.arange(D[::37].size) % 2, 0.0, 1.5)
    sigma1 = rng.uniform(-0.05, 0.1, N)
    return [D, sigma1, np.array([0.01]), np.array([0.0]), np.array([1.0])]


def _run(kernel, dtypes, options):
    out = [np.full(N, 99, dt) if dt == "i1" else np.full(N, 12345.0) for dt in dtypes]
    kernel(*_points(), *options, *out)
    return out


@pytest.mark.parametrize("method", sorted(DRIVERS))
def test_threaded_and_serial_drivers_write_the_same_bits_at_every_point(method):
    module, name, _, options, dtypes = DRIVERS[method]
    threaded = _run(getattr(module, name), dtypes, options)
    serial = _run(getattr(module, name + "_serial"), dtypes, options)
    for a, b in zip(threaded, serial):
        assert a.tobytes() == b.tobytes()
    regime = serial[0]
    assert not np.any(regime == 99)                     # every point was visited
    for x in serial[1:]:
        assert not np.any(x == 12345.0) and not np.any(x == 99)
    invalid = np.zeros(N, bool)
    invalid[::37] = True
    np.testing.assert_array_equal(regime == INVALID, invalid)


def test_block_order_scatters_each_block_once():
    # multiples of the first candidate strides force the later ones
    for nblocks in [*range(1, 200), 7919, 2 * 7919, 7919 * 104729, 7919 * 104729 * 1299709]:
        stride = _batch.block_order(nblocks)
        assert math.gcd(stride, nblocks) == 1, nblocks
        if nblocks < 10_000:
            order = (np.arange(nblocks) * stride) % nblocks
            np.testing.assert_array_equal(np.sort(order), np.arange(nblocks))


@pytest.mark.parametrize("method", sorted(DRIVERS))
def test_drivers_are_cacheable_and_named_by_their_block(method):
    module, name, block, _, _ = DRIVERS[method]
    params = list(inspect.signature(block.py_func).parameters)[1:]
    for driver in (getattr(module, name), getattr(module, name + "_serial")):
        assert driver.py_func.__closure__ is None
        assert inspect.getfile(driver.py_func) == inspect.getfile(block.py_func)
        assert list(inspect.signature(driver.py_func).parameters) == params
        assert type(driver._cache).__name__ == "FunctionCache"     # cache=True took effect


@njit
def _toy_block(b, x, out):
    lo, hi = _batch.block_span(b, out.size)
    for i in range(lo, hi):
        out[i] = 2.0 * _batch.pick(x, i)


@njit
def _toy_block_reserved(b, stride, out):
    pass


def test_factory_drivers_of_a_toy_block():
    threaded, serial = _batch.batch_functions(_toy_block, "toy_batch", "Doubles x.", size="out")
    x = np.arange(150.0)
    for driver in (threaded, serial):
        out = np.full(150, np.nan)
        driver(x, out)
        np.testing.assert_array_equal(out, 2.0 * x)
        out = np.full(150, np.nan)
        driver(np.array([3.0]), out)                # a constant as a length-1 array
        np.testing.assert_array_equal(out, np.full(150, 6.0))
    assert serial.__name__ == "toy_batch_serial" and threaded.__doc__ == "Doubles x."


def test_factory_rejects_bad_arguments():
    with pytest.raises(ValueError, match=r"size must name a parameter of _toy_block, "
                                         r"got size='regime'"):
        _batch.batch_functions(_toy_block, "toy_batch", "")
    with pytest.raises(ValueError, match=r"parameters named \['stride'\]"):
        _batch.batch_functions(_toy_block_reserved, "toy_batch", "", size="out")
