"""Progress and cancellation, QGIS-free.

The engine reports to a :class:`Progress`; the Processing layer builds one
from a ``QgsProcessingFeedback`` (see ``processing_provider.base``), a command
line builds one that prints. Long loops call :meth:`Progress.update`, which
also raises :class:`~.errors.Cancelled` when the user has asked to stop.
"""

from .errors import Cancelled


class Progress:
    """Fraction-of-work sink with cancellation.

    ``callback(percent, message)`` receives 0..100; ``is_cancelled()`` is
    polled on every update. :meth:`sub` maps a child step onto a slice of
    this one, so nested stages report one monotonic bar.
    """

    def __init__(self, callback=None, is_cancelled=None, info=None, _start=0.0, _end=1.0):
        self._callback = callback
        self._is_cancelled = is_cancelled
        self._info = info
        self._start = _start
        self._end = _end

    def update(self, fraction, message=None):
        """Report ``fraction`` (0..1) of this step done; raise if cancelled."""
        self.check_cancelled()
        if self._callback is not None:
            fraction = min(max(float(fraction), 0.0), 1.0)
            percent = 100.0 * (self._start + (self._end - self._start) * fraction)
            self._callback(percent, message)

    def check_cancelled(self):
        if self._is_cancelled is not None and self._is_cancelled():
            raise Cancelled("Cancelled by the user.")

    def info(self, message):
        """A line for the log (QGIS: feedback.pushInfo)."""
        if self._info is not None:
            self._info(message)

    def tapped(self, listener):
        """This progress, with every log line also handed to ``listener`` (and its children's lines)."""
        own = self._info

        def info(message):
            listener(message)
            if own is not None:
                own(message)

        return Progress(self._callback, self._is_cancelled, info, self._start, self._end)

    def sub(self, start, end):
        """A child progress covering ``start..end`` (fractions) of this one."""
        span = self._end - self._start
        return Progress(self._callback, self._is_cancelled, self._info,
                        self._start + span * start, self._start + span * end)


NO_PROGRESS = Progress()


def printing_progress(stream=None):
    """A progress for command lines: prints whole percents as they change."""
    import sys

    out = stream or sys.stderr
    last = [-1]

    def callback(percent, message):
        p = int(percent)
        if p != last[0]:
            last[0] = p
            out.write(f"\r{p:3d}% {message or ''}"[:100].ljust(40))
            if p >= 100:
                out.write("\n")
            out.flush()

    return Progress(callback, None, lambda m: out.write(m + "\n"))
