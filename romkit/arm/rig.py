"""Anatomical arm angles of a skeleton's takes, and back.

A skeleton's joints do not carry anatomical frames: their local axes are
whatever the exporter chose. An `ArmRig` records, from the rest pose, where the
thorax frame and each segment's anatomical frame sit in the frames of the
thorax, shoulder, elbow and wrist joints. They are then carried along by those
joints' world rotations in every frame.

Rest-pose assumptions (documented in docs/conventions.md):

- the thorax frame's up axis runs from the root (pelvis) to the thorax joint,
  its left axis from the right to the left shoulder (humerus) joint, its
  forward axis is their cross product;
- the rest pose's arm has no internal rotation and no pronation: each segment
  frame is the zero-posture frame swung, by the smallest rotation, from hanging
  straight down onto the bone's rest direction. A T-pose with the palms down is
  therefore pure abduction (v1 = 90 deg), an A-pose a smaller abduction, and a
  straight rest elbow v3 = 0. This is how CMU, OptiTrack and Mixamo rest poses
  are built.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from romkit.arm.angles import mirror_rotations, thorax_from_directions
from romkit.io.hierarchy import Skeleton
from romkit.skeleton.arms import ArmChain, find_arm
from romkit.skeleton.calibration import Calibration, rest_calibration

__all__ = ["ArmRig", "arm_rig_from_skeleton"]


@dataclass(frozen=True)
class ArmRig:
    """How a skeleton's joints carry the thorax and arm segment frames.

    Attributes
    ----------
    side : {"left", "right"}
    chain : ArmChain
        The arm's joints.
    thorax_local : ndarray, shape (3, 3)
        Thorax frame (columns left, up, forward) in the thorax joint's frame.
    segment_local : ndarray, shape (3, 3, 3)
        Anatomical frames of upper arm, forearm and hand in the frames of the
        shoulder, elbow and wrist joints.
    lengths : ndarray, shape (3,)
        Upper arm, forearm and hand lengths from the rest pose, metres.
    twist : float
        Internal rotation assigned to the calibration pose's upper arm, radians.
    calibration : Calibration or None
        The pose the rig was read in (None: the rest pose).
    """

    side: str
    chain: ArmChain
    thorax_local: np.ndarray
    segment_local: np.ndarray
    lengths: np.ndarray
    twist: float = 0.0
    calibration: Calibration | None = None


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _swing(a: np.ndarray, b: np.ndarray, fallback_axis: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector `a` onto unit vector `b`."""
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        axis, s, c = fallback_axis, 0.0, -1.0  # half turn
    else:
        axis = axis / s
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def _segment_frames(d_up: np.ndarray, d_fo: np.ndarray, d_ha: np.ndarray, twist: float):
    """Side-frame rest rotations of the three segments, shape (3, 3, 3).

    The upper arm is the zero-posture frame swung from hanging onto `d_up`, then
    turned by `twist` about its own long axis; forearm and hand follow by the
    smallest swings onto their bones.
    """
    down = np.array([0.0, -1.0, 0.0])
    x_axis = np.array([1.0, 0.0, 0.0])
    c, s = np.cos(twist), np.sin(twist)
    spin = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    z_up = _swing(down, d_up, np.array([0.0, 0.0, 1.0])) @ spin
    z_fo = _swing(d_up, d_fo, z_up @ x_axis) @ z_up
    z_ha = _swing(d_fo, d_ha, z_fo @ x_axis) @ z_fo
    return np.stack([z_up, z_fo, z_ha])


def _thorax_at(
    joints: np.ndarray, arm: ArmChain, other: ArmChain | None, root: int | None
) -> np.ndarray:
    """Thorax frame (columns left, up, forward) from both shoulders and the spine.

    "left" runs from the right to the left shoulder (humerus) joint, "up" from the
    root (pelvis) to the midpoint of the shoulders, made orthogonal to "left". With
    one arm only, "left" runs from the thorax joint to that shoulder and "up" from
    the root to the thorax joint.
    """
    sign = 1.0 if arm.side == "left" else -1.0
    sh = joints[arm.shoulder]
    if other is not None:
        left = sign * (sh - joints[other.shoulder])
        top = 0.5 * (sh + joints[other.shoulder])
    else:
        left = sign * (sh - joints[arm.thorax])
        top = joints[arm.thorax]
    up = top - joints[root] if root is not None else np.array([0.0, 1.0, 0.0])
    if np.linalg.norm(up) < 1e-9:
        up = np.array([0.0, 1.0, 0.0])
    return thorax_from_directions(up, left)


_INDEX = re.compile(r"index", re.I)
_PINKY = re.compile(r"(pinky|little)", re.I)


