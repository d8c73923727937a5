"""``python -m kinkmap`` and the ``kinkmap`` command: the command line (:mod:`kinkmap.cli`).

:func:`main` is the console entry point: it loads the command line itself, so that Ctrl-C
while the libraries load is one line and status 130 too, not a traceback.
"""

import sys


def main() -> int:
    """Run the command line; returns its exit status."""
    try:
        from .cli import main as cli_main
    except KeyboardInterrupt:
        print("kinkmap: interrupted", file=sys.stderr)
        return 130
    return cli_main()


if __name__ == "__main__":
    sys.exit(main())
