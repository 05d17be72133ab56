"""Shared test set-up: the core is importable as ``animtools`` from the checkout."""

import os
import sys
import tempfile
from pathlib import Path

# Hypothesis keeps caches on disk even without an example database; keep
# them out of the working tree.
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", tempfile.mkdtemp(prefix="animtools-hypothesis-"))

CHECKOUT = Path(__file__).resolve().parent.parent
if str(CHECKOUT) not in sys.path:
    sys.path.insert(0, str(CHECKOUT))

from hypothesis import settings  # noqa: E402

# No example database on disk (the tree stays clean) and no per-example
# deadline (CI machines are slow and shared).  Locally each run draws fresh
# examples; under CI the draw is fixed, so a landing is judged on the code,
# not on the luck of the draw.
settings.register_profile("animtools", database=None, deadline=None)
settings.register_profile("animtools-ci", database=None, deadline=None, derandomize=True)
settings.load_profile("animtools-ci" if os.environ.get("CI") else "animtools")
