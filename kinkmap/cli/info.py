"""``kinkmap info``: what a map holds (the text of :func:`kinkmap.describe.describe_map`,
or with ``--json`` the same as one JSON object, :func:`summary`)."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ..solvers import recorded_options
from . import EXIT_OK, UI
from .options import path

__all__ = ["add_parser", "execute", "summary"]

EXAMPLES = """\
examples:
  kinkmap info my.nc                   # my.nc from 'kinkmap sweep'
  kinkmap info my.nc --json > my.json"""


class _NoForce(argparse.Action):
    """``--force`` given to ``info``, which writes nothing: a usage error saying so."""

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error("--force: 'kinkmap info' writes no file, so it has no --force")


def add_parser(subparsers, common) -> None:
    """Add ``info`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "info", parents=[common], help="what a map (or a boundary file) holds",
        description="Dimensions and ranges, scalar parameters, methods and options, the salt "
                    "model, regime counts and the range of every variable of a map (or of "
                    "a boundary file from 'kinkmap boundary -o B.nc'). --json prints the "
                    "same as one JSON object.",
        epilog=EXAMPLES)
    path(p.add_argument("map", metavar="MAP.nc"))
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (dimensions, parameters, methods, options, "
                        "flag counts, variable ranges, history; no value is NaN: null)")
    p.add_argument("--force", nargs=0, action=_NoForce, help=argparse.SUPPRESS)
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Describe ``args.map`` (a map, or a boundary from ``kinkmap boundary -o``) on stdout."""
    from ..boundary import open_boundary, peek_is_boundary
    from ..describe import describe_boundary, describe_map
    from ..io import open_map

    boundary = peek_is_boundary(args.map)
    ds = open_boundary(args.map) if boundary else open_map(args.map)
    if getattr(args, "json", False):
        ui.out(json.dumps(summary(ds, str(args.map)), indent=2, allow_nan=False))
        return EXIT_OK
    describe = describe_boundary if boundary else describe_map
    for line in describe(ds, str(args.map)):
        ui.out(line)
    return EXIT_OK


def _plain(value):
    """An attribute or a number as JSON can hold it: numpy scalars and arrays as Python
    numbers and lists, NaN and infinities as None (JSON has neither)."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.ndim else _plain(value.item())
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, bytes):
        return value.decode(errors="replace")
    return value


def _flag_counts(var) -> dict:
    """{meaning: number of points} for every flag value of a flag variable (0s included)."""
    codes = np.asarray(var.values).ravel()
    meanings = str(var.attrs["flag_meanings"]).split()
    values = np.atleast_1d(np.asarray(var.attrs.get("flag_values", np.arange(len(meanings)))))
    return {m: int(np.count_nonzero(codes == int(v))) for v, m in zip(values, meanings)}


def summary(ds, source: str = "") -> dict:
    """What ``kinkmap info`` says about a map or a boundary, as a dict that
    :func:`json.dumps` writes (``kinkmap info --json``).

    Parameters
    ----------
    ds : xarray.Dataset
        A map (:func:`kinkmap.open_map`) or a boundary
        (:func:`kinkmap.boundary.open_boundary`).
    source : str, optional
        Where it came from (the file name).

    Returns
    -------
    dict
        ``file``, ``kind`` ("map" or "boundary"), ``format_version``,
        ``kinkmap_version``, ``title``; ``dimensions`` (a list in the map's order of
        ``{name, size, min, max, spacing, axis}``, in the coordinate's units, 1/l for D);
        ``parameters`` (the scalar coordinates, and c, J, r of a boundary); ``methods``;
        ``options`` (``option_*`` attributes without the prefix); ``salt``, ``physical``
        and ``search`` (the ``salt_*``, ``physical_*``, ``search_*`` attributes, prefix
        kept); ``flags`` (``{variable: {meaning: count}}`` for every flag variable:
        regimes, EBM status, a boundary's reasons); ``variables`` (``{name: {units,
        long_name, dtype, min, max, missing}}``, ``missing`` the number of points without
        a finite value; a boolean's ``true`` count instead); ``history``. NaN is None.
    """
    from ..describe import spacing_text
    from ..variables import label

    a = ds.attrs
    along = a.get("along")
    kind = "boundary" if a.get("kinkmap_format") == "kinkmap-boundary" else "map"
    out = {"file": source, "kind": kind,
           "format_version": _plain(a.get("kinkmap_format_version")),
           "kinkmap_version": _plain(a.get("kinkmap_version")),
           "title": _plain(a.get("title"))}
    if kind == "boundary":
        out["along"] = _plain(along if along is not None else "sigma1")
    out["dimensions"] = []
    for d in ds.dims:
        v = np.asarray(ds[d].values, float)
        out["dimensions"].append({
            "name": str(d), "size": int(ds.sizes[d]), "min": _plain(v.min()),
            "max": _plain(v.max()), "spacing": spacing_text(v),
            "axis": label(str(d), ds[d].attrs, tex=False)})
    params = {k: _plain(a[k]) for k in ("c", "J", "r") if kind == "boundary" and k in a}
    params.update({str(k): _plain(ds[k].values) for k in ds.coords if ds[k].ndim == 0})
    out["parameters"] = params
    out["methods"] = str(a.get("methods", "")).split()
    if kind == "boundary":
        out["options"] = {k: _plain(a[k]) for k in ("rtol", "ebm_variant") if k in a}
    else:
        out["options"] = {k: _plain(v) for k, v in recorded_options(a).items()}
    for section in ("salt", "physical", "search"):
        out[section] = {str(k): _plain(a[k]) for k in a if str(k).startswith(section + "_")}
    out["flags"] = {str(name): _flag_counts(var) for name, var in ds.data_vars.items()
                    if "flag_meanings" in var.attrs}
    out["variables"] = {}
    for name, var in ds.data_vars.items():
        if "flag_meanings" in var.attrs:
            continue
        values = np.asarray(var.values)
        entry = {"units": _plain(var.attrs.get("scene_units", var.attrs.get("units", ""))),
                 "long_name": _plain(var.attrs.get("long_name", "")),
                 "dtype": str(values.dtype)}
        if values.dtype == bool:
            entry["true"] = int(np.count_nonzero(values))
        else:
            finite = values[np.isfinite(values)]
            entry["min"] = _plain(finite.min()) if finite.size else None
            entry["max"] = _plain(finite.max()) if finite.size else None
            entry["missing"] = int(values.size - finite.size)
        out["variables"][str(name)] = entry
    out["history"] = _plain(a.get("history"))
    return out
