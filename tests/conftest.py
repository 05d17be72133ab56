"""Shared test set-up: the core is importable as ``animtools`` from the checkout."""

import sys
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parent.parent
if str(CHECKOUT) not in sys.path:
    sys.path.insert(0, str(CHECKOUT))

from hypothesis import settings

# No example database on disk (the tree stays clean) and no per-example
# deadline (CI machines are slow and shared).
settings.register_profile("animtools", database=None, deadline=None)
settings.load_profile("animtools")
