"""``kinkmap info``: what a map holds (the text of :func:`kinkmap.describe.describe_map`)."""

from __future__ import annotations

from ..boundary import open_boundary, peek_is_boundary
from ..describe import describe_boundary, describe_map
from ..io import open_map
from . import EXIT_OK, UI

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``info`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "info", parents=[common], help="what a map (or a boundary file) holds",
        description="Dimensions and ranges, scalar parameters, methods and options, the salt "
                    "model, regime counts and the range of every variable of a map.")
    p.add_argument("map", metavar="MAP.nc")
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Describe ``args.map`` (a map, or a boundary from ``kinkmap boundary -o``) on stdout."""
    if peek_is_boundary(args.map):
        lines = describe_boundary(open_boundary(args.map), str(args.map))
    else:
        lines = describe_map(open_map(args.map), str(args.map))
    for line in lines:
        ui.out(line)
    return EXIT_OK
