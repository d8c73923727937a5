"""``kinkmap boundary``: the traced kink boundary as a table, a .csv or a netCDF file.

The arguments become one :class:`kinkmap.boundary_plan.BoundaryPlan`, estimated and
then traced. Before it starts, the estimate (:mod:`kinkmap.budget`: points, memory, disk, expected
time from a pilot of a few D values) is printed, and a boundary that does not fit is
refused (exit 2); ``--dry-run`` prints the estimate and stops. A long boundary draws a
progress bar on stderr.
"""

from __future__ import annotations

from pathlib import Path

from ..config import parse_axis_text
from ..solvers import boundary_tracer
from . import EXIT_OK, UI, output_path
from .progress import ProgressBar
from .options import (check_clashes, figure_look, figure_options, key_value, look_key,
                      model_options, number, option_help, pair, path, salt_from_pairs,
                      salt_option)
from .plot import save_drawing

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``boundary`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "boundary", parents=[common], help="the traced kink boundary as a table or netCDF",
        description="For each D the critical sigma1 above which the orbit kinks (exact "
                    "classifier, bisection), beside the EBM's prediction (where Eq. 11's "
                    "omega^2 changes sign); with --along eta the critical salt "
                    "concentration (kinks below it where the tension falls with eta, above "
                    "it where it rises). --over NAME=AXIS traces it over c, J, r or a salt "
                    "parameter too (an N-D boundary, written with -o FILE.nc).",
        epilog="examples:\n"
               "  kinkmap boundary --D 0.1,0.5,0.9 --c 0.01\n"
               "  kinkmap boundary --D 0.05:0.95:10 -o b.nc --plot b.png")
    p.add_argument("--D", default="0.05:0.95:19", metavar="AXIS",
                   help="initial curvatures: a number, a list a,b,c, or start:stop:num[:log] "
                        "(default 0.05:0.95:19)")
    p.add_argument("--along", choices=("sigma1", "eta"), default="sigma1",
                   help="trace in sigma1 (default) or in concentration eta")
    model_options(p)
    salt_option(p)
    p.add_argument("--sigma1-range", type=pair, default=(-1e4, 1e4), metavar="LOW,HIGH",
                   help="searched sigma1 interval (default -1e4,1e4)")
    p.add_argument("--eta-range", type=pair, default=None, metavar="LOW,HIGH",
                   help="searched concentrations in mol/L (default 0,10 clipped to the salt "
                        "law's validity range)")
    p.add_argument("--rtol", type=number, default=1e-12, help="bisection tolerance")
    variant = boundary_tracer().boundary_option
    p.add_argument("--variant", default=variant.default, choices=variant.choices,
                   help=f"EBM variant: {option_help(variant)}")
    path(p.add_argument("-o", "--output", metavar="FILE",
                        help="write a .nc (netCDF) or .csv file instead of printing the table"))
    path(p.add_argument("--plot", metavar="FIG.png", help="draw the boundary against D"))
    figure_options(p)
    p.add_argument("--over", type=key_value, action="append", default=[], metavar="NAME=AXIS",
                   help="also trace over c, J, r or a salt parameter (e.g. sigma0=0.06,0.072 "
                        "or c=-0.5:0.5:11; repeatable); the boundary is then N-D and needs "
                        "-o FILE.nc")
    p.add_argument("--dry-run", action="store_true",
                   help="print the estimate (points, memory, disk, expected time from a "
                        "pilot of a few D values) and stop: nothing is traced or written")
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Trace the boundary over ``args.D``; print it or write ``args.output``."""
    from ..boundary import REASON_NAMES, run_boundary
    from ..boundary_plan import BoundaryPlan
    from ..budget import estimate_boundary
    from ..describe import format_number as g
    from ..describe import text_table
    from ..io import save_csv

    D = parse_axis_text("D", args.D)
    kwargs = dict(along=args.along, c=args.c, J=args.J, r=args.r, rtol=args.rtol,
                  ebm_variant=args.variant)
    if args.along == "eta":
        kwargs["salt"] = salt_from_pairs(args.salt)
        kwargs["eta_range"] = args.eta_range
    else:
        if args.salt:
            raise ValueError("--salt needs --along eta")
        kwargs["sigma1_range"] = args.sigma1_range
    check_clashes(args, args.over)
    for name, text in args.over:
        kwargs[name] = parse_axis_text(name, text)
    if args.over and not (args.output and Path(args.output).suffix.lower() == ".nc"):
        # before any work: the N-D boundary has nowhere to go
        raise ValueError("--over gives an N-D boundary: write it with -o FILE.nc "
                         "(then kinkmap info / kinkmap plot FILE.nc)")
    plan = BoundaryPlan(D, **kwargs)        # checked once: estimated, then traced
    est = estimate_boundary(plan, output=args.output, pilot=True).check()
    if args.dry_run:
        ui.out(f"kinkmap boundary: {est.summary()}")
        ui.out("dry run: nothing traced or written")
        return EXIT_OK
    job, figure_job = _check_outputs(args, D, kwargs)     # before any work
    # the estimate beside the table's stdout: on stderr unless the boundary goes to a file
    (ui.say if args.output else ui.note)(f"kinkmap boundary: {est.summary()}")
    bar = ProgressBar(enabled=None if not ui.quiet else False)
    try:
        bnd = run_boundary(plan, progress=bar)
    finally:
        bar.close()
    if args.over:
        out = output_path(args.output)
        _write_netcdf(bnd, out, args, job)
        ui.say(f"wrote {out}: kink boundary over {' x '.join(bnd.sigma1_critical.dims)}")
        if args.plot and "D" in bnd.dims:
            from .. import plot  # matplotlib only when drawing

            save_drawing(lambda: plot.boundary_plot(bnd), Path(args.plot),
                         look=figure_look(args), overwrite=args.force, job=figure_job)
            ui.say(f"wrote {args.plot}")
        return EXIT_OK
    if bnd["sigma1_critical"].ndim == 0:
        bnd = bnd.expand_dims("D")
    reasons = ["reason", "reason_ebm"]
    cols = ["D", *(k for k in plan.along.names if k not in reasons)]
    if "eta_critical_stderr" in bnd:        # a calibrated salt law's
        cols.append("eta_critical_stderr")

    def rows(fmt):
        out = []
        for i in range(bnd.sizes["D"]):
            row = [fmt(bnd[c].values[i]) for c in cols]
            row += [REASON_NAMES[int(bnd[r].values[i])] for r in reasons]
            out.append(row)
        return out

    head = (f"kink boundary ({plan.along.rule(plan.salt)}); c = {g(args.c)}, J = {g(args.J)}, r = {g(args.r)}"
            f", EBM variant {args.variant}")
    if args.output:
        out = output_path(args.output)
        suffix = out.suffix.lower()
        if suffix == ".nc":
            _write_netcdf(bnd, out, args, job)
        else:                  # .csv (checked first): a CSV cannot carry the job key
            save_csv(out, cols + reasons, rows(lambda x: repr(float(x))),
                     overwrite=args.force, parameter="-o", how="--force")
        ui.say(f"wrote {out}: {head}")
    else:
        ui.out(head)
        for line in text_table(rows(lambda x: g(x, 10)), cols + reasons):
            ui.out(line)
    if args.plot:
        from .. import plot  # matplotlib only when drawing

        save_drawing(lambda: plot.boundary_plot(bnd), Path(args.plot),
                     look=figure_look(args), overwrite=args.force, job=figure_job)
        ui.say(f"wrote {args.plot}")
    return EXIT_OK


def _check_outputs(args, D, kwargs) -> tuple[str, str]:
    """Refuse, before the boundary is traced, a bad or occupied ``-o`` / ``--plot``
    (without ``--force``); returns the job keys of the boundary and of its figure."""
    from ..io import check_distinct, check_output, figure_format, job_key

    job = job_key("boundary", {"D": D, **kwargs})
    figure_job = job_key("figure", {"boundary": job, **look_key(figure_look(args))})
    check_distinct({"-o": args.output, "--plot": args.plot})
    if args.plot:
        figure_format(args.plot, "--plot")
    if args.output:
        suffix = Path(args.output).suffix.lower().lstrip(".")
        if suffix not in ("nc", "csv"):
            raise ValueError(f"-o {args.output}: give a .nc (netCDF) or .csv file name")
        check_output(args.output, overwrite=args.force, job=job if suffix == "nc" else None,
                     parameter="-o", how="--force")
    if args.plot:
        check_output(args.plot, overwrite=args.force, job=figure_job, parameter="--plot",
                     how="--force")
    return job, figure_job


def _write_netcdf(bnd, out, args, job) -> None:
    """The boundary into the netCDF file `out`, atomically, carrying its job key."""
    from ..io import save_netcdf

    save_netcdf(bnd, out, job=job, overwrite=args.force, parameter="-o", how="--force")
