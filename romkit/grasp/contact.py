"""Signed distance between a capsule-like hand segment and a primitive.

A hand segment is the set of points within ``radius`` of the straight segment from
``start`` to ``end``; its signed distance to a primitive is
``min over the segment of primitive.signed_distance - radius`` (negative when they
overlap; for overlaps, the deepest point of the segment's axis).

The minimum is found in closed form, without iterating on the distance. For a sphere
and a capsule it is the closest point to a point or a segment. For a box and a capped
cylinder the primitive's signed distance along the segment, ``f(t)``, is convex and
smooth between a few breakpoints, so its minimiser is one of a short list of candidate
parameters, and the smallest ``f`` over them is the minimum:

* box (in box axes ``x(t) = x0 + t x1``): the ends, the face planes ``x_i = +-h_i`` and
  the mid-planes ``x_i = 0`` (where ``f`` has kinks), the crossings
  ``s_i x_i - h_i = s_j x_j - h_j`` (the kinks of ``max_i (|x_i| - h_i)`` inside), and
  outside, for every set of clamped axes and signs, the minimiser of
  ``sum (x_i - s_i h_i)**2`` (``f**2`` is that quadratic on each outside piece);
* cylinder (axial ``h(t)`` linear, radial distance ``r(t)``): the ends, the cap planes
  ``h = +-H/2`` and ``h = 0``, the two roots of ``r = R``, the closest point to the axis
  (the side piece), the kinks inside (``r - R = |h| - H/2``, a quadratic), and near a
  rim (the only piece not in closed form: the distance to the rim circle) a few Newton
  steps on ``(r - R)**2 + (|h| - H/2)**2``.

Extra candidates only ever give a larger ``f``, so the result is the minimum up to
rounding (1e-12 m); see the tests, against dense sampling.
"""

from __future__ import annotations

import itertools

import numpy as np

from romkit.grasp._checks import check_points
from romkit.grasp.primitive_base import _excess_distance
from romkit.grasp.primitives import Primitive

__all__ = ["closest_segment_parameter", "segment_distance", "segment_signed_distance"]

_NEWTON = 4  # rim pieces: Newton steps on the squared distance to the rim circle
_EPS = 1e-18
_TIE = 1e-12  # metres: candidates this close to the minimum are a tie


def _segment_point_t(start, end, point):
    d = end - start
    den = np.maximum(np.sum(d * d, axis=-1), _EPS)
    return np.clip(np.sum((point - start) * d, axis=-1) / den, 0.0, 1.0)


