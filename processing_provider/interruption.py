"""SIGINT / SIGTERM under ``qgis_process`` cancel a run the way the Cancel button does.

Headless, Ctrl+C or a ``kill`` from a batch scheduler would otherwise end the
process at once (SIGTERM) or raise ``KeyboardInterrupt`` through QGIS
(SIGINT). Here both only set the run's feedback to cancelled: the engine's
:class:`~..engine.progress.Progress` sees it at its next update, raises
``Cancelled``, and the atomic writers remove what was half-written. A second
signal while the cancel is under way is handed to the previous handler
(Python's default: SIGINT raises ``KeyboardInterrupt``, SIGTERM ends the
process), for a run stuck in a long C call.

Handlers are installed only in ``qgis_process`` and only from the main
thread (Python allows no other); QGIS desktop runs algorithms in worker
threads and has its own Cancel button, and its signal handling is left as it is.
"""

import contextlib
import signal
import threading


def headless_main_thread():
    """True inside ``qgis_process`` on its main thread."""
    from qgis.core import QgsApplication

    return QgsApplication.platform() == "qgis_process" and threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def cancel_on_signals(feedback, enabled=None):
    """While inside, SIGINT and SIGTERM cancel ``feedback``; yields an Event that is set on a signal."""
    stop = threading.Event()
    if enabled is None:
        enabled = headless_main_thread()
    if not enabled:
        yield stop
        return
    previous = {}

    def on_signal(signum, frame):
        if stop.is_set():
            handler = previous.get(signum)
            signal.signal(signum, handler if handler is not None else signal.SIG_DFL)
            if callable(handler):
                handler(signum, frame)
            else:
                signal.raise_signal(signum)
            return
        stop.set()
        if feedback is not None:
            feedback.reportError(f"{signal.Signals(signum).name} received: cancelling the run "
                                 "(send it again to stop at once).", False)
            feedback.cancel()

    for sig in (signal.SIGINT, signal.SIGTERM):
        previous[sig] = signal.signal(sig, on_signal)
    try:
        yield stop
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
