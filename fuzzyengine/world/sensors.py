"""Beam range sensors: the exact nearest obstacle point inside each beam's sector.

The paper's simulated sensors "ideally detect the nearest obstacles within their beams"
(section IV-A): sensor j's reading is the distance from the robot's rim to the nearest obstacle
point inside the sector of half-width w about its axis φ_j, clipped to [δ_min, δ_max]
(section II); e_j = δ_j + R is the distance from the centre (eq. 1).  Not a ray cast: an
obstacle anywhere in the sector counts.

Both kernels work in a frame attached to each primitive, on arrays shaped (sensor, primitive,
robot); the two beam edges' directions b (right: φ_j − w, left: φ_j + w, in the robot frame)
enter through the constant table of :func:`beam_matrix`.  Only elementwise arithmetic,
min/max and comparisons run on the big arrays (no trigonometry, no ``where``, and no BLAS,
whose rounding would depend on the batch's shape: a robot reads the same whatever else is in
its batch).

**Segments.**  Let f be the unit vector from the robot's centre towards the segment's line,
h ≥ 0 the distance to the line, and s = cross(f, p) the coordinate along the line of a point p
on it (relative to the centre; s grows with the bearing).  The segment is s ∈ [s_min, s_max].
A beam edge at relative angle ρ (cos ρ = b·f, sin ρ = cross(f, b)) meets the line at
s = h tan ρ if cos ρ > 0, and never (±∞) otherwise; the sector meets the segment on
[max(s_min, s_right), min(s_max, s_left)], and the point nearest the centre there is s* =
that interval's point nearest 0, at distance √(h² + s*²).  For a line through the centre
(h = 0), h sin ρ / 0 would be 0/0 = NaN for an edge pointing away from the line, which
``fmax``/``fmin`` skip, so that a beam facing away would see it: the edge coordinates use
max(h, :data:`LEAST_HEIGHT`), which keeps the ±∞ (only an edge pointing straight away stays
NaN, and the other edge decides).  A sector that misses such a line can give 0/0 for the
squared distance too: the reduction over segments skips NaN.

**Circles** (centre at distance D in direction q, radius r, robot outside): if q is inside the
sector the nearest point is at D − r; otherwise it lies on a beam edge, whose ray enters the
disc at D c − √(r² − D²(1 − c²)) with c = max(0, b·q) (NaN, so skipped, when the ray misses).

**One robot** (:func:`sense_one`): on arrays a numpy call costs far more than its arithmetic
for a single robot, so its twins run on Python floats, doing the same floating-point operations
in the same order (numpy's own cos, sin, arctan2 and hypot, whose results may differ from
:mod:`math`'s), hence the same values bit for bit (tests/test_world_single.py).  They only skip
work that cannot change a reading: primitives too far to read below max_range, and beams that a
primitive's angular extent (plus :data:`ANGLE_MARGIN`) cannot reach.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..arrays import FloatArray
from .model import Sensors

LEAST_HEIGHT = 1e-300
"""The least distance (m) from the centre to a segment's line in the beam edges' coordinates
(module docstring); it changes nothing for any line that does not pass through the centre."""


def beam_matrix(sensors: Sensors) -> FloatArray:
    """The constant table B, shape (2, 2, 2, J, 1, 1), such that B[0] f_x + B[1] f_y gives,
    for a unit vector f, b·f (index [0]) and cross(f, b) (index [1]) for the right ([·, 0])
    and left ([·, 1]) edge of each of the J beams."""
    axes = np.array(sensors.angles, float)
    half = sensors.beam_width / 2
    edges = np.stack([axes - half, axes + half])  # (2: right, left; J)
    bx, by = np.cos(edges), np.sin(edges)
    table: FloatArray = np.stack([np.stack([bx, by]), np.stack([by, -bx])], axis=1)[..., None, None]
    table = table.copy()  # (f component, dot/cross, right/left, J, 1, 1)
    table.setflags(write=False)
    return table


def _edges(beams: FloatArray, directions: FloatArray) -> FloatArray:
    """(cos, sin) of every beam edge relative to ``directions`` (2, K, N): (2, 2, J, K, N)."""
    result: FloatArray = beams[0] * directions[0] + beams[1] * directions[1]
    return result


def sense_segments(beams: FloatArray, segments: FloatArray, x: FloatArray, y: FloatArray,
                   theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Squared distances from each robot's centre to the nearest point of the gathered segments
    (fields, K, N), per beam (J, N; inf where no segment meets the beam) and in any direction
    (N,)."""
    position = np.concatenate((x, y)).reshape(2, 1, -1)
    products = segments[4:8].reshape(2, 2, *segments.shape[1:]) * (segments[0:4:2] - position)
    offset, along = np.add(products[:, 0], products[:, 1])  # A - centre along n, and along u
    h = np.abs(offset)
    side = np.copysign(1.0, offset)  # f = side * n points from the centre towards the line
    near_end = side * along
    far_end = near_end + side * segments[8]
    s_min, s_max = np.minimum(near_end, far_end), np.maximum(near_end, far_end)
    towards = np.empty((2, *h.shape))
    angle = segments[9] - theta
    np.cos(angle, out=towards[0])
    np.sin(angle, out=towards[1])
    towards *= side
    h2 = h * h
    foot = np.maximum(s_min, np.minimum(s_max, 0.0))
    return segment_ranges(beams, h, h2, s_min, s_max, towards), (foot * foot + h2).min(axis=0)


