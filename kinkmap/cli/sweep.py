"""``kinkmap sweep``: a sweep from a TOML config into a map (netCDF or zarr), checkpointed by
chunks, on this machine or on a dask cluster (``--scheduler``).

Before it starts, the sweep's estimate is printed (:mod:`kinkmap.budget`: points, peak
memory, disk for the checkpoint and the map, expected time from a pilot of the grid's
own points); a sweep that does not fit in memory or on the output's disk is refused
(exit 2, the numbers, what to change), and ``--dry-run`` prints the estimate and stops.

The config's schema is :mod:`kinkmap.config`'s; ``kinkmap sweep --example`` prints
``kinkmap/data/example_sweep.toml``. With :mod:`kinkmap.checkpoint` available the map is
written chunk by chunk and an interrupted sweep resumes; without it, one sweep and one
write.
"""

from __future__ import annotations

import contextlib
import math
import sys
import time
from importlib import resources
from pathlib import Path

import numpy as np

from .._codes import KINK
from ..config import AXIS_KEYS, load_sweep_config
from ..text import shape_text
from . import EXIT_OK, UI, axes_text, output_path
from .options import (SCALE_HELP, figure_look, figure_options, number_in, path, positive_int,
                      scale)
from .plot import draw_map, plot_job
from .progress import ProgressBar

__all__ = ["add_parser", "execute"]


