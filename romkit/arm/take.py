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

import os
import re
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from romkit.arm.angles import (
    arm_angles_from_segment_rotations,
    mirror_rotations,
    segment_rotations_from_arm_angles,
)
from romkit.arm.anthropometry import segment_parameters
from romkit.arm.model import ArmModel, thorax_from_directions
from romkit.skeleton.arms import ArmChain, find_arm
from romkit.skeleton.calibration import Calibration, calibration_from_motion, rest_calibration
from romkit.skeleton.chunks import pose_chunks
from romkit.skeleton.kinematics import (
    Pose,
    forward_kinematics,
    rest_pose_positions,
    standing_height,
)
from romkit.skeleton.model import Skeleton
from romkit.skeleton.motion import Motion
from romkit.skeleton.rigfile import RigMapping, load_rig
from romkit.skeleton.rotations import matrix_from_quat

__all__ = [
    "ArmRig",
    "ArmTrajectory",
    "arm_angles_from_motion",
    "arm_chains_from_motion",
    "arm_model_from_motion",
    "arm_rig_from_motion",
    "arm_rig_from_skeleton",
    "arm_trajectory_from_motion",
    "local_rotations_from_arm_angles",
    "motion_with_arm_angles",
    "resolve_arm_rig",
]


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


#: Elbow flexion (degrees) the 90th percentile of a take must reach before its
#: flexion plane is trusted to set the upper arm's twist.
MIN_FLEXION_FOR_TWIST = 30.0


def arm_chains_from_motion(
    motion: Motion,
    *,
    rig: RigMapping | str | os.PathLike | dict | None = None,
    calibration: Calibration | None = None,
) -> tuple[dict[str, ArmChain], dict[str, str]]:
    """Both arms' chains of a take, by side, and why a side has none.

    Parameters
    ----------
    motion : Motion
    rig : RigMapping, path or dict, optional
        A rig mapping (see `romkit.skeleton.rigfile`); sides it leaves out are
        detected.
    calibration : Calibration, optional
        By default `calibration_from_motion` with the rig's ``rest_frame``.

    Returns
    -------
    chains : dict of str to ArmChain
        ``"left"`` / ``"right"`` -> the arm's joints, for each side found.
    errors : dict of str to str
        Side -> why no arm was detected on it (sides the rig maps raise instead).

    Raises
    ------
    ValueError
        If a side the rig maps does not form an arm (naming the rig file).
    """
    mapping = load_rig(rig)
    if calibration is None:
        rest = mapping.rest_frame if mapping is not None else None
        calibration = calibration_from_motion(motion, rest)
    chains, errors = {}, {}
    for side in ("left", "right"):
        roles = mapping.side(side) if mapping is not None else None
        try:
            chains[side] = find_arm(
                motion.skeleton, side, mapping=roles, calibration=calibration, motion=motion
            )
        except ValueError as exc:
            if roles is not None:
                assert mapping is not None  # roles come from the mapping
                raise ValueError(f"{mapping.where()}: {exc}") from None
            errors[side] = str(exc)
    return chains, errors


