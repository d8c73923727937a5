"""The ``kinkmap`` command line (also ``python -m kinkmap``).

A thin layer over the public API: it parses arguments, calls the library and speaks to
people. Results (tables, summaries, written files) go to stdout, the progress and notes
to stderr (notes, warnings and ``--verbose``'s debug lines through the ``kinkmap``
logger, :func:`logging_to_stderr`). Bad input (a missing file, a bad config, an invalid
parameter, a path that is a directory or cannot be written, a request too large for the
memory) gives a one-line ``kinkmap: error: ...`` on stderr and exit status 2, without a
traceback unless ``--debug``; a file error names the user's path, never the temporary
file kinkmap writes beside it. An unexpected exception (a bug in kinkmap) is one line too, saying so, with
exit status 1 (:data:`EXIT_BUG`); ``--debug`` shows its traceback. Ctrl-C gives status
130.

Each command (:data:`COMMANDS`: run, reproduce, sweep, plot, info, orbit, boundary,
convert;
``kinkmap CMD --help``) is a module of this package that defines its parser
(``add_parser(subparsers, common)``) next to its code (``execute(args, ui)``). This
module holds what they share: the exit codes, :class:`UI` (where a command speaks),
:func:`output_path`, the one-line error message, and :func:`main`. Argument types and
option groups used by several commands are in :mod:`kinkmap.cli.options`, the progress
bar in :mod:`kinkmap.cli.progress`.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import re
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import shtab

from .._version import __version__
from ..checks import closest, suggest
from ..config import AXIS_KEYS
from ..machine import signals_as_interrupts
from ..text import shape_text
from .progress import ProgressBar, log_seconds, program, write_line

__all__ = ["main", "build_parser", "COMMANDS", "EXIT_OK", "EXIT_BUG", "EXIT_USAGE",
           "EXIT_INTERRUPTED", "EXIT_BROKEN_PIPE", "UI", "ProgressBar", "output_path", "error_line", "axes_text",
           "user_path", "logging_to_stderr"]

EXIT_OK = 0
EXIT_BUG = 1            # an unexpected exception: a bug in kinkmap (one line; --debug)
EXIT_USAGE = 2          # bad input of any kind
EXIT_INTERRUPTED = 130  # 128 + SIGINT (128 + its number for SIGTERM, SIGHUP)
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout went away

COMMANDS = ("run", "reproduce", "sweep", "plot", "info", "orbit", "boundary", "convert")
"""The commands, in the order ``kinkmap --help`` lists them; each is a module here."""
_READ_ONLY = ("info",)
"""The commands that write no file: no ``--force``."""


class UI:
    """Where a command speaks: stdout for results, stderr for notes.

    Notes and debug lines go through the ``kinkmap`` logger, which :func:`main` sends to
    stderr (:func:`logging_to_stderr`).

    Parameters
    ----------
    quiet : bool
        ``--quiet``: no status lines and no notes (results still print).
    verbose : bool
        ``--verbose``: debug lines as well (the library's too).
    """

    def __init__(self, quiet: bool = False, verbose: bool = False):
        self.quiet = quiet
        self.verbose = verbose

    def out(self, text: str = "") -> None:
        """A result line (tables, info): printed even with --quiet."""
        print(text, file=sys.stdout, flush=True)

    def say(self, text: str = "") -> None:
        """A status line (written files, timings): silenced by --quiet."""
        if not self.quiet:
            print(text, file=sys.stdout, flush=True)

    def note(self, text: str) -> None:
        """A note on stderr, ``kinkmap: note: TEXT`` (what was chosen for the user):
        silenced by --quiet."""
        if not self.quiet:
            _LOG.info(text)

    def debug(self, text: str) -> None:
        """A detail on stderr, ``kinkmap: debug: TEXT``: shown only with --verbose."""
        _LOG.debug(text)

    def level(self) -> int:
        """The least ``logging`` level shown: WARNING with --quiet, DEBUG with
        --verbose, else INFO (the notes)."""
        return (logging.WARNING if self.quiet else logging.DEBUG if self.verbose
                else logging.INFO)


_LOG = logging.getLogger("kinkmap")
_WORDS = {logging.DEBUG: "debug", logging.INFO: "note", logging.WARNING: "warning"}


class _LineFormatter(logging.Formatter):
    """``kinkmap: note: TEXT``: kinkmap's plain lines, no time stamp (people read them,
    tests check them); a warning's text on one line, naming the user's paths."""

    def format(self, record):
        word = _WORDS.get(record.levelno, "error" if record.levelno > logging.WARNING
                          else "debug")
        text = record.getMessage()
        if record.levelno >= logging.WARNING:
            text = user_path(" ".join(text.split()))
        return f"kinkmap: {word}: {text}"


class _StderrHandler(logging.Handler):
    """Lines on the stderr of the moment, beside a progress bar drawn there."""

    def emit(self, record):
        try:
            write_line(self.format(record), sys.stderr)
        except Exception:   # noqa: BLE001 - logging's rule: a failed line is not an error
            self.handleError(record)


def _warning_text(message, category, filename, lineno, line=None):
    """A warning as logging.captureWarnings logs it: its message alone."""
    return str(message)


@contextlib.contextmanager
def logging_to_stderr(ui: UI):
    """Within this context the ``kinkmap`` logger (notes, the library's debug lines) and
    Python's warnings (``logging.captureWarnings``) write one line each on stderr,
    ``kinkmap: note: ...``, ``kinkmap: warning: ...``, ``kinkmap: debug: ...``, down to
    `ui`'s level; everything is as it was afterwards."""
    handler = _StderrHandler()
    handler.setFormatter(_LineFormatter())
    loggers = [_LOG, logging.getLogger("py.warnings")]
    saved = [(lg, lg.level, lg.propagate) for lg in loggers]
    formatwarning = warnings.formatwarning
    for lg in loggers:
        lg.addHandler(handler)
        lg.setLevel(ui.level())
        lg.propagate = False         # a host's root handler does not print them twice
    with warnings.catch_warnings():
        logging.captureWarnings(True)
        warnings.formatwarning = _warning_text
        try:
            yield
        finally:
            logging.captureWarnings(False)
            warnings.formatwarning = formatwarning
            for lg, level, propagate in saved:
                lg.removeHandler(handler)
                lg.setLevel(level)
                lg.propagate = propagate


def output_path(path) -> Path:
    """`path` as a Path, with its directory created.

    Raises
    ------
    ValueError
        If `path` is a directory.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path} is a directory; give a file name")
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def axes_text(kwargs: dict) -> str:
    """The swept axes of :func:`kinkmap.sweep` keyword arguments, e.g. ``"D 12 x sigma1 9"``
    ("" if every axis is a single value)."""
    return shape_text({k: np.size(v) for k, v in kwargs.items()
                       if k in AXIS_KEYS and np.ndim(v) == 1}, none="")


def user_path(text) -> str:
    """`text` (a path or a message) with kinkmap's temporary file names replaced by the
    user's (:func:`kinkmap.io.strip_temporaries`, beside the builder of those names):
    ``dir/.map.nc.tmp-123-0a1b2c3d4e5f`` -> ``dir/map.nc``.

    Examples
    --------
    >>> user_path("/out/.b.csv.tmp-28195-509568abc9b1")
    '/out/b.csv'
    >>> user_path("'.m.zarr.tmp-7-00ff/zarr.json': Permission denied")
    "'m.zarr/zarr.json': Permission denied"
    """
    from ..io import strip_temporaries  # xarray: only once there is something to say

    return strip_temporaries(str(text))


def error_line(exc: BaseException) -> str:
    """An exception as the one line the user sees.

    A file error names the file (the user's path: a temporary name kinkmap writes beside
    it is replaced by the path it stands for; for a failed rename onto the user's path,
    that path); every line break is removed.
    """
    if isinstance(exc, OSError) and exc.strerror and (exc.filename or exc.filename2):
        name = exc.filename
        if exc.filename2 and (not name or user_path(name) != str(name)):
            name = exc.filename2           # os.replace(temporary, path): the user's path
        text = f"{name}: {exc.strerror}"
    elif isinstance(exc, MemoryError):
        detail = str(exc)
        text = ("not enough memory for this request" + (f" ({detail})" if detail else "")
                + "; ask for fewer points (smaller axes, --scale) or, for a sweep, let "
                "'kinkmap sweep' write it chunk by chunk")
    else:
        text = str(exc) or type(exc).__name__
    return user_path(" ".join(text.split()))


def _bug_line(exc: BaseException) -> str:
    """The one line of an unexpected exception: kinkmap's bug, not the user's input."""
    return (f"internal error, a bug in kinkmap: {type(exc).__name__}: {error_line(exc)} "
            "(run the command again with --debug for the traceback, and please report it)")


class _HelpFormatter(argparse.HelpFormatter):
    """argparse's wrapping of descriptions and epilogs, except that a paragraph whose
    lines are indented (the examples of an epilog) is kept as it is written."""

    def _fill_text(self, text, width, indent):
        paragraphs = []
        for paragraph in text.split("\n\n"):
            if any(line.startswith(" ") for line in paragraph.splitlines()):
                paragraphs.append("\n".join(indent + line for line in paragraph.splitlines()))
            else:
                paragraphs.append(super()._fill_text(paragraph, width, indent))
        return "\n\n".join(paragraphs)


# argparse's message for a value outside `choices` (Python 3.11: the choices as reprs)
_INVALID_CHOICE = re.compile(r"argument (?P<arg>\S+): invalid choice: (?P<value>'[^']*'|\S+) "
                             r"\(choose from (?P<choices>.*)\)$")


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit status 2), a "did you mean" for a
    misspelt command or choice, and help texts whose indented examples keep their lines."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        m = _INVALID_CHOICE.match(" ".join(message.split()))
        if m:
            value = m.group("value").strip("'")
            choices = re.findall(r"'([^']*)'", m.group("choices"))
            if m.group("arg") == "COMMAND":
                # difflib's usual cutoff, 0.6: 'frobnicate' is not taken for 'orbit'
                hint = suggest(value, choices) if closest(value, choices)[1] >= 0.6 else ""
                message = (f"unknown command {value!r}{hint}; the commands "
                           f"are {', '.join(choices)} (argument COMMAND: invalid choice: "
                           f"{value!r})")
            else:
                message += suggest(value, choices)
        m = re.match(r"argument (\S+?)(?:/\S+)?: expected one argument", message)
        if m and m.group(1).startswith("--"):
            # argparse takes "-1,1" or "-1e308" for a flag: say how to pass such a value
            message += (f" (a value that starts with '-' is written {m.group(1)}=VALUE, "
                        f"e.g. {m.group(1)}=-1)")
        self.exit(EXIT_USAGE, f"kinkmap: error: {' '.join(message.split())} "
                              f"(see '{self.prog} --help')\n")


def _common_options(force: bool = True) -> argparse.ArgumentParser:
    """--debug, --quiet and --verbose, accepted after the command as well as before it,
    and --force (not for a command that writes nothing: `force` False)."""
    common = argparse.ArgumentParser(add_help=False)
    default = argparse.SUPPRESS  # subparsers must not overwrite the top-level values
    common.add_argument("--debug", action="store_true", default=default,
                        help="show the full traceback on errors")
    common.add_argument("-q", "--quiet", action="store_true", default=default,
                        help="no progress bar, no status lines (results still print)")
    common.add_argument("-v", "--verbose", action="store_true", default=default,
                        help="debug lines as well (e.g. each chunk written)")
    if not force:
        return common
    common.add_argument("--force", action="store_true", default=False,
                        help="replace output files that are already there (without it, a "
                             "command replaces only files it wrote itself for the same job)")
    return common


def build_parser() -> argparse.ArgumentParser:
    """The ``kinkmap`` argument parser with all its subcommands."""
    common = _common_options()
    reading = _common_options(force=False)       # for the commands that write nothing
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
    # the commands, their flags and choices, and file names for file arguments
    # (options.path); docs/usage.md says where to put it
    shtab.add_argument_to(parser, "--print-completion", metavar="SHELL",
                          help=f"print the shell completion script for SHELL "
                               f"({', '.join(shtab.SUPPORTED_SHELLS)}) and exit")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="debug lines as well")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(
            sub, reading if name in _READ_ONLY else common)
    return parser


def main(argv=None) -> int:
    """Run the ``kinkmap`` command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 for bad input (one line on stderr), 1 for an unexpected exception
        (a bug in kinkmap: one line, the traceback with --debug), 130 if interrupted by Ctrl-C
        (143 by SIGTERM, 129 by SIGHUP; whatever was being written is cleaned up first), 141 (silently)
        if stdout is a pipe whose reader has gone.
    """
    try:
        with signals_as_interrupts():
            return _main(argv)
    except KeyboardInterrupt as exc:       # at any moment: one line, status 130 (143 ...)
        if "--debug" in (sys.argv[1:] if argv is None else argv):
            raise
        detail = error_line(exc) if str(exc) else ""
        print(f"kinkmap: interrupted{': ' + detail if detail else ''}", file=sys.stderr)
        return 128 + getattr(exc, "signum", 2)     # 130 for Ctrl-C, 143 for SIGTERM
    except BrokenPipeError:                # `kinkmap info MAP | head`: silent, like Unix tools
        _silence_stdout()
        return EXIT_BROKEN_PIPE


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush of a closed pipe
    does not print an error of its own."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _main(argv) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    except BrokenPipeError:    # `kinkmap --print-completion bash | head`: main's, silent
        raise
    except Exception as exc:   # noqa: BLE001 - an argument type's bug: still one line
        if "--debug" in (sys.argv[1:] if argv is None else argv):
            raise
        print(f"kinkmap: error: {_bug_line(exc)}", file=sys.stderr)
        return EXIT_BUG
    if args.command is None:
        print("kinkmap: error: choose a command (start with 'kinkmap run'; see "
              "'kinkmap --help')", file=sys.stderr)
        return EXIT_USAGE
    if args.quiet and args.verbose:
        print("kinkmap: error: give -q/--quiet or -v/--verbose, not both", file=sys.stderr)
        return EXIT_USAGE
    ui = UI(quiet=args.quiet, verbose=args.verbose)
    try:
        if not args.quiet:
            log_seconds()                  # a bad KINKMAP_PROGRESS_SECONDS before any work
        with logging_to_stderr(ui), program(f"kinkmap {args.command}"):
            return int(args.func(args, ui) or EXIT_OK)
    except (KeyboardInterrupt, BrokenPipeError):
        raise                              # main's: the same line at any moment
    except (ValueError, OSError, tomllib.TOMLDecodeError, MemoryError) as exc:
        # ValueError includes kinkmap's TypeError (checks.KinkmapTypeError)
        if args.debug:
            raise
        print(f"kinkmap: error: {error_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:   # noqa: BLE001 - not the user's input: a bug, one line still
        if args.debug:
            raise
        print(f"kinkmap: error: {_bug_line(exc)}", file=sys.stderr)
        return EXIT_BUG
