"""A run function for sweep tests: the scenario's description says which fault.

``fine`` simulates; ``raise`` raises; ``hang`` sleeps past any limit; ``die``
kills the worker process it runs in; ``die_once:<file>`` kills it only if
``<file>`` does not exist yet (it creates it first), then simulates;
``vanish_once:<file>`` does the same, but first tells the worker's nanny not
to start it again (so the cluster loses the worker for good, as dask's
SpecCluster closes the nanny of a worker slow to come back);
``listen:<file>`` writes to ``<file>`` (JSON) every socket listening in the
sweep's processes (the sweep, which runs the scheduler, and every process it
started), then simulates.
"""

import json
import os
import time

import psutil
from distributed import get_worker
from distributed.utils import sync

from drake_wmr.simulation import simulate


def faulty_run(scenario, controller):
    what = scenario.description
    if what == "raise":
        raise RuntimeError("a fault on purpose")
    if what == "hang":
        time.sleep(3600)
    if what == "die":
        os._exit(13)
    if what.startswith("die_once:"):
        marker = what.split(":", 1)[1]
        if not os.path.exists(marker):
            open(marker, "w").close()
            os._exit(13)
    if what.startswith("vanish_once:"):
        marker = what.split(":", 1)[1]
        if not os.path.exists(marker):
            open(marker, "w").close()
            worker = get_worker()
            sync(worker.loop, _close_nanny_gracefully, worker)
            os._exit(13)
    if what.startswith("listen:"):
        sweep = psutil.Process(os.getppid())  # the worker's nanny runs in it
        listening = [
            [process.pid, c.laddr.ip, c.laddr.port]
            for process in [sweep, *sweep.children(recursive=True)]
            for c in process.net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN
        ]
        record = {
            "sweep": sweep.pid,
            "worker": os.getpid(),
            "scheduler": get_worker().scheduler.address,
            "listening": listening,
        }
        with open(what.split(":", 1)[1], "w") as handle:
            json.dump(record, handle)
    return simulate(scenario, controller, raise_on_failure=False)


async def _close_nanny_gracefully(worker):
    """Tell ``worker``'s nanny to close when the worker ends, not restart it."""
    async with worker.rpc(worker.nanny) as nanny:
        await nanny.close_gracefully(reason="vanish_once")
