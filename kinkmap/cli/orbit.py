"""``kinkmap orbit``: one parameter point by one or more methods, as a table (and a figure)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..solvers import METHODS, get_method, orbit, reference_method, trajectory
from . import EXIT_OK, UI
from .options import (figure_look, figure_options, look_key, method_option_values,
                      method_options, model_options, number, path, salt_from_pairs,
                      salt_option)
from .plot import save_drawing

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``orbit`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "orbit", parents=[common], help="one parameter point: regime, frequency, kink",
        description="Solve Eq. 9 at one point by one or more methods and print the regime, "
                    "omega, period, kink arclength and curvature range. --plot draws kappa(s) "
                    "and the 3-D centreline (Frenet-Serret, torsion tau = m/2 + J/kappa^2).",
        epilog="examples:\n"
               "  kinkmap orbit --D 0.5 --sigma1 0.01\n"
               "  kinkmap orbit --D 0.5 --eta 0.1 --method all --plot orbit.png")
    p.add_argument("--D", type=number, required=True, metavar="D",
                   help="initial curvature kappa(0), 0 < |D| < 1/r (1/l)")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--sigma1", type=number, metavar="S", help="interfacial factor sigma/A")
    group.add_argument("--eta", type=number, metavar="ETA",
                       help="salt concentration (mol/L), mapped to sigma1 by Eq. 12")
    model_options(p)
    salt_option(p)
    p.add_argument("--method", default=reference_method().name, metavar="M[,M...]",
                   help=f"{', '.join(METHODS)}, or a comma-separated list, or 'all' "
                        f"(default {reference_method().name})")
    method_options(p)
    path(p.add_argument("--plot", metavar="FIG.png", help="draw kappa(s) and the centreline"))
    # the default is kinkmap.seed.DEFAULT_M, set in execute: kinkmap.seed loads xarray and
    # the kernels, too much for `kinkmap --help` (tests/cli/test_start.py checks the text)
    p.add_argument("--m", type=number, default=None, metavar="M",
                   help="the seed's m for the torsion in --plot (default 0.2, our "
                        "choice)")
    p.add_argument("--periods", type=number, default=2.0,
                   help="arclength drawn by --plot, in periods (default 2)")
    figure_options(p)
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Print the orbit at ``args.D`` by each of ``args.method`` (and draw it)."""
    from ..describe import format_number as g
    from ..describe import text_table
    from ..io import check_output, job_key
    from ..seed import DEFAULT_M

    if args.m is None:
        args.m = DEFAULT_M
    names = list(METHODS) if args.method.strip() == "all" else \
        [m.strip() for m in args.method.split(",") if m.strip()]
    if not names:
        raise ValueError(f"--method is empty; give {', '.join(METHODS)} or a list")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"--method names {', '.join(map(repr, twice))} more than once "
                         f"(--method {args.method}); give each method once")
    options = method_option_values(args, names)
    sigma1 = args.sigma1
    if args.eta is not None:
        salt = salt_from_pairs(args.salt)
        sigma1 = float(salt.sigma1(args.eta))
        law = "Eq. 12, illustrative parameters" if salt.illustrative else salt.label()
        ui.out(f"eta = {g(args.eta)} mol/L -> sigma1 = {g(sigma1, 8)} (salt model {law})")
    elif args.salt:
        raise ValueError("--salt needs --eta (the salt model maps eta to sigma1)")
    job = None
    if args.plot:                          # refused before anything is computed
        job = job_key("figure", {"orbit": {
            "D": args.D, "sigma1": sigma1, "c": args.c, "J": args.J, "r": args.r,
            "methods": names, "options": options, "m": args.m, "periods": args.periods},
            **look_key(figure_look(args))})
        check_output(args.plot, overwrite=args.force, job=job, parameter="--plot",
                     how="--force")
    rows, periods = [], []
    for name in names:
        res = orbit(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=name,
                    **options.get(name, {}))
        periods.append(res.period)
        notes = [f"{field} {_note(getattr(res, field))}"
                 for field in get_method(res.method).summary_fields]
        rows.append([res.method, res.regime, g(res.omega, 10), g(res.period, 10),
                     g(res.s_kink, 10), g(res.kappa_min, 10), g(res.kappa_max, 10),
                     "; ".join(notes)])
    ui.out(f"Eq. 9 from rest at D = {g(args.D)}: sigma1 = {g(sigma1, 8)}, c = {g(args.c)}, "
           f"J = {g(args.J)}, r = {g(args.r)}")
    for line in text_table(rows, ["method", "regime", "omega", "period", "s_kink",
                                  "kappa_min", "kappa_max", "notes"]):
        ui.out(line)
    if args.plot:
        _draw(args, sigma1, names, options, ui, job, periods)
    return EXIT_OK


def _note(value) -> str:
    from ..describe import format_number as g

    return value if isinstance(value, str) else g(value, 2)


def _draw(args, sigma1, names, options, ui: UI, job: str, periods) -> None:
    """kappa(s) by each method and the reference orbit's centreline, into ``args.plot``
    (carrying the job key `job`), sampled to resolve the `periods` of the methods."""
    from .. import plot  # matplotlib only when drawing
    from ..centerline import centerline, torsion_from_curvature
    from ..seed import shown_length

    if not (math.isfinite(args.periods) and args.periods > 0):
        raise ValueError(f"--periods must be > 0, got {args.periods!r}")
    reference = reference_method().name
    length = shown_length(args.D, sigma1, c=args.c, J=args.J, r=args.r,
                          periods=args.periods)
    # enough samples per period for what is drawn: a line, an envelope or points
    periods = [p for p in periods if math.isfinite(p) and p > 0] or None
    s, s_rod = plot.orbit_samples(length, periods)
    trajs = [trajectory(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=name, s=s,
                        **options[name]) for name in names]
    base = trajectory(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=reference,
                      s=s_rod)
    kappa = base["kappa"].values
    ok = np.isfinite(kappa)
    cl = None
    if np.count_nonzero(ok) >= 2:
        tau = torsion_from_curvature(kappa[ok], args.J, args.m)
        cl = centerline(s_rod[ok], kappa[ok], tau).to_dataset()
        cl.attrs.update({"m": args.m, "method": reference})
    save_drawing(lambda: plot.orbit_figure(trajs, cl), Path(args.plot),
                 look=figure_look(args), overwrite=args.force, job=job)
    ui.say(f"wrote {args.plot}")
