"""kinkmap's own temporary names, and the removal of those a killed process left.

One builder (:func:`temporary_path`) and its readers (:func:`parse_temporary` for a base
name, :func:`strip_temporaries` for a message): ``.NAME.tmp-PID-HEX`` (being written)
and ``.NAME.old-PID-HEX`` (a zarr store being replaced, renamed aside), beside NAME. A
dead process's temporaries are removed only once proven kinkmap's: by name, by a dead
pid of this machine, and by content (:func:`stale_temporaries`).
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import warnings
from collections.abc import Callable
from typing import Any

_KINDS = "tmp|old"
_TEMP_NAME = re.compile(r"^\.(?P<name>.+)\.(?P<kind>" + _KINDS
                        + r")-(?P<pid>\d+)-(?P<hex>[0-9a-f]{12})$")
# the same names within a text (a path, a message) and paths inside them: after a
# separator, a quote, a space or "(", or at the start
_TEMP_IN_TEXT = re.compile(r"(?:(?<=[/\\'\"\s(])|^)\.(?P<name>[^/\\'\"\s]+?)\.(?:" + _KINDS
                           + r")-\d+-[0-9a-f]+")


def temporary_path(path: str | os.PathLike, kind: str = "tmp") -> str:
    """A new temporary name beside `path`: ``.{name}.{kind}-{pid}-{12 hex digits}``."""
    directory, name = os.path.split(os.fspath(path))
    return os.path.join(directory, f".{name}.{kind}-{os.getpid()}-{secrets.token_hex(6)}")


def parse_temporary(name: str) -> tuple[str, str, int] | None:
    """``(name it stands for, kind, pid)`` of a :func:`temporary_path` base name, or None.

    >>> parse_temporary(".map.nc.tmp-123-0a1b2c3d4e5f")
    ('map.nc', 'tmp', 123)
    """
    m = _TEMP_NAME.match(name)
    return (m["name"], m["kind"], int(m["pid"])) if m else None


def strip_temporaries(text: str) -> str:
    """`text` (a path or a message) with every :func:`temporary_path` name in it replaced
    by the name it stands for: ``dir/.map.nc.tmp-123-0a1b2c3d4e5f`` -> ``dir/map.nc``.

    >>> strip_temporaries("'/out/.m.zarr.tmp-7-00ff/zarr.json': Permission denied")
    "'/out/m.zarr/zarr.json': Permission denied"
    """
    return _TEMP_IN_TEXT.sub(lambda m: m.group("name"), text)


class KinkmapFileWarning(UserWarning):
    """kinkmap removed or restored a file of its own (a killed process's temporary)."""


KinkmapFileWarning.__module__ = "kinkmap.io"  # its public name, in tracebacks and pickles


_MAGIC = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89PNG\r\n\x1a\n",
          b"%PDF", b"<?xml", b"<svg")


def _looks_written_by_us(p: str) -> bool:
    """Whether the temporary `p` holds what kinkmap writes there: a file that is empty or
    starts as a netCDF/HDF5, PNG, PDF or SVG file does, a directory whose entries are a
    zarr store's (``zarr.json`` and arrays) does; anything else may be the user's."""
    if os.path.islink(p):
        return False
    if os.path.isdir(p):
        return all(e == "zarr.json" or os.path.isdir(os.path.join(p, e))
                   for e in os.listdir(p))
    if not os.path.isfile(p):
        return False
    with open(p, "rb") as fh:
        head = fh.read(16)
    return not head or head.startswith(_MAGIC)


def stale_temporaries(path: str | os.PathLike) -> list[str]:
    """kinkmap's temporaries beside `path` that a dead process left behind.

    Only names :func:`temporary_path` makes for `path`, of a process of this machine that
    is no longer alive (:func:`kinkmap.machine.pid_alive`), holding what kinkmap writes
    (:func:`_looks_written_by_us`): a file of the user's that happens to look like one is
    never listed.
    """
    from ..machine import pid_alive

    directory, name = os.path.split(os.path.abspath(os.fspath(path)))
    out = []
    with contextlib.suppress(OSError):
        for entry in sorted(os.listdir(directory)):
            parsed = parse_temporary(entry)
            if parsed is None or parsed[0] != name or parsed[2] == os.getpid() \
                    or pid_alive(parsed[2]):
                continue
            full = os.path.join(directory, entry)
            if _looks_written_by_us(full):
                out.append(full)
    return out


def remove_stale_temporaries(path: str | os.PathLike, *, what: str = "temporary file",
                             warn: Callable[[str], Any] | None = None) -> list[str]:
    """Remove :func:`stale_temporaries` of `path`, saying so for each (``warn(message)``,
    by default a :class:`KinkmapFileWarning`; `what` names the file in the message); a
    store renamed aside (``.old-``) while `path` is missing is put back instead.
    Returns what was removed or restored."""
    import shutil

    if warn is None:
        def warn(message):
            warnings.warn(message, KinkmapFileWarning, stacklevel=4)
    done = []
    for p in stale_temporaries(path):
        parsed = parse_temporary(os.path.basename(p))
        try:
            if parsed[1] == "old" and not os.path.lexists(path):
                os.rename(p, path)
                warn(f"restored {os.fspath(path)!r} from {p!r}, where a killed kinkmap "
                     "process had moved it aside while replacing it")
            else:
                shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
                warn(f"removed {p!r}, a {what} left by a killed kinkmap process")
        except FileNotFoundError:       # another process cleaned it meanwhile
            continue
        done.append(p)
    return done
