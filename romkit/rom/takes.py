"""Preparing takes for fitting: inserted T-pose frames."""

from __future__ import annotations

import numpy as np

from romkit.arm.rig import arm_rig_from_skeleton
from romkit.arm.take import arm_angles_from_motion
from romkit.io.motion import Motion
from romkit.skeleton.arms import find_arm

__all__ = ["inserted_tpose_frames"]

#: A first or last frame is a jump when its largest joint rotation change to its
#: neighbour exceeds both this angle and `JUMP_FACTOR` times the take's 99th
#: percentile frame-to-frame change.
JUMP_DEGREES = 20.0
JUMP_FACTOR = 5.0
#: ... and a T-pose when both arms are this close (degrees) to abduction 90 with
#: the elbow straight.
TPOSE_TOLERANCE = 15.0
_CHUNK = 1 << 15


def _frame_changes(motion: Motion) -> np.ndarray:
    """Largest joint rotation change (degrees) between consecutive frames, (n_frames - 1,)."""
    n = motion.n_frames
    out = np.empty(max(n - 1, 0))
    for s in range(0, n - 1, _CHUNK):  # chunks: all joints' quaternions of a long take are GBs
        q = motion[s : min(s + _CHUNK + 1, n)].quaternions
        dots = np.abs(np.sum(q[1:] * q[:-1], axis=-1)).clip(0.0, 1.0)
        out[s : s + q.shape[0] - 1] = np.degrees(2.0 * np.arccos(dots)).max(axis=1)
    return out


def _is_tpose(motion: Motion, frame: int) -> bool:
    sides = []
    for side in ("left", "right"):
        try:
            find_arm(motion.skeleton, side)
        except ValueError:
            continue
        sides.append(side)
    if not sides:
        return False
    for side in sides:
        rig = arm_rig_from_skeleton(motion.skeleton, side)
        v = np.degrees(arm_angles_from_motion(motion[frame], side, rig=rig)[0])
        if abs(v[1] - 90.0) > TPOSE_TOLERANCE or abs(v[3]) > TPOSE_TOLERANCE:
            return False
    return True


def inserted_tpose_frames(motion: Motion) -> list[int]:
    """Frames that a converter inserted: a T-pose at the start or end, cut off from the take.

    CMU's BVH conversions put the skeleton's T-pose at frame 0. A first or last
    frame is reported when it differs from its neighbour by far more than the
    take's own frame-to-frame motion (see `JUMP_DEGREES`, `JUMP_FACTOR`) and both
    arms are in a T-pose (abduction 90 deg, elbow straight, to `TPOSE_TOLERANCE`).

    Returns
    -------
    list of int
        Frame indices, increasing (empty for most takes).
    """
    if motion.n_frames < 4:
        return []
    change = _frame_changes(motion)
    limit = max(JUMP_DEGREES, JUMP_FACTOR * float(np.percentile(change, 99)))
    out = []
    for frame, jump in ((0, change[0]), (motion.n_frames - 1, change[-1])):
        if jump > limit and _is_tpose(motion, frame):
            out.append(frame)
    return out
