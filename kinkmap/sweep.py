"""Grid sweeps of Eq. 9 into labelled xarray Datasets (eager, or lazy with dask).

Every parameter given as a 1-D array becomes a dimension named after it; scalars
become scalar coordinates. Dimensions always come in the order of :data:`DIM_ORDER`
(D last, so that points sharing (sigma1, c, J, r) are adjacent and the kernels
reuse F's critical points along D).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings
from datetime import datetime, timezone

import numpy as np
import xarray as xr

from . import _codes
from ._version import __version__
from .model import validate_model
from .salt import SaltModel
from .solvers import COMMON_OUTPUTS, METHODS, _suggest, get_method

__all__ = ["sweep", "DIM_ORDER", "SALT_PARAMETERS", "VARIABLE_ATTRS", "COORD_ATTRS"]

SALT_PARAMETERS = ("sigma0", "gamma_max", "temperature", "K", "bending_stiffness",
                   "persistence_length", "length_unit")
MODEL_PARAMETERS = ("D", "sigma1", "c", "J", "r")
# Outer to inner. Exactly one of sigma1 / eta is given.
DIM_ORDER = ("r", "J", "c") + SALT_PARAMETERS + ("sigma1", "eta", "D")

_SCENE = "in the scene's length unit l (the seed's r = 1)"
COORD_ATTRS = {
    "D": {"long_name": "initial curvature kappa(0)", "units": "1", "scene_units": "1/l",
          "description": f"curvature {_SCENE}"},
    "sigma1": {"long_name": "interfacial factor sigma/A (Eq. 9)", "units": "1", "scene_units": "1/l^3"},
    "c": {"long_name": "integration constant c (Eq. 9)", "units": "1", "scene_units": "1/l^2"},
    "J": {"long_name": "integration constant J = kappa^2 (tau - m/2) (Eq. 9)", "units": "1",
          "scene_units": "1/l^3"},
    "r": {"long_name": "cross-section radius", "units": "1", "scene_units": "l"},
    "eta": {"long_name": "salt concentration (Eq. 12)", "units": "mol/L"},
    "sigma0": {"long_name": "interfacial tension of the pure solvent (Eq. 12)", "units": "N/m"},
    "gamma_max": {"long_name": "saturation surface excess (Eq. 12)", "units": "mol/m^2"},
    "temperature": {"long_name": "temperature (Eq. 12)", "units": "K"},
    "K": {"long_name": "adsorption constant (Eq. 12)", "units": "L/mol"},
    "bending_stiffness": {"long_name": "bending stiffness A", "units": "J m"},
    "persistence_length": {"long_name": "persistence length L_p (A = k_B T L_p)", "units": "m"},
    "length_unit": {"long_name": "scene length unit l", "units": "m"},
}
VARIABLE_ATTRS = {
    "regime": {"long_name": "regime of the orbit from rest at D", "units": "1",
               "flag_values": _codes.FLAG_VALUES, "flag_meanings": _codes.FLAG_MEANINGS},
    "kink": {"long_name": "curvature reaches the kink limit r|kappa| = 1", "units": "1"},
    "omega": {"long_name": "angular frequency 2 pi / period of kappa(s)", "units": "1",
              "scene_units": "1/l", "nan_reason": "regime is not oscillation (0 at a separatrix)"},
    "period": {"long_name": "period of kappa(s)", "units": "1", "scene_units": "l",
               "nan_reason": "regime is not oscillation (inf at a separatrix)"},
    "s_kink": {"long_name": "arclength at which r|kappa| reaches 1", "units": "1",
               "scene_units": "l", "nan_reason": "regime is not kink (or the method gives none)"},
    "kappa_max": {"long_name": "largest signed curvature on the orbit", "units": "1",
                  "scene_units": "1/l", "nan_reason": "regime is invalid or unresolved"},
    "kappa_min": {"long_name": "smallest signed curvature on the orbit", "units": "1",
                  "scene_units": "1/l", "nan_reason": "regime is invalid or unresolved"},
    "rel_error": {"long_name": "estimated relative error of the exact quadrature", "units": "1",
                  "nan_reason": "regime is invalid"},
    "ebm_status": {"long_name": "validity of the energy balance method's trial function",
                   "units": "1",
                   "flag_values": np.arange(len(_codes.EBM_STATUS_NAMES), dtype=np.int8),
                   "flag_meanings": _codes.EBM_FLAG_MEANINGS},
    "omega_rel_error": {"long_name": "relative error of omega against the exact method",
                        "units": "1", "nan_reason": "either method gives no omega"},
    "kink_mismatch": {"long_name": "kink flag differs from the exact method's", "units": "1"},
}
# The energy balance method has no orbit where its omega^2 <= 0 (its "kink").
_METHOD_NAN_REASONS = {
    ("ebm", "kappa_max"): "regime is not oscillation (no trial orbit D cos(omega s))",
    ("ebm", "kappa_min"): "regime is not oscillation (no trial orbit D cos(omega s))",
    ("ebm", "s_kink"): "the energy balance method gives no kink arclength",
}
DEFAULT_OUTPUTS = ("regime", "kink", "omega", "s_kink", "kappa_max", "kappa_min")
_DTYPES = {"regime": np.int8, "kink": np.bool_, "ebm_status": np.int8,
           "kink_mismatch": np.bool_}
SLAB = 1 << 18            # points per eager kernel call (progress granularity)
MEMORY_FRACTION = 0.5     # eager results may use at most this share of available memory


def _available_memory() -> int:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 8 << 30


def _axis(name, value):
    """A 1-D coordinate array or a scalar (float); ValueError for bad arrays."""
    try:
        arr = np.asarray(value, dtype=float) if not isinstance(value, str) else None
    except (TypeError, ValueError):
        arr = None
    if arr is None:
        raise ValueError(f"{name} must be a number or a 1-D array of numbers, got {value!r}")
    if arr.ndim == 0:
        x = float(arr)
        if not math.isfinite(x):
            raise ValueError(f"{name} must be finite, got {name}={x!r}")
        return x
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is an empty array; give at least one value")
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)][0]
        raise ValueError(f"{name} must hold finite values only, found {float(bad)!r}")
    if arr.size > 1:
        d = np.diff(arr)
        if np.any(d == 0):
            i = int(np.flatnonzero(d == 0)[0])
            raise ValueError(f"{name} has a duplicated value {float(arr[i])!r} (at index {i + 1}); "
                             "coordinates must be strictly monotonic")
        if not (np.all(d > 0) or np.all(d < 0)):
            raise ValueError(f"{name} is not monotonic; give strictly increasing or "
                             "decreasing values")
    return arr


def _salt_with(base, params):
    """``base`` with the salt parameters ``params`` replaced, A = k_B T L_p kept consistent.

    A SaltModel stores both the bending stiffness A and the persistence length L_p, so
    replacing T, L_p or A alone would contradict the other field. Giving A frees L_p
    (L_p = A / k_B T); otherwise giving T or L_p frees A (A = k_B T L_p).
    """
    p = dict(params)
    if "bending_stiffness" in p:
        p.setdefault("persistence_length", None)
    elif "temperature" in p or "persistence_length" in p:
        p["bending_stiffness"] = None
    return dataclasses.replace(base, **p)


def _methods(method):
    names = [method] if isinstance(method, str) else list(method)
    if not names:
        raise ValueError("method is an empty list; give one or more of " + ", ".join(METHODS))
    if len(set(names)) != len(names):
        raise ValueError(f"method lists a method twice: {names!r}")
    return [get_method(n) for n in names]


def _split_options(methods, options):
    """Each option goes to the listed methods that know it; unknown ones raise."""
    per = {m.name: {} for m in methods}
    for key, value in options.items():
        takers = [m for m in methods if key in m.defaults]
        if not takers:
            known = sorted({k for m in methods for k in m.defaults} | set(SALT_PARAMETERS))
            raise ValueError(f"unknown option {key!r} for method(s) "
                             f"{', '.join(m.name for m in methods)}{_suggest(key, known)}; "
                             f"valid options: {', '.join(known)}")
        for m in takers:
            per[m.name][key] = value
    return {m.name: m.check_options(per[m.name]) for m in methods}


def _outputs(methods, outputs):
    valid = set(COMMON_OUTPUTS)
    for m in methods:
        valid |= set(m.extra_outputs)
    if outputs is None:
        wanted = list(DEFAULT_OUTPUTS)
        if any(m.name == "ebm" for m in methods):
            wanted.append("ebm_status")
        return wanted
    wanted = [outputs] if isinstance(outputs, str) else list(outputs)
    if not wanted:
        raise ValueError("outputs is empty; name at least one of " + ", ".join(sorted(valid)))
    for name in wanted:
        if name not in valid:
            raise ValueError(f"unknown output {name!r}{_suggest(name, valid)}; "
                             f"valid outputs: {', '.join(sorted(valid))}")
    return list(dict.fromkeys(wanted))


def _variables(methods, wanted):
    """(method, output, variable name) triples, plus the comparison variables."""
    single = len(methods) == 1
    triples = []
    for m in methods:
        for name in wanted:
            if name in m.outputs:
                triples.append((m, name, name if single else f"{name}_{m.name}"))
    return triples


class _Plan:
    """A validated sweep: axes, scalars, methods, options and what to compute."""

    def __init__(self, D, sigma1, eta, salt, c, J, r, method, outputs, options):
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
        if salt is not None and not isinstance(salt, SaltModel):
            raise ValueError(f"salt must be a kinkmap.SaltModel, got {type(salt).__name__}")
        self.salt = salt if salt is not None else (SaltModel() if eta is not None else None)
        self.salt_base = self.salt
        self.methods = _methods(method)
        self.options = _split_options(self.methods, options)
        self.wanted = _outputs(self.methods, outputs)
        given = {"D": D, "c": c, "J": J, "r": r, **salt_axes}
        given["sigma1" if eta is None else "eta"] = sigma1 if eta is None else eta
        values = {k: _axis(k, v) for k, v in given.items()}
        # scalars outside the domain are user errors; array points outside are 'invalid'
        scal = {k: v for k, v in values.items() if np.ndim(v) == 0}
        validate_model(scal.get("sigma1", 0.0), scal.get("c", 0.0), scal.get("J", 0.0),
                       scal.get("r", 1.0))
        if "eta" in values and np.any(np.asarray(values["eta"]) < 0):
            raise ValueError(f"eta must be >= 0 (mol/L), got min {np.min(values['eta'])!r}")
        if salt_axes:
            probe = {k: (v if np.ndim(v) == 0 else v[0]) for k, v in salt_axes.items()}
            for k, v in salt_axes.items():        # every swept value must make a valid model
                for x in np.atleast_1d(v):
                    _salt_with(self.salt, {**probe, k: float(x)})
            self.salt_scalars = {k: float(v) for k, v in values.items()
                                 if k in SALT_PARAMETERS and np.ndim(v) == 0}
            self.salt = _salt_with(self.salt, self.salt_scalars)
        if not salt_axes:
            self.salt_scalars = {}
        self.dims = [d for d in DIM_ORDER if d in values and np.ndim(values[d]) == 1]
        self.values = values
        self.shape = tuple(values[d].size for d in self.dims)
        self.size = int(np.prod(self.shape, dtype=np.int64))
        self.triples = _variables(self.methods, self.wanted)

    def coords(self):
        out = {}
        for name, v in self.values.items():
            attrs = COORD_ATTRS[name]
            out[name] = (name, v, attrs) if np.ndim(v) == 1 else ((), v, attrs)
        return out

    def bytes_per_point(self):
        out = sum(np.dtype(_DTYPES.get(o, np.float64)).itemsize for _, o, _ in self.triples)
        return out + 5 * 8 * 2      # broadcast inputs and kernel scratch

    def output_names(self):
        names = [v for _, _, v in self.triples]
        return names + [n for n, _ in self.comparisons()]

    def comparisons(self):
        """(variable, (kind, method)) for the differences against the reference method."""
        if len(self.methods) < 2:
            return []
        ref = "exact" if any(m.name == "exact" for m in self.methods) else self.methods[0].name
        out = []
        for m in self.methods:
            if m.name == ref:
                continue
            if "omega" in self.wanted:
                out.append((f"omega_rel_error_{m.name}", ("omega", m.name, ref)))
            if "kink" in self.wanted:
                out.append((f"kink_mismatch_{m.name}", ("kink", m.name, ref)))
        return out


def _sigma1_grid(plan, values):
    """sigma1 from eta by Eq. 12 over the (salt parameters, eta) part of the grid.

    ``values`` maps swept dims to their (block of) coordinates. The result has the
    grid's number of dimensions, with length 1 along every dimension Eq. 12 ignores.
    """
    ndim = len(plan.dims)
    salt_dims = [d for d in plan.dims if d in SALT_PARAMETERS]
    shape = [1] * ndim
    for d in salt_dims + (["eta"] if "eta" in plan.dims else []):
        shape[plan.dims.index(d)] = np.size(values[d])
    eta = np.asarray(values["eta"] if "eta" in plan.dims else plan.values["eta"], dtype=float)
    eta_shape = [1] * ndim
    if "eta" in plan.dims:
        eta_shape[plan.dims.index("eta")] = eta.size
    eta = eta.reshape(eta_shape)
    out = np.empty(shape)
    for idx in itertools.product(*[range(np.size(values[d])) for d in salt_dims]):
        # from the model as given, so that e.g. a fixed A stays fixed while T is swept
        model = _salt_with(plan.salt_base, {**plan.salt_scalars,
                                            **{d: float(values[d][i])
                                               for d, i in zip(salt_dims, idx)}})
        sel = [slice(None)] * ndim
        for d, i in zip(salt_dims, idx):
            sel[plan.dims.index(d)] = slice(i, i + 1)
        out[tuple(sel)] = np.broadcast_to(model.sigma1(eta), out[tuple(sel)].shape)
    return out


def _compute_block(plan, block_values, parallel=True, progress=None):
    """Run every method on one block; ``block_values`` maps dims to their 1-D pieces."""
    ndim = len(plan.dims)
    grids = {}
    for name, v in plan.values.items():
        if name in plan.dims:
            ax = plan.dims.index(name)
            shape = [1] * ndim
            piece = block_values[name]
            shape[ax] = piece.size
            grids[name] = np.asarray(piece, dtype=float).reshape(shape)
        else:
            grids[name] = np.asarray(v, dtype=float).reshape([1] * ndim)
    shape = tuple(block_values[d].size for d in plan.dims)
    sigma1 = _sigma1_grid(plan, block_values) if "eta" in grids else grids["sigma1"]
    # parameters constant over the block go to the kernels as length-1 arrays
    flat = [np.ascontiguousarray(g, dtype=float).reshape(1) if g.size == 1
            else np.ascontiguousarray(np.broadcast_to(g, shape), dtype=float).ravel()
            for g in (grids["D"], sigma1, grids["c"], grids["J"], grids["r"])]
    n = int(np.prod(shape, dtype=np.int64))
    slab = SLAB if progress is not None else max(n, 1)
    results = {}
    for m in plan.methods:
        outs = [o for mm, o, _ in plan.triples if mm is m]
        need = set(outs)
        need |= {kind for _, (kind, name, ref) in plan.comparisons() if m.name in (name, ref)}
        if "rel_error" in need:
            # the error estimate of the period or s_kink quadrature: without them it
            # would read 0 and depend on which other outputs were asked for
            need |= {"omega", "s_kink"}
        need = [o for o in m.outputs if o in need]
        parts = {o: [] for o in need}
        for start in range(0, n, slab):
            stop = min(n, start + slab)
            res = m.compute(*(f if f.size == 1 else f[start:stop] for f in flat), outputs=need,
                            options=plan.options[m.name], parallel=parallel)
            for o in need:
                parts[o].append(res[o])
            if progress is not None:
                progress(stop, n, m.name)
        results[m.name] = {o: (p[0] if len(p) == 1 else np.concatenate(p)).reshape(shape)
                           for o, p in parts.items()}
    out = {}
    for m, o, var in plan.triples:
        out[var] = results[m.name][o]
    for var, (kind, name, ref) in plan.comparisons():
        if kind == "omega":
            a, b = results[name]["omega"], results[ref]["omega"]
            with np.errstate(invalid="ignore", divide="ignore"):
                out[var] = (a - b) / b
        else:
            out[var] = results[name]["kink"] != results[ref]["kink"]
    return out


def _var_attrs(var, plan):
    base = _base(var)
    attrs = dict(VARIABLE_ATTRS[base])
    if base != var:
        attrs["method"] = var.rsplit("_", 1)[1]
    method = attrs.get("method", plan.methods[0].name)
    if (method, base) in _METHOD_NAN_REASONS:
        attrs["nan_reason"] = _METHOD_NAN_REASONS[method, base]
    return attrs


def _global_attrs(plan, call):
    attrs = {
        "title": "kinkmap kink phase map (Eq. 9 of Wang et al. 2016, Genet. Mol. Res. 15(2))",
        "Conventions": "CF-1.8",
        "kinkmap_format": "kinkmap-map",
        "kinkmap_format_version": 1,
        "kinkmap_version": __version__,
        "methods": " ".join(m.name for m in plan.methods),
        "dims_order": " ".join(plan.dims),
        "history": f"{datetime.now(timezone.utc).isoformat(timespec='seconds')} "
                   f"kinkmap {__version__}: {call}",
    }
    for m in plan.methods:
        for k, v in plan.options[m.name].items():
            attrs[f"option_{m.name}_{k}"] = v
    if plan.salt is not None:
        attrs.update(plan.salt.attrs())
        swept = [d for d in plan.dims if d in SALT_PARAMETERS]
        if swept:
            attrs["salt_swept_parameters"] = " ".join(swept)   # their salt_* attrs: see coords
    return attrs


def _describe_call(plan):
    parts = []
    for k, v in plan.values.items():
        if np.ndim(v):
            parts.append(f"{k}=[{v[0]:.6g} .. {v[-1]:.6g}] ({v.size})")
        else:
            parts.append(f"{k}={v:.6g}")
    parts.append("method=" + ",".join(m.name for m in plan.methods))
    return "sweep(" + ", ".join(parts) + ")"


def _normalise_chunks(plan, chunks):
    if isinstance(chunks, (int, np.integer)):
        if chunks < 1:
            raise ValueError(f"chunks must be >= 1, got {chunks!r}")
        return {d: int(chunks) for d in plan.dims}
    if not isinstance(chunks, dict):
        raise ValueError(f"chunks must be an int or a dict of dimension sizes, got {chunks!r}")
    out = {}
    for d, size in chunks.items():
        if d not in plan.dims:
            raise ValueError(f"chunks names {d!r}, which is not a swept dimension "
                             f"(swept: {', '.join(plan.dims) or 'none'})")
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"chunks[{d!r}] must be an int >= 1, got {size!r}")
        out[d] = int(size)
    return out


def sweep(*, D, sigma1=None, eta=None, salt=None, c=0.0, J=0.0, r=1.0, method="exact",
          outputs=None, chunks=None, progress=None, **options) -> xr.Dataset:
    """Solve Eq. 9 on a grid of parameters.

    Parameters
    ----------
    D : float or 1-D array
        Initial curvature(s) kappa(0); points with |D| >= 1/r or D = 0 are ``invalid``.
    sigma1 : float or 1-D array, optional
        Interfacial factor sigma/A (dimensionless in the scene's unit).
    eta : float or 1-D array, optional
        Salt concentration (mol/L), mapped to sigma1 by ``salt`` (Eq. 12). Exactly one of
        ``sigma1`` and ``eta`` is given.
    salt : SaltModel, optional
        The salt model for ``eta`` (default ``SaltModel()``, illustrative values). Its
        parameters may also be swept: ``sigma0=[...]`` etc. as keywords.
    c, J, r : float or 1-D array
        Model parameters; swept values outside the domain (J < 0, r <= 0) give
        ``invalid`` points, scalars outside it raise.
    method : str or list of str
        ``"exact"``, ``"rk4"``, ``"ebm"`` or a list; with a list each variable is
        suffixed by the method's name, and ``omega_rel_error_<m>`` and
        ``kink_mismatch_<m>`` compare each method with ``exact`` (with the
        first listed method when exact is not in the list).
    outputs : list of str, optional
        Variables wanted (default: regime, kink, omega, s_kink, kappa_max, kappa_min, and
        ebm_status for ebm). Only what they need is computed: without omega/period
        no period quadrature, without s_kink no kink arclength.
    chunks : int or dict, optional
        Chunk sizes per dimension: the result is lazy (dask), computed chunk by chunk
        with the kernels run single-threaded inside each dask task.
    progress : callable, optional
        ``progress(done, total, method)`` called between slabs of an eager sweep.
    **options
        Method options (exact ``rtol``; rk4 ``h``, ``s_max``; ebm ``variant``) and swept
        salt-model parameters (``sigma0``, ``gamma_max``, ``temperature``, ``K``,
        ``bending_stiffness``, ``persistence_length``, ``length_unit``). A = k_B T L_p is
        kept consistent: a given A fixes A (L_p follows), otherwise a given T or L_p
        recomputes A from L_p.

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
    plan = _Plan(D, sigma1, eta, salt, c, J, r, method, outputs, dict(options))
    attrs = _global_attrs(plan, _describe_call(plan))
    if "eta" in plan.values:
        full = {d: plan.values[d] for d in plan.dims}
        grid = _sigma1_grid(plan, full)        # length 1 along the dims Eq. 12 ignores
        attrs["sigma_negative_points"] = int(np.sum(grid < 0.0)) * (plan.size // grid.size)
    coords = plan.coords()
    if chunks is None:
        need = plan.size * plan.bytes_per_point()
        limit = MEMORY_FRACTION * _available_memory()
        if need > limit:
            raise ValueError(
                f"this grid has {plan.size:,} points and its eager result needs about "
                f"{need / 2**30:.1f} GiB, more than {MEMORY_FRACTION:.0%} of the available "
                f"memory ({limit / MEMORY_FRACTION / 2**30:.1f} GiB); pass chunks= (e.g. "
                f"chunks={{'D': 1000}}) for a lazy dask sweep and write it with save_map")
        blocks = {d: np.asarray(plan.values[d]) for d in plan.dims}
        data = _compute_block(plan, blocks, parallel=True, progress=progress)
        variables = {v: (plan.dims, data[v], _var_attrs(v, plan)) for v in plan.output_names()}
        return xr.Dataset(variables, coords=coords, attrs=attrs)
    return _lazy(plan, _normalise_chunks(plan, chunks), coords, attrs)


def _lazy(plan, chunks, coords, attrs):
    import dask.array as da

    names = plan.output_names()
    dtypes = {v: np.dtype(_DTYPES.get(_base(v), np.float64)) for v in names}
    dim_chunks = tuple(chunks.get(d, plan.values[d].size) for d in plan.dims)
    # one dask array per swept coordinate, blocked like the result
    axes = [da.from_array(np.asarray(plan.values[d]), chunks=(cs,))
            for d, cs in zip(plan.dims, dim_chunks)]

    ndim = len(plan.dims)
    index = "".join(chr(ord("a") + i) for i in range(ndim))
    args = []
    for i, ax in enumerate(axes):
        args += [ax, index[i]]
    # One task per block runs the kernels once and returns every variable (a dict of
    # arrays, like dask's own multi-output gufuncs); each variable picks its array.
    with warnings.catch_warnings():
        # the outer product of the coordinate axes is the point: no PerformanceWarning
        warnings.simplefilter("ignore", da.PerformanceWarning)
        blocks = da.blockwise(_block_kernel, index, *args, plan=plan, dtype=object,
                              concatenate=True, meta=np.empty((0,) * ndim, object))
    variables = {}
    for v in names:
        arr = da.blockwise(_pick, index, blocks, index, var=v, dtype=dtypes[v],
                           meta=np.empty((0,) * ndim, dtypes[v]))
        variables[v] = (plan.dims, arr, _var_attrs(v, plan))
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def _base(var):
    """The output a variable holds: ``omega_ebm`` -> ``omega`` (names without a suffix as is)."""
    for m in METHODS:
        if var.endswith("_" + m) and var[: -len(m) - 1] in VARIABLE_ATTRS:
            return var[: -len(m) - 1]
    return var


def _block_kernel(*pieces, plan):
    blocks = {d: np.asarray(p).ravel() for d, p in zip(plan.dims, pieces)}
    return _compute_block(plan, blocks, parallel=False)


def _pick(block, var):
    return block[var]
