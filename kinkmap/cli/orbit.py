"""``kinkmap orbit``: one parameter point by one or more methods, as a table (and a figure)."""

from __future__ import annotations

import math

import numpy as np

from ..centerline import centerline, torsion_from_curvature
from ..describe import format_number as g
from ..describe import text_table
from ..solvers import METHODS, orbit, trajectory
from . import EXIT_OK, UI, output_path
from .options import model_options, number, salt_from_pairs, salt_option

__all__ = ["add_parser", "execute"]

_FALLBACK_LENGTH = 50.0  # arclength drawn by --plot when the orbit neither oscillates nor kinks


def add_parser(subparsers, common) -> None:
    """Add ``orbit`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "orbit", parents=[common], help="one parameter point: regime, frequency, kink",
        description="Solve Eq. 9 at one point by one or more methods and print the regime, "
                    "omega, period, kink arclength and curvature range. --plot draws kappa(s) "
                    "and the 3-D centreline (Frenet-Serret, torsion tau = m/2 + J/kappa^2).")
    p.add_argument("--D", type=number, required=True, metavar="D",
                   help="initial curvature kappa(0), 0 < |D| < 1/r (1/l)")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--sigma1", type=number, metavar="S", help="interfacial factor sigma/A")
    group.add_argument("--eta", type=number, metavar="ETA",
                       help="salt concentration (mol/L), mapped to sigma1 by Eq. 12")
    model_options(p)
    salt_option(p)
    p.add_argument("--method", default="exact", metavar="M[,M...]",
                   help="exact, rk4, ebm, or a comma-separated list, or 'all' (default exact)")
    p.add_argument("--rtol", type=number, default=None, help="exact: target relative error")
    p.add_argument("--h", type=number, default=None, help="rk4: step")
    p.add_argument("--s-max", type=number, default=None, dest="s_max",
                   help="rk4: arclength budget")
    p.add_argument("--variant", default=None, choices=("consistent", "published"),
                   help="ebm: Eq. 11 with Eq. 9's 1/r (consistent, default) or as printed")
    p.add_argument("--plot", metavar="FIG.png", help="draw kappa(s) and the centreline")
    p.add_argument("--m", type=number, default=0.2, metavar="M",
                   help="the seed's m for the torsion in --plot (default 0.2, our choice)")
    p.add_argument("--periods", type=number, default=2.0,
                   help="arclength drawn by --plot, in periods (default 2)")
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Print the orbit at ``args.D`` by each of ``args.method`` (and draw it)."""
    names = list(METHODS) if args.method.strip() == "all" else \
        [m.strip() for m in args.method.split(",") if m.strip()]
    if not names:
        raise ValueError("--method is empty; give exact, rk4, ebm or a list")
    options = {"exact": {"rtol": args.rtol}, "rk4": {"h": args.h, "s_max": args.s_max},
               "ebm": {"variant": args.variant}}
    given = [k for k, v in (("--rtol", args.rtol), ("--h", args.h), ("--s-max", args.s_max),
                            ("--variant", args.variant)) if v is not None]
    owner = {"--rtol": "exact", "--h": "rk4", "--s-max": "rk4", "--variant": "ebm"}
    for flag in given:
        if owner[flag] not in names:
            raise ValueError(f"{flag} is an option of method {owner[flag]!r}, which is not "
                             f"among --method {','.join(names)}")
    sigma1 = args.sigma1
    if args.eta is not None:
        salt = salt_from_pairs(args.salt)
        sigma1 = float(salt.sigma1(args.eta))
        ui.out(f"eta = {g(args.eta)} mol/L -> sigma1 = {g(sigma1, 8)} (salt model Eq. 12, "
               "illustrative parameters)")
    elif args.salt:
        raise ValueError("--salt needs --eta (the salt model maps eta to sigma1)")
    rows, results = [], {}
    for name in names:
        opts = {k: v for k, v in options.get(name, {}).items() if v is not None}
        res = orbit(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=name, **opts)
        results[name] = (res, opts)
        notes = []
        if name == "exact":
            notes.append(f"rel_error {g(res.rel_error, 2)}")
        if name == "ebm":
            notes.append(f"ebm_status {res.ebm_status}")
        rows.append([res.method, res.regime, g(res.omega, 10), g(res.period, 10),
                     g(res.s_kink, 10), g(res.kappa_min, 10), g(res.kappa_max, 10),
                     "; ".join(notes)])
    ui.out(f"Eq. 9 from rest at D = {g(args.D)}: sigma1 = {g(sigma1, 8)}, c = {g(args.c)}, "
           f"J = {g(args.J)}, r = {g(args.r)}")
    for line in text_table(rows, ["method", "regime", "omega", "period", "s_kink",
                                  "kappa_min", "kappa_max", "notes"]):
        ui.out(line)
    if args.plot:
        _draw(args, sigma1, names, {name: opts for name, (_, opts) in results.items()}, ui)
    return EXIT_OK


def _draw(args, sigma1, names, options, ui: UI) -> None:
    """kappa(s) by each method and the exact orbit's centreline, into ``args.plot``."""
    from .. import plot  # matplotlib only when drawing

    if not (math.isfinite(args.periods) and args.periods > 0):
        raise ValueError(f"--periods must be > 0, got {args.periods!r}")
    ref = orbit(args.D, sigma1, c=args.c, J=args.J, r=args.r, method="exact")
    if ref.regime == "oscillation":
        s_max = args.periods * ref.period
    elif ref.regime == "kink":
        s_max = ref.s_kink
    else:
        s_max = _FALLBACK_LENGTH
    s = np.linspace(0.0, s_max, 2001)
    trajs = [trajectory(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=name, s=s,
                        **options[name]) for name in names]
    base = next((t for t in trajs if t.attrs["method"] == "exact"), None)
    if base is None:
        base = trajectory(args.D, sigma1, c=args.c, J=args.J, r=args.r, s=s)
    kappa = base["kappa"].values
    ok = np.isfinite(kappa)
    cl = None
    if np.count_nonzero(ok) >= 2:
        tau = torsion_from_curvature(kappa[ok], args.J, args.m)
        cl = centerline(s[ok], kappa[ok], tau).to_dataset()
        cl.attrs.update({"m": args.m, "method": "exact"})
    fig = plot.orbit_figure(trajs, cl)
    out = output_path(args.plot)
    plot.save_figure(fig, out)
    ui.say(f"wrote {out}")
