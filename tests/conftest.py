"""Test-session settings.

Hypothesis draws the same examples on every run by default (``derandomize``), so that a
verdict is reproducible: CI on a fresh machine sees exactly the cases seen here. Set
``KINKMAP_FUZZ_EXPLORE=1`` to draw new random examples instead (and let hypothesis's
database replay the failures it finds); do that when changing a kernel.
"""

import os

from hypothesis import settings

settings.register_profile("reproducible", derandomize=True, database=None)
settings.register_profile("explore")
settings.load_profile("explore" if os.environ.get("KINKMAP_FUZZ_EXPLORE") else "reproducible")
