"""Tests on a real Dask LocalCluster: the cluster, and a fault (SIGKILL a worker process while it
runs a task)."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


def loopback_cluster(scratch: Path) -> Any:
    """A LocalCluster of two single-threaded worker processes on the loopback address, their
    temporary files (Dask's and the tasks') under ``scratch``: a worker killed mid-task leaves
    its task's scratch folder there, not in the system's temporary folder."""
    import distributed

    return distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                    local_directory=str(scratch), env={"TMPDIR": str(scratch)})


@contextmanager
def killing_a_busy_worker(client: Any) -> Iterator[list[str]]:
    """Within it, the first worker seen processing a task is killed (SIGKILL, as a crash or
    the OOM killer would); the list holds its address once done.  The nanny starts a new
    worker, and Dask runs the lost tasks again elsewhere."""
    killed: list[str] = []

    def kill() -> None:
        deadline = time.monotonic() + 600  # the runs take 10-20 s here; a hang guard only
        while not killed and time.monotonic() < deadline:
            busy = [worker for worker, keys in client.processing().items() if keys]
            if busy:
                pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed.append(busy[0])
            time.sleep(0.05)

    killer = threading.Thread(target=kill)
    killer.start()
    try:
        yield killed
    finally:
        killer.join()
