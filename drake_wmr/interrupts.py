"""Ctrl-C and SIGTERM held until the main thread is where it can stop cleanly.

Python raises ``KeyboardInterrupt`` wherever the main thread happens to be
when SIGINT arrives. While it waits on a process pool or a dask cluster, that
is inside ``threading.Condition.wait`` (``Future.result``, ``as_completed``,
dask's ``sync``), and an interrupt there, between waking and retaking the
lock, leaves ``with condition:`` releasing a lock it does not hold:
``RuntimeError: release unlocked lock`` instead of the interrupt (seen on
loaded machines). So while a study's pool or a sweep's cluster runs, the
signal is only recorded (:class:`HeldInterrupts`), and the loop that waits
for runs, with a short timeout, raises it at its next turn
(:meth:`HeldInterrupts.check`).
"""

import contextlib
import signal
import threading
from multiprocessing import resource_tracker

# The signals that stop a study or a sweep (SIGTERM through drake-wmr).
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class HeldInterrupts:
    """Within ``with``: SIGINT and SIGTERM recorded, raised only by :meth:`check`.

    Only a signal whose handler is a Python function (``KeyboardInterrupt``
    for SIGINT by default, SIGTERM under ``drake-wmr``) is held; one left to
    the system (the default SIGTERM, or an ignored SIGINT) stays as it is.
    Outside the main thread, where handlers cannot be set, nothing is held
    (and :meth:`check` never raises).

    A signal held at the end of the ``with`` is raised then, unless one was
    raised by :meth:`check` already (the second Ctrl-C while a stop is under
    way is dropped) or an exception is leaving the block.
    """

    def __init__(self):
        self._previous = {}
        self._held = None
        self._raised = False

    def __enter__(self) -> "HeldInterrupts":
        return self.hold()

    def __exit__(self, kind, error, traceback) -> None:
        held = self._held
        handler = self._previous.get(held)
        if self.release() and kind is None:
            handler(held, None)

    def hold(self) -> "HeldInterrupts":
        """Start holding (what ``with`` does on entry; again while holding:
        nothing)."""
        if self._previous or threading.current_thread() is not threading.main_thread():
            return self
        for signum in STOP_SIGNALS:
            handler = signal.getsignal(signum)
            if callable(handler):
                self._previous[signum] = handler
                signal.signal(signum, self._hold)
        return self

    def release(self) -> bool:
        """Stop holding; whether a signal was held and not raised (it is dropped)."""
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}
        held, self._held = self._held, None
        return held is not None and not self._raised

    @property
    def pending(self) -> bool:
        """Whether a signal is held, not yet raised."""
        return self._held is not None

    def check(self) -> None:
        """Raise what the held signal's own handler raises (``KeyboardInterrupt``)."""
        held, self._held = self._held, None
        if held is not None:
            self._raised = True
            self._previous[held](held, None)

    def _hold(self, signum, frame) -> None:
        if self._held is None:
            self._held = signum


@contextlib.contextmanager
def sigint_blocked():
    """SIGINT blocked in this thread inside (held until the end, not lost).

    The processes started inside inherit the block: a Ctrl-C to the whole
    process group then does not stop them while they import, before they
    can set their own handling (the workers of a sweep ignore SIGINT, and
    leave stopping them to the sweep).

    multiprocessing's resource tracker, when it starts, unblocks SIGINT in
    the thread that starts it (dask's event loop, at its first queue), and
    every thread and process that thread starts later would inherit that:
    so it is started first, here.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    resource_tracker.ensure_running()
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


__all__ = ["STOP_SIGNALS", "HeldInterrupts", "sigint_blocked"]
