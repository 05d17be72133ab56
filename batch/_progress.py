# SPDX-License-Identifier: GPL-3.0-or-later
"""Machine-readable progress on stdout: the lines Open Job Description runners read.

``openjd_progress: <percent>`` (a float from 0 to 100) and
``openjd_status: <text>`` are the Open Job Description way for a task's
process to report progress; Deadline Cloud's worker and the ``openjd`` CLI
pick them out of the output, and any other caller can read them the same
way.  Operators report progress through ``operators._common.Progress``;
:meth:`ProgressLines.following` turns those steps into lines.
"""

import contextlib
import sys
import time

from ..operators import _common

#: Lines are printed at most this often (seconds), except the first and the last.
_INTERVAL = 0.5


class ProgressLines:
    """Prints the progress of one command as it moves from 0 to 1."""

    def __init__(self, stream=None):
        self.stream = stream
        self.printed = None
        self.printed_at = 0.0

    def _write(self, line):
        stream = self.stream or sys.stdout
        stream.write(line + "\n")
        stream.flush()

    def status(self, text):
        # One line per message: a newline would end it early.
        self._write("openjd_status: " + " ".join(str(text).split()))

    def fraction(self, value, force=False):
        percent = round(100.0 * min(max(value, 0.0), 1.0), 1)
        now = time.monotonic()
        if percent == self.printed or (not force and self.printed is not None and now - self.printed_at < _INTERVAL):
            return
        self.printed, self.printed_at = percent, now
        self._write(f"openjd_progress: {percent:.1f}")

    @contextlib.contextmanager
    def following(self, start, end):
        """While the block runs, an operator's progress bar moves these lines from ``start`` to ``end``.

        Operators report through ``_common.Progress.show``; it is wrapped for
        the block (and restored after), since operators have no other hook
        for a caller to follow them.
        """
        original = _common.Progress.show
        lines = self

        def show(progress, step):
            original(progress, step)
            lines.fraction(start + (end - start) * min(max(step, 0), progress.total) / progress.total)

        _common.Progress.show = show
        try:
            yield
        finally:
            _common.Progress.show = original
        self.fraction(end)

    def steps(self, start, end, total):
        """A callback ``report(step)`` that moves the lines from ``start`` to ``end`` over ``total`` steps."""
        total = max(int(total), 1)

        def report(step):
            self.fraction(start + (end - start) * min(step, total) / total)

        return report
