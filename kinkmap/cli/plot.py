"""``kinkmap plot``: a phase diagram or any variable of a saved map.

:func:`draw_map` is shared with ``kinkmap sweep --plot``. A map with more dimensions than
the plot is sliced (``--sel DIM=VALUE``, or each further dimension's first value, which a
note and the title name) or spread over panels (``--facet DIM``). A selection outside the
grid is refused; between grid points the nearest grid value is used and named.
"""

from __future__ import annotations

from pathlib import Path

from ..estimate import estimate_figure, map_bytes
from . import EXIT_OK, UI, output_path
from . import options
from .options import key_value, path

__all__ = ["add_parser", "execute", "draw_map", "plot_job", "save_drawing"]


def add_parser(subparsers, common) -> None:
    """Add ``plot`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "plot", parents=[common], help="a phase diagram or any variable of a saved map",
        description="Draw a saved map: the kink phase diagram (regimes, with the traced "
                    "exact and EBM boundaries) or any variable with a colour scale. "
                    "Variables: the map's own (see 'kinkmap info') and the derived "
                    "ebm_error (|EBM omega relative error|) and r_kappa_max. A base name "
                    "such as omega picks omega_exact in a multi-method map.",
        epilog="examples:\n"
               "  kinkmap plot my.nc -o phase.png      # my.nc from 'kinkmap sweep'\n"
               "  kinkmap plot my.nc --var omega --log -o omega.png\n"
               "  kinkmap plot my.nc --figsize 3.4,2.8 --style seaborn-v0_8-paper -o a.pdf")
    path(p.add_argument("map", metavar="MAP.nc"))
    path(p.add_argument("-o", "--output", metavar="FIG.png",
                        help="the figure (.png, .pdf, .svg; default: MAP's name with .png, or "
                             "_VAR.png for --var)"))
    p.add_argument("--var", default=None, metavar="NAME",
                   help="the variable (default: regime, i.e. the phase diagram)")
    p.add_argument("--x", default=None, metavar="DIM", help="dimension across (default D)")
    p.add_argument("--y", default=None, metavar="DIM",
                   help="dimension up (default sigma1 or eta)")
    p.add_argument("--sel", type=key_value, action="append", default=[],
                   metavar="DIM=VALUE",
                   help="the value of a further dimension (repeatable; inside its grid, "
                        "the nearest grid value between grid points, named in the title; "
                        "default: its first value)")
    p.add_argument("--facet", default=None, metavar="DIM",
                   help="one panel per value of DIM in one figure, on a shared colour "
                        "scale (at most 16 values)")
    p.add_argument("--no-boundary", action="store_true",
                   help="do not trace and overlay the kink boundaries")
    scale = p.add_mutually_exclusive_group()
    scale.add_argument("--log", dest="log", action="store_const", const=True, default=None,
                       help="log colour scale")
    scale.add_argument("--linear", dest="log", action="store_const", const=False,
                       help="linear colour scale")
    p.add_argument("--title", default=None, help="the figure's title")
    options.figure_options(p)
    p.set_defaults(func=execute)


def plot_job(source: str, *, var=None, x=None, y=None, sel=None, boundary=True, log=None,
             title=None, facet=None, look=None) -> str:
    """The job key of a figure of the map (or boundary) whose key is `source`
    (:func:`kinkmap.io.map_job`), drawn with :func:`draw_map`'s settings and the figure
    flags' `look` (:func:`~kinkmap.cli.options.figure_look`): the same command on the
    same map rewrites its own figure, anything else needs ``--force``."""
    from ..io import job_key

    return job_key("figure", {"source": source, "var": var, "x": x, "y": y,
                              "sel": dict(sel or {}), "boundary": boundary, "log": log,
                              "title": title, "facet": facet,
                              "dpi": options.complete_look(look)["dpi"],
                              **options.look_key(look)})


def save_drawing(build, out: Path, *, look=None, overwrite=False, job=None,
                 what: str = "figure", tips=None):
    """Draw the figure ``build()`` under the `look`'s matplotlib style, give it the
    look's size, check its pixels (a BudgetError before rendering) and save it to `out`
    (:func:`kinkmap.plot.save_figure`). Returns the figure."""
    import contextlib

    import matplotlib.style

    from .. import plot  # matplotlib only when drawing

    look = options.complete_look(look)
    with (matplotlib.style.context(look["style"]) if look["style"]
          else contextlib.nullcontext()):
        fig = build()
        if look["figsize"]:
            fig.set_size_inches(look["figsize"])
        estimate_figure(fig, look["dpi"], what=what, tips=tips).check()
        plot.save_figure(fig, output_path(out), overwrite=overwrite, job=job,
                         dpi=look["dpi"])
    return fig


def draw_map(ds, out: Path, ui: UI, *, var=None, x=None, y=None, sel=None, boundary=True,
             log=None, title=None, facet=None, look=None, overwrite=False,
             job=None) -> None:
    """Draw variable `var` of map `ds` (default: the phase diagram) into `out`.

    A 2-D slice is chosen first (further dimensions at `sel`, or at their first value,
    which a note and the title name), or a 3-D one with `facet` (one panel per value);
    with `boundary` the traced kink boundaries are overlaid (each panel its own). An
    existing `out` is replaced only with `overwrite` or if it carries the key `job`
    (default :func:`plot_job` of these settings), checked before drawing; `look` is
    the figure flags' (:func:`~kinkmap.cli.options.figure_look`).
    """
    from ..describe import format_number
    from ..io import check_output, map_job
    from ..scene import map_boundary
    from ..variables import is_regime

    if job is None:
        job = plot_job(map_job(ds), var=var, x=x, y=y, sel=sel, boundary=boundary, log=log,
                       title=title, facet=facet, look=look)
    check_output(out, overwrite=overwrite, job=job, parameter="the figure", how="--force")
    from .. import plot  # matplotlib only when drawing

    if facet is not None:
        plot.check_facet(ds, facet)       # refuse a bad facet before any slicing
    # BudgetError before the slice is read: its memory and the drawing's
    plot.estimate_map_plot(ds, var or "regime", x=x, y=y, sel=sel, facet=facet).check()
    ds2, picked = plot.select_2d(ds, x=x, y=y, sel=sel, facet=facet)
    for dim, value in picked.items():
        ui.note(f"showing {dim} = {format_number(value)} (the first of {ds.sizes[dim]} "
                f"values); choose another with --sel {dim}=VALUE, or draw them all with "
                f"--facet {dim}")
    name = var or "regime"
    da = plot.get_variable(ds2, name)

    def build():
        if facet is not None:
            return plot.facet_figure(ds2, name, facet=facet, x=x, y=y,
                                     boundary=map_boundary if boundary else None, log=log,
                                     title=title)
        bnd = map_boundary(ds2) if boundary else None
        if is_regime(da):
            return plot.phase_diagram(ds2, name, x=x, y=y, boundary=bnd, title=title)
        return plot.map_plot(ds2, name, x=x, y=y, boundary=bnd, log=log, title=title)

    # BudgetError before the pixels are rendered (a facet figure at 1200 dpi is 361 Mpx)
    save_drawing(build, out, look=look, overwrite=overwrite, job=job,
                 what="facet figure" if facet is not None else "figure",
                 tips=[f"no --facet {facet}, or --sel on it"] if facet else None)
    empty = plot.why_empty(ds2, name, facet=facet)   # the figure's axes say it too
    if empty:
        ui.note(empty)
    ui.say(f"wrote {out} ({da.name})")


def execute(args, ui: UI) -> int:
    """Draw ``args.map`` into ``args.output`` (default: beside the map); a boundary file
    (``kinkmap boundary -o B.nc``) is drawn against D."""
    from ..boundary import open_boundary, peek_is_boundary
    from ..io import check_output, map_job, open_map

    where = "-o" if args.output else "the figure"
    if peek_is_boundary(args.map):
        from .. import plot  # matplotlib only when drawing

        unused = [flag for flag, given in (
            ("--var", args.var), ("--x", args.x), ("--y", args.y), ("--sel", args.sel),
            ("--facet", args.facet), ("--log/--linear", args.log is not None)) if given]
        if unused:
            raise ValueError(f"{args.map} is a boundary file, drawn against D as it is; "
                             f"{', '.join(unused)} appl{'y' if len(unused) > 1 else 'ies'} "
                             "to maps only")

        out = Path(args.output) if args.output else Path(args.map).with_suffix(".png")
        bnd = open_boundary(args.map)          # BudgetError before it is read whole
        look = options.figure_look(args)
        job = plot_job(map_job(bnd), title=args.title, look=look)
        check_output(out, overwrite=args.force, job=job, parameter=where, how="--force")
        save_drawing(lambda: plot.boundary_plot(bnd, title=args.title), out, look=look,
                     overwrite=args.force, job=job)
        ui.say(f"wrote {out} (boundary)")
        return EXIT_OK
    lazy = open_map(args.map, chunks={})     # its sizes: can it be read whole?
    try:
        return _draw_file(args, ui, lazy, where)
    finally:
        lazy.close()


def _draw_file(args, ui: UI, lazy, where: str) -> int:
    """``kinkmap plot MAP``: the map read whole if it fits in memory with its figure
    (:func:`kinkmap.plot.estimate_map_plot`), else only the figure's slice of `lazy`."""
    from ..io import check_output, map_job, open_map

    sel = {}
    for dim, value in args.sel:
        if dim in sel:
            raise ValueError(f"--sel {dim} is given twice ({dim}={sel[dim]:g} and "
                             f"{dim}={value}); give each dimension once")
        try:
            sel[dim] = float(value)
        except ValueError:
            raise ValueError(f"--sel {dim}={value}: {value!r} is not a number") from None
    if args.output:
        out = Path(args.output)
    else:
        stem = Path(args.map).stem + (f"_{args.var}" if args.var else "")
        out = Path(args.map).with_name(stem + ".png")
    settings = dict(var=args.var, x=args.x, y=args.y, sel=sel, boundary=not args.no_boundary,
                    log=args.log, title=args.title, facet=args.facet,
                    look=options.figure_look(args))
    from .. import plot  # matplotlib only when drawing

    whole = plot.estimate_map_plot(lazy, args.var or "regime", x=args.x, y=args.y, sel=sel,
                                   facet=args.facet, loaded=map_bytes(lazy), source=args.map)
    if whole.memory_short:
        ds = lazy            # too big to read whole: draw_map reads the slice it draws
    else:
        lazy.close()
        ds = open_map(args.map)
    job = plot_job(map_job(ds), **settings)
    check_output(out, overwrite=args.force, job=job, parameter=where, how="--force")
    draw_map(ds, out, ui, **settings, overwrite=args.force, job=job)
    return EXIT_OK