def _segment_segment_t(p1, q1, p2, q2):
    """Parameter on the first segment of the closest pair of points (Ericson 2005, 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.sum(d1 * d1, axis=-1)
    e = np.sum(d2 * d2, axis=-1)
    f = np.sum(d2 * r, axis=-1)
    c = np.sum(d1 * r, axis=-1)
    b = np.sum(d1 * d2, axis=-1)
    den = a * e - b * b
    a_ = np.maximum(a, _EPS)
    s = np.where(den > 1e-14 * a * e, np.clip((b * f - c * e) / np.maximum(den, _EPS), 0, 1), 0.0)
    t = (b * s + f) / np.maximum(e, _EPS)
    s = np.where(t < 0, np.clip(-c / a_, 0, 1), np.where(t > 1, np.clip((b - c) / a_, 0, 1), s))
    return s


def _box_line(box, start, end):
    """Segments in box axes, ``x(t) = x0 + t x1``: ``x0`` and ``x1`` as 3 arrays (...) each.

    Axis by axis, so that every later step works on contiguous arrays (3x faster than
    on (..., 3) ones).
    """
    R = box.rotation
    x0, x1 = (start - box.center) @ R, (end - start) @ R
    return [x0[..., i].copy() for i in range(3)], [x1[..., i].copy() for i in range(3)]


def _box_f(box, line, t):
    """The box's signed distance at parameters `t` (..., m) of segments `line` (box axes).

    `Box.signed_distance`'s formula, axis by axis on contiguous (..., m) arrays.
    """
    x0, x1 = line
    h = box.half_extents
    return _excess_distance(
        *(np.abs(x0[i][..., None] + t * x1[i][..., None]) - h[i] for i in range(3))
    )


def _box_candidates(box, line):
    """Candidate parameters (..., 49) on segments `line` (box axes) for a box (module notes)."""
    h = box.half_extents
    x0, x1 = line
    with np.errstate(divide="ignore", invalid="ignore"):
        # inf for a segment parallel to a face: its crossings drop out
        inv = [1.0 / x1[i] for i in range(3)]
        cands = [np.zeros(x0[0].shape), np.ones(x0[0].shape)]
        for s in (1.0, -1.0, 0.0):
            cands += [(s * h[i] - x0[i]) * inv[i] for i in range(3)]
        for i, j in ((0, 1), (1, 2), (2, 0)):
            for si in (1.0, -1.0):
                for sj in (1.0, -1.0):
                    a = si * x0[i] - h[i] - sj * x0[j] + h[j]
                    b = si * x1[i] - sj * x1[j]
                    cands.append(-a / b)
        # outside pieces: the clamped axes (s_i != 0) pull x_i to s_i h_i
        ab = {(i, si): (x0[i] - si * h[i]) * x1[i] for i in range(3) for si in (1.0, -1.0)}
        bb = [x1[i] * x1[i] for i in range(3)]
        for s in itertools.product((1.0, -1.0, 0.0), repeat=3):
            on = [i for i in range(3) if s[i] != 0]
            if not on:
                continue
            num, den = ab[on[0], s[on[0]]], bb[on[0]]
            for i in on[1:]:
                num, den = num + ab[i, s[i]], den + bb[i]
            cands.append(-num / den)
    return np.stack(cands, axis=-1)


def _roots(a, b, c):
    """Both real roots of ``a t**2 + 2 b t + c = 0`` (nan where none; linear if a = 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(b * b - a * c)
        q = -(b + np.copysign(disc, b))  # stable form
        lin = np.abs(a) <= 1e-12 * np.maximum(np.abs(b), _EPS)
        r1 = np.where(lin, -c / (2 * b), q / a)
        r2 = np.where(lin, np.nan, c / q)
    return r1, r2


def _axial_line(cyl, start, end):
    """Segments in a cylinder's frame: ``h(t) = h0 + h1 t``, ``r(t)**2 = aa t**2 + 2 ab t + bb``."""
    d0, d1 = start - cyl.center, end - start
    h0, h1 = d0 @ cyl.axis, d1 @ cyl.axis
    p0 = d0 - h0[..., None] * cyl.axis
    p1 = d1 - h1[..., None] * cyl.axis
    return h0, h1, np.sum(p1 * p1, axis=-1), np.sum(p0 * p1, axis=-1), np.sum(p0 * p0, axis=-1)


def _cylinder_candidates(cyl, line):
    """Candidate parameters (..., 10) on segments for a capped cylinder (module notes)."""
    R, half = cyl.radius, cyl.height / 2
    h0, h1, aa, ab, bb = line
    with np.errstate(divide="ignore", invalid="ignore"):
        side = np.where(aa > _EPS, -ab / aa, 0.0)
        cands = [np.zeros_like(h0), np.ones_like(h0), side]
        cands += [(s - h0) / h1 for s in (half, -half, 0.0)]
        cands += _roots(aa, ab, bb - R * R)
        c = R - half
        for s in (1.0, -1.0):
            g0, g1 = s * h0 + c, s * h1
            cands += _roots(aa - g1 * g1, ab - g0 * g1, bb - g0 * g0)
    return np.stack(cands, axis=-1)


def _cylinder_f(cyl, line, t):
    """The cylinder's signed distance at parameters `t` (..., m) of segments `line`.

    From the axial coordinate and the radial distance along the segment (`_axial_line`),
    without forming the points: `Cylinder.signed_distance`'s formula on ``r - R`` and
    ``|h| - H/2``.
    """
    h0, h1, aa, ab, bb = (v[..., None] for v in line)
    r = np.sqrt(np.maximum((aa * t + 2.0 * ab) * t + bb, 0.0))
    return _excess_distance(r - cyl.radius, np.abs(h0 + h1 * t) - cyl.height / 2)


def _rim_newton(cyl, line, t):
    """Newton steps from `t` (...) on ``(r - R)**2 + (|h| - H/2)**2``: a rim piece's minimum.

    Started from the best other candidate, which bounds the piece where the minimum is,
    there the squared distance is convex (the square of a non-negative convex function).
    """
    R, half = cyl.radius, cyl.height / 2
    h0, h1, aa, ab, bb = line
    s = np.where(h0 + h1 * t >= 0, 1.0, -1.0)
    for _ in range(_NEWTON):
        r = np.sqrt(np.maximum(aa * t * t + 2 * ab * t + bb, _EPS))
        dr = (aa * t + ab) / r
        g = (r - R) * dr + (s * (h0 + h1 * t) - half) * s * h1
        hess = dr * dr + (r - R) * (aa - dr * dr) / r + h1 * h1
        t = np.clip(t - g / np.where(hess > _EPS, hess, np.inf), 0.0, 1.0)
    return t


def _best(t, f):
    """Of candidates `t` (..., m) with values `f` (..., m), the least `f` and its ``t``.

    Ties (within `_TIE` m: a segment parallel to a face or to a cylinder's axis has a
    flat minimum) go to the smallest ``t``, the start of the flat stretch.
    """
    fmin = np.min(f, axis=-1)
    tie = f <= fmin[..., None] + _TIE
    return np.min(np.where(tie, t, np.inf), axis=-1), fmin


def _clean(t):
    return np.clip(np.where(np.isfinite(t), t, 0.0), 0.0, 1.0)


def _points(start, end) -> tuple[np.ndarray, np.ndarray]:
    return np.broadcast_arrays(check_points(start, "start"), check_points(end, "end"))


def _parameter_and_value(primitive: Primitive, start, end):
    """`closest_segment_parameter` and the primitive's signed distance there, each (...).

    `start`, `end`: checked and broadcast (`_points`).
    """
    if primitive.kind in ("sphere", "capsule"):
        if primitive.kind == "sphere":
            t = _segment_point_t(start, end, primitive.center)
        else:
            a, b = primitive.endpoints
            t = _segment_segment_t(start, end, a, b)
        return t, primitive.signed_distance(start + t[..., None] * (end - start))
    if primitive.kind == "box":
        box_line = _box_line(primitive, start, end)
        t = _clean(_box_candidates(primitive, box_line))
        return _best(t, _box_f(primitive, box_line, t))
    line = _axial_line(primitive, start, end)
    t = _clean(_cylinder_candidates(primitive, line))
    t, f = _best(t, _cylinder_f(primitive, line, t))
    t_rim = _rim_newton(primitive, line, t)
    f_rim = _cylinder_f(primitive, line, t_rim[..., None])[..., 0]
    rim = f_rim < f - _TIE
    return np.where(rim, t_rim, t), np.where(rim, f_rim, f)


def closest_segment_parameter(primitive: Primitive, start: np.ndarray, end: np.ndarray):
    """Where on each segment the primitive's signed distance is smallest.

    Parameters
    ----------
    primitive : Primitive
    start, end : ndarray, shape (..., 3)
        Segment endpoints, world coordinates; they broadcast together.

    Returns
    -------
    ndarray, shape (...)
        Parameter ``t`` in [0, 1]: the point ``start + t (end - start)``.
    """
    return _parameter_and_value(primitive, *_points(start, end))[0]


def segment_signed_distance(primitive: Primitive, start, end, radius):
    """Signed distance of capsule-like segments to a primitive, without the contact points.

    The distance `segment_distance` returns, bit for bit, at a fraction of its cost: the
    points are not formed (the distance is evaluated in the primitive's own coordinates
    along the segment; it equals ``primitive.signed_distance`` of the segment's point
    to rounding, ~1e-17 m). For the many distance-only evaluations of finger closing.

    Parameters
    ----------
    primitive : Primitive
    start, end : array-like, shape (..., 3)
        Segment axis endpoints, world coordinates.
    radius : array-like, shape (...)
        Segment radius, metres; broadcasts with the leading shape.

    Returns
    -------
    ndarray, shape (...)
        Metres; negative for an overlap (minus the penetration depth of the axis).
    """
    f = _parameter_and_value(primitive, *_points(start, end))[1]
    return f - np.asarray(radius, dtype=float)


def segment_distance(primitive: Primitive, start, end, radius):
    """Signed distance of capsule-like segments to a primitive, and where it is reached.

    Parameters
    ----------
    primitive : Primitive
    start, end : array-like, shape (..., 3)
        Segment axis endpoints, world coordinates.
    radius : array-like, shape (...)
        Segment radius (finger thickness / 2), metres; broadcasts with the leading shape.

    Returns
    -------
    distance : ndarray, shape (...)
        Metres; negative for an overlap (minus the penetration depth of the axis).
    on_segment : ndarray, shape (..., 3)
        The point of the segment axis nearest the primitive.
    on_surface : ndarray, shape (..., 3)
        Its closest point on the primitive's surface: the contact point.
    """
    start, end = _points(start, end)
    t, f = _parameter_and_value(primitive, start, end)
    on_segment = start + t[..., None] * (end - start)
    return f - np.asarray(radius, dtype=float), on_segment, primitive.closest_point(on_segment)
