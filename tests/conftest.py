"""Test-session settings.

The tests live beside what they test: a folder per package (``salt/``, ``solvers/``,
``io/``, ``plot/``, ``checkpoint/``, ``cli/``), a file per top-level module or theme here.
What they share is here too: ``_helpers.py`` (independent references: the model written
again from docs/model.md, mpmath and scipy solutions), ``_soak.py`` (the random-grid
soak), put on the import path below for every folder.

Hypothesis draws the same examples on every run by default (``derandomize``), so that a
verdict is reproducible: CI on a fresh machine sees exactly the cases seen here. Set
``KINKMAP_FUZZ_EXPLORE=1`` to draw new random examples instead (and let hypothesis's
database replay the failures it finds); do that when changing a kernel.
"""

import os
import sys
from pathlib import Path

from hypothesis import settings

sys.path.insert(0, str(Path(__file__).resolve().parent))     # _helpers, _soak from any folder

settings.register_profile("reproducible", derandomize=True, database=None)
settings.register_profile("explore")
settings.load_profile("explore" if os.environ.get("KINKMAP_FUZZ_EXPLORE") else "reproducible")
