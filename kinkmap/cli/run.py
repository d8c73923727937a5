"""``kinkmap run``: the kink maps of a scene (default: the embedded one), as netCDF and PNG.

:func:`render` is shared with ``kinkmap reproduce``, which adds the seed's figures. Each
file carries its job key (:mod:`kinkmap.scene`): a rerun of the same scene replaces its
own files in ``--out``; any other file in the way is refused before anything is
computed, unless ``--force``.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..solvers import kernels_cached, kernels_compiled
from . import EXIT_OK, UI, axes_text
from .options import SCALE_HELP, path, scale
from .progress import ProgressBar

__all__ = ["add_parser", "execute", "render"]


def add_parser(subparsers, common) -> None:
    """Add ``run`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "run", parents=[common], help="the kink maps of the default scene, as netCDF and PNG",
        description="Sweep the scene's maps - by default the (sigma1, D) and (eta, D) kink "
                    "maps at the seed's parameters c = 0.01, J = 0, r = 1, exact and EBM - "
                    "and write NAME.nc, phase_NAME.png, s_kink_NAME.png and "
                    "ebm_error_NAME.png for each map. The first run compiles the Numba "
                    "kernels (10-30 s, cached on disk); later runs take seconds. Files the "
                    "same scene wrote before are replaced; any other file in the way is "
                    "refused unless --force.",
        epilog="examples:\n"
               "  kinkmap run                      # the default scene's maps into results/\n"
               "  kinkmap run --scale 0.1 -o quick # a tenth of the points per axis")
    path(p.add_argument("--out", "-o", default="results", metavar="DIR",
                        help="output directory (default: results/; created if missing)"),
         directory=True)
    path(p.add_argument("--scene", metavar="FILE",
                        help="a scene TOML file instead of the embedded default "
                             "(kinkmap/data/default_scene.toml shows the layout)"))
    p.add_argument("--scale", type=scale, default=1.0, metavar="F", help=SCALE_HELP)
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Render the scene's maps into ``args.out``."""
    return render(args, ui, figures=False)


def render(args, ui: UI, *, figures: bool) -> int:
    """Load ``args.scene`` (scaled by ``args.scale``) and render it into ``args.out``,
    saying what is written; with `figures` also the seed's figures (``args.m``)."""
    from ..scene import check_scene_outputs, load_scene, render_scene

    sc = load_scene(args.scene, scale=args.scale)
    out = Path(args.out)
    m = getattr(args, "m", None)
    check_scene_outputs(sc, out, figures=figures, m=m, overwrite=args.force,
                        parameter="output", how="--force")     # before any work
    sizes = ", ".join(f"{name} ({axes_text(kw)})" for name, kw in sc.maps.items())
    ui.say(f"kinkmap {args.command}: {sc.source}: {sizes} -> {out}/")
    cold = not kernels_cached()
    if cold:  # said only when it is true: a warm run loads them in about a second
        ui.say("  (the Numba kernels are not in the on-disk cache yet: compiling them "
               "first, up to a minute; later runs load them)")
    t0 = time.perf_counter()
    bar = ProgressBar(enabled=None if not ui.quiet else False)
    try:
        written = render_scene(
            sc, out, figures=figures, m=m, progress=bar, overwrite=args.force,
            report=lambda path: (bar.close(), ui.say(f"  wrote {path}")))
    finally:
        bar.close()
    compiled = kernels_compiled()
    note = (f" (of which compiling {compiled} Numba kernels not yet cached: a first run)"
            if compiled and not cold else "")
    ui.say(f"{len(written)} files in {time.perf_counter() - t0:.1f} s{note}")
    return EXIT_OK
