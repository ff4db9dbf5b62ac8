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
that interval's point nearest 0, at distance √(h² + s*²).  A line through the centre (h = 0)
gives 0/0 = NaN edge coordinates, which ``fmax``/``fmin`` skip: exactly the right limits.

**Circles** (centre at distance D in direction q, radius r, robot outside): if q is inside the
sector the nearest point is at D − r; otherwise it lies on a beam edge, whose ray enters the
disc at D c − √(r² − D²(1 − c²)) with c = max(0, b·q) (NaN, so skipped, when the ray misses).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .model import Sensors

Array = NDArray[np.float64]


def beam_matrix(sensors: Sensors) -> Array:
    """The constant table B, shape (2, 2, 2, J, 1, 1), such that B[0] f_x + B[1] f_y gives,
    for a unit vector f, b·f (index [0]) and cross(f, b) (index [1]) for the right ([·, 0])
    and left ([·, 1]) edge of each of the J beams."""
    axes = np.array(sensors.angles, float)
    half = sensors.beam_width / 2
    edges = np.stack([axes - half, axes + half])  # (2: right, left; J)
    bx, by = np.cos(edges), np.sin(edges)
    table: Array = np.stack([np.stack([bx, by]), np.stack([by, -bx])], axis=1)[..., None, None]
    table = table.copy()  # (f component, dot/cross, right/left, J, 1, 1)
    table.setflags(write=False)
    return table


def _edges(beams: Array, directions: Array) -> Array:
    """(cos, sin) of every beam edge relative to ``directions`` (2, K, N): (2, 2, J, K, N)."""
    result: Array = beams[0] * directions[0] + beams[1] * directions[1]
    return result


def sense_segments(beams: Array, segments: Array, x: Array, y: Array,
                   theta: Array) -> tuple[Array, Array]:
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


def segment_ranges(beams: Array, h: Array, h2: Array, s_min: Array, s_max: Array,
                   towards: Array) -> Array:
    """Squared distance from each robot's centre to the nearest point of any of K segments
    inside each of J beams: (J, N); inf where no segment meets the beam.

    ``h`` (and its square ``h2``), ``s_min``, ``s_max`` (K, N) and ``towards`` (2, K, N): the
    unit vector f in the robot frame, as in the module docstring.
    """
    cosine, sine = _edges(beams, towards)
    # +0.0, never -0.0 (s/+0 must keep s's sign; numpy leaves the sign of max(-0, +0) open)
    cosine = np.abs(np.maximum(cosine, 0.0))
    edge = (h * sine) / cosine
    low = np.fmax(s_min, edge[0])
    high = np.fmin(s_max, edge[1])
    nearest = np.maximum(low, np.minimum(high, 0.0))
    squared = (nearest * nearest + h2) / (low <= high)
    result: Array = squared.min(axis=1)
    return result


def sense_circles(beams: Array, circles: Array, x: Array, y: Array,
                  theta: Array) -> tuple[Array, Array]:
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


def circle_ranges(beams: Array, distance: Array, towards: Array, radius: Array,
                  gap: Array) -> Array:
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
    result: Array = best.min(axis=1)
    return result
