"""Figure files: the formats kinkmap writes (by suffix), and the job key a PNG, PDF or
SVG figure carries (:func:`figure_metadata` writes it, :func:`figure_job` reads it).

Matplotlib renders; this module only names the formats and reads and writes the key, so
that nothing here imports matplotlib.
"""

from __future__ import annotations

import os
import re
import struct

from .keys import JOB_ATTR

FIGURE_FORMATS = ("eps", "jpeg", "jpg", "pdf", "png", "ps", "raw", "rgba", "svg", "svgz",
                  "tif", "tiff", "webp")
"""Figure file formats (suffixes) kinkmap writes: matplotlib's Agg, PDF, PS and SVG
canvases (pgf needs LaTeX and is not offered)."""


def figure_format(path: str | os.PathLike, parameter: str = "path") -> str:
    """The format of figure file `path` from its suffix, checked before any work.

    Raises
    ------
    ValueError
        For a suffix that is not one of :data:`FIGURE_FORMATS`, naming `parameter`.
    """
    suffix = os.path.splitext(os.fspath(path))[1]
    fmt = suffix.lstrip(".").lower()
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"{parameter} {os.fspath(path)}: cannot write a figure there: "
                         f"unknown format {suffix or '(no suffix)'!r}; use one of "
                         f"{', '.join('.' + k for k in FIGURE_FORMATS)}")
    return fmt


KEYED_FIGURE_FORMATS = ("png", "pdf", "svg")
"""Figure formats that carry their job key (:func:`figure_metadata`)."""

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PDF_SIGNATURE = b"%PDF"
_JOB_PREFIX = JOB_ATTR + "="      # PDF Keywords and SVG dc:identifier hold "kinkmap_job=KEY"
_MAX_SCANNED = 1 << 26            # bytes of a PDF or SVG searched for the key


def figure_metadata(fmt: str, job: str | None) -> dict:
    """The ``metadata`` argument of :meth:`matplotlib.figure.Figure.savefig` that stores
    the job key `job` in a figure of format `fmt` (``{}`` if there is none to store or
    the format cannot hold it): a PNG text chunk ``kinkmap_job``, the PDF ``Keywords``
    or the SVG ``dc:identifier`` ``"kinkmap_job=KEY"``. :func:`figure_job` reads them."""
    if not job:
        return {}
    fmt = fmt.lower()
    if fmt == "png":
        return {JOB_ATTR: job}
    if fmt == "pdf":
        return {"Keywords": _JOB_PREFIX + job}
    if fmt == "svg":
        return {"Identifier": _JOB_PREFIX + job}
    return {}


def _png_text(path: str, keyword: str) -> str | None:
    """The tEXt chunk `keyword` of the PNG file `path` (None if absent or not a PNG)."""
    with open(path, "rb") as fh:
        if fh.read(8) != _PNG_SIGNATURE:
            return None
        for _ in range(10_000):  # a bound: real PNGs have a few dozen chunks
            head = fh.read(8)
            if len(head) < 8:
                return None
            length, kind = struct.unpack(">I4s", head)
            if kind == b"IEND" or length > 1 << 26:
                return None
            if kind != b"tEXt":
                fh.seek(length + 4, os.SEEK_CUR)
                continue
            key, _, value = fh.read(length).partition(b"\0")
            fh.seek(4, os.SEEK_CUR)
            if key.decode("latin-1") == keyword:
                return value.decode("latin-1")
    return None


_TEXT_JOB = re.compile(rb"(?:/Keywords \(|<dc:identifier>)" + re.escape(_JOB_PREFIX.encode())
                       + rb"([A-Za-z0-9_.-]+:[0-9a-f]+)[)<]")


def figure_job(path: str) -> str | None:
    """The job key of the PNG, PDF or SVG figure file `path` (see
    :func:`figure_metadata`), or None (another file, or no key)."""
    with open(path, "rb") as fh:
        head = fh.read(8)
    if head == _PNG_SIGNATURE:
        return _png_text(path, JOB_ATTR)
    if head.startswith(_PDF_SIGNATURE) or head.lstrip().startswith(b"<"):
        with open(path, "rb") as fh:
            found = _TEXT_JOB.search(fh.read(_MAX_SCANNED))
        return found.group(1).decode("ascii") if found else None
    return None
