"""``kinkmap convert A B``: a map from one format into the other (netCDF <-> zarr)."""

from __future__ import annotations

from pathlib import Path

from ..text import shape_text
from . import EXIT_OK, UI
from .options import path

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``convert`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "convert", parents=[common], help="copy a map between netCDF (.nc) and zarr (.zarr)",
        description="Read a map (checked as 'kinkmap info' checks it: schema, flags, "
                    "checksums; a partial zarr store is refused) and write it in the format "
                    "its destination names: a path ending in .zarr is a zarr store, any "
                    "other a netCDF4 file. Values are copied bit for bit; the destination "
                    "is written atomically. An existing destination is replaced only if it "
                    "is a copy of the same map (the same job key) or with --force.",
        epilog="examples:\n"
               "  kinkmap convert my.nc my.zarr        # my.nc from 'kinkmap sweep'\n"
               "  kinkmap convert my.zarr copy.nc")
    path(p.add_argument("source", metavar="A", help="the map to read (MAP.nc or MAP.zarr)"))
    path(p.add_argument("destination", metavar="B", help="the map to write (MAP.zarr or MAP.nc)"))
    p.set_defaults(func=execute)


def execute(args, ui: UI) -> int:
    """Copy ``args.source`` into ``args.destination``."""
    from ..io import check_distinct, check_output, map_format, map_job, open_map, save_map

    src, dst = Path(args.source), Path(args.destination)
    check_distinct({"A": src, "B": dst})
    fmt = map_format(dst)                  # the format B names (.zarr: a store)
    ds = open_map(src, chunks={})          # lazy: streamed chunk by chunk
    try:
        # B carries A's job key: converting A again rewrites it, another map is refused
        check_output(dst, directory=fmt.directory, overwrite=args.force,
                     job=map_job(ds), parameter="B", how="--force")
        dst.parent.mkdir(parents=True, exist_ok=True)
        save_map(ds, dst, overwrite=args.force)
    finally:
        ds.close()
    ui.say(f"wrote {dst} ({fmt.noun}): {shape_text(open_map(dst))}")
    return EXIT_OK
