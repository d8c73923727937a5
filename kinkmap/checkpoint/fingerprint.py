"""A checkpoint's fingerprint: what ties a store to its sweep, and how two sweeps differ.

sha256 of a canonical JSON of the coordinate values (an axis asked for as
``{start, stop, num}`` by its spec; an array by the sha256 of its bytes,
:func:`kinkmap.io.array_digest`, hashed in place), methods, method options (defaults
filled in), outputs, salt model and the kinkmap, numba and numpy versions. A mismatch is
told part by part (:func:`differences`), in words (:func:`plan_summary`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .._version import __version__
from ..io import array_digest, canonical_json

__all__ = ["fingerprint_parts", "plan_summary", "differences",
           "mismatch_message"]

def _hex(x):
    return float(x).hex()


def _jsonable(value):
    """Option values and salt fields in an exact, canonical JSON form."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float, np.integer, np.floating)):
        return _hex(value)
    if value is None or isinstance(value, str):
        return value
    return repr(value)


def fingerprint_parts(plan):
    """{part name: canonical JSON-able value}; a mismatch message names the parts."""
    import numba

    parts = {}
    for name, v in plan.values.items():
        if name in plan.axis_specs:     # as asked for: the values may differ on another CPU
            parts[f"coordinate {name}"] = plan.axis_specs[name]
        elif np.ndim(v):
            arr = np.asarray(v)
            parts[f"coordinate {name}"] = {
                "n": int(arr.size), "sha256": array_digest(arr),
                "first": _hex(arr[0]), "last": _hex(arr[-1])}
        else:
            parts[f"coordinate {name}"] = {"scalar": _hex(v)}
    parts["methods"] = [m.name for m in plan.methods]
    parts["method options"] = {m: {k: _jsonable(x) for k, x in sorted(o.items())}
                               for m, o in plan.options.items()}
    parts["outputs"] = list(plan.output_names())
    parts["salt model"] = (None if plan.salt is None else
                           {k: _jsonable(x) for k, x in dataclasses.asdict(plan.salt).items()})
    parts["software versions"] = {"kinkmap": __version__, "numba": numba.__version__,
                                  "numpy": np.__version__}
    return parts


def plan_summary(plan):
    """Human-readable description of each fingerprint part (for error messages)."""
    out = {}
    for name, v in plan.values.items():
        if np.ndim(v):
            out[f"coordinate {name}"] = f"{v.size} values [{v[0]:.6g} .. {v[-1]:.6g}]"
        else:
            out[f"coordinate {name}"] = f"{v:.17g}"
    out["methods"] = ", ".join(m.name for m in plan.methods)
    out["method options"] = "; ".join(f"{m}: " + ", ".join(f"{k}={x!r}" for k, x in o.items())
                                      for m, o in plan.options.items())
    out["outputs"] = ", ".join(plan.output_names())
    out["salt model"] = "none" if plan.salt is None else repr(plan.salt)
    return out


def differences(manifest, parts, summary, label="checkpoint") -> str:
    """How the sweep recorded in `manifest` differs from this one (`parts`, `summary`);
    `label` names the recorded one."""
    old_parts = manifest.get("parts", {})
    old_summary = manifest.get("summary", {})
    diffs = []
    for key in sorted(set(old_parts) | set(parts)):
        if key not in old_parts or key not in parts or \
                canonical_json(old_parts[key]) != canonical_json(parts[key]):
            if key == "software versions":
                diffs.append(f"software versions ({label}: {old_parts.get(key)}, "
                             f"now: {parts.get(key)})")
            else:
                diffs.append(f"{key} ({label}: {old_summary.get(key, '?')}, "
                             f"now: {summary.get(key, '?')})")
    return "; ".join(diffs) if diffs else "unknown differences (record format)"


def mismatch_message(partial, manifest, parts, summary):
    what = differences(manifest, parts, summary)
    return (f"the checkpoint {str(partial)!r} belongs to a different config, not mixing it "
            f"in: {what}. Run the original config again to finish it, or discard it: "
            f"delete the directory or run again with fresh=True (kinkmap sweep --fresh)")
