"""Grid sweeps of Eq. 9 into labelled xarray Datasets (eager, or lazy with dask).

Every parameter given as a 1-D array becomes a dimension named after it; scalars
become scalar coordinates. Dimensions always come in the order of :data:`DIM_ORDER`
(D last, so that points sharing (sigma1, c, J, r) are adjacent and the kernels
reuse F's critical points along D).

A :class:`SweepPlan` is a validated sweep: its axes, methods, options and outputs, the
lazy template of its result, and the computation of any block of its grid. :func:`sweep`
runs one whole (eager) or hands its blocks to dask (lazy); the checkpointed sweeps of
:mod:`kinkmap.checkpoint` run one chunk by chunk through the same plan.
"""

from __future__ import annotations

import inspect
import itertools
import math
import warnings
from collections.abc import Mapping

import numpy as np
import xarray as xr

from . import checks, variables
from ._version import __version__
from .estimate import MEMORY_FRACTION  # noqa: F401 (old home)
from .grids import LazyAxis, axis_values
from .io import mark_job
from .checks import KinkmapTypeError, suggest
from .model import validate_model
from .parameters import DIM_ORDER, MODEL_PARAMETERS, SALT_PARAMETERS  # noqa: F401 (budget's)
from .progress import close_progress, progress_callback
from .routes import SLAB, checked_plan
from .salt import SaltLaw, SaltModel
from .solvers import COMMON_OUTPUTS, METHODS, get_method
from .text import history_line, points_text, shape_text
from .units import PhysicalScene

__all__ = ["sweep", "SweepPlan", "DIM_ORDER", "SALT_PARAMETERS"]

# DIM_ORDER, MODEL_PARAMETERS, SALT_PARAMETERS: the parameter registry's (kinkmap.parameters;
# a salt law defined later adds its own parameters to them)

_RUN_ONLY = {"chunks": "chunks say how to run a sweep, not what it computes",
             "progress": "progress says how to report a sweep, not what it computes"}


MAX_CHUNK = 2 ** 62      # chunk sizes beyond any grid (dask takes the whole dimension)
NEGATIVE_SIGMA = ("allow", "error")    # what an eta sweep does where the law gives sigma < 0


def _methods(method):
    names = checks.names("method", method, one="a method name")
    if not names:
        raise ValueError("method is an empty list; give one or more of " + ", ".join(METHODS))
    if len(set(names)) != len(names):
        raise ValueError(f"method lists a method twice: {names!r}")
    return [get_method(n) for n in names]


def _split_options(methods, options):
    """Each option goes to the listed methods that know it; unknown ones raise."""
    per = {m.name: {} for m in methods}
    for key, value in options.items():
        takers = [m for m in methods if key in m.options]
        if not takers:
            known = sorted({k for m in methods for k in m.options} | set(SALT_PARAMETERS))
            raise KinkmapTypeError(f"unknown option {key!r} for method(s) "
                             f"{', '.join(m.name for m in methods)}{suggest(key, known)}; "
                             f"valid options: {', '.join(known)}")
        for m in takers:
            per[m.name][key] = value
    return {m.name: m.check_options(per[m.name]) for m in methods}


def _outputs(methods, outputs):
    valid = set(COMMON_OUTPUTS)
    for m in methods:
        valid |= set(m.extra_outputs)
    if outputs is None:
        return list(dict.fromkeys(o for m in methods for o in m.default_outputs))
    wanted = checks.names("outputs", outputs, one="an output name")
    if not wanted:
        raise ValueError("outputs is empty; name at least one of " + ", ".join(sorted(valid)))
    for name in wanted:
        if name not in valid:
            raise ValueError(f"unknown output {name!r}{suggest(name, valid)}; "
                             f"valid outputs: {', '.join(sorted(valid))}")
    return list(dict.fromkeys(wanted))


