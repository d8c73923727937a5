"""The ``kinkmap`` command line (also ``python -m kinkmap``).

A thin layer over the public API: it parses arguments, calls the library and speaks to
people. Results (tables, summaries, written files) go to stdout, the progress bar and
notes to stderr. Bad input (a missing file, a bad config, an invalid parameter, a path
that is a directory or cannot be written, a request too large for the memory) gives a
one-line ``kinkmap: error: ...`` on stderr and exit status 2, without a traceback unless
``--debug``; a file error names the user's path, never the temporary file kinkmap writes
beside it. An unexpected exception (a bug in kinkmap) is one line too, saying so, with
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
import importlib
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
from .progress import ProgressBar

__all__ = ["main", "build_parser", "COMMANDS", "EXIT_OK", "EXIT_BUG", "EXIT_USAGE",
           "EXIT_INTERRUPTED", "EXIT_BROKEN_PIPE", "UI", "ProgressBar", "output_path", "error_line", "axes_text",
           "user_path"]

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

    Parameters
    ----------
    quiet : bool
        ``--quiet``: no status lines and no notes (results still print).
    """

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


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line each on stderr."""
    print(f"kinkmap: warning: {user_path(' '.join(str(message).split()))}", file=sys.stderr)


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
    """--debug and --quiet, accepted after the command as well as before it, and --force
    (not for a command that writes nothing: `force` False)."""
    common = argparse.ArgumentParser(add_help=False)
    default = argparse.SUPPRESS  # subparsers must not overwrite the top-level values
    common.add_argument("--debug", action="store_true", default=default,
                        help="show the full traceback on errors")
    common.add_argument("-q", "--quiet", action="store_true", default=default,
                        help="no progress bar, no status lines (results still print)")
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
    ui = UI(quiet=args.quiet)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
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
