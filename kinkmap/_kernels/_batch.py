"""Batches of points: blocking, scattering, and the factory of every method's drivers.

A method supplies one block kernel, ``block(b, <inputs>, <outputs>)``, that computes
the points ``b * BLOCK ...`` of flat arrays (a parameter constant over the batch may be
a length-1 array, read through :func:`pick`). :func:`batch_functions` makes from it the
two drivers every method has:

* ``NAME(<inputs>, <outputs>)``: all blocks over Numba's threads (``prange``), in the
  scattered order of :func:`block_order`;
* ``NAME_serial(<inputs>, <outputs>)``: all blocks in order on the calling thread (for
  dask workers, which own the cores).

Both take the block kernel's own parameters after ``b``, by name, and are cached
(``cache=True``) like every kernel.

Why the drivers are generated from source rather than made by a closure
-----------------------------------------------------------------------
A jitted closure over the block kernel does not cache across processes: Numba keys a
cached closure on the pickled contents of its cells, and a dispatcher pickles with a
UUID drawn anew in each process (numba/numba#6264, #2065). Every process would miss the
cache, compile the driver again at its first call and leave one more ``.nbc`` file in
``__pycache__``. :func:`batch_functions` therefore writes each driver's
source from one template (:data:`_PARALLEL`, :data:`_SERIAL`), with the block kernel's
parameter names, compiles it with the block kernel as a global (no closure, so the
cache key is the bytecode alone) and jits it.

Numba finds a function's cache by the file its code names, and discards it when that
file changes; it does not notice changes to other files (numba's "Cache limitations").
The generated code names the block kernel's file (``_exact.py`` for the exact
drivers): editing a method's module recompiles its drivers, and their cache files sit
with the module's own (``__pycache__/_exact.exact_batch-<line>.py*.nbi``). Line
numbers of a driver's code start at the line of the :func:`batch_functions` call that
made it. As for every cached Numba function, an edit in a module that others import
(``_model``, ``_classify``, this one) reaches the cached functions of the importing
modules only once their cache is cleared (delete ``kinkmap/_kernels/__pycache__``).
"""

import inspect
import math

from numba import njit, prange

from ._model import JIT

BLOCK = 64                    # points per block: the unit of scheduling over threads
PARALLEL_JIT = dict(JIT, parallel=True)

# The drivers, one template each; {params} are the block kernel's parameters after b and
# {size} the one whose length is the number of points.
_PARALLEL = '''\
def {name}({params}):
    nblocks = (({size}).size + BLOCK - 1) // BLOCK
    stride = block_order(nblocks)
    for jb in prange(nblocks):
        block((jb * stride) % nblocks, {params})
'''
_SERIAL = '''\
def {name}({params}):
    for b in range((({size}).size + BLOCK - 1) // BLOCK):
        block(b, {params})
'''


@njit(**JIT)
def pick(x, i):
    """x[i], or x[0] for a length-1 array (a parameter constant over the batch)."""
    return x[i] if x.size > 1 else x[0]


@njit(**JIT)
def params_at(i, D, sigma1, c, J, r):
    """The model parameters (D, sigma1, c, J, r) of point i (see :func:`pick`)."""
    return pick(D, i), pick(sigma1, i), pick(c, i), pick(J, i), pick(r, i)


@njit(**JIT)
def block_span(b, n):
    """First and one-past-last point of block b of a batch of n points."""
    return b * BLOCK, min(n, (b + 1) * BLOCK)


@njit(**JIT)
def block_order(nblocks):
    """A stride coprime to nblocks: blocks j -> (j * stride) % nblocks scatter over threads.

    prange hands each thread a contiguous range; scattering the blocks keeps the
    threads' loads equal when cheap kink points cluster in one part of the grid.
    """
    for stride in (7919, 104729, 1299709, 15485863):
        if math.gcd(stride, nblocks) == 1:
            return stride
    return 1


_RESERVED = frozenset({"b", "jb", "nblocks", "stride", "block", "block_order", "BLOCK",
                       "prange"})


def _driver(template, name, block, params, size, doc, line):
    """Compile ``template`` for ``block`` as the function ``name`` of the block's module."""
    py = block.py_func
    source = "\n" * (line - 1) + template.format(name=name, params=", ".join(params),
                                                 size=size)
    namespace = {"__name__": py.__module__, "BLOCK": BLOCK, "block_order": block_order,
                 "prange": prange, "block": block}
    exec(compile(source, py.__code__.co_filename, "exec"), namespace)
    func = namespace[name]
    func.__doc__ = doc
    return func


def batch_functions(block, name, doc, *, size="regime"):
    """The parallel and serial drivers of a method, made from its block kernel.

    Parameters
    ----------
    block : numba dispatcher
        ``block(b, ...)``: computes the points of block b (see :func:`block_span`) of
        flat arrays; its parameters after ``b`` become the drivers' parameters.
    name : str
        Name of the parallel driver; the serial one is ``name + "_serial"``.
    doc : str
        Docstring of the parallel driver (the serial one says it runs on one thread).
    size : str
        The parameter whose ``.size`` is the number of points (an output array).

    Returns
    -------
    (parallel, serial) : numba dispatchers
        Cached (``cache=True``); see the module docstring for why they are generated.
    """
    params = list(inspect.signature(block.py_func).parameters)[1:]
    if size not in params:
        raise ValueError(f"size must name a parameter of {block.py_func.__name__}, "
                         f"got size={size!r}; parameters: {params}")
    taken = _RESERVED.intersection(params)
    if taken:
        raise ValueError(f"{block.py_func.__name__} has parameters named {sorted(taken)}, "
                         f"which the driver templates use; rename them")
    caller = inspect.currentframe().f_back
    line = caller.f_lineno if caller is not None else 1
    serial_doc = f"As {name} on the calling thread only (for dask workers, which own the cores)."
    parallel = njit(**PARALLEL_JIT)(_driver(_PARALLEL, name, block, params, size, doc, line))
    serial = njit(**JIT)(_driver(_SERIAL, name + "_serial", block, params, size, serial_doc,
                                 line))
    return parallel, serial
