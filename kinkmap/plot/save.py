"""Writing a figure to a file, atomically and never over a file this job did not write
(:func:`save_figure`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

from .. import checks
from ..estimate import estimate_figure
from ..io import figure_format, figure_metadata, write_output


@checks.checked
def save_figure(fig: Figure, path, *, overwrite: bool = False, job: str | None = None,
                dpi: int = 150) -> Path:
    """Write `fig` to `path` atomically (format from the suffix: png, pdf, svg ...).

    The figure is rendered to a temporary file in the same directory, then moved onto
    `path`; on error the temporary file is removed and `path` is left as it was. An
    existing file is replaced only with ``overwrite=True`` or if it carries the same job
    key `job` (:func:`kinkmap.io.check_output`), checked before rendering; the key is
    stored in the figure (a PNG text chunk ``kinkmap_job``, the PDF Keywords, the SVG
    ``dc:identifier``; other formats cannot hold it, so only ``overwrite=True`` replaces
    them).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        The figure file; its directory must exist.
    overwrite : bool, default False
        Replace whatever file is at `path` (never a directory).
    job : str, optional
        The key of the job drawing `fig` (:func:`kinkmap.io.job_key`); without one, an
        existing file is refused unless `overwrite`.
    dpi : int, default 150

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    kinkmap.io.OutputExistsError
        (a ValueError) If `path` holds a file this job did not write, or a directory.
    ValueError
        If the suffix is not a format matplotlib writes.
    OSError
        If the directory does not exist or is not writable.
    """
    checks.instance("fig", fig, Figure, "a matplotlib Figure")
    path = Path(checks.path("path", path))
    dpi = checks.count("dpi", dpi, minimum=10, maximum=1200)
    fmt = figure_format(path)
    estimate_figure(fig, dpi).check()          # BudgetError before anything is rendered
    metadata = figure_metadata(fmt, job)

    def render(tmp):
        # SVG element ids from a fixed salt, not random ones: the same figure, the same bytes
        with matplotlib.rc_context({"svg.hashsalt": job or "kinkmap"}):
            fig.savefig(tmp, format=fmt, dpi=dpi, **({"metadata": metadata} if metadata else {}))
    write_output(path, render, overwrite=overwrite, job=job)
    return path