def arm_rig_from_motion(
    motion: Motion,
    side: str,
    *,
    chain: ArmChain | None = None,
    fit_twist: bool = True,
    rig: RigMapping | str | os.PathLike | dict | None = None,
    rest_frame: int | None = None,
    calibration: Calibration | None = None,
    pose: Pose | None = None,
) -> ArmRig:
    """The `ArmRig` of one arm, with the upper arm's calibration twist fitted to the take.

    The elbow is a hinge: in the upper arm's frame the forearm moves in one plane,
    the flexion plane, whose normal is the flexion axis (the segment's x axis).
    Rest poses do not always hold the upper arm with zero internal rotation, so
    the twist about the upper arm's long axis is chosen to put the measured
    flexion plane's normal on that axis (the smallest eigenvector of the forearm
    directions' scatter across it), with the sign that makes the median elbow
    flexion positive. Takes whose elbow barely bends (90th percentile below
    `MIN_FLEXION_FOR_TWIST` degrees) keep the calibration-pose assumption.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    chain : ArmChain, optional
        The arm's joints (wins over `rig`).
    fit_twist : bool
        Set to False to keep the calibration-pose assumption.
    rig : RigMapping, path or dict, optional
        A rig mapping file (see docs/rigs.md); by default the arms are detected.
    rest_frame : int, optional
        The calibration frame (wins over the rig file's ``rest_frame``); by default
        the rest pose, or a T/A-pose frame of the take if the rest pose is
        bone-aligned (see `romkit.skeleton.calibration`).
    calibration : Calibration, optional
        An already computed calibration (wins over `rest_frame`).
    pose : Pose, optional
        The take's forward kinematics with rotations, if already computed.
    """
    mapping = load_rig(rig)
    if rest_frame is None and mapping is not None:
        rest_frame = mapping.rest_frame
    if calibration is None:
        calibration = calibration_from_motion(motion, rest_frame, pose=pose)
    if chain is None:
        chains, errors = arm_chains_from_motion(motion, rig=mapping, calibration=calibration)
        if side not in chains:
            raise ValueError(errors.get(side, f"No {side} arm found"))
        chain = chains[side]
        other = chains.get("right" if side == "left" else "left")
    else:
        other = None
    rig_ = arm_rig_from_skeleton(
        motion.skeleton, side, chain=chain, calibration=calibration, other=other
    )
    rig_ = replace(rig_, calibration=calibration)
    if not fit_twist or motion.n_frames < 3:
        return rig_
    # One FK shared by both passes for a take of one chunk; a longer take in chunks.
    u = np.concatenate(
        [_forearm_in_upper_arm(m, side, rig_, p) for m, p in pose_chunks(motion, pose)]
    )
    flexion = np.degrees(np.arccos(np.clip(-u[:, 1], -1.0, 1.0)))
    if np.percentile(flexion, 90) < MIN_FLEXION_FOR_TWIST:
        return rig_
    xz = u[:, [0, 2]]
    _, vec = np.linalg.eigh(xz.T @ xz)
    e = vec[:, 0]
    cands = []
    for alpha in (np.arctan2(-e[1], e[0]), np.arctan2(e[1], -e[0])):
        cand = arm_rig_from_skeleton(
            motion.skeleton, side, chain=chain, twist=alpha, calibration=calibration, other=other
        )
        cands.append(replace(cand, calibration=calibration))
    v3 = np.concatenate(
        [
            np.stack([arm_angles_from_motion(m, side, rig=c, pose=p)[:, 3] for c in cands], 1)
            for m, p in pose_chunks(motion, pose)
        ]
    )
    med = np.median(v3, axis=0)
    return cands[1] if med[1] > med[0] else cands[0]


def _forearm_in_upper_arm(motion: Motion, side: str, rig: ArmRig, pose: Pose) -> np.ndarray:
    """Unit forearm directions in the upper arm's side-frame coordinates, (n_frames, 3)."""
    traj = arm_trajectory_from_motion(motion, side, rig=rig, pose=pose)
    rel = np.swapaxes(traj.thorax, -1, -2) @ traj.segments[:, 0]
    ru = mirror_rotations(rel, side)  # upper arm in side-frame coordinates
    fore = np.einsum("fji,fj->fi", traj.thorax, traj.wrist - traj.elbow)
    fore *= np.array([1.0 if side == "left" else -1.0, 1.0, 1.0])
    return np.einsum("fji,fj->fi", ru, fore / np.linalg.norm(fore, axis=-1, keepdims=True))


def resolve_arm_rig(
    motion: Motion,
    side: str,
    rig: ArmRig | RigMapping | str | os.PathLike | dict | None = None,
    *,
    pose: Pose | None = None,
) -> ArmRig:
    """`rig` itself if it is an `ArmRig`, otherwise `arm_rig_from_motion` with that mapping.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    rig : ArmRig, RigMapping, path or dict, optional
        An `ArmRig` (returned as is), or a rig mapping (file) for
        `arm_rig_from_motion`; by default the arm is detected.
    pose : Pose, optional
        The take's forward kinematics with rotations, if already computed.

    Returns
    -------
    ArmRig
    """
    if isinstance(rig, ArmRig):
        return rig
    return arm_rig_from_motion(motion, side, rig=rig, pose=pose)