class SweepPlan:
    """A validated sweep of Eq. 9: its grid, methods, options and outputs.

    Built from the keyword arguments of :func:`kinkmap.sweep` (without ``chunks`` and
    ``progress``, which say how to run it); every check of :func:`kinkmap.sweep` runs
    here, so a plan that exists is one that can be computed.

    Attributes
    ----------
    dims : list of str
        The swept dimensions, in :data:`DIM_ORDER`.
    shape : tuple of int
        Their sizes.
    size : int
        Points in the grid.
    values : dict
        Every parameter: a 1-D float64 array (swept) or a float (scalar).
    methods : list of kinkmap.solvers.Method
    options : dict
        ``{method name: {option: value}}``, defaults filled in.
    outputs : list of str
        The outputs computed for each method (base names).
    salt : SaltModel or None
        The salt model of an ``eta`` sweep (with its scalar salt parameters applied).

    Examples
    --------
    >>> plan = SweepPlan(D=[0.2, 0.5, 0.8], sigma1=[1e-3, 1e-2], c=0.01)
    >>> plan.dims, plan.shape, plan.output_names()[:2]
    (['sigma1', 'D'], (2, 3), ['regime', 'kink'])
    >>> plan.compute_block({"sigma1": np.array([1e-3]), "D": np.array([0.5])})["kink"]
    array([[False]])
    """

    @checks.checked
    def __init__(self, *, D, sigma1=None, eta=None, salt=None, c=0.0, J=0.0, r=None,
                 method="exact", outputs=None, negative_sigma="allow", physical=None,
                 **options):
        for key, why in _RUN_ONLY.items():
            if key in options:
                raise ValueError(f"a sweep plan takes no {key!r}: {why}")
        # a misspelt named parameter ("sigma" for "sigma1"), not an option or salt axis
        option_names = sorted({k for m in METHODS.values() for k in m.options})
        checks.keywords("sweep", options, list(inspect.signature(sweep).parameters)[:-1],
                        [*option_names, *SALT_PARAMETERS], near_only=False,
                        options_text=f"the methods' options ({', '.join(option_names)}) and "
                                     f"salt parameters ({', '.join(SALT_PARAMETERS)})")
        salt_axes = {k: options.pop(k) for k in list(options) if k in SALT_PARAMETERS}
        if sigma1 is None and eta is None:
            raise ValueError("give sigma1 (the interfacial factor) or eta (a concentration, "
                             "with salt=SaltModel(...))")
        if sigma1 is not None and eta is not None:
            raise ValueError("give either sigma1 or eta, not both (eta is mapped to sigma1 by "
                             "the salt model, Eq. 12)")
        if eta is not None and salt is None and not salt_axes:
            raise ValueError("eta needs a salt model: pass salt=kinkmap.SaltModel(...) "
                             "(its defaults are illustrative)")
        if salt_axes and eta is None:
            raise ValueError(f"salt parameter(s) {', '.join(salt_axes)} given without eta")
        if salt is not None and not isinstance(salt, SaltLaw):
            raise KinkmapTypeError("salt must be a kinkmap salt model (a SaltLaw: SaltModel, "
                                   f"LinearSalt, TableSalt, SeawaterSalt); {checks.got('salt', salt)}")
        checks.name("negative_sigma", negative_sigma, NEGATIVE_SIGMA)
        if negative_sigma != "allow" and eta is None:
            raise ValueError("negative_sigma applies to eta sweeps (a salt model's sigma); "
                             "this sweep gives sigma1")
        PhysicalScene.check_type(physical)
        if physical is not None:
            r, salt = physical.resolve(r, salt, need_salt=eta is not None)
        self.physical = physical
        r = 1.0 if r is None else r
        self.salt = salt if salt is not None else (SaltModel() if eta is not None else None)
        self._salt_base = self.salt
        self.methods = _methods(method)
        self.options = _split_options(self.methods, options)
        self.outputs = _outputs(self.methods, outputs)
        given = {"D": D, "c": c, "J": J, "r": r, **salt_axes}
        given["sigma1" if eta is None else "eta"] = sigma1 if eta is None else eta
        # an axis asked for as {start, stop, num, spacing} is known by that, not by values
        # that may differ in the last bit on another CPU (job keys, fingerprints)
        self.axis_specs = {k: v.spec() for k, v in given.items()
                           if isinstance(v, LazyAxis) and v.spec() is not None}
        values = {k: axis_values(k, v) for k, v in given.items()}
        # scalars outside the domain are user errors; array points outside are 'invalid'
        scal = {k: v for k, v in values.items() if np.ndim(v) == 0}
        validate_model(scal.get("sigma1", 0.0), scal.get("c", 0.0), scal.get("J", 0.0),
                       scal.get("r", 1.0))
        if "eta" in values and np.any(np.asarray(values["eta"]) < 0):
            raise ValueError(f"eta must be >= 0 (mol/L), got min {np.min(values['eta'])!r}")
        self._salt_scalars = {}
        if salt_axes:
            probe = {k: (v if np.ndim(v) == 0 else v[0]) for k, v in salt_axes.items()}
            for k, v in salt_axes.items():        # every swept value must make a valid model
                for x in np.atleast_1d(v):
                    self.salt.with_parameters(**{**probe, k: float(x)})
            self._salt_scalars = {k: float(v) for k, v in values.items()
                                  if k in SALT_PARAMETERS and np.ndim(v) == 0}
            self.salt = self.salt.with_parameters(**self._salt_scalars)
        self.dims = [d for d in DIM_ORDER if d in values and np.ndim(values[d]) == 1]
        self.values = values
        self.shape = tuple(values[d].size for d in self.dims)
        self.size = math.prod(int(n) for n in self.shape)
        self.negative_sigma = negative_sigma
        if "eta" in values:
            # eta outside a law's range (a table's ends, seawater's 40 g/kg) and, if asked,
            # sigma < 0 fail here, not inside a lazy compute
            self._check_salt_axes()
        single = len(self.methods) == 1
        # (method, output, variable name) of every computed variable
        self._triples = [(m, o, variables.variable_name(o, m.name, single))
                         for m in self.methods for o in self.outputs if o in m.outputs]

    def __repr__(self) -> str:
        """What the plan computes, in four lines: the grid (``sigma1 8 x D 10 = 80
        points``) and the scalar parameters; the methods with their options; the
        outputs; the salt law (its label, or none)."""
        grid = shape_text(dict(zip(self.dims, self.shape)), thousands=True)
        if self.dims:
            grid += f" = {points_text(self.size)}"
        scalars = ", ".join(f"{k}={float(v):.6g}" for k, v in self.values.items()
                            if np.ndim(v) == 0)
        methods = ", ".join(
            m.name + (" (" + ", ".join(f"{k}={v!r}" for k, v in self.options[m.name].items())
                      + ")" if self.options[m.name] else "") for m in self.methods)
        salt = "none" if self.salt is None else self.salt.label()
        pad = " " * len("SweepPlan(")
        return (f"SweepPlan({grid}{' at ' + scalars if scalars else ''};\n"
                f"{pad}methods {methods};\n{pad}outputs {', '.join(self.outputs)};\n"
                f"{pad}salt: {salt})")

    @classmethod
    def from_kwargs(cls, kwargs: Mapping) -> "SweepPlan":
        """The plan of ``kinkmap.sweep(**kwargs)`` (``kwargs`` without chunks/progress)."""
        if not isinstance(kwargs, Mapping):
            raise KinkmapTypeError(f"sweep keyword arguments must be a mapping, got "
                                   f"{type(kwargs).__name__}")
        for key in kwargs:
            if not isinstance(key, str):
                raise KinkmapTypeError(f"sweep keyword arguments must have str keys, got "
                                       f"{key!r}")
        if "D" not in kwargs:
            raise ValueError("D (the initial curvature(s) kappa(0)) is required")
        return cls(**kwargs)

    # -- what the result holds ---------------------------------------------------------

    def output_names(self) -> list[str]:
        """Names of the result's data variables, in order."""
        return [v for _, _, v in self._triples] + [n for n, _ in self._comparisons()]

    def dtypes(self) -> dict[str, np.dtype]:
        """{data variable: dtype} of the result."""
        return {v: variables.dtype_of(v) for v in self.output_names()}

    def coords(self) -> dict:
        """The result's coordinates (swept and scalar) with their attributes."""
        import pandas as pd

        out = {}
        for name, v in self.values.items():
            attrs = variables.attrs_for(name)
            # a swept axis as a pandas Index sharing the plan's values: xarray (with
            # pandas >= 3) would otherwise copy it into its index
            out[name] = (name, pd.Index(v, copy=False), attrs) if np.ndim(v) == 1 \
                else ((), v, attrs)
        return out

    def attrs(self) -> dict:
        """The result's global attributes (methods, options, salt model, history)."""
        attrs = {
            "title": "kinkmap kink phase map (Eq. 9 of Wang et al. 2016, Genet. Mol. Res. 15(2))",
            "Conventions": "CF-1.8",
            "comment": variables.LENGTH_UNIT_NOTE,
            "kinkmap_format": "kinkmap-map",
            "kinkmap_format_version": 1,
            "kinkmap_version": __version__,
            "methods": " ".join(m.name for m in self.methods),
            "dims_order": " ".join(self.dims),
            "history": history_line("sweep", self.values, "method=" + ",".join(
                m.name for m in self.methods)),
        }
        for m in self.methods:
            attrs.update(m.option_attrs(self.options[m.name]))
        if self.physical is not None:
            attrs.update(self.physical.attrs())
        if self.salt is not None:
            attrs.update(self.salt.attrs())
            swept = [d for d in self.dims if d in SALT_PARAMETERS]
            if swept:
                attrs["salt_swept_parameters"] = " ".join(swept)   # their salt_* attrs: see coords
        if "eta" in self.values:
            # counted one salt model at a time: memory of one eta axis, not of the grid
            eta = np.atleast_1d(np.asarray(self.values["eta"], dtype=float))
            full = {d: self.values[d] for d in self.dims}
            negative = combos = 0
            for _, model in self._salt_models(full):
                negative += int(np.count_nonzero(model.sigma1(eta) < 0.0))
                combos += 1
            attrs["sigma_negative_points"] = negative * (self.size // (combos * eta.size))
        return attrs

    def variable_attrs(self, var: str) -> dict:
        """Attributes of data variable `var` (those of the registry, for its method)."""
        return variables.attrs_for(var, method=self.methods[0].name)

    def template(self) -> xr.Dataset:
        """The lazy result (``sweep(..., chunks={})``): coordinates, attributes and one dask
        block per variable; nothing is computed until it is."""
        return self._lazy({}, self.coords(), self.attrs())

    def normalise_chunks(self, chunks) -> dict[str, int]:
        """``chunks`` (an int, or {dimension: size}) as {swept dimension: size}.

        Raises
        ------
        kinkmap.checks.KinkmapTypeError
            If `chunks` is not an int or a mapping of dimension names to ints.
        ValueError
            For a size < 1 or a dimension that is not swept.
        """
        if isinstance(chunks, (int, np.integer)) and not isinstance(chunks, (bool, np.bool_)):
            n = checks.count("chunks", chunks, maximum=MAX_CHUNK)
            return {d: n for d in self.dims}
        if not isinstance(chunks, Mapping):
            raise KinkmapTypeError(f"chunks must be an int or a dict of dimension sizes; "
                                   f"{checks.got('chunks', chunks)}")
        out = {}
        for d, size in chunks.items():
            if d not in self.dims:
                raise ValueError(f"chunks names {d!r}, which is not a swept dimension "
                                 f"(swept: {', '.join(self.dims) or 'none'})")
            out[d] = checks.count(f"chunks[{d!r}]", size, maximum=MAX_CHUNK)
        return out

    # -- computing ------------------------------------------------------------------------

    def compute_block(self, block_values: Mapping, parallel: bool = True,
                      progress=None) -> dict[str, np.ndarray]:
        """Every output on one block of the grid.

        The kernels run on slabs of at most :data:`SLAB` points, whose parameters are
        gathered slab by slab, and write into arrays of the block's size allocated once:
        the memory is :meth:`bytes_per_point` per point of the block plus
        :meth:`scratch_bytes`, whatever the block's size.

        Parameters
        ----------
        block_values : mapping
            {swept dimension: 1-D array}, a contiguous piece of each axis.
        parallel : bool, default True
            Run the kernels' thread pool (False inside dask tasks, which own the cores).
        progress : callable, optional
            ``progress(done, total, method)`` between slabs of :data:`SLAB` points.

        Returns
        -------
        dict
            {data variable: array of the block's shape}; the values are bitwise those of
            the same points in any other block or in the whole grid.
        """
        params = self._block_params(block_values)
        shape = tuple(np.size(block_values[d]) for d in self.dims)
        n = math.prod(int(k) for k in shape)

        def inputs(start, stop):
            return _gather(params, shape, np.arange(start, stop, dtype=np.intp))
        out = self._evaluate(inputs, n, parallel, progress)
        return {v: a.reshape(shape) for v, a in out.items()}

    def compute_points(self, flat_index, parallel: bool = True) -> dict[str, np.ndarray]:
        """Every output at chosen points of the grid (a pilot of the real grid's points).

        Parameters
        ----------
        flat_index : 1-D array of int
            Indices into the grid in C order (``numpy.ravel_multi_index`` of the
            points' indices along :attr:`dims`), each in ``[0, size)``.
        parallel : bool, default True
            Run the kernels' thread pool.

        Returns
        -------
        dict
            {data variable: 1-D array}, the values at those points, bitwise those of the
            same points in the whole grid.
        """
        flat = np.asarray(flat_index, dtype=np.intp).ravel()
        if flat.size and (flat.min() < 0 or flat.max() >= self.size):
            raise ValueError(f"flat_index must lie in [0, {self.size}), got "
                             f"[{flat.min()}, {flat.max()}]")
        params = []
        for k in ("D", "sigma1", "c", "J", "r"):
            if k == "sigma1" and "eta" in self.values:
                continue                    # from eta by Eq. 12, point by point
            v = np.asarray(self.values[k], dtype=float)
            params.append(v.reshape([v.size if k == d else 1 for d in self.dims])
                          if k in self.dims else v.reshape(1))

        def inputs(start, stop):
            sel = flat[start:stop]
            got = _gather(params, self.shape, sel)
            if "eta" in self.values:
                got.insert(1, self._sigma1_at(np.unravel_index(sel, self.shape)))
            return got
        return self._evaluate(inputs, flat.size, parallel, None)

    def bytes_per_point(self) -> int:
        """Bytes an eager sweep holds per grid point: every array the kernels fill (the
        outputs, and the ones needed for error estimates and method comparisons) and the
        comparisons, at their dtypes. The result's own bytes per point are
        :meth:`output_bytes_per_point`; kernel inputs and scratch are per slab
        (:meth:`scratch_bytes`), not per point."""
        held = sum(variables.dtype_of(o).itemsize for _, need in self._computed() for o in need)
        return held + sum(variables.dtype_of(v).itemsize for v, _ in self._comparisons())

    def output_bytes_per_point(self) -> int:
        """Bytes per grid point of the result's data variables (uncompressed)."""
        return sum(d.itemsize for d in self.dtypes().values())

    def scratch_bytes(self, points: int | None = None) -> int:
        """Bytes of kernel inputs and scratch while a block of `points` points (default a
        whole slab) is computed: at most :data:`SLAB` points are in flight at a time."""
        n = SLAB if points is None else max(1, min(int(points), SLAB))
        ndim = max(len(self.dims), 1)
        # 5 gathered float64 inputs, the index arrays (arange + one per dimension), and a
        # method's own result arrays before they are copied (int8 + 6 float64 + bool)
        return n * (5 * 8 + 8 * (ndim + 1) + 1 + 6 * 8 + 1)

    def _computed(self):
        """[(method, [outputs its kernel fills])]: what the sweep holds per method."""
        comparisons = self._comparisons()
        out = []
        for m in self.methods:
            need = {o for mm, o, _ in self._triples if mm is m}
            need |= {kind for _, (kind, name, ref) in comparisons if m.name in (name, ref)}
            if "rel_error" in need:
                # the error estimate of the period or s_kink quadrature: without them it
                # would read 0 and depend on which other outputs were asked for
                need |= {"omega", "s_kink"}
            out.append((m, [o for o in m.outputs if o in need]))
        return out

    def _block_params(self, block_values):
        """D, sigma1, c, J, r over a block, each broadcastable to its shape (length 1
        along the dimensions it does not vary on)."""
        ndim = len(self.dims)
        grids = {}
        for name, v in self.values.items():
            if name in self.dims:
                shape = [1] * ndim
                piece = np.asarray(block_values[name], dtype=float)
                shape[self.dims.index(name)] = piece.size
                grids[name] = piece.reshape(shape)
            else:
                grids[name] = np.asarray(v, dtype=float).reshape([1] * ndim)
        sigma1 = self._sigma1_grid(block_values) if "eta" in grids else grids["sigma1"]
        return [grids["D"], sigma1, grids["c"], grids["J"], grids["r"]]

    def _evaluate(self, inputs, n, parallel, progress):
        """{data variable: 1-D array of n points}, the kernels run slab by slab on
        ``inputs(start, stop)`` (the five kernel parameters at points start..stop-1)."""
        results = {}
        for m, need in self._computed():
            held = {}
            for start in range(0, n, SLAB):
                stop = min(n, start + SLAB)
                res = m.compute(*inputs(start, stop), outputs=need,
                                options=self.options[m.name], parallel=parallel)
                for o in need:
                    arr = held.get(o)
                    if arr is None:
                        arr = held[o] = np.empty(n, dtype=res[o].dtype)
                    arr[start:stop] = res[o]
                del res
                if progress is not None:
                    progress(stop, n, m.name)
            results[m.name] = held
        out = {}
        for m, o, var in self._triples:
            out[var] = results[m.name][o]
        for var, (kind, name, ref) in self._comparisons():
            if kind == "omega":
                a, b = results[name]["omega"], results[ref]["omega"]
                diff = np.empty(n)
                with np.errstate(invalid="ignore", divide="ignore"):
                    np.subtract(a, b, out=diff)
                    np.divide(diff, b, out=diff)
                out[var] = diff
            else:
                out[var] = np.not_equal(results[name]["kink"], results[ref]["kink"])
        return out

    # -- internals ------------------------------------------------------------------------

    def _comparisons(self):
        """(variable, (kind, method, reference)) for the differences against the reference
        method (the exact one, else the first listed)."""
        if len(self.methods) < 2:
            return []
        ref = next((m for m in self.methods if m.is_reference), self.methods[0]).name
        out = []
        for m in self.methods:
            if m.name == ref:
                continue
            if "omega" in self.outputs:
                out.append((variables.variable_name("omega_rel_error", m.name, False),
                            ("omega", m.name, ref)))
            if "kink" in self.outputs:
                out.append((variables.variable_name("kink_mismatch", m.name, False),
                            ("kink", m.name, ref)))
        return out

    def _salt_models(self, values):
        """(index, model) for every point of the swept salt parameters in ``values``."""
        salt_dims = [d for d in self.dims if d in SALT_PARAMETERS]
        for idx in itertools.product(*[range(np.size(values[d])) for d in salt_dims]):
            # from the model as given, so that e.g. a fixed A stays fixed while T is swept
            yield idx, self._salt_base.with_parameters(
                **{**self._salt_scalars,
                   **{d: float(values[d][i]) for d, i in zip(salt_dims, idx)}})

    def _check_salt_axes(self):
        eta = np.atleast_1d(np.asarray(self.values["eta"], dtype=float))
        full = {d: self.values[d] for d in self.dims}
        for idx, model in self._salt_models(full):
            model.sigma(eta)          # ValueError naming an eta outside the law's range
            if self.negative_sigma == "error":
                model.check_sigma_positive(eta)

    def _sigma1_grid(self, values):
        """sigma1 from eta by Eq. 12 over the (salt parameters, eta) part of the grid.

        ``values`` maps swept dims to their (block of) coordinates. The result has the
        grid's number of dimensions, with length 1 along every dimension Eq. 12 ignores.
        """
        ndim = len(self.dims)
        salt_dims = [d for d in self.dims if d in SALT_PARAMETERS]
        shape = [1] * ndim
        for d in salt_dims + (["eta"] if "eta" in self.dims else []):
            shape[self.dims.index(d)] = np.size(values[d])
        eta = np.asarray(values["eta"] if "eta" in self.dims else self.values["eta"], dtype=float)
        eta_shape = [1] * ndim
        if "eta" in self.dims:
            eta_shape[self.dims.index("eta")] = eta.size
        eta = eta.reshape(eta_shape)
        out = np.empty(shape)
        for idx, model in self._salt_models(values):
            sel = [slice(None)] * ndim
            for d, i in zip(salt_dims, idx):
                sel[self.dims.index(d)] = slice(i, i + 1)
            out[tuple(sel)] = np.broadcast_to(model.sigma1(eta), out[tuple(sel)].shape)
        return out


    def _sigma1_at(self, index):
        """sigma1 from eta by Eq. 12 at the grid points of `index` (one index array per
        dimension, as ``numpy.unravel_index`` gives): the values of :meth:`_sigma1_grid`
        there, one salt model per distinct combination of swept salt parameters."""
        n = np.size(index[0]) if index else 1
        eta = np.asarray(self.values["eta"], dtype=float)
        eta = eta[index[self.dims.index("eta")]] if "eta" in self.dims else np.full(n, float(eta))
        salt_dims = [d for d in self.dims if d in SALT_PARAMETERS]
        if not salt_dims:
            return np.ascontiguousarray(self.salt.sigma1(eta), dtype=float)
        keys = np.stack([index[self.dims.index(d)] for d in salt_dims], axis=1)
        combos, which = np.unique(keys, axis=0, return_inverse=True)
        out = np.empty(n)
        for k, combo in enumerate(combos):
            sel = which.ravel() == k
            model = self._salt_base.with_parameters(
                **{**self._salt_scalars,
                   **{d: float(self.values[d][i]) for d, i in zip(salt_dims, combo)}})
            out[sel] = model.sigma1(eta[sel])
        return out

    def _lazy(self, chunks, coords, attrs):
        import dask.array as da

        names = self.output_names()
        dtypes = self.dtypes()
        dim_chunks = tuple(chunks.get(d, self.values[d].size) for d in self.dims)
        # one dask array per swept coordinate, blocked like the result
        # (read through _Source: dask.array.from_array copies a numpy array it is given)
        axes = [da.from_array(_Source(np.asarray(self.values[d])), chunks=(cs,), name=False,
                              asarray=True, meta=np.empty((0,), float))
                for d, cs in zip(self.dims, dim_chunks)]

        ndim = len(self.dims)
        index = "".join(chr(ord("a") + i) for i in range(ndim))
        args = []
        for i, ax in enumerate(axes):
            args += [ax, index[i]]
        # One task per block runs the kernels once and returns every variable (a dict of
        # arrays, like dask's own multi-output gufuncs); each variable picks its array.
        with warnings.catch_warnings():
            # the outer product of the coordinate axes is the point: no PerformanceWarning
            warnings.simplefilter("ignore", da.PerformanceWarning)
            blocks = da.blockwise(_block_kernel, index, *args, plan=self, dtype=object,
                                  concatenate=True, meta=np.empty((0,) * ndim, object))
        data = {}
        for v in names:
            arr = da.blockwise(_pick, index, blocks, index, var=v, dtype=dtypes[v],
                               meta=np.empty((0,) * ndim, dtypes[v]))
            data[v] = (self.dims, arr, self.variable_attrs(v))
        return mark_job(xr.Dataset(data, coords=coords, attrs=attrs), axes=self.axis_specs)


def _gather(params, shape, flat):
    """Each kernel parameter (an array broadcastable to `shape`) at the grid points with
    C-order indices `flat`: a contiguous float64 array, or a length-1 one for a parameter
    constant over the grid."""
    idx = None
    out = []
    for g in params:
        if g.size == 1:
            out.append(np.ascontiguousarray(g, dtype=float).reshape(1))
            continue
        if idx is None:
            idx = np.unravel_index(flat, shape)
        out.append(np.ascontiguousarray(g[tuple(i if n > 1 else 0 for i, n in zip(idx, g.shape))],
                                        dtype=float))
    return out


class _Source:
    """A read-only view of a coordinate array for dask.array.from_array, which copies
    whatever has a ``copy`` method: the axis is then held once, not twice."""

    def __init__(self, values: np.ndarray):
        self._values = values
        self.shape, self.dtype, self.ndim = values.shape, values.dtype, values.ndim

    def __getitem__(self, key):
        return self._values[key]


def _block_kernel(*pieces, plan):
    blocks = {d: np.asarray(p).ravel() for d, p in zip(plan.dims, pieces)}
    return plan.compute_block(blocks, parallel=False)


def _pick(block, var):
    return block[var]


@checks.checked
def sweep(*, D, sigma1=None, eta=None, salt=None, c=0.0, J=0.0, r=None, method="exact",
          outputs=None, negative_sigma="allow", physical=None, chunks=None, progress=None,
          **options) -> xr.Dataset:
    """Solve Eq. 9 on a grid of parameters.

    Parameters
    ----------
    D : float or 1-D array
        Initial curvature(s) kappa(0); points with |D| >= 1/r or D = 0 are ``invalid``.
    sigma1 : float or 1-D array, optional
        Interfacial factor sigma/A (1/l^3, l the scene's length unit).
    eta : float or 1-D array, optional
        Salt concentration (mol/L), mapped to sigma1 by ``salt`` (Eq. 12). Exactly one of
        ``sigma1`` and ``eta`` is given.
    salt : SaltLaw, optional
        The salt model for ``eta``: any :class:`kinkmap.SaltLaw` (``SaltModel``,
        ``LinearSalt``, ``TableSalt``, ``SeawaterSalt``; default ``SaltModel()``,
        illustrative values). Its scalar parameters may also be swept: ``sigma0=[...]``
        etc. as keywords, each one of ``salt.scalar_parameters()`` (others raise). Every
        eta must lie in the model's range (``salt.eta_valid``): checked here, before any
        computation.
    c, J, r : float or 1-D array
        Model parameters; swept values outside the domain (J < 0, r <= 0) give
        ``invalid`` points, scalars outside it raise. r defaults to 1 (or to the
        physical scene's radius / length_unit).
    method : str or list of str
        ``"exact"``, ``"rk4"``, ``"ebm"`` or a list; with a list each variable is
        suffixed by the method's name, and ``omega_rel_error_<m>`` and
        ``kink_mismatch_<m>`` compare each method with ``exact`` (with the
        first listed method when exact is not in the list).
    outputs : list of str, optional
        Variables wanted (default: regime, kink, omega, s_kink, kappa_max, kappa_min, and
        ebm_status for ebm). Only what they need is computed: without omega/period
        no period quadrature, without s_kink no kink arclength.
    negative_sigma : {"allow", "error"}
        What an ``eta`` sweep does where the salt law gives sigma < 0 (Eq. 12 with a
        large positive surface excess): ``"allow"`` (default) computes those points,
        since Eq. 9 stays defined and only the traction's sign reverses, and counts them
        in ``sigma_negative_points``; ``"error"`` raises ValueError naming the first
        such eta.
    physical : kinkmap.units.PhysicalScene, optional
        The physical setting the dimensionless values come from (radius, length unit,
        A or L_p, temperature): its SI values and the numbers used (``physical_r``,
        ``physical_sigma1_per_N_per_m``) are stored in the map's attributes; r defaults
        to its radius / length_unit, and a salt model must share its temperature, A and
        l (without ``salt``, an eta sweep uses ``SaltModel(**physical.salt_mechanics())``).
    chunks : int or dict, optional
        Chunk sizes per dimension: the result is lazy (dask), computed chunk by chunk
        with the kernels run single-threaded inside each dask task.
    progress : callable or bool, optional
        ``progress(done, total, method)`` called between slabs of an eager sweep, or
        True for a ``tqdm.auto`` bar (:class:`kinkmap.progress.TqdmBar`: the widget in a
        notebook). Nothing is drawn otherwise.
    **options
        Method options, as each method declares them in ``METHODS[name].options`` (exact
        ``rtol``; rk4 ``h``, ``s_max``; ebm ``variant``), and swept
        salt-model parameters (each of ``salt.scalar_parameters()``: ``sigma0``,
        ``gamma_max``, ``increment``, ``temperature``, ``K``, ``density``, ``molar_mass``,
        ``bending_stiffness``, ``persistence_length``, ``length_unit``). A = k_B T L_p is
        kept consistent: a given A fixes A (L_p follows), otherwise a given T or L_p
        recomputes A from L_p.

    Raises
    ------
    kinkmap.checks.KinkmapTypeError
        For an argument of the wrong type (a number must be an int, a float or a numpy
        scalar, an axis an array of them: ``c="0.01"`` is refused, as by :func:`orbit`;
        a method or output a str; a salt a SaltLaw), or an unknown keyword (naming the
        closest parameter, option or salt parameter).
    ValueError
        For a value outside what is allowed, naming the parameter, its value and the range.

    Returns
    -------
    xarray.Dataset
        Dimensions in the order ``r, J, c, <salt parameters>, sigma1 | eta, D`` (those
        swept); ``regime`` int8 with CF flags, ``kink`` bool, float64 outputs with units,
        and attributes recording methods, options, salt model, version and history. With
        ``eta``, ``sigma_negative_points`` counts the grid points where Eq. 12 gives
        sigma < 0, and ``salt_swept_parameters`` names swept salt parameters (their
        ``salt_*`` attributes are those of the model passed in; see the coordinates).

    Examples
    --------
    >>> import numpy as np, kinkmap
    >>> ds = kinkmap.sweep(D=np.linspace(0.05, 0.95, 10), sigma1=np.geomspace(1e-4, 1, 8),
    ...                    c=0.01, outputs=["kink"])
    >>> ds.kink.dims
    ('sigma1', 'D')
    """
    progress = progress_callback("progress", progress)
    kwargs = dict(D=D, sigma1=sigma1, eta=eta, salt=salt, c=c, J=J, r=r, method=method,
                  outputs=outputs, negative_sigma=negative_sigma, physical=physical,
                  **options)
    # kinkmap.budget.BudgetError (a ValueError) before anything of the grid's size is made
    plan, _ = checked_plan(kwargs, plan_type=SweepPlan, axes=DIM_ORDER, chunks=chunks)
    if chunks is not None:
        return plan._lazy(plan.normalise_chunks(chunks), plan.coords(), plan.attrs())
    attrs = plan.attrs()
    blocks = {d: np.asarray(plan.values[d]) for d in plan.dims}
    try:
        data = plan.compute_block(blocks, parallel=True, progress=progress)
    finally:
        close_progress(progress)
    out = {v: (plan.dims, data[v], plan.variable_attrs(v)) for v in plan.output_names()}
    return mark_job(xr.Dataset(out, coords=plan.coords(), attrs=attrs), axes=plan.axis_specs)
