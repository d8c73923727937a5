"""Test-session settings.

Under CI (CI=true) hypothesis draws the same examples on every run, so that a CI verdict
is reproducible; locally it keeps exploring new ones (and its database replays failures).
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
