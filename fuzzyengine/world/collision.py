"""Collision between steps: the first contact of a robot's swept disc with any primitive.

A step moves the robot's centre along a straight segment p(τ) = p0 + τ m, τ ∈ [0, 1]; the disc
of radius R sweeps a capsule.  Its first contact time is the smallest of:

- for every segment's interior, the τ at which the centre's distance to the segment's line
  falls to R, if the centre is then abreast of the segment (its foot on the line lies between
  the ends) and the robot is approaching the line;
- for every segment end, and every circle of radius r, the smallest root of
  |a − τ m|² = (r + R)² (a: the point relative to p0; r = 0 for segment ends), if the robot
  is approaching the point (a·m > 0).

A robot already touching (a root below 0, from round-off) and moving closer gets τ = 0.
Results are NaN or inf where there is no contact (the callers reduce with ``fmin``); the
functions expect floating-point warnings to be silenced by the caller.  :func:`first_contact_one`
is the twin for one robot on Python floats (see :mod:`fuzzyengine.world.sensors`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..arrays import FloatArray


def _disc_contact(ax: FloatArray, ay: FloatArray, mx: FloatArray, my: FloatArray, mm: FloatArray,
                  reach2: FloatArray | float) -> FloatArray:
    """First τ at which the centre comes within √reach2 of the points (ax, ay) (relative to
    its start); shapes broadcast over (..., N)."""
    b = ax * mx + ay * my
    root = np.sqrt(b * b - mm * (ax * ax + ay * ay - reach2))
    tau = (b - root) / mm
    result: FloatArray = np.maximum(tau, 0.0) / ((b > 0.0) & (tau <= 1.0))
    return result


def _line_contact(segments: FloatArray, a: FloatArray, m: FloatArray, radius: float) -> FloatArray:
    """First τ at which the disc touches each segment's interior: (K, N).  ``a`` (2, K, N):
    each segment's start A relative to the robot; ``m`` (2, 1, N): the move."""
    axes = segments[4:8].reshape(2, 2, *segments.shape[1:])  # n, then u, each (x, y)
    products = axes * a
    start = np.add(products[:, 0], products[:, 1])  # A - p0 along n, along u
    products = axes * m
    move = np.add(products[:, 0], products[:, 1])  # m along n, along u
    approach = np.copysign(1.0, start[0]) * move[0]
    tau = np.maximum((np.abs(start[0]) - radius) / approach, 0.0)
    foot = tau * move[1] - start[1]
    result: FloatArray = tau / ((approach > 0.0) & (tau <= 1.0) & (foot >= 0.0)
                           & (foot <= segments[8]))
    return result


def first_contact(segments: FloatArray, circles: FloatArray | None, x: FloatArray, y: FloatArray,
                  mx: FloatArray, my: FloatArray, radius: float) -> FloatArray:
    """The first contact time τ ∈ [0, 1] of each robot's swept disc (N,), inf if none.

    ``segments`` (fields, K, N) and ``circles`` (fields, C, N) are the gathered primitive
    columns (:data:`fuzzyengine.world.geometry.SEGMENT_FIELDS`, ``CIRCLE_FIELDS``).
    """
    mm = mx * mx + my * my
    ax, ay = segments[0:2] - x, segments[2:4] - y
    ends = _disc_contact(ax, ay, mx, my, mm, radius * radius)
    lines = _line_contact(segments, np.concatenate((ax[:1], ay[:1])),
                          np.concatenate((mx, my)).reshape(2, 1, -1), radius)
    tau = np.fmin(np.fmin.reduce(ends.reshape(-1, x.shape[0]), axis=0),
                  np.fmin.reduce(lines, axis=0))
    if circles is not None:
        discs = _disc_contact(circles[0] - x, circles[1] - y, mx, my, mm, circles[3])
        tau = np.fmin(tau, np.fmin.reduce(discs, axis=0))
    result: FloatArray = np.fmin(tau, np.inf)  # NaN (no candidate at all) becomes inf
    return result


def first_contact_one(segments: Sequence[Sequence[float]], circles: Sequence[Sequence[float]],
                      x: float, y: float, mx: float, my: float, radius: float) -> float:
    """:func:`first_contact` of one robot on Python floats, from the segment and circle rows
    (fields as in ``SEGMENT_FIELDS``, ``CIRCLE_FIELDS``): the same operations in the same order,
    so the same τ; inf if none.  A candidate that the arrays' path makes NaN or masks out is
    skipped."""
    mm = mx * mx + my * my
    reach2 = radius * radius
    tau = math.inf
    for ax, bx, ay, by, nx, ny, ux, uy, length, _ in segments:
        rx, ry = ax - x, ay - y
        tau = _disc_contact_one(rx, ry, mx, my, mm, reach2, tau)
        tau = _disc_contact_one(bx - x, by - y, mx, my, mm, reach2, tau)
        start_n = nx * rx + ny * ry
        approach = math.copysign(1.0, start_n) * (nx * mx + ny * my)
        if approach > 0.0:
            when = (abs(start_n) - radius) / approach
            when = when if when > 0.0 else 0.0
            foot = when * (ux * mx + uy * my) - (ux * rx + uy * ry)
            if when <= 1.0 and 0.0 <= foot <= length and when < tau:
                tau = when
    for cx, cy, _, contact2 in circles:
        tau = _disc_contact_one(cx - x, cy - y, mx, my, mm, contact2, tau)
    return tau


def _disc_contact_one(ax: float, ay: float, mx: float, my: float, mm: float, reach2: float,
                      tau: float) -> float:
    """``tau`` lowered to :func:`_disc_contact`'s τ for one point, if that is a contact."""
    b = ax * mx + ay * my
    if b <= 0.0 or mm == 0.0:
        return tau
    term = b * b - mm * (ax * ax + ay * ay - reach2)
    if not term >= 0.0:
        return tau
    when = (b - math.sqrt(term)) / mm
    if when > 1.0:
        return tau
    when = when if when > 0.0 else 0.0
    return when if when < tau else tau
