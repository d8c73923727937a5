"""``kinkmap info``: what a map holds (the text of :func:`kinkmap.describe.describe_map`)."""

from __future__ import annotations

from ..describe import describe_map
from ..io import open_map
from . import EXIT_OK, UI

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``info`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "info", parents=[common], help="what a map holds",
        description="Dimensions and ranges, scalar parameters, methods and options, the salt "
                    "model, regime counts and the range of every variable of a map.")
    p.add_argument("map", metavar="MAP.nc")
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Describe ``args.map`` on stdout."""
    ds = open_map(args.map)
    for line in describe_map(ds, str(args.map)):
        ui.out(line)
    return EXIT_OK