def add_parser(subparsers, common) -> None:
    """Add ``sweep`` to the ``kinkmap`` subcommands."""
    p = subparsers.add_parser(
        "sweep", parents=[common], help="a sweep from a TOML config into a netCDF map",
        description="Sweep a grid described by a TOML file whose keys are kinkmap.sweep()'s "
                    "keyword arguments (D, sigma1 or eta, c, J, r, method, outputs, chunks, "
                    "rtol, h, s_max, variant, salt-model axes, and a [salt] table). An axis "
                    "is a number, a list, or {start, stop, num, spacing = \"linear\" | "
                    "\"log\"}. 'kinkmap sweep --example' prints a commented config.",
        epilog="examples:\n"
               "  kinkmap sweep --example > my.toml\n"
               "  kinkmap sweep my.toml -o my.nc --dry-run\n"
               "  kinkmap sweep my.toml -o my.nc --scale 0.1 --plot my.png")
    path(p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the sweep config"))
    path(p.add_argument("-o", "--output", metavar="MAP.nc|MAP.zarr",
                        help="the map: a netCDF file, or a zarr store if the name ends in .zarr "
                             "(default: CONFIG's name with .nc, in the current directory)"))
    p.add_argument("--example", action="store_true",
                   help="print an example config and exit")
    p.add_argument("--scale", type=scale, default=1.0, metavar="F", help=SCALE_HELP)
    p.add_argument("--chunk-points", type=positive_int, default=None, metavar="N",
                   help="points per checkpointed chunk; finished chunks are kept in "
                        "MAP.nc.partial/ (in the store itself for MAP.zarr) and an "
                        "interrupted sweep resumes when the same command is run again")
    p.add_argument("--fresh", action="store_true",
                   help="discard an existing checkpoint of MAP.nc (or the unfinished store "
                        "MAP.zarr) and start over; a finished map of another config is "
                        "replaced only with --force")
    p.add_argument("--scheduler", metavar="ADDRESS|local:N", default=None,
                   help="compute the chunks on a dask cluster: the address of a running "
                        "'dask scheduler' (tcp://host:8786; its workers must see the "
                        "output's directory), or local:N to start N worker processes here "
                        "(docs/cluster.md)")
    p.add_argument("--worker-timeout", type=number_in(0.0, open_low=True, name="--worker-timeout"),
                   metavar="SECONDS", default=None,
                   help="with --scheduler: give up when the scheduler has had no worker for "
                        "this long (default 300; the chunks done are kept)")
    path(p.add_argument("--plot", metavar="FIG.png", help="also draw the map's phase diagram"))
    figure_options(p)
    p.add_argument("--dry-run", action="store_true",
                   help="print the estimate (points, peak memory, disk, expected time from a "
                        "pilot of the grid's points) and stop: nothing is computed or written")
    p.set_defaults(func=execute)


def _grid_size(kwargs: dict) -> int:
    return math.prod(int(np.size(v)) for k, v in kwargs.items() if k in AXIS_KEYS)


def _methods(kwargs: dict) -> list[str]:
    m = kwargs.get("method", "exact")
    return [m] if isinstance(m, str) else list(m)


def _kink_share(ds) -> str:
    from ..plot import get_variable  # matplotlib only when asked

    try:
        reg = get_variable(ds, "regime")
    except ValueError:
        return ""
    share = float((reg == KINK).mean().values)    # chunk by chunk for a lazy map
    return f"kink at {100 * share:.3g}% of the points ({reg.name})"


def _estimate(args, kwargs: dict):
    """The sweep's estimate, with a pilot on the grid's own points; exit 2 (BudgetError)
    if it does not fit. Makes no directory and writes nothing. Its ``plan`` (the pilot's,
    of the whole grid) is the sweep's, passed on so that it is not made again."""
    from ..budget import estimate_sweep

    target = args.output or Path(args.config).with_suffix(".nc").name
    with _config_errors(args.config):
        est = estimate_sweep(kwargs, output=target, chunk_points=args.chunk_points,
                             scheduler=args.scheduler, pilot=True, plot=bool(args.plot))
        est.check()
    return est


@contextlib.contextmanager
def _config_errors(config, passthrough=()):
    """A bad value in the config raises prefixed with the config's name; a refusal of an
    output (and the `passthrough` errors: a checkpoint's) names its own path instead."""
    from ..io import OutputExistsError

    try:
        yield
    except (OutputExistsError, *passthrough):
        raise
    except ValueError as exc:
        raise ValueError(f"{config}: {exc}") from exc


def _check_outputs(args, kwargs: dict, name: str, plan=None) -> str:
    """Refuse, before anything is computed, an output (the map, ``--plot``) that holds
    something this sweep may not replace (without ``--force``); returns the map's job key.
    A bad config value raises here, prefixed with the config's name. `plan`, the sweep's
    if the estimate made it, is checked instead of making it again."""
    from ..io import check_output, is_zarr_path, map_job
    from ..sweep import sweep

    try:
        from ..checkpoint import CheckpointError, check_sweep_output
    except ImportError:
        check_sweep_output = None
        CheckpointError = ()  # noqa: N806 - nothing to except without the module
    with _config_errors(args.config, (CheckpointError,) if CheckpointError else ()):
        if check_sweep_output is not None:
            job = check_sweep_output(kwargs if plan is None else plan, name,
                                     overwrite=args.force, fresh=args.fresh, parameter="-o",
                                     how="--force",
                                     chunks=None if plan is None else kwargs.get("chunks"))
        else:                               # no checkpoints: the key of the lazy sweep
            job = map_job(sweep(**{**kwargs, "chunks": {}}))
            check_output(name, directory=is_zarr_path(name), overwrite=args.force, job=job,
                         parameter="-o", how="--force")
    if args.plot:
        check_output(args.plot, overwrite=args.force,
                     job=plot_job(job, look=figure_look(args)),
                     parameter="--plot", how="--force")
    return job


def execute(args, ui: UI) -> int:
    """Sweep ``args.config`` into ``args.output`` (and draw it with ``--plot``)."""
    from ..io import check_distinct, figure_format, is_zarr_path, open_map, save_map
    from ..sweep import sweep  # at call time, so that a replaced kinkmap.sweep.sweep runs

    if args.example:
        text = resources.files("kinkmap").joinpath(
            "data", "example_sweep.toml").read_text(encoding="utf-8")
        sys.stdout.write(text)
        return EXIT_OK
    if args.config is None:
        raise ValueError("give a config file (kinkmap sweep CONFIG.toml -o MAP.nc), or "
                         "'kinkmap sweep --example' for one to start from")
    kwargs = load_sweep_config(args.config, scale=args.scale)
    outputs = kwargs.get("outputs")
    outputs = [outputs] if isinstance(outputs, str) else outputs
    if outputs is not None and not {"regime", "kink"} & set(outputs):
        kwargs["outputs"] = ["regime"] + list(outputs)
        ui.note("added 'regime' to outputs: every map file holds a regime or a kink flag")
    name = args.output or Path(args.config).with_suffix(".nc").name
    check_distinct({"-o": name, "--plot": args.plot})      # formats and clashes first
    if args.plot:
        figure_format(args.plot, "--plot")
    est = _estimate(args, kwargs)         # before any directory or file is made
    if args.dry_run:
        ui.out(f"kinkmap sweep: {args.config}: {est.summary()}")
        ui.out("dry run: nothing computed or written")
        return EXIT_OK
    plan = est.plan if est.plan is not None else dict(kwargs)   # made once, passed on
    job = _check_outputs(args, kwargs, name, plan)              # before any work
    out = Path(name) if is_zarr_path(name) else output_path(name)  # a store is a directory
    out.parent.mkdir(parents=True, exist_ok=True)
    total = _grid_size(kwargs)
    ui.say(f"kinkmap sweep: {args.config}: {axes_text(kwargs) or 'one point'} "
           f"({total:,} points), method {', '.join(_methods(kwargs))} -> {out}")
    ui.say(f"kinkmap sweep: {est.summary()}")
    ui.debug(f"estimate: peak memory {est.memory_text()}; disk {est.disk_text()}")
    del est
    try:
        from ..checkpoint import CheckpointError, sweep_to_file
    except ImportError:
        sweep_to_file = None
        CheckpointError = ()  # noqa: N806 - nothing to except without the module
    bar = ProgressBar(enabled=None if not ui.quiet else False, methods=_methods(kwargs))
    t0 = time.perf_counter()
    try:
        with _config_errors(args.config, (CheckpointError,) if CheckpointError else ()):
            if sweep_to_file is not None:
                def progress(done, total, what=None, *rest):
                    if isinstance(what, str) and what.startswith("resuming"):
                        bar.close()
                        ui.note(what)
                    bar(done, total, what, *rest)

                cluster = {"scheduler": args.scheduler} if args.scheduler else {}
                if args.worker_timeout is not None:
                    cluster["worker_timeout"] = args.worker_timeout
                sweep_to_file(plan, out, chunk_points=args.chunk_points,
                              progress=progress, quiet=ui.quiet, fresh=args.fresh,
                              overwrite=args.force, chunks=kwargs.get("chunks"), **cluster)
            else:
                if args.chunk_points is not None or args.fresh or args.scheduler:
                    ui.note("checkpointing is not available in this version; --chunk-points, "
                            "--fresh and --scheduler are ignored")
                ds = sweep(**kwargs, progress=bar)
                lazy = any(v.chunks is not None for v in ds.data_vars.values())
                save_map(ds, out, overwrite=args.force,
                         progress=(lambda f: bar(f * total, total, "write")) if lazy else None)
    finally:
        bar.close()
    ds = open_map(out, chunks={})          # lazy: the summary reads the map chunk by chunk
    try:
        ui.say(f"wrote {out}: {shape_text(ds)}; {_kink_share(ds)}; "
               f"{time.perf_counter() - t0:.1f} s")
        if args.plot:
            look = figure_look(args)
            draw_map(ds, Path(args.plot), ui, overwrite=args.force, look=look,
                     job=plot_job(job, look=look))
    finally:
        ds.close()
    ui.say(f"next: kinkmap info {out}  |  kinkmap plot {out} -o "
           f"{Path(out).with_suffix('.png').name}")
    return EXIT_OK