def _finger_spread(skeleton: Skeleton, hand: int, joints: np.ndarray) -> np.ndarray | None:
    """Pinky-to-index direction across the palm (ulnar to radial), if the hand has both."""
    kids = skeleton.children(hand)
    index = [k for k in kids if _INDEX.search(skeleton.names[k].split(":")[-1])]
    pinky = [k for k in kids if _PINKY.search(skeleton.names[k].split(":")[-1])]
    if len(index) != 1 or len(pinky) != 1:
        return None
    d = joints[index[0]] - joints[pinky[0]]
    return d if np.linalg.norm(d) > 0 else None


def _hand_frame(d_ha: np.ndarray, radial: np.ndarray) -> np.ndarray:
    """Side-frame hand frame: long axis along `d_ha`, radial axis towards `radial`."""
    y = -d_ha
    z = radial - (radial @ y) * y
    if np.linalg.norm(z) < 1e-9:
        raise ValueError("Expected the palm's finger bases across the hand, they are along it")
    z = _unit(z)
    return np.stack([np.cross(y, z), y, z], axis=1)


def arm_rig_from_skeleton(
    skeleton: Skeleton,
    side: str,
    *,
    chain: ArmChain | None = None,
    twist: float = 0.0,
    calibration: Calibration | None = None,
    other: ArmChain | None = None,
) -> ArmRig:
    """The `ArmRig` of one arm, from the skeleton's calibration pose.

    Parameters
    ----------
    skeleton : Skeleton
    side : {"left", "right"}
    chain : ArmChain, optional
        The arm's joints; found with `find_arm` by default.
    twist : float
        Internal rotation of the calibration pose's upper arm, radians (0: it has
        none); `arm_rig_from_motion` estimates it from a take.
    calibration : Calibration, optional
        The pose the geometry is read in; the rest pose by default (see
        `romkit.skeleton.calibration`).
    other : ArmChain, optional
        The other arm, for the thorax frame's "left" axis; found by default.

    Raises
    ------
    ValueError
        If the arm cannot be found or its calibration pose is degenerate.
    """
    cal = rest_calibration(skeleton) if calibration is None else calibration
    arm = find_arm(skeleton, side, calibration=cal) if chain is None else chain
    joints, es, rot = cal.positions, cal.end_sites, cal.rotations
    hand = arm.hand_joint
    sh, el, wr = joints[arm.shoulder], joints[arm.elbow], joints[arm.wrist]
    if arm.hand_end is not None:
        hand_end = joints[arm.hand_end]
    elif arm.hand_end_site is not None:
        hand_end = es[arm.hand_end_site]
    else:
        hand_end = None
    root = int(skeleton.ancestors(arm.thorax)[-1]) if skeleton.parents[arm.thorax] >= 0 else None
    if other is None:
        other_side = "right" if side == "left" else "left"
        try:
            other = find_arm(skeleton, other_side, root=root, calibration=cal)
        except ValueError:
            other = None
    thorax = _thorax_at(joints, arm, other, root)
    sign = 1.0 if side == "left" else -1.0
    # Segment frames: the zero-posture frame swung onto each bone's calibration
    # direction, computed in side-frame coordinates (where every arm is a left arm).
    mirror = np.array([sign, 1.0, 1.0])

    def side_dir(v: np.ndarray) -> np.ndarray:
        return _unit((thorax.T @ v) * mirror)

    d_up, d_fo = side_dir(el - sh), side_dir(wr - el)
    if hand_end is not None and np.linalg.norm(hand_end - joints[hand]) > 0:
        d_ha = side_dir(hand_end - joints[hand])
    else:
        d_ha = d_fo
    frames = _segment_frames(d_up, d_fo, d_ha, twist)
    spread = _finger_spread(skeleton, hand, joints)
    if spread is not None and cal.source != "rest pose":
        frames[2] = _hand_frame(d_ha, side_dir(spread))
    seg_world = thorax @ mirror_rotations(frames, side)
    carriers = (arm.shoulder, arm.elbow, hand)
    seg_local = np.stack([rot[j].T @ seg_world[k] for k, j in enumerate(carriers)])
    lengths = np.array(
        [
            np.linalg.norm(el - sh),
            np.linalg.norm(wr - el),
            np.linalg.norm(hand_end - wr) if hand_end is not None else 0.0,
        ]
    )
    if lengths[0] <= 0 or lengths[1] <= 0:
        raise ValueError(f"Expected a {side} arm with non-zero upper arm and forearm at rest")
    return ArmRig(side, arm, rot[arm.thorax].T @ thorax, seg_local, lengths, float(twist))
