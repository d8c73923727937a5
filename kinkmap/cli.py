"""The ``kinkmap`` command line (also ``python -m kinkmap``).

A thin layer over the public API: it parses arguments, calls the library and speaks to
people. Results (tables, summaries, written files) go to stdout, the progress bar and
notes to stderr. Bad input (a missing file, a bad config, an invalid parameter) gives a
one-line ``kinkmap: error: ...`` on stderr and exit status 2, without a traceback unless
``--debug``; Ctrl-C gives status 130.

Commands: run, sweep, plot, info, orbit, boundary, reproduce (``kinkmap CMD --help``).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import secrets
import shutil
import sys
import time
import tomllib
import warnings
from importlib import resources
from pathlib import Path

import numpy as np

from ._version import __version__

EXIT_OK = 0
EXIT_USAGE = 2          # bad input of any kind
EXIT_INTERRUPTED = 130  # 128 + SIGINT

_SCALE_HELP = ("multiply the number of points of every axis table by F (e.g. 0.1 for a "
               "quick look at a tenth of the resolution; at least 3 points per axis)")


# -- output -----------------------------------------------------------------------------

class _UI:
    """Where the command speaks: stdout for results, stderr for notes."""

    def __init__(self, quiet: bool = False):
        self.quiet = quiet

    def out(self, text: str = "") -> None:
        """A result line (tables, info): printed even with --quiet."""
        print(text, file=sys.stdout, flush=True)

    def say(self, text: str = "") -> None:
        """A status line (written files, timings): silenced by --quiet."""
        if not self.quiet:
            print(text, file=sys.stdout, flush=True)

    def note(self, text: str) -> None:
        """A note on stderr (what was chosen for the user): silenced by --quiet."""
        if not self.quiet:
            print(f"kinkmap: note: {text}", file=sys.stderr, flush=True)


class ProgressBar:
    """A one-line progress bar on stderr, rewritten with carriage returns.

    Called as ``bar(done, total, what)``: the protocol of :func:`kinkmap.sweep`
    (``what`` is the method being run) and of ``kinkmap.checkpoint.sweep_to_file``
    (``what`` is a message such as "computed chunk 3 (4/9 chunks done)"); ``what`` is
    optional. Draws nothing unless `enabled` (by default: the stream is a terminal);
    redraws at most every `interval` seconds, and always at 100 %.
    """

    WIDTH = 24

    def __init__(self, *, enabled: bool | None = None, methods=(), stream=None,
                 interval: float = 0.1):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.methods = list(methods)
        self.interval = interval
        self._start = time.monotonic()
        self._last = -math.inf
        self._width = 0
        self._pending = None
        self.drawn = False

    def __call__(self, done, total, what=None, *_ignored) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval:
            self._pending = (done, total, what)   # drawn by close() if nothing follows
            return
        self._draw(done, total, what, now)

    def _draw(self, done, total, what, now) -> None:
        self._pending = None
        self._last = now
        done, total = float(done), float(total)
        frac = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
        fill = int(round(self.WIDTH * frac))
        label = "" if what is None else str(what)
        if label in self.methods and len(self.methods) > 1:
            label += f" ({self.methods.index(label) + 1}/{len(self.methods)})"
        elapsed = now - self._start
        if 0 < frac < 1 and elapsed > 1.0:
            clock = f"{_duration(elapsed)}, ETA {_duration(elapsed * (1 - frac) / frac)}"
        else:
            clock = _duration(elapsed)
        line = (f"[{'#' * fill}{'-' * (self.WIDTH - fill)}] {100 * frac:5.1f}%  "
                f"{_count(done)}/{_count(total)} points  {clock}  {label}").rstrip()
        columns = shutil.get_terminal_size((100, 20)).columns - 1
        line = line[:columns]
        self.stream.write("\r" + line.ljust(min(self._width, columns)))
        self.stream.flush()
        self._width = max(self._width, len(line))
        self.drawn = True

    def close(self) -> None:
        """End the bar's line (call once the work is over, also on errors)."""
        if self._pending is not None and self.drawn:
            self._draw(*self._pending, time.monotonic())
        self._pending = None
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, sec = divmod(int(seconds), 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


def _count(n: float) -> str:
    n = int(n)
    for unit, size in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if n >= size:
            return f"{n / size:.3g}{unit}"
    return str(n)


def _g(x, digits: int = 6) -> str:
    """A number for people: %g with `digits` significant digits, 'nan', 'inf'."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return f"{x:.{digits}g}"


def _table(rows, header) -> list[str]:
    """Left-aligned text columns."""
    rows = [[str(c) for c in row] for row in rows]
    widths = [max(len(str(h)), *(len(r[i]) for r in rows)) if rows else len(str(h))
              for i, h in enumerate(header)]
    lines = ["  ".join(str(h).ljust(w) for h, w in zip(header, widths)).rstrip()]
    for r in rows:
        lines.append("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return lines


# -- argument parsing -------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit status 2)."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"kinkmap: error: {message} (see '{self.prog} --help')\n")


def _float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return x


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


def _pair(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected LOW,HIGH, got {text!r}")
    return _float(parts[0]), _float(parts[1])


def _key_value(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def _common_options():
    common = argparse.ArgumentParser(add_help=False)
    default = argparse.SUPPRESS  # subparsers must not overwrite the top-level values
    common.add_argument("--debug", action="store_true", default=default,
                        help="show the full traceback on errors")
    common.add_argument("-q", "--quiet", action="store_true", default=default,
                        help="no progress bar, no status lines (results still print)")
    return common


def _model_options(p):
    p.add_argument("--c", type=_float, default=0.0, metavar="C",
                   help="integration constant c (1/l^2; default 0; the seed's is 0.01)")
    p.add_argument("--J", type=_float, default=0.0, metavar="J",
                   help="integration constant J >= 0 (1/l^3; default 0)")
    p.add_argument("--r", type=_float, default=1.0, metavar="R",
                   help="cross-section radius r > 0 (l; default 1)")


def _salt_option(p):
    p.add_argument("--salt", type=_key_value, action="append", default=[],
                   metavar="KEY=VALUE",
                   help="a SaltModel parameter for eta (repeatable): sigma0 (N/m), "
                        "gamma_max (mol/m^2), temperature (K), K (L/mol), "
                        "bending_stiffness (J m), persistence_length (m), length_unit (m); "
                        "the defaults are illustrative")


def build_parser() -> argparse.ArgumentParser:
    """The ``kinkmap`` argument parser with all its subcommands."""
    common = _common_options()
    parser = _Parser(
        prog="kinkmap",
        description="Phase diagrams of DNA kink onset: Kirchhoff rod with interfacial "
                    "traction (Wang et al., Genet. Mol. Res. 15(2), 2016, Eq. 9).",
        epilog="Start with 'kinkmap run' (maps and figures of the default scene into "
               "results/), then 'kinkmap sweep --example > my.toml' for a config of your "
               "own. 'kinkmap CMD --help' describes each command.")
    parser.add_argument("--version", action="version", version=f"kinkmap {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress bar, no status lines")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    # run
    p = sub.add_parser(
        "run", parents=[common], help="the kink maps of the default scene, as netCDF and PNG",
        description="Sweep the scene's maps - by default the (sigma1, D) and (eta, D) kink "
                    "maps at the seed's parameters c = 0.01, J = 0, r = 1, exact and EBM - "
                    "and write NAME.nc, phase_NAME.png, s_kink_NAME.png and "
                    "ebm_error_NAME.png for each map. The first run compiles the Numba "
                    "kernels (10-30 s, cached on disk); later runs take seconds.")
    p.add_argument("--out", "-o", default="results", metavar="DIR",
                   help="output directory (default: results/; created if missing)")
    p.add_argument("--scene", metavar="FILE",
                   help="a scene TOML file instead of the embedded default "
                        "(kinkmap/data/default_scene.toml shows the layout)")
    p.add_argument("--scale", type=_float, default=1.0, metavar="F", help=_SCALE_HELP)
    p.set_defaults(func=_cmd_run)

    # reproduce
    p = sub.add_parser(
        "reproduce", parents=[common], help="regenerate every figure and map under results/",
        description="Everything 'kinkmap run' writes, computed afresh, plus omega_NAME.png, "
                    "r_kappa_max_NAME.png and the seed's Figures 1 (figure1_seed.png: "
                    "kappa(s) by EBM, RK4 and the exact solution) and 2 (figure2_seed.png: "
                    "the rod's centreline for D = 0.8 and 0.5). Benchmarks are separate "
                    "(benchmarks/).")
    p.add_argument("--out", "-o", default="results", metavar="DIR",
                   help="output directory (default: results/)")
    p.add_argument("--scene", metavar="FILE", help="a scene TOML file instead of the default")
    p.add_argument("--scale", type=_float, default=1.0, metavar="F", help=_SCALE_HELP)
    p.add_argument("--m", type=_float, default=None, metavar="M",
                   help="the seed's m for Figure 2's torsion tau = m/2 + J/kappa^2 (the "
                        "seed gives none; default from the scene, 0.2)")
    p.set_defaults(func=_cmd_reproduce)

    # sweep
    p = sub.add_parser(
        "sweep", parents=[common], help="a sweep from a TOML config into a netCDF map",
        description="Sweep a grid described by a TOML file whose keys are kinkmap.sweep()'s "
                    "keyword arguments (D, sigma1 or eta, c, J, r, method, outputs, chunks, "
                    "rtol, h, s_max, variant, salt-model axes, and a [salt] table). An axis "
                    "is a number, a list, or {start, stop, num, spacing = \"linear\" | "
                    "\"log\"}. 'kinkmap sweep --example' prints a commented config.")
    p.add_argument("config", nargs="?", metavar="CONFIG.toml", help="the sweep config")
    p.add_argument("-o", "--output", metavar="MAP.nc",
                   help="the map file (default: CONFIG's name with .nc, in the current "
                        "directory)")
    p.add_argument("--example", action="store_true",
                   help="print an example config and exit")
    p.add_argument("--scale", type=_float, default=1.0, metavar="F", help=_SCALE_HELP)
    p.add_argument("--chunk-points", type=_positive_int, default=None, metavar="N",
                   help="points per checkpointed chunk; finished chunks are kept in "
                        "MAP.nc.partial/ and an interrupted sweep resumes when the same "
                        "command is run again")
    p.add_argument("--fresh", action="store_true",
                   help="discard an existing checkpoint of MAP.nc and start over")
    p.add_argument("--plot", metavar="FIG.png", help="also draw the map's phase diagram")
    p.set_defaults(func=_cmd_sweep)

    # plot
    p = sub.add_parser(
        "plot", parents=[common], help="a phase diagram or any variable of a saved map",
        description="Draw a saved map: the kink phase diagram (regimes, with the traced "
                    "exact and EBM boundaries) or any variable with a colour scale. "
                    "Variables: the map's own (see 'kinkmap info') and the derived "
                    "ebm_error (|EBM omega relative error|) and r_kappa_max. A base name "
                    "such as omega picks omega_exact in a multi-method map.")
    p.add_argument("map", metavar="MAP.nc")
    p.add_argument("-o", "--output", metavar="FIG.png",
                   help="the figure (.png, .pdf, .svg; default: MAP's name with .png, or "
                        "_VAR.png for --var)")
    p.add_argument("--var", default=None, metavar="NAME",
                   help="the variable (default: regime, i.e. the phase diagram)")
    p.add_argument("--x", default=None, metavar="DIM", help="dimension across (default D)")
    p.add_argument("--y", default=None, metavar="DIM",
                   help="dimension up (default sigma1 or eta)")
    p.add_argument("--sel", type=_key_value, action="append", default=[],
                   metavar="DIM=VALUE",
                   help="the value of a further dimension (nearest grid value; repeatable; "
                        "default: its first value)")
    p.add_argument("--no-boundary", action="store_true",
                   help="do not trace and overlay the kink boundaries")
    scale = p.add_mutually_exclusive_group()
    scale.add_argument("--log", dest="log", action="store_const", const=True, default=None,
                       help="log colour scale")
    scale.add_argument("--linear", dest="log", action="store_const", const=False,
                       help="linear colour scale")
    p.add_argument("--title", default=None, help="the figure's title")
    p.add_argument("--dpi", type=_positive_int, default=150, help="resolution (default 150)")
    p.set_defaults(func=_cmd_plot)

    # info
    p = sub.add_parser(
        "info", parents=[common], help="what a map holds",
        description="Dimensions and ranges, scalar parameters, methods and options, the salt "
                    "model, regime counts and the range of every variable of a map.")
    p.add_argument("map", metavar="MAP.nc")
    p.set_defaults(func=_cmd_info)

    # orbit
    p = sub.add_parser(
        "orbit", parents=[common], help="one parameter point: regime, frequency, kink",
        description="Solve Eq. 9 at one point by one or more methods and print the regime, "
                    "omega, period, kink arclength and curvature range. --plot draws kappa(s) "
                    "and the 3-D centreline (Frenet-Serret, torsion tau = m/2 + J/kappa^2).")
    p.add_argument("--D", type=_float, required=True, metavar="D",
                   help="initial curvature kappa(0), 0 < |D| < 1/r (1/l)")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--sigma1", type=_float, metavar="S", help="interfacial factor sigma/A")
    group.add_argument("--eta", type=_float, metavar="ETA",
                       help="salt concentration (mol/L), mapped to sigma1 by Eq. 12")
    _model_options(p)
    _salt_option(p)
    p.add_argument("--method", default="exact", metavar="M[,M...]",
                   help="exact, rk4, ebm, or a comma-separated list, or 'all' (default exact)")
    p.add_argument("--rtol", type=_float, default=None, help="exact: target relative error")
    p.add_argument("--h", type=_float, default=None, help="rk4: step")
    p.add_argument("--s-max", type=_float, default=None, dest="s_max",
                   help="rk4: arclength budget")
    p.add_argument("--variant", default=None, choices=("consistent", "published"),
                   help="ebm: Eq. 11 with Eq. 9's 1/r (consistent, default) or as printed")
    p.add_argument("--plot", metavar="FIG.png", help="draw kappa(s) and the centreline")
    p.add_argument("--m", type=_float, default=0.2, metavar="M",
                   help="the seed's m for the torsion in --plot (default 0.2, our choice)")
    p.add_argument("--periods", type=_float, default=2.0,
                   help="arclength drawn by --plot, in periods (default 2)")
    p.set_defaults(func=_cmd_orbit)

    # boundary
    p = sub.add_parser(
        "boundary", parents=[common], help="the traced kink boundary as a table or netCDF",
        description="For each D the critical sigma1 above which the orbit kinks (exact "
                    "classifier, bisection), beside the EBM's prediction (where Eq. 11's "
                    "omega^2 changes sign); with --along eta the critical salt "
                    "concentration (kinks below it).")
    p.add_argument("--D", default="0.05:0.95:19", metavar="AXIS",
                   help="initial curvatures: a number, a list a,b,c, or start:stop:num[:log] "
                        "(default 0.05:0.95:19)")
    p.add_argument("--along", choices=("sigma1", "eta"), default="sigma1",
                   help="trace in sigma1 (default) or in concentration eta")
    _model_options(p)
    _salt_option(p)
    p.add_argument("--sigma1-range", type=_pair, default=(-1e4, 1e4), metavar="LOW,HIGH",
                   help="searched sigma1 interval (default -1e4,1e4)")
    p.add_argument("--eta-range", type=_pair, default=(0.0, 10.0), metavar="LOW,HIGH",
                   help="searched concentrations in mol/L (default 0,10)")
    p.add_argument("--rtol", type=_float, default=1e-12, help="bisection tolerance")
    p.add_argument("--variant", default="consistent", choices=("consistent", "published"),
                   help="EBM variant (default consistent)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write a .nc (netCDF) or .csv file instead of printing the table")
    p.add_argument("--plot", metavar="FIG.png", help="draw the boundary against D")
    p.set_defaults(func=_cmd_boundary)
    return parser


# -- helpers ----------------------------------------------------------------------------

def _output_path(path) -> Path:
    """`path` with its directory created."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a directory; give a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _atomic_write(path: Path, write) -> None:
    """``write(tmp)`` to a temporary file beside `path`, then move it onto `path`."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if tmp.exists():
            tmp.unlink()
        raise


def _grid_size(kwargs: dict) -> int:
    from .scene import AXIS_KEYS

    return int(np.prod([np.size(v) for k, v in kwargs.items() if k in AXIS_KEYS],
                       dtype=np.int64))


def _methods(kwargs: dict) -> list[str]:
    m = kwargs.get("method", "exact")
    return [m] if isinstance(m, str) else list(m)


def _shape_text(ds) -> str:
    dims = [f"{d} {ds.sizes[d]}" for d in ds.dims]
    return " x ".join(dims) if dims else "a single point"


def _kink_share(ds) -> str:
    from .plot import get_variable

    try:
        reg = get_variable(ds, "regime")
    except ValueError:
        return ""
    codes = np.asarray(reg.values)
    return f"kink at {100 * np.mean(codes == 1):.3g}% of the points ({reg.name})"


def _salt_model(pairs):
    from .scene import _salt

    table = {}
    for key, value in pairs:
        try:
            table[key] = float(value)
        except ValueError:
            raise ValueError(f"--salt {key}={value}: {value!r} is not a number") from None
    return _salt("--salt", table)


# -- commands ---------------------------------------------------------------------------

def _render(args, ui: _UI, *, figures: bool) -> int:
    from . import scene as scene_mod

    sc = scene_mod.load_scene(args.scene, scale=args.scale)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a directory")
    sizes = ", ".join(f"{name} ({_shape(kw)})" for name, kw in sc.maps.items())
    ui.say(f"kinkmap {args.command}: {sc.source}: {sizes} -> {out}/")
    ui.say("  (the first run on a machine compiles the Numba kernels, up to a minute; "
           "they are cached on disk)")
    t0 = time.perf_counter()
    bar = ProgressBar(enabled=None if not ui.quiet else False)
    try:
        written = scene_mod.render_scene(
            sc, out, figures=figures, m=getattr(args, "m", None), progress=bar,
            report=lambda path: (bar.close(), ui.say(f"  wrote {path}")))
    finally:
        bar.close()
    ui.say(f"{len(written)} files in {time.perf_counter() - t0:.1f} s")
    return EXIT_OK


def _shape(kwargs) -> str:
    from .scene import AXIS_KEYS

    parts = [f"{k} {np.size(v)}" for k, v in kwargs.items()
             if k in AXIS_KEYS and np.ndim(v) == 1]
    return " x ".join(parts)


def _cmd_run(args, ui):
    return _render(args, ui, figures=False)


def _cmd_reproduce(args, ui):
    return _render(args, ui, figures=True)


def _cmd_sweep(args, ui):
    from . import scene as scene_mod
    from .io import open_map, save_map
    from .sweep import sweep

    if args.example:
        text = resources.files("kinkmap").joinpath(
            "data", "example_sweep.toml").read_text(encoding="utf-8")
        sys.stdout.write(text)
        return EXIT_OK
    if args.config is None:
        raise ValueError("give a config file (kinkmap sweep CONFIG.toml -o MAP.nc), or "
                         "'kinkmap sweep --example' for one to start from")
    kwargs = scene_mod.load_sweep_config(args.config, scale=args.scale)
    outputs = kwargs.get("outputs")
    if outputs is not None and "regime" not in ([outputs] if isinstance(outputs, str)
                                                else outputs):
        kwargs["outputs"] = ["regime"] + ([outputs] if isinstance(outputs, str) else outputs)
        ui.note("added 'regime' to outputs: every map file holds it")
    out = _output_path(args.output or Path(args.config).with_suffix(".nc").name)
    total = _grid_size(kwargs)
    ui.say(f"kinkmap sweep: {args.config}: {_shape(kwargs) or 'one point'} "
           f"({total:,} points), method {', '.join(_methods(kwargs))} -> {out}")
    try:
        from .checkpoint import CheckpointError, sweep_to_file
    except ImportError:
        sweep_to_file = None
        CheckpointError = ()  # noqa: N806 - nothing to except without the module
    bar = ProgressBar(enabled=None if not ui.quiet else False, methods=_methods(kwargs))
    t0 = time.perf_counter()
    try:
        if sweep_to_file is not None:
            def progress(done, total, what=None, *rest):
                if isinstance(what, str) and what.startswith("resuming"):
                    bar.close()
                    ui.note(what)
                bar(done, total, what, *rest)

            sweep_to_file(dict(kwargs), out, chunk_points=args.chunk_points,
                          progress=progress, quiet=ui.quiet, fresh=args.fresh)
        else:
            if args.chunk_points is not None or args.fresh:
                ui.note("checkpointing is not available in this version; --chunk-points "
                        "and --fresh are ignored")
            ds = sweep(**kwargs, progress=bar)
            lazy = any(v.chunks is not None for v in ds.data_vars.values())
            save_map(ds, out, progress=(lambda f: bar(f * total, total, "write"))
                     if lazy else None)
    except CheckpointError:
        raise
    except ValueError as exc:  # a bad value in the config: say which file
        raise ValueError(f"{args.config}: {exc}") from exc
    finally:
        bar.close()
    ds = open_map(out)
    ui.say(f"wrote {out}: {_shape_text(ds)}; {_kink_share(ds)}; "
           f"{time.perf_counter() - t0:.1f} s")
    if args.plot:
        _plot_map(ds, Path(args.plot), ui)
    ui.say(f"next: kinkmap info {out}  |  kinkmap plot {out} -o "
           f"{Path(out).with_suffix('.png').name}")
    return EXIT_OK


def _plot_map(ds, out: Path, ui, *, var=None, x=None, y=None, sel=None, boundary=True,
              log=None, title=None, dpi=150) -> None:
    from . import plot, variables
    from .scene import map_boundary

    ds2, picked = plot.select_2d(ds, x=x, y=y, sel=sel)
    for dim, value in picked.items():
        ui.note(f"showing {dim} = {_g(value)} (the first of {ds.sizes[dim]} values); "
                f"choose another with --sel {dim}=VALUE")
    name = var or "regime"
    da = plot.get_variable(ds2, name)
    bnd = map_boundary(ds2) if boundary else None
    if variables.is_regime(da):
        fig = plot.phase_diagram(ds2, name, x=x, y=y, boundary=bnd, title=title)
    else:
        fig = plot.map_plot(ds2, name, x=x, y=y, boundary=bnd, log=log, title=title)
    plot.save_figure(fig, _output_path(out), dpi=dpi)
    ui.say(f"wrote {out} ({da.name})")


def _cmd_plot(args, ui):
    from .io import open_map

    ds = open_map(args.map)
    sel = {}
    for dim, value in args.sel:
        try:
            sel[dim] = float(value)
        except ValueError:
            raise ValueError(f"--sel {dim}={value}: {value!r} is not a number") from None
    if args.output:
        out = Path(args.output)
    else:
        stem = Path(args.map).stem + (f"_{args.var}" if args.var else "")
        out = Path(args.map).with_name(stem + ".png")
    _plot_map(ds, out, ui, var=args.var, x=args.x, y=args.y, sel=sel,
              boundary=not args.no_boundary, log=args.log, title=args.title, dpi=args.dpi)
    return EXIT_OK


def _spacing(values: np.ndarray) -> str:
    if values.size < 3:
        return ""
    d = np.diff(values)
    if np.allclose(d, d[0], rtol=1e-6, atol=0):
        return "linear"
    if np.all(values > 0) or np.all(values < 0):
        dl = np.diff(np.log(np.abs(values)))
        if np.allclose(dl, dl[0], rtol=1e-6, atol=0):
            return "log"
    return "irregular"


def describe_map(ds, source: str = "") -> list[str]:
    """Lines of text saying what a map holds (the output of ``kinkmap info``)."""
    from .variables import label

    a = ds.attrs
    lines = [f"{source or 'map'}: kinkmap map (format {a.get('kinkmap_format_version')}, "
             f"written by kinkmap {a.get('kinkmap_version')})"]
    if a.get("title"):
        lines.append(f"  {a['title']}")
    lines.append("")
    lines.append(f"dimensions ({_shape_text(ds)}, {int(np.prod(list(ds.sizes.values()))):,}"
                 " points):")
    rows = []
    for d in ds.dims:
        v = np.asarray(ds[d].values, float)
        rows.append([d, ds.sizes[d], f"{_g(v.min())} .. {_g(v.max())}", _spacing(v),
                     label(str(d), ds[d].attrs, tex=False)])
    lines += ["  " + s for s in _table(rows, ["name", "size", "range", "spacing", "axis"])]
    scalars = [f"{k} = {_g(ds[k].values)}" for k in ds.coords if ds[k].ndim == 0]
    if scalars:
        lines.append("")
        lines.append("parameters: " + ", ".join(scalars))
    lines.append("")
    methods = str(a.get("methods", "")).split()
    lines.append(f"methods: {', '.join(methods) or '(not recorded)'}")
    options = [f"{k[len('option_'):]} = {a[k]}" for k in a if str(k).startswith("option_")]
    if options:
        lines.append("options: " + ", ".join(options))
    salt = [k for k in a if str(k).startswith("salt_") and k not in ("salt_model",
                                                                      "salt_units")]
    if salt:
        lines.append("salt model (Eq. 12, illustrative parameters): "
                     + ", ".join(f"{k[5:]} = {_g(a[k])}" for k in salt))
        if "salt_units" in a:
            lines.append(f"  units: {a['salt_units']}")
        if "sigma_negative_points" in a:
            lines.append(f"  points with sigma < 0: {int(a['sigma_negative_points']):,}")
    lines.append("")
    lines.append("regimes and flags (counts of points):")
    for name, var in ds.data_vars.items():
        if "flag_meanings" not in var.attrs:
            continue
        codes = np.asarray(var.values).ravel()
        meanings = str(var.attrs["flag_meanings"]).split()
        values = np.atleast_1d(np.asarray(var.attrs["flag_values"])).astype(int)
        counts = []
        for code, meaning in zip(values, meanings):
            n = int(np.count_nonzero(codes == code))
            if n:
                counts.append(f"{meaning} {n:,} ({100 * n / max(codes.size, 1):.3g}%)")
        lines.append(f"  {name}: " + (", ".join(counts) or "empty"))
    lines.append("")
    lines.append("variables:")
    rows = []
    for name, var in ds.data_vars.items():
        if "flag_meanings" in var.attrs:
            continue
        values = np.asarray(var.values)
        if values.dtype == bool:
            n = int(np.count_nonzero(values))
            rows.append([name, "bool", f"true at {n:,} ({100 * n / max(values.size, 1):.3g}%)",
                         var.attrs.get("long_name", "")])
            continue
        finite = values[np.isfinite(values)]
        rng = f"{_g(finite.min())} .. {_g(finite.max())}" if finite.size else "no values"
        missing = values.size - finite.size
        if missing and finite.size:
            rng += f" (no value at {100 * missing / values.size:.3g}%)"
        units = var.attrs.get("scene_units", var.attrs.get("units", ""))
        rows.append([name, units, rng, var.attrs.get("long_name", "")])
    lines += ["  " + s for s in _table(rows, ["name", "units", "range", "meaning"])]
    if a.get("history"):
        lines.append("")
        lines.append(f"history: {a['history']}")
    return lines


def _cmd_info(args, ui):
    from .io import open_map

    ds = open_map(args.map)
    for line in describe_map(ds, str(args.map)):
        ui.out(line)
    return EXIT_OK


def _cmd_orbit(args, ui):
    from .solvers import METHODS, orbit, trajectory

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
        salt = _salt_model(args.salt)
        sigma1 = float(salt.sigma1(args.eta))
        ui.out(f"eta = {_g(args.eta)} mol/L -> sigma1 = {_g(sigma1, 8)} (salt model Eq. 12, "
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
            notes.append(f"rel_error {_g(res.rel_error, 2)}")
        if name == "ebm":
            notes.append(f"ebm_status {res.ebm_status}")
        rows.append([res.method, res.regime, _g(res.omega, 10), _g(res.period, 10),
                     _g(res.s_kink, 10), _g(res.kappa_min, 10), _g(res.kappa_max, 10),
                     "; ".join(notes)])
    ui.out(f"Eq. 9 from rest at D = {_g(args.D)}: sigma1 = {_g(sigma1, 8)}, c = {_g(args.c)}, "
           f"J = {_g(args.J)}, r = {_g(args.r)}")
    for line in _table(rows, ["method", "regime", "omega", "period", "s_kink", "kappa_min",
                              "kappa_max", "notes"]):
        ui.out(line)
    if args.plot:
        from . import plot
        from .centerline import centerline, torsion_from_curvature

        if not (math.isfinite(args.periods) and args.periods > 0):
            raise ValueError(f"--periods must be > 0, got {args.periods!r}")
        ref = orbit(args.D, sigma1, c=args.c, J=args.J, r=args.r, method="exact")
        if ref.regime == "oscillation":
            s_max = args.periods * ref.period
        elif ref.regime == "kink":
            s_max = ref.s_kink
        else:
            s_max = 50.0
        s = np.linspace(0.0, s_max, 2001)
        trajs = [trajectory(args.D, sigma1, c=args.c, J=args.J, r=args.r, method=name, s=s,
                            **results[name][1]) for name in names]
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
        out = _output_path(args.plot)
        plot.save_figure(fig, out)
        ui.say(f"wrote {out}")
    return EXIT_OK


def _cmd_boundary(args, ui):
    from .boundary import REASON_NAMES, boundary
    from .scene import parse_axis_text

    D = parse_axis_text("D", args.D)
    kwargs = dict(along=args.along, c=args.c, J=args.J, r=args.r, rtol=args.rtol,
                  ebm_variant=args.variant)
    if args.along == "eta":
        kwargs["salt"] = _salt_model(args.salt)
        kwargs["eta_range"] = args.eta_range
    else:
        if args.salt:
            raise ValueError("--salt needs --along eta")
        kwargs["sigma1_range"] = args.sigma1_range
    bnd = boundary(D, **kwargs)
    if bnd["sigma1_critical"].ndim == 0:
        bnd = bnd.expand_dims("D")
    cols = ["D", "sigma1_critical", "sigma1_critical_ebm"]
    if args.along == "eta":
        cols += ["eta_critical", "eta_critical_ebm"]
    reasons = ["reason", "reason_ebm"]

    def rows(fmt):
        out = []
        for i in range(bnd.sizes["D"]):
            row = [fmt(bnd[c].values[i]) for c in cols]
            row += [REASON_NAMES[int(bnd[r].values[i])] for r in reasons]
            out.append(row)
        return out

    rule = ("kink iff eta < eta_critical" if args.along == "eta"
            else "kink iff sigma1 > sigma1_critical")
    head = (f"kink boundary ({rule}); c = {_g(args.c)}, J = {_g(args.J)}, r = {_g(args.r)}"
            f", EBM variant {args.variant}")
    if args.output:
        out = _output_path(args.output)
        suffix = out.suffix.lower()
        if suffix == ".nc":
            _atomic_write(out, lambda tmp: bnd.to_netcdf(tmp, engine="netcdf4",
                                                         format="NETCDF4"))
        elif suffix == ".csv":
            def write_csv(tmp):
                with open(tmp, "w", newline="") as fh:
                    w = csv.writer(fh)
                    w.writerow(cols + reasons)
                    w.writerows(rows(lambda x: repr(float(x))))
            _atomic_write(out, write_csv)
        else:
            raise ValueError(f"-o {out}: give a .nc (netCDF) or .csv file name")
        ui.say(f"wrote {out}: {head}")
    else:
        ui.out(head)
        for line in _table(rows(lambda x: _g(x, 10)), cols + reasons):
            ui.out(line)
    if args.plot:
        from . import plot

        fig = plot.boundary_plot(bnd)
        out = _output_path(args.plot)
        plot.save_figure(fig, out)
        ui.say(f"wrote {out}")
    return EXIT_OK


# -- entry point ------------------------------------------------------------------------

def _message(exc: BaseException) -> str:
    """The error as one line."""
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line each on stderr."""
    print(f"kinkmap: warning: {' '.join(str(message).split())}", file=sys.stderr)


def main(argv=None) -> int:
    """Run the ``kinkmap`` command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for bad input, 130 if interrupted.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if args.command is None:
        print("kinkmap: error: choose a command (start with 'kinkmap run'; see "
              "'kinkmap --help')", file=sys.stderr)
        return EXIT_USAGE
    ui = _UI(quiet=args.quiet)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(args.func(args, ui) or EXIT_OK)
    except KeyboardInterrupt as exc:
        if args.debug:
            raise
        detail = _message(exc) if str(exc) else ""
        print(f"kinkmap: interrupted{': ' + detail if detail else ''}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ValueError, OSError, tomllib.TOMLDecodeError) as exc:
        if args.debug:
            raise
        print(f"kinkmap: error: {_message(exc)}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
