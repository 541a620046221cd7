"""Closing the fingers on a primitive from a grasp type's preshape.

For each wrist pose (candidate), for the five digits in parallel and joint level by
joint level from proximal to distal (1: finger MCP / thumb CMC flexion, 2: PIP / thumb
MCP, 3: DIP / thumb IP), a joint of the type's ``closing`` set turns from its current
angle towards its upper limit until the first of the segments it moves touches the
primitive: the root of ``f(theta) = min over those segments of segment_distance``
(exact capsule-to-primitive signed distance, `romkit.grasp.contact`), bracketed by a
scan of ``scan_steps`` angles and refined by bisection, keeping the side with
``f >= 0`` (15 steps: the scan's bracket of at most ~0.06 rad narrowed to 2e-6 rad,
under 0.2 um at a fingertip 10 cm from the joint: contacts are needed to 0.1 mm). Any
flexion joint, closing or not, whose segments already overlap the object opens
instead, towards its lower limit, until they are clear. A joint that reaches its limit
without contact stops there (``reached_limit``). With ``couple_dip`` a finger's PIP
step moves its DIP too (DIP = 2/3 PIP) and the DIP does not move on its own.

Not handled: abduction joints and the palm (the finger metacarpals) do not move, so a
wrist pose that puts the palm or a thumb base into the object keeps that overlap
(reported in ``penetration``, for the caller to reject the candidate); fingers do not
collide with each other.

Vectorised over the candidates and the digits: the Python loops run over the three
joint levels, the scan and the bisection steps only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from romkit.grasp.contact import segment_distance, segment_signed_distance
from romkit.grasp.grasp_types import GraspType
from romkit.grasp.hand import DIP_RATIO, SEGMENT_NAMES, HandModel
from romkit.grasp.primitives import Primitive

__all__ = ["HandGrasp", "close_hand"]

_PALM = np.array([n.endswith("metacarpal") and not n.startswith("thumb") for n in SEGMENT_NAMES])


class HandGrasp(NamedTuple):
    """Result of `close_hand`; leading shape ``...`` is that of the wrist poses.

    Attributes
    ----------
    finger_angles : ndarray, shape (..., 20)
        Radians, `HAND_JOINT_NAMES` order.
    contacts : ndarray, shape (..., 19, 3)
        For each segment (`SEGMENT_NAMES`), the closest point of the primitive's
        surface (world), whether or not it touches.
    distances : ndarray, shape (..., 19)
        Signed segment-to-primitive distances, metres (negative: overlap).
    touching : ndarray of bool, shape (..., 19)
        ``distances <= tolerance``.
    penetration : ndarray, shape (...)
        Largest overlap over all segments, metres (0 if none).
    reached_limit : ndarray of bool, shape (..., 20)
        Closing joints that stopped at a joint limit instead of a contact.
    required : tuple of str
        The grasp type's required touching segments (``"palm"``: any finger metacarpal).
    complete : ndarray of bool, shape (...)
        Every required segment touches.
    """

    finger_angles: np.ndarray
    contacts: np.ndarray
    distances: np.ndarray
    touching: np.ndarray
    penetration: np.ndarray
    reached_limit: np.ndarray
    required: tuple
    complete: np.ndarray


def _world_segments(hand, R, p, angles, which):
    """World endpoints (M..., len(which), 3) and radii of segments `which` at angles (M..., 20)."""
    seg = hand.segments(angles)
    Rt = np.swapaxes(R, -1, -2)  # rows of points: x_world = x_hand R^T + p
    pw = p[..., None, :]
    s = seg.start[..., which, :] @ Rt + pw
    e = seg.end[..., which, :] @ Rt + pw
    return s, e, seg.radius[which]


def _world_distances(hand, primitive, R, p, angles, which):
    """Distances (M..., len(which)) and contacts of segments `which` for angles (M..., 20)."""
    d, _, on_surface = segment_distance(primitive, *_world_segments(hand, R, p, angles, which))
    return d, on_surface


def _required_mask(names):
    per = np.array([n in names for n in SEGMENT_NAMES])
    return per, "palm" in names


def _illinois(f, good, bad, f_good, f_bad, steps):
    """Refine brackets ``f(good) > 0 >= f(bad)`` by `steps` Illinois regula-falsi steps.

    Each step evaluates `f` once for every bracket (vectorised) at the secant point
    (the midpoint where the secant is undefined, e.g. where f is infinite), keeps the
    bracket, and halves the kept end's value when that end was kept twice in a row
    (the Illinois rule, superlinear on smooth f).
    """
    kept = np.zeros(np.shape(good), dtype=np.int8)  # +1: good kept last, -1: bad kept
    for _ in range(steps):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = f_good / (f_good - f_bad)
        t = np.where(np.isfinite(t), np.clip(t, 1e-3, 1.0 - 1e-3), 0.5)
        m = good + t * (bad - good)
        fm = f(m)
        ok = fm > 0
        f_bad = np.where(ok & (kept == -1), 0.5 * f_bad, f_bad)
        f_good = np.where(~ok & (kept == 1), 0.5 * f_good, f_good)
        good, f_good = np.where(ok, m, good), np.where(ok, fm, f_good)
        bad, f_bad = np.where(ok, bad, m), np.where(ok, f_bad, fm)
        kept = np.where(ok, -1, 1).astype(np.int8)
    return good, bad


def _close_level(
    hand, grasp_type, primitive, R, p, angles, level, scan_steps, refinements, bisections
):
    """One joint level (1 MCP / thumb CMC, 2 PIP / MCP, 3 DIP / IP) of all digits."""
    n = angles.shape[0]
    lo, hi = hand.limits
    names = hand.joint_names
    joints = np.array([4 * d + level for d in range(5)])
    closes = np.array([names[j] in grasp_type.closing for j in joints])
    if grasp_type.couple_dip and level == 3:
        # coupled DIPs follow their PIPs; they neither close nor open on their own
        closes[1:] = False
        moves = closes.copy()
    else:
        moves = np.ones(5, dtype=bool)  # a joint that does not close may still open
    coupled = grasp_type.couple_dip and level == 2
    # segments this joint moves: digit d's segments level-1 .. 2
    which = np.array([3 * d + k for d in range(5) for k in range(level - 1, 3)])
    seg_of = (which // 3)[None, :] == np.arange(5)[:, None]
    jl, jh = lo[joints], hi[joints]

    def at(theta, base):
        a = np.broadcast_to(base, np.shape(theta)[:-1] + (20,)).copy()
        a[..., joints] = np.where(moves, theta, a[..., joints])
        if coupled:
            dip = joints[1:] + 1
            a[..., dip] = np.clip(DIP_RATIO * a[..., joints[1:]], lo[dip], hi[dip])
        return a

    def f(theta, base, R_, p_):
        a = at(theta, base)
        d = segment_signed_distance(primitive, *_world_segments(hand, R_, p_, a, which))
        return np.min(np.where(seg_of, d[..., None, :], np.inf), axis=-1), a

    theta0 = angles[:, joints]
    f0, _ = f(theta0, angles, R, p)
    up = f0 > 0
    end = np.where(up, jh, jl)
    steps = np.arange(1, scan_steps + 1) / scan_steps
    grid = theta0[:, None, :] + (end - theta0)[:, None, :] * steps[None, :, None]
    fg, _ = f(grid, angles[:, None, :], R[:, None], p[:, None])
    crossed = np.where(up[:, None, :], fg <= 0, fg > 0)
    found = crossed.any(axis=1)
    first = np.argmax(crossed, axis=1)
    b = np.take_along_axis(grid, first[:, None, :], 1)[:, 0]
    prev = np.take_along_axis(grid, np.maximum(first - 1, 0)[:, None, :], 1)[:, 0]
    g = np.where(first >= 1, prev, theta0)
    # bracket: `good` clear of the object, `bad` touching it
    good = np.where(up, g, b)
    bad = np.where(up, b, g)
    if bisections is not None:
        for _ in range(bisections):
            m = 0.5 * (good + bad)
            fm, _ = f(m, angles, R, p)
            ok = fm > 0
            good = np.where(ok, m, good)
            bad = np.where(ok, bad, m)
    else:  # the scan's distances at the bracket's ends start the regula falsi
        fb = np.take_along_axis(fg, first[:, None, :], 1)[:, 0]
        fp = np.take_along_axis(fg, np.maximum(first - 1, 0)[:, None, :], 1)[:, 0]
        fp = np.where(first >= 1, fp, f0)
        good, bad = _illinois(
            lambda m: f(m, angles, R, p)[0], good, bad,
            np.where(up, fp, fb), np.where(up, fb, fp), refinements,
        )  # fmt: skip
    still = ~up & (f0 >= -1e-12)  # touching already
    act = np.where(up, closes, moves) & ~still
    theta = np.where(act, np.where(found, good, end), theta0)
    out = at(theta, angles)
    limit = np.zeros((n, 20), dtype=bool)
    limit[:, joints] = act & ~found
    return out, limit


def close_hand(
    hand: HandModel,
    grasp_type: GraspType,
    primitive: Primitive,
    wrist_R: np.ndarray,
    wrist_p: np.ndarray,
    tolerance: float = 1e-3,
    scan_steps: int = 32,
    refinements: int = 8,
    bisections: int | None = None,
) -> HandGrasp:
    """Close the hand of `grasp_type` on `primitive` for one or many wrist poses.

    Parameters
    ----------
    hand : HandModel
    grasp_type : GraspType
    primitive : Primitive
        World coordinates.
    wrist_R : array-like, shape (..., 3, 3)
        Hand segment frames (columns) in world coordinates.
    wrist_p : array-like, shape (..., 3)
        Wrist joint centres, world, metres; broadcasts with `wrist_R`.
    tolerance : float
        Metres: a segment within this distance touches.
    scan_steps : int
        Angles scanned per joint to bracket the first contact.
    refinements : int
        Illinois regula-falsi steps that refine each bracket (8: the contacts of
        the example scenes within micrometres of 32 bisections).
    bisections : int, optional
        Refine by this many bisections instead (the earlier routine, 15 by default
        then; 2**-15 of a scan step).

    Returns
    -------
    HandGrasp
    """
    R = np.asarray(wrist_R, dtype=float)
    p = np.asarray(wrist_p, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"Expected `wrist_R` to have shape (..., 3, 3), got {R.shape}")
    if p.shape[-1:] != (3,):
        raise ValueError(f"Expected `wrist_p` to have shape (..., 3), got {p.shape}")
    lead = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    R = np.broadcast_to(R, lead + (3, 3)).reshape(-1, 3, 3)
    p = np.broadcast_to(p, lead + (3,)).reshape(-1, 3)
    n = R.shape[0]
    angles = np.repeat(grasp_type.preshape_angles(hand)[None], n, axis=0)
    at_limit = np.zeros((n, 20), dtype=bool)
    for level in (1, 2, 3):
        angles, limit = _close_level(
            hand, grasp_type, primitive, R, p, angles, level, scan_steps, refinements, bisections
        )
        at_limit |= limit
    d, contacts = _world_distances(hand, primitive, R, p, angles, np.arange(len(SEGMENT_NAMES)))
    touching = d <= tolerance
    per, palm = _required_mask(grasp_type.touching)
    complete = np.all(touching | ~per, axis=-1)
    if palm:
        complete &= np.any(touching & _PALM, axis=-1)
    shape = lead
    return HandGrasp(
        finger_angles=angles.reshape(shape + (20,)),
        contacts=contacts.reshape(shape + (19, 3)),
        distances=d.reshape(shape + (19,)),
        touching=touching.reshape(shape + (19,)),
        penetration=np.maximum(-d.min(axis=-1), 0.0).reshape(shape),
        reached_limit=at_limit.reshape(shape + (20,)),
        required=tuple(grasp_type.touching),
        complete=complete.reshape(shape),
    )
