"""Where work runs: in this process, or on a Dask cluster when the user asks for one.

``--workers N`` starts a ``distributed.LocalCluster`` of N single-threaded worker processes
on the loopback address; ``--scheduler ADDRESS`` (or the ``DASK_SCHEDULER_ADDRESS``
environment variable) connects to a running scheduler, on this machine or another.  Without
either the work runs here and Dask is not needed: it is the ``dask`` extra.  A home-made
scheduler is out of the question: Dask's retries a lost worker's tasks, ships data once with
``scatter`` and is what a user's cluster already runs.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

Job = TypeVar("Job")

__all__ = ["SCHEDULER_VARIABLE", "ClusterUnavailableError", "cluster_client", "gathered",
           "ordered_results"]

SCHEDULER_VARIABLE = "DASK_SCHEDULER_ADDRESS"
"""The environment variable Dask itself reads for the scheduler's address."""


class ClusterUnavailableError(ImportError):
    """A cluster was asked for where dask and distributed are not installed."""


@contextmanager
def cluster_client(workers: int | None, scheduler: str | None) -> Iterator[Any | None]:
    """A ``distributed.Client`` of the cluster asked for (``workers`` local processes, or the
    ``scheduler`` at an address, or the one :data:`SCHEDULER_VARIABLE` names), closed on exit
    (with the local cluster it started); None when none is asked for."""
    if workers is not None and scheduler is not None:
        raise ValueError("give --workers (a local cluster) or --scheduler (a running one), not both")
    address = scheduler or (None if workers is not None else os.environ.get(SCHEDULER_VARIABLE))
    if workers is None and not address:
        yield None
        return
    try:
        import distributed
    except ImportError as error:
        raise ClusterUnavailableError("a Dask cluster needs dask and distributed: pip install "
                                      "'fuzzyengine[dask]'") from error
    untyped: Any = distributed  # distributed's constructors carry no annotations
    if workers is not None:
        import dask

        # The workers' statistical profiler samples every thread's stack each 10 ms: 10-15 %
        # of a sweep's time on these pure-Python tasks (measured on the tests' tiny sweep).
        with dask.config.set({"distributed.worker.profile.enabled": False}), \
                untyped.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address="127.0.0.1:0") as local, \
                untyped.Client(local) as client:
            yield client
    else:
        with untyped.Client(address) as client:
            yield client


def ordered_results(client: Any, task: Callable[..., Any], shared: Any, items: Iterable[Any],
                    in_flight: int) -> Iterator[Any]:
    """``task(shared, item)`` for each of ``items`` on the cluster, the results in the items'
    order; ``shared`` is sent to every worker once, and at most ``in_flight`` items are out at
    a time, so a long stream of items never piles up in memory.  A task's error is raised here,
    in order, as the task raised it."""
    [scattered] = client.scatter([shared], broadcast=True)
    pending: deque[Any] = deque()
    for item in items:
        pending.append(client.submit(task, scattered, item, pure=False))
        if len(pending) >= in_flight:
            yield pending.popleft().result()
    while pending:
        yield pending.popleft().result()


def gathered(work: Callable[[Job], Any], jobs: Sequence[Job], processes: int,
             client: Any | None = None, done: Callable[[], None] | None = None) -> list[Any]:
    """``work(job)`` for every job, the results in job order: as tasks on ``client``'s
    cluster, else in a pool of ``processes`` local processes (1: in this process, one after
    the other); ``done()`` after each job finishes, in whatever order they finish.  A job's
    error is raised here (the others' results are dropped)."""
    finished = done if done is not None else (lambda: None)
    if client is not None:
        import distributed

        untyped: Any = distributed
        futures = client.map(work, list(jobs), pure=False)
        index = {future.key: k for k, future in enumerate(futures)}
        results: dict[int, Any] = {}
        for future in untyped.as_completed(futures):
            results[index[future.key]] = future.result()
            finished()
        return [results[k] for k in range(len(jobs))]
    if processes <= 1 or len(jobs) <= 1:
        in_order = []
        for job in jobs:
            in_order.append(work(job))
            finished()
        return in_order
    from concurrent.futures import ProcessPoolExecutor, as_completed  # (multiprocessing: 20 ms)

    with ProcessPoolExecutor(min(processes, len(jobs))) as pool:
        pending = {pool.submit(work, job): k for k, job in enumerate(jobs)}
        results = {}
        for future in as_completed(pending):
            results[pending[future]] = future.result()
            finished()
    return [results[k] for k in range(len(jobs))]