@dataclass(frozen=True)
class ArmTrajectory:
    """An arm over the frames of a take, in world coordinates.

    Attributes
    ----------
    thorax : ndarray, shape (n_frames, 3, 3)
        Thorax frame (columns left, up, forward).
    shoulder, elbow, wrist, hand_end : ndarray, shape (n_frames, 3)
        Joint centres; `hand_end` is the wrist plus the hand length along the hand.
    segments : ndarray, shape (n_frames, 3, 3, 3)
        World frames of upper arm, forearm and hand (axis 1).
    """

    thorax: np.ndarray
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    hand_end: np.ndarray
    segments: np.ndarray


def arm_trajectory_from_motion(
    motion: Motion,
    side: str,
    *,
    rig: ArmRig | RigMapping | str | os.PathLike | None = None,
    pose: Pose | None = None,
) -> ArmTrajectory:
    """Thorax frame, joint centres and segment frames of an arm in every frame."""
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    pose = forward_kinematics(motion) if pose is None else pose
    c = rig.chain
    R = pose.rotations
    if R is None:
        raise ValueError("Expected `pose` with rotations (forward_kinematics(rotations=True))")
    thorax = R[:, c.thorax] @ rig.thorax_local
    joints = (c.shoulder, c.elbow, c.hand_joint)
    segments = np.stack([R[:, j] @ rig.segment_local[k] for k, j in enumerate(joints)], axis=1)
    p = pose.positions
    wrist = np.ascontiguousarray(p[:, c.wrist])
    hand_end = wrist - rig.lengths[2] * segments[:, 2, :, 1]
    return ArmTrajectory(
        thorax,
        np.ascontiguousarray(p[:, c.shoulder]),
        np.ascontiguousarray(p[:, c.elbow]),
        wrist,
        hand_end,
        segments,
    )


def arm_angles_from_motion(
    motion: Motion,
    side: str,
    *,
    rig: ArmRig | RigMapping | str | os.PathLike | dict | None = None,
    pose: Pose | None = None,
) -> np.ndarray:
    """The 7 anatomical angles of one arm in every frame of a take.

    Parameters
    ----------
    motion : Motion
    side : {"left", "right"}
    rig : ArmRig, RigMapping or path, optional
        An `ArmRig`, or a rig mapping (file) for `arm_rig_from_motion`; by
        default `arm_rig_from_motion` detects the arm.
    pose : Pose, optional
        The take's forward kinematics, if already computed.

    Returns
    -------
    ndarray, shape (n_frames, 7)
        v0..v6 in radians (see `romkit.arm.angles`). Twist stored in the elbow or
        in the wrist joint counts as pronation either way.
    """
    rig = resolve_arm_rig(motion, side, rig, pose=pose)
    traj = arm_trajectory_from_motion(motion, side, rig=rig, pose=pose)
    rel = np.swapaxes(traj.thorax, -1, -2)[:, None] @ traj.segments  # (F, 3, 3, 3)
    return arm_angles_from_segment_rotations(rel[:, 0], rel[:, 1], rel[:, 2], side)


