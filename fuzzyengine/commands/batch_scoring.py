"""Scoring a batch's chunks, in this process or on a Dask cluster, the outputs in order.

The CSV and Parquet readers hand over chunks of rows; each chunk is evaluated by
:func:`~fuzzyengine.inference.evaluation.evaluate` with its first row's number, here or as a
task on the cluster (:func:`~fuzzyengine.cluster.ordered_results`: the compiled tables sent
to each worker once, a bounded number of chunks in flight), so the outputs are the same
either way, bit for bit.  A policy error in a chunk (a row out of range, no rule fired) is
raised for the chunk at fault, for the reader to name its line; a chunk the reader cannot
read is reported after the chunks read before it (on the cluster, later chunks are read
while earlier ones are scored: their errors come first, as here).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Iterator
from typing import Any, TypeVar

from ..arrays import Array
from ..compiler.tables import BehaviourTables
from ..errors import InputError, NoRuleFiredError

__all__ = ["IN_FLIGHT_PER_WORKER", "PolicyError", "scored"]

Chunk = TypeVar("Chunk")
PolicyError = InputError | NoRuleFiredError
IN_FLIGHT_PER_WORKER = 2
"""Chunks out on the cluster per worker: one computing, one on its way, none piling up."""


def _score(shared: tuple[BehaviourTables, str], item: tuple[int, Array]) -> Array:
    """A worker's task: the outputs of one chunk (its first row's number, its inputs)."""
    from ..inference.evaluation import infer_batch

    tables, backend = shared
    first_row, inputs = item
    return infer_batch(tables, inputs, first_row=first_row, backend=backend)


def scored(tables: BehaviourTables, chunks: Iterable[Chunk], inputs_of: Callable[[Chunk], Array],
           how: tuple[str, Any | None],
           located: Callable[[Chunk, int, PolicyError], Exception]) -> Iterator[tuple[Chunk, Array]]:
    """Each chunk with its outputs, in order; ``how``: the backend and a ``distributed.Client``
    (None: here).  A policy error is raised as ``located(chunk, first_row, error)``; the
    reader's error (a malformed line, an unreadable row group) after the chunks before it."""
    backend, client = how
    held: deque[tuple[int, Chunk]] = deque()
    unread: list[Exception] = []

    def items() -> Iterator[tuple[int, Array]]:
        first_row = 0
        read = iter(chunks)
        while True:
            try:
                chunk = next(read, None)
                if chunk is None:
                    return
                inputs = inputs_of(chunk)
            except Exception as exc:  # kept for after the chunks already out
                unread.append(exc)
                return
            held.append((first_row, chunk))
            yield first_row, inputs
            first_row += len(inputs)

    if client is None:
        results: Iterator[Array] = (_score((tables, backend), item) for item in items())
    else:
        from ..cluster import ordered_results

        workers = max(1, len(client.scheduler_info().get("workers", {})))
        results = ordered_results(client, _score, (tables, backend), items(),
                                  IN_FLIGHT_PER_WORKER * workers)
    while True:
        try:
            outputs = next(results)
        except StopIteration:
            break
        except (InputError, NoRuleFiredError) as exc:
            first_row, chunk = held[0]
            raise located(chunk, first_row, exc) from None
        yield held.popleft()[1], outputs
    if unread:
        raise unread[0]
