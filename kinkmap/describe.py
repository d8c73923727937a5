"""Maps and results described in plain text, for people (``kinkmap info`` and the CLI's
tables).

:func:`describe_map` says what a map holds: its dimensions and their spacing, scalar
parameters, methods and options, the salt model, the counts of every regime and flag,
and the range of every variable. It returns lines and never prints, so that the CLI,
a notebook or a log can show them. The small formatting helpers (:func:`format_number`,
:func:`text_table`; a map's shape is :func:`kinkmap.text.shape_text`, re-exported here)
are the ones the CLI's other tables use, so that every number a person reads is written
the same way.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .grids import spacing
from .salt import SaltLaw, SaltModel
from .solvers import recorded_options
from .text import shape_text
from .variables import label

__all__ = ["describe_map", "describe_boundary", "salt_lines", "physical_lines", "format_number",
           "spacing_text", "text_table", "shape_text"]


def format_number(x, digits: int = 6) -> str:
    """A number for people: ``%g`` with `digits` significant digits, "nan", "inf".

    Anything that is not a number is returned as ``str(x)``.
    """
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return f"{x:.{digits}g}"


def spacing_text(values) -> str:
    """A coordinate's spacing and order for people: ``"log"``, ``"linear, descending"``
    (stored from its largest value down), ``"not monotonic"`` (e.g. after an ``isel`` in
    another order, or with a repeated value); see :func:`kinkmap.grids.spacing`."""
    v = np.asarray(values, dtype=float)
    steps = np.diff(v)
    if v.size > 1 and np.all(steps < 0):
        return f"{spacing(v)}, descending"
    if v.size > 1 and not np.all(steps > 0):
        return "not monotonic"
    return spacing(v)


def text_table(rows, header) -> list[str]:
    """Left-aligned text columns, one string per line (the header first).

    Parameters
    ----------
    rows : iterable of sequences
        The cells (converted with ``str``).
    header : sequence
        The column names.

    Returns
    -------
    list of str
        Lines without trailing blanks.
    """
    rows = [[str(c) for c in row] for row in rows]
    widths = [max(len(str(h)), *(len(r[i]) for r in rows)) if rows else len(str(h))
              for i, h in enumerate(header)]
    lines = ["  ".join(str(h).ljust(w) for h, w in zip(header, widths)).rstrip()]
    for r in rows:
        lines.append("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return lines


def physical_lines(attrs) -> list[str]:
    """The lines of ``kinkmap info`` on a map's physical scene (``physical_*``
    attributes of :class:`kinkmap.units.PhysicalScene`): its SI values and the
    dimensionless numbers used."""
    p = "physical_"
    if p + "length_unit_m" not in attrs:
        return []
    g = format_number
    nm = 1e9
    return [
        f"physical scene: radius {g(attrs[p + 'radius_m'] * nm)} nm, length unit l = "
        f"{g(attrs[p + 'length_unit_m'] * nm)} nm, persistence length "
        f"{g(attrs[p + 'persistence_length_m'] * nm)} nm, A = "
        f"{g(attrs[p + 'bending_stiffness_J_m'])} J m, T = {g(attrs[p + 'temperature_K'])} K",
        f"  dimensionless: r = {g(attrs[p + 'r'])}, sigma1 = "
        f"{g(attrs[p + 'sigma1_per_N_per_m'])} x sigma[N/m], D in 1/l, c in 1/l^2, "
        "J in 1/l^3",
    ]


def salt_lines(attrs) -> list[str]:
    """The lines of ``kinkmap info`` on the salt model recorded in `attrs` (none if none).

    Names the law (Eq. 12 and "illustrative parameters" only where kinkmap's defaults
    are used), its parameters, its units, a fitted model's calibration summary, and the
    points where sigma < 0.
    """
    keys = [k for k in attrs if str(k).startswith("salt_")
            and not str(k).startswith("salt_fit_")
            and k not in ("salt_model", "salt_units", "salt_law", "salt_swept_parameters",
                          "salt_direction")]
    if not keys:
        return []
    g = format_number
    try:
        model = SaltLaw.from_attrs(attrs)
    except ValueError:
        model = None

    def value(v):
        v = np.asarray(v)
        if v.ndim:
            return f"[{v.size} values]"
        return str(v.item()) if v.dtype.kind in "US" else g(v)

    # a swept parameter's attribute is the law's unused base value: show it as swept
    swept = str(attrs.get("salt_swept_parameters", "")).split()
    params = ", ".join(f"{k[5:]} = " + ("swept" if k[5:] in swept else value(attrs[k]))
                       for k in keys)
    if model is None:
        head = "salt model"
    elif isinstance(model, SaltModel):
        # illustrative: a default gamma_max or K that the sweep did not replace
        head = ("salt model (Eq. 12, illustrative parameters)"
                if model.illustrative_apart_from(swept)
                else "salt model (Eq. 12, Szyszkowski)")
    else:
        head = f"salt model ({model.label()})"
    lines = [f"{head}: {params}"]
    if model is not None and model.direction:
        lines.append("  tension " + ("rises" if model.direction > 0 else "falls")
                     + " with eta: kinks " + ("above" if model.direction > 0 else "below")
                     + " a critical concentration")
    if model is not None and model.calibration is not None:
        lines.append("  calibration (fitted):")
        lines += [f"    {line}" for line in model.calibration.summary().splitlines()]
    if "salt_swept_parameters" in attrs:
        lines.append(f"  swept: {attrs['salt_swept_parameters']} (see the coordinates)")
    if "salt_units" in attrs:
        lines.append(f"  units: {attrs['salt_units']}")
    if "sigma_negative_points" in attrs:
        lines.append(f"  points with sigma < 0: {int(attrs['sigma_negative_points']):,}")
    return lines


def describe_map(ds: xr.Dataset, source: str = "") -> list[str]:
    """Lines of text saying what a map holds (the output of ``kinkmap info``).

    Parameters
    ----------
    ds : xarray.Dataset
        A kinkmap map (as :func:`kinkmap.open_map` returns it).
    source : str, optional
        Where it came from (the file name), for the first line.

    Returns
    -------
    list of str
        The description, one line per item: format and version; dimensions with
        size, range, spacing and axis label; scalar parameters; methods and options;
        the salt model (Eq. 12) if any; counts of every regime and flag; the range,
        units and meaning of every other variable; the history.
    """
    a = ds.attrs
    g = format_number
    lines = [f"{source or 'map'}: kinkmap map (format {a.get('kinkmap_format_version')}, "
             f"written by kinkmap {a.get('kinkmap_version')})"]
    if a.get("title"):
        lines.append(f"  {a['title']}")
    lines.append("")
    lines.append(f"dimensions ({shape_text(ds)}, {math.prod(ds.sizes.values()):,}"
                 " points):")
    rows = []
    for d in ds.dims:
        v = np.asarray(ds[d].values, float)
        rows.append([d, ds.sizes[d], f"{g(v.min())} .. {g(v.max())}", spacing_text(v),
                     label(str(d), ds[d].attrs, tex=False)])
    lines += ["  " + s for s in text_table(rows, ["name", "size", "range", "spacing",
                                                  "axis"])]
    scalars = [f"{k} = {g(ds[k].values)}" for k in ds.coords if ds[k].ndim == 0]
    if scalars:
        lines.append("")
        lines.append("parameters: " + ", ".join(scalars))
    lines.append("")
    methods = str(a.get("methods", "")).split()
    lines.append(f"methods: {', '.join(methods) or '(not recorded)'}")
    options = [f"{k} = {v}" for k, v in recorded_options(a).items()]
    if options:
        lines.append("options: " + ", ".join(options))
    lines += physical_lines(a)
    lines += salt_lines(a)
    lines.append("")
    lines.append("regimes and flags (counts of points):")
    for name, var in ds.data_vars.items():
        if "flag_meanings" not in var.attrs:
            continue
        codes = np.asarray(var.values).ravel()
        meanings = str(var.attrs["flag_meanings"]).split()
        values = np.atleast_1d(np.asarray(var.attrs["flag_values"])).astype(int)
        counts = []
        for code, meaning in zip(values, meanings):
            n = int(np.count_nonzero(codes == code))
            if n:
                counts.append(f"{meaning} {n:,} ({100 * n / max(codes.size, 1):.3g}%)")
        lines.append(f"  {name}: " + (", ".join(counts) or "empty"))
    lines.append("")
    lines.append("variables:")
    rows = []
    for name, var in ds.data_vars.items():
        if "flag_meanings" in var.attrs:
            continue
        values = np.asarray(var.values)
        if values.dtype == bool:
            n = int(np.count_nonzero(values))
            rows.append([name, "bool", f"true at {n:,} ({100 * n / max(values.size, 1):.3g}%)",
                         var.attrs.get("long_name", "")])
            continue
        finite = values[np.isfinite(values)]
        rng = f"{g(finite.min())} .. {g(finite.max())}" if finite.size else "no values"
        missing = values.size - finite.size
        if missing and finite.size:
            rng += f" (no value at {100 * missing / values.size:.3g}%)"
        units = var.attrs.get("scene_units", var.attrs.get("units", ""))
        rows.append([name, units, rng, var.attrs.get("long_name", "")])
    lines += ["  " + s for s in text_table(rows, ["name", "units", "range", "meaning"])]
    if a.get("history"):
        lines.append("")
        lines.append(f"history: {a['history']}")
    return lines


def describe_boundary(ds: xr.Dataset, source: str = "") -> list[str]:
    """Lines of text saying what a boundary (from :func:`kinkmap.boundary`) holds.

    Parameters
    ----------
    ds : xarray.Dataset
        A boundary, e.g. from :func:`kinkmap.boundary.open_boundary`.
    source : str, optional
        Where it came from (the file name), for the first line.

    Returns
    -------
    list of str
        The traced variable and the kink side, dimensions, scalar parameters, the salt
        model, the search ranges, the reasons' counts and every variable's range.
    """
    a = ds.attrs
    g = format_number
    along = str(a.get("along", "sigma1"))
    if along == "eta":
        side = {1: "eta above eta_critical", -1: "eta below eta_critical"}.get(
            int(a.get("salt_direction", 0)), "eta on the kinking side (see salt_direction)")
    else:
        side = "sigma1 above sigma1_critical"
    lines = [f"{source or 'boundary'}: kinkmap kink boundary along {along} (written by "
             f"kinkmap {a.get('kinkmap_version')}): kink iff {side}", ""]
    lines.append(f"dimensions ({shape_text(ds)}):")
    rows = []
    for d in ds.dims:
        v = np.asarray(ds[d].values, float)
        rows.append([d, ds.sizes[d], f"{g(v.min())} .. {g(v.max())}", spacing_text(v),
                     label(str(d), ds[d].attrs, tex=False)])
    lines += ["  " + s for s in text_table(rows, ["name", "size", "range", "spacing",
                                                  "axis"])]
    scalars = [f"{k} = {g(a[k])}" for k in ("c", "J", "r") if k in a]
    scalars += [f"{k} = {g(ds[k].values)}" for k in ds.coords if ds[k].ndim == 0]
    lines += ["", "parameters: " + ", ".join(scalars)]
    lines.append(f"search: sigma1 {g(a.get('search_sigma1_low'))} .. "
                 f"{g(a.get('search_sigma1_high'))}"
                 + (f", eta {g(a.get('search_eta_low'))} .. {g(a.get('search_eta_high'))} "
                    "mol/L" if along == "eta" else "")
                 + f"; rtol {g(a.get('rtol'))}, EBM variant {a.get('ebm_variant')}")
    lines += physical_lines(a)
    lines += salt_lines(a)
    lines += ["", "outcomes (counts of points):"]
    for name in ("reason", "reason_ebm"):
        if name not in ds:
            continue
        codes = np.asarray(ds[name].values).ravel()
        meanings = str(ds[name].attrs.get("flag_meanings", "")).split()
        counts = [f"{m} {int(np.count_nonzero(codes == i)):,}"
                  for i, m in enumerate(meanings) if np.count_nonzero(codes == i)]
        lines.append(f"  {name}: " + (", ".join(counts) or "empty"))
    lines += ["", "variables:"]
    rows = []
    for name, var in ds.data_vars.items():
        if name.startswith("reason"):
            continue
        values = np.asarray(var.values, float)
        finite = values[np.isfinite(values)]
        rng = f"{g(finite.min())} .. {g(finite.max())}" if finite.size else "no values"
        rows.append([name, var.attrs.get("units", ""), rng, var.attrs.get("long_name", "")])
    lines += ["  " + s for s in text_table(rows, ["name", "units", "range", "meaning"])]
    return lines