def local_rotations_from_arm_angles(
    v: np.ndarray, motion: Motion, side: str, *, rig: ArmRig | None = None
) -> np.ndarray:
    """Local rotations of the shoulder, elbow and wrist joints that give angles `v`.

    Parameters
    ----------
    v : array-like, shape (n_frames, 7)
        Anatomical angles, radians.
    motion : Motion
        The take whose thorax, clavicle and in-between joints stay as they are.
    side : {"left", "right"}
    rig : ArmRig, optional

    Returns
    -------
    ndarray, shape (n_frames, 3, 3, 3)
        Local rotation matrices of the shoulder, elbow and hand joints (axis 1;
        the hand joint is `ArmChain.hand_joint`).

    Notes
    -----
    The elbow takes the flexion and the pronation, the hand joint the rest: joints
    between shoulder and elbow or elbow and hand joint (twist bones, a wrist
    joint carrying only forearm twist) keep their local rotations, which the
    angles then include.
    """
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    v = np.asarray(v, dtype=float)
    if v.shape != (motion.n_frames, 7):
        raise ValueError(f"Expected `v` to have shape ({motion.n_frames}, 7), got {v.shape}")
    sk, c = motion.skeleton, rig.chain
    pose = forward_kinematics(motion)
    R = np.array(pose.rotations)  # world rotations, updated down the arm
    L = _local_matrix_array(motion)
    thorax = R[:, c.thorax] @ rig.thorax_local
    segs = segment_rotations_from_arm_angles(v, side)
    out = np.empty((motion.n_frames, 3, 3, 3))
    path = sk.chain(c.shoulder, c.hand_joint)
    targets = {c.shoulder: 0, c.elbow: 1, c.hand_joint: 2}
    for j in path:
        parent_world = R[:, sk.parents[j]]
        if j in targets:
            k = targets[j]
            world = thorax @ segs[k] @ rig.segment_local[k].T
            local = np.swapaxes(parent_world, -1, -2) @ world
            out[:, k] = local
            R[:, j] = world
        else:
            R[:, j] = parent_world @ L[:, j]
    return out


def _local_matrix_array(motion: Motion) -> np.ndarray:
    return matrix_from_quat(motion.quaternions)


def motion_with_arm_angles(
    motion: Motion, side: str, v: np.ndarray, *, rig: ArmRig | None = None
) -> Motion:
    """A copy of the take with one arm set to the anatomical angles `v` (n_frames, 7)."""
    rig = arm_rig_from_skeleton(motion.skeleton, side) if rig is None else rig
    rig = resolve_arm_rig(motion, side, rig)
    local = local_rotations_from_arm_angles(v, motion, side, rig=rig)
    q = motion.quaternions.copy()
    c = rig.chain
    for k, j in enumerate((c.shoulder, c.elbow, c.hand_joint)):
        q[:, j] = Rotation.from_matrix(local[:, k]).as_quat()
    return motion.replace(quaternions=q)


def arm_model_from_motion(
    motion: Motion | Skeleton,
    side: str,
    frame: int = 0,
    *,
    mass: float = 70.0,
    sex: str = "male",
    rig: ArmRig | None = None,
) -> ArmModel:
    """An `ArmModel` with the skeleton's segment lengths, placed as in one frame.

    Parameters
    ----------
    motion : Motion or Skeleton
        A take (the shoulder and thorax of `frame`) or a skeleton (its rest pose).
    side : {"left", "right"}
    frame : int
    mass : float
        Body mass in kg for de Leva's segment masses (70 kg by default).
    sex : {"male", "female"}
        For de Leva's mass fractions and centres of mass.
    rig : ArmRig, optional

    Notes
    -----
    A skeleton without a hand segment (no joint or End Site beyond the wrist)
    gets de Leva's hand length for its height.
    """
    sk = motion.skeleton if isinstance(motion, Motion) else motion
    if isinstance(motion, Motion):
        rig = resolve_arm_rig(motion, side, rig)
    elif rig is None:
        rig = arm_rig_from_skeleton(sk, side)
    if isinstance(motion, Motion):
        traj = arm_trajectory_from_motion(motion[frame], side, rig=rig)
        shoulder, thorax = traj.shoulder[0], traj.thorax[0]
    else:
        shoulder = rest_pose_positions(sk)[0][rig.chain.shoulder]
        thorax = rig.thorax_local
    stature = rig.calibration.height() if rig.calibration is not None else standing_height(sk)
    lengths_dl, masses, com = segment_parameters(stature, mass, sex)
    lengths = rig.lengths.copy()
    if lengths[2] <= 0:
        lengths[2] = lengths_dl[2]
    return ArmModel(side, shoulder, thorax, lengths, masses, com)
