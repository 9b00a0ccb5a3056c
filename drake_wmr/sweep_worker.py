"""Set-up of the worker processes of a sweep's own LocalCluster (a dask preload).

A Ctrl-C in a terminal reaches every process of its foreground group, the
workers too; the sweep (the parent) handles it: it cancels the queued runs,
closes the cluster and kills the workers that do not stop. So the workers
ignore SIGINT, instead of each printing a KeyboardInterrupt traceback. They
still end with the parent, and SIGTERM and SIGKILL still end them.
"""

import signal
import threading

# What a run imports (Drake, the plants, the controllers), imported as the
# worker starts: a run's wall-time limit then counts the run, not these
# imports, which a worker's first run (or a restarted worker's) would pay.
import drake_wmr.sweep  # noqa: F401


def dask_setup(worker) -> None:
    """Run by dask in each worker process as it starts (``preload``).

    Args:
        worker: the dask ``Worker`` (unused).
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        # The sweep starts its workers with SIGINT blocked (they inherit
        # it), so that a Ctrl-C while they import stops none of them.
        if hasattr(signal, "pthread_sigmask"):
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


__all__ = ["dask_setup"]
