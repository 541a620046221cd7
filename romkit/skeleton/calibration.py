"""The calibration pose: where a skeleton's arm geometry and thorax frame are read.

Most exporters (CMU, OptiTrack, Mixamo) build the rest pose, every rotation at
identity, as a T-pose or an A-pose: its joint positions show the body, and romkit
reads the arms, the thorax frame and the standing height from it. *Bone-aligned*
rigs (Character Creator / iClone, and other exports whose OFFSETs all point
along one axis while the rotations carry the pose) have a rest pose with every
limb pointing the same way: there the geometry comes from one frame of the take
instead, the *calibration frame*:

- ``rest_frame`` given by the user (``--rest-frame N``, ``rest_frame=`` or the
  ``rest_frame`` key of a rig file) always wins;
- otherwise, for a bone-aligned rest pose, the take's frame that is most like a
  T-pose, an A-pose or the anatomical position (both elbows straight, both upper
  arms in the plane of the shoulders and the spine), provided both elbows are
  within `MAX_ELBOW_FLEXION` degrees of straight and both upper arms within
  `MAX_OUT_OF_PLANE` degrees of that plane;
- otherwise the rest pose.

At the calibration pose the arms are assumed to have no internal rotation and
no pronation (see `romkit.arm.take`). The choices are recorded in docs/rigs.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romkit.io.hierarchy import Skeleton
from romkit.io.kinematics import Pose, forward_kinematics, rest_pose_positions, up_axis
from romkit.io.motion import Motion

__all__ = [
    "MAX_ELBOW_FLEXION",
    "MAX_OUT_OF_PLANE",
    "Calibration",
    "calibration_from_motion",
    "is_bone_aligned",
    "rest_calibration",
]

#: A calibration frame found in a take has both elbows this close to straight (deg).
MAX_ELBOW_FLEXION = 20.0
#: ... and both upper arms this close to the plane of the shoulders and the spine (deg).
MAX_OUT_OF_PLANE = 25.0
#: A rest pose is bone-aligned when this share of its bone length points one way.
BONE_ALIGNED_SHARE = 0.5


@dataclass(frozen=True)
class Calibration:
    """The pose a skeleton's arm geometry and thorax frame are read in.

    Parameters
    ----------
    frame : int or None
        Frame of the take, None for the rest pose.
    positions : ndarray, shape (n_joints, 3)
        World joint positions, metres.
    rotations : ndarray, shape (n_joints, 3, 3)
        World joint rotations (identity for the rest pose).
    end_sites : ndarray, shape (n_end_sites, 3)
        World End Site positions.
    source : {"rest pose", "given", "found"}
        The rest pose, a frame given by the user, or a T/A-pose frame found in the take.
    bone_aligned : bool
        Whether the skeleton's rest pose is bone-aligned.
    """

    frame: int | None
    positions: np.ndarray
    rotations: np.ndarray
    end_sites: np.ndarray
    source: str
    bone_aligned: bool = False

    def describe(self) -> str:
        """One line for `romkit info`.

        Returns
        -------
        str
            For example ``"rest pose (no rotation)"`` or ``"frame 0 (given; rest pose)"``.
        """
        rest = "bone-aligned rest pose" if self.bone_aligned else "rest pose"
        if self.source == "rest pose":
            return f"{rest} (no rotation)"
        how = "given" if self.source == "given" else "T/A-pose found in the take"
        return f"frame {self.frame} ({how}; {rest})"

    def height(self) -> float:
        """Extent of the pose along its up axis, End Sites included, metres.

        Returns
        -------
        float
            Metres (`up_axis` of the joint and End Site positions).
        """
        pts = np.concatenate([self.positions, self.end_sites])
        return float(np.ptp(pts[:, up_axis(pts)]))


def is_bone_aligned(skeleton: Skeleton) -> bool:
    """Whether the rest pose has its limbs pointing the same way as its spine.

    True when at least `BONE_ALIGNED_SHARE` of the total bone length (joint and End
    Site offsets) lies within 10 degrees of one axis direction and every root sits
    at the start of the body along it (within 10% of its extent): at zero rotation
    the legs, the spine and the arms all point along that direction, so the rest
    pose is no T-pose (the limbs point straight up).

    Parameters
    ----------
    skeleton : Skeleton

    Returns
    -------
    bool
    """
    off = np.concatenate([skeleton.offsets[skeleton.parents >= 0], skeleton.end_site_offsets])
    length = np.linalg.norm(off, axis=-1)
    if length.sum() <= 0:
        return False
    unit = off / np.maximum(length, 1e-300)[:, None]
    joints, es = rest_pose_positions(skeleton)
    pts = np.concatenate([joints, es])
    for d in np.concatenate([np.eye(3), -np.eye(3)]):
        share = length[unit @ d > np.cos(np.radians(10.0))].sum() / length.sum()
        if share < BONE_ALIGNED_SHARE:
            continue
        proj = pts @ d
        span = float(np.ptp(proj)) or 1.0
        if np.all(proj[skeleton.roots] - proj.min() <= 0.1 * span):
            return True
    return False


def rest_calibration(skeleton: Skeleton) -> Calibration:
    """The rest pose as a calibration (identity rotations).

    Parameters
    ----------
    skeleton : Skeleton

    Returns
    -------
    Calibration
        ``frame`` None, ``source`` ``"rest pose"``, the rest pose's joint and End Site
        positions in metres, and ``bone_aligned`` from `is_bone_aligned`.
    """
    joints, es = rest_pose_positions(skeleton)
    rot = np.broadcast_to(np.eye(3), (skeleton.n_joints, 3, 3))
    return Calibration(None, joints, rot, es, "rest pose", is_bone_aligned(skeleton))


def _frame_calibration(pose: Pose, frame: int, source: str, aligned: bool) -> Calibration:
    es = pose.end_sites[frame] if pose.end_sites.shape[1] else np.zeros((0, 3))
    assert pose.rotations is not None  # poses given here have rotations
    return Calibration(
        int(frame),
        np.array(pose.positions[frame]),
        np.array(pose.rotations[frame]),
        np.array(es),
        source,
        aligned,
    )


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)
    b = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-12)
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def calibration_from_motion(
    motion: Motion,
    rest_frame: int | None = None,
    *,
    pose: Pose | None = None,
) -> Calibration:
    """The calibration pose of a take (see the module notes).

    Parameters
    ----------
    motion : Motion
    rest_frame : int, optional
        A frame to use, given by the user (negative counts from the end).
    pose : Pose, optional
        The take's forward kinematics (with rotations), if already computed.

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        If `rest_frame` is outside the take.
    """
    aligned = is_bone_aligned(motion.skeleton)
    if rest_frame is not None:
        n = motion.n_frames
        if not -n <= int(rest_frame) < n:
            raise ValueError(
                f"Expected `rest_frame` in [0, {n}) for {motion.source or 'the take'}, "
                f"got {rest_frame}"
            )
        f = int(rest_frame) % n
        if pose is None or pose.end_sites.shape[1] != motion.skeleton.end_site_parents.size:
            sub = forward_kinematics(motion[f : f + 1], end_sites=True)
            cal = _frame_calibration(sub, 0, "given", aligned)
            return Calibration(f, *(cal.positions, cal.rotations, cal.end_sites), "given", aligned)
        return _frame_calibration(pose, f, "given", aligned)
    if not aligned or motion.n_frames == 0:
        return rest_calibration(motion.skeleton)
    found = find_calibration_frame(motion, pose=pose)
    if found is None:
        return rest_calibration(motion.skeleton)
    return found


def find_calibration_frame(motion: Motion, *, pose: Pose | None = None) -> Calibration | None:
    """The take's most T/A-pose-like frame, if one is close enough (see the module notes)."""
    from romkit.skeleton.arms import find_arms

    if pose is None or pose.end_sites.shape[1] != motion.skeleton.end_site_parents.size:
        pose = forward_kinematics(motion, end_sites=True)
    pts = np.concatenate([pose.positions, pose.end_sites], axis=1)
    # Find the arms in the most upright frame (largest extent along the up axis).
    ax = up_axis(pts[0])
    f0 = int(np.argmax(np.ptp(pts[:, :, ax], axis=1)))
    probe = _frame_calibration(pose, f0, "found", True)
    arms = find_arms(motion.skeleton, calibration=probe)
    by_side = {a.side: a for a in arms}
    if set(by_side) != {"left", "right"}:
        return None
    pair = [by_side["left"], by_side["right"]]
    root = int(motion.skeleton.ancestors(pair[0].thorax)[-1])
    p = pose.positions
    mid = 0.5 * (p[:, pair[0].shoulder] + p[:, pair[1].shoulder])
    left = p[:, pair[0].shoulder] - p[:, pair[1].shoulder]
    normal = np.cross(left, mid - p[:, root])
    normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-12)
    score = np.zeros(motion.n_frames)
    for a in pair:
        upper = p[:, a.elbow] - p[:, a.shoulder]
        flex = _angle(upper, p[:, a.wrist] - p[:, a.elbow])
        out = np.abs(90.0 - _angle(upper, normal))
        score = np.maximum(score, np.maximum(flex / MAX_ELBOW_FLEXION, out / MAX_OUT_OF_PLANE))
    best = int(np.argmin(score))
    if score[best] > 1.0:
        return None
    return _frame_calibration(pose, best, "found", True)
