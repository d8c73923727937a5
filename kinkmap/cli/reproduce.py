"""``kinkmap reproduce``: everything ``kinkmap run`` writes, plus the extra maps and the
seed's Figures 1 and 2."""

from __future__ import annotations

from . import UI
from .options import SCALE_HELP, number, path, scale
from .run import render

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``reproduce`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "reproduce", parents=[common], help="regenerate every figure and map under results/",
        description="Everything 'kinkmap run' writes, computed afresh, plus omega_NAME.png, "
                    "r_kappa_max_NAME.png and the seed's Figures 1 (figure1_seed.png: "
                    "kappa(s) by EBM, RK4 and the exact solution) and 2 (figure2_seed.png: "
                    "the rod's centreline for D = 0.8 and 0.5). Benchmarks are separate "
                    "(benchmarks/). Files the same scene wrote before are replaced; any "
                    "other file in the way is refused unless --force.",
        epilog="examples:\n"
               "  kinkmap reproduce                    # every figure and map into results/\n"
               "  kinkmap reproduce --scale 0.1 -o quick")
    path(p.add_argument("--out", "-o", default="results", metavar="DIR",
                        help="output directory (default: results/)"), directory=True)
    path(p.add_argument("--scene", metavar="FILE",
                        help="a scene TOML file instead of the default"))
    p.add_argument("--scale", type=scale, default=1.0, metavar="F", help=SCALE_HELP)
    p.add_argument("--m", type=number, default=None, metavar="M",
                   help="the seed's m for Figure 2's torsion tau = m/2 + J/kappa^2 (the "
                        "seed gives none; default from the scene, 0.2)")
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Render the scene with the seed's figures into ``args.out``."""
    return render(args, ui, figures=True)
