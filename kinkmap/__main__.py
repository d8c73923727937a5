"""``python -m kinkmap``: the command line (see :mod:`kinkmap.cli`)."""

import sys

from .cli import main

sys.exit(main())
