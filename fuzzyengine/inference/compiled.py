"""The optional numba backend: Mamdani grid outputs aggregated and defuzzified in one loop.

For a batch, a Mamdani output's grid stage (clip or scale each fired rule's set, fold the sets
by max or sum, then the centroid) is where small systems spend their time, in passes over
(rows x grid points) arrays.  :func:`centroid_outputs` does the same arithmetic row by row in
one compiled loop that keeps a row's grid in cache and touches only each fired set's window.

It gives the numpy path's numbers bit for bit: max folds are exact in any order, sums fold in
the firing order as ``np.add.at`` does, and the centroid's two sums follow numpy's pairwise
summation of a contiguous row (:func:`.numba_loops.pairwise_sum`) — tests/test_numba_backend.py
compares the two paths on every system it covers.

Off by default (``backend="numpy"``); ``backend="numba"`` needs the ``numba`` extra.  Outputs it
does not cover (other defuzzifiers, aggregations or implications) take the numpy path.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from ..arrays import Array

__all__ = ["BACKENDS", "BackendUnavailableError", "centroid_outputs", "covers", "require"]

BACKENDS = ("numpy", "numba")
"""What runs batches: numpy (the default), or numba for the outputs it covers."""
IMPLICATIONS = {"min": 0, "product": 1}
AGGREGATIONS = {"max": 0, "unbounded_sum": 1}
"""What the compiled loop implements, by the code it takes."""


class BackendUnavailableError(ImportError):
    """``backend="numba"`` was asked for where numba is not installed."""


def require(backend: str) -> None:
    """Check that ``backend`` is known and importable (ValueError, BackendUnavailableError)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend '{backend}'; expected one of {', '.join(BACKENDS)}")
    if backend == "numba":
        _compiled()


CENTROIDS = ("centroid", "centroid_midpoint")
"""The defuzzifiers that take the centroid of the aggregated grid (on their own grids)."""


def covers(method: str, implication: str, aggregation: str) -> bool:
    """Whether the compiled loop computes an output defuzzified by ``method``."""
    return method in CENTROIDS and implication in IMPLICATIONS and aggregation in AGGREGATIONS


def centroid_outputs(fired: tuple[Array, Array, Array], n_rows: int, windows: tuple[Array, Array],
                     grid: Array, norms: tuple[str, str]) -> Array:
    """The centroid (N,) of each row's aggregated set, NaN where no rule fired.

    ``fired``: the rows (F,), window numbers (F,) and degrees (F,) of the firings, in the
    batch's order; ``windows``: the start (K,) and values (K, W) of each window on ``grid``;
    ``norms``: the implication and aggregation (:func:`covers`).
    """
    rows, which, degrees = fired
    starts, values = windows
    implication, aggregation = norms
    loop = _compiled()
    out: Array = loop(np.ascontiguousarray(rows, dtype=np.int64),
                      np.ascontiguousarray(which, dtype=np.int64),
                      np.ascontiguousarray(degrees, dtype=np.float64), n_rows,
                      np.ascontiguousarray(starts, dtype=np.int64),
                      np.ascontiguousarray(values, dtype=np.float64),
                      np.ascontiguousarray(grid, dtype=np.float64),
                      IMPLICATIONS[implication], AGGREGATIONS[aggregation])
    return out


@cache
def _compiled() -> Callable[..., Any]:
    """The jitted loop (compiled on first use; numba caches it on disk)."""
    try:
        from .numba_loops import centroid_loop
    except ImportError as error:
        raise BackendUnavailableError("backend 'numba' needs numba: pip install "
                                     "'fuzzyengine[numba]'") from error
    return centroid_loop