def segment_ranges(beams: FloatArray, h: FloatArray, h2: FloatArray, s_min: FloatArray, s_max: FloatArray,
                   towards: FloatArray) -> FloatArray:
    """Squared distance from each robot's centre to the nearest point of any of K segments
    inside each of J beams: (J, N); inf where no segment meets the beam.

    ``h`` (and its square ``h2``), ``s_min``, ``s_max`` (K, N) and ``towards`` (2, K, N): the
    unit vector f in the robot frame, as in the module docstring.
    """
    cosine, sine = _edges(beams, towards)
    # +0.0, never -0.0 (s/+0 must keep s's sign; numpy leaves the sign of max(-0, +0) open)
    cosine = np.abs(np.maximum(cosine, 0.0))
    edge = (np.maximum(h, LEAST_HEIGHT) * sine) / cosine
    low = np.fmax(s_min, edge[0])
    high = np.fmin(s_max, edge[1])
    nearest = np.maximum(low, np.minimum(high, 0.0))
    squared = (nearest * nearest + h2) / (low <= high)  # not met: inf, or 0/0 (h = 0): NaN
    result: FloatArray = np.fmin(np.fmin.reduce(squared, axis=1), np.inf)
    return result


def sense_circles(beams: FloatArray, circles: FloatArray, x: FloatArray, y: FloatArray,
                  theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Distances from each robot's centre to the nearest point of the gathered circles
    (fields, C, N), per beam (J, N; inf where none meets the beam) and in any direction (N,)."""
    qx, qy = circles[0] - x, circles[1] - y
    distance = np.hypot(qx, qy)
    bearing = np.arctan2(qy, qx) - theta
    towards = np.empty((2, *bearing.shape))
    np.cos(bearing, out=towards[0])
    np.sin(bearing, out=towards[1])
    gap = distance - circles[2]
    return circle_ranges(beams, distance, towards, circles[2], gap), gap.min(axis=0)


def circle_ranges(beams: FloatArray, distance: FloatArray, towards: FloatArray, radius: FloatArray,
                  gap: FloatArray) -> FloatArray:
    """Distance from each robot's centre to the nearest point of any of K circles inside each
    of J beams: (J, N); inf where no circle meets the beam.

    ``distance`` (K, N): centre distances D; ``towards`` (2, K, N): unit vectors q to the
    centres in the robot frame; ``radius`` (K, N); ``gap`` = D - radius.
    """
    cosine, sine = _edges(beams, towards)
    inside = (sine[0] <= 0.0) & (sine[1] >= 0.0)
    best = gap / inside
    ahead = np.maximum(cosine, 0.0)
    squared = distance * distance
    entry = distance * ahead - np.sqrt(squared * ahead * ahead + (radius * radius - squared))
    best = np.fmin(best, np.fmin(entry[0], entry[1]))
    result: FloatArray = best.min(axis=1)
    return result


ANGLE_MARGIN = 1e-6
"""Radians added on each side of a primitive's angular extent when choosing the beams to
test: far wider than any rounding, so a beam left out cannot see it."""

_TWO_PI = 2 * math.pi


@dataclass(frozen=True)
class BeamRows:
    """The beam table of :func:`beam_matrix` as Python floats, beams sorted by axis.

    ``edges[i]``: for the beam with the i-th smallest axis, the factors of f_x and f_y in b·f,
    then in cross(f, b), for its right edge, then for its left edge (the table's own values);
    ``order[i]``: its sensor index; ``axes``: the sorted axes wrapped into [−π, π);
    ``reach``: half the beam width plus :data:`ANGLE_MARGIN`.
    """

    edges: tuple[tuple[float, ...], ...]
    order: tuple[int, ...]
    axes: tuple[float, ...]
    reach: float


def beam_rows(sensors: Sensors, beams: FloatArray) -> BeamRows:
    """The :class:`BeamRows` of ``sensors``, whose :func:`beam_matrix` is ``beams``."""
    axes = [(a + math.pi) % _TWO_PI - math.pi for a in sensors.angles]
    order = sorted(range(len(axes)), key=axes.__getitem__)
    table = beams[..., 0, 0].transpose(3, 2, 1, 0).reshape(len(axes), 8).tolist()
    return BeamRows(edges=tuple(tuple(table[j]) for j in order), order=tuple(order),
                    axes=tuple(axes[j] for j in order),
                    reach=sensors.beam_width / 2 + ANGLE_MARGIN)


def _chosen(beams: BeamRows, first: float, width: float) -> Sequence[int]:
    """Positions in ``beams`` of the beams whose sector may meet the angular extent
    [first, first + width] (robot frame, width ≤ π)."""
    first = (first - beams.reach + math.pi) % _TWO_PI - math.pi
    last = first + width + 2 * beams.reach
    chosen: Sequence[int] = range(bisect_left(beams.axes, first), bisect_right(beams.axes, last))
    if last >= math.pi:
        chosen = [*range(bisect_right(beams.axes, last - _TWO_PI)), *chosen]
    return chosen


def sense_one(segments: Sequence[Sequence[float]], circles: Sequence[Sequence[float]],
              beams: BeamRows, x: float, y: float, theta: float, radius: float,
              max_range: float) -> tuple[list[float], float]:
    """One robot's distances from its centre (x, y) to the nearest point of the segment and
    circle rows (as in ``SEGMENT_FIELDS``, ``CIRCLE_FIELDS``) inside each beam (per sensor; inf
    where none) and in any direction, as the arrays' path gives them (the simulator's
    ``_sense``).  Primitives too far for a reading (distance − ``radius``) below ``max_range``
    (inf: keep all) are left out of the beams: they could only give readings that clip to
    max_range."""
    ranges, nearest = _segments_one(segments, beams, x, y, theta, radius, max_range)
    nearest = math.sqrt(nearest)
    seen, closest = (_circles_one(circles, beams, x, y, theta, radius + max_range) if circles
                     else (None, math.inf))
    if seen is None:
        return [math.sqrt(value) for value in ranges], nearest
    return ([a if (a := math.sqrt(value)) <= b else b
             for value, b in zip(ranges, seen, strict=True)],
            nearest if nearest <= closest else closest)


def _segments_one(rows: Sequence[Sequence[float]], beams: BeamRows, x: float, y: float,
                  theta: float, radius: float, max_range: float) -> tuple[list[float], float]:
    """:func:`sense_segments` for one robot: squared distances per sensor and in any
    direction.  A segment whose nearest point would read max_range or more is left out of the
    first (every point of it is at least as far), and so is one that no beam can reach."""
    nearest = math.inf
    kept = []
    for ax, _, ay, _, nx, ny, ux, uy, length, normal_angle in rows:
        rx, ry = ax - x, ay - y
        offset = nx * rx + ny * ry
        h = abs(offset)
        side = math.copysign(1.0, offset)
        near_end = side * (ux * rx + uy * ry)
        far_end = near_end + side * length
        s_min, s_max = (near_end, far_end) if near_end < far_end else (far_end, near_end)
        foot = s_min if s_min > 0.0 else (s_max if s_max < 0.0 else 0.0)
        h2 = h * h
        squared = foot * foot + h2
        if squared < nearest:
            nearest = squared
        if math.sqrt(squared) - radius < max_range:
            angle = normal_angle - theta  # f's bearing is this, or this + π
            start = math.atan2(s_min, h)
            chosen = _chosen(beams, angle + (0.0 if side > 0.0 else math.pi) + start,
                             math.atan2(s_max, h) - start)
            if chosen:
                kept.append((chosen, h, h2, s_min, s_max, side, angle))
    ranges = [math.inf] * len(beams.order)
    if kept:
        angles = np.array([segment[6] for segment in kept])
        for (chosen, h, h2, s_min, s_max, side, _), cosine, sine in zip(
                kept, np.cos(angles).tolist(), np.sin(angles).tolist(), strict=True):
            segment_ranges_one(ranges, beams, chosen, h, h2, s_min, s_max, cosine * side,
                                sine * side)
    return ranges, nearest


def segment_ranges_one(ranges: list[float], beams: BeamRows, chosen: Sequence[int], h: float,
                        h2: float, s_min: float, s_max: float, f_x: float, f_y: float) -> None:
    """:func:`segment_ranges` for one segment and the ``chosen`` beams, lowering ``ranges``:
    each branch gives what the arrays' ``abs(max(·, 0))``, division and ``fmax``/``fmin``
    give."""
    edges, order = beams.edges, beams.order
    height = h if h > LEAST_HEIGHT else LEAST_HEIGHT
    for i in chosen:
        dot_x, dot_y, cross_x, cross_y, ldot_x, ldot_y, lcross_x, lcross_y = edges[i]
        cosine = dot_x * f_x + dot_y * f_y
        product = height * (cross_x * f_x + cross_y * f_y)
        if cosine > 0.0:
            low = product / cosine
            low = s_min if low < s_min else low
        elif product > 0.0:
            continue  # low = +inf: the sector misses the segment
        else:
            low = s_min
        cosine = ldot_x * f_x + ldot_y * f_y
        product = height * (lcross_x * f_x + lcross_y * f_y)
        if cosine > 0.0:
            high = product / cosine
            high = s_max if high > s_max else high
        elif product < 0.0:
            continue  # high = -inf
        else:
            high = s_max
        if low <= high:
            nearest = low if low > 0.0 else (high if high < 0.0 else 0.0)
            squared = nearest * nearest + h2
            if squared < ranges[order[i]]:
                ranges[order[i]] = squared


def _circles_one(rows: Sequence[Sequence[float]], beams: BeamRows, x: float, y: float,
                 theta: float, reach: float) -> tuple[list[float] | None, float]:
    """:func:`sense_circles` for one robot: distances per sensor (None if no circle is left)
    and in any direction.  A circle whose rim cannot lie within ``reach`` (a test with a margin
    far wider than any rounding) is left out."""
    ranges: list[float] | None = None
    closest = math.inf
    for cx, cy, radius, _ in rows:
        qx, qy = cx - x, cy - y
        if qx * qx + qy * qy >= ((radius + reach) * (1.0 + 1e-4)) ** 2:
            continue
        distance = float(np.hypot(qx, qy))
        bearing = float(np.arctan2(qy, qx)) - theta
        gap = distance - radius
        closest = gap if gap < closest else closest
        ranges = [math.inf] * len(beams.order) if ranges is None else ranges
        spread = math.asin(min(radius / distance, 1.0))
        circle_ranges_one(ranges, beams, _chosen(beams, bearing - spread, 2 * spread), distance,
                          radius, gap, float(np.cos(bearing)), float(np.sin(bearing)))
    return ranges, closest


def circle_ranges_one(ranges: list[float], beams: BeamRows, chosen: Sequence[int],
                      distance: float, radius: float, gap: float, f_x: float,
                      f_y: float) -> None:
    """:func:`circle_ranges` for one circle and the ``chosen`` beams, lowering ``ranges``; an
    edge whose ray misses the disc (NaN in the arrays, which ``fmin`` skips) is skipped."""
    squared = distance * distance
    rest = radius * radius - squared
    for i in chosen:
        dot_x, dot_y, cross_x, cross_y, ldot_x, ldot_y, lcross_x, lcross_y = beams.edges[i]
        inside = cross_x * f_x + cross_y * f_y <= 0.0 and lcross_x * f_x + lcross_y * f_y >= 0.0
        best = gap if inside else math.inf
        for cosine in (dot_x * f_x + dot_y * f_y, ldot_x * f_x + ldot_y * f_y):
            term = squared * cosine * cosine + rest
            if cosine > 0.0 and term >= 0.0:
                entry = distance * cosine - math.sqrt(term)
                best = entry if entry < best else best
        if best < ranges[beams.order[i]]:
            ranges[beams.order[i]] = best
